"""The chute slab: Eq. 4 on (x, z) in [0, L] x [-h, 0], the scene of Eq. 12's x-dependence.

rho(-h) = 1 at the rough bed, rho_z(0) = 0 at the free surface, periodic or no-flux in x
(:func:`slab_grid`, :func:`slab_laplacian`, :func:`slab_problem`). A flowing region of the
layer spreads along x or shrinks, and :func:`spreading_speed` measures how fast (a
:class:`SlabFront`): the amplitude of Eq. 11 is projected from rho (:func:`projected_amplitude`)
and its edges tracked by an :class:`EdgeTracker`.

:class:`StaticSplit` moves the linearisation (delta - 1)(rho - 1) of the reaction about the
static state to SBDF2's implicit side with the Laplacian, so that near threshold the step's
error is set by the slow dynamics, not by the O(1) rates that cancel in the mode's growth rate.
:func:`energy_balance` recomputes the speed from the gradient structure of Eq. 4 (an
:class:`EnergyBalance`), a check independent of the time fit. The split, the edge measurement
and the orders are described in the docs page "The rho-equation simulator".

The simulator uses only the model equation (:mod:`numerics.rho.model`); it never imports
theory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import model
from .continuation import solve_stationary
from .grids import PERIODIC, Grid1D, Grid2D, dirichlet, neumann
from .newton import ConvergenceError
from .scenes import SCHEMES
from .stencils import Laplacian2D
from .steppers import SBDF2, SemilinearProblem, Stepper, by_name, integrate, rho_equation
from .trackers import LevelCrossing, Tracker, front_speed_fit

__all__ = ["SLAB_STEPPERS", "X_BCS", "EdgeTracker", "EnergyBalance", "SlabFront",
           "StaticSplit", "energy_balance", "flowing_profile", "initial_region",
           "layer_energy", "potential", "projected_amplitude", "projection_weights",
           "slab_grid", "slab_laplacian", "slab_problem", "spreading_speed"]

Array = np.ndarray
SLAB_STEPPERS = ("sbdf2", "rk4")
X_BCS = ("neumann", "periodic")
_SOLVE_MARGIN = 1e-6  # |1 - c sigma| below this: the reduction to lap's shifted solve is singular


# ------------------------------------------------------------------------------ operators


def _pair(scheme: str | tuple[str, str]) -> tuple[str, str]:
    """(x scheme, z scheme) from one name or a pair."""
    pair = (scheme, scheme) if isinstance(scheme, str) else tuple(scheme)
    if len(pair) != 2 or any(s not in SCHEMES for s in pair):
        raise ValueError(f"scheme must be one of {sorted(SCHEMES)} or an (x, z) pair of them, "
                         f"got {scheme!r}")
    return pair  # type: ignore[return-value]


def slab_grid(h: float, length: float, nx: int, nz: int, x_bc: str = "neumann") -> Grid2D:
    """The slab's grid: x in [0, L], z in [-h, 0] with the chute's BCs.

    Args:
        h: the layer depth.
        length: the length L.
        nx: the number of intervals in x.
        nz: the number of intervals in z.
        x_bc: ``"neumann"`` (no-flux rho_x = 0 at both ends) or ``"periodic"``.

    Returns:
        The :class:`numerics.rho.grids.Grid2D` (rho = 1 at the bed, rho_z = 0 at the free
        surface).
    """
    for name, value in (("h", h), ("length", length)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")
    if x_bc not in X_BCS:
        raise ValueError(f"x_bc must be one of {X_BCS}, got {x_bc!r}")
    ends = (PERIODIC, PERIODIC) if x_bc == "periodic" else (neumann(0.0), neumann(0.0))
    gx = Grid1D(0.0, float(length), int(nx), *ends)
    gz = Grid1D(-float(h), 0.0, int(nz), dirichlet(1.0), neumann(0.0))
    return Grid2D(gx, gz)


def slab_laplacian(grid: Grid2D, scheme: str | tuple[str, str] = "compact") -> Laplacian2D:
    """The Laplacian D2x + D2z on the slab, each axis with its own scheme.

    Args:
        grid: the slab's :class:`numerics.rho.grids.Grid2D`.
        scheme: ``"central"`` or ``"compact"``, or an (x, z) pair of them.

    Returns:
        The :class:`numerics.rho.stencils.Laplacian2D`.
    """
    sx, sz = _pair(scheme)
    return Laplacian2D(SCHEMES[sx](grid.x), SCHEMES[sz](grid.z))


@dataclass(frozen=True, eq=False)
class StaticSplit:
    """The Laplacian plus the linearisation of Eq. 4 about the static state.

    ``L rho = lap rho + sigma (rho - 1)``, ``sigma = f'(1) = delta - 1``, for the implicit
    side of SBDF2; it offers what the steppers use (apply, shifted_solve, spectral_radius).
    ``(I - c L) U = R`` is the Laplacian's own shifted solve with ``c' = c/(1 - c sigma)``
    and ``R' = (R - c sigma)/(1 - c sigma)``: exact, one cached factorisation per c. It is
    uniquely solvable when ``c top_rate < 1``, and ``top_rate < 0`` wherever rho = 1 is
    linearly stable (h < h_c), so every step is solvable there.

    Attributes:
        lap: the :class:`numerics.rho.stencils.Laplacian2D`.
        sigma: f'(1) = delta - 1.
    """

    lap: Laplacian2D
    sigma: float

    @property
    def grid(self) -> Grid2D:
        """The slab's grid."""
        return self.lap.grid

    @property
    def shape(self) -> tuple[int, int]:
        """The shape (nx, nz) of the unknowns."""
        return self.lap.shape

    @property
    def order(self) -> int:
        """The Laplacian's design order."""
        return self.lap.order

    @property
    def name(self) -> str:
        """The operator's name."""
        return f"{self.lap.name} + (delta - 1)(rho - 1)"

    def apply(self, U: Array) -> Array:
        """Apply L.

        Args:
            U: values of trailing shape ``shape``.

        Returns:
            ``lap U + sigma (U - 1)``.
        """
        return self.lap.apply(U) + self.sigma * (U - 1.0)

    def spectral_radius(self) -> float:
        """A bound on the spectral radius of L (Weyl's inequality).

        Returns:
            The Laplacian's spectral radius plus ``|sigma|``.
        """
        return self.lap.spectral_radius() + abs(self.sigma)

    @cached_property
    def top_rate(self) -> float:
        """Largest eigenvalue of L: sigma minus the smallest decay rate of D2z (dense eig of
        the z operator, at most a few hundred unknowns)."""
        mu_z = -float(np.max(np.linalg.eigvals(self.lap.op_z.matrix()).real))
        return self.sigma - mu_z

    def shifted_solve(self, c: float, R: Array) -> Array:
        """Solve ``(I - c L) U = R`` exactly (see the class docstring).

        Args:
            c: the shift (dt times a stage coefficient), finite.
            R: the right-hand side, trailing shape ``shape``.

        Returns:
            U, of the shape of ``R``.

        Raises:
            ValueError: when ``c top_rate >= 1`` or ``1 - c sigma`` is close to 0.
        """
        if not math.isfinite(c):
            raise ValueError(f"shifted_solve needs a finite shift c, got {c!r}")
        if c * self.top_rate >= 1.0:
            raise ValueError(f"(I - c L) is singular or indefinite: c = {c:.6g} times the top "
                             f"growth rate {self.top_rate:.6g} of the static state is >= 1 "
                             f"(h above the neutral curve); valid: c < "
                             f"{1.0 / self.top_rate:.6g}, i.e. a smaller dt")
        d = 1.0 - c * self.sigma
        if abs(d) < _SOLVE_MARGIN:
            raise ValueError(f"c = {c:.6g} is within {_SOLVE_MARGIN:g} of 1/sigma = "
                             f"{1.0 / self.sigma:.6g}, where the reduction to the Laplacian's "
                             f"shifted solve divides by zero; change dt slightly")
        return self.lap.shifted_solve(c / d, (R - c * self.sigma) / d)


