"""Intervals clustered by scene and the paired comparison, on tables with known answers."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from impact.eval.intervals import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    IntervalStatus,
    cluster_bootstrap,
    clustered_rate_interval,
    paired_comparison,
)
from impact.eval.report import wilson_interval, write_report
from impact.eval.result import TrialEnd, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey


def outcomes(rates: dict[str, tuple[int, int]]) -> dict[str, list[bool]]:
    """scene -> (successes, trials) as success flags, successes first."""
    return {s: [i < k for i in range(n)] for s, (k, n) in rates.items()}


def width(interval: tuple[float, float]) -> float:
    return interval[1] - interval[0]


def test_all_or_nothing_scenes_give_a_wider_interval_than_wilson():
    """Issue 15's test: 20 scenes x 20 seeds, half the scenes always succeed, half never."""
    table = outcomes({f"s{i:02d}": (20 if i % 2 else 0, 20) for i in range(20)})
    got = clustered_rate_interval(table)
    wilson = wilson_interval(200, 400)
    assert got.status is IntervalStatus.OK and got.scenes == 20
    assert got.estimate == 0.5
    assert width((got.low, got.high)) > 3 * width(wilson)
    # Every resample is Binomial(20, 1/2) / 20 scenes of rate 1: its 2.5 % and 97.5 %
    # quantiles are 6/20 and 14/20 (P(X <= 5) = 0.021, P(X <= 6) = 0.058).
    assert (got.low, got.high) == pytest.approx((0.30, 0.70), abs=1e-12)


def test_scenes_with_the_same_rate_give_a_narrow_interval():
    """No spread between scenes: the clustered interval shrinks to the rate, Wilson's does not."""
    got = clustered_rate_interval(outcomes({f"s{i}": (10, 20) for i in range(20)}))
    assert got.status is IntervalStatus.OK
    assert (got.low, got.estimate, got.high) == pytest.approx((0.5, 0.5, 0.5), abs=1e-12)
    assert width((got.low, got.high)) < width(wilson_interval(200, 400)) / 10


def test_the_interval_agrees_with_scipys_percentile_bootstrap_over_scenes():
    """Same trials per scene: Σk/Σn is the mean of the scene rates, which scipy can bootstrap."""
    rates = [0, 0.1, 0.3, 0.5, 0.5, 0.6, 0.8, 0.9, 1, 1, 1, 0.2]
    table = outcomes({f"s{i:02d}": (round(10 * r), 10) for i, r in enumerate(rates)})
    got = clustered_rate_interval(table)
    ref = stats.bootstrap(
        (np.array(rates),),
        np.mean,
        method="percentile",
        n_resamples=BOOTSTRAP_RESAMPLES,
        rng=np.random.default_rng(0),
    ).confidence_interval
    assert got.estimate == pytest.approx(np.mean(rates))
    assert (got.low, got.high) == pytest.approx((ref.low, ref.high), abs=0.02)
    assert got.low <= got.estimate <= got.high


def test_one_scene_gives_no_interval_and_none_gives_no_estimate():
    one = clustered_rate_interval(outcomes({"only": (3, 4)}))
    assert one.status is IntervalStatus.ONE_SCENE and one.estimate == 0.75
    assert math.isnan(one.low) and math.isnan(one.high)
    assert one.describe(scale=100) == "n/a: one scene"
    none = cluster_bootstrap(np.array([]), np.array([]))
    assert none.status is IntervalStatus.NO_SCENE and math.isnan(none.estimate)
    with pytest.raises(ValueError, match="at least one trial"):
        cluster_bootstrap(np.array([1.0, 0.0]), np.array([2.0, 0.0]))


