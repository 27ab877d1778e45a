"""Falsifiers of the six claims of verification/claims/stationary.py: stand-in measurements
(no quadrature, shooting or minimisation is run) drive each judgement to every verdict its
logic allows. The stand-ins copy today's measured values (the report's evidence, rounded)
and change what a different world, or a failed computation, would change."""

from __future__ import annotations

import math
from dataclasses import replace

import mpmath as mp
import pytest

from verification.claims import stationary as S


def _hc(d: float) -> float:
    return math.pi / (2 * math.sqrt(d - 1)) if d > 1 else math.inf  # Eq. (7)


# ------------------------------------------------------------------ hs-integral

INTEGRAL_TODAY = S.IntegralMeasurement(
    derived_radicand="rho**4/2 - 2*(delta + 1)*rho**3/3 + delta*rho**2 - c(rho0)",
    radicand_difference="0", first_integral_residual="0",
    rows=tuple({"delta": d, "rho0": 0.5, "rel_err": 3e-14} for d in S.INTEGRAL_DELTAS),
    mins=tuple({"delta": d, "float_vs_mp": 6e-16, "shooting_vs_mp": 2e-14}
               for d in S.INTEGRAL_DELTAS),
    mp={"delta": "1.2", "rho0": "0.5", "rel_err": 1e-25})


def test_hs_integral_today_confirmed(falsify):
    out = falsify(S.judge_hs_integral(INTEGRAL_TODAY))
    assert out.within_tolerance


def test_hs_integral_wrong_printed_radicand_refuted(falsify):
    # e.g. c(rho_0) printed with 2(delta+1)/3 -> (delta+1)/3: the derived radicand differs
    off = replace(INTEGRAL_TODAY, radicand_difference="-(delta + 1)*rho**3/3")
    out = falsify(S.judge_hs_integral(off))
    assert out.measured["matches_paper"] is False
    assert "-(delta + 1)*rho**3/3" in out.note


def test_hs_integral_quadrature_off_shooting_refuted(falsify):
    rows = tuple(dict(r, rel_err=2e-6) for r in INTEGRAL_TODAY.rows)
    out = falsify(S.judge_hs_integral(replace(INTEGRAL_TODAY, rows=rows)))
    assert out.within_tolerance is False and out.error == 2e-6


def test_hs_integral_shallower_shot_profile_refuted(falsify):
    mins = tuple(dict(m, shooting_vs_mp=1e-5) for m in INTEGRAL_TODAY.mins)
    falsify(S.judge_hs_integral(replace(INTEGRAL_TODAY, mins=mins)))


def test_hs_integral_float_and_mpmath_disagree_open(falsify):
    mins = tuple(dict(m, float_vs_mp=1e-9) for m in INTEGRAL_TODAY.mins)
    out = falsify(S.judge_hs_integral(replace(INTEGRAL_TODAY, mins=mins)))
    assert out.within_tolerance is False


# ------------------------------------------------------------------ stationary-unique

_HS = {0.8: 4.13, 1.2: 2.6415, 1.8: 1.7458, 2.5: _hc(2.5)}


def _unique_rows(counts: dict[tuple[float, float], int]) -> tuple:
    """(delta, h/h_s) -> number of non-trivial solutions (one stable among them)."""
    out = []
    for (d, f), n in counts.items():
        hs = _HS[d]
        out.append(S.UniqueRow(d, f * hs, hs, _hc(d), n, min(n, 1), (0.3,) * n,
                               (-0.1,) + (0.1,) * (n - 1) if n else (), -0.5))
    return tuple(out)


#: today: none below h_s, two in the band (and for every h > h_s at delta = 0.8), one above h_c
UNIQUE_TODAY = S.UniqueMeasurement(_unique_rows({
    (0.8, 0.95): 0, (0.8, 1.05): 2, (0.8, 2.0): 2, (0.8, 4.0): 2,
    (1.2, 0.95): 0, (1.2, 1.05): 2, (1.2, 1.16): 2, (1.2, 1.73): 1,
    (1.8, 0.95): 0, (1.8, 1.05): 1, (2.5, 0.95): 0, (2.5, 1.05): 1, (2.5, 1.3): 1}))


