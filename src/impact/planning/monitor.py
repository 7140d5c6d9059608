"""Watching a push land: does the pushed object, as the cameras now see it, stand where the
plan predicted (paper Sec. IV-B-2's d = D cos(φ)^γ, here f D cos(φ)^γ), and did nothing else move?

Only perceived maps are compared, never the simulator's poses: the closed loop re-plans
when an object strays from its predicted displacement by more than a stated tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from impact.costmap.maps import CostMaps
from impact.planning.types import Push


class StrayTolerance(BaseModel):
    """How far a perceived object may stand from where the plan put it before re-planning."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    position_m: float = Field(default=0.03, gt=0)  # footprint centroid off its prediction
    min_overlap: float = Field(default=0.5, ge=0, le=1)  # IoU of predicted and seen footprints


@dataclass(frozen=True)
class Stray:
    """An object that is not where the plan expected it: how far off [m] and the overlap."""

    name: str
    off_m: float
    overlap: float
    pushed: bool  # the object the push drove, or another one it set moving


def _centroid(grid, fp: np.ndarray) -> np.ndarray | None:
    cells = np.argwhere(fp)
    if len(cells) == 0:
        return None
    return grid.cell_centre_xy(cells[:, 0], cells[:, 1]).mean(axis=0)


def _shifted(fp: np.ndarray, shift: tuple[int, int]) -> np.ndarray:
    out = np.zeros_like(fp)
    nx, ny = fp.shape
    dx, dy = shift
    src = fp[max(0, -dx) : nx - max(0, dx), max(0, -dy) : ny - max(0, dy)]
    out[max(0, dx) : max(0, dx) + src.shape[0], max(0, dy) : max(0, dy) + src.shape[1]] = src
    return out


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.count_nonzero(a | b)
    return np.count_nonzero(a & b) / union if union else 1.0


def strays(
    before: CostMaps, after: CostMaps, push: Push, tolerance: StrayTolerance | None = None
) -> tuple[Stray, ...]:
    """The objects (the pushed one first) that the new maps show away from where `push`
    predicted: the pushed object moved by `push.displacement`, every other one still.
    Empty when the push landed. An object the cameras no longer see counts as strayed."""
    tol = tolerance or StrayTolerance()
    grid = before.grid
    out = []
    for name in before.names:
        pushed = name == push.object
        d = push.displacement if pushed else (0.0, 0.0)
        shift = (round(d[0] / grid.cell_m), round(d[1] / grid.cell_m))
        predicted = _shifted(before.footprints[name], shift)
        seen = after.footprints.get(name)
        c0 = _centroid(grid, before.footprints[name])
        c1 = _centroid(grid, seen) if seen is not None else None
        if c0 is None:
            continue
        if c1 is None:
            out.append(Stray(name, math.inf, 0.0, pushed))
            continue
        expected = c0 + np.asarray(d)
        if np.count_nonzero(predicted) < np.count_nonzero(before.footprints[name]):
            # Pushed partly off the map: the cameras see only the part on it, so compare
            # with the centroid of that part (plus the push's remainder below a cell).
            on_map = _centroid(grid, predicted)
            if on_map is not None:
                expected = on_map + (np.asarray(d) - np.asarray(shift) * grid.cell_m)
        off = float(np.hypot(*(c1 - expected)))
        overlap = _iou(predicted, seen)
        if off > tol.position_m or overlap < tol.min_overlap:
            out.append(Stray(name, off, overlap, pushed))
    return tuple(sorted(out, key=lambda s: not s.pushed))
