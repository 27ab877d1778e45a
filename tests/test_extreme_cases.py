"""Stiff and extreme cases of issue #3: each gives the right answer within its stated error or
stops with a clear error; none returns NaN silently.

* delta - 1/2 = 1e-6: h_s ~ 23, the flowing branch passes near the saddles rho = 0 and 1;
* delta = 50: stiff reaction (max |f'| ~ 50 sets the explicit step limits);
* h = 0.05: very thin layer, only rho = 1, decaying at lambda(h) ~ -987;
* h = 100: deep layer, rho_0 ~ 1e-47;
* a front under-resolved by the grid.

Reference values come from theory (exact) or from the discrete problem itself (the discrete
eigenvalue of rho = 1, a Newton stationary state) so that each error is split into its
spatial and its temporal part.
"""

import math

import numpy as np
import pytest

from numerics.rho import continuation as C
from numerics.rho import scenes as R
from numerics.rho.newton import ConvergenceError
from numerics.rho.stencils import compact_laplacian
from numerics.rho.steppers import BDF, RK4, SBDF2, integrate
from theory import front_speed
from theory.chute_stability import growth_rate as lambda_exact
from theory.stationary import existence_limit, profile, stationary_rho0


def discrete_lambda(delta: float, h: float, n: int) -> float:
    """Largest growth rate of rho = 1 on the compact grid (the rate time stepping converges
    to; it differs from lambda(h) by the O(dz^4) spatial error only)."""
    bvp = C.ChuteBVP.on_grid(delta, n, compact_laplacian)
    return float(bvp.growth_rates(np.ones(bvp.size), h, 1)[0])


# ----------------------------------------------------------------------------- delta -> 1/2

EPS = 1e-6
D_HALF = 0.5 + EPS


@pytest.fixture(scope="module")
def hs_half():
    return float(existence_limit(D_HALF).h_s)


def test_near_half_fold_by_extended_system(hs_half):
    """h_s(1/2 + 1e-6) ~ 23.05 by Moore-Spence folds on n = 100, 200, 400 (central) and
    Romberg extrapolation: within its own error estimate of the exact quadrature value."""
    ef = C.extrapolated_fold(D_HALF, 100, levels=3)
    assert 22.5 < ef.h_s < 23.5
    assert abs(ef.h_s - hs_half) <= ef.error_estimate
    assert ef.error_estimate < 1e-6
    # the paper's asymptote -sqrt(2) log(delta - 1/2) + const carries most of h_s
    assert -math.sqrt(2) * math.log(EPS) == pytest.approx(ef.h_s, rel=0.2)
    assert all(np.isfinite(fo.rho).all() and abs(fo.growth_rate) < 1e-10 for fo in ef.folds)


def test_near_half_relaxation_ends_flowing(hs_half):
    """At h = 1.02 h_s the flowing state's slowest mode decays at ~1.4e-6 (the front between
    the two saddles hardly feels the boundaries): SBDF2 at its step limit (dt = 2) would need
    ~1e7 steps; BDF adapts its steps and reaches t = 2e7 (~30 e-folds). The layer ends flowing,
    on the Newton state of the same grid (to BDF's tolerance), whose rho_0 is within its
    discretisation error of the exact one (central n = 200: ~0.4 %)."""
    h = 1.02 * hs_half
    n = 200
    newton = C.solve_flowing_layer(D_HALF, h, n)
    assert -1e-5 < newton.growth_rates[0] < 0  # stable, but only just
    r = R.relax(D_HALF, h, "large", n=n, scheme="central", stepper=BDF(1e-8, 1e-12),
                t_end=2e7)
    assert r.flowing and r.converged
    assert np.all(np.isfinite(r.run.u))
    assert np.max(np.abs(r.run.u[-1] - newton.rho[1:])) < 1e-6
    exact = stationary_rho0(h, D_HALF)
    assert abs(r.rho0_final - exact) / exact < 1e-2
    # n -> 2n shrinks the error 4x (central, order 2): it is the spatial one
    fine = C.solve_flowing_layer(D_HALF, h, 2 * n)
    ratio = (newton.rho0 - exact) / (fine.rho0 - exact)
    assert 3.5 < ratio < 4.5


# ----------------------------------------------------------------------------- delta = 50

D_STIFF = 50.0


