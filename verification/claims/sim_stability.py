"""Simulation evidence for the stability diagram (Fig. 2) and the amplitude equation (Eqs. 11-12).

Both by time stepping the chute layer of Eq. 4, rho_t = rho_zz + rho (1 - rho)(rho - delta),
rho(-h) = 1, rho_z(0) = 0:

* ``stability-diagram``: at points of the (delta, h) plane, far from and near h_s (Eq. 8)
  and h_c (Eq. 7), a small and a large perturbation of rho = 1 are relaxed; the pair of
  outcomes names the region (the experiment is :mod:`verification.studies.stability`);
* ``amplitude-equation``: the amplitude A(t) projected from simulated profiles against the
  amplitude ODE of Eq. 12 from the same A(0), and the ODE's residual on relaxed flowing
  states against the terms the single-mode projection drops (:func:`harmonic_feedback`).

Every check is ``judge_*(measure_*())``. Criteria constants: ``ORDER_SLACK``,
``PROBE_MARGIN``, ``DISCRETISATION_FRACTION``, ``NEAR_TWO``, ``NEAR_TWO_A_MAX``,
``LAW_A_MAX``, ``AE_ACCURATE`` (and the study's ``SMALL_PROBE``, ``STATIC_TOL``,
``SETTLE_TOL``, ``RESOLVE_FRACTION``, ``BOUNDARY_OFFSET``). The runs, the criteria and their
history are described in the docs page ``docs/howto/criteria/sim_stability.md``.

Classes: :class:`SimDiagramMeasurement`, :class:`SaturatedRow`, :class:`Trajectory`,
:class:`AEMeasurement`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from numerics.avalanche.params import eq12_coefficients
from numerics.rho.scenes import Relaxation, chute_layer, layer_grid
from numerics.rho.steppers import BDF, integrate
from theory import stationary as th_stat

from ..registry import Outcome, falsifiers, supports
from ..studies.stability import (
    BOUNDARY_OFFSET,
    DIAGRAM_DELTAS,
    DIAGRAM_N,
    MAX_RUNS,
    RESOLVE_FRACTION,
    SETTLE_TOL,
    SMALL_PROBE,
    STATIC_TOL,
    T_RUN,
    RegionPoint,
    boundaries,
    classify,
    diagram_depths,
    exact_amplitude,
    settle,
    state_amplitude,
)
from ..studies.work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)

__all__ = ["SCHEME_ORDER", "ORDER_SLACK", "PROBE_MARGIN", "DISCRETISATION_FRACTION",
           "PROBE_HISTORY", "SATURATED_CASES", "AE_STUDY_NS", "NEAR_TWO", "NEAR_TWO_A_MAX",
           "LAW_A_MAX", "AE_ACCURATE", "error_at", "diagram_study_depth", "steady_study",
           "rho0_study", "SimDiagramMeasurement", "measure_sim_stability_diagram",
           "judge_sim_stability_diagram", "sim_stability_diagram", "ae_coefficients", "ae_rhs",
           "ae_fixed_points", "depth_for_rate", "harmonic_feedback", "SaturatedRow",
           "saturated_row", "Trajectory", "ae_window", "trajectory", "trajectory_cases",
           "amplitude_study", "AEMeasurement", "measure_sim_amplitude_equation",
           "judge_sim_amplitude_equation", "sim_amplitude_equation"]

# ------------------------------------------------------------------------------- criteria

SCHEME_ORDER = {"central": 2, "compact": 4}
#: observed orders of the work-precision studies must be within this of the design order
ORDER_SLACK = 0.2
#: the basin of rho = 1 is bounded by the threshold state's stable manifold, which crosses the
#: cos-mode direction only near A_thr: a factor 10 keeps the probe well inside
PROBE_MARGIN = 10.0
#: the discretisation must move the boundaries by less than this fraction of BOUNDARY_OFFSET
DISCRETISATION_FRACTION = 1e-2

_FS = "tests/test_falsify_sim_stability.py::"

#: a criterion changed after results were seen (recorded in the notes)
PROBE_HISTORY = (
    "Criterion history (issue 9): SMALL_PROBE was 0.01; with the points 2 % below h_c the "
    "threshold amplitude falls to 0.0123 (delta = 1.2), so 0.01 no longer lies safely inside "
    "rho = 1's basin and the probe became 1e-4 (PROBE_MARGIN checks it). With 0.01 the same "
    "near-boundary points gave the predicted regions (verdict confirmed as well).")


# ============================================================================ stability diagram
# (the sampled points and their classification by time stepping: verification.studies.stability)


def error_at(study: Study, method: str, resolution: float) -> float:
    """The error of ``method``'s run whose resolution is nearest (in log) to ``resolution``.

    Args:
        study: a work-precision study.
        method: the method's label in the study.
        resolution: the spacing wanted.

    Returns:
        That run's error.
    """
    runs = study.methods[method].runs
    return min(runs, key=lambda r: abs(math.log(r.resolution / resolution))).error


def diagram_study_depth(delta: float = 0.9, h_factor: float = 1.3) -> float:
    """The depth of the stability diagram's work-precision study: ``h_factor`` times h_s.

    Args:
        delta: the control parameter of Eq. 4.
        h_factor: the depth in units of h_s.

    Returns:
        The depth h.
    """
    return h_factor * boundaries(delta)[0]


def steady_study(claim_id: str, quantity: str, reference: str, delta: float, h: float,
                 error: Callable[[Relaxation, str, int], float], ns: Sequence[int],
                 tol: float) -> Study:
    """Work precision of a relaxed steady state, central and compact.

    For each scheme and n, relax from the large initial state until the last tenth changes rho
    by <= ``tol`` (settle), then ``error``. Each scheme's coarsest run is made once untimed
    first (first-call costs: operator assembly, factorisation caches), so the recorded times
    are those of the method.

    Args:
        claim_id: the claim the study belongs to.
        quantity: what is measured, for the report.
        reference: what it is compared against, for the report.
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        error: ``error(relaxation, scheme, n)``, the error of a relaxed state.
        ns: the grid sizes.
        tol: the settling tolerance.

    Returns:
        The :class:`verification.studies.work_precision.Study`.
    """
    st = Study(claim_id, quantity, reference)
    for scheme, order in SCHEME_ORDER.items():
        settle(delta, h, "large", ns[0], scheme, tol=tol)  # warm-up, not recorded
        for n in ns:
            st.add(f"{scheme} + SBDF2 (steady state)", order, h / n,
                   lambda n=n, scheme=scheme: error(
                       settle(delta, h, "large", n, scheme, tol=tol)[0], scheme, n))
    return st


def rho0_study(delta: float = 0.9, h_factor: float = 1.3,
               ns: Sequence[int] = (32, 64, 128, 256)) -> Study:
    """``|rho_0 - exact stationary rho_0|`` of the relaxed flowing state, central and compact.

    At (delta, ``h_factor`` h_s); settled to 1e-12 (the smallest error is ~2e-11).

    Args:
        delta: the control parameter of Eq. 4.
        h_factor: the depth in units of h_s.
        ns: the grid sizes.

    Returns:
        The work-precision study.
    """
    h = diagram_study_depth(delta, h_factor)
    ref = th_stat.stationary_rho0(h, delta)
    return steady_study("stability-diagram", f"rho_0 of the relaxed flowing state (delta = "
                        f"{delta}, h = {h_factor} h_s)", "theory.stationary.stationary_rho0 "
                        "(Eq. 8, exact)", delta, h,
                        lambda r, _s, _n: abs(r.rho0_final - ref), ns, tol=1e-12)


@dataclass(frozen=True)
class SimDiagramMeasurement:
    """What the stability-diagram check measured; the judgement reads only this.

    Attributes:
        points: the classified points (:class:`verification.studies.stability.RegionPoint`).
        orders: the work-precision orders, ``{method: (design, observed)}``.
        err_n: the compact rho_0 error at the points' n.
        n: the grid size of the points' runs.
        study: the work-precision study's JSON, for the report.
    """

    points: tuple[RegionPoint, ...]
    orders: dict[str, tuple[float, float]]
    err_n: float
    n: int
    study: dict = field(default_factory=dict)


def measure_sim_stability_diagram(deltas: Sequence[float] = DIAGRAM_DELTAS,
                                  n: int = DIAGRAM_N,
                                  study_ns: Sequence[int] = (32, 64, 128, 256)
                                  ) -> SimDiagramMeasurement:
    """Classify every point of the diagram and run the work-precision study.

    Args:
        deltas: the delta values of the sample.
        n: the grid size of the points' runs.
        study_ns: the grid sizes of the work-precision study.

    Returns:
        The :class:`SimDiagramMeasurement`.
    """
    pts = tuple(classify(d, hv, n) for d in deltas for hv in diagram_depths(d))
    study = rho0_study(ns=study_ns)
    err_n = error_at(study, "compact + SBDF2 (steady state)", diagram_study_depth() / n)
    return SimDiagramMeasurement(pts, study.orders(), err_n, n, study.to_json())


def judge_sim_stability_diagram(m: SimDiagramMeasurement) -> Outcome:
    """The verdict on the regions from the measurement alone.

    Refuted if a resolved point lies in another region than h_s and h_c predict; open if a
    point is not resolved or the orders, the probe margin or the discretisation fail their
    criteria; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    pts = m.points
    unresolved = [p for p in pts if not p.resolved]
    mism = [p for p in pts if p.resolved and p.predicted != p.observed]
    orders_ok = all(abs(o - dsg) <= ORDER_SLACK for dsg, o in m.orders.values())
    thr = [p.threshold_A for p in pts if math.isfinite(p.threshold_A)]
    min_thr = min(thr, default=math.inf)
    probe_ok = PROBE_MARGIN * SMALL_PROBE <= min_thr
    finite_c = [p for p in pts if math.isfinite(p.h_c)]
    hc_shift = max((p.hc_shift for p in finite_c), default=0.0)
    disc_lim = DISCRETISATION_FRACTION * BOUNDARY_OFFSET
    disc_ok = hc_shift <= disc_lim and m.err_n <= disc_lim
    if mism:
        verdict = "refuted"
    elif unresolved or not (orders_ok and probe_ok and disc_ok):
        verdict = "open"
    else:
        verdict = "confirmed"
    seen: dict[float, set[str]] = {}
    for p in pts:
        seen.setdefault(p.delta, set()).add(p.observed)
    near = [p for p in pts if p.margin <= BOUNDARY_OFFSET * (1 + 1e-9)]
    slow = max(pts, key=lambda p: max(p.small_mu, p.large_mu))
    worst = max(pts, key=lambda p: max(p.small_dist, p.large_dist))
    runs = max(pts, key=lambda p: max(p.small_runs, p.large_runs))
    seen_txt = "; ".join(f"{k:g}: " + ", ".join(sorted(v)) for k, v in seen.items())
    reasons = []
    if unresolved:
        reasons.append(f"{len(unresolved)} point(s) not resolved (e.g. delta = "
                       f"{unresolved[0].delta:g}, h = {unresolved[0].h:.4g}: distance bounds "
                       f"{unresolved[0].small_dist:.1e}, {unresolved[0].large_dist:.1e})")
    if not probe_ok:
        reasons.append(f"the probe {SMALL_PROBE:g} is not {PROBE_MARGIN:g} times below the "
                       f"smallest threshold amplitude {min_thr:.3g}")
    if not orders_ok:
        reasons.append("the work-precision orders miss their design orders")
    if not disc_ok:
        reasons.append(f"the discretisation moves the boundaries by more than {disc_lim:.0e}")
    note = (
        (("Not judged: " + "; ".join(reasons) + ". ") if verdict == "open" else "")
        + f"Time stepping (compact n = {m.n}, SBDF2) at {len(pts)} points, {len(near)} of them "
        f"within {100 * BOUNDARY_OFFSET:g} % of h_s or h_c: a small probe rho = 1 - "
        f"{SMALL_PROBE:g} cos(pi z/2h) tests whether rho = 1 survives, relax's large initial "
        "state whether a flowing state attracts; each run is continued (up to "
        f"{MAX_RUNS} x {T_RUN:g}) until its last tenth changes rho by <= {SETTLE_TOL:.0e}. "
        f"{len(pts) - len(mism) - len(unresolved)}/{len(pts)} points fall in the region h_s "
        "and h_c of theory predict"
        + ("; mismatches: " + ", ".join(f"delta = {p.delta:g}, h = {p.h:.4g} (predicted "
                                        f"{p.predicted}, found {p.observed})" for p in mism)
           if mism else "")
        + ". Slow dynamics: the slowest final-state rate is "
        f"{max(slow.small_mu, slow.large_mu):.2e} (delta = {slow.delta:g}, h = {slow.h:.4g}, "
        f"margin {100 * slow.margin:.1f} %); the "
        f"largest distance bound left by a settled run is "
        f"{max(worst.small_dist, worst.large_dist):.1e} (delta = {worst.delta:g}, h = "
        f"{worst.h:.4g}) against {RESOLVE_FRACTION * STATIC_TOL:.0e}; the most runs needed: "
        f"{max(runs.small_runs, runs.large_runs)} (delta = {runs.delta:g}, h = {runs.h:.4g}). "
        f"Discretisation at n = {m.n}: rho_0 errs by {m.err_n:.1e}, the discrete neutral curve "
        f"sits {hc_shift:.1e} (relative) from h_c; the probe is {min_thr / SMALL_PROBE:.3g} "
        f"times below the smallest threshold amplitude ({min_thr:.3g}). Regions seen: "
        f"{seen_txt}. Work precision: rho_0 of the relaxed flowing state at delta = 0.9, "
        "h = 1.3 h_s against the exact stationary rho_0; observed "
        + ", ".join(f"{k} {o:.2f} (design {dsg:g})" for k, (dsg, o) in m.orders.items())
        + "; SBDF2's fixed point is the discrete steady state, so no temporal error enters. "
        + PROBE_HISTORY)
    return Outcome(
        verdict,
        expected="regions from h_s (Eq. 8) and h_c (Eq. 7): static only / bistable / flow only",
        measured={"mismatches": len(mism), "unresolved": len(unresolved), "points": len(pts),
                  "points within 2 % of a boundary": len(near),
                  "min margin": min(p.margin for p in pts),
                  "regions seen per delta": {f"{k:g}": sorted(v) for k, v in seen.items()},
                  "orders (design, observed)": {k: list(v) for k, v in m.orders.items()}},
        error=float(len(mism)), tolerance=0.0,  # one resolved point in the wrong region refutes
        note=note,
        evidence={"points": [asdict(p) | {"resolved": p.resolved} for p in pts],
                  "work_precision": m.study})


