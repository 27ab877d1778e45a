"""Static stresses in the chute (Eqs. 5-6) and the yield ratio phi of the paragraph after them.

Axes: x downhill along the bed, z normal to it, free surface z = 0, bed z = -h; varphi is
the inclination. Eq. 5 is the static balance with compressive stresses counted positive
(Eq. 1 counts tension positive); :func:`static_stresses` derives Eq. 6 and checks the match
of the two conventions. The yield ratio ``phi = max |sigma_mn / sigma_nn|`` over orthogonal
directions n, m (text before Eq. 3) follows from the Mohr circle of the x-z stress
(:func:`yield_direction`, :func:`yield_ratio`, :func:`chute_yield_ratio`).

Classes: :class:`StaticStresses`, :class:`YieldDirection`. The Mohr-circle argument is
described in the how-to page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .symbols import g, varphi, x, z

theta = sp.Symbol("theta", real=True)  # rotation of (n, m) away from (z, x)
sxx, szz, sxz = sp.symbols("sigma0_xx sigma0_zz sigma0_xz", real=True)
T = sp.Symbol("T", positive=True)  # tan(varphi)
K = sp.Symbol("K", positive=True)  # sigma0_xx / sigma0_zz (lateral stress ratio)


def eq5_residuals(s_xx: sp.Expr, s_xz: sp.Expr, s_zz: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """LHS - RHS of the two equations of Eq. 5 for stress fields of (x, z).

    Args:
        s_xx: the compressive-positive sigma0_xx.
        s_xz: sigma0_xz.
        s_zz: sigma0_zz.

    Returns:
        The (z, x) residuals as sympy expressions.
    """
    return (
        sp.diff(s_zz, z) + sp.diff(s_xz, x) + g * sp.cos(varphi),
        sp.diff(s_xz, z) + sp.diff(s_xx, x) - g * sp.sin(varphi),
    )


def eq1_static_residuals(
    s_xx: sp.Expr, s_xz: sp.Expr, s_zz: sp.Expr, x_sign: int = 1
) -> tuple[sp.Expr, sp.Expr]:
    """Eq. 1 at rest, ``d_j sigma_ij + g_i = 0``, x and z components (tension positive).

    Gravity in the tilted frame is ``g (x_sign sin varphi, -cos varphi)``; z points out of the
    layer.

    Args:
        s_xx: sigma_xx.
        s_xz: sigma_xz.
        s_zz: sigma_zz.
        x_sign: +1 for x downhill, -1 for x uphill.

    Returns:
        The (x, z) residuals as sympy expressions.
    """
    return (
        sp.diff(s_xx, x) + sp.diff(s_xz, z) + x_sign * g * sp.sin(varphi),
        sp.diff(s_xz, x) + sp.diff(s_zz, z) - g * sp.cos(varphi),
    )


@dataclass(frozen=True)
class StaticStresses:
    """Symbolic statics of the chute.

    Attributes:
        sigma_zz: Eq. 6, traction-free at z = 0, x-independent.
        sigma_xz: Eq. 6, likewise.
        sigma_xx_x: ``d sigma_xx / dx`` forced by Eq. 5: 0 (sigma_xx itself stays free).
        shear_to_normal: ``sigma_xz / sigma_zz = -tan(varphi)``.
        phi_plane: ``|sigma_xz / sigma_zz| = tan(varphi)`` (0 < varphi < pi/2).
        conventions: the (stress sign, x sign) pairs for which Eq. 1 at rest equals Eq. 5:
            (-1, +1), compressive positive and x downhill.
        eq5_residuals: Eq. 5 with the solution and any ``sigma_xx(z)`` substituted (both zero).
    """

    sigma_zz: sp.Expr
    sigma_xz: sp.Expr
    sigma_xx_x: sp.Expr
    shear_to_normal: sp.Expr
    phi_plane: sp.Expr
    conventions: tuple[tuple[int, int], ...]
    eq5_residuals: tuple[sp.Expr, sp.Expr]


@lru_cache(maxsize=1)
def static_stresses() -> StaticStresses:
    """Solve Eq. 5 for x-independent stresses with a traction-free surface, giving Eq. 6.

    Returns:
        The :class:`StaticStresses` (cached).
    """
    Szz, Sxz, Sxx = (sp.Function(nm)(z) for nm in ("sigma_zz", "sigma_xz", "sigma_xx"))
    e1, e2 = eq5_residuals(Sxx, Sxz, Szz)  # x-independent: d/dx terms drop out
    free_surface = {Szz.subs(z, 0): 0, Sxz.subs(z, 0): 0}  # traction-free at z = 0
    sols = sp.dsolve([sp.Eq(e1, 0), sp.Eq(e2, 0)], [Szz, Sxz], ics=free_surface)
    sol = {s.lhs: s.rhs for s in sols}
    s_zz, s_xz = sol[Szz], sol[Sxz]
    ratio = sp.simplify(s_xz / s_zz)
    # which sign conventions make Eq. (1) at rest identical to Eq. (5)?
    fx, fz, fxx = (sp.Function(nm)(x, z) for nm in ("s_xz", "s_zz", "s_xx"))
    eq5 = eq5_residuals(fxx, fx, fz)
    conventions = []
    for s_sig, s_x in itertools.product((1, -1), (1, -1)):
        eq1_x, eq1_z = eq1_static_residuals(s_sig * fxx, s_sig * fx, s_sig * fz, s_x)
        pairs = ((eq1_z, eq5[0]), (eq1_x, eq5[1]))  # eq5_residuals is ordered (z, x)
        same = (sp.expand(a + b) == 0 or sp.expand(a - b) == 0 for a, b in pairs)
        if all(same):  # each equation equal up to an overall sign
            conventions.append((s_sig, s_x))
    # back into Eq. (5) with a general sigma_xx(x, z): the x equation forces sigma_xx,x = 0
    Fxx = sp.Function("sigma_xx")(x, z)
    res_z, res_x = (sp.simplify(r) for r in eq5_residuals(Fxx, s_xz, s_zz))
    (dxx,) = sp.solve(res_x, sp.Derivative(Fxx, x))
    return StaticStresses(
        sigma_zz=s_zz,
        sigma_xz=s_xz,
        sigma_xx_x=dxx,
        shear_to_normal=ratio,
        phi_plane=sp.Abs(ratio.subs(sp.tan(varphi), T)).subs(T, sp.tan(varphi)),
        conventions=tuple(conventions),
        eq5_residuals=(res_z, res_x.subs(sp.Derivative(Fxx, x), 0)),
    )


def plane_tractions() -> tuple[sp.Expr, sp.Expr]:
    """The tractions of the x-z stress on the directions rotated by theta.

    Here ``n = (-sin theta, cos theta)`` and ``m = (cos theta, sin theta)``; theta = 0 puts n
    normal to the bed.

    Returns:
        ``(sigma_nn, sigma_mn)`` as sympy expressions in sxx, szz, sxz and theta.
    """
    S = sp.Matrix([[sxx, sxz], [sxz, szz]])
    nvec = sp.Matrix([-sp.sin(theta), sp.cos(theta)])
    mvec = sp.Matrix([sp.cos(theta), sp.sin(theta)])
    return sp.expand((nvec.T * S * nvec)[0]), sp.expand((mvec.T * S * nvec)[0])


def plane_ratio() -> sp.Expr:
    """The traction ratio ``R(theta) = sigma_mn / sigma_nn``.

    Returns:
        R as a sympy expression; ``R(0) = sigma_xz / sigma_zz`` (n normal to the bed).
    """
    s_nn, s_mn = plane_tractions()
    return s_mn / s_nn


@dataclass(frozen=True)
class YieldDirection:
    """Where ``max |sigma_mn / sigma_nn|`` sits for the chute stresses (x-z plane).

    Here T = tan(varphi).

    Attributes:
        stationarity_numerator: the numerator of ``dR/dtheta`` at theta = 0 (zero iff theta = 0
            is critical).
        sigma_xx_required: the sigma_xx that makes theta = 0 critical, ``sigma_zz (1 + 2 T^2)``.
        K_required: the same as ``sigma_xx / sigma_zz``: ``1 + 2 T^2``.
        mohr_residual: ``(s_nn - C)^2 + s_mn^2 - r^2`` (zero: the tractions lie on the circle).
        phi_max: ``r / sqrt(C^2 - r^2)`` for generic sigma_xx, sigma_zz, sigma_xz.
        phi_max_of_K: phi_max for the chute (``sigma_xz = -T sigma_zz``,
            ``sigma_xx = K sigma_zz``).
        phi_at_K_required: phi_max_of_K at ``K = 1 + 2 T^2``; it is T, the plane-parallel value.
        phi_isotropic: phi_max_of_K at K = 1, ``T / sqrt(1 - T^2)`` (> T; needs T < 1).
        K_minimising: the K where ``d phi_max_of_K / dK = 0`` (K_required: phi >= T always).
        curvature_at_K_required: ``d^2 |R| / dtheta^2`` at theta = 0 for ``K = 1 + 2 T^2``
            (< 0: a maximum).
        ratio_near_y: ``|sigma_mn / sigma_nn|`` for n in the y-z plane at angle alpha from y and
            m = x, when ``sigma0_yy = sigma0_xy = sigma0_yz = 0``.
        ratio_near_y_limit: its limit alpha -> 0+ (oo: the 3-D maximum is unbounded).
    """

    stationarity_numerator: sp.Expr
    sigma_xx_required: sp.Expr
    K_required: sp.Expr
    mohr_residual: sp.Expr
    phi_max: sp.Expr
    phi_max_of_K: sp.Expr
    phi_at_K_required: sp.Expr
    phi_isotropic: sp.Expr
    K_minimising: tuple[sp.Expr, ...]
    curvature_at_K_required: sp.Expr
    ratio_near_y: sp.Expr
    ratio_near_y_limit: sp.Expr


def _mohr_max() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Maximise r sin(psi) / (C + r cos(psi)) over psi: the tangent from the origin."""
    C, r, psi = sp.Symbol("C", positive=True), sp.Symbol("r", positive=True), sp.Symbol("psi")
    ratio = r * sp.sin(psi) / (C + r * sp.cos(psi))
    num = sp.factor(sp.trigsimp(sp.numer(sp.together(sp.diff(ratio, psi)))))  # r (C cos + r)
    c = sp.Symbol("c", real=True)  # cos(psi)
    (cos_star,) = sp.solve(num.subs(sp.cos(psi), c), c)
    sin_star = sp.sqrt(1 - cos_star**2)  # the branch with sigma_mn > 0
    value = sp.simplify(r * sin_star / (C + r * cos_star))
    return C, r, value


