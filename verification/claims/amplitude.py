"""Claims about the shallow-chute reduction: amplitude equation (Eqs. 11-12), mass
conservation (Eq. 13) and the slope coupling delta = delta0 - beta h_x (text after Eq. 13).

The printed formulas are typed in here (they are what is judged); the derivations come from
:mod:`theory.amplitude` and :mod:`theory.mass`; the numeric checks use other methods
(Gauss-Legendre projection of Eq. 4, quadrature of Eq. 10, a march of Eq. 5 below a curved
free surface).

Each check is ``judge_x(measure_x())``: ``measure_x`` computes (derivations, quadratures,
marches) and returns a small dataclass of what it found; ``judge_x`` only decides the verdict
and writes the note from those numbers, so a stand-in measurement drives it to any verdict
(tests/test_falsify_amplitude.py).

Claims ``amplitude-equation`` (:class:`AmplitudeMeasurement`), ``mass-conservation``
(:class:`MassMeasurement`, :class:`FluxSample` per sample) and ``slope-coupling``
(:class:`SlopeMeasurement`, :class:`MarchRun` per march). Criteria constants: ``GL_NODES``,
``GL_DELTAS``, ``GL_DEPTHS``, ``GL_AMPLITUDES``, ``GL_FLOOR``, ``GL_TOL``, ``FOLD_DELTAS``,
``NEAR_TWO_DELTAS``, ``TRUNCATION_EXPONENT_MIN``; ``G_TEST``, ``FLUX_SAMPLES``,
``FLUX_CHEB_N``, ``DBLQUAD_EPS``, ``MASS_TOL``; ``MARCH_CASES``, ``MARCH_A``, ``MARCH_K``,
``MARCH_DEPTH``, ``MARCH_ESTIMATE_FACTOR``, ``MARCH_RICH_FRACTION``, ``MARCH_ROUNDOFF``,
``MARCH_DEPTH_TOL``, ``BETA_ANGLES_DEG``. They and their history are described in
docs/howto/criteria/amplitude.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from numerics.support import loglog_slope
from theory import amplitude as am
from theory import flow, mass
from theory.mass import K
from theory.symbols import delta, eta, g, h, phi0, phi1, varphi

from ..registry import Outcome, claim, falsifiers

__all__ = [
    "ALPHA_PRINTED", "BETA_ANGLES_DEG", "DBLQUAD_EPS", "FLUX_CHEB_N", "FLUX_SAMPLES",
    "FOLD_DELTAS", "GL_AMPLITUDES", "GL_DELTAS", "GL_DEPTHS", "GL_FLOOR", "GL_NODES", "GL_TOL",
    "G_TEST", "MARCH_A", "MARCH_CASES", "MARCH_DEPTH", "MARCH_DEPTH_TOL",
    "MARCH_ESTIMATE_FACTOR", "MARCH_K", "MARCH_RICH_FRACTION", "MARCH_ROUNDOFF", "MASS_TOL",
    "NEAR_TWO_DELTAS", "PRINTED_12", "TRUNCATION_EXPONENT_MIN",
    "AmplitudeMeasurement", "FluxSample", "MarchRun", "MassMeasurement", "SlopeMeasurement",
    "check_amplitude_equation", "check_mass_conservation", "check_slope_coupling",
    "judge_amplitude_equation", "judge_mass_conservation", "judge_slope_coupling",
    "measure_amplitude_equation", "measure_mass_conservation", "measure_slope_coupling",
]

# ---------------------------------------------------------------------------- criteria

#: Gauss-Legendre nodes of the numeric projection -- the integrand is a polynomial of degree
#: <= 4 in cos(pi z/2h), entire in z; 40 nodes integrate it to round-off
GL_NODES = 40
#: (delta, h, A) samples of the numeric projection -- both signs of 2 - delta and of lambda,
#: small to O(1) amplitudes
GL_DELTAS, GL_DEPTHS, GL_AMPLITUDES = (0.8, 1.3, 1.9), (1.7, 3.2), (0.05, 0.3, 0.8)
#: floor of the denominator of the relative deviation (``|A_t|`` can pass through 0)
GL_FLOOR = 1e-3
#: max relative deviation of the numeric projection from the printed right-hand side -- a
#: 40-term sum of O(1) terms rounds at ~1e-15; 1e-12 leaves three decades
GL_TOL = 1e-12
#: delta of the fold table (AE fold h_sn against the exact h_s of Eq. 8)
FOLD_DELTAS = (0.52, 0.55, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 1.9, 1.95)
#: where the truncation error is measured -- near delta = 2, and ``|h_sn - h_s|`` (>= 4e-10 at
#: 1.95) stays five decades above the ~1e-15 error of the float h_s
NEAR_TWO_DELTAS = (1.8, 1.9, 1.95)
#: the delta ~ 2 assumption holds if the AE's relative error of the bistable gap,
#: (h_s - h_sn)/(h_c - h_s), vanishes as delta -> 2: the dropped harmonics predict order 2 in
#: 2 - delta; at least 1.5 allows a pre-asymptotic drift of the local slope of 0.5 and
#: excludes order 1 (a first-order term the projection would have missed). Added after the
#: other criteria (docs/howto/criteria/amplitude.md).
TRUNCATION_EXPONENT_MIN = 1.5

#: g sin(varphi)/eta of the numeric flux checks
G_TEST = 0.7
#: (A, h) of the flux checks -- small to O(1) amplitudes, thin to thick layers
FLUX_SAMPLES = ((0.1, 1.8), (0.5, 3.0), (0.9, 5.5))
#: Chebyshev points of the flux quadrature -- spectral, exact to round-off for this smooth profile
FLUX_CHEB_N = 48
#: accuracy asked of scipy's dblquad (inner and outer)
DBLQUAD_EPS = 1e-13
#: max relative deviation of the flux quadratures from alpha h^3 A -- dblquad nests two
#: 1e-13 requests (the inner errors accumulate over the outer nodes), Chebyshev rounds at
#: ~1e-15; 1e-10 leaves margin for both
MASS_TOL = 1e-10

#: (varphi, K) of the march of Eq. (5) below a curved surface -- K below, at and above 1
MARCH_CASES = ((0.45, 1.0), (0.5, 0.6), (0.3, 1.5))
#: surface s = a sin(k x) -- amplitude, the two wavenumbers (Richardson in k), depth
MARCH_A, MARCH_K, MARCH_DEPTH = 0.5, (0.02, 0.01), 2.0
#: the march's error is O(k^2) (s'' ~ k s', (a k)^2 from the s'^3 terms) -- halving k divides
#: it by 4, so err(k/2) ~ ``|c(k/2) - c(k)|``/3. Its own check: the k/2 deviation from the
#: derived coefficient within twice that estimate
MARCH_ESTIMATE_FACTOR = 2.0
#: the Richardson-extrapolated march is O(k^4), relative to the O(k^2) estimate a factor
#: ~k^2 = 1e-4: it must lie within 0.01 of the estimate (two decades of margin), plus the
#: march's round-off (400 RK4 steps of O(1) values)
MARCH_RICH_FRACTION, MARCH_ROUNDOFF = 0.01, 1e-12
#: phi varies with depth only through the s'' terms, a k^2 depth ~ 1e-4 (1e-3 allowed)
MARCH_DEPTH_TOL = 1e-3
#: inclinations (deg) at which the note compares the readings of beta with the printed one
BETA_ANGLES_DEG = (20, 25, 30, 35)


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    """Symbolic equality (difference simplifies to zero)."""
    return sp.simplify(sp.sympify(a) - sp.sympify(b)) == 0


def _log_slope(xs, ys) -> float:
    """Least-squares slope of log|y| against log x."""
    return loglog_slope(np.asarray(xs, float), np.abs(np.asarray(ys, float)))


# ---------------------------------------------------------------------------- Eq. (12)

PRINTED_12 = {  # Eq. (12) as printed: A_t = lambda A + lap A + b A^2 - c A^3
    "lambda_": delta - 1 - sp.pi**2 / (4 * h**2),
    "quadratic": 8 * (2 - delta) / (3 * sp.pi),
    "cubic": sp.Rational(3, 4),
    "diffusion": sp.Integer(1),
}


def _projection_gauss_legendre(delta_: float, h_: float, A_: float, n: int = GL_NODES) -> float:
    """A_t of a uniform A from Eq. (4) projected on cos(pi z/2h) by Gauss-Legendre quadrature.

    rho_t = -A_t cos, so A_t = -(2/h) int_{-h}^0 (rho_zz + f(rho)) cos dz. The integrand is
    analytic: n = 40 nodes integrate it to round-off.
    """
    x, w = np.polynomial.legendre.leggauss(n)
    zz, ww = -h_ * (1 - x) / 2, w * h_ / 2
    k = math.pi / (2 * h_)
    c = np.cos(k * zz)
    rho_ = 1 - A_ * c
    rho_zz = A_ * k**2 * c
    f = rho_ * (1 - rho_) * (rho_ - delta_)  # Eq. (4) as printed
    return float(-(2 / h_) * np.sum(ww * (rho_zz + f) * c))


def _printed_rhs(delta_: float, h_: float, A_: float) -> float:
    vals = {k: float(v.subs({delta: delta_, h: h_})) for k, v in PRINTED_12.items()}
    return vals["lambda_"] * A_ + vals["quadratic"] * A_**2 - vals["cubic"] * A_**3


@dataclass(frozen=True)
class AmplitudeMeasurement:
    """What the amplitude-equation check measured.

    Attributes:
        derived: the Galerkin coefficients of Eq. 12 (sympy; keys as ``PRINTED_12``).
        mode_integrals: ``{n: int cos^n dz}`` of the projection, as strings.
        gl_max_rel_dev: the largest relative deviation of the Gauss-Legendre projection of
            Eq. 4 from the printed right-hand side over the GL samples.
        near_two: (delta, ``h_sn``, ``h_s``, ``h_c``) at ``NEAR_TWO_DELTAS``: the AE fold,
            the exact ``h_s`` (Eq. 8), the neutral curve.
        fold_table: ``{delta: (h_sn, h_s)}`` at ``FOLD_DELTAS``.
        delta_1pct: the delta above which ``|h_sn/h_s - 1| < 1 %`` (None if not bracketed).
        delta_star: below it the AE has no fold at any depth.
        h_sn_half: the AE fold at delta = 1/2, where the exact ``h_s`` diverges.
        gap_derived: ``16/(27 pi)``: ``(h_c - h_sn)/(2 - delta)^2`` as delta -> 2, from the
            AE.
        gap_exact: the same from the exact ``h_s`` (Richardson in 2 - delta at 0.02, 0.01).
        above_two: (delta, b, AE ``h_sn``, exact ``h_s``, ``h_c``, exact supercritical) at
            delta = 2.2.
    """

    derived: dict
    mode_integrals: dict
    gl_max_rel_dev: float
    near_two: tuple
    fold_table: dict = field(default_factory=dict)
    delta_1pct: float | None = None
    delta_star: float = math.nan
    h_sn_half: float = math.nan
    gap_derived: float = math.nan
    gap_exact: float = math.nan
    above_two: tuple = ()

    @property
    def gap_rel_errors(self) -> list[float]:
        """(h_s - h_sn)/(h_c - h_s): the AE's relative error of the bistable gap."""
        return [(hs - hsn) / (hc - hs) for _, hsn, hs, hc in self.near_two]

    @property
    def truncation_exponent(self) -> float:
        """Log-slope of the relative gap error against 2 - delta (nan with < 2 points)."""
        if len(self.near_two) < 2:
            return math.nan
        return _log_slope([2 - r[0] for r in self.near_two], self.gap_rel_errors)


