"""Claims on the flowing branch (text after Eq. 10): mean velocity, Pouliquen, the deep chute.

The claims: ``mean-velocity-scaling`` (v ~ (h - h_s)^(1/2) at onset, v ~ h^2 for large h,
3/2 as a crossover), ``pouliquen-collapse`` (Pouliquen's normalisation does not collapse the
curves) and ``deep-chute`` (the closed-form deep solution of Eq. 4 and the closure
J = const). Theory numbers come from :mod:`theory.flow_scalings`; the independent numerics
shoot Eq. 4 from the free surface with DOP853, carrying the flux integrand of Eq. 10 and
the variational equation along. Each check is ``judge_x(measure_x())``; the simulation
evidence of :mod:`verification.claims.sim_flow` uses the same verdict rules
(:func:`exponent_verdict`, :func:`collapse_verdict`). A numerical failure raises.

Criteria constants: ``ONSET_EXP_TOL``, ``PREFACTOR_TOL``, ``VBAR_S_TOL``,
``RESIDUAL_ORDER_TOL``, ``LARGE_EXP_TOL``, ``M0_TOL``, ``COLLAPSE_SPREAD``, ``CROSS_TOL``,
``DEEP_INFORMATIVE``, ``DEEP_RATIO_TOL``, ``DEEP_IMAGE_COEF``, ``DEEP_VANISH``,
``DEEP_ODE_TOL``, ``DEEP_HET_TOL`` (and the sampled values beside them). The runs, the
criteria and their history are described in the docs page
``docs/howto/criteria/scalings.md``.

Classes: :class:`OnsetExponents`, :class:`LargeExponent`, :class:`Crossover`,
:class:`MeanVelocityMeasurement`, :class:`CollapseMeasurement`, :class:`DeepCase`,
:class:`DeepChuteMeasurement`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from numerics.support import central_difference, loglog_slope
from theory import chute_stability, flow, stationary
from theory import flow_scalings as fs
from theory.front import front_profile
from theory.symbols import delta, h, rho

from ..registry import Outcome, claim, falsifiers, least_favourable
from ..studies.pouliquen import (
    BETA_POULIQUEN,
    BRANCH_DELTAS,
    POULIQUEN_X,
    pouliquen_curves,
    sin_varphi,
)

__all__ = [
    "ONSET_DELTAS", "ONSET_EXP_TOL", "PREFACTOR_TOL", "VBAR_S_TOL", "LARGE_DELTAS",
    "LARGE_RHO0", "RESIDUAL_ORDER_TOL", "LARGE_H", "LARGE_EXP_TOL", "M0_TOL", "CROSS_X",
    "N_EFF_X", "COLLAPSE_SPREAD", "CROSS_TOL", "DEEP_DELTAS", "DEEP_RHO0", "DEEP_INFORMATIVE",
    "DEEP_RATIO_TOL", "DEEP_IMAGE_COEF", "DEEP_VANISH", "DEEP_ODE_TOL", "DEEP_HET_TOL",
    "DEEP_SLOPE_H", "DEEP_SLOPE_DELTAS", "DEEP_SLOPE_STEP",
    "fit_onset", "extrapolate_exponent", "OnsetExponents", "LargeExponent", "onset_law",
    "exponent_verdict", "crossover_verdict", "exponent_resolution_failures",
    "describe_exponents", "Crossover", "MeanVelocityMeasurement",
    "measure_mean_velocity_scaling", "judge_mean_velocity_scaling",
    "check_mean_velocity_scaling", "collapse_verdict", "describe_collapse",
    "CollapseMeasurement", "measure_pouliquen_collapse", "judge_pouliquen_collapse",
    "check_pouliquen_collapse", "DeepCase", "DeepChuteMeasurement", "measure_deep_chute",
    "closure_sets_slope", "judge_deep_chute", "check_deep_chute",
]

# ---------------------------------------------------------------------------- criteria

#: DOP853 tolerance of the shooting -- global errors in h and J of ~1e-12 relative
_RTOL = 1e-13
#: onset -- the deltas sampled (subcritical band, the critical delta = 2, supercritical side)
ONSET_DELTAS = (0.6, 1.2, 1.8, 2.0, 2.5)
#: onset window (h - h_s)/h_s of the fits -- ODE errors ~1e-12 h_s stay below 1e-4 of the
#: smallest dH, and the O(dH^{2q}) term left out of the extrapolation is <= ~1e-3 at the largest
_REL_DH = np.geomspace(1e-8, 1e-4, 9)
#: ``|exponent - 1/2|`` at onset (vbar or vbar - vbar_s) -- the two error terms above, ~1e-4 + ~1e-3
ONSET_EXP_TOL = 2e-3
#: theory's prefactor C of vbar - vbar_s ~ C (h - h_s)^p against shooting (same error terms)
PREFACTOR_TOL = 2e-3
#: theory's vbar_s against shooting, relative to max(1, vbar_s) -- ODE errors ~1e-12
VBAR_S_TOL = 1e-9
#: large h -- deltas, and surface values of the shots that test the deep series against shooting
LARGE_DELTAS = (0.8, 2.5)
LARGE_RHO0 = (1e-2, 1e-3, 1e-4, 1e-5)
#: series - shooting must fall as rho_0^2 (the O(rho_0) terms cancel) -- fitted order within this
#: of 2 (O(rho_0^3) shifts the slope over rho_0 = 1e-2..1e-5 by < 0.1)
RESIDUAL_ORDER_TOL = 0.1
#: depths of the large-h exponent -- d log vbar / d log h fitted as n_inf + a/h + b/h^2 (deep
#: series, exact to round-off for h >= 20); the extrapolation's own error (its change when the
#: shallowest depth is dropped) is ~2e-4
LARGE_H = (20.0, 40.0, 80.0, 160.0, 320.0)
#: ``|n_inf - 2|`` -- 1 % of the exponent, 25 times below the distance to Pouliquen's 3/2
LARGE_EXP_TOL = 0.02
#: M0 closed form against quadrature of int_0^1 d rho / sqrt(q) (quad asked for 1e-13)
M0_TOL = 1e-11
#: crossover -- h/h_s sampled for the local exponents, and the window of the effective exponent
CROSS_X = np.geomspace(1.0005, 30.0, 40)
N_EFF_X = np.linspace(1.5, 5.0, 15)

# ---------------------------------------------------------------------------- shooting

@dataclass(frozen=True)
class _Shot:
    h: float  # depth at which rho reaches 1 (the bed)
    J: float  # downhill flux of Eq. (10) with g sin(varphi)/eta = 1
    dh: float  # d h / d rho_0 from the variational equation


def _rhs_y(D, Y, d):
    """y = 1 - rho (accurate near rho = 1): y'' = f(1 - y), plus J and w = d rho/d rho_0."""
    y, yp, _, w, wp = Y
    r = 1.0 - y
    f = r * y * (r - d)  # f(rho) = rho (1 - rho)(rho - delta): rho'' = -f, so y'' = +f
    fp = y * (r - d) - r * (r - d) + r * y  # f'(rho)
    return [yp, f, D * D * y, wp, -fp * w]


def _rhs_rho(D, Y, d):
    """rho itself (accurate for small rho_0, deep layers): rho'' = -f(rho)."""
    r, rp, _, w, wp = Y
    f = r * (1 - r) * (r - d)
    fp = (1 - r) * (r - d) - r * (r - d) + r * (1 - r)
    return [rp, -f, D * D * (1 - r), wp, -fp * w]


def _bed_y(D, Y, d):
    return Y[0]


def _bed_rho(D, Y, d):
    return Y[0] - 1.0


for _ev in (_bed_y, _bed_rho):
    _ev.terminal = True
_bed_y.direction, _bed_rho.direction = -1, 1


def _shoot(rho0_: float, d: float) -> _Shot:
    """Integrate Eq. (4) in the depth D = -z from the free surface until rho = 1."""
    small = rho0_ < 0.5
    rhs, ev = (_rhs_rho, _bed_rho) if small else (_rhs_y, _bed_y)
    Y0 = [rho0_, 0.0, 0.0, 1.0, 0.0] if small else [1.0 - rho0_, 0.0, 0.0, 1.0, 0.0]
    sol = solve_ivp(rhs, (0.0, 500.0), Y0, method="DOP853", args=(d,), events=ev,
                    rtol=_RTOL, atol=1e-16)
    if not sol.t_events[0].size:
        raise RuntimeError(f"shot from rho_0 = {rho0_} did not reach rho = 1 (delta = {d})")
    Yb, hb = sol.y_events[0][0], sol.t_events[0][0]
    slope = Yb[1] if small else -Yb[1]  # rho_D at the bed (> 0)
    return _Shot(float(hb), float(Yb[2]), float(-Yb[3] / slope))  # rho(h(r0); r0) = 1


# ---------------------------------------------------------------------------- exponents


def fit_onset(dH: np.ndarray, dV: np.ndarray, p_exact: float, q: float) -> dict:
    """Exponent and prefactor of dV ~ C dH^p, extrapolated to dH -> 0.

    Local slopes between consecutive points behave as p + c dH^q (q the order of the first
    correction: 1/2 at a fold or at delta = 2, 1 for delta > 2); a linear fit in dH^q
    extrapolates to p0. Likewise dV / dH^p_exact = C0 + c' dH^q gives C0.

    Args:
        dH: the depth increments h - h_s.
        dV: the velocity increments (or the velocities).
        p_exact: the exponent theory predicts (for the prefactor's fit).
        q: the order of the first correction.

    Returns:
        A dict: the plain log-log slope ``p_fit``, the extrapolated ``p_extrapolated`` with its
        ``p_error`` (the larger of the intercept's standard error and its change when the fit
        in dH^q is made quadratic), the local slopes and the prefactor ``C0``.
    """
    lx, ly = np.log(dH), np.log(dV)
    p_fit = loglog_slope(dH, dV)
    local = np.diff(ly) / np.diff(lx)
    mid = np.sqrt(dH[1:] * dH[:-1]) ** q
    coef, cov = np.polyfit(mid, local, 1, cov=True)
    p0 = float(coef[1])
    p_quad = float(np.polyfit(mid, local, 2)[-1])
    p_err = max(math.sqrt(max(float(cov[1, 1]), 0.0)), abs(p0 - p_quad))
    C0 = float(np.polyfit(dH**q, dV / dH**p_exact, 1)[1])
    return {"p_fit": p_fit, "p_extrapolated": p0, "p_error": p_err,
            "local_slopes": local.tolist(), "C0": C0}


def extrapolate_exponent(hh, n) -> tuple[float, float]:
    """n_inf of local exponents n(h) = n_inf + a/h + b/h^2, with its error estimate.

    Least squares over ``hh`` (a lower degree below five depths); the error is the change of
    n_inf when the shallowest depth is dropped.

    Args:
        hh: the depths.
        n: the local exponents at them.

    Returns:
        The tuple ``(n_inf, error)``.

    Raises:
        ValueError: with fewer than 3 depths.
    """
    x = 1.0 / np.asarray(hh, dtype=float)
    n = np.asarray(n, dtype=float)
    deg = min(2, x.size - 2)
    if deg < 1:
        raise ValueError(f"need at least 3 depths to extrapolate an exponent, got {x.size}")
    full = float(np.polyfit(x, n, deg)[-1])
    return full, abs(full - float(np.polyfit(x[1:], n[1:], deg)[-1]))


@dataclass(frozen=True)
class OnsetExponents:
    """Exponents at the onset of the flowing branch at one delta, extrapolated to h -> h_s.

    Attributes:
        delta: the control parameter of Eq. 4.
        regime: ``"subcritical"``, ``"critical"`` or ``"supercritical"``.
        vbar_s: the mean velocity at h_s.
        p_vbar: the exponent of vbar itself.
        p_vbar_error: its fit's own error.
        p_increment: the exponent of vbar - vbar_s (the same when vbar_s = 0).
        p_increment_error: its fit's own error.
        prefactor_rel_error: theory's prefactor against the measurement (relative).
        vbar_s_error: theory's vbar_s against the measurement (relative to max(1, vbar_s)).
    """

    delta: float
    regime: str
    vbar_s: float
    p_vbar: float
    p_vbar_error: float
    p_increment: float
    p_increment_error: float
    prefactor_rel_error: float = 0.0
    vbar_s_error: float = 0.0


@dataclass(frozen=True)
class LargeExponent:
    """The large-h exponent at one delta and the extrapolation's error.

    Attributes:
        delta: the control parameter of Eq. 4.
        n_inf: the exponent extrapolated from the local exponents.
        n_inf_error: the extrapolation's error.
        n: the local exponents, h -> d log vbar / d log h.
    """

    delta: float
    n_inf: float
    n_inf_error: float
    n: dict


def onset_law(o: OnsetExponents) -> str:
    """Which of vbar and vbar - vbar_s has exponent 1/2 at onset (within ``ONSET_EXP_TOL``).

    Args:
        o: the onset exponents at one delta.

    Returns:
        ``"vbar"`` if vbar itself has, ``"increment"`` if only vbar - vbar_s has,
        ``"neither"`` otherwise.
    """
    if abs(o.p_vbar - 0.5) <= ONSET_EXP_TOL:
        return "vbar"
    if abs(o.p_increment - 0.5) <= ONSET_EXP_TOL:
        return "increment"
    return "neither"


def _binding(pairs) -> tuple[float, float]:
    """(error, tolerance) of the criterion farthest beyond (or nearest to) its tolerance, so
    that error <= tolerance exactly when every criterion holds."""
    return max(pairs, key=lambda p: p[0] / p[1])


def exponent_verdict(onset, large) -> tuple[str, float, float, dict, bool]:
    """The mean-velocity claim's verdict from measured exponents.

    Confirmed: vbar itself has exponent 1/2 at onset at every delta and every large-h exponent
    is 2; refined: the large-h exponent is 2 and at some delta vbar or vbar - vbar_s has 1/2
    (but not vbar everywhere); refuted: a large-h exponent is not 2, or at no delta does either
    have 1/2.

    Args:
        onset: the :class:`OnsetExponents` per delta.
        large: the :class:`LargeExponent` per delta.

    Returns:
        ``(verdict, error, tolerance, {delta: onset law}, large ok)``; error and tolerance are
        those of the binding criterion (error <= tolerance iff confirmed).
    """
    laws = {o.delta: onset_law(o) for o in onset}
    large_ok = all(abs(g.n_inf - 2) <= LARGE_EXP_TOL for g in large)
    if large_ok and all(v == "vbar" for v in laws.values()):
        verdict = "confirmed"
    elif not large_ok or all(v == "neither" for v in laws.values()):
        verdict = "refuted"
    else:
        verdict = "refined"
    err, tol = _binding([(max(abs(o.p_vbar - 0.5) for o in onset), ONSET_EXP_TOL),
                         (max(abs(g.n_inf - 2) for g in large), LARGE_EXP_TOL)])
    return verdict, err, tol, laws, large_ok


def crossover_verdict(cross) -> str:
    """The verdict on the sentence "the exponent 3/2 is the result of the crossover".

    Confirmed if d log vbar / d log h passes 3/2 on every branch; refined if it does not but
    the increment's exponent d log(vbar - vbar_s)/d log(h - h_s) does on every branch (a
    crossover of vbar - vbar_s); refuted if on some branch neither passes 3/2.

    Args:
        cross: the :class:`Crossover` rows, one per branch.

    Returns:
        The verdict, or ``""`` without branches.
    """
    if not cross:
        return ""
    if all(r.x32_vbar is not None for r in cross):
        return "confirmed"
    return "refined" if all(r.x32_increment is not None for r in cross) else "refuted"


def exponent_resolution_failures(onset, large) -> list[str]:
    """The fits whose own error exceeds the tolerance they are judged by (cannot decide).

    Args:
        onset: the :class:`OnsetExponents` per delta.
        large: the :class:`LargeExponent` per delta.

    Returns:
        One line per failing fit (empty if none).
    """
    bad = [f"onset fit at delta = {o.delta}: error {max(o.p_vbar_error, o.p_increment_error):.1e}"
           for o in onset if max(o.p_vbar_error, o.p_increment_error) > ONSET_EXP_TOL]
    bad += [f"large-h extrapolation at delta = {g.delta}: error {g.n_inf_error:.1e}"
            for g in large if g.n_inf_error > LARGE_EXP_TOL]
    return bad


def describe_exponents(onset, large, laws) -> str:
    """The measured exponents in words (for the notes of both mean-velocity checks).

    Args:
        onset: the :class:`OnsetExponents` per delta.
        large: the :class:`LargeExponent` per delta.
        laws: delta -> its :func:`onset_law`.

    Returns:
        The text.
    """
    def one(o):
        law = laws[o.delta]
        what = {"vbar": "vbar itself ~ (h - h_s)^{1/2}",
                "increment": "only vbar - vbar_s ~ (h - h_s)^{1/2}",
                "neither": "neither vbar nor vbar - vbar_s ~ (h - h_s)^{1/2}"}[law]
        return (f"delta = {o.delta:g} ({o.regime}, vbar_s = {o.vbar_s:.4g}): exponent of vbar "
                f"{o.p_vbar:.5f} +- {o.p_vbar_error:.0e}, of vbar - vbar_s {o.p_increment:.5f} "
                f"+- {o.p_increment_error:.0e}: {what}")
    return ("Onset (exponents extrapolated to h -> h_s, judged within "
            f"{ONSET_EXP_TOL:g} of 1/2): " + "; ".join(one(o) for o in onset)
            + ". Large h (d log vbar / d log h extrapolated to h -> infinity, judged within "
            f"{LARGE_EXP_TOL:g} of 2): "
            + "; ".join(f"delta = {g.delta:g}: n_inf = {g.n_inf:.5f} +- {g.n_inf_error:.0e} "
                        f"(n = " + ", ".join(f"{v:.4f}" for v in g.n.values()) + " at h = "
                        + ", ".join(f"{k:g}" for k in g.n) + ")" for g in large) + ".")


# ---------------------------------------------------------------------------- onset


def _onset_case(d: float) -> dict:
    """Measure the onset law at one delta by shooting; compare with fold_scaling(delta)."""
    fold = fs.fold_scaling(d)
    if fold.regime == "subcritical":
        r_est = fold.rho0_star  # only brackets the root; the fold is located by shooting
        r_star = brentq(lambda r: _shoot(r, d).dh, r_est * (1 - 1e-2), r_est * (1 + 1e-2),
                        xtol=1e-15, rtol=1e-15)
        s0 = _shoot(r_star, d)
        hs, vs = s0.h, s0.J / s0.h
        eps = 1e-4 * r_star  # h'' by central differences of the exact h': error ~ eps^2
        d2h = (_shoot(r_star + eps, d).dh - _shoot(r_star - eps, d).dh) / (2 * eps)
        rho0s = r_star - np.sqrt(2 * _REL_DH * hs / d2h)
        q = 0.5
    else:
        hs, vs, r_star, d2h = float(chute_stability.neutral_curve(d)), 0.0, 1.0, math.nan
        ts = fs.threshold_scaling_derivation()
        h1, h2 = (float(e.subs(delta, d)) for e in (ts.h_1, ts.h_2))
        a = _REL_DH * hs / h1 if fold.regime == "supercritical" else np.sqrt(_REL_DH * hs / h2)
        rho0s = 1 - a
        q = 1.0 if fold.regime == "supercritical" else 0.5
    shots = [_shoot(float(r), d) for r in rho0s]
    H = np.array([x.h for x in shots])
    V = np.array([x.J / x.h for x in shots])
    dH, dV = H - hs, V - vs
    fit = fit_onset(dH, dV, fold.exponent, q)
    fit_v = fit_onset(dH, V, fold.exponent, q)
    return {"delta": d, "regime": fold.regime, "h_s_shooting": hs, "h_s_theory": fold.h_s,
            "rho0_star_shooting": r_star, "rho0_star_theory": fold.rho0_star,
            "vbar_s_shooting": vs, "vbar_s_theory": fold.vbar_s,
            "d2h_shooting": d2h, "d2h_theory": fold.d2h,
            "exponent_theory": fold.exponent, "C_theory": fold.coefficient,
            "C_theory_error": fold.error, "dh_over_hs": (dH / hs).tolist(),
            "p_vbar_extrapolated": fit_v["p_extrapolated"], "p_vbar_error": fit_v["p_error"],
            **fit}


def _onset_exponents(c: dict) -> OnsetExponents:
    return OnsetExponents(
        c["delta"], c["regime"], c["vbar_s_shooting"], c["p_vbar_extrapolated"],
        c["p_vbar_error"], c["p_extrapolated"], c["p_error"],
        abs(c["C0"] / c["C_theory"] - 1),
        abs(c["vbar_s_shooting"] - c["vbar_s_theory"]) / max(1.0, c["vbar_s_theory"]))


# ---------------------------------------------------------------------------- large h


def _large_h_case(d: float) -> dict:
    """Deep series against shooting (relative residual ~ rho_0^2) and the local exponents."""
    c = fs.deep_chute_coefficients(d)
    r0s = np.array(LARGE_RHO0)
    res, hs = [], []
    for r0 in r0s:
        s = _shoot(float(r0), d)
        v_series = float(fs.deep_chute_mean_velocity(s.h, d))
        res.append((s.J / s.h - v_series) / (s.J / s.h))
        hs.append(s.h)
    res = np.array(res)
    slope = loglog_slope(r0s, np.abs(res))
    hh = np.array(LARGE_H)
    n = np.asarray(fs.local_exponent(hh, d))
    n_inf, n_err = extrapolate_exponent(hh, n)
    return {"delta": d, "b1=M0": c.M0, "b0=2M1": c.b0, "bm1=M2": c.bm1,
            "shoot_rho0": r0s.tolist(), "shoot_h": hs, "relative_residual": res.tolist(),
            "residual_order_in_rho0": slope, "h": hh.tolist(), "local_exponent": n.tolist(),
            "n_inf": n_inf, "n_inf_error": n_err,
            "(n-2) h / (3 M0)": ((n - 2) * hh / (3 * c.M0)).tolist()}


# ---------------------------------------------------------------------------- crossover
# (on the subcritical branches BRANCH_DELTAS of verification.studies.pouliquen)


def _first_crossing(x: np.ndarray, fn, level: float) -> float | None:
    """The smallest x where fn(x) passes ``level`` (sign change on the grid, then brentq)."""
    vals = fn(x) - level
    i = np.flatnonzero(np.diff(np.sign(vals)))
    if not i.size:
        return None
    k = int(i[0])
    return float(brentq(lambda xx: float(fn(np.array([xx]))[0]) - level, x[k], x[k + 1],
                        xtol=1e-10))


def _crossover_row(d: float) -> dict:
    br = fs.flowing_branch(d)
    x = CROSS_X
    n = np.asarray(fs.local_exponent(x * br.h_s, d))
    n_inc = np.asarray(fs.local_exponent(x * br.h_s, d, increment=True))

    def expo(inc):
        return lambda xx: np.asarray(fs.local_exponent(xx * br.h_s, d, increment=inc))
    n_eff = loglog_slope(N_EFF_X, fs.mean_velocity(N_EFF_X * br.h_s, d))
    return {"delta": d, "h_s": br.h_s, "min_local_exponent": float(n.min()),
            "local_exponent_decreasing": bool(np.all(np.diff(n) < 0)),
            "x_of_min": float(x[np.argmax(-n)]),
            "x_where_exponent_is_3/2": _first_crossing(x, expo(False), 1.5),
            "x_where_increment_exponent_is_3/2": _first_crossing(x, expo(True), 1.5),
            "effective_exponent_h_in_[1.5,5]h_s": n_eff,
            "table_x": x[::5].tolist(), "table_n": n[::5].tolist(),
            "table_n_increment": n_inc[::5].tolist()}


@dataclass(frozen=True)
class Crossover:
    """The local exponents along one flowing branch (h/h_s in ``CROSS_X``).

    Attributes:
        delta: the control parameter of Eq. 4.
        min_n: the smallest d log vbar / d log h.
        monotone: whether it decreases monotonically.
        x32_vbar: the h/h_s where it first passes 3/2 (None: never).
        x32_increment: the same for the increment's exponent.
        n_eff: the effective exponent over ``N_EFF_X``.
    """

    delta: float
    min_n: float
    monotone: bool
    x32_vbar: float | None
    x32_increment: float | None
    n_eff: float


# ---------------------------------------------------------------------------- mean velocity


@dataclass(frozen=True)
class MeanVelocityMeasurement:
    """What the mean-velocity check measured; the judgement reads only this.

    Shooting at onset; the deep series, checked against shooting, at large h; the crossover
    along theory's branches.

    Attributes:
        onset: the :class:`OnsetExponents` per delta.
        large: the :class:`LargeExponent` per delta.
        crossover: the :class:`Crossover` per branch.
        series_leading: the deep series' coefficients of h^2 and h and theory's M0 (sympy
            strings; the judge compares them with the 1/3 and -M0 of the deep-chute law).
        m0_error: M0's closed form against quadrature.
        residual_orders: delta -> order in rho_0 of series - shooting.
        evidence: the raw tables, for the report.
    """

    onset: tuple[OnsetExponents, ...]
    large: tuple[LargeExponent, ...]
    crossover: tuple[Crossover, ...]
    series_leading: dict
    m0_error: float
    residual_orders: dict
    evidence: dict = field(default_factory=dict)


def _series_is_deep_law(c: dict) -> bool:
    """The deep series' leading coefficients are 1/3 (h^2) and -M0 (h)."""
    names = {str(fs.M0_): fs.M0_}  # the symbol with its assumptions
    return (sp.simplify(sp.sympify(c["h^2"]) - sp.Rational(1, 3)) == 0
            and sp.simplify(sp.sympify(c["h"], locals=names)
                            + sp.sympify(c["M0"], locals=names)) == 0)


