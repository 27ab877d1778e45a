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


def test_a_wrong_tensor_is_detected():
    """The limit check can fail: drop the (1 - rho) delta_ij term and rho = 0 loses sigma0_ii."""
    s0, G = stress.static_stress_matrix(), stress.velocity_gradient_matrix()
    wrong = eta * (G + G.T) + rho * s0
    expected = eta * (G + G.T) + sp.diag(*[s0[i, i] for i in range(3)])
    assert not (wrong.subs(rho, 0) - expected).expand().is_zero_matrix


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
