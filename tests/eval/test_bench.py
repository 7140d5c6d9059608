"""`impact bench` end to end on real PyBullet: store, resume after SIGKILL, failures, Ray.

Every bench here is 2 scenes x 2 methods x 2 seeds (8 trials) or smaller, with 2 workers.
The command runs as a subprocess of a tiny typer app holding the commands `register` adds.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from impact.errors import InputError
from impact.eval.bench import SCENE_BLOCK, BenchSpec, plan_trials, run_bench
from impact.eval.executors import FAIL_ENV
from impact.eval.report import TABLE_COLUMNS
from impact.eval.result import (
    WALL_CLOCK_LIMIT,
    TrialEnd,
    TrialRequest,
    TrialResult,
    error_result,
    time_limit_result,
)
from impact.eval.store import DB_NAME, ResultStore
from impact.scene.loader import bundled_scene_names, library_dir

APP = """
import sys
import typer
from impact.eval.bench_commands import register
app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
register(app)
app.callback()(lambda: None)
if __name__ == "__main__":
    app(sys.argv[1:], prog_name="impact")
"""
SCENES, METHODS = ("pitcher_mug", "glass_gap"), ("impact", "cf_astar")
BENCH = ["bench", "--scenes", ",".join(SCENES), "--methods", ",".join(METHODS)]
BENCH += ["--trials", "2", "--workers", "2", "--quiet"]
# Columns that differ between identical trials: timings and where the row came from.
NOT_COMPARED = {"planning_time_s", "stage_times_s", "finished_at", "run_id", "git_revision"}
NOT_COMPARED |= {"versions"}


def impact(*args: str, env: dict[str, str] | None = None, timeout: float = 300):
    return subprocess.run(
        [sys.executable, "-c", APP, *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def rows(folder: Path) -> list[dict]:
    """Every trial row, without the columns that legitimately differ, in key order."""
    every = dicts(folder, "SELECT * FROM trials ORDER BY scene, method, seed")
    return [{k: v for k, v in r.items() if k not in NOT_COMPARED} for r in every]


def dicts(folder: Path, query: str) -> list[dict]:
    db = sqlite3.connect(folder / DB_NAME)
    try:
        cursor = db.execute(query)
        names = [d[0] for d in cursor.description]
        return [dict(zip(names, r, strict=True)) for r in cursor]
    finally:
        db.close()


def count(folder: Path) -> int:
    try:
        db = sqlite3.connect(folder / DB_NAME, timeout=1)
        try:
            return db.execute("SELECT count(*) FROM trials").fetchone()[0]
        finally:
            db.close()
    except sqlite3.Error:  # not created yet
        return 0


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, float]:
    out = tmp_path_factory.mktemp("bench") / "a"
    t0 = time.perf_counter()
    res = impact(*BENCH, "--out", str(out))
    wall = time.perf_counter() - t0
    assert res.returncode == 0, res.stderr
    print(f"\n8-trial bench: {wall:.1f} s wall")
    return out, wall


def test_the_database_has_one_row_per_trial_with_all_metrics(uninterrupted):
    out, _ = uninterrupted
    with ResultStore(out / DB_NAME, create=False) as store:
        stored = store.trials()
        (run,) = store.runs()
    keys = {(t.key.scene, t.key.method, t.key.seed) for t in stored}
    assert keys == {(s, m, k) for s in SCENES for m in METHODS for k in (0, 1)}
    for t in stored:
        r = t.result
        assert r.ended is not TrialEnd.ERROR, r.error
        assert r.status in ("found", "no_path", "budget_exhausted", "invalid_start")
        assert r.displacement and all(v >= 0 for v in r.displacement.values())
        assert r.path_cost >= 0 and r.contact_duration >= 0 and r.unsafe_displacement >= 0
        assert r.success <= r.reach_target  # success needs the target reached
        assert set(r.stage_times_s) >= {"world", "observe", "plan"}
        assert t.key.costs == ("offline" if t.key.method == "impact" else "")
        assert len(t.key.config_hash) == 16 and t.git_revision and "pybullet" in t.versions
    # One config hash per (scene, method), different across them.
    hashes = {(t.key.scene, t.key.method): t.key.config_hash for t in stored}
    assert len(set(hashes.values())) == 4
    assert {t.key.config_hash for t in stored} == set(hashes.values())
    assert run.status == "finished" and run.ended_at is not None
    assert (run.planned, run.skipped, run.ran, run.errors) == (8, 0, 8, 0)
    assert run.arguments["trials"] == 2 and run.host_cores == os.cpu_count()
    assert run.provenance["git_revision"]
    # No NULL anywhere in a finished row, except `error`.
    for row in dicts(out, "SELECT * FROM trials"):
        assert [k for k, v in row.items() if v is None] == ["error"]
        json.loads(row["primitives"])


def test_bench_writes_the_report_and_report_rebuilds_it(uninterrupted):
    out, _ = uninterrupted
    table = (out / "table.csv").read_text().splitlines()
    assert table[0] == ",".join(TABLE_COLUMNS)
    assert sorted(line.split(",")[:2] for line in table[1:]) == [["cf_astar", "4"], ["impact", "4"]]
    files = ["table.md", "table.csv", "by_scene.csv", "success.png"]
    before = {f: (out / f).read_bytes() for f in files}
    for f in files:
        (out / f).unlink()
    res = impact("report", str(out))
    assert res.returncode == 0, res.stderr
    assert {f: (out / f).read_bytes() for f in files} == before
    assert not (out / "ablation.md").exists()  # no same-cost method ran


def test_a_rerun_skips_finished_trials(uninterrupted):
    out, _ = uninterrupted
    before = rows(out)
    db = sqlite3.connect(out / DB_NAME)
    stamps = db.execute("SELECT finished_at FROM trials ORDER BY finished_at").fetchall()
    res = impact(*BENCH, "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "ran 0 trial(s)" in res.stderr and "skipped 8" in res.stderr
    assert rows(out) == before
    assert db.execute("SELECT finished_at FROM trials ORDER BY finished_at").fetchall() == stamps
    runs = db.execute("SELECT status, planned, skipped, ran FROM runs ORDER BY id").fetchall()
    assert runs[-1] == ("finished", 8, 8, 0)


def test_a_run_killed_with_sigkill_resumes_to_the_same_table(uninterrupted, tmp_path: Path):
    reference, _ = uninterrupted
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-c", APP, *BENCH, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its workers share its process group, ended below
    )
    try:
        deadline = time.monotonic() + 240
        while count(out) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # the orphaned workers of that run
    kept = count(out)
    assert 2 <= kept < 8, f"the run was killed after {kept} rows"
    res = impact(*BENCH, "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert f"ran {8 - kept} trial(s)" in res.stderr
    assert rows(out) == rows(reference)
    with ResultStore(out / DB_NAME, create=False) as store:
        statuses = [r.status for r in store.runs()]
    assert statuses == ["killed", "finished"]
    assert (out / "table.csv").read_bytes() == (reference / "table.csv").read_bytes()


def test_a_trial_that_raises_leaves_an_error_row_and_the_rest_complete(
    uninterrupted, tmp_path: Path
):
    reference, _ = uninterrupted
    out = tmp_path / "failing"
    args = ["bench", "--scenes", "pitcher_mug", "--methods", "cf_astar", "--trials", "3"]
    res = impact(
        *args,
        "--workers",
        "2",
        "--quiet",
        "--out",
        str(out),
        env={FAIL_ENV: "pitcher_mug:cf_astar:1"},
    )
    assert res.returncode == 0, res.stderr
    assert "error in pitcher_mug:cf_astar:1: InjectedFailureError" in res.stderr
    with ResultStore(out / DB_NAME, create=False) as store:
        stored = {t.key.seed: t.result for t in store.trials()}
    assert sorted(stored) == [0, 1, 2]
    assert stored[1].ended is TrialEnd.ERROR and stored[1].status == "error"
    assert stored[1].error.startswith("InjectedFailureError:")
    assert stored[0].ended is not TrialEnd.ERROR and stored[2].ended is not TrialEnd.ERROR
    same = [
        r
        for r in rows(reference)
        if (r["scene"], r["method"], r["seed"]) == ("pitcher_mug", "cf_astar", 0)
    ]
    assert [r for r in rows(out) if r["seed"] == 0] == same
    line = next(x for x in (out / "table.md").read_text().splitlines() if "`cf_astar`" in x)
    assert [c.strip() for c in line.strip("|").split("|")][3:5] == ["3", "1"]  # trials, errors
    # A plain rerun keeps the error (it is data); --retry-errors runs that trial again.
    res = impact(*args, "--workers", "2", "--quiet", "--out", str(out))
    assert "ran 0 trial(s)" in res.stderr
    res = impact(*args, "--workers", "2", "--quiet", "--out", str(out), "--retry-errors")
    assert res.returncode == 0, res.stderr
    assert "ran 1 trial(s) (0 error(s))" in res.stderr
    with ResultStore(out / DB_NAME, create=False) as store:
        assert store.error_keys() == set()
        assert len(store.trials()) == 3


def test_ray_and_local_executors_give_identical_rows(uninterrupted, tmp_path: Path):
    pytest.importorskip("ray", reason="Ray is not installed (pip install impact[cluster])")
    reference, _ = uninterrupted
    out = tmp_path / "ray"
    res = impact(*BENCH, "--executor", "ray", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "on ray with 2 worker(s)" in res.stderr
    assert rows(out) == rows(reference)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenes", "no_such_scene"], "no_such_scene"),
        (["--methods", "impact,bogus"], "unknown method or group 'bogus'"),
        (["--costs", "telepathy"], "telepathy"),
        (["--executor", "slurm"], "slurm"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str):
    res = impact("bench", "--scenes", "pitcher_mug", *args, "--out", str(tmp_path / "x"))
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0]
    assert not (tmp_path / "x" / DB_NAME).exists()


def test_trials_are_planned_seed_major_with_one_config_hash_per_scene_and_method():
    spec = BenchSpec(scenes=SCENES, methods="impact,cf_astar", trials=3)
    planned = plan_trials(spec)
    assert len(planned) == 2 * 2 * 3
    assert [t.key.seed for t in planned] == [k for k in range(3) for _ in range(4)]
    # within a seed, method-major over a block of up to SCENE_BLOCK scenes
    assert [(t.key.scene, t.key.method) for t in planned[:4]] == [
        (s, m) for m in METHODS for s in SCENES
    ]
    assert all(t.request.seed == t.key.seed for t in planned)
    assert {t.request.scene for t in planned} == set(SCENES)  # bundled: loaded by name
    hashes = {(t.key.scene, t.key.method): t.key.config_hash for t in planned}
    assert len(set(hashes.values())) == 4
    assert plan_trials(spec) == planned  # stable


def test_within_a_seed_the_methods_of_a_block_of_scenes_follow_each_other():
    """Each scene's first method comes SCENE_BLOCK trials before its second: the trials
    that read the scene's shared perception start after the one that computes it."""
    names = bundled_scene_names()[:6]
    planned = plan_trials(BenchSpec(scenes=names, methods="impact,cf_astar", trials=2))
    order = [(t.key.seed, t.key.method, t.key.scene) for t in planned]
    blocks = (names[:SCENE_BLOCK], names[SCENE_BLOCK:])
    assert SCENE_BLOCK == 4 and order == [
        (seed, m, s) for seed in range(2) for b in blocks for m in METHODS for s in b
    ]


