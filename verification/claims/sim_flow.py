"""Simulation evidence for the stationary flow: Eq. 10's flux, Eq. 13's alpha h^3 A, scalings.

It supports five claims of the text after Eq. 10: ``flux`` (Eq. 10), ``mass-conservation``
(the one-mode flux alpha h^3 A of Eq. 13), ``mean-velocity-scaling``, ``deep-chute`` and
``pouliquen-collapse``. Every profile is produced by the finite-difference simulators of
Eq. 4 in :mod:`numerics` (Newton on the discretised chute problem, the fold by its extended
system, and relaxed time-stepping runs as a cross-check); theory enters only as the
reference (:func:`theory.stationary.profile`, :func:`theory.flow.flux`,
:mod:`theory.flow_scalings`). Integrals over nodal values use Gregory's rule, O(dz^6).

Each check is ``judge_x(measure_x())``; a study that misses its design order or its
reference raises (the simulation cannot decide). The mean-velocity and Pouliquen checks use
the verdict rules of :mod:`verification.claims.scalings`. Criteria constants: ``ORDER_TOL``,
``MASS_EXP_TOL``, ``PAPER_FLUX_TOL``, ``VBAR_S_SIM_TOL``, ``LOCAL_EXP_TOL``, ``DEEP_SIM_H``,
``DEEP_SIM_DZ``, ``DEEP_GRID_MARGIN``. The runs, the criteria and their history are described
in the docs page ``docs/howto/criteria/sim_flow.md``. Units: g sin(varphi)/eta = 1, the
downhill flux J >= 0, h in units of sqrt(D/a).

Classes: :class:`ExactLayer`, :class:`SimFluxMeasurement`, :class:`SimMassMeasurement`,
:class:`SimMeanVelocityMeasurement`, :class:`SimDeepMeasurement`,
:class:`SimCollapseMeasurement`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from numerics.avalanche.params import POINTS
from numerics.rho import continuation as cont
from numerics.rho import scenes as rhoeq
from numerics.rho.grids import gregory
from numerics.rho.stencils import central_laplacian, compact_laplacian
from numerics.support import loglog_slope, off_design
from theory import flow, stationary
from theory import flow_scalings as fs

from ..registry import Outcome, falsifiers, supports
from ..studies.work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)
from . import scalings as sc
from .scalings import BRANCH_DELTAS, fit_onset, sin_varphi

__all__ = [
    "SCHEMES", "ALPHA_HAT", "ORDER_TOL", "MASS_EXP_TOL", "PAPER_FLUX_TOL", "VBAR_S_SIM_TOL",
    "LOCAL_EXP_TOL", "DEEP_SIM_H", "DEEP_SIM_DZ", "DEEP_GRID_MARGIN",
    "profile_flux", "profile_amplitude", "flux", "amplitude", "vbar", "ExactLayer",
    "exact_layer", "n_for", "near_static", "coarse_branch", "coarse_fold", "branch_guess",
    "simulate", "richardson", "flux_study", "relaxed_flux", "one_mode_rows",
    "SimFluxMeasurement", "measure_sim_flux", "judge_sim_flux", "simulate_flux",
    "small_amplitude_defect", "defect_study", "paper_points", "SimMassMeasurement",
    "measure_sim_mass_conservation", "judge_sim_mass_conservation",
    "simulate_mass_conservation", "vbar_s_study", "onset_case", "large_h_study",
    "local_exponents", "SimMeanVelocityMeasurement", "measure_sim_mean_velocity",
    "judge_sim_mean_velocity", "simulate_mean_velocity", "deep_profile_study", "deep_rows",
    "SimDeepMeasurement", "measure_sim_deep_chute", "judge_sim_deep_chute",
    "simulate_deep_chute", "pouliquen_exact", "pouliquen_simulated", "pouliquen_study",
    "SimCollapseMeasurement", "measure_sim_pouliquen", "judge_sim_pouliquen",
    "simulate_pouliquen",
]

SCHEMES = {"central": (central_laplacian, 2), "compact": (compact_laplacian, 4)}
ALPHA_HAT = 2 * (math.pi**2 - 8) / math.pi**3  # alpha of Eq. (13) as printed, g sin/eta = 1
_N_CHEB = 129  # Chebyshev points for the exact flux and amplitude (converged for h <= 40)

# ---------------------------------------------------------------------------- criteria

#: Richardson -- the finest error may be this many times the estimate (see richardson())
_RICHARDSON_MARGIN = 2.0
#: relative accuracy of the exact references (spectral profiles, ~1e-14)
_REF_REL = 1e-12
#: observed order of a study within this of the design order, or the study cannot decide
ORDER_TOL = 0.2
#: mass conservation -- exponent of e = alpha h^3 A/J - 1 in A -- the e values (>= 5e-8) carry
#: discretisation errors <= 1e-10 (defect_study) and the linear extrapolation leaves
#: O(A_max^2) ~ 1e-3 in the slope; 0.02 covers both
MASS_EXP_TOL = 0.02
#: and ``|e|`` at the paper's points A and B -- a one-mode flux within 2 % counts as the flux there
PAPER_FLUX_TOL = 0.02
#: mean velocity -- vbar_s at the simulated fold against theory's (compact n = 200 -- error
#: <= 1e-10 relative, vbar_s study)
VBAR_S_SIM_TOL = 1e-9
#: local exponents of simulated layers against the deep series -- FD truncation ~1e-6, grid
#: error of vbar ~1e-8
LOCAL_EXP_TOL = 1e-4
#: deep chute -- depths of the layer-alone comparison (delta = 1.2, compact, dz = DEEP_SIM_DZ) --
#: rho_0/2 from ~1e-4 to ~3e-7, far above the grid error (~6e-11), unlike h >= 30 where
#: rho_0/2 < 1e-14 (the h = 20, 30, 40 rows of criteria version 1 passed trivially there)
DEEP_SIM_H = (8.0, 11.0, 14.0)
DEEP_SIM_DZ = 0.0125
#: allowance -- twice the finest grid error plus the image's O(rho_0^2) (scalings.DEEP_IMAGE_COEF)
DEEP_GRID_MARGIN = 2.0

# ---------------------------------------------------------------------------- quadrature


def profile_flux(zeta: np.ndarray, rho: np.ndarray, h: float) -> float:
    """Downhill flux J = h^3 int_{-1}^0 zeta^2 (1 - rho) d zeta of Eq. 10 (z = h zeta).

    Args:
        zeta: uniform nodes from -1 to 0.
        rho: the profile at them.
        h: the layer depth.

    Returns:
        J, by Gregory's rule.
    """
    z = np.asarray(zeta)
    return h**3 * gregory(z**2 * (1.0 - np.asarray(rho)), z[1] - z[0])


def profile_amplitude(zeta: np.ndarray, rho: np.ndarray) -> float:
    """Projected amplitude A = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz of Eq. 11's mode.

    The Galerkin projection (int cos^2 = h/2), so that the ansatz has exactly A.

    Args:
        zeta: uniform nodes from -1 to 0.
        rho: the profile at them.

    Returns:
        A, by Gregory's rule.
    """
    z = np.asarray(zeta)
    return 2.0 * gregory((1.0 - np.asarray(rho)) * np.cos(0.5 * math.pi * z), z[1] - z[0])


def flux(layer) -> float:
    """:func:`profile_flux` of a simulated layer.

    Args:
        layer: a :mod:`numerics.rho.continuation` Stationary or Fold (uniform ``zeta`` from -1
            to 0, ``rho`` there and ``h``).

    Returns:
        J.
    """
    return profile_flux(layer.zeta, layer.rho, layer.h)


def amplitude(layer) -> float:
    """:func:`profile_amplitude` of a simulated layer.

    Args:
        layer: a simulated layer (see :func:`flux`).

    Returns:
        A.
    """
    return profile_amplitude(layer.zeta, layer.rho)


def vbar(layer) -> float:
    """Mean velocity J/h of a simulated layer.

    Args:
        layer: a simulated layer (see :func:`flux`).

    Returns:
        J/h.
    """
    return flux(layer) / layer.h


# ---------------------------------------------------------------------------- references


@dataclass(frozen=True)
class ExactLayer:
    """The exact stationary layer of depth h, its flux and projected amplitude.

    The profile is :func:`theory.stationary.profile`, the flux :func:`theory.flow.flux`
    (Chebyshev), the amplitude by Clenshaw-Curtis on the same nodes.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the depth.
        rho0: the surface value (Eq. 8).
        J: the downhill flux.
        A: the projected amplitude.
    """

    delta: float
    h: float
    rho0: float
    J: float
    A: float


@lru_cache(maxsize=256)
def exact_layer(h: float, delta: float, branch: str = "flowing") -> ExactLayer:
    """The exact layer of depth h on ``branch`` (rho_0 from Eq. 8 by :mod:`theory.stationary`).

    Args:
        h: the depth.
        delta: the control parameter of Eq. 4.
        branch: the branch of stationary states, e.g. ``"flowing"``.

    Returns:
        The :class:`ExactLayer` (cached).

    Raises:
        RuntimeError: if the exact profile's depth is not ``h``.
    """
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


def _interp(layer, zeta: np.ndarray) -> np.ndarray:
    """A simulated profile on another grid (a Newton start only)."""
    return CubicSpline(np.asarray(layer.zeta), np.asarray(layer.rho))(zeta)


def n_for(h: float, dz: float) -> int:
    """Intervals giving grid spacing <= dz in z on [-h, 0] (at least 16).

    Args:
        h: the depth.
        dz: the largest spacing.

    Returns:
        The number of intervals.
    """
    return max(16, math.ceil(h / dz - 1e-9))


def near_static(delta: float, rho0: float, n: int, scheme: str) -> cont.Stationary:
    """The simulated layer with surface value ``rho0`` next to rho = 1.

    By :func:`numerics.rho.continuation.solve_at_rho0` from the small-amplitude mode at the
    coarse branch's end on rho = 1 (its ``h_meets_static``).

    Args:
        delta: the control parameter of Eq. 4.
        rho0: the surface value.
        n: grid intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        The layer.
    """
    return cont.solve_at_rho0(delta, rho0, n, SCHEMES[scheme][0],
                              h=float(coarse_branch(delta).h_meets_static))


@lru_cache(maxsize=32)
def coarse_branch(delta: float) -> cont.Branch:
    """The simulated flowing branch (central, n = 40) by continuation: Newton starts only.

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        The branch (cached).
    """
    return cont.trace_flowing_branch(delta, 40)


@lru_cache(maxsize=32)
def coarse_fold(delta: float) -> cont.Fold:
    """The fold of :func:`coarse_branch`: the start of the extended system.

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        The fold (cached).
    """
    return coarse_branch(delta).folds[0]


def branch_guess(delta: float, h: float) -> Callable[[np.ndarray], np.ndarray]:
    """Newton start at depth h on the flowing side of the simulated branch (before its fold).

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.

    Returns:
        A function of ``zeta``: the nearest coarse continuation point's profile.
    """
    b = coarse_branch(delta)
    pts = np.flatnonzero(b.dparam_ds < 0)
    k = int(pts[np.argmin(np.abs(b.h[pts] - h))])
    return lambda zeta: np.interp(zeta, b.zeta, b.profiles[k])


def simulate(delta: float, h: float, n: int, scheme: str) -> cont.Stationary:
    """The simulated flowing layer of depth h (> h_s): Newton on the discretised chute problem.

    Started from the coarse branch; layers deeper than the branch start from the guess of
    :func:`numerics.rho.continuation.solve_flowing_layer` (the decay from the bed into rho = 0).

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        n: grid intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        The stationary layer.
    """
    op = SCHEMES[scheme][0]
    if h > float(np.max(coarse_branch(delta).h)):
        return cont.solve_flowing_layer(delta, h, n, op)
    return cont.solve_stationary(delta, h, n, op, guess=branch_guess(delta, h))


# ---------------------------------------------------------------------------- studies


def richardson(res: Sequence[float], values: Sequence[float], order: float, exact: float,
               floor: float = 0.0) -> dict:
    """Richardson estimate of the finest run's error from the two finest, against the measured one.

    est = ``|v_f - v_c| / ((res_c/res_f)^p - 1)``. Where the error behaves as C res^q with q
    within 0.2 of p, the true error is within a factor 1.25 of est for the ratios used here;
    ``consistent`` allows a factor 2 plus ``floor``: a limit that differs from ``exact`` by
    more than the discretisation error fails it.

    Args:
        res: the resolutions, coarsest first.
        values: the values at each.
        order: the design order p.
        exact: the reference value.
        floor: the reference's own accuracy.

    Returns:
        A dict: ``finest_error``, ``richardson_estimate`` and ``consistent``.
    """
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
    return {"resolutions": [p[0] for p in points], "values": vals, "floor": _REF_REL * scale,
            "scale": scale, **out}


def _fmt_orders(st: Study) -> str:
    return ", ".join(f"{m} {o[1]:.2f} (design {o[0]:g})" for m, o in st.orders().items())


def _all_consistent(detail: dict) -> bool:
    return all(v["consistent"] for v in detail.values())


def _order_failures(orders: dict, what: str) -> list[str]:
    """Methods whose observed order misses the design order by more than ORDER_TOL."""
    return [f"{what} {m}: observed order {orders[m][1]:.2f}, design {orders[m][0]:g}"
            for m in off_design(orders, ORDER_TOL)]


def _richardson_pairs(series: dict) -> list[tuple[float, float]]:
    """(finest error, allowed error) of each Richardson check, relative to its scale: the
    limit is the reference iff error <= allowance."""
    return [(v["finest_error"] / v["scale"],
             (_RICHARDSON_MARGIN * v["richardson_estimate"] + v["floor"]) / v["scale"])
            for v in series.values()]


def _binding(pairs) -> tuple[float, float]:
    """(error, tolerance) of the criterion farthest beyond (or nearest to) its tolerance."""
    return max(pairs, key=lambda p: p[0] / p[1] if p[1] > 0 else math.inf)


def _raise_if(bad: list[str], what: str) -> None:
    if bad:
        raise RuntimeError(f"{what}: the simulation cannot decide: " + "; ".join(bad))


# ---------------------------------------------------------------------------- flux


def flux_study(delta: float = 1.2, h: float = 6.0, ns_central=(25, 50, 100, 200),
               ns_compact=(50, 100, 200, 400)) -> tuple[Study, dict]:
    """J of simulated flowing layers at depth h against the exact layer's flux.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study` and a dict of its
        series (values, Richardson check) per scheme.
    """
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
    """J of the time-stepped layer (relaxed, SBDF2) against Newton's state on the same grid.

    SBDF2's fixed points are the discrete stationary states, so the difference is only the
    distance left to the fixed point: with decay rate ``|mu_0|`` and a last change c over the
    final interval T, at most c / (1 - exp(mu_0 T)); ``|dJ|`` is at most h^3/3 of it.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        n: grid intervals.

    Returns:
        Per scheme, a dict: both fluxes, their relative difference, the bound, mu_0, whether
        the run converged and whether the difference is within the bound.
    """
    rows = {}
    for name in SCHEMES:
        run = rhoeq.relax(delta, h, "large", n=n, scheme=name)
        grid = rhoeq.chute_layer(delta, h, n, name).op.grid
        z = grid.nodes / h
        newton = cont.solve_stationary(delta, h, n, SCHEMES[name][0])
        change = float(np.max(np.abs(run.run.u[-1] - run.run.u[-2])))
        t_last = float(run.run.t[-1] - run.run.t[-2])
        mu0 = float(newton.growth_rates[0])
        dist = change / (1 - math.exp(mu0 * t_last)) if mu0 < 0 else math.inf
        J_new, J_rel = flux(newton), profile_flux(z, grid.full(run.run.u[-1]), h)
        bound = (h**3 / 3) * dist / J_new + 1e-13
        rows[name] = {"J_newton": J_new, "J_relaxed": J_rel, "rel_diff": abs(J_rel / J_new - 1),
                      "bound": bound, "mu0": mu0, "converged": run.converged,
                      "ok": bool(run.converged and abs(J_rel / J_new - 1) <= bound)}
    return rows


def one_mode_rows(n: int = 200, scheme: str = "compact") -> list[dict]:
    """alpha h^3 A against J for simulated layers from near h_c to the deep chute.

    A is projected from the simulated profile. Compact n = 200: discretisation errors in J and
    A <= 1e-8 relative (:func:`flux_study`), far below the differences measured here.

    Args:
        n: grid intervals (at least, finer for deep layers).
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        One dict per state: label, delta, h, A, J, alpha h^3 A and its ratio to J.
    """
    cases: list[tuple[str, object]] = []
    for d in (1.2, 2.5):
        near = near_static(d, 1 - 0.01, n, scheme)
        cases.append((f"near h_c, delta = {d}, rho0 = 0.99", near))
    fo = cont.locate_fold(1.2, n, SCHEMES[scheme][0], coarse_fold(1.2))
    cases.append(("fold (h_s), delta = 1.2", fo))
    for d, h, what in ((*_point("A"), "paper's point A"), (*_point("B"), "paper's point B"),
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


@dataclass(frozen=True)
class SimFluxMeasurement:
    """What the simulated flux check measured; the judgement reads only this.

    Attributes:
        delta: the control parameter of the flux study.
        h: its depth.
        orders: observed and design orders, ``{scheme: (design, observed)}``.
        series: per scheme, the finest error with its Richardson estimate.
        relaxed: the relaxed runs against Newton's state (:func:`relaxed_flux`).
        one_mode: the one-mode table (:func:`one_mode_rows`), for the note.
        evidence: the study's JSON and series, for the report.
    """

    delta: float
    h: float
    orders: dict
    series: dict
    relaxed: dict
    one_mode: list = field(default_factory=list)
    evidence: dict = field(default_factory=dict)


def measure_sim_flux(study_kw: dict | None = None, relax_kw: dict | None = None,
                     one_mode: bool = True) -> SimFluxMeasurement:
    """Run the flux study, the relaxed runs and (optionally) the one-mode table.

    Args:
        study_kw: arguments of :func:`flux_study`.
        relax_kw: arguments of :func:`relaxed_flux`.
        one_mode: whether to compute the one-mode table.

    Returns:
        The :class:`SimFluxMeasurement`.
    """
    st, det = flux_study(**(study_kw or {}))
    relax_rows = relaxed_flux(**(relax_kw or {}))
    table = one_mode_rows() if one_mode else []
    return SimFluxMeasurement(
        det["delta"], det["h"], st.orders(), {m: det[m] for m in SCHEMES}, relax_rows, table,
        {"work_precision": st.to_json(), "convergence": det})


def judge_sim_flux(m: SimFluxMeasurement) -> Outcome:
    """The verdict on the simulated flux.

    Confirmed: J of the simulated layers converges at the design orders to the exact layer's J
    (finest error within the Richardson allowance) and the relaxed runs end on Newton's state;
    refuted: a limit differs from it, or a relaxed run ends elsewhere.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: if an order misses its design order or a relaxed run did not converge.
    """
    bad = _order_failures(m.orders, "flux")
    bad += [f"relaxed run ({k}) did not converge" for k, r in m.relaxed.items()
            if not r["converged"]]
    _raise_if(bad, "flux (simulation)")
    pairs = _richardson_pairs(m.series)
    relax_pairs = [(r["rel_diff"], r["bound"]) for r in m.relaxed.values()]
    limit_ok = all(e <= t for e, t in pairs)
    relax_ok = all(e <= t for e, t in relax_pairs)
    err, tol = _binding(pairs + relax_pairs)
    best = min(e for e, _ in pairs)
    note = (
        "Simulated stationary layers (Newton on the discretised Eq. 4, central and compact "
        "schemes; downhill flux J = int z^2 (1 - rho) dz by 6th-order Gregory quadrature of the "
        "nodal values, which does not limit either order) against the flux of the exact "
        f"profile (delta = {m.delta}, h = {m.h}): observed orders "
        + ", ".join(f"{k} {o:.2f} (design {d:g})" for k, (d, o) in m.orders.items())
        + f"; best relative error {best:.1e}; finest errors against their Richardson allowance "
        + ", ".join(f"{k} {e:.1e} <= {t:.1e}" if e <= t else f"{k} {e:.1e} > {t:.1e}"
                    for k, (e, t) in zip(m.series, pairs, strict=True))
        + (": the limit is the theory's J. " if limit_ok else
           ": the simulated layers converge to a DIFFERENT flux than the theory's J (the "
           "exact profile of theory.stationary or the simulator is wrong). ")
        + "Relaxed time-stepping runs (SBDF2) end on Newton's state: J differs by "
        + ", ".join(f"{k} {r['rel_diff']:.1e} (bound {r['bound']:.0e})"
                    for k, r in m.relaxed.items())
        + ("." if relax_ok else ": a relaxed run does NOT end on Newton's state."))
    if m.one_mode:
        tab = m.one_mode
        note += (" One-mode flux alpha h^3 A (A projected from the simulated profile) over J: "
                 + "; ".join(f"{r['state']}: A = {r['A']:.3g}, ratio {r['alpha_h3A_over_J']:.4f}"
                             for r in tab)
                 + f" (ratio {min(r['alpha_h3A_over_J'] for r in tab):.4f}-"
                 f"{max(r['alpha_h3A_over_J'] for r in tab):.4f}; the deep-chute limit J ~ h^3/3, "
                 f"A -> 4/pi gives {3 * ALPHA_HAT * 4 / math.pi:.3f}; see mass-conservation).")
    note += " (The sign of Eq. 10 as printed is the analytic check's concern, not this one's.)"
    return Outcome(
        "confirmed" if limit_ok and relax_ok else "refuted",
        expected="J of simulated layers -> J of the exact profile at the design orders",
        measured={"orders (design, observed)": m.orders, "best relative error": best,
                  "relaxed vs Newton": {k: r["rel_diff"] for k, r in m.relaxed.items()},
                  "alpha_h3A_over_J": {r["state"]: r["alpha_h3A_over_J"] for r in m.one_mode}},
        error=err, tolerance=tol, note=note,
        evidence={**m.evidence, "relaxed": m.relaxed, "one_mode_flux": m.one_mode})


@supports("flux", "simulation")
def simulate_flux(study_kw: dict | None = None, relax_kw: dict | None = None,
                  one_mode: bool = True) -> Outcome:
    """The simulation check supporting ``flux``: measure, then judge.

    Args:
        study_kw: arguments of :func:`flux_study`.
        relax_kw: arguments of :func:`relaxed_flux`.
        one_mode: whether to compute the one-mode table.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_flux(measure_sim_flux(study_kw, relax_kw, one_mode))


