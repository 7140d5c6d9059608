"""Picture files written whole or not at all: a trial's video or figure is written under a
partial name beside its final path and renamed onto it once complete.

The partial name is fixed (`.NAME.partial.SUFFIX`), not random, so that the process that
ran a trial in a child it then killed (the wall-clock limit, `eval/deadline.py`) can remove
what the child left (`discard`); the final path only ever holds a complete file, and an
older file there stays until a new one replaces it.
"""

from __future__ import annotations

import os
from contextlib import suppress
from pathlib import Path


def partial_path(path: Path) -> Path:
    """Where `path` is written before it is complete (same folder: the rename is atomic)."""
    path = Path(path)
    return path.with_name(f".{path.stem}.partial{path.suffix}")


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def publish(path: Path) -> Path:
    """Rename the complete partial file onto `path` (replacing an older file whole)."""
    path = Path(path)
    partial = partial_path(path)
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        mode = _new_file_mode()
    os.chmod(partial, mode)
    os.replace(partial, path)
    return path


def discard(path: Path) -> None:
    """Remove the partial file of `path`, if any; `path` itself is left as it is."""
    with suppress(OSError):
        partial_path(path).unlink()
