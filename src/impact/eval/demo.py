"""`impact demo`: the main job on the embedded defaults (offline costs, a bundled scene).

IMPACT and the collision-free A* run side by side on the same seed; their metrics are
printed as a table, and the camera views, the marked image, the cost maps and the planned
paths are written under the output folder.
"""

from __future__ import annotations

import json
from pathlib import Path

from PIL import Image
from rich.console import Console
from rich.table import Table

from impact.eval.pipeline import perceive, trial_streams
from impact.eval.result import TrialRequest
from impact.eval.trial import run_trial
from impact.scene.loader import load_scene
from impact.semantics.providers import make_provider
from impact.semantics.rating import build_request, rate_scene
from impact.sim.config import SimConfig
from impact.sim.world import World
from impact.viz.costmap_figure import costmap_figure, voxel_figure
from impact.viz.plan_figure import plan_figure

DEMO_METHODS = ("impact", "cf_astar")


def run_demo(scene: str, out_dir: Path, seed: int, gui: bool, console: Console) -> None:
    """Perceive, rate, map, then run each demo method's trial and print the metrics."""
    spec = load_scene(scene)
    out_dir.mkdir(parents=True, exist_ok=True)
    console.print(f"[bold]scene[/bold] {spec.name}: {spec.description}")
    with World.create(spec, seed=seed, config=SimConfig(gui=gui)) as world:
        obs = world.observe()
    written = []
    for frame in obs.frames:
        path = out_dir / f"camera_{frame.name}.png"
        Image.fromarray(frame.rgb).save(path)
        written.append(path)
    _, marked = build_request(spec, obs)
    written.append(marked.save(out_dir / "marked.png"))
    mapping = [
        {"number": m.number, "object": m.name, "label": m.label, "pixel": m.pixel}
        for m in marked.marks
    ]
    (out_dir / "marks.json").write_text(json.dumps(mapping, indent=2) + "\n")
    written.append(out_dir / "marks.json")

    rated = rate_scene(spec, obs, make_provider("offline"))
    costs = Table("object", "offline cost", "reference", title="object costs (offline)")
    for name, cost in rated.costs.items():
        costs.add_row(name, str(cost), str(rated.reference[name]))
    console.print(costs)
    seen = perceive(spec, obs, rated.costs, trial_streams(seed)[0])
    title = f"{spec.name} (offline costs, seed {seed})"
    written.append(costmap_figure(seen.maps, out_dir / "costmap_M_Mprime.png", title))
    written.append(voxel_figure(seen.maps, out_dir / "costmap_V.png", title))

    results = {m: run_trial(TrialRequest(scene=scene, method=m, seed=seed)) for m in DEMO_METHODS}
    table = Table("metric", *DEMO_METHODS, title=f"one trial each, seed {seed}")
    rows = {
        "plan": lambda r: f"{r.status} ({r.planning_time_s:.2f} s)",
        "pushes": lambda r: str(sum(p["kind"] == "push" for p in r.primitives)),
        "ended": lambda r: r.ended.value,
        "reach_target": lambda r: str(r.reach_target),
        "path_cost": lambda r: f"{r.path_cost:g}",
        "contact_duration [s]": lambda r: f"{r.contact_duration:.2f}",
        "unsafe displacement [cm]": lambda r: f"{r.unsafe_displacement * 100:.1f}",
        "success": lambda r: str(r.success),
    }
    for label, cell in rows.items():
        table.add_row(label, *(cell(results[m]) for m in DEMO_METHODS))
    console.print(table)
    for m, r in results.items():
        if r.error:
            console.print(f"[red]{m} failed:[/red] {r.error}")
    plans = {m: r.primitives for m, r in results.items()}
    written.append(plan_figure(seen.maps, plans, out_dir / "plans.png", title))
    (out_dir / "trials.json").write_text(
        json.dumps([r.model_dump(mode="json") for r in results.values()], indent=2) + "\n"
    )
    written.append(out_dir / "trials.json")
    for path in written:
        console.print(f"wrote {path}", markup=False)
