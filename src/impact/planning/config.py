"""Parameters of the contact-aware A* (paper Sec. IV-B-2 and appendix C) and the budgets."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from impact.scene.spec import START_HEIGHT_M


class AStarConfig(BaseModel):
    """Action costs C(a), the placement penalty P(s) and the push model (cells at 1 cm)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    lambda_m: float = Field(default=1.0, gt=0)  # λ_m: Move cost per cell travelled
    lambda_r: float = Field(default=1.8, gt=0)  # λ_r: cost of one Rotate
    lambda_p: float = Field(default=8.0, gt=0)  # λ_p: base cost of a Push
    lambda_s: float = Field(default=10.0, ge=0)  # λ_s: weight of M' at the push contact
    yaw_bins: int = Field(default=12, ge=1)  # yaw resolution over 180° (15° at 12 bins)
    max_rotate_bins: int = Field(default=3, ge=1)  # one Rotate turns at most this many bins (45°)
    push_max_m: float = Field(default=0.25, gt=0)  # D: displacement of an ideal push (25 cells)
    # Pushes the search tries, as fractions f of D: d = f D cos(φ)^γ (the robot may stop
    # pushing early; the paper's model is f = 1 only). Chosen on generated tuning scenes.
    push_fractions: tuple[float, ...] = (0.3, 0.6, 1.0)
    push_gamma: float = Field(default=1.3, gt=0)  # γ: d = D cos(φ)^γ
    push_max_angle_deg: float = Field(default=60.0, gt=0, lt=90)  # steeper pushes are refused
    max_pushes: int = Field(default=2, ge=0)  # pushes per plan (bounds the D in the state)
    max_pushes_per_object: int = Field(default=2, ge=0)
    # a push must cover this many more of the object's cells per cell of travel (not a graze)
    push_min_face_cells: int = Field(default=2, ge=0)
    w_mean: float = Field(default=0.3, ge=0)  # P(s): weight of the mean cost under the gripper
    w_contact: float = Field(default=3.0, ge=0)  # P(s): gripper overlaps a low-cost object
    w_proximity: float = Field(default=2.0, ge=0)  # P(s): closeness to high-cost objects
    proximity_m: float = Field(default=0.05, ge=0)  # the proximity penalty starts this close
    max_cell_cost: float = Field(default=9.0)  # a gripper over a cell of M' above this: invalid
    max_brush_cells: int = Field(default=12, ge=0)  # overlap with a pushable object allowed
    # How Moves and Rotates may touch pushable objects (the paper's leave the world as it
    # is; a gripper that touches a box while it moves drags the box along). Counted over the
    # objects' cells grown by `contact_margin_cells` ("leave") or not grown ("no_deeper"):
    #   "brush": up to `max_brush_cells` under the gripper, anywhere (the default);
    #   "no_deeper": no Move or Rotate leaves more of them under the gripper than before;
    #   "leave": once any is under the gripper, a Move or Rotate must leave fewer (or none).
    # Tried on the tuning set, not adopted (docs/architecture.md, "Why pushes miss").
    move_contact: Literal["brush", "no_deeper", "leave"] = "brush"
    contact_margin_cells: int = Field(default=1, ge=0)
    # A placement whose gripper comes within this many cells of a pushable object (counted
    # along the grid's axes: the footprint grown by a cross), without overlapping it, is
    # priced as touching it (w_contact): perceived boundaries are good to about a cell, and
    # a gripper that grazes a box drags it along. 0: only overlap counts.
    graze_margin_cells: int = Field(default=1, ge=0)
    # Directional variants only: a Move whose placement touches (or grazes) a pushable
    # object drags it along; it is refused when the object carried this far [m] along the
    # move would touch a high-cost object or the target (the push's own check). 0: off.
    drag_m: float = Field(default=0.06, ge=0)
    # Where the start is unusable at travel height, the search begins at every free descent
    # point within this much [m] of the nearest one (a transit is a way down, not across).
    descent_margin_m: float = Field(default=0.05, ge=0)
    # At a raised travel height, a target lower than the fingertips is reached by coming
    # straight down over it at the end, the placement at touch height checked like any
    # other (chosen on the tuning set; False: raised heights only for targets the gripper
    # meets up there).
    descend_to_target: bool = True
    # The goal is the gripper over a cell of the target whose column ends more than half a
    # cell above its fingertips at that height, not any cell of its footprint seen from
    # above (a bottle's shoulder below the fingers at its neck, a mug's handle below them).
    touch_at_fingers: bool = True

    @field_validator("push_fractions")
    @classmethod
    def _fractions(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if not v or any(not 0 < f <= 1 for f in v):
            raise ValueError(f"push fractions must be in (0, 1], at least one; got {list(v)}")
        return tuple(sorted(set(v)))


class Budget(BaseModel):
    """How much a planner may spend on one problem. Both families count their work, so that
    a plan does not depend on how fast the machine is or how busy: the A* in search steps,
    the sampling planners in iterations (`SamplingOptions.iterations`). The wall clock is
    only a safety cap, set well above what the counted budgets take here."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    time_s: float = Field(default=60.0, gt=0)  # wall-clock safety cap [s]
    # A* search steps over all travel heights of one plan: one per node expansion, and
    # `arrangement_steps` per arrangement D of the pushable objects whose tables the search
    # builds (about 10.5 s on the 2-core machine the defaults were measured on).
    steps: int = Field(default=500_000, ge=1)
    # What building one arrangement's tables (P(s) per bin, its cost-to-go) costs, in node
    # expansions, roughly: a least-squares ratio over the tuning sets' searches (scene seeds
    # 1 and 11) gave 1,586 with the long ones run to completion and 429 with them cut at
    # the budget (`benchmarks/astar_step_weight.py`); it only decides where they are cut.
    arrangement_steps: int = Field(default=1_500, ge=0)


class MotionConfig(BaseModel):
    """How a 2D plan becomes 3D tool waypoints."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    travel_height_m: float = Field(default=0.04, gt=0)  # tool centre above the table
    # Tried first, highest first, where the target's top reaches them: a higher hand keeps
    # the wrist and forearm 6 cm further above what stands between the tool and the base.
    raised_travel_heights_m: tuple[float, ...] = (0.10,)
    approach_height_m: float = Field(default=START_HEIGHT_M, gt=0)  # the start pose's height
    # A transit flies at least this far [m] above the fingertips' clearance of what it passes.
    transit_clearance_m: float = Field(default=0.02, ge=0)
    min_touch_height_m: float = Field(default=0.015, gt=0)  # lowest the tool goes at the end
    touch_overshoot_m: float = Field(default=0.03, ge=0)  # last move toward the target
    # The tool yaw minus its bearing from the robot base [rad] that the arm can hold: the
    # Panda's joint 7 takes the yaw (q7 = bearing + π/4 − yaw within ±2.897 rad), 0.1 rad
    # kept in reserve. Waypoint yaws (the gripper is symmetric under a half turn) are chosen
    # inside it so that every turn is the short one the planner checked.
    yaw_window_rad: tuple[float, float] = (-2.01, 3.58)
    # Tool positions where the executor's planar posture cannot hold the tool (nearer the
    # base axis than about 0.27 m or farther than about 0.80 m at 0.10 m high,
    # `robot.kinematics.planar_reach_m`) are invalid for every planner, the way down
    # included. False only for maps in no robot's frame (hand-made test maps).
    arm_reach: bool = True
