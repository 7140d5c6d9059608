"""The LAPP baseline's planner (Xie et al.; the paper's Sec. V-C): OMPL RRT over the tool's
position, as the other sampling baselines plan, whose validity check is a learned collision
function of the scene pictures, the instruction and the configuration, not the robot model.

The instruction is written from the method's object costs the way the paper writes it: the
objects at or below the low-cost threshold "can be collided with". Each voxel of the planning
grid is a configuration (its centre, at the start's yaw); it is invalid where the learned
probability of touching an object the instruction does not allow reaches the model's
threshold. Start, goal region (the fingers touching the target) and budgets are the sampling
planners' (`planning/sampling.py`).
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from impact.errors import InputError
from impact.planning.sampling import SamplingOptions, SamplingPlanner, build_grids
from impact.planning.types import MapKind, PlanProblem, PlanResult, SceneContext

MODEL_ENV = "IMPACT_LAPP_MODEL"  # a model file to use instead of the packaged one
PACKAGED_MODEL = Path(__file__).parent / "models" / "lapp.npz"
TRAIN_HINT = (
    "train one with `impact lapp data --scenes ... --out DATA` and "
    "`impact lapp train DATA --out MODEL`, then pass --lapp-model MODEL"
)


def model_path(explicit: str | Path | None = None) -> Path:
    """The model file LAPP plans with: `explicit`, else $IMPACT_LAPP_MODEL, else the
    packaged one; InputError (one line: how to train one) when it does not exist."""
    chosen = explicit or os.environ.get(MODEL_ENV) or PACKAGED_MODEL
    path = Path(chosen).expanduser()
    if not path.is_file():
        raise InputError(f"lapp: no trained model at {path}; {TRAIN_HINT}")
    return path


def unavailable(explicit: str | Path | None = None) -> str:
    """Why LAPP cannot run here (the optional extra or the model is missing), or ""."""
    try:
        from impact.lapp.text import import_extra, model_zip_path

        import_extra()
        model_zip_path()
        model_path(explicit)
    except InputError as exc:
        return str(exc)
    return ""


def model_digest(path: Path) -> str:
    """The first 12 hex digits of the model file's SHA-256 (which model a row used)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


@dataclass(frozen=True)
class LappOptions:
    """The LAPP row: its name, its model file and the instruction's cost threshold."""

    name: str = "lapp"
    model: str = ""  # model file; "" = $IMPACT_LAPP_MODEL, else the packaged model
    model_sha256: str = ""  # its digest's first 12 hex digits, for the record
    low_cost_max: int = 5  # objects costing at most this "can be collided with" (Sec. V-C)
    algorithm: str = "rrt"  # the paper's LAPP plans with RRT


def instruction_for(problem: PlanProblem, low_cost_max: int) -> str:
    """The paper-style instruction for this problem's object costs and labels."""
    from impact.lapp.instructions import paper_instruction

    maps, context = problem.maps, problem.context
    if context is None:
        raise ValueError("lapp: the plan problem carries no scene picture (PlanProblem.context)")
    allowed = [
        context.labels.get(n, n)
        for n in maps.names
        if n != maps.target and maps.costs.get(n, 10) <= low_cost_max
    ]
    return paper_instruction(allowed)


def evaluated_layers(
    shape: tuple[int, int, int], origin_z: float, cell_m: float, z_range_m, start_z: float
) -> tuple[int, int]:
    """[k0, k1): the grid layers the sampling planner can read, by its own voxel rule
    (`int((z - origin_z) / cell)`, clamped to the grid): every height of its state space
    `z_range_m` and the start's height, which it checks before searching."""
    nz = shape[2]

    def layer(z: float) -> int:
        return min(max(int((z - origin_z) / cell_m), 0), nz - 1)

    z_lo, z_hi = z_range_m
    return min(layer(z_lo), layer(start_z)), max(layer(z_hi), layer(start_z)) + 1


def check_rig(model, context: SceneContext) -> None:
    """ValueError unless the context's first cameras are the ones the model's glimpse was
    trained with (the same calibrations, to 1e-6): a moved camera would read the pictures
    at the wrong pixels."""
    from impact.lapp.glimpse import THUMBNAIL_SCALE

    if model.glimpse is None:
        return
    scale = np.diag([THUMBNAIL_SCALE, THUMBNAIL_SCALE, 1.0])
    have = [scale @ np.asarray(p, dtype=np.float64) for p in context.projections]
    want = model.glimpse.projections
    if len(have) < len(want) or not all(
        np.allclose(h, w, rtol=1e-6, atol=1e-6) for h, w in zip(have, want, strict=False)
    ):
        raise ValueError(
            f"lapp: the model's glimpse was trained with {len(want)} camera(s) of the "
            "simulator's default rig, and this scene's cameras differ"
        )


def learned_blocked(
    problem: PlanProblem, options: LappOptions, sampler: SamplingOptions | None = None
) -> np.ndarray:
    """(nx, ny, nz) bool: voxels whose centre, as a tool position at the start's yaw, the
    learned function calls a collision with an object the instruction does not allow.
    Only the layers `sampler` (default: the LAPP row's) can read are evaluated
    (`evaluated_layers`); the others are blocked and never read."""
    from impact.lapp.data import thumbnail
    from impact.lapp.model import CollisionModel
    from impact.lapp.text import SentenceEncoder

    model = CollisionModel.load(model_path(options.model or None))
    check_rig(model, problem.context)
    text = SentenceEncoder.load().encode([instruction_for(problem, options.low_cost_max)])[0]
    pictures = np.stack([thumbnail(rgb) for rgb in problem.context.rgb])  # front first
    image = model.embed_image(pictures[0])
    g = problem.maps.grid
    nx, ny, nz = g.shape
    sampler = sampler or SamplingOptions(options.name, options.algorithm)
    k0, k1 = evaluated_layers(
        g.shape, float(g.origin[2]), g.cell_m, sampler.z_range_m, problem.motion.approach_height_m
    )
    blocked = np.ones((nx, ny, nz), dtype=bool)
    idx = np.indices((nx, ny, k1 - k0)).reshape(3, -1).T + np.array([0, 0, k0])
    centres = np.asarray(g.origin) + (idx + 0.5) * g.cell_m
    configs = np.column_stack([centres, np.full(len(centres), problem.start.yaw)])
    p = model.collision_probability(image, text, configs.astype(np.float32), pictures)
    blocked[:, :, k0:k1] = (np.asarray(p) >= model.threshold).reshape(nx, ny, k1 - k0)
    return blocked


class _LearnedRRT(SamplingPlanner):
    """The sampling planner with its validity grid from the learned function."""

    def __init__(self, options: LappOptions):
        super().__init__(SamplingOptions(options.name, options.algorithm))
        self.lapp = options

    def grids(self, problem: PlanProblem):
        blocked = learned_blocked(problem, self.lapp, self.options)
        return build_grids(problem, self.options, blocked=blocked)


class LappPlanner:
    """LAPP: RRT whose validity check is the learned collision function."""

    def __init__(self, options: LappOptions | None = None):
        self.options = options or LappOptions()
        self.name = self.options.name
        self.uses = frozenset({MapKind.V})
        self.allows_contact = True
        self._rrt = _LearnedRRT(self.options)

    def plan(self, problem: PlanProblem, rng: np.random.Generator) -> PlanResult:
        return self._rrt.plan(problem, rng)