def test_the_config_hash_follows_what_decides_a_result(tmp_path: Path):
    def hashes(**kw) -> dict[tuple[str, str], str]:
        spec = BenchSpec(**({"scenes": ("pitcher_mug",), "methods": "impact,cf_astar"} | kw))
        return {(t.key.scene, t.key.method): t.key.config_hash for t in plan_trials(spec)}

    base = hashes()
    manual = tmp_path / "costs.yaml"
    manual.write_text("pitcher: 3\n")
    other_costs = hashes(costs=f"manual:{manual}")
    # Methods without provider costs do not depend on --costs; the others do.
    assert other_costs["pitcher_mug", "cf_astar"] == base["pitcher_mug", "cf_astar"]
    assert other_costs["pitcher_mug", "impact"] != base["pitcher_mug", "impact"]
    manual.write_text("pitcher: 4\n")  # same option, other file contents
    assert (
        hashes(costs=f"manual:{manual}")["pitcher_mug", "impact"]
        != (other_costs["pitcher_mug", "impact"])
    )
    # Neither the executor nor the worker count nor the number of trials matter.
    assert hashes(executor="ray", workers=7, trials=5) == base
    # The scene file's contents do, wherever the file is.
    text = (library_dir() / "pitcher_mug.yaml").read_text()
    copy = tmp_path / "copy.yaml"
    copy.write_text(text)
    planned = plan_trials(BenchSpec(scenes=(str(copy),), methods="impact", trials=1))
    assert planned[0].key.scene == "pitcher_mug"
    assert planned[0].request.scene == str(copy.resolve())  # workers may run elsewhere
    assert planned[0].key.config_hash == base["pitcher_mug", "impact"]
    edited = tmp_path / "edited.yaml"
    edited.write_text(text + "\n# an edit\n")
    assert hashes(scenes=(str(edited),)) != base
    with pytest.raises(InputError, match="two different scenes are named 'pitcher_mug'"):
        plan_trials(BenchSpec(scenes=("pitcher_mug", str(edited)), methods="impact"))


