"""Falsifiers of the claims in verification/claims/basics.py: stand-in measurements (built
here, no derivation or numerics run) fed to each judge; the ``falsify`` fixture asserts the
verdict declared for the test in the claims module."""

from dataclasses import replace

import numpy as np
import sympy as sp

from theory.symbols import delta, g, h, varphi, z
from verification.claims import basics as B

oo = sp.oo
T = sp.Symbol("T", positive=True)

# ------------------------------------------------------------------ stand-ins like today's


def _stress(**kw):
    m = B.StressLimitsMeasurement(
        nonzero={"static": 0, "fluid": 0, "diagonal": 0},
        residuals={"static": "0", "fluid": "0", "diagonal": "0"},
        sigma0_in_fluid_shear=0, fluid_shear_xz="eta*(v_x_z + v_z_x)",
        kronecker_is_control_delta=False)
    return replace(m, **kw)


def _phase(**kw):
    """The derivation's sets: rho = 1 unstable for delta >= 1, rho = 0 for delta <= 0."""
    m = B.PhaseStabilityMeasurement(
        solid_unstable=sp.Interval(1, oo), fluid_unstable=sp.Interval(-oo, 0),
        both_linearly_stable=sp.Interval.open(0, 1),
        marginal_ut={"rho=1 at delta=1": "u**2*(1 - u)", "rho=0 at delta=0": "u**2*(1 - u)"},
        delta_at_phi0=sp.Integer(0), delta_at_phi1=sp.Integer(1),
        delta_increases_with_phi=True, eq4_residual=sp.Integer(0), eq3_rate_factor=sp.Symbol("a"),
        rates={"rho=0": "-delta", "rho=1": "delta - 1", "rho=delta": "delta*(1 - delta)"},
        fixed_points=("0", "1", "delta"))
    return replace(m, **kw)


def _front(**kw):
    V = (1 - 2 * delta) / sp.sqrt(2)
    ds = B.FRONT_DELTAS
    m = B.FrontSpeedMeasurement(
        speed=V, kappa=sp.sqrt(2) / 2, residual=sp.Integer(0), energy_speed=V,
        maxwell_delta=sp.Rational(1, 2), potential_gap=(1 - 2 * delta) / 12, deltas=ds,
        V_shooting=tuple((1 - 2 * d) / np.sqrt(2) + 1e-12 for d in ds),
        shooting_spread=1e-11, selection={k: "s" for k in (
            "k_star", "c_lin", "pushed_pulled_delta", "speed_excess", "k_star_solid",
            "c_lin_solid", "pushed_pulled_delta_solid", "selected")})
    return replace(m, **kw)


def _chute(plane_max_for=("K*",), **kw):
    """Scan rows: the maximum equals tan(varphi) at theta = 0 for the closures listed, and
    exceeds it by 10 % at theta = 0.2 for the others."""
    rows = []
    for vp in B.CHUTE_VARPHIS:
        t = float(np.tan(vp))
        for c in B.CHUTE_CLOSURES:
            name = c if c == "K*" else f"K={c:g}"
            hit = name in plane_max_for
            rows.append({"varphi": vp, "closure": name, "K": 1.0, "tan_varphi": t,
                         "scan_max": t if hit else 1.1 * t, "argmax_theta": 0.0 if hit else 0.2,
                         "mohr_max": t if hit else 1.1 * t})
    m = B.ChuteStaticsMeasurement(
        sigma_zz=-g * sp.cos(varphi) * z, sigma_xz=g * sp.sin(varphi) * z,
        sigma_xx_x=sp.Integer(0), eq5_residuals=(sp.Integer(0), sp.Integer(0)),
        shear_to_normal=-sp.tan(varphi), conventions=((-1, 1),), K_required=1 + 2 * T**2,
        K_minimising=(1 + 2 * T**2,), curvature_at_K_required=-4 * T * (T**2 + 1),
        phi_isotropic=T / sp.sqrt(1 - T**2), ratio_near_y=T / sp.Symbol("s"),
        ratio_near_y_limit=oo, scan=tuple(rows))
    return replace(m, **kw)


