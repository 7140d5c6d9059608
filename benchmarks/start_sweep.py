"""Starts anywhere `scenes check` accepts: plan (no execution) from a grid of start poses
over the workspace and count the statuses, `invalid_start` above all.

Run: .venv/bin/python benchmarks/start_sweep.py [--scenes a,b] [--methods impact,cf_astar]
Maps come from the simulated cameras (seed 0, default start) with the reference costs; each
start is first checked like a scene file's (`scene_problems`), and refused ones are counted
apart. Planning only.
"""

from __future__ import annotations

import argparse
import collections
import math
import sys

import numpy as np
from seed_maps import seed0_maps

from impact.eval.methods import METHODS, resolve_methods
from impact.eval.provenance import provenance
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import bundled_scene_names
from impact.scene.validate import scene_problems

XS = (0.21, 0.30, 0.45, 0.60, 0.75, 0.84)  # metres, inside the default workspace
YS = (-0.39, -0.20, 0.0, 0.20, 0.39)
YAWS = (0.0, 60.0)  # degrees


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="impact,cf_astar")
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    args = parser.parse_args()
    methods = resolve_methods(args.methods)
    counts: dict[str, collections.Counter] = {m: collections.Counter() for m in methods}
    refused = accepted = 0
    for name in args.scenes.split(","):
        spec, maps, _ = seed0_maps(name)
        for x in XS:
            for y in YS:
                for yaw in YAWS:
                    moved = spec.model_copy(update={"start": (x, y, yaw)})
                    if scene_problems(moved, name):
                        refused += 1
                        continue
                    accepted += 1
                    start = ToolPose(x, y, math.radians(yaw))
                    for m in methods:
                        planner = METHODS[m].make_planner()
                        problem = PlanProblem(maps[METHODS[m].costs], start)
                        result = planner.plan(problem, np.random.default_rng(0))
                        counts[m][result.status.value] += 1
                        if result.status.value == "invalid_start":
                            print(f"{name} {m} {start}: {result.message}", file=sys.stderr)
    print(f"starts accepted by scenes check: {accepted}, refused: {refused}")
    for m in methods:
        print(f"{m:15} " + ", ".join(f"{k} {v}" for k, v in sorted(counts[m].items())))
    meta = provenance()
    print(f"cores: {meta['host']['cores']}, revision: {meta['git_revision']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
