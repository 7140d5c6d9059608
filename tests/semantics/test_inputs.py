"""User inputs of the cost stage: --costs strings, prompt templates, manual and replay files,
retry headers and backoff."""

from __future__ import annotations

import email.utils
import json
import time

import numpy as np
import pytest
from fake_vlm import png_bytes

from impact.errors import InputError
from impact.semantics.config import CostConfig
from impact.semantics.errors import CostInputError, redact
from impact.semantics.manual import ManualProvider
from impact.semantics.model import CostRequest, RatedObject
from impact.semantics.offline import OfflineProvider
from impact.semantics.prompt import (
    DEFAULT_TEMPLATE,
    PLACEHOLDER,
    load_template,
    render_prompt,
    repair_message,
)
from impact.semantics.providers import make_provider, parse_costs_option
from impact.semantics.replay import ReplayProvider
from impact.semantics.retry import backoff_wait_s, retry_after_seconds


@pytest.fixture()
def request2() -> CostRequest:
    objects = (RatedObject(1, "glass", "wine glass"), RatedObject(2, "box", "cardboard box"))
    return CostRequest("(1) wine glass\n(2) cardboard box", png_bytes(), "image/png", objects)


# -- --costs --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "kind", "argument"),
    [
        ("offline", "offline", ""),
        ("openai", "openai", ""),
        ("openai:gpt-4o", "openai", "gpt-4o"),
        ("anthropic:claude-sonnet-4-5", "anthropic", "claude-sonnet-4-5"),
        ("ollama:llava:13b", "ollama", "llava:13b"),
        ("manual:costs.yaml", "manual", "costs.yaml"),
        ("replay:run.json", "replay", "run.json"),
    ],
)
def test_costs_option_forms(text, kind, argument):
    choice = parse_costs_option(text)
    assert (choice.kind, choice.argument) == (kind, argument)


@pytest.mark.parametrize("text", ["gpt-4o", "offline:x", "manual", "replay:", "", "vlm:foo"])
def test_bad_costs_option_is_bad_input(text):
    with pytest.raises(InputError, match="--costs"):
        parse_costs_option(text)


def test_offline_is_the_default_and_needs_nothing():
    assert isinstance(make_provider("offline"), OfflineProvider)


# -- prompt ---------------------------------------------------------------------------------
def test_default_prompt_asks_for_what_the_issue_lists():
    text = DEFAULT_TEMPLATE.lower()
    for phrase in (
        "any part of the arm", "0 to 10", "material", "structural integrity", "tip over",
        "roll", "chain reactions", "proximity", "liquids", "height", "one json object",
    ):  # fmt: skip
        assert phrase in text, phrase
    assert DEFAULT_TEMPLATE.count(PLACEHOLDER) == 1
    prompt = render_prompt(DEFAULT_TEMPLATE, "(1) wine glass")
    assert "(1) wine glass" in prompt and PLACEHOLDER not in prompt
    assert '{"1": 4, "2": 9}' in prompt  # other braces stay literal


def test_user_template(tmp_path):
    path = tmp_path / "prompt.txt"
    path.write_text('Rate {object_list} as {"n": cost}.')
    assert render_prompt(load_template(path), "(1) a") == 'Rate (1) a as {"n": cost}.'
    path.write_text("no placeholder here")
    with pytest.raises(CostInputError, match="no \\{object_list\\} placeholder"):
        load_template(path)
    with pytest.raises(CostInputError, match="cannot read"):
        load_template(tmp_path / "missing.txt")


def test_repair_message_quotes_the_error():
    text = repair_message("missing objects 3", [1, 2, 3])
    assert text.startswith("Your answer could not be used: missing objects 3")
    assert '"1", "2", "3"' in text


# -- manual ---------------------------------------------------------------------------------
def test_manual_costs_by_name(tmp_path, request2):
    path = tmp_path / "costs.yaml"
    path.write_text("glass: 9\nbox: 2\nmug: -1\n")
    answer = ManualProvider(path).rate(request2)
    assert answer.costs == {1: 9, 2: 2}
    assert answer.provider == f"manual:{path}"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("glass: 9\n", "no cost for box"),
        ("glass: 9\nbox: 2\nvase: 3\n", "the scene has no object vase"),
        ("glass: 9\nbox: 11\n", "cost of 'box' is 11"),
        ("glass: 9\nbox: high\n", "cost of 'box' is 'high'"),
        ("glass: 9\nglass: 8\nbox: 1\n", "appears twice"),
        ("- glass\n", "expected a mapping"),
        ("glass: [9\n", "not valid YAML"),
        ("glass: -1\nbox: 2\n", "glass is not the target"),
    ],
)
def test_bad_manual_file_is_bad_input(tmp_path, request2, text, message):
    path = tmp_path / "costs.yaml"
    path.write_text(text)
    with pytest.raises(CostInputError) as err:
        ManualProvider(path).rate(request2)
    assert message in str(err.value) and str(path) in str(err.value)


def test_unreadable_manual_or_replay_file(tmp_path):
    with pytest.raises(CostInputError, match="cannot read"):
        make_provider(f"manual:{tmp_path / 'none.yaml'}")
    with pytest.raises(CostInputError, match="cannot read"):
        make_provider(f"replay:{tmp_path / 'none.json'}")


