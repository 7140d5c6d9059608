"""Loading scenes: bundled names or YAML paths, parsed strictly into `SceneSpec`."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from impact.scene.errors import SceneError, SceneProblem
from impact.scene.spec import SceneSpec
from impact.scene.validate import scene_problems

LIBRARY_PACKAGE = "impact.scene"
LIBRARY_FOLDER = "library"
MAX_SCENE_BYTES = 1_000_000  # the bundled scene files are 1-3 kB


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that rejects repeated keys and reads booleans as YAML 1.2 does.

    YAML 1.1 (PyYAML's default) reads `on`, `off`, `yes`, `no` as booleans, which would turn
    the scene key `on:` into `True:`; only true/false are booleans here.
    """


_UniqueKeyLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    keys = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str | int | float | bool) and key is not None:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be plain text (line {line})", key_node.start_mark
            )
        if key in keys:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"key '{key}' appears twice (line {line})", key_node.start_mark
            )
        keys.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def library_dir() -> Path:
    """The folder of bundled benchmark scenes."""
    return Path(str(resources.files(LIBRARY_PACKAGE).joinpath(LIBRARY_FOLDER)))


def bundled_scene_names() -> tuple[str, ...]:
    """Names of the bundled scenes, sorted."""
    return tuple(sorted(p.stem for p in library_dir().glob("*.yaml")))


def _file_problem(source: str | Path, message: str) -> SceneError:
    return SceneError([SceneProblem(str(source), None, "file", message)])


def scene_path(source: str | Path) -> Path:
    """The file behind a bundled scene name or a path (SceneError when neither exists)."""
    path = Path(source)
    try:
        exists = path.exists()
        if path.suffix in (".yaml", ".yml") or exists:
            if path.is_dir():
                raise _file_problem(source, "is a folder, not a scene file")
            if not path.is_file():
                raise _file_problem(source, "no such scene file")
            return path
        bundled = library_dir() / f"{source}.yaml"
        if bundled.is_file():
            return bundled
    except OSError as exc:  # a name too long for the file system, and the like
        raise _file_problem(source, f"not a usable path ({exc.strerror or exc})") from None
    names = ", ".join(bundled_scene_names()[:5])
    raise SceneError(
        [
            SceneProblem(
                str(source),
                None,
                "file",
                f"not a bundled scene or a YAML file (bundled: {names}, ...; "
                "see `impact scenes list`)",
            )
        ]
    )


def parse_scene(text: str, file: str, cache_dir: Path | None = None) -> SceneSpec:
    """Parse and validate YAML text; raises SceneError listing every problem."""
    if len(text) > MAX_SCENE_BYTES:
        raise _file_problem(file, _too_large(len(text)))
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        reason = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        problem = SceneProblem(file, None, "yaml", f"not valid YAML{where}: {reason}")
        raise SceneError([problem]) from None
    except RecursionError:
        problem = SceneProblem(file, None, "yaml", "nested too deeply to be a scene file")
        raise SceneError([problem]) from None
    except Exception as exc:  # PyYAML's constructors raise others: a date like 2021-02-30,
        # or `!!timestamp` on a value that is none (AttributeError)
        problem = SceneProblem(file, None, "yaml", f"a value YAML cannot read: {exc}")
        raise SceneError([problem]) from None
    if not isinstance(data, dict):
        kind = type(data).__name__ if data is not None else "an empty file"
        raise SceneError([SceneProblem(file, None, "yaml", f"expected a mapping, got {kind}")])
    try:
        spec = SceneSpec.model_validate(data)
    except ValidationError as exc:
        raise SceneError(_pydantic_problems(exc, data, file)) from None
    problems = scene_problems(spec, file, cache_dir)
    if problems:
        raise SceneError(problems)
    return spec


def load_scene(source: str | Path, cache_dir: Path | None = None) -> SceneSpec:
    """Load a bundled scene by name, or a scene file by path; raises SceneError."""
    path = scene_path(source)
    try:
        size = path.stat().st_size
        if size > MAX_SCENE_BYTES:
            raise _file_problem(path, _too_large(size))
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise _file_problem(path, f"cannot read: {exc}") from None
    return parse_scene(text, str(path), cache_dir)


def _too_large(size: int) -> str:
    return f"is {size / 1e6:.1f} MB; a scene file may hold at most {MAX_SCENE_BYTES / 1e6:g} MB"


def check_scene(source: str | Path) -> list[SceneProblem]:
    """Every problem of a scene file (empty when it loads)."""
    try:
        load_scene(source)
    except SceneError as exc:
        return list(exc.problems)
    return []


def _pydantic_problems(exc: ValidationError, data: dict[str, Any], file: str) -> list[SceneProblem]:
    problems = []
    objects = data.get("objects") if isinstance(data.get("objects"), list) else []
    for err in exc.errors():
        loc = list(err["loc"])
        obj_name = None
        if len(loc) >= 2 and loc[0] == "objects" and isinstance(loc[1], int):
            idx = loc[1]
            raw = objects[idx] if idx < len(objects) else None
            name = raw.get("name") if isinstance(raw, dict) else None
            obj_name = name if isinstance(name, str) else f"objects[{idx}]"
            loc = loc[2:]
        field = ".".join(str(p) for p in loc) or "objects"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "required key is missing"
        elif err["type"] == "value_error":
            msg = msg.removeprefix("Value error, ")
        problems.append(SceneProblem(file, obj_name, field, msg))
    return problems
