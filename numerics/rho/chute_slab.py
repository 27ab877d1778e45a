"""The chute slab: Eq. (4), rho_t = lap rho + rho (1 - rho)(rho - delta), on (x, z) in
[0, L] x [-h, 0] with rho(-h) = 1 (rough bed) and rho_z(0) = 0 (free surface), periodic or
no-flux in x. The scene of the amplitude equation's x-dependence (Eq. 12): a flowing region
of the layer spreads along x or shrinks, and :func:`spreading_speed` measures how fast.

Pieces, all shared: :class:`numerics.rho.grids.Grid1D` per axis, :class:`numerics.rho.stencils.
Laplacian2D` (central order 2 or compact order 4 per axis, chosen separately), the steppers of
:mod:`numerics.rho.steppers` (SBDF2 with the exact 2D shifted solve, or RK4), the front tracker of
:mod:`numerics.rho.trackers` (:class:`LevelCrossing` on the projected amplitude, then
:func:`front_speed_fit`), and the flowing layer state of :mod:`numerics.rho.continuation`.

Split about the static state. Near threshold the linear rate of the mode cos(pi z/2h),
lambda = (delta - 1) - pi^2/(4h^2), is the small difference of two O(1) terms; an IMEX step
that puts the reaction delta - 1 on the explicit side and the diffusion on the implicit side
commits O(dt^2) errors in each, and so in lambda, while the dynamics runs at rates ~ |lambda|.
:class:`StaticSplit` moves the linearisation f'(1) (rho - 1), f'(1) = delta - 1, to the
implicit side with the Laplacian; the explicit remainder f(rho) - f'(1)(rho - 1) =
-(2 - delta)(1 - rho)^2 + (1 - rho)^3 is quadratic in the small 1 - rho. The discrete
equation is unchanged (only the step's splitting): steady states and the spatial error are
the same, and SBDF2's temporal error is set by the slow dynamics (rates ~ b^2/c of the AE)
instead of by the O(1) rates that cancel. Measured on a front at delta = 1.8 (h above the
Maxwell depth): the speed's temporal error is 7e-8 dt^2 split against 5.3e-6 dt^2 unsplit,
and the unsplit step is capped at dt = 1.6 by the explicit reaction (split: 89).

Edges. The amplitude A(x, t) = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz (the projection of
Eq. (11)) is integrated by the trapezoidal rule on the z nodes; its integrand has zero
z-derivative at both ends (rho = 1 and cos = 0 at the bed, rho_z = 0 and sin = 0 at the
surface), so the rule is O(dz^4) (Euler-Maclaurin). An edge is where A crosses half the
plateau value A(centre) (cubic interpolation, O(dx^4)); the speed is measured from the
equivalent half-width int A dx / A(centre), which moves with the edges but carries no
grid-phase error (see :class:`EdgeTracker`). :func:`energy_balance` recomputes the speed
from the gradient structure of Eq. (4), a check independent of the time fit.

Design orders: the measured speed inherits the spatial orders of the Laplacian (2 central, 4
compact; shown in tests/test_chute_slab.py and verification.claims.sim_slab) and SBDF2's
order 2 or RK4's 4 in time.

The simulator uses only the model equation (numerics.rho.model); it never imports theory.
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
    """x in [0, L] (periodic, or no-flux rho_x = 0 at both ends), z in [-h, 0] with rho = 1
    at the bed and rho_z = 0 at the free surface (the chute's BCs, as in the paper)."""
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
    """lap = D2x + D2z on the slab, each axis with its own scheme ('central' or 'compact')."""
    sx, sz = _pair(scheme)
    return Laplacian2D(SCHEMES[sx](grid.x), SCHEMES[sz](grid.z))


@dataclass(frozen=True, eq=False)
class StaticSplit:
    """L rho = lap rho + sigma (rho - 1), sigma = f'(1) = delta - 1: the Laplacian plus the
    linearisation of Eq. (4) about the static state, for the implicit side of SBDF2 (see the
    module docstring). Offers what the steppers use: apply, shifted_solve, spectral_radius.

    (I - c L) U = R is (1 - c sigma) U - c lap U = R - c sigma, i.e. lap's own shifted solve
    with c' = c / (1 - c sigma) and R' = (R - c sigma)/(1 - c sigma): exact, one cached
    factorisation per c. It is uniquely solvable when c * top_rate < 1, top_rate the largest
    eigenvalue of L, sigma - mu_z (mu_z the smallest eigenvalue of -D2z; the x operator with
    periodic or zero-flux ends has 0 as its top eigenvalue): top_rate < 0 wherever rho = 1
    is linearly stable (h < h_c), so every step is solvable there.
    """

    lap: Laplacian2D
    sigma: float

    @property
    def grid(self) -> Grid2D:
        return self.lap.grid

    @property
    def shape(self) -> tuple[int, int]:
        return self.lap.shape

    @property
    def order(self) -> int:
        return self.lap.order

    @property
    def name(self) -> str:
        return f"{self.lap.name} + (delta - 1)(rho - 1)"

    def apply(self, U: Array) -> Array:
        return self.lap.apply(U) + self.sigma * (U - 1.0)

    def spectral_radius(self) -> float:
        """rho(L) <= rho(lap) + |sigma| (both symmetric-like; Weyl)."""
        return self.lap.spectral_radius() + abs(self.sigma)

    @cached_property
    def top_rate(self) -> float:
        """Largest eigenvalue of L: sigma minus the smallest decay rate of D2z (dense eig of
        the z operator, at most a few hundred unknowns)."""
        mu_z = -float(np.max(np.linalg.eigvals(self.lap.op_z.matrix()).real))
        return self.sigma - mu_z

    def shifted_solve(self, c: float, R: Array) -> Array:
        """Solve (I - c L) U = R exactly (see the class docstring)."""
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
    """Eq. (4) on the slab. split=True: implicit part L = lap + (delta - 1)(rho - 1)
    (:class:`StaticSplit`), explicit remainder f(rho) - (delta - 1)(rho - 1); split=False:
    implicit lap, explicit f, as :func:`numerics.rho.steppers.rho_equation`. Same equation."""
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
    """w with A = (1 - rho) @ w = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz over the z
    unknowns: trapezoidal rule (the bed node, where 1 - rho = 0, drops out). O(dz^4): the
    integrand's z-derivative vanishes at both ends (module docstring)."""
    h = grid_z.b - grid_z.a
    z = grid_z.x
    w = (2.0 / h) * grid_z.dx * np.cos(np.pi * z / (2.0 * h))
    if grid_z.right.kind == "neumann":
        w[-1] *= 0.5  # the surface node z = 0 is an end of the rule
    return w


def projected_amplitude(rho: Array, grid_z: Grid1D) -> Array:
    """A(x) of Eq. (11) projected from rho(x, z) (last axis z)."""
    return (1.0 - np.asarray(rho)) @ projection_weights(grid_z)


class EdgeTracker(Tracker):
    """Records (plateau, left edge, right edge, far field, half-width) of a flowing region.

    plateau     A at the region's centre x_c (x_c = 0 with a mirror end, L/2 periodic)
    edges       where A crosses half the plateau (LevelCrossing, cubic, on each side of x_c;
                with a mirror end the left edge is minus the right one)
    far field   A at the point farthest from x_c (small if the domain is long enough)
    half-width  the equivalent half-width int A dx / (n_edges plateau), trapezoidal rule;
                it moves with the edges once the front's shape is steady, but is free of
                the grid-phase error of an interpolated crossing (an oscillation of period
                dx / v that biases a fitted slope): the rule is spectrally accurate for a
                periodic or zero-flux A, so its error is the discretisation's alone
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
    """rho(z) of the stable flowing layer state at depth h on the slab's z nodes (all
    nz + 1): Newton (numerics.rho.continuation) from 1 - a cos(pi z/2h) for each a in turn until
    a stable, non-static state is found; RuntimeError if none (h below the existence limit)."""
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
    """rho = 1 - chi(x) (1 - rho_flow(z)) with chi = (1 - tanh((|x - x_c| - width)/edge))/2:
    the flowing state inside |x - x_c| < width, the static one outside, joined over ~edge
    (x_c = L/2 periodic, 0 with a mirror end). rho_flow at all z nodes."""
    gx = grid.x
    xc = 0.5 * (gx.b + gx.a) if gx.periodic else gx.a
    chi = 0.5 * (1.0 - np.tanh((np.abs(gx.x - xc) - width) / edge))
    return 1.0 - np.outer(chi, 1.0 - np.asarray(rho_flow)[grid.z.unknown_slice])


@dataclass(frozen=True)
class SlabFront:
    """Result of :func:`spreading_speed`.

    speed        d(half-width)/dt, the equivalent half-width int A dx / plateau fitted over
                 [t_fit, t_end] (> 0: the flowing region spreads into the static layer)
    stderr       the fit's standard error
    speed_late   the same fit over the last half of that window: |speed - speed_late|
                 shows what the transient still contributes
    speed_crossing  the mean outward speed of the half-plateau crossings over [t_fit, t_end]
                 (carries the grid-phase error of interpolation, see EdgeTracker)
    plateau      A at the centre at t_end; plateau_drift its relative change over the window
    far_field    max over the window of A at the far end / plateau (domain long enough if
                 small)
    t            the tracked times
    edges        the right edge's distance from the centre (half-plateau crossing)
    half_width   the equivalent half-width
    rho          the state at t_end (unknowns, shape (nx, nz) or (nx + 1, nz))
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
    """Speed at which a flowing region of the chute slab spreads (> 0) or shrinks (< 0).

    Initial state (:func:`initial_region`): the stable flowing layer state in |x - x_c| <
    width, rho = 1 outside, joined over ``edge`` (default width/4). With x_bc="neumann" the
    region is centred on the no-flux end x = 0 (it stands for a region of half-width
    ``width`` in a domain of length 2L: the mirror halves the cost); "periodic" centres it at
    L/2. The edges are tracked every ``every`` steps (:class:`EdgeTracker`) and their speed
    is the least-squares slope over [t_fit, t_end] (default: the second half).

    dt: SBDF2/RK4 step (default: the stepper's stability limit, and for SBDF2 on the split
    problem at most half the solvability limit 1/top_rate if h > h_c). Accuracy in time is
    the caller's: halve dt to check it.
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
    """F(rho) = int_1^rho f, f of Eq. (4): -rho^4/4 + (1 + delta) rho^3/3 - delta rho^2/2
    minus its value at rho = 1, so that the static state has F = 0. (Eq. 4 is the gradient
    flow rho_t = -dE/drho of E = int (|grad rho|^2 / 2 - F(rho)).)"""
    def poly(r):
        return -r**4 / 4.0 + (1.0 + delta) * r**3 / 3.0 - delta * r**2 / 2.0

    return poly(np.asarray(rho, dtype=float)) - poly(1.0)


@dataclass(frozen=True)
class EnergyBalance:
    """Speed of a steady front from the gradient structure of Eq. (4).

    For rho(x - v t, z) between the flowing layer (behind) and rho = 1 (ahead), multiplying
    Eq. (4) by rho_x and integrating over the slab gives v int int rho_x^2 dx dz =
    e_static - e_flowing, with e = int_{-h}^0 (rho_z^2/2 - F(rho)) dz the energy of a layer
    per unit length (the z boundary terms vanish: rho_z = 0 at the surface, rho_x = 0 at the
    bed). So the flowing region spreads (v > 0) exactly when its layer energy is the lower.

    e_static      0 (F(1) = 0, rho_z = 0)
    e_flowing     e of the column at the region's centre
    dissipation   int int rho_x^2 dx dz per front
    speed         (e_static - e_flowing) / dissipation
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
    """:class:`EnergyBalance` of the final state of a :func:`spreading_speed` run.

    Integrals by parts with the run's own operators, int rho_x^2 = -int (rho - 1) D2x rho and
    int rho_z^2 = -int (rho - 1) D2z rho (the boundary terms vanish at no-flux, periodic and
    rho = 1 ends), trapezoidal in x and z: O(dx^p + dz^p) with p the schemes' order (the
    integrands have zero derivative at the ends).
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
    """e = int_{-h}^0 (rho_z^2/2 - F(rho)) dz of a layer rho(z) given on op_z's unknowns
    (rho = 1 at the bed): int rho_z^2 = -int (rho - 1) D2z rho by parts, trapezoidal rule.
    e = 0 for the static layer; a flowing state with e < 0 invades it (EnergyBalance)."""
    col = np.asarray(col, dtype=float)
    wz = _trapezoid_weights(op_z.grid)
    return float(wz @ (-0.5 * (col - 1.0) * op_z.apply(col) - potential(col, delta)))
