"""The sensitivity study of the depth-resolved model's modelling choices
(verification.studies.ah_sensitivity): the tabulation on stand-in traces (no runs)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from numerics.depth.layer import DepthOptions
from verification.studies import ah_reduction as AR
from verification.studies import ah_sensitivity as S
from verification.studies import line1d as L1

H0 = 3.0


def pulse(v: float, t_end: float = 40.0, meta: dict | None = None,
          spike_at: float | None = None) -> L1.Trace1D:
    """A pulse of A with a pile of h running downhill at ``v`` from x = 50, leaving a trough
    h0 - 0.5 at its start; optionally a one-cell spike of h from ``spike_at`` on."""
    t = np.arange(0.0, t_end + 0.5, 1.0)
    x = np.arange(200) + 0.5
    xc = 50.0 + v * t[:, None]
    A = 0.8 * (1 + 0.005 * t[:, None]) * np.exp(-((x - xc) / 6.0) ** 2)
    h = H0 + 2.0 * np.exp(-((x - xc - 3.0) / 4.0) ** 2) - 0.5 * np.exp(-((x - 50.0) / 5.0) ** 2)
    if spike_at is not None:
        h[t >= spike_at, 170] += 3.0
    return L1.Trace1D(t, x, A, h, H0, 1.0, 50.0, 5.0, meta or {})


def test_variants_change_one_choice_each_or_frame_and_surface_together():
    assert S.PRIMARY == DepthOptions(nz=AR.NZ)
    for name, o in S.VARIANTS.items():
        diff = [f.name for f in dataclasses.fields(o)
                if getattr(o, f.name) != getattr(S.PRIMARY, f.name)]
        assert diff == (["frame", "surface"] if "+" in name else [diff[0]]), (name, diff)
    two = {(o.frame, o.surface) for o in [S.PRIMARY, *S.VARIANTS.values()]}
    assert {("layer", "flat"), ("bed", "flat"), ("layer", "normal"), ("bed", "normal")} <= two
    assert {o.frame for o in S.VARIANTS.values()} == {"layer", "bed", "material"}
    assert {o.surface for o in S.VARIANTS.values()} == {"flat", "normal"}


def test_tabulate_measures_the_three_traces_over_the_stopped_variants_window():
    stop = {"t": 30.0, "reason": "stand-in: the stable step fell below 1e-05"}
    ah, prim, var = pulse(2.0), pulse(1.0), pulse(1.5, t_end=30.0, meta={"stopped": stop})
    r = S.tabulate("A", "material", ah, prim, var)
    assert r.t_window == 30.0 and r.t_end == 30.0
    assert r.stopped == stop and r.stopped_primary is None
    assert r.breakdown is None and r.breakdown_primary is None
    assert r.options == S.VARIANTS["material"].as_dict()
    assert (r.kind_ah, r.kind_primary, r.kind_variant) == ("triangular",) * 3
    for key, tr in (("ah", ah), ("primary", prim), ("variant", var)):
        assert getattr(r, key) == AR.quantities(L1.measure(tr.until(30.0)), H0)
    assert r.ah["front_speed"] == pytest.approx(2.0, abs=0.02)
    assert r.primary["front_speed"] == pytest.approx(1.0, abs=0.02)
    assert r.variant["front_speed"] == pytest.approx(1.5, abs=0.02)
    assert r.change["front_speed"] == pytest.approx(0.5, abs=0.03)
    assert r.rel_change["front_speed"] == pytest.approx(0.5, abs=0.03)
    assert r.gap_primary["front_speed"] == pytest.approx(-1.0, abs=0.03)
    assert r.gap_variant["front_speed"] == pytest.approx(-0.5, abs=0.03)
    for k in S.QUANTITIES:  # the option moves the comparison by exactly its change
        assert r.gap_variant[k] - r.gap_primary[k] == pytest.approx(r.change[k], abs=1e-12)
    assert r.primary["trace_deficit"] == pytest.approx(0.5, abs=0.01)  # cells at 50 +- 1/2


def test_a_breakdown_of_the_variant_shortens_the_window_and_is_reported():
    r = S.tabulate("B", "normal", pulse(2.0), pulse(1.0), pulse(1.0, spike_at=20.0))
    assert r.breakdown == 20.0 and r.stopped is None
    assert r.t_window == 19.0
    assert r.change["front_speed"] == pytest.approx(0.0, abs=1e-12)


def test_table_shows_every_quantity_and_the_stop():
    stop = {"t": 30.0, "reason": "stand-in reason"}
    rows = [S.tabulate("A", "material", pulse(2.0), pulse(1.0),
                       pulse(1.5, t_end=30.0, meta={"stopped": stop})),
            S.tabulate("A", "bed", pulse(2.0), pulse(1.0), pulse(1.2))]
    text = S.table(rows)
    for k in S.QUANTITIES:
        assert text.count(f"| {k} |") == 2
    assert "t = 30: stand-in reason" in text and "t <= 30 (run to 30)" in text
    assert "| A | bed | t <= 40 (run to 40) | triangular / triangular / triangular | no | no |" \
        in text


def test_unknown_option_is_refused_before_any_run():
    with pytest.raises(ValueError, match="valid: one of"):
        S.traces("A", "layer")


def test_a_variants_resolution_is_its_change_at_the_other_spacing():
    r = S.tabulate("A", "bed", pulse(2.0), pulse(1.0), pulse(1.5), variant_other=pulse(1.6))
    assert abs(r.variant_resolution["front_speed"] - 0.1) < 0.02
    assert S.tabulate("A", "bed", pulse(2.0), pulse(1.0), pulse(1.5)).variant_resolution == {}
