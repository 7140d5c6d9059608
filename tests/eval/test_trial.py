"""Whole trials on real PyBullet: the same seed gives the same plan and the same metrics."""

from __future__ import annotations

import pytest

from impact.eval.result import TrialEnd, TrialRequest
from impact.eval.trial import run_trial

TIMING = {"planning_time_s", "stage_times_s"}


@pytest.mark.parametrize("method", ["rrt", "astar_nodir"])
def test_same_seed_same_trial(method):
    request = TrialRequest(scene="pitcher_mug", method=method, seed=2)
    a, b = run_trial(request), run_trial(request)
    assert a.error is None
    assert a.model_dump(exclude=TIMING) == b.model_dump(exclude=TIMING)


def test_a_trial_that_raises_becomes_an_error_record():
    result = run_trial(TrialRequest(scene="no_such_scene", method="impact", seed=0))
    assert result.ended is TrialEnd.ERROR and result.status == "error"
    assert "no_such_scene" in result.error and "\n" not in result.error


def test_closed_loop_observes_again_after_its_push_and_goes_on():
    """walled_cup's plan pushes the bag of chips once. In closed loop the trial stops after
    that push, backs off, observes, re-plans from where the tool is, and goes on: the
    executed primitives start with the first plan's push and the contact log spans both
    parts; the same seed gives the same trial."""
    request = TrialRequest(scene="walled_cup", method="impact_replan", seed=0)
    a = run_trial(request)
    assert a.error is None and a.status == "found"
    kinds = [p["kind"] for p in a.primitives]
    assert "push" in kinds
    assert not any("do not split" in w for w in a.warnings)
    assert a.stage_times_s["replan_perception"] > 0
    assert a.ended is TrialEnd.REACHED and a.reach_target
    open_loop = run_trial(TrialRequest(scene="walled_cup", method="impact", seed=0))
    first_push = kinds.index("push")
    assert a.primitives[: first_push + 1] == open_loop.primitives[: first_push + 1]
    b = run_trial(request)
    assert a.model_dump(exclude=TIMING) == b.model_dump(exclude=TIMING)
