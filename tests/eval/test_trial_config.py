"""Config files (`--config FILE.yaml`): overrides with known effects, one line for a bad
field, the resolved config stored with every row, and a report that never mixes configs."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from impact.errors import InputError
from impact.eval.bench import BenchSpec, plan_trials, run_bench
from impact.eval.executors import LocalExecutor
from impact.eval.report import write_report
from impact.eval.result import TrialRequest
from impact.eval.store import DB_NAME
from impact.eval.trial import run_trial
from impact.eval.trial_config import TrialConfig, config_id, load_config, parse_config

NO_PUSH = "astar:\n  max_pushes: 0  # the A* may not push\n"


def test_a_file_overrides_only_the_fields_it_names():
    config = parse_config("astar:\n  lambda_s: 5\nbudget:\n  time_s: 20\n", "c.yaml")
    assert config.astar.lambda_s == 5.0 and config.budget.time_s == 20.0
    assert config.astar.lambda_m == TrialConfig().astar.lambda_m  # the rest: defaults
    assert config.sim == TrialConfig().sim
    assert config.differences() == ["astar.lambda_s = 5.0", "budget.time_s = 20.0"]
    assert parse_config("", "empty.yaml") == TrialConfig()  # an empty file: the defaults
    assert TrialConfig().differences() == []
    # The id is the config's, not the file's: same values, same id.
    again = parse_config("budget: {time_s: 20.0}\nastar: {lambda_s: 5.0}\n", "d.yaml")
    assert again.digest() == config.digest() != TrialConfig().digest()
    assert config_id(json.loads(config.canonical_json())) == config.digest()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("astar:\n  lamda_m: 1\n", "c.yaml: astar.lamda_m: unknown field (fields of astar: "),
        ("planner:\n  x: 1\n", "c.yaml: planner: unknown section (sections: sim, fusion, "),
        ("astar:\n  lambda_m: -1\n", "c.yaml: astar.lambda_m: Input should be greater than 0"),
        ("astar: 3\n", "c.yaml: astar: expected a mapping of fields"),
        ("- 1\n", "c.yaml: expected a mapping of sections, got list"),
        ("costmap:\n  table_cost: .nan\n", "costmap.table_cost: must be a finite number"),
        ("budget:\n  time_s: 1\n  time_s: 2\n", "key 'time_s' appears twice"),
        ("motion:\n  approach_height_m: 0.25\n", "must equal sim.start_height_m (0.3 m)"),
        (
            "sim:\n  cameras: [{name: a, eye: [1, 0, 1], target: [0, 0, 0], fov_deg: 1}]\n",
            "c.yaml: sim.cameras.0.fov_deg: Input should be greater than 5 (got 1)",
        ),
    ],
)
def test_a_bad_config_is_one_line_naming_the_field(text: str, message: str):
    with pytest.raises(InputError) as caught:
        parse_config(text, "c.yaml")
    line = str(caught.value)
    assert "\n" not in line and message in line


def test_a_missing_or_unreadable_file_is_one_line(tmp_path: Path):
    with pytest.raises(InputError, match="no such file"):
        load_config(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match="a folder, not a YAML file"):
        load_config(tmp_path)
    assert load_config(None) == TrialConfig()


def test_an_override_changes_the_config_hash_and_the_plan():
    """cardboard_vase, seed 0: IMPACT's default plan pushes the cardboard box out of the
    way; with `max_pushes: 0` the same trial plans without a push."""
    config = parse_config(NO_PUSH, "no_push.yaml")
    spec = BenchSpec(scenes=("cardboard_vase",), methods="impact", trials=1)
    (default,) = plan_trials(spec)
    (overridden,) = plan_trials(BenchSpec(**{**spec.__dict__, "config": config}))
    assert default.key.config_hash != overridden.key.config_hash
    assert overridden.request.config == config

    pushes = {}
    for name, request in (("default", default.request), ("no_push", overridden.request)):
        result = run_trial(request)
        assert result.error is None, result.error
        pushes[name] = [p for p in result.primitives if p["kind"] == "push"]
    assert len(pushes["default"]) >= 1
    assert pushes["no_push"] == []


APP = """
import sys
import typer
from impact.cli import app
app(sys.argv[1:], prog_name="impact")
"""


def impact(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", APP, *args], capture_output=True, text=True, timeout=300
    )


def test_bench_stores_the_resolved_config_and_the_report_keeps_configs_apart(tmp_path: Path):
    out = tmp_path / "run"
    config_file = tmp_path / "no_push.yaml"
    config_file.write_text(NO_PUSH)
    base = BenchSpec(scenes=("chips_spice",), methods="cf_astar", trials=1, out=out, workers=1)
    overridden = BenchSpec(**{**base.__dict__, "config": load_config(config_file)})
    for spec in (overridden, base):  # the run with the defaults comes last
        run_bench(spec, executor_factory=lambda: LocalExecutor(1))

    db = sqlite3.connect(out / DB_NAME)
    stored = [json.loads(c) for (c,) in db.execute("SELECT config FROM trials ORDER BY run_id")]
    db.close()
    assert [TrialConfig.model_validate(c) for c in stored] == [overridden.config, TrialConfig()]

    latest = write_report(out)  # the latest run's config: the defaults
    assert latest.config == TrialConfig().digest() and len(latest.trials) == 1
    table = (out / "table.md").read_text()
    assert f"Config `{TrialConfig().digest()}`: defaults." in table
    assert f"`{overridden.config.digest()}` (1 trials)" in table  # named, not mixed in

    earlier = write_report(out, config=overridden.config.digest())
    assert [t.config for t in earlier.trials] == [json.loads(overridden.config.canonical_json())]
    assert "astar.max_pushes = 0." in (out / "table.md").read_text()
    with pytest.raises(InputError, match="--config abc: no stored trial used it"):
        write_report(out, config="abc")


def test_the_command_line_takes_config_files_and_refuses_bad_ones(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("astar:\n  lambda_m: -1\n")
    for args in (
        ["plan", "pitcher_mug", "--config", str(bad)],
        ["bench", "--scenes", "pitcher_mug", "--config", str(bad), "--out", str(tmp_path / "b")],
    ):
        res = impact(*args)
        assert res.returncode == 2, res.stderr
        lines = res.stderr.strip().splitlines()
        assert lines == [f"error: {bad}: astar.lambda_m: Input should be greater than 0 (got -1)"]
    assert not (tmp_path / "b" / DB_NAME).exists()
    res = impact(
        "plan", "--captures", str(tmp_path), "--out", str(tmp_path / "o"), "--config", str(bad)
    )
    assert res.returncode == 2 and res.stderr.strip().splitlines() == [
        "error: --config is for simulated scenes; --captures plans with the defaults"
    ]
    good = tmp_path / "no_push.yaml"
    good.write_text(NO_PUSH)
    res = impact("plan", "cardboard_vase", "--config", str(good), "--json")
    assert res.returncode in (0, 1), res.stderr  # 1: no plan; either way the config was used
    result = json.loads(res.stdout)
    assert all(p["kind"] != "push" for p in result["primitives"])


def test_a_request_carries_its_config_to_the_worker():
    config = parse_config(NO_PUSH, "c.yaml")
    request = TrialRequest(scene="pitcher_mug", method="impact", seed=0, config=config)
    assert TrialRequest.model_validate_json(request.model_dump_json()) == request
