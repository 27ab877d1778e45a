"""Claims on stationary chute flows (Eq. 4 on a layer): Eq. 8, uniqueness, limits, Fig. 2.

The claims: ``hs-integral`` (the h_s integral, Eq. 8), ``stationary-unique`` (one flowing
state above h_s), ``hs-large-delta`` (h_s -> h_c, Eq. 7), ``hs-near-half`` (the log law as
delta -> 1/2), ``hs-empirical-law`` (the law of Daerr & Douady) and ``stability-diagram``
(the three regions of Fig. 2). Each check sets the theory (quadrature of Eq. 8, sympy
asymptotics) against independent numerics: direct shooting of rho'' + f(rho) = 0 (DOP853 and
mpmath Taylor series) and Sturm-Liouville shooting for the stability of each state
(:mod:`numerics.rho.shooting`).

Every check is ``judge_<name>(measure_<name>())``: ``measure_*`` computes, ``judge_*`` only
decides, from the measurement and the criteria constants (``TOL_H_RHO0``, ``TOL_HS_FLOAT``,
``TOL_HS_SHOOTING``, ``TOL_MP``, ``UNIQUE_BAND_TOL``, ``LIMIT_TOL``, ``SHOOT_GAP_TOL``,
``A_SMALL``, ``SLOPE_TOL``, ``CONST_FACTOR``, ``RATIO_TOL``, ``SADDLE_TOL``,
``LINEARITY_TOL``, ``BOUNDARY_OFFSET`` and the sampled values beside them), so that stand-in
measurements drive each judgement to every verdict it allows. The runs, the criteria and
their history are described in the docs page ``docs/howto/criteria/stationary.md``.

Classes: :class:`IntegralMeasurement`, :class:`UniqueRow`, :class:`UniqueMeasurement`,
:class:`LargeDeltaRow`, :class:`LargeDeltaMeasurement`, :class:`NearHalfRow`,
:class:`NearHalfMeasurement`, :class:`EmpiricalLawMeasurement`, :class:`DiagramRow`,
:class:`DiagramMeasurement`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mpmath as mp
import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

from numerics.rho import shooting
from theory import asymptotics, stationary
from theory.chute_stability import neutral_curve
from theory.model import first_integral_G, reaction
from theory.symbols import delta, rho, rho0, z

from ..registry import Outcome, claim, falsifiers

__all__ = [
    "INTEGRAL_DELTAS", "INTEGRAL_FRACS", "TOL_H_RHO0", "TOL_HS_FLOAT", "TOL_HS_SHOOTING",
    "MP_DIGITS", "TOL_MP", "UNIQUE_DELTAS", "UNIQUE_HS_FACTORS", "UNIQUE_BAND_MID",
    "UNIQUE_HC_FACTOR", "UNIQUE_NO_HC_FACTORS", "UNIQUE_BAND_TOL", "LARGE_DELTAS",
    "CONTEXT_DELTAS", "LIMIT_TOL", "SHOOT_GAP_TOL", "A_SMALL", "SHOOT_A_MIN", "SHOOT_R0_MIN",
    "SHOOT_POINTS", "NEAR_HALF_KS", "NEAR_HALF_DIGITS", "SLOPE_TOL", "CONST_FACTOR",
    "RATIO_TOL", "SADDLE_TOL", "LAW_WINDOW", "LAW_OFFSETS", "LINEARITY_TOL", "DIAGRAM_DELTAS",
    "BOUNDARY_OFFSET", "DEPTHS_NO_FLOW", "FOLD_POINTS", "HISTORY",
    "IntegralMeasurement", "measure_hs_integral", "judge_hs_integral", "check_hs_integral",
    "UniqueRow", "UniqueMeasurement", "measure_stationary_unique", "judge_stationary_unique",
    "check_stationary_unique", "LargeDeltaRow", "LargeDeltaMeasurement",
    "measure_hs_large_delta", "judge_hs_large_delta", "check_hs_large_delta", "NearHalfRow",
    "NearHalfMeasurement", "measure_hs_near_half", "judge_hs_near_half", "check_hs_near_half",
    "EmpiricalLawMeasurement", "measure_hs_empirical_law", "judge_hs_empirical_law",
    "check_hs_empirical_law", "diagram_points", "DiagramRow", "DiagramMeasurement",
    "measure_stability_diagram", "judge_stability_diagram", "check_stability_diagram",
]

# ------------------------------------------------------------------------------- criteria

#: hs-integral -- deltas on both sides of delta = 1 (rho = 1 a saddle below, a centre above)
INTEGRAL_DELTAS = (0.6, 0.9, 1.2, 1.8)
#: positions of rho_0 in the admissible range where h(rho_0) is compared with shooting
INTEGRAL_FRACS = (0.2, 0.7)
#: DOP853 shooting at rtol 1e-13 gives the depth to ~1e-12 -- 1e-10 leaves a margin of 100
TOL_H_RHO0 = 1e-10
#: the float path's accuracy target against the 30-digit mpmath h_s
TOL_HS_FLOAT = 1e-12
#: minimising the shot depth locates rho_0 to ~1e-9 (xtol), i.e. h_s to ~1e-18 relative at
#: a quadratic minimum, plus the ~1e-12 shooting error: 1e-10
TOL_HS_SHOOTING = 1e-10
#: mpmath quadrature against Taylor-series shooting, both at MP_DIGITS digits -- 3 digits spare
MP_DIGITS = 25
TOL_MP = 1e-22

#: stationary-unique -- deltas with h_c infinite (0.8), a bistable band (1.2, 1.8), none (2.5)
UNIQUE_DELTAS = (0.8, 1.2, 1.8, 2.5)
#: depths -- 5 % around h_s, the middle of the band (if any), 1.3 h_c (2, 4 h_s if h_c = inf)
UNIQUE_HS_FACTORS = (0.95, 1.05)
UNIQUE_BAND_MID = 0.5
UNIQUE_HC_FACTOR = 1.3
UNIQUE_NO_HC_FACTORS = (2.0, 4.0)
UNIQUE_BAND_TOL = 1e-6  # h_c > (1 + this) h_s: a band (h_s = h_c to round-off for delta >= 2)

#: hs-large-delta -- "large delta" from above the supercritical threshold to 50
LARGE_DELTAS = (2.5, 3.0, 5.0, 10.0, 50.0)
#: context -- how the gap h_c - h_s closes as delta -> 2 from below
CONTEXT_DELTAS = (1.5, 1.9, 1.99, 2.0)
#: ``|h_c - h_s|``/h_c at the largest delta -- the float h_s (~1e-15) and Eq. 7 (round-off)
LIMIT_TOL = 1e-13
#: a shot depth below h_s by more than this is real (shooting rtol 1e-13, grazing bed event)
SHOOT_GAP_TOL = 1e-10
#: "a << 1" -- the critical amplitude a = 1 - rho_0 at the minimum, at every large delta
A_SMALL = 1e-2
#: the shooting scan -- 1 - rho_0 down to 1e-4 (the bed is met at a grazing slope ~a, so the
#: event time errs by ~atol/a: 1e-12 there) and rho_0 down to 1e-5
SHOOT_A_MIN, SHOOT_R0_MIN, SHOOT_POINTS = 1e-4, 1e-5, 18

#: hs-near-half -- eps = delta - 1/2 = 10^-k, exact h_s at NEAR_HALF_DIGITS digits
NEAR_HALF_KS = (2, 3, 4, 5, 6, 7, 8)
NEAR_HALF_DIGITS = 20
#: raw slope d h_s / d log eps between the two smallest eps against -sqrt(2) -- an O(sqrt eps)
#: correction C sqrt(eps) biases it by C * 9.4e-5 there; 1e-3 allows ``|C|`` up to 10
SLOPE_TOL = 1e-3
#: the derived two-term asymptote leaves O(eps log eps) -- ``|h_s - asymptote|`` <= 50 eps
#: ``|log eps|``
CONST_FACTOR = 50.0
#: the residual's ratio to the derived sqrt term must approach 1 (it is 1 + O(sqrt eps log))
RATIO_TOL = 1e-3
#: "close to the saddles" -- surface value rho_0 and bed slope rho_z(-h) at the smallest eps
SADDLE_TOL = 1e-3

#: hs-empirical-law -- the window eps = 1e-6..1e-8 (h_s = 23..30), the asymptotic regime
LAW_WINDOW = 3
#: candidate offsets delta_* -- phi - phi_0 as printed (0) and phi - phi_{1/2} (1/2)
LAW_OFFSETS = (0.0, 0.5)
#: relative spread of the local slopes d log(delta - delta_*)/d h_s over the window -- the
#: O(sqrt eps) correction gives ~6e-4 for delta_* = 1/2; an exponential law gives 0
LINEARITY_TOL = 1e-2

#: stability-diagram -- delta <= 1/2, 1/2 < delta <= 1, 1 < delta < 2, delta >= 2
DIAGRAM_DELTAS = (0.45, 0.7, 0.9, 1.2, 1.6, 2.5)
#: points within 2 % on both sides of h_s and of h_c
BOUNDARY_OFFSET = 0.02
#: depths for delta <= 1/2 (no flowing state at any depth)
DEPTHS_NO_FLOW = (8.0, 11.0, 25.0)
#: uniform shooting points added across the minimum of the shot depth curve, so that the
#: two roots of h(rho_0) = h just above h_s (~0.1 apart in rho_0 at 2 %) are both bracketed
FOLD_POINTS = 41

_FS = "tests/test_falsify_stationary.py::"

#: criteria changed after results were seen (old value, new value, why, verdict under the old one)
HISTORY = {
    "hs-large-delta": "Criterion history (issue 9): the old check required only that no shot "
    "depth lie below h_c by 1e-10 while h_s = h_c held by construction for delta >= 2 (no "
    "minimisation), so it could only say refined (its verdict) or refuted; now h_s is a global "
    "minimum and the limit is judged by LIMIT_TOL.",
    "hs-near-half": "Criterion history (issue 9): the slope was measured with the derived "
    "sqrt(eps) term removed, against 50 eps |log eps| = 9.2e-6 (verdict: confirmed); it is now "
    "the raw slope against SLOPE_TOL = 1e-3, so that the claim does not depend on our next "
    "term, which is checked apart (a failure there leaves the claim unjudged).",
    "hs-empirical-law": "Criterion history (issue 9): the old test |d log delta / d h_s| > 0.1 "
    "for phi_0 tends to 0 as delta -> 1/2 whatever the law (verdict: refined); it is replaced "
    "by the linearity of log(delta - delta_*) in h_s, spread <= LINEARITY_TOL.",
}


def _binding(pairs: dict[str, tuple[float, float]]) -> tuple[str, float, float]:
    """The (name, error, tolerance) pair farthest beyond (or nearest to) its tolerance."""
    name = max(pairs, key=lambda k: pairs[k][0] / pairs[k][1])
    return name, *pairs[name]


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


@dataclass(frozen=True)
class IntegralMeasurement:
    """What the ``hs-integral`` check measured; the judgement compares it with the tolerances.

    Attributes:
        derived_radicand: G(rho) - G(rho_0) from the model (factored).
        radicand_difference: it minus the printed radicand, simplified (``"0"`` where they
            agree).
        first_integral_residual: what the first integral leaves of rho'' + f = 0 (simplified);
            the judge compares it and ``radicand_difference`` with 0.
        rows: h(rho_0) by quadrature and by shooting.
        mins: h_s (float, 30-digit mpmath) and the minimum of the shot depth, per delta.
        mp: mpmath quadrature and Taylor shooting at ``MP_DIGITS`` digits.
    """

    derived_radicand: str
    radicand_difference: str
    first_integral_residual: str
    rows: tuple[dict, ...]
    mins: tuple[dict, ...]
    mp: dict

    def errors(self) -> dict[str, tuple[float, float]]:
        """The four numerical comparisons with their tolerances.

        Returns:
            A dict, comparison -> (error, tolerance).
        """
        return {"h(rho_0): quadrature vs shooting":
                (max(r["rel_err"] for r in self.rows), TOL_H_RHO0),
                "h_s: float vs mpmath": (max(m["float_vs_mp"] for m in self.mins), TOL_HS_FLOAT),
                "h_s: min of shot depth vs mpmath":
                (max(m["shooting_vs_mp"] for m in self.mins), TOL_HS_SHOOTING),
                f"h(rho_0) at {MP_DIGITS} digits: quadrature vs Taylor shooting":
                (self.mp["rel_err"], TOL_MP)}


def measure_hs_integral() -> IntegralMeasurement:
    """Derive the radicand of Eq. 8 and compare its quadrature with shooting.

    Returns:
        The :class:`IntegralMeasurement`.
    """
    derived = sp.expand(first_integral_G(rho) - first_integral_G(rho0))
    difference = sp.simplify(derived - _paper_integrand_radicand())
    residual = _first_integral_residual()
    rows = []
    for d in INTEGRAL_DELTAS:
        lo, hi = stationary.admissible_rho0(d)
        for frac in INTEGRAL_FRACS:
            r = lo + frac * (hi - lo)
            hq, hsht = stationary.h_of_rho0(r, d), shooting.shoot_depth(r, d).h
            rows.append({"delta": d, "rho0": r, "h_quadrature": hq, "h_shooting": hsht,
                         "rel_err": abs(hq - hsht) / hsht})
    mins = []
    for d in INTEGRAL_DELTAS:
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
    d_mp, r_mp = mp.mpf("1.2"), mp.mpf("0.5")
    h_q = stationary.h_of_rho0(r_mp, d_mp, digits=MP_DIGITS)
    h_t = shooting.shoot_depth_mp(r_mp, d_mp, digits=MP_DIGITS)
    with mp.workdps(2 * MP_DIGITS):  # the difference of two MP_DIGITS-digit numbers, unrounded
        rel = abs(float((h_q - h_t) / h_t))
    mpd = {"delta": "1.2", "rho0": "0.5", "quadrature": mp.nstr(h_q, MP_DIGITS),
           "taylor_shooting": mp.nstr(h_t, MP_DIGITS), "rel_err": rel}
    return IntegralMeasurement(str(sp.factor(derived)), str(difference), str(residual),
                               tuple(rows), tuple(mins), mpd)


def judge_hs_integral(m: IntegralMeasurement) -> Outcome:
    """The verdict on ``hs-integral``.

    Refuted if the printed radicand is not the first integral or a comparison fails; open if
    only the float and mpmath evaluations disagree; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    errs = m.errors()
    name, err, tol = _binding(errs)
    failed = [k for k, (e, t) in errs.items() if not e <= t]
    float_vs_mp = "h_s: float vs mpmath"
    matches = sp.simplify(sp.sympify(m.radicand_difference)) == 0
    residual_zero = sp.simplify(sp.sympify(m.first_integral_residual)) == 0
    if not (matches and residual_zero):
        verdict = "refuted"
        head = ("The printed radicand is NOT the first integral of rho'' + f = 0: derived "
                f"G(rho) - G(rho_0) = {m.derived_radicand}"
                + f" (minus the printed one: {m.radicand_difference})"
                + ("" if residual_zero else "; the first integral does not reproduce the "
                   f"ODE: residual {m.first_integral_residual}") + ". ")
    elif failed == [float_vs_mp]:
        verdict = "open"  # two evaluations of the same formula disagree: nothing is judged
        head = ("The float and mpmath evaluations of Eq. (8) disagree beyond "
                f"{TOL_HS_FLOAT:.0e} ({errs[float_vs_mp][0]:.1e}): the measurement does not "
                "resolve h_s, so the claim is not judged. ")
    elif failed:
        verdict = "refuted"
        head = ("Eq. (8) does not give the depth of the stationary profile: "
                + "; ".join(f"{k}: {errs[k][0]:.1e} > {errs[k][1]:.0e}" for k in failed) + ". ")
    else:
        verdict = "confirmed"
        head = ("The first integral rho_z^2 = G(rho) - G(rho_0) of rho'' + f = 0 with "
                "rho_z(0) = 0 reproduces the radicand and c(rho_0) of Eq. (8) exactly. ")
    mp_row = m.mp
    note = (head + f"The quadrature h(rho_0) agrees with direct DOP853 shooting to "
            f"{errs['h(rho_0): quadrature vs shooting'][0]:.1e} ({len(m.rows)} points, "
            f"delta = {', '.join(f'{d:g}' for d in sorted({r['delta'] for r in m.rows}))}); "
            f"the float h_s agrees with the 30-digit mpmath h_s to {errs[float_vs_mp][0]:.1e} "
            "and with an independent minimisation of the shot depth to "
            f"{errs['h_s: min of shot depth vs mpmath'][0]:.1e}; at {MP_DIGITS} digits the "
            "mpmath quadrature agrees with Taylor-series shooting "
            + (f"to {mp_row['rel_err']:.1e}. " if mp_row["rel_err"] else "in every digit. ")
            + f"Binding check: {name} ({err:.1e} against {tol:.0e}).")
    return Outcome(
        verdict,
        expected="radicand of Eq. (8) = rho^4/2 - 2(delta+1)rho^3/3 + delta rho^2 - c(rho_0)",
        measured={"derived_radicand": m.derived_radicand, "matches_paper": matches,
                  "minus_printed": m.radicand_difference,
                  "first_integral_residual": m.first_integral_residual,
                  "errors (error, tolerance)": {k: list(v) for k, v in errs.items()}},
        error=err, tolerance=tol, note=note,
        evidence={"h_of_rho0": list(m.rows), "h_s": list(m.mins), "mp": mp_row})


