"""Servers that misbehave (issue 12): echoing the key, trickling bytes, HTML or deeply nested
bodies, answers nested 100000 deep; and the retry log's attempt count. Real SDKs against a
real HTTP server on 127.0.0.1."""

from __future__ import annotations

import logging
import time

import pytest
from fake_vlm import FAKE_ANTHROPIC_KEY, FAKE_OPENAI_KEY, Reply
from test_vlm_http import GOOD, GOOD_COSTS, PROVIDERS
from typer.testing import CliRunner

from impact.semantics.cache import AnswerCache, CachedProvider, CacheEntry, cache_key
from impact.semantics.config import CostConfig
from impact.semantics.errors import CostError
from impact.semantics.model import CostRequest
from impact.semantics.offline import OfflineProvider
from impact.semantics.rating import rate_request
from impact.semantics.replay import ReplayProvider, export_replay
from impact.semantics.retry import Transient, call_with_retries

FAKE_OLLAMA_KEY = "ollama-test-FAKE-5be1c07d"
KEYS = {"openai": FAKE_OPENAI_KEY, "anthropic": FAKE_ANTHROPIC_KEY, "ollama": FAKE_OLLAMA_KEY}
PROTOCOLS = {
    "openai": "an OpenAI-compatible API",
    "anthropic": "the Anthropic Messages API",
    "ollama": "the Ollama API",
}


@pytest.fixture()
def all_keys(fake_keys, monkeypatch):
    monkeypatch.setenv("OLLAMA_API_KEY", FAKE_OLLAMA_KEY)  # the ollama client sends it


def sample(request: CostRequest, k: int) -> CostRequest:
    return CostRequest(**{**request.__dict__, "sample": k})


# -- defect 2: a server that echoes the key ---------------------------------------------------
@pytest.mark.parametrize("kind", ["openai", "anthropic", "ollama"])
def test_echoed_key_reaches_no_file_log_or_message(
    vlm_server, all_keys, request3, tmp_path, caplog, kind
):
    caplog.set_level(logging.DEBUG)  # the SDKs and httpcore log response headers at DEBUG
    key = KEYS[kind]
    provider = CachedProvider(PROVIDERS[kind](vlm_server), AnswerCache(tmp_path / "cache"))
    vlm_server.push(Reply(GOOD, echo=True))  # valid, the key in its prose and a header
    answer = provider.rate(request3)
    assert answer.costs == GOOD_COSTS
    (raw,) = answer.raw
    assert raw.startswith(f"{GOOD} (credentials seen: ") and raw.endswith("***)")
    # an invalid answer holding the key, twice: the error and the log quote the answer
    bad = "no JSON here"
    vlm_server.push(Reply(bad, echo=True), Reply(bad, echo=True))
    with pytest.raises(CostError) as err:
        provider.rate(sample(request3, 1))
    assert "invalid answer after a repair request" in str(err.value)
    assert "***" in str(err.value)
    replay = tmp_path / "replay.json"
    assert export_replay(AnswerCache(tmp_path / "cache"), replay) == 1
    assert ReplayProvider(replay).rate(request3).costs == GOOD_COSTS
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert {p.suffix for p in written} == {".json"} and len(written) == 2
    assert len(vlm_server.received) == 3
    for path in written:
        assert key.encode() not in path.read_bytes(), path
    assert key not in str(err.value)
    assert key not in caplog.text
    assert "x-echo" in caplog.text  # the header was logged, redacted


def test_export_redacts_a_key_an_older_version_cached(app, fake_keys, request3, tmp_path):
    # an entry as the version before the fix stored it: the echoed key in the raw reply
    key = cache_key("openai", "gpt-4o", request3.prompt, request3.image, 0)
    old = CacheEntry(
        key=key,
        provider="openai",
        model="gpt-4o",
        sample=0,
        prompt=request3.prompt,
        prompt_sha256=request3.prompt_sha256,
        image_sha256=request3.image_sha256,
        media_type=request3.media_type,
        labels={o.number: o.label for o in request3.objects},
        raw=[f"{GOOD} (credentials seen: {FAKE_OPENAI_KEY})"],
        costs=GOOD_COSTS,
        latency_s=0.5,
        input_tokens=100,
        output_tokens=10,
        attempts=1,
        created_utc="2025-01-01T00:00:00+00:00",
    )
    AnswerCache(tmp_path / "cache").put(old)
    assert FAKE_OPENAI_KEY.encode() in AnswerCache(tmp_path / "cache").path(key).read_bytes()
    out = tmp_path / "replay.json"
    result = CliRunner().invoke(
        app, ["export-replay", "--cache", str(tmp_path / "cache"), "--out", str(out)]
    )
    assert result.exit_code == 0, result.stderr
    assert FAKE_OPENAI_KEY.encode() not in out.read_bytes()
    assert ReplayProvider(out).rate(request3).costs == GOOD_COSTS


