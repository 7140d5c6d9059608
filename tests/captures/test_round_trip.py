"""`impact capture` then planning from the folder = the simulated pipeline on the same seed.

And the real-world path imports no PyBullet (paper Sec. VI runs it on a real arm).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.ndimage import binary_dilation

from impact.capture.plan import plan_from_captures
from impact.eval.methods import METHODS
from impact.eval.pipeline import perceive, reference_costs
from impact.perception.captures import read_capture
from impact.perception.fusion import fuse
from impact.planning.types import PlanProblem, ToolPose
from impact.scene.loader import load_scene

SEED = 0
DEMO_SCENE = "walled_cup"


@pytest.fixture(scope="module")
def simulated():
    """The trial's own perception and plan of walled_cup (costs: the scene's)."""
    from impact.sim.world import World

    spec = load_scene(DEMO_SCENE)
    with World.create(spec, seed=SEED) as world:
        observation = world.observe()
    seen = perceive(spec, observation, reference_costs(spec), np.random.default_rng([SEED, 1]))
    start = ToolPose(spec.start[0], spec.start[1], math.radians(spec.start[2]))
    plan = (
        METHODS["impact"]
        .make_planner()
        .plan(PlanProblem(seen.maps, start), np.random.default_rng([SEED, 2]))
    )
    return spec, seen, plan


def _within_one_voxel(a: np.ndarray, b: np.ndarray) -> bool:
    ball = np.ones((3, 3, 3), dtype=bool)
    return bool(np.all(a <= binary_dilation(b, ball)) and np.all(b <= binary_dilation(a, ball)))


def test_same_labelled_voxels_within_one_voxel(clean_capture: Path, simulated) -> None:
    _, seen, _ = simulated
    capture = read_capture(clean_capture)
    voxels = fuse(capture.observation, capture.workspace)
    assert voxels.names == seen.voxels.names
    for k, name in enumerate(voxels.names):
        ours, theirs = voxels.labels == k, seen.voxels.labels == k
        assert _within_one_voxel(ours, theirs), name
    assert np.mean(voxels.labels == seen.voxels.labels) > 0.999


def test_same_plan(clean_capture: Path, simulated, tmp_path: Path) -> None:
    _, _, plan = simulated
    result = plan_from_captures(clean_capture, tmp_path, costs="objects", seed=SEED)
    assert result.found and plan.found
    assert result.primitives == plan.primitives
    assert result.trajectory.waypoints() == plan.waypoints
    for name in ("trajectory_json", "trajectory_csv", "figure", "summary"):
        assert result.files[name].is_file(), name


def test_noise_keeps_every_footprint(noisy_capture: Path, simulated) -> None:
    _, seen, _ = simulated
    capture = read_capture(noisy_capture)
    voxels = fuse(capture.observation, capture.workspace)
    for name in seen.voxels.object_names:
        a, b = voxels.footprint(name), seen.voxels.footprint(name)
        iou = (a & b).sum() / (a | b).sum()
        assert iou >= 0.7, f"{name}: footprint IoU {iou:.2f}"


def test_noisy_plan_replayed_reaches_the_target(noisy_capture: Path, tmp_path: Path) -> None:
    result = plan_from_captures(noisy_capture, tmp_path, costs="offline", execute=True)
    assert result.found
    assert result.replay is not None and result.replay.reach_target
    assert result.to_json()["execute"]["reach_target"] is True


def test_planning_from_captures_imports_no_pybullet(clean_capture: Path, tmp_path: Path) -> None:
    script = (
        "import sys\n"
        "from impact.capture.plan import plan_from_captures\n"
        f"r = plan_from_captures({str(clean_capture)!r}, {str(tmp_path)!r}, costs='offline')\n"
        "assert r.found, r.message\n"
        "assert 'pybullet' not in sys.modules, 'pybullet was imported'\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
