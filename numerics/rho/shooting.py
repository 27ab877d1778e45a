"""Direct shooting of the stationary chute problem of Eq. 4, independent of :mod:`theory`.

The stationary layer obeys rho'' + f(rho) = 0, f = rho(1 - rho)(rho - delta), with
rho_z(0) = 0 at the free surface and rho(-h) = 1 at the bed. Shooting from the surface with
rho(0) = rho_0, rho_z(0) = 0 and integrating downward until rho = 1 gives the depth h(rho_0)
(a :class:`ShotDepth`) without the first integral or any quadrature of Eq. 8: it checks them.

Two integrators: scipy's DOP853 (order 8, tolerances down to ~1e-13) with event location,
and mpmath's Taylor-series ``odefun`` at any working precision. The stability of a
stationary state is the sign of the principal eigenvalue mu_0 of the linearisation
phi'' + f'(rho(z)) phi = mu phi, phi_z(0) = 0, phi(-h) = 0, found by Sturm-Liouville
shooting: mu > mu_0 exactly when the solution started at the surface has no zero in [-h, 0).
:func:`count_stationary` finds every state of a depth with its stability (a
:class:`StationaryCount`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath as mp
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .model import df, f

__all__ = ["ShotDepth", "StationaryCount", "admissible_edges", "count_stationary",
           "depth_curve", "principal_eigenvalue", "refined_grid", "shoot_depth",
           "shoot_depth_mp"]


def _rhs(s, y, delta):
    # s = -z is the distance below the surface; rho'' is the same in s and z
    return [y[1], -f(y[0], delta)]


def _hit_bed(s, y, delta):
    return y[0] - 1.0


_hit_bed.terminal = True
_hit_bed.direction = 1


def _turns(s, y, delta):
    # rho_z back to zero before rho = 1: the profile is not monotone, rho_0 is not admissible
    return y[1] if s > 0 else 1.0


_turns.terminal = True
_turns.direction = -1


@dataclass(frozen=True)
class ShotDepth:
    """The depth where the profile started at rho_0 reaches rho = 1, and its slope there.

    Attributes:
        rho0: the surface value.
        delta: the control parameter of Eq. 4.
        h: the depth.
        slope_at_bed: d rho/ds at the bed (s the distance below the surface).
        n_steps: the integrator's number of steps.
    """

    rho0: float
    delta: float
    h: float
    slope_at_bed: float
    n_steps: int


def shoot_depth(rho0: float, delta: float, rtol: float = 1e-13, s_max: float = 1e3) -> ShotDepth:
    """The depth h(rho_0) by DOP853 shooting with event location (no first integral used).

    Args:
        rho0: the surface value, in (0, 1).
        delta: the control parameter of Eq. 4.
        rtol: the integrator's relative tolerance (absolute: ``rtol * 1e-3``).
        s_max: the largest depth integrated to.

    Returns:
        The :class:`ShotDepth`.

    Raises:
        ValueError: when the profile does not reach rho = 1 monotonically (rho0 not
            admissible).
    """
    if not (math.isfinite(rho0) and math.isfinite(delta)):
        raise ValueError(f"rho0 and delta must be finite, got {rho0!r}, {delta!r}")
    if not 0.0 < rho0 < 1.0:
        raise ValueError(f"rho0 must lie in (0, 1), got {rho0!r}")
    sol = solve_ivp(_rhs, (0.0, s_max), [rho0, 0.0], method="DOP853", rtol=rtol,
                    atol=rtol * 1e-3, events=[_hit_bed, _turns], args=(delta,))
    if sol.status != 1 or len(sol.t_events[0]) == 0:
        raise ValueError(f"the profile from rho0 = {rho0} does not reach rho = 1 monotonically "
                         f"(within depth {s_max}) at delta = {delta}: rho0 is not admissible")
    return ShotDepth(rho0, delta, float(sol.t_events[0][0]), float(sol.y_events[0][0][1]),
                     int(sol.t.size))


def shoot_depth_mp(rho0, delta, digits: int = 30):
    """The depth h(rho_0) by mpmath's Taylor integrator at any precision.

    Args:
        rho0: the surface value, in (0, 1).
        delta: the control parameter of Eq. 4.
        digits: the number of significant digits.

    Returns:
        h as an mpmath number.
    """
    with mp.workdps(digits + 10):
        r0, d = mp.mpf(rho0), mp.mpf(delta)
        sol = mp.odefun(lambda s, y: [y[1], -y[0] * (1 - y[0]) * (y[0] - d)], 0, [r0, mp.mpf(0)])
        guess = shoot_depth(float(r0), float(d), rtol=1e-12).h
        h = mp.findroot(lambda s: sol(s)[0] - 1, mp.mpf(guess))
    with mp.workdps(digits):
        return +h


def _phi_at_bed(mu: float, rho0: float, delta: float, h: float, rtol: float) -> float:
    """phi(-h) for the eigenproblem, integrated with the profile (4 equations)."""
    def rhs(s, y):
        return [y[1], -f(y[0], delta), y[3], (mu - df(y[0], delta)) * y[2]]

    sol = solve_ivp(rhs, (0.0, h), [rho0, 0.0, 1.0, 0.0], method="DOP853", rtol=rtol,
                    atol=rtol * 1e-3)
    return float(sol.y[2, -1])


def _has_zero_before_bed(mu: float, rho0: float, delta: float, h: float, rtol: float) -> bool:
    def rhs(s, y):
        return [y[1], -f(y[0], delta), y[3], (mu - df(y[0], delta)) * y[2]]

    def zero(s, y):
        return y[2]

    zero.terminal = True
    sol = solve_ivp(rhs, (0.0, h), [rho0, 0.0, 1.0, 0.0], method="DOP853", rtol=rtol,
                    atol=rtol * 1e-3, events=zero)
    return len(sol.t_events[0]) > 0 and sol.t_events[0][0] < h * (1 - 1e-9)


def principal_eigenvalue(rho0: float, delta: float, h: float | None = None,
                         rtol: float = 1e-11) -> float:
    """The largest eigenvalue mu_0 of the linearisation about a stationary state.

    Bracketing uses Sturm oscillation: phi has no zero on [0, h) if and only if mu > mu_0.

    Args:
        rho0: the state's surface value; 1 means the static state rho = 1.
        delta: the control parameter of Eq. 4.
        h: the depth (required for the static state; default: shot from rho0).
        rtol: the integrator's relative tolerance.

    Returns:
        mu_0 (< 0: stable).
    """
    if rho0 == 1.0:
        if h is None:
            raise ValueError("the static state needs the depth h")
    else:
        h = shoot_depth(rho0, delta).h if h is None else h
    hi = max(df(r, delta) for r in np.linspace(min(rho0, 1.0), 1.0, 64)) + 1.0
    lo = hi - 1.0
    while not _has_zero_before_bed(lo, rho0, delta, h, rtol):
        lo -= 2.0 * (hi - lo)
        if lo < -1e6:
            raise RuntimeError("principal eigenvalue not bracketed")
    # between lo (a zero inside) and hi (none) the first zero reaches the bed at mu_0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _has_zero_before_bed(mid, rho0, delta, h, rtol):
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-6 * max(1.0, abs(hi)):
            break
    return brentq(lambda m: _phi_at_bed(m, rho0, delta, h, rtol), lo, hi, xtol=1e-13)


@dataclass(frozen=True)
class StationaryCount:
    """The stationary states of one depth found by shooting, with their stability.

    Attributes:
        h: the depth.
        delta: the control parameter of Eq. 4.
        rho0: the flowing states' surface values.
        mu0: their principal eigenvalues.
        static_mu0: the principal eigenvalue of the static state rho = 1.
    """

    h: float
    delta: float
    rho0: tuple[float, ...]
    mu0: tuple[float, ...]
    static_mu0: float

    @property
    def n_flowing(self) -> int:
        """The number of flowing states."""
        return len(self.rho0)

    @property
    def n_stable_flowing(self) -> int:
        """The number of stable flowing states."""
        return sum(m < 0 for m in self.mu0)


def depth_curve(delta: float, rho0_grid: np.ndarray, rtol: float = 1e-11) -> np.ndarray:
    """The depth h(rho_0) by shooting on a grid of surface values.

    Args:
        delta: the control parameter of Eq. 4.
        rho0_grid: the surface values.
        rtol: the integrator's relative tolerance.

    Returns:
        h at each value (nan where the profile never reaches rho = 1).
    """
    out = np.full(len(rho0_grid), np.nan)
    for i, r in enumerate(rho0_grid):
        try:
            out[i] = shoot_depth(float(r), delta, rtol=rtol).h
        except ValueError:
            pass
    return out


def admissible_edges(delta: float, grid: np.ndarray, curve: np.ndarray) -> list[float]:
    """The edges of the admissible set of rho_0, where shooting stops reaching rho = 1.

    Located by bisection on admissibility to 1e-15; h(rho_0) diverges there.

    Args:
        delta: the control parameter of Eq. 4.
        grid: the surface values of ``curve``.
        curve: h on the grid (nan: not admissible), from :func:`depth_curve`.

    Returns:
        The edges (the admissible side of each).
    """
    edges = []
    ok = np.isfinite(curve)
    for i in np.flatnonzero(ok[:-1] != ok[1:]):
        a, b = (grid[i], grid[i + 1]) if ok[i] else (grid[i + 1], grid[i])  # a admissible
        while abs(b - a) > 1e-15:
            m = 0.5 * (a + b)
            try:
                shoot_depth(m, delta, rtol=1e-11)
                a = m
            except ValueError:
                b = m
        edges.append(a)
    return edges


def refined_grid(delta: float, grid: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A rho_0 grid clustered at 0, 1 and every admissibility edge, with the shot depths.

    The geometric clustering resolves every branch of h(rho_0), including those that diverge
    at an edge.

    Args:
        delta: the control parameter of Eq. 4.
        grid: the starting grid (default: geometric towards 0 and 1).

    Returns:
        (grid, depths).
    """
    grid = np.asarray(grid if grid is not None else _default_grid(), dtype=float)
    curve = depth_curve(delta, grid)
    extra = [e - s for e in admissible_edges(delta, grid, curve)
             for s in np.geomspace(1e-13, 0.05, 16) * max(e, 1e-3)]
    if not extra:
        return grid, curve
    g2 = np.unique(np.concatenate([grid, np.array(extra)]))
    g2 = g2[(g2 > 0) & (g2 < 1)]
    return g2, depth_curve(delta, g2)


