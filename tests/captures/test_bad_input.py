"""Every bad capture folder is one InputError naming the file at fault (exit 2 in the CLI)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from impact.errors import InputError
from impact.perception.captures import read_capture


def _edit_json(path: Path, change: Callable[[dict], None]) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _camera(data: dict, name: str = "front") -> dict:
    return next(c for c in data["cameras"] if c["name"] == name)


def _crop_masks(folder: Path) -> None:
    path = folder / "left" / "masks.png"
    masks = np.asarray(Image.open(path))
    Image.fromarray(masks[:-8]).save(path)


def _scale_rotation(folder: Path) -> None:
    def change(data):
        T = np.array(_camera(data)["base_from_camera"])
        T[:3, :3] *= 1.1
        _camera(data)["base_from_camera"] = T.tolist()

    _edit_json(folder / "cameras.json", change)


def _reflect(folder: Path) -> None:
    def change(data):
        T = np.array(_camera(data)["base_from_camera"])
        T[:3, 0] *= -1
        _camera(data)["base_from_camera"] = T.tolist()

    _edit_json(folder / "cameras.json", change)


def _bad_last_row(folder: Path) -> None:
    def change(data):
        _camera(data)["base_from_camera"][3] = [0, 0, 0.5, 1]

    _edit_json(folder / "cameras.json", change)


def _unknown_mask_id(folder: Path) -> None:
    path = folder / "right" / "masks.png"
    masks = np.asarray(Image.open(path)).copy()
    masks[0, 0] = 77
    Image.fromarray(masks).save(path)


def _object_without_mask(folder: Path) -> None:
    _edit_json(
        folder / "objects.json",
        lambda d: d["objects"].append({"id": 40, "name": "ghost", "label": "a ghost"}),
    )


def _no_target(folder: Path) -> None:
    _edit_json(folder / "objects.json", lambda d: d.pop("target"))


def _unseen_target(folder: Path) -> None:
    target_id = next(
        o["id"]
        for o in json.loads((folder / "objects.json").read_text())["objects"]
        if o["name"] == "paper_cup"
    )
    for cam in ("front", "left", "right"):
        path = folder / cam / "masks.png"
        masks = np.asarray(Image.open(path)).copy()
        masks[masks == target_id] = 0
        Image.fromarray(masks).save(path)


def _truncate(relative: str) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        path = folder / relative
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])

    return change


def _depth_npy_truncated(folder: Path) -> None:
    sub = folder / "front"
    depth = np.asarray(Image.open(sub / "depth.png"), dtype=np.float32) * 1e-4
    (sub / "depth.png").unlink()
    np.save(sub / "depth.npy", depth)
    data = (sub / "depth.npy").read_bytes()
    (sub / "depth.npy").write_bytes(data[:1000])


def _depth_scale(value: float) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        _edit_json(folder / "cameras.json", lambda d: _camera(d, "left").update(depth_scale=value))

    return change


CASES = {
    "mismatched image sizes": (_crop_masks, "left/masks.png", "pixels"),
    "rotation scaled": (_scale_rotation, "cameras.json", "not rigid"),
    "reflection": (_reflect, "cameras.json", "not rigid"),
    "last row": (_bad_last_row, "cameras.json", "not rigid"),
    "mask id not in objects.json": (_unknown_mask_id, "right/masks.png", "instance id 77"),
    "object no mask shows": (_object_without_mask, "objects.json", "'ghost'"),
    "no target": (_no_target, "objects.json", "no target"),
    "target no camera sees": (_unseen_target, "objects.json", "the target 'paper_cup'"),
    "truncated color.png": (_truncate("front/color.png"), "front/color.png", "cannot read"),
    "truncated masks.png": (_truncate("left/masks.png"), "left/masks.png", "cannot read"),
    "truncated depth.npy": (_depth_npy_truncated, "front/depth.npy", "cannot read"),
    "truncated cameras.json": (_truncate("cameras.json"), "cameras.json", "cannot read"),
    "depth scale 0": (_depth_scale(0.0), "cameras.json", "depth_scale"),
    "depth scale negative": (_depth_scale(-0.001), "cameras.json", "depth_scale"),
    "depth scale NaN": (_depth_scale(float("nan")), "cameras.json", "depth_scale"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_capture_is_one_line_naming_the_file(case: str, capture_copy: Path) -> None:
    spoil, file, words = CASES[case]
    spoil(capture_copy)
    with pytest.raises(InputError) as info:
        read_capture(capture_copy)
    message = str(info.value)
    assert "\n" not in message
    assert str(capture_copy / file) in message
    assert words in message


def test_missing_folder_is_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such directory"):
        read_capture(tmp_path / "nowhere")


def test_unknown_key_is_refused(capture_copy: Path) -> None:
    _edit_json(capture_copy / "objects.json", lambda d: d.update(colour="red"))
    with pytest.raises(InputError, match=r"objects\.json: colour"):
        read_capture(capture_copy)


@pytest.mark.parametrize(
    ("method", "words"),
    [("impact_replan", "needs live cameras"), ("impact_rehearse", "runs in trials")],
)
def test_methods_that_need_the_simulator_are_refused_on_captures(
    method: str, words: str, capture_copy: Path, tmp_path: Path
) -> None:
    from impact.capture.plan import plan_from_captures

    with pytest.raises(InputError, match=words) as info:
        plan_from_captures(capture_copy, tmp_path / "out", method=method)
    assert "\n" not in str(info.value)
    assert not (tmp_path / "out").exists()