def measure_amplitude_equation() -> AmplitudeMeasurement:
    """Galerkin coefficients, an independent Gauss-Legendre projection, the AE fold against Eq. 8.

    The coefficients come from :mod:`theory.amplitude`; the fold ``h_sn`` of the amplitude
    equation is compared with the exact ``h_s`` of Eq. 8.

    Returns:
        The :class:`AmplitudeMeasurement`.
    """
    from scipy.optimize import brentq

    from theory.stationary import existence_limit

    co = am.amplitude_coefficients()
    derived = {"lambda_": co.lambda_, "quadratic": co.quadratic, "cubic": co.cubic,
               "diffusion": co.diffusion}
    worst = 0.0
    for d_ in GL_DELTAS:
        for h_ in GL_DEPTHS:
            for A_ in GL_AMPLITUDES:
                num = _projection_gauss_legendre(d_, h_, A_)
                ref = _printed_rhs(d_, h_, A_)
                worst = max(worst, abs(num - ref) / max(abs(ref), GL_FLOOR))
    near = []
    for d_ in NEAR_TWO_DELTAS:
        e = existence_limit(d_)
        near.append((d_, float(am.amplitude_fold(d_).h), float(e.h_s), float(e.h_c)))
    cmp_ = am.compare_fold_with_existence_limit(FOLD_DELTAS)
    table = {float(d): (float(a), float(b)) for d, a, b in zip(cmp_.delta, cmp_.h_sn,
                                                                cmp_.h_s, strict=True)}

    def rel_plus_1pct(d: float) -> float:
        return float(am.compare_fold_with_existence_limit([d]).rel_error[0]) + 0.01

    lo, hi = 0.6, 0.9
    d_1pct = (brentq(rel_plus_1pct, lo, hi, xtol=1e-4)
              if rel_plus_1pct(lo) * rel_plus_1pct(hi) < 0 else None)
    gaps = {}
    for s in (0.02, 0.01):
        e = existence_limit(2 - s)
        gaps[s] = (e.h_c - float(e.h_s)) / s**2
    fd = am.fold_derivation()
    e22 = existence_limit(2.2)
    return AmplitudeMeasurement(
        derived=derived,
        mode_integrals={n: str(v) for n, v in am.galerkin_projection().mode_integrals.items()},
        gl_max_rel_dev=worst, near_two=tuple(near), fold_table=table, delta_1pct=d_1pct,
        delta_star=float(fd.delta_star), h_sn_half=float(am.amplitude_fold(0.5).h),
        gap_derived=float(fd.gap_coefficient), gap_exact=2 * gaps[0.01] - gaps[0.02],
        above_two=(2.2, float(co.quadratic.subs(delta, 2.2)), float(am.amplitude_fold(2.2).h),
                   float(e22.h_s), float(e22.h_c), bool(e22.supercritical)))


