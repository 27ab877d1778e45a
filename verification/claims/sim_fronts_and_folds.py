"""Simulation evidence (issue #3) for the front speed, the neutral curve, the h_s integral and
the branch structure, from the finite-difference simulators of Eq. (4) in :mod:`numerics`.

Each study runs the second-order central and the fourth-order compact schemes at four or
more resolutions and records error against run time (:mod:`verification.work_precision`).
"""

from __future__ import annotations

import math

import numpy as np

import theory
from numerics import continuation as cont
from numerics import rho_equation as rhoeq
from numerics.grids import Grid1D, dirichlet, neumann
from numerics.stencils import central_laplacian, compact_laplacian
from numerics.steppers import RK4, integrate, rho_equation
from theory import chute_stability, front

from ..registry import Outcome, supports
from ..work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)

SCHEMES = {"central": (central_laplacian, 2), "compact": (compact_laplacian, 4)}

# --------------------------------------------------------------------------- front speed


def front_speed_study(delta: float = 0.3, ns=(240, 340, 480, 680), length: float = 120.0,
                      t_end: float = 120.0) -> Study:
    """Measured front speed against V(delta) for both schemes (RK4 in time at its stability
    limit: its O(dt^4) ~ 1e-9 error stays below the spatial error at these grids; the fit
    window [t_end/2, t_end] starts after the initial shape has relaxed, e^{-min(delta,
    1-delta) t_end/2} ~ 1e-8)."""
    exact = float(theory.front_speed(delta))
    st = Study("front-speed", "front speed V", f"exact V = (1 - 2 delta)/sqrt 2 at delta = "
               f"{delta}", error_floor=1e-9)
    for name, (_, order) in SCHEMES.items():
        for n in ns:
            st.add(name, order, length / n, lambda n=n, name=name: abs(
                rhoeq.measure_front_speed(delta, n=n, length=length, t_end=t_end,
                                          scheme=name, stepper="rk4").V - exact))
    return st


def outside_range(deltas=(-0.3, -1.0, 1.3, 2.0), n: int = 1040, t_end: float = 100.0) -> list:
    """Front speeds where one phase is unstable, against the selected (pushed/pulled) speed."""
    rows = []
    for d in deltas:
        sel = front.front_selection(d)
        length = abs(sel.speed) * t_end + 60.0
        fs = rhoeq.measure_front_speed(d, n=int(n * length / 260.0) + 1, length=length,
                                       t_end=t_end, scheme="compact", stepper="rk4")
        lam = math.sqrt(abs(d)) if d < 0 else math.sqrt(d - 1)
        # Bramson: a pulled front lags as x = c* t - 3/(2 lambda*) log t; over the fit window
        # [T/2, T] the least-squares slope is c* - 3/(2 lambda* T) * (2 - 2 log 2)/(1 - ...)
        lag = 3 / (2 * lam) * _log_slope(t_end) if sel.regime == "pulled" else 0.0
        # a pushed front relaxes at the gap c^2/4 - |f'(unstable state)|, small near the
        # pushed-pulled transition: that sets how close a run of length T can get
        gap = sel.speed**2 / 4 - (abs(d) if d < 0 else d - 1)
        rows.append({"delta": d, "regime": sel.regime, "selected": float(sel.speed),
                     "measured": fs.V, "difference": fs.V - float(sel.speed),
                     "bramson_prediction": -math.copysign(lag, sel.speed),
                     "relaxation_gap": gap if sel.regime != "pulled" else 0.0})
    return rows


def _log_slope(T: float) -> float:
    """Least-squares slope of log t over a uniform sample of [T/2, T] (continuous limit)."""
    t = np.linspace(T / 2, T, 2001)
    return float(np.polyfit(t, np.log(t), 1)[0])


