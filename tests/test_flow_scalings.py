"""Tests of theory.flow_scalings: deep-chute layer (Eq. 4), onset laws, mean velocity (Eq. 10)."""

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from theory import flow, stationary
from theory import flow_scalings as fs
from theory.front import front_profile
from theory.symbols import delta, h, rho

D = fs.delta_pos
u = sp.Symbol("u", positive=True)  # the same symbol as in theory.flow_scalings (u = 1/rho)


# ---------------------------------------------------------------------------- derivation


def test_deep_first_integral_and_linear_ode():
    d = fs.deep_chute_derivation()
    # rho_z^2 = G(rho) - G(0) = rho^2 q(rho), q as printed in the brief of Eq. (8)
    q = rho**2 / 2 - 2 * (D + 1) * rho / 3 + D
    assert sp.simplify(d.q - q) == 0
    assert sp.simplify(d.G_deep - rho**2 * q) == 0
    # u = 1/rho: u_s^2 = rho_s^2 / rho^4 is quadratic, u_ss = Q'(u)/2 is linear
    assert sp.simplify(d.Q - (D * u**2 - 2 * (D + 1) * u / 3 + sp.Rational(1, 2))) == 0
    assert sp.simplify(d.linear_ode.rhs - (D * u - (D + 1) / 3)) == 0


def test_deep_constants():
    d = fs.deep_chute_derivation()
    assert sp.simplify(d.p - (D + 1) / (3 * D)) == 0
    assert sp.simplify(d.A + d.B - (1 - d.p)) == 0  # u(0) = 1
    assert sp.simplify(d.A * d.B - (2 * D - 1) * (D - 2) / (72 * D**2)) == 0  # u_s^2 = Q(u)
    assert sp.simplify(d.A - d.B - sp.sqrt((2 * D - 1) / (6 * D))) == 0  # u_s(0) > 0
    assert d.kappa == sp.sqrt(D)


def test_deep_residuals_vanish():
    d = fs.deep_chute_derivation()
    assert d.residual == 0
    assert d.first_integral_residual == 0
    assert d.heteroclinic_residual == 0
    assert sp.simplify(d.rho_bl.subs(fs.s, 0) - 1) == 0


def test_deep_layer_solves_eq4_by_finite_differences():
    # independent of sympy: 5-point rho'' + f(rho) on the float layer, error O(k^4) ~ 1e-9
    for dv in (0.7, 1.3, 3.0):
        hv, k = 12.0, 1e-2
        z = np.linspace(-hv + 3 * k, -3 * k, 200)
        r = [fs.deep_chute_profile(z + j * k, hv, dv) for j in (-2, -1, 0, 1, 2)]
        d2 = (-r[0] + 16 * r[1] - 30 * r[2] + 16 * r[3] - r[4]) / (12 * k * k)
        res = d2 + r[2] * (1 - r[2]) * (r[2] - dv)
        assert np.max(np.abs(res)) < 1e-8


def test_wrong_constant_breaks_first_integral():
    # the check can fail: a layer with A perturbed by 1% violates rho_s^2 = G(rho) - G(0)
    c = fs.deep_chute_coefficients(1.2)
    sg = np.linspace(0.1, 5, 50)
    for A, ok in ((c.A, True), (1.01 * c.A, False)):
        r = fs._rho_bl(sg, c.p, A, c.B)
        k = 1e-5
        rs = (fs._rho_bl(sg + k, c.p, A, c.B) - fs._rho_bl(sg - k, c.p, A, c.B)) / (2 * k) * c.kappa
        q = r**2 / 2 - 2 * (1.2 + 1) * r / 3 + 1.2
        assert bool(np.max(np.abs(rs**2 - r**2 * q)) < 1e-9) is ok  # FD round-off ~1e-11


def test_M0_closed_form():
    d = fs.deep_chute_derivation()
    hand = sp.sqrt(2) * sp.log((sp.sqrt(6 * D) + sp.sqrt(2 * D - 1) + sp.sqrt(3))
                               / (sp.sqrt(6 * D) + sp.sqrt(2 * D - 1) - sp.sqrt(3)))
    assert abs(float((d.M0 - hand).subs(D, sp.Rational(7, 5)))) < 1e-14
    assert sp.simplify(d.M0.subs(D, 2) - sp.sqrt(2) * sp.log(2)) == 0
    for dv in (0.55, 0.8, 1.5, 3.0):  # another integral: int_0^1 d rho / sqrt(q(rho))
        val = quad(lambda r, dv=dv: 1 / math.sqrt(r * r / 2 - 2 * (dv + 1) * r / 3 + dv), 0, 1,
                   epsabs=0, epsrel=1e-13)[0]
        assert fs.deep_chute_coefficients(dv).M0 == pytest.approx(val, rel=1e-12)
    # the layer detaches from the bed as delta -> 1/2
    assert fs.deep_chute_coefficients(0.5 + 1e-8).M0 > 10