def slab_problem(delta: float, h: float, length: float, nx: int, nz: int,
                 scheme: str | tuple[str, str] = "compact", x_bc: str = "neumann",
                 split: bool = True) -> SemilinearProblem:
    """Eq. 4 on the slab, split about the static state or not (the same equation).

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        length: the length L.
        nx: the number of intervals in x.
        nz: the number of intervals in z.
        scheme: ``"central"`` or ``"compact"``, or an (x, z) pair of them.
        x_bc: ``"neumann"`` or ``"periodic"``.
        split: True: implicit part L = lap + (delta - 1)(rho - 1) (:class:`StaticSplit`),
            explicit remainder f(rho) - (delta - 1)(rho - 1); False: implicit lap, explicit
            f, as :func:`numerics.rho.steppers.rho_equation`.

    Returns:
        The :class:`numerics.rho.steppers.SemilinearProblem`.
    """
    d = float(delta)
    if not math.isfinite(d):
        raise ValueError(f"delta must be finite, got {delta!r}")
    lap = slab_laplacian(slab_grid(h, length, nx, nz, x_bc), scheme)
    if not split:
        return rho_equation(lap, d)
    sigma = d - 1.0  # f'(1) of Eq. (4)

    def remainder(rho: Array) -> Array:
        return model.f(rho, d) - sigma * (rho - 1.0)

    def remainder_derivative(rho: Array) -> Array:
        return model.df(rho, d) - sigma

    return SemilinearProblem(StaticSplit(lap, sigma), remainder, remainder_derivative,
                             f"Eq. (4) on the slab (split about rho = 1), delta = {d:g}")


