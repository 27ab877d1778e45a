"""Falsifiers of verification/claims/scalings.py: stand-in measurements (no shooting, no
branch, no profile) drive the judges of mean-velocity-scaling, pouliquen-collapse and
deep-chute to each verdict their logic allows."""

import dataclasses

import numpy as np
import pytest

from verification.claims import scalings as S

# ---------------------------------------------------------------------------- mean velocity


def _onset(delta, regime, vbar_s, p_vbar, p_inc):
    return S.OnsetExponents(delta, regime, vbar_s, p_vbar, 1e-5, p_inc, 1e-5, 2e-5, 1e-14)


# today's exponents: the flow starts with a jump to vbar_s > 0 for delta < 2, only the
# increment has exponent 1/2; vbar itself at delta = 2; linear onset for delta > 2
_ONSET = (_onset(0.6, "subcritical", 3.14, 0.0, 0.5), _onset(1.2, "subcritical", 0.378, 0.0, 0.5),
          _onset(2.0, "critical", 0.0, 0.5, 0.5), _onset(2.5, "supercritical", 0.0, 1.0, 1.0))
_LARGE = (S.LargeExponent(0.8, 1.99976, 2e-4, {20.0: 2.27, 320.0: 2.018}),)
_CROSS = (S.Crossover(1.2, 2.05, True, None, 2.19, 2.49),)
_SERIES = {"h^2": "1/3", "h": "-M_0", "M0": "M_0"}  # the deep series' leading terms, today
_MV = S.MeanVelocityMeasurement(_ONSET, _LARGE, _CROSS, series_leading=_SERIES, m0_error=2e-16,
                                residual_orders={0.8: 2.04})


def test_mean_velocity_today_increment_only_refined(falsify):
    out = falsify(S.judge_mean_velocity_scaling(_MV))
    assert out.within_tolerance is False  # vbar itself misses 1/2 by ~0.5
    assert "only for vbar - vbar_s at delta = 0.6, 1.2" in out.note


def test_mean_velocity_vbar_itself_half_confirmed(falsify):
    """vbar itself ~ (h - h_s)^{1/2}, and its local exponent passes 3/2 on the way to 2."""
    onset = tuple(dataclasses.replace(o, p_vbar=0.5, p_increment=0.5, vbar_s=0.0)
                  for o in _ONSET)
    cross = (S.Crossover(1.2, 1.3, True, 2.6, 2.19, 1.6),)
    out = falsify(S.judge_mean_velocity_scaling(dataclasses.replace(_MV, onset=onset,
                                                                    crossover=cross)))
    assert out.within_tolerance


def test_mean_velocity_no_crossover_through_three_halves_refuted(falsify):
    """Neither vbar's nor the increment's local exponent passes 3/2 on a branch: 'the
    exponent 3/2 is the result of the crossover' fails (judged since issue 21)."""
    cross = (S.Crossover(1.2, 2.05, True, None, None, 2.49),)
    out = falsify(S.judge_mean_velocity_scaling(dataclasses.replace(_MV, crossover=cross)))
    assert "the crossover sentence: refuted" in out.note


def test_mean_velocity_no_half_law_refuted(falsify):
    # exponent 1 everywhere (a linear onset, as for delta > 2): neither vbar nor the increment
    onset = tuple(dataclasses.replace(o, p_vbar=1.0, p_increment=1.0) for o in _ONSET)
    falsify(S.judge_mean_velocity_scaling(dataclasses.replace(_MV, onset=onset)))


def test_mean_velocity_large_h_exponent_not_two_refuted(falsify):
    # vbar ~ h^{3/2} at large h: the 'v ~ h^2' half fails, whatever the onset
    large = (dataclasses.replace(_LARGE[0], n_inf=1.5),)
    onset = tuple(dataclasses.replace(o, p_vbar=0.5, p_increment=0.5) for o in _ONSET)
    falsify(S.judge_mean_velocity_scaling(dataclasses.replace(_MV, onset=onset, large=large)))


def test_mean_velocity_unresolved_fit_raises():
    onset = (dataclasses.replace(_ONSET[0], p_increment_error=0.01),) + _ONSET[1:]
    with pytest.raises(RuntimeError, match="cannot decide"):
        S.judge_mean_velocity_scaling(dataclasses.replace(_MV, onset=onset))


def test_mean_velocity_theory_against_shooting_raises():
    onset = (dataclasses.replace(_ONSET[1], prefactor_rel_error=0.05),) + _ONSET[2:]
    with pytest.raises(RuntimeError, match="prefactor"):
        S.judge_mean_velocity_scaling(dataclasses.replace(_MV, onset=onset))


def test_extrapolated_exponent_of_a_known_series():
    # n(h) = 2 + 3/h + 5/h^2 exactly: the quadratic fit recovers 2 to round-off
    hh = np.array(S.LARGE_H)
    n_inf, err = S.extrapolate_exponent(hh, 2 + 3 / hh + 5 / hh**2)
    assert abs(n_inf - 2) < 1e-10 and err < 1e-10


def test_fit_onset_recovers_a_half_power_law():
    dH = np.geomspace(1e-8, 1e-4, 9)
    dV = 0.7 * dH**0.5 * (1 + 0.3 * dH**0.5)
    fit = S.fit_onset(dH, dV, 0.5, 0.5)
    assert abs(fit["p_extrapolated"] - 0.5) < 1e-6 and abs(fit["C0"] - 0.7) < 1e-6
    assert fit["p_error"] < S.ONSET_EXP_TOL


