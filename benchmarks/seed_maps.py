"""The maps the planning benchmarks plan on: one scene observed at seed 0 from its start.

Methods with provider costs get the scene's reference costs; the collision-free and
same-cost rows get zeros (the collision-free ones forbid every object anyway).
"""

from __future__ import annotations

import numpy as np

from impact.costmap.maps import CostMaps
from impact.eval.methods import CostSource
from impact.eval.pipeline import perceive, reference_costs
from impact.planning.types import SceneContext
from impact.scene.loader import load_scene
from impact.scene.spec import SceneSpec
from impact.semantics.rating import scene_labels
from impact.sim.world import World


def seed0_maps(
    scene: str,
) -> tuple[SceneSpec, dict[CostSource, CostMaps], SceneContext]:
    """The scene, its 1 cm maps per cost source from the simulated cameras at seed 0 (LAPP's
    instruction source gets the reference costs, as in a trial) and what LAPP reads besides
    the maps (the front picture, the labels)."""
    spec = load_scene(scene)
    with World.create(spec, seed=0) as world:
        obs = world.observe()
    ref = reference_costs(spec)
    zero = {n: (-1 if n == spec.target else 0) for n in ref}
    maps = {
        CostSource.PROVIDER: perceive(spec, obs, ref, np.random.default_rng(0)).maps,
        CostSource.ZERO: perceive(spec, obs, zero, np.random.default_rng(0)).maps,
    }
    maps[CostSource.NONE] = maps[CostSource.ZERO]
    maps[CostSource.INSTRUCTION] = maps[CostSource.PROVIDER]
    return spec, maps, SceneContext.from_frames(obs.frames, scene_labels(spec))
