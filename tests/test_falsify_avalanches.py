"""Falsifiers of the avalanche claims (verification/claims/avalanches.py): stand-in
measurements (no A-h run) drive each judgement to every verdict its logic allows. The
stand-ins start from the values the paper runs gave (README, the report's evidence, the
exploratory spreading runs of the module docstring) and change what a different outcome of
the simulation would change."""

from __future__ import annotations

from dataclasses import replace

import pytest

from verification.claims import avalanches as C
from verification.studies import specs as S

H_S_A, H_S_B = 2.6415233886789555, 2.981844184268287  # theory.existence_limit(1.2 / 1.07)


def _spreads(h_s: float, fine: tuple[float, ...], coarse: tuple[float, ...]):
    return tuple(S.Spreading(dx, e, 4.5, 42.0, 2 * dx, e2, S.SUB_HS_FACTOR * h_s, h_s,
                             (40.0, 40.0), S.SPREAD_T_END)
                 for dx, e, e2 in zip(S.PAPER_DXS, fine, coarse, strict=True))


BOX = {"dx": 1.0, "box": [40.0, 40.0], "box_large": [80.0, 80.0], "excursion": 0.924,
       "excursion_large": 0.924, "difference": 7e-8, "resolution_error": 0.236}
BOUNDARY = {"dx": 0.5, "long_domain": [600.0, 200.0], "domain": [400.0, 200.0],
            "first_difference_t": 240.0, "rows": []}

#: point A today: downhill-only type at every dx, the upper edge 1.61 / 1.70 / 1.71 uphill
#: early on, the trigger alone below h_s spreads 0.92 / 0.95 / 0.96 (margins ~1.16 / 0.98 /
#: 0.98), a straight-edged trace at rest below h0
TRI_TODAY = C.TriangularMeasurement(
    dxs=S.PAPER_DXS, kinds=("triangular",) * 3, kinds_5cells=("triangular",) * 3,
    kinds_width=("triangular",) * 3, excursions=(1.61, 1.70, 1.71),
    excursion_times=(10.0, 10.0, 10.0),
    spreads=_spreads(H_S_A, (0.924, 0.954, 0.960), (0.688, 0.924, 0.943)),
    margins_5cells=tuple(5 * dx for dx in S.PAPER_DXS), margins_width=(5.0, 5.0, 5.0),
    h0=3.0, h_min=1.86, straight=True, psi_travel_deg=13.4, psi_travel_t=180.0,
    psi_curvature_deg=1.2, trace_active_fraction=0.05, upper_edge_start=90.1,
    upper_speed_late=0.35, outflow_t=230.0, boundary=BOUNDARY, spread_box=BOX)


def test_triangular_today_beyond_spreading_refined(falsify):
    out = falsify(C.judge_triangular(TRI_TODAY))
    # the binding dx is dx = 1/3 (1.71 / 0.977), and error > tolerance: the test failed
    assert out.error == 1.71 and out.tolerance == pytest.approx(0.960 + 0.017)
    assert out.passed is False


def test_triangular_verdict_under_each_margin():
    """The note's verdicts under the criteria of the history: 5 cells (1.71 > 5/3 at dx = 1/3:
    refined), the trigger width (within: confirmed), the measured spreading (refined)."""
    v = C.judge_triangular(TRI_TODAY).evidence["verdicts"]
    assert v == {"measured": "refined", "5 cells": "refined", "trigger width": "confirmed"}


def test_triangular_within_spreading_confirmed(falsify):
    out = falsify(C.judge_triangular(replace(TRI_TODAY, excursions=(0.8, 0.9, 0.95))))
    assert out.passed is True


def test_triangular_curved_trace_refined(falsify):
    m = replace(TRI_TODAY, excursions=(0.8, 0.9, 0.95), straight=False,
                psi_curvature_deg=12.0)
    falsify(C.judge_triangular(m))


def test_triangular_uphill_at_one_dx_refuted(falsify):
    falsify(C.judge_triangular(replace(TRI_TODAY,
                                       kinds=("triangular", "triangular", "uphill"))))


def test_triangular_no_avalanche_refuted(falsify):
    falsify(C.judge_triangular(replace(TRI_TODAY, kinds=("none",) * 3)))


#: point B today: uphill at every dx, the whole zone moving, no secondary avalanche, one
#: island at rest in the wake
UP_TODAY = C.UphillMeasurement(
    dxs=S.PAPER_DXS, kinds=("uphill",) * 3, kinds_5cells=("uphill",) * 3,
    spreads=_spreads(H_S_B, (0.779, 0.80, 0.81), (0.610, 0.779, 0.79)),
    margins_5cells=tuple(5 * dx for dx in S.PAPER_DXS), moving_fractions=(0.99, 0.99, 0.99),
    secondaries=(0, 0, 0), islands=(1, 1, 1), island_area_end=300.0, x_trigger=100.0,
    upper_edge_start=90.1, upper_edge_end=20.0, upper_speed_late=-0.45, t_end=180.0,
    outflow_t=140.0, boundary=BOUNDARY, spread_box=BOX)


