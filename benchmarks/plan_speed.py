"""Planning time and expansions of every planner on every bundled scene (1 cm maps).

Run: .venv/bin/python benchmarks/plan_speed.py [--methods all] [--scenes a,b] [--json out.json]
Maps come from the simulated cameras (seed 0) with the scenes' reference costs for methods
that use a provider, zeros for the collision-free and same-cost rows. Also reports OMPL
RRT*'s time to its first solution on the same maps. Planning only: nothing is executed.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys

import numpy as np
from seed_maps import seed0_maps

from impact.eval.methods import METHODS, CostSource, resolve_methods
from impact.eval.provenance import provenance
from impact.planning.sampling import SamplingOptions, SamplingPlanner
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import bundled_scene_names


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="all")
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    parser.add_argument("--json")
    args = parser.parse_args()
    # A rehearsed method plans as its A* does; its rehearsal happens in the trial.
    methods = tuple(m for m in resolve_methods(args.methods) if not METHODS[m].rehearse)
    # Load the compiled loops first, as bench workers do: numba's import and load (about a
    # second, and a compile on a new machine) is not planning time.
    from impact.lapp.compiled import warm as warm_glimpse
    from impact.planning.compiled import warm as warm_search
    from impact.robot.compiled import warm

    warm()
    warm_glimpse()
    warm_search()
    records = []
    for name in args.scenes.split(","):
        spec, maps, context = seed0_maps(name)
        start = ToolPose(spec.start[0], spec.start[1], np.radians(spec.start[2]))
        jobs = [(m, METHODS[m].make_planner(), METHODS[m].costs) for m in methods]
        jobs.append(
            (
                "rrtstar_first",
                SamplingPlanner(SamplingOptions("rrtstar_first", "rrtstar", stop_at_first=True)),
                CostSource.PROVIDER,
            )
        )
        for method, planner, source in jobs:
            problem = PlanProblem(maps[source], start, context=context)
            result = planner.plan(problem, np.random.default_rng(0))
            records.append(
                {
                    "scene": name,
                    "method": method,
                    "status": result.status.value,
                    "time_s": result.planning_time_s,
                    "expansions": result.expansions,
                    "arrangements": result.arrangements,
                    "cost": result.cost.total,
                }
            )
            print(
                f"{name:18} {method:17} {result.status.value:16} "
                f"{result.planning_time_s:7.3f} s {result.expansions:8d} "
                f"{result.arrangements:5d}",
                file=sys.stderr,
            )

    print(f"{'method':17} {'median s':>9} {'p95 s':>7} {'max s':>7} {'median exp':>11} found")
    for method in [*methods, "rrtstar_first"]:
        rows = [r for r in records if r["method"] == method]
        t = [r["time_s"] for r in rows]
        e = [r["expansions"] for r in rows]
        found = sum(r["status"] == "found" for r in rows)
        print(
            f"{method:17} {statistics.median(t):9.3f} {np.percentile(t, 95):7.3f} "
            f"{max(t):7.3f} {statistics.median(e):11.0f} {found}/{len(rows)}"
        )
    meta = provenance()
    print(f"cores: {meta['host']['cores']}, revision: {meta['git_revision']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"records": records, **meta}, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
