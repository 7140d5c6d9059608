"""The report from a hand-made database: Wilson intervals, Table I/II rows, files, rebuilds."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from impact.errors import InputError
from impact.eval.bench_commands import register
from impact.eval.report import (
    TABLE_COLUMNS,
    ablation,
    method_order,
    wilson_interval,
    write_report,
)
from impact.eval.result import TrialEnd, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey

Z = 1.959963984540054


def hand_wilson(k: int, n: int) -> tuple[float, float]:
    """Wilson's formula written out once more, independently of the code under test."""
    p = k / n
    denominator = 1 + Z**2 / n
    centre = p + Z**2 / (2 * n)
    spread = Z * math.sqrt(p * (1 - p) / n + Z**2 / (4 * n**2))
    return (centre - spread) / denominator, (centre + spread) / denominator


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        (0, 10, 0.0, 0.277532),  # z^2 / (n + z^2)
        (10, 10, 0.722468, 1.0),  # n / (n + z^2)
        (5, 10, 0.236593, 0.763407),
        (1, 4, 0.045587, 0.699358),
    ],
)
def test_wilson_known_answers(k: int, n: int, low: float, high: float):
    got = wilson_interval(k, n)
    assert got == pytest.approx((low, high), abs=1e-6)
    assert got == pytest.approx(hand_wilson(k, n), abs=1e-12)


def test_wilson_invariants():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    for n in (1, 7, 40, 400):
        for k in range(n + 1):
            low, high = wilson_interval(k, n)
            assert 0.0 <= low <= k / n <= high <= 1.0
            assert wilson_interval(n - k, n) == pytest.approx((1 - high, 1 - low), abs=1e-12)
    # More trials, same rate: a narrower interval.
    assert (lambda a, b: b[1] - b[0] < a[1] - a[0])(
        wilson_interval(5, 10), wilson_interval(50, 100)
    )


def trial(method: str, seed: int, scene: str = "pitcher_mug", **kw) -> TrialResult:
    base = dict(
        scene=scene,
        method=method,
        seed=seed,
        status="found",
        ended=TrialEnd.REACHED,
        reach_target=True,
        path_cost=0.0,
        contact_duration=0.0,
        unsafe_displacement=0.0,
        success=True,
    )
    return TrialResult(**(base | kw))


def error(method: str, seed: int, scene: str = "pitcher_mug") -> TrialResult:
    return TrialResult(
        scene=scene,
        method=method,
        seed=seed,
        status="error",
        ended=TrialEnd.ERROR,
        error="RuntimeError: boom",
    )


def fail(method: str, seed: int, scene: str = "pitcher_mug", **kw) -> TrialResult:
    return trial(method, seed, scene, success=False, **kw)


# (scene, method, seed) -> result. Known answers per method below.
HAND = [
    # impact on two scenes: 3 of 4 succeed; path costs 2, 4, 6, 8; one reached but failed.
    trial("impact", 0, path_cost=2.0, contact_duration=1.0, unsafe_displacement=0.01),
    trial("impact", 1, path_cost=4.0, contact_duration=2.0, unsafe_displacement=0.02),
    trial("impact", 0, "glass_gap", path_cost=6.0, contact_duration=3.0, unsafe_displacement=0.03),
    fail("impact", 1, "glass_gap", path_cost=8.0, contact_duration=4.0, unsafe_displacement=0.14),
    # cf_astar: one no-plan failure, one error (a failure, out of the means), one success.
    fail("cf_astar", 0, status="no_path", ended=TrialEnd.NO_PLAN, reach_target=False),
    error("cf_astar", 1),
    trial("cf_astar", 0, "glass_gap", contact_duration=0.5, unsafe_displacement=0.002),
    # the ablation partner of impact: 1 of 2.
    trial("impact_samecost", 0),
    fail("impact_samecost", 1, path_cost=19.0),
]


def costs_key(method: str) -> str:
    return "offline" if method == "impact" else ""


@pytest.fixture()
def hand_db(tmp_path: Path) -> Path:
    with ResultStore(tmp_path / DB_NAME) as store:
        for r in HAND:
            k = TrialKey(r.scene, r.method, r.seed, costs_key(r.method), "h1")
            store.add(k, r, git_revision="abc123", versions={"impact": "0.1.0"})
    return tmp_path


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


