"""Grids: unknowns, coordinates and boundary values of Grid1D and Grid2D; Gregory's rule on
uniform nodes."""

import math

import numpy as np
import pytest

from numerics.rho.grids import BC, PERIODIC, Grid1D, Grid2D, dirichlet, gregory, neumann


def test_unknowns_follow_the_boundary_conditions():
    chute = Grid1D(-2.0, 0.0, 8, dirichlet(1.0), neumann(0.0))  # rho(-h) = 1, rho_z(0) = 0
    assert chute.size == 8 and chute.x[0] == pytest.approx(-1.75) and chute.x[-1] == 0.0
    front = Grid1D(0.0, 4.0, 8, neumann(), neumann())
    assert front.size == 9 and np.allclose(front.x, np.linspace(0.0, 4.0, 9))
    ring = Grid1D(0.0, 1.0, 8, PERIODIC, PERIODIC)
    assert ring.size == 8 and ring.x[-1] == pytest.approx(7 / 8)
    assert ring.dx == chute.dx / 2.0


def test_full_fills_dirichlet_values_and_periodic_copy():
    g = Grid1D(0.0, 1.0, 4, dirichlet(2.0), dirichlet(-1.0))
    assert np.array_equal(g.full(np.array([5.0, 6.0, 7.0])), [2.0, 5.0, 6.0, 7.0, -1.0])
    p = Grid1D(0.0, 1.0, 4, PERIODIC, PERIODIC)
    out = p.full(np.arange(8.0).reshape(2, 4))  # batch axes are kept
    assert np.array_equal(out[:, -1], out[:, 0]) and out.shape == (2, 5)


@pytest.mark.parametrize("kw, match", [
    ({"a": 1.0, "b": 0.0}, "a < b"),
    ({"n": 3}, "at least 4"),
    ({"left": PERIODIC}, "both ends"),
])
def test_grid1d_rejects_bad_input(kw, match):
    args = {"a": 0.0, "b": 1.0, "n": 8, "left": neumann(), "right": neumann()} | kw
    with pytest.raises(ValueError, match=match):
        Grid1D(**args)


def test_bc_rejects_unknown_kind_and_nan():
    with pytest.raises(ValueError, match="dirichlet, neumann or periodic"):
        BC("robin")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        dirichlet(float("nan"))


def test_grid2d_shape_mesh_and_full():
    slab = Grid2D(Grid1D(0.0, 1.0, 4, PERIODIC, PERIODIC),
                  Grid1D(-1.0, 0.0, 4, dirichlet(1.0), neumann(0.0)))
    assert slab.shape == (4, 4) and slab.size == 16
    X, Z = slab.mesh()
    assert X.shape == Z.shape == slab.shape
    assert np.all(X[:, 0] == slab.x.x) and np.all(Z[0, :] == slab.z.x)
    F = slab.full(np.zeros(slab.shape))
    assert F.shape == (5, 5)
    assert np.all(F[:, 0] == 1.0) and np.all(F[:, 1:] == 0.0)  # z = -h row, then unknowns
    with pytest.raises(ValueError, match="trailing shape"):
        slab.full(np.zeros((3, 4)))


def test_gregory_exact_for_quintics_and_order_6():
    x = np.linspace(-1.0, 0.0, 11)
    for k in range(6):
        exact = (0.0 - (-1.0) ** (k + 1)) / (k + 1)
        assert abs(gregory(x**k, 0.1) - exact) < 1e-15
    errs, ns = [], (10, 20, 40, 80)
    for n in ns:
        z = np.linspace(0.0, 1.3, n + 1)
        exact = (math.exp(2.6) * (2 * math.sin(3.9) - 3 * math.cos(3.9)) + 3) / 13
        errs.append(abs(gregory(np.exp(2 * z) * np.sin(3 * z), 1.3 / n) - exact))
    order = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert abs(-order - 6) < 0.2


def test_gregory_refuses_short_grids():
    with pytest.raises(ValueError, match="intervals"):
        gregory(np.ones(8), 0.1)
