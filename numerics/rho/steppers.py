"""Time steppers for semilinear problems u_t = D2 u + R(u), shared by every simulator.

Eq. 4 is the case D2 = a discrete Laplacian (:mod:`numerics.rho.stencils`) and R = f of
:mod:`numerics.rho.model` (:func:`rho_equation`, a :class:`SemilinearProblem`). The steppers
use only the operator's methods ``apply``, ``shifted_solve(c, r)`` (solves
``(I - c D2) u = r``), ``spectral_radius()`` and, for the implicit Jacobians, ``B`` with
``A = I`` or ``matrix()``.

Each :class:`Stepper` states its :class:`StabilityLimit` and refuses a step above it:

* :class:`RK4` -- classical explicit Runge-Kutta, order 4,
  ``dt (rho(D2) + max|f'|) <= 2.785``.
* :class:`SBDF2` -- IMEX BDF2 (implicit diffusion, reaction extrapolated), order 2, variable
  steps; the explicit reaction needs ``dt max|f'| <= 4/3``.
* :class:`BDF` -- scipy's variable-order BDF, error-controlled.
* :class:`CrankNicolson` -- trapezoidal rule solved by Newton, order 2, A-stable; Newton's
  matrix is invertible when ``dt max(f', 0) < 2``.

:func:`integrate` drives any of them to exact save times (an :class:`Integration`), calls
trackers (:mod:`numerics.rho.trackers`), refuses non-finite states with a RuntimeError and
flushes subnormal values to zero. The stability bounds are derived in the docs page "The
rho-equation simulator".
"""

from __future__ import annotations

import math
import sys
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property, partial
from typing import Any

import numpy as np
import scipy.sparse as sps
from scipy.integrate import solve_ivp
from scipy.sparse.linalg import splu

from . import model

__all__ = ["BDF", "CN_SOLVABILITY", "DENSE_MAX", "RK4", "RK4_REAL_AXIS", "SAFETY", "SBDF2",
           "SBDF2_REACTION", "STEPPERS", "CrankNicolson", "Integration", "SemilinearProblem",
           "StabilityLimit", "Stepper", "by_name", "integrate", "rho_equation"]

Array = np.ndarray
DENSE_MAX = 2000  # largest system for which a dense A^{-1} B Jacobian is formed
RK4_REAL_AXIS = 2.785  # 2.78529... rounded down: RK4's stability interval on the real axis
SBDF2_REACTION = 4.0 / 3.0  # dt max|f'| bound of SBDF2's explicit reaction (module docstring)
CN_SOLVABILITY = 2.0  # dt max(f', 0) < 2: the Newton matrix of Crank-Nicolson is invertible
SAFETY = 0.9  # fraction of the stability limit that dt=None takes


# --------------------------------------------------------------------------- the problem


@dataclass(frozen=True, eq=False)
class SemilinearProblem:
    """The semilinear problem u_t = D2 u + R(u).

    Eq. 4 is ``rho_equation(op, delta)``. The spectral radius of D2 and its matrix (for
    implicit Jacobians) are computed once per problem.

    Attributes:
        op: the operator D2 (``apply``, ``shifted_solve``, ``spectral_radius``, ...).
        reaction: R, applied pointwise.
        reaction_derivative: R', applied pointwise.
        name: a name for messages.
    """

    op: Any
    reaction: Callable[[Array], Array]
    reaction_derivative: Callable[[Array], Array]
    name: str = "semilinear"

    def rhs(self, u: Array) -> Array:
        """The right-hand side.

        Args:
            u: the state.

        Returns:
            D2 u + R(u).
        """
        return self.op.apply(u) + self.reaction(u)

    def max_abs_df(self, u: Array) -> float:
        """The reaction's contribution to the stiffness.

        Args:
            u: the state.

        Returns:
            The maximum of ``|R'(u)|`` over the grid.
        """
        return float(np.max(np.abs(self.reaction_derivative(u))))

    @cached_property
    def diffusion_radius(self) -> float:
        """The spectral radius of D2, the diffusion's part of explicit stability limits."""
        return float(self.op.spectral_radius())

    @cached_property
    def diffusion_matrix(self) -> sps.csr_matrix | Array:
        """D2 as a matrix acting on u.ravel(): sparse B when A = I, else dense A^{-1} B."""
        return _diffusion_matrix(self.op)


