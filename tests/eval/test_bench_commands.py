"""`impact bench` and `impact report` on bad paths and damaged databases: one line, exit 2,
nothing written, and never a byte of the user's results.sqlite changed. In process (typer's
CliRunner); none of these gets as far as running a trial."""

from __future__ import annotations

import os
import random
import sqlite3
from pathlib import Path

import pytest
import typer
from rich.console import Console
from typer.testing import CliRunner

from impact.eval.bench import PlannedTrial
from impact.eval.bench_commands import LogObserver, RichObserver, register
from impact.eval.result import TrialEnd, TrialRequest, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey

BENCH = ["bench", "--scenes", "pitcher_mug", "--methods", "cf_astar", "--trials", "1"]
BENCH += ["--workers", "1", "--quiet"]
PAGE = 4096  # SQLite's default page size


def invoke(*args: str):
    app = typer.Typer()
    register(app)
    app.callback()(lambda: None)
    return CliRunner().invoke(app, list(args))


def one_error_line(res, *fragments: str) -> str:
    """The single `error: ...` line of a failed command, holding every fragment."""
    assert res.exit_code == 2, res.output
    assert isinstance(res.exception, SystemExit), res.exception  # no traceback
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for fragment in fragments:
        assert fragment in lines[0]
    return lines[0]


def results_db(folder: Path, trials: int = 200) -> Path:
    """A real results database of `trials` rows, several pages long, all in the main file."""
    folder.mkdir(parents=True, exist_ok=True)
    with ResultStore(folder / DB_NAME) as store:
        for seed in range(trials):
            result = TrialResult(
                scene="pitcher_mug",
                method="cf_astar",
                seed=seed,
                status="found",
                ended=TrialEnd.REACHED,
                success=seed % 2 == 0,
                warnings=[f"warning {seed} " * 20],
            )
            key = TrialKey("pitcher_mug", "cf_astar", seed, "", "h")
            store.add(key, result, git_revision="abc", versions={})
    assert not (folder / f"{DB_NAME}-wal").exists()  # checkpointed on close
    return folder / DB_NAME


def damage(path: Path, kind: str) -> None:
    """`page`: random bytes over a data page in the middle; `random`: a file of random
    bytes; `text`: a text file."""
    rng = random.Random(12)
    if kind == "page":
        data = bytearray(path.read_bytes())
        pages = len(data) // PAGE
        assert pages >= 8
        start = pages // 2 * PAGE
        data[start : start + PAGE] = rng.randbytes(PAGE)
        path.write_bytes(bytes(data))
    elif kind == "random":
        path.write_bytes(rng.randbytes(50_000))
    else:
        path.write_text("scene,method,seed\npitcher_mug,impact,0\n" * 50)


# ---- --out that is not a writable folder (issue 12, defect 5)


def test_bench_out_that_is_a_file_is_one_line_and_the_file_is_kept(tmp_path: Path):
    target = tmp_path / "file.txt"
    target.write_text("my notes\n")
    one_error_line(invoke(*BENCH, "--out", str(target)), str(target), "not a folder")
    assert target.read_text() == "my notes\n"
    under = target / "sub"  # fails for root as well
    one_error_line(invoke(*BENCH, "--out", str(under)), str(under), "cannot create the folder")
    assert target.read_text() == "my notes\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder anyway")
def test_bench_out_in_a_read_only_folder_is_one_line(tmp_path: Path):
    parent, run = tmp_path / "locked", tmp_path / "locked" / "run"
    parent.mkdir()
    parent.chmod(0o555)
    try:
        one_error_line(invoke(*BENCH, "--out", str(run)), str(run), "cannot create the folder")
    finally:
        parent.chmod(0o755)
    run.mkdir()
    run.chmod(0o555)
    try:
        one_error_line(invoke(*BENCH, "--out", str(run)), str(run), "cannot be written")
    finally:
        run.chmod(0o755)


def test_report_of_a_file_is_one_line(tmp_path: Path):
    target = tmp_path / "file.txt"
    target.write_text("my notes\n")
    one_error_line(invoke("report", str(target)), str(target), "not a folder")
    assert target.read_text() == "my notes\n"


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf", "1e7"])
def test_bench_time_limit_must_be_positive(tmp_path: Path, bad: str):
    res = invoke(*BENCH, "--trial-time-limit", bad, "--out", str(tmp_path / "x"))
    one_error_line(res, "--trial-time-limit must be a positive number of seconds")
    assert not (tmp_path / "x").exists()


# ---- damaged results.sqlite (issue 12, defect 8)


