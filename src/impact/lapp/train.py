"""Fit LAPP's collision function (Xie et al. 2023, Sec. 3) on a data folder written by
`impact lapp data` (`lapp_data.npz` + `meta.json`, checked against `ARRAYS` by `read_data`).

Scenes, never samples, are held out: the views of one scene share a layout, so a sample split
would report memorisation. The seeded rng picks the held-out scenes (20%, at least one) unless
they are given, then a validation share (15%, at least one) of the remaining scenes, on which
training stops early (lowest log loss, patience `patience` epochs). The image encoder, the
instruction reducer and the configuration range are fit on the training scenes' views only.
Training samples beyond `max_samples` are subsampled with the same rng. The decision threshold
is the fixed `threshold` (0.5: unweighted log loss gives calibrated probabilities, and
"more likely than not to hit a forbidden object" is the planner's reading); it is not tuned.
"""

from __future__ import annotations

import json
import time
import zipfile
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from impact.errors import PATH_CHARS, InputError, literal
from impact.lapp.glimpse import default_glimpse
from impact.lapp.model import (
    THUMBNAIL_SHAPE,
    CollisionModel,
    ConfigFeatures,
    Projection,
    block_average,
)

DATA_FILE, META_FILE = "lapp_data.npz", "meta.json"
DATA_FORMAT = 2  # impact.lapp.data.FORMAT: (V, C, 120, 160, 3) images, front first
DATA_HINT = "write one with: impact lapp data ... --out DIR"
ARRAYS = {  # name -> (dtype kind, dimensions)
    "images": ("u", 5),
    "view_seed": ("i", 1),
    "instructions": ("U", 1),
    "instruction_view": ("i", 1),
    "configs": ("f", 2),
    "config_view": ("i", 1),
    "config_touch": ("u", 1),
    "sample_config": ("i", 1),
    "sample_instruction": ("i", 1),
    "label": ("u", 1),
}


@dataclass(frozen=True)
class TrainConfig:
    """Everything that shapes a model besides the data; `seed` and the held-out scenes are
    arguments of `train`."""

    max_samples: int | None = 600_000  # training samples kept (seeded subsample); None: all
    # k_i, PCA components of the thumbnails (<= training views - 1); 2 chosen on the
    # validation scenes of the packaged model's data (docs/architecture.md, "LAPP")
    image_components: int = 2
    text_components: int = 32  # k_t, PCA components of the instruction embeddings
    fourier_features: int = 32  # F, rows of the random Fourier matrix B
    fourier_scale: float = 1.0  # σ of B's entries, cycles per unit of scaled position
    hidden: tuple[int, ...] = (128, 64)  # hidden layer widths
    activation: str = "relu"
    alpha: float = 1e-4  # L2 penalty
    batch_size: int = 512
    learning_rate: float = 1e-3  # Adam step
    max_epochs: int = 60
    patience: int = 6  # epochs without a better validation loss before stopping
    holdout_share: float = 0.2  # share of scene names held out when none are given
    validation_share: float = 0.15  # share of the training scene names used to stop early
    balance_classes: bool = False  # weight samples so both labels weigh the same
    threshold: float = 0.5  # valid when P(forbidden contact) < threshold
    # cameras whose pictures the head sees at each configuration (lapp/glimpse.py): the
    # first k of the data's (front, left, right); 0 = no glimpse. 3 chosen on the validation
    # scenes of the packaged model's data (docs/architecture.md, "LAPP")
    glimpse_cameras: int = 3

    def __post_init__(self) -> None:
        if self.max_samples is not None and self.max_samples < 100:
            raise InputError(f"max_samples must be at least 100, got {self.max_samples}")
        for name in ("image_components", "text_components", "fourier_features", "max_epochs"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if self.glimpse_cameras < 0:
            raise ValueError(f"glimpse_cameras must be >= 0, got {self.glimpse_cameras}")
        if not (0 < self.holdout_share < 1 and 0 < self.validation_share < 1):
            raise ValueError("holdout_share and validation_share must be in (0, 1)")


@dataclass(frozen=True)
class LappData:
    """A data folder's arrays (names and shapes as in the format) and its meta.json."""

    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]
    view_scene: tuple[str, ...]  # (V,) scene name of each view

    @property
    def scenes(self) -> tuple[str, ...]:
        return tuple(sorted(set(self.view_scene)))


