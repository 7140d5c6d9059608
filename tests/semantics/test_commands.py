"""`impact costs` and `impact export-replay` as a user runs them, registered on a fresh app."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from fake_vlm import FAKE_OPENAI_KEY, Reply, answer_every_object
from typer.testing import CliRunner


def run(app, *args: str):
    return CliRunner().invoke(app, list(args))


def test_costs_json_is_one_object_keyed_by_name(app):
    result = run(app, "costs", "pitcher_mug", "--json")
    assert result.exit_code == 0, result.stderr
    out = json.loads(result.stdout)
    assert set(out) == {"scene", "provider", "costs", "reference", "warnings"}
    assert out["scene"] == "pitcher_mug" and out["provider"] == "offline"
    assert out["costs"]["mug"] == -1 and out["reference"]["mug"] == -1
    assert set(out["costs"]) == set(out["reference"])
    assert "warning: offline" in result.stderr


def test_costs_table_shows_reference_and_agreement(app, tmp_path):
    image = tmp_path / "marked.png"
    result = run(app, "costs", "pitcher_mug", "--image-out", str(image))
    assert result.exit_code == 0, result.stderr
    assert "bowl_stack" in result.stdout and "reference" in result.stdout
    assert "agreement over 7 objects: MAE" in result.stdout and "Spearman" in result.stdout
    assert image.stat().st_size > 1000


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--costs", "gpt-4o"), "error: --costs 'gpt-4o': expected offline, openai[:MODEL]"),
        (("--costs", "manual:/no/such.yaml"), "error: manual:/no/such.yaml: cannot read"),
        (("--prompt", "/no/such.txt"), "error: --prompt /no/such.txt: cannot read"),
        (("--fallback", "maybe"), "error: --fallback 'maybe'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(app, args, message):
    result = run(app, "costs", "pitcher_mug", *args)
    assert result.exit_code == 2
    assert result.stderr.strip().startswith(message)
    assert len(result.stderr.strip().splitlines()) == 1


def test_missing_key_is_one_line_naming_the_variable(app, monkeypatch):
    pytest.importorskip("openai")
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    result = run(app, "costs", "pitcher_mug", "--costs", "openai:gpt-4o")
    assert result.exit_code == 2
    assert "OPENAI_API_KEY" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_openai_run_is_cached_exported_and_replayed(app, vlm_server, fake_keys, tmp_path):
    pytest.importorskip("openai")
    cache = tmp_path / "cache"
    vlm_server.push(Reply(answer_every_object(lambda n: (2 * n) % 11)))
    common = ("--costs", "openai:gpt-4o", "--base-url", vlm_server.url + "/v1", "--json")
    first = run(app, "costs", "pitcher_mug", *common, "--cache", str(cache))
    assert first.exit_code == 0, first.stderr
    costs = json.loads(first.stdout)["costs"]
    assert costs["mug"] == -1
    assert sorted(c for c in costs.values() if c >= 0) == sorted((2 * n) % 11 for n in range(1, 8))
    again = run(app, "costs", "pitcher_mug", *common, "--cache", str(cache))
    assert again.exit_code == 0 and json.loads(again.stdout)["costs"] == costs
    assert len(vlm_server.received) == 1  # the rerun paid nothing

    replay = tmp_path / "replay.json"
    exported = run(app, "export-replay", "--cache", str(cache), "--out", str(replay))
    assert exported.exit_code == 0 and "wrote 1 answer" in exported.stdout
    replayed = run(app, "costs", "pitcher_mug", "--costs", f"replay:{replay}", "--json")
    assert replayed.exit_code == 0, replayed.stderr
    assert json.loads(replayed.stdout)["costs"] == costs
    assert len(vlm_server.received) == 1

    for path in tmp_path.rglob("*"):
        if path.is_file():
            assert FAKE_OPENAI_KEY.encode() not in path.read_bytes()


def test_invalid_answers_are_a_run_failure_exit_1(app, vlm_server, fake_keys, tmp_path):
    pytest.importorskip("openai")
    vlm_server.push(Reply("not json"), Reply("still not json"))
    args = ("costs", "pitcher_mug", "--costs", "openai", "--base-url", vlm_server.url + "/v1")
    result = run(app, *args, "--no-cache")
    assert result.exit_code == 1
    assert result.stderr.strip().startswith("error: openai:gpt-4o: invalid answer after a repair")
    assert len(result.stderr.strip().splitlines()) == 1


def test_fallback_offline_keeps_the_run_going(app, vlm_server, fake_keys):
    pytest.importorskip("openai")
    vlm_server.push(Reply("not json"), Reply("still not json"))
    args = ("costs", "pitcher_mug", "--costs", "openai", "--base-url", vlm_server.url + "/v1")
    result = run(app, *args, "--no-cache", "--fallback", "offline", "--json")
    assert result.exit_code == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["provider"] == "offline (fallback from openai:gpt-4o)"
    assert any("--fallback offline" in w for w in out["warnings"])


def test_export_replay_with_an_empty_cache_is_bad_input(app, tmp_path):
    result = run(app, "export-replay", "--cache", str(tmp_path), "--out", str(tmp_path / "r"))
    assert result.exit_code == 2 and "no cached answers" in result.stderr


# -- issue 12: outputs, seeds and answers that broke the commands --------------------------
def one_line_exit_2(result, *needles: str) -> None:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    for needle in needles:
        assert needle in lines[0], lines[0]


UNWRITABLE = Path("/sys")  # a folder not writable even for root (sysfs)


def bad_image_outputs(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    (tmp_path / "a_folder.png").mkdir()
    (tmp_path / "a_file").write_text("x")
    return {
        "txt": (tmp_path / "x.txt", "expected a .png, .jpg or .jpeg file, got '.txt'"),
        "no suffix": (tmp_path / "x", "got no suffix"),
        "missing folder": (tmp_path / "none" / "x.png", "does not exist"),
        "folder is a file": (tmp_path / "a_file" / "x.png", "is not a folder"),
        "a folder": (tmp_path / "a_folder.png", "is a folder; give a file name"),
        "unwritable": (UNWRITABLE / "x.png", "cannot be written"),
    }


@pytest.mark.parametrize(
    "case", ["txt", "no suffix", "missing folder", "folder is a file", "a folder", "unwritable"]
)
def test_bad_image_out_is_one_line_before_any_request(app, vlm_server, fake_keys, tmp_path, case):
    pytest.importorskip("openai")
    path, message = bad_image_outputs(tmp_path)[case]
    if case == "unwritable" and not Path("/sys").is_dir():
        pytest.skip("needs /sys (Linux)")
    vlm_server.push(Reply(answer_every_object()))
    args = ("--costs", "openai", "--base-url", vlm_server.url + "/v1", "--no-cache")
    result = run(app, "costs", "pitcher_mug", *args, "--image-out", str(path))
    one_line_exit_2(result, f"--image-out {path}: ", message)
    assert vlm_server.received == []  # nothing paid for


def test_image_out_replaces_an_existing_file_whole(app, tmp_path):
    image = tmp_path / "marked.jpg"
    image.write_bytes(b"old")
    result = run(app, "costs", "pitcher_mug", "--image-out", str(image))
    assert result.exit_code == 0, result.stderr
    assert image.read_bytes()[:3] == b"\xff\xd8\xff"  # a JPEG now
    assert [p.name for p in tmp_path.iterdir()] == ["marked.jpg"]  # no temporary file left


@pytest.mark.parametrize("case", ["a folder", "missing folder", "unwritable"])
def test_bad_export_out_is_one_line_exit_2(app, tmp_path, case):
    out = {
        "a folder": tmp_path,
        "missing folder": tmp_path / "none" / "replay.json",
        "unwritable": UNWRITABLE / "replay.json",
    }[case]
    if case == "unwritable" and not Path("/sys").is_dir():
        pytest.skip("needs /sys (Linux)")
    result = run(app, "export-replay", "--cache", str(tmp_path / "cache"), "--out", str(out))
    one_line_exit_2(result, f"--out {out}: ")


def test_export_with_nothing_to_write_keeps_the_existing_file(app, vlm_server, fake_keys, tmp_path):
    pytest.importorskip("openai")
    cache, replay = tmp_path / "cache", tmp_path / "replay.json"
    replay.write_text("my earlier export\n")
    vlm_server.push(Reply(answer_every_object()))
    args = ("--costs", "openai", "--base-url", vlm_server.url + "/v1", "--cache", str(cache))
    assert run(app, "costs", "pitcher_mug", *args).exit_code == 0
    result = run(
        app, "export-replay", "--cache", str(cache), "--out", str(replay),
        "--provider", "anthropic:claude",
    )  # fmt: skip
    one_line_exit_2(result, "--provider anthropic:claude: no cached answers of that provider")
    assert replay.read_text() == "my earlier export\n"


def test_negative_seed_is_one_line_exit_2():
    result = subprocess.run(
        [sys.executable, "-m", "impact.cli", "costs", "pitcher_mug", "--seed", "-1"],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "costs: Invalid value for '--seed'" in lines[0]


def test_deeply_nested_answer_falls_back_offline(app, vlm_server, fake_keys):
    pytest.importorskip("openai")
    vlm_server.push(Reply("[" * 100_000), Reply("[" * 100_000))
    args = ("costs", "pitcher_mug", "--costs", "openai", "--base-url", vlm_server.url + "/v1")
    result = run(app, *args, "--no-cache", "--fallback", "offline", "--json")
    assert result.exit_code == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["provider"] == "offline (fallback from openai:gpt-4o)"
    assert any("nested too deeply" in w for w in out["warnings"])
