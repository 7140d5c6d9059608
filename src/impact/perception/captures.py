"""Reading a capture folder (real or simulated RGB-D on disk) into an `Observation`.

The format is in docs/captures.md: `cameras.json` (intrinsics, depth scale, the 4x4
base-from-camera transform in OpenCV axes, which camera the VLM sees), one folder per camera
with `color.png`, `depth.png` (uint16, depth-scale units) or `depth.npy` (float metres) and
`masks.png` (uint16 instance ids, 0 = none), and `objects.json` (instance id -> name and
label, the target, optional costs, unsafe objects, start pose and workspace).
Every problem is an `InputError` naming the file (paper Sec. VI: the real-world pipeline).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from impact.errors import InputError
from impact.scene.observation import BACKGROUND, CameraFrame, CameraIntrinsics, Observation
from impact.scene.spec import (
    DEFAULT_START,
    NAME_PATTERN,
    TEXT_LIMIT,
    Degrees,
    Line,
    Metres,
    Workspace,
)

CAMERAS_FILE, OBJECTS_FILE = "cameras.json", "objects.json"
COLOR_FILE, DEPTH_PNG, DEPTH_NPY, MASKS_FILE = "color.png", "depth.png", "depth.npy", "masks.png"
TABLE_LABEL = "table"  # unmasked pixels on the table top (z ~ 0) get this label
TABLE_BAND_M = 0.01  # |z| under this, for an unmasked pixel, is the table top
RIGID_TOLERANCE = 1e-3  # R^T R = I and det R = +1 within this
MAX_JSON_BYTES = 1_000_000
Name = Annotated[str, Field(pattern=NAME_PATTERN, max_length=100)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class CameraEntry(_Strict):
    """One camera of `cameras.json`: pixels, metres per depth unit, and its pose."""

    name: Name
    width: int = Field(ge=1, le=10_000)  # pixels
    height: int = Field(ge=1, le=10_000)  # pixels
    fx: float = Field(gt=0)  # focal length, pixels
    fy: float = Field(gt=0)
    cx: float  # principal point, pixels (pixel centres at u + 0.5)
    cy: float
    depth_scale: float  # metres per depth.png unit (RealSense: 0.001)
    base_from_camera: tuple[tuple[float, float, float, float], ...]  # 4x4, metres

    @field_validator("depth_scale")
    @classmethod
    def _positive(cls, v: float) -> float:
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"must be a finite number > 0 (metres per unit), got {v:g}")
        return v

    @field_validator("base_from_camera")
    @classmethod
    def _rigid(cls, v: tuple) -> tuple:
        T = np.asarray(v, dtype=float)
        if T.shape != (4, 4):
            raise ValueError(f"must be 4x4, got {len(v)} rows")
        problem = rigid_problem(T)
        if problem:
            raise ValueError(problem)
        return v

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return CameraIntrinsics(self.width, self.height, self.fx, self.fy, self.cx, self.cy)


class CamerasFile(_Strict):
    """`cameras.json`."""

    vlm_camera: Name
    cameras: tuple[CameraEntry, ...] = Field(min_length=1, max_length=16)


class ObjectEntry(_Strict):
    """One instance of `objects.json`: its id in masks.png, its name and what the VLM reads."""

    id: int = Field(ge=1, le=65535)
    name: Name
    label: Line = Field(min_length=1, max_length=TEXT_LIMIT)


class SimulatedSource(_Strict):
    """Where `impact capture` took the folder from (so `--execute` can replay it)."""

    scene: str = Field(max_length=1000)
    seed: int = Field(ge=0)


class ObjectsFile(_Strict):
    """`objects.json`."""

    objects: tuple[ObjectEntry, ...] = Field(min_length=1, max_length=40)
    target: Name | None = None
    costs: dict[Name, Annotated[int, Field(ge=-1, le=10)]] | None = None
    unsafe: tuple[Name, ...] = ()
    start: tuple[Metres, Metres, Degrees] = DEFAULT_START  # tool x [m], y [m], yaw [deg]
    workspace: Workspace = Field(default_factory=Workspace)
    source: SimulatedSource | None = None


def rigid_problem(T: np.ndarray) -> str:
    """Why a 4x4 is not a rigid transform ('' when it is)."""
    if not np.all(np.isfinite(T)):
        return "is not rigid: it holds NaN or infinity"
    if not np.allclose(T[3], [0, 0, 0, 1], atol=1e-9):
        return f"is not rigid: the last row is {T[3].tolist()}, not [0, 0, 0, 1]"
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=RIGID_TOLERANCE):
        return "is not rigid: its rotation part is not orthonormal (R^T R != I)"
    if abs(np.linalg.det(R) - 1.0) > RIGID_TOLERANCE:
        return f"is not rigid: det R = {np.linalg.det(R):.3f}, not +1 (a reflection?)"
    return ""


@dataclass(frozen=True)
class CaptureObject:
    """An object of the capture: its mask id, name and the label the VLM is told."""

    id: int
    name: str
    label: str


@dataclass(frozen=True)
class Capture:
    """A validated capture folder.

    observation: the VLM camera first; every frame's labels are the object names, then
    "table". hole_share: per camera, the fraction of pixels without depth (0 or NaN).
    """

    folder: Path
    observation: Observation
    objects: tuple[CaptureObject, ...]
    target: str
    costs: dict[str, int] | None
    unsafe: tuple[str, ...]
    start: tuple[float, float, float]  # tool x [m], y [m], yaw [deg]
    workspace: Workspace
    source: SimulatedSource | None
    hole_share: dict[str, float]

    @property
    def labels(self) -> dict[str, str]:
        return {o.name: o.label for o in self.objects}

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(
            f"camera '{n}': {share:.1%} of the pixels have no depth; they are skipped"
            for n, share in self.hole_share.items()
            if share > 0
        )


def _problem(path: Path, what: str) -> InputError:
    return InputError(f"{path}: {what}")


def _read_json(path: Path, model: type[BaseModel]) -> BaseModel:
    try:
        if path.stat().st_size > MAX_JSON_BYTES:
            raise _problem(path, f"larger than {MAX_JSON_BYTES} bytes")
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise _problem(path, "missing") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise _problem(path, f"cannot read: {exc}") from None
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "top level"
        message = err["msg"].removeprefix("Value error, ")
        raise _problem(path, f"{where}: {message}") from None


def _read_png(path: Path, modes: tuple[str, ...]) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            im.load()
            if im.mode not in modes:
                raise _problem(path, f"PNG mode {im.mode}, expected one of {', '.join(modes)}")
            return np.asarray(im)
    except FileNotFoundError:
        raise _problem(path, "missing") from None
    except (OSError, UnidentifiedImageError, ValueError, SyntaxError) as exc:
        if isinstance(exc, InputError):
            raise
        raise _problem(path, f"cannot read the image: {exc}") from None


def _read_depth(folder: Path, cam: CameraEntry) -> tuple[np.ndarray, Path]:
    """(H, W) float32 metres, NaN where there is no depth."""
    npy, png = folder / DEPTH_NPY, folder / DEPTH_PNG
    if npy.exists():
        try:
            raw = np.load(npy, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise _problem(npy, f"cannot read: {exc}") from None
        if raw.ndim != 2 or not np.issubdtype(raw.dtype, np.floating):
            raise _problem(npy, f"expected a 2-D float array in metres, got {raw.dtype}{raw.shape}")
        depth = raw.astype(np.float32)
        depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
        return depth, npy
    raw = _read_png(png, ("I;16", "I;16B", "I", "L"))
    depth = raw.astype(np.float32) * np.float32(cam.depth_scale)
    depth[raw == 0] = np.nan
    return depth, png


def _check_size(path: Path, image: np.ndarray, cam: CameraEntry) -> None:
    if image.shape[:2] != (cam.height, cam.width):
        h, w = image.shape[:2]
        raise _problem(
            path,
            f"is {w}x{h} pixels, but {CAMERAS_FILE} gives camera '{cam.name}' "
            f"{cam.width}x{cam.height}",
        )


def _frame(folder: Path, cam: CameraEntry, ids: dict[int, int], names: tuple[str, ...]):
    """(CameraFrame, hole share, ids seen) for one camera folder."""
    sub = folder / cam.name
    colour_path = sub / COLOR_FILE
    rgb = _read_png(colour_path, ("RGB", "RGBA"))[..., :3]
    _check_size(colour_path, rgb, cam)
    depth, depth_path = _read_depth(sub, cam)
    _check_size(depth_path, depth, cam)
    masks_path = sub / MASKS_FILE
    masks = _read_png(masks_path, ("I;16", "I;16B", "I", "L")).astype(np.int64)
    _check_size(masks_path, masks, cam)
    seen = {int(v) for v in np.unique(masks)} - {0}
    unknown = sorted(seen - set(ids))
    if unknown:
        raise _problem(
            masks_path,
            f"instance id {unknown[0]} is not in {OBJECTS_FILE} (it lists {sorted(ids)})",
        )
    T = np.asarray(cam.base_from_camera, dtype=float)
    lookup = np.full(max([*ids, int(masks.max())]) + 1, BACKGROUND, dtype=np.int32)
    for i, k in ids.items():
        lookup[i] = k
    seg = lookup[masks]
    # The robot base frame puts the table top at z = 0: unmasked depth there is the table.
    z = (camera_rays_for(cam) * depth[..., None]) @ T[2, :3] + T[2, 3]
    seg[(masks == 0) & (np.abs(z) < TABLE_BAND_M)] = len(names)
    holes = float(np.mean(~np.isfinite(depth)))
    frame = CameraFrame(
        name=cam.name,
        rgb=np.ascontiguousarray(rgb, dtype=np.uint8),
        depth=depth,
        segmentation=seg,
        labels=(*names, TABLE_LABEL),
        intrinsics=cam.intrinsics,
        world_from_camera=T,
    )
    return frame, holes, seen


def camera_rays_for(cam: CameraEntry) -> np.ndarray:
    """(H, W, 3) pixel-centre rays (z = 1) of a camera entry, as `backproject.camera_rays`."""
    u = (np.arange(cam.width) + 0.5 - cam.cx) / cam.fx
    v = (np.arange(cam.height) + 0.5 - cam.cy) / cam.fy
    uu, vv = np.meshgrid(u, v)
    return np.stack([uu, vv, np.ones_like(uu)], axis=-1)


def read_capture(folder: str | Path) -> Capture:
    """Read and validate a capture folder; raises InputError naming the file at fault."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: not a capture folder (no such directory)")
    cameras_path, objects_path = folder / CAMERAS_FILE, folder / OBJECTS_FILE
    cameras: CamerasFile = _read_json(cameras_path, CamerasFile)  # type: ignore[assignment]
    spec: ObjectsFile = _read_json(objects_path, ObjectsFile)  # type: ignore[assignment]
    cam_names = [c.name for c in cameras.cameras]
    if len(set(cam_names)) != len(cam_names):
        raise _problem(cameras_path, "two cameras share a name")
    if cameras.vlm_camera not in cam_names:
        raise _problem(cameras_path, f"vlm_camera '{cameras.vlm_camera}' is not a camera")
    names = tuple(o.name for o in spec.objects)
    for what, values in (("id", [o.id for o in spec.objects]), ("name", list(names))):
        if len(set(values)) != len(values):
            raise _problem(objects_path, f"two objects share an {what}")
    if spec.target is None:
        raise _problem(objects_path, 'no target: give "target": the name of an object')
    for role, name in [("target", spec.target), *(("unsafe", n) for n in spec.unsafe)]:
        if name not in names:
            raise _problem(objects_path, f"{role} '{name}' is not one of the objects")
    if spec.costs is not None:
        extra = sorted(set(spec.costs) - set(names))
        if extra:
            raise _problem(objects_path, f"costs name '{extra[0]}', which is not an object")
    ids = {o.id: k for k, o in enumerate(spec.objects)}
    ordered = sorted(cameras.cameras, key=lambda c: c.name != cameras.vlm_camera)
    frames, holes, seen = [], {}, set()
    for cam in ordered:
        frame, share, ids_seen = _frame(folder, cam, ids, names)
        frames.append(frame)
        holes[cam.name] = share
        seen |= ids_seen
    unseen = [o for o in spec.objects if o.id not in seen]
    if unseen:
        o = unseen[0]
        what = "the target" if o.name == spec.target else "object"
        raise _problem(objects_path, f"{what} '{o.name}' (id {o.id}) is in no camera's masks.png")
    return Capture(
        folder=folder,
        observation=Observation(frames=tuple(frames), object_names=names),
        objects=tuple(CaptureObject(o.id, o.name, o.label) for o in spec.objects),
        target=spec.target,
        costs=dict(spec.costs) if spec.costs is not None else None,
        unsafe=spec.unsafe,
        start=spec.start,
        workspace=spec.workspace,
        source=spec.source,
        hole_share=holes,
    )