def test_velocity_series_coefficients():
    d = fs.deep_chute_derivation()
    assert d.vbar_series.coeff(h, 2) == sp.Rational(1, 3)
    assert d.vbar_series.coeff(h, 1) == -fs.M0_
    assert sp.expand(d.J_series - (h**3 / 3 - fs.M0_ * h**2 + 2 * fs.M1_ * h - fs.M2_)) == 0


def test_heteroclinic_orientation():
    d = fs.deep_chute_derivation()
    f = sp.lambdify((fs.s, fs.s_f), d.heteroclinic, "numpy")
    ss = np.linspace(-8, 8, 33)
    assert np.max(np.abs(f(ss, 1.0) - front_profile(ss, 0.0, 0.5, 1.0))) < 1e-15
    assert f(-40.0, 0.0) > 1 - 1e-12 and f(40.0, 0.0) < 1e-12  # solid toward the bed


def test_threshold_derivation():
    ts = fs.threshold_scaling_derivation()
    assert sp.simplify(ts.alpha_hat - 2 * (sp.pi**2 - 8) / sp.pi**3) == 0
    dl = delta
    C_lin = 3 * (sp.pi**2 - 8) * sp.sqrt(dl - 1) / (4 * sp.pi * (dl - 2))  # alpha_hat h_c^2/h_1
    assert sp.simplify(ts.C_linear - C_lin) == 0
    C_half = (2 * (sp.pi**2 - 8) / sp.pi**3) * (sp.pi / 2) ** 2 / sp.sqrt(ts.h_2.subs(dl, 2))
    assert sp.simplify(ts.C_half - C_half) == 0


# ---------------------------------------------------------------------------- deep floats


def test_deep_series_against_spectral():
    for dv in (0.8, 1.2, 2.5):
        st = fs.branch_state(1e-9, dv)  # deep enough: residual ~ rho_0^2 ~ 1e-18
        assert fs.deep_chute_mean_velocity(st.h, dv) == pytest.approx(st.vbar, rel=1e-13)


def test_deep_series_residual_is_quadratic_in_rho0():
    # the O(rho_0) corrections cancel (module docstring): relative residual ~ K rho_0^2, so
    # residual(1e-3)/residual(1e-4) ~ 100 (a first-order residual would give ~10)
    res = []
    for r0 in (1e-3, 1e-4):
        st = fs.branch_state(r0, 0.8)
        res.append(1 - fs.deep_chute_mean_velocity(st.h, 0.8) / st.vbar)
    assert 70 < res[0] / res[1] < 130


def test_rho0_prefactor_and_profile_error():
    dv = 1.2
    c = fs.deep_chute_coefficients(dv)
    st = fs.branch_state(1e-10, dv)
    assert c.rho0_prefactor * math.exp(-c.kappa * st.h) == pytest.approx(1e-10, rel=1e-8)
    r0 = 3e-6
    prof = stationary.profile(r0, dv)
    z = flow.chebyshev_grid(prof.h, 200)
    err = np.max(np.abs(prof.rho_at(z) - fs.deep_chute_profile(z, prof.h, dv)))
    assert err / r0 == pytest.approx(0.5, abs=0.01)  # the missing mirror image, rho_0/2
    err_img = np.max(np.abs(prof.rho_at(z) - fs.deep_chute_profile(z, prof.h, dv, image=True)))
    assert err_img < 3 * r0**2 + 1e-14


# ---------------------------------------------------------------------------- onset laws


def _shot(r0, dv):
    """Independent shooting of Eq. (4) from the free surface (rho = r0, rho_z = 0) down to
    rho = 1, in the depth D = -z, carrying J = int D^2 (1 - rho) dD: (h, J)."""
    from scipy.integrate import solve_ivp

    def rhs(D, Y):
        r, rp, _ = Y
        return [rp, -r * (1 - r) * (r - dv), D * D * (1 - r)]

    def bed(D, Y):
        return Y[0] - 1.0
    bed.terminal, bed.direction = True, 1
    sol = solve_ivp(rhs, (0.0, 100.0), [r0, 0.0, 0.0], method="DOP853", events=bed,
                    rtol=1e-13, atol=1e-15)
    return float(sol.t_events[0][0]), float(sol.y_events[0][0][2])


