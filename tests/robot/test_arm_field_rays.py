"""The arm's height fields against the simulated Panda: rays cast straight up from the table
at PyBullet's Panda in the executor's posture (`Panda.reset_to`) meet links 1-6 nowhere the
arm field does not cover, never more than 1 cm below the field's height, and the field is
not much larger or lower than the arm; link 7 likewise against `wrist_cells` at the yaw.

Only links 1-6 (or link 7 alone) answer the rays (the base, hand and fingers and the post
are put in other collision groups), so every ray reports the arm's own lowest surface. The post, a
0.40 m box beside the tool, stands where a tall object would; the rays go up to 1.2 m, so
every surface of the arm is checked, not only those below the tallest bundled object.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.robot.occupancy import arm_field, wrist_cells

CELL_M = 0.01
TOP_M = 1.2  # rays go up to here: above the whole arm in these postures
# (reach [m], bearing [deg], yaw - bearing [deg]); reaches off the cell multiples on
# purpose, so that the field's reach rounding is part of what is checked.
POSES = (
    (0.3549, -40.0, 30.0),
    (0.4951, 20.0, 100.0),
    (0.6237, -10.0, -60.0),
    (0.7846, 40.0, 170.0),  # in the bin where planar IK changes elbow branch
    (0.4412, 5.0, 45.0),
    (0.7033, -25.0, -120.0),
)
ARM_LINK_INDICES = tuple(range(6))  # PyBullet link i is the child of joint i: panda_link(i+1)
WRIST_LINK_INDEX = 6  # panda_link7: `wrist_cells`, per yaw


@pytest.fixture(scope="module")
def sim():
    from impact.sim._pybullet import pb
    from impact.sim.panda import Panda

    client = pb.connect(pb.DIRECT)
    robot = Panda(client)
    for link in range(-1, pb.getNumJoints(robot.body, physicsClientId=client)):
        group = 1 if link in ARM_LINK_INDICES else (4 if link == WRIST_LINK_INDEX else 2)
        pb.setCollisionFilterGroupMask(robot.body, link, group, 1, physicsClientId=client)
    shape = pb.createCollisionShape(
        pb.GEOM_BOX, halfExtents=[0.02, 0.02, 0.20], physicsClientId=client
    )
    post = pb.createMultiBody(0.0, shape, basePosition=[2.0, 2.0, 0.2], physicsClientId=client)
    pb.setCollisionFilterGroupMask(post, -1, 2, 1, physicsClientId=client)
    yield pb, client, robot, post
    pb.disconnect(client)


def _cast(sim, xy: np.ndarray, mask: int = 1, links=ARM_LINK_INDICES):
    """Rays up from the table at xy (N, 2): whether each meets `links` (those of collision
    group `mask`), and where (z)."""
    pb, client, robot, _ = sim
    hits = []
    for s in range(0, len(xy), 4096):
        chunk = xy[s : s + 4096]
        hits += pb.rayTestBatch(
            [[x, y, 0.0] for x, y in chunk],
            [[x, y, TOP_M] for x, y in chunk],
            collisionFilterMask=mask,
            physicsClientId=client,
        )
    arm = np.array([h[0] == robot.body and h[1] in links for h in hits], bool)
    return arm, np.array([h[3][2] for h in hits])


def _survey(sim, tool_z: float) -> dict:
    pb, client, robot, post = sim
    rng = np.random.default_rng(round(tool_z * 1000))
    excess_nb, excess_own, hits = [], [], 0
    gaps, cells, missed, missed_one_yaw, wrist_excess = [], 0, 0, 0, []
    for reach, bearing_deg, turn_deg in POSES:
        b = math.radians(bearing_deg)
        yaw = b + math.radians(turn_deg)
        u, n = np.array([math.cos(b), math.sin(b)]), np.array([-math.sin(b), math.cos(b)])
        pos = np.array([*(reach * u), tool_z])
        robot.reset_to(pos, yaw)
        tool, _ = robot.tool_pose()
        assert np.abs(tool - pos).max() < 1e-6, "the arm is not in the executor's posture"
        post_xy = pos[:2] - 0.12 * u + 0.08 * n
        pb.resetBasePositionAndOrientation(
            post, [*post_xy, 0.20], [0, 0, 0, 1], physicsClientId=client
        )
        field = arm_field(reach, tool_z, CELL_M)
        under = {
            (d, lat): h
            for d, lat, h in zip(field.d_cells, field.l_cells, field.under_m, strict=True)
        }

        # Coverage: a 5 mm lattice of rays, shifted at random within the cell.
        lo = np.array([field.d_cells.min() - 3, field.l_cells.min() - 3]) * CELL_M
        hi = np.array([field.d_cells.max() + 3, field.l_cells.max() + 3]) * CELL_M
        dd, ll = np.meshgrid(
            *(np.arange(a, c, 0.005) for a, c in zip(lo, hi, strict=True)), indexing="ij"
        )
        dl = np.column_stack([dd.ravel(), ll.ravel()]) + rng.uniform(0, 0.005, 2)
        arm, z = _cast(sim, pos[:2] + dl[:, :1] * u + dl[:, 1:] * n)
        for (d, lat), hz in zip(dl[arm] / CELL_M, z[arm], strict=True):
            hits += 1
            own = (math.floor(d + 0.5), math.floor(lat + 0.5))
            nb = min(
                under.get((own[0] + i, own[1] + j), math.inf)
                for i in (-1, 0, 1)
                for j in (-1, 0, 1)
            )
            excess_nb.append(nb - hz)
            excess_own.append(under.get(own, math.inf) - hz)

        # Tightness: a ray up each field cell's centre, and 3 x 3 over its square.
        centres = (
            pos[:2] + np.outer(field.d_cells * CELL_M, u) + np.outer(field.l_cells * CELL_M, n)
        )
        arm, z = _cast(sim, centres)
        gaps += list(field.under_m[arm] - z[arm])
        offsets = [(i * CELL_M / 2, j * CELL_M / 2) for i in (-1, 0, 1) for j in (-1, 0, 1)]
        seen = np.zeros(field.under_m.size, bool)
        for a, c in offsets:
            seen |= _cast(sim, centres + a * u + c * n)[0]
        missed_one_yaw += int((~seen).sum())
        cells += field.under_m.size
        missed += int((~seen).sum())
        wrist_excess += _wrist_survey(sim, pos, yaw, rng)
    return {
        "hits": hits,
        "worst_excess_within_1_cell_m": max(excess_nb),
        "own_cell_within_2mm": float(np.mean(np.array(excess_own) <= 0.002)),
        "median_gap_m": float(np.median(gaps)),
        "p05_gap_m": float(np.percentile(gaps, 5)),
        "cells": cells,
        "missed_fraction": missed / cells,
        "missed_fraction_one_yaw": missed_one_yaw / cells,
        "wrist_hits": len(wrist_excess),
        "wrist_worst_excess_m": max(wrist_excess),
    }


def _wrist_survey(sim, pos: np.ndarray, yaw: float, rng) -> list[float]:
    """Rays up at link 7 alone around the tool: for each hit, how far the model's height
    (`wrist_cells` at this yaw, within one cell of the hit) stands above it [m]."""
    dx, dy, above = wrist_cells(yaw, CELL_M)
    under = {(i, j): pos[2] + h for i, j, h in zip(dx, dy, above, strict=True)}
    g = np.arange(-0.12, 0.12, 0.005)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    xy = np.column_stack([xx.ravel(), yy.ravel()]) + rng.uniform(0, 0.005, 2)
    tool_cell = np.floor(pos[:2] / CELL_M)
    hit, z = _cast(sim, pos[:2] + xy, mask=4, links=(WRIST_LINK_INDEX,))
    out = []
    for p, hz in zip(pos[:2][None] + xy[hit], z[hit], strict=True):
        c = np.floor(p / CELL_M) - tool_cell
        nb = min(
            under.get((int(c[0]) + i, int(c[1]) + j), math.inf)
            for i in (-1, 0, 1)
            for j in (-1, 0, 1)
        )
        out.append(nb - hz)
    return out


@pytest.fixture(scope="module")
def surveys(sim):
    return {z: _survey(sim, z) for z in (0.04, 0.10, 0.25)}


@pytest.mark.parametrize("tool_z", [0.04, 0.10, 0.25])
def test_every_hit_on_the_arm_is_under_the_field(surveys, tool_z):
    """Every ray hit on links 1-7 lies in a field cell (its own or one next to it) whose
    height is at most 1 cm above the hit: the model is never above the real arm."""
    s = surveys[tool_z]
    print(f"tool z {tool_z}: {s}")
    assert s["hits"] > 5000
    assert s["worst_excess_within_1_cell_m"] <= 0.01
    # Tighter than asked: nearly every hit is in its own cell, at most 2 mm under the
    # field's height there. The rest are on steep walls, where PyBullet's rays meet the
    # hulls up to ~1 mm beyond their collision margin or the arm moves within the reach bin.
    assert s["own_cell_within_2mm"] >= 0.99
    assert s["wrist_hits"] > 300
    assert s["wrist_worst_excess_m"] <= 0.01


@pytest.mark.parametrize("tool_z", [0.04, 0.10, 0.25])
def test_the_field_is_not_grossly_conservative(surveys, tool_z):
    """Over field cells whose centre ray meets the arm, the field is at most ~1 cm lower than
    the arm (median), and hardly any field cell has no arm over it at all."""
    s = surveys[tool_z]
    assert -0.01 <= s["median_gap_m"] <= 0.0
    assert s["missed_fraction"] <= 0.05
