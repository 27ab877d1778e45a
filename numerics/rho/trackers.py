"""Trackers that :func:`numerics.rho.steppers.integrate` calls at t0 and every ``every`` steps,
and the front-speed fit that turns tracked front positions into a speed.

A front of Eq. 4 connects rho = 1 and rho = 0 and moves with a constant speed once its shape
has relaxed (the paper's V = (1 - 2 delta)/sqrt 2 for 0 < delta < 1); its position is where
rho crosses a level, found between grid nodes by interpolation (:class:`LevelCrossing`:
linear, order 2, or cubic, order 4, in dx). Every :class:`Tracker` returns a :class:`Track`;
:class:`Norm` records the distance to a reference, :class:`Mass` the integral of u, and
:func:`front_speed_fit` fits a line to tracked positions (a :class:`SpeedFit`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

__all__ = ["LevelCrossing", "Mass", "Norm", "SpeedFit", "Track", "Tracker", "front_speed_fit"]

Array = np.ndarray


@dataclass(frozen=True)
class Track:
    """What one tracker recorded: ``values[k]`` at ``t[k]``.

    Attributes:
        name: the tracker's name.
        t: the record times.
        values: the measurements, one per time.
    """

    name: str
    t: Array
    values: Array


class Tracker(ABC):
    """Records ``measure(t, u)`` when :func:`numerics.rho.steppers.integrate` calls ``record``.

    Args:
        every: record every ``every`` steps (a positive integer).
        name: the name that keys the output (default: the class's).
    """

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
        """Record the measurement of a state.

        Args:
            t: the time.
            u: the state.
        """
        self._t.append(float(t))
        self._v.append(self.measure(t, u))

    @abstractmethod
    def measure(self, t: float, u: Array):
        """The quantity tracked.

        Args:
            t: the time.
            u: the state.

        Returns:
            The measurement (a number or an array).
        """

    def result(self) -> Track:
        """What was recorded.

        Returns:
            The :class:`Track`.
        """
        return Track(self.name, np.array(self._t), np.array(self._v))


class LevelCrossing(Tracker):
    """The position where a monotone front u(x) crosses a level.

    The first crossing from the left is taken, interpolated linearly (position error
    O(dx^2)) or by the cubic through the 4 nodes about the cell (O(dx^4)).

    Args:
        level: the level.
        grid_x: the coordinates of u's entries (an array or a Grid1D), increasing.
        every: record every ``every`` steps.
        interpolation: ``"linear"`` or ``"cubic"``.
        name: the name that keys the output.
    """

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
        """The first crossing of the level.

        Args:
            t: the time (for messages).
            u: the values on ``grid_x``.

        Returns:
            The crossing's position.

        Raises:
            RuntimeError: when u does not cross the level (the front left the domain).
        """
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
    """The max-norm distance ``max |u - u_ref|`` to a reference.

    Args:
        u_ref: an array or a callable of t (e.g. an exact solution).
        every: record every ``every`` steps.
        name: the name that keys the output.
    """

    name = "norm"

    def __init__(self, u_ref: Array | Callable[[float], Array], *, every: int = 1,
                 name: str | None = None) -> None:
        self.u_ref = u_ref if callable(u_ref) else np.asarray(u_ref, dtype=float)
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> float:
        """The distance to the reference.

        Args:
            t: the time (for a callable reference).
            u: the state.

        Returns:
            ``max |u - u_ref|``.
        """
        ref = self.u_ref(t) if callable(self.u_ref) else self.u_ref
        return float(np.max(np.abs(np.asarray(u) - ref)))


class Mass(Tracker):
    """The integral of u.

    The trapezoidal rule on a Grid1D's nodes (Dirichlet values included; the discrete Neumann
    Laplacian conserves exactly this sum), or ``sum(weights * u)``.

    Args:
        grid: the :class:`numerics.rho.grids.Grid1D` (exactly one of grid and weights).
        weights: quadrature weights on the unknowns.
        every: record every ``every`` steps.
        name: the name that keys the output.
    """

    name = "mass"

    def __init__(self, grid=None, weights: Array | None = None, *, every: int = 1,
                 name: str | None = None) -> None:
        if (grid is None) == (weights is None):
            raise ValueError("Mass needs exactly one of grid or weights")
        self.grid = grid
        self.weights = None if weights is None else np.asarray(weights, dtype=float)
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> float:
        """The integral of the state.

        Args:
            t: the time (unused).
            u: the state.

        Returns:
            The integral.
        """
        if self.weights is not None:
            return float(np.sum(self.weights * u))
        full = self.grid.full(np.asarray(u, dtype=float))
        return float(self.grid.dx * (np.sum(full) - 0.5 * (full[0] + full[-1])))


@dataclass(frozen=True)
class SpeedFit:
    """The least-squares line position = intercept + speed t over the points with t >= t_min.

    Attributes:
        speed: the slope.
        stderr: the slope's standard error, ``sqrt(s2 / sum (t - mean t)**2)`` with
            ``s2 = sum residual**2 / (n - 2)``.
        intercept: the position at t = 0.
        n: the number of points fitted.
        rms: the root-mean-square residual.
    """

    speed: float
    stderr: float
    intercept: float
    n: int
    rms: float


def front_speed_fit(times: Array, positions: Array, t_min: float = 0.0) -> SpeedFit:
    """The front speed from tracked positions, after the transient t < t_min.

    Args:
        times: the record times (1-D).
        positions: the positions, one per time.
        t_min: the first time fitted.

    Returns:
        The :class:`SpeedFit`.

    Raises:
        ValueError: with fewer than 3 distinct times or non-finite positions.
    """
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
