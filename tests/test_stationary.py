"""theory.stationary: Eq. (8), its two evaluation paths, profiles and branches."""

import math

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

import theory
from numerics.rho.shooting import shoot_depth
from theory import stationary
from theory.symbols import delta, rho, rho0


def test_derived_ingredients_are_exact_rewritings_of_G():
    d = stationary.derived()
    G = d["G"]
    G0 = G.subs(rho, rho0)
    assert sp.simplify(d["P"] * (rho**2 - rho0**2) - (G - G0)) == 0
    y = d["y"]
    assert sp.simplify(d["R"] * y**2 - (G.subs(rho, 1 - y) - G.subs(rho, 1))) == 0
    # rho_1 solves G(rho_1) = G(1) and vanishes at delta = 1/2
    r1 = d["rho_1"].subs(d["eps"], delta - sp.Rational(1, 2))
    val = (G.subs(rho, r1) - G.subs(rho, 1)).subs(delta, sp.Rational(4, 5))
    assert abs(float(val)) < 1e-15
    assert d["rho_1"].subs(d["eps"], 0) == 0


@pytest.mark.parametrize("d", [0.5 + 1e-8, 0.5 + 1e-4, 0.7, 0.99, 1.0, 1.5, 1.99, 3.0, 50.0])
def test_gauss_legendre_converges_exponentially(d):
    """Design: smooth integrands after the cosh/sinh substitutions -> spectral convergence.
    32 nodes already reach 1e-14 against 30-digit mpmath; the default (40) has margin."""
    lo, hi = stationary.admissible_rho0(d)
    r0 = lo + 0.37 * (hi - lo)
    with mp.workdps(30):
        ref = float(stationary._h_mpmath(mp.mpf(r0), mp.mpf(d)))
    errs = [abs(stationary._h_numpy(r0, d, n) / ref - 1) for n in (8, 16, 40)]
    assert errs[2] < 1e-14
    assert errs[0] > errs[2]  # it does converge (the check can fail)


@pytest.mark.parametrize("d,frac", [(0.6, 0.3), (0.9, 0.8), (1.2, 0.5), (2.5, 0.95)])
def test_quadrature_matches_shooting(d, frac):
    lo, hi = stationary.admissible_rho0(d)
    r0 = lo + frac * (hi - lo)
    # DOP853 at rtol 1e-13: depth error ~1e-12
    assert stationary.h_of_rho0(r0, d) == pytest.approx(shoot_depth(r0, d).h, rel=1e-11)


@pytest.mark.parametrize("d", [0.5 + 1e-6, 0.8, 1.2, 1.9])
def test_float_and_mpmath_paths_agree(d):
    f = theory.existence_limit(d)
    m = theory.existence_limit(d, digits=25)
    assert f.h_s == pytest.approx(float(m.h_s), rel=1e-12)
    assert f.rho0 == pytest.approx(float(m.rho0), rel=1e-9)
    assert not f.supercritical and f.h_s < f.h_c


def test_mpmath_path_gives_the_requested_digits():
    a = theory.existence_limit(1.2, digits=30)
    b = theory.existence_limit(1.2, digits=45)
    assert abs((a.h_s - b.h_s) / b.h_s) < mp.mpf(10) ** -29
    assert abs((a.rho0 - b.rho0) / b.rho0) < mp.mpf(10) ** -28


def test_minimum_is_a_minimum():
    e = theory.existence_limit(1.2)
    for s in (1 - 1e-4, 1 + 1e-4):
        assert stationary.h_of_rho0(e.rho0 * s, 1.2) > e.h_s
    assert abs(stationary.dh_drho0(e.rho0, 1.2)) < 1e-10