_FSF = "tests/test_falsify_sim_flow.py::"
falsifiers("flux", {
    _FSF + "test_sim_flux_today_converges_to_theory_confirmed": "confirmed",
    _FSF + "test_sim_flux_other_limit_refuted": "refuted",
    _FSF + "test_sim_flux_relaxed_run_elsewhere_refuted": "refuted",
})


# ---------------------------------------------------------------------------- mass conservation


_A_SWEEP = tuple(np.geomspace(1e-3, 3e-2, 7))  # 1 - rho0 of the small-amplitude layers


def small_amplitude_defect(delta: float, a_values: Sequence[float] = _A_SWEEP,
                           n: int = 200, scheme: str = "compact") -> dict:
    """e = alpha h^3 A / J - 1 along the simulated branch next to rho = 1 (rho0 = 1 - a).

    Expected: e = c A + O(A^2), i.e. exponent 1, except at delta = 2, where the quadratic term
    of f about rho = 1 vanishes and e = O(A^2). The exponent is extrapolated to A -> 0 from the
    local slopes (linear in A), and c = lim e/A^p likewise.

    Args:
        delta: the control parameter of Eq. 4.
        a_values: the values of 1 - rho0.
        n: grid intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        A dict: A, e, h and the local slopes per layer, the extrapolated and expected exponents,
        c, and the A below which e < 1 %.
    """
    A, e, h = [], [], []
    lay = None
    for a in a_values:
        lay = (near_static(delta, 1.0 - a, n, scheme) if lay is None else
               cont.solve_at_rho0(delta, 1.0 - a, n, SCHEMES[scheme][0], lay))
        J, Am = flux(lay), amplitude(lay)
        A.append(Am)
        e.append(ALPHA_HAT * lay.h**3 * Am / J - 1.0)
        h.append(lay.h)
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
    """The flux defect J - alpha h^3 A of the simulated layer, against the exact layer's.

    The defect is what Eq. 13 neglects; by default at the paper's point A (delta = 1.2, h = 3).

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study` and a dict of its
        series (values, Richardson check) per scheme.
    """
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


