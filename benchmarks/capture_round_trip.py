"""Captures against the simulated pipeline: `impact capture` of a scene, read back, fused,
compared voxel by voxel and footprint by footprint with the trial's own perception of the
same seed; clean and with depth noise and holes; then the plan from each folder.

Run: .venv/bin/python benchmarks/capture_round_trip.py [--scene walled_cup] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from impact.capture.plan import plan_from_captures
from impact.capture.writer import CaptureNoise, capture_scene
from impact.eval.methods import METHODS
from impact.eval.pipeline import perceive, reference_costs, trial_streams
from impact.perception.captures import read_capture
from impact.perception.fusion import fuse
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import load_scene
from impact.sim.world import World


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="walled_cup")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise-mm", type=float, default=2.0)
    parser.add_argument("--holes", type=float, default=0.05)
    args = parser.parse_args()
    spec = load_scene(args.scene)
    with World.create(spec, seed=args.seed) as world:
        observation = world.observe()
    push_rng, plan_rng = trial_streams(args.seed)
    seen = perceive(spec, observation, reference_costs(spec), push_rng)
    start = ToolPose(spec.start[0], spec.start[1], math.radians(spec.start[2]))
    plan = METHODS["impact"].make_planner().plan(PlanProblem(seen.maps, start), plan_rng)
    noises = {"clean": None, "noisy": CaptureNoise(depth_noise_mm=args.noise_mm, holes=args.holes)}
    print(f"{spec.name}, seed {args.seed}; noisy: {args.noise_mm} mm, {args.holes:.0%} holes")
    with tempfile.TemporaryDirectory() as tmp:
        for kind, noise in noises.items():
            folder = Path(tmp) / kind
            capture_scene(spec.name, args.seed, folder, noise)
            voxels = fuse(read_capture(folder).observation, spec.workspace)
            differ = int((voxels.labels != seen.voxels.labels).sum())
            ious = {}
            for name in seen.voxels.object_names:
                a, b = voxels.footprint(name), seen.voxels.footprint(name)
                ious[name] = (a & b).sum() / (a | b).sum()
            low = min(ious, key=ious.get)
            ran = plan_from_captures(folder, Path(tmp) / f"{kind}_plan", "objects", seed=args.seed)
            same = ran.found and plan.found and ran.primitives == plan.primitives
            print(
                f"{kind}: {differ} of {voxels.labels.size} voxels differ; footprint IoU "
                f"min {ious[low]:.3f} ({low}), max {max(ious.values()):.3f}; "
                f"plan {ran.status.value}, same primitives as the trial: {same}"
            )
    print(f"cores: {os.cpu_count()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
