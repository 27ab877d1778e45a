"""Simulation evidence (issue #3) for the stationary flow: the flux of Eq. (10), its one-mode
form alpha h^3 A in Eq. (13), the mean-velocity scalings, the deep chute and Pouliquen's
normalisation (text after Eq. 10).

Every profile here is produced by the finite-difference simulators of Eq. (4) in
:mod:`numerics` -- Newton on the discretised chute problem (:func:`numerics.continuation.
solve_stationary`, the fold by its extended system :func:`~numerics.continuation.locate_fold`,
states at a prescribed surface value by the bordered Newton of :func:`solve_at_rho0`) and, as a
cross-check, relaxed time-stepping runs (:func:`numerics.rho_equation.relax`). Theory enters
only as the reference: the exact profiles of :func:`theory.stationary.profile` with
:func:`theory.flow.flux`, and :mod:`theory.flow_scalings`.

Quadrature. Integrals over the simulated nodal values (flux, projected amplitude) use Gregory's
rule with end corrections through fourth differences on the uniform grid (:func:`gregory`,
error O(dz^6), exact for quintics). It is two orders above the compact scheme's design order 4
(and four above central's 2), so the observed orders are those of the profiles themselves.
(``theory.flow.flux(method="spline")`` would be O(dz^4), on a par with the compact scheme, and
its Chebyshev method needs Chebyshev nodes: neither is used on simulated data.)

Time. The states are stationary solutions found by Newton (step tolerance 1e-11, so the
iteration error is ~1e-22 above round-off): no temporal error enters. The relaxed runs (SBDF2)
have the discrete stationary states as their fixed points whatever dt; their distance from the
fixed point is bounded from the last change and the decay rate (see :func:`relaxed_flux`).

Units: g sin(varphi)/eta = 1, the downhill flux J = int_{-h}^0 z^2 (1 - rho) dz >= 0 (the
``convention="downhill"`` of :mod:`theory.flow`), h in units of sqrt(D/a).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from numerics import continuation as cont
from numerics import rho_equation as rhoeq
from numerics.continuation import ChuteBVP, _bordered, _newton
from numerics.stencils import central_laplacian, compact_laplacian
from theory import flow, stationary
from theory import flow_scalings as fs

from ..registry import Outcome, supports
from ..work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)
from .scalings import _DELTAS, _fit_onset, sin_varphi

SCHEMES = {"central": (central_laplacian, 2), "compact": (compact_laplacian, 4)}
ALPHA_HAT = 2 * (math.pi**2 - 8) / math.pi**3  # alpha of Eq. (13) as printed, g sin/eta = 1
_GREGORY = (1 / 12, 1 / 24, 19 / 720, 3 / 160)  # Gregory end corrections, 1st-4th differences
_RICHARDSON_MARGIN = 2.0  # see richardson()
_REF_REL = 1e-12  # relative accuracy of the exact references (spectral profiles, ~1e-14)
_N_CHEB = 129  # Chebyshev points for the exact flux and amplitude (converged for h <= 40)
_COLLAPSE = 1.2  # as in the primary pouliquen-collapse check: curves within 20% = collapse

# ---------------------------------------------------------------------------- quadrature


def gregory(f: np.ndarray, dx: float) -> float:
    """int f over n + 1 uniform nodes by Gregory's rule: the trapezoid rule corrected at each
    end through fourth differences (error O(dx^6), exact for polynomials of degree <= 5)."""
    f = np.asarray(f, dtype=float)
    if f.ndim != 1 or f.size < 2 * len(_GREGORY) + 2:
        raise ValueError(f"Gregory's rule of order 6 needs >= {2 * len(_GREGORY) + 1} "
                         f"intervals on a 1-D grid, got shape {f.shape}")
    q = f.sum() - 0.5 * (f[0] + f[-1])
    lo, hi = f[: len(_GREGORY) + 1], f[::-1][: len(_GREGORY) + 1]
    for k, c in enumerate(_GREGORY, start=1):
        # -c_k (nabla^k f_n + (-1)^k Delta^k f_0), with nabla^k f_n = (-1)^k Delta^k of reversed f
        q -= c * (-1) ** k * (np.diff(lo, k)[0] + np.diff(hi, k)[0])
    return float(q * dx)


def flux(layer) -> float:
    """Downhill flux J = h^3 int_{-1}^0 zeta^2 (1 - rho) d zeta of Eq. (10) (z = h zeta) for a
    simulated layer (any object with uniform ``zeta`` from -1 to 0, ``rho`` there and ``h``)."""
    z = np.asarray(layer.zeta)
    return layer.h**3 * gregory(z**2 * (1.0 - np.asarray(layer.rho)), z[1] - z[0])


def amplitude(layer) -> float:
    """Projected amplitude A = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz of Eq. (11)'s mode
    (the Galerkin projection, int cos^2 = h/2), so that the ansatz has exactly A."""
    z = np.asarray(layer.zeta)
    return 2.0 * gregory((1.0 - np.asarray(layer.rho)) * np.cos(0.5 * math.pi * z), z[1] - z[0])


def vbar(layer) -> float:
    """Mean velocity J/h."""
    return flux(layer) / layer.h


# ---------------------------------------------------------------------------- references


@dataclass(frozen=True)
class ExactLayer:
    """The exact stationary layer of depth h (theory.stationary.profile), its flux (theory.flow
    .flux, Chebyshev) and projected amplitude (Clenshaw-Curtis on the same nodes)."""

    delta: float
    h: float
    rho0: float
    J: float
    A: float


@lru_cache(maxsize=256)
def exact_layer(h: float, delta: float, branch: str = "flowing") -> ExactLayer:
    """The exact layer of depth h on ``branch`` (rho_0 from Eq. 8 by theory.stationary)."""
    r0 = stationary.stationary_rho0(h, delta, branch)
    prof = stationary.profile(r0, delta)
    if abs(prof.h - h) > 1e-12 * h:
        raise RuntimeError(f"exact profile has depth {prof.h!r}, asked for {h!r}")
    zz = flow.chebyshev_grid(prof.h, _N_CHEB)
    rr = prof.rho_at(zz)
    J = flow.flux(zz, rr, 1.0, method="chebyshev", convention="downhill")
    cheb = np.polynomial.Chebyshev.fit(zz, (1 - rr) * np.cos(0.5 * math.pi * zz / prof.h),
                                       deg=zz.size - 1, domain=[-prof.h, 0.0])
    A = 2.0 / prof.h * float(cheb.integ(lbnd=-prof.h)(0.0))
    return ExactLayer(float(delta), float(h), r0, float(J), A)


# ---------------------------------------------------------------------------- simulated layers


@dataclass(frozen=True)
class Layer:
    """A simulated stationary layer (same fields as numerics.continuation.Stationary uses)."""

    delta: float
    h: float
    scheme: str
    n: int
    zeta: np.ndarray
    rho: np.ndarray
    iterations: int

    @property
    def rho0(self) -> float:
        return float(self.rho[-1])


def _interp(layer, zeta: np.ndarray) -> np.ndarray:
    """A simulated profile on another grid (a Newton start only)."""
    return CubicSpline(np.asarray(layer.zeta), np.asarray(layer.rho))(zeta)


def n_for(h: float, dz: float) -> int:
    """Intervals giving grid spacing <= dz in z on [-h, 0]."""
    return max(16, math.ceil(h / dz - 1e-9))


def solve_at_rho0(delta: float, rho0: float, n: int, scheme: str, start, tol: float = 1e-12
                  ) -> Layer:
    """The stationary layer with surface value rho0 (h unknown): Newton on G(u; h) = 0 of
    numerics.continuation (Eq. 4 stationary, times h^2 A) bordered by u_surface = rho0, from the
    layer ``start`` (any zeta, rho, h). Regular at the fold, where h(rho0) is stationary, and it
    cannot fall onto rho = 1 (rho0 < 1 is imposed). (Belongs in numerics.continuation; kept
    here because that file is not ours. It uses that module's Newton and bordering helpers.)"""
    bvp = ChuteBVP.on_grid(delta, n, SCHEMES[scheme][0])
    e = np.zeros(bvp.size)
    e[-1] = 1.0
    sl = bvp.op.grid.unknown_slice
    x0 = np.concatenate([_interp(start, bvp.zeta)[sl], [start.h]])
    x0[-2] = rho0

    def residual(y):
        return np.concatenate([bvp.residual(y[:-1], y[-1]), [y[-2] - rho0]])

    def jacobian(y):
        return _bordered(bvp.jacobian(y[:-1], y[-1]), bvp.d_dh(y[:-1], y[-1]), e, 0.0)

    sol = _newton(residual, jacobian, x0, tol, 40,
                  f"layer with rho0 = {rho0:.12g} at delta = {delta} ({scheme}, n = {n})",
                  damped=True)
    h = float(sol.x[-1])
    if not (math.isfinite(h) and h > 0):
        raise cont.ConvergenceError(f"layer with rho0 = {rho0}: Newton gave depth h = {h}")
    return Layer(float(delta), h, bvp.op.name, n, bvp.zeta, bvp.full(sol.x[:-1]),
                 sol.iterations)


@lru_cache(maxsize=32)
def coarse_branch(delta: float) -> cont.Branch:
    """The simulated flowing branch (central, n = 40) by continuation: Newton starts only."""
    return cont.flowing_branch(delta, 40)


@lru_cache(maxsize=32)
def coarse_fold(delta: float) -> cont.Fold:
    return coarse_branch(delta).folds[0]


def branch_guess(delta: float, h: float) -> Callable[[np.ndarray], np.ndarray]:
    """Newton start at depth h on the flowing side of the simulated branch (before its fold):
    the nearest coarse continuation point."""
    b = coarse_branch(delta)
    pts = np.flatnonzero(b.dparam_ds < 0)
    k = int(pts[np.argmin(np.abs(b.h[pts] - h))])
    return lambda zeta: np.interp(zeta, b.zeta, b.profiles[k])


def simulate(delta: float, h: float, n: int, scheme: str) -> cont.Stationary:
    """The flowing layer of depth h (> h_s): Newton on the discretised chute problem from the
    coarse branch; layers deeper than the branch's start from the guess of
    numerics.continuation.flowing_state (the decay from the bed into rho = 0)."""
    op = SCHEMES[scheme][0]
    if h > float(np.max(coarse_branch(delta).h)):
        return cont.flowing_state(delta, h, n, op)
    return cont.solve_stationary(delta, h, n, op, guess=branch_guess(delta, h))


# ---------------------------------------------------------------------------- studies


def richardson(res: Sequence[float], values: Sequence[float], order: float, exact: float,
               floor: float = 0.0) -> dict:
    """Richardson estimate of the finest run's error from the two finest runs,
    est = |v_f - v_c| / ((res_c/res_f)^p - 1), against the measured |v_f - exact|.

    When the error behaves as C res^q with q within 0.2 of the design order p (the study's
    order check), the true error is within a factor (r^p - 1)/(r^(p-0.2) - 1) <= 1.25 of est
    for the ratios r = sqrt 2 .. 2 used here; ``consistent`` allows a factor 2 (room for the
    next term) plus ``floor`` (the reference's own accuracy): a limit that differs from
    ``exact`` by more than the discretisation error fails it."""
    r = res[-2] / res[-1]
    est = abs(values[-1] - values[-2]) / (r**order - 1.0)
    err = abs(values[-1] - exact)
    return {"finest_error": err, "richardson_estimate": est,
            "consistent": bool(err <= _RICHARDSON_MARGIN * est + floor)}


def _timed(st: Study, method: str, order: float, points: Sequence[tuple[float, Callable]],
           error: Callable) -> list:
    """Add the runs (resolution, fn) to ``st``, timing fn(); the study records error(value).
    Returns the values."""
    vals: list = []
    for res, fn in points:
        def run(fn=fn):
            vals.append(fn())
            return error(vals[-1])
        st.add(method, order, res, run)
    return vals


def _run_series(st: Study, method: str, order: float, points: Sequence[tuple[float, Callable]],
                exact: float, scale: float) -> dict:
    """Add the runs (resolution, fn -> value) to ``st`` (error |value - exact|/scale) and
    return the values with the Richardson check of the two finest."""
    vals = [float(v) for v in _timed(st, method, order, points,
                                     lambda v: abs(float(v) - exact) / scale)]
    out = richardson([p[0] for p in points], vals, order, exact, _REF_REL * scale)
    return {"resolutions": [p[0] for p in points], "values": vals, **out}


def _fmt_orders(st: Study) -> str:
    return ", ".join(f"{m} {o[1]:.2f} (design {o[0]:g})" for m, o in st.orders().items())


def _all_consistent(detail: dict) -> bool:
    return all(v["consistent"] for v in detail.values())


# ---------------------------------------------------------------------------- flux


def flux_study(delta: float = 1.2, h: float = 6.0, ns_central=(25, 50, 100, 200),
               ns_compact=(50, 100, 200, 400)) -> tuple[Study, dict]:
    """J of simulated flowing layers at depth h against the exact layer's flux."""
    ex = exact_layer(h, delta)
    coarse_branch(delta)  # Newton starts, outside the timed runs
    st = Study("flux", "flux J (relative)",
               f"theory.flow.flux (Chebyshev, n = {_N_CHEB}) of theory.stationary.profile at "
               f"delta = {delta}, h = {h}", error_floor=1e-13)
    detail = {}
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        pts = [(h / n, lambda n=n, name=name: flux(simulate(delta, h, n, name)))
               for n in ns]
        detail[name] = _run_series(st, name, SCHEMES[name][1], pts, ex.J, ex.J)
    return st, {"delta": delta, "h": h, "exact_J": ex.J, "rho0": ex.rho0, **detail}


def relaxed_flux(delta: float = 1.2, h: float = 6.0, n: int = 64) -> dict:
    """J of the time-stepped layer (relax from a fluidised start, SBDF2) against Newton's
    state on the same grid. SBDF2's fixed points are the discrete stationary states, so the
    difference is only the distance left to the fixed point: with decay rate |mu_0| (Newton
    state's largest growth rate) and a last change c over the final tenth T/10 of the run,
    that distance is <= c / (1 - exp(mu_0 T/10)); |dJ| <= h^3/3 of it."""
    rows = {}
    for name in SCHEMES:
        run = rhoeq.relax(delta, h, "large", n=n, scheme=name)
        grid = rhoeq.chute_layer(delta, h, n, name).op.grid
        z = grid.nodes / h
        relaxed = Layer(delta, h, name, n, z, grid.full(run.run.u[-1]), 0)
        newton = cont.solve_stationary(delta, h, n, SCHEMES[name][0])
        change = float(np.max(np.abs(run.run.u[-1] - run.run.u[-2])))
        t_last = float(run.run.t[-1] - run.run.t[-2])
        mu0 = float(newton.growth_rates[0])
        dist = change / (1 - math.exp(mu0 * t_last)) if mu0 < 0 else math.inf
        J_new, J_rel = flux(newton), flux(relaxed)
        bound = (h**3 / 3) * dist / J_new + 1e-13
        rows[name] = {"J_newton": J_new, "J_relaxed": J_rel, "rel_diff": abs(J_rel / J_new - 1),
                      "bound": bound, "mu0": mu0, "converged": run.converged,
                      "ok": bool(run.converged and abs(J_rel / J_new - 1) <= bound)}
    return rows


def one_mode_rows(n: int = 200, scheme: str = "compact") -> list[dict]:
    """alpha h^3 A against J for simulated layers from near h_c to the deep chute (A
    projected from the simulated profile). Compact n = 200: discretisation errors in J and
    A <= 1e-8 relative (flux_study), far below the differences measured here."""
    cases: list[tuple[str, object]] = []
    for d in (1.2, 2.5):
        near = solve_at_rho0(d, 1 - 0.01, n, scheme, _mode_start(d, 0.01))
        cases.append((f"near h_c, delta = {d}, rho0 = 0.99", near))
    fo = cont.locate_fold(1.2, n, SCHEMES[scheme][0], coarse_fold(1.2))
    cases.append(("fold (h_s), delta = 1.2", fo))
    for d, h, what in ((1.2, 3.0, "paper's point A"), (1.07, 5.5, "paper's point B"),
                       (1.2, 6.0, "flowing"), (1.2, 20.0, "deep")):
        nn = max(n, n_for(h, 0.05))
        cases.append((f"{what}, delta = {d}, h = {h}", simulate(d, h, nn, scheme)))
    rows = []
    for label, lay in cases:
        J, A = flux(lay), amplitude(lay)
        rows.append({"state": label, "delta": lay.delta, "h": lay.h, "A": A, "J": J,
                     "alpha_h3A": ALPHA_HAT * lay.h**3 * A,
                     "alpha_h3A_over_J": ALPHA_HAT * lay.h**3 * A / J})
    return rows


@supports("flux", "simulation")
def simulate_flux(study_kw: dict | None = None, relax_kw: dict | None = None,
                  one_mode: bool = True) -> Outcome:
    st, det = flux_study(**(study_kw or {}))
    relax_rows = relaxed_flux(**(relax_kw or {}))
    table = one_mode_rows() if one_mode else []
    methods = {m: det[m] for m in SCHEMES}
    ok_orders = st.orders_match(0.2)
    ok = ok_orders and _all_consistent(methods) and all(r["ok"] for r in relax_rows.values())
    best = min(v["finest_error"] for v in methods.values()) / det["exact_J"]
    note = (
        "Simulated stationary layers (Newton on the discretised Eq. 4, central and compact "
        "schemes; downhill flux J = int z^2 (1 - rho) dz by 6th-order Gregory quadrature of the "
        "nodal values, which does not limit either order) converge to the flux of the exact "
        f"profile (delta = {det['delta']}, h = {det['h']}) at orders {_fmt_orders(st)}; "
        f"best relative error {best:.1e}, and the finest errors agree with their Richardson "
        f"estimates ({'yes' if _all_consistent(methods) else 'NO'}), so the limit is the "
        "theory's J. Relaxed time-stepping runs (SBDF2, n = 64) end on Newton's state: J "
        "differs by " + ", ".join(f"{m} {r['rel_diff']:.1e} (bound {r['bound']:.0e})"
                                  for m, r in relax_rows.items()) + ". "
    )
    if table:
        note += ("One-mode flux alpha h^3 A (A projected from the simulated profile) over J: "
                 + "; ".join(f"{r['state']}: A = {r['A']:.3g}, ratio {r['alpha_h3A_over_J']:.4f}"
                             for r in table)
                 + ". It is exact only as A -> 0 (near h_c, error O(A), see mass-conservation); "
                 "for flowing layers it is off by a few % at h ~ h_s and grows with depth: in the "
                 "deep chute J ~ h^3/3 while A -> 4/pi (rho -> 0), so the ratio tends to "
                 f"{3 * ALPHA_HAT * 4 / math.pi:.3f}.")
    note += " (The sign of Eq. 10 as printed is the analytic check's concern, not this one's.)"
    return Outcome(
        "confirmed" if ok else "open",
        expected="J of simulated layers -> J of the exact profile at the design orders",
        measured={"orders (design, observed)": st.orders(), "best relative error": best,
                  "relaxed vs Newton": {m: r["rel_diff"] for m, r in relax_rows.items()},
                  "alpha_h3A_over_J": {r["state"]: r["alpha_h3A_over_J"] for r in table}},
        error=best, tolerance=None,
        note=note if ok else "simulated flux does not converge to the theory's; " + note,
        evidence={"work_precision": st.to_json(), "convergence": det, "relaxed": relax_rows,
                  "one_mode_flux": table})


# ---------------------------------------------------------------------------- mass conservation


def _mode_start(delta: float, a: float) -> Layer:
    """Newton start for a small-amplitude layer: 1 - a cos(pi zeta/2) at the simulated branch's
    end on rho = 1 (its h_meets_static)."""
    b = coarse_branch(delta)
    z = np.linspace(-1.0, 0.0, 65)
    return Layer(delta, float(b.h_meets_static), "start", 64, z,
                 1.0 - a * np.cos(0.5 * math.pi * z), 0)


_A_SWEEP = tuple(np.geomspace(1e-3, 3e-2, 7))  # 1 - rho0 of the small-amplitude layers


def small_amplitude_defect(delta: float, a_values: Sequence[float] = _A_SWEEP,
                           n: int = 200, scheme: str = "compact") -> dict:
    """e = alpha h^3 A / J - 1 along the simulated branch next to rho = 1 (rho0 = 1 - a).

    Expected: e = c A + O(A^2), i.e. exponent 1, except at delta = 2, where the quadratic term
    of f about rho = 1, (delta - 2)(1 - rho)^2, vanishes, the profile's first correction is
    O(A^3) and e = O(A^2). The exponent is extrapolated to A -> 0 from the local slopes
    (linear in A, as the next term is one order higher), and c = lim e/A^p likewise."""
    start = _mode_start(delta, a_values[0])
    A, e, h = [], [], []
    for a in a_values:
        start = solve_at_rho0(delta, 1.0 - a, n, scheme, start)
        J, Am = flux(start), amplitude(start)
        A.append(Am)
        e.append(ALPHA_HAT * start.h**3 * Am / J - 1.0)
        h.append(start.h)
    A_, e_ = np.array(A), np.array(e)
    p_exp = 2.0 if delta == 2.0 else 1.0
    local = np.diff(np.log(np.abs(e_))) / np.diff(np.log(A_))
    mid = np.sqrt(A_[1:] * A_[:-1])
    p0 = float(np.polyfit(mid, local, 1)[1])
    c0 = float(np.polyfit(A_, e_ / A_**p_exp, 1)[1])
    return {"delta": delta, "A": A_.tolist(), "e": e_.tolist(), "h": h, "local_slopes":
            local.tolist(), "exponent_extrapolated": p0, "exponent_expected": p_exp,
            "c": c0, "A_for_1%": (0.01 / abs(c0)) ** (1 / p_exp)}


def defect_study(delta: float = 1.2, h: float = 3.0, ns_central=(20, 40, 80, 160),
                 ns_compact=(40, 57, 80, 113, 160)) -> tuple[Study, dict]:
    """The flux defect D = J - alpha h^3 A (what Eq. 13 neglects) of the simulated flowing
    layer at the paper's point A (delta = 1.2, h = 3), against the exact layer's."""
    ex = exact_layer(h, delta)
    coarse_branch(delta)  # Newton starts, outside the timed runs
    D_exact = ex.J - ALPHA_HAT * h**3 * ex.A
    st = Study("mass-conservation", "J - alpha h^3 A (relative to J)",
               f"exact profile (theory.stationary.profile) at delta = {delta}, h = {h}",
               error_floor=1e-13)
    detail = {}
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        def defect(n, name=name):
            lay = simulate(delta, h, n, name)
            return flux(lay) - ALPHA_HAT * h**3 * amplitude(lay)
        pts = [(h / n, lambda n=n, f=defect: f(n)) for n in ns]
        detail[name] = _run_series(st, name, SCHEMES[name][1], pts, D_exact, ex.J)
    return st, {"D_exact": D_exact, "J_exact": ex.J, "A_exact": ex.A, **detail}


def paper_points(n: int = 200, scheme: str = "compact") -> list[dict]:
    """e at the flowing states of the paper's Figs. 3-4 (points A and B of Fig. 2)."""
    rows = []
    for d, h, label in ((1.2, 3.0, "A (Fig. 3)"), (1.07, 5.5, "B (Fig. 4)")):
        lay = simulate(d, h, n, scheme)
        J, A = flux(lay), amplitude(lay)
        rows.append({"point": label, "delta": d, "h": h, "A": A, "J": J,
                     "e": ALPHA_HAT * h**3 * A / J - 1})
    return rows


@supports("mass-conservation", "simulation")
def simulate_mass_conservation(deltas=(1.2, 2.0, 2.5), defect_kw: dict | None = None,
                               sweep_kw: dict | None = None) -> Outcome:
    sweeps = [small_amplitude_defect(d, **(sweep_kw or {})) for d in deltas]
    st, det = defect_study(**(defect_kw or {}))
    pts = paper_points()
    methods = {m: det[m] for m in SCHEMES}
    numerics_ok = st.orders_match(0.2) and _all_consistent(methods)
    # exponent: the e values (>= 5e-8) carry discretisation errors <= 1e-10 (defect_study) and
    # the linear extrapolation leaves O(A_max^2) ~ 1e-3 in the slope; 0.02 covers both
    slopes_ok = all(abs(s["exponent_extrapolated"] - s["exponent_expected"]) <= 0.02
                    for s in sweeps)
    note = (
        "Eq. (13) takes the flux of a layer as alpha h^3 A. For simulated stationary layers "
        "(compact n = 200, Newton at prescribed surface value rho0 = 1 - a next to the neutral "
        "curve) with A their projected amplitude, the relative error e = alpha h^3 A/J - 1 "
        "vanishes as A -> 0 like "
        + "; ".join(f"delta = {s['delta']}: e = {s['c']:.3g} A^{s['exponent_expected']:g} "
                    f"(exponent {s['exponent_extrapolated']:.4f}; e < 1% for A < "
                    f"{s['A_for_1%']:.2g})" for s in sweeps)
        + ". So alpha h^3 A is the flux to leading order in A, as the derivation near the "
        "neutral curve assumes; at delta = 2 to second order, since there the quadratic term "
        "of f about rho = 1, which gives Eq. (12) its 8(2 - delta)/(3 pi) A^2, vanishes and with "
        "it the O(A^2) correction of the profile. At the paper's own "
        "operating points the flowing layers are not small: "
        + "; ".join(f"point {r['point']}: delta = {r['delta']}, h = {r['h']}, A = {r['A']:.3f}, "
                    f"e = {r['e']:+.3f}" for r in pts)
        + f". The defect J - alpha h^3 A converges at orders {_fmt_orders(st)} to the exact "
        "profile's (Richardson-consistent: "
        + ("yes" if _all_consistent(methods) else "NO") + ")."
    )
    if not numerics_ok:
        return Outcome("open", note="simulated defect does not converge to the theory's; " + note,
                       evidence={"work_precision": st.to_json(), "sweeps": sweeps,
                                 "defect": det, "paper_points": pts})
    worst = max(abs(s["exponent_extrapolated"] - s["exponent_expected"]) for s in sweeps)
    # the paper integrates Eq. (13) at points A and B: is alpha h^3 A still the flux there?
    paper_off = max(abs(r["e"]) for r in pts)
    if slopes_ok and paper_off > 0.02:
        note += (f" Verdict refined: J = alpha h^3 A holds to O(A), the derivation's assumption "
                 f"A << 1, but at the paper's own points the one-mode flux errs by up to "
                 f"{100 * paper_off:.0f}%.")
    return Outcome(
        ("refined" if paper_off > 0.02 else "confirmed") if slopes_ok else "refuted",
        expected="J = alpha h^3 A (1 + O(A)) near the neutral curve",
        measured={"e_over_A^p": {s["delta"]: s["c"] for s in sweeps},
                  "exponent": {s["delta"]: s["exponent_extrapolated"] for s in sweeps},
                  "paper_points_e": {r["point"]: r["e"] for r in pts}},
        error=worst, tolerance=0.02, note=note,
        evidence={"work_precision": st.to_json(), "sweeps": sweeps, "defect": det,
                  "paper_points": pts})


# ---------------------------------------------------------------------------- mean velocity


def vbar_s_study(delta: float = 0.8, ns_central=(20, 40, 80, 160),
                 ns_compact=(50, 71, 100, 141, 200)) -> tuple[Study, dict]:
    """vbar at the simulated fold (extended system) against theory's vbar_s(delta).

    delta = 0.8 by default: for delta >= 1.2 the compact scheme's error in vbar_s falls to the
    extended system's Newton floor (~1e-11, step tolerance 1e-12) already at n ~ 70, leaving
    no range in which to measure its order."""
    ref = fs.fold_scaling(delta)
    coarse_fold(delta)  # Newton start, outside the timed runs
    st = Study("mean-velocity-scaling", "vbar_s at the fold (relative)",
               f"theory.flow_scalings.fold_scaling({delta}).vbar_s", error_floor=1e-12)
    detail = {}
    for name, ns in (("central", ns_central), ("compact", ns_compact)):
        guess = coarse_fold(delta)

        def at_fold(n, name=name):
            nonlocal guess
            guess = cont.locate_fold(delta, n, SCHEMES[name][0], guess)
            return vbar(guess)
        pts = [(ref.h_s / n, lambda n=n, f=at_fold: f(n)) for n in ns]
        detail[name] = _run_series(st, name, SCHEMES[name][1], pts, ref.vbar_s, ref.vbar_s)
    return st, {"delta": delta, "vbar_s_theory": ref.vbar_s, **detail}


_REL_DRHO = np.geomspace(1e-4, 1e-2, 9)  # (rho0* - rho0)/rho0*: (h - h_s)/h_s ~ 1e-8 .. 1e-4


def onset_case(delta: float, n: int = 200, scheme: str = "compact") -> dict:
    """vbar - vbar_s against h - h_s on the simulated flowing branch next to its fold: layers
    at rho0 = rho0*(1 - r) (solve_at_rho0, regular at the fold), h_s and vbar_s of the same
    grid; exponent and prefactor extrapolated as in the analytic check (scalings._fit_onset)."""
    fo = cont.locate_fold(delta, n, SCHEMES[scheme][0], coarse_fold(delta))
    hs, vs = fo.h, vbar(fo)
    lay, H, V = fo, [], []
    for r in _REL_DRHO:
        lay = solve_at_rho0(delta, fo.rho0 * (1 - r), n, scheme, lay)
        H.append(lay.h)
        V.append(vbar(lay))
    H_, V_ = np.array(H), np.array(V)
    fit = _fit_onset(H_ - hs, V_ - vs, 0.5, 0.5)
    ref = fs.fold_scaling(delta)
    return {"delta": delta, "h_s": hs, "vbar_s": vs, "vbar_s_theory": ref.vbar_s,
            "C_theory": ref.coefficient, "dh_over_hs": ((H_ - hs) / hs).tolist(),
            "exponent_of_vbar": float(np.polyfit(np.log(H_ - hs), np.log(V_), 1)[0]), **fit}


def large_h_study(delta: float = 1.2, h: float = 20.0, dzs_central=(0.2, 0.1, 0.05, 0.025),
                  dzs_compact=(0.1, 0.05, 0.025, 0.0125)) -> tuple[Study, dict]:
    """vbar of the simulated deep layer against the deep-chute series of theory.flow_scalings
    (exact to round-off once rho_0 < 1e-8, i.e. h >~ 17 at delta = 1.2)."""
    ref = float(fs.deep_chute_mean_velocity(h, delta))
    coarse_branch(delta)  # outside the timed runs
    st = Study("mean-velocity-scaling", f"vbar at h = {h:g} (relative)",
               f"theory.flow_scalings.deep_chute_mean_velocity({h:g}, {delta})",
               error_floor=1e-13)
    detail = {}
    for name, dzs in (("central", dzs_central), ("compact", dzs_compact)):
        pts = [(dz, lambda dz=dz, name=name: vbar(simulate(delta, h, n_for(h, dz), name)))
               for dz in dzs]
        detail[name] = _run_series(st, name, SCHEMES[name][1], pts, ref, ref)
    return st, {"vbar_theory": ref, **detail}


def local_exponents(delta: float = 1.2, hs=(10.0, 20.0, 40.0, 80.0), dz: float = 0.05,
                    eps: float = 1e-3) -> list[dict]:
    """d log vbar / d log h of simulated layers (compact, central difference in h at the same
    n: truncation O(eps^2) ~ 1e-6, the discretisation errors at h(1 +- eps) nearly cancel)
    against that of the deep-chute series vbar = h^2/3 - b1 h + b0 - bm1/h of
    theory.flow_scalings (relative error O(rho_0^2) <= 1e-8 for h >= 10; -> 2 + 3 M0/h)."""
    c = fs.deep_chute_coefficients(delta)
    rows = []
    for h in hs:
        n = n_for(h, dz)
        vp = vbar(simulate(delta, h * (1 + eps), n, "compact"))
        vm = vbar(simulate(delta, h * (1 - eps), n, "compact"))
        n_sim = math.log(vp / vm) / math.log((1 + eps) / (1 - eps))
        n_th = h * (2 * h / 3 - c.b1 + c.bm1 / h**2) / float(fs.deep_chute_mean_velocity(h, delta))
        rows.append({"h": h, "n_grid": n, "exponent_sim": n_sim, "exponent_theory": n_th,
                     "diff": n_sim - n_th})
    return rows


@supports("mean-velocity-scaling", "simulation")
def simulate_mean_velocity(onset_deltas=(0.8, 1.2, 1.8), vs_kw: dict | None = None,
                           large_kw: dict | None = None, exp_kw: dict | None = None
                           ) -> Outcome:
    st_s, det_s = vbar_s_study(**(vs_kw or {}))
    st_l, det_l = large_h_study(**(large_kw or {}))
    onset = [onset_case(d) for d in onset_deltas]
    expo = local_exponents(**(exp_kw or {}))
    methods = {f"vbar_s {m}": det_s[m] for m in SCHEMES} | {f"large h {m}": det_l[m]
                                                            for m in SCHEMES}
    numerics_ok = st_s.orders_match(0.2) and st_l.orders_match(0.2) and _all_consistent(methods)
    # same budgets as the analytic check (fit truncation O(dH^{2q}) at dH <= 1e-4 h_s); the
    # grid's own errors cancel, h_s and vbar_s being those of the same grid
    onset_ok = all(abs(c["p_extrapolated"] - 0.5) <= 2e-3 and abs(c["C0"] / c["C_theory"] - 1)
                   <= 2e-3 for c in onset)
    # vbar_s > 0 and equal to the theory's (compact n = 200: error <= 1e-10 relative, vbar_s
    # study), so vbar tends to a finite value, not to 0
    jump = all(c["vbar_s"] > 0 and abs(c["vbar_s"] / c["vbar_s_theory"] - 1) <= 1e-9
               for c in onset)
    # exponent: FD truncation ~1e-6, grid error of vbar ~1e-8 -> |diff| <= 1e-4
    expo_ok = all(abs(r["diff"]) <= 1e-4 and r["exponent_sim"] > 2 for r in expo)
    n_loc = [r["exponent_sim"] for r in expo]
    decreasing = all(np.diff(n_loc) < 0)
    note = (
        "Simulated flowing branch (Newton/extended system on the discretised Eq. 4). (a) The "
        "fold: vbar at the simulated h_s is finite and converges to the theory's vbar_s "
        f"({det_s['vbar_s_theory']:.6g} at delta = {det_s['delta']}) "
        f"at orders {_fmt_orders(st_s)}. Next to the fold (compact n = 200, layers at "
        "prescribed rho0, (h - h_s)/h_s = 1e-8..1e-4) vbar - vbar_s ~ C (h - h_s)^p with p = "
        + ", ".join(f"{c['p_extrapolated']:.5f}" for c in onset)
        + ", C/C_theory - 1 = " + ", ".join(f"{c['C0'] / c['C_theory'] - 1:.1e}" for c in onset)
        + " (delta = " + ", ".join(str(c["delta"]) for c in onset) + "), while vbar itself has "
        "exponent " + ", ".join(f"{c['exponent_of_vbar']:.1e}" for c in onset)
        + ": the flow starts with a jump to vbar_s = "
        + ", ".join(f"{c['vbar_s']:.5g}" for c in onset) + ". (b) Large h: vbar of simulated "
        f"deep layers converges to the deep-chute series at orders {_fmt_orders(st_l)}; the "
        "local exponent d log vbar/d log h of the simulated layers is "
        + ", ".join(f"{r['exponent_sim']:.5f} (h = {r['h']:g})" for r in expo)
        + f" ({'decreasing' if decreasing else 'NOT decreasing'} towards 2 from above, matching "
        f"the theory's 2 + 3 M0/h + ... to {max(abs(r['diff']) for r in expo):.0e}). So, as "
        "the analytic check found: (h - h_s)^{1/2} holds for vbar - vbar_s, not for vbar "
        "(delta < 2), and vbar ~ h^2 at large h. (The supercritical onset, delta >= 2, where "
        "vbar -> 0, is left to the analytic check.)"
    )
    ev = {"work_precision": [st_s.to_json(), st_l.to_json()], "vbar_s": det_s,
          "large_h": det_l, "onset": onset, "local_exponents": expo}
    if not numerics_ok:
        return Outcome("open", note="simulation does not converge to the theory's numbers; "
                       + note, evidence=ev)
    ok = onset_ok and jump and expo_ok and decreasing
    return Outcome(
        "refined" if ok else "refuted",
        expected="vbar ~ (h - h_s)^{1/2} near h_s; vbar ~ h^2 for h >> 1",
        measured={"onset_exponent_of_vbar_minus_vbar_s": {c["delta"]: c["p_extrapolated"]
                                                          for c in onset},
                  "onset_exponent_of_vbar": {c["delta"]: c["exponent_of_vbar"] for c in onset},
                  "vbar_s_simulated": {c["delta"]: c["vbar_s"] for c in onset},
                  "local_exponent": {r["h"]: r["exponent_sim"] for r in expo}},
        error=max(abs(c["p_extrapolated"] - 0.5) for c in onset), tolerance=2e-3,
        note=note, evidence=ev)


# ---------------------------------------------------------------------------- deep chute


def _profile_errors(lay, delta: float) -> tuple[float, float]:
    """max |rho - rho_bl| without and with the mirror image, over the simulated nodes."""
    z = np.asarray(lay.zeta) * lay.h
    z[0] = -lay.h
    rho = np.asarray(lay.rho)
    return (float(np.max(np.abs(rho - fs.deep_chute_profile(z, lay.h, delta)))),
            float(np.max(np.abs(rho - fs.deep_chute_profile(z, lay.h, delta, image=True)))))


def deep_profile_study(delta: float = 1.2, h: float = 20.0,
                       dzs_central=(0.2, 0.1, 0.05, 0.025),
                       dzs_compact=(0.1, 0.05, 0.025, 0.0125)) -> tuple[Study, dict]:
    """Max nodal error of the simulated deep layer against the closed-form boundary layer with
    its mirror image (exact to O(rho_0^2) ~ 1e-18 at h = 20: a reference exact to round-off)."""
    coarse_branch(delta)  # outside the timed runs
    st = Study("deep-chute", f"max |rho - rho_bl| at h = {h:g}",
               f"theory.flow_scalings.deep_chute_profile(image=True), delta = {delta}",
               error_floor=1e-13)
    detail = {}
    for name, dzs in (("central", dzs_central), ("compact", dzs_compact)):
        def errors(dz, name=name):
            lay = simulate(delta, h, n_for(h, dz), name)
            return (*_profile_errors(lay, delta), float(lay.rho[-1]))
        errs = _timed(st, name, SCHEMES[name][1], [(dz, lambda dz=dz, f=errors: f(dz))
                                                   for dz in dzs], lambda v: v[1])
        detail[name] = {"dz": list(dzs), "err_with_image": [e[1] for e in errs],
                        "err_layer_only": [e[0] for e in errs], "rho0": [e[2] for e in errs],
                        "finest_error": errs[-1][1]}
    return st, {"delta": delta, "h": h, **detail}


def deep_rows(delta: float = 1.2, hs=(20.0, 30.0, 40.0), dz: float = 0.0125) -> list[dict]:
    """Finest compact layers at h = 20..40 against the closed form, with and without image."""
    rows = []
    for h in hs:
        lay = simulate(delta, h, n_for(h, dz), "compact")
        e_bl, e_img = _profile_errors(lay, delta)
        c = fs.deep_chute_coefficients(delta)
        rho0_th = c.rho0_prefactor * math.exp(-c.kappa * h)
        rows.append({"h": h, "n": lay.n, "dz": h / lay.n, "rho0_simulated": float(lay.rho[-1]),
                     "rho0_theory": rho0_th, "err_layer_only": e_bl, "err_with_image": e_img,
                     "err_layer_only_over_rho0_half": e_bl / (0.5 * rho0_th)})
    return rows


@supports("deep-chute", "simulation")
def simulate_deep_chute(study_kw: dict | None = None, rows_kw: dict | None = None) -> Outcome:
    st, det = deep_profile_study(**(study_kw or {}))
    rows = deep_rows(**(rows_kw or {}))
    compact = det["compact"]
    # the finest compact error bounds what the grid adds; the layer alone must then miss the
    # exact solution by rho_0/2 (its mirror image) to within that error
    grid_err = compact["err_with_image"][-1]
    layer_ok = all(abs(r["err_layer_only"] - 0.5 * r["rho0_theory"]) <= 2 * grid_err + 1e-15
                   for r in rows)
    # the grid error sits in the bed's boundary layer, the same at every depth for one dz
    image_ok = all(r["err_with_image"] <= 2 * grid_err + 1e-13 for r in rows)
    ok = st.orders_match(0.2) and layer_ok and image_ok
    note = (
        "Simulated deep layers (Newton on the discretised Eq. 4, uniform grids in z) converge "
        "to the closed-form boundary layer rho_bl(z + h) plus its mirror image rho_bl(h - z) "
        f"(reference exact to O(rho_0^2)) at orders {_fmt_orders(st)} (delta = {det['delta']}, "
        f"h = {det['h']:g}; max nodal error {grid_err:.1e} at dz = {compact['dz'][-1]}). At h = "
        + ", ".join(f"{r['h']:g}" for r in rows) + f" (compact, dz <= {rows[0]['dz']:.3g}) the "
        "errors are, with "
        "image: " + ", ".join(f"{r['err_with_image']:.1e}" for r in rows) + "; layer alone: "
        + ", ".join(f"{r['err_layer_only']:.2e}" for r in rows) + " against rho_0/2 = "
        + ", ".join(f"{0.5 * r['rho0_theory']:.2e}" for r in rows)
        + ". So the grid resolves the mirror image that the layer alone misses (rho_0/2) "
        "where rho_0/2 exceeds the grid error (h = "
        + (", ".join(f"{r['h']:g}" for r in rows if 0.5 * r["rho0_theory"] > 2 * grid_err)
           or "none") + "); deeper, the layer alone is exact to within the grid error."
    )
    return Outcome(
        "confirmed" if ok else "open",
        expected="simulated deep layers -> closed-form rho_bl (+ image) of Eq. (4)",
        measured={"orders (design, observed)": st.orders(),
                  "err_with_image": {r["h"]: r["err_with_image"] for r in rows},
                  "err_layer_only": {r["h"]: r["err_layer_only"] for r in rows}},
        error=grid_err, tolerance=None,
        note=note if ok else "simulated deep layers disagree with the closed form; " + note,
        evidence={"work_precision": st.to_json(), "convergence": det, "rows": rows})


# ---------------------------------------------------------------------------- Pouliquen


def _spread(curves: dict[float, np.ndarray]) -> np.ndarray:
    Y = np.array(list(curves.values()))
    return Y.max(axis=0) / Y.min(axis=0)


def pouliquen_exact(deltas, x) -> dict[float, np.ndarray]:
    """vbar/sqrt(h) at h = x h_s from exact layers (theory.stationary + theory.flow.flux)."""
    out = {}
    for d in deltas:
        hs = stationary.existence_limit(d).h_s
        out[d] = np.array([exact_layer(float(xi * hs), d).J / (xi * hs) ** 1.5 for xi in x])
    return out


def pouliquen_simulated(deltas, x, dz: float, scheme: str) -> dict[float, np.ndarray]:
    """vbar/sqrt(h) at h = x h_s(sim) on simulated branches: h_s from the simulated fold, the
    layers by Newton from x = max down, each from the previous (grids of spacing <= dz)."""
    op = SCHEMES[scheme][0]
    out = {}
    for d in deltas:
        hs = cont.locate_fold(d, n_for(coarse_fold(d).h, dz), op, coarse_fold(d)).h
        xs = sorted(x, reverse=True)
        h0 = xs[0] * hs
        lay = cont.flowing_state(d, h0, n_for(h0, dz), op)
        vals = {}
        for xi in xs:
            h = xi * hs
            lay = cont.solve_stationary(d, h, n_for(h, dz), op,
                                        guess=lambda z, p=lay: _interp(p, z))
            vals[xi] = vbar(lay) / math.sqrt(h)
        out[d] = np.array([vals[xi] for xi in x])
    return out


def pouliquen_study(deltas=_DELTAS, x=(1.5, 2.0, 3.0, 4.0, 5.0),
                    dzs_central=(0.1, 0.05, 0.025, 0.0125),
                    dzs_compact=(0.028, 0.02, 0.014, 0.01)) -> tuple[Study, dict]:
    """Spread max/min over delta of vbar/sqrt(h) at fixed h/h_s, simulated against exact.

    Resolution: grid spacing dz in z for every layer (n = ceil(h/dz), so the layers from h ~ 2.6
    to 31 are resolved alike). The compact grids start at dz = 0.028: on coarser ones the
    deep layers' errors (h ~ 30) change sign and the shallow ones still carry the closures'
    dz^5 term, and the spread, a ratio of curves, mixes both (local orders 3.6-3.8 at dz =
    0.04-0.02); below dz ~ 0.007 the errors (~1e-11) reach round-off."""
    for d in deltas:  # Newton starts, outside the timed runs
        coarse_fold(d)
    exact = _spread(pouliquen_exact(deltas, x))
    st = Study("pouliquen-collapse", "spread at fixed h/h_s (relative)",
               "exact layers (theory.stationary.profile + theory.flow.flux) at x h_s",
               error_floor=1e-12)
    detail: dict = {"x": list(x), "deltas": list(deltas), "spread_exact": exact.tolist()}
    for name, dzs in (("central", dzs_central), ("compact", dzs_compact)):
        runs = [(dz, lambda dz=dz, name=name: pouliquen_simulated(deltas, x, dz, name))
                for dz in dzs]
        all_curves = _timed(st, name, SCHEMES[name][1], runs,
                            lambda c: float(np.max(np.abs(_spread(c) / exact - 1))))
        spreads = [_spread(c) for c in all_curves]
        curves_last = all_curves[-1]
        rich = [richardson(dzs, [s[i] for s in spreads], SCHEMES[name][1], exact[i],
                           _REF_REL * exact[i]) for i in range(len(x))]
        detail[name] = {"dz": list(dzs), "spread": [s.tolist() for s in spreads],
                        "consistent": all(r["consistent"] for r in rich),
                        "richardson": rich, "curves_finest": {d: v.tolist() for d, v in
                                                              curves_last.items()}}
    return st, detail


@supports("pouliquen-collapse", "simulation")
def simulate_pouliquen(study_kw: dict | None = None) -> Outcome:
    st, det = pouliquen_study(**(study_kw or {}))
    x = np.array(det["x"])
    best = det["compact"]
    curves = {float(d): np.array(v) for d, v in best["curves_finest"].items()}
    spread_const = _spread(curves)
    spread_var = _spread({d: sin_varphi(d) * v for d, v in curves.items()})
    slopes = {d: float(np.polyfit(np.log(x), np.log(v), 1)[0]) for d, v in curves.items()}
    numerics_ok = st.orders_match(0.2) and all(det[m]["consistent"] for m in SCHEMES)
    no_collapse = spread_const.min() > _COLLAPSE and spread_var.min() > _COLLAPSE
    note = (
        "Simulated flowing branches (h_s from the simulated fold, layers by Newton at h = x h_s) "
        "for delta = " + ", ".join(f"{d:g}" for d in det["deltas"]) + ": at h/h_s = "
        + ", ".join(f"{v:g}" for v in x) + " the curves vbar/sqrt(h) differ by factors "
        + ", ".join(f"{v:.3f}" for v in spread_const) + " (max/min, sin varphi constant) and "
        + ", ".join(f"{v:.3f}" for v in spread_var) + " (sin varphi from tan varphi = phi0 + "
        "delta (phi1 - phi0), as in the analytic check): far from a collapse (< "
        f"{_COLLAPSE}). The simulated spread converges to that of the exact layers "
        + ", ".join(f"{v:.4f}" for v in det["spread_exact"]) + f" at orders {_fmt_orders(st)} "
        "(Richardson-consistent: "
        + ("yes" if all(det[m]["consistent"] for m in SCHEMES) else "NO") + "). Log-log slopes "
        "of the simulated vbar/sqrt(h) over [1.5, 5] h_s: "
        + ", ".join(f"{s:.2f}" for s in slopes.values()) + " (Pouliquen's line has 1)."
    )
    ev = {"work_precision": st.to_json(), "convergence": det,
          "spread_constant_sin": spread_const.tolist(), "spread_varying_sin": spread_var.tolist(),
          "loglog_slope": slopes}
    if not numerics_ok:
        return Outcome("open", note="simulated spread does not converge to the exact one; "
                       + note, evidence=ev)
    return Outcome(
        "confirmed" if no_collapse else "refuted",
        expected=f"no collapse: spread of vbar/sqrt(gh) at fixed h/h_s > {_COLLAPSE}",
        measured={"spread_constant_sin": [float(spread_const.min()), float(spread_const.max())],
                  "spread_varying_sin": [float(spread_var.min()), float(spread_var.max())],
                  "loglog_slope": slopes},
        error=float(min(spread_const.min(), spread_var.min())), tolerance=_COLLAPSE,
        note=note, evidence=ev)
