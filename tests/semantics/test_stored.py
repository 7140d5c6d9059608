"""Cache entries and replay files are read back as strictly as a fresh answer (issue 12): a
bad cache entry is a miss with a warning naming its file, a bad replay file one line and
exit 2. Files damaged the ways files get damaged: edited, truncated, a folder, huge, nested."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from fake_vlm import FAKE_OPENAI_KEY, FakeVLMServer, Reply, answer_every_object
from test_vlm_http import GOOD, GOOD_COSTS, cached
from typer.testing import CliRunner

from impact.semantics.cache import MAX_ENTRY_BYTES, AnswerCache
from impact.semantics.model import CostRequest
from impact.semantics.replay import MAX_REPLAY_BYTES

OTHER = '{"1": 1, "2": 1, "3": 1}'


def run(app, *args: str):
    return CliRunner().invoke(app, list(args))


def at_sample(request: CostRequest, k: int) -> CostRequest:
    return CostRequest(**{**request.__dict__, "sample": k})


def one_entry(root: Path) -> Path:
    (path,) = [p for p in root.rglob("*.json") if not p.name.startswith(".")]
    return path


def edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def tampered_costs(data: dict) -> None:
    data["costs"]["1"], data["costs"]["2"] = 42, -5


@pytest.fixture(scope="module")
def recording(app, tmp_path_factory) -> Path:
    """A real (fake-server) run of pitcher_mug, made once: its `cache` folder and the
    `replay.json` exported from it."""
    pytest.importorskip("openai")
    root = tmp_path_factory.mktemp("recording")
    server = FakeVLMServer()
    try:
        with pytest.MonkeyPatch.context() as env:
            env.setenv("OPENAI_API_KEY", FAKE_OPENAI_KEY)
            server.push(Reply(answer_every_object(lambda n: n % 5)))
            args = ("costs", "pitcher_mug", "--costs", "openai", "--base-url", server.url + "/v1")
            assert run(app, *args, "--cache", str(root / "cache")).exit_code == 0
            replay = root / "replay.json"
            exported = run(
                app, "export-replay", "--cache", str(root / "cache"), "--out", str(replay)
            )
            assert exported.exit_code == 0
    finally:
        server.close()
    return root


# -- the cache --------------------------------------------------------------------------------
def test_tampered_cache_entry_is_asked_again_with_a_warning(
    app, recording, vlm_server, fake_keys, tmp_path
):
    cache = shutil.copytree(recording / "cache", tmp_path / "cache")
    entry = one_entry(cache)
    edit(entry, tampered_costs)
    vlm_server.push(Reply(answer_every_object(lambda n: 3)))
    args = ("costs", "pitcher_mug", "--costs", "openai", "--base-url", vlm_server.url + "/v1")
    again = run(app, *args, "--cache", str(cache), "--json")
    assert again.exit_code == 0, again.stderr
    costs = json.loads(again.stdout)["costs"]
    assert sorted(set(costs.values())) == [-1, 3]  # asked again: the fresh answer, no 42
    assert len(vlm_server.received) == 1
    assert f"ignored the cache entry {entry}" in again.stderr
    assert "cost of object 1 is 42, outside 0..10" in again.stderr
    assert json.loads(entry.read_text())["costs"]["1"] == 3  # replaced by the fresh answer


def _not_json(path: Path) -> None:
    path.write_text(path.read_text()[:40])


def _folder(path: Path) -> None:
    path.unlink()
    path.mkdir()


def _huge(path: Path) -> None:
    with path.open("r+b") as f:
        f.truncate(MAX_ENTRY_BYTES + 1)  # sparse: no time to write


def _nested(path: Path) -> None:
    path.write_text("[" * 100_000)


def _bool_cost(path: Path) -> None:
    edit(path, lambda d: d["costs"].update({"1": True}))


def _raw_disagrees(path: Path) -> None:
    edit(path, lambda d: d.update(raw=['{"1": 0, "2": 0, "3": 0}']))


def _float_tokens(path: Path) -> None:
    edit(path, lambda d: d.update(input_tokens=1.5))


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (_not_json, "not valid JSON"),
        (_folder, "is a folder, not a file"),
        (_huge, "larger than the 4 MiB limit"),
        (_nested, "nested too deeply"),
        (_bool_cost, "costs.1: Input should be a valid integer"),
        (_raw_disagrees, "the costs differ from the recorded reply"),
        (_float_tokens, "input_tokens"),
    ],
)
def test_bad_cache_file_is_a_miss_naming_the_file(
    vlm_server, fake_keys, request3, tmp_path, caplog, damage, reason
):
    vlm_server.push(Reply(GOOD), Reply(OTHER))
    assert cached(vlm_server, tmp_path).rate(request3).costs == GOOD_COSTS
    entry = one_entry(tmp_path)
    damage(entry)
    answer = cached(vlm_server, tmp_path).rate(request3)
    assert answer.costs == {1: 1, 2: 1, 3: 1} and not answer.cached  # asked again
    assert len(vlm_server.received) == 2
    (warning, *rest) = answer.warnings
    assert warning.startswith(f"ignored the cache entry {entry} (") and reason in warning
    assert f"ignored the cache entry {entry}" in caplog.text  # said at once, too
    if damage is _folder:  # nothing can be stored there either: said, and the run goes on
        assert rest and rest[0].startswith(f"the answer was not cached in {entry}")
    else:
        assert AnswerCache(tmp_path).get(entry.stem).costs == {1: 1, 2: 1, 3: 1}


def test_entry_moved_to_another_address_is_a_miss(vlm_server, fake_keys, request3, tmp_path):
    vlm_server.push(Reply(GOOD), Reply(OTHER))
    cached(vlm_server, tmp_path).rate(request3)
    entry = one_entry(tmp_path)
    other = cached(vlm_server, tmp_path).rate(at_sample(request3, 1))
    assert other.costs == {1: 1, 2: 1, 3: 1}
    # copy sample 0's answer over sample 1's: valid on its own, but not this request's
    moved = next(p for p in tmp_path.rglob("*.json") if p != entry)
    moved.write_bytes(entry.read_bytes())
    vlm_server.push(Reply(OTHER))
    answer = cached(vlm_server, tmp_path).rate(at_sample(request3, 1))
    assert answer.costs == {1: 1, 2: 1, 3: 1} and len(vlm_server.received) == 3
    assert "the file's name is not the entry's key" in answer.warnings[0]


def test_export_skips_a_bad_entry_and_writes_the_good_ones(
    vlm_server, fake_keys, request3, tmp_path, caplog
):
    vlm_server.push(Reply(GOOD), Reply(OTHER))
    cache = tmp_path / "cache"
    cached(vlm_server, cache).rate(request3)
    good = one_entry(cache)
    cached(vlm_server, cache).rate(at_sample(request3, 1))
    bad = next(p for p in cache.rglob("*.json") if p != good)
    edit(bad, tampered_costs)
    assert [e.key for e in AnswerCache(cache).entries()] == [good.stem]
    assert f"skipping the cache entry {bad}" in caplog.text


# -- replay files -----------------------------------------------------------------------------
@pytest.fixture()
def recorded(recording, tmp_path) -> Path:
    path = tmp_path / "replay.json"
    path.write_bytes((recording / "replay.json").read_bytes())
    return path


def replay_run(app, path: Path):
    return run(app, "costs", "pitcher_mug", "--costs", f"replay:{path}", "--json")


def one_line_exit_2(result, *needles: str) -> None:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_replay_file_reproduces_the_run(app, recorded):
    result = replay_run(app, recorded)
    assert result.exit_code == 0, result.stderr
    assert set(json.loads(result.stdout)["costs"].values()) <= set(range(-1, 5))


def test_tampered_replay_file_is_one_line_exit_2(app, recorded):
    data = json.loads(recorded.read_text())
    data["entries"][0]["costs"]["1"], data["entries"][0]["costs"]["2"] = 42, -5
    recorded.write_text(json.dumps(data))
    one_line_exit_2(
        replay_run(app, recorded),
        f"replay:{recorded}: entry 0:",
        "cost of object 1 is 42, outside 0..10; cost of object 2 is -5, outside 0..10",
    )


def _entry(data: dict) -> dict:
    return data["entries"][0]


REPLAY_DAMAGE = {
    "not JSON": (lambda p: p.write_text('{"format": "impact-replay/1", "entr'), "not valid JSON"),
    "a folder": (lambda p: (p.unlink(), p.mkdir()), "is a folder, not a file"),
    "huge": (
        lambda p: os.truncate(p, MAX_REPLAY_BYTES + 1),
        "larger than the 128 MiB limit",
    ),
    "nested": (lambda p: p.write_text("[" * 100_000), "JSON nested too deeply"),
    "a list": (lambda p: p.write_text("[]"), "not a replay file"),
    "bool cost": (
        lambda p: edit(p, lambda d: _entry(d)["costs"].update({"1": True})),
        "entries.0.costs.1",
    ),
    "raw disagrees": (
        lambda p: edit(p, lambda d: _entry(d).update(raw=["{}"])),
        "entry 0: the recorded reply is not a valid answer",
    ),
    "negative sample": (
        lambda p: edit(p, lambda d: _entry(d).update(sample=-1)),
        "entries.0.sample",
    ),
    "another format": (
        lambda p: edit(p, lambda d: d.update(format="impact-replay/9")),
        "format 'impact-replay/9'",
    ),
    "an integer of 5,000 digits": (
        lambda p: p.write_text('{"format": ' + "9" * 5000 + "}"),
        "an integer too long to read",
    ),
    "a key twice": (
        lambda p: p.write_text('{"format": "impact-replay/1", "format": "x", "entries": []}'),
        "the key 'format' appears twice",
    ),
    "a pipe": (lambda p: (p.unlink(), os.mkfifo(p)), "not a regular file"),
}


@pytest.mark.parametrize("damage", list(REPLAY_DAMAGE))
def test_bad_replay_file_is_one_line_exit_2(app, recorded, damage):
    change, reason = REPLAY_DAMAGE[damage]
    change(recorded)
    one_line_exit_2(replay_run(app, recorded), f"replay:{recorded}: ", reason)


def test_replay_entries_that_disagree_for_one_prompt_are_refused(app, recorded):
    data = json.loads(recorded.read_text())
    twin = json.loads(json.dumps(_entry(data)))
    answer = json.loads(twin["raw"][-1])
    answer["1"] = (answer["1"] + 1) % 11  # another valid answer to the same prompt
    twin["raw"][-1] = json.dumps(answer)
    twin["costs"]["1"] = answer["1"]
    data["entries"].append(twin)
    recorded.write_text(json.dumps(data))
    one_line_exit_2(replay_run(app, recorded), "disagree on the costs; keep one")
