"""Simulation evidence for the front speed, the neutral curve (Eq. 7), h_s (Eq. 8), the branches.

It supports the claims ``front-speed``, ``neutral-curve``, ``hs-integral``,
``stationary-unique`` and ``hs-large-delta`` from the finite-difference simulators of Eq. 4
in :mod:`numerics`: each study runs the second-order central and the fourth-order compact
schemes at four or more resolutions and records error against run time
(:mod:`verification.studies.work_precision`).

Every check is ``judge_*(measure_*())``. Where a simulated number is compared with a
formula, the tolerance is the simulation's own error estimate: the runs must first
self-converge at the scheme's design order (:func:`self_order`); then the formula passes if
the finest run lies within ``RICHARDSON_SAFETY`` times its Richardson estimate
(:func:`richardson_estimate`) plus the measurement's floor. A simulation that does not
converge at its design order gives ``open``, never a verdict. Criteria constants:
``ORDER_TOL``, ``RICHARDSON_SAFETY``, ``FRONT_FLOOR``, ``EIG_FLOOR``, ``HC_FLOOR``,
``FOLD_FLOOR``, ``BAND_MIN_WIDTH``, ``MEETS_FLOOR``, ``SHAPE_ORDER_MIN`` (and the sampled
values beside them). The runs, the criteria and their history are described in the docs
page ``docs/howto/criteria/sim_fronts_and_folds.md``.

Classes: :class:`FrontSimMeasurement`, :class:`NeutralSimMeasurement`,
:class:`FoldSimMeasurement`, :class:`BranchSimMeasurement`,
:class:`LargeDeltaSimMeasurement`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

import theory
from numerics.rho import continuation as cont
from numerics.rho import scenes as rhoeq
from numerics.rho.grids import Grid1D, dirichlet, neumann
from numerics.rho.stencils import central_laplacian, compact_laplacian
from numerics.rho.steppers import RK4, integrate, rho_equation
from numerics.support import loglog_slope, off_design

from ..registry import Outcome, falsifiers, supports
from ..studies.fronts import outside_range
from ..studies.work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)

__all__ = [
    "SCHEMES", "ORDER_TOL", "RICHARDSON_SAFETY", "FRONT_FLOOR", "EIG_FLOOR", "HC_FLOOR",
    "NEUTRAL_RATE_CASES", "NEUTRAL_HC_DELTAS", "NEUTRAL_NS", "FOLD_FLOOR", "BRANCH_DELTAS",
    "DEPTH_FACTORS", "BAND_MIN_WIDTH", "BRANCH_N", "LARGE_DELTAS", "LARGE_NS", "MEETS_FLOOR",
    "SHAPE_ORDER_MIN", "SHAPE_POINTS", "HISTORY",
    "self_order", "richardson_estimate", "paper_front_speed", "front_speed_study",
    "FrontSimMeasurement", "measure_front_sim", "simulate_front_speed", "judge_front_sim",
    "paper_growth_rate", "paper_neutral_curve", "discrete_top_mode", "neutral_study",
    "time_stepped_rate", "NeutralSimMeasurement", "measure_neutral_sim",
    "simulate_neutral_curve", "judge_neutral_sim", "fold_study", "hs_by_time_stepping",
    "FoldSimMeasurement", "measure_fold_sim", "simulate_hs", "judge_fold_sim",
    "branch_summary", "count_states", "threshold_study", "BranchSimMeasurement",
    "measure_branch_sim", "simulate_branches", "judge_branch_sim", "meets_static_study",
    "LargeDeltaSimMeasurement", "measure_large_delta_sim", "simulate_large_delta",
    "judge_large_delta_sim",
]

SCHEMES = {"central": (central_laplacian, 2), "compact": (compact_laplacian, 4)}

# --------------------------------------------------------------------------- criteria
# (fixed before the runs; each with the error estimate it rests on)

#: observed vs design order -- the least-squares / three-grid orders of these studies stay
#: within 0.1 of design in the asymptotic range (tests/test_continuation.py); 0.2 tolerates
#: the compact closures' dzeta^5 term on the coarser grids
ORDER_TOL = 0.2
#: Richardson's estimate of the finest run's error, with observed orders within ORDER_TOL of
#: design and refinement ratios ~1.4, is within a factor (r^(p+0.2) - 1)/(r^p - 1) < 1.3 of
#: the true error; 3 leaves room for the pre-asymptotic remainder
RICHARDSON_SAFETY = 3.0
#: front speed -- fit floor on V (transient exp(-min(delta, 1 - delta) t_end/2) ~ 1.5e-8 at
#: delta = 0.3, t_end = 120; RK4 at its stability limit O(dt^4) ~ 1e-9)
FRONT_FLOOR = 1.5e-8
#: neutral curve -- round-off floor of the discrete top eigenvalue (eps times the norm of the
#: n = 48 compact operator, ~1e5 at h = 0.5) and of its root h_c (relative; brentq xtol 1e-13)
EIG_FLOOR = 1e-10
HC_FLOOR = 1e-10
#: neutral-curve sample -- (delta, h) for the growth rates, deltas for h_c, compact grids
NEUTRAL_RATE_CASES = ((1.2, 3.0), (1.2, 4.0), (1.5, 2.0), (0.8, 3.0), (5.0, 0.5))
NEUTRAL_HC_DELTAS = (1.2, 1.5, 3.0, 5.0)
NEUTRAL_NS = (24, 32, 48)
#: h_s by folds -- Moore-Spence Newton tolerance 1e-12 and the quadrature's 1e-15 relative
FOLD_FLOOR = 1e-12
#: stationary-unique -- deltas and the depths (multiples of theory's h_s) where the number of
#: non-trivial states is counted on the continued branch; plus the middle of the bistable
#: band h_s < h < h_c where it is at least BAND_MIN_WIDTH of h_s wide
BRANCH_DELTAS = (0.8, 1.2, 1.8, 2.5)
DEPTH_FACTORS = (1.01, 1.1, 1.5)
BAND_MIN_WIDTH = 1e-3
BRANCH_N = 60
#: hs-large-delta -- deltas, the two grids (compact) whose change estimates the error, and the
#: floor of h where the branch meets rho = 1 (extrapolated at order 3 from a_end = 1e-3:
#: ~C a_end^3 with C up to 10, relative)
LARGE_DELTAS = (2.5, 5.0, 50.0)
LARGE_NS = (60, 90)
MEETS_FLOOR = 1e-8
#: the critical solution 1 - a cos(sqrt(delta - 1) z) -- its deviation must vanish with a at
#: least this fast (exponent of dev ~ a^q over the SHAPE_POINTS smallest a on the branch; the
#: second harmonic and the shift of k h from pi/2 give q = 1; a wrong k gives q ~ 0)
SHAPE_ORDER_MIN = 0.8
SHAPE_POINTS = 3


#: criteria replaced after the old ones' results were seen (recorded in the notes)
HISTORY = {
    "front-speed": (
        "Criterion history (issue 9): was 'observed orders within 0.2 and best error < 1e-6' "
        "(confirmed under it, best error 8.5e-8); now each scheme's finest run within "
        f"{RICHARDSON_SAFETY:g} x its own Richardson estimate + {FRONT_FLOOR:.1e}, so that the "
        "tolerance is the run's resolution, not a typed-in number."),
    "neutral-curve": (
        "Criterion history (issue 9): was 'orders within 0.2, eigenvalue error < 1e-7, h_c "
        "error < 1e-8' with the aside 'h_c > 1' unjudged (confirmed under it); now each "
        f"quantity within {RICHARDSON_SAFETY:g} x its Richardson estimate + floor, and the "
        "aside judged from the measured h_c."),
    "hs-integral": (
        "Criterion history (issue 9): was 'orders within 0.2 and best fold error < 1e-10' "
        f"(confirmed under it); now each scheme's finest fold within {RICHARDSON_SAFETY:g} x "
        f"its Richardson estimate + {FOLD_FLOOR:.0e}."),
    "stationary-unique": (
        "Criterion history (issue 9): was 'one fold per delta < 2, at h_s to 1e-5' giving "
        "refuted, else open (confirmed unreachable); now the states are counted at fixed "
        "depths above h_s (refuted under both)."),
    "hs-large-delta": (
        "Criterion history (issue 9): was 'no fold and |h_meets_static/h_c - 1| < 1e-5' "
        "giving refined (as h_s = h_c held by construction in theory); now h_min is compared "
        f"with h_c and with theory's h_s separately, tolerance {RICHARDSON_SAFETY:g} x the "
        f"n = {LARGE_NS[0]} -> {LARGE_NS[1]} change + {MEETS_FLOOR:.0e} (the a_end "
        f"extrapolation floor, observed ~5e-10 before it was set), and the critical shape "
        f"judged by its exponent (SHAPE_ORDER_MIN = {SHAPE_ORDER_MIN:g}, set after a probe run "
        "showed ~1.0, the value the O(a) second harmonic predicts)."),
}


def self_order(res: list[float], vals: list[float]) -> float:
    """Order p of q(res) = q* + C res^p from the three finest runs (any refinement ratios).

    The root of (q1 - q2)/(q2 - q3) = (r1^p - r2^p)/(r2^p - r3^p).

    Args:
        res: the resolutions.
        vals: the values at each.

    Returns:
        p, or nan if the differences change sign or vanish (no power law).
    """
    (r1, q1), (r2, q2), (r3, q3) = sorted(zip(res, vals, strict=True), reverse=True)[:3]
    d12, d23 = q1 - q2, q2 - q3
    if d12 == 0 or d23 == 0 or (d12 > 0) != (d23 > 0):
        return math.nan
    target = d12 / d23

    def g(p):
        return (r1**p - r2**p) / (r2**p - r3**p) - target

    try:
        return float(brentq(g, 0.05, 30.0, xtol=1e-10))
    except ValueError:
        return math.nan


def richardson_estimate(res: list[float], vals: list[float], order: float
                        ) -> tuple[float, float]:
    """The finest value and the Richardson estimate of its error.

    Args:
        res: the resolutions.
        vals: the values at each.
        order: the design order p.

    Returns:
        ``(q_f, |q_f - q_n| / ((r_n / r_f)^p - 1))`` from the two finest runs.
    """
    (rn, qn), (rf, qf) = sorted(zip(res, vals, strict=True), reverse=True)[-2:]
    return qf, abs(qf - qn) / ((rn / rf) ** order - 1.0)


# --------------------------------------------------------------------------- front speed


def paper_front_speed(delta: float) -> float:
    """V = (1 - 2 delta)/sqrt 2 as printed (the claim's expected value).

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        V.
    """
    return (1 - 2 * delta) / math.sqrt(2)


def front_speed_study(delta: float = 0.3, ns=(240, 340, 480, 680), length: float = 120.0,
                      t_end: float = 120.0, values: dict | None = None) -> Study:
    """Measured front speed against V(delta) for both schemes.

    RK4 in time at its stability limit (its O(dt^4) ~ 1e-9 error stays below the spatial error
    at these grids); the fit window [t_end/2, t_end] starts after the initial shape has relaxed.

    Args:
        delta: the control parameter of Eq. 4.
        ns: grid intervals.
        length: the domain length.
        t_end: the run's length.
        values: a dict that receives scheme -> [(dx, V)], or None.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    exact = paper_front_speed(delta)
    st = Study("front-speed", "front speed V", f"printed V = (1 - 2 delta)/sqrt 2 at delta = "
               f"{delta}", error_floor=1e-9)
    for name, (_, order) in SCHEMES.items():
        for n in ns:
            def run(n=n, name=name):
                V = rhoeq.measure_front_speed(delta, n=n, length=length, t_end=t_end,
                                              scheme=name, stepper="rk4").V
                if values is not None:
                    values.setdefault(name, []).append((length / n, V))
                return abs(V - exact)
            st.add(name, order, length / n, run)
    return st


@dataclass(frozen=True)
class FrontSimMeasurement:
    """What the simulated front-speed check measured; the judgement reads only this.

    Attributes:
        delta: the control parameter of Eq. 4.
        runs: scheme -> [(dx, V)].
        design: scheme -> design order.
        fastest: (seconds, scheme) of the fastest run within 1e-6 of the printed V.
        study: the work-precision study (JSON).
        outside: the runs outside 0 < delta < 1 (evidence, not judged).
    """

    delta: float
    runs: dict[str, list[tuple[float, float]]]
    design: dict[str, int]
    fastest: tuple[float, str | None]
    study: dict
    outside: list[dict]


def measure_front_sim(study_kw: dict | None = None, outside_kw: dict | None = None
                      ) -> FrontSimMeasurement:
    """Run the front-speed study and the runs outside 0 < delta < 1.

    Args:
        study_kw: arguments of :func:`front_speed_study`.
        outside_kw: arguments of :func:`verification.studies.fronts.outside_range`.

    Returns:
        The :class:`FrontSimMeasurement`.
    """
    kw = {"delta": 0.3, **(study_kw or {})}
    values: dict = {}
    st = front_speed_study(values=values, **kw)
    fastest = min(((r.seconds, m) for m in st.methods.values() for r in m.runs
                   if r.error < 1e-6), default=(math.nan, None))
    return FrontSimMeasurement(
        delta=kw["delta"], runs=values, design={k: v[1] for k, v in SCHEMES.items()},
        fastest=(fastest[0], fastest[1].method if fastest[1] else None), study=st.to_json(),
        outside=outside_range(**(outside_kw or {})))


def _converged_against(runs: dict, design: dict, expected: float, floor: float,
                       relative: bool = False) -> dict:
    """Per scheme: self-convergence order, finest value, Richardson estimate, error against
    ``expected`` and the tolerance RICHARDSON_SAFETY * estimate + floor."""
    out = {}
    for name, pts in runs.items():
        res, vals = [p[0] for p in pts], [p[1] for p in pts]
        p = design[name]
        fine, est = richardson_estimate(res, vals, p)
        scale = abs(expected) if relative else 1.0
        err = abs(fine - expected) / scale
        out[name] = {"self_order": self_order(res, vals), "design_order": p, "finest": fine,
                     "estimate": est / scale, "error": err,
                     "tolerance": RICHARDSON_SAFETY * est / scale + floor}
    return out


def _binding(rows: list[dict]) -> dict:
    return max(rows, key=lambda r: r["error"] / r["tolerance"])


def _summary(rows: dict) -> dict:
    """Per method: self-convergence order, finest value, its error and tolerance."""
    return {k: {kk: r[kk] for kk in ("self_order", "finest", "error", "tolerance")}
            for k, r in rows.items()}


def _unconverged(rows: dict) -> list[str]:
    return [k for k, r in rows.items()
            if not abs(r["self_order"] - r["design_order"]) <= ORDER_TOL]


@supports("front-speed", "simulation")
def simulate_front_speed(study_kw: dict | None = None, outside_kw: dict | None = None
                         ) -> Outcome:
    """The simulation check supporting ``front-speed``: measure, then judge.

    Args:
        study_kw: arguments of :func:`front_speed_study`.
        outside_kw: arguments of :func:`verification.studies.fronts.outside_range`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_front_sim(measure_front_sim(study_kw, outside_kw))


def judge_front_sim(m: FrontSimMeasurement) -> Outcome:
    """The finest run of each scheme against the printed V, within its own error estimate.

    Within ``RICHARDSON_SAFETY`` times its Richardson estimate plus ``FRONT_FLOOR``: confirmed
    if both schemes are, refuted if one is not; open if a scheme does not self-converge at its
    design order.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    V = paper_front_speed(m.delta)
    rows = _converged_against(m.runs, m.design, V, FRONT_FLOOR)
    bind = _binding(list(rows.values()))
    unconv = _unconverged(rows)
    out_rows = m.outside
    outside = "; ".join(
        f"delta = {r['delta']}: {r['regime']}, measured {r['measured']:.5f} vs selected "
        f"{r['selected']:.5f} ("
        + (f"difference {r['difference']:+.4f}; the asymptotic Bramson correction would be "
           f"{r['bramson_prediction']:+.4f}" if r["regime"] == "pulled" else
           f"difference {r['difference']:+.1e}, relaxation gap {r['relaxation_gap']:.3f}")
        + ")" for r in out_rows)
    per = ", ".join(
        f"{k}: self-convergence order {r['self_order']:.2f} (design {r['design_order']}), "
        f"finest error {r['error']:.1e} vs tolerance {r['tolerance']:.1e} (Richardson "
        f"estimate {r['estimate']:.1e})" for k, r in rows.items())
    common = dict(expected=f"V({m.delta}) = (1 - 2 delta)/sqrt 2 = {V:.15g}",
                  measured=_summary(rows),
                  error=bind["error"], tolerance=bind["tolerance"],
                  evidence={"work_precision": m.study, "convergence": rows,
                            "outside_range": out_rows})
    if unconv:
        return Outcome("open", **common, note=(
            f"Time stepping Eq. (4) does not converge at the design order for {unconv} "
            f"({per}): its error cannot be estimated, so it does not judge V."))
    ok = all(r["error"] <= r["tolerance"] for r in rows.values())
    note = (
        f"Time stepping Eq. (4) at delta = {m.delta} (RK4; front tracked at rho = 1/2, speed "
        f"fitted after the transient): {per}. "
        + ("Both schemes converge to the printed V within their own error estimates. "
           if ok else "The simulation resolves a departure from the printed V. ")
        + (f"Fastest run within 1e-6: {m.fastest[1]} ({m.fastest[0]:.2f} s). "
           if m.fastest[1] else "")
        + ("Outside 0 < delta < 1 (not claimed by the paper; one phase unstable), against "
           f"the derived selected speed (theory.front): {outside}. " if out_rows else "")
        + HISTORY["front-speed"]
    )
    return Outcome("confirmed" if ok else "refuted", note=note, **common)


falsifiers("front-speed", {
    "tests/test_falsify_sim_fronts.py::test_front_sim_converges_to_printed_V_confirmed":
        "confirmed",
    "tests/test_falsify_sim_fronts.py::test_front_sim_converges_elsewhere_refuted": "refuted",
    "tests/test_falsify_sim_fronts.py::test_front_sim_not_self_converging_open": "open",
})

# --------------------------------------------------------------------------- neutral curve


def paper_growth_rate(h: float, delta: float) -> float:
    """lambda(h) = delta - 1 - pi^2/(4 h^2) as printed.

    Args:
        h: the depth.
        delta: the control parameter of Eq. 4.

    Returns:
        lambda(h).
    """
    return delta - 1 - math.pi**2 / (4 * h * h)


def paper_neutral_curve(delta: float) -> float:
    """h_c = pi / (2 sqrt(delta - 1)) as printed (Eq. 7).

    Args:
        delta: the control parameter of Eq. 4 (> 1).

    Returns:
        h_c.
    """
    return math.pi / (2 * math.sqrt(delta - 1))


def _layer_op(scheme: str, h: float, n: int):
    grid = Grid1D(-h, 0.0, n, dirichlet(1.0), neumann(0.0))
    return SCHEMES[scheme][0](grid)


def discrete_top_mode(scheme: str, delta: float, h: float, n: int):
    """Largest eigenvalue of the discrete linearisation about rho = 1 and its eigenvector.

    D2 of the perturbation u = 1 - rho has homogeneous boundary conditions (the Dirichlet value
    1 drops).

    Args:
        scheme: ``"central"`` or ``"compact"``.
        delta: the control parameter of Eq. 4.
        h: the depth.
        n: grid intervals.

    Returns:
        ``(eigenvalue, |eigenvector|, operator)``.
    """
    op = _layer_op(scheme, h, n)
    M = op.matrix() + (delta - 1.0) * np.eye(op.grid.size)
    w, v = np.linalg.eig(M)
    k = int(np.argmax(w.real))
    return float(w[k].real), np.abs(v[:, k].real), op


def neutral_study(delta: float = 1.2, h: float = 4.0, ns_central=(16, 32, 64, 128),
                  ns_compact=(16, 24, 32, 48)) -> Study:
    """The discrete top eigenvalue against the printed lambda(h), both schemes.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    exact = paper_growth_rate(h, delta)
    st = Study("neutral-curve", "growth rate of the most dangerous mode",
               f"printed lambda(h) = delta - 1 - pi^2/(4h^2) at delta = {delta}, h = {h}",
               error_floor=1e-12)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        for n in ns:
            st.add(name, SCHEMES[name][1], h / n, lambda n=n, name=name: abs(
                discrete_top_mode(name, delta, h, n)[0] - exact))
    return st


def time_stepped_rate(scheme: str, delta: float, h: float, n: int, t_end: float | None = None
                      ) -> tuple[float, float, float]:
    """Growth rate of 1 - rho measured by time stepping from the discrete top eigenvector.

    RK4 at its stability limit (rate error O(dt^4), negligible). Two errors remain: the
    quadratic term of f shifts the rate by ~``|2 - delta|`` a (a the amplitude), and round-off
    in rho ~ 1 accumulates over the N steps, ~3 sqrt(N) eps / (a_min T) on the fitted slope.

    Args:
        scheme: ``"central"`` or ``"compact"``.
        delta: the control parameter of Eq. 4.
        h: the depth.
        n: grid intervals.
        t_end: the run's length (None: 6 e-folds, at most 20).

    Returns:
        ``(measured rate, discrete eigenvalue, error bound)``.
    """
    lam, vec, op = discrete_top_mode(scheme, delta, h, n)
    t_end = min(20.0, 6.0 / max(abs(lam), 1e-3)) if t_end is None else t_end
    problem = rho_equation(op, delta)
    a0 = 1e-6
    u0 = 1.0 - a0 * vec / np.max(vec)
    run = integrate(problem, u0, (0.0, t_end), RK4(), save_at=np.linspace(0, t_end, 11))
    amp = np.max(np.abs(1.0 - run.u), axis=1)
    bound = abs(2 - delta) * amp.max() + 3 * math.sqrt(run.n_steps) * 2.2e-16 / (
        amp.min() * t_end)
    return float(np.polyfit(run.t, np.log(amp), 1)[0]), lam, bound


@dataclass(frozen=True)
class NeutralSimMeasurement:
    """What the simulated neutral-curve check measured; the judgement reads only this.

    Attributes:
        rates: per (delta, h) the compact top eigenvalue at each of ``NEUTRAL_NS``
            (``"lambda"``).
        hc: per delta the root h_c of that eigenvalue at each of ``NEUTRAL_NS``.
        dynamics: per (delta, h) the time-stepped growth rate, the discrete eigenvalue and the
            error bound of the time stepping (:func:`time_stepped_rate`).
        study: the work-precision study (JSON).
    """

    rates: tuple[dict, ...]
    hc: tuple[dict, ...]
    dynamics: tuple[dict, ...]
    study: dict


def measure_neutral_sim(study_kw: dict | None = None) -> NeutralSimMeasurement:
    """Compute the eigenvalues, their roots h_c, the time-stepped rates and the study.

    Args:
        study_kw: arguments of :func:`neutral_study`.

    Returns:
        The :class:`NeutralSimMeasurement`.
    """
    st = neutral_study(**(study_kw or {}))
    rates = tuple({"delta": d, "h": hv, "ns": list(NEUTRAL_NS),
                   "lambda": [discrete_top_mode("compact", d, hv, n)[0] for n in NEUTRAL_NS]}
                  for d, hv in NEUTRAL_RATE_CASES)
    hcs = []
    for d in NEUTRAL_HC_DELTAS:
        guess = paper_neutral_curve(d)  # only to bracket the root (a factor 2 either side)
        roots = [brentq(lambda hv, d=d, n=n: discrete_top_mode("compact", d, hv, n)[0],
                        0.5 * guess, 2.0 * guess, xtol=1e-13) for n in NEUTRAL_NS]
        hcs.append({"delta": d, "ns": list(NEUTRAL_NS), "h_c": roots})
    dyn = []
    for d, hv in NEUTRAL_RATE_CASES:
        meas, lam, bound = time_stepped_rate("compact", d, hv, NEUTRAL_NS[-1])
        dyn.append({"delta": d, "h": hv, "time_stepped": meas, "discrete_eig": lam,
                    "bound": bound})
    return NeutralSimMeasurement(rates, tuple(hcs), tuple(dyn), st.to_json())


@supports("neutral-curve", "simulation")
def simulate_neutral_curve(study_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``neutral-curve``: measure, then judge.

    Args:
        study_kw: arguments of :func:`neutral_study`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_neutral_sim(measure_neutral_sim(study_kw))


def judge_neutral_sim(m: NeutralSimMeasurement) -> Outcome:
    """Eigenvalues and roots h_c against the printed formulas; the aside "h_c > 1".

    Each (compact, finest grid) within its Richardson estimate plus floor; the time-stepped
    growth within its bound of the discrete eigenvalue. Open if a case does not self-converge
    at order 4; refuted if a comparison fails; otherwise confirmed if every measured h_c > 1,
    refined if only some are, refuted if none.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    p = SCHEMES["compact"][1]
    rows = []
    for r in m.rates:
        res = [r["h"] / n for n in r["ns"]]
        c = _converged_against({"compact": list(zip(res, r["lambda"], strict=True))},
                               {"compact": p}, paper_growth_rate(r["h"], r["delta"]),
                               EIG_FLOOR)["compact"]
        rows.append({"what": f"lambda(h = {r['h']}, delta = {r['delta']})", **c})
    for r in m.hc:
        res = [1.0 / n for n in r["ns"]]
        c = _converged_against({"compact": list(zip(res, r["h_c"], strict=True))},
                               {"compact": p}, paper_neutral_curve(r["delta"]), HC_FLOOR,
                               relative=True)["compact"]
        rows.append({"what": f"h_c(delta = {r['delta']}) (relative)", **c,
                     "h_c": r["h_c"][-1]})
    bind = _binding(rows)
    unconv = [r["what"] for r in rows
              if not abs(r["self_order"] - r["design_order"]) <= ORDER_TOL]
    dyn_bad = [r for r in m.dynamics
               if not abs(r["time_stepped"] - r["discrete_eig"]) <= r["bound"]]
    dyn_err = max(abs(r["time_stepped"] - r["discrete_eig"]) for r in m.dynamics)
    failed = [r["what"] for r in rows if r["error"] > r["tolerance"]]
    hcs = [(r["delta"], r["h_c"][-1]) for r in m.hc]
    above = [d for d, v in hcs if v > 1]
    below = [(d, v) for d, v in hcs if v <= 1]
    common = dict(
        expected="lambda(h) = delta - 1 - pi^2/(4 h^2); h_c = pi/(2 sqrt(delta - 1)) > 1",
        measured={"binding": bind["what"], "finest error": bind["error"],
                  "tolerance": bind["tolerance"],
                  "time stepping vs discrete eigenvalue (max)": dyn_err,
                  "h_c (compact, finest)": dict((str(d), v) for d, v in hcs)},
        error=bind["error"], tolerance=bind["tolerance"],
        evidence={"work_precision": m.study, "convergence": rows,
                  "dynamics": list(m.dynamics)})
    orders = sorted(r["self_order"] for r in rows)
    if unconv:
        return Outcome("open", **common, note=(
            f"The discrete eigenvalues / roots do not self-converge at order {p} for "
            f"{unconv} (orders {orders[0]:.2f} ... {orders[-1]:.2f}): no error estimate."))
    if failed or dyn_bad:
        verdict = "refuted"
    else:
        verdict = "confirmed" if not below else ("refined" if above else "refuted")
    note = (
        f"The largest eigenvalue of the discretised linearisation about rho = 1 (compact, n = "
        f"{', '.join(map(str, NEUTRAL_NS))}) self-converges at orders {orders[0]:.2f} ... "
        f"{orders[-1]:.2f} (design {p}); at n = {NEUTRAL_NS[-1]} it matches the printed "
        f"lambda(h) for {len(m.rates)} (delta, h) and, as a root in h, the printed h_c for "
        f"{len(m.hc)} deltas, each within {RICHARDSON_SAFETY:g} x its Richardson estimate + "
        f"floor (binding: {bind['what']}, error {bind['error']:.1e} vs {bind['tolerance']:.1e})"
        + (f"; fails for {failed}" if failed else "")
        + f". Time stepping Eq. (4) from that mode at amplitude 1e-6 grows at the discrete "
        f"eigenvalue to {dyn_err:.1e} "
        + ("(within the per-case bound from the quadratic term and round-off). "
           if not dyn_bad else
           f"-- OUTSIDE the bound for {[(r['delta'], r['h']) for r in dyn_bad]}. ")
    )
    if below:
        note += ("The aside 'h_c > 1' holds at delta = " + f"{above} but not at "
                 + ", ".join(f"delta = {d:g} (h_c = {v:.4f})" for d, v in below) + ".")
    else:
        note += f"h_c > 1 at every sampled delta ({above})."
    return Outcome(verdict, note=note + " " + HISTORY["neutral-curve"], **common)


falsifiers("neutral-curve", {
    "tests/test_falsify_sim_fronts.py::test_neutral_sim_hc_above_one_everywhere_confirmed":
        "confirmed",
    "tests/test_falsify_sim_fronts.py::test_neutral_sim_hc_below_one_at_delta5_refined":
        "refined",
    "tests/test_falsify_sim_fronts.py::test_neutral_sim_eigenvalue_converges_elsewhere_refuted":
        "refuted",
    "tests/test_falsify_sim_fronts.py::test_neutral_sim_growth_off_the_eigenvalue_refuted":
        "refuted",
    "tests/test_falsify_sim_fronts.py::test_neutral_sim_not_self_converging_open": "open",
})

# --------------------------------------------------------------------------- h_s by folds


def fold_study(delta: float = 1.2, ns_central=(20, 40, 80, 160),
               ns_compact=(100, 141, 200, 283), values: dict | None = None) -> Study:
    """h_s as the fold of the discrete flowing branch (Moore-Spence extended system).

    Args:
        delta: the control parameter of Eq. 4.
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.
        values: a dict that receives scheme -> [(1/n, h_fold)], or None.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    exact = theory.existence_limit(delta).h_s
    st = Study("hs-integral", "h_s (fold of the flowing branch)",
               f"theory.existence_limit({delta}) (quadrature of Eq. 8, 1e-15)",
               error_floor=1e-12)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        guess = None
        for n in ns:
            def run(n=n, name=name):
                nonlocal guess
                guess = cont.locate_fold(delta, n, SCHEMES[name][0], guess=guess)
                if values is not None:
                    values.setdefault(name, []).append((1.0 / n, guess.h))
                return abs(guess.h - exact)
            st.add(name, SCHEMES[name][1], 1.0 / n, run)
    return st


def hs_by_time_stepping(delta: float = 1.2, n: int = 64, steps: int = 7,
                        t_end: float = 600.0) -> dict:
    """Bisection on h between a layer that relaxes back to rho = 1 and one that ends flowing.

    From a large perturbation, by SBDF2 (its steady states are the discrete stationary states,
    so the step size does not bias the final state); the start bracket is 5 % around h_s.

    Args:
        delta: the control parameter of Eq. 4.
        n: grid intervals.
        steps: bisection steps.
        t_end: each run's length.

    Returns:
        A dict: whether the start bracket brackets the limit, the final bracket, theory's h_s,
        whether the bracket contains it and its relative width.
    """
    hs = theory.existence_limit(delta).h_s
    lo, hi = 0.95 * hs, 1.05 * hs
    flows = {}
    for h in (lo, hi):
        flows[h] = rhoeq.relax(delta, h, "large", n=n, t_end=t_end).flowing
    if flows[lo] or not flows[hi]:
        return {"bracketed": False, "lo": lo, "hi": hi, "flows": flows, "h_s_theory": hs,
                "contains_h_s": False, "n": n}
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if rhoeq.relax(delta, mid, "large", n=n, t_end=t_end).flowing:
            hi = mid
        else:
            lo = mid
    return {"bracketed": True, "lo": lo, "hi": hi, "h_s_theory": hs, "n": n,
            "contains_h_s": lo <= hs <= hi, "width_rel": (hi - lo) / hs}


@dataclass(frozen=True)
class FoldSimMeasurement:
    """What the simulated h_s check measured; the judgement reads only this.

    Attributes:
        delta: the control parameter of Eq. 4.
        h_s: theory's quadrature minimum of Eq. 8.
        folds: scheme -> [(1/n, h_fold)].
        design: scheme -> design order.
        time_stepping: the bisection of :func:`hs_by_time_stepping`.
        study: the work-precision study (JSON).
    """

    delta: float
    h_s: float
    folds: dict[str, list[tuple[float, float]]]
    design: dict[str, int]
    time_stepping: dict
    study: dict


def measure_fold_sim(study_kw: dict | None = None, ts_kw: dict | None = None
                     ) -> FoldSimMeasurement:
    """Run the fold study and the time-stepping bisection.

    Args:
        study_kw: arguments of :func:`fold_study`.
        ts_kw: arguments of :func:`hs_by_time_stepping`.

    Returns:
        The :class:`FoldSimMeasurement`.
    """
    kw = {"delta": 1.2, **(study_kw or {})}
    values: dict = {}
    st = fold_study(values=values, **kw)
    ts = hs_by_time_stepping(**{"delta": kw["delta"], **(ts_kw or {})})
    return FoldSimMeasurement(kw["delta"], theory.existence_limit(kw["delta"]).h_s, values,
                              {k: v[1] for k, v in SCHEMES.items()}, ts, st.to_json())


@supports("hs-integral", "simulation")
def simulate_hs(study_kw: dict | None = None, ts_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``hs-integral``: measure, then judge.

    Args:
        study_kw: arguments of :func:`fold_study`.
        ts_kw: arguments of :func:`hs_by_time_stepping`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_fold_sim(measure_fold_sim(study_kw, ts_kw))


def judge_fold_sim(m: FoldSimMeasurement) -> Outcome:
    """The finest folds against the minimum of Eq. 8, and the time-stepping bracket.

    Each scheme's finest fold within its Richardson estimate plus ``FOLD_FLOOR``, and the
    bracket of the existence limit must contain it: confirmed; either fails: refuted; no
    self-convergence: open.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    rows = _converged_against(m.folds, m.design, m.h_s, FOLD_FLOOR)
    bind = _binding(list(rows.values()))
    unconv = _unconverged(rows)
    ts = m.time_stepping
    per = ", ".join(
        f"{k}: order {r['self_order']:.2f}/{r['design_order']}, finest error "
        f"{r['error']:.1e} vs tolerance {r['tolerance']:.1e}" for k, r in rows.items())
    common = dict(expected=f"h_s({m.delta}) = min over rho_0 of Eq. (8) = {m.h_s:.15g}",
                  measured=_summary(rows)
                  | {"time-stepping bracket": [ts.get("lo"), ts.get("hi")]},
                  error=bind["error"], tolerance=bind["tolerance"],
                  evidence={"work_precision": m.study, "convergence": rows,
                            "time_stepping": ts})
    if unconv:
        return Outcome("open", **common, note=(
            f"The discrete folds do not self-converge at the design order for {unconv} "
            f"({per}): no error estimate."))
    folds_ok = all(r["error"] <= r["tolerance"] for r in rows.values())
    ts_ok = bool(ts.get("bracketed")) and bool(ts.get("contains_h_s"))
    if ts.get("bracketed"):
        ts_text = (f"the layer relaxes back to rho = 1 below h = {ts['lo']:.6f} and ends "
                   f"flowing above {ts['hi']:.6f}: the bracket "
                   f"{'contains' if ts['contains_h_s'] else 'MISSES'} h_s = {m.h_s:.6f}")
    else:
        ts_text = (f"the initial bracket [{ts['lo']:.4f}, {ts['hi']:.4f}] around h_s does not "
                   f"bracket the existence limit (flowing at its ends: {ts.get('flows')})")
    note = (
        "The fold of the discretised flowing branch (Newton on the Moore-Spence extended "
        f"system) at delta = {m.delta}: {per}; "
        + ("each within its estimate of the quadrature minimum. " if folds_ok else
           "a fold departs from the quadrature minimum beyond its error estimate. ")
        + f"Time stepping from a fluidised layer (compact n = {ts.get('n')}, SBDF2): "
        f"{ts_text}. " + HISTORY["hs-integral"]
    )
    return Outcome("confirmed" if folds_ok and ts_ok else "refuted", note=note, **common)


falsifiers("hs-integral", {
    "tests/test_falsify_sim_fronts.py::test_hs_sim_folds_converge_to_minimum_confirmed":
        "confirmed",
    "tests/test_falsify_sim_fronts.py::test_hs_sim_folds_converge_elsewhere_refuted":
        "refuted",
    "tests/test_falsify_sim_fronts.py::test_hs_sim_time_stepping_misses_refuted": "refuted",
    "tests/test_falsify_sim_fronts.py::test_hs_sim_folds_not_self_converging_open": "open",
})

# --------------------------------------------------------------------------- branches


def branch_summary(deltas=(0.8, 1.2, 1.8, 2.5), n: int = 60) -> list[dict]:
    """The continued flowing branches (compact): folds, end, stability, theory's h_s and h_c.

    Args:
        deltas: the control parameters.
        n: grid intervals.

    Returns:
        One dict per delta, with the branch's depths and stability along it.
    """
    rows = []
    for d in deltas:
        b = cont.trace_flowing_branch(d, n=n, op_factory=compact_laplacian)
        stable = b.stable
        rows.append({"delta": d, "folds": [f.h for f in b.folds], "end": b.end,
                     "h_meets_static": b.h_meets_static,
                     "h_c": float(theory.neutral_curve(d)),
                     "h_s": theory.existence_limit(d).h_s,
                     "stable_points": int(np.sum(stable)), "points": int(len(b.h)),
                     "unstable_modes_max": int(np.max(b.n_unstable)),
                     "h": b.h.tolist(), "stable": stable.tolist()})
    return rows


def count_states(h_branch, stable, h_meets_static: float, depth: float) -> tuple[int, int]:
    """The states and stable states of the continued branch at ``depth``.

    Sign changes of h_branch - depth along the branch, the branch closed at h_meets_static (its
    extrapolated end on rho = 1) when finite; each state's stability is that of the branch
    point nearer in h.

    Args:
        h_branch: the depths along the branch.
        stable: the stability at each point.
        h_meets_static: the branch's end on rho = 1 (inf if none).
        depth: the depth.

    Returns:
        ``(states, stable states)``.

    Raises:
        RuntimeError: if ``depth`` lies above the traced branch (the count would be incomplete).
    """
    hb = list(h_branch)
    st = list(stable)
    if math.isfinite(h_meets_static):
        hb.append(h_meets_static)
        st.append(st[-1])
    if depth > max(hb):
        raise RuntimeError(f"depth {depth} lies above the traced branch (max h {max(hb)}): "
                           "the count would be incomplete")
    dh = np.asarray(hb) - depth
    n_states = n_stable = 0
    for i in range(len(dh) - 1):
        if dh[i] == 0 or dh[i] * dh[i + 1] < 0:
            n_states += 1
            j = i if abs(dh[i]) <= abs(dh[i + 1]) else i + 1
            n_stable += int(st[j])
    return n_states, n_stable


def threshold_study(delta: float = 1.2, h: float = 3.0, ns_central=(20, 40, 80, 160),
                    ns_compact=(40, 57, 80, 113)) -> Study:
    """Surface value of the second (threshold) state at h_s < h < h_c, against the quadrature.

    By Newton from a guess on that branch; the reference is
    :func:`theory.stationary.stationary_rho0` on the threshold branch.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth (in the bistable band).
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    from theory import stationary

    exact = stationary.stationary_rho0(h, delta, "threshold")
    st = Study("stationary-unique", "rho_0 of the threshold state",
               f"theory.stationary.stationary_rho0({h}, {delta}, 'threshold')",
               error_floor=1e-12)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        for n in ns:
            def run(n=n, name=name):
                def guess(zeta):  # a cosine bump reaching the threshold state's rho_0
                    return 1 - (1 - exact) * np.cos(np.pi * zeta / 2)

                s = cont.solve_stationary(delta, h, n, SCHEMES[name][0], guess=guess)
                if s.stable:
                    raise RuntimeError("Newton fell onto a stable state, not the threshold")
                return abs(s.rho0 - exact)
            st.add(name, SCHEMES[name][1], 1.0 / n, run)
    return st


@dataclass(frozen=True)
class BranchSimMeasurement:
    """What the simulated uniqueness check measured; the judgement reads only this.

    Attributes:
        rows: per delta theory's h_s and h_c, the folds and end of the continued branch, and at
            each sampled depth h > h_s the number of states and of stable states on it.
        threshold_orders: scheme -> (design, observed) order of the threshold state against the
            quadrature.
        study: that study (JSON).
    """

    rows: tuple[dict, ...]
    threshold_orders: dict[str, tuple[float, float]]
    study: dict


def _depths(h_s: float, h_c: float) -> list[float]:
    out = [f * h_s for f in DEPTH_FACTORS]
    if math.isfinite(h_c) and h_c - h_s > BAND_MIN_WIDTH * h_s:
        out.append(0.5 * (h_s + h_c))
    return sorted(out)


def measure_branch_sim(study_kw: dict | None = None) -> BranchSimMeasurement:
    """Continue the branches, count their states and run the threshold study.

    Args:
        study_kw: arguments of :func:`threshold_study`.

    Returns:
        The :class:`BranchSimMeasurement`.
    """
    st = threshold_study(**(study_kw or {}))
    rows = []
    for r in branch_summary(BRANCH_DELTAS, n=BRANCH_N):
        counts = []
        for hd in _depths(r["h_s"], r["h_c"]):
            ns, nst = count_states(r["h"], r["stable"], r["h_meets_static"], hd)
            counts.append({"h": hd, "states": ns, "stable": nst})
        rows.append({k: r[k] for k in ("delta", "h_s", "h_c", "folds", "end",
                                       "h_meets_static")} | {"depths": counts})
    return BranchSimMeasurement(tuple(rows), st.orders(), st.to_json())


@supports("stationary-unique", "simulation")
def simulate_branches(study_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``stationary-unique``: measure, then judge.

    Args:
        study_kw: arguments of :func:`threshold_study`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_branch_sim(measure_branch_sim(study_kw))


def judge_branch_sim(m: BranchSimMeasurement) -> Outcome:
    """One non-trivial state at every sampled depth h > h_s, or not.

    Confirmed if one everywhere; refuted if none at some depth above h_s (existence fails) or
    two or more, provided the second state converges to a continuum solution (the threshold
    study at its design orders); otherwise open (it may be a discretisation artefact).

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    cells = [(r["delta"], c) for r in m.rows for c in r["depths"]]
    none = [(d, round(c["h"], 4)) for d, c in cells if c["states"] == 0]
    many = [(d, round(c["h"], 4), c["states"]) for d, c in cells if c["states"] >= 2]
    stable_unique = all(c["stable"] == 1 for _, c in cells if c["states"] >= 1)
    th_ok = not off_design(m.threshold_orders, ORDER_TOL)
    orders = ", ".join(f"{k} {o:.2f}/{p}" for k, (p, o) in m.threshold_orders.items())
    table = "; ".join(
        f"delta = {r['delta']} (h_s = {r['h_s']:.5f}, h_c = {r['h_c']:.5f}, folds "
        f"{[round(f, 6) for f in r['folds']]}): "
        + ", ".join(f"h = {c['h']:.4f}: {c['states']} ({c['stable']} stable)"
                    for c in r["depths"]) for r in m.rows)
    common = dict(expected="exactly one non-trivial state for every h > h_s",
                  measured={str(r["delta"]): {f"{c['h']:.6g}": c["states"]
                                              for c in r["depths"]} for r in m.rows},
                  evidence={"branches": list(m.rows), "work_precision": m.study,
                            "threshold_orders": m.threshold_orders})
    head = (f"Pseudo-arclength continuation (compact, n = {BRANCH_N}) of the flowing branch "
            f"from a deep layer, states counted at depths above theory's h_s (states "
            f"(stable)): {table}. {HISTORY['stationary-unique']} ")
    if none:
        return Outcome("refuted", **common, note=head + (
            f"No non-trivial state at {none}, although h > h_s there: existence fails."))
    if not many:
        return Outcome("confirmed", **common, note=head + "One state at every sampled depth.")
    if not th_ok:
        return Outcome("open", **common, note=head + (
            f"Two or more states at {many}, but the second (threshold) state does not "
            f"converge at the design orders ({orders}): it is not shown to be a solution of "
            "the continuum problem."))
    return Outcome("refuted", **common, note=head + (
        f"Two or more non-trivial states at (delta, h, states) = {many}: 'unique' fails. The "
        f"second state is a solution of the continuum problem: it converges to the "
        f"quadrature's threshold state at the design orders ({orders}). "
        + ("At every depth exactly one of the states is stable: the stable non-trivial "
           "state is unique." if stable_unique else
           "Not even the stable state is unique at every depth.")))


falsifiers("stationary-unique", {
    "tests/test_falsify_sim_fronts.py::test_unique_sim_one_state_everywhere_confirmed":
        "confirmed",
    "tests/test_falsify_sim_fronts.py::test_unique_sim_two_states_in_band_refuted": "refuted",
    "tests/test_falsify_sim_fronts.py::test_unique_sim_no_state_above_h_s_refuted": "refuted",
    "tests/test_falsify_sim_fronts.py::test_unique_sim_second_state_unconverged_open": "open",
})

# --------------------------------------------------------------------------- large delta


def meets_static_study(delta: float = 2.5, ns_central=(20, 40, 80, 160),
                       ns_compact=(32, 45, 64, 90)) -> Study:
    """Depth where the supercritical flowing branch reaches rho = 1, against h_c.

    Args:
        delta: the control parameter of Eq. 4 (> 2).
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    exact = paper_neutral_curve(delta)
    st = Study("hs-large-delta", "h where the flowing branch meets rho = 1",
               f"h_c({delta}) = pi/(2 sqrt(delta - 1))", error_floor=1e-9)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        for n in ns:
            st.add(name, SCHEMES[name][1], 1.0 / n, lambda n=n, name=name: abs(
                cont.trace_flowing_branch(delta, n=n, op_factory=SCHEMES[name][0]).h_meets_static
                - exact))
    return st


def _critical_shape(b: cont.Branch, delta: float) -> list[tuple[float, float]]:
    """(a, max |(1 - rho)/a - cos(sqrt(delta - 1) z)|) at the SHAPE_POINTS branch points
    nearest to rho = 1 (a = 1 - rho_0), z = h zeta."""
    k = math.sqrt(delta - 1)
    a = 1.0 - b.rho0
    idx = np.argsort(a)[:SHAPE_POINTS]
    out = []
    for i in idx:
        u = 1.0 - b.profiles[i]
        out.append((float(a[i]), float(np.max(np.abs(u / a[i] - np.cos(k * b.zeta * b.h[i]))))))
    return out


@dataclass(frozen=True)
class LargeDeltaSimMeasurement:
    """What the simulated large-delta check measured; the judgement reads only this.

    Attributes:
        rows: per delta h_c (Eq. 7) and theory's h_s (Eq. 8's minimum), and from the continued
            branch on each of ``LARGE_NS`` (compact) its folds and its smallest depth h_min (the
            lowest fold, or the depth where it meets rho = 1); on the finest grid the critical
            shape [(a, deviation from cos(sqrt(delta - 1) z))].
        study_orders: the meets-static study's (design, observed) orders.
        study: that study (JSON).
    """

    rows: tuple[dict, ...]
    study_orders: dict[str, tuple[float, float]]
    study: dict


def measure_large_delta_sim(study_kw: dict | None = None) -> LargeDeltaSimMeasurement:
    """Continue the branches at ``LARGE_DELTAS`` and run the meets-static study.

    Args:
        study_kw: arguments of :func:`meets_static_study`.

    Returns:
        The :class:`LargeDeltaSimMeasurement`.

    Raises:
        RuntimeError: if a branch has neither a fold nor an end on rho = 1.
    """
    st = meets_static_study(**(study_kw or {}))
    rows = []
    for d in LARGE_DELTAS:
        per_n, shape = [], None
        for n in LARGE_NS:
            b = cont.trace_flowing_branch(d, n=n, op_factory=compact_laplacian)
            lows = [f.h for f in b.folds] + ([b.h_meets_static]
                                             if math.isfinite(b.h_meets_static) else [])
            if not lows:
                raise RuntimeError(f"delta = {d}, n = {n}: the branch has neither a fold nor "
                                   f"an end on rho = 1 ({b.end})")
            per_n.append({"n": n, "folds": [f.h for f in b.folds], "h_min": min(lows),
                          "end": b.end})
            shape = _critical_shape(b, d)
        rows.append({"delta": d, "h_c": float(theory.neutral_curve(d)),
                     "h_s_theory": float(theory.existence_limit(d).h_s), "grids": per_n,
                     "shape": shape})
    return LargeDeltaSimMeasurement(tuple(rows), st.orders(), st.to_json())


@supports("hs-large-delta", "simulation")
def simulate_large_delta(study_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``hs-large-delta``: measure, then judge.

    Args:
        study_kw: arguments of :func:`meets_static_study`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_large_delta_sim(measure_large_delta_sim(study_kw))


def judge_large_delta_sim(m: LargeDeltaSimMeasurement) -> Outcome:
    """The simulated existence limit against h_c and theory's h_s; the critical shape.

    h_min (finest grid; tolerance ``RICHARDSON_SAFETY`` times the change between the grids plus
    ``MEETS_FLOOR``, relative) against h_c at the largest delta and against theory's h_s at
    every delta: either fails, refuted. Open if the meets-static study does not converge at its
    design orders. Otherwise confirmed if the critical solution is 1 - a cos(sqrt(delta - 1) z)
    as a -> 0 (deviation ~ a^q, q >= ``SHAPE_ORDER_MIN``) at every delta, refined if not.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    rows = []
    for r in m.rows:
        (nc, hc_), (nf, hf) = [(g["n"], g["h_min"]) for g in r["grids"]]
        est = abs(hf - hc_) / ((nf / nc) ** SCHEMES["compact"][1] - 1.0)
        tol = RICHARDSON_SAFETY * est / r["h_c"] + MEETS_FLOOR
        a, dev = np.array(r["shape"]).T
        q = loglog_slope(a, dev) if np.all(dev > 0) else math.inf
        rows.append({"delta": r["delta"], "h_min": hf, "h_c": r["h_c"],
                     "h_s_theory": r["h_s_theory"], "folds": r["grids"][-1]["folds"],
                     "gap_hc": abs(hf - r["h_c"]) / r["h_c"],
                     "gap_hs": abs(hf - r["h_s_theory"]) / r["h_c"], "tolerance": tol,
                     "shape_order": q, "a_min": float(a.min())})
    last = max(rows, key=lambda r: r["delta"])
    checks = [{"what": f"h_min vs h_c at delta = {last['delta']}", "error": last["gap_hc"],
               "tolerance": last["tolerance"]}]
    checks += [{"what": f"h_min vs theory's h_s at delta = {r['delta']}", "error": r["gap_hs"],
                "tolerance": r["tolerance"]} for r in rows]
    bind = _binding(checks)
    failed = [c["what"] for c in checks if c["error"] > c["tolerance"]]
    bad_shape = [r["delta"] for r in rows if not r["shape_order"] >= SHAPE_ORDER_MIN]
    orders_ok = not off_design(m.study_orders, ORDER_TOL)
    table = "; ".join(
        f"delta = {r['delta']}: folds {[round(f, 6) for f in r['folds']]}, h_min = "
        f"{r['h_min']:.10f}, h_c = {r['h_c']:.10f}, theory h_s = {r['h_s_theory']:.10f} "
        f"(|h_min - h_c|/h_c = {r['gap_hc']:.1e}, |h_min - h_s|/h_c = {r['gap_hs']:.1e}, "
        f"tolerance {r['tolerance']:.1e}); deviation from cos(sqrt(delta - 1) z) ~ a^"
        f"{r['shape_order']:.2f} down to a = {r['a_min']:.1e}" for r in rows)
    no_fold = [r["delta"] for r in rows if not r["folds"]]
    common = dict(expected="h_s -> h_c for large delta; critical solution 1 + a cos(kz), "
                           "a << 1, k = sqrt(delta - 1)",
                  measured={str(r["delta"]): {k: r[k] for k in (
                      "h_min", "h_c", "h_s_theory", "folds", "shape_order")} for r in rows},
                  error=bind["error"], tolerance=bind["tolerance"],
                  evidence={"branches": rows, "checks": checks, "work_precision": m.study,
                            "study_orders": m.study_orders})
    head = (f"Continuation of the flowing branch (compact, n = {LARGE_NS[0]} and "
            f"{LARGE_NS[1]}): {table}. {HISTORY['hs-large-delta']} ")
    if failed:
        return Outcome("refuted", **common, note=head + f"Fails: {failed}.")
    if not orders_ok:
        return Outcome("open", **common, note=head + (
            f"The depth where the branch meets rho = 1 does not converge at the design "
            f"orders ({m.study_orders}): the agreement is not backed by convergence."))
    note = head + (
        "The simulated existence limit equals h_c and theory's h_s within the tolerance"
        + (f"; no fold at delta = {no_fold}: the branch bifurcates from rho = 1 at h_c "
           "itself, so h_s = h_c there, not only as delta -> oo" if no_fold else "")
        + ". ")
    if bad_shape:
        return Outcome("refined", **common, note=note + (
            f"The critical solution is not 1 - a cos(sqrt(delta - 1) z) as a -> 0 at delta = "
            f"{bad_shape}: h_s -> h_c holds, the printed form of the critical state does not."))
    return Outcome("confirmed", **common, note=note + (
        "Near rho = 1 the branch's states are 1 - a cos(sqrt(delta - 1) z) up to O(a): the "
        "printed critical form, with a -> 0 at h_s."))


falsifiers("hs-large-delta", {
    "tests/test_falsify_sim_fronts.py::test_large_sim_meets_h_c_confirmed": "confirmed",
    "tests/test_falsify_sim_fronts.py::test_large_sim_theory_h_s_below_h_c_refuted":
        "refuted",
    "tests/test_falsify_sim_fronts.py::test_large_sim_fold_stays_below_h_c_refuted":
        "refuted",
    "tests/test_falsify_sim_fronts.py::test_large_sim_wrong_wavenumber_refined": "refined",
    "tests/test_falsify_sim_fronts.py::test_large_sim_study_unconverged_open": "open",
})
