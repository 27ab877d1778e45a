"""Grid-refinement convergence and work precision of the A-h avalanche simulator.

Model: Eqs. (12)-(13) of Aranson & Tsimring (2001), as integrated by :mod:`numerics.avalanche`,
    A_t = lambda(h) A + lap A + b(delta) A^2 - (3/4) A^3,   (Eq. 12)
    h_t = -alpha d_x (h^3 A),  delta = delta0 - beta h_x.    (Eq. 13)
Schemes and design orders (``numerics.avalanche.schemes.DESIGN_ORDER``):
  * "if-ssprk2" and "if-ssprk2-s3", "-s4", "-s5" (the default is -s3), order 2:
    integrating-factor SSPRK(s,2) in time (s = 2 .. 5 stages, steps s - 1 Euler limits
    long), 5-point Laplacian and MUSCL-minmod conservative flux (2nd order where h is
    smooth, 1st at its extrema);
  * "if-euler", order 1: Lawson-Euler, 5-point Laplacian, first-order upwind flux;
  * "euler", order 1: forward Euler (linear term explicit), the same space discretization.
The step is adaptive (``Simulator.dt_limits``): the diffusion limit dt = 0.2 dx^2 binds at
dx <= 1/3, the advection limit dt = 0.5 dx / max(3 alpha h^2 A) (0.11-0.15 here) at dx = 1 and
at dx = 2/3 for point B (measured), so refining dx refines dt and an error O(dt^q) is
O(dx^{2q}) on the fine grids, O(dx^q) on the coarsest. For the first-order schemes the
first-order part therefore comes from the upwind flux of h; A's own discretization is second
order (Laplacian, and O(dt) = O(dx^2)) and A inherits the O(dx) error of h only through
lambda(h) and delta(h_x), so A's observed order sits between 1 and 2 and falls towards 1 as
that coupling accumulates. A scheme's order is that of its lowest-order field, h.

Shortened run (:class:`ConvergenceSetup`): points A (alpha .15, beta .25, delta0 1.2, h0 3)
and B (alpha .05, beta .25, delta0 1.07, h0 5.5) on a 48 x 24 domain (inflow-outflow in x,
periodic in y), default trigger (a0 = 1, width 5 at (Lx/4, Ly/2), so A is 3e-3 at the inflow
x = 0, where the ghost value A = 0 sits at x = -dx/2: a first-order boundary term of that
tiny size), snapshots at t = 0.5, 1 and 3. Grid spacings dx = dy = 1, 2/3, 1/3, 1/6, each
against a reference at dx = 1/12 computed with if-ssprk2 (at least 4 times finer than every
spacing but the finest, 2 times finer than dx = 1/6; 576 x 288 cells, 2163 steps to t = 3).
A plain fine reference is used rather than Richardson extrapolation, because Richardson
presupposes the order that the study is to measure (and the minmod limiter spoils a clean
single-power expansion of h), and because an extrapolated reference on the dx = 1/6 grid
would be built from the dx = 1/6 run itself.

Error: L1 (mean absolute value over the coarse cells) of h and of A, after averaging the
reference's cells onto each coarse grid (the cells nest: factors 12, 8, 4, 2). The block mean
of cell-centred values equals the cell average of the exact field to O(dx^2), so this
restriction adds no error below the design orders. The observed order (``Study``) is the
least-squares slope of log error against log dx over all four spacings. The reference's own
error is in every measured error: for the same scheme (if-ssprk2, order 2) the measured error
is about C (dx^2 - dx_ref^2), which makes the plain slope over dx = 1 ... 1/6 about 0.15 too
high; the summary therefore also gives the reference-corrected fit of C (dx^p - dx_ref^p)
(:func:`numerics.support.corrected_order`). For the first-order schemes the reference's error
(second order, C' dx_ref^2) is small against their C dx and not of the same form, so no
correction applies.

Smoothness (measured, ``summary["smoothness"]``): max |h_x| of the reference against that of
the finest if-ssprk2 grid. The pile-up at the front steepens into a shock of
h_t + alpha (h^3 A)_x = 0: max |h_x| agrees between dx = 1/6 and 1/12 to 3 % at t <= 1 at both
points (0.357 / 0.347 at A, 0.979 / 0.954 at B, t = 1), but at t = 2 it is 2.8 against 3.6 (A)
and 7.4 against 12.2 (B), and at t = 3 8.2 against 15.0 (A), 14.9 against 28.4 (B): it grows
like 1/dx, a shock spread over a few cells. So t = 0.5 and 1 are smooth times, t = 3 a shock
time; the issue's suggested t = 2 is already past the onset.

Findings (2026-12-12, default call; observed log-log slopes, points A / B):
                 t = 0.5 (smooth)        t = 1 (smooth)          t = 3 (shock)
  if-ssprk2  h   1.93 / 1.93             1.77 / 1.75             1.30 / 1.34
             A   2.04 / 2.04             2.02 / 2.01             1.93 / 1.78
  if-euler   h   1.28 / 1.21             1.05 / 0.99             0.77 / 0.80
             A   1.91 / 1.90             1.64 / 1.62             1.13 / 1.15
  euler      h   1.28 / 1.21             1.05 / 0.99             0.77 / 0.80
             A   1.92 / 1.90             1.63 / 1.62             1.12 / 1.18
The reference-corrected fit of if-ssprk2 gives h 1.75 (t = 0.5), 1.53-1.56 (t = 1), A 1.88,
1.84-1.85. Two things hold it below 2, both measured: (a) the inflow boundary: the ghost value
A = 0 sits at x = -dx/2, a Dirichlet condition whose position moves with dx, i.e. a first-order
term; with bc = "periodic" (same setup otherwise, point A) the corrected A order is 2.00 at
t = 0.5 and 1 and h 1.90 / 1.65. On a 24 x 12 domain with the trigger at Lx/4 = 6 (A = 0.24 at
x = 0) that term dominates: with dx = 1, 1/2, 1/4 against 1/8 every scheme comes out ~1.1-1.4
(if-ssprk2 h 1.30, A 1.39 at t = 1), hence the test's trigger at Lx/2 on that domain. (b) The
minmod limiter and the steepening front for h (pre-asymptotic: the local orders of h rise with
refinement, 1.58, 1.68, 2.0 at t = 1, point A). At t = 0.5 the first-order schemes' h is not yet
asymptotic (their O(dx^2) part is still comparable); by t = 1 it is order 1. After the shock has
formed (t = 3) h drops to 1.3 (if-ssprk2) and 0.8 (first order): at a shock every scheme is at
most first order in L1. A, smooth across the h shock, keeps ~1.8-1.9 (if-ssprk2).

Timings: each run is timed to each snapshot time (the run's wall time there, after a JIT
warm-up: SnapshotTracker.wall_s), so a study at time t plots error against the run time to t;
runs under 0.5 s are timed as the best of 5 (identical results, checked). The study runs the
kernels in one numba thread (``ConvergenceSetup.threads``; the caller's setting is restored):
on the shared 2-core machine two threads were 5 times slower in wall and CPU time (the reference
to t = 0.5: 4.5 s wall, 3.0 s CPU against 0.95 s, 0.62 s in one thread; a preempted thread
stalls the other at every kernel call), so the times are single-thread run times.
The machine is shared: the times are noisy and only their ratios between methods in one
call mean anything. Cost of the default call (2026-12-12, shared 2-core machine, load ~6):
15 s of CPU, 21 s wall, the two references 4-6 s each. :func:`convergence_study` caches
nothing (the caller may).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numba
import numpy as np

from numerics.avalanche.params import POINTS, AvalancheParams, State, TriggerSpec
from numerics.avalanche.schemes import DESIGN_ORDER, SCHEMES
from numerics.avalanche.simulator import Simulator, initial_state, warm_up
from numerics.avalanche.trackers import SnapshotTracker
from numerics.support import block_mean, corrected_order, pairwise_orders

from .work_precision import MethodRuns, Run, Study

CLAIM = "avalanche-convergence"
FIELDS = ("h", "A")
SMOOTH_TOL = 0.1  # max |h_x| of the finest grid within 10 % of the reference's: "resolved"


@dataclass(frozen=True)
class ConvergenceSetup:
    """Domain, spacings, reference and snapshot times of a convergence study.

    Every spacing must divide Lx and Ly, and ref_spacing must divide every spacing (nested
    cells). ``times`` are the snapshot times (increasing); each gives one Study per point and
    field. The reference runs ``ref_scheme`` at ``ref_spacing``.
    """

    Lx: float = 48.0
    Ly: float = 24.0
    spacings: tuple[float, ...] = (1.0, 2.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
    ref_spacing: float = 1.0 / 12.0
    times: tuple[float, ...] = (0.5, 1.0, 3.0)
    points: tuple[str, ...] = ("A", "B")
    schemes: tuple[str, ...] = SCHEMES
    ref_scheme: str = "if-ssprk2"
    trigger: TriggerSpec = field(default_factory=TriggerSpec)
    bc: str = "inflow-outflow"
    repeat_below_s: float = 0.5  # runs faster than this are timed as the best of `repeats`
    repeats: int = 3  # best of 3 (5 before issue 22: the make-reproduce budget)
    threads: int | None = 1  # numba threads during the study (None: leave the caller's)

    def __post_init__(self) -> None:
        if list(self.times) != sorted(set(self.times)) or self.times[0] <= 0:
            raise ValueError(f"times must be positive and increasing, got {self.times}")
        if len(self.spacings) < 2:
            raise ValueError("need at least two spacings for an order")
        for pt in self.points:
            if pt not in POINTS:
                raise ValueError(f"unknown point {pt!r}; known: {sorted(POINTS)}")
        for s in (*self.schemes, self.ref_scheme):
            if s not in SCHEMES:
                raise ValueError(f"unknown scheme {s!r}; known: {SCHEMES}")
        for dx in self.spacings:
            self.cells(dx)
            self.factor(dx)

    def cells(self, dx: float) -> tuple[int, int]:
        """(nx, ny) at spacing dx; raises ValueError unless dx divides Lx and Ly."""
        n = []
        for length in (self.Lx, self.Ly):
            k = round(length / dx)
            if k < 1 or abs(k * dx - length) > 1e-9 * length:
                raise ValueError(f"spacing {dx:.6g} does not divide the domain length {length}")
            n.append(int(k))
        return n[0], n[1]

    def factor(self, dx: float) -> int:
        """Reference cells per coarse cell side at spacing dx (an integer, else ValueError)."""
        f = round(dx / self.ref_spacing)
        if f < 2 or abs(f * self.ref_spacing - dx) > 1e-9 * dx:
            raise ValueError(f"reference spacing {self.ref_spacing:.6g} must divide spacing "
                             f"{dx:.6g} at least twice")
        return int(f)

    def params(self, point: str, dx: float) -> AvalancheParams:
        nx, ny = self.cells(dx)
        return AvalancheParams.at_point(point, Lx=self.Lx, Ly=self.Ly, nx=nx, ny=ny,
                                        trigger=self.trigger, bc=self.bc)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["trigger"] = asdict(self.trigger)
        return d


@dataclass
class Trajectory:
    """Snapshots of one run at the setup's times, with the cumulative wall time to each."""

    states: list[State]
    seconds: list[float]
    n_steps: list[int]


