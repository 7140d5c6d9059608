"""Rehearsing a plan among perceived shapes: hulls from voxels, physics with known answers,
and the verdict."""

from __future__ import annotations

import numpy as np
import pytest

from impact.eval.rehearsed import perceived_hulls
from impact.perception.fusion import EMPTY, TABLE, LabelledVoxels
from impact.perception.grid import VoxelGrid
from impact.sim.rehearsal import RehearsalVerdict, rehearse
from impact.sim.rollout import ExecutionEnd, ObjectPose, Rollout
from impact.sim.world import Waypoint

CELL = 0.01
ORIGIN = (0.30, -0.30, 0.0)


def _voxels(boxes: dict[str, tuple[tuple[int, int], tuple[int, int], tuple[int, int]]]):
    """Objects as voxel boxes {name: ((i0, i1), (j0, j1), (k0, k1))} on a 1 cm grid from
    ORIGIN, over one table layer at the bottom (the hulls leave it out)."""
    shape = (60, 60, 30)
    names = (*boxes, TABLE)
    labels = np.full(shape, EMPTY, dtype=np.int16)
    labels[:, :, 0] = names.index(TABLE)
    for k, ((i0, i1), (j0, j1), (k0, k1)) in enumerate(boxes.values()):
        labels[i0:i1, j0:j1, k0:k1] = k
    return LabelledVoxels(VoxelGrid(ORIGIN, CELL, shape), labels, names, {n: 100 for n in names})


def test_a_hull_spans_its_voxels_down_to_the_table():
    """A box of voxels 6 x 6 cells, 8 tall above the table layer (z 0.01-0.09 m): its hull
    reaches 4.5 mm beside the outer voxel centres (x 0.5205-0.5795, y -0.0295-0.0295), from
    the table (z = 0) to its top voxel's top (0.09 m); its centroid is the box's centre."""
    (hull,) = perceived_hulls(_voxels({"box": ((22, 28), (27, 33), (1, 9))}))
    lo, hi = hull.vertices.min(axis=0), hull.vertices.max(axis=0)
    assert lo == pytest.approx((0.5205, -0.0295, 0.0), abs=1e-9)
    assert hi == pytest.approx((0.5795, 0.0295, 0.09), abs=1e-9)
    assert hull.volume_m3 == pytest.approx(0.059 * 0.059 * 0.09, rel=1e-6)
    assert hull.centroid == pytest.approx((0.55, 0.0, 0.045), abs=1e-9)


def test_a_box_resting_on_another_keeps_its_bottom_and_neither_moves():
    """A 4 x 4 cell box whose voxels start at layer 6 on a 6 x 6 one of layers 1-6 (the
    cameras label the shared layer for both): the upper hull starts at 0.06 m, not the
    table, and in the rehearsal world the stack stands, each body within 2 mm of where it
    was put, with the tool passing far from it."""
    hulls = perceived_hulls(
        _voxels(
            {
                "books": ((22, 28), (27, 33), (1, 7)),
                "plate": ((23, 27), (28, 32), (6, 8)),
                "target": ((22, 26), (52, 56), (1, 9)),
            }
        )
    )
    by = {h.name: h for h in hulls}
    assert by["books"].vertices[:, 2].min() == 0.0
    assert by["plate"].vertices[:, 2].min() == pytest.approx(0.06)
    r = rehearse(hulls, [Waypoint(0.40, -0.20, 0.10, 0.0)], (0.40, -0.20, 0.30, 0.0), "target")
    assert r.end is ExecutionEnd.COMPLETED
    x, y, z = r.initial_pose("plate").position  # settled on the books (top at 0.07 m)
    assert abs(x - 0.55) < 1e-3 and abs(y) < 1e-3 and 0.078 < z < 0.086
    for name in ("books", "plate"):
        moved = np.subtract(r.final_pose(name).position, r.initial_pose(name).position)
        assert np.linalg.norm(moved) < 0.002, name


@pytest.fixture(scope="module")
def box_world():
    """A 6 x 6 x 8 cm box at x 0.52-0.58 m in front of the tool, a target far to the side."""
    return perceived_hulls(
        _voxels({"box": ((22, 28), (27, 33), (1, 9)), "target": ((22, 26), (52, 56), (1, 9))})
    )


def _down_and_along(x_end: float) -> list[Waypoint]:
    return [Waypoint(0.40, 0.0, 0.04, 0.0), Waypoint(x_end, 0.0, 0.04, 0.0)]


def _moved(rollout: Rollout, name: str) -> np.ndarray:
    a, b = rollout.initial_pose(name).position, rollout.final_pose(name).position
    return np.subtract(b, a)[:2]


def test_driving_the_hand_into_the_box_pushes_it_about_as_far(box_world):
    """The hand's face (3.3 cm ahead of the tool at yaw 0) meets the box at x = 0.5205 m
    when the tool is at 0.488 m; driving the tool on to 0.55 m pushes the box about 6.2 cm
    along +x, and it does not slide sideways."""
    r = rehearse(box_world, _down_and_along(0.55), (0.40, 0.0, 0.30, 0.0), "target")
    assert r.end is ExecutionEnd.COMPLETED
    dx, dy = _moved(r, "box")
    assert 0.045 <= dx <= 0.08 and abs(dy) < 0.015
    assert np.linalg.norm(_moved(r, "target")) < 0.002


def test_stopping_short_of_the_box_leaves_it(box_world):
    r = rehearse(box_world, _down_and_along(0.46), (0.40, 0.0, 0.30, 0.0), "target")
    assert r.end is ExecutionEnd.COMPLETED
    assert np.linalg.norm(_moved(r, "box")) < 0.003
    assert r.contact_seconds()["box"] == 0.0


def _rollout(moves: dict[str, tuple[float, float]], end=ExecutionEnd.TOUCHED) -> Rollout:
    names = tuple(moves)
    first = tuple(ObjectPose((0.5, 0.0, 0.05), (0, 0, 0, 1)) for _ in names)
    last = tuple(ObjectPose((0.5 + dx, dy, 0.05), (0, 0, 0, 1)) for dx, dy in moves.values())
    return Rollout(
        end=end,
        time_step_s=0.01,
        object_names=names,
        contact=np.zeros((1, len(names)), dtype=bool),
        tool_path=np.zeros((1, 4)),
        pose_times_s=np.array([0.0, 0.01]),
        poses=(first, last),
        waypoints_done=1,
    )


def test_the_verdict_names_moved_guarded_objects_and_strays():
    """A pushed box predicted 5 cm along +x ends 5 cm along +x and 4 cm along +y (4 cm
    off: strayed); a glass (guarded) moved 3 cm (over the 2 cm guard); a mug moved 1 cm
    (within 3 cm of standing still)."""
    r = _rollout({"box": (0.05, 0.04), "glass": (0.03, 0.0), "mug": (0.01, 0.0)})
    v = RehearsalVerdict.of(r, {"box": (0.05, 0.0)}, guarded=("glass",))
    assert v.reached and not v.passed
    assert v.moved_guarded == {"glass": pytest.approx(0.03)}
    assert v.strayed == {"box": pytest.approx(0.04)}
    ok = RehearsalVerdict.of(_rollout({"box": (0.05, 0.0), "glass": (0.0, 0.0)}), {}, ("glass",))
    assert ok.strayed == {"box": pytest.approx(0.05)} and ok.passed
    stuck = _rollout({"glass": (0.0, 0.0)}, end=ExecutionEnd.STUCK)
    assert not RehearsalVerdict.of(stuck, {}, ("glass",)).passed