# -- replay ---------------------------------------------------------------------------------
def replay_file(tmp_path, request2, entries):
    base = {
        "provider": "openai",
        "model": "gpt-4o",
        "sample": 0,
        "prompt_sha256": request2.prompt_sha256,
        "image_sha256": request2.image_sha256,
        "labels": {"1": "wine glass", "2": "cardboard box"},
        "raw": ['{"1": 8, "2": 3}'],
        "costs": {"1": 8, "2": 3},
    }
    recorded = [{**base, **e} for e in entries]
    for entry, e in zip(recorded, entries, strict=True):
        if "costs" in e and "raw" not in e:  # the reply the costs were parsed from
            entry["raw"] = [json.dumps(e["costs"])]
    path = tmp_path / "replay.json"
    path.write_text(json.dumps({"format": "impact-replay/1", "entries": recorded}))
    return path


def test_replay_matches_prompt_and_sample(tmp_path, request2):
    path = replay_file(tmp_path, request2, [{}, {"sample": 1, "costs": {"1": 9, "2": 2}}])
    provider = ReplayProvider(path)
    assert provider.rate(request2).costs == {1: 8, 2: 3}
    second = CostRequest(**{**request2.__dict__, "sample": 1})
    assert provider.rate(second).costs == {1: 9, 2: 2}
    third = CostRequest(**{**request2.__dict__, "sample": 2})
    with pytest.raises(CostInputError, match="recorded samples: 0, 1"):
        provider.rate(third)


def test_replay_warns_when_the_image_differs(tmp_path, request2):
    path = replay_file(tmp_path, request2, [{"image_sha256": "0" * 64}])
    answer = ReplayProvider(path).rate(request2)
    assert answer.costs == {1: 8, 2: 3}
    assert any("image differs" in w for w in answer.warnings)


def test_replay_errors(tmp_path, request2):
    other = CostRequest(**{**request2.__dict__, "prompt": "another prompt"})
    with pytest.raises(CostInputError, match="no recorded answer for this prompt"):
        ReplayProvider(replay_file(tmp_path, request2, [{}])).rate(other)
    two = replay_file(tmp_path, request2, [{}, {"provider": "anthropic", "model": "claude"}])
    with pytest.raises(CostInputError, match="several models"):
        ReplayProvider(two).rate(request2)
    (tmp_path / "bad.json").write_text('{"entries": [{"provider": "openai"}]}')
    with pytest.raises(CostInputError, match="not a replay file"):
        ReplayProvider(tmp_path / "bad.json")


# -- retries --------------------------------------------------------------------------------
def test_retry_after_header_forms():
    assert retry_after_seconds({"Retry-After": "2"}) == 2.0
    assert retry_after_seconds({"retry-after-ms": "250", "retry-after": "9"}) == 0.25
    future = email.utils.formatdate(time.time() + 30, usegmt=True)
    assert 25 < retry_after_seconds({"retry-after": future}) <= 30
    assert retry_after_seconds({"retry-after": "soon"}) is None
    assert retry_after_seconds({}) is None


def test_backoff_doubles_up_to_the_cap_with_bounded_jitter():
    config = CostConfig(backoff_initial_s=1.0, backoff_max_s=5.0, backoff_jitter_s=0.5)
    rng = np.random.default_rng(3)
    waits = [backoff_wait_s(a, config, rng) for a in (1, 2, 3, 4, 5)]
    for wait, base in zip(waits, (1, 2, 4, 5, 5), strict=True):
        assert base <= wait <= base + 0.5


def test_config_validates_units():
    with pytest.raises(ValueError):
        CostConfig(timeout_s=0)
    with pytest.raises(ValueError):
        CostConfig(backoff_initial_s=10, backoff_max_s=1)
    with pytest.raises(ValueError):
        CostConfig(unknown_field=1)


def test_redact():
    assert redact("key sk-123 seen", ("sk-123", "")) == "key *** seen"


@pytest.mark.parametrize(
    ("text", "clean"),
    [
        ("credentials seen: Bearer abc.DEF-123_x", "credentials seen: Bearer ***"),
        ("Authorization: Bearer abc.DEF-123_x", "Authorization: ***"),
        ('{"x-api-key": "k-9876543"}', '{"x-api-key": "***"}'),
        ("x-api-key: k-9876543, next", "x-api-key: ***, next"),
        ("GET /v1?api_key=k-9876543&b=1", "GET /v1?api_key=***&b=1"),
        ('{"1": 9, "2": 3} the bearer of bad news', '{"1": 9, "2": 3} the bearer of bad news'),
    ],
)
def test_redact_quoted_credentials_without_knowing_them(text, clean):
    assert redact(text) == clean


@pytest.mark.parametrize(
    ("text", "message"),
    [("[" * 1200, "nested too deeply to read"), ("a:\n" + "  - " * 3000 + "x", "too deeply")],
)
def test_deeply_nested_manual_file_is_bad_input(tmp_path, text, message):
    path = tmp_path / "costs.yaml"
    path.write_text(text)
    with pytest.raises(CostInputError, match=message):
        ManualProvider(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("? [1, 2]\n: 3\n", "a key must be plain text"),
        ("chips: 2021-02-30\n", "a value YAML cannot read"),
        ("chips: !!timestamp null\n", "a value YAML cannot read"),
        ("chips: " + "9" * 5000 + "\n", "an integer too long to read"),
        ("a: &a [1, 1, 1, 1, 1, 1, 1, 1]\nchips: [*a, *a, *a, *a, *a, *a, *a, *a]\n", "not an"),
    ],
)
def test_yaml_that_pyyaml_chokes_on_is_one_line(tmp_path, text, message):
    path = tmp_path / "costs.yaml"
    path.write_text(text)
    with pytest.raises(CostInputError, match=message) as info:
        ManualProvider(path)
    assert "\n" not in str(info.value) and len(str(info.value)) < 400


def test_manual_file_that_is_a_folder_is_bad_input(tmp_path):
    with pytest.raises(CostInputError, match="is a folder, not a file"):
        ManualProvider(tmp_path)
