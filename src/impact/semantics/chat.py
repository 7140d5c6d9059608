"""What every vision-language provider shares: ask, validate, one repair request, errors.

A provider subclass only sends a conversation through its SDK (`_send`) and says which of its
SDK's exceptions are transient (`_classify`), timeouts (`_is_timeout`) or carry an HTTP status
(`_status`). Retries, validation, the repair turn and error messages live here.

Each HTTP attempt runs under one total deadline of `timeout_s` (connect, send and every read;
`deadline.py`); retries get a fresh one. Everything a server sent is redacted (`redact`: the
API key and any quoted credential) before it is kept in an answer, logged or raised.
"""

from __future__ import annotations

import importlib
import json
import logging
import os
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from types import ModuleType
from typing import ClassVar, Literal

import numpy as np
from pydantic import ValidationError

from impact.errors import too_long_integer
from impact.semantics.config import CostConfig
from impact.semantics.deadline import request_deadline
from impact.semantics.errors import (
    AnswerError,
    CostError,
    CostInputError,
    ProtocolError,
    redact,
)
from impact.semantics.model import CostAnswer, CostRequest
from impact.semantics.parse import parse_costs
from impact.semantics.prompt import repair_message
from impact.semantics.redaction import redact_sdk_logs
from impact.semantics.retry import (
    CallFailedError,
    Transient,
    call_with_retries,
    retry_after_seconds,
)

logger = logging.getLogger(__name__)

INSTALL_HINT = "pip install 'impact[vlm]'"


