"""The asset library: catalogue of tabletop objects and their built URDF models.

Each asset is a procedural mesh (trimesh) or a pybullet_data model, sized like the real object
(YCB dimensions and masses where YCB has the object), with convex collision parts, real mass
and geometric inertia. Object frame: origin at the centre of the footprint's bounding box in
x-y, z = 0 at the bottom, +z up. Lengths in metres, masses in kg.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np
import trimesh

from impact.robot.urdf import shipped_data_file  # reads the data package, loads no physics
from impact.scene import asset_cache
from impact.scene.meshes import (
    HULL_TOLERANCE_M,
    MAX_PART_VERTICES,
    PROCEDURAL,
    Geometry,
    convex_part,
    fit_to_size,
    footprint,
    mass_properties,
    read_obj_objects,
    revolved_shell,
    simplified_part,
)

GEOMETRY_VERSION = 2  # bump when any recipe or file format changes: every cache entry rebuilds
# 2: collision parts simplified (`simplified_part`); its settings are in the cache key too


class AssetKind(StrEnum):
    """How an object reacts to contact: the offline cost provider's first cue."""

    RIGID = "rigid"
    FRAGILE = "fragile"
    SOFT = "soft"
    ROLLING = "rolling"


class UnknownAssetError(KeyError):
    """An asset key that is not in the catalogue; the message lists close matches."""

    def __init__(self, key: str) -> None:
        close = difflib.get_close_matches(key, asset_keys(), n=3, cutoff=0.5)
        hint = f"did you mean {', '.join(close)}?" if close else f"known: {', '.join(asset_keys())}"
        super().__init__(f"unknown asset {key!r}; {hint}")
        self.key = key

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class AssetSpec:
    """Catalogue entry of one asset at scale 1: real size (m), mass (kg), contact coefficients."""

    key: str
    label: str  # default label told to the VLM
    kind: AssetKind
    size_m: tuple[float, float, float]  # bounding-box extents x, y, z, metres
    mass_kg: float
    lateral_friction: float
    rolling_friction: float  # metres (Bullet's rolling-resistance arm)
    spinning_friction: float  # metres
    restitution: float
    rgba: tuple[float, float, float, float]
    description: str  # one line: what geometry it is built from, and the real values used


@dataclass(frozen=True)
class AssetModel:
    """The built files of one asset at one scale, and its scaled geometry summary."""

    key: str
    scale: float
    urdf: Path  # one link, real inertial, one visual mesh, one collision element per convex part
    footprint_xy: np.ndarray = field(compare=False)  # (K, 2) CCW hull on the table, object frame, m
    height_m: float  # top of the geometry above its bottom, m
    com_local: tuple[float, float, float]  # centre of mass in the object (link) frame, m
    mass_kg: float  # mass * scale**3


_CONTACT = {  # (lateral, rolling, spinning, restitution) defaults by kind
    AssetKind.RIGID: (0.5, 0.001, 0.001, 0.1),
    AssetKind.FRAGILE: (0.4, 0.001, 0.001, 0.05),
    AssetKind.SOFT: (1.0, 0.002, 0.002, 0.0),
    AssetKind.ROLLING: (0.6, 0.0003, 0.0003, 0.6),
}


def _spec(key, label, kind, size, mass, rgba, description, **contact) -> AssetSpec:
    lateral, rolling, spinning, restitution = _CONTACT[kind]
    return AssetSpec(
        key, label, kind, size, mass,
        contact.get("lateral", lateral), contact.get("rolling", rolling),
        contact.get("spinning", spinning), contact.get("restitution", restitution),
        rgba, description,
    )  # fmt: skip


