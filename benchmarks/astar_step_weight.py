"""What one arrangement's tables cost the A*, in node expansions (`Budget.arrangement_steps`).

Run: .venv/bin/python benchmarks/astar_step_weight.py PLAN_SPEED.json
The JSON is `benchmarks/plan_speed.py --methods impact,astar_nodir,cf_astar --scenes ...
--json PLAN_SPEED.json` (the default was fitted on the tuning sets, scene seeds 1 and 11).
Fits planning time = c + a x expansions + b x arrangements by least squares over the A*
searches and prints a, b and their ratio b / a, and each search's search steps.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from impact.planning.config import Budget


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json")
    args = parser.parse_args()
    with open(args.json) as fh:
        rows = [r for r in json.load(fh)["records"] if r.get("arrangements", 0) > 0]
    if len(rows) < 3:
        print("fewer than 3 A* searches that built an arrangement in the file", file=sys.stderr)
        return 2
    weight = Budget().arrangement_steps
    for r in sorted(rows, key=lambda r: -r["time_s"])[:10]:
        steps = r["expansions"] + weight * r["arrangements"]
        print(f"{r['scene'][-24:]:24} {r['method']:12} {r['time_s']:7.3f} s {steps:8d} steps")
    x = np.array([[1.0, r["expansions"], r["arrangements"]] for r in rows])
    y = np.array([r["time_s"] for r in rows])
    (c, a, b), *_ = np.linalg.lstsq(x, y, rcond=None)
    print(f"{len(rows)} searches: {c:.3f} s + {a:.2e} s an expansion + {b:.4f} s an arrangement")
    print(f"an arrangement is {b / a:.0f} expansions (the default: {weight})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
