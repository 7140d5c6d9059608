"""One trial in one PNG (`plan --figure`, `bench --figures`): what the model saw, the map
the planner searched, what was planned and what the robot did.

Three panels: the marked image (the front camera with the numbered outlines the VLM is
shown, `perception/marks.py`); M' with push safety on the low-cost boundaries, the executed
tool path (red) under the planned one (dashed cyan, pushes orange arrows; a re-plan dashed blue),
and every object's footprint at its start (dotted) and end pose (solid; red when it moved
more than 1 cm or was touched, magenta); and a list of the objects touched or moved, with their
displacement and how long (and from when) they were touched.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from impact.costmap.maps import CostMaps
from impact.viz.costmap_figure import map_panel
from impact.viz.publish import discard, partial_path, publish

FIGURE_INCHES, FIGURE_DPI = (16.0, 5.6), 100
FIGURE_SIZE_PX = (1600, 560)  # width, height of every trial figure
MOVED_M = 0.01  # an object that moved more than this is drawn red
PLAN_RGB, REPLAN_RGB, PUSH_RGB = "#00c8ff", "#4060ff", "#ff8c00"
EXECUTED_RGB, MOVED_RGB = "#e41a1c", "#ff00ff"  # magenta as the video's touch outlines


@dataclass(frozen=True)
class ObjectTrace:
    """One object over a trial: footprints (K, 2) x, y [m] at the start and the end."""

    name: str
    start_xy: np.ndarray
    end_xy: np.ndarray
    displacement_m: float  # centre of mass, as the metrics count it
    contact_s: float  # simulated seconds the robot touched it
    first_contact_s: float | None  # when it was first touched; None: never


@dataclass(frozen=True)
class TrialPicture:
    """What the trial figure shows. Paths are x, y [m] in the world frame."""

    title: str
    marked_image: np.ndarray  # (H, W, 3) uint8
    maps: CostMaps
    planned_xy: tuple[np.ndarray, ...]  # (K, 2) per plan: the first, then any re-plans
    pushes_xy: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    executed_xy: np.ndarray  # (T, 2) the tool centre at each physics step
    objects: tuple[ObjectTrace, ...]
    target: str


def _closed(xy: np.ndarray) -> np.ndarray:
    return np.vstack([xy, xy[:1]]) if len(xy) else xy


def _map_panel(ax, picture: TrialPicture) -> None:
    maps = picture.maps
    map_panel(ax, maps, maps.M_prime, "M', planned (dashed) and executed (red) tool path", True)
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    for obj in picture.objects:
        moved = obj.displacement_m > MOVED_M or obj.contact_s > 0
        colour = MOVED_RGB if moved and obj.name != picture.target else "white"
        start, end = _closed(obj.start_xy), _closed(obj.end_xy)
        ax.plot(start[:, 1], start[:, 0], ":", color=colour, lw=1.0)
        ax.plot(end[:, 1], end[:, 0], "-", color=colour, lw=1.2)
    if len(picture.executed_xy):  # under the plan: where they agree the dashes show both
        executed = picture.executed_xy
        ax.plot(executed[:, 1], executed[:, 0], "-", color=EXECUTED_RGB, lw=2.5, alpha=0.8)
    for a, b in picture.pushes_xy:  # an arrow: the push's direction matters
        ax.annotate(
            "",
            xy=(b[1], b[0]),
            xytext=(a[1], a[0]),
            arrowprops={"arrowstyle": "-|>", "color": PUSH_RGB, "lw": 2.5, "mutation_scale": 14},
        )
    for k, path in enumerate(picture.planned_xy):
        if len(path):
            colour = PLAN_RGB if k == 0 else REPLAN_RGB
            ax.plot(path[:, 1], path[:, 0], "--", color=colour, lw=1.5)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)


def object_lines(objects: Sequence[ObjectTrace], target: str) -> list[str]:
    """One line per object touched or moved more than 1 mm, the target first."""
    lines = []
    for obj in sorted(objects, key=lambda o: (o.name != target, o.name)):
        if obj.contact_s <= 0 and obj.displacement_m <= 0.001:
            continue
        line = f"{obj.name}{' (target)' if obj.name == target else ''}: "
        line += f"moved {obj.displacement_m * 100:.1f} cm"
        if obj.first_contact_s is not None:
            line += f", touched {obj.contact_s:.2f} s from t = {obj.first_contact_s:.2f} s"
        lines.append(line)
    return lines or ["nothing touched or moved"]


def trial_figure(picture: TrialPicture, path: Path) -> Path:
    """Write the trial figure (FIGURE_SIZE_PX) to `path`, whole or not at all."""
    fig = Figure(figsize=FIGURE_INCHES, dpi=FIGURE_DPI)
    FigureCanvasAgg(fig)
    image_ax, map_ax, text_ax = fig.subplots(1, 3, width_ratios=[4.2, 3.6, 2.6])
    image_ax.imshow(picture.marked_image)
    image_ax.set_title("what the model sees (marked image)")
    image_ax.axis("off")
    _map_panel(map_ax, picture)
    text_ax.axis("off")
    text_ax.set_title("objects touched or moved", loc="left")
    text_ax.text(
        0.0,
        1.0,
        "\n".join(object_lines(picture.objects, picture.target)),
        va="top",
        ha="left",
        fontsize=8,
        wrap=True,
        transform=text_ax.transAxes,
    )
    fig.suptitle(picture.title)
    fig.subplots_adjust(left=0.02, right=0.99, bottom=0.1, top=0.86, wspace=0.15)
    try:
        fig.savefig(partial_path(path), format="png")
        return publish(path)
    except BaseException:
        discard(path)
        raise
