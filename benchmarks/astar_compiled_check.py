"""The compiled A* loop against the Python loop it replaced, on real scenes' maps.

Run: .venv/bin/python benchmarks/astar_compiled_check.py [--methods impact,astar_nodir]
     [--scenes a,b | --scenes "$(ls out/gen_tune/*.yaml | paste -sd, -)"]
Plans every scene's seed-0 maps (as `plan_speed.py` builds them) with each A* method twice:
with the compiled loop (`planning.compiled`) and with the Python loop kept as the tests'
oracle (`tests/planning/astar_oracle.py`), and prints whether the two results agree in
every field but the planning time (status, message, expansions, arrangements, primitives,
waypoints, cost terms, travel height). Exit code 1 when any differ. The oracle's times are
printed too, but they are not the old planner's: the oracle reads the tables as numpy
arrays, one scalar at a time, where the old loop read Python lists.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from seed_maps import seed0_maps

from impact.eval.methods import METHODS
from impact.planning import astar
from impact.planning.astar import ContactAwareAStar
from impact.planning.compiled import warm
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import bundled_scene_names

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "planning"))
from astar_oracle import PythonLoopSearch

FIELDS = (
    "status",
    "message",
    "expansions",
    "arrangements",
    "primitives",
    "waypoints",
    "cost",
    "travel_height_m",
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="impact,astar_nodir,cf_astar,cf_astar_nodir")
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    args = parser.parse_args()
    methods = [m for m in args.methods.split(",") if m]
    for m in methods:
        if m not in METHODS or not isinstance(METHODS[m].make_planner(), ContactAwareAStar):
            print(f"error: '{m}' is not an A* method", file=sys.stderr)
            return 2
    warm()
    plans = differ = 0
    times = {"compiled": 0.0, "python": 0.0}
    for name in args.scenes.split(","):
        spec, maps, context = seed0_maps(name)
        start = ToolPose(spec.start[0], spec.start[1], np.radians(spec.start[2]))
        for m in methods:
            problem = PlanProblem(maps[METHODS[m].costs], start, context=context)
            compiled = METHODS[m].make_planner().plan(problem, np.random.default_rng(0))
            original = astar._Search
            astar._Search = PythonLoopSearch
            try:
                python = METHODS[m].make_planner().plan(problem, np.random.default_rng(0))
            finally:
                astar._Search = original
            plans += 1
            times["compiled"] += compiled.planning_time_s
            times["python"] += python.planning_time_s
            bad = [f for f in FIELDS if getattr(compiled, f) != getattr(python, f)]
            differ += bool(bad)
            print(
                f"{Path(name).stem:22} {m:20} {compiled.status.value:17} "
                f"{compiled.expansions:8d} {compiled.planning_time_s:7.3f} s "
                f"{python.planning_time_s:7.3f} s  {'DIFFER: ' + ','.join(bad) if bad else 'same'}",
                flush=True,
            )
    print(
        f"{plans} plans, {differ} differ; compiled {times['compiled']:.2f} s, "
        f"Python loop (oracle) {times['python']:.2f} s"
    )
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