def measure_mean_velocity_scaling() -> MeanVelocityMeasurement:
    """Shoot the onset, test the deep series, and follow the crossover.

    Returns:
        The :class:`MeanVelocityMeasurement`.
    """
    onset = [_onset_case(d) for d in ONSET_DELTAS]
    large = [_large_h_case(d) for d in LARGE_DELTAS]
    cross = [_crossover_row(d) for d in BRANCH_DELTAS] + [_crossover_row(2.5)]
    ds = fs.deep_chute_derivation()
    leading = {"h^2": str(ds.vbar_series.coeff(h, 2)), "h": str(ds.vbar_series.coeff(h, 1)),
               "M0": str(fs.M0_)}
    # M0 closed form against direct quadrature of int_0^1 d rho / sqrt(q) (another integral)
    q_fn = sp.lambdify((rho, fs.delta_pos), ds.q, "math")
    m0_err = max(abs(quad(lambda r, d=d: 1 / math.sqrt(q_fn(r, d)), 0, 1, epsabs=0,
                          epsrel=1e-13)[0] / fs.deep_chute_coefficients(d).M0 - 1)
                 for d in (0.6, 0.8, 1.2, 2.0, 2.5))
    return MeanVelocityMeasurement(
        tuple(_onset_exponents(c) for c in onset),
        tuple(LargeExponent(c["delta"], c["n_inf"], c["n_inf_error"],
                            dict(zip(c["h"], c["local_exponent"], strict=True)))
              for c in large),
        tuple(Crossover(r["delta"], r["min_local_exponent"], r["local_exponent_decreasing"],
                        r["x_where_exponent_is_3/2"], r["x_where_increment_exponent_is_3/2"],
                        r["effective_exponent_h_in_[1.5,5]h_s"]) for r in cross),
        leading, float(m0_err),
        {c["delta"]: c["residual_order_in_rho0"] for c in large},
        {"onset (shooting vs theory)": onset, "large h (deep series)": large,
         "crossover": cross, "vbar_series": str(ds.vbar_series),
         "M0_closed_form": str(ds.M0),
         "threshold_laws": {
             "C_linear(delta>2)": str(fs.threshold_scaling_derivation().C_linear),
             "C_half(delta=2)": str(fs.threshold_scaling_derivation().C_half)}})


