"""Stationary chute profiles of Eq. (4) and the existence limit h_s of the flowing state (Eq. 8).

A stationary layer obeys rho'' + f(rho) = 0 on -h < z < 0 with rho_z(0) = 0 (free surface)
and rho(-h) = 1 (rough bed). The first integral (see :func:`theory.model.first_integral_G`)
gives rho_z^2 = G(rho) - G(rho_0), rho_0 = rho(0), so a monotone profile from rho_0 at the
surface to 1 at the bed has depth

    h(rho_0; delta) = int_{rho_0}^1 d rho / sqrt(G(rho) - G(rho_0)),      (Eq. 8, before the min)

and h_s(delta) = min over admissible rho_0 of h(rho_0; delta).

Evaluation. The integrand has a 1/sqrt singularity at rho_0 and, near the saddles rho = 0 and
rho = 1 of the phase plane, near-singularities that make a plain quadrature lose digits. Two
substitutions, both exact, make the integrand smooth and bounded:

* lower piece, rho = rho_0 cosh(u):  d rho / sqrt(G - G_0) = du / sqrt(P(rho, rho_0)),
  P = (G(rho) - G(rho_0)) / (rho^2 - rho_0^2), a rational function with no cancellation;
* upper piece (only for delta < 1, where rho = 1 is a saddle), 1 - rho = a sinh(v) with
  a^2 = s / R(0), s = G(1) - G(rho_0), R(y) = (G(1 - y) - G(1)) / y^2:
  d rho / sqrt(G - G_0) = cosh(v) dv / sqrt(R(0) + R(y) sinh(v)^2).

Each piece is a smooth integral over an interval whose length grows only like log(1/gap).
The float path uses fixed Gauss-Legendre nodes (vectorised numpy) and gets d h / d rho_0 by
the complex-step method, exact to round-off; the mpmath path uses tanh-sinh quadrature at
any working precision, and complex-step derivatives at that precision.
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
    """The symbolic ingredients of Eq. (8), each derived from G of :mod:`theory.model`.

    Returns a dict with
      ``G``        G(rho), with rho_z^2 = G(rho) - G(rho_0) on a stationary profile;
      ``P``        (G(rho) - G(rho_0)) / (rho^2 - rho_0^2), cancelled to a rational function;
      ``P_a``      the same in y = 1 - rho, a = 1 - rho_0 (no cancellation near rho = 1);
      ``R``        (G(1 - y) - G(1)) / y^2, a polynomial since G'(1) = 0;
      ``s``        G(1) - G(rho_0) in eps = delta - 1/2 (no cancellation as eps -> 0);
      ``rho_1``    the upper end of the admissible rho_0 for 1/2 < delta < 1: G(rho_1) = G(1).
    """
    y, a, eps = sp.symbols("y a epsilon")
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
    return {"G": G, "P": P, "P_a": P_a, "R": R, "s": s, "rho_1": rho_1,
            "y": y, "a": a, "eps": eps}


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
    }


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

    For 1/2 < delta < 1 it is (0, rho_1(delta)), rho_1 the turning point of the orbit through
    the saddle rho = 1 (h -> infinity at both ends); for delta >= 1 it is (0, 1), and h -> h_c
    as rho_0 -> 1.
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


def _h_numpy(r0, d: float, n: int = _GL_NODES):
    """h(rho_0; delta) for an array of rho_0 (real or complex, for complex-step derivatives)."""
    f = _lambdified("numpy")
    r0 = np.asarray(r0)[..., None]
    top = 1.0 if d >= 1 else d  # the lower piece runs from rho_0 to `top`
    U = _acosh_ratio(top - r0, r0)
    x, w = _rule(U, n)
    u = U * x
    rho_ = r0 * np.cosh(u)
    if d >= 1:  # near rho = 1 evaluate P in y = 1 - rho, a = 1 - rho_0 (no cancellation)
        a_ = 1 - r0
        y_ = a_ - 2 * r0 * np.sinh(u / 2) ** 2
        near_one = np.real(r0) > 0.5
        if near_one.all():
            Pv = f["P_a"](y_, a_, d)
        elif not near_one.any():
            Pv = f["P"](rho_, r0, d)
        else:
            Pv = np.where(near_one, f["P_a"](y_, a_, d), f["P"](rho_, r0, d))
    else:
        Pv = f["P"](rho_, r0, d)
    h = np.sum(w / np.sqrt(Pv), axis=-1) * U[..., 0]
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


def _h_dh_numpy(r0, d: float) -> tuple[np.ndarray, np.ndarray]:
    """h and d h / d rho_0 in one pass by the complex step: h(rho_0 + i tau) = h + i tau h'
    + O(tau^2), so both parts are exact to round-off for tau = 1e-30."""
    tau = 1e-30
    hc = _h_numpy(np.asarray(r0, dtype=complex) + 1j * tau, d)
    return np.real(hc), np.imag(hc) / tau


def _dh_numpy(r0, d: float) -> np.ndarray:
    return _h_dh_numpy(r0, d)[1]


# ---------------------------------------------------------------------------- mpmath path


def _mp_pieces(d):
    """The smooth integrals of Eq. (8) as (integrand(x, rho_0), upper_limit(rho_0)) pairs."""
    f = _lambdified("mpmath")
    one = mp.mpf(1)
    top = one if d >= 1 else d
    R0 = one - d

    def lower(u, r0):
        if d >= 1 and mp.re(r0) > 0.5:  # y = 1 - rho, a = 1 - rho_0: no cancellation near 1
            a_ = one - r0
            return 1 / mp.sqrt(f["P_a"](a_ - 2 * r0 * mp.sinh(u / 2) ** 2, a_, d))
        return 1 / mp.sqrt(f["P"](r0 * mp.cosh(u), r0, d))

    def amp(r0):
        return mp.sqrt(f["s"](r0, d - one / 2) / R0)

    def upper(v, r0):
        return mp.cosh(v) / mp.sqrt(R0 + f["R"](amp(r0) * mp.sinh(v), d) * mp.sinh(v) ** 2)

    pieces = [(lower, lambda r0: mp.acosh(top / r0))]
    if d < 1:
        pieces.append((upper, lambda r0: mp.asinh((one - d) / amp(r0))))
    return pieces


def _cstep(fn, r0):
    """d fn / d rho_0 by the complex step at the working precision (exact to round-off)."""
    tau = mp.mpf(10) ** (-2 * mp.mp.dps)
    return mp.im(fn(mp.mpc(r0, tau))) / tau


def _h_mpmath(r0, d):
    """h(rho_0; delta) with mpmath tanh-sinh quadrature at the current working precision."""
    return mp.fsum(mp.quad(lambda x, F=F: F(x, r0), [0, L(r0)]) for F, L in _mp_pieces(d))


def _dh_mpmath(r0, d):
    """d h / d rho_0 by Leibniz' rule, each derivative by the complex step pointwise."""
    total = mp.mpf(0)
    for F, L in _mp_pieces(d):
        Lr = L(r0)
        total += F(Lr, r0) * _cstep(L, r0)
        total += mp.quad(lambda x, F=F: _cstep(lambda r: F(x, r), r0), [0, Lr])
    return total