_R, _F, _S, _B = AssetKind.RIGID, AssetKind.FRAGILE, AssetKind.SOFT, AssetKind.ROLLING
_CATALOGUE: dict[str, AssetSpec] = {s.key: s for s in (
    _spec("wine_glass", "wine glass", _F, (0.080, 0.080, 0.210), 0.15, (0.80, 0.90, 0.95, 0.45),
          "revolved foot disc + stem + tulip bowl (4 convex slabs); 0.15 kg split 30/15/55 %, "
          "COM 9.6 cm up"),
    _spec("glass_bottle", "glass bottle", _F, (0.076, 0.076, 0.300), 0.50, (0.15, 0.45, 0.20, 0.8),
          "revolved empty 750 ml wine bottle, body/shoulder/neck/lip slabs; 0.50 kg of glass"),
    _spec("vase", "ceramic vase", _F, (0.120, 0.120, 0.240), 0.80, (0.35, 0.50, 0.75, 1.0),
          "revolved bulb, neck and flared lip, split into convex slabs; ceramic, 0.80 kg"),
    _spec("bowl", "ceramic bowl", _F, (0.159, 0.159, 0.053), 0.30, (0.92, 0.90, 0.85, 1.0),
          "YCB 024 size; revolved open shell: base disc + 3 bands of 16 wall wedges; "
          "ceramic 0.30 kg"),
    _spec("bowl_stack", "stack of bowls", _F, (0.159, 0.159, 0.077), 0.90,
          (0.92, 0.90, 0.85, 1.0),
          "three nested YCB-size bowls 12 mm apart as one body: thick base + 48 wall wedges; "
          "3 x 0.30 kg"),
    _spec("plate", "ceramic plate", _F, (0.258, 0.258, 0.024), 0.45, (0.95, 0.95, 0.93, 1.0),
          "YCB 029 size; revolved flat base disc + 2 bands of 16 rim wedges; ceramic 0.45 kg"),
    _spec("mug", "coffee mug", _F, (0.082, 0.122, 0.100), 0.30, (0.85, 0.25, 0.20, 1.0),
          "pybullet_data objects/mug.obj visual; open shell (base + 16 wall wedges) + its 5 "
          "handle hulls; ceramic 0.30 kg"),
    _spec("paper_cup", "paper cup", _R, (0.081, 0.081, 0.095), 0.012, (0.95, 0.93, 0.88, 1.0),
          "revolved tapered cup: one convex frustum, open-topped visual; 12 g empty"),
    _spec("sugar_box", "sugar box", _R, (0.038, 0.089, 0.175), 0.514, (0.95, 0.85, 0.30, 1.0),
          "YCB 004 box 38 x 89 x 175 mm, 0.514 kg"),
    _spec("cereal_box", "cereal box", _R, (0.070, 0.190, 0.280), 0.40, (0.85, 0.35, 0.20, 1.0),
          "box 70 x 190 x 280 mm (12 oz cereal box), 0.40 kg"),
    _spec("pudding_box", "pudding box", _R, (0.110, 0.089, 0.035), 0.187, (0.55, 0.35, 0.20, 1.0),
          "YCB 008 box 110 x 89 x 35 mm lying flat, 0.187 kg"),
    _spec("soup_can", "soup can", _R, (0.066, 0.066, 0.101), 0.349, (0.80, 0.15, 0.15, 1.0),
          "YCB 005 revolved can with rolled rims, 66 x 101 mm, 0.349 kg"),
    _spec("matcha_can", "matcha tin", _R, (0.072, 0.072, 0.085), 0.15, (0.35, 0.55, 0.30, 1.0),
          "revolved tea tin with a wider lid (2 convex slabs), 72 x 85 mm, 0.15 kg"),
    _spec("spice_jar", "spice jar", _F, (0.045, 0.045, 0.105), 0.13, (0.60, 0.35, 0.15, 0.9),
          "revolved glass jar + screw cap (2 convex slabs), 45 x 105 mm, 0.13 kg"),
    _spec("glue_bottle", "glue bottle", _R, (0.042, 0.042, 0.145), 0.14, (0.95, 0.95, 0.90, 1.0),
          "revolved 4 oz glue bottle + cap + nozzle, 42 x 145 mm, 0.14 kg"),
    _spec("mustard_bottle", "mustard bottle", _R, (0.085, 0.050, 0.175), 0.603,
          (0.95, 0.80, 0.10, 1.0),
          "YCB 006 size and mass: lofted oval body + revolved cap and nozzle, 0.603 kg"),
    _spec("ranch_bottle", "ranch dressing bottle", _R, (0.065, 0.065, 0.200), 0.50,
          (0.95, 0.95, 0.90, 1.0), "revolved 16 oz dressing bottle + cap, 65 x 200 mm, 0.50 kg"),
    _spec("soda_bottle", "soda bottle", _R, (0.065, 0.065, 0.205), 0.53, (0.30, 0.60, 0.30, 0.7),
          "revolved full 500 ml PET bottle + cap, 65 x 205 mm, 0.53 kg"),
    _spec("spray_bottle", "spray bottle", _R, (0.0875, 0.075, 0.225), 0.45,
          (0.30, 0.70, 0.90, 0.9),
          "revolved half-full 500 ml body + trigger head box + trigger box, 0.45 kg"),
    _spec("pitcher", "water pitcher", _F, (0.170, 0.130, 0.220), 0.40, (0.70, 0.85, 0.95, 0.6),
          "revolved open shell (base + 48 wall wedges) + 3-box handle; empty, 0.40 kg"),
    _spec("power_drill", "power drill", _R, (0.200, 0.075, 0.217), 0.895, (0.15, 0.15, 0.15, 1.0),
          "YCB 035 mass 0.895 kg: battery box (2x density) + lofted grip + barrel + chuck"),
    _spec("wood_blocks", "wooden blocks", _R, (0.100, 0.060, 0.100), 0.244,
          (0.80, 0.60, 0.35, 1.0),
          "three 50 mm cubes, two side by side and one offset on top, one body; 650 kg/m3"),
    _spec("toy_bear", "teddy bear", _S, (0.168, 0.155, 0.180), 0.12, (0.75, 0.50, 0.30, 1.0),
          "pybullet_data teddy2_VHACD_CHs.obj, its 15 convex hulls, scaled to 18 cm; 0.12 kg"),
    _spec("plush_toy", "plush toy", _S, (0.090, 0.080, 0.157), 0.08, (0.90, 0.55, 0.70, 1.0),
          "sitting plush: flat-bottomed body ellipsoid + head sphere + 2 ear spheres; 0.08 kg"),
    _spec("foam_block", "foam block", _S, (0.100, 0.100, 0.050), 0.015, (0.95, 0.80, 0.30, 1.0),
          "box 100 x 100 x 50 mm of 30 kg/m3 foam, 15 g"),
    _spec("sponge", "kitchen sponge", _S, (0.072, 0.114, 0.014), 0.0062, (0.35, 0.75, 0.35, 1.0),
          "YCB 026 box 72 x 114 x 14 mm, 6.2 g"),
    _spec("chips_bag", "bag of chips", _S, (0.150, 0.220, 0.050), 0.05, (0.90, 0.20, 0.20, 1.0),
          "lying pillow bag: convex loft of rounded rectangles, 150 x 220 x 50 mm, 50 g"),
    _spec("book_stack", "stack of books", _R, (0.242, 0.176, 0.090), 2.2, (0.30, 0.35, 0.55, 1.0),
          "three books 240/225/200 mm long, small offsets and yaws, one body; ~700 kg/m3"),
    _spec("pickleball", "pickleball", _B, (0.074, 0.074, 0.0735), 0.026, (0.95, 0.85, 0.10, 1.0),
          "revolved 74 mm sphere with a 6 mm flat on its bottom, 26 g", restitution=0.5),
    _spec("volleyball", "volleyball", _B, (0.210, 0.210, 0.2095), 0.27, (0.95, 0.95, 0.85, 1.0),
          "revolved 210 mm sphere with a 10 mm flat on its bottom, 0.27 kg", restitution=0.7),
    _spec("cardboard_box", "cardboard box", _R, (0.250, 0.180, 0.120), 0.20,
          (0.70, 0.55, 0.35, 1.0), "closed empty shipping box 250 x 180 x 120 mm, 0.20 kg"),
)}  # fmt: skip


