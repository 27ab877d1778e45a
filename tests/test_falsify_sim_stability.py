"""Falsifiers of the simulation checks of verification/claims/sim_stability.py (the stability
diagram by time stepping, the amplitude equation against projected simulations): stand-in
measurements (no run) drive each judgement to every verdict its logic allows. The stand-ins
copy today's measured values (rounded) and change what a different world, or a failed
computation, would change."""

from __future__ import annotations

import math
from dataclasses import replace

from verification.claims import sim_stability as S
from verification.studies import stability as ST


def _hc(d: float) -> float:
    return math.pi / (2 * math.sqrt(d - 1)) if d > 1 else math.inf  # Eq. (7)


# ------------------------------------------------------------------ stability-diagram (sim)

_HS = {0.45: math.nan, 0.9: 3.6039, 1.2: 2.6415, 2.5: _hc(2.5)}
_FLOW_RHO0 = 0.3


def _point(d: float, h: float, observed: str | None = None, **kw) -> ST.RegionPoint:
    """A resolved point as today's runs give it: the observed region is the predicted one
    unless ``observed`` says otherwise; final-state rates and distance bounds of today's size."""
    hs, hc = _HS[d], _hc(d)
    pred = "static only" if not h >= hs else ("flow only" if h > hc else "bistable")
    obs = pred if observed is None else observed
    margin = min([abs(h - b) / b for b in (hs, hc) if math.isfinite(b)], default=math.inf)
    lam = d - 1 - math.pi**2 / (4 * h**2)
    base = dict(threshold_A=0.0123 if pred == "bistable" else math.nan,
                small_rho0=1.0 if obs in ("static only", "bistable") else _FLOW_RHO0,
                large_rho0=_FLOW_RHO0 if obs in ("bistable", "flow only") else 1.0,
                small_runs=1, large_runs=1, small_mu=-0.01, large_mu=-0.05,
                small_dist=1.2e-8, large_dist=1e-9, static_rate=lam * (1 + 1e-9),
                lambda_exact=lam)
    base.update(kw)
    return ST.RegionPoint(d, h, hs, hc, margin, predicted=pred, observed=obs, **base)


def _points() -> tuple:
    pts = [_point(0.45, 5.0), _point(0.45, 20.0)]
    for d in (0.9, 1.2, 2.5):
        pts += [_point(d, h) for h in ST.diagram_depths_of(_HS[d], _hc(d))]
    return tuple(pts)


SIM_TODAY = S.SimDiagramMeasurement(
    _points(), {"central + SBDF2 (steady state)": (2, 2.01),
                "compact + SBDF2 (steady state)": (4, 4.02)}, 5.8e-9, 64)


def _replace_point(m, d: float, h: float, **kw):
    """Today's measurement with the point of delta nearest to depth h changed."""
    target = min((p for p in m.points if p.delta == d), key=lambda p: abs(p.h - h))
    return replace(m, points=tuple(replace(p, **kw) if p is target else p for p in m.points))


def test_sim_diagram_today_confirmed(falsify):
    out = falsify(S.judge_sim_stability_diagram(SIM_TODAY))
    assert out.measured["points within 2 % of a boundary"] == 8


def test_sim_diagram_wrong_region_near_hc_refuted(falsify):
    # 2 % below h_c the small probe grows: rho = 1 already unstable, h_c lies lower
    h = 0.98 * _hc(1.2)
    m = _replace_point(SIM_TODAY, 1.2, h, observed="flow only", small_rho0=_FLOW_RHO0)
    out = falsify(S.judge_sim_stability_diagram(m))
    assert out.error == 1 and "predicted bistable, found flow only" in out.note


def test_sim_diagram_run_stopped_in_bottleneck_open(falsify):
    # 2 % below h_s the large probe settled at a point with a positive rate (the fold's
    # ghost): the run did not resolve the final state, even though its region is wrong
    h = 0.98 * _HS[1.2]
    m = _replace_point(SIM_TODAY, 1.2, h, observed="bistable", large_rho0=0.5, large_mu=1e-5,
                       large_dist=math.inf)
    out = falsify(S.judge_sim_stability_diagram(m))
    assert out.measured["unresolved"] == 1 and out.error == 0


