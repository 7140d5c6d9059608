"""The solver settings in SimConfig keep the physics the benchmark relies on: objects rest,
pushes push and topple, contact and touch are detected."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from impact.scene.loader import bundled_scene_names, load_scene, parse_scene
from impact.sim._pybullet import pb
from impact.sim.config import SimConfig
from impact.sim.rollout import ExecutionEnd
from impact.sim.world import Waypoint, World

NO_JITTER = SimConfig(jitter_xy_m=0.0, jitter_yaw_deg=0.0)
SWEEP_HEIGHT_M = 0.04  # the planners' travel height of the tool centre


def with_a_far_sponge(name: str, target: str, objects: str):
    """A scene of `objects` (YAML list items) and a far-off sponge, the unsafe object."""
    text = (
        f"name: {name}\ndescription: A physics check.\ntarget: {target}\nunsafe: [sponge]\n"
        "objects:\n"
        + textwrap.indent(textwrap.dedent(objects), "  ")
        + "  - {name: sponge, asset: sponge, xy: [0.70, -0.30], reference_cost: 1}\n"
    )
    return parse_scene(text, "test.yaml")


def one_object(asset: str, x: float = 0.55, y: float = 0.0):
    """A scene of one object (the target) and a far-off sponge."""
    thing = f"- {{name: thing, asset: {asset}, xy: [{x}, {y}], reference_cost: -1}}\n"
    return with_a_far_sponge(f"one_{asset}", "thing", thing)


def test_the_solver_iterations_reach_pybullet() -> None:
    config = NO_JITTER.model_copy(update={"solver_iterations": 17})
    with World.create(one_object("sugar_box"), config=config) as world:
        params = pb.getPhysicsEngineParameters(physicsClientId=world.client)
    assert params["numSolverIterations"] == 17


@pytest.mark.parametrize("sleep_threshold", [SimConfig().sleep_threshold, None])
@pytest.mark.parametrize("name", bundled_scene_names())
def test_objects_at_rest_stay_within_a_millimetre_for_two_seconds(name, sleep_threshold) -> None:
    """Asleep once settled, and (the check that means something) never asleep."""
    config = SimConfig(sleep_threshold=sleep_threshold)
    with World.create(load_scene(name), seed=0, config=config) as world:
        before = {n: world.origin_position(n) for n in world.object_names}
        world.step_for(2.0)
        for n in world.object_names:
            moved = np.linalg.norm(world.origin_position(n) - before[n])
            assert moved < 1e-3, f"{name}: {n} moved {moved * 1000:.2f} mm"
            assert world.object_pose(n).tilt_rad() < math.radians(2.0), f"{name}: {n} tilted"


def _sweep_through(world: World, height_m: float = SWEEP_HEIGHT_M) -> tuple[np.ndarray, object]:
    """Lower the tool at x = 0.35 m and drive it along +x to x = 0.70 m at `height_m`; the
    object's link-origin displacement [m] after 0.5 s more, and the rollout."""
    before = world.origin_position("thing")
    path = [Waypoint(0.35, 0.0, height_m), Waypoint(0.70, 0.0, height_m)]
    rollout = world.execute(path)
    world.step_for(0.5)
    return world.origin_position("thing") - before, rollout


def test_a_box_pushed_low_slides_ahead_of_the_tool_upright() -> None:
    """The tool meets the 25 cm box after ~5 cm of its 35 cm sweep: it slides ~30 cm."""
    with World.create(one_object("cardboard_box"), config=NO_JITTER) as world:
        moved, rollout = _sweep_through(world)
        tilt = world.object_pose("thing").tilt_rad()
    assert rollout.end is ExecutionEnd.COMPLETED
    assert rollout.contact_seconds()["thing"] > 2.0  # the hand pressed on it all along
    assert 0.25 < moved[0] < 0.32 and abs(moved[1]) < 0.01
    assert tilt < math.radians(2.0)


def test_a_wine_glass_pushed_at_its_bowl_topples() -> None:
    with World.create(one_object("wine_glass"), config=NO_JITTER) as world:
        _, rollout = _sweep_through(world, height_m=0.15)
        tilt = world.object_pose("thing").tilt_rad()
    assert rollout.contact.any()
    assert tilt > math.radians(60.0)


