"""Simulation evidence for front-speed, neutral-curve, hs-integral, stationary-unique and
hs-large-delta: quick variants of the registered studies."""

import pytest

import theory
from numerics.rho import scenes as rhoeq
from theory import chute_stability
from verification.claims import sim_fronts_and_folds as S
from verification.registry import load_all


def test_registered_as_supports():
    reg = load_all()
    for cid in ("front-speed", "neutral-curve", "hs-integral", "stationary-unique",
                "hs-large-delta"):
        assert any(lab == "simulation" for lab, _ in reg[cid].support)


def test_one_compact_front_run_is_within_its_error():
    # compact dx = 0.35: error ~ 14 dx^4 ~ 2e-6 (work-precision study of front-speed)
    fs = rhoeq.measure_front_speed(0.3, n=340, length=120.0, t_end=120.0, stepper="rk4")
    assert fs.V == pytest.approx(float(theory.front_speed(0.3)), abs=5e-6)


def test_discrete_growth_rates_converge_at_design_orders():
    st = S.neutral_study(ns_central=(16, 32, 64), ns_compact=(16, 24, 32))
    assert st.orders_match(0.2)


def test_time_stepped_rate_within_its_bound():
    meas, lam, bound = S.time_stepped_rate("compact", 1.2, 4.0, 32)
    assert abs(meas - lam) <= bound
    assert lam == pytest.approx(float(chute_stability.growth_rate(4.0, 1.2)), abs=1e-6)


def test_fold_and_branch_studies_converge():
    assert S.fold_study(ns_central=(20, 40, 80), ns_compact=(100, 141, 200)).orders_match(0.2)
    assert S.threshold_study(ns_central=(20, 40, 80), ns_compact=(57, 80, 113)).orders_match(0.2)


def test_time_stepping_brackets_h_s():
    ts = S.hs_by_time_stepping(1.2, n=48, steps=3)
    assert ts["bracketed"] and ts["contains_h_s"]