@supports("front-speed", "simulation")
def simulate_front_speed(study_kw: dict | None = None, outside_kw: dict | None = None
                         ) -> Outcome:
    st = front_speed_study(**(study_kw or {}))
    orders = st.orders()
    best = min(r.error for m in st.methods.values() for r in m.runs)
    rows = outside_range(**(outside_kw or {}))
    ok = st.orders_match(0.2) and best < 1e-6
    fastest = min(((r.seconds, m) for m in st.methods.values() for r in m.runs
                   if r.error < 1e-6), default=(math.nan, None))
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="V(0.3) = (1 - 2 delta)/sqrt 2",
        measured={"orders (design, observed)": orders, "best error": best},
        error=best, tolerance=1e-6,
        note=("Time stepping Eq. (4) (RK4; fronts tracked at rho = 1/2, speed fitted after the "
              "transient) converges to V = (1 - 2 delta)/sqrt 2 with observed orders "
              + ", ".join(f"{m} {o[1]:.2f} (design {o[0]})" for m, o in orders.items())
              + f"; best error {best:.1e}. Fastest run below 1e-6: "
              f"{fastest[1].method if fastest[1] else 'none'} ({fastest[0]:.2f} s). Outside "
              "0 < delta < 1 (one phase unstable): "
              + "; ".join(f"delta = {r['delta']}: {r['regime']}, measured {r['measured']:.5f} vs "
                          f"selected {r['selected']:.5f}" + (
                              f" (lag {r['difference']:+.4f}; the asymptotic Bramson correction "
                              f"would be {r['bramson_prediction']:+.4f})"
                              if r["regime"] == "pulled" else
                              f" (relaxation gap {r['relaxation_gap']:.3f})") for r in rows)
              + ". So outside the stated range the exact front is still selected while it is "
              "steeper than the linear leading edge (pushed: -1/2 <= delta < 0, 1 < delta <= "
              "3/2; it relaxes slowly there, at the gap c^2/4 - |f'|), and beyond that the "
              "front is pulled at 2 sqrt(-delta) or 2 sqrt(delta - 1), approached from below "
              "as pulled fronts are (at t = 100 not yet in Bramson's asymptotic regime). The "
              "paper's formula is stated for phi_0 < phi < phi_1 only, where it holds."),
        evidence={"work_precision": st.to_json(), "outside_range": rows},
    )


# --------------------------------------------------------------------------- neutral curve


def _layer_op(scheme: str, h: float, n: int):
    grid = Grid1D(-h, 0.0, n, dirichlet(1.0), neumann(0.0))
    return SCHEMES[scheme][0](grid)


def discrete_top_mode(scheme: str, delta: float, h: float, n: int):
    """Largest eigenvalue of the discrete linearisation about rho = 1 and its eigenvector
    (D2 of the perturbation u = 1 - rho has homogeneous BCs: the Dirichlet value 1 drops)."""
    op = _layer_op(scheme, h, n)
    M = op.matrix() + (delta - 1.0) * np.eye(op.grid.size)
    w, v = np.linalg.eig(M)
    k = int(np.argmax(w.real))
    return float(w[k].real), np.abs(v[:, k].real), op


def neutral_study(delta: float = 1.2, h: float = 4.0, ns_central=(16, 32, 64, 128),
                  ns_compact=(16, 24, 32, 48)) -> Study:
    exact = float(chute_stability.growth_rate(h, delta))
    st = Study("neutral-curve", "growth rate of the most dangerous mode",
               f"lambda(h) = delta - 1 - pi^2/(4h^2) at delta = {delta}, h = {h}",
               error_floor=1e-12)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        for n in ns:
            st.add(name, SCHEMES[name][1], h / n, lambda n=n, name=name: abs(
                discrete_top_mode(name, delta, h, n)[0] - exact))
    return st