def _point(name: str) -> tuple[float, float]:
    """(delta, h) of the paper's point ``name`` (numerics.avalanche.params.POINTS)."""
    return POINTS[name]["delta0"], POINTS[name]["h0"]


def paper_points(n: int = 200, scheme: str = "compact") -> list[dict]:
    """e = alpha h^3 A / J - 1 at the flowing states of Figs. 3-4 (points A and B of Fig. 2).

    Args:
        n: grid intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        One dict per point: delta, h, A, J and e.
    """
    rows = []
    for d, h, label in ((*_point("A"), "A (Fig. 3)"), (*_point("B"), "B (Fig. 4)")):
        lay = simulate(d, h, n, scheme)
        J, A = flux(lay), amplitude(lay)
        rows.append({"point": label, "delta": d, "h": h, "A": A, "J": J,
                     "e": ALPHA_HAT * h**3 * A / J - 1})
    return rows


@dataclass(frozen=True)
class SimMassMeasurement:
    """What the simulated mass-conservation check measured; the judgement reads only this.

    Attributes:
        sweeps: the small-amplitude sweeps per delta (:func:`small_amplitude_defect`).
        orders: the defect study's orders, ``{scheme: (design, observed)}``.
        series: per scheme, the finest defect against the exact layer's with its Richardson
            estimate.
        paper_points: e at the paper's points A and B (:func:`paper_points`).
        evidence: the study's JSON and series, for the report.
    """

    sweeps: list
    orders: dict
    series: dict
    paper_points: list
    evidence: dict = field(default_factory=dict)


