"""Time-parametrised waypoints: the executor's rule, and the files that carry them."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from impact.capture.export import read_trajectory, write_trajectory
from impact.planning.trajectory import time_parametrise
from impact.planning.types import Move, Push, Rotate, ToolWaypoint

WAYPOINTS = (
    ToolWaypoint(0.30, 0.0, 0.30, 0.0),
    ToolWaypoint(0.30, 0.0, 0.04, 0.0),  # down 26 cm: 2.6 s at 0.1 m/s
    ToolWaypoint(0.40, 0.0, 0.04, 0.0),  # move 10 cm: 1 s
    ToolWaypoint(0.40, 0.0, 0.04, math.pi / 2),  # rotate: 1.571 s at 1 rad/s
    ToolWaypoint(0.40, 0.05, 0.04, math.pi / 2),  # push 5 cm: 0.5 s
    ToolWaypoint(0.41, 0.05, 0.04, math.pi / 2),  # touch 1 cm: 0.1 s
)
PRIMITIVES = (
    Move((0.30, 0.0), (0.40, 0.0)),
    Rotate((0.40, 0.0), 0.0, math.pi / 2),
    Push((0.40, 0.0), (0.40, 0.05), "box", (0.40, 0.03), (0.0, 1.0), (0.0, 0.04), 0.0),
)


def test_times_follow_the_speed_limits() -> None:
    traj = time_parametrise(WAYPOINTS, PRIMITIVES, 0.10, 1.0)
    t = [p.t for p in traj.points]
    np.testing.assert_allclose(t, np.cumsum([0, 2.6, 1.0, math.pi / 2, 0.5, 0.1]), atol=1e-9)
    assert [p.primitive for p in traj.points] == [
        "start",
        "descend",
        "move",
        "rotate",
        "push",
        "touch",
    ]


def test_json_and_csv_carry_the_same_rows(tmp_path) -> None:
    traj = time_parametrise(WAYPOINTS, PRIMITIVES, 0.10, 1.0)
    json_path, csv_path = write_trajectory(traj, "cup", tmp_path)
    back = read_trajectory(json_path)
    assert back == traj
    with csv_path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["primitive"] for r in rows] == [p.primitive for p in traj.points]
    for r, p in zip(rows, traj.points, strict=True):
        assert float(r["time_s"]) == pytest.approx(p.t, abs=1e-4)
        assert float(r["yaw_rad"]) == pytest.approx(p.yaw, abs=1e-5)
