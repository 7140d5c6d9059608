"""Writing an observation as a capture folder (docs/captures.md), with optional sensor noise.

`write_capture` takes any `Observation` and needs no simulator; `capture_scene` renders a
bundled or file scene in PyBullet first (imported only there), so `impact capture` makes
the same files a RealSense and an instance segmenter would.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image
from pydantic import BaseModel, ConfigDict, Field

from impact.errors import InputError
from impact.perception.captures import (
    CAMERAS_FILE,
    COLOR_FILE,
    DEPTH_NPY,
    DEPTH_PNG,
    MASKS_FILE,
    OBJECTS_FILE,
    Capture,
    read_capture,
)
from impact.scene.observation import CameraFrame, Observation
from impact.scene.spec import DEFAULT_START, Workspace

UINT16_MAX = 65535


class CaptureNoise(BaseModel):
    """Sensor imperfections added to the depth before it is written (seeded per capture)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    depth_noise_mm: float = Field(default=0.0, ge=0, le=100)  # σ of Gaussian depth noise, mm
    holes: float = Field(default=0.0, ge=0, lt=1)  # share of valid depth pixels set to 0


@dataclass(frozen=True)
class CaptureObjects:
    """What `objects.json` says: objects in order (name -> label), target and the rest."""

    labels: Mapping[str, str]
    target: str
    costs: Mapping[str, int] | None = None
    unsafe: tuple[str, ...] = ()
    start: tuple[float, float, float] = DEFAULT_START  # tool x [m], y [m], yaw [deg]
    workspace: Workspace = field(default_factory=Workspace)
    source: tuple[str, int] | None = None  # (scene, seed) when the simulator made it


def noisy_depth(depth: np.ndarray, noise: CaptureNoise, rng: np.random.Generator) -> np.ndarray:
    """(H, W) metres with Gaussian noise on valid pixels and a random share of them NaN."""
    out = depth.astype(np.float64).copy()
    valid = np.isfinite(out) & (out > 0)
    if noise.depth_noise_mm > 0:
        out[valid] += rng.normal(0.0, noise.depth_noise_mm / 1000.0, int(valid.sum()))
    if noise.holes > 0:
        idx = np.flatnonzero(valid)
        drop = rng.choice(idx, size=round(noise.holes * len(idx)), replace=False)
        out.flat[drop] = np.nan
    out[out <= 0] = np.nan
    return out.astype(np.float32)


def _camera_entry(frame: CameraFrame, depth_scale: float) -> dict:
    K = frame.intrinsics
    return {
        "name": frame.name,
        "width": K.width,
        "height": K.height,
        "fx": K.fx,
        "fy": K.fy,
        "cx": K.cx,
        "cy": K.cy,
        "depth_scale": depth_scale,
        "base_from_camera": np.asarray(frame.world_from_camera, dtype=float).tolist(),
    }


def _masks(frame: CameraFrame, ids: Mapping[str, int]) -> np.ndarray:
    lookup = np.zeros(len(frame.labels) + 1, dtype=np.uint16)  # last: BACKGROUND
    for k, label in enumerate(frame.labels):
        lookup[k] = ids.get(label, 0)
    return lookup[np.where(frame.segmentation < 0, len(frame.labels), frame.segmentation)]


def write_capture(
    observation: Observation,
    objects: CaptureObjects,
    out: Path,
    rng: np.random.Generator,
    noise: CaptureNoise | None = None,
    depth_scale: float = 0.0001,
    depth_as_npy: bool = False,
) -> Capture:
    """Write the folder (frames[0] is the VLM camera) and read it back, validated.

    depth_scale: metres per depth.png unit (0.1 mm keeps the quantisation far below a voxel
    and still reaches 6.5 m). Labels other than the objects (table, robot) get mask 0.
    """
    noise = noise or CaptureNoise()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ids = {name: k + 1 for k, name in enumerate(objects.labels)}
    cameras = []
    for frame in observation.frames:
        sub = out / frame.name
        sub.mkdir(exist_ok=True)
        Image.fromarray(np.ascontiguousarray(frame.rgb[..., :3])).save(sub / COLOR_FILE)
        Image.fromarray(_masks(frame, ids)).save(sub / MASKS_FILE)
        depth = noisy_depth(frame.depth, noise, rng)
        for stale in (sub / DEPTH_NPY, sub / DEPTH_PNG):
            stale.unlink(missing_ok=True)
        if depth_as_npy:
            np.save(sub / DEPTH_NPY, depth)
        else:
            units = np.round(np.nan_to_num(depth, nan=0.0) / depth_scale)
            if units.max(initial=0) > UINT16_MAX:
                raise InputError(
                    f"{sub / DEPTH_PNG}: depth beyond {UINT16_MAX * depth_scale:.2f} m does not "
                    f"fit uint16 at depth_scale {depth_scale:g}"
                )
            Image.fromarray(units.astype(np.uint16)).save(sub / DEPTH_PNG)
        cameras.append(_camera_entry(frame, depth_scale))
    cams = {"vlm_camera": observation.frames[0].name, "cameras": cameras}
    (out / CAMERAS_FILE).write_text(json.dumps(cams, indent=2) + "\n")
    spec: dict = {
        "objects": [{"id": ids[n], "name": n, "label": lbl} for n, lbl in objects.labels.items()],
        "target": objects.target,
    }
    if objects.costs is not None:
        spec["costs"] = dict(objects.costs)
    spec |= {
        "unsafe": list(objects.unsafe),
        "start": list(objects.start),
        "workspace": {"x": list(objects.workspace.x), "y": list(objects.workspace.y)},
    }
    if objects.source is not None:
        spec["source"] = {"scene": objects.source[0], "seed": objects.source[1]}
    (out / OBJECTS_FILE).write_text(json.dumps(spec, indent=2) + "\n")
    return read_capture(out)


def capture_scene(
    scene: str | Path,
    seed: int,
    out: Path,
    noise: CaptureNoise | None = None,
    cameras: Sequence | None = None,
    with_costs: bool = True,
) -> Capture:
    """Render a scene (PyBullet, the seed's jitter) and write it as a capture folder.

    cameras: `sim.config.CameraConfig`s to render instead of the default three. with_costs:
    write the scene file's reference costs as objects.json "costs" (for `--costs objects`).
    """
    from impact.scene.loader import load_scene
    from impact.semantics.rating import scene_labels
    from impact.sim.config import SimConfig
    from impact.sim.world import World

    spec = load_scene(scene)
    config = SimConfig() if cameras is None else SimConfig(cameras=tuple(cameras))
    with World.create(spec, seed=seed, config=config) as world:
        observation = world.observe()
    labels = scene_labels(spec)
    objects = CaptureObjects(
        labels={n: labels[n] for n in spec.names},
        target=spec.target,
        costs={o.name: o.reference_cost for o in spec.objects} if with_costs else None,
        unsafe=tuple(spec.unsafe),
        start=tuple(spec.start),
        workspace=spec.workspace,
        source=(str(scene), seed),
    )
    # Noise has its own stream, so the same seed gives the same scene with or without it.
    rng = np.random.default_rng([seed, 3])
    return write_capture(observation, objects, out, rng, noise)
