"""Stationary chute profiles of Eq. 4 and the existence limit h_s of the flowing state (Eq. 8).

A stationary layer obeys ``rho'' + f(rho) = 0`` on -h < z < 0 with ``rho_z(0) = 0`` (free
surface) and ``rho(-h) = 1`` (rough bed). The first integral
(:func:`theory.model.first_integral_G`) gives ``rho_z^2 = G(rho) - G(rho_0)``, so a monotone
profile from rho_0 at the surface to 1 at the bed has depth
``h(rho_0; delta) = int_{rho_0}^1 d rho / sqrt(G(rho) - G(rho_0))`` (:func:`h_of_rho0`,
:func:`dh_drho0`), and ``h_s(delta)`` is its minimum over the admissible rho_0
(:func:`admissible_rho0`, :func:`existence_limit`).

Exact substitutions (:func:`derived`) make every piece of the integral smooth and bounded. The
float path uses fixed Gauss-Legendre nodes and complex-step slopes; the mpmath path uses
tanh-sinh quadrature at any working precision. The profiles themselves
(:func:`profile`, :func:`stationary_rho0`) are Chebyshev antiderivatives of the same
integrands, inverted by Newton's method.

Classes: :class:`ExistenceLimit`, :class:`StationaryProfile`. The substitutions and the global
minimisation are described in the how-to page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mpmath as mp
import numpy as np
import sympy as sp

from .model import first_integral_G
from .symbols import delta, rho, rho0

# ---------------------------------------------------------------------------- derivation


@lru_cache(maxsize=1)
def derived() -> dict[str, sp.Expr]:
    """The symbolic ingredients of Eq. 8, each derived from G of :mod:`theory.model`.

    Returns:
        A dict (cached) with ``G`` (G(rho), with ``rho_z^2 = G(rho) - G(rho_0)``), ``P``
        (``(G(rho) - G(rho_0)) / (rho^2 - rho_0^2)``, cancelled to a rational function), ``P_a``
        (the same in ``y = 1 - rho``, ``a = 1 - rho_0``), ``R`` (``(G(1 - y) - G(1)) / y^2``, a
        polynomial since ``G'(1) = 0``), ``s`` (``G(1) - G(rho_0)`` in ``eps = delta - 1/2``),
        ``rho_1`` (the upper end of the admissible rho_0 for 1/2 < delta < 1, ``G(rho_1) = G(1)``),
        ``Q`` (``(G(1 - a sn) - G(1 - a)) / (a^2 (1 - sn^2))`` in ``sn = sin(theta)``, regular at
        a = 0) and the symbols ``y``, ``a``, ``eps``, ``sn``.
    """
    y, a, eps, sn = sp.symbols("y a epsilon sn")
    G = first_integral_G(rho)
    G0 = first_integral_G(rho0)
    P = sp.cancel((G - G0) / (rho**2 - rho0**2))
    P_a = sp.cancel(P.subs({rho: 1 - y, rho0: 1 - a}))
    R = sp.expand(sp.cancel((G.subs(rho, 1 - y) - G.subs(rho, 1)) / y**2))
    # G(rho) - G(1) = (1 - rho)^2 q(rho) / 6: the other root of q in (0, delta) bounds rho_0
    q = sp.cancel((G - G.subs(rho, 1)) / (1 - rho) ** 2)
    roots = sp.solve(sp.Eq(q, 0), rho)
    # the admissible bound is the root that vanishes at delta = 1/2 and reaches 1 at delta = 1
    rho_1 = next(r for r in roots if sp.simplify(r.subs(delta, sp.Rational(1, 2))) == 0
                 and sp.simplify(r.subs(delta, 1) - 1) == 0)
    s = sp.factor(sp.expand((G.subs(rho, 1) - G0).subs(delta, eps + sp.Rational(1, 2))))
    # written in eps = delta - 1/2 so that rho_1 -> 0 as delta -> 1/2 without cancellation
    rho_1 = sp.factor(sp.expand(rho_1.subs(delta, eps + sp.Rational(1, 2))), deep=True)
    Gy = G.subs(rho, 1 - y)
    Q = sp.cancel((Gy.subs(y, a * sn) - Gy.subs(y, a)) / (a**2 * (1 - sn**2)))
    # collected in a with factored coefficients: Q(sn; 0) = delta - 1 and the slope's
    # coefficient (proportional to 2 - delta) are evaluated without cancellation
    Q = sp.Add(*[a**k * sp.factor(sp.cancel(c / (1 + sn))) for k, c in enumerate(reversed(
        sp.Poly(sp.cancel(Q * (1 + sn)), a).all_coeffs()))])
    return {"G": G, "P": P, "P_a": P_a, "R": R, "s": s, "rho_1": rho_1, "Q": Q,
            "y": y, "a": a, "eps": eps, "sn": sn}


@lru_cache(maxsize=2)
def _lambdified(backend: str) -> dict:
    d = derived()
    mod = "numpy" if backend == "numpy" else "mpmath"
    return {
        "P": sp.lambdify((rho, rho0, delta), d["P"], mod),
        "P_a": sp.lambdify((d["y"], d["a"], delta), d["P_a"], mod),
        "R": sp.lambdify((d["y"], delta), d["R"], mod),
        "s": sp.lambdify((rho0, d["eps"]), d["s"], mod),
        "rho_1": sp.lambdify(d["eps"], d["rho_1"], mod),
        "Q": sp.lambdify((d["sn"], d["a"], _E1, _E2), _q_split(), mod),
    }


_E1, _E2 = sp.symbols("e_1 e_2")  # delta - 1 and 2 - delta, passed as numbers


@lru_cache(maxsize=1)
def _q_split() -> sp.Expr:
    """Q of :func:`derived` with delta - 1 = e_1 and delta - 2 = -e_2 as separate inputs, so
    that Q(sn; 0) = e_1 and the order-a coefficient come without cancellation near delta = 1
    and delta = 2 (Q is a sum of a^k times factored coefficients)."""
    d = derived()
    a, sn = d["a"], d["sn"]
    coeffs = reversed(sp.Poly(sp.cancel(d["Q"] * (1 + sn)), a).all_coeffs())
    out = sp.Add(*[a**k * sp.factor(sp.cancel(c / (1 + sn))).xreplace(
        {delta - 1: _E1, delta - 2: -_E2}) for k, c in enumerate(coeffs)])
    if out.has(delta) or sp.simplify(out.subs({_E1: delta - 1, _E2: 2 - delta}) - d["Q"]) != 0:
        raise RuntimeError(f"Q could not be written in delta - 1 and 2 - delta: {out}")
    return out


# ---------------------------------------------------------------------------- validation


def _check_delta(delta_: float) -> float:
    try:
        d = float(delta_)
    except (TypeError, ValueError):
        raise ValueError(f"delta must be a real number, got {delta_!r}") from None
    if not math.isfinite(d):
        raise ValueError(f"delta must be finite, got {delta_!r}")
    if d <= 0.5:
        raise ValueError(
            f"no flowing stationary state exists for delta <= 1/2 (got delta = {delta_!r}): "
            "h_s(delta) is defined for delta > 1/2, and h_s -> infinity as delta -> 1/2"
        )
    return d


def admissible_rho0(delta_: float) -> tuple[float, float]:
    """Open interval of surface values rho_0 that give a monotone profile rho_0 -> 1 (Eq. 8).

    For 1/2 < delta < 1 it is ``(0, rho_1(delta))``, rho_1 the turning point of the orbit
    through the saddle rho = 1 (h -> infinity at both ends); for delta >= 1 it is (0, 1), and
    h -> h_c as rho_0 -> 1.

    Args:
        delta_: the control parameter (> 1/2).

    Returns:
        ``(lo, hi)`` as floats.

    Raises:
        ValueError: for delta <= 1/2 or a non-finite delta.
    """
    d = _check_delta(delta_)
    return (0.0, float(_lambdified("numpy")["rho_1"](d - 0.5)) if d < 1 else 1.0)


def _check_rho0(rho0_, delta_: float) -> np.ndarray:
    r = np.asarray(rho0_, dtype=float)
    lo, hi = admissible_rho0(delta_)
    bad = ~((r > lo) & (r < hi))
    if np.any(bad):
        raise ValueError(
            f"rho_0 = {r[bad].ravel()[:3]} is outside the admissible range ({lo:.15g}, {hi:.15g}) "
            f"for delta = {delta_}: there the profile does not reach rho = 1 monotonically"
        )
    return r


# ---------------------------------------------------------------------------- float path

_GL_NODES = 40  # per panel: 32 already give 1e-15 (convergence study in tests/test_stationary.py)
# The integrands vary on an O(1) scale in u (and v); a piece longer than _PANEL (rho_0 -> 0 or a
# near-saddle passage, length ~ log(1/gap)) is split into panels so the rule stays converged.
_PANEL = 4.0
# theta form for a = 1 - rho_0 below this (delta >= 1); above it Q(sn; a) comes close to 0 at
# sn = 1 (Q(1; 1) = 0: rho_0 -> 0 is the saddle) and the cosh form is the smooth one
_THETA_MAX_A = 0.5


@lru_cache(maxsize=64)
def _gauss_legendre(n: int, panels: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on [0, 1] with equal panels."""
    x, w = np.polynomial.legendre.leggauss(n)
    k = np.arange(panels)[:, None]
    return ((k + (x + 1) / 2) / panels).ravel(), np.tile(w / (2 * panels), panels)


def _rule(length, n: int) -> tuple[np.ndarray, np.ndarray]:
    panels = max(1, math.ceil(float(np.max(np.abs(length))) / _PANEL))
    return _gauss_legendre(n, panels)


def _acosh_ratio(num_minus_den, den):
    """arccosh(1 + t) with t = (num - den)/den, accurate for small t (and complex-safe)."""
    t = num_minus_den / den
    return np.log1p(t + np.sqrt(t * (t + 2)))


def _h_theta_numpy(a, d: float, n: int = _GL_NODES):
    """h in the theta form, 1 - rho = a sin(theta), for an array of a = 1 - rho_0 in
    [0, _THETA_MAX_A] (real or complex); a = 0 gives the end point h(1^-) (delta > 1)."""
    a = np.asarray(a)[..., None]
    x, w = _gauss_legendre(n)
    sn = np.sin(0.5 * np.pi * x)
    Q = _lambdified("numpy")["Q"](sn, a, d - 1.0, 2.0 - d)
    return 0.5 * np.pi * np.sum(w / np.sqrt(Q), axis=-1)


def _h_cosh_numpy(r0, d: float, n: int = _GL_NODES):
    """h by the cosh (and, for delta < 1, sinh) substitution, for an array of rho_0. Points
    are evaluated in groups with the same number of panels, so each gets the rule its own
    piece lengths need (and a scan is not slowed to the panels of its longest piece)."""
    r0 = np.asarray(r0)
    if r0.ndim == 0 or r0.size == 1:
        return _h_cosh_block(r0, d, n)
    top = 1.0 if d >= 1 else d
    length = np.abs(_acosh_ratio(top - np.real(r0), np.real(r0)))
    if d < 1:
        f = _lambdified("numpy")
        amp = np.sqrt(f["s"](np.real(r0), d - 0.5) / (1 - d))
        length = np.maximum(length, np.abs(np.arcsinh((1 - d) / amp)))
    panels = np.maximum(1, np.ceil(length / _PANEL)).astype(int)
    if np.all(panels == panels.flat[0]):
        return _h_cosh_block(r0, d, n)
    out = np.empty(r0.shape, dtype=np.result_type(r0, float))
    for p in np.unique(panels):
        sel = panels == p
        out[sel] = _h_cosh_block(r0[sel], d, n)
    return out


def _h_cosh_block(r0, d: float, n: int = _GL_NODES):
    """:func:`_h_cosh_numpy` for one group (the panels set by its longest piece)."""
    f = _lambdified("numpy")
    r0 = np.asarray(r0)[..., None]
    top = 1.0 if d >= 1 else d  # the lower piece runs from rho_0 to `top`
    U = _acosh_ratio(top - r0, r0)
    x, w = _rule(U, n)
    rho_ = r0 * np.cosh(x * U)
    h = np.sum(w / np.sqrt(f["P"](rho_, r0, d)), axis=-1) * U[..., 0]
    if d < 1:  # upper piece across the saddle rho = 1
        R0 = 1 - d
        s = f["s"](r0, d - 0.5)
        amp = np.sqrt(s / R0)
        Vmax = np.arcsinh((1 - d) / amp)
        x, w = _rule(Vmax, n)
        v = Vmax * x
        y_ = amp * np.sinh(v)
        h = h + np.sum(w * np.cosh(v) / np.sqrt(R0 + f["R"](y_, d) * np.sinh(v) ** 2),
                       axis=-1) * Vmax[..., 0]
    return h


def _h_numpy(r0, d: float, n: int = _GL_NODES):
    """h(rho_0; delta) for an array of rho_0 (real or complex, for complex-step derivatives)."""
    r0 = np.asarray(r0)
    if d < 1:
        return _h_cosh_numpy(r0, d, n)
    a = 1 - r0  # exact (Sterbenz) for rho_0 in [1/2, 1]
    theta = np.real(a) < _THETA_MAX_A
    if theta.all():
        return _h_theta_numpy(a, d, n)
    if not theta.any():
        return _h_cosh_numpy(r0, d, n)
    out = np.empty(r0.shape, dtype=np.result_type(r0, float))
    out[theta] = _h_theta_numpy(a[theta], d, n)
    out[~theta] = _h_cosh_numpy(r0[~theta], d, n)
    return out


def _h_of_t(t, d: float):
    """h in the scan coordinate t: rho_0 for delta < 1, a = 1 - rho_0 for delta >= 1 (so that a
    minimiser or end point near rho_0 = 1 keeps its relative digits)."""
    t = np.asarray(t)
    if d < 1:
        return _h_cosh_numpy(t, d)
    theta = np.real(t) < _THETA_MAX_A
    out = np.empty(t.shape, dtype=np.result_type(t, float))
    if theta.any():
        out[theta] = _h_theta_numpy(t[theta], d)
    if not theta.all():
        out[~theta] = _h_cosh_numpy(1 - t[~theta], d)
    return out


_TAU = 1e-30  # complex step: h(t + i tau) = h + i tau h' + O(tau^2), exact to round-off


def _h_dh_t(t, d: float) -> tuple[np.ndarray, np.ndarray]:
    """h and d h / d t in one pass by the complex step."""
    hc = _h_of_t(np.asarray(t, dtype=complex) + 1j * _TAU, d)
    return np.real(hc), np.imag(hc) / _TAU


def _h_dh_numpy(r0, d: float) -> tuple[np.ndarray, np.ndarray]:
    """h and d h / d rho_0 by the complex step (both exact to round-off)."""
    hc = _h_numpy(np.asarray(r0, dtype=complex) + 1j * _TAU, d)
    return np.real(hc), np.imag(hc) / _TAU


def _dh_numpy(r0, d: float) -> np.ndarray:
    return _h_dh_numpy(r0, d)[1]


# ---------------------------------------------------------------------------- mpmath path


def _mp_pieces(d, t, coord: str):
    """The smooth integrals of Eq. (8) at the point t of coordinate ``coord`` ("rho0" or "a"),
    as (integrand(x, t), upper_limit(t)) pairs; t may be complex (complex step)."""
    f = _lambdified("mpmath")
    one = mp.mpf(1)
    R0 = one - d
    if coord == "a" and d < 1:
        raise ValueError("the a = 1 - rho_0 coordinate is for delta >= 1")
    if d >= 1 and mp.re(t if coord == "a" else one - t) < _THETA_MAX_A:
        def a_of(t_):
            return t_ if coord == "a" else one - t_

        e1, e2 = d - one, 2 - d
        return [(lambda x, t_: 1 / mp.sqrt(f["Q"](mp.sin(x), a_of(t_), e1, e2)),
                 lambda t_: mp.pi / 2)]

    def r_of(t_):
        return t_ if coord == "rho0" else one - t_

    top = one if d >= 1 else d

    def lower(u, t_):
        r0 = r_of(t_)
        return 1 / mp.sqrt(f["P"](r0 * mp.cosh(u), r0, d))

    def amp(t_):
        return mp.sqrt(f["s"](r_of(t_), d - one / 2) / R0)

    def upper(v, t_):
        return mp.cosh(v) / mp.sqrt(R0 + f["R"](amp(t_) * mp.sinh(v), d) * mp.sinh(v) ** 2)

    pieces = [(lower, lambda t_: mp.acosh(top / r_of(t_)))]
    if d < 1:
        pieces.append((upper, lambda t_: mp.asinh((one - d) / amp(t_))))
    return pieces


def _cstep(fn, t):
    """d fn / d t by the complex step at the working precision (exact to round-off)."""
    tau = mp.mpf(10) ** (-2 * mp.mp.dps)
    return mp.im(fn(mp.mpc(t, tau))) / tau


def _h_mp_t(t, d, coord: str = "rho0"):
    """h at t with mpmath tanh-sinh quadrature at the current working precision."""
    return mp.fsum(mp.quad(lambda x, F=F: F(x, t), [0, L(t)])
                   for F, L in _mp_pieces(d, t, coord))


def _dh_mp_t(t, d, coord: str = "rho0"):
    """d h / d t by Leibniz' rule, each derivative by the complex step pointwise."""
    total = mp.mpf(0)
    for F, L in _mp_pieces(d, t, coord):
        Lr = L(t)
        total += F(Lr, t) * _cstep(L, t)
        total += mp.quad(lambda x, F=F: _cstep(lambda r: F(x, r), t), [0, Lr])
    return total


def _h_mpmath(r0, d):
    """h(rho_0; delta) with mpmath tanh-sinh quadrature at the current working precision."""
    return _h_mp_t(r0, d, "rho0")


def _dh_mpmath(r0, d):
    """d h / d rho_0 at the current working precision."""
    return _dh_mp_t(r0, d, "rho0")


# ---------------------------------------------------------------------------- public API


def h_of_rho0(rho0_, delta_: float, digits: int | None = None):
    """Depth h(rho_0; delta) of the stationary profile with surface value rho_0 (Eq. 8).

    Args:
        rho0_: the surface value rho(0), inside :func:`admissible_rho0`; an array on the float
            path.
        delta_: the control parameter (> 1/2).
        digits: None for the float path (vectorised, relative accuracy about 1e-13), or the
            number of significant digits of an mpmath evaluation (scalar).

    Returns:
        h as a float or an array (float path), or an mpmath number.

    Raises:
        ValueError: for a delta, rho_0 or digits out of range.
    """
    d = _check_delta(delta_)
    if digits is None:
        r = _check_rho0(rho0_, d)
        out = _h_numpy(r, d)
        return float(out) if out.ndim == 0 else out
    _check_digits(digits)
    _check_rho0(float(mp.mpf(rho0_)), d)
    with mp.workdps(digits + 15):
        val = _h_mpmath(mp.mpf(rho0_), mp.mpf(delta_))
    with mp.workdps(digits):
        return +val


def dh_drho0(rho0_, delta_: float) -> np.ndarray | float:
    """Slope ``d h / d rho_0`` of Eq. 8 (complex step, float path).

    Args:
        rho0_: the surface value(s), inside :func:`admissible_rho0`.
        delta_: the control parameter (> 1/2).

    Returns:
        The slope, a float or an array.
    """
    d = _check_delta(delta_)
    out = _dh_numpy(_check_rho0(rho0_, d), d)
    return float(out) if np.ndim(out) == 0 else out


def _check_digits(digits: int) -> None:
    if not isinstance(digits, int | np.integer) or digits < 1 or digits > 1000:
        raise ValueError(f"digits must be an integer in [1, 1000], got {digits!r}")


@dataclass(frozen=True)
class ExistenceLimit:
    """Result of :func:`existence_limit`.

    Attributes:
        delta: the control parameter.
        h_s: the minimum over rho_0 of Eq. 8: below it only rho = 1 is stationary.
        rho0: the minimising surface value (1.0 when ``supercritical``).
        h_c: the neutral curve of Eq. 7 at the same delta (inf for delta <= 1), from
            :func:`theory.chute_stability.neutral_curve`.
        supercritical: True when the minimum sits at the end point rho_0 -> 1: h(rho_0)
            decreases all the way into it, so h_s = h(1^-), the depth of the infinitesimal mode,
            and the flowing branch bifurcates from rho = 1 there.
        digits: None for the float path, else the number of significant digits of mpmath.
        method: the quadrature used.
        local_minima: the number of local minima of h(rho_0) the global scan found (the end point
            counted when it is one).
        h_end: h(1^-), Eq. 8 at the end point rho_0 -> 1 by the theta form (inf for delta <= 1,
            where h diverges there).
    """

    delta: float
    h_s: float | mp.mpf
    rho0: float | mp.mpf
    h_c: float
    supercritical: bool
    digits: int | None
    method: str
    local_minima: int = 1
    h_end: float = math.inf


def _scan_grid(d: float) -> np.ndarray:
    """Scan points t (rho_0 for delta < 1, a = 1 - rho_0 for delta >= 1) over the whole
    admissible range: clustered geometrically at both ends (down to 1e-8 of the span, where
    h(t) is within ~1e-8 relative of its end value or diverges like log t) and uniform (0.1
    of the span apart) in between; for delta > 1 the end point a = 0 itself (rho_0 -> 1,
    finite h) is included."""
    g = np.geomspace(1e-8, 0.5, 16)  # ratio 3.4 between neighbours
    inner = np.linspace(0.1, 0.9, 9)  # the middle, where the geometric points are 0.35 apart
    lo, hi = (0.0, admissible_rho0(d)[1]) if d < 1 else (0.0, 1.0)
    span = hi - lo
    t = np.unique(np.concatenate([lo + span * g, hi - span * g, lo + span * inner]))
    return np.concatenate([[0.0], t]) if d > 1 else t


def _secant_root(fn, a: float, b: float, sa: float, sb: float) -> tuple[float, float, float]:
    """Root of the slope on [a, b] (sa < 0 <= sb): safeguarded secant kept in the bracket.
    fn(t) -> (h, slope). Returns (t, h(t), slope(t))."""
    x0, s0, x1, s1 = a, sa, b, sb
    hv, r, sr = math.nan, b, sb
    for _ in range(80):
        r = x1 - s1 * (x1 - x0) / (s1 - s0) if s1 != s0 else 0.5 * (a + b)
        if not a < r < b:
            r = 0.5 * (a + b)
        hv, sr = (float(v) for v in fn(r))
        if sr < 0:
            a, sa = r, sr
        else:
            b, sb = r, sr
        x0, s0, x1, s1 = x1, s1, r, sr
        if abs(x1 - x0) <= 8 * np.finfo(float).eps * abs(r) or sr == 0 or b - a <= 2 * (
                np.finfo(float).eps * abs(r)):
            break
    else:
        raise RuntimeError(f"the secant on d h / d rho_0 did not converge in [{a}, {b}]")
    return r, hv, sr


@dataclass(frozen=True)
class _Scan:
    t: float  # minimiser in the scan coordinate (0 for the end point)
    h: float
    end_point: bool
    local_minima: int
    bracket: tuple[float, float]
    h_end: float


def _minimise_float(d: float) -> _Scan:
    """Global minimum of h over the admissible range: scan h and its slope, refine every
    local minimum (a slope sign change - to +, or the end point a = 0 with slope >= 0), and
    take the smallest."""
    t = _scan_grid(d)
    h, slope = _h_dh_t(t, d)
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(slope))):
        bad = t[~(np.isfinite(h) & np.isfinite(slope))]
        raise RuntimeError(f"h(rho_0) is not finite on the scan at delta = {d} (t = {bad[:3]})")
    h_end = float(h[0]) if d > 1 else math.inf
    cands = []
    if d > 1 and slope[0] >= 0:  # h decreases (or is flat) all the way into rho_0 -> 1
        cands.append(_Scan(0.0, h_end, True, 0, (0.0, float(t[1])), h_end))
    for i in np.flatnonzero((slope[:-1] < 0) & (slope[1:] >= 0)):
        r, hv, _ = _secant_root(lambda x: _h_dh_t(x, d), float(t[i]), float(t[i + 1]),
                                float(slope[i]), float(slope[i + 1]))
        cands.append(_Scan(r, hv, False, 0, (float(t[i]), float(t[i + 1])), h_end))
    if not cands:
        raise RuntimeError(f"no minimum of h(rho_0) found for delta = {d}: the slope on the "
                           f"scan never turns from negative to non-negative")
    best = min(cands, key=lambda c: c.h)
    return _Scan(best.t, best.h, best.end_point, len(cands), best.bracket, h_end)


