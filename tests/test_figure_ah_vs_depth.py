"""The ``ah-vs-depth`` figure drawn from stand-in data (hand-made traces and rows; no run):
its data, its drawing and the files it writes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from figures import ah_vs_depth as FA
from figures import registry as FR
from numerics.support import loads
from verification.studies import ah_reduction as AR
from verification.studies import line1d as L1


def pulse(v: float, h0: float, t_end: float = 40.0) -> L1.Trace1D:
    """A pulse of A with a pile of h running downhill at ``v`` from x = 50."""
    t = np.arange(0.0, t_end + 0.5, 1.0)
    x = np.arange(200) + 0.5
    xc = 50.0 + v * t[:, None]
    A = 0.8 * (1 + 0.005 * t[:, None]) * np.exp(-((x - xc) / 6.0) ** 2)
    h = h0 + 2.0 * np.exp(-((x - xc - 3.0) / 4.0) ** 2) - 0.5 * np.exp(-((x - 50.0) / 5.0) ** 2)
    return L1.Trace1D(t, x, A, h, h0, 1.0, 50.0, 5.0, {})


def line_row(pt: str, delta0: float, kind_depth: str = "triangular",
             speed_depth: float = 1.0) -> AR.Row:
    q = {"front_speed": 2.0 * delta0, "trace_deficit": 1.0, "front_height": 10.0,
         "upper_speed": 0.5}
    d = {**q, "front_speed": speed_depth, "front_height": 8.0}
    return AR.Row(f"{pt}-line", delta0, 3.0, 0.15, 100.0, "triangular", kind_depth, q, d,
                  {k: 0.1 for k in q}, None)


@pytest.fixture
def standin() -> dict:
    points = {"A": (pulse(2.0, 3.0), pulse(1.0, 3.0), 30.0, None),
              "B": (pulse(1.5, 5.5, 20.0), pulse(1.0, 5.5, 20.0), 20.0,
                    {"t": 20.0, "reason": "stand-in"})}
    lines = [line_row("A", 1.2), line_row("A", 1.15, "none", math.nan), line_row("A", 1.25),
             line_row("B", 1.07), line_row("B", 1.05), line_row("B", 1.09)]
    uniform = [{"delta": d, "h": h, "h_s": 2.0, "h_c": 4.0, "J_ah": h**3 * 0.8,
                "J_depth": h**3 * 0.85} for d in (1.2, 1.5) for h in (2.5, 3.0, 3.5)]
    return FA.assemble(points, lines, uniform, {"dx": 1.0, "nz": 16, "variant": "stand-in"})


def test_assemble_takes_the_profiles_inside_the_window_and_sorts_the_lines(standin):
    a = standin["points"]["A"]
    assert np.all(a["profile_t"] <= 30.0) and a["profile_t"][-1] == 30.0
    assert len(a["profile_t"]) == len(FA.PROFILE_FRACTIONS)
    assert a["h_ah"].shape == a["h_depth"].shape == (len(a["profile_t"]), 200)
    k = int(np.flatnonzero(a["profile_t"] == 30.0)[0])
    np.testing.assert_array_equal(a["h_ah"][k], pulse(2.0, 3.0).h[30])
    assert a["kind_ah"] == a["kind_depth"] == "triangular"
    assert math.isnan(a["t_stop"]) and standin["points"]["B"]["t_stop"] == 20.0
    lines = standin["lines"]
    assert list(lines["A"]["delta0"]) == [1.15, 1.2, 1.25]
    assert lines["A"]["kind_depth"] == ["none", "triangular", "triangular"]
    assert math.isnan(lines["A"]["front_speed_depth"][0])
    np.testing.assert_allclose(lines["B"]["front_speed_ah"], [2.1, 2.14, 2.18])
    u = standin["uniform"][1.5]
    np.testing.assert_allclose(u["q"], [0.25, 0.5, 0.75])


def test_profile_times_need_a_common_frame():
    with pytest.raises(ValueError, match="share no frame"):
        FA.profile_times(np.array([0.5, 1.5]), np.array([1.0, 2.0]), 2.0)


def test_draw_marks_the_window_the_stop_and_differing_types(standin):
    fig = FA.draw(standin)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 12
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "A-h triangular, depth none" in texts
    labels = [lab for ax in fig.axes for lab in ax.get_legend_handles_labels()[1]]
    assert "depth run stopped, t = 20" in labels
    assert "beyond the common window (t > 30)" in labels


def test_write_gives_png_pdf_and_the_data(standin, tmp_path):
    paths = FA.write(standin, tmp_path)
    names = sorted(p.relative_to(tmp_path).as_posix() for p in paths)
    assert names == ["data/ah-vs-depth.json", "data/ah-vs-depth.npz",
                     "figures/ah-vs-depth.pdf", "figures/ah-vs-depth.png"]
    assert all(p.stat().st_size > 1000 for p in paths)
    with np.load(tmp_path / "data" / "ah-vs-depth.npz", allow_pickle=False) as z:
        assert set(z.files) == {f"{pt}_{k}" for pt in "AB" for k in FA.POINT_ARRAYS}
        np.testing.assert_array_equal(z["A_h_depth"], standin["points"]["A"]["h_depth"])
    doc = loads((tmp_path / "data" / "ah-vs-depth.json").read_text())
    assert doc["points"]["B"]["t_stop"] == 20.0 and math.isnan(doc["points"]["A"]["t_stop"])
    assert doc["lines"]["A"]["delta0"] == [1.15, 1.2, 1.25]
    assert math.isnan(doc["lines"]["A"]["front_speed_depth"][0])
    assert set(doc["uniform"]) == {"1.2", "1.5"} and doc["meta"]["variant"] == "stand-in"


def test_registered_with_its_claim_and_needs():
    f = FR.get("ah-vs-depth")
    assert f.needs == "depth runs" and f.claims == ("ah-reduction",)
