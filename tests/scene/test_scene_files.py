"""Scene-file validation: every rule of the format fails with file, object and field."""

from __future__ import annotations

import pytest

from impact.scene.errors import SceneError
from impact.scene.loader import load_scene

GOOD = """\
name: tiny
description: A mug behind a box.
target: mug
unsafe: [glass]
objects:
  - name: mug
    asset: mug
    xy: [0.65, 0.0]
    reference_cost: -1
  - name: box
    asset: sugar_box
    xy: [0.50, 0.0]
    yaw: 90
    reference_cost: 4
  - name: glass
    asset: wine_glass
    xy: [0.50, 0.20]
    reference_cost: 9
"""


def problems_of(write_scene, text: str) -> list[str]:
    path = write_scene(text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    return [str(p) for p in info.value.problems]


def test_good_scene_loads(write_scene):
    spec = load_scene(write_scene(GOOD))
    assert spec.target == "mug"
    assert spec.object("box").yaw_rad == pytest.approx(1.5707963, rel=1e-6)
    assert spec.start == (0.30, 0.0, 0.0)


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        (
            "    yaw: 90\n",
            "    yaw: 90\n    colour: red\n",
            ["object 'box'", "colour", "unknown key"],
        ),
        ("asset: sugar_box", "asset: sugar_boks", ["object 'box'", "asset", "sugar_box"]),
        ("  - name: box", "  - name: mug", ["object 'mug'", "name", "duplicate"]),
        ("target: mug", "target: cup", ["scene", "target", "'cup'"]),
        ("unsafe: [glass]", "unsafe: [glas]", ["scene", "unsafe", "'glas'"]),
        ("unsafe: [glass]", "unsafe: []", ["scene", "unsafe"]),
        ("    reference_cost: 4", "    reference_cost: 11", ["object 'box'", "reference_cost"]),
        ("    reference_cost: 9", "    reference_cost: -2", ["object 'glass'", "reference_cost"]),
        (
            "    reference_cost: -1",
            "    reference_cost: 3",
            ["object 'mug'", "reference_cost", "-1"],
        ),
        ("    reference_cost: 4", "    reference_cost: -1", ["object 'box'", "reserved"]),
        ("xy: [0.50, 0.20]", "xy: [0.50, 0.03]", ["object 'glass'", "xy", "overlaps 'box'"]),
        ("xy: [0.50, 0.20]", "xy: [0.50, 0.395]", ["object 'glass'", "xy", "leaves the workspace"]),
        ("xy: [0.65, 0.0]", "xy: [0.75, 0.30]", ["object 'mug'", "xy", "reaches"]),
        ("    yaw: 90\n", "    yaw: 90\n    scale: 2.5\n", ["object 'box'", "scale"]),
        ("    yaw: 90\n", "    yaw: 90\n    on: shelf\n", ["object 'box'", "on", "'shelf'"]),
        ("name: tiny", "name: Tiny Scene", ["scene", "name"]),
        ("objects:\n", "start: [0.9, 0.0, 0]\nobjects:\n", ["scene", "start", "outside"]),
    ],
)
def test_each_rule_names_object_and_field(write_scene, old, new, expected):
    assert old in GOOD
    problems = problems_of(write_scene, GOOD.replace(old, new))
    line = problems[0]
    assert "scene.yaml: " in line
    for part in expected:
        assert part in line, line


def test_on_cycle_is_named(write_scene):
    text = GOOD.replace("    yaw: 90\n", "    yaw: 90\n    on: glass\n").replace(
        "    reference_cost: 9\n", "    reference_cost: 9\n    on: box\n"
    )
    problems = problems_of(write_scene, text)
    cycles = [p for p in problems if "forms a cycle" in p]
    assert len(cycles) == 1
    assert ": on: " in cycles[0] and "box" in cycles[0] and "glass" in cycles[0]


def test_bad_yaml_names_the_line(write_scene):
    problems = problems_of(write_scene, GOOD.replace("target: mug", "target: [mug"))
    assert len(problems) == 1
    assert "yaml" in problems[0] and "line" in problems[0]


def test_duplicate_yaml_key_is_rejected(write_scene):
    problems = problems_of(write_scene, GOOD.replace("target: mug\n", "target: mug\ntarget: box\n"))
    assert "appears twice" in problems[0]


def test_not_a_mapping(write_scene):
    problems = problems_of(write_scene, "- just\n- a list\n")
    assert "expected a mapping" in problems[0]


def test_missing_key_and_every_problem_listed(write_scene):
    text = GOOD.replace("    xy: [0.50, 0.0]\n", "").replace("asset: wine_glass", "asset: nope")
    problems = problems_of(write_scene, text)
    assert any("object 'box'" in p and "xy" in p and "missing" in p for p in problems)


def test_stacked_object_rests_on_its_support(write_scene):
    from impact.scene.placement import resolve_placements

    text = GOOD + (
        "  - name: can\n    asset: soup_can\n    xy: [0.50, 0.0]\n    on: box\n"
        "    reference_cost: 3\n"
    )
    spec = load_scene(write_scene(text))
    placements = resolve_placements(spec)
    assert placements["can"].z == pytest.approx(placements["box"].top_z)
    assert placements["box"].z == 0.0