def test_stiff_reaction_step_limits_and_refusals():
    """max |f'| = delta - 1 = 49 near rho = 1 sets SBDF2's limit dt <= (4/3)/49 whatever the
    grid, and enters RK4's with rho(D2); larger steps are refused, dt=None stays inside."""
    problem = R.chute_layer(D_STIFF, 0.3, 32)
    u0 = np.ones(problem.op.grid.size) - 1e-6
    sb = SBDF2().stability(problem, u0)
    assert sb.reaction == pytest.approx(49, rel=1e-3)
    assert sb.dt_max == pytest.approx(4 / 3 / sb.reaction)
    with pytest.raises(ValueError, match=r"SBDF2: dt = 0.05 exceeds the stability limit"):
        integrate(problem, u0, (0.0, 0.1), SBDF2(), dt=0.05)
    rk = RK4().stability(problem, u0)
    with pytest.raises(ValueError, match=r"RK4: dt = .* exceeds .* valid: 0 < dt <="):
        integrate(problem, u0, (0.0, 0.01), RK4(), dt=2 * rk.dt_max)
    for stepper, lim in ((SBDF2(), sb.dt_max), (RK4(), rk.dt_max)):
        run = integrate(problem, u0, (0.0, 0.02), stepper)
        assert run.dt_max <= lim and np.all(np.isfinite(run.u))


@pytest.mark.parametrize("h", [0.3, 0.2])  # lambda = +21.6 (h > h_c = 0.224) and -12.7
def test_stiff_growth_rate_rk4(h):
    """RK4 at its automatic step: the rate equals the discrete eigenvalue to ~1e-6 (the
    quadratic term changes it by ~|2 - delta| A / |lambda| ~ 1e-6 at A ~ 5e-7) and that one
    equals lambda(h) to the O(dz^4) spatial error (~1e-7)."""
    n = 32
    mu = discrete_lambda(D_STIFF, h, n)
    lam = lambda_exact(h, D_STIFF)
    assert abs(mu - lam) / abs(lam) < 1e-6
    g = R.growth_rate(D_STIFF, h, n=n, stepper="rk4")
    assert abs(g.rate - mu) / abs(mu) < 1e-5


def test_stiff_growth_rate_sbdf2_order_and_error_estimate():
    """SBDF2 with dt and dt/2 (both below the reaction limit): order 2, and the Richardson
    estimate |r(dt/2) - r(dt)|/3 of the dt/2 error is accurate to 25 % (next term O(dt^3))."""
    h, n = 0.3, 32
    mu = discrete_lambda(D_STIFF, h, n)
    spacing = 16 / (2 * math.pi**2 / h**2) / 40  # growth_rate's save spacing
    r1, r2, r4 = (R.growth_rate(D_STIFF, h, n=n, stepper="sbdf2", dt=spacing / k).rate
                  for k in (2, 4, 8))
    order = math.log2((r1 - mu) / (r2 - mu))
    assert abs(order - 2) < 0.2
    est = abs(r2 - r1) / 3
    assert abs(abs(r2 - mu) / est - 1) < 0.25
    assert abs(r4 - mu) < abs(r2 - mu) / 3


def test_stiff_bdf_relaxation_and_growth_rate():
    """BDF (error-controlled, no step limit) relaxes to the flowing state at h = 0.3 as
    SBDF2 does, both within the spatial error (estimated by n -> 2n) of the exact rho_0.

    Its growth rates are only tolerance-accurate: growth_rate perturbs rho = 1 by 1e-7,
    while BDF controls the error of rho ~ 1 at rtol |rho| + atol, so the perturbation carries
    a relative error ~ tol/1e-7 per step (0.6 % at the default rtol 1e-8; ~1e-4 at 1e-12)."""
    h = 0.3
    exact = stationary_rho0(h, D_STIFF)
    rho0 = {}
    for n in (32, 64):
        bdf = R.relax(D_STIFF, h, "large", n=n, stepper=BDF(1e-10, 1e-12), t_end=5.0)
        sb = R.relax(D_STIFF, h, "large", n=n, stepper="sbdf2", t_end=5.0)
        assert bdf.converged and bdf.flowing
        assert abs(bdf.rho0_final - sb.rho0_final) < 1e-9
        rho0[n] = bdf.rho0_final
    est = 16 / 15 * abs(rho0[32] - rho0[64])  # compact, order 4
    assert abs(rho0[32] - exact) <= 1.25 * est
    mu = discrete_lambda(D_STIFF, h, 32)
    errs = [abs(R.growth_rate(D_STIFF, h, n=32, stepper=BDF(rtol, rtol * 1e-2)).rate - mu)
            / mu for rtol in (1e-8, 1e-12)]
    assert errs[0] < 0.02 and errs[1] < errs[0] / 5


# ----------------------------------------------------------------------------- h = 0.05


