"""A scene whose trials are short (2.45 s of execution, under a second to plan), for the
tests that record videos."""

from __future__ import annotations

from pathlib import Path

SHORT_REACH = """\
name: short_reach
description: A mug a little ahead of the start, a sponge to the side.
target: mug
unsafe: [sponge]
objects:
  - name: mug
    asset: mug
    xy: [0.60, 0.0]
    reference_cost: -1
  - name: sponge
    asset: sponge
    xy: [0.62, -0.25]
    reference_cost: 1
start: [0.50, 0.0, 0]
"""


def write_short_reach(folder: Path) -> Path:
    path = Path(folder) / "short_reach.yaml"
    path.write_text(SHORT_REACH)
    return path
