"""Tests of numerics.rho.chute_slab (Eq. 4 on the chute slab) and of its verification entry
(verification.claims.sim_slab, quick variants).

Orders shown here: the speed's x-order (central 2, compact 4) in the quick resolution study,
SBDF2's temporal order 2 on the split problem, the projection's O(dz^4).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from numerics.rho import chute_slab as cs
from numerics.rho.grids import Grid1D, dirichlet, neumann
from numerics.rho.steppers import RK4, SBDF2, integrate
from verification.claims import sim_slab as ss

D, H = 1.6, 1.98  # bistable (h_s = 1.966 < h < h_c = 2.028), above the Maxwell depth 1.9725


@pytest.fixture(scope="module")
def quick_case():
    """delta = 1.6 spreading case at low cost (3 points per front width, nz = 16)."""
    return ss.slab_case(D, ss.ALPHA_SPREAD, nz=16, ppw=3, t_gaps=6, back=12, ahead=10,
                        dt_gap=0.05)


# --------------------------------------------------------------------------- operators


@pytest.mark.parametrize("x_bc", ["neumann", "periodic"])
@pytest.mark.parametrize("scheme", ["central", "compact", ("central", "compact")])
def test_split_shifted_solve_is_exact(x_bc, scheme):
    prob = cs.slab_problem(D, H, 20.0, 16, 8, scheme, x_bc)
    op = prob.op
    rng = np.random.default_rng(1)
    R = 1.0 + 0.1 * rng.standard_normal(op.shape)
    for c in (0.3, 2.0, 40.0):  # 1 - c sigma > 0, < 0 and large (sigma = 0.6)
        U = op.shifted_solve(c, R)
        assert np.max(np.abs(U - c * op.apply(U) - R)) < 1e-11 * (1 + c)


def test_split_and_unsplit_are_the_same_equation():
    a = cs.slab_problem(D, H, 20.0, 16, 8, split=True)
    b = cs.slab_problem(D, H, 20.0, 16, 8, split=False)
    rng = np.random.default_rng(2)
    U = 1.0 - 0.3 * rng.random(a.op.shape)
    assert np.max(np.abs(a.rhs(U) - b.rhs(U))) < 1e-12
    assert a.op.top_rate < 0  # h < h_c: rho = 1 stable, every implicit step solvable


def test_split_solve_refused_above_the_neutral_curve():
    prob = cs.slab_problem(D, 2.5, 20.0, 16, 8)  # h > h_c = 2.03: top rate > 0
    top = prob.op.top_rate
    assert top > 0
    with pytest.raises(ValueError, match="singular or indefinite"):
        prob.op.shifted_solve(1.0 / top, np.ones(prob.op.shape))
    with pytest.raises(ValueError, match="1/sigma"):
        prob.op.shifted_solve(1.0 / prob.op.sigma, np.ones(prob.op.shape))


def test_sbdf2_temporal_order_on_the_split_problem():
    # state at t = 40 for dt, dt/2, dt/4 (x: 16 nodes, z: 8): successive differences fall
    # by 4 (order 2)
    prob = cs.slab_problem(D, H, 20.0, 16, 8, x_bc="periodic")
    g = prob.op.grid
    X, Z = g.mesh()
    u0 = 1.0 - 0.3 * np.cos(np.pi * Z / (2 * H)) * (1 + 0.5 * np.cos(2 * np.pi * X / 20.0))
    ends = [integrate(prob, u0, (0.0, 40.0), SBDF2(), dt=dt).u[-1] for dt in (2.0, 1.0, 0.5)]
    d1, d2 = (np.max(np.abs(ends[k + 1] - ends[k])) for k in range(2))
    assert math.log2(d1 / d2) == pytest.approx(2.0, abs=0.2)


def test_rk4_and_sbdf2_agree():
    prob = cs.slab_problem(D, H, 20.0, 16, 8, x_bc="periodic")
    g = prob.op.grid
    X, Z = g.mesh()
    u0 = 1.0 - 0.3 * np.cos(np.pi * Z / (2 * H)) * (1 + 0.5 * np.cos(2 * np.pi * X / 20.0))
    rk = integrate(prob, u0, (0.0, 2.0), RK4()).u[-1]  # at its stability limit: O(dt^4) tiny
    sb = integrate(prob, u0, (0.0, 2.0), SBDF2(), dt=0.005).u[-1]
    # SBDF2's error at dt = 0.005: ~ dt^2 * |u_ttt| ~ 1e-6 at most here
    assert np.max(np.abs(rk - sb)) < 1e-5


# --------------------------------------------------------------------------- amplitude


def test_projection_order_four():
    # 1 - rho = cos(kz)(1 + 0.3 z^2): rho = 1 at the bed, rho_z = 0 at the surface, and A is
    # not exact for the trapezoidal rule; error O(dz^4)
    h, k = 1.7, math.pi / (2 * 1.7)

    def u(z):
        return np.cos(k * z) * (1 + 0.3 * z**2)

    exact = (2 / h) * quad(lambda z: u(z) * math.cos(k * z), -h, 0, epsabs=1e-15)[0]
    errs = []
    for n in (8, 16, 32):
        gz = Grid1D(-h, 0.0, n, dirichlet(1.0), neumann(0.0))
        errs.append(abs(cs.projected_amplitude(1.0 - u(gz.x), gz) - exact))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert orders == pytest.approx([4.0, 4.0], abs=0.2)


@pytest.mark.parametrize("x_bc", ["neumann", "periodic"])
def test_edge_tracker_on_a_smooth_region(x_bc):
    # phi(r) = s(r - w) - s(r + w), s the logistic 1/(1 + e^{kappa y}): smooth and even in
    # r = x - x_c (no kink at the centre), ~1 inside |r| < w; periodic: w = 40 leaves e^-15
    # where the tails of the two edges meet
    L, kappa, A2 = 200.0, 0.25, 0.3
    w = 60.0 if x_bc == "neumann" else 40.0

    def s(y):
        return 1 / (1 + np.exp(kappa * y))

    def phi(r):
        return s(r - w) - s(r + w)

    g = cs.slab_grid(H, L, 400, 8, x_bc)
    xc = 0.0 if x_bc == "neumann" else L / 2
    rho = 1.0 - A2 * np.outer(phi(g.x.x - xc), np.cos(np.pi * g.z.x / (2 * H)))
    plateau, left, right, far, half = cs.EdgeTracker(g).measure(0.0, rho)
    A_mode = A2 * cs.projected_amplitude(1 - np.cos(np.pi * g.z.x / (2 * H)), g.z)
    assert plateau == pytest.approx(A_mode * phi(0.0), rel=1e-12)
    # cubic interpolation error (3/128) dx^4 max|phi^(4)|/|phi'| ~ 2e-5 at dx = 0.5
    r_half = brentq(lambda r: phi(r) - phi(0.0) / 2, 0.0, 2 * w, xtol=1e-13)
    assert right - xc == pytest.approx(r_half, abs=2e-5)
    assert xc - left == pytest.approx(r_half, abs=2e-5)
    far_node = g.x.x[-1] if x_bc == "neumann" else 0.0
    assert far == pytest.approx(A_mode * phi(far_node - xc), rel=1e-12)
    # int A dx / (edges * plateau) = int_0^{L or L/2} phi dr / phi(0): the trapezoidal rule is
    # spectrally accurate for this smooth, even integrand up to the seam of the periodic
    # extension, where phi' jumps by 2 kappa e^-15: dx^2/12 times that is 3e-9
    reach = L if x_bc == "neumann" else L / 2
    exact = quad(phi, 0, reach, epsabs=1e-13, points=[w])[0] / phi(0.0)
    assert half == pytest.approx(exact, abs=1e-8)


def test_periodic_tracker_needs_even_nx():
    with pytest.raises(ValueError, match="even nx"):
        cs.EdgeTracker(cs.slab_grid(H, 20.0, 15, 8, "periodic"))


# --------------------------------------------------------------------------- scene


def test_flowing_profile_and_refusal_below_h_s():
    rho = cs.flowing_profile(D, H, 32)
    assert rho[0] == 1.0 and 0.6 < rho[-1] < 0.8  # flowing: rho_0 well below 1
    with pytest.raises(RuntimeError, match="no stable flowing layer"):
        cs.flowing_profile(D, 1.9, 32)  # h_s(1.6) = 1.966


def test_spreading_and_shrinking_have_the_ae_signs(quick_case):
    shrink = ss.slab_case(D, ss.ALPHA_SHRINK, nz=16, ppw=3, t_gaps=6, back=12, ahead=10,
                          dt_gap=0.05)
    up, down = ss.run_case(quick_case), ss.run_case(shrink)
    assert up.speed > 0 > down.speed
    # the AE's speeds to ~1e-3 relative (the slab's measured deviation is 8e-4 and 2e-4)
    assert up.speed == pytest.approx(quick_case.front.v, rel=3e-3)
    assert down.speed == pytest.approx(shrink.front.v, rel=3e-3)
    for r in (up, down):
        # the crossing speed and the equivalent-width speed agree to the grid-phase error
        assert r.speed_crossing == pytest.approx(r.speed, rel=1e-3)
        assert r.far_field < 1e-3 and r.plateau_drift < 1e-4


def test_mirror_and_periodic_geometries_agree(quick_case):
    # central x: its no-flux row is the mirrored ghost node, so the periodic domain of twice
    # the length is the same discrete problem (up to round-off); compact x: its one-sided
    # no-flux closure differs from the mirrored Pade row by O(dx^4) where rho is flat
    c = quick_case
    common = dict(dt=c.dt, edge=2 / c.front.kappa)
    for scheme, rel in ((("central", "compact"), 1e-10), ("compact", 1e-6)):
        half = cs.spreading_speed(D, c.h, c.length, c.width, c.nx, 8, c.T / 2, scheme=scheme,
                                  **common)
        full = cs.spreading_speed(D, c.h, 2 * c.length, c.width, 2 * c.nx, 8, c.T / 2,
                                  x_bc="periodic", scheme=scheme, **common)
        assert full.speed == pytest.approx(half.speed, rel=rel)
        assert full.speed_crossing == pytest.approx(half.speed_crossing, rel=rel)


def test_speed_orders_in_z_and_time(quick_case):
    # the error budget of sim_slab assumes order 4 in nz (compact, from nz/2 = 16 up) and 2
    # in dt (SBDF2) for the measured speed itself: successive differences fall by 16 and 4
    # (at nz = 8 the compact closures are still pre-asymptotic: 3.2 from 8, 16, 32)
    c = quick_case
    vz = [ss.run_case(c, nz=n).speed for n in (16, 32, 64)]
    vt = [ss.run_case(c, nz=8, dt=c.dt / k).speed for k in (1, 2, 4)]
    order_z = math.log2(abs(vz[1] - vz[0]) / abs(vz[2] - vz[1]))
    order_t = math.log2(abs(vt[1] - vt[0]) / abs(vt[2] - vt[1]))
    assert order_z == pytest.approx(4.0, abs=0.3)
    assert order_t == pytest.approx(2.0, abs=0.2)


def test_energy_balance_matches_the_fitted_speed(quick_case):
    c = quick_case
    r = cs.spreading_speed(D, c.h, c.length, c.width, c.nx, 16, c.T, dt=c.dt / 2,
                           edge=2 / c.front.kappa)
    eb = cs.energy_balance(r)
    assert eb.e_flowing < 0 < eb.speed  # the flowing layer has the lower energy: it spreads
    # agreement to the temporal error of the run (dt gamma = 0.025: ~3e-5 relative)
    assert eb.speed == pytest.approx(r.speed, rel=1e-4)


def test_scene_refusals():
    with pytest.raises(ValueError, match="width"):
        cs.spreading_speed(D, H, 50.0, 60.0, 40, 8, 10.0)
    with pytest.raises(ValueError, match="x_bc"):
        cs.spreading_speed(D, H, 50.0, 20.0, 40, 8, 10.0, x_bc="dirichlet")
    with pytest.raises(ValueError, match="scheme"):
        cs.spreading_speed(D, H, 50.0, 20.0, 40, 8, 10.0, scheme="spectral")
    with pytest.raises(ValueError, match="stepper"):
        cs.spreading_speed(D, H, 50.0, 20.0, 40, 8, 10.0, stepper="bdf")
    with pytest.raises(ValueError, match="stability limit"):  # SBDF2's reaction limit
        cs.spreading_speed(D, H, 50.0, 20.0, 40, 8, 10.0, dt=50.0)


def test_default_dt_above_the_neutral_curve_is_solvable():
    # h = 3 > h_c: the static layer is unstable (top_rate = 0.33 > 0); dt=None caps SBDF2's
    # step (2 from its reaction limit) at a power of two with dt top_rate <= 1/2
    prob = cs.slab_problem(D, 3.0, 80.0, 80, 8)
    r = cs.spreading_speed(D, 3.0, 80.0, 20.0, 80, 8, 20.0)
    assert SBDF2().default_dt(prob, np.full(prob.op.shape, 0.4)) > r.dt  # the cap binds
    assert r.dt * prob.op.top_rate <= 0.5
    assert r.speed > 0 and np.isfinite(r.speed)


# --------------------------------------------------------------------------- verification


def test_quick_resolution_study_orders():
    st = ss.resolution_study(nz=8, ppw_central=(2, 2.83, 4), ppw_compact=(1.41, 2, 2.83),
                             ppw_ref=8, dt_gap=0.1, case_kw=dict(t_gaps=6, back=12, ahead=10))
    orders = st.orders()
    assert orders["central x"][1] == pytest.approx(2.0, abs=0.2)
    assert orders["compact x"][1] == pytest.approx(4.0, abs=0.2)


def test_quick_check_verdict():
    out = ss.simulate_slab_fronts(
        deltas=(1.6,), case_kw=dict(nz=16, ppw=3, t_gaps=6, back=12, ahead=10, dt_gap=0.05),
        study_kw=dict(nz=8, ppw_central=(2, 2.83, 4), ppw_compact=(1.41, 2, 2.83), ppw_ref=8,
                      dt_gap=0.1, case_kw=dict(t_gaps=6, back=12, ahead=10)),
        maxwell_deltas=())
    assert out.verdict == "confirmed"
    rows = out.evidence["cases"]
    assert [np.sign(r["v_slab"]) for r in rows] == [1.0, -1.0]
    assert rows[0]["Delta"] > 2 * rows[0]["Delta_error"]  # resolved at delta = 1.6
    assert "work_precision" in out.evidence


# the verdict logic of the slab check: tests/test_falsify_sim_slab.py (stand-in measurements)


def test_maxwell_depth_exact_vs_ae():
    m = ss.maxwell_depth(1.6, n=32)
    assert m["error"] < 1e-7
    # AE h_M above the exact one by ~1.3e-6 relative (measured at n = 64 too)
    assert 0 < m["rel_deviation"] < 1e-5
    assert abs(m["rel_deviation"]) > 10 * m["error"] / m["h_M_exact"]
