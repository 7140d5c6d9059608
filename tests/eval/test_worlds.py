"""A bench worker's worlds built before the fork (`eval/worlds.py`): the same rows as worlds
built in each trial; handed only to forked children; the last four kept."""

from __future__ import annotations

import multiprocessing as mp
import sqlite3
from pathlib import Path

from impact.eval import worlds
from impact.eval.bench import BenchSpec, run_bench
from impact.eval.result import TrialRequest
from impact.eval.store import DB_NAME
from impact.scene.loader import load_scene
from impact.sim._pybullet import pb

# Columns that differ between identical trials: timings and where the row came from.
NOT_COMPARED = {"planning_time_s", "stage_times_s", "finished_at", "run_id", "git_revision"}


def _rows(folder: Path) -> list[dict]:
    db = sqlite3.connect(folder / DB_NAME)
    try:
        cursor = db.execute("SELECT * FROM trials ORDER BY scene, method, seed")
        names = [c[0] for c in cursor.description]
        return [
            {k: v for k, v in zip(names, row, strict=True) if k not in NOT_COMPARED}
            for row in cursor
        ]
    finally:
        db.close()


def test_rows_are_identical_with_and_without_the_workers_worlds(tmp_path: Path):
    """2 scenes x 3 methods x 1 seed, one worker: with its worlds, 2 builds serve 6 trials
    (two of the methods push, and the sampling planner's world is observed by nobody else)."""
    runs = {}
    for built in (True, False):
        out = tmp_path / ("worlds" if built else "alone")
        spec = BenchSpec(
            scenes=("cardboard_vase", "pitcher_mug"),
            methods="impact,cf_rrt,astar_nodir",
            trials=1,
            workers=1,
            out=out,
            share_worlds=built,
        )
        run_bench(spec)
        runs[built] = _rows(out)
    assert len(runs[True]) == 6
    assert runs[True] == runs[False]


def _child_takes(spec, request, conn) -> None:
    got = worlds.take(spec, request)
    conn.send(None if got is None else (got[0].client, got[1] > 0.0))
    conn.close()


def test_a_built_world_goes_to_forked_children_only_and_four_are_kept():
    spec = load_scene("pitcher_mug")
    requests = [TrialRequest(scene="pitcher_mug", method="impact", seed=k) for k in range(5)]
    try:
        worlds.prepare(requests[0])
        assert worlds.take(spec, requests[0]) is None  # never the worker's own world
        ctx = mp.get_context("fork")
        taken = []
        for request in (requests[0], requests[1]):
            a, b = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_child_takes, args=(spec, request, b))
            proc.start()
            taken.append(a.recv())
            proc.join()
        first = worlds._worlds[worlds.key_for(spec, requests[0])]
        assert taken[0] == (first.client, True)  # built for this trial: its seconds count
        assert taken[1] is None  # another seed: another world, not ready
        worlds.prepare(requests[0])  # built already: ready again, with no seconds
        for request in requests[1:]:
            worlds.prepare(request)
        assert len(worlds._worlds) == worlds.KEEP
        assert not pb.isConnected(physicsClientId=first.client)  # the oldest was closed
    finally:
        worlds.close_all()


def test_a_worker_builds_the_world_its_trial_then_runs_in():
    """`run_in_worker` with a `BenchTrial(worlds=True)` builds the world here, forks the
    trial into it, and gets the result of a trial that built its own."""
    from impact.eval.bench import BenchTrial
    from impact.eval.executors import run_in_worker
    from impact.eval.trial import run_trial

    request = TrialRequest(scene="cardboard_vase", method="impact", seed=1)
    try:
        inherited = run_in_worker(request, BenchTrial(None, None, worlds=True))
        assert list(worlds._worlds) == [worlds.key_for(load_scene("cardboard_vase"), request)]
    finally:
        worlds.close_all()
    alone = run_trial(request)
    skip = {"planning_time_s", "stage_times_s"}
    assert inherited.model_dump(exclude=skip) == alone.model_dump(exclude=skip)
    assert inherited.status == "found" and inherited.primitives  # a trial that did something