# ---------------------------------------------------------------------------- public API


def h_of_rho0(rho0_, delta_: float, digits: int | None = None):
    """Depth h(rho_0; delta) of the stationary profile with surface value rho_0 (Eq. 8).

    Float path (``digits=None``): vectorised over ``rho0_``, relative accuracy ~1e-13.
    mpmath path: a scalar ``mpf`` with ``digits`` significant digits.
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
    """Slope d h / d rho_0 of Eq. (8) (complex-step, float path)."""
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
      delta:   the control parameter.
      h_s:     minimum over rho_0 of Eq. (8): below it only rho = 1 is stationary.
      rho0:    the minimising surface value (1.0 when ``supercritical``).
      h_c:     the neutral curve of Eq. (7) at the same delta (inf for delta <= 1).
      supercritical: True when the minimum sits at rho_0 -> 1, i.e. the flowing branch
               bifurcates from rho = 1 at h_c itself and h_s = h_c (no bistability).
      digits:  None for the float path, else the number of significant digits of mpmath.
      method:  quadrature used.
    """

    delta: float
    h_s: float | mp.mpf
    rho0: float | mp.mpf
    h_c: float
    supercritical: bool
    digits: int | None
    method: str


def _scan_grid(lo: float, hi: float) -> np.ndarray:
    """Surface values clustered geometrically at both ends of the admissible interval."""
    # down to 1e-8 of the span: a minimum closer to rho_0 = 1 (delta within ~1e-8 of 2) lies
    # below h_c by < 0.19 (2 - delta)^2 ~ 1e-16 and is reported as supercritical
    g = np.geomspace(1e-8, 0.5, 16)
    span = hi - lo
    return np.unique(np.concatenate([lo + span * g, hi - span * g]))


@lru_cache(maxsize=1)
def _small_amplitude_lambdas():
    from .asymptotics import small_amplitude_coefficients, supercritical_delta

    h0, h1, h2 = (sp.lambdify(delta, e, "math") for e in small_amplitude_coefficients(2))
    return h0, h1, h2, float(supercritical_delta())


def _small_amplitude_float(d: float) -> tuple[float, float, tuple[float, float]]:
    """h_c, the supercritical threshold, and (h_1, h_2) of the small-amplitude expansion."""
    h0, h1, h2, d_super = _small_amplitude_lambdas()
    if d <= 1:
        return math.inf, d_super, (math.nan, math.nan)
    return h0(d), d_super, (h1(d), h2(d))


def _expansion_minimum(h_c: float, h1: float, h2: float) -> tuple[float, float, bool]:
    """Minimum of h_c + h_1 a + h_2 a^2 (a = 1 - rho_0), for delta just below 2."""
    a_star = -h1 / (2 * h2)
    return h_c + h1 * a_star + h2 * a_star**2, 1.0 - a_star, False


