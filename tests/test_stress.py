"""Eq. (2): the stress tensor and its static / fluid limits."""

import numpy as np
import pytest
import sympy as sp

from theory import stress
from theory.symbols import delta, eta, rho


def test_limits_hold_exactly():
    lim = stress.stress_limits()
    assert lim.holds
    assert lim.static_residual.is_zero_matrix
    assert lim.fluid_residual.is_zero_matrix
    assert lim.diagonal_residual.is_zero_matrix


def test_fluid_shear_is_viscous_only():
    lim = stress.stress_limits()
    s0 = stress.static_stress_matrix()
    G = stress.velocity_gradient_matrix()
    for i in range(3):
        for j in range(3):
            if i != j:
                assert sp.simplify(lim.fluid_shear[i, j] - eta * (G[i, j] + G[j, i])) == 0
                assert not (lim.fluid_shear[i, j].free_symbols & set(s0))


def test_shear_static_part_scales_with_rho():
    sig = stress.stress_tensor()
    s0 = stress.static_stress_matrix()
    G = stress.velocity_gradient_matrix()
    static = sig.subs({gij: 0 for gij in G})
    assert sp.simplify(static[0, 2] - rho * s0[0, 2]) == 0
    assert sp.simplify(static[1, 1] - s0[1, 1]) == 0


def test_kronecker_is_not_the_control_parameter():
    assert delta not in stress.stress_tensor().free_symbols


def test_stress_against_a_hand_computation():
    """Eq. (2) evaluated by hand for one state: rho = 1/4, eta = 2, sigma0 = [[1, 2, 3],
    [2, 4, 5], [3, 5, 6]], v = (z, 0, x) so v_x,z = v_z,x = 1 and every other v_i,j = 0.
    Diagonal: sigma0_ii (rho + 1 - rho) = 1, 4, 6; shear: rho sigma0_ij plus, for xz,
    eta (1 + 1) = 4: xy = 2/4, yz = 5/4, xz = 3/4 + 4."""
    s0 = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]])
    G = np.zeros((3, 3))
    G[0, 2] = G[2, 0] = 1.0
    by_hand = np.array([[1.0, 0.5, 4.75], [0.5, 4.0, 1.25], [4.75, 1.25, 6.0]])
    assert np.array_equal(stress.stress(0.25, s0, G, 2.0), by_hand)
    exact = sp.Matrix(s0.astype(int).tolist()), sp.Matrix(G.astype(int).tolist())
    sym = stress.stress_tensor(sp.Rational(1, 4), *exact, 2)
    assert sym == sp.Matrix([[1, sp.Rational(1, 2), sp.Rational(19, 4)],
                             [sp.Rational(1, 2), 4, sp.Rational(5, 4)],
                             [sp.Rational(19, 4), sp.Rational(5, 4), 6]])


def test_stress_limits_detect_a_wrong_tensor(monkeypatch):
    """The limit check can fail: with the (1 - rho) delta_ij term dropped from the project's
    tensor, stress_limits finds that rho = 0 loses the static normal stresses sigma0_ii."""
    def wrong(rho_=rho, sigma0=None, grad_v=None, eta_=eta):
        s0 = stress.static_stress_matrix() if sigma0 is None else sp.Matrix(sigma0)
        G = stress.velocity_gradient_matrix() if grad_v is None else sp.Matrix(grad_v)
        return eta_ * (G + G.T) + rho_ * s0

    monkeypatch.setattr(stress, "stress_tensor", wrong)
    stress.stress_limits.cache_clear()
    try:
        lim = stress.stress_limits()
        assert not lim.holds
        s0 = stress.static_stress_matrix()
        assert lim.fluid_residual[0, 0] == -s0[0, 0]
        assert lim.static_residual.is_zero_matrix  # rho = 1 is still right
    finally:
        stress.stress_limits.cache_clear()


def test_numeric_stress_matches_symbolic():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(3, 3))
    s0 = a + a.T
    G = rng.normal(size=(3, 3))
    r, e = 0.3, 0.7
    num = stress.stress(r, s0, G, e)
    sym = stress.stress_tensor(sp.Float(r), sp.Matrix(s0), sp.Matrix(G), sp.Float(e))
    assert np.allclose(num, np.array(sym, dtype=float), rtol=1e-14, atol=1e-14)
    assert np.allclose(stress.stress(1.0, s0, np.zeros((3, 3))), s0)


@pytest.mark.parametrize(
    "args",
    [
        (np.nan, np.eye(3), np.zeros((3, 3))),
        (1.5, np.eye(3), np.zeros((3, 3))),
        (0.5, np.ones((2, 2)), np.zeros((3, 3))),
        (0.5, np.triu(np.ones((3, 3))), np.zeros((3, 3))),
        (0.5, np.eye(3), np.full((3, 3), np.nan)),
    ],
)
def test_numeric_stress_rejects_bad_input(args):
    with pytest.raises(ValueError):
        stress.stress(*args)
