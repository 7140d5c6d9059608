"""Arm fields of every reach bin at one tool height, computed once per machine and kept on
disk: the sampling planners ask for the arm at every height of the grid, about 3,000
fields at 1 cm, which take half a minute to compute and milliseconds to read.

Folder: `$IMPACT_CACHE_DIR/arm`, else `~/.cache/impact/arm`; one `.npz` per (cell, height)
under a key of the model's inputs (this package's source and the URDF's files), so a
change of either computes the fields anew. Written to a temporary file and renamed.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
import zipfile
from collections.abc import Callable
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

MAX_REACH_M = 1.0  # the table is built for tools up to this far from the base axis


def cache_dir() -> Path:
    """$IMPACT_CACHE_DIR/arm if set, else ~/.cache/impact/arm."""
    from impact.outputs import cache_folder

    return cache_folder("arm")


@cache
def model_key() -> str:
    """16 hex digits of a sha256 over this package's source and the Panda's files."""
    from impact.robot.urdf import PANDA_URDF, panda_urdf, shipped_data_file

    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode() + path.read_bytes())
    urdf = shipped_data_file(PANDA_URDF)
    h.update(urdf.read_bytes())
    for hull in panda_urdf().hulls:
        h.update(hull.link.encode() + np.ascontiguousarray(hull.vertices).tobytes())
    return h.hexdigest()[:16]


@lru_cache(maxsize=64)
def level(z_cells: int, cell_m: float, compute: Callable) -> dict:
    """{reach bin: ArmField} of every bin from 0 to MAX_REACH_M at height `z_cells` cells;
    `compute(reach_cells, z_cells, cell_m)` makes one where the disk has none."""
    from impact.robot.occupancy import ArmField

    path = cache_dir() / model_key() / f"cell{cell_m * 1000:.3f}mm_z{z_cells}.npz"
    bins = range(math.ceil(MAX_REACH_M / cell_m) + 1)
    if path.is_file():
        try:
            with np.load(path) as data:
                d, lat, under, ends = data["d"], data["l"], data["under"], data["ends"]
            out = {}
            for k, (a, b) in zip(bins, zip(ends[:-1], ends[1:], strict=True), strict=True):
                out[k] = ArmField(
                    k * cell_m,
                    z_cells * cell_m,
                    cell_m,
                    _frozen(d[a:b].astype(np.int64)),
                    _frozen(lat[a:b].astype(np.int64)),
                    _frozen(under[a:b].astype(np.float64)),
                )
            return out
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):
            pass  # unreadable or corrupted: compute it again (and replace the file)
    out = {k: compute(k, z_cells, cell_m) for k in bins}
    _write(path, out)
    return out


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def _write(path: Path, fields: dict) -> None:
    """Store the fields of one height atomically; a cache that cannot be written is skipped."""
    items = [fields[k] for k in sorted(fields)]
    ends = np.cumsum([0] + [f.under_m.size for f in items])
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            np.savez(
                fh,
                d=np.concatenate([f.d_cells for f in items]).astype(np.int16),
                l=np.concatenate([f.l_cells for f in items]).astype(np.int16),
                under=np.concatenate([f.under_m for f in items]).astype(np.float32),
                ends=ends,
            )
        os.replace(tmp, path)
    except OSError:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
