"""The resolution study (verification.studies.resolution) on short 1D problems and the figure
``avalanche-resolution`` from stand-in tables: the common window, the limits, the slope
coupling with and without the slope over a length."""

from __future__ import annotations

import math

import numpy as np
import pytest

from numerics import avalanche as av
from verification.studies import resolution as RS

DXS = (1.0, 0.5, 0.25)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))


def test_tables_in_1d(cache):
    paper = RS.table_1d("A", None, DXS)
    control = RS.table_1d("A", 0.0, DXS)
    smooth = RS.table_1d("A", None, DXS, ell=2.0)
    for t in (paper, control, smooth):
        assert t.dxs == DXS and len(t.kinds) == 3 and set(t.values) == set(RS.QUANTITIES_1D)
        assert t.window[1] <= 200 and all(len(v) == 3 for v in t.values.values())
    # the slope coupling at the shock grows as dx shrinks with the local slope, not without
    # beta, and the slope over 2 = 4 dx at dx = 1/2 .. bounds it
    assert paper.delta_front[2] > 1.5 * paper.delta_front[1] > 1.5 * 1.2
    assert control.delta_front == pytest.approx((1.2, 1.2, 1.2))
    assert RS.params_1d("A", 1.0, None, 2.0) == RS.params_1d("A", 1.0)  # ell = 2 dx: local
    assert smooth.delta_front[2] < paper.delta_front[2]
    lim = paper.limits["front_speed"]
    assert lim is not None and lim["dxs"] == list(DXS)
    assert paper.label == "1D A, beta = 0.25" and smooth.label.endswith("ell = 2")


def test_delta_front_against_a_linear_surface():
    """A surface falling by 0.5 per unit length: delta = delta0 + beta 0.5 whichever slope."""
    p = av.AvalancheParams.point_A(Lx=40.0, nx=80, ny=4, Ly=2.0, check_band=False)
    h = 30.0 - 0.5 * p.x()
    for ell in (0.0, 3.3):
        q = av.AvalancheParams.point_A(Lx=40.0, nx=80, ny=4, Ly=2.0, check_band=False,
                                       slope_length=ell)
        assert RS.delta_front(h, q) == pytest.approx(1.2 + 0.25 * 0.5, rel=1e-12)


def _stand_in() -> dict:
    def table(dim, pt, beta, dxs, ell=0.0):
        qs = RS.QUANTITIES_1D if dim == "1D" else RS.QUANTITIES_2D
        vals = {q: [1.0 + 0.1 * dx for dx in dxs] for q in qs}
        lim = {q: {"order": 1.0, "limit": 1.0, "error": 0.01} for q in qs}
        return {"dim": dim, "point": pt, "beta": beta, "dxs": list(dxs), "values": vals,
                "limits": lim, "delta_front": [1.5 + 1 / dx for dx in dxs],
                "window": [1.0, 2.0], "slope_length": ell, "kinds": ["triangular"] * len(dxs)}
    tabs = []
    for pt in RS.POINTS:
        tabs += [table("1D", pt, 0.25, RS.DXS_1D["quick"]), table("1D", pt, 0.0,
                 RS.DXS_1D["quick"]), table("1D", pt, 0.25, RS.DXS_1D["quick"], 1.0),
                 table("2D", pt, 0.25, RS.DXS_2D["quick"])]
    return {"variant": "quick", "paper_dx": 1 / 3, "tables": tabs}


def test_figure_from_stand_in_tables(tmp_path):
    from figures import resolution as F
    from figures import style

    fig = F.draw(_stand_in())
    paths = style.save(fig, tmp_path, "avalanche-resolution")
    assert [p.suffix for p in paths] == [".png", ".pdf"] and all(p.stat().st_size for p in paths)
    assert math.isfinite(np.mean(_stand_in()["tables"][0]["delta_front"]))
