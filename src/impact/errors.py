"""The error classes the command line turns into one line and an exit code."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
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