def test_fold_scaling_subcritical():
    from scipy.optimize import minimize_scalar

    dv = 1.2
    f = fs.fold_scaling(dv)
    assert f.regime == "subcritical" and f.exponent == 0.5
    # h_s and rho_0* against an independent minimisation of the shot depth h(rho_0) (not
    # Eq. 8's quadrature): at the minimum h is flat, so h_s is as exact as one shot (~1e-12)
    # while rho_0* is found to ~sqrt(1e-12 h / h'') ~ 1e-6; vbar_s (which varies linearly
    # with rho_0 there) against the shot's own flux at theory's rho_0*
    best = minimize_scalar(lambda r: _shot(r, dv)[0], bounds=(0.3, 0.8), method="bounded",
                           options={"xatol": 1e-9})
    assert f.h_s == pytest.approx(_shot(best.x, dv)[0], rel=1e-10)
    assert f.rho0_star == pytest.approx(best.x, abs=1e-6)
    h_star, J_star = _shot(f.rho0_star, dv)
    assert f.vbar_s == pytest.approx(J_star / h_star, rel=1e-10)
    assert f.error < 1e-9
    # against the branch itself: (vbar - vbar_s)/sqrt(h - h_s) -> C, next term O(sqrt(h - h_s))
    eps = 1e-6 * f.h_s
    v = fs.flowing_state(f.h_s + eps, dv).vbar
    assert (v - f.vbar_s) / math.sqrt(eps) == pytest.approx(f.coefficient, rel=2e-3)
    assert float(f.increment(f.h_s + eps)) == pytest.approx(f.coefficient * math.sqrt(eps))


def test_fold_scaling_supercritical_and_critical():
    f = fs.fold_scaling(2.5)
    assert f.regime == "supercritical" and f.exponent == 1.0 and f.vbar_s == 0.0
    eps = 1e-5 * f.h_s
    v = fs.flowing_state(f.h_s + eps, 2.5).vbar
    assert v / eps == pytest.approx(f.coefficient, rel=1e-3)
    c = fs.fold_scaling(2.0)
    assert c.regime == "critical" and c.exponent == 0.5


def test_fold_scaling_gsin_is_a_prefactor():
    a, b = fs.fold_scaling(0.8), fs.fold_scaling(0.8, gsin_over_eta=0.3)
    assert b.coefficient == pytest.approx(0.3 * a.coefficient)
    assert b.vbar_s == pytest.approx(0.3 * a.vbar_s)
    assert b.h_s == a.h_s


# ---------------------------------------------------------------------------- branch


@pytest.mark.parametrize("dv", [0.8, 1.8, 2.5])
def test_mean_velocity_matches_direct_solution(dv):
    hs = fs.flowing_branch(dv).h_s
    for x in (1.01, 1.3, 3.7):
        st = fs.flowing_state(x * hs, dv)
        assert st.method == "spectral"
        assert stationary.profile(st.rho0, dv).h == pytest.approx(x * hs, rel=1e-12)
        # interpolation error estimate of the branch is ~1e-9 (FlowingBranch.interpolation_error)
        assert fs.mean_velocity(x * hs, dv) == pytest.approx(st.vbar, rel=1e-8)


def test_branch_regions_and_continuity():
    br = fs.flowing_branch(0.8)
    assert br.interpolation_error < 1e-8
    st = fs.flowing_state(1.001 * br.h_deep, 0.8)
    assert st.method == "deep-chute" and st.rho0 < 1e-8
    below, above = fs.mean_velocity(br.h_deep * (1 - 1e-12), 0.8), fs.mean_velocity(br.h_deep, 0.8)
    assert above == pytest.approx(below, rel=1e-10)
    sup = fs.flowing_branch(2.5)
    st = fs.flowing_state(0.5 * (sup.h_s + sup.h_near), 2.5)
    assert st.method == "small-amplitude" and 0 < 1 - st.rho0 < 1e-6
    assert fs.mean_velocity(sup.h_s, 2.5) == 0.0


