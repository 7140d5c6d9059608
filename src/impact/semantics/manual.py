"""Costs a person wrote: `manual:FILE`, a YAML mapping of object name to cost 0..10."""

from __future__ import annotations

from pathlib import Path

from impact.semantics.errors import CostInputError
from impact.semantics.model import (
    MAX_COST,
    MIN_COST,
    TARGET_COST,
    CostAnswer,
    CostRequest,
)
from impact.semantics.yamlfile import read_mapping


class ManualProvider:
    """Looks every numbered object up by its scene name. The target may be given as -1 (it is
    not rated, so that value is ignored); any other name the scene lacks is an error."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        data = read_mapping(self.path, "manual:")
        self.costs: dict[str, int] = {}
        for name, value in data.items():
            if not isinstance(name, str):
                raise CostInputError(
                    f"manual:{self.path}: key {_shown(name)} is not an object name"
                )
            ok = isinstance(value, int) and not isinstance(value, bool)
            if not ok or not (MIN_COST <= value <= MAX_COST or value == TARGET_COST):
                raise CostInputError(
                    f"manual:{self.path}: cost of {_shown(name)} is {_shown(value)}, not an "
                    "integer "
                    f"{MIN_COST}..{MAX_COST} (or {TARGET_COST} for the target)"
                )
            self.costs[name] = value

    @property
    def name(self) -> str:
        return f"manual:{self.path}"

    def rate(self, request: CostRequest) -> CostAnswer:
        names = {o.name for o in request.objects}
        missing = [o.name for o in request.objects if o.name not in self.costs]
        if missing:
            raise CostInputError(f"{self.name}: no cost for {', '.join(missing)}")
        unknown = [n for n, c in self.costs.items() if n not in names and c != TARGET_COST]
        if unknown:
            raise CostInputError(f"{self.name}: the scene has no object {', '.join(unknown)}")
        targets = [o.name for o in request.objects if self.costs[o.name] == TARGET_COST]
        if targets:
            raise CostInputError(
                f"{self.name}: {', '.join(targets)} is not the target; give it a cost "
                f"{MIN_COST}..{MAX_COST}"
            )
        return CostAnswer(self.name, {o.number: self.costs[o.name] for o in request.objects})


def _shown(value: object) -> str:
    """`repr(value)` cut to a line: an anchor can expand a value to megabytes."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
