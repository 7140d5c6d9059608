"""95 % intervals clustered by scene, and the paired comparison of two methods.

A method's trials are scenes x seeds, and a seed only jitters poses by millimetres, so the
trials of one scene are strongly correlated (`by_scene.csv` is mostly 0 or 1). The sampling
unit is the scene: these intervals come from a percentile bootstrap over scenes (Efron &
Tibshirani, *An Introduction to the Bootstrap*, 1993, Ch. 13; the cluster bootstrap of
Field & Welsh, JRSS-B 69(3), 2007). Each resample draws as many scenes as there are, with
replacement, keeps every trial of a drawn scene, and recomputes the ratio estimate
Σ successes / Σ trials, so the point estimate is the pooled rate the table reports.

Decisions:
- a seeded percentile bootstrap (`BOOTSTRAP_RESAMPLES` resamples, a fresh
  `numpy.random.Generator(PCG64(BOOTSTRAP_SEED))` per interval), not BCa, so an interval
  depends only on its own data (not on which other methods were run) and a report rebuilds
  byte for byte; BCa's jackknife is undefined when every scene has the same rate;
- one scene gives no interval (`IntervalStatus.ONE_SCENE`): the between-scene spread is
  unknown, and a bootstrap of one cluster would print a false [p, p];
- the interval reflects only the scenes' spread: when every scene has the same rate it is
  (nearly) a point, and with few scenes (< ~10) a percentile interval is too narrow.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000  # scene resamples per interval
BOOTSTRAP_SEED = 15  # PCG64 seed of every interval's generator (issue 15)
CONFIDENCE = 0.95


class IntervalStatus(StrEnum):
    OK = "ok"
    ONE_SCENE = "one_scene"  # between-scene spread unknown: no interval
    NO_SCENE = "no_scene"  # nothing to estimate (no trials, or no shared ones)


@dataclass(frozen=True)
class ClusteredInterval:
    """A ratio Σ numerator / Σ trials over scenes with its 95 % scene-bootstrap interval.

    `estimate`, `low`, `high` are in the ratio's units (a rate in 0..1, a difference of rates
    in -1..1); `low` and `high` are NaN unless `status` is OK.
    """

    estimate: float
    low: float
    high: float
    scenes: int  # clusters the interval rests on
    status: IntervalStatus
    resamples: int = BOOTSTRAP_RESAMPLES  # drawn; 0 when there is no interval
    seed: int = BOOTSTRAP_SEED

    @property
    def defined(self) -> bool:
        return self.status is IntervalStatus.OK

    def describe(self, scale: float = 1.0, digits: int = 1) -> str:
        """`[low, high]` times `scale`, or why there is none ("n/a: one scene")."""
        if self.status is IntervalStatus.ONE_SCENE:
            return "n/a: one scene"
        if self.status is IntervalStatus.NO_SCENE:
            return "n/a: no scenes"
        return f"[{scale * self.low:.{digits}f}, {scale * self.high:.{digits}f}]"


def cluster_bootstrap(
    numerators: np.ndarray,
    trials: np.ndarray,
    *,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
    confidence: float = CONFIDENCE,
) -> ClusteredInterval:
    """Percentile bootstrap over scenes of Σ numerators / Σ trials.

    numerators, trials: shape (scenes,), one entry per scene (successes, or the difference of
    two methods' successes, and the trials they come from); every trial count > 0.
    """
    num = np.asarray(numerators, dtype=float)
    n = np.asarray(trials, dtype=float)
    if num.shape != n.shape or num.ndim != 1:
        raise ValueError(f"numerators {num.shape} and trials {n.shape}: want two equal (scenes,)")
    if np.any(n <= 0):
        raise ValueError("every scene needs at least one trial")
    scenes = len(n)
    if scenes == 0:
        return ClusteredInterval(np.nan, np.nan, np.nan, 0, IntervalStatus.NO_SCENE, 0, seed)
    estimate = float(num.sum() / n.sum())
    if scenes == 1:
        return ClusteredInterval(estimate, np.nan, np.nan, 1, IntervalStatus.ONE_SCENE, 0, seed)
    rng = np.random.Generator(np.random.PCG64(seed))
    drawn = rng.integers(0, scenes, size=(resamples, scenes))
    ratios = num[drawn].sum(axis=1) / n[drawn].sum(axis=1)
    alpha = (1.0 - confidence) / 2
    low, high = np.quantile(ratios, [alpha, 1.0 - alpha])
    # A percentile interval need not hold the estimate by rounding alone; it always should.
    low, high = min(float(low), estimate), max(float(high), estimate)
    return ClusteredInterval(estimate, low, high, scenes, IntervalStatus.OK, resamples, seed)


def clustered_rate_interval(outcomes: Mapping[str, list[bool]]) -> ClusteredInterval:
    """The success rate over all trials with its 95 % interval clustered by scene.

    outcomes: scene -> one success flag per trial of that scene (errors are False).
    """
    scenes = sorted(s for s, v in outcomes.items() if v)
    k = np.array([sum(outcomes[s]) for s in scenes], dtype=float)
    n = np.array([len(outcomes[s]) for s in scenes], dtype=float)
    return cluster_bootstrap(k, n)


@dataclass(frozen=True)
class PairedComparison:
    """`reference` against `method` over the (scene, seed) trials both have.

    `interval.estimate` is the mean per-scene difference in success rate (reference minus
    method, -1..1), each scene weighted by its paired trials: with the same seeds on every
    scene it is the plain mean over scenes, and always the difference of the two success
    rates over the paired trials. A scene is won when the reference succeeded in more of its
    paired trials, lost when in fewer, tied when equal.
    """

    reference: str
    method: str
    trials: int  # paired (scene, seed) trials
    interval: ClusteredInterval
    won: int
    lost: int
    tied: int

    @property
    def scenes(self) -> int:
        return self.won + self.lost + self.tied


def paired_comparison(
    reference: str,
    method: str,
    reference_outcomes: Mapping[tuple[str, int], bool],
    method_outcomes: Mapping[tuple[str, int], bool],
) -> PairedComparison:
    """Compare two methods' successes, keyed by (scene, seed), over the keys both have."""
    shared = sorted(reference_outcomes.keys() & method_outcomes.keys())
    per_scene: dict[str, list[int]] = {}  # scene -> [reference successes, method's, trials]
    for scene, seed in shared:
        counts = per_scene.setdefault(scene, [0, 0, 0])
        counts[0] += bool(reference_outcomes[scene, seed])
        counts[1] += bool(method_outcomes[scene, seed])
        counts[2] += 1
    rows = [per_scene[s] for s in sorted(per_scene)]
    diff = np.array([a - b for a, b, _ in rows], dtype=float)
    n = np.array([t for _, _, t in rows], dtype=float)
    return PairedComparison(
        reference=reference,
        method=method,
        trials=len(shared),
        interval=cluster_bootstrap(diff, n),
        won=sum(a > b for a, b, _ in rows),
        lost=sum(a < b for a, b, _ in rows),
        tied=sum(a == b for a, b, _ in rows),
    )
