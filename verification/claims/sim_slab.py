"""Simulation evidence for the amplitude equation's x-dependence (Eq. 12): slab fronts.

A flowing region of the chute slab (Eq. 4 on (x, z), :mod:`numerics.rho.chute_slab`) spreads
into the static layer or shrinks, at a speed the amplitude equation (AE) predicts as that of
its exact front, v = sqrt(c/2)(A_2 - 2 A_1) (:func:`theory.amplitude.amplitude_front`). The
cases fix (delta, alpha), alpha = -lambda(h) c/b^2 either side of the Maxwell point 2/9, in
the AE's own units; the AE's deviation in those units should vanish like (2 - delta)^2 as
delta -> 2. Each speed carries an error budget from reruns (dt, nz, nx, the fit), a
cross-check by the energy balance of Eq. 4, and an x-resolution work-precision study.

The check supports the claim ``amplitude-equation``: it is
``judge_slab_fronts(measure_slab_fronts())``, the judgement reading only the
:class:`SlabMeasurement`. Criteria constants: ``ALPHA_SPREAD``, ``ALPHA_SHRINK``,
``DELTAS``, ``MAXWELL_DELTAS``, ``RESOLVED_FACTOR``, ``SIGN_FACTOR``, ``ENERGY_FACTOR``,
``ORDER_TOL``, ``EXPONENT_MIN``. The cases, the error budget, the criteria and their history
are described in the docs page ``docs/howto/criteria/sim_slab.md``.

Classes: :class:`SlabCase` (one case with its sizes), :class:`SlabMeasurement` (what the
check measured).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from numerics.avalanche.params import eq12_coefficients
from numerics.rho import chute_slab as slab
from numerics.rho.stencils import compact_laplacian
from numerics.support import loglog_slope, off_design
from theory import amplitude as am

from ..registry import Outcome, falsifiers, supports
from ..studies.work_precision import Study
from . import analytic  # noqa: F401  (registers the claims supported here)

__all__ = ["CLAIM", "ALPHA_SPREAD", "ALPHA_SHRINK", "DELTAS", "MAXWELL_DELTAS",
           "RESOLVED_FACTOR", "SIGN_FACTOR", "ENERGY_FACTOR", "ORDER_TOL", "EXPONENT_MIN",
           "SlabCase", "default_nz", "slab_case", "run_case", "measure_case",
           "resolution_study", "maxwell_depth", "SlabMeasurement", "measure_slab_fronts",
           "resolved", "judge_facts", "judge", "judge_slab_fronts", "simulate_slab_fronts"]

CLAIM = "amplitude-equation"

# --------------------------------------------------------------------------- criteria
ALPHA_SPREAD, ALPHA_SHRINK = 0.2, 0.24  # either side of the Maxwell point alpha = 2/9
#: the cases -- toward delta = 2, where the AE's error should vanish, in steps the exponent fit
#: resolves (2 - delta from 0.6 down to 0.1)
DELTAS = (1.9, 1.8, 1.6, 1.4)
#: where the exact Maxwell depth of the slab is compared with the AE's (reported, not judged)
MAXWELL_DELTAS = (1.9, 1.6, 1.4)
#: a deviation from the AE counts as resolved beyond twice the case's error bound (the bound
#: adds four estimates, each taken conservatively; the factor 2 guards against their
#: underestimate)
RESOLVED_FACTOR = 2.0
#: the direction of motion is measured where ``|v_slab|`` exceeds the case's error bound
SIGN_FACTOR = 1.0
#: the energy-balance speed (independent of the fit) must agree with the fitted speed within
#: the case's error bound
ENERGY_FACTOR = 1.0
#: observed orders of the x-resolution study within 0.2 of design (2 central, 4 compact) --
#: over a factor 2-2.8 in resolution the pre-asymptotic drift of the slope is ~0.1
ORDER_TOL = 0.2
#: the AE's deviation must fall at least like (2 - delta)^1.5 -- the dropped harmonics predict
#: 2; 1.5 allows a drift of 0.5 of the fitted slope over 2 - delta in [0.1, 0.6] and excludes
#: order 1
EXPONENT_MIN = 1.5


def _coefficients(delta: float) -> tuple[float, float]:
    """(b, c) of Eq. (12) at delta (derived by theory.amplitude; :func:`eq12_coefficients`)."""
    co = eq12_coefficients()
    return float(co.quadratic(delta)), co.cubic


@dataclass(frozen=True)
class SlabCase:
    """One (delta, alpha) case with its AE prediction and the simulation's sizes, in AE units.

    Length L = (back + travel + ahead) front widths W = 1/kappa, initial half-width back
    (+ travel if it shrinks) widths, run T = t_gaps / gamma with gamma the AE front's slowest
    relaxation rate min(``|lambda|``, c A_2 (A_2 - A_1)), step dt_gap / gamma.

    Attributes:
        delta: the control parameter of Eq. 4.
        alpha: the scaled growth rate -lambda(h) c/b^2.
        h: the layer depth with that rate.
        front: the AE's exact front (:class:`theory.amplitude.AmplitudeFront`).
        V_star: the AE's speed unit b/sqrt(2c).
        gamma: the AE front's slowest relaxation rate.
        W: the front width 1/kappa.
        T: the run's duration.
        length: the domain length L.
        width: the flowing region's initial half-width.
        nx: intervals in x.
        nz: intervals in z.
        dt: the time step.
    """

    delta: float
    alpha: float
    h: float
    front: am.AmplitudeFront
    V_star: float
    gamma: float
    W: float
    T: float
    length: float
    width: float
    nx: int
    nz: int
    dt: float


def default_nz(delta: float) -> int:
    """The z intervals of a case at ``delta``.

    The z error shifts lambda by O(dz^4), and v by dv/dlambda ~ 1/b, i.e. relatively by
    dz^4 / b^2; nz ~ (2 - delta)^(-1/2) keeps it fixed (nz = 32 at delta = 1.6 gives ~5e-6,
    measured), in multiples of 8, at least 32.

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        The number of z intervals.
    """
    s = 2.0 - delta
    return max(32, 8 * math.ceil(4.0 * math.sqrt(0.4 / s)))


def slab_case(delta: float, alpha: float, ppw: float = 4.0, nz: int | None = None,
              back: float = 18.0, ahead: float = 14.0, t_gaps: float = 10.0,
              dt_gap: float = 0.025) -> SlabCase:
    """The case (delta, alpha): depth h with lambda(h) = -alpha b^2/c, AE front, sizes.

    The defaults are those of the docs page's set-up (the edge's mirror image, the far field,
    the fit's transient and SBDF2's error each below ~1e-4 relative).

    Args:
        delta: the control parameter of Eq. 4.
        alpha: the scaled growth rate -lambda(h) c/b^2.
        ppw: points per front width in x.
        nz: z intervals (None: :func:`default_nz`).
        back: front widths between the centre and the edge.
        ahead: front widths of static layer ahead of the front.
        t_gaps: the run's length in relaxation times 1/gamma.
        dt_gap: the step in units of 1/gamma.

    Returns:
        The :class:`SlabCase`.
    """
    b, c = _coefficients(delta)
    lam = -alpha * b * b / c
    h = eq12_coefficients().depth_for_rate(delta, lam)
    fr = am.amplitude_front(delta, h)
    gamma = min(abs(fr.lambda_), c * fr.A_2 * (fr.A_2 - fr.A_1))
    W, T = 1.0 / fr.kappa, t_gaps / gamma
    travel = abs(fr.v) * T
    width = back * W + (travel if fr.v < 0 else 0.0)
    length = width + (travel if fr.v > 0 else 0.0) + ahead * W
    nx = 2 * round(length / W * ppw / 2)
    return SlabCase(delta, alpha, h, fr, b / math.sqrt(2 * c), gamma, W, T, length, width,
                    nx, default_nz(delta) if nz is None else nz, dt_gap / gamma)


def run_case(case: SlabCase, nx: int | None = None, nz: int | None = None,
             dt: float | None = None, scheme=("compact", "compact")) -> slab.SlabFront:
    """The slab run of a case, optionally at another resolution or step.

    Args:
        case: the case.
        nx: x intervals (None: the case's).
        nz: z intervals (None: the case's).
        dt: the step (None: the case's).
        scheme: the (x, z) stencils, ``"central"`` or ``"compact"`` each.

    Returns:
        The run's :class:`numerics.rho.chute_slab.SlabFront` (fitted speed and diagnostics).
    """
    return slab.spreading_speed(case.delta, case.h, case.length, case.width,
                                case.nx if nx is None else nx, case.nz if nz is None else nz,
                                case.T, dt=case.dt if dt is None else dt, scheme=scheme,
                                edge=2.0 / case.front.kappa)


def measure_case(case: SlabCase) -> dict:
    """The best speed of a case with its error budget, against the AE.

    Reruns at dt/2, nz/2 and nx/2 give the time, z and x estimates; the fit's transient and
    standard error the fourth; the energy balance of Eq. 4 gives an independent speed.

    Args:
        case: the case.

    Returns:
        A dict of the case's row: the AE's states and speed ``v_AE``, the best speed ``v_slab``
        with its ``error`` and the four ``errors``, the raw speeds, the energy-balance speed,
        the deviation ``Delta`` in AE units with its error, the grid and the wall time.
    """
    base = run_case(case)
    fine_t = run_case(case, dt=case.dt / 2)
    coarse_z = run_case(case, nz=case.nz // 2)
    coarse_x = run_case(case, nx=2 * round(case.nx / 4))
    e_t = abs(fine_t.speed - base.speed) / 3.0
    corr_z = (base.speed - coarse_z.speed) / 15.0
    corr_x = (base.speed - coarse_x.speed) / 15.0
    e_fit = 2.0 * abs(base.speed - base.speed_late) + 2.0 * base.stderr
    best = fine_t.speed + (fine_t.speed - base.speed) / 3.0 + corr_z + corr_x
    err = e_t + abs(corr_z) + abs(corr_x) + e_fit
    energy = slab.energy_balance(fine_t)
    fr = case.front
    return {
        "delta": case.delta, "alpha": case.alpha, "h": case.h, "lambda": fr.lambda_,
        "A_1": fr.A_1, "A_2": fr.A_2, "plateau_A": base.plateau, "v_AE": fr.v,
        "v_slab": best, "error": err,
        "errors": {"time": e_t, "z": abs(corr_z), "x": abs(corr_x), "fit": e_fit},
        "v_raw": {"base": base.speed, "dt/2": fine_t.speed, "nz/2": coarse_z.speed,
                  "nx/2": coarse_x.speed, "crossings": base.speed_crossing},
        "v_energy_balance": energy.speed,
        "energy_vs_fit": abs(energy.speed - fine_t.speed),
        "Delta": (best - fr.v) / case.V_star, "Delta_error": err / case.V_star,
        "rel_deviation": (best - fr.v) / abs(fr.v),
        "far_field": base.far_field, "grid": {"nx": case.nx, "nz": case.nz, "L": case.length,
                                              "T": case.T, "dt": case.dt},
        "wall_s": sum(r.wall_s for r in (base, fine_t, coarse_z, coarse_x)),
    }


# --------------------------------------------------------------------------- work precision


def resolution_study(delta: float = 1.8, alpha: float = ALPHA_SPREAD, nz: int = 16,
                     ppw_central=(2.0, 2.83, 4.0, 5.66), ppw_compact=(1.41, 2.0, 2.83, 4.0),
                     ppw_ref: float = 16.0, dt_gap: float = 0.05,
                     case_kw: dict | None = None) -> Study:
    """The slab front speed against x-resolution, central and compact x stencils.

    z compact at fixed nz, against a compact run at ``ppw_ref`` points per front width, the
    same step everywhere (the temporal error cancels in the difference).

    Args:
        delta: the control parameter of Eq. 4.
        alpha: the scaled growth rate of the case.
        nz: z intervals of every run.
        ppw_central: points per front width of the central runs.
        ppw_compact: points per front width of the compact runs.
        ppw_ref: points per front width of the reference run.
        dt_gap: the step in units of 1/gamma.
        case_kw: further :func:`slab_case` arguments (quick variants).

    Returns:
        The work-precision :class:`verification.studies.work_precision.Study`.
    """
    case = slab_case(delta, alpha, nz=nz, dt_gap=dt_gap, **(case_kw or {}))

    def nx_of(ppw: float) -> int:
        return 2 * round(case.length / case.W * ppw / 2)

    ref = run_case(case, nx=nx_of(ppw_ref)).speed
    st = Study(CLAIM, "slab front speed",
               f"compact x at {ppw_ref:g} points per front width (nx = {nx_of(ppw_ref)}), "
               f"delta = {delta}, alpha = {alpha}, nz = {nz}, same dt")
    for name, order, ppws in (("central", 2, ppw_central), ("compact", 4, ppw_compact)):
        for ppw in ppws:
            n = nx_of(ppw)
            st.add(f"{name} x", order, case.length / n, lambda n=n, name=name: abs(
                run_case(case, nx=n, scheme=(name, "compact")).speed - ref))
    return st


# --------------------------------------------------------------------------- Maxwell depth


def _layer_energy(delta: float, h: float, n: int) -> float:
    rho = slab.flowing_profile(delta, h, n, "compact")
    op_z = compact_laplacian(slab.slab_grid(h, 1.0, 4, n).z)
    return slab.layer_energy(rho[1:], op_z, delta)


def maxwell_depth(delta: float, n: int = 64) -> dict:
    """The exact Maxwell depth of the slab, against the AE's h_M.

    Where the flowing layer state's energy equals the static one's (the front stands still),
    from compact 1D states at n and n/2 (error estimate ``|h_n - h_n/2| / 15``).

    Args:
        delta: the control parameter of Eq. 4.
        n: z intervals of the finer 1D state.

    Returns:
        A dict: the exact depth, its error, the AE's depth, their relative deviation, whether it
        is resolved, and the scaled rates alpha_M of both.
    """
    fold, h_m_ae = am.amplitude_fold(delta), am.amplitude_maxwell_depth(delta)
    lo = h_m_ae - 0.5 * (h_m_ae - fold.h)
    hi = h_m_ae + 0.5 * (fold.h_c - h_m_ae)
    # xtol 1e-12: below the discretisation error (~1e-9 at n = 64)
    roots = [brentq(lambda hv, m=m: _layer_energy(delta, hv, m), lo, hi, xtol=1e-12)
             for m in (n // 2, n)]
    err = abs(roots[1] - roots[0]) / 15.0
    return {"delta": delta, "h_M_exact": roots[1], "error": err, "h_M_AE": h_m_ae,
            "rel_deviation": h_m_ae / roots[1] - 1.0,
            "resolved": abs(h_m_ae - roots[1]) > 2.0 * err,
            "alpha_M_exact": _alpha_of(delta, roots[1]), "alpha_M_AE": 2.0 / 9.0}


def _alpha_of(delta: float, h: float) -> float:
    b, c = _coefficients(delta)
    return -eq12_coefficients().lambda_(h, delta) * c / (b * b)


# --------------------------------------------------------------------------- the check


@dataclass(frozen=True)
class SlabMeasurement:
    """What the slab check measured; the judgement reads only this.

    Attributes:
        rows: one row per case (:func:`measure_case`).
        orders: the x-resolution study's orders, ``{method: (design, observed)}``.
        study: the study's JSON.
        maxwell: the exact Maxwell depths (:func:`maxwell_depth`).
    """

    rows: tuple
    orders: dict
    study: dict
    maxwell: tuple = ()


def measure_slab_fronts(deltas=DELTAS, alphas=(ALPHA_SPREAD, ALPHA_SHRINK),
                        case_kw: dict | None = None, study_kw: dict | None = None,
                        maxwell_deltas=MAXWELL_DELTAS) -> SlabMeasurement:
    """Run every case, the resolution study and the Maxwell depths (the expensive part).

    Args:
        deltas: the cases' delta values.
        alphas: the cases' alpha values (every pair with ``deltas`` is run).
        case_kw: further :func:`slab_case` arguments.
        study_kw: further :func:`resolution_study` arguments.
        maxwell_deltas: where the exact Maxwell depth is computed.

    Returns:
        The :class:`SlabMeasurement`.
    """
    rows = tuple(measure_case(slab_case(d, a, **(case_kw or {})))
                 for d in deltas for a in alphas)
    st = resolution_study(**(study_kw or {}))
    return SlabMeasurement(rows, st.orders(), st.to_json(),
                           tuple(maxwell_depth(d) for d in maxwell_deltas))


def _series_exponent(rows) -> float:
    """Least-squares slope of log|Delta| against log(2 - delta)."""
    return loglog_slope([2.0 - r["delta"] for r in rows], [abs(r["Delta"]) for r in rows])


def resolved(r: dict) -> bool:
    """Whether a case resolves the AE's deviation.

    Args:
        r: a case's row (:func:`measure_case`).

    Returns:
        True where the deviation exceeds ``RESOLVED_FACTOR`` times the case's error bound.
    """
    return abs(r["v_slab"] - r["v_AE"]) > RESOLVED_FACTOR * r["error"]


def _sign_resolved(r: dict) -> bool:
    return abs(r["v_slab"]) > SIGN_FACTOR * r["error"]


def judge_facts(m: SlabMeasurement) -> dict:
    """The facts the verdict is decided on (pure: from the measured rows and orders).

    Args:
        m: the measurement.

    Returns:
        A dict: whether the orders match and the energy balance agrees, the cases with
        opposite, unresolved or standing speeds, whether the deviation improves toward
        delta = 2, and the series per alpha.
    """
    rows = m.rows
    orders_ok = not off_design(m.orders, ORDER_TOL)
    energy_ok = all(r["energy_vs_fit"] <= ENERGY_FACTOR * r["error"] for r in rows)
    opposite = [r for r in rows if _sign_resolved(r) and np.sign(r["v_slab"]) != np.sign(
        r["v_AE"])]
    unresolved = [r for r in rows if not _sign_resolved(r)]
    # a speed within its error of zero where the AE predicts a resolvable motion: the region
    # does not move as the AE says
    standing = [r for r in unresolved if abs(r["v_AE"]) > RESOLVED_FACTOR * r["error"]]
    series = {}
    for alpha in sorted({r["alpha"] for r in rows}):
        sub = sorted((r for r in rows if r["alpha"] == alpha), key=lambda r: r["delta"])
        ok = [r for r in sub if resolved(r)]
        dev = [abs(r["Delta"]) for r in ok]  # delta increasing: 2 - delta decreasing
        series[alpha] = {
            "deltas": [r["delta"] for r in sub], "Delta": [r["Delta"] for r in sub],
            "Delta_error": [r["Delta_error"] for r in sub],
            "resolved": [resolved(r) for r in sub],
            "decreasing_toward_2": all(a > b for a, b in zip(dev, dev[1:], strict=False)),
            "exponent": _series_exponent(ok) if len(ok) >= 2 else math.nan}
    improving = all(v["decreasing_toward_2"] and (math.isnan(v["exponent"])
                                                  or v["exponent"] >= EXPONENT_MIN)
                    for v in series.values())
    return {"orders_match": orders_ok, "energy_balance_agrees": energy_ok,
            "signs_agree": not opposite and not unresolved,
            "opposite_signs": [(r["delta"], r["alpha"]) for r in opposite],
            "standing_where_AE_moves": [(r["delta"], r["alpha"]) for r in standing],
            "sign_unresolved": [(r["delta"], r["alpha"]) for r in unresolved],
            "improving": improving, "series": series}


def judge(facts: dict) -> str:
    """The verdict from :func:`judge_facts`.

    ``"open"`` if the resolution study misses its design orders (by more than ``ORDER_TOL``),
    the energy balance disagrees with the fitted speed beyond the error bar, or a speed is
    within its error of zero where the AE predicts no resolvable motion either;
    ``"refuted"`` if a region spreads where the AE says it shrinks or vice versa, or stands
    still where the AE predicts a resolvable motion; ``"refined"`` if the resolved deviations
    do not decrease toward delta = 2, or slower than (2 - delta)^``EXPONENT_MIN``;
    ``"confirmed"`` otherwise.

    Args:
        facts: the output of :func:`judge_facts`.

    Returns:
        The verdict.
    """
    if not facts["orders_match"] or not facts["energy_balance_agrees"]:
        return "open"
    if facts["opposite_signs"] or facts["standing_where_AE_moves"]:
        return "refuted"
    if facts["sign_unresolved"]:
        return "open"
    return "confirmed" if facts["improving"] else "refined"


def _local_exponents(rows) -> str:
    """log-slopes of |Delta| against 2 - delta between successive resolved cases."""
    out = []
    for alpha in sorted({r["alpha"] for r in rows}):
        ok = sorted((r for r in rows if r["alpha"] == alpha and resolved(r)),
                    key=lambda r: r["delta"])
        slopes = [math.log(abs(a["Delta"] / b["Delta"])) / math.log((2 - a["delta"])
                                                                     / (2 - b["delta"]))
                  for a, b in zip(ok, ok[1:], strict=False)]
        out.append(f"alpha = {alpha:g}: " + (", ".join(f"{p:.2f}" for p in slopes) or "none"))
    return "; ".join(out)


def _maxwell_coefficient(maxwell) -> str:
    return ", ".join(f"{(m['alpha_M_exact'] - m['alpha_M_AE']) / (2 - m['delta'])**2:.1e}"
                     for m in maxwell)


def _series_text(facts: dict) -> str:
    parts = []
    for a, v in facts["series"].items():
        vals = ", ".join(f"{x:+.1e}" + ("" if res else f" (within {RESOLVED_FACTOR * e:.0e})")
                         for x, e, res in zip(v["Delta"], v["Delta_error"], v["resolved"],
                                              strict=True))
        parts.append(f"alpha = {a:g}: Delta = {vals} at delta = "
                     f"{', '.join(f'{d:g}' for d in v['deltas'])}, exponent in 2 - delta "
                     f"{v['exponent']:.2f} over the resolved cases")
    return "; ".join(parts)


def _sign_text(rows) -> str:
    """How each alpha's regions moved, from the measured speeds."""
    out = []
    for alpha in sorted({r["alpha"] for r in rows}):
        sub = [r for r in rows if r["alpha"] == alpha]
        ae = "/".join(sorted({"spreads" if r["v_AE"] > 0 else "shrinks" for r in sub}))
        groups: dict[str, list[str]] = {}
        for r in sub:
            what = (("spreads" if r["v_slab"] > 0 else "shrinks") if _sign_resolved(r)
                    else "moves at a speed within its error of 0")
            groups.setdefault(what, []).append(f"{r['delta']:g}")
        sim = "; ".join(f"{w} at delta = {', '.join(ds)}" for w, ds in groups.items())
        agree = sum(1 for r in sub
                    if _sign_resolved(r) and np.sign(r["v_slab"]) == np.sign(r["v_AE"]))
        out.append(f"at alpha = {alpha:g} the AE front {ae}, the slab region {sim} "
                   f"({agree} of {len(sub)} with the AE's sign)")
    return "; ".join(out)


def judge_slab_fronts(m: SlabMeasurement) -> Outcome:
    """The verdict (:func:`judge`) and the note, from the measurement alone.

    Args:
        m: the measurement.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    facts = judge_facts(m)
    verdict = judge(facts)
    rows, maxwell = m.rows, m.maxwell
    worst = max(abs(r["rel_deviation"]) for r in rows)
    n_res = sum(resolved(r) for r in rows)
    shrink_txt = {"confirmed": "shrinks", "refined": "does NOT shrink as required"}.get(
        verdict, "is not judged")
    note = (
        "A flowing region of the slab (Eq. 4 on x and z, compact stencils, SBDF2 split about "
        "rho = 1), started as the flowing layer state joined to rho = 1, against the AE's "
        f"exact front v = sqrt(c/2)(A_2 - 2 A_1): {_sign_text(rows)}. The measured "
        "speeds (Richardson in dt, nz and nx; error bars from those and from the fit's "
        f"transient) match the AE to {worst:.1e} relative at worst. The deviation in AE units, "
        f"Delta = (v_slab - v_AE)/V* with V* = b/sqrt(2c): {_series_text(facts)}. "
        f"It exceeds {RESOLVED_FACTOR:g} times its error bar in {n_res} of {len(rows)} cases; "
        f"where resolved it {shrink_txt} toward delta = 2 (criterion: decreasing, exponent >= "
        f"{EXPONENT_MIN:g}; the dropped harmonics predict 2; local exponents between "
        f"successive resolved cases {_local_exponents(rows)}). "
        "The gradient-flow balance v int int rho_x^2 = e_static - e_flowing, evaluated on the "
        "simulated front, agrees with the fitted speed within the error bars "
        f"({'yes' if facts['energy_balance_agrees'] else 'NO'}). ")
    if maxwell:
        note += ("Exact Maxwell depth of the slab (flowing and static layers of equal energy) "
                 "against the AE's: "
                 + ", ".join(f"delta = {mx['delta']:g}: rel. {mx['rel_deviation']:+.1e}"
                             for mx in maxwell)
                 + f", i.e. (alpha_M - 2/9)/(2 - delta)^2 = {_maxwell_coefficient(maxwell)}. ")
    note += ("Resolution study in x: observed orders "
             + ", ".join(f"{k} {o[1]:.2f} (design {o[0]:g})" for k, o in m.orders.items())
             + f" (criterion: within {ORDER_TOL:g}: "
             f"{'yes' if facts['orders_match'] else 'NO'}).")
    if verdict == "open":
        note += (" The measurement is not verified (orders, energy balance) or cannot tell "
                 f"the direction of motion ({facts['sign_unresolved']}): not judged.")
    return Outcome(
        verdict,
        expected="slab spreading speed = AE front speed v = sqrt(c/2)(A_2 - 2 A_1), to "
                 "corrections that vanish as delta -> 2",
        measured={"max relative deviation": worst, "orders": m.orders, **{
            f"exponent alpha={a:g}": v["exponent"] for a, v in facts["series"].items()}},
        note=note,
        evidence={"work_precision": m.study, "cases": list(rows), "judgement": facts,
                  "maxwell_depth": list(maxwell)},
    )


@supports(CLAIM, "slab simulation")
def simulate_slab_fronts(deltas=DELTAS, alphas=(ALPHA_SPREAD, ALPHA_SHRINK),
                         case_kw: dict | None = None, study_kw: dict | None = None,
                         maxwell_deltas=MAXWELL_DELTAS) -> Outcome:
    """The slab check supporting ``amplitude-equation``: measure, then judge.

    Args:
        deltas: the cases' delta values.
        alphas: the cases' alpha values.
        case_kw: further :func:`slab_case` arguments.
        study_kw: further :func:`resolution_study` arguments.
        maxwell_deltas: where the exact Maxwell depth is computed.

    Returns:
        The check's :class:`verification.registry.Outcome`.
    """
    return judge_slab_fronts(measure_slab_fronts(deltas, alphas, case_kw, study_kw,
                                                 maxwell_deltas))


_FS = "tests/test_falsify_sim_slab.py::"
falsifiers(CLAIM, {
    _FS + "test_slab_today_confirmed": "confirmed",
    _FS + "test_slab_deviation_flat_toward_two_refined": "refined",
    _FS + "test_slab_deviation_first_order_refined": "refined",
    _FS + "test_slab_region_spreads_where_ae_shrinks_refuted": "refuted",
    _FS + "test_slab_region_stands_where_ae_moves_refuted": "refuted",
    _FS + "test_slab_direction_unresolvable_open": "open",
    _FS + "test_slab_orders_missed_open": "open",
    _FS + "test_slab_energy_balance_disagrees_open": "open",
})
