"""The exact travelling front of Eq. (4) and the front speed selected outside 0 < delta < 1.

Text after Eq. (4): for phi_0 < phi < phi_1 (0 < delta < 1) Eq. (4) has a front connecting
rho = 1 and rho = 0 that moves toward rho = 0 with V = (1 - 2 delta)/sqrt(2).

Derivation (``front_derivation``): the ansatz rho = 1/(1 + exp(kappa (x - V t))) is put into
Eq. (4); with E = exp(kappa xi) the residual is a rational function of E whose numerator
coefficients must vanish, which fixes kappa = +-1/sqrt(2) and V. kappa > 0 puts rho = 1 at
x -> -inf and rho = 0 at x -> +inf, so V > 0 means rho = 1 (solid) invades rho = 0 (fluid).

Outside 0 <= delta <= 1 one phase is linearly unstable (see :mod:`theory.phases`) and the
front into it is either pushed (the exact front, steeper than the linear leading edge) or
pulled (the linear spreading speed); ``selected_front_speed`` gives the selected speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .model import potential, reaction
from .symbols import delta, rho, t, x, xi

kappa = sp.Symbol("kappa", real=True)  # inverse front width
V = sp.Symbol("V", real=True)  # front speed, positive toward rho = 0
_E = sp.Symbol("E", positive=True)  # exp(kappa xi)


def front_ansatz(kappa_: sp.Expr = kappa, V_: sp.Expr = V) -> sp.Expr:
    """rho(x, t) = 1 / (1 + exp(kappa (x - V t))): rho = 1 behind, rho = 0 ahead (kappa > 0)."""
    return 1 / (1 + sp.exp(kappa_ * (x - V_ * t)))


def pde_residual(rho_xt: sp.Expr, delta_: sp.Expr = delta) -> sp.Expr:
    """rho_t - rho_xx - f(rho) of Eq. (4) in one dimension; zero for an exact solution."""
    return sp.diff(rho_xt, t) - sp.diff(rho_xt, x, 2) - reaction(rho_xt, delta_)


@dataclass(frozen=True)
class FrontDerivation:
    """Symbolic results for the travelling front of Eq. (4).

    solutions        all (kappa, V) with which the ansatz solves Eq. (4)
    kappa, speed     the branch with kappa > 0 (speed toward rho = 0)
    profile          rho(x, t) of that branch
    residual         Eq. (4) residual of ``profile``, simplified (exactly 0)
    maxwell_delta    delta where the potential has V(0) = V(1), i.e. speed = 0
    potential_gap    V(1) - V(0) of ``theory.model.potential``
    energy_speed     V from the energy identity V int rho_xi^2 dxi = V(1) - V(0)
    """

    solutions: tuple[tuple[sp.Expr, sp.Expr], ...]
    kappa: sp.Expr
    speed: sp.Expr
    profile: sp.Expr
    residual: sp.Expr
    maxwell_delta: sp.Expr
    potential_gap: sp.Expr
    energy_speed: sp.Expr


def _travelling_residual() -> sp.Expr:
    """Eq. (4) for rho = R(xi), xi = x - V t: -V R' - R'' - f(R), written in E = exp(kappa xi)."""
    R = 1 / (1 + _E)

    def d_xi(expr: sp.Expr) -> sp.Expr:  # d/dxi = kappa E d/dE
        return kappa * _E * sp.diff(expr, _E)

    return -V * d_xi(R) - d_xi(d_xi(R)) - reaction(R)


@lru_cache(maxsize=1)
def front_derivation() -> FrontDerivation:
    """Solve for the exact front of Eq. (4) (symbolic, cached)."""
    num = sp.numer(sp.together(_travelling_residual()))
    coeffs = sp.Poly(sp.expand(num), _E).coeffs()
    sols = sp.solve(coeffs, [kappa, V], dict=True)
    pairs = tuple((s[kappa], sp.factor(s[V])) for s in sols)
    k_pos, v_pos = next((kk, vv) for kk, vv in pairs if kk.is_positive)
    profile = front_ansatz(k_pos, v_pos)
    residual = sp.cancel(pde_residual(profile))  # rational in exp(...): cancels to 0
    gap = sp.factor(potential(sp.Integer(1)) - potential(sp.Integer(0)))
    (d_maxwell,) = sp.solve(gap, delta)
    # int rho_xi^2 dxi = int_0^1 kappa q (1 - q) dq, as rho_xi = -kappa q (1 - q), q = rho
    q = sp.Symbol("q", positive=True)
    R = 1 / (1 + sp.exp(k_pos * xi))
    if sp.cancel(sp.diff(R, xi) + k_pos * R * (1 - R)) != 0:
        raise RuntimeError("logistic identity rho_xi = -kappa rho (1 - rho) failed")
    norm = sp.integrate(k_pos * q * (1 - q), (q, 0, 1))
    return FrontDerivation(
        solutions=pairs,
        kappa=k_pos,
        speed=v_pos,
        profile=profile,
        residual=residual,
        maxwell_delta=d_maxwell,
        potential_gap=gap,
        energy_speed=sp.factor(sp.simplify(gap / norm)),
    )


