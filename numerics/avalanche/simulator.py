"""The A-h avalanche simulator: Eqs. (12)-(13) of Aranson & Tsimring (2001) in 2D.

    A_t = lambda(h) A + lap A + b(delta) A^2 - (3/4) A^3,  lambda = delta - 1 - pi^2/(4 h^2),
    b = 8 (2 - delta) / (3 pi),                            (Eq. 12)
    h_t = -alpha d_x (h^3 A),                              (Eq. 13)
    delta = delta0 - beta h_x.

Local delta. The paper adopts delta = delta0 - beta h_x because a change of h changes the local
surface slope; delta is the slope parameter of Eq. (12), so it enters both lambda and the
quadratic coefficient b (both come from the same Galerkin projection, theory.amplitude).

Grid and boundaries. Cell-centred, arrays [j, i] = (y row, x column), x downhill. Periodic in
y. In x, ``bc="inflow-outflow"`` (default): a static layer h = h0, A = 0 enters upstream at x = 0
(ghost cells), free outflow (zero gradient) downstream at x = Lx. The upstream state is the
initial, undisturbed layer, so the boundary injects nothing the avalanche has not yet reached;
zero gradient lets the front leave without reflection. ``bc="periodic"`` makes x periodic:
then the total mass of h is conserved to round-off (tests/test_avalanche.py).

Space. A: 5-point Laplacian (2nd order). h: conservative finite volumes,
h_i += -dt/dx (J_{i+1/2} - J_{i-1/2}), J = alpha h_L^3 A_face, h_L the upwind (left, J >= 0)
MUSCL state with a minmod slope (2nd order where smooth, 1st at extrema of h), A_face the mean
of the two cells (the second-order schemes "if-ssprk2*"); first-order upwind h_L = h_i for
"if-euler" and "euler". Each face flux is computed bit-identically by both cells, so the sum
of h changes only through the x boundary faces.

Time (design orders shown in tests/test_avalanche.py):
  * "if-ssprk2-s3" (default), "if-ssprk2" (s = 2), "-s4", "-s5", order 2: integrating-factor
    (Lawson) form of the optimal s-stage SSPRK(s,2) (SSP coefficient s - 1): s - 1 Euler
    stages of tau = dt / (s - 1) and an average, the stiff linear term lambda(h) A integrated
    exactly per cell and stage,
        A^(m) = E_m (A^(m-1) + tau N(A^(m-1))),  E_m = e^{tau lam^(m-1)},
        h^(m) = h^(m-1) - tau D(h^(m-1), A^(m-1)),                     m = 1 .. s-1,
        A_new = e^{tau (lam^(s-1) - lam^(0))/2} (1/s P A^(0) + (s-1)/s (A^(s-1) + tau N(A^(s-1)))),
        h_new = 1/s h^(0) + (s-1)/s (h^(s-1) - tau D(h^(s-1), A^(s-1))),
    N(A) = lap A + b A^2 - c A^3, D the flux divergence, lam^(m) = lambda(h^(m), delta(h^(m)_x))
    and P = E_1 ... E_{s-1} the integrating factor the stages carried. Both terms of A_new
    thus carry e^{tau (lam^(0)/2 + lam^(1) + ... + lam^(s-2) + lam^(s-1)/2)}, the trapezoidal
    rule for the integral of lambda over the step (2nd order); for s = 2 this is the former
    IF-SSP-RK2, A2 = 1/2 e^{dt (lam0+lam1)/2} A0 + 1/2 e^{dt (lam1-lam0)/2} (A1 + dt N(A1)).
    Every exponent is a stage's tau lambda or the O(tau^2) correction, never dt lambda.
  * "if-euler", order 1: one Lawson-Euler stage of tau = dt, upwind fluxes.
  * "euler", order 1: plain forward Euler, the linear term explicit,
        A1 = A0 + dt (lam0 A0 + N(A0)),              h1 = h0 - dt D(h0, A0),
    with the upwind fluxes of "if-euler". The matched reference mode: the same equations are
    written for py-pde in numerics.avalanche.pypde_peer (tests/test_avalanche_pypde.py compares).

Step limits (``Simulator.dt_limits``): the Euler stage of length tau must satisfy
  * reaction-diffusion: tau <= C_rd / max(2/dx^2 + 2/dy^2 + max(0, c A^2 - b A)), C_rd = 0.8:
    every Euler stage A + tau N(A) is then a non-negative combination of A_i and its
    neighbours, so A >= 0 (times e^{...} > 0); later stages use A^(m), hence the margin
    C_rd < 1.
  * advection: tau <= C_adv dx / max(3 alpha h^2 A), C_adv = 0.5 (speed dJ/dh = 3 alpha h^2 A):
    minmod gives h_L <= 1.5 h_i, so the outflow of cell i is at most tau/dx alpha 3.375 h_i^3
    A <= 0.5625 h_i and the inflow is >= 0: each stage keeps h >= 0.4375 h_i > 0.
  and the step is dt = (SSP coefficient) tau: s - 1 for SSPRK(s,2), whose stages are such
  Euler stages and whose result is a convex combination of them (times positive factors), 1
  for the single-stage schemes. The limits are taken at the step's initial state; later
  stages are checked (below), which the margins make a formality. The linear term imposes no
  limit in the IF schemes (exact); as h -> 0 in the wake lambda -> -inf and e^{tau lam} -> 0
  without overflow. In "euler" the linear term is explicit and enters the rate:
  dt <= C_rd / max(2/dx^2 + 2/dy^2 + max(0, c A^2 - b A - lambda)), i.e. the coefficient
  1 + dt (lambda - 2/dx^2 - 2/dy^2 + b A - c A^2) of A_i stays >= 0 (this contains the
  explicit-decay bound |lambda| dt <= 1 of the linear term alone).

Checks. Each stage flags, per row, the first cell with non-finite A or h, A < 0 beyond
round-off (|A| < 1e-13 of the local scale is clamped to 0), h <= 0, or A > a_cap; step()
then raises StepRejected (a RuntimeError) naming the time, the cell (x, y) and the broken
limit. run() retries a rejected step with dt / 2 (at most MAX_RETRIES times, counted in
RunResult.n_rejected) and then raises RuntimeError; a step limit below dt_min also raises,
naming the binding limit and its place. No NaN field is ever returned. A below TINY = 1e-100
is flushed to 0 inside the kernels (then A^2 and A^3 are never subnormal, whose arithmetic is
~100x slower; such an A is physically 0).

Time loop. ``Simulator.run`` is the one loop of every A-h run (the command ``avalanches
simulate``, the cached runs of verification.studies.runs, the studies), built like py-pde's
Controller with trackers (numerics.avalanche.trackers): each step of Eqs. (12)-(13) is
dt = min(stable limit, dt_max), the limit from the per-row rates that the step kernel leaves
for the new state (no extra pass), shortened to land exactly on the next target -- the union
of the trackers' times and t_end -- where the state is stamped with the target time. The steps
alternate between two array pairs (no allocation per step) unless a tracker keeps states.
Snapshots, diagnostics, the mass history, the progress bar, callbacks and checkpoints
(numerics.avalanche.io.CheckpointTracker) are trackers; the step sequence depends on the state
and the pending targets only, so a resumed run replays the same steps.

Shocks. h_t + d_x(alpha h^3 A) = 0 is a nonlinear conservation law: the pile-up at the front
steepens into a shock, where the minmod MUSCL scheme is non-oscillatory and first order (the
design orders hold for smooth, pre-shock fields; tests/test_avalanche.py uses t = 0.5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numba
import numpy as np

from numerics.avalanche import kernels as K
from numerics.avalanche.params import AvalancheParams, State, kernel_constants
from numerics.avalanche.schemes import (
    DEFAULT_SCHEME,
    DESIGN_ORDER,
    SCHEMES,
    SSP_COEFFICIENT,
    STAGES,
)
from numerics.avalanche.trackers import (
    MassHistory,
    MassTracker,
    ProgressTracker,
    RunInfo,
    SnapshotTracker,
    Tracker,
)

C_RD = 0.8
C_ADV = 0.5
BLOCK_ROWS = 4  # the fewest rows of a kernel block (Simulator._nblocks)
_CODE_TEXT = {
    K.NONFINITE_A: "A is not finite",
    K.NEGATIVE_A: "A < 0 (reaction-diffusion positivity limit dt <= C_rd / rate broken)",
    K.NONFINITE_H: "h is not finite",
    K.NONPOSITIVE_H: "h <= 0 (advection CFL dt <= C_adv dx / (3 alpha h^2 A) broken)",
    K.A_CAP: "A exceeds a_cap (blow-up)",
}


class StepRejected(RuntimeError):
    """A step produced a bad cell (the message names time, place and limit); run() retries
    it with dt / 2 up to MAX_RETRIES times and then re-raises."""


MAX_RETRIES = 8



@dataclass(frozen=True)
class DtLimits:
    """The step limits at a state and where they bind ((x, y) of the binding cell)."""

    reaction_diffusion: float
    advection: float
    where_rd: tuple[float, float]
    where_adv: tuple[float, float]

    @property
    def dt(self) -> float:
        return min(self.reaction_diffusion, self.advection)

    @property
    def binding(self) -> str:
        return "reaction-diffusion" if self.reaction_diffusion <= self.advection else "advection"


@dataclass
class RunResult:
    """What Simulator.run returns (one type for every run).

    t, A, h: the kept fields (A[k], h[k] at t[k], stacked (n, ny, nx)) of the SnapshotTracker
    (``save_at``); final: the state at t_end; outflow: cumulative net boundary outflow of h
    (out at x = Lx minus in at x = 0, times dt dy), so that mass + outflow is conserved to
    round-off for either boundary condition; mass: the per-step history of a MassTracker, if
    one ran; dt_limit_min/max: range of the stable step limit; resumed_from: the time a
    checkpoint resumed the run at; trackers: every tracker of the run by name.
    """

    t: np.ndarray
    A: np.ndarray
    h: np.ndarray
    final: State
    n_steps: int
    n_rejected: int
    wall_s: float
    outflow: float
    mass: MassHistory | None = None
    dt_limit_min: float = math.inf
    dt_limit_max: float = 0.0
    resumed_from: float | None = None
    trackers: dict[str, Tracker] = field(default_factory=dict)

    def states(self) -> list[State]:
        """The kept fields as States (views of A and h)."""
        return [State(float(t), a, h) for t, a, h in zip(self.t, self.A, self.h, strict=True)]

    def stats(self) -> dict:
        """The run's statistics as JSON-ready numbers (outflow also bit for bit, as hex)."""
        return {"n_steps": self.n_steps, "n_rejected": self.n_rejected, "wall_s": self.wall_s,
                "outflow": self.outflow, "outflow_hex": float(self.outflow).hex(),
                "dt_limit_min": self.dt_limit_min if self.n_steps else None,
                "dt_limit_max": self.dt_limit_max if self.n_steps else None,
                "resumed_from": self.resumed_from}


