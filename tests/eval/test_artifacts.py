"""Where a bench run keeps each trial's video and figure."""

from __future__ import annotations

from pathlib import Path

import pytest

from impact.eval.artifacts import artifact_path
from impact.eval.store import TrialKey


def test_one_path_per_row_with_a_file_name_slug_of_the_provider():
    key = TrialKey("walled_cup", "impact", 3, "manual:my costs/a.yaml", "0123456789abcdef")
    path = artifact_path(Path("run"), "videos", key)
    assert path == Path("run/videos/walled_cup/impact__manual-my-costs-a.yaml__s3__01234567.mp4")
    cf = TrialKey("walled_cup", "cf_astar", 3, "", "fedcba9876543210")
    assert artifact_path(Path("run"), "figures", cf).name == "cf_astar__s3__fedcba98.png"


def test_unknown_kind():
    with pytest.raises(ValueError, match="artifact kind 'audio'"):
        artifact_path(Path("run"), "audio", TrialKey("a", "impact", 0, "", "0" * 16))  # type: ignore[arg-type]
