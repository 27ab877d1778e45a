"""Front-speed runs of Eq. 4 outside ``0 < delta < 1``, where one phase is unstable.

The measured speeds are set against the selected (pushed / pulled) speed of
:mod:`theory.front`: shared by the front-speed check of
:mod:`verification.claims.sim_fronts_and_folds` and the front-speed figure. Registers no claim.
Function: :func:`outside_range`.
"""

from __future__ import annotations

import math

import numpy as np

from numerics.rho import scenes as rhoeq
from theory import front
from theory.symbols import delta as delta_symbol

__all__ = ["outside_range"]


def outside_range(deltas=(-0.3, -1.0, 1.3, 2.0), n: int = 1040, t_end: float = 100.0) -> list:
    """Front speeds where one phase is unstable, against the selected (pushed/pulled) speed.

    Args:
        deltas: the values of delta (Eq. 4), each outside ``(0, 1)``.
        n: grid points per 260 length units (the domain grows with the expected travel).
        t_end: the run time; the speed is fitted over ``[t_end/2, t_end]``.

    Returns:
        One dict per delta: ``delta``, ``regime``, ``selected`` and ``measured`` speeds, their
        ``difference``, the Bramson lag of a pulled front over the fit window
        (``bramson_prediction``) and a pushed front's ``relaxation_gap``.
    """
    rows = []
    sd = front.front_selection_derivation()
    for d in deltas:
        sel = front.front_selection(d)
        length = abs(sel.speed) * t_end + 60.0
        fs = rhoeq.measure_front_speed(d, n=int(n * length / 260.0) + 1, length=length,
                                       t_end=t_end, scheme="compact", stepper="rk4")
        k_star = float((sd.k_star if d < 0 else sd.k_star_solid).subs(delta_symbol, d))
        # Bramson: a pulled front lags as x = c* t - 3/(2 lambda*) log t; over the fit window
        # [T/2, T] the least-squares slope is c* - 3/(2 lambda*) * (slope of log t)
        lag = 3 / (2 * k_star) * _log_slope(t_end) if sel.regime == "pulled" else 0.0
        # a pushed front relaxes at the gap c^2/4 - |f'(unstable state)|, small near the
        # pushed-pulled transition: that sets how close a run of length T can get
        gap = sel.speed**2 / 4 - k_star**2
        rows.append({"delta": d, "regime": sel.regime, "selected": float(sel.speed),
                     "measured": fs.V, "difference": fs.V - float(sel.speed),
                     "bramson_prediction": -math.copysign(lag, sel.speed),
                     "relaxation_gap": gap if sel.regime != "pulled" else 0.0})
    return rows


def _log_slope(T: float) -> float:
    """Least-squares slope of log t over a uniform sample of [T/2, T] (continuous limit)."""
    t = np.linspace(T / 2, T, 2001)
    return float(np.polyfit(t, np.log(t), 1)[0])
