"""RRT and RRT* through OMPL in 3D over the voxel grid V (paper Sec. V-B baselines).

The tool centre moves in R^3 over the workspace. With a cost provider, a tool pose is invalid
when the gripper's volume meets a high-cost voxel and costs the mean voxel cost under it
otherwise; collision-free variants make every non-target object voxel invalid. RRT* minimises
path length weighted by that cost (path_cost_weight); RRT takes its first solution.

Each solve runs in a forked child process: OMPL seeds its random generators once per process
(`ompl.util.RNG.setSeed` works only before the first generator exists), so a fresh child per
solve is what makes "same seed, same plan" hold. Budgets are counted in planner iterations
(deterministic) with the wall-clock budget as a safety cap.
"""

from __future__ import annotations

import itertools
import math
import multiprocessing as mp
import os
import time
from dataclasses import dataclass

import numpy as np
from scipy import signal

from impact.planning.gripper import (
    HAND_TOP_ABOVE_TOOL_M,
    GripperFootprint,
)
from impact.planning.layers import reachable_cells
from impact.planning.types import (
    CostTerms,
    MapKind,
    Move,
    PlanProblem,
    PlanResult,
    PlanStatus,
    ToolWaypoint,
)
from impact.planning.waypoints import FINGERTIP_BELOW_TOOL_M, approach_point, touch_height_m
from impact.processes import die_with_parent
from impact.robot.occupancy import arm_meets, wrist_meets

MAX_GOAL_STATES = 48
_SAMPLING_MESSAGES = {
    "invalid_start": "the gripper at the start pose (height {z:.2f} m) meets a forbidden voxel",
    "budget_exhausted": "no solution within the budget ({iters} iterations)",
}
CHILD_GRACE_S = 30.0  # how long past its time budget a solve may take before it is killed


@dataclass(frozen=True)
class SamplingOptions:
    """Which sampling planner, and how it treats objects."""

    name: str
    algorithm: str = "rrtstar"  # "rrt" or "rrtstar"
    collision_free: bool = False
    iterations: int = 1500  # planner iterations (termination checks)
    path_cost_weight: float = 1.0  # RRT*: motion cost = length x (1 + w x mean voxel cost)
    z_range_m: tuple[float, float] = (0.02, 0.35)
    goal_max_height_m: float = 0.12  # goal poses keep the tool this low
    stop_at_first: bool = False  # end at the first exact solution (time-to-first benchmarks)


@dataclass(frozen=True)
class _Grids:
    origin: np.ndarray
    cell: float
    blocked: np.ndarray  # (nx, ny, nz) bool: tool pose invalid
    cost: np.ndarray  # (nx, ny, nz) float: mean voxel cost under the gripper
    goals: np.ndarray  # (K, 3) candidate goal positions, metres


def _under(layer: np.ndarray, kernel: np.ndarray, centre: tuple[int, int, int]) -> np.ndarray:
    """Σ of `layer` over the kernel placed with `centre` on each voxel (off-grid counts 0)."""
    full = signal.fftconvolve(layer.astype(float), kernel[::-1, ::-1, ::-1], mode="full")
    kx, ky, kz = kernel.shape
    cx, cy, cz = centre
    sl = tuple(
        slice(k - 1 - c, k - 1 - c + n)
        for k, c, n in zip((kx, ky, kz), (cx, cy, cz), layer.shape, strict=True)
    )
    out = full[sl]
    return np.where(np.abs(out) < 1e-9, 0.0, out)


def _gripper_kernels(cell: float, yaw: float, gripper: GripperFootprint):
    """3D kernels (and centre index) of the hand and of the fingers at `yaw` [rad]: the
    A*'s footprints, the hand from its underside up, the fingers from their tips up to the
    hand (the same gripper the A* checks, `planning.gripper`)."""
    out = []
    for fingers, (z0, z1) in (
        (False, (gripper.hand_above_tool_m, HAND_TOP_ABOVE_TOOL_M)),
        (True, (-FINGERTIP_BELOW_TOOL_M, gripper.hand_above_tool_m)),
    ):
        k2 = gripper.kernel(yaw, cell, fingers=fingers)
        k_lo, k_hi = math.floor(z0 / cell + 1e-9), math.ceil(z1 / cell - 1e-9)
        # Slices from min(k_lo, 0) to k_hi relative to the tool's voxel (the centre must lie
        # in the kernel), empty below k_lo.
        base = min(k_lo, 0)
        k = np.zeros((*k2.shape, k_hi - base + 1))
        k[:, :, k_lo - base :] = k2[:, :, None]
        r = k2.shape[0] // 2
        out.append((k, (r, r, -base)))
    return out