def _crossover_text(cross) -> str:
    if not cross:
        return ""
    min_n = min(r.min_n for r in cross)
    vbar_32 = [r.delta for r in cross if r.x32_vbar is not None]
    inc_32 = {r.delta: r.x32_increment for r in cross}
    txt = (f"Crossover (theory's branches, h/h_s in [{CROSS_X[0]:g}, {CROSS_X[-1]:g}], delta = "
           + ", ".join(f"{r.delta:g}" for r in cross) + "): d log vbar / d log h has minimum "
           f"{min_n:.4f}, "
           + ("decreasing monotonically on every branch" if all(r.monotone for r in cross)
              else "not monotone on delta = "
              + ", ".join(f"{r.delta:g}" for r in cross if not r.monotone))
           + "; it passes 3/2 on "
           + (("delta = " + ", ".join(f"{d:g}" for d in vbar_32)) if vbar_32 else "no branch")
           + ". The effective exponent of vbar over h/h_s in "
           f"[{N_EFF_X[0]:g}, {N_EFF_X[-1]:g}] is "
           + ", ".join(f"{r.n_eff:.2f}" for r in cross)
           + ". The increment's exponent d log(vbar - vbar_s)/d log(h - h_s) passes 3/2 at "
           "h/h_s = " + ", ".join(f"{v:.2f}" if v else "none" for v in inc_32.values()) + ".")
    if not vbar_32 and all(v is not None for v in inc_32.values()):
        txt += (" So a crossover through 3/2 exists for vbar - vbar_s, not for vbar itself: it "
                "explains Pouliquen's vbar ~ h^{3/2} only if vbar_s is subtracted, which his "
                "law does not do.")
    return txt


