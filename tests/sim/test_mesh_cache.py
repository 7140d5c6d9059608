"""Warming PyBullet's mesh cache in a bench worker changes no result."""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = """
import json
from impact.eval.deadline import run_trial_limited
from impact.eval.result import TrialRequest
from impact.scene.loader import load_scene
from impact.sim.world import warm_mesh_cache

request = TrialRequest(scene="pitcher_mug", method="cf_astar", seed=1)
cold = run_trial_limited(request)  # forked from a process that never loaded a mesh
warm_mesh_cache(load_scene("pitcher_mug"))
warm_mesh_cache(load_scene("pitcher_mug"))  # a second call loads nothing
warm = run_trial_limited(request)
print(json.dumps([r.model_dump(mode="json", exclude={"stage_times_s", "planning_time_s"})
                  for r in (cold, warm)]))
"""


def test_a_trial_forked_from_a_warm_process_gives_the_same_result():
    res = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    cold, warm = json.loads(res.stdout.strip().splitlines()[-1])
    assert cold["error"] is None and cold["ended"] == "reached", cold
    assert cold == warm
