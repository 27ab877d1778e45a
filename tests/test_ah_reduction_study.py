"""verification.studies.ah_reduction on small problems: the depth traces (cache, stop), the
common window, the breakdown detector, the A-h flowing branch and a uniform layer's flux."""

from __future__ import annotations

import math

import numpy as np
import pytest

from numerics.avalanche.params import eq12_coefficients
from numerics.depth.layer import DepthOptions
from verification.studies import ah_reduction as S
from verification.studies import line1d as L1


@pytest.fixture
def small_a(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))
    p = S.point_params("A", dx=1.0)
    import dataclasses

    return dataclasses.replace(p, Lx=200.0, nx=200, Ly=4.0)


def test_depth_trace_is_cached_and_reloads_the_same(small_a):
    a = S.depth_trace(small_a, DepthOptions(nz=8), 20.0, 2.0)
    b = S.depth_trace(small_a, DepthOptions(nz=8), 20.0, 2.0)
    assert np.array_equal(a.h, b.h) and np.array_equal(a.A, b.A)
    assert a.meta["model"] == "depth" and a.meta["stopped"] is None
    assert abs(a.meta["mass_change"]) < 1.0  # inflow-outflow: only what crosses the ends


def test_both_models_agree_on_the_type_of_a_short_run_at_point_a(small_a):
    row = S.compare(small_a, 80.0, "A-small", resolution={})
    assert row.kind_ah == row.kind_depth == "triangular"
    assert row.t_window <= 80.0 and row.ah["front_speed"] > 0 < row.depth["front_speed"]
    # the A-h value's resolution error: its change at the other spacing, always measured
    other = L1.ah_trace(S.point_like(small_a, S.other_dx(small_a)), 80.0, S.EVERY)
    v = S.quantities(L1.measure(other.until(row.t_window)), small_a.h0)["front_speed"]
    assert row.resolution_ah["front_speed"] == abs(v - row.ah["front_speed"]) > 0


def test_breakdown_finds_a_one_cell_spike_and_the_window_ends_before_it():
    x = np.arange(50) + 0.5
    h = np.full((5, 50), 3.0)
    h[3, 20] = 3.0 * (1 + 2 * S.SPIKE_MAX)  # a one-cell spike in frame 3
    h[2, 20] = 3.0 * (1 + 0.5 * S.SPIKE_MAX)  # an overshoot below the limit
    tr = L1.Trace1D(np.arange(5.0), x, np.zeros((5, 50)), h, 3.0, 1.0, 10.0, 5.0)
    assert S.breakdown(tr) == 3.0
    assert S.valid_until(tr) == 2.0
    assert S.spike(h)[2] == pytest.approx(0.5 * S.SPIKE_MAX)


def test_flowing_amplitude_is_the_upper_root_of_eq12():
    c = eq12_coefficients()
    for delta, h in ((1.2, 3.0), (1.07, 5.5)):
        a = S.flowing_amplitude(delta, h)
        lam, b = float(c.lambda_(h, delta)), float(c.quadratic(delta))
        assert abs(lam * a + b * a**2 - c.cubic * a**3) < 1e-12
    assert math.isnan(S.flowing_amplitude(1.2, 1.0))  # below the fold: no flowing branch
    h_f = S.amplitude_fold_depth(1.2)
    assert not math.isnan(S.flowing_amplitude(1.2, h_f * (1 + 1e-9)))
    assert math.isnan(S.flowing_amplitude(1.2, h_f * (1 - 1e-6)))


def test_uniform_rows_at_point_a_match_the_known_one_mode_flux_error(monkeypatch):
    """At delta = 1.2, h = 3 the A-h flux alpha h^3 A+ is a few per cent below the depth
    model's (claim mass-conservation: the one-mode flux errs by 3 % at point A)."""
    monkeypatch.setattr(S, "UNIFORM_DELTAS", (1.2,))
    monkeypatch.setattr(S, "UNIFORM_POINTS", 2)
    rows = S.uniform_rows()
    assert len(rows) == 2
    for r in rows:
        rel = (r["J_ah"] - r["J_depth"]) / r["J_depth"]
        assert -0.1 < rel < 0  # the A-h flux is the smaller, by less than 10 %
        assert r["h_s"] < r["h"] < r["h_c"]


def test_long_wave_rows_are_the_derivatives_of_the_layer_flux(monkeypatch):
    """linear_rows differentiates layer_flux: on a stand-in J = h^3 delta^2 (both models) the
    central differences give c = 3 h^2 delta^2 and D = beta 2 h^3 delta, each within its own
    error estimate (for h^3 exactly the truncation error, step^2 delta^2)."""
    monkeypatch.setattr(S, "layer_flux", lambda model, delta, h, n=0: h**3 * delta**2)
    monkeypatch.setattr(S, "_hs_slope", lambda delta: -2.0)
    layer = {"delta": 1.2, "h": 3.0, "h_s": 2.6, "h_c": 3.6}
    (r,) = S.linear_rows([layer], 0.25)
    for m in ("ah", "depth"):
        assert abs(r[f"c_{m}"] - 3 * 9.0 * 1.44) <= 1.001 * r[f"c_{m}_error"] < 1e-3
        assert abs(r[f"D_{m}"] - 0.25 * 2 * 27.0 * 1.2) <= 1e-9 + r[f"D_{m}_error"] < 1e-3
    assert r["step_h"] == pytest.approx(S.LINEAR_STEP * 0.4)
    assert r["step_delta"] == pytest.approx(r["step_h"] / 2.0)


def test_surface_slopes_find_when_the_surface_steepens():
    t, x = np.arange(5.0), np.arange(10) + 0.5
    h = np.tile(3.0 + 0.5 * x, (5, 1))  # |h_x| = 0.5
    h[3:, 6] += 2.0  # a step from t = 3: |h_x| = 2.5
    tr = L1.Trace1D(t, x, np.zeros_like(h), h, 3.0, 1.0, 5.0, 5.0, {})
    assert S.surface_slopes(tr) == {"max": 2.5, "t_steep": 3.0}
    assert S.surface_slopes(tr.until(2.0))["t_steep"] is None
