"""numerics.support: atomic writes, the JSON non-finite rule, progress bars, order fits."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from numerics import support as S

# --------------------------------------------------------------------------- atomic writes


def test_atomic_write_text_json_savez_write_whole_files_with_usual_mode(tmp_path):
    t = S.atomic_write_text(tmp_path / "sub" / "a.txt", "héllo\n")
    j = S.atomic_write_json(tmp_path / "b.json", {"x": [1, 2.5]}, indent=1)
    z = S.atomic_savez(tmp_path / "c.npz", u=np.arange(3.0))
    assert t.read_text(encoding="utf-8") == "héllo\n"
    assert json.loads(j.read_text()) == {"x": [1, 2.5]} and j.read_text().endswith("\n")
    with np.load(z) as f:
        np.testing.assert_array_equal(f["u"], [0.0, 1.0, 2.0])
    for p in (t, j, z):
        assert p.stat().st_mode & 0o777 == 0o666 & ~S.umask()  # not mkstemp's 0600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.json", "c.npz", "sub"]


@pytest.mark.parametrize("exc", [OSError("disk full"), KeyboardInterrupt()])
def test_failed_write_keeps_old_file_and_leaves_no_temp_file(tmp_path, exc):
    path = S.atomic_write_text(tmp_path / "f.txt", "old")
    with pytest.raises(type(exc)), S.atomic_open(path, "w") as fh:
        fh.write("half a new fi")
        fh.flush()
        raise exc
    assert path.read_text() == "old"  # never half a file
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]  # temp file removed


def test_failed_first_write_creates_nothing(tmp_path):
    with pytest.raises(ValueError), S.atomic_open(tmp_path / "new.bin", "wb") as fh:
        fh.write(b"\0" * 10)
        raise ValueError("boom")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="mode"), S.atomic_open(tmp_path / "x", "a"):
        pass


def test_a_reader_sees_old_or_new_never_a_partial_file(tmp_path):
    path = S.atomic_write_text(tmp_path / "f.txt", "old")
    with S.atomic_open(path, "w") as fh:
        fh.write("new")
        fh.flush()
        assert path.read_text() == "old"  # until the block ends
    assert path.read_text() == "new"


# --------------------------------------------------------------------------- JSON


@dataclasses.dataclass
class _Rec:
    a: float
    b: tuple


def test_nonfinite_floats_are_the_strings_inf_minus_inf_nan_everywhere():
    import mpmath

    obj = {"f": math.inf, "g": -math.inf, "n": math.nan, "np": np.float64("nan"),
           "arr": np.array([1.0, np.inf, -np.inf]), "mp": mpmath.mpf("-inf"),
           "rec": _Rec(np.inf, (np.float32(2.0), None, True)), 3: Path("a/b"),
           "i": np.int64(7), "s": "x"}
    out = S.jsonable(obj)
    assert out == {"f": "inf", "g": "-inf", "n": "nan", "np": "nan", "arr": [1.0, "inf", "-inf"],
                   "mp": "-inf", "rec": {"a": "inf", "b": [2.0, None, True]}, "3": "a/b",
                   "i": 7, "s": "x"}
    assert type(out["i"]) is int
    text = S.dumps(obj, sort_keys=True)
    assert "NaN" not in text and "Infinity" not in text  # strict JSON
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict token {c}"))


def test_nonfinite_rule_round_trips():
    data = {"x": [1.5, math.inf, -math.inf, math.nan], "y": {"z": math.nan, "w": "word"},
            "t": None}
    back = S.loads(S.dumps(data))
    assert back["x"][:3] == [1.5, math.inf, -math.inf] and math.isnan(back["x"][3])
    assert math.isnan(back["y"]["z"]) and back["y"]["w"] == "word" and back["t"] is None
    # numpy parses the strings too (the run cache's columns)
    col = np.array(json.loads(S.dumps([math.nan, math.inf, 2.0])), dtype=float)
    assert np.isnan(col[0]) and col[1] == np.inf and col[2] == 2.0


def test_registry_and_snapshot_metadata_follow_the_same_rule(tmp_path):
    from numerics.avalanche import io as aio
    from verification.registry import Entry

    e = Entry("c", "where", "stmt", "numeric", "open", math.inf, np.float64("nan"), None,
              math.inf, 0.0, "", {"e": np.array([np.nan])})
    js = e.to_json()
    assert (js["expected"], js["measured"], js["tolerance"]) == ("inf", "nan", "inf")
    assert js["evidence"] == {"e": ["nan"]}
    meta = aio.run_metadata({"nx": 2}, "v", stats={"dt_min": np.float64(np.inf)})
    assert meta["stats"]["dt_min"] == "inf"


# --------------------------------------------------------------------------- progress


def test_disabled_progress_bar_is_silent_and_needs_no_tqdm(capsys):
    for enabled in (False, None):  # None: only on a terminal (pytest captures stderr)
        with S.progress_bar(0.0, 10.0, desc="run", enabled=enabled) as bar:
            bar.update(2.5)
        bar.close()
    assert capsys.readouterr() == ("", "")


def test_enabled_progress_bar_counts_simulated_time():
    bar = S.progress_bar(2.0, 10.0, desc="run", enabled=True)
    bar.update(3.0)
    assert bar.n == pytest.approx(5.0) and bar.total == 10.0
    assert "t 5.00/10.00" in str(bar)
    bar.close()


# --------------------------------------------------------------------------- orders


@pytest.mark.parametrize("p", [1.0, 2.0, 4.0, 0.5])
def test_order_fits_recover_p_of_err_C_dx_p(p):
    dx = [0.4, 0.2, 0.1, 0.05]
    err = [3.7 * d**p for d in dx]
    assert S.loglog_slope(dx, err) == pytest.approx(p, rel=1e-12)
    assert S.observed_order(dx, err) == pytest.approx(p, rel=1e-12)
    assert S.pairwise_orders(dx, err) == pytest.approx((p, p, p), rel=1e-12)


def test_observed_order_drops_errors_at_the_floor():
    dx = [0.4, 0.2, 0.1, 0.05]
    err = [0.4**2, 0.2**2, 1e-14, 0.0]  # the last two at round-off / exact
    assert S.observed_order(dx, err, floor=1e-12) == pytest.approx(2.0)
    assert math.isnan(S.observed_order(dx, err, floor=0.1))  # fewer than two points


def test_corrected_and_three_point_orders():
    dxs = [1.0, 0.5, 0.25]
    errs = [3.0 * (d**2 - 0.125**2) for d in dxs]
    assert S.corrected_order(dxs, errs, 0.125) == pytest.approx(2.0, abs=1e-3)
    assert S.loglog_slope(dxs, errs) > 2.05  # the plain slope is too high
    d3 = (1.0, 0.5, 1 / 3)
    for p in (1.0, 2.0):
        q = tuple(3.0 + 0.7 * d**p for d in d3)
        assert S.three_point_order(d3, q) == pytest.approx(p, rel=1e-8)
    assert math.isnan(S.three_point_order(d3, (1.0, 2.0, 1.5)))  # non-monotone


def test_off_design_names_the_misses_and_nan():
    orders = {"a": (2.0, 1.9), "b": (2.0, 1.7), "c": (1.0, math.nan), "d": (4.0, 4.15)}
    assert S.off_design(orders, 0.2) == ["b", "c"]


def test_no_module_keeps_its_own_copy():
    """The helpers have one home: no other source writes through mkstemp or fits orders with
    its own polyfit of logs (tests excepted)."""
    root = Path(__file__).resolve().parents[1]
    for folder in ("numerics", "verification", "figures", "notebooks"):
        for path in (root / folder).rglob("*.py"):
            if "support" in path.parts:
                continue
            text = path.read_text()
            assert "mkstemp(" not in text and "os.replace(" not in text, path
            assert "polyfit(np.log(" not in text, path
            assert "from tqdm" not in text, path
    assert os.path.isdir(root / "numerics" / "support")


def test_atomic_target_replaces_complete_or_not_at_all(tmp_path):
    """A folder written through atomic_target replaces the old one only when complete; an
    exception leaves the old one and no temporary folder."""
    from numerics.support import atomic_target

    out = tmp_path / "d.zarr"
    with atomic_target(out) as tmp:
        tmp.mkdir()
        (tmp / "a").write_text("1")
    assert (out / "a").read_text() == "1"
    with pytest.raises(RuntimeError), atomic_target(out) as tmp:
        tmp.mkdir()
        (tmp / "a").write_text("2")
        raise RuntimeError("killed half-way")
    assert (out / "a").read_text() == "1"
    f = tmp_path / "m.gif"
    with atomic_target(f) as tmp:
        tmp.write_bytes(b"GIF89a")
    assert f.read_bytes() == b"GIF89a" and f.stat().st_mode & 0o777 != 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.zarr", "m.gif"]
