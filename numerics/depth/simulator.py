"""The depth-resolved model: Eq. (4) in a layer of varying depth with mass conservation, in
1D downhill (x, z): the model that the A-h system (Eqs. 12-13) reduces.

    rho_t = rho_xx + rho_zz + rho (1 - rho)(rho - delta),   0 < z < h(x, t),       (Eq. 4)
    rho = 1 at the flat bed z = 0, rho_z = 0 at the free surface z = h (the chute's BCs),
    J(x) = (g sin(varphi)/eta) int_0^h (h - z)^2 (1 - rho) dz = alpha h^3 m,       (Eqs. 9-10)
    h_t = -J_x,  delta = delta0 - beta h_x,                                         (Eq. 13)

with m = int_0^1 w_J (1 - rho) d sigma (:mod:`numerics.depth.layer`, w_J from theory), so that
rho = 1 - A sin(pi sigma/2) (Eq. 11) gives J = alpha h^3 A exactly: (alpha, beta, delta0, h0)
mean the same as in the A-h model (the parameters are an
:class:`numerics.avalanche.params.AvalancheParams`; its x grid, trigger and x boundary are
used, y is not).

(The paper's z of a uniform layer runs from the bed z = -h to the surface z = 0; here the bed is
flat and the surface z = h(x, t) moves, so z is the height above the bed and h - z the paper's
depth below the surface.)

Terrain-following coordinates. (x, sigma), sigma = z/h; with a = h_x/h the Laplacian is
    lap rho = rho_xx - 2 a sigma rho_x,sigma + (1/h^2 + a^2 sigma^2) rho_sigma,sigma
              + sigma (2 a^2 - h_xx/h) rho_sigma
(tests/test_depth.py checks it on a manufactured solution against sympy's Laplacian in (x, z)).
The modelling choices (:class:`numerics.depth.layer.DepthOptions`): the frame in which rho
evolves -- "layer" (fixed sigma: rho_t|sigma = lap rho + f, the ansatz's reading, primary),
"bed" (fixed height above the bed: + sigma (h_t/h) rho_sigma), "material" (advected by the
flow: - u rho_x - omega rho_sigma, u of Eq. 9 and h omega = sigma J_x - d_x int_0^sigma h u,
continuity with the kinematic conditions omega = 0 at bed and surface; upwind differences,
second order in x, first in sigma); and the surface
condition -- "flat" (rho_z = 0, primary) or "normal" (rho_n = 0 on the tilted surface).

Space (order 2). x: cell centres dx (the A-h grid), sigma: nodes j/nz. Central differences;
the surface condition by a ghost node; h_x, h_xx central; the flux through faces as in the
A-h model, J = alpha h_L^3 (m_i + m_i+1)/2, h_L upwind MUSCL-minmod: the sum of h changes only
through the x boundary faces (to round-off if periodic). Depth integrals by Simpson's rule
(O(dsigma^4)). x boundaries as the A-h model: inflow of the static layer (rho = 1, h = h0)
upstream, zero gradient downstream; or periodic.

Time (order 2). The IMEX Runge-Kutta scheme IMEX-SSP2(2,2,2) of Pareschi & Russo (2005):
explicit part Heun's SSPRK2, implicit part L-stable SDIRK with gamma = 1 - 1/sqrt(2). Implicit:
the sigma part of the Laplacian, (1/h^2 + a^2 sigma^2) rho_sigma,sigma + sigma (2 a^2 -
h_xx/h) rho_sigma, and the linearisation of the reaction about the static state,
(delta - 1)(rho - 1) -- the static split of
numerics.rho.chute_slab, for the same reason: near threshold the mode's rate is the small
difference of those two O(1) terms, and with the sigma diffusion stiff (1/(h dsigma)^2) the
step is no longer bound by it. Explicit: everything else, and h. A tridiagonal solve per
column and stage (the h of the stage is known first, as h has no implicit part). "imex-euler"
(order 1) is the same with one stage. h is advanced by SSP stages (convex combinations of
Euler steps), so the step limit below keeps h > 0.

Step limits (:meth:`DepthSimulator.dt_limits`, taken from the state at each step): x
diffusion and the mixed term, tau <= C_DIFF dx^2. In Fourier terms the explicit part is
-(X + M), X = 4 sin^2(k dx/2)/dx^2 <= 4/dx^2 and the mixed term |M| <= 2 (|a| sigma / sqrt(c2))
sqrt(X c2 Y) < X + c2 Y (c2 Y the sigma diffusion, implicit; |a| sigma < sqrt(c2) always):
an Euler stage damped by the implicit part stays bounded while tau (X + |M|) < 2 + tau c2 Y,
which tau 2 X < 2, tau < dx^2/4, guarantees whatever the slope of the surface. Advection
tau <= C_ADV dx / max(3 alpha h^2 m) (as numerics.avalanche; in the advected frame also
C_ADV dx / max u and C_ADV dsigma / max |omega|; with the "normal" surface C_ADV dx / max
2|h_x|/(h dsigma), the transport its ghost node brings), and gamma tau (delta - 1) <= C_DOM (the
column systems stay diagonally dominant). A state with h <= 0 or non-finite values raises.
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
    """A step produced h <= 0 or a non-finite value."""


@dataclass
class DepthState:
    """t, rho[i, j] (x cell, sigma node) and h[i]."""

    t: float
    rho: Array
    h: Array

    def copy(self) -> DepthState:
        return DepthState(self.t, self.rho.copy(), self.h.copy())


@dataclass(frozen=True)
class DtLimits:
    diffusion: float
    advection: float
    dominance: float

    @property
    def dt(self) -> float:
        return min(self.diffusion, self.advection, self.dominance)


@dataclass
class DepthRun:
    """Frames of a run: t (n_t,), x (n_x,), A (projected amplitude), m (flux moment, J =
    alpha h^3 m), h; rho kept at ``rho_times``; mass (sum h dx) per frame; step statistics."""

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
        return self.params.alpha * self.h**3 * self.m


def initial_state(params: AvalancheParams, options: DepthOptions) -> DepthState:
    """The static layer h = h0, rho = 1, with the trigger as Eq. (11)'s mode: 1 - rho = a0
    exp(-(x - x0)^2/width^2) sin(pi sigma/2) (the A-h trigger's A, uniform in y)."""
    tr = params.trigger
    if tr.a0 > 1:
        raise ValueError(f"trigger a0 = {tr.a0} > 1 would make rho < 0 at the surface; valid: "
                         "0 <= a0 <= 1")
    x = params.x()
    A0 = tr.a0 * np.exp(-((x - tr.x0_frac * params.Lx) / tr.width) ** 2)
    return DepthState(0.0, one_mode(A0, options.nz), np.full(params.nx, float(params.h0)))


class DepthSimulator:
    """Advance the depth-resolved model (module docstring) for ``params`` (AvalancheParams:
    alpha, beta, delta0, h0, Lx, nx, trigger, bc) with ``options`` (nz, frame, surface)."""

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
        """The whole right-hand side (rho_t, h_t) at a state: lap rho + f and -J_x."""
        er, eh = self._explicit(state.rho, state.h)
        return er + self._apply(state.rho, state.h), eh

    # ------------------------------------------------------------------ stepping
    def dt_limits(self, state: DepthState) -> DtLimits:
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
        return float(np.sum(state.h) * self.dx)

    # ------------------------------------------------------------------ runs
    def run(self, state: DepthState, t_end: float, every: float,
            rho_times: Sequence[float] = (), dt: float | None = None,
            progress: bool | None = False, stop_on_failure: bool = False) -> DepthRun:
        """Frames every ``every`` from state.t to t_end (exact times); ``dt`` fixed (checked
        against the limits at every step) or None: the largest stable step (0.9 of the
        limit), chosen afresh each step. A step that fails (StepRejected), or a stable step
        below DT_FLOOR, raises -- or, with ``stop_on_failure``, ends the run at the last
        frame, stats["stopped"] saying when and why (where the surface of a 1D pile steepens
        into a shock the terrain-following coordinates cannot follow)."""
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
