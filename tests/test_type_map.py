"""The type-map figure's data helpers on stand-in types (no sweep run)."""

from __future__ import annotations

import numpy as np

from figures import type_map as TM


def test_boundary_is_the_first_triangular_to_uphill_step():
    h0 = np.array([2.0, 2.5, 3.0, 3.5])
    types = np.array([["none", "triangular", "uphill", "uphill"],
                      ["none", "none", "none", "none"],
                      ["triangular", "triangular", "triangular", "uphill"],
                      ["uphill", "triangular", "uphill", "uphill"]])
    assert TM.boundary(types, h0) == [(0, 2.75, 0.25), (2, 3.25, 0.25), (3, 2.75, 0.25)]


def test_draw_on_stand_in_data(tmp_path):
    from figures import style

    d0, h0 = np.array([1.1, 1.2]), np.array([2.5, 3.0, 3.5])
    types = np.array([["none", "triangular", "uphill"], ["triangular", "uphill", "uphill"]])
    fine = np.linspace(1.1, 1.2, 5)
    d = {"preset": "stand-in", "delta0": d0, "h0": h0, "types": types, "band_delta": fine,
         "h_s": 2.9 - fine + 1.1, "h_c": 5.0 - fine, "boundary": TM.boundary(types, h0),
         "alpha": 0.15, "dx": 1.0, "code_version": "test"}
    paths = style.save(TM.draw(d), tmp_path, "type-map")
    assert [p.suffix for p in paths] == [".png", ".pdf"] and all(p.stat().st_size for p in paths)