def test_sim_diagram_probe_too_large_open(falsify):
    h = 0.98 * _hc(1.2)
    falsify(S.judge_sim_stability_diagram(_replace_point(SIM_TODAY, 1.2, h,
                                                         threshold_A=5e-4)))


def test_sim_diagram_orders_off_open(falsify):
    m = replace(SIM_TODAY, orders={"compact + SBDF2 (steady state)": (4, 3.1)})
    falsify(S.judge_sim_stability_diagram(m))


# ------------------------------------------------------------------ amplitude-equation (sim)


def _row(d: float, lam: float, A: float, rel: float, law: float = 0.01) -> S.SaturatedRow:
    return S.SaturatedRow(d, lam, 1.0, A, A * (1 + rel), rel, 1e-5, 1e-5, law,
                          A * A + abs(2 - d) * A)


def _traj(label: str, d: float, fate: str, t_rel: float, dev: float,
          fate_ae: str | None = None) -> S.Trajectory:
    return S.Trajectory(label, d, 2.0, 0.02, 0.01, 100.0, 0.1, 50.0, 50.0 * (1 + t_rel), t_rel,
                        fate, fate_ae or fate, dev, 0.2 if fate == "flow" else 0.0,
                        0.2 if fate == "flow" else 0.0, 0.0 if fate == "flow" else math.nan,
                        1.0)


#: today's saturated relative errors (A_ae/A_sim - 1) and trajectories (rounded)
AE_TODAY = S.AEMeasurement(
    rows=(_row(2.0, 0.02, 0.163, -4.2e-4, 0.007), _row(1.95, 0.02, 0.194, -5.4e-4, 0.008),
          _row(1.9, 0.02, 0.230, -7.0e-4, 0.010), _row(1.8, 0.02, 0.312, -1.2e-3, 0.015),
          _row(1.6, 0.02, 0.507, -3.6e-3, 0.04), _row(1.5, 0.02, 0.613, -6.1e-3, 0.065),
          _row(1.2, 0.02, 0.963, -3.0e-2, 0.30), _row(2.0, 0.5, 0.831, -1.8e-2, 0.28)),
    trajectories=(_traj("delta=1.9 above h_c", 1.9, "flow", 4e-6, 5.8e-4),
                  _traj("delta=1.9 band, above threshold", 1.9, "flow", 8.7e-5, 1.9e-4),
                  _traj("delta=1.9 band, below threshold", 1.9, "static", -4.8e-5, 6.1e-5),
                  _traj("delta=1.5 band, above threshold", 1.5, "flow", 3.1e-3, 7.5e-3)),
    orders={"central + SBDF2 (steady state)": (2, 2.00),
            "compact + SBDF2 (steady state)": (4, 3.88)},
    err_n=5e-9, n=64, temporal={"t_sim change, rtol 1e-9 vs 1e-10 (relative)": 8e-7},
    dropped=(0.0073, 0.027, 0.023))


def test_sim_ae_today_confirmed(falsify):
    out = falsify(S.judge_sim_amplitude_equation(AE_TODAY))
    assert out.within_tolerance and out.error == 7.0e-4  # the binding: delta = 1.9's near-two


def test_sim_ae_inaccurate_near_two_refuted(falsify):
    rows = tuple(replace(r, rel_error=-5e-3) if r.delta == 1.9 else r for r in AE_TODAY.rows)
    out = falsify(S.judge_sim_amplitude_equation(replace(AE_TODAY, rows=rows)))
    assert out.within_tolerance is False


def test_sim_ae_wrong_fate_refined(falsify):
    # from 5 % above the threshold state the layer flows, the AE returns to rest
    trs = tuple(replace(t, fate_ae="static") if t.delta == 1.5 else t
                for t in AE_TODAY.trajectories)
    falsify(S.judge_sim_amplitude_equation(replace(AE_TODAY, trajectories=trs)))


def test_sim_ae_error_law_broken_refined(falsify):
    # the residual is not the predicted harmonic feedback (law error beyond its bound)
    rows = tuple(replace(r, law_error=0.5) if r.delta == 1.8 else r for r in AE_TODAY.rows)
    falsify(S.judge_sim_amplitude_equation(replace(AE_TODAY, rows=rows)))


def test_sim_ae_orders_off_open(falsify):
    m = replace(AE_TODAY, orders={"compact + SBDF2 (steady state)": (4, 3.5)})
    falsify(S.judge_sim_amplitude_equation(m))
