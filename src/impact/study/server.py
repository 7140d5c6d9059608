"""Running the study app with uvicorn: on a socket bound first (a taken port is one line,
exit 2, and port 0 picks a free one), in the foreground or in a thread (tests, benchmark)."""

from __future__ import annotations

import contextlib
import socket
import threading
import time
from types import TracebackType

import uvicorn

from impact.errors import InputError

START_TIMEOUT_S = 10.0


def bind(host: str, port: int) -> socket.socket:
    """A TCP socket bound to (host, port); InputError naming them when that fails."""
    if not 0 <= port <= 65535:
        raise InputError(f"--port {port}: must be 0-65535")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as exc:
        raise InputError(f"--host {host}: cannot be resolved ({exc.strerror})") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as exc:
        sock.close()
        raise InputError(f"--host {host} --port {port}: cannot listen ({exc.strerror})") from None
    sock.set_inheritable(True)
    return sock


def uvicorn_server(app, **config) -> uvicorn.Server:
    """A uvicorn server for `app`: warnings only, no access log (an admin token given in a
    query string would be logged), no lifespan events (the app has none)."""
    options = {"log_level": "warning", "access_log": False, "lifespan": "off"} | config
    return uvicorn.Server(uvicorn.Config(app, **options))


def serve_forever(app, sock: socket.socket) -> None:
    """Serve `app` on `sock` in this thread until Ctrl-C (or SIGTERM), which is the way to
    stop it: uvicorn finishes the requests in flight, then this returns."""
    with contextlib.suppress(KeyboardInterrupt):  # uvicorn raises it again after shutdown
        uvicorn_server(app).run(sockets=[sock])


class ServerThread:
    """`app` served on 127.0.0.1 (a free port unless given) in a background thread; use as
    a context manager, which stops the server and waits for the thread."""

    def __init__(self, app, host: str = "127.0.0.1", port: int = 0):
        self._sock = bind(host, port)
        self.host, self.port = self._sock.getsockname()[:2]
        self._server = uvicorn_server(app)
        self._thread = threading.Thread(
            target=self._server.run, kwargs={"sockets": [self._sock]}, daemon=True
        )

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def __enter__(self) -> ServerThread:
        self._thread.start()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"the study server did not start on {self.url}")
            time.sleep(0.01)
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def stop(self) -> None:
        self._server.should_exit = True
        if self._thread.is_alive():
            self._thread.join(timeout=10.0)
        self._sock.close()