def test_stationary_unique_today_refuted(falsify):
    out = falsify(S.judge_stationary_unique(UNIQUE_TODAY))
    assert out.error == 5 and "Counterexample: delta = 0.8" in out.note
    assert out.measured["stable_solution_unique_above_h_s"]


def test_stationary_unique_one_solution_everywhere_confirmed(falsify):
    rows = tuple(replace(r, n_flowing=1, n_stable=1, rho0=(0.3,), mu0=(-0.1,))
                 if r.h > r.h_s else r for r in UNIQUE_TODAY.rows)
    out = falsify(S.judge_stationary_unique(S.UniqueMeasurement(rows)))
    assert out.within_tolerance


def test_stationary_unique_solution_below_hs_refuted(falsify):
    rows = tuple(replace(r, n_flowing=1, n_stable=1, rho0=(0.3,), mu0=(-0.1,))
                 for r in UNIQUE_TODAY.rows)
    out = falsify(S.judge_stationary_unique(S.UniqueMeasurement(rows)))
    assert out.measured["no_solution_below_h_s"] is False


def test_stationary_unique_no_solution_above_hs_refuted(falsify):
    # no flowing state at any depth: existence above h_s fails
    rows = tuple(replace(r, n_flowing=0, n_stable=0, rho0=(), mu0=()) for r in UNIQUE_TODAY.rows)
    falsify(S.judge_stationary_unique(S.UniqueMeasurement(rows)))


# ------------------------------------------------------------------ hs-large-delta


def _large_row(d: float, gap: float = 0.0, a: float = 0.0) -> S.LargeDeltaRow:
    """Row with relative gap (h_c - h_s)/h_c and critical amplitude a (0: the end point)."""
    hc = _hc(d)
    if d < 2:  # today's interior minima: a* = 0.566 (2 - delta), gap 0.19 (2 - delta)^2
        a, gap = 0.566 * (2 - d), 0.19 * (2 - d) ** 2 / hc
    return S.LargeDeltaRow(d, hc, hc * (1 - gap), 1 - a, a == 0.0, 1, hc * (1 + 1e-5), 1e-4)


LARGE_TODAY = S.LargeDeltaMeasurement(
    h0="pi/(2*sqrt(delta - 1))", h1="2*(delta - 2)/(3*(delta - 1)**(3/2))", h2_at_super="3*pi/16",
    d_super=2.0, h1_sign_above=0.12, gap_coefficient="16/(27*pi)",
    rows=tuple(_large_row(d) for d in sorted(set(S.CONTEXT_DELTAS + S.LARGE_DELTAS))))


def _with_large(fn) -> S.LargeDeltaMeasurement:
    return replace(LARGE_TODAY, rows=tuple(fn(r) if r.delta in S.LARGE_DELTAS else r
                                           for r in LARGE_TODAY.rows))


def test_hs_large_delta_today_confirmed(falsify):
    out = falsify(S.judge_hs_large_delta(LARGE_TODAY))
    assert out.within_tolerance and "sharper form h_s = h_c" in out.note


def test_hs_large_delta_gap_stays_refuted(falsify):
    m = _with_large(lambda r: replace(r, h_s=0.9 * r.h_c, shot_min=r.h_c))
    out = falsify(S.judge_hs_large_delta(m))
    assert "does not approach" in out.note


def test_hs_large_delta_gap_closing_slowly_refined(falsify):
    # a world with h_c - h_s ~ h_c / delta^2: the limit holds, but not reached at delta = 50
    m = _with_large(lambda r: replace(r, h_s=r.h_c * (1 - r.delta**-2), shot_min=r.h_c))
    out = falsify(S.judge_hs_large_delta(m))
    assert out.within_tolerance is False


