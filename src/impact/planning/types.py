"""The planning problem and result every planner shares (cf. OMPL's PlannerStatus)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from impact.costmap.maps import CostMaps
from impact.planning.config import AStarConfig, Budget, MotionConfig
from impact.planning.gripper import GripperFootprint


class PlanStatus(StrEnum):
    """How a planner's solve ended."""

    FOUND = "found"
    NO_PATH = "no_path"  # the search space was exhausted: no plan exists under the rules
    BUDGET_EXHAUSTED = "budget_exhausted"  # counted work ran out first, or the time cap
    INVALID_START = "invalid_start"  # the start pose itself is not allowed


class MapKind(StrEnum):
    """Which map a planner searches."""

    M = "M"  # isotropic 2D costs
    M_PRIME = "M'"  # anisotropic 2D costs
    V = "V"  # 3D voxel costs


@dataclass(frozen=True)
class ToolPose:
    """Tool centre on the table plane: x, y in metres, yaw in radians."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class ToolWaypoint:
    """A 3D tool-centre pose: metres and radians (the executor's input)."""

    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class Move:
    """Translate without changing the world: tool from `start` to `end` (metres)."""

    start: tuple[float, float]
    end: tuple[float, float]
    kind: str = "move"


@dataclass(frozen=True)
class Rotate:
    """Turn the tool in place from `yaw_from` to `yaw_to` (radians)."""

    at: tuple[float, float]
    yaw_from: float
    yaw_to: float
    kind: str = "rotate"


@dataclass(frozen=True)
class Push:
    """Translate in contact with a low-cost object, displacing it by `displacement` (metres)."""

    start: tuple[float, float]
    end: tuple[float, float]
    object: str
    contact: tuple[float, float]  # world x, y [m] of the contact cell
    direction: tuple[float, float]  # unit push direction
    displacement: tuple[float, float]  # predicted object displacement, metres
    angle_deg: float  # φ: push direction against the reverse surface normal
    kind: str = "push"


@dataclass(frozen=True)
class Transit:
    """The way down from the start: at `height_m` [m] above everything below it, from
    `start` to the descent point `end` (metres), where the tool comes down to travel height."""

    start: tuple[float, float]
    end: tuple[float, float]
    height_m: float
    kind: str = "transit"


Primitive = Transit | Move | Rotate | Push


@dataclass(frozen=True)
class CostTerms:
    """A plan's cost by term: Σ C(a) per primitive kind and Σ P(s) (paper Eq. 3)."""

    transit: float = 0.0  # λ_m per cell flown to the descent point, λ_r per turn on the way
    move: float = 0.0
    rotate: float = 0.0
    push: float = 0.0
    placement: float = 0.0
    path: float = 0.0  # sampling planners: length + integrated voxel cost

    @property
    def total(self) -> float:
        return self.transit + self.move + self.rotate + self.push + self.placement + self.path


@dataclass(frozen=True)
class SceneContext:
    """What a language-conditioned planner (LAPP) reads besides the maps: the pictures its
    image encoder sees and the words its instruction names objects by."""

    rgb: tuple[np.ndarray, ...]  # (H, W, 3) uint8 per camera at the start, the front first
    labels: Mapping[str, str]  # object name -> its label ("bag of chips")
    # (3, 4) per camera, in the order of `rgb`: intrinsics @ camera_from_world[:3], world
    # metres -> homogeneous pixels of its picture
    projections: tuple[np.ndarray, ...]

    @classmethod
    def from_frames(cls, frames, labels: Mapping[str, str]) -> SceneContext:
        """From camera frames (`rgb`, `intrinsics.matrix`, `world_from_camera`), front first."""
        return cls(
            rgb=tuple(f.rgb for f in frames),
            labels=labels,
            projections=tuple(
                np.asarray(f.intrinsics.matrix, dtype=np.float64)
                @ np.linalg.inv(np.asarray(f.world_from_camera, dtype=np.float64))[:3]
                for f in frames
            ),
        )


@dataclass(frozen=True)
class PlanProblem:
    """What a planner gets: the maps (never the simulator), the start, the gripper, budgets."""

    maps: CostMaps
    start: ToolPose
    gripper: GripperFootprint = field(default_factory=GripperFootprint)
    config: AStarConfig = field(default_factory=AStarConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    budget: Budget = field(default_factory=Budget)
    context: SceneContext | None = None  # only LAPP reads it
    # Objects the A* family treats as fixed obstacles whatever their cost and height:
    # neither pushed nor brushed nor passed over (a rehearsal found them moved off their
    # prediction; eval/rehearsed.py). The sampling planners ignore it.
    avoid: frozenset[str] = frozenset()


@dataclass(frozen=True)
class PlanResult:
    """A planner's answer; `waypoints` is empty unless `status` is FOUND."""

    planner: str
    status: PlanStatus
    primitives: tuple[Primitive, ...] = ()
    waypoints: tuple[ToolWaypoint, ...] = ()
    cost: CostTerms = field(default_factory=CostTerms)
    expansions: int = 0
    planning_time_s: float = 0.0
    message: str = ""
    travel_height_m: float = 0.0  # tool height [m] the 2D search planned at (A* family)
    arrangements: int = 0  # A*: arrangements of the pushable objects whose tables it built

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    def path_xy(self) -> np.ndarray:
        """(K, 2) tool positions of the waypoints, metres."""
        return np.array([(w.x, w.y) for w in self.waypoints]).reshape(-1, 2)
