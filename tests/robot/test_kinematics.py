"""Forward kinematics from the URDF against PyBullet, and the executor's planar IK: the same
joints as before it moved from `impact.sim.panda`, and the tool where it was asked to be."""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.robot.kinematics import (
    ARM_JOINTS,
    TOOL_LINK,
    joint7,
    joint_limits,
    link_transforms,
    planar_ik,
)
from impact.robot.urdf import panda_urdf

# planar_ik's joints before the move, printed with repr() from `Panda.planar_ik` at the
# previous commit: ((x, y, z), yaw) -> q, or None.
KNOWN_IK = (
    (
        ((0.45, -0.2, 0.04), 0.3),
        (
            -0.4182243295792291,
            0.4144414182777491,
            0.0,
            -2.399527397098777,
            0.0,
            2.813968815376526,
            0.06717383381821929,
        ),
    ),
    (
        ((0.55, 0.0, 0.10), -1.2),
        (
            0.0,
            0.37296549269475626,
            0.0,
            -2.2221990185788143,
            0.0,
            2.5951645112735706,
            1.9853981633974485,
        ),
    ),
    (
        ((0.65, 0.3, 0.25), 2.9),
        (
            0.43240777557053783,
            0.5924884390431504,
            0.0,
            -1.4134747366827365,
            0.0,
            2.0059631757258867,
            -1.6821940610320139,
        ),
    ),
    (
        ((0.78, 0.1, 0.04), -3.0),
        (
            0.12750955821523827,
            1.6650195326377029,
            0.0,
            -0.03873922630046234,
            0.0,
            1.7037587589381653,
            -2.3702775855668996,
        ),
    ),
    (
        ((0.35, 0.25, 0.10), 1.0),
        (
            0.6202494859828215,
            0.12337935483664814,
            0.0,
            -2.631122665483131,
            0.0,
            2.7545020203197788,
            0.40564764938026965,
        ),
    ),
    (
        ((0.30, -0.05, 0.02), 0.0),
        (
            -0.16514867741462685,
            0.24158901070140798,
            0.0,
            -2.957151884652618,
            0.0,
            3.198740895354026,
            0.6202494859828214,
        ),
    ),
    (((0.70, -0.45, 0.15), -2.0), None),
    (((0.95, 0.0, 0.04), 0.0), None),
    (((0.05, 0.0, 0.04), 0.0), None),
)


@pytest.fixture(scope="module")
def panda():
    from impact.sim._pybullet import pb
    from impact.sim.panda import Panda

    client = pb.connect(pb.DIRECT)
    yield pb, client, Panda(client)
    pb.disconnect(client)


