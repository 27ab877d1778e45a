"""Mass conservation of the layer (Eq. 13) and the slope coupling ``delta = delta0 - beta h_x``.

Continuity (:func:`depth_integrated_continuity`): integrating ``div v = 0`` over the depth,
with the kinematic condition at the free surface and no flux through the bed, gives
``h_t = -(d_x J_x + d_y J_y)``; Eq. 13 drops J_y and takes ``J_x = alpha h^3 A`` from the
stationary flux of the ansatz of Eq. 11 (:func:`alpha_coefficient`,
:func:`theory.flow.flux_derivation`).

Slope coupling (:func:`slope_coupling`, :func:`beta_coefficient`, :func:`beta_value`): Eq. 5
below a free surface of slope ``m = h_x``, closed with ``sigma_xx = K sigma_zz``, gives a
uniform ``phi = |sigma_xz / sigma_zz| = tan(varphi) - (K - tan(varphi)^2) h_x + O(h_x^2)``,
hence ``beta = (K - tan(varphi)^2) / (phi_1 - phi_0)``. The paper's
``beta = 1/(phi_1 - phi_0)`` (``BETA_PRINTED``) is its limit ``tan(varphi)^2 << 1`` for
K = 1; the geometric reading (the tan of the local surface angle) gives
``(1 + tan(varphi)^2) / (phi_1 - phi_0)``.

Classes: :class:`DepthIntegratedContinuity`, :class:`SlopeCoupling`. Both derivations are
described in the how-to page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import sympy as sp

from .flow import flux_derivation
from .symbols import g, phi0, phi1, t, varphi, x, y, z

K = sp.Symbol("K", positive=True)  # lateral earth-pressure ratio sigma_xx / sigma_zz
m = sp.Symbol("m", real=True)  # slope of the free surface relative to the bed, m = h_x
zeta = sp.Symbol("zeta", nonpositive=True)  # depth coordinate z - s(x), zero at the surface

BetaReading = Literal["paper", "bed", "geometric"]


# ---------------------------------------------------------------------------- continuity


@dataclass(frozen=True)
class DepthIntegratedContinuity:
    """Steps of the derivation of Eq. 13 from ``div v = 0``.

    Attributes:
        depth_integral: ``int_b^s div v dz`` as sympy returns it (w_z integrated, the rest as
            Integrals).
        kinematic: ``{w(s): ..., w(b): ...}``, the free-surface and impermeable-bed conditions.
        residual: ``h_t + d_x J_x + d_y J_y - depth_integral`` with the conditions: zero.
        equation: ``Eq(h_t, -(d_x J_x + d_y J_y))`` with J_x, J_y as depth integrals.
        equation_13: ``Eq(h_t, -d_x(alpha h^3 A))``, J_y dropped and J_x of the ansatz.
    """

    depth_integral: sp.Expr
    kinematic: dict
    residual: sp.Expr
    equation: sp.Eq
    equation_13: sp.Eq


@lru_cache(maxsize=1)
def depth_integrated_continuity() -> DepthIntegratedContinuity:
    """Derive ``h_t = -div_perp J`` from incompressibility integrated over the depth.

    Returns:
        The :class:`DepthIntegratedContinuity` (cached).
    """
    u, v, w = (sp.Function(n)(x, y, z, t) for n in ("u", "v", "w"))
    s = sp.Function("s")(x, y, t)  # free surface
    b = sp.Function("b")(x, y)  # fixed bed
    # int_b^s div v dz term by term: the w_z term integrates to w(s) - w(b)
    depth_integral = sum(sp.integrate(term, (z, b, s))
                         for term in (u.diff(x), v.diff(y), w.diff(z)))
    kin = {
        w.subs(z, s): s.diff(t) + u.subs(z, s) * s.diff(x) + v.subs(z, s) * s.diff(y),
        w.subs(z, b): u.subs(z, b) * b.diff(x) + v.subs(z, b) * b.diff(y),
    }
    Jx, Jy = sp.Integral(u, (z, b, s)), sp.Integral(v, (z, b, s))
    h_xyt = s - b
    balance = h_xyt.diff(t) + Jx.diff(x) + Jy.diff(y)  # Leibniz' rule applied by sympy
    residual = sp.simplify(sp.expand(balance - depth_integral.subs(kin)))
    hf, Af = sp.Function("h")(x, y, t), sp.Function("A")(x, y, t)
    alpha = flux_derivation("paper").alpha
    eq = sp.Eq(hf.diff(t), -(sp.Derivative(Jx.subs(s, b + hf), x)
                             + sp.Derivative(Jy.subs(s, b + hf), y)))
    eq13 = sp.Eq(hf.diff(t), -sp.Derivative(alpha * hf**3 * Af, x))
    return DepthIntegratedContinuity(depth_integral, kin, residual, eq, eq13)


def alpha_coefficient() -> sp.Expr:
    """The alpha of Eq. 13: ``|J| / (h^3 A)`` for the ansatz of Eq. 11, from Eq. 10.

    Returns:
        ``2 (pi^2 - 8) g sin(varphi) / (eta pi^3)`` (sympy), the same in both sign readings of
        Eq. 10.
    """
    return flux_derivation("paper").alpha


# ---------------------------------------------------------------------------- slope


@dataclass(frozen=True)
class SlopeCoupling:
    """Yield ratio of a layer with free-surface slope ``m = h_x`` (sympy, in varphi, K, m).

    Attributes:
        sigma_zz: the static normal stress in the depth coordinate zeta (zero at the surface).
        sigma_xz: the static shear stress, likewise.
        surface_traction: the traction ``sigma . n`` at the surface for the solution (zero).
        phi: ``|sigma_xz / sigma_zz|``, uniform in depth (exact for a planar surface).
        phi_first_order: ``tan(varphi) - (K - tan(varphi)^2) m``.
        phi_geometric: ``tan(varphi - arctan m)``, the tan of the local surface inclination.
        beta: ``(K - tan(varphi)^2) / (phi_1 - phi_0)``.
        beta_geometric: ``(1 + tan(varphi)^2) / (phi_1 - phi_0)``.
        K_paper: the K for which ``beta = 1/(phi_1 - phi_0)``: ``1 + tan(varphi)^2``.
    """

    sigma_zz: sp.Expr
    sigma_xz: sp.Expr
    surface_traction: sp.Matrix
    phi: sp.Expr
    phi_first_order: sp.Expr
    phi_geometric: sp.Expr
    beta: sp.Expr
    beta_geometric: sp.Expr
    K_paper: sp.Expr


@lru_cache(maxsize=1)
def slope_coupling() -> SlopeCoupling:
    """Solve Eq. 5 with ``sigma_xx = K sigma_zz`` below a free surface of slope m.

    Returns:
        The :class:`SlopeCoupling` (cached).
    """
    dp, dtau = sp.symbols("dp dtau")  # d sigma_zz / d zeta, d sigma_xz / d zeta
    # Eq. (5) with d_z = d_zeta and d_x|_z = -m d_zeta (s'' and d_x|_zeta terms dropped)
    eqs = [sp.Eq(dp - m * dtau, -g * sp.cos(varphi)),
           sp.Eq(dtau - K * m * dp, g * sp.sin(varphi))]
    sol = sp.solve(eqs, [dp, dtau], dict=True)[0]
    # traction-free surface: [[sigma_xx, sigma_xz], [sigma_xz, sigma_zz]] . (-m, 1) = 0
    p0, tau0 = sp.symbols("p0 tau0")
    bc = sp.solve([-m * K * p0 + tau0, -m * tau0 + p0], [p0, tau0], dict=True)[0]
    sigma_zz = sp.simplify(bc[p0] + sol[dp] * zeta)
    sigma_xz = sp.simplify(bc[tau0] + sol[dtau] * zeta)
    traction = sp.Matrix([[K * sigma_zz, sigma_xz], [sigma_xz, sigma_zz]]) * sp.Matrix([-m, 1])
    traction = traction.subs(zeta, 0).applyfunc(sp.simplify)
    # compression-positive: sigma_zz >= 0 and sigma_xz <= 0 below the surface (Eq. 6)
    phi_ = _in_tan(-sigma_xz / sigma_zz)
    phi1st = sp.collect(sp.expand(sp.series(phi_, m, 0, 2).removeO()), m)
    phi_geo = sp.expand_trig(sp.tan(varphi - sp.atan(m)))  # tan of the local surface angle
    geo1st = sp.expand(sp.series(phi_geo, m, 0, 2).removeO())
    beta = sp.factor(-phi1st.coeff(m, 1)) / (phi1 - phi0)
    beta_geo = sp.factor(-geo1st.coeff(m, 1)) / (phi1 - phi0)
    K_paper = sp.solve(sp.Eq(beta, 1 / (phi1 - phi0)), K)[0]
    return SlopeCoupling(sigma_zz, sigma_xz, traction, phi_, phi1st, phi_geo,
                         beta, beta_geo, sp.factor(K_paper))


def _in_tan(expr: sp.Expr) -> sp.Expr:
    """Write a ratio of sin(varphi), cos(varphi) terms in tan(varphi)."""
    return sp.factor(sp.cancel(expr.subs(sp.sin(varphi), sp.tan(varphi) * sp.cos(varphi))))


def beta_coefficient(K_: float | sp.Expr = 1) -> sp.Expr:
    """The beta of ``delta = delta0 - beta h_x`` at first order in h_x (text after Eq. 13).

    Derived by :func:`slope_coupling`: ``beta = (K - tan(varphi)^2) / (phi_1 - phi_0)``; K = 1
    gives the paper's ``1/(phi_1 - phi_0)`` only where ``tan(varphi)^2 << 1``.

    Args:
        K_: the closure ``sigma_xx / sigma_zz``, a positive number or a sympy expression.

    Returns:
        beta as a sympy expression in varphi, phi_0, phi_1.

    Raises:
        ValueError: for a K that is not a finite positive number.
    """
    Ks = sp.sympify(K_)
    if Ks.is_number and (not Ks.is_real or not Ks.is_finite or Ks <= 0):
        raise ValueError(f"K = sigma_xx/sigma_zz must be a finite positive number, got {K_!r}")
    return slope_coupling().beta.subs(K, Ks)


#: the slope coupling as printed after Eq. (13) -- the "paper" reading of :func:`beta_value`
BETA_PRINTED = 1 / (phi1 - phi0)


@lru_cache(maxsize=1)
def _beta_functions() -> dict[str, object]:
    """Float functions (varphi, phi0, phi1, K) -> beta of each reading, lambdified from the
    derived expressions of :func:`slope_coupling` (the printed one for "paper")."""
    sc = slope_coupling()
    exprs = {"bed": sc.beta, "geometric": sc.beta_geometric, "paper": BETA_PRINTED}
    return {name: sp.lambdify((varphi, phi0, phi1, K), e, "math") for name, e in exprs.items()}


def beta_value(varphi_: float, phi0_: float, phi1_: float, K_: float = 1.0,
               reading: BetaReading = "bed") -> float:
    """beta as a float, in one of three readings.

    Args:
        varphi_: the inclination in radians, in (0, pi/2).
        phi0_: the yield ratio phi_0 (>= 0).
        phi1_: the yield ratio phi_1 (> phi_0).
        K_: the closure ``sigma_xx / sigma_zz`` (> 0).
        reading: "bed" (derived, closure ``sigma_xx = K sigma_zz``), "geometric" (the tan of
            the local surface angle), both from :func:`slope_coupling`, or "paper"
            (``1/(phi_1 - phi_0)``, as printed).

    Returns:
        beta as a float.

    Raises:
        ValueError: for non-finite or out-of-range input, or an unknown reading.
    """
    vals = {"varphi": varphi_, "phi0": phi0_, "phi1": phi1_, "K": K_}
    for name, val in vals.items():
        if not isinstance(val, numbers.Real) or isinstance(val, bool) \
                or not math.isfinite(val):
            raise ValueError(f"{name} must be a finite real number, got {val!r}")
    if not 0 < varphi_ < math.pi / 2:
        raise ValueError(f"varphi must be an inclination in (0, pi/2), got {varphi_}")
    if not 0 <= phi0_ < phi1_:
        raise ValueError(f"need 0 <= phi_0 < phi_1 (yield ratios), got {phi0_}, {phi1_}")
    if K_ <= 0:
        raise ValueError(f"K = sigma_xx/sigma_zz must be > 0, got {K_}")
    fns = _beta_functions()
    if reading not in fns:
        raise ValueError(f"reading must be one of {sorted(fns)}, got {reading!r}")
    return float(fns[reading](float(varphi_), float(phi0_), float(phi1_), float(K_)))


__all__ = [
    "BETA_PRINTED",
    "DepthIntegratedContinuity",
    "K",
    "SlopeCoupling",
    "alpha_coefficient",
    "beta_coefficient",
    "beta_value",
    "depth_integrated_continuity",
    "slope_coupling",
]