# ---------------------------------------------------------------------------- Pouliquen

POULIQUEN_X = (1.5, 2.0, 3.0, 5.0)
_PQ = S.CollapseMeasurement(
    x=POULIQUEN_X, deltas=(0.6, 1.2, 1.8), spread_varying=(5.84, 5.62, 5.46, 5.25),
    spread_constant=(7.99, 7.69, 7.46, 7.18), loglog_slope={0.6: 1.96, 1.2: 1.99, 1.8: 2.04},
    sin_varphi={0.6: 0.48, 1.2: 0.57, 1.8: 0.65}, crosscheck_max=1.3e-10)


def test_pouliquen_today_far_apart_confirmed(falsify):
    out = falsify(S.judge_pouliquen_collapse(_PQ))
    assert out.within_tolerance and out.error == pytest.approx(1 / 5.25)


def test_pouliquen_curves_cross_refined(falsify):
    # the curves cross near h/h_s = 2 (within 20 % there), apart elsewhere
    out = falsify(S.judge_pouliquen_collapse(dataclasses.replace(
        _PQ, spread_varying=(1.6, 1.05, 1.4, 2.2))))
    assert out.within_tolerance is False


def test_pouliquen_curves_collapse_refuted(falsify):
    falsify(S.judge_pouliquen_collapse(dataclasses.replace(
        _PQ, spread_varying=(1.10, 1.08, 1.05, 1.12))))


def test_pouliquen_model_against_shooting_raises():
    with pytest.raises(RuntimeError, match="shooting"):
        S.judge_pouliquen_collapse(dataclasses.replace(_PQ, crosscheck_max=1e-4))


# ---------------------------------------------------------------------------- deep chute

_RES = {"Eq. (4)": "0", "first integral": "0", "rho_bl(0) - 1": "0",
        "rho_bl(infinity) (delta = 6/5)": "0", "heteroclinic (delta = 1/2)": "0"}
_CASES = tuple(S.DeepCase(1.2, r0, h, 0.5 * r0 * (1 + 0.5 * r0), 1.2 * r0**2)
               for r0, h in ((1e-3, 7.74), (1e-4, 9.84), (1e-6, 14.05)))
#: the J = const closure: dJ/ddelta > 0 at every deep sample (stand-ins of the magnitude of the
#: report's, 25 .. 1e4)
_SLOPES = tuple((d, h, 25.0 * (h / 10) ** 3 * d, 3e-3) for h in (10.0, 20.0, 40.0)
                for d in (0.6, 1.2, 1.8))
_DEEP = S.DeepChuteMeasurement(_RES, heteroclinic_vs_front=0.0, first_order_ode_error=3e-13,
                               cases=_CASES, flux_slope=_SLOPES)


def test_deep_chute_today_mirror_image_confirmed(falsify):
    assert falsify(S.judge_deep_chute(_DEEP)).within_tolerance


def test_deep_chute_flux_not_monotone_in_delta_refuted(falsify):
    """dJ/ddelta changing sign at a deep layer: a supply J0 carried at two surface slopes,
    so the closure J = const does not set the slope (the second half, judged since issue 21)."""
    slopes = (*_SLOPES[:-1], (1.8, 40.0, -5.0, 3e-3))
    out = falsify(S.judge_deep_chute(dataclasses.replace(_DEEP, flux_slope=slopes)))
    assert "it changes sign" in out.note


def test_deep_chute_flux_slope_unresolved_refined(falsify):
    slopes = (*_SLOPES[:-1], (1.8, 40.0, 1e-3, 3e-3))  # below its own error
    falsify(S.judge_deep_chute(dataclasses.replace(_DEEP, flux_slope=slopes)))


def test_deep_chute_residual_not_zero_refuted(falsify):
    falsify(S.judge_deep_chute(dataclasses.replace(
        _DEEP, residuals={**_RES, "Eq. (4)": "(delta - 1)*rho**2/3"})))


def test_deep_chute_error_does_not_vanish_refuted(falsify):
    # the profiles stay O(0.1) away from the closed form however deep: not their limit
    cases = tuple(dataclasses.replace(c, err_layer=0.1, err_image=0.1) for c in _CASES)
    falsify(S.judge_deep_chute(dataclasses.replace(_DEEP, cases=cases)))


def test_deep_chute_error_not_the_image_refined(falsify):
    # the error vanishes like rho_0, but as 0.8 rho_0, not the mirror image rho_0/2
    cases = tuple(dataclasses.replace(c, err_layer=0.8 * c.rho0, err_image=0.3 * c.rho0)
                  for c in _CASES)
    out = falsify(S.judge_deep_chute(dataclasses.replace(_DEEP, cases=cases)))
    assert out.within_tolerance is False


def test_deep_chute_uninformative_case_raises():
    # rho_0 = 1e-16 (h = 40 before issue 9): below round-off, the comparison cannot fail
    cases = _CASES + (S.DeepCase(1.2, 1e-16, 40.0, 1e-15, 1e-15),)
    with pytest.raises(RuntimeError, match="round-off"):
        S.judge_deep_chute(dataclasses.replace(_DEEP, cases=cases))


def test_mean_velocity_deep_series_off_the_law_raises():
    """The judge compares the series' leading coefficients (the measurement returns them): a
    series h^2/2 - M0 h is a broken derivation, which the judge refuses to judge on."""
    off = dataclasses.replace(_MV, series_leading={**_SERIES, "h^2": "1/2"})
    with pytest.raises(RuntimeError, match="1/2 h"):
        S.judge_mean_velocity_scaling(off)
