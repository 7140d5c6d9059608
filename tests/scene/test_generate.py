"""Generated scene families: valid files, same bytes per seed, knobs that hold, full cost table."""

from __future__ import annotations

import functools
import math
import re
import subprocess
import sys

import pytest
from shapely.geometry import MultiPoint, Point

import impact.scene.generate as gen
from impact.errors import InputError
from impact.scene.assets import asset_keys, get_asset
from impact.scene.generate import (
    FAMILIES,
    REFERENCE_COSTS,
    GeneratedScene,
    generate,
    generate_scene,
    write_scenes,
)
from impact.scene.loader import check_scene, parse_scene
from impact.scene.placement import resolve_placements
from impact.scene.spec import SceneSpec

PER_FAMILY = 8
SEEDS = (0, 1)


@functools.cache
def _scenes(family: str, seed: int, count: int = PER_FAMILY, **knobs) -> tuple[GeneratedScene, ...]:
    return tuple(generate(family, count, seed, **knobs))


def _objects(text: str) -> str:
    """The objects block of a scene file (no name, no notes)."""
    return text.split("\nobjects:\n")[1].split("\nnotes:")[0]


def _spec(scene: GeneratedScene) -> SceneSpec:
    return parse_scene(scene.text, f"{scene.name}.yaml")


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("family", FAMILIES)
def test_every_generated_scene_passes_check(family, seed, tmp_path):
    scenes = _scenes(family, seed)
    paths = write_scenes(scenes, tmp_path)
    assert len(paths) == PER_FAMILY
    for path in paths:
        assert check_scene(path) == [], path.read_text()
    assert [s.name for s in scenes] == [f"{family}_s{seed}_{k:03d}" for k in range(PER_FAMILY)]


@pytest.mark.parametrize("family", FAMILIES)
def test_scenes_follow_the_cost_table_and_roles(family):
    for scene in _scenes(family, 0):
        spec = _spec(scene)
        assert re.fullmatch(r"[a-z0-9_]+", spec.name)
        assert spec.start == (0.30, 0.0, 0.0)
        tops = {o.on: o for o in spec.objects if o.on is not None}
        for o in spec.objects:
            assert o.label is None and o.scale == 1.0
            if o.name == spec.target:
                assert o.reference_cost == -1
            elif o.name in tops:  # a support is at least as costly as what would fall off it
                top_cost = tops[o.name].reference_cost
                assert o.reference_cost == max(REFERENCE_COSTS[o.asset], top_cost - 1)
            else:
                assert o.reference_cost == REFERENCE_COSTS[o.asset]
        assert 1 <= len(spec.unsafe) <= 2 and spec.target not in spec.unsafe
        assert all(spec.object(n).reference_cost >= 7 for n in spec.unsafe)
        target = spec.object(spec.target)
        assert math.hypot(*target.xy) <= 0.78


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_bytes_other_seed_differs(family, tmp_path):
    first = write_scenes(generate(family, 3, 5), tmp_path / "a")
    again = write_scenes(generate(family, 3, 5), tmp_path / "b")
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in again]
    other = generate(family, 3, 6)
    assert all(
        _objects(a.read_text()) != _objects(b.text) for a, b in zip(first, other, strict=True)
    )


def test_mixed_cycles_the_families_with_their_defaults():
    mixed = generate("mixed", 3, 9)
    assert [s.family for s in mixed] == ["ring", "gap", "wall"]
    for k, scene in enumerate(mixed):
        assert _objects(scene.text) == _objects(generate_scene(scene.family, 9, k).text)


@pytest.mark.parametrize("family", FAMILIES)
def test_scene_k_does_not_depend_on_count(family):
    few, many = generate(family, 2, 3), generate(family, 5, 3)
    assert [s.text for s in few] == [s.text for s in many[:2]]
    assert generate_scene(family, 3, 4).text == many[4].text


