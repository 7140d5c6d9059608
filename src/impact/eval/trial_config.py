"""The configs one trial runs with, and config files that override them (`--config FILE`).

A trial's behaviour besides its scene, method, seed and cost provider is set by six config
models, each with its units and the paper's symbols: the simulated world (`SimConfig`),
fusion (`FusionConfig`), the cost maps (`CostMapConfig`, Sec. IV-B-1), the A*
(`AStarConfig`, Sec. IV-B-2), the path-to-motion step (`MotionConfig`) and the planning
budget (`Budget`). A config file is YAML with one mapping per section, naming only the
fields it changes; everything else keeps its default:

    astar:
      lambda_s: 5.0        # λ_s, the weight of M' at a push's contact
    budget:
      steps: 1000000       # A* search steps (expansions, and 1,500 per arrangement)

What a method *is* (its map, whether it pushes, its sampling algorithm and iterations) is
set by the methods registry (`eval/methods.py`), never by a config file, so one method id
always means one thing.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from impact.costmap.config import CostMapConfig
from impact.errors import PATH_CHARS, InputError, literal
from impact.perception.fusion import FusionConfig
from impact.planning.config import AStarConfig, Budget, MotionConfig
from impact.sim.config import SimConfig
from impact.strict_yaml import YamlError, load_strict

MAX_CONFIG_BYTES = 100_000  # a config file names a few dozen fields


class TrialConfig(BaseModel):
    """Every setting of a trial that is not its scene, method, seed or cost provider."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    sim: SimConfig = Field(default_factory=SimConfig)
    fusion: FusionConfig = Field(default_factory=FusionConfig)
    costmap: CostMapConfig = Field(default_factory=CostMapConfig)
    astar: AStarConfig = Field(default_factory=AStarConfig)
    motion: MotionConfig = Field(default_factory=MotionConfig)
    budget: Budget = Field(default_factory=Budget)

    @model_validator(mode="after")
    def _consistent(self) -> TrialConfig:
        for name, value in _leaves(self.model_dump(mode="json")):
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{name}: must be a finite number, got {value}")
        if abs(self.motion.approach_height_m - self.sim.start_height_m) > 1e-9:
            raise ValueError(
                f"motion.approach_height_m ({self.motion.approach_height_m:g} m) must equal "
                f"sim.start_height_m ({self.sim.start_height_m:g} m): the planners plan from "
                "the height the robot starts at"
            )
        return self

    def canonical_json(self) -> str:
        """The resolved config as JSON with sorted keys: what rows store and hashes cover."""
        return _canonical(self.model_dump(mode="json"))

    def digest(self) -> str:
        """12 hex digits naming this resolved config (the same for the same values)."""
        return config_id(self.model_dump(mode="json"))

    def differences(self) -> list[str]:
        """`section.field = value` for every field that differs from the defaults."""
        return config_differences(self.model_dump(mode="json"))


SECTIONS = tuple(TrialConfig.model_fields)
UNRECORDED = "unrecorded"  # the config id of rows written before configs were stored


def _canonical(data: dict[str, Any]) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def config_id(resolved: dict[str, Any] | None) -> str:
    """The 12-hex-digit id of a resolved config as JSON data (a stored row's `config`)."""
    if resolved is None:
        return UNRECORDED
    return hashlib.sha256(_canonical(resolved).encode()).hexdigest()[:12]


def _leaves(data: dict[str, Any], prefix: str = ""):
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _leaves(value, name + ".")
        else:
            yield name, value


def config_differences(resolved: dict[str, Any]) -> list[str]:
    """`section.field = value` where the resolved config (as JSON data) is not the default."""
    defaults = dict(_leaves(TrialConfig().model_dump(mode="json")))
    out = []
    for name, value in _leaves(resolved):
        if defaults.get(name, object()) != value:
            out.append(f"{name} = {json.dumps(value)}")
    return out


def describe_config(resolved: dict[str, Any] | None) -> str:
    """One line for a report: 'defaults' or the changed fields (None: an older row)."""
    if resolved is None:
        return "not recorded (rows written before config files)"
    changed = config_differences(resolved)
    return "defaults" if not changed else "; ".join(changed)


def parse_config(text: str, file: str) -> TrialConfig:
    """The config of a YAML text; InputError (one line naming the file and field) if bad."""
    if len(text) > MAX_CONFIG_BYTES:
        raise InputError(f"{file}: a config file may hold at most {MAX_CONFIG_BYTES:,} bytes")
    try:
        data = load_strict(text)
    except YamlError as exc:
        raise InputError(f"{file}: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{file}: expected a mapping of sections, got {type(data).__name__}")
    for section, body in data.items():
        if section not in SECTIONS:
            raise InputError(
                f"{file}: {literal(str(section))}: unknown section "
                f"(sections: {', '.join(SECTIONS)})"
            )
        if not isinstance(body, dict):
            raise InputError(f"{file}: {section}: expected a mapping of fields")
    try:
        return TrialConfig.model_validate(data)
    except ValidationError as exc:
        raise InputError(f"{file}: {_first_problem(exc, data)}") from None


def load_config(path: str | Path | None) -> TrialConfig:
    """The config of a `--config` file, or the defaults for None; InputError if bad."""
    if path is None:
        return TrialConfig()
    p = Path(path).expanduser()
    shown = literal(str(p), PATH_CHARS)
    try:
        if p.is_dir():
            raise InputError(f"--config {shown}: a folder, not a YAML file")
        size = p.stat().st_size
        if size > MAX_CONFIG_BYTES:
            raise InputError(f"--config {shown}: {size:,} bytes; at most {MAX_CONFIG_BYTES:,}")
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"--config {shown}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"--config {shown}: cannot read it ({exc})") from None
    return parse_config(text, shown)


def _first_problem(exc: ValidationError, data: dict[str, Any]) -> str:
    """The first validation error as `section.field: what is wrong (got value)`."""
    err = exc.errors()[0]
    loc = [str(p) for p in err["loc"]]
    field = ".".join(loc) or "config"
    if err["type"] == "extra_forbidden":
        section = loc[0] if loc else ""
        known = TrialConfig.model_fields[section].annotation.model_fields if section else {}
        return f"{field}: unknown field (fields of {section}: {', '.join(known)})"
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "value_error" and not loc:
        return msg
    value = data
    for part in err["loc"]:
        if isinstance(value, dict):
            value = value.get(part)
        elif isinstance(value, list) and isinstance(part, int) and part < len(value):
            value = value[part]
        else:
            value = None
    got = f" (got {literal(repr(value))})" if value is not None else ""
    return f"{field}: {msg}{got}"
