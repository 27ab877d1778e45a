"""``avalanches calibrate``, ``theory hs/hc --material`` and ``simulate --material``: the
commands in physical units, and their errors."""

from __future__ import annotations

import json

import pytest

from avalanches.cli import main
from theory import calibration as C
from theory import experiments as E


@pytest.fixture(scope="module")
def beads(tmp_path_factory):
    path = tmp_path_factory.mktemp("m") / "beads.json"
    assert main(["calibrate", "--law", "fp2003-glass", "--eta-at", "25", "3",
                 "--out", str(path)]) == 0
    return path


def test_calibrate_prints_the_fit_with_errors_and_warns_when_it_cannot_follow(beads, capsys):
    out = capsys.readouterr()
    assert main(["calibrate", "--law", "fp2003-glass", "--out", str(beads.with_name("x.json"))
                 ]) == 0
    out = capsys.readouterr()
    d = json.loads(out.out)
    cal = C.fit_hstop(E.law("fp2003-glass"))
    assert d["phi1"] == pytest.approx(cal.material.phi1) and d["phi1_se"] > 0
    assert d["residual_max"] == pytest.approx(cal.max_abs)
    assert "does not follow fp2003-glass" in out.err  # max residual 0.64 > 0.05
    m = C.Material.load(beads)
    assert m.eta is not None and m.tau is None


def test_calibrate_a_users_own_law_and_its_errors(tmp_path, capsys):
    out = tmp_path / "mine.json"
    assert main(["calibrate", "--theta1", "20.9", "--theta2", "32.76", "--L", "1.65",
                 "--d", "0.5mm", "--out", str(out)]) == 0
    mine = C.Material.load(out)
    ref = C.fit_hstop(E.law("fp2003-glass")).material
    assert mine.phi0 == pytest.approx(ref.phi0, rel=1e-6)  # the same law typed in
    assert main(["calibrate", "--theta1", "20.9"]) == 2
    assert "give --law ID or all of" in capsys.readouterr().err
    assert main(["calibrate", "--theta1", "30", "--theta2", "25", "--L", "1.6", "--d",
                 "0.5mm"]) == 2
    assert "need 0 < tan1 < tan2" in capsys.readouterr().err
    assert main(["calibrate", "--law", "sand"]) == 2


def test_theory_answers_in_millimetres(beads, capsys):
    capsys.readouterr()
    assert main(["theory", "hs", "--material", str(beads), "--theta", "24"]) == 0
    d = json.loads(capsys.readouterr().out)
    m = C.Material.load(beads)
    assert d["h_stop_mm"] == pytest.approx(m.h_stop(24.0) * 1e3)
    assert main(["theory", "hc", "--material", str(beads), "--theta", "22"]) == 2
    assert "h_start is finite only above theta" in capsys.readouterr().err
    assert main(["theory", "hs", "--material", str(beads)]) == 2
    assert "--material needs --theta" in capsys.readouterr().err


def test_simulate_in_physical_units(beads, tmp_path, capsys):
    capsys.readouterr()
    out = tmp_path / "run.npz"
    rc = main(["simulate", "--material", str(beads), "--theta", "23.7", "--h", "2.43mm",
               "--alpha", "0.05", "--t-end", "4", "--nx", "40", "--ny", "20", "--Lx", "40",
               "--Ly", "20", "--out", str(out), "--no-progress"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    ph, m = d["physical"], C.Material.load(beads)
    assert ph["h0_mm"] == pytest.approx(2.43)
    assert ph["length_unit_mm"] == pytest.approx(m.length_unit * 1e3)
    tau = 0.05 * m.length_unit / (C.ALPHA_0 * m.velocity_unit(23.7))
    assert ph["t_s"] == [pytest.approx(2 * tau), pytest.approx(4 * tau)]
    assert main(["simulate", "--material", str(beads), "--theta", "23.7", "--h", "2.43mm",
                 "--t-end", "4"]) == 2
    assert "tau is not set" in capsys.readouterr().err
    assert main(["simulate", "--material", str(beads), "--theta", "23.7", "--h", "3",
                 "--alpha", "0.05", "--t-end", "4"]) == 2
    assert "give a length with a unit" in capsys.readouterr().err


def test_parse_length():
    assert C.parse_length("3mm") == pytest.approx(3e-3)
    assert C.parse_length("300um") == pytest.approx(3e-4)
    assert C.parse_length("6d", d=5e-4) == pytest.approx(3e-3)
    with pytest.raises(ValueError, match="needs the material's d"):
        C.parse_length("6d")
    with pytest.raises(ValueError, match="must be positive"):
        C.parse_length("-1mm")
