"""The content-addressed answer cache: reruns never pay twice.

Key: sha256 over (provider kind, model, prompt text, sha256 of the image bytes, sample index).
Layout: `ROOT/<key[:2]>/<key>.json`, one entry per file, written to a temporary file and
renamed into place (atomic; concurrent workers never see half an entry). Only validated
answers are stored; a failed request is asked again next time. Entries hold no API key (nor
any credential a server echoed: replies are redacted). An entry is validated again when read,
as strictly as a fresh answer; one that fails is a miss, with a warning naming its file.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from collections.abc import Iterator
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from impact.semantics.chat import ChatProvider
from impact.semantics.errors import redact
from impact.semantics.jsonfile import DocumentError, loads_document, read_text_bounded
from impact.semantics.model import CostAnswer, CostRequest
from impact.semantics.parse import check_recorded, numbers_of

logger = logging.getLogger(__name__)

ENTRY_FORMAT = "impact-vlm-cache/1"
MAX_ENTRY_BYTES = 4 * 2**20  # an entry is a few kB (prompt, two replies of <= 100k chars)


def cache_key(kind: str, model: str, prompt: str, image: bytes, sample: int) -> str:
    """The entry's address: sha256 hex of its inputs."""
    return _key(kind, model, prompt, hashlib.sha256(image).hexdigest(), sample)


def _key(kind: str, model: str, prompt: str, image_sha256: str, sample: int) -> str:
    payload = {
        "provider": kind,
        "model": model,
        "prompt": prompt,
        "image_sha256": image_sha256,
        "sample": sample,
    }
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


class CacheEntry(BaseModel):
    """One stored answer: what was asked, the raw replies, the parsed costs and their price.

    Read back as strictly as a fresh answer (`check_entry`): a file edited by hand or damaged
    on disk is a cache miss, never costs outside 0..10.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    format: str = ENTRY_FORMAT
    key: str
    provider: str  # kind: openai, anthropic, ollama
    model: str
    sample: int = Field(ge=0)
    prompt: str
    prompt_sha256: str
    image_sha256: str
    media_type: str
    labels: dict[int, str]  # object number -> label, as listed in the prompt
    raw: list[str]  # the model's replies (two when a repair request was needed), redacted
    costs: dict[int, int]  # object number -> validated cost
    latency_s: float = Field(ge=0, allow_inf_nan=False)
    input_tokens: int = Field(ge=0)
    output_tokens: int = Field(ge=0)
    attempts: int = Field(ge=0)
    created_utc: str


class CacheEntryError(ValueError):
    """An entry file that cannot be used; `path` is the file, the message says why."""

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(reason)
        self.path = path


def _first_error(exc: ValidationError) -> str:
    first = exc.errors()[0]
    where = ".".join(str(p) for p in first["loc"]) or "entry"
    return f"{where}: {first['msg']}"


def check_entry(text: str) -> CacheEntry:
    """An entry from its file's text, validated like a fresh answer; ValueError saying why."""
    data = loads_document(text)
    if not isinstance(data, dict):
        raise DocumentError(f"expected a JSON object, got {type(data).__name__}")
    if data.get("format") != ENTRY_FORMAT:
        raise DocumentError(f"format {data.get('format')!r}, expected {ENTRY_FORMAT!r}")
    try:
        entry = CacheEntry.model_validate_json(text)  # strict types and fields first
    except ValidationError as exc:
        raise DocumentError(_first_error(exc)) from None
    check_recorded(data["costs"], data["raw"], numbers_of(data["labels"]))  # as a fresh answer
    hashes = (hashlib.sha256(entry.prompt.encode()).hexdigest(), entry.prompt_sha256)
    if hashes[0] != hashes[1]:
        raise DocumentError("prompt_sha256 is not the hash of the prompt")
    own = _key(entry.provider, entry.model, entry.prompt, entry.image_sha256, entry.sample)
    if entry.key != own:
        raise DocumentError("key is not the hash of the entry's inputs")
    return entry