@supports("stability-diagram", "simulation")
def sim_stability_diagram(deltas: Sequence[float] = DIAGRAM_DELTAS, n: int = DIAGRAM_N,
                          study_ns: Sequence[int] = (32, 64, 128, 256)) -> Outcome:
    """Regions of Fig. 2 by time stepping, against h_s and h_c of theory.

    Args:
        deltas: the delta values of the sample.
        n: the grid size of the points' runs.
        study_ns: the grid sizes of the work-precision study.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_stability_diagram(measure_sim_stability_diagram(deltas, n, study_ns))


falsifiers("stability-diagram", {
    _FS + "test_sim_diagram_today_confirmed": "confirmed",
    _FS + "test_sim_diagram_wrong_region_near_hc_refuted": "refuted",
    _FS + "test_sim_diagram_run_stopped_in_bottleneck_open": "open",
    _FS + "test_sim_diagram_probe_too_large_open": "open",
    _FS + "test_sim_diagram_orders_off_open": "open",
})


# ============================================================================ amplitude equation


def ae_coefficients(delta: float, h: float) -> tuple[float, float, float]:
    """(lambda(h), b, c) of Eq. 12: A_t = lambda A + b A^2 - c A^3 (uniform A).

    Derived by :mod:`theory.amplitude` (:func:`numerics.avalanche.params.eq12_coefficients`).

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.

    Returns:
        The tuple ``(lambda, b, c)``.
    """
    co = eq12_coefficients()
    delta, h = float(delta), float(h)
    return co.lambda_(h, delta), co.quadratic(delta), co.cubic


def ae_rhs(delta: float, h: float, A):
    """The right-hand side of the amplitude ODE, lambda A + b A^2 - c A^3.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        A: the amplitude (a number or an array).

    Returns:
        A_t at ``A``.
    """
    lam, b, c = ae_coefficients(delta, h)
    return lam * A + b * A**2 - c * A**3


def ae_fixed_points(delta: float, h: float) -> tuple[float, float]:
    """``(A_-, A_+)``: the AE's threshold and flowing amplitudes.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.

    Returns:
        The two amplitudes, nan where they do not exist.
    """
    lam, b, c = ae_coefficients(delta, h)
    disc = b * b + 4 * c * lam
    if disc < 0:
        return math.nan, math.nan
    lo, hi = (b - math.sqrt(disc)) / (2 * c), (b + math.sqrt(disc)) / (2 * c)
    return (lo if lo > 0 else math.nan), hi


def depth_for_rate(delta: float, lam: float) -> float:
    """The depth h with lambda(h) = delta - 1 - pi^2/(4 h^2) = ``lam``.

    Args:
        delta: the control parameter of Eq. 4.
        lam: the growth rate wanted.

    Returns:
        The depth h.

    Raises:
        ValueError: where no depth has that rate.
    """
    return eq12_coefficients().depth_for_rate(float(delta), float(lam))


def _harmonic_sums(kmax: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """n = 2m + 1 and a_m of :func:`harmonic_feedback` for m = 1..kmax (the sum's tail is
    O(kmax^-9))."""
    m = np.arange(1, kmax + 1)
    nn = 2 * m + 1
    a = 8.0 * (-1.0) ** (m + 1) / (np.pi * nn * (nn**2 - 4))
    return nn, a


def harmonic_feedback(delta: float, h: float, A: float) -> float:
    """The leading terms of A_t that the single-mode projection of Eq. 11 drops.

    With u = 1 - rho = A cos(kz) + v, k = pi/2h, v orthogonal to cos(kz), Eq. 4 reads
    u_t = u_zz + (delta - 1) u + (2 - delta) u^2 - u^3 and its projection is exactly
    A_t = lambda A + b A^2 - c A^3 + P[2 (2 - delta) A cos v - 3 A^2 cos^2 v + O(v^2)].
    The harmonics cos(n k z), n = 2m + 1 = 3, 5, ..., are slaved: with cos^2 = sum_m>=0
    a_m cos(n k z), a_m = 8 (-1)^(m+1) / (pi n (n^2 - 4)) (a_0 = b/(2 - delta) = 8/3pi), and
    cos^3 = (3 cos + cos 3kz)/4, at steady state v_m = [(2 - delta) A^2 a_m - (A^3/4) [m = 1]]
    / D_m, D_m = (n^2 - 1) k^2 - lambda (m >= 1). Feeding v back gives
    2 (2 - delta)^2 A^3 sum_m>=1 a_m^2 / D_m - (5/4)(2 - delta) a_1 A^4 / D_1
    + 3 A^5 / (16 D_1),
    i.e. O((2 - delta)^2 A^3) + O((2 - delta) A^4) + O(A^5): the terms the paper's assumption
    (2 - delta) A^2 ~ A^3 makes higher order. Omitted: O((2 - delta)^3 A^4, (2 - delta)^2 A^5,
    (2 - delta) A^6, A^7) (v^2 terms and the next harmonics' feedback), relative O(A^2,
    (2 - delta) A) to those kept.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        A: the amplitude.

    Returns:
        The sum of the three terms.
    """
    lam, _, _ = ae_coefficients(delta, h)
    k2 = (math.pi / (2 * h)) ** 2
    nn, a = _harmonic_sums()
    D = (nn**2 - 1) * k2 - lam
    s = 2.0 - delta
    return float(2 * s * s * A**3 * np.sum(a * a / D) - 1.25 * s * a[0] * A**4 / D[0]
                 + 3.0 * A**5 / (16.0 * D[0]))


@dataclass(frozen=True)
class SaturatedRow:
    """The relaxed flowing state at (delta, h) against the AE.

    Attributes:
        delta: the control parameter of Eq. 4.
        lam: the growth rate lambda(h).
        h: the layer depth.
        A_sim: the state's projected amplitude.
        A_ae: the AE's flowing fixed point A_+.
        rel_error: ``(A_ae - A_sim) / A_sim``.
        residual: the AE's right-hand side at A_sim (zero if the AE were exact).
        predicted: minus :func:`harmonic_feedback` (what the residual should be).
        law_error: ``|residual - predicted| / |predicted|``.
        law_bound: the omitted orders A^2 + (2 - delta) A.
    """

    delta: float
    lam: float
    h: float
    A_sim: float
    A_ae: float
    rel_error: float
    residual: float
    predicted: float
    law_error: float
    law_bound: float


def saturated_row(delta: float, lam: float, n: int = 64, scheme: str = "compact"
                  ) -> SaturatedRow:
    """Relax the flowing state at (delta, lambda) and set it against the AE.

    Args:
        delta: the control parameter of Eq. 4.
        lam: the growth rate lambda(h) that sets the depth.
        n: the grid size.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        The :class:`SaturatedRow`.
    """
    h = depth_for_rate(delta, lam)
    r, _ = settle(delta, h, "large", n, scheme, tol=1e-12)
    A = state_amplitude(chute_layer(delta, h, n, scheme), r.run.u[-1], h)
    _, A_ae = ae_fixed_points(delta, h)
    res = float(ae_rhs(delta, h, A))
    pred = -harmonic_feedback(delta, h, A)
    return SaturatedRow(delta, lam, h, A, A_ae, (A_ae - A) / A, res, pred,
                        abs(res - pred) / abs(pred), A * A + abs(2 - delta) * A)


SATURATED_CASES = ((2.0, 0.02), (1.95, 0.02), (1.9, 0.02), (1.8, 0.02), (1.6, 0.02),
                   (1.5, 0.02), (1.35, 0.02), (1.2, 0.02), (2.0, 0.2), (2.0, 0.5))


@dataclass(frozen=True)
class Trajectory:
    """A(t) of a chute-layer run against the AE from the same A(0).

    Attributes:
        label: the case's name.
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        lam: the growth rate lambda(h).
        A0: the initial amplitude.
        t_end: the window run with BDF (until the AE is 90 % saturated or 3 e-folds decayed,
            times 1.2); then the state is relaxed (SBDF2) to its steady state.
        level: the amplitude whose crossing times are compared (half of A_final_sim for
            growth, A(0)/e^2 for decay).
        t_sim: the simulation's crossing time.
        t_ae: the AE's crossing time.
        t_rel_error: ``(t_ae - t_sim) / t_sim``.
        fate_sim: ``"flow"`` or ``"static"``, the simulation's steady state.
        fate_ae: the same for the AE.
        max_dev: ``max |A_sim - A_ae|`` over the window, relative to ``max A_sim``.
        A_final_sim: the simulation's final amplitude.
        A_final_ae: the AE's limit.
        final_rel_error: ``(A_final_ae - A_final_sim) / A_final_sim`` (nan for decay).
        wall_s: the BDF run's wall time.
    """

    label: str
    delta: float
    h: float
    lam: float
    A0: float
    t_end: float
    level: float
    t_sim: float
    t_ae: float
    t_rel_error: float
    fate_sim: str
    fate_ae: str
    max_dev: float
    A_final_sim: float
    A_final_ae: float
    final_rel_error: float
    wall_s: float


def _crossing(problem, run, A: np.ndarray, level: float, h: float, stepper) -> float:
    """First time A crosses ``level`` (inf if it does not): the bracketing save interval is
    rerun with 33 saves and a cubic spline of log A solved there (41 or 81 coarse saves change
    the time by 5e-8 relative: spline and restart errors are below 1e-7)."""
    hits = np.flatnonzero((A[:-1] - level) * (A[1:] - level) <= 0)
    if hits.size == 0:
        return math.inf
    k = int(hits[0])
    ts = np.linspace(run.t[k], run.t[k + 1], 33)
    fine = integrate(problem, run.u[k], (ts[0], ts[-1]), stepper, save_at=ts)
    logA = np.log([state_amplitude(problem, u, h) for u in fine.u])
    return float(brentq(CubicSpline(ts, logA - math.log(level)), ts[0], ts[-1], xtol=1e-12))


def _solve_ae(delta: float, h: float, A0: float, t_end: float, t_eval=None, events=None):
    return solve_ivp(lambda _t, y: ae_rhs(delta, h, y), (0.0, t_end), [A0], method="DOP853",
                     rtol=1e-12, atol=1e-15, t_eval=t_eval, events=events)


def ae_window(delta: float, h: float, A0: float, t_max: float = 1e5) -> float:
    """1.2 times the AE's time to 90 % of its flowing amplitude A_+ or to A0 e^-3.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        A0: the initial amplitude.
        t_max: the longest time integrated.

    Returns:
        The window's length.

    Raises:
        RuntimeError: where the AE neither saturates nor decays by ``t_max``.
    """
    _, a_plus = ae_fixed_points(delta, h)

    def up(_t, y):
        return y[0] - 0.9 * a_plus if math.isfinite(a_plus) else 1.0

    def down(_t, y):
        return y[0] - A0 * math.exp(-3.0)

    up.terminal = down.terminal = True
    sol = _solve_ae(delta, h, A0, t_max, events=[up, down])
    hits = [t[0] for t in sol.t_events if t.size]
    if not hits:
        raise RuntimeError(f"the AE at delta = {delta}, h = {h} from A0 = {A0} neither "
                           f"saturates nor decays by t = {t_max}")
    return 1.2 * min(hits)


def trajectory(label: str, delta: float, h: float, A0: float, t_end: float | None = None,
               n: int = 64, scheme: str = "compact", rtol: float = 1e-10,
               saves: int = 41) -> Trajectory:
    """Run rho = 1 - A0 cos(pi z/2h) over the window, relax the end, integrate the AE from A(0).

    The window is run with BDF; the steady end is relaxed by SBDF2, not BDF (near a steady
    state scipy's BDF with the dense compact Jacobian takes ~100 times more steps than with the
    central one).

    Args:
        label: the case's name.
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        A0: the initial amplitude.
        t_end: the window (None: :func:`ae_window`).
        n: the grid size.
        scheme: ``"central"`` or ``"compact"``.
        rtol: BDF's relative (and absolute) tolerance.
        saves: states saved over the window.

    Returns:
        The :class:`Trajectory`.
    """
    problem = chute_layer(delta, h, n, scheme)
    z = layer_grid(problem).x
    u0 = 1.0 - A0 * np.cos(np.pi * z / (2 * h))
    t_end = ae_window(delta, h, A0) if t_end is None else float(t_end)
    stepper = BDF(rtol=rtol, atol=rtol)  # |u| ~ 1: atol = rtol (a smaller one adds no digits)
    run = integrate(problem, u0, (0.0, t_end), stepper, save_at=np.linspace(0, t_end, saves))
    A = np.array([state_amplitude(problem, u, h) for u in run.u])
    final, _ = settle(delta, h, run.u[-1], n, scheme)
    A_fin = state_amplitude(problem, final.run.u[-1], h)
    grows = A_fin > A[0]
    level = 0.5 * A_fin if grows else A[0] * math.exp(-2.0)
    t_sim = _crossing(problem, run, A, level, h, stepper)

    def event(_t, y):
        return y[0] - level

    ae = _solve_ae(delta, h, float(A[0]), t_end, t_eval=run.t, events=event)
    t_ae = float(ae.t_events[0][0]) if ae.t_events[0].size else math.inf
    a_plus = ae_fixed_points(delta, h)[1]
    A_fin_ae = float(_solve_ae(delta, h, float(ae.y[0][-1]), 1e5).y[0][-1])
    fate = {True: "flow", False: "static"}
    rel_fin = (A_fin_ae - A_fin) / A_fin if grows else math.nan
    return Trajectory(label, delta, h, ae_coefficients(delta, h)[0], A0, t_end, level, t_sim,
                      t_ae, (t_ae - t_sim) / t_sim, fate[A_fin > STATIC_TOL],
                      fate[A_fin_ae > STATIC_TOL and abs(A_fin_ae - a_plus) < 1e-6],
                      float(np.max(np.abs(A - ae.y[0])) / np.max(A)), A_fin, A_fin_ae,
                      rel_fin, run.wall_s)


def trajectory_cases() -> list[tuple[str, float, float, float]]:
    """The trajectory cases (label, delta, h, A0).

    At delta = 1.9 and 1.5: h above h_c (lambda = 0.02), below it (lambda = -0.01), and in the
    middle of the bistable band from 5 % above and below the exact threshold state's amplitude
    (theory, Eq. 8's upper branch).

    Returns:
        The list of ``(label, delta, h, A0)``.
    """
    out = []
    for d in (1.9, 1.5):
        hs, hc = boundaries(d)
        out.append((f"delta={d} above h_c (lambda=+0.02)", d, depth_for_rate(d, 0.02), 0.01))
        out.append((f"delta={d} below h_c (lambda=-0.01)", d, depth_for_rate(d, -0.01), 0.01))
        hm = 0.5 * (hs + hc)
        a_thr = exact_amplitude(hm, d, "threshold")
        for f_, tag in ((1.05, "above"), (0.95, "below")):
            out.append((f"delta={d} bistable band, A0 5% {tag} threshold", d, hm, f_ * a_thr))
    return out


AE_STUDY_NS = (16, 32, 64, 128)


def amplitude_study(delta: float = 1.9, lam: float = 0.02,
                    ns: Sequence[int] = AE_STUDY_NS) -> Study:
    """``|A - A_exact|`` of the relaxed flowing state's projected amplitude, central and compact.

    A_exact from the exact stationary profile (theory, Gauss-Legendre). Settled to 1e-11 (the
    distance left is ~3 % of the smallest error); not n = 256, where round-off amplified by the
    slow decay keeps the relaxed compact state ~1e-10 from the discrete steady state.

    Args:
        delta: the control parameter of Eq. 4.
        lam: the growth rate lambda(h) that sets the depth.
        ns: the grid sizes.

    Returns:
        The work-precision study.
    """
    h = depth_for_rate(delta, lam)
    ref = exact_amplitude(h, delta)

    def error(r: Relaxation, scheme: str, n: int) -> float:
        return abs(state_amplitude(chute_layer(delta, h, n, scheme), r.run.u[-1], h) - ref)

    return steady_study("amplitude-equation", f"projected amplitude A of the flowing state "
                        f"(delta = {delta}, lambda(h) = {lam})",
                        "exact stationary profile (Eq. 8) projected", delta, h, error, ns,
                        tol=1e-11)


NEAR_TWO = 1.9  # "delta near 2" in the verdict: delta >= 1.9
NEAR_TWO_A_MAX = 0.25  # "small A": saturated rows judged near delta = 2 have A_sim <= this
LAW_A_MAX = 0.5  # the harmonic-feedback law is judged on rows with A_sim <= this
AE_ACCURATE = 1e-3  # relative error at which we call the AE accurate


@dataclass(frozen=True)
class AEMeasurement:
    """What the amplitude-equation check measured; the judgement reads only this.

    Attributes:
        rows: the saturated rows (:class:`SaturatedRow`).
        trajectories: the trajectories (:class:`Trajectory`).
        orders: the work-precision orders, ``{method: (design, observed)}``.
        err_n: the compact error of A at the rows' n.
        n: the grid size of the rows and trajectories.
        temporal: BDF's temporal error estimate, or None.
        dropped: the coefficients of the dropped terms over k^2 at lambda = 0
            (:func:`harmonic_feedback`): 2 sum a_m^2/(n^2 - 1), (5/4) a_1/8, 3/(16 8).
        study: the work-precision study's JSON, for the report.
    """

    rows: tuple[SaturatedRow, ...]
    trajectories: tuple[Trajectory, ...]
    orders: dict[str, tuple[float, float]]
    err_n: float
    n: int
    temporal: dict | None
    dropped: tuple[float, float, float]
    study: dict = field(default_factory=dict)


def measure_sim_amplitude_equation(saturated: Sequence[tuple[float, float]] = SATURATED_CASES,
                                   trajectories: Sequence[tuple] | None = None, n: int = 64,
                                   study_ns: Sequence[int] = AE_STUDY_NS,
                                   temporal_check: bool = True) -> AEMeasurement:
    """Run the saturated rows, the trajectories and the work-precision study.

    Args:
        saturated: the (delta, lambda) of the saturated rows.
        trajectories: the trajectory cases (None: :func:`trajectory_cases`).
        n: the grid size.
        study_ns: the grid sizes of the work-precision study.
        temporal_check: rerun the first trajectory at rtol 1e-9 to estimate BDF's error.

    Returns:
        The :class:`AEMeasurement`.
    """
    rows = tuple(saturated_row(d, lam, n) for d, lam in saturated)
    cases = trajectory_cases() if trajectories is None else list(trajectories)
    trs = tuple(trajectory(*c, n=n) for c in cases)
    study = amplitude_study(ns=study_ns)
    temporal = None
    if temporal_check and trs:  # BDF's temporal error: rerun the first case at rtol 1e-9
        loose = trajectory(*cases[0], n=n, rtol=1e-9)
        temporal = {"case": cases[0][0],
                    "t_sim change, rtol 1e-9 vs 1e-10 (relative)":
                        abs(loose.t_sim - trs[0].t_sim) / trs[0].t_sim,
                    "max_dev change": abs(loose.max_dev - trs[0].max_dev)}
    nn, a = _harmonic_sums()
    dropped = (float(2 * np.sum(a * a / (nn**2 - 1))), float(1.25 * a[0] / 8), 3 / 128)
    err_n = error_at(study, "compact + SBDF2 (steady state)", depth_for_rate(1.9, 0.02) / n)
    return AEMeasurement(rows, trs, study.orders(), err_n, n, temporal, dropped,
                         study.to_json())


def _nanmax(xs) -> float:
    xs = [abs(x) for x in xs if not math.isnan(x)]
    return max(xs) if xs else 0.0


def judge_sim_amplitude_equation(m: AEMeasurement) -> Outcome:
    """The verdict on the AE from the measurement alone.

    Refuted if the AE is not accurate (``AE_ACCURATE``) near delta = 2; refined if the residual
    breaks the harmonic-feedback law, a fate differs or the error is not monotone in delta;
    open if the orders are off; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        ValueError: where no row or trajectory has delta >= ``NEAR_TWO``.
    """
    rows, trs = m.rows, m.trajectories
    near = [r for r in rows if r.delta >= NEAR_TWO and r.A_sim <= NEAR_TWO_A_MAX]
    near_t = [t for t in trs if t.delta >= NEAR_TWO]
    if not (near or near_t):
        raise ValueError(f"no saturated row or trajectory with delta >= {NEAR_TWO}: the "
                         "accuracy near delta = 2 is not measured")
    errs = {f"saturated A, delta = {r.delta:g}, lambda = {r.lam:g}": abs(r.rel_error)
            for r in near}
    for t in near_t:
        errs[f"{t.label}: crossing time"] = abs(t.t_rel_error)
        errs[f"{t.label}: max |A_sim - A_ae|/max A"] = t.max_dev
        if not math.isnan(t.final_rel_error):
            errs[f"{t.label}: final A"] = abs(t.final_rel_error)
    worst_near = max(errs, key=errs.get)
    near_err = errs[worst_near]
    near_ok = near_err <= AE_ACCURATE
    small = [r for r in rows if r.A_sim <= LAW_A_MAX]
    law_bad = [r for r in small if not r.law_error <= r.law_bound]
    fate_bad = [t for t in trs if t.fate_sim != t.fate_ae]
    lam_rows = sorted((r for r in rows if r.lam == rows[0].lam), key=lambda r: -r.delta)
    monotone = all(abs(a.rel_error) <= abs(b.rel_error)
                   for a, b in zip(lam_rows, lam_rows[1:], strict=False))
    orders_ok = all(abs(o - dsg) <= ORDER_SLACK for dsg, o in m.orders.values())
    # inaccurate near delta = 2 contradicts the claim; a different error law, a wrong fate or a
    # non-monotone error narrows it; an unjustified error estimate (orders off) leaves it open
    if not near_ok:
        verdict = "refuted"
    elif law_bad or fate_bad or not monotone:
        verdict = "refined"
    else:
        verdict = "confirmed" if orders_ok else "open"
    worst = max(rows, key=lambda r: abs(r.rel_error)) if rows else None
    bits = [f"delta = {r.delta:g}, lambda = {r.lam:g}, A = {r.A_sim:.3f}: {r.rel_error:+.1e} "
            f"(law within {100 * r.law_error:.1f} %)" for r in rows]
    orders = ", ".join(f"{k} {o:.2f} (design {dsg:g})" for k, (dsg, o) in m.orders.items())
    dt_err = (f"{m.temporal['t_sim change, rtol 1e-9 vs 1e-10 (relative)']:.0e} relative in the "
              "crossing time from rtol 1e-9 to 1e-10" if m.temporal else "not estimated")
    traj = "; ".join(f"{t.label}: fate {t.fate_sim} (AE: {t.fate_ae}), crossing time "
                     f"{t.t_rel_error:+.1e}, max deviation {t.max_dev:.1e}" for t in trs)
    note = (
        f"A(t) projected from compact-grid simulations of the chute layer (n = {m.n}; spatial "
        f"error of A ~ {m.err_n:.0e} from the work-precision study; BDF at rtol 1e-10, change "
        f"{dt_err}) against the AE integrated from the same A(0). Saturated amplitude of the "
        "relaxed flowing state vs the AE's fixed point A_+ (relative error A_ae/A_sim - 1): "
        + "; ".join(bits) + ". The AE's residual on these states against the predicted "
        "harmonic feedback 2 (2 - delta)^2 A^3 sum a_m^2/D_m - (5/4)(2 - delta) a_1 A^4/D_1 + "
        "3 A^5/(16 D_1) (see harmonic_feedback): "
        + (f"within its omitted orders A^2 + (2 - delta) A for every A <= {LAW_A_MAX:g}"
           if not law_bad else "NOT within its omitted orders at " + ", ".join(
               f"delta = {r.delta:g}, lambda = {r.lam:g}" for r in law_bad))
        + f" (dropped coefficients over k^2: {m.dropped[0]:.2g}, {m.dropped[1]:.2g}, "
        f"{m.dropped[2]:.2g}). Near delta = 2 (delta >= {NEAR_TWO:g}, A <= {NEAR_TWO_A_MAX:g}) "
        f"the largest relative error is {near_err:.1e} ({worst_near}) against {AE_ACCURATE:.0e}"
        + (", so the AE is accurate there" if near_ok else ": the AE is NOT accurate there")
        + "; along lambda = " + (f"{rows[0].lam:g}" if rows else "-") + " the error "
        + ("grows monotonically as delta leaves 2" if monotone else
           "does NOT grow monotonically as delta leaves 2")
        + (f" (worst: delta = {worst.delta:g}, lambda = {worst.lam:g}, "
           f"{100 * abs(worst.rel_error):.1f} %)" if worst else "")
        + ". Trajectories: " + traj + ". "
        + ("Every fate is the AE's. " if not fate_bad else
           "Fates differ from the AE's: " + ", ".join(t.label for t in fate_bad) + ". ")
        + f"Work precision of the projected amplitude: observed {orders}"
        + ("" if orders_ok else f" (NOT within {ORDER_SLACK} of design: the error estimate is "
           "not justified, so the check is not judged)") + ".")
    return Outcome(
        verdict,
        expected="AE accurate for delta ~ 2 and small A; error O((2-delta)^2 A^3) otherwise",
        measured={"saturated rel. error by (delta, lambda)": {
            f"{r.delta:g}, {r.lam:g}": r.rel_error for r in rows},
            "trajectory t_rel_error": {t.label: t.t_rel_error for t in trs},
            f"law agrees (A <= {LAW_A_MAX:g})": not law_bad, "fates agree": not fate_bad,
            "accurate near delta = 2": near_ok, "error grows away from 2": monotone,
            "worst error near delta = 2": {worst_near: near_err}},
        error=near_err, tolerance=AE_ACCURATE, note=note,
        evidence={"saturated": [asdict(r) for r in rows],
                  "trajectories": [asdict(t) for t in trs],
                  "temporal_error_estimate": m.temporal,
                  "work_precision": m.study})


@supports("amplitude-equation", "simulation")
def sim_amplitude_equation(saturated: Sequence[tuple[float, float]] = SATURATED_CASES,
                           trajectories: Sequence[tuple] | None = None, n: int = 64,
                           study_ns: Sequence[int] = AE_STUDY_NS,
                           temporal_check: bool = True) -> Outcome:
    """The AE (Eq. 12) against projected simulations: where it holds and how it fails.

    Args:
        saturated: the (delta, lambda) of the saturated rows.
        trajectories: the trajectory cases (None: :func:`trajectory_cases`).
        n: the grid size.
        study_ns: the grid sizes of the work-precision study.
        temporal_check: estimate BDF's temporal error by a rerun.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_amplitude_equation(measure_sim_amplitude_equation(
        saturated, trajectories, n, study_ns, temporal_check))


falsifiers("amplitude-equation", {
    _FS + "test_sim_ae_today_confirmed": "confirmed",
    _FS + "test_sim_ae_inaccurate_near_two_refuted": "refuted",
    _FS + "test_sim_ae_wrong_fate_refined": "refined",
    _FS + "test_sim_ae_error_law_broken_refined": "refined",
    _FS + "test_sim_ae_orders_off_open": "open",
})