@claim("hs-integral", "Eq. (8)",
       "h_s is the minimum over rho_0 (the surface value) of int_{rho_0}^1 d rho / "
       "sqrt(rho^4/2 - 2(delta+1) rho^3/3 + delta rho^2 - c(rho_0)), with c(rho_0) the same "
       "polynomial at rho_0.", "numeric")
def check_hs_integral() -> Outcome:
    """The registered check of ``hs-integral``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hs_integral(measure_hs_integral())


falsifiers("hs-integral", {
    _FS + "test_hs_integral_today_confirmed": "confirmed",
    _FS + "test_hs_integral_wrong_printed_radicand_refuted": "refuted",
    _FS + "test_hs_integral_quadrature_off_shooting_refuted": "refuted",
    _FS + "test_hs_integral_shallower_shot_profile_refuted": "refuted",
    _FS + "test_hs_integral_float_and_mpmath_disagree_open": "open",
})


# --------------------------------------------------------------------------- shooting grid


@lru_cache(maxsize=16)
def _shooting_grid(d: float) -> tuple[np.ndarray, np.ndarray]:
    """The refined shooting grid of rho_0 with FOLD_POINTS extra points spread across the
    minimum of the shot depth (both roots of h(rho_0) = h just above h_s are bracketed)."""
    grid, curve = shooting.refined_grid(d)
    if not np.any(np.isfinite(curve)):  # delta <= 1/2: no monotone profile reaches rho = 1
        return grid, curve
    i = int(np.nanargmin(curve))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    extra = np.linspace(lo, hi, FOLD_POINTS)[1:-1]
    g = np.concatenate([grid, extra])
    c = np.concatenate([curve, shooting.depth_curve(d, extra)])
    order = np.argsort(g)
    return g[order], c[order]


def _region_of(h: float, hs: float, hc: float) -> str:
    """Where h lies against the two boundaries of theory."""
    if not h > hs:
        return "below h_s"
    return "above h_c" if h > hc else "h_s < h < h_c"


# --------------------------------------------------------------------------- stationary-unique


@dataclass(frozen=True)
class UniqueRow:
    """Stationary states of depth h found by shooting (monotone, 0 <= rho <= 1).

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the depth.
        h_s: the existence limit at delta (Eq. 8).
        h_c: the neutral depth at delta (Eq. 7).
        n_flowing: the number of non-trivial states found.
        n_stable: how many of them are stable.
        rho0: their surface values.
        mu0: their principal eigenvalues.
        static_mu0: the principal eigenvalue of rho = 1.
    """

    delta: float
    h: float
    h_s: float
    h_c: float
    n_flowing: int
    n_stable: int
    rho0: tuple[float, ...]
    mu0: tuple[float, ...]
    static_mu0: float


@dataclass(frozen=True)
class UniqueMeasurement:
    """What the ``stationary-unique`` check measured.

    Attributes:
        rows: one :class:`UniqueRow` per sampled (delta, h).
    """
    rows: tuple[UniqueRow, ...]


def _unique_depths(d: float, hs: float, hc: float) -> list[float]:
    """The sampled depths at delta = d (UNIQUE_HS_FACTORS h_s, then UNIQUE_BAND_MID of the
    band and UNIQUE_HC_FACTOR h_c, or UNIQUE_NO_HC_FACTORS h_s where h_c is infinite)."""
    out = [f * hs for f in UNIQUE_HS_FACTORS]
    if math.isfinite(hc):
        if hc > (1 + UNIQUE_BAND_TOL) * hs:  # a band (h_s = h_c to round-off for delta >= 2)
            out.append(hs + UNIQUE_BAND_MID * (hc - hs))
        out.append(UNIQUE_HC_FACTOR * hc)
    else:
        out += [f * hs for f in UNIQUE_NO_HC_FACTORS]
    return sorted(out)


def measure_stationary_unique() -> UniqueMeasurement:
    """Count the stationary states by shooting at every sampled (delta, h).

    Returns:
        The :class:`UniqueMeasurement`.
    """
    rows = []
    for d in UNIQUE_DELTAS:
        hs, hc = stationary.existence_limit(d).h_s, float(neutral_curve(d))
        grid = _shooting_grid(d)
        for hv in _unique_depths(d, hs, hc):
            c = shooting.count_stationary(hv, d, *grid)
            rows.append(UniqueRow(d, hv, hs, hc, c.n_flowing, c.n_stable_flowing,
                                  tuple(c.rho0), tuple(c.mu0), c.static_mu0))
    return UniqueMeasurement(tuple(rows))


def judge_stationary_unique(m: UniqueMeasurement) -> Outcome:
    """The verdict on ``stationary-unique``.

    Refuted by any point above h_s with a count other than 1, or a non-trivial state below
    h_s; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    above = [r for r in m.rows if r.h > r.h_s]
    below = [r for r in m.rows if r.h < r.h_s]
    non_unique = [r for r in above if r.n_flowing != 1]
    found_below = [r for r in below if r.n_flowing > 0]
    stable_unique = all(r.n_stable == 1 for r in above)
    verdict = "confirmed" if not (non_unique or found_below) else "refuted"
    seen: dict[str, set[int]] = {}
    stable_seen: dict[str, set[int]] = {}
    for r in m.rows:
        key = _region_of(r.h, r.h_s, r.h_c)
        seen.setdefault(key, set()).add(r.n_flowing)
        stable_seen.setdefault(key, set()).add(r.n_stable)
    order = ("below h_s", "h_s < h < h_c", "above h_c")
    counts = "; ".join(f"{k}: {sorted(seen[k])} (stable: {sorted(stable_seen[k])})"
                       for k in order if k in seen)
    ex = non_unique[0] if non_unique else None
    parts = []
    if ex is not None:
        parts.append(
            f"Counterexample: delta = {ex.delta:g}, h = {ex.h:.4g} "
            f"({_region_of(ex.h, ex.h_s, ex.h_c)}) has {ex.n_flowing} non-trivial solutions, "
            f"rho_0 = {', '.join(f'{x:.6g}' for x in ex.rho0)}, with principal eigenvalues "
            f"{', '.join(f'{x:.3g}' for x in ex.mu0)}.")
    if found_below:
        r = found_below[0]
        parts.append(f"A non-trivial solution exists below h_s: delta = {r.delta:g}, "
                     f"h = {r.h:.4g} < h_s = {r.h_s:.4g} ({r.n_flowing} found).")
    parts.append(
        f"Counting the roots of h(rho_0) = h by shooting (monotone profiles with "
        f"0 <= rho <= 1) at {len(m.rows)} points (delta = "
        f"{', '.join(f'{d:g}' for d in sorted({r.delta for r in m.rows}))}), the numbers of "
        f"non-trivial solutions found are, by region: {counts}. The stable non-trivial state "
        f"is {'unique' if stable_unique else 'NOT unique'} at every point above h_s. Profiles "
        "that overshoot rho = 1 (unphysical) are not counted.")
    return Outcome(
        verdict,
        expected="exactly 1 non-trivial solution for every h > h_s, none below",
        measured={"counts_above_h_s": {f"{r.delta},{r.h:.4g}": r.n_flowing for r in above},
                  "stable_solution_unique_above_h_s": stable_unique,
                  "no_solution_below_h_s": not found_below},
        error=float(len(non_unique) + len(found_below)),
        tolerance=0.0,  # any point with a count other than the claim's is a counterexample
        note=" ".join(parts),
        evidence={"cases": [r.__dict__ | {"rho0": list(r.rho0), "mu0": list(r.mu0)}
                            for r in m.rows]},
    )


