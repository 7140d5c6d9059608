"""Sharing a (scene, seed)'s observation and fusion across methods changes no result."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np

from impact.eval.bench import BenchSpec, run_bench
from impact.eval.perception_share import SHARE_DIR, PerceptionShare, share_key
from impact.eval.pipeline import perceive, trial_streams
from impact.eval.store import DB_NAME
from impact.eval.trial_config import TrialConfig, parse_config
from impact.perception.fusion import fuse
from impact.scene.loader import load_scene, scene_path
from impact.sim.world import World

# Columns that differ between identical trials: timings and where the row came from.
NOT_COMPARED = {"planning_time_s", "stage_times_s", "finished_at", "run_id", "git_revision"}


def _rows(folder: Path) -> list[dict]:
    db = sqlite3.connect(folder / DB_NAME)
    try:
        cursor = db.execute("SELECT * FROM trials ORDER BY scene, method, seed")
        names = [d[0] for d in cursor.description]
        return [dict(zip(names, r, strict=True)) for r in cursor]
    finally:
        db.close()


def test_an_entry_reads_back_exactly_and_gives_the_same_maps(tmp_path: Path):
    spec = load_scene("pitcher_mug")
    with World.create(spec, seed=3) as world:
        observation = world.observe()
    voxels = fuse(observation, spec.workspace)
    share = PerceptionShare(tmp_path / "share")
    share.save("k", observation, voxels)
    assert share.load("missing") is None
    seen_obs, seen_vox = share.load("k")
    for a, b in zip(observation.frames, seen_obs.frames, strict=True):
        assert a.name == b.name and a.labels == b.labels and a.intrinsics == b.intrinsics
        for field in ("rgb", "depth", "segmentation", "world_from_camera"):
            x, y = getattr(a, field), getattr(b, field)
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True)
    assert seen_obs.object_names == observation.object_names
    assert seen_vox.grid == voxels.grid and seen_vox.names == voxels.names
    assert np.array_equal(seen_vox.labels, voxels.labels)
    assert (seen_vox.point_counts, seen_vox.missing) == (voxels.point_counts, voxels.missing)
    costs = {o.name: o.reference_cost for o in spec.objects}
    fresh = perceive(spec, observation, costs, trial_streams(3)[0])
    shared = perceive(spec, seen_obs, costs, trial_streams(3)[0], voxels=seen_vox)
    for name in ("V", "M", "M_prime", "f_s", "normals"):
        x, y = getattr(fresh.maps, name), getattr(shared.maps, name)
        assert np.array_equal(x, y, equal_nan=True), name
    assert shared.stage_times_s["fusion"] == 0.0
    share.clear()
    assert not share.folder.exists()


def test_the_key_follows_the_scene_the_seed_and_the_camera_and_fusion_configs():
    text = scene_path("pitcher_mug").read_bytes()
    base = share_key(text, 0, TrialConfig())
    assert share_key(text, 1, TrialConfig()) != base
    assert share_key(text + b"\n# edit\n", 0, TrialConfig()) != base
    assert share_key(text, 0, parse_config("fusion: {cell_m: 0.02}", "c")) != base
    assert share_key(text, 0, parse_config("sim: {jitter_xy_m: 0.0}", "c")) != base
    # The planner's and cost map's settings do not change what the cameras see.
    assert share_key(text, 0, parse_config("astar: {lambda_s: 5}", "c")) == base
    assert share_key(text, 0, parse_config("costmap: {alpha: 0.5}", "c")) == base


def test_rows_are_identical_with_and_without_sharing(tmp_path: Path):
    """2 scenes x 3 methods x 1 seed; one worker, so every (scene, seed) is shared."""
    runs = {}
    for share in (True, False):
        out = tmp_path / ("shared" if share else "alone")
        spec = BenchSpec(
            scenes=("pitcher_mug", "cardboard_vase"),
            methods="impact,astar_nodir,cf_astar",
            trials=1,
            workers=1,
            out=out,
            share_perception=share,
        )
        run_bench(spec)
        assert not (out / SHARE_DIR).exists()  # removed with the run
        runs[share] = _rows(out)
    assert len(runs[True]) == 6
    strip = [{k: v for k, v in r.items() if k not in NOT_COMPARED} for r in runs[True]]
    assert strip == [{k: v for k, v in r.items() if k not in NOT_COMPARED} for r in runs[False]]

    fused = [json.loads(r["stage_times_s"])["fusion"] for r in runs[True]]
    assert sum(f == 0.0 for f in fused) == 4  # the 2nd and 3rd method of each scene read it
    assert all(json.loads(r["stage_times_s"])["fusion"] > 0 for r in runs[False])


def test_a_trial_takes_the_shared_rating_of_its_provider(tmp_path: Path):
    """A rating planted in the share (costs the offline provider would never give) is what
    the trial plans with; another provider string does not see it."""
    from impact.eval.result import TrialRequest
    from impact.eval.trial import run_trial

    share = PerceptionShare(tmp_path / "share")
    request = TrialRequest(scene="pitcher_mug", method="astar_nodir", seed=0)
    key = share.key_for("pitcher_mug", 0, request.config)
    plain = run_trial(request)
    planted = {name: 7 for name in plain.object_costs} | {"mug": -1}
    share.save_costs(key, "offline", planted, "offline (planted)", ["planted"])
    assert share.load_costs(key, "openai:gpt-4o") is None
    shared = run_trial(request, share=share)
    assert shared.object_costs == planted and shared.costs == "offline (planted)"
    assert "planted" in shared.warnings
    share.remove(key)
    assert list(share.folder.iterdir()) == []
