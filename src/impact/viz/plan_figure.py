"""The planned tool paths of several methods drawn on M' (PNG)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from impact.costmap.maps import CostMaps
from impact.viz.costmap_figure import map_panel

COLOURS = ("#e41a1c", "#ffffff", "#ff7f00", "#984ea3")


def path_of(primitives: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """(K, 2) x, y [m] through the starts and ends of a plan's Transit, Move and Push
    primitives."""
    pts = []
    for p in primitives:
        if p.get("kind") in ("transit", "move", "push"):
            if not pts:
                pts.append(p["start"])
            pts.append(p["end"])
    return np.asarray(pts, dtype=float).reshape(-1, 2)


def plan_figure(
    maps: CostMaps, plans: Mapping[str, Sequence[Mapping[str, Any]]], path: Path, title: str = ""
) -> Path:
    """M' with each method's planned path (pushes drawn thicker); robot's left on the left."""
    fig = Figure(figsize=(6.5, 6), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    shown = map_panel(ax, maps, maps.M_prime, title or "planned paths on M' (pushes thick)", False)
    for k, (method, prims) in enumerate(plans.items()):
        pts = path_of(prims)
        colour = COLOURS[k % len(COLOURS)]
        if len(pts):
            ax.plot(pts[:, 1], pts[:, 0], "-", color=colour, lw=1.5, label=method)
            for p in prims:
                if p.get("kind") == "push":
                    a, b = np.asarray(p["start"]), np.asarray(p["end"])
                    ax.plot([a[1], b[1]], [a[0], b[0]], "-", color=colour, lw=4, alpha=0.7)
        else:
            ax.plot([], [], "-", color=colour, label=f"{method}: no plan")
    ax.legend(loc="lower left", fontsize=7)
    fig.colorbar(shown, ax=ax, shrink=0.7, label="M'")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path
