"""One total deadline for an HTTP request: connect, send and every read share `timeout_s`.

The SDKs' timeout bounds each socket operation, so a server that trickles a byte a second
could hold a 3 s request for minutes. Here the network backend of the SDK's HTTP client is
wrapped: while `request_deadline(s)` is active (one attempt of `ChatProvider._ask`), each
connect, TLS handshake, write and read waits at most the time left, and raises the library's
own timeout error (httpx maps it to `httpx.ReadTimeout`, the SDKs to their timeout error) once
none is left. Outside the context the client behaves as before. Name resolution (the OS
resolver) is the one step not bounded.
"""

from __future__ import annotations

import importlib
import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from types import ModuleType
from typing import Any

logger = logging.getLogger(__name__)

_DEADLINE: ContextVar[float | None] = ContextVar("impact_http_deadline", default=None)
_WRITE_CHUNK = 16 * 1024  # bytes per bounded send, so a slow reader cannot stretch one write


@contextmanager
def request_deadline(seconds: float) -> Iterator[None]:
    """Every network operation inside the block ends within `seconds` of entering it."""
    token = _DEADLINE.set(time.monotonic() + seconds)
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def time_left(timeout: float | None, expired: type[Exception]) -> float | None:
    """`timeout` shortened to the time left before the deadline (unchanged outside one);
    raises `expired` when the deadline has passed."""
    deadline = _DEADLINE.get()
    if deadline is None:
        return timeout
    left = deadline - time.monotonic()
    if left <= 0:
        raise expired("the request's total deadline (timeout_s) has passed")
    return left if timeout is None else min(timeout, left)


class _DeadlineStream:
    """A network stream whose every operation waits at most the time left."""

    def __init__(self, stream: Any, core: ModuleType) -> None:
        self._stream = stream
        self._core = core

    def read(self, max_bytes: int, timeout: float | None = None) -> bytes:
        return self._stream.read(max_bytes, time_left(timeout, self._core.ReadTimeout))

    def write(self, buffer: bytes, timeout: float | None = None) -> None:
        view = memoryview(buffer)
        while view:
            chunk, view = view[:_WRITE_CHUNK], view[_WRITE_CHUNK:]
            self._stream.write(bytes(chunk), time_left(timeout, self._core.WriteTimeout))

    def close(self) -> None:
        self._stream.close()

    def start_tls(self, ssl_context, server_hostname=None, timeout=None) -> _DeadlineStream:
        timeout = time_left(timeout, self._core.ConnectTimeout)
        return _DeadlineStream(
            self._stream.start_tls(ssl_context, server_hostname, timeout), self._core
        )

    def get_extra_info(self, info: str) -> Any:
        return self._stream.get_extra_info(info)


class _DeadlineBackend:
    """A network backend (httpcore's interface) whose connections obey the deadline."""

    def __init__(self, inner: Any, core: ModuleType) -> None:
        self._inner = inner
        self._core = core

    def connect_tcp(self, host, port, timeout=None, local_address=None, socket_options=None):
        timeout = time_left(timeout, self._core.ConnectTimeout)
        stream = self._inner.connect_tcp(host, port, timeout, local_address, socket_options)
        return _DeadlineStream(stream, self._core)

    def connect_unix_socket(self, path, timeout=None, socket_options=None):
        timeout = time_left(timeout, self._core.ConnectTimeout)
        stream = self._inner.connect_unix_socket(path, timeout, socket_options)
        return _DeadlineStream(stream, self._core)

    def sleep(self, seconds: float) -> None:
        self._inner.sleep(seconds)


def obey_deadlines(client: Any) -> bool:
    """Wrap the network backend of every connection pool of an httpx (or httpx2) `Client`
    (its own transport and the proxy mounts from the environment); True when all were wrapped.

    Reaches into the client's private attributes (`_transport`, `_mounts`, `_pool`,
    `_network_backend`: httpx offers no total timeout); a layout this does not know is
    reported once and left alone, the per-read timeout still applying.
    """
    transports = [getattr(client, "_transport", None), *getattr(client, "_mounts", {}).values()]
    wrapped_all = True
    for transport in transports:
        if transport is None:  # a mount that says "no proxy"
            continue
        pool = getattr(transport, "_pool", None)
        if pool is None or not hasattr(pool, "_network_backend"):
            wrapped_all = False
            continue
        if isinstance(pool._network_backend, _DeadlineBackend):
            continue
        core = importlib.import_module(type(pool).__module__.split(".")[0])
        pool._network_backend = _DeadlineBackend(pool._network_backend, core)
    if not wrapped_all:
        logger.warning(
            "cannot enforce the total request deadline with this httpx version; "
            "timeout_s bounds each read only"
        )
    return wrapped_all
