"""Shared fixtures: an isolated asset cache per test session, and scene-file helpers."""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import pytest


@pytest.fixture(scope="session", autouse=True)
def _asset_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Build assets once per run into a temporary cache, so tests never touch ~/.cache."""
    root = tmp_path_factory.mktemp("impact-cache")
    os.environ["IMPACT_CACHE_DIR"] = str(root)
    return root


@pytest.fixture()
def write_scene(tmp_path: Path):
    """Write YAML text (dedented) to a file and return its path."""

    def write(text: str, name: str = "scene.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


# A scene whose trials are short (2.45 s of execution, under a second to plan), for the tests
# that record videos.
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


@pytest.fixture(scope="session")
def short_reach(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The short_reach scene file, in a folder of its own (read it, do not write there)."""
    path = tmp_path_factory.mktemp("short_reach") / "short_reach.yaml"
    path.write_text(SHORT_REACH)
    return path


@pytest.fixture(scope="session")
def descent_off():
    """The trial config with `AStarConfig.descend_to_target` off: the planner as it was
    before the checked last descent, for tests whose known answers are its plans (walled_cup
    pushes its bag of chips, glass_gap has no plan at seed 0); what they test is not it."""
    from impact.eval.trial_config import TrialConfig
    from impact.planning.config import AStarConfig

    return TrialConfig(astar=AStarConfig(descend_to_target=False))
