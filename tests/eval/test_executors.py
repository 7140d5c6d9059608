"""Executors with stand-in trials in real worker processes: results, failures, crashes,
hangs stopped at the wall-clock limit."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import signal
import sys

import pytest

from impact.errors import InputError
from impact.eval.deadline import check_time_limit, run_trial_limited
from impact.eval.executors import (
    FAIL_ENV,
    LocalExecutor,
    RayExecutor,
    make_executor,
)
from impact.eval.result import (
    WALL_CLOCK_LIMIT,
    TrialEnd,
    TrialRequest,
    TrialResult,
    error_result,
)

LIMIT_S = 1.0  # the stand-ins take milliseconds; only an injected hang reaches this


def stand_in(request: TrialRequest) -> TrialResult:
    """A trial that depends only on its request (seed 13 raises, as a buggy trial would)."""
    if request.seed == 13:
        raise ValueError(f"stand-in cannot do seed {request.seed}\nsecond line")
    return TrialResult(
        scene=request.scene,
        method=request.method,
        seed=request.seed,
        costs=request.costs,
        status="found",
        ended=TrialEnd.REACHED,
        reach_target=True,
        path_cost=float(request.seed % 3),
        success=request.seed % 2 == 0,
        stage_times_s={"pid": float(os.getpid()), "ppid": float(os.getppid())},
    )


def _child(conn) -> None:
    conn.send(os.getpid())
    conn.close()


def forking_stand_in(request: TrialRequest) -> TrialResult:
    """Like the sampling planners: fork a child for part of the work."""
    parent, child = mp.get_context("fork").Pipe(duplex=False)
    proc = mp.get_context("fork").Process(target=_child, args=(child,), daemon=True)
    proc.start()
    pid = parent.recv()
    proc.join()
    return stand_in(request).model_copy(update={"plan_cost": float(pid != os.getpid())})


def worker_killer(request: TrialRequest) -> TrialResult:
    """Seed 2 kills the pool worker its trial runs under (as the OOM killer might)."""
    if request.seed == 2:
        os.kill(os.getppid(), signal.SIGKILL)
    return stand_in(request)


def requests(n: int, scene: str = "pitcher_mug") -> list[TrialRequest]:
    return [TrialRequest(scene=scene, method="impact", seed=k) for k in range(n)]


def comparable(result: TrialResult) -> dict:
    return result.model_dump(exclude={"stage_times_s"})


def test_local_pool_returns_every_trial_from_worker_processes():
    ex = LocalExecutor(workers=2, trial_fn=stand_in)
    try:
        got = dict(ex.run(requests(6)))
    finally:
        ex.close()
    assert set(got) == set(requests(6))
    for request, result in got.items():
        assert comparable(result) == comparable(stand_in(request))
    # Each trial runs in a child forked by one of the (at most 2) pool workers.
    pids = {int(r.stage_times_s["pid"]) for r in got.values()}
    workers = {int(r.stage_times_s["ppid"]) for r in got.values()}
    assert os.getpid() not in pids | workers and not pids & workers
    assert len(pids) == 6 and 1 <= len(workers) <= 2


def test_workers_may_fork_children():
    ex = LocalExecutor(workers=2, trial_fn=forking_stand_in)
    try:
        got = [r for _, r in ex.run(requests(3))]
    finally:
        ex.close()
    assert [r.plan_cost for r in got] == [1.0, 1.0, 1.0]
    assert all(r.ended is TrialEnd.REACHED for r in got)


def test_a_trial_that_raises_becomes_an_error_result_and_the_rest_complete():
    batch = [*requests(3), TrialRequest(scene="pitcher_mug", method="impact", seed=13)]
    ex = LocalExecutor(workers=2, trial_fn=stand_in)
    try:
        got = dict(ex.run(batch))
    finally:
        ex.close()
    assert len(got) == 4
    failed = got[batch[-1]]
    assert failed.ended is TrialEnd.ERROR and failed.status == "error" and not failed.success
    assert failed.error == "ValueError: stand-in cannot do seed 13"  # one line
    assert all(got[r].ended is TrialEnd.REACHED for r in batch[:3])


def test_injected_failures_raise_or_kill_the_worker(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setenv(FAIL_ENV, "pitcher_mug:impact:1, pitcher_mug:impact:3:crash")
    batch = requests(6)
    ex = LocalExecutor(workers=2, trial_fn=stand_in)
    try:
        got = dict(ex.run(batch))
        # The pool was replaced after the crash and still works.
        again = dict(ex.run(requests(1, "glass_gap")))
    finally:
        ex.close()
    assert len(got) == 6
    assert got[batch[1]].error.startswith("InjectedFailureError: IMPACT_BENCH_FAIL asked")
    assert "worker process died" in got[batch[3]].error
    for k in (0, 2, 4, 5):  # including the one that shared the pool with the crash
        assert comparable(got[batch[k]]) == comparable(stand_in(batch[k]))
    assert next(iter(again.values())).ended is TrialEnd.REACHED


def assert_stopped_at_the_limit(result: TrialResult, limit_s: float) -> None:
    assert result.ended is TrialEnd.TIME_LIMIT and result.status == WALL_CLOCK_LIMIT
    assert result.plan_message == f"wall-clock limit of {limit_s:g} s reached"
    assert result.error is None and not result.success and not result.measured


def test_a_hung_trial_ends_at_the_time_limit_and_the_rest_complete(
    monkeypatch: pytest.MonkeyPatch,
):
    """The injected hang blocks in C code holding the GIL, deaf to SIGINT and SIGTERM (as
    PyBullet's IK did on a NaN start): only killing its process ends it."""
    monkeypatch.setenv(FAIL_ENV, "pitcher_mug:impact:1:hang,pitcher_mug:impact:3:crash")
    batch = requests(5)
    ex = LocalExecutor(workers=2, trial_fn=stand_in, time_limit_s=LIMIT_S)
    try:
        got = dict(ex.run(batch))
    finally:
        ex.close()
    assert len(got) == 5
    assert_stopped_at_the_limit(got[batch[1]], LIMIT_S)
    assert got[batch[1]].seed == 1 and got[batch[1]].scene == "pitcher_mug"
    crashed = got[batch[3]]
    assert crashed.ended is TrialEnd.ERROR
    assert crashed.error.startswith("the worker process died (exit code 70;")
    for k in (0, 2, 4):
        assert comparable(got[batch[k]]) == comparable(stand_in(batch[k]))


def test_a_trial_that_kills_its_pool_worker_is_found_and_recorded_as_an_error():
    batch = requests(4)
    ex = LocalExecutor(workers=2, trial_fn=worker_killer)
    try:
        got = dict(ex.run(batch))
    finally:
        ex.close()
    assert len(got) == 4
    assert got[batch[2]].ended is TrialEnd.ERROR and "worker process died" in got[batch[2]].error
    for k in (0, 1, 3):  # those in flight with it ran again, one at a time
        assert comparable(got[batch[k]]) == comparable(stand_in(batch[k]))


def test_run_trial_limited_runs_here_under_the_limit(monkeypatch: pytest.MonkeyPatch):
    """What `impact plan` calls: the trial in a forked child of this process."""
    request = TrialRequest(scene="pitcher_mug", method="impact", seed=4)
    result = run_trial_limited(request, LIMIT_S, stand_in)
    assert comparable(result) == comparable(stand_in(request))
    assert int(result.stage_times_s["ppid"]) == os.getpid() != int(result.stage_times_s["pid"])
    failed = run_trial_limited(request.model_copy(update={"seed": 13}), LIMIT_S, stand_in)
    assert failed.ended is TrialEnd.ERROR and failed.error.startswith("ValueError: stand-in")
    monkeypatch.setenv(FAIL_ENV, "pitcher_mug:impact:4:hang")
    assert_stopped_at_the_limit(run_trial_limited(request, 0.5, stand_in), 0.5)
    assert not mp.active_children()  # the hung child was killed and reaped


def test_ctrl_c_while_a_trial_runs_here_kills_its_process(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setenv(FAIL_ENV, "pitcher_mug:impact:0:hang")

    def ctrl_c(*_):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, ctrl_c)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        with pytest.raises(KeyboardInterrupt):
            run_trial_limited(requests(1)[0], 600.0, stand_in)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert not mp.active_children()


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_the_time_limit_must_be_a_positive_number_of_seconds(bad: float):
    with pytest.raises(InputError, match="--trial-time-limit must be a positive number"):
        check_time_limit(bad)
    with pytest.raises(InputError, match="--trial-time-limit"):
        LocalExecutor(workers=1, time_limit_s=bad)


def test_error_result_keeps_the_request():
    r = error_result(TrialRequest(scene="a", method="rrt", seed=4, costs="x"), "boom\nmore")
    assert (r.scene, r.method, r.seed, r.costs, r.error) == ("a", "rrt", 4, "x", "boom")
    assert r.ended is TrialEnd.ERROR and r.status == "error"


def test_executor_choice_is_checked():
    with pytest.raises(InputError, match="expected one of local, ray"):
        make_executor("slurm")
    with pytest.raises(InputError, match="--address is for --executor ray"):
        make_executor("local", address="ray://x:10001")


def test_ray_missing_is_one_clear_line(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(InputError, match=r"pip install 'impact\[cluster\]'"):
        make_executor("ray")


def test_ray_runs_stand_ins_and_records_failures(monkeypatch: pytest.MonkeyPatch):
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install impact[cluster])")
    # Ray workers do not share this test's sys.path: ship the stand-in by value.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    fail = "pitcher_mug:impact:1,pitcher_mug:impact:4:hang,pitcher_mug:impact:5:crash"
    monkeypatch.setenv(FAIL_ENV, fail)
    batch = [*requests(6), TrialRequest(scene="pitcher_mug", method="impact", seed=13)]
    ex = RayExecutor(workers=2, trial_fn=stand_in, time_limit_s=LIMIT_S)
    try:
        got = dict(ex.run(batch))
    finally:
        ex.close()
        ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert len(got) == 7
    assert got[batch[1]].error.startswith("InjectedFailureError: IMPACT_BENCH_FAIL asked")
    assert got[batch[6]].error == "ValueError: stand-in cannot do seed 13"
    assert_stopped_at_the_limit(got[batch[4]], LIMIT_S)
    assert got[batch[5]].error.startswith("the worker process died (exit code 70;")
    for k in (0, 2, 3):
        assert comparable(got[batch[k]]) == comparable(stand_in(batch[k]))


def test_workers_share_the_cores_among_their_numerical_threads(monkeypatch: pytest.MonkeyPatch):
    """Two workers on two cores get one BLAS/OpenMP thread each, four workers on eight get
    two; a variable the user set is kept."""
    from impact.eval.executors import THREAD_VARIABLES, share_threads

    for name in THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    assert share_threads(2, cores=2) == 1
    assert all(os.environ[name] == "1" for name in THREAD_VARIABLES)
    for name in THREAD_VARIABLES:
        monkeypatch.delenv(name)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    assert share_threads(4, cores=8) == 2
    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"
    assert os.environ["OMP_NUM_THREADS"] == "2" and os.environ["MKL_NUM_THREADS"] == "2"
    assert share_threads(3, cores=2) == 1  # never fewer than one