def test_link_frames_match_pybullet(panda):
    """Every link frame from `link_transforms` is PyBullet's world link frame to 1e-6 m (and
    1e-6 in rotation) at random arm joints, fingers closed."""
    pb, client, robot = panda
    lower, upper = joint_limits()
    names = [
        pb.getJointInfo(robot.body, j, physicsClientId=client)[12].decode()
        for j in range(pb.getNumJoints(robot.body, physicsClientId=client))
    ]
    rng = np.random.default_rng(3)
    worst = 0.0
    for q in rng.uniform(lower, upper, (6, 7)):
        for j, qj in enumerate(q):
            pb.resetJointState(robot.body, j, qj, physicsClientId=client)
        for j in (9, 10):
            pb.resetJointState(robot.body, j, 0.0, physicsClientId=client)
        frames = link_transforms(q)
        for j, name in enumerate(names):
            state = pb.getLinkState(
                robot.body, j, computeForwardKinematics=True, physicsClientId=client
            )
            rot = np.asarray(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            worst = max(
                worst,
                np.abs(np.asarray(state[4]) - frames[name][:3, 3]).max(),
                np.abs(rot - frames[name][:3, :3]).max(),
            )
    assert worst < 1e-6


def test_joint_limits_are_pybullets(panda):
    robot = panda[2]
    lower, upper = joint_limits()
    assert lower.tolist() == robot.lower and upper.tolist() == robot.upper


@pytest.mark.parametrize(("pose", "expected"), KNOWN_IK)
def test_planar_ik_gives_the_joints_it_gave_before_the_move(pose, expected):
    q = planar_ik(*pose)
    if expected is None:
        assert q is None
    else:
        assert q.tolist() == list(expected)  # bit for bit


def _vector_planar_ik(position, yaw, lower, upper):
    """`planar_ik` as it was written before its scalar form: numpy vectors in (r, z)."""
    from impact.robot.kinematics import _FOREARM, _SHOULDER, _UPPER_ARM, _WRIST_TO_TOOL, joint7

    x, y, z = (float(v) for v in position)
    bearing = math.atan2(y, x)
    wrist = np.array([math.hypot(x, y), z]) - _WRIST_TO_TOOL - _SHOULDER
    l1, l2 = np.linalg.norm(_UPPER_ARM), np.linalg.norm(_FOREARM)
    a_u = math.atan2(_UPPER_ARM[0], _UPPER_ARM[1])
    a_f = math.atan2(_FOREARM[0], _FOREARM[1])
    c = (wrist @ wrist - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(c) > 1.0:
        return None
    gamma = math.atan2(wrist[0], wrist[1])
    for delta in (math.acos(c), -math.acos(c)):
        a = gamma + math.atan2(l2 * math.sin(delta), l1 + l2 * math.cos(delta))
        q2 = a - a_u
        q4 = delta - a_u + a_f
        q6 = q2 - q4
        q = np.array([bearing, q2, 0.0, q4, 0.0, q6, joint7(bearing, yaw)])
        if np.all(q >= np.asarray(lower) - 1e-9) and np.all(q <= np.asarray(upper) + 1e-9):
            return q
    return None


def test_planar_ik_is_its_vector_form_bit_for_bit():
    """The scalar closed form gives the vector form's joints, bit for bit, or None where it
    does (the executor's targets, and so the simulated trials, stay what they were)."""
    rng = np.random.default_rng(11)
    lower, upper = joint_limits()
    solved = 0
    for pos, yaw in zip(
        rng.uniform([-0.9, -0.9, -0.1], [0.9, 0.9, 0.9], (20000, 3)),
        rng.uniform(-7, 7, 20000),
        strict=True,
    ):
        want = _vector_planar_ik(pos, yaw, lower, upper)
        got = planar_ik(pos, yaw)
        assert (got is None) == (want is None)
        if want is not None:
            solved += 1
            assert got.tobytes() == want.tobytes()
    assert solved > 5000


def test_the_simulated_panda_uses_the_moved_ik(panda):
    """`Panda.planar_ik` (with PyBullet's limits) is `planar_ik` (with the URDF's)."""
    _, _, robot = panda
    rng = np.random.default_rng(5)
    for pos, yaw in zip(
        rng.uniform([-0.1, -0.8, -0.05], [0.9, 0.8, 0.4], (300, 3)),
        rng.uniform(-4, 4, 300),
        strict=True,
    ):
        a, b = robot.planar_ik(pos, yaw), planar_ik(pos, yaw)
        assert (a is None and b is None) or np.array_equal(a, b)


def test_planar_ik_puts_the_tool_on_the_pose_pointing_down():
    """By the URDF's own kinematics: the tool centre within 1e-9 m of the pose, its z axis
    straight down and its x axis at the yaw; joints 3 and 5 at zero, joint 1 at the bearing.
    This also checks the planar chain's literal lengths against the URDF."""
    rng = np.random.default_rng(11)
    solved = 0
    for pos, yaw in zip(
        rng.uniform([0.2, -0.6, 0.0], [0.8, 0.6, 0.3], (200, 3)),
        rng.uniform(-3, 3, 200),
        strict=True,
    ):
        q = planar_ik(pos, yaw)
        if q is None:
            continue
        solved += 1
        tool = link_transforms(q)[TOOL_LINK]
        assert np.abs(tool[:3, 3] - pos).max() < 1e-9
        assert tool[2, 2] == pytest.approx(-1.0, abs=1e-12)
        heading = math.atan2(tool[1, 0], tool[0, 0])
        assert math.remainder(heading - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        assert q[2] == 0.0 and q[4] == 0.0
        assert q[0] == pytest.approx(math.atan2(pos[1], pos[0]))
    assert solved > 100


def test_joint7_turns_the_hand_by_the_yaw():
    assert joint7(0.0, 0.0) == pytest.approx(math.pi / 4)
    assert joint7(0.3, 0.3 + math.pi / 4) == pytest.approx(0.0)
    assert -math.pi <= joint7(2.0, -3.0) < math.pi


def test_the_urdf_has_the_arm_and_its_hulls():
    urdf = panda_urdf()
    assert [urdf.joint(n).kind for n in ARM_JOINTS] == ["revolute"] * 7
    for i in range(1, 8):
        (hull,) = urdf.link_hulls(f"panda_link{i}")
        assert hull.vertices.shape[1] == 3 and len(hull.faces) >= 4
    assert len(urdf.link_hulls("panda_leftfinger")) == 1
    assert urdf.link_hulls("panda_link8") == ()