class AnswerCache:
    """Answers on disk under `root`."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def read(self, path: Path) -> CacheEntry:
        """The entry in `path`; CacheEntryError when it is unreadable or not a valid one."""
        try:
            entry = check_entry(read_text_bounded(path, MAX_ENTRY_BYTES))
        except ValueError as exc:  # DocumentError, AnswerError
            raise CacheEntryError(path, str(exc)) from None
        if path.stem != entry.key:
            raise CacheEntryError(path, "the file's name is not the entry's key")
        return entry

    def get(self, key: str) -> CacheEntry | None:
        """The entry stored under `key`: None when there is none; CacheEntryError when the
        file there cannot be used."""
        path = self.path(key)
        if not path.exists() and not path.is_symlink():
            return None
        return self.read(path)

    def put(self, entry: CacheEntry) -> Path:
        """Store `entry` atomically. ValueError when it would not read back as valid (too
        large, or a redacted reply that no longer parses); OSError when it cannot be written."""
        path = self.path(entry.key)
        text = entry.model_dump_json(indent=2)
        if len(text.encode()) > MAX_ENTRY_BYTES:
            raise DocumentError(f"the entry is larger than {MAX_ENTRY_BYTES // 2**20} MiB")
        check_entry(text)  # what is written is what `read` accepts
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    def entries(self) -> Iterator[CacheEntry]:
        """Every valid entry, in key order; an unusable file is skipped with a warning."""
        if not self.root.is_dir():
            return
        for path in sorted(self.root.glob("*/*.json")):
            if path.name.startswith("."):  # a temporary file of a write in progress
                continue
            try:
                yield self.read(path)
            except CacheEntryError as exc:
                logger.warning("skipping the cache entry %s: %s", exc.path, exc)


class CachedProvider:
    """A VLM provider behind the cache: a hit costs nothing and makes no HTTP request.

    A stored entry that is unusable, or made for another request, is a miss with a warning
    naming its file; an answer that cannot be stored is still returned, with a warning.
    """

    def __init__(self, inner: ChatProvider, cache: AnswerCache) -> None:
        self.inner = inner
        self.cache = cache

    @property
    def name(self) -> str:
        return self.inner.name

    def _mismatch(self, entry: CacheEntry, request: CostRequest) -> str | None:
        if (entry.provider, entry.model) != (self.inner.kind, self.inner.model):
            return f"an answer of {entry.provider}:{entry.model}"
        if (entry.prompt, entry.sample) != (request.prompt, request.sample):
            return "an answer to another prompt or sample"
        if entry.image_sha256 != request.image_sha256:
            return "an answer about another image"
        if tuple(sorted(entry.costs)) != tuple(sorted(request.numbers)):
            return "an answer rating other objects"
        return None

    def _lookup(self, key: str, request: CostRequest) -> tuple[CacheEntry | None, str | None]:
        """(the usable entry, or None) and a warning when a stored one was not usable."""
        try:
            entry = self.cache.get(key)
        except CacheEntryError as exc:
            return None, f"ignored the cache entry {exc.path} ({exc}); asking {self.name} again"
        if entry is None:
            return None, None
        problem = self._mismatch(entry, request)
        if problem is not None:
            path = self.cache.path(key)
            return None, f"ignored the cache entry {path} ({problem}); asking {self.name} again"
        return entry, None

    def rate(self, request: CostRequest) -> CostAnswer:
        key = cache_key(
            self.inner.kind, self.inner.model, request.prompt, request.image, request.sample
        )
        entry, warning = self._lookup(key, request)
        if warning is not None:  # logged now too: the request that follows may fail
            logger.warning("%s", warning)
        if entry is not None:
            logger.info("%s: cache hit %s (sample %d)", self.name, key[:12], request.sample)
            return CostAnswer(
                provider=self.name,
                costs=dict(entry.costs),
                raw=tuple(entry.raw),
                latency_s=entry.latency_s,
                input_tokens=entry.input_tokens,
                output_tokens=entry.output_tokens,
                attempts=0,
                cached=True,
            )
        answer = self.inner.rate(request)
        notes = [warning] if warning else []
        try:
            self.cache.put(self._entry(key, request, answer))
        except (OSError, ValueError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            notes.append(f"the answer was not cached in {self.cache.path(key)} ({reason})")
        if notes:
            answer = replace(answer, warnings=(*answer.warnings, *notes))
        return answer

    def _entry(self, key: str, request: CostRequest, answer: CostAnswer) -> CacheEntry:
        return CacheEntry(
            key=key,
            provider=self.inner.kind,
            model=self.inner.model,
            sample=request.sample,
            prompt=request.prompt,
            prompt_sha256=request.prompt_sha256,
            image_sha256=request.image_sha256,
            media_type=request.media_type,
            labels={o.number: o.label for o in request.objects},
            raw=[redact(r) for r in answer.raw],  # the provider removed its key already
            costs=dict(answer.costs),
            latency_s=answer.latency_s,
            input_tokens=answer.input_tokens,
            output_tokens=answer.output_tokens,
            attempts=answer.attempts,
            created_utc=datetime.now(UTC).isoformat(timespec="seconds"),
        )
