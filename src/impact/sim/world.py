"""The PyBullet world: a table, the Panda at the origin and a scene's objects.

The table top is the plane z = 0; the robot base stands on it at the origin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from impact.scene.assets import build_asset, get_asset
from impact.scene.jitter import jittered_poses
from impact.scene.observation import Observation
from impact.scene.placement import Placement, footprint_in_world, resolve_placements
from impact.scene.spec import SceneSpec
from impact.sim._pybullet import pb
from impact.sim.cameras import render
from impact.sim.config import SimConfig
from impact.sim.panda import Panda
from impact.sim.rollout import ObjectPose, Rollout

if TYPE_CHECKING:
    from impact.sim.recording import CameraRecorder

TABLE_HALF_EXTENTS = (0.65, 0.70, 0.025)  # metres
TABLE_CENTRE = (0.50, 0.0, -0.025)  # metres: the top face at z = 0
TABLE_LABEL = "table"
ROBOT_LABEL = "robot"


@dataclass(frozen=True)
class Waypoint:
    """A tool-centre pose to pass through: x, y, z in metres, yaw in radians."""

    x: float
    y: float
    z: float
    yaw: float = 0.0

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])


class World:
    """One simulated trial's world. Build with `World.create`; close it (or use `with`)."""

    def __init__(
        self,
        client: int,
        spec: SceneSpec | None,  # None: a world built from perception (`sim.rehearsal`)
        config: SimConfig,
        placements: dict[str, Placement],
        bodies: dict[str, int],
        robot: Panda,
        table: int,
        seed: int,
    ):
        self.client = client
        self.spec = spec
        self.config = config
        self.placements = placements
        self.bodies = bodies
        self._inertial_inverse = {
            n: pb.invertTransform(*pb.getDynamicsInfo(b, -1, physicsClientId=client)[3:5])
            for n, b in bodies.items()
        }
        self.robot = robot
        self.table = table
        self.seed = seed
        self.object_names = tuple(bodies)
        self.time_s = 0.0

    @classmethod
    def create(
        cls,
        spec: SceneSpec,
        seed: int = 0,
        config: SimConfig | None = None,
        cache_dir: Path | None = None,
        visual: bool = True,
    ) -> World:
        """Spawn the scene with the seed's pose jitter, put the arm at the start, settle.
        With `visual=False` the robot has no visual meshes: the same physics, faster to
        build, but `observe` refuses (a trial whose observation is shared, `eval.trial`)."""
        config = config or SimConfig()
        rng = np.random.default_rng(seed)
        poses = jittered_poses(spec, rng, config.jitter_xy_m, config.jitter_yaw_deg, cache_dir)
        placements = resolve_placements(spec, poses, cache_dir)
        client = physics_client(config)
        try:
            table = spawn_table(client)
            robot = Panda(client, visual=visual)
            bodies = {name: _spawn_object(client, pl, cache_dir) for name, pl in placements.items()}
            world = cls(client, spec, config, placements, bodies, robot, table, seed)
            sx, sy, syaw = spec.start
            world.settle_at((sx, sy, config.start_height_m), math.radians(syaw))
            return world
        except Exception:
            pb.disconnect(physicsClientId=client)
            raise

    # -- lifetime -------------------------------------------------------------------------
    def close(self) -> None:
        if self.client is not None and pb.isConnected(physicsClientId=self.client):
            pb.disconnect(physicsClientId=self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- state ----------------------------------------------------------------------------
    def settle_at(self, tool_position, yaw: float) -> None:
        """Put the arm's tool at `tool_position` [m] and `yaw` [rad], let the objects settle
        for `settle_s`, and start the clock at 0."""
        self.robot.reset_to(tool_position, yaw)
        self.step_for(self.config.settle_s)
        self._sleep_at_rest()
        self.time_s = 0.0

    def _sleep_at_rest(self) -> None:
        """Let every object sleep below `SimConfig.sleep_threshold`, those at rest now."""
        threshold = self.config.sleep_threshold
        if threshold is None:
            return
        for body in self.bodies.values():
            linear, angular = pb.getBaseVelocity(body, physicsClientId=self.client)
            motion = sum(v * v for v in (*linear, *angular))
            pb.changeDynamics(
                body,
                -1,
                activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
                sleepThreshold=threshold,
                physicsClientId=self.client,
            )
            if motion < threshold:
                pb.changeDynamics(
                    body, -1, activationState=pb.ACTIVATION_STATE_SLEEP, physicsClientId=self.client
                )

    def step_for(self, seconds: float) -> None:
        """Advance the physics without new commands."""
        for _ in range(round(seconds / self.config.time_step_s)):
            pb.stepSimulation(physicsClientId=self.client)
            self.time_s += self.config.time_step_s

    def object_pose(self, name: str) -> ObjectPose:
        """Centre-of-mass position [m] and the object (link) frame's orientation now."""
        com, link_orn = self._poses(name)
        return ObjectPose(com, link_orn)

    def _poses(self, name: str) -> tuple[tuple[float, float, float], tuple[float, ...]]:
        """COM position and link orientation; PyBullet reports its inertial (principal) frame."""
        body = self.bodies[name]
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inv_pos, inv_orn = self._inertial_inverse[name]
        _, link_orn = pb.multiplyTransforms(pos, orn, inv_pos, inv_orn)
        return tuple(pos), tuple(link_orn)

    def object_poses(self) -> tuple[ObjectPose, ...]:
        return tuple(self.object_pose(n) for n in self.object_names)

    def origin_position(self, name: str) -> np.ndarray:
        """Link-origin position (footprint centre, bottom) of an object now, metres."""
        body = self.bodies[name]
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inv_pos, inv_orn = self._inertial_inverse[name]
        link_pos, _ = pb.multiplyTransforms(pos, orn, inv_pos, inv_orn)
        return np.asarray(link_pos)

    def footprint_at(self, name: str, pose: ObjectPose) -> np.ndarray:
        """(K, 2) world x, y [m] of an object's footprint polygon when its centre of mass and
        orientation are `pose` (a logged pose). Turned by the object's heading only: an
        object that tipped over keeps its standing outline."""
        pl = self.placements[name]
        c, s = math.cos(pl.yaw), math.sin(pl.yaw)
        local = (pl.footprint_xy - (pl.x, pl.y)) @ np.array([[c, -s], [s, c]])
        com_local = pb.getDynamicsInfo(self.bodies[name], -1, physicsClientId=self.client)[3]
        rot = np.asarray(pb.getMatrixFromQuaternion(pose.orientation)).reshape(3, 3)
        origin = np.asarray(pose.position) - rot @ np.asarray(com_local)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        return footprint_in_world(local, float(origin[0]), float(origin[1]), yaw)

    def object_yaw(self, name: str) -> float:
        """Heading [rad] of an object's x axis now."""
        x, y, z, w = self.object_pose(name).orientation
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def object_aabb(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World-axis bounding box (low, high) of an object's collision geometry, metres."""
        lo, hi = pb.getAABB(self.bodies[name], physicsClientId=self.client)
        return np.asarray(lo), np.asarray(hi)

    def tool_pose(self) -> tuple[np.ndarray, float]:
        return self.robot.tool_pose()

    def gripper_distance(self, name: str, max_distance_m: float = 0.5) -> float:
        """Closest-point distance [m] between the gripper (hand, fingers) and an object."""
        best = max_distance_m
        for link in (8, 9, 10):
            pts = pb.getClosestPoints(
                self.robot.body,
                self.bodies[name],
                max_distance_m,
                linkIndexA=link,
                physicsClientId=self.client,
            )
            for p in pts:
                best = min(best, p[8])
        return float(best)

    def labels_by_body(self) -> dict[int, str]:
        labels = {b: n for n, b in self.bodies.items()}
        labels[self.table] = TABLE_LABEL
        labels[self.robot.body] = ROBOT_LABEL
        return labels

    def observe(self) -> Observation:
        """Render every configured camera (front camera first)."""
        if not self.robot.visual:
            raise RuntimeError("this world was built without the robot's visual meshes")
        order = (*self.object_names, TABLE_LABEL, ROBOT_LABEL)
        by_body = self.labels_by_body()
        frames = tuple(render(self.client, c, by_body, order) for c in self.config.cameras)
        return Observation(frames=frames, object_names=self.object_names)

    # -- execution ------------------------------------------------------------------------
    def execute(
        self,
        waypoints: Sequence[Waypoint],
        stop_at: str | None = None,
        stop_distance_m: float = 0.01,
        recorder: CameraRecorder | None = None,
    ) -> Rollout:
        """Drive the tool centre along the waypoints; log contacts and object poses.

        With `stop_at`, execution also ends as soon as the gripper is within
        `stop_distance_m` of that object (the paper's trials end when the target is reached).
        A `recorder` (`sim/recording.py`) renders video frames on the way; it changes nothing.
        """
        from impact.sim.execution import run_waypoints

        return run_waypoints(self, list(waypoints), stop_at, stop_distance_m, recorder)


_WARM: set[str] = set()  # "robot" and the URDF files parsed by warm_mesh_cache


def warm_mesh_cache(spec: SceneSpec | None = None, cache_dir: Path | None = None) -> None:
    """Parse the Panda's meshes, and those of `spec`'s objects, once in this process.

    PyBullet keeps every mesh file it has parsed for the life of the process, and processes
    forked from it inherit them. A bench worker forks one child per trial (`eval/deadline.py`),
    so without this each trial parsed the Panda's visual and collision meshes again: the
    first `World.create` in a process took about 0.4 s against 0.14 s for the next, nearly
    all of it in the Panda's `loadURDF`. Loads into a throwaway client; geometry and results
    are the same either way. Does nothing for what it has loaded before.
    """
    todo = [] if spec is None else [build_asset(o.asset, o.scale, cache_dir) for o in spec.objects]
    urdfs = {str(m.urdf) for m in todo} - _WARM
    if "robot" in _WARM and not urdfs:
        return
    client = pb.connect(pb.DIRECT)
    try:
        if "robot" not in _WARM:
            Panda(client)
            Panda(client, visual=False)
            _WARM.add("robot")
        for urdf in sorted(urdfs):
            pb.loadURDF(urdf, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
            _WARM.add(urdf)
    finally:
        pb.disconnect(physicsClientId=client)


def physics_client(config: SimConfig) -> int:
    """A new PyBullet client (a window with `config.gui`) with gravity, the time step and
    the solver iterations of `config`."""
    client = pb.connect(pb.GUI if config.gui else pb.DIRECT)
    pb.resetSimulation(physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    pb.setTimeStep(config.time_step_s, physicsClientId=client)
    pb.setPhysicsEngineParameter(
        numSolverIterations=config.solver_iterations, physicsClientId=client
    )
    return client


def set_contact(client: int, body: int, contact: tuple[float, float, float, float]) -> None:
    """A body's contact coefficients: (lateral friction, rolling [m], spinning [m],
    restitution)."""
    lateral, rolling, spinning, restitution = contact
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=lateral,
        rollingFriction=rolling,
        spinningFriction=spinning,
        restitution=restitution,
        physicsClientId=client,
    )


def as_waypoints(poses) -> list[Waypoint]:
    """Waypoints from any poses with x, y, z [m] and yaw [rad] (a planner's)."""
    return [Waypoint(p.x, p.y, p.z, p.yaw) for p in poses]


def spawn_table(client: int) -> int:
    """The static table box, its top face at z = 0."""
    col = pb.createCollisionShape(
        pb.GEOM_BOX, halfExtents=TABLE_HALF_EXTENTS, physicsClientId=client
    )
    vis = pb.createVisualShape(
        pb.GEOM_BOX,
        halfExtents=TABLE_HALF_EXTENTS,
        rgbaColor=(0.78, 0.66, 0.50, 1.0),
        physicsClientId=client,
    )
    body = pb.createMultiBody(0, col, vis, basePosition=TABLE_CENTRE, physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=0.5, physicsClientId=client)
    return body


def _spawn_object(client: int, pl: Placement, cache_dir: Path | None) -> int:
    """Load an object's URDF standing at its placement; returns its body id."""
    model = build_asset(pl.asset, pl.scale, cache_dir)
    spec = get_asset(pl.asset)
    orn = pb.getQuaternionFromEuler((0.0, 0.0, pl.yaw))
    body = pb.loadURDF(
        str(model.urdf),
        basePosition=(pl.x, pl.y, pl.z + 1e-4),
        baseOrientation=orn,
        flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client,
    )
    contact = (spec.lateral_friction, spec.rolling_friction, spec.spinning_friction)
    set_contact(client, body, (*contact, spec.restitution))
    return body
