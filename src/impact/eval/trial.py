"""One trial, end to end: seed -> jittered scene -> observation -> costs -> maps -> plan ->
execution in PyBullet -> metrics (paper Sec. V). The planner sees only perception's output."""

from __future__ import annotations

import dataclasses
import logging
import math
import time
import traceback
from typing import TYPE_CHECKING

import numpy as np

from impact.eval.methods import METHODS, CostSource
from impact.eval.metrics import no_motion_metrics, trial_metrics
from impact.eval.pipeline import Stopwatch, perceive, reference_costs, trial_streams
from impact.eval.rehearsed import rehearsed_plan
from impact.eval.result import TrialEnd, TrialRequest, TrialResult, error_result
from impact.planning.monitor import strays
from impact.planning.types import PlanProblem, Push, SceneContext, ToolPose
from impact.planning.waypoints import plan_waypoints
from impact.scene.loader import load_scene
from impact.semantics.rating import scene_labels
from impact.sim.rollout import ExecutionEnd, Rollout
from impact.sim.world import Waypoint, World, as_waypoints

if TYPE_CHECKING:
    from impact.eval.artifacts import TrialFiles
    from impact.eval.perception_share import PerceptionShare

log = logging.getLogger(__name__)

_ENDS = {ExecutionEnd.STUCK: TrialEnd.STUCK, ExecutionEnd.TIME_LIMIT: TrialEnd.TIME_LIMIT}


def object_costs(request: TrialRequest, source: CostSource, spec, observation):
    """(costs by name, provider label, warnings) for the method's cost source."""
    if source is CostSource.INSTRUCTION:
        return reference_costs(spec), "", []
    if source is not CostSource.PROVIDER:
        zero = {o.name: (-1 if o.name == spec.target else 0) for o in spec.objects}
        return zero, "", []
    from impact.semantics.providers import make_provider
    from impact.semantics.rating import rate_scene

    rated = rate_scene(spec, observation, make_provider(request.costs))
    return dict(rated.costs), rated.provider, list(rated.warnings)


def run_trial(
    request: TrialRequest, files: TrialFiles | None = None, share: PerceptionShare | None = None
) -> TrialResult:
    """Run one trial; a failure inside becomes a result with status 'error', never a raise.

    With `files`, the trial also writes its video and figure (`_Pictures`); they change
    nothing in the trial, and one that raises leaves no partial file behind. With `share`,
    the observation and fusion of the trial's (scene, seed) are read from, or written to,
    the bench run's share folder (`eval/perception_share.py`); the result is the same.
    """
    try:
        return _run(request, files, share)
    except Exception as exc:  # recorded, and the bench goes on
        log.debug("trial %s failed:\n%s", request, traceback.format_exc())
        return error_result(request, f"{type(exc).__name__}: {exc}")


RELEASE_M = 0.02  # after a push, the tool backs off this far before the scene is observed


