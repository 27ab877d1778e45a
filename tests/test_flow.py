"""Tests of theory.flow: derivation of Eqs. (9)-(10) and the float velocity / flux."""

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from theory import flow
from theory.symbols import A, eta, g, h, varphi, z

RHO = flow.rho_of_z


# ---------------------------------------------------------------------------- derivation


def test_eq9_derived_as_printed():
    vd = flow.velocity_derivation("paper")
    assert sp.simplify(vd.sigma0_xz - g * sp.sin(varphi) * z) == 0  # Eq. (6)
    assert sp.simplify(vd.sigma_xz - g * sp.sin(varphi) * z) == 0
    assert vd.inertia == 0
    assert sp.simplify(vd.equation.lhs - eta * flow.v_x.diff(z)) == 0
    assert sp.simplify(vd.equation.rhs - g * sp.sin(varphi) * (1 - RHO) * z) == 0
    assert vd.no_slip == sp.Eq(flow.v_x.subs(z, -h), 0)


def test_eq9_consistent_reading_flips_sign():
    paper = flow.velocity_derivation("paper").equation.rhs
    consistent = flow.velocity_derivation("consistent").equation.rhs
    assert sp.simplify(paper + consistent) == 0


def test_eq2_xz_component_used():
    vd = flow.velocity_derivation("paper")
    expected = eta * flow.v_x.diff(z) + RHO * g * sp.sin(varphi) * z
    assert sp.simplify(vd.sigma_xz_eq2 - expected) == 0


def test_flux_single_integral_and_alpha():
    fd = flow.flux_derivation("paper")
    assert sp.simplify(fd.length + flow.zp) == 0  # int_{z'}^0 dz = -z'
    integrand = -g * sp.sin(varphi) / eta * z**2 * (1 - RHO)
    assert sp.simplify(fd.single_integral.function - integrand) == 0
    assert fd.single_integral.limits == ((z, -h, 0),)
    alpha = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)
    assert sp.simplify(fd.alpha - alpha) == 0
    assert sp.simplify(fd.ansatz_flux + alpha * h**3 * A) == 0  # J <= 0 as printed
    fc = flow.flux_derivation("consistent")
    assert sp.simplify(fc.ansatz_flux - alpha * h**3 * A) == 0


def test_swap_of_order_on_a_polynomial():
    # independent of the swap: evaluate the printed double integral directly for rho = z'^2
    fd = flow.flux_derivation("paper")
    zp = flow.zp
    dbl = fd.double_integral.replace(sp.Function("rho"), sp.Lambda(zp, zp**2)).doit()
    sgl = fd.single_integral.replace(sp.Function("rho"), sp.Lambda(z, z**2)).doit()
    assert sp.simplify(dbl - sgl) == 0


def test_bad_reading():
    with pytest.raises(ValueError, match="reading"):
        flow.velocity_derivation("sideways")


# ---------------------------------------------------------------------------- float path


def _v_quad(zi, rho_fn, G):
    return G * quad(lambda s: (1 - rho_fn(s)) * s, -3.0, zi, epsabs=1e-14, epsrel=1e-14)[0]


def test_fully_fluid_layer_exact():
    # rho = 0: v = G (z^2 - h^2)/2, J = -G h^3/3; the not-a-knot spline is exact for cubics
    h_, G = 2.0, 0.8
    zz = np.linspace(-h_, 0, 11)
    v = flow.velocity_profile(zz, np.zeros_like(zz), G)
    np.testing.assert_allclose(v, G * (zz**2 - h_**2) / 2, atol=1e-14)
    assert flow.flux(zz, np.zeros_like(zz), G) == pytest.approx(-G * h_**3 / 3, rel=1e-14)


