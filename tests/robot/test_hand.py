"""The gripper's boxes from the URDF against rays cast up at the simulated hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.robot.hand import GRIPPER

HAND, FINGERS = 8, (9, 10)  # PyBullet link indices


@pytest.fixture(scope="module")
def hand_hits():
    """Ray hits on the hand and on the fingers, in the tool frame (x, y, height above the
    tool), from 1 mm rays at three tool poses."""
    from impact.sim._pybullet import pb
    from impact.sim.panda import Panda

    client = pb.connect(pb.DIRECT)
    try:
        robot = Panda(client)
        for link in range(-1, pb.getNumJoints(robot.body, physicsClientId=client)):
            group = 1 if link in (HAND, *FINGERS) else 2
            pb.setCollisionFilterGroupMask(robot.body, link, group, 1, physicsClientId=client)
        out = {"hand": [], "fingers": []}
        grid = np.arange(-0.12, 0.1201, 0.001)
        gx, gy = (a.ravel() for a in np.meshgrid(grid, grid, indexing="ij"))
        for pos, yaw in (
            ((0.5, 0.1, 0.04), 0.3),
            ((0.62, -0.2, 0.10), 2.0),
            ((0.4, 0.0, 0.25), -1.0),
        ):
            robot.reset_to(np.array(pos), yaw)
            tool, tyaw = robot.tool_pose()
            c, s = math.cos(tyaw), math.sin(tyaw)
            wx, wy = tool[0] + c * gx - s * gy, tool[1] + s * gx + c * gy
            hits = []
            for k in range(0, gx.size, 8000):
                hits += pb.rayTestBatch(
                    [[x, y, -0.1] for x, y in zip(wx[k : k + 8000], wy[k : k + 8000], strict=True)],
                    [[x, y, 0.6] for x, y in zip(wx[k : k + 8000], wy[k : k + 8000], strict=True)],
                    collisionFilterMask=1,
                    physicsClientId=client,
                )
            for i, h in enumerate(hits):
                if h[0] == robot.body:
                    part = "hand" if h[1] == HAND else "fingers"
                    out[part].append((gx[i], gy[i], h[3][2] - tool[2]))
    finally:
        pb.disconnect(client)
    return {k: np.array(v) for k, v in out.items()}


def test_the_hand_box_holds_the_simulated_hand(hand_hits):
    """Every hit on the hand is inside its box footprint (to the 1 mm rays and ~1 mm of
    PyBullet's ray tolerance) and no lower than its underside; the box is tight."""
    hits = hand_hits["hand"]
    hx, hy = GRIPPER.hand_half_m
    assert np.abs(hits[:, 0]).max() <= hx + 0.002
    assert np.abs(hits[:, 1]).max() <= hy + 0.002
    assert hits[:, 2].min() >= GRIPPER.hand_above_tool_m - 1e-4
    assert hits[:, 2].min() <= GRIPPER.hand_above_tool_m + 0.001
    assert np.abs(hits[:, 0]).max() >= hx - 0.002 and np.abs(hits[:, 1]).max() >= hy - 0.002


def test_the_fingers_box_holds_the_simulated_fingers(hand_hits):
    hits = hand_hits["fingers"]
    fx, fy = GRIPPER.fingers_half_m
    assert np.abs(hits[:, 0]).max() <= fx + 0.002
    assert np.abs(hits[:, 1]).max() <= fy + 0.002
    assert hits[:, 2].min() >= -GRIPPER.fingertips_below_tool_m - 1e-4
    assert hits[:, 2].min() <= -GRIPPER.fingertips_below_tool_m + 0.001
    assert np.abs(hits[:, 0]).max() >= fx - 0.002 and np.abs(hits[:, 1]).max() >= fy - 0.002


def test_the_boxes_are_the_urdf_hulls_grown_by_the_margin():
    """Hand 0.0316 x 0.1040 m half extents, underside 0.0390 m above the tool; fingers
    0.0105 x 0.0264 m, tips 0.0072 m below it: the hulls, each grown by 1 mm."""
    assert GRIPPER.hand_half_m == pytest.approx((0.0326, 0.1050), abs=1e-4)
    assert GRIPPER.hand_above_tool_m == pytest.approx(0.0380, abs=1e-4)
    assert GRIPPER.fingers_half_m == pytest.approx((0.0115, 0.0274), abs=1e-4)
    assert GRIPPER.fingertips_below_tool_m == pytest.approx(0.0082, abs=1e-4)
    assert GRIPPER.hand_top_above_tool_m == pytest.approx(0.1319, abs=1e-4)


def _inside_grown(poly: np.ndarray, pts: np.ndarray, grow_m: float) -> np.ndarray:
    """Points (N, 2) within `grow_m` of the convex counter-clockwise polygon (or inside)."""
    ok = np.ones(len(pts), dtype=bool)
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward normal
        ok &= (pts - a) @ n <= grow_m
    return ok


def test_the_hand_outline_holds_the_simulated_hand_and_is_tight(hand_hits):
    """Every ray hit on the hand, turned either way up (the planners' yaws are modulo π),
    lies inside the outline to the rays' 1 mm and PyBullet's ~1 mm; and the outline is
    tight: hits come within 2 mm of its widest point and of its ends."""
    poly = np.array(GRIPPER.hand_outline_m)
    hits = hand_hits["hand"][:, :2]
    both = np.concatenate([hits, -hits])
    assert _inside_grown(poly, both, 0.002).all()
    assert np.abs(hits[:, 0]).max() >= np.abs(poly[:, 0]).max() - 0.002
    assert np.abs(hits[:, 1]).max() >= np.abs(poly[:, 1]).max() - 0.002


def test_the_hand_outline_narrows_at_its_ends_inside_its_box():
    """Known shape of the Panda hand seen from above: 0.0326 m half wide at its middle,
    at most 0.020 m half wide from 0.100 m out along its long side (the box says 0.0326 m
    there), symmetric under a half turn, and never outside the box by more than 0.01 mm."""
    poly = np.array(GRIPPER.hand_outline_m)
    hx, hy = GRIPPER.hand_half_m
    assert np.abs(poly[:, 0]).max() == pytest.approx(hx, abs=1e-4)
    assert np.abs(poly[:, 1]).max() == pytest.approx(hy, abs=1e-4)
    assert (np.abs(poly) <= np.array([hx, hy]) + 1e-5).all()
    ends = poly[np.abs(poly[:, 1]) >= 0.100]
    assert len(ends) and np.abs(ends[:, 0]).max() <= 0.020
    assert _inside_grown(poly, -poly, 1e-9).all()  # its half turn is itself