def test_hs_large_delta_finite_amplitude_minimum_refined(falsify):
    # h_s = h_c, but reached by a finite-amplitude state (1 - rho_0 = 0.3), not a small mode
    m = _with_large(lambda r: replace(r, rho0=0.7, end_point=False))
    out = falsify(S.judge_hs_large_delta(m))
    assert "not small" in out.note


def test_hs_large_delta_wrong_mode_refuted(falsify):
    """The a -> 0 limit with the mode cos(kz), k = sqrt(delta - 1)/2: h0 twice Eq. (7)'s."""
    out = falsify(S.judge_hs_large_delta(replace(LARGE_TODAY, h0="pi/sqrt(delta - 1)")))
    assert "NOT Eq. (7)'s h_c" in out.note


def test_hs_large_delta_shallower_shot_profile_is_not_judged():
    m = _with_large(lambda r: replace(r, shot_min=0.99 * r.h_s))
    with pytest.raises(RuntimeError, match="shallower"):
        S.judge_hs_large_delta(m)


# ------------------------------------------------------------------ hs-near-half

_CONST = math.sqrt(2) * math.log(12)
_NEXT = 2 * math.sqrt(6) / 3


def _near_half(coef: float = -math.sqrt(2), offset: float = 0.0,
               remainder: float = 0.5) -> S.NearHalfMeasurement:
    """h_s = coef log eps + const - (2 sqrt 6/3) sqrt(eps) + remainder * eps log eps + offset
    (today: coef = -sqrt 2, a remainder O(eps log eps) of the size measured)."""
    rows = []
    for k in S.NEAR_HALF_KS:
        e = 10.0**-k
        hs = coef * math.log(e) + _CONST - _NEXT * math.sqrt(e) + remainder * e * math.log(e)
        one = -math.sqrt(2) * math.log(e) + _CONST
        rows.append(S.NearHalfRow(e, mp.nstr(mp.mpf(hs + offset), 20), one,
                                  one - _NEXT * math.sqrt(e)))
    return S.NearHalfMeasurement(tuple(rows), "sqrt(2)*log(12)", _CONST,
                                 "-2*sqrt(6)*sqrt(epsilon)/3", 5.8e-5, 4.1e-5)


NEAR_HALF_TODAY = _near_half()


def test_hs_near_half_today_confirmed(falsify):
    out = falsify(S.judge_hs_near_half(NEAR_HALF_TODAY))
    assert out.within_tolerance and abs(out.measured["ratio_to_next_term"] - 1) < 1e-3


def test_hs_near_half_wrong_log_coefficient_refuted(falsify):
    out = falsify(S.judge_hs_near_half(_near_half(coef=-1.0)))
    assert out.within_tolerance is False


def test_hs_near_half_far_from_saddles_refined(falsify):
    falsify(S.judge_hs_near_half(replace(NEAR_HALF_TODAY, rho0_min=0.2)))


def test_hs_near_half_wrong_derived_constant_is_not_judged():
    # the log law holds but the derived constant misses h_s by 1e-2: theory or quadrature wrong
    with pytest.raises(RuntimeError, match="derived asymptote"):
        S.judge_hs_near_half(_near_half(offset=1e-2))


# ------------------------------------------------------------------ hs-empirical-law

_EPS = (1e-6, 1e-7, 1e-8)


def _law(h_of_eps) -> S.EmpiricalLawMeasurement:
    return S.EmpiricalLawMeasurement(_EPS, tuple(h_of_eps(e) for e in _EPS))


#: today: the exact h_s near 1/2 (one-term asymptote plus the derived sqrt term)
LAW_TODAY = _law(lambda e: -math.sqrt(2) * math.log(e) + _CONST - _NEXT * math.sqrt(e))