def test_uphill_today_no_secondary_refined(falsify):
    out = falsify(C.judge_uphill(UP_TODAY))
    assert out.passed is True  # the zone moves: only the secondary avalanche is missing


def test_uphill_with_secondary_confirmed(falsify):
    falsify(C.judge_uphill(replace(UP_TODAY, secondaries=(0, 2, 1))))


def test_uphill_zone_partly_at_rest_refined(falsify):
    out = falsify(C.judge_uphill(replace(UP_TODAY, secondaries=(0, 2, 1),
                                         moving_fractions=(0.99, 0.7, 0.99))))
    assert out.passed is False and out.error == pytest.approx(0.3)


def test_uphill_downhill_only_refuted(falsify):
    falsify(C.judge_uphill(replace(UP_TODAY, kinds=("uphill", "triangular", "triangular"))))


#: front thickening today: a pile-up of several h0 at both points, at the leading edge
FRONT_A = C.PointFront("A", 3.0, S.PAPER_DXS, (5.62, 5.89, 5.97), (3.0, 3.2, 3.3),
                       (2.0, 1.8, 1.7), (150.0, 160.0, 165.0), 180.0)
FRONT_B = C.PointFront("B", 5.5, S.PAPER_DXS, (12.0, 13.1, 13.5), (8.0, 8.5, 8.8),
                       (3.0, 2.7, 2.6), (230.0, 240.0, 245.0), 110.0)
FRONT_TODAY = C.FrontMeasurement((FRONT_A, FRONT_B))


def test_front_today_both_points_confirmed(falsify):
    out = falsify(C.judge_front_thickening(FRONT_TODAY))
    # B binds: |13.5 - 13.1| / (1.5^0.5 - 1) = 1.78 against 13.5
    assert out.error == pytest.approx(0.4 / (1.5**0.5 - 1)) and out.tolerance == 13.5


def test_front_one_point_below_resolution_refined(falsify):
    b = replace(FRONT_B, thickness=(0.1, 2.0, 0.3))  # 0.3 above h0, uncertain by 7.6
    out = falsify(C.judge_front_thickening(replace(FRONT_TODAY, points=(FRONT_A, b))))
    assert out.passed is False


def test_front_thickest_behind_the_front_refined(falsify):
    a = replace(FRONT_A, gap=(60.0, 62.0, 63.0))  # the hump sits 40 % of the length back
    falsify(C.judge_front_thickening(replace(FRONT_TODAY, points=(a, FRONT_B))))


def test_front_no_thickening_refuted(falsify):
    flat = {"thickness": (-0.01, -0.02, -0.02), "min_after": (-0.05, -0.04, -0.04)}
    m = C.FrontMeasurement((replace(FRONT_A, **flat), replace(FRONT_B, **flat)))
    out = falsify(C.judge_front_thickening(m))
    assert out.passed is False


def _sweep(*runs: tuple[str, float]) -> tuple:
    return tuple((k, pos, 1.0 + pos, 5.0) for k, pos in runs)


#: today: triangular nearest h_s in all three sweeps, uphill ones only at alpha = 0.05
#: (band positions >= 0.82)
TT_TODAY = C.TransitionMeasurement({
    "delta (alpha 0.15, h0 3)": _sweep(("none", 0.05), ("triangular", 0.2),
                                       ("triangular", 0.6), ("triangular", 1.1)),
    "h0 (alpha 0.15, delta0 1.2)": _sweep(("none", 0.0), ("triangular", 0.3),
                                          ("triangular", 0.9)),
    "h0 (alpha 0.05, delta0 1.07)": _sweep(("triangular", 0.1), ("triangular", 0.5),
                                           ("uphill", 0.82), ("uphill", 0.95)),
})


def test_type_transition_today_uphill_missing_at_alpha_015_refined(falsify):
    out = falsify(C.judge_type_transition(TT_TODAY))
    assert out.error is None and out.tolerance is None  # categorical


def test_type_transition_uphill_in_every_sweep_confirmed(falsify):
    s = dict(TT_TODAY.sweeps)
    s["delta (alpha 0.15, h0 3)"] = _sweep(("triangular", 0.2), ("uphill", 0.9))
    s["h0 (alpha 0.15, delta0 1.2)"] = _sweep(("triangular", 0.3), ("uphill", 0.95))
    falsify(C.judge_type_transition(C.TransitionMeasurement(s)))


def test_type_transition_uphill_nearest_h_s_refuted(falsify):
    s = dict(TT_TODAY.sweeps)
    s["h0 (alpha 0.05, delta0 1.07)"] = _sweep(("uphill", 0.1), ("triangular", 0.5))
    falsify(C.judge_type_transition(C.TransitionMeasurement(s)))


def test_type_transition_uphill_below_triangular_refuted(falsify):
    s = dict(TT_TODAY.sweeps)
    s["h0 (alpha 0.05, delta0 1.07)"] = _sweep(("triangular", 0.1), ("uphill", 0.4),
                                               ("triangular", 0.6), ("uphill", 0.9))
    falsify(C.judge_type_transition(C.TransitionMeasurement(s)))
