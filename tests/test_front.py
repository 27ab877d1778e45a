"""The exact travelling front of Eq. (4) and speed selection outside 0 < delta < 1."""


import numpy as np
import pytest
import sympy as sp

from theory import front
from theory.model import reaction
from theory.symbols import delta, t, x

SQ2 = np.sqrt(2.0)


def test_derived_speed_and_width():
    fd = front.front_derivation()
    assert fd.kappa == sp.sqrt(2) / 2
    assert sp.simplify(fd.speed - (1 - 2 * delta) / sp.sqrt(2)) == 0
    assert {k for k, _ in fd.solutions} == {sp.sqrt(2) / 2, -sp.sqrt(2) / 2}


def test_residual_exactly_zero():
    fd = front.front_derivation()
    assert fd.residual == 0
    assert sp.cancel(front.pde_residual(fd.profile)) == 0


def test_wrong_speed_leaves_a_residual():
    wrong = front.front_ansatz(sp.sqrt(2) / 2, (1 + 2 * delta) / sp.sqrt(2))
    assert sp.cancel(front.pde_residual(wrong)) != 0


def test_maxwell_point_and_energy_identity():
    fd = front.front_derivation()
    assert fd.maxwell_delta == sp.Rational(1, 2)
    assert sp.simplify(fd.energy_speed - fd.speed) == 0
    assert sp.simplify(fd.potential_gap - (1 - 2 * delta) / 12) == 0


def test_front_speed_values():
    assert front.front_speed(0.5) == pytest.approx(0.0, abs=1e-15)
    assert front.front_speed(0.0) == pytest.approx(1 / SQ2, rel=1e-15)
    d = np.array([0.1, 0.25, 0.9])
    assert np.allclose(front.front_speed(d), (1 - 2 * d) / SQ2, rtol=1e-15, atol=0)
    assert isinstance(front.front_speed(0.3), float)


@pytest.mark.parametrize("bad", [np.nan, -0.1, 1.1, np.array([0.2, 2.0])])
def test_front_speed_rejects(bad):
    with pytest.raises(ValueError):
        front.front_speed(bad)


def test_selection_derivation():
    sd = front.front_selection_derivation()
    assert sd.pushed_pulled_delta == sp.Rational(-1, 2)
    assert sd.pushed_pulled_delta_solid == sp.Rational(3, 2)
    assert sd.symmetry_residual == 0
    assert sd.bistable == (0, 1)
    # V_exact >= c_lin for all delta < 0: the selection criterion is the decay rate
    for dv in (-0.1, -0.5, -2.0):
        assert float(sd.speed_excess.subs(delta, dv)) >= -1e-15


def test_linear_spreading_speed_against_kpp_by_hand():
    """Hand derivation (KPP): u = exp(-k (x - c t)) in u_t = u_xx + r u gives k c = k^2 + r,
    c(k) = k + r/k, minimal at k = sqrt(r): c_lin = 2 sqrt(r), with r = f'(0) = -delta into
    rho = 0 and r = f'(1) = delta - 1 into rho = 1 (f = rho (1 - rho)(rho - delta))."""
    sd = front.front_selection_derivation()
    k = sp.Symbol("k", positive=True)
    assert sp.simplify(sd.leading_edge_speed - (k - delta / k)) == 0
    assert sp.simplify(sd.leading_edge_speed_solid - (k + (delta - 1) / k)) == 0
    assert sp.simplify(sd.c_lin - 2 * sp.sqrt(-delta)) == 0
    assert sp.simplify(sd.c_lin_solid - 2 * sp.sqrt(delta - 1)) == 0
    # the two derivations are independent; the symmetry rho -> 1 - rho relates them
    assert sp.simplify(sd.c_lin_solid - sd.c_lin.subs(delta, 1 - delta)) == 0


@pytest.mark.parametrize("dv", [-0.3, -2.0, 1.7, 4.0])
def test_c_lin_is_the_minimum_over_k(dv):
    """A brute-force scan of the derived c(k) finds the derived c_lin (no formula assumed)."""
    sd = front.front_selection_derivation()
    expr = sd.leading_edge_speed if dv < 0 else sd.leading_edge_speed_solid
    c_k = sp.lambdify(sp.Symbol("k", positive=True), expr.subs(delta, dv), "numpy")
    ks = np.geomspace(1e-3, 1e2, 400001)
    assert np.min(c_k(ks)) == pytest.approx(front.front_selection(dv).c_lin, rel=1e-9)


def test_bistable_interval_from_the_rates():
    assert front.bistable_interval() == (0.0, 1.0)
    assert np.isnan(front.front_selection(0.5).c_lin)


@pytest.mark.parametrize(
    "d, expected, regime",
    [(-2.0, 2 * np.sqrt(2.0), "pulled"), (-0.5, SQ2, "pushed"), (-0.2, 1.4 / SQ2, "pushed"),
     (0.3, 0.4 / SQ2, "bistable"), (1.4, -1.8 / SQ2, "pushed"), (3.0, -2 * SQ2, "pulled")],
)
def test_selected_speed(d, expected, regime):
    assert front.selected_front_speed(d) == pytest.approx(expected, rel=1e-14)
    sel = front.front_selection(d)
    assert sel.regime == regime
    assert sel.speed == pytest.approx(expected, rel=1e-14)


def test_selected_speed_continuous_and_array():
    d = np.array([-0.5 - 1e-9, -0.5, 1.5, 1.5 + 1e-9])
    v = front.selected_front_speed(d)
    assert abs(v[0] - v[1]) < 1e-8 and abs(v[2] - v[3]) < 1e-8
    inside = np.linspace(0, 1, 11)
    assert np.allclose(front.selected_front_speed(inside), front.front_speed(inside))


def test_selection_rejects():
    with pytest.raises(ValueError):
        front.selected_front_speed(np.nan)
    with pytest.raises(ValueError):
        front.front_selection(np.array([0.1, 0.2]))


def test_profile_solves_eq4_numerically():
    """Finite differences of the numeric profile against Eq. (4), h^2-accurate."""
    d, hx, ht = 0.3, 1e-3, 1e-3
    xs = np.linspace(-8, 8, 33)
    r = front.front_profile(xs, 1.0, d)
    r_t = (front.front_profile(xs, 1 + ht, d) - front.front_profile(xs, 1 - ht, d)) / (2 * ht)
    r_xx = (front.front_profile(xs + hx, 1.0, d) - 2 * r + front.front_profile(xs - hx, 1.0, d))
    r_xx /= hx**2
    f = sp.lambdify(sp.Symbol("rho", real=True), reaction(delta_=d))
    assert np.max(np.abs(r_t - r_xx - f(r))) < 1e-6  # O(h^2) ~ 1e-7, rounding ~ 1e-10
    assert front.front_profile(-1e4) == pytest.approx(1.0)
    assert front.front_profile(1e4) == pytest.approx(0.0)


def test_ansatz_variables():
    assert front.front_ansatz().free_symbols == {front.kappa, front.V, x, t}

