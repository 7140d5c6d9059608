"""The distances of the contact points Bullet reports between the robot and the objects,
and which of them carry a normal force: the measurement behind `SimConfig.touch_distance_m`.

Run: .venv/bin/python benchmarks/contact_distances.py [SCENE:METHOD:SEED ...]
Each trial runs as `impact plan` would (offline costs); every point that
`getContactPoints(bodyA=robot)` returns during execution is counted, with its signed
distance (Bullet's field 8) and its normal force (field 9). The default trials are those
of docs/architecture.md ("Trials and metrics"); `mixed_*` scenes are read from --scene-dir,
written by `impact scenes generate mixed --count 30 --seed 1 --out out/gen_tune`.
"""

from __future__ import annotations

import argparse

import numpy as np

import impact.sim.execution as execution
from impact.eval.result import TrialRequest
from impact.eval.trial import run_trial

DEFAULT = (
    "ball_glass:impact:0 bear_glue:astar_nodir:0 pitcher_mug:rrt:0 cereal_glass:rrtstar:0 "
    "bottles_bear:impact:0 walled_glue:lapp:0 mixed_s1_004:impact:0"
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", nargs="*", default=DEFAULT.split())
    parser.add_argument("--scene-dir", default="out/gen_tune", help="where mixed_* scenes are")
    args = parser.parse_args()
    points: list[tuple[float, float]] = []
    objects: set[int] = set()  # the bodies of the objects of the world executing now
    run_waypoints = execution.run_waypoints

    def recording(world, *a, **k):
        objects.clear()
        objects.update(world.bodies.values())
        return run_waypoints(world, *a, **k)

    class Counting:
        """PyBullet, with the robot-object contact points recorded as execution reads them."""

        def __getattr__(self, name):
            return getattr(_pb, name)

        @staticmethod
        def getContactPoints(*a, **k):  # noqa: N802 - PyBullet's name
            out = _pb.getContactPoints(*a, **k)
            points.extend((c[8], c[9]) for c in out if c[2] in objects)
            return out

    execution.pb, execution.run_waypoints = Counting(), recording
    try:
        for trial in args.trials:
            scene, method, seed = trial.split(":")
            if scene.startswith("mixed_"):
                scene = f"{args.scene_dir}/{scene}.yaml"
            run_trial(TrialRequest(scene=scene, method=method, seed=int(seed)))
    finally:
        execution.pb, execution.run_waypoints = _pb, run_waypoints
    a = np.array(points)
    d, f = a[:, 0], a[:, 1]
    apart = d > 0
    print(f"trials {len(args.trials)}, robot-object contact points {len(a)}")
    print(f"at distance <= 0: {(~apart).sum()} (without force: {(~apart & (f == 0)).sum()})")
    print(f"at distance > 0: {apart.sum()} (with force: {(apart & (f > 0)).sum()})")
    print(f"largest distance of a point with force: {d[f > 0].max() * 1000:.3f} mm")
    q = np.quantile(d[apart], [0.01, 0.5, 0.9]) * 1000
    print(f"distances > 0, quantiles 1 / 50 / 90 %: {q[0]:.4f} / {q[1]:.3f} / {q[2]:.2f} mm")
    return 0


_pb = execution.pb

if __name__ == "__main__":
    raise SystemExit(main())
