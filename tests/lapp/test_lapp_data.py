"""`impact lapp data`: thumbnails, instructions, labels and the file contract."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import typer
from lapp_scenes import TWO_OBJECTS
from typer.testing import CliRunner

from impact.errors import InputError
from impact.lapp.commands import register
from impact.lapp.data import (
    DATA_FILE,
    META_FILE,
    InstructionKind,
    LappDataOptions,
    thumbnail,
    write_lapp_data,
)
from impact.lapp.instructions import (
    ALLOWED_TEMPLATES,
    NOTHING_TEMPLATES,
    instruction_for,
    paper_instruction,
)

COUNT = 40


def _app() -> typer.Typer:
    app = typer.Typer()
    register(app)
    return app


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("lapp_scene") / "lapp_two.yaml"
    path.write_text(TWO_OBJECTS)
    return path


@pytest.fixture(scope="module")
def written(scene: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A data set written through the command: 2 views of the two-object scene."""
    out = tmp_path_factory.mktemp("lapp_cli") / "data"
    args = ["lapp", "data", "--scenes", str(scene), "--count", str(COUNT), "--seed", "7"]
    result = CliRunner().invoke(_app(), [*args, "--trials", "2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "lapp data: 2 views, 80 configurations" in result.output
    return out


def _load(folder: Path) -> tuple[dict[str, np.ndarray], dict]:
    with np.load(folder / DATA_FILE, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    return arrays, json.loads((folder / META_FILE).read_text())


def test_thumbnail_averages_4x4_blocks_and_rounds():
    rgb = np.zeros((480, 640, 3), dtype=np.uint8)
    rgb[:4, :4, 0] = [[0, 0, 1, 1]] * 3 + [[1, 1, 1, 1]]  # mean 0.75 -> 1
    rgb[4:8, :4, 1] = 200
    rgb[:, 636:, 2] = 7
    small = thumbnail(rgb)
    assert small.shape == (120, 160, 3) and small.dtype == np.uint8
    assert small[0, 0].tolist() == [1, 0, 0]
    assert small[1, 0].tolist() == [0, 200, 0]
    assert (small[:, 159, 2] == 7).all() and small[:, :159, 2].max() == 0
    with pytest.raises(ValueError, match="uint8"):
        thumbnail(rgb.astype(np.float32))


def test_instructions_name_every_allowed_label_in_many_phrasings():
    assert len(ALLOWED_TEMPLATES) >= 6 and len(NOTHING_TEMPLATES) >= 6
    rng = np.random.default_rng(0)
    texts = {instruction_for(["bag of chips", "sponge"], rng) for _ in range(200)}
    assert len(texts) == len(ALLOWED_TEMPLATES)
    assert all("the bag of chips and the sponge" in t for t in texts)
    assert {instruction_for([], rng) for _ in range(200)} == set(NOTHING_TEMPLATES)
    assert paper_instruction(["pitcher", "sugar box"]) == (
        "You can collide with the pitcher and the sugar box."
    )
    assert paper_instruction(["a", "b", "a", "c"]) == "You can collide with the a, the b and the c."
    assert paper_instruction([]) == "You may not touch anything."


def test_file_obeys_the_contract(written: Path):
    arrays, meta = _load(written)
    v, i, n, s = (len(arrays[k]) for k in ("images", "instructions", "configs", "label"))
    dtypes = {
        "images": np.uint8,
        "view_seed": np.int32,
        "instruction_view": np.int32,
        "configs": np.float32,
        "config_view": np.int32,
        "config_touch": np.uint64,
        "sample_config": np.int32,
        "sample_instruction": np.int32,
        "label": np.uint8,
    }
    for key, dtype in dtypes.items():
        assert arrays[key].dtype == dtype, key
    assert arrays["instructions"].dtype.kind == "U"
    assert arrays["images"].shape == (v, 3, 120, 160, 3) and v == 2  # front, left, right
    assert meta["cameras"] == ["front", "left", "right"]
    assert arrays["configs"].shape == (n, 4) and n == 2 * COUNT
    assert arrays["view_seed"].tolist() == [0, 1]
    assert len(arrays["instruction_view"]) == i and len(meta["instructions"]) == i
    assert len(arrays["sample_instruction"]) == s and s == sum(
        COUNT * (arrays["instruction_view"] == k).sum() for k in range(v)
    )
    assert arrays["sample_config"].min() >= 0 and arrays["sample_config"].max() < n
    assert arrays["sample_instruction"].min() >= 0 and arrays["sample_instruction"].max() < i
    view_of_config = arrays["config_view"][arrays["sample_config"]]
    view_of_instruction = arrays["instruction_view"][arrays["sample_instruction"]]
    assert (view_of_config == view_of_instruction).all()
    assert set(np.unique(arrays["label"]).tolist()) == {0, 1}
    assert meta["format"] == 2 and meta["seed"] == 7 and meta["count"] == COUNT
    assert meta["threshold"] == 5 and len(meta["views"]) == v
    view = meta["views"][0]
    assert view["target"] == "can" and sorted(view["objects"]) == ["can", "sugar"]
    assert view["labels"] == {"can": "can of tomato soup", "sugar": "sugar box"}
    assert view["costs"] == {"can": -1, "sugar": 3}
    for k, ins in enumerate(meta["instructions"]):
        assert "can" not in ins["allowed"] and "tomato soup" not in arrays["instructions"][k]
    # the two-object scene: threshold and subset allow the sugar box, nothing allows none
    kinds = [(ins["kind"], ins["allowed"]) for ins in meta["instructions"][:2]]
    assert kinds == [("threshold", ["sugar"]), ("nothing", [])]
    subsets = [ins for ins in meta["instructions"] if ins["kind"] == "subset"]
    assert subsets and all(ins["allowed"] == ["sugar"] for ins in subsets)
    # the configs: start yaw, z in the planners' range, inside the workspace or near objects
    assert (arrays["configs"][:, 3] == 0).all()
    assert arrays["configs"][:, 2].min() >= 0.02 and arrays["configs"][:, 2].max() <= 0.35


def test_labels_follow_the_allowed_sets(written: Path):
    arrays, meta = _load(written)
    kind = np.array([ins["kind"] for ins in meta["instructions"]])
    sugar_bit = {v: 1 << m["objects"].index("sugar") for v, m in enumerate(meta["views"])}
    touch = arrays["config_touch"][arrays["sample_config"]]
    views = arrays["config_view"][arrays["sample_config"]]
    on_sugar = np.array(
        [int(t) & sugar_bit[int(v)] != 0 for t, v in zip(touch, views, strict=True)]
    )
    sample_kind = kind[arrays["sample_instruction"]]
    nothing = sample_kind == InstructionKind.NOTHING.value
    assert on_sugar.sum() > 0  # the near-object half reaches the box
    # touching the sugar box: 1 when nothing is allowed, 0 when the box is
    assert (arrays["label"][on_sugar & nothing] == 1).all()
    assert (arrays["label"][on_sugar & ~nothing] == 0).all()
    # touching only the target, or nothing: always 0
    assert (arrays["label"][~on_sugar] == 0).all()


def test_the_same_seed_gives_identical_arrays(written: Path, scene: Path, tmp_path: Path):
    again = tmp_path / "again"
    summary = write_lapp_data([str(scene)], LappDataOptions(count=COUNT, seed=7, trials=2), again)
    assert summary.views == 2 and summary.samples == len(_load(again)[0]["label"])
    first, meta_first = _load(written)
    second, meta_second = _load(again)
    assert first.keys() == second.keys()
    for key in first:
        assert first[key].dtype == second[key].dtype, key
        assert first[key].tobytes() == second[key].tobytes(), key
    assert meta_first == meta_second
    other = write_lapp_data([str(scene)], LappDataOptions(count=COUNT, seed=8), tmp_path / "o")
    assert other.views == 1
    assert _load(tmp_path / "o")[0]["configs"].tobytes() != first["configs"][:COUNT].tobytes()


def test_an_out_folder_with_data_is_refused(written: Path, scene: Path):
    with pytest.raises(InputError, match=r"already holds lapp_data\.npz"):
        write_lapp_data([str(scene)], LappDataOptions(count=COUNT), written)
    args = ["lapp", "data", "--scenes", str(scene), "--count", "4", "--out", str(written)]
    result = CliRunner().invoke(_app(), args)
    assert result.exit_code == 2
    assert result.output.strip().count("\n") == 0 and "already holds" in result.output
