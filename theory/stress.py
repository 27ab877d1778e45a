"""The stress tensor of Eq. 2 and its two limits (static rho = 1, fluid rho = 0).

Eq. 2 reads ``sigma_ij = eta (v_i,j + v_j,i) + sigma0_ij (rho + (1 - rho) delta_ij)``. The
delta_ij of Eq. 2 is the Kronecker symbol, not the control parameter delta of Eq. 4: here it
is ``sympy.eye(3)`` and never the symbol ``theory.symbols.delta``.

Classes: :class:`StressLimits` (what :func:`stress_limits` derives). Functions:
:func:`stress_tensor` (symbolic), :func:`stress` (numeric).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .symbols import eta, rho

_AXES = "xyz"


def static_stress_matrix() -> sp.Matrix:
    """A generic symmetric static stress sigma0_ij.

    Returns:
        A 3x3 sympy Matrix of the symbols ``sigma0_xx``, ``sigma0_xy``, ...
    """
    s = {}
    for i in range(3):
        for j in range(i, 3):
            s[i, j] = s[j, i] = sp.Symbol(f"sigma0_{_AXES[i]}{_AXES[j]}", real=True)
    return sp.Matrix(3, 3, lambda i, j: s[i, j])


def velocity_gradient_matrix() -> sp.Matrix:
    """A generic velocity gradient ``G_ij = v_i,j``.

    Returns:
        A 3x3 sympy Matrix of the symbols ``v_x_x`` (``dv_x/dx``), ...
    """
    return sp.Matrix(
        3, 3, lambda i, j: sp.Symbol(f"v_{_AXES[i]}_{_AXES[j]}", real=True)
    )


def stress_tensor(
    rho_: sp.Expr = rho,
    sigma0: sp.Matrix | None = None,
    grad_v: sp.Matrix | None = None,
    eta_: sp.Expr = eta,
) -> sp.Matrix:
    """sigma_ij of Eq. 2 as a 3x3 sympy Matrix.

    Args:
        rho_: the order parameter (sympy).
        sigma0: the static stress; None for :func:`static_stress_matrix`.
        grad_v: the velocity gradient ``v_i,j``; None for :func:`velocity_gradient_matrix`.
        eta_: the viscosity (sympy).

    Returns:
        The stress tensor.
    """
    s0 = static_stress_matrix() if sigma0 is None else sp.Matrix(sigma0)
    G = velocity_gradient_matrix() if grad_v is None else sp.Matrix(grad_v)
    kron = sp.eye(3)  # delta_ij of Eq. (2): Kronecker, not the control parameter
    static = sp.Matrix(3, 3, lambda i, j: s0[i, j] * (rho_ + (1 - rho_) * kron[i, j]))
    return eta_ * (G + G.T) + static


@dataclass(frozen=True)
class StressLimits:
    """Residuals (zero matrices when the statement holds) of the limits stated after Eq. 2.

    Attributes:
        static_residual: ``sigma(rho=1, v=0) - sigma0``.
        fluid_residual: ``sigma(rho=0) - [eta (G + G^T) + diag(sigma0_ii)]``.
        diagonal_residual: the diagonal of the static part minus sigma0_ii, for symbolic rho.
        fluid_shear: the off-diagonal sigma_ij at rho = 0 (eta times the strain rates only).
    """

    static_residual: sp.Matrix
    fluid_residual: sp.Matrix
    diagonal_residual: sp.Matrix
    fluid_shear: sp.Matrix

    @property
    def holds(self) -> bool:
        """True if all three residuals simplify to zero."""
        mats = (self.static_residual, self.fluid_residual, self.diagonal_residual)
        return all(m.applyfunc(sp.simplify).is_zero_matrix for m in mats)


@lru_cache(maxsize=1)
def stress_limits() -> StressLimits:
    """Derive the rho = 1 and rho = 0 limits of Eq. 2 for generic sigma0 and grad v.

    Returns:
        The :class:`StressLimits` (cached).
    """
    s0, G = static_stress_matrix(), velocity_gradient_matrix()
    sigma = stress_tensor(rho, s0, G)
    static = (sigma.subs(rho, 1).subs({g: 0 for g in G}) - s0).expand()
    fluid_expected = eta * (G + G.T) + sp.diag(*[s0[i, i] for i in range(3)])
    fluid = (sigma.subs(rho, 0) - fluid_expected).expand()
    static_part = sigma.subs({g: 0 for g in G})
    diag = sp.Matrix([static_part[i, i] - s0[i, i] for i in range(3)]).expand()
    shear = sp.Matrix(3, 3, lambda i, j: 0 if i == j else sigma.subs(rho, 0)[i, j])
    return StressLimits(static, fluid, diag, shear)


def stress(
    rho_: float, sigma0: np.ndarray, grad_v: np.ndarray, eta_: float = 1.0
) -> np.ndarray:
    """Numeric Eq. 2: ``sigma = eta (G + G^T) + sigma0 (rho + (1 - rho) I)`` (elementwise product).

    Args:
        rho_: the order parameter, in [0, 1].
        sigma0: the symmetric static stress, a 3x3 array.
        grad_v: the velocity gradient ``v_i,j``, a 3x3 array.
        eta_: the viscosity.

    Returns:
        The 3x3 stress array.

    Raises:
        ValueError: for wrong shapes, an asymmetric sigma0, non-finite input or rho outside
            [0, 1].
    """
    s0 = np.asarray(sigma0, dtype=float)
    G = np.asarray(grad_v, dtype=float)
    if s0.shape != (3, 3) or G.shape != (3, 3):
        raise ValueError(f"sigma0 and grad_v must be 3x3, got {s0.shape} and {G.shape}")
    if not np.allclose(s0, s0.T):
        raise ValueError("sigma0 must be symmetric (a static stress tensor)")
    vals = [rho_, eta_, *s0.ravel(), *G.ravel()]
    if not np.all(np.isfinite(vals)):
        raise ValueError("rho, eta, sigma0 and grad_v must be finite (got NaN or inf)")
    if not 0.0 <= rho_ <= 1.0:
        raise ValueError(f"rho must lie in [0, 1] (0 fluid, 1 solid), got {rho_}")
    return eta_ * (G + G.T) + s0 * (rho_ + (1.0 - rho_) * np.eye(3))


__all__ = [
    "StressLimits",
    "static_stress_matrix",
    "stress",
    "stress_limits",
    "stress_tensor",
    "velocity_gradient_matrix",
]