class _ClosedLoop:
    """Execute a plan; with `replan`, stop after each push, back off, observe the scene
    again and compare what the cameras see with what the plan predicted
    (`planning.monitor.strays`): when the pushed object landed where d = f D cos(φ)^γ put it
    and nothing else moved, the plan goes on; when something strayed by more than the
    tolerance, re-plan from the tool's pose with the new maps. At most `max_pushes` pushes
    are checked in all (later ones run as planned); when no plan reaches the target from
    where the tool is, the robot stops. Without
    `replan`, the whole plan runs open loop, as in the paper."""

    def __init__(self, world, spec, planner, costs, rngs, perception, replan: bool, pictures):
        self.world, self.spec, self.planner, self.costs = world, spec, planner, costs
        (self.push_rng, self.plan_rng), self.replan = rngs, replan
        self.perception = perception  # (FusionConfig, CostMapConfig) of the trial's config
        self.pictures = pictures
        self.times: dict[str, float] = {"execute": 0.0}
        self.warnings: list[str] = []
        self.primitives: list = []
        self.replanning_time_s = 0.0

    def run(self, problem: PlanProblem, plan) -> Rollout:
        rollout = None
        done_prims, done_wps = 0, 0  # of the current plan, already executed
        expected = problem.maps  # the world as the rest of the plan expects it, before a push
        checks = problem.config.max_pushes if self.replan else 0
        while checks > 0:
            k = _first_push(plan.primitives, done_prims)
            if k is None:
                break
            checks -= 1
            # The planner chose the travel height (A* family, the only planners that push).
            motion = problem.motion.model_copy(update={"travel_height_m": plan.travel_height_m})
            problem = dataclasses.replace(problem, motion=motion)
            head = plan_waypoints(
                problem, plan.waypoints[1].yaw, plan.primitives, plan.waypoints[-1].yaw, k
            )
            if not _same_waypoints(head, plan.waypoints[: len(head)]):
                self.warnings.append("the plan's waypoints do not split at its push; ran it whole")
                break
            push = plan.primitives[k]
            ux, uy = push.direction
            end = head[-1]
            release = Waypoint(end.x - RELEASE_M * ux, end.y - RELEASE_M * uy, end.z, end.yaw)
            part = self._execute([*as_waypoints(head[done_wps:]), release])
            rollout = part if rollout is None else rollout.then(part)
            self.primitives += plan.primitives[done_prims : k + 1]
            # Going on, the tool first returns from the release point to the push's end,
            # where the planned path continues.
            done_prims, done_wps = k + 1, len(head) - 1
            if part.end is not ExecutionEnd.COMPLETED:
                return rollout  # touched the target, or stopped: nothing left to re-plan
            seen = self._observe()
            off = strays(expected, seen.maps, push)
            if not off:
                expected = seen.maps  # the next push is checked against this world
                continue  # the push landed as predicted: the rest of the plan still holds
            where = (f"'{o.name}' {o.off_m * 100:.1f} cm off (IoU {o.overlap:.2f})" for o in off)
            self.warnings.append(f"after pushing '{push.object}': {', '.join(where)}; re-planned")
            replanned = self._replan(problem, seen)
            if replanned is None:
                # The rest of the old plan assumed the object went where the model said; it
                # did not, and no plan reaches the target from here: stop rather than shove.
                return rollout
            problem, plan = replanned
            expected = problem.maps
            done_prims, done_wps = 0, 0
        part = self._execute(as_waypoints(plan.waypoints[done_wps:]))
        self.primitives += plan.primitives[done_prims:]
        return part if rollout is None else rollout.then(part)

    def _observe(self):
        t0 = time.perf_counter()
        seen = perceive(
            self.spec, self.world.observe(), self.costs, self.push_rng, *self.perception
        )
        self.times["replan_perception"] = self.times.get("replan_perception", 0.0) + (
            time.perf_counter() - t0
        )
        return seen

    def _execute(self, waypoints) -> Rollout:
        t0 = time.perf_counter()
        out = self.world.execute(
            waypoints, stop_at=self.spec.target, recorder=self.pictures.recorder
        )
        self.times["execute"] += time.perf_counter() - t0
        return out

    def _replan(self, problem: PlanProblem, seen):
        """(problem, plan) from the tool's pose with the maps just seen, or None."""
        pos, yaw = self.world.tool_pose()
        travel = problem.motion.travel_height_m
        again = dataclasses.replace(
            problem,
            maps=seen.maps,
            start=ToolPose(float(pos[0]), float(pos[1]), yaw),
            motion=problem.motion.model_copy(update={"approach_height_m": travel}),
        )
        plan = self.planner.plan(again, self.plan_rng)
        self.replanning_time_s += plan.planning_time_s
        if not plan.found:
            self.warnings.append(
                f"re-plan after a push: {plan.status.value} ({plan.message}); stopped there"
            )
            return None
        self.pictures.planned(plan)
        return again, plan


def _same_waypoints(a, b, tol: float = 1e-6) -> bool:
    return len(a) == len(b) and all(
        max(abs(p.x - q.x), abs(p.y - q.y), abs(p.z - q.z), abs(p.yaw - q.yaw)) < tol
        for p, q in zip(a, b, strict=True)
    )


def _first_push(primitives, after: int = 0) -> int | None:
    return next((k for k, p in enumerate(primitives) if k >= after and isinstance(p, Push)), None)