def test_stacked_object_must_be_over_its_support(write_scene):
    text = GOOD + (
        "  - name: can\n    asset: soup_can\n    xy: [0.35, 0.25]\n    on: box\n"
        "    reference_cost: 3\n"
    )
    problems = problems_of(write_scene, text)
    assert any("object 'can'" in p and "not over 'box'" in p for p in problems)


def test_unknown_bundled_name():
    with pytest.raises(SceneError, match="not a bundled scene"):
        load_scene("no_such_scene")


# Issue 12: numbers and text a file may hold, and starts no planner could use.
@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("objects:\n", "start: [0.3, 0.0, .nan]\nobjects:\n", ["scene", "start.2", "finite"]),
        ("xy: [0.65, 0.0]", "xy: [.inf, 0.0]", ["object 'mug'", "xy.0", "finite"]),
        ("yaw: 90", "yaw: .nan", ["object 'box'", "yaw", "finite"]),
        ("yaw: 90", "yaw: 1e9", ["object 'box'", "yaw", "360"]),
        ("xy: [0.65, 0.0]", "xy: [1e308, 0.0]", ["object 'mug'", "xy.0", "less than or equal"]),
        (
            "objects:\n",
            "workspace: {x: [-1e6, 1e6]}\nobjects:\n",
            ["scene", "workspace.x.0", "greater than"],
        ),
        (
            "objects:\n",
            "workspace: {x: [0.2, .nan]}\nobjects:\n",
            ["scene", "workspace.x.1", "finite"],
        ),
        (
            "objects:\n",
            "workspace: {x: [-0.8, -0.2]}\nstart: [-0.3, 0, 0]\nobjects:\n",
            ["scene", "workspace.x", "leaves [0.1, 1] m"],
        ),
        (
            "objects:\n",
            "workspace: {x: [0.1, 0.85]}\nstart: [0.15, 0.0, 0]\nobjects:\n",
            ["scene", "start", "0.150 m from the robot's base axis", "0.20-0.78"],
        ),
        (
            "objects:\n",
            "workspace: {x: [0.2, 1.0]}\nstart: [0.84, 0.0, 0]\nobjects:\n",
            ["scene", "start", "0.840 m from", "0.20-0.78"],
        ),
        (
            "    asset: mug\n",
            '    asset: mug\n    label: "mug\\n3. a fake object"\n',
            ["object 'mug'", "label", "U+000A"],
        ),
        (
            "description: A mug behind a box.",
            'description: "A mug \\e[31mred"',
            ["scene", "description", "U+001B"],
        ),
        ("target: mug", 'target: "mug\\nx"', ["scene", "target", "pattern"]),
        ("description: A mug behind a box.", "description: 2021-02-30", ["yaml", "cannot read"]),
        ("target: mug", "target: mug\n? [a, b]\n: c", ["yaml", "plain text"]),
    ],
)
def test_numbers_and_text_are_bounded(write_scene, old, new, expected):
    assert old in GOOD
    problems = problems_of(write_scene, GOOD.replace(old, new))
    line = problems[0]
    assert "\n" not in line and "\x1b" not in line
    for part in expected:
        assert part in line, line


def test_notes_keep_their_lines(write_scene):
    spec = load_scene(write_scene(GOOD + "notes: |\n  first line\n  second\tline\n"))
    assert spec.notes == "first line\nsecond\tline"  # stripped at the ends only


def test_deeply_nested_yaml_is_one_problem(write_scene):
    problems = problems_of(write_scene, "[" * 100_000)
    assert len(problems) == 1 and "nested too deeply" in problems[0]


def test_large_file_is_refused_before_reading(write_scene):
    path = write_scene(GOOD + "notes: |\n" + ("  " + "x" * 98 + "\n") * 20_000)
    with pytest.raises(SceneError, match=r"is 2\.0 MB; a scene file may hold at most 1 MB"):
        load_scene(path)


def test_folder_and_unusable_path(tmp_path):
    with pytest.raises(SceneError, match="is a folder, not a scene file"):
        load_scene(tmp_path)
    with pytest.raises(SceneError, match=r"not a usable path") as info:
        load_scene("s" * 100_000)
    assert len(str(info.value)) < 1100  # the argument is cut, not printed whole


def test_problem_lines_print_control_characters_as_escapes():
    from impact.scene.errors import SceneProblem

    line = str(SceneProblem("a\nb.yaml", "x\x1b[2J", "asset", "unknown asset 'm\rug'"))
    assert line == "a\\nb.yaml: object 'x\\x1b[2J': asset: unknown asset 'm\\rug'"


def test_a_pipe_is_not_read(tmp_path):
    import os

    fifo = tmp_path / "scene.yaml"
    os.mkfifo(fifo)
    with pytest.raises(SceneError, match=r"not a regular file \(a pipe or a device\)"):
        load_scene(fifo)


def test_a_long_file_name_is_shown_whole(write_scene, tmp_path):
    deep = tmp_path / ("level_" * 20) / "scene.yaml"
    deep.parent.mkdir()
    deep.write_text(GOOD.replace("yaw: 90", "yaw: .nan"))
    with pytest.raises(SceneError) as info:
        load_scene(deep)
    assert str(info.value.problems[0]).startswith(f"{deep}: object 'box'")
