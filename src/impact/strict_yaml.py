"""YAML from people, read strictly: safe tags only, a key given twice refused, keys plain
text, booleans as in YAML 1.2, and every way PyYAML can fail on hostile text as one
`YamlError` with a message (scene files, `manual:` cost files)."""

from __future__ import annotations

import re

import yaml

from impact.errors import too_long_integer


class YamlError(ValueError):
    """Text that is not a usable YAML document; the message says where and why."""


class StrictLoader(yaml.SafeLoader):
    """A safe YAML loader that rejects repeated keys and reads booleans as YAML 1.2 does.

    YAML 1.1 (PyYAML's default) reads `on`, `off`, `yes`, `no` as booleans, which would turn
    the scene key `on:` into `True:`; only true/false are booleans here.
    """


StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    keys = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        line = key_node.start_mark.line + 1
        if not isinstance(key, str | int | float | bool) and key is not None:
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be plain text (line {line})", key_node.start_mark
            )
        if key in keys:
            raise yaml.constructor.ConstructorError(
                None, None, f"key '{key}' appears twice (line {line})", key_node.start_mark
            )
        keys.add(key)
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_strict(text: str) -> object:
    """The document in `text`; YamlError (one line) for anything PyYAML cannot read."""
    try:
        return yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        reason = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlError(f"not valid YAML{where}: {reason}") from None
    except RecursionError:  # PyYAML composes nested nodes recursively
        raise YamlError("nested too deeply to read") from None
    except Exception as exc:  # PyYAML's constructors raise others: a date like 2021-02-30,
        # `!!timestamp` on nothing (AttributeError), an integer of 5,000 digits (ValueError)
        if too_long_integer(exc):
            raise YamlError("an integer too long to read (over 4,300 digits)") from None
        reason = " ".join(str(exc).split())[:200]
        raise YamlError(f"a value YAML cannot read ({type(exc).__name__}: {reason})") from None
