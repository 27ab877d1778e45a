"""Falsifiers of ``avalanche-uphill`` (verification/claims/avalanches.py) since issue 12: stand-in
measurements (no A-h run) of point B's paper runs and of the secondary-avalanche statistics
around B drive the judgement to every verdict its logic allows. The stand-ins start from what
the runs gave (uphill at every dx, the whole zone moving; the secondary study's counts) and
change what a different outcome of the simulation would change."""

from __future__ import annotations

from dataclasses import replace

import pytest

from verification.claims import avalanches as C
from verification.studies import specs as S

H_S_B = 2.981844184268287  # theory.existence_limit(1.07)
BOX = {"dx": 1.0, "box": [40.0, 40.0], "box_large": [80.0, 80.0], "excursion": 0.779,
       "excursion_large": 0.779, "difference": 7e-8, "resolution_error": 0.169}
BOUNDARY = {"dx": 1.0, "long_domain": [800.0, 400.0], "domain": [400.0, 200.0],
            "first_difference_t": 150.0, "rows": []}


def _spreads(h_s: float, fine: tuple[float, ...], coarse: tuple[float, ...]):
    return tuple(S.Spreading(dx, e, 4.5, 42.0, 2 * dx, e2, S.SUB_HS_FACTOR * h_s, h_s,
                             (40.0, 40.0), S.SPREAD_T_END)
                 for dx, e, e2 in zip(S.PAPER_DXS, fine, coarse, strict=True))


def _row(label: str, n_sec: int, n_stop: int = 0, islands: int = 1, alive: bool = True,
         height: float = 5.3, t_first: float = 214.0) -> dict:
    """A run's counts to its horizon; each secondary avalanche a track of prominence
    ``height`` (flowing 0.05 above the flow around it) beside a primary thickened by 17 over
    the same frames, the first seen at ``t_first``."""
    tracks = [{"kind": "secondary", "prominence_max": height, "main_thickening": 17.0,
               "a_contrast": 0.05}] * n_sec
    return {"label": label, "dx": 1.0, "frame_dt": 2.0, "avalanche": alive,
            "horizon": {"t": 302.0, "reason": "inflow"},
            "first_secondary_t": t_first if n_sec else None,
            "n_secondary": n_sec, "n_stopped": n_stop, "n_transient": 0,
            "max_islands": islands, "tracks": tracks}


FIG4C = {"t": 180.0, "window": [230.0, 290.0], "kind": "secondary",
         "kind_absolute": "secondary",
         "tracks": [{"kind": "secondary", "kind_absolute": "secondary", "n_frames": 38,
                     "t_first": 106.0, "t_last": 180.0, "x_first": 168.5, "x_last": 245.6,
                     "y_mean": 100.0, "displacement": 77.1, "speed": 1.02,
                     "prominence_max": 5.3, "a_median": 0.36, "a_contrast": 0.05,
                     "by_island_frames": 27}]}
#: the structure the runs of issue 21 found there: a ridge that moves with less flow on it
#: than around it (a secondary avalanche only under the rule before, A > A_TOL)
CARRIED = {**FIG4C, "kind": "island",
           "tracks": [{**FIG4C["tracks"][0], "kind": "island", "a_contrast": -0.15}]}


def _stats(*rows: dict, fig4c: dict = FIG4C, before: tuple[int, int] | None = None
           ) -> C.SecondaryStats:
    live = [r for r in rows if r["avalanche"]]
    b = {} if before is None else {"n_with_secondary": before[0], "n_runs": before[1]}
    return C.SecondaryStats("quick", rows, len(live), sum(r["n_secondary"] > 0 for r in live),
                            sum(r["n_stopped"] > 0 for r in live),
                            sum(r["max_islands"] > 0 for r in live),
                            sum(not r["avalanche"] for r in rows), fig4c, 1.0, b)


SOME = _stats(_row("B", 1), _row("a0 = 2", 1), _row("h0 = 5", 0, islands=0),
              _row("width = 3", 0, alive=False))

