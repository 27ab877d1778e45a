"""Uniform phases of Eqs. (3)-(4) and their linear stability (the paragraph before Eq. 4).

Fixed points of the local term f(rho) = rho (1 - rho)(rho - delta): rho = 0 (fluid), rho = 1
(solid) and rho = delta. A perturbation u exp(i k x + s t) of a fixed point rho* of Eq. (3)
grows at s = -D k^2 + a f'(rho*) (with a > 0 the rate of Eq. 3, and f the Eq.-4 term), so the
wave number only stabilises and the sign of s(k = 0) decides: rho = 0 is stable iff delta > 0
(phi > phi_0), rho = 1 iff delta < 1 (phi < phi_1).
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
    """Uniform stationary states of Eq. (4): roots of f(rho), sorted as (0, 1, delta)."""
    roots = sp.solve(reaction(), rho)
    return tuple(sorted(roots, key=lambda r: (r.free_symbols != set(), sp.default_sort_key(r))))


def linear_rate(rho_star: sp.Expr, general: bool = False) -> sp.Expr:
    """Growth rate f'(rho*) of a uniform perturbation (Eq. 4), or of Eq. (3) if ``general``."""
    f = reaction_general() if general else reaction()
    return sp.factor(sp.diff(f, rho).subs(rho, rho_star))


def dispersion_relation(rho_star: sp.Expr, general: bool = False) -> sp.Expr:
    """s(k) for u ~ exp(i k x + s t) about rho*: -D k^2 + f'(rho*) (Eq. 3 if ``general``)."""
    diffusion = D if general else 1
    return -diffusion * k**2 + linear_rate(rho_star, general)


def delta_of_phi() -> sp.Expr:
    """delta = (phi - phi_0)/(phi_1 - phi_0), the control parameter of Eq. (4)."""
    return (phi - phi0) / (phi1 - phi0)


@dataclass(frozen=True)
class PhaseStabilityDerivation:
    """Symbolic results for the uniform phases.

    rate_fluid, rate_solid, rate_middle  f'(rho*) at rho* = 0, 1, delta (Eq. 4)
    rate_fluid_eq3, rate_solid_eq3       the same for Eq. (3): a times the Eq.-4 rates
    fluid_stable, solid_stable           the conditions on delta (sympy relations)
    fluid_stable_phi, solid_stable_phi   the same in terms of phi (phi_1 > phi_0)
    eq4_residual                         Eq.(3)|_{D=a=1} - Eq.(4), local term (0)
    solid_marginal_ut                    u_t for rho = 1 - u at delta = 1: u^2 (1 - u)
    fluid_marginal_ut                    u_t for rho = u at delta = 0: u^2 (1 - u)

    At the marginal points the linear rate vanishes and the quadratic term makes the phase
    unstable to every perturbation into the physical range 0 < rho < 1 (algebraic growth).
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
    """Linearise Eqs. (3)-(4) about the uniform phases (symbolic, cached)."""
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
    """Linear stability of the uniform phases of Eq. (4) at one delta.

    rate_fluid, rate_solid   growth rates f'(0) = -delta, f'(1) = delta - 1 (k = 0 modes)
    fluid_stable             rho = 0 linearly stable (delta > 0)
    solid_stable             rho = 1 linearly stable (delta < 1)
    bistable                 both stable (0 < delta < 1): the coexistence / Bagnold-hysteresis range
    """

    delta: float
    rate_fluid: float
    rate_solid: float
    fluid_stable: bool
    solid_stable: bool

    @property
    def bistable(self) -> bool:
        return self.fluid_stable and self.solid_stable


@lru_cache(maxsize=1)
def _rates_numeric():
    d = phase_stability_derivation()
    return sp.lambdify(delta, d.rate_fluid), sp.lambdify(delta, d.rate_solid)


def phase_state(delta_: float) -> PhaseState:
    """Stability of rho = 0 and rho = 1 at ``delta_`` (any finite real delta)."""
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
