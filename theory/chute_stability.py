"""Linear stability of the static layer rho = 1 in the chute: eigenmodes and Eq. 7.

Linearising Eq. 4 about rho = 1 with ``rho = 1 - u`` gives ``u_t = u_zz + (delta - 1) u`` on
-h < z < 0, with no flux at the free surface (``u_z(0) = 0``) and solid at the bed
(``u(-h) = 0``). The eigenmodes are ``cos(k_n z)``, ``k_n = (2n + 1) pi / (2h)``, with rates
``lambda_n = delta - 1 - k_n^2``; the neutral curve of the most dangerous one, n = 0, is
Eq. 7, ``h_c = pi / (2 sqrt(delta - 1))``, and mode n turns unstable at ``(2n + 1) h_c``.

Classes: :class:`NeutralCurveDerivation` (the symbolic eigenproblem,
:func:`neutral_curve_derivation`), :class:`ModeStability` (the rates at one point,
:func:`mode_stability`). Float paths: :func:`growth_rate`, :func:`neutral_curve`,
:func:`mode_threshold`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .model import reaction
from .symbols import delta, h, rho, z

n = sp.Symbol("n", integer=True, nonnegative=True)  # mode index
k = sp.Symbol("k", positive=True)  # vertical wave number of an oscillatory mode
q = sp.Symbol("q", positive=True)  # decay rate of a non-oscillatory (cosh-like) mode
lam = sp.Symbol("lambda", real=True)  # growth rate


@dataclass(frozen=True)
class NeutralCurveDerivation:
    """Symbolic results of the linear stability problem of rho = 1 (Eq. 7 and the text before it).

    Attributes:
        linear_rate: ``f'(1) = delta - 1``, so that ``u_t = u_zz + linear_rate u``.
        det_oscillatory: the determinant of the boundary-condition system for
            ``u = C1 sin(kz) + C2 cos(kz)``.
        det_exponential: the same for ``u = C1 exp(-qz) + C2 exp(qz)`` (never zero: no mode).
        det_linear: the same for ``u = C1 + C2 z`` (k = 0; nonzero: no mode).
        roots_kh: the roots of det_oscillatory in 0 < k h < 8 pi (``k h = (2n+1) pi/2``).
        wavenumber: ``k_n = (2n + 1) pi / (2h)``.
        mode: the eigenfunction ``cos(k_n z)``.
        bc_residuals: ``(u_z(0), u(-h))`` of the mode, both zero.
        eigenvalue: ``lambda_n = delta - 1 - k_n^2``.
        growth_rate: ``lambda(h) = lambda_0``, the rate of the most dangerous mode.
        h_c: the neutral curve ``lambda_0 = 0``, Eq. 7.
        h_threshold: ``(2n + 1) h_c``, where mode n turns unstable.
        hc_gt_one_below: the delta below which h_c > 1 (``1 + pi^2/4``).
    """

    linear_rate: sp.Expr
    det_oscillatory: sp.Expr
    det_exponential: sp.Expr
    det_linear: sp.Expr
    roots_kh: tuple[sp.Expr, ...]
    wavenumber: sp.Expr
    mode: sp.Expr
    bc_residuals: tuple[sp.Expr, sp.Expr]
    eigenvalue: sp.Expr
    growth_rate: sp.Expr
    h_c: sp.Expr
    h_threshold: sp.Expr
    hc_gt_one_below: sp.Expr


def _bc_matrix(general: sp.Expr, consts: tuple[sp.Symbol, sp.Symbol]) -> sp.Matrix:
    """Matrix of the linear system u_z(0) = 0, u(-h) = 0 in the two integration constants."""
    bcs = (sp.diff(general, z).subs(z, 0), general.subs(z, -h))
    return sp.Matrix([[sp.diff(b, c) for c in consts] for b in bcs])


def _bc_determinant(general: sp.Expr, consts: tuple[sp.Symbol, sp.Symbol]) -> sp.Expr:
    return sp.factor(sp.simplify(_bc_matrix(general, consts).det()))


def _general_solution(k2: sp.Expr) -> tuple[sp.Expr, tuple[sp.Symbol, sp.Symbol]]:
    """General solution of u'' + k2 u = 0 (dsolve), with its two constants."""
    u = sp.Function("u")
    sol = sp.dsolve(u(z).diff(z, 2) + k2 * u(z)).rhs
    consts = tuple(sorted(sol.free_symbols - {z, k, q}, key=str))
    return sol, consts


@lru_cache(maxsize=1)
def neutral_curve_derivation() -> NeutralCurveDerivation:
    """Solve the eigenproblem of the linearised Eq. 4 about rho = 1 (symbolic).

    Returns:
        The :class:`NeutralCurveDerivation` (cached).
    """
    f1 = sp.diff(reaction(), rho).subs(rho, 1)  # u_t = u_zz + f'(1) u for rho = 1 - u
    osc, c_osc = _general_solution(k**2)  # lambda = f'(1) - k^2 < f'(1)
    det_osc = _bc_determinant(osc, c_osc)
    det_exp = _bc_determinant(*_general_solution(-(q**2)))  # lambda > f'(1)
    det_lin = _bc_determinant(*_general_solution(sp.Integer(0)))  # lambda = f'(1)
    w = sp.Symbol("w", positive=True)  # w = k h
    det_w = sp.factor(det_osc.subs(k, w / h) * h)
    roots = tuple(sorted(sp.solveset(det_w, w, sp.Interval.open(0, 8 * sp.pi))))
    k_n = (2 * n + 1) * sp.pi / (2 * h)
    # eigenvector of the BC system at k = k_n (cos(k_n h) = 0): the sine is switched off
    (vec,) = _bc_matrix(osc, c_osc).subs(k, k_n).nullspace()
    mode = sp.simplify(osc.subs(dict(zip(c_osc, vec, strict=True))).subs(k, k_n))
    bcs = (sp.simplify(sp.diff(mode, z).subs(z, 0)), sp.simplify(mode.subs(z, -h)))
    # u = exp(lam t) mode in u_t = u_zz + f'(1) u
    u_t = lam * mode
    (eig,) = sp.solve(sp.simplify((u_t - sp.diff(mode, z, 2) - f1 * mode) / mode), lam)
    lam0 = sp.expand(eig.subs(n, 0))
    d = sp.Symbol("d", positive=True)  # d = delta - 1 > 0
    (hc,) = sp.solve(lam0.subs(delta, 1 + d), h)
    hc = hc.subs(d, delta - 1)
    (h_thr,) = sp.solve(eig.subs(delta, 1 + d), h)
    (d_one,) = sp.solve(sp.Eq(hc.subs(delta, 1 + d), 1), d)
    return NeutralCurveDerivation(
        linear_rate=f1,
        det_oscillatory=det_osc,
        det_exponential=det_exp,
        det_linear=det_lin,
        roots_kh=roots,
        wavenumber=k_n,
        mode=mode,
        bc_residuals=bcs,
        eigenvalue=eig,
        growth_rate=lam0,
        h_c=hc,
        h_threshold=sp.factor(h_thr.subs(d, delta - 1)),
        hc_gt_one_below=1 + d_one,
    )


def eigenmode(n_: int = 0) -> sp.Expr:
    """The n-th eigenfunction ``cos((2n+1) pi z / (2h))`` of the linearised problem (symbolic).

    Args:
        n_: the mode index, an integer >= 0.

    Returns:
        The eigenfunction as a sympy expression in z and h.
    """
    return neutral_curve_derivation().mode.subs(n, _mode_index(n_))


def eigenvalue(n_: int = 0) -> sp.Expr:
    """The rate ``lambda_n(h, delta) = delta - 1 - (2n+1)^2 pi^2 / (4 h^2)`` (symbolic).

    Args:
        n_: the mode index, an integer >= 0.

    Returns:
        The rate as a sympy expression in h and delta.
    """
    return neutral_curve_derivation().eigenvalue.subs(n, _mode_index(n_))


def _mode_index(n_) -> int:
    if isinstance(n_, bool) or not isinstance(n_, int | np.integer) or n_ < 0:
        raise ValueError(f"mode index n must be an integer >= 0, got {n_!r}")
    return int(n_)


@lru_cache(maxsize=1)
def _numeric():
    dv = neutral_curve_derivation()
    n_f = sp.Symbol("n_f", real=True)
    return (
        sp.lambdify((h, delta, n_f), dv.eigenvalue.subs(n, n_f), "numpy"),
        sp.lambdify(delta, dv.h_c, "numpy"),
    )


def _finite(name: str, v) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite real number(s), got {v!r}")
    return arr


def growth_rate(h_, delta_, n: int = 0):
    """The rate ``lambda_n(h) = delta - 1 - (2n+1)^2 pi^2 / (4 h^2)`` of mode n (float path).

    Args:
        h_: the layer depth (> 0), float or array.
        delta_: the control parameter, float or array.
        n: the mode index, an integer >= 0.

    Returns:
        The rate, a float or an array.

    Raises:
        ValueError: for non-finite input, h <= 0 or a bad mode index.
    """
    hh, dd = _finite("h", h_), _finite("delta", delta_)
    if np.any(hh <= 0):
        raise ValueError(f"layer depth h must be > 0, got {h_!r}")
    lam_f, _ = _numeric()
    out = np.asarray(lam_f(hh, dd, float(_mode_index(n))), dtype=float)
    return float(out) if out.ndim == 0 else out


def neutral_curve(delta_):
    """``h_c(delta) = pi / (2 sqrt(delta - 1))`` of Eq. 7 for delta > 1; inf for delta <= 1.

    For delta <= 1 every mode has ``lambda_n < 0`` at all h: rho = 1 is stable at every depth.

    Args:
        delta_: the control parameter, float or array.

    Returns:
        h_c, a float or an array.

    Raises:
        ValueError: for a NaN delta.
    """
    dd = np.asarray(delta_, dtype=float)
    if np.any(np.isnan(dd)):
        raise ValueError(f"delta must not be NaN, got {delta_!r}")
    _, hc_f = _numeric()
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(dd > 1, hc_f(np.where(dd > 1, dd, 2.0)), np.inf)
    return float(out) if out.ndim == 0 else out


def mode_threshold(delta_, n: int = 0):
    """The depth ``(2n+1) h_c(delta)`` at which mode n turns unstable.

    Args:
        delta_: the control parameter, float or array.
        n: the mode index, an integer >= 0.

    Returns:
        The threshold depth (inf for delta <= 1).
    """
    return (2 * _mode_index(n) + 1) * neutral_curve(delta_)


def critical_delta_for_unit_hc() -> float:
    """The delta ``1 + pi^2/4`` where h_c = 1: h_c > 1 holds only below it.

    Returns:
        That delta as a float.
    """
    return float(neutral_curve_derivation().hc_gt_one_below)


@dataclass(frozen=True)
class ModeStability:
    """Linear stability of rho = 1 at one (delta, h): the rates of the first modes.

    Attributes:
        delta: the control parameter.
        h: the layer depth.
        rates: ``(lambda_0, lambda_1, ...)``.
        h_c: the neutral curve of Eq. 7 at delta.
    """

    delta: float
    h: float
    rates: tuple[float, ...]
    h_c: float

    @property
    def stable(self) -> bool:
        """True if the most dangerous mode decays (``lambda_0 < 0``)."""
        return self.rates[0] < 0

    @property
    def unstable_modes(self) -> int:
        """The number of growing modes among those computed."""
        return sum(r > 0 for r in self.rates)


def mode_stability(delta_: float, h_: float, n_modes: int = 4) -> ModeStability:
    """The rates ``lambda_0 .. lambda_{n_modes-1}`` and h_c at one point of the (delta, h) plane.

    Args:
        delta_: the control parameter (finite).
        h_: the layer depth (finite, > 0).
        n_modes: the number of modes.

    Returns:
        A :class:`ModeStability`.

    Raises:
        ValueError: for non-finite input or h <= 0.
    """
    if not math.isfinite(float(delta_)) or not math.isfinite(float(h_)) or h_ <= 0:
        raise ValueError(f"need finite delta and h > 0, got delta={delta_!r}, h={h_!r}")
    rates = tuple(growth_rate(h_, delta_, j) for j in range(_mode_index(n_modes)))
    return ModeStability(float(delta_), float(h_), rates, neutral_curve(float(delta_)))


__all__ = [
    "ModeStability",
    "NeutralCurveDerivation",
    "critical_delta_for_unit_hc",
    "eigenmode",
    "eigenvalue",
    "growth_rate",
    "mode_stability",
    "mode_threshold",
    "neutral_curve",
    "neutral_curve_derivation",
]
