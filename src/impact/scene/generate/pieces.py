"""What a draw is made of: pieces at their file poses, the candidate scene, the redraw signal."""

from __future__ import annotations

from dataclasses import dataclass


class Redraw(Exception):  # noqa: N818 (not an error: a signal to draw again)
    """This draw is unusable (the message says why); draw again."""


@dataclass(frozen=True)
class Piece:
    """One object of a draw, at the pose written to the file."""

    asset: str
    x: float  # metres, rounded to 1 mm
    y: float  # metres, rounded to 1 mm
    yaw: float  # degrees in [0, 360), rounded to 0.1
    role: str  # target, ring, gap, flank, wall, clutter or top
    on: int | None = None  # index of the piece it stands on


def piece(asset: str, x: float, y: float, yaw: float, role: str, on: int | None = None) -> Piece:
    """A piece at the pose as the file will hold it (rounding here keeps checks honest)."""
    yaw = round(yaw % 360.0, 1) % 360.0
    return Piece(asset, round(x, 3) + 0.0, round(y, 3) + 0.0, yaw + 0.0, role, on)


@dataclass(frozen=True)
class Draw:
    """One candidate scene: pieces (target first), unsafe indices, a description."""

    pieces: tuple[Piece, ...]
    unsafe: tuple[int, ...]
    description: str