@dataclass(frozen=True)
class FrontSelectionDerivation:
    """Speed selection when one phase is linearly unstable (delta < 0 or delta > 1).

    For delta < 0, rho = 0 is unstable; the leading edge u ~ exp(-k (x - c t)) of the front
    into it obeys c(k) = k + f'(0)/k (linearised Eq. 4), minimal at k* = sqrt(-delta):
    c_lin = 2 sqrt(-delta). The exact front (decay rate kappa) is the selected, pushed one
    iff kappa > k*, i.e. delta > pushed_pulled_delta = -1/2; otherwise the front is pulled.
    Note that V - c_lin = sqrt(2) (sqrt(-delta) - 1/sqrt(2))^2 >= 0 for all delta < 0, so the
    exact speed always exceeds c_lin: the criterion is the decay rate, not the speed.
    For delta > 1 the symmetry rho -> 1 - rho, delta -> 1 - delta of Eq. (4) maps the problem
    onto delta' = 1 - delta < 0: the front moves toward rho = 1, pulled for delta > 3/2.
    """

    leading_edge_speed: sp.Expr  # c(k) for the front into rho = 0
    k_star: sp.Expr
    c_lin: sp.Expr
    pushed_pulled_delta: sp.Expr
    speed_excess: sp.Expr  # V_exact - c_lin = sqrt(2) (sqrt(-delta) - 1/sqrt(2))^2, delta < 0
    symmetry_residual: sp.Expr  # -f(1 - u; delta) - f(u; 1 - delta), zero
    selected: sp.Piecewise


@lru_cache(maxsize=1)
def front_selection_derivation() -> FrontSelectionDerivation:
    """Derive c_lin, the pushed/pulled threshold and the symmetric case (symbolic, cached)."""
    fd = front_derivation()
    kk, c = sp.symbols("k c", positive=True)
    d = sp.Symbol("d", positive=True)  # d = -delta > 0: rho = 0 unstable
    fprime0 = sp.diff(reaction(), rho).subs(rho, 0)
    # u = exp(-k (x - c t)) into u_t = u_xx + f'(0) u:  k c = k^2 + f'(0)
    (c_of_k,) = sp.solve(sp.Eq(kk * c, kk**2 + fprime0), c)
    (k_star,) = sp.solve(sp.diff(c_of_k.subs(delta, -d), kk), kk)
    c_lin = sp.simplify(c_of_k.subs(delta, -d).subs(kk, k_star))
    (d_pp,) = sp.solve(sp.Eq(fd.kappa, k_star), d)
    sq = sp.Symbol("s", positive=True)  # s = sqrt(-delta): the excess is a perfect square
    excess = sp.factor((fd.speed.subs(delta, -d) - c_lin).subs(d, sq**2), extension=sp.sqrt(2))
    u = sp.Symbol("u", real=True)
    sym = sp.expand(-reaction(1 - u, delta) - reaction(u, 1 - delta))
    d_low = -d_pp
    d_high = 1 - d_low  # image of d_low under delta -> 1 - delta
    pulled_low = c_lin.subs(d, -delta)
    pulled_high = -c_lin.subs(d, delta - 1)  # toward rho = 1: negative in our convention
    selected = sp.Piecewise(
        (pulled_low, delta < d_low), (fd.speed, delta <= d_high), (pulled_high, True)
    )
    return FrontSelectionDerivation(
        leading_edge_speed=c_of_k,
        k_star=k_star.subs(d, -delta),
        c_lin=pulled_low,
        pushed_pulled_delta=d_low,
        speed_excess=excess.subs(sq, sp.sqrt(-delta)),
        symmetry_residual=sym,
        selected=selected,
    )


def _as_delta_array(delta_) -> np.ndarray:
    arr = np.asarray(delta_, dtype=float)
    if np.any(np.isnan(arr)) or np.any(np.isinf(arr)):
        raise ValueError(f"delta must be finite real number(s), got {delta_!r}")
    return arr


def _out(arr: np.ndarray, like):
    return float(arr) if np.ndim(like) == 0 else arr


@lru_cache(maxsize=1)
def _speed_numeric():
    return sp.lambdify(delta, front_derivation().speed, "numpy")