def _rho0_of_t(t: float, d: float) -> float:
    return t if d < 1 else 1.0 - t


def _refine_mp(dm, scan: _Scan, d: float, digits: int):
    """The minimiser and h_s at the working precision, from the float scan's minimiser."""
    coord = "rho0" if d < 1 else "a"
    tol = mp.mpf(10) ** (-(digits + 10))
    if scan.end_point:
        s_end = _dh_mp_t(mp.mpf(0), dm, "a")
        if s_end >= 0:  # the end point is the minimum at this precision too
            return mp.mpf(0), _h_mp_t(mp.mpf(0), dm, "a"), True
        # delta within the float path's resolution below 2: the minimiser is closer to the
        # end point than the scan; Newton's first step from a = 0 on the slope starts it
        e = mp.mpf(10) ** (-mp.mp.dps // 2)
        curv = (_dh_mp_t(e, dm, "a") - s_end) / e
        t0 = -s_end / curv
    else:
        t0 = mp.mpf(scan.t)
    t_m = mp.findroot(lambda x: _dh_mp_t(x, dm, coord), (t0 * (1 - mp.mpf(1e-6)),
                                                           t0 * (1 + mp.mpf(1e-6))),
                      solver="secant", tol=tol)
    a_, b_ = scan.bracket
    if not (a_ <= t_m <= b_) and not scan.end_point:
        raise RuntimeError(f"the mpmath minimiser {mp.nstr(t_m, 15)} left the float scan's "
                           f"bracket [{a_}, {b_}] at delta = {d}")
    return t_m, _h_mp_t(t_m, dm, coord), False


def existence_limit(delta_: float, digits: int | None = None) -> ExistenceLimit:
    """The existence limit h_s(delta) of the flowing state and the minimising rho_0 (Eq. 8).

    Args:
        delta_: the control parameter, delta > 1/2 (no flowing state exists for delta <= 1/2).
        digits: None for the fast float path (relative accuracy about 1e-13); an integer for an
            mpmath evaluation with that many significant digits.

    Returns:
        An :class:`ExistenceLimit`.

    Raises:
        ValueError: for delta <= 1/2 or bad digits.
    """
    from .chute_stability import neutral_curve

    d = _check_delta(delta_)
    h_c = float(neutral_curve(d))
    scan = _minimise_float(d)
    if digits is None:
        return ExistenceLimit(d, scan.h, _rho0_of_t(scan.t, d), h_c, scan.end_point, None,
                              f"Gauss-Legendre {_GL_NODES}/piece", scan.local_minima,
                              scan.h_end)
    _check_digits(digits)
    with mp.workdps(digits + 15):
        dm = mp.mpf(delta_)
        t_m, hs_m, sup = _refine_mp(dm, scan, d, digits)
        r_m = t_m if d < 1 else 1 - t_m
    with mp.workdps(digits):
        return ExistenceLimit(d, +hs_m, +r_m, h_c, sup, digits, "mpmath tanh-sinh",
                              scan.local_minima, scan.h_end)


# ---------------------------------------------------------------------------- profiles


def _cheb_antiderivative(fn, length: float, tol: float = 1e-14) -> np.polynomial.Chebyshev:
    """Chebyshev interpolant of int_0^x fn on [0, length], degree doubled until the last
    coefficients reach the round-off plateau (tol relative to the largest)."""
    for deg in (32, 64, 128, 256, 512, 1024):
        c = np.polynomial.Chebyshev.interpolate(fn, deg, domain=[0.0, length])
        if np.max(np.abs(c.coef[-4:])) <= tol * np.max(np.abs(c.coef)):
            break
    return c.integ(lbnd=0.0)


def _invert(series, target: np.ndarray, length: float) -> np.ndarray:
    """Solve series(x) = target for x in [0, length]; series is increasing."""
    table_x = np.linspace(0.0, length, 2049)
    x = np.interp(target, series(table_x), table_x)
    d = series.deriv()
    for _ in range(4):  # Newton from a table guess: quadratic convergence
        x = np.clip(x - (series(x) - target) / d(x), 0.0, length)
    return x


@dataclass(frozen=True)
class StationaryProfile:
    """The stationary profile with surface value rho0 (Eqs. 4 and 8).

    It has ``rho(-h) = 1`` and ``rho_z(0) = 0``.

    Attributes:
        delta: the control parameter.
        rho0: the surface value.
        h: the depth of the profile.
    """

    delta: float
    rho0: float
    h: float
    _lower: np.polynomial.Chebyshev
    _U: float
    _upper: np.polynomial.Chebyshev | None
    _V: float
    _amp: float

    def rho_at(self, z_) -> np.ndarray:
        """rho at depths z with spectral accuracy.

        The Chebyshev antiderivatives of the smooth integrands of Eq. 8 are inverted by Newton's
        method.

        Args:
            z_: the depths, in [-h, 0].

        Returns:
            rho at z, an array.

        Raises:
            ValueError: for z outside [-h, 0] or non-finite.
        """
        z_ = np.asarray(z_, dtype=float)
        if np.any((z_ < -self.h * (1 + 1e-13)) | (z_ > 0)) or np.any(~np.isfinite(z_)):
            raise ValueError(f"z must lie in [-h, 0] = [{-self.h:.15g}, 0]")
        out = np.empty_like(z_)
        depth = -z_
        z_split = float(self._lower(self._U))  # depth where the lower piece ends
        lo = depth <= z_split
        u = _invert(self._lower, depth[lo], self._U)
        out[lo] = self.rho0 * np.cosh(u)
        if self._upper is not None:
            v = _invert(self._upper, np.maximum(self.h - depth[~lo], 0.0), self._V)
            out[~lo] = 1.0 - self._amp * np.sinh(v)
        else:
            out[~lo] = 1.0
        return out


def profile(rho0_: float, delta_: float) -> StationaryProfile:
    """Stationary profile of Eq. 4 in the chute with surface value rho0 (see Eq. 8).

    Args:
        rho0_: the surface value, inside :func:`admissible_rho0`.
        delta_: the control parameter (> 1/2).

    Returns:
        A :class:`StationaryProfile`.
    """
    d = _check_delta(delta_)
    r0 = float(_check_rho0(rho0_, d))
    f = _lambdified("numpy")
    top = 1.0 if d >= 1 else d
    U = float(_acosh_ratio(top - r0, r0))
    lower = _cheb_antiderivative(lambda u: 1 / np.sqrt(
        f["P_a"](1 - r0 - 2 * r0 * np.sinh(u / 2) ** 2, 1 - r0, d) if (d >= 1 and r0 > 0.5)
        else f["P"](r0 * np.cosh(u), r0, d)), U)
    upper, V, amp = None, 0.0, 0.0
    if d < 1:
        R0 = 1 - d
        amp = float(np.sqrt(f["s"](r0, d - 0.5) / R0))
        V = float(np.arcsinh((1 - d) / amp))
        upper = _cheb_antiderivative(lambda v: np.cosh(v) / np.sqrt(
            R0 + f["R"](amp * np.sinh(v), d) * np.sinh(v) ** 2), V)
    h_total = float(lower(U)) + (float(upper(V)) if upper is not None else 0.0)
    return StationaryProfile(d, r0, h_total, lower, U, upper, V, amp)


def stationary_rho0(h_: float, delta_: float, branch: str = "flowing") -> float:
    """Surface value rho_0 of the stationary state of depth h on one branch of Eq. 8.

    Args:
        h_: the depth, >= h_s.
        delta_: the control parameter (> 1/2).
        branch: "flowing", rho_0 below the minimiser (the stable flowing state, more fluid); or
            "threshold", rho_0 above it (the unstable state between rho = 1 and the flow; it
            exists for h_s < h < h_c, or for all h > h_s when delta <= 1).

    Returns:
        rho_0 as a float.

    Raises:
        ValueError: below h_s, for a bad branch, or where the requested branch does not exist.
    """
    from scipy.optimize import brentq

    d = _check_delta(delta_)
    hv = float(h_)
    if not math.isfinite(hv) or hv <= 0:
        raise ValueError(f"h must be a positive finite depth, got {h_!r}")
    if branch not in ("flowing", "threshold"):
        raise ValueError(f"branch must be 'flowing' or 'threshold', got {branch!r}")
    lim = existence_limit(d)
    lo, hi = admissible_rho0(d)
    if hv < lim.h_s:
        raise ValueError(f"no stationary flow: h = {hv} is below h_s({d}) = {lim.h_s:.12g}")
    if branch == "flowing":
        b = hi if lim.supercritical else lim.rho0
        if lim.supercritical and hv == lim.h_s:
            return hi
        a = _bracket_low(d, hv, b)
        if lim.supercritical:
            b = hi - (hi - a) * 1e-12
    else:
        if lim.supercritical:
            raise ValueError(f"delta = {d} >= 2: the bifurcation is supercritical, no threshold "
                             "branch exists")
        if d > 1 and hv >= lim.h_c:
            raise ValueError(f"no threshold state for h = {hv} >= h_c({d}) = {lim.h_c:.12g}")
        a, b = lim.rho0, _bracket_high(d, hv, lim.rho0, hi)
    if hv == lim.h_s:
        return lim.rho0
    # relative tolerance only: deep layers have rho_0 ~ exp(-sqrt(delta) h), far below 1e-15
    return float(brentq(lambda r: float(_h_numpy(r, d)) - hv, a, b,
                        xtol=np.finfo(float).tiny, rtol=4 * np.finfo(float).eps))


def _bracket_low(d: float, hv: float, b: float) -> float:
    """A rho_0 < b with h(rho_0) > hv (h -> infinity as rho_0 -> 0)."""
    a = 0.5 * b
    while float(_h_numpy(a, d)) < hv:
        a *= 0.5
        if a < 1e-150:  # rho_0 ~ exp(-sqrt(delta) h): beyond this the float path overflows
            raise ValueError(
                f"h = {hv} is too deep for the float path at delta = {d}: the flowing state "
                f"has rho_0 < 1e-150 (about exp(-sqrt(delta) h)); its profile is the deep-chute "
                "boundary layer (theory.flow_scalings.deep_chute_profile)")
    return a


def _bracket_high(d: float, hv: float, r_star: float, hi: float) -> float:
    """A rho_0 in (r_star, hi) with h(rho_0) > hv (h -> infinity or h_c as rho_0 -> hi)."""
    for k in range(1, 60):
        b = hi - (hi - r_star) * 0.5**k
        if float(_h_numpy(b, d)) > hv:
            return b
    raise RuntimeError(f"no bracket on the threshold branch for h = {hv} at delta = {d}")


__all__ = [
    "ExistenceLimit",
    "StationaryProfile",
    "admissible_rho0",
    "derived",
    "dh_drho0",
    "existence_limit",
    "h_of_rho0",
    "profile",
    "stationary_rho0",
]