def rho_equation(op: Any, delta: float) -> SemilinearProblem:
    """Eq. 4, rho_t = D2 rho + rho (1 - rho)(rho - delta), with f and f' of the model.

    Args:
        op: the discrete Laplacian D2.
        delta: the control parameter delta of Eq. 4 (finite).

    Returns:
        The :class:`SemilinearProblem`.
    """
    if not math.isfinite(delta):
        raise ValueError(f"delta must be finite, got {delta!r}")
    return SemilinearProblem(op, partial(model.f, delta=delta), partial(model.df, delta=delta),
                             f"Eq. (4), delta = {delta:g}")


def _diffusion_matrix(op: Any) -> sps.csr_matrix | Array:
    A, B = getattr(op, "A", None), getattr(op, "B", None)
    if B is not None and sps.issparse(B) and (A is None or _is_identity(A)):
        return sps.csr_matrix(B)
    n = A.shape[0] if A is not None else None
    if n is not None and n > DENSE_MAX:
        raise ValueError(f"the implicit Jacobian needs a dense A^-1 B for this operator "
                         f"({n} unknowns > DENSE_MAX = {DENSE_MAX}): use SBDF2, whose "
                         f"implicit part uses the banded shifted_solve, or a smaller grid")
    if not hasattr(op, "matrix"):
        raise TypeError(f"{type(op).__name__} has neither a sparse B with A = I nor matrix()")
    return np.asarray(op.matrix(), dtype=float)


def _is_identity(A) -> bool:
    A = sps.csr_matrix(A)
    return A.shape[0] == A.shape[1] and (A - sps.identity(A.shape[0])).count_nonzero() == 0


def _plus_diag(L, d: Array):
    """L + diag d in L's format (sparse or dense): the Jacobian of D2 u + R(u)."""
    return sps.csc_matrix(L + sps.diags(d)) if sps.issparse(L) else L + np.diag(d)


def _shifted(L, d: Array, c: float):
    """I - c (L + diag d): Newton's matrix of an implicit step."""
    eye = sps.identity(L.shape[0], format="csc") if sps.issparse(L) else np.eye(L.shape[0])
    return eye - c * _plus_diag(L, d)


def _solve(M, r: Array) -> Array:
    return splu(M).solve(r) if sps.issparse(M) else np.linalg.solve(M, r)


# --------------------------------------------------------------------------- stability


@dataclass(frozen=True)
class StabilityLimit:
    """A stepper's stability limit ``dt_max = bound / (diffusion + reaction)``.

    Attributes:
        dt_max: the largest stable step (inf when unconditionally stable).
        bound: the scheme's bound on dt times the stiffness.
        diffusion: the spectral radius of D2 where the scheme treats diffusion explicitly, 0
            where it is implicit.
        reaction: the measure of R'(u) that the rule uses (``max|f'|`` or ``max f'^+``).
        rule: the rule in words.
    """

    dt_max: float
    bound: float
    diffusion: float
    reaction: float
    rule: str

    def refusal(self, dt: float, scheme: str) -> str:
        """The message that refuses a step above the limit.

        Args:
            dt: the refused step.
            scheme: the stepper's name.

        Returns:
            The message, with the limit, the rule and the valid range.
        """
        return (f"{scheme}: dt = {dt:.6g} exceeds the stability limit dt_max = "
                f"{self.dt_max:.6g} ({self.rule}; diffusion contributes {self.diffusion:.6g}, "
                f"reaction {self.reaction:.6g}); valid: 0 < dt <= {self.dt_max:.6g}")


def _limit(bound: float, diffusion: float, reaction: float, rule: str) -> StabilityLimit:
    stiff = diffusion + reaction
    return StabilityLimit(bound / stiff if stiff > 0 else math.inf, bound, diffusion,
                          reaction, rule)


# --------------------------------------------------------------------------- steppers