def judge_amplitude_equation(m: AmplitudeMeasurement) -> Outcome:
    """refuted: the derived coefficients differ from Eq. (12) and the numeric projection
    confirms it (deviation > GL_TOL); open: the symbolic and numeric projections disagree;
    refined: coefficients as printed, but the AE's error does not vanish toward delta = 2 as
    the delta ~ 2 assumption requires (exponent < ``TRUNCATION_EXPONENT_MIN``); else
    confirmed.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    mismatch = {k: str(m.derived[k]) for k in PRINTED_12 if not _same(m.derived[k],
                                                                        PRINTED_12[k])}
    numeric_ok = m.gl_max_rel_dev <= GL_TOL
    p = m.truncation_exponent
    expected = {k: str(v) for k, v in PRINTED_12.items()}
    measured = {"coefficients": {k: str(v) for k, v in m.derived.items()},
                "gauss_legendre_max_rel_dev": m.gl_max_rel_dev, "truncation_exponent": p}
    ev = {"derived": measured["coefficients"], "mode_integrals": m.mode_integrals,
          "gauss_legendre_max_rel_dev": m.gl_max_rel_dev,
          "near_two (delta, h_sn, h_s, h_c)": [list(r) for r in m.near_two],
          "relative gap error (h_s - h_sn)/(h_c - h_s)": m.gap_rel_errors,
          f"truncation exponent (min {TRUNCATION_EXPONENT_MIN:g})": p,
          "fold_vs_exact": {f"{d:g}": {"h_sn": a, "h_s": b, "rel_error": a / b - 1}
                            for d, (a, b) in m.fold_table.items()},
          "AE within 1% of h_s for delta >=": m.delta_1pct,
          "delta_star (no AE fold below)": m.delta_star,
          "h_sn at delta = 1/2": m.h_sn_half,
          "gap coefficient 16/(27 pi) (derived)": m.gap_derived,
          "exact gap coefficient, Richardson in s": m.gap_exact,
          "delta, b, AE h_sn, exact h_s, h_c, exact supercritical": list(m.above_two)}
    kw = dict(expected=expected, measured=measured, error=m.gl_max_rel_dev, tolerance=GL_TOL,
              evidence=ev)
    num_txt = (f"a Gauss-Legendre projection of Eq. (4) ({GL_NODES} nodes) deviates from the "
               f"printed right-hand side by {m.gl_max_rel_dev:.1e} relative at most "
               f"(tolerance {GL_TOL:g})")
    if mismatch and not numeric_ok:
        return Outcome("refuted", note=(
            f"The Galerkin projection gives {mismatch} instead of the printed "
            f"{ {k: expected[k] for k in mismatch} }; independently, {num_txt}."), **kw)
    if bool(mismatch) != (not numeric_ok):
        which = (f"the symbolic projection gives {mismatch} but " if mismatch else
                 "the symbolic projection gives the printed coefficients but ")
        return Outcome("open", note=(
            f"The two projections disagree: {which}{num_txt}. One of the two computations "
            "is wrong; the claim is not judged."), **kw)
    rel = m.gap_rel_errors
    near_txt = ", ".join(f"{r:.1e} at delta = {row[0]:g}" for r, row in zip(rel, m.near_two,
                                                                          strict=True))
    trunc_ok = not math.isnan(p) and p >= TRUNCATION_EXPONENT_MIN
    fold_txt = _fold_text(m)
    note = (
        "Galerkin projection of Eq. (4) onto cos(pi z/2h) (norm "
        f"{m.mode_integrals.get(2)}, int cos^3 = {m.mode_integrals.get(3)}, int cos^4 = "
        f"{m.mode_integrals.get(4)}) gives the printed lambda(h), 8(2 - delta)/(3 pi) and 3/4; "
        f"{num_txt}. The delta ~ 2 assumption: the AE's relative error of the bistable gap, "
        f"(h_s - h_sn)/(h_c - h_s) against the exact h_s of Eq. (8), is {near_txt}, i.e. "
        f"order {p:.2f} in 2 - delta (the harmonics that the single-mode projection drops "
        f"predict 2; criterion >= {TRUNCATION_EXPONENT_MIN:g}): ")
    history = ("(This criterion was added in issue 9, after the fold table had been seen; "
               "without it, as before, the verdict would be confirmed.)")
    if not trunc_ok:
        return Outcome("refined", note=note + (
            "it does NOT vanish as fast as the assumption requires: the coefficients are the "
            "projection as printed, but the truncated equation is not shown to be the "
            f"delta -> 2 limit of Eq. (4). {history} " + fold_txt), **kw)
    return Outcome("confirmed", note=note + f"it vanishes as delta -> 2. {history} " + fold_txt,
                   **kw)


def _fold_text(m: AmplitudeMeasurement) -> str:
    """What the fold table says about the AE away from delta = 2 (reported, not judged)."""
    parts = []
    if m.fold_table:
        d_lo = min(m.fold_table)
        a, b = m.fold_table[d_lo]
        within = (f"within 1 % for delta above {m.delta_1pct:.3f}" if m.delta_1pct is not None
                  else "not within 1 % at either end of the bracket searched")
        parts.append(f"As an approximation of h_s, the AE fold h_sn is {within} and "
                     f"{a / b - 1:+.1%} off at delta = {d_lo:g} (h_sn at delta = 1/2 is "
                     f"{m.h_sn_half:.3g}, finite, while the exact h_s diverges there, claim "
                     f"hs-near-half); the AE has a fold down to delta_* = {m.delta_star:.4f}")
    parts.append(f"near delta = 2, (h_c - h_sn)/(2 - delta)^2 -> {m.gap_derived:.5f} "
                 f"(16/(27 pi)), the exact gap's coefficient (Richardson in 2 - delta) is "
                 f"{m.gap_exact:.5f}")
    if m.above_two:
        d2, b2, hsn2, hs2, hc2, sup2 = m.above_two
        parts.append(f"at delta = {d2:g} the quadratic coefficient is {b2:.4f} and the AE fold "
                     f"is h_sn = {hsn2:.10g} against h_c = {hc2:.10g}; the exact h_s = "
                     f"{hs2:.10g} (supercritical: {sup2}) (see evidence).")
    return "; ".join(parts)


@claim(
    "amplitude-equation", "Eqs. (11)-(12)",
    "Substituting rho = 1 - A cos(pi z / 2h) into Eq. (4) and applying orthogonality gives "
    "A_t = lambda(h) A + lap_perp A + 8(2 - delta)/(3 pi) A^2 - (3/4) A^3 with "
    "lambda(h) = delta - 1 - pi^2/(4 h^2), assuming (2 - delta) A^2 ~ A^3, i.e. delta ~ 2.",
    "symbolic",
)
def check_amplitude_equation() -> Outcome:
    """Check the claim ``amplitude-equation``: judge what is measured.

    The judge is :func:`judge_amplitude_equation`, the measurement
    :func:`measure_amplitude_equation`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_amplitude_equation(measure_amplitude_equation())