def import_sdk(module: str, provider: str) -> ModuleType:
    """The provider's SDK module, or one clear line saying what to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise CostInputError(
            f"--costs {provider}: the '{module}' package is not installed; {INSTALL_HINT}"
        ) from None


def read_api_key(variable: str, provider: str) -> str:
    """The API key from the environment (the only place keys come from)."""
    key = os.environ.get(variable, "").strip()
    if not key:
        raise CostInputError(
            f"--costs {provider}: no API key: set the environment variable {variable} "
            "(any non-empty value for a local server that needs none)"
        )
    return key


def keyed_sdk(kind: str, model: str, config: CostConfig, default_key_env: str):
    """(SDK module, API key, the key's variable) for a provider whose SDK needs a key."""
    provider = f"{kind}:{model}"
    sdk = import_sdk(kind, provider)
    key_env = config.api_key_env or default_key_env
    return sdk, read_api_key(key_env, provider), key_env


@dataclass(frozen=True)
class Turn:
    """One message of the conversation; `image` marks the turn that carries the picture."""

    role: Literal["user", "assistant"]
    text: str
    image: bool = False


@dataclass(frozen=True)
class Reply:
    """A model's text and its token counts (0 when the server does not report them)."""

    text: str
    input_tokens: int = 0
    output_tokens: int = 0


def shown(value: object, limit: int = 80) -> str:
    """What a server sent instead of the protocol, shortened for an error message."""
    if isinstance(value, str | bytes):
        text = value if isinstance(value, str) else value.decode("utf-8", "replace")
        text = " ".join(text.split())
        text = text if len(text) <= limit else text[:limit] + "..."
        return f"a text body {text!r}"
    return f"a {type(value).__name__} without the expected fields"


def token_count(usage: object, field: str) -> int:
    """A token count of a reply's `usage`, 0 when the server does not report one."""
    value = getattr(usage, field, 0)
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else 0


class ChatProvider(ABC):
    """A VLM behind an SDK; `name` is `kind:model`; `protocol` is the API it speaks, named in
    the error when a server answers something else."""

    kind: ClassVar[str]
    protocol: ClassVar[str]

    def __init__(
        self,
        model: str,
        config: CostConfig,
        secrets: tuple[str, ...] = (),
        rng: np.random.Generator | None = None,
    ) -> None:
        self.model = model
        self.config = config
        self._secrets = secrets
        self._rng = rng if rng is not None else np.random.default_rng(0)  # retry jitter only
        self._key_env: str | None = None

    @property
    def name(self) -> str:
        return f"{self.kind}:{self.model}"

    def _redact(self, text: str) -> str:
        return redact(text, self._secrets)

    # -- the SDK-specific part ------------------------------------------------------------
    @abstractmethod
    def _send(self, turns: list[Turn], request: CostRequest) -> Reply:
        """One HTTP request through the SDK (no retries: the SDK's own are switched off)."""

    @abstractmethod
    def _is_timeout(self, exc: BaseException) -> bool: ...

    @abstractmethod
    def _is_connection_error(self, exc: BaseException) -> bool: ...

    @abstractmethod
    def _status(self, exc: BaseException) -> tuple[int, dict[str, str]] | None:
        """HTTP status and response headers of an SDK error that has them."""

    # -- shared ---------------------------------------------------------------------------
    def _classify(self, exc: BaseException) -> Transient | None:
        if self._is_timeout(exc):
            what = f"no answer within {self.config.timeout_s:g} s"
            return Transient(what) if self.config.retry_timeouts else None
        status = self._status(exc)
        if status is not None:
            code, headers = status
            if code == 429:
                return Transient("HTTP 429 (rate limited)", retry_after_seconds(headers))
            if code >= 500:
                return Transient(f"HTTP {code} (server error)", retry_after_seconds(headers))
            return None
        if self._is_connection_error(exc):
            return Transient("connection error")
        return None

    def _failure(self, failed: CallFailedError) -> Exception:
        """The error to raise for a call that did not succeed."""
        exc, n = failed.cause, failed.attempts
        tries = f"{n} attempt{'s' if n != 1 else ''}"
        if self._is_timeout(exc):
            return CostError(
                self.name, f"no answer within {self.config.timeout_s:g} s (timeout_s), {tries}"
            )
        if failed.transient is not None:
            return CostError(self.name, f"{failed.transient.what}; gave up after {tries}")
        detail = self._redact(" ".join(str(exc).split())[:300])
        if isinstance(exc, ProtocolError):
            where = f"at {self.config.base_url} " if self.config.base_url else ""
            hint = "; check --base-url" if self.config.base_url else ""
            return CostError(
                self.name, f"the server {where}did not answer as {self.protocol} ({detail}){hint}"
            )
        status = self._status(exc)
        if status is not None and status[0] in (401, 403):
            where = f" in {self._key_env}" if self._key_env else ""
            return CostInputError(
                f"--costs {self.name}: the server rejected the API key{where} "
                f"(HTTP {status[0]}): {detail}"
            )
        if status is not None and status[0] == 404:
            return CostInputError(
                f"--costs {self.name}: model or endpoint not found (HTTP 404): {detail}"
            )
        return CostError(self.name, f"request failed: {type(exc).__name__}: {detail}")

    def _attempt(self, turns: list[Turn], request: CostRequest) -> Reply:
        """One HTTP attempt within the total deadline; a reply that is not the protocol (a
        body the SDK could not decode, or one without the expected fields) is ProtocolError."""
        redact_sdk_logs(self._secrets)  # here: the HTTP libraries import modules lazily
        with request_deadline(self.config.timeout_s):
            try:
                return self._send(turns, request)
            except RecursionError:
                raise ProtocolError("a JSON body nested too deeply to read") from None
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise ProtocolError(f"a body that is not JSON: {exc}") from None
            except ValidationError as exc:  # the SDK's own response model (Ollama's)
                first = exc.errors()[0]
                where = ".".join(str(p) for p in first["loc"]) or "body"
                raise ProtocolError(
                    f"a JSON body without the expected fields ({where}: {first['msg']})"
                ) from None
            except ValueError as exc:  # after ValidationError, which is one too
                if too_long_integer(exc):
                    raise ProtocolError("a JSON body with an integer too long to read") from None
                raise

    def _ask(self, turns: list[Turn], request: CostRequest) -> tuple[Reply, int]:
        try:
            return call_with_retries(
                lambda: self._attempt(turns, request),
                self._classify,
                self.config,
                self.name,
                rng=self._rng,
            )
        except CallFailedError as failed:
            raise self._failure(failed) from None

    def rate(self, request: CostRequest) -> CostAnswer:
        """Ask once; on an invalid answer send one repair request quoting the error."""
        numbers = request.numbers
        started = time.perf_counter()
        turns = [Turn("user", request.prompt, image=True)]
        reply, attempts = self._ask(turns, request)
        replies, warnings = [reply], []
        try:
            costs = parse_costs(reply.text, numbers)
        except AnswerError as exc:
            first = self._redact(str(exc))  # it may quote the answer, and the answer a key
            logger.warning("%s: invalid answer (%s); sending one repair request", self.name, first)
            turns += [
                Turn("assistant", reply.text),
                Turn("user", repair_message(str(exc), numbers)),
            ]
            repaired, more = self._ask(turns, request)
            replies.append(repaired)
            attempts += more
            try:
                costs = parse_costs(repaired.text, numbers)
            except AnswerError as again:
                second = self._redact(str(again))
                raise CostError(
                    self.name,
                    f"invalid answer after a repair request: {second} (first answer: {first})",
                ) from None
            warnings.append(f"{self.name}: first answer invalid ({first}); the repair fixed it")
        return CostAnswer(
            provider=self.name,
            costs=costs,
            raw=tuple(self._redact(r.text) for r in replies),
            latency_s=time.perf_counter() - started,
            input_tokens=sum(r.input_tokens for r in replies),
            output_tokens=sum(r.output_tokens for r in replies),
            attempts=attempts,
            warnings=tuple(warnings),
        )
