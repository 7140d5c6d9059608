"""The error classes the command line turns into one line and an exit code."""

from __future__ import annotations

import functools
import unicodedata
from collections.abc import Callable
from typing import TypeVar

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
SHOWN_CHARS = 120  # a name (an object's, a flag's value) longer than this is cut in messages
PATH_CHARS = 1000  # a path is shown whole up to this (so it can be copied), then cut
F = TypeVar("F", bound=Callable)


class InputError(ValueError):
    """Input a user can fix (a file, a flag, an environment variable); exit code 2."""


def one_line_errors(*failures: type[BaseException]) -> Callable[[F], F]:
    """Decorate a command: an InputError becomes `error: ...` on standard error and exit 2;
    an exception of the `failures` types (a run that could not finish) the same and exit 1."""
    import typer

    def decorate(fn: F) -> F:
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            try:
                return fn(*args, **kwargs)
            except InputError as exc:
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(EXIT_BAD_INPUT) from None
            except failures as exc:
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(EXIT_FAILED) from None

        return wrapper  # type: ignore[return-value]

    return decorate


def literal(text: str, limit: int = SHOWN_CHARS) -> str:
    """`text` safe for one terminal line: control characters as escapes, long text cut."""
    out = "".join(
        ch if unicodedata.category(ch)[0] != "C" else ch.encode("unicode_escape").decode()
        for ch in text
    )
    return out if len(out) <= limit else out[: limit - 1] + "…"


def too_long_integer(exc: BaseException) -> bool:
    """True for Python's refusal to read an integer of more than 4,300 digits (a ValueError
    that `json.loads` and PyYAML raise as it is)."""
    return isinstance(exc, ValueError) and "integer string conversion" in str(exc)
