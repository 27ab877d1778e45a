"""Stencils: closure derivation, observed against design orders on manufactured solutions for
every BC combination the project uses, spectra, exact shifted solves, the 2D Laplacian, and
benchmarks of ``apply``.

Orders are the slopes log(e_i/e_{i+1}) / log(dx_i/dx_{i+1}) between successive resolutions in
the max norm. Resolutions lie in the asymptotic range: the compact scheme's global error reaches
O(dx^4) from above (slopes 4.5 -> 4.1 from n = 16 to 256 in the chute and front cases,
consistent with a dx^5 boundary term with a large constant), and from n ~ 500 on the round-off
~eps c/dx^2 of the solve reaches its 1e-10 errors; 128 <= n <= 384 lies between both (slopes
3.99-4.15; convergence_table prints the full range). The 2D case is asymptotic from n = 32.
"""

from fractions import Fraction

import numpy as np
import pytest

from numerics.rho.grids import PERIODIC, Grid1D, dirichlet, neumann
from numerics.rho.stencils import (
    MANUFACTURED,
    Laplacian2D,
    Scheme,
    central_laplacian,
    central_scheme,
    compact_laplacian,
    compact_scheme,
    convergence_table,
    taylor_closure,
)
from numerics.support import pairwise_orders

EPS = np.finfo(float).eps
TOL_ORDER = 0.2  # the project's tolerance on observed against design order
NS = {"central": (32, 64, 128, 256), "compact": (128, 192, 256, 384)}
MAKE = {"central": central_laplacian, "compact": compact_laplacian}
F = Fraction


# --- closures -------------------------------------------------------------------------------


def test_taylor_matching_gives_the_pade_interior_row():
    row = taylor_closure((-1, 1), (-1, 0, 1))
    assert row.alpha == ((-1, F(1, 10)), (1, F(1, 10)))
    assert row.a == ((-1, F(6, 5)), (0, F(-12, 5)), (1, F(6, 5)))
    assert row.local_order == 4  # odd terms cancel by symmetry: error (dx^4/200) u^(6)


def test_compact_and_central_closures_match_the_module_docstring():
    c = compact_scheme()
    assert c.neumann.alpha == ((1, F(6)),)
    assert c.neumann.a == ((0, F(89, 18)), (1, F(-12)), (2, F(15, 2)), (3, F(-4, 9)))
    assert c.neumann.e == F(-5, 3)  # e u'_in/dx = +(5/3)(du/dn)/dx
    assert c.near_dirichlet.alpha == ()
    assert [v for _, v in c.near_dirichlet.a] == [F(5, 6), F(-5, 4), F(-1, 3), F(7, 6),
                                                   F(-1, 2), F(1, 12)]
    assert (c.interior.local_order, c.neumann.local_order, c.near_dirichlet.local_order) == (
        4, 4, 4)
    s = central_scheme()
    assert s.neumann.a == ((0, F(-2)), (1, F(2))) and s.neumann.e == F(-2)  # mirrored ghost
    assert (s.interior.local_order, s.neumann.local_order) == (2, 1)


def _row_on_monomial(row, p: int) -> Fraction:
    """(left - right) of a closure row for u = x^p about x = 0 with h = 1, in exact arithmetic:
    w_k = p (p-1) k^(p-2), u_k = k^p, u'(0) = [p == 1]."""
    def w(k):
        return F(p * (p - 1)) * F(k) ** (p - 2) if p >= 2 else F(0)
    left = w(0) + sum(c * w(k) for k, c in row.alpha)
    right = sum(c * F(k) ** p for k, c in row.a) + (row.e if p == 1 else 0)
    return left - right


@pytest.mark.parametrize("scheme", [central_scheme, compact_scheme])
def test_closure_orders_hold_on_monomials(scheme):
    """Independent of sympy: a row of local order q is exact for x^p, p <= q + 1, and not for
    x^(q+2) (its error term is then proportional to h^q u^(q+2))."""
    s = scheme()
    for row in (s.interior, s.neumann, s.near_dirichlet):
        q = row.local_order
        assert all(_row_on_monomial(row, p) == 0 for p in range(q + 2))
        assert _row_on_monomial(row, q + 2) != 0


