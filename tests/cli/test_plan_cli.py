"""`impact plan` as users call it: one TrialResult on stdout with --json, exit codes."""

from __future__ import annotations

import json


def test_plan_json_is_one_trial_result(impact):
    result = impact("plan", "pitcher_mug", "--json", "--seed", "1")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)  # nothing else on stdout
    for key in (
        "scene",
        "method",
        "seed",
        "status",
        "ended",
        "reach_target",
        "path_cost",
        "contact_duration",
        "displacement",
        "unsafe_displacement",
        "success",
        "planning_time_s",
        "plan_cost",
        "primitives",
        "stage_times_s",
    ):
        assert key in record, key
    assert record["method"] == "impact" and record["seed"] == 1
    assert record["status"] == "found"
    again = json.loads(impact("plan", "pitcher_mug", "--json", "--seed", "1").stdout)
    for key in ("path_cost", "contact_duration", "displacement", "primitives", "success"):
        assert again[key] == record[key], key


def test_plan_without_a_plan_exits_1(impact):
    result = impact("plan", "walled_soup", "--method", "cf_astar", "--json")
    assert result.returncode == 1
    assert json.loads(result.stdout)["ended"] == "no_plan"


def test_plan_bad_input_is_one_line_exit_2(impact, tmp_path):
    for args in (
        ("no_such_scene",),
        ("pitcher_mug", "--method", "nope"),
        ("pitcher_mug", "--costs", "gpt4"),
    ):
        result = impact("plan", *args)
        assert result.returncode == 2, args
        assert result.stdout == ""
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