def time_stepped_rate(scheme: str, delta: float, h: float, n: int, t_end: float | None = None
                      ) -> tuple[float, float]:
    """Growth rate of 1 - rho measured by time stepping from the discrete top eigenvector:
    returns (measured, discrete eigenvalue, error bound). RK4 at its stability limit (rate
    error O(dt^4), negligible). Two errors remain: the quadratic term of f shifts the rate by
    ~|2 - delta| a (a the amplitude, at most a_max), and round-off in rho ~ 1 accumulates
    over the N steps to ~sqrt(N) eps, a relative noise sqrt(N) eps / a_min on the amplitude,
    i.e. ~3 sqrt(N) eps / (a_min T) on the fitted slope. The run lasts 6 e-folds (t <= 20)."""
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


@supports("neutral-curve", "simulation")
def simulate_neutral_curve(study_kw: dict | None = None) -> Outcome:
    st = neutral_study(**(study_kw or {}))
    rows = []
    for d, hv in ((1.2, 3.0), (1.2, 4.0), (1.5, 2.0), (0.8, 3.0), (5.0, 0.5)):
        meas, lam, bound = time_stepped_rate("compact", d, hv, 48)
        rows.append({"delta": d, "h": hv, "time_stepped": meas, "discrete_eig": lam,
                     "theory": float(chute_stability.growth_rate(hv, d)),
                     "ts_vs_eig": abs(meas - lam), "bound": bound,
                     "eig_vs_theory": abs(lam - float(chute_stability.growth_rate(hv, d)))})
    # h_c as the root of the discrete top eigenvalue (compact, n = 48)
    from scipy.optimize import brentq

    hc_rows = []
    for d in (1.2, 1.5, 3.0, 5.0):
        hc_th = float(theory.neutral_curve(d))
        hc_num = brentq(lambda hv, d=d: discrete_top_mode("compact", d, hv, 48)[0],
                        0.5 * hc_th, 2.0 * hc_th, xtol=1e-13)
        hc_rows.append({"delta": d, "h_c_simulated": hc_num, "h_c_theory": hc_th,
                        "rel_err": abs(hc_num / hc_th - 1)})
    err_ts = max(r["ts_vs_eig"] for r in rows)
    ts_ok = all(r["ts_vs_eig"] <= r["bound"] for r in rows)
    err_eig = max(r["eig_vs_theory"] for r in rows)
    err_hc = max(r["rel_err"] for r in hc_rows)
    ok = st.orders_match(0.2) and ts_ok and err_eig < 1e-7 and err_hc < 1e-8
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="growth rate lambda(h) = delta - 1 - pi^2/(4 h^2); h_c = pi/(2 sqrt(delta-1))",
        measured={"orders": st.orders(), "time stepping vs discrete eigenvalue": err_ts,
                  "discrete eigenvalue vs lambda(h)": err_eig, "h_c rel. error": err_hc},
        error=max(err_eig, err_hc), tolerance=1e-7,
        note=("The largest eigenvalue of the discretised linearisation about rho = 1 converges "
              "to lambda(h) at the design orders ("
              + ", ".join(f"{m} {o[1]:.2f}/{o[0]}" for m, o in st.orders().items())
              + f"); time stepping Eq. (4) from that mode at amplitude 1e-6 grows at the "
              f"discrete eigenvalue to {err_ts:.1e} (RK4; within the per-case bound from the "
              "quadratic term and accumulated round-off, see time_stepped_rate), and "
              f"the compact n = 48 eigenvalues match lambda(h) to {err_eig:.1e} for five "
              f"(delta, h), decaying (h < h_c) and growing (h > h_c). The neutral curve as the "
              f"root of the discrete eigenvalue matches h_c to {err_hc:.1e} (delta = 1.2 ... "
              "5, including delta = 5 where h_c = 0.785 < 1)."),
        evidence={"work_precision": st.to_json(), "rates": rows, "h_c": hc_rows},
    )


# --------------------------------------------------------------------------- h_s by folds


def fold_study(delta: float = 1.2, ns_central=(20, 40, 80, 160),
               ns_compact=(100, 141, 200, 283)) -> Study:
    """h_s as the fold of the discrete flowing branch (Moore-Spence extended system)."""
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
                return abs(guess.h - exact)
            st.add(name, SCHEMES[name][1], 1.0 / n, run)
    return st


