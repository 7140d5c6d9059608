"""The `impact bench` and `impact report` commands; `register(app)` adds them.

Progress goes to standard error: a rich bar (done/total, trials per second, ETA, success rate
per method) on a terminal, plain lines at most every 30 s with --quiet or when standard error
is not a terminal (CI logs). Standard output gets one summary line per command.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, TypeVar

import typer
from rich.console import Console, Group
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table
from rich.text import Text

from impact.errors import one_line_errors
from impact.eval.deadline import DEFAULT_TRIAL_TIME_LIMIT_S
from impact.eval.result import WALL_CLOCK_LIMIT, TrialEnd, TrialResult

if TYPE_CHECKING:  # the bench modules import the planners: only when a command runs
    from impact.eval.bench import PlannedTrial
    from impact.eval.store import TrialKey

EXIT_BAD_INPUT, EXIT_INTERRUPTED = 2, 130
LOG_EVERY_S = 30.0
F = TypeVar("F", bound=Callable)

# `--lapp-model FILE.npz` of `impact bench` and `impact plan`: the LAPP row's trained model
LAPP_MODEL_OPTION = typer.Option(
    "--lapp-model",
    metavar="FILE.npz",
    help="the LAPP method's trained model (`impact lapp train`); default: $IMPACT_LAPP_MODEL, "
    "else the packaged one",
)


def use_lapp_model(path: Path | None) -> None:
    """Point LAPP (here and in the worker processes) at `path`; one line if it is missing."""
    if path is None:
        return
    from impact.lapp.planner import MODEL_ENV, model_path

    os.environ[MODEL_ENV] = str(model_path(path.resolve()))


_one_line_errors = one_line_errors()
# `--config FILE.yaml` of `impact bench` and `impact plan` (eval/trial_config.py)
CONFIG_OPTION = typer.Option(
    "--config",
    metavar="FILE.yaml",
    help="override fields of the sim, fusion, costmap, astar, motion and budget configs "
    '(docs/architecture.md, "Config files"); bench stores the result with every row',
)


class _Tally:
    """Per-method counts of finished trials (stored ones included)."""

    def __init__(self) -> None:
        self.done: dict[str, int] = {}
        self.success: dict[str, int] = {}
        self.errors: dict[str, int] = {}
        self.stopped: dict[str, int] = {}  # at the wall-clock limit
        self.planned: dict[str, int] = {}

    def plan(self, planned: Sequence[PlannedTrial]) -> None:
        for t in planned:
            self.planned[t.key.method] = self.planned.get(t.key.method, 0) + 1

    def add(self, result: TrialResult) -> None:
        m = result.method
        self.done[m] = self.done.get(m, 0) + 1
        self.success[m] = self.success.get(m, 0) + result.success
        self.errors[m] = self.errors.get(m, 0) + (result.ended is TrialEnd.ERROR)
        self.stopped[m] = self.stopped.get(m, 0) + (result.status == WALL_CLOCK_LIMIT)

    def line(self, method: str) -> str:
        n = self.done.get(method, 0)
        rate = f"{100 * self.success.get(method, 0) / n:5.1f}%" if n else "   – "
        errors, stopped = self.errors.get(method, 0), self.stopped.get(method, 0)
        tail = f", {errors} error(s)" if errors else ""
        tail += f", {stopped} at the time limit" if stopped else ""
        return f"{method}: {rate} success ({n}/{self.planned.get(method, 0)}{tail})"

    def methods(self) -> list[str]:
        from impact.eval.report import method_order

        return method_order(self.planned)


class _Throughput:
    """Trials per second over the trials this invocation ran (stored ones are not counted).

    `clock` returns seconds (default `time.monotonic`); tests pass a fake one.
    """

    def __init__(self, clock: Callable[[], float] = time.monotonic):
        self._clock = clock
        self._t0: float | None = None
        self.ran = 0

    def start(self) -> None:
        self._t0 = self._clock()

    def add(self) -> None:
        self.ran += 1

    def per_s(self, now: float | None = None) -> float | None:
        """Trials per second since `start`; None before the first trial finishes."""
        if self._t0 is None or not self.ran:
            return None
        elapsed = (self._clock() if now is None else now) - self._t0
        return self.ran / elapsed if elapsed > 0 else None

    def text(self, now: float | None = None) -> str:
        rate = self.per_s(now)
        return "– trials/s" if rate is None else f"{rate:.2f} trials/s"


class _ThroughputColumn(ProgressColumn):
    """The bar's trials-per-second field, recomputed at every refresh."""

    def __init__(self, throughput: _Throughput):
        self._throughput = throughput
        super().__init__()

    def render(self, task) -> Text:
        return Text(self._throughput.text(), style="progress.data.speed")