def test_hs_empirical_law_today_refined(falsify):
    out = falsify(S.judge_hs_empirical_law(LAW_TODAY))
    assert out.within_tolerance is False  # the law as printed (offset phi_0) fails
    assert out.measured["delta_* = 0.5"]["holds"]


def test_hs_empirical_law_delta_decays_to_zero_confirmed(falsify):
    # a world where delta -> 0 (phi -> phi_0) as h_s grows: delta = 0.1, 0.05, 0.01
    m = S.EmpiricalLawMeasurement((-0.4, -0.45, -0.49),
                                  tuple(-1.4 * math.log(d) for d in (0.1, 0.05, 0.01)))
    out = falsify(S.judge_hs_empirical_law(m))
    assert out.within_tolerance


def test_hs_empirical_law_power_law_refuted(falsify):
    # h_s ~ eps^-0.1: neither log(delta) nor log(delta - 1/2) is linear in h_s
    falsify(S.judge_hs_empirical_law(_law(lambda e: e**-0.1)))


# ------------------------------------------------------------------ stability-diagram

_STABLE, _UNSTABLE = -0.2, 0.05


def _diagram_row(d: float, h: float, static_mu0: float, flow_mu0: tuple) -> S.DiagramRow:
    hs = {0.9: 3.6039, 1.2: 2.6415, 2.5: _hc(2.5)}.get(d, math.nan)
    return S.DiagramRow(d, h, hs, _hc(d), static_mu0, flow_mu0)


def _band(d: float, h: float) -> S.DiagramRow:  # static stable, stable flow + threshold state
    return _diagram_row(d, h, _STABLE, (_STABLE, _UNSTABLE))


DIAGRAM_TODAY = S.DiagramMeasurement((
    _diagram_row(0.45, 8.0, _STABLE, ()),
    _diagram_row(0.9, 0.98 * 3.6039, _STABLE, ()), _band(0.9, 1.02 * 3.6039),
    _diagram_row(1.2, 0.98 * 2.6415, _STABLE, ()), _band(1.2, 1.02 * 2.6415),
    _band(1.2, 0.98 * _hc(1.2)), _diagram_row(1.2, 1.02 * _hc(1.2), _UNSTABLE, (_STABLE,)),
    _diagram_row(2.5, 0.98 * _hc(2.5), _STABLE, ()),
    _diagram_row(2.5, 1.02 * _hc(2.5), _UNSTABLE, (_STABLE,)),
))


def test_stability_diagram_today_refined(falsify):
    out = falsify(S.judge_stability_diagram(DIAGRAM_TODAY))
    assert out.measured["delta with all three regions"] == [1.2]
    assert out.measured["points within 2 % of a boundary"] == 8


def test_stability_diagram_three_regions_everywhere_confirmed(falsify):
    rows = tuple(r for r in DIAGRAM_TODAY.rows if r.delta == 1.2)
    falsify(S.judge_stability_diagram(S.DiagramMeasurement(rows)))


def test_stability_diagram_flow_below_hs_refuted(falsify):
    # a stable flowing state 2 % below h_s: h_s is not the existence limit
    rows = tuple(_band(r.delta, r.h) if (r.delta, r.h) == (1.2, 0.98 * 2.6415) else r
                 for r in DIAGRAM_TODAY.rows)
    out = falsify(S.judge_stability_diagram(S.DiagramMeasurement(rows)))
    assert out.error == 1


def test_stability_diagram_static_unstable_in_band_refuted(falsify):
    # rho = 1 unstable 2 % below h_c: the neutral curve is not where Eq. (7) puts it
    rows = tuple(_diagram_row(r.delta, r.h, _UNSTABLE, (_STABLE, _UNSTABLE))
                 if (r.delta, r.h) == (1.2, 0.98 * _hc(1.2)) else r for r in DIAGRAM_TODAY.rows)
    falsify(S.judge_stability_diagram(S.DiagramMeasurement(rows)))
