"""The disk cache of arm fields: what is read back is what was computed, and a corrupt
file is computed again, never trusted."""

from __future__ import annotations

import numpy as np

from impact.robot import field_cache
from impact.robot.occupancy import _computed_field

Z_CELLS, CELL = 6, 0.02  # a coarse grid: one height of it computes in well under a second


def fresh_level(monkeypatch, tmp_path):
    monkeypatch.setenv("IMPACT_CACHE_DIR", str(tmp_path))
    return field_cache.level.__wrapped__(Z_CELLS, CELL, _computed_field)


def test_fields_read_back_from_disk_equal_the_computed_ones(monkeypatch, tmp_path):
    computed = fresh_level(monkeypatch, tmp_path)
    (path,) = (tmp_path / "arm").rglob("*.npz")
    read = field_cache.level.__wrapped__(Z_CELLS, CELL, lambda *a: 1 / 0)  # must not compute
    assert read.keys() == computed.keys()
    assert any(f.reachable for f in computed.values())
    for k, f in computed.items():
        g = read[k]
        assert (f.d_cells == g.d_cells).all() and (f.l_cells == g.l_cells).all()
        assert (f.under_m == g.under_m).all()
    assert path.name == f"cell{CELL * 1000:.3f}mm_z{Z_CELLS}.npz"


def test_a_corrupt_cache_file_is_computed_again_and_replaced(monkeypatch, tmp_path):
    computed = fresh_level(monkeypatch, tmp_path)
    (path,) = (tmp_path / "arm").rglob("*.npz")
    path.write_bytes(b"PK\x03\x04 not a zip file at all")
    again = field_cache.level.__wrapped__(Z_CELLS, CELL, _computed_field)
    k = max(k for k, f in computed.items() if f.reachable)
    assert np.array_equal(again[k].under_m, computed[k].under_m)
    with np.load(path) as data:  # replaced by a readable file
        assert data["ends"][-1] == sum(f.under_m.size for f in computed.values())
