"""Eq. (7): eigenmodes of the linearised Eq. (4) about rho = 1 in the chute."""

import numpy as np
import pytest
import sympy as sp

from theory import chute_stability as nc
from theory.symbols import delta, h, z


def test_linearisation_and_bc_determinants():
    d = nc.neutral_curve_derivation()
    assert d.linear_rate == delta - 1
    assert sp.simplify(d.det_oscillatory - nc.k * sp.cos(nc.k * h)) == 0
    assert d.det_linear != 0
    # cosh-type modes: determinant is -2 q cosh(q h), never zero
    assert sp.simplify((d.det_exponential + 2 * nc.q * sp.cosh(nc.q * h)).rewrite(sp.exp)) == 0


def test_roots_and_modes():
    d = nc.neutral_curve_derivation()
    assert d.roots_kh == tuple((2 * j + 1) * sp.pi / 2 for j in range(8))
    assert d.bc_residuals == (0, 0)
    assert sp.simplify(nc.eigenmode(0) - sp.cos(sp.pi * z / (2 * h))) == 0
    assert sp.simplify(nc.eigenmode(2) - sp.cos(5 * sp.pi * z / (2 * h))) == 0


def test_eigenvalues_and_neutral_curve():
    d = nc.neutral_curve_derivation()
    assert sp.simplify(d.growth_rate - (delta - 1 - sp.pi**2 / (4 * h**2))) == 0
    assert sp.simplify(nc.eigenvalue(1) - (delta - 1 - 9 * sp.pi**2 / (4 * h**2))) == 0
    assert sp.simplify(d.h_c - sp.pi / (2 * sp.sqrt(delta - 1))) == 0
    assert sp.simplify(d.h_threshold.subs(nc.n, 3) - 7 * d.h_c) == 0
    assert sp.simplify(d.hc_gt_one_below - (1 + sp.pi**2 / 4)) == 0


def test_mode_satisfies_the_linear_problem():
    d = nc.neutral_curve_derivation()
    u = d.mode
    res = d.eigenvalue * u - sp.diff(u, z, 2) - d.linear_rate * u
    assert sp.simplify(res) == 0


def test_neutral_curve_values():
    assert nc.neutral_curve(2.0) == pytest.approx(np.pi / 2, rel=1e-15)
    assert nc.neutral_curve(5.0) == pytest.approx(np.pi / 4, rel=1e-15)
    assert nc.neutral_curve(5.0) < 1  # the aside "h_c > 1" fails here
    out = nc.neutral_curve(np.array([0.5, 1.0, 1.25]))
    assert np.isinf(out[0]) and np.isinf(out[1]) and out[2] == pytest.approx(np.pi)
    assert nc.critical_delta_for_unit_hc() == pytest.approx(1 + np.pi**2 / 4)
    assert nc.mode_threshold(2.0, 1) == pytest.approx(3 * np.pi / 2)


def test_growth_rate_zero_on_neutral_curve():
    for dv in (1.1, 2.0, 4.0):
        assert nc.growth_rate(nc.neutral_curve(dv), dv) == pytest.approx(0.0, abs=1e-14)
        assert nc.growth_rate(nc.mode_threshold(dv, 2), dv, n=2) == pytest.approx(0, abs=1e-14)
    hh = np.array([0.5, 1.0, 2.0])
    assert np.allclose(nc.growth_rate(hh, 1.5), 0.5 - np.pi**2 / (4 * hh**2), rtol=1e-15)


def test_mode_stability():
    ms = nc.mode_stability(1.5, 10.0)
    assert not ms.stable and ms.unstable_modes == 2  # (2n+1) h_c < 10 for n = 0, 1
    assert nc.mode_stability(0.9, 100.0).stable


@pytest.mark.parametrize(
    "fn, args, kw",
    [
        (nc.neutral_curve, (np.nan,), {}),
        (nc.neutral_curve, (np.array([1.5, np.nan]),), {}),
        (nc.growth_rate, (0.0, 1.5), {}),
        (nc.growth_rate, (-1.0, 1.5), {}),
        (nc.growth_rate, (1.0, np.nan), {}),
        (nc.growth_rate, (1.0, 1.5), {"n": -1}),
        (nc.growth_rate, (1.0, 1.5), {"n": 1.5}),
        (nc.eigenmode, (True,), {}),
        (nc.mode_stability, (1.5, -2.0), {}),
    ],
)
def test_bad_input(fn, args, kw):
    with pytest.raises(ValueError):
        fn(*args, **kw)


def test_public_api_names():
    """The names the rest of the project relies on resolve to the derived functions."""
    import theory
    import theory.chute_stability  # noqa: F401

    assert theory.neutral_curve(2.0) == pytest.approx(np.pi / 2)
    assert theory.neutral_curve(2.0) == pytest.approx(np.pi / 2)
    assert theory.front_speed(0.5) == pytest.approx(0.0, abs=1e-15)
