"""Planning from a capture folder alone (paper Sec. VI, the real-world pipeline).

Folder -> validated observation -> object costs -> fusion (V) -> cost maps (M, f_s, M') ->
the method's plan -> tool waypoints, time-parametrised at the executor's speeds and written
as trajectory.json / trajectory.csv, with the trial figure and summary.json. No PyBullet is
imported on this path; `execute=True` replays the trajectory in the simulator afterwards
(`capture/replay.py`), for folders `impact capture` wrote.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from impact.capture.export import trajectory_json, write_trajectory
from impact.costmap.maps import CostMaps
from impact.errors import InputError
from impact.eval.methods import METHODS, CostSource
from impact.eval.pipeline import Stopwatch, perceive_in, trial_streams
from impact.outputs import output_dir, write_atomically
from impact.perception.captures import OBJECTS_FILE, Capture, read_capture
from impact.planning.trajectory import Trajectory, time_parametrise
from impact.planning.types import PlanProblem, PlanResult, PlanStatus, Push, ToolPose
from impact.sim.config import SimConfig  # settings only: sim/config.py imports no PyBullet

SUMMARY_JSON, FIGURE_PNG = "summary.json", "figure.png"
OBJECT_COSTS = "objects"  # --costs value: take objects.json "costs"


@dataclass(frozen=True)
class CaptureResult:
    """What `plan_from_captures` did: the plan's status, the trajectory (empty without a
    plan), the costs used, the files written, holes per camera and stage times [s]."""

    folder: Path
    method: str
    seed: int
    status: PlanStatus
    message: str
    costs: dict[str, int]
    cost_source: str
    trajectory: Trajectory
    primitives: tuple
    hole_share: dict[str, float]
    warnings: tuple[str, ...]
    stage_times_s: dict[str, float]
    files: dict[str, Path] = field(default_factory=dict)
    replay: object | None = None  # capture.replay.Replay with execute=True

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    def to_json(self) -> dict:
        out = {
            "captures": str(self.folder),
            "method": self.method,
            "seed": self.seed,
            "status": self.status.value,
            "message": self.message,
            "cost_source": self.cost_source,
            "costs": self.costs,
            "primitives": [p.kind for p in self.primitives],
            "duration_s": self.trajectory.duration_s,
            "waypoints": len(self.trajectory.points),
            "depth_holes": self.hole_share,
            "warnings": list(self.warnings),
            "stage_times_s": self.stage_times_s,
            "files": {k: str(v) for k, v in self.files.items()},
        }
        if self.replay is not None:
            out["execute"] = self.replay.to_json()
        return out


def capture_costs(capture: Capture, source: CostSource, costs: str) -> tuple[dict[str, int], str]:
    """(costs by name, target -1; where they came from) for the method's cost source."""
    names = [o.name for o in capture.objects]
    if source is not CostSource.PROVIDER:
        return {n: (-1 if n == capture.target else 0) for n in names}, source.value
    if costs == OBJECT_COSTS:
        if capture.costs is None:
            raise InputError(
                f'{capture.folder / OBJECTS_FILE}: --costs objects, but it has no "costs"'
            )
        missing = [n for n in names if n != capture.target and n not in capture.costs]
        if missing:
            raise InputError(
                f"{capture.folder / OBJECTS_FILE}: \"costs\" lacks the object '{missing[0]}'"
            )
        out = {n: capture.costs.get(n, 0) for n in names}
        out[capture.target] = -1
        return out, OBJECT_COSTS
    from impact.semantics.providers import make_provider
    from impact.semantics.rating import rate_objects

    rated = rate_objects(
        capture.folder.name or "capture",
        capture.labels,
        capture.target,
        capture.observation,
        make_provider(costs),
    )
    return dict(rated.costs), rated.provider


