"""numerics.rho.newton (Newton's method, the bordered matrix) and numerics.rho.model's
derivatives of f, on small systems with known solutions."""

import math

import numpy as np
import pytest
import scipy.sparse as sps

from numerics.rho.model import d2f, df, f
from numerics.rho.newton import ConvergenceError, bordered_matrix, newton_solve


def test_df_and_d2f_are_the_derivatives_of_f():
    rho, eps = np.linspace(-0.5, 1.5, 41), 1e-5
    for delta in (-0.3, 0.4, 1.2, 2.5):
        fd1 = (f(rho + eps, delta) - f(rho - eps, delta)) / (2 * eps)
        fd2 = (df(rho + eps, delta) - df(rho - eps, delta)) / (2 * eps)
        # f is cubic: central differences of f and f' are exact up to eps^2 f''' / 6 and
        # round-off
        assert np.max(np.abs(fd1 - df(rho, delta))) < 1e-9
        assert np.max(np.abs(fd2 - d2f(rho, delta))) < 1e-9


def _system(x):
    """x_0^2 + x_1^2 = 4, x_0 = x_1^3: a root near (1.82, 1.22)."""
    return np.array([x[0] ** 2 + x[1] ** 2 - 4.0, x[0] - x[1] ** 3])


def _jac(x):
    return sps.csr_matrix([[2 * x[0], 2 * x[1]], [1.0, -3 * x[1] ** 2]])


def test_newton_converges_quadratically():
    sol = newton_solve(_system, _jac, np.array([1.5, 1.0]), 1e-13, 20, "test system")
    assert np.max(np.abs(_system(sol.x))) < 1e-14
    assert sol.iterations == len(sol.steps) == len(sol.residuals) - 1
    s = [e for e in sol.steps if e > 1e-12]
    assert math.log(s[-1] / s[-2]) / math.log(s[-2] / s[-3]) > 1.8


def test_damping_reaches_a_root_from_a_far_start():
    # arctan: undamped Newton from |x| > 1.39 diverges; Armijo backtracking converges
    def r(x):
        return np.arctan(x)

    def j(x):
        return sps.diags(1.0 / (1.0 + x**2))

    with pytest.raises(ConvergenceError), np.errstate(over="ignore"):
        newton_solve(r, j, np.array([3.0]), 1e-12, 30, "arctan")
    sol = newton_solve(r, j, np.array([3.0]), 1e-12, 30, "arctan", damped=True)
    assert abs(sol.x[0]) < 1e-12


def test_failures_are_clear_errors():
    with pytest.raises(ConvergenceError, match="no convergence in 2 iterations") as err:
        newton_solve(_system, _jac, np.array([1.5, 1.0]), 1e-13, 2, "test system")
    assert len(err.value.residuals) == 3 and err.value.last is not None
    assert "residual history" in str(err.value)
    with pytest.raises(ConvergenceError, match="singular Jacobian"):
        newton_solve(lambda x: x**2 + 1.0, lambda x: sps.csr_matrix([[0.0]]), np.array([0.0]),
                     1e-12, 5, "singular")
    with pytest.raises(ConvergenceError, match="residual is not finite"):
        newton_solve(lambda x: np.full_like(x, np.nan), lambda x: sps.eye(1), np.array([1.0]),
                     1e-12, 5, "nan")


def test_bordered_matrix_is_the_block_matrix():
    rng = np.random.default_rng(1)
    J = sps.random(6, 6, density=0.4, random_state=2, format="csr")
    g, c = rng.normal(size=6), rng.normal(size=6)
    M = bordered_matrix(J, g, c, 0.7)
    ref = sps.bmat([[J, g[:, None]], [c[None, :], np.array([[0.7]])]]).toarray()
    assert isinstance(M, sps.csc_matrix) and M.shape == (7, 7)
    np.testing.assert_array_equal(M.toarray(), ref)
