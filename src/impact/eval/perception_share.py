"""One observation, fusion and rating per (scene, seed), shared by the methods of a bench run.

Every method of a (scene, seed) builds the same jittered world, so its three camera images
and its fused voxels are the same too (rendering and fusion are deterministic). The first
trial of a (scene, seed) to get there writes them to `RUN/.perception/KEY.npz`; the others
read them instead of rendering and fusing again (about 0.55 s a trial on this machine).
Likewise the object costs a provider gave for that observation (`KEY.costs-P.json`, P a
digest of the provider string): the methods that take provider costs are rated once, as a
VLM's answer cache would have answered them alike. Each method still builds its own cost
maps, with its own object costs.

KEY covers what the images and voxels depend on: the scene file's bytes (its objects,
poses and workspace), the seed (the jitter) and the resolved `sim` and `fusion` configs
(cameras, jitter sizes, settling, voxel size). The folder is emptied when a run starts and
removed when it ends, and each entry is removed as soon as the last trial of its
(scene, seed) has finished, so at most a few entries (about 11 MB each at 640x480) exist at
a time and nothing written by another version or run is ever read. Sharing is an
optimisation only: an entry that cannot be written or read is computed again, and rows are
byte-identical with and without it (`tests/eval/test_perception_share.py`).

Entries are plain `.npz` arrays plus a JSON description, read without pickle.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import io
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from impact.eval.trial_config import TrialConfig
from impact.perception.fusion import LabelledVoxels
from impact.perception.grid import VoxelGrid
from impact.scene.observation import CameraFrame, CameraIntrinsics, Observation

SHARE_DIR = ".perception"  # under the bench's --out folder


def share_key(scene_bytes: bytes, seed: int, config: TrialConfig) -> str:
    """20 hex digits over what a (scene, seed)'s images and voxels depend on."""
    payload = {
        "scene_sha256": hashlib.sha256(scene_bytes).hexdigest(),
        "seed": seed,
        "sim": config.sim.model_dump(mode="json"),
        "fusion": config.fusion.model_dump(mode="json"),
    }
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@functools.lru_cache(maxsize=256)
def _scene_bytes(scene: str) -> bytes:
    """The bytes of a scene file, read once per process (a run plans from fixed files)."""
    from impact.scene.loader import scene_path

    return scene_path(scene).read_bytes()


@dataclass(frozen=True)
class PerceptionShare:
    """The share folder of one bench run (picklable: workers get it with the trial)."""

    folder: Path

    def key_for(self, scene: str, seed: int, config: TrialConfig) -> str:
        """The key of a trial asked for by `scene` (a bundled name or a YAML path)."""
        return share_key(_scene_bytes(scene), seed, config)

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.npz"

    def load(self, key: str) -> tuple[Observation, LabelledVoxels] | None:
        """The shared observation and voxels, or None (not written yet, or unreadable)."""
        try:
            with np.load(self.path(key), allow_pickle=False) as data:
                return _decode(data)
        except (OSError, ValueError, KeyError):
            return None

    def save(self, key: str, observation: Observation, voxels: LabelledVoxels) -> None:
        """Write an entry atomically (a reader sees all of it or none); errors are ignored."""
        buffer = io.BytesIO()
        np.savez(buffer, **_encode(observation, voxels))
        self._write(self.path(key), buffer.getvalue())

    def costs_path(self, key: str, provider: str) -> Path:
        digest = hashlib.sha256(provider.encode()).hexdigest()[:12]
        return self.folder / f"{key}.costs-{digest}.json"

    def load_costs(self, key: str, provider: str) -> tuple[dict[str, int], str, list[str]] | None:
        """(costs by name, provider label, warnings) of an earlier rating, or None."""
        try:
            data = json.loads(self.costs_path(key, provider).read_text(encoding="utf-8"))
            return dict(data["costs"]), str(data["provider"]), list(data["warnings"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def save_costs(
        self, key: str, provider: str, costs: dict[str, int], label: str, warnings: list[str]
    ) -> None:
        """Keep a rating (costs, the provider's label, its warnings) for the other methods."""
        data = {"costs": costs, "provider": label, "warnings": warnings}
        self._write(self.costs_path(key, provider), json.dumps(data).encode())

    def _write(self, path: Path, data: bytes) -> None:
        """Write to a temporary name and rename (readers see all or nothing); a failure
        (a full disk, say) is ignored: the next method computes its own."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            handle, tmp = tempfile.mkstemp(dir=self.folder, prefix=".part-")
            try:
                with os.fdopen(handle, "wb") as f:
                    f.write(data)
                os.replace(tmp, path)
            finally:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)
        except OSError:
            pass

    def remove(self, key: str) -> None:
        """Remove a (scene, seed)'s entry and its ratings."""
        for path in (self.path(key), *self.folder.glob(f"{key}.costs-*.json")):
            with contextlib.suppress(OSError):
                path.unlink()

    def clear(self) -> None:
        """Remove the folder and everything in it (at the start and end of a run)."""
        shutil.rmtree(self.folder, ignore_errors=True)


def _encode(observation: Observation, voxels: LabelledVoxels) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {"labels": voxels.labels}
    frames = []
    for i, f in enumerate(observation.frames):
        arrays[f"rgb{i}"], arrays[f"depth{i}"] = f.rgb, f.depth
        arrays[f"segmentation{i}"], arrays[f"world_from_camera{i}"] = (
            f.segmentation,
            f.world_from_camera,
        )
        k = f.intrinsics
        frames.append(
            {
                "name": f.name,
                "labels": list(f.labels),
                "intrinsics": [k.width, k.height, k.fx, k.fy, k.cx, k.cy],
            }
        )
    g = voxels.grid
    meta = {
        "frames": frames,
        "object_names": list(observation.object_names),
        "grid": {"origin": list(g.origin), "cell_m": g.cell_m, "shape": list(g.shape)},
        "names": list(voxels.names),
        "point_counts": voxels.point_counts,
        "missing": list(voxels.missing),
        "warnings": list(voxels.warnings),
    }
    arrays["meta"] = np.array(json.dumps(meta))
    return arrays


def _decode(data) -> tuple[Observation, LabelledVoxels]:
    meta = json.loads(str(data["meta"]))
    frames = []
    for i, f in enumerate(meta["frames"]):
        w, h, fx, fy, cx, cy = f["intrinsics"]
        frames.append(
            CameraFrame(
                name=f["name"],
                rgb=data[f"rgb{i}"],
                depth=data[f"depth{i}"],
                segmentation=data[f"segmentation{i}"],
                labels=tuple(f["labels"]),
                intrinsics=CameraIntrinsics(w, h, fx, fy, cx, cy),
                world_from_camera=data[f"world_from_camera{i}"],
            )
        )
    g = meta["grid"]
    voxels = LabelledVoxels(
        grid=VoxelGrid(tuple(g["origin"]), g["cell_m"], tuple(g["shape"])),
        labels=data["labels"],
        names=tuple(meta["names"]),
        point_counts=meta["point_counts"],
        missing=tuple(meta["missing"]),
        warnings=tuple(meta["warnings"]),
    )
    return Observation(tuple(frames), tuple(meta["object_names"])), voxels
