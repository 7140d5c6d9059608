"""The study server's ASGI middleware: a request body size limit, and the headers every
response carries (the same-origin Content-Security-Policy: no CDN, no other host)."""

from __future__ import annotations

from starlette.responses import HTMLResponse, JSONResponse

from impact.study import pages

SECURITY_HEADERS = [
    (
        b"content-security-policy",
        b"default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
        b"media-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'",
    ),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),  # the admin token may be in a URL
]


class BodyLimit:
    """ASGI middleware: read each request body whole, at most `limit` bytes, before the app
    sees the request; a larger one gets 413 (an HTML page when the client accepts
    text/html, JSON otherwise) and never reaches a handler."""

    def __init__(self, app, limit: int):
        self.app = app
        self.limit = limit

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = dict(scope["headers"]).get(b"content-length")
        if declared is not None and (not declared.isdigit() or int(declared) > self.limit):
            await self._refuse(scope, send, declared.isdigit())
            return
        chunks, size = [], 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.limit:
                await self._refuse(scope, send, True)
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body, replayed = b"".join(chunks), False

        async def replay():
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)

    async def _refuse(self, scope, send, too_large: bool) -> None:
        status, message = (
            (413, f"request body over {self.limit} bytes")
            if too_large
            else (400, "Content-Length is not a number")
        )
        accept = dict(scope["headers"]).get(b"accept", b"")
        if b"text/html" in accept:  # a browser gets a page, as for the app's other errors
            response = HTMLResponse(pages.error_page(status, message), status_code=status)
        else:
            response = JSONResponse({"detail": message}, status_code=status)
        response.headers["connection"] = "close"
        await response(scope, _no_body, send)


async def _no_body():
    return {"type": "http.disconnect"}


class SecurityHeaders:
    """ASGI middleware: every response gets the Content-Security-Policy (this server only:
    no CDN, no other origin) and no-sniff / no-referrer headers."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message) -> None:
            if message["type"] == "http.response.start":
                message = {**message, "headers": [*message.get("headers", []), *SECURITY_HEADERS]}
            await send(message)

        await self.app(scope, receive, send_with_headers)
