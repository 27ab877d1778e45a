"""Falsifiers of the claims of verification/claims/amplitude.py: stand-in measurements (no
derivation, quadrature or march is run) drive each judgement to every verdict its logic
allows. The stand-ins start from today's measured values (the report's evidence) and change
what a wrong derivation or a failed computation would change."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
import sympy as sp

from theory.mass import K
from theory.symbols import delta, h, phi0, phi1, varphi
from verification.claims import amplitude as am

# ------------------------------------------------------------------ amplitude-equation


def _h_c(d: float) -> float:
    return math.pi / (2 * math.sqrt(d - 1))  # Eq. (7)


def _near_two(coef: float, power: float) -> tuple:
    """(delta, h_sn, h_s, h_c) with the exact gap h_c - h_s = 0.19 s^2 and the AE's relative
    gap error coef * s^power, s = 2 - delta."""
    rows = []
    for d in am.NEAR_TWO_DELTAS:
        s = 2 - d
        gap = 0.19 * s**2
        hc = _h_c(d)
        hs = hc - gap
        rows.append((d, hs - coef * s**power * gap, hs, hc))
    return tuple(rows)


#: today's measurement: the printed coefficients, round-off agreement of the numeric
#: projection, relative gap error ~4e-4 (2 - delta)^2.1 (1.6e-5 at delta = 1.8)
AE_TODAY = am.AmplitudeMeasurement(
    derived=dict(am.PRINTED_12),
    mode_integrals={2: "h/2", 3: "4*h/(3*pi)", 4: "3*h/8"},
    gl_max_rel_dev=7.4e-15,
    near_two=_near_two(4.2e-4, 2.11),
    fold_table={0.52: (7.3187, 8.7956), 1.2: (2.64118, 2.64152)},
    delta_1pct=0.711, delta_star=0.331, h_sn_half=7.82, gap_derived=16 / (27 * math.pi),
    gap_exact=0.18856, above_two=(2.2, -0.17, 1.4339, 1.4339, 1.4339, True),
)


def test_amplitude_equation_today_confirmed(falsify):
    out = falsify(am.judge_amplitude_equation(AE_TODAY))
    assert out.error == AE_TODAY.gl_max_rel_dev and out.within_tolerance
    assert AE_TODAY.truncation_exponent == pytest.approx(2.11, abs=1e-5)


def test_amplitude_equation_wrong_quadratic_refuted(falsify):
    # a derivation that lost a factor 2 in int cos^3: the numeric projection sees it too
    wrong = dict(AE_TODAY.derived, quadratic=4 * (2 - delta) / (3 * sp.pi))
    out = falsify(am.judge_amplitude_equation(replace(AE_TODAY, derived=wrong,
                                                      gl_max_rel_dev=0.2)))
    assert "quadratic" in out.note and out.within_tolerance is False


def test_amplitude_equation_wrong_cubic_refuted(falsify):
    wrong = dict(AE_TODAY.derived, cubic=sp.Rational(1, 2))
    falsify(am.judge_amplitude_equation(replace(AE_TODAY, derived=wrong, gl_max_rel_dev=0.1)))


def test_amplitude_equation_projections_disagree_open(falsify):
    # symbolic says a different lambda(h), the independent quadrature says the printed one
    wrong = dict(AE_TODAY.derived, lambda_=delta - 1 - sp.pi**2 / h**2)
    falsify(am.judge_amplitude_equation(replace(AE_TODAY, derived=wrong)))


def test_amplitude_equation_numeric_projection_off_open(falsify):
    out = falsify(am.judge_amplitude_equation(replace(AE_TODAY, gl_max_rel_dev=1e-6)))
    assert out.within_tolerance is False


def test_amplitude_equation_first_order_truncation_refined(falsify):
    # the AE's gap error vanishing only like (2 - delta)^1: not the delta -> 2 limit
    out = falsify(am.judge_amplitude_equation(replace(AE_TODAY, near_two=_near_two(4e-3, 1.0))))
    assert out.measured["truncation_exponent"] == pytest.approx(1.0, abs=1e-6)  # below 1.5


# ------------------------------------------------------------------ mass-conservation

_A_NUM = 2 * (math.pi**2 - 8) / math.pi**3 * am.G_TEST  # printed alpha, g sin/eta = G_TEST


def _flux(alpha_factor: float = 1.0, cheb_rel: float = 0.0) -> tuple:
    """Flux samples of a layer whose true alpha is alpha_factor times the printed one."""
    out = []
    for A_, h_ in am.FLUX_SAMPLES:
        ref = _A_NUM * h_**3 * A_
        J = alpha_factor * ref
        out.append(am.FluxSample(A_, h_, ref, J * (1 + cheb_rel), -J * (1 + 3e-16)))
    return tuple(out)


MASS_TODAY = am.MassMeasurement(sp.Integer(0), am.ALPHA_PRINTED, _flux())


def test_mass_conservation_today_confirmed(falsify):
    out = falsify(am.judge_mass_conservation(MASS_TODAY))
    assert out.within_tolerance and "negative (toward -x)" in out.note


def test_mass_conservation_alpha_without_factor_two_refuted(falsify):
    falsify(am.judge_mass_conservation(replace(MASS_TODAY, alpha_derived=am.ALPHA_PRINTED / 2,
                                               flux=_flux(0.5))))


def test_mass_conservation_continuity_residual_refuted(falsify):
    # e.g. a kinematic condition that forgot the surface slope terms
    u_s, s_x = sp.symbols("u_s s_x")
    falsify(am.judge_mass_conservation(replace(MASS_TODAY, continuity_residual=u_s * s_x)))


def test_mass_conservation_quadrature_disagrees_open(falsify):
    out = falsify(am.judge_mass_conservation(replace(MASS_TODAY, flux=_flux(cheb_rel=1e-6))))
    assert out.within_tolerance is False


# ------------------------------------------------------------------ slope-coupling

T = sp.tan(varphi)
BETA_DERIVED = (K - T**2) / (phi1 - phi0)


def _runs(beta: sp.Expr, offset: float = 0.0) -> tuple:
    """March runs of a march consistent with ``beta`` (an O(k^2) error e at k/2, 4e at k), the
    Richardson value off by ``offset``."""
    out = []
    for vph, K_ in am.MARCH_CASES:
        pred = -float(beta.subs({K: K_, varphi: vph, phi0: 0, phi1: 1}))
        e = 3e-5
        out.append(am.MarchRun(vph, K_, pred + 4 * e + offset, pred + e + offset, 2e-7))
    return tuple(out)


_m = sp.Symbol("m", real=True)
SLOPE_TODAY = am.SlopeMeasurement(
    beta=BETA_DERIVED, beta_geometric=(1 + T**2) / (phi1 - phi0),
    phi=(T - K * _m) / (1 - _m * T), phi_first_order=T - (K - T**2) * _m,
    K_paper=1 / sp.cos(varphi) ** 2, phi_depth_uniform=True, traction_free=True,
    march=_runs(BETA_DERIVED))


def test_slope_coupling_today_refined(falsify):
    out = falsify(am.judge_slope_coupling(SLOPE_TODAY))
    assert out.within_tolerance
    assert "0.667 at 30 deg" in out.note  # 1 - tan^2(30 deg) = 2/3, from the measured beta


def test_slope_coupling_isotropic_closure_exact_confirmed(falsify):
    # a derivation (and march) in which the tan^2 term is absent: beta = K/(phi_1 - phi_0)
    beta = K / (phi1 - phi0)
    falsify(am.judge_slope_coupling(replace(SLOPE_TODAY, beta=beta, march=_runs(beta))))


def test_slope_coupling_wrong_small_angle_limit_refuted(falsify):
    beta = 2 * (K - T**2) / (phi1 - phi0)
    falsify(am.judge_slope_coupling(replace(SLOPE_TODAY, beta=beta, march=_runs(beta))))


def test_slope_coupling_march_disagrees_open(falsify):
    out = falsify(am.judge_slope_coupling(replace(SLOPE_TODAY,
                                                  march=_runs(BETA_DERIVED, offset=1e-3))))
    assert out.within_tolerance is False


def test_slope_coupling_depth_dependent_phi_open(falsify):
    falsify(am.judge_slope_coupling(replace(SLOPE_TODAY, phi_depth_uniform=False)))
