"""The exact travelling front of Eq. 4 and the front speed selected outside 0 < delta < 1.

Text after Eq. 4: for phi_0 < phi < phi_1 (0 < delta < 1) Eq. 4 has a front connecting
rho = 1 and rho = 0 that moves toward rho = 0 with ``V = (1 - 2 delta)/sqrt(2)``.
:func:`front_derivation` puts the logistic ansatz ``rho = 1/(1 + exp(kappa (x - V t)))``
into Eq. 4 and solves for kappa and V; :func:`front_speed` and :func:`front_profile`
evaluate the result. Outside 0 <= delta <= 1 one phase is linearly unstable (see
:mod:`theory.phases`) and the front into it is either pushed (the exact front) or pulled (the
linear spreading speed): :func:`front_selection_derivation`, :func:`selected_front_speed`,
:func:`front_selection`.

Classes: :class:`FrontDerivation`, :class:`FrontSelectionDerivation`,
:class:`FrontSelection`. The selection argument is described in the how-to page on the
methods of :mod:`theory`.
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
    """``rho(x, t) = 1 / (1 + exp(kappa (x - V t)))``: rho = 1 behind, rho = 0 ahead (kappa > 0).

    Args:
        kappa_: the inverse front width (sympy).
        V_: the front speed, positive toward rho = 0 (sympy).

    Returns:
        The ansatz as a sympy expression in x and t.
    """
    return 1 / (1 + sp.exp(kappa_ * (x - V_ * t)))


def pde_residual(rho_xt: sp.Expr, delta_: sp.Expr = delta) -> sp.Expr:
    """``rho_t - rho_xx - f(rho)`` of Eq. 4 in one dimension; zero for an exact solution.

    Args:
        rho_xt: a sympy expression in x and t.
        delta_: the control parameter (sympy).

    Returns:
        The residual as a sympy expression.
    """
    return sp.diff(rho_xt, t) - sp.diff(rho_xt, x, 2) - reaction(rho_xt, delta_)


@dataclass(frozen=True)
class FrontDerivation:
    """Symbolic results for the travelling front of Eq. 4.

    Attributes:
        solutions: all (kappa, V) with which the ansatz solves Eq. 4.
        kappa: the branch with kappa > 0.
        speed: its speed, positive toward rho = 0.
        profile: ``rho(x, t)`` of that branch.
        residual: the Eq. 4 residual of the profile, simplified (exactly 0).
        maxwell_delta: the delta where the potential has V(0) = V(1), i.e. speed = 0.
        potential_gap: ``V(1) - V(0)`` of :func:`theory.model.potential`.
        energy_speed: V from the energy identity ``V int rho_xi^2 dxi = V(1) - V(0)``.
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
    """Solve for the exact front of Eq. 4 (symbolic).

    Returns:
        The :class:`FrontDerivation` (cached).
    """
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

    The linearisation about the unstable state fixes the speed c(k) of a leading edge of decay
    rate k; its minimum over k > 0, at k*, is the linear spreading speed c_lin. The exact front
    (decay rate kappa) is selected (pushed) iff kappa >= k*; otherwise the front is pulled at
    c_lin.

    Attributes:
        leading_edge_speed: c(k) for the front into rho = 0 (delta < 0).
        k_star: its minimiser k*.
        c_lin: its minimum, the linear spreading speed into rho = 0.
        pushed_pulled_delta: kappa = k*, the lower pushed/pulled threshold.
        speed_excess: ``V_exact - c_lin`` for delta < 0, a square in ``s = sqrt(-delta)``.
        symmetry_residual: ``-f(1 - u; delta) - f(u; 1 - delta)``, zero: ``rho -> 1 - rho``,
            ``delta -> 1 - delta`` maps one case onto the other.
        selected: the selected speed, Piecewise in delta, positive toward rho = 0.
        leading_edge_speed_solid: c(k) for the front into rho = 1 (delta > 1).
        k_star_solid: its minimiser.
        c_lin_solid: the linear spreading speed into rho = 1.
        pushed_pulled_delta_solid: the upper pushed/pulled threshold.
        bistable: the (lower, upper) ends of the range where both phases are linearly stable.
    """

    leading_edge_speed: sp.Expr  # c(k) for the front into rho = 0
    k_star: sp.Expr
    c_lin: sp.Expr
    pushed_pulled_delta: sp.Expr
    speed_excess: sp.Expr  # V_exact - c_lin, delta < 0
    symmetry_residual: sp.Expr  # -f(1 - u; delta) - f(u; 1 - delta), zero
    selected: sp.Piecewise
    leading_edge_speed_solid: sp.Expr  # c(k) for the front into rho = 1
    k_star_solid: sp.Expr
    c_lin_solid: sp.Expr
    pushed_pulled_delta_solid: sp.Expr
    bistable: tuple[sp.Expr, sp.Expr]


_k, _c = sp.symbols("k c", positive=True)  # leading-edge decay rate and speed
_r = sp.Symbol("r", positive=True)  # growth rate f'(rho*) > 0 of the unstable state


def _leading_edge(state: int) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """c(k), k*, c_lin and the growth rate f'(state) for the front into rho = ``state``.

    rho = state +- eps u with the leading-edge exponential u put into Eq. (4); the O(eps)
    part of the residual, divided by u, is the linear dispersion relation, solved for c.
    c(k) is then minimised over k > 0 with f'(state) = r > 0 (the state unstable): the
    stationary point must be a minimum (c'' > 0) and c -> oo at both ends (checked).
    """
    eps = sp.Symbol("eps", positive=True)
    if state == 0:
        u = sp.exp(-_k * (x - _c * t))
        rho_xt = eps * u
    elif state == 1:
        u = sp.exp(_k * (x + _c * t))
        rho_xt = 1 - eps * u
    else:
        raise ValueError(f"state must be 0 or 1, got {state!r}")
    lin = sp.diff(pde_residual(rho_xt), eps).subs(eps, 0)
    (c_of_k,) = sp.solve(sp.simplify(lin / u), _c)
    rate = sp.factor(sp.diff(reaction(), rho).subs(rho, state))
    (d_of_r,) = sp.solve(sp.Eq(rate, _r), delta)
    c_r = sp.simplify(c_of_k.subs(delta, d_of_r))
    crit = [kk for kk in sp.solve(sp.diff(c_r, _k), _k) if kk.is_positive]
    if len(crit) != 1:
        raise RuntimeError(f"c(k) into rho = {state}: expected one critical k > 0, got {crit}")
    k_star = crit[0]
    if not sp.simplify(sp.diff(c_r, _k, 2).subs(_k, k_star)).is_positive:
        raise RuntimeError(f"c(k) into rho = {state}: the critical k is not a minimum")
    if sp.limit(c_r, _k, 0, "+") != sp.oo or sp.limit(c_r, _k, sp.oo) != sp.oo:
        raise RuntimeError(f"c(k) into rho = {state}: the minimum is not global on k > 0")
    c_lin = sp.simplify(c_r.subs(_k, k_star))
    return c_of_k, k_star.subs(_r, rate), c_lin.subs(_r, rate), rate


def _bistable_interval() -> tuple[sp.Expr, sp.Expr]:
    """(lower, upper): both f'(0) and f'(1) are negative exactly for lower < delta < upper."""
    ends = []
    for state, slope in ((0, -1), (1, 1)):  # f'(0) falls, f'(1) rises with delta
        rate = sp.diff(reaction(), rho).subs(rho, state)
        (root,) = sp.solve(rate, delta)
        if sp.sign(sp.diff(rate, delta)) != slope:
            raise RuntimeError(f"the rate of rho = {state} has the wrong orientation in delta")
        ends.append(root)
    lo, hi = ends
    if not sp.simplify(hi - lo).is_positive:
        raise RuntimeError("no bistable range: the stability ends are not ordered")
    return lo, hi


@lru_cache(maxsize=1)
def bistable_interval() -> tuple[float, float]:
    """The range lo < delta < hi where both uniform phases are linearly stable.

    Returns:
        ``(lo, hi)`` as floats (cached; derived, it is (0, 1)).
    """
    lo, hi = _bistable_interval()
    return float(lo), float(hi)


@lru_cache(maxsize=1)
def front_selection_derivation() -> FrontSelectionDerivation:
    """Derive c_lin, the pushed/pulled thresholds and the symmetric case (symbolic).

    Returns:
        The :class:`FrontSelectionDerivation` (cached).
    """
    fd = front_derivation()
    c0_k, k0, c0, _ = _leading_edge(0)
    c1_k, k1, c1, _ = _leading_edge(1)
    lo, hi = _bistable_interval()
    # pushed iff the exact front decays at least as fast as the slowest linear edge
    (d_low,) = [s for s in sp.solve(sp.Eq(fd.kappa, k0), delta) if s < lo]
    (d_high,) = [s for s in sp.solve(sp.Eq(fd.kappa, k1), delta) if s > hi]
    sq = sp.Symbol("s", positive=True)  # s = sqrt(-delta): the excess is a perfect square
    excess = sp.factor((fd.speed - c0).subs(delta, -(sq**2)), extension=sp.sqrt(2))
    u = sp.Symbol("u", real=True)
    sym = sp.expand(-reaction(1 - u, delta) - reaction(u, 1 - delta))
    selected = sp.Piecewise(
        (c0, delta < d_low), (fd.speed, delta <= d_high), (-c1, True)  # -: toward rho = 1
    )
    return FrontSelectionDerivation(
        leading_edge_speed=c0_k,
        k_star=k0,
        c_lin=c0,
        pushed_pulled_delta=d_low,
        speed_excess=excess.subs(sq, sp.sqrt(-delta)),
        symmetry_residual=sym,
        selected=selected,
        leading_edge_speed_solid=c1_k,
        k_star_solid=k1,
        c_lin_solid=c1,
        pushed_pulled_delta_solid=d_high,
        bistable=(lo, hi),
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
    """``V(delta) = (1 - 2 delta)/sqrt(2)`` of the exact front of Eq. 4, positive toward rho = 0.

    Valid where the front connects two linearly stable (or marginal) phases, 0 <= delta <= 1
    (the paper's phi_0 < phi < phi_1 with its end points; :func:`bistable_interval`); outside,
    use :func:`selected_front_speed`.

    Args:
        delta_: the control parameter, float or array.

    Returns:
        V, a float or an array.

    Raises:
        ValueError: for a non-finite delta or one outside the bistable range.
    """
    arr = _as_delta_array(delta_)
    lo, hi = bistable_interval()
    if np.any((arr < lo) | (arr > hi)):
        raise ValueError(
            f"front_speed needs {lo:g} <= delta <= {hi:g} (both phases stable), got {delta_!r}; "
            "outside, one phase is unstable: use selected_front_speed(delta)"
        )
    return _out(np.asarray(_speed_numeric()(arr), dtype=float) + 0 * arr, delta_)


@lru_cache(maxsize=1)
def _selected_branches():
    sd = front_selection_derivation()
    (low, _), (mid, _), (high, _) = sd.selected.args
    lam = [sp.lambdify(delta, e, "numpy") for e in (low, mid, high)]
    return lam, float(sd.pushed_pulled_delta), float(sd.pushed_pulled_delta_solid)


@lru_cache(maxsize=1)
def _c_lin_numeric():
    """The derived linear spreading speeds into rho = 0 and into rho = 1 (float functions)."""
    sd = front_selection_derivation()
    return sp.lambdify(delta, sd.c_lin, "math"), sp.lambdify(delta, sd.c_lin_solid, "math")


def selected_front_speed(delta_):
    """Speed of the front selected from steep initial data, any finite delta.

    Positive toward rho = 0; Piecewise (derived in :func:`front_selection_derivation`):
    pulled into rho = 0, ``2 sqrt(-delta)``, for delta < -1/2; the exact (pushed or bistable)
    front, ``(1 - 2 delta)/sqrt(2)``, for -1/2 <= delta <= 3/2; pulled into rho = 1,
    ``-2 sqrt(delta - 1)``, for delta > 3/2.

    Args:
        delta_: the control parameter, float or array.

    Returns:
        The speed, a float or an array.

    Raises:
        ValueError: for a non-finite delta.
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
    """Which front Eq. 4 selects at one delta.

    Attributes:
        delta: the control parameter.
        speed: the selected speed, positive toward rho = 0.
        regime: 'bistable' (0 < delta < 1), 'pushed' or 'pulled' (one phase unstable).
        invaded: 'fluid' (rho = 0 is replaced by rho = 1), 'solid', or 'none' at delta = 1/2.
        c_lin: the linear spreading speed into the unstable phase (nan when none is unstable).
    """

    delta: float
    speed: float
    regime: str
    invaded: str
    c_lin: float


def front_selection(delta_: float) -> FrontSelection:
    """Classify the front at a single finite delta (see :func:`selected_front_speed`).

    Args:
        delta_: the control parameter, a scalar.

    Returns:
        A :class:`FrontSelection`.

    Raises:
        ValueError: for an array or a non-finite delta.
    """
    if np.ndim(delta_) != 0:
        raise ValueError(
            "front_selection takes a single delta; use selected_front_speed for arrays"
        )
    dv = float(_as_delta_array(delta_))
    speed = float(selected_front_speed(dv))
    _, d_low, d_high = _selected_branches()
    lo, hi = bistable_interval()
    c_fluid, c_solid = _c_lin_numeric()
    if lo < dv < hi:
        regime, c_lin = "bistable", math.nan
    elif dv <= lo:
        regime, c_lin = ("pushed" if dv >= d_low else "pulled"), float(c_fluid(dv)) + 0.0
    else:
        regime, c_lin = ("pushed" if dv <= d_high else "pulled"), float(c_solid(dv)) + 0.0
    invaded = "fluid" if speed > 0 else ("solid" if speed < 0 else "none")
    return FrontSelection(dv, speed, regime, invaded, c_lin)


@lru_cache(maxsize=1)
def _profile_numeric():
    fd = front_derivation()
    x0 = sp.Symbol("x0", real=True)
    prof = fd.profile.subs(x, x - x0)
    return sp.lambdify((x, t, delta, x0), prof, "numpy")


def front_profile(x_, t_: float = 0.0, delta_: float = 0.5, x0: float = 0.0):
    """The exact front ``rho(x, t) = 1/(1 + exp((x - x0 - V t)/sqrt(2)))`` of Eq. 4.

    An exact solution for every finite delta (the selected one only for -1/2 <= delta <= 3/2).

    Args:
        x_: the positions, float or array.
        t_: the time.
        delta_: the control parameter, a scalar.
        x0: the position of the front at t = 0.

    Returns:
        rho, a float or an array.

    Raises:
        ValueError: for an array delta or non-finite input.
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
    "bistable_interval",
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
