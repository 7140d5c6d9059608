"""A real HTTP server on 127.0.0.1 that speaks the OpenAI chat-completions, Anthropic
messages and Ollama chat protocols, answering from a script the test writes; test data."""

from __future__ import annotations

import io
import json
import re
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
from PIL import Image

FAKE_OPENAI_KEY = "sk-test-FAKE-openai-4f9a2c1e7b"
FAKE_ANTHROPIC_KEY = "sk-ant-test-FAKE-anthropic-91d3e0"
_OBJECT_LINE = re.compile(r"^\((\d+)\) ", re.MULTILINE)


@dataclass
class Reply:
    """One scripted reply: the model's text (or a function of the request's prompt), or an
    HTTP error status with headers; `delay_s` before answering.

    echo: append the request's credentials (Authorization, x-api-key) to the model's text and
    send them back in an `x-echo` header, as a careless proxy or test server might.
    body: send these bytes as the whole body (with `content_type`) instead of the protocol's
    JSON. trickle_s: write the body one byte at a time, this long between bytes (the status
    line and headers too with `trickle_headers`).
    """

    text: str | Callable[[str], str] = ""
    status: int = 200
    headers: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0
    error: str = "scripted error"
    echo: bool = False
    body: bytes | None = None
    content_type: str = "application/json"
    trickle_s: float = 0.0
    trickle_headers: bool = False


@dataclass
class Received:
    path: str
    headers: dict[str, str]
    body: dict


def answer_every_object(cost: Callable[[int], int] = lambda n: n % 11) -> Callable[[str], str]:
    """A reply function rating every `(n) label` line of the prompt."""

    def reply(prompt: str) -> str:
        numbers = [int(n) for n in _OBJECT_LINE.findall(prompt)]
        return json.dumps({str(n): cost(n) for n in numbers})

    return reply


def _first_prompt(path: str, body: dict) -> str:
    first = body["messages"][0]
    content = first["content"]
    if isinstance(content, str):
        return content
    return next(part["text"] for part in content if part.get("type") == "text")


def _credentials(headers: dict[str, str]) -> str:
    return headers.get("authorization", "") or headers.get("x-api-key", "")


class FakeVLMServer:
    def __init__(self) -> None:
        self.script: deque[Reply] = deque()
        self.received: list[Received] = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args) -> None:  # keep test output clean
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("content-length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                headers = {k.lower(): v for k, v in self.headers.items()}
                server.received.append(Received(self.path, headers, body))
                reply = server.script.popleft() if server.script else Reply(status=599)
                if reply.delay_s:
                    time.sleep(reply.delay_s)
                status, payload = server.render(self.path, body, reply, headers)
                data = json.dumps(payload).encode() if reply.body is None else reply.body
                extra = {"content-type": reply.content_type, "content-length": str(len(data))}
                extra.update(reply.headers)
                if reply.echo:
                    extra["x-echo"] = _credentials(headers)
                head = f"HTTP/1.1 {status} Scripted\r\n" + "".join(
                    f"{k}: {v}\r\n" for k, v in extra.items()
                )
                head = (head + "\r\n").encode()
                slow = (head if reply.trickle_headers else b"") + data
                try:
                    if not reply.trickle_headers:
                        self.wfile.write(head)
                    if not reply.trickle_s:
                        self.wfile.write(data)
                        return
                    self.wfile.flush()
                    for byte in slow:
                        self.wfile.write(bytes([byte]))
                        self.wfile.flush()
                        time.sleep(reply.trickle_s)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout test)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(
            target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self.thread.start()

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}"

    def push(self, *replies: Reply) -> None:
        self.script.extend(replies)

    def render(self, path: str, body: dict, reply: Reply, headers: dict) -> tuple[int, dict]:
        if reply.status != 200:
            # echo the credentials back, as a careless proxy might: they must be redacted
            echo = _credentials(headers)
            message = f"{reply.error} (credentials seen: {echo})"
            if path.startswith("/v1/messages"):
                return reply.status, {
                    "type": "error",
                    "error": {"type": "api_error", "message": message},
                }
            if path.startswith("/api/"):
                return reply.status, {"error": message}
            return reply.status, {"error": {"message": message, "type": "error", "code": None}}
        text = reply.text(_first_prompt(path, body)) if callable(reply.text) else reply.text
        if reply.echo:
            text = f"{text} (credentials seen: {_credentials(headers)})"
        if path.startswith("/v1/messages"):
            return 200, {
                "id": "msg_test",
                "type": "message",
                "role": "assistant",
                "model": body.get("model", ""),
                "content": [{"type": "text", "text": text}],
                "stop_reason": "end_turn",
                "stop_sequence": None,
                "usage": {"input_tokens": 120, "output_tokens": 15},
            }
        if path.startswith("/api/chat"):
            return 200, {
                "model": body.get("model", ""),
                "created_at": "2025-01-01T00:00:00Z",
                "message": {"role": "assistant", "content": text},
                "done": True,
                "done_reason": "stop",
                "prompt_eval_count": 110,
                "eval_count": 12,
            }
        return 200, {
            "id": "chatcmpl-test",
            "object": "chat.completion",
            "created": 1700000000,
            "model": body.get("model", ""),
            "choices": [
                {
                    "index": 0,
                    "message": {"role": "assistant", "content": text},
                    "finish_reason": "stop",
                }
            ],
            "usage": {"prompt_tokens": 100, "completion_tokens": 10, "total_tokens": 110},
        }

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def png_bytes(h: int = 8, w: int = 12) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.full((h, w, 3), 200, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()
