"""LAPP's collision model (impact.lapp.model, impact.lapp.train, impact.lapp.train_command)
on a tiny synthetic data set in the `impact lapp data` format with known labels.

The scene: a box and a mug on a table, plus the target (always allowed). A configuration
touches an object when its tool centre is within TOUCH_RADIUS of it (in x, y) and below
HEIGHT; the label is "touches an object the instruction does not allow".
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from impact.errors import InputError
from impact.lapp.model import CollisionModel
from impact.lapp.text import SentenceEncoder
from impact.lapp.train import TrainConfig, read_data, train

pytest.importorskip("sklearn")
pytest.importorskip("tokenizers")

OBJECTS = ("box", "mug", "goal")  # bit k of config_touch is OBJECTS[k]
CENTRES = {"box": (0.55, 0.15), "mug": (0.55, -0.15), "goal": (0.75, 0.0)}  # x, y [m]
COLOURS = {"box": (200, 40, 40), "mug": (40, 40, 200), "goal": (40, 180, 40)}
TOUCH_RADIUS, HEIGHT = 0.06, 0.12  # m
BOX_OK, NOTHING, MUG_OK = (
    "You can collide with the box.",
    "You can collide with nothing.",
    "You can collide with the mug.",
)
NOTHING_TOO = "You may not touch anything."  # the "nothing" instruction of odd views
SMALL = TrainConfig(
    image_components=4,
    text_components=4,
    fourier_features=16,
    fourier_scale=1.0,
    hidden=(48,),
    max_epochs=40,
    patience=5,
    batch_size=128,
    learning_rate=3e-3,
    glimpse_cameras=0,  # the synthetic pictures are drawn squares, not the cameras' views
)


def _thumbnail(centres: dict[str, tuple[float, float]], shade: int, rng) -> np.ndarray:
    """A (120, 160, 3) 'front camera' picture: each object a 10x10 square of its colour."""
    image = np.clip(rng.normal(shade, 6.0, size=(120, 160, 3)), 0, 255)
    for name, (x, y) in centres.items():
        row, col = int((x - 0.3) / 0.6 * 120), int((y + 0.4) / 0.8 * 160)
        image[row - 5 : row + 5, col - 5 : col + 5] = COLOURS[name]
    return image.astype(np.uint8)


def write_two_object_data(folder: Path, scenes: int = 6, views: int = 4, per_view: int = 150):
    """The synthetic data set: `scenes` scene names x `views` seeds, `per_view` configurations
    each read under the three instructions (box allowed, nothing, mug allowed)."""
    rng = np.random.default_rng(7)
    images, view_seed, instructions, instruction_view = [], [], [], []
    configs, config_view, touch, sample_c, sample_i, label = [], [], [], [], [], []
    meta_views, meta_instructions = [], []
    for s in range(scenes):
        for seed in range(views):
            v = len(images)
            centres = {
                k: (x + rng.uniform(-0.01, 0.01), y + rng.uniform(-0.01, 0.01))
                for k, (x, y) in CENTRES.items()
            }
            images.append(_thumbnail(centres, 100 + 8 * s, rng))
            view_seed.append(seed)
            meta_views.append(
                {
                    "scene": f"two_objects_{s}",
                    "seed": seed,
                    "target": "goal",
                    "objects": list(OBJECTS),
                    "labels": {k: k for k in OBJECTS},
                    "costs": {"box": 1, "mug": 1, "goal": -1},
                }
            )
            nothing = NOTHING if v % 2 == 0 else NOTHING_TOO
            allowed = {BOX_OK: 0b101, nothing: 0b100, MUG_OK: 0b110}
            first_i = len(instructions)
            for text, bits in allowed.items():
                instructions.append(text)
                instruction_view.append(v)
                kept = [k for k in range(3) if bits >> k & 1]
                meta_instructions.append(
                    {"view": v, "allowed": [OBJECTS[k] for k in kept], "kind": "subset"}
                )
            near = rng.choice(3, size=per_view, p=[0.4, 0.4, 0.2])
            xy = np.where(
                (near < 2)[:, None],
                np.array([centres["box"], centres["mug"]])[np.minimum(near, 1)]
                + rng.uniform(-0.08, 0.08, size=(per_view, 2)),
                rng.uniform([0.35, -0.35], [0.85, 0.35], size=(per_view, 2)),
            )
            z = rng.uniform(0.0, 0.2, size=per_view)
            yaw = rng.uniform(-np.pi, np.pi, size=per_view)
            bits = np.zeros(per_view, dtype=np.uint64)
            for k, name in enumerate(OBJECTS):
                hit = (np.hypot(*(xy - centres[name]).T) < TOUCH_RADIUS) & (z < HEIGHT)
                bits |= hit.astype(np.uint64) << np.uint64(k)
            first_c = len(configs)
            configs.extend(np.column_stack([xy, z, yaw]).tolist())
            config_view.extend([v] * per_view)
            touch.extend(bits.tolist())
            for j, ok in enumerate(allowed.values()):
                sample_c.extend(range(first_c, first_c + per_view))
                sample_i.extend([first_i + j] * per_view)
                label.extend(((bits & ~np.uint64(ok)) != 0).astype(np.uint8).tolist())
    folder.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        folder / "lapp_data.npz",
        images=np.array(images, np.uint8)[:, None],  # one camera: the front
        view_seed=np.array(view_seed, np.int32),
        instructions=np.array(instructions),
        instruction_view=np.array(instruction_view, np.int32),
        configs=np.array(configs, np.float32),
        config_view=np.array(config_view, np.int32),
        config_touch=np.array(touch, np.uint64),
        sample_config=np.array(sample_c, np.int32),
        sample_instruction=np.array(sample_i, np.int32),
        label=np.array(label, np.uint8),
    )
    meta = {
        "format": 2,
        "revision": "synthetic",
        "cameras": ["front"],
        "seed": 7,
        "count": per_view,
        "scenes": sorted({v["scene"] for v in meta_views}),
        "templates": [],
        "threshold": 5,
        "views": meta_views,
        "instructions": meta_instructions,
    }
    (folder / "meta.json").write_text(json.dumps(meta))
    return folder


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    return write_two_object_data(tmp_path_factory.mktemp("lapp") / "data")


@pytest.fixture(scope="module")
def trained(data, tmp_path_factory):
    model, report = train(data, seed=3, config=SMALL)
    path = model.save(tmp_path_factory.mktemp("model") / "lapp.npz")
    return model, report, path


def test_held_out_scenes_separate_allowed_from_forbidden_contact(trained):
    _, report, _ = trained
    assert len(report.holdout_scenes) == 1  # 20% of 6 scene names
    assert not set(report.holdout_scenes) & set(report.train_scenes)
    assert set(report.validation_scenes) <= set(report.train_scenes)
    held = report.holdout
    assert held.samples == 4 * 150 * 3 and 0.1 < held.base_rate < 0.3
    # saying "no contact" everywhere would score 1 - base_rate; the labels at the contact
    # border depend on each view's ±1 cm jitter, which only the image shows
    assert held.accuracy > max(0.9, 1 - held.base_rate + 0.08)
    assert held.precision > 0.8 and held.recall > 0.8


def test_forbidding_the_box_makes_a_box_contact_invalid(trained, data):
    model, report, _ = trained
    arrays = read_data(data).arrays
    scene = report.holdout_scenes[0]
    view = json.loads((data / "meta.json").read_text())["views"]
    v = next(i for i, x in enumerate(view) if x["scene"] == scene)
    image = model.embed_image(arrays["images"][v, 0])
    box_ok, nothing, mug_ok = SentenceEncoder.load().encode([BOX_OK, NOTHING, MUG_OK])
    x, y = CENTRES["box"]
    on_box = np.array([[x, y, 0.05, 0.0], [x + 0.02, y - 0.02, 0.03, 1.0]])
    assert (model.collision_probability(image, box_ok, on_box) < model.threshold).all()
    assert (model.collision_probability(image, nothing, on_box) >= model.threshold).all()
    assert (model.collision_probability(image, mug_ok, on_box) >= model.threshold).all()
    free = np.array([[0.4, 0.0, 0.2, 0.0]])  # above the table, far from every object
    assert model.collision_probability(image, nothing, free)[0] < model.threshold


def test_same_seed_gives_the_same_model_bytes(trained, data, tmp_path):
    _, _, path = trained
    again, _ = train(data, seed=3, config=SMALL)
    assert again.save(tmp_path / "again.npz").read_bytes() == path.read_bytes()
    other, _ = train(data, seed=4, config=SMALL)
    assert other.save(tmp_path / "other.npz").read_bytes() != path.read_bytes()


def test_round_trip_and_numpy_forward_match_sklearn(trained, tmp_path):
    model, _, path = trained
    loaded = CollisionModel.load(path)
    rng = np.random.default_rng(0)
    image, text = rng.normal(size=model.image_dim), rng.normal(size=384)
    configs = rng.uniform([0.3, -0.4, 0.0, -3], [0.9, 0.4, 0.3, 3], size=(1000, 4))
    assert np.array_equal(
        loaded.collision_probability(image, text, configs),
        model.collision_probability(image, text, configs),
    )
    assert loaded.metadata == json.loads(json.dumps(model.metadata))
    assert loaded.metadata["training"]["seed"] == 3
    assert path.stat().st_size < 5_000_000

    from sklearn.neural_network import MLPClassifier

    mlp = MLPClassifier(hidden_layer_sizes=(48,), activation=model.activation)
    mlp.fit(rng.normal(size=(4, model.weights[0].shape[0])), [0, 1, 0, 1])  # sets the shapes
    mlp.coefs_ = [w.astype(np.float64) for w in model.weights]
    mlp.intercepts_ = [b.astype(np.float64) for b in model.biases]
    rows = np.concatenate(
        [
            np.tile(image, (1000, 1)),
            np.tile(model.text(text[None]), (1000, 1)),
            model.configs(configs),
        ],
        axis=1,
    )
    expected = mlp.predict_proba(rows)[:, 1]
    np.testing.assert_allclose(
        model.collision_probability(image, text, configs), expected, atol=1e-5
    )
    np.testing.assert_allclose(model.forward(rows), expected, atol=1e-5)


def test_three_hundred_thousand_configurations_in_one_call(trained):
    model, _, _ = trained
    configs = np.random.default_rng(1).uniform(-1, 1, size=(300_000, 4))
    p = model.collision_probability(np.zeros(model.image_dim), np.zeros(384), configs)
    assert p.shape == (300_000,) and np.all((p >= 0) & (p <= 1))


@pytest.mark.parametrize(
    "content", [None, b"", b"not a zip file", b"PK\x05\x06" + bytes(18), b"\x93NUMPY"]
)
def test_missing_or_corrupt_model_names_the_training_command(tmp_path, content):
    path = tmp_path / "model.npz"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=r"impact lapp train DATA --out MODEL$") as info:
        CollisionModel.load(path)
    assert "\n" not in str(info.value)


def test_model_lacking_an_array_is_refused(trained, tmp_path):
    _, _, path = trained
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files if k != "weight_0"}
    np.savez(tmp_path / "broken.npz", **arrays)
    with pytest.raises(InputError, match=r"is not a LAPP model \('weight_0"):
        CollisionModel.load(tmp_path / "broken.npz")


def test_malformed_data_folder_is_one_line(data, tmp_path):
    with pytest.raises(InputError, match=r"is not a folder; write one with: impact lapp data"):
        read_data(tmp_path / "nowhere")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "meta.json").write_text((data / "meta.json").read_text())
    with np.load(data / "lapp_data.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["sample_config"] = arrays["sample_config"] + 10_000
    np.savez(broken / "lapp_data.npz", **arrays)
    with pytest.raises(InputError, match=r"malformed: 'sample_config' points outside"):
        read_data(broken)


def test_unknown_holdout_scene_is_refused(data):
    with pytest.raises(InputError, match=r"held-out scene 'kitchen' is not in the data"):
        train(data, seed=0, holdout=("kitchen",), config=SMALL)


def test_train_command_writes_model_and_report(data, tmp_path):
    import typer

    from impact.lapp.train_command import train_command

    app = typer.Typer()
    app.command()(train_command)
    out = tmp_path / "lapp.npz"
    options = ["--holdout", "two_objects_0", "--max-samples", "3000", "--glimpse-cameras", "0"]
    result = CliRunner().invoke(app, [str(data), "--out", str(out), *options])
    assert result.exit_code == 0, result.output
    assert "held-out scenes two_objects_0" in result.output
    report = json.loads(out.with_suffix(".json").read_text())
    assert report["holdout_scenes"] == ["two_objects_0"]
    assert CollisionModel.load(out).metadata["training"]["holdout_scenes"] == ["two_objects_0"]
    missing = CliRunner().invoke(app, [str(tmp_path / "none"), "--out", str(out)])
    assert missing.exit_code == 2
    assert missing.output.count("\n") == 1 and "write one with" in missing.output


def test_the_glimpse_reads_the_picture_where_the_configuration_projects(data, tmp_path):
    """The default front camera looks at (0.52, 0, 0.04): that point lands in the middle of
    the 160x120 thumbnail; a model with a glimpse needs the picture, and keeps its camera
    through save and load."""
    from impact.lapp.glimpse import default_glimpse

    glimpse = default_glimpse(1)
    u, v, w = glimpse.projections[0] @ np.array([0.52, 0.0, 0.04, 1.0])
    assert (u / w, v / w) == pytest.approx((80.0, 60.0), abs=1e-6)
    picture = np.zeros((120, 160, 3), dtype=np.uint8)
    tool = np.array([[0.52, 0.0, 0.04, 0.0]])
    first = glimpse.world_points(tool)[0, 0]
    assert first == pytest.approx((0.495, -0.09, 0.04))  # a fingertip corner, yaw 0
    u, v, w = glimpse.projections[0] @ np.append(first, 1.0)
    picture[int(v // w), int(u // w)] = (255, 0, 255)
    seen = glimpse(picture, tool).reshape(-1, 3)
    assert seen[0].tolist() == [0.5, -0.5, 0.5]  # the magenta pixel, in [-0.5, 0.5]
    model, _ = train(data, seed=3, config=replace(SMALL, glimpse_cameras=1, max_epochs=2))
    image = model.embed_image(picture)
    configs = np.array([[0.52, 0.0, 0.04, 0.0]])
    with pytest.raises(ValueError, match="thumbnails"):
        model.collision_probability(image, np.zeros(384), configs)
    loaded = CollisionModel.load(model.save(tmp_path / "glimpse.npz"))
    assert np.array_equal(loaded.glimpse.projections, model.glimpse.projections)
    assert np.array_equal(
        loaded.collision_probability(image, np.zeros(384), configs, picture),
        model.collision_probability(image, np.zeros(384), configs, picture),
    )
    with pytest.raises(InputError, match="cameras"):  # the data has the front camera only
        train(data, seed=3, config=replace(SMALL, glimpse_cameras=2, max_epochs=1))


def test_each_camera_of_the_glimpse_reads_its_own_picture():
    """Three cameras: a fingertip corner marked in the left camera's picture only shows in
    the left camera's block of the glimpse, at that point; fewer pictures than cameras is
    an error."""
    from impact.lapp.glimpse import default_glimpse

    glimpse = default_glimpse()
    assert glimpse.cameras == 3 and glimpse.size == 3 * 3 * glimpse.points
    tool = np.array([[0.52, 0.0, 0.04, 0.0]])
    pictures = np.zeros((3, 120, 160, 3), dtype=np.uint8)
    u, v, w = glimpse.projections[1] @ np.append(glimpse.world_points(tool)[0, 0], 1.0)
    pictures[1, int(v // w), int(u // w)] = (255, 255, 255)
    seen = glimpse(pictures, tool).reshape(3, glimpse.points, 3)
    assert seen[1, 0].tolist() == [0.5, 0.5, 0.5]
    assert (seen[0] == -0.5).all() and (seen[2] == -0.5).all()  # black, inside both pictures
    with pytest.raises(ValueError, match="3 camera"):
        glimpse(pictures[:2], tool)


def test_the_glimpse_pixels_are_the_projections_of_its_world_points():
    from impact.lapp.glimpse import default_glimpse

    glimpse = default_glimpse()
    rng = np.random.default_rng(5)
    configs = rng.uniform([0.2, -0.4, 0.02, -3.0], [0.9, 0.4, 0.35, 3.0], size=(200, 4))
    points = glimpse.world_points(configs)
    homogeneous = np.concatenate([points, np.ones((*points.shape[:2], 1))], -1)
    for camera in range(glimpse.cameras):
        direct = homogeneous @ glimpse.projections[camera].T
        np.testing.assert_allclose(glimpse.pixels(configs, camera), direct, rtol=1e-12, atol=1e-9)


@pytest.fixture(scope="module")
def glimpse_model(data):
    """A small model with a one-camera glimpse, trained on the synthetic data."""
    model, _ = train(data, seed=3, config=replace(SMALL, glimpse_cameras=1, max_epochs=2))
    return model


def test_the_glimpse_inputs_reach_the_head_in_their_place(glimpse_model):
    """`collision_probability` splits the first layer into the configuration's and the
    glimpse's weights; it must equal the head on the full input rows, in the documented
    order [image, instruction, configuration, glimpse]."""
    model = glimpse_model
    rng = np.random.default_rng(2)
    picture = rng.integers(0, 256, size=(120, 160, 3), dtype=np.uint8)
    image, text = model.embed_image(picture), rng.normal(size=384)
    configs = rng.uniform([0.3, -0.3, 0.02, -3], [0.8, 0.3, 0.3, 3], size=(500, 4))
    rows = np.concatenate(
        [
            np.tile(image, (500, 1)),
            np.tile(model.text(text[None]), (500, 1)),
            model.configs(configs),
            model.glimpse(picture, configs),
        ],
        axis=1,
    )
    got = model.collision_probability(image, text, configs, picture)
    np.testing.assert_allclose(got, model.forward(rows), atol=1e-5)
    assert np.ptp(got) > 1e-3  # the pictures' colours change the answer across the rows


def test_a_one_camera_model_file_reads_the_front_of_three_pictures(glimpse_model, tmp_path):
    """Models written before the glimpse read three cameras stored a (3, 4) projection:
    they load as a one-camera glimpse and read the first (front) picture of a stack."""
    model = glimpse_model
    with np.load(model.save(tmp_path / "m.npz")) as npz:
        arrays = {k: npz[k] for k in npz.files}
    assert arrays["glimpse_projection"].shape == (1, 3, 4)
    arrays["glimpse_projection"] = arrays["glimpse_projection"][0]
    np.savez(tmp_path / "old.npz", **arrays)
    old = CollisionModel.load(tmp_path / "old.npz")
    assert old.glimpse.cameras == 1
    rng = np.random.default_rng(3)
    pictures = rng.integers(0, 256, size=(3, 120, 160, 3), dtype=np.uint8)
    image, text = old.embed_image(pictures[0]), rng.normal(size=384)
    configs = rng.uniform([0.3, -0.3, 0.02, -3], [0.8, 0.3, 0.3, 3], size=(200, 4))
    assert np.array_equal(
        old.collision_probability(image, text, configs, pictures),
        old.collision_probability(image, text, configs, pictures[0]),
    )


def test_data_of_the_front_camera_only_format_is_refused(data, tmp_path):
    """Format 1 (one thumbnail a view) is refused in one line that says to write it again."""
    old = tmp_path / "format1"
    old.mkdir()
    meta = json.loads((data / "meta.json").read_text())
    meta["format"] = 1
    (old / "meta.json").write_text(json.dumps(meta))
    with np.load(data / "lapp_data.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["images"] = arrays["images"][:, 0]
    np.savez(old / "lapp_data.npz", **arrays)
    with pytest.raises(InputError, match="impact lapp data") as info:
        read_data(old)
    assert "\n" not in str(info.value)


def test_the_glimpse_colours_are_the_pictures_at_the_projected_pixels():
    """Over many configurations and all three cameras, each colour is the picture's at
    floor(u / w), floor(v / w) of the float64 projection (zero outside the picture), except
    where that projection lies within 1e-3 pixels of a pixel border (float32 rounding)."""
    from impact.lapp.glimpse import default_glimpse

    glimpse = default_glimpse()
    rng = np.random.default_rng(8)
    pictures = rng.integers(0, 256, size=(3, 120, 160, 3), dtype=np.uint8)
    configs = rng.uniform([0.2, -0.45, 0.0, -3.2], [0.95, 0.45, 0.4, 3.2], size=(1000, 4))
    seen = glimpse(pictures, configs).reshape(1000, 3, glimpse.points, 3)
    checked = 0
    for k in range(3):
        hom = glimpse.pixels(configs, k)
        u, v = hom[..., 0] / hom[..., 2], hom[..., 1] / hom[..., 2]
        clear = (np.abs(u - np.rint(u)) > 1e-3) & (np.abs(v - np.rint(v)) > 1e-3)
        iu, iv = np.floor(u).astype(int), np.floor(v).astype(int)
        inside = (iu >= 0) & (iu < 160) & (iv >= 0) & (iv < 120)
        expected = pictures[k][np.clip(iv, 0, 119), np.clip(iu, 0, 159)] / 255.0 - 0.5
        expected = np.where(inside[..., None], expected, 0.0)
        np.testing.assert_allclose(seen[:, k][clear], expected[clear], atol=1e-6)
        checked += int(clear.sum())
        assert inside.mean() > 0.5  # most points are in view: the check is not all zeros
    assert checked > 0.99 * 3 * 1000 * glimpse.points