@lru_cache(maxsize=1)
def yield_direction() -> YieldDirection:
    """Derive the maximising direction of ``|sigma_mn / sigma_nn|`` in the chute (symbolic).

    Returns:
        The :class:`YieldDirection` (cached).
    """
    R = plane_ratio()
    stat_num = sp.factor(sp.numer(sp.together(sp.diff(R, theta).subs(theta, 0))))
    (sxx_req,) = sp.solve(stat_num, sxx)
    chute = {sxz: -T * szz}
    K_req = sp.simplify(sxx_req.subs(chute) / szz)
    s_nn, s_mn = plane_tractions()
    Cc, rr, val = _mohr_max()
    C_expr = (sxx + szz) / 2
    r_expr = sp.sqrt(((sxx - szz) / 2) ** 2 + sxz**2)
    mohr_res = sp.simplify(sp.expand_trig((s_nn - C_expr) ** 2 + s_mn**2 - r_expr**2))
    phi_max = val.subs({Cc: C_expr, rr: r_expr})
    P = sp.Symbol("P", positive=True)  # sigma_zz > 0 (compressive, Eq. 6 below the surface)
    phi_K = sp.simplify(phi_max.subs({sxx: K * P, sxz: -T * P, szz: P}))
    phi_req = sp.simplify(phi_K.subs(K, K_req))
    phi_iso = sp.simplify(phi_K.subs(K, 1))
    K_min = tuple(sp.solve(sp.numer(sp.together(sp.diff(phi_K, K))), K))
    absR = -R.subs({sxx: K_req * P, sxz: -T * P, szz: P})  # R(0) = -T < 0, so |R| = -R near 0
    curv = sp.factor(sp.simplify(sp.diff(absR, theta, 2).subs(theta, 0)))
    alpha = sp.Symbol("alpha", positive=True)
    n3 = sp.Matrix([0, sp.cos(alpha), sp.sin(alpha)])  # near y when alpha -> 0
    m3 = sp.Matrix([1, 0, 0])
    S3 = sp.Matrix([[sxx, 0, sxz], [0, 0, 0], [sxz, 0, szz]])
    near_y = sp.simplify(sp.Abs((m3.T * S3 * n3)[0] / (n3.T * S3 * n3)[0]).subs(chute))
    return YieldDirection(
        stationarity_numerator=stat_num,
        sigma_xx_required=sp.factor(sxx_req),
        K_required=K_req,
        mohr_residual=mohr_res,
        phi_max=phi_max,
        phi_max_of_K=phi_K,
        phi_at_K_required=phi_req,
        phi_isotropic=phi_iso,
        K_minimising=K_min,
        curvature_at_K_required=curv,
        ratio_near_y=near_y,
        ratio_near_y_limit=sp.limit(near_y, alpha, 0, "+"),
    )


