"""Stationary chute states of Eq. 4: Newton solves, arclength continuation, folds, stability.

The chute layer obeys rho'' + f(rho) = 0 on z in [-h, 0], rho_z(0) = 0, rho(-h) = 1 (Eq. 4
stationary, the paper's boundary conditions). With z = h zeta the grid zeta in [-1, 0] is
fixed and h a parameter; :class:`ChuteBVP` is the discrete system
``G(u; h, delta) = B u + g + h^2 A f(u) = 0`` of any
:class:`numerics.rho.stencils.Operator1D` ``D2 u = A^{-1}(B u + g)``, banded and polynomial
in h. Its solutions, with their growth rates (the eigenvalues of ``D2/h^2 + diag f'``), are
:class:`Stationary` states: at fixed h (:func:`solve_stationary`) or at a prescribed surface
value (:func:`solve_at_rho0`), by Newton's method (:mod:`.newton`).

:func:`continue_branch` traces a :class:`Branch` by pseudo-arclength continuation in h or
delta; :func:`locate_fold` finds the fold h_s(delta) of Eq. 8 (a :class:`Fold`) by the
extended (Moore-Spence) system, or raises :class:`NoFoldError` where there is none;
:func:`extrapolated_fold` combines folds on several grids by Romberg extrapolation (an
:class:`ExtrapolatedFold`). The formulation and the observed orders are described in the docs
page "The rho-equation simulator".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps
from scipy.interpolate import CubicSpline
from scipy.sparse.linalg import LinearOperator, eigs, splu

from .grids import Grid1D, dirichlet, neumann
from .model import d2f, df, f
from .newton import ConvergenceError, NewtonResult, bordered_matrix, newton_solve
from .stencils import Operator1D, central_laplacian

__all__ = ["Branch", "ChuteBVP", "ExtrapolatedFold", "Fold", "NoFoldError", "Stationary",
           "continue_branch", "default_h_start", "extrapolated_fold", "flowing_guess",
           "locate_fold", "solve_at_rho0", "solve_flowing_layer", "solve_stationary",
           "trace_flowing_branch"]

OpFactory = Callable[[Grid1D], Operator1D]

_COS_TURN = 0.95  # largest accepted turn of the tangent per step, ~18 degrees
_DENSE_EIG_MAX = 64  # below this size a dense generalised eigensolve is cheaper than ARPACK
_DELTA_HOMOTOPY = 0.8  # below it the flowing guess is far from the state (solve_flowing_layer)


class NoFoldError(RuntimeError):
    """The flowing branch has no fold (supercritical, delta >= 2), or the extended system
    converged to the bifurcation point of the static state rho = 1 instead of a fold."""


def _check_finite_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


# ------------------------------------------------------------------------------- the system


@dataclass(frozen=True)
class ChuteBVP:
    """The discretised chute problem on zeta = z/h in [-1, 0].

    The stationary Eq. 4, ``rho_zetazeta / h^2 + f(rho) = 0``, multiplied through by
    ``h^2 A``::

        G(u; h, delta) = B u + g + h^2 A f(u) = 0,

    which has the same solutions, keeps the Jacobian ``G_u = B + h^2 A diag f'(u)`` banded
    for compact schemes and is polynomial in h.

    Attributes:
        delta: the control parameter of Eq. 4.
        op: the :class:`numerics.rho.stencils.Operator1D` on zeta (rho = 1 at the bed,
            ``rho_zeta = 0`` at the surface).
    """

    delta: float
    op: Operator1D

    @classmethod
    def on_grid(cls, delta: float, n: int, op_factory: OpFactory = central_laplacian
                ) -> ChuteBVP:
        """The problem on the grid zeta in [-1, 0] with n intervals and the chute's BCs.

        Args:
            delta: the control parameter of Eq. 4.
            n: the number of intervals.
            op_factory: builds the operator from the grid (e.g. ``central_laplacian``).

        Returns:
            The :class:`ChuteBVP`.
        """
        if not math.isfinite(delta):
            raise ValueError(f"delta must be finite, got {delta!r}")
        grid = Grid1D(-1.0, 0.0, n, dirichlet(1.0), neumann(0.0))
        op = op_factory(grid)
        if not isinstance(op, Operator1D) or op.grid != grid:
            raise TypeError("op_factory(grid) must return an Operator1D on that grid")
        return cls(float(delta), op)

    @property
    def size(self) -> int:
        """The number of unknowns (the bed node is fixed)."""
        return self.op.grid.size

    @property
    def zeta(self) -> np.ndarray:
        """All nodes, bed (zeta = -1) to surface (zeta = 0)."""
        return self.op.grid.nodes

    @property
    def weights(self) -> np.ndarray:
        """Trapezoid weights on the unknowns: the L2(-1, 0) norm makes arclength
        independent of n (the bed node, fixed, carries no weight)."""
        w = np.full(self.size, self.op.grid.dx)
        w[-1] *= 0.5
        return w

    def full(self, u: np.ndarray) -> np.ndarray:
        """rho at all nodes.

        Args:
            u: the unknowns.

        Returns:
            The values at all nodes, the bed's rho = 1 included.
        """
        return self.op.grid.full(u)

    def with_delta(self, delta: float) -> ChuteBVP:
        """The same problem at another delta.

        Args:
            delta: the new control parameter.

        Returns:
            The :class:`ChuteBVP`.
        """
        return ChuteBVP(float(delta), self.op)

    # G and its derivatives, Eq. (4) stationary times h^2 A (see the class docstring)
    def residual(self, u: np.ndarray, h: float) -> np.ndarray:
        """The residual G(u; h, delta).

        Args:
            u: the unknowns.
            h: the layer depth.

        Returns:
            ``B u + g + h^2 A f(u)``.
        """
        return self.op.B @ u + self.op.g + h**2 * (self.op.A @ f(u, self.delta))

    def jacobian(self, u: np.ndarray, h: float) -> sps.csc_matrix:
        """The Jacobian ``G_u = B + h^2 A diag f'(u)``.

        Args:
            u: the unknowns.
            h: the layer depth.

        Returns:
            The sparse (banded) matrix.
        """
        d = h**2 * df(u, self.delta)
        if self.op.explicit:
            return (self.op.B + sps.diags(d)).tocsc()
        return (self.op.B + self.op.A @ sps.diags(d)).tocsc()

    def d_dh(self, u: np.ndarray, h: float) -> np.ndarray:
        """The derivative of G in h.

        Args:
            u: the unknowns.
            h: the layer depth.

        Returns:
            ``G_h = 2 h A f(u)``.
        """
        return 2.0 * h * (self.op.A @ f(u, self.delta))

    def d_ddelta(self, u: np.ndarray, h: float) -> np.ndarray:
        """The derivative of G in delta.

        Args:
            u: the unknowns.
            h: the layer depth.

        Returns:
            ``G_delta = -h^2 A u (1 - u)``.
        """
        # df/d delta = -rho (1 - rho)
        return -h**2 * (self.op.A @ (u * (1.0 - u)))

    def d_dparam(self, u: np.ndarray, h: float, param: str) -> np.ndarray:
        """The derivative of G in the continuation parameter.

        Args:
            u: the unknowns.
            h: the layer depth.
            param: ``"h"`` or ``"delta"``.

        Returns:
            G_h or G_delta.
        """
        return self.d_dh(u, h) if param == "h" else self.d_ddelta(u, h)

    def growth_rates(self, u: np.ndarray, h: float, k: int = 3) -> np.ndarray:
        """The k largest growth rates mu of ``L = D2/h^2 + diag f'(u)``.

        They solve the generalised problem ``G_u v = mu h^2 A v`` (``eig(G_u)`` itself is
        ``h^2 A L``, not the growth rates). The chute operator is of Sturm-Liouville type,
        so its spectrum is real and the real parts are returned.

        Args:
            u: the unknowns.
            h: the layer depth.
            k: how many.

        Returns:
            The rates, largest first.
        """
        A = self.op.A
        M = (self.op.B / h**2 + A @ sps.diags(df(u, self.delta))).tocsc()  # = A L
        if self.size <= _DENSE_EIG_MAX:
            mu = sla.eigvals(M.toarray(), A.toarray())
        else:
            mu = _top_eigs(M, A, float(np.max(df(u, self.delta))), k)
        if not np.all(np.isfinite(mu)):
            raise RuntimeError(f"growth rates are not finite at h = {h}: {mu}")
        return np.sort(mu.real)[::-1][:k]


def _top_eigs(M: sps.csc_matrix, A: sps.csc_matrix, df_max: float, k: int) -> np.ndarray:
    """Largest eigenvalues of M v = mu A v by shift-invert about sigma above the spectrum:
    D2 is negative definite, so mu <= max f' < sigma, and the largest mu are the nu = 1/(mu -
    sigma) of largest modulus of T = (M - sigma A)^{-1} A."""
    sigma = df_max + 1.0
    lu = splu((M - sigma * A).tocsc())
    T = LinearOperator(M.shape, matvec=lambda v: lu.solve(A @ v), dtype=float)
    nu = eigs(T, k=k, which="LM", return_eigenvectors=False, v0=np.ones(M.shape[0]),
              tol=1e-13)
    mu = sigma + 1.0 / nu
    if np.any(mu.real > sigma):
        raise RuntimeError(f"growth rate above the shift {sigma}: the operator is not negative "
                           f"definite; use a dense eigensolve")
    return mu


# ------------------------------------------------------------------------------- states


@dataclass(frozen=True)
class Stationary:
    """A stationary chute state: profile, surface value and stability.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        scheme: the operator's name.
        n: the number of grid intervals.
        zeta: all nodes z/h in [-1, 0].
        rho: rho there (``rho[0] = 1`` at the bed).
        rho0: rho at the free surface z = 0.
        growth_rates: the largest growth rates mu of the linearised dynamics, largest first.
        iterations: Newton's number of steps.
        residuals: Newton's max-norm residual history.
    """

    delta: float
    h: float
    scheme: str
    n: int
    zeta: np.ndarray
    rho: np.ndarray
    rho0: float
    growth_rates: np.ndarray
    iterations: int
    residuals: tuple[float, ...]

    @property
    def stable(self) -> bool:
        """True when the largest growth rate is negative."""
        return bool(self.growth_rates[0] < 0)

    @property
    def n_unstable(self) -> int:
        """Positive growth rates among those computed (len(growth_rates) is a cap)."""
        return int(np.sum(self.growth_rates > 0))


def flowing_guess(zeta: np.ndarray, h: float, delta: float) -> np.ndarray:
    """A Newton start for a flowing state: rho small in the bulk, rising to 1 at the bed.

    rho = exp(-sqrt(delta) (z + h)), the decay from the bed into the saddle rho = 0 of
    rho'' = -f(rho) (rate ``sqrt(-f'(0))``).

    Args:
        zeta: the nodes z/h in [-1, 0].
        h: the layer depth.
        delta: the control parameter of Eq. 4.

    Returns:
        rho at the nodes.
    """
    return np.exp(-math.sqrt(abs(delta)) * h * (1.0 + zeta))


def _state(bvp: ChuteBVP, u: np.ndarray, h: float, iterations: int,
           residuals: tuple[float, ...], k: int = 3) -> Stationary:
    rho = bvp.full(u)
    return Stationary(bvp.delta, float(h), bvp.op.name, bvp.op.grid.n, bvp.zeta, rho,
                      float(rho[-1]), bvp.growth_rates(u, h, k), iterations, residuals)


def solve_stationary(delta: float, h: float, n: int, op_factory: OpFactory = central_laplacian,
                     guess: np.ndarray | Callable[[np.ndarray], np.ndarray] | None = None,
                     tol: float = 1e-11, max_iter: int = 50) -> Stationary:
    """The stationary state at fixed depth h, by damped Newton on the chute problem.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        n: the number of intervals.
        op_factory: builds the operator from the grid.
        guess: rho at all n + 1 nodes, or a callable of zeta (default :func:`flowing_guess`).
        tol: Newton's max-norm step tolerance.
        max_iter: the largest number of Newton steps.

    Returns:
        The :class:`Stationary` state.

    Raises:
        numerics.rho.newton.ConvergenceError: when Newton fails.
    """
    h = _check_finite_positive("h", h)
    bvp = ChuteBVP.on_grid(delta, n, op_factory)
    zeta = bvp.zeta
    if guess is None:
        rho = flowing_guess(zeta, h, delta)
    elif callable(guess):
        rho = np.asarray(guess(zeta), dtype=float)
    else:
        rho = np.asarray(guess, dtype=float)
    if rho.shape != zeta.shape or not np.all(np.isfinite(rho)):
        raise ValueError(f"guess must give {zeta.size} finite values (all nodes), "
                         f"got shape {rho.shape}")
    sol = newton_solve(lambda u: bvp.residual(u, h), lambda u: bvp.jacobian(u, h),
                  rho[bvp.op.grid.unknown_slice], tol, max_iter,
                  f"Newton on the chute BVP at h = {h}, delta = {delta}", damped=True)
    return _state(bvp, sol.x, h, sol.iterations, sol.residuals)


def _at_rho0(bvp: ChuteBVP, rho0: float, x0: np.ndarray, tol: float, max_iter: int,
             what: str, damped: bool = False) -> NewtonResult:
    """Newton for (u, h) on G(u; h) = 0 bordered by u_surface = rho0 (the row e_n; the
    Jacobian's last column is G_h), from x0 = (u, h)."""
    e = np.zeros(bvp.size)
    e[-1] = 1.0

    def residual(y):
        return np.concatenate([bvp.residual(y[:-1], y[-1]), [y[-2] - rho0]])

    def jacobian(y):
        return bordered_matrix(bvp.jacobian(y[:-1], y[-1]), bvp.d_dh(y[:-1], y[-1]), e, 0.0)

    return newton_solve(residual, jacobian, x0, tol, max_iter, what, damped)


def solve_at_rho0(delta: float, rho0: float, n: int, op_factory: OpFactory = central_laplacian,
                  start: Stationary | Fold | None = None, h: float | None = None,
                  tol: float = 1e-12, max_iter: int = 40) -> Stationary:
    """The stationary state with surface value rho0, its depth h unknown.

    Damped Newton on the chute problem bordered by rho(0) = rho0. It is regular at the fold,
    where h(rho0) is stationary, and cannot fall onto rho = 1 (rho0 < 1 is imposed), so it
    reaches both sides of the fold and states next to the neutral curve.

    Args:
        delta: the control parameter of Eq. 4.
        rho0: the surface value, in (0, 1).
        n: the number of intervals.
        op_factory: builds the operator from the grid.
        start: a :class:`Stationary` or :class:`Fold` on any grid to start from (its profile
            interpolated onto this one, and its depth); exactly one of start and h.
        h: the starting depth, with the small-amplitude mode 1 - (1 - rho0) cos(pi zeta/2)
            (for states next to the neutral curve h_c).
        tol: Newton's max-norm step tolerance.
        max_iter: the largest number of Newton steps.

    Returns:
        The :class:`Stationary` state.

    Raises:
        numerics.rho.newton.ConvergenceError: when Newton fails.
    """
    rho0 = float(rho0)
    if not 0.0 < rho0 < 1.0:
        raise ValueError(f"rho0 must lie in (0, 1), got {rho0!r}")
    if (start is None) == (h is None):
        raise ValueError("give exactly one of start (a state) and h (a depth)")
    bvp = ChuteBVP.on_grid(delta, n, op_factory)
    zeta = bvp.zeta
    if start is None:
        rho, h0 = 1.0 - (1.0 - rho0) * np.cos(0.5 * math.pi * zeta), _check_finite_positive(
            "h", h)
    else:
        rho, h0 = _on_grid(np.asarray(start.rho), np.asarray(start.zeta), zeta), start.h
    x0 = np.concatenate([rho[bvp.op.grid.unknown_slice], [h0]])
    x0[-2] = rho0
    sol = _at_rho0(bvp, rho0, x0, tol, max_iter,
                   f"state with rho0 = {rho0:.12g} at delta = {delta} ({bvp.op.name}, n = {n})",
                   damped=True)
    h_sol = float(sol.x[-1])
    if not (math.isfinite(h_sol) and h_sol > 0):
        raise ConvergenceError(f"state with rho0 = {rho0}: Newton gave depth h = {h_sol}",
                               sol.residuals, sol.steps, sol.x)
    return _state(bvp, sol.x[:-1], h_sol, sol.iterations, sol.residuals)


# ------------------------------------------------------------------------------- folds


@dataclass(frozen=True)
class Fold:
    """A fold (limit point) of stationary states, from the extended system.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the depth (h = h_s(delta) on the discrete grid).
        param: the parameter folded in (``"h"``, or ``"delta"`` at fixed h).
        scheme: the operator's name.
        n: the number of intervals.
        zeta: all nodes z/h in [-1, 0].
        rho: the critical profile there.
        rho0: its surface value.
        phi: the null vector of G_u (all nodes, 0 at the bed), normalised ``l.phi = 1``.
        growth_rate: the largest growth rate there (0 up to the eigensolve's error).
        iterations: Newton's number of steps on the extended system.
        residuals: its max-norm residual history.
        steps: its max-norm step history.
    """

    delta: float
    h: float
    param: str
    scheme: str
    n: int
    zeta: np.ndarray
    rho: np.ndarray
    rho0: float
    phi: np.ndarray
    growth_rate: float
    iterations: int
    residuals: tuple[float, ...]
    steps: tuple[float, ...]

    @property
    def value(self) -> float:
        """The folded parameter's value (h_s for param = "h")."""
        return self.h if self.param == "h" else self.delta


def _on_grid(values: np.ndarray, zeta_from: np.ndarray, zeta_to: np.ndarray) -> np.ndarray:
    """A profile given on another grid, by cubic interpolation (a Newton start only)."""
    if values.shape == zeta_to.shape and np.array_equal(zeta_from, zeta_to):
        return values
    return CubicSpline(zeta_from, values)(zeta_to)


def _moore_spence(bvp: ChuteBVP, u: np.ndarray, phi: np.ndarray, h: float, param: str,
                  tol: float, max_iter: int) -> tuple[ChuteBVP, np.ndarray, np.ndarray, float,
                                                       NewtonResult]:
    """Newton on the extended system G = 0, G_u phi = 0, l.phi = 1 for (u, phi, p), p = h or
    delta. At a quadratic fold its Jacobian is nonsingular, so convergence is quadratic."""
    m = bvp.size
    A = bvp.op.A
    w = bvp.weights
    l_vec = w * phi / float(phi @ (w * phi))  # l.phi0 = 1, l in the L2 direction of phi0
    p0 = h if param == "h" else bvp.delta

    def split(x):
        p = x[-1]
        b = bvp if param == "h" else bvp.with_delta(p)
        return b, x[:m], x[m:2 * m], (p if param == "h" else h)

    def residual(x):
        b, uu, ph, hh = split(x)
        return np.concatenate([b.residual(uu, hh), b.jacobian(uu, hh) @ ph, [l_vec @ ph - 1.0]])

    def jacobian(x):
        b, uu, ph, hh = split(x)
        J = b.jacobian(uu, hh)
        Juu = hh**2 * (A @ sps.diags(d2f(uu, b.delta) * ph))  # d(G_u phi)/du
        if param == "h":
            Jp = 2.0 * hh * (A @ (df(uu, b.delta) * ph))  # d(G_u phi)/dh
        else:
            Jp = hh**2 * (A @ ((2.0 * uu - 1.0) * ph))  # d f'/d delta = 2 rho - 1
        Gp = b.d_dparam(uu, hh, param)
        return sps.bmat([[J, None, Gp[:, None]],
                         [Juu, J, Jp[:, None]],
                         [None, l_vec[None, :], None]], format="csc")

    sol = newton_solve(residual, jacobian, np.concatenate([u, phi, [p0]]), tol, max_iter,
                  f"extended (Moore-Spence) system for the fold in {param}")
    b, uu, ph, hh = split(sol.x)
    return b, uu, ph, hh, sol


def _fold_from(bvp: ChuteBVP, u: np.ndarray, phi: np.ndarray, h: float, param: str,
               tol: float, max_iter: int) -> Fold:
    try:
        b, uu, ph, hh, sol = _moore_spence(bvp, u, phi, h, param, tol, max_iter)
    except ConvergenceError as err:
        # the extended system is singular at the branch point on rho = 1 (G_p = 0 there):
        # Newton creeps towards it linearly; say so rather than report a failed fold
        if err.last is not None and np.max(np.abs(1.0 - err.last[:bvp.size])) < 1e-3:
            raise _branch_point_error(bvp, float(err.last[-1]), param) from err
        raise
    if np.max(np.abs(1.0 - uu)) < 1e-6:
        raise _branch_point_error(b, hh if param == "h" else b.delta, param)
    rho = b.full(uu)
    phi_full = np.zeros_like(rho)
    phi_full[b.op.grid.unknown_slice] = ph  # phi = 0 at the bed (Dirichlet node)
    return Fold(b.delta, float(hh), param, b.op.name, b.op.grid.n, b.zeta, rho, float(rho[-1]),
                phi_full, float(b.growth_rates(uu, hh, 1)[0]), sol.iterations, sol.residuals,
                sol.steps)


def _branch_point_error(b: ChuteBVP, p: float, param: str) -> NoFoldError:
    return NoFoldError(
        f"the extended system tends to rho = 1 at {param} = {p:.12g} (delta = {b.delta}): the "
        f"branch point where the branch of flowing states meets the static state (neutral "
        f"curve h_c), not a fold (for delta >= 2 the flowing branch has none: supercritical; "
        f"for 1 < delta < 2 start nearer the fold)")


def locate_fold(delta: float, n: int, op_factory: OpFactory = central_laplacian,
                guess: Fold | Stationary | None = None, tol: float = 1e-12,
                max_iter: int = 25) -> Fold:
    """h_s(delta) on the grid: the fold of the flowing branch (Eq. 8's minimum).

    Found by Newton on the extended (Moore-Spence) system ``G = 0``, ``G_u phi = 0``,
    ``l.phi = 1`` for (u, phi, h), nonsingular at a quadratic fold.

    Args:
        delta: the control parameter of Eq. 4.
        n: the number of intervals.
        op_factory: builds the operator from the grid.
        guess: a :class:`Fold` (e.g. from another resolution: its profile and null vector
            are interpolated onto this grid) or a :class:`Stationary` near the fold; default:
            the first fold of :func:`trace_flowing_branch` on this grid.
        tol: Newton's max-norm step tolerance.
        max_iter: the largest number of Newton steps.

    Returns:
        The :class:`Fold`.

    Raises:
        NoFoldError: when the flowing branch has no fold (delta >= 2: it ends on rho = 1 at
            h_c) or the system converges to that branch point.
    """
    bvp = ChuteBVP.on_grid(delta, n, op_factory)
    if guess is None:
        br = trace_flowing_branch(delta, n, op_factory)
        if not br.folds:
            raise NoFoldError(f"the flowing branch at delta = {delta} has no fold: it {br.end} "
                              f"at h = {br.h_meets_static:.12g} (its branch point on the static "
                              f"state, h_c); supercritical")
        return br.folds[0]
    sl = bvp.op.grid.unknown_slice
    rho = _on_grid(np.asarray(guess.rho), np.asarray(guess.zeta), bvp.zeta)[sl]
    if isinstance(guess, Fold):
        phi = _on_grid(np.asarray(guess.phi), np.asarray(guess.zeta), bvp.zeta)[sl]
    else:  # the slowest mode of a state near the fold approximates the null vector
        phi = np.cos(0.5 * math.pi * bvp.zeta[sl])
    return _fold_from(bvp, rho, phi, guess.h, "h", tol, max_iter)


# ------------------------------------------------------------------------------- continuation


@dataclass(frozen=True)
class Branch:
    """A branch of stationary states traced by pseudo-arclength continuation.

    The arrays run along the branch, one entry per accepted point.

    Attributes:
        param: the parameter that varies, ``"h"`` or ``"delta"``.
        scheme: the operator's name.
        n: the number of intervals.
        zeta: all nodes z/h in [-1, 0].
        delta: the control parameter at each point.
        h: the depth at each point.
        rho0: the surface value rho(z = 0).
        profiles: rho at all nodes, shape (points, n + 1).
        s: the arclength in the norm ``||(u, p)||^2 = int u^2 dzeta + p^2``.
        dparam_ds: the tangent's parameter component; a sign change is a fold.
        growth_rates: the k largest growth rates at each point, shape (points, k).
        folds: the folds found, located by the extended system.
        end: why the continuation stopped.
        h_meets_static: h where the branch reaches rho = 1 (the neutral curve h_c;
            delta > 1), extrapolated from rho0 = 1 - a, a -> 0; nan if not reached.
        notes: sign changes of dparam_ds that did not lead to a fold (degenerate cases).
    """

    param: str
    scheme: str
    n: int
    zeta: np.ndarray
    delta: np.ndarray
    h: np.ndarray
    rho0: np.ndarray
    profiles: np.ndarray
    s: np.ndarray
    dparam_ds: np.ndarray
    growth_rates: np.ndarray
    folds: tuple[Fold, ...]
    end: str
    h_meets_static: float = math.nan
    notes: tuple[str, ...] = ()

    @property
    def stable(self) -> np.ndarray:
        """mu_0 < 0 at each point."""
        return self.growth_rates[:, 0] < 0

    @property
    def n_unstable(self) -> np.ndarray:
        """The number of positive growth rates (among those computed) at each point."""
        return np.sum(self.growth_rates > 0, axis=1)


@dataclass(frozen=True)
class _Point:
    u: np.ndarray
    p: float
    t: np.ndarray  # unit tangent (u part, p part) in the weighted norm


def _continuation_error(what: str, p: float, param: str, ds: float) -> ConvergenceError:
    return ConvergenceError(f"continuation stalled at {param} = {p:.10g}: {what}; step "
                            f"{ds:.1e} below ds_min. A finer grid or a smaller ds_max may help")


class _Tracer:
    """Pseudo-arclength predictor-corrector for G(u, p) = 0, p = h or delta."""

    def __init__(self, bvp: ChuteBVP, h: float, param: str, tol: float, a_end: float | None):
        self.bvp, self.h, self.param, self.tol, self.a_end = bvp, h, param, tol, a_end
        self.w = bvp.weights

    def at(self, p: float) -> tuple[ChuteBVP, float]:
        return (self.bvp, p) if self.param == "h" else (self.bvp.with_delta(p), self.h)

    def G(self, u, p):
        b, h = self.at(p)
        return b.residual(u, h)

    def parts(self, u, p):
        b, h = self.at(p)
        return b.jacobian(u, h), b.d_dparam(u, h, self.param)

    def norm(self, tu: np.ndarray, tp: float) -> float:
        return math.sqrt(float(tu @ (self.w * tu)) + tp * tp)

    def tangent(self, u, p, t_prev: np.ndarray) -> np.ndarray:
        """Solve [G_u G_p; W t_prev] t = [0; 1] (orientation kept: t.W t_prev > 0)."""
        J, Gp = self.parts(u, p)
        M = bordered_matrix(J, Gp, self.w * t_prev[:-1], t_prev[-1])
        rhs = np.zeros(u.size + 1)
        rhs[-1] = 1.0
        t = splu(M).solve(rhs)
        return t / self.norm(t[:-1], t[-1])

    def acceptable(self, pt: _Point, x: np.ndarray, ds: float) -> bool:
        """The corrector stayed near the predictor (distance <= ds/4: no jump to another
        branch, e.g. onto rho = 1 near its branch point) and did not cross into the window
        rho0 > 1 - a_end/2 next to rho = 1 (so the branch stops before its branch point)."""
        near_static = self.a_end is not None and x[-2] > 1.0 - 0.5 * self.a_end
        on_static = np.max(np.abs(1.0 - x[:-1])) <= 1e-8
        return self.distance(pt, x, ds) <= 0.25 * ds and not (near_static or on_static)

    def distance(self, pt: _Point, x: np.ndarray, ds: float) -> float:
        """Distance of the corrected point x from the predictor pt + ds t."""
        dx = x - (np.concatenate([pt.u, [pt.p]]) + ds * pt.t)
        return self.norm(dx[:-1], dx[-1])

    def correct(self, pt: _Point, ds: float, max_iter: int = 8):
        """Newton on G = 0 and W t.(x - x_pred) = 0 from x_pred = x + ds t; None on failure."""
        x_pred = np.concatenate([pt.u, [pt.p]]) + ds * pt.t
        row = np.concatenate([self.w * pt.t[:-1], [pt.t[-1]]])

        def residual(x):
            return np.concatenate([self.G(x[:-1], x[-1]), [row @ (x - x_pred)]])

        def jacobian(x):
            J, Gp = self.parts(x[:-1], x[-1])
            return bordered_matrix(J, Gp, row[:-1], row[-1])

        try:
            sol = newton_solve(residual, jacobian, x_pred, self.tol, max_iter, "corrector")
        except ConvergenceError:
            return None
        return sol


def _fold_between(tr: _Tracer, a: _Point, b: _Point, tol: float) -> Fold:
    """The fold between two points whose tangents' p components differ in sign."""
    pt = a if abs(a.t[-1]) < abs(b.t[-1]) else b
    phi = pt.t[:-1] / max(np.max(np.abs(pt.t[:-1])), 1e-300)
    bvp, h = tr.at(pt.p)
    return _fold_from(bvp, pt.u, phi, h, tr.param, tol, 25)


def continue_branch(start: Stationary, op_factory: OpFactory = central_laplacian,
                    param: str = "h", direction: float = -1.0, ds: float = 0.2,
                    ds_min: float = 1e-8, ds_max: float = 0.5, max_steps: int = 400,
                    p_min: float | None = None, p_max: float | None = None,
                    p_stop: float | None = None, a_end: float | None = 1e-3,
                    stop_after_folds: int | None = None, k_rates: int = 3,
                    tol: float = 1e-11) -> Branch:
    """Pseudo-arclength continuation of stationary states from a start.

    Predictor along the unit tangent, corrector on the bordered system (nonsingular at
    folds); the step adapts to the curvature and is halved and retried when the corrector
    fails, lands farther than ds/4 from the predictor or turns the tangent by more than about
    18 degrees. Each fold (sign change of dp/ds) is located by the extended system.

    Args:
        start: the :class:`Stationary` state to start from.
        op_factory: builds the operator (the one ``start`` was computed with).
        param: the parameter p, ``"h"`` or ``"delta"``.
        direction: the sign of the first step in p.
        ds: the first step (arclength in the L2 norm of rho plus the parameter).
        ds_min: the smallest step before giving up.
        ds_max: the largest step.
        max_steps: stop after this many steps.
        p_min: stop when p falls below it (default: 1e-3 for h, 0.5 for delta).
        p_max: stop when p rises above it (default: inf).
        p_stop: stop when p reaches it (the last point then lies exactly there).
        a_end: stop when rho0 >= 1 - a_end (the branch reaches rho = 1: h_meets_static is
            extrapolated); None: never.
        stop_after_folds: stop after this many folds.
        k_rates: the number of growth rates kept per point.
        tol: the corrector's Newton tolerance.

    Returns:
        The :class:`Branch`.
    """
    if param not in ("h", "delta"):
        raise ValueError(f"param must be 'h' or 'delta', got {param!r}")
    bvp = ChuteBVP.on_grid(start.delta, start.n, op_factory)
    if bvp.op.name != start.scheme:
        raise ValueError(f"start was computed with {start.scheme}, op_factory gives "
                         f"{bvp.op.name}")
    p_min = (1e-3 if param == "h" else 0.5) if p_min is None else p_min
    p_max = math.inf if p_max is None else p_max
    tr = _Tracer(bvp, start.h, param, tol, a_end)
    u0 = start.rho[bvp.op.grid.unknown_slice]
    p0 = start.h if param == "h" else start.delta
    t0 = np.zeros(u0.size + 1)
    t0[-1] = math.copysign(1.0, direction)
    pts = [_Point(u0, p0, tr.tangent(u0, p0, t0))]
    folds: list[Fold] = []
    notes: list[str] = []
    end = f"max_steps = {max_steps} reached"
    s = [0.0]
    for _ in range(max_steps):
        pt = pts[-1]
        new, ds_used, factor = _step(tr, pt, ds, ds_min)
        if p_stop is not None and (new.p - p_stop) * (pt.p - p_stop) <= 0:
            pts.append(_land(tr, pt, new, p_stop))
            s.append(s[-1] + ds_used * (p_stop - pt.p) / (new.p - pt.p))
            end = f"reached {param} = {p_stop:g}"
            break
        pts.append(new)
        s.append(s[-1] + ds_used)
        if np.sign(new.t[-1]) != np.sign(pt.t[-1]):
            try:
                folds.append(_fold_between(tr, pt, new, 1e-12))
            except (NoFoldError, ConvergenceError) as err:
                # e.g. delta ~ 2: the fold merges with the branch point on rho = 1
                notes.append(f"d{param}/ds changes sign near {param} = {new.p:.10g}, rho0 = "
                             f"{new.u[-1]:.10g}, but no fold was located: {err}")
        ds = min(ds_used * factor, ds_max)
        if a_end is not None and new.u[-1] >= 1.0 - a_end:
            end = f"reached rho = 1 (rho0 >= 1 - {a_end:g})"
            break
        if not p_min <= new.p <= p_max:
            end = f"{param} left [{p_min:g}, {p_max:g}]"
            break
        if stop_after_folds is not None and len(folds) >= stop_after_folds:
            end = f"{len(folds)} fold(s) passed"
            break
    return _branch(tr, pts, s, folds, end, k_rates, a_end, notes)


def _step(tr: _Tracer, pt: _Point, ds: float, ds_min: float) -> tuple[_Point, float, float]:
    """One accepted predictor-corrector step (halving ds until accepted), the step used and
    the factor for the next one: the predictor's distance from the branch is ~ kappa ds^2 / 2
    (kappa the curvature), so ds * 0.05 ds / distance turns the tangent by ~0.1 rad per step;
    clipped to [0.5, 2], and <= 0.5 after a slow corrector (> 5 iterations)."""
    while True:
        sol = tr.correct(pt, ds)
        if sol is not None and tr.acceptable(pt, sol.x, ds):
            u1, p1 = sol.x[:-1], float(sol.x[-1])
            t1 = tr.tangent(u1, p1, pt.t)
            if float(pt.t[:-1] @ (tr.w * t1[:-1]) + pt.t[-1] * t1[-1]) > _COS_TURN:
                dist = tr.distance(pt, sol.x, ds)
                factor = float(np.clip(0.05 * ds / max(dist, 1e-300), 0.5, 2.0))
                return _Point(u1, p1, t1), ds, min(factor, 0.5) if sol.iterations > 5 else factor
        ds *= 0.5
        if ds < ds_min:
            raise _continuation_error("corrector failed or tangent turned", pt.p, tr.param, ds)


def _land(tr: _Tracer, a: _Point, b: _Point, p: float) -> _Point:
    """The branch point at parameter p between a and b: Newton at fixed p from the linear
    interpolant (a and b are one accepted step apart, so the start is O(ds^2) close)."""
    theta = (p - a.p) / (b.p - a.p)
    u = newton_solve(lambda v: tr.G(v, p), lambda v: tr.parts(v, p)[0],
                (1 - theta) * a.u + theta * b.u, tr.tol, 20, f"landing at {tr.param} = {p}").x
    return _Point(u, p, tr.tangent(u, p, a.t))


def _branch(tr: _Tracer, pts: list[_Point], s: list[float], folds: list[Fold], end: str,
            k: int, a_end: float | None, notes: list[str]) -> Branch:
    bvp = tr.bvp
    deltas, hs, rates, profiles = [], [], [], []
    for pt in pts:
        b, h = tr.at(pt.p)
        deltas.append(b.delta)
        hs.append(h)
        rates.append(b.growth_rates(pt.u, h, k))
        profiles.append(b.full(pt.u))
    profiles_a = np.array(profiles)
    h_static = math.nan
    if end.startswith("reached rho = 1") and tr.param == "h" and a_end is not None:
        h_static = _h_meets_static(tr, pts[-1], a_end)
    return Branch(tr.param, bvp.op.name, bvp.op.grid.n, bvp.zeta, np.array(deltas),
                  np.array(hs), profiles_a[:, -1], profiles_a, np.array(s),
                  np.array([pt.t[-1] for pt in pts]), np.array(rates), tuple(folds), end,
                  h_static, tuple(notes))


def _h_meets_static(tr: _Tracer, last: _Point, a_end: float) -> float:
    """h where the branch reaches rho = 1: solve with rho0 = 1 - a fixed (:func:`_at_rho0`)
    for a = a_end, a_end/2, a_end/4 and extrapolate h(a) = h_c + h_1 a + h_2 a^2 to a = 0
    (error O(a_end^3); the bordered matrix has condition ~ 1/a, since G_h = O(a))."""
    x = np.concatenate([last.u, [last.p]])
    a_vals, h_vals = [], []
    for a in (a_end, a_end / 2, a_end / 4):
        x = _at_rho0(tr.bvp, 1.0 - a, x, 1e-12, 30, f"branch end at rho0 = 1 - {a:g}").x
        a_vals.append(a)
        h_vals.append(x[-1])
    return float(np.polyval(np.polyfit(a_vals, h_vals, 2), 0.0))


def default_h_start(delta: float) -> float:
    """A depth well inside the flowing region, to start the flowing branch at.

    Twice the paper's asymptotic scale of h_s, ``sqrt(2) |log(delta - 1/2)|`` (Eq. 8 as
    delta -> 1/2), plus a margin of 3.

    Args:
        delta: the control parameter of Eq. 4 (> 1/2).

    Returns:
        The depth.
    """
    return 2.0 * (math.sqrt(2.0) * max(0.0, -math.log(delta - 0.5)) + 3.0)


def trace_flowing_branch(delta: float, n: int = 80, op_factory: OpFactory = central_laplacian,
                         h_start: float | None = None, h_max: float | None = None,
                         a_end: float = 1e-3, **kw) -> Branch:
    """The discrete flowing branch, traced by continuation.

    Newton from :func:`flowing_guess` at a large depth, then continuation down in h to the
    fold h_s and beyond it along the unstable threshold branch: for delta > 1 until it reaches
    rho = 1 (at h_c, reported as h_meets_static), for delta < 1 back up to ``h_max``. For
    delta >= 2 there is no fold: the flowing branch itself ends on rho = 1 at h_c
    (supercritical). Theory's exact branch is ``theory.flow_scalings.flowing_branch``.

    Args:
        delta: the control parameter of Eq. 4 (> 1/2).
        n: the number of intervals.
        op_factory: builds the operator from the grid.
        h_start: the starting depth (default :func:`default_h_start`).
        h_max: where the branch stops on the way back up (default h_start).
        a_end: see :func:`continue_branch`.
        **kw: further keywords of :func:`continue_branch`.

    Returns:
        The :class:`Branch`.
    """
    if not delta > 0.5:
        raise ValueError(f"no flowing state exists for delta <= 1/2 (h_s -> inf as delta -> "
                         f"1/2, Eq. 8); got delta = {delta}")
    h_start = default_h_start(delta) if h_start is None else _check_finite_positive(
        "h_start", h_start)
    start = solve_flowing_layer(delta, h_start, n, op_factory)
    kw.setdefault("p_max", h_start if h_max is None else h_max)
    return continue_branch(start, op_factory, "h", -1.0, a_end=a_end, **kw)


def solve_flowing_layer(delta: float, h: float, n: int, op_factory: OpFactory = central_laplacian
                        ) -> Stationary:
    """The discrete flowing layer at depth h (> h_s), by Newton from :func:`flowing_guess`.

    For delta < 0.8 the state's front sits far above the bed and Newton from the guess
    stalls, so the state is reached by continuation in delta at fixed h from delta = 0.8 (h_s
    decreases with delta, so the state exists all along if h > h_s(delta); otherwise that
    continuation folds first and says so). Theory's exact state is
    ``theory.flow_scalings.flowing_state``.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        n: the number of intervals.
        op_factory: builds the operator from the grid.

    Returns:
        The :class:`Stationary` state.

    Raises:
        numerics.rho.newton.ConvergenceError: when no flowing state is found.
    """
    if delta >= _DELTA_HOMOTOPY:
        start = solve_stationary(delta, h, n, op_factory)
    else:
        ref = solve_stationary(_DELTA_HOMOTOPY, h, n, op_factory)
        br = continue_branch(ref, op_factory, "delta", -1.0, p_stop=delta, a_end=None,
                             stop_after_folds=1, k_rates=1)
        if not br.end.startswith("reached delta"):
            raise ConvergenceError(f"no flowing state at h = {h}, delta = {delta}: continuation "
                                   f"in delta from {_DELTA_HOMOTOPY} stopped ({br.end}); "
                                   f"a larger depth is needed")
        start = solve_stationary(delta, h, n, op_factory, br.profiles[-1])
    if np.max(np.abs(1.0 - start.rho)) < 1e-6:
        raise ConvergenceError(f"Newton from the flowing guess at h = {h} converged to the static "
                               f"state rho = 1: no flowing state found, choose a larger depth")
    return start


# ------------------------------------------------------------------------------- Richardson


@dataclass(frozen=True)
class ExtrapolatedFold:
    """h_s from discrete folds at n, 2n, 4n, ... combined by Richardson (Romberg) extrapolation.

    Attributes:
        delta: the control parameter of Eq. 4.
        h_s: the most extrapolated value (the last entry of the Romberg table).
        folds: the discrete folds used, coarsest first.
        order: the scheme's design order p.
        error_estimate: the change made by the last elimination, i.e. the error of the
            next-to-last column's finest entry: a conservative bound on that of h_s when the
            expansion holds.
    """

    delta: float
    h_s: float
    folds: tuple[Fold, ...]
    order: int
    error_estimate: float


def extrapolated_fold(delta: float, n: int, op_factory: OpFactory = central_laplacian,
                      levels: int = 3, guess: Fold | None = None) -> ExtrapolatedFold:
    """Romberg extrapolation of the discrete fold on n, 2n, ..., ``2^(levels-1) n``.

    Assumes ``h(n) = h_s + C_p dzeta^p + C_(p+2) dzeta^(p+2) + ...``, p the operator's design
    order: valid for the central scheme (even powers). The compact scheme's one-sided closures
    add a ``dzeta^5`` term, so for it only levels = 2 is justified.

    Args:
        delta: the control parameter of Eq. 4.
        n: the coarsest number of intervals.
        op_factory: builds the operator from the grid.
        levels: the number of grids (at least 2).
        guess: a :class:`Fold` to start the coarsest solve from.

    Returns:
        The :class:`ExtrapolatedFold`.
    """
    if levels < 2:
        raise ValueError(f"levels must be >= 2, got {levels}")
    folds = [locate_fold(delta, n, op_factory, guess)]
    for j in range(1, levels):
        folds.append(locate_fold(delta, n * 2**j, op_factory, folds[-1]))
    p = ChuteBVP.on_grid(delta, n, op_factory).op.order
    col = [fo.h for fo in folds]
    q = p
    est = math.nan
    while len(col) > 1:
        r = 2.0**q
        if len(col) == 2:
            est = abs(col[1] - col[0]) / (r - 1.0)
        col = [(r * b - a) / (r - 1.0) for a, b in zip(col[:-1], col[1:], strict=True)]
        q += 2
    return ExtrapolatedFold(float(delta), float(col[0]), tuple(folds), p, est)