def test_taylor_matching_refuses_a_degenerate_stencil():
    with pytest.raises(ValueError, match="no unique closure"):
        taylor_closure((1,), (-1, 0, 1, 2, 3))


def test_central_operator_is_the_classic_matrix():
    dx = 1.0 / 5
    op = central_laplacian(Grid1D(0.0, 1.0, 5, dirichlet(0.3), neumann(0.7)))
    B = np.array([[-2, 1, 0, 0, 0], [1, -2, 1, 0, 0], [0, 1, -2, 1, 0], [0, 0, 1, -2, 1],
                  [0, 0, 0, 2, -2]]) / dx**2
    g = np.array([0.3, 0, 0, 0, 2 * dx * 0.7]) / dx**2
    assert op.explicit and op.order == 2
    assert np.allclose(op.matrix(), B, rtol=1e-14) and np.allclose(op.g, g, rtol=1e-14)


def test_compact_operator_needs_room_for_its_closures():
    with pytest.raises(ValueError, match="at least 8 intervals"):
        compact_laplacian(Grid1D(0.0, 1.0, 6, dirichlet(1.0), neumann()))
    assert compact_laplacian(Grid1D(0.0, 1.0, 4, PERIODIC, PERIODIC)).grid.size == 4


# --- convergence ----------------------------------------------------------------------------

CASES = list(MANUFACTURED)  # neumann-neumann (fronts), chute, periodic, and the other two ends
LOCAL = {"central": {"neumann-neumann": 1, "chute": 1, "periodic": 2, "dirichlet-dirichlet": 2,
                     "neumann-dirichlet": 1},
         "compact": dict.fromkeys(CASES, 4)}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_observed_orders_match_design_orders(scheme, case):
    t = convergence_table(scheme, case, NS[scheme])
    print("\n" + t.format())
    assert t.design_order == {"central": 2, "compact": 4}[scheme]
    assert t.local_order == LOCAL[scheme][case]
    # global error (a boundary-value solve through shifted_solve): the design order
    assert np.all(np.abs(np.array(t.solve_order) - t.design_order) <= TOL_ORDER), t.solve_order
    # truncation error of apply: the lowest local order of the rows used (1 at a central
    # Neumann node, whose O(dx) error still gives an O(dx^2) solution)
    assert np.all(np.abs(np.array(t.apply_order) - t.local_order) <= TOL_ORDER), t.apply_order
    # the banded LU is backward stable: error ~ bandwidth * eps (bandwidth <= 6 here)
    assert max(t.residual) <= 16 * EPS, t.residual


def test_order_check_catches_a_low_order_closure():
    """A compact scheme with the central O(dx) Neumann row drops to global order 2: the
    convergence test fails it, so the test can fail."""
    c, s = compact_scheme(), central_scheme()
    bad = Scheme("compact-bad-neumann", 4, c.interior, s.neumann, c.near_dirichlet)
    t = convergence_table(bad, "neumann-neumann", NS["compact"])
    assert max(t.solve_order) < 4 - 1.0


def test_convergence_table_formats_and_validates():
    t = convergence_table("compact", "periodic", (16, 32, 64, 128))
    text = t.format()
    assert "compact-4 on periodic: design order 4" in text and len(text.splitlines()) == 6
    assert str(t) == text and len(t.solve_order) == 3
    assert pairwise_orders([1.0, 0.5], [1.0, 0.0625]) == pytest.approx((4.0,))
    with pytest.raises(ValueError, match="bc_case"):
        convergence_table("spectral", "periodic", (16, 32))


# --- spectra --------------------------------------------------------------------------------

SLOWEST = {  # |slowest non-zero eigenvalue| of d^2/dx^2 for each case (L = b - a)
    "neumann-neumann": lambda L: (np.pi / L) ** 2, "chute": lambda L: (np.pi / (2 * L)) ** 2,
    "periodic": lambda L: (2 * np.pi / L) ** 2, "dirichlet-dirichlet": lambda L: (np.pi / L) ** 2,
    "neumann-dirichlet": lambda L: (np.pi / (2 * L)) ** 2,
}
RHO_DX2 = {"central": lambda case: 4.0,  # interior symbols: 4 and 6/dx^2; Neumann boundary mode
           "compact": lambda case: 9.27 if "neumann" in case or case == "chute" else 6.0}