def _lam(d, hh):
    return d - 1 - np.pi**2 / (4 * hh**2)


def _neutral(hc_scale=1.0, **kw):
    """Collocation that reproduces the printed formulas; h_c scaled by ``hc_scale``."""
    rates = tuple({"delta": d, "h": hh, "lambda_cheb": _lam(d, hh),
                   "lambda_cheb_fine": _lam(d, hh), "mode_dev": 1e-13}
                  for d, hh in B.NEUTRAL_RATE_CASES)
    hc = []
    for d in B.NEUTRAL_HC_DELTAS:
        v = np.pi / (2 * np.sqrt(d - 1)) * hc_scale
        hc.append({"delta": d, "h_c_cheb": v, "h_c_cheb_fine": v, "rate_small_h": -1.0})
    m = B.NeutralCurveMeasurement(
        static_residual=sp.Integer(0), growth_rate=B.PAPER_GROWTH_RATE, h_c=B.PAPER_HC,
        mode0=sp.cos(sp.pi * z / (2 * h)), text={k: "t" for k in (
            "det", "det_exp", "det_lin", "eigenvalue", "h_threshold", "hc_gt_one_below",
            "bc_residuals")}, rates=rates, hc=tuple(hc), delta_unit=1 + np.pi**2 / 4)
    return replace(m, **kw)


# ------------------------------------------------------------------ stress-limits


def test_stress_limits_all_residuals_zero_confirmed(falsify):
    falsify(B.judge_stress_limits(_stress()))


def test_stress_limits_fluid_loses_normal_stress_refuted(falsify):
    """A tensor without the (1 - rho) delta_ij term: rho = 0 loses sigma0_ii (3 entries)."""
    falsify(B.judge_stress_limits(_stress(nonzero={"static": 0, "fluid": 3, "diagonal": 3})))


def test_stress_limits_static_shear_at_rho0_refuted(falsify):
    falsify(B.judge_stress_limits(_stress(sigma0_in_fluid_shear=6)))


# ------------------------------------------------------------------ phase-stability


def test_phase_reversed_inequality_refuted(falsify):
    """Today's derivation: rho = 1 is stable for phi < phi_1, where the print says unstable;
    read as the misprint of phi >= phi_1 the statement holds."""
    out = falsify(B.judge_phase_stability(_phase()))
    assert out.measured["read as phi >= phi_1"] == "confirmed"


def test_phase_model_as_printed_confirmed(falsify):
    """A stand-in in which every printed statement holds: rho = 1 unstable for every phi
    (so also for phi <= phi_1). As printed, the first and the third statement contradict each
    other on phi_0 < phi < phi_1, so only a stand-in that is itself inconsistent (unstable
    and linearly stable there) can confirm the claim: the judge tests each statement
    against its own derived set."""
    m = _phase(solid_unstable=sp.Interval(-oo, oo))
    falsify(B.judge_phase_stability(m))


def test_phase_misprint_reading_can_be_refuted():
    """rho = 1 unstable exactly for phi <= phi_1, as printed (so no coexistence window): read
    as 'phi >= phi_1' the statement fails, and the note says so."""
    m = _phase(solid_unstable=sp.Interval(-oo, 0) | sp.Interval(0, 1),
               both_linearly_stable=sp.S.EmptySet)
    out = B.judge_phase_stability(m)
    assert out.measured["read as phi >= phi_1"] == "refuted"
    assert "'phi >= phi_1' that the paper's own text implies" in out.note


def test_phase_only_boundary_point_misplaced_refined(falsify):
    """rho = 1 unstable everywhere except exactly at phi = phi_1 (marginal and nonlinearly
    stable there): the printed 'phi <= phi_1' is wrong only at the boundary point."""
    m = _phase(solid_unstable=sp.Interval.open(-oo, 1) | sp.Interval.open(1, oo))
    falsify(B.judge_phase_stability(m))


