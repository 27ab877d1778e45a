"""Eqs. (5)-(6): chute statics, sign convention and the yield direction."""

import numpy as np
import pytest
import sympy as sp

from theory import chute_statics as cs
from theory.symbols import g, varphi, z


def test_eq6_from_eq5():
    st = cs.static_stresses()
    assert sp.simplify(st.sigma_zz + g * sp.cos(varphi) * z) == 0
    assert sp.simplify(st.sigma_xz - g * sp.sin(varphi) * z) == 0
    assert st.sigma_xx_x == 0
    assert st.eq5_residuals == (0, 0)


def test_static_relation_and_phi():
    st = cs.static_stresses()
    assert sp.simplify(st.shear_to_normal + sp.tan(varphi)) == 0
    assert st.phi_plane == sp.tan(varphi)


def test_sign_convention_is_compressive_and_x_downhill():
    assert cs.static_stresses().conventions == ((-1, 1),)


def test_stationarity_requires_specific_sigma_xx():
    yd = cs.yield_direction()
    assert sp.simplify(yd.sigma_xx_required - (cs.szz + 2 * cs.sxz**2 / cs.szz)) == 0
    assert sp.simplify(yd.K_required - (1 + 2 * cs.T**2)) == 0
    assert yd.K_minimising == (1 + 2 * cs.T**2,)


def test_mohr_circle_and_maximum():
    yd = cs.yield_direction()
    assert yd.mohr_residual == 0
    assert sp.simplify(yd.phi_at_K_required - cs.T) == 0
    assert sp.simplify(yd.phi_isotropic - cs.T / sp.sqrt(1 - cs.T**2)) == 0
    assert float(yd.curvature_at_K_required.subs(cs.T, 0.4)) < 0  # a maximum of |R|


def test_y_directions_unbounded_when_sigma_yy_zero():
    assert cs.yield_direction().ratio_near_y_limit == sp.oo


def test_plane_ratio_at_zero():
    R = cs.plane_ratio()
    assert sp.simplify(R.subs(cs.theta, 0) - cs.sxz / cs.szz) == 0


@pytest.mark.parametrize("vp", [0.1, 0.5, 0.7])
def test_yield_ratio_numbers(vp):
    t = np.tan(vp)
    assert cs.chute_yield_ratio(vp, cs.plane_parallel_K(vp)) == pytest.approx(t, rel=1e-14)
    assert cs.chute_yield_ratio(vp, 1.0) == pytest.approx(t / np.sqrt(1 - t * t), rel=1e-14)
    Ks = np.linspace(0.3, 4.0, 50)
    assert np.all(cs.chute_yield_ratio(vp, Ks) >= t * (1 - 1e-14))


def test_yield_ratio_matches_brute_force():
    th = np.linspace(-np.pi / 2, np.pi / 2, 200001)
    s_xx, s_zz, s_xz = 1.3, 1.0, -0.35
    nvec = np.stack([-np.sin(th), np.cos(th)])
    mvec = np.stack([np.cos(th), np.sin(th)])
    S = np.array([[s_xx, s_xz], [s_xz, s_zz]])
    s_nn = np.einsum("it,ij,jt->t", nvec, S, nvec)
    s_mn = np.einsum("it,ij,jt->t", mvec, S, nvec)
    brute = np.max(np.abs(s_mn / s_nn))
    # grid spacing 1.6e-5 rad, quadratic peak: value error < 1e-9
    assert cs.yield_ratio(s_xx, s_zz, s_xz) == pytest.approx(brute, rel=1e-8)


def test_yield_ratio_unbounded_with_tension():
    assert cs.yield_ratio(1.0, 1.0, -1.2) == np.inf  # C < r: some plane has sigma_nn <= 0
    assert cs.chute_yield_ratio(np.deg2rad(50.0), 1.0) == np.inf


@pytest.mark.parametrize(
    "fn, args",
    [
        (cs.chute_yield_ratio, (0.0, 1.0)),
        (cs.chute_yield_ratio, (2.0, 1.0)),
        (cs.chute_yield_ratio, (0.3, -1.0)),
        (cs.chute_yield_ratio, (np.nan, 1.0)),
        (cs.yield_ratio, (np.nan, 1.0, 0.1)),
        (cs.plane_parallel_K, (np.nan,)),
        (cs.plane_parallel_K, (-0.1,)),
    ],
)
def test_bad_input(fn, args):
    with pytest.raises(ValueError):
        fn(*args)