def test_ring_members_surround_the_target_in_the_requested_numbers():
    lo, hi = 5, 6
    r_lo, r_hi = 0.10, 0.17
    gap_lo, gap_hi = 0.015, 0.035
    scenes = _scenes("ring", 2, 6, objects=f"{lo}-{hi}", radius_m=(r_lo, r_hi), gap_m="0.015-0.035")
    for scene in scenes:
        spec = _spec(scene)
        pl = resolve_placements(spec)
        members = scene.roles["ring"]
        assert lo <= len(members) <= hi
        t = pl[spec.target]
        slack = 0.015 + 0.002  # each member's radial jitter, and rounding
        for name in members:
            assert r_lo - slack <= math.hypot(pl[name].x - t.x, pl[name].y - t.y) <= r_hi + slack
        hull = MultiPoint([(pl[n].x, pl[n].y) for n in members]).convex_hull
        assert hull.contains(Point(t.x, t.y))
        order = sorted(members, key=lambda n: math.atan2(pl[n].y - t.y, pl[n].x - t.x))
        for a, b in zip(order, order[1:] + order[:1], strict=True):
            gap = pl[a].polygon().distance(pl[b].polygon())
            assert gap_lo - 0.002 <= gap <= gap_hi + 0.002, (scene.name, a, b, gap)


@pytest.mark.parametrize("gap_m", [(0.07, 0.12), (0.09, 0.10)])
def test_gap_between_the_two_fragile_objects_is_in_range(gap_m):
    scenes = _scenes("gap", 4, 6, gap_m=gap_m)
    for scene in scenes:
        spec = _spec(scene)
        pl = resolve_placements(spec)
        a, b = scene.roles["gap"]
        assert set(spec.unsafe) == {a, b}
        assert min(REFERENCE_COSTS[pl[a].asset], REFERENCE_COSTS[pl[b].asset]) >= 7
        gap = pl[a].polygon().distance(pl[b].polygon())
        assert gap_m[0] <= gap <= gap_m[1] < 0.205, (scene.name, gap)


@pytest.mark.parametrize(("size", "pushable"), [(3, 1), (4, 2), (5, 0)])
def test_wall_has_exactly_the_pushable_members_and_stands_before_the_target(size, pushable):
    scenes = _scenes("wall", 7, 6, wall_size=size, pushable=pushable)
    for scene in scenes:
        spec = _spec(scene)
        pl = resolve_placements(spec)
        wall = scene.roles["wall"]
        assert len(wall) == size
        assert sum(spec.object(n).reference_cost <= 5 for n in wall) == pushable
        target_x = pl[spec.target].x
        for name in wall:
            xs = pl[name].footprint_xy[:, 0]
            assert spec.start[0] < xs.min() and xs.max() < target_x, (scene.name, name)


def test_reference_costs_cover_every_asset():
    assert sorted(REFERENCE_COSTS) == sorted(asset_keys())
    assert all(0 <= c <= 10 for c in REFERENCE_COSTS.values())


def test_blocker_pools_are_tall_and_priced_as_documented():
    for asset in (*gen.FRAGILE_BLOCKERS, *gen.HEAVY_BLOCKERS, *gen.MIDDLE_BLOCKERS):
        assert get_asset(asset).size_m[2] >= gen.BLOCKER_MIN_HEIGHT_M, asset
    assert all(REFERENCE_COSTS[a] >= gen.FRAGILE_MIN_COST for a in gen.FRAGILE_BLOCKERS)
    assert all(REFERENCE_COSTS[a] == 6 for a in gen.HEAVY_BLOCKERS)
    assert all(REFERENCE_COSTS[a] <= gen.PUSHABLE_MAX_COST for a in gen.PUSHABLE_BLOCKERS)
    assert all(3 <= REFERENCE_COSTS[a] <= 6 for a in gen.MIDDLE_BLOCKERS)


def test_start_knob_is_written_and_kept_clear():
    (scene,) = generate("gap", 1, 0, start="0.25,0.1,90")
    spec = _spec(scene)
    assert spec.start == (0.25, 0.1, 90.0)
    assert "\nstart: [0.250, 0.100, 90.0]\n" in scene.text