class _RateProgress(Progress):
    """A progress bar with the running success rate of every method under it."""

    def __init__(self, tally: _Tally, throughput: _Throughput, console: Console):
        self._tally = tally  # get_renderables runs inside Progress.__init__
        super().__init__(
            TextColumn("[bold]bench[/bold]"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("trials"),
            TimeElapsedColumn(),
            _ThroughputColumn(throughput),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            speed_estimate_period=600.0,
        )

    def get_renderables(self):
        rates = Table.grid(padding=(0, 2))
        for m in self._tally.methods():
            rates.add_row(self._tally.line(m))
        yield Group(self.make_tasks_table(self.tasks), rates)


class RichObserver:
    """A live bar on a terminal."""

    def __init__(self, console: Console, clock: Callable[[], float] = time.monotonic):
        self._tally = _Tally()
        self._throughput = _Throughput(clock)
        self._progress = _RateProgress(self._tally, self._throughput, console)
        self._task = None

    def started(self, planned: Sequence[PlannedTrial], stored: Sequence[TrialResult]) -> None:
        self._tally.plan(planned)
        for r in stored:
            self._tally.add(r)
        self._throughput.start()
        self._progress.start()
        self._task = self._progress.add_task("bench", total=len(planned), completed=len(stored))

    def finished(self, key: TrialKey, result: TrialResult) -> None:
        self._tally.add(result)
        self._throughput.add()
        if (line := _trouble(key, result)) is not None:
            self._progress.console.print(line, markup=False)
        self._progress.advance(self._task)

    def stopped(self) -> None:
        self._progress.stop()


class LogObserver:
    """Plain lines: a start line, errors as they happen, progress every LOG_EVERY_S.

    `clock` returns seconds (default `time.monotonic`); tests pass a fake one.
    """

    def __init__(self, console: Console, clock: Callable[[], float] = time.monotonic):
        self._console = console
        self._clock = clock
        self._tally = _Tally()
        self._throughput = _Throughput(clock)
        self._total = self._done = 0
        self._last = 0.0

    def _print(self, text: str) -> None:
        self._console.print(text, markup=False, highlight=False, soft_wrap=True)

    def started(self, planned: Sequence[PlannedTrial], stored: Sequence[TrialResult]) -> None:
        self._tally.plan(planned)
        for r in stored:
            self._tally.add(r)
        self._total, self._done = len(planned), len(stored)
        self._throughput.start()
        self._last = self._clock()
        self._print(
            f"bench: {self._total} trials, {self._done} already stored, "
            f"{self._total - self._done} to run"
        )

    def finished(self, key: TrialKey, result: TrialResult) -> None:
        self._tally.add(result)
        self._done += 1
        self._throughput.add()
        if (line := _trouble(key, result)) is not None:
            self._print(f"bench: {line}")
        now = self._clock()
        if now - self._last >= LOG_EVERY_S or self._done == self._total:
            self._last = now
            self._progress_line(now)

    def stopped(self) -> None:
        pass

    def _progress_line(self, now: float) -> None:
        per_s, left = self._throughput.per_s(now), self._total - self._done
        eta = f", ETA {left / per_s:.0f} s" if per_s and left else ""
        rates = "; ".join(self._tally.line(m) for m in self._tally.methods())
        speed = self._throughput.text(now)
        self._print(f"bench: {self._done}/{self._total} done, {speed}{eta}; {rates}")


def _trouble(key: TrialKey, result: TrialResult) -> str | None:
    """The line an error trial or a wall-clock stop gets as it finishes; None for others."""
    where = f"{key.scene}:{key.method}:{key.seed}"
    if result.ended is TrialEnd.ERROR:
        return f"error in {where}: {result.error}"
    if result.status == WALL_CLOCK_LIMIT:
        return f"time limit in {where}: {result.plan_message}"
    return None


def bench(
    scenes: Annotated[
        str | None,
        typer.Option(help="comma-separated bundled scene names or YAML paths (default: all)"),
    ] = None,
    methods: Annotated[
        str, typer.Option(help="comma-separated method ids or groups: paper, ablation, all")
    ] = "paper",
    trials: Annotated[
        int, typer.Option(min=1, help="trials (seeds 0..N-1) per scene and method")
    ] = 20,
    workers: Annotated[
        int | None, typer.Option(min=1, help="parallel trials (default: the CPU count)")
    ] = None,
    executor: Annotated[str, typer.Option(help="local (process pool) or ray")] = "local",
    address: Annotated[
        str | None, typer.Option(help="Ray cluster address (default: a local Ray instance)")
    ] = None,
    costs: Annotated[
        str, typer.Option(help="cost provider for methods that use object costs")
    ] = "offline",
    out_dir: Annotated[Path, typer.Option("--out", help="run folder")] = Path("out/bench"),
    retry_errors: Annotated[
        bool,
        typer.Option(
            "--retry-errors",
            help="run trials stored as errors or stopped at the time limit again",
        ),
    ] = False,
    trial_time_limit: Annotated[
        float,
        typer.Option(
            "--trial-time-limit",
            metavar="SECONDS",
            help="wall-clock seconds a trial may take; then it is killed and stored as "
            "ended=time_limit (a failure), and the run goes on",
        ),
    ] = DEFAULT_TRIAL_TIME_LIMIT_S,
    videos: Annotated[
        bool,
        typer.Option(
            "--videos",
            help="each trial run also writes its front-camera video, DIR/videos/SCENE/...mp4 "
            "(stored trials are not run again for it)",
        ),
    ] = False,
    figures: Annotated[
        bool,
        typer.Option(
            "--figures",
            help="each trial run also writes its figure, DIR/figures/SCENE/...png; the report "
            "links failed trials to theirs",
        ),
    ] = False,
    config: Annotated[Path | None, CONFIG_OPTION] = None,
    lapp_model: Annotated[Path | None, LAPP_MODEL_OPTION] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="plain log lines, no live bar")] = False,
) -> None:
    """Run trials (resumable) into DIR/results.sqlite, then write the tables and figures."""
    from impact.eval.bench import BenchSpec, run_bench
    from impact.eval.report import write_report
    from impact.eval.trial_config import load_config

    use_lapp_model(lapp_model)

    err = Console(stderr=True)
    spec = BenchSpec(
        scenes=tuple(s.strip() for s in (scenes or "").split(",") if s.strip()),
        methods=methods,
        trials=trials,
        costs=costs,
        executor=executor,
        workers=workers,
        address=address,
        out=out_dir,
        retry_errors=retry_errors,
        trial_time_limit_s=trial_time_limit,
        videos=videos,
        figures=figures,
        config=load_config(config),
        config_file=None if config is None else str(config),
    )
    observer = RichObserver(err) if err.is_terminal and not quiet else LogObserver(err)
    try:
        summary = run_bench(spec, observer)
    except KeyboardInterrupt:
        err.print(
            f"interrupted; finished trials are in {out_dir}; rerun to go on",
            markup=False,
            soft_wrap=True,
        )
        raise typer.Exit(EXIT_INTERRUPTED) from None
    report = write_report(out_dir)
    stopped = f", {summary.time_limited} at the time limit" if summary.time_limited else ""
    err.print(
        f"bench: ran {summary.ran} trial(s) ({summary.errors} error(s)){stopped}, skipped "
        f"{summary.skipped} already stored, on {summary.executor} with {summary.workers} "
        f"worker(s) in {summary.wall_s:.1f} s",
        markup=False,
        highlight=False,
        soft_wrap=True,
    )
    print(f"wrote {', '.join(str(p) for p in report.files)}")


def report(
    run_dir: Annotated[Path, typer.Argument(help="a bench --out folder")],
    costs: Annotated[
        str | None,
        typer.Option(help="cost provider to report (default: the latest bench run's)"),
    ] = None,
    config: Annotated[
        str | None,
        typer.Option(
            "--config",
            metavar="ID",
            help="the config to report, by the id table.md lists (default: the latest run's)",
        ),
    ] = None,
) -> None:
    """Rebuild the tables and figures of a bench run from its results.sqlite alone."""
    from impact.eval.report import write_report

    result = write_report(run_dir, costs, config)
    print(f"wrote {', '.join(str(p) for p in result.files)}")


def register(app: typer.Typer) -> None:
    """Add `bench` and `report` to the `impact` command."""
    app.command("bench")(_one_line_errors(bench))
    app.command("report")(_one_line_errors(report))