def front_speed(delta_):
    """V(delta) = (1 - 2 delta)/sqrt(2) of the exact front of Eq. (4), positive toward rho = 0.

    Valid where the front connects two linearly stable (or marginal) phases, 0 <= delta <= 1
    (the paper's phi_0 < phi < phi_1, with its end points); outside, use
    :func:`selected_front_speed`. Accepts a float or an array.
    """
    arr = _as_delta_array(delta_)
    if np.any((arr < 0) | (arr > 1)):
        raise ValueError(
            f"front_speed needs 0 <= delta <= 1 (both phases stable), got {delta_!r}; "
            "outside, one phase is unstable: use selected_front_speed(delta)"
        )
    return _out(np.asarray(_speed_numeric()(arr), dtype=float) + 0 * arr, delta_)


@lru_cache(maxsize=1)
def _selected_branches():
    sd = front_selection_derivation()
    (low, _), (mid, _), (high, _) = sd.selected.args
    lam = [sp.lambdify(delta, e, "numpy") for e in (low, mid, high)]
    return lam, float(sd.pushed_pulled_delta), float(1 - sd.pushed_pulled_delta)


def selected_front_speed(delta_):
    """Speed of the front selected from steep initial data, any finite delta (float or array).

    Positive toward rho = 0. Piecewise (derived in ``front_selection_derivation``):
      delta < -1/2        pulled into rho = 0:  2 sqrt(-delta)
      -1/2 <= delta <= 3/2  exact (pushed or bistable) front: (1 - 2 delta)/sqrt(2)
      delta > 3/2         pulled into rho = 1:  -2 sqrt(delta - 1)
    """
    arr = _as_delta_array(delta_)
    (low, mid, high), d_low, d_high = _selected_branches()
    with np.errstate(invalid="ignore"):
        out = np.where(
            arr < d_low, low(arr), np.where(arr <= d_high, mid(arr) + 0 * arr, high(arr))
        )
    return _out(np.asarray(out, dtype=float), delta_)


@dataclass(frozen=True)
class FrontSelection:
    """Which front Eq. (4) selects at one delta.

    speed      selected speed, positive toward rho = 0
    regime     'bistable' (0 < delta < 1), 'pushed' or 'pulled' (one phase unstable)
    invaded    'fluid' (rho = 0 is replaced by rho = 1) or 'solid', or 'none' at delta = 1/2
    c_lin      linear spreading speed into the unstable phase (nan when none is unstable)
    """

    delta: float
    speed: float
    regime: str
    invaded: str
    c_lin: float


def front_selection(delta_: float) -> FrontSelection:
    """Classify the front at a single finite ``delta_`` (see :func:`selected_front_speed`)."""
    if np.ndim(delta_) != 0:
        raise ValueError(
            "front_selection takes a single delta; use selected_front_speed for arrays"
        )
    dv = float(_as_delta_array(delta_))
    speed = float(selected_front_speed(dv))
    _, d_low, d_high = _selected_branches()
    if 0 < dv < 1:
        regime, c_lin = "bistable", math.nan
    elif dv <= 0:
        regime, c_lin = ("pushed" if dv >= d_low else "pulled"), 2 * math.sqrt(-dv)
    else:
        regime, c_lin = ("pushed" if dv <= d_high else "pulled"), 2 * math.sqrt(dv - 1)
    invaded = "fluid" if speed > 0 else ("solid" if speed < 0 else "none")
    return FrontSelection(dv, speed, regime, invaded, c_lin)


@lru_cache(maxsize=1)
def _profile_numeric():
    fd = front_derivation()
    x0 = sp.Symbol("x0", real=True)
    prof = fd.profile.subs(x, x - x0)
    return sp.lambdify((x, t, delta, x0), prof, "numpy")


def front_profile(x_, t_: float = 0.0, delta_: float = 0.5, x0: float = 0.0):
    """The exact front rho(x, t) = 1/(1 + exp((x - x0 - V t)/sqrt(2))) of Eq. (4).

    An exact solution for every finite delta (the selected one only for -1/2 <= delta <= 3/2).
    """
    if np.ndim(delta_) != 0:
        raise ValueError("front_profile takes a single delta")
    dv = float(_as_delta_array(delta_))
    xs = np.asarray(x_, dtype=float)
    if not (np.all(np.isfinite(xs)) and math.isfinite(t_) and math.isfinite(x0)):
        raise ValueError("x, t and x0 must be finite")
    with np.errstate(over="ignore"):  # exp overflow -> rho = 0, the correct limit
        out = np.asarray(_profile_numeric()(xs, float(t_), dv, float(x0)), dtype=float)
    return _out(out, x_)


__all__ = [
    "FrontDerivation",
    "FrontSelection",
    "FrontSelectionDerivation",
    "V",
    "front_ansatz",
    "front_derivation",
    "front_profile",
    "front_selection",
    "front_selection_derivation",
    "front_speed",
    "kappa",
    "pde_residual",
    "selected_front_speed",
]