@claim("stationary-unique", "text after Eq. (7)",
       "In addition to rho = 1, for h > h_s(delta) there exists a unique non-trivial "
       "stationary solution satisfying the boundary conditions.", "numeric")
def check_stationary_unique() -> Outcome:
    """The registered check of ``stationary-unique``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_stationary_unique(measure_stationary_unique())


falsifiers("stationary-unique", {
    _FS + "test_stationary_unique_today_refuted": "refuted",
    _FS + "test_stationary_unique_one_solution_everywhere_confirmed": "confirmed",
    _FS + "test_stationary_unique_solution_below_hs_refuted": "refuted",
    _FS + "test_stationary_unique_no_solution_above_hs_refuted": "refuted",
})


# --------------------------------------------------------------------------- hs-large-delta


@dataclass(frozen=True)
class LargeDeltaRow:
    """At one delta: h_c, h_s with its minimiser, and the smallest shot depth.

    Attributes:
        delta: the control parameter of Eq. 4.
        h_c: the neutral depth of Eq. 7.
        h_s: the global minimum of Eq. 8 (:func:`theory.stationary.existence_limit`).
        rho0: its minimiser.
        end_point: whether the minimum is the end point rho_0 -> 1.
        local_minima: the number of local minima of the scan.
        shot_min: the smallest shot depth on the shooting grid.
        shot_min_a: 1 - rho_0 where it sits.
    """

    delta: float
    h_c: float
    h_s: float
    rho0: float
    end_point: bool
    local_minima: int
    shot_min: float
    shot_min_a: float


@dataclass(frozen=True)
class LargeDeltaMeasurement:
    """What the ``hs-large-delta`` check measured.

    Attributes:
        h0: the a -> 0 limit of Eq. 8 (sympy expansion), which the judge compares with Eq. 7's
            h_c = pi/(2 sqrt(delta - 1)) (the bifurcating mode cos(kz), k = sqrt(delta - 1)).
        h1: the O(a) coefficient.
        h2_at_super: the O(a^2) coefficient at ``d_super``.
        d_super: the zero of h1 above delta = 1.
        h1_sign_above: h1 at 2 ``d_super`` - 1 (above it).
        gap_coefficient: the coefficient of (2 - delta)^2 in h_c - h_s near delta = 2.
        rows: one :class:`LargeDeltaRow` per delta.
    """

    h0: str
    h1: str
    h2_at_super: str
    d_super: float
    h1_sign_above: float
    gap_coefficient: str
    rows: tuple[LargeDeltaRow, ...]


def measure_hs_large_delta() -> LargeDeltaMeasurement:
    """The asymptotic coefficients and, per delta, h_c, h_s and a shooting scan.

    Returns:
        The :class:`LargeDeltaMeasurement`.
    """
    h0, h1, h2 = asymptotics.small_amplitude_coefficients(2)
    d_super = asymptotics.supercritical_delta()
    grid = np.sort(np.concatenate([np.geomspace(SHOOT_R0_MIN, 0.5, SHOOT_POINTS),
                                   1 - np.geomspace(SHOOT_A_MIN, 0.5, SHOOT_POINTS)]))
    rows = []
    for d in sorted(set(CONTEXT_DELTAS + LARGE_DELTAS)):
        curve = shooting.depth_curve(d, grid, rtol=1e-13)
        i = int(np.nanargmin(curve))
        e = stationary.existence_limit(d)
        rows.append(LargeDeltaRow(d, float(neutral_curve(d)), e.h_s, e.rho0, e.supercritical,
                                  e.local_minima, float(curve[i]), float(1 - grid[i])))
    return LargeDeltaMeasurement(
        str(sp.simplify(h0)), str(h1), str(sp.simplify(h2.subs(delta, d_super))), float(d_super),
        float(h1.subs(delta, 2 * d_super - 1)), str(asymptotics.hs_near_two_coefficient()),
        tuple(rows))


def _gap(r: LargeDeltaRow) -> float:
    return abs(r.h_c - r.h_s) / r.h_c


def judge_hs_large_delta(m: LargeDeltaMeasurement) -> Outcome:
    """The verdict on ``hs-large-delta``.

    Refuted if the a -> 0 limit is not Eq. 7's h_c or the gap neither reaches ``LIMIT_TOL`` nor
    decreases; refined if it decreases without reaching it, or the critical amplitude is not
    small; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: where shooting finds a profile shallower than h_s.
        ValueError: where the measurement holds none of ``LARGE_DELTAS``.
    """
    shallower = [r for r in m.rows if r.shot_min < r.h_s * (1 - SHOOT_GAP_TOL)]
    if shallower:
        r = shallower[0]
        raise RuntimeError(
            f"shooting finds a profile shallower than the minimum of Eq. (8) at delta = "
            f"{r.delta:g} (shot depth {r.shot_min:.15g} < h_s = {r.h_s:.15g}): the two "
            "measurements of h_s disagree, the claim is not judged")
    large = [r for r in m.rows if r.delta in LARGE_DELTAS]
    if not large:
        raise ValueError("the measurement holds none of LARGE_DELTAS")
    large.sort(key=lambda r: r.delta)
    gaps = [_gap(r) for r in large]
    last = gaps[-1]
    reached = last <= LIMIT_TOL
    approaching = all(b < a for a, b in zip(gaps, gaps[1:], strict=False))
    amps = [0.0 if r.end_point else 1 - r.rho0 for r in large]
    small = all(a <= A_SMALL for a in amps)
    h0_is_eq7 = sp.simplify(sp.sympify(m.h0, locals={"delta": delta})
                            - sp.pi / (2 * sp.sqrt(delta - 1))) == 0
    if not h0_is_eq7:
        verdict = "refuted"
        head = ("The a -> 0 limit of Eq. (8) is NOT pi/(2 sqrt(delta - 1)): the critical mode "
                "does not have k = sqrt(delta - 1). ")
    elif not reached and not approaching:
        verdict = "refuted"
        head = (f"h_s does not approach h_c: |h_c - h_s|/h_c = "
                f"{', '.join(f'{g:.2e}' for g in gaps)} at delta = "
                f"{', '.join(f'{r.delta:g}' for r in large)}. ")
    elif not reached:
        verdict = "refined"
        head = (f"h_s approaches h_c (|h_c - h_s|/h_c falls as "
                f"{', '.join(f'{g:.2e}' for g in gaps)} over delta = "
                f"{', '.join(f'{r.delta:g}' for r in large)}) but is still {last:.1e} away at "
                f"delta = {large[-1].delta:g}. ")
    elif not small:
        verdict = "refined"
        head = ("h_s -> h_c holds, but the critical solution is not small: 1 - rho_0 = "
                f"{', '.join(f'{a:.3g}' for a in amps)} at delta = "
                f"{', '.join(f'{r.delta:g}' for r in large)}. ")
    else:
        verdict = "confirmed"
        head = ""
    ends = [r for r in m.rows if r.end_point]
    inner = sorted((r for r in m.rows if not r.end_point), key=lambda r: r.delta)
    first_end = min((r.delta for r in ends), default=math.nan)
    exact_from = [r.delta for r in sorted(m.rows, key=lambda r: r.delta)
                  if all(_gap(q) <= LIMIT_TOL for q in m.rows if q.delta >= r.delta)]
    deepest = max(m.rows, key=lambda r: (r.h_s - r.shot_min) / r.h_s)
    note = head + (
        f"Global scan of Eq. (8) over rho_0 (theory.existence_limit, the end point rho_0 -> 1 "
        f"included): at delta = {', '.join(f'{r.delta:g}' for r in ends)} it finds "
        f"{'/'.join(sorted({str(r.local_minima) for r in ends}))} local minimum(a), the lowest "
        "at the end point rho_0 -> 1 (h(rho_0) decreases into it), so h_s is the end value, "
        "where 1 - rho = "
        "a cos(kz) + O(a^2) with a -> 0 and k = pi/(2 h_s); there |h_c - h_s|/h_c <= "
        f"{max((_gap(r) for r in ends), default=math.nan):.1e} (h_c from Eq. 7). "
        + ("At delta = " + ", ".join(f"{r.delta:g}" for r in inner) + " the minimum is "
           "interior, 1 - rho_0 = " + ", ".join(f"{1 - r.rho0:.3g}" for r in inner)
           + ", below h_c by " + ", ".join(f"{r.h_c - r.h_s:.3g}" for r in inner) + ". "
           if inner else "")
        + f"Direct shooting ({2 * SHOOT_POINTS} surface values, 1 - rho_0 >= {SHOOT_A_MIN:g}) "
        f"finds no profile shallower than h_s (closest: {deepest.shot_min / deepest.h_s - 1:+.1e}"
        f" relative at delta = {deepest.delta:g}). The a -> 0 limit of Eq. (8) is "
        f"{'' if h0_is_eq7 else 'NOT '}Eq. (7)'s h_c; the O(a) coefficient h_1 = {m.h1} "
        f"vanishes at delta = {m.d_super:g} (h_2 = {m.h2_at_super} there) and has sign "
        f"{'+' if m.h1_sign_above > 0 else '-'} above it, so from delta = {m.d_super:g} on the "
        "end point is a local minimum. In the sample h_s = h_c to "
        f"{LIMIT_TOL:.0e} from delta = {exact_from[0] if exact_from else math.nan:g} on (the "
        f"smallest sampled delta with the end-point minimum: {first_end:g}); below it the "
        f"expansion gives h_c - h_s = {m.gap_coefficient} (2 - delta)^2 + ..."
        + (": the bistable band closes at the sampled end-point minimum, and h_s -> h_c holds "
           "in the sharper form h_s = h_c there." if exact_from and inner
           and exact_from[0] <= min(LARGE_DELTAS) else "."))
    return Outcome(
        verdict,
        expected="h_s -> h_c as delta -> infinity, critical mode 1 + a cos(sqrt(delta-1) z)",
        measured={"|h_c - h_s|/h_c at large delta": {f"{r.delta:g}": g
                                                     for r, g in zip(large, gaps, strict=True)},
                  "critical amplitude 1 - rho_0": {f"{r.delta:g}": a
                                                   for r, a in zip(large, amps, strict=True)},
                  "h_1(delta)": m.h1, "h_1 = 0 at delta": m.d_super,
                  "h_c - h_s near delta=2": f"{m.gap_coefficient} (2-delta)^2"},
        error=last, tolerance=LIMIT_TOL, note=note + " " + HISTORY["hs-large-delta"],
        evidence={"rows": [r.__dict__ for r in m.rows]},
    )


@claim("hs-large-delta", "text after Eq. (8)",
       "For large delta the critical solution has the form rho = 1 + a cos(kz) with a << 1 "
       "and k = (delta-1)^{1/2}, and therefore h_s(delta) -> h_c(delta).", "numeric")
def check_hs_large_delta() -> Outcome:
    """The registered check of ``hs-large-delta``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hs_large_delta(measure_hs_large_delta())


