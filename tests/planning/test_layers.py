"""The sums under the gripper's kernels that the search layers are built from."""

from __future__ import annotations

import numpy as np
import pytest

from impact.planning.gripper import GripperFootprint, yaw_of_bin
from impact.planning.layers import _Correlator, _gripper_correlator


def _by_hand(layer: np.ndarray, kernel: np.ndarray, outside: float) -> np.ndarray:
    """Σ kernel[u, v] · layer[i + u - r, j + v - r], a kernel cell off the map reading
    `outside`, cell by cell."""
    r = kernel.shape[0] // 2
    nx, ny = layer.shape
    out = np.zeros((nx, ny))
    for i in range(nx):
        for j in range(ny):
            for u in range(kernel.shape[0]):
                for v in range(kernel.shape[1]):
                    a, b = i + u - r, j + v - r
                    on = 0 <= a < nx and 0 <= b < ny
                    out[i, j] += kernel[u, v] * (layer[a, b] if on else outside)
    return out


@pytest.mark.parametrize("outside", [0.0, 1.0])
def test_every_kernel_sums_as_the_cell_by_cell_definition(outside):
    """Asymmetric kernels of three sizes (the smaller ones sit in the middle of the common
    transform) over a random map: each of the batched sums is the direct sum."""
    rng = np.random.default_rng(3)
    layer = rng.uniform(0, 1, (9, 12)) * (rng.uniform(0, 1, (9, 12)) > 0.5)
    kernels = tuple((rng.uniform(0, 1, (n, n)) > 0.4).astype(float) for n in (3, 5, 7))
    correlator = _Correlator(layer.shape, kernels)
    got = correlator.apply(layer, outside)
    for g, k in zip(got, kernels, strict=True):
        assert np.allclose(g, _by_hand(layer, k, outside), atol=1e-12)
    # Asking for a subset gives those sums, in the order asked.
    sub = correlator.apply(layer, outside, [2, 0])
    assert np.array_equal(sub[0], got[2]) and np.array_equal(sub[1], got[0])


def test_a_single_cell_reads_the_kernel_mirrored_and_the_corner_counts_cells_off_the_map():
    """One cell at p: the sum at c is kernel[p - c + r] (an L-shaped kernel tells the
    orientation); on an empty map with cells off it counting 1, a 3 x 3 kernel at a corner
    has 5 cells off the map, at an edge 3, inside none."""
    kernel = np.zeros((3, 3))
    kernel[1, 1] = kernel[2, 1] = kernel[1, 2] = 1.0  # the centre, +x and +y
    layer = np.zeros((6, 6))
    layer[3, 3] = 1.0
    got = _Correlator(layer.shape, (kernel,)).apply(layer)[0]
    assert set(zip(*np.nonzero(got), strict=True)) == {(3, 3), (2, 3), (3, 2)}
    box = _Correlator((6, 6), (np.ones((3, 3)),)).apply(np.zeros((6, 6)), outside=1.0)[0]
    assert box[0, 0] == 5 and box[0, 3] == 3 and box[3, 3] == 0 and box[5, 5] == 5


def test_the_gripper_correlator_is_the_hand_then_the_fingers_per_yaw_bin():
    """Indices 0..bins-1 are the hand's kernels, bins..2·bins-1 the fingers': one cell
    summed under each is that kernel's cell count."""
    gripper, bins, shape = GripperFootprint(), 12, (40, 40)
    correlator = _gripper_correlator(shape, gripper, 0.01, bins)
    layer = np.zeros(shape)
    layer[20, 20] = 1.0
    counts = [c.sum() for c in correlator.apply(layer)]
    for b in range(bins):
        yaw = yaw_of_bin(b, bins)
        assert counts[b] == pytest.approx(gripper.kernel(yaw, 0.01).sum())
        assert counts[bins + b] == pytest.approx(gripper.kernel(yaw, 0.01, fingers=True).sum())
    assert _gripper_correlator(shape, gripper, 0.01, bins) is correlator  # built once
