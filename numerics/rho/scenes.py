"""Scenes of the order-parameter equation, Eq. 4: rho_t = lap rho + rho (1 - rho)(rho - delta).

Each scene builds only what it needs from the shared pieces (grids, stencils, steppers,
trackers):

* :func:`measure_front_speed` -- 1D in x, a front between rho = 1 (left) and rho = 0
  (right), Neumann ends far away; the speed (a :class:`FrontSpeed`) is the slope of the
  rho = 1/2 crossing.
* :func:`chute_layer` -- 1D in z on [-h, 0] with rho_z(0) = 0 and rho(-h) = 1 (the chute of
  Eqs. 7-8); :func:`growth_rate` measures the growth or decay of a small perturbation of
  rho = 1 (a :class:`GrowthRate`) and :func:`relax` follows a perturbation to its final
  state, static or flowing (a :class:`Relaxation`).

The simulator solves Eq. 4 itself (f from :mod:`numerics.rho.model`); it never uses the
closed forms of :mod:`theory`, which it checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .grids import Grid1D, dirichlet, neumann
from .stencils import central_laplacian, compact_laplacian
from .steppers import Integration, SemilinearProblem, Stepper, by_name, integrate, rho_equation
from .trackers import LevelCrossing, front_speed_fit

__all__ = ["SCHEMES", "FrontSpeed", "GrowthRate", "Relaxation", "chute_layer",
           "front_width_points", "growth_rate", "layer_grid", "measure_front_speed", "relax"]

SCHEMES = {"central": central_laplacian, "compact": compact_laplacian}


def _scheme(name: str):
    try:
        return SCHEMES[name]
    except KeyError:
        raise ValueError(f"scheme must be one of {sorted(SCHEMES)}, got {name!r}") from None


def _stepper(name: str | Stepper) -> Stepper:
    return by_name(name, ("rk4", "sbdf2", "bdf"))


def _check_delta(delta: float) -> float:
    d = float(delta)
    if not math.isfinite(d):
        raise ValueError(f"delta must be finite, got {delta!r}")
    return d


# ----------------------------------------------------------------------------- fronts


@dataclass(frozen=True)
class FrontSpeed:
    """A measured front speed with its fit error and the run.

    Attributes:
        delta: the control parameter of Eq. 4.
        V: the speed, positive toward rho = 0.
        stderr: the fit's standard error.
        n: the number of grid intervals.
        dx: the grid spacing.
        scheme: the Laplacian's name (``"central"``, ``"compact"``).
        stepper: the stepper's name.
        wall_s: the run's wall-clock seconds.
        t: the tracked times.
        positions: the rho = 1/2 crossings at those times.
    """

    delta: float
    V: float
    stderr: float
    n: int
    dx: float
    scheme: str
    stepper: str
    wall_s: float
    t: np.ndarray
    positions: np.ndarray


def front_width_points(n: int, length: float) -> float:
    """The number of grid points across the front's width sqrt(2).

    The exact profile decays like exp(-x/sqrt 2); below about 4 points the front is
    under-resolved.

    Args:
        n: the number of intervals.
        length: the domain length.

    Returns:
        ``sqrt(2) n / length``.
    """
    return math.sqrt(2) * n / length


def measure_front_speed(delta: float, n: int = 400, length: float = 80.0,
                        t_end: float = 40.0, t_fit: float | None = None,
                        scheme: str = "compact", stepper: str | Stepper = "sbdf2",
                        dt: float | None = None, min_points: float = 2.0) -> FrontSpeed:
    """The speed of the front of Eq. 4 between rho = 1 and rho = 0, by time stepping.

    Initial state: a smooth step ``(1 - tanh((x - x0)/2))/2`` at x0 chosen so that the front
    stays at least 15 widths from either end until t_end; the speed is the least-squares
    slope of the rho = 1/2 crossing over [t_fit, t_end], after the initial shape has relaxed.

    Args:
        delta: the control parameter of Eq. 4.
        n: the number of intervals.
        length: the domain length (Neumann ends).
        t_end: the end of the run.
        t_fit: the start of the fit (default: t_end/2).
        scheme: ``"central"`` or ``"compact"``.
        stepper: ``"rk4"``, ``"sbdf2"``, ``"bdf"`` or a stepper.
        dt: the step (default: the stepper's; BDF records 400 times).
        min_points: the fewest points per front width accepted (fewer: the speed would be
            wrong by O(1)).

    Returns:
        The :class:`FrontSpeed`.
    """
    d = _check_delta(delta)
    pts = front_width_points(n, length)
    if pts < min_points:
        raise ValueError(f"grid too coarse for the front: {pts:.2f} points per front width "
                         f"sqrt(2) (n = {n} over length {length}); need >= {min_points}, "
                         f"i.e. n >= {math.ceil(min_points * length / math.sqrt(2))}")
    grid = Grid1D(0.0, length, n, neumann(0.0), neumann(0.0))
    problem = rho_equation(_scheme(scheme)(grid), d)
    v_guess = max(abs(1 - 2 * d) / math.sqrt(2), 2 * math.sqrt(max(-d, d - 1, 0.0)))
    travel = v_guess * t_end
    margin = 15 * math.sqrt(2)
    if travel + 2 * margin > length:
        raise ValueError(f"domain too short: the front travels ~{travel:.1f} by t = {t_end}; "
                         f"need length > {travel + 2 * margin:.1f}")
    x0 = margin + travel if (1 - 2 * d) < 0 else length - margin - travel
    x0 = min(max(x0, margin), length - margin)
    u0 = 0.5 * (1 - np.tanh((grid.x - x0) / 2))
    tr = LevelCrossing(0.5, grid.x, every=1)
    st = _stepper(stepper)
    if dt is None and not math.isfinite(st.default_dt(problem, u0)):
        dt = t_end / 400  # adaptive BDF: still record the front 400 times
    run = integrate(problem, u0, (0.0, t_end), st, dt=dt, save_at=(t_end,), trackers=(tr,))
    track = run.tracks[tr.name]
    fit = front_speed_fit(track.t, track.values, t_min=t_end / 2 if t_fit is None else t_fit)
    return FrontSpeed(d, fit.speed, fit.stderr, n, grid.dx, scheme, st.name, run.wall_s,
                      track.t, track.values)


# ----------------------------------------------------------------------------- chute layer


def chute_layer(delta: float, h: float, n: int, scheme: str = "compact") -> SemilinearProblem:
    """Eq. 4 on z in [-h, 0] with rho(-h) = 1 (rough bed) and rho_z(0) = 0 (free surface).

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth (positive).
        n: the number of intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        The :class:`numerics.rho.steppers.SemilinearProblem`.
    """
    d = _check_delta(delta)
    if not (math.isfinite(h) and h > 0):
        raise ValueError(f"the layer depth h must be positive and finite, got {h!r}")
    grid = Grid1D(-float(h), 0.0, int(n), dirichlet(1.0), neumann(0.0))
    return rho_equation(_scheme(scheme)(grid), d)


def layer_grid(problem: SemilinearProblem) -> Grid1D:
    """The z grid of a chute layer.

    Args:
        problem: a problem from :func:`chute_layer`.

    Returns:
        Its :class:`numerics.rho.grids.Grid1D`.
    """
    return problem.op.grid


@dataclass(frozen=True)
class GrowthRate:
    """The measured exponential rate of a small perturbation of rho = 1.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        rate: the rate, a fit of ``log max|1 - rho|`` (> 0: growth).
        n: the number of intervals.
        scheme: the Laplacian's name.
        stepper: the stepper's name.
        wall_s: the run's wall-clock seconds.
    """

    delta: float
    h: float
    rate: float
    n: int
    scheme: str
    stepper: str
    wall_s: float


def growth_rate(delta: float, h: float, n: int = 64, scheme: str = "compact",
                stepper: str | Stepper = "sbdf2", dt: float | None = None,
                amplitude: float = 1e-7, t_end: float | None = None) -> GrowthRate:
    """The rate at which a perturbation a cos(pi z/2h) of rho = 1 grows (> 0) or decays.

    The higher modes the perturbation excites decay faster than the fundamental by at least
    ``2 pi**2/h**2``, so the fit over the second half of [0, t_end] sees the fundamental
    alone. Use a fixed-step stepper (SBDF2 or RK4): BDF controls the error of rho ~ 1, not of
    the small perturbation, and gets the rate only to about 1 %.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        n: the number of intervals.
        scheme: ``"central"`` or ``"compact"``.
        stepper: ``"rk4"``, ``"sbdf2"``, ``"bdf"`` or a stepper.
        dt: the step (default: the stepper's).
        amplitude: a, small enough that the quadratic term changes the rate by about ``a``
            relative.
        t_end: the end of the run (default: 16 over the gap to the next mode, so that the
            fit starts 8 e-folds of that gap in).

    Returns:
        The :class:`GrowthRate`.
    """
    problem = chute_layer(delta, h, n, scheme)
    z = layer_grid(problem).x
    u0 = 1.0 - amplitude * np.cos(np.pi * z / (2 * h))
    gap = 2 * math.pi**2 / h**2
    t1 = 16.0 / gap if t_end is None else float(t_end)
    save = np.linspace(0.5 * t1, t1, 21)
    st = _stepper(stepper)
    run = integrate(problem, u0, (0.0, t1), st, dt=dt, save_at=save)
    amp = np.max(np.abs(1.0 - run.u), axis=1)
    rate = float(np.polyfit(run.t, np.log(amp), 1)[0])
    return GrowthRate(float(delta), float(h), rate, n, scheme, st.name, run.wall_s)


@dataclass(frozen=True)
class Relaxation:
    """The final state of a chute-layer run.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        rho0_final: rho at the surface at the end.
        flowing: whether 1 - rho at the surface exceeds 1e-3.
        converged: whether the last tenth of the run changed rho by less than 1e-8.
        run: the :class:`numerics.rho.steppers.Integration`.
    """

    delta: float
    h: float
    rho0_final: float
    flowing: bool
    converged: bool
    run: Integration


def relax(delta: float, h: float, initial: str | np.ndarray = "small", n: int = 64,
          scheme: str = "compact", stepper: str | Stepper = "sbdf2", t_end: float = 400.0,
          dt: float | None = None) -> Relaxation:
    """Follow a chute layer to its final state.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        initial: ``"small"``, rho = 1 - 0.05 cos(pi z/2h) (probes the static state's
            stability); ``"large"``, the fluidised layer ``1 - 0.95 cos(pi z/2h)**0.25``,
            rising to 1 at the bed (probes the flowing state's existence); or an array.
        n: the number of intervals.
        scheme: ``"central"`` or ``"compact"``.
        stepper: ``"rk4"``, ``"sbdf2"``, ``"bdf"`` or a stepper.
        t_end: the end of the run.
        dt: the step (default: the stepper's).

    Returns:
        The :class:`Relaxation` (flowing when 1 - rho at the surface exceeds 1e-3, converged
        when the last tenth of the run changed rho by less than 1e-8).
    """
    problem = chute_layer(delta, h, n, scheme)
    z = layer_grid(problem).x
    if isinstance(initial, str):
        if initial == "small":
            u0 = 1.0 - 0.05 * np.cos(np.pi * z / (2 * h))
        elif initial == "large":
            u0 = 1.0 - 0.95 * np.cos(np.pi * z / (2 * h)) ** 0.25
        else:
            raise ValueError(f"initial must be 'small', 'large' or an array, got {initial!r}")
    else:
        u0 = np.asarray(initial, dtype=float)
    run = integrate(problem, u0, (0.0, t_end), _stepper(stepper), dt=dt,
                    save_at=(0.9 * t_end, t_end))
    final = run.u[-1]
    change = float(np.max(np.abs(run.u[-1] - run.u[-2])))
    return Relaxation(float(delta), float(h), float(final[-1]), bool(1.0 - final[-1] > 1e-3),
                      change < 1e-8, run)
