"""Amplitude equation of a shallow chute (Eqs. 11-12), its saddle-node (fold) and its front.

The Galerkin projection of Eq. 4 onto the mode of Eq. 11, ``rho = 1 - A cos(pi z / 2h)``,
gives Eq. 12, ``A_t = lambda(h) A + lap A + 8 (2 - delta)/(3 pi) A^2 - (3/4) A^3`` with
``lambda(h) = delta - 1 - pi^2 / (4 h^2)`` (:func:`galerkin_projection`,
:func:`amplitude_coefficients`). Its uniform states fold at a depth h_sn, the
amplitude-equation approximation of the existence limit h_s of Eq. 8 (:func:`fold_derivation`,
:func:`amplitude_fold`, :func:`compare_fold_with_existence_limit`), and in the bistable band
h_sn < h < h_c it has an exact logistic front (:func:`front_derivation`,
:func:`amplitude_front`, :func:`amplitude_maxwell_depth`).

Classes: :class:`GalerkinProjection`, :class:`AmplitudeCoefficients`, :class:`FoldDerivation`,
:class:`AmplitudeFold`, :class:`FoldComparison`, :class:`FrontDerivation`,
:class:`AmplitudeFront`. The derivation and its validity are described in the how-to page
on the methods of :mod:`theory`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .model import reaction
from .symbols import A, delta, h, t, x, xi, y, z

A_xyt = sp.Function("A")(x, y, t)  # slowly varying amplitude of Eq. (11)
mode = sp.cos(sp.pi * z / (2 * h))  # the most dangerous mode of the linear problem
lam = sp.Symbol("lambda", real=True)  # the growth rate lambda(h) as a free symbol
s_two = sp.Symbol("s", positive=True)  # s = 2 - delta, distance from delta = 2


# ---------------------------------------------------------------------------- Galerkin


@dataclass(frozen=True)
class GalerkinProjection:
    """Steps of the projection of Eq. 4 onto the mode of Eq. 11 (sympy expressions).

    Attributes:
        ansatz: ``rho = 1 - A(x, y, t) cos(pi z / 2h)``.
        boundary: ``(rho(-h) - 1, rho_z(0))``, both zero: the boundary conditions at the bed
            and at the free surface.
        residual: ``rho_t - lap rho - f(rho)`` of Eq. 4 for the ansatz.
        mode_integrals: ``{n: int_{-h}^0 cos^n dz}`` for n = 2, 3, 4.
        norm: ``int_{-h}^0 cos^2 dz``.
        projected: ``int residual cos dz / norm``; setting it to zero gives the amplitude equation.
        rhs: ``A_t`` solved from ``projected = 0``.
    """

    ansatz: sp.Expr
    boundary: tuple[sp.Expr, sp.Expr]
    residual: sp.Expr
    mode_integrals: dict[int, sp.Expr]
    norm: sp.Expr
    projected: sp.Expr
    rhs: sp.Expr


@lru_cache(maxsize=1)
def galerkin_projection() -> GalerkinProjection:
    """Project Eq. 4 (with :func:`theory.model.reaction`) onto ``cos(pi z / 2h)``.

    Returns:
        The :class:`GalerkinProjection` with every step (cached).
    """
    rho_ = 1 - A_xyt * mode
    boundary = (sp.simplify(rho_.subs(z, -h) - 1), sp.simplify(rho_.diff(z).subs(z, 0)))
    lap = rho_.diff(x, 2) + rho_.diff(y, 2) + rho_.diff(z, 2)
    residual = sp.expand(rho_.diff(t) - lap - reaction(rho_, delta))
    # the residual is a polynomial in cos(k z): project it power by power
    c = sp.Symbol("c")
    poly = sp.Poly(residual.subs(mode, c), c)
    ints = {n: sp.integrate(mode**n, (z, -h, 0)) for n in range(1, poly.degree() + 2)}
    norm = ints[2]
    projected = sum(coef * ints[m[0] + 1] for m, coef in poly.terms()) / norm
    projected = sp.expand(projected)
    rhs = sp.solve(sp.Eq(projected, 0), A_xyt.diff(t))[0]
    return GalerkinProjection(rho_, boundary, residual,
                              {n: ints[n] for n in (2, 3, 4)}, norm, projected, sp.expand(rhs))


@dataclass(frozen=True)
class AmplitudeCoefficients:
    """Coefficients of Eq. 12, ``A_t = lambda A + lap A + quadratic A^2 - cubic A^3`` (sympy).

    Attributes:
        lambda_: the linear growth rate ``lambda(h)``, in delta and h.
        quadratic: coefficient of ``A^2``.
        cubic: coefficient of ``-A^3`` (the minus sign of Eq. 12 is not included).
        diffusion: coefficient of ``lap_perp A`` (1).
        equation: sympy ``Eq`` of Eq. 12 for ``A(x, y, t)``.
    """

    lambda_: sp.Expr
    quadratic: sp.Expr
    cubic: sp.Expr
    diffusion: sp.Expr
    equation: sp.Eq


@lru_cache(maxsize=1)
def amplitude_coefficients() -> AmplitudeCoefficients:
    """Coefficients of the amplitude equation (Eq. 12), from :func:`galerkin_projection`.

    Returns:
        The :class:`AmplitudeCoefficients` (cached).

    Raises:
        RuntimeError: if the projection produced a term Eq. 12 lacks, or anisotropic diffusion.
    """
    rhs = galerkin_projection().rhs
    Lx, Ly = sp.symbols("L_x L_y")  # stand-ins for A_xx and A_yy
    flat = rhs.subs({A_xyt.diff(x, 2): Lx, A_xyt.diff(y, 2): Ly}).subs(A_xyt, A)
    p = sp.Poly(flat, A, Lx, Ly)
    coef = {m: sp.simplify(cf) for m, cf in p.terms()}
    expected = {(1, 0, 0), (2, 0, 0), (3, 0, 0), (0, 1, 0), (0, 0, 1)}
    if set(coef) != expected:  # would mean the projection produced a term Eq. (12) lacks
        raise RuntimeError(f"unexpected monomials in the projected equation: {sorted(coef)}")
    if sp.simplify(coef[0, 1, 0] - coef[0, 0, 1]) != 0:
        raise RuntimeError("projected diffusion is anisotropic in x and y")
    lam_, b, c = coef[1, 0, 0], coef[2, 0, 0], -coef[3, 0, 0]
    lap = A_xyt.diff(x, 2) + A_xyt.diff(y, 2)
    eq = sp.Eq(A_xyt.diff(t), lam_ * A_xyt + coef[0, 1, 0] * lap + b * A_xyt**2 - c * A_xyt**3)
    return AmplitudeCoefficients(lam_, sp.factor(b), c, coef[0, 1, 0], eq)


# ---------------------------------------------------------------------------- fold


@dataclass(frozen=True)
class FoldDerivation:
    """Saddle-node of the uniform amplitude equation ``lambda + b A - c A^2 = 0`` (sympy).

    Attributes:
        lambda_sn: ``-b^2 / (4 c)``.
        A_sn: ``b / (2 c)``, the amplitude at the fold.
        h_sn: the depth where ``lambda(h) = lambda_sn`` (valid for delta_star < delta < 2).
        delta_star: below it ``lambda(h) < lambda_sn`` at every h: no fold, h_sn = inf.
        h_c: ``lambda(h_c) = 0``, the neutral curve of Eq. 7 (valid for delta > 1).
        gap_coefficient: C in ``h_c - h_sn = C (2 - delta)^2 + O((2 - delta)^3)``.
    """

    lambda_sn: sp.Expr
    A_sn: sp.Expr
    h_sn: sp.Expr
    delta_star: sp.Expr
    h_c: sp.Expr
    gap_coefficient: sp.Expr


@lru_cache(maxsize=1)
def fold_derivation() -> FoldDerivation:
    """Derive the fold of the uniform amplitude equation from :func:`amplitude_coefficients`.

    Returns:
        The :class:`FoldDerivation` (cached).

    Raises:
        RuntimeError: if the solved h_sn does not satisfy ``lambda(h_sn) = lambda_sn``.
    """
    co = amplitude_coefficients()
    b, c = co.quadratic, co.cubic
    branch = lam + b * A - c * A**2  # A_t / A for uniform A != 0
    disc = sp.discriminant(branch, A)
    lam_sn = sp.solve(sp.Eq(disc, 0), lam)[0]
    A_sn = sp.solve(sp.Eq(branch.subs(lam, lam_sn), 0), A)[0]  # double root
    # lambda(h) = lambda_sn, solved for q = pi^2 / (4 h^2) > 0, i.e. h = pi / (2 sqrt(q))
    q = sp.Symbol("q", positive=True)
    radicand = sp.solve(sp.Eq(co.lambda_.subs(h, sp.pi / (2 * sp.sqrt(q))), lam_sn), q)[0]
    h_sn = sp.pi / (2 * sp.sqrt(radicand))
    if sp.simplify(co.lambda_.subs(h, h_sn) - lam_sn) != 0:
        raise RuntimeError("h_sn does not solve lambda(h) = lambda_sn")
    roots = sp.solve(sp.Eq(radicand, 0), delta)
    delta_star = next(r for r in roots if 0 < float(r) < 1)
    h_c = sp.pi / (2 * sp.sqrt(sp.solve(sp.Eq(co.lambda_.subs(h, sp.pi / (2 * sp.sqrt(q))), 0),
                                        q)[0]))  # lambda(h_c) = 0, Eq. (7)
    gap = sp.series((h_c - h_sn).subs(delta, 2 - s_two), s_two, 0, 3).removeO()
    return FoldDerivation(sp.factor(lam_sn), sp.factor(A_sn), h_sn, sp.simplify(delta_star),
                          h_c, sp.simplify(gap.coeff(s_two, 2)))


@lru_cache(maxsize=1)
def _fold_numeric():
    fd = fold_derivation()
    return (sp.lambdify(delta, fd.h_sn, "numpy"), sp.lambdify(delta, fd.A_sn, "numpy"),
            sp.lambdify(delta, fd.h_c, "numpy"), float(fd.delta_star))


@dataclass(frozen=True)
class AmplitudeFold:
    """Result of :func:`amplitude_fold` (floats, or arrays for an array delta).

    Attributes:
        delta: the control parameter.
        h: h_sn, the minimal depth of a uniform stationary A > 0 state of Eq. 12 (inf for
            delta <= delta_star; h_c for delta >= 2).
        A: the amplitude at that depth, ``b/(2c)`` (0 for delta >= 2; nan if there is no fold).
        h_c: the neutral curve of Eq. 7 (inf for delta <= 1).
        supercritical: True for delta >= 2, where the A > 0 branch grows from A = 0 at h_c.
    """

    delta: float | np.ndarray
    h: float | np.ndarray
    A: float | np.ndarray
    h_c: float | np.ndarray
    supercritical: bool | np.ndarray


def amplitude_fold(delta_) -> AmplitudeFold:
    """The saddle-node h_sn(delta) of the uniform amplitude equation (Eq. 12).

    It is the amplitude-equation approximation of the existence limit h_s of Eq. 8. Where no
    A > 0 stationary state exists at any depth (delta <= delta_star, about 0.331) ``h`` is inf
    and ``A`` nan.

    Args:
        delta_: any finite real delta, or an array of them.

    Returns:
        An :class:`AmplitudeFold` (floats for a scalar delta, arrays otherwise).

    Raises:
        ValueError: for a NaN or infinite delta.
    """
    d = np.asarray(delta_, dtype=float)
    if not np.all(np.isfinite(d)):
        raise ValueError(f"delta must be finite real numbers, got {delta_!r}")
    h_fn, A_fn, hc_fn, d_star = _fold_numeric()
    with np.errstate(invalid="ignore", divide="ignore"):
        h_c = np.where(d > 1, hc_fn(np.where(d > 1, d, 2.0)), np.inf)
        sub = d < 2
        has_fold = sub & (d > d_star)
        h_sn = np.where(has_fold, h_fn(np.where(has_fold, d, 1.0)), np.inf)
        h_out = np.where(sub, h_sn, h_c)
        A_out = np.where(has_fold, A_fn(d), np.where(sub, np.nan, 0.0))
    out = (d, h_out, A_out, h_c, ~sub)
    if d.ndim == 0:
        return AmplitudeFold(float(d), float(h_out), float(A_out), float(h_c), bool(~sub))
    return AmplitudeFold(*out)


# ---------------------------------------------------------------------------- vs Eq. (8)


@dataclass(frozen=True)
class FoldComparison:
    """h_sn of the amplitude equation against the exact h_s of Eq. 8, by delta (arrays).

    Attributes:
        delta: the control parameters.
        h_sn: the fold depth of :func:`amplitude_fold`.
        h_s: the existence limit of :func:`theory.existence_limit`.
        rel_error: ``(h_sn - h_s) / h_s``.
    """

    delta: np.ndarray
    h_sn: np.ndarray
    h_s: np.ndarray
    rel_error: np.ndarray  # (h_sn - h_s) / h_s


def compare_fold_with_existence_limit(deltas) -> FoldComparison:
    """Compare h_sn(delta) with the exact :func:`theory.existence_limit` (delta > 1/2).

    The exact solver of :mod:`theory.stationary` is imported on call, not at module load.

    Args:
        deltas: a delta or an array of them, each finite and > 1/2.

    Returns:
        A :class:`FoldComparison`.

    Raises:
        ValueError: if a delta is not finite or is <= 1/2.
    """
    from .stationary import existence_limit

    d = np.atleast_1d(np.asarray(deltas, dtype=float))
    if not np.all(np.isfinite(d)) or np.any(d <= 0.5):
        raise ValueError(f"deltas must be finite and > 1/2 (where h_s exists), got {deltas!r}")
    h_sn = np.asarray(amplitude_fold(d).h, dtype=float)
    h_s = np.array([float(existence_limit(float(di)).h_s) for di in d])
    return FoldComparison(d, h_sn, h_s, (h_sn - h_s) / h_s)


# ---------------------------------------------------------------------------- front


@dataclass(frozen=True)
class FrontDerivation:
    """Travelling front of the one-dimensional amplitude equation (Eq. 12 in x, sympy).

    In the bistable band (``lambda < 0 < b^2 + 4 c lambda``, delta < 2) the uniform states are
    A = 0, A_1 and A_2, with ``0 < A_1 < A_2`` the roots of ``c A^2 - b A - lambda = 0``; 0 and
    A_2 are stable.

    Attributes:
        ansatz: ``A = A_2 / (1 + exp(kappa (x - v t)))``, flowing A_2 behind, static 0 ahead.
        reaction: ``lambda A + b A^2 - c A^3 = -c A (A - A_1)(A - A_2)``.
        roots: ``(A_1, A_2) = (b -+ sqrt(b^2 + 4 c lambda)) / (2 c)``.
        residual: ``A_t - A_xx - reaction`` for the ansatz, divided by ``A_2 phi (1 - phi)``
            with ``phi = 1/(1 + exp(kappa xi))``; linear in phi, both coefficients vanish.
        kappa: ``A_2 sqrt(c/2)``, in A_1, A_2, c.
        v: ``sqrt(c/2) (A_2 - 2 A_1)``; v > 0 means the flowing state invades the static layer.
        v_lambda: v in lambda, b, c.
        lambda_maxwell: the lambda where v = 0 (``A_2 = 2 A_1``): ``-2 b^2 / (9 c)``.
        h_maxwell: the depth where ``lambda(h) = lambda_maxwell``, a function of delta.
    """

    ansatz: sp.Expr
    reaction: sp.Expr
    roots: tuple[sp.Expr, sp.Expr]
    residual: sp.Expr
    kappa: sp.Expr
    v: sp.Expr
    v_lambda: sp.Expr
    lambda_maxwell: sp.Expr
    h_maxwell: sp.Expr


_A1, _A2 = sp.symbols("A_1 A_2", positive=True)
_kappa, _v = sp.Symbol("kappa", positive=True), sp.Symbol("v", real=True)
_phi = sp.Symbol("phi", positive=True)


@lru_cache(maxsize=1)
def front_derivation() -> FrontDerivation:
    """Derive the exact front of the 1D amplitude equation by substituting the logistic ansatz.

    Returns:
        The :class:`FrontDerivation` (cached).

    Raises:
        RuntimeError: if a step of the derivation does not close as expected.
    """
    co = amplitude_coefficients()
    c = co.cubic
    b_, c_ = sp.symbols("b c", positive=True)
    # Vieta: c A^2 - b A - lambda = c (A - A_1)(A - A_2), so b = c (A_1 + A_2), lambda = -c A_1 A_2
    vieta = {b_: c_ * (_A1 + _A2), lam: -c_ * _A1 * _A2}
    reaction = lam * A + b_ * A**2 - c_ * A**3
    if sp.expand(reaction.subs(vieta) + c_ * A * (A - _A1) * (A - _A2)) != 0:
        raise RuntimeError("the reaction does not factor through its roots")
    # A(x, t) = G(xi), xi = x - v t: A_t = -v G', A_xx = G''
    G = _A2 / (1 + sp.exp(_kappa * xi))
    res = -_v * G.diff(xi) - G.diff(xi, 2) - reaction.subs(vieta).subs(A, G)
    # phi = 1/(1 + E), E = exp(kappa xi) = (1 - phi)/phi: the residual is A_2 phi (1 - phi) P(phi)
    E = sp.Symbol("E", positive=True)
    res = sp.together(res.subs(sp.exp(_kappa * xi), E).subs(E, (1 - _phi) / _phi))
    P = sp.factor(sp.simplify(res / (_A2 * _phi * (1 - _phi))))
    poly = sp.Poly(sp.expand(P), _phi)
    if poly.degree() > 1:
        raise RuntimeError(f"the logistic ansatz leaves a residual of degree {poly.degree()}")
    sols = sp.solve(poly.coeffs(), [_kappa, _v], dict=True)
    if len(sols) != 1:
        raise RuntimeError(f"expected one front with kappa > 0, got {sols}")
    kappa_, v_ = sp.simplify(sols[0][_kappa]), sp.simplify(sols[0][_v])
    disc = sp.sqrt(b_**2 + 4 * c_ * lam)
    roots = ((b_ - disc) / (2 * c_), (b_ + disc) / (2 * c_))
    v_lam = sp.simplify(v_.subs({_A1: roots[0], _A2: roots[1]}))
    lam_m = sp.solve(sp.Eq(v_lam, 0), lam)
    if len(lam_m) != 1:
        raise RuntimeError(f"expected one Maxwell point, got {lam_m}")
    lam_m = sp.factor(lam_m[0].subs({b_: co.quadratic, c_: c}))
    q = sp.Symbol("q", positive=True)  # q = pi^2/(4 h^2), as in fold_derivation
    radicand = sp.solve(sp.Eq(co.lambda_.subs(h, sp.pi / (2 * sp.sqrt(q))), lam_m), q)[0]
    h_m = sp.pi / (2 * sp.sqrt(radicand))
    if sp.simplify(co.lambda_.subs(h, h_m) - lam_m) != 0:
        raise RuntimeError("h_maxwell does not solve lambda(h) = lambda_maxwell")
    ansatz = G.subs(xi, x - _v * t)
    return FrontDerivation(ansatz, reaction, roots, sp.simplify(P), kappa_, v_, v_lam, lam_m,
                           h_m)


@dataclass(frozen=True)
class AmplitudeFront:
    """Result of :func:`amplitude_front`: the exact front of the 1D amplitude equation.

    Unpacks as ``(A_1, A_2, v, kappa)``.

    Attributes:
        delta: the control parameter.
        h: the layer depth.
        lambda_: ``lambda(h) < 0``.
        A_1: the unstable (threshold) uniform state, ``0 < A_1 < A_2``.
        A_2: the stable flowing uniform state.
        v: the front speed ``sqrt(c/2) (A_2 - 2 A_1)``: > 0 the flowing region spreads into the
            static layer, < 0 it shrinks, 0 at the Maxwell depth.
        kappa: the inverse width ``A_2 sqrt(c/2)`` of ``A = A_2 / (1 + exp(kappa (x - v t)))``.
    """

    delta: float
    h: float
    lambda_: float
    A_1: float
    A_2: float
    v: float
    kappa: float

    def __iter__(self):
        return iter((self.A_1, self.A_2, self.v, self.kappa))


@lru_cache(maxsize=1)
def _front_numeric():
    fd, co = front_derivation(), amplitude_coefficients()
    b_, c_ = sp.symbols("b c", positive=True)
    sub = {b_: co.quadratic, c_: co.cubic}
    args = (delta, h)
    roots = [sp.lambdify(args, r.subs(sub).subs(lam, co.lambda_), "math") for r in fd.roots]
    return (sp.lambdify(args, co.lambda_, "math"), sp.lambdify(delta, co.quadratic, "math"),
            float(co.cubic), roots,
            sp.lambdify((_A1, _A2), fd.v.subs(c_, co.cubic), "math"),
            sp.lambdify(_A2, fd.kappa.subs(c_, co.cubic), "math"),
            sp.lambdify(delta, fd.h_maxwell, "math"), sp.lambdify(delta, fd.lambda_maxwell,
                                                                   "math"))


def amplitude_front(delta_: float, h_: float) -> AmplitudeFront:
    """The travelling front of Eq. 12 in x between the flowing state A_2 and A = 0.

    Defined in the bistable band of the amplitude equation, h_sn(delta) < h < h_c(delta) with
    delta < 2 (:func:`amplitude_fold`).

    Args:
        delta_: the control parameter, finite and < 2.
        h_: the layer depth, positive and finite.

    Returns:
        An :class:`AmplitudeFront`.

    Raises:
        ValueError: outside the bistable band (the message names the valid depths).
    """
    d, hv = float(delta_), float(h_)
    if not (np.isfinite(d) and np.isfinite(hv) and hv > 0):
        raise ValueError(f"delta must be finite and h positive and finite, got {delta_!r}, "
                         f"{h_!r}")
    lam_fn, b_fn, c, roots, v_fn, k_fn, _, _ = _front_numeric()
    fold = amplitude_fold(d)
    if d >= 2:
        raise ValueError(f"delta = {d} >= 2: the quadratic coefficient 8(2 - delta)/(3 pi) is "
                         f"<= 0, the AE is not bistable (supercritical at h_c) and has no "
                         f"front between A_2 and 0")
    lam_h = lam_fn(d, hv)
    if not (lam_h < 0 and b_fn(d) ** 2 + 4 * c * lam_h > 0):
        raise ValueError(f"h = {hv} is outside the AE's bistable band at delta = {d}: need "
                         f"h_sn = {fold.h:.12g} < h < h_c = {fold.h_c:.12g} "
                         f"(lambda(h) = {lam_h:.6g})")
    a1, a2 = (r(d, hv) for r in roots)
    return AmplitudeFront(d, hv, lam_h, a1, a2, v_fn(a1, a2), k_fn(a2))


def amplitude_maxwell_depth(delta_: float) -> float:
    """The depth h_M where the amplitude-equation front stands still (v = 0, ``A_2 = 2 A_1``).

    ``lambda(h_M) = -2 b^2/(9 c)``, i.e. ``h_M = pi / (2 sqrt(delta - 1 + 2 b^2/(9 c)))``,
    between h_sn and h_c: for h_sn < h < h_M a flowing region shrinks, for h_M < h < h_c it
    spreads.

    Args:
        delta_: the control parameter, finite and < 2.

    Returns:
        h_M as a float; inf where ``delta - 1 + 2 b^2/(9c) <= 0`` (every depth has v < 0).

    Raises:
        ValueError: for a non-finite delta or delta >= 2 (no bistable band).
    """
    d = float(delta_)
    if not np.isfinite(d):
        raise ValueError(f"delta must be finite, got {delta_!r}")
    if d >= 2:
        raise ValueError(f"delta = {d} >= 2: the AE has no bistable band, hence no Maxwell "
                         f"depth")
    *_, h_fn, lam_m_fn = _front_numeric()
    return h_fn(d) if d - 1 - lam_m_fn(d) > 0 else np.inf


__all__ = [
    "AmplitudeCoefficients",
    "AmplitudeFold",
    "AmplitudeFront",
    "FoldComparison",
    "FoldDerivation",
    "FrontDerivation",
    "GalerkinProjection",
    "amplitude_coefficients",
    "amplitude_fold",
    "amplitude_front",
    "amplitude_maxwell_depth",
    "compare_fold_with_existence_limit",
    "fold_derivation",
    "front_derivation",
    "galerkin_projection",
]