@dataclass
class ConvergenceResult:
    """studies[(point, t, field)]: one Study (every scheme) per point, time and field;
    summary: orders, smoothness indicators, reference and cost (JSON-ready)."""

    studies: dict[tuple[str, float, str], Study]
    summary: dict


# --------------------------------------------------------------------------- pieces


def l1_error(u: np.ndarray, u_ref: np.ndarray, f: int) -> float:
    """Mean over the coarse cells of |u - (u_ref block-averaged by f)|."""
    return float(np.mean(np.abs(u - block_mean(u_ref, f))))


def max_hx(h: np.ndarray, dx: float) -> float:
    """max |h_x| (x differences of neighbouring cells over dx): the steepness of the front."""
    return float(np.max(np.abs(np.diff(h, axis=1)))) / dx


def run_trajectory(params: AvalancheParams, scheme: str, times: tuple[float, ...],
                   repeat_below_s: float = 0.0, repeats: int = 1) -> Trajectory:
    """Run from the trigger state through ``times`` (one Simulator.run landing on each),
    with the run's wall time and step count up to each time (a SnapshotTracker's).

    A run whose total time is below ``repeat_below_s`` is repeated (``repeats`` runs in all)
    and each time taken as the minimum over the runs: on a shared machine a short run's wall
    time is dominated by being descheduled. The runs are deterministic (checked bitwise)."""
    tr = _trajectory(params, scheme, times)
    for _ in range(repeats - 1 if tr.seconds[-1] < repeat_below_s else 0):
        again = _trajectory(params, scheme, times)
        if not all(np.array_equal(a.h, b.h) and np.array_equal(a.A, b.A)
                   for a, b in zip(tr.states, again.states, strict=True)):
            raise RuntimeError(f"{scheme} at {params.nx} x {params.ny}: a repeated run differs")
        tr.seconds = [min(a, b) for a, b in zip(tr.seconds, again.seconds, strict=True)]
    return tr


