"""Study fixtures: a study built once per session from synthetic videos, a fresh copy of it
per test, and its website live on 127.0.0.1."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from study_helpers import Live, bench_run, live_server

from impact.study.build import build_study


@pytest.fixture(scope="session")
def built_study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A study of 8 questions built once per session from a synthetic bench run."""
    root = tmp_path_factory.mktemp("study")
    run = bench_run(root / "run")
    build_study([run], root / "study")
    return root / "study"


@pytest.fixture()
def study_dir(built_study: Path, tmp_path: Path) -> Path:
    """A fresh copy of the built study (no answers yet) for one test."""
    return Path(shutil.copytree(built_study, tmp_path / "study"))


@pytest.fixture()
def live(study_dir: Path) -> Iterator[Live]:
    with live_server(study_dir) as server:
        yield server