def judge_mean_velocity_scaling(m: MeanVelocityMeasurement) -> Outcome:
    """The verdict: the less favourable of :func:`exponent_verdict` and :func:`crossover_verdict`.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: when a fit cannot resolve its tolerance or theory (fold prefactor,
            vbar_s, deep series, M0) disagrees with the independent numerics.
    """
    bad = exponent_resolution_failures(m.onset, m.large)
    bad += [f"prefactor at delta = {o.delta}: theory/shooting - 1 = {o.prefactor_rel_error:.1e}"
            for o in m.onset if o.prefactor_rel_error > PREFACTOR_TOL]
    bad += [f"vbar_s at delta = {o.delta}: theory - shooting = {o.vbar_s_error:.1e}"
            for o in m.onset if o.vbar_s_error > VBAR_S_TOL]
    bad += [f"deep series - shooting at delta = {d}: order {p:.2f} in rho_0, not 2"
            for d, p in m.residual_orders.items() if abs(p - 2) > RESIDUAL_ORDER_TOL]
    if not _series_is_deep_law(m.series_leading):
        bad.append(f"deep series: leading terms {m.series_leading['h^2']} h^2 + "
                   f"{m.series_leading['h']} h, not h^2/3 - M0 h")
    if not m.m0_error <= M0_TOL:
        bad.append(f"M0 closed form vs quadrature: {m.m0_error:.1e}")
    if bad:
        raise RuntimeError("mean-velocity-scaling: the measurement cannot decide: "
                           + "; ".join(bad))
    v_exp, err, tol, laws, large_ok = exponent_verdict(m.onset, m.large)
    v_cross = crossover_verdict(m.crossover)
    verdict = least_favourable(v_exp, v_cross)
    sub = [o for o in m.onset if o.regime == "subcritical"]
    note = describe_exponents(m.onset, m.large, laws)
    if sub:
        note += (" Theory (fold_scaling) agrees with the shooting: prefactor "
                 f"-vbar'(rho_0*) sqrt(2/h'') to {max(o.prefactor_rel_error for o in m.onset):.0e}"
                 f", vbar_s to {max(o.vbar_s_error for o in m.onset):.0e}; the deep series "
                 "vbar = (g sin varphi/eta)(h^2/3 - M0 h + 2 M1 - M2/h) + O(rho_0^2) matches "
                 "shooting at order " + ", ".join(f"{p:.2f}" for p in m.residual_orders.values())
                 + f" in rho_0 (M0 closed form vs quadrature {m.m0_error:.0e}).")
    note += " " + _crossover_text(m.crossover)
    by_law = {k: [d for d, v in laws.items() if v == k] for k in ("vbar", "increment", "neither")}
    note += (" Verdict " + verdict + ": 'v ~ (h - h_s)^{1/2}' holds for vbar itself at delta = "
             + (", ".join(f"{d:g}" for d in by_law["vbar"]) or "none")
             + ", only for vbar - vbar_s at delta = "
             + (", ".join(f"{d:g}" for d in by_law["increment"]) or "none")
             + ", for neither at delta = " + (", ".join(f"{d:g}" for d in by_law["neither"])
                                              or "none")
             + "; 'v ~ h^2' " + ("holds" if large_ok else "FAILS") + " at large h; the "
             f"crossover sentence: {v_cross or 'not judged (no branches)'} (the verdict is the "
             f"less favourable of the exponents' {v_exp} and the crossover's; before issue 21 "
             f"the crossover was reported, not judged, and the verdict was {v_exp}). (Before "
             "issue 9 this check returned 'refined' whenever its numerics ran, whatever the "
             "exponents.)")
    return Outcome(
        verdict,
        expected="vbar ~ (h - h_s)^{1/2} near h_s; vbar ~ h^2 for h >> 1; exponent 3/2 as "
                 "a crossover",
        measured={"onset_exponent_of_vbar": {o.delta: o.p_vbar for o in m.onset},
                  "onset_exponent_of_vbar_minus_vbar_s": {o.delta: o.p_increment
                                                          for o in m.onset},
                  "vbar_s": {o.delta: o.vbar_s for o in m.onset},
                  "large_h_exponent": {g.delta: g.n_inf for g in m.large},
                  "onset_law": laws,
                  "min_dlogv_dlogh": min((r.min_n for r in m.crossover), default=None),
                  "x_increment_exponent_3/2": {r.delta: r.x32_increment for r in m.crossover},
                  "effective_exponent_[1.5,5]": {r.delta: r.n_eff for r in m.crossover}},
        error=err, tolerance=tol, note=note, evidence=m.evidence,
        holds=(f"v ~ (h - h_s)^(1/2) for vbar at delta = {_ds(by_law['vbar'])}, for vbar - "
               f"vbar_s at {_ds(by_law['increment'])}, for neither at {_ds(by_law['neither'])}"
               f"; v ~ h^2 {'holds' if large_ok else 'fails'}; 3/2 is a crossover of "
               + ("vbar" if v_cross == "confirmed" else "vbar - vbar_s only"
                  if v_cross == "refined" else "neither")
               if verdict == "refined" else ""))


