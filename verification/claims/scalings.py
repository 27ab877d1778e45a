"""Claims on the flowing branch (text after Eq. 10): mean-velocity scalings, Pouliquen's
normalisation, and the deep chute.

Theory numbers come from :mod:`theory.flow_scalings`. The independent numerics here shoot
Eq. (4) from the free surface with scipy's DOP853 (rho = rho_0, rho_z = 0 at z = 0, integrated
down to the depth where rho = 1), carrying the flux integrand of Eq. (10) and the variational
equation d rho / d rho_0 along: no quadrature of Eq. (8) and no spectral profile is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from theory import chute_stability, flow, stationary
from theory import flow_scalings as fs
from theory.front import front_profile
from theory.symbols import delta, h, rho

from ..registry import Outcome, claim

# ---------------------------------------------------------------------------- shooting

_RTOL = 1e-13  # DOP853 tolerance: global errors in h and J of ~1e-12 relative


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


# ---------------------------------------------------------------------------- onset


def _fit_onset(dH: np.ndarray, dV: np.ndarray, p_exact: float, q: float) -> dict:
    """Exponent and prefactor of dV ~ C dH^p, extrapolated to dH -> 0.

    Local slopes between consecutive points behave as p + c dH^q (q the order of the first
    correction: 1/2 at a fold or at delta = 2, 1 for delta > 2); a linear fit in dH^q
    extrapolates to p0. Likewise dV / dH^p_exact = C0 + c' dH^q gives C0.
    """
    lx, ly = np.log(dH), np.log(dV)
    p_fit = float(np.polyfit(lx, ly, 1)[0])
    local = np.diff(ly) / np.diff(lx)
    mid = np.sqrt(dH[1:] * dH[:-1]) ** q
    p0 = float(np.polyfit(mid, local, 1)[1])
    C0 = float(np.polyfit(dH**q, dV / dH**p_exact, 1)[1])
    return {"p_fit": p_fit, "p_extrapolated": p0, "local_slopes": local.tolist(), "C0": C0}


_REL_DH = np.geomspace(1e-8, 1e-4, 9)  # (h - h_s)/h_s of the onset fits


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
    fit = _fit_onset(dH, dV, fold.exponent, q)
    fit_v = float(np.polyfit(np.log(dH), np.log(V), 1)[0])
    return {"delta": d, "regime": fold.regime, "h_s_shooting": hs, "h_s_theory": fold.h_s,
            "rho0_star_shooting": r_star, "rho0_star_theory": fold.rho0_star,
            "vbar_s_shooting": vs, "vbar_s_theory": fold.vbar_s,
            "d2h_shooting": d2h, "d2h_theory": fold.d2h,
            "exponent_theory": fold.exponent, "C_theory": fold.coefficient,
            "C_theory_error": fold.error, "dh_over_hs": (dH / hs).tolist(),
            "exponent_of_vbar_itself": fit_v, **fit}


def _onset_ok(c: dict) -> bool:
    # exponent: ODE errors ~1e-12 h_s against dH >= 1e-8 h_s shift local slopes by <= 1e-4;
    # the O(dH^{2q}) term left out of the extrapolation is <= ~1e-3 at dH = 1e-4 h_s
    # (|c| ~ 1, h_s ~ 1-6). Prefactor: same terms, relative.
    return (abs(c["p_extrapolated"] - c["exponent_theory"]) <= 2e-3
            and abs(c["C0"] / c["C_theory"] - 1) <= 2e-3
            and abs(c["vbar_s_shooting"] - c["vbar_s_theory"])
            <= 1e-9 * max(1.0, c["vbar_s_theory"]))


# ---------------------------------------------------------------------------- large h


def _large_h_case(d: float) -> dict:
    """Deep series against shooting (relative residual ~ rho_0^2) and the local exponent."""
    c = fs.deep_chute_coefficients(d)
    r0s = np.array([1e-2, 1e-3, 1e-4, 1e-5])
    res, hs = [], []
    for r0 in r0s:
        s = _shoot(float(r0), d)
        v_series = float(fs.deep_chute_mean_velocity(s.h, d))
        res.append((s.J / s.h - v_series) / (s.J / s.h))
        hs.append(s.h)
    res = np.array(res)
    slope = float(np.polyfit(np.log(r0s), np.log(np.abs(res)), 1)[0])
    hh = np.array([10.0, 20.0, 40.0, 80.0, 160.0])
    n = fs.local_exponent(hh, d)
    return {"delta": d, "b1=M0": c.M0, "b0=2M1": c.b0, "bm1=M2": c.bm1,
            "shoot_rho0": r0s.tolist(), "shoot_h": hs, "relative_residual": res.tolist(),
            "residual_order_in_rho0": slope, "h": hh.tolist(), "local_exponent": n.tolist(),
            "(n-2) h / (3 M0)": ((n - 2) * hh / (3 * c.M0)).tolist()}


def _large_h_ok(c: dict) -> bool:
    # the O(rho_0) corrections cancel: residual order 2 in rho_0 (fit over rho_0 = 1e-2..1e-5,
    # where O(rho_0^3) shifts the slope by < 0.1); n -> 2 with n - 2 ~ 3 M0 / h (within 10% at
    # h = 160, where the next term is O(1/h) relative ~ M0^2/h ~ 1%)
    return (abs(c["residual_order_in_rho0"] - 2) <= 0.1
            and all(x > 2 for x in c["local_exponent"])
            and abs(c["(n-2) h / (3 M0)"][-1] - 1) <= 0.1)


# ---------------------------------------------------------------------------- crossover

_DELTAS = (0.6, 0.8, 1.0, 1.2, 1.5, 1.8)  # subcritical branches (also used for Pouliquen)


def _crossover_row(d: float) -> dict:
    br = fs.flowing_branch(d)
    x = np.geomspace(1.0005, 30.0, 40)
    n = fs.local_exponent(x * br.h_s, d)
    n_inc = fs.local_exponent(x * br.h_s, d, increment=True)
    i32 = np.flatnonzero(np.diff(np.sign(n_inc - 1.5)))
    x32 = None
    if i32.size:
        k = int(i32[0])
        x32 = brentq(lambda xx: fs.local_exponent(xx * br.h_s, d, increment=True) - 1.5,
                     x[k], x[k + 1], xtol=1e-10)
    xs = np.linspace(1.5, 5.0, 15)
    n_eff = float(np.polyfit(np.log(xs), np.log(fs.mean_velocity(xs * br.h_s, d)), 1)[0])
    return {"delta": d, "h_s": br.h_s, "min_local_exponent": float(n.min()),
            "local_exponent_decreasing": bool(np.all(np.diff(n) < 0)),
            "x_of_min": float(x[np.argmax(-n)]), "x_where_increment_exponent_is_3/2": x32,
            "effective_exponent_h_in_[1.5,5]h_s": n_eff,
            "table_x": x[::5].tolist(), "table_n": n[::5].tolist(),
            "table_n_increment": n_inc[::5].tolist()}


@claim(
    "mean-velocity-scaling", "Text after Eq. (10)",
    "Eq. (10) yields v ~ (h - h_s)^{1/2} for small h - h_s and v ~ h^2 for large h (v = J/h, "
    "the mean velocity). It is plausible that the experimentally found scaling exponent 3/2 "
    "(Pouliquen: vbar ~ h^{3/2}/h_s) is the result of the crossover between the two regimes.",
    "numeric",
)
def check_mean_velocity_scaling() -> Outcome:
    onset = [_onset_case(d) for d in (0.6, 1.2, 1.8, 2.0, 2.5)]
    large = [_large_h_case(d) for d in (0.8, 2.5)]
    cross = [_crossover_row(d) for d in _DELTAS] + [_crossover_row(2.5)]
    ds = fs.deep_chute_derivation()
    lead = ds.vbar_series.coeff(h, 2)
    lin = ds.vbar_series.coeff(h, 1)
    symbolic_ok = lead == sp.Rational(1, 3) and lin == -fs.M0_
    # M0 closed form against direct quadrature of int_0^1 d rho / sqrt(q) (another integral)
    q_fn = sp.lambdify((rho, fs.delta_pos), ds.q, "math")
    m0_err = max(abs(quad(lambda r, d=d: 1 / math.sqrt(q_fn(r, d)), 0, 1, epsabs=0,
                          epsrel=1e-13)[0] / fs.deep_chute_coefficients(d).M0 - 1)
                 for d in (0.6, 0.8, 1.2, 2.0, 2.5))
    on_ok = [_onset_ok(c) for c in onset]
    lg_ok = [_large_h_ok(c) for c in large]
    numeric_ok = all(on_ok) and all(lg_ok) and symbolic_ok and m0_err <= 1e-11
    min_n = min(r["min_local_exponent"] for r in cross)
    monotone = all(r["local_exponent_decreasing"] for r in cross)
    x32 = {r["delta"]: r["x_where_increment_exponent_is_3/2"] for r in cross}
    n_eff = {r["delta"]: r["effective_exponent_h_in_[1.5,5]h_s"] for r in cross}
    evidence = {
        "onset (shooting vs theory)": onset, "onset_ok": on_ok,
        "large h (deep series)": large, "large_h_ok": lg_ok,
        "vbar_series": str(ds.vbar_series), "M0_closed_form": str(ds.M0),
        "M0_vs_quadrature_max_rel": m0_err, "crossover": cross,
        "threshold_laws": {"C_linear(delta>2)": str(fs.threshold_scaling_derivation().C_linear),
                           "C_half(delta=2)": str(fs.threshold_scaling_derivation().C_half)},
    }
    sub = [c for c in onset if c["regime"] == "subcritical"]
    note = (
        "(a) Onset. For 1/2 < delta < 2 the flowing branch starts at a fold of h(rho_0): "
        "rho_0* - rho_0 ~ (h - h_s)^{1/2}, so vbar tends to a FINITE vbar_s (e.g. "
        + ", ".join(f"{c['vbar_s_theory']:.4g} at delta={c['delta']}" for c in sub)
        + ", g sin/eta = 1) and the (h - h_s)^{1/2} law holds for vbar - vbar_s (shooting: "
        "extrapolated exponents "
        + ", ".join(f"{c['p_extrapolated']:.5f}" for c in sub)
        + "; prefactor -vbar'(rho_0*) sqrt(2/h'') confirmed to "
        + f"{max(abs(c['C0'] / c['C_theory'] - 1) for c in onset):.0e}), while vbar itself has "
        "exponent ~0 (fits "
        + ", ".join(f"{c['exponent_of_vbar_itself']:.1e}" for c in sub)
        + "): the flow starts with a jump (hysteresis). For delta > 2 (supercritical, h_s = "
        "h_c) vbar -> 0 linearly, vbar = alpha_hat h_c^2 (h - h_c)/h_1 (exponent 1, measured "
        f"{onset[-1]['p_extrapolated']:.5f}); only at delta = 2 (h_1 = 0) does vbar itself "
        f"scale as (h - h_c)^{{1/2}} (measured {onset[-2]['p_extrapolated']:.5f}). "
        "(b) Large h: vbar = (g sin varphi/eta)(h^2/3 - M0 h + 2 M1 - M2/h) + O(rho_0^2) from the "
        "deep-chute layer (leading 1/3 and M0 in closed form, checked against quadrature and "
        "shooting; the O(rho_0) terms cancel); local exponent -> 2 from ABOVE, n ~ 2 + 3 M0/h. "
        f"(c) Crossover: d log vbar / d log h is > 2 everywhere on every branch (min {min_n:.4f} "
        "on h/h_s in [1.0005, 30]), "
        + ("decreasing monotonically" if monotone else "not monotone, but")
        + " from infinity at onset; it never passes 3/2, and the effective exponent over "
        "h/h_s in [1.5, 5] is "
        + ", ".join(f"{v:.2f}" for v in n_eff.values())
        + " (delta = " + ", ".join(str(k) for k in n_eff) + "). Only the increment exponent "
        "d log(vbar - vbar_s)/d log(h - h_s) crosses over from 1/2 (1 for delta > 2) to 2, "
        "passing 3/2 at h/h_s = "
        + ", ".join(f"{v:.2f}" if v else "none" for v in x32.values())
        + ". So 'v ~ (h - h_s)^{1/2}' holds for vbar - vbar_s (for vbar only at delta = 2), "
        "'v ~ h^2' holds, and a crossover explains Pouliquen's vbar ~ h^{3/2} only if vbar_s "
        "is subtracted, which his law does not do."
    )
    if not numeric_ok:
        return Outcome("open", expected="exponent 1/2 at onset, 2 at large h",
                       measured={"onset_ok": on_ok, "large_ok": lg_ok, "m0_err": m0_err},
                       note="a numerical check failed; " + note, evidence=evidence)
    worst = max(abs(c["p_extrapolated"] - c["exponent_theory"]) for c in onset)
    return Outcome(
        "refined",
        expected="vbar ~ (h - h_s)^{1/2} near h_s; vbar ~ h^2 for h >> 1; exponent 3/2 as "
                 "a crossover",
        measured={"onset_exponent_of_vbar_minus_vbar_s": {c["delta"]: c["p_extrapolated"]
                                                          for c in onset},
                  "onset_exponent_of_vbar": {c["delta"]: c["exponent_of_vbar_itself"]
                                             for c in onset},
                  "vbar_s": {c["delta"]: c["vbar_s_theory"] for c in onset},
                  "min_dlogv_dlogh": min_n, "x_increment_exponent_3/2": x32,
                  "effective_exponent_[1.5,5]": n_eff},
        error=worst, tolerance=2e-3, note=note, evidence=evidence)


# ---------------------------------------------------------------------------- Pouliquen

PHI0, PHI1 = math.tan(math.radians(21.0)), math.tan(math.radians(33.0))  # glass beads
BETA_POULIQUEN = 0.136
_X = np.linspace(1.5, 5.0, 15)  # h / h_s
_COLLAPSE = 1.2  # curves within 20% of each other at every h/h_s would count as a collapse


def sin_varphi(delta_: float, phi0_: float = PHI0, phi1_: float = PHI1) -> float:
    """sin of the inclination for tan(varphi) = phi = phi0 + delta (phi1 - phi0)."""
    tan_v = phi0_ + delta_ * (phi1_ - phi0_)
    return tan_v / math.sqrt(1 + tan_v**2)


def _pouliquen_curves(prefactor) -> dict:
    curves = {}
    for d in _DELTAS:
        hs = fs.flowing_branch(d).h_s
        hh = _X * hs
        curves[d] = prefactor(d) * fs.mean_velocity(hh, d) / np.sqrt(hh)  # vbar/sqrt(g h), g=1
    Y = np.array(list(curves.values()))
    spread = Y.max(axis=0) / Y.min(axis=0)
    slopes = {d: float(np.polyfit(np.log(_X), np.log(y), 1)[0]) for d, y in curves.items()}
    beta_fit = {d: float(np.dot(y, _X) / np.dot(_X, _X)) for d, y in curves.items()}
    lin_dev = {d: float(np.max(np.abs(y / (beta_fit[d] * _X) - 1))) for d, y in curves.items()}
    return {"spread_max_over_min": spread.tolist(), "spread_min": float(spread.min()),
            "spread_max": float(spread.max()), "loglog_slope": slopes,
            "beta_fit_through_origin": beta_fit, "max_dev_from_linear": lin_dev,
            "curves": {d: y.tolist() for d, y in curves.items()}}


def _pouliquen_crosscheck() -> dict:
    """mean_velocity against independent shooting at two points per delta (h/h_s = 1.5, 5)."""
    out = {}
    for d in (0.6, 1.8):
        br = fs.flowing_branch(d)
        for x in (1.5, 5.0):
            s = _shoot(float(br.rho0(x * br.h_s)), d)
            out[f"delta={d}, x={x}"] = abs(fs.mean_velocity(s.h, d) / (s.J / s.h) - 1)
    return out


@claim(
    "pouliquen-collapse", "Text after Eq. (10)",
    "Renormalization vbar/sqrt(g h), h/h_s as in Pouliquen (vbar/sqrt(g h) = beta h/h_s) does "
    "not collapse our results onto a single curve.",
    "numeric",
)
def check_pouliquen_collapse() -> Outcome:
    var = _pouliquen_curves(sin_varphi)
    const = _pouliquen_curves(lambda d: 1.0)
    cross = _pouliquen_crosscheck()
    # mean_velocity: interpolation error ~1e-9 (FlowingBranch.interpolation_error) plus the
    # shooting error ~1e-12; 1e-7 leaves margin for the rho_0 -> h round trip
    cross_ok = max(cross.values()) <= 1e-7
    sins = {d: sin_varphi(d) for d in _DELTAS}
    evidence = {"sin(varphi) tan = phi0 + delta (phi1 - phi0), phi0 = tan 21, phi1 = tan 33": var,
                "sin(varphi) = const": const, "sin_varphi": sins,
                "h_over_hs": _X.tolist(), "mean_velocity_vs_shooting_rel": cross,
                "h_s": {d: fs.flowing_branch(d).h_s for d in _DELTAS}}
    no_collapse = var["spread_min"] > _COLLAPSE and const["spread_min"] > _COLLAPSE
    tighter = "varying" if var["spread_max"] < const["spread_max"] else "constant"
    note = (
        f"vbar = (g sin varphi/eta) F(h, delta) with g = eta = 1 and h in units of the OP length "
        f"sqrt(D/a). At fixed h/h_s in [1.5, 5] the curves vbar/sqrt(h) for delta = "
        f"{', '.join(map(str, _DELTAS))} differ by a factor {var['spread_min']:.2f}-"
        f"{var['spread_max']:.2f} (max/min) with sin(varphi) from tan(varphi) = phi0 + delta "
        f"(phi1 - phi0), phi0 = tan 21 deg, phi1 = tan 33 deg (sin varphi = "
        f"{min(sins.values()):.3f}-{max(sins.values()):.3f}), and {const['spread_min']:.2f}-"
        f"{const['spread_max']:.2f} with sin(varphi) held constant; the {tighter} sin(varphi) "
        "gives the tighter collapse (sin varphi grows with delta while F(x h_s)/sqrt(h) falls "
        "with h_s, so the angle partly compensates: the constant case is NOT an upper bound on "
        "collapse). A collapse would need a spread below "
        f"{_COLLAPSE} (curves within 20%). The shape also differs from Pouliquen's straight "
        f"line beta h/h_s (beta = {BETA_POULIQUEN}, log-log slope 1): the model's log-log slopes "
        "over [1.5, 5] are "
        + ", ".join(f"{v:.2f}" for v in var["loglog_slope"].values())
        + " (vbar/sqrt(h) grows like (h/h_s)^{~2}); beta itself cannot be compared, since eta "
        "(and the unit of h) is free in the model. mean_velocity was cross-checked against "
        f"independent shooting (max relative difference {max(cross.values()):.1e})."
    )
    if not cross_ok:
        return Outcome("open", note="mean_velocity disagrees with shooting; " + note,
                       evidence=evidence)
    return Outcome(
        "confirmed" if no_collapse else "refuted",
        expected=f"no collapse: spread of vbar/sqrt(gh) at fixed h/h_s > {_COLLAPSE}",
        measured={"spread_varying_sin": [var["spread_min"], var["spread_max"]],
                  "spread_constant_sin": [const["spread_min"], const["spread_max"]],
                  "loglog_slope": var["loglog_slope"]},
        error=min(var["spread_min"], const["spread_min"]), tolerance=_COLLAPSE,
        note=note, evidence=evidence)


# ---------------------------------------------------------------------------- deep chute


def _first_order_layer(d: float) -> float:
    """max |rho_bl - rho| with rho from solve_ivp of rho_s = -rho sqrt(q(rho)), rho(0) = 1."""
    q_fn = sp.lambdify((rho, fs.delta_pos), fs.deep_chute_derivation().q, "math")
    s_end = 30.0 / math.sqrt(d)
    sol = solve_ivp(lambda s_, r: [-r[0] * math.sqrt(q_fn(r[0], d))], (0, s_end), [1.0],
                    method="DOP853", rtol=1e-13, atol=1e-18, dense_output=True)
    ss = np.linspace(0, s_end, 301)
    return float(np.max(np.abs(sol.sol(ss)[0] - fs.deep_chute_profile(ss - s_end, s_end, d))))


def _profile_case(d: float, hv: float) -> dict:
    r0 = float(fs.flowing_branch(d).rho0(hv))
    prof = stationary.profile(r0, d)
    zz = np.unique(np.concatenate([flow.chebyshev_grid(prof.h, 257),
                                   np.linspace(-prof.h, 0, 401)]))
    spec = prof.rho_at(zz)
    e_bl = float(np.max(np.abs(spec - fs.deep_chute_profile(zz, prof.h, d))))
    e_img = float(np.max(np.abs(spec - fs.deep_chute_profile(zz, prof.h, d, image=True))))
    return {"delta": d, "h": prof.h, "rho0": r0, "max_err_layer": e_bl,
            "err_over_rho0": e_bl / r0, "max_err_with_image": e_img,
            "image_err_over_rho0^2": e_img / r0**2}


_ROUND = 1e-14  # round-off floor of the spectral profile near the bed (rho = O(1))


@claim(
    "deep-chute", "Text after Eq. (10) (deep chute)",
    "For a deep chute (h >> 1) the stationary solution of Eq. (4) can be found analytically "
    "(cf. Aranson, Kalatsky, Vinokur). In this case the slope of the free surface may differ "
    "from that of the plane and is set by the sand poured upstream; the closure is J = const.",
    "symbolic",
)
def check_deep_chute() -> Outcome:
    ds = fs.deep_chute_derivation()
    at_bed = sp.simplify(ds.rho_bl.subs(fs.s, 0) - 1)
    at_inf = sp.limit(ds.rho_bl.subs(fs.delta_pos, sp.Rational(6, 5)), fs.s, sp.oo)
    # delta = 1/2: the layer detaches into the standing front of Eq. (4) (V = 0); compare with
    # theory.front (rho = 1 below, 0 above) and the reversed orientation exp(-(z + h)/sqrt 2)
    zf = 3.0
    ss = np.linspace(-10, 16, 53)
    het = sp.lambdify(fs.s, ds.heteroclinic.subs(fs.s_f, zf), "numpy")(ss)
    het_vs_front = float(np.max(np.abs(het - front_profile(ss, 0.0, 0.5, zf))))
    symbolic_ok = (ds.residual == 0 and ds.first_integral_residual == 0 and at_bed == 0
                   and at_inf == 0 and ds.heteroclinic_residual == 0 and het_vs_front < 1e-15)
    ode_err = {d: _first_order_layer(d) for d in (0.8, 1.2)}
    cases = [_profile_case(d, hv) for d in (0.8, 1.2) for hv in (10.0, 20.0, 40.0)]
    # the layer misses the mirror image rho_bl(h - z), which is rho_0/2 at z = 0: error
    # rho_0/2 (1 + O(rho_0)); with the image, the nonlinear interaction O(rho_0^2) remains
    prof_ok = all(c["max_err_layer"] <= 0.51 * c["rho0"] + _ROUND
                  and c["max_err_layer"] >= 0.49 * c["rho0"] - _ROUND
                  and c["max_err_with_image"] <= 3 * c["rho0"] ** 2 + _ROUND for c in cases)
    ok = symbolic_ok and prof_ok and max(ode_err.values()) <= 1e-11
    evidence = {"Q(u)": str(ds.Q), "linear_ode": str(ds.linear_ode), "p": str(ds.p),
                "A": str(ds.A), "B": str(ds.B), "rho_bl": str(ds.rho_bl), "M0": str(ds.M0),
                "residual": str(ds.residual), "rho_bl(0)-1": str(at_bed),
                "heteroclinic(delta=1/2)": str(ds.heteroclinic),
                "heteroclinic_vs_theory.front": het_vs_front,
                "first_order_ode_max_err": ode_err, "profiles": cases}
    note = (
        "Analytic: with rho_0 -> 0 the first integral is rho_z^2 = G(rho) - G(0) = rho^2 q(rho); "
        "u = 1/rho obeys u_s^2 = Q(u) (quadratic) hence the LINEAR u_ss = delta u - (delta+1)/3, "
        "so rho_bl(s) = 1/(p + A e^{sqrt(delta) s} + B e^{-sqrt(delta) s}), s = z + h, "
        "p = (delta+1)/(3 delta), A,B = 1/3 - 1/(6 delta) +- sqrt((2 delta - 1)/(6 delta))/2 "
        "(exact solution of Eq. 4 for every delta > 1/2, residual 0; matches an independent "
        "solve_ivp of rho_s = -rho sqrt(q) to "
        f"{max(ode_err.values()):.0e}). Against the spectral profiles at h = 10, 20, 40 "
        "(delta = 0.8, 1.2) the max error is rho_0/2 (ratios "
        + ", ".join(f"{c['err_over_rho0']:.3f}" for c in cases if c["rho0"] > 1e-12)
        + "; at h = 40 rho_0 < 1e-14 and the error is round-off), i.e. ~ (1/A) e^{-sqrt(delta) h}: "
        "the layer misses its mirror image in the free surface; adding it leaves "
        "~(1.2-1.9) rho_0^2. At delta = 1/2, A = B = 0: the layer detaches from the bed and "
        "the deep solution is the standing front rho = 1/(1 + e^{(z - z_f)/sqrt 2}) (rho = 1 "
        "toward the bed, = theory.front at V = 0); the form 1/(1 + e^{-(z+h)/sqrt 2}) has the "
        "opposite orientation (solid at the free surface). The rest of the paragraph (surface "
        "slope set by the upstream supply, closure J = const) is a modelling remark that Eq. "
        "(4) alone cannot check."
    )
    if not ok:
        return Outcome("open", note="a check of the deep-chute solution failed; " + note,
                       evidence=evidence)
    worst = max(abs(c["err_over_rho0"] - 0.5) for c in cases if c["rho0"] > 1e-12)
    return Outcome("confirmed", expected="closed-form deep-chute solution of Eq. (4)",
                   measured=str(ds.rho_bl), error=worst, tolerance=0.01, note=note,
                   evidence=evidence)
