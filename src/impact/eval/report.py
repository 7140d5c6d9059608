"""The tables and figure of a bench run, computed from its results database alone.

Writes, beside `results.sqlite`: `table.md` / `table.csv` (the paper's Table I, one row per
method), `ablation.md` / `ablation.csv` (Table II, when a `*_samecost` method was run),
`by_scene.csv` (success rate, scene x method) and `success.png` (success rate per method
with 95% Wilson intervals). Statistics (docs/architecture.md, "Benchmark runs"):

- a method's trials are all its stored trials for the chosen cost provider, errors and
  trials stopped at the wall-clock limit included; reach and success rates are over all of
  them (an error or a wall-clock stop is a failure);
- path cost, contact duration and unsafe displacement are means over the trials that ran
  to their end (`TrialResult.measured`: not errors, not stopped at the wall-clock limit);
  unsafe displacement per trial is the largest of its unsafe objects';
- the success interval is Wilson's score interval at 95 % (z = 1.959964), which treats the
  trials as independent; beside it, a 95 % interval clustered by scene (`eval/intervals.py`:
  a seeded percentile bootstrap over scenes), since a scene's seeds are strongly correlated;
- when `impact` has rows, `table.md` has a "Paired comparison" section and `paired.csv` one
  row per other method: over the (scene, seed) trials both have, the mean per-scene
  difference in success, its scene-clustered interval, and the scenes won / lost / tied.

When trials have figures (`bench --figures`), `table.md` ends with a "Failed trials"
section: every reported trial that did not succeed and has a figure, linked relative to
the run folder.

The report only reads `results.sqlite` (opened read-only); `--costs` must name a provider
some stored trial used.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from impact.errors import PATH_CHARS, InputError, literal
from impact.eval.artifacts import artifact_path
from impact.eval.intervals import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    ClusteredInterval,
    PairedComparison,
    clustered_rate_interval,
    paired_comparison,
)
from impact.eval.methods import GROUPS, METHODS, CostSource
from impact.eval.result import WALL_CLOCK_LIMIT, TrialEnd, TrialResult
from impact.eval.selection import choose_config, choose_costs, select_trials, summarise_config
from impact.eval.store import DB_NAME, ResultStore, StoredTrial

Z95 = 1.959963984540054  # standard normal quantile at 0.975
TABLE_COLUMNS = (
    "method",
    "trials",
    "reach_rate",
    "path_cost",
    "contact_duration",
    "unsafe_displacement",
    "success_rate",
    "success_ci_low",
    "success_ci_high",
    "scenes",
    "success_cluster_lo",
    "success_cluster_hi",
)
PAIRED_REFERENCE = "impact"
PAIRED_COLUMNS = (
    "reference",
    "method",
    "paired_trials",
    "scenes",
    "success_difference",
    "difference_cluster_lo",
    "difference_cluster_hi",
    "scenes_won",
    "scenes_lost",
    "scenes_tied",
)
ABLATION_PAIRS = (  # (planner as the paper names it, provider-cost method, same-cost method)
    ("RRT", "rrt", "rrt_samecost"),
    ("RRT*", "rrtstar", "rrtstar_samecost"),
    ("A*", "impact", "impact_samecost"),
)
PLANNER_NAMES = {
    "cf_rrt": "RRT",
    "cf_rrtstar": "RRT*",
    "cf_astar_nodir": "A* w/o direction",
    "cf_astar": "A*",
    "rrt": "RRT",
    "rrtstar": "RRT*",
    "astar_nodir": "A* w/o direction",
    "impact": "A* (IMPACT)",
    "rrt_samecost": "RRT",
    "rrtstar_samecost": "RRT*",
    "impact_samecost": "A* (IMPACT)",
    "lapp": "LAPP",
}
CATEGORIES = {
    CostSource.NONE: "Collision-free",
    CostSource.PROVIDER: "Object costs",
    CostSource.ZERO: "Same cost for all",
    CostSource.INSTRUCTION: "Language instruction",
}
CATEGORY_COLOURS = {  # the bars of success.png, by Table I category
    "Collision-free": "#9e9e9e",
    "Object costs": "#1f77b4",
    "Same cost for all": "#ff7f0e",
    "Language instruction": "#9467bd",
    "Other": "#2ca02c",
}
REPORT_FILES = (
    "table.md",
    "table.csv",
    "ablation.md",
    "ablation.csv",
    "by_scene.csv",
    "paired.csv",
)
FIGURE_FILE = "success.png"


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval for a binomial proportion; (0, 1) when n is 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends, no rounding
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


@dataclass(frozen=True)
class MethodRow:
    """One row of Table I. Rates in 0..1; unsafe displacement in metres; NaN: no trial ran."""

    method: str
    trials: int  # stored trials, errors included
    errors: int
    time_limited: int  # stopped at the wall-clock limit (failures, out of the means)
    reach_rate: float
    path_cost: float
    contact_duration: float  # seconds
    unsafe_displacement: float  # metres
    success_rate: float
    success_ci_low: float
    success_ci_high: float
    success_clustered: ClusteredInterval  # 95 %, bootstrap over scenes (eval/intervals.py)

    @property
    def scenes(self) -> int:
        return self.success_clustered.scenes

    @property
    def category(self) -> str:
        m = METHODS.get(self.method)
        return CATEGORIES[m.costs] if m else "Other"

    @property
    def label(self) -> str:
        return PLANNER_NAMES.get(self.method, self.method)


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else math.nan


def method_row(method: str, results: Sequence[TrialResult]) -> MethodRow:
    """Table I's numbers for one method's trials."""
    n = len(results)
    ran = [r for r in results if r.measured]
    successes = sum(r.success for r in results)
    low, high = wilson_interval(successes, n)
    by_scene: dict[str, list[bool]] = {}
    for r in results:
        by_scene.setdefault(r.scene, []).append(r.success)
    return MethodRow(
        method=method,
        trials=n,
        errors=sum(r.ended is TrialEnd.ERROR for r in results),
        time_limited=sum(r.status == WALL_CLOCK_LIMIT for r in results),
        reach_rate=sum(r.reach_target for r in results) / n if n else math.nan,
        path_cost=_mean([r.path_cost for r in ran]),
        contact_duration=_mean([r.contact_duration for r in ran]),
        unsafe_displacement=_mean([r.unsafe_displacement for r in ran]),
        success_rate=successes / n if n else math.nan,
        success_ci_low=low,
        success_ci_high=high,
        success_clustered=clustered_rate_interval(by_scene),
    )


def method_order(methods: Iterable[str]) -> list[str]:
    """The paper's order (Table I, then the ablation), then any others by name."""
    present = set(methods)
    known = [m for m in GROUPS["all"] if m in present]
    return known + sorted(present - set(known))