falsifiers("hs-large-delta", {
    _FS + "test_hs_large_delta_today_confirmed": "confirmed",
    _FS + "test_hs_large_delta_gap_stays_refuted": "refuted",
    _FS + "test_hs_large_delta_gap_closing_slowly_refined": "refined",
    _FS + "test_hs_large_delta_finite_amplitude_minimum_refined": "refined",
    _FS + "test_hs_large_delta_wrong_mode_refuted": "refuted",
})


# --------------------------------------------------------------------------- hs-near-half


@dataclass(frozen=True)
class NearHalfRow:
    """The exact h_s and the derived asymptote at one eps = delta - 1/2.

    Attributes:
        eps: delta - 1/2.
        h_s: the exact h_s (``NEAR_HALF_DIGITS`` digits, as a string).
        one_term: the derived asymptote -sqrt(2) log eps + const at eps.
        two_term: the same plus the derived next term.
    """

    eps: float
    h_s: str
    one_term: float
    two_term: float


@dataclass(frozen=True)
class NearHalfMeasurement:
    """What the ``hs-near-half`` check measured.

    Attributes:
        rows: one :class:`NearHalfRow` per eps.
        const: the derived constant (sympy text).
        const_value: its value.
        next_term: the derived next term (sympy text).
        rho0_min: the minimiser's surface value at the smallest eps (distance from the saddle
            rho = 0).
        bed_slope: the slope rho_z at the bed, sqrt(G(1) - G(rho_0)), at the smallest eps
            (distance from the saddle rho = 1).
    """

    rows: tuple[NearHalfRow, ...]
    const: str
    const_value: float
    next_term: str
    rho0_min: float
    bed_slope: float