def _ds(ds: list) -> str:
    return ", ".join(f"{d:g}" for d in ds) or "none"


@claim(
    "mean-velocity-scaling", "Text after Eq. (10)",
    "Eq. (10) yields v ~ (h - h_s)^{1/2} for small h - h_s and v ~ h^2 for large h (v = J/h, "
    "the mean velocity). It is plausible that the experimentally found scaling exponent 3/2 "
    "(Pouliquen: vbar ~ h^{3/2}/h_s) is the result of the crossover between the two regimes.",
    "numeric",
)
def check_mean_velocity_scaling() -> Outcome:
    """The registered check of ``mean-velocity-scaling``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_mean_velocity_scaling(measure_mean_velocity_scaling())


_FS = "tests/test_falsify_scalings.py::"
falsifiers("mean-velocity-scaling", {
    _FS + "test_mean_velocity_today_increment_only_refined": "refined",
    _FS + "test_mean_velocity_vbar_itself_half_confirmed": "confirmed",
    _FS + "test_mean_velocity_no_half_law_refuted": "refuted",
    _FS + "test_mean_velocity_large_h_exponent_not_two_refuted": "refuted",
    _FS + "test_mean_velocity_no_crossover_through_three_halves_refuted": "refuted",
})


# ---------------------------------------------------------------------------- Pouliquen
# (the curves, their h/h_s and deltas: verification.studies.pouliquen)

#: curves within 20 % of each other (max/min <= 1.2 over delta) count as coinciding -- well
#: above the model's numerical error (1e-7, CROSS_TOL) and within the scatter of a collapse plot
COLLAPSE_SPREAD = 1.2
#: mean_velocity against independent shooting, relative -- interpolation error ~1e-9
#: (FlowingBranch.interpolation_error) plus shooting ~1e-12, margin for the rho_0 -> h trip
CROSS_TOL = 1e-7


def _pouliquen_crosscheck() -> dict:
    """mean_velocity against independent shooting at two points per delta (h/h_s = 1.5, 5)."""
    out = {}
    for d in (0.6, 1.8):
        br = fs.flowing_branch(d)
        for x in (1.5, 5.0):
            s = _shoot(float(br.rho0(x * br.h_s)), d)
            out[f"delta={d}, x={x}"] = abs(fs.mean_velocity(s.h, d) / (s.J / s.h) - 1)
    return out


def collapse_verdict(spreads: dict) -> tuple[str, float, float]:
    """Verdict on "the normalisation does not collapse the curves" from their spreads.

    Refuted: in some normalisation the curves coincide (spread <= ``COLLAPSE_SPREAD``) at every
    h/h_s -- a collapse; confirmed: in every normalisation they differ by more than that at
    every h/h_s; refined: between (they coincide over part of the window only).

    Args:
        spreads: normalisation name -> the spread max/min over delta at each h/h_s.

    Returns:
        ``(verdict, error, tolerance)``: error is min/max of the curves where they come
        closest, max over normalisations (1 would be identical curves); tolerance
        1/``COLLAPSE_SPREAD``: error <= tolerance iff confirmed.
    """
    arr = [np.asarray(s, dtype=float) for s in spreads.values()]
    if any(a.max() <= COLLAPSE_SPREAD for a in arr):
        verdict = "refuted"
    elif all(a.min() >= COLLAPSE_SPREAD for a in arr):
        verdict = "confirmed"
    else:
        verdict = "refined"
    return verdict, max(1.0 / float(a.min()) for a in arr), 1.0 / COLLAPSE_SPREAD


def describe_collapse(verdict: str, spreads: dict, x) -> str:
    """The spreads, the criterion and the verdict in words (for the collapse notes).

    Args:
        verdict: the verdict of :func:`collapse_verdict`.
        spreads: normalisation name -> the spread at each h/h_s.
        x: the values of h/h_s.

    Returns:
        The text.
    """
    x = np.asarray(x, dtype=float)
    parts = []
    for name, s in spreads.items():
        s = np.asarray(s, dtype=float)
        close = x[s <= COLLAPSE_SPREAD]
        parts.append(f"{name}: spread {s.min():.2f}-{s.max():.2f}"
                     + (f", within {COLLAPSE_SPREAD:g} at h/h_s = "
                        + ", ".join(f"{v:.2f}" for v in close) if close.size else ""))
    crit = (f"Criterion: curves whose max/min over delta is <= {COLLAPSE_SPREAD:g} (within "
            f"{100 * (COLLAPSE_SPREAD - 1):.0f} %) at every h/h_s collapse (refuted); > "
            f"{COLLAPSE_SPREAD:g} at every h/h_s is no collapse (confirmed); between, refined. "
            "Reported error = min/max where the curves come closest (1 = identical), tolerance "
            f"1/{COLLAPSE_SPREAD:g}.")
    outcome = {"confirmed": "no collapse: the curves differ by more than the criterion at "
                            "every h/h_s in every normalisation",
               "refined": "no collapse over the whole window, but the curves coincide within "
                          "the criterion over part of it",
               "refuted": "the curves collapse in at least one normalisation"}[verdict]
    old = ("confirmed" if all(np.asarray(v, dtype=float).min() > COLLAPSE_SPREAD
                              for v in spreads.values()) else "refuted")
    hist = (f" (Before issue 9 a spread <= {COLLAPSE_SPREAD:g} at any single h/h_s counted as a "
            f"collapse, with no refined case; under that criterion the verdict is {old}.)")
    return f"Spread max/min at fixed h/h_s: {'; '.join(parts)}: {outcome}. {crit}{hist}"


@dataclass(frozen=True)
class CollapseMeasurement:
    """What the collapse check measured: vbar/sqrt(g h) at fixed h/h_s on the flowing branches.

    Attributes:
        x: the values of h/h_s.
        deltas: the branches' delta values.
        spread_varying: the spread max/min over delta at each x, sin(varphi) from the
            glass-bead angles.
        spread_constant: the same with sin(varphi) held constant.
        loglog_slope: the log-log slopes of the curves.
        sin_varphi: delta -> sin(varphi).
        crosscheck_max: mean_velocity against independent shooting (largest relative
            difference).
        evidence: the raw curves, for the report.
    """

    x: tuple
    deltas: tuple
    spread_varying: tuple
    spread_constant: tuple
    loglog_slope: dict
    sin_varphi: dict
    crosscheck_max: float
    evidence: dict = field(default_factory=dict)


def measure_pouliquen_collapse() -> CollapseMeasurement:
    """Compute the curves in both normalisations and cross-check them by shooting.

    Returns:
        The :class:`CollapseMeasurement`.
    """
    var = pouliquen_curves(sin_varphi)
    const = pouliquen_curves(lambda d: 1.0)
    cross = _pouliquen_crosscheck()
    sins = {d: sin_varphi(d) for d in BRANCH_DELTAS}
    return CollapseMeasurement(
        tuple(float(v) for v in POULIQUEN_X), tuple(BRANCH_DELTAS),
        tuple(var["spread_max_over_min"]),
        tuple(const["spread_max_over_min"]), var["loglog_slope"], sins, max(cross.values()),
        {"sin(varphi) tan = phi0 + delta (phi1 - phi0), phi0 = tan 21, phi1 = tan 33": var,
         "sin(varphi) = const": const, "mean_velocity_vs_shooting_rel": cross,
         "h_s": {d: fs.flowing_branch(d).h_s for d in BRANCH_DELTAS}})


def judge_pouliquen_collapse(m: CollapseMeasurement) -> Outcome:
    """The verdict by :func:`collapse_verdict`.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: if mean_velocity disagrees with shooting beyond ``CROSS_TOL``.
    """
    if not m.crosscheck_max <= CROSS_TOL:
        raise RuntimeError(f"pouliquen-collapse: mean_velocity differs from shooting by "
                           f"{m.crosscheck_max:.1e} > {CROSS_TOL:g}: the curves are not trusted")
    spreads = {"sin(varphi) from the angle": m.spread_varying,
               "sin(varphi) constant": m.spread_constant}
    verdict, err, tol = collapse_verdict(spreads)
    sv, sc = np.asarray(m.spread_varying), np.asarray(m.spread_constant)
    tighter = "varying" if sv.max() < sc.max() else "constant"
    note = (
        f"vbar = (g sin varphi/eta) F(h, delta) with g = eta = 1 and h in units of the OP length "
        f"sqrt(D/a); curves vbar/sqrt(h) at h/h_s in [{m.x[0]:g}, {m.x[-1]:g}] for delta = "
        f"{', '.join(f'{d:g}' for d in m.deltas)}, sin(varphi) from tan(varphi) = phi0 + delta "
        f"(phi1 - phi0), phi0 = tan 21 deg, phi1 = tan 33 deg (sin varphi = "
        f"{min(m.sin_varphi.values()):.3f}-{max(m.sin_varphi.values()):.3f}), or held constant. "
        + describe_collapse(verdict, spreads, m.x)
        + f" The {tighter} sin(varphi) gives the tighter curves. The shape also differs from "
        f"Pouliquen's straight line beta h/h_s (beta = {BETA_POULIQUEN}, log-log slope 1): the "
        f"model's log-log slopes over [{m.x[0]:g}, {m.x[-1]:g}] are "
        + ", ".join(f"{v:.2f}" for v in m.loglog_slope.values())
        + "; beta itself cannot be compared, since eta (and the unit of h) is free in the "
        "model. mean_velocity was cross-checked against independent shooting (max relative "
        f"difference {m.crosscheck_max:.1e}).")
    return Outcome(
        verdict,
        expected=f"no collapse: spread of vbar/sqrt(gh) over delta at fixed h/h_s > "
                 f"{COLLAPSE_SPREAD:g}",
        measured={"spread_varying_sin": [float(sv.min()), float(sv.max())],
                  "spread_constant_sin": [float(sc.min()), float(sc.max())],
                  "loglog_slope": m.loglog_slope},
        error=err, tolerance=tol, note=note,
        evidence={**m.evidence, "h_over_hs": list(m.x), "sin_varphi": m.sin_varphi})


@claim(
    "pouliquen-collapse", "Text after Eq. (10)",
    "Renormalization vbar/sqrt(g h), h/h_s as in Pouliquen (vbar/sqrt(g h) = beta h/h_s) does "
    "not collapse our results onto a single curve.",
    "numeric",
)
def check_pouliquen_collapse() -> Outcome:
    """The registered check of ``pouliquen-collapse``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_pouliquen_collapse(measure_pouliquen_collapse())


