"""The training data of the LAPP baseline: labelled tool configurations under instructions.

LAPP (Xie et al., "Language-Conditioned Path Planning") learns a collision function of an
image embedding of the scene, a text embedding of an instruction and a robot configuration:
1 when the robot at that configuration touches an object the instruction does not allow.
One view per (scene, trial seed): the jittered world a trial builds
(`World.create(spec, seed)`), its cameras' pictures (front first), N tool configurations
labelled by the simulator's contact test (`impact.sim.contact_probe`) and a few
instructions. The files: `lapp_data.npz` (the arrays of `dataset_arrays`, named, typed and
shaped as `impact.lapp.train.ARRAYS` checks) and `meta.json` (`dataset_meta`); the format
is in docs/architecture.md, "The LAPP baseline".
"""

from __future__ import annotations

import enum
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from impact.errors import PATH_CHARS, InputError, literal
from impact.lapp.instructions import TEMPLATES, instruction_for
from impact.robot.kinematics import planar_ik
from impact.scene.assets import get_asset
from impact.scene.placement import Placement
from impact.scene.spec import SceneSpec

FORMAT = 2  # meta.json "format" (2: every camera's thumbnail, not the front's only)
DATA_FILE, META_FILE = "lapp_data.npz", "meta.json"
THUMBNAIL_HEIGHT = 120  # pixels: 480-row camera pictures are block-averaged 4 x 4
MAX_OBJECTS = 64  # bits of `config_touch` (uint64)


class InstructionKind(enum.Enum):
    """Where an instruction's allowed set comes from."""

    THRESHOLD = "threshold"  # the non-target objects of cost <= threshold (paper's low-cost set)
    NOTHING = "nothing"  # no object
    SUBSET = "subset"  # a random set of labels


@dataclass(frozen=True)
class LappDataOptions:
    """What `write_lapp_data` samples; seeds are fields, and go into meta.json."""

    count: int  # configurations per view, N
    seed: int = 0  # S: view rng = default_rng([S, scene index, trial seed])
    trials: int = 1  # views per scene: trial seeds 0..trials-1
    threshold: int = 5  # the low-cost set: reference cost <= this (0..10 scale)
    # Tool-centre heights [m] above the table top; the sampling planners' z range
    # (impact.planning.sampling.SamplingOptions.z_range_m).
    z_range_m: tuple[float, float] = (0.02, 0.35)
    near_margin_m: float = 0.08  # near samples: footprint bounding box grown by this [m]
    near_above_m: float = 0.10  # near samples: z up to the object's top plus this [m]
    draws_per_config: int = 50  # rejection cap: draws per wanted configuration

    def __post_init__(self) -> None:
        if self.count < 2:
            raise InputError(
                f"--count must be at least 2 (half uniform, half near), got {self.count}"
            )
        if self.trials < 1:
            raise InputError(f"--trials must be at least 1, got {self.trials}")
        if self.seed < 0:
            raise InputError(f"--seed must be >= 0, got {self.seed}")
        lo, hi = self.z_range_m
        if not 0 <= lo < hi:
            raise ValueError(f"z_range_m must be 0 <= low < high, got {self.z_range_m}")


@dataclass(frozen=True)
class ViewInstruction:
    """One instruction of a view: its text, the object names it allows (target excluded)."""

    text: str
    allowed: tuple[str, ...]
    kind: InstructionKind


@dataclass(frozen=True)
class LappView:
    """One (scene, trial seed) with its labelled configurations.

    images: (C, 120, 160, 3) uint8 thumbnails of the cameras, front first (SimConfig's
    order; `cameras` names them). configs: (N, 4) float32 tool
    centre x, y, z [m] (world frame, z above the table top) and yaw [rad]. touch: (N,) uint64,
    bit k set when the robot touches objects[k].
    """

    scene: str
    seed: int
    target: str
    objects: tuple[str, ...]
    labels: dict[str, str]
    costs: dict[str, int]
    cameras: tuple[str, ...]
    images: np.ndarray
    configs: np.ndarray
    touch: np.ndarray
    instructions: tuple[ViewInstruction, ...]

    def bits(self, names: Sequence[str]) -> np.uint64:
        """The `touch` mask of these object names."""
        mask = 0
        for name in names:
            mask |= 1 << self.objects.index(name)
        return np.uint64(mask)

    def labels_under(self, instruction: ViewInstruction) -> np.ndarray:
        """(N,) uint8: 1 where the robot touches an object the instruction does not allow
        (the target is always allowed)."""
        allowed = self.bits((*instruction.allowed, self.target))
        return ((self.touch & ~allowed) != 0).astype(np.uint8)