def blocked_poses(problem: PlanProblem, forbidden_names, yaw: float) -> np.ndarray:
    """(nx, ny, nz) bool: tool voxels where the gripper at `yaw` meets a voxel of
    `forbidden_names`, or where the arm above it (links 1-6, and link 7 at that yaw;
    `impact.robot.occupancy`, the tool at the voxel's bottom, where the arm is lowest)
    meets the column of one of them or of the target, or where the arm cannot hold the
    tool (`unreachable_voxels`). The A*'s validity at its travel height is the same test
    (`build_layers`; `tests/planning/test_one_robot_model.py`)."""
    maps = problem.maps
    g = maps.grid
    ids = [maps.label_names.index(n) for n in forbidden_names]
    forbidden = np.isin(maps.labels, ids)
    blocked = np.zeros(maps.labels.shape, dtype=bool)
    for k, c in _gripper_kernels(g.cell_m, yaw, problem.gripper):
        blocked |= _under(forbidden, k, c) > 0.5
    nx, ny, nz = blocked.shape
    blocked |= unreachable_voxels(problem)
    tops = maps.tops_m((*forbidden_names, maps.target))
    if np.isfinite(tops).any():
        cells = np.argwhere(np.ones((nx, ny), dtype=bool))
        for kz in range(nz):
            # A tool anywhere in voxel kz: the arm is lowest with the tool at its bottom.
            z = g.origin[2] + kz * g.cell_m
            blocked[:, :, kz] |= arm_meets(tops, g.origin[:2], g.cell_m, cells, z).reshape(nx, ny)
            blocked[:, :, kz] |= wrist_meets(tops, g.cell_m, z, yaw)
    return blocked


def unreachable_voxels(problem: PlanProblem) -> np.ndarray:
    """(nx, ny, nz) bool: tool voxels where the executor's planar posture cannot hold the
    tool, at the voxel's bottom or top (`planning.layers.reachable_cells`; the A* makes the
    same cells invalid at its travel height); none without `MotionConfig.arm_reach`."""
    maps = problem.maps
    g = maps.grid
    nz = maps.labels.shape[2]
    if not problem.motion.arm_reach:
        return np.zeros(maps.labels.shape, dtype=bool)
    # voxel kz spans the heights of levels kz and kz + 1
    levels = [reachable_cells(maps, g.origin[2] + k * g.cell_m) for k in range(nz + 1)]
    return np.stack([~(levels[k] & levels[k + 1]) for k in range(nz)], axis=-1)


def build_grids(
    problem: PlanProblem, opts: SamplingOptions, blocked: np.ndarray | None = None
) -> _Grids:
    """The validity, cost and goal grids of one solve. `blocked`: (nx, ny, nz) bool tool
    voxels that are invalid, in place of the gripper-and-arm model over the forbidden
    objects (a learned collision function, `impact.lapp`)."""
    maps = problem.maps
    g = maps.grid
    labels = maps.labels
    target_id = maps.label_names.index(maps.target)
    others = [n for n in maps.names if n != maps.target]
    object_ids = [maps.label_names.index(n) for n in others]
    is_object = np.isin(labels, object_ids)
    forbidden_names = others if opts.collision_free else list(maps.high_cost_objects)
    forbidden = np.isin(labels, [maps.label_names.index(n) for n in forbidden_names])
    if blocked is None:
        blocked = blocked_poses(problem, forbidden_names, problem.start.yaw)
    else:  # a learned collision function; the robot's reach is still the robot's
        blocked = blocked | unreachable_voxels(problem)
    k_lo = math.floor(opts.z_range_m[0] / g.cell_m)
    blocked[:, :, :k_lo] = True  # the table top and below
    (kh, ch), (kf, cf) = _gripper_kernels(g.cell_m, problem.start.yaw, problem.gripper)
    low_cost = np.where(is_object & ~forbidden, np.maximum(maps.V, 0.0), 0.0)
    cost = (_under(low_cost, kh, ch) + _under(low_cost, kf, cf)) / (kh.sum() + kf.sum())
    touching = (_under(labels == target_id, kf, cf) > 0.5) & ~blocked
    z_top = math.floor(opts.goal_max_height_m / g.cell_m)
    touching[:, :, z_top + 1 :] = False
    idx = np.argwhere(touching)
    origin = np.asarray(g.origin)
    pts = origin + (idx + 0.5) * g.cell_m
    if len(pts) > MAX_GOAL_STATES:
        start = np.array([problem.start.x, problem.start.y, problem.motion.approach_height_m])
        order = np.argsort(np.linalg.norm(pts - start, axis=1), kind="stable")
        pick = order[np.linspace(0, len(order) - 1, MAX_GOAL_STATES).round().astype(int)]
        pts = pts[np.sort(pick)]
    return _Grids(origin, g.cell_m, blocked, cost, pts)