@pytest.mark.parametrize(
    ("family", "knobs", "words"),
    [
        ("rings", {}, ["unknown scene family", "ring, gap, wall, mixed"]),
        ("ring", {"radius": "0.1"}, ["no knob 'radius'", "radius_m"]),
        ("ring", {"objects": "6-4"}, ["objects", "LOW <= HIGH"]),
        ("ring", {"objects": "four"}, ["objects", "LOW-HIGH"]),
        ("ring", {"fragile_share": 1.5}, ["fragile_share"]),
        ("gap", {"gap_m": "0.1-0.3"}, ["gap_m", "0.2"]),
        ("wall", {"wall_size": 3, "pushable": 3}, ["pushable"]),
        ("wall", {"start": "0.9,0,0"}, ["start", "outside the workspace"]),
        ("mixed", {"objects": 5}, ["no knob 'objects'"]),
    ],
)
def test_bad_knobs_fail_with_one_clear_line(family, knobs, words):
    with pytest.raises(InputError) as info:
        generate(family, 1, 0, **knobs)
    message = str(info.value)
    assert "\n" not in message
    assert all(w in message for w in words), message


@pytest.mark.parametrize(("count", "seed"), [(0, 1), (2, -1)])
def test_bad_count_or_seed_is_input_error(count, seed):
    with pytest.raises(InputError):
        generate("ring", count, seed)


def test_infeasible_knobs_name_the_family_and_knobs():
    with pytest.raises(InputError) as info:
        generate("ring", 1, 0, objects=8, radius_m="0.08-0.085")
    assert "ring" in str(info.value) and "objects=8" in str(info.value)


def test_write_keeps_identical_files_and_refuses_differing_ones(tmp_path):
    scenes = generate("wall", 2, 0)
    paths = write_scenes(scenes, tmp_path)
    assert write_scenes(scenes, tmp_path) == paths
    paths[1].write_text("changed\n")
    with pytest.raises(InputError, match="differs"):
        write_scenes(scenes, tmp_path)
    assert paths[1].read_text() == "changed\n"


def _impact(*args: str) -> subprocess.CompletedProcess:
    """The command as a user runs it (as tests/cli/conftest.py does)."""
    return subprocess.run(
        [sys.executable, "-m", "impact.cli", *args],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=600,
    )


def test_cli_generate_writes_files_that_check_passes(tmp_path):
    out = tmp_path / "ring"
    result = _impact("scenes", "generate", "ring", "--count", "3", "--seed", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    files = sorted(out.glob("*.yaml"))
    assert [f.name for f in files] == [f"ring_s1_{k:03d}.yaml" for k in range(3)]
    assert result.stdout.splitlines() == [f"wrote {f}" for f in files]
    checked = _impact("scenes", "check", *map(str, files))
    assert checked.returncode == 0 and checked.stdout == ""


def test_cli_generate_knobs_reach_the_generator(tmp_path):
    result = _impact(
        "scenes", "generate", "wall", "--count", "1", "--out", str(tmp_path),
        "--knob", "wall_size=4", "-k", "pushable=2",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "wall_size=4 pushable=2" in (tmp_path / "wall_s0_000.yaml").read_text()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("rings",), "ring, gap, wall, mixed"),
        (("ring", "--count", "0"), "--count"),
        (("ring", "--knob", "objects"), "KEY=VALUE"),
        (("gap", "--knob", "gap_m=0.3"), "gap_m"),
    ],
)
def test_cli_generate_bad_input_is_one_line_exit_2(tmp_path, args, words):
    result = _impact("scenes", "generate", *args, "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], result.stderr
    assert not (tmp_path / "out").exists()


def test_cli_generate_refuses_an_out_that_is_a_file(tmp_path):
    target = tmp_path / "taken.yaml"
    target.write_text("keep me\n")
    result = _impact("scenes", "generate", "gap", "--count", "1", "--out", str(target))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "not a folder" in result.stderr
    assert target.read_text() == "keep me\n"