@dataclass(frozen=True)
class SplitMetrics:
    """Classification figures on one split; label 1 (forbidden contact) is the positive class."""

    samples: int
    positives: int  # samples labelled 1
    predicted_positives: int  # samples with probability >= threshold
    base_rate: float  # positives / samples
    accuracy: float
    precision: float  # 0 when nothing is predicted positive
    recall: float  # 0 when there are no positives

    @classmethod
    def of(cls, probability: np.ndarray, label: np.ndarray, threshold: float) -> SplitMetrics:
        predicted, truth = probability >= threshold, label.astype(bool)
        tp = int(np.sum(predicted & truth))
        n, pos, pred = len(truth), int(truth.sum()), int(predicted.sum())
        return cls(
            samples=n,
            positives=pos,
            predicted_positives=pred,
            base_rate=pos / max(n, 1),
            accuracy=float(np.mean(predicted == truth)) if n else 0.0,
            precision=tp / pred if pred else 0.0,
            recall=tp / pos if pos else 0.0,
        )


@dataclass(frozen=True)
class TrainReport:
    """What `train` did: the split, the figures, the time."""

    seed: int
    data_revision: str  # meta.json "revision" of the data folder
    train_scenes: tuple[str, ...]  # the fit scenes and the validation scenes
    validation_scenes: tuple[str, ...]  # training scenes used only to stop early
    holdout_scenes: tuple[str, ...]
    samples_available: int  # samples of the fit scenes before subsampling
    train: SplitMetrics  # on the (subsampled) fit samples
    validation: SplitMetrics
    holdout: SplitMetrics
    epochs: int  # epochs run; the model is the best one on validation
    best_epoch: int
    threshold: float
    train_seconds: float  # wall time of `train`, encoding included

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def read_data(data_dir: Path) -> LappData:
    """Read and check a data folder; InputError (one line) when missing or malformed."""
    data_dir = Path(data_dir)
    shown = f"LAPP data {literal(str(data_dir), PATH_CHARS)}"
    if not data_dir.is_dir():
        raise InputError(f"{shown} is not a folder; {DATA_HINT}")
    for name in (DATA_FILE, META_FILE):
        if not (data_dir / name).is_file():
            raise InputError(f"{shown} has no {name}; {DATA_HINT}")
    try:
        meta = json.loads((data_dir / META_FILE).read_text(encoding="utf-8"))
        with np.load(data_dir / DATA_FILE, allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in ARRAYS if name in npz.files}
    except (OSError, EOFError, ValueError, TypeError, AttributeError, zipfile.BadZipFile) as exc:
        reason = literal(str(exc) or type(exc).__name__, 80)
        raise InputError(f"{shown} cannot be read ({reason}); {DATA_HINT}") from None
    problem = _data_problem(arrays, meta)
    if problem:
        raise InputError(f"{shown} is malformed: {problem}")
    scenes = tuple(str(v["scene"]) for v in meta["views"])
    return LappData(arrays=arrays, meta=meta, view_scene=scenes)


def _data_problem(a: dict[str, np.ndarray], meta: Any) -> str:
    """The first way the folder breaks the format, or ''."""
    if isinstance(meta, dict) and meta.get("format") != DATA_FORMAT:
        return (
            f"{META_FILE} is format {meta.get('format')}, this version reads format "
            f"{DATA_FORMAT} (every camera's pictures); write it again with impact lapp data"
        )
    for name, (kind, ndim) in ARRAYS.items():
        if name not in a:
            return f"{DATA_FILE} has no array '{name}'"
        if a[name].dtype.kind != kind or a[name].ndim != ndim:
            return f"'{name}' is {a[name].dtype} with {a[name].ndim} dimensions"
    if not isinstance(meta, dict) or meta.get("format") != DATA_FORMAT:
        return f"{META_FILE} is not format {DATA_FORMAT}"
    views = meta.get("views")
    v = a["images"].shape[0]
    if a["images"].shape[2:] != THUMBNAIL_SHAPE or len(a["view_seed"]) != v:
        return f"'images' must be (V, C, 120, 160, 3), got {a['images'].shape}"
    cameras = meta.get("cameras")
    if not isinstance(cameras, list) or len(cameras) != a["images"].shape[1]:
        return f"{META_FILE} cameras must name the {a['images'].shape[1]} pictures of each view"
    if not isinstance(views, list) or len(views) != v:
        return f"{META_FILE} views must list the {v} views of {DATA_FILE}"
    if not all(isinstance(x, dict) and isinstance(x.get("scene"), str) for x in views):
        return f"every {META_FILE} view needs a scene name"
    n_i, n_c, n_s = len(a["instructions"]), len(a["configs"]), len(a["label"])
    if a["configs"].shape[1] != 4:
        return f"'configs' must be (N, 4), got {a['configs'].shape}"
    if not np.isfinite(a["configs"]).all():
        return "'configs' holds a NaN or infinity"
    lengths = {
        "instruction_view": n_i,
        "config_view": n_c,
        "config_touch": n_c,
        "sample_config": n_s,
        "sample_instruction": n_s,
    }
    for name, n in lengths.items():
        if len(a[name]) != n:
            return f"'{name}' has {len(a[name])} entries, expected {n}"
    for name, n in (
        ("instruction_view", v),
        ("config_view", v),
        ("sample_config", n_c),
        ("sample_instruction", n_i),
    ):
        if len(a[name]) and (a[name].min() < 0 or a[name].max() >= n):
            return f"'{name}' points outside 0..{n - 1}"
    if len(a["label"]) and a["label"].max() > 1:
        return "'label' must be 0 or 1"
    views_c = a["config_view"][a["sample_config"]]
    if not np.array_equal(views_c, a["instruction_view"][a["sample_instruction"]]):
        return "a sample pairs a configuration and an instruction of different views"
    return ""


