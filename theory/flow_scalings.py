"""Mean velocity along the flowing branch (Eqs. 8-10), its scalings, and the deep chute (Eq. 4).

``gsin_over_eta`` is ``g sin(varphi)/eta``; the flux is taken downhill
(``convention="downhill"`` of :mod:`theory.flow`),
``J = (g sin varphi/eta) int_{-h}^0 z^2 (1 - rho) dz >= 0``, and ``vbar = J/h``. Stationary
layers are the profiles of Eq. 8 with surface value rho_0 (:mod:`theory.stationary`); the
flowing branch is the stable one, rho_0 below the minimiser of h(rho_0).

* Near the existence limit (text after Eq. 10; :func:`fold_scaling`,
  :func:`threshold_scaling_derivation`): ``vbar - vbar_s ~ C (h - h_s)^(1/2)`` with a finite
  jump vbar_s for 1/2 < delta < 2, ``vbar ~ C (h - h_c)`` for delta > 2 and
  ``vbar ~ C (h - h_c)^(1/2)`` at delta = 2.
* Deep chute (paragraph after Eq. 10; :func:`deep_chute_derivation`,
  :func:`deep_chute_coefficients`, :func:`deep_chute_profile`,
  :func:`deep_chute_mean_velocity`): an exact boundary layer at the bed and the series
  ``vbar = (g sin varphi/eta)(h^2/3 - M_0 h + 2 M_1 - M_2/h)``.
* Along the branch (:func:`flowing_branch`, :func:`mean_velocity`, :func:`local_exponent`,
  :func:`flowing_state`, :func:`branch_state`): spectral profiles interpolated in
  ``logit(rho_0)``, joined to the two limits.

Classes: :class:`DeepChuteDerivation`, :class:`DeepChuteCoefficients`,
:class:`ThresholdScalingDerivation`, :class:`FoldScaling`, :class:`FlowingState`,
:class:`FlowingBranch`. The derivations and the interpolation are described in the how-to
page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from . import flow, stationary
from .asymptotics import small_amplitude_coefficients
from .model import first_integral_G, reaction
from .symbols import delta, eta, g, h, rho, varphi

s = sp.Symbol("s", nonnegative=True)  # height above the bed, s = z + h
s_f = sp.Symbol("s_f", real=True)  # position of the delta = 1/2 front
delta_pos = sp.Symbol("delta", positive=True)  # delta > 1/2 > 0: lets sympy take square roots
_u = sp.Symbol("u", positive=True)  # u = 1/rho
M0_, M1_, M2_ = sp.symbols("M_0 M_1 M_2", positive=True)  # moments of the boundary layer

RHO_DEEP = 1e-8  # below this surface value the deep-chute series is exact to round-off
A_NEAR = 1e-6  # supercritical: for 1 - rho_0 below this the small-amplitude law is used
_N_FLUX = 128  # Chebyshev points for the flux of one profile (converged to 1e-15 for h < 40)
_T_PIECE = 12.0  # longest piece in t = logit(rho_0) of the branch interpolant
_TAIL_TOL = 1e-9  # target size of the last Chebyshev coefficients of log h, log vbar
_NEAR_ONSET = 0.05  # for h < (1 + this) h_s mean_velocity solves for rho_0 directly


# ---------------------------------------------------------------------------- validation


def _check_delta(delta_) -> float:
    try:
        d = float(delta_)
    except (TypeError, ValueError):
        raise ValueError(f"delta must be a real number, got {delta_!r}") from None
    if not math.isfinite(d) or d <= 0.5:
        raise ValueError(f"the flowing branch and the deep-chute layer need a finite delta > 1/2 "
                         f"(got {delta_!r}); at delta = 1/2 the layer detaches into the "
                         "standing front (see deep_chute_derivation().heteroclinic)")
    return d


def _check_depths(h_, h_min: float, what: str) -> np.ndarray:
    hh = np.asarray(h_, dtype=float)
    if not np.all(np.isfinite(hh)):
        raise ValueError(f"h must be finite (got NaN or inf in {h_!r})")
    if np.any(hh < h_min):
        raise ValueError(f"h = {hh[hh < h_min].ravel()[:3]} is below {what} = {h_min:.15g}: "
                         "no flowing stationary state exists there")
    return hh


def _out(arr: np.ndarray, like):
    return float(arr) if np.ndim(like) == 0 else arr


# ---------------------------------------------------------------------------- deep chute


@dataclass(frozen=True)
class DeepChuteDerivation:
    """Steps of the deep-chute solution of Eq. 4 (sympy; delta as a positive symbol).

    Attributes:
        G_deep: ``G(rho) - G(0)``, ``rho_z^2`` on the profile with rho_0 -> 0 (first integral).
        q: ``G_deep / rho^2``, the quadratic of the boundary layer.
        Q: ``u_s^2 = Q(u)`` for ``u = 1/rho``, a quadratic in u.
        linear_ode: ``Eq(u_ss, Q'(u)/2)``, linear in u.
        general: the general solution of linear_ode (constants C1, C2).
        p: the constant of ``u = p + A e^{kappa s} + B e^{-kappa s}``.
        A: the growing coefficient, fixed by ``u(0) = 1``, ``u_s^2 = Q(u)`` and ``u_s(0) > 0``.
        B: the decaying coefficient, likewise.
        kappa: ``sqrt(delta)``, the decay rate of the layer into the fluid bulk.
        rho_bl: ``1/u(s)``: rho = 1 at the bed s = 0, rho -> 0 as s -> infinity.
        residual: ``rho'' + f(rho)`` for ``rho = 1/u``, cancelled (0): rho_bl solves Eq. 4.
        first_integral_residual: ``u'^2 - Q(u)`` for the chosen constants, simplified (0).
        M0: ``int_0^inf rho_bl ds`` in closed form.
        J_series: ``J eta/(g sin varphi)`` in h and the moments M_0, M_1, M_2.
        vbar_series: ``J_series / h``.
        heteroclinic: the delta = 1/2 limit, ``rho = 1/(1 + exp((s - s_f)/sqrt 2))``.
        heteroclinic_residual: its Eq. 4 residual at delta = 1/2 (0).
    """

    G_deep: sp.Expr
    q: sp.Expr
    Q: sp.Expr
    linear_ode: sp.Eq
    general: sp.Expr
    p: sp.Expr
    A: sp.Expr
    B: sp.Expr
    kappa: sp.Expr
    rho_bl: sp.Expr
    residual: sp.Expr
    first_integral_residual: sp.Expr
    M0: sp.Expr
    J_series: sp.Expr
    vbar_series: sp.Expr
    heteroclinic: sp.Expr
    heteroclinic_residual: sp.Expr


def _layer_constants(general: sp.Expr, Q: sp.Expr, kappa: sp.Expr):
    """Fix C1, C2 of u = p + C1 e^{-kappa s} + C2 e^{kappa s}.

    Conditions: u(0) = 1 (rho = 1 at the bed), u_s^2 = Q(u), u_s(0) > 0 (rho falls upward).
    """
    C1, C2 = sp.Symbol("C1"), sp.Symbol("C2")
    # u_s^2 - Q(u) is constant along any solution of the linear ODE: it must vanish
    invariant = sp.simplify(sp.expand(general.diff(s) ** 2 - Q.subs(_u, general)))
    if invariant.has(s):
        raise RuntimeError(f"u_s^2 - Q(u) should not depend on s, got {invariant}")
    sols = sp.solve([sp.Eq(general.subs(s, 0), 1), invariant], [C1, C2], dict=True)
    # rho decreases away from the bed: u_s(0) = kappa (C2 - C1) > 0
    test = {delta_pos: sp.Rational(3, 2)}
    sol = next(x for x in sols if (x[C2] - x[C1]).subs(test) > 0)
    p = general.subs({C1: 0, C2: 0})
    return sp.simplify(p), sp.simplify(sol[C2]), sp.simplify(sol[C1])


def _moment0(p: sp.Expr, A: sp.Expr, B: sp.Expr, kappa: sp.Expr) -> sp.Expr:
    """int_0^inf ds / (p + A e^{kappa s} + B e^{-kappa s}) in closed form.

    w = e^{kappa s}: (1/kappa) int_1^inf dw / (A (w - r_+)(w - r_-)), r_+- = (-p +- sqrt(disc))/2A,
    disc = p^2 - 4AB. Both roots lie below 1; writing r_+ = 1 - c_1, r_- = 1 - c_1 - c_2 with
    c_1, c_2 > 0 sympy integrates to log(1 + c_2/c_1)/c_2, and 1 - r_+- = (2A + p -+ sqrt(disc))/2A.
    """
    w = sp.Symbol("w", positive=True)
    c1, c2 = sp.symbols("c_1 c_2", positive=True)
    # antiderivative of the partial fractions, then the limits (faster than a definite integral)
    F = sp.logcombine(sp.integrate(sp.apart(1 / ((w - 1 + c1) * (w - 1 + c1 + c2)), w), w),
                      force=True)
    partial = sp.limit(F, w, sp.oo) - F.subs(w, 1)
    if sp.simplify(sp.expand_log(partial - sp.log((c1 + c2) / c1) / c2, force=True)) != 0:
        raise RuntimeError(f"unexpected form of the partial-fraction integral: {partial}")
    disc = sp.simplify(p**2 - 4 * A * B)
    S = sp.simplify(2 * A + p)
    root = sp.sqrt(disc)
    # (c_1 + c_2)/c_1 = (S + root)/(S - root); 1/(A c_2 kappa) = 1/(kappa root)
    scale = sp.sqrt(6 * delta_pos)  # clears the denominators of S (a common factor of the ratio)
    ratio = sp.simplify(sp.expand((S + root) * scale)) / sp.simplify(sp.expand((S - root) * scale))
    val = sp.simplify(1 / (kappa * root)) * sp.log(ratio)
    # guard against a wrong root ordering: compare with direct quadrature at one delta
    d0 = sp.Rational(3, 2)
    direct = sp.Integral(1 / (p + A * sp.exp(kappa * s) + B * sp.exp(-kappa * s)), (s, 0, sp.oo))
    if abs(float(val.subs(delta_pos, d0)) - float(direct.subs(delta_pos, d0).evalf(20))) > 1e-15:
        raise RuntimeError("closed form of M_0 disagrees with quadrature")
    return val


@lru_cache(maxsize=1)
def deep_chute_derivation() -> DeepChuteDerivation:
    """Derive the deep-chute boundary layer of Eq. 4 and the mean-velocity series (Eq. 10).

    Returns:
        The :class:`DeepChuteDerivation` (cached).

    Raises:
        RuntimeError: if a step of the derivation does not hold.
    """
    G = first_integral_G(rho).subs(delta, delta_pos)
    G_deep = sp.expand(G - G.subs(rho, 0))  # c(rho_0) -> 0 as rho_0 -> 0 (Eq. 8)
    q = sp.factor(sp.cancel(G_deep / rho**2))
    Q = sp.expand(sp.cancel(_u**4 * G_deep.subs(rho, 1 / _u)))  # rho_s^2 / rho^4
    lin = sp.expand(sp.diff(Q, _u) / 2)  # d/ds of u_s^2 = Q(u) divided by 2 u_s
    uf = sp.Function("u")
    general = sp.dsolve(sp.Eq(uf(s).diff(s, 2), lin.subs(_u, uf(s))), uf(s)).rhs
    kappa = sp.sqrt(delta_pos)
    p, A, B = _layer_constants(general, Q, kappa)
    u_sol = p + A * sp.exp(kappa * s) + B * sp.exp(-kappa * s)
    rho_bl = 1 / u_sol
    # rho = 1/u: rho'' = -u''/u^2 + 2 u'^2/u^3; with u'' = Q'(u)/2 (checked below) and
    # u'^2 = Q(u) (the invariant, zero for these constants) Eq. (4) becomes a rational identity
    if sp.simplify(sp.diff(u_sol, s, 2) - lin.subs(_u, u_sol)) != 0:
        raise RuntimeError("u(s) does not solve the linear equation")
    residual = sp.cancel(-lin / _u**2 + 2 * Q / _u**3 + reaction(rho, delta_pos).subs(rho, 1 / _u))
    fi_res = sp.simplify(sp.expand(sp.diff(u_sol, s) ** 2 - Q.subs(_u, u_sol)))
    M0 = _moment0(p, A, B, kappa)
    # J eta/(g sin varphi) = int_0^h (h - s)^2 (1 - rho) ds; with rho = rho_bl and the moments
    # taken to infinity (the exponentially small tails cancel, see the module docstring)
    Mk = (M0_, M1_, M2_)
    z2 = sp.Poly(sp.expand((h - s) ** 2), s)
    rho_part = sum(z2.coeff_monomial(s**k) * Mk[k] for k in range(3))
    J_series = sp.expand(sp.integrate((h - s) ** 2, (s, 0, h)) - rho_part)
    half = sp.Rational(1, 2)
    het = 1 / (1 + sp.exp((s - s_f) / sp.sqrt(2)))
    het_res = sp.simplify(sp.diff(het, s, 2) + reaction(het, half))
    return DeepChuteDerivation(G_deep, q, Q, sp.Eq(sp.Symbol("u_ss"), lin), general, p, A, B,
                               kappa, rho_bl, residual, fi_res, M0, J_series,
                               sp.expand(J_series / h), het, het_res)


@dataclass(frozen=True)
class DeepChuteCoefficients:
    """Numbers of the deep-chute layer ``rho_bl(s) = 1/(p + A e^{kappa s} + B e^{-kappa s})``.

    The mean velocity is ``vbar eta/(g sin varphi) = h^2/3 - b1 h + b0 - bm1/h``.

    Attributes:
        delta: the control parameter.
        kappa: ``sqrt(delta)``.
        p: the constant of u.
        A: the growing coefficient of u.
        B: the decaying coefficient of u.
        M0: ``int_0^inf rho_bl ds`` (closed form).
        M1: ``int_0^inf s rho_bl ds`` (quadrature, relative error below about 1e-13).
        M2: ``int_0^inf s^2 rho_bl ds`` (likewise).
        b1: M0.
        b0: ``2 M1``.
        bm1: M2.
        rho0_prefactor: ``2/A``, in ``rho_0 = rho0_prefactor e^{-kappa h} (1 + O(rho_0))``.
        quad_error: the quadrature's relative error estimate.
    """

    delta: float
    kappa: float
    p: float
    A: float
    B: float
    M0: float
    M1: float
    M2: float
    b1: float
    b0: float
    bm1: float
    rho0_prefactor: float
    quad_error: float


@lru_cache(maxsize=1)
def _deep_lambdas():
    d = deep_chute_derivation()
    return tuple(sp.lambdify(delta_pos, e, "math") for e in (d.p, d.A, d.B, d.M0))


def _rho_bl(sigma, p: float, A: float, B: float):
    """rho_bl at kappa s = sigma >= 0, written with e^{-sigma} (no overflow for large s)."""
    e = np.exp(-np.asarray(sigma, dtype=float))
    return e / (p * e + A + B * e * e)


@lru_cache(maxsize=64)
def deep_chute_coefficients(delta_: float) -> DeepChuteCoefficients:
    """Coefficients of the deep-chute layer and of the mean-velocity series.

    Args:
        delta_: the control parameter, finite and > 1/2.

    Returns:
        The :class:`DeepChuteCoefficients` (cached).

    Raises:
        ValueError: for delta <= 1/2 or a non-finite delta.
    """
    from scipy.integrate import quad

    d = _check_delta(delta_)
    fp, fA, fB, fM0 = _deep_lambdas()
    p, A, B, k = fp(d), fA(d), fB(d), math.sqrt(d)
    moments, err = [], 0.0
    for j in (1, 2):  # M_j = kappa^{-(j+1)} int_0^inf sigma^j rho_bl(sigma) d sigma
        val, e = quad(lambda sg, j=j: sg**j * _rho_bl(sg, p, A, B), 0, np.inf,
                      epsabs=0, epsrel=1e-13, limit=200)
        moments.append(val / k ** (j + 1))
        err = max(err, e / abs(val))
    M0 = fM0(d)
    return DeepChuteCoefficients(d, k, p, A, B, M0, moments[0], moments[1], M0, 2 * moments[0],
                                 moments[1], 2 / A, err)


def deep_chute_profile(z_, h_: float, delta_: float, image: bool = False):
    """The deep-chute boundary layer ``rho_bl(z + h)`` of Eq. 4 on -h <= z <= 0 (h >> 1).

    rho_bl solves ``rho'' + f(rho) = 0`` exactly with rho = 1 at the bed. The finite-depth
    profile (``rho_z = 0`` at z = 0) differs from it by the mirror image ``rho_bl(h - z)``, at
    most ``rho_0/2`` at z = 0, with ``rho_0 = (2/A) e^{-sqrt(delta) h}``.

    Args:
        z_: the depths, in [-h, 0], float or array.
        h_: the layer depth (> 0).
        delta_: the control parameter (> 1/2).
        image: add the mirror image, ``rho_bl(h + z) + rho_bl(h - z)``, correct to O(rho_0^2).

    Returns:
        rho at z, a float or an array.

    Raises:
        ValueError: for a bad depth, z outside [-h, 0] or delta <= 1/2.
    """
    c = deep_chute_coefficients(_check_delta(delta_))
    hv = float(h_)
    if not math.isfinite(hv) or hv <= 0:
        raise ValueError(f"h must be a positive finite depth, got {h_!r}")
    zz = np.asarray(z_, dtype=float)
    if not np.all(np.isfinite(zz)) or np.any((zz < -hv * (1 + 1e-13)) | (zz > 0)):
        raise ValueError(f"z must be finite and lie in [-h, 0] = [{-hv}, 0]")
    out = _rho_bl(c.kappa * np.maximum(zz + hv, 0.0), c.p, c.A, c.B)
    if image:
        out = out + _rho_bl(c.kappa * (hv - zz), c.p, c.A, c.B)
    return _out(out, z_)


def deep_chute_mean_velocity(h_, delta_: float, gsin_over_eta: float = 1.0):
    """``vbar = (g sin varphi/eta)(h^2/3 - M0 h + 2 M1 - M2/h)``, Eq. 10 for the deep chute.

    The relative error is O(rho_0^2), ``rho_0 = (2/A) e^{-sqrt(delta) h}``: below 1e-15 once
    rho_0 < 1e-8.

    Args:
        h_: the layer depth (> 0), float or array.
        delta_: the control parameter (> 1/2).
        gsin_over_eta: ``g sin(varphi)/eta``.

    Returns:
        vbar, a float or an array.

    Raises:
        ValueError: for a bad depth or delta.
    """
    c = deep_chute_coefficients(_check_delta(delta_))
    G = flow.check_gsin(gsin_over_eta)
    hh = np.asarray(h_, dtype=float)
    if not np.all(np.isfinite(hh)) or np.any(hh <= 0):
        raise ValueError(f"h must be finite and > 0, got {h_!r}")
    return _out(G * (hh**2 / 3 - c.b1 * hh + c.b0 - c.bm1 / hh), h_)


def _deep_dvbar_dh(hh, c: DeepChuteCoefficients):
    return 2 * hh / 3 - c.b1 + c.bm1 / hh**2


# ---------------------------------------------------------------------------- threshold laws


@dataclass(frozen=True)
class ThresholdScalingDerivation:
    """Small-amplitude mean velocity at the supercritical onset (sympy, per unit ``g sin/eta``).

    Attributes:
        alpha_hat: ``J / ((g sin varphi/eta) h^3 a)`` for ``rho = 1 - a cos(pi z/2h)``
            (Eqs. 10-11).
        vbar_amp: vbar to first order in ``a = 1 - rho_0`` at h = h_c, ``alpha_hat h_c^2 a``.
        C_linear: delta > 2: ``vbar ~ C_linear (h - h_c)``, ``C_linear = alpha_hat h_c^2 / h_1``.
        C_half: delta = 2: ``vbar ~ C_half (h - h_c)^{1/2}``,
            ``C_half = alpha_hat h_c^2 / sqrt(h_2)``.
        h_c: the coefficient h_c of ``h(a) = h_c + h_1 a + h_2 a^2`` (:mod:`theory.asymptotics`).
        h_1: the coefficient h_1.
        h_2: the coefficient h_2.
    """

    alpha_hat: sp.Expr
    vbar_amp: sp.Expr
    C_linear: sp.Expr
    C_half: sp.Expr
    h_c: sp.Expr
    h_1: sp.Expr
    h_2: sp.Expr


@lru_cache(maxsize=1)
def threshold_scaling_derivation() -> ThresholdScalingDerivation:
    """Derive vbar near h_c for delta >= 2 from Eqs. 8, 10 and 11.

    Returns:
        The :class:`ThresholdScalingDerivation` (cached).
    """
    h0, h1, h2 = small_amplitude_coefficients(2)
    alpha_hat = sp.simplify(flow.flux_derivation("paper").alpha * eta / (g * sp.sin(varphi)))
    a = sp.Symbol("a", positive=True)
    vbar_amp = alpha_hat * h0**2 * a  # J/h with J = alpha_hat h^3 a at h = h_c
    eps = sp.Symbol("epsilon", positive=True)  # h - h_c
    a_lin = sp.solve(sp.Eq(h1 * a, eps), a)[0]
    C_lin = sp.simplify(vbar_amp.subs(a, a_lin) / eps)
    two = sp.Integer(2)
    a_half = sp.solve(sp.Eq((h2 * a**2).subs(delta, two), eps), a)[0]
    C_half = sp.simplify(vbar_amp.subs(delta, two).subs(a, a_half) / sp.sqrt(eps))
    return ThresholdScalingDerivation(alpha_hat, vbar_amp, C_lin, C_half, h0, h1, h2)


@dataclass(frozen=True)
class FoldScaling:
    """``vbar - vbar_s ~ coefficient (h - h_s)^exponent`` at the onset of the flowing branch.

    Attributes:
        delta: the control parameter.
        regime: "subcritical" (1/2 < delta < 2: a fold, vbar_s > 0), "critical" (delta = 2) or
            "supercritical" (delta > 2); for the last two h_s = h_c and vbar_s = 0.
        h_s: the start of the branch.
        rho0_star: the surface value at h_s (1 when the branch starts at rho = 1).
        vbar_s: the mean velocity at h_s.
        exponent: 1/2 or 1.
        coefficient: C, including gsin_over_eta.
        d2h: ``h''(rho_0*)`` (subcritical; nan otherwise).
        dvbar_drho0: ``d vbar / d rho_0`` at rho_0* along the family of profiles (subcritical).
        gsin_over_eta: ``g sin(varphi)/eta``.
        error: an estimate of the relative error of C (Richardson difference; 0 when exact).
    """

    delta: float
    regime: str
    h_s: float
    rho0_star: float
    vbar_s: float
    exponent: float
    coefficient: float
    d2h: float
    dvbar_drho0: float
    gsin_over_eta: float
    error: float

    def increment(self, h_):
        """``C (h - h_s)^exponent``: the leading ``vbar - vbar_s`` for h just above h_s.

        Args:
            h_: the depth(s), >= h_s.

        Returns:
            The increment, a float or an array.
        """
        hh = _check_depths(h_, self.h_s, "h_s")
        return _out(self.coefficient * (hh - self.h_s) ** self.exponent, h_)


def _richardson(fn, x0: float, step: float) -> tuple[float, float]:
    """f'(x0) by central differences with one Richardson step (error O(step^4)).

    Returns (value, error estimate): the estimate is |R(step) - R(2 step)|/15, the size of
    the O(step^4) term of R(step) judged from its change when the step doubles.
    """
    def central(k: float) -> float:
        return (fn(x0 + k * step) - fn(x0 - k * step)) / (2 * k * step)

    c1, c2, c4 = central(1.0), central(2.0), central(4.0)
    r1, r2 = (4 * c1 - c2) / 3, (4 * c2 - c4) / 3
    return r1, abs(r1 - r2) / 15


@lru_cache(maxsize=64)
def _fold_unit(d: float) -> FoldScaling:
    lim = stationary.existence_limit(d)
    if lim.supercritical:
        ts = threshold_scaling_derivation()
        if d == 2.0:
            C, p, regime = float(ts.C_half), 0.5, "critical"
        else:
            C, p, regime = float(ts.C_linear.subs(delta, d)), 1.0, "supercritical"
        return FoldScaling(d, regime, lim.h_s, 1.0, 0.0, p, C, math.nan, math.nan, 1.0, 0.0)
    r = lim.rho0
    # FD step: truncation O(tau^4) ~ 1e-12 after Richardson, round-off ~ 1e-14 J / tau ~ 1e-11
    tau = 1e-3 * min(r, 1 - r)
    Jp, eJ = _richardson(lambda x: _unit_state(x, d)[1], r, tau)
    h2, eh = _richardson(lambda x: float(stationary.dh_drho0(x, d)), r, tau)
    vs = _unit_state(r, d)[1] / lim.h_s
    dv = Jp / lim.h_s  # h'(rho_0*) = 0: d(J/h) = J'/h at the fold
    C = -dv * math.sqrt(2 / h2)
    err = eJ / abs(Jp) + 0.5 * eh / abs(h2)  # relative error of C = -J'/h_s sqrt(2/h'')
    return FoldScaling(d, "subcritical", lim.h_s, r, vs, 0.5, C, h2, dv, 1.0, err)


def fold_scaling(delta_: float, gsin_over_eta: float = 1.0) -> FoldScaling:
    """Onset law of the mean velocity on the flowing branch.

    Args:
        delta_: the control parameter (> 1/2).
        gsin_over_eta: ``g sin(varphi)/eta``.

    Returns:
        A :class:`FoldScaling`.
    """
    d = _check_delta(delta_)
    G = flow.check_gsin(gsin_over_eta)
    f = _fold_unit(d)
    return FoldScaling(f.delta, f.regime, f.h_s, f.rho0_star, G * f.vbar_s, f.exponent,
                       G * f.coefficient, f.d2h, G * f.dvbar_drho0, G, f.error)


# ---------------------------------------------------------------------------- states


@dataclass(frozen=True)
class FlowingState:
    """A stationary layer of Eq. 4 with its flux (Eq. 10, downhill) and mean velocity.

    Attributes:
        delta: the control parameter.
        rho0: the surface value rho_0.
        h: the layer depth.
        J: the downhill flux.
        vbar: ``J / h``.
        gsin_over_eta: ``g sin(varphi)/eta``.
        branch: "flowing" (rho_0 below the minimiser, stable) or "threshold" (above it).
        method: "spectral" (a profile of :mod:`theory.stationary`, Chebyshev flux), "deep-chute"
            (the series, exact to round-off for rho_0 < 1e-8) or "small-amplitude" (the
            supercritical onset).
    """

    delta: float
    rho0: float
    h: float
    J: float
    vbar: float
    gsin_over_eta: float
    branch: str
    method: str


def _unit_state(r0: float, d: float) -> tuple[float, float]:
    """(h, J) of the profile with surface value r0, g sin(varphi)/eta = 1."""
    prof = stationary.profile(r0, d)
    zz = flow.chebyshev_grid(prof.h, _N_FLUX)
    J = flow.flux(zz, prof.rho_at(zz), 1.0, method="chebyshev", convention="downhill")
    return prof.h, J


def branch_state(rho0_: float, delta_: float, gsin_over_eta: float = 1.0) -> FlowingState:
    """The stationary layer with surface value rho_0 (either branch), with its J and vbar.

    Args:
        rho0_: the surface value.
        delta_: the control parameter (> 1/2).
        gsin_over_eta: ``g sin(varphi)/eta``.

    Returns:
        A :class:`FlowingState` (method "spectral").
    """
    d = _check_delta(delta_)
    G = flow.check_gsin(gsin_over_eta)
    r = float(rho0_)
    lim = stationary.existence_limit(d)
    hv, J = _unit_state(r, d)  # validates rho_0
    branch = "flowing" if (lim.supercritical or r <= lim.rho0) else "threshold"
    return FlowingState(d, r, hv, G * J, G * J / hv, G, branch, "spectral")


def _near_amplitude(d: float, h_c: float, hv: float) -> float:
    """a = 1 - rho_0 from h - h_c = h_1 a + h_2 a^2 (supercritical onset, theory.asymptotics)."""
    ts = threshold_scaling_derivation()
    h1, h2 = float(ts.h_1.subs(delta, d)), float(ts.h_2.subs(delta, d))
    eps = hv - h_c
    if eps <= 0:
        return 0.0
    return 2 * eps / (h1 + math.sqrt(h1 * h1 + 4 * h2 * eps))  # cancellation-free root


def _near_state(d: float, h_c: float, hv: float, G: float) -> FlowingState:
    """Small-amplitude state: vbar = alpha_hat h_c^2 a (relative error O(a))."""
    a = _near_amplitude(d, h_c, hv)
    v = float(threshold_scaling_derivation().alpha_hat) * h_c**2 * a
    return FlowingState(d, 1 - a, hv, G * v * hv, G * v, G, "flowing", "small-amplitude")


@dataclass(frozen=True)
class _Ends:
    """Where the interpolated part of the branch starts and ends (t = logit(rho_0))."""

    fold: FoldScaling
    t_lo: float
    t_hi: float
    h_deep: float
    h_near: float


@lru_cache(maxsize=64)
def _ends(d: float) -> _Ends:
    fold = _fold_unit(d)
    sup = fold.regime != "subcritical"
    t_hi = _logit(1 - A_NEAR) if sup else _logit(fold.rho0_star)
    t_lo = _logit(RHO_DEEP)
    h_deep = _unit_state(float(_expit(t_lo)), d)[0]
    h_near = _unit_state(float(_expit(t_hi)), d)[0] if sup else fold.h_s
    return _Ends(fold, t_lo, t_hi, h_deep, h_near)


def _logit(r: float) -> float:
    return math.log(r) - math.log1p(-r)


def _expit(t):
    return 1.0 / (1.0 + np.exp(-t))


def flowing_state(h_: float, delta_: float, gsin_over_eta: float = 1.0) -> FlowingState:
    """The flowing-branch layer of depth h: rho_0 solved from Eq. 8, then J and vbar.

    The root is found in ``t = logit(rho_0)`` (relative accuracy in rho_0, also for
    rho_0 ~ 1e-15) on the spectral depth of :func:`theory.stationary.profile`; the deep-chute
    series is used once rho_0 < 1e-8.

    Args:
        h_: the depth, >= h_s.
        delta_: the control parameter (> 1/2).
        gsin_over_eta: ``g sin(varphi)/eta``.

    Returns:
        A :class:`FlowingState`.
    """
    from scipy.optimize import brentq

    d = _check_delta(delta_)
    G = flow.check_gsin(gsin_over_eta)
    e = _ends(d)
    hv = float(_check_depths(h_, e.fold.h_s, "h_s"))
    if hv >= e.h_deep:
        c = deep_chute_coefficients(d)
        v = float(deep_chute_mean_velocity(hv, d))
        return FlowingState(d, c.rho0_prefactor * math.exp(-c.kappa * hv), hv, G * v * hv, G * v,
                            G, "flowing", "deep-chute")
    if hv < e.h_near:
        return _near_state(d, e.fold.h_s, hv, G)
    if hv == e.h_near:  # the fold (subcritical) or rho_0 = 1 - A_NEAR (supercritical)
        t = e.t_hi
    else:
        t = brentq(lambda tt: stationary.profile(float(_expit(tt)), d).h - hv, e.t_lo, e.t_hi,
                   xtol=1e-14, rtol=4 * np.finfo(float).eps)
    st = branch_state(float(_expit(t)), d, G)
    return FlowingState(d, st.rho0, hv, st.J, st.vbar, G, "flowing", "spectral")


# ---------------------------------------------------------------------------- the branch


class _Piecewise:
    """Piecewise Chebyshev interpolant on consecutive t-intervals (edges increasing)."""

    def __init__(self, edges: np.ndarray, pieces: list[np.polynomial.Chebyshev]):
        self.edges, self.pieces = edges, pieces
        self.derivs = [c.deriv() for c in pieces]

    def _index(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.edges, t) - 1, 0, len(self.pieces) - 1))

    def __call__(self, t: float) -> float:
        return float(self.pieces[self._index(t)](t))

    def deriv(self, t: float) -> float:
        return float(self.derivs[self._index(t)](t))


@dataclass(frozen=True)
class FlowingBranch:
    """vbar(h) on the whole flowing branch at one delta (per unit ``g sin(varphi)/eta``).

    Attributes:
        delta: the control parameter.
        h_s: the start of the branch.
        vbar_s: the mean velocity there (0 when ``supercritical``).
        supercritical: True for delta >= 2.
        h_deep: ``h(rho_0 = 1e-8)``: above it the deep-chute series (exact to round-off).
        h_near: supercritical: ``h(rho_0 = 1 - 1e-6)``, below it the small-amplitude law
            (relative accuracy ``O(1 - rho_0) <= 1e-6``); h_s otherwise.
        interpolation_error: the largest modulus of the last three Chebyshev coefficients of
            ``log vbar(t)`` and ``log h(t)`` over the pieces, an estimate of the relative
            interpolation error.
    """

    delta: float
    h_s: float
    vbar_s: float
    supercritical: bool
    h_deep: float
    h_near: float
    interpolation_error: float
    _t: tuple[float, float]
    _log_h: _Piecewise
    _log_v: _Piecewise
    _fold: FoldScaling

    def _t_of_h(self, hv: float) -> float:
        from scipy.optimize import brentq

        lo, hi = self._t
        if hv >= self.h_deep:
            return lo
        if hv <= self.h_near:
            return hi
        target = math.log(hv)
        # log h(t) decreases along the flowing branch: pick the piece that brackets h
        e = self._log_h.edges
        k = len(e) - 2
        while k > 0 and self._log_h(float(e[k])) < target:
            k -= 1
        return brentq(lambda t: self._log_h(t) - target, float(e[k]), float(e[k + 1]),
                      xtol=1e-15, rtol=4 * np.finfo(float).eps)

    def _vbar1(self, hv: float) -> float:
        if hv >= self.h_deep:
            return float(deep_chute_mean_velocity(hv, self.delta))
        if hv < self.h_near:
            return _near_state(self.delta, self.h_s, hv, 1.0).vbar
        if hv < (1 + _NEAR_ONSET) * self.h_s:
            # inverting h(t) near the onset magnifies the interpolation error of log h by
            # h_s / (h - h_s): solve for rho_0 on the profiles themselves instead
            return flowing_state(hv, self.delta).vbar
        return math.exp(self._log_v(self._t_of_h(hv)))

    def vbar(self, h_, gsin_over_eta: float = 1.0):
        """Mean velocity J/h at depth(s) h >= h_s.

        Args:
            h_: the depth(s), float or array.
            gsin_over_eta: ``g sin(varphi)/eta``.

        Returns:
            vbar, a float or an array.
        """
        G = flow.check_gsin(gsin_over_eta)
        hh = _check_depths(h_, self.h_s, "h_s")
        out = np.array([self._vbar1(float(x)) for x in hh.ravel()]).reshape(hh.shape)
        return _out(G * out, h_)

    def rho0(self, h_):
        """Surface value rho_0 of the flowing layer of depth h.

        Args:
            h_: the depth(s), >= h_s, float or array.

        Returns:
            rho_0, a float or an array.
        """
        hh = _check_depths(h_, self.h_s, "h_s")
        c = deep_chute_coefficients(self.delta)
        out = []
        for x in hh.ravel():
            if x >= self.h_deep:
                out.append(c.rho0_prefactor * math.exp(-c.kappa * x))
            elif x < self.h_near:
                out.append(1 - _near_amplitude(self.delta, self.h_s, float(x)))
            else:
                out.append(float(_expit(self._t_of_h(float(x)))))
        return _out(np.array(out).reshape(hh.shape), h_)

    def _exp1(self, hv: float, increment: bool) -> float:
        vs, hs = self.vbar_s, self.h_s
        if hv == hs:
            return self._fold.exponent if increment else math.inf
        if hv >= self.h_deep:
            c = deep_chute_coefficients(self.delta)
            v = float(deep_chute_mean_velocity(hv, self.delta))
            dv = _deep_dvbar_dh(hv, c)
        elif hv < self.h_near:  # vbar = C (h - h_c)^p (1 + O(a))
            p = self._fold.exponent
            return p if increment else p * hv / (hv - hs)
        else:
            t = self._t_of_h(hv)
            v = math.exp(self._log_v(t))
            dv = v * self._log_v.deriv(t) / (hv * self._log_h.deriv(t))
        return (hv - hs) * dv / (v - vs) if increment else hv * dv / v

    def exponent(self, h_, increment: bool = False):
        """Local exponent ``d log vbar / d log h``.

        Args:
            h_: the depth(s), >= h_s, float or array.
            increment: give ``d log(vbar - vbar_s) / d log(h - h_s)`` instead.

        Returns:
            The exponent, a float or an array.
        """
        hh = _check_depths(h_, self.h_s, "h_s")
        out = np.array([self._exp1(float(x), increment) for x in hh.ravel()]).reshape(hh.shape)
        return _out(out, h_)


def _lobatto(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (hi - lo) * (1 - np.cos(np.pi * np.arange(n + 1) / n)) / 2


def _fit_piece(d: float, lo: float, hi: float, fold: tuple[float, float] | None):
    """Chebyshev interpolants of log h and log vbar in t = logit(rho_0) on [lo, hi].

    The degree doubles from 16 (Lobatto nodes nest, so earlier profiles are reused) until the
    last three coefficients of both are below _TAIL_TOL. ``fold`` = (h_s, vbar_s) replaces the
    node at t = hi by the fold itself. Returns (log_h, log_v, tail).
    """
    cache: dict[float, tuple[float, float]] = {}
    for n in (16, 32, 64):
        tk = _lobatto(lo, hi, n)
        for t in tk:
            if float(t) not in cache:
                hv, J = _unit_state(float(_expit(t)), d)
                cache[float(t)] = (hv, J / hv)
        hk = np.array([cache[float(t)][0] for t in tk])
        vk = np.array([cache[float(t)][1] for t in tk])
        if fold is not None:
            hk[-1], vk[-1] = fold
        fits = [np.polynomial.Chebyshev.fit(tk, np.log(y), n, domain=[lo, hi]) for y in (hk, vk)]
        tail = max(float(np.max(np.abs(c.coef[-3:]))) for c in fits)
        if tail <= _TAIL_TOL:
            break
    return fits[0], fits[1], tail


@lru_cache(maxsize=64)
def _branch(d: float) -> FlowingBranch:
    e = _ends(d)
    fold, t_lo, t_hi = e.fold, e.t_lo, e.t_hi
    sup = fold.regime != "subcritical"
    edges = np.linspace(t_lo, t_hi, int(math.ceil((t_hi - t_lo) / _T_PIECE)) + 1)
    ph, pv, tails = [], [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        last = hi == edges[-1] and not sup
        lh, lv, tail = _fit_piece(d, float(lo), float(hi),
                                  (fold.h_s, fold.vbar_s) if last else None)
        ph.append(lh)
        pv.append(lv)
        tails.append(tail)
    return FlowingBranch(d, fold.h_s, fold.vbar_s, sup, e.h_deep, e.h_near, max(tails),
                         (t_lo, t_hi), _Piecewise(edges, ph), _Piecewise(edges, pv), fold)


def flowing_branch(delta_: float) -> FlowingBranch:
    """The flowing branch vbar(h) at this delta.

    Args:
        delta_: the control parameter (> 1/2).

    Returns:
        The :class:`FlowingBranch` (cached).
    """
    return _branch(_check_delta(delta_))


def mean_velocity(h_, delta_: float, gsin_over_eta: float = 1.0):
    """Mean velocity ``vbar = J/h`` of the flowing stationary layer of depth h (Eqs. 8-10).

    ``vbar(h_s) = vbar_s > 0`` for delta < 2 (the branch starts at a fold), 0 for delta >= 2.

    Args:
        h_: the depth(s), >= h_s(delta), float or array.
        delta_: the control parameter (> 1/2).
        gsin_over_eta: ``g sin(varphi)/eta``.

    Returns:
        vbar, a float or an array.
    """
    return flowing_branch(delta_).vbar(h_, gsin_over_eta)


def local_exponent(h_, delta_: float, increment: bool = False):
    """``d log vbar / d log h`` along the flowing branch (``2 + 3 M0/h`` as h -> infinity).

    Args:
        h_: the depth(s), >= h_s, float or array.
        delta_: the control parameter (> 1/2).
        increment: give the exponent of ``vbar - vbar_s`` against ``h - h_s`` instead.

    Returns:
        The exponent, a float or an array.
    """
    return flowing_branch(delta_).exponent(h_, increment)


__all__ = [
    "DeepChuteCoefficients",
    "DeepChuteDerivation",
    "FlowingBranch",
    "FlowingState",
    "FoldScaling",
    "ThresholdScalingDerivation",
    "branch_state",
    "deep_chute_coefficients",
    "deep_chute_derivation",
    "deep_chute_mean_velocity",
    "deep_chute_profile",
    "flowing_branch",
    "flowing_state",
    "fold_scaling",
    "local_exponent",
    "mean_velocity",
    "threshold_scaling_derivation",
]
