"""numerics.rho.steppers: observed temporal orders, stability limits and refusals, the driver.

Order tests integrate Eq. (4) with delta = 0.3, rho_t = rho_xx + rho(1 - rho)(rho - delta),
on [-20, 20] (80 intervals, Neumann ends) from a smooth front to T = 2, and compare with a
reference run of RK4 at dt = T/4096 on the same spatial operator (so only the temporal error
is measured). The reference's own error, estimated by Richardson from dt = T/2048
(|u_2048 - u_4096| / 15), must be < 1e-3 of the smallest error it judges.
"""

import math

import numpy as np
import pytest
import scipy.sparse as sps

from numerics.rho import steppers as S
from numerics.rho.grids import Grid1D, neumann
from numerics.rho.stencils import Operator1D, central_laplacian

DELTA, T = 0.3, 2.0


def observed_order(dts, errors) -> float:
    """Least-squares slope of log(error) against log(dt)."""
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


@pytest.fixture(scope="module")
def grid():
    return Grid1D(-20.0, 20.0, 80, neumann(), neumann())


@pytest.fixture(scope="module")
def problem(grid):
    return S.rho_equation(central_laplacian(grid), DELTA)


@pytest.fixture(scope="module")
def u0(grid):
    return 1.0 / (1.0 + np.exp(grid.x / math.sqrt(2.0)))


@pytest.fixture(scope="module")
def reference(problem, u0):
    fine = S.integrate(problem, u0, (0.0, T), S.RK4(), dt=T / 4096).u[-1]
    half = S.integrate(problem, u0, (0.0, T), S.RK4(), dt=T / 2048).u[-1]
    return fine, float(np.max(np.abs(half - fine))) / 15.0


def errors_at(problem, u0, reference, stepper, ns):
    ref, ref_err = reference
    err = np.array([np.max(np.abs(S.integrate(problem, u0, (0.0, T), stepper, dt=T / n).u[-1]
                                  - ref)) for n in ns])
    assert ref_err < 1e-3 * err.min()  # the reference is exact at this scale
    return T / np.asarray(ns, dtype=float), err


# --------------------------------------------------------------------------- orders


def test_rk4_observed_order_is_4(problem, u0, reference):
    dts, err = errors_at(problem, u0, reference, S.RK4(), [16, 32, 64, 128])
    assert S.RK4.order == 4
    assert observed_order(dts, err) == pytest.approx(4.0, abs=0.2)


@pytest.mark.parametrize("start", ["richardson", "euler"])
def test_sbdf2_observed_order_is_2_with_either_start(problem, u0, reference, start):
    dts, err = errors_at(problem, u0, reference, S.SBDF2(start), [10, 20, 40, 80])
    assert observed_order(dts, err) == pytest.approx(2.0, abs=0.2)


def test_richardson_start_beats_euler_start(problem, u0, reference):
    # both are order 2 globally; the Euler start's O(dt^2) local error dominates its constant
    _, rich = errors_at(problem, u0, reference, S.SBDF2("richardson"), [20])
    _, eul = errors_at(problem, u0, reference, S.SBDF2("euler"), [20])
    assert rich[0] < 0.5 * eul[0]


def test_crank_nicolson_observed_order_is_2(problem, u0, reference):
    dts, err = errors_at(problem, u0, reference, S.CrankNicolson(), [10, 20, 40, 80])
    assert observed_order(dts, err) == pytest.approx(2.0, abs=0.2)


def test_sbdf2_variable_step_formula_keeps_order_2_on_graded_steps(problem, u0, reference):
    """Steps t_k = T phi(k/n), phi(s) = s + sin(pi s)/(4 pi): every step differs from the last
    (omega from 0.98 down). The omega-dependent coefficients keep order 2; the constant-step
    coefficients on these steps give order 1 (checked when the test was written)."""
    ref, _ = reference
    errs = []
    for n in (10, 20, 40, 80):
        s = np.linspace(0.0, 1.0, n + 1)
        t = T * (s + np.sin(np.pi * s) / (4.0 * np.pi))
        st, u = S.SBDF2(), u0
        for k in range(n):
            u = st.step(problem, u, t[k], t[k + 1] - t[k])
        assert st.stats["starts"] == 1
        errs.append(np.max(np.abs(u - ref)))
    assert observed_order(T / np.array([10, 20, 40, 80.0]), errs) == pytest.approx(2.0, abs=0.2)