@pytest.mark.parametrize("d", [2.0, 2.5, 10.0, 50.0])
def test_supercritical_above_two_the_scan_finds_the_end_point(d):
    """For delta >= 2 the global scan over rho_0 finds no interior minimum: h(rho_0)
    decreases all the way into rho_0 -> 1, so h_s is the end value h(1^-) of Eq. (8), which
    must be Eq. (7)'s h_c = pi/(2 sqrt(delta - 1)) (typed here by hand, not taken from
    theory). A brute-force grid of the quadrature and direct shooting bound it from above."""
    e = theory.existence_limit(d)
    hc = math.pi / (2 * math.sqrt(d - 1))
    assert e.supercritical and e.rho0 == 1.0 and e.local_minima == 1
    assert e.h_end == pytest.approx(hc, rel=4e-16)
    assert e.h_s == pytest.approx(hc, rel=4e-16)
    r = np.concatenate([np.linspace(0.01, 0.99, 99), 1 - np.geomspace(1e-10, 1e-2, 30)])
    h = stationary.h_of_rho0(r, d)
    assert h.min() >= hc * (1 - 1e-15)
    assert abs(h[99] / hc - 1) < 1e-9  # rho_0 = 1 - 1e-10: h -> h_c as rho_0 -> 1
    # an independent evaluation of Eq. (8): no shot profile is shallower than h_c
    assert min(shoot_depth(x, d).h for x in (0.2, 0.6, 0.9, 0.99, 1 - 1e-4)) > hc * (1 - 1e-10)


def test_just_below_two_the_scan_finds_an_interior_minimum():
    e = theory.existence_limit(1.999)
    assert not e.supercritical and e.local_minima == 1
    # below h_c by ~ (16/(27 pi)) (2 - delta)^2 = 1.9e-7 (hand value of the expansion)
    assert 0 < e.h_c - e.h_s < 1e-6
    assert e.h_s < stationary.h_of_rho0(np.array([e.rho0 - 1e-4, e.rho0 + 1e-4]), 1.999).min()


@pytest.mark.parametrize("d", [1.0, 1.2, 1.9, 2.0, 3.0, 50.0])
@pytest.mark.parametrize("a", [1e-12, 1e-6, 0.01, 0.3, 0.49])
def test_theta_form_near_rho0_one_against_mpmath(d, a):
    """The theta form 1 - rho = a sin(theta) (a = 1 - rho_0 < 1/2): h and its complex-step
    slope against the mpmath quadrature of the cosh form (60 digits: its P cancels to ~ a
    near rho = 1, losing up to 2 log10(1/a) digits)."""
    with mp.workdps(60):
        r0 = 1 - mp.mpf(a)
        pieces_h = stationary._h_mp_t(r0, mp.mpf(d), "rho0")
        slope = stationary._dh_mp_t(r0, mp.mpf(d), "rho0")
        # the cosh form at 30 digits, independent of the theta form
        f = stationary._lambdified("mpmath")
        cosh = mp.quad(lambda u: 1 / mp.sqrt(f["P"](r0 * mp.cosh(u), r0, mp.mpf(d))),
                       [0, mp.acosh(1 / r0)])
    assert abs(float(pieces_h / cosh) - 1) < 1e-25
    h, s = stationary._h_dh_t(np.array([a]), d)
    assert h[0] == pytest.approx(float(cosh), rel=2e-15)
    assert -s[0] == pytest.approx(float(slope), rel=1e-12, abs=1e-15)


def test_end_point_slope_is_the_small_amplitude_h1():
    """d h / d a at a = 0 (theta form, complex step) against h_1 of theory.asymptotics, which
    sympy derives by arcsine moments (an independent route): zero at delta = 2."""
    from theory import asymptotics

    h1 = sp.lambdify(delta, asymptotics.small_amplitude_coefficients(1)[1])
    for d in (1.2, 1.9, 2.0, 2.5, 10.0):
        _, s = stationary._h_dh_t(np.array([0.0]), d)
        assert s[0] == pytest.approx(h1(d), rel=1e-13, abs=1e-16)


@pytest.mark.parametrize("bad", [0.5, 0.3, -1.0, math.nan, math.inf, "x"])
def test_bad_delta_is_refused_with_the_valid_range(bad):
    with pytest.raises(ValueError, match="delta"):
        theory.existence_limit(bad)


def test_bad_rho0_and_digits():
    with pytest.raises(ValueError, match="admissible range"):
        stationary.h_of_rho0(0.9, 0.8)  # rho_1(0.8) ~ 0.53
    with pytest.raises(ValueError, match="digits"):
        theory.existence_limit(1.2, digits=0)


