"""The avalanche figures (Figs. 3-4 of the paper and beside them) and the work-precision
overview: the data behind each figure, on small grids (80 x 40 at dx = 1, t <= 20)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from avalanches.cli import main
from figures import avalanche_snapshots as S
from figures import registry as F
from figures import work_precision as W
from numerics import avalanche as av
from numerics.avalanche import diagnostics as dg
from verification.studies import runs as R

TIMES = (5.0, 10.0, 20.0)


def _small(point: str) -> R.RunSpec:
    make = av.AvalancheParams.point_A if point == "A" else av.AvalancheParams.point_B
    p = make(Lx=80.0, Ly=40.0, nx=80, ny=40)
    return R.RunSpec(f"fig-{point}-small", p, 20.0, TIMES, 5.0)


@pytest.fixture
def specs(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path / "cache"))
    return {"A": _small("A"), "B": _small("B")}


def _images(fig):
    return [im for ax in fig.axes for im in ax.get_images()]


def test_snapshots_are_the_runs_fields_on_one_shared_grey_scale(specs):
    for pt in ("A", "B"):
        d = S.snapshot_data(pt, spec=specs[pt])
        run = R.run(specs[pt])
        assert d["times"] == list(TIMES)
        for t, h in zip(d["times"], d["h"], strict=True):
            np.testing.assert_array_equal(h, run.field(t)[1])  # the run's field at t
        lo = min(float(h.min()) for h in d["h"])
        hi = max(float(h.max()) for h in d["h"])
        assert d["h_range"] == (lo, hi)
        fig = S.draw_snapshots(d)
        ims = _images(fig)
        assert len(ims) == 3
        for im, h in zip(ims, d["h"], strict=True):
            assert im.get_clim() == (lo, hi)             # one scale for all panels
            assert im.get_cmap().name == "gray"           # white = max, black = min
            np.testing.assert_array_equal(im.get_array(), h)
            assert im.get_extent() == [0.0, 80.0, 0.0, 40.0]  # the paper's units
        labels = [ax.get_ylabel() for ax in fig.axes]
        assert "h (dimensionless)" in labels
        assert f"white h = {hi:.2f}" in fig.get_suptitle()


def test_fields_share_one_scale_per_field_and_avalanche(specs):
    d = S.fields_data(specs=specs)
    fig = S.draw_fields(d)
    ims = _images(fig)
    assert len(ims) == 12  # 2 avalanches x 3 times x (A, h)
    for k, pt in enumerate(("A", "B")):
        s = d[pt]
        assert s["A_range"] == (min(float(a.min()) for a in s["A"]),
                                max(float(a.max()) for a in s["A"]))
        block = ims[6 * k: 6 * k + 6]
        for row in range(3):
            a_im, h_im = block[2 * row], block[2 * row + 1]
            assert a_im.get_clim() == s["A_range"] and h_im.get_clim() == s["h_range"]
            assert a_im.get_cmap().name == "cividis"
            np.testing.assert_array_equal(a_im.get_array(), s["A"][row])


def test_trace_fit_is_the_opening_angle_fit_and_the_diagnostic(specs):
    d = S.trace_data(spec=specs["A"], t=20.0)
    run = R.run(specs["A"])
    p = run.spec.params
    A, h = run.field(20.0)
    grid = run.grid()
    tr = dg.trace(h, p.h0, grid)
    np.testing.assert_array_equal(d["mask"], tr.mask)
    ang = dg.opening_angle(dg.trace_edges(h, tr.level, grid, R.trigger_xy(p)[1], mask=tr.mask))
    assert d["fit"] == ang
    row = next(r for r in run.rows if r["t"] == 20.0)
    assert d["fit"].psi_deg == pytest.approx(row["psi_deg"], rel=1e-12)  # as the claims
    fig = S.draw_trace(d)
    ax = fig.axes[0]
    xr = np.array(ang.x_range)
    drawn = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 2
             and np.allclose(ln.get_xdata(), xr)]
    for f in (ang.upper, ang.lower):  # the fitted lines over the fitted x range
        assert any(np.allclose(ln.get_ydata(), f.intercept + f.slope * xr) for ln in drawn)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(f"{ang.psi_deg:.1f} $\\pm$ {ang.psi_se_deg:.1f}" in t for t in legend)


def test_edges_are_the_runs_diagnostic_rows(specs):
    d = S.edges_data(specs=specs)
    for pt in ("A", "B"):
        run = R.run(specs[pt])
        np.testing.assert_array_equal(d[pt]["t"], run.times)
        np.testing.assert_array_equal(d[pt]["upper"], run.column("upper_edge"))
        np.testing.assert_array_equal(d[pt]["lower"], run.column("lower_edge"))
        assert d[pt]["x_trigger"] == 20.0
    # B's upper edge moves uphill past the trigger by more than the margin, A's does not
    assert np.nanmin(d["B"]["upper"]) < d["B"]["x_trigger"] - d["B"]["margin"]
    S.draw_edges(d)


def test_avalanche_figures_write_png_and_pdf(specs, tmp_path, monkeypatch):
    from verification.studies import specs as SP

    monkeypatch.setattr(SP, "paper_spec", lambda point, dx=1 / 3: specs[point])
    names = ["avalanche-A", "avalanche-B", "avalanche-fields", "trace-angle",
             "avalanche-edges"]
    made = F.make(names, tmp_path)
    for n in names:
        assert F.get(n).needs == "A-h runs"
        assert [p.suffix for p in made[n]] == [".png", ".pdf"]
        assert all(p.stat().st_size > 1000 for p in made[n])
    assert F.get("avalanche-A").claims == ("avalanche-triangular", "front-thickening")
    assert "avalanche-uphill" in F.get("avalanche-B").claims


def _study(q: str, orders=((2, "central"), (4, "compact"))) -> dict:
    methods = {}
    for p, name in orders:
        dxs = (0.1, 0.05, 0.025, 0.0125)
        methods[name] = {"design_order": p, "observed_order": float(p),
                         "runs": [{"resolution": dx, "error": 3 * dx**p,
                                   "seconds": 0.01 / dx} for dx in dxs]}
    return {"quantity": q, "reference": "exact", "error_floor": 0.0, "methods": methods}


def _claims(tmp_path):
    entries = [
        {"id": "one", "evidence": {"work_precision": _study("u")}},
        {"id": "none", "evidence": {"runs": []}},
        {"id": "two", "evidence": {"work_precision": [_study("v"), _study("w", ((1, "e"),))]}},
    ]
    (tmp_path / "claims.json").write_text(json.dumps(entries))
    return entries


def test_work_precision_reads_every_study_with_its_orders(tmp_path):
    _claims(tmp_path)
    panels = W.data(tmp_path / "claims.json")
    assert [(p["claim"], p["index"], p["of"]) for p in panels] == [
        ("one", 1, 1), ("two", 1, 2), ("two", 2, 2)]
    m = {x["method"]: x for x in panels[0]["methods"]}
    assert m["central"]["observed_order"] == pytest.approx(2, abs=1e-12)
    assert m["compact"]["observed_order"] == pytest.approx(4, abs=1e-12)
    assert m["compact"]["seconds"] == pytest.approx([0.1, 0.2, 0.4, 0.8])
    fig = W.draw(panels)
    ax = fig.axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "central: design 2, observed 2.00" in legend
    assert "compact: design 4, observed 4.00" in legend
    xs, ys = ax.get_lines()[1].get_data()  # error against run time
    np.testing.assert_allclose(xs, m["compact"]["seconds"])
    np.testing.assert_allclose(ys, m["compact"]["errors"])


def test_work_precision_make_and_missing_report(tmp_path, monkeypatch):
    """Drawing the figure runs no check: without a report it says to run `avalanches verify`
    (make reproduce does, before `avalanches figures`); with one it draws its studies."""
    import verification.registry as reg

    with pytest.raises(FileNotFoundError, match="avalanches verify"):
        W.data(tmp_path / "claims.json")
    monkeypatch.setattr(reg, "run", lambda *a, **k: pytest.fail("a figure ran the checks"))
    with pytest.raises(W.ReportMissingError, match="avalanches verify"):
        F.make(["work-precision"], tmp_path)
    assert main(["figures", "work-precision", "--report", str(tmp_path)]) == 2
    assert not (tmp_path / "figures").exists()
    _claims(tmp_path)
    paths = F.make(["work-precision"], tmp_path)["work-precision"]
    assert [p.name for p in paths] == ["work-precision.png", "work-precision.pdf"]
    assert F.get("work-precision").needs == "report"