def test_sbdf2_keeps_order_2_through_save_times_and_restarts(problem, u0, reference):
    """0.37 and 1.37 are no multiples of dt (equal steps per interval, omega != 1 at each
    change); the 1e-3 interval after 1.0 makes omega = dt / 1e-3 > 2, forcing a restart.
    The step pattern is not nested across resolutions, so the error constant drifts
    (pairwise orders 1.81, 1.89, 1.93 toward 2 when written)."""
    ref, _ = reference
    save_at = (0.37, 1.0, 1.001, 1.37, T)
    ns = (20, 40, 80, 160)
    errs = []
    for n in ns:
        r = S.integrate(problem, u0, (0.0, T), S.SBDF2(), dt=T / n, save_at=save_at)
        errs.append(np.max(np.abs(r.u[-1] - ref)))
        assert r.stats["starts"] == 2  # the first step and the forced restart
    assert observed_order(T / np.array(ns, dtype=float), errs) == pytest.approx(2.0, abs=0.2)


def test_bdf_error_is_below_its_tolerance_scale(problem, u0, reference):
    """Each accepted BDF step has weighted-RMS local error <= 1, i.e. |e_i| <= sqrt(n) (rtol
    |u_i| + atol) in the max norm; Eq. (4) is dissipative here (max f' = 0.26, T = 2), so the
    global error stays on that scale. Observed: 0.07 to 0.9 of rtol."""
    ref, _ = reference
    errs = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        st = S.BDF(rtol=rtol, atol=1e-2 * rtol)
        r = S.integrate(problem, u0, (0.0, T), st)
        scale = math.sqrt(u0.size) * (rtol * np.max(np.abs(ref)) + 1e-2 * rtol)
        errs.append(np.max(np.abs(r.u[-1] - ref)))
        assert errs[-1] < scale
        assert r.stats["jac"] >= 1 and r.stats["internal_steps"] > 1
    assert all(b < 0.1 * a for a, b in zip(errs, errs[1:], strict=False))


def test_bdf_dense_path_for_a_non_identity_A_matches_the_sparse_path(grid, u0):
    """An operator written with A = 2 I, B = 2 B_central is the same D2 but takes the dense
    A^{-1} B Jacobian; both runs are within their tolerance of each other."""
    central = central_laplacian(grid)
    scaled = Operator1D(grid, sps.csc_matrix(2.0 * sps.identity(grid.size)),
                        sps.csc_matrix(2.0 * central.B), 2.0 * central.g, 2, "scaled")
    a, b = S.rho_equation(central, DELTA), S.rho_equation(scaled, DELTA)
    assert sps.issparse(a.diffusion_matrix) and isinstance(b.diffusion_matrix, np.ndarray)
    ua = S.integrate(a, u0, (0.0, 1.0), S.BDF(1e-9, 1e-11)).u[-1]
    ub = S.integrate(b, u0, (0.0, 1.0), S.BDF(1e-9, 1e-11)).u[-1]
    assert np.max(np.abs(ua - ub)) < math.sqrt(u0.size) * 2e-9


# --------------------------------------------------------------------------- stability


def test_rk4_real_axis_constant_is_the_root_of_its_stability_polynomial():
    # |R(z)| = 1 with R = 1 + z + z^2/2 + z^3/6 + z^4/24 at z = 0 and at the real root of
    # R(z) - 1 = z (1 + z/2 + z^2/6 + z^3/24)
    roots = np.roots([1 / 24, 1 / 6, 1 / 2, 1])
    z = float(roots[np.abs(roots.imag) < 1e-12].real[0])
    assert -z - 1e-3 < S.RK4_REAL_AXIS <= -z


def test_rk4_refuses_an_unstable_step_naming_dt_limit_and_contributions(problem, u0):
    st = S.RK4()
    lim = st.stability(problem, u0)
    assert lim.diffusion == pytest.approx(16.0, rel=1e-9)  # 4/dx^2 for dx = 1/2
    assert lim.dt_max == pytest.approx(2.785 / (lim.diffusion + problem.max_abs_df(u0)))
    with pytest.raises(ValueError, match=r"dt = 0\.2 exceeds .*dt_max = 0\.1667.*diffusion "
                                         r"contributes 16.*reaction 0\.6"):
        S.integrate(problem, u0, (0.0, 1.0), st, dt=0.2)
    with pytest.raises(ValueError, match="exceeds"):
        st.step(problem, u0, 0.0, 1.01 * lim.dt_max)
    st.step(problem, u0, 0.0, lim.dt_max)  # at the limit: accepted


def test_rk4_default_step_is_09_of_the_limit(problem, u0):
    r = S.integrate(problem, u0, (0.0, 1.0), S.RK4())
    limit = S.RK4().stable_dt(problem, u0)
    assert r.dt_max <= 0.9 * limit * (1 + 1e-12)
    assert r.dt_max > 0.85 * limit  # not more cautious than stated


