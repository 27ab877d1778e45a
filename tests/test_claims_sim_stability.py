"""verification/claims/sim_stability.py: the stability diagram by time stepping and the
amplitude equation against projected simulations (quick variants of the registered checks).

Error scales used below, from the work-precision studies (asserted in this file): compact
n = 64 gives rho_0 and A to ~6e-9, central to ~2e-4; BDF at rtol 1e-10 moves crossing times
by < 1e-6 relative. The AE discrepancies judged here are >= 1e-6 (times) and >= 4e-4
(saturated amplitudes), so they are the AE's, not the simulator's.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from theory import amplitude as am
from theory.symbols import delta
from verification.claims import sim_stability as S
from verification.registry import load_all
from verification.studies import stability as ST

# ----------------------------------------------------------------------------- projection


def test_projection_is_fourth_order_and_exact_for_the_mode():
    """Trapezoid projection: O(dz^4) (the integrand's slope vanishes at both ends), and
    spectrally exact for rho = 1 - A cos(kz) (so A(0) of a run is the A0 it starts from)."""
    h = 1.7
    k = math.pi / (2 * h)

    def u(z):  # 1 - rho: zero at the bed, flat at the surface, not a single mode
        return np.cos(k * z) * (1 + 0.3 * z**2)

    exact = (2 / h) * quad(lambda z: u(z) * math.cos(k * z), -h, 0, epsabs=1e-15)[0]
    errs = []
    for n in (16, 32, 64):
        z = np.linspace(-h, 0, n + 1)
        errs.append(abs(ST.project_amplitude(z, 1 - u(z), h) - exact))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 4) < 0.2), orders
    z = np.linspace(-h, 0, 17)
    assert abs(ST.project_amplitude(z, 1 - 0.3 * np.cos(k * z), h) - 0.3) < 1e-15


def test_exact_amplitude_matches_a_fine_newton_state():
    """The reference A (theory profile, Gauss-Legendre) against the simulator's own
    stationary state on a fine grid (compact n = 256, error ~2e-11)."""
    from numerics.rho.continuation import solve_stationary
    from numerics.rho.stencils import compact_laplacian

    d, h = 1.9, S.depth_for_rate(1.9, 0.02)
    st = solve_stationary(d, h, 256, compact_laplacian,
                          guess=lambda zeta: 1 - 0.2 * np.cos(np.pi * zeta / 2))
    A = ST.project_amplitude(st.zeta * h, st.rho, h)
    assert abs(A - ST.exact_amplitude(h, d)) < 1e-10


# ----------------------------------------------------------------------------- diagram


def test_regions_along_one_delta():
    """delta = 1.2 at every sampled depth, 2 % on both sides of h_s and of h_c included: each
    observed region is the predicted one (a large probe that fails to flow, or a small one
    that does, would show up here), and each run ended resolved at a stable steady state."""
    pts = [ST.classify(1.2, h, n=32) for h in ST.diagram_depths(1.2)]
    assert [p.predicted for p in pts] == (["static only"] * 2 + ["bistable"] * 3
                                          + ["flow only"] * 2)
    assert [p.observed for p in pts] == [p.predicted for p in pts]
    assert all(p.resolved and p.small_mu < 0 and p.large_mu < 0 for p in pts)
    near_hc = pts[4]  # 2 % below h_c: rho = 1 decays at |lambda| ~ 0.04 (delta - 1)
    assert near_hc.margin == pytest.approx(0.02, rel=1e-9)
    assert near_hc.small_mu == pytest.approx(near_hc.lambda_exact, rel=1e-3)
    assert S.PROBE_MARGIN * ST.SMALL_PROBE < near_hc.threshold_A  # inside rho = 1's basin
    assert 1 - near_hc.small_rho0 < 1e-8 and near_hc.large_rho0 < 0.5


def test_distance_bound_and_slowest_rate():
    """The settled-distance bound change / (1 - exp(-0.1 T |mu|)) (inf for mu >= 0), and the
    discrete Jacobian's slowest rate at rho = 1 against Eq. (7)'s lambda(h) (compact, n = 64:
    the discretisation error of the fundamental mode is O((k dz)^4))."""
    assert ST.distance_bound(1e-8, -0.01) == pytest.approx(1e-8 / (1 - math.exp(-0.4)))
    assert ST.distance_bound(1e-8, 1e-4) == math.inf
    h = 3.0
    one = np.ones(len(ST.small_probe(1.2, h, 64)))
    lam = 0.2 - math.pi**2 / (4 * h**2)
    assert ST.slowest_rate(1.2, h, one, 64) == pytest.approx(lam, rel=1e-8)


def test_settle_refuses_a_run_that_has_not_settled():
    hs, hc = ST.boundaries(1.6)
    h = 0.5 * (hs + hc)  # mid-band, small probe decays at lambda ~ -0.019
    with pytest.raises(RuntimeError, match="no steady state"):
        ST.settle(1.6, h, ST.small_probe(1.6, h, 32), 32, t_end=20.0, max_runs=2)


def test_rho0_study_orders():
    """rho_0 of the relaxed flowing state (delta = 0.9, h = 1.3 h_s) vs the exact one:
    central 2, compact 4, observed within 0.2."""
    st = S.rho0_study()
    for method, (design, observed) in st.orders().items():
        assert abs(observed - design) <= 0.2, (method, observed)
    assert S.error_at(st, "compact + SBDF2 (steady state)", S.diagram_study_depth() / 64) < 1e-8


def test_stability_diagram_check_quick():
    out = S.sim_stability_diagram(deltas=(0.45, 0.9, 2.5), n=32)
    assert out.verdict == "confirmed", out.note
    assert out.measured["mismatches"] == 0 and out.measured["unresolved"] == 0
    assert out.measured["points within 2 % of a boundary"] == 4  # 2 at 0.9, 2 at 2.5
    assert out.evidence["work_precision"]["methods"]


# ----------------------------------------------------------------------------- amplitude eq.


def test_ae_coefficients_are_the_derived_ones():
    lam, b, c = S.ae_coefficients(1.5, 2.0)
    assert lam == pytest.approx(0.5 - math.pi**2 / 16, rel=1e-15)
    assert b == pytest.approx(8 * 0.5 / (3 * math.pi), rel=1e-15)
    assert c == 0.75
    lo, hi = S.ae_fixed_points(1.5, 2.16)
    assert S.ae_rhs(1.5, 2.16, lo) == pytest.approx(0, abs=1e-15)
    assert S.ae_rhs(1.5, 2.16, hi) == pytest.approx(0, abs=1e-15)


def test_harmonic_coefficients_by_quadrature():
    """a_m = (2/h) int cos^2(kz) cos((2m+1) kz) dz of harmonic_feedback, by quadrature; a_0
    is the AE's quadratic coefficient over (2 - delta)."""
    nn, a = S._harmonic_sums(4)
    for n_, a_m in zip(nn, a, strict=True):
        q = (4 / math.pi) * quad(lambda t, n_=n_: math.cos(t) ** 2 * math.cos(n_ * t),
                                 -math.pi / 2, 0, epsabs=1e-15)[0]
        assert a_m == pytest.approx(q, abs=1e-14)
    b = float(am.amplitude_coefficients().quadratic.subs(delta, 1))
    assert 8 / (3 * math.pi) == pytest.approx(b, rel=1e-15)
    h, A = 1.7, 0.3  # delta = 2: only the A^5 term is left
    D1 = 8 * (math.pi / (2 * h)) ** 2 - S.ae_coefficients(2.0, h)[0]
    assert S.harmonic_feedback(2.0, h, A) == pytest.approx(3 * A**5 / (16 * D1), rel=1e-14)


@pytest.mark.parametrize("d", [1.95, 1.9])
def test_ae_accurate_near_two_and_error_is_the_predicted_one(d):
    r = S.saturated_row(d, 0.02)
    assert abs(r.rel_error) < S.AE_ACCURATE
    # the residual is real (>> its error from A's ~6e-9 spatial error) and the predicted one
    assert abs(r.residual) > 100 * 6e-9
    assert r.law_error <= r.law_bound and r.law_error < 0.02


def test_ae_degrades_away_from_two():
    near, far = S.saturated_row(1.9, 0.02), S.saturated_row(1.2, 0.02)
    assert abs(far.rel_error) > 10 * abs(near.rel_error)
    assert abs(far.rel_error) > 1e-2


def test_trajectories_near_and_far():
    """delta = 1.9 above h_c: crossing time and whole A(t) within 1e-3 of the AE; the bistable
    band at delta = 1.5 from 5 % above threshold: same fate, but a 3e-3 timing error."""
    cases = {c[0]: c for c in S.trajectory_cases()}
    near = S.trajectory(*cases["delta=1.9 above h_c (lambda=+0.02)"])
    assert near.fate_sim == near.fate_ae == "flow"
    assert abs(near.t_rel_error) < 1e-4 and near.max_dev < S.AE_ACCURATE
    band = S.trajectory(*cases["delta=1.5 bistable band, A0 5% above threshold"])
    assert band.fate_sim == band.fate_ae == "flow"
    assert abs(band.t_rel_error) > S.AE_ACCURATE


def test_amplitude_study_orders():
    st = S.amplitude_study()
    for method, (design, observed) in st.orders().items():
        assert abs(observed - design) <= 0.2, (method, observed)


def test_amplitude_check_quick():
    case = next(c for c in S.trajectory_cases() if c[0].startswith("delta=1.9 below"))
    out = S.sim_amplitude_equation(saturated=((1.95, 0.02), (1.9, 0.02), (1.5, 0.02)),
                                   trajectories=[case], temporal_check=False)
    assert out.verdict == "confirmed", out.note
    assert out.measured["law agrees (A <= 0.5)"]


def test_registered_as_simulation_evidence():
    reg = load_all()
    assert ("simulation", S.sim_stability_diagram) in reg["stability-diagram"].support
    assert ("simulation", S.sim_amplitude_equation) in reg["amplitude-equation"].support