#: point B: uphill at every dx, the whole zone moving, under the old criterion no secondary
UP = C.UphillMeasurement(
    dxs=S.PAPER_DXS, kinds=("uphill",) * 3, kinds_5cells=("uphill",) * 3,
    spreads=_spreads(H_S_B, (0.779, 0.80, 0.81), (0.610, 0.779, 0.79)),
    margins_5cells=tuple(5 * dx for dx in S.PAPER_DXS), moving_fractions=(0.99, 0.99, 0.99),
    secondaries=(0, 0, 0), islands=(1, 1, 1), island_area_end=300.0, x_trigger=100.0,
    upper_edge_start=90.1, upper_edge_end=20.0, upper_speed_late=-0.45, t_end=180.0,
    outflow_t=140.0, secondary=SOME, boundary=BOUNDARY, spread_box=BOX)


def test_uphill_secondary_sometimes_confirmed(falsify):
    out = falsify(C.judge_uphill(UP))
    assert out.measured["runs_with_secondary"] == [2, 3]
    assert out.measured["verdict_old_criterion"] == "refined"  # no separate A component
    assert out.measured["fig4c"] == "secondary" and out.measured["secondary_frequency"] == \
        "sometimes"


def test_uphill_secondary_never_refined(falsify):
    none = _stats(_row("B", 0), _row("a0 = 2", 0), fig4c={**FIG4C, "kind": "none",
                                                          "tracks": []})
    out = falsify(C.judge_uphill(replace(UP, secondary=none)))
    assert "not reproduced" in out.note and out.within_tolerance is True


def test_uphill_secondary_always_refined(falsify):
    out = falsify(C.judge_uphill(replace(UP, secondary=_stats(_row("B", 1), _row("a0 = 2", 2)))))
    assert "rule" in out.note


def test_uphill_secondary_not_at_fig4c_refined(falsify):
    stopped = {**FIG4C, "kind": "island", "tracks": [{**FIG4C["tracks"][0], "kind": "island"}]}
    sec = _stats(_row("B", 0, n_stop=1), _row("a0 = 2", 1), fig4c=stopped)
    out = falsify(C.judge_uphill(replace(UP, secondary=sec)))
    assert out.measured["fig4c"] == "island" and out.measured["runs_with_secondary"] == [1, 2]


def test_uphill_fig4c_ridge_carried_by_the_flow_refined(falsify):
    """Fig. 4(c)'s ridge moves but flows less than the layer around it (issue 21's rule); with
    the rule before (A > A_TOL, to t = 180; 8 of 10 runs) the same measurement confirmed."""
    sec = _stats(_row("B", 0, n_stop=1), _row("width = 3", 1, t_first=264.0),
                 _row("h0 = 5", 0, n_stop=0), fig4c=CARRIED, before=(2, 3))
    out = falsify(C.judge_uphill(replace(UP, secondary=sec)))
    assert out.measured["verdict_before_issue21"] == "confirmed"
    assert "carried by the flow" in out.holds and "1 of 3" in out.holds
    assert "first at t = 264" in out.holds


def test_uphill_secondary_as_high_as_the_primary_refined(falsify):
    """A 'secondary' ridge standing above the primary's thickening: not 'small' (judged since
    issue 21)."""
    sec = _stats(_row("B", 1, height=20.0), _row("a0 = 2", 0))
    out = falsify(C.judge_uphill(replace(UP, secondary=sec)))
    assert sec.size_ratio == pytest.approx(20.0 / 17.0) and "NOT small" in out.note


def test_uphill_zone_partly_at_rest_refined(falsify):
    out = falsify(C.judge_uphill(replace(UP, moving_fractions=(0.99, 0.7, 0.99))))
    assert out.within_tolerance is False and out.error == pytest.approx(0.3)


def test_uphill_downhill_only_refuted(falsify):
    falsify(C.judge_uphill(replace(UP, kinds=("uphill", "triangular", "triangular"))))


def test_old_criterion_would_confirm_with_a_separate_component():
    out = C.judge_uphill(replace(UP, secondaries=(0, 2, 1)))
    assert out.measured["verdict_old_criterion"] == "confirmed"
