"""Finite-difference second-derivative operators on :class:`numerics.rho.grids.Grid1D` and
:class:`numerics.rho.grids.Grid2D`, shared by every simulator of Eq. 4 (fronts, chute layers,
slabs).

Every 1D operator is an :class:`Operator1D` of the form ``D2 u = A^{-1} (B u + g)``, with A
and B sparse (banded) and g the contribution of inhomogeneous boundary values: explicit
schemes have A = I, compact (Pade) schemes a tridiagonal A, so an implicit step
``(I - c D2) u = r`` is the banded solve ``(A - c B) u = A r + c g`` for both.

Each row of (A, B, g) is a :class:`Closure` whose coefficients :func:`taylor_closure` derives
with sympy by Taylor matching; a :class:`Scheme` collects the rows one scheme uses:
:func:`central_laplacian` (design order 2) and :func:`compact_laplacian` (design order 4,
Pade interior with fourth-order Neumann and near-Dirichlet closures). :class:`Laplacian2D`
adds two 1D operators along the axes of a (nx, nz) array. :class:`Manufactured` solutions and
:func:`convergence_table` (a :class:`ConvergenceTable`) show the orders. The closures, spectra
and observed orders are described in the docs page "The rho-equation simulator".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cache

import numpy as np
import scipy.sparse as sps
from scipy.sparse.linalg import LinearOperator, eigs, splu

from ..support import pairwise_orders
from .grids import BC, Grid1D, Grid2D, dirichlet, neumann

__all__ = ["MANUFACTURED", "SCHEMES", "Closure", "ConvergenceTable", "Laplacian2D",
           "Manufactured", "Operator1D", "Scheme", "assemble", "central_laplacian",
           "central_scheme", "compact_laplacian", "compact_scheme", "convergence_table",
           "taylor_closure"]

_DENSE_EIG_MAX = 400  # largest grid whose spectrum spectral_radius computes densely
_MAX_SHIFTS = 8  # factorisations of A - c B kept per operator (steppers use few distinct c)


@dataclass(frozen=True)
class Operator1D:
    """The second-derivative operator ``D2 u = A^{-1} (B u + g)`` on the unknowns of a grid.

    Attributes:
        grid: the :class:`numerics.rho.grids.Grid1D` whose unknowns it acts on.
        A: the left-hand (mass) matrix, the identity for explicit schemes.
        B: the right-hand matrix, scaled by ``1/dx**2``.
        g: the constant vector of the boundary values.
        order: the scheme's design order.
        name: the scheme's name.
    """

    grid: Grid1D
    A: sps.csc_matrix
    B: sps.csc_matrix
    g: np.ndarray
    order: int
    name: str
    _lu_cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def explicit(self) -> bool:
        """True when A is the identity (D2 is a sparse matrix itself); read once."""
        e = self._lu_cache.get("explicit")
        if e is None:
            e = self._lu_cache.setdefault("explicit", self.A.nnz == self.A.shape[0]
                                          and bool(np.all(self.A.diagonal() == 1.0)))
        return e

    def _check(self, u: np.ndarray) -> None:
        if np.shape(u)[-1:] != (self.grid.size,):
            raise ValueError(f"{self.name}: expected the last axis to hold the grid's "
                             f"{self.grid.size} unknowns, got shape {np.shape(u)}")

    def apply(self, u: np.ndarray) -> np.ndarray:
        """Apply D2.

        Args:
            u: values of shape (..., size): the last axis is the grid.

        Returns:
            D2 u, of the shape of ``u``.
        """
        self._check(u)
        rhs = _along_last(self.B, u) + self.g
        return rhs if self.explicit else _along_last(self._lu("A", self.A), rhs, solve=True)

    def shifted_solve(self, c: float, r: np.ndarray) -> np.ndarray:
        """Solve ``(I - c D2) u = r``, i.e. ``(A - c B) u = A r + c g``.

        The factorisation is cached per c.

        Args:
            c: the shift (dt times a stage coefficient), finite.
            r: the right-hand side, the last axis the grid.

        Returns:
            u, of the shape of ``r``.
        """
        self._check(r)
        _check_shift(c)
        rhs = _along_last(self.A, r) + c * self.g
        return _along_last(self._lu(float(c), lambda: self.A - c * self.B), rhs, solve=True)

    def _lu(self, key, M):
        return _cached_lu(self._lu_cache, key, M)

    def matrix(self) -> np.ndarray:
        """The dense matrix of D2 on the unknowns, for spectra and limits on small grids.

        Returns:
            ``A^{-1} B`` as a dense array (g, the affine part, left out).
        """
        B = self.B.toarray()
        return B if self.explicit else np.linalg.solve(self.A.toarray(), B)

    def spectral_radius(self) -> float:
        """The largest eigenvalue modulus of D2, for explicit step limits (cached).

        Exact (dense) for grids up to 400 unknowns. Larger explicit operators: the Gershgorin
        bound ``max_i sum_j |B_ij|``, an upper bound (tight for the central scheme,
        ``4/dx**2``). Larger compact operators: an ARPACK estimate to relative tolerance
        1e-3, raised by 1 % so that it errs on the safe (large) side.

        Returns:
            The spectral radius.
        """
        rho = self._lu_cache.get("spectral_radius")
        if rho is None:
            rho = self._lu_cache.setdefault("spectral_radius", self._spectral_radius())
        return rho

    def _spectral_radius(self) -> float:
        n = self.grid.size
        if n <= _DENSE_EIG_MAX:
            return float(np.max(np.abs(np.linalg.eigvals(self.matrix()))))
        if self.explicit:
            return float(abs(self.B).sum(axis=1).max())
        lu = self._lu("A", self.A)
        op = LinearOperator((n, n), matvec=lambda v: lu.solve(self.B @ v), dtype=float)
        v0 = np.random.default_rng(0).standard_normal(n)  # reproducible start vector
        lam = eigs(op, k=1, which="LM", tol=1e-3, v0=v0, return_eigenvectors=False)
        return 1.01 * float(np.abs(lam[0]))


def _check_shift(c: float) -> None:
    if not math.isfinite(c):
        raise ValueError(f"shifted_solve needs a finite shift c (c = dt times a stage "
                         f"coefficient), got c = {c!r}")


def _cached_lu(cache: dict, key, M):
    """LU factorisation of M (a matrix, or a callable that builds it, called on a miss only)
    cached under key; at most _MAX_SHIFTS shifts are kept (oldest
    dropped) so that steppers with changing steps do not accumulate factorisations."""
    lu = cache.get(key)
    if lu is None:
        shifts = [k for k in cache if isinstance(k, float)]
        if isinstance(key, float) and len(shifts) >= _MAX_SHIFTS:
            del cache[shifts[0]]
        lu = cache.setdefault(key, splu(sps.csc_matrix(M() if callable(M) else M)))
    return lu


def _along_last(M, u: np.ndarray, solve: bool = False) -> np.ndarray:
    """M @ u (or M^{-1} u with M an LU factorisation) along the last axis of u."""
    if u.ndim == 1:  # the common case, without the moves
        return M.solve(u) if solve else M @ u
    flat = np.moveaxis(u, -1, 0).reshape(u.shape[-1], -1)
    out = M.solve(flat) if solve else M @ flat
    return np.moveaxis(out.reshape((u.shape[-1],) + u.shape[:-1]), 0, -1)


# --- closures by Taylor matching ------------------------------------------------------------


@dataclass(frozen=True)
class Closure:
    """One row of a second-derivative scheme about node j.

    With w = u'', offsets k counted into the domain and h = dx, the row is::

        w_j + sum_k alpha_k w_{j+k} = sum_k a_k u_{j+k} / h^2 + e u'_in(x_j) / h,

    where ``u'_in`` is the derivative along the inward direction (``-du/dn`` at a boundary).
    The row's error is ``O(h**local_order)`` for smooth u.

    Attributes:
        alpha: the (offset, coefficient) pairs of the left side.
        a: the (offset, coefficient) pairs of the right side.
        e: the coefficient of the inward derivative (0 without one).
        local_order: the row's local truncation order.
    """

    alpha: tuple[tuple[int, Fraction], ...]
    a: tuple[tuple[int, Fraction], ...]
    e: Fraction
    local_order: int

    @property
    def reach(self) -> int:
        """Largest offset into the domain that the row uses."""
        return max(k for k, _ in self.alpha + self.a)


@cache
def taylor_closure(lhs: tuple[int, ...], rhs: tuple[int, ...], derivative: bool = False,
                   ) -> Closure:
    """The closure row whose two sides agree in as many Taylor terms as it has coefficients.

    The row is ``w_0 + sum_{k in lhs} alpha_k w_k = sum_{k in rhs} a_k u_k / h^2`` (plus
    ``e u'_in / h`` if ``derivative``). With ``u_k = sum_m (k h)^m u^(m) / m!`` the
    coefficient of ``h^(m-2) u^(m)`` must vanish for m = 0 .. M-1, M the number of
    coefficients; the first m >= M whose coefficient does not vanish gives the local order
    m - 2. The coefficients are exact rationals from sympy.

    Args:
        lhs: the offsets of the w terms besides w_0.
        rhs: the offsets of the u terms.
        derivative: include the inward-derivative term (a Neumann row).

    Returns:
        The :class:`Closure`.

    Raises:
        ValueError: when the matching has no unique solution.
    """
    import sympy as sp  # lazily: only the first operator of each kind pays the import

    al = sp.symbols(f"alpha:{len(lhs)}")
    a = sp.symbols(f"a:{len(rhs)}")
    e = sp.Symbol("e") if derivative else sp.Integer(0)
    unknowns = [*al, *a] + ([e] if derivative else [])

    def mismatch(m: int):
        right = sum(ak * sp.Integer(k) ** m for ak, k in zip(a, rhs, strict=True))
        right = right / sp.factorial(m) + (e if m == 1 else 0)
        if m < 2:
            return right
        left = (1 if m == 2 else 0) + sum(
            alk * sp.Integer(k) ** (m - 2) for alk, k in zip(al, lhs, strict=True)
        ) / sp.factorial(m - 2)
        return left - right

    M = len(unknowns)
    sol = sp.solve([mismatch(m) for m in range(M)], unknowns, dict=True)
    if len(sol) != 1 or any(s not in sol[0] for s in unknowns):
        raise ValueError(f"Taylor matching has no unique closure for lhs {lhs}, rhs {rhs}")
    sol = sol[0]
    m = M
    while sp.simplify(mismatch(m).subs(sol)) == 0:
        m += 1

    def frac(x) -> Fraction:
        x = sp.Rational(x)
        return Fraction(int(x.p), int(x.q))

    return Closure(
        alpha=tuple((k, frac(sol[s])) for k, s in zip(lhs, al, strict=True)),
        a=tuple((k, frac(sol[s])) for k, s in zip(rhs, a, strict=True)),
        e=frac(sol[e]) if derivative else Fraction(0),
        local_order=m - 2,
    )


@dataclass(frozen=True)
class Scheme:
    """The closures a second-derivative scheme uses.

    Attributes:
        name: the scheme's name (``"central-2"``, ``"compact-4"``).
        order: its design order.
        interior: the interior row.
        neumann: the row at a Neumann node.
        near_dirichlet: the row at the node next to a Dirichlet node (whose value enters g).
    """

    name: str
    order: int
    interior: Closure
    neumann: Closure
    near_dirichlet: Closure


def central_scheme() -> Scheme:
    """The second-order central scheme.

    A 3-point interior row (used next to a Dirichlet node too) and the mirrored-ghost Neumann
    row ``w_0 = (2 u_1 - 2 u_0)/h^2 + 2 (du/dn)/h`` (local order 1).

    Returns:
        The :class:`Scheme`.
    """
    interior = taylor_closure((), (-1, 0, 1))
    return Scheme("central-2", 2, interior, taylor_closure((), (0, 1), True), interior)


def compact_scheme() -> Scheme:
    """The fourth-order compact (Pade) scheme.

    The Pade interior row, the unique fourth-order Neumann row of the form
    ``w_0 + alpha w_1 = (a_0 u_0 + ... + a_3 u_3)/h^2 + e u'_in/h``, and the explicit 6-point
    one-sided row next to a Dirichlet node (a compact row there would need w at the
    Dirichlet node).

    Returns:
        The :class:`Scheme`.
    """
    return Scheme("compact-4", 4, taylor_closure((-1, 1), (-1, 0, 1)),
                  taylor_closure((1,), (0, 1, 2, 3), True),
                  taylor_closure((), (-1, 0, 1, 2, 3, 4)))


def central_laplacian(grid: Grid1D) -> Operator1D:
    """The second-order central d^2/dx^2 with the grid's boundary conditions.

    Args:
        grid: the :class:`numerics.rho.grids.Grid1D`.

    Returns:
        The :class:`Operator1D`.
    """
    return assemble(grid, central_scheme())


def compact_laplacian(grid: Grid1D) -> Operator1D:
    """The fourth-order compact (Pade) d^2/dx^2 with fourth-order closures at the ends.

    Args:
        grid: the :class:`numerics.rho.grids.Grid1D` (Neumann, Dirichlet or periodic ends).

    Returns:
        The :class:`Operator1D`.
    """
    return assemble(grid, compact_scheme())


def _row_closure(grid: Grid1D, scheme: Scheme, j: int) -> tuple[Closure, int, BC | None]:
    """The closure of node j, its inward direction (+1 from the left end, -1 from the right)
    and the BC whose du/dn it uses."""
    if grid.periodic:
        return scheme.interior, 1, None
    for bc, node, s in ((grid.left, 0, 1), (grid.right, grid.n, -1)):
        if bc.kind == "neumann" and j == node:
            return scheme.neumann, s, bc
        if bc.kind == "dirichlet" and j == node + s:
            return scheme.near_dirichlet, s, None
    return scheme.interior, 1, None


def _known_value(grid: Grid1D, node: int) -> float | None:
    """The Dirichlet value of node, or None if it is an unknown."""
    for bc, end_node in ((grid.left, 0), (grid.right, grid.n)):
        if node == end_node and bc.kind == "dirichlet":
            return bc.value
    return None


def assemble(grid: Grid1D, scheme: Scheme) -> Operator1D:
    """The :class:`Operator1D` of a scheme on a grid: one closure per unknown node.

    Args:
        grid: the :class:`numerics.rho.grids.Grid1D`.
        scheme: the :class:`Scheme`.

    Returns:
        The operator (A and B assembled in COO format).

    Raises:
        ValueError: when the grid is too short for the boundary closures.
    """
    closures = (scheme.interior, scheme.neumann, scheme.near_dirichlet)
    reach = max(c.reach for c in closures)
    if not grid.periodic and grid.n < 2 * reach:
        raise ValueError(f"{scheme.name} needs at least {2 * reach} intervals for its boundary "
                         f"closures, got n = {grid.n}")
    lo, m, n, dx = grid.unknown_slice.start, grid.size, grid.n, grid.dx
    rows: dict[str, list] = {"A": [], "B": []}
    g = np.zeros(m)

    def put(mat: str, i: int, node: int, coef: Fraction) -> None:
        rows[mat].append((i, (node % n if grid.periodic else node) - lo, float(coef)))

    for i in range(m):
        j = i + lo
        cl, s, bc = _row_closure(grid, scheme, j)
        put("A", i, j, Fraction(1))
        for k, coef in cl.alpha:
            if _known_value(grid, j + s * k) is not None:
                raise AssertionError("a closure's left side reaches a Dirichlet node")
            put("A", i, j + s * k, coef)
        for k, coef in cl.a:
            value = _known_value(grid, j + s * k)
            if value is None:
                put("B", i, j + s * k, coef)
            else:
                g[i] += float(coef) * value
        if bc is not None:  # e u'_in / h = -e (du/dn) h / h^2
            g[i] -= float(cl.e) * bc.value * dx

    def sparse(mat: str, scale: float) -> sps.csc_matrix:
        r, c, v = zip(*rows[mat], strict=True)
        return sps.coo_matrix((np.array(v) * scale, (r, c)), shape=(m, m)).tocsc()

    return Operator1D(grid, sparse("A", 1.0), sparse("B", dx**-2), g / dx**2,
                      scheme.order, scheme.name)


# --- 2D ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Laplacian2D:
    """The 2D Laplacian ``lap U = D2x U + D2z U`` on arrays (..., nx, nz) of unknowns.

    D2x acts along axis -2, D2z along axis -1, each 1D operator with its own g.
    ``shifted_solve`` is exact for explicit and compact operators alike: multiplying
    ``(I - c (D2x + D2z)) U = R`` by Ax on the left and ``Az^T`` on the right gives the
    sparse system (row-major vec, ``(x)`` the Kronecker product, ``sx = Ax 1``,
    ``sz = Az 1``)::

        (Ax (x) Az - c (Bx (x) Az + Ax (x) Bz)) vec U = vec(Ax R Az^T + c (gx sz^T + sx gz^T)),

    which reduces to ``I - c (Bx (x) I + I (x) Bz)`` when A = I. One sparse LU per c, cached.

    Attributes:
        op_x: the :class:`Operator1D` along x.
        op_z: the :class:`Operator1D` along z.
    """

    op_x: Operator1D
    op_z: Operator1D
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def grid(self) -> Grid2D:
        """The :class:`numerics.rho.grids.Grid2D` of the two axes."""
        return Grid2D(self.op_x.grid, self.op_z.grid)

    @property
    def shape(self) -> tuple[int, int]:
        """The shape (nx, nz) of the unknowns."""
        return (self.op_x.grid.size, self.op_z.grid.size)

    @property
    def order(self) -> int:
        """The lower of the two axes' design orders."""
        return min(self.op_x.order, self.op_z.order)

    @property
    def name(self) -> str:
        """The two schemes' names."""
        return f"{self.op_x.name} x {self.op_z.name}"

    @property
    def explicit(self) -> bool:
        """True when both axes' operators are explicit (A = I)."""
        return self.op_x.explicit and self.op_z.explicit

    def _check(self, U: np.ndarray) -> None:
        if U.shape[-2:] != self.shape:
            raise ValueError(f"expected an array of trailing shape {self.shape} "
                             f"(nx, nz unknowns), got {U.shape}")

    def apply(self, U: np.ndarray) -> np.ndarray:
        """Apply the Laplacian.

        Args:
            U: values of trailing shape ``shape``.

        Returns:
            D2x U + D2z U, of the shape of ``U``.
        """
        self._check(U)
        return _along_axis(self.op_x.apply, U, -2) + self.op_z.apply(U)

    def spectral_radius(self) -> float:
        """The spectral radius: the sum of the two axes' spectral radii.

        The eigenvalues of the Kronecker sum are the sums of the axes' eigenvalues, and with
        both spectra real and non-positive the extremes add.

        Returns:
            The spectral radius.
        """
        return self.op_x.spectral_radius() + self.op_z.spectral_radius()

    def shifted_solve(self, c: float, R: np.ndarray) -> np.ndarray:
        """Solve ``(I - c (D2x + D2z)) U = R`` exactly (see the class docstring).

        Args:
            c: the shift (dt times a stage coefficient), finite.
            R: the right-hand side, trailing shape ``shape``.

        Returns:
            U, of the shape of ``R``.
        """
        self._check(R)
        _check_shift(c)
        ox, oz = self.op_x, self.op_z
        ones_x, ones_z = np.ones(self.shape[0]), np.ones(self.shape[1])
        rhs = _along_axis(lambda v: _along_last(ox.A, v), _along_last(oz.A, R), -2)
        rhs = rhs + c * (np.outer(ox.g, oz.A @ ones_z) + np.outer(ox.A @ ones_x, oz.g))
        flat = rhs.reshape(rhs.shape[:-2] + (-1,))
        out = _along_last(_cached_lu(self._cache, float(c), lambda: self._system(c)), flat,
                          solve=True)
        return out.reshape(R.shape)

    def _system(self, c: float) -> sps.csc_matrix:
        Ax, Bx, Az, Bz = self.op_x.A, self.op_x.B, self.op_z.A, self.op_z.B
        return (sps.kron(Ax, Az) - c * (sps.kron(Bx, Az) + sps.kron(Ax, Bz))).tocsc()

    def matrix(self) -> np.ndarray:
        """The dense matrix ``D2x (x) I + I (x) D2z`` (row-major vec), for small grids.

        Returns:
            The dense array.
        """
        nx, nz = self.shape
        return (np.kron(self.op_x.matrix(), np.eye(nz))
                + np.kron(np.eye(nx), self.op_z.matrix()))


def _along_axis(f: Callable[[np.ndarray], np.ndarray], U: np.ndarray, axis: int) -> np.ndarray:
    """Apply a last-axis operation f along ``axis`` of U."""
    return np.moveaxis(f(np.moveaxis(U, axis, -1)), -1, axis)


# --- manufactured solutions and convergence tables -----------------------------------------


@dataclass(frozen=True)
class Manufactured:
    """A manufactured solution: a smooth u on [a, b], its derivatives and the BC kinds.

    The boundary values are taken from u, so inhomogeneous Neumann values are exercised too.

    Attributes:
        a: the left end.
        b: the right end.
        left: the BC kind at a (``"dirichlet"``, ``"neumann"`` or ``"periodic"``).
        right: the BC kind at b.
        u: the solution, a function of x.
        du: its first derivative.
        d2u: its second derivative.
    """

    a: float
    b: float
    left: str
    right: str
    u: Callable[[np.ndarray], np.ndarray]
    du: Callable[[np.ndarray], np.ndarray]
    d2u: Callable[[np.ndarray], np.ndarray]

    def grid(self, n: int) -> Grid1D:
        """The grid on [a, b] with the boundary values of u.

        Args:
            n: the number of intervals.

        Returns:
            The :class:`numerics.rho.grids.Grid1D`.
        """
        def bc(kind: str, x: float, outward: float) -> BC:
            if kind == "periodic":
                return BC("periodic")
            if kind == "dirichlet":
                return dirichlet(float(self.u(np.array(x))))
            return neumann(outward * float(self.du(np.array(x))))

        return Grid1D(self.a, self.b, n, bc(self.left, self.a, -1.0),
                      bc(self.right, self.b, 1.0))


def _phi(x):  # generic, non-symmetric smooth function: no closure is exact for it by symmetry
    return np.exp(0.7 * x) * np.sin(3.0 * x + 0.4)


def _dphi(x):
    return np.exp(0.7 * x) * (0.7 * np.sin(3.0 * x + 0.4) + 3.0 * np.cos(3.0 * x + 0.4))


def _d2phi(x):
    return np.exp(0.7 * x) * (-8.51 * np.sin(3.0 * x + 0.4) + 4.2 * np.cos(3.0 * x + 0.4))


def _chute_case(h: float = 2.0) -> Manufactured:
    """On [-h, 0]: u = 1 + phi(z) - phi(-h) - phi'(0)(z + h), so u(-h) = 1 and u_z(0) = 0, the
    chute layer's conditions (rho = 1 at the bottom, no flux at the free surface)."""
    return Manufactured(
        -h, 0.0, "dirichlet", "neumann",
        lambda z: 1.0 + _phi(z) - _phi(-h) - _dphi(0.0) * (z + h),
        lambda z: _dphi(z) - _dphi(0.0),
        _d2phi,
    )


MANUFACTURED: dict[str, Manufactured] = {
    # fronts on [0, L] with flux conditions at both ends
    "neumann-neumann": Manufactured(0.0, 2.0, "neumann", "neumann", _phi, _dphi, _d2phi),
    "chute": _chute_case(),
    "periodic": Manufactured(
        0.0, 2.0 * math.pi, "periodic", "periodic",
        lambda x: np.exp(np.sin(x)) + 0.3 * np.cos(2.0 * x + 1.0),
        lambda x: np.cos(x) * np.exp(np.sin(x)) - 0.6 * np.sin(2.0 * x + 1.0),
        lambda x: (np.cos(x) ** 2 - np.sin(x)) * np.exp(np.sin(x))
        - 1.2 * np.cos(2.0 * x + 1.0),
    ),
    # the remaining end combinations, so that every closure is used at both ends
    "dirichlet-dirichlet": Manufactured(0.0, 2.0, "dirichlet", "dirichlet", _phi, _dphi,
                                        _d2phi),
    "neumann-dirichlet": Manufactured(0.0, 2.0, "neumann", "dirichlet", _phi, _dphi, _d2phi),
}

SCHEMES: dict[str, Callable[[], Scheme]] = {"central": central_scheme, "compact": compact_scheme}


@dataclass(frozen=True)
class ConvergenceTable:
    """Errors of a scheme on a manufactured solution at several resolutions.

    Attributes:
        scheme: the scheme's name.
        bc_case: the manufactured case (a key of ``MANUFACTURED``).
        design_order: the scheme's global design order.
        local_order: the lowest local order of the closures used.
        ns: the interval counts.
        dx: the grid spacings.
        apply_error: ``max |D2 u - u''|`` over the unknowns (the rows' truncation error, of
            order ``local_order``).
        solve_error: ``max |u_h - u|`` with ``(I - c D2) u_h = u - c u''``,
            ``c = ((b - a)/pi)**2`` (a boundary-value problem; of order ``design_order``).
        residual: the normwise backward error ``|M u_h - b| / (|M| |u_h| + |b|)`` (max norms)
            of the banded system that ``shifted_solve`` solves.
    """

    scheme: str
    bc_case: str
    design_order: int
    local_order: int
    ns: tuple[int, ...]
    dx: tuple[float, ...]
    apply_error: tuple[float, ...]
    solve_error: tuple[float, ...]
    residual: tuple[float, ...]

    @property
    def apply_order(self) -> tuple[float, ...]:
        """Observed orders of ``apply_error`` between successive resolutions."""
        return pairwise_orders(self.dx, self.apply_error)

    @property
    def solve_order(self) -> tuple[float, ...]:
        """Observed orders of ``solve_error`` between successive resolutions."""
        return pairwise_orders(self.dx, self.solve_error)

    def format(self) -> str:
        """The table as text.

        Returns:
            One line per resolution, with errors and observed orders.
        """
        head = (f"{self.scheme} on {self.bc_case}: design order {self.design_order} "
                f"(closures' local order {self.local_order})\n"
                f"{'n':>6} {'dx':>10} {'apply err':>10} {'order':>6} {'solve err':>10} "
                f"{'order':>6} {'residual':>9}")
        lines = [head]
        for i, n in enumerate(self.ns):
            oa = f"{self.apply_order[i - 1]:6.2f}" if i else " " * 6
            os_ = f"{self.solve_order[i - 1]:6.2f}" if i else " " * 6
            lines.append(f"{n:6d} {self.dx[i]:10.3e} {self.apply_error[i]:10.3e} {oa} "
                         f"{self.solve_error[i]:10.3e} {os_} {self.residual[i]:9.1e}")
        return "\n".join(lines)

    __str__ = format


def _backward_error(M, u: np.ndarray, b: np.ndarray) -> float:
    """Normwise backward error of u as a solution of M u = b (max norms)."""
    norm_M = float(abs(M).sum(axis=1).max())
    return float(np.max(np.abs(M @ u - b)) / (norm_M * np.max(np.abs(u)) + np.max(np.abs(b))))


def convergence_table(scheme: str | Scheme, bc_case: str, ns) -> ConvergenceTable:
    """Convergence of a scheme on a manufactured solution.

    Args:
        scheme: ``"central"``, ``"compact"`` or a :class:`Scheme`.
        bc_case: the manufactured solution, a key of ``MANUFACTURED``.
        ns: the interval counts.

    Returns:
        The :class:`ConvergenceTable`.
    """
    if not (isinstance(scheme, Scheme) or scheme in SCHEMES) or bc_case not in MANUFACTURED:
        raise ValueError(f"scheme must be a Scheme or one of {sorted(SCHEMES)} and bc_case one "
                         f"of {sorted(MANUFACTURED)}, got {scheme!r}, {bc_case!r}")
    sch = scheme if isinstance(scheme, Scheme) else SCHEMES[scheme]()
    case = MANUFACTURED[bc_case]
    used = [sch.interior]
    for kind in (case.left, case.right):
        used += {"neumann": [sch.neumann], "dirichlet": [sch.near_dirichlet]}.get(kind, [])
    c = ((case.b - case.a) / math.pi) ** 2
    dxs, ea, es, res = [], [], [], []
    for n in ns:
        op = assemble(case.grid(int(n)), sch)
        x = op.grid.x
        u, w = case.u(x), case.d2u(x)
        r = u - c * w
        uh = op.shifted_solve(c, r)
        dxs.append(op.grid.dx)
        ea.append(float(np.max(np.abs(op.apply(u) - w))))
        es.append(float(np.max(np.abs(uh - u))))
        res.append(_backward_error(op.A - c * op.B, uh, op.A @ r + c * op.g))
    return ConvergenceTable(sch.name, bc_case, sch.order, min(cl.local_order for cl in used),
                            tuple(int(n) for n in ns), tuple(dxs), tuple(ea), tuple(es),
                            tuple(res))
