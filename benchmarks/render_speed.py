"""What a trial video costs: one trial's wall time with and without `--video`, per size.

Run: .venv/bin/python benchmarks/render_speed.py [--scene pitcher_mug] [--method impact]
     [--seed 0] [--sizes 640x480,480x360,320x240] [--repeats 1] [--json out.json]

The default trial (pitcher_mug, impact, seed 0) executes 10.85 simulated seconds: the
"10 s trajectory" of the target (under 30 s with its video on this 2-core machine). Each
trial runs in this process, one after another, as `impact plan` runs one (in a child). It
prints the simulated seconds executed, the frames, the wall seconds of the trial with the
video and without it, the cost per frame, and the host's cores. The same trial's metrics
with and without the video are checked to be equal.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from impact.eval.artifacts import TrialFiles
from impact.eval.provenance import provenance
from impact.eval.result import TrialRequest
from impact.eval.trial import run_trial
from impact.sim.recording import VIDEO_SIZE, frame_count

TIMING = {"planning_time_s", "stage_times_s"}


def _size(text: str) -> tuple[int, int]:
    width, height = text.lower().split("x")
    return int(width), int(height)


def _timed(request: TrialRequest, files: TrialFiles | None):
    t0 = time.perf_counter()
    result = run_trial(request, files)
    return result, time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="pitcher_mug")
    parser.add_argument("--method", default="impact")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sizes", default=f"640x480,{VIDEO_SIZE[0]}x{VIDEO_SIZE[1]},320x240")
    parser.add_argument("--repeats", type=int, default=1, help="median of this many trials")
    parser.add_argument("--json")
    args = parser.parse_args()
    request = TrialRequest(scene=args.scene, method=args.method, seed=args.seed)
    run_trial(request)  # warm up: asset cache, imports
    plain = [_timed(request, None) for _ in range(args.repeats)]
    base, without_s = plain[0][0], statistics.median(t for _, t in plain)
    if base.error:
        print(f"the trial failed: {base.error}", file=sys.stderr)
        return 1
    frames = frame_count(base.execution_duration_s)
    records = []
    with tempfile.TemporaryDirectory() as tmp:
        for text in args.sizes.split(","):
            size = _size(text)
            files = TrialFiles(video=Path(tmp) / f"{text}.mp4", video_size=size)
            runs = [_timed(request, files) for _ in range(args.repeats)]
            with_s = statistics.median(t for _, t in runs)
            same = all(
                r.model_dump(exclude=TIMING) == base.model_dump(exclude=TIMING) for r, _ in runs
            )
            records.append(
                {
                    "size": f"{size[0]}x{size[1]}",
                    "simulated_s": base.execution_duration_s,
                    "frames": frames,
                    "wall_with_video_s": with_s,
                    "wall_without_video_s": without_s,
                    "ms_per_frame": 1000 * (with_s - without_s) / frames,
                    "video_bytes": files.video.stat().st_size,
                    "same_metrics": same,
                }
            )
    meta = provenance()
    print(f"{args.scene} / {args.method} / seed {args.seed}: {base.ended.value}")
    print(
        f"{'size':>8} {'sim s':>6} {'frames':>6} {'with video s':>12} {'without s':>9} "
        f"{'ms/frame':>8} {'kB':>6} same"
    )
    for r in records:
        print(
            f"{r['size']:>8} {r['simulated_s']:6.2f} {r['frames']:6d} "
            f"{r['wall_with_video_s']:12.1f} {r['wall_without_video_s']:9.1f} "
            f"{r['ms_per_frame']:8.1f} {r['video_bytes'] / 1000:6.0f} {r['same_metrics']}"
        )
    print(f"cores: {meta['host']['cores']}, revision: {meta['git_revision']}")
    if args.json:
        request_data = {**request.model_dump(), "repeats": args.repeats}
        with open(args.json, "w") as fh:
            json.dump({"request": request_data, "records": records, **meta}, fh, indent=2)
    return 0 if all(r["same_metrics"] for r in records) else 1


if __name__ == "__main__":
    sys.exit(main())