def test_profile_satisfies_the_boundary_value_problem():
    for d, h in [(0.8, 6.0), (1.2, 3.0), (2.5, 2.0)]:
        r0 = stationary.stationary_rho0(h, d)
        p = stationary.profile(r0, d)
        assert p.h == pytest.approx(h, rel=1e-13)
        zz = np.linspace(-h, 0, 201)
        rr = p.rho_at(zz)
        assert rr[0] == pytest.approx(1.0, abs=1e-13) and rr[-1] == pytest.approx(r0, rel=1e-12)
        # residual of rho'' + f(rho) = 0 by a 4th-order difference: O(dz^4) ~ 1e-8
        dz = zz[1] - zz[0]
        r2 = (-rr[4:] + 16 * rr[3:-1] - 30 * rr[2:-2] + 16 * rr[1:-3] - rr[:-4]) / (12 * dz**2)
        f = rr[2:-2] * (1 - rr[2:-2]) * (rr[2:-2] - d)
        assert np.max(np.abs(r2 + f)) < 1e-6


def test_branches_bracket_the_fold():
    d = 1.2
    e = theory.existence_limit(d)
    h = 0.5 * (e.h_s + e.h_c)
    flow = stationary.stationary_rho0(h, d, "flowing")
    thr = stationary.stationary_rho0(h, d, "threshold")
    assert flow < e.rho0 < thr
    for r in (flow, thr):
        assert stationary.h_of_rho0(r, d) == pytest.approx(h, rel=1e-12)
    with pytest.raises(ValueError, match="below h_s"):
        stationary.stationary_rho0(0.9 * e.h_s, d)
    with pytest.raises(ValueError, match="h_c"):
        stationary.stationary_rho0(1.1 * e.h_c, d, "threshold")


def test_hs_benchmark_float_path(benchmark):
    """Target: under 1 ms per delta on the float path (measured, not asserted)."""
    r = benchmark(theory.existence_limit, 1.2)
    assert r.h_s == pytest.approx(2.6415233886789, rel=1e-12)


def test_hs_benchmark_mpmath_30_digits(benchmark):
    r = benchmark.pedantic(theory.existence_limit, args=(1.2,), kwargs={"digits": 30},
                           rounds=1, iterations=1)
    assert abs(float(r.h_s) - 2.6415233886789) < 1e-12


@pytest.mark.parametrize("d,r0", [(0.8, 1e-14), (1.2, 1e-14), (0.5 + 1e-8, 1e-6)])
def test_float_path_stays_converged_for_long_pieces(d, r0):
    """rho_0 -> 0 or a near-saddle passage makes a piece ~log(1/gap) long: panels keep 1e-14."""
    with mp.workdps(30):
        ref = float(stationary._h_mpmath(mp.mpf(r0), mp.mpf(d)))
    assert stationary.h_of_rho0(r0, d) == pytest.approx(ref, rel=1e-14)


def test_deep_layer_branch_uses_a_relative_tolerance():
    r = stationary.stationary_rho0(40.0, 0.8)
    assert r < 1e-14
    assert stationary.h_of_rho0(r, 0.8) == pytest.approx(40.0, rel=1e-13)


@pytest.mark.parametrize("s", [1.1e-5, 0.9e-5, 1e-7])
def test_just_below_two_the_minimum_follows_the_small_amplitude_expansion(s):
    """The scan and secant in a = 1 - rho_0 resolve the minimum however close to rho_0 = 1 it
    is: a* = 0.5658 (2 - delta), h_c - h_s = (16/(27 pi)) (2 - delta)^2 (hand values)."""
    e = theory.existence_limit(2 - s)
    assert not e.supercritical
    assert (1 - e.rho0) / s == pytest.approx(0.5658, rel=1e-3)
    if s > 1e-6:  # the gap ~2e-11 = 1e5 eps h_s: float resolution of h allows ~1e-2
        assert (e.h_c - e.h_s) / s**2 == pytest.approx(16 / (27 * math.pi), rel=2e-2)


def test_too_deep_for_the_float_path_is_a_clear_error():
    with pytest.raises(ValueError, match="too deep"):
        stationary.stationary_rho0(100.0, 60.0)  # rho_0 ~ exp(-775) underflows
