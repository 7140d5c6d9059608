"""Strict reading of the YAML/JSON files people hand to the cost stage (manual, replay)."""

from __future__ import annotations

from pathlib import Path

from impact.semantics.errors import CostInputError
from impact.semantics.jsonfile import DocumentError, read_text_bounded
from impact.strict_yaml import YamlError, load_strict

MAX_YAML_BYTES = 4 * 2**20  # a manual costs file is a few lines; PyYAML reads ~1 MB/s


def read_mapping(path: Path, flag: str) -> dict:
    """The top-level mapping of a YAML (or JSON) file; CostInputError naming `flag` and file."""
    try:
        text = read_text_bounded(Path(path), MAX_YAML_BYTES)
    except DocumentError as exc:
        raise CostInputError(f"{flag}{path}: {exc}") from None
    try:
        data = load_strict(text)
    except YamlError as exc:
        raise CostInputError(f"{flag}{path}: {exc}") from None
    if not isinstance(data, dict):
        kind = type(data).__name__ if data is not None else "an empty file"
        raise CostInputError(f"{flag}{path}: expected a mapping, got {kind}")
    return data