def _trajectory(params: AvalancheParams, scheme: str, times: tuple[float, ...]) -> Trajectory:
    kept = SnapshotTracker(times)
    r = Simulator(params, scheme).run(initial_state(params), times[-1], trackers=[kept])
    return Trajectory(r.states(), kept.wall_s.tolist(), kept.n_steps.tolist())


def _record(st: Study, scheme: str, dx: float, err: float, seconds: float) -> None:
    """Add one run to a Study; the h and A studies of a run share its measured time (one run
    gives both fields), so the time is recorded directly instead of by Study.add."""
    if not math.isfinite(err):
        raise RuntimeError(f"{st.claim_id}/{scheme}: non-finite error at dx = {dx}")
    st.methods.setdefault(scheme, MethodRuns(scheme, DESIGN_ORDER[scheme])).runs.append(
        Run(dx, err, seconds))


# --------------------------------------------------------------------------- study


def convergence_study(setup: ConvergenceSetup | None = None) -> ConvergenceResult:
    """Run every scheme at every spacing and the reference, for each point; return the
    Studies (h and A per point and time) and the summary (module docstring)."""
    su = setup or ConvergenceSetup()
    prev_threads = numba.get_num_threads()
    if su.threads is not None:
        numba.set_num_threads(max(1, min(su.threads, numba.config.NUMBA_NUM_THREADS)))
    try:
        return _convergence_study(su)
    finally:
        numba.set_num_threads(prev_threads)


