"""Scene-file models: the YAML contract of docs/architecture.md ("Scene files").

Lengths are metres, angles in files are degrees (converted with `yaw_rad`).
"""

from __future__ import annotations

import math
import unicodedata
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator

NAME_PATTERN = r"^[a-z0-9_]+$"

DEFAULT_WORKSPACE_X = (0.20, 0.85)  # metres, robot base frame
DEFAULT_WORKSPACE_Y = (-0.40, 0.40)  # metres
DEFAULT_START = (0.30, 0.0, 0.0)  # tool pose x [m], y [m], yaw [deg]
MAX_TARGET_REACH_M = 0.78  # the Panda reaches ~0.80 m with the gripper down at table height
START_HEIGHT_M = 0.30  # tool-centre height of the start pose (the simulator and the planners)
# Where a workspace may lie: on the simulated table (x -0.15..1.15, y -0.70..0.70), 10 cm
# inside its edges, and clear of the robot's base at the origin.
WORKSPACE_LIMIT_X = (0.10, 1.00)  # metres
WORKSPACE_LIMIT_Y = (-0.60, 0.60)  # metres
# How far from the base axis the start may be: the arm's closed-form posture reaches
# 0.11-0.78 m at START_HEIGHT_M; below 0.20 m the hand hangs over the robot's own base.
START_REACH_M = (0.20, MAX_TARGET_REACH_M)
COORDINATE_LIMIT_M = 10.0  # any length in a file; the checks above are the real bounds
MAX_OBJECTS = 40  # objects in one scene (the bundled ones hold up to 10)
TEXT_LIMIT = 500  # characters of a description or label (they reach the model's prompt)
NOTES_LIMIT = 10_000  # characters of free-form notes


def _no_control(text: str, allowed: str = "") -> str:
    """Refuse control and format characters (newline, escape, bidi overrides, ...): scene
    text reaches the model's prompt and the terminal, where they would change its meaning."""
    for ch in text:
        if ch not in allowed and unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Co", "Cn"):
            raise ValueError(f"contains the control character U+{ord(ch):04X}; use plain text")
    return text


def _no_control_but_lines(text: str) -> str:
    return _no_control(text, allowed="\n\t")


Metres = Annotated[float, Field(ge=-COORDINATE_LIMIT_M, le=COORDINATE_LIMIT_M)]
Degrees = Annotated[float, Field(ge=-360.0, le=360.0)]
Line = Annotated[str, AfterValidator(_no_control)]


class _Strict(BaseModel):
    # allow_inf_nan=False: NaN and infinity are refused in every number of a file.
    model_config = ConfigDict(
        extra="forbid", frozen=True, str_strip_whitespace=True, allow_inf_nan=False
    )


class Workspace(_Strict):
    """Axis-aligned table region the planners may use, metres in the robot base frame."""

    x: tuple[Metres, Metres] = DEFAULT_WORKSPACE_X
    y: tuple[Metres, Metres] = DEFAULT_WORKSPACE_Y

    @field_validator("x", "y")
    @classmethod
    def _ordered(cls, v: tuple[float, float], info) -> tuple[float, float]:
        if not v[0] < v[1]:
            raise ValueError(f"must be [low, high] with low < high, got [{v[0]:g}, {v[1]:g}]")
        low, high = WORKSPACE_LIMIT_X if info.field_name == "x" else WORKSPACE_LIMIT_Y
        if v[0] < low - 1e-9 or v[1] > high + 1e-9:
            raise ValueError(
                f"[{v[0]:g}, {v[1]:g}] leaves [{low:g}, {high:g}] m, the table in front of "
                "the robot that the cameras see"
            )
        return v


class SceneObject(_Strict):
    """One object on the table (or on another object)."""

    name: str = Field(pattern=NAME_PATTERN)
    asset: str = Field(max_length=100)
    # what the VLM is told; None -> the asset's default label
    label: Line | None = Field(default=None, max_length=TEXT_LIMIT)
    xy: tuple[Metres, Metres]  # metres, centre of the footprint on the table top
    yaw: Degrees = 0.0  # degrees about +z
    reference_cost: int = Field(ge=-1, le=10)  # human cost 0..10 used for scoring; -1 target
    on: str | None = Field(default=None, pattern=NAME_PATTERN)  # the object it stands on
    scale: float = Field(default=1.0, ge=0.5, le=2.0)  # uniform scale of the asset

    @property
    def yaw_rad(self) -> float:
        return math.radians(self.yaw)


class SceneSpec(_Strict):
    """A whole scene: objects, the target, the objects that must not move, start pose."""

    name: str = Field(pattern=NAME_PATTERN)
    description: Line = Field(min_length=1, max_length=TEXT_LIMIT)
    target: str = Field(pattern=NAME_PATTERN)
    unsafe: tuple[Annotated[str, Field(pattern=NAME_PATTERN)], ...] = Field(
        min_length=1, max_length=2
    )
    objects: tuple[SceneObject, ...] = Field(min_length=1, max_length=MAX_OBJECTS)
    start: tuple[Metres, Metres, Degrees] = DEFAULT_START  # tool x [m], y [m], yaw [deg]
    workspace: Workspace = Workspace()
    notes: Annotated[str, AfterValidator(_no_control_but_lines)] = Field(
        default="", max_length=NOTES_LIMIT
    )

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