_FA = "tests/test_falsify_amplitude.py::"
falsifiers("amplitude-equation", {
    _FA + "test_amplitude_equation_today_confirmed": "confirmed",
    _FA + "test_amplitude_equation_wrong_quadratic_refuted": "refuted",
    _FA + "test_amplitude_equation_wrong_cubic_refuted": "refuted",
    _FA + "test_amplitude_equation_projections_disagree_open": "open",
    _FA + "test_amplitude_equation_numeric_projection_off_open": "open",
    _FA + "test_amplitude_equation_first_order_truncation_refined": "refined",
})


# ---------------------------------------------------------------------------- Eq. (13)

ALPHA_PRINTED = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)


def _dblquad_eq10_ansatz(A_: float, h_: float) -> float:
    """Eq. (10) as printed for the ansatz, double integral by scipy dblquad (no swap)."""
    from scipy.integrate import dblquad

    k = math.pi / (2 * h_)
    val, _ = dblquad(lambda zp, zz: G_TEST * A_ * math.cos(k * zp) * zp, -h_, 0.0,
                     lambda zz: -h_, lambda zz: zz, epsabs=DBLQUAD_EPS, epsrel=DBLQUAD_EPS)
    return float(val)


@dataclass(frozen=True)
class FluxSample:
    """The flux of the ansatz at (A, h), three ways.

    Attributes:
        A: the amplitude.
        h: the layer depth.
        alpha_h3A: ``alpha h^3 A`` with the printed alpha.
        J_chebyshev: the Chebyshev quadrature of the downhill flux.
        J_eq10_printed: Eq. 10 as printed (dblquad, its own sign).
    """

    A: float
    h: float
    alpha_h3A: float
    J_chebyshev: float
    J_eq10_printed: float

    @property
    def rel(self) -> float:
        """Largest relative deviation of the two quadratures of the downhill flux."""
        return max(abs(self.J_chebyshev - self.alpha_h3A),
                   abs(-self.J_eq10_printed - self.alpha_h3A)) / abs(self.alpha_h3A)


