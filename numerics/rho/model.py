"""The local term of Eq. (4), written in numerics independently of theory.model, so that the
simulators and solvers here check the derivations of theory/ rather than reuse them."""

from __future__ import annotations

import numpy as np


def f(rho, delta: float):
    """f(rho) = rho (1 - rho)(rho - delta), Eq. (4)."""
    return rho * (1.0 - rho) * (rho - delta)


def df(rho, delta: float):
    """f'(rho) = -3 rho^2 + 2 (1 + delta) rho - delta."""
    return -3.0 * rho**2 + 2.0 * (1.0 + delta) * rho - delta


def d2f(rho, delta: float):
    """f''(rho) = -6 rho + 2 (1 + delta) (the fold's extended system needs it)."""
    return -6.0 * rho + 2.0 * (1.0 + delta)


def max_abs_df(delta: float, lo: float = 0.0, hi: float = 1.0) -> float:
    """max |f'(rho)| over [lo, hi]: the stiffness of the reaction for step-size limits."""
    r = np.array([lo, hi, min(max((1.0 + delta) / 3.0, lo), hi)])
    return float(np.max(np.abs(df(r, delta))))
