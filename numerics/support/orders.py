"""Observed orders of convergence (and power-law exponents) from errors at several spacings.

The basic fit is :func:`loglog_slope`, the least-squares slope of log y against log x: with
x the spacing (grid step, time step) and y the error it is the observed order
(:func:`observed_order`, which drops errors at or below a floor), with other x and y the
exponent of a power law ``y ~ C x^p``. :func:`pairwise_orders` gives the order between
successive spacings. Two fits for errors that are not plain ``C dx^p``:
:func:`corrected_order` against a reference of the same scheme, :func:`three_point_order`
from three values without a reference. :func:`extrapolate` turns a value measured at several
spacings into its observed order, its Richardson limit and the error of the finest value
(a :class:`Limit`). :func:`off_design` names the methods whose observed order misses the
design order. :func:`central_difference` is f'(x) at order 2 with its error from the same
difference at twice the step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np


def loglog_slope(x, y) -> float:
    """Least-squares slope of log y against log x.

    Args:
        x: the abscissae (> 0).
        y: the values (> 0).

    Returns:
        The slope as a float.
    """
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def observed_order(dx: Sequence[float], err: Sequence[float], floor: float = 0.0) -> float:
    """Observed order p of ``err ~ C dx^p``: :func:`loglog_slope` over the errors above a floor.

    Errors at or below the floor (at the reference's accuracy or round-off) and non-positive
    errors carry no order information and are dropped.

    Args:
        dx: the spacings.
        err: the errors at them.
        floor: the error floor.

    Returns:
        p, or NaN with fewer than two points left.
    """
    pts = [(d, e) for d, e in zip(dx, err, strict=True) if e > floor and e > 0]
    if len(pts) < 2:
        return math.nan
    return loglog_slope([p[0] for p in pts], [p[1] for p in pts])


def pairwise_orders(dx: Sequence[float], err: Sequence[float]) -> tuple[float, ...]:
    """``log(e_i / e_{i+1}) / log(dx_i / dx_{i+1})`` for successive spacings.

    Args:
        dx: the spacings.
        err: the errors at them.

    Returns:
        The orders, one fewer than the spacings.
    """
    dx, err = np.asarray(dx, float), np.asarray(err, float)
    return tuple(float(o) for o in np.log(err[:-1] / err[1:]) / np.log(dx[:-1] / dx[1:]))


def corrected_order(dxs: Sequence[float], errs: Sequence[float], dx_ref: float) -> float:
    """p of ``errs ~ C (dx^p - dx_ref^p)``, least squares in log over p in [0.3, 4] (step 1e-3).

    This is the order against a reference of the same scheme at spacing ``dx_ref``, whose own
    error ``C dx_ref^p`` is in every measured error (a plain log-log slope would be too high).

    Args:
        dxs: the spacings.
        errs: the errors against the reference.
        dx_ref: the reference's spacing.

    Returns:
        p, or NaN when the best p is at an end of the range.
    """
    x = np.asarray(dxs, float)
    y = np.log(np.asarray(errs, float))
    ps = np.arange(0.3, 4.0 + 5e-4, 1e-3)
    m = np.log(x[None, :] ** ps[:, None] - dx_ref ** ps[:, None])
    c = np.mean(y[None, :] - m, axis=1, keepdims=True)
    r = np.sum((y[None, :] - c - m) ** 2, axis=1)
    k = int(np.argmin(r))
    return float(ps[k]) if 0 < k < len(ps) - 1 else math.nan


def three_point_order(dxs: tuple[float, float, float], q: tuple[float, float, float]) -> float:
    """Observed order p from three spacings and values, assuming ``q_i = q* + C dx_i^p``.

    Solves ``(q1 - q2) / (q2 - q3) = (dx1^p - dx2^p) / (dx2^p - dx3^p)``.

    Args:
        dxs: the spacings ``dx1 > dx2 > dx3``.
        q: the values at them.

    Returns:
        p, or NaN if the differences change sign (not in the asymptotic range) or p is outside
        (0, 8].
    """
    from scipy.optimize import brentq

    d1, d2, d3 = dxs
    e12, e23 = q[0] - q[1], q[1] - q[2]
    if e12 == 0 or e23 == 0 or (e12 > 0) != (e23 > 0):
        return math.nan
    ratio = e12 / e23

    def g(p: float) -> float:
        return (d1**p - d2**p) / (d2**p - d3**p) - ratio

    lo, hi = 1e-3, 8.0
    if g(lo) * g(hi) > 0:
        return math.nan
    return float(brentq(g, lo, hi))


@dataclass(frozen=True)
class Limit:
    """A value q measured at spacings dx (coarse to fine) and what its three finest say.

    Under ``q(dx) = q* + C dx^p``.

    Attributes:
        dxs: the spacings.
        values: the values at them.
        order: the observed order p (:func:`three_point_order`): NaN where the differences
            change sign or p falls outside (0, 8] (no asymptotic range), inf where the three are
            equal (resolved exactly).
        limit: the limit q*.
        error: the finest value's error ``|q_finest - q*|`` (NaN without an order).
        differences: the successive differences ``q_i - q_{i+1}``.
        ratios: their ratios, coarse over fine (> 1 while they shrink).
    """

    dxs: tuple[float, ...]
    values: tuple[float, ...]
    order: float
    limit: float
    error: float
    differences: tuple[float, ...]
    ratios: tuple[float, ...]

    def as_dict(self) -> dict:
        """The fields as a JSON-ready dict.

        Returns:
            A dict with lists for the tuples.
        """
        return {"dxs": list(self.dxs), "values": list(self.values), "order": self.order,
                "limit": self.limit, "error": self.error,
                "differences": list(self.differences), "ratios": list(self.ratios)}


def extrapolate(dxs: Sequence[float], values: Sequence[float]) -> Limit:
    """The :class:`Limit` of values at strictly decreasing spacings.

    Args:
        dxs: at least 3 positive, strictly decreasing spacings.
        values: a finite value at each.

    Returns:
        A :class:`Limit`.

    Raises:
        ValueError: for fewer than 3 points, bad spacings or non-finite values.
    """
    d = tuple(float(x) for x in dxs)
    q = tuple(float(v) for v in values)
    if len(d) != len(q) or len(d) < 3:
        raise ValueError(f"extrapolate needs >= 3 spacings with a value each, got {len(d)} "
                         f"spacings and {len(q)} values")
    if any(b >= a for a, b in zip(d, d[1:], strict=False)) or d[-1] <= 0:
        raise ValueError(f"spacings must be positive and strictly decreasing, got {d}")
    if not all(math.isfinite(v) for v in q):
        raise ValueError(f"values must be finite, got {q}")
    diffs = tuple(a - b for a, b in zip(q, q[1:], strict=False))
    ratios = tuple(a / b if b != 0 else math.inf for a, b in zip(diffs, diffs[1:], strict=False))
    if q[-3] == q[-2] == q[-1]:
        return Limit(d, q, math.inf, q[-1], 0.0, diffs, ratios)
    p = three_point_order(d[-3:], q[-3:])
    if math.isnan(p):
        return Limit(d, q, p, math.nan, math.nan, diffs, ratios)
    step = (q[-2] - q[-1]) / ((d[-2] / d[-1]) ** p - 1.0)
    return Limit(d, q, p, q[-1] - step, abs(step), diffs, ratios)


def central_difference(f, x: float, step: float) -> tuple[float, float]:
    """f'(x) by the central difference at ``step``, with its error.

    The error is ``|D(2 step) - D(step)| / 3``: the truncation error of an order-2 difference is
    a third of that change.

    Args:
        f: the function.
        x: the point.
        step: the step.

    Returns:
        ``(derivative, error)``.
    """
    d1 = (f(x + step) - f(x - step)) / (2 * step)
    d2 = (f(x + 2 * step) - f(x - 2 * step)) / (4 * step)
    return d1, abs(d2 - d1) / 3


def off_design(orders: Mapping[str, tuple[float, float]], tol: float) -> list[str]:
    """The methods whose observed order misses the design order by more than ``tol``.

    Args:
        orders: name -> (design order, observed order); a NaN order misses.
        tol: the tolerance.

    Returns:
        The names, in the order of ``orders``.
    """
    return [m for m, (design, obs) in orders.items() if not abs(obs - design) <= tol]


__all__ = ["Limit", "central_difference", "corrected_order", "extrapolate", "loglog_slope",
           "observed_order", "off_design", "pairwise_orders", "three_point_order"]
