"""Where commands write: output folders (`--out`) and files (`--image-out`, `export-replay
--out`) are checked before any work, so a typo costs no trial and no model call; files are
written atomically, so an existing file is replaced whole or not at all."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

from impact.errors import PATH_CHARS, InputError, literal

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")  # what the marked image may be saved as


def output_file(path: Path, flag: str, suffixes: tuple[str, ...] = ()) -> Path:
    """`path` as a file this program can write (its folder exists and takes a new file; a
    suffix of `suffixes` when given); InputError naming `flag` otherwise.

    The folder is probed by creating and removing a temporary file (`_probe`).
    """
    path = Path(path)
    shown = f"{flag} {literal(str(path), PATH_CHARS)}"
    if suffixes and path.suffix.lower() not in suffixes:
        got = f"'{literal(path.suffix)}'" if path.suffix else "no suffix"
        kinds = (
            ", ".join(suffixes[:-1]) + f" or {suffixes[-1]}" if len(suffixes) > 1 else suffixes[0]
        )
        raise InputError(f"{shown}: expected a {kinds} file, got {got}")
    with _usable(shown):
        if path.is_dir():
            raise InputError(f"{shown}: is a folder; give a file name")
        folder = path.parent
        if not folder.exists():
            raise InputError(f"{shown}: the folder {folder} does not exist")
        if not folder.is_dir():
            raise InputError(f"{shown}: {folder} is not a folder")
        if path.exists() and not os.access(path, os.W_OK):
            raise InputError(f"{shown}: the file is read-only")
        _probe(folder, f"{shown}: the folder {folder}")
    return path


def output_dir(path: Path, flag: str = "--out") -> Path:
    """`path` as a folder that exists (created when missing) and takes new files; an
    InputError naming `flag` otherwise."""
    path = Path(path)
    shown = f"{flag} {literal(str(path), PATH_CHARS)}"
    with _usable(shown):
        if path.exists() and not path.is_dir():
            raise InputError(f"{shown}: is a file, not a folder")
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            reason = exc.strerror or exc
            raise InputError(f"{shown}: cannot create the folder ({reason})") from None
        _probe(path, f"{shown}: the folder")
    return path


@contextmanager
def _usable(shown: str):
    """An OSError from merely looking at a path (a name too long for the file system, a
    loop of symbolic links) as one line."""
    try:
        yield
    except OSError as exc:
        raise InputError(f"{shown}: not a usable path ({exc.strerror or exc})") from None


def _probe(folder: Path, what: str) -> None:
    """Create and remove a temporary file in `folder`: permission bits alone would pass a
    read-only file system, and every folder for root."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".impact-", suffix=".probe")
    except OSError as exc:
        raise InputError(f"{what} cannot be written ({exc.strerror or exc})") from None
    os.close(fd)
    Path(probe).unlink(missing_ok=True)


def _mode_for(path: Path) -> int:
    """The permissions `path` has, or a new file's (0o666 less the umask; mkstemp's 0o600
    would hide a file meant for sharing)."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def cache_folder(name: str) -> Path:
    """$IMPACT_CACHE_DIR/NAME if that is set, else ~/.cache/impact/NAME: where the arm
    fields, assets, VLM answers and the collision-only robot are kept."""
    root = os.environ.get("IMPACT_CACHE_DIR")
    return (Path(root) if root else Path.home() / ".cache" / "impact") / name


def write_atomically(path: Path, write: Callable[[Path], None]) -> Path:
    """Call `write(tmp)` on a temporary file beside `path`, then rename it over `path`."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, _mode_for(path))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