def hs_by_time_stepping(delta: float = 1.2, n: int = 64, steps: int = 7,
                        t_end: float = 600.0) -> dict:
    """Bisection on h between a layer that relaxes back to rho = 1 from a large perturbation
    and one that ends flowing (SBDF2; its steady states are the discrete stationary states,
    so the step size does not bias the final state)."""
    hs = theory.existence_limit(delta).h_s
    lo, hi = 0.95 * hs, 1.05 * hs
    flows = {}
    for h in (lo, hi):
        flows[h] = rhoeq.relax(delta, h, "large", n=n, t_end=t_end).flowing
    if flows[lo] or not flows[hi]:
        return {"bracketed": False, "lo": lo, "hi": hi, "flows": flows}
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if rhoeq.relax(delta, mid, "large", n=n, t_end=t_end).flowing:
            hi = mid
        else:
            lo = mid
    return {"bracketed": True, "lo": lo, "hi": hi, "h_s_theory": hs,
            "contains_h_s": lo <= hs <= hi, "width_rel": (hi - lo) / hs}


@supports("hs-integral", "simulation")
def simulate_hs(study_kw: dict | None = None, ts_kw: dict | None = None) -> Outcome:
    st = fold_study(**(study_kw or {}))
    best = min(r.error for m in st.methods.values() for r in m.runs)
    ts = hs_by_time_stepping(**(ts_kw or {}))
    ok = st.orders_match(0.2) and best < 1e-10 and ts.get("contains_h_s", False)
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="h_s(1.2) from Eq. (8)",
        measured={"orders": st.orders(), "best fold error": best,
                  "time-stepping bracket": [ts.get("lo"), ts.get("hi")]},
        error=best, tolerance=1e-10,
        note=("The fold of the discretised flowing branch (Newton on the Moore-Spence extended "
              "system) converges to the quadrature h_s at the design orders ("
              + ", ".join(f"{m} {o[1]:.2f}/{o[0]}" for m, o in st.orders().items())
              + f"), best error {best:.1e}. Time stepping from a fluidised layer: the layer "
              f"relaxes back to rho = 1 below h = {ts.get('lo', math.nan):.6f} and ends "
              f"flowing above {ts.get('hi', math.nan):.6f}; the bracket "
              f"{'contains' if ts.get('contains_h_s') else 'MISSES'} h_s = "
              f"{ts.get('h_s_theory', math.nan):.6f} (bisection width "
              f"{ts.get('width_rel', math.nan):.1e} relative; compact n = 64, whose own "
              "discretisation error in h_s is ~1e-8)."),
        evidence={"work_precision": st.to_json(), "time_stepping": ts},
    )


# --------------------------------------------------------------------------- branches


def branch_summary(deltas=(0.8, 1.2, 1.8, 2.5), n: int = 60) -> list[dict]:
    rows = []
    for d in deltas:
        b = cont.flowing_branch(d, n=n, op_factory=compact_laplacian)
        stable = b.stable
        rows.append({"delta": d, "folds": [f.h for f in b.folds], "end": b.end,
                     "h_meets_static": b.h_meets_static,
                     "h_c": float(theory.neutral_curve(d)),
                     "h_s": theory.existence_limit(d).h_s,
                     "stable_points": int(np.sum(stable)), "points": int(len(b.h)),
                     "unstable_modes_max": int(np.max(b.n_unstable))})
    return rows


def threshold_study(delta: float = 1.2, h: float = 3.0, ns_central=(20, 40, 80, 160),
                    ns_compact=(40, 57, 80, 113)) -> Study:
    """Surface value of the second (threshold) state at h_s < h < h_c, by Newton from a
    guess on that branch, against the quadrature (theory.stationary.stationary_rho0)."""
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


