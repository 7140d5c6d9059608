"""Rehearsing a plan before it runs: the same Panda and controller in a PyBullet world built
from what perception saw (issue 11: "a push model checked against physics on the
perceived geometry").

Each perceived object is one rigid convex body, the hull of its labelled voxels from the
table up, with a mass from its hull's volume and one set of contact coefficients for every
object: the planner knows neither the real shapes nor the masses nor the materials. The
simulator's own scene (poses, meshes, masses) is never read. The rehearsal world runs the
executor's `run_waypoints` on the plan's waypoints and returns its `Rollout`;
`RehearsalVerdict.of` judges it against what the plan predicted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from impact.perception.fusion import TABLE, LabelledVoxels
from impact.sim._pybullet import pb
from impact.sim.config import SimConfig
from impact.sim.panda import Panda
from impact.sim.rollout import ExecutionEnd, Rollout
from impact.sim.world import Waypoint, World, _spawn_table

DENSITY_KG_M3 = 400.0  # the perceived hull's volume times this is its mass
MASS_RANGE_KG = (0.05, 1.5)
# One set for every perceived object (lateral, rolling [m], spinning [m], restitution): the
# scene catalogue's rigid objects (`impact.scene.assets`), since materials are not seen.
CONTACT = (0.5, 0.001, 0.001, 0.1)


@dataclass(frozen=True)
class PerceivedHull:
    """One perceived object as a convex body: hull vertices (V, 3) in the world [m]."""

    name: str
    vertices: np.ndarray
    volume_m3: float


def perceived_hulls(voxels: LabelledVoxels) -> tuple[PerceivedHull, ...]:
    """The convex hull of every seen object's voxels (their corners), extended down to the
    table: objects stand on it, whatever the cameras saw of their lowest centimetre."""
    g = voxels.grid
    half = g.cell_m / 2
    corners = np.array([(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * half
    out = []
    for k, name in enumerate(voxels.names):
        if name == TABLE or name in voxels.missing:
            continue
        idx = np.argwhere(voxels.labels == k)
        if len(idx) == 0:
            continue
        centres = np.asarray(g.origin) + (idx + 0.5) * g.cell_m
        pts = (centres[:, None, :] + corners[None, :, :]).reshape(-1, 3)
        pts[:, 2] = np.maximum(pts[:, 2], 0.0)
        floor = pts.copy()
        floor[:, 2] = 0.0
        pts = np.unique(np.round(np.concatenate([pts, floor]), 6), axis=0)
        try:
            hull = ConvexHull(pts)
        except QhullError:  # a flat sliver: no volume to push
            continue
        out.append(PerceivedHull(name, pts[hull.vertices], float(hull.volume)))
    return tuple(out)


def _spawn_hull(client: int, hull: PerceivedHull) -> int:
    centre = hull.vertices.mean(axis=0)
    local = (hull.vertices - centre).tolist()
    col = pb.createCollisionShape(pb.GEOM_MESH, vertices=local, physicsClientId=client)
    mass = float(np.clip(hull.volume_m3 * DENSITY_KG_M3, *MASS_RANGE_KG))
    body = pb.createMultiBody(
        mass, col, -1, basePosition=(*centre[:2], centre[2] + 1e-4), physicsClientId=client
    )
    lateral, rolling, spinning, restitution = CONTACT
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=lateral,
        rollingFriction=rolling,
        spinningFriction=spinning,
        restitution=restitution,
        physicsClientId=client,
    )
    return body


def rehearse(
    hulls: Sequence[PerceivedHull],
    waypoints: Sequence[Waypoint],
    start: tuple[float, float, float],
    target: str,
    config: SimConfig | None = None,
) -> Rollout:
    """Run `waypoints` from the tool pose `start` (x, y [m], yaw [rad], at the start height)
    among the perceived hulls, stopping when the gripper reaches `target`, as
    `World.execute` does in the trial's world."""
    config = (config or SimConfig()).model_copy(update={"gui": False})
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        pb.setTimeStep(config.time_step_s, physicsClientId=client)
        pb.setPhysicsEngineParameter(
            numSolverIterations=config.solver_iterations, physicsClientId=client
        )
        table = _spawn_table(client)
        robot = Panda(client, visual=False)
        bodies = {h.name: _spawn_hull(client, h) for h in hulls}
        world = World(client, None, config, {}, bodies, robot, table, seed=0)
        robot.reset_to((start[0], start[1], config.start_height_m), start[2])
        world.step_for(config.settle_s)
        world.time_s = 0.0
        stop = target if target in bodies else None
        return world.execute(waypoints, stop_at=stop)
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