def _mug() -> Geometry:
    """pybullet_data's mug: its visual, an open-topped shell and its five handle hulls."""
    visual = read_obj_objects(shipped_data_file("objects/mug.obj"))
    shell = revolved_shell(
        [(0.0395, 0.0), (0.041, 0.0015), (0.041, 0.100)], [(0.0326, 0.0086), (0.0326, 0.100)]
    )
    # The first object of mug_col.obj is the body's solid hull, which would close the top.
    handle = read_obj_objects(shipped_data_file("objects/mug_col.obj"))[1:]
    parts = shell.collision + tuple(convex_part(m.vertices) for m in handle)
    return Geometry(tuple(visual), parts, (1.0,) * len(parts))


def _toy_bear() -> Geometry:
    """pybullet_data's teddy: its 15 V-HACD hulls, turned z-up into its sitting pose."""
    hulls = read_obj_objects(shipped_data_file("teddy2_VHACD_CHs.obj"))
    # Y-up to z-up, then the bear's own resting lean (33 deg back, 2.3 deg sideways, found by
    # letting it settle in PyBullet), so that it stands still in its upright object frame.
    sitting = trimesh.transformations.euler_matrix(np.radians(90.0 + 33.0), np.radians(-2.3), 0.0)
    parts = tuple(convex_part(m.vertices).apply_transform(sitting) for m in hulls)
    return Geometry(parts, parts, (1.0,) * len(parts))


_RECIPES = {**PROCEDURAL, "mug": _mug, "toy_bear": _toy_bear}


def asset_keys() -> tuple[str, ...]:
    """Every asset key in the catalogue, sorted."""
    return tuple(sorted(_CATALOGUE))


def get_asset(key: str) -> AssetSpec:
    """The catalogue entry for `key`; raises UnknownAssetError naming close matches."""
    try:
        return _CATALOGUE[key]
    except KeyError:
        raise UnknownAssetError(key) from None