def count_stationary(h: float, delta: float, rho0_grid: np.ndarray | None = None,
                     curve: np.ndarray | None = None) -> StationaryCount:
    """All monotone stationary states of depth h (roots of h(rho_0) = h), with stability.

    Args:
        h: the depth.
        delta: the control parameter of Eq. 4.
        rho0_grid: the surface values to bracket roots on (default: :func:`refined_grid`).
        curve: the depths on ``rho0_grid`` if known (default: shot).

    Returns:
        The :class:`StationaryCount`.
    """
    if rho0_grid is None:
        grid, hv = refined_grid(delta)
    else:
        grid = np.asarray(rho0_grid, dtype=float)
        hv = depth_curve(delta, grid) if curve is None else curve
    roots = []
    for i in range(len(grid) - 1):
        a, b = hv[i] - h, hv[i + 1] - h
        if np.isfinite(a) and np.isfinite(b) and a * b < 0:
            roots.append(brentq(lambda r: shoot_depth(r, delta).h - h, grid[i], grid[i + 1],
                                xtol=1e-14))
    mus = tuple(principal_eigenvalue(r, delta, h) for r in roots)
    return StationaryCount(h, delta, tuple(roots), mus, principal_eigenvalue(1.0, delta, h))


def _default_grid() -> np.ndarray:
    g = np.geomspace(1e-6, 0.5, 24)
    return np.unique(np.concatenate([g, 1 - g]))
