"""Validating a model's answer: one JSON object, every listed number once, integers 0..10."""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence

from impact.errors import too_long_integer
from impact.semantics.errors import AnswerError
from impact.semantics.model import MAX_COST, MIN_COST

_FENCE = re.compile(r"```[A-Za-z0-9_-]*[ \t]*\n?(.*?)```", re.DOTALL)
_NUMBER_KEY = re.compile(r"[0-9]+")  # fullmatch: no trailing newline
_QUOTE_LIMIT = 200  # characters of a bad answer quoted back in an error
MAX_ANSWER_CHARS = 100_000  # far above any real answer (max_output_tokens); bounds the scan


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict[str, object]:
    seen: dict[str, object] = {}
    for key, value in pairs:
        if key in seen:
            raise AnswerError(f'object "{key}" appears more than once')
        seen[key] = value
    return seen


def _top_level_objects(text: str) -> list[str]:
    """Every balanced `{...}` span at nesting depth 0, braces inside JSON strings ignored."""
    spans, depth, start, in_string, escaped = [], 0, -1, False, False
    for i, ch in enumerate(text):
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
            continue
        if ch == '"' and depth > 0:
            in_string = True
        elif ch == "{":
            if depth == 0:
                start = i
            depth += 1
        elif ch == "}" and depth > 0:
            depth -= 1
            if depth == 0:
                spans.append(text[start : i + 1])
    return spans


def _show(value: object) -> str:
    """A value as JSON (as the model wrote it), shortened; repr for what JSON cannot show."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError, RecursionError):
        text = repr(value)
    return _quote(text)


def _quote(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= _QUOTE_LIMIT else text[:_QUOTE_LIMIT] + "..."


def _loads(text: str) -> object:
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as exc:
        raise AnswerError(f"the answer is not valid JSON ({exc.msg} at char {exc.pos})") from None
    except RecursionError:  # "[[[[..." 100000 deep: the decoder gives up, so do we
        raise AnswerError("the answer is JSON nested too deeply to be one flat object") from None
    except ValueError as exc:
        if too_long_integer(exc):
            raise AnswerError("the answer holds an integer too long to read") from None
        raise


def _the_one_object_in(text: str) -> dict[str, object]:
    """The single `{...}` span of prose that is valid JSON (spans that are not, such as a
    "{1}" in a sentence, are prose)."""
    spans = _top_level_objects(text)
    if not spans:
        raise AnswerError(f"the answer has no JSON object: {_quote(text)!r}")
    parsed, first_error = [], None
    for span in spans:
        try:
            parsed.append(_loads(span))
        except AnswerError as exc:
            first_error = first_error or exc
    if len(parsed) > 1:
        raise AnswerError(f"the answer has {len(parsed)} JSON objects; expected exactly one")
    if not parsed:
        raise first_error  # type: ignore[misc]
    return parsed[0]  # type: ignore[return-value]


def extract_json_object(text: str) -> dict[str, object]:
    """The one JSON object of an answer: the whole text, one fenced block, or the single
    `{...}` inside surrounding prose. Nothing looser: no single quotes, comments, trailing
    commas or several candidate objects."""
    stripped = text.strip()
    if not stripped:
        raise AnswerError("the answer is empty; expected one JSON object")
    if len(stripped) > MAX_ANSWER_CHARS:
        raise AnswerError(
            f"the answer is {len(stripped)} characters long; expected one short JSON object"
        )
    fences = _FENCE.findall(stripped)
    if len(fences) > 1:
        raise AnswerError(f"the answer has {len(fences)} code blocks; expected one JSON object")
    if fences:
        value = _loads(fences[0].strip())
    else:
        try:
            value = json.loads(stripped, object_pairs_hook=_no_duplicates)
        except json.JSONDecodeError:
            value = _the_one_object_in(stripped)
        except RecursionError:
            raise AnswerError(
                "the answer is JSON nested too deeply to be one flat object"
            ) from None
        except ValueError as exc:  # JSONDecodeError is one, caught above
            if too_long_integer(exc):
                raise AnswerError("the answer holds an integer too long to read") from None
            raise
    if not isinstance(value, dict):
        raise AnswerError(f"the answer is JSON but not an object: {_quote(stripped)!r}")
    return value


def parse_costs(text: str, numbers: Sequence[int]) -> dict[int, int]:
    """Object number -> cost from a model's answer, or AnswerError saying what is wrong.

    The object must contain every number of `numbers` exactly once (as a string key), nothing
    else, and each value must be a JSON integer in 0..10 (not 3.0, not "3", not true).
    """
    return check_costs(extract_json_object(text), numbers)


def _is_number_key(key: object) -> bool:
    return isinstance(key, str) and _NUMBER_KEY.fullmatch(key) is not None


def check_costs(obj: Mapping[object, object], numbers: Sequence[int]) -> dict[int, int]:
    """The validation of `parse_costs` for an already decoded JSON object (number string ->
    value): also applied to the costs a cache entry or replay file holds."""
    expected = {str(n) for n in numbers}
    problems: list[str] = []
    bad_keys = [k for k in obj if not _is_number_key(k)]
    unknown = sorted((k for k in obj if _is_number_key(k) and k not in expected), key=int)
    missing = sorted(expected - set(obj), key=int)
    if bad_keys:
        problems.append("keys that are not object numbers: " + ", ".join(map(repr, bad_keys)))
    if missing:
        problems.append("missing objects " + ", ".join(missing))
    if unknown:
        problems.append("objects that were not listed: " + ", ".join(unknown))
    for key in sorted(expected & set(obj), key=int):
        value = obj[key]
        if isinstance(value, bool) or not isinstance(value, int):
            problems.append(f"cost of object {key} is {_show(value)}, not an integer")
        elif not MIN_COST <= value <= MAX_COST:
            problems.append(f"cost of object {key} is {value}, outside {MIN_COST}..{MAX_COST}")
    if problems:
        raise AnswerError("; ".join(problems))
    return {int(k): int(v) for k, v in obj.items()}  # type: ignore[arg-type,call-overload]


def numbers_of(labels: object) -> tuple[int, ...]:
    """The object numbers of a recorded answer's `labels` (number string -> label text)."""
    if not isinstance(labels, Mapping) or not labels:
        raise AnswerError("labels is not an object of object numbers to labels")
    bad = [k for k, v in labels.items() if not _is_number_key(k) or not isinstance(v, str)]
    if bad:
        raise AnswerError(f"labels: {_show(bad[0])} is not an object number with a label")
    return tuple(sorted(int(k) for k in labels))


def check_recorded(costs: object, raw: object, numbers: Sequence[int]) -> dict[int, int]:
    """The costs of a recorded answer (a cache entry, a replay file), validated as strictly as
    a fresh answer: every listed number once, integers 0..10, and equal to what the recorded
    last reply of the model parses to."""
    if not isinstance(costs, Mapping):
        raise AnswerError("costs is not an object")
    checked = check_costs(costs, numbers)
    if not isinstance(raw, list) or not raw or not all(isinstance(r, str) for r in raw):
        raise AnswerError("raw is not the list of the model's replies")
    try:
        replied = parse_costs(raw[-1], numbers)
    except AnswerError as exc:
        raise AnswerError(f"the recorded reply is not a valid answer ({exc})") from None
    if replied != checked:
        raise AnswerError("the costs differ from the recorded reply of the model")
    return checked
