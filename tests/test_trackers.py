"""numerics.rho.trackers: level-crossing accuracy on the exact front of Eq. (4), the speed fit,
Norm and Mass, and the trackers inside numerics.rho.steppers.integrate.

The exact travelling front rho = 1/(1 + exp((x - x0 - V t)/sqrt 2)), V = (1 - 2 delta)/sqrt 2
(the paper's text after Eq. 4) is typed in here as the reference; the simulator never uses it.
"""

import math

import numpy as np
import pytest
import sympy as sp

from numerics.rho import steppers as S
from numerics.rho import trackers as TR
from numerics.rho.grids import Grid1D, dirichlet, neumann
from numerics.rho.stencils import central_laplacian

DELTA = 0.3
V = (1.0 - 2.0 * DELTA) / math.sqrt(2.0)
_x = sp.Symbol("x", real=True)
_front = 1 / (1 + sp.exp(_x / sp.sqrt(2)))
FRONT = [sp.lambdify(_x, sp.diff(_front, _x, k), "numpy") for k in range(5)]  # rho^(k)(x)


def exact(x, t, x0=0.0):
    return FRONT[0](x - x0 - V * t)


def observed_order(hs, errors) -> float:
    return float(np.polyfit(np.log(hs), np.log(errors), 1)[0])


def crossing_errors(level, interpolation, dx, n_offsets=40):
    """Largest position error over front offsets spread across one cell, and the bound of
    the module docstring (global max|u^(k)|, min|u'| near the crossing)."""
    x = np.arange(-15.0, 15.0 + dx / 2, dx)
    xs = np.linspace(-25.0, 25.0, 200001)
    k, const = (2, 1 / 8) if interpolation == "linear" else (4, 3 / 128)
    top = np.max(np.abs(FRONT[k](xs)))
    x_star0 = math.sqrt(2.0) * math.log(1.0 / level - 1.0)  # rho(x*) = level at x0 = 0
    slope = np.min(np.abs(FRONT[1](x_star0 + np.linspace(-dx, dx, 101))))
    tr = TR.LevelCrossing(level, x, interpolation=interpolation)
    errs = [abs(tr.measure(0.0, exact(x, 0.0, x0)) - (x0 + x_star0))
            for x0 in np.linspace(0.0, dx, n_offsets, endpoint=False) + 0.123]
    return max(errs), const * dx**k * top / slope


# --------------------------------------------------------------------------- LevelCrossing


@pytest.mark.parametrize("interpolation, order", [("cubic", 4), ("linear", 2)])
def test_level_crossing_error_bound_and_order(interpolation, order):
    dxs = np.array([0.4, 0.2, 0.1, 0.05])
    for level in (0.3, 0.5, 0.9):
        res = [crossing_errors(level, interpolation, dx) for dx in dxs]
        assert all(err <= bound for err, bound in res)
        if level != 0.5:  # 0.5 is the inflection point, where linear interpolation is O(dx^3)
            errs = [err for err, _ in res]
            assert observed_order(dxs, errs) == pytest.approx(order, abs=0.2)


def test_tracked_exact_front_gives_V_within_the_position_bound():
    """Positions off by at most eps move the least-squares slope by at most
    eps sum|t - mean t| / sum (t - mean t)^2."""
    dx = 0.1
    x = np.arange(-20.0, 20.0 + dx / 2, dx)
    t = np.linspace(0.0, 20.0, 201)
    tr = TR.LevelCrossing(0.5, x)
    for ti in t:
        tr.record(ti, exact(x, ti, x0=-5.0))
    track = tr.result()
    assert track.name == "front" and np.array_equal(track.t, t)
    eps = max(crossing_errors(0.5, "cubic", dx)[1], 1e-14)
    np.testing.assert_allclose(track.values, -5.0 + V * t, atol=eps)
    fit = TR.front_speed_fit(track.t, track.values)
    tc = t - t.mean()
    assert abs(fit.speed - V) <= eps * np.sum(np.abs(tc)) / np.sum(tc**2)


def test_level_crossing_handles_rising_fronts_grids_and_refuses_missing_ones():
    g = Grid1D(-10.0, 10.0, 80, dirichlet(0.0), neumann())
    rising = 1.0 - exact(g.x, 0.0, x0=1.3)  # 0 on the left, 1 on the right
    assert TR.LevelCrossing(0.5, g).measure(0.0, rising) == pytest.approx(1.3, abs=1e-5)
    with pytest.raises(RuntimeError, match="does not cross 0.5 at t = 2"):
        TR.LevelCrossing(0.5, g).measure(2.0, np.zeros(g.size))
    with pytest.raises(TypeError, match="grid_x"):
        TR.LevelCrossing(0.5)
    with pytest.raises(ValueError, match="shape"):
        TR.LevelCrossing(0.5, g).measure(0.0, np.zeros(5))
    with pytest.raises(ValueError, match="interpolation"):
        TR.LevelCrossing(0.5, g, interpolation="spline")
    with pytest.raises(ValueError, match="every"):
        TR.LevelCrossing(0.5, g, every=0)


# --------------------------------------------------------------------------- the speed fit