# With no cost anywhere, RRT* uses OMPL's path-length objective (False: always the Python
# objective; the tests compare the two).
LENGTH_WHEN_COST_FREE = True


def _solve_in_child(
    conn, grids: _Grids, start, opts: SamplingOptions, seed: int, time_s: float, parent: int
):
    """Runs in the forked child: set OMPL's seed, solve, send (status, path, cost, iters).
    It dies with its parent (a trial stopped at its wall-clock limit is SIGKILLed)."""
    die_with_parent(parent)
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(seed)
        nx, ny, nz = grids.blocked.shape
        lo = grids.origin
        hi = lo + np.array([nx, ny, nz]) * grids.cell
        space = ob.RealVectorStateSpace(3)
        bounds = ob.RealVectorBounds(3)
        z_lo, z_hi = opts.z_range_m
        for i, (a, b) in enumerate(((lo[0], hi[0]), (lo[1], hi[1]), (z_lo, min(z_hi, hi[2])))):
            bounds.setLow(i, float(a))
            bounds.setHigh(i, float(b))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        # OMPL calls back into Python for every state and motion (RRT* about half a million
        # motion costs per solve), so the grids are flat Python lists, read by flat index.
        blocked, cost = grids.blocked.ravel().tolist(), grids.cost.ravel().tolist()
        cell = float(grids.cell)
        ox, oy, oz = (float(v) for v in lo)
        x_hi, y_hi, z_hi = nx - 1, ny - 1, nz - 1

        def voxel(x: float, y: float, z: float) -> int:
            """The flat index of the voxel holding (x, y, z), clamped to the grid."""
            i, j, k = int((x - ox) / cell), int((y - oy) / cell), int((z - oz) / cell)
            i = 0 if i < 0 else (x_hi if i > x_hi else i)
            j = 0 if j < 0 else (y_hi if j > y_hi else j)
            k = 0 if k < 0 else (z_hi if k > z_hi else k)
            return (i * ny + j) * nz + k

        def valid(s) -> bool:
            return not blocked[voxel(s[0], s[1], s[2])]

        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(0.5 * cell / float(np.max(hi - lo)))

        start_state = space.allocState()
        for i in range(3):
            start_state[i] = float(start[i])
        if not valid(start_state):
            conn.send(("invalid_start", [], 0.0, 0))
            return
        goals = ob.GoalStates(si)
        for p in grids.goals:
            st = space.allocState()
            for i in range(3):
                st[i] = float(p[i])
            goals.addState(st)
        ss.setStartState(start_state)
        ss.setGoal(goals)

        class Objective(ob.OptimizationObjective):
            def __init__(self, si_):
                super().__init__(si_)
                self._si = si_

            def stateCost(self, s):  # noqa: N802 - OMPL's name
                return ob.Cost(cost[voxel(s[0], s[1], s[2])])

            def motionCost(self, s1, s2):  # noqa: N802 - OMPL's name
                # The Euclidean distance summed in the order of OMPL's RealVectorStateSpace
                # (so it equals si.distance bit for bit; tested), without a call into C++.
                x1, y1, z1, x2, y2, z2 = s1[0], s1[1], s1[2], s2[0], s2[1], s2[2]
                dx, dy, dz = x1 - x2, y1 - y2, z1 - z2
                d = math.sqrt(dx * dx + dy * dy + dz * dz)
                c1 = seen.get((x1, y1, z1))
                if c1 is None:
                    c1 = seen[x1, y1, z1] = cost[voxel(x1, y1, z1)]
                c2 = seen.get((x2, y2, z2))
                if c2 is None:
                    c2 = seen[x2, y2, z2] = cost[voxel(x2, y2, z2)]
                return ob.Cost(d * (1.0 + weight * (0.5 * (c1 + c2))))

        weight = float(opts.path_cost_weight)
        seen: dict[tuple[float, float, float], float] = {}  # a state's cost, by its position
        if LENGTH_WHEN_COST_FREE and (weight == 0.0 or not any(cost)):
            # Every motion costs its length: OMPL's own objective, in C++, gives the same
            # costs bit for bit (the distance above is OMPL's) and so the same tree, at a
            # fraction of the time (collision-free and same-cost RRT*; tested).
            objective = ob.PathLengthOptimizationObjective(si)
        else:
            objective = Objective(si)
        ss.setOptimizationObjective(objective)
        planner = og.RRTstar(si) if opts.algorithm == "rrtstar" else og.RRT(si)
        ss.setPlanner(planner)
        count = [0]
        t0 = time.perf_counter()

        def stop() -> bool:
            count[0] += 1
            first = opts.stop_at_first and opts.algorithm == "rrtstar"
            if first and math.isfinite(planner.bestCost().value()):
                return True
            return count[0] > opts.iterations or time.perf_counter() - t0 > time_s

        status = ss.solve(ob.PlannerTerminationCondition(stop))
        if not ss.haveExactSolutionPath():
            conn.send(("budget_exhausted", [], 0.0, count[0]))
            return
        if opts.algorithm == "rrt":
            ss.simplifySolution()
        path = ss.getSolutionPath()
        pts = [[path.getState(i)[d] for d in range(3)] for i in range(path.getStateCount())]
        conn.send(("found", pts, float(path.cost(objective).value()), count[0]))
        del status
    except Exception as exc:  # reported to the parent, which raises it
        conn.send(("error", repr(exc), 0.0, 0))
    finally:
        conn.close()


