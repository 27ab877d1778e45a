"""Run each registry check of verification/claims/flow.py and amplitude.py; assert verdicts."""

import pytest

from verification.registry import load_all, run_claim

EXPECTED = {
    "velocity-profile": "confirmed",  # Eq. (9) follows from Eqs. (1), (2), (5)
    "flux": "refined",  # magnitude and alpha right; sign of Eq. (10) opposite to Eq. (13)
    "amplitude-equation": "confirmed",  # Galerkin coefficients as printed
    "mass-conservation": "confirmed",  # h_t = -J_x and alpha
    "slope-coupling": "refined",  # beta = (K - tan^2 varphi)/(phi1 - phi0)
}


@pytest.mark.parametrize("cid", list(EXPECTED))
def test_claim_verdict(cid):
    entry = run_claim(load_all()[cid], supports=False)  # the analytic check alone
    assert entry.verdict == EXPECTED[cid], entry.note
    assert entry.note


def test_claim_order():
    ids = [i for i in load_all() if i in EXPECTED]
    assert ids == list(EXPECTED)


@pytest.mark.parametrize("cid", ["velocity-profile", "flux"])
def test_flow_claims_carry_a_measured_error(cid):
    # the derived and the printed formula compared by quadrature: a real error and its
    # criterion (issue 9: no typed-in error = tolerance = 0), and the check passed
    entry = run_claim(load_all()[cid], supports=False)
    assert entry.tolerance is not None and entry.tolerance > 0
    assert entry.error is not None and 0 <= entry.error <= entry.tolerance
