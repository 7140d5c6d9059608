"""Scene-file models: the YAML contract of docs/architecture.md ("Scene files").

Lengths are metres, angles in files are degrees (converted with `yaw_rad`).
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field, field_validator

NAME_PATTERN = r"^[a-z0-9_]+$"

DEFAULT_WORKSPACE_X = (0.20, 0.85)  # metres, robot base frame
DEFAULT_WORKSPACE_Y = (-0.40, 0.40)  # metres
DEFAULT_START = (0.30, 0.0, 0.0)  # tool pose x [m], y [m], yaw [deg]
MAX_TARGET_REACH_M = 0.78  # the Panda reaches ~0.80 m with the gripper down at table height
START_HEIGHT_M = 0.30  # tool-centre height of the start pose (the simulator and the planners)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, str_strip_whitespace=True)


class Workspace(_Strict):
    """Axis-aligned table region the planners may use, metres in the robot base frame."""

    x: tuple[float, float] = DEFAULT_WORKSPACE_X
    y: tuple[float, float] = DEFAULT_WORKSPACE_Y

    @field_validator("x", "y")
    @classmethod
    def _ordered(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not v[0] < v[1]:
            raise ValueError(f"must be [low, high] with low < high, got {list(v)}")
        return v


class SceneObject(_Strict):
    """One object on the table (or on another object)."""

    name: str = Field(pattern=NAME_PATTERN)
    asset: str
    label: str | None = None  # what the VLM is told; None -> the asset's default label
    xy: tuple[float, float]  # metres, centre of the footprint on the table top
    yaw: float = 0.0  # degrees about +z
    reference_cost: int = Field(ge=-1, le=10)  # human cost 0..10 used for scoring; -1 target
    on: str | None = None  # name of the object this one stands on
    scale: float = Field(default=1.0, ge=0.5, le=2.0)  # uniform scale of the asset

    @property
    def yaw_rad(self) -> float:
        return math.radians(self.yaw)


class SceneSpec(_Strict):
    """A whole scene: objects, the target, the objects that must not move, start pose."""

    name: str = Field(pattern=NAME_PATTERN)
    description: str = Field(min_length=1)
    target: str
    unsafe: tuple[str, ...] = Field(min_length=1, max_length=2)
    objects: tuple[SceneObject, ...] = Field(min_length=1)
    start: tuple[float, float, float] = DEFAULT_START  # tool x [m], y [m], yaw [deg]
    workspace: Workspace = Workspace()
    notes: str = ""

    def object(self, name: str) -> SceneObject:
        """The object called `name` (KeyError if there is none)."""
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def label_of(self, name: str, default_label: str) -> str:
        label = self.object(name).label
        return label if label else default_label
