"""Knobs of each family: pydantic models, CLI parsing and their text; metres, degrees."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Annotated, Any

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    ValidationError,
    field_validator,
    model_validator,
)

from impact.errors import InputError
from impact.scene.spec import (
    DEFAULT_START,
    DEFAULT_WORKSPACE_X,
    DEFAULT_WORKSPACE_Y,
    START_REACH_M,
)

FAMILIES = ("ring", "gap", "wall", "mixed")


def _parse_range(value: Any) -> Any:
    """'LOW-HIGH', 'VALUE' or a number -> (low, high); a 2-sequence passes through."""
    if isinstance(value, str):
        m = re.fullmatch(r"\s*(\d+(?:\.\d*)?|\.\d+)\s*(?:-\s*(\d+(?:\.\d*)?|\.\d+)\s*)?", value)
        if not m:
            raise ValueError(f"expected LOW-HIGH or a number, got {value!r}")
        low = float(m.group(1))
        return (low, float(m.group(2)) if m.group(2) else low)
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (value, value)
    return value


def _parse_start(value: Any) -> Any:
    """'X,Y,YAW' -> (x, y, yaw); other values pass through."""
    if isinstance(value, str):
        parts = value.split(",")
        if len(parts) != 3:
            raise ValueError(f"expected X,Y,YAW (metres, metres, degrees), got {value!r}")
        return tuple(parts)
    return value


def _within(low: float, high: float) -> AfterValidator:
    """A range check: low <= range low <= range high <= high."""

    def check(v: tuple[float, float]) -> tuple[float, float]:
        if not low <= v[0] <= v[1] <= high:
            raise ValueError(f"needs {low:g} <= LOW <= HIGH <= {high:g}, got {v[0]:g}-{v[1]:g}")
        return v

    return AfterValidator(check)


IntRange = Annotated[tuple[int, int], BeforeValidator(_parse_range)]
FloatRange = Annotated[tuple[float, float], BeforeValidator(_parse_range)]


class Knobs(BaseModel):
    """Knobs every family has."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    start: Annotated[tuple[float, float, float], BeforeValidator(_parse_start)] = DEFAULT_START
    # tool pose at the start: x [m], y [m], yaw [deg]; must lie in the default workspace

    @field_validator("start")
    @classmethod
    def _start_in_workspace(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        (x0, x1), (y0, y1) = DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y
        if not (x0 <= v[0] <= x1 and y0 <= v[1] <= y1):
            raise ValueError(
                f"({v[0]:g}, {v[1]:g}) is outside the workspace x {x0}-{x1} y {y0}-{y1}"
            )
        low, high = START_REACH_M
        if not low <= math.hypot(v[0], v[1]) <= high:
            raise ValueError(
                f"({v[0]:g}, {v[1]:g}) is {math.hypot(v[0], v[1]):.3f} m from the robot's "
                f"base axis; starts must be {low:.2f}-{high:.2f} m from it"
            )
        return v


class RingKnobs(Knobs):
    """A small target inside a closed ring of objects."""

    objects: Annotated[IntRange, _within(4, 8)] = (4, 6)  # ring members, inclusive range
    radius_m: Annotated[FloatRange, _within(0.08, 0.30)] = (0.09, 0.18)  # target to member, m
    fragile_share: float = 0.5  # share of members from the fragile pool (at least one)
    gap_m: Annotated[FloatRange, _within(0.005, 0.10)] = (0.01, 0.04)  # neighbours' clearance, m

    @field_validator("fragile_share")
    @classmethod
    def _share(cls, v: float) -> float:
        if not 0.0 <= v <= 1.0:
            raise ValueError(f"needs 0 <= value <= 1, got {v:g}")
        return v


class GapKnobs(Knobs):
    """A target behind a gap between two fragile objects, narrower than the hand is long."""

    gap_m: Annotated[FloatRange, _within(0.03, 0.20)] = (0.07, 0.12)  # footprint to footprint, m
    clutter: Annotated[IntRange, _within(0, 8)] = (2, 4)  # other objects; the first 2 flank the gap

    @field_validator("gap_m")
    @classmethod
    def _wide_enough(cls, v: tuple[float, float]) -> tuple[float, float]:
        if v[1] - v[0] < 0.004:  # positions are written to 1 mm: leave room for the rounding
            raise ValueError(f"HIGH - LOW must be at least 0.004 m, got {v[0]:g}-{v[1]:g}")
        return v


class WallKnobs(Knobs):
    """A row of objects between the robot and the target, a few of them safe to push."""

    wall_size: Annotated[IntRange, _within(2, 6)] = (3, 5)  # wall members, inclusive range
    pushable: int = 1  # wall members of cost <= 2; the others cost >= 6
    spacing_m: Annotated[FloatRange, _within(0.005, 0.10)] = (0.01, 0.04)  # neighbours' gap, m
    clutter: Annotated[IntRange, _within(0, 6)] = (1, 2)  # other objects beside and behind

    @model_validator(mode="after")
    def _some_not_pushable(self) -> WallKnobs:
        if not 0 <= self.pushable <= self.wall_size[0] - 1:
            raise ValueError(
                f"pushable: needs 0 <= pushable <= wall_size LOW - 1 = {self.wall_size[0] - 1}, "
                f"got {self.pushable}"
            )
        return self


KNOB_MODELS: dict[str, type[Knobs]] = {
    "ring": RingKnobs,
    "gap": GapKnobs,
    "wall": WallKnobs,
    "mixed": Knobs,
}


def make_knobs(family: str, knobs: Mapping[str, Any]) -> Knobs:
    """The validated knobs of `family`; InputError (one line) for a bad family or knob."""
    if family not in KNOB_MODELS:
        raise InputError(f"unknown scene family {family!r}; known: {', '.join(FAMILIES)}")
    model = KNOB_MODELS[family]
    unknown = sorted(set(knobs) - set(model.model_fields))
    if unknown:
        known = ", ".join(model.model_fields)
        raise InputError(f"{family}: no knob {unknown[0]!r}; its knobs: {known}")
    try:
        return model(**knobs)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = err["msg"].removeprefix("Value error, ")
        where = f"knob {err['loc'][0]}" if err["loc"] else "knobs"
        raise InputError(f"{family} {where}: {msg}") from None


def parse_knob_args(pairs: Sequence[str]) -> dict[str, str]:
    """KEY=VALUE strings (the CLI's --knob) -> {key: value}; InputError when malformed."""
    knobs: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        key = key.strip()
        if not sep or not key or not value.strip():
            raise InputError(f"--knob {pair!r}: expected KEY=VALUE, e.g. gap_m=0.07-0.12")
        if key in knobs:
            raise InputError(f"--knob {key!r} is given twice")
        knobs[key] = value.strip()
    return knobs


def knob_text(knobs: Knobs) -> str:
    """The knobs as `key=value` words, in field order (ranges LOW-HIGH)."""
    words = []
    for key in type(knobs).model_fields:
        v = getattr(knobs, key)
        if key == "start":
            text = ",".join(f"{c:g}" for c in v)
        elif isinstance(v, tuple):
            text = f"{v[0]:g}" if v[0] == v[1] else f"{v[0]:g}-{v[1]:g}"
        else:
            text = f"{v:g}"
        words.append(f"{key}={text}")
    return " ".join(words)
