"""Capture folders of walled_cup (the example capture's scene), made once per session (PyBullet
renders them)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from impact.capture.writer import CaptureNoise, capture_scene

DEMO_SCENE = "walled_cup"


@pytest.fixture(scope="session")
def clean_capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """walled_cup, seed 0, three default cameras, exact depth (0.1 mm units)."""
    folder = tmp_path_factory.mktemp("capture") / DEMO_SCENE
    capture_scene(DEMO_SCENE, 0, folder)
    return folder


@pytest.fixture(scope="session")
def noisy_capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same with 2 mm Gaussian depth noise and 5% holes (the issue's noise test)."""
    folder = tmp_path_factory.mktemp("capture") / f"{DEMO_SCENE}_noisy"
    capture_scene(DEMO_SCENE, 0, folder, CaptureNoise(depth_noise_mm=2.0, holes=0.05))
    return folder


@pytest.fixture()
def capture_copy(clean_capture: Path, tmp_path: Path) -> Path:
    """A private copy of the clean capture, for tests that break it."""
    return Path(shutil.copytree(clean_capture, tmp_path / "capture"))
