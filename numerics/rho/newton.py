"""Newton's method for sparse nonlinear systems, and the bordered matrix of an augmented one.

:func:`newton_solve` iterates ``x <- x - J(x)^{-1} r(x)`` with a sparse LU factorisation per
step (optionally damped by Armijo backtracking) and stops on the max-norm step, returning a
:class:`NewtonResult`; failures raise :class:`ConvergenceError` with the residual and step
histories. :func:`bordered_matrix` assembles ``[[J, g], [c^T, d]]``: the Jacobian of
F(u, p) = 0 augmented by one scalar equation (an arclength row, a prescribed component, ...),
as continuation and fixed-value solves need. Nothing here knows about Eq. 4: the chute
problem's residuals live in :mod:`.continuation`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
from scipy.sparse.linalg import splu

__all__ = ["ConvergenceError", "NewtonResult", "bordered_matrix", "newton_solve"]

_STEP_FLOOR = 1e-9  # Newton steps this small that stop shrinking are round-off, not error


class ConvergenceError(RuntimeError):
    """Newton (or a continuation corrector) did not converge.

    Args:
        message: what failed; the residual history is appended to it.
        residuals: the max-norm residuals, one per iterate (kept as ``residuals``).
        steps: the max-norm Newton steps (kept as ``steps``).
        last: the last iterate, for diagnosis (kept as ``last``), or None.
    """

    def __init__(self, message: str, residuals: Sequence[float] = (),
                 steps: Sequence[float] = (), last: np.ndarray | None = None):
        hist = ", ".join(f"{r:.2e}" for r in residuals)
        super().__init__(f"{message} (residual history: [{hist}])")
        self.residuals = tuple(residuals)
        self.steps = tuple(steps)
        self.last = last  # the last iterate, for diagnosis


@dataclass(frozen=True)
class NewtonResult:
    """The outcome of :func:`newton_solve`.

    Attributes:
        x: the converged iterate.
        iterations: the number of Newton steps taken.
        residuals: the max-norm residual history, one more entry than ``steps`` (the start's).
        steps: the max-norm history of the (damped) Newton steps.
    """

    x: np.ndarray
    iterations: int
    residuals: tuple[float, ...]
    steps: tuple[float, ...]


def newton_solve(residual: Callable[[np.ndarray], np.ndarray],
                 jacobian: Callable[[np.ndarray], sps.spmatrix], x0: np.ndarray, tol: float,
                 max_iter: int, what: str, damped: bool = False) -> NewtonResult:
    """Solve residual(x) = 0 by Newton's method with a sparse LU factorisation per step.

    The iteration stops when the max-norm step is at most ``tol`` (then, converging
    quadratically, the error is about ``tol**2`` above round-off), or when steps below 1e-9
    stop shrinking (the round-off floor of an ill-conditioned system).

    Args:
        residual: the map x -> r(x).
        jacobian: the map x -> J(x), a sparse matrix.
        x0: the start.
        tol: the max-norm step that counts as converged.
        max_iter: the largest number of Newton steps.
        what: names the system in error messages.
        damped: halve a step that does not reduce the residual (Armijo backtracking), for
            starts far from a solution.

    Returns:
        A :class:`NewtonResult`.

    Raises:
        ConvergenceError: on a non-finite residual, a singular Jacobian or no convergence.
    """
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
    """The bordered matrix ``[[J, Gp], [row_u, row_p]]`` of an augmented system.

    Assembled from COO triplets (``sps.bmat`` is slower per call).

    Args:
        J: the m x m sparse Jacobian.
        Gp: the extra column, of length m (the derivative in the parameter).
        row_u: the extra row's part on the unknowns, of length m.
        row_p: the extra row's entry on the parameter.

    Returns:
        The (m + 1) x (m + 1) matrix in CSC format.
    """
    m = J.shape[0]
    Jc = J.tocoo()
    idx = np.arange(m)
    rows = np.concatenate([Jc.row, idx, np.full(m + 1, m)])
    cols = np.concatenate([Jc.col, np.full(m, m), idx, [m]])
    vals = np.concatenate([Jc.data, Gp, row_u, [row_p]])
    return sps.csc_matrix((vals, (rows, cols)), shape=(m + 1, m + 1))