def test_velocity_profile_spline_fourth_order():
    def rho_fn(s):
        return 1 - 0.6 * np.exp(s / 1.3) * np.sin(np.pi * (s + 3) / 6)

    errs = []
    for n in (61, 121, 241):
        zz = np.linspace(-3, 0, n)
        v = flow.velocity_profile(zz, rho_fn(zz), 1.0)
        ref = np.array([_v_quad(zi, rho_fn, 1.0) for zi in zz[::10]])
        errs.append(np.max(np.abs(v[::10] - ref)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.5), orders  # O(dz^4)
    assert np.all(v <= 0)


def test_velocity_profile_chebyshev_spectral():
    def rho_fn(s):
        return 1 - 0.6 * np.exp(s / 1.3) * np.sin(np.pi * (s + 3) / 6)

    zz = flow.chebyshev_grid(3.0, 40)
    v = flow.velocity_profile(zz, rho_fn(zz), 1.0, method="chebyshev")
    ref = np.array([_v_quad(zi, rho_fn, 1.0) for zi in zz])
    assert np.max(np.abs(v - ref)) < 1e-13  # analytic data: round-off only


def test_flux_matches_ansatz_and_conventions():
    A_, h_, G = 0.35, 2.7, 1.3
    zz = flow.chebyshev_grid(h_, 40)
    rho_ = 1 - A_ * np.cos(np.pi * zz / (2 * h_))
    alpha = 2 * (math.pi**2 - 8) / math.pi**3 * G
    J = flow.flux(zz, rho_, G, method="chebyshev")
    assert J == pytest.approx(-alpha * h_**3 * A_, rel=1e-13)
    assert flow.flux(zz, rho_, G, method="chebyshev", convention="downhill") == pytest.approx(-J)
    assert flow.flux_of_ansatz(A_, h_, G) == pytest.approx(-alpha * h_**3 * A_, rel=1e-14)
    assert flow.flux_of_ansatz(A_, h_, G, convention="downhill") == pytest.approx(
        alpha * h_**3 * A_, rel=1e-14)
    v_down = flow.velocity_profile(zz, rho_, G, method="chebyshev", convention="downhill")
    assert np.all(v_down >= 0) and v_down[0] == pytest.approx(0, abs=1e-15)


def test_flux_equals_integral_of_velocity():
    zz = flow.chebyshev_grid(2.0, 32)
    rho_ = 0.5 + 0.5 * np.tanh(-zz - 1)
    v = flow.velocity_profile(zz, rho_, method="chebyshev")
    cheb = np.polynomial.Chebyshev.fit(zz, v, deg=31, domain=[-2, 0])
    J_v = cheb.integ(lbnd=-2)(0.0)
    assert flow.flux(zz, rho_, method="chebyshev") == pytest.approx(J_v, rel=1e-12)


def test_flux_of_ansatz_arrays():
    out = flow.flux_of_ansatz(np.array([0.1, 0.2]), np.array([1.0, 2.0]))
    assert out.shape == (2,) and out[1] / out[0] == pytest.approx(16.0)


def test_chebyshev_grid():
    zz = flow.chebyshev_grid(2.0, 5)
    assert zz[0] == -2.0 and zz[-1] == 0.0 and np.all(np.diff(zz) > 0)
    assert zz[2] == pytest.approx(-1.0)


# ---------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "zz, rr, kw, match",
    [
        (np.linspace(-1, 0, 5), np.array([1, 1, np.nan, 1, 1.0]), {}, "finite"),
        (np.array([-1, -0.2, -0.5, 0.0]), np.ones(4), {}, "increasing"),
        (np.linspace(-1, -0.1, 5), np.ones(5), {}, "span"),
        (np.linspace(-1, 0, 5), np.full(5, 1.2), {}, r"\[0, 1\]"),
        (np.linspace(-1, 0, 3), np.ones(3), {}, "at least 4"),
        (np.linspace(-1, 0, 5), np.ones(4), {}, "equal length"),
        (np.linspace(-1, 0, 5), np.ones(5), {"method": "simpson"}, "method"),
        (np.linspace(-1, 0, 9), np.ones(9), {"method": "chebyshev"}, "Chebyshev-Lobatto"),
        (np.linspace(-1, 0, 5), np.ones(5), {"gsin_over_eta": -1.0}, "gsin_over_eta"),
        (np.linspace(-1, 0, 5), np.ones(5), {"gsin_over_eta": math.nan}, "gsin_over_eta"),
        (np.linspace(-1, 0, 5), np.ones(5), {"convention": "uphill"}, "convention"),
    ],
)
def test_bad_profile_input(zz, rr, kw, match):
    with pytest.raises(ValueError, match=match):
        flow.velocity_profile(zz, rr, **kw)
    with pytest.raises(ValueError, match=match):
        flow.flux(zz, rr, **kw)


@pytest.mark.parametrize("A_, h_, match", [(0.5, 0.0, "h must be > 0"), (1.5, 1.0, "A must"),
                                           (math.nan, 1.0, "finite")])
def test_bad_ansatz_input(A_, h_, match):
    with pytest.raises(ValueError, match=match):
        flow.flux_of_ansatz(A_, h_)


@pytest.mark.parametrize("h_, n", [(0.0, 5), (1.0, 2), (math.inf, 5), (1.0, 4.5)])
def test_bad_chebyshev_grid(h_, n):
    with pytest.raises(ValueError):
        flow.chebyshev_grid(h_, n)
