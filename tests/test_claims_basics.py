"""The registry checks of verification/claims/basics.py: verdicts, and that they can fail."""

import numpy as np
import pytest
import sympy as sp

from verification import registry
from verification.claims import basics
from verification.registry import run_claim

EXPECTED = {
    "stress-limits": "confirmed",
    "phase-stability": "refuted",  # the printed inequality is reversed
    "front-speed": "confirmed",
    "chute-statics": "refined",
    "neutral-curve": "refined",
}


@pytest.mark.parametrize("cid, verdict", EXPECTED.items())
def test_verdicts(cid, verdict):
    reg = registry.load_all()
    entry = run_claim(reg[cid], supports=False)  # the analytic check alone
    assert entry.verdict == verdict, entry.note
    if verdict == "confirmed" and entry.tolerance is not None:
        assert entry.error <= entry.tolerance


def test_order_in_registry():
    ids = list(registry.load_all())
    pos = [ids.index(c) for c in EXPECTED]
    assert pos == sorted(pos)


def test_shooting_is_independent_and_accurate():
    assert basics.shoot_front_speed(0.2) == pytest.approx(0.6 / np.sqrt(2), abs=1e-10)


def test_chebyshev_rates():
    rates = basics.chebyshev_rates(1.5, 2.0)[:3]
    exact = [0.5 - (2 * n + 1) ** 2 * np.pi**2 / 16 for n in range(3)]
    assert np.allclose(rates, exact, atol=1e-10)


def test_chebyshev_top_mode_is_the_quarter_cosine():
    """Hand solution of u'' + (delta - 1) u = lambda u, u'(0) = 0, u(-h) = 0: cos(pi z/2h)."""
    lam, zs, v = basics.chebyshev_top_mode(1.5, 2.0)
    assert lam == pytest.approx(0.5 - np.pi**2 / 16, abs=1e-12)
    assert zs[0] == 0 and zs[-1] == pytest.approx(-2.0)
    assert np.allclose(v, np.cos(np.pi * zs / 4), atol=1e-10)


def test_phase_sets_in_phi():
    m = basics.measure_phase_stability()
    assert m.solid_unstable == sp.Interval(1, sp.oo)
    assert m.fluid_unstable == sp.Interval(-sp.oo, 0)
    assert basics._phi_text(m.solid_unstable) == "phi >= phi_1"
    assert basics._phi_text(m.both_linearly_stable) == "phi_0 < phi < phi_1"


def test_front_check_fails_on_a_wrong_speed(monkeypatch):
    from theory import front

    fd = front.front_derivation()
    bad = type(fd)(**{**fd.__dict__, "speed": (1 + 2 * sp.Symbol("delta", real=True))})
    monkeypatch.setattr(front, "front_derivation", lambda: bad)
    monkeypatch.setattr(front, "_speed_numeric", lambda: (lambda d: (1 + 2 * d) / np.sqrt(2)))
    # the shooting stays honest but is replaced by its known result to keep the test fast
    monkeypatch.setattr(basics, "shoot_front_speed", lambda d, **kw: (1 - 2 * d) / np.sqrt(2))
    assert basics.check_front_speed().verdict == "refuted"
