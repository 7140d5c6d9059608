"""The LAPP collision function f(image, instruction, configuration) -> P(forbidden contact)
(Xie et al., "Language-Conditioned Path Planning", CoRL 2023, Sec. 3), as numpy arrays.

A sampling planner treats a configuration as valid when `collision_probability(...) <
threshold`. Inputs of the head (`impact.lapp.train` fits it):

- image: the front-camera thumbnail (uint8 (120, 160, 3)) block-averaged 4x4 to (30, 40, 3),
  projected on its first k principal components (PCA fit on the training views only) and
  standardised. This is the documented departure from LAPP, which embeds the image with CLIP:
  CLIP's weights cannot be fetched here, and a data set holds tens to hundreds of views, too
  few to train a convolutional encoder, while a linear projection is exact to export, has no
  training randomness, and keeps what varies between views of one table (where each object
  sits, in pixels). It does not recognise objects it has not seen; CLIP would.
- instruction: the all-MiniLM-L6-v2 sentence embedding (384,) (`impact.lapp.text`) projected
  on the principal components of the distinct training instructions, standardised.
- configuration (x, y, z [m], yaw [rad]): x, y, z scaled to [-1, 1] by the training range,
  sin/cos of yaw and 2·yaw, and random Fourier features sin/cos(2π B p) of the scaled position
  p (Tancik et al. 2020), so that a small MLP can resolve object-sized regions.

- glimpse (when the model has one): the colours of each camera's thumbnail where points on
  the hand and arm at the configuration project (`impact.lapp.glimpse`).

The head is a scikit-learn MLPClassifier exported as weights and biases; inference is a
chunked float32 forward pass. The file is an `.npz` of plain arrays plus one json string
(`metadata`); it is written with fixed zip timestamps so that the same training run gives
the same bytes.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from impact.errors import PATH_CHARS, InputError, literal
from impact.lapp.glimpse import Glimpse

MODEL_FORMAT = 1
THUMBNAIL_SHAPE = (120, 160, 3)  # impact.lapp.data.thumbnail: 640x480 RGB averaged 4x4
IMAGE_BLOCK = 4  # the thumbnail is averaged again, 4x4, to (30, 40, 3) before the PCA
TEXT_DIM = 384  # all-MiniLM-L6-v2 sentence embedding length
CHUNK = 32768  # configurations per forward-pass chunk (~20 MB of float32 activations)
ACTIVATIONS = ("relu", "tanh", "logistic", "identity")
TRAIN_HINT = "train one with: impact lapp train DATA --out MODEL"
ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # every member's timestamp, so equal models are equal bytes


def block_average(thumbnails: np.ndarray) -> np.ndarray:
    """(V, 120, 160, 3) uint8 thumbnails -> (V, 3600) float32 in [0, 1]: means of 4x4 blocks."""
    v, h, w, c = thumbnails.shape
    b = IMAGE_BLOCK
    blocks = thumbnails.reshape(v, h // b, b, w // b, b, c).astype(np.float32).mean(axis=(2, 4))
    return blocks.reshape(v, -1) / np.float32(255.0)


@dataclass(frozen=True)
class Projection:
    """Standardised principal components, (n, d) -> (n, k): (x - mean) @ components.T / scale."""

    mean: np.ndarray  # (d,) float32, the training mean
    components: np.ndarray  # (k, d) float32, orthonormal rows, largest variance first
    scale: np.ndarray  # (k,) float32, each component's training standard deviation

    @classmethod
    def fit(cls, x: np.ndarray, k: int) -> Projection:
        """PCA of rows `x` (n, d) keeping min(k, n - 1, d) components; signs fixed so that each
        component's largest-magnitude entry is positive (SVD signs are arbitrary)."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape[0] < 2:
            raise ValueError(f"a PCA needs at least 2 rows, got {x.shape[0]}")
        mean = x.mean(axis=0)
        _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
        k = max(1, min(k, x.shape[0] - 1, x.shape[1]))
        vt = vt[:k]
        sign = np.sign(vt[np.arange(k), np.abs(vt).argmax(axis=1)])
        std = s[:k] / np.sqrt(x.shape[0] - 1)
        # a direction with no training variance would multiply noise; floor its scale
        std = np.maximum(std, 1e-3 * max(std[0], 1e-12))
        return cls(
            mean=mean.astype(np.float32),
            components=(vt * sign[:, None]).astype(np.float32),
            scale=std.astype(np.float32),
        )

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """(n, d) -> (n, k) float32."""
        return ((np.asarray(x, np.float32) - self.mean) @ self.components.T) / self.scale


