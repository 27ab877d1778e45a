"""Newton's method for sparse nonlinear systems, and the bordered matrix of an augmented one.

:func:`newton_solve` iterates x <- x - J(x)^{-1} r(x) with a sparse LU factorisation per step
(optionally damped by Armijo backtracking) and stops on the max-norm step; failures raise
:class:`ConvergenceError` with the residual and step histories. :func:`bordered_matrix`
assembles [[J, g], [c^T, d]]: the Jacobian of F(u, p) = 0 augmented by one scalar equation
(an arclength row, a prescribed component, ...), as continuation and fixed-value solves need.
Nothing here knows about Eq. (4): the chute problem's residuals live in :mod:`.continuation`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
from scipy.sparse.linalg import splu

_STEP_FLOOR = 1e-9  # Newton steps this small that stop shrinking are round-off, not error


class ConvergenceError(RuntimeError):
    """Newton (or a continuation corrector) did not converge; ``residuals`` holds the history
    of max-norm residuals and ``steps`` that of max-norm Newton steps."""

    def __init__(self, message: str, residuals: Sequence[float] = (),
                 steps: Sequence[float] = (), last: np.ndarray | None = None):
        hist = ", ".join(f"{r:.2e}" for r in residuals)
        super().__init__(f"{message} (residual history: [{hist}])")
        self.residuals = tuple(residuals)
        self.steps = tuple(steps)
        self.last = last  # the last iterate, for diagnosis


@dataclass(frozen=True)
class NewtonResult:
    """The converged iterate, the number of Newton steps and the max-norm histories
    (``residuals`` has one more entry than ``steps``: that of the start)."""

    x: np.ndarray
    iterations: int
    residuals: tuple[float, ...]
    steps: tuple[float, ...]


def newton_solve(residual: Callable[[np.ndarray], np.ndarray],
                 jacobian: Callable[[np.ndarray], sps.spmatrix], x0: np.ndarray, tol: float,
                 max_iter: int, what: str, damped: bool = False) -> NewtonResult:
    """Newton's method stopped when the max-norm step is <= tol (then, converging
    quadratically, the error is ~ tol^2 above round-off), or when steps below 1e-9 stop
    shrinking (the round-off floor of an ill-conditioned system). ``damped`` halves a step
    that does not reduce the residual (Armijo backtracking), for starts far from a solution.
    ``what`` names the system in error messages. Raises :class:`ConvergenceError`."""
    x = np.array(x0, dtype=float)
    r = residual(x)
    res, steps = [float(np.max(np.abs(r)))], []
    for it in range(1, max_iter + 1):
        if not np.all(np.isfinite(r)):
            raise ConvergenceError(f"{what}: residual is not finite", res, steps)
        try:
            dx = splu(sps.csc_matrix(jacobian(x))).solve(-r)
        except RuntimeError as err:  # SuperLU: "Factor is exactly singular"
            raise ConvergenceError(f"{what}: singular Jacobian ({err})", res, steps, x) from err
        if not np.all(np.isfinite(dx)):
            raise ConvergenceError(f"{what}: singular Jacobian (Newton step not finite)",
                                   res, steps)
        lam = 1.0
        while True:
            x_new = x + lam * dx
            r_new = residual(x_new)
            ok = np.all(np.isfinite(r_new)) and (
                not damped or np.max(np.abs(r_new)) <= (1 - 1e-4 * lam) * res[-1]
                or lam < 1e-3)
            if ok:
                break
            lam *= 0.5
        x, r = x_new, r_new
        res.append(float(np.max(np.abs(r))))
        steps.append(float(lam * np.max(np.abs(dx))))
        if steps[-1] <= tol or (it > 2 and steps[-1] <= _STEP_FLOOR
                                and steps[-1] > 0.5 * steps[-2]):
            # converged, or stagnating at the round-off floor of an ill-conditioned system
            return NewtonResult(x, it, tuple(res), tuple(steps))
    raise ConvergenceError(f"{what}: no convergence in {max_iter} iterations "
                           f"(last step {steps[-1]:.2e} > tol {tol:.1e})", res, steps, x)


def bordered_matrix(J: sps.spmatrix, Gp: np.ndarray, row_u: np.ndarray, row_p: float
                    ) -> sps.csc_matrix:
    """The (m + 1) x (m + 1) matrix [[J, Gp], [row_u, row_p]] (J m x m sparse, Gp and row_u of
    length m), assembled from COO triplets (sps.bmat is slower per call)."""
    m = J.shape[0]
    Jc = J.tocoo()
    idx = np.arange(m)
    rows = np.concatenate([Jc.row, idx, np.full(m + 1, m)])
    cols = np.concatenate([Jc.col, np.full(m, m), idx, [m]])
    vals = np.concatenate([Jc.data, Gp, row_u, [row_p]])
    return sps.csc_matrix((vals, (rows, cols)), shape=(m + 1, m + 1))