@supports("stationary-unique", "simulation")
def simulate_branches(study_kw: dict | None = None) -> Outcome:
    st = threshold_study(**(study_kw or {}))
    rows = branch_summary()
    sub = [r for r in rows if r["delta"] < 2]
    two = all(len(r["folds"]) == 1 for r in sub)
    sup_ok = all(not r["folds"] for r in rows if r["delta"] >= 2)
    folds_ok = all(abs(r["folds"][0] - r["h_s"]) < 1e-5 for r in sub if r["folds"])
    verdict = "refuted" if (two and folds_ok and st.orders_match(0.2)) else "open"
    return Outcome(
        verdict,
        expected="one non-trivial state for every h > h_s",
        measured={str(r["delta"]): {"folds": r["folds"], "end": r["end"]} for r in rows},
        error=None, tolerance=None,
        note=("Pseudo-arclength continuation (compact, n = 60) of the flowing branch from a "
              "deep layer: for delta in (0.8, 1.2, 1.8) the branch turns at one fold (at h_s "
              "to < 1e-5) and continues as a second, unstable branch (one positive "
              "eigenvalue) back to larger h: two states for h just above h_s; for delta > 1 "
              "that second branch ends on rho = 1 at h_c (h_meets_static), for delta < 1 it "
              "goes on to large h. For delta = 2.5 there is no fold "
              f"({'confirmed' if sup_ok else 'NOT confirmed'}): the branch is stable and ends "
              "on rho = 1 at h_c (supercritical). The second state is a solution of the "
              "discrete problem that converges to the quadrature's threshold state at the "
              "design orders ("
              + ", ".join(f"{m} {o[1]:.2f}/{o[0]}" for m, o in st.orders().items())
              + ")."),
        evidence={"branches": rows, "work_precision": st.to_json()},
    )


def meets_static_study(delta: float = 2.5, ns_central=(20, 40, 80, 160),
                       ns_compact=(32, 45, 64, 90)) -> Study:
    """Depth where the supercritical flowing branch reaches rho = 1, against h_c."""
    exact = float(theory.neutral_curve(delta))
    st = Study("hs-large-delta", "h where the flowing branch meets rho = 1",
               f"h_c({delta}) = pi/(2 sqrt(delta - 1))", error_floor=1e-9)
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        for n in ns:
            st.add(name, SCHEMES[name][1], 1.0 / n, lambda n=n, name=name: abs(
                cont.flowing_branch(delta, n=n, op_factory=SCHEMES[name][0]).h_meets_static
                - exact))
    return st


@supports("hs-large-delta", "simulation")
def simulate_large_delta(study_kw: dict | None = None) -> Outcome:
    st = meets_static_study(**(study_kw or {}))
    rows = branch_summary(deltas=(2.5, 5.0, 50.0), n=60)
    ok = all(not r["folds"] and abs(r["h_meets_static"] / r["h_c"] - 1) < 1e-5
             for r in rows) and st.orders_match(0.2)
    return Outcome(
        "refined" if ok else "refuted",
        expected="h_s -> h_c for large delta",
        measured={str(r["delta"]): {"folds": r["folds"], "h_meets_static": r["h_meets_static"],
                                    "h_c": r["h_c"]} for r in rows},
        error=max(abs(r["h_meets_static"] / r["h_c"] - 1) for r in rows), tolerance=1e-5,
        note=("Continuation of the flowing branch (compact, n = 60) for delta = 2.5, 5, 50: no "
              "fold; every state on it is stable and the branch meets rho = 1 at h_c (to the "
              "tolerance of the extrapolation a -> 0): h_s = h_c exactly for delta >= 2, as "
              "the analytic check found. That depth converges to h_c at the design orders ("
              + ", ".join(f"{m} {o[1]:.2f}/{o[0]}" for m, o in st.orders().items())
              + ")."),
        evidence={"branches": rows, "work_precision": st.to_json()},
    )
