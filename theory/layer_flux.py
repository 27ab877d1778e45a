"""Velocity (Eq. 9) and flux (Eq. 10) of a layer of any profile, in the layer-following coordinate.

The coordinate is ``sigma = (z + h)/h`` (0 at the bed z = -h, 1 at the free surface z = 0)
and the unit is the alpha of Eq. 13: these are the kernels a depth-resolved simulator of
Eq. 4 integrates. From the single-integral form of Eq. 10 (the reading "consistent" of
:func:`theory.flow.flux_derivation`: x downhill, ``v_x >= 0``),
``J = alpha h^3 int_0^1 w_J(sigma) (1 - rho) d sigma`` with
``w_J = (1 - sigma)^2 / alpha_hat``, and
``v_x(sigma) = alpha h^2 int_0^sigma w_v (1 - rho) d sigma'`` with
``w_v = (1 - sigma') / alpha_hat``, where ``alpha_hat = 2 (pi^2 - 8)/pi^3``. The ansatz of
Eq. 11, ``1 - rho = A sin(pi sigma/2)``, gives exactly ``J = alpha h^3 A``, so a
depth-resolved model with the same alpha shares every parameter with the A-h model.

Classes: :class:`LayerFlux` (what :func:`layer_flux` derives).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from .flow import flux_derivation, velocity_derivation
from .symbols import eta, g, h, varphi, z

sigma = sp.Symbol("sigma", real=True)   # (z + h)/h
s_ = sp.Symbol("s", real=True)          # integration variable in sigma


@dataclass(frozen=True)
class LayerFlux:
    """The flux and velocity kernels in sigma, derived from Eqs. 9-10.

    Attributes:
        alpha_hat: ``alpha / (g sin(varphi)/eta)``, the number of Eq. 13.
        flux_weight: ``w_J(sigma)``: ``J = alpha h^3 int_0^1 w_J (1 - rho) d sigma``.
        velocity_weight: ``w_v(sigma')``: ``v_x(sigma) = alpha h^2 int_0^sigma w_v (1 - rho)
            d sigma'``.
        flux_from_velocity: ``w_v(sigma) (1 - sigma) - w_J(sigma)``, zero: ``h int_0^1 v_x
            d sigma`` with the order of integration swapped has the kernel ``w_v (1 - sigma)``.
        ansatz_identity: ``int_0^1 w_J sin(pi sigma/2) d sigma``, i.e. ``J / (alpha h^3 A)`` for
            Eq. 11: 1.
    """

    alpha_hat: sp.Expr
    flux_weight: sp.Expr
    velocity_weight: sp.Expr
    flux_from_velocity: sp.Expr
    ansatz_identity: sp.Expr


@lru_cache(maxsize=1)
def layer_flux() -> LayerFlux:
    """Derive w_J and w_v from the single integral of Eq. 10 and the velocity of Eq. 9.

    Returns:
        The :class:`LayerFlux` (cached).
    """
    fd = flux_derivation("consistent")
    gsin = g * sp.sin(varphi) / eta
    # the single integral's kernel K(z) (J = int K(z) (1 - rho) dz) and the velocity's
    one_minus_rho = sp.Symbol("u", positive=True)
    rho_f = fd.single_integral.function.atoms(sp.Function)
    (rho_z,) = [f for f in rho_f if f.func.__name__ == "rho"]
    K = sp.simplify(fd.single_integral.function.subs(rho_z, 1 - one_minus_rho)
                    / one_minus_rho)
    vd = velocity_derivation("consistent")
    q = sp.simplify(vd.equation.rhs.subs(rho_z, 1 - one_minus_rho) / one_minus_rho / eta)
    alpha_hat = sp.simplify(fd.alpha / gsin)
    # z = h (sigma - 1): dz = h d sigma; J = alpha h^3 int w_J (1 - rho) d sigma
    w_J = sp.simplify(K.subs(z, h * (sigma - 1)) * h / (alpha_hat * gsin * h**3))
    w_v = sp.simplify(q.subs(z, h * (s_ - 1)) * h / (alpha_hat * gsin * h**2))
    # J = h int_0^1 v d sigma with v = alpha h^2 int_0^sigma w_v u ds; swapping the order,
    # J = alpha h^3 int_0^1 w_v(s) (1 - s) u(s) ds: the kernel must be w_J
    vel_flux = sp.simplify(w_v.subs(s_, sigma) * (1 - sigma) - w_J)
    identity = sp.simplify(sp.integrate(w_J * sp.sin(sp.pi * sigma / 2), (sigma, 0, 1)))
    return LayerFlux(alpha_hat, sp.factor(w_J), sp.factor(w_v.subs(s_, sigma)),
                     vel_flux, identity)


__all__ = ["LayerFlux", "layer_flux", "sigma"]
