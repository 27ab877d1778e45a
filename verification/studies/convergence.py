"""Grid-refinement convergence and work precision of the A-h avalanche simulator.

The model is Eqs. 12-13 as integrated by :mod:`numerics.avalanche`: every scheme of
:data:`numerics.avalanche.schemes.SCHEMES` runs a shortened avalanche at points A and B on a
sequence of nested grids, and its L1 errors of h and A (against a fine reference, block-averaged
onto each grid) give the observed order at each snapshot time, to set against the scheme's
design order (``DESIGN_ORDER``). A plain fine reference is used, not a Richardson
extrapolation, which would presuppose the order being measured; the reference's own error is
removed by a corrected fit for its scheme (:func:`numerics.support.corrected_order`). The
steepness of h (:func:`max_hx`) tells the smooth snapshot times from those after the front has
steepened into a shock. Each run is timed to each snapshot time, in one numba thread, for the
work-precision diagrams.

Classes: :class:`ConvergenceSetup` (domain, spacings, reference, times), :class:`Trajectory`
(the snapshots of one run), :class:`ConvergenceResult` (the studies and their summary).
:func:`convergence_study` runs it; :func:`convergence_evidence` packs it for the claim
``avalanche-convergence``. The set-up, its reasons and the measured orders are on the docs page
of this study.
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

__all__ = ["CLAIM", "FIELDS", "SMOOTH_TOL", "ConvergenceResult", "ConvergenceSetup", "Trajectory",
           "convergence_evidence", "convergence_study", "l1_error", "main", "max_hx",
           "orders_table", "run_trajectory"]

CLAIM = "avalanche-convergence"
FIELDS = ("h", "A")
SMOOTH_TOL = 0.1  # max |h_x| of the finest grid within 10 % of the reference's: "resolved"


@dataclass(frozen=True)
class ConvergenceSetup:
    """Domain, spacings, reference and snapshot times of a convergence study.

    Every spacing must divide ``Lx`` and ``Ly``, and ``ref_spacing`` must divide every spacing
    at least twice (nested cells).

    Attributes:
        Lx: the domain's length (x, downhill).
        Ly: the domain's width (y).
        spacings: the grid spacings ``dx = dy`` of the schemes' runs (at least two).
        ref_spacing: the reference's spacing.
        times: the snapshot times (positive, increasing); each gives one Study per point and
            field.
        points: the parameter points (keys of ``POINTS``).
        schemes: the schemes compared.
        ref_scheme: the reference's scheme.
        trigger: the initial trigger.
        bc: the boundary condition in x.
        repeat_below_s: runs faster than this (seconds) are timed as the best of ``repeats``.
        repeats: the runs of a short run's timing.
        threads: numba threads during the study (None: leave the caller's).

    Raises:
        ValueError: times not increasing, fewer than two spacings, an unknown point or
            scheme, or spacings that do not nest.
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
    repeats: int = 3  # best of 3 (the make-reproduce budget)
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
        """The grid's cells at a spacing.

        Args:
            dx: the spacing.

        Returns:
            ``(nx, ny)``.

        Raises:
            ValueError: ``dx`` does not divide ``Lx`` and ``Ly``.
        """
        n = []
        for length in (self.Lx, self.Ly):
            k = round(length / dx)
            if k < 1 or abs(k * dx - length) > 1e-9 * length:
                raise ValueError(f"spacing {dx:.6g} does not divide the domain length {length}")
            n.append(int(k))
        return n[0], n[1]

    def factor(self, dx: float) -> int:
        """Reference cells per coarse cell side at a spacing.

        Args:
            dx: the coarse spacing.

        Returns:
            ``dx / ref_spacing`` as an integer (at least 2).

        Raises:
            ValueError: the reference's cells do not nest in the coarse ones.
        """
        f = round(dx / self.ref_spacing)
        if f < 2 or abs(f * self.ref_spacing - dx) > 1e-9 * dx:
            raise ValueError(f"reference spacing {self.ref_spacing:.6g} must divide spacing "
                             f"{dx:.6g} at least twice")
        return int(f)

    def params(self, point: str, dx: float) -> AvalancheParams:
        """The parameters of one run.

        Args:
            point: the parameter point.
            dx: the spacing.

        Returns:
            The :class:`numerics.avalanche.params.AvalancheParams` on this setup's domain.
        """
        nx, ny = self.cells(dx)
        return AvalancheParams.at_point(point, Lx=self.Lx, Ly=self.Ly, nx=nx, ny=ny,
                                        trigger=self.trigger, bc=self.bc)

    def as_dict(self) -> dict:
        """The setup as a JSON-ready dict.

        Returns:
            The fields, the trigger as a dict.
        """
        d = asdict(self)
        d["trigger"] = asdict(self.trigger)
        return d


@dataclass
class Trajectory:
    """Snapshots of one run at the setup's times, with the cumulative wall time to each.

    Attributes:
        states: the states at the snapshot times.
        seconds: the run's wall time up to each snapshot.
        n_steps: the time steps up to each snapshot.
    """

    states: list[State]
    seconds: list[float]
    n_steps: list[int]


@dataclass
class ConvergenceResult:
    """The outcome of :func:`convergence_study`.

    Attributes:
        studies: ``studies[(point, t, field)]``: one Study (every scheme) per point, time and
            field.
        summary: orders, smoothness indicators, reference and cost (JSON-ready).
    """

    studies: dict[tuple[str, float, str], Study]
    summary: dict


# --------------------------------------------------------------------------- pieces


def l1_error(u: np.ndarray, u_ref: np.ndarray, f: int) -> float:
    """The L1 error of a coarse field against the reference averaged onto its cells.

    Args:
        u: the coarse field.
        u_ref: the reference field.
        f: reference cells per coarse cell side.

    Returns:
        The mean over the coarse cells of ``|u - block_mean(u_ref, f)|``.
    """
    return float(np.mean(np.abs(u - block_mean(u_ref, f))))


def max_hx(h: np.ndarray, dx: float) -> float:
    """The steepness of the front: the largest ``|h_x|``.

    Args:
        h: the depth field.
        dx: the spacing.

    Returns:
        The largest x difference of neighbouring cells over ``dx``.
    """
    return float(np.max(np.abs(np.diff(h, axis=1)))) / dx


def run_trajectory(params: AvalancheParams, scheme: str, times: tuple[float, ...],
                   repeat_below_s: float = 0.0, repeats: int = 1) -> Trajectory:
    """Run from the trigger state through ``times`` (one Simulator.run landing on each).

    A run whose total time is below ``repeat_below_s`` is repeated and each time taken as the
    minimum over the runs: on a shared machine a short run's wall time is dominated by being
    descheduled. The runs are deterministic (checked bitwise).

    Args:
        params: the run's parameters.
        scheme: the scheme.
        times: the snapshot times.
        repeat_below_s: the total time below which a run is repeated.
        repeats: the runs in all of a repeated run.

    Returns:
        The :class:`Trajectory`, with the wall time and step count up to each time.

    Raises:
        RuntimeError: a repeated run differs.
    """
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
    """Run every scheme at every spacing and the reference, for each point.

    Args:
        setup: the study's setup (default: ``ConvergenceSetup()``).

    Returns:
        The :class:`ConvergenceResult`: the Studies (h and A per point and time) and the
        summary.
    """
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
    """Plain-text table of the observed order per point, time, scheme and field.

    The design order is in brackets, ``c`` is the reference-corrected fit for the reference's
    scheme; a time is "smooth" where ``max |h_x|`` of the finest grid is within
    :data:`SMOOTH_TOL` of the reference's, else "unresolved".

    Args:
        summary: the summary of a :class:`ConvergenceResult`.

    Returns:
        The table, one line per point, time and scheme.
    """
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
    """The study packed as the claims' evidence.

    Args:
        setup: the study's setup (default: ``ConvergenceSetup()``).

    Returns:
        ``{"work_precision": [Study.to_json(), ...], "orders": {...}, "note": "..."}``: one
        study per point, time and field (h, A); ``orders["point P, t = T, F"][scheme]`` the
        observed order (log-log slope over the spacings).
    """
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
        "even while smooth (measured; docs/howto/studies/convergence.md): the inflow ghost "
        "value A = 0 at x = -dx/2 is a first-order boundary term "
        "(with periodic x the corrected order of A is 2.00), and minmod clips h at its "
        "extrema. Run times are wall-clock in one numba thread on a shared machine (noisy); "
        f"this call took {sm['cpu_seconds']:.0f} s of CPU.")
    return {"work_precision": [st.to_json() for st in res.studies.values()],
            "orders": orders, "note": note}


def main(argv: list[str] | None = None) -> None:
    """Command line: ``python -m verification.studies.convergence [OUT.json]``.

    Runs the default study, prints the orders table and cost, and optionally writes the
    summary and the studies.

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).
    """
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
