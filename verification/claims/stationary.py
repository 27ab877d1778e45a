"""Claims on stationary chute flows: the h_s integral (Eq. 8), uniqueness, the two asymptotic
limits of h_s, the empirical law of Daerr & Douady, and the stability diagram (Fig. 2).

Each check sets the theory (quadrature of Eq. 8, sympy asymptotics) against independent
numerics: direct shooting of rho'' + f(rho) = 0 (DOP853 and mpmath Taylor series) and
Sturm-Liouville shooting for the stability of each state (:mod:`numerics.shooting`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import mpmath as mp
import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

from numerics import shooting
from theory import asymptotics, stationary
from theory.chute_stability import neutral_curve
from theory.model import first_integral_G, reaction
from theory.symbols import delta, rho, rho0, z

from ..registry import Outcome, claim

# --------------------------------------------------------------------------- hs-integral


def _paper_integrand_radicand() -> sp.Expr:
    """The radicand of Eq. (8) as printed, with c(rho_0) as printed: the claim under test."""
    c = rho0**4 / 2 - 2 * (delta + 1) * rho0**3 / 3 + delta * rho0**2
    return rho**4 / 2 - 2 * (delta + 1) * rho**3 / 3 + delta * rho**2 - c


def _first_integral_residual() -> sp.Expr:
    """d/dz [rho_z^2 - (G(rho) - G(rho_0))] divided by 2 rho_z, minus (rho_zz + f): must be 0."""
    r = sp.Function("rho")(z)
    G = first_integral_G(rho)
    E = sp.diff(r, z) ** 2 - (G.subs(rho, r) - first_integral_G(rho0))
    return sp.simplify(sp.diff(E, z) / (2 * sp.diff(r, z))
                       - (sp.diff(r, z, 2) + reaction(r)))


@claim("hs-integral", "Eq. (8)",
       "h_s is the minimum over rho_0 (the surface value) of int_{rho_0}^1 d rho / "
       "sqrt(rho^4/2 - 2(delta+1) rho^3/3 + delta rho^2 - c(rho_0)), with c(rho_0) the same "
       "polynomial at rho_0.", "numeric")
def check_hs_integral() -> Outcome:
    derived = sp.expand(first_integral_G(rho) - first_integral_G(rho0))
    sym_ok = sp.simplify(derived - _paper_integrand_radicand()) == 0
    resid_ok = _first_integral_residual() == 0
    # h(rho_0): quadrature of Eq. (8) against DOP853 shooting (rtol 1e-13 -> ~1e-12 in h)
    rows = []
    for d in (0.6, 0.9, 1.2, 1.8):
        lo, hi = stationary.admissible_rho0(d)
        for frac in (0.2, 0.7):
            r = lo + frac * (hi - lo)
            hq, hsht = stationary.h_of_rho0(r, d), shooting.shoot_depth(r, d).h
            rows.append({"delta": d, "rho0": r, "h_quadrature": hq, "h_shooting": hsht,
                         "rel_err": abs(hq - hsht) / hsht})
    err_h = max(x["rel_err"] for x in rows)
    # h_s: float path and mpmath path against an independent minimisation of the shot depth
    mins = []
    for d in (0.6, 0.9, 1.2, 1.8):
        e = stationary.existence_limit(d)
        em = stationary.existence_limit(d, digits=30)
        lo, hi = stationary.admissible_rho0(d)
        res = minimize_scalar(lambda r, d=d: shooting.shoot_depth(r, d, rtol=1e-13).h,
                              bracket=(e.rho0 * 0.9, e.rho0, min(e.rho0 * 1.1, hi * 0.999)),
                              tol=1e-9)
        mins.append({"delta": d, "h_s_float": e.h_s, "h_s_mpmath": mp.nstr(em.h_s, 30),
                     "rho0": mp.nstr(em.rho0, 30), "h_s_shooting_min": float(res.fun),
                     "float_vs_mp": abs(float((e.h_s - em.h_s) / em.h_s)),
                     "shooting_vs_mp": abs(float((res.fun - em.h_s) / em.h_s))})
    err_float = max(m["float_vs_mp"] for m in mins)
    err_shoot = max(m["shooting_vs_mp"] for m in mins)
    # arbitrary precision: mpmath quadrature against mpmath Taylor-series shooting, 25 digits
    d_mp, r_mp = mp.mpf("1.2"), mp.mpf("0.5")
    h_q = stationary.h_of_rho0(r_mp, d_mp, digits=25)
    h_t = shooting.shoot_depth_mp(r_mp, d_mp, digits=25)
    err_mp = abs(float((h_q - h_t) / h_t))
    tol = {"h_rho0": 1e-10, "h_s_float": 1e-12, "h_s_shooting": 1e-10, "mp_25_digits": 1e-22}
    ok = (sym_ok and resid_ok and err_h < tol["h_rho0"] and err_float < tol["h_s_float"]
          and err_shoot < tol["h_s_shooting"] and err_mp < tol["mp_25_digits"])
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="radicand of Eq. (8) = rho^4/2 - 2(delta+1)rho^3/3 + delta rho^2 - c(rho_0)",
        measured={"derived_radicand": str(sp.factor(derived)), "matches_paper": sym_ok,
                  "first_integral_residual_zero": resid_ok},
        error=max(err_h, err_float, err_shoot),
        tolerance=tol["h_rho0"],
        note=("The first integral rho_z^2 = G(rho) - G(rho_0) of rho'' + f = 0 with "
              "rho_z(0) = 0 reproduces the radicand and c(rho_0) of Eq. (8) exactly. The "
              f"quadrature h(rho_0) agrees with direct DOP853 shooting to {err_h:.1e} "
              f"(8 points); the float h_s agrees with the 30-digit mpmath h_s to {err_float:.1e} "
              f"and with an independent minimisation of the shot depth to {err_shoot:.1e}; at "
              f"25 digits the mpmath quadrature agrees with Taylor-series shooting to "
              f"{err_mp:.1e}. Tolerances: shooting rtol 1e-13 bounds the depth error near "
              "1e-12; the float path's target is 1e-12; minimising the shot depth locates "
              "rho_0 to ~1e-8, so h_s to ~1e-16 relative plus the shooting error."),
        evidence={"h_of_rho0": rows, "h_s": mins,
                  "mp25": {"delta": "1.2", "rho0": "0.5", "quadrature": mp.nstr(h_q, 25),
                           "taylor_shooting": mp.nstr(h_t, 25), "rel_err": err_mp}},
    )


# --------------------------------------------------------------------------- stationary-unique


def _count_table(cases: list[tuple[float, float]]) -> list[dict]:
    rows, grids = [], {}
    for d, hv in cases:
        if d not in grids:
            grids[d] = shooting.refined_grid(d)
        c = shooting.count_stationary(hv, d, *grids[d])
        rows.append({"delta": d, "h": hv, "n_flowing": c.n_flowing,
                     "n_stable": c.n_stable_flowing, "rho0": list(c.rho0), "mu0": list(c.mu0),
                     "static_mu0": c.static_mu0})
    return rows


@claim("stationary-unique", "text after Eq. (7)",
       "In addition to rho = 1, for h > h_s(delta) there exists a unique non-trivial "
       "stationary solution satisfying the boundary conditions.", "numeric")
def check_stationary_unique() -> Outcome:
    cases = []
    for d in (0.8, 1.2, 1.8, 2.5):
        e = stationary.existence_limit(d)
        hc = neutral_curve(d)
        hs = [0.95 * e.h_s, 1.05 * e.h_s]
        hs += [0.5 * (e.h_s + hc), 1.3 * hc] if math.isfinite(hc) else [2 * e.h_s, 4 * e.h_s]
        cases += [(d, x) for x in sorted(set(hs))]
    rows = _count_table(cases)
    above = [r for r in rows if r["h"] > stationary.existence_limit(r["delta"]).h_s]
    below = [r for r in rows if r["h"] < stationary.existence_limit(r["delta"]).h_s]
    non_unique = [r for r in above if r["n_flowing"] != 1]
    stable_unique = all(r["n_stable"] == 1 for r in above)
    none_below = all(r["n_flowing"] == 0 for r in below)
    if not non_unique and none_below:
        verdict = "confirmed"
    else:
        verdict = "refuted"
    ex = non_unique[0] if non_unique else None
    return Outcome(
        verdict,
        expected="exactly 1 non-trivial solution for every h > h_s",
        measured={"counts_above_h_s": {f"{r['delta']},{r['h']:.4g}": r["n_flowing"]
                                       for r in above},
                  "stable_solution_unique_above_h_s": stable_unique,
                  "no_solution_below_h_s": none_below},
        error=float(len(non_unique)),
        tolerance=0.0,
        note=(("Counterexample: delta = {d}, h = {h:.4g} (between h_s and h_c) has {n} "
               "non-trivial solutions, rho_0 = {r}, with principal eigenvalues {m}: the second "
               "is the unstable threshold state between the static layer and the flow (the "
               "middle branch of the fold). ").format(
                   d=ex["delta"], h=ex["h"], n=ex["n_flowing"],
                   r=", ".join(f"{x:.6g}" for x in ex["rho0"]),
                   m=", ".join(f"{x:.3g}" for x in ex["mu0"])) if ex else "")
             + "Counting roots of h(rho_0) = h by shooting (monotone profiles with "
             "0 <= rho <= 1) gives: none below h_s; two for h_s < h < h_c when 1 < delta < 2, "
             "and for every h > h_s when 1/2 < delta <= 1 (h_c is infinite there); one for "
             "h > h_c. What holds as written is uniqueness of the STABLE non-trivial state "
             f"({'true' if stable_unique else 'false'} at every point checked), and plain "
             "uniqueness only for h > h_c (or delta >= 2, where h_s = h_c). Profiles that "
             "overshoot rho = 1 (rho > 1, unphysical) add further branches from h = 3 h_c, "
             "5 h_c, ... for delta > 1; they are excluded here.",
        evidence={"cases": rows},
    )


# --------------------------------------------------------------------------- hs-large-delta


@claim("hs-large-delta", "text after Eq. (8)",
       "For large delta the critical solution has the form rho = 1 + a cos(kz) with a << 1 "
       "and k = (delta-1)^{1/2}, and therefore h_s(delta) -> h_c(delta).", "numeric")
def check_hs_large_delta() -> Outcome:
    h0, h1, h2 = asymptotics.small_amplitude_coefficients(2)
    d_super = asymptotics.supercritical_delta()
    hc_ok = sp.simplify(h0 - sp.pi / (2 * sp.sqrt(delta - 1))) == 0
    # the bifurcating mode at h_c is cos(kz) with k h_c = pi/2: k = sqrt(delta - 1)
    k = sp.pi / (2 * h0)
    mode_ok = sp.simplify(k - sp.sqrt(delta - 1)) == 0
    rows = []
    # near rho_0 = 1 the profile meets rho = 1 at a grazing slope ~ a = 1 - rho_0, so the
    # event time errs by ~atol/a: stop at a = 1e-4, where that is ~1e-12 while the true
    # excess h - h_c = h_1 a + h_2 a^2 is >= 4e-9 relative (delta = 2, h_1 = 0)
    grid = np.concatenate([np.geomspace(1e-5, 0.5, 18), 1 - np.geomspace(1e-4, 0.5, 18)])
    for d in (1.5, 1.9, 2.0, 2.5, 3.0, 5.0, 10.0, 50.0):
        curve = shooting.depth_curve(d, np.sort(grid), rtol=1e-13)
        hc = neutral_curve(d)
        hmin = float(np.nanmin(curve))
        e = stationary.existence_limit(d)
        rows.append({"delta": d, "h_c": hc, "h_s": e.h_s, "supercritical": e.supercritical,
                     "min_shot_depth": hmin, "min_minus_hc_rel": (hmin - hc) / hc,
                     "h_1": float(h1.subs(delta, d)), "gap_rel": (hc - e.h_s) / hc})
    above = [r for r in rows if r["delta"] >= float(d_super)]
    below = [r for r in rows if r["delta"] < float(d_super)]
    # shooting never goes below h_c for delta >= 2 (grid reaches 1 - rho_0 = 1e-6, where
    # h - h_c = h_1 a + O(a^2) > 0); for delta < 2 the minimum is strictly below h_c
    exact_above = all(r["min_minus_hc_rel"] > -1e-10 and math.isclose(r["h_s"], r["h_c"],
                                                                       rel_tol=1e-14)
                      for r in above)
    strict_below = all(r["gap_rel"] > 1e-6 for r in below)
    ok = hc_ok and mode_ok and exact_above and strict_below
    return Outcome(
        "refined" if ok else "refuted",
        expected="h_s -> h_c as delta -> infinity, critical mode 1 + a cos(sqrt(delta-1) z)",
        measured={"h_1(delta)": str(h1), "h_2(delta)": str(sp.simplify(h2)),
                  "h_s = h_c for delta >=": str(d_super),
                  "h_c - h_s near delta=2": f"{asymptotics.hs_near_two_coefficient()} "
                                            "(2-delta)^2"},
        error=max(max(0.0, -r["min_minus_hc_rel"]) for r in above),
        tolerance=1e-10,  # shooting rtol 1e-13: a shot depth below h_c by 1e-10 would be real
        note=("Expanding Eq. (8) in a = 1 - rho_0: h = h_c + h_1 a + h_2 a^2 + ..., with "
              f"h_1 = {h1} and h_2(2) = {sp.simplify(h2.subs(delta, 2))} > 0. For delta >= "
              f"{d_super} h_1 >= 0, so the minimum over rho_0 sits at a -> 0: h_s = h_c "
              "EXACTLY for every delta >= 2, not only asymptotically (the critical solution is "
              "the infinitesimal mode 1 + a cos(kz), k = sqrt(delta - 1) = pi/(2 h_c), with "
              "a -> 0 from below, i.e. rho <= 1). Shooting confirms no profile is shallower "
              "than h_c for delta in {2, 2.5, 3, 5, 10, 50}. For delta < 2 the bifurcation is "
              "subcritical and h_c - h_s = (16/(27 pi))(2 - delta)^2 + ... > 0. So the "
              "statement holds, and sharper: the bistable band closes at delta = 2."),
        evidence={"rows": rows},
    )


# --------------------------------------------------------------------------- hs-near-half


@lru_cache(maxsize=4)
def _near_half_table(ks=(2, 3, 4, 5, 6, 7, 8)) -> list[dict]:
    const = float(asymptotics.hs_near_half_constant())
    nxt = asymptotics.near_half_derivation()
    rows = []
    for k in ks:
        with mp.workdps(40):  # delta = 1/2 + 10^-k exactly enough: eps keeps 30+ digits
            eps = mp.mpf(10) ** (-k)
            d = mp.mpf(1) / 2 + eps
        hs = stationary.existence_limit(d, digits=20).h_s
        one = -mp.sqrt(2) * mp.log(eps) + const
        two = one + float(nxt["next"].subs(nxt["eps"], float(eps)))
        rows.append({"eps": float(eps), "h_s": mp.nstr(hs, 20),
                     "h_s_minus_1term": float(hs - one), "h_s_minus_2term": float(hs - two),
                     "ratio_to_next_term": float((hs - one) /
                                                 (two - one))})
    return rows


@claim("hs-near-half", "text after Eq. (8)",
       "For delta -> 1/2 the critical trajectory comes close to the saddles rho = 0 and "
       "rho = 1 and h_s = -sqrt(2) log(delta - 1/2) + const.", "numeric")
def check_hs_near_half() -> Outcome:
    D = asymptotics.near_half_derivation()
    const = D["constant"]
    rows = _near_half_table()
    # slope d h_s / d log(eps) between the two smallest eps, the derived sqrt term removed:
    # -> -sqrt(2) up to O(eps log eps)
    a, b = rows[-2], rows[-1]
    def reduced(r):  # noqa: E306
        return float(mp.mpf(r["h_s"])) - float(D["next"].subs(D["eps"], r["eps"]))
    slope = (reduced(b) - reduced(a)) / (math.log(b["eps"]) - math.log(a["eps"]))
    # constant measured at the smallest eps with the derived next term removed; the remainder
    # is O(eps log eps) ~ 1e-8 * 18 there
    eps_min = rows[-1]["eps"]
    c_meas = float(mp.mpf(rows[-1]["h_s"]) + mp.sqrt(2) * mp.log(eps_min)) - float(
        D["next"].subs(D["eps"], eps_min))
    err = abs(c_meas - float(const))
    tol = 50 * eps_min * abs(math.log(eps_min))
    ok = abs(slope + math.sqrt(2)) < tol and err < tol and abs(
        rows[-1]["ratio_to_next_term"] - 1) < 1e-3
    return Outcome(
        "confirmed" if ok else "refuted",
        expected=f"slope -sqrt(2); const = {const} (derived) = {float(const):.12f}",
        measured={"slope": slope, "const_at_eps_1e-8": c_meas,
                  "next_term": str(D["next"])},
        error=err,
        tolerance=tol,
        note=("Matched asymptotics (theory.asymptotics.near_half_derivation): with "
              "c = G(rho_0) and s = G(1) - c the two saddle passages give h = sqrt(2) log 2 - "
              "(log c + log s)/sqrt(2) - 4 sqrt(s) + O(eps log eps); minimising at fixed "
              "c + s = G(1) = eps/3 gives c = s = eps/6 and h_s = -sqrt(2) log eps + "
              f"{const} {D['next']} + O(eps log eps), eps = delta - 1/2. The exact 20-digit h_s "
              f"down to eps = 1e-8, less the sqrt term, has slope {slope:.9f} in log eps "
              f"(-sqrt 2 = {-math.sqrt(2):.9f}) and approaches the one-term "
              "asymptote only like sqrt(eps) (1.7% of the constant at eps = 1e-2): the ratio of "
              "the residual to the derived sqrt term tends to 1. The paper's statement is "
              "confirmed; the constant and the next term are new."),
        evidence={"table": rows},
    )


# --------------------------------------------------------------------------- hs-empirical-law


@claim("hs-empirical-law", "text after Eq. (8)",
       "The expression h_s = -sqrt(2) log(delta - 1/2) + const agrees with the empirical "
       "formula phi - phi_0 ~ exp(-h_s/h_0) of Daerr & Douady.", "numeric")
def check_hs_empirical_law() -> Outcome:
    rows = _near_half_table()[-3:]  # eps = 1e-6 .. 1e-8: the sqrt(eps) bias of h_0 is ~1e-4
    hs = np.array([float(mp.mpf(r["h_s"])) for r in rows])
    eps = np.array([r["eps"] for r in rows])
    # phi - phi_0 = (phi_1 - phi_0) delta; the asymptote says delta - 1/2 decays, not delta
    slope_half, icpt = np.polyfit(hs, np.log(eps), 1)
    slope_phi0 = np.polyfit(hs, np.log(0.5 + eps), 1)[0]
    h0 = -1 / slope_half
    pref = math.exp(icpt)
    const = float(asymptotics.hs_near_half_constant())
    ok_half = abs(h0 - math.sqrt(2)) < 1e-3
    ok_phi0 = abs(slope_phi0) > 0.1  # would the formula hold with phi_0 as printed?
    verdict = "confirmed" if (ok_half and ok_phi0) else ("refined" if ok_half else "refuted")
    return Outcome(
        verdict,
        expected="phi - phi_0 ~ exp(-h_s/h_0)",
        measured={"h_0 from log(delta - 1/2) vs h_s": h0,
                  "prefactor of (delta - 1/2)": pref, "12 = exp(const/sqrt 2)":
                  math.exp(const / math.sqrt(2)),
                  "d log(delta)/d h_s (phi - phi_0 as printed)": slope_phi0},
        error=abs(h0 - math.sqrt(2)),
        tolerance=1e-3,  # local h_0 carries the sqrt(eps) correction: ~1e-4 at eps ~ 1e-7
        note=("Inverting the asymptote: delta - 1/2 = 12 exp(-h_s/sqrt 2)(1 + O(sqrt eps)), "
              "i.e. phi - phi_{1/2} = 12 (phi_1 - phi_0) exp(-h_s/h_0) with h_0 = sqrt(2) "
              "(in units of the order-parameter length sqrt(D/a)) and phi_{1/2} = "
              "(phi_0 + phi_1)/2, the ratio at which delta = 1/2. A fit of log(delta - 1/2) "
              f"against the exact h_s (eps = 1e-6..1e-8) gives h_0 = {h0:.6f}. With phi_0 as "
              "printed the formula fails: phi - phi_0 = (phi_1 - phi_0) delta tends to "
              f"(phi_1 - phi_0)/2, not 0 (d log delta / d h_s = {slope_phi0:.1e}). The "
              "exponential law holds with phi_0 replaced by the asymptotic angle of thick "
              "layers, phi_{1/2}; that is the angle Daerr & Douady's formula refers to."),
        evidence={"table": rows},
    )


# --------------------------------------------------------------------------- stability-diagram


def _predicted_region(d: float, hv: float) -> str:
    hc = neutral_curve(d)
    if d <= 0.5 or hv < stationary.existence_limit(d).h_s:
        return "static only"
    return "flow only" if hv > hc else "bistable"


def _observed_region(c: shooting.StationaryCount) -> str:
    static_stable = c.static_mu0 < 0
    flow_stable = c.n_stable_flowing > 0
    if static_stable and not flow_stable:
        return "static only"
    if static_stable and flow_stable:
        return "bistable"
    return "flow only" if flow_stable else "no stable state"


@claim("stability-diagram", "Fig. 2 and the paragraph before it",
       "h_c(delta) and h_s(delta) divide the (delta, h) plane into three regions: h < h_s "
       "only rho = 1; h_s < h < h_c bistable (static and flow coexist); h > h_c static "
       "unstable, only the flow is stable.", "numeric")
def check_stability_diagram() -> Outcome:
    rows = []
    for d in (0.45, 0.7, 0.9, 1.2, 1.6, 2.5):
        hs = stationary.existence_limit(d).h_s if d > 0.5 else 10.0
        hc = neutral_curve(d)
        hs_pts = [0.8 * hs, 1.1 * hs]
        hs_pts += [1.25 * hc] if math.isfinite(hc) else [2.5 * hs]
        if math.isfinite(hc) and hc > 1.1 * hs:
            hs_pts.insert(2, 0.5 * (hs + hc))
        curve_grid, curve = shooting.refined_grid(d)
        for hv in hs_pts:
            c = shooting.count_stationary(hv, d, curve_grid, curve)
            rows.append({"delta": d, "h": hv, "predicted": _predicted_region(d, hv),
                         "observed": _observed_region(c), "static_mu0": c.static_mu0,
                         "flow_mu0": list(c.mu0)})
    mism = [r for r in rows if r["predicted"] != r["observed"]]
    per_delta = {}
    for r in rows:
        per_delta.setdefault(r["delta"], set()).add(r["observed"])
    three = sorted(d for d, s in per_delta.items() if len(s) == 3)
    verdict = "refuted" if mism else ("confirmed" if len(three) == len(per_delta) else "refined")
    return Outcome(
        verdict,
        expected="three regions separated by h_s (solid) and h_c (dashed)",
        measured={"mismatches": len(mism), "points": len(rows),
                  "delta with all three regions": three,
                  "regions seen per delta": {str(k): sorted(v) for k, v in per_delta.items()}},
        error=float(len(mism)),
        tolerance=0.0,
        note=("At each (delta, h) the stationary states are found by shooting and their "
              "stability by the principal eigenvalue of the linearisation (static state: "
              "mu_0 = lambda(h)). Every point falls in the region h_s and h_c predict "
              f"({len(rows) - len(mism)}/{len(rows)}). The three-region picture holds only "
              "for 1 < delta < 2: for 1/2 < delta <= 1 rho = 1 is stable at "
              "every depth (h_c infinite), so there are two regions (static, bistable); for "
              "delta >= 2 h_s = h_c and the bistable band is empty (static, flow); for "
              "delta <= 1/2 no flowing state exists. The time-stepping check of the regions "
              "is issue #3's."),
        evidence={"points": rows},
    )
