"""Scene errors: every problem names the file, the object and the field."""

from __future__ import annotations

from dataclasses import dataclass

from impact.errors import PATH_CHARS, InputError, literal


@dataclass(frozen=True)
class SceneProblem:
    """One thing wrong with a scene file."""

    file: str
    object: str | None  # object name (or "objects[i]" when it has none); None for top-level keys
    field: str
    message: str

    def __str__(self) -> str:
        """One line: file, object and message as written, with control characters escaped."""
        where = f"object '{literal(self.object)}'" if self.object is not None else "scene"
        field, message = literal(self.field), literal(self.message, 400)
        return f"{literal(self.file, PATH_CHARS)}: {where}: {field}: {message}"


class SceneError(InputError):
    """A scene file that cannot be used; carries every problem found in it."""

    def __init__(self, problems: list[SceneProblem] | tuple[SceneProblem, ...]):
        self.problems = tuple(problems)
        first = str(self.problems[0]) if self.problems else "invalid scene"
        more = len(self.problems) - 1
        super().__init__(first + (f" (and {more} more problem(s))" if more > 0 else ""))
