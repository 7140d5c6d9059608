"""Whole trials on real PyBullet: the same seed gives the same plan and the same metrics."""

from __future__ import annotations

import math

import pytest

from impact.eval.result import TrialEnd, TrialRequest
from impact.eval.trial import run_trial
from impact.robot.kinematics import planar_reach_between_m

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


def test_closed_loop_observes_again_after_its_push_and_goes_on(descent_off):
    """walled_cup's plan (without the checked last descent, which flies over the bag)
    pushes the bag of chips once. In closed loop the trial stops after that push, backs
    off, observes, and (the bag landing where predicted) goes on with the same plan: the
    executed primitives are the open-loop plan's, nothing is re-planned, and the same seed
    gives the same trial."""
    request = TrialRequest(scene="walled_cup", method="impact_replan", seed=0, config=descent_off)
    a = run_trial(request)
    assert a.error is None and a.status == "found"
    kinds = [p["kind"] for p in a.primitives]
    assert "push" in kinds
    assert not any("do not split" in w for w in a.warnings)
    assert a.stage_times_s["replan_perception"] > 0
    assert a.ended is TrialEnd.REACHED and a.reach_target
    assert not any("re-planned" in w for w in a.warnings)
    open_loop = run_trial(
        TrialRequest(scene="walled_cup", method="impact", seed=0, config=descent_off)
    )
    assert a.primitives == open_loop.primitives
    b = run_trial(request)
    assert a.model_dump(exclude=TIMING) == b.model_dump(exclude=TIMING)


def test_a_start_next_to_the_robot_base_plans_and_reaches(tmp_path):
    """x = 0.21 m, inside the workspace: the hand would reach off the map there, so the
    plan begins with a transit to a free descent point, and the trial reaches the target."""
    from impact.scene.loader import library_dir

    text = (library_dir() / "pitcher_mug.yaml").read_text()
    path = tmp_path / "near_base.yaml"
    path.write_text(text.replace("name: pitcher_mug", "name: near_base") + "start: [0.21, 0, 0]\n")
    # The arm holds the tool all the way down from the start height to either travel
    # height only this far from the base axis (0.2665 m; the descent point was 0.244 m off
    # the axis before the planners knew the arm's reach, and such a trial stalled there).
    nearest = planar_reach_between_m(0.04, 0.30)[0]
    for method in ("impact", "cf_astar"):
        r = run_trial(TrialRequest(scene=str(path), method=method, seed=0))
        assert r.status == "found", (method, r.plan_message)
        assert r.primitives[0]["kind"] == "transit"
        assert math.hypot(*r.primitives[0]["end"]) >= nearest
        assert r.ended is TrialEnd.REACHED


def test_a_trial_without_a_plan_says_why():
    r = run_trial(TrialRequest(scene="walled_soup", method="cf_astar", seed=0))
    assert r.status == "no_path" and r.ended is TrialEnd.NO_PLAN
    assert r.plan_message


def test_a_rehearsed_trial_times_its_rehearsal_as_planning():
    """`impact_rehearse` on pitcher_mug (seed 0): the plan is rehearsed once or more, the
    stage is timed and counted in the planning time, and the trial runs to the end."""
    r = run_trial(TrialRequest(scene="pitcher_mug", method="impact_rehearse", seed=0))
    assert r.error is None and r.status == "found"
    stages = r.stage_times_s
    assert stages["rehearse"] > 0.05  # a PyBullet world built and the plan run in it
    # planning = the first plan + the rehearsals with their re-plans; the two clocks differ
    # by the stages' own bookkeeping, far less than the rehearsal they would otherwise lack
    total = stages["plan"] + stages["rehearse"]
    assert r.planning_time_s == pytest.approx(total, abs=stages["rehearse"] / 2)
    assert r.ended in (TrialEnd.REACHED, TrialEnd.MISSED, TrialEnd.STUCK)