class SamplingPlanner:
    """OMPL RRT / RRT* over V; see the module docstring."""

    def __init__(self, options: SamplingOptions):
        self.options = options
        self.name = options.name
        self.uses = frozenset({MapKind.V})
        self.allows_contact = not options.collision_free

    def grids(self, problem: PlanProblem) -> _Grids:
        """Validity, cost and goals of one solve (a subclass may learn its validity)."""
        return build_grids(problem, self.options)

    def plan(self, problem: PlanProblem, rng: np.random.Generator) -> PlanResult:
        t0 = time.perf_counter()
        opts = self.options
        grids = self.grids(problem)
        if len(grids.goals) == 0:
            return PlanResult(
                self.name,
                PlanStatus.NO_PATH,
                planning_time_s=time.perf_counter() - t0,
                message="no valid tool pose touches the target",
            )
        seed = int(rng.integers(1, 2**31 - 1))
        start = (problem.start.x, problem.start.y, problem.motion.approach_height_m)
        ctx = mp.get_context("fork")
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(
            target=_solve_in_child,
            args=(child, grids, start, opts, seed, problem.budget.time_s, os.getpid()),
            daemon=True,
        )
        proc.start()
        child.close()
        try:
            # The child stops itself at the time budget; past that plus a margin it is hung.
            if parent.poll(problem.budget.time_s + CHILD_GRACE_S):
                status, payload, cost, iters = parent.recv()
            else:
                status, payload, cost, iters = "error", "the OMPL process hung", 0.0, 0
        except EOFError:
            status, payload, cost, iters = "error", "the OMPL process died", 0.0, 0
        finally:
            parent.close()
            proc.join(timeout=5)
            if proc.is_alive():
                proc.kill()
                proc.join()
            proc.close()
        elapsed = time.perf_counter() - t0
        if status == "error":
            raise RuntimeError(f"{self.name}: OMPL failed: {payload}")
        if status != "found":
            return PlanResult(
                self.name,
                PlanStatus(status),
                expansions=iters,
                planning_time_s=elapsed,
                message=_SAMPLING_MESSAGES.get(status, "{iters} iterations").format(
                    iters=iters, z=start[2]
                ),
            )
        pts = np.asarray(payload)
        # Like the A* plans: end at touch height, closing in on the target.
        z_touch = min(float(pts[-1, 2]), touch_height_m(problem))
        tx, ty = approach_point(problem, float(pts[-1, 0]), float(pts[-1, 1]), z_touch)
        pts = np.vstack([pts, [pts[-1, 0], pts[-1, 1], z_touch], [tx, ty, z_touch]])
        yaw = problem.start.yaw
        waypoints = tuple(ToolWaypoint(float(x), float(y), float(z), yaw) for x, y, z in pts)
        prims = tuple(
            Move((float(a[0]), float(a[1])), (float(b[0]), float(b[1])))
            for a, b in itertools.pairwise(pts)
        )
        return PlanResult(
            self.name, PlanStatus.FOUND, prims, waypoints, CostTerms(path=cost), iters, elapsed
        )
