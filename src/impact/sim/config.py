"""Settings of the simulated world and of trajectory execution (units in each field)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from impact.scene.spec import START_HEIGHT_M


class CameraConfig(BaseModel):
    """One pinhole camera looking at the table."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    eye: tuple[float, float, float]  # metres, world frame
    target: tuple[float, float, float]  # metres, the point it looks at
    fov_deg: float = Field(default=55.0, gt=5, lt=150)  # vertical field of view, degrees
    width: int = Field(default=640, ge=16)  # pixels
    height: int = Field(default=480, ge=16)  # pixels
    near_m: float = Field(default=0.05, gt=0)
    far_m: float = Field(default=3.0, gt=0)


def default_cameras() -> tuple[CameraConfig, ...]:
    """Front (the VLM's view, facing the robot across the table) and two side cameras."""
    centre = (0.52, 0.0, 0.04)
    return (
        CameraConfig(name="front", eye=(1.30, 0.0, 0.70), target=centre),
        CameraConfig(name="left", eye=(0.12, 0.75, 0.70), target=centre),
        CameraConfig(name="right", eye=(0.12, -0.75, 0.70), target=centre),
    )


class SimConfig(BaseModel):
    """The PyBullet world: time step, jitter, robot control limits and execution stops."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    time_step_s: float = Field(default=1.0 / 240.0, gt=0)  # physics step, seconds (240 Hz)
    # Sequential-impulse iterations per step (PyBullet's numSolverIterations; Bullet's default
    # is 50). Neighbouring objects in clutter share solver islands whose summed residual rarely
    # meets Bullet's 1e-7 stop, so steps run them all: 77-90 % of a step at 50. At 20, rest
    # drift stays under 0.05 mm over 2 s and pushes end as at 50 (benchmarks/physics_step.py,
    # tests/sim/test_physics_settings.py); at 10 a pushed bowl stack went half as far.
    solver_iterations: int = Field(default=20, ge=1)
    # Objects at rest once settled sleep until something wakes them: the arm's or a moving
    # object's bounding box meeting theirs (Bullet's islands). A resting object on the table
    # costs most of a step (all at rest, a quarter asleep: benchmarks/physics_step.py); one whose
    # motion (Bullet's Σ v² + ω², m²/s² and rad²/s²) is below this sleeps at once, one
    # still moving once it has stayed below it for Bullet's 2 s. None: nothing ever sleeps,
    # the physics of the tables before this setting (benchmarks/configs/no_sleeping.yaml;
    # docs/architecture.md, "The simulated world").
    sleep_threshold: float | None = Field(default=1e-4, gt=0)
    gui: bool = False  # open PyBullet's window instead of DIRECT mode
    jitter_xy_m: float = Field(default=0.005, ge=0)  # sigma of the per-trial position jitter
    jitter_yaw_deg: float = Field(default=3.0, ge=0)  # sigma of the per-trial yaw jitter
    settle_s: float = Field(default=0.3, ge=0)  # simulated time objects settle after spawning
    start_height_m: float = Field(default=START_HEIGHT_M, gt=0)  # tool-centre height at start
    tool_speed_m_s: float = Field(default=0.10, gt=0)  # speed limit of the tool centre
    yaw_rate_rad_s: float = Field(default=1.0, gt=0)  # speed limit of the tool's yaw
    tracking_tolerance_m: float = Field(default=0.02, gt=0)  # how far the command may lead
    goal_tolerance_m: float = Field(default=0.002, gt=0)  # "at the last waypoint"
    stuck_after_s: float = Field(default=2.0, gt=0)  # no progress for this long -> stuck
    time_limit_s: float = Field(default=120.0, gt=0)  # simulated seconds per execution
    pose_log_interval_s: float = Field(default=0.1, gt=0)  # object poses are logged this often
    ik_iterations: int = Field(default=30, ge=1)
    # A robot link touches an object when a contact point between them is at most this far
    # apart (Bullet's signed distance, metres). Bullet reports contact points up to its
    # contact breaking threshold, so links 1-20 mm from an object came back as "contacts"
    # with no force; points that carry force lie within 0.35 mm (benchmarks/contact_distances.py;
    # docs/architecture.md, "Trials and metrics"). What counts as touched decides path cost,
    # contact duration and success (the paper's metrics, Sec. V-D).
    touch_distance_m: float = Field(default=0.0005, ge=0)
    cameras: tuple[CameraConfig, ...] = Field(default_factory=default_cameras)
