"""Bad input at the command line (issue 12): one line naming what is wrong, exit 2, no
traceback, and nothing already written is lost."""

from __future__ import annotations

import pytest

SCENE = """\
name: tiny
description: A mug beside a glass.
target: mug
unsafe: [glass]
objects:
  - {name: mug, asset: mug, xy: [0.6, 0.0], reference_cost: -1}
  - {name: glass, asset: wine_glass, xy: [0.5, 0.2], reference_cost: 9, label: LABEL}
"""


def one_error_line(result) -> str:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    return lines[0]


def test_scene_markup_is_printed_literally(impact, tmp_path, monkeypatch):
    monkeypatch.setenv("COLUMNS", "300")  # rich's width: the table on one line a row
    path = tmp_path / "markup.yaml"
    path.write_text(
        SCENE.replace("LABEL", '"[/bold] a [link=http://x]glass[/link]"').replace(
            "A mug beside a glass.", "A [bold]mug[/bold] [/red]"
        )
    )
    result = impact("scenes", "show", str(path))
    assert result.returncode == 0, result.stderr
    assert "A [bold]mug[/bold] [/red]" in result.stdout
    assert "[/bold] a [link=http://x]glass[/link]" in result.stdout


def test_each_file_is_checked_on_its_own(impact, tmp_path):
    nan = tmp_path / "nan.yaml"
    nan.write_text(SCENE.replace("LABEL", "glass") + "start: [0.3, 0.0, .nan]\n")
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    bad_ws = tmp_path / "ws.yaml"
    bad_ws.write_text(SCENE.replace("LABEL", "glass") + "workspace: {x: [0.2, 1e6]}\n")
    result = impact("scenes", "check", str(nan), str(folder), str(bad_ws))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    lines = result.stdout.strip().splitlines()
    assert [line.split(":")[0] for line in lines] == [str(nan), str(folder), str(bad_ws)]
    assert "finite" in lines[0] and "is a folder" in lines[1] and "workspace.x.1" in lines[2]


@pytest.mark.parametrize("voxel", ["0.0001", "nan", "10"])
def test_costmap_voxel_out_of_range(impact, voxel):
    line = one_error_line(impact("costmap", "walled_cup", "--voxel", voxel))
    assert f"--voxel {voxel}" in line and "0.002-0.05 m" in line


@pytest.mark.parametrize("command", [("costmap", "walled_cup"), ("demo",)])
def test_out_naming_a_file_is_refused_and_kept(impact, tmp_path, command):
    existing = tmp_path / "results.txt"
    existing.write_text("keep me\n")
    line = one_error_line(impact(*command, "--out", str(existing)))
    assert "is a file, not a folder" in line
    assert existing.read_text() == "keep me\n"


def test_out_under_a_file_cannot_be_created(impact, tmp_path):
    existing = tmp_path / "file"
    existing.write_text("x")
    line = one_error_line(impact("costmap", "walled_cup", "--out", str(existing / "sub")))
    assert "cannot create the folder" in line


def test_a_huge_scene_argument_is_one_short_line(impact):
    line = one_error_line(impact("plan", "s" * 100_000))
    assert "not a usable path" in line and len(line) < 1100  # the argument is cut


def test_plan_stops_a_hung_trial_at_its_time_limit(impact, monkeypatch):
    # `:hang` blocks in C code holding the GIL (eval/deadline.py), as PyBullet's IK once did
    monkeypatch.setenv("IMPACT_BENCH_FAIL", "pitcher_mug:impact:0:hang")
    result = impact("plan", "pitcher_mug", "--time-limit", "1", "--json", timeout=60)
    assert result.returncode == 1, result.stderr
    assert '"ended":"time_limit"' in result.stdout
    assert result.stderr.strip().splitlines()[-1] == "error: wall-clock limit of 1 s reached"


@pytest.mark.parametrize("limit", ["0", "-3", "nan", "1e7"])
def test_plan_time_limit_must_be_positive(impact, limit):
    line = one_error_line(impact("plan", "pitcher_mug", "--time-limit", limit))
    assert "--time-limit must be a positive number of seconds" in line


def test_an_out_name_too_long_for_the_file_system_is_one_line(impact, tmp_path):
    long = tmp_path / ("d" * 300)
    line = one_error_line(impact("costmap", "walled_cup", "--out", str(long)))
    assert "not a usable path (File name too long)" in line
    line = one_error_line(impact("report", str(long)))
    assert "not a usable path" in line
