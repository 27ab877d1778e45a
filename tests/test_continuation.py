"""numerics.rho.continuation: Newton, pseudo-arclength continuation, folds (h_s) and stability of
the stationary chute states of Eq. (4), checked against theory/ (Eq. 7 and the quadrature of
Eq. 8) and numerics.rho.shooting. Runs on every Laplacian numerics.rho.stencils offers (compact ones
are skipped where absent)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import theory
from numerics.rho import continuation as cont
from numerics.rho import shooting, stencils
from numerics.rho.newton import ConvergenceError
from theory import stationary as ts

# design order -> resolutions in the asymptotic range. Central: error 2.00-order from n = 20.
# Compact: its one-sided closures add a dzeta^5 term, relative size ~ -14/n at delta = 0.8
# (observed), which lowers the pairwise order by ~ 14/(2 n ln 2) per doubling: < 0.1 from
# n = 100. Above n ~ 400 the fold's error (< 1e-12) meets round-off, so n grows by sqrt(2).
SCHEMES = [pytest.param(stencils.central_laplacian, (20, 40, 80, 160), id="central")]
if hasattr(stencils, "compact_laplacian"):
    SCHEMES.append(pytest.param(stencils.compact_laplacian, (100, 141, 200, 283), id="compact"))
else:  # keep the id in the report: the compact scheme is skipped, not silently dropped
    SCHEMES.append(pytest.param(None, (), id="compact",
                                marks=pytest.mark.skip(reason="no compact_laplacian yet")))


def orders(ns, errors) -> np.ndarray:
    """Pairwise observed orders log(e_i / e_{i+1}) / log(n_{i+1} / n_i)."""
    ns, e = np.asarray(ns, float), np.abs(np.asarray(errors, float))
    return np.log(e[:-1] / e[1:]) / np.log(ns[1:] / ns[:-1])


def newton_order(seq, floor: float) -> float:
    """Convergence order of a Newton sequence (steps or residuals) from its last three entries
    above the round-off floor: log(e3/e2) / log(e2/e1), 2 for quadratic convergence."""
    e = [x for x in seq if x > floor]
    assert len(e) >= 3, f"too few iterates above {floor}: {seq}"
    e1, e2, e3 = e[-3:]
    return math.log(e3 / e2) / math.log(e2 / e1)


def discrete_hc(delta: float, n: int) -> float:
    """Exact h_c of the central scheme: cos((k + 1/2) pi zeta) is an exact eigenvector of its
    D2 (Dirichlet at -1, mirrored ghost at 0), eigenvalue -(2n sin(pi / 4n))^2."""
    return 2 * n * math.sin(math.pi / (4 * n)) / math.sqrt(delta - 1)


# ------------------------------------------------------------------------------- Newton


def test_newton_converges_quadratically_to_the_flowing_profile():
    d, h = 1.2, 4.0
    rho0 = brentq(lambda r: ts.h_of_rho0(r, d) - h, 1e-9, theory.existence_limit(d).rho0,
                  xtol=1e-15)
    prof = ts.profile(rho0, d)
    errs = []
    for n in (20, 40, 80, 160):
        st = cont.solve_stationary(d, h, n)
        assert newton_order(st.residuals, 1e-9) > 1.8
        assert st.stable and st.n_unstable == 0 and st.rho[0] == 1.0
        errs.append(np.max(np.abs(st.rho - prof.rho_at(h * st.zeta))))
    assert np.all(np.abs(orders((20, 40, 80, 160), errs) - 2) < 0.2)


def test_newton_failure_is_a_clear_error():
    with pytest.raises(ConvergenceError, match="no convergence in 2 iterations") as err:
        cont.solve_stationary(1.2, 4.0, 40, max_iter=2)
    assert len(err.value.residuals) == 3 and "residual history" in str(err.value)
    for bad in (math.nan, -1.0, math.inf):
        with pytest.raises(ValueError, match="h must be finite"):
            cont.solve_stationary(1.2, bad, 40)
    with pytest.raises(ValueError, match="finite values"):
        cont.solve_stationary(1.2, 4.0, 40, guess=np.full(41, np.nan))
    with pytest.raises(ValueError, match="no flowing state exists for delta <= 1/2"):
        cont.trace_flowing_branch(0.5, 40)
    with pytest.raises(ConvergenceError, match="converged to the static state"):
        cont.trace_flowing_branch(1.2, 40, h_start=2.0)  # h < h_s: only rho = 1 is stationary


@pytest.mark.parametrize("h", [0.05, 100.0])
def test_extreme_depths(h):
    """h = 0.05: only rho = 1, its growth rate the exact discrete -(pi/2h)^2 + delta - 1.
    h = 100: a deep flowing layer, rho ~ 0 in the bulk, stable, finite."""
    d, n = 1.2, 400
    st = cont.solve_stationary(d, h, n)
    assert np.all(np.isfinite(st.rho)) and np.all((st.rho >= -1e-12) & (st.rho <= 1 + 1e-12))
    assert st.stable
    if h < 1:
        assert np.max(np.abs(st.rho - 1)) < 1e-12
        exact = d - 1 - (discrete_hc(d, n) * math.sqrt(d - 1) / h) ** 2
        assert st.growth_rates[0] == pytest.approx(exact, rel=1e-12)
    else:
        assert st.rho0 < 1e-20


# ------------------------------------------------------------------------------- stability


@pytest.mark.parametrize("op", [p.values[0] for p in SCHEMES if p.values[0] is not None])
def test_growth_rate_of_static_state_is_lambda_of_h(op):
    """The h^2 pitfall and the BCs: mu_0 of rho = 1 -> lambda(h) = delta - 1 - pi^2/4h^2
    (Eq. 7's mode) at the design order; central: exactly its discrete value."""
    d, h, ns = 1.2, 4.0, (20, 40, 80, 160)
    lam = d - 1 - math.pi**2 / (4 * h**2)
    errs = []
    for n in ns:
        bvp = cont.ChuteBVP.on_grid(d, n, op)
        mu = bvp.growth_rates(np.ones(bvp.size), h)
        errs.append(mu[0] - lam)
        if op is stencils.central_laplacian:
            exact = d - 1 - (discrete_hc(d, n) * math.sqrt(d - 1) / h) ** 2
            assert mu[0] == pytest.approx(exact, abs=1e-13)
    design = cont.ChuteBVP.on_grid(d, 20, op).op.order
    assert np.all(np.abs(orders(ns, errs) - design) < 0.2)


def test_growth_rates_of_both_states_against_shooting():
    """At delta = 1.2, h = 3 (bistable band): flowing state mu_0 < 0, threshold state exactly
    one mu > 0; both converge to the Sturm-Liouville shooting of numerics.rho.shooting at order 2
    (central; the reference is accurate to ~1e-10, far below the errors here)."""
    d, h, ns = 1.2, 3.0, (20, 40, 80, 160)
    r_s = theory.existence_limit(d).rho0
    r_thr = brentq(lambda r: ts.h_of_rho0(r, d) - h, r_s, 1 - 1e-9, xtol=1e-15)
    r_flow = brentq(lambda r: ts.h_of_rho0(r, d) - h, 1e-9, r_s, xtol=1e-15)
    mu_thr = shooting.principal_eigenvalue(r_thr, d, h)
    mu_flow = shooting.principal_eigenvalue(r_flow, d, h)
    prof = ts.profile(r_thr, d)
    e_thr, e_flow = [], []
    for n in ns:
        thr = cont.solve_stationary(d, h, n, guess=lambda z: prof.rho_at(h * z))
        flow = cont.solve_stationary(d, h, n)
        assert thr.n_unstable == 1 and thr.growth_rates[0] > 0 > thr.growth_rates[1]
        assert flow.n_unstable == 0
        e_thr.append(thr.growth_rates[0] - mu_thr)
        e_flow.append(flow.growth_rates[0] - mu_flow)
    assert np.all(np.abs(orders(ns, e_thr) - 2) < 0.2)
    assert np.all(np.abs(orders(ns, e_flow) - 2) < 0.2)


@pytest.mark.parametrize("op", [p.values[0] for p in SCHEMES if p.values[0] is not None])
@pytest.mark.parametrize("delta", [0.8, 1.2])
def test_flowing_branch_stable_threshold_branch_unstable(op, delta):
    br = cont.trace_flowing_branch(delta, 40, op)
    assert len(br.folds) == 1 and not br.notes
    fold = br.folds[0]
    assert abs(fold.growth_rate) < 1e-10  # the fold is where mu_0 crosses 0
    upper = br.dparam_ds < 0  # before the fold: h decreasing along the flowing branch
    assert np.all(np.diff(upper.astype(int)) <= 0)  # one turn: flowing, then threshold
    assert np.all(br.growth_rates[upper, 0] < 0) and np.all(br.n_unstable[upper] == 0)
    assert np.all(br.growth_rates[~upper, 0] > 0) and np.all(br.n_unstable[~upper] == 1)
    assert np.all(br.h >= fold.h - 1e-12)  # h_s is the smallest depth with a flowing state
    if delta < 1:
        assert br.end.startswith("h left") and math.isnan(br.h_meets_static)
    else:
        assert br.end.startswith("reached rho = 1")


# ------------------------------------------------------------------------------- folds


@pytest.mark.parametrize("op,ns", SCHEMES)
@pytest.mark.parametrize("delta", [0.8, 1.2, 1.5])
def test_hs_by_extended_system_at_design_order(op, ns, delta):
    """h_s(delta) from the fold of the discrete branch against the quadrature of Eq. (8)
    (relative accuracy ~1e-13, below the finest error here, ~1e-11)."""
    hs = theory.existence_limit(delta).h_s
    fold, errs = None, []
    for n in ns:
        fold = cont.locate_fold(delta, n, op, fold)
        assert fold.iterations <= 6
        errs.append(fold.h - hs)
    design = cont.ChuteBVP.on_grid(delta, ns[0], op).op.order
    assert np.all(np.abs(orders(ns, errs) - design) < 0.2), (errs, orders(ns, errs))


def test_romberg_extrapolation_of_central_folds():
    """Central folds expand in even powers of dzeta: Romberg over n, 2n, 4n removes dzeta^2
    and dzeta^4, so the extrapolated h_s converges at order 6; its estimate bounds its error."""
    d, ns = 0.8, (20, 40)
    hs = theory.existence_limit(d).h_s
    ex = [cont.extrapolated_fold(d, n, levels=3) for n in ns]
    errs = [e.h_s - hs for e in ex]
    assert abs(orders(ns, errs)[0] - 6) < 0.2
    assert all(abs(err) <= e.error_estimate for err, e in zip(errs, ex, strict=True))


def test_extended_system_converges_quadratically():
    """From the fold of a coarse grid, and from a plain state near the fold (null vector guessed
    as the slowest cosine mode): quadratic convergence of the Moore-Spence Newton."""
    coarse = cont.locate_fold(0.8, 20)
    fine = cont.locate_fold(0.8, 80, guess=coarse)
    near = cont.locate_fold(0.8, 80, guess=cont.solve_stationary(0.8, 4.3, 80))
    assert near.h == pytest.approx(fine.h, abs=1e-12)
    assert newton_order(near.steps, 1e-11) > 1.8
    # from 1e-3 away to a 1e-12 step in 3 iterations: squaring (linear at rate 0.1 needs 9)
    assert fine.iterations <= 3 and fine.steps[0] > 1e-4
    # phi is the null vector of G_u at the fold: J phi = 0, zero at the bed, l.phi = 1
    bvp = cont.ChuteBVP.on_grid(0.8, 80)
    sl = bvp.op.grid.unknown_slice
    J = bvp.jacobian(fine.rho[sl], fine.h)
    assert np.max(np.abs(J @ fine.phi[sl])) < 1e-9 * np.max(np.abs(J.diagonal()))
    assert fine.phi[0] == 0.0


def test_fold_in_delta_at_fixed_h_is_the_same_fold():
    """Continuation in delta at h = h_s(1.2) on the same grid folds at delta = 1.2: the fold
    curve read the other way. Both extended systems converge to round-off (steps < 1e-12)."""
    fold_h = cont.locate_fold(1.2, 40)
    start = cont.solve_stationary(1.2, fold_h.h + 0.3, 40)
    start = cont.solve_stationary(1.2, fold_h.h, 40, guess=start.rho)
    br = cont.continue_branch(start, param="delta", direction=-1, stop_after_folds=1)
    (fold_d,) = br.folds
    assert fold_d.param == "delta" and fold_d.h == fold_h.h
    assert fold_d.delta == pytest.approx(1.2, abs=1e-9)
    assert np.max(np.abs(fold_d.rho - fold_h.rho)) < 1e-7  # conditioning ~1/sqrt at a fold


@pytest.mark.parametrize("op", [p.values[0] for p in SCHEMES if p.values[0] is not None])
def test_hs_near_one_half(op):
    """delta - 1/2 = 1e-6: the flowing branch lingers near both saddles, h_s ~ 23. The fold at
    n and 2n; the error of the finer one is below twice its Richardson estimate."""
    d = 0.5 + 1e-6
    hs = theory.existence_limit(d).h_s
    coarse = cont.trace_flowing_branch(d, 200, op, stop_after_folds=1).folds[0]
    fine = cont.locate_fold(d, 400, op, coarse)
    p = cont.ChuteBVP.on_grid(d, 200, op).op.order
    estimate = abs(fine.h - coarse.h) / (2**p - 1)
    assert abs(fine.h - hs) < 2 * estimate
    assert 22 < fine.h < 24


# ------------------------------------------------------------------------------- rho0 given


def test_solve_at_rho0_is_regular_at_the_fold():
    fo = cont.locate_fold(1.2, 100, stencils.compact_laplacian, cont.locate_fold(1.2, 40))
    at = cont.solve_at_rho0(1.2, fo.rho0, 100, stencils.compact_laplacian, fo)
    assert abs(at.h - fo.h) < 1e-9 and at.scheme == fo.scheme and at.n == 100
    # both sides of the fold are reached, both deeper than h_s; the flowing side is stable
    lo = cont.solve_at_rho0(1.2, fo.rho0 - 0.05, 100, stencils.compact_laplacian, fo)
    hi = cont.solve_at_rho0(1.2, fo.rho0 + 0.05, 100, stencils.compact_laplacian, fo)
    assert lo.h > fo.h and hi.h > fo.h and abs(lo.rho0 - (fo.rho0 - 0.05)) < 1e-12
    assert lo.stable and not hi.stable
    # the same state as Newton at fixed h = lo.h
    fixed = cont.solve_stationary(1.2, lo.h, 100, stencils.compact_laplacian, lo.rho)
    assert np.max(np.abs(fixed.rho - lo.rho)) < 1e-10


def test_solve_at_rho0_next_to_the_neutral_curve():
    """From the small-amplitude mode at the exact discrete h_c (central): rho0 = 1 - a lies
    at h - h_c = O(a) on the threshold branch (delta = 1.5 < 2: unstable), and the branch
    traced by continuation passes through it."""
    d, n, a = 1.5, 40, 1e-3
    hc = discrete_hc(d, n)
    st = cont.solve_at_rho0(d, 1 - a, n, h=hc)
    assert st.rho0 == pytest.approx(1 - a, abs=1e-14) and 0 < abs(st.h - hc) < 10 * a
    assert not st.stable and st.n_unstable == 1
    br = cont.trace_flowing_branch(d, n, a_end=0.5 * a)
    k = int(np.argmin(np.abs(br.rho0 - (1 - a))))
    assert abs(br.h[k] - st.h) < 1e-3
    with pytest.raises(ValueError, match="exactly one"):
        cont.solve_at_rho0(d, 1 - a, n)
    with pytest.raises(ValueError, match="exactly one"):
        cont.solve_at_rho0(d, 1 - a, n, start=st, h=hc)
    for bad in (1.0, 0.0, math.nan):
        with pytest.raises(ValueError, match="rho0 must lie"):
            cont.solve_at_rho0(d, bad, n, h=hc)


# ------------------------------------------------------------------------------- rho = 1


@pytest.mark.parametrize("delta", [1.2, 1.5])
def test_threshold_branch_reaches_static_state_at_hc(delta):
    """The threshold branch ends on rho = 1 at the neutral curve: central scheme, against its
    exact discrete h_c. The extrapolation from rho0 = 1 - a (a = a_end, a_end/2, a_end/4) has
    error ~ h_3 a_end^3 / 8: doubling a_end multiplies it by 8 (observed order 3), so the
    change under doubling (7x the error) bounds it."""
    n = 40
    exact = discrete_hc(delta, n)
    e1 = cont.trace_flowing_branch(delta, n, a_end=1e-3).h_meets_static - exact
    e2 = cont.trace_flowing_branch(delta, n, a_end=2e-3).h_meets_static - exact
    assert abs(e1) < abs(e2 - e1)
    assert abs(math.log2(e2 / e1) - 3) < 0.2
    assert abs(exact - theory.neutral_curve(delta)) < 1e-3  # O(dzeta^2) of the scheme


@pytest.mark.parametrize("op", [p.values[0] for p in SCHEMES if p.values[0] is not None])
@pytest.mark.parametrize("delta", [2.0, 2.5, 3.0, 50.0])
def test_supercritical_branch_has_no_fold(op, delta):
    """delta >= 2: h decreases monotonically along the flowing branch down to rho = 1 at h_c,
    every state stable (exchange of stability at h_c), no fold; locate_fold says so.
    (delta = 2 is the degenerate threshold: reported without a fold down to a_end = 1e-3.)"""
    n = 200 if delta > 10 else 40  # delta = 50: bed layer of width 1/sqrt(50) in h = 6
    br = cont.trace_flowing_branch(delta, n, op)
    assert br.folds == () and br.notes == ()
    assert np.all(br.dparam_ds < 0) and np.all(br.stable)
    assert br.end.startswith("reached rho = 1")
    hc = theory.neutral_curve(delta)
    assert abs(br.h_meets_static - hc) < 1e-3 * hc  # O(dzeta^p) of the scheme
    if op is stencils.central_laplacian:
        assert br.h_meets_static == pytest.approx(discrete_hc(delta, n), abs=1e-8)
    with pytest.raises(cont.NoFoldError, match="supercritical"):
        cont.locate_fold(delta, n, op)
    near_hc = cont.solve_stationary(delta, 1.02 * hc, n, op)
    with pytest.raises(cont.NoFoldError, match="branch point"):
        cont.locate_fold(delta, n, op, near_hc)


# ------------------------------------------------------------------------------- benchmark


_BENCH = {
    "compact-n320": ("compact_laplacian", 320, None),
    "central-romberg3-n40": ("central_laplacian", 40, 3),
    "central-n65536": ("central_laplacian", 65536, None),
}


@pytest.fixture(scope="module")
def coarse_folds():
    return {}


@pytest.mark.parametrize("case", list(_BENCH))
def test_benchmark_hs_to_1e10(benchmark, case, coarse_folds):
    """h_s(1.2) to 1e-10 (issue #3): timed from a coarse fold (n = 16, not timed) as guess.
    compact n = 320: error ~1e-11 (order 4: 1.8e-10 at 160); central Romberg on 40, 80, 160
    (error O(dzeta^6)): ~1e-14; central alone needs n ~ 65536 (error ~0.4 / n^2)."""
    name, n, levels = _BENCH[case]
    op = getattr(stencils, name, None)
    if op is None:
        pytest.skip(f"{name} not available")
    d = 1.2
    if name not in coarse_folds:
        coarse_folds[name] = cont.locate_fold(d, 16, op)
    guess = coarse_folds[name]
    if levels is None:
        value = benchmark(lambda: cont.locate_fold(d, n, op, guess).h)
    else:
        value = benchmark(lambda: cont.extrapolated_fold(d, n, op, levels, guess).h_s)
    assert abs(value - theory.existence_limit(d).h_s) < 1e-10
