"""Falsifiers of the simulation checks in verification/claims/sim_fronts_and_folds.py:
stand-in measurements (synthetic runs with a known convergence law, no simulator started)
fed to each judge; the ``falsify`` fixture asserts the verdict declared in the module."""

import math
from dataclasses import replace

import pytest

from verification.claims import sim_fronts_and_folds as S


def _converging(limit, order, res, c=1.0):
    """Runs q(res) = limit + c res^order: a simulation in its asymptotic range."""
    return [(r, limit + c * r**order) for r in res]


# ------------------------------------------------------------------ front-speed


def _front(offset=0.0, **kw):
    V = S.paper_front_speed(0.3) + offset
    res = [120.0 / n for n in (240, 340, 480, 680)]
    m = S.FrontSimMeasurement(
        delta=0.3, runs={"central": _converging(V, 2, res, 1e-3),
                         "compact": _converging(V, 4, res, 1e-4)},
        design={"central": 2, "compact": 4}, fastest=(1.0, "compact"), study={},
        outside=[{"delta": -1.0, "regime": "pulled", "selected": 2.0, "measured": 1.99,
                  "difference": -0.01, "bramson_prediction": -0.02, "relaxation_gap": 0.0}])
    return replace(m, **kw)


def test_front_sim_converges_to_printed_V_confirmed(falsify):
    falsify(S.judge_front_sim(_front()))


def test_front_sim_converges_elsewhere_refuted(falsify):
    """Both schemes converge cleanly (design orders) -- to V + 1e-5."""
    falsify(S.judge_front_sim(_front(offset=1e-5)))


def test_front_sim_not_self_converging_open(falsify):
    m = _front()
    noisy = [(r, v + (1e-6 if i % 2 else -1e-6)) for i, (r, v) in enumerate(m.runs["compact"])]
    falsify(S.judge_front_sim(replace(m, runs=m.runs | {"compact": noisy})))


def test_self_order_and_richardson_recover_a_power_law():
    res = [0.5, 0.35, 0.25, 0.17]
    pts = _converging(1.0, 4, res, 2.0)
    assert S.self_order(res, [v for _, v in pts]) == pytest.approx(4.0, abs=1e-8)
    fine, est = S.richardson_estimate(res, [v for _, v in pts], 4)
    assert fine == pts[-1][1] and est == pytest.approx(2.0 * 0.17**4, rel=1e-9)
    assert math.isnan(S.self_order([3, 2, 1], [1.0, 2.0, 1.0]))


# ------------------------------------------------------------------ neutral-curve


def _neutral(eig_offset=0.0, **kw):
    ns = list(S.NEUTRAL_NS)
    rates = tuple({"delta": d, "h": h, "ns": ns,
                   "lambda": [S.paper_growth_rate(h, d) + eig_offset + 0.1 * (h / n) ** 4
                              for n in ns]} for d, h in S.NEUTRAL_RATE_CASES)
    hc = tuple({"delta": d, "ns": ns,
                "h_c": [S.paper_neutral_curve(d) * (1 + 0.1 / n**4) for n in ns]}
               for d in S.NEUTRAL_HC_DELTAS)
    dyn = tuple({"delta": d, "h": h, "time_stepped": S.paper_growth_rate(h, d) + 1e-6,
                 "discrete_eig": S.paper_growth_rate(h, d), "bound": 1e-5}
                for d, h in S.NEUTRAL_RATE_CASES)
    return replace(S.NeutralSimMeasurement(rates, hc, dyn, {}), **kw)


def test_neutral_sim_hc_above_one_everywhere_confirmed(falsify):
    """A sample without delta = 5 (the only sampled delta with h_c = pi/4 < 1)."""
    m = _neutral()
    falsify(S.judge_neutral_sim(replace(m, hc=tuple(r for r in m.hc if r["delta"] < 3.4))))


def test_neutral_sim_hc_below_one_at_delta5_refined(falsify):
    falsify(S.judge_neutral_sim(_neutral()))


def test_neutral_sim_eigenvalue_converges_elsewhere_refuted(falsify):
    falsify(S.judge_neutral_sim(_neutral(eig_offset=1e-6)))


def test_neutral_sim_growth_off_the_eigenvalue_refuted(falsify):
    m = _neutral()
    dyn = tuple(r | {"time_stepped": r["discrete_eig"] + 1e-3} for r in m.dynamics)
    falsify(S.judge_neutral_sim(replace(m, dynamics=dyn)))


def test_neutral_sim_not_self_converging_open(falsify):
    m = _neutral()
    r0 = m.rates[0] | {"lambda": [1.0, 1.1, 1.0]}
    falsify(S.judge_neutral_sim(replace(m, rates=(r0, *m.rates[1:]))))


# ------------------------------------------------------------------ hs-integral


def _fold(offset=0.0, **kw):
    hs = 2.6415233886789555
    ts = {"bracketed": True, "lo": hs - 1e-3, "hi": hs + 1e-3, "h_s_theory": hs,
          "contains_h_s": True, "width_rel": 8e-4}
    m = S.FoldSimMeasurement(
        delta=1.2, h_s=hs,
        folds={"central": _converging(hs + offset, 2, [1 / n for n in (20, 40, 80, 160)], -0.3),
               "compact": _converging(hs + offset, 4, [1 / n for n in (100, 141, 200, 283)],
                                      -1e-1)},
        design={"central": 2, "compact": 4}, time_stepping=ts, study={})
    return replace(m, **kw)


