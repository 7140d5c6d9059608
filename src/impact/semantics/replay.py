"""Recorded answers: `impact export-replay` writes them from the cache, `replay:FILE` reads
them back, reproducing a VLM run with no API access.

A replay entry is found by the sha256 of the prompt text (which includes the object list)
and the sample index. The image is compared too, but only warned about: a renderer on another
machine may encode the same view to different bytes, and the recorded answer is what the
model said about the image it saw.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from impact.outputs import write_atomically
from impact.semantics.cache import AnswerCache
from impact.semantics.errors import AnswerError, CostInputError, redact
from impact.semantics.jsonfile import DocumentError, loads_document, read_text_bounded
from impact.semantics.model import CostAnswer, CostRequest
from impact.semantics.parse import check_recorded, numbers_of

logger = logging.getLogger(__name__)

REPLAY_FORMAT = "impact-replay/1"
MAX_REPLAY_BYTES = 128 * 2**20  # ~100k recorded answers; a bigger file is not one we wrote


class ReplayEntry(BaseModel):
    """One recorded answer; read back as strictly as a fresh answer (`check_recorded`)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    provider: str
    model: str
    sample: int = Field(ge=0)
    prompt_sha256: str
    image_sha256: str
    labels: dict[int, str]
    raw: list[str]
    costs: dict[int, int]

    @property
    def source(self) -> str:
        return f"{self.provider}:{self.model}"


class ReplayFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    format: str = REPLAY_FORMAT
    entries: list[ReplayEntry]


def replay_entries(
    cache: AnswerCache, source: str | None = None, secrets: tuple[str, ...] = ()
) -> list[ReplayEntry]:
    """Every valid cached answer (of `source`, e.g. `openai:gpt-4o`, when given) as a replay
    entry, its replies redacted again (`secrets` and any quoted credential: entries written
    by an older version may hold an echoed key); sorted by provider, model, prompt, sample."""
    entries = []
    for e in cache.entries():
        if source is not None and f"{e.provider}:{e.model}" != source:
            continue
        raw = [redact(r, secrets) for r in e.raw]
        try:
            check_recorded({str(n): c for n, c in e.costs.items()}, raw, sorted(e.labels))
        except AnswerError as exc:
            logger.warning("not exported: cache entry %s (redacted: %s)", e.key, exc)
            continue
        entries.append(
            ReplayEntry(
                provider=e.provider,
                model=e.model,
                sample=e.sample,
                prompt_sha256=e.prompt_sha256,
                image_sha256=e.image_sha256,
                labels=e.labels,
                raw=raw,
                costs=e.costs,
            )
        )
    entries.sort(key=lambda e: (e.provider, e.model, e.prompt_sha256, e.sample))
    return entries


def write_replay(entries: list[ReplayEntry], out: Path) -> Path:
    """Write a replay file atomically (a temporary file renamed over `out`: an existing file
    is replaced whole or not at all). The folder must exist."""
    text = json.dumps(ReplayFile(entries=entries).model_dump(mode="json"), indent=2) + "\n"
    return write_atomically(Path(out), lambda tmp: tmp.write_text(text, encoding="utf-8"))


def export_replay(
    cache: AnswerCache, out: Path, source: str | None = None, secrets: tuple[str, ...] = ()
) -> int:
    """Write every cached answer (of `source` when given) to a replay file; returns how many
    were written."""
    entries = replay_entries(cache, source, secrets)
    write_replay(entries, out)
    return len(entries)


def _check_entries(entries: list[dict]) -> None:
    """Each entry's costs (as decoded JSON) validated like a fresh answer; AnswerError naming
    the entry."""
    for i, entry in enumerate(entries):
        try:
            numbers = numbers_of(entry.get("labels"))
            check_recorded(entry.get("costs"), entry.get("raw"), numbers)
        except AnswerError as exc:
            raise AnswerError(f"entry {i}: {exc}") from None


def read_replay(path: Path) -> ReplayFile:
    """A replay file, validated as strictly as fresh answers; CostInputError saying what is
    wrong, naming the file."""
    flag = f"replay:{path}"
    try:
        text = read_text_bounded(path, MAX_REPLAY_BYTES)
        data = loads_document(text)
    except DocumentError as exc:
        raise CostInputError(f"{flag}: {exc}") from None
    if not isinstance(data, dict):
        raise CostInputError(
            f"{flag}: not a replay file (a JSON {type(data).__name__}, not an object); "
            "write one with `impact export-replay`"
        )
    if data.get("format", REPLAY_FORMAT) != REPLAY_FORMAT:
        raise CostInputError(f"{flag}: format {data.get('format')!r}, expected {REPLAY_FORMAT!r}")
    try:
        replay = ReplayFile.model_validate_json(text)  # strict types and fields first
        _check_entries(data["entries"])  # then each answer as strictly as a fresh one
    except AnswerError as exc:
        raise CostInputError(f"{flag}: {exc}") from None
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise CostInputError(
            f"{flag}: not a replay file ({where}: {first['msg']}); "
            "write one with `impact export-replay`"
        ) from None
    return replay


class ReplayProvider:
    """Answers from a replay file, matched to requests by prompt hash and sample index."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.file = read_replay(self.path)

    @property
    def name(self) -> str:
        return f"replay:{self.path}"

    def rate(self, request: CostRequest) -> CostAnswer:
        for_prompt = [e for e in self.file.entries if e.prompt_sha256 == request.prompt_sha256]
        if not for_prompt:
            raise CostInputError(
                f"{self.name}: no recorded answer for this prompt (a different scene, object "
                "list or prompt template than the recorded run)"
            )
        matches = [e for e in for_prompt if e.sample == request.sample]
        if not matches:
            have = sorted({e.sample for e in for_prompt})
            raise CostInputError(
                f"{self.name}: no recorded answer for sample {request.sample} "
                f"(recorded samples: {', '.join(map(str, have))}); use a smaller --samples"
            )
        sources = sorted({e.source for e in matches})
        if len(sources) > 1:
            raise CostInputError(
                f"{self.name}: answers from several models for this prompt "
                f"({', '.join(sources)}); export one with `impact export-replay --provider`"
            )
        if len({tuple(sorted(e.costs.items())) for e in matches}) > 1:
            raise CostInputError(
                f"{self.name}: {len(matches)} entries for this prompt and sample {request.sample} "
                "disagree on the costs; keep one"
            )
        entry = matches[0]
        if set(entry.costs) != set(request.numbers):
            raise CostInputError(f"{self.name}: the recorded answer rates different objects")
        warnings = ()
        if entry.image_sha256 != request.image_sha256:
            warnings = (
                f"{self.name}: the image differs from the recorded one; replaying the "
                f"recorded answer of {entry.source} anyway",
            )
        return CostAnswer(
            provider=f"{self.name} ({entry.source})",
            costs=dict(entry.costs),
            raw=tuple(entry.raw),
            warnings=warnings,
        )
