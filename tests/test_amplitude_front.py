"""Tests of the exact front of the amplitude equation (theory.amplitude.front_derivation,
amplitude_front, amplitude_maxwell_depth)."""

import math

import numpy as np
import pytest
import sympy as sp

from theory import amplitude as am
from theory.symbols import delta

C = 0.75


def _bc(d):
    return 8 * (2 - d) / (3 * math.pi), C


def test_derivation_kappa_and_v():
    fd = am.front_derivation()
    A1, A2, c = sp.symbols("A_1 A_2 c", positive=True)
    assert sp.simplify(fd.kappa - A2 * sp.sqrt(c / 2)) == 0
    assert sp.simplify(fd.v - sp.sqrt(c / 2) * (A2 - 2 * A1)) == 0
    # the residual (linear in phi) vanishes with these kappa, v
    phi = sp.Symbol("phi", positive=True)
    kap, v = sp.Symbol("kappa", positive=True), sp.Symbol("v", real=True)
    assert sp.simplify(fd.residual.subs({kap: fd.kappa, v: fd.v})) == 0
    assert sp.Poly(fd.residual, phi).degree() == 1


def test_maxwell_lambda_and_depth():
    fd = am.front_derivation()
    b = 8 * (2 - delta) / (3 * sp.pi)
    assert sp.simplify(fd.lambda_maxwell + 2 * b**2 / (9 * sp.Rational(3, 4))) == 0
    for d in (1.2, 1.6, 1.9):
        hm = am.amplitude_maxwell_depth(d)
        fold = am.amplitude_fold(d)
        assert fold.h < hm < fold.h_c
        fr = am.amplitude_front(d, hm)
        assert abs(fr.v) < 1e-12  # v = 0 there (to round-off in A_1, A_2 ~ 0.1 - 1)
        assert fr.A_2 == pytest.approx(2 * fr.A_1, rel=1e-12)


def test_front_values_and_unpacking():
    d, hv = 1.8, 1.75
    fr = am.amplitude_front(d, hv)
    A1, A2, v, kappa = fr
    b, c = _bc(d)
    lam = d - 1 - math.pi**2 / (4 * hv**2)
    # roots of c A^2 - b A - lambda, typed in independently
    r = np.sort(np.roots([c, -b, -lam]))
    assert (A1, A2) == pytest.approx(tuple(r), rel=1e-13)
    assert v == pytest.approx(math.sqrt(c / 2) * (A2 - 2 * A1), rel=1e-13)
    assert kappa == pytest.approx(A2 * math.sqrt(c / 2), rel=1e-13)
    assert fr.lambda_ == pytest.approx(lam, rel=1e-13)


def test_front_solves_the_ae_numerically():
    # A(x - v t) with finite differences (step 1e-3, error ~1e-7 relative): residual of
    # -v A' - A'' - (lambda A + b A^2 - c A^3) at a few points, well below the terms' size
    d, hv = 1.6, 1.99
    fr = am.amplitude_front(d, hv)
    b, c = _bc(d)
    xi = np.linspace(-30, 30, 61) / fr.kappa
    e = 1e-3 / fr.kappa

    def G(s):
        return fr.A_2 / (1 + np.exp(fr.kappa * s))

    d1 = (G(xi + e) - G(xi - e)) / (2 * e)
    d2 = (G(xi + e) - 2 * G(xi) + G(xi - e)) / e**2
    A = G(xi)
    res = -fr.v * d1 - d2 - (fr.lambda_ * A + b * A**2 - c * A**3)
    scale = np.max(np.abs(d2))
    assert np.max(np.abs(res)) < 1e-5 * scale


def test_sign_of_v_across_the_band():
    d = 1.7
    fold, hm = am.amplitude_fold(d), am.amplitude_maxwell_depth(d)
    below = am.amplitude_front(d, 0.5 * (fold.h + hm))
    above = am.amplitude_front(d, 0.5 * (hm + fold.h_c))
    assert below.v < 0 < above.v  # shrinks below the Maxwell depth, spreads above


@pytest.mark.parametrize("d, hv", [(1.8, 1.7), (1.8, 1.8), (2.0, 1.6), (2.3, 1.6)])
def test_outside_the_band_refused(d, hv):
    with pytest.raises(ValueError, match="bistable|>= 2"):
        am.amplitude_front(d, hv)


def test_maxwell_edge_cases():
    with pytest.raises(ValueError, match=">= 2"):
        am.amplitude_maxwell_depth(2.0)
    with pytest.raises(ValueError, match="finite"):
        am.amplitude_maxwell_depth(float("nan"))
    # delta - 1 + 2 b^2/(9c) <= 0: lambda(h) < lambda_M at every depth, no depth with v >= 0
    k = 2 * (8 / (3 * math.pi)) ** 2 / (9 * C)  # 2 b^2/(9c) = k (2 - delta)^2
    s = (1 - math.sqrt(1 - 4 * k)) / (2 * k)  # root of 1 - s + k s^2 (s = 2 - delta)
    assert am.amplitude_maxwell_depth(2 - s - 1e-9) == math.inf
    assert math.isfinite(am.amplitude_maxwell_depth(2 - s + 1e-6))
    assert am.amplitude_maxwell_depth(0.3) == math.inf
