"""The perception half of a trial: world -> observation -> labelled voxels -> cost maps."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from impact.costmap.build import build_cost_maps
from impact.costmap.config import CostMapConfig
from impact.costmap.maps import CostMaps
from impact.perception.fusion import FusionConfig, LabelledVoxels, fuse
from impact.scene.observation import Observation
from impact.scene.spec import SceneSpec, Workspace


def reference_costs(spec: SceneSpec) -> dict[str, int]:
    """The scene file's human costs (the scoring judgement), target -1."""
    return {o.name: o.reference_cost for o in spec.objects}


@dataclass(frozen=True)
class Perceived:
    """What the planners get from the cameras, and how long each stage took (seconds)."""

    observation: Observation
    voxels: LabelledVoxels
    maps: CostMaps
    stage_times_s: dict[str, float]


def trial_streams(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The (push-outcome sampling, planner) generators of trial `seed`, streams [seed, 1] and
    [seed, 2]: a trial, the demo and planning from a capture of the same seed draw alike."""
    return np.random.default_rng([seed, 1]), np.random.default_rng([seed, 2])


class Stopwatch:
    """Seconds per stage: `lap(stage)` adds the time since the previous lap to the stage."""

    def __init__(self) -> None:
        self.times: dict[str, float] = {}
        self._clock = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.times[stage] = self.times.get(stage, 0.0) + now - self._clock  # adds up
        self._clock = now

    def restart(self) -> None:
        """Start the next lap now (the time since the last one belongs to no stage)."""
        self._clock = time.perf_counter()


def perceive(
    spec: SceneSpec,
    observation: Observation,
    costs: Mapping[str, int],
    rng: np.random.Generator,
    fusion: FusionConfig | None = None,
    costmap: CostMapConfig | None = None,
    voxels: LabelledVoxels | None = None,
) -> Perceived:
    """Fuse the observation (unless its `voxels` are given, already fused with `fusion`)
    and build V, M, f_s and M' with the given object costs."""
    return perceive_in(
        spec.workspace, spec.target, observation, costs, rng, fusion, costmap, voxels
    )


def perceive_in(
    workspace: Workspace,
    target: str,
    observation: Observation,
    costs: Mapping[str, int],
    rng: np.random.Generator,
    fusion: FusionConfig | None = None,
    costmap: CostMapConfig | None = None,
    voxels: LabelledVoxels | None = None,
) -> Perceived:
    """`perceive` for an observation without a scene file (a capture folder)."""
    t0 = time.perf_counter()
    fused = voxels is None
    if fused:
        voxels = fuse(observation, workspace, fusion)
    t1 = time.perf_counter() if fused else t0  # given voxels: no time in fusion
    maps = build_cost_maps(voxels, costs, target, rng, costmap)
    t2 = time.perf_counter()
    return Perceived(observation, voxels, maps, {"fusion": t1 - t0, "cost_maps": t2 - t1})
