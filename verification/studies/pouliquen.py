"""Pouliquen's normalisation of the flowing branches (text after Eq. 10), from theory.

``vbar/sqrt(g h)`` at fixed ``h/h_s`` (:data:`POULIQUEN_X`) on the branches of
:data:`BRANCH_DELTAS`, with ``sin(varphi)`` from the glass-bead angles or held constant
(:func:`pouliquen_curves`, :func:`sin_varphi`). Shared by the pouliquen-collapse check of
:mod:`verification.claims.scalings` (and the subcritical branches of its crossover) and the
Pouliquen figure. Registers no claim.
"""

from __future__ import annotations

import math

import numpy as np

from numerics.support import loglog_slope
from theory import flow_scalings as fs

__all__ = ["BETA_POULIQUEN", "BRANCH_DELTAS", "PHI0", "PHI1", "POULIQUEN_X", "pouliquen_curves",
           "sin_varphi"]

BRANCH_DELTAS = (0.6, 0.8, 1.0, 1.2, 1.5, 1.8)  # subcritical branches (also used for Pouliquen)

PHI0, PHI1 = math.tan(math.radians(21.0)), math.tan(math.radians(33.0))  # glass beads
BETA_POULIQUEN = 0.136
#: h/h_s of the comparison -- Pouliquen's range of h/h_s (1.5 to 5)
POULIQUEN_X = np.linspace(1.5, 5.0, 15)


def sin_varphi(delta_: float, phi0_: float = PHI0, phi1_: float = PHI1) -> float:
    """Sine of the inclination for ``tan(varphi) = phi0 + delta (phi1 - phi0)``.

    Args:
        delta_: the control parameter delta of Eq. 4.
        phi0_: ``tan`` of the angle where delta = 0 (glass beads: 21 degrees).
        phi1_: ``tan`` of the angle where delta = 1 (glass beads: 33 degrees).

    Returns:
        ``sin(varphi)`` as a float.
    """
    tan_v = phi0_ + delta_ * (phi1_ - phi0_)
    return tan_v / math.sqrt(1 + tan_v**2)


def pouliquen_curves(prefactor) -> dict:
    """Pouliquen's ``vbar/sqrt(g h)`` against ``h/h_s`` on each branch, and its collapse.

    Args:
        prefactor: ``prefactor(delta)``, the factor multiplying the theory's ``vbar/sqrt(h)``
            on the branch of delta (e.g. from :func:`sin_varphi`, or a constant).

    Returns:
        A dict: the spread max/min across branches at each ``h/h_s`` (and its range), the
        log-log slope per branch, the slope of a fit through the origin and the largest
        departure from it, and the curves themselves (keyed by delta).
    """
    curves = {}
    for d in BRANCH_DELTAS:
        hs = fs.flowing_branch(d).h_s
        hh = POULIQUEN_X * hs
        curves[d] = prefactor(d) * fs.mean_velocity(hh, d) / np.sqrt(hh)  # vbar/sqrt(g h), g=1
    Y = np.array(list(curves.values()))
    spread = Y.max(axis=0) / Y.min(axis=0)
    slopes = {d: loglog_slope(POULIQUEN_X, y) for d, y in curves.items()}
    x = POULIQUEN_X
    beta_fit = {d: float(np.dot(y, x) / np.dot(x, x)) for d, y in curves.items()}
    lin_dev = {d: float(np.max(np.abs(y / (beta_fit[d] * x) - 1))) for d, y in curves.items()}
    return {"spread_max_over_min": spread.tolist(), "spread_min": float(spread.min()),
            "spread_max": float(spread.max()), "loglog_slope": slopes,
            "beta_fit_through_origin": beta_fit, "max_dev_from_linear": lin_dev,
            "curves": {d: y.tolist() for d, y in curves.items()}}
