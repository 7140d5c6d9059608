"""What a PyBullet step costs in each bundled scene, at rest and while the tool sweeps through.

Run: .venv/bin/python benchmarks/physics_step.py [--scenes a,b] [--steps 480] [--repeats 3]
     [--set solver_iterations=50] [--breakdown] [--parts] [--json out.json]

Each scene is built as trials build it (`World.create(spec, seed=0)`, settled). "rest" times
`--steps` calls of `pybullet.stepSimulation` with nothing commanded, best of `--repeats`
blocks; "sweep" drives the tool from the start pose down to 4 cm above the table and in a
straight line toward the target (`World.execute`, stopping at it), pushing whatever stands
in the way, and times only the `stepSimulation` calls inside it. Per scene it prints the
bodies, the objects' convex collision parts and their vertices, contact points and solver
iterations per step (Bullet's solver analytics). `--breakdown` adds Bullet's own profile of
120 more rest steps: ms per step in all, in collision detection and in the constraint
solver. `--parts` lists every object's collision parts and vertex counts. `--set
field=value` overrides `SimConfig` fields (repeatable; `null` for None, as in
`--set sleep_threshold=null`), to compare settings on the same scenes.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

from impact.eval.provenance import provenance
from impact.scene.assets import build_asset
from impact.scene.loader import bundled_scene_names, load_scene
from impact.sim._pybullet import pb
from impact.sim.config import SimConfig
from impact.sim.world import Waypoint, World

SWEEP_HEIGHT_M = 0.04  # tool centre above the table: the planners' travel height
PROFILE_STEPS = 120  # rest steps recorded by Bullet's profiler for --breakdown


def _obj_vertices(path: Path) -> int:
    return sum(1 for line in path.read_text().splitlines() if line.startswith("v "))


def _object_parts(world: World) -> dict[str, list[int]]:
    """Vertices of each convex collision part of each object, as built into its URDF."""
    out = {}
    for name, pl in world.placements.items():
        entry = build_asset(pl.asset, pl.scale).urdf.parent
        out[name] = [_obj_vertices(p) for p in sorted(entry.glob("collision_*.obj"))]
    return out


def _robot_parts(world: World) -> list[int]:
    """Vertices of the Panda's collision meshes as Bullet holds them (after its hulling)."""
    counts = []
    for link in range(-1, world.robot.n_dof):
        for shape in pb.getCollisionShapeData(world.robot.body, link, physicsClientId=world.client):
            if shape[2] == pb.GEOM_MESH:
                mesh = pb.getMeshData(world.robot.body, link, physicsClientId=world.client)
                counts.append(mesh[0])
    return counts


def _contacts(world: World) -> int:
    return len(pb.getContactPoints(physicsClientId=world.client))


def _rest(world: World, steps: int, repeats: int) -> dict[str, float]:
    client = world.client
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            pb.stepSimulation(physicsClientId=client)
        best = min(best, (time.perf_counter() - t0) / steps)
    pb.setPhysicsEngineParameter(reportSolverAnalytics=1, physicsClientId=client)
    iterations, contacts = 0, 0
    for _ in range(steps):
        islands = pb.stepSimulation(physicsClientId=client)
        iterations += sum(i["numIterationsUsed"] for i in islands)
        contacts += _contacts(world)
    pb.setPhysicsEngineParameter(reportSolverAnalytics=0, physicsClientId=client)
    return {
        "rest_ms_per_step": 1000.0 * best,
        "rest_contacts_per_step": contacts / steps,
        "rest_solver_iterations_per_step": iterations / steps,
    }


def _breakdown(world: World) -> dict[str, float]:
    """Collision detection and constraint solving per rest step [ms], from Bullet's profiler."""
    sections = {
        "step": "internalSingleStepSimulation",
        "collision": "performDiscreteCollisionDetection",
        "solver": "processIslands",  # the islands' constraint solves
    }
    with tempfile.TemporaryDirectory() as tmp:
        stem = Path(tmp) / "profile.json"
        log = pb.startStateLogging(
            pb.STATE_LOGGING_PROFILE_TIMINGS, str(stem), physicsClientId=world.client
        )
        for _ in range(PROFILE_STEPS):
            pb.stepSimulation(physicsClientId=world.client)
        pb.stopStateLogging(log, physicsClientId=world.client)
        events = [e for f in Path(tmp).glob("profile.json*") for e in _events(f)]
    total = dict.fromkeys(sections, 0.0)
    begun: dict[str, float] = {}
    wanted = {v: k for k, v in sections.items()}
    for event in events:  # names carry a running counter: "processIslands123"
        base = re.sub(r"\d+$", "", event["name"])
        if base not in wanted:
            continue
        if event["ph"] == "B":
            begun[event["name"]] = event["ts"]
        elif event["name"] in begun:
            total[wanted[base]] += event["ts"] - begun.pop(event["name"])
    return {f"{k}_ms_per_step": v / 1000.0 / PROFILE_STEPS for k, v in total.items()}