falsifiers("pouliquen-collapse", {
    _FS + "test_pouliquen_today_far_apart_confirmed": "confirmed",
    _FS + "test_pouliquen_curves_cross_refined": "refined",
    _FS + "test_pouliquen_curves_collapse_refuted": "refuted",
})


# ---------------------------------------------------------------------------- deep chute

#: deltas of the deep-chute comparisons
DEEP_DELTAS = (0.8, 1.2)
#: surface values rho_0 of the compared stationary profiles (h from ~8 to ~17) -- the layer's
#: error rho_0/2 >= 5e-7 and the image's O(rho_0^2) >= 1e-12 both stand above round-off
DEEP_RHO0 = (1e-3, 1e-4, 1e-5, 1e-6)
#: round-off floor of the spectral profile near the bed (rho = O(1))
_ROUND = 1e-14
#: a compared quantity must exceed the round-off floor this many times to be informative
DEEP_INFORMATIVE = 10.0
#: ``|err_layer/rho_0 - 1/2|`` -- the layer misses its mirror image rho_0/2 (1 + O(rho_0)); with
#: rho_0 <= 1e-3 the correction is ~1e-3, so 0.01 (2 % of rho_0/2)
DEEP_RATIO_TOL = 0.01
#: with the image the interaction O(rho_0^2) remains -- err_image <= 3 rho_0^2 + round-off
DEEP_IMAGE_COEF = 3.0
#: a closed form that is the deep limit misses the profiles by O(rho_0) ~ e^{-sqrt(delta) h};
#: an error above rho_0 itself means it is not (an O(1) error exceeds it by >= 3 orders)
DEEP_VANISH = 1.0
#: closed form against an independent solve_ivp of rho_s = -rho sqrt(q(rho)) (rtol 1e-13)
DEEP_ODE_TOL = 1e-11
#: the delta = 1/2 heteroclinic against theory.front's standing front -- both closed forms
DEEP_HET_TOL = 1e-15
#: the second half (judged, see the docs page) -- with delta = delta0 - beta h_x (Eq. 13)
#: a closure J = const sets the surface slope through J(h, delta) = J0 -- uniquely,
#: and so "set by the sand poured upstream", where J is strictly monotone in delta at fixed
#: deep h. dJ/ddelta of theory's flowing state (theory.flow_scalings.flowing_state) by
#: central differences of step DEEP_SLOPE_STEP (error from twice the step), at the depths
#: DEEP_SLOPE_H and deltas DEEP_SLOPE_DELTAS (the deep range, delta from 0.6 to 1.8)
DEEP_SLOPE_H = (10.0, 20.0, 40.0)
DEEP_SLOPE_DELTAS = (0.6, 0.8, 1.0, 1.2, 1.5, 1.8)
DEEP_SLOPE_STEP = 1e-4