def _convergence_study(su: ConvergenceSetup) -> ConvergenceResult:
    cpu0, wall0 = time.process_time(), time.perf_counter()
    warm_up(tuple(dict.fromkeys((*su.schemes, su.ref_scheme))))  # no timing includes the JIT
    dxs = list(su.spacings)
    studies: dict[tuple[str, float, str], Study] = {}
    orders: dict = {}
    smooth: dict = {}
    refs: dict = {}
    for pt in su.points:
        pr = su.params(pt, su.ref_spacing)
        ref = run_trajectory(pr, su.ref_scheme, su.times)
        refs[pt] = {"scheme": su.ref_scheme, "dx": su.ref_spacing, "nx": pr.nx, "ny": pr.ny,
                    "n_steps": ref.n_steps[-1], "seconds": ref.seconds[-1]}
        ref_text = (f"{su.ref_scheme} at dx = dy = {su.ref_spacing:.4g} ({pr.nx} x {pr.ny}), "
                    f"point {pt}, {su.Lx:g} x {su.Ly:g}, {su.bc}; L1 after block-averaging "
                    "the reference onto each grid")
        for t in su.times:
            for fld in FIELDS:
                studies[(pt, t, fld)] = Study(
                    f"{CLAIM}-{pt}-t{t:g}-{fld}", f"{fld}, point {pt}, t = {t:g} (L1)",
                    ref_text)
        hx_ss: dict[float, list[float]] = {t: [] for t in su.times}
        for scheme in su.schemes:
            for dx in dxs:
                f = su.factor(dx)
                tr = run_trajectory(su.params(pt, dx), scheme, su.times,
                                    su.repeat_below_s, su.repeats)
                for k, t in enumerate(su.times):
                    s, sr = tr.states[k], ref.states[k]
                    _record(studies[(pt, t, "h")], scheme, dx, l1_error(s.h, sr.h, f),
                            tr.seconds[k])
                    _record(studies[(pt, t, "A")], scheme, dx, l1_error(s.A, sr.A, f),
                            tr.seconds[k])
                    if scheme == su.ref_scheme:
                        hx_ss[t].append(max_hx(s.h, dx))
        smooth[pt] = {}
        for k, t in enumerate(su.times):
            hx_ref = max_hx(ref.states[k].h, su.ref_spacing)
            row = {"max_hx_ref": hx_ref}
            if hx_ss[t]:
                row["max_hx"] = dict(zip([f"{dx:.4g}" for dx in dxs], hx_ss[t], strict=True))
                row["resolved"] = bool(abs(hx_ss[t][-1] - hx_ref) <= SMOOTH_TOL * hx_ref)
            smooth[pt][f"{t:g}"] = row
        orders[pt] = {f"{t:g}": {fld: _orders_of(studies[(pt, t, fld)], su) for fld in FIELDS}
                      for t in su.times}
    summary = {
        "setup": su.as_dict(), "reference": refs, "orders": orders, "smoothness": smooth,
        "cpu_seconds": time.process_time() - cpu0, "wall_seconds": time.perf_counter() - wall0,
        "numba_threads": numba.get_num_threads(),
    }
    return ConvergenceResult(studies, summary)


