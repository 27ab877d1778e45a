"""Falsifiers of the avalanche claims (verification/claims/avalanches.py): stand-in
measurements (no A-h run) drive each judgement to every verdict its logic allows. The
stand-ins start from the values the paper runs gave (README, the report's evidence, the
exploratory spreading runs of the module docstring) and change what a different outcome of
the simulation would change."""

from __future__ import annotations

from dataclasses import replace

import pytest

from numerics.support import extrapolate
from verification.claims import avalanches as C
from verification.studies import specs as S
from verification.studies import type_map as TM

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
    assert out.within_tolerance is False


def test_triangular_verdict_under_each_margin():
    """The note's verdicts under the criteria of the history: 5 cells (1.71 > 5/3 at dx = 1/3:
    refined), the trigger width (within: confirmed), the measured spreading (refined)."""
    v = C.judge_triangular(TRI_TODAY).evidence["verdicts"]
    assert v == {"measured": "refined", "5 cells": "refined", "trigger width": "confirmed"}


def test_triangular_within_spreading_confirmed(falsify):
    out = falsify(C.judge_triangular(replace(TRI_TODAY, excursions=(0.8, 0.9, 0.95))))
    assert out.within_tolerance is True


def test_triangular_curved_trace_refined(falsify):
    m = replace(TRI_TODAY, excursions=(0.8, 0.9, 0.95), straight=False,
                psi_curvature_deg=12.0)
    falsify(C.judge_triangular(m))


def test_triangular_uphill_at_one_dx_refuted(falsify):
    falsify(C.judge_triangular(replace(TRI_TODAY,
                                       kinds=("triangular", "triangular", "uphill"))))


def test_triangular_trace_not_below_h0_refuted(falsify):
    """A downhill avalanche whose trace is not decreased (h_min = h0): the printed 'trace in
    which h is below h0' fails (before issue 21 this gave refined)."""
    falsify(C.judge_triangular(replace(TRI_TODAY, h_min=TRI_TODAY.h0)))


def test_triangular_no_avalanche_refuted(falsify):
    falsify(C.judge_triangular(replace(TRI_TODAY, kinds=("none",) * 3)))


#: front thickening today: a pile-up of several h0 at both points, at the leading edge; at
#: the fixed time (version 2) the values of the report's avalanche-resolution table
FRONT_A = C.PointFront("A", 3.0, S.PAPER_DXS, (5.62, 5.89, 5.97), (3.0, 3.2, 3.3),
                       (2.0, 1.8, 1.7), (150.0, 160.0, 165.0), 180.0,
                       (11.62, 12.29, 12.49), 200.0)
FRONT_B = C.PointFront("B", 5.5, S.PAPER_DXS, (12.0, 13.1, 13.5), (8.0, 8.5, 8.8),
                       (3.0, 2.7, 2.6), (230.0, 240.0, 245.0), 110.0,
                       (16.94, 16.98, 16.97), 100.0)
FRONT_TODAY = C.FrontMeasurement((FRONT_A, FRONT_B))


def test_front_today_both_points_confirmed(falsify):
    out = falsify(C.judge_front_thickening(FRONT_TODAY))
    # A binds: the observed-order step of (11.62, 12.29, 12.49) against 12.49 (B is flat:
    # its spread 0.04)
    lim = extrapolate(S.PAPER_DXS, FRONT_A.fixed)
    assert out.error == pytest.approx(lim.error) and out.tolerance == 12.49
    assert FRONT_B.fixed_error == pytest.approx(0.04)


def test_front_one_point_below_resolution_refined(falsify):
    b = replace(FRONT_B, fixed=(0.1, 0.25, 0.3))  # 0.3 above h0 by order ~2.7, error ~0.03
    b = replace(b, fixed=(0.1, 2.0, 0.3))  # non-monotone, not flat: not resolved
    out = falsify(C.judge_front_thickening(replace(FRONT_TODAY, points=(FRONT_A, b))))
    assert out.within_tolerance is not True and "not resolved" in out.note


def test_front_height_that_does_not_converge_refined(falsify):
    """A pile that grows under refinement (increments 4, 6): no limit to judge at, so not
    confirmed, however high it stands (the 1D piles' behaviour, avalanche-resolution)."""
    b = replace(FRONT_B, fixed=(10.0, 14.0, 20.0))
    assert b.fixed_error is None
    out = falsify(C.judge_front_thickening(replace(FRONT_TODAY, points=(FRONT_A, b))))
    assert out.within_tolerance is not True and "not resolved" in out.note.split("point B")[1]


