"""One trial's request and result: the record every table row is computed from."""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class TrialEnd(StrEnum):
    """Why a trial ended."""

    REACHED = "reached"  # executed, and the gripper ended touching the target
    MISSED = "missed"  # executed the whole path, but the gripper did not reach the target
    NO_PLAN = "no_plan"  # the planner returned no plan
    STUCK = "stuck"  # execution stopped making progress short of the target
    TIME_LIMIT = "time_limit"  # execution ran out of simulated time short of the target
    ERROR = "error"  # the trial raised; see `error`


class TrialRequest(BaseModel):
    """What to run: a scene (bundled name or YAML path), a method id, a seed, a provider."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    scene: str
    method: str
    seed: int = Field(ge=0)
    costs: str = "offline"  # the cost provider string (see `impact costs --help`)


class TrialResult(BaseModel):
    """A finished trial: DESIGN.md's TrialResult fields (units: metres, seconds)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    scene: str
    method: str
    seed: int
    costs: str = ""  # provider string the trial used ("" for methods without costs)
    status: str  # the planner's PlanStatus value, or "error"
    plan_message: str = ""  # the planner's own word on why, for every status but "found"
    ended: TrialEnd
    reach_target: bool = False
    path_cost: float = 0.0  # Σ reference costs of touched non-target objects
    contact_duration: float = 0.0  # Σ seconds of contact with non-target objects
    displacement: dict[str, float] = Field(default_factory=dict)  # object -> metres
    unsafe_displacement: float = 0.0  # max displacement of the scene's unsafe objects, metres
    success: bool = False
    planning_time_s: float = 0.0
    plan_cost: float = 0.0  # the planner's own objective value
    primitives: list[dict[str, Any]] = Field(default_factory=list)
    stage_times_s: dict[str, float] = Field(default_factory=dict)
    object_costs: dict[str, int] = Field(default_factory=dict)  # what the planner was given
    touched: list[str] = Field(default_factory=list)  # non-target objects the robot touched
    warnings: list[str] = Field(default_factory=list)
    error: str | None = None


def error_result(request: TrialRequest, message: str) -> TrialResult:
    """The record of a trial that raised instead of producing a result: its first line."""
    return TrialResult(
        scene=request.scene,
        method=request.method,
        seed=request.seed,
        costs=request.costs,
        status="error",
        ended=TrialEnd.ERROR,
        error=message.splitlines()[0] if message else "error",
    )
