"""Where a number came from: git revision, package versions, host cores."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGES = (
    "impact",
    "numpy",
    "numba",
    "scipy",
    "pybullet",
    "trimesh",
    "shapely",
    "pydantic",
    "ompl",
)


def git_revision(root: Path | None = None) -> str:
    """The checkout's commit (with '+dirty' when it has changes), or 'unknown'."""
    root = root or Path(__file__).resolve().parents[3]
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10
        )
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=10,
        )
        return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def package_versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def host() -> dict[str, object]:
    return {
        "cores": os.cpu_count(),
        "machine": platform.machine(),
        "python": platform.python_version(),
    }


def provenance() -> dict[str, object]:
    """Everything a benchmark record should carry besides its own request."""
    return {"git_revision": git_revision(), "versions": package_versions(), "host": host()}