def measure_sim_mass_conservation(deltas=(1.2, 2.0, 2.5), defect_kw: dict | None = None,
                                  sweep_kw: dict | None = None) -> SimMassMeasurement:
    """Run the sweeps, the defect study and the paper's points.

    Args:
        deltas: the sweeps' delta values.
        defect_kw: arguments of :func:`defect_study`.
        sweep_kw: further arguments of :func:`small_amplitude_defect`.

    Returns:
        The :class:`SimMassMeasurement`.
    """
    sweeps = [small_amplitude_defect(d, **(sweep_kw or {})) for d in deltas]
    st, det = defect_study(**(defect_kw or {}))
    return SimMassMeasurement(sweeps, st.orders(), {m: det[m] for m in SCHEMES},
                              paper_points(), {"work_precision": st.to_json(), "defect": det})


def judge_sim_mass_conservation(m: SimMassMeasurement) -> Outcome:
    """The verdict on the one-mode flux alpha h^3 A.

    Refuted: e does not vanish as A^p with the expected p (within ``MASS_EXP_TOL``); refined:
    it does, but at the paper's points A and B ``|e|`` > ``PAPER_FLUX_TOL``; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: if the defect study misses its orders or its limit is not the exact
            layer's (the e values are then not trusted).
    """
    bad = _order_failures(m.orders, "defect")
    bad += [f"defect {k}: finest error {e:.1e} > allowance {t:.1e}"
            for k, (e, t) in zip(m.series, _richardson_pairs(m.series), strict=True) if e > t]
    _raise_if(bad, "mass-conservation (simulation)")
    worst = max(abs(s["exponent_extrapolated"] - s["exponent_expected"]) for s in m.sweeps)
    paper_off = max(abs(r["e"]) for r in m.paper_points)
    slopes_ok = worst <= MASS_EXP_TOL
    verdict = ("refuted" if not slopes_ok else
               "refined" if paper_off > PAPER_FLUX_TOL else "confirmed")
    err, tol = _binding([(worst, MASS_EXP_TOL), (paper_off, PAPER_FLUX_TOL)])
    note = (
        "Eq. (13) takes the flux of a layer as alpha h^3 A. For simulated stationary layers "
        "(compact, Newton at prescribed surface value rho0 = 1 - a next to the neutral "
        "curve) with A their projected amplitude, the relative error e = alpha h^3 A/J - 1 "
        "behaves as "
        + "; ".join(f"delta = {s['delta']}: e = {s['c']:.3g} A^p, p = "
                    f"{s['exponent_extrapolated']:.4f} (expected {s['exponent_expected']:g}; "
                    f"e < 1% for A < {s['A_for_1%']:.2g})" for s in m.sweeps)
        + f" (criterion |p - expected| <= {MASS_EXP_TOL:g}: "
        + ("met, so alpha h^3 A is the flux to leading order in A, as the derivation near the "
           "neutral curve assumes; the expected p is 2 at delta = 2, where the quadratic term "
           "of f about rho = 1 vanishes and with it the O(A^2) correction of the profile)"
           if slopes_ok else f"MISSED by {worst:.3f}: alpha h^3 A is not the flux to leading "
           "order in A)")
        + ". At the paper's own operating points: "
        + "; ".join(f"point {r['point']}: delta = {r['delta']}, h = {r['h']}, A = {r['A']:.3f}, "
                    f"e = {r['e']:+.3f}" for r in m.paper_points)
        + f" (criterion |e| <= {PAPER_FLUX_TOL:g}: "
        + ("met)" if paper_off <= PAPER_FLUX_TOL else
           f"missed: the one-mode flux errs by up to {100 * paper_off:.0f}% where the paper "
           "integrates Eq. 13)")
        + ". The defect J - alpha h^3 A converges at orders "
        + ", ".join(f"{k} {o:.2f} (design {d:g})" for k, (d, o) in m.orders.items())
        + " to the exact profile's (Richardson-consistent).")
    return Outcome(
        verdict, expected="J = alpha h^3 A (1 + O(A)) near the neutral curve",
        measured={"e_over_A^p": {s["delta"]: s["c"] for s in m.sweeps},
                  "exponent": {s["delta"]: s["exponent_extrapolated"] for s in m.sweeps},
                  "paper_points_e": {r["point"]: r["e"] for r in m.paper_points}},
        error=err, tolerance=tol, note=note,
        evidence={**m.evidence, "sweeps": m.sweeps, "paper_points": m.paper_points},
        holds=(f"to leading order in A near the neutral curve; at the paper's points the "
               f"one-mode flux errs by up to {100 * paper_off:.0f} %"
               if verdict == "refined" else ""))