def test_hs_sim_folds_converge_to_minimum_confirmed(falsify):
    falsify(S.judge_fold_sim(_fold()))


def test_hs_sim_folds_converge_elsewhere_refuted(falsify):
    falsify(S.judge_fold_sim(_fold(offset=1e-6)))


def test_hs_sim_time_stepping_misses_refuted(falsify):
    m = _fold()
    ts = m.time_stepping | {"lo": m.h_s + 1e-3, "hi": m.h_s + 2e-3, "contains_h_s": False}
    falsify(S.judge_fold_sim(replace(m, time_stepping=ts)))


def test_hs_sim_folds_not_self_converging_open(falsify):
    m = _fold()
    bad = [(r, m.h_s + 1e-9 * (-1) ** i) for i, (r, _) in enumerate(m.folds["compact"])]
    falsify(S.judge_fold_sim(replace(m, folds=m.folds | {"compact": bad})))


# ------------------------------------------------------------------ stationary-unique


def _branches(states=1, orders=None):
    """Every sampled depth with ``states`` states (one of them stable when any)."""
    rows = tuple({"delta": d, "h_s": 2.0, "h_c": 3.0, "folds": [], "end": "e",
                  "h_meets_static": 3.0,
                  "depths": [{"h": h, "states": states, "stable": min(states, 1)}
                             for h in (2.02, 2.2, 3.0)]} for d in S.BRANCH_DELTAS)
    return S.BranchSimMeasurement(rows, orders or {"central": (2, 2.0), "compact": (4, 4.1)},
                                  {})


def test_unique_sim_one_state_everywhere_confirmed(falsify):
    falsify(S.judge_branch_sim(_branches()))


def test_unique_sim_two_states_in_band_refuted(falsify):
    m = _branches()
    r = m.rows[1] | {"depths": [{"h": 2.02, "states": 2, "stable": 1}, *m.rows[1]["depths"][1:]]}
    falsify(S.judge_branch_sim(replace(m, rows=(m.rows[0], r, *m.rows[2:]))))


def test_unique_sim_no_state_above_h_s_refuted(falsify):
    falsify(S.judge_branch_sim(_branches(states=0)))


def test_unique_sim_second_state_unconverged_open(falsify):
    falsify(S.judge_branch_sim(_branches(states=2, orders={"central": (2, 1.2),
                                                           "compact": (4, 2.5)})))


def test_count_states_on_a_folded_branch():
    """A branch coming down to a fold at h = 1 and going back up to its end on rho = 1 at
    h = 2 (stable on the upper part only): 2 states between, 1 above, 0 below the fold."""
    h = [5.0, 3.0, 1.5, 1.05, 1.0, 1.05, 1.5, 1.9]
    stable = [True, True, True, True, False, False, False, False]
    assert S.count_states(h, stable, 2.0, 1.2) == (2, 1)
    assert S.count_states(h, stable, 2.0, 2.5) == (1, 1)
    assert S.count_states(h, stable, 2.0, 0.9) == (0, 0)
    with pytest.raises(RuntimeError, match="above the traced branch"):
        S.count_states(h, stable, 2.0, 6.0)


# ------------------------------------------------------------------ hs-large-delta


def _large(h_min_rel=1e-9, hs_rel=0.0, shape=lambda a: 0.5 * a, **kw):
    rows = []
    for d in S.LARGE_DELTAS:
        hc = S.paper_neutral_curve(d)
        hm = hc * (1 + h_min_rel(d) if callable(h_min_rel) else 1 + h_min_rel)
        rows.append({"delta": d, "h_c": hc, "h_s_theory": hc * (1 + hs_rel),
                     "grids": [{"n": n, "folds": [], "h_min": hm, "end": "e"}
                               for n in S.LARGE_NS],
                     "shape": [(a, shape(a)) for a in (1e-3, 5e-3, 3e-2)]})
    m = S.LargeDeltaSimMeasurement(tuple(rows), {"central": (2, 2.0), "compact": (4, 3.97)},
                                   {})
    return replace(m, **kw)


def test_large_sim_meets_h_c_confirmed(falsify):
    falsify(S.judge_large_delta_sim(_large()))


def test_large_sim_theory_h_s_below_h_c_refuted(falsify):
    """theory's h_s a fold 1e-3 below the simulated existence limit (= h_c)."""
    falsify(S.judge_large_delta_sim(_large(hs_rel=-1e-3)))


def test_large_sim_fold_stays_below_h_c_refuted(falsify):
    """The simulated existence limit (and theory's h_s with it) stays 1e-3 below h_c even at
    the largest delta: h_s does not approach h_c."""
    falsify(S.judge_large_delta_sim(_large(h_min_rel=-1e-3, hs_rel=-1e-3)))


def test_large_sim_wrong_wavenumber_refined(falsify):
    """The states near rho = 1 differ from cos(sqrt(delta - 1) z) by a fixed 0.1."""
    falsify(S.judge_large_delta_sim(_large(shape=lambda a: 0.1 + 0 * a)))


def test_large_sim_study_unconverged_open(falsify):
    falsify(S.judge_large_delta_sim(_large(study_orders={"central": (2, 2.0),
                                                         "compact": (4, 2.9)})))
