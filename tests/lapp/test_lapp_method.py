"""The `lapp` method: planned with a learned validity grid, found by --lapp-model or the
environment, left out of groups where it cannot run, one line where it is named and cannot."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sklearn")
pytest.importorskip("safetensors")
pytest.importorskip("tokenizers")

from impact.errors import InputError
from impact.eval.methods import METHODS, CostSource, resolve_methods
from impact.eval.pipeline import perceive, reference_costs, trial_streams
from impact.eval.result import TrialRequest
from impact.eval.trial import run_trial
from impact.lapp.data import LappDataOptions, write_lapp_data
from impact.lapp.planner import (
    MODEL_ENV,
    LappPlanner,
    instruction_for,
    learned_blocked,
    unavailable,
)
from impact.lapp.train import TrainConfig, train
from impact.planning.types import PlanProblem, PlanStatus, SceneContext, ToolPose
from impact.scene.loader import load_scene
from impact.semantics.rating import scene_labels
from impact.sim.world import World

try:
    from impact.lapp.text import model_zip_path

    model_zip_path()
except InputError as exc:  # the weights package is installed separately (--no-deps)
    pytest.skip(str(exc), allow_module_level=True)

TINY = TrainConfig(
    max_samples=None,
    image_components=1,
    text_components=4,
    fourier_features=8,
    hidden=(16,),
    max_epochs=8,
    patience=2,
)


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory, short_reach: Path) -> Path:
    """A small model trained on three variants of short_reach (the sponge moved)."""
    folder = tmp_path_factory.mktemp("lapp_method")
    scenes = []
    for k, y in enumerate((-0.25, -0.15, 0.2)):
        path = folder / f"reach_{k}.yaml"
        path.write_text(
            short_reach.read_text()
            .replace("name: short_reach", f"name: reach_{k}")
            .replace("xy: [0.62, -0.25]", f"xy: [0.62, {y}]")
        )
        scenes.append(str(path))
    write_lapp_data(scenes, LappDataOptions(count=120, seed=0, trials=1), folder / "data")
    trained, _ = train(folder / "data", seed=0, config=TINY)
    return trained.save(folder / "model.npz")


def _problem(scene: Path) -> PlanProblem:
    spec = load_scene(str(scene))
    push_rng, _ = trial_streams(0)
    with World.create(spec, seed=0) as world:
        observation = world.observe()
    seen = perceive(spec, observation, reference_costs(spec), push_rng)
    start = ToolPose(spec.start[0], spec.start[1], math.radians(spec.start[2]))
    context = SceneContext.from_frames(observation.frames, scene_labels(spec))
    return PlanProblem(seen.maps, start, context=context)


def test_lapp_is_the_instruction_row_of_the_paper_group(model, monkeypatch):
    assert METHODS["lapp"].costs is CostSource.INSTRUCTION
    monkeypatch.setenv(MODEL_ENV, str(model))
    assert unavailable() == ""
    assert resolve_methods("paper")[-1] == "lapp"
    monkeypatch.setenv(MODEL_ENV, str(model.parent / "missing.npz"))
    assert "lapp" not in resolve_methods("paper")  # a group leaves out what cannot run
    with pytest.raises(InputError, match="impact lapp train"):
        resolve_methods("impact,lapp")


def test_the_instruction_names_the_low_cost_objects_by_label(short_reach):
    problem = _problem(short_reach)
    assert instruction_for(problem, 5) == "You can collide with the kitchen sponge."  # its label
    assert instruction_for(problem, 0) == "You may not touch anything."


def test_the_same_seed_gives_the_same_plan_and_the_grid_follows_the_instruction(
    model, monkeypatch, short_reach
):
    monkeypatch.setenv(MODEL_ENV, str(model))
    problem = _problem(short_reach)
    planner = LappPlanner()
    a = planner.plan(problem, np.random.default_rng([0, 2]))
    b = planner.plan(problem, np.random.default_rng([0, 2]))
    assert a.status is b.status
    assert a.waypoints == b.waypoints
    if a.status is PlanStatus.FOUND:
        assert a.waypoints[0].z == pytest.approx(problem.motion.approach_height_m)
    from impact.lapp.planner import LappOptions

    allowing = learned_blocked(problem, LappOptions(low_cost_max=5))
    nothing = learned_blocked(problem, LappOptions(low_cost_max=-1))
    assert allowing.shape == problem.maps.grid.shape
    assert not np.array_equal(allowing, nothing)  # the text reaches the validity grid


def test_a_lapp_trial_is_stored_like_any_other(model, monkeypatch, short_reach):
    monkeypatch.setenv(MODEL_ENV, str(model))
    result = run_trial(TrialRequest(scene=str(short_reach), method="lapp", seed=0))
    assert result.error is None, result.error
    assert result.method == "lapp" and result.costs == ""
    assert result.object_costs == reference_costs(load_scene(str(short_reach)))


def _impact(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    code = "import sys; from impact.cli import main; sys.argv[0] = 'impact'; main()"
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        timeout=120,
    )


def test_a_missing_model_is_one_line_that_says_how_to_train_one(tmp_path, short_reach):
    run = _impact("plan", str(short_reach), "--method", "lapp", "--lapp-model", str(tmp_path))
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "impact lapp train" in lines[0], run.stderr


def test_without_the_extra_lapp_is_one_line_and_exit_2(tmp_path, short_reach):
    """The extra's packages made unimportable (a None entry in sys.modules)."""
    code = (
        "import sys; sys.modules['safetensors'] = None; sys.modules['tokenizers'] = None; "
        "from impact.cli import main; sys.argv[0] = 'impact'; main()"
    )
    args = ["bench", "--scenes", str(short_reach), "--methods", "lapp", "--trials", "1"]
    run = subprocess.run(
        [sys.executable, "-c", code, *args, "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "impact[lapp]" in lines[0], run.stderr
    assert not (tmp_path / "run" / "results.sqlite").exists()


def test_a_bench_worker_loads_the_sentence_encoder_once_for_its_lapp_trials():
    """`Method.warm`: a worker loads LAPP's encoder before its first LAPP trial, so the
    trials it forks inherit it; a method without a warm step, or an unknown id, loads
    nothing and raises nothing. In a fresh interpreter, so that nothing is cached yet."""
    code = (
        "from impact.eval.executors import _warm_method\n"
        "from impact.lapp.text import _load_packaged\n"
        "_warm_method('impact'); _warm_method('no_such_method')\n"
        "assert _load_packaged.cache_info().currsize == 0\n"
        "_warm_method('lapp'); _warm_method('lapp')\n"
        "info = _load_packaged.cache_info()\n"
        "assert (info.currsize, info.misses) == (1, 1), info\n"
        "print('warm')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "warm"


def test_lapp_needs_the_camera_rig_its_model_was_trained_on(tmp_path):
    """A config that moves a camera leaves LAPP out of a group and refuses it by name, in one
    line and exit 2 at the command line; the default rig keeps it."""
    import yaml

    from impact.sim.config import SimConfig

    rig = SimConfig().cameras
    moved = (rig[0].model_copy(update={"eye": (1.20, 0.0, 0.70)}), *rig[1:])
    assert resolve_methods("lapp", cameras=rig) == ("lapp",)
    assert "lapp" in resolve_methods("paper", cameras=rig)
    assert "lapp" not in resolve_methods("paper", cameras=moved)
    with pytest.raises(InputError, match="default cameras"):
        resolve_methods("lapp", "--method", cameras=moved)
    config = tmp_path / "front_closer.yaml"
    cameras = [c.model_dump(mode="json") for c in moved]
    config.write_text(yaml.safe_dump({"sim": {"cameras": cameras}}))
    cli = Path(sys.executable).with_name("impact")
    done = subprocess.run(
        [str(cli), "plan", "pitcher_mug", "--method", "lapp", "--config", str(config)],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "default cameras" in done.stderr


def test_the_learned_grid_is_evaluated_on_every_layer_the_sampler_reads(
    model, monkeypatch, short_reach
):
    """Inside the layers of the sampler's z range and the start's height, the grid is the
    learned function's at every voxel centre; outside them it is blocked (never read). A
    start above the z range adds its own layer."""
    from impact.lapp.model import CollisionModel
    from impact.lapp.planner import LappOptions, evaluated_layers
    from impact.lapp.text import SentenceEncoder

    assert evaluated_layers((5, 5, 40), 0.0, 0.01, (0.02, 0.35), 0.30) == (2, 36)
    assert evaluated_layers((5, 5, 40), 0.0, 0.01, (0.02, 0.35), 0.38) == (2, 39)
    assert evaluated_layers((5, 5, 40), 0.0, 0.01, (0.02, 0.35), 0.90) == (2, 40)
    monkeypatch.setenv(MODEL_ENV, str(model))
    problem = _problem(short_reach)
    g = problem.maps.grid
    blocked = learned_blocked(problem, LappOptions())
    k0, k1 = evaluated_layers(
        g.shape, float(g.origin[2]), g.cell_m, (0.02, 0.35), problem.motion.approach_height_m
    )
    assert 0 < k0 < k1 < g.shape[2]
    assert blocked[:, :, :k0].all() and blocked[:, :, k1:].all()
    learned = CollisionModel.load(model)
    from impact.lapp.data import thumbnail

    pictures = np.stack([thumbnail(rgb) for rgb in problem.context.rgb])
    text = SentenceEncoder.load().encode([instruction_for(problem, 5)])[0]
    idx = np.indices(g.shape).reshape(3, -1).T
    centres = np.asarray(g.origin) + (idx + 0.5) * g.cell_m
    configs = np.column_stack([centres, np.full(len(centres), problem.start.yaw)])
    p = learned.collision_probability(
        learned.embed_image(pictures[0]), text, configs.astype(np.float32), pictures
    ).reshape(g.shape)
    full = p >= learned.threshold
    assert np.array_equal(blocked[:, :, k0:k1], full[:, :, k0:k1])
    assert full[:, :, k0:k1].any() and not full[:, :, k0:k1].all()


def test_the_planner_refuses_pictures_of_other_cameras(model, monkeypatch, short_reach):
    """The glimpse reads each picture where the training rig's calibration projects; a
    scene context whose front camera moved is refused with a line that says so."""
    from dataclasses import replace

    from impact.lapp.planner import LappOptions

    monkeypatch.setenv(MODEL_ENV, str(model))
    problem = _problem(short_reach)
    moved = problem.context.projections[0].copy()
    moved[0, 3] += 5.0  # five pixels to the right
    context = replace(problem.context, projections=(moved, *problem.context.projections[1:]))
    with pytest.raises(ValueError, match="cameras differ"):
        learned_blocked(replace(problem, context=context), LappOptions())
    learned_blocked(problem, LappOptions())  # the trial's own cameras are accepted