def _first_order_layer(d: float) -> float:
    """max |rho_bl - rho| with rho from solve_ivp of rho_s = -rho sqrt(q(rho)), rho(0) = 1."""
    q_fn = sp.lambdify((rho, fs.delta_pos), fs.deep_chute_derivation().q, "math")
    s_end = 30.0 / math.sqrt(d)
    sol = solve_ivp(lambda s_, r: [-r[0] * math.sqrt(q_fn(r[0], d))], (0, s_end), [1.0],
                    method="DOP853", rtol=1e-13, atol=1e-18, dense_output=True)
    ss = np.linspace(0, s_end, 301)
    return float(np.max(np.abs(sol.sol(ss)[0] - fs.deep_chute_profile(ss - s_end, s_end, d))))


@dataclass(frozen=True)
class DeepCase:
    """One stationary profile against the closed-form deep layer.

    The profile is :func:`theory.stationary.profile` at surface value rho0.

    Attributes:
        delta: the control parameter of Eq. 4.
        rho0: the surface value.
        h: the profile's depth.
        err_layer: ``max |rho - rho_bl|`` without the mirror image.
        err_image: the same with the mirror image.
    """

    delta: float
    rho0: float
    h: float
    err_layer: float
    err_image: float


def _profile_case(d: float, r0: float) -> DeepCase:
    prof = stationary.profile(r0, d)
    zz = np.unique(np.concatenate([flow.chebyshev_grid(prof.h, 257),
                                   np.linspace(-prof.h, 0, 401)]))
    spec = prof.rho_at(zz)
    e_bl = float(np.max(np.abs(spec - fs.deep_chute_profile(zz, prof.h, d))))
    e_img = float(np.max(np.abs(spec - fs.deep_chute_profile(zz, prof.h, d, image=True))))
    return DeepCase(d, float(r0), float(prof.h), e_bl, e_img)


@dataclass(frozen=True)
class DeepChuteMeasurement:
    """What the deep-chute check measured; the judgement reads only this.

    Attributes:
        residuals: sympy residuals of the closed form (``"0"`` when exact): Eq. 4, the first
            integral, rho_bl(0) - 1, rho_bl(infinity), the delta = 1/2 heteroclinic.
        heteroclinic_vs_front: max difference against :mod:`theory.front`'s standing front.
        first_order_ode_error: max difference against an independent solve_ivp.
        cases: the compared profiles (:class:`DeepCase`).
        rho_bl: the closed form (sympy text).
        evidence: the derivation's pieces, for the report.
        flux_slope: (delta, h, dJ/ddelta, its error) over the deep range: the J = const
            closure's slope.
    """

    residuals: dict
    heteroclinic_vs_front: float
    first_order_ode_error: float
    cases: tuple[DeepCase, ...]
    rho_bl: str = ""
    evidence: dict = field(default_factory=dict)
    #: (delta, h, dJ/ddelta, its error) over the deep range -- the J = const closure's slope
    flux_slope: tuple = ()


def measure_deep_chute() -> DeepChuteMeasurement:
    """Check the closed form symbolically and against profiles, and sample dJ/ddelta.

    Returns:
        The :class:`DeepChuteMeasurement`.
    """
    ds = fs.deep_chute_derivation()
    at_bed = sp.simplify(ds.rho_bl.subs(fs.s, 0) - 1)
    at_inf = sp.limit(ds.rho_bl.subs(fs.delta_pos, sp.Rational(6, 5)), fs.s, sp.oo)
    # delta = 1/2: the layer detaches into the standing front of Eq. (4) (V = 0); compare with
    # theory.front (rho = 1 below, 0 above)
    zf = 3.0
    ss = np.linspace(-10, 16, 53)
    het = sp.lambdify(fs.s, ds.heteroclinic.subs(fs.s_f, zf), "numpy")(ss)
    het_vs_front = float(np.max(np.abs(het - front_profile(ss, 0.0, 0.5, zf))))
    ode_err = {d: _first_order_layer(d) for d in DEEP_DELTAS}
    cases = tuple(_profile_case(d, r0) for d in DEEP_DELTAS for r0 in DEEP_RHO0)
    slopes = tuple(_flux_slope(d, hv) for hv in DEEP_SLOPE_H for d in DEEP_SLOPE_DELTAS)
    return DeepChuteMeasurement(
        {"Eq. (4)": str(ds.residual), "first integral": str(ds.first_integral_residual),
         "rho_bl(0) - 1": str(at_bed), "rho_bl(infinity) (delta = 6/5)": str(at_inf),
         "heteroclinic (delta = 1/2)": str(ds.heteroclinic_residual)},
        het_vs_front, max(ode_err.values()), cases, str(ds.rho_bl),
        {"Q(u)": str(ds.Q), "linear_ode": str(ds.linear_ode), "p": str(ds.p), "A": str(ds.A),
         "B": str(ds.B), "M0": str(ds.M0), "heteroclinic(delta=1/2)": str(ds.heteroclinic),
         "first_order_ode_max_err": ode_err}, slopes)


def _flux_slope(d: float, hv: float) -> tuple[float, float, float, float]:
    """(delta, h, dJ/ddelta, error) of theory's flowing layer, central differences."""
    g, err = central_difference(lambda x: fs.flowing_state(hv, x).J, d, DEEP_SLOPE_STEP)
    return d, hv, g, err


