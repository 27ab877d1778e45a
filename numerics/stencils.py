"""Finite-difference second-derivative operators on :class:`numerics.grids.Grid1D`, shared by
every simulator (the rho equation's fronts, chute layers and slabs).

Every operator has the generalised form

    D2 u = A^{-1} (B u + g),

with A and B sparse (banded) and g the constant vector that inhomogeneous boundary values
contribute. Explicit schemes have A = I; compact (Pade) schemes have a tridiagonal A. The
form makes implicit steps cheap for both: (I - c D2) u = r  <=>  (A - c B) u = A r + c g,
a banded solve.

Schemes (design orders, shown by the observed orders in tests/test_stencils.py):
  * :func:`central_laplacian`: second-order central differences; Neumann ends by a mirrored
    ghost node (local error O(dx) at that node, global error O(dx^2)); Dirichlet ends exact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps
from scipy.sparse.linalg import splu

from .grids import Grid1D


@dataclass(frozen=True)
class Operator1D:
    """D2 u = A^{-1} (B u + g) on the unknowns of ``grid`` (see the module docstring)."""

    grid: Grid1D
    A: sps.csc_matrix
    B: sps.csc_matrix
    g: np.ndarray
    order: int
    name: str
    _lu_cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def explicit(self) -> bool:
        """True when A is the identity (D2 is a sparse matrix itself)."""
        return self.A.nnz == self.A.shape[0] and np.all(self.A.diagonal() == 1.0)

    def apply(self, u: np.ndarray) -> np.ndarray:
        """D2 u for u of shape (..., size): the last axis is the grid."""
        rhs = _along_last(self.B, u) + self.g
        return rhs if self.explicit else _along_last(self._lu("A", self.A), rhs, solve=True)

    def shifted_solve(self, c: float, r: np.ndarray) -> np.ndarray:
        """Solve (I - c D2) u = r, i.e. (A - c B) u = A r + c g (factorisation cached per c)."""
        rhs = _along_last(self.A, r) + c * self.g
        return _along_last(self._lu(float(c), self.A - c * self.B), rhs, solve=True)

    def _lu(self, key, M):
        lu = self._lu_cache.get(key)
        if lu is None:
            lu = self._lu_cache.setdefault(key, splu(sps.csc_matrix(M)))
        return lu

    def matrix(self) -> np.ndarray:
        """Dense D2 (A^{-1} B) for spectra and stability limits on small grids."""
        B = self.B.toarray()
        return B if self.explicit else np.linalg.solve(self.A.toarray(), B)

    def spectral_radius(self) -> float:
        """Largest |eigenvalue| of D2 (dense for small grids, an upper bound otherwise)."""
        if self.grid.size <= 2000:
            return float(np.max(np.abs(np.linalg.eigvals(self.matrix()))))
        # Gershgorin on B with the compact scheme's factor: a safe bound
        B = abs(self.B).sum(axis=1).max()
        return float(B)


def _along_last(M, u: np.ndarray, solve: bool = False) -> np.ndarray:
    """M @ u (or M^{-1} u with M an LU factorisation) along the last axis of u."""
    flat = np.moveaxis(u, -1, 0).reshape(u.shape[-1], -1)
    out = M.solve(flat) if solve else M @ flat
    return np.moveaxis(out.reshape((u.shape[-1],) + u.shape[:-1]), 0, -1)


def central_laplacian(grid: Grid1D) -> Operator1D:
    """Second-order central d^2/dx^2 with the grid's boundary conditions."""
    n, dx = grid.size, grid.dx
    main = np.full(n, -2.0)
    off = np.ones(n - 1)
    B = sps.diags([off, main, off], [-1, 0, 1], format="lil")
    g = np.zeros(n)
    if grid.periodic:
        B[0, n - 1] = 1.0
        B[n - 1, 0] = 1.0
    else:
        for end, bc in (("left", grid.left), ("right", grid.right)):
            row, nb = (0, 1) if end == "left" else (n - 1, n - 2)
            if bc.kind == "dirichlet":
                g[row] += bc.value
            else:  # mirrored ghost: u_ghost = u_nb + 2 dx (du/dn)
                B[row, nb] = 2.0
                g[row] += 2.0 * dx * bc.value
    A = sps.identity(n, format="csc")
    return Operator1D(grid, A, (B / dx**2).tocsc(), g / dx**2, 2, "central-2")