@dataclass(frozen=True)
class ConfigFeatures:
    """Tool configurations (N, 4) [x, y, z m, yaw rad] -> (N, 3 + 4 + 2F) float32 features."""

    low: np.ndarray  # (3,) float32, training minimum of x, y, z [m]
    high: np.ndarray  # (3,) float32, training maximum of x, y, z [m]
    frequencies: np.ndarray  # (F, 3) float32, B: cycles per unit of the scaled position

    @classmethod
    def fit(
        cls, configs: np.ndarray, count: int, scale: float, rng: np.random.Generator
    ) -> ConfigFeatures:
        """Range of the training `configs` (N, 4); B ~ N(0, scale²), (count, 3), from `rng`."""
        low, high = configs[:, :3].min(axis=0), configs[:, :3].max(axis=0)
        high = np.maximum(high, low + 1e-3)  # a constant coordinate (one z) must not divide by 0
        b = rng.normal(0.0, scale, size=(count, 3))
        return cls(low.astype(np.float32), high.astype(np.float32), b.astype(np.float32))

    @property
    def size(self) -> int:
        return 7 + 2 * self.frequencies.shape[0]

    def __call__(self, configs: np.ndarray) -> np.ndarray:
        """(N, 4) -> (N, size) float32: [p (3), sin/cos yaw, sin/cos 2 yaw, sin/cos 2πBp]."""
        c = np.asarray(configs, np.float32)
        p = 2.0 * (c[:, :3] - self.low) / (self.high - self.low) - 1.0
        yaw = c[:, 3:4]
        phase = (2.0 * np.pi) * (p @ self.frequencies.T)
        out = [p, np.sin(yaw), np.cos(yaw), np.sin(2 * yaw), np.cos(2 * yaw)]
        return np.concatenate([*out, np.sin(phase), np.cos(phase)], axis=1, dtype=np.float32)


