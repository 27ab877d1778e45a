"""Falsifiers of the claims "Against experiments" (verification/claims/experiments.py): stand-in
measurements (no fit, no run) drive each judge to every verdict its logic allows. The stand-ins
start from what the fits and runs gave and change what another material or model would."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from verification.claims import experiments as C
from verification.studies import experiments as X

LOG_H = tuple(np.log(np.geomspace(1.0, 20.0, 12)).tolist())
#: fp2003's fit today (residuals in log h_stop, thin to thick)
TODAY = (0.642, 0.444, 0.262, 0.100, -0.039, -0.143, -0.214, -0.267, -0.301, -0.309, -0.266,
         0.091)
SE = {"phi0": 0.017, "phi1": 0.020, "ell": 1.36, "theta_half": 0.07, "theta_one": 0.96,
      "beta": 26.0}


def _row(res, law="fp2003-glass", basis=True, form="rational") -> C.ShapeRow:
    return C.ShapeRow(law, basis, form, LOG_H, tuple(res), float(np.sqrt(np.mean(np.square(res)))),
                      0.3826, 0.4203, 2.2, SE, 21.87, 22.80, 26.6, 1.65)


SHAPES = {"model_divergence": "m", "rational_divergence": "r", "exponential_divergence": "e",
          "ratio_rational": "0", "ratio_exponential": "k", "model_large_angle": "l"}


def test_hstop_shape_within_scatter_confirmed(falsify):
    small = 0.03 * np.sin(np.arange(12))
    out = falsify(C.judge_hstop_shape((_row(small), _row(small, "pf2002-glass")), SHAPES))
    assert out.error == pytest.approx(np.abs(small).max())


def test_hstop_shape_half_range_refined(falsify):
    half = (0.3, 0.2, 0.1, 0.06, 0.04, 0.0, -0.02, 0.03, -0.04, 0.01, 0.02, 0.0)
    out = falsify(C.judge_hstop_shape((_row(half), _row(half, "pf2002-glass")), SHAPES))
    assert "h_stop / d = 2.97 .. 20" in out.holds


def test_hstop_shape_todays_fit_refuted(falsify):
    """Today's residuals, and a sensitivity row that fits perfectly cannot rescue them."""
    rows = (_row(TODAY), _row(TODAY, "pf2002-glass"),
            _row([0.0] * 12, "p1999-glass-exp-0.5mm", basis=False, form="exponential"))
    out = falsify(C.judge_hstop_shape(rows, SHAPES))
    assert out.measured["p1999-glass-exp-0.5mm"]["verdict"] == "sensitivity"
    assert "B / sqrt 2" in out.note and out.error == pytest.approx(0.642)


def test_longest_part_counts_half_intervals():
    x = np.arange(5.0)
    assert C.longest_part(x, [True, True, False, True, True]) == (0.375, 0.0, 1.0)
    assert C.longest_part(x, [False] * 5) == (0.0, None, None)
    assert C.longest_part(x, [True] * 5)[0] == pytest.approx(1.0)


# --------------------------------------------------------------------------- hstart
H_START = tuple(np.geomspace(1.0, 20.0, 12).tolist())
SP = X.StartPrediction("pf2002-glass", 22.27, 0.61, 22.2, tuple(np.linspace(27.8, 22.8, 12)),
                       H_START, tuple(1.63 * (np.asarray(H_START) ** 0.4)),
                       (0.49, 0.28, 0.08, -0.11, -0.29, -0.46, -0.62, -0.78, -0.93, -1.07,
                        -1.21, -1.34))


def test_hstart_angle_and_curve_confirmed(falsify):
    out = falsify(C.judge_hstart(replace(SP, log_ratio=(0.02,) * 12)))
    assert out.measured["angle_agrees"] and out.measured["curve"] == "confirmed"


def test_hstart_todays_angle_only_refined(falsify):
    out = falsify(C.judge_hstart(SP))
    assert out.measured["curve"] == "refuted" and "divergence angle" in out.holds


def test_hstart_neither_refuted(falsify):
    """The angle 2 deg off (beyond 2 sigma) and the curve as today."""
    out = falsify(C.judge_hstart(replace(SP, theta_one=24.2)))
    assert out.measured["angle_agrees"] is False and out.error == pytest.approx(2.0)


