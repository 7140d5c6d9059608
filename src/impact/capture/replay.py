"""`--execute`: replaying an exported trajectory in the simulator the capture came from.

Only for folders `impact capture` wrote (objects.json "source" names the scene and seed):
the world is rebuilt with the same seed's jitter, the tool follows the trajectory's
waypoints under the executor's rules, and the run is scored with the paper's metrics
(Sec. V-D) against the scene file's reference costs. This is the one module of the capture
path that imports PyBullet, and only when called.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from impact.errors import InputError
from impact.perception.captures import OBJECTS_FILE, Capture
from impact.planning.trajectory import Trajectory


@dataclass(frozen=True)
class Replay:
    """How the replayed trajectory went: the executor's end, the metrics, and what the
    trial figure draws (tool path (T, 2) m; per object its footprint before and after)."""

    end: str
    reach_target: bool
    success: bool
    path_cost: float
    contact_duration_s: float
    touched: tuple[str, ...]
    displacement_m: dict[str, float]
    duration_s: float
    executed_xy: np.ndarray
    traces: tuple

    def to_json(self) -> dict:
        return {
            "end": self.end,
            "reach_target": self.reach_target,
            "success": self.success,
            "path_cost": self.path_cost,
            "contact_duration_s": self.contact_duration_s,
            "touched": list(self.touched),
            "displacement_m": self.displacement_m,
            "duration_s": self.duration_s,
        }


def check_replayable(capture: Capture) -> None:
    """InputError unless `impact capture` wrote the folder (objects.json names its source)."""
    if capture.source is None:
        raise InputError(
            f"{capture.folder / OBJECTS_FILE}: --execute needs a capture made by `impact "
            'capture` (objects.json "source" names its scene and seed); a real one has no '
            "simulator to replay in"
        )


def replay_trajectory(capture: Capture, trajectory: Trajectory) -> Replay:
    """Execute `trajectory` in the capture's simulated scene and score it."""
    check_replayable(capture)
    from impact.eval.metrics import trial_metrics
    from impact.eval.trial import object_traces
    from impact.scene.loader import load_scene
    from impact.sim.config import SimConfig
    from impact.sim.world import Waypoint, World

    spec = load_scene(capture.source.scene)
    config = SimConfig(
        tool_speed_m_s=trajectory.tool_speed_m_s, yaw_rate_rad_s=trajectory.yaw_rate_rad_s
    )
    waypoints = [Waypoint(p.x, p.y, p.z, p.yaw) for p in trajectory.points]
    with World.create(spec, seed=capture.source.seed, config=config) as world:
        rollout = world.execute(waypoints, stop_at=spec.target)
        metrics = trial_metrics(rollout, spec, world.gripper_distance(spec.target))
        traces = object_traces(
            world,
            rollout.poses[0],
            rollout.poses[-1],
            rollout.contact,
            rollout.time_step_s,
            metrics.displacement,
        )
    return Replay(
        end=rollout.end.value,
        reach_target=metrics.reach_target,
        success=metrics.success,
        path_cost=metrics.path_cost,
        contact_duration_s=metrics.contact_duration,
        touched=metrics.touched,
        displacement_m=dict(metrics.displacement),
        duration_s=rollout.duration_s,
        executed_xy=rollout.tool_path[:, :2],
        traces=traces,
    )
