"""Property (issue 12): any scene document either passes `scenes check`, and then `plan`
ends with a status, or `scenes check` exits 2 with one line a problem. Never a traceback.

Documents start from a valid scene and have arbitrary values put in any of their fields:
NaN, infinities, huge and tiny numbers, wrong types, control characters, rich markup.
Examples are derandomized, so that CI runs the same documents every time.
"""

from __future__ import annotations

import math

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from impact.cli import app

BASE = {
    "name": "prop",
    "description": "A mug beside a box and a glass.",
    "target": "mug",
    "unsafe": ["glass"],
    "objects": [
        {"name": "mug", "asset": "mug", "xy": [0.62, 0.0], "reference_cost": -1},
        {"name": "box", "asset": "sugar_box", "xy": [0.48, 0.0], "yaw": 90, "reference_cost": 4},
        {"name": "glass", "asset": "wine_glass", "xy": [0.5, 0.22], "reference_cost": 9},
    ],
}
# Where a value may be replaced: top-level keys, an object's keys, one coordinate.
TOP = ("name", "description", "target", "unsafe", "objects", "start", "workspace", "notes")
OBJECT = ("name", "asset", "label", "xy", "yaw", "reference_cost", "on", "scale")
PLANS_PER_RUN = 3  # accepted documents that are also planned (each is a whole trial)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1.0, max_value=1.0),  # plausible lengths
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, -1, 10, 11, 360, 1e308, -1e-308, 0.5, 2.0]),
)
texts = st.one_of(
    st.text(max_size=30),
    st.sampled_from(
        ["mug", "glass", "box", "[/bold]", "[link=http://x]y[/link]", "a\nb", "\x1b[2J", ""]
    ),
)
scalars = st.one_of(st.none(), st.booleans(), numbers, texts)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(texts, inner, max_size=3)),
    max_leaves=8,
)
mutation = st.one_of(
    st.tuples(st.just("top"), st.sampled_from(TOP), values),
    st.tuples(st.just("object"), st.tuples(st.integers(0, 2), st.sampled_from(OBJECT)), values),
    st.tuples(
        st.just("coordinate"),
        st.sampled_from(["start.0", "start.1", "start.2", "xy.0", "xy.1", "ws.x.0", "ws.y.1"]),
        numbers,
    ),
)


def mutate(changes) -> dict:
    doc = yaml.safe_load(yaml.safe_dump(BASE))  # a deep copy
    order = {"coordinate": 0, "object": 1, "top": 2}  # inner changes before whole keys
    for kind, where, value in sorted(changes, key=lambda c: order[c[0]]):
        if kind == "top":
            doc[where] = value
        elif kind == "object":
            index, key = where
            doc["objects"][index][key] = value
        else:
            field, axis = where.rsplit(".", 1)
            if field == "start":
                doc.setdefault("start", [0.3, 0.0, 0.0])[int(axis)] = value
            elif field == "xy":
                doc["objects"][1]["xy"][int(axis)] = value
            else:
                ws = doc.setdefault("workspace", {"x": [0.2, 0.85], "y": [-0.4, 0.4]})
                ws[field[-1]][int(axis)] = value
    return doc


planned: list[str] = []


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(changes=st.lists(mutation, min_size=0, max_size=3))
def test_any_document_is_checked_or_refused_in_one_line(tmp_path, changes):
    path = tmp_path / "scene.yaml"
    text = yaml.safe_dump(mutate(changes), allow_unicode=True)
    path.write_text(text, encoding="utf-8")
    runner = CliRunner()
    checked = runner.invoke(app, ["scenes", "check", str(path)], catch_exceptions=False)
    assert checked.exit_code in (0, 2), checked.output
    lines = checked.stdout.splitlines()
    if checked.exit_code == 2:
        assert lines, "exit 2 needs a line saying why"
        assert all(line.startswith(f"{path}: ") for line in lines), checked.stdout
        assert not any(c in checked.stdout for c in "\x1b\r\x00")
        assert not any("cannot be checked" in line for line in lines), checked.stdout
        return
    assert lines == []
    if len(planned) >= PLANS_PER_RUN:
        return
    planned.append(text)
    ran = runner.invoke(app, ["plan", str(path), "--json"], catch_exceptions=False)
    assert ran.exit_code in (0, 1), ran.output  # found, or a trial that ended otherwise
    status_line = [line for line in ran.stdout.splitlines() if line.startswith("{")]
    assert len(status_line) == 1, ran.output
    import json

    result = json.loads(status_line[0])
    assert result["ended"] != "error" and result["error"] is None, result  # no exception
    assert math.isfinite(result["planning_time_s"])


def test_the_property_planned_some_accepted_documents(tmp_path):
    """Guards the property above against a strategy that only ever makes refused files."""
    if not planned:  # run alone (-k, or in another worker): run the property here
        test_any_document_is_checked_or_refused_in_one_line(tmp_path)
    assert len(planned) == PLANS_PER_RUN


YAML_PIECES = st.sampled_from(
    [
        *("\n", ": ", "- ", "[", "]", "{", "}", "&a ", "*a", "? ", "|", ">", "#", "'", '"', "\\"),
        *("!!python/object:os.system ", "!!binary ", "!!timestamp ", "!!float ", "<<: *a\n"),
        *("%YAML 1.1\n", "---\n", "...\n", "1e999", ".nan", "2021-02-30", "on", "~", "\t"),
        "\x00",
    ]
)


@settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    pieces=st.lists(st.one_of(YAML_PIECES, st.text(max_size=5)), max_size=12),
    at=st.integers(0, 400),
)
def test_any_text_spliced_into_a_scene_is_checked_or_refused(tmp_path, pieces, at):
    base = yaml.safe_dump(BASE)
    path = tmp_path / "scene.yaml"
    path.write_text(base[:at] + "".join(pieces) + base[at:], encoding="utf-8")
    checked = CliRunner().invoke(app, ["scenes", "check", str(path)], catch_exceptions=False)
    assert checked.exit_code in (0, 2), checked.output
    lines = checked.stdout.splitlines()
    assert all(line.startswith(f"{path}: ") for line in lines), checked.stdout
    assert not any("cannot be checked" in line for line in lines), checked.stdout