# --------------------------------------------------------------------------- flow rule
RATIOS = tuple(np.geomspace(1.5, 10.0, 12).tolist())
ANGLES = (21.89, 24.12, 26.35, 28.58)


def _flow(log_ratio) -> X.FlowRule:
    law = tuple(tuple(0.136 * r for r in RATIOS) for _ in ANGLES)
    mod = tuple(tuple(None if v is None else f * math.exp(v) for f, v in zip(a, b, strict=True))
                for a, b in zip(law, log_ratio, strict=True))
    spread = tuple(None if any(row[j] is None for row in mod) else
                   max(row[j] for row in mod) / min(row[j] for row in mod)
                   for j in range(len(RATIOS)))
    return X.FlowRule("fp2003-glass", 0.136, 2.1e-4, {"theta": 25.23, "h_over_hstop": 3.0},
                      ANGLES, RATIOS, law, mod, tuple(map(tuple, log_ratio)), spread)


def test_flow_rule_collapse_confirmed(falsify):
    out = falsify(C.judge_flow_rule(_flow([[0.01] * 12] * 4)))
    assert out.measured["spread_over_theta"] == [pytest.approx(1.0), pytest.approx(1.0)]


def test_flow_rule_part_of_range_refined(falsify):
    row = [0.3, 0.2, 0.1, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02]
    out = falsify(C.judge_flow_rule(_flow([row] * 4)))
    assert out.holds.count("h/h_stop 2.52 .. 10") == 4  # from 1.5 (20/3)^(3/11)


def test_flow_rule_todays_spread_refuted(falsify):
    """Today's log ratios at two angles (no flow below the model's h_stop at the steepest)."""
    steep = [None, None] + [-3.43 + 0.26 * k for k in range(10)]
    out = falsify(C.judge_flow_rule(_flow([[1.8 + 0.17 * k for k in range(12)],
                                           [0.0] * 12, [0.0] * 12, steep])))
    assert out.error == math.inf and out.measured["no_flow_points"] == 2


# --------------------------------------------------------------------------- types
def _point(theta, q, kind, psi=None) -> X.TypePoint:
    return X.TypePoint(theta, q, 1.25, 2.7, 5.9, 5.6, 6.9, 0.05, 26.6, 0.021, kind, psi, 1.0, 0.05)


THETAS = (23.25, 23.70, 24.15)


def test_types_as_observed_confirmed(falsify):
    pts = [_point(t, q, k, psi=5.0 + i if k == "triangular" else None)
           for i, t in enumerate(THETAS)
           for q, k in zip(X.TYPE_Q, ("triangular", "triangular", "uphill"), strict=True)]
    out = falsify(C.judge_types(pts))
    assert out.error == 0.0


def test_types_todays_runs_refined(falsify):
    kinds = {23.25: ("none", "none", "triangular"), 23.70: ("none", "none", "triangular"),
             24.15: ("triangular",) * 3}
    pts = [_point(t, q, k) for t in THETAS for q, k in zip(X.TYPE_Q, kinds[t], strict=True)]
    out = falsify(C.judge_types(pts))
    assert out.measured["a"] == {23.25: False, 23.70: False, 24.15: True}
    assert "uphill nearest h_start at 0 of 3" in out.holds


def test_types_reversed_refuted(falsify):
    pts = [_point(t, q, k) for t in THETAS
           for q, k in zip(X.TYPE_Q, ("uphill", "triangular", "triangular"), strict=True)]
    out = falsify(C.judge_types(pts))
    assert out.measured["c"] == {t: False for t in THETAS}


def test_types_that_change_at_dx_half_judged_there_refined(falsify):
    """As observed at dx = 1, but at dx = 1/2 nothing is uphill: judged on the finer runs."""
    kinds = ("triangular", "triangular", "uphill")
    pts = [_point(t, q, k, psi=5.0 + i if k == "triangular" else None)
           for i, t in enumerate(THETAS) for q, k in zip(X.TYPE_Q, kinds, strict=True)]
    finer = [replace(p, kind="triangular", dx=0.5) for p in pts]
    out = falsify(C.judge_types(pts, {0.5: finer}))
    assert "judged on the finest runs" in out.note and out.variant == "full"
    assert "the same type at 6 of 9 points" in out.note
