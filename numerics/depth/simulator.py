"""The depth-resolved model: Eq. 4 in a layer of varying depth with mass conservation, in
1D downhill (x, z): the model that the A-h system (Eqs. 12-13) reduces.

rho obeys Eq. 4 in 0 < z < h(x, t), rho = 1 at the flat bed z = 0 and rho_z = 0 at the free
surface z = h; the flux of Eqs. 9-10 is J = alpha h^3 m with
``m = int_0^1 w_J (1 - rho) d sigma`` (:mod:`numerics.depth.layer`), so that Eq. 11's mode
gives J = alpha h^3 A exactly; and h_t = -J_x, delta = delta0 - beta h_x. The parameters are
an :class:`numerics.avalanche.params.AvalancheParams`, shared with the A-h model.

:class:`DepthSimulator` advances a :class:`DepthState` in terrain-following coordinates
sigma = z/h (central differences, order 2; the flux through faces as the A-h model's) by the
IMEX Runge-Kutta scheme IMEX-SSP2(2,2,2) (order 2; "imex-euler", order 1): implicit the sigma
part of the Laplacian and the static linearisation (delta - 1)(rho - 1), explicit the rest
and h. Its runs are :class:`DepthRun` records; a step that gives h <= 0 or a non-finite value
raises :class:`StepRejected`.

Step limits (:meth:`DepthSimulator.dt_limits`, a :class:`DtLimits`): x diffusion with the
mixed term, ``tau <= C_DIFF dx^2``; advection, ``tau <= C_ADV dx / max(3 alpha h^2 m)``
(and the advected frame's and the tilted surface's transport speeds); column dominance,
``gamma tau (delta - 1) <= C_DOM``. The equations, the modelling choices and the derivation
of the limits are in the docs page "The depth-resolved model".
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from numerics.avalanche.params import AvalancheParams
from numerics.support import progress_bar

from . import kernels as K
from .layer import DepthOptions, layer_weights, one_mode, projected_amplitude

Array = np.ndarray
SCHEMES = {"imex-ssp2": 2, "imex-euler": 1}  # name: design order
DEFAULT_SCHEME = "imex-ssp2"
GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
C_DIFF = 0.22  # tau <= C_DIFF dx^2 < dx^2/4: x diffusion with the mixed term (docstring)
C_ADV = 0.5    # tau <= C_ADV dx / max(3 alpha h^2 m): h_L <= 1.5 h_i keeps h > 0 (A-h model)
C_DOM = 0.5    # gamma tau max(delta - 1, 0) <= C_DOM: column matrices diagonally dominant
DT_FLOOR = 1e-5  # a stable step below this: the state has broken down (a run refuses it)


class StepRejected(RuntimeError):
    """A step produced h <= 0 or a non-finite value (or the stable step collapsed)."""


@dataclass
class DepthState:
    """A state of the depth-resolved model.

    Attributes:
        t: the time.
        rho: ``rho[i, j]``, i the x cell and j the sigma node.
        h: ``h[i]``, the depth.
    """

    t: float
    rho: Array
    h: Array

    def copy(self) -> DepthState:
        """A copy with its own arrays.

        Returns:
            The :class:`DepthState`.
        """
        return DepthState(self.t, self.rho.copy(), self.h.copy())


@dataclass(frozen=True)
class DtLimits:
    """The step limits at a state (see the module docstring).

    Attributes:
        diffusion: the x diffusion's (with the mixed term), ``C_DIFF dx^2``.
        advection: the advection's (the flux of Eq. 13, and the frame's and the surface's
            transport where they apply).
        dominance: the column systems' diagonal dominance, ``C_DOM / (gamma (delta - 1))``.
    """

    diffusion: float
    advection: float
    dominance: float

    @property
    def dt(self) -> float:
        """The step limit, the smallest of the three."""
        return min(self.diffusion, self.advection, self.dominance)


@dataclass
class DepthRun:
    """The frames of a run of :meth:`DepthSimulator.run`.

    Attributes:
        t: the frame times (n_t,).
        x: the cell centres (n_x,).
        A: the projected amplitude per frame (n_t, n_x).
        m: the flux moment per frame, J = alpha h^3 m.
        h: the depth per frame.
        mass: ``sum h dx`` per frame.
        rho: rho at the ``rho_times``, by time.
        params: the :class:`numerics.avalanche.params.AvalancheParams`.
        options: the :class:`numerics.depth.layer.DepthOptions`.
        scheme: the time scheme's name.
        stats: the step statistics (steps, dt_min, dt_max, wall_s, nodes, stopped).
    """

    t: Array
    x: Array
    A: Array
    m: Array
    h: Array
    mass: Array
    rho: dict[float, Array]
    params: AvalancheParams
    options: DepthOptions
    scheme: str
    stats: dict = field(default_factory=dict)

    @property
    def J(self) -> Array:
        """The flux J = alpha h^3 m per frame."""
        return self.params.alpha * self.h**3 * self.m


def initial_state(params: AvalancheParams, options: DepthOptions) -> DepthState:
    """The static layer h = h0, rho = 1, with the trigger as Eq. 11's mode.

    ``1 - rho = a0 exp(-(x - x0)^2/width^2) sin(pi sigma/2)``, the A-h trigger's A (uniform
    in y).

    Args:
        params: the :class:`numerics.avalanche.params.AvalancheParams` (its trigger, 0 <= a0
            <= 1).
        options: the :class:`numerics.depth.layer.DepthOptions`.

    Returns:
        The :class:`DepthState` at t = 0.
    """
    tr = params.trigger
    if tr.a0 > 1:
        raise ValueError(f"trigger a0 = {tr.a0} > 1 would make rho < 0 at the surface; valid: "
                         "0 <= a0 <= 1")
    x = params.x()
    A0 = tr.a0 * np.exp(-((x - tr.x0_frac * params.Lx) / tr.width) ** 2)
    return DepthState(0.0, one_mode(A0, options.nz), np.full(params.nx, float(params.h0)))


class DepthSimulator:
    """Advances the depth-resolved model (see the module docstring).

    Args:
        params: the :class:`numerics.avalanche.params.AvalancheParams` (alpha, beta, delta0,
            h0, Lx, nx, trigger, bc; slope_length at most 2 dx).
        options: the :class:`numerics.depth.layer.DepthOptions` (nz, frame, surface; default
            the primary choices).
        scheme: ``"imex-ssp2"`` (order 2) or ``"imex-euler"`` (order 1).
    """

    def __init__(self, params: AvalancheParams, options: DepthOptions | None = None,
                 scheme: str = DEFAULT_SCHEME) -> None:
        if scheme not in SCHEMES:
            raise ValueError(f"scheme = {scheme!r}; valid: one of {sorted(SCHEMES)}")
        if params.slope_length > 2 * params.dx:
            raise ValueError(f"slope_length = {params.slope_length:g}: the depth-resolved model "
                             "takes delta's local slope (central h_x) only; valid: slope_length "
                             f"<= 2 dx = {2 * params.dx:g} (the slope over a length is an option "
                             "of the A-h model)")
        self.params, self.options, self.scheme = params, options or DepthOptions(), scheme
        p, o = params, self.options
        nz = o.nz
        self.nx, self.nz, self.dx, self.ds = p.nx, nz, p.dx, 1.0 / nz
        self.periodic = p.bc == "periodic"
        self.normal = o.surface == "normal"
        self.frame = K.FRAME_CODES[o.frame]
        w = layer_weights(nz)
        self.wflux, self.wvel = np.array(w.flux), np.array(w.vel)
        ne = p.nx + 2 * K.G
        self._rhoe = np.empty((ne, nz + 2))
        self._he = np.empty(ne)
        self._m = np.empty(ne)
        self._F = np.zeros(ne)
        self._U = np.zeros((ne, nz + 1))
        self._Q = np.zeros((ne, nz + 1))
        self._c = np.empty((nz + 1, p.nx))  # the column solves' work arrays
        self._d = np.empty((nz + 1, p.nx))

    # ------------------------------------------------------------------ the two parts
    def _prepare(self, rho: Array, h: Array) -> None:
        """The extended fields, face fluxes (and the advected frame's velocities) at (rho, h):
        what the explicit part and the step limits read."""
        p = self.params
        K.extend(rho, h, self._rhoe, self._he, self.dx, self.ds, float(p.h0), self.periodic,
                 self.normal)
        K.face_fluxes(self._rhoe, self._he, self.wflux, p.alpha, True, self._m, self._F)
        if self.frame == K.FRAME_CODES["material"]:
            K.column_velocities(self._rhoe, self._he, p.alpha, self.wvel, self.ds, self._U,
                                self._Q)

    def _explicit(self, rho: Array, h: Array) -> tuple[Array, Array]:
        """(E_rho, E_h) at (rho, h)."""
        p = self.params
        self._prepare(rho, h)
        er, eh = np.empty_like(rho), np.empty_like(h)
        K.explicit_rhs(self._rhoe, self._he, self._F, self.dx, self.ds, p.beta, p.delta0,
                       self.frame, self._U, self._Q, er, eh)
        return er, eh

    def _slopes(self, h: Array) -> tuple[Array, Array]:
        hx, hxx = np.empty_like(h), np.empty_like(h)
        K.slopes(h, self.dx, float(self.params.h0), self.periodic, hx, hxx)
        return hx, hxx

    def _apply(self, rho: Array, h: Array) -> Array:
        out = np.empty_like(rho)
        K.implicit_apply(rho, h, *self._slopes(h), self.ds, self.params.beta,
                         self.params.delta0, out)
        return out

    def _solve(self, b: Array, h: Array, gdt: float) -> Array:
        out = np.empty_like(b)
        K.implicit_solve(b, h, *self._slopes(h), self.ds, self.params.beta,
                         self.params.delta0, gdt, out, self._c, self._d)
        return out

    def rhs(self, state: DepthState) -> tuple[Array, Array]:
        """The whole right-hand side at a state.

        Args:
            state: the :class:`DepthState`.

        Returns:
            (rho_t, h_t): lap rho + f (in the chosen frame) and -J_x.
        """
        er, eh = self._explicit(state.rho, state.h)
        return er + self._apply(state.rho, state.h), eh

    # ------------------------------------------------------------------ stepping
    def dt_limits(self, state: DepthState) -> DtLimits:
        """The step limits at a state.

        Args:
            state: the :class:`DepthState`.

        Returns:
            The :class:`DtLimits`.
        """
        self._prepare(state.rho, state.h)
        p = self.params
        c = K.advect_speed(self._he, self._m, p.alpha)
        adv = C_ADV * self.dx / c if c > 0 else math.inf
        if self.frame == K.FRAME_CODES["material"]:
            u, w = K.material_speeds(self._U, self._Q, self._he, self.dx, self.ds)
            adv = min(adv, C_ADV * self.dx / u if u > 0 else math.inf,
                      C_ADV * self.ds / w if w > 0 else math.inf)
        hx, _ = self._slopes(state.h)
        if self.normal:  # the surface node's transport + V rho_x, V = 2 h_x / (h dsigma)
            v = float(np.max(2 * np.abs(hx) / (state.h * self.ds)))
            adv = min(adv, C_ADV * self.dx / v if v > 0 else math.inf)
        dm1 = float(np.max(p.delta0 - p.beta * hx - 1.0))
        dom = C_DOM / (GAMMA * dm1) if dm1 > 0 else math.inf
        return DtLimits(C_DIFF * self.dx**2, adv, dom)

    def step(self, state: DepthState, dt: float) -> DepthState:
        """One step of the time scheme (not checked against the limits).

        Args:
            state: the :class:`DepthState`.
            dt: the step.

        Returns:
            The new :class:`DepthState`.

        Raises:
            StepRejected: when h <= 0 or a value is not finite.
        """
        rho, h = state.rho, state.h
        if self.scheme == "imex-euler":
            e1, f1 = self._explicit(rho, h)
            h1 = h + dt * f1
            self._check(h1, state.t, dt)
            r1 = self._solve(rho + dt * e1, h1, dt)
            return self._checked(DepthState(state.t + dt, r1, h1), dt)
        g = GAMMA
        r1 = self._solve(rho, h, g * dt)                      # stage 1: h1 = h
        t1 = self._apply(r1, h)
        e1, f1 = self._explicit(r1, h)
        h2 = h + dt * f1
        self._check(h2, state.t, dt)
        r2 = self._solve(rho + dt * e1 + (1 - 2 * g) * dt * t1, h2, g * dt)
        t2 = self._apply(r2, h2)
        e2, f2 = self._explicit(r2, h2)
        h_new = 0.5 * h + 0.5 * (h2 + dt * f2)
        rho_new = rho + 0.5 * dt * (e1 + e2 + t1 + t2)
        rho_new[:, 0] = 1.0
        return self._checked(DepthState(state.t + dt, rho_new, h_new), dt)

    def _check(self, h: Array, t: float, dt: float) -> None:
        if not np.all(np.isfinite(h)) or h.min() <= 0:
            i = int(np.argmin(np.where(np.isfinite(h), h, -np.inf)))
            raise StepRejected(f"step t = {t:.6g}, dt = {dt:.3g}: h = {h[i]:.4g} at x = "
                               f"{(i + 0.5) * self.dx:.4g} (h must stay > 0 and finite); the "
                               "step exceeded its stability limit -- take a smaller dt")

    def _checked(self, st: DepthState, dt: float) -> DepthState:
        self._check(st.h, st.t - dt, dt)
        if not np.all(np.isfinite(st.rho)):
            raise StepRejected(f"step to t = {st.t:.6g}, dt = {dt:.3g}: rho is not finite")
        return st

    def mass(self, state: DepthState) -> float:
        """The mass of a state.

        Args:
            state: the :class:`DepthState`.

        Returns:
            ``sum h dx``.
        """
        return float(np.sum(state.h) * self.dx)

    # ------------------------------------------------------------------ runs
    def run(self, state: DepthState, t_end: float, every: float,
            rho_times: Sequence[float] = (), dt: float | None = None,
            progress: bool | None = False, stop_on_failure: bool = False) -> DepthRun:
        """Run from a state to t_end, keeping frames at exact times.

        Args:
            state: the initial :class:`DepthState`.
            t_end: the end time (> state.t).
            every: the interval between frames.
            rho_times: times at which to keep rho as well (added to the frames).
            dt: a fixed step, checked against the limits at every step; None: the largest
                stable step (0.9 of the limit), chosen afresh each step.
            progress: show a progress bar.
            stop_on_failure: end the run at its last frame instead of raising when a step
                fails or the stable step falls below ``DT_FLOOR`` (where the surface steepens
                into a shock the terrain-following coordinates cannot follow);
                ``stats["stopped"]`` then says when and why.

        Returns:
            The :class:`DepthRun`.

        Raises:
            StepRejected: when a step fails, unless ``stop_on_failure``.
        """
        if not (math.isfinite(t_end) and t_end > state.t):
            raise ValueError(f"t_end = {t_end} must be finite and > t = {state.t}")
        if not (0 < every <= t_end - state.t):
            raise ValueError(f"every = {every} must lie in (0, t_end - t]")
        n = int(math.floor((t_end - state.t) / every + 1e-9))
        times = sorted({state.t + k * every for k in range(n + 1)} | {float(t_end)}
                       | {float(t) for t in rho_times})
        frames: dict[str, list] = {"t": [], "A": [], "m": [], "h": [], "mass": []}
        kept: dict[float, Array] = {}
        keep = {float(t) for t in rho_times}
        st, dts, t0 = state.copy(), [], time.perf_counter()
        stopped = None
        bar = progress_bar(state.t, t_end, desc="depth run", enabled=progress)
        try:
            for target in times:
                st = self._advance(st, target, dt, bar, dts)
                self._frame(st, frames)
                if any(abs(target - k) < 1e-9 for k in keep):
                    kept[target] = st.rho.copy()
        except StepRejected as e:
            if not stop_on_failure:
                raise
            stopped = {"t": float(frames["t"][-1]) if frames["t"] else state.t,
                       "reason": str(e)}
        finally:
            bar.close()
        stats = {"steps": len(dts), "dt_min": float(min(dts)) if dts else math.nan,
                 "dt_max": float(max(dts)) if dts else math.nan,
                 "wall_s": time.perf_counter() - t0, "nodes": self.nx * (self.nz + 1),
                 "stopped": stopped}
        return DepthRun(np.array(frames["t"]), self.params.x(), np.array(frames["A"]),
                        np.array(frames["m"]), np.array(frames["h"]),
                        np.array(frames["mass"]), kept, self.params, self.options,
                        self.scheme, stats)

    def _advance(self, st: DepthState, target: float, dt: float | None, bar,
                 dts: list[float]) -> DepthState:
        """Steps from st to exactly ``target``."""
        while st.t < target - 1e-12:
            lim = self.dt_limits(st).dt
            if dt is not None and dt > lim:
                raise ValueError(f"dt = {dt:g} exceeds the stability limit {lim:.4g} at "
                                 f"t = {st.t:.4g} (module docstring); valid: dt <= {lim:.4g}")
            if lim < DT_FLOOR:
                raise StepRejected(f"t = {st.t:.6g}: the stable step {lim:.3g} fell below "
                                   f"{DT_FLOOR:g} (max |h_x| = "
                                   f"{np.max(np.abs(np.diff(st.h))) / self.dx:.3g})")
            d = min(dt if dt is not None else 0.9 * lim, target - st.t)
            st = self.step(st, d)
            bar.update(d)
            dts.append(d)
        st.t = target if abs(st.t - target) < 1e-9 else st.t
        return st

    def _frame(self, st: DepthState, frames: dict[str, list]) -> None:
        frames["t"].append(st.t)
        frames["A"].append(projected_amplitude(st.rho, self.nz))
        frames["m"].append((1.0 - st.rho) @ self.wflux)
        frames["h"].append(st.h.copy())
        frames["mass"].append(self.mass(st))


def warm_up() -> None:
    """Load every kernel from numba's cache, compiling it first if missing (~3 s): a short
    run of each scheme, frame and surface on a small grid (kernels are specialized by type,
    not size)."""
    from .layer import FRAMES, SURFACES

    p = AvalancheParams.point_A(Lx=8.0, Ly=4.0, nx=8, ny=4, check_band=False)
    for scheme in SCHEMES:
        for frame in FRAMES:
            for surface in SURFACES:
                o = DepthOptions(nz=4, frame=frame, surface=surface)
                sim = DepthSimulator(p, o, scheme)
                sim.run(initial_state(p, o), 0.05, 0.05)


__all__ = ["DEFAULT_SCHEME", "SCHEMES", "DepthRun", "DepthSimulator", "DepthState", "DtLimits",
           "StepRejected", "initial_state", "warm_up"]