def _run(request: TrialRequest, files: TrialFiles | None, share) -> TrialResult:
    watch = Stopwatch()
    lap, times = watch.lap, watch.times
    method = METHODS[request.method]
    spec = load_scene(request.scene)
    config = request.config
    push_rng, plan_rng = trial_streams(request.seed)
    lap("world")  # the scene file is part of building the world (the lap adds up)
    key = share.key_for(request.scene, request.seed, config) if share else ""
    shared = share.load(key) if share else None
    # A world nobody renders (its observation is shared, no video, no second look) loads
    # the robot without its visual meshes: the same physics, some 50 ms sooner.
    visual = shared is None or files is not None or method.replan or config.sim.gui
    lap("observe")
    with (
        World.create(spec, seed=request.seed, config=config.sim, visual=visual) as world,
        _pictures(files, spec, world) as pictures,
    ):
        lap("world")
        observation, voxels = shared if shared else (world.observe(), None)
        lap("observe")
        rated = None
        if share and method.costs is CostSource.PROVIDER:
            rated = share.load_costs(key, request.costs)
        if rated is None:
            rated = object_costs(request, method.costs, spec, observation)
            if share and method.costs is CostSource.PROVIDER:
                share.save_costs(key, request.costs, *rated)
        costs, provider, warnings = rated
        lap("costs")
        seen = perceive(spec, observation, costs, push_rng, config.fusion, config.costmap, voxels)
        if share and shared is None:
            share.save(key, observation, seen.voxels)
        times.update(seen.stage_times_s)
        watch.restart()
        warnings += list(seen.voxels.warnings)
        start = ToolPose(spec.start[0], spec.start[1], math.radians(spec.start[2]))
        planner = method.make_planner()
        context = SceneContext.from_frames(observation.frames, scene_labels(spec))
        problem = PlanProblem(
            seen.maps,
            start,
            config=config.astar,
            motion=config.motion,
            budget=config.budget,
            context=context,
        )
        plan = planner.plan(problem, plan_rng)
        lap("plan")
        planning_s = plan.planning_time_s
        if method.rehearse and plan.found:
            # Its seconds hold the rehearsals and every re-plan among them.
            rehearsed = rehearsed_plan(problem, plan, planner, seen.voxels, config.sim, plan_rng)
            plan, planning_s = rehearsed.plan, planning_s + rehearsed.seconds
            warnings += list(rehearsed.notes)
            lap("rehearse")
        common = dict(
            scene=spec.name,
            method=request.method,
            seed=request.seed,
            costs=provider,
            status=plan.status.value,
            plan_message="" if plan.found else plan.message,
            plan_cost=plan.cost.total if plan.found else 0.0,
            object_costs=costs,
        )
        if not plan.found:
            m = no_motion_metrics(spec)
            result = TrialResult(
                **common,
                ended=TrialEnd.NO_PLAN,
                planning_time_s=plan.planning_time_s,
                displacement=m.displacement,
                stage_times_s=times,
                warnings=warnings,
            )
            return pictures.finish(result, observation, seen.maps, None)
        pictures.planned(plan)
        rngs, perception = (push_rng, plan_rng), (config.fusion, config.costmap)
        loop = _ClosedLoop(world, spec, planner, costs, rngs, perception, method.replan, pictures)
        rollout = loop.run(problem, plan)
        times.update(loop.times)
        watch.restart()
        warnings += loop.warnings
        m = trial_metrics(rollout, spec, world.gripper_distance(spec.target))
        lap("metrics")
        common |= dict(
            planning_time_s=planning_s + loop.replanning_time_s,
            execution_duration_s=rollout.duration_s,
            primitives=[dataclasses.asdict(p) for p in loop.primitives],
            warnings=warnings,
        )
        ended = TrialEnd.REACHED if m.reach_target else _ENDS.get(rollout.end, TrialEnd.MISSED)
        result = TrialResult(
            **common,
            ended=ended,
            reach_target=m.reach_target,
            path_cost=m.path_cost,
            contact_duration=m.contact_duration,
            displacement=m.displacement,
            unsafe_displacement=m.unsafe_displacement,
            success=m.success,
            touched=list(m.touched),
            stage_times_s=times,
        )
        return pictures.finish(result, observation, seen.maps, rollout)


class _NoPictures:
    """A trial that writes no pictures."""

    recorder = None

    def planned(self, plan) -> None:
        pass

    def finish(self, result, observation, maps, rollout) -> TrialResult:
        return result

    def __enter__(self) -> _NoPictures:
        return self

    def __exit__(self, *exc) -> None:
        pass


def _pictures(files: TrialFiles | None, spec, world) -> _Pictures | _NoPictures:
    return _Pictures(files, spec, world) if files and files.paths() else _NoPictures()


