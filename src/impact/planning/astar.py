"""Contact-aware A* over (p, r, D) with Move, Rotate and Push (paper Sec. IV-B-2, app. C).

g(s') = g(s) + C(a) + P(s'). h starts as λ_m x the grid distance to where the gripper
touches the target, around the fixed obstacles: it never overestimates, because every
primitive pays at least λ_m per cell the tool advances (a Push pays λ_p + λ_s M'[contact] +
λ_m d: the paper's push cost plus the tool's travel, without which a long push would be a
cheap way to travel). Once an arrangement D is expanded, h is its own cost-to-go with the
least P(s) ahead, or a push's floor on top of the distance (`_Search.arrangement_h`).
One class serves IMPACT and its ablations; the options say which map prices the cells,
whether pushes exist and whether a push outcome is checked against the map (directional).
Where the start is unusable at travel height, the search begins after a Transit
(`planning.descent`); pushes may stop short of D (`AStarConfig.push_fractions`). The loop
itself (pops, h, Moves, Rotates) is compiled (`planning.compiled`, driven by `_Loop`); an
arrangement's tables and the Pushes are computed here.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from impact.costmap.push import SWEEP_STEP_CELLS
from impact.planning.descent import inside_at_start_height, start_states
from impact.planning.gripper import bin_of_yaw, yaw_of_bin
from impact.planning.layers import SearchLayers, build_layers, penalised_cost_to_go
from impact.planning.types import (
    CostTerms,
    MapKind,
    Move,
    PlanProblem,
    PlanResult,
    PlanStatus,
    Push,
    Rotate,
    Transit,
)
from impact.planning.waypoints import (
    FINGERTIP_BELOW_TOOL_M,
    plan_waypoints,
    touch_height_m,
    touch_height_wanted_m,
)

NEIGHBOURS = tuple(
    (di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj
)


@dataclass(frozen=True)
class AStarOptions:
    """Which variant: the map it prices cells with, pushes, directional outcome checks."""

    name: str
    map_kind: MapKind = MapKind.M_PRIME
    allow_push: bool = True
    directional: bool = True  # refuse pushes that drive an object into high-cost/target
    collision_free: bool = False  # every non-target object is a fixed obstacle
    # A transit may fly above everything to any free descent point, not only the nearest
    # ones where the start is unusable (a 3D way in; not the paper's planar planner).
    descend_anywhere: bool = False


class ContactAwareAStar:
    """A* on the 2D cost map with the gripper footprint; see the module docstring."""

    def __init__(self, options: AStarOptions):
        self.options = options
        self.name = options.name
        self.uses = frozenset({options.map_kind})
        self.allows_contact = not options.collision_free

    def plan(self, problem: PlanProblem, rng: np.random.Generator) -> PlanResult:
        """Search at each admissible travel height, highest first, and return the first
        plan found (else the last height's answer); `rng` is unused (A* is deterministic)
        but kept for the protocol. The heights share one budget of search steps
        (`Budget.steps`); a height that exhausts it ends the plan."""
        del rng
        t0 = time.perf_counter()
        result, expansions, built, heights, spent = None, 0, 0, 0, 0
        for height in travel_heights(problem):
            motion = problem.motion.model_copy(update={"travel_height_m": height})
            search = self._search_at(dataclasses.replace(problem, motion=motion), t0, spent)
            result = search.run(self.name)
            expansions += result.expansions
            built += search.built
            spent = search.steps(result.expansions)
            heights += 1
            if result.found or result.status is PlanStatus.BUDGET_EXHAUSTED:
                break
        # Say which limit ended the search, over all heights.
        message = result.message
        if result.status is PlanStatus.BUDGET_EXHAUSTED:
            budget = problem.budget
            limit = (
                f"the {budget.time_s:g} s wall-clock cap was reached"
                if search.ran_out == "time"
                else f"the {budget.steps}-step budget ran out"
            )
            over = f" over {heights} travel heights" if heights > 1 else ""
            each = "arrangement" if built == 1 else "arrangements"
            message = f"{limit} after {expansions} expansions and {built} {each}{over}"
        return dataclasses.replace(
            result, expansions=expansions, arrangements=built, message=message
        )

    def _search_at(self, problem: PlanProblem, t0: float, spent: int) -> _Search:
        opts, cfg, maps = self.options, problem.config, problem.maps
        height = problem.motion.travel_height_m
        values = maps.M_prime if opts.map_kind is MapKind.M_PRIME else maps.M
        # An object to avoid is an obstacle at every height, low ones too.
        under = objects_under(maps, height) - problem.avoid
        others = tuple(n for n in maps.names if n != maps.target and n not in under)
        if opts.collision_free:
            pushable, fixed = (), others
        else:
            avoid = problem.avoid
            pushable = tuple(n for n in others if maps.is_low_cost(n) and n not in avoid)
            fixed = tuple(n for n in others if n not in pushable)
        goal, landing = None, None
        touch = descent_height_m(problem)
        if touch is not None:
            goal, landing = _last_descent(
                maps, values, pushable, (*fixed, *sorted(under)), problem, touch
            )
        reach = problem.motion.arm_reach
        layers = build_layers(
            maps, values, pushable, fixed, problem.gripper, cfg, height, goal, reach
        )
        return _Search(layers, problem, opts, t0, landing, spent)


def _last_descent(maps, values, pushable, fixed, problem: PlanProblem, touch_m: float):
    """Where a last descent to touch height `touch_m` [m] may end: per yaw bin, (nx, ny) bool,
    the gripper touching the target there with nothing fixed under it and the arm meeting
    nothing; and per pushable object (in `pushable`'s order) its own per-bin flat lists of
    cells where the gripper or arm at touch height would meet it at zero displacement (None
    for an object that stays below the fingertips even there)."""
    under = objects_under(maps, touch_m) - problem.avoid
    below = tuple(n for n in pushable if n not in under)
    layers = build_layers(
        maps,
        values,
        below,
        tuple(n for n in fixed if n not in under),
        problem.gripper,
        problem.config,
        touch_m,
        arm_reach=problem.motion.arm_reach,
    )
    goal = tuple(g & ~inv for g, inv in zip(layers.goal, layers.invalid, strict=True))
    hits = {o.name: [a.ravel().tolist() for a in o.hit] for o in layers.objects}
    return goal, [hits.get(n) for n in pushable]


def travel_heights(problem: PlanProblem) -> list[float]:
    """The travel heights [m] to plan at, highest first: each raised height the target's
    top reaches (so the gripper touches it at that height), or every raised height with
    `AStarConfig.descend_to_target` (the last descent to a lower target is then checked),
    then the base travel height."""
    m = problem.motion
    top = problem.maps.top_m(problem.maps.target)
    raised = sorted((h for h in m.raised_travel_heights_m if h > m.travel_height_m), reverse=True)
    if problem.config.descend_to_target:
        return [*raised, m.travel_height_m]
    return [h for h in raised if touch_height_wanted_m(top) >= h] + [m.travel_height_m]


def descent_height_m(problem: PlanProblem) -> float | None:
    """The tool height [m] of a checked last descent at this travel height: where the
    gripper touches a target lower than the travel height; None when it touches it there."""
    m = problem.motion
    if not problem.config.descend_to_target:
        return None
    touch = touch_height_m(problem)
    return touch if touch < m.travel_height_m - 1e-9 else None


def objects_under(maps, travel_height_m: float) -> set[str]:
    """Objects whose perceived top stays below the fingertips at this travel height: the
    gripper passes over them, so they are neither obstacles nor pushed (their cells are
    still priced by the map under the gripper)."""
    reach = travel_height_m - FINGERTIP_BELOW_TOOL_M
    return {n for n in maps.names if n != maps.target and maps.top_m(n) <= reach}


class _Search:
    def __init__(
        self,
        layers: SearchLayers,
        problem: PlanProblem,
        opts: AStarOptions,
        t0: float,
        landing: list | None = None,
        spent: int = 0,
    ):
        self.L = layers
        # With a checked last descent: per pushable object, per bin, the cells (in its own
        # frame) where the gripper coming down would meet it; a goal there is no goal.
        self.landing = landing
        self.problem = problem
        self.opts = opts
        self.cfg = problem.config
        self.t0 = t0
        self.spent = spent  # search steps used by earlier travel heights of the same plan
        self.ran_out = ""  # "steps" or "time" once the search is stopped by its budget
        self.grid = problem.maps.grid
        self.n_obj = len(layers.objects)
        self.push_cells = problem.config.push_max_m / self.grid.cell_m
        self.cos_max = math.cos(math.radians(problem.config.push_max_angle_deg))
        # Flat Python lists: a scalar look-up in a list is several times faster than in numpy.
        self.nx, self.ny = layers.shape
        self.inv = [a.ravel().tolist() for a in layers.invalid]
        self.base = [a.ravel().tolist() for a in layers.base_mean]
        self.prox = [a.ravel().tolist() for a in layers.proximity]
        self.obj = [
            (
                [a.ravel().tolist() for a in o.hit],
                [a.ravel().tolist() for a in o.mean],
                [a.ravel().tolist() for a in o.over_max],
                [a.ravel().tolist() for a in o.count],
                [a.ravel().tolist() for a in o.graze],
            )
            for o in layers.objects
        ]
        self._contacts: dict = {}
        self._sweeps: dict = {}
        self._placements: dict = {}
        self._depths: dict[int, np.ndarray] = {}
        self._drags: dict[int, np.ndarray] = {}
        self.drag_cells = problem.config.drag_m / self.grid.cell_m if opts.directional else 0.0
        self._cost_to_go: dict[int, np.ndarray] = {}
        self._least_enter: dict[int, np.ndarray] = {}
        self._may_push: dict[tuple, bool] = {}
        # The least a Push can cost (λ_p + λ_s M' at the cheapest contact of any pushable
        # object): a plan that still pushes pays at least this on top of its travel.
        least_m = min((float(o.values.min()) for o in layers.objects if len(o.values)), default=0)
        self.push_floor = max(0.0, problem.config.lambda_p + problem.config.lambda_s * least_m)
        self._goal_any = np.logical_or.reduce(list(layers.goal))
        self.transits: dict[tuple, tuple[float, float]] = {}  # source -> (C(transit), P)
        self.transit_height = problem.motion.approach_height_m
        ii, jj = np.indices(layers.shape)
        self._interior = (ii > 0) & (ii < self.nx - 1) & (jj > 0) & (jj < self.ny - 1)
        lam = problem.config.lambda_m
        self._offsets = tuple((di * self.ny + dj, di, dj, lam * d) for di, dj, d in NEIGHBOURS)
        self.h = layers.heuristic.ravel().tolist()
        # A state is (i, j, yaw bin, arrangement id): D is interned, so keys hash as ints.
        self.arrangements: list[tuple] = []
        self._arrangement_ids: dict[tuple, int] = {}
        self.state(0, 0, 0, ((0, 0),) * self.n_obj)

    def state(self, i: int, j: int, b: int, disp: tuple) -> tuple[int, int, int, int]:
        """The search key of the tool at cell (i, j), yaw bin b, with the objects at D."""
        a = self._arrangement_ids.get(disp)
        if a is None:
            a = self._arrangement_ids[disp] = len(self.arrangements)
            self.arrangements.append(disp)
        return (i, j, b, a)

    @property
    def built(self) -> int:
        """How many arrangements' tables this search has built."""
        return len(self._placements)

    def steps(self, expansions: int) -> int:
        """Search steps used so far, earlier travel heights included (`Budget.steps`)."""
        return self.spent + expansions + self.problem.budget.arrangement_steps * self.built

    # -- state evaluation ---------------------------------------------------------------
    def penalty(self, i: int, j: int, b: int, disp: tuple) -> float | None:
        """P(s), or None when the placement is invalid."""
        nx, ny = self.nx, self.ny
        if not (0 <= i < nx and 0 <= j < ny):
            return None
        at = i * ny + j
        if self.inv[b][at]:
            return None
        mean = self.base[b][at]
        contact = False
        for (hit, omean, over, _, graze), (dx, dy) in zip(self.obj, disp, strict=True):
            oi, oj = i - dx, j - dy
            if 0 <= oi < nx and 0 <= oj < ny:
                o_at = oi * ny + oj
                if hit[b][o_at]:
                    if over[b][o_at]:
                        return None
                    contact = True
                    mean += omean[b][o_at]
                elif graze[b][o_at]:
                    contact = True
        cfg = self.cfg
        return cfg.w_mean * max(0.0, mean) + cfg.w_contact * contact + self.prox[b][at]

    def placements(self, a: int) -> tuple[np.ndarray, np.ndarray]:
        """For one arrangement D of the pushable objects (by id): P(s) at every cell and yaw
        bin, (bins, nx x ny), inf where invalid (the same values as `penalty`), and a bit mask
        per cell of the objects a Push could start on from there (the gripper is next to the
        object, not in it). Computed once per D with numpy: a search expands thousands of
        states per D and meets few distinct D. The map's outer ring is marked invalid, so a
        flat neighbour index never wraps."""
        table = self._placements.get(a)
        if table is not None:
            return table
        disp = self.arrangements[a]
        L, cfg, nx, ny = self.L, self.cfg, self.nx, self.ny
        values = np.empty((L.bins, nx * ny))
        near = np.full((L.bins, nx * ny), -1, dtype=np.int64)  # past 63 objects: every cell
        least = np.full((nx, ny), math.inf)
        ring = np.ones((3, 3), dtype=bool)
        for b in range(L.bins):
            bits = np.zeros((nx, ny), dtype=np.int64)
            mean = L.base_mean[b].copy()
            contact = np.zeros((nx, ny), dtype=bool)
            bad = L.invalid[b] | ~self._interior
            for k, (o, (dx, dy)) in enumerate(zip(L.objects, disp, strict=True)):
                dst, src = _shifted((nx, ny), dx, dy)
                hit = np.zeros((nx, ny), dtype=bool)
                hit[dst] = o.hit[b][src]
                over = np.zeros((nx, ny), dtype=bool)
                over[dst] = o.over_max[b][src]
                bad |= hit & over
                contact |= hit
                contact[dst] |= o.graze[b][src]
                mean[dst] += np.where(o.hit[b][src], o.mean[b][src], 0.0)
                if k < 63:  # an int64 mask; past 63 objects every cell is a candidate
                    beside = ndimage.binary_dilation(hit, structure=ring) & ~hit
                    bits |= beside.astype(np.int64) << k
            p = cfg.w_mean * np.maximum(0.0, mean) + cfg.w_contact * contact + L.proximity[b]
            p = np.where(bad, math.inf, p)
            least = np.minimum(least, p)
            values[b] = p.ravel()
            if self.n_obj < 63:
                near[b] = bits.ravel()
        table = (values, near)
        self._placements[a] = table
        self._least_enter[a] = least  # for `cost_to_go`
        return table

    def depths(self, a: int) -> np.ndarray:
        """For one arrangement D (by id): (bins, nx x ny), how many cells of the
        pushable objects (grown by the contact margin for `move_contact` "leave") lie under
        the gripper there."""
        table = self._depths.get(a)
        if table is not None:
            return table
        disp = self.arrangements[a]
        L, nx, ny = self.L, self.nx, self.ny
        out = np.zeros((L.bins, nx, ny), dtype=np.int64)
        for b in range(L.bins):
            for o, (dx, dy) in zip(L.objects, disp, strict=True):
                dst, src = _shifted((nx, ny), dx, dy)
                out[b][dst] += o.near_count[b][src]
        table = self._depths[a] = out.reshape(L.bins, nx * ny)
        return table

    def drags(self, a: int) -> np.ndarray:
        """For one arrangement D (by id): (bins, nx x ny), a bit mask over
        NEIGHBOURS of the Moves refused into that placement: the gripper touches or grazes
        a pushable object that, carried `drag_m` along the move, would touch a forbidden
        cell or leave less than half of itself on the map (a Push's sweep check). Whether
        the Move approaches the object or leaves it is not asked."""
        table = self._drags.get(a)
        if table is not None:
            return table
        disp = self.arrangements[a]
        L, nx, ny = self.L, self.nx, self.ny
        r, masks = self.drag_cells, []
        for o, (dx, dy) in zip(L.objects, disp, strict=True):
            mask = 0
            for n, (di, dj, norm) in enumerate(NEIGHBOURS):
                to = (dx + round(r * di / norm), dy + round(r * dj / norm))
                if to != (dx, dy) and self._sweep_blocked(o, (dx, dy), to):
                    mask |= 1 << n
            masks.append(mask)
        out = np.zeros((L.bins, nx, ny), dtype=np.int64)
        for b in range(L.bins):
            for o, (dx, dy), mask in zip(L.objects, disp, masks, strict=True):
                if mask:
                    dst, src = _shifted((nx, ny), dx, dy)
                    out[b][dst] |= np.where(o.hit[b][src] | o.graze[b][src], mask, 0)
        table = self._drags[a] = out.reshape(L.bins, nx * ny)
        return table

    def _lands(self, s) -> bool:
        """The last descent from state `s` meets no pushable object where D has put it."""
        i, j, b, a = s
        nx, ny = self.nx, self.ny
        for cells, (dx, dy) in zip(self.landing, self.arrangements[a], strict=True):
            oi, oj = i - dx, j - dy
            if cells is not None and 0 <= oi < nx and 0 <= oj < ny and cells[b][oi * ny + oj]:
                return False
        return True

    def _can_push(self, pushes: tuple) -> bool:
        can = self._may_push.get(pushes)
        if can is None:
            cfg = self.cfg
            can = self._may_push[pushes] = (
                self.opts.allow_push
                and sum(pushes) < cfg.max_pushes
                and any(n < cfg.max_pushes_per_object for n in pushes)
            )
        return can

    def arrangement_h(self, s, pushes) -> float:
        """The admissible and consistent h of state s: a plan from s either pushes nothing
        more, and then pays at least the arrangement's own cost-to-go (`cost_to_go`: every
        object stays where D puts it, each Move its λ_m and the least P(s) of the cell it
        enters), or pushes again and pays at least one Push's floor on top of the relaxed h
        (the pushable objects away). The larger of that and the relaxed h itself."""
        at = s[0] * self.ny + s[1]
        stay = self.cost_to_go(s[3])[at]
        if not self._can_push(pushes):
            return stay
        relaxed = self.h[at]
        return max(relaxed, min(stay, relaxed + self.push_floor))

    def cost_to_go(self, a: int) -> np.ndarray:
        """The least cost to a goal in arrangement `a` with no push, flat per cell: Moves
        through cells where the gripper fits at some yaw with every object where D puts it,
        each paying λ_m per cell and the least P(s) over the yaw bins of the cell it enters
        (`placements`); infinite where the objects, left where they are, shut the way.
        Computed once per arrangement the search expands, on the table it needs anyway."""
        h = self._cost_to_go.get(a)
        if h is None:
            self.placements(a)
            least = self._least_enter.pop(a)
            h = penalised_cost_to_go(least, self._goal_any, self.cfg.lambda_m)
            h = self._cost_to_go[a] = np.ascontiguousarray(h.ravel())
        return h

    # -- search ---------------------------------------------------------------------------
    def run(self, planner: str) -> PlanResult:
        P, cfg, grid = self.problem, self.cfg, self.grid
        si, sj = grid.cell_of_xy(P.start.x, P.start.y)
        sb = bin_of_yaw(P.start.yaw, cfg.yaw_bins)
        pushes0 = (0,) * self.n_obj
        # A start from above must not already be inside something; a re-plan starts where
        # the tool is, at travel height, often touching what it just pushed.
        from_above = P.motion.approach_height_m > P.motion.travel_height_m + 1e-9
        inside = inside_at_start_height(self, si, sj, sb) if from_above else ""
        if inside:
            return self._result(planner, PlanStatus.INVALID_START, 0, message=inside)
        sources, why = start_states(self, si, sj, sb)
        if not sources:
            return self._result(planner, PlanStatus.NO_PATH, 0, message=why)
        if not any(math.isfinite(self.h[s[0] * self.ny + s[1]]) for s, _ in sources):
            message = "fixed obstacles enclose the target at every yaw"
            return self._result(planner, PlanStatus.NO_PATH, 0, message=message)
        return self._loop(planner, sources, pushes0)

    def _loop(self, planner: str, sources, pushes0: tuple) -> PlanResult:
        """The search from `sources` ((state, g) pairs), compiled (`_Loop`)."""
        return _Loop(self, planner).run(sources, pushes0)

    def pushes(self, s, pushes, beside: int):
        i, j, b, a = s
        disp = self.arrangements[a]
        cfg, L = self.cfg, self.L
        nx, ny = L.shape
        for k, o in enumerate(L.objects):
            if not (beside >> k) & 1 or pushes[k] >= cfg.max_pushes_per_object:
                continue
            dx, dy = disp[k]
            hit, count = self.obj[k][0][b], self.obj[k][3][b]
            oi, oj = i - dx, j - dy
            if 0 <= oi < nx and 0 <= oj < ny and hit[oi * ny + oj]:
                continue  # a push starts at first contact, not from inside the object
            for di, dj, norm in NEIGHBOURS:
                ci, cj = i + di - dx, j + dj - dy  # the next cell, in the object's frame
                if not (0 <= ci < nx and 0 <= cj < ny and hit[ci * ny + cj]):
                    continue
                # A push drives the gripper into the object: the next cell of travel covers
                # more of it. Sliding along its side keeps the overlap (a graze, not a push).
                fi, fj = ci + di, cj + dj
                ahead = count[fi * ny + fj] if 0 <= fi < nx and 0 <= fj < ny else 0
                if ahead - count[ci * ny + cj] < cfg.push_min_face_cells:
                    continue
                ux, uy = di / norm, dj / norm
                contact = self._contact(k, i - dx, j - dy, di, dj)
                if contact is None:
                    continue
                c_idx, cos_phi = contact
                if cos_phi < self.cos_max:
                    continue
                shifts = set()
                for fraction in cfg.push_fractions:
                    d = fraction * self.push_cells * cos_phi**cfg.push_gamma
                    shift = (round(d * ux), round(d * uy))
                    if shift in shifts:
                        continue  # a shorter push that rounds to the same cells
                    shifts.add(shift)
                    push = self._push(s, pushes, k, o, (ux, uy), c_idx, cos_phi, shift)
                    if push is not None:
                        yield push

    def _push(self, s, pushes, k, o, u, c_idx, cos_phi, shift):
        """The successor of pushing object k by `shift` cells (along the unit direction u)
        from state s, or None when the push is refused (no motion, a sweep into what it
        must not touch, an invalid placement on the way)."""
        i, j, b, a = s
        disp = self.arrangements[a]
        cfg = self.cfg
        dx, dy = disp[k]
        sx, sy = shift
        if sx == 0 and sy == 0:
            return None
        nd = (dx + sx, dy + sy)
        if self.opts.directional and self._sweep_blocked(o, (dx, dy), nd):
            return None
        i2, j2 = i + sx, j + sy
        disp2 = (*disp[:k], nd, *disp[k + 1 :])
        if not self._push_sweep_ok(i, j, b, disp, k, (sx, sy)):
            return None
        p = self.penalty(i2, j2, b, disp2)
        if p is None:
            return None
        # λ_p + λ_s M'[contact] (paper), plus λ_m per cell the tool travels: without it a
        # 25-cell push would be a cheaper way to travel than moving.
        travel = cfg.lambda_m * math.hypot(sx, sy)
        c = cfg.lambda_p + cfg.lambda_s * float(o.values[c_idx]) + travel
        pushes2 = (*pushes[:k], pushes[k] + 1, *pushes[k + 1 :])
        action = ("push", c, p, o.name, c_idx, u, (sx, sy), cos_phi, (dx, dy))
        return self.state(i2, j2, b, disp2), c + p, action, pushes2

    def _contact(self, k: int, ri: int, rj: int, di: int, dj: int):
        """(boundary index, cos φ) of the push contact for a tool at (ri, rj) in the object's
        frame moving along (di, dj): the nearest boundary cell not behind the tool."""
        key = (k, ri, rj, di, dj)
        if key not in self._contacts:
            o = self.L.objects[k]
            norm = math.hypot(di, dj)
            u = np.array([di / norm, dj / norm])
            rel = o.boundary - np.array([ri, rj])
            ahead = rel @ u > -1.0
            if not ahead.any():
                self._contacts[key] = None
            else:
                dist = np.where(ahead, np.hypot(rel[:, 0], rel[:, 1]), np.inf)
                c_idx = int(np.argmin(dist))
                self._contacts[key] = (c_idx, float(o.normals[c_idx] @ u))
        return self._contacts[key]

    def _sweep_blocked(self, o, d_from, d_to) -> bool:
        """Does the object, moved from one displacement to another, touch a forbidden cell?"""
        key = (o.name, d_from, d_to)
        if key not in self._sweeps:
            nx, ny = self.L.shape
            # A displacement past the table of shifts would take the object off the map.
            self._sweeps[key] = any(
                not (abs(sx) < nx and abs(sy) < ny) or o.blocked[sx + nx - 1, sy + ny - 1]
                for sx, sy in _segment(d_from, d_to)
            )
        return self._sweeps[key]

    def _push_sweep_ok(self, i, j, b, disp, k, shift) -> bool:
        """Every placement along a push is valid, with the pushed object moving along: the
        rest of the gripper may not plough through other objects on the way."""
        dx, dy = disp[k]
        for si, sj in _segment((0, 0), shift)[:-1]:
            moved = (*disp[:k], (dx + si, dy + sj), *disp[k + 1 :])
            if self.penalty(i + si, j + sj, b, moved) is None:
                return False
        return True

    # -- results --------------------------------------------------------------------------
    def _result(self, planner, status, expansions, message="") -> PlanResult:
        return PlanResult(
            planner,
            status,
            expansions=expansions,
            planning_time_s=time.perf_counter() - self.t0,
            message=message,
        )

    def _found(self, planner, goal, chain, expansions) -> PlanResult:
        """The plan to state `goal`: `chain` holds (state before, action, state after) from
        the first source on."""
        grid, bins = self.grid, self.cfg.yaw_bins

        def xy(i, j):
            x, y = grid.cell_centre_xy(i, j)
            return (float(x), float(y))

        prims = []
        terms = {"transit": 0.0, "move": 0.0, "rotate": 0.0, "push": 0.0, "placement": 0.0}
        first = chain[0][0] if chain else goal
        if first in self.transits:
            c, p = self.transits[first]
            terms["transit"] += c
            terms["placement"] += p
            start = (float(self.problem.start.x), float(self.problem.start.y))
            prims.append(Transit(start, xy(first[0], first[1]), self.transit_height))
        for prev, action, s in chain:
            kind, c, p = action[0], action[1], action[2]
            terms[kind] += c
            terms["placement"] += p
            (i0, j0, b0, _), (i1, j1, b1, _) = prev, s
            if kind == "move":
                if (
                    prims
                    and isinstance(prims[-1], Move)
                    and _collinear(prims[-1], xy(i0, j0), xy(i1, j1))
                ):
                    prims[-1] = Move(prims[-1].start, xy(i1, j1))
                else:
                    prims.append(Move(xy(i0, j0), xy(i1, j1)))
            elif kind == "rotate":
                prims.append(Rotate(xy(i0, j0), yaw_of_bin(b0, bins), yaw_of_bin(b1, bins)))
            else:
                _, _, _, name, c_idx, u, shift, cos_phi, d_before = action
                o = next(ob for ob in self.L.objects if ob.name == name)
                ci, cj = o.boundary[c_idx] + np.asarray(d_before)
                prims.append(
                    Push(
                        start=xy(i0, j0),
                        end=xy(i1, j1),
                        object=name,
                        contact=xy(ci, cj),
                        direction=(float(u[0]), float(u[1])),
                        displacement=(shift[0] * grid.cell_m, shift[1] * grid.cell_m),
                        angle_deg=math.degrees(math.acos(min(1.0, max(-1.0, cos_phi)))),
                    )
                )
        start_yaw = yaw_of_bin(goal[2] if not chain else chain[0][0][2], bins)
        waypoints = plan_waypoints(
            self.problem, start_yaw, prims, goal_yaw=yaw_of_bin(goal[2], bins)
        )
        return PlanResult(
            planner,
            PlanStatus.FOUND,
            tuple(prims),
            waypoints,
            CostTerms(**terms),
            expansions,
            time.perf_counter() - self.t0,
            travel_height_m=self.problem.motion.travel_height_m,
        )


def _shifted(shape: tuple[int, int], dx: int, dy: int) -> tuple[tuple[slice, slice], ...]:
    """(destination, source) slices that move an (nx, ny) layer by (dx, dy) cells."""
    nx, ny = shape

    def axis(n: int, d: int) -> tuple[slice, slice]:
        if d >= 0:
            return slice(min(d, n), n), slice(0, max(n - d, 0))
        return slice(0, max(n + d, 0)), slice(min(-d, n), n)

    (xd, xs), (yd, ys) = axis(nx, dx), axis(ny, dy)
    return (xd, yd), (xs, ys)


def _segment(a: tuple[int, int], b: tuple[int, int]) -> list[tuple[int, int]]:
    """Cells every SWEEP_STEP_CELLS from a (excluded) to b (included)."""
    n = max(1, math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / SWEEP_STEP_CELLS))
    return [
        (round(a[0] + (b[0] - a[0]) * t / n), round(a[1] + (b[1] - a[1]) * t / n))
        for t in range(1, n + 1)
    ]


def _collinear(m: Move, a: tuple[float, float], b: tuple[float, float]) -> bool:
    d1 = np.subtract(m.end, m.start)
    d2 = np.subtract(b, a)
    return bool(
        np.all(np.isclose(a, m.end))
        and abs(d1[0] * d2[1] - d1[1] * d2[0]) < 1e-12
        and float(np.dot(d1, d2)) > 0
    )


class _Loop:
    """`_Search.run`'s loop, compiled (`planning.compiled`): this side answers the events
    the loop returns (an arrangement's tables, a state's Pushes, a last descent's check,
    the wall-clock cap, room for the queue) and turns the found chain back into actions."""

    CAPACITY = 1 << 12  # queue entries and nodes to start with; doubled when full

    def __init__(self, search: _Search, planner: str):
        from impact.planning import compiled as C  # noqa: N812 (the loop's constants)

        self.C, self.S, self.planner = C, search, planner
        S, cfg, L = search, search.cfg, search.L
        if cfg.yaw_bins != L.bins:
            raise ValueError(f"{L.bins} yaw bins in the layers, {cfg.yaw_bins} configured")
        self.n, self.bins, self.ny = S.nx * S.ny, L.bins, S.ny
        rule = cfg.move_contact if S.n_obj else "brush"
        self.use_depth, self.use_drag = rule != "brush", S.drag_cells > 0
        turns = min(cfg.max_rotate_bins, L.bins // 2) if L.bins > 1 else 0
        ip = np.zeros(len(C.IP_SLOTS), np.int64)
        ip[C.N], ip[C.BINS], ip[C.MAX_ROT] = self.n, L.bins, turns
        ip[C.RULE] = {"brush": C.BRUSH, "no_deeper": C.NO_DEEPER, "leave": C.LEAVE}[rule]
        ip[C.USE_DRAG], ip[C.USE_DEPTH] = self.use_drag, self.use_depth
        ip[C.LANDING] = S.landing is not None
        ip[C.STEPS_LEFT] = S.problem.budget.steps - S.spent
        ip[C.PER_ARR] = S.problem.budget.arrangement_steps
        ip[C.MARGIN] = len(NEIGHBOURS) + 2 * turns + 1  # the successors of one pop, a re-queue
        fp = np.zeros(len(C.FP_SLOTS))
        fp[C.LAMBDA_R], fp[C.PUSH_FLOOR] = cfg.lambda_r, S.push_floor
        self.ip, self.fp = ip, fp
        self.moves = (
            np.array([off for off, _, _, _ in S._offsets], np.int64),
            np.array([c for _, _, _, c in S._offsets], np.float64),
        )
        self.h_rel = np.ascontiguousarray(L.heuristic.ravel(), dtype=np.float64)
        self.goal = np.ascontiguousarray(np.stack(L.goal).reshape(L.bins, self.n))
        cap = 1 << max(4, self.CAPACITY - 1).bit_length()  # a power of two, as `_find` needs
        self.heap = tuple(np.empty(cap, t) for t in C.HEAP_DTYPES)
        self.nodes = tuple(np.zeros(cap, t) for t in C.NODE_DTYPES)
        self.keys, self.vals = np.full(2 * cap, -1, np.int64), np.zeros(2 * cap, np.int64)
        self.ctr, self.fl = np.zeros(len(C.CTR_SLOTS), np.int64), np.zeros(len(C.FL_SLOTS))
        self.slot_of = np.full(64, -1, np.int64)
        self.pid_of: dict[tuple, int] = {}
        self.pushes_of: list[tuple] = []
        self.can_push = np.zeros(16, np.bool_)  # per pushes id: may a Push still come
        # Per table slot: P(s), the push mask, the depth and drag masks (one cell when the
        # rules do not use them), the cost-to-go.
        bins, n, slots = L.bins, self.n, 4
        d_bins, d_n = (bins, n) if self.use_depth else (1, 1)
        r_bins, r_n = (bins, n) if self.use_drag else (1, 1)
        shapes = ((slots, bins, n), (slots, bins, n), (slots, d_bins, d_n), (slots, r_bins, r_n))
        *per_bin, per_cell = C.TABLE_DTYPES
        self.tables = [
            *(np.zeros(shape, t) for shape, t in zip(shapes, per_bin, strict=True)),
            np.zeros((slots, n), per_cell),
        ]
        self.slots = 0
        self.actions: list[tuple] = []  # every Push a state offered, by id
        for a in list(S._cost_to_go):  # cost-to-go someone asked for before the search
            self._build(a)

    # -- states and ids -------------------------------------------------------------------
    def encode(self, s: tuple) -> int:
        i, j, b, a = s
        return (a * self.bins + b) * self.n + i * self.ny + j

    def decode(self, s: int) -> tuple[int, int, int, int]:
        s = int(s)
        i, j = divmod(s % self.n, self.ny)
        return (i, j, (s // self.n) % self.bins, s // (self.n * self.bins))

    def pid(self, pushes: tuple) -> int:
        k = self.pid_of.get(pushes)
        if k is None:
            k = self.pid_of[pushes] = len(self.pushes_of)
            self.pushes_of.append(pushes)
            if k >= len(self.can_push):
                self.can_push = _grown(self.can_push, False)
            self.can_push[k] = self.S._can_push(pushes)
        return k

    def _sync(self, room: int) -> None:
        """Room for `room` more entries and nodes, and a table slot entry per arrangement."""
        while len(self.slot_of) < len(self.S.arrangements):
            self.slot_of = _grown(self.slot_of, -1)
        size, nodes = self.ctr[self.C.SIZE], self.ctr[self.C.NODES]
        if size + room > len(self.heap[0]):
            self.heap = tuple(_grown(a, None, size + room) for a in self.heap)
        if nodes + room > len(self.nodes[0]):
            self.nodes = tuple(_grown(a, None, nodes + room) for a in self.nodes)
            keys = np.full(2 * len(self.nodes[0]), -1, np.int64)
            vals = np.zeros(len(keys), np.int64)
            self.C.rehash(self.keys, self.vals, keys, vals)
            self.keys, self.vals = keys, vals
        self.ctr[self.C.BUILT] = self.S.built

    def _build(self, a: int) -> None:
        """The tables of arrangement `a` in the next slot (`_Search.placements` and
        `cost_to_go`, with the gripper's depth and drag masks when the rules use them)."""
        S = self.S
        ctg = S.cost_to_go(a)
        table, near = S.placements(a)
        self._sync(0)
        if self.slots == len(self.tables[0]):
            self.tables = [_grown(t) for t in self.tables]
        slot, p_tab, near_tab, depth_tab, drag_tab, ctg_tab = self.slots, *self.tables
        p_tab[slot], near_tab[slot], ctg_tab[slot] = table, near, ctg
        if self.use_depth:
            depth_tab[slot] = S.depths(a)
        if self.use_drag:
            drag_tab[slot] = S.drags(a)  # a mask over the 8 neighbours
        self.slot_of[a] = slot
        self.slots += 1

    # -- the loop ---------------------------------------------------------------------------
    def run(self, sources, pushes0) -> PlanResult:
        C, S, ctr = self.C, self.S, self.ctr
        pid0 = self.pid(pushes0)
        self._sync(len(sources))
        self._check_interior(s for s, _ in sources)
        for s0, g0 in sources:
            C.seed(self.encode(s0), g0, pid0, *self.heap, *self.nodes, self.keys, self.vals,
                   ctr, self.h_rel, self.ip)  # fmt: skip
        budget = S.problem.budget
        while True:
            self._sync(0)
            event = C.search_loop(
                *self.heap, *self.nodes, self.keys, self.vals, ctr, self.fl, self.slot_of,
                self.can_push, *self.tables, *self.moves, self.h_rel, self.goal,
                self.ip, self.fp,
            )  # fmt: skip
            expansions = int(ctr[C.EXPANSIONS])
            if event == C.NEED_TABLES:
                self._build(int(ctr[C.ARG]))
            elif event == C.PUSH:
                self._pushes()
            elif event == C.GROW:
                self._sync(int(self.ip[C.MARGIN]))
            elif event == C.TIME:
                if time.perf_counter() - S.t0 > budget.time_s:
                    S.ran_out = "time"  # `plan` says which limit it was
                    return S._result(self.planner, PlanStatus.BUDGET_EXHAUSTED, expansions)
            elif event == C.BUDGET:
                S.ran_out = "steps"
                return S._result(self.planner, PlanStatus.BUDGET_EXHAUSTED, expansions)
            elif event in (C.FOUND, C.GOAL_CHECK):
                cur = int(ctr[C.CURRENT])
                goal = self.decode(self.nodes[0][cur])
                if event == C.FOUND or S._lands(goal):
                    return S._found(self.planner, goal, self._chain(cur), expansions)
            elif event == C.EMPTY:
                message = "every reachable placement was searched"
                return S._result(self.planner, PlanStatus.NO_PATH, expansions, message=message)
            else:
                raise RuntimeError(f"the compiled A* loop returned an unknown event {event}")

    def _pushes(self) -> None:
        """Queue the current state's Pushes (`_Search.pushes`), in their order."""
        C, S = self.C, self.S
        cur = int(self.ctr[C.CURRENT])
        s = self.decode(self.nodes[0][cur])
        pushes = self.pushes_of[int(self.nodes[3][cur])]
        i, j, b, a = s
        beside = int(S.placements(a)[1][b, i * self.ny + j])
        found = list(S.pushes(s, pushes, beside))
        if not found:
            return
        self._check_interior(s2 for s2, _, _, _ in found)
        succ = np.array([self.encode(s2) for s2, _, _, _ in found], np.int64)
        steps = np.array([step for _, step, _, _ in found], np.float64)
        pids = np.array([self.pid(p2) for _, _, _, p2 in found], np.int64)
        cs = np.array([action[1] for _, _, action, _ in found], np.float64)
        ps = np.array([action[2] for _, _, action, _ in found], np.float64)
        auxs = np.arange(len(self.actions), len(self.actions) + len(found), dtype=np.int64)
        self.actions.extend(action for _, _, action, _ in found)
        self._sync(len(found))
        C.relax_batch(
            succ, steps, pids, cs, ps, auxs, self.fl, *self.heap, *self.nodes, self.keys, self.vals,
            self.ctr, self.slot_of, self.can_push, self.tables[4], self.h_rel, self.ip, self.fp,
        )  # fmt: skip

    def _check_interior(self, states) -> None:
        """The loop reads a state's 8 neighbours unchecked: every state it is given must lie
        inside the map's outer ring (which `placements` marks invalid, so the loop itself
        never makes one there). A gripper wide enough never stands there, since it would
        leave the map; this guards the memory the loop reads if one ever did."""
        nx, ny = self.S.nx, self.S.ny
        for i, j, _, _ in states:
            if not (0 < i < nx - 1 and 0 < j < ny - 1):
                raise RuntimeError(f"a search state on the map's outer ring: cell ({i}, {j})")

    def _chain(self, node: int) -> list[tuple]:
        """(state before, action, state after) from the first source to `node`."""
        state, _, _, _, parent, kinds, cs, ps, auxs = self.nodes
        C, chain = self.C, []
        while parent[node] >= 0:
            prev, kind = int(parent[node]), int(kinds[node])
            if kind == C.PUSHED:
                action = self.actions[int(auxs[node])]
            else:
                action = ("move" if kind == C.MOVE else "rotate", float(cs[node]), float(ps[node]))
            chain.append((self.decode(state[prev]), action, self.decode(state[node])))
            node = prev
        chain.reverse()
        return chain


def _grown(a: np.ndarray, fill=None, at_least: int = 0) -> np.ndarray:
    """`a` in an array at least twice (and at least `at_least`) as long along its first
    axis, `fill` past it (None: left as allocated): a power of two, as the state -> node
    table needs."""
    size, wanted = 1, max(2 * len(a), int(at_least))
    while size < wanted:
        size *= 2
    out = np.empty((size, *a.shape[1:]), dtype=a.dtype)
    if fill is not None:
        out[len(a) :] = fill
    out[: len(a)] = a
    return out
