"""One trial in a forked child process under a wall-clock limit (`--trial-time-limit`).

A trial can hang where Python cannot interrupt it: PyBullet's inverse kinematics looped
forever on a NaN start, inside C code that holds the GIL, so neither a signal handler nor a
timer thread ever runs again. So the limit is enforced by a process, not by an exception:
`run_trial_limited` forks a child that runs the trial and sends its TrialResult back on a
pipe; the caller waits on the pipe for at most `limit_s` seconds of wall-clock time, then
kills the child with SIGKILL and returns a `time_limit` result (`time_limit_result`). A
child that dies before sending (a segfault in PyBullet or OMPL, the OOM killer) becomes an
error result; one that raises sends back an error result. The caller, a bench worker or the
`impact plan` process, is never the one that hangs or crashes.

The child ignores Ctrl-C (its parent decides what Ctrl-C means and kills it) and, on Linux,
asks the kernel for SIGKILL when its parent dies (`prctl(PR_SET_PDEATHSIG)`), so a bench
killed with SIGKILL leaves no hung trial behind even when that trial never runs Python
again. Fork (not spawn) costs milliseconds and needs nothing picklable but the result; the
modules the caller imported are already loaded in the child.

Failure injection (documented, explicit, read only here): the environment variable
IMPACT_BENCH_FAIL holds comma-separated `scene:method:seed` triples; a matching trial raises
`InjectedFailureError` instead of running; with a fourth field `:crash` its process exits
abruptly (as a segfault in PyBullet or OMPL would), with `:hang` it blocks forever in C code
holding the GIL and deaf to SIGINT and SIGTERM (as PyBullet's IK did). It is for testing the
bench's failure handling; nothing sets it by default.

A trial function that writes files (videos, figures: `eval/artifacts.PictureTrial`) writes
them under partial names and renames them when complete; when the child is killed or dies
before answering, `run_trial_limited` calls the function's `abandoned(request)`, which
removes what the child left, so the final paths only ever hold complete files.
"""

from __future__ import annotations

import ctypes
import functools
import math
import multiprocessing as mp
import os
import signal
import time
from collections.abc import Callable
from contextlib import suppress
from pathlib import Path

from impact.errors import InputError
from impact.eval.result import TrialRequest, TrialResult, error_result, time_limit_result
from impact.processes import die_with_parent

MAX_TRIAL_TIME_LIMIT_S = 7 * 24 * 3600.0
DEFAULT_TRIAL_TIME_LIMIT_S = 600.0  # wall-clock seconds; bundled-scene trials take 2-20 s here
EXIT_GRACE_S = 5.0  # how long a child that sent its result may take to exit before a SIGKILL
FAIL_ENV = "IMPACT_BENCH_FAIL"
TrialFn = Callable[[TrialRequest], TrialResult]


class InjectedFailureError(RuntimeError):
    """Raised in place of a trial named by IMPACT_BENCH_FAIL."""


def check_time_limit(limit_s: float, flag: str = "--trial-time-limit") -> float:
    """`limit_s` when it is a number of seconds in (0, MAX_TRIAL_TIME_LIMIT_S]; else an
    InputError naming `flag` (the pipe's poll cannot wait longer than ~24 days)."""
    if not (math.isfinite(limit_s) and 0 < limit_s <= MAX_TRIAL_TIME_LIMIT_S):
        raise InputError(
            f"{flag} must be a positive number of seconds, at most {MAX_TRIAL_TIME_LIMIT_S:g} "
            f"(a week), got {limit_s:g}"
        )
    return float(limit_s)


def one_line(exc: BaseException) -> str:
    """`Type: message`, the form error rows record (error_result keeps the first line)."""
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def injected_action(request: TrialRequest) -> str | None:
    """'raise', 'crash' or 'hang' when IMPACT_BENCH_FAIL names this trial."""
    for item in os.environ.get(FAIL_ENV, "").split(","):
        parts = item.strip().split(":")
        if len(parts) not in (3, 4):
            continue
        scene, method, seed = parts[:3]
        if (
            scene in (request.scene, Path(request.scene).stem)
            and method == request.method
            and seed == str(request.seed)
        ):
            return parts[3] if len(parts) == 4 else "raise"
    return None


def _hang_in_c() -> None:
    """Block forever the way a C extension stuck in a loop does: GIL held, signals ignored."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    try:
        pause = ctypes.PyDLL(None).pause  # PyDLL: the call keeps the GIL
    except (OSError, AttributeError):  # no libc pause(): a Python-level hang
        pause = functools.partial(time.sleep, 3600)
    while True:
        pause()


def _run_injected(request: TrialRequest, trial_fn: TrialFn) -> TrialResult:
    action = injected_action(request)
    if action == "crash":
        os._exit(70)
    if action == "hang":
        _hang_in_c()
    if action is not None:
        raise InjectedFailureError(
            f"{FAIL_ENV} asked trial {request.scene}:{request.method}:{request.seed} to fail"
        )
    return trial_fn(request)


def _child(conn, request: TrialRequest, trial_fn: TrialFn, parent: int) -> None:
    """The forked child: run the trial, send back its result (or an error result)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)
    try:
        result = _run_injected(request, trial_fn)
    except BaseException as exc:  # the child's only job is to report it, even SystemExit
        result = error_result(request, one_line(exc))
    try:
        conn.send(result)
    except Exception as exc:  # e.g. a result that does not pickle
        conn.send(error_result(request, f"the trial's result could not be sent: {one_line(exc)}"))
    conn.close()


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        with suppress(ValueError):
            how = f"killed by {signal.Signals(-exitcode).name}"
            return f"the worker process died ({how}; a crash in PyBullet, OMPL or memory)"
    how = "no exit code" if exitcode is None else f"exit code {exitcode}"
    return f"the worker process died ({how}; a crash in PyBullet, OMPL or memory)"


def _end(proc, grace_s: float) -> None:
    proc.join(timeout=grace_s)
    if proc.is_alive():
        proc.kill()
        proc.join()
    proc.close()


def run_trial_limited(
    request: TrialRequest,
    limit_s: float = DEFAULT_TRIAL_TIME_LIMIT_S,
    trial_fn: TrialFn | None = None,
) -> TrialResult:
    """Run one trial (default `trial_fn`: impact's run_trial) in a forked child; at most
    `limit_s` wall-clock seconds, then the child is killed and the result says time_limit.

    Never raises for the trial's sake: a raise, a crash and the limit each come back as a
    result. Ctrl-C (KeyboardInterrupt here) kills the child and propagates.
    """
    limit_s = check_time_limit(limit_s)
    if trial_fn is None:
        from impact.eval.trial import run_trial  # imported before the fork: children share it

        trial_fn = run_trial
    ctx = mp.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    # Not daemonic: the sampling planners fork a child of their own for each OMPL solve.
    proc = ctx.Process(
        target=_child, args=(send, request, trial_fn, os.getpid()), name="impact-trial"
    )
    proc.start()
    send.close()
    grace_s = EXIT_GRACE_S
    answered = False
    try:
        if not receive.poll(limit_s):
            grace_s = 0.0
            return time_limit_result(request, limit_s)
        try:
            result = receive.recv()
            answered = True
            return result
        except EOFError:  # the child died without a word
            proc.join(timeout=EXIT_GRACE_S)
            return error_result(request, _death(proc.exitcode))
    except BaseException:
        grace_s = 0.0
        raise
    finally:
        receive.close()
        _end(proc, grace_s)
        if not answered and (abandoned := getattr(trial_fn, "abandoned", None)) is not None:
            abandoned(request)  # after the child is gone: it can write nothing more
