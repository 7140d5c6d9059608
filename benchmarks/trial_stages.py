"""Where a bench run's time went: mean seconds per trial stage and method, from its rows.

Run: .venv/bin/python benchmarks/trial_stages.py DIR [DIR ...]
DIR is an `impact bench --out` folder. Stages are those `run_trial` times (world, observe,
costs, fusion, cost_maps, plan, execute, metrics; replan_perception for the closed loop);
a trial whose observation and fusion came from the run's perception share has fusion 0.
The last columns: the sum of the stage means, and how many trials read the shared fusion.
Also prints each run's wall clock and trials per second from its `runs` rows.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import statistics
import sys
from datetime import datetime
from pathlib import Path

STAGES = (
    "world",
    "observe",
    "costs",
    "fusion",
    "cost_maps",
    "plan",
    "rehearse",  # impact_rehearse only
    "execute",
    "replan_perception",  # impact_replan only
    "metrics",
)


def _runs(db: sqlite3.Connection) -> list[str]:
    lines = []
    for started, ended, ran, cores, args in db.execute(
        "SELECT started_at, ended_at, ran, host_cores, arguments FROM runs ORDER BY id"
    ):
        if not ended or not ran:
            continue
        wall = (datetime.fromisoformat(ended) - datetime.fromisoformat(started)).total_seconds()
        workers = json.loads(args).get("workers")
        lines.append(
            f"run: {ran} trials in {wall / 60:.1f} min ({ran / wall:.2f} trials/s), "
            f"{workers or cores} workers, {cores} cores"
        )
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path)
    args = parser.parse_args()
    for folder in args.dirs:
        db = sqlite3.connect(f"file:{folder / 'results.sqlite'}?mode=ro", uri=True)
        by_method: dict[str, list[dict[str, float]]] = {}
        for method, stages in db.execute("SELECT method, stage_times_s FROM trials"):
            by_method.setdefault(method, []).append(json.loads(stages or "{}"))
        print(f"# {folder}")
        for line in _runs(db):
            print(line)
        widths = [max(10, len(s) + 1) for s in STAGES]
        header = "".join(f"{s:>{w}}" for s, w in zip(STAGES, widths, strict=True))
        print(f"{'method':<18}{'trials':>7}{header}   sum  shared")
        every: list[dict[str, float]] = []
        for method, rows in sorted(by_method.items()):
            every += rows
            means = [statistics.fmean(r.get(s, 0.0) for r in rows) for s in STAGES]
            shared = sum(r.get("fusion", 1.0) == 0.0 for r in rows)
            cells = "".join(f"{m:>{w}.3f}" for m, w in zip(means, widths, strict=True))
            print(f"{method:<18}{len(rows):>7}{cells}{sum(means):>6.2f}{shared:>8}")
        means = [statistics.fmean(r.get(s, 0.0) for r in every) for s in STAGES]
        shared = sum(r.get("fusion", 1.0) == 0.0 for r in every)
        cells = "".join(f"{m:>{w}.3f}" for m, w in zip(means, widths, strict=True))
        print(f"{'all':<18}{len(every):>7}{cells}{sum(means):>6.2f}{shared:>8}")
        db.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