def test_thin_layer_only_static_and_fast_decay():
    """h = 0.05, delta = 1.2: lambda(h) = 0.2 - pi^2/(4 h^2) = -986.76. RK4 (dt ~ 1e-6 from
    rho(D2) ~ 1e6) measures it to ~1e-6; a large perturbation relaxes to rho = 1; Newton
    from the flowing guess finds rho = 1 and says so."""
    d, h, n = 1.2, 0.05, 32
    lam = lambda_exact(h, d)
    assert lam == pytest.approx(-986.76, abs=0.01)
    mu = discrete_lambda(d, h, n)
    assert abs(mu - lam) / abs(lam) < 1e-6
    g = R.growth_rate(d, h, n=n, stepper="rk4")
    assert abs(g.rate - mu) / abs(mu) < 1e-5
    r = R.relax(d, h, "large", n=n)
    assert not r.flowing and r.converged and abs(1 - r.rho0_final) < 1e-12
    with pytest.raises(ConvergenceError, match="converged to the static state"):
        C.solve_flowing_layer(d, h, n)


# ----------------------------------------------------------------------------- h = 100


def test_deep_layer_flowing_tiny_surface_value():
    """h = 100, delta = 1.2: rho_0 = 1.3e-47 (theory). The relaxed profile matches the exact
    one in max norm to the spatial error (compact: n -> 2n gives 16x, the Richardson estimate
    (16/15)|rho_n - rho_2n| is within 25 %); rho_0 itself lies far below the absolute
    accuracy eps max|rho| of the banded solves: the simulation returns a value within that,
    finite, never NaN, with no subnormal values (integrate would flush and count them)."""
    d, h = 1.2, 100.0
    exact0 = stationary_rho0(h, d)
    assert 0 < exact0 < 1e-45
    prof = profile(exact0, d)
    states = {}
    for n in (400, 800):
        r = R.relax(d, h, "large", n=n, t_end=400.0)
        assert r.flowing and r.converged and np.all(np.isfinite(r.run.u))
        grid = R.layer_grid(R.chute_layer(d, h, n))
        states[n] = grid.nodes, grid.full(r.run.u[-1]), r
    z4, rho4, r4 = states[400]
    _, rho8, _ = states[800]
    err = np.max(np.abs(rho4 - prof.rho_at(z4)))
    est = 16 / 15 * np.max(np.abs(rho4 - rho8[::2]))
    assert err < 1e-4 and abs(err / est - 1) < 0.25
    assert abs(r4.rho0_final - exact0) <= np.finfo(float).eps * np.max(np.abs(rho4))
    # round-off keeps the surface values near 1e-40, far above the subnormal range
    assert r4.run.stats["n_flushed"] == 0


# ----------------------------------------------------------------------------- fronts

D_FRONT, LENGTH, T_FRONT, DT_FRONT = 0.3, 60.0, 40.0, 0.01


def _speed(points_per_width: float, scheme: str) -> float:
    n = math.ceil(points_per_width * LENGTH / math.sqrt(2))
    return R.measure_front_speed(D_FRONT, n=n, length=LENGTH, t_end=T_FRONT, scheme=scheme,
                                 dt=DT_FRONT).V


def test_front_refused_below_two_points_per_width():
    n = math.floor(1.9 * LENGTH / math.sqrt(2))
    with pytest.raises(ValueError, match=r"grid too coarse for the front: 1\.\d+ points per "
                                         r"front width .* need >= 2"):
        R.measure_front_speed(D_FRONT, n=n, length=LENGTH, t_end=T_FRONT)


@pytest.mark.parametrize("scheme, order", [("central", 2), ("compact", 4)])
def test_front_just_above_the_limit_has_the_predicted_error(scheme, order):
    """At 2.1 points per width the speed error is what the convergence table predicts.

    All runs use the same dt, so the temporal (and fit) error is common; the spatial error
    e(p) = V(p) - V_ref is measured against a reference at 32 points per width (Richardson-
    corrected). The table at 4, 8, 16 points shows the design order; extrapolated as
    e(4) (4/2.1)^order it predicts e(2.1) to within 25 % (the next term of the expansion is
    O((dx/width)^2) ~ 0.2 relative there). Observed: central -1.4e-3 (0.5 % of V), compact
    -1.8e-5."""
    v = {p: _speed(p, scheme) for p in (2.1, 4, 8, 16, 32)}
    v_ref = v[32] + (v[32] - v[16]) / (2**order - 1)
    e = {p: v[p] - v_ref for p in v if p != 32}
    orders = [math.log2(e[p] / e[2 * p]) for p in (4, 8)]
    assert all(abs(o - order) < 0.2 for o in orders), orders
    predicted = e[4] * (4 / 2.1) ** order
    assert abs(e[2.1] / predicted - 1) < 0.25
    assert abs(v[32] - front_speed(D_FRONT)) < 1e-4  # the common temporal/fit error
