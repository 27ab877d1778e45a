"""Falsifiers of verification/claims/flow.py: stand-in measurements (no derivation, no
quadrature) drive judge_velocity_profile and judge_flux to each verdict their logic allows."""

import dataclasses

import pytest

from verification.claims import flow as F

# ---------------------------------------------------------------------------- velocity

_FLOAT_PATH = {"test profile": {"h": 2.5, "scale": 1.0, "chebyshev_rel_error": 7e-16,
                                "v_le_0": True,
                                "spline": {"n": [101, 201, 401], "observed_order": 3.9,
                                           "max_abs_error": [1e-9, 6.5e-11, 4e-12]}}}
_VEL = F.VelocityProfileMeasurement(
    printed="g*z*(1 - rho(z))*sin(varphi)", derived="g*z*(1 - rho(z))*sin(varphi)",
    residual="0", residual_mid="0", sigma0_residual="0", profile_error=6e-16,
    quad_error=1e-14, float_path=_FLOAT_PATH)


def test_velocity_profile_today_confirmed(falsify):
    out = falsify(F.judge_velocity_profile(_VEL))
    assert out.within_tolerance


def test_velocity_profile_symbolic_residual_refuted(falsify):
    # a derivation that leaves -2 g sin(varphi) rho z: the printed middle form would be wrong
    falsify(F.judge_velocity_profile(dataclasses.replace(
        _VEL, residual="-2*g*z*rho(z)*sin(varphi)", residual_mid="-2*g*z*rho(z)*sin(varphi)")))


def test_velocity_profile_quadrature_differs_refuted(falsify):
    # the printed equation integrated from the bed misses the derived profile by 1%
    out = falsify(F.judge_velocity_profile(dataclasses.replace(_VEL, profile_error=1e-2)))
    assert out.within_tolerance is False


def test_velocity_profile_unresolved_quadrature_raises():
    with pytest.raises(RuntimeError, match="cannot decide"):
        F.judge_velocity_profile(dataclasses.replace(_VEL, quad_error=1e-9))


def test_velocity_profile_broken_float_path_raises():
    fp = {"p": {**_FLOAT_PATH["test profile"], "chebyshev_rel_error": 1e-6}}
    with pytest.raises(RuntimeError, match="float path"):
        F.judge_velocity_profile(dataclasses.replace(_VEL, float_path=fp))


# ---------------------------------------------------------------------------- flux

_PROFILES = (F.FluxProfile("p", J_printed=-1.234, J_printed_err=6e-15, J_velocity=-1.234,
                           J_velocity_err=6e-15, J_chebyshev=-1.234),)
_ANSATZ_PAPER = (F.AnsatzFlux(0.4, 2.5, J_printed=-0.3328, J_printed_err=6e-15,
                              alpha_h3A=0.3328),)
_FLUX = F.FluxMeasurement(inner_residual="0", swap_residual="0", alpha_residual="0",
                          ansatz_ratio="-1", profiles=_PROFILES, ansatz=_ANSATZ_PAPER)


def test_flux_today_sign_opposite_refined(falsify):
    out = falsify(F.judge_flux(_FLUX))
    assert out.within_tolerance  # the magnitude test passed; the sign refines


def test_flux_sign_as_eq13_confirmed(falsify):
    ans = (dataclasses.replace(_ANSATZ_PAPER[0], J_printed=0.3328),)
    falsify(F.judge_flux(dataclasses.replace(_FLUX, ansatz_ratio="1", ansatz=ans)))


def test_flux_alpha_off_refuted(falsify):
    # alpha without its factor 2: the ansatz flux is twice alpha h^3 A
    ans = (dataclasses.replace(_ANSATZ_PAPER[0], alpha_h3A=0.1664),)
    falsify(F.judge_flux(dataclasses.replace(_FLUX, ansatz=ans, ansatz_ratio="-2",
                                             alpha_residual="-(pi**2 - 8)/pi**3")))


def test_flux_swap_residual_refuted(falsify):
    falsify(F.judge_flux(dataclasses.replace(_FLUX, swap_residual="h**4*c1/12")))


def test_flux_sign_disagreement_raises():
    ans = (dataclasses.replace(_ANSATZ_PAPER[0], J_printed=0.3328),)
    with pytest.raises(RuntimeError, match="sign"):
        F.judge_flux(dataclasses.replace(_FLUX, ansatz=ans))


def test_flux_unresolved_quadrature_raises():
    p = (dataclasses.replace(_PROFILES[0], J_printed_err=1e-6),)
    with pytest.raises(RuntimeError, match="cannot decide"):
        F.judge_flux(dataclasses.replace(_FLUX, profiles=p))
