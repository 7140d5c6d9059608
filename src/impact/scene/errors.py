"""Scene errors: every problem names the file, the object and the field."""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass

from impact.errors import InputError

SHOWN_CHARS = 120  # a file name or object name longer than this is cut in messages


def literal(text: str, limit: int = SHOWN_CHARS) -> str:
    """`text` safe for one terminal line: control characters as escapes, long text cut."""
    out = "".join(
        ch if unicodedata.category(ch)[0] != "C" else ch.encode("unicode_escape").decode()
        for ch in text
    )
    return out if len(out) <= limit else out[: limit - 1] + "…"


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
        return f"{literal(self.file)}: {where}: {field}: {message}"


class SceneError(InputError):
    """A scene file that cannot be used; carries every problem found in it."""

    def __init__(self, problems: list[SceneProblem] | tuple[SceneProblem, ...]):
        self.problems = tuple(problems)
        first = str(self.problems[0]) if self.problems else "invalid scene"
        more = len(self.problems) - 1
        super().__init__(first + (f" (and {more} more problem(s))" if more > 0 else ""))
