"""Reading JSON documents from outside (cache entries, replay files) without trusting them:
bounded size, a folder or a broken file said in words, nesting too deep caught."""

from __future__ import annotations

import json
from pathlib import Path

from impact.errors import too_long_integer


class DocumentError(ValueError):
    """A file that is not a readable JSON document; the message says why (no path: the
    caller names the file the way its user knows it)."""


def _mib(n: int) -> str:
    return f"{n / 2**20:g} MiB"


def read_text_bounded(path: Path, max_bytes: int) -> str:
    """The UTF-8 text of a regular file of at most `max_bytes`, or DocumentError."""
    path = Path(path)
    try:
        if path.is_dir():
            raise DocumentError("is a folder, not a file")
        if path.exists() and not path.is_file():  # reading a FIFO would wait for a writer
            raise DocumentError("not a regular file (a pipe or a device)")
        if path.stat().st_size > max_bytes:  # known before reading a byte
            raise DocumentError(f"larger than the {_mib(max_bytes)} limit")
        with path.open("rb") as f:
            data = f.read(max_bytes + 1)  # a pipe or a growing file: read no more than this
    except OSError as exc:
        raise DocumentError(f"cannot read the file ({exc.strerror or exc})") from None
    if len(data) > max_bytes:
        raise DocumentError(f"larger than the {_mib(max_bytes)} limit")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DocumentError(f"not UTF-8 text (byte {exc.start})") from None


def _no_repeated_keys(pairs: list[tuple[str, object]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise DocumentError(f"the key {key[:60]!r} appears twice in one object")
        out[key] = value
    return out


def loads_document(text: str) -> object:
    """`json.loads`, its errors as DocumentError (the position, or nesting too deep)."""
    try:
        return json.loads(text, object_pairs_hook=_no_repeated_keys)
    except json.JSONDecodeError as exc:
        raise DocumentError(
            f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise DocumentError("JSON nested too deeply to read") from None
    except ValueError as exc:
        if too_long_integer(exc):
            raise DocumentError("an integer too long to read (over 4,300 digits)") from None
        raise


def read_json_object(path: Path, max_bytes: int) -> dict:
    """The top-level JSON object of a file, or DocumentError saying what is wrong."""
    data = loads_document(read_text_bounded(path, max_bytes))
    if not isinstance(data, dict):
        raise DocumentError(f"expected a JSON object, got {type(data).__name__}")
    return data
