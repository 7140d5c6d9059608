"""Loading scenes: bundled names or YAML paths, parsed strictly into `SceneSpec`."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from impact.scene.errors import SceneError, SceneProblem
from impact.scene.spec import SceneSpec
from impact.scene.validate import scene_problems
from impact.strict_yaml import YamlError, load_strict

LIBRARY_PACKAGE = "impact.scene"
LIBRARY_FOLDER = "library"
MAX_SCENE_BYTES = 1_000_000  # the bundled scene files are 1-3 kB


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
            if exists and not path.is_file():  # reading a FIFO would wait for a writer
                raise _file_problem(source, "not a regular file (a pipe or a device)")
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
        data = load_strict(text)
    except YamlError as exc:
        raise SceneError([SceneProblem(file, None, "yaml", str(exc))]) from None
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
