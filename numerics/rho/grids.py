"""Uniform grids with boundary conditions, separated from the operators that act on them
(as in py-pde: grids, then stencils/operators, then PDEs, steppers and trackers).

A :class:`Grid1D` is a vertex-centred grid x_j = a + j dx, j = 0..n, on [a, b], with a
:class:`BC` at each end. The unknowns are the values at the nodes that a boundary condition
does not fix: a Dirichlet end is not an unknown, a Neumann end is; with periodic ends the node
x_n coincides with x_0 and is dropped. :class:`Grid2D` is the tensor product of two of them
(the chute slab of Eq. 4). :func:`gregory` integrates nodal values on such a grid to O(dx^6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["BC", "PERIODIC", "Grid1D", "Grid2D", "dirichlet", "gregory", "neumann"]

BCKind = Literal["dirichlet", "neumann", "periodic"]
_GREGORY = (1 / 12, 1 / 24, 19 / 720, 3 / 160)  # Gregory end corrections, 1st-4th differences


@dataclass(frozen=True)
class BC:
    """A boundary condition at one end of a grid.

    Attributes:
        kind: ``"dirichlet"`` (u = value), ``"neumann"`` (du/dn = value, the derivative along
            the outward normal) or ``"periodic"``.
        value: the prescribed value (unused when periodic).
    """

    kind: BCKind
    value: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("dirichlet", "neumann", "periodic"):
            raise ValueError(f"boundary condition must be dirichlet, neumann or periodic, "
                             f"got {self.kind!r}")
        if not math.isfinite(self.value):
            raise ValueError(f"boundary value must be finite, got {self.value!r}")


def dirichlet(value: float = 0.0) -> BC:
    """A Dirichlet condition u = value.

    Args:
        value: the prescribed value of u.

    Returns:
        The :class:`BC`.
    """
    return BC("dirichlet", value)


def neumann(value: float = 0.0) -> BC:
    """A Neumann condition du/dn = value (outward normal).

    Args:
        value: the prescribed outward derivative.

    Returns:
        The :class:`BC`.
    """
    return BC("neumann", value)


PERIODIC = BC("periodic")


@dataclass(frozen=True)
class Grid1D:
    """Vertex-centred uniform grid on [a, b] with n intervals and a BC at each end.

    Attributes:
        a: the left end.
        b: the right end (b > a).
        n: the number of intervals (at least 4).
        left: the :class:`BC` at a.
        right: the :class:`BC` at b (periodic only together with ``left``).
    """

    a: float
    b: float
    n: int
    left: BC
    right: BC

    def __post_init__(self) -> None:
        if not (math.isfinite(self.a) and math.isfinite(self.b) and self.b > self.a):
            raise ValueError(f"need a finite interval a < b, got [{self.a}, {self.b}]")
        if not isinstance(self.n, int | np.integer) or self.n < 4:
            raise ValueError(f"need at least 4 intervals, got n = {self.n!r}")
        if (self.left.kind == "periodic") != (self.right.kind == "periodic"):
            raise ValueError("periodic boundary conditions must be set at both ends")

    @property
    def dx(self) -> float:
        """The node spacing (b - a)/n."""
        return (self.b - self.a) / self.n

    @property
    def nodes(self) -> np.ndarray:
        """All n + 1 nodes (for periodic grids the last one repeats the first)."""
        return np.linspace(self.a, self.b, self.n + 1)

    @property
    def periodic(self) -> bool:
        """True when both ends are periodic."""
        return self.left.kind == "periodic"

    @property
    def unknown_slice(self) -> slice:
        """Which nodes are unknowns."""
        if self.periodic:
            return slice(0, self.n)
        lo = 1 if self.left.kind == "dirichlet" else 0
        hi = self.n if self.right.kind == "dirichlet" else self.n + 1
        return slice(lo, hi)

    @property
    def x(self) -> np.ndarray:
        """Coordinates of the unknowns."""
        return self.nodes[self.unknown_slice]

    @property
    def size(self) -> int:
        """The number of unknowns."""
        s = self.unknown_slice
        return s.stop - s.start

    def full(self, u: np.ndarray) -> np.ndarray:
        """Values at all n + 1 nodes: the unknowns plus the Dirichlet values.

        Args:
            u: values of the unknowns along the last axis.

        Returns:
            The values at all nodes (periodic: the first repeated at the end).
        """
        out = np.empty(u.shape[:-1] + (self.n + 1,), dtype=np.result_type(u, float))
        if self.periodic:
            out[..., :-1] = u
            out[..., -1] = u[..., 0]
            return out
        out[..., self.unknown_slice] = u
        if self.left.kind == "dirichlet":
            out[..., 0] = self.left.value
        if self.right.kind == "dirichlet":
            out[..., -1] = self.right.value
        return out


@dataclass(frozen=True)
class Grid2D:
    """Tensor product of two :class:`Grid1D`, x along axis 0 and z along axis 1.

    E.g. the chute slab: x periodic or no-flux, z on [-h, 0] with rho = 1 at z = -h and
    rho_z = 0 at z = 0.

    Attributes:
        x: the grid along axis 0.
        z: the grid along axis 1.
    """

    x: Grid1D
    z: Grid1D

    @property
    def shape(self) -> tuple[int, int]:
        """Shape (nx_unknowns, nz_unknowns) of the arrays of unknowns."""
        return (self.x.size, self.z.size)

    @property
    def size(self) -> int:
        """The number of unknowns, nx times nz."""
        return self.x.size * self.z.size

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """Coordinates of the unknowns.

        Returns:
            (X, Z), each of shape ``shape`` (indexing ``"ij"``).
        """
        return np.meshgrid(self.x.x, self.z.x, indexing="ij")

    def full(self, u: np.ndarray) -> np.ndarray:
        """Values at all (nx + 1) x (nz + 1) nodes, Dirichlet values filled in.

        The z ends are filled first, then the x ends, so a corner where both ends are
        Dirichlet takes the x end's value.

        Args:
            u: values of the unknowns, trailing shape ``shape``.

        Returns:
            The values at all nodes.
        """
        if u.shape[-2:] != self.shape:
            raise ValueError(f"expected trailing shape {self.shape}, got {u.shape}")
        uz = self.z.full(u)
        return np.moveaxis(self.x.full(np.moveaxis(uz, -2, -1)), -1, -2)


def gregory(f: np.ndarray, dx: float) -> float:
    """The integral of nodal values over n + 1 uniform nodes by Gregory's rule.

    The trapezoid rule corrected at each end through fourth differences: error O(dx^6), exact
    for polynomials of degree at most 5.

    Args:
        f: values at the nodes (1-D, at least 9 intervals).
        dx: the node spacing.

    Returns:
        The integral.
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 1 or f.size < 2 * len(_GREGORY) + 2:
        raise ValueError(f"Gregory's rule of order 6 needs >= {2 * len(_GREGORY) + 1} "
                         f"intervals on a 1-D grid, got shape {f.shape}")
    q = f.sum() - 0.5 * (f[0] + f[-1])
    lo, hi = f[: len(_GREGORY) + 1], f[::-1][: len(_GREGORY) + 1]
    for k, c in enumerate(_GREGORY, start=1):
        # -c_k (nabla^k f_n + (-1)^k Delta^k f_0), with nabla^k f_n = (-1)^k Delta^k of reversed f
        q -= c * (-1) ** k * (np.diff(lo, k)[0] + np.diff(hi, k)[0])
    return float(q * dx)
