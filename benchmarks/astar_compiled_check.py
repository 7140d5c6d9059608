"""The compiled A* loop against the Python loop it replaced, on real scenes' maps.

Run: .venv/bin/python benchmarks/astar_compiled_check.py [--methods impact,astar_nodir]
     [--scenes a,b | --scenes "$(ls out/gen_tune/*.yaml | paste -sd, -)"] [--against REV]
Plans every scene's seed-0 maps (as `plan_speed.py` builds them) with each A* method twice,
alternating in one process: with the compiled loop (`planning.compiled`) and with the Python
loop, and prints whether the two results agree in every field but the planning time
(status, message, expansions, arrangements, primitives, waypoints, cost terms, travel
height), each plan's two times and each method's totals. Exit code 1 when any differ.
The Python loop is the tests' oracle (`tests/planning/astar_oracle.py`), whose times are not
the old planner's (it reads the tables as numpy arrays, one scalar at a time, where the old
loop read Python lists); `--against 1798d5e` plans instead with `planning/astar.py` as it
was at that revision (read with `git show`, the rest of the package as it is now), the
planner before the loop was compiled, for a timing against it.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from seed_maps import seed0_maps

from impact.eval.methods import METHODS
from impact.planning import astar
from impact.planning.astar import ContactAwareAStar
from impact.planning.compiled import warm
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import bundled_scene_names

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "planning"))
from astar_oracle import PythonLoopSearch  # noqa: E402 (the tests' folder, put on the path)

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


def planner_at(revision: str):
    """`ContactAwareAStar` of `planning/astar.py` as it was at `revision`."""
    source = subprocess.run(
        ["git", "show", f"{revision}:src/impact/planning/astar.py"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    path = Path(tempfile.mkdtemp()) / f"astar_{revision}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module.ContactAwareAStar


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="impact,astar_nodir,cf_astar,cf_astar_nodir")
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    parser.add_argument("--against", help="a git revision whose astar.py to plan with")
    args = parser.parse_args()
    methods = [m for m in args.methods.split(",") if m]
    for m in methods:
        if m not in METHODS or not isinstance(METHODS[m].make_planner(), ContactAwareAStar):
            print(f"error: '{m}' is not an A* method", file=sys.stderr)
            return 2
    try:
        old = planner_at(args.against) if args.against else None
    except subprocess.CalledProcessError as e:
        why = e.stderr.strip()
        print(f"error: no planning/astar.py at '{args.against}': {why}", file=sys.stderr)
        return 2
    warm()
    plans = differ = 0
    times = {m: [0.0, 0.0] for m in methods}
    for name in args.scenes.split(","):
        spec, maps, context = seed0_maps(name)
        start = ToolPose(spec.start[0], spec.start[1], np.radians(spec.start[2]))
        for m in methods:
            problem = PlanProblem(maps[METHODS[m].costs], start, context=context)
            planner = METHODS[m].make_planner()
            compiled = planner.plan(problem, np.random.default_rng(0))
            if old is not None:
                python = old(planner.options).plan(problem, np.random.default_rng(0))
            else:
                original = astar._Search
                astar._Search = PythonLoopSearch
                try:
                    python = METHODS[m].make_planner().plan(problem, np.random.default_rng(0))
                finally:
                    astar._Search = original
            plans += 1
            times[m][0] += compiled.planning_time_s
            times[m][1] += python.planning_time_s
            bad = [f for f in FIELDS if getattr(compiled, f) != getattr(python, f)]
            differ += bool(bad)
            print(
                f"{Path(name).stem:22} {m:20} {compiled.status.value:17} "
                f"{compiled.expansions:8d} {compiled.planning_time_s:7.3f} s "
                f"{python.planning_time_s:7.3f} s  {'DIFFER: ' + ','.join(bad) if bad else 'same'}",
                flush=True,
            )
    against = f"astar.py at {args.against}" if args.against else "the Python loop (oracle)"
    for m, (new, before) in times.items():
        print(f"{m:20} compiled {new:7.2f} s, {against} {before:7.2f} s: {new / before:.2f}")
    print(f"{plans} plans, {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
