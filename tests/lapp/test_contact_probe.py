"""The contact probe behind the LAPP labels: known answers on a two-object scene."""

from __future__ import annotations

import numpy as np
import pytest
from lapp_scenes import TWO_OBJECTS

from impact.scene.loader import load_scene
from impact.sim.contact_probe import ProbeOptions, touched_objects
from impact.sim.world import World

SUGAR_TOP_M = 0.175  # the sugar box's height; the can is 0.101 m tall


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("probe") / "lapp_two.yaml"
    path.write_text(TWO_OBJECTS)
    with World.create(load_scene(path), seed=0) as w:
        yield w


def test_tool_inside_an_object_touches_it_and_high_above_touches_nothing(world):
    sugar, can = world.placements["sugar"], world.placements["can"]
    above = SUGAR_TOP_M + 0.2
    configs = np.array(
        [
            [sugar.x, sugar.y, 0.09, 0.0],  # the fingers inside the box
            [can.x, can.y, 0.05, 0.0],
            [sugar.x, sugar.y, above, 0.0],
            [can.x, can.y, above, 0.0],
        ]
    )
    assert touched_objects(world, configs) == [("sugar",), ("can",), (), ()]


def test_a_touch_distance_reaches_objects_just_below_the_fingers(world):
    sugar = world.placements["sugar"]
    # The fingertips hang about a centimetre below the tool centre: 3 cm above the top
    # leaves a gap of about 2 cm, which no contact closes but a 5 cm distance does.
    config = np.array([[sugar.x, sugar.y, SUGAR_TOP_M + 0.03, 0.0]])
    assert touched_objects(world, config) == [()]
    assert touched_objects(world, config, ProbeOptions(touch_distance_m=0.05)) == [("sugar",)]


def test_probing_puts_the_arm_back_and_moves_no_object(world):
    tool_before, yaw_before = world.tool_pose()
    poses_before = world.object_poses()
    sugar = world.placements["sugar"]
    touched_objects(world, np.array([[sugar.x, sugar.y, 0.09, 0.5]]))
    tool_after, yaw_after = world.tool_pose()
    np.testing.assert_allclose(tool_after, tool_before, atol=1e-9)
    assert yaw_after == pytest.approx(yaw_before, abs=1e-9)
    assert world.object_poses() == poses_before


def test_bad_configurations_are_refused(world):
    with pytest.raises(ValueError, match="out of the planar posture's reach"):
        touched_objects(world, np.array([[2.0, 0.0, 0.1, 0.0]]))
    with pytest.raises(ValueError, match=r"shape \(N, 4\)"):
        touched_objects(world, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        touched_objects(world, np.array([[0.5, 0.0, np.nan, 0.0]]))
