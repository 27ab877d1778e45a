"""Falsifiers of the opening-angle claim (verification/claims/avalanches.py, section
"opening-angle"): stand-in readings of the long-domain study (no A-h run) drive the judgement
to every verdict its logic allows (settled psi, trigger independence, a resolved monotone
psi(delta0), the band line's trend)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from verification.claims import avalanches as C
from verification.studies import opening_angle as OA

BAND = (1.0639, 1.2742)  # delta0 band at h0 = 3 (theory)
DELTAS = (1.14, 1.16, 1.18, 1.2, 1.22, 1.24, 1.26)


def _r(delta0: float, psi: float | None, settled: bool = True, kind: str = "triangular",
       err: float = 0.8, a0: float = 1.0, width: float = 15.0, h0: float = 3.0) -> dict:
    return {"delta0": delta0, "h0": h0, "a0": a0, "width": width, "band_position": 0.4,
            "kind": kind, "travel_max": 850.0, "psi_deg": psi, "psi_error": err,
            "psi_prev_deg": None if psi is None else psi + (0.2 if settled else 3.0),
            "change": -0.2 if settled else -3.0, "settle_error": 1.0, "settled": settled,
            "psi_fit_last": psi, "psi_fit_change": 1.0, "psi_front_last": psi,
            "thickness_last": 12.0, "speed_last": 2.0, "psi_active_deg": psi,
            "psi_active_settled": settled}


def _law(d: float) -> float:
    return 8.0 + 60.0 * (d - 1.14)  # a resolved increase: 8 -> 15.2 deg


RESOLUTION = {"dx": [1.0, 0.5, 1 / 3], "psi": [11.4, 11.0, 10.8], "psi_fit": [13.5, 13.6, 13.4],
              "error": 0.6, "fit_error": 0.16, "travel": [150.0, 280.0]}
GOOD = C.OpeningAngleMeasurement(
    h0_line=tuple(_r(d, _law(d)) for d in DELTAS),
    band_line=tuple(_r(d, _law(d), h0=3.5 - 2 * (d - 1.1)) for d in (1.1, 1.14, 1.18, 1.22)),
    triggers=(_r(1.2, 11.9, a0=1.0, width=5.0), _r(1.2, 12.3, a0=2.0, width=5.0),
              _r(1.2, 12.2, a0=1.0, width=15.0)),
    resolution=RESOLUTION, band=BAND, variant="full", domain=(1000.0, 400.0),
    old={"verdict": "refined", "delta0": [1.2, 1.21, 1.22], "psi_deg": [13.5, 18.0, 22.5],
         "error": 0.16, "n_triangular": 12})


def test_settled_resolved_increasing_confirmed(falsify):
    out = falsify(C.judge_opening_angle(GOOD))
    dep = out.evidence["dependence"]
    assert dep["laws"]["linear"]["b"] == pytest.approx(60.0, rel=1e-6)
    assert dep["laws"]["linear"]["within_errors"] and dep["resolved"] and dep["monotone"]
    assert out.within_tolerance  # the old criterion's verdict: the stand-in's own, not re-asserted


def test_not_settled_anywhere_refuted(falsify):
    rows = tuple(_r(r["delta0"], r["psi_deg"], settled=False) for r in GOOD.h0_line)
    out = falsify(C.judge_opening_angle(replace(GOOD, h0_line=rows)))
    assert out.evidence["dependence"]["n"] == 0 and out.error is None


def test_constant_within_error_refuted(falsify):
    rows = tuple(_r(d, 13.0 + 0.1 * (-1) ** k) for k, d in enumerate(DELTAS))
    out = falsify(C.judge_opening_angle(replace(GOOD, h0_line=rows)))
    assert out.evidence["dependence"]["flat"]


def test_triggers_disagree_refined(falsify):
    trig = GOOD.triggers[:2] + (_r(1.2, 16.0, a0=1.0, width=15.0),)
    out = falsify(C.judge_opening_angle(replace(GOOD, triggers=trig)))
    assert not out.evidence["trigger_agreement"]["agree"]


def test_settled_on_too_few_refined(falsify):
    rows = tuple(_r(r["delta0"], r["psi_deg"], settled=r["delta0"] in (1.2, 1.26))
                 for r in GOOD.h0_line)
    out = falsify(C.judge_opening_angle(replace(GOOD, h0_line=rows)))
    assert out.evidence["coverage"] == pytest.approx(2 / 7)


def test_not_monotone_refined(falsify):
    rows = tuple(_r(d, _law(d) - (6.0 if d == 1.22 else 0.0)) for d in DELTAS)
    out = falsify(C.judge_opening_angle(replace(GOOD, h0_line=rows)))
    assert not out.evidence["dependence"]["monotone"]


def test_band_line_opposite_refined(falsify):
    band = tuple(_r(r["delta0"], 30.0 - r["psi_deg"], h0=r["h0"]) for r in GOOD.band_line)
    out = falsify(C.judge_opening_angle(replace(GOOD, band_line=band)))
    assert out.evidence["band_dependence"]["sign"] == -1


def test_uphill_and_outside_band_do_not_count():
    """Readings of another type, or outside the delta0 band, are not among the settled."""
    rows = GOOD.h0_line + (_r(1.27, 40.0, kind="uphill"), _r(1.3, 2.0))
    out = C.judge_opening_angle(replace(GOOD, h0_line=rows))
    assert out.evidence["dependence"]["n"] == len(DELTAS) and out.verdict == "confirmed"


def test_stand_in_rows_have_the_study_keys():
    """The stand-ins carry what OA.Reading.as_dict gives (the judgement reads those keys)."""
    g = OA.Growth(12.0, 0.3, 0.0, 150.0, 20)
    st = OA.Settling(g, g, 0.6, 300.0)
    reading = OA.Reading(1.2, 3.0, 1.0, 15.0, 0.41, "triangular", st, 13.0, 0.5, 12.0)
    assert set(reading.as_dict()) == set(_r(1.2, 12.0))
