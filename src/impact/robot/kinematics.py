"""Forward kinematics of the Panda from its URDF, and the executor's closed-form planar IK.

The executor holds the arm in the vertical plane through the base axis and the tool
(`planar_ik`): joint 1 at the tool's bearing, joints 3 and 5 at zero, joints 2, 4 and 6 a
planar chain with the elbow up and the hand pointing down, joint 7 the hand's yaw. Where the
wrist and forearm stand then depends on the tool's position only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from impact.robot.urdf import BASE_LINK, panda_urdf

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
TOOL_LINK = "panda_grasptarget"  # between the fingertips, 0.105 m below the hand

# The arm in its own vertical plane (joints 1, 3 and 5 not bending it sideways), in (r, z):
# r the distance from the base axis, z the height; the URDF's joint origins at the zero pose
# (tests check them against `link_transforms`). Literals, so that the executor's IK stays
# bit-identical to what it was before it moved here.
_SHOULDER = np.array([0.0, 0.333])  # joint 2
_UPPER_ARM = np.array([0.0825, 0.316])  # joint 2 -> joint 4 at q2 = 0
_FOREARM = np.array([-0.0825, 0.384])  # joint 4 -> joint 6 at q2 = q4 = 0
_WRIST_TO_TOOL = np.array([0.088, -0.212])  # joint 6 -> tool centre, hand pointing down


@lru_cache(maxsize=1)
def joint_limits() -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits (7,) [rad] of the arm joints, from the URDF."""
    urdf = panda_urdf()
    joints = [urdf.joint(name) for name in ARM_JOINTS]
    return np.array([j.lower for j in joints]), np.array([j.upper for j in joints])


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """(3, 3) rotation by angle [rad] about the unit axis (Rodrigues)."""
    x, y, z = axis
    c, s, v = math.cos(angle), math.sin(angle), 1.0 - math.cos(angle)
    return np.array(
        [
            [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
        ]
    )


def link_transforms(q: Sequence[float], fingers_m: float = 0.0) -> dict[str, np.ndarray]:
    """World transform (4, 4) of every link frame (the URDF's link frames, base at the
    origin) for arm joints q (7,) [rad] and each finger's travel `fingers_m` [m] (0: closed)."""
    urdf = panda_urdf()
    values = dict(zip(ARM_JOINTS, (float(v) for v in q), strict=True))
    values.update(dict.fromkeys(FINGER_JOINTS, float(fingers_m)))
    frames = {BASE_LINK: np.eye(4)}
    for joint in urdf.joints:
        local = joint.origin.copy()
        value = values.get(joint.name, 0.0)
        if joint.kind in ("revolute", "continuous"):
            local[:3, :3] = local[:3, :3] @ _axis_rotation(joint.axis, value)
        elif joint.kind == "prismatic":
            local[:3, 3] += local[:3, :3] @ (joint.axis * value)
        frames[joint.child] = frames[joint.parent] @ local
    return frames


def joint7(bearing: float, yaw: float) -> float:
    """Joint 7 [rad, wrapped to ±π] that gives the hand `yaw` with the arm in its plane at
    `bearing` (joints 3 and 5 at zero, the hand pointing down)."""
    return (bearing + math.pi / 4 - yaw + math.pi) % (2 * math.pi) - math.pi


# The planar chain's constants, as the closed form below uses them (computed once, by the
# same numpy expressions each call used to evaluate).
_L1 = float(np.linalg.norm(_UPPER_ARM))
_L2 = float(np.linalg.norm(_FOREARM))
_A_U = math.atan2(_UPPER_ARM[0], _UPPER_ARM[1])
_A_F = math.atan2(_FOREARM[0], _FOREARM[1])
_W_R, _W_Z = (float(v) for v in _WRIST_TO_TOOL)
_S_R, _S_Z = (float(v) for v in _SHOULDER)


def planar_ik(
    position: Sequence[float],
    yaw: float,
    lower: Sequence[float] | None = None,
    upper: Sequence[float] | None = None,
) -> np.ndarray | None:
    """Closed-form arm joints (7,) [rad] that put the tool centre at `position` [m] pointing
    down with its x axis at heading `yaw` [rad], the arm in the vertical plane through the
    base axis and the tool: joint 1 at the tool's bearing, joints 3 and 5 at zero, the elbow
    up, joint 6 keeping the hand pointing down and joint 7 taking the yaw. None where that
    posture cannot reach the pose within the joint limits (7,) [rad], the URDF's unless
    given.

    Scalar arithmetic (the executor calls it every physics step), in the order of the
    vector form it replaced, so the joints are the same bits
    (`tests/robot/test_kinematics.py`)."""
    if lower is None or upper is None:
        lower, upper = joint_limits()
    x, y, z = (float(v) for v in position)
    bearing = math.atan2(y, x)
    w_r = (math.hypot(x, y) - _W_R) - _S_R  # the wrist (joint 6) from the shoulder
    w_z = (z - _W_Z) - _S_Z
    c = (w_r * w_r + w_z * w_z - _L1 * _L1 - _L2 * _L2) / (2 * _L1 * _L2)
    if abs(c) > 1.0:
        return None
    gamma = math.atan2(w_r, w_z)
    lo = [float(v) - 1e-9 for v in lower]
    hi = [float(v) + 1e-9 for v in upper]
    q7 = joint7(bearing, yaw)
    for delta in (math.acos(c), -math.acos(c)):
        a = gamma + math.atan2(_L2 * math.sin(delta), _L1 + _L2 * math.cos(delta))
        q2 = a - _A_U
        q4 = delta - _A_U + _A_F
        q6 = q2 - q4
        q = (bearing, q2, 0.0, q4, 0.0, q6, q7)
        if all(v >= lo[i] and v <= hi[i] for i, v in enumerate(q)):
            return np.array(q)
    return None


# The planar posture's reach at a height is found on this grid of distances [m] from the
# base axis (vectorised), then refined at both ends by bisection with `planar_ik` itself.
_REACH_PROBES_M = np.arange(0.0, 0.9, 0.001)
REACH_TOLERANCE_M = 1e-4


def _holds_at_bearing_zero(reach_m: np.ndarray, tool_z_m: float) -> np.ndarray:
    """`planar_ik((r, 0, z), π/4) is not None` for every r of `reach_m` (N,), vectorised:
    the same closed form (joint 1 and joint 7 at zero, joints 3 and 5 at zero)."""
    lower, upper = joint_limits()
    wrist = np.stack(
        [reach_m - _WRIST_TO_TOOL[0] - _SHOULDER[0],
         np.full_like(reach_m, tool_z_m - _WRIST_TO_TOOL[1] - _SHOULDER[1])],
        axis=-1,
    )  # fmt: skip
    l1, l2 = np.linalg.norm(_UPPER_ARM), np.linalg.norm(_FOREARM)
    a_u = math.atan2(_UPPER_ARM[0], _UPPER_ARM[1])
    a_f = math.atan2(_FOREARM[0], _FOREARM[1])
    c = (np.einsum("ij,ij->i", wrist, wrist) - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    ok = np.abs(c) <= 1.0
    gamma = np.arctan2(wrist[:, 0], wrist[:, 1])
    acos = np.arccos(np.clip(c, -1.0, 1.0))
    holds = np.zeros(reach_m.shape, dtype=bool)
    for delta in (acos, -acos):
        a = gamma + np.arctan2(l2 * np.sin(delta), l1 + l2 * np.cos(delta))
        q2 = a - a_u
        q4 = delta - a_u + a_f
        q6 = q2 - q4
        inside = np.ones(reach_m.shape, dtype=bool)
        for k, q in ((1, q2), (3, q4), (5, q6)):
            inside &= (q >= lower[k] - 1e-9) & (q <= upper[k] + 1e-9)
        holds |= ok & inside
    return holds


@lru_cache(maxsize=1024)
def planar_reach_m(tool_z_m: float) -> tuple[float, float]:
    """(nearest, farthest) distance [m] from the base axis at which `planar_ik` holds the
    tool centre at height `tool_z_m` [m], pointing down (joint 7 at zero; its yaw is the
    waypoints' business, `planning.waypoints`); (inf, -inf) where it holds it nowhere.
    Within the band every reach works (the two-link arm's reach at a height is one
    interval; `tests/planning/test_reach.py` scans it)."""

    def holds(reach: float) -> bool:
        return planar_ik((reach, 0.0, tool_z_m), math.pi / 4) is not None

    probes = _REACH_PROBES_M
    inside = np.flatnonzero(_holds_at_bearing_zero(probes, tool_z_m))
    # The vectorised form may differ from planar_ik in the last bits at an edge: step
    # inward until planar_ik itself holds the tool there.
    while len(inside) and not holds(probes[inside[0]]):
        inside = inside[1:]
    while len(inside) and not holds(probes[inside[-1]]):
        inside = inside[:-1]
    if not len(inside):
        return (math.inf, -math.inf)

    def edge(good: float, bad: float) -> float:
        while abs(bad - good) > REACH_TOLERANCE_M:
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if holds(mid) else (good, mid)
        return good

    step = float(probes[1] - probes[0])
    first, last = probes[inside[0]], probes[inside[-1]]
    return (float(edge(first, first - step)), float(edge(last, last + step)))


def planar_reach_between_m(z_low_m: float, z_high_m: float) -> tuple[float, float]:
    """The reach band [m] that holds at every height from `z_low_m` to `z_high_m` [m] (a
    vertical descent or climb): the largest nearest and the smallest farthest reach over
    both ends and the whole 5 mm heights between (`planar_reach_m`, so that every height
    but the ends is one `warm_reach` computed)."""
    lo, hi = sorted((float(z_low_m), float(z_high_m)))
    inner = range(math.floor(lo / 0.005) + 1, math.ceil(hi / 0.005))
    heights = (lo, *(round(0.005 * k, 6) for k in inner), hi)
    bands = [planar_reach_m(round(z, 6)) for z in heights]
    return (max(b[0] for b in bands), min(b[1] for b in bands))


def warm_reach(heights_m: Sequence[float] = tuple(0.005 * k for k in range(121))) -> None:
    """Compute `planar_reach_m` at the planners' grid heights once, in a process that
    forks trials (`eval.executors`), so that every trial inherits them."""
    for z in heights_m:
        planar_reach_m(round(float(z), 6))


def planar_reachable(xy_m: np.ndarray, tool_z_m: float) -> np.ndarray:
    """(...,) bool: whether the executor's planar posture holds the tool over each of the
    points `xy_m` (..., 2) [m] at height `tool_z_m` [m] (within `planar_reach_m`). Outside,
    the executor falls back to PyBullet's IK, which does not get there either: on a
    generated scene with the start at x = 0.21 m, a descent point 0.244 m from the base
    axis at 0.10 m high left the tool stalled 2 cm short of it, and a plan along the far
    edge of another stalled at 0.807 m, planar IK's end at that height
    (`docs/architecture.md`, "One robot model")."""
    near, far = planar_reach_m(round(float(tool_z_m), 6))
    reach = np.hypot(xy_m[..., 0], xy_m[..., 1])
    return (reach >= near) & (reach <= far)