def test_branch_state_classification():
    r_star = stationary.existence_limit(1.2).rho0
    assert fs.branch_state(0.9 * r_star, 1.2).branch == "flowing"
    above = fs.branch_state(min(1.2 * r_star, 0.99), 1.2)
    assert above.branch == "threshold"
    below = fs.branch_state(0.9 * r_star, 1.2)
    assert below.vbar > above.vbar  # the flowing state is more fluid
    assert fs.branch_state(0.9, 2.5).branch == "flowing"


def test_local_exponent_against_finite_differences():
    dv = 0.8
    hv = 3 * fs.flowing_branch(dv).h_s
    k = 1e-4
    fd = (math.log(fs.mean_velocity(hv * (1 + k), dv))
          - math.log(fs.mean_velocity(hv * (1 - k), dv))) / (math.log1p(k) - math.log1p(-k))
    assert fs.local_exponent(hv, dv) == pytest.approx(fd, abs=1e-5)
    vs, hs = fs.flowing_branch(dv).vbar_s, fs.flowing_branch(dv).h_s
    fd_inc = ((math.log(fs.mean_velocity(hv * (1 + k), dv) - vs)
               - math.log(fs.mean_velocity(hv * (1 - k), dv) - vs))
              / (math.log(hv * (1 + k) - hs) - math.log(hv * (1 - k) - hs)))
    assert fs.local_exponent(hv, dv, increment=True) == pytest.approx(fd_inc, abs=1e-5)


def test_local_exponent_limits():
    br = fs.flowing_branch(1.2)
    assert fs.local_exponent(br.h_s, 1.2) == math.inf
    assert fs.local_exponent(br.h_s, 1.2, increment=True) == 0.5
    assert fs.local_exponent(fs.flowing_branch(2.5).h_s, 2.5, increment=True) == 1.0
    M0 = fs.deep_chute_coefficients(1.2).M0
    n = fs.local_exponent(400.0, 1.2)
    assert (n - 2) * 400 / (3 * M0) == pytest.approx(1, abs=0.02)  # n ~ 2 + 3 M0/h
    assert np.all(fs.local_exponent(br.h_s * np.geomspace(1.001, 20, 12), 1.2) > 2)


def test_mean_velocity_array_and_prefactor():
    hs = fs.flowing_branch(1.2).h_s
    hh = hs * np.array([[1.5, 2.0], [4.0, 30.0]])
    v = fs.mean_velocity(hh, 1.2)
    assert v.shape == (2, 2) and np.all(np.diff(v.ravel()) > 0)
    assert np.allclose(fs.mean_velocity(hh, 1.2, gsin_over_eta=0.25), 0.25 * v, rtol=1e-15)
    assert isinstance(fs.mean_velocity(2 * hs, 1.2), float)


# ---------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("bad", [0.5, 0.2, float("nan"), float("inf"), "x"])
def test_bad_delta(bad):
    with pytest.raises(ValueError, match="delta"):
        fs.deep_chute_coefficients(bad)
    with pytest.raises(ValueError, match="delta"):
        fs.mean_velocity(5.0, bad)


def test_bad_depths_and_prefactor():
    hs = fs.flowing_branch(0.8).h_s
    with pytest.raises(ValueError, match="below h_s"):
        fs.mean_velocity(0.9 * hs, 0.8)
    with pytest.raises(ValueError, match="below h_s"):
        fs.flowing_state(0.9 * hs, 0.8)
    with pytest.raises(ValueError, match="finite"):
        fs.mean_velocity(float("nan"), 0.8)
    with pytest.raises(ValueError, match="gsin_over_eta"):
        fs.mean_velocity(2 * hs, 0.8, gsin_over_eta=-1.0)
    with pytest.raises(ValueError, match="gsin_over_eta"):
        fs.fold_scaling(0.8, gsin_over_eta=float("nan"))
    with pytest.raises(ValueError, match="h must be"):
        fs.deep_chute_mean_velocity(0.0, 0.8)
    with pytest.raises(ValueError, match=r"\[-h, 0\]"):
        fs.deep_chute_profile(0.5, 10.0, 0.8)
    with pytest.raises(ValueError, match="h must be"):
        fs.deep_chute_profile(-1.0, float("nan"), 0.8)
    with pytest.raises(ValueError, match="admissible"):
        fs.branch_state(1.5, 0.8)
    with pytest.raises(ValueError, match="below h_s"):
        fs.fold_scaling(0.8).increment(1.0)


def test_theory_module_imports_nothing_forbidden():
    src = Path(fs.__file__).read_text()
    for name in ("numerics", "verification", "figures", "matplotlib", "numba"):
        assert f"import {name}" not in src and f"from {name}" not in src