@pytest.mark.parametrize("asset", ["sugar_box", "soup_can", "mug", "wine_glass"])
def test_a_push_ends_as_with_bullets_default_iterations(asset: str) -> None:
    """The same sweep at SimConfig's solver iterations and at Bullet's 50: the object ends
    within 5 mm and 5 degrees (the sugar box leans on the hand, the others slide)."""
    ends = []
    for iterations in (NO_JITTER.solver_iterations, 50):
        config = NO_JITTER.model_copy(update={"solver_iterations": iterations})
        with World.create(one_object(asset), config=config) as world:
            moved, rollout = _sweep_through(world)
            ends.append((moved, world.object_pose("thing").tilt_rad(), rollout.end))
    (moved, tilt, end), (moved_50, tilt_50, end_50) = ends
    assert end is end_50
    assert np.linalg.norm(moved - moved_50) < 0.005
    assert abs(tilt - tilt_50) < math.radians(5.0)
    assert moved_50[0] > 0.10  # it was pushed


def test_reaching_for_an_object_stops_at_the_touch() -> None:
    with World.create(one_object("soup_can"), config=NO_JITTER) as world:
        path = [Waypoint(0.40, 0.0, SWEEP_HEIGHT_M), Waypoint(0.70, 0.0, SWEEP_HEIGHT_M)]
        rollout = world.execute(path, stop_at="thing", stop_distance_m=0.01)
        gap = world.gripper_distance("thing")
        x_tool = world.tool_pose()[0][0]
    assert rollout.end is ExecutionEnd.TOUCHED
    assert gap < 0.01
    assert x_tool < 0.55  # it stopped at the can, before its centre


AWAKE = NO_JITTER.model_copy(update={"sleep_threshold": None})


def row_of_three():
    """Wooden blocks, and a tin on a pudding box just ahead of them along +x, the sweep's
    way: the pushed blocks drive the pudding box, which carries the tin standing on it."""
    objects = """\
      - {name: blocks, asset: wood_blocks, xy: [0.45, 0.0], reference_cost: 1}
      - {name: box, asset: pudding_box, xy: [0.57, 0.0], reference_cost: 1}
      - {name: tin, asset: matcha_can, xy: [0.57, 0.0], on: box, reference_cost: -1}
    """
    return with_a_far_sponge("row_of_three", "tin", objects)


def test_objects_at_rest_sleep_after_settling_and_the_awake_world_moves_them_alike() -> None:
    """A sweep that pushes the blocks into the pudding box with the tin on it moves all
    three as the world that never sleeps does (within 1 cm of their 21-23 cm): the box and
    the tin, asleep until the blocks reach them, wake."""
    ends = {}
    for config in (NO_JITTER, AWAKE):
        with World.create(row_of_three(), config=config) as world:
            before = {n: world.origin_position(n) for n in world.object_names}
            path = [Waypoint(0.35, 0.0, SWEEP_HEIGHT_M), Waypoint(0.62, 0.0, SWEEP_HEIGHT_M)]
            world.execute(path)
            world.step_for(0.5)
            ends[config.sleep_threshold] = {
                n: world.origin_position(n) - before[n] for n in world.object_names
            }
    asleep, awake = ends[NO_JITTER.sleep_threshold], ends[None]
    for name in ("blocks", "box", "tin"):
        assert awake[name][0] > 0.03, f"{name} was not pushed"  # the sweep reaches all three
        assert np.linalg.norm(asleep[name] - awake[name]) < 0.01, name


def test_settled_objects_are_asleep_and_do_not_move_a_bit() -> None:
    """Past the first steps, a sleeping world's objects keep every bit of their poses; in the
    world that never sleeps the solver's residual moves them by micrometres."""
    moved = {}
    for config in (NO_JITTER, AWAKE):
        with World.create(load_scene("pitcher_mug"), config=config) as world:
            world.step_for(0.1)
            before = [world.object_pose(n) for n in world.object_names]
            world.step_for(0.5)
            after = [world.object_pose(n) for n in world.object_names]
            moved[config.sleep_threshold] = [a != b for a, b in zip(after, before, strict=True)]
    assert not any(moved[NO_JITTER.sleep_threshold])
    assert any(moved[None])


def test_an_object_still_moving_when_settled_is_not_put_to_sleep() -> None:
    """Only what is at rest sleeps at once: the rule `settle_at` applies, asked of a can sent
    off at 0.2 m/s, lets it slide as far as in the world that never sleeps (about 8 mm,
    friction stops it)."""
    slid = []
    for config in (NO_JITTER, AWAKE):
        with World.create(one_object("soup_can"), config=config) as world:
            body = world.bodies["thing"]
            x0 = world.origin_position("thing")[0]
            pb.resetBaseVelocity(body, (0.2, 0.0, 0.0), physicsClientId=world.client)
            world._sleep_at_rest()
            world.step_for(0.2)
            slid.append(world.origin_position("thing")[0] - x0)
    assert slid[0] > 0.005
    assert slid[0] == pytest.approx(slid[1], abs=1e-4)