@lru_cache(maxsize=1)
def measure_hs_near_half() -> NearHalfMeasurement:
    """The exact h_s at eps = 10^-k against the matched asymptotics (cached).

    Returns:
        The :class:`NearHalfMeasurement`.
    """
    const = asymptotics.hs_near_half_constant()
    D = asymptotics.near_half_derivation()
    rows = []
    last = None
    for k in NEAR_HALF_KS:
        with mp.workdps(40):  # delta = 1/2 + 10^-k exactly enough: eps keeps 30+ digits
            eps = mp.mpf(10) ** (-k)
            d = mp.mpf(1) / 2 + eps
        e = stationary.existence_limit(d, digits=NEAR_HALF_DIGITS)
        one = float(-mp.sqrt(2) * mp.log(eps) + mp.mpf(float(const)))
        two = one + float(D["next"].subs(D["eps"], float(eps)))
        rows.append(NearHalfRow(float(eps), mp.nstr(e.h_s, NEAR_HALF_DIGITS), one, two))
        last = (d, e)
    d, e = last
    Gf = sp.lambdify((rho, delta), first_integral_G(rho), "mpmath")
    with mp.workdps(40):  # G(1) - G(rho_0) ~ eps/6: no cancellation at 40 digits
        slope = mp.sqrt(Gf(mp.mpf(1), d) - Gf(mp.mpf(e.rho0), d))
    return NearHalfMeasurement(tuple(rows), str(const), float(const), str(D["next"]),
                               float(e.rho0), float(slope))


