"""Strict reading of the YAML/JSON files people hand to the cost stage (manual, replay)."""

from __future__ import annotations

from pathlib import Path

import yaml

from impact.semantics.errors import CostInputError
from impact.semantics.jsonfile import DocumentError, read_text_bounded

MAX_YAML_BYTES = 4 * 2**20  # a manual costs file is a few lines; PyYAML reads ~1 MB/s


class _StrictLoader(yaml.SafeLoader):
    """Safe YAML that rejects a key given twice (a typo would otherwise win silently)."""


def _mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"key {key!r} appears twice", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def read_mapping(path: Path, flag: str) -> dict:
    """The top-level mapping of a YAML (or JSON) file; CostInputError naming `flag` and file."""
    try:
        text = read_text_bounded(Path(path), MAX_YAML_BYTES)
    except DocumentError as exc:
        raise CostInputError(f"{flag}{path}: {exc}") from None
    try:
        data = yaml.load(text, Loader=_StrictLoader)
    except RecursionError:  # PyYAML composes nested nodes recursively
        raise CostInputError(f"{flag}{path}: nested too deeply to read") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        reason = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise CostInputError(f"{flag}{path}: not valid YAML{where}: {reason}") from None
    if not isinstance(data, dict):
        kind = type(data).__name__ if data is not None else "an empty file"
        raise CostInputError(f"{flag}{path}: expected a mapping, got {kind}")
    return data
