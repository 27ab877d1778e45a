"""The local term of Eq. 4, f(rho) = rho (1 - rho)(rho - delta), and its derivatives.

Written in numerics independently of theory.model, so that the simulators and solvers here
check the derivations of theory/ rather than reuse them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["d2f", "df", "f", "max_abs_df"]


def f(rho, delta: float):
    """The reaction term f(rho) = rho (1 - rho)(rho - delta) of Eq. 4.

    Args:
        rho: the order parameter (a number or an array).
        delta: the control parameter delta of Eq. 4.

    Returns:
        f(rho), of the shape of ``rho``.
    """
    return rho * (1.0 - rho) * (rho - delta)


def df(rho, delta: float):
    """The derivative f'(rho) = -3 rho^2 + 2 (1 + delta) rho - delta.

    Args:
        rho: the order parameter (a number or an array).
        delta: the control parameter delta of Eq. 4.

    Returns:
        f'(rho), of the shape of ``rho``.
    """
    return -3.0 * rho**2 + 2.0 * (1.0 + delta) * rho - delta


def d2f(rho, delta: float):
    """The second derivative f''(rho) = -6 rho + 2 (1 + delta) (the fold's extended system).

    Args:
        rho: the order parameter (a number or an array).
        delta: the control parameter delta of Eq. 4.

    Returns:
        f''(rho), of the shape of ``rho``.
    """
    return -6.0 * rho + 2.0 * (1.0 + delta)


def max_abs_df(delta: float, lo: float = 0.0, hi: float = 1.0) -> float:
    """The maximum of ``|f'(rho)|`` over [lo, hi]: the reaction's stiffness for step limits.

    Args:
        delta: the control parameter delta of Eq. 4.
        lo: the lower end of the rho interval.
        hi: the upper end of the rho interval.

    Returns:
        The maximum, taken at an end or at the vertex rho = (1 + delta)/3 of f'.
    """
    r = np.array([lo, hi, min(max((1.0 + delta) / 3.0, lo), hi)])
    return float(np.max(np.abs(df(r, delta))))
