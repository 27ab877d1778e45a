"""Tests of theory.mass: depth-integrated continuity (Eq. 13), alpha, and the slope coupling."""

import math

import numpy as np
import pytest
import sympy as sp

import theory
from theory import mass
from theory.symbols import eta, g, phi0, phi1, varphi


def test_lazy_api_name():
    assert theory.alpha_coefficient is mass.alpha_coefficient


def test_continuity_residual_vanishes():
    c = mass.depth_integrated_continuity()
    assert c.residual == 0
    assert c.equation_13.lhs.args[1][0] == sp.Symbol("t", real=True)


def test_residual_needs_the_kinematic_condition():
    # without the free-surface condition the balance does not close: the test can fail
    c = mass.depth_integrated_continuity()
    assert sp.simplify(c.depth_integral) != 0
    w_s = next(k for k in c.kinematic if "s(" in str(k))
    assert "Derivative(s(x, y, t), t)" in str(c.kinematic[w_s])


def test_alpha():
    alpha = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)
    assert sp.simplify(mass.alpha_coefficient() - alpha) == 0
    value = float(alpha.subs({g: 1, eta: 1, varphi: sp.pi / 2}))
    assert value == pytest.approx(0.1205952, abs=1e-7)  # 2 (pi^2 - 8)/pi^3


def test_slope_coupling_symbolic():
    sc = mass.slope_coupling()
    T = sp.tan(varphi)
    assert sc.surface_traction.is_zero_matrix
    assert mass.zeta not in sc.phi.free_symbols
    assert sp.simplify(sc.phi - (T - mass.K * mass.m) / (1 - mass.m * T)) == 0
    assert sp.simplify(sc.beta - (mass.K - T**2) / (phi1 - phi0)) == 0
    assert sp.simplify(sc.beta_geometric - (1 + T**2) / (phi1 - phi0)) == 0
    assert sp.simplify(sc.K_paper - (1 + T**2)) == 0
    # m = 0 gives Eq. (6): sigma_zz = -g cos z, sigma_xz = g sin z (zeta = z there)
    assert sp.simplify(sc.sigma_zz.subs(mass.m, 0) + g * sp.cos(varphi) * mass.zeta) == 0
    assert sp.simplify(sc.sigma_xz.subs(mass.m, 0) - g * sp.sin(varphi) * mass.zeta) == 0


def test_slope_coupling_planar_numeric():
    # independent: planar surface z = m x, stresses linear in (z - m x), linear solve
    vph, K_, m_ = 0.47, 0.8, 0.03
    P, T = np.linalg.solve([[1, m_], [K_ * m_, 1]], [math.cos(vph), math.sin(vph)])
    # p = P (m x - z), tau = T (z - m x):  -P - T m = -cos  and  T + K P m = sin
    sc = mass.slope_coupling()
    phi_sym = float(sc.phi.subs({varphi: vph, mass.K: K_, mass.m: m_}))
    assert T / P == pytest.approx(phi_sym, rel=1e-14)


def test_beta_coefficient():
    T = sp.tan(varphi)
    assert sp.simplify(mass.beta_coefficient() - (1 - T**2) / (phi1 - phi0)) == 0
    assert sp.simplify(mass.beta_coefficient(mass.K) - mass.slope_coupling().beta) == 0
    # small-angle limit is the paper's 1/(phi1 - phi0)
    assert sp.limit(mass.beta_coefficient(), varphi, 0) == 1 / (phi1 - phi0)


@pytest.mark.parametrize("bad", [0, -1, sp.nan, sp.oo])
def test_beta_coefficient_bad_K(bad):
    with pytest.raises(ValueError, match="K"):
        mass.beta_coefficient(bad)


def _phi_planar(vph: float, K_: float, m_: float) -> float:
    """|sigma_xz / sigma_zz| below a planar surface of slope m: Eq. (5) with sigma_xx =
    K sigma_zz and stresses linear in (z - m x), solved as a 2x2 linear system (no sympy)."""
    P, T = np.linalg.solve([[1, m_], [K_ * m_, 1]], [math.cos(vph), math.sin(vph)])
    return T / P


@pytest.mark.parametrize("vph, K_", [(math.radians(30), 1.0), (math.radians(30), 2.0),
                                     (0.47, 0.8), (0.2, 1.3)])
def test_beta_value_bed_is_the_slope_derivative_of_phi(vph, K_):
    """beta (phi_1 - phi_0) = -d phi / d h_x at h_x = 0: a central difference of the
    independent planar solve (truncation ~ m^2 = 1e-10, round-off ~ 1e-16/m = 1e-11)."""
    p0, p1, dm = 0.4, 0.8, 1e-5
    deriv = (_phi_planar(vph, K_, dm) - _phi_planar(vph, K_, -dm)) / (2 * dm)
    assert mass.beta_value(vph, p0, p1, K_=K_) == pytest.approx(-deriv / (p1 - p0), rel=1e-8)


def test_beta_value_geometric_is_the_slope_derivative_of_the_surface_angle():
    vph, p0, p1, dm = 0.47, 0.4, 0.8, 1e-5
    # phi(m) = tan(varphi - arctan m): central difference in m
    deriv = (math.tan(vph - math.atan(dm)) - math.tan(vph - math.atan(-dm))) / (2 * dm)
    assert mass.beta_value(vph, p0, p1, reading="geometric") == pytest.approx(
        -deriv / (p1 - p0), rel=1e-8)


def test_beta_value_hand_values_and_limits():
    # at 30 deg tan^2 = 1/3: K = 1 gives (2/3)/0.4 = 5/3, the geometric reading (4/3)/0.4
    vph, p0, p1 = math.radians(30), 0.4, 0.8
    assert mass.beta_value(vph, p0, p1) == pytest.approx(5 / 3, rel=1e-14)
    assert mass.beta_value(vph, p0, p1, reading="geometric") == pytest.approx(10 / 3, rel=1e-14)
    assert mass.beta_value(vph, p0, p1, reading="paper") == 2.5  # 1/(0.8 - 0.4) as printed
    # small inclination, K = 1: both derived readings tend to the printed 1/(phi_1 - phi_0)
    for reading in ("bed", "geometric"):
        assert mass.beta_value(1e-6, p0, p1, reading=reading) == pytest.approx(2.5, rel=1e-11)
    # K = 1 + tan^2 varphi makes the bed reading equal the printed value at any angle
    assert mass.beta_value(0.6, p0, p1, K_=1 / math.cos(0.6) ** 2) == pytest.approx(
        2.5, rel=1e-14)


@pytest.mark.parametrize(
    "args, kw, match",
    [((2.0, 0.4, 0.8), {}, "varphi"), ((0.5, 0.8, 0.4), {}, "phi_0 < phi_1"),
     ((0.5, 0.4, 0.8), {"K_": 0.0}, "K"), ((math.nan, 0.4, 0.8), {}, "finite"),
     ((0.5, 0.4, 0.8), {"reading": "lateral"}, "reading")],
)
def test_beta_value_errors(args, kw, match):
    with pytest.raises(ValueError, match=match):
        mass.beta_value(*args, **kw)


def test_beta_value_takes_any_real_number_and_refuses_the_rest():
    import numpy as np

    ref = mass.beta_value(0.3, 0.3, 0.5)
    assert mass.beta_value(np.float32(0.3), np.float64(0.3), 0.5) == pytest.approx(ref, rel=1e-6)
    for bad in (True, "0.3", float("nan"), 1j):
        with pytest.raises(ValueError, match="finite real number"):
            mass.beta_value(bad, 0.3, 0.5)
