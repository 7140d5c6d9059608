"""The numbers of the paper's Fig. 9: per method pair, how often each side was preferred.

Each pair is a method with provider costs (A, the left of the bar) and its collision-free
counterpart (B, the right); its answers are counted as A preferred, B preferred, cannot
decide. The test asks whether A and B are preferred equally often among the decided
answers: a two-sided exact binomial test of k = A's count in n = A's + B's, p = 1/2.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from impact.study.store import AnswerRow

RELATIVE_TOLERANCE = 1 + 1e-7  # outcomes this close to the observed one count as as likely


def binomial_test(k: int, n: int, p: float = 0.5) -> float:
    """Two-sided exact binomial test: the probability under Binomial(n, p) of an outcome no
    more likely than k (the "minlike" method of R's binom.test and SciPy's binomtest)."""
    if n < 0 or not 0 <= k <= n:
        raise ValueError(f"binomial test: need 0 <= k <= n, got k={k}, n={n}")
    if not 0.0 < p < 1.0:
        raise ValueError(f"binomial test: p must be in (0, 1), got {p}")
    if n == 0:
        return 1.0
    log_p, log_q = math.log(p), math.log1p(-p)

    def pmf(i: int) -> float:
        log_comb = math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1)
        return math.exp(log_comb + i * log_p + (n - i) * log_q)

    observed = pmf(k) * RELATIVE_TOLERANCE
    return min(1.0, math.fsum(q for q in map(pmf, range(n + 1)) if q <= observed))


@dataclass(frozen=True)
class PairTally:
    """One bar of Fig. 9: the answers to the questions of one method pair."""

    method_a: str  # provider costs: the left of the bar
    method_b: str  # its collision-free counterpart: the right
    costs: str  # the cost provider method A used
    a_preferred: int
    b_preferred: int
    undecided: int

    @property
    def answers(self) -> int:
        return self.a_preferred + self.b_preferred + self.undecided

    @property
    def decided(self) -> int:
        return self.a_preferred + self.b_preferred

    @property
    def p_value(self) -> float | None:
        """Two-sided exact binomial test on the decided answers; None when there are none."""
        if self.decided == 0:
            return None
        return binomial_test(self.a_preferred, self.decided)


def tally_pairs(answers: Iterable[AnswerRow]) -> list[PairTally]:
    """Fig. 9's bars, in the paper's method order (Table I), then by name."""
    from impact.eval.methods import GROUPS  # the registry imports every planner: only here

    counts: dict[tuple[str, str, str], list[int]] = {}
    for r in answers:
        c = counts.setdefault((r.method_a, r.method_b, r.costs), [0, 0, 0])
        if r.chosen_method == r.method_a:
            c[0] += 1
        elif r.chosen_method == r.method_b:
            c[1] += 1
        else:
            c[2] += 1
    order = {m: i for i, m in enumerate(GROUPS["all"])}
    keys = sorted(counts, key=lambda k: (order.get(k[0], len(order)), k))
    return [PairTally(*k, *counts[k]) for k in keys]