def _check_cameras(names: Any, glimpse_cameras: int) -> None:
    """The data's cameras must be the simulator's default rig in its order: the glimpse
    projects with those calibrations (impact.lapp.glimpse.default_glimpse)."""
    from impact.sim.config import SimConfig

    rig = [c.name for c in SimConfig().cameras][:glimpse_cameras]
    if glimpse_cameras and (not isinstance(names, list) or names[:glimpse_cameras] != rig):
        raise InputError(
            f"the data's cameras {names} are not the default rig {rig} the glimpse projects "
            "with; write the data again with impact lapp data"
        )


def choose_scenes(
    scenes: tuple[str, ...],
    holdout: tuple[str, ...] | None,
    config: TrainConfig,
    rng: np.random.Generator,
) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(fit, validation, holdout) scene names; InputError for an unknown or too few scenes."""
    if holdout is None:
        count = max(1, round(config.holdout_share * len(scenes)))
        holdout = tuple(sorted(rng.choice(scenes, size=count, replace=False).tolist()))
    unknown = sorted(set(holdout) - set(scenes))
    if unknown:
        known = ", ".join(scenes)
        raise InputError(f"held-out scene {literal(unknown[0])!r} is not in the data ({known})")
    rest = tuple(s for s in scenes if s not in holdout)
    if len(rest) < 2 or not holdout:
        raise InputError(
            f"need at least one held-out scene and two training scenes (fit and validation); "
            f"the data has {len(scenes)} scene names, {len(holdout)} held out"
        )
    count = max(1, round(config.validation_share * len(rest)))
    validation = tuple(sorted(rng.choice(rest, size=count, replace=False).tolist()))
    fit = tuple(s for s in rest if s not in validation)
    return fit, validation, tuple(sorted(holdout))


def train(
    data_dir: Path,
    seed: int = 0,
    holdout: tuple[str, ...] | None = None,
    config: TrainConfig = TrainConfig(),  # frozen, so one shared default is safe
) -> tuple[CollisionModel, TrainReport]:
    """Fit a CollisionModel on a data folder; `holdout` scene names, or None for the seeded
    rng's choice. Deterministic for a given folder, seed and config (same model bytes)."""
    from sklearn.neural_network import MLPClassifier

    from impact.lapp.text import SentenceEncoder

    started = time.perf_counter()
    data = read_data(data_dir)
    a = data.arrays
    rng = np.random.default_rng(seed)
    fit_s, val_s, hold_s = choose_scenes(data.scenes, holdout, config, rng)
    scene_of_view = np.array(data.view_scene)
    train_views = np.flatnonzero(np.isin(scene_of_view, fit_s + val_s))
    sample_view = a["config_view"][a["sample_config"]]
    split = {
        name: np.flatnonzero(np.isin(scene_of_view[sample_view], names))
        for name, names in (("fit", fit_s), ("validation", val_s), ("holdout", hold_s))
    }
    if min(len(idx) for idx in split.values()) == 0:
        raise InputError("every split (fit, validation, held-out scenes) needs samples")
    available = len(split["fit"])
    if config.max_samples is not None and available > config.max_samples:
        split["fit"] = np.sort(rng.choice(split["fit"], config.max_samples, replace=False))

    front = a["images"][:, 0]  # the image code reads the front camera, as LAPP reads one
    pixels = np.concatenate(  # (V, 3600); in chunks, as float32 thumbnails are 230 kB a view
        [block_average(front[i : i + 256]) for i in range(0, len(front), 256)]
    )
    image = Projection.fit(pixels[train_views], config.image_components)
    image_table = image(pixels)  # (V, k_i)
    distinct, instruction_text = np.unique(a["instructions"], return_inverse=True)
    embeddings = SentenceEncoder.load().encode(distinct.tolist())  # each distinct string once
    in_train = np.isin(a["instruction_view"], train_views)
    train_text = np.unique(instruction_text[in_train])
    if len(train_text) < 2:
        raise InputError("the training scenes need at least two distinct instructions")
    text = Projection.fit(embeddings[train_text], config.text_components)
    text_table = text(embeddings)[instruction_text]  # (I, k_t)
    in_train_c = np.isin(a["config_view"], train_views)
    bank = ConfigFeatures.fit(
        a["configs"][in_train_c], config.fourier_features, config.fourier_scale, rng
    )

    cameras = a["images"].shape[1]
    if config.glimpse_cameras > cameras:
        raise InputError(
            f"glimpse_cameras is {config.glimpse_cameras} but the data has {cameras} camera(s)"
        )
    glimpse = default_glimpse(config.glimpse_cameras) if config.glimpse_cameras else None
    _check_cameras(data.meta.get("cameras"), config.glimpse_cameras)
    glimpse_table = None
    if glimpse is not None:  # (N, C 3 M): each configuration seen in its own view's pictures
        glimpse_table = np.zeros((len(a["configs"]), glimpse.size), dtype=np.float32)
        for v in range(len(a["images"])):
            rows = np.flatnonzero(a["config_view"] == v)
            glimpse_table[rows] = glimpse(a["images"][v], a["configs"][rows])

    def features(samples: np.ndarray) -> np.ndarray:
        c, i = a["sample_config"][samples], a["sample_instruction"][samples]
        view = a["config_view"][c]
        parts = [image_table[view], text_table[i], bank(a["configs"][c])]
        if glimpse_table is not None:
            parts.append(glimpse_table[c])
        return np.concatenate(parts, axis=1, dtype=np.float32)

    x_fit, y_fit = features(split["fit"]), a["label"][split["fit"]].astype(np.int64)
    x_val, y_val = features(split["validation"]), a["label"][split["validation"]].astype(float)
    weight = None
    if config.balance_classes:
        share = np.clip(y_fit.mean(), 1e-6, 1 - 1e-6)
        weight = np.where(y_fit == 1, 0.5 / share, 0.5 / (1 - share))
    mlp = MLPClassifier(
        hidden_layer_sizes=config.hidden,
        activation=config.activation,
        solver="adam",
        alpha=config.alpha,
        batch_size=min(config.batch_size, len(y_fit)),
        learning_rate_init=config.learning_rate,
        random_state=seed,
        shuffle=True,
    )
    best: tuple[float, int, list, list] = (np.inf, 0, [], [])
    epochs = 0
    for epoch in range(1, config.max_epochs + 1):
        mlp.partial_fit(x_fit, y_fit, sample_weight=weight, classes=np.array([0, 1]))
        epochs = epoch
        p = np.clip(mlp.predict_proba(x_val)[:, 1], 1e-7, 1 - 1e-7)
        loss = float(-np.mean(y_val * np.log(p) + (1 - y_val) * np.log(1 - p)))
        if loss < best[0] - 1e-5:
            best = (
                loss,
                epoch,
                [w.copy() for w in mlp.coefs_],
                [b.copy() for b in mlp.intercepts_],
            )
        elif epoch - best[1] >= config.patience:
            break
    mlp.coefs_, mlp.intercepts_ = best[2], best[3]

    head = CollisionModel(
        image=image,
        text=text,
        configs=bank,
        weights=tuple(w.astype(np.float32) for w in mlp.coefs_),
        biases=tuple(b.astype(np.float32) for b in mlp.intercepts_),
        activation=config.activation,
        threshold=config.threshold,
        glimpse=glimpse,
    )
    metrics = {
        "train": SplitMetrics.of(head.forward(x_fit), y_fit, config.threshold),
        "validation": SplitMetrics.of(head.forward(x_val), y_val, config.threshold),
        "holdout": SplitMetrics.of(
            head.forward(features(split["holdout"])),
            a["label"][split["holdout"]],
            config.threshold,
        ),
    }
    report = TrainReport(
        seed=seed,
        data_revision=str(data.meta.get("revision", "unknown")),
        train_scenes=fit_s + val_s,
        validation_scenes=val_s,
        holdout_scenes=hold_s,
        samples_available=available,
        epochs=epochs,
        best_epoch=best[1],
        threshold=config.threshold,
        train_seconds=round(time.perf_counter() - started, 3),
        **metrics,
    )
    provenance = {k: v for k, v in report.to_json().items() if k != "train_seconds"}
    provenance["data_seed"] = data.meta.get("seed")
    provenance["config"] = asdict(config)
    return replace(head, metadata={"training": provenance}), report