def _check_finite(**kw) -> list[np.ndarray]:
    out = []
    for name, v in kw.items():
        arr = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite real number(s), got {v!r}")
        out.append(arr)
    return out


def yield_ratio(sigma_xx, sigma_zz, sigma_xz):
    """phi, the maximum over x-z directions of ``|sigma_mn / sigma_nn|`` (Mohr circle).

    By the Mohr circle, ``phi = r / sqrt(C^2 - r^2)``.

    Stresses are compressive-positive (the convention of Eqs. 5-6); floats or broadcastable
    arrays.

    Args:
        sigma_xx: sigma_xx.
        sigma_zz: sigma_zz.
        sigma_xz: sigma_xz.

    Returns:
        phi, a float or an array; inf where the Mohr circle reaches ``sigma_nn <= 0``
        (C <= r): some plane then carries no normal stress and the ratio is unbounded.

    Raises:
        ValueError: for non-finite stresses.
    """
    s_xx, s_zz, s_xz = _check_finite(sigma_xx=sigma_xx, sigma_zz=sigma_zz, sigma_xz=sigma_xz)
    C = 0.5 * (s_xx + s_zz)
    r = np.hypot(0.5 * (s_xx - s_zz), s_xz)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(C > r, r / np.sqrt(np.maximum(C**2 - r**2, 0.0)), np.inf)
    return float(out) if out.ndim == 0 else out