def _orders_of(st: Study, su: ConvergenceSetup) -> dict:
    out = {}
    for scheme, mr in st.methods.items():
        dxs = [r.resolution for r in mr.runs]
        errs = [r.error for r in mr.runs]
        row = {"design": mr.design_order, "observed": mr.observed_order(st.error_floor),
               "local": list(pairwise_orders(dxs, errs)), "errors": errs}
        if scheme == su.ref_scheme:
            row["ref_corrected"] = corrected_order(dxs, errs, su.ref_spacing)
        out[scheme] = row
    return out


# --------------------------------------------------------------------------- evidence


def orders_table(summary: dict) -> str:
    """Plain-text table: observed order per point, time, scheme and field (design in
    brackets; c = reference-corrected fit for the reference's scheme); "smooth" where max |h_x|
    of the finest grid is within SMOOTH_TOL of the reference's, else "unresolved"."""
    lines = []
    for pt, by_t in summary["orders"].items():
        for t, by_f in by_t.items():
            sm = summary["smoothness"][pt][t]
            tag = {True: "smooth", False: "unresolved"}.get(sm.get("resolved"), "?")
            for scheme in by_f["h"]:
                cells = []
                for fld in FIELDS:
                    o = by_f[fld][scheme]
                    c = f", c {o['ref_corrected']:.2f}" if "ref_corrected" in o else ""
                    cells.append(f"{fld} {o['observed']:.2f}{c}")
                lines.append(f"point {pt} t = {t:>4} ({tag:10}) {scheme:10} "
                             f"[design {by_f['h'][scheme]['design']:g}]  " + "  ".join(cells))
    return "\n".join(lines)