def _events(path: Path) -> list[dict]:
    return json.loads(path.read_text())["traceEvents"]


def _sweep(world: World) -> dict[str, object]:
    """Straight from the start, 4 cm above the table, toward the target; steps timed alone."""
    spec = world.spec
    sx, sy, syaw = spec.start
    target = world.placements[spec.target]
    yaw = math.radians(syaw)
    path = [
        Waypoint(sx, sy, SWEEP_HEIGHT_M, yaw),
        Waypoint(target.x, target.y, SWEEP_HEIGHT_M, yaw),
    ]
    real_step = pb.stepSimulation
    spent = [0.0, 0]

    def timed_step(*args, **kwargs):
        t0 = time.perf_counter()
        out = real_step(*args, **kwargs)
        spent[0] += time.perf_counter() - t0
        spent[1] += 1
        return out

    pb.stepSimulation = timed_step  # execution.py steps through this module attribute
    try:
        rollout = world.execute(path, stop_at=spec.target)
    finally:
        pb.stepSimulation = real_step
    touched = rollout.contact.any(axis=0)
    return {
        "sweep_end": rollout.end.value,
        "sweep_steps": spent[1],
        "sweep_ms_per_step": 1000.0 * spent[0] / max(spent[1], 1),
        "sweep_objects_touched": int(touched.sum()),
    }


def _parse_overrides(items: list[str]) -> dict[str, str | None]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set wants field=value, got {item!r}")
        out[key] = None if value.lower() in ("null", "none") else value
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default=",".join(bundled_scene_names()))
    parser.add_argument("--steps", type=int, default=480, help="rest steps per timed block")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many blocks")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--breakdown", action="store_true")
    parser.add_argument("--parts", action="store_true")
    parser.add_argument("--json")
    args = parser.parse_args()
    overrides = _parse_overrides(args.set)
    config = SimConfig(**overrides)
    records = []
    robot_parts: list[int] = []
    for name in args.scenes.split(","):
        spec = load_scene(name)
        with World.create(spec, seed=0, config=config) as world:
            parts = _object_parts(world)
            robot_parts = _robot_parts(world)
            record = {
                "scene": name,
                "bodies": pb.getNumBodies(physicsClientId=world.client),
                "object_parts": sum(len(v) for v in parts.values()),
                "object_vertices": sum(sum(v) for v in parts.values()),
                "max_part_vertices": max(max(v) for v in parts.values()),
                "parts_by_object": parts,
                **_rest(world, args.steps, args.repeats),
            }
            if args.breakdown:
                record.update(_breakdown(world))
        with World.create(spec, seed=0, config=config) as world:
            record.update(_sweep(world))
        records.append(record)
        print(f"{name:18} rest {record['rest_ms_per_step']:.3f} ms", file=sys.stderr)

    head = (
        f"{'scene':18} {'bodies':>6} {'parts':>5} {'verts':>6} {'max/part':>8} "
        f"{'rest ms':>7} {'contacts':>8} {'iters':>6} {'sweep ms':>8} {'steps':>5} "
        f"{'touched':>7} end"
    )
    if args.breakdown:
        head += "  profiled: step collision solver ms"
    print(head)
    for r in records:
        line = (
            f"{r['scene']:18} {r['bodies']:6d} {r['object_parts']:5d} {r['object_vertices']:6d} "
            f"{r['max_part_vertices']:8d} {r['rest_ms_per_step']:7.3f} "
            f"{r['rest_contacts_per_step']:8.1f} {r['rest_solver_iterations_per_step']:6.1f} "
            f"{r['sweep_ms_per_step']:8.3f} {r['sweep_steps']:5d} "
            f"{r['sweep_objects_touched']:7d} {r['sweep_end']}"
        )
        if args.breakdown:
            line += (
                f"  {r['step_ms_per_step']:14.3f} {r['collision_ms_per_step']:9.3f} "
                f"{r['solver_ms_per_step']:6.3f}"
            )
        print(line)
    rest = statistics.median(r["rest_ms_per_step"] for r in records)
    sweep = statistics.median(r["sweep_ms_per_step"] for r in records)
    print(f"median rest {rest:.3f} ms/step, sweep {sweep:.3f} ms/step")
    print(f"Panda collision meshes: {len(robot_parts)}, vertices {robot_parts}")
    if args.parts:
        for r in records:
            for obj, counts in r["parts_by_object"].items():
                print(f"{r['scene']:18} {obj:20} parts {len(counts):3d} vertices {counts}")
    meta = provenance()
    print(f"settings: {overrides or 'defaults'}, cores: {meta['host']['cores']}, "
          f"revision: {meta['git_revision']}")  # fmt: skip
    if args.json:
        request = {"scenes": args.scenes.split(","), "steps": args.steps, "set": overrides}
        with open(args.json, "w") as fh:
            json.dump({"request": request, "config": config.model_dump(), "records": records,
                       **meta}, fh, indent=2)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