def test_phase_no_coexistence_window_refuted(falsify):
    m = _phase(solid_unstable=sp.Interval(-oo, oo), both_linearly_stable=sp.S.EmptySet)
    falsify(B.judge_phase_stability(m))


def test_phase_eq4_not_recovered_refuted(falsify):
    m = _phase(solid_unstable=sp.Interval(-oo, oo), eq4_residual=sp.Symbol("rho") ** 2)
    falsify(B.judge_phase_stability(m))


# ------------------------------------------------------------------ front-speed


def test_front_as_derived_confirmed(falsify):
    falsify(B.judge_front_speed(_front()))


def test_front_shooting_off_by_1e6_refuted(falsify):
    m = _front()
    falsify(B.judge_front_speed(replace(m, V_shooting=tuple(v + 1e-6 for v in m.V_shooting))))


def test_front_derived_speed_differs_refuted(falsify):
    falsify(B.judge_front_speed(_front(speed=(1 + 2 * delta) / sp.sqrt(2))))


def test_front_coexistence_elsewhere_refuted(falsify):
    falsify(B.judge_front_speed(_front(maxwell_delta=sp.Rational(1, 3))))


def test_front_shooting_unresolved_open(falsify):
    falsify(B.judge_front_speed(_front(shooting_spread=1e-7)))


# ------------------------------------------------------------------ chute-statics


def test_chute_plane_max_for_every_closure_confirmed(falsify):
    falsify(B.judge_chute_statics(_chute(plane_max_for=("K*", "K=1", "K=0.5", "K=2"))))


def test_chute_plane_max_only_at_K_star_refined(falsify):
    falsify(B.judge_chute_statics(_chute()))


def test_chute_plane_never_max_refuted(falsify):
    falsify(B.judge_chute_statics(_chute(plane_max_for=())))


def test_chute_eq6_wrong_refuted(falsify):
    falsify(B.judge_chute_statics(_chute(sigma_xz=g * sp.cos(varphi) * z)))


# ------------------------------------------------------------------ neutral-curve


def test_neutral_hc_above_one_everywhere_confirmed(falsify):
    falsify(B.judge_neutral_curve(_neutral_all_above()))


def _neutral_all_above():
    """h_c > 1 everywhere: drop the delta = 5 sample (h_c = pi/4) from the stand-in."""
    m = _neutral()
    return replace(m, hc=tuple(r for r in m.hc if r["h_c_cheb"] > 1))


def test_neutral_hc_below_one_at_large_delta_refined(falsify):
    falsify(B.judge_neutral_curve(_neutral()))


def test_neutral_eigenvalue_off_refuted(falsify):
    m = _neutral()
    rates = tuple(r | {"lambda_cheb": r["lambda_cheb"] + 1e-6,
                       "lambda_cheb_fine": r["lambda_cheb"] + 1e-6} for r in m.rates)
    falsify(B.judge_neutral_curve(replace(m, rates=rates)))


def test_neutral_unstable_at_small_h_refuted(falsify):
    m = _neutral_all_above()
    falsify(B.judge_neutral_curve(replace(m, hc=tuple(r | {"rate_small_h": 0.1}
                                                      for r in m.hc))))


def test_neutral_hc_below_one_everywhere_refuted(falsify):
    """A sample in which every h_c (matching Eq. 7) lies below 1: only delta = 5 kept."""
    m = _neutral()
    falsify(B.judge_neutral_curve(replace(m, hc=tuple(r for r in m.hc if r["h_c_cheb"] < 1))))


def test_neutral_collocation_unresolved_open(falsify):
    m = _neutral()
    rates = tuple(r | {"lambda_cheb_fine": r["lambda_cheb"] + 1e-9} for r in m.rates)
    falsify(B.judge_neutral_curve(replace(m, rates=rates)))
