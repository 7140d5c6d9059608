"""Retries with exponential backoff and jitter for transient HTTP failures (tenacity).

Rate limits (429), server errors (5xx) and connection errors are retried; a Retry-After
(or retry-after-ms) header is honoured up to `CostConfig.max_retry_after_s`. Everything else
is raised at once. Each attempt has its own total deadline of `timeout_s` (`deadline.py`), so
a call takes at most max_attempts * timeout_s plus the waits; a timeout is retried only with
`retry_timeouts`. The log names the attempt that failed and says a retry follows only when
one does: "HTTP 500 on attempt 2 of 5; retrying in 2.31 s".
"""

from __future__ import annotations

import email.utils
import logging
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from tenacity import RetryCallState, Retrying, retry_if_exception, stop_after_attempt

from impact.semantics.config import CostConfig

logger = logging.getLogger(__name__)
T = TypeVar("T")


@dataclass(frozen=True)
class Transient:
    """A failure worth retrying: what happened, and the server's Retry-After (seconds)."""

    what: str
    retry_after_s: float | None = None


def retry_after_seconds(headers: Mapping[str, str] | None) -> float | None:
    """Seconds from `retry-after-ms`, or `retry-after` (delta seconds or HTTP date)."""
    if not headers:
        return None
    lower = {k.lower(): v for k, v in headers.items()}
    if "retry-after-ms" in lower:
        try:
            return max(0.0, float(lower["retry-after-ms"]) / 1000.0)
        except ValueError:
            pass
    value = lower.get("retry-after")
    if value is None:
        return None
    try:
        seconds = float(value)
        return max(0.0, seconds) if math.isfinite(seconds) else None
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


def backoff_wait_s(attempt: int, config: CostConfig, rng: np.random.Generator) -> float:
    """Wait before retry `attempt` (1 = the first retry): initial * 2^(attempt-1), capped,
    plus uniform jitter in [0, backoff_jitter_s]."""
    base = min(config.backoff_max_s, config.backoff_initial_s * 2.0 ** (attempt - 1))
    return base + float(rng.uniform(0.0, config.backoff_jitter_s))


class CallFailedError(Exception):
    """The call's last error after `attempts` tries; `transient` when it was a retryable kind."""

    def __init__(self, cause: BaseException, attempts: int, transient: Transient | None):
        super().__init__(str(cause))
        self.cause = cause
        self.attempts = attempts
        self.transient = transient


def call_with_retries(
    call: Callable[[], T],
    classify: Callable[[BaseException], Transient | None],
    config: CostConfig,
    label: str,
    rng: np.random.Generator | None = None,
    sleep: Callable[[float], None] = time.sleep,
) -> tuple[T, int]:
    """Run `call` until it succeeds, a non-transient error occurs, or attempts run out.

    Returns the value and the number of attempts made; raises `CallFailedError` (carrying the
    last error and the attempt count) otherwise. `rng` draws the jitter (a fixed-seed
    default keeps runs reproducible); `sleep` is injectable for tests.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    attempts = 0

    def counted() -> T:
        nonlocal attempts
        attempts += 1
        return call()

    def wait(state: RetryCallState) -> float:
        # tenacity asks for the wait before it checks `stop`: log only in `announce`, which
        # runs when a retry really follows
        exc = state.outcome.exception() if state.outcome else None
        transient = classify(exc) if exc is not None else None
        if transient is not None and transient.retry_after_s is not None:
            return min(transient.retry_after_s, config.max_retry_after_s)
        return backoff_wait_s(state.attempt_number, config, rng)

    def announce(state: RetryCallState) -> None:
        exc = state.outcome.exception() if state.outcome else None
        transient = classify(exc) if exc is not None else None
        seconds = state.next_action.sleep if state.next_action else 0.0
        logger.warning(
            "%s: %s on attempt %d of %d; retrying in %.2f s",
            label,
            transient.what if transient else "error",
            state.attempt_number,
            config.max_attempts,
            seconds,
        )

    retrying = Retrying(
        stop=stop_after_attempt(config.max_attempts),
        wait=wait,
        retry=retry_if_exception(lambda e: classify(e) is not None),
        before_sleep=announce,
        sleep=sleep,
        reraise=True,
    )
    try:
        value = retrying(counted)
    except Exception as exc:
        raise CallFailedError(exc, attempts, classify(exc)) from exc
    return value, attempts
