"""A plan rehearsed among the perceived shapes before it runs (`impact_rehearse`).

The A*'s plan runs first in `sim.rehearsal`'s world, built from the fused voxels alone. When
the gripper reaches the target there and no high-cost object moves, the plan stands. Else
the pushable objects that ended away from where the plan put them (dragged along by a
Move, or pushed somewhere else than d = D cos(φ)^γ says), or failing those the ones the
gripper touched, become fixed obstacles, and the A* plans again: at most `MAX_REHEARSALS`
rehearsals. When no rehearsed plan passes, the first plan runs, as IMPACT would run it.
"""

from __future__ import annotations

import dataclasses
import time
from collections import defaultdict
from dataclasses import dataclass

from impact.perception.fusion import LabelledVoxels
from impact.planning.protocol import Planner
from impact.planning.types import PlanProblem, PlanResult, Push
from impact.sim.config import SimConfig
from impact.sim.rehearsal import RehearsalVerdict, perceived_hulls, rehearse
from impact.sim.world import Waypoint

MAX_REHEARSALS = 3


@dataclass(frozen=True)
class Rehearsed:
    """The plan to run, the seconds spent rehearsing and re-planning, and what was seen."""

    plan: PlanResult
    seconds: float
    notes: tuple[str, ...]


def predicted_displacements(plan: PlanResult) -> dict[str, tuple[float, float]]:
    """Per pushed object, the sum of the plan's push displacements (x, y) [m]."""
    out: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])
    for p in plan.primitives:
        if isinstance(p, Push):
            out[p.object][0] += p.displacement[0]
            out[p.object][1] += p.displacement[1]
    return {k: (v[0], v[1]) for k, v in out.items()}


def rehearsed_plan(
    problem: PlanProblem,
    plan: PlanResult,
    planner: Planner,
    voxels: LabelledVoxels,
    sim: SimConfig,
    rng,
) -> Rehearsed:
    """Rehearse `plan` (found) and re-plan around what it disturbed; see the module doc."""
    t0 = time.perf_counter()
    maps = problem.maps
    hulls = perceived_hulls(voxels)
    guarded = maps.high_cost_objects
    start = (problem.start.x, problem.start.y, problem.start.yaw)
    notes: list[str] = []
    avoid: set[str] = set(problem.avoid)
    current = plan
    for k in range(MAX_REHEARSALS):
        waypoints = [Waypoint(w.x, w.y, w.z, w.yaw) for w in current.waypoints]
        rollout = rehearse(hulls, waypoints, start, maps.target, sim)
        verdict = RehearsalVerdict.of(rollout, predicted_displacements(current), guarded)
        if verdict.passed:
            if k:
                notes.append(f"rehearsal {k + 1} passed, avoiding {', '.join(sorted(avoid))}")
            return Rehearsed(current, time.perf_counter() - t0, tuple(notes))
        low = set(maps.low_cost_objects)
        culprits = (set(verdict.strayed) & low) - avoid
        if not culprits:
            seconds = rollout.contact_seconds()
            culprits = {n for n in low if seconds.get(n, 0.0) > 0} - avoid
        notes.append(_why(k + 1, verdict, culprits))
        if not culprits or k + 1 == MAX_REHEARSALS:
            break
        avoid |= culprits
        again = planner.plan(dataclasses.replace(problem, avoid=frozenset(avoid)), rng)
        if not again.found:
            notes.append(f"no plan avoiding {', '.join(sorted(avoid))}: {again.message}")
            break
        current = again
    notes.append("no rehearsed plan passed; ran the first plan")
    return Rehearsed(plan, time.perf_counter() - t0, tuple(notes))


def _why(k: int, v: RehearsalVerdict, culprits: set[str]) -> str:
    parts = [] if v.reached else [f"ended {v.end.value}"]
    parts += [f"'{n}' moved {m * 100:.1f} cm" for n, m in sorted(v.moved_guarded.items())]
    parts += [f"'{n}' {m * 100:.1f} cm off" for n, m in sorted(v.strayed.items())]
    then = f"; avoiding {', '.join(sorted(culprits))}" if culprits else ""
    return f"rehearsal {k} failed: {', '.join(parts) or 'no reason'}{then}"
