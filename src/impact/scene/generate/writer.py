"""Scene files: the YAML text of a draw with its provenance notes, and writing it once."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from impact.errors import InputError
from impact.scene.generate.costs import REFERENCE_COSTS
from impact.scene.generate.describe import label
from impact.scene.generate.knobs import Knobs, knob_text
from impact.scene.generate.pieces import Draw, Piece
from impact.scene.spec import DEFAULT_START


@dataclass(frozen=True)
class GeneratedScene:
    """One generated scene file: its name, YAML text and which objects play which part."""

    name: str  # also the file stem
    family: str  # the family drawn (for `mixed`, the one of this index)
    text: str  # the YAML, byte-identical for the same (family, seed, index, knobs)
    roles: dict[str, tuple[str, ...]]  # role -> names: target ring gap flank wall clutter top


def object_names(pieces: Sequence[Piece]) -> list[str]:
    """Asset keys as names, a suffix _2, _3, ... on repeats (in piece order)."""
    seen: dict[str, int] = {}
    names = []
    for p in pieces:
        seen[p.asset] = seen.get(p.asset, 0) + 1
        names.append(p.asset if seen[p.asset] == 1 else f"{p.asset}_{seen[p.asset]}")
    return names


def _costs(pieces: Sequence[Piece]) -> list[int]:
    """Reference costs: the table's, -1 for the target; a support at least its top's cost - 1."""
    costs = [REFERENCE_COSTS[p.asset] for p in pieces]
    for i in reversed(range(len(pieces))):  # tops come after their supports
        support = pieces[i].on
        if support is not None:
            costs[support] = max(costs[support], costs[i] - 1)
    costs[0] = -1
    return costs


def _scalar(text: str) -> str:
    """A YAML scalar: plain when that reads back as the same string, else double-quoted."""
    if re.fullmatch(r"[A-Za-z][A-Za-z0-9 ,.;()'-]*", text) and not text.endswith(" "):
        return text
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def scene_yaml(
    name: str, draw: Draw, start: tuple[float, float, float], notes: Sequence[str]
) -> str:
    """The scene file text, keys in a fixed order, xy to 1 mm and yaw to 0.1 degree."""
    names, costs = object_names(draw.pieces), _costs(draw.pieces)
    lines = [
        f"name: {name}",
        f"description: {_scalar(draw.description)}",
        f"target: {names[0]}",
        f"unsafe: [{', '.join(names[i] for i in draw.unsafe)}]",
        "objects:",
    ]
    for p, n, c in zip(draw.pieces, names, costs, strict=True):
        lines += [
            f"  - name: {n}",
            f"    asset: {p.asset}",
            f"    xy: [{p.x:.3f}, {p.y:.3f}]",
            f"    yaw: {p.yaw:.1f}",
            f"    reference_cost: {c}",
        ]
        if p.on is not None:
            lines.append(f"    on: {names[p.on]}")
    if tuple(start) != DEFAULT_START:
        lines.append(f"start: [{start[0]:.3f}, {start[1]:.3f}, {start[2]:.1f}]")
    lines.append("notes: |")
    lines += [f"  {line}" for line in notes]
    return "\n".join(lines) + "\n"


def scene_notes(
    family: str, drawn: str, seed: int, index: int, knobs: Knobs, draw: Draw
) -> list[str]:
    """Provenance and every cost that differs from the table, one line each."""
    which = f"{family} ({drawn})" if family != drawn else family
    lines = [
        f"Generated: family {which}, seed {seed}, scene {index}, knobs {knob_text(knobs)}.",
        "Reference costs: REFERENCE_COSTS of impact.scene.generate (docs/scene_families.md).",
    ]
    names, costs = object_names(draw.pieces), _costs(draw.pieces)
    for i, p in enumerate(draw.pieces):
        if p.on is not None and costs[p.on] != REFERENCE_COSTS[draw.pieces[p.on].asset]:
            s = draw.pieces[p.on]
            lines.append(
                f"{names[p.on]} {REFERENCE_COSTS[s.asset]} -> {costs[p.on]}: the {label(p.asset)} "
                f"({costs[i]}) stands on it and falls if it is pushed."
            )
    return lines


def scene_name(family: str, seed: int, index: int) -> str:
    """`{family}_s{seed}_{index:03d}`, e.g. ring_s7_003."""
    return f"{family}_s{seed}_{index:03d}"


def check_out_dir(out_dir: Path) -> None:
    """InputError when out_dir exists and is not a folder."""
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir}: exists and is not a folder")


def write_scenes(scenes: Sequence[GeneratedScene], out_dir: Path) -> list[Path]:
    """Write out_dir/<name>.yaml for each scene (creating out_dir); the paths written.

    A file that already holds the same bytes is left as it is; one that differs is never
    overwritten: InputError, before anything is written.
    """
    check_out_dir(out_dir)
    paths = [out_dir / f"{s.name}.yaml" for s in scenes]
    for path, scene in zip(paths, scenes, strict=True):
        if path.exists() and (not path.is_file() or path.read_bytes() != scene.text.encode()):
            raise InputError(f"{path} exists and differs; remove it or choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    for path, scene in zip(paths, scenes, strict=True):
        if not path.exists():
            path.write_bytes(scene.text.encode())
    return paths