def test_a_hung_trial_is_stopped_at_the_time_limit_and_the_run_goes_on(tmp_path: Path):
    """Issue 12, defect 1: a trial that never returned stalled the bench for good. Seed 0
    hangs in C code (IMPACT_BENCH_FAIL ...:hang); with one worker, seed 1 runs only once
    seed 0 has been stopped."""
    out = tmp_path / "hung"
    fail = "pitcher_mug:cf_astar:0:hang,pitcher_mug:cf_astar:1"
    args = ["bench", "--scenes", "pitcher_mug", "--methods", "cf_astar", "--trials", "2"]
    args += ["--workers", "1", "--quiet", "--trial-time-limit", "1", "--out", str(out)]
    res = impact(*args, env={FAIL_ENV: fail}, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "time limit in pitcher_mug:cf_astar:0: wall-clock limit of 1 s reached" in res.stderr
    assert "ran 2 trial(s) (1 error(s)), 1 at the time limit" in res.stderr
    with ResultStore(out / DB_NAME, create=False) as store:
        stored = {t.key.seed: t.result for t in store.trials()}
        (run,) = store.runs()
    assert stored[0].ended is TrialEnd.TIME_LIMIT and stored[0].status == WALL_CLOCK_LIMIT
    assert stored[0].plan_message == "wall-clock limit of 1 s reached"
    assert stored[0].error is None and not stored[0].success
    assert stored[1].ended is TrialEnd.ERROR
    assert run.status == "finished" and run.arguments["trial_time_limit_s"] == 1.0
    md = (out / "table.md").read_text()
    line = next(x for x in md.splitlines() if "`cf_astar`" in x)
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[3:5] == ["2", "1"] and cells[9].startswith("0.00% [")  # both failures
    assert "1 trial(s) stopped at the wall-clock limit" in md


class CannedExecutor:
    """Runs nothing: answers each request with `answer(request)`, in this process."""

    name, workers = "canned", 1

    def __init__(self, answer):
        self.answer, self.seeds = answer, []

    def run(self, requests):
        for r in requests:
            self.seeds.append(r.seed)
            yield r, self.answer(r)

    def close(self, abort: bool = False) -> None:
        pass


def finished(request: TrialRequest) -> TrialResult:
    return TrialResult(
        scene=request.scene,
        method=request.method,
        seed=request.seed,
        status="found",
        ended=TrialEnd.REACHED,
        reach_target=True,
        success=True,
    )


def test_retry_errors_runs_error_and_wall_clock_limited_trials_again(tmp_path: Path):
    spec = BenchSpec(scenes=("pitcher_mug",), methods="cf_astar", trials=3, out=tmp_path)

    def first(r: TrialRequest) -> TrialResult:
        if r.seed == 0:
            return time_limit_result(r, 600)
        return error_result(r, "RuntimeError: boom") if r.seed == 1 else finished(r)

    summary = run_bench(spec, executor_factory=lambda: CannedExecutor(first))
    assert (summary.ran, summary.errors, summary.time_limited) == (3, 1, 1)
    plain = CannedExecutor(finished)
    assert run_bench(spec, executor_factory=lambda: plain).ran == 0  # both are data
    retry = CannedExecutor(finished)
    spec = BenchSpec(**(spec.__dict__ | {"retry_errors": True}))
    summary = run_bench(spec, executor_factory=lambda: retry)
    assert sorted(retry.seeds) == [0, 1] and summary.skipped == 1
    with ResultStore(tmp_path / DB_NAME, create=False) as store:
        assert all(t.result.ended is TrialEnd.REACHED for t in store.trials())
        assert store.error_keys() == store.time_limited_keys() == set()


def session(sid: int) -> dict[int, int]:
    """Live (not zombie) processes of session `sid`: pid -> parent pid."""
    out = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, ValueError):
            text = stat.read_text()
            state, ppid, _, session_id = text[text.rindex(")") + 2 :].split()[:4]
            if int(session_id) == sid and state != "Z":
                out[int(stat.parent.name)] = int(ppid)
    return out