# ------------------------------------------------------------------------------ amplitude


def projection_weights(grid_z: Grid1D) -> Array:
    """The weights w of the projected amplitude, ``A = (1 - rho) @ w``.

    ``A = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz`` by the trapezoidal rule on the z
    unknowns (the bed node, where 1 - rho = 0, drops out); O(dz^4), as the integrand's
    z-derivative vanishes at both ends.

    Args:
        grid_z: the z grid.

    Returns:
        The weights on the z unknowns.
    """
    h = grid_z.b - grid_z.a
    z = grid_z.x
    w = (2.0 / h) * grid_z.dx * np.cos(np.pi * z / (2.0 * h))
    if grid_z.right.kind == "neumann":
        w[-1] *= 0.5  # the surface node z = 0 is an end of the rule
    return w


def projected_amplitude(rho: Array, grid_z: Grid1D) -> Array:
    """The amplitude A(x) of Eq. 11 projected from rho(x, z).

    Args:
        rho: the unknowns, last axis z.
        grid_z: the z grid.

    Returns:
        A along the other axes.
    """
    return (1.0 - np.asarray(rho)) @ projection_weights(grid_z)


class EdgeTracker(Tracker):
    """Records (plateau, left edge, right edge, far field, half-width) of a flowing region.

    The plateau is A at the region's centre x_c (0 with a mirror end, L/2 periodic); the edges
    are where A crosses half the plateau (cubic :class:`numerics.rho.trackers.LevelCrossing`
    on each side of x_c; with a mirror end the left edge is minus the right one); the far
    field is A at the point farthest from x_c; the half-width is the equivalent half-width
    ``int A dx / (n_edges plateau)``, free of the grid-phase error of an interpolated
    crossing.

    Args:
        grid: the slab's :class:`numerics.rho.grids.Grid2D` (periodic: nx even).
        every: record every ``every`` steps.
        name: the name that keys the output.
    """

    name = "edges"

    def __init__(self, grid: Grid2D, *, every: int = 1, name: str | None = None) -> None:
        gx = grid.x
        self.x = gx.x
        self.mirror = not gx.periodic  # no-flux at x = 0: the region is centred there
        self.weights = projection_weights(grid.z)
        self.dx_weights = np.full(self.x.size, gx.dx)
        if self.mirror:
            self.dx_weights[[0, -1]] *= 0.5
            self.centre, self.far, self.n_edges = 0, self.x.size - 1, 1
        else:
            if gx.n % 2:
                raise ValueError(f"a periodic slab needs an even nx (a node at L/2), "
                                 f"got {gx.n}")
            self.centre, self.far, self.n_edges = gx.n // 2, 0, 2
        super().__init__(every, name)

    def measure(self, t: float, u: Array) -> Array:
        """The region's plateau, edges, far field and half-width.

        Args:
            t: the time (for messages).
            u: the slab's unknowns rho.

        Returns:
            [plateau, left edge, right edge, far field, half-width].
        """
        A = (1.0 - u) @ self.weights
        plateau = float(A[self.centre])
        level = 0.5 * plateau
        c = self.centre
        right = LevelCrossing(level, self.x[c:]).measure(t, A[c:])
        if self.mirror:
            left = -right
        else:
            left = LevelCrossing(level, self.x[:c + 1]).measure(t, A[:c + 1])
        half_width = float(A @ self.dx_weights) / (self.n_edges * plateau)
        return np.array([plateau, left, right, float(A[self.far]), half_width])