def _minimise_float(d: float) -> tuple[float, float, bool]:
    """Root of d h / d rho_0: scan for the sign change, then a safeguarded secant."""
    h_c, d_super, expansion = _small_amplitude_float(d)
    if d >= d_super:  # h_1 >= 0: the minimum is at rho_0 -> 1 (checked globally by hs-large-delta)
        return h_c, 1.0, True
    if d > 1 and d_super - d < 1e-5:
        # the fold sits at a* ~ 0.57 (2 - delta) and lies below h_c by ~0.19 (2 - delta)^2,
        # under the float path's resolution of h near rho_0 = 1; the two-term expansion is
        # exact there up to O((2 - delta)^3) in h (< 1e-16) and O((2 - delta) a*) in rho_0
        return _expansion_minimum(h_c, *expansion)
    lo, hi = admissible_rho0(d)
    grid = _scan_grid(lo, hi)
    slope = _dh_numpy(grid, d)
    up = np.flatnonzero((slope[:-1] < 0) & (slope[1:] >= 0))
    if up.size == 0:
        if d >= 1 and np.all(slope < 0):
            # minimum closer to rho_0 = 1 than the grid: delta within ~1e-8 of 2, where the
            # two-term expansion h_c + h_1 a + h_2 a^2 is exact to far below round-off
            return _expansion_minimum(h_c, *expansion)
        raise RuntimeError(f"no minimum of h(rho_0) found for delta = {d}")
    if up.size > 1:
        raise RuntimeError(f"h(rho_0) has {up.size} local minima for delta = {d}")
    i = up[0]
    # safeguarded secant on the exact slope (superlinear), kept inside the sign-change bracket
    a, b, sa, sb = grid[i], grid[i + 1], slope[i], slope[i + 1]
    x0, s0, x1, s1 = a, sa, b, sb
    for _ in range(60):
        r = x1 - s1 * (x1 - x0) / (s1 - s0) if s1 != s0 else 0.5 * (a + b)
        if not a < r < b:
            r = 0.5 * (a + b)
        hv, sr = _h_dh_numpy(r, d)
        if sr < 0:
            a, sa = r, sr
        else:
            b, sb = r, sr
        x0, s0, x1, s1 = x1, s1, r, sr
        if abs(x1 - x0) <= 8 * np.finfo(float).eps * r or sr == 0:
            break
    return float(hv), float(r), False


def _small_amplitude_coefficients_expr():
    from .asymptotics import small_amplitude_coefficients

    return small_amplitude_coefficients(2)


def existence_limit(delta_: float, digits: int | None = None) -> ExistenceLimit:
    """The existence limit h_s(delta) of the flowing state and the minimising rho_0 (Eq. 8).

    Parameters
    ----------
    delta_: control parameter, delta > 1/2 (no flowing state exists for delta <= 1/2).
    digits: None for the fast float path (relative accuracy ~1e-13); an integer for an
        mpmath evaluation with that many significant digits.
    """
    d = _check_delta(delta_)
    h_c = _small_amplitude_float(d)[0]
    hs, r, sup = _minimise_float(d)
    if digits is None:
        return ExistenceLimit(d, hs, r, h_c, sup, None, f"Gauss-Legendre {_GL_NODES}/piece")
    _check_digits(digits)
    with mp.workdps(digits + 15):
        dm = mp.mpf(delta_)
        if sup:
            h0 = sp.lambdify(delta, _small_amplitude_coefficients_expr()[0], "mpmath")
            hs_m, r_m = h0(dm), mp.mpf(1)
        else:
            r_m = mp.findroot(lambda x: _dh_mpmath(x, dm), (mp.mpf(r) * (1 - mp.mpf(1e-9)),
                                                             mp.mpf(r) * (1 + mp.mpf(1e-9))),
                              solver="secant", tol=mp.mpf(10) ** (-(digits + 10)))
            hs_m = _h_mpmath(r_m, dm)
    with mp.workdps(digits):
        return ExistenceLimit(d, +hs_m, +r_m, h_c, sup, digits, "mpmath tanh-sinh")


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
    """The stationary profile with surface value rho0 (Eqs. 4 and 8), rho(-h) = 1, rho_z(0) = 0.

    ``rho_at(z)`` evaluates rho at depths z in [-h, 0] with spectral accuracy (Chebyshev
    antiderivatives of the smooth integrands of Eq. (8), inverted by Newton's method).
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
    """Stationary profile of Eq. (4) in the chute with surface value rho0 (see Eq. 8)."""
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
    """Surface value rho_0 of the stationary state of depth h on one branch of Eq. (8).

    ``branch="flowing"``: rho_0 below the minimiser (the stable flowing state, more fluid);
    ``branch="threshold"``: rho_0 above it (the unstable state between rho = 1 and the flow;
    it exists for h_s < h < h_c, or for all h > h_s when delta <= 1).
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