def judge_hs_near_half(m: NearHalfMeasurement) -> Outcome:
    """The verdict on ``hs-near-half``.

    Refuted if the raw slope in log eps misses -sqrt(2) by more than ``SLOPE_TOL``; refined if
    the trajectory does not come close to the saddles; confirmed otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: where the derived constant and next term miss the exact h_s.
    """
    a, b = m.rows[-2], m.rows[-1]
    ha, hb = float(mp.mpf(a.h_s)), float(mp.mpf(b.h_s))
    slope = (hb - ha) / (math.log(b.eps) - math.log(a.eps))
    slope_err = abs(slope + math.sqrt(2))
    # the derived constant and next term: the remainder is O(eps log eps)
    resid = hb - b.two_term
    bound = CONST_FACTOR * b.eps * abs(math.log(b.eps))
    ratio = (hb - b.one_term) / (b.two_term - b.one_term)
    c_meas = m.const_value + resid
    saddles = m.rho0_min <= SADDLE_TOL and m.bed_slope <= SADDLE_TOL
    table = ", ".join(f"{r.eps:.0e}: {float(mp.mpf(r.h_s)) - r.one_term:+.2e}" for r in m.rows)
    if slope_err > SLOPE_TOL:
        verdict = "refuted"
        head = (f"The exact h_s does not follow -sqrt(2) log(delta - 1/2): its slope in "
                f"log eps between eps = {a.eps:.0e} and {b.eps:.0e} is {slope:.6f}, not "
                f"{-math.sqrt(2):.6f}. ")
    elif not (abs(resid) <= bound and abs(ratio - 1) <= RATIO_TOL):
        raise RuntimeError(
            f"the log law holds (slope {slope:.6f}) but the derived asymptote "
            f"-sqrt(2) log eps + {m.const} + {m.next_term} misses the exact h_s at eps = "
            f"{b.eps:.0e} by {resid:.2e} (bound {bound:.1e}; ratio to the next term "
            f"{ratio:.6f}): the derivation or the exact h_s is wrong, the constant is "
            "unresolved")
    elif not saddles:
        verdict = "refined"
        head = ("The law holds, but the critical trajectory does not come close to the "
                f"saddles: rho_0 = {m.rho0_min:.2e}, bed slope {m.bed_slope:.2e} at eps = "
                f"{b.eps:.0e}. ")
    else:
        verdict = "confirmed"
        head = ""
    note = head + (
        "Matched asymptotics (theory.asymptotics.near_half_derivation) give h_s = "
        f"-sqrt(2) log eps + {m.const} + ({m.next_term}) + O(eps log eps), eps = delta - 1/2. "
        f"The exact {NEAR_HALF_DIGITS}-digit h_s at eps = {m.rows[0].eps:.0e}..{b.eps:.0e} "
        f"has slope {slope:.7f} in log eps between the two smallest eps (-sqrt 2 = "
        f"{-math.sqrt(2):.7f}; criterion {SLOPE_TOL:.0e}). Residual of the one-term asymptote "
        f"by eps: {table}; the derived next term accounts for it (ratio {ratio:.6f} at "
        f"eps = {b.eps:.0e}), leaving {resid:+.1e} (bound {bound:.1e}), so const = "
        f"{c_meas:.12f} measured against {m.const} = {m.const_value:.12f}. The minimiser has "
        f"rho_0 = {m.rho0_min:.2e} (saddle rho = 0) and meets the bed with slope "
        f"{m.bed_slope:.2e} (saddle rho = 1) at eps = {b.eps:.0e}.")
    return Outcome(
        verdict,
        expected=f"slope -sqrt(2); const = {m.const} (derived) = {m.const_value:.12f}",
        measured={"slope": slope, "const_measured": c_meas, "next_term": m.next_term,
                  "ratio_to_next_term": ratio, "rho0_min": m.rho0_min,
                  "bed_slope": m.bed_slope},
        error=slope_err, tolerance=SLOPE_TOL, note=note + " " + HISTORY["hs-near-half"],
        evidence={"table": [r.__dict__ for r in m.rows]},
    )


