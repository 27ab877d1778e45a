"""The model equations, written once (Eqs. 3 and 4 of the paper).

Every derivation in :mod:`theory` starts from these expressions; nothing downstream types in
a final formula. Eq. 3 is ``rho_t = D lap(rho) - a rho (1 - rho) F(rho, phi)`` with
``F = -rho + delta``; Eq. 4 is its scaled form (``D = a = 1``),
``rho_t = lap(rho) + rho (1 - rho)(rho - delta)``.

Functions: :func:`F`, :func:`reaction_general`, :func:`reaction`, :func:`potential`,
:func:`first_integral_G`, :func:`c_of_rho0`.
"""

import sympy as sp

from .symbols import D, a, delta, rho, rho0


def F(rho_: sp.Expr = rho, delta_: sp.Expr = delta) -> sp.Expr:
    """The simplest F(rho, phi) of the paper, ``F = -rho + delta``.

    Args:
        rho_: the order parameter (sympy).
        delta_: the control parameter (sympy).

    Returns:
        F as a sympy expression.
    """
    return -rho_ + delta_


def reaction_general(rho_: sp.Expr = rho) -> sp.Expr:
    """Local term of Eq. 3, ``-a rho (1 - rho) F(rho, phi)``.

    Args:
        rho_: the order parameter (sympy).

    Returns:
        The local term as a sympy expression.
    """
    return -a * rho_ * (1 - rho_) * F(rho_)


def reaction(rho_: sp.Expr = rho, delta_: sp.Expr = delta) -> sp.Expr:
    """Local term f(rho) of Eq. 4, obtained from Eq. 3 with a = 1.

    Args:
        rho_: the order parameter (sympy).
        delta_: the control parameter (sympy).

    Returns:
        ``rho (1 - rho)(rho - delta)``, expanded.
    """
    return (-rho_ * (1 - rho_) * F(rho_, delta_)).expand()


def potential(rho_: sp.Expr = rho) -> sp.Expr:
    """The potential ``V(rho)`` with ``V' = f`` and ``V(0) = 0``.

    Stationary states obey ``rho'' = -V'(rho)``.

    Args:
        rho_: the upper limit of the integral (sympy).

    Returns:
        V as an expanded sympy expression.
    """
    s = sp.Dummy("s")
    return sp.integrate(reaction(s), (s, 0, rho_)).expand()


def first_integral_G(rho_: sp.Expr = rho) -> sp.Expr:
    """``G(rho) = -2 V(rho)``, the first integral of a stationary profile.

    A profile with ``rho'(0) = 0`` has ``rho_z^2 = G(rho) - G(rho_0)``.

    Multiplying ``rho'' + f(rho) = 0`` by rho' and integrating from the free surface z = 0,
    where ``rho = rho_0`` and ``rho_z = 0``, gives ``rho_z^2 / 2 + V(rho) = V(rho_0)``.

    Args:
        rho_: the order parameter (sympy).

    Returns:
        G as an expanded sympy expression.
    """
    return (-2 * potential(rho_)).expand()


def c_of_rho0(rho0_: sp.Expr = rho0) -> sp.Expr:
    """``c(rho_0) = G(rho_0)``, the constant under the square root of Eq. 8.

    Args:
        rho0_: the surface value rho_0 (sympy).

    Returns:
        c as a sympy expression.
    """
    return first_integral_G(rho0_)


__all__ = ["D", "F", "reaction", "reaction_general", "potential", "first_integral_G", "c_of_rho0"]
