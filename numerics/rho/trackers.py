"""Trackers that :func:`numerics.rho.steppers.integrate` calls at t0 and every ``every`` steps,
and the front-speed fit that turns tracked front positions into a speed.

A front of Eq. (4) connects rho = 1 and rho = 0 and moves with a constant speed once its
shape has relaxed (the paper's V = (1 - 2 delta)/sqrt 2 for 0 < delta < 1); its position is
where rho crosses a level, found between grid nodes by interpolation.

Accuracy of :class:`LevelCrossing` on a uniform grid (x_j < x* < x_{j+1}, the crossing of
a smooth monotone u; u' bounded away from 0 on the cell): the interpolant p is off by the
interpolation error e, and p(x_hat) = level = u(x*) gives |x_hat - x*| <= max|e| / min|u'|:
  * linear:  |x_hat - x*| <= dx^2 max|u''| / (8 min|u'|)                 (order 2)
  * cubic (4 nodes x_{j-1}..x_{j+2}, Lagrange):
             |x_hat - x*| <= (3/128) dx^4 max|u''''| / min|u'|          (order 4)
    since max |prod (x - x_i)| over the middle cell is (9/16) dx^4; at a grid end, where
    the 4 nodes are one-sided, the constant is 1/24 instead of 3/128.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

Array = np.ndarray


@dataclass(frozen=True)
class Track:
    """What one tracker recorded: values[k] at t[k]."""

    name: str
    t: Array
    values: Array


class Tracker(ABC):
    """Records ``measure(t, u)`` when :func:`integrate` calls ``record``."""

    name: str = "tracker"

    def __init__(self, every: int = 1, name: str | None = None) -> None:
        if not (isinstance(every, int | np.integer) and every >= 1):
            raise ValueError(f"every must be a positive integer, got {every!r}")
        self.every = int(every)
        if name is not None:
            self.name = name
        self.start()

    def start(self) -> None:
        """Clear what was recorded (integrate calls it before the first step)."""
        self._t: list[float] = []
        self._v: list = []

    def record(self, t: float, u: Array) -> None:
        self._t.append(float(t))
        self._v.append(self.measure(t, u))

    @abstractmethod
    def measure(self, t: float, u: Array): ...

    def result(self) -> Track:
        return Track(self.name, np.array(self._t), np.array(self._v))


class LevelCrossing(Tracker):
    """Position where a monotone front u(x) crosses ``level`` (see the module docstring for
    the accuracy of the linear and cubic interpolation). The first crossing from the left
    is taken; no crossing at all raises RuntimeError (the front left the domain)."""

    name = "front"

    def __init__(self, level: float = 0.5, grid_x: Array | None = None, *, every: int = 1,
                 interpolation: str = "cubic", name: str | None = None) -> None:
        if grid_x is None:
            raise TypeError("LevelCrossing needs grid_x, the coordinates of u's entries")
        x = np.asarray(getattr(grid_x, "x", grid_x), dtype=float)  # a Grid1D or an array
        if x.ndim != 1 or x.size < 4 or np.any(np.diff(x) <= 0):
            raise ValueError("grid_x must be increasing with at least 4 points")
        if interpolation not in ("linear", "cubic"):
            raise ValueError(f"interpolation must be 'linear' or 'cubic', got {interpolation!r}")
        if not math.isfinite(level):
            raise ValueError(f"level must be finite, got {level!r}")
        self.level, self.x, self.interpolation = float(level), x, interpolation
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> float:
        s = np.asarray(u, dtype=float) - self.level
        if s.shape != self.x.shape:
            raise ValueError(f"u has shape {s.shape}, grid_x {self.x.shape}")
        j = _first_crossing(s)
        if j is None:
            raise RuntimeError(f"LevelCrossing: u does not cross {self.level:g} at t = {t:.6g} "
                               f"(u in [{np.min(u):.3g}, {np.max(u):.3g}]): the front has "
                               f"left the domain or does not exist")
        if s[j] == 0.0:
            return float(self.x[j])
        if self.interpolation == "linear":
            return float(self.x[j] + s[j] / (s[j] - s[j + 1]) * (self.x[j + 1] - self.x[j]))
        return _cubic_root(self.x, s, j)


def _first_crossing(s: Array) -> int | None:
    """Smallest j with s_j = 0 or s_j, s_{j+1} of opposite signs."""
    hits = np.flatnonzero((s[:-1] == 0.0) | (s[:-1] * s[1:] < 0.0))
    if hits.size:
        return int(hits[0])
    return s.size - 1 if s[-1] == 0.0 else None


def _cubic_root(x: Array, s: Array, j: int) -> float:
    """Root in [x_j, x_{j+1}] of the cubic through the 4 nodes around the cell."""
    lo = min(max(j - 1, 0), x.size - 4)
    h = x[j + 1] - x[j]
    xi = (x[lo:lo + 4] - x[j]) / h  # local coordinate: the cell is [0, 1]
    c = np.linalg.solve(np.vander(xi, 4, increasing=True), s[lo:lo + 4])
    c[0] = s[j]  # p(0) = s_j exactly (the solve is exact up to rounding)

    def p(z: float) -> float:
        return float(c[0] + z * (c[1] + z * (c[2] + z * c[3])))

    if p(0.0) * p(1.0) >= 0.0:  # rounding lost the bracket: the root is at a node
        return float(x[j] + s[j] / (s[j] - s[j + 1]) * h)
    r = brentq(p, 0.0, 1.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return float(x[j] + r * h)


class Norm(Tracker):
    """max |u - u_ref|, u_ref an array or a callable of t (e.g. an exact solution)."""

    name = "norm"

    def __init__(self, u_ref: Array | Callable[[float], Array], *, every: int = 1,
                 name: str | None = None) -> None:
        self.u_ref = u_ref if callable(u_ref) else np.asarray(u_ref, dtype=float)
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> float:
        ref = self.u_ref(t) if callable(self.u_ref) else self.u_ref
        return float(np.max(np.abs(np.asarray(u) - ref)))


class Mass(Tracker):
    """Integral of u: the trapezoidal rule on a Grid1D's nodes (Dirichlet values included;
    the discrete Neumann Laplacian conserves exactly this sum), or sum(weights * u)."""

    name = "mass"

    def __init__(self, grid=None, weights: Array | None = None, *, every: int = 1,
                 name: str | None = None) -> None:
        if (grid is None) == (weights is None):
            raise ValueError("Mass needs exactly one of grid or weights")
        self.grid = grid
        self.weights = None if weights is None else np.asarray(weights, dtype=float)
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> float:
        if self.weights is not None:
            return float(np.sum(self.weights * u))
        full = self.grid.full(np.asarray(u, dtype=float))
        return float(self.grid.dx * (np.sum(full) - 0.5 * (full[0] + full[-1])))


@dataclass(frozen=True)
class SpeedFit:
    """Least-squares line position = intercept + speed t over the n points with t >= t_min.

    stderr is the standard error of the slope, sqrt(s^2 / sum (t - mean t)^2) with
    s^2 = sum residual^2 / (n - 2); rms the root-mean-square residual.
    """

    speed: float
    stderr: float
    intercept: float
    n: int
    rms: float


def front_speed_fit(times: Array, positions: Array, t_min: float = 0.0) -> SpeedFit:
    """Front speed from tracked positions after the transient t < t_min."""
    t, x = np.asarray(times, dtype=float), np.asarray(positions, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(f"times and positions must be 1D of equal length, got {t.shape}, "
                         f"{x.shape}")
    keep = t >= t_min
    t, x = t[keep], x[keep]
    if t.size < 3 or np.ptp(t) == 0:
        raise ValueError(f"need at least 3 distinct times after t_min = {t_min}, got {t.size}")
    if not np.all(np.isfinite(x)):
        raise ValueError("positions must be finite")
    tc = t - t.mean()
    sxx = float(tc @ tc)
    speed = float(tc @ (x - x.mean()) / sxx)
    intercept = float(x.mean() - speed * t.mean())
    resid = x - intercept - speed * t
    s2 = float(resid @ resid) / (t.size - 2)
    return SpeedFit(speed, math.sqrt(s2 / sxx), intercept, int(t.size),
                    math.sqrt(float(resid @ resid) / t.size))