def default_cache_dir() -> Path:
    """$IMPACT_CACHE_DIR/assets if set, else ~/.cache/impact/assets."""
    from impact.outputs import cache_folder

    return cache_folder("assets")


def asset_geometry(key: str, scale: float = 1.0) -> Geometry:
    """The asset's full geometry at `scale`, in its object frame (metres), before the collision
    parts are simplified for the simulator: what mass, footprint and height come from."""
    spec = get_asset(key)
    return fit_to_size(_RECIPES[key](), np.asarray(spec.size_m) * scale)


def _asset_files(spec: AssetSpec, scale: float) -> dict[str, bytes]:
    """All files of one asset entry (URDF, OBJ meshes, model.json) as deterministic bytes."""
    geometry = asset_geometry(spec.key, scale)
    mass = spec.mass_kg * scale**3
    props = mass_properties(geometry, mass)
    # The simulator gets simplified parts; mass, footprint and height keep the full geometry.
    parts = [simplified_part(p) for p in geometry.collision]
    collisions = [f"collision_{i:02d}.obj" for i in range(len(parts))]
    files = {
        name: asset_cache.obj_text(part).encode()
        for name, part in zip(collisions, parts, strict=True)
    }
    visual = trimesh.util.concatenate(list(geometry.visual))
    files["visual.obj"] = asset_cache.obj_text(visual, normals=True).encode()
    contact = {
        "lateral_friction": spec.lateral_friction,
        "rolling_friction": spec.rolling_friction,
        "spinning_friction": spec.spinning_friction,
        "restitution": spec.restitution,
    }
    urdf = asset_cache.urdf_text(
        spec.key, contact, mass, props.com, props.inertia, spec.rgba, "visual.obj", collisions
    )
    files[f"{spec.key}.urdf"] = urdf.encode()
    model = {
        "key": spec.key,
        "scale": scale,
        "urdf": f"{spec.key}.urdf",
        "footprint_xy": np.round(footprint(geometry), 9).tolist(),
        "height_m": round(float(geometry.collision_bounds()[1, 2]), 9),
        "com_local": np.round(props.com, 9).tolist(),
        "mass_kg": mass,
    }
    files["model.json"] = (json.dumps(model, indent=1, sort_keys=True) + "\n").encode()
    return files


def _read_model(entry: Path) -> AssetModel:
    model = json.loads((entry / "model.json").read_text())
    fp = np.asarray(model["footprint_xy"], dtype=float)
    fp.setflags(write=False)  # memoised and shared between callers
    return AssetModel(
        key=model["key"],
        scale=float(model["scale"]),
        urdf=entry / model["urdf"],
        footprint_xy=fp,
        height_m=float(model["height_m"]),
        com_local=tuple(float(c) for c in model["com_local"]),
        mass_kg=float(model["mass_kg"]),
    )


_MEMO: dict[tuple[str, float, Path], tuple[AssetModel, tuple]] = {}  # in-process build memo


def build_asset(key: str, scale: float = 1.0, cache_dir: Path | None = None) -> AssetModel:
    """The asset's URDF model at a uniform `scale` (rounded to 0.001), built once and cached.

    Files live in `cache_dir / "{key}@{scale:.3f}-{hash}"` (default `default_cache_dir()`);
    the hash covers the spec, GEOMETRY_VERSION and the collision simplification settings, so a
    change rebuilds. A corrupt entry is detected through its sha256 manifest and rebuilt.
    """
    spec = get_asset(key)
    if not (isinstance(scale, numbers.Real) and math.isfinite(scale) and 0.0 < scale <= 10.0):
        raise ValueError(f"asset scale must be a number in (0, 10], got {scale!r} for {key!r}")
    scale = round(float(scale), 3)
    if scale <= 0.0:
        raise ValueError(f"asset scale {scale!r} for {key!r} rounds to 0; use at least 0.001")
    root = (Path(cache_dir) if cache_dir is not None else default_cache_dir()).expanduser()
    memo_key = (key, scale, root.resolve())
    hit = _MEMO.get(memo_key)
    if hit is not None and asset_cache.entry_signature(hit[0].urdf.parent) == hit[1]:
        return hit[0]
    payload = {
        "spec": asdict(spec),
        "geometry_version": GEOMETRY_VERSION,
        "collision": {"max_vertices": MAX_PART_VERTICES, "tolerance_m": HULL_TOLERANCE_M},
    }
    entry = memo_key[2] / f"{key}@{scale:.3f}-{asset_cache.digest(payload)}"
    asset_cache.load_or_build(entry, lambda: _asset_files(spec, scale))
    model = _read_model(entry)
    _MEMO[memo_key] = (model, asset_cache.entry_signature(entry))
    return model
