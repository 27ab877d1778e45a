"""The opening-angle study's functions (verification/studies/opening_angle.py) on synthetic
diagnostic rows and one tiny run: the travel readings and their cuts, the growth angle of a
wedge, the settled criterion, the laws' fits, the specs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from verification.studies import opening_angle as OA
from verification.studies import runs as R

X_T, LX, LY = 100.0, 1000.0, 400.0


def _rows(psi_deg, s_max: float = 800.0, ds: float = 10.0, w0: float = 12.0) -> list[dict]:
    """Rows of a trace widening as W = w0 + 2 s tan(psi(s)/2) (psi a number or a function
    of the travel s), W rounded to cells as the diagnostics count it."""
    out = []
    for k, s in enumerate(np.arange(0.0, s_max + 1e-9, ds)):
        p = psi_deg(s) if callable(psi_deg) else psi_deg
        w = w0 + 2 * s * math.tan(math.radians(p) / 2)
        out.append({"t": 2.0 * k, "lower_edge": X_T + s, "trace_width": float(round(w)),
                    "y_extent": w + 20.0, "psi_deg": p + 1.0, "psi_se_deg": 0.1,
                    "psi_curvature_deg": -2.0, "front_thickness": 5.0})
    return out


def test_usable_rows_cut_at_the_outflow_and_the_y_boundary():
    rows = _rows(20.0, s_max=1000.0)
    r = OA.usable_rows(rows, X_T, LX, LY)
    assert r.travel[-1] < LX - OA.OUTFLOW_MARGIN - X_T
    assert np.allclose(r.psi_front, r.psi_fit - 1.0)  # psi + curvature / 2
    narrow = OA.usable_rows(rows, X_T, LX, 120.0)  # y extent reaches Ly - 2 Y_MARGIN
    assert narrow.travel[-1] < r.travel[-1]
    assert np.all(narrow.width + 20.0 < 120.0 - 2 * OA.Y_MARGIN)
    # rows without a front, or with a front that does not move, are left out
    rows[3]["lower_edge"] = None
    rows[5]["lower_edge"] = rows[4]["lower_edge"]
    assert OA.usable_rows(rows, X_T, LX, LY).travel.size == r.travel.size - 2


@pytest.mark.parametrize("psi", [8.0, 20.0, 35.0])
def test_growth_angle_of_a_wedge(psi):
    r = OA.usable_rows(_rows(psi), X_T, LX, 2000.0)  # wide: no y cut
    g = OA.growth_angle(r.travel, r.width, 500.0, 650.0)
    assert g.psi_deg == pytest.approx(psi, abs=max(3 * g.se_deg, 0.2))
    assert g.n == 16 and OA.growth_angle(r.travel, r.width, 500.0, 520.0) is None


def test_settled_on_a_wedge_not_on_a_widening_opening():
    wedge = OA.settling(OA.usable_rows(_rows(20.0), X_T, LX, LY), resolution_error=0.6)
    assert wedge.settled and wedge.psi_deg == pytest.approx(20.0, abs=0.3)
    assert wedge.last.hi == pytest.approx(wedge.travel_max)
    assert wedge.previous.hi == pytest.approx(wedge.last.lo)
    # psi still growing with travel by 2 deg per window: not settled
    growing = OA.settling(OA.usable_rows(_rows(lambda s: 10.0 + s / 75.0), X_T, LX, LY),
                          resolution_error=0.6)
    assert not growing.settled and growing.change > growing.error
    # too short a run: no windows, not settled
    short = OA.settling(OA.usable_rows(_rows(20.0, s_max=100.0), X_T, LX, LY), 0.6)
    assert short.last is None and not short.settled and short.psi_deg is None


def test_growth_profile_follows_travel():
    prof = OA.growth_profile(OA.usable_rows(_rows(lambda s: 10.0 + s / 75.0), X_T, LX, LY))
    psis = [g.psi_deg for g in prof]
    assert len(psis) >= 5 and all(b > a for a, b in zip(psis, psis[1:], strict=False))


def test_fit_laws_recover_a_linear_and_a_power_law():
    x = np.array([1.1, 1.14, 1.18, 1.22, 1.26])
    err = np.full(x.size, 0.5)
    lin = OA.fit_laws(x, 5.0 + 40.0 * (x - 1.1), err, 1.0)
    assert lin["linear"]["b"] == pytest.approx(40.0) and lin["linear"]["within_errors"]
    assert lin["linear"]["b_se"] == pytest.approx(0.5 / math.sqrt(np.sum((x - x.mean()) ** 2)))
    assert not lin["constant"]["within_errors"]
    y = 30.0 * (x - 1.06) ** 0.5
    pw = OA.fit_laws(x, y, err, 1.06)["power"]
    assert pw["c"] == pytest.approx(30.0, rel=1e-4) and pw["p_exp"] == pytest.approx(0.5, rel=1e-4)
    assert pw["within_errors"] and pw["chi2"] == pytest.approx(0.0, abs=1e-8)
    flat = OA.fit_laws(x, np.full(x.size, 12.0), err, 1.0)
    assert flat["constant"]["within_errors"] and flat["constant"]["value"] == pytest.approx(12.0)


def test_trigger_agreement_within_combined_errors():
    def r(psi, settled=True):
        return {"psi_deg": psi, "psi_error": 0.5, "settled": settled, "kind": "triangular"}

    ok = OA.trigger_agreement([r(12.0), r(12.5), r(11.8), r(30.0, settled=False)])
    assert ok["agree"] and ok["n_settled"] == 3 and ok["spread"] == pytest.approx(0.7)
    assert not OA.trigger_agreement([r(12.0), r(13.0)])["agree"]  # 1.0 > 0.71
    assert not OA.trigger_agreement([r(12.0)])["agree"]            # nothing to compare


def test_specs_place_the_trigger_and_the_band_line():
    for var in ("quick", "full"):
        fam = OA.study_specs(var)
        names = [s.name for v in fam.values() for s in v]
        assert len(set(names)) == len(names) - 1  # point A's line-trigger run is shared
        for s in fam["band"]:
            p = s.params
            assert OA.band_position(p.delta0, p.h0) == pytest.approx(OA.Q_BAND, abs=1e-4)
        p = fam["h0"][0].params
        assert R.trigger_xy(p)[0] == pytest.approx(OA.TRIGGER_X)
        assert (p.Lx, p.Ly) == OA.DOMAIN[var] and p.dx == OA.DX
        assert {(s.params.trigger.a0, s.params.trigger.width) for s in fam["trigger"]} == set(
            OA.TRIGGERS[var])


def test_tiny_run_gives_readings(tmp_path, monkeypatch):
    """A tiny run (80 x 64, dx = 1, to t = 30, one numba thread) through the cache: the rows
    are read along the travel and a Reading is built (too short to settle)."""
    import numba

    from numerics import avalanche as av

    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        p = av.AvalancheParams(alpha=0.15, beta=0.25, delta0=1.22, h0=3.0, Lx=80.0, Ly=64.0,
                               nx=80, ny=64, trigger=av.TriggerSpec(x0_frac=0.25),
                               check_band=False)
        run = R.run(R.RunSpec("tiny-psi", p, 30.0, (), 5.0), progress=False)
    finally:
        numba.set_num_threads(n)
    rows = OA.rows_of(run)
    assert rows.travel.size >= 2 and np.all(np.diff(rows.travel) > 0)
    rd = OA.reading(run, resolution_error=0.6, kind="triangular")
    assert not rd.settle.settled and rd.as_dict()["travel_max"] == pytest.approx(
        rows.travel[-1])


def test_figure_draws_stand_in_data(tmp_path):
    """The opening-angle figure on stand-in numbers (no run): both panels, the laws."""
    from figures import opening_angle as FO
    from figures import style

    x = np.array([1.14, 1.18, 1.22, 1.26])
    laws = OA.fit_laws(x, 5.0 + 40.0 * (x - 1.1), np.full(4, 0.5), 1.064)
    prof = {"a0": 1.0, "width": 5.0, "settled": True, "travel": [300.0, 350.0, 400.0],
            "psi": [14.0, 14.5, 14.6], "se": [0.3, 0.3, 0.3]}
    line = [{"delta0": float(d), "h0": 3.0, "kind": "triangular", "psi": 5.0 + 40 * (d - 1.1),
             "err": 0.5, "settled": d != 1.26} for d in x]
    d = {"variant": "stand-in", "domain": (1000.0, 400.0), "window": OA.WINDOW,
         "resolution_error": 0.6, "q": OA.Q_BAND, "triggers": [prof, {**prof, "a0": 2.0}],
         "h0_line": line, "band_line": line[:2], "laws": {"h0": laws, "band": {"n": 2}},
         "band": (1.064, 1.274)}
    paths = style.save(FO.draw(d), tmp_path, "opening-angle")
    assert [p.suffix for p in paths] == [".png", ".pdf"] and all(p.stat().st_size for p in paths)