@dataclass(frozen=True)
class Report:
    """A report's numbers and where they were written."""

    out: Path
    costs: str
    config: str  # the config id of every trial in the tables (`eval.trial_config.config_id`)
    trials: tuple[StoredTrial, ...]
    rows: tuple[MethodRow, ...]
    files: tuple[Path, ...]


def build_rows(trials: Sequence[StoredTrial]) -> list[MethodRow]:
    by_method: dict[str, list[TrialResult]] = {}
    for t in trials:
        by_method.setdefault(t.key.method, []).append(t.result)
    return [method_row(m, by_method[m]) for m in method_order(by_method)]


def _num(x: float, digits: int = 6) -> str:
    return "" if math.isnan(x) else f"{x:.{digits}f}"


def _pct(x: float) -> str:
    return "–" if math.isnan(x) else f"{100 * x:.2f}%"


def _fixed(x: float, digits: int = 2) -> str:
    return "–" if math.isnan(x) else f"{x:.{digits}f}"


def _csv(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def table_csv(rows: Sequence[MethodRow]) -> str:
    """DESIGN.md's table.csv: rates in 0..1, contact in seconds, unsafe displacement in m."""
    return _csv(
        TABLE_COLUMNS,
        (
            [
                r.method,
                r.trials,
                _num(r.reach_rate),
                _num(r.path_cost),
                _num(r.contact_duration),
                _num(r.unsafe_displacement),
                _num(r.success_rate),
                _num(r.success_ci_low),
                _num(r.success_ci_high),
                r.scenes,
                _num(r.success_clustered.low),
                _num(r.success_clustered.high),
            ]
            for r in rows
        ),
    )


def _success_cell(r: MethodRow) -> str:
    if r.trials == 0:
        return "–"
    return f"{_pct(r.success_rate)} [{100 * r.success_ci_low:.1f}, {100 * r.success_ci_high:.1f}]"


def _clustered_cell(r: MethodRow) -> str:
    return "–" if r.trials == 0 else r.success_clustered.describe(scale=100)


def paired_comparisons(
    trials: Sequence[StoredTrial], reference: str = PAIRED_REFERENCE
) -> list[PairedComparison]:
    """`reference` against every other method present, in the paper's order; [] without it."""
    outcomes: dict[str, dict[tuple[str, int], bool]] = {}
    for t in trials:
        outcomes.setdefault(t.key.method, {})[t.key.scene, t.key.seed] = t.result.success
    if reference not in outcomes:
        return []
    return [
        paired_comparison(reference, m, outcomes[reference], outcomes[m])
        for m in method_order(outcomes)
        if m != reference
    ]


def _signed_pp(x: float) -> str:
    return "–" if math.isnan(x) else f"{100 * x:+.1f}"


def paired_md(comparisons: Sequence[PairedComparison]) -> list[str]:
    """The "Paired comparison" section of table.md; none without comparisons."""
    if not comparisons:
        return []
    reference = comparisons[0].reference
    lines = [
        "",
        f"## Paired comparison: `{reference}` vs. each other method",
        "",
        f"Over the (scene, seed) trials both methods have: the difference in success rate "
        f"(`{reference}` minus the other, in percentage points), the mean of the per-scene "
        "differences weighted by each scene's paired trials; its 95% interval clustered by "
        f"scene ({_bootstrap_words()}); and the scenes where `{reference}` succeeded in more "
        "(won), fewer (lost) or as many (tied) of the paired trials.",
        "",
        "| Method | Id | Paired trials | Scenes | Difference (pp) | 95% CI, by scene "
        "| Won | Lost | Tied |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for c in comparisons:
        cells = [
            PLANNER_NAMES.get(c.method, c.method),
            f"`{c.method}`",
            str(c.trials),
            str(c.scenes),
            _signed_pp(c.interval.estimate),
            c.interval.describe(scale=100) if c.trials else "n/a: no shared trials",
            str(c.won),
            str(c.lost),
            str(c.tied),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def paired_csv(comparisons: Sequence[PairedComparison]) -> str:
    """paired.csv: differences of success rates in -1..1 (reference minus method)."""
    return _csv(
        PAIRED_COLUMNS,
        (
            [
                c.reference,
                c.method,
                c.trials,
                c.scenes,
                *map(_num, (c.interval.estimate, c.interval.low, c.interval.high)),
                c.won,
                c.lost,
                c.tied,
            ]
            for c in comparisons
        ),
    )


def _bootstrap_words() -> str:
    return (
        f"percentile bootstrap over scenes, {BOOTSTRAP_RESAMPLES:,} resamples, "
        f"seed {BOOTSTRAP_SEED}; n/a with one scene"
    )


def _provenance_lines(trials: Sequence[StoredTrial], costs: str) -> list[str]:
    scenes = sorted({t.key.scene for t in trials})
    revisions = sorted({t.git_revision for t in trials})
    hashes = {(t.key.scene, t.key.method, t.key.config_hash) for t in trials}
    pairs = {(t.key.scene, t.key.method) for t in trials}
    lines = [
        f"{len(trials)} trials on {len(scenes)} scene(s): {', '.join(scenes)}.",
        f"Cost provider: `{costs or 'none'}`. Git revision(s): {', '.join(revisions)}.",
    ]
    stopped = sum(t.result.status == WALL_CLOCK_LIMIT for t in trials)
    if stopped:
        lines.append(
            f"{stopped} trial(s) stopped at the wall-clock limit (`--trial-time-limit`): "
            "counted as failures, left out of the means."
        )
    if len(hashes) > len(pairs):
        lines.append(
            "**Warning:** some (scene, method) pairs mix trials of several configurations "
            "(config hashes); rerun into a new folder for a clean table."
        )
    return lines


def failed_figures(out: Path, trials: Sequence[StoredTrial]) -> list[tuple[StoredTrial, str]]:
    """(trial, figure path relative to `out`) for each failed trial whose figure exists."""
    found = []
    for t in trials:
        if t.result.success:
            continue
        figure = artifact_path(out, "figures", t.key)
        if figure.is_file():
            found.append((t, figure.relative_to(out).as_posix()))
    return found


def failed_trials_md(figures: Sequence[tuple[StoredTrial, str]]) -> list[str]:
    """The "Failed trials" section: one line per failed trial with its figure's link."""
    if not figures:
        return []
    lines = ["", "## Failed trials", ""]
    for t, link in figures:
        r = t.result
        why = r.ended.value + (f" ({r.status})" if r.status != "found" else "")
        if r.ended is TrialEnd.REACHED:
            why += ", " + ", ".join(_why_not_success(r))
        lines.append(
            f"- `{t.key.scene}` / `{t.key.method}` / seed {t.key.seed}: {why}: [figure]({link})"
        )
    return lines


def _why_not_success(r: TrialResult) -> list[str]:
    """Which success condition a trial that reached its target failed (paper Sec. V-D)."""
    from impact.eval.metrics import MAX_CONTACT_S, MAX_PATH_COST, MAX_UNSAFE_DISPLACEMENT_M

    out = []
    if r.path_cost >= MAX_PATH_COST:
        out.append(f"path cost {r.path_cost:g}")
    if r.contact_duration >= MAX_CONTACT_S:
        out.append(f"contact {r.contact_duration:.1f} s")
    if r.unsafe_displacement >= MAX_UNSAFE_DISPLACEMENT_M:
        out.append(f"unsafe object moved {100 * r.unsafe_displacement:.1f} cm")
    return out or ["not a success"]


def table_md(
    rows: Sequence[MethodRow],
    trials: Sequence[StoredTrial],
    costs: str,
    figures: Sequence[tuple[StoredTrial, str]] = (),
    comparisons: Sequence[PairedComparison] = (),
    config_lines: Sequence[str] = (),
) -> str:
    """Table I as Markdown: rates in %, contact in s, unsafe displacement in cm; then the
    paired comparison (`paired_comparisons`) and the failed trials' figures
    (`failed_figures`), when there are any."""
    lines = [
        "# Benchmark results",
        "",
        *_provenance_lines(trials, costs),
        *config_lines,
        "",
        "Units: unsafe displacement in **cm** here (table.csv has it in metres), contact "
        "duration in seconds. Path cost sums the scenes' *reference* costs of touched objects "
        "for every method. Path cost, contact duration and unsafe displacement are means over "
        "the trials that ran; error trials are counted in Trials and as failures in the rates. "
        "Success: in brackets the 95% Wilson interval, which treats every trial as "
        "independent; beside it the 95% interval clustered by scene, which treats the scene as "
        f"the unit, since a scene's seeds only jitter poses ({_bootstrap_words()}); it rests "
        "on the number of scenes in the Scenes column. Quote the clustered one.",
        "",
        "| Category | Method | Id | Trials | Errors | Reach target | Path cost "
        "| Contact duration (s) | Unsafe displacement (cm) | Success rate [95% Wilson] "
        "| Scenes | 95% CI, by scene |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        cells = [
            r.category,
            r.label,
            f"`{r.method}`",
            str(r.trials),
            str(r.errors),
            _pct(r.reach_rate),
            _fixed(r.path_cost),
            _fixed(r.contact_duration),
            _fixed(100 * r.unsafe_displacement),
            _success_cell(r),
            str(r.scenes),
            _clustered_cell(r),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += paired_md(comparisons)
    lines += failed_trials_md(figures)
    return "\n".join(lines) + "\n"


def ablation(rows: Sequence[MethodRow]) -> list[tuple[str, str, MethodRow]]:
    """Table II: (planner, 'provider costs' | 'same cost for all', row) for pairs that ran."""
    by_method = {r.method: r for r in rows}
    out = []
    for planner, with_costs, same in ABLATION_PAIRS:
        if same not in by_method:
            continue
        if with_costs in by_method:
            out.append((planner, "provider costs", by_method[with_costs]))
        out.append((planner, "same cost for all", by_method[same]))
    return out


def ablation_md(table: Sequence[tuple[str, str, MethodRow]]) -> str:
    lines = [
        "# Ablation: object costs vs. the same cost (0) for every object",
        "",
        "| Planner | Cost | Id | Trials | Success rate [95% CI] |",
        "| --- | --- | --- | ---: | ---: |",
    ]
    for planner, cost, r in table:
        lines.append(f"| {planner} | {cost} | `{r.method}` | {r.trials} | {_success_cell(r)} |")
    return "\n".join(lines) + "\n"


def ablation_csv(table: Sequence[tuple[str, str, MethodRow]]) -> str:
    header = ("planner", "cost", "method", "trials", "success_rate")
    header += ("success_ci_low", "success_ci_high")
    return _csv(
        header,
        (
            (
                p,
                c,
                r.method,
                r.trials,
                *map(_num, (r.success_rate, r.success_ci_low, r.success_ci_high)),
            )
            for p, c, r in table
        ),
    )


def by_scene_csv(trials: Sequence[StoredTrial]) -> str:
    """Success rate (0..1) with scenes as rows and methods as columns; empty: not run."""
    cells: dict[tuple[str, str], list[bool]] = {}
    for t in trials:
        cells.setdefault((t.key.scene, t.key.method), []).append(t.result.success)
    methods = method_order({m for _, m in cells})
    scenes = sorted({s for s, _ in cells})
    return _csv(
        ("scene", *methods),
        (
            [s] + [_num(sum(v) / len(v)) if (v := cells.get((s, m))) else "" for m in methods]
            for s in scenes
        ),
    )


def success_figure(rows: Sequence[MethodRow], path: Path) -> Path:
    """Bars of success rate per method with Wilson 95% error bars (PNG)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    colours = CATEGORY_COLOURS
    fig = Figure(figsize=(0.7 * len(rows) + 3.5, 4.0), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x = list(range(len(rows)))
    err = [
        [r.success_rate - r.success_ci_low for r in rows],
        [r.success_ci_high - r.success_rate for r in rows],
    ]
    rates = [r.success_rate for r in rows]
    ax.bar(x, rates, color=[colours[r.category] for r in rows], yerr=err, capsize=4)
    ax.set_xticks(x, [r.method for r in rows], rotation=30, ha="right")
    ax.set_ylim(0, 1)
    ax.set_ylabel("success rate")
    ax.set_title("Success rate (95% Wilson interval)", fontsize="medium")
    used = [c for c in colours if any(r.category == c for r in rows)]
    handles = [Patch(color=colours[c], label=c) for c in used]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    fig.tight_layout()
    fig.savefig(path)
    return path


def write_report(out: Path, costs: str | None = None, config: str | None = None) -> Report:
    """Rebuild every table and figure of `out` from `out/results.sqlite` (read only)."""
    out = Path(out)
    try:
        is_file = out.exists() and not out.is_dir()
    except OSError as exc:  # a name too long for the file system, and the like
        reason = exc.strerror or exc
        raise InputError(f"{literal(str(out), PATH_CHARS)}: not a usable path ({reason})") from None
    if is_file:
        raise InputError(f"{out}: not a folder (give the --out folder of an `impact bench`)")
    with ResultStore(out / DB_NAME, readonly=True) as store:
        every = store.trials()
        chosen = choose_costs(store, every, costs)
        config_chosen = choose_config(store, every, config)
    trials = select_trials(every, chosen, config_chosen)
    if not trials:
        raise InputError(
            f"{out / DB_NAME}: no finished trials (for costs {chosen!r}, config {config_chosen})"
        )
    config_lines = summarise_config(every, config_chosen).lines()
    rows = build_rows(trials)
    written = []

    def write(name: str, text: str) -> None:
        path = out / name
        path.write_text(text, encoding="utf-8")
        written.append(path)

    comparisons = paired_comparisons(trials)
    figures = failed_figures(out, trials)
    write("table.md", table_md(rows, trials, chosen, figures, comparisons, config_lines))
    write("table.csv", table_csv(rows))
    write("by_scene.csv", by_scene_csv(trials))
    table2 = ablation(rows)
    for name in ("ablation.md", "ablation.csv", "paired.csv"):
        (out / name).unlink(missing_ok=True)  # a stale one from an earlier report
    if comparisons:
        write("paired.csv", paired_csv(comparisons))
    if table2:
        write("ablation.md", ablation_md(table2))
        write("ablation.csv", ablation_csv(table2))
    written.append(success_figure(rows, out / FIGURE_FILE))
    return Report(out, chosen, config_chosen, tuple(trials), tuple(rows), tuple(written))
