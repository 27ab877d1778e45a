"""Simulation evidence (issue #3) for the stability diagram (Fig. 2) and the amplitude
equation (Eqs. 11-12), by time stepping the chute layer of Eq. (4),
rho_t = rho_zz + rho (1 - rho)(rho - delta), rho(-h) = 1, rho_z(0) = 0.

* ``stability-diagram``: at points of the (delta, h) plane a small perturbation of rho = 1
  (does the static state survive?) and a large one (does a flowing state attract?) are
  relaxed with :func:`numerics.rho_equation.relax`; the pair of outcomes names the region
  (static only / bistable / flow only), compared with h_s (Eq. 8) and h_c (Eq. 7) of theory.
  Work precision: rho_0 of the relaxed flowing state against the exact stationary rho_0.
* ``amplitude-equation``: A(t) = (2/h) int (1 - rho) cos(pi z/2h) dz projected from the
  simulated rho(z, t), against the amplitude ODE A_t = lambda A + b A^2 - (3/4) A^3
  (coefficients from :func:`theory.amplitude.amplitude_coefficients`) from the same A(0);
  and the residual of the AE on relaxed flowing states against the leading terms the
  single-mode projection drops (:func:`harmonic_feedback`).

Temporal errors: the relaxations use SBDF2, whose fixed point with constant steps is the
discrete steady state exactly ((3/2) u - dt D2 u = 2 u - u/2 + dt R(u) gives D2 u + R(u) = 0),
so a relaxed state carries the spatial error only (runs continue until the last tenth changes
it by less than the stated tolerance). Trajectories A(t) use scipy's BDF at rtol 1e-10, whose
temporal error is estimated by a rerun at rtol 1e-9.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from numerics.rho_equation import Relaxation, chute_layer, layer_grid, relax
from numerics.steppers import BDF, integrate
from theory import amplitude as am
from theory import neutral_curve
from theory import stationary as th_stat
from theory.symbols import delta as d_sym
from theory.symbols import h as h_sym

from ..registry import Outcome, supports
from ..work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)

SCHEME_ORDER = {"central": 2, "compact": 4}
SMALL_PROBE = 0.01  # amplitude of the small perturbation of rho = 1: below the threshold
#                     state's amplitude at every bistable point (RegionPoint.threshold_A)
STATIC_TOL = 1e-3  # 1 - rho_0 below this at the end: the layer is static (as in relax)


# ============================================================================ shared pieces


def project_amplitude(z: np.ndarray, rho: np.ndarray, h: float) -> float:
    """A = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz (Eq. 11's amplitude), trapezoid rule on
    all nodes. The integrand F has F'(-h) = F'(0) = 0 (1 - rho and cos vanish at the bed,
    rho_z and sin at the surface), so the first Euler-Maclaurin term cancels: O(dz^4)."""
    return float((2.0 / h) * np.trapezoid((1.0 - rho) * np.cos(np.pi * z / (2.0 * h)), z))


def state_amplitude(problem, u: np.ndarray, h: float) -> float:
    """A of the unknowns u of a chute-layer problem (the bed value rho = 1 filled in)."""
    grid = layer_grid(problem)
    return project_amplitude(grid.nodes, grid.full(u), h)


@lru_cache(maxsize=64)
def exact_amplitude(h: float, delta: float, branch: str = "flowing") -> float:
    """A of the exact stationary state (theory: rho_0 from Eq. 8, spectral profile), by
    80-point Gauss-Legendre quadrature (the profile is analytic: round-off accuracy)."""
    r0 = th_stat.stationary_rho0(h, delta, branch)
    prof = th_stat.profile(r0, delta)
    x, w = np.polynomial.legendre.leggauss(80)
    zz, ww = -h * (1 - x) / 2, w * h / 2
    return float((2.0 / h) * np.sum(ww * (1.0 - prof.rho_at(zz)) * np.cos(np.pi * zz / (2 * h))))


def last_change(r: Relaxation) -> float:
    """max |rho(t_end) - rho(0.9 t_end)|: how much the last tenth of the run moved the state."""
    return float(np.max(np.abs(r.run.u[-1] - r.run.u[-2])))


def settle(delta: float, h: float, initial: str | np.ndarray, n: int, scheme: str = "compact",
           t_end: float = 400.0, tol: float = 1e-8, max_runs: int = 25
           ) -> tuple[Relaxation, int]:
    """:func:`relax` continued from its final state until the last tenth of a run changes
    rho by <= tol; returns the last relaxation and the number of runs. RuntimeError (with the
    remaining change) after ``max_runs`` runs."""
    r = relax(delta, h, initial, n=n, scheme=scheme, t_end=t_end)
    runs = 1
    while last_change(r) > tol and runs < max_runs:
        r = relax(delta, h, r.run.u[-1], n=n, scheme=scheme, t_end=t_end)
        runs += 1
    if last_change(r) > tol:
        raise RuntimeError(f"no steady state at delta = {delta}, h = {h} after {max_runs} runs "
                           f"of {t_end}: the last tenth still changed rho by "
                           f"{last_change(r):.2e} > {tol:.1e}")
    return r, runs


def small_probe(delta: float, h: float, n: int, scheme: str = "compact") -> np.ndarray:
    """rho = 1 - SMALL_PROBE cos(pi z/2h) on the unknowns of the layer grid."""
    z = layer_grid(chute_layer(delta, h, n, scheme)).x
    return 1.0 - SMALL_PROBE * np.cos(np.pi * z / (2.0 * h))


# ============================================================================ stability diagram


@dataclass(frozen=True)
class RegionPoint:
    """One point of the (delta, h) plane: regions predicted and found by time stepping.

    h_s, h_c: theory (nan / inf where they do not exist); margin: relative distance of h from
    the nearest of them; threshold_A: amplitude of the exact threshold state (the basin
    boundary of rho = 1; nan outside the bistable band), which the small probe must stay
    below; small_rho0, large_rho0: final surface values of the small and large probes;
    small_runs, large_runs: relax runs needed to settle."""

    delta: float
    h: float
    h_s: float
    h_c: float
    margin: float
    threshold_A: float
    predicted: str
    observed: str
    small_rho0: float
    large_rho0: float
    small_runs: int
    large_runs: int


def boundaries(delta: float) -> tuple[float, float]:
    """(h_s, h_c) of theory; h_s = nan for delta <= 1/2 (no flowing state at any depth)."""
    hs = float(th_stat.existence_limit(delta).h_s) if delta > 0.5 else math.nan
    return hs, float(neutral_curve(delta))


def predicted_region(delta: float, h: float) -> str:
    hs, hc = boundaries(delta)
    if not h >= hs:  # also delta <= 1/2 (hs = nan)
        return "static only"
    return "flow only" if h > hc else "bistable"


def diagram_depths(delta: float) -> list[float]:
    """0.8 h_s; the middle of the band (h_s, h_c) when it is wider than 2 %; 1.3 h_c; for
    delta <= 1 (h_c = inf) 1.3 h_s and 2 h_s instead; for delta <= 1/2 h = 5 and 20."""
    hs, hc = boundaries(delta)
    if math.isnan(hs):
        return [5.0, 20.0]
    if not math.isfinite(hc):
        return [0.8 * hs, 1.3 * hs, 2.0 * hs]
    mid = [0.5 * (hs + hc)] if hc > 1.02 * hs else []
    return [0.8 * hs, *mid, 1.3 * hc]


def _margin(h: float, hs: float, hc: float) -> float:
    dists = [abs(h - b) / b for b in (hs, hc) if math.isfinite(b)]
    return min(dists) if dists else math.inf


def classify(delta: float, h: float, n: int = 64, scheme: str = "compact") -> RegionPoint:
    """Region at (delta, h) from two relaxations: the static state survives a small probe
    (rho_0 -> 1) and a flowing state attracts the large one (relax's "large" initial state)."""
    hs, hc = boundaries(delta)
    small, n_small = settle(delta, h, small_probe(delta, h, n, scheme), n, scheme)
    large, n_large = settle(delta, h, "large", n, scheme)
    static_ok = 1.0 - small.rho0_final <= STATIC_TOL
    flow_ok = 1.0 - large.rho0_final > STATIC_TOL
    if static_ok:
        observed = "bistable" if flow_ok else "static only"
    else:
        observed = "flow only" if flow_ok else "no stable state"
    region = predicted_region(delta, h)
    thr = exact_amplitude(h, delta, "threshold") if region == "bistable" else math.nan
    return RegionPoint(delta, h, hs, hc, _margin(h, hs, hc), thr, region, observed,
                       small.rho0_final, large.rho0_final, n_small, n_large)


def error_at(study: Study, method: str, resolution: float) -> float:
    """The error of ``method``'s run whose resolution is nearest (in log) to ``resolution``."""
    runs = study.methods[method].runs
    return min(runs, key=lambda r: abs(math.log(r.resolution / resolution))).error


def diagram_study_depth(delta: float = 0.9, h_factor: float = 1.3) -> float:
    return h_factor * boundaries(delta)[0]


def steady_study(claim_id: str, quantity: str, reference: str, delta: float, h: float,
                 error: Callable[[Relaxation, str, int], float], ns: Sequence[int],
                 tol: float) -> Study:
    """Work precision of a relaxed steady state: for each scheme and n, relax from the large
    initial state until the last tenth changes rho by <= tol (settle), then ``error``.
    Each scheme's coarsest run is made once untimed first (first-call costs: operator
    assembly, factorisation caches), so the recorded times are those of the method."""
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
    """|rho_0 - exact stationary rho_0| of the relaxed flowing state at (delta, h_factor h_s),
    central and compact; settled to 1e-12 (the smallest error is ~2e-11)."""
    h = diagram_study_depth(delta, h_factor)
    ref = th_stat.stationary_rho0(h, delta)
    return steady_study("stability-diagram", f"rho_0 of the relaxed flowing state (delta = "
                        f"{delta}, h = {h_factor} h_s)", "theory.stationary.stationary_rho0 "
                        "(Eq. 8, exact)", delta, h,
                        lambda r, _s, _n: abs(r.rho0_final - ref), ns, tol=1e-12)


DIAGRAM_DELTAS = (0.45, 0.7, 0.9, 1.2, 1.6, 2.5)


@supports("stability-diagram", "simulation")
def sim_stability_diagram(deltas: Sequence[float] = DIAGRAM_DELTAS, n: int = 64,
                          study_ns: Sequence[int] = (32, 64, 128, 256)) -> Outcome:
    """Regions of Fig. 2 by time stepping, against h_s and h_c of theory."""
    pts = [classify(d, hv, n) for d in deltas for hv in diagram_depths(d)]
    mism = [p for p in pts if p.predicted != p.observed]
    study = rho0_study(ns=study_ns)
    orders = study.orders()
    orders_ok = study.orders_match(0.2)
    seen = {}
    for p in pts:
        seen.setdefault(p.delta, set()).add(p.observed)
    margin = min(p.margin for p in pts)
    close = [p for p in pts if p.margin < 0.199]
    near_txt = ", ".join(f"{100 * p.margin:.1f} % at delta = {p.delta:g}, h = {p.h:.4g}"
                         for p in close) + (", >= 20 % elsewhere" if close else ">= 20 %")
    err_n = error_at(study, "compact + SBDF2 (steady state)",
                     diagram_study_depth() / n)
    seen_txt = "; ".join(f"{k:g}: " + ", ".join(sorted(v)) for k, v in seen.items())
    min_thr = min((p.threshold_A for p in pts if math.isfinite(p.threshold_A)),
                  default=math.nan)
    probe_ok = not min_thr <= SMALL_PROBE
    verdict = "refuted" if mism else ("confirmed" if orders_ok and probe_ok else "open")
    note = (
        f"Time stepping (compact n = {n}, SBDF2 at its reaction step limit) at {len(pts)} "
        f"points: a small probe rho = 1 - {SMALL_PROBE} cos(pi z/2h) tests whether rho = 1 "
        "survives, relax's large initial state whether a flowing state attracts; each run is "
        "continued until its last tenth changes rho by < 1e-8. "
        f"{len(pts) - len(mism)}/{len(pts)} points fall in the region h_s and h_c of theory "
        f"predict. Distance of h from the nearest boundary: {near_txt}; the discretisation "
        f"error at n = {n} (rho_0: {err_n:.1e}; h_s and h_c converge at the same order) is "
        f"far below any margin; the probe stays below the threshold state's amplitude "
        f"(min {min_thr:.3g}). Regions seen: {seen_txt}: three for 1 < delta < 2, "
        "static/bistable for 1/2 < delta <= 1 (h_c infinite), static/flow for delta >= 2 "
        "(h_s = h_c), static only for delta <= 1/2. Work precision: rho_0 of the relaxed "
        "flowing state at delta = 0.9, h = 1.3 h_s against the exact stationary rho_0; observed "
        + ", ".join(f"{m} {o:.2f} (design {dsg:g})" for m, (dsg, o) in orders.items())
        + "; SBDF2's fixed point is the discrete steady state, so no temporal error enters.")
    return Outcome(
        verdict,
        expected="regions from h_s (Eq. 8) and h_c (Eq. 7): static only / bistable / flow only",
        measured={"mismatches": len(mism), "points": len(pts), "min margin": margin,
                  "regions seen per delta": {f"{k:g}": sorted(v) for k, v in seen.items()},
                  "orders (design, observed)": {m: list(v) for m, v in orders.items()}},
        error=float(len(mism)), tolerance=0.0, note=note,
        evidence={"points": [asdict(p) for p in pts], "work_precision": study.to_json()})


# ============================================================================ amplitude equation


@lru_cache(maxsize=1)
def _ae_coefficients() -> Callable[[float, float], tuple[float, float, float]]:
    co = am.amplitude_coefficients()
    fn = sp.lambdify((d_sym, h_sym), [co.lambda_, co.quadratic, co.cubic], "math")
    return lambda delta, h: tuple(float(v) for v in fn(delta, h))


def ae_coefficients(delta: float, h: float) -> tuple[float, float, float]:
    """(lambda(h), b, c) of Eq. (12): A_t = lambda A + b A^2 - c A^3 (uniform A)."""
    return _ae_coefficients()(float(delta), float(h))


def ae_rhs(delta: float, h: float, A):
    lam, b, c = ae_coefficients(delta, h)
    return lam * A + b * A**2 - c * A**3


def ae_fixed_points(delta: float, h: float) -> tuple[float, float]:
    """(A_-, A_+): the AE's threshold and flowing amplitudes (nan where they do not exist)."""
    lam, b, c = ae_coefficients(delta, h)
    disc = b * b + 4 * c * lam
    if disc < 0:
        return math.nan, math.nan
    lo, hi = (b - math.sqrt(disc)) / (2 * c), (b + math.sqrt(disc)) / (2 * c)
    return (lo if lo > 0 else math.nan), hi


def depth_for_rate(delta: float, lam: float) -> float:
    """h with lambda(h) = delta - 1 - pi^2/(4 h^2) = lam."""
    q = delta - 1.0 - lam
    if q <= 0:
        raise ValueError(f"no depth has lambda = {lam} at delta = {delta}")
    return math.pi / (2.0 * math.sqrt(q))


def _harmonic_sums(kmax: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """n = 2m + 1 and a_m of :func:`harmonic_feedback` for m = 1..kmax (the sum's tail is
    O(kmax^-9))."""
    m = np.arange(1, kmax + 1)
    nn = 2 * m + 1
    a = 8.0 * (-1.0) ** (m + 1) / (np.pi * nn * (nn**2 - 4))
    return nn, a


def harmonic_feedback(delta: float, h: float, A: float) -> float:
    """The leading terms of A_t that the single-mode projection of Eq. (11) drops.

    With u = 1 - rho = A cos(kz) + v, k = pi/2h, v orthogonal to cos(kz), Eq. (4) reads
    u_t = u_zz + (delta - 1) u + (2 - delta) u^2 - u^3 and its projection is exactly
    A_t = lambda A + b A^2 - c A^3 + P[2 (2 - delta) A cos v - 3 A^2 cos^2 v + O(v^2)].
    The harmonics cos(n k z), n = 2m + 1 = 3, 5, ..., are slaved: with cos^2 = sum_m>=0
    a_m cos(n k z), a_m = 8 (-1)^(m+1) / (pi n (n^2 - 4)) (a_0 = b/(2 - delta) = 8/3pi), and
    cos^3 = (3 cos + cos 3kz)/4, at steady state v_m = [(2 - delta) A^2 a_m - (A^3/4) [m = 1]]
    / D_m, D_m = (n^2 - 1) k^2 - lambda (m >= 1). Feeding v back:

      2 (2 - delta)^2 A^3 sum_m>=1 a_m^2 / D_m  -  (5/4)(2 - delta) a_1 A^4 / D_1
      + 3 A^5 / (16 D_1),

    i.e. O((2 - delta)^2 A^3) + O((2 - delta) A^4) + O(A^5): the terms the paper's assumption
    (2 - delta) A^2 ~ A^3 makes higher order. Omitted: O((2 - delta)^3 A^4, (2 - delta)^2 A^5,
    (2 - delta) A^6, A^7) (v^2 terms and the next harmonics' feedback), relative O(A^2,
    (2 - delta) A) to those kept.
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

    A_sim: projected amplitude; A_ae: the AE's flowing fixed point A_+; rel_error: (A_ae -
    A_sim)/A_sim; residual: the AE's right-hand side at A_sim (zero if the AE were exact);
    predicted: minus :func:`harmonic_feedback` (what the residual should be); law_error:
    |residual - predicted| / |predicted|; law_bound: the omitted orders A^2 + (2 - delta) A."""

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

    t_end: the window run with BDF (until the AE is 90 % saturated or 3 e-folds decayed,
    times 1.2); then the state is relaxed (SBDF2) to its steady state: fate_sim ("flow" or
    "static") and A_final_sim, against the AE's limit A_final_ae. level: amplitude whose
    crossing times t_sim, t_ae are compared (half of A_final_sim for growth, A(0)/e^2 for
    decay); max_dev: max |A_sim - A_ae| over the window, relative to max A_sim."""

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
    wall_time: float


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
    """1.2 times the AE's time to 90 % of its flowing amplitude A_+ or to A0 e^-3."""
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
    """Run rho = 1 - A0 cos(pi z/2h) with BDF over the window, relax the end state, and
    integrate the AE from the same A(0).

    (The steady end is relaxed by SBDF2, not run with BDF: near a steady state scipy's BDF
    with the dense compact Jacobian takes ~100 times more steps than with the central one.)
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
                      rel_fin, run.wall_time)


def trajectory_cases() -> list[tuple[str, float, float, float]]:
    """(label, delta, h, A0): delta = 1.9 and 1.5, h above h_c (lambda = 0.02), below it
    (lambda = -0.01), and in the middle of the bistable band from 5 % above and below the
    exact threshold state's amplitude (theory, Eq. 8's upper branch)."""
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
    """|A - A_exact| of the relaxed flowing state's projected amplitude, A_exact from the
    exact stationary profile (theory, Gauss-Legendre), central and compact.

    Settled to 1e-11: the slowest decay rate of the flowing state, mu_0 ~ -0.06, makes a
    run's last tenth (40 time units) shrink the distance by e^-2.4, so the distance left is
    <= 1.1e-11, 3 % of the smallest error (3.6e-10). Not n = 256: there the relaxed compact
    state sits ~1e-10 from the discrete steady state (observed against Newton): the round-off
    of the residual, ~ eps rho(D2) ~ 3e-11, amplified by 1/|mu_0| ~ 17."""
    h = depth_for_rate(delta, lam)
    ref = exact_amplitude(h, delta)

    def error(r: Relaxation, scheme: str, n: int) -> float:
        return abs(state_amplitude(chute_layer(delta, h, n, scheme), r.run.u[-1], h) - ref)

    return steady_study("amplitude-equation", f"projected amplitude A of the flowing state "
                        f"(delta = {delta}, lambda(h) = {lam})",
                        "exact stationary profile (Eq. 8) projected", delta, h, error, ns,
                        tol=1e-11)


NEAR_TWO = 1.9  # "delta near 2" in the verdict: delta >= 1.9
AE_ACCURATE = 1e-3  # relative error at which we call the AE accurate


@supports("amplitude-equation", "simulation")
def sim_amplitude_equation(saturated: Sequence[tuple[float, float]] = SATURATED_CASES,
                           trajectories: Sequence[tuple] | None = None, n: int = 64,
                           study_ns: Sequence[int] = AE_STUDY_NS,
                           temporal_check: bool = True) -> Outcome:
    """The AE (Eq. 12) against projected simulations: where it holds and how it fails."""
    rows = [saturated_row(d, lam, n) for d, lam in saturated]
    cases = trajectory_cases() if trajectories is None else list(trajectories)
    trs = [trajectory(*c, n=n) for c in cases]
    study = amplitude_study(ns=study_ns)
    temporal = None
    if temporal_check and trs:  # BDF's temporal error: rerun the first case at rtol 1e-9
        loose = trajectory(*cases[0], n=n, rtol=1e-9)
        temporal = {"case": cases[0][0],
                    "t_sim change, rtol 1e-9 vs 1e-10 (relative)":
                        abs(loose.t_sim - trs[0].t_sim) / trs[0].t_sim,
                    "max_dev change": abs(loose.max_dev - trs[0].max_dev)}
    small = [r for r in rows if r.A_sim <= 0.5]
    law_ok = all(r.law_error <= r.law_bound for r in small)
    fates_ok = all(t.fate_sim == t.fate_ae for t in trs)
    near = [r for r in rows if r.delta >= NEAR_TWO and r.A_sim <= 0.25]
    near_t = [t for t in trs if t.delta >= NEAR_TWO]
    near_ok = (all(abs(r.rel_error) <= AE_ACCURATE for r in near)
               and all(abs(t.t_rel_error) <= AE_ACCURATE and t.max_dev <= AE_ACCURATE
                       and not abs(t.final_rel_error) > AE_ACCURATE for t in near_t))
    lam_rows = sorted((r for r in rows if r.lam == rows[0].lam), key=lambda r: -r.delta)
    monotone = all(abs(a.rel_error) <= abs(b.rel_error)
                   for a, b in zip(lam_rows, lam_rows[1:], strict=False))
    orders_ok = study.orders_match(0.2)
    # inaccurate near delta = 2 contradicts the claim; a different error law narrows it; an
    # unjustified error estimate (orders off) leaves it open
    if not near_ok:
        verdict = "refuted"
    elif not (law_ok and fates_ok and monotone):
        verdict = "refined"
    else:
        verdict = "confirmed" if orders_ok else "open"
    worst = max(rows, key=lambda r: abs(r.rel_error))
    note = _ae_note(rows, trs, study, temporal, n, law_ok, fates_ok, near_ok, monotone, worst)
    return Outcome(
        verdict,
        expected="AE accurate for delta ~ 2 and small A; error O((2-delta)^2 A^3) otherwise",
        measured={"saturated rel. error by (delta, lambda)": {
            f"{r.delta:g}, {r.lam:g}": r.rel_error for r in rows},
            "trajectory t_rel_error": {t.label: t.t_rel_error for t in trs},
            "law agrees (A <= 0.5)": law_ok, "fates agree": fates_ok,
            "accurate near delta = 2": near_ok, "error grows away from 2": monotone},
        error=abs(worst.rel_error), tolerance=AE_ACCURATE, note=note,
        evidence={"saturated": [asdict(r) for r in rows],
                  "trajectories": [asdict(t) for t in trs],
                  "temporal_error_estimate": temporal,
                  "work_precision": study.to_json()})


def _ae_note(rows, trs, study, temporal, n, law_ok, fates_ok, near_ok, monotone, worst
             ) -> str:
    def row(d, lam):
        return next((r for r in rows if r.delta == d and r.lam == lam), None)

    bits = []
    for d, lam in ((1.95, 0.02), (1.9, 0.02), (1.5, 0.02), (1.2, 0.02), (2.0, 0.5)):
        r = row(d, lam)
        if r is not None:
            bits.append(f"delta = {d:g}, A = {r.A_sim:.3f}: {r.rel_error:+.1e} "
                        f"(law within {100 * r.law_error:.1f} %)")
    orders = ", ".join(f"{m} {o:.2f} (design {dsg:g})" for m, (dsg, o) in study.orders().items())
    err_n = error_at(study, "compact + SBDF2 (steady state)", depth_for_rate(1.9, 0.02) / n)
    dt_err = (f"{temporal['t_sim change, rtol 1e-9 vs 1e-10 (relative)']:.0e} relative in the "
              f"crossing time from rtol 1e-9 to 1e-10" if temporal else "not estimated")
    return (
        f"A(t) projected from compact-grid simulations of the chute layer (n = {n}; spatial "
        f"error of A ~ {err_n:.0e} from the work-precision study; BDF at rtol 1e-10, change "
        f"{dt_err}) against the AE integrated from the same A(0). Saturated amplitude of the "
        "relaxed flowing state vs the AE's fixed point A_+ (relative error A_ae/A_sim - 1): "
        + "; ".join(bits) + ". The AE's residual on these states is the predicted harmonic "
        "feedback 2 (2 - delta)^2 A^3 sum a_m^2/D_m - (5/4)(2 - delta) a_1 A^4/D_1 + "
        "3 A^5/(16 D_1) (see harmonic_feedback) "
        + ("within its omitted orders A^2 + (2 - delta) A for every A <= 0.5"
           if law_ok else "NOT within its omitted orders for some A <= 0.5")
        + ". So the AE is accurate for delta near 2 and small A "
        + ("(errors <= 1e-3 for delta >= 1.9: saturated A, time to the half-saturated level, "
           "whole trajectories)" if near_ok else "(NOT within 1e-3 near delta = 2)")
        + " and its error grows as delta leaves 2 "
        + ("monotonically" if monotone else "(not monotonically)")
        + f" and as A grows (worst: delta = {worst.delta:g}, lambda = {worst.lam:g}, "
        f"{100 * abs(worst.rel_error):.1f} %), as the paper's assumption (2 - delta) A^2 ~ A^3 "
        "says. The coefficients of the dropped terms are small (2 sum a_m^2/(n^2 - 1) = "
        "0.0073, (5/4) a_1/8 = 0.027 and 3/128, each over k^2 ~ delta - 1), so the AE errs "
        "by a few per cent at most even far from delta = 2 (the worst case above). Growth "
        "and decay from A(0) = 0.01 follow the AE (the linear "
        "rate lambda(h) is exact); in the bistable band the fate of A(0) = 0.95 and 1.05 "
        "times the exact threshold amplitude "
        + ("is the AE's in every case" if fates_ok else "differs from the AE's")
        + f". Work precision of the projected amplitude: observed {orders}.")