@dataclass(frozen=True)
class SceneSummary:
    """What one scene added to the data set."""

    scene: str
    views: int
    configurations: int
    instructions: int
    samples: int
    positive_share: float  # share of its samples with label 1
    touching_share: float  # share of its configurations touching any object
    seconds: float  # wall-clock time [s]


@dataclass(frozen=True)
class LappDataSummary:
    """The written data set."""

    scenes: tuple[SceneSummary, ...]
    views: int
    configurations: int
    samples: int
    positive_share: float
    data_file: Path
    meta_file: Path
    data_bytes: int


def thumbnail(rgb: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 -> (H // f, W // f, 3) uint8, the mean of each f x f block rounded to
    the nearest integer, f = H // 120 (640 x 480 -> 160 x 120). Rows and columns past the
    last whole block are dropped. Used for the data set and at plan time alike."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"thumbnail wants an (H, W, 3) uint8 image, got {rgb.shape} {rgb.dtype}")
    f = rgb.shape[0] // THUMBNAIL_HEIGHT
    if f < 1 or rgb.shape[1] < f:
        raise ValueError(f"thumbnail wants at least {THUMBNAIL_HEIGHT} rows, got {rgb.shape[0]}")
    h, w = rgb.shape[0] // f, rgb.shape[1] // f
    blocks = rgb[: h * f, : w * f].reshape(h, f, w, f, 3).astype(np.float64)
    return np.rint(blocks.mean(axis=(1, 3))).astype(np.uint8)


def sample_configs(
    spec: SceneSpec,
    placements: dict[str, Placement],
    n: int,
    rng: np.random.Generator,
    options: LappDataOptions,
) -> np.ndarray:
    """(n, 4) float32 reachable tool configurations at the scene's start yaw: n - n // 2
    uniform over the workspace, then n // 2 near objects (one picked uniformly; x, y in its
    footprint's bounding box grown by `near_margin_m`, z from the low end of `z_range_m` to
    its top + `near_above_m`). A draw the planar posture cannot reach (`planar_ik` None) is
    drawn again; RuntimeError after `draws_per_config` draws per configuration."""
    yaw = math.radians(spec.start[2])
    z_lo, z_hi = options.z_range_m
    (x0, x1), (y0, y1) = spec.workspace.x, spec.workspace.y
    names = list(placements)

    def uniform() -> tuple[float, float, float]:
        return rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(z_lo, z_hi)

    def near() -> tuple[float, float, float]:
        pl = placements[names[int(rng.integers(len(names)))]]
        lo = pl.footprint_xy.min(axis=0) - options.near_margin_m
        hi = pl.footprint_xy.max(axis=0) + options.near_margin_m
        top = max(pl.top_z + options.near_above_m, z_lo)
        return rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1]), rng.uniform(z_lo, top)

    rows: list[np.ndarray] = []
    for draw, wanted in ((uniform, n - n // 2), (near, n // 2)):
        got, draws = 0, 0
        while got < wanted:
            if draws >= options.draws_per_config * wanted:
                raise RuntimeError(
                    f"{spec.name}: only {got} of {wanted} {draw.__name__} configurations in "
                    f"the arm's reach after {draws} draws; check the scene's workspace"
                )
            draws += 1
            row = np.array([*draw(), yaw], dtype=np.float32)
            if planar_ik(row[:3].astype(float), float(row[3])) is not None:
                rows.append(row)
                got += 1
    return np.stack(rows)


def view_instructions(
    spec: SceneSpec,
    labels: dict[str, str],
    rng: np.random.Generator,
    threshold: int,
) -> tuple[ViewInstruction, ...]:
    """A view's instructions: the low-cost set (cost <= threshold), nothing, then one or two
    random subsets. A subset is drawn over distinct labels and allows every object with a
    drawn label, so no instruction names a label it half allows (two wine glasses)."""
    others = [o for o in spec.objects if o.name != spec.target]
    low = tuple(o.name for o in others if o.reference_cost <= threshold)

    def make(allowed: tuple[str, ...], kind: InstructionKind) -> ViewInstruction:
        text = instruction_for([labels[n] for n in allowed], rng)
        return ViewInstruction(text, allowed, kind)

    out = [make(low, InstructionKind.THRESHOLD), make((), InstructionKind.NOTHING)]
    distinct = list(dict.fromkeys(labels[o.name] for o in others))
    if distinct:
        for _ in range(int(rng.integers(1, 3))):
            k = int(rng.integers(1, len(distinct) + 1))
            chosen = {distinct[i] for i in rng.choice(len(distinct), size=k, replace=False)}
            allowed = tuple(o.name for o in others if labels[o.name] in chosen)
            out.append(make(allowed, InstructionKind.SUBSET))
    return tuple(out)


def build_view(
    spec: SceneSpec, scene_index: int, trial_seed: int, options: LappDataOptions
) -> LappView:
    """The view of one trial: the world `World.create(spec, seed=trial_seed)` builds, its
    pictures, `options.count` labelled configurations and the instructions, all drawn
    from `default_rng([options.seed, scene_index, trial_seed])`."""
    from impact.sim.contact_probe import touched_objects
    from impact.sim.world import World

    if len(spec.objects) > MAX_OBJECTS:
        raise InputError(f"{spec.name}: {len(spec.objects)} objects; LAPP data holds at most 64")
    rng = np.random.default_rng([options.seed, scene_index, trial_seed])
    labels = {o.name: spec.label_of(o.name, get_asset(o.asset).label) for o in spec.objects}
    with World.create(spec, seed=trial_seed) as world:
        frames = world.observe().frames
        images = np.stack([thumbnail(f.rgb) for f in frames])
        objects = world.object_names
        configs = sample_configs(spec, world.placements, options.count, rng, options)
        touched = touched_objects(world, configs.astype(float))
    index = {name: k for k, name in enumerate(objects)}
    touch = np.array([sum(1 << index[n] for n in t) for t in touched], dtype=np.uint64)
    return LappView(
        scene=spec.name,
        seed=trial_seed,
        target=spec.target,
        objects=objects,
        labels={n: labels[n] for n in objects},
        costs={n: spec.object(n).reference_cost for n in objects},
        cameras=tuple(f.name for f in frames),
        images=images,
        configs=configs,
        touch=touch,
        instructions=view_instructions(spec, labels, rng, options.threshold),
    )


def check_out_dir(out: Path) -> Path:
    """`out` as a new data folder (created when missing); InputError when it already holds
    a data set or cannot take files."""
    from impact.outputs import output_dir

    if (Path(out) / DATA_FILE).exists():
        raise InputError(
            f"--out {literal(str(out), PATH_CHARS)} already holds {DATA_FILE}; "
            "give a new folder or delete it"
        )
    return output_dir(out)


def dataset_arrays(views: Sequence[LappView]) -> dict[str, np.ndarray]:
    """The arrays of `lapp_data.npz` (the contract's names, dtypes and shapes)."""
    texts: list[str] = []
    instruction_view: list[int] = []
    sample_config: list[np.ndarray] = []
    sample_instruction: list[np.ndarray] = []
    label: list[np.ndarray] = []
    first_config = 0
    for v, view in enumerate(views):
        n = len(view.configs)
        for instruction in view.instructions:
            i = len(texts)
            texts.append(instruction.text)
            instruction_view.append(v)
            sample_config.append(np.arange(first_config, first_config + n, dtype=np.int32))
            sample_instruction.append(np.full(n, i, dtype=np.int32))
            label.append(view.labels_under(instruction))
        first_config += n
    return {
        "images": np.stack([view.images for view in views]).astype(np.uint8),
        "view_seed": np.array([view.seed for view in views], dtype=np.int32),
        "instructions": np.array(texts, dtype=np.str_),
        "instruction_view": np.array(instruction_view, dtype=np.int32),
        "configs": np.concatenate([view.configs for view in views]).astype(np.float32),
        "config_view": np.concatenate(
            [np.full(len(view.configs), v, dtype=np.int32) for v, view in enumerate(views)]
        ),
        "config_touch": np.concatenate([view.touch for view in views]).astype(np.uint64),
        "sample_config": np.concatenate(sample_config),
        "sample_instruction": np.concatenate(sample_instruction),
        "label": np.concatenate(label).astype(np.uint8),
    }


def dataset_meta(
    views: Sequence[LappView], sources: Sequence[str], options: LappDataOptions
) -> dict:
    """The content of `meta.json`."""
    from impact.eval.provenance import git_revision

    return {
        "format": FORMAT,
        "revision": git_revision(),
        "seed": options.seed,
        "count": options.count,
        "scenes": list(sources),
        "templates": list(TEMPLATES),
        "threshold": options.threshold,
        "cameras": list(views[0].cameras) if views else [],  # the order of each view's images
        "views": [
            {
                "scene": view.scene,
                "seed": view.seed,
                "target": view.target,
                "objects": list(view.objects),
                "labels": view.labels,
                "costs": view.costs,
            }
            for view in views
        ],
        "instructions": [
            {"view": v, "allowed": list(ins.allowed), "kind": ins.kind.value}
            for v, view in enumerate(views)
            for ins in view.instructions
        ],
    }


def write_lapp_data(
    sources: Sequence[str],
    options: LappDataOptions,
    out: Path,
    on_scene: Callable[[SceneSummary], None] | None = None,
) -> LappDataSummary:
    """Build every view of `sources` (bundled names or YAML paths) and write
    `out/lapp_data.npz`, then `out/meta.json` (each atomically: a temporary file, then
    `os.replace`). `on_scene` hears each scene as it finishes."""
    from impact.scene.loader import load_scene

    if not sources:
        raise InputError("--scenes: give at least one bundled scene name or YAML path")
    specs = [load_scene(s) for s in sources]  # a bad scene fails before any work
    out = check_out_dir(out)
    views: list[LappView] = []
    summaries: list[SceneSummary] = []
    for k, spec in enumerate(specs):
        t0 = time.perf_counter()
        built = [build_view(spec, k, seed, options) for seed in range(options.trials)]
        views.extend(built)
        labels = np.concatenate([v.labels_under(i) for v in built for i in v.instructions])
        touching = np.concatenate([v.touch != 0 for v in built])
        summary = SceneSummary(
            scene=spec.name,
            views=len(built),
            configurations=int(touching.size),
            instructions=sum(len(v.instructions) for v in built),
            samples=int(labels.size),
            positive_share=float(labels.mean()),
            touching_share=float(touching.mean()),
            seconds=time.perf_counter() - t0,
        )
        summaries.append(summary)
        if on_scene is not None:
            on_scene(summary)
    arrays = dataset_arrays(views)
    data_file, meta_file = out / DATA_FILE, out / META_FILE
    tmp = out / f".{DATA_FILE}.{os.getpid()}.tmp.npz"
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, data_file)
    tmp = out / f".{META_FILE}.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(dataset_meta(views, sources, options), indent=1) + "\n")
    os.replace(tmp, meta_file)
    return LappDataSummary(
        scenes=tuple(summaries),
        views=len(views),
        configurations=len(arrays["configs"]),
        samples=len(arrays["label"]),
        positive_share=float(arrays["label"].mean()),
        data_file=data_file,
        meta_file=meta_file,
        data_bytes=data_file.stat().st_size,
    )