@claim("hs-near-half", "text after Eq. (8)",
       "For delta -> 1/2 the critical trajectory comes close to the saddles rho = 0 and "
       "rho = 1 and h_s = -sqrt(2) log(delta - 1/2) + const.", "numeric")
def check_hs_near_half() -> Outcome:
    """The registered check of ``hs-near-half``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hs_near_half(measure_hs_near_half())


falsifiers("hs-near-half", {
    _FS + "test_hs_near_half_today_confirmed": "confirmed",
    _FS + "test_hs_near_half_wrong_log_coefficient_refuted": "refuted",
    _FS + "test_hs_near_half_far_from_saddles_refined": "refined",
})


# --------------------------------------------------------------------------- hs-empirical-law


@dataclass(frozen=True)
class EmpiricalLawMeasurement:
    """The exact h_s in the window of the empirical law (from the ``hs-near-half`` table).

    Attributes:
        eps: the values of delta - 1/2.
        h_s: the exact h_s at each.
    """

    eps: tuple[float, ...]
    h_s: tuple[float, ...]


def measure_hs_empirical_law() -> EmpiricalLawMeasurement:
    """The last ``LAW_WINDOW`` rows of the ``hs-near-half`` table.

    Returns:
        The :class:`EmpiricalLawMeasurement`.
    """
    rows = measure_hs_near_half().rows[-LAW_WINDOW:]
    return EmpiricalLawMeasurement(tuple(r.eps for r in rows),
                                   tuple(float(mp.mpf(r.h_s)) for r in rows))


def _law_fit(m: EmpiricalLawMeasurement, offset: float) -> dict:
    """log(delta - offset) against h_s: local slopes, their relative spread, fitted h_0."""
    # delta - offset with delta = 1/2 + eps, without cancellation for offset = 1/2
    dd = np.array([(0.5 - offset) + e for e in m.eps])
    if not np.all(dd > 0):  # delta <= delta_*: phi - phi_* is not positive, no exponential law
        return {"local_slopes": [], "spread": math.inf, "slope": math.nan, "h_0": math.nan,
                "prefactor": math.nan, "holds": False}
    y = np.log(dd)
    x = np.array(m.h_s)
    loc = np.diff(y) / np.diff(x)
    mean = float(np.mean(loc))
    spread = float((loc.max() - loc.min()) / abs(mean)) if mean != 0 else math.inf
    slope, icpt = np.polyfit(x, y, 1)
    return {"local_slopes": loc.tolist(), "spread": spread, "slope": float(slope),
            "h_0": -1 / slope if slope != 0 else math.inf, "prefactor": math.exp(icpt),
            "holds": bool(np.all(loc < 0) and spread <= LINEARITY_TOL)}


def judge_hs_empirical_law(m: EmpiricalLawMeasurement) -> Outcome:
    """The verdict on ``hs-empirical-law``.

    Confirmed if log(delta) is linear in h_s (phi_0 as printed), refined if only
    log(delta - 1/2) is, refuted if neither is (``LINEARITY_TOL``).

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    fits = {off: _law_fit(m, off) for off in LAW_OFFSETS}
    printed, half = fits[0.0], fits[0.5]
    if printed["holds"]:
        verdict = "confirmed"
    elif half["holds"]:
        verdict = "refined"
    else:
        verdict = "refuted"

    def desc(off, f):
        return (f"delta_* = {off:g}: local slopes d log(delta - delta_*)/d h_s = "
                f"{', '.join(f'{s:.3e}' for s in f['local_slopes'])} (spread "
                f"{f['spread']:.1e}, {'within' if f['holds'] else 'beyond'} "
                f"{LINEARITY_TOL:.0e}), h_0 = {f['h_0']:.6g}")

    note = (
        "phi - phi_0 = (phi_1 - phi_0) delta, so the empirical law phi - phi_* ~ "
        "exp(-h_s/h_0) says that log(delta - delta_*) is linear in h_s with slope -1/h_0. "
        f"Tested on the exact h_s at eps = delta - 1/2 = "
        f"{', '.join(f'{e:.0e}' for e in m.eps)} (h_s = "
        f"{', '.join(f'{h:.3f}' for h in m.h_s)}) for the offsets delta_* = 0 (phi_0 as "
        "printed) and 1/2 (phi_{1/2} = (phi_0 + phi_1)/2): " + "; ".join(
            desc(o, f) for o, f in fits.items()) + ". "
        + ("The law holds with phi_0 as printed. " if printed["holds"] else
           "With phi_0 as printed it fails: delta tends to 1/2, not 0, as h_s grows. ")
        + (f"With phi_{{1/2}} it holds: delta - 1/2 = {half['prefactor']:.4g} exp(-h_s/"
           f"{half['h_0']:.6f}), i.e. h_0 = {half['h_0']:.6f} (sqrt 2 = {math.sqrt(2):.6f}) in "
           "units of sqrt(D/a)." if half["holds"] else "It fails with phi_{1/2} too."))
    return Outcome(
        verdict,
        expected="phi - phi_0 ~ exp(-h_s/h_0): log(delta) linear in h_s",
        measured={f"delta_* = {o:g}": {k: f[k] for k in ("spread", "h_0", "holds")}
                  for o, f in fits.items()},
        error=printed["spread"], tolerance=LINEARITY_TOL,
        note=note + " " + HISTORY["hs-empirical-law"],
        evidence={"eps": list(m.eps), "h_s": list(m.h_s),
                  "fits": {str(o): f for o, f in fits.items()}},
        holds=(f"as phi - (phi_0 + phi_1)/2 ~ exp(-h_s/h_0), h_0 = {half['h_0']:.6g}, not "
               "with phi_0" if verdict == "refined" else ""),
    )


@claim("hs-empirical-law", "text after Eq. (8)",
       "The expression h_s = -sqrt(2) log(delta - 1/2) + const agrees with the empirical "
       "formula phi - phi_0 ~ exp(-h_s/h_0) of Daerr & Douady.", "numeric")