def test_table_rows_from_a_hand_made_database(hand_db: Path):
    rep = write_report(hand_db)
    assert rep.costs == "offline"  # the only provider in the file (no runs recorded)
    rows = {r.method: r for r in rep.rows}
    assert [r.method for r in rep.rows] == ["cf_astar", "impact", "impact_samecost"]

    impact = rows["impact"]
    assert (impact.trials, impact.errors) == (4, 0)
    assert impact.reach_rate == 1.0 and impact.success_rate == 0.75
    assert impact.path_cost == pytest.approx(5.0)
    assert impact.contact_duration == pytest.approx(2.5)
    assert impact.unsafe_displacement == pytest.approx(0.05)
    assert (impact.success_ci_low, impact.success_ci_high) == pytest.approx(hand_wilson(3, 4))

    cf = rows["cf_astar"]
    assert (cf.trials, cf.errors) == (3, 1)  # the error counts as a trial ...
    assert cf.success_rate == pytest.approx(1 / 3)  # ... and as a failure
    assert cf.reach_rate == pytest.approx(1 / 3)
    assert cf.contact_duration == pytest.approx(0.25)  # mean over the two that ran
    assert cf.unsafe_displacement == pytest.approx(0.001)

    table = read_csv(hand_db / "table.csv")
    assert tuple(table[0]) == TABLE_COLUMNS
    by_method = {r["method"]: r for r in table}
    assert by_method["impact"]["trials"] == "4"
    assert float(by_method["impact"]["unsafe_displacement"]) == pytest.approx(0.05)  # metres
    assert float(by_method["cf_astar"]["success_rate"]) == pytest.approx(1 / 3, abs=1e-6)
    assert float(by_method["impact"]["success_ci_low"]) == pytest.approx(
        hand_wilson(3, 4)[0], abs=1e-6
    )

    md = (hand_db / "table.md").read_text()
    impact_line = next(line for line in md.splitlines() if "`impact`" in line)
    cells = [c.strip() for c in impact_line.strip("|").split("|")]
    assert cells[3:9] == ["4", "0", "100.00%", "5.00", "2.50", "5.00"]  # unsafe in cm
    assert cells[9].startswith("75.00% [")
    cf_line = next(line for line in md.splitlines() if "`cf_astar`" in line)
    assert [c.strip() for c in cf_line.strip("|").split("|")][4] == "1"  # errors shown
    assert "cm" in md and "metres" in md


def test_ablation_table_pairs_provider_and_same_cost(hand_db: Path):
    rep = write_report(hand_db)
    table = ablation(rep.rows)
    assert [(p, c, r.method) for p, c, r in table] == [
        ("A*", "provider costs", "impact"),
        ("A*", "same cost for all", "impact_samecost"),
    ]
    rows = read_csv(hand_db / "ablation.csv")
    assert [r["method"] for r in rows] == ["impact", "impact_samecost"]
    assert float(rows[1]["success_rate"]) == 0.5
    assert "same cost for all" in (hand_db / "ablation.md").read_text()


def test_by_scene_success_matrix(hand_db: Path):
    write_report(hand_db)
    rows = {r["scene"]: r for r in read_csv(hand_db / "by_scene.csv")}
    assert set(rows) == {"glass_gap", "pitcher_mug"}
    assert float(rows["pitcher_mug"]["impact"]) == 1.0
    assert float(rows["glass_gap"]["impact"]) == 0.5
    assert float(rows["pitcher_mug"]["cf_astar"]) == 0.0
    assert float(rows["glass_gap"]["cf_astar"]) == 1.0
    assert rows["glass_gap"]["impact_samecost"] == ""  # not run there


def test_report_rebuilds_identical_files_from_the_database(hand_db: Path):
    first = write_report(hand_db)
    names = sorted(p.name for p in first.files)
    files = ["table.md", "table.csv", "ablation.md", "ablation.csv", "by_scene.csv"]
    assert names == sorted([*files, "paired.csv", "success.png"])
    before = {n: (hand_db / n).read_bytes() for n in names}
    for n in names:
        (hand_db / n).unlink()
    app = typer.Typer()
    register(app)
    app.callback()(lambda: None)
    res = CliRunner().invoke(app, ["report", str(hand_db)])
    assert res.exit_code == 0, res.output
    assert {n: (hand_db / n).read_bytes() for n in names} == before
    assert before["success.png"].startswith(b"\x89PNG")