def _pure_diffusion(grid, k: float = 0.0) -> S.SemilinearProblem:
    """u_t = u_xx - k u: linear reaction of known, uniform derivative -k."""
    return S.SemilinearProblem(central_laplacian(grid), lambda u: -k * u,
                               lambda u: np.full_like(u, -k), f"diffusion, k = {k}")


@pytest.mark.parametrize("factor, grows", [(0.97, False), (1.03, True)])
def test_rk4_limit_is_sharp_for_pure_diffusion(grid, factor, grows):
    """Steps 3 % above the stated limit (check=False) make the top mode grow; 3 % below it
    decays. |R(-2.785 * 1.03)| = 1.10 per step, so 300 steps amplify noise by ~1e12."""
    p = _pure_diffusion(grid)
    u = np.random.default_rng(1).standard_normal(grid.size)
    dt = factor * 2.7853 / p.diffusion_radius
    st = S.RK4()
    for k in range(300):
        u = st.step(p, u, k * dt, dt, check=False)
    assert (np.max(np.abs(u)) > 1e6) == grows


@pytest.mark.parametrize("bdt, grows", [(1.30, False), (1.36, True)])
def test_sbdf2_reaction_bound_4_3_is_sharp_on_the_undamped_mode(grid, bdt, grows):
    """u_t = u_xx - k u from a uniform state (no diffusion acts on it under Neumann ends):
    SBDF2 is stable for dt k <= 4/3 and its parasitic root passes -1 beyond."""
    k = 1.0
    p = _pure_diffusion(grid, k)
    st = S.SBDF2()
    u = np.ones(grid.size)
    for n in range(400):
        u = st.step(p, u, n * bdt, bdt, check=False)
    assert (np.max(np.abs(u)) > 1.0) == grows
    if grows:
        with pytest.raises(ValueError, match=r"max\|f'\| <= 4/3.*diffusion contributes 0"):
            st.step(p, np.ones(grid.size), 0.0, bdt)
    else:
        st.reset()
        st.step(p, np.ones(grid.size), 0.0, bdt)


@pytest.mark.parametrize("a", [0.0, -0.5, -5.0, -50.0])
def test_sbdf2_stability_boundary_formula(a):
    """Roots of (3/2 - a) z^2 - 2 (1 + b) z + 1/2 + b (a = dt x implicit, b = dt x explicit
    eigenvalue): the largest has modulus 1 at b = -4/3 + a/3 and < 1 just inside."""
    def rmax(b):
        return np.max(np.abs(np.roots([1.5 - a, -2.0 * (1.0 + b), 0.5 + b])))
    b = -4.0 / 3.0 + a / 3.0
    assert rmax(b) == pytest.approx(1.0, abs=1e-9)
    assert rmax(0.99 * b) < 1.0 < rmax(1.01 * b)
    assert b <= -S.SBDF2_REACTION  # the bound at a = 0 is the worst case


def test_crank_nicolson_refuses_unsolvable_steps_and_reports_newton_failure(grid):
    p = _pure_diffusion(grid, k=-1.0)  # growth u_t = u_xx + u: Newton's matrix singular at 2
    u = np.ones(grid.size)
    with pytest.raises(ValueError, match=r"max\(f', 0\) < 2"):
        S.CrankNicolson().step(p, u, 0.0, 2.5)
    q = S.rho_equation(central_laplacian(grid), DELTA)
    with pytest.raises(RuntimeError, match="Newton did not converge"):
        S.CrankNicolson(max_iter=1).step(q, 1.0 / (1.0 + np.exp(grid.x)), 0.0, 0.5)


# --------------------------------------------------------------------------- the driver


def test_save_at_times_are_hit_exactly(problem, u0, reference):
    """Snapshots at times that are no multiples of dt: the stored times equal the requested
    ones bit for bit and the states match a fine run to those times within RK4's error at
    dt = 0.07 (6e-9 (0.07/0.125)^4 < 1e-9 from the order test; one step late would be off by
    dt |rho_t| ~ 1e-2)."""
    save_at = [0.0, 0.3, 1.0 / 3.0, 1.7, T]
    r = S.integrate(problem, u0, (0.0, T), S.RK4(), dt=0.07, save_at=save_at)
    assert r.t.tolist() == save_at and r.u.shape == (5, u0.size)
    assert r.dt_max <= 0.07 and np.array_equal(r.u[0], u0)
    fine = S.integrate(problem, u0, (0.0, 1.7), S.RK4(), dt=0.01, save_at=[1.0 / 3.0, 1.7])
    assert np.max(np.abs(r.at(1.0 / 3.0) - fine.u[0])) < 1e-8
    assert np.max(np.abs(r.at(1.7) - fine.u[1])) < 1e-8
    assert np.array_equal(r.u[-1], r.at(T))
    with pytest.raises(KeyError):
        r.at(0.5)


