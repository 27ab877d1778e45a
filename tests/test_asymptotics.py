"""theory.asymptotics: small-amplitude expansion (delta >= 2) and delta -> 1/2 asymptotics."""

import math

import mpmath as mp
import pytest
import sympy as sp

import theory
from theory import asymptotics, stationary
from theory.symbols import delta


def test_small_amplitude_coefficients_against_quadrature():
    h0, h1, h2 = asymptotics.small_amplitude_coefficients(2)
    assert sp.simplify(h0 - sp.pi / (2 * sp.sqrt(delta - 1))) == 0
    # at delta = 2 the potential is even about rho = 1 (a2 = 2 - delta = 0), so odd orders
    # vanish and the remainder is O(a^4): ratio 16 there, 8 elsewhere
    for d, (lo, hi) in ((1.3, (7, 9)), (2.0, (14, 18)), (3.0, (7, 9))):
        def remainder(a, d=d):
            approx = sum(float(c.subs(delta, d)) * a**k for k, c in enumerate((h0, h1, h2)))
            return abs(stationary.h_of_rho0(1 - a, d) - approx)

        # the remainder is O(a^3): halving a divides it by ~8 (a wrong h_2 would give ~4)
        ratio = remainder(2e-3) / remainder(1e-3)
        assert lo < ratio < hi


def test_supercritical_threshold_and_gap_coefficient():
    assert asymptotics.supercritical_delta() == 2
    C = asymptotics.hs_near_two_coefficient()
    assert sp.simplify(C - sp.Rational(16, 27) / sp.pi) == 0
    # against the exact h_s: (h_c - h_s)/(2 - delta)^2 -> C with O(2 - delta) corrections
    for s in (1e-2, 1e-3):
        e = theory.existence_limit(2 - s)
        assert (e.h_c - e.h_s) / s**2 == pytest.approx(float(C), rel=5 * s)


def test_near_half_constant_is_sqrt2_log12():
    c = theory.hs_near_half_constant()
    assert sp.simplify(c - sp.sqrt(2) * sp.log(12)) == 0
    nxt = asymptotics.hs_near_half_next_term()
    eps = asymptotics.near_half_derivation()["eps"]
    assert sp.simplify(nxt + sp.Rational(2, 3) * sp.sqrt(6) * sp.sqrt(eps)) == 0


@pytest.mark.parametrize("k", [4, 6, 8])
def test_asymptote_against_exact_h_s(k):
    eps = 10.0**-k
    with mp.workdps(40):
        d = mp.mpf(1) / 2 + mp.mpf(10) ** -k
    exact = float(theory.existence_limit(d, digits=20).h_s)
    one = asymptotics.hs_near_half(d, terms=1)
    two = asymptotics.hs_near_half(d, terms=2)
    # one term misses ~1.63 sqrt(eps); two terms leave O(eps log eps)
    assert abs(exact - one) == pytest.approx(1.633 * math.sqrt(eps), rel=0.01)
    assert abs(exact - two) < 20 * eps * abs(math.log(eps))


def test_near_half_input_errors():
    with pytest.raises(ValueError):
        asymptotics.hs_near_half(0.4)
    with pytest.raises(ValueError):
        asymptotics.hs_near_half(0.6, terms=3)