def closure_sets_slope(slopes: tuple) -> str:
    """The verdict on the second half: does the closure J = const set the surface slope?

    Args:
        slopes: (delta, h, dJ/ddelta, error) samples.

    Returns:
        ``"confirmed"`` if dJ/ddelta keeps one sign beyond its error at every sample (the
        supply fixes delta, hence h_x, uniquely), ``"refuted"`` if it changes sign (a supply
        with two slopes), ``"refined"`` if some sample cannot tell, ``""`` without samples.
    """
    if not slopes:
        return ""
    signs = {math.copysign(1.0, g) for _, _, g, err in slopes if abs(g) > err}
    if len(signs) > 1:
        return "refuted"
    return "confirmed" if all(abs(g) > err for _, _, g, err in slopes) else "refined"


def _closure_text(m: DeepChuteMeasurement, v: str) -> str:
    if not m.flux_slope:
        return "The closure J = const (the second half) is not sampled."
    gs = [g for _, _, g, _ in m.flux_slope]
    return (f"The second half: with delta = delta0 - beta h_x, J(h, delta) = J0 sets the surface "
            f"slope; dJ/ddelta (units g sin varphi/eta) of the flowing layer at h = "
            f"{', '.join(f'{h:g}' for h in DEEP_SLOPE_H)}, delta = "
            f"{', '.join(f'{d:g}' for d in DEEP_SLOPE_DELTAS)} lies in [{min(gs):.4g}, "
            f"{max(gs):.4g}] (largest error {max(e for *_, e in m.flux_slope):.1e}): "
            + ("one sign everywhere, so the supply fixes the slope uniquely, and it differs "
               "from the plane's unless J0 = J(h, delta0)" if v == "confirmed" else
               "it changes sign: a supply can be carried at two slopes" if v == "refuted"
               else "not resolved at every sample") + f" ({v}).")


def judge_deep_chute(m: DeepChuteMeasurement) -> Outcome:
    """The verdict: the less favourable of the closed form's and :func:`closure_sets_slope`'s.

    The closed form: refuted if it is not an exact solution of Eq. 4 (a sympy residual, the
    independent ODE solve or the delta = 1/2 front disagree), or does not approach the deep
    stationary profiles (error > ``DEEP_VANISH`` rho_0); refined if it does, but the error is
    not its mirror image (err/rho_0 not 1/2 within ``DEEP_RATIO_TOL``, or the image leaves more
    than ``DEEP_IMAGE_COEF`` rho_0^2); confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: for an uninformative case (within round-off).
    """
    weak = [c for c in m.cases if min(c.rho0 / 2, DEEP_IMAGE_COEF * c.rho0**2)
            < DEEP_INFORMATIVE * _ROUND]
    if weak or not m.cases:
        raise RuntimeError("deep-chute: cases with rho_0/2 or 3 rho_0^2 within round-off "
                           f"cannot discriminate: rho_0 = {[c.rho0 for c in weak]}")
    exact = (all(v == "0" for v in m.residuals.values())
             and m.heteroclinic_vs_front <= DEEP_HET_TOL
             and m.first_order_ode_error <= DEEP_ODE_TOL)
    vanish = all(c.err_layer <= DEEP_VANISH * c.rho0 + _ROUND for c in m.cases)
    ratio_dev = max(abs(c.err_layer / c.rho0 - 0.5) for c in m.cases)
    image_ok = all(c.err_image <= DEEP_IMAGE_COEF * c.rho0**2 + _ROUND for c in m.cases)
    if not (exact and vanish):
        verdict = "refuted"
    elif ratio_dev <= DEEP_RATIO_TOL and image_ok:
        verdict = "confirmed"
    else:
        verdict = "refined"
    first = verdict
    second = closure_sets_slope(m.flux_slope)
    verdict = least_favourable(first, second)
    cases_txt = "; ".join(
        f"delta = {c.delta:g}, rho_0 = {c.rho0:.0e} (h = {c.h:.2f}): err/rho_0 = "
        f"{c.err_layer / c.rho0:.4f}, with image err/rho_0^2 = {c.err_image / c.rho0**2:.2f}"
        for c in m.cases)
    note = (
        "Analytic: with rho_0 -> 0 the first integral is rho_z^2 = G(rho) - G(0) = rho^2 q(rho); "
        "u = 1/rho obeys u_s^2 = Q(u) (quadratic) hence the LINEAR u_ss = delta u - (delta+1)/3, "
        f"so rho_bl(s) = {m.rho_bl or '1/(p + A e^(sqrt(delta) s) + B e^(-sqrt(delta) s))'}, "
        "s = z + h. sympy residuals: " + ", ".join(f"{k} {v}" for k, v in m.residuals.items())
        + "; against an independent solve_ivp of rho_s = -rho sqrt(q) "
        f"{m.first_order_ode_error:.0e} (tolerance {DEEP_ODE_TOL:g}); at delta = 1/2 (A = B = 0, "
        "the layer detaches) the "
        f"standing front 1/(1 + e^((s - s_f)/sqrt 2)) matches theory.front to "
        f"{m.heteroclinic_vs_front:.0e}. Against the stationary profiles (spectral, "
        "theory.stationary) at surface values " + ", ".join(f"{r:.0e}" for r in DEEP_RHO0)
        + f": {cases_txt}. Expected: the layer misses its mirror image in the free surface, "
        f"err = rho_0/2 (1 + O(rho_0)) (|err/rho_0 - 1/2| <= {DEEP_RATIO_TOL:g}; measured "
        f"{ratio_dev:.1e}), and with the image added err <= {DEEP_IMAGE_COEF:g} rho_0^2 ("
        + ("holds" if image_ok else "FAILS") + "); an error above rho_0 would mean the closed "
        "form is not the deep limit (" + ("not seen" if vanish else "SEEN") + "). (Since issue "
        "9 the profiles are chosen by rho_0, where rho_0/2 and rho_0^2 stand above round-off; "
        "the former cases at h = 10, 20, 40 included h = 40, where rho_0 < 1e-14 and the "
        "comparison could not fail. The criteria are the old ones.) " + _closure_text(m, second)
        + f" Verdict: the less favourable of the closed form's ({first}) and the closure's "
        f"({second or 'not judged'}); before issue 21 the second half was a remark and the "
        f"verdict was {first}.")
    if not exact:
        note = "The closed form is NOT an exact solution of Eq. (4) as checked. " + note
    return Outcome(verdict, expected="closed-form deep-chute solution of Eq. (4)",
                   measured={"rho_bl": m.rho_bl,
                             "err_over_rho0": {f"{c.delta:g}, {c.rho0:.0e}": c.err_layer / c.rho0
                                               for c in m.cases}},
                   error=ratio_dev, tolerance=DEEP_RATIO_TOL, note=note,
                   evidence={**m.evidence, "residuals": m.residuals,
                             "heteroclinic_vs_theory.front": m.heteroclinic_vs_front,
                             "profiles": [vars(c) for c in m.cases]})


@claim(
    "deep-chute", "Text after Eq. (10) (deep chute)",
    "For a deep chute (h >> 1) the stationary solution of Eq. (4) can be found analytically "
    "(cf. Aranson, Kalatsky, Vinokur). In this case the slope of the free surface may differ "
    "from that of the plane and is set by the sand poured upstream; the closure is J = const.",
    "symbolic",
)
def check_deep_chute() -> Outcome:
    """The registered check of ``deep-chute``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_deep_chute(measure_deep_chute())


falsifiers("deep-chute", {
    _FS + "test_deep_chute_today_mirror_image_confirmed": "confirmed",
    _FS + "test_deep_chute_flux_not_monotone_in_delta_refuted": "refuted",
    _FS + "test_deep_chute_flux_slope_unresolved_refined": "refined",
    _FS + "test_deep_chute_residual_not_zero_refuted": "refuted",
    _FS + "test_deep_chute_error_does_not_vanish_refuted": "refuted",
    _FS + "test_deep_chute_error_not_the_image_refined": "refined",
})
