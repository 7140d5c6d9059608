"""Errors of the cost stage: what a user can fix (exit 2) and what failed a run (exit 1)."""

from __future__ import annotations

from impact.errors import InputError
from impact.semantics.redaction import redact

__all__ = ["AnswerError", "CostError", "CostInputError", "ProtocolError", "redact"]


class CostInputError(InputError):
    """A bad `--costs` string, a missing API key or SDK, an unreadable prompt, manual or replay
    file: something the user can fix; the command prints it as one line and exits 2."""


class CostError(RuntimeError):
    """A provider that gave no usable answer: invalid after the repair request, or unreachable
    after every retry. A failure of the run (exit 1), not bad input."""

    def __init__(self, provider: str, message: str) -> None:
        super().__init__(f"{provider}: {message}")
        self.provider = provider


class AnswerError(ValueError):
    """A model answer that is not one JSON object of every listed number to an integer 0..10.

    The message says exactly what is wrong; it is quoted back to the model in the repair
    request.
    """


class ProtocolError(Exception):
    """A reply that is not the provider's protocol (an HTML page, a body without the expected
    fields, JSON nested too deeply to read): the server is not the API it was taken for."""