@pytest.mark.parametrize(
    ("kind", "says"),
    [
        ("page", "database disk image is malformed"),
        ("random", "not an SQLite database"),
        ("text", "not an SQLite database"),
    ],
)
def test_a_damaged_database_is_one_line_and_left_unchanged(tmp_path: Path, kind: str, says: str):
    path = results_db(tmp_path / "run")
    damage(path, kind)
    before = path.read_bytes()
    for args in (["report", str(path.parent)], [*BENCH, "--out", str(path.parent)]):
        one_error_line(invoke(*args), str(path), says, "left unchanged")
        assert path.read_bytes() == before
        assert not (path.parent / "table.md").exists()


def test_a_row_that_is_not_a_trial_is_one_line(tmp_path: Path):
    path = results_db(tmp_path / "run", trials=3)
    db = sqlite3.connect(path)
    db.execute("UPDATE trials SET ended = 'banana' WHERE seed = 1")
    db.commit()
    db.close()
    before = path.read_bytes()
    line = one_error_line(invoke("report", str(path.parent)), str(path), "left unchanged")
    assert "a stored trial has" in line
    assert path.read_bytes() == before


def test_report_of_an_empty_file_says_there_are_no_trials_and_writes_nothing(tmp_path: Path):
    (tmp_path / DB_NAME).touch()
    one_error_line(invoke("report", str(tmp_path)), "no finished trials")
    assert (tmp_path / DB_NAME).stat().st_size == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [DB_NAME]


def test_report_only_reads_the_database(tmp_path: Path):
    path = results_db(tmp_path, trials=3)
    before = path.read_bytes()
    res = invoke("report", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert path.read_bytes() == before
    # A file from an older impact without the newest columns is read, not migrated.
    db = sqlite3.connect(path)
    db.execute("ALTER TABLE trials DROP COLUMN warnings")
    db.commit()
    db.close()
    before = path.read_bytes()
    assert invoke("report", str(tmp_path)).exit_code == 0
    assert path.read_bytes() == before
    columns = {r[1] for r in sqlite3.connect(path).execute("PRAGMA table_info(trials)")}
    assert "warnings" not in columns


# ---- progress: trials per second beside the ETA (issue 15, part 3)


class FakeClock:
    """A monotonic clock the test moves by hand, in seconds."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def planned_and_results(n: int) -> tuple[list[PlannedTrial], list[TrialResult]]:
    planned, results = [], []
    for seed in range(n):
        key = TrialKey("pitcher_mug", "cf_astar", seed, "", "h")
        planned.append(
            PlannedTrial(key, TrialRequest(scene="pitcher_mug", method="cf_astar", seed=seed))
        )
        results.append(
            TrialResult(
                scene="pitcher_mug",
                method="cf_astar",
                seed=seed,
                status="found",
                ended=TrialEnd.REACHED,
                success=True,
            )
        )
    return planned, results


def test_the_log_line_shows_trials_per_second_over_this_run_only():
    planned, results = planned_and_results(10)
    console = Console(record=True, width=200)
    clock = FakeClock()
    log = LogObserver(console, clock=clock)
    log.started(planned, results[:4])  # 4 stored trials do not count towards the rate
    for k in range(4, 9):
        clock.now += 4.0  # 5 trials in 20 s: 0.25 trials/s, 1 left: ETA 4 s
        log.finished(planned[k].key, results[k])
    assert "bench: 9/10 done" not in console.export_text(
        clear=False
    )  # under LOG_EVERY_S: no line yet
    clock.now += 40.0  # the 6th in 60 s: 0.10 trials/s, and the last, so a line
    log.finished(planned[9].key, results[9])
    lines = console.export_text(clear=False).splitlines()
    assert lines[0] == "bench: 10 trials, 4 already stored, 6 to run"
    assert lines[-1].startswith("bench: 10/10 done, 0.10 trials/s; cf_astar: 100.0% success")
    assert "ETA" not in lines[-1]  # nothing left


def test_the_log_line_puts_the_rate_before_the_eta():
    planned, results = planned_and_results(4)
    console = Console(record=True, width=200)
    clock = FakeClock()
    log = LogObserver(console, clock=clock)
    log.started(planned, [])
    clock.now += 31.0  # past LOG_EVERY_S: a progress line after the first trial
    log.finished(planned[0].key, results[0])
    line = console.export_text(clear=False).splitlines()[-1]
    assert line.startswith("bench: 1/4 done, 0.03 trials/s, ETA 93 s; cf_astar:")


def test_the_rich_bar_shows_trials_per_second():
    planned, results = planned_and_results(3)
    console = Console(record=True, width=200, force_terminal=True)
    clock = FakeClock()
    bar = RichObserver(console, clock=clock)
    bar.started(planned, results[:1])
    clock.now += 5.0
    bar.finished(planned[1].key, results[1])
    clock.now += 3.0  # 2 trials this run in 8 s
    bar.finished(planned[2].key, results[2])
    bar.stopped()
    assert "0.25 trials/s" in console.export_text(clear=False)
