"""Velocity profile (Eq. 9) and flux (Eq. 10) of a stationary chute flow.

A steady flow uniform in x has no inertia, so the x-momentum balance of Eq. 1 is the static
one of Eq. 5; with the xz component of Eq. 2 and the static shear of Eq. 6 it gives Eq. 9,
``eta v_x,z = g sin(varphi) (1 - rho) z`` (:func:`velocity_derivation`). Swapping the order
of the double integral of Eq. 10 gives ``J = -(g sin(varphi)/eta) int_{-h}^0 z^2 (1 - rho) dz``
and, for the ansatz of Eq. 11, ``J = -alpha h^3 A`` with the alpha of Eq. 13
(:func:`flux_derivation`). Two readings of the signs are derived: ``"paper"`` (Eqs. 5-10 as
printed, flow toward -x) and ``"consistent"`` (tension-positive, x downhill, as Eq. 13 uses);
the float functions take ``convention="paper"`` or ``"downhill"``.

Float path: :func:`velocity_profile` and :func:`flux` integrate a sampled profile by a cubic
spline (any grid, O(dz^4)) or by Chebyshev interpolation on :func:`chebyshev_grid`
(spectral); :func:`flux_of_ansatz` is the closed form for Eq. 11.

Classes: :class:`VelocityDerivation`, :class:`FluxDerivation`. The sign question is described
in the how-to page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import sympy as sp

from .stress import stress_tensor
from .symbols import A, eta, g, h, varphi, x, y, z

Reading = Literal["paper", "consistent"]
Convention = Literal["paper", "downhill"]
Method = Literal["spline", "chebyshev"]

# profiles of the derivation: functions of the depth coordinate z
rho_of_z = sp.Function("rho")(z)
v_x = sp.Function("v_x")(z)
zp = sp.Symbol("z'", real=True)  # integration variable of the inner integral of Eq. (10)

# d_j sigma_xj = X g sin(varphi) in each reading: "paper" is Eq. (5) as printed; "consistent"
# is Eq. (1) tension-positive, d_j sigma_xj + g_x = 0, with x downhill (g_x = +g sin varphi)
_X_SIGN = {"paper": 1, "consistent": -1}


# ---------------------------------------------------------------------------- derivation


@dataclass(frozen=True)
class VelocityDerivation:
    """Steps of the derivation of Eq. 9.

    Attributes:
        reading: ``"paper"`` or ``"consistent"``, the sign reading derived.
        sigma0_xz: the static shear stress (Eq. 5 with ``sigma0_xx,x = 0``, zero at z = 0; Eq. 6).
        sigma_xz: the total shear stress of the steady flow (Eq. 1, the same balance as statics).
        sigma_xz_eq2: the xz component of Eq. 2 for ``v = (v_x(z), 0, 0)``.
        equation: ``Eq(eta v_x'(z), ...)``, Eq. 9.
        no_slip: ``Eq(v_x(-h), 0)``, the bottom condition Eq. 10 implies.
        velocity: ``v_x(z) = (1/eta) int_{-h}^z [rhs of Eq. 9](z') dz'`` (unevaluated).
        inertia: the x component of ``(v . grad) v`` (zero: why Eq. 1 reduces to statics).
    """

    reading: str
    sigma0_xz: sp.Expr
    sigma_xz: sp.Expr
    sigma_xz_eq2: sp.Expr
    equation: sp.Eq
    no_slip: sp.Eq
    velocity: sp.Expr
    inertia: sp.Expr


def _check_reading(reading: str) -> int:
    if reading not in _X_SIGN:
        raise ValueError(f"reading must be one of {sorted(_X_SIGN)}, got {reading!r}")
    return _X_SIGN[reading]


def _shear_from_balance(rhs: sp.Expr) -> sp.Expr:
    """Solve d sigma_xz/dz = rhs with sigma_xz(0) = 0 (traction-free free surface)."""
    s = sp.Function("sigma_xz")
    sol = sp.dsolve(sp.Eq(s(z).diff(z), rhs), s(z), ics={s(0): 0})
    return sp.expand(sol.rhs)


@lru_cache(maxsize=2)
def velocity_derivation(reading: Reading = "paper") -> VelocityDerivation:
    """Derive Eq. 9 from Eqs. 1, 2 and 5 for a steady flow uniform in x.

    Args:
        reading: ``"paper"``, the signs of Eq. 5 as printed (gives Eq. 9 exactly as printed);
            ``"consistent"``, tension-positive stresses with x downhill, the reading in which
            Eq. 13 holds (gives ``eta v_x,z = -g sin(varphi) (1 - rho) z``, ``v_x >= 0``).

    Returns:
        The :class:`VelocityDerivation` (cached).

    Raises:
        ValueError: for an unknown reading.
    """
    X = _check_reading(reading)
    gx_term = X * g * sp.sin(varphi)  # d_j sigma_xj in both statics and steady flow
    sigma0_xz = _shear_from_balance(gx_term)
    # Eq. (1) for v = (v_x(z), 0, 0): inertia (v . grad) v_x = v_x d_x v_x vanishes
    vel = sp.Matrix([v_x, 0, 0])
    inertia = sum(vel[j] * sp.diff(vel[0], c) for j, c in enumerate((x, y, z)))
    # Eq. (1), rho_0 = 1, steady: D v_x/Dt = d_j sigma_xj + g_x, i.e. d_z sigma_xz = X g sin + Dv/Dt
    sigma_xz = _shear_from_balance(gx_term + inertia)
    # Eq. (2), xz component: only v_x,z = grad_v[0, 2] is non-zero
    grad_v = sp.zeros(3, 3)
    grad_v[0, 2] = v_x.diff(z)
    sigma0 = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"s0_{i}{j}"))
    sigma0[0, 2] = sigma0[2, 0] = sigma0_xz
    sigma_eq2 = stress_tensor(rho_of_z, sigma0, grad_v)[0, 2]
    dv = sp.solve(sp.Eq(sigma_eq2, sigma_xz), v_x.diff(z))[0]
    rhs = sp.factor(eta * dv)
    velocity = sp.Integral(rhs.subs(z, zp), (zp, -h, z)) / eta
    return VelocityDerivation(
        reading, sigma0_xz, sigma_xz, sp.expand(sigma_eq2),
        sp.Eq(eta * v_x.diff(z), rhs), sp.Eq(v_x.subs(z, -h), 0), velocity, inertia,
    )


@dataclass(frozen=True)
class FluxDerivation:
    """Steps of the reduction of Eq. 10.

    Attributes:
        reading: ``"paper"`` or ``"consistent"``, the sign reading derived.
        double_integral: J as printed in Eq. 10, ``int_{-h}^0 int_{-h}^z (.) dz' dz``
            (unevaluated).
        swapped: the same integral with the order swapped, ``int_{-h}^0 (.)(z') L(z') dz'``.
        length: ``L(z') = int_{z'}^0 dz = -z'``, the z-length of the swapped region.
        single_integral: ``J = -(g sin varphi / eta) int_{-h}^0 z^2 (1 - rho) dz``
            (unevaluated).
        ansatz_flux: J for ``1 - rho = A cos(pi z / 2h)`` (Eq. 11), evaluated.
        alpha: ``|J| / (h^3 A)`` for the ansatz, the alpha of Eq. 13.
    """

    reading: str
    double_integral: sp.Expr
    swapped: sp.Expr
    length: sp.Expr
    single_integral: sp.Expr
    ansatz_flux: sp.Expr
    alpha: sp.Expr


@lru_cache(maxsize=2)
def flux_derivation(reading: Reading = "paper") -> FluxDerivation:
    """Derive the single-integral form of Eq. 10 and the flux of the ansatz of Eq. 11.

    The inner integrand ``q(z') = v_x'(z')`` is the right-hand side of Eq. 9 over eta; over the
    triangle ``-h <= z' <= z <= 0``, ``int dz int_{-h}^z q dz' = int q(z') L(z') dz'`` with
    ``L(z') = int_{z'}^0 dz``.

    Args:
        reading: ``"paper"`` or ``"consistent"``, as in :func:`velocity_derivation`.

    Returns:
        The :class:`FluxDerivation` (cached).
    """
    vd = velocity_derivation(reading)
    q = (vd.equation.rhs / eta).subs(z, zp)
    double = sp.Integral(q, (zp, -h, z), (z, -h, 0))
    length = sp.integrate(1, (z, zp, 0))
    swapped = sp.Integral(sp.factor(q * length), (zp, -h, 0))
    single = sp.Integral(swapped.function.subs(zp, z), (z, -h, 0))  # rename z' -> z
    ansatz = single.function.subs(rho_of_z, 1 - A * sp.cos(sp.pi * z / (2 * h)))
    J_ansatz = sp.factor(sp.integrate(sp.expand(ansatz), (z, -h, 0)))
    ratio = sp.factor(sp.simplify(J_ansatz / (h**3 * A)))
    # alpha > 0 is the magnitude for an inclination 0 < varphi < pi/2
    alpha = ratio if ratio.subs({g: 1, eta: 1, varphi: sp.pi / 4}) > 0 else -ratio
    return FluxDerivation(reading, double, swapped, length, single, J_ansatz, alpha)


# ---------------------------------------------------------------------------- float path


def chebyshev_grid(h_: float, n: int) -> np.ndarray:
    """n Chebyshev-Lobatto points on [-h, 0], increasing (``z[0] = -h``, ``z[-1] = 0``).

    Args:
        h_: the layer depth (> 0).
        n: the number of points (an integer >= 3).

    Returns:
        The grid as an array.

    Raises:
        ValueError: for a bad h or n.
    """
    h_ = _check_positive(h_, "h")
    if not isinstance(n, int | np.integer) or n < 3:
        raise ValueError(f"n must be an integer >= 3, got {n!r}")
    j = np.arange(n)
    zz = -0.5 * h_ * (1.0 + np.cos(np.pi * j / (n - 1)))
    zz[0], zz[-1] = -h_, 0.0
    return zz


def _check_positive(val, name: str) -> float:
    try:
        f = float(val)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {val!r}") from None
    if not math.isfinite(f) or f <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {val!r}")
    return f


def _check_profile(z_, rho_, method: str) -> tuple[np.ndarray, np.ndarray, float]:
    zz = np.asarray(z_, dtype=float)
    rr = np.asarray(rho_, dtype=float)
    if zz.ndim != 1 or rr.shape != zz.shape:
        raise ValueError(f"z and rho must be 1-D arrays of equal length, got shapes "
                         f"{zz.shape} and {rr.shape}")
    if zz.size < 4:
        raise ValueError(f"need at least 4 grid points, got {zz.size}")
    if not (np.all(np.isfinite(zz)) and np.all(np.isfinite(rr))):
        raise ValueError("z and rho must be finite (got NaN or inf)")
    if np.any(np.diff(zz) <= 0):
        raise ValueError("z must be strictly increasing from the bed z = -h to the surface z = 0")
    h_ = -zz[0]
    if h_ <= 0 or abs(zz[-1]) > 1e-12 * h_:
        raise ValueError(f"z must span [-h, 0] with h > 0 (bed to free surface), got "
                         f"[{zz[0]}, {zz[-1]}]")
    # rho is an order parameter in [0, 1]; allow round-off of a numerical profile
    if np.any(rr < -1e-9) or np.any(rr > 1 + 1e-9):
        raise ValueError(f"rho must lie in [0, 1], got values in [{rr.min()}, {rr.max()}]")
    if method == "chebyshev":
        if not np.allclose(zz, chebyshev_grid(h_, zz.size), rtol=0, atol=1e-12 * h_):
            raise ValueError("method='chebyshev' needs the Chebyshev-Lobatto grid of "
                             "chebyshev_grid(h, n); use method='spline' for other grids")
    elif method != "spline":
        raise ValueError(f"method must be 'spline' or 'chebyshev', got {method!r}")
    return zz, rr, h_


def _sign(convention: str) -> float:
    if convention == "paper":
        return 1.0
    if convention == "downhill":
        return -1.0
    raise ValueError(f"convention must be 'paper' or 'downhill', got {convention!r}")


def check_gsin(gsin_over_eta) -> float:
    """Check the velocity scale ``g sin(varphi) / eta``.

    Args:
        gsin_over_eta: the value to check.

    Returns:
        It as a float.

    Raises:
        ValueError: unless it is a finite real number >= 0.
    """
    try:
        G = float(gsin_over_eta)
    except (TypeError, ValueError):
        raise ValueError(f"gsin_over_eta must be a real number, got {gsin_over_eta!r}") from None
    if not math.isfinite(G) or G < 0:
        raise ValueError(f"gsin_over_eta = g sin(varphi)/eta must be finite and >= 0, got {G}")
    return G


def _cumulative(zz: np.ndarray, f: np.ndarray, h_: float, method: str) -> np.ndarray:
    """int_{-h}^{z_i} f dz at every grid point."""
    if method == "spline":
        from scipy.interpolate import CubicSpline

        return CubicSpline(zz, f, bc_type="not-a-knot").antiderivative()(zz)
    cheb = np.polynomial.Chebyshev.fit(zz, f, deg=zz.size - 1, domain=[-h_, 0.0])
    return cheb.integ(lbnd=-h_)(zz)


def _definite(zz: np.ndarray, f: np.ndarray, h_: float, method: str) -> float:
    """int_{-h}^0 f dz."""
    if method == "spline":
        from scipy.interpolate import CubicSpline

        return float(CubicSpline(zz, f, bc_type="not-a-knot").integrate(-h_, 0.0))
    cheb = np.polynomial.Chebyshev.fit(zz, f, deg=zz.size - 1, domain=[-h_, 0.0])
    return float(cheb.integ(lbnd=-h_)(0.0))


def velocity_profile(
    z_, rho_, gsin_over_eta: float = 1.0, method: Method = "spline",
    convention: Convention = "paper",
) -> np.ndarray:
    """v_x(z) of Eq. 9 with ``v_x(-h) = 0``, for a profile rho(z) sampled on z in [-h, 0].

    ``v_x(z) = (g sin varphi / eta) int_{-h}^z (1 - rho(z')) z' dz'``.

    Args:
        z_: the grid, strictly increasing from -h to 0.
        rho_: the profile on it, in [0, 1].
        gsin_over_eta: ``g sin(varphi) / eta``.
        method: ``"spline"`` (any grid, error O(dz^4)) or ``"chebyshev"`` (the grid of
            :func:`chebyshev_grid`, spectral).
        convention: ``"paper"`` (``v_x <= 0``, as printed) or ``"downhill"`` (the downhill
            component ``-v_x >= 0``).

    Returns:
        v_x at every grid point.

    Raises:
        ValueError: for a bad grid, profile, method or convention.
    """
    zz, rr, h_ = _check_profile(z_, rho_, method)
    G = check_gsin(gsin_over_eta) * _sign(convention)
    return G * _cumulative(zz, (1.0 - rr) * zz, h_, method)


def flux(
    z_, rho_, gsin_over_eta: float = 1.0, method: Method = "spline",
    convention: Convention = "paper",
) -> float:
    """J of Eq. 10, evaluated as ``-(g sin varphi / eta) int_{-h}^0 z^2 (1 - rho) dz``.

    Args:
        z_: the grid, strictly increasing from -h to 0.
        rho_: the profile on it, in [0, 1].
        gsin_over_eta: ``g sin(varphi) / eta``.
        method: ``"spline"`` or ``"chebyshev"``, as in :func:`velocity_profile`.
        convention: ``"paper"`` (J <= 0, as printed) or ``"downhill"`` (the downhill flux
            ``-J >= 0``).

    Returns:
        J as a float.

    Raises:
        ValueError: for a bad grid, profile, method or convention.
    """
    zz, rr, h_ = _check_profile(z_, rho_, method)
    G = check_gsin(gsin_over_eta) * _sign(convention)
    return -G * _definite(zz, zz**2 * (1.0 - rr), h_, method)


@lru_cache(maxsize=1)
def _ansatz_flux_numeric():
    fd = flux_derivation("paper")
    G = sp.Symbol("G", nonnegative=True)
    expr = sp.simplify(fd.ansatz_flux.subs(g, G * eta / sp.sin(varphi)))  # G = g sin/eta
    return sp.lambdify((A, h, G), expr, "numpy")


def flux_of_ansatz(A_, h_, gsin_over_eta: float = 1.0, convention: Convention = "paper"):
    """J of Eq. 10 for ``rho = 1 - A cos(pi z / 2h)`` (Eq. 11).

    Args:
        A_: the amplitude, in [0, 1], float or array.
        h_: the layer depth (> 0), float or array.
        gsin_over_eta: ``g sin(varphi) / eta``.
        convention: ``"paper"`` gives ``-alpha h^3 A``; ``"downhill"`` gives ``+alpha h^3 A``,
            the flux of Eq. 13.

    Returns:
        J, a float or an array.

    Raises:
        ValueError: for non-finite input, h <= 0 or A outside [0, 1].
    """
    Aa = np.asarray(A_, dtype=float)
    ha = np.asarray(h_, dtype=float)
    if not (np.all(np.isfinite(Aa)) and np.all(np.isfinite(ha))):
        raise ValueError("A and h must be finite (got NaN or inf)")
    if np.any(ha <= 0):
        raise ValueError(f"h must be > 0 (layer depth), got min {ha.min()}")
    if np.any((Aa < 0) | (Aa > 1)):
        raise ValueError("A must lie in [0, 1] so that 0 <= rho = 1 - A cos(pi z/2h) <= 1")
    G = check_gsin(gsin_over_eta) * _sign(convention)
    out = _ansatz_flux_numeric()(Aa, ha, G)
    return float(out) if np.ndim(out) == 0 else out


__all__ = [
    "FluxDerivation",
    "VelocityDerivation",
    "chebyshev_grid",
    "check_gsin",
    "flux",
    "flux_derivation",
    "flux_of_ansatz",
    "velocity_derivation",
    "velocity_profile",
]
