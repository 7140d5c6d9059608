"""`impact bench --executor ray --address` against a real two-node Ray cluster on this machine.

The cluster is started with the `ray` CLI as a user would (a head and one worker node, one CPU
each) and stopped by the fixture's finalizer. Each `ray start` runs in a session of its own, so
the finalizer kills exactly the daemons this test started (their process groups and their
children) and never another Ray on the machine, as `ray stop` would.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from test_bench import impact, rows

pytest.importorskip("ray", reason="Ray is not installed (pip install impact[cluster])")

RAY = Path(sys.executable).with_name("ray")
HOST = "127.0.0.1"
START_TIMEOUT_S = 60.0
# Two cheap real trials: the cheapest method on one bundled scene.
BENCH = ["bench", "--scenes", "pitcher_mug", "--methods", "cf_astar", "--trials", "2", "--quiet"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _children(pid: int) -> set[int]:
    """Every live process whose parent chain reaches `pid` (Linux /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - found
        found |= frontier
    return found


def _in_groups(groups: set[int]) -> set[int]:
    pids = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getpgid(int(entry.name)) in groups:
                    pids.add(int(entry.name))
            except ProcessLookupError:
                continue
    return pids


def stop_cluster(groups: set[int]) -> None:
    """SIGKILL the process groups `ray start` made, and any children that left them."""
    for _ in range(3):
        members = _in_groups(groups)
        victims = members.union(*(_children(p) for p in members))
        if not victims:
            return
        for pid in victims:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        time.sleep(0.5)


def ray_start(*args: str, temp_dir: str, groups: set[int]) -> subprocess.CompletedProcess:
    proc = subprocess.Popen(
        [str(RAY), "start", f"--node-ip-address={HOST}", "--disable-usage-stats", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # its daemons stay in this process group: see stop_cluster
        env={**os.environ, "RAY_TMPDIR": temp_dir},
    )
    groups.add(proc.pid)
    try:
        out, _ = proc.communicate(timeout=START_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, "")


@pytest.fixture(scope="module")
def ray_cluster() -> Iterator[str]:
    """The address (HOST:PORT) of a head and one worker node, one CPU each."""
    # Ray's Unix socket paths live under the temp dir and must stay short: not under tmp_path.
    temp_dir = tempfile.mkdtemp(prefix="impact-ray-")
    groups: set[int] = set()
    port = free_port()
    address = f"{HOST}:{port}"
    try:
        head = ray_start(
            "--head",
            f"--port={port}",
            f"--ray-client-server-port={free_port()}",
            f"--dashboard-agent-listen-port={free_port()}",
            "--num-cpus=1",
            "--include-dashboard=false",
            f"--temp-dir={temp_dir}",
            temp_dir=temp_dir,
            groups=groups,
        )
        if head.returncode != 0:
            pytest.skip(f"`ray start --head` failed on this machine: {head.stdout[-500:]}")
        worker = ray_start(
            f"--address={address}",
            f"--dashboard-agent-listen-port={free_port()}",
            "--num-cpus=1",
            temp_dir=temp_dir,
            groups=groups,
        )
        if worker.returncode != 0:
            pytest.skip(f"`ray start --address` (a worker node) failed: {worker.stdout[-500:]}")
        yield address
    finally:
        stop_cluster(groups)
        shutil.rmtree(temp_dir, ignore_errors=True)


def test_a_two_node_ray_cluster_gives_the_rows_of_the_process_pool(
    ray_cluster: str, tmp_path: Path
):
    local, cluster = tmp_path / "local", tmp_path / "cluster"
    res = impact(*BENCH, "--workers", "2", "--out", str(local), timeout=120)
    assert res.returncode == 0, res.stderr
    res = impact(*BENCH, "--executor", "ray", "--address", ray_cluster, "--out", str(cluster))
    assert res.returncode == 0, res.stderr
    assert "on ray with 2 worker(s)" in res.stderr  # one CPU on each of the two nodes
    assert len(rows(cluster)) == 2
    assert rows(cluster) == rows(local)


def test_an_address_with_no_cluster_is_one_line_and_exit_2(tmp_path: Path):
    # Without the reachability check `ray.init` retried for minutes and ignored SIGTERM.
    nobody = f"{HOST}:{free_port()}"
    res = impact(*BENCH, "--executor", "ray", "--address", nobody, "--out", str(tmp_path / "x"))
    assert res.returncode == 2, res.stderr
    assert f"--address {nobody}: cannot reach Ray" in res.stderr