def test_front_speed_fit_on_exact_and_noisy_lines():
    t = np.linspace(0.0, 40.0, 201)
    exact_fit = TR.front_speed_fit(t, 2.0 + V * t)
    assert exact_fit.speed == pytest.approx(V, abs=1e-13) and exact_fit.stderr < 1e-13
    assert exact_fit.intercept == pytest.approx(2.0, abs=1e-12) and exact_fit.n == 201
    sigma = 1e-3
    noisy = 2.0 + V * t + sigma * np.random.default_rng(3).standard_normal(t.size)
    fit = TR.front_speed_fit(t, noisy)
    true_stderr = sigma / math.sqrt(np.sum((t - t.mean()) ** 2))
    # s^2 from 199 degrees of freedom: relative spread 1/sqrt(2 * 199) = 5 %; 20 % is 4 sd
    assert fit.stderr == pytest.approx(true_stderr, rel=0.2)
    assert abs(fit.speed - V) < 4 * fit.stderr
    assert fit.rms == pytest.approx(sigma, rel=0.2)


def test_front_speed_fit_drops_the_transient_before_t_min():
    t = np.linspace(0.0, 40.0, 401)
    x = V * t + 0.5 * np.exp(-t)  # relaxation of the front shape
    late = TR.front_speed_fit(t, x, t_min=15.0)
    assert abs(late.speed - V) < 1e-7 < abs(TR.front_speed_fit(t, x).speed - V)
    assert late.n == np.count_nonzero(t >= 15.0)
    with pytest.raises(ValueError, match="at least 3"):
        TR.front_speed_fit(t, x, t_min=39.95)
    with pytest.raises(ValueError, match="equal length"):
        TR.front_speed_fit(t, x[:-1])


def test_simulated_front_speed_converges_to_V_at_order_2():
    """Eq. (4) on [-30, 30] with central differences and RK4 at 0.9 of its limit: the
    measured speed approaches V like dx^2 (the stencil's order; RK4's temporal error is
    dt^4 ~ dx^8 smaller), and the fit's statistical error is far below the bias."""
    dxs, errs = [], []
    for n in (60, 120, 240):
        g = Grid1D(-30.0, 30.0, n, neumann(), neumann())
        p = S.rho_equation(central_laplacian(g), DELTA)
        tr = TR.LevelCrossing(0.5, g.x, every=5)
        r = S.integrate(p, exact(g.x, 0.0, x0=-10.0), (0.0, 40.0), S.RK4(), trackers=[tr])
        fit = TR.front_speed_fit(r.tracks["front"].t, r.tracks["front"].values, t_min=10.0)
        assert fit.stderr < 0.01 * abs(fit.speed - V)
        dxs.append(g.dx)
        errs.append(abs(fit.speed - V))
    assert errs[0] < 5e-3
    assert observed_order(dxs, errs) == pytest.approx(2.0, abs=0.2)


# --------------------------------------------------------------------------- Norm, Mass


def test_norm_against_the_exact_front_and_recording_every_k_steps():
    g = Grid1D(-30.0, 30.0, 240, neumann(), neumann())
    p = S.rho_equation(central_laplacian(g), DELTA)
    norm = TR.Norm(lambda t: exact(g.x, t), every=7)
    fixed = TR.Norm(np.zeros(g.size), name="sup")
    r = S.integrate(p, exact(g.x, 0.0), (0.0, 5.0), S.SBDF2(), dt=0.05, trackers=[norm, fixed])
    track = r.tracks["norm"]
    assert r.n_steps == 100 and track.t.tolist() == [0.0] + [0.05 * k for k in
                                                             range(7, 100, 7)] + [5.0]
    assert track.values[0] == 0.0 and 0.0 < track.values[-1] < 1e-3  # dx^2 front error
    assert r.tracks["sup"].values.max() == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="distinct"):
        S.integrate(p, exact(g.x, 0.0), (0.0, 1.0), S.SBDF2(), trackers=[norm, TR.Norm(0.0)])


@pytest.mark.parametrize("stepper", [S.RK4(), S.SBDF2(), S.CrankNicolson()])
def test_mass_is_conserved_by_no_flux_diffusion(stepper):
    """The mirrored-ghost Neumann Laplacian has trapezoidal weights w with w^T D2 = 0, so
    every stepper here (linear in D2 for R = 0) keeps the trapezoidal mass to round-off."""
    g = Grid1D(0.0, 10.0, 50, neumann(), neumann())
    p = S.SemilinearProblem(central_laplacian(g), np.zeros_like, np.zeros_like, "diffusion")
    u0 = np.random.default_rng(4).uniform(0.0, 1.0, g.size)
    mass = TR.Mass(g)
    r = S.integrate(p, u0, (0.0, 2.0), stepper, dt=0.02, trackers=[mass])
    m = r.tracks["mass"].values
    assert np.max(np.abs(m - m[0])) < 1e-12 * m[0] * r.n_steps
    assert np.std(r.u[-1]) < 0.5 * np.std(u0)  # it did diffuse


def test_mass_with_weights_and_dirichlet_values():
    g = Grid1D(0.0, 1.0, 10, dirichlet(1.0), dirichlet(3.0))
    u = 1.0 + 2.0 * g.x  # linear: the trapezoidal rule is exact, integral 2
    assert TR.Mass(g).measure(0.0, u) == pytest.approx(2.0, rel=1e-14)
    assert TR.Mass(weights=np.full(3, 0.5)).measure(0.0, np.ones(3)) == 1.5
    with pytest.raises(ValueError, match="exactly one"):
        TR.Mass()