# -- defect 7: the timeout is a total deadline ------------------------------------------------
@pytest.mark.parametrize(
    ("kind", "headers_too"),
    [("openai", False), ("anthropic", False), ("ollama", False), ("openai", True)],
)
def test_trickling_server_is_cut_off_at_the_total_deadline(
    vlm_server, all_keys, request3, kind, headers_too
):
    # a byte every 0.2 s of a ~300-byte reply: a minute of trickle; each read alone is fast
    vlm_server.push(Reply(GOOD, trickle_s=0.2, trickle_headers=headers_too))
    started = time.monotonic()
    with pytest.raises(CostError, match=r"no answer within 1 s \(timeout_s\), 1 attempt"):
        PROVIDERS[kind](vlm_server, timeout_s=1.0).rate(request3)
    assert time.monotonic() - started < 5.0  # a correctness bound: was 8-20 s before
    assert len(vlm_server.received) == 1  # a timeout is not retried by default


def test_retry_log_counts_attempts_up_to_the_total(caplog):
    caplog.set_level(logging.WARNING, logger="impact.semantics.retry")
    config = CostConfig(max_attempts=3, backoff_initial_s=0, backoff_max_s=0, backoff_jitter_s=0)

    def fail():
        raise ConnectionError("down")

    with pytest.raises(Exception) as failed:
        call_with_retries(fail, lambda e: Transient("HTTP 500"), config, "t", sleep=lambda s: None)
    assert failed.value.attempts == 3
    assert caplog.messages == [
        "t: HTTP 500 on attempt 1 of 3; retrying in 0.00 s",
        "t: HTTP 500 on attempt 2 of 3; retrying in 0.00 s",
    ]  # the third failure is the last: no "retrying", never "attempt 4 of 3"


# -- defect 6: deeply nested answers, bodies that are not the protocol -----------------------
NESTED = {
    "lists": "[" * 100_000,
    "objects": '{"a":' * 15_000 + "1" + "}" * 15_000,
}


@pytest.mark.parametrize(
    ("kind", "shape"),
    [("openai", "lists"), ("openai", "objects"), ("anthropic", "lists"), ("ollama", "objects")],
)
def test_deeply_nested_answer_is_a_provider_failure(vlm_server, fake_keys, request3, kind, shape):
    vlm_server.push(Reply(NESTED[shape]), Reply(NESTED[shape]))
    with pytest.raises(CostError, match="nested too deeply"):
        PROVIDERS[kind](vlm_server).rate(request3)
    vlm_server.push(Reply(NESTED[shape]), Reply(NESTED[shape]))
    provider = PROVIDERS[kind](vlm_server)
    rated = rate_request(request3, provider, provider.config, fallback=OfflineProvider())
    assert rated.provider == f"offline (fallback from {provider.name})"
    assert len(vlm_server.received) == 4


BODIES = {
    "html": (b"<html><body><h1>Welcome to nginx!</h1></body></html>", "text/html"),
    "empty object": (b"{}", "application/json"),
    "nested": (b"[" * 100_000, "application/json"),
}


@pytest.mark.parametrize("kind", ["openai", "anthropic", "ollama"])
@pytest.mark.parametrize("body", list(BODIES))
def test_a_body_that_is_not_the_api_says_so(vlm_server, fake_keys, request3, kind, body):
    data, content_type = BODIES[body]
    vlm_server.push(Reply(body=data, content_type=content_type))
    provider = PROVIDERS[kind](vlm_server)
    with pytest.raises(CostError) as err:
        provider.rate(request3)
    message = str(err.value)
    assert f"did not answer as {PROTOCOLS[kind]}" in message and "check --base-url" in message
    assert "attribute" not in message and "NoneType" not in message
    assert len(vlm_server.received) == 1  # not retried: the server is the wrong one
    vlm_server.push(Reply(body=data, content_type=content_type))
    rated = rate_request(request3, provider, provider.config, fallback=OfflineProvider())
    assert rated.provider == f"offline (fallback from {provider.name})"