def test_the_interval_is_seeded_and_depends_only_on_its_data():
    table = outcomes({"a": (1, 5), "b": (4, 5), "c": (5, 5), "d": (0, 5)})
    first = clustered_rate_interval(table)
    assert first == clustered_rate_interval(dict(reversed(table.items())))
    assert (first.resamples, first.seed) == (BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
    other_seed = cluster_bootstrap(np.array([1.0, 4, 5, 0]), np.full(4, 5.0), seed=1)
    assert other_seed.estimate == first.estimate


def test_paired_counts_on_a_hand_made_table():
    """Per scene, impact's successes vs. the other's over the seeds both ran."""
    impact = {
        ("a", 0): True, ("a", 1): True, ("a", 2): False,  # 2 of 3
        ("b", 0): False, ("b", 1): False,  # 0 of 2
        ("c", 0): True, ("c", 1): False,  # 1 of 2
        ("d", 0): True, ("d", 1): True,  # 2 of 2
        ("only_impact", 0): True,  # the other never ran this scene: not paired
    }  # fmt: skip
    other = {
        ("a", 0): False, ("a", 1): True, ("a", 2): False,  # 1 of 3: impact wins
        ("b", 0): True, ("b", 1): False,  # 1 of 2: impact loses
        ("c", 0): False, ("c", 1): True,  # 1 of 2: tie, though no seed agrees
        ("d", 0): False, ("d", 1): False, ("d", 2): True,  # seed 2 unpaired: impact wins 2-0
    }  # fmt: skip
    got = paired_comparison("impact", "rrt", impact, other)
    assert (got.won, got.lost, got.tied, got.scenes, got.trials) == (2, 1, 1, 4, 9)
    # Σ(impact - other) over the paired trials / their number: (1 - 1 + 0 + 2) / 9.
    assert got.interval.estimate == pytest.approx(2 / 9)
    assert got.interval.status is IntervalStatus.OK and got.interval.scenes == 4
    assert got.interval.low <= 2 / 9 <= got.interval.high
    assert got.interval.low >= -1 and got.interval.high <= 1
    flipped = paired_comparison("rrt", "impact", other, impact)
    assert (flipped.won, flipped.lost, flipped.tied) == (1, 2, 1)
    assert flipped.interval.estimate == pytest.approx(-2 / 9)
    nothing = paired_comparison("impact", "rrt", impact, {("elsewhere", 0): True})
    assert (nothing.trials, nothing.scenes, nothing.interval.status) == (
        0,
        0,
        IntervalStatus.NO_SCENE,
    )


def result(scene: str, method: str, seed: int, success: bool) -> TrialResult:
    ended = TrialEnd.REACHED if success else TrialEnd.NO_PLAN
    return TrialResult(
        scene=scene, method=method, seed=seed, status="found" if success else "no_path",
        ended=ended, reach_target=success, success=success,
    )  # fmt: skip


def store(folder: Path, results: list[TrialResult]) -> Path:
    with ResultStore(folder / DB_NAME) as db:
        for r in results:
            costs = "offline" if r.method == "impact" else ""
            key = TrialKey(r.scene, r.method, r.seed, costs, "h")
            db.add(key, r, git_revision="abc", versions={})
    return folder


def rows(path: Path) -> dict[str, dict[str, str]]:
    with path.open() as f:
        return {r["method"]: r for r in csv.DictReader(f)}


def test_report_shows_both_intervals_and_the_paired_comparison(tmp_path: Path):
    """8 scenes x 5 seeds: impact succeeds always on half the scenes, cf_astar on one."""
    trials = [
        result(f"s{i}", m, seed, ok)
        for i in range(8)
        for seed in range(5)
        for m, ok in (("impact", i < 4), ("cf_astar", i == 0))
    ]
    rep = write_report(store(tmp_path, trials))
    impact = {r.method: r for r in rep.rows}["impact"]
    assert impact.scenes == 8 and impact.success_rate == 0.5
    wilson = (impact.success_ci_low, impact.success_ci_high)
    clustered = (impact.success_clustered.low, impact.success_clustered.high)
    assert width(clustered) > 2 * width(wilson)
    # Binomial(8, 1/2) / 8: quantiles 1/8 and 7/8 (P(X <= 0) = 0.004, P(X <= 1) = 0.035).
    assert clustered == pytest.approx((0.125, 0.875), abs=1e-12)

    table = rows(tmp_path / "table.csv")
    assert table["impact"]["scenes"] == "8"
    assert float(table["impact"]["success_cluster_lo"]) == pytest.approx(0.125, abs=1e-6)
    assert float(table["impact"]["success_cluster_hi"]) == pytest.approx(0.875, abs=1e-6)
    assert float(table["impact"]["success_ci_low"]) == pytest.approx(wilson[0], abs=1e-6)

    md = (tmp_path / "table.md").read_text()
    assert "Wilson" in md and "clustered by scene" in md and f"{BOOTSTRAP_RESAMPLES:,}" in md
    line = next(x for x in md.splitlines() if "`impact`" in x)
    assert [c.strip() for c in line.strip("|").split("|")][-2:] == ["8", "[12.5, 87.5]"]
    assert "## Paired comparison: `impact`" in md
    pair_line = [x for x in md.splitlines() if "`cf_astar`" in x][-1]
    cells = [c.strip() for c in pair_line.strip("|").split("|")]
    assert cells[2:5] == ["40", "8", "+37.5"] and cells[-3:] == ["3", "0", "5"]

    (paired,) = csv.DictReader((tmp_path / "paired.csv").open())
    assert (paired["reference"], paired["method"], paired["paired_trials"]) == (
        "impact",
        "cf_astar",
        "40",
    )
    assert float(paired["success_difference"]) == pytest.approx(0.375, abs=1e-6)
    assert (paired["scenes_won"], paired["scenes_lost"], paired["scenes_tied"]) == ("3", "0", "5")
    lo, hi = float(paired["difference_cluster_lo"]), float(paired["difference_cluster_hi"])
    assert lo <= 0.375 <= hi and hi - lo > 0.3


def test_one_scene_report_says_n_a_and_a_report_without_impact_has_no_comparison(
    tmp_path: Path,
):
    one = tmp_path / "one"
    one.mkdir()
    store(one, [result("s", m, k, k < 2) for m in ("impact", "rrt") for k in (0, 1, 2)])
    write_report(one)
    md = (one / "table.md").read_text()
    assert md.count("n/a: one scene") == 3  # impact's and rrt's rows, and the pair
    assert rows(one / "table.csv")["impact"]["success_cluster_lo"] == ""
    (paired,) = csv.DictReader((one / "paired.csv").open())
    assert paired["scenes_tied"] == "1" and paired["difference_cluster_lo"] == ""

    none = tmp_path / "none"
    none.mkdir()
    (none / "paired.csv").write_text("stale\n")  # from an earlier report
    write_report(store(none, [result(f"s{i}", "rrt", 0, True) for i in range(3)]))
    assert "Paired comparison" not in (none / "table.md").read_text()
    assert not (none / "paired.csv").exists()
