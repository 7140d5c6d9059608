"""A written capture reads back as the observation it came from."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from impact.capture.writer import CaptureNoise, noisy_depth
from impact.perception.captures import TABLE_LABEL, read_capture


def test_vlm_camera_comes_first_and_labels_are_the_objects(capture_copy: Path) -> None:
    cams = json.loads((capture_copy / "cameras.json").read_text())
    cams["vlm_camera"] = "left"
    (capture_copy / "cameras.json").write_text(json.dumps(cams))
    capture = read_capture(capture_copy)
    assert capture.observation.front.name == "left"
    names = tuple(o.name for o in capture.objects)
    assert capture.observation.object_names == names
    assert all(f.labels == (*names, TABLE_LABEL) for f in capture.observation.frames)
    assert capture.target == "paper_cup"


def test_depth_npy_and_png_read_the_same(capture_copy: Path) -> None:
    png = read_capture(capture_copy).observation.frame("front").depth
    np.save(capture_copy / "front" / "depth.npy", png)
    (capture_copy / "front" / "depth.png").unlink()
    npy = read_capture(capture_copy).observation.frame("front").depth
    np.testing.assert_array_equal(np.isnan(png), np.isnan(npy))
    np.testing.assert_allclose(png[~np.isnan(png)], npy[~np.isnan(npy)])


def test_holes_are_reported_per_camera(clean_capture: Path, noisy_capture: Path) -> None:
    clean, noisy = read_capture(clean_capture), read_capture(noisy_capture)
    for name, share in clean.hole_share.items():
        # 5% of the valid pixels become holes on top of what never had depth (the sky).
        expected = share + 0.05 * (1 - share)
        assert abs(noisy.hole_share[name] - expected) < 2e-3
    assert len(noisy.warnings) == 3 and all("no depth" in w for w in noisy.warnings)


def test_noise_is_seeded_and_only_on_valid_pixels() -> None:
    depth = np.full((20, 30), 0.8, dtype=np.float32)
    depth[:5] = np.nan
    noise = CaptureNoise(depth_noise_mm=2.0, holes=0.1)
    a = noisy_depth(depth, noise, np.random.default_rng(4))
    b = noisy_depth(depth, noise, np.random.default_rng(4))
    np.testing.assert_array_equal(a, b)
    assert np.isnan(a[:5]).all()
    assert np.isnan(a[5:]).sum() == round(0.1 * depth[5:].size)
    assert 0.001 < np.nanstd(a[5:]) < 0.003


def test_the_shipped_example_reads_and_plans(tmp_path: Path) -> None:
    from impact.capture.plan import plan_from_captures

    example = Path(__file__).parents[2] / "examples" / "captures" / "walled_cup"
    capture = read_capture(example)
    assert [f.name for f in capture.observation.frames] == ["front", "left"]
    result = plan_from_captures(example, tmp_path, costs="objects")
    assert result.found
    # the cup is lower than the raised travel height: the plan passes over the bag of chips
    # at 0.10 m and comes straight down to the cup at the end (the checked last descent)
    zs = [round(p.z, 3) for p in result.trajectory.points]
    assert 0.10 in zs and zs[-1] < 0.10
    assert not any(p.kind == "push" for p in result.primitives)
