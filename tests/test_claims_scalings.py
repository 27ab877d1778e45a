"""Run each registry check of verification/claims/scalings.py and assert its verdict."""

import pytest

from verification.registry import load_all, run_claim

EXPECTED = {
    # (h - h_s)^{1/2} holds for vbar - vbar_s (vbar_s > 0 for delta < 2); h^2 holds; the
    # local exponent d log vbar / d log h stays above 2, so 3/2 is no crossover of vbar itself
    "mean-velocity-scaling": "refined",
    "pouliquen-collapse": "confirmed",  # spread of vbar/sqrt(gh) at fixed h/h_s ~ 5
    "deep-chute": "confirmed",  # closed-form boundary layer, error rho_0/2
}


@pytest.mark.parametrize("cid", list(EXPECTED))
def test_claim_verdict(cid):
    entry = run_claim(load_all()[cid], supports=False)  # the analytic check alone
    assert entry.verdict == EXPECTED[cid], entry.note
    assert entry.note
    assert entry.evidence


def test_claim_order():
    ids = [i for i in load_all() if i in EXPECTED]
    assert ids == list(EXPECTED)
