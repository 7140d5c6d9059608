"""Where trials run: a local process pool, or Ray (a local instance or a cluster).

Both take TrialRequests and yield (request, TrialResult) pairs as trials finish, in any
order. A worker runs each trial in a forked child under the wall-clock limit
(`impact.eval.deadline`, `--trial-time-limit`, default 600 s): a trial that hangs, even
inside C code, is killed at the limit and comes back with `ended="time_limit"`. A trial that
raises, even outside `run_trial`, or whose process dies, comes back as a result with
`ended="error"` and the exception in one line: a failed trial is data, and the run goes on.
The results are the same on both executors for the same seeds, since a trial depends only on
its request.

Failure injection for tests: IMPACT_BENCH_FAIL (`scene:method:seed[:crash|:hang]`), read
only by the trial wrapper in `impact.eval.deadline`; see there.
"""

from __future__ import annotations

import functools
import logging
import multiprocessing as mp
import os
import signal
import socket
import threading
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import suppress
from typing import Protocol

from impact.errors import InputError
from impact.eval.deadline import (
    DEFAULT_TRIAL_TIME_LIMIT_S,
    FAIL_ENV,
    InjectedFailureError,
    TrialFn,
    check_time_limit,
    run_trial_limited,
)
from impact.eval.deadline import one_line as _one_line
from impact.eval.result import TrialRequest, TrialResult, error_result

log = logging.getLogger(__name__)

__all__ = [
    "EXECUTORS",
    "FAIL_ENV",
    "InjectedFailureError",
    "LocalExecutor",
    "RayExecutor",
    "TrialExecutor",
    "make_executor",
    "run_in_worker",
    "shutdown_quietly",
]
EXECUTORS = ("local", "ray")
REACH_TIMEOUT_S = 5.0  # `ray.init` retries an unreachable address for minutes: ask first
Finished = tuple[TrialRequest, TrialResult]


class TrialExecutor(Protocol):
    """Runs trials somewhere; yields each as it finishes."""

    name: str
    workers: int

    def run(self, requests: Iterable[TrialRequest]) -> Iterator[Finished]: ...

    def close(self, abort: bool = False) -> None: ...


def run_in_worker(
    request: TrialRequest,
    trial_fn: TrialFn | None = None,
    limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S,
) -> TrialResult:
    """What a worker process runs for one trial: `run_trial_limited` (default `trial_fn`:
    impact's run_trial), so the trial itself runs in a child of the worker. The worker
    parses the robot's meshes and the scene's once, before its first trial of the scene,
    and every trial forked from it inherits them (`sim.world.warm_mesh_cache`, and the arm's
    reach band, `robot.kinematics.warm_reach`, and the compiled loops of the robot model
    and the A*, `robot.compiled.warm` and `planning.compiled.warm`); likewise what a method
    loads once (`Method.warm`: LAPP's sentence encoder)."""
    _warm(request.scene)
    _warm_method(request.method)
    return run_trial_limited(request, limit_s, trial_fn)


_WARMED_SCENES: set[str] = set()
_WARMED_METHODS: set[str] = set()


def _warm_method(method: str) -> None:
    """Load what `method` loads once per process, once per worker; a failure is left to the
    trial, which records why."""
    if method in _WARMED_METHODS:
        return
    _WARMED_METHODS.add(method)
    try:
        from impact.eval.methods import METHODS

        warm = METHODS[method].warm if method in METHODS else None
        if warm is not None:
            warm()
    except Exception:  # the trial itself will fail, with the reason
        log.debug("warming method %s failed", method, exc_info=True)


@functools.cache
def _warm_compiled() -> None:
    """Load the robot model's and the A*'s compiled loops in this worker; a failure leaves
    each trial to load them itself."""
    try:
        from impact.planning.compiled import warm as warm_search
        from impact.robot.compiled import warm

        warm()
        warm_search()
    except Exception:
        log.debug("loading the compiled loops failed", exc_info=True)


