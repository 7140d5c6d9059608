"""The glimpse's per-point loop, compiled (numba, on first use, cached on disk).

LAPP evaluates its learned collision function at every voxel of the sampler's layers, about
177,000 configurations a plan, each reading 27 points in each of three thumbnails: as numpy
array operations that is ten passes over 4.8 million values and a gather per camera. Here
it is one pass. The arithmetic is the numpy version's, in float32 and in the same order, so
the colours are the same bits (`tests/lapp/test_glimpse_colours.py`).
"""

from __future__ import annotations

import numpy as np

from impact.robot.compiled import jit


@jit
def glimpse_colours(uvw, table, height, width, out):
    """out[n, m] = table[k]: k the thumbnail pixel (row-major) that point m's homogeneous
    pixel (u, v, w) = uvw[n, (m, M + m, 2 M + m)] falls in, or the last row of `table`
    (zeros) where the point is behind the camera or outside the picture. uvw (N, 3 M)
    float32; table (height * width + 1, 3) float32; out (N, M, 3) float32."""
    eps, one, zero = np.float32(1e-6), np.float32(1.0), np.float32(0.0)
    w, h = np.float32(width), np.float32(height)
    outside = height * width
    points = out.shape[1]
    for n in range(uvw.shape[0]):
        for m in range(points):
            d = uvw[n, 2 * points + m]
            ahead = d > eps
            reciprocal = one / (d if ahead else one)
            u = np.floor(uvw[n, m] * reciprocal)
            v = np.floor(uvw[n, points + m] * reciprocal)
            k = outside
            if ahead and u >= zero and u < w and v >= zero and v < h:
                k = np.int32(v * w + u)
            out[n, m, 0] = table[k, 0]
            out[n, m, 1] = table[k, 1]
            out[n, m, 2] = table[k, 2]


def warm() -> None:
    """Load (or compile) the kernel in this process: bench workers do it before they fork
    LAPP trials."""
    table, out = np.zeros((1, 3), np.float32), np.zeros((1, 1, 3), np.float32)
    glimpse_colours(np.zeros((1, 3), np.float32), table, 0, 0, out)
