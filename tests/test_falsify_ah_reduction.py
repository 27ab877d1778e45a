"""Falsifiers of ``ah-reduction`` (verification/claims/ah_reduction.py): stand-in comparisons
(no run) drive the judgement to every verdict. The base stand-in has both models agreeing on
every number and type; each test changes what a different outcome of the runs would change."""

from __future__ import annotations

import math
from dataclasses import replace

from verification.claims import ah_reduction as C

PROBLEMS = ("A", "B", "A-line delta0=1.15", "B-line delta0=1.05")
#: the quick variant's real mix: two points, two controls at beta = 0, two lines per point
#: (3 quantities each: 24 avalanche rows), 4 x 6 uniform layers and two thresholds
REAL_PROBLEMS = ("A", "B", "A beta=0", "B beta=0", "A-line delta0=1.15",
                 "A-line delta0=1.25", "B-line delta0=1.05", "B-line delta0=1.09")


def _agreeing(problems: tuple[str, ...] = PROBLEMS, n_uniform: int = 3) -> C.ReductionFacts:
    rows = [{"problem": p, "quantity": q, "ah": v, "depth": v * 1.05, "error": 0.01,
             "error_ah": 0.01}
            for p in problems for q, v in zip(C.QUANTITIES, (1.0, 1.1, 8.0), strict=True)]
    types = [{"problem": p, "ah": k, "depth": k}
             for p, k in zip(problems, ("triangular", "uphill") * len(problems), strict=False)]
    th = [{"point": "A", "ah": [0.148, 0.156], "depth": [0.164, 0.172]},
          {"point": "B", "ah": [0.062, 0.070], "depth": [0.062, 0.070]}]
    layers = ((1.07, 3.2, 25.6), (1.2, 3.0, 21.2), (1.5, 2.15, 4.67))
    uni = [{"delta": d, "h": h * (1 + 0.01 * k), "J_ah": j, "J_depth": j * 1.03}
           for k in range(max(1, n_uniform // len(layers))) for d, h, j in layers][:n_uniform]
    lin = [{"delta": u["delta"], "h": u["h"], "c_ah": 3.1, "c_depth": 3.0, "D_ah": -0.5,
            "D_depth": -0.52, **{f"{q}_{m}_error": 1e-6 for q in C.LINEAR
                                 for m in ("ah", "depth")}} for u in uni]
    return C.ReductionFacts(rows, types, th, uni, linear=lin)


def _with_rows(f: C.ReductionFacts, quantity: str, factor: float) -> C.ReductionFacts:
    rows = [{**r, "ah": r["depth"] * factor} if r["quantity"] == quantity else r
            for r in f.rows]
    return replace(f, rows=rows)


def test_everything_agrees_confirmed(falsify):
    out = falsify(C.judge_reduction(_agreeing()))
    assert out.error <= C.AGREE_REL


def test_front_speed_off_refined(falsify):
    """The A-h front runs twice as fast (what the runs show): the rest agrees."""
    out = falsify(C.judge_reduction(_with_rows(_agreeing(), "front_speed", 2.0)))
    assert "front_speed agrees on 0%" in out.note


def test_type_differs_at_a_point_refuted(falsify):
    f = _agreeing()
    types = [{**t, "depth": "none"} if t["problem"] == "A" else t for t in f.types]
    falsify(C.judge_reduction(replace(f, types=types)))


def test_type_differs_on_a_line_refined(falsify):
    """The trigger dies in one model at the end of a line (as at delta0 = 1.15)."""
    f = _agreeing()
    types = [{**t, "depth": "none"} if t["problem"].startswith("A-line") else t
             for t in f.types]
    out = falsify(C.judge_reduction(replace(f, types=types)))
    assert "differs at A-line" in out.note


def test_most_numbers_off_refuted(falsify):
    f = _agreeing()
    for q in C.QUANTITIES:
        f = _with_rows(f, q, 3.0)
    uni = [{**u, "J_ah": 2 * u["J_depth"]} for u in f.uniform]
    falsify(C.judge_reduction(replace(f, uniform=uni)))


def test_real_row_mix_every_avalanche_row_off_refuted(falsify):
    """Every avalanche number off 3x (both models resolved), every static row agreeing, with
    the study's own mix of rows (24 uniform layers): under criteria version 1 this was
    refined (the static rows outvoted the avalanche rows)."""
    f = _agreeing(REAL_PROBLEMS, n_uniform=24)
    assert len(f.uniform) == 24 and len(f.rows) == 24
    for q in C.QUANTITIES:
        f = _with_rows(f, q, 3.0)
    out = falsify(C.judge_reduction(f))
    assert out.measured["static_fraction"] == 1.0 and out.measured["fraction_agree"] == 0.0


def test_unresolved_front_speed_is_not_counted_refined(falsify):
    """The A-h front speed off 2x but changing by 25 % under refinement (what the runs show
    at beta = 0.25): not a disagreement, not an agreement -- reported as not resolved."""
    f = _with_rows(_agreeing(), "front_speed", 2.0)
    rows = [{**r, "error_ah": 0.25 * r["ah"]} if r["quantity"] == "front_speed" else r
            for r in f.rows]
    out = falsify(C.judge_reduction(replace(f, rows=rows)))
    assert out.measured["decided"] == 8 and out.measured["fraction_agree"] == 1.0
    assert "not resolved: not compared" in out.note


def test_agreement_rule_reads_the_error_and_undefined_values():
    assert C.agrees(1.25, 1.0, 0.05) and not C.agrees(1.26, 1.0, 0.05)
    assert C.agrees(math.nan, math.nan, 0.0) and not C.agrees(1.0, math.nan, 0.0)
    assert C.brackets_agree([0.148, 0.156], [0.164, 0.172])
    assert not C.brackets_agree([0.05, 0.06], [0.164, 0.172])
    assert C.resolved(2.0, C.DECIDE_REL * 2.0) and not C.resolved(2.0, 0.21 * 2.0)
    assert C.resolved(math.nan, math.nan) and not C.resolved(2.0, math.nan)


def test_long_waves_off_refined(falsify):
    """The kinematic wave speed of the uniform layers off by half (a static row): it stops the
    confirmation, never refutes the avalanche rows."""
    f = _agreeing()
    lin = [{**u, "c_ah": 0.5 * u["c_depth"]} for u in f.linear]
    out = falsify(C.judge_reduction(replace(f, linear=lin)))
    assert "long-wave c within 20% on 0%" in out.note
