"""The rehearsal loop of `impact_rehearse`, with scripted rehearsals (known verdicts)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from impact.eval import rehearsed as module
from impact.planning.config import MotionConfig
from impact.planning.types import PlanResult, PlanStatus, Push, ToolWaypoint
from impact.sim.rollout import ExecutionEnd, ObjectPose, Rollout


class _Maps:
    target = "target"
    high_cost_objects = ("glass",)
    low_cost_objects = ("box", "bag")


START = ToolWaypoint(0.3, 0.0, 0.3, 0.0)


@dataclasses.dataclass(frozen=True)
class _Problem:
    maps: object = dataclasses.field(default_factory=_Maps)
    start: ToolWaypoint = START
    avoid: frozenset = frozenset()
    motion: MotionConfig = dataclasses.field(default_factory=MotionConfig)


def _plan(tag: float) -> PlanResult:
    """A found plan, told apart by its first waypoint's x."""
    wps = (ToolWaypoint(tag, 0.0, 0.3, 0.0), ToolWaypoint(0.5, 0.0, 0.04, 0.0))
    push = Push((0.4, 0.0), (0.45, 0.0), "box", (0.45, 0.0), (1.0, 0.0), (0.05, 0.0), 0.0)
    return PlanResult("impact_rehearse", PlanStatus.FOUND, (push,), wps)


class _Planner:
    def __init__(self, found: bool = True):
        self.asked: list[frozenset] = []
        self.found = found

    def plan(self, problem, rng):
        self.asked.append(problem.avoid)
        if not self.found:
            return PlanResult("impact_rehearse", PlanStatus.NO_PATH, message="enclosed")
        return _plan(0.31 + 0.01 * len(self.asked))


def _rollout(box_dx: float, end: ExecutionEnd, glass_dx: float = 0.0, touched=()) -> Rollout:
    names = ("target", "glass", "box", "bag")
    first = tuple(ObjectPose((0.5, 0.0, 0.05), (0, 0, 0, 1)) for _ in names)
    dx = {"box": box_dx, "glass": glass_dx}
    last = tuple(ObjectPose((0.5 + dx.get(n, 0.0), 0.0, 0.05), (0, 0, 0, 1)) for n in names)
    contact = np.array([[n in touched for n in names]])
    return Rollout(end, 0.01, names, contact, np.zeros((1, 4)), np.array([0.0, 0.01]),
                   (first, last), 2)  # fmt: skip


@dataclasses.dataclass(frozen=True)
class _Hull:
    name: str


@pytest.fixture()
def scripted(monkeypatch):
    """Rehearsals answer from a script, one rollout per call, by the plan's first x."""
    script: dict[float, Rollout] = {}

    def rehearse(hulls, waypoints, start, target, sim):
        return script[round(waypoints[0].x, 2)]

    monkeypatch.setattr(module, "rehearse", rehearse)
    monkeypatch.setattr(module, "perceived_hulls", lambda voxels: (_Hull("target"),))
    return script


def test_a_rehearsal_that_passes_keeps_the_plan(scripted):
    scripted[0.3] = _rollout(0.05, ExecutionEnd.TOUCHED)  # the box lands as predicted
    planner = _Planner()
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert out.plan.waypoints[0].x == 0.3 and planner.asked == [] and out.notes == ()


def test_a_box_that_strays_is_avoided_by_the_next_plan(scripted):
    """The box ends 15 cm off its predicted 5 cm and the gripper is stuck: the A* plans
    again with the box fixed; that plan's rehearsal passes and it is the one that runs."""
    scripted[0.3] = _rollout(0.20, ExecutionEnd.STUCK)
    scripted[0.32] = _rollout(0.05, ExecutionEnd.TOUCHED)
    planner = _Planner()
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert planner.asked == [frozenset({"box"})]
    assert out.plan.waypoints[0].x == 0.32
    assert out.notes[0].startswith("rehearsal 1 failed: ended stuck, 'box' 15.0 cm off")


def test_with_no_plan_around_it_the_first_plan_runs(scripted):
    scripted[0.3] = _rollout(0.20, ExecutionEnd.STUCK)
    planner = _Planner(found=False)
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert out.plan.waypoints[0].x == 0.3
    assert out.notes[-1] == "no rehearsed plan passed; ran the first plan"


def test_a_guarded_object_moved_with_no_stray_avoids_what_the_gripper_touched(scripted):
    """The box lands as predicted but the glass moves 5 cm: nothing strayed, so the bag,
    which the gripper touched, is avoided next; that plan passes."""
    scripted[0.3] = _rollout(0.05, ExecutionEnd.TOUCHED, glass_dx=0.05, touched=("bag",))
    scripted[0.32] = _rollout(0.05, ExecutionEnd.TOUCHED)
    planner = _Planner()
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert planner.asked == [frozenset({"bag"})] and out.plan.waypoints[0].x == 0.32
    assert "'glass' moved 5.0 cm" in out.notes[0]


def test_after_the_last_rehearsal_fails_the_first_plan_runs(scripted):
    """Three rehearsals, each straying a different way (box, then bag touched): two
    re-plans, then the first plan runs."""
    scripted[0.3] = _rollout(0.20, ExecutionEnd.STUCK)
    scripted[0.32] = _rollout(0.05, ExecutionEnd.STUCK, touched=("bag",))
    scripted[0.33] = _rollout(0.05, ExecutionEnd.STUCK, touched=("bag",))
    planner = _Planner()
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert planner.asked == [frozenset({"box"}), frozenset({"box", "bag"})]
    assert out.plan.waypoints[0].x == 0.3
    assert [n.split(":")[0] for n in out.notes] == [
        "rehearsal 1 failed",
        "rehearsal 2 failed",
        "rehearsal 3 failed",
        "no rehearsed plan passed; ran the first plan",
    ]


def test_without_a_perceived_target_nothing_is_rehearsed(scripted, monkeypatch):
    monkeypatch.setattr(module, "perceived_hulls", lambda voxels: (_Hull("box"),))
    planner = _Planner()
    out = module.rehearsed_plan(_Problem(), _plan(0.3), planner, None, None, None)
    assert out.plan.waypoints[0].x == 0.3 and planner.asked == []
    assert out.notes == ("no rehearsal: the target has no perceived shape; ran the plan",)
