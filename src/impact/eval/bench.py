"""`impact bench`: many trials (scenes x methods x seeds) into a resumable results store.

A bench request becomes a list of planned trials, each with a key (scene name, method,
seed, requested costs, config hash). Trials already in `DIR/results.sqlite` under their key
are skipped; the rest run on an executor and are stored by this process, one commit each,
as they finish. Trial k of every (scene, method) uses seed k, so for the same k every method
sees the same jittered scene. See docs/architecture.md, "Benchmark runs".

With `videos` / `figures` each trial that runs also writes its video / figure at
`artifact_path(out, "videos" | "figures", key)` (`eval/artifacts.py`). Pictures change no
metric, so they are not in the config hash, and a resumed run does not run a stored trial
again just to add its pictures: those come from a run into a new folder, or from
`impact plan --video/--figure` for one trial.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import time
from collections.abc import Callable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from impact.errors import InputError
from impact.eval.artifacts import BenchPictures, slug
from impact.eval.deadline import DEFAULT_TRIAL_TIME_LIMIT_S, check_time_limit
from impact.eval.executors import EXECUTORS, TrialExecutor, make_executor, shutdown_quietly
from impact.eval.methods import METHODS, CostSource, resolve_methods
from impact.eval.perception_share import SHARE_DIR, PerceptionShare
from impact.eval.provenance import package_versions, provenance
from impact.eval.result import WALL_CLOCK_LIMIT, TrialEnd, TrialRequest, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey
from impact.eval.trial_config import TrialConfig
from impact.outputs import output_dir

BENCH_FORMAT = 1  # part of every config hash: bump to invalidate all stored trials
# packages a trial's numbers depend on
HASHED_VERSIONS = ("impact", "numpy", "numba", "pybullet", "ompl")
LOCK_NAME = ".bench.lock"
# Package files a trial never runs: editing them does not invalidate stored trials.
NOT_TRIAL_CODE = (
    "cli.py",
    "outputs.py",
    "viz/",
    "study/",
    "semantics/commands.py",
    "eval/artifacts.py",
    "eval/bench.py",
    "eval/bench_commands.py",
    "eval/deadline.py",
    "eval/demo.py",
    "eval/executors.py",
    "eval/provenance.py",
    "eval/report.py",
    "eval/store.py",
)


@dataclass(frozen=True)
class BenchSpec:
    """What `impact bench` was asked for."""

    scenes: tuple[str, ...]  # bundled names or YAML paths; empty: every bundled scene
    methods: str = "paper"  # method ids and group names, comma-separated
    trials: int = 20  # seeds 0..trials-1 for every (scene, method)
    costs: str = "offline"  # the cost provider for methods that take provider costs
    executor: str = "local"
    workers: int | None = None  # None: os.cpu_count() (local), the cluster's CPUs (ray)
    address: str | None = None  # Ray cluster address; None: a local Ray instance
    out: Path = Path("out/bench")
    retry_errors: bool = False  # run error and wall-clock-limited trials again (replacing rows)
    trial_time_limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S  # wall-clock seconds per trial
    videos: bool = False  # each trial run writes its front-camera video (MP4)
    figures: bool = False  # each trial run writes its trial figure (PNG)
    config: TrialConfig = field(default_factory=TrialConfig)  # `--config FILE`, resolved
    config_file: str | None = None  # the file it was read from (recorded in the run's row)
    # The methods of a (scene, seed) share one observation and fusion (local executor only:
    # Ray workers may be on machines that cannot see --out). Results are the same either way.
    share_perception: bool = True

    def arguments(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["scenes"], out["out"] = list(self.scenes), str(self.out)
        out["config"] = self.config.model_dump(mode="json")
        return out


@dataclass(frozen=True)
class PlannedTrial:
    key: TrialKey
    request: TrialRequest


@dataclass(frozen=True)
class BenchSummary:
    """What a bench invocation did."""

    out: Path
    run_id: int
    executor: str
    workers: int
    planned: int
    skipped: int  # already in the store
    ran: int
    errors: int  # of those that ran
    wall_s: float
    time_limited: int = 0  # of those that ran, stopped at the wall-clock limit


class BenchObserver(Protocol):
    """Hooks for showing progress (the command's rich bar or log lines)."""

    def started(self, planned: Sequence[PlannedTrial], stored: Sequence[TrialResult]) -> None:
        """Before the first trial runs; `stored` are planned trials already in the store."""

    def finished(self, key: TrialKey, result: TrialResult) -> None:
        """A trial finished and was stored."""

    def stopped(self) -> None:
        """The run ended (or was interrupted)."""


class SilentObserver:
    """Shows nothing."""

    def started(self, planned: Sequence[PlannedTrial], stored: Sequence[TrialResult]) -> None:
        pass

    def finished(self, key: TrialKey, result: TrialResult) -> None:
        pass

    def stopped(self) -> None:
        pass


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _describe(obj: Any) -> Any:
    """A config object as JSON-able data (pydantic models and dataclasses)."""
    if hasattr(obj, "model_dump"):
        return obj.model_dump(mode="json")
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    return repr(obj)


def _cost_config() -> dict[str, Any]:
    """The provider settings that change answers (not timeouts, retries or the cache)."""
    from impact.semantics.config import CostConfig

    c = CostConfig()
    return {k: getattr(c, k) for k in ("temperature", "max_output_tokens", "json_mode", "samples")}


def config_hash(
    scene_text: bytes,
    method: str,
    costs: str,
    cost_file: bytes | None,
    shared: dict[str, Any],
    config: TrialConfig | None = None,
) -> str:
    """16 hex digits over everything a trial's result depends on besides its seed.

    Hashed: the scene file's bytes, the method id and its planner options, the requested
    cost provider with the contents of a manual/replay file and the answer-changing provider
    settings (methods that take provider costs only), the trial's resolved `TrialConfig`
    (world, fusion, cost maps, A*, motion, planning budget: the defaults overridden by a
    `--config` file), the versions of impact, numpy,
    pybullet and ompl, the source of the package's modules that trials run
    (`trial_code_digest`), and BENCH_FORMAT. So any edit of trial code, even a comment,
    makes a resumed bench run every trial again rather than mix results of two versions.
    Not hashed: the git revision (stored per row), the executor, the worker count, the
    bench, store and report code, and the VLM answer cache.
    """
    payload = {
        "scene_sha256": _digest(scene_text),
        "method": method,
        "planner": _describe(getattr(METHODS[method].make_planner(), "options", None)),
        "costs": costs,
        "configs": (config or TrialConfig()).model_dump(mode="json"),
        **shared,
    }
    if costs:
        payload["cost_file_sha256"] = _digest(cost_file) if cost_file is not None else None
        payload["cost_config"] = _cost_config()
    text = json.dumps(payload, sort_keys=True, default=str, separators=(",", ":"))
    return _digest(text.encode())[:16]


def trial_code_digest() -> str:
    """sha256 over the package's Python files that trials run (all but NOT_TRIAL_CODE)."""
    import impact

    root = Path(impact.__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if any(rel == n or (n.endswith("/") and rel.startswith(n)) for n in NOT_TRIAL_CODE):
            continue
        digest.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def _shared_hash_inputs() -> dict[str, Any]:
    versions = package_versions()
    return {
        "format": BENCH_FORMAT,
        "versions": {k: versions.get(k) for k in HASHED_VERSIONS},
        "trial_code_sha256": trial_code_digest(),
    }


def _resolve_costs(costs: str) -> tuple[str, bytes | None]:
    """(the provider string workers get, a manual/replay file's bytes); InputError if bad."""
    from impact.semantics.providers import FILE_KINDS, parse_costs_option

    choice = parse_costs_option(costs)
    if choice.kind not in FILE_KINDS:
        return costs, None
    path = Path(choice.argument).expanduser().resolve()
    if not path.is_file():
        raise InputError(f"--costs {costs!r}: no such file {path}")
    return f"{choice.kind}:{path}", path.read_bytes()


def _resolve_scenes(scenes: Sequence[str]) -> list[tuple[str, str, bytes]]:
    """[(scene name, what workers load, file bytes)], in the order given, without repeats."""
    from impact.scene.loader import bundled_scene_names, library_dir, load_scene, scene_path

    out: dict[str, tuple[str, str, bytes]] = {}
    for source in scenes or bundled_scene_names():
        spec = load_scene(source)  # SceneError (an InputError) names the file and field
        path = scene_path(source).resolve()
        text = path.read_bytes()
        bundled = path == (library_dir() / f"{spec.name}.yaml").resolve()
        load_as = spec.name if bundled else str(path)  # workers may run in another folder
        if spec.name in out and out[spec.name][2] != text:
            raise InputError(f"--scenes: two different scenes are named {spec.name!r}")
        out.setdefault(spec.name, (spec.name, load_as, text))
    return list(out.values())


SCENE_BLOCK = 4  # scenes whose methods interleave within a seed (see `plan_trials`)


def plan_trials(spec: BenchSpec) -> list[PlannedTrial]:
    """Every trial the request names, seed-major (all scenes and methods for seed 0 first).
    Within a seed, the scenes go in blocks of SCENE_BLOCK, method-major inside a block:
    the first method of each scene observes and fuses it, and the trials that read that
    from the perception share start after it, not beside it (with the scene's methods one
    after another, two workers began the same scene together and both computed it)."""
    if spec.trials < 1:
        raise InputError(f"--trials must be at least 1, got {spec.trials}")
    methods = resolve_methods(spec.methods, cameras=spec.config.sim.cameras)
    scenes = _resolve_scenes(spec.scenes)
    uses_provider = any(METHODS[m].costs is CostSource.PROVIDER for m in methods)
    worker_costs, cost_file = _resolve_costs(spec.costs)
    if not uses_provider:
        cost_file = None
    shared = _shared_hash_inputs()
    hashes = {}
    for name, _, text in scenes:
        for m in methods:
            key_costs = spec.costs if METHODS[m].costs is CostSource.PROVIDER else ""
            digest = config_hash(text, m, key_costs, cost_file, shared, spec.config)
            hashes[name, m] = (key_costs, digest)
    planned = []
    blocks = [scenes[k : k + SCENE_BLOCK] for k in range(0, len(scenes), SCENE_BLOCK)]
    for seed, block in itertools.product(range(spec.trials), blocks):
        for m in methods:
            for name, load_as, _ in block:
                key_costs, digest = hashes[name, m]
                planned.append(
                    PlannedTrial(
                        TrialKey(name, m, seed, key_costs, digest),
                        TrialRequest(
                            scene=load_as,
                            method=m,
                            seed=seed,
                            costs=worker_costs,
                            config=spec.config,
                        ),
                    )
                )
    return planned


def prepare_out(out: Path) -> Path:
    """Create the run folder `out`; InputError (before any trial runs) when it cannot be."""
    return output_dir(out, "--out")


@contextmanager
def _exclusive(out: Path):
    """One bench writes a folder at a time (the lock dies with its process, even on SIGKILL)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    try:
        handle = open(out / LOCK_NAME, "w")  # noqa: SIM115 - closed by the `with` below
    except OSError as exc:
        raise InputError(f"--out {out}: the folder cannot be written ({exc.strerror})") from None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError(f"{out}: another `impact bench` is writing this folder") from None
        yield


def run_bench(
    spec: BenchSpec,
    observer: BenchObserver | None = None,
    executor_factory: Callable[[], TrialExecutor] | None = None,
) -> BenchSummary:
    """Run the trials of `spec` not yet in `spec.out/results.sqlite`, storing each as it ends.

    InputError for a bad request, an --out that cannot be written or a damaged database
    (before any trial runs). A trial that fails is stored as an error row, one stopped at
    `spec.trial_time_limit_s` as a time_limit row. Ctrl-C stops after the trials that had
    finished, marking the run interrupted; a rerun with the same arguments goes on from there.
    """
    observer = observer or SilentObserver()
    planned = plan_trials(spec)
    if spec.workers is not None and spec.workers < 1:
        raise InputError(f"--workers must be at least 1, got {spec.workers}")
    check_time_limit(spec.trial_time_limit_s)
    if any(METHODS[t.key.method].costs is CostSource.PROVIDER for t in planned):
        from impact.semantics.providers import make_provider

        make_provider(planned[0].request.costs)  # fails now (exit 2) rather than in every trial
    if executor_factory is None and spec.executor not in EXECUTORS:
        raise InputError(f"--executor {spec.executor!r}: expected one of {', '.join(EXECUTORS)}")
    prepare_out(spec.out)
    t0 = time.perf_counter()
    with _exclusive(spec.out), ResultStore(spec.out / DB_NAME) as store:
        todo, stored = _pending(store, planned, spec.retry_errors)
        pictures = _pictures_for(spec, planned, todo)
        share = _share_for(spec, executor_factory)
        trial_fn = BenchTrial(pictures, share) if pictures or share else None
        factory = executor_factory or _executor_for(spec, trial_fn)
        executor = factory()  # Ray may be missing: exit 2
        finished = False
        try:
            run = _BenchRun(store, spec, len(planned), len(planned) - len(todo), share)
            run.store_all(executor, planned, todo, stored, observer)
            finished = True
        finally:
            shutdown_quietly(executor, abort=not finished)
            if share is not None:
                share.clear()
    return BenchSummary(
        out=spec.out,
        run_id=run.run_id,
        executor=spec.executor,
        workers=executor.workers,
        **run.counts,
        wall_s=time.perf_counter() - t0,
        time_limited=run.time_limited,
    )


def _pending(
    store: ResultStore, planned: Sequence[PlannedTrial], retry_errors: bool
) -> tuple[list[PlannedTrial], list[TrialResult]]:
    """(trials to run, stored results of the others). With `retry_errors`, trials stored as
    errors or stopped at the wall-clock limit run again: neither has measured metrics."""
    done = store.finished_keys()
    if retry_errors:
        done -= store.error_keys() | store.time_limited_keys()
    todo = [t for t in planned if t.key not in done]
    wanted = {t.key for t in planned}
    stored = [s.result for s in store.trials() if s.key in wanted and s.key in done]
    return todo, stored


class _BenchRun:
    """One invocation's row of `runs` and its counts, kept up to date as trials are stored."""

    def __init__(
        self,
        store: ResultStore,
        spec: BenchSpec,
        planned: int,
        skipped: int,
        share: PerceptionShare | None = None,
    ):
        self.store, self.spec, self.share = store, spec, share
        self.info = provenance()
        self.run_id = store.start_run(spec.arguments(), self.info)
        self.config_json = spec.config.canonical_json()
        self.counts = {"planned": planned, "skipped": skipped, "ran": 0, "errors": 0}
        self.time_limited = 0

    def store_all(self, executor, planned, todo, stored, observer: BenchObserver) -> None:
        keys = {t.request: t.key for t in todo}
        shares = _ShareCounts(self.share, [t.request for t in todo])
        status = "failed"
        try:
            observer.started(planned, stored)
            for request, result in executor.run([t.request for t in todo]):
                self._add(keys[request], result)
                shares.finished(request)
                observer.finished(keys[request], result)
            status = "finished"
        except BaseException as exc:
            status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
            raise
        finally:
            observer.stopped()
            self.store.update_run(self.run_id, **self.counts, status=status)

    def _add(self, key: TrialKey, result: TrialResult) -> None:
        self.store.add(
            key,
            result,
            git_revision=str(self.info["git_revision"]),
            versions=self.info["versions"],  # type: ignore[arg-type]
            run_id=self.run_id,
            replace=self.spec.retry_errors,
            config=self.config_json,
        )
        self.counts["ran"] += 1
        self.counts["errors"] += result.ended is TrialEnd.ERROR
        self.time_limited += result.status == WALL_CLOCK_LIMIT
        self.store.update_run(self.run_id, **self.counts)


def _pictures_for(
    spec: BenchSpec, planned: Sequence[PlannedTrial], todo: Sequence[PlannedTrial]
) -> BenchPictures | None:
    """The trial function that writes the requested pictures (None: none wanted), with the
    folders they go to created now (InputError before any trial runs)."""
    if not (spec.videos or spec.figures):
        return None
    wanted = (("videos", spec.videos), ("study_videos", spec.videos), ("figures", spec.figures))
    kinds = [k for k, want in wanted if want]
    for scene in sorted({t.key.scene for t in todo}):
        for kind in kinds:
            output_dir(spec.out / kind / slug(scene), "--out")
    keys = {
        (t.request.scene, t.request.method): (t.key.scene, t.key.costs, t.key.config_hash)
        for t in planned
    }
    return BenchPictures(spec.out, spec.videos, spec.figures, keys)


@dataclass(frozen=True)
class BenchTrial:
    """The trial function of a bench run: `run_trial` with the run's pictures and its
    perception share (picklable: the pool ships it to workers)."""

    pictures: BenchPictures | None
    share: PerceptionShare | None

    def __call__(self, request: TrialRequest) -> TrialResult:
        from impact.eval.trial import run_trial

        files = self.pictures.files_for(request) if self.pictures else None
        return run_trial(request, files, self.share)

    def abandoned(self, request: TrialRequest) -> None:
        if self.pictures is not None:
            self.pictures.abandoned(request)


def _share_for(spec: BenchSpec, executor_factory) -> PerceptionShare | None:
    """The run's perception share, emptied of anything an earlier run left (None: off)."""
    if not spec.share_perception or spec.executor != "local" or executor_factory is not None:
        return None
    share = PerceptionShare(spec.out / SHARE_DIR)
    share.clear()
    return share


class _ShareCounts:
    """How many trials of each share key are still to run; an entry is removed from the
    share folder when its last trial finishes (so a few entries exist at a time)."""

    def __init__(self, share: PerceptionShare | None, requests: Sequence[TrialRequest]):
        self.share = share
        self.left: dict[str, int] = {}
        self.key: dict[TrialRequest, str] = {}
        if share is None:
            return
        for r in requests:
            k = share.key_for(r.scene, r.seed, r.config)
            self.key[r] = k
            self.left[k] = self.left.get(k, 0) + 1

    def finished(self, request: TrialRequest) -> None:
        if self.share is None:
            return
        k = self.key[request]
        self.left[k] -= 1
        if not self.left[k]:
            self.share.remove(k)


def _executor_for(
    spec: BenchSpec, trial_fn: BenchTrial | None = None
) -> Callable[[], TrialExecutor]:
    return lambda: make_executor(
        spec.executor,
        spec.workers,
        spec.address,
        trial_fn=trial_fn,
        time_limit_s=spec.trial_time_limit_s,
    )
