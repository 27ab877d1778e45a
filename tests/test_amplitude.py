"""Tests of theory.amplitude: Galerkin projection (Eqs. 11-12) and the fold of the AE."""

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import theory
from theory import amplitude as am
from theory.symbols import A, delta, h, t, x, y

ROOT = Path(__file__).resolve().parents[1]


def test_lazy_api_name():
    assert theory.amplitude_coefficients is am.amplitude_coefficients


def test_projection_steps():
    gp = am.galerkin_projection()
    assert gp.boundary == (0, 0)  # rho(-h) = 1 and rho_z(0) = 0
    assert sp.simplify(gp.norm - h / 2) == 0
    assert sp.simplify(gp.mode_integrals[3] - 4 * h / (3 * sp.pi)) == 0
    assert sp.simplify(gp.mode_integrals[4] - 3 * h / 8) == 0


def test_coefficients_of_eq12():
    co = am.amplitude_coefficients()
    assert sp.simplify(co.lambda_ - (delta - 1 - sp.pi**2 / (4 * h**2))) == 0
    assert sp.simplify(co.quadratic - 8 * (2 - delta) / (3 * sp.pi)) == 0
    assert co.cubic == sp.Rational(3, 4)
    assert co.diffusion == 1
    Af = am.A_xyt
    rhs = (co.lambda_ * Af + Af.diff(x, 2) + Af.diff(y, 2) + co.quadratic * Af**2
           - sp.Rational(3, 4) * Af**3)
    assert co.equation.lhs == Af.diff(t)
    assert sp.simplify(co.equation.rhs - rhs) == 0


def test_projection_numeric_independent():
    # project Eq. (4) numerically (Gauss-Legendre) for a uniform A and compare
    co = am.amplitude_coefficients()
    d_, h_, A_ = 1.35, 2.2, 0.4
    xg, wg = np.polynomial.legendre.leggauss(30)
    zz, ww = -h_ * (1 - xg) / 2, wg * h_ / 2
    c = np.cos(np.pi * zz / (2 * h_))
    rho_ = 1 - A_ * c
    f = rho_ * (1 - rho_) * (rho_ - d_) + A_ * (np.pi / (2 * h_)) ** 2 * c
    A_t = -(2 / h_) * np.sum(ww * f * c)
    ref = sp.lambdify((delta, h, A), co.lambda_ * A + co.quadratic * A**2 - co.cubic * A**3)
    assert A_t == pytest.approx(ref(d_, h_, A_), rel=1e-13)


def test_fold_derivation():
    fd = am.fold_derivation()
    assert sp.simplify(fd.lambda_sn + 64 * (2 - delta) ** 2 / (27 * sp.pi**2)) == 0
    assert sp.simplify(fd.A_sn - 16 * (2 - delta) / (9 * sp.pi)) == 0
    assert sp.simplify(fd.gap_coefficient - sp.Rational(16, 27) / sp.pi) == 0
    assert sp.simplify(fd.h_c - sp.pi / (2 * sp.sqrt(delta - 1))) == 0  # Eq. (7)
    ds = float(fd.delta_star)
    assert 0.33 < ds < 0.332
    assert float((sp.pi**2 / (4 * fd.h_sn**2)).subs(delta, fd.delta_star)) == pytest.approx(
        0, abs=1e-13)


def _uniform_states(d_, h_):
    """Real positive roots of lambda + b A - c A^2 (numpy.roots: independent of the fold)."""
    lam_ = d_ - 1 - math.pi**2 / (4 * h_**2)
    b = 8 * (2 - d_) / (3 * math.pi)
    r = np.roots([-0.75, b, lam_])
    return [float(v.real) for v in r if abs(v.imag) < 1e-12 and v.real > 0]


@pytest.mark.parametrize("d_", [0.6, 1.0, 1.5, 1.9])
def test_fold_is_where_states_appear(d_):
    fold = am.amplitude_fold(d_)
    assert len(_uniform_states(d_, fold.h * (1 - 1e-6))) == 0
    above = _uniform_states(d_, fold.h * (1 + 1e-6))
    assert len(above) >= 1
    assert np.mean(above) == pytest.approx(fold.A, rel=1e-2)
    assert not fold.supercritical


@pytest.mark.parametrize("d_", [2.0, 2.5, 4.0])
def test_supercritical_for_delta_ge_2(d_):
    fold = am.amplitude_fold(d_)
    assert fold.supercritical and fold.A == 0.0
    assert fold.h == pytest.approx(math.pi / (2 * math.sqrt(d_ - 1)), rel=1e-15)
    assert _uniform_states(d_, fold.h * 0.999) == []
    assert len(_uniform_states(d_, fold.h * 1.001)) == 1


def test_no_fold_below_delta_star():
    fold = am.amplitude_fold(0.2)
    assert fold.h == math.inf and math.isnan(fold.A) and fold.h_c == math.inf
    assert _uniform_states(0.2, 1e6) == []


def test_fold_gap_near_two():
    s = 1e-3
    fold = am.amplitude_fold(2 - s)
    assert (fold.h_c - fold.h) / s**2 == pytest.approx(16 / (27 * math.pi), rel=1e-2)


def test_fold_arrays():
    fold = am.amplitude_fold(np.array([0.2, 1.0, 3.0]))
    assert fold.h.shape == (3,)
    assert np.isinf(fold.h[0]) and np.isfinite(fold.h[1:]).all()
    assert list(fold.supercritical) == [False, False, True]


@pytest.mark.parametrize("bad", [math.nan, math.inf, [1.0, math.nan]])
def test_fold_bad_delta(bad):
    with pytest.raises(ValueError, match="finite"):
        am.amplitude_fold(bad)


# -- last: uses theory.stationary (the exact h_s of Eq. 8), written by the lead engineer


def test_fold_against_exact_existence_limit():
    cmp_ = am.compare_fold_with_existence_limit([0.8, 1.2, 1.9])
    assert np.all(cmp_.rel_error < 0)  # the AE fold lies below h_s
    assert abs(cmp_.rel_error[0]) < 5e-3 and abs(cmp_.rel_error[-1]) < 1e-7
    with pytest.raises(ValueError, match="> 1/2"):
        am.compare_fold_with_existence_limit([0.5])

