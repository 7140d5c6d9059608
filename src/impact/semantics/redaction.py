"""Keeping API keys out of everything kept or shown: answers, cache entries, replay files,
error messages and logs (a server may echo the key it was sent, in its body or a header)."""

from __future__ import annotations

import logging
import re

# A credential quoted in text: `Bearer TOKEN` (RFC 6750 token characters, 6 or more: "bearer
# of" in prose is not one), and the value after
# `Authorization:`, `x-api-key:` or `api_key=` (header, JSON or query-string spelling).
_BEARER = re.compile(r"(?i)\b(bearer)\s+[A-Za-z0-9._~+/=-]{6,}")
_NAMED = re.compile(
    r"""(?i)(\b(?:authorization|x-api-key|api[-_]?key)["']?\s*[:=]\s*["']?)"""
    r"""(?:(?:bearer|basic)\s+)?[^\s"',;&)\]}]+"""
)


def redact(text: str, secrets: tuple[str, ...] = ()) -> str:
    """`text` with every secret (API key) and every quoted credential (a bearer token, an
    Authorization or x-api-key value) replaced by `***`: for anything stored, exported,
    logged or printed that holds what a server sent."""
    for secret in sorted(secrets, key=len, reverse=True):  # a longer secret may hold a shorter
        if secret:
            text = text.replace(secret, "***")
    text = _BEARER.sub(lambda m: f"{m.group(1)} ***", text)
    return _NAMED.sub(lambda m: f"{m.group(1)}***", text)


# the libraries under the providers; each logs from module loggers below these names
SDK_LOGGERS = ("httpx", "httpx2", "httpcore", "httpcore2", "openai", "anthropic", "ollama")


class RedactingFilter(logging.Filter):
    """Rewrites a log record's message with `redact` (the providers' keys and any quoted
    credential) before any handler sees it; one shared instance collects every key."""

    def __init__(self) -> None:
        super().__init__()
        self.secrets: set[str] = set()

    def filter(self, record: logging.LogRecord) -> bool:
        try:
            message = record.getMessage()
        except Exception:  # a malformed record is logging's to report, not ours
            return True
        clean = redact(message, tuple(self.secrets))
        if clean != message:
            record.msg, record.args = clean, None
        return True


_FILTER = RedactingFilter()


def redact_sdk_logs(secrets: tuple[str, ...]) -> None:
    """Redact `secrets` from what the SDK and HTTP libraries log (at DEBUG they log response
    headers, which a careless server fills with the key it was sent).

    A logger filter sees only its own logger's records, so the filter goes on every logger
    of those libraries that exists (they are made at import: call this after importing the
    SDK). Costs nothing unless the record is made, i.e. unless DEBUG logging is on.
    """
    _FILTER.secrets.update(s for s in secrets if s)
    names = [n for n in logging.Logger.manager.loggerDict if n.split(".")[0] in SDK_LOGGERS]
    for name in names:
        logger = logging.getLogger(name)
        if _FILTER not in logger.filters:
            logger.addFilter(_FILTER)
