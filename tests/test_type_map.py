"""The type map's study helpers (lines, boundary) and the figure on stand-in data (no run)."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from figures import style
from figures import type_map as F
from verification.studies import sweep as SW
from verification.studies import type_map as TM

H0 = np.array([2.0, 2.5, 3.0, 3.5])
D0 = np.array([1.1, 1.2, 1.3, 1.4])
TYPES = np.array([["none", "triangular", "uphill", "uphill"],
                  ["none", "none", "none", "none"],
                  ["triangular", "triangular", "triangular", "uphill"],
                  ["none", "triangular", "none", "uphill"]])
SPEED = np.array([[np.nan, 0.3, -0.1, -0.4], [np.nan] * 4, [0.5, 0.4, 0.2, -0.2],
                  [np.nan, 0.2, np.nan, -0.3]])


def _ds() -> xr.Dataset:
    codes = np.vectorize(SW.TYPES.index)(TYPES).astype(np.int8)[None]
    hs = np.broadcast_to((2.4 - 0.2 * (D0 - 1.1))[None, :, None], (1, 4, 4))
    hc = hs + 1.0
    dims = ("alpha", "delta0", "h0")
    ds = xr.Dataset({"type": (dims, codes), "uphill_edge_speed": (dims, SPEED[None]),
                     "h_s": (dims, hs), "h_c": (dims, hc)},
                    coords={"alpha": [0.15], "delta0": D0, "h0": H0},
                    attrs={"base": json.dumps({"dx": 1.0}), "code_version": "test"})
    return ds.assign(band_position=(ds.h0 - ds.h_s) / (ds.h_c - ds.h_s))


def test_lines_are_the_columns_and_rows():
    ls = TM.lines(_ds())
    assert [ln.axis for ln in ls].count("h0") == 4 and [ln.axis for ln in ls].count("delta0") == 4
    col = next(ln for ln in ls if ln.axis == "h0" and ln.fixed == 1.3)
    assert col.types == ("triangular",) * 3 + ("uphill",) and col.values == tuple(H0)


def test_boundary_is_last_triangular_below_first_uphill_with_the_speed_zero():
    bs = TM.boundary(_ds())
    assert [(b.delta0, b.h_lo, b.h_hi) for b in bs] == [(1.1, 2.5, 3.0), (1.3, 3.0, 3.5),
                                                        (1.4, 2.5, 3.5)]
    b = bs[0]
    assert b.h0 == 2.75 and b.uncertainty == 0.25
    assert np.isclose(b.h_speed, 2.5 + 0.5 * 0.3 / 0.4)  # 0.3 -> -0.1 between 2.5 and 3.0
    assert np.isnan(bs[2].h_speed)  # the speed is missing where the point between is none


def test_draw_on_stand_in_data(tmp_path):
    fine = np.linspace(1.1, 1.4, 5)
    d = {"preset": "stand-in", "alpha": np.array([0.15]), "delta0": D0, "h0": H0,
         "types": TYPES[None], "band_delta": fine, "h_s": 2.4 - 0.2 * (fine - 1.1),
         "h_c": 3.4 - 0.2 * (fine - 1.1), "boundary": TM.boundary(_ds()), "dx": 1.0,
         "code_version": "test"}
    paths = style.save(F.draw(d), tmp_path, "type-map")
    assert [p.suffix for p in paths] == [".png", ".pdf"] and all(p.stat().st_size for p in paths)


def test_whole_layer_marks_the_points_all_in_motion():
    af = np.zeros((1, 4, 4))
    af[0, 0, 3], af[0, 2, 3] = 1.0, TM.WHOLE_LAYER - 0.01
    ds = _ds().assign(active_fraction=(("alpha", "delta0", "h0"), af))
    assert TM.whole_layer(ds).sum() == 1 and TM.whole_layer(ds)[0, 0, 3]
