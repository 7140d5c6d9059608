"""A bench worker's worlds, built before it forks each trial (issue 15, throughput).

Every method of a (scene, seed) runs in the same jittered, settled world. A bench worker
runs each trial in a child it forks (`eval/deadline.py`), and fork copies PyBullet's
in-process (DIRECT) physics with the rest of the worker's memory. So the worker builds the
world of a (scene, seed) once (`prepare`, before the fork; with the robot's visual meshes,
since the first trial of a pair observes it), keeps the last `KEEP`, and each trial forked
from it takes its copy (`take`) instead of building one: the worker's own world is never
stepped. A world inherited this way gives the same trial, bit for bit, as one built in the
trial (`tests/eval/test_worlds.py`): the same calls built it, and the physics of a world
with and without the visual meshes is the same step for step (`tests/sim/test_world.py`).

The seconds a build took are added to the world stage of the trial that asked for it, so
stage sums still count every build. Only the local executor's workers do this (a
`BenchTrial` with `worlds`): `impact plan` and Ray tasks build their worlds in the trial.
"""

from __future__ import annotations

import hashlib
import logging
import os
import time
from collections import OrderedDict

from impact.eval.result import TrialRequest
from impact.scene.spec import SceneSpec
from impact.sim.world import World

log = logging.getLogger(__name__)

# Worlds a worker keeps: a seed's scenes come in blocks of four, method-major inside a
# block (`eval.bench.SCENE_BLOCK`), so a worker meets at most four pairs at a time.
KEEP = 4

_worlds: OrderedDict[str, World] = OrderedDict()
# (the worker's pid, the key of the trial it is about to fork, the seconds its build took)
_ready: tuple[int, str, float] | None = None


def key_for(spec: SceneSpec, request: TrialRequest) -> str:
    """What decides the built world: the scene, the seed, the sim config."""
    h = hashlib.sha256()
    for part in (spec.model_dump_json(), str(request.seed), request.config.sim.model_dump_json()):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def prepare(request: TrialRequest) -> None:
    """In the worker, before it forks `request`'s trial: have its world built and ready.
    A world that cannot be built is left to the trial, which records why."""
    global _ready
    _ready = None
    if request.config.sim.gui:
        return  # a window is not something to fork
    try:
        from impact.scene.loader import load_scene

        t0 = time.perf_counter()
        spec = load_scene(request.scene)
        key = key_for(spec, request)
        seconds = 0.0
        if key in _worlds:
            _worlds.move_to_end(key)
        else:
            _worlds[key] = World.create(spec, seed=request.seed, config=request.config.sim)
            seconds = time.perf_counter() - t0
            while len(_worlds) > KEEP:
                _, old = _worlds.popitem(last=False)
                old.close()
    except Exception:  # the trial builds its own world, and fails there if it must
        log.debug("building the world of %s failed", request, exc_info=True)
        return
    _ready = (os.getpid(), key, seconds)


def take(spec: SceneSpec, request: TrialRequest) -> tuple[World, float] | None:
    """In the trial's child: the world the worker built for `request` and the seconds that
    took for this trial (0 when an earlier trial built it); None in any other process
    (the worker's own worlds are never handed out, so they are never stepped)."""
    if _ready is None:
        return None
    worker, key, seconds = _ready
    if worker == os.getpid() or key not in _worlds or key != key_for(spec, request):
        return None
    return _worlds[key], seconds


def close_all() -> None:
    """Disconnect every kept world (tests; a worker's worlds otherwise end with it)."""
    global _ready
    _ready = None
    while _worlds:
        _, world = _worlds.popitem(last=False)
        world.close()