def chute_yield_ratio(varphi_, K_=1.0):
    """phi for the chute stresses of Eq. 6 with ``sigma_xx = K sigma_zz``.

    ``K = 1 + 2 tan^2(varphi)`` gives exactly tan(varphi) (the paper's plane-parallel yield
    direction); any other K gives more.

    Args:
        varphi_: the inclination in radians, in (0, pi/2), float or array.
        K_: the lateral stress ratio ``sigma_xx / sigma_zz`` (>= 0), float or array.

    Returns:
        phi, a float or an array.

    Raises:
        ValueError: for an inclination outside (0, pi/2) or K < 0.
    """
    vp, KK = _check_finite(varphi=varphi_, K=K_)
    if np.any((vp <= 0) | (vp >= np.pi / 2)):
        raise ValueError(f"inclination varphi must lie in (0, pi/2) rad, got {varphi_!r}")
    if np.any(KK < 0):
        raise ValueError(f"K = sigma_xx/sigma_zz must be >= 0 (compressive), got {K_!r}")
    return yield_ratio(KK, 1.0, -np.tan(vp))


@lru_cache(maxsize=1)
def _K_required_numeric():
    return sp.lambdify(T, yield_direction().K_required, "numpy")


def plane_parallel_K(varphi_):
    """The ``K = sigma_xx / sigma_zz = 1 + 2 tan^2(varphi)`` at which theta = 0 maximises the ratio.

    Args:
        varphi_: the inclination in radians, in (0, pi/2), float or array.

    Returns:
        K, a float or an array.

    Raises:
        ValueError: for an inclination outside (0, pi/2).
    """
    (vp,) = _check_finite(varphi=varphi_)
    if np.any((vp <= 0) | (vp >= np.pi / 2)):
        raise ValueError(f"inclination varphi must lie in (0, pi/2) rad, got {varphi_!r}")
    out = np.asarray(_K_required_numeric()(np.tan(vp)), dtype=float)
    return float(out) if out.ndim == 0 else out


__all__ = [
    "K",
    "StaticStresses",
    "T",
    "YieldDirection",
    "chute_yield_ratio",
    "eq1_static_residuals",
    "eq5_residuals",
    "plane_parallel_K",
    "plane_ratio",
    "plane_tractions",
    "static_stresses",
    "sxx",
    "sxz",
    "szz",
    "theta",
    "yield_direction",
    "yield_ratio",
]
