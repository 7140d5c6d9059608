"""Two configs side by side, trial by trial, in one process: a stage's time and the outcomes.

Run: .venv/bin/python benchmarks/config_ab.py --config benchmarks/configs/no_sleeping.yaml
     [--scenes a,b | --scenes 'out/gen_tune/*.yaml'] [--methods impact,cf_rrt,rrtstar]
     [--seed 1] [--stage execute]

Each (scene, method) runs once with the defaults ("A") and once with `--config` ("B"), the
two in turn and their order swapped every trial, since this machine's speed drifts by tens
of percent within an hour: sequential runs of a whole table cannot separate a 10 % change
from the hour. Prints the stage's total seconds under each, the median of the per-trial
ratios A/B over trials where B took at least 0.05 s, and every trial whose outcome (success,
reach, ending, path cost, unsafe displacement to the millimetre) differs. Trials run
in-process with `run_trial`, without the bench's perception share.
"""

from __future__ import annotations

import argparse
import glob
import statistics
import sys

from impact.eval.methods import resolve_methods
from impact.eval.provenance import provenance
from impact.eval.result import TrialRequest, TrialResult
from impact.eval.trial import run_trial
from impact.eval.trial_config import load_config
from impact.scene.loader import bundled_scene_names


def _scenes(arg: str) -> list[str]:
    out = []
    for item in arg.split(","):
        out.extend(sorted(glob.glob(item)) if any(c in item for c in "*?[") else [item])
    return out


def _outcome(r: TrialResult) -> tuple:
    return (
        r.success,
        r.reach_target,
        str(r.ended),
        round(r.path_cost, 2),
        round(r.unsafe_displacement, 3),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="config B (A is the defaults)")
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    parser.add_argument("--methods", default="impact,cf_rrt,rrtstar")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--stage", default="execute")
    args = parser.parse_args()
    configs = {"A": load_config(None), "B": load_config(args.config)}
    times: dict[str, list[float]] = {"A": [], "B": []}
    outcomes: dict[str, list[tuple]] = {"A": [], "B": []}
    order = ["A", "B"]
    names = []
    for scene in _scenes(args.scenes):
        for method in resolve_methods(args.methods):
            for k in order:
                request = TrialRequest(
                    scene=scene, method=method, seed=args.seed, config=configs[k]
                )
                r = run_trial(request)
                times[k].append(r.stage_times_s.get(args.stage, 0.0))
                outcomes[k].append(_outcome(r))
            names.append((scene, method))
            order.reverse()
    ratios = [a / b for a, b in zip(times["A"], times["B"], strict=True) if b >= 0.05]
    print(f"B = {args.config}: {'; '.join(configs['B'].differences()) or 'defaults'}")
    print(f"{len(names)} trials each, seed {args.seed}, stage '{args.stage}'")
    for k in ("A", "B"):
        success = sum(o[0] for o in outcomes[k])
        print(f"{k}: {sum(times[k]):8.2f} s in all, success {success}/{len(names)}")
    if ratios:
        print(f"median per-trial ratio A/B: {statistics.median(ratios):.3f} ({len(ratios)} trials)")
    differ = 0
    for (scene, method), a, b in zip(names, outcomes["A"], outcomes["B"], strict=True):
        if a != b:
            differ += 1
            print(f"differs: {scene} {method}: A {a} B {b}")
    print(f"outcomes that differ: {differ} of {len(names)}")
    meta = provenance()
    print(f"cores: {meta['host']['cores']}, revision: {meta['git_revision']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