@dataclass(frozen=True)
class MassMeasurement:
    """What the mass-conservation check measured.

    Attributes:
        continuity_residual: the residual of the depth-integrated continuity (zero:
            ``h_t = -(d_x J_x + d_y J_y)`` follows).
        alpha_derived: alpha derived from Eq. 10 with the ansatz.
        flux: a :class:`FluxSample` per ``FLUX_SAMPLES``.
        derivation: strings for the note.
    """

    continuity_residual: sp.Expr
    alpha_derived: sp.Expr
    flux: tuple
    derivation: dict = field(default_factory=dict)

    @property
    def max_rel_dev(self) -> float:
        """The largest relative deviation of the flux quadratures over the samples."""
        return max(s.rel for s in self.flux)


def measure_mass_conservation() -> MassMeasurement:
    """Derive the depth-integrated continuity and alpha, and integrate the ansatz flux.

    Returns:
        The :class:`MassMeasurement`.
    """
    cont = mass.depth_integrated_continuity()
    a_num = float(ALPHA_PRINTED.subs({g: 1, eta: 1, varphi: sp.pi / 2})) * G_TEST
    rows = []
    for A_, h_ in FLUX_SAMPLES:
        zc = flow.chebyshev_grid(h_, FLUX_CHEB_N)
        rho_ = 1 - A_ * np.cos(np.pi * zc / (2 * h_))
        J_cheb = flow.flux(zc, rho_, G_TEST, method="chebyshev", convention="downhill")
        rows.append(FluxSample(A_, h_, a_num * h_**3 * A_, float(J_cheb),
                               _dblquad_eq10_ansatz(A_, h_)))
    return MassMeasurement(
        cont.residual, mass.alpha_coefficient(), tuple(rows),
        {"kinematic": {str(k): str(v) for k, v in cont.kinematic.items()},
         "equation": str(cont.equation), "equation_13": str(cont.equation_13)})


