"""The exported tool trajectory: JSON and CSV in the robot base frame (docs/captures.md)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from impact.outputs import write_atomically
from impact.planning.trajectory import Trajectory

TRAJECTORY_JSON, TRAJECTORY_CSV = "trajectory.json", "trajectory.csv"
CSV_COLUMNS = ("time_s", "x_m", "y_m", "z_m", "yaw_rad", "primitive")
FORMAT_VERSION = 1


def trajectory_json(trajectory: Trajectory, target: str) -> dict:
    """The JSON object: frame, units, speed limits and one row per waypoint."""
    return {
        "format": FORMAT_VERSION,
        "frame": "robot base (x forward, y left, z up; z = 0 the table top)",
        "units": {"time": "s", "position": "m", "yaw": "rad (about z, gripper closing axis)"},
        "tool_speed_m_s": trajectory.tool_speed_m_s,
        "yaw_rate_rad_s": trajectory.yaw_rate_rad_s,
        "duration_s": trajectory.duration_s,
        "target": target,
        "points": [
            {"t": p.t, "x": p.x, "y": p.y, "z": p.z, "yaw": p.yaw, "primitive": p.primitive}
            for p in trajectory.points
        ],
    }


def write_trajectory(trajectory: Trajectory, target: str, out: Path) -> tuple[Path, Path]:
    """Write trajectory.json and trajectory.csv into `out`; returns their paths."""
    data = trajectory_json(trajectory, target)

    def write_json(tmp: Path) -> None:
        tmp.write_text(json.dumps(data, indent=2) + "\n")

    def write_csv(tmp: Path) -> None:
        with tmp.open("w", newline="") as fh:
            rows = csv.writer(fh)
            rows.writerow(CSV_COLUMNS)
            for p in trajectory.points:
                rows.writerow(
                    [
                        f"{p.t:.4f}",
                        f"{p.x:.5f}",
                        f"{p.y:.5f}",
                        f"{p.z:.5f}",
                        f"{p.yaw:.5f}",
                        p.primitive,
                    ]
                )

    return (
        write_atomically(out / TRAJECTORY_JSON, write_json),
        write_atomically(out / TRAJECTORY_CSV, write_csv),
    )


def read_trajectory(path: Path) -> Trajectory:
    """A trajectory.json back (for `--execute` and tests)."""
    from impact.planning.trajectory import TrajectoryPoint

    data = json.loads(Path(path).read_text())
    points = tuple(
        TrajectoryPoint(p["t"], p["x"], p["y"], p["z"], p["yaw"], p["primitive"])
        for p in data["points"]
    )
    if any(not math.isfinite(v) for p in points for v in (p.t, p.x, p.y, p.z, p.yaw)):
        raise ValueError(f"{path}: a trajectory value is not finite")
    return Trajectory(points, data["tool_speed_m_s"], data["yaw_rate_rad_s"])
