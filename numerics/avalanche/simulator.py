"""The A-h avalanche simulator: Eqs. 12-13 of Aranson & Tsimring (2001) on a 2D incline::

    A_t = lambda(h, delta) A + lap A + b(delta) A^2 - (3/4) A^3
    h_t = -alpha d_x (h^3 A),   delta = delta0 - beta h_x

The local slope delta enters both the growth rate lambda and the quadratic coefficient b. The
fields are cell-centred arrays ``[j, i]`` (y row, x column), x downhill, periodic in y; in x
either inflow-outflow (the static layer h = h0, A = 0 enters upstream, free outflow
downstream) or periodic. A has a 5-point Laplacian, h conservative finite volumes with
upwind fluxes (MUSCL-minmod in the second-order schemes); time steps are those of
:mod:`numerics.avalanche.schemes`, under step limits that keep A >= 0 and h > 0.

:class:`Simulator` integrates; :meth:`Simulator.run` is the one time loop of every A-h run
(the command, the cached runs, the studies), whose trackers
(:mod:`numerics.avalanche.trackers`) record what a run keeps, and returns a
:class:`RunResult`. :class:`DtLimits` holds the step limits at a state and where they bind;
a step that produces a bad cell raises :class:`StepRejected`, which the loop retries with
half the step. :func:`initial_state` is the layer with its trigger, :func:`warm_up` loads the
compiled kernels. The schemes' formulas and orders, the step limits, the checks and the
loop are described on the documentation's page of the A-h simulator.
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
__all__ = ["BLOCK_ROWS", "C_ADV", "C_RD", "MAX_RETRIES", "DtLimits", "RunResult", "Simulator",
           "StepRejected", "initial_state", "next_dt", "warm_up"]
_CODE_TEXT = {
    K.NONFINITE_A: "A is not finite",
    K.NEGATIVE_A: "A < 0 (reaction-diffusion positivity limit dt <= C_rd / rate broken)",
    K.NONFINITE_H: "h is not finite",
    K.NONPOSITIVE_H: "h <= 0 (advection CFL dt <= C_adv dx / (3 alpha h^2 A) broken)",
    K.A_CAP: "A exceeds a_cap (blow-up)",
}


class StepRejected(RuntimeError):
    """A step produced a bad cell; the message names the time, the place and the limit.

    :meth:`Simulator.run` retries the step with ``dt / 2``, up to ``MAX_RETRIES`` times, and
    then raises a RuntimeError.
    """


MAX_RETRIES = 8



@dataclass(frozen=True)
class DtLimits:
    """The step limits at a state and where they bind.

    Attributes:
        reaction_diffusion: the limit that keeps A >= 0 (the step, SSP coefficient included).
        advection: the CFL limit that keeps h > 0 (likewise).
        where_rd: (x, y) of the cell where the reaction-diffusion limit binds.
        where_adv: (x, y) of the cell where the advection limit binds.
    """

    reaction_diffusion: float
    advection: float
    where_rd: tuple[float, float]
    where_adv: tuple[float, float]

    @property
    def dt(self) -> float:
        """The stable step, the smaller of the two limits."""
        return min(self.reaction_diffusion, self.advection)

    @property
    def binding(self) -> str:
        """Which limit binds, "reaction-diffusion" or "advection"."""
        return "reaction-diffusion" if self.reaction_diffusion <= self.advection else "advection"


@dataclass
class RunResult:
    """What :meth:`Simulator.run` returns (one type for every run).

    Attributes:
        t: the kept times (those of ``save_at``, the run's SnapshotTracker).
        A: the kept A, ``A[k]`` at ``t[k]``, stacked (n, ny, nx).
        h: the kept h, likewise.
        final: the state at ``t_end``.
        n_steps: accepted steps (a resumed run's earlier ones included).
        n_rejected: rejected steps, each retried with half the step.
        wall_s: wall seconds of the loop (earlier, checkpointed parts included).
        outflow: cumulative net boundary outflow of h (out at x = Lx minus in at x = 0,
            times dt dy): mass + outflow is conserved to round-off for either boundary.
        mass: the per-step history of a MassTracker, if one ran.
        dt_limit_min: smallest stable step limit over the steps.
        dt_limit_max: largest stable step limit over the steps.
        resumed_from: the time a checkpoint resumed the run at (None: not resumed).
        trackers: every tracker of the run by name.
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
        """The kept fields as states.

        Returns:
            A list of :class:`~numerics.avalanche.params.State`, views of ``A`` and ``h``.
        """
        return [State(float(t), a, h) for t, a, h in zip(self.t, self.A, self.h, strict=True)]

    def stats(self) -> dict:
        """The run's statistics as JSON-ready numbers.

        Returns:
            A dict of the counters, the wall time, the outflow (also bit for bit, as hex),
            the range of the step limit and the resume time.
        """
        return {"n_steps": self.n_steps, "n_rejected": self.n_rejected, "wall_s": self.wall_s,
                "outflow": self.outflow, "outflow_hex": float(self.outflow).hex(),
                "dt_limit_min": self.dt_limit_min if self.n_steps else None,
                "dt_limit_max": self.dt_limit_max if self.n_steps else None,
                "resumed_from": self.resumed_from}


def next_dt(dt: float, remaining: float) -> float:
    """The step towards a target ``remaining`` away, given the allowed step ``dt``.

    A function of its arguments alone (no controller memory), so that a resumed run replays
    the same steps.

    Args:
        dt: the allowed step.
        remaining: the time left to the next target.

    Returns:
        ``dt``, or ``remaining`` when ``dt`` reaches the target (within a relative 1e-12),
        so that the run lands on it exactly.
    """
    return remaining if dt >= remaining * (1 - 1e-12) else dt


def initial_state(params: AvalancheParams, t: float = 0.0) -> State:
    """Static layer h = h0, A = 0 plus the Gaussian trigger of ``params.trigger`` in A.

    The trigger is a bump about (x0, y0), or with ``stripe`` a stripe about x = x0, the same
    in every row; A below the kernels' flush threshold is set to 0.

    Args:
        params: the parameters, grid and trigger.
        t: the time of the state.

    Returns:
        The initial :class:`~numerics.avalanche.params.State`.
    """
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
    """Integrates Eqs. 12-13 with one of the schemes of :mod:`numerics.avalanche.schemes`.

    Args:
        params: the parameters and the grid.
        scheme: the scheme's name, one of ``SCHEMES``.

    Raises:
        ValueError: an unknown scheme.
    """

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
        """Reaction-diffusion and advection step limits at ``state`` (one kernel pass).

        Args:
            state: a state on this simulator's grid.

        Returns:
            The :class:`DtLimits` and where they bind.
        """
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
        """The largest step that keeps A >= 0 and h > 0.

        Args:
            state: a state on this simulator's grid.

        Returns:
            The smaller of the limits of :meth:`dt_limits`.
        """
        return self.dt_limits(state).dt

    # ------------------------------------------------------------------ step
    def step(self, state: State, dt: float) -> State:
        """One step of length ``dt``.

        Args:
            state: the state the step starts from (not written).
            dt: the step, finite and > 0.

        Returns:
            The new state, in new arrays that the simulator never writes again.

        Raises:
            StepRejected: the step produced a bad cell (time, place and broken limit named).
            ValueError: a bad ``dt`` or a state of another shape or dtype.
        """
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
        """Total mass of the layer.

        Args:
            state: a state on this simulator's grid.

        Returns:
            The sum of h dx dy.
        """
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
        """Integrate from ``state`` to ``t_end``: the one time loop of the A-h model.

        Each step is the stable limit (at most ``dt_max``), shortened to land exactly on the
        next target, the union of the trackers' pending times and ``t_end``. Unless a
        tracker keeps states (``keeps_state``), the steps alternate between two pairs of
        arrays owned by the run: the input state is never written.

        Args:
            state: the initial state (not written).
            t_end: the final time, after ``state.t``.
            save_at: times at which to keep copies of A and h (a SnapshotTracker; the
                ``t``, ``A``, ``h`` of the result).
            trackers: further trackers (:mod:`numerics.avalanche.trackers`,
                :class:`numerics.avalanche.io.CheckpointTracker`).
            progress: show a progress bar (None: only when stderr is a terminal).
            dt_max: the largest step.
            dt_min: a stable limit below it stops the run.

        Returns:
            The :class:`RunResult`.

        Raises:
            RuntimeError: the stable limit fell below ``dt_min``, or a step was still
                rejected after ``MAX_RETRIES`` halvings (time, place and limit named).
            ValueError: ``t_end`` not after the start, or bad trackers or times.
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
    """Load every kernel the schemes use from numba's cache, compiling it first if missing.

    A short run on a grid of ``GRID_MIN`` cells, its step limits and where they bind: the
    kernels are specialized by type, not by size, so this serves every grid.

    Args:
        schemes: the schemes whose kernels to load.
        length_slope: instead, the kernels' other specialization, a slope taken over a
            length (``AvalancheParams.slope_length > 2 dx``), for the first of ``schemes``.
    """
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