def judge_mass_conservation(m: MassMeasurement) -> Outcome:
    """refuted: the continuity residual is not zero, or alpha differs from the printed one and
    the quadratures confirm it; open: symbolic alpha and quadratures disagree; confirmed
    otherwise. (The sign of Eq. 10 as printed is reported; claim 'flux' judges it.)

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    residual_zero = sp.simplify(m.continuity_residual) == 0
    alpha_ok = _same(m.alpha_derived, ALPHA_PRINTED)
    worst = m.max_rel_dev
    numeric_ok = worst <= MASS_TOL
    ev = {"continuity_residual": str(m.continuity_residual), **m.derivation,
          "alpha_derived": str(m.alpha_derived),
          "flux": [{"A": s.A, "h": s.h, "alpha_h3A": s.alpha_h3A, "J_chebyshev": s.J_chebyshev,
                    "J_eq10_printed (dblquad)": s.J_eq10_printed, "rel": s.rel}
                   for s in m.flux]}
    kw = dict(expected=str(ALPHA_PRINTED), measured=str(m.alpha_derived), error=worst,
              tolerance=MASS_TOL, evidence=ev)
    quad_txt = (f"quadrature of the ansatz flux (Chebyshev n = {FLUX_CHEB_N}, and dblquad of "
                f"the printed double integral of Eq. 10) deviates from alpha h^3 A with the "
                f"printed alpha by {worst:.1e} relative at most (tolerance {MASS_TOL:g}) at "
                f"(A, h) = {', '.join(f'({s.A:g}, {s.h:g})' for s in m.flux)}")
    if not residual_zero:
        return Outcome("refuted", note=(
            f"div v = 0 integrated over the depth leaves the residual {m.continuity_residual} "
            "against h_t = -(d_x J_x + d_y J_y): Eq. (13) does not follow."), **kw)
    if not alpha_ok and not numeric_ok:
        return Outcome("refuted", note=(
            f"alpha from Eq. (10) with the ansatz is {m.alpha_derived}, not the printed "
            f"{ALPHA_PRINTED}; independently, {quad_txt}."), **kw)
    if not alpha_ok or not numeric_ok:
        return Outcome("open", note=(
            f"The derivation gives alpha = {m.alpha_derived} (printed: {ALPHA_PRINTED}) but "
            f"{quad_txt}: the symbolic and the numeric alpha disagree, one of them is wrong; "
            "the claim is not judged."), **kw)
    signs = sorted({"negative (toward -x)" if s.J_eq10_printed < 0 else "positive (downhill)"
                    for s in m.flux})
    note = ("div v = 0 integrated from a fixed impermeable bed to the free surface, with "
            "Leibniz' rule and the kinematic surface condition, leaves residual "
            f"{m.continuity_residual} against h_t = -(d_x J_x + d_y J_y); Eq. (13) drops J_y "
            "and takes J_x from the stationary flux of a uniform layer (local, slowly "
            f"varying). alpha from Eq. (10) with the ansatz is {m.alpha_derived}, the printed "
            f"value; {quad_txt}. Sign: the printed double integral of Eq. (10) is "
            f"{' and '.join(signs)} at these samples, while Eq. (13) uses the downhill flux "
            "+alpha h^3 A (the sign is judged in claim 'flux').")
    return Outcome("confirmed", note=note, **kw)


@claim(
    "mass-conservation", "Eq. (13)",
    "The amplitude equation couples to mass conservation, neglecting the flux along y "
    "(J_y ~ d_y h << J): h_t = -d_x J = -alpha d_x(h^3 A), with J from Eq. (10) and "
    "alpha = 2 (pi^2 - 8) g sin(varphi) / (eta pi^3).",
    "symbolic",
)
def check_mass_conservation() -> Outcome:
    """Check the claim ``mass-conservation``: judge what is measured.

    The judge is :func:`judge_mass_conservation`, the measurement :func:`measure_mass_conservation`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_mass_conservation(measure_mass_conservation())


falsifiers("mass-conservation", {
    _FA + "test_mass_conservation_today_confirmed": "confirmed",
    _FA + "test_mass_conservation_alpha_without_factor_two_refuted": "refuted",
    _FA + "test_mass_conservation_continuity_residual_refuted": "refuted",
    _FA + "test_mass_conservation_quadrature_disagrees_open": "open",
})


# ---------------------------------------------------------------------------- slope


def _march_static_stress(varphi_: float, K_: float, a: float, k: float, depth: float,
                         n_x: int = 32, n_zeta: int = 400) -> dict:
    """Solve Eq. (5) with sigma_xx = K sigma_zz below the free surface s = a sin(k x).

    In zeta = z - s(x) (x downhill, z up, compression-positive as Eq. 5 is printed):
      p_zeta - s' tau_zeta = -g cos(varphi) - tau_x,   tau_zeta - K s' p_zeta = g sin - K p_x,
    p = sigma_zz, tau = sigma_xz, p = tau = 0 at zeta = 0 (traction-free), g = 1. Marched
    downward with RK4, x-derivatives pseudo-spectral (periodic). No small-slope expansion.
    Returns the coefficient of s'(x) = a k cos(k x) in phi = -tau/p at zeta = -depth
    (Fourier projection, orthogonal to the s'' ~ sin(k x) terms) and phi at two depths.
    """
    L = 2 * math.pi / k
    xs = np.arange(n_x) * L / n_x
    kk = 2 * math.pi * np.fft.fftfreq(n_x, L / n_x)
    sx = a * k * np.cos(k * xs)
    gc, gs = math.cos(varphi_), math.sin(varphi_)
    det = 1 - K_ * sx**2

    def d_x(f):
        return np.real(np.fft.ifft(1j * kk * np.fft.fft(f)))

    def rhs(U):
        p, tau = U
        r1, r2 = -gc - d_x(tau), gs - K_ * d_x(p)
        return np.array([(r1 + sx * r2) / det, (r2 + K_ * sx * r1) / det])

    U = np.zeros((2, n_x))
    dz = -depth / n_zeta
    half = None
    for i in range(n_zeta):
        k1 = rhs(U)
        k2 = rhs(U + dz / 2 * k1)
        k3 = rhs(U + dz / 2 * k2)
        k4 = rhs(U + dz * k3)
        U = U + dz / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if i == n_zeta // 2 - 1:
            half = -U[1] / U[0]
    phi_ = -U[1] / U[0]
    coef = 2 * float(np.mean(phi_ * np.cos(k * xs))) / (a * k)
    return {"coef": coef, "phi_deep": phi_, "phi_half": half}