class _Pictures:
    """A trial's video and figure, fed as the trial goes: the recorder renders the front
    camera during every execution (`sim/recording.py`), each plan is drawn from the moment
    it is made, and `finish` closes the video and writes the figure. Nothing here touches
    the trial's random generators or its world's state (rendering reads poses only)."""

    def __init__(self, files: TrialFiles, spec, world: World):
        self.files, self.spec, self.world = files, spec, world
        self.plans: list = []
        self.video = None
        self.recorder = None
        if files.video is not None:
            from impact.sim.cameras import intrinsics_of, world_from_camera
            from impact.sim.recording import (
                VIDEO_FPS,
                VIDEO_SIZE,
                CameraRecorder,
                recording_camera,
            )
            from impact.viz.video import TrialVideo

            cam = recording_camera(world.config.cameras, files.video_size or VIDEO_SIZE)
            K, T = intrinsics_of(cam), world_from_camera(cam)
            size = (cam.width, cam.height)
            self.video = TrialVideo(
                files.video, size, K, T, spec.target, VIDEO_FPS, files.study_video
            )
            self.recorder = CameraRecorder(self.video, cam, VIDEO_FPS)

    def __enter__(self) -> _Pictures:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.video is not None:  # the trial raised before `finish`: no half video
            self.video.discard()

    def planned(self, plan) -> None:
        """The plan executed from now on (the first, or a re-plan)."""
        self.plans.append(plan)
        if self.video is not None:
            self.video.show_plan(plan.path_xy(), _pushes(plan))

    def finish(
        self, result: TrialResult, observation, maps, rollout: Rollout | None
    ) -> TrialResult:
        """Close the video and write the figure; `result`, with a warning for a picture that
        could not be written (a full disk, say): a picture never changes a trial's result."""
        failed = []
        if self.video is not None:
            video, self.video = self.video, None
            try:
                self.recorder.start(self.world)  # without a plan: the one frame of the scene
                video.close()
            except Exception as exc:
                video.discard()
                failed.append(f"the video was not written ({type(exc).__name__}: {exc})")
        if self.files.figure is not None:
            from impact.viz.trial_figure import trial_figure

            try:
                picture = self._picture(result, observation, maps, rollout)
                trial_figure(picture, self.files.figure)
            except Exception as exc:
                failed.append(f"the figure was not written ({type(exc).__name__}: {exc})")
        if not failed:
            return result
        return result.model_copy(update={"warnings": [*result.warnings, *failed]})

    def _picture(self, result: TrialResult, observation, maps, rollout: Rollout | None):
        from impact.perception.marks import mark_objects
        from impact.semantics.rating import scene_labels
        from impact.viz.trial_figure import TrialPicture

        world, spec = self.world, self.spec
        names = world.object_names
        if rollout is None:
            first = last = world.object_poses()
            contact, dt = np.zeros((0, len(names)), dtype=bool), world.config.time_step_s
            executed = np.zeros((0, 2))
        else:
            first, last = rollout.poses[0], rollout.poses[-1]
            contact, dt = rollout.contact, rollout.time_step_s
            executed = rollout.tool_path[:, :2]
        objects = object_traces(world, first, last, contact, dt, result.displacement)
        outcome = "success" if result.success else "failure"
        status = "" if result.status == "found" else f" ({result.status})"
        return TrialPicture(
            title=f"{spec.name} / {result.method} / seed {result.seed}: "
            f"{result.ended.value}{status}, {outcome}",
            marked_image=mark_objects(observation.front, spec.names, scene_labels(spec)).image,
            maps=maps,
            planned_xy=tuple(plan.path_xy() for plan in self.plans),
            pushes_xy=tuple(p for plan in self.plans for p in _pushes(plan)),
            executed_xy=executed,
            objects=objects,
            target=spec.target,
        )


def object_traces(world: World, first, last, contact: np.ndarray, dt: float, displacement):
    """Each object of `world` for the trial figure: its footprint at the `first` and `last`
    logged poses, its displacement [m], and how long and from when the robot touched it
    (`contact`: a row of booleans per step of `dt` seconds)."""
    from impact.viz.trial_figure import ObjectTrace

    traces = []
    for j, name in enumerate(world.object_names):
        touched = contact[:, j]
        traces.append(
            ObjectTrace(
                name=name,
                start_xy=world.footprint_at(name, first[j]),
                end_xy=world.footprint_at(name, last[j]),
                displacement_m=displacement.get(name, 0.0),
                contact_s=float(touched.sum() * dt),
                first_contact_s=float(np.argmax(touched) * dt) if touched.any() else None,
            )
        )
    return tuple(traces)


def _pushes(plan) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    return [(tuple(p.start), tuple(p.end)) for p in plan.primitives if isinstance(p, Push)]