def convergence_evidence(setup: ConvergenceSetup | None = None) -> dict:
    """{"work_precision": [Study.to_json(), ...], "orders": {...}, "note": "..."} for the
    claims: one study per point, time and field (h, A); orders[f"point P, t = T, F"][scheme]
    = observed order (log-log slope over the spacings)."""
    res = convergence_study(setup)
    su = setup or ConvergenceSetup()
    sm, tr = res.summary, su.trigger
    orders = {f"point {pt}, t = {t:g}, {fld}": {
        s: o["observed"] for s, o in sm["orders"][pt][f"{t:g}"][fld].items()}
        for (pt, t, fld) in res.studies}
    regimes = "; ".join(
        f"point {pt} t = {t}: max |h_x| {v['max_hx_ref']:.3g} at dx = {su.ref_spacing:.3g}"
        + (f" vs {list(v['max_hx'].values())[-1]:.3g} at dx = {su.spacings[-1]:.3g} "
           f"({'resolved: smooth' if v['resolved'] else 'not resolved: steep front or shock'})"
           if "max_hx" in v else "")
        for pt, by_t in sm["smoothness"].items() for t, v in by_t.items())
    note = (
        "Grid refinement of the A-h simulator (Eqs. 12-13) on a shortened run: points "
        f"{', '.join(su.points)}, {su.Lx:g} x {su.Ly:g} domain ({su.bc}), trigger A += "
        f"{tr.a0:g} exp(-r^2/{tr.width:g}^2) at ({tr.x0_frac:g} Lx, {tr.y0_frac:g} Ly), "
        f"dx = dy = {', '.join(f'{d:.3g}' for d in su.spacings)} against {su.ref_scheme} at "
        f"dx = {su.ref_spacing:.3g}; L1 errors of h and A after averaging the reference's "
        "cells onto each grid; the step is adaptive (dt ~ dx^2 where diffusion binds), so "
        "refining dx refines dt. Design orders: if-ssprk2 and if-ssprk2-s3/-s4/-s5 2 (IF "
        "SSPRK(s,2), s = 2..5, MUSCL-minmod flux), "
        "if-euler and euler 1 (upwind flux of h; A itself is discretized to second order and "
        "takes the first-order error of h only through lambda(h) and delta(h_x), so its "
        "order lies between 1 and 2). Front steepness: " + regimes + ". Observed orders "
        "(log-log slope; c = fit of C (dx^p - dx_ref^p) for the reference's own scheme):\n"
        + orders_table(sm) + "\nThe design orders show only while h is smooth; after the "
        "pile-up at the front has steepened into a shock of h_t + alpha (h^3 A)_x = 0 every "
        "scheme is at most first order in h. The corrected orders of if-ssprk2 are below 2 "
        "even while smooth (module docstring, measured): the inflow ghost value A = 0 at "
        "x = -dx/2 is a first-order boundary term "
        "(with periodic x the corrected order of A is 2.00), and minmod clips h at its "
        "extrema. Run times are wall-clock in one numba thread on a shared machine (noisy); "
        f"this call took {sm['cpu_seconds']:.0f} s of CPU.")
    return {"work_precision": [st.to_json() for st in res.studies.values()],
            "orders": orders, "note": note}


def main(argv: list[str] | None = None) -> None:
    """python -m verification.studies.convergence [OUT.json]: run the default study, print
    the orders table and cost, optionally write the summary and the studies."""
    import json
    import sys

    args = sys.argv[1:] if argv is None else argv
    res = convergence_study()
    print(orders_table(res.summary))
    print(f"cpu {res.summary['cpu_seconds']:.1f} s, wall {res.summary['wall_seconds']:.1f} s")
    print(json.dumps(res.summary["smoothness"], indent=1))
    if args:
        with open(args[0], "w") as fh:
            json.dump({"summary": res.summary,
                       "studies": [st.to_json() for st in res.studies.values()]}, fh, indent=1)


if __name__ == "__main__":
    main()