def _warm(scene: str) -> None:
    """Warm this worker's mesh cache for `scene` once (a scene that does not load is left
    to the trial, which records why), and the compiled loops once per worker."""
    _warm_compiled()
    if scene in _WARMED_SCENES:
        return
    _WARMED_SCENES.add(scene)
    try:
        from impact.robot.kinematics import warm_reach
        from impact.scene.loader import load_scene
        from impact.sim.world import warm_mesh_cache

        warm_mesh_cache(load_scene(scene))
        warm_reach()  # the arm's reach at the planners' heights (`MotionConfig.arm_reach`)
    except Exception:  # the trial itself will fail, with the reason
        log.debug("warming the mesh cache for %s failed", scene, exc_info=True)


def _init_worker(parent: int) -> None:
    """Set up a pool worker: quiet, deaf to Ctrl-C, and gone when the bench process dies.

    Standard output goes to /dev/null (PyBullet prints there); only errors are logged.
    Ctrl-C reaches the whole process group, but only the parent decides what it means (a
    worker killed by it would look like a crash). A worker whose parent was killed (even
    with SIGKILL) would otherwise wait forever for work: it exits within a second. `parent`
    is the bench's pid, passed in: one killed while this worker started is gone already,
    and os.getppid() would name the process that adopted the worker instead.
    """
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)
    logging.basicConfig(level=logging.ERROR, format="worker %(name)s: %(message)s")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


# What OpenBLAS, OpenMP and MKL read, once, when numpy or scipy loads them in a process.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def share_threads(workers: int, cores: int | None = None) -> int:
    """Give each of `workers` processes about cores / workers threads of the numerical
    libraries: set each of THREAD_VARIABLES that is not already set (a user's own setting
    is kept) in this process's environment, which the spawned workers and their trials
    inherit. Without it every worker's OpenBLAS starts a thread per core, and two workers
    on two cores spin four threads on two cores. Returns the threads per worker."""
    threads = max(1, (cores or os.cpu_count() or 1) // max(1, workers))
    for name in THREAD_VARIABLES:
        os.environ.setdefault(name, str(threads))
    return threads


class LocalExecutor:
    """A pool of worker processes on this machine (spawn context, non-daemonic workers).

    Each worker forks a child per trial (`run_in_worker`), so a trial that crashes or hangs
    takes down only that child. At most `workers` trials are in flight, so when a worker
    itself dies (the OOM killer, a signal from outside) the trials it may have taken down
    are known: they are run again one at a time, and the one that kills its worker alone is
    recorded as an error. Workers are ordinary (non-daemonic) processes, since they fork.
    """

    name = "local"

    def __init__(
        self,
        workers: int | None = None,
        trial_fn: TrialFn | None = None,
        time_limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S,
    ):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._trial_fn = trial_fn
        self.time_limit_s = check_time_limit(time_limit_s)
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self) -> ProcessPoolExecutor:
        self.close()
        share_threads(self.workers)
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=mp.get_context("spawn"),
            initializer=_init_worker,
            initargs=(os.getpid(),),
        )
        return self._pool

    def close(self, abort: bool = False) -> None:
        """Stop the workers; `abort` ends trials still running instead of waiting for them."""
        if self._pool is None:
            return
        pool, self._pool = self._pool, None
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=not abort, cancel_futures=True)
        if abort:
            for proc in processes:
                with suppress(Exception):
                    proc.terminate()
            for proc in processes:
                with suppress(Exception):
                    proc.join(timeout=5)

    def run(self, requests: Iterable[TrialRequest]) -> Iterator[Finished]:
        queue = iter(requests)
        pool = self._pool or self._new_pool()
        in_flight: dict[Future[TrialResult], TrialRequest] = {}
        suspects: list[TrialRequest] = []
        while True:
            while len(in_flight) < self.workers and (request := next(queue, None)) is not None:
                in_flight[self._submit(pool, request)] = request
            if not in_flight:
                return
            done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
            for future in done:
                request = in_flight.pop(future)
                try:
                    yield request, future.result()
                except BrokenProcessPool:
                    suspects.append(request)
                except Exception as exc:
                    yield request, error_result(request, _one_line(exc))
            if suspects:
                # Every in-flight trial fails with the pool; find the one that killed it.
                suspects += in_flight.values()
                in_flight.clear()
                yield from self._isolate(suspects)
                suspects = []
                pool = self._pool or self._new_pool()

    def _submit(self, pool: ProcessPoolExecutor, request: TrialRequest) -> Future[TrialResult]:
        return pool.submit(run_in_worker, request, self._trial_fn, self.time_limit_s)

    def _isolate(self, suspects: list[TrialRequest]) -> Iterator[Finished]:
        log.warning("a worker process died; running %d trial(s) one at a time", len(suspects))
        for request in suspects:
            pool = self._new_pool()
            try:
                result = self._submit(pool, request).result()
            except BrokenProcessPool:
                self.close()
                result = error_result(
                    request, "the worker process died (a crash in PyBullet, OMPL or memory)"
                )
            except Exception as exc:
                result = error_result(request, _one_line(exc))
            yield request, result