def next_dt(dt: float, remaining: float) -> float:
    """The step towards a target ``remaining`` away, given the allowed step ``dt``: dt, or
    the remainder when dt reaches the target (within a relative 1e-12), so that the run lands
    on it exactly. A function of the state alone (no controller memory): a resumed run
    replays the same steps."""
    return remaining if dt >= remaining * (1 - 1e-12) else dt


def initial_state(params: AvalancheParams, t: float = 0.0) -> State:
    """Static layer h = h0, A = 0 plus the Gaussian trigger of params.trigger in A: a bump
    about (x0, y0), or with ``stripe`` a stripe about x = x0, the same in every row."""
    tr = params.trigger
    x, y = params.x(), params.y()
    x0, y0 = tr.x0_frac * params.Lx, tr.y0_frac * params.Ly
    ry2 = np.zeros((params.ny, 1)) if tr.stripe else (y[:, None] - y0) ** 2
    r2 = (x[None, :] - x0) ** 2 + ry2
    A = tr.a0 * np.exp(-r2 / tr.width**2)
    A[A < K.TINY] = 0.0
    h = np.full((params.ny, params.nx), float(params.h0))
    return State(float(t), A, h)


class Simulator:
    """Integrates Eqs. (12)-(13) with one of SCHEMES (see the module docstring)."""

    def __init__(self, params: AvalancheParams, scheme: str = DEFAULT_SCHEME):
        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
        self.params = params
        self.scheme = scheme
        self.stages = STAGES[scheme]
        self.design_order = DESIGN_ORDER[scheme]
        self.ssp_coefficient = SSP_COEFFICIENT[scheme]
        # the kernels' constants: MUSCL faces for the second-order schemes, the linear term
        # explicit in "euler"
        self._kc = kernel_constants(params, muscl=self.stages > 1, explicit=scheme == "euler")
        self._bad, self._flux, self._next_rates = K.empty_row_buffers(params.ny, self.stages)
        self._rates = np.zeros((params.ny, 2))
        self.last_outflow = 0.0  # net boundary outflow (times dt dy) of the last step

    def _nblocks(self) -> int:
        """Row blocks of the kernels' prange: two per thread (balance on a shared machine),
        one on one thread, and none of fewer than BLOCK_ROWS rows: a block recomputes s - m
        halo rows of stage m on each side, so on the 4 rows of a 1D problem two blocks took
        1.3x as long as one. The fields do not depend on it (tests/test_determinism.py)."""
        n = numba.get_num_threads()
        return max(1, min(2 * n if n > 1 else 1, self.params.ny // BLOCK_ROWS))

    # ------------------------------------------------------------------ limits
    def dt_limits(self, state: State) -> DtLimits:
        """Reaction-diffusion and advection step limits at ``state`` (one kernel pass)."""
        self._check_shape(state)
        a, h = np.ascontiguousarray(state.A), np.ascontiguousarray(state.h)  # no copy if C
        K.rates(a, h, self._kc, self._rates, self._nblocks())
        return self._limits_from_rows(state, self._rates)

    def _dt_from_rows(self, state: State, rows: np.ndarray) -> tuple[float, float, int, int]:
        """(dt_rd, dt_adv, row of the largest rate, row of the largest speed) from the
        per-row maxima of the rates pass; raises on non-finite data."""
        jr, ja = int(np.argmax(rows[:, 0])), int(np.argmax(rows[:, 1]))
        rate, speed = float(rows[jr, 0]), float(rows[ja, 1])
        if not (math.isfinite(rate) and math.isfinite(speed)):
            raise RuntimeError(f"t = {state.t:.6g}: non-finite step-limit data "
                               f"(rate {rate}, speed {speed})")
        c = self.ssp_coefficient
        dt_adv = c * C_ADV * self.params.dx / speed if speed > 0 else math.inf
        return c * C_RD / rate, dt_adv, jr, ja

    def _limits_from_rows(self, state: State, rows: np.ndarray) -> DtLimits:
        p = self.params
        dt_rd, dt_adv, jr, ja = self._dt_from_rows(state, rows)
        a, h = np.ascontiguousarray(state.A), np.ascontiguousarray(state.h)
        ir = K.rate_columns(a, h, jr, self._kc)[0]
        ia = K.rate_columns(a, h, ja, self._kc)[1]
        xs, ys = p.x(), p.y()
        return DtLimits(dt_rd, dt_adv, (float(xs[ir]), float(ys[jr])),
                        (float(xs[ia]), float(ys[ja])))

    def stable_dt(self, state: State) -> float:
        """The largest step that keeps A >= 0 and h > 0 (min of the limits of dt_limits)."""
        return self.dt_limits(state).dt

    # ------------------------------------------------------------------ step
    def step(self, state: State, dt: float) -> State:
        """One step of length dt; raises RuntimeError (time, place, limit) on a bad state.
        The returned State has new arrays (never written again by the simulator)."""
        self._check_shape(state)
        return self._step_into(state, dt, np.empty_like(state.A), np.empty_like(state.h))

    def _step_into(self, state: State, dt: float, a_out: np.ndarray,
                   h_out: np.ndarray) -> State:
        """One step writing into a_out, h_out (not state's arrays); leaves the new state's
        per-row rate maxima in self._next_rates (the fused step-limit pass)."""
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be finite and > 0, got {dt}")
        dy = self.params.dy
        a_old, h_old = np.ascontiguousarray(state.A), np.ascontiguousarray(state.h)  # C: no copy
        if self.stages == 1:
            K.step_single(a_old, h_old, a_out, h_out, dt, self._kc, self._bad, self._flux,
                          self._next_rates, self._nblocks())
            self._raise_if_bad(self._bad, state.t, dt, 1)
            self.last_outflow = dt * dy * float(np.sum(self._flux[:, 1] - self._flux[:, 0]))
            return State(state.t + dt, a_out, h_out)
        K.step_ssprk(a_old, h_old, a_out, h_out, dt, self.stages, self._kc, self._bad,
                     self._flux, self._next_rates, self._nblocks())
        for m in range(self.stages):
            self._raise_if_bad(self._bad[m], state.t, dt, m + 1)
        # h_new = h0 - (dt / s) sum over the s stages of D: the outflow likewise
        net = self._flux[:, :, 1] - self._flux[:, :, 0]
        self.last_outflow = dt / self.stages * dy * float(np.sum(net))
        return State(state.t + dt, a_out, h_out)

    def mass(self, state: State) -> float:
        """Total mass sum h dx dy of the layer."""
        return float(np.sum(state.h)) * self.params.dx * self.params.dy

    def _check_shape(self, state: State) -> None:
        shape = (self.params.ny, self.params.nx)
        if state.A.shape != shape or state.h.shape != shape:
            raise ValueError(f"state arrays must have shape (ny, nx) = {shape}, got "
                             f"{state.A.shape}, {state.h.shape}")
        if state.A.dtype != np.float64 or state.h.dtype != np.float64:
            raise ValueError("state arrays must be float64")

    def _raise_if_bad(self, bad: np.ndarray, t: float, dt: float, stage: int) -> None:
        codes = bad[:, 0]
        if not codes.any():
            return
        j = int(np.flatnonzero(codes)[0])
        i = int(bad[j, 1])
        p = self.params
        raise StepRejected(
            f"avalanche run diverged at t = {t:.6g} (step dt = {dt:.3g}, stage {stage}) at "
            f"x = {(i + 0.5) * p.dx:.4g}, y = {(j + 0.5) * p.dy:.4g} (cell i = {i}, j = {j}): "
            f"{_CODE_TEXT.get(int(codes[j]), 'unknown')}")

    # ------------------------------------------------------------------ run
    def run(self, state: State, t_end: float, save_at: Sequence[float] = (), *,
            trackers: Sequence[Tracker] = (), progress: bool | None = False,
            dt_max: float = math.inf, dt_min: float = 1e-9) -> RunResult:
        """Integrate from ``state`` to t_end: the one time loop of the A-h model.

        Each step is dt = min(stable limit, dt_max), the limit taken from the per-row rates
        that the previous step's kernel left (fused pass), shortened to land exactly on the
        next target (the union of the trackers' pending times and t_end; the state is then
        stamped with the target time). ``save_at`` adds a SnapshotTracker (copies of A, h
        at those times, RunResult.t/A/h), ``progress`` a ProgressTracker (None: only on a
        terminal); ``trackers`` are any others (trackers module, and
        numerics.avalanche.io.CheckpointTracker). A stable limit below dt_min raises
        RuntimeError (time, limit, place). A rejected step (StepRejected: a bad cell; should
        not happen under the limits) is retried with dt / 2, counted in n_rejected; after
        MAX_RETRIES halvings RuntimeError.

        Unless a tracker keeps states (``keeps_state``), the steps alternate between two
        pairs of arrays owned by this run: the input state is never written, and
        RunResult.final keeps its pair.
        """
        self._check_shape(state)
        t0, t_end = float(state.t), float(t_end)
        if not t_end > t0:
            raise ValueError(f"t_end = {t_end} must exceed the initial time {t0}")
        trs = list(trackers)
        if len(save_at):
            trs.insert(0, SnapshotTracker(save_at))
        if progress is not False:
            trs.append(ProgressTracker(enabled=progress))
        trs = _ordered(trs, t0, t_end)
        info = RunInfo(self, t0, t_end, trs, dt_max=float(dt_max), dt_min=float(dt_min),
                       state=state)
        try:
            for tr in trs:
                resumed = tr.resume(state, info)
                if resumed is not None:
                    self._check_shape(resumed)
                    state = info.state = resumed
            for tr in trs:
                tr.start(state, info)
            _handle_due(trs, state, info)
            state = self._advance(state, info, trs)
        except BaseException as err:
            for tr in trs:
                tr.abort(info.state, info, err)
            raise
        for tr in trs:
            tr.finish(state, info)
        return _result(state, info, trs)

    def _advance(self, state: State, info: RunInfo, trs: list[Tracker]) -> State:
        """The steps of run(): from state to info.t_end through every pending target."""
        targets = sorted({t for tr in trs for t in tr.pending() if t > state.t}
                         | ({info.t_end} if info.t_end > state.t else set()))
        if not targets:
            return state
        stepping = [tr for tr in trs if tr.every_step]
        pairs = None if any(tr.keeps_state for tr in trs) else [
            (np.empty_like(state.A), np.empty_like(state.h)) for _ in range(2)]
        self.dt_limits(state)
        rows = self._rates.copy()  # per-row rate maxima of `state` (the loop's own copy)
        n = 0
        for target in targets:
            while state.t < target:
                dt_rd, dt_adv, _, _ = self._dt_from_rows(state, rows)
                lim_dt = min(dt_rd, dt_adv)
                if lim_dt < info.dt_min:
                    self._raise_stall(state, rows, info.dt_min)
                remaining = target - state.t
                dt = next_dt(min(lim_dt, info.dt_max), remaining)
                out = pairs[n % 2] if pairs is not None else None
                state, dt, rejected = self._step_with_retries(state, dt, out)
                if dt == remaining:
                    state = State(target, state.A, state.h)
                np.copyto(rows, self._next_rates)  # the fused limits of the new state
                n += 1
                info.state = state
                info.record_step(dt, lim_dt, rejected, self.last_outflow)
                if state.t == target:
                    _handle_due(trs, state, info)
                for tr in stepping:
                    tr.step(state, info)
        return state

    def _raise_stall(self, state: State, rows: np.ndarray, dt_min: float) -> None:
        lim = self._limits_from_rows(state, rows)
        where = lim.where_rd if lim.binding == "reaction-diffusion" else lim.where_adv
        raise RuntimeError(
            f"avalanche run stalled at t = {state.t:.6g}: {lim.binding} step "
            f"limit {lim.dt:.3g} < dt_min = {dt_min:.3g} at x = {where[0]:.4g}, "
            f"y = {where[1]:.4g}")

    def _step_with_retries(self, state: State, dt: float,
                           out: tuple[np.ndarray, np.ndarray] | None = None
                           ) -> tuple[State, float, int]:
        """step(state, dt) (into ``out`` if given), halving dt after a StepRejected (at most
        MAX_RETRIES times)."""
        for k in range(MAX_RETRIES + 1):
            try:
                if out is None:
                    return self.step(state, dt), dt, k
                return self._step_into(state, dt, *out), dt, k
            except StepRejected as err:
                if k == MAX_RETRIES:
                    raise RuntimeError(f"{err} -- still after {MAX_RETRIES} halvings of dt "
                                       f"down to {dt:.3g}") from err
                dt *= 0.5
        raise AssertionError("unreachable")


def warm_up(schemes: Sequence[str] = SCHEMES, length_slope: bool = False) -> None:
    """Load every kernel the schemes use from numba's cache, compiling it first if missing
    (~9 s once per version of the kernels): a short run on a GRID_MIN-sized grid, its
    step limits and where they bind (the kernels are specialized by type, not size).
    ``length_slope``: the same for the kernels' other specialization, a slope taken over a
    length (AvalancheParams.slope_length > 2 dx), with the schemes' first."""
    p = AvalancheParams.point_A(Lx=8.0, Ly=4.0, nx=8, ny=4, check_band=False,
                                slope_length=2.5 if length_slope else 0.0)
    for name in schemes[:1] if length_slope else schemes:
        sim = Simulator(p, name)
        r = sim.run(initial_state(p), 0.05)
        sim.dt_limits(r.final)


def _ordered(trs: list[Tracker], t0: float, t_end: float) -> list[Tracker]:
    """The trackers sorted by ``order``; refuses duplicate names and times outside
    [t0, t_end]."""
    names = [tr.name for tr in trs]
    if len(set(names)) != len(names):
        raise ValueError(f"tracker names must be distinct (they key the checkpoint): {names}")
    for tr in trs:
        bad = [t for t in tr.times if not t0 <= t <= t_end]
        if bad:
            raise ValueError(f"{tr.name} times {bad} must lie in [t0, t_end] = [{t0}, {t_end}]")
    return sorted(trs, key=lambda tr: tr.order)


def _handle_due(trs: list[Tracker], state: State, info: RunInfo) -> None:
    """Hand ``state`` to every tracker whose next time it is."""
    for tr in trs:
        while tr.n_done < len(tr.times) and tr.times[tr.n_done] <= state.t:
            if tr.times[tr.n_done] < state.t:
                raise RuntimeError(f"{tr.name}: time {tr.times[tr.n_done]} was passed "
                                   f"(the run is at t = {state.t})")
            tr.handle(state, info)
            tr.n_done += 1


def _result(state: State, info: RunInfo, trs: list[Tracker]) -> RunResult:
    snap = next((tr for tr in trs if isinstance(tr, SnapshotTracker)), None)
    mass = next((tr for tr in trs if isinstance(tr, MassTracker)), None)
    if snap is not None:
        t, A, h = snap.t.copy(), snap.A, snap.h
    else:
        t, A = np.empty(0), np.empty((0, *np.shape(state.A)))
        h = A.copy()
    return RunResult(t, A, h, state, info.n_steps, info.n_rejected, info.wall_s, info.outflow,
                     mass.history() if mass is not None else None, info.dt_limit_min,
                     info.dt_limit_max, info.resumed_from, {tr.name: tr for tr in trs})