def trial_processes(bench: int) -> list[int]:
    """The bench's grandchildren: trials forked by its pool workers."""
    tree = session(bench)
    return [pid for pid, parent in tree.items() if tree.get(parent) == bench]


def described(pid: int) -> str:
    """A process's pid, state, what it waits in and its command line (or `gone`)."""
    with contextlib.suppress(OSError):
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        wchan = Path(f"/proc/{pid}/wchan").read_text()
        command = Path(f"/proc/{pid}/cmdline").read_text().replace("\0", " ")[:120]
        return f"{pid} {state} in {wchan or '-'}: {command}"
    return f"{pid}: gone"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
@pytest.mark.parametrize("how", ["ctrl-c", "sigkill"])
def test_stopping_a_bench_during_a_hung_trial_leaves_no_process_behind(tmp_path: Path, how: str):
    """The hung trial runs in a child of a pool worker and never runs Python again; Ctrl-C
    (SIGINT to the whole process group) or SIGKILL of the bench must still end it."""
    args = ["bench", "--scenes", "pitcher_mug", "--methods", "cf_astar", "--trials", "1"]
    args += ["--workers", "1", "--quiet", "--out", str(tmp_path / "run")]
    # An ignored SIGINT is inherited through exec, and Python then leaves it ignored (as a
    # shell does for a background job): start the bench with Python's own Ctrl-C, whatever
    # this test process has by now.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = subprocess.Popen(
            [sys.executable, "-c", APP, *args],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, FAIL_ENV: "pitcher_mug:cf_astar:0:hang"},
        )
    finally:
        signal.signal(signal.SIGINT, previous)
    try:
        deadline = time.monotonic() + 120
        while not trial_processes(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert trial_processes(proc.pid), "the hung trial never started"
        if how == "ctrl-c":
            os.killpg(proc.pid, signal.SIGINT)
            try:
                code = proc.wait(timeout=60)
            except subprocess.TimeoutExpired:  # say what was still running, and how
                raise AssertionError([described(p) for p in session(proc.pid)]) from None
            assert code == 130
        else:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
        deadline = time.monotonic() + 30
        while session(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not (left := session(proc.pid)), [described(p) for p in left]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
