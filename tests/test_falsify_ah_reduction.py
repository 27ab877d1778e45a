"""Falsifiers of ``ah-reduction`` (verification/claims/ah_reduction.py): stand-in comparisons
(no run) drive the judgement to every verdict. The base stand-in has both models agreeing on
every number and type; each test changes what a different outcome of the runs would change."""

from __future__ import annotations

import math
from dataclasses import replace

from verification.claims import ah_reduction as C

PROBLEMS = ("A", "B", "A-line delta0=1.15", "B-line delta0=1.05")


def _agreeing() -> C.ReductionFacts:
    rows = [{"problem": p, "quantity": q, "ah": v, "depth": v * 1.05, "error": 0.01}
            for p in PROBLEMS for q, v in zip(C.QUANTITIES, (1.0, 1.1, 8.0), strict=True)]
    types = [{"problem": p, "ah": k, "depth": k}
             for p, k in zip(PROBLEMS, ("triangular", "uphill", "triangular", "uphill"),
                             strict=True)]
    th = [{"point": "A", "ah": [0.148, 0.156], "depth": [0.164, 0.172]},
          {"point": "B", "ah": [0.062, 0.070], "depth": [0.062, 0.070]}]
    uni = [{"delta": d, "h": h, "J_ah": j, "J_depth": j * 1.03}
           for d, h, j in ((1.07, 3.2, 25.6), (1.2, 3.0, 21.2), (1.5, 2.15, 4.67))]
    return C.ReductionFacts(rows, types, th, uni)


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


def test_agreement_rule_reads_the_error_and_undefined_values():
    assert C.agrees(1.25, 1.0, 0.05) and not C.agrees(1.26, 1.0, 0.05)
    assert C.agrees(math.nan, math.nan, 0.0) and not C.agrees(1.0, math.nan, 0.0)
    assert C.brackets_agree([0.148, 0.156], [0.164, 0.172])
    assert not C.brackets_agree([0.05, 0.06], [0.164, 0.172])
