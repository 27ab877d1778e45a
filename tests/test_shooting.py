"""numerics.rho.shooting: independent depth, stability and counting of stationary states."""

import math

import numpy as np
import pytest

from numerics.rho import shooting


def test_shooting_converges_with_tolerance():
    a = shooting.shoot_depth(0.5, 1.2, rtol=1e-8).h
    b = shooting.shoot_depth(0.5, 1.2, rtol=1e-13).h
    c = shooting.shoot_depth_mp(0.5, 1.2, digits=20)
    assert abs(b - float(c)) < 1e-12 < abs(a - float(c)) * 1e3


def test_static_eigenvalue_is_lambda_of_h():
    for d, h in [(1.2, 3.0), (1.5, 1.0), (0.7, 5.0)]:
        mu = shooting.principal_eigenvalue(1.0, d, h)
        assert mu == pytest.approx(d - 1 - math.pi**2 / (4 * h**2), abs=1e-9)


def test_inadmissible_rho0_is_refused():
    with pytest.raises(ValueError, match="not admissible"):
        shooting.shoot_depth(0.3, 0.45)  # delta < 1/2: no monotone profile reaches 1
    with pytest.raises(ValueError):
        shooting.shoot_depth(1.2, 1.5)


def test_counting_finds_both_branches_in_the_bistable_band():
    c = shooting.count_stationary(3.0, 1.2)
    assert c.n_flowing == 2 and c.n_stable_flowing == 1
    assert c.static_mu0 < 0  # h < h_c: static layer stable too
    g, curve = shooting.refined_grid(0.8)
    assert np.nanmax(curve) > 15  # the branch diverging at rho_1 is resolved