def plan_from_captures(
    folder: str | Path,
    out: str | Path,
    costs: str = "offline",
    method: str = "impact",
    seed: int = 0,
    execute: bool = False,
    sim: SimConfig | None = None,
) -> CaptureResult:
    """Plan from the capture folder and write trajectory.json/.csv, figure.png, summary.json.

    seed: of the push-outcome sampling and the planner (the trial's streams [seed, 1] and
    [seed, 2], so a simulated capture plans as the trial of the same seed). sim: the speed
    limits the trajectory is timed at (`tool_speed_m_s`, `yaw_rate_rad_s`).
    """
    if method not in METHODS:
        raise InputError(f"--method: unknown method '{method}' (known: {', '.join(METHODS)})")
    chosen = METHODS[method]
    if chosen.replan:
        raise InputError(f"--method {method}: re-planning needs live cameras, not a capture")
    if chosen.rehearse:
        raise InputError(
            f"--method {method}: its rehearsal runs in trials (`impact plan SCENE`, "
            "`impact bench`), not on captures"
        )
    if chosen.costs is CostSource.INSTRUCTION:
        raise InputError(
            f"--method {method}: its instruction is written from a scene file's reference "
            "costs; plan it on a scene (`impact plan SCENE --method lapp`)"
        )
    out = output_dir(Path(out))
    sim = sim or SimConfig()
    watch = Stopwatch()
    lap = watch.lap
    capture = read_capture(folder)
    if execute:
        from impact.capture.replay import check_replayable

        check_replayable(capture)  # before any work: a real capture has no simulator
    lap("read")
    object_costs, provider = capture_costs(capture, chosen.costs, costs)
    lap("costs")
    push_rng, plan_rng = trial_streams(seed)
    seen = perceive_in(
        capture.workspace, capture.target, capture.observation, object_costs, push_rng
    )
    voxels, maps = seen.voxels, seen.maps
    watch.times.update(seen.stage_times_s)
    watch.restart()
    sx, sy, syaw = capture.start
    problem = PlanProblem(maps, ToolPose(sx, sy, math.radians(syaw)))
    plan = chosen.make_planner().plan(problem, plan_rng)
    lap("plan")
    trajectory = time_parametrise(
        plan.waypoints if plan.found else (),
        plan.primitives,
        sim.tool_speed_m_s,
        sim.yaw_rate_rad_s,
    )
    warnings = (*capture.warnings, *voxels.warnings)
    files: dict[str, Path] = {}
    if plan.found:
        files["trajectory_json"], files["trajectory_csv"] = write_trajectory(
            trajectory, capture.target, out
        )
    replay = None
    if execute and plan.found:
        from impact.capture.replay import replay_trajectory

        replay = replay_trajectory(capture, trajectory)
        lap("execute")
    files["figure"] = _figure(capture, maps, plan, method, replay, out / FIGURE_PNG)
    lap("figure")
    result = CaptureResult(
        folder=capture.folder,
        method=method,
        seed=seed,
        status=plan.status,
        message="" if plan.found else plan.message,
        costs=object_costs,
        cost_source=provider,
        trajectory=trajectory,
        primitives=plan.primitives,
        hole_share=capture.hole_share,
        warnings=warnings,
        stage_times_s=watch.times,
        files={**files, "summary": out / SUMMARY_JSON},
        replay=replay,
    )
    summary = result.to_json()
    if plan.found:
        summary["trajectory"] = trajectory_json(trajectory, capture.target)["points"]
    write_atomically(
        out / SUMMARY_JSON, lambda tmp: tmp.write_text(json.dumps(summary, indent=2) + "\n")
    )
    return result


def _figure(
    capture: Capture, maps: CostMaps, plan: PlanResult, method: str, replay, path: Path
) -> Path:
    """The per-trial figure: the marked VLM image, the maps with the plan (and the replayed
    tool path), and, after a replay, what was touched or moved."""
    from impact.perception.marks import mark_objects
    from impact.viz.trial_figure import TrialPicture, trial_figure

    names = [o.name for o in capture.objects]
    if replay is None:
        outcome = f"{plan.status.value}" + ("" if plan.found else f" ({plan.message})")
    else:
        outcome = f"replayed: {replay.end}, {'success' if replay.success else 'failure'}"
    picture = TrialPicture(
        title=f"{capture.folder.name} / {method}: {outcome}",
        marked_image=mark_objects(capture.observation.front, names, capture.labels).image,
        maps=maps,
        planned_xy=(plan.path_xy(),) if plan.found else (),
        pushes_xy=tuple(
            (tuple(p.start), tuple(p.end)) for p in plan.primitives if isinstance(p, Push)
        ),
        executed_xy=replay.executed_xy if replay is not None else np.zeros((0, 2)),
        objects=replay.traces if replay is not None else (),
        target=capture.target,
    )
    return trial_figure(picture, path)
