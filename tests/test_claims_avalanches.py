"""The avalanche claims' measurements on small grids (the full-resolution runs belong to
`make reproduce`); their verdict logic is in tests/test_falsify_avalanches.py."""

from __future__ import annotations

import math

import pytest

from numerics import avalanche as av
from verification.claims import avalanches as C
from verification.studies import runs as R
from verification.studies import specs as S


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))
    # the references' trigger dies by t ~ 45 (checked: t_dead < span), so a span of 60
    # measures the same spreading as the claims' 250 at a quarter of the cost
    monkeypatch.setattr(S, "SPREAD_T_END", 60.0)
    S.spreading.cache_clear()
    yield
    S.spreading.cache_clear()


def _small(point: str, t_end: float) -> R.RunSpec:
    p = S.point_params(point, Lx=80.0, Ly=40.0, nx=80, ny=40)
    return R.RunSpec(f"small-{point}", p, t_end, (), 5.0)


def test_spreading_reference_is_the_same_trigger_below_h_s():
    p = _small("A", 60.0).params
    s = S.spread_spec(p)
    q = s.params
    h_s = av.bistable_band(1.2)[0]
    assert q.h0 == pytest.approx(S.SUB_HS_FACTOR * h_s) and q.h0 < h_s
    assert (q.alpha, q.beta, q.delta0, q.dx, q.dy) == (p.alpha, p.beta, p.delta0, p.dx, p.dy)
    assert (q.trigger.a0, q.trigger.width) == (p.trigger.a0, p.trigger.width)
    assert q.Lx == q.Ly == S.SPREAD_BOX_WIDTHS * p.trigger.width
    coarse = S.spread_spec(p, dx=2 * p.dx).params
    assert coarse.dx == 2 * p.dx and coarse.Lx == q.Lx  # the same box on the 2 dx grid
    # paper spacing 1/3: 120 cells of 1/3 and 60 of 2/3 fill the same 40-wide box
    p3 = S.paper_spec("A").params
    assert S.spread_spec(p3).params.nx == 120 and S.spread_spec(p3, dx=2 * p3.dx).params.nx == 60


def test_spreading_edge_at_t0_is_the_trigger_contour():
    """At t = 0 the upper edge is the A = A_TOL contour of a0 exp(-r^2 / w^2) (hand-derived):
    along the row nearest the centre (dy / 2 off it) x0 - sqrt(w^2 ln(a0 / tol) - dy^2 / 4);
    the edge interpolates linearly between cell centres (error <= dx^2 |m''| / (8 |m'|)
    ~ 0.09 at dx = 1)."""
    p = _small("A", 60.0).params
    run = R.run(S.spread_spec(p))
    q = run.spec.params
    w, tol = q.trigger.width, R.A_TOL
    x0 = 0.5 * q.Lx
    expected = x0 - math.sqrt(w**2 * math.log(q.trigger.a0 / tol) - (0.5 * q.dy) ** 2)
    assert run.rows[0]["upper_edge"] == pytest.approx(expected, abs=0.1)


def test_spreading_dies_below_h_s_and_ignores_the_box():
    p = _small("A", 60.0).params
    s = S.spreading(p)
    assert 0 < s.t_dead < s.span  # the trigger decays: no avalanche below h_s
    assert 0 < s.excursion < 0.25 * p.trigger.width  # spreads a little, then retreats
    # converging: the dx = 1 value is closer to dx = 1/2's than dx = 2's is to dx = 1's
    half = S.spreading(S.point_params("A", Lx=80.0, Ly=40.0, nx=160, ny=80))
    assert abs(half.excursion - s.excursion) < s.resolution_error
    box = S.spread_boundary(p)
    assert box["difference"] < 1e-4 < box["resolution_error"]
    assert box["box_large"][0] == S.SPREAD_BOX_CHECK * box["box"][0]


def test_point_B_small_run_is_uphill_and_flows_everywhere():
    m = S.measure(R.run(_small("B", 30.0)))
    assert m["kind"] == "uphill", m["reason"]
    assert m["upper_edge_end"] < m["x_trigger"] - 5.0 and m["uphill_excursion"] > 5.0
    assert m["kind_5cells"] == m["kind_width"] == "uphill"
    assert m["moving_fraction"] >= C.MOVING_UPHILL
    assert m["front_thickness"] > 1.0  # the pile-up at the front
    assert m["mass_budget_error"] < 1e-12


def test_point_A_small_run_moves_downhill_but_first_grows_beyond_the_spreading():
    """Point A's upper edge ends downhill (type triangular under every margin), but early on
    it moves uphill further than the same trigger spreads below h_s."""
    run = R.run(_small("A", 60.0))
    m = S.measure(run)
    assert m["kind"] == m["kind_5cells"] == m["kind_width"] == "triangular", m["reason"]
    assert m["margin"] == pytest.approx(S.margin_of(run.spec.params))
    assert m["margin"] < m["uphill_excursion"] < m["margin_5cells"]
    assert m["uphill_excursion_t"] <= 10.0
    assert m["front_thickness_min_after_10"] > 0
    # the front has not run TRAVEL = 200 in this domain: no psi at that travel
    assert S.psi_at_travel(run)["psi_deg"] is None
    assert S.psi_at_travel(run, travel=5.0)["t"] is not None


def test_sweep_rejects_unknown_kind():
    with pytest.raises(ValueError, match="sweep kind"):
        S.sweep("alpha")


def test_sweep_spec_names_and_band():
    s = S.sweep_spec(1.2, 3.0)
    assert s.params.nx == 400 and s.params.ny == 200 and s.params.alpha == S.ALPHA
    w = S.sweep_spec(1.2, 3.0, trigger=S.LARGE_TRIGGER)
    assert w.name.endswith("-w15") and w.key() != s.key()
    h_s, h_c = av.bistable_band(1.2)
    assert h_s < 3.0 < h_c and math.isfinite(h_c)
    assert set(S.SWEEP_DELTAS) == set(S.SWEEP_DELTAS_REGULAR) | set(S.SWEEP_DELTAS_ADDED)


def test_delta_band_ends_are_h_s_and_h_c():
    lo, hi = C.delta_band(3.0)
    assert hi == pytest.approx(1.0 + math.pi**2 / 36.0, rel=1e-9)  # h_c = pi / (2 sqrt(d - 1))
    assert av.bistable_band(lo)[0] == pytest.approx(3.0, rel=1e-8)


def test_margins_of_the_history():
    p = S.paper_spec("A").params
    assert S.margin_5cells(p) == pytest.approx(5 / 3)
    assert S.margin_width(p) == 5.0
    assert S.margin_width(S.sweep_spec(1.2, 3.0, trigger=S.LARGE_TRIGGER).params) == 15.0