@dataclass(frozen=True)
class CollisionModel:
    """LAPP's collision function; build with `impact.lapp.train.train` or `CollisionModel.load`.

    Head input order: [image embedding (k_i), instruction embedding (k_t), configuration
    features (ConfigFeatures.size), the glimpse at the configuration (Glimpse.size, when the
    model has one)]."""

    image: Projection  # (3600,) block-averaged thumbnail -> (k_i,)
    text: Projection  # (384,) sentence embedding -> (k_t,)
    configs: ConfigFeatures
    weights: tuple[np.ndarray, ...]  # layer l: (in_l, out_l) float32; the last has out 1
    biases: tuple[np.ndarray, ...]  # layer l: (out_l,) float32
    activation: str  # hidden layers' activation, one of ACTIVATIONS; the output is logistic
    threshold: float = 0.5  # a configuration is valid when its probability is below this
    metadata: dict[str, Any] = field(default_factory=dict)  # training provenance, json-able
    glimpse: Glimpse | None = None  # the picture at each configuration (`lapp/glimpse.py`)

    def __post_init__(self) -> None:
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {self.activation!r}")
        if not 0.0 < self.threshold < 1.0:
            raise ValueError(f"threshold must be in (0, 1), got {self.threshold}")
        widths = self.image_dim + self.text_dim + self.configs.size + self.glimpse_dim
        if len(self.weights) != len(self.biases) or self.weights[0].shape[0] != widths:
            raise ValueError(f"the first layer must take {widths} inputs")
        for w, b, nxt in zip(self.weights, self.biases, (*self.weights[1:], None), strict=True):
            if b.shape != (w.shape[1],) or (nxt is not None and nxt.shape[0] != w.shape[1]):
                raise ValueError("the layers' weight and bias shapes do not chain")
        if self.weights[-1].shape[1] != 1:
            raise ValueError("the last layer must have one output (the collision logit)")

    @property
    def image_dim(self) -> int:
        return self.image.components.shape[0]

    @property
    def text_dim(self) -> int:
        return self.text.components.shape[0]

    @property
    def glimpse_dim(self) -> int:
        return 0 if self.glimpse is None else self.glimpse.size

    def embed_image(self, thumbnail: np.ndarray) -> np.ndarray:
        """uint8 (120, 160, 3) front-camera thumbnail -> (k_i,) float32 image embedding."""
        thumbnail = np.asarray(thumbnail)
        if thumbnail.shape != THUMBNAIL_SHAPE or thumbnail.dtype != np.uint8:
            raise ValueError(
                f"expected a uint8 {THUMBNAIL_SHAPE} thumbnail (impact.lapp.data.thumbnail), "
                f"got {thumbnail.dtype} {thumbnail.shape}"
            )
        return self.image(block_average(thumbnail[None]))[0]

    def collision_probability(
        self,
        image_embedding: np.ndarray,
        text_embedding: np.ndarray,
        configs: np.ndarray,
        thumbnails: np.ndarray | None = None,
    ) -> np.ndarray:
        """P(the robot touches an object the instruction forbids), (N,) float64 in [0, 1].

        image_embedding: (k_i,) from `embed_image`; text_embedding: (384,) from
        `SentenceEncoder.encode`; configs: (N, 4) [x, y, z m, yaw rad], any N (chunked);
        thumbnails: (C, 120, 160, 3) uint8, every camera's thumbnail with the front (the one
        `embed_image` was given) first, or the front's alone for a one-camera glimpse; a
        model with a glimpse needs them."""
        if self.glimpse is not None and thumbnails is None:
            raise ValueError(
                "this model looks at the pictures where each configuration is: pass the "
                "cameras' thumbnails"
            )
        image_embedding = np.asarray(image_embedding, np.float32).reshape(-1)
        text_embedding = np.asarray(text_embedding, np.float32).reshape(-1)
        configs = np.asarray(configs, np.float32)
        if image_embedding.shape != (self.image_dim,):
            raise ValueError(f"image embedding must be ({self.image_dim},), use embed_image")
        if text_embedding.shape != (TEXT_DIM,):
            raise ValueError(f"text embedding must be ({TEXT_DIM},), got {text_embedding.shape}")
        if configs.ndim != 2 or configs.shape[1] != 4:
            raise ValueError(f"configs must be (N, 4) [x, y, z, yaw], got {configs.shape}")
        context = np.concatenate([image_embedding, self.text(text_embedding[None])[0]])
        # the image and text inputs are the same for every row: fold them into the first bias
        k = context.shape[0]
        first_bias = context @ self.weights[0][:k] + self.biases[0]
        out = np.empty(configs.shape[0], dtype=np.float64)
        w_config = self.weights[0][k : k + self.configs.size]
        w_glimpse = self.weights[0][k + self.configs.size :]
        for start in range(0, configs.shape[0], CHUNK):
            rows = configs[start : start + CHUNK]
            h = self.configs(rows) @ w_config + first_bias
            if self.glimpse is not None:
                h += self.glimpse(thumbnails, rows) @ w_glimpse
            out[start : start + CHUNK] = self._rest(h)
        return out

    def forward(self, features: np.ndarray) -> np.ndarray:
        """Head on full input rows (n, k_i + k_t + ConfigFeatures.size) -> (n,) probabilities."""
        x = np.asarray(features, np.float32)
        return self._rest(x @ self.weights[0] + self.biases[0])

    def _rest(self, h: np.ndarray) -> np.ndarray:
        """First layer's pre-activation (n, out_0) -> (n,) output probabilities."""
        for w, b in zip(self.weights[1:], self.biases[1:], strict=True):
            h = _activate(h, self.activation) @ w + b
        logit = h[:, 0].astype(np.float64)
        return 0.5 * (1.0 + np.tanh(0.5 * logit))  # the logistic, without overflow warnings

    def save(self, path: Path) -> Path:
        """Write the `.npz` (plain arrays and a json `metadata` string; no pickle)."""
        arrays = self._arrays()
        with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name in sorted(arrays):
                buffer = io.BytesIO()
                np.lib.format.write_array(buffer, arrays[name], allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                archive.writestr(info, buffer.getvalue())
        return Path(path)

    def _arrays(self) -> dict[str, np.ndarray]:
        header = {
            "format": MODEL_FORMAT,
            "activation": self.activation,
            "threshold": self.threshold,
            "layers": len(self.weights),
            **self.metadata,
        }
        arrays = {
            "metadata": np.array(json.dumps(header, sort_keys=True)),
            "image_mean": self.image.mean,
            "image_components": self.image.components,
            "image_scale": self.image.scale,
            "text_mean": self.text.mean,
            "text_components": self.text.components,
            "text_scale": self.text.scale,
            "config_low": self.configs.low,
            "config_high": self.configs.high,
            "config_frequencies": self.configs.frequencies,
        }
        if self.glimpse is not None:
            arrays["glimpse_projection"] = self.glimpse.projections
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            arrays[f"weight_{i}"], arrays[f"bias_{i}"] = w, b
        return arrays

    @classmethod
    def load(cls, path: Path) -> CollisionModel:
        """Read a file `save` wrote; InputError (one line, with the training command) when it
        is missing, not an npz, or lacks an array."""
        path = Path(path)
        shown = f"LAPP model {literal(str(path), PATH_CHARS)}"
        if not path.is_file():
            raise InputError(f"{shown} does not exist; {TRAIN_HINT}")
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in data.files}
            header = json.loads(str(arrays.pop("metadata")))
            if header.pop("format") != MODEL_FORMAT:
                raise ValueError(f"not model format {MODEL_FORMAT}")
            activation, threshold = header.pop("activation"), float(header.pop("threshold"))
            layers = int(header.pop("layers"))
            return cls(
                image=_projection(arrays, "image"),
                text=_projection(arrays, "text"),
                configs=ConfigFeatures(
                    low=_f32(arrays["config_low"]),
                    high=_f32(arrays["config_high"]),
                    frequencies=_f32(arrays["config_frequencies"]),
                ),
                weights=tuple(_f32(arrays[f"weight_{i}"]) for i in range(layers)),
                biases=tuple(_f32(arrays[f"bias_{i}"]) for i in range(layers)),
                activation=activation,
                threshold=threshold,
                metadata=header,
                glimpse=_glimpse(arrays),
            )
        except (
            OSError,
            EOFError,
            ValueError,
            KeyError,
            TypeError,
            AttributeError,
            IndexError,
            zipfile.BadZipFile,
        ) as exc:
            reason = literal(str(exc) or type(exc).__name__, 80)
            raise InputError(f"{shown} is not a LAPP model ({reason}); {TRAIN_HINT}") from None