def check_hs_empirical_law() -> Outcome:
    """The registered check of ``hs-empirical-law``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hs_empirical_law(measure_hs_empirical_law())


falsifiers("hs-empirical-law", {
    _FS + "test_hs_empirical_law_today_refined": "refined",
    _FS + "test_hs_empirical_law_delta_decays_to_zero_confirmed": "confirmed",
    _FS + "test_hs_empirical_law_power_law_refuted": "refuted",
})


# --------------------------------------------------------------------------- stability-diagram


def _predicted_region(d: float, hv: float, hs: float, hc: float) -> str:
    if d <= 0.5 or hv < hs:
        return "static only"
    return "flow only" if hv > hc else "bistable"


def _observed_region(static_mu0: float, flow_mu0: tuple[float, ...]) -> str:
    static_stable = static_mu0 < 0
    flow_stable = any(m < 0 for m in flow_mu0)
    if static_stable and not flow_stable:
        return "static only"
    if static_stable and flow_stable:
        return "bistable"
    return "flow only" if flow_stable else "no stable state"


def diagram_points(d: float) -> list[float]:
    """The depths sampled at delta for the stability diagram.

    Far from the boundaries (0.8 h_s, mid-band, 1.25 h_c) and within ``BOUNDARY_OFFSET`` on
    both sides of h_s and of h_c.

    Args:
        d: the control parameter delta.

    Returns:
        The sorted depths.
    """
    if d <= 0.5:
        return list(DEPTHS_NO_FLOW)
    hs, hc = stationary.existence_limit(d).h_s, float(neutral_curve(d))
    pts = [0.8 * hs, (1 - BOUNDARY_OFFSET) * hs, (1 + BOUNDARY_OFFSET) * hs]
    if math.isfinite(hc):
        pts += [(1 - BOUNDARY_OFFSET) * hc, (1 + BOUNDARY_OFFSET) * hc, 1.25 * hc]
        if hc > (1 + 2 * BOUNDARY_OFFSET) * hs:
            pts.append(0.5 * (hs + hc))
    else:
        pts += [1.5 * hs, 2.5 * hs]
    return sorted({round(p, 12) for p in pts})


@dataclass(frozen=True)
class DiagramRow:
    """The stationary states at one (delta, h) of the diagram and their stability.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the depth.
        h_s: the existence limit (nan for delta <= 1/2).
        h_c: the neutral depth.
        static_mu0: the principal eigenvalue of rho = 1.
        flow_mu0: the principal eigenvalues of the flowing states.
    """
    delta: float
    h: float
    h_s: float
    h_c: float
    static_mu0: float
    flow_mu0: tuple[float, ...]

    @property
    def predicted(self) -> str:
        """The region h_s and h_c predict."""
        return _predicted_region(self.delta, self.h, self.h_s, self.h_c)

    @property
    def observed(self) -> str:
        """The region the stable states found say."""
        return _observed_region(self.static_mu0, self.flow_mu0)

    @property
    def margin(self) -> float:
        """Relative distance of h from the nearest finite boundary."""
        d = [abs(self.h - b) / b for b in (self.h_s, self.h_c) if math.isfinite(b)]
        return min(d) if d else math.inf


@dataclass(frozen=True)
class DiagramMeasurement:
    """What the ``stability-diagram`` check measured.

    Attributes:
        rows: one :class:`DiagramRow` per sampled point.
    """
    rows: tuple[DiagramRow, ...]


def measure_stability_diagram() -> DiagramMeasurement:
    """Find the stationary states and their stability at every sampled point.

    Returns:
        The :class:`DiagramMeasurement`.
    """
    rows = []
    for d in DIAGRAM_DELTAS:
        hs = stationary.existence_limit(d).h_s if d > 0.5 else math.nan
        hc = float(neutral_curve(d))
        grid = _shooting_grid(d)
        for hv in diagram_points(d):
            c = shooting.count_stationary(hv, d, *grid)
            rows.append(DiagramRow(d, hv, hs, hc, c.static_mu0, tuple(c.mu0)))
    return DiagramMeasurement(tuple(rows))


def judge_stability_diagram(m: DiagramMeasurement) -> Outcome:
    """The verdict on ``stability-diagram``.

    Refuted by a single point in another region than predicted; confirmed if all three
    regions are seen at every sampled delta; refined otherwise.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    mism = [r for r in m.rows if r.predicted != r.observed]
    per_delta: dict[float, set[str]] = {}
    for r in m.rows:
        per_delta.setdefault(r.delta, set()).add(r.observed)
    three = sorted(d for d, s in per_delta.items() if len(s) == 3)
    verdict = "refuted" if mism else ("confirmed" if len(three) == len(per_delta) else "refined")
    near = [r for r in m.rows if r.margin <= BOUNDARY_OFFSET * (1 + 1e-9)]
    seen = "; ".join(f"{d:g}: {', '.join(sorted(s))}" for d, s in sorted(per_delta.items()))
    no_hc = sorted({r.delta for r in m.rows if not math.isfinite(r.h_c) and r.delta > 0.5})
    static_everywhere = [d for d in no_hc
                         if all(r.static_mu0 < 0 for r in m.rows if r.delta == d)]
    closed = sorted({r.delta for r in m.rows if math.isfinite(r.h_c)
                     and abs(r.h_c - r.h_s) <= 1e-12 * r.h_c})
    note = (
        "At each (delta, h) the stationary states are found by shooting and their stability by "
        "the principal eigenvalue of the linearisation (static state: mu_0 = lambda(h)). "
        f"{len(m.rows) - len(mism)}/{len(m.rows)} points fall in the region h_s and h_c predict"
        + (" (mismatches: " + ", ".join(f"delta = {r.delta:g}, h = {r.h:.4g}: predicted "
                                        f"{r.predicted}, found {r.observed}" for r in mism)
           + ")" if mism else "")
        + f"; {len(near)} of them lie within {100 * BOUNDARY_OFFSET:g} % of h_s or h_c. "
        f"Regions seen per delta: {seen}. All three regions at delta = "
        f"{', '.join(f'{d:g}' for d in three) or 'none'}"
        + (f"; h_c is infinite at delta = {', '.join(f'{d:g}' for d in no_hc)}, where rho = 1 "
           f"is stable at every sampled depth at delta = "
           f"{', '.join(f'{d:g}' for d in static_everywhere) or 'none'}" if no_hc else "")
        + (f"; h_s = h_c at delta = {', '.join(f'{d:g}' for d in closed)} (no bistable band)"
           if closed else "")
        + ". The time-stepping check of the regions is the simulation check below.")
    return Outcome(
        verdict,
        expected="three regions separated by h_s (solid) and h_c (dashed)",
        measured={"mismatches": len(mism), "points": len(m.rows),
                  "points within 2 % of a boundary": len(near),
                  "delta with all three regions": three,
                  "regions seen per delta": {f"{k:g}": sorted(v) for k, v in per_delta.items()}},
        error=float(len(mism)),
        tolerance=0.0,  # a single point in the wrong region contradicts the diagram
        note=note,
        evidence={"points": [r.__dict__ | {"flow_mu0": list(r.flow_mu0),
                                           "predicted": r.predicted, "observed": r.observed}
                             for r in m.rows]},
        holds=(f"the three regions exist only at delta = {', '.join(f'{d:g}' for d in three)} "
               f"of the sampled {', '.join(f'{d:g}' for d in sorted(per_delta))}"
               if verdict == "refined" else ""),
    )


@claim("stability-diagram", "Fig. 2 and the paragraph before it",
       "h_c(delta) and h_s(delta) divide the (delta, h) plane into three regions: h < h_s "
       "only rho = 1; h_s < h < h_c bistable (static and flow coexist); h > h_c static "
       "unstable, only the flow is stable.", "numeric")
def check_stability_diagram() -> Outcome:
    """The registered check of ``stability-diagram``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_stability_diagram(measure_stability_diagram())


falsifiers("stability-diagram", {
    _FS + "test_stability_diagram_today_refined": "refined",
    _FS + "test_stability_diagram_three_regions_everywhere_confirmed": "confirmed",
    _FS + "test_stability_diagram_flow_below_hs_refuted": "refuted",
    _FS + "test_stability_diagram_static_unstable_in_band_refuted": "refuted",
})
