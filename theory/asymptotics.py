"""Asymptotics of h(rho_0; delta) and of h_s(delta) (the text after Eq. 8), derived with sympy.

Two limits of the paper:

* delta -> infinity (in fact any delta > 1): the critical solution is
  ``rho = 1 - a cos(k z)`` with small ``a = 1 - rho_0`` and ``k = sqrt(delta - 1)``; Eq. 8
  expands as ``h = h_c + h_1 a + h_2 a^2 + ...`` (:func:`small_amplitude_coefficients`). The
  sign of h_1 changes at delta = 2 (:func:`supercritical_delta`), where h_s reaches h_c of
  Eq. 7, and ``h_c - h_s ~ C (2 - delta)^2`` (:func:`hs_near_two_coefficient`).
* delta -> 1/2: the paper's ``h_s = -sqrt(2) log(delta - 1/2) + const``; matched asymptotics
  (:func:`near_half_derivation`) give the constant ``sqrt(2) log 12``
  (:func:`hs_near_half_constant`) and the next term (:func:`hs_near_half_next_term`),
  evaluated by :func:`hs_near_half`.

The steps of both derivations are described in the how-to page on the methods of
:mod:`theory`.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .model import first_integral_G
from .symbols import delta, rho

# ------------------------------------------------------------------ small amplitude (delta > 1)


def _arcsine_moment(term: sp.Expr, s: sp.Symbol) -> sp.Expr:
    """int_0^1 term(s) ds / sqrt(1 - s^2) for term = c s^n or c (1 + s)^(-m).

    With s = sin(theta) and then t = tan(theta/2) both become rational integrals, which
    sympy does exactly and fast: 1 + sin(theta) = (1 + t)^2/(1 + t^2), d theta = 2 dt/(1 + t^2).
    """
    coef, dep = term.as_independent(s, as_Add=False)
    t = sp.Symbol("t", positive=True)
    sin_t, dth = 2 * t / (1 + t**2), 2 / (1 + t**2)
    integrand = sp.cancel(dep.subs(s, sin_t) * dth)
    return coef * sp.integrate(integrand, (t, 0, 1))


@lru_cache(maxsize=4)
def small_amplitude_coefficients(order: int = 2) -> tuple[sp.Expr, ...]:
    """Coefficients h_k(delta) of ``h(rho_0) = sum_k h_k (1 - rho_0)^k``, k = 0..order (delta > 1).

    With ``y = 1 - rho``, ``a = 1 - rho_0`` and ``y = a s``, Eq. 8 becomes
    ``int_0^1 ds / sqrt((1 - s^2) Q(s; a))`` with Q regular at a = 0; ``1/sqrt(Q)`` is expanded
    in a and each coefficient integrated against ``ds/sqrt(1 - s^2)`` after partial fractions.

    Args:
        order: the highest power of ``1 - rho_0`` kept.

    Returns:
        The tuple ``(h_0, ..., h_order)`` of sympy expressions in delta (h_0 is h_c of Eq. 7).
    """
    y, a, s, k = sp.symbols("y a s k", positive=True)
    G = first_integral_G(rho).subs(delta, 1 + k**2)  # k = sqrt(delta - 1) > 0
    Gy = G.subs(rho, 1 - y)
    core = sp.factor(sp.cancel((Gy - Gy.subs(y, a)).subs(y, a * s) / (a**2 * (1 - s**2))))
    series = sp.series(1 / sp.sqrt(core), a, 0, order + 1).removeO()
    out = []
    for j in range(order + 1):
        terms = sp.Add.make_args(sp.apart(sp.factor(series.coeff(a, j)), s))
        hj = sp.Add(*[_arcsine_moment(term, s) for term in terms])
        out.append(sp.simplify(sp.factor(hj).subs(k, sp.sqrt(delta - 1))))
    return tuple(out)


@lru_cache(maxsize=1)
def supercritical_delta() -> sp.Expr:
    """The delta at which h_1 changes sign (the bifurcation from rho = 1 turns supercritical).

    Returns:
        The root above 1 of ``h_1(delta) = 0`` (sympy; it is 2).

    Raises:
        RuntimeError: if there is not exactly one such root.
    """
    h1 = small_amplitude_coefficients(1)[1]
    roots = [r for r in sp.solve(sp.Eq(h1, 0), delta) if r.is_real and r > 1]
    if len(roots) != 1:
        raise RuntimeError(f"expected one root of h_1(delta) = 0 above 1, got {roots}")
    return roots[0]


@lru_cache(maxsize=1)
def hs_near_two_coefficient() -> sp.Expr:
    """C in ``h_c - h_s = C (2 - delta)^2 + O((2 - delta)^3)``, from the minimum of the expansion.

    Returns:
        C as an exact sympy number (``16/(27 pi)``).
    """
    h0, h1, h2 = small_amplitude_coefficients(2)
    a = sp.Symbol("a", positive=True)
    a_star = sp.solve(sp.diff(h1 * a + h2 * a**2, a), a)[0]
    gap = -(h1 * a_star + h2 * a_star**2)  # h_c - h_s at this order
    d2 = supercritical_delta()
    return sp.nsimplify(sp.simplify(sp.limit(gap / (delta - d2) ** 2, delta, d2)), [sp.pi])


# ------------------------------------------------------------------ delta -> 1/2


@lru_cache(maxsize=1)
def near_half_derivation() -> dict[str, sp.Expr]:
    """Every step of the delta -> 1/2 matched asymptotics, as sympy expressions.

    Returns:
        A dict with the keys ``F`` (G at delta = 1/2, factored), ``G1`` (G(1) in eps),
        ``rate0`` and ``rate1`` (1/sqrt of the saddles' curvature G''/2 at delta = 1/2),
        ``C_mid`` (the finite part ``int_0^{1/4} (1/sqrt(1-4w) - 1)/w dw``), ``corr_J`` and
        ``corr_K`` (its O(b) corrections), ``J`` and ``K`` (the two halves, expanded in c and s
        to O(sqrt)), ``h_cs`` (``J + K``), ``c_star`` and ``s_star`` (the minimiser at fixed
        ``c + s = G(1)``), ``h_s`` (the two-term asymptote), ``constant``, ``next`` and ``eps``
        (the symbol ``eps = delta - 1/2``).

    Raises:
        RuntimeError: if a step of the derivation does not hold.
    """
    eps, w, b, W, c, sv = sp.symbols("epsilon w b W c s", positive=True)
    G = first_integral_G(rho)
    half = sp.Rational(1, 2)
    F = sp.factor(G.subs(delta, half))
    G1 = sp.factor(G.subs(rho, 1).subs(delta, eps + half))
    # the two saddles have the same curvature at delta = 1/2: G = F ~ rho^2/2 and ~ (1-rho)^2/2
    rate0 = 1 / sp.sqrt(sp.diff(F, rho, 2).subs(rho, 0) / 2)
    rate1 = 1 / sp.sqrt(sp.diff(F, rho, 2).subs(rho, 1) / 2)
    # w = rho(1 - rho) maps each half of (0, 1) onto (0, 1/4): d rho = dw / sqrt(1 - 4w), F = w^2/2
    if sp.simplify(F - (rho * (1 - rho)) ** 2 / 2) != 0:
        raise RuntimeError("F is not (rho(1-rho))^2/2: the w-substitution does not apply")
    phi = 1 / sp.sqrt(1 - 4 * w) - 1  # = 2w + O(w^2)
    C_mid = sp.simplify(sp.integrate(phi / w, (w, 0, sp.Rational(1, 4))))
    phi1 = sp.series(phi, w, 0, 2).removeO().coeff(w, 1)
    # O(b) corrections of the finite part: phi ~ phi1 w near w = 0 where b matters
    #   J: int_b^W phi1 w (1/sqrt(w^2-b^2) - 1/w) dw - int_0^b phi1 dw
    #   K: int_0^W phi1 w (1/sqrt(w^2+b^2) - 1/w) dw
    corr_J = sp.limit(sp.integrate(phi1 * w / sp.sqrt(w**2 - b**2), (w, b, W))
                      - phi1 * (W - b) - phi1 * b, W, sp.oo)
    corr_K = sp.limit(sp.integrate(phi1 * w / sp.sqrt(w**2 + b**2), (w, 0, W)) - phi1 * W,
                      W, sp.oo)
    # leading parts: int dw / sqrt(w^2 -/+ b^2) up to w = 1/4, expanded for small b
    # acosh(1/4b) = log(1/2b) + log((1 + sqrt(1 - 16b^2))/2), and likewise asinh with +16b^2
    lead_J = sp.log(1 / (2 * b)) + sp.series(sp.log((1 + sp.sqrt(1 - 16 * b**2)) / 2), b, 0, 2)
    lead_K = sp.log(1 / (2 * b)) + sp.series(sp.log((1 + sp.sqrt(1 + 16 * b**2)) / 2), b, 0, 2)
    lead_J, lead_K = lead_J.removeO(), lead_K.removeO()
    for lead_, exact in ((lead_J, sp.acosh(1 / (4 * b))), (lead_K, sp.asinh(1 / (4 * b)))):
        if abs(float((lead_ - exact).subs(b, sp.Rational(1, 1000)))) > 1e-5:
            raise RuntimeError("small-b form of acosh/asinh is wrong")
    # F - c = (w^2 - 2c)/2, F + s = (w^2 + 2s)/2: b = sqrt(2c), sqrt(2s); prefactor sqrt(2)
    J = sp.expand(sp.sqrt(2) * (lead_J + C_mid + corr_J).subs(b, sp.sqrt(2 * c)))
    K = sp.expand(sp.sqrt(2) * (lead_K + C_mid + corr_K).subs(b, sp.sqrt(2 * sv)))
    h_cs = sp.expand(sp.expand_log(J + K, force=True))
    # leading-order minimiser at fixed c + s = G(1): only the logarithms matter
    lead = sp.Add(*[t for t in sp.Add.make_args(h_cs)
                    if not (t.has(sp.sqrt(c)) or t.has(sp.sqrt(sv)))])
    c_star = sp.solve(sp.Eq(sp.diff(lead.subs(sv, G1 - c), c), 0), c)
    c_star = [r for r in c_star if r.is_positive][0]
    s_star = sp.simplify(G1 - c_star)
    h_s = sp.expand(sp.expand_log(h_cs.subs({c: c_star, sv: s_star}), force=True))
    h_s = sp.collect(sp.simplify(h_s), sp.log(eps))
    constant = _constant_of(h_s, eps)
    return {"F": F, "G1": G1, "rate0": rate0, "rate1": rate1, "C_mid": C_mid,
            "corr_J": corr_J, "corr_K": corr_K, "J": J, "K": K, "h_cs": h_cs,
            "c_star": c_star, "s_star": s_star, "h_s": h_s, "constant": sp.simplify(constant),
            "next": sp.simplify(h_s - _log_and_constant(h_s, eps)), "eps": eps}


def _constant_of(expr: sp.Expr, eps: sp.Symbol) -> sp.Expr:
    return sp.simplify(sp.limit(expr + sp.sqrt(2) * sp.log(eps), eps, 0))


def _log_and_constant(expr: sp.Expr, eps: sp.Symbol) -> sp.Expr:
    return -sp.sqrt(2) * sp.log(eps) + _constant_of(expr, eps)


def hs_near_half_constant() -> sp.Expr:
    """The constant of ``h_s = -sqrt(2) log(delta - 1/2) + const``.

    Returns:
        The derived constant, ``sqrt(2) log 12`` (sympy).
    """
    return near_half_derivation()["constant"]


def hs_near_half_next_term() -> sp.Expr:
    """The next term of the delta -> 1/2 expansion of h_s.

    Returns:
        A sympy expression in ``eps = delta - 1/2`` (``-4 sqrt(eps/6)``).
    """
    return near_half_derivation()["next"]


def hs_near_half(delta_: float, terms: int = 2) -> float:
    """Asymptotic h_s for delta -> 1/2.

    Args:
        delta_: delta > 1/2; may be an mpmath number, so that ``delta - 1/2 = 1e-12`` is not
            lost to rounding.
        terms: 1 for the logarithm and the constant, 2 to add the square-root term.

    Returns:
        The asymptote as a float.

    Raises:
        ValueError: for delta <= 1/2 or ``terms`` other than 1 or 2.
    """
    import math

    import mpmath as mp

    with mp.workdps(40):  # an mpf delta close to 1/2 keeps its digits in eps
        eps = float(mp.mpf(delta_) - mp.mpf(1) / 2)
    if not math.isfinite(eps) or eps <= 0:
        raise ValueError(f"the delta -> 1/2 asymptote needs delta > 1/2, got {delta_!r}")
    if terms not in (1, 2):
        raise ValueError(f"terms must be 1 or 2, got {terms!r}")
    d = near_half_derivation()
    val = -math.sqrt(2) * math.log(eps) + float(d["constant"])
    if terms == 2:
        val += float(d["next"].subs(d["eps"], eps))
    return val


__all__ = [
    "hs_near_half",
    "hs_near_half_constant",
    "hs_near_half_next_term",
    "hs_near_two_coefficient",
    "near_half_derivation",
    "small_amplitude_coefficients",
    "supercritical_delta",
]