class Stepper(ABC):
    """One time step of u_t = D2 u + R(u), checked against the stability limit first.

    Subclasses set ``order``, ``name``, ``stability`` and ``_advance``.

    Attributes:
        order: the design order in time.
        name: the stepper's name.
        factorises: True when steps reuse factorisations cached per step size (``dt=None``
            then takes powers of two, so that few distinct factorisations are made).
    """

    order: int
    name: str
    factorises: bool = False

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forget history (multistep) and statistics."""
        self.stats: dict[str, float] = {}

    @abstractmethod
    def stability(self, problem: SemilinearProblem, u: Array) -> StabilityLimit:
        """The stability limit at a state.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The :class:`StabilityLimit`.
        """

    def stable_dt(self, problem: SemilinearProblem, u: Array) -> float:
        """The largest stable step at a state.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            dt_max (inf when unconditionally stable).
        """
        return self.stability(problem, u).dt_max

    def default_dt(self, problem: SemilinearProblem, u: Array) -> float:
        """The step that ``dt=None`` takes: SAFETY times the limit.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The step, rounded down to a power of two if ``factorises``.
        """
        dt = SAFETY * self.stable_dt(problem, u)
        if self.factorises and math.isfinite(dt):
            dt = 2.0 ** math.floor(math.log2(dt))
        return dt

    def check_dt(self, problem: SemilinearProblem, u: Array, dt: float) -> None:
        """Check a step against the stability limit.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.
            dt: the step.

        Raises:
            ValueError: when dt is not positive and finite or above the limit.
        """
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"{self.name}: dt must be positive and finite, got {dt!r}")
        lim = self.stability(problem, u)
        if dt > lim.dt_max:
            raise ValueError(lim.refusal(dt, self.name))

    def step(self, problem: SemilinearProblem, u: Array, t: float, dt: float,
             check: bool = True) -> Array:
        """Advance the state by one step.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state at t.
            t: the time.
            dt: the step.
            check: False skips the stability check (only to demonstrate what the limit
                prevents).

        Returns:
            u(t + dt).
        """
        if check:
            self.check_dt(problem, u, dt)
        return self._advance(problem, u, t, dt)

    @abstractmethod
    def _advance(self, problem: SemilinearProblem, u: Array, t: float, dt: float) -> Array: ...

    def _count(self, key: str, n: float = 1) -> None:
        self.stats[key] = self.stats.get(key, 0) + n


class RK4(Stepper):
    """Classical fourth-order Runge-Kutta (design order 4); explicit in D2 and R."""

    order = 4
    name = "RK4"

    def stability(self, problem, u):
        """RK4's real-axis limit ``dt (rho(D2) + max|f'|) <= 2.785``.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The :class:`StabilityLimit`.
        """
        return _limit(RK4_REAL_AXIS, problem.diffusion_radius, problem.max_abs_df(u),
                      f"dt * (rho(D2) + max|f'|) <= {RK4_REAL_AXIS}, RK4's real-axis limit")

    def _advance(self, problem, u, t, dt):
        k1 = problem.rhs(u)
        k2 = problem.rhs(u + 0.5 * dt * k1)
        k3 = problem.rhs(u + 0.5 * dt * k2)
        k4 = problem.rhs(u + dt * k3)
        self._count("rhs", 4)
        return u + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@dataclass
class _History:
    """What SBDF2 keeps from the last step: the state it returned and the one before."""

    problem: SemilinearProblem
    t: float  # time of u
    u: Array  # the state the last step returned (identity marks continuation)
    dt: float  # the last step
    u_prev: Array
    N_prev: Array  # R(u_prev)


def _imex_euler(problem: SemilinearProblem, u: Array, dt: float, N: Array | None = None):
    """(I - dt D2) u_new = u + dt R(u): first order, the start of SBDF2."""
    N = problem.reaction(u) if N is None else N
    return problem.op.shifted_solve(dt, u + dt * N)


class SBDF2(Stepper):
    """IMEX BDF2 with implicit diffusion and extrapolated reaction, design order 2.

    Variable-step form with ``w = dt_n / dt_{n-1}`` (Wang & Ruuth 2008)::

        (1+2w)/(1+w) u^{n+1} - dt D2 u^{n+1}
            = (1+w) u^n - w^2/(1+w) u^{n-1} + dt ((1+w) R(u^n) - w R(u^{n-1})).

    A step continues the history when it is given the array the last step returned at the
    time it reached; otherwise (or when w > OMEGA_MAX) it restarts with ``start``.

    Args:
        start: the starting step, ``"richardson"`` (Richardson-extrapolated IMEX Euler,
            local error O(dt^3)) or ``"euler"`` (plain IMEX Euler, O(dt^2)).
    """

    order = 2
    name = "SBDF2"
    factorises = True
    OMEGA_MAX = 2.0

    def __init__(self, start: str = "richardson") -> None:
        if start not in ("richardson", "euler"):
            raise ValueError(f"start must be 'richardson' or 'euler', got {start!r}")
        self.start = start
        super().__init__()

    def reset(self) -> None:
        """Forget the multistep history and the statistics."""
        super().reset()
        self._history: _History | None = None

    def stability(self, problem, u):
        """The explicit reaction's limit ``dt max|f'| <= 4/3`` (diffusion is implicit).

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The :class:`StabilityLimit`.
        """
        return _limit(SBDF2_REACTION, 0.0, problem.max_abs_df(u),
                      "dt * max|f'| <= 4/3 (explicit reaction; diffusion implicit, "
                      "unconditionally stable)")

    def _continues(self, problem, u, t, dt) -> bool:
        h = self._history
        return (h is not None and h.problem is problem and h.u is u
                and abs(h.t - t) <= 1e-9 * max(dt, h.dt) and dt / h.dt <= self.OMEGA_MAX)

    def _advance(self, problem, u, t, dt):
        N = problem.reaction(u)
        if self._continues(problem, u, t, dt):
            h = self._history
            w = dt / h.dt
            a = (1.0 + 2.0 * w) / (1.0 + w)
            r = (1.0 + w) * u - (w * w / (1.0 + w)) * h.u_prev \
                + dt * ((1.0 + w) * N - w * h.N_prev)
            u_new = problem.op.shifted_solve(dt / a, r / a)
            self._count("solves")
        else:
            u_new = self._start_step(problem, u, dt, N)
        self._history = _History(problem, t + dt, u_new, dt, u, N)
        return u_new

    def _start_step(self, problem, u, dt, N):
        self._count("starts")
        full = _imex_euler(problem, u, dt, N)
        if self.start == "euler":
            return full
        half = _imex_euler(problem, _imex_euler(problem, u, 0.5 * dt, N), 0.5 * dt)
        return 2.0 * half - full  # Richardson: the O(dt^2) local errors cancel


class BDF(Stepper):
    """scipy's variable-order (1-5) BDF with the Jacobian D2 + diag f'(u).

    Each step is one ``solve_ivp`` call from t to t + dt (it lands there exactly), so dt is
    a macro step (e.g. the interval between save times); the internal steps are chosen by
    the error control. The Jacobian is sparse when A = I and dense ``A^{-1} B`` otherwise
    (at most ``DENSE_MAX`` unknowns).

    Args:
        rtol: the relative tolerance of the error control.
        atol: the absolute tolerance of the error control.
    """

    order = 5
    name = "BDF"

    def __init__(self, rtol: float = 1e-8, atol: float = 1e-10) -> None:
        if not (rtol > 0 and atol > 0):
            raise ValueError(f"rtol and atol must be positive, got {rtol!r}, {atol!r}")
        self.rtol, self.atol = rtol, atol
        super().__init__()

    def stability(self, problem, u):
        """No limit: the step is error-controlled.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The :class:`StabilityLimit`, with dt_max = inf.
        """
        return StabilityLimit(math.inf, math.inf, 0.0, 0.0, "none (error-controlled, stiff)")

    def _advance(self, problem, u, t, dt):
        shape, L = u.shape, problem.diffusion_matrix
        if L.shape[0] != u.size:
            raise ValueError(f"BDF: the Jacobian has {L.shape[0]} unknowns, u has {u.size}")

        def fun(_t, y):
            return problem.rhs(y.reshape(shape)).ravel()

        def jac(_t, y):
            return _plus_diag(L, problem.reaction_derivative(y))

        sol = solve_ivp(fun, (t, t + dt), u.ravel(), method="BDF", rtol=self.rtol,
                        atol=self.atol, jac=jac)
        if not sol.success:
            raise RuntimeError(f"BDF: solve_ivp failed on [{t:.6g}, {t + dt:.6g}] "
                               f"(rtol {self.rtol:g}, atol {self.atol:g}): {sol.message}")
        for key, n in (("rhs", sol.nfev), ("jac", sol.njev), ("lu", sol.nlu),
                       ("internal_steps", sol.t.size - 1)):
            self._count(key, n)
        return sol.y[:, -1].reshape(shape)


class CrankNicolson(Stepper):
    """The trapezoidal rule solved by Newton, design order 2, A-stable.

    ``u^{n+1} - dt/2 F(u^{n+1}) = u^n + dt/2 F(u^n)``, F = D2 u + R(u), with Newton's matrix
    ``I - dt/2 (D2 + diag f')``.

    Args:
        newton_tol: Newton's relative step tolerance.
        max_iter: the largest number of Newton iterations per step.
    """

    order = 2
    name = "Crank-Nicolson"
    factorises = True

    def __init__(self, newton_tol: float = 1e-12, max_iter: int = 20) -> None:
        self.newton_tol, self.max_iter = newton_tol, max_iter
        super().__init__()

    def stability(self, problem, u):
        """The solvability limit ``dt max(f', 0) < 2`` of Newton's matrix.

        Args:
            problem: the :class:`SemilinearProblem`.
            u: the state.

        Returns:
            The :class:`StabilityLimit`.
        """
        growth = float(np.max(np.maximum(problem.reaction_derivative(u), 0.0)))
        return _limit(CN_SOLVABILITY, 0.0, growth,
                      "dt * max(f', 0) < 2 so that Newton's matrix I - dt/2 (D2 + diag f') "
                      "is invertible (A-stable otherwise)")

    def _advance(self, problem, u, t, dt):
        shape, L = u.shape, problem.diffusion_matrix
        r = u + 0.5 * dt * problem.rhs(u)
        v = u.copy()
        for _ in range(self.max_iter):
            F = (v - 0.5 * dt * problem.rhs(v) - r).ravel()
            J = _shifted(L, problem.reaction_derivative(v).ravel(), 0.5 * dt)
            dv = _solve(J, F).reshape(shape)
            v = v - dv
            self._count("newton")
            if np.max(np.abs(dv)) <= self.newton_tol * (1.0 + np.max(np.abs(v))):
                return v
        raise RuntimeError(f"Crank-Nicolson: Newton did not converge in {self.max_iter} "
                           f"iterations at t = {t:.6g}, dt = {dt:.6g} (last |du| = "
                           f"{np.max(np.abs(dv)):.3g}); take a smaller dt")


# --------------------------------------------------------------------------- the driver


@dataclass(frozen=True)
class Integration:
    """The result of :func:`integrate`.

    Attributes:
        t: the save times (exactly the requested ones).
        u: the snapshots, ``u[k]`` at ``t[k]``.
        tracks: tracker outputs by name (:class:`numerics.rho.trackers.Track`).
        n_steps: the number of steps taken.
        dt_min: the smallest step.
        dt_max: the largest step.
        wall_s: the wall-clock seconds.
        stepper: the stepper's name.
        stats: the stepper's counters (rhs, solves, ...) and ``n_flushed``.
    """

    t: Array
    u: Array
    tracks: Mapping[str, Any]
    n_steps: int
    dt_min: float
    dt_max: float
    wall_s: float
    stepper: str
    stats: Mapping[str, float] = field(default_factory=dict)

    def at(self, t: float) -> Array:
        """The snapshot saved at a time.

        Args:
            t: a save time (exactly).

        Returns:
            The snapshot.

        Raises:
            KeyError: when nothing was saved at t.
        """
        k = np.flatnonzero(self.t == t)
        if k.size == 0:
            raise KeyError(f"no snapshot at t = {t!r}; saved at {self.t.tolist()}")
        return self.u[k[0]]


def integrate(problem: SemilinearProblem, u0: Array, t_span: Sequence[float],
              stepper: Stepper, dt: float | None = None,
              save_at: Iterable[float] | None = None, trackers: Sequence[Any] = (),
              progress: bool = False) -> Integration:
    """Integrate u_t = D2 u + R(u) from u0 over t_span = (t0, t1).

    Args:
        problem: the :class:`SemilinearProblem`.
        u0: the initial state.
        t_span: (t0, t1), finite with t0 < t1.
        stepper: the :class:`Stepper`.
        dt: the largest step; each interval between save times is cut into equal steps of at
            most dt so that the last one lands exactly on the save time. None: the stepper's
            ``default_dt``, re-evaluated every step (where it is inf -- BDF, or an implicit
            scheme with R' = 0 -- one macro step per interval).
        save_at: increasing times in [t0, t1] to store (default: t1).
        trackers: objects with ``name``, ``every``, ``start()``, ``record(t, u)`` and
            ``result()``, recorded at t0 and every ``every`` steps.
        progress: report the progress on stderr.

    Returns:
        The :class:`Integration`.

    Raises:
        RuntimeError: on a non-finite state (naming the time, index and stability limit).
    """
    t0, t1 = _check_span(t_span)
    times = _check_save_at(save_at, t0, t1)
    u = _check_initial(problem, u0)
    if dt is not None:
        stepper.check_dt(problem, u, float(dt))
    names = [tr.name for tr in trackers]
    if len(set(names)) != len(names):
        raise ValueError(f"tracker names must be distinct (they key the output), got {names}")
    stepper.reset()
    for tr in trackers:
        tr.start()
        tr.record(t0, u)
    run = _Run(problem, stepper, dt, trackers, progress, t0, t1)
    snaps = [u.copy()] if times[0] == t0 else []
    start = time.perf_counter()
    for target in _targets(times, t0, t1):
        u = run.segment(u, target)
        if target in times:
            snaps.append(u.copy())
    stats = dict(stepper.stats, n_flushed=run.n_flushed)
    return Integration(times, np.array(snaps), {tr.name: tr.result() for tr in trackers},
                       run.n, run.dt_min, run.dt_max, time.perf_counter() - start,
                       stepper.name, stats)


@dataclass
class _Run:
    """Mutable state of one :func:`integrate` call: stepping, checks, trackers."""

    problem: SemilinearProblem
    stepper: Stepper
    dt: float | None
    trackers: Sequence[Any]
    progress: bool
    t0: float
    t1: float
    t: float = math.nan
    n: int = 0
    n_flushed: int = 0
    dt_min: float = math.inf
    dt_max: float = 0.0
    _next_report: float = 0.1

    def __post_init__(self) -> None:
        self.t = self.t0

    def segment(self, u: Array, target: float) -> Array:
        """Step from self.t to target, the last step landing on it exactly (dt=None:
        re-planned after every step, as the limit moves with u)."""
        while self.t < target:
            h, m = self._plan(u, target)
            start = self.t
            for k in range(1, (m if self.dt is not None else 1) + 1):
                u = self._one_step(u, h, target if k == m else start + k * h)
        return u

    def _plan(self, u: Array, target: float) -> tuple[float, int]:
        """Equal steps of at most dt covering [t, target]; exactly dt when it divides."""
        remaining = target - self.t
        dt = self.dt if self.dt is not None else self.stepper.default_dt(self.problem, u)
        if not math.isfinite(dt):
            return remaining, 1
        m = max(1, math.ceil(remaining / dt * (1.0 - 1e-12)))
        h = dt if abs(m * dt - remaining) <= 1e-12 * remaining else remaining / m
        return h, m

    def _one_step(self, u: Array, h: float, t_new: float) -> Array:
        if not t_new > self.t:
            raise RuntimeError(f"{self.stepper.name}: dt = {h:.3g} no longer advances "
                               f"t = {self.t:.17g} in floating point; the limit collapsed")
        u_new = self.stepper.step(self.problem, u, self.t, h)
        _check_finite(u_new, u, t_new, h, self.problem, self.stepper)
        self.n_flushed += _flush_subnormals(u_new)
        self.t, self.n = t_new, self.n + 1
        self.dt_min, self.dt_max = min(self.dt_min, h), max(self.dt_max, h)
        last = t_new >= self.t1
        for tr in self.trackers:
            if self.n % tr.every == 0 or last:
                tr.record(t_new, u_new)
        self._report()
        return u_new

    def _report(self) -> None:
        frac = (self.t - self.t0) / (self.t1 - self.t0)
        if self.progress and frac >= self._next_report:
            print(f"integrate [{self.stepper.name}]: t = {self.t:.6g} ({100 * frac:.0f}%), "
                  f"{self.n} steps", file=sys.stderr)
            self._next_report = math.floor(frac * 10 + 1) / 10


def _check_span(t_span: Sequence[float]) -> tuple[float, float]:
    t0, t1 = (float(s) for s in t_span)
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ValueError(f"t_span must be finite with t0 < t1, got {tuple(t_span)!r}")
    return t0, t1


def _check_save_at(save_at, t0: float, t1: float) -> Array:
    times = np.array([t1] if save_at is None else list(save_at), dtype=float)
    if times.size == 0 or np.any(np.diff(times) <= 0) or times[0] < t0 or times[-1] > t1:
        raise ValueError(f"save_at must be strictly increasing within [{t0}, {t1}], "
                         f"got {times.tolist()}")
    return times


def _targets(times: Array, t0: float, t1: float) -> list[float]:
    out = [float(s) for s in times if s > t0]
    return out if out and out[-1] == t1 else out + [t1]


def _check_initial(problem: SemilinearProblem, u0: Array) -> Array:
    u = np.array(u0, dtype=float)
    bad = np.flatnonzero(~np.isfinite(u.ravel()))
    if bad.size:
        raise ValueError(f"u0 is not finite at index {_where(u, bad[0], problem)}")
    problem.op.apply(u)  # the operator refuses a wrong shape here, not mid-run
    return u


def _where(u: Array, flat_index: int, problem: SemilinearProblem) -> str:
    idx = np.unravel_index(flat_index, u.shape)
    idx = idx[0] if len(idx) == 1 else idx
    grid = getattr(problem.op, "grid", None)
    if u.ndim == 1 and grid is not None and hasattr(grid, "x") and len(grid.x) == u.size:
        return f"{idx} (x = {grid.x[idx]:.6g})"
    return f"{idx}"


def _check_finite(u_new: Array, u: Array, t: float, dt: float, problem: SemilinearProblem,
                  stepper: Stepper) -> None:
    """RuntimeError when the step produced inf/NaN: when, where, and against which limit.

    The non-finite values spread from their source within one step (by the stages or the
    implicit solve), so the message also names where the state before the step was
    largest and where R of it is not finite, if anywhere."""
    bad = np.flatnonzero(~np.isfinite(u_new.ravel()))
    if bad.size == 0:
        return
    lim = stepper.stability(problem, u)
    within = "within" if dt <= lim.dt_max else "ABOVE"
    peak = int(np.argmax(np.abs(u).ravel()))
    with np.errstate(all="ignore"):
        r_bad = np.flatnonzero(~np.isfinite(np.asarray(problem.reaction(u)).ravel()))
    source = (f"R(u) of that state is non-finite at index {_where(u, r_bad[0], problem)}"
              if r_bad.size else "R(u) of that state is finite")
    raise RuntimeError(
        f"{stepper.name} on {problem.name}: non-finite value at t = {t:.6g} (step dt = "
        f"{dt:.6g}), {bad.size} points, first at index {_where(u_new, bad[0], problem)}; "
        f"the state before was finite, max|u| = {np.max(np.abs(u)):.3g} at index "
        f"{_where(u, peak, problem)}, and {source}; dt was {within} the stability limit "
        f"{lim.dt_max:.6g} ({lim.rule}; diffusion {lim.diffusion:.6g}, reaction "
        f"{lim.reaction:.6g}). A step within the limit that still blows up means R or R' "
        f"is wrong or the solution itself blows up")


def _flush_subnormals(u: Array) -> int:
    """Set |u| < the smallest normal float to 0 in place (subnormal arithmetic is ~100x
    slower and such values are below any tolerance here); returns how many were set."""
    tiny = np.abs(u) < np.finfo(float).tiny
    tiny &= u != 0
    n = int(np.count_nonzero(tiny))
    if n:
        u[tiny] = 0.0
    return n


STEPPERS: dict[str, type[Stepper]] = {"rk4": RK4, "sbdf2": SBDF2, "bdf": BDF,
                                      "cn": CrankNicolson}


def by_name(name: str | Stepper, choices: Iterable[str] | None = None,
            why: str = "") -> Stepper:
    """A stepper instance from its name.

    Args:
        name: a key of ``STEPPERS`` or a :class:`Stepper` (returned as it is).
        choices: the allowed names (default: all).
        why: text appended to the refusal, saying why others are excluded.

    Returns:
        The :class:`Stepper`.
    """
    if isinstance(name, Stepper):
        return name
    allowed = sorted(choices) if choices is not None else sorted(STEPPERS)
    if name not in allowed:
        raise ValueError(f"stepper must be one of {allowed}{why}, got {name!r}")
    return STEPPERS[name]()