# ------------------------------------------------------------------------------ scene


def flowing_profile(delta: float, h: float, nz: int, scheme: str = "compact",
                    amplitudes=(0.9, 0.5, 0.25, 0.12, 0.06)) -> Array:
    """rho(z) of the stable flowing layer state at depth h on the slab's z nodes.

    Newton (:mod:`numerics.rho.continuation`) from 1 - a cos(pi z/2h) for each a in turn
    until a stable, non-static state is found.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        nz: the number of intervals in z.
        scheme: ``"central"`` or ``"compact"``.
        amplitudes: the values of a tried, in turn.

    Returns:
        rho at all nz + 1 nodes.

    Raises:
        RuntimeError: when none is found (h below the existence limit).
    """
    tried = []
    for a in amplitudes:
        try:
            st = solve_stationary(delta, h, nz, SCHEMES[scheme],
                                  guess=lambda zeta, a=a: 1.0 - a * np.cos(np.pi * zeta / 2))
        except ConvergenceError as exc:
            tried.append(f"a = {a}: {str(exc)[:60]}")
            continue
        if st.stable and np.max(np.abs(1.0 - st.rho)) > 1e-6:
            return st.rho
        tried.append(f"a = {a}: {'static' if st.stable else 'unstable'} state")
    raise RuntimeError(f"no stable flowing layer state at delta = {delta}, h = {h} (nz = {nz}); "
                       f"Newton from each guess gave: {'; '.join(tried)}. The depth is "
                       f"probably below the existence limit h_s(delta)")


def initial_region(grid: Grid2D, rho_flow: Array, width: float, edge: float) -> Array:
    """The initial state: a flowing region in the static layer.

    ``rho = 1 - chi(x) (1 - rho_flow(z))`` with ``chi = (1 - tanh((|x - x_c| - width)/edge))/2``:
    the flowing state inside ``|x - x_c| < width``, the static one outside (x_c = L/2
    periodic, 0 with a mirror end).

    Args:
        grid: the slab's :class:`numerics.rho.grids.Grid2D`.
        rho_flow: the flowing state at all z nodes.
        width: the region's half-width.
        edge: the width of the join.

    Returns:
        rho on the unknowns.
    """
    gx = grid.x
    xc = 0.5 * (gx.b + gx.a) if gx.periodic else gx.a
    chi = 0.5 * (1.0 - np.tanh((np.abs(gx.x - xc) - width) / edge))
    return 1.0 - np.outer(chi, 1.0 - np.asarray(rho_flow)[grid.z.unknown_slice])


@dataclass(frozen=True)
class SlabFront:
    """The result of :func:`spreading_speed`.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        length: the length L.
        nx: the number of intervals in x.
        nz: the number of intervals in z.
        dx: the x spacing.
        dz: the z spacing.
        scheme: the (x, z) schemes.
        stepper: the stepper's name.
        dt: the step.
        x_bc: the x boundary condition.
        t_end: the end of the run.
        t_fit: the start of the fit.
        speed: d(half-width)/dt fitted over [t_fit, t_end] (> 0: the region spreads).
        stderr: the fit's standard error.
        speed_late: the same fit over the last half of that window.
        speed_crossing: the mean outward speed of the half-plateau crossings (with the
            grid-phase error of interpolation).
        plateau: A at the centre at t_end.
        plateau_drift: its relative change over the window.
        far_field: the window's maximum of A at the far end over the plateau.
        t: the tracked times.
        edges: the right edge's distance from the centre.
        half_width: the equivalent half-width.
        rho: the state at t_end (unknowns).
        n_steps: the number of steps.
        wall_s: the run's wall-clock seconds.
    """

    delta: float
    h: float
    length: float
    nx: int
    nz: int
    dx: float
    dz: float
    scheme: tuple[str, str]
    stepper: str
    dt: float
    x_bc: str
    t_end: float
    t_fit: float
    speed: float
    stderr: float
    speed_late: float
    speed_crossing: float
    plateau: float
    plateau_drift: float
    far_field: float
    t: Array
    edges: Array
    half_width: Array
    rho: Array
    n_steps: int
    wall_s: float