def test_wrong_derivative_blow_up_raises_runtime_error_not_nan(grid):
    """R' = 0 while R = -1e4 u: the stated limit lets RK4 take steps 1e4 too large for the
    reaction; the run must stop with an error naming time, index and the limit."""
    p = S.SemilinearProblem(central_laplacian(grid), lambda u: -1e4 * u, np.zeros_like,
                            "mislabelled stiff decay")
    u = np.random.default_rng(2).uniform(0.5, 1.0, grid.size)
    with np.errstate(over="ignore", invalid="ignore"):
        with pytest.raises(RuntimeError, match=r"non-finite value at t = .*index \d+ "
                                               r"\(x = .*R\(u\) of that state is finite; "
                                               r"dt was within the stability limit"):
            S.integrate(p, u, (0.0, 10.0), S.RK4())


def test_nan_from_the_reaction_names_its_location(grid):
    def reaction(u):
        out = np.zeros_like(u)
        out[7] = np.nan
        return out
    p = S.SemilinearProblem(central_laplacian(grid), reaction, np.zeros_like, "bad reaction")
    for st in (S.RK4(), S.SBDF2()):
        with pytest.raises(RuntimeError, match=r"R\(u\) of that state is non-finite at "
                                               r"index 7 \(x = -16\.5\)"):
            S.integrate(p, np.ones(grid.size), (0.0, 1.0), st, dt=0.01)


def test_bad_inputs_are_refused(problem, u0):
    bad = u0.copy()
    bad[3] = np.inf
    with pytest.raises(ValueError, match="u0 is not finite at index 3"):
        S.integrate(problem, bad, (0.0, 1.0), S.RK4())
    for span in [(1.0, 0.0), (0.0, np.inf)]:
        with pytest.raises(ValueError, match="t_span"):
            S.integrate(problem, u0, span, S.RK4())
    for save_at in [(0.5, 0.2), (1.5,), (-0.1, 0.5)]:
        with pytest.raises(ValueError, match="save_at"):
            S.integrate(problem, u0, (0.0, 1.0), S.RK4(), save_at=save_at)
    with pytest.raises(ValueError, match="positive"):
        S.integrate(problem, u0, (0.0, 1.0), S.RK4(), dt=-0.1)
    with pytest.raises(ValueError, match="delta"):
        S.rho_equation(problem.op, math.nan)


def test_subnormals_are_flushed_to_zero(grid):
    """u = 1e-300 decaying as exp(-t) under no-flux ends reaches the subnormal range
    (< 2.2e-308) by t = 18.4; the driver sets it to 0 instead of carrying subnormals."""
    p = _pure_diffusion(grid, k=1.0)
    r = S.integrate(p, np.full(grid.size, 1e-300), (0.0, 30.0), S.SBDF2(), dt=0.25,
                    save_at=[10.0, 30.0])
    assert np.all(r.u[0] > np.finfo(float).tiny)  # 4.5e-305: still normal
    assert np.all(r.u[1] == 0.0) and r.stats["n_flushed"] >= grid.size


def test_steppers_act_along_the_last_axis_of_a_batch(problem, u0):
    """Two initial states stepped together equal the two stepped apart (RK4 and SBDF2 use
    only apply/shifted_solve, which act along the last axis)."""
    batch = np.stack([u0, u0[::-1]])
    for st in (S.RK4(), S.SBDF2()):
        both = S.integrate(problem, batch, (0.0, 0.5), st, dt=0.05).u[-1]
        one = S.integrate(problem, u0[::-1], (0.0, 0.5), st, dt=0.05).u[-1]
        assert np.array_equal(both[1], one)


def test_progress_reports_to_stderr(problem, u0, capsys):
    S.integrate(problem, u0, (0.0, 1.0), S.RK4(), progress=True)
    err = capsys.readouterr().err
    assert "integrate [RK4]: t = 1 (100%)" in err and err.count("\n") >= 5


def test_benchmark_sbdf2_front_run(benchmark, problem, u0):
    r = benchmark(S.integrate, problem, u0, (0.0, T), S.SBDF2(), dt=T / 80)
    assert r.n_steps == 80
