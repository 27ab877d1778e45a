"""The avalanches command and the claims registry: ids, report files, error handling."""

import json

import pytest

from avalanches.cli import main
from verification import registry
from verification.report import write_report

REQUIRED_IDS = [
    "stress-limits", "phase-stability", "front-speed", "chute-statics", "neutral-curve",
    "hs-integral", "stationary-unique", "hs-large-delta", "hs-near-half", "hs-empirical-law",
    "stability-diagram", "velocity-profile", "flux", "mean-velocity-scaling",
    "pouliquen-collapse", "deep-chute", "amplitude-equation", "mass-conservation",
    "slope-coupling", "avalanche-triangular", "avalanche-uphill", "front-thickening",
    "opening-angle", "avalanche-type-transition",
]


def test_registry_holds_every_claim_of_the_issue():
    reg = registry.load_all()
    missing = [i for i in REQUIRED_IDS if i not in reg]
    assert not missing
    for c in reg.values():
        assert c.where and c.statement and c.kind in registry.KINDS


def test_unknown_id_is_refused(capsys):
    assert main(["verify", "--only", "no-such-claim", "--report", "unused"]) == 2
    assert "unknown claim id" in capsys.readouterr().err


def test_verify_only_writes_claims_json_and_index(tmp_path, capsys):
    assert main(["verify", "--only", "stress-limits", "--report", str(tmp_path)]) == 0
    entries = json.loads((tmp_path / "claims.json").read_text())
    assert [e["id"] for e in entries] == ["stress-limits"]
    e = entries[0]
    for key in ("id", "where", "statement", "kind", "verdict", "expected", "measured", "error",
                "tolerance", "run_time_s", "note"):
        assert key in e
    assert e["verdict"] == registry.run(["stress-limits"])[0].verdict
    assert "| stress-limits |" in (tmp_path / "index.md").read_text()


def test_a_crashing_check_is_reported_open_not_hidden(tmp_path):
    def boom():
        raise RuntimeError("kaput")

    c = registry.Claim("x-crash", "nowhere", "s", "numeric", check=boom)
    e = registry.run_claim(c)
    assert e.verdict == "open" and "kaput" in e.note
    js, _ = write_report([e], tmp_path)
    assert json.loads(js.read_text())[0]["verdict"] == "open"


def test_outcome_refuses_an_unknown_verdict():
    with pytest.raises(ValueError):
        registry.Outcome("probably")


def test_theory_hs_prints_json(capsys):
    assert main(["theory", "hs", "--delta", "1.2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["h_s"] == pytest.approx(2.6415233886789, rel=1e-12)
    # --digits reads the decimal delta exactly: 25 and 35 digits agree on 24 of them
    assert main(["theory", "hs", "--delta", "0.500001", "--digits", "25"]) == 0
    a = json.loads(capsys.readouterr().out)["h_s"]
    assert main(["theory", "hs", "--delta", "0.500001", "--digits", "35"]) == 0
    b = json.loads(capsys.readouterr().out)["h_s"]
    assert len(a) == 26 and a[:24] == b[:24]
    assert float(a) == pytest.approx(23.0506378462046, rel=1e-13)


def test_theory_hs_bad_delta_says_the_valid_range(capsys):
    assert main(["theory", "hs", "--delta", "0.3"]) == 2
    assert "delta > 1/2" in capsys.readouterr().err


def test_figures_unknown_name_is_refused(capsys):
    assert main(["figures", "no-such-figure", "--report", "unused"]) == 2
    assert "unknown figure" in capsys.readouterr().err


def test_supporting_checks_merge_to_the_least_favourable_verdict():
    ok = registry.Outcome("confirmed", error=1e-9, note="analytic fine")
    bad = registry.Outcome("refuted", error=0.1, note="simulation disagrees")
    none = registry.Outcome("open", note="not run")
    m = registry.merge([("analytic", ok), ("simulation", bad), ("other", none)])
    assert m.verdict == "refuted" and m.error == 0.1
    assert "[simulation] refuted" in m.note
    assert registry.merge([("analytic", ok), ("other", none)]).verdict == "confirmed"
    c = registry.Claim("x-merge", "w", "s", "numeric", check=lambda: ok,
                       support=[("simulation", lambda: bad)])
    assert registry.run_claim(c).verdict == "refuted"
    assert registry.run_claim(c, supports=False).verdict == "confirmed"


def test_simulate_is_wired_and_refuses_bad_parameters(capsys):
    assert main(["simulate", "A", "--h0", "-1", "--no-progress"]) == 2
    assert "positive" in capsys.readouterr().err


def test_refined_claims_say_in_their_row_where_they_hold(tmp_path):
    """Issue 21: the row says whether the statement holds as printed (yes / no / where) apart
    from whether the number is within its tolerance."""
    from verification.report import write_report

    entries = registry.run(["chute-statics", "slope-coupling", "stress-limits"])
    by_id = {e.id: e for e in entries}
    for cid in ("chute-statics", "slope-coupling"):
        assert by_id[cid].verdict == "refined" and by_id[cid].as_printed.startswith("where: ")
    assert by_id["stress-limits"].as_printed == "yes"
    js, md = write_report(entries, tmp_path)
    row = next(ln for ln in md.read_text().splitlines() if ln.startswith("| chute-statics |"))
    assert "where: the plane-parallel direction is the yield direction only" in row
    rows = {e["id"]: e for e in json.loads(js.read_text())}
    assert rows["stress-limits"]["as_printed"] == "yes"