class RayExecutor:
    """Trials as Ray tasks: `ray.init(address)` joins a cluster, or None starts a local one.

    On a cluster every node needs impact installed (`pip install impact[cluster]`) and the
    scene and cost files at the same paths; bundled scene names need nothing else.
    """

    name = "ray"

    def __init__(
        self,
        address: str | None = None,
        workers: int | None = None,
        trial_fn: TrialFn | None = None,
        time_limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S,
    ):
        self.time_limit_s = check_time_limit(time_limit_s)
        try:
            import ray
        except ImportError as exc:
            raise InputError(
                "--executor ray needs Ray: pip install 'impact[cluster]' (or 'ray[default]')"
            ) from exc
        self._ray = ray
        self._trial_fn = trial_fn
        self._pending: list = []
        self._started = False
        if not ray.is_initialized():
            kwargs: dict[str, object] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "logging_level": logging.WARNING,
            }
            if address is None and workers:
                kwargs["num_cpus"] = workers
            if address is not None:
                check_reachable(address)
            try:
                ray.init(address=address, **kwargs)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                raise InputError(f"--address {address}: cannot reach Ray ({exc})") from exc
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote = ray.remote(num_cpus=1, max_retries=1)(run_in_worker)

    def close(self, abort: bool = False) -> None:
        """Cancel unfinished tasks when aborting; stop the local instance this started."""
        if abort:
            for ref in self._pending:
                with suppress(Exception):
                    self._ray.cancel(ref, force=True)
        self._pending = []
        if self._started:
            self._ray.shutdown()
            self._started = False

    def run(self, requests: Iterable[TrialRequest]) -> Iterator[Finished]:
        ray = self._ray
        refs = {self._remote.remote(r, self._trial_fn, self.time_limit_s): r for r in requests}
        self._pending = list(refs)
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                request = refs.pop(ref)
                try:
                    yield request, ray.get(ref)
                except Exception as exc:  # a task error, or its worker died twice
                    cause = getattr(exc, "cause", None) or exc
                    yield request, error_result(request, _one_line(cause))


def check_reachable(address: str) -> None:
    """InputError unless `HOST:PORT` (or `ray://HOST:PORT`) takes a TCP connection within
    REACH_TIMEOUT_S; other address forms (`auto`) are left to Ray."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        return
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=REACH_TIMEOUT_S).close()
    except OSError as exc:
        raise InputError(
            f"--address {address}: cannot reach Ray ({exc}); is `ray start --head` running there?"
        ) from exc


def make_executor(
    name: str,
    workers: int | None = None,
    address: str | None = None,
    trial_fn: TrialFn | None = None,
    time_limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S,
) -> TrialExecutor:
    """The executor `--executor NAME` names (InputError for an unknown one); every trial
    runs under `time_limit_s` wall-clock seconds."""
    if name == "local":
        if address is not None:
            raise InputError("--address is for --executor ray")
        return LocalExecutor(workers, trial_fn, time_limit_s)
    if name == "ray":
        return RayExecutor(address, workers, trial_fn, time_limit_s)
    raise InputError(f"--executor {name!r}: expected one of {', '.join(EXECUTORS)}")


def shutdown_quietly(executor: TrialExecutor, abort: bool = False) -> None:
    with suppress(Exception):
        executor.close(abort)