def test_rows_follow_the_papers_order():
    shuffled = ["impact", "zz_other", "rrt_samecost", "cf_rrt", "rrt", "cf_astar"]
    assert method_order(shuffled) == [
        "cf_rrt",
        "cf_astar",
        "rrt",
        "impact",
        "rrt_samecost",
        "zz_other",
    ]


def test_the_newest_row_of_a_trial_is_reported_and_other_providers_are_not(tmp_path: Path):
    with ResultStore(tmp_path / DB_NAME) as store:
        old = TrialKey("pitcher_mug", "impact", 0, "offline", "old")
        store.add(old, fail("impact", 0), git_revision="a", versions={})
        store.add(replace(old, seed=1), fail("impact", 1), git_revision="a", versions={})
        new = TrialKey("pitcher_mug", "impact", 0, "offline", "new")
        store.add(new, trial("impact", 0), git_revision="b", versions={})
        vlm = TrialKey("pitcher_mug", "impact", 1, "openai:gpt-4o", "new")
        store.add(vlm, trial("impact", 1), git_revision="b", versions={})
    with pytest.raises(InputError, match="several cost providers"):
        write_report(tmp_path)
    rep = write_report(tmp_path, costs="offline")
    assert [(t.key.seed, t.key.config_hash) for t in rep.trials] == [(0, "new"), (1, "old")]
    assert rep.rows[0].success_rate == 0.5
    assert "several configurations" in (tmp_path / "table.md").read_text()
    rep = write_report(tmp_path, costs="openai:gpt-4o")
    assert [(t.key.costs, t.key.seed) for t in rep.trials] == [("openai:gpt-4o", 1)]
    assert not (tmp_path / "ablation.md").exists()


def test_report_of_a_folder_without_a_database_is_bad_input(tmp_path: Path):
    app = typer.Typer()
    register(app)
    app.callback()(lambda: None)
    res = CliRunner().invoke(app, ["report", str(tmp_path)])
    assert res.exit_code == 2
    assert res.output.strip().startswith("error:") and len(res.output.strip().splitlines()) == 1


def test_report_for_a_provider_no_trial_used_is_one_line_and_writes_nothing(hand_db: Path):
    """Issue 12, defect 9: `--costs bogus` used to exit 0 with a table without `impact`."""
    write_report(hand_db)
    before = {p.name: p.read_bytes() for p in hand_db.iterdir()}
    app = typer.Typer()
    register(app)
    app.callback()(lambda: None)
    res = CliRunner().invoke(app, ["report", str(hand_db), "--costs", "bogus"])
    assert res.exit_code == 2, res.output
    (line,) = res.output.strip().splitlines()
    assert line == "error: --costs 'bogus': no stored trial used it; providers: offline"
    assert {p.name: p.read_bytes() for p in hand_db.iterdir()} == before
    with pytest.raises(InputError, match="providers: offline"):
        write_report(hand_db, costs="openai:gpt-4o")


def test_a_trial_stopped_at_the_wall_clock_limit_is_a_failure_out_of_the_means(tmp_path: Path):
    stopped = TrialResult(
        scene="pitcher_mug",
        method="cf_astar",
        seed=2,
        status="wall_clock_limit",
        plan_message="wall-clock limit of 600 s reached",
        ended=TrialEnd.TIME_LIMIT,
    )
    simulated = fail(
        "cf_astar", 1, ended=TrialEnd.TIME_LIMIT, reach_target=False, contact_duration=3.0
    )
    results = [trial("cf_astar", 0, contact_duration=1.0), simulated, stopped, error("cf_astar", 3)]
    with ResultStore(tmp_path / DB_NAME) as store:
        for r in results:
            store.add(TrialKey(r.scene, r.method, r.seed, "", "h"), r, git_revision="", versions={})
    (row,) = write_report(tmp_path).rows
    assert (row.trials, row.errors, row.time_limited) == (4, 1, 1)
    assert row.success_rate == 0.25 and row.reach_rate == 0.25
    assert row.contact_duration == pytest.approx(2.0)  # seeds 0 and 1: the two measured
    assert "1 trial(s) stopped at the wall-clock limit" in (tmp_path / "table.md").read_text()


def test_every_category_of_table_one_has_a_colour_in_the_figure():
    from impact.eval.report import CATEGORIES, CATEGORY_COLOURS

    assert set(CATEGORIES.values()) | {"Other"} <= set(CATEGORY_COLOURS)