def _stepper(name: str | Stepper) -> Stepper:
    return by_name(name, SLAB_STEPPERS, " (the slab's compact Jacobian is too large for a "
                   "dense BDF)")


def _crossing_speed(t: Array, edges: Array, t_min: float) -> float:
    """Mean outward speed of the half-plateau crossings (columns: left, right)."""
    right = front_speed_fit(t, edges[:, 1], t_min)
    left = front_speed_fit(t, edges[:, 0], t_min)
    return 0.5 * (right.speed - left.speed)


def spreading_speed(delta: float, h: float, length: float, width: float, nx: int, nz: int,
                    t_end: float, *, t_fit: float | None = None,
                    scheme: str | tuple[str, str] = "compact", stepper: str | Stepper = "sbdf2",
                    dt: float | None = None, x_bc: str = "neumann", edge: float | None = None,
                    split: bool = True, every: int = 1) -> SlabFront:
    """The speed at which a flowing region of the chute slab spreads (> 0) or shrinks (< 0).

    Initial state (:func:`initial_region`): the stable flowing layer state in
    ``|x - x_c| < width``, rho = 1 outside. The edges are tracked by an :class:`EdgeTracker`
    and the speed is the least-squares slope of the half-width over [t_fit, t_end].
    Accuracy in time is the caller's: halve dt to check it.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        length: the length L.
        width: the region's half-width.
        nx: the number of intervals in x.
        nz: the number of intervals in z.
        t_end: the end of the run.
        t_fit: the start of the fit (default: t_end/2).
        scheme: ``"central"`` or ``"compact"``, or an (x, z) pair of them.
        stepper: ``"sbdf2"``, ``"rk4"`` or a stepper.
        dt: the step (default: the stability limit; for SBDF2 on the split problem with
            h > h_c at most half the solvability limit ``1/top_rate``).
        x_bc: ``"neumann"`` (the region centred on the no-flux end x = 0, a mirror that
            halves the cost) or ``"periodic"`` (centred at L/2).
        edge: the width of the initial join (default: width/4).
        split: split about the static state (:func:`slab_problem`).
        every: track the edges every ``every`` steps.

    Returns:
        The :class:`SlabFront`.
    """
    if not (math.isfinite(width) and 0 < width < (length if x_bc == "neumann" else length / 2)):
        raise ValueError(f"width must lie in (0, {'L' if x_bc == 'neumann' else 'L/2'}) for "
                         f"the region to fit the domain, got width = {width}, L = {length}")
    if not (math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be positive and finite, got {t_end!r}")
    problem = slab_problem(delta, h, length, nx, nz, scheme, x_bc, split)
    grid = problem.op.grid
    sx, sz = _pair(scheme)
    edge = width / 4 if edge is None else float(edge)
    u0 = initial_region(grid, flowing_profile(delta, h, nz, sz), width, edge)
    st = _stepper(stepper)
    if dt is None:
        dt = st.default_dt(problem, u0)
        top = getattr(problem.op, "top_rate", -1.0)
        if top > 0 and isinstance(st, SBDF2):
            dt = min(dt, 2.0 ** math.floor(math.log2(0.5 / top)))
    tracker = EdgeTracker(grid, every=every)
    run = integrate(problem, u0, (0.0, t_end), st, dt=dt, save_at=(t_end,), trackers=(tracker,))
    tr = run.tracks[tracker.name]
    t_fit = 0.5 * t_end if t_fit is None else float(t_fit)
    fit = front_speed_fit(tr.t, tr.values[:, 4], t_fit)
    late = front_speed_fit(tr.t, tr.values[:, 4], 0.5 * (t_fit + t_end))
    window = tr.t >= t_fit
    plateau = tr.values[window, 0]
    return SlabFront(
        float(delta), float(h), float(length), grid.x.n, grid.z.n, grid.x.dx, grid.z.dx,
        (sx, sz), st.name, float(dt), x_bc, float(t_end), t_fit, fit.speed, fit.stderr,
        late.speed, _crossing_speed(tr.t, tr.values[:, 1:3], t_fit),
        float(plateau[-1]), float(np.ptp(plateau) / abs(plateau[-1])),
        float(np.max(np.abs(tr.values[window, 3])) / abs(plateau[-1])),
        tr.t, tr.values[:, 2] - (0.0 if x_bc == "neumann" else 0.5 * length), tr.values[:, 4],
        run.u[-1], run.n_steps, run.wall_s)


# ------------------------------------------------------------------------------ energy


def potential(rho: Array, delta: float) -> Array:
    """The potential F(rho), the integral of f of Eq. 4 from 1 to rho.

    ``-rho^4/4 + (1 + delta) rho^3/3 - delta rho^2/2`` minus its value at rho = 1, so that
    the static state has F = 0. Eq. 4 is the gradient flow ``rho_t = -dE/drho`` of
    ``E = int (|grad rho|^2/2 - F(rho))``.

    Args:
        rho: the order parameter.
        delta: the control parameter of Eq. 4.

    Returns:
        F(rho), of the shape of ``rho``.
    """
    def poly(r):
        return -r**4 / 4.0 + (1.0 + delta) * r**3 / 3.0 - delta * r**2 / 2.0

    return poly(np.asarray(rho, dtype=float)) - poly(1.0)


@dataclass(frozen=True)
class EnergyBalance:
    """The speed of a steady front from the gradient structure of Eq. 4.

    For rho(x - v t, z) between the flowing layer and rho = 1, multiplying Eq. 4 by rho_x
    and integrating over the slab gives ``v int int rho_x^2 dx dz = e_static - e_flowing``,
    e the energy of a layer per unit length (:func:`layer_energy`). So the flowing region
    spreads (v > 0) exactly when its layer energy is the lower.

    Attributes:
        e_static: the static layer's energy, 0.
        e_flowing: the energy of the column at the region's centre.
        dissipation: ``int int rho_x^2 dx dz`` per front.
        speed: ``(e_static - e_flowing) / dissipation``.
    """

    e_static: float
    e_flowing: float
    dissipation: float
    speed: float


def _trapezoid_weights(g: Grid1D) -> Array:
    """Trapezoidal weights on g's unknowns (an omitted Dirichlet end holds u - value = 0)."""
    w = np.full(g.size, g.dx)
    if not g.periodic:
        if g.left.kind == "neumann":
            w[0] *= 0.5
        if g.right.kind == "neumann":
            w[-1] *= 0.5
    return w


def energy_balance(front: SlabFront) -> EnergyBalance:
    """The :class:`EnergyBalance` of the final state of a :func:`spreading_speed` run.

    Integrals by parts with the run's own operators, ``int rho_x^2 = -int (rho - 1) D2x rho``
    and likewise in z (the boundary terms vanish at no-flux, periodic and rho = 1 ends),
    trapezoidal in x and z: O(dx^p + dz^p) with p the schemes' order.

    Args:
        front: the :class:`SlabFront`.

    Returns:
        The :class:`EnergyBalance`.
    """
    grid = slab_grid(front.h, front.length, front.nx, front.nz, front.x_bc)
    lap = slab_laplacian(grid, front.scheme)
    rho = front.rho
    wx, wz = _trapezoid_weights(grid.x), _trapezoid_weights(grid.z)
    n_fronts = 1 if front.x_bc == "neumann" else 2
    d2x = np.moveaxis(lap.op_x.apply(np.moveaxis(rho, 0, -1)), -1, 0)
    dissipation = float(wx @ (-(rho - 1.0) * d2x) @ wz) / n_fronts
    centre = 0 if front.x_bc == "neumann" else grid.x.n // 2
    e_flow = layer_energy(rho[centre], lap.op_z, front.delta)
    return EnergyBalance(0.0, e_flow, dissipation, -e_flow / dissipation)


def layer_energy(col: Array, op_z, delta: float) -> float:
    """The energy ``e = int_{-h}^0 (rho_z^2/2 - F(rho)) dz`` of a layer per unit length.

    ``int rho_z^2 = -int (rho - 1) D2z rho`` by parts, trapezoidal rule. e = 0 for the static
    layer; a flowing state with e < 0 invades it (:class:`EnergyBalance`).

    Args:
        col: rho(z) on the unknowns of ``op_z`` (rho = 1 at the bed).
        op_z: the z operator.
        delta: the control parameter of Eq. 4.

    Returns:
        e.
    """
    col = np.asarray(col, dtype=float)
    wz = _trapezoid_weights(op_z.grid)
    return float(wz @ (-0.5 * (col - 1.0) * op_z.apply(col) - potential(col, delta)))