@dataclass(frozen=True)
class MarchRun:
    """``d phi / d h_x`` from the march at wavenumbers k and k/2 (``phi_1 - phi_0 = 1``).

    Attributes:
        varphi: the inclination.
        K: the closure ``sigma_xx = K sigma_zz``.
        coef_k: ``d phi / d h_x`` at wavenumber k.
        coef_k2: the same at k/2.
        depth_variation: the depth variation of phi at k/2.
    """

    varphi: float
    K: float
    coef_k: float
    coef_k2: float
    depth_variation: float

    @property
    def error_estimate(self) -> float:
        """The O(k^2) error estimate of ``coef_k2``: ``|coef_k2 - coef_k| / 3``."""
        return abs(self.coef_k2 - self.coef_k) / 3

    @property
    def extrapolated(self) -> float:
        """The Richardson-extrapolated coefficient (O(k^4))."""
        return self.coef_k2 + (self.coef_k2 - self.coef_k) / 3


@dataclass(frozen=True)
class SlopeMeasurement:
    """What the slope-coupling check measured.

    Attributes:
        beta: the derived beta (sympy, in K, varphi, ``phi_0``, ``phi_1``).
        beta_geometric: the purely geometric reading (tan of the local surface angle).
        phi: the derived yield ratio (planar surface, exact).
        phi_first_order: its first order in the slope.
        K_paper: the closure K for which beta is the printed one.
        phi_depth_uniform: the derived phi is free of the depth zeta.
        traction_free: the derived stresses satisfy the traction-free surface condition.
        march: a :class:`MarchRun` per ``MARCH_CASES`` (Eq. 5 marched below a curved
            surface).
    """

    beta: sp.Expr
    beta_geometric: sp.Expr
    phi: sp.Expr
    phi_first_order: sp.Expr
    K_paper: sp.Expr
    phi_depth_uniform: bool
    traction_free: bool
    march: tuple


def measure_slope_coupling() -> SlopeMeasurement:
    """Derive beta (:func:`theory.mass.slope_coupling`) and march Eq. 5 at ``MARCH_CASES``.

    Returns:
        The :class:`SlopeMeasurement`.
    """
    sc = mass.slope_coupling()
    runs = []
    for vph, K_ in MARCH_CASES:
        c1 = _march_static_stress(vph, K_, MARCH_A, MARCH_K[0], MARCH_DEPTH)["coef"]
        r2 = _march_static_stress(vph, K_, MARCH_A, MARCH_K[1], MARCH_DEPTH)
        runs.append(MarchRun(vph, K_, c1, r2["coef"],
                             float(np.max(np.abs(r2["phi_deep"] - r2["phi_half"])))))
    return SlopeMeasurement(
        sc.beta, sc.beta_geometric, sc.phi, sc.phi_first_order, sc.K_paper,
        sc.phi.free_symbols.isdisjoint({mass.zeta}), bool(sc.surface_traction.is_zero_matrix),
        tuple(runs))


def _march_rows(m: SlopeMeasurement) -> list[dict]:
    """Each march run against the derived coefficient -beta (phi_1 - phi_0)."""
    rows = []
    for r in m.march:
        pred = -float(m.beta.subs({K: r.K, varphi: r.varphi, phi0: 0, phi1: 1}))
        est = r.error_estimate
        dev, dev_rich = abs(r.coef_k2 - pred), abs(r.extrapolated - pred)
        bound = MARCH_RICH_FRACTION * est + MARCH_ROUNDOFF
        rows.append({"varphi": r.varphi, "K": r.K,
                     f"dphi/dh_x (march, k={MARCH_K[1]:g})": r.coef_k2,
                     "Richardson extrapolated": r.extrapolated, "derived": pred,
                     "printed": -1.0, "error_estimate": est, "deviation": dev,
                     "deviation_extrapolated": dev_rich, "bound": bound,
                     "ratio": dev_rich / bound,
                     "estimate_ok": dev <= MARCH_ESTIMATE_FACTOR * est,
                     "phi depth variation": r.depth_variation,
                     "depth_ok": r.depth_variation <= MARCH_DEPTH_TOL})
    return rows


def _row_ok(r: dict) -> bool:
    return r["ratio"] <= 1.0 and r["estimate_ok"] and r["depth_ok"]