@supports("mass-conservation", "simulation")
def simulate_mass_conservation(deltas=(1.2, 2.0, 2.5), defect_kw: dict | None = None,
                               sweep_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``mass-conservation``: measure, then judge.

    Args:
        deltas: the sweeps' delta values.
        defect_kw: arguments of :func:`defect_study`.
        sweep_kw: further arguments of :func:`small_amplitude_defect`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_mass_conservation(
        measure_sim_mass_conservation(deltas, defect_kw, sweep_kw))


falsifiers("mass-conservation", {
    _FSF + "test_sim_mass_today_paper_points_off_refined": "refined",
    _FSF + "test_sim_mass_paper_points_within_two_percent_confirmed": "confirmed",
    _FSF + "test_sim_mass_error_does_not_vanish_with_A_refuted": "refuted",
})


# ---------------------------------------------------------------------------- mean velocity


def vbar_s_study(delta: float = 0.8, ns_central=(20, 40, 80, 160),
                 ns_compact=(50, 71, 100, 141, 200)) -> tuple[Study, dict]:
    """vbar at the simulated fold (extended system) against theory's vbar_s(delta).

    delta = 0.8 by default: for delta >= 1.2 the compact scheme's error in vbar_s falls to the
    extended system's Newton floor (~1e-11) already at n ~ 70, leaving no range for its order.

    Args:
        delta: the control parameter of Eq. 4.
        ns_central: grid intervals of the central runs.
        ns_compact: grid intervals of the compact runs.

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study` and a dict of its
        series (values, Richardson check) per scheme.
    """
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
    """vbar - vbar_s against h - h_s on the simulated flowing branch next to its fold.

    Layers at rho0 = rho0*(1 - r) (solve_at_rho0, regular at the fold), h_s and vbar_s of the
    same grid; exponent and prefactor extrapolated as in the analytic check
    (:func:`verification.claims.scalings.fit_onset`).

    Args:
        delta: the control parameter of Eq. 4.
        n: grid intervals.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        A dict: the grid's h_s and vbar_s, theory's vbar_s and prefactor, and the fits.
    """
    op = SCHEMES[scheme][0]
    fo = cont.locate_fold(delta, n, op, coarse_fold(delta))
    hs, vs = fo.h, vbar(fo)
    lay, H, V = fo, [], []
    for r in _REL_DRHO:
        lay = cont.solve_at_rho0(delta, fo.rho0 * (1 - r), n, op, lay)
        H.append(lay.h)
        V.append(vbar(lay))
    H_, V_ = np.array(H), np.array(V)
    fit = fit_onset(H_ - hs, V_ - vs, 0.5, 0.5)
    fit_v = fit_onset(H_ - hs, V_, 0.5, 0.5)
    ref = fs.fold_scaling(delta)
    return {"delta": delta, "h_s": hs, "vbar_s": vs, "vbar_s_theory": ref.vbar_s,
            "C_theory": ref.coefficient, "dh_over_hs": ((H_ - hs) / hs).tolist(),
            "exponent_of_vbar": loglog_slope(H_ - hs, V_),
            "p_vbar_extrapolated": fit_v["p_extrapolated"], "p_vbar_error": fit_v["p_error"],
            **fit}


def large_h_study(delta: float = 1.2, h: float = 20.0, dzs_central=(0.2, 0.1, 0.05, 0.025),
                  dzs_compact=(0.1, 0.05, 0.025, 0.0125)) -> tuple[Study, dict]:
    """vbar of the simulated deep layer against the deep-chute series.

    The series is :func:`theory.flow_scalings.deep_chute_mean_velocity`, exact to round-off
    once rho_0 < 1e-8, i.e. h >~ 17 at delta = 1.2.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        dzs_central: grid spacings of the central runs.
        dzs_compact: grid spacings of the compact runs.

    Returns:
        The work-precision study and a dict of its series per scheme with theory's vbar.
    """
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
    """d log vbar / d log h of simulated layers against that of the deep-chute series.

    Compact, central difference in h at the same n (truncation O(eps^2) ~ 1e-6; the
    discretisation errors at h(1 +- eps) nearly cancel); the series vbar = h^2/3 - b1 h + b0 -
    bm1/h has relative error O(rho_0^2) <= 1e-8 for h >= 10.

    Args:
        delta: the control parameter of Eq. 4.
        hs: the depths.
        dz: the grid spacing.
        eps: the relative step in h.

    Returns:
        One dict per depth: h, n, the simulated and theory's exponents and their difference.
    """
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


@dataclass(frozen=True)
class SimMeanVelocityMeasurement:
    """What the simulated mean-velocity check measured; the judgement reads only this.

    Attributes:
        onset: :class:`verification.claims.scalings.OnsetExponents` per delta, with theory's
            prefactor and vbar_s against them.
        large: :class:`verification.claims.scalings.LargeExponent` from the local exponents of
            simulated layers.
        exponent_diffs: h -> n_sim - n_theory (the local exponents against the deep series).
        orders: the orders of the vbar_s and large-h studies.
        series: their Richardson checks.
        vbar_s_delta: the delta of the vbar_s study.
        vbar_s_theory: theory's vbar_s there.
        evidence: the studies' JSON and tables, for the report.
    """

    onset: tuple
    large: tuple
    exponent_diffs: dict
    orders: dict
    series: dict
    vbar_s_delta: float
    vbar_s_theory: float
    evidence: dict = field(default_factory=dict)


def measure_sim_mean_velocity(onset_deltas=(0.8, 1.2, 1.8), vs_kw: dict | None = None,
                              large_kw: dict | None = None, exp_kw: dict | None = None
                              ) -> SimMeanVelocityMeasurement:
    """Run the vbar_s and large-h studies, the onset cases and the local exponents.

    Args:
        onset_deltas: the deltas of the onset cases.
        vs_kw: arguments of :func:`vbar_s_study`.
        large_kw: arguments of :func:`large_h_study`.
        exp_kw: arguments of :func:`local_exponents`.

    Returns:
        The :class:`SimMeanVelocityMeasurement`.
    """
    st_s, det_s = vbar_s_study(**(vs_kw or {}))
    st_l, det_l = large_h_study(**(large_kw or {}))
    onset = [onset_case(d) for d in onset_deltas]
    expo = local_exponents(**(exp_kw or {}))
    d_large = (exp_kw or {}).get("delta", 1.2)
    hh = [r["h"] for r in expo]
    n_inf, n_err = sc.extrapolate_exponent(hh, [r["exponent_sim"] for r in expo])
    orders = {f"vbar_s {m}": o for m, o in st_s.orders().items()} | {
        f"large h {m}": o for m, o in st_l.orders().items()}
    series = {f"vbar_s {m}": det_s[m] for m in SCHEMES} | {f"large h {m}": det_l[m]
                                                            for m in SCHEMES}
    return SimMeanVelocityMeasurement(
        tuple(sc.OnsetExponents(
            c["delta"], "subcritical", c["vbar_s"], c["p_vbar_extrapolated"], c["p_vbar_error"],
            c["p_extrapolated"], c["p_error"], abs(c["C0"] / c["C_theory"] - 1),
            abs(c["vbar_s"] / c["vbar_s_theory"] - 1)) for c in onset),
        (sc.LargeExponent(d_large, n_inf, n_err, {r["h"]: r["exponent_sim"] for r in expo}),),
        {r["h"]: r["diff"] for r in expo}, orders, series, det_s["delta"],
        det_s["vbar_s_theory"],
        {"work_precision": [st_s.to_json(), st_l.to_json()], "vbar_s": det_s,
         "large_h": det_l, "onset": onset, "local_exponents": expo})


def judge_sim_mean_velocity(m: SimMeanVelocityMeasurement) -> Outcome:
    """The verdict by :func:`verification.claims.scalings.exponent_verdict` on simulated exponents.

    The supercritical onset, delta >= 2, is left to the analytic check.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: when a study misses its order or its reference, a fit cannot resolve its
            tolerance, or theory's prefactor, vbar_s or local exponents disagree.
    """
    bad = _order_failures(m.orders, "mean velocity")
    bad += [f"{k}: finest error {e:.1e} > allowance {t:.1e}"
            for k, (e, t) in zip(m.series, _richardson_pairs(m.series), strict=True) if e > t]
    bad += sc.exponent_resolution_failures(m.onset, m.large)
    bad += [f"prefactor at delta = {o.delta}: {o.prefactor_rel_error:.1e}" for o in m.onset
            if o.prefactor_rel_error > sc.PREFACTOR_TOL]
    bad += [f"vbar_s at delta = {o.delta}: {o.vbar_s_error:.1e}" for o in m.onset
            if o.vbar_s_error > VBAR_S_SIM_TOL]
    bad += [f"local exponent at h = {hv:g}: sim - theory = {d:.1e}"
            for hv, d in m.exponent_diffs.items() if abs(d) > LOCAL_EXP_TOL]
    _raise_if(bad, "mean-velocity-scaling (simulation)")
    verdict, err, tol, laws, _ = sc.exponent_verdict(m.onset, m.large)
    note = (
        "Simulated flowing branch (Newton/extended system on the discretised Eq. 4; onset: "
        "compact, layers at prescribed rho0 next to the simulated fold, h_s and vbar_s of the "
        "same grid; large h: local exponents of compact layers by central differences in h). "
        + sc.describe_exponents(m.onset, m.large, laws)
        + " Against theory: vbar at the simulated fold converges to vbar_s = "
        f"{m.vbar_s_theory:.6g} (delta = {m.vbar_s_delta}); orders "
        + ", ".join(f"{k} {o:.2f} (design {d:g})" for k, (d, o) in m.orders.items())
        + "; prefactor C/C_theory - 1 = "
        + ", ".join(f"{o.prefactor_rel_error:.1e}" for o in m.onset)
        + "; local exponents minus the deep series' "
        + ", ".join(f"{d:.0e} (h = {hv:g})" for hv, d in m.exponent_diffs.items())
        + ". (The supercritical onset, delta >= 2, where vbar -> 0, is left to the analytic "
        "check.)")
    return Outcome(
        verdict, expected="vbar ~ (h - h_s)^{1/2} near h_s; vbar ~ h^2 for h >> 1",
        measured={"onset_exponent_of_vbar": {o.delta: o.p_vbar for o in m.onset},
                  "onset_exponent_of_vbar_minus_vbar_s": {o.delta: o.p_increment
                                                          for o in m.onset},
                  "vbar_s_simulated": {o.delta: o.vbar_s for o in m.onset},
                  "large_h_exponent": {g.delta: g.n_inf for g in m.large},
                  "onset_law": laws},
        error=err, tolerance=tol, note=note, evidence=m.evidence)


@supports("mean-velocity-scaling", "simulation")
def simulate_mean_velocity(onset_deltas=(0.8, 1.2, 1.8), vs_kw: dict | None = None,
                           large_kw: dict | None = None, exp_kw: dict | None = None
                           ) -> Outcome:
    """The simulation check supporting ``mean-velocity-scaling``: measure, then judge.

    Args:
        onset_deltas: the deltas of the onset cases.
        vs_kw: arguments of :func:`vbar_s_study`.
        large_kw: arguments of :func:`large_h_study`.
        exp_kw: arguments of :func:`local_exponents`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_mean_velocity(
        measure_sim_mean_velocity(onset_deltas, vs_kw, large_kw, exp_kw))


falsifiers("mean-velocity-scaling", {
    _FSF + "test_sim_mean_velocity_today_increment_only_refined": "refined",
    _FSF + "test_sim_mean_velocity_vbar_itself_half_confirmed": "confirmed",
    _FSF + "test_sim_mean_velocity_large_h_not_two_refuted": "refuted",
})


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
    """Max nodal error of the simulated deep layer against the closed form with its image.

    The closed-form boundary layer plus its mirror image is exact to O(rho_0^2) ~ 1e-18 at
    h = 20: a reference exact to round-off.

    Args:
        delta: the control parameter of Eq. 4.
        h: the depth.
        dzs_central: grid spacings of the central runs.
        dzs_compact: grid spacings of the compact runs.

    Returns:
        The work-precision study and a dict of the errors (with and without the image) and
        rho_0 per scheme and spacing.
    """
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


def deep_rows(delta: float = 1.2, hs=DEEP_SIM_H, dz: float = DEEP_SIM_DZ) -> list[dict]:
    """Finest compact layers at depths ``hs`` against the closed form, with and without image.

    Args:
        delta: the control parameter of Eq. 4.
        hs: the depths.
        dz: the grid spacing.

    Returns:
        One dict per depth: the grid, simulated and theory's rho_0, both errors.
    """
    rows = []
    for h in hs:
        lay = simulate(delta, h, n_for(h, dz), "compact")
        e_bl, e_img = _profile_errors(lay, delta)
        c = fs.deep_chute_coefficients(delta)
        rho0_th = c.rho0_prefactor * math.exp(-c.kappa * h)
        rows.append({"h": h, "n": lay.n, "dz": h / lay.n, "rho0_simulated": float(lay.rho[-1]),
                     "rho0_theory": rho0_th, "err_layer_only": e_bl, "err_with_image": e_img,
                     "err_layer_only_over_rho0_half": e_bl / (0.5 * float(lay.rho[-1]))})
    return rows


@dataclass(frozen=True)
class SimDeepMeasurement:
    """What the simulated deep-chute check measured; the judgement reads only this.

    Attributes:
        delta: the control parameter of the study.
        h_study: the study's depth.
        orders: the study's orders, ``{scheme: (design, observed)}``.
        grid_error: the finest max nodal error against the closed form with image.
        rows: the rows at ``DEEP_SIM_H`` (:func:`deep_rows`).
        evidence: the study's JSON, for the report.
    """

    delta: float
    h_study: float
    orders: dict
    grid_error: float
    rows: list
    evidence: dict = field(default_factory=dict)


def measure_sim_deep_chute(study_kw: dict | None = None, rows_kw: dict | None = None
                           ) -> SimDeepMeasurement:
    """Run the deep-profile study and the rows.

    Args:
        study_kw: arguments of :func:`deep_profile_study`.
        rows_kw: arguments of :func:`deep_rows`.

    Returns:
        The :class:`SimDeepMeasurement`.
    """
    st, det = deep_profile_study(**(study_kw or {}))
    rows = deep_rows(**(rows_kw or {}))
    return SimDeepMeasurement(det["delta"], det["h"], st.orders(),
                              det["compact"]["err_with_image"][-1], rows,
                              {"work_precision": st.to_json(), "convergence": det})


def _deep_allowance(m: SimDeepMeasurement, r: dict) -> float:
    return (DEEP_GRID_MARGIN * m.grid_error + sc.DEEP_IMAGE_COEF * r["rho0_simulated"] ** 2
            + 1e-13)


def judge_sim_deep_chute(m: SimDeepMeasurement) -> Outcome:
    """The verdict on the simulated deep layers.

    Confirmed: at every depth the closed-form layer misses the simulated profile by its mirror
    image rho_0/2 and the layer with image matches it, both within twice the grid error plus
    the O(rho_0^2) interaction; refuted otherwise.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: if the study misses its orders or a depth is uninformative (rho_0/2 not
            ``DEEP_INFORMATIVE`` times above the allowance).
    """
    bad = _order_failures(m.orders, "deep profile")
    bad += [f"h = {r['h']:g}: rho_0/2 = {0.5 * r['rho0_simulated']:.1e} within "
            f"{sc.DEEP_INFORMATIVE:g} x the allowance {_deep_allowance(m, r):.1e}"
            for r in m.rows
            if 0.5 * r["rho0_simulated"] < sc.DEEP_INFORMATIVE * _deep_allowance(m, r)]
    _raise_if(bad, "deep-chute (simulation)")
    pairs = []
    for r in m.rows:
        a = _deep_allowance(m, r)
        pairs += [(abs(r["err_layer_only"] - 0.5 * r["rho0_simulated"]), a),
                  (r["err_with_image"], a)]
    ok = all(e <= t for e, t in pairs)
    err, tol = _binding(pairs)
    note = (
        "Simulated deep layers (Newton on the discretised Eq. 4, uniform grids in z) against the "
        "closed-form boundary layer rho_bl(z + h) plus its mirror image rho_bl(h - z) "
        "(reference exact to O(rho_0^2)): orders "
        + ", ".join(f"{k} {o:.2f} (design {d:g})" for k, (d, o) in m.orders.items())
        + f" (delta = {m.delta}, h = {m.h_study:g}; finest max nodal error {m.grid_error:.1e}). "
        "At h = " + ", ".join(f"{r['h']:g}" for r in m.rows)
        + f" (compact, dz <= {max(r['dz'] for r in m.rows):.3g}): simulated rho_0 = "
        + ", ".join(f"{r['rho0_simulated']:.2e}" for r in m.rows)
        + "; error of the layer alone " + ", ".join(f"{r['err_layer_only']:.3e}" for r in m.rows)
        + " against rho_0/2 = " + ", ".join(f"{0.5 * r['rho0_simulated']:.3e}" for r in m.rows)
        + "; with the image " + ", ".join(f"{r['err_with_image']:.1e}" for r in m.rows)
        + f". Allowance {DEEP_GRID_MARGIN:g} x grid error + {sc.DEEP_IMAGE_COEF:g} rho_0^2: "
        + ("both within it at every depth: the simulated deep layers are the closed form plus "
           "its image, and the layer alone misses exactly the image." if ok else
           "NOT within it: the simulated deep layers are not the closed form (+ image).")
        + " (Before issue 9 the rows were at h = 20, 30, 40, where from h = 30 on rho_0/2 lies "
        "below the grid error and the layer-alone comparison could not fail; the verdict "
        "could only be confirmed or open.)")
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="simulated deep layers -> closed-form rho_bl (+ image) of Eq. (4)",
        measured={"orders (design, observed)": m.orders,
                  "err_with_image": {r["h"]: r["err_with_image"] for r in m.rows},
                  "err_layer_only": {r["h"]: r["err_layer_only"] for r in m.rows}},
        error=err, tolerance=tol, note=note, evidence={**m.evidence, "rows": m.rows})


@supports("deep-chute", "simulation")
def simulate_deep_chute(study_kw: dict | None = None, rows_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``deep-chute``: measure, then judge.

    Args:
        study_kw: arguments of :func:`deep_profile_study`.
        rows_kw: arguments of :func:`deep_rows`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_deep_chute(measure_sim_deep_chute(study_kw, rows_kw))


falsifiers("deep-chute", {
    _FSF + "test_sim_deep_today_layer_plus_image_confirmed": "confirmed",
    _FSF + "test_sim_deep_layer_off_refuted": "refuted",
})


# ---------------------------------------------------------------------------- Pouliquen


def _spread(curves: dict[float, np.ndarray]) -> np.ndarray:
    Y = np.array(list(curves.values()))
    return Y.max(axis=0) / Y.min(axis=0)


def pouliquen_exact(deltas, x) -> dict[float, np.ndarray]:
    """vbar/sqrt(h) at h = x h_s from exact layers (theory.stationary, theory.flow.flux).

    Args:
        deltas: the branches' delta values.
        x: the values of h/h_s.

    Returns:
        delta -> the curve at ``x``.
    """
    out = {}
    for d in deltas:
        hs = stationary.existence_limit(d).h_s
        out[d] = np.array([exact_layer(float(xi * hs), d).J / (xi * hs) ** 1.5 for xi in x])
    return out


def pouliquen_simulated(deltas, x, dz: float, scheme: str) -> dict[float, np.ndarray]:
    """vbar/sqrt(h) at h = x h_s(sim) on simulated branches.

    h_s from the simulated fold; the layers by Newton from the largest x down, each from the
    previous (grids of spacing <= dz).

    Args:
        deltas: the branches' delta values.
        x: the values of h/h_s.
        dz: the largest grid spacing.
        scheme: ``"central"`` or ``"compact"``.

    Returns:
        delta -> the curve at ``x``.
    """
    op = SCHEMES[scheme][0]
    out = {}
    for d in deltas:
        hs = cont.locate_fold(d, n_for(coarse_fold(d).h, dz), op, coarse_fold(d)).h
        xs = sorted(x, reverse=True)
        h0 = xs[0] * hs
        lay = cont.solve_flowing_layer(d, h0, n_for(h0, dz), op)
        vals = {}
        for xi in xs:
            h = xi * hs
            lay = cont.solve_stationary(d, h, n_for(h, dz), op,
                                        guess=lambda z, p=lay: _interp(p, z))
            vals[xi] = vbar(lay) / math.sqrt(h)
        out[d] = np.array([vals[xi] for xi in x])
    return out


def pouliquen_study(deltas=BRANCH_DELTAS, x=(1.5, 2.0, 3.0, 4.0, 5.0),
                    dzs_central=(0.1, 0.05, 0.025, 0.0125),
                    dzs_compact=(0.028, 0.02, 0.014, 0.01)) -> tuple[Study, dict]:
    """Spread max/min over delta of vbar/sqrt(h) at fixed h/h_s, simulated against exact.

    Every layer at grid spacing <= dz (n = ceil(h/dz)). The compact grids start at dz = 0.028:
    on coarser ones the deep and shallow layers' errors mix in the spread; below dz ~ 0.007 the
    errors reach round-off.

    Args:
        deltas: the branches' delta values.
        x: the values of h/h_s.
        dzs_central: grid spacings of the central runs.
        dzs_compact: grid spacings of the compact runs.

    Returns:
        The work-precision study and a dict of the spreads, Richardson checks and finest
        curves per scheme.
    """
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


@dataclass(frozen=True)
class SimCollapseMeasurement:
    """What the simulated collapse check measured; the judgement reads only this.

    Attributes:
        x: the values of h/h_s.
        deltas: the branches' delta values.
        spread_constant: the spread max/min over delta (finest compact grids), sin(varphi)
            constant.
        spread_varying: the same with sin(varphi) from the angle.
        loglog_slope: the log-log slopes of the simulated curves.
        spread_exact: the exact layers' spread.
        orders: the study's orders, ``{scheme: (design, observed)}``.
        consistent: per scheme, whether the spread converges to the exact one (Richardson).
        evidence: the study's JSON, for the report.
    """

    x: tuple
    deltas: tuple
    spread_constant: tuple
    spread_varying: tuple
    loglog_slope: dict
    spread_exact: tuple
    orders: dict
    consistent: dict
    evidence: dict = field(default_factory=dict)


def measure_sim_pouliquen(study_kw: dict | None = None) -> SimCollapseMeasurement:
    """Run the Pouliquen study and read the finest compact curves.

    Args:
        study_kw: arguments of :func:`pouliquen_study`.

    Returns:
        The :class:`SimCollapseMeasurement`.
    """
    st, det = pouliquen_study(**(study_kw or {}))
    x = np.array(det["x"])
    curves = {float(d): np.array(v) for d, v in det["compact"]["curves_finest"].items()}
    spread_const = _spread(curves)
    spread_var = _spread({d: sin_varphi(d) * v for d, v in curves.items()})
    slopes = {d: loglog_slope(x, v) for d, v in curves.items()}
    return SimCollapseMeasurement(
        tuple(det["x"]), tuple(det["deltas"]), tuple(spread_const.tolist()),
        tuple(spread_var.tolist()), slopes, tuple(det["spread_exact"]), st.orders(),
        {m: det[m]["consistent"] for m in SCHEMES},
        {"work_precision": st.to_json(), "convergence": det})


def judge_sim_pouliquen(m: SimCollapseMeasurement) -> Outcome:
    """The verdict by :func:`verification.claims.scalings.collapse_verdict` on simulated spreads.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: if the study misses its orders or its spread does not converge to the
            exact layers'.
    """
    bad = _order_failures(m.orders, "spread")
    bad += [f"{k}: spread does not converge to the exact layers'" for k, ok in
            m.consistent.items() if not ok]
    _raise_if(bad, "pouliquen-collapse (simulation)")
    spreads = {"sin(varphi) constant": m.spread_constant,
               "sin(varphi) from the angle": m.spread_varying}
    verdict, err, tol = sc.collapse_verdict(spreads)
    note = (
        "Simulated flowing branches (h_s from the simulated fold, layers by Newton at h = x h_s) "
        "for delta = " + ", ".join(f"{d:g}" for d in m.deltas) + " at h/h_s = "
        + ", ".join(f"{v:g}" for v in m.x) + ": spread max/min over delta of vbar/sqrt(h) "
        + ", ".join(f"{v:.3f}" for v in m.spread_constant) + " (sin varphi constant), "
        + ", ".join(f"{v:.3f}" for v in m.spread_varying) + " (sin varphi from tan varphi = "
        "phi0 + delta (phi1 - phi0), as in the analytic check). "
        + sc.describe_collapse(verdict, spreads, m.x)
        + " The simulated spread converges to that of the exact layers "
        + ", ".join(f"{v:.4f}" for v in m.spread_exact) + " at orders "
        + ", ".join(f"{k} {o:.2f} (design {d:g})" for k, (d, o) in m.orders.items())
        + " (Richardson-consistent). Log-log slopes of the simulated vbar/sqrt(h) over "
        f"[{m.x[0]:g}, {m.x[-1]:g}] h_s: "
        + ", ".join(f"{s:.2f}" for s in m.loglog_slope.values()) + " (Pouliquen's line has 1).")
    sc_, sv = np.asarray(m.spread_constant), np.asarray(m.spread_varying)
    return Outcome(
        verdict,
        expected=f"no collapse: spread of vbar/sqrt(gh) over delta at fixed h/h_s > "
                 f"{sc.COLLAPSE_SPREAD:g}",
        measured={"spread_constant_sin": [float(sc_.min()), float(sc_.max())],
                  "spread_varying_sin": [float(sv.min()), float(sv.max())],
                  "loglog_slope": m.loglog_slope},
        error=err, tolerance=tol, note=note,
        evidence={**m.evidence, "spread_constant_sin": list(m.spread_constant),
                  "spread_varying_sin": list(m.spread_varying),
                  "loglog_slope": m.loglog_slope})


@supports("pouliquen-collapse", "simulation")
def simulate_pouliquen(study_kw: dict | None = None) -> Outcome:
    """The simulation check supporting ``pouliquen-collapse``: measure, then judge.

    Args:
        study_kw: arguments of :func:`pouliquen_study`.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_sim_pouliquen(measure_sim_pouliquen(study_kw))


falsifiers("pouliquen-collapse", {
    _FSF + "test_sim_pouliquen_today_far_apart_confirmed": "confirmed",
    _FSF + "test_sim_pouliquen_collapse_refuted": "refuted",
})
