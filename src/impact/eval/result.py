"""One trial's request and result: the record every table row is computed from."""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from impact.eval.trial_config import TrialConfig


class TrialEnd(StrEnum):
    """Why a trial ended."""

    REACHED = "reached"  # executed, and the gripper ended touching the target
    MISSED = "missed"  # executed the whole path, but the gripper did not reach the target
    NO_PLAN = "no_plan"  # the planner returned no plan
    STUCK = "stuck"  # execution stopped making progress short of the target
    TIME_LIMIT = "time_limit"  # ran out of simulated time short of the target, or of the
    # wall-clock limit (`--trial-time-limit`; then `status` is WALL_CLOCK_LIMIT)
    ERROR = "error"  # the trial raised; see `error`


WALL_CLOCK_LIMIT = "wall_clock_limit"  # the status of a trial stopped by its wall-clock limit


class TrialRequest(BaseModel):
    """What to run: a scene (bundled name or YAML path), a method id, a seed, a provider."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    scene: str
    method: str
    seed: int = Field(ge=0)
    costs: str = "offline"  # the cost provider string (see `impact costs --help`)
    config: TrialConfig = Field(default_factory=TrialConfig)  # `--config FILE`, resolved


class TrialResult(BaseModel):
    """A finished trial: DESIGN.md's TrialResult fields (units: metres, seconds)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    scene: str
    method: str
    seed: int
    costs: str = ""  # provider string the trial used ("" for methods without costs)
    status: str  # the planner's PlanStatus value, "error", or WALL_CLOCK_LIMIT
    plan_message: str = ""  # why, for every status but "found" (the planner's own word)
    ended: TrialEnd
    reach_target: bool = False
    path_cost: float = 0.0  # Σ reference costs of touched non-target objects
    contact_duration: float = 0.0  # Σ seconds of contact with non-target objects
    displacement: dict[str, float] = Field(default_factory=dict)  # object -> metres
    unsafe_displacement: float = 0.0  # max displacement of the scene's unsafe objects, metres
    success: bool = False
    planning_time_s: float = 0.0
    execution_duration_s: float = 0.0  # simulated seconds executed, all parts (0: no plan)
    plan_cost: float = 0.0  # the planner's own objective value
    primitives: list[dict[str, Any]] = Field(default_factory=list)
    stage_times_s: dict[str, float] = Field(default_factory=dict)
    object_costs: dict[str, int] = Field(default_factory=dict)  # what the planner was given
    touched: list[str] = Field(default_factory=list)  # non-target objects the robot touched
    warnings: list[str] = Field(default_factory=list)
    error: str | None = None

    @property
    def measured(self) -> bool:
        """True when the trial ran to its end: not an error, not stopped by the wall clock
        (those have no metrics; the report counts them as failures, out of the means)."""
        return self.ended is not TrialEnd.ERROR and self.status != WALL_CLOCK_LIMIT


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


def time_limit_result(request: TrialRequest, limit_s: float) -> TrialResult:
    """The record of a trial stopped at its wall-clock limit (seconds): a failure, not an
    error; its metrics were never measured."""
    return TrialResult(
        scene=request.scene,
        method=request.method,
        seed=request.seed,
        costs=request.costs,
        status=WALL_CLOCK_LIMIT,
        plan_message=f"wall-clock limit of {limit_s:g} s reached",
        ended=TrialEnd.TIME_LIMIT,
    )
