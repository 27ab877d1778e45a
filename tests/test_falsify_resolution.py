"""Falsifiers of ``avalanche-resolution`` (verification/claims/resolution.py): stand-in
resolution studies (no run) drive the judgement to every verdict. The base stand-in has every
quantity converging at second order with the same type at every spacing; each test changes
what another outcome of the runs would change."""

from __future__ import annotations

from dataclasses import replace

from numerics.support import extrapolate
from verification.claims import resolution as C
from verification.studies import resolution as RS

DXS = (1.0, 0.5, 1 / 3)
BASE = {"front_x": 340.0, "front_speed": 1.9, "front_height": 15.5, "trace_depth": 1.14,
        "upper_x": 241.0, "psi": 13.4}


def _table(point: str, law=lambda q, dx: q * (1 + 0.01 * dx**2), kinds=None,
           dxs=DXS, dim="2D", beta=0.25) -> RS.Table:
    values = {q: [law(v, dx) for dx in dxs] for q, v in BASE.items()}
    limits = {q: extrapolate(dxs, v).as_dict() if len(dxs) >= 3 else None
              for q, v in values.items()}
    kind = "triangular" if point == "A" else "uphill"
    return RS.Table(point, beta, dim, dxs, tuple(kinds or [kind] * len(dxs)), values, limits,
                    tuple(1.2 + 1.0 / dx for dx in dxs), (0.0, 1.0), "quick")


def _study(**kw) -> RS.ResolutionStudy:
    tabs = []
    for pt in RS.POINTS:
        tabs.append(_table(pt, **kw.get(pt, {})))
        tabs.append(_table(pt, dim="1D", dxs=(1.0, 0.5, 0.25, 0.125)))
        tabs.append(_table(pt, beta=0.0, dxs=(1.0, 0.5)))
    return RS.ResolutionStudy(tuple(tabs), "quick")


def _judge(st: RS.ResolutionStudy):
    return C.judge_resolution(C.facts_of(st))


def test_everything_converges_confirmed(falsify):
    out = falsify(_judge(_study()))
    assert out.measured["resolved"] == out.measured["judged"] == 11


def test_front_without_a_limit_refined(falsify):
    """The front's place and speed at order 0.36 (what the review measured for the front
    position): the trace and the front's height converge."""
    def law(q, dx):
        return q * (1 - 0.12 * dx**0.36)

    slow = {"A": {"law": law}, "B": {"law": law}}
    st = _study(**slow)
    tabs = []
    for t in st.tables:  # only the front quantities drift; the others stay converged
        if t.dim == "2D" and t.beta != 0:
            good = _table(t.point)
            vals = {q: (t.values[q] if q in ("front_x", "front_speed") else good.values[q])
                    for q in t.values}
            t = replace(t, values=vals, limits={q: extrapolate(t.dxs, v).as_dict()
                                                for q, v in vals.items()})
        tabs.append(t)
    out = falsify(_judge(replace(st, tables=tuple(tabs))))
    assert sorted(out.measured["not_resolved"]) == sorted(
        f"{p} {q}" for p in "AB" for q in ("front_x", "front_speed"))


def test_type_changes_with_dx_refuted(falsify):
    st = _study(B={"kinds": ["uphill", "uphill", "triangular"]})
    out = falsify(_judge(st))
    assert out.measured["same_type"] == {"A": True, "B": False}


def test_nothing_converges_refuted(falsify):
    """Every quantity grows like log(1/dx): no limit."""
    import math

    def law(q, dx):
        return q * (1.0 + 0.3 * math.log(1.0 / dx))

    out = falsify(_judge(_study(A={"law": law}, B={"law": law})))
    assert out.measured["resolved"] == 0


def test_noise_about_a_value_is_resolved(falsify):
    """Values that wobble within 1 % (no order: differences of both signs) are resolved."""
    def law(q, dx):
        return q * (1 + 0.005 * (1 if dx in (1.0, 1 / 3) else -1))

    out = falsify(_judge(_study(A={"law": law}, B={"law": law})))
    assert out.measured["resolved"] == 11
    assert all(r["spread"] <= C.FLAT_REL for r in out.evidence["rows"])


def test_the_criteria_on_one_quantity():
    """resolved() by hand: a second-order quantity 0.4 % off at dx = 1/3 is resolved, one at
    order 0.36 is not whatever its error, an undefined one is not."""
    t = _table("A")
    r = C.resolved("A", "front_x", t, 1 / 3)
    assert r.resolved and abs(r.order - 2.0) < 1e-6 and r.error_at_paper < 0.002
    slow = _table("A", law=lambda q, dx: q * (1 - 0.12 * dx**0.36))
    assert not C.resolved("A", "front_x", slow, 1 / 3).resolved
    none = replace(t, values={**t.values, "psi": [13.5, None, 13.4]})  # undefined at a dx
    assert not C.resolved("A", "psi", none, 1 / 3).resolved


def test_convergence_text_reads_order_flat_or_not_converging():
    """The sentence other avalanche claims use: every branch of the rules, on stand-ins."""
    from verification.claims.resolution import convergence_text

    dxs = (1.0, 0.5, 1 / 3)
    assert "converges (order" in convergence_text("q", dxs, (1.0, 1.5, 1.667))
    assert "flat within" in convergence_text("q", dxs, (13.51, 13.64, 13.36))
    assert "not shown to converge" in convergence_text("q", dxs, (305.3, 330.4, 342.8))
    assert "undefined" in convergence_text("q", dxs, (1.0, None, 2.0))


def test_the_note_prints_every_table():
    note = _judge(_study()).note
    assert "**2D A, beta = 0.25** (quick variant)" in note and "**2D B, beta = 0**" in note
    assert "| front_x | 343.4 | 340.8 | 340.4 | 2.00 | 340 | 0.38 |" in note  # order 2 built in
    assert "| front_x | 343.4 | 340.8 | - | - | - |" in note  # two spacings: no limit
    assert "| type | triangular | triangular | triangular | | | |" in note