@pytest.mark.parametrize("n", [12, 40, 150])
@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_spectrum_is_real_and_non_positive(scheme, case, n):
    """Usable by explicit and implicit steppers: real eigenvalues <= 0 (one zero mode only
    where the BCs allow constants), well-conditioned eigenvectors, rho*dx^2 bounded."""
    m = MANUFACTURED[case]
    op = MAKE[scheme](m.grid(n))
    lam, V = np.linalg.eig(op.matrix())
    rho = np.max(np.abs(lam))
    assert np.max(np.abs(lam.imag)) <= 1e-10 * rho  # round-off: eps * cond(V) * rho
    zero = np.abs(lam) <= 1e-10 * rho
    assert zero.sum() == (1 if case in ("neumann-neumann", "periodic") else 0)
    assert np.max(lam.real[~zero]) <= -0.5 * SLOWEST[case](m.b - m.a)
    assert np.linalg.cond(V) <= 50.0  # measured <= 6: mildly non-normal
    assert rho * op.grid.dx**2 <= RHO_DX2[scheme](case) * (1 + 1e-12)  # attained for even n
    assert op.spectral_radius() == pytest.approx(rho, rel=1e-12)


@pytest.mark.parametrize("scheme, case", [("central", "neumann-neumann"),
                                          ("compact", "chute"), ("compact", "periodic")])
def test_spectral_radius_of_large_grids_errs_on_the_safe_side(scheme, case):
    """Above 400 unknowns: Gershgorin (explicit) or ARPACK + 1 % (compact) against dense."""
    op = MAKE[scheme](MANUFACTURED[case].grid(420))
    exact = np.max(np.abs(np.linalg.eigvals(op.matrix())))
    assert exact * (1 - 1e-12) <= op.spectral_radius() <= 1.02 * exact  # eigvals' round-off


# --- shifted solves and input checks --------------------------------------------------------


@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_shifted_solve_inverts_and_batches(scheme):
    op = MAKE[scheme](MANUFACTURED["chute"].grid(40))
    r = np.random.default_rng(1).standard_normal((3, op.grid.size))
    c = 0.05
    u = op.shifted_solve(c, r)
    # residual measured through apply: eps * (|r| + c |D2 u|) up to cond(I - c D2) ~ c rho ~ 1e3
    res = np.abs(u - c * op.apply(u) - r).max() / (np.abs(r).max() + c * np.abs(op.apply(u)).max())
    assert res <= 1e-12
    assert np.allclose(op.shifted_solve(c, r[1]), u[1], rtol=1e-14, atol=0)


def test_shift_cache_is_bounded_and_inputs_are_checked():
    op = compact_laplacian(MANUFACTURED["chute"].grid(16))
    r = np.ones(op.grid.size)
    for c in np.linspace(0.01, 0.2, 12):
        op.shifted_solve(c, r)
    assert sum(isinstance(k, float) for k in op._lu_cache) <= 8
    with pytest.raises(ValueError, match="unknowns"):
        op.apply(np.ones(op.grid.size + 1))
    with pytest.raises(ValueError, match="finite shift"):
        op.shifted_solve(float("nan"), r)


# --- 2D -------------------------------------------------------------------------------------

PER, CHUTE = MANUFACTURED["periodic"], MANUFACTURED["chute"]


def _slab_solution(X, Z):
    """U = 1 + (1 + p(x)) (q(z) - 1) with p periodic, q the chute function: U = 1 at z = -h
    and U_z = 0 at z = 0 for every x, as the 1D BCs along z require; not separable."""
    U = 1.0 + (1.0 + PER.u(X)) * (CHUTE.u(Z) - 1.0)
    lap = PER.d2u(X) * (CHUTE.u(Z) - 1.0) + (1.0 + PER.u(X)) * CHUTE.d2u(Z)
    return U, lap


