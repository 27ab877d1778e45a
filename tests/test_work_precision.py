"""verification.studies.work_precision: observed orders, JSON round trip; the diagram
(figures.work_precision.plot_entries) and its link in the report."""

import math

import pytest

from figures.work_precision import plot_entries
from verification.registry import Entry
from verification.report import write_report
from verification.studies.work_precision import Study


def _study() -> Study:
    st = Study("demo", "u", "exact")
    for dx in (0.1, 0.05, 0.025, 0.0125):
        st.add("second", 2, dx, lambda dx=dx: 3 * dx**2)
        st.add("fourth", 4, dx, lambda dx=dx: 7 * dx**4)
    return st


def test_observed_orders_and_matching():
    st = _study()
    o = st.orders()
    assert o["second"][1] == pytest.approx(2, abs=1e-12)
    assert o["fourth"][1] == pytest.approx(4, abs=1e-12)
    assert st.orders_match(0.2)
    st.methods["second"].design_order = 3  # a wrong design order is caught
    assert not st.orders_match(0.2)


def test_error_floor_excludes_round_off_runs():
    st = Study("demo", "u", "exact", error_floor=1e-14)
    for dx, e in ((0.1, 1e-4), (0.05, 2.5e-5), (0.025, 1e-16)):
        st.add("m", 2, dx, lambda e=e: e)
    assert st.orders()["m"][1] == pytest.approx(2, abs=1e-12)


def test_non_finite_error_is_refused():
    with pytest.raises(RuntimeError, match="non-finite"):
        Study("demo", "u", "exact").add("m", 2, 0.1, lambda: math.nan)


def test_round_trip_and_plot(tmp_path):
    st = _study()
    again = Study.from_json("demo", st.to_json())
    assert again.orders() == st.orders()
    e = Entry("demo", "w", "s", "numeric", "confirmed", None, None, None, None, 0.0, "",
              {"work_precision": st.to_json()})
    (png,) = plot_entries([e], tmp_path)
    assert png.exists() and png.stat().st_size > 1000


def test_report_links_the_plots_its_caller_draws(tmp_path):
    """write_report draws nothing itself; given figures' plot_entries (as ``avalanches verify``
    passes it) index.md shows each study's diagram under its claim."""
    e = Entry("demo", "w", "s", "numeric", "confirmed", None, None, None, None, 0.0, "",
              {"work_precision": [_study().to_json(), _study().to_json()]})
    _, md = write_report([e], tmp_path / "bare")
    assert "work_precision" not in md.read_text()
    assert not (tmp_path / "bare" / "work_precision").exists()
    _, md = write_report([e], tmp_path, plot=plot_entries)
    text = md.read_text()
    for k in (1, 2):
        assert f"![work-precision demo-{k}](work_precision/demo-{k}.png)" in text
        assert (tmp_path / "work_precision" / f"demo-{k}.png").exists()
