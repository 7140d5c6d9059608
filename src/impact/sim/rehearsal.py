"""Rehearsing a plan before it runs: the same Panda and controller in a PyBullet world built
from what perception saw, a check of pushes against physics on the perceived geometry.

Each perceived object is one rigid convex body (`PerceivedHull`, built from the labelled
voxels by `eval.rehearsed.perceived_hulls`), with a mass from its hull's volume and one
set of contact coefficients for every object: the planner knows neither the real shapes
nor the masses nor the materials. The
simulator's own scene (poses, meshes, masses) is never read. The rehearsal world runs the
executor's `run_waypoints` on the plan's waypoints and returns its `Rollout`;
`RehearsalVerdict.of` judges it against what the plan predicted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from impact.sim._pybullet import pb
from impact.sim.config import SimConfig
from impact.sim.panda import Panda
from impact.sim.rollout import ExecutionEnd, Rollout
from impact.sim.world import Waypoint, World, physics_client, set_contact, spawn_table

DENSITY_KG_M3 = 400.0  # the perceived hull's volume times this is its mass
MASS_RANGE_KG = (0.05, 1.5)
# One set for every perceived object (lateral, rolling [m], spinning [m], restitution): the
# scene catalogue's rigid objects (`impact.scene.assets`), since materials are not seen.
CONTACT = (0.5, 0.001, 0.001, 0.1)


@dataclass(frozen=True)
class PerceivedHull:
    """One perceived object as a convex body: hull vertices (V, 3) in the world [m], its
    volume [m³] and centroid (3,) [m] (`eval.rehearsed.perceived_hulls` builds them)."""

    name: str
    vertices: np.ndarray
    volume_m3: float
    centroid: np.ndarray


def _spawn_hull(client: int, hull: PerceivedHull) -> int:
    centre = hull.centroid  # the body's frame at the hull's centroid: its centre of mass
    local = (hull.vertices - centre).tolist()
    col = pb.createCollisionShape(pb.GEOM_MESH, vertices=local, physicsClientId=client)
    mass = float(np.clip(hull.volume_m3 * DENSITY_KG_M3, *MASS_RANGE_KG))
    body = pb.createMultiBody(
        mass, col, -1, basePosition=(*centre[:2], centre[2] + 1e-4), physicsClientId=client
    )
    set_contact(client, body, CONTACT)  # the inertia comes from the convex mesh
    return body


def _lift_stacked(client: int, hulls: Sequence[PerceivedHull], bodies: dict[str, int]) -> None:
    """Lift each hull that stands on another (its bottom higher than the other's) out of
    it: convex hulls of what the cameras saw overlap where one object rests on another,
    and PyBullet would throw them apart while they settle. Lowest first, so a stack of
    three comes apart from the bottom up."""
    order = sorted(hulls, key=lambda h: float(h.vertices[:, 2].min()))
    for k, upper in enumerate(order):
        lift = 0.0
        for lower in order[:k]:
            if upper.vertices[:, 2].min() <= lower.vertices[:, 2].min() + 1e-6:
                continue  # side by side on the same level: not a stack
            points = pb.getClosestPoints(
                bodies[upper.name], bodies[lower.name], 0.0, physicsClientId=client
            )
            lift = max(lift, *(-p[8] for p in points), 0.0)
        if lift > 0.0:
            body = bodies[upper.name]
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=client)
            new = (pos[0], pos[1], pos[2] + lift + 5e-4)
            pb.resetBasePositionAndOrientation(body, new, orn, physicsClientId=client)


def rehearse(
    hulls: Sequence[PerceivedHull],
    waypoints: Sequence[Waypoint],
    start: tuple[float, float, float, float],
    target: str,
    config: SimConfig | None = None,
) -> Rollout:
    """Run `waypoints` from the tool pose `start` (x, y, z [m], yaw [rad]) among the
    perceived hulls, stopping when the gripper reaches `target` (which must be one of
    them), as `World.execute` does in the trial's world. A world without visual meshes:
    nothing renders it."""
    if target not in {h.name for h in hulls}:
        raise ValueError(f"the target '{target}' has no perceived hull")
    config = (config or SimConfig()).model_copy(update={"gui": False})  # never a window
    client = physics_client(config)
    try:
        table = spawn_table(client)
        robot = Panda(client, visual=False)
        bodies = {h.name: _spawn_hull(client, h) for h in hulls}
        _lift_stacked(client, hulls, bodies)
        # No scene and no placements: `World.footprint_at` and the like do not apply here.
        world = World(client, None, config, {}, bodies, robot, table, seed=0)
        world.settle_at(start[:3], start[3])
        return world.execute(waypoints, stop_at=target)
    finally:
        pb.disconnect(physicsClientId=client)


@dataclass(frozen=True)
class RehearsalVerdict:
    """What the rehearsal showed: whether the gripper reached the target, which objects of
    `guarded` (those the plan may not move) moved, and which others ended away from where
    the plan put them (`strayed`), with how far off [m]."""

    reached: bool
    end: ExecutionEnd
    moved_guarded: dict[str, float]
    strayed: dict[str, float]

    @property
    def passed(self) -> bool:
        return self.reached and not self.moved_guarded

    @classmethod
    def of(
        cls,
        rollout: Rollout,
        predicted: Mapping[str, tuple[float, float]],
        guarded: Sequence[str],
        guard_m: float = 0.02,
        stray_m: float = 0.03,
    ) -> RehearsalVerdict:
        """Judge a rehearsal: `predicted` is the plan's displacement (x, y) [m] of the
        objects it pushes (the others should stay); an object of `guarded` moving more than
        `guard_m`, or another ending more than `stray_m` off its prediction, is named."""
        first, last = rollout.poses[0], rollout.poses[-1]
        moved_guarded, strayed = {}, {}
        for k, name in enumerate(rollout.object_names):
            a, b = np.asarray(first[k].position[:2]), np.asarray(last[k].position[:2])
            if name in guarded:
                off = float(np.linalg.norm(b - a))
                if off > guard_m:
                    moved_guarded[name] = off
                continue
            d = np.asarray(predicted.get(name, (0.0, 0.0)))
            off = float(np.linalg.norm(b - a - d))
            if off > stray_m or not math.isfinite(off):
                strayed[name] = off
        reached = rollout.end is ExecutionEnd.TOUCHED
        return cls(reached, rollout.end, moved_guarded, strayed)
