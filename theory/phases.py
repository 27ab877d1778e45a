"""Uniform phases of Eqs. 3-4 and their linear stability (the paragraph before Eq. 4).

The local term ``f(rho) = rho (1 - rho)(rho - delta)`` has the fixed points rho = 0 (fluid),
rho = 1 (solid) and rho = delta (:func:`fixed_points`). A perturbation
``u exp(i k x + s t)`` of a fixed point rho* of Eq. 3 grows at ``s = -D k^2 + a f'(rho*)``
(:func:`dispersion_relation`, :func:`linear_rate`), so the wave number only stabilises and
the sign of ``s(k = 0)`` decides: rho = 0 is stable iff delta > 0 (phi > phi_0), rho = 1 iff
delta < 1 (phi < phi_1), with delta of :func:`delta_of_phi`.

Classes: :class:`PhaseStabilityDerivation` (:func:`phase_stability_derivation`, symbolic),
:class:`PhaseState` (:func:`phase_state`, at one delta).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from .model import reaction, reaction_general
from .symbols import D, a, delta, phi, phi0, phi1, rho

k = sp.Symbol("k", real=True)  # wave number of a perturbation


@lru_cache(maxsize=1)
def fixed_points() -> tuple[sp.Expr, ...]:
    """Uniform stationary states of Eq. 4: the roots of f(rho).

    Returns:
        The roots sorted as ``(0, 1, delta)`` (sympy; cached).
    """
    roots = sp.solve(reaction(), rho)
    return tuple(sorted(roots, key=lambda r: (r.free_symbols != set(), sp.default_sort_key(r))))


def linear_rate(rho_star: sp.Expr, general: bool = False) -> sp.Expr:
    """Growth rate ``f'(rho*)`` of a uniform perturbation of Eq. 4.

    Args:
        rho_star: the fixed point (sympy).
        general: use the local term of Eq. 3 instead (``a f'(rho*)``).

    Returns:
        The rate as a factored sympy expression.
    """
    f = reaction_general() if general else reaction()
    return sp.factor(sp.diff(f, rho).subs(rho, rho_star))


def dispersion_relation(rho_star: sp.Expr, general: bool = False) -> sp.Expr:
    """``s(k)`` for ``u ~ exp(i k x + s t)`` about rho*: ``-D k^2 + f'(rho*)``.

    Args:
        rho_star: the fixed point (sympy).
        general: Eq. 3 (with D and a) instead of Eq. 4 (``D = a = 1``).

    Returns:
        s as a sympy expression in k.
    """
    diffusion = D if general else 1
    return -diffusion * k**2 + linear_rate(rho_star, general)


def delta_of_phi() -> sp.Expr:
    """``delta = (phi - phi_0)/(phi_1 - phi_0)``, the control parameter of Eq. 4.

    Returns:
        The sympy expression in phi, phi_0, phi_1.
    """
    return (phi - phi0) / (phi1 - phi0)


@dataclass(frozen=True)
class PhaseStabilityDerivation:
    """Symbolic results for the uniform phases.

    At the marginal points (delta = 0 for the fluid, delta = 1 for the solid) the linear rate
    vanishes and the quadratic term makes the phase unstable to every perturbation into the
    physical range 0 < rho < 1 (algebraic growth).

    Attributes:
        rate_fluid: ``f'(0)`` of Eq. 4.
        rate_solid: ``f'(1)`` of Eq. 4.
        rate_middle: ``f'(delta)`` of Eq. 4.
        rate_fluid_eq3: ``f'(0)`` of Eq. 3, a times the Eq. 4 rate.
        rate_solid_eq3: ``f'(1)`` of Eq. 3.
        fluid_stable: the condition on delta for rho = 0 to be stable (a sympy relation).
        solid_stable: the same for rho = 1.
        fluid_stable_phi: the fluid condition in terms of phi (phi_1 > phi_0).
        solid_stable_phi: the solid condition in terms of phi.
        eq4_residual: the local term of Eq. 3 at ``D = a = 1`` minus that of Eq. 4 (0).
        solid_marginal_ut: ``u_t`` for ``rho = 1 - u`` at delta = 1: ``u^2 (1 - u)``.
        fluid_marginal_ut: ``u_t`` for ``rho = u`` at delta = 0: ``u^2 (1 - u)``.
    """

    rate_fluid: sp.Expr
    rate_solid: sp.Expr
    rate_middle: sp.Expr
    rate_fluid_eq3: sp.Expr
    rate_solid_eq3: sp.Expr
    fluid_stable: sp.Basic
    solid_stable: sp.Basic
    fluid_stable_phi: sp.Basic
    solid_stable_phi: sp.Basic
    eq4_residual: sp.Expr
    solid_marginal_ut: sp.Expr
    fluid_marginal_ut: sp.Expr


def _stable_in_phi(rate: sp.Expr) -> sp.Basic:
    """The region rate < 0 as a condition on phi (rate linear in delta, phi_1 > phi_0)."""
    w = sp.Symbol("w", positive=True)  # w = phi_1 - phi_0 > 0
    rate_phi = rate.subs(delta, (phi - phi0) / w)
    (phi_b,) = sp.solve(rate_phi, phi)
    slope = sp.sign(sp.diff(rate_phi, phi))  # constant: the rates are linear in delta
    if slope not in (1, -1):
        raise RuntimeError(f"stability boundary has undetermined orientation: {slope}")
    cond = sp.Gt(phi, phi_b) if slope == -1 else sp.Lt(phi, phi_b)
    return cond.subs(w, phi1 - phi0)


@lru_cache(maxsize=1)
def phase_stability_derivation() -> PhaseStabilityDerivation:
    """Linearise Eqs. 3-4 about the uniform phases (symbolic).

    Returns:
        The :class:`PhaseStabilityDerivation` (cached).
    """
    r0, r1 = linear_rate(0), linear_rate(1)
    rmid = linear_rate(delta)
    fluid = sp.solve_univariate_inequality(r0 < 0, delta, relational=True)
    solid = sp.solve_univariate_inequality(r1 < 0, delta, relational=True)
    u = sp.Symbol("u", real=True)
    eq3_at_unit = reaction_general().subs(a, 1)
    return PhaseStabilityDerivation(
        rate_fluid=r0,
        rate_solid=r1,
        rate_middle=rmid,
        rate_fluid_eq3=linear_rate(0, general=True),
        rate_solid_eq3=linear_rate(1, general=True),
        fluid_stable=fluid,
        solid_stable=solid,
        fluid_stable_phi=_stable_in_phi(r0),
        solid_stable_phi=_stable_in_phi(r1),
        eq4_residual=sp.expand(eq3_at_unit - reaction()),
        solid_marginal_ut=sp.factor(-reaction(1 - u, 1)),  # rho_t = -u_t
        fluid_marginal_ut=sp.factor(reaction(u, 0)),
    )


@dataclass(frozen=True)
class PhaseState:
    """Linear stability of the uniform phases of Eq. 4 at one delta.

    Attributes:
        delta: the control parameter.
        rate_fluid: the growth rate ``f'(0) = -delta`` (k = 0 mode).
        rate_solid: the growth rate ``f'(1) = delta - 1``.
        fluid_stable: rho = 0 is linearly stable (delta > 0).
        solid_stable: rho = 1 is linearly stable (delta < 1).
    """

    delta: float
    rate_fluid: float
    rate_solid: float
    fluid_stable: bool
    solid_stable: bool

    @property
    def bistable(self) -> bool:
        """Both phases stable (0 < delta < 1): the coexistence (hysteresis) range."""
        return self.fluid_stable and self.solid_stable


@lru_cache(maxsize=1)
def _rates_numeric():
    d = phase_stability_derivation()
    return sp.lambdify(delta, d.rate_fluid), sp.lambdify(delta, d.rate_solid)


def phase_state(delta_: float) -> PhaseState:
    """Stability of rho = 0 and rho = 1 at one delta.

    Args:
        delta_: any finite real delta.

    Returns:
        A :class:`PhaseState`.

    Raises:
        ValueError: for a non-finite delta.
    """
    dv = float(delta_)
    if not math.isfinite(dv):
        raise ValueError(f"delta must be a finite real number, got {delta_!r}")
    f0, f1 = _rates_numeric()
    r0, r1 = float(f0(dv)), float(f1(dv))
    return PhaseState(dv, r0, r1, fluid_stable=r0 < 0, solid_stable=r1 < 0)


__all__ = [
    "PhaseState",
    "PhaseStabilityDerivation",
    "delta_of_phi",
    "dispersion_relation",
    "fixed_points",
    "k",
    "linear_rate",
    "phase_state",
    "phase_stability_derivation",
]
