"""The glimpse's compiled colour loop against the numpy form it replaced, bit for bit."""

from __future__ import annotations

import numpy as np

from impact.lapp.glimpse import default_glimpse


def _numpy_colours(glimpse, thumbnail, configs, camera):
    """`Glimpse._colours` as numpy array operations (its form before it was compiled)."""
    h, w = thumbnail.shape[:2]
    hu, hv, depth = glimpse._uvw(configs, camera, np.float32)
    ahead = depth > 1e-6
    reciprocal = np.float32(1.0) / np.where(ahead, depth, np.float32(1.0))
    u, v = np.floor(hu * reciprocal), np.floor(hv * reciprocal)
    inside = ahead & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    index = np.where(inside, v * w + u, h * w).astype(np.int32)
    table = np.zeros((h * w + 1, 3), dtype=np.float32)
    table[: h * w] = thumbnail.reshape(h * w, 3).astype(np.float32) / np.float32(255.0) - 0.5
    return table[index]


def test_compiled_colours_are_the_numpy_colours_bit_for_bit():
    """Tool configurations over the workspace and far outside it (points behind a camera,
    off every picture), every camera: the same float32 colours, and both kinds of point
    occur."""
    glimpse = default_glimpse()
    rng = np.random.default_rng(4)
    pictures = rng.integers(0, 256, (glimpse.cameras, 120, 160, 3), dtype=np.uint8)
    n = 20000
    configs = np.column_stack(
        [
            rng.uniform(-1.5, 2.5, n),
            rng.uniform(-2.0, 2.0, n),
            rng.uniform(-0.5, 2.5, n),
            rng.uniform(-4.0, 4.0, n),
        ]
    ).astype(np.float32)
    for camera in range(glimpse.cameras):
        got = glimpse._colours(pictures[camera], configs, camera)
        want = _numpy_colours(glimpse, pictures[camera], configs, camera)
        assert got.dtype == want.dtype == np.float32 and got.shape == want.shape
        assert got.tobytes() == want.tobytes()
        outside = (want == 0.0).all(axis=-1)
        assert 0.05 < outside.mean() < 0.95
