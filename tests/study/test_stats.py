"""Fig. 9's numbers: the exact binomial test against SciPy, and the per-pair tallies."""

from __future__ import annotations

import math

import pytest
from scipy.stats import binomtest

from impact.study.chart import preference_chart
from impact.study.stats import PairTally, binomial_test, tally_pairs
from impact.study.store import AnswerRow


def test_the_papers_example_row():
    # Fig. 9's top row: 11 prefer the left method, 6 the right, 3 cannot decide.
    t = PairTally("rrt", "cf_rrt", "offline", 11, 6, 3)
    assert t.decided == 17 and t.answers == 20
    exact = 2 * sum(math.comb(17, i) for i in range(7)) / 2**17  # 2 P(X <= 6) = 0.3323...
    assert t.p_value == pytest.approx(exact, rel=1e-12)


@pytest.mark.parametrize("n", [0, 1, 2, 5, 17, 20, 60, 1001])
@pytest.mark.parametrize("p", [0.5, 0.3, 0.9])
def test_matches_scipy(n: int, p: float):
    for k in sorted({*range(0, n + 1, max(1, n // 25)), n}):
        want = binomtest(k, n, p).pvalue if n else 1.0
        assert binomial_test(k, n, p) == pytest.approx(want, rel=1e-9, abs=1e-300)


def test_symmetric_and_one_for_a_tie():
    assert binomial_test(10, 20) == pytest.approx(1.0)
    assert binomial_test(3, 20) == pytest.approx(binomial_test(17, 20))
    assert binomial_test(0, 10) == pytest.approx(2 / 1024)


@pytest.mark.parametrize(("k", "n", "p"), [(-1, 3, 0.5), (4, 3, 0.5), (1, 3, 0.0), (1, 3, 1.0)])
def test_bad_arguments(k: int, n: int, p: float):
    with pytest.raises(ValueError, match="binomial test"):
        binomial_test(k, n, p)


def row(a: str, b: str, chosen: str | None, left: str | None = None) -> AnswerRow:
    left = left or a
    right = b if left == a else a
    choice = "undecided" if chosen is None else ("left" if chosen == left else "right")
    return AnswerRow(
        "p", 0, "q", "s", 0, "offline", a, b, left, right, choice, chosen, 1.0, None, 0.0, "t"
    )


def test_tallies_count_methods_not_sides_in_the_papers_order():
    answers = [
        row("rrt", "cf_rrt", "rrt", left="rrt"),
        row("rrt", "cf_rrt", "rrt", left="cf_rrt"),  # same method, other side
        row("rrt", "cf_rrt", "cf_rrt", left="cf_rrt"),
        row("rrt", "cf_rrt", None),
        row("impact", "cf_astar", "impact"),
    ]
    tallies = tally_pairs(answers)
    assert tallies == [
        PairTally("rrt", "cf_rrt", "offline", 2, 1, 1),  # Table I order: rrt before impact
        PairTally("impact", "cf_astar", "offline", 1, 0, 0),
    ]
    assert tallies[0].p_value == pytest.approx(1.0)


def test_the_chart_draws_one_bar_per_pair_with_its_counts():
    svg = preference_chart(
        [PairTally("rrt", "cf_rrt", "offline", 11, 6, 3), PairTally("a<b", "c&d", "x", 0, 0, 0)]
    )
    assert svg.startswith("<svg") and svg.endswith("</svg>")
    assert ">11</text>" in svg and ">6</text>" in svg and ">3</text>" in svg
    assert "p = 0.332" in svg
    assert "a&lt;b" in svg and "c&amp;d" in svg and "a<b" not in svg  # escaped
    assert "none decided: no test" in svg
    assert preference_chart([]) == '<p class="empty">No answers yet.</p>'