def _slab(scheme: str, nx: int, nz: int, x_bc: str = "periodic") -> Laplacian2D:
    gx = (PER.grid(nx) if x_bc == "periodic"
          else Grid1D(0.0, 2 * np.pi, nx, neumann(0.0), neumann(0.0)))
    return Laplacian2D(MAKE[scheme](gx), MAKE[scheme](CHUTE.grid(nz)))


@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_laplacian2d_is_the_kronecker_sum(scheme):
    lap = _slab(scheme, 12, 10)
    U = np.random.default_rng(2).standard_normal(lap.shape)
    ox, oz = lap.op_x, lap.op_z
    gx = ox.apply(np.zeros(ox.grid.size))  # A^{-1} g along each axis
    gz = oz.apply(np.zeros(oz.grid.size))
    ref = (lap.matrix() @ U.ravel()).reshape(lap.shape) + gx[:, None] + gz[None, :]
    assert np.allclose(lap.apply(U), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    lam = np.linalg.eigvals(lap.matrix())
    rho = np.max(np.abs(lam))
    assert np.max(np.abs(lam.imag)) <= 1e-10 * rho and np.max(lam.real) < 0.0
    assert lap.spectral_radius() == pytest.approx(rho, rel=1e-10)
    assert lap.order == {"central": 2, "compact": 4}[scheme] and lap.grid.shape == lap.shape


@pytest.mark.parametrize("x_bc", ["periodic", "neumann"])
@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_laplacian2d_shifted_solve_is_exact(scheme, x_bc):
    lap = _slab(scheme, 16, 12, x_bc)
    R = np.random.default_rng(3).standard_normal((2,) + lap.shape)  # a batch of two
    c = 0.03
    U = lap.shifted_solve(c, R)
    LU = lap.apply(U)
    # cond(I - c lap) ~ c rho ~ 1e2 on this grid: residual ~ eps * 1e2 relative
    assert np.abs(U - c * LU - R).max() / (np.abs(R).max() + c * np.abs(LU).max()) <= 1e-12
    with pytest.raises(ValueError, match="trailing shape"):
        lap.apply(np.zeros((3, 3)))


@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_laplacian2d_observed_order(scheme):
    """Periodic x, chute z (rho = 1 at z = -h, rho_z = 0 at z = 0), nx = nz = n."""
    ns = (32, 48, 64, 96, 128)
    c = (2.0 / np.pi) ** 2  # as in convergence_table, for the z extent h = 2
    dx, e_apply, e_solve = [], [], []
    for n in ns:
        lap = _slab(scheme, n, n)
        U, W = _slab_solution(*lap.grid.mesh())
        dx.append(lap.op_z.grid.dx)
        e_apply.append(np.abs(lap.apply(U) - W).max())
        e_solve.append(np.abs(lap.shifted_solve(c, U - c * W) - U).max())
    design = lap.order
    local = 1 if scheme == "central" else 4  # the central O(dx) Neumann row in z
    assert np.all(np.abs(np.array(pairwise_orders(dx, e_solve)) - design) <= TOL_ORDER)
    assert np.all(np.abs(np.array(pairwise_orders(dx, e_apply)) - local) <= TOL_ORDER)


# --- benchmarks (pytest-benchmark; run with make bench) -------------------------------------


@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_benchmark_apply_1d_n1024(benchmark, scheme):
    op = MAKE[scheme](Grid1D(0.0, 50.0, 1024, neumann(), neumann()))
    u = np.tanh(op.grid.x - 25.0)  # a front
    out = benchmark(op.apply, u)
    assert out.shape == u.shape and np.all(np.isfinite(out))


@pytest.mark.parametrize("scheme", ["central", "compact"])
def test_benchmark_apply_2d_256x64(benchmark, scheme):
    gx = Grid1D(0.0, 40.0, 256, PERIODIC, PERIODIC)
    gz = Grid1D(-2.0, 0.0, 64, dirichlet(1.0), neumann(0.0))
    lap = Laplacian2D(MAKE[scheme](gx), MAKE[scheme](gz))
    X, Z = lap.grid.mesh()
    U = 1.0 - 0.1 * np.cos(2 * np.pi * X / 40.0) * np.sin(np.pi * (Z + 2.0) / 4.0)
    out = benchmark(lap.apply, U)
    assert out.shape == lap.shape and np.all(np.isfinite(out))