def judge_slope_coupling(m: SlopeMeasurement) -> Outcome:
    """open: the derivation fails its own checks (phi depends on depth, surface not
    traction-free) or the march disagrees with it; confirmed: derived beta (K = 1) equals the
    printed 1/(phi_1 - phi_0); refined: equal only in the small-inclination limit; refuted:
    not even there. error: the largest deviation of the extrapolated march from the derived
    coefficient over its bound (tolerance 1).

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    beta_printed = mass.BETA_PRINTED
    beta_K1 = m.beta.subs(K, 1)
    rows = _march_rows(m)
    ratio = max(r["ratio"] for r in rows)
    ratios = {f"{deg} deg": {
        "bed K=1 / paper": float(sp.simplify(beta_K1 / beta_printed).subs(varphi, rad)),
        "geometric / paper": float(sp.simplify(m.beta_geometric / beta_printed)
                                   .subs(varphi, rad))}
        for deg in BETA_ANGLES_DEG for rad in (math.radians(deg),)}
    ev = {"phi (planar surface, exact)": str(m.phi), "phi first order": str(m.phi_first_order),
          "beta(K)": str(m.beta), "beta geometric": str(m.beta_geometric),
          "K for the paper's beta": str(m.K_paper), "phi depth-uniform": m.phi_depth_uniform,
          "traction-free": m.traction_free, "march": rows, "beta ratios": ratios}
    kw = dict(expected=str(beta_printed), measured=str(m.beta), error=ratio, tolerance=1.0,
              evidence=ev)
    march_txt = (f"A march of Eq. (5) below a curved surface (no slope expansion), "
                 f"Richardson-extrapolated in k, gives d phi/d h_x = -(phi_1 - phi_0) beta at "
                 f"(varphi, K) = {', '.join(f'({r.varphi:g}, {r.K:g})' for r in m.march)} "
                 f"within {ratio:.2g} of its bound ({MARCH_RICH_FRACTION:g} of its O(k^2) "
                 f"error estimate + {MARCH_ROUNDOFF:g}; error = the largest such ratio, "
                 "tolerance 1)")
    if not (m.phi_depth_uniform and m.traction_free):
        return Outcome("open", note=(
            f"The derivation fails its own checks (phi depth-uniform: {m.phi_depth_uniform}, "
            f"traction-free surface: {m.traction_free}); the claim is not judged."), **kw)
    if not all(_row_ok(r) for r in rows):
        bad = [(r["varphi"], r["K"]) for r in rows if not _row_ok(r)]
        return Outcome("open", note=(
            f"The march of Eq. (5) disagrees with the derived beta = {m.beta} at (varphi, K) "
            f"= {bad} (largest deviation {ratio:.2g} times its bound; see evidence for the "
            "error estimates and the depth variation): one of the two computations is "
            "wrong; the claim is not judged."), **kw)
    if _same(beta_K1, beta_printed):
        return Outcome("confirmed", note=(
            f"Derived beta = {m.beta}: for K = 1 it is the printed 1/(phi_1 - phi_0) at every "
            f"inclination. {march_txt}."), **kw)
    if sp.limit(beta_K1 - beta_printed, varphi, 0) != 0:
        return Outcome("refuted", note=(
            f"Derived beta = {m.beta} (K = 1: {beta_K1}) does not reduce to the printed "
            f"1/(phi_1 - phi_0) even as varphi -> 0. {march_txt}."), **kw)
    note = (
        "Derived: with the closure sigma_xx = K sigma_zz, Eq. (5) below a free surface of "
        f"slope h_x = m (flat bed, h_xx dropped, traction-free) gives a depth-uniform phi = "
        f"{m.phi} = {m.phi_first_order} + O(m^2), so beta = {m.beta}. The printed "
        "beta = 1/(phi_1 - phi_0) is its limit varphi -> 0 for an isotropic normal stress "
        f"K = 1 (at every inclination only for K = {m.K_paper}); K = 1 gives "
        "beta / printed = "
        + ", ".join(f"{v['bed K=1 / paper']:.3f} at {k}" for k, v in ratios.items())
        + f"; the purely geometric reading (tan of the local surface angle) gives beta = "
        f"{m.beta_geometric}, i.e. "
        + ", ".join(f"{v['geometric / paper']:.3f}" for v in ratios.values())
        + f" times the printed value at the same angles. {march_txt}.")
    return Outcome("refined", note=note, holds=f"as beta = {m.beta} for a closure sigma_xx = K "
                   "sigma_zz; the printed 1/(phi_1 - phi_0) is its small-angle K = 1 limit",
                   **kw)


@claim(
    "slope-coupling", "text after Eq. (13)",
    "Taking into account that variations in h also change the local surface slope, "
    "delta = delta_0 - beta h_x with beta = 1/(phi_1 - phi_0).",
    "symbolic",
)
def check_slope_coupling() -> Outcome:
    """Check the claim ``slope-coupling``: judge what is measured.

    The judge is :func:`judge_slope_coupling`, the measurement :func:`measure_slope_coupling`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_slope_coupling(measure_slope_coupling())


falsifiers("slope-coupling", {
    _FA + "test_slope_coupling_today_refined": "refined",
    _FA + "test_slope_coupling_isotropic_closure_exact_confirmed": "confirmed",
    _FA + "test_slope_coupling_wrong_small_angle_limit_refuted": "refuted",
    _FA + "test_slope_coupling_march_disagrees_open": "open",
    _FA + "test_slope_coupling_depth_dependent_phi_open": "open",
})