def _projection(arrays: dict[str, np.ndarray], prefix: str) -> Projection:
    return Projection(
        mean=_f32(arrays[f"{prefix}_mean"]),
        components=_f32(arrays[f"{prefix}_components"]),
        scale=_f32(arrays[f"{prefix}_scale"]),
    )


def _glimpse(arrays: dict[str, np.ndarray]) -> Glimpse | None:
    projection = arrays.get("glimpse_projection")
    if projection is None:
        return None
    if projection.shape[-2:] != (3, 4) or projection.ndim not in (2, 3):
        raise ValueError("glimpse_projection must be a (C, 3, 4) float array")
    if projection.dtype.kind != "f":
        raise ValueError("glimpse_projection must be a (C, 3, 4) float array")
    return Glimpse(projection.astype(np.float64))


def _f32(a: np.ndarray) -> np.ndarray:
    if a.dtype.kind != "f":
        raise ValueError(f"expected a float array, got {a.dtype}")
    return a.astype(np.float32)


def _activate(h: np.ndarray, activation: str) -> np.ndarray:
    """scikit-learn's hidden activations (sklearn.neural_network._base.ACTIVATIONS)."""
    if activation == "relu":
        return np.maximum(h, 0.0)
    if activation == "tanh":
        return np.tanh(h)
    if activation == "logistic":
        return 0.5 * (1.0 + np.tanh(0.5 * h))
    return h
