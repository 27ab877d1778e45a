"""Falsifiers of the slab check of amplitude-equation (verification/claims/sim_slab.py):
stand-in measurements (no slab is run) drive its judgement to every verdict its logic
allows."""

from __future__ import annotations

from dataclasses import replace

import pytest

from verification.claims import sim_slab as ss

V_AE = {ss.ALPHA_SPREAD: 0.139, ss.ALPHA_SHRINK: -0.163}  # v_AE / b at the two alphas


def _row(d: float, alpha: float, dev_coef: float = 1e-3, power: float = 2.0,
         err: float = 1e-7, v_slab: float | None = None, energy: float = 0.0) -> dict:
    """A case whose AE deviation in AE units is dev_coef (2 - delta)^power."""
    b = 8 * (2 - d) / (3 * 3.141592653589793)
    v_star = b / (2 * 0.75) ** 0.5
    v_ae = V_AE[alpha] * b
    v = v_ae + dev_coef * (2 - d) ** power * v_star if v_slab is None else v_slab
    return {"delta": d, "alpha": alpha, "v_AE": v_ae, "v_slab": v, "error": err,
            "energy_vs_fit": energy, "Delta": (v - v_ae) / v_star,
            "Delta_error": err / v_star, "rel_deviation": (v - v_ae) / abs(v_ae)}


def _rows(**kw) -> tuple:
    return tuple(_row(d, a, **kw) for d in ss.DELTAS for a in (ss.ALPHA_SPREAD,
                                                               ss.ALPHA_SHRINK))


#: today-like: deviations ~1e-3 (2 - delta)^2, resolved, the design orders observed
TODAY = ss.SlabMeasurement(
    rows=_rows(), orders={"central x": (2.0, 2.02), "compact x": (4.0, 4.05)}, study={},
    maxwell=({"delta": 1.6, "rel_deviation": 1.3e-6, "alpha_M_exact": 0.2222,
              "alpha_M_AE": 2 / 9},))


def test_slab_today_confirmed(falsify):
    out = falsify(ss.judge_slab_fronts(TODAY))
    assert "4 of 4 with the AE's sign" in out.note
    assert out.measured["exponent alpha=0.2"] == pytest.approx(2.0, abs=1e-6)


def test_slab_deviation_flat_toward_two_refined(falsify):
    falsify(ss.judge_slab_fronts(replace(TODAY, rows=_rows(power=0.0))))


def test_slab_deviation_first_order_refined(falsify):
    # decreasing toward delta = 2, but only like (2 - delta)^1
    out = falsify(ss.judge_slab_fronts(replace(TODAY, rows=_rows(power=1.0))))
    assert out.measured["exponent alpha=0.24"] == pytest.approx(1.0, abs=1e-6)


def test_slab_region_spreads_where_ae_shrinks_refuted(falsify):
    rows = list(TODAY.rows)
    i = next(k for k, r in enumerate(rows) if r["alpha"] == ss.ALPHA_SHRINK)
    rows[i] = _row(rows[i]["delta"], ss.ALPHA_SHRINK, v_slab=0.01)
    falsify(ss.judge_slab_fronts(replace(TODAY, rows=tuple(rows))))


def test_slab_region_stands_where_ae_moves_refuted(falsify):
    rows = list(TODAY.rows)
    rows[0] = _row(rows[0]["delta"], rows[0]["alpha"], v_slab=5e-8)  # within its error of 0
    falsify(ss.judge_slab_fronts(replace(TODAY, rows=tuple(rows))))


def test_slab_direction_unresolvable_open(falsify):
    # both the AE's and the slab's speed within the error bar of 0: neither can tell
    rows = tuple(dict(r, error=1.0) for r in TODAY.rows)
    falsify(ss.judge_slab_fronts(replace(TODAY, rows=rows)))


def test_slab_orders_missed_open(falsify):
    falsify(ss.judge_slab_fronts(replace(TODAY, orders={"central x": (2.0, 1.5),
                                                        "compact x": (4.0, 4.05)})))


def test_slab_energy_balance_disagrees_open(falsify):
    falsify(ss.judge_slab_fronts(replace(TODAY, rows=_rows(energy=1e-3))))