def test_front_thickest_behind_the_front_refined(falsify):
    a = replace(FRONT_A, gap=(60.0, 62.0, 63.0))  # the hump sits 40 % of the length back
    falsify(C.judge_front_thickening(replace(FRONT_TODAY, points=(a, FRONT_B))))


def test_front_no_thickening_refuted(falsify):
    flat = {"thickness": (-0.01, -0.02, -0.02), "min_after": (-0.05, -0.04, -0.04),
            "fixed": (-0.02, -0.02, -0.02)}
    m = C.FrontMeasurement((replace(FRONT_A, **flat), replace(FRONT_B, **flat)))
    out = falsify(C.judge_front_thickening(m))
    assert out.within_tolerance is False


def _line(fixed: float, *pts: tuple[str, float], alpha: float = 0.15,
          axis: str = "h0") -> TM.Line:
    """A map line whose points are (type, band position q); the swept value is 2 + q."""
    return TM.Line(alpha, axis, fixed, tuple(2.0 + q for _, q in pts),
                   tuple(t for t, _ in pts), tuple(q for _, q in pts), (0.3,) * len(pts))


def _map(*lines: TM.Line, spots: dict | None = None) -> C.TransitionMeasurement:
    return C.TransitionMeasurement(tuple(lines), (), spots or {}, "stand-in", 1.0)


#: an ordered map: none below h_s, triangular in the band, uphill from q ~ 0.8 on, lines
#: that end inside the band without uphill
ORDERED = (
    _line(1.1, ("none", -0.1), ("triangular", 0.2), ("triangular", 0.6), ("uphill", 1.1)),
    _line(1.2, ("none", -0.2), ("triangular", 0.3), ("uphill", 0.8), ("uphill", 1.4)),
    _line(1.3, ("none", -0.1), ("triangular", 0.1), ("triangular", 0.5)),
    _line(3.0, ("triangular", 0.2), ("triangular", 0.5), ("uphill", 1.2), axis="delta0"),
)
SPOTS_SAME = {"dx_fine": 1 / 3, "all_same_type": True, "rows": [
    {"alpha": 0.15, "delta0": 1.2, "h0": 3.0, "type_dx1": "triangular", "type_fine":
     "triangular", "same_type": True, "d_psi_travel_deg": 0.2, "d_front_speed": 0.01,
     "d_uphill_edge_speed": 0.02}]}


def test_type_transition_ordered_with_uphill_past_h_c_confirmed(falsify):
    out = falsify(C.judge_type_transition(_map(*ORDERED, spots=SPOTS_SAME)))
    assert out.error is None and out.tolerance is None  # categorical
    assert out.measured["lines_ordered"] == 4


def test_type_transition_no_uphill_past_h_c_on_one_line_refined(falsify):
    ln = _line(1.15, ("triangular", 0.3), ("triangular", 0.9), ("triangular", 1.2))
    out = falsify(C.judge_type_transition(_map(*ORDERED, ln, spots=SPOTS_SAME)))
    assert out.measured["lines_past_h_c_without_uphill"] == 1


def test_type_transition_disorder_on_a_minority_refined(falsify):
    ln = _line(1.25, ("triangular", 0.2), ("uphill", 0.5), ("triangular", 0.7),
               ("uphill", 1.1))
    out = falsify(C.judge_type_transition(_map(*ORDERED, ln, spots=SPOTS_SAME)))
    assert out.measured["lines_ordered"] == 4 and out.measured["lines_live"] == 5


def test_type_transition_spot_check_changes_a_type_refined(falsify):
    rows = [{**SPOTS_SAME["rows"][0], "type_fine": "uphill", "same_type": False}]
    falsify(C.judge_type_transition(_map(*ORDERED, spots={**SPOTS_SAME, "rows": rows,
                                                          "all_same_type": False})))


def test_type_transition_uphill_nearest_h_s_refuted(falsify):
    flipped = [_line(ln.fixed, *(("uphill" if t == "triangular" else "triangular"
                                  if t == "uphill" else t, q)
                                 for t, q in zip(ln.types, ln.q, strict=True)), axis=ln.axis)
               for ln in ORDERED]
    falsify(C.judge_type_transition(_map(*flipped, spots=SPOTS_SAME)))


def test_type_transition_no_uphill_anywhere_refuted(falsify):
    tri = [_line(ln.fixed, *(("triangular" if t == "uphill" else t, q)
                             for t, q in zip(ln.types, ln.q, strict=True)), axis=ln.axis)
           for ln in ORDERED]
    falsify(C.judge_type_transition(_map(*tri, spots=SPOTS_SAME)))
