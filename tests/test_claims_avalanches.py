"""The avalanche claims' measurements and verdict logic, on small grids and synthetic sweeps
(the full-resolution runs belong to `make reproduce`)."""

from __future__ import annotations

import math

import pytest

from numerics import avalanche as av
from verification import avalanche_runs as R
from verification.claims import avalanches as C


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))


def _small(point: str, t_end: float) -> R.CachedRun:
    p = C._point(point, Lx=80.0, Ly=40.0, nx=80, ny=40)
    return R.run(R.RunSpec(f"small-{point}", p, t_end, (), 5.0))


def test_point_B_small_run_is_uphill_and_flows_everywhere():
    m = C.measure(_small("B", 30.0))
    assert m["kind"] == "uphill", m["reason"]
    assert m["upper_edge_end"] < m["x_trigger"] - 5.0 and m["uphill_excursion"] > 5.0
    assert m["moving_fraction"] >= C.MOVING_UPHILL
    assert m["front_thickness"] > 1.0  # the pile-up at the front
    assert m["mass_budget_error"] < 1e-12


def test_point_A_small_run_moves_downhill_only():
    run = _small("A", 60.0)
    m = C.measure(run)
    assert m["kind"] == "triangular", m["reason"]
    assert m["uphill_excursion"] < 5.0 * run.spec.params.dx  # never uphill of the trigger
    assert m["front_thickness_min_after_10"] > 0
    # the front has not run TRAVEL = 200 in this domain: no psi at that travel
    assert C.psi_at_travel(run)["psi_deg"] is None
    assert C.psi_at_travel(run, travel=5.0)["t"] is not None


def _row(pos: float, kind: str, key: float) -> dict:
    return {"band_position": pos, "kind": kind, "delta0": key, "h0": key,
            "trigger_width": 5.0}


@pytest.mark.parametrize("b_sweep,verdict", [
    ([("triangular", 0.4), ("uphill", 0.9)], "confirmed"),
    ([("triangular", 0.4), ("triangular", 0.9)], "refined"),
    ([("uphill", 0.4), ("triangular", 0.9)], "refuted"),
])
def test_type_transition_verdicts(monkeypatch, b_sweep, verdict):
    """(i) triangular nearest h_s and (ii) uphill further up, in every sweep -> confirmed;
    uphill missing from some sweeps -> refined; uphill nearer h_s -> refuted."""
    good = [_row(0.1, "none", 1.0), _row(0.4, "triangular", 1.1), _row(0.9, "uphill", 1.2)]
    other = [_row(p, k, 1.0 + p) for k, p in b_sweep]
    monkeypatch.setattr(C, "sweep", lambda kind: other if kind == "h0-B" else good)
    out = C.check_type_transition()
    assert out.verdict == verdict, out.note


def test_sweep_rejects_unknown_kind():
    with pytest.raises(ValueError, match="sweep kind"):
        C.sweep("alpha")


def test_sweep_spec_names_and_band():
    s = C.sweep_spec(1.2, 3.0)
    assert s.params.nx == 400 and s.params.ny == 200 and s.params.alpha == C.ALPHA
    w = C.sweep_spec(1.2, 3.0, trigger=C.LARGE_TRIGGER)
    assert w.name.endswith("-w15") and w.key() != s.key()
    h_s, h_c = av.bistable_band(1.2)
    assert h_s < 3.0 < h_c and math.isfinite(h_c)


def test_delta_band_ends_are_h_s_and_h_c():
    lo, hi = C.delta_band(3.0)
    assert hi == pytest.approx(1.0 + math.pi**2 / 36.0, rel=1e-9)  # h_c = pi / (2 sqrt(d - 1))
    assert av.bistable_band(lo)[0] == pytest.approx(3.0, rel=1e-8)


def _sweep_row(delta0: float, psi: float, curvature: float) -> dict:
    return {"delta0": delta0, "kind": "triangular", "trigger_width": 5.0,
            "psi_travel_deg": psi, "psi_travel_curvature_deg": curvature}


@pytest.mark.parametrize("curvature,verdict", [(1.0, "refined"), (40.0, "refuted")])
def test_opening_angle_needs_a_straight_edged_trace(monkeypatch, curvature, verdict):
    """With straight edges somewhere the dependence is measured (refined: the inset's values
    are not in the paper); with curved edges everywhere no opening angle exists (refuted)."""
    rows = [_sweep_row(1.2, 13.0, curvature), _sweep_row(1.22, 22.0, curvature)]
    monkeypatch.setattr(C, "sweep", lambda kind: [dict(r) for r in rows])
    monkeypatch.setattr(C, "paper_runs", lambda point: [None, None])
    monkeypatch.setattr(C, "measure", lambda run: {"psi_travel_deg": 13.0, "dx": 1.0})
    out = C.check_opening_angle()
    assert out.verdict == verdict, out.note
    assert "1.064 < delta0 < 1.274" in out.note


def _run_measure(kind: str, **kw) -> dict:
    m = {"kind": kind, "uphill_excursion": 0.0, "dx": 1.0, "straight_edges": True,
         "trace_active_fraction": 0.1, "h_min": 2.0, "moving_fraction": 0.99,
         "max_secondary": 0, "max_islands": 1, "island_area_end": 10.0, "upper_edge_end": 10.0,
         "upper_edge_start": 90.0, "upper_speed_late": -0.4, "psi_travel_t": 180.0,
         "psi_travel_deg": 13.0, "psi_travel_curvature_deg": 1.0, "x_trigger": 100.0,
         "outflow_t": None}
    m.update(kw)
    return m


@pytest.mark.parametrize("check,good,bad", [
    ("check_triangular", "triangular", "uphill"), ("check_uphill", "uphill", "triangular")])
def test_avalanche_type_checks_can_refute(monkeypatch, check, good, bad):
    """The wrong type at some resolution refutes the claim; the right one does not."""
    monkeypatch.setattr(C, "paper_runs", lambda point: [None, None])
    monkeypatch.setattr(C, "_boundary", lambda point: {"first_difference_t": None, "dx": 1.0,
                                                       "long_domain": [600.0, 200.0]})
    monkeypatch.setattr(C, "convergence_evidence", lambda: {
        "work_precision": [], "note": "", "orders": {
            f"point A, t = {t}, {f}": {"if-ssprk2": 2.0} for t in ("0.5", "1", "3")
            for f in ("h", "A")}})
    for kind, refuted in ((good, False), (bad, True)):
        monkeypatch.setattr(C, "measure", lambda run, kind=kind: _run_measure(kind))
        out = getattr(C, check)()
        assert (out.verdict == "refuted") is refuted, out.note
