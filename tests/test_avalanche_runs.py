"""Cached A-h runs: stored once and reused, keyed by spec and simulator source, resumable."""

from __future__ import annotations

import json

import numpy as np
import pytest

from numerics import avalanche as av
from numerics.avalanche import classify as cl
from numerics.avalanche import diagnostics as dg
from numerics.avalanche import io as aio
from verification.studies import runs as R


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))
    return tmp_path


def _spec(name: str = "tiny", t_end: float = 6.0) -> R.RunSpec:
    p = av.AvalancheParams.point_B(Lx=40.0, Ly=20.0, nx=40, ny=20)
    return R.RunSpec(name, p, t_end, field_times=(2.0, t_end), diag_every=2.0)


def test_run_is_stored_and_reused(cache):
    spec = _spec()
    first = R.run(spec)
    assert not first.from_cache and spec.path().exists()
    again = R.run(spec)
    assert again.from_cache
    np.testing.assert_array_equal(first.fields.h, again.fields.h)
    assert list(again.times) == [0.0, 2.0, 4.0, 6.0]
    A, h = again.field(6.0)
    assert A.shape == (20, 40) and np.all(h > 0) and np.all(A >= 0)
    with pytest.raises(KeyError, match="no fields kept"):
        again.field(4.0)
    # the file is plain npz + JSON metadata (no pickle)
    with np.load(spec.path(), allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
    assert meta["spec"]["name"] == "tiny" and meta["simulator_version"] == R.simulator_version()
    assert meta["stats"]["mass_budget_error"] < 1e-12


def test_key_depends_on_parameters_and_source(cache, monkeypatch):
    a, b = _spec(), _spec(t_end=4.0)
    assert a.key() != b.key()
    monkeypatch.setattr(R, "simulator_version", lambda: "changed")  # read at call time
    k_changed = a.key()
    monkeypatch.undo()
    assert k_changed != a.key()


def test_resume_from_checkpoint_is_bitwise(cache, monkeypatch):
    spec = _spec("resume")
    whole = R.run(spec, refresh=True)
    spec.path().unlink()
    calls = {"n": 0}
    real = R.diagnose

    def dying(state, p, a_tol=R.A_TOL):
        calls["n"] += 1
        if calls["n"] == 3:  # after the checkpoint at t = 2 (initial row, t = 2, then t = 4)
            raise KeyboardInterrupt
        return real(state, p, a_tol)

    monkeypatch.setattr(R, "diagnose", dying)
    with pytest.raises(KeyboardInterrupt):
        R.run(spec, checkpoint_seconds=0.0)
    ckpt = spec.path().with_suffix(".ckpt.npz")
    assert ckpt.exists() and not spec.path().exists()
    meta, arrays = aio.read_checkpoint(ckpt)  # the one checkpoint format of the loop
    assert meta["t_hex"] == (4.0).hex() and meta["format"] == aio.CHECKPOINT_FORMAT
    assert [r["t"] for r in meta["trackers"]["diagnose"]["rows"]] == [0.0, 2.0]  # not yet 4
    assert arrays["fields.t"].tolist() == [2.0]
    monkeypatch.setattr(R, "diagnose", real)
    resumed = R.run(spec, checkpoint_seconds=0.0)
    assert not ckpt.exists()
    np.testing.assert_array_equal(resumed.fields.A, whole.fields.A)
    np.testing.assert_array_equal(resumed.fields.h, whole.fields.h)
    assert resumed.stats["n_steps"] == whole.stats["n_steps"]


def test_bad_specs_are_refused():
    p = av.AvalancheParams.point_A(Lx=40.0, Ly=20.0, nx=40, ny=20)
    with pytest.raises(ValueError, match="t_end"):
        R.RunSpec("x", p, -1.0)
    with pytest.raises(ValueError, match="field_times"):
        R.RunSpec("x", p, 5.0, field_times=(6.0,), diag_every=1.0)
    with pytest.raises(ValueError, match="name"):
        R.RunSpec("a/b", p, 5.0, diag_every=1.0)


def test_classify_series_decaying_patch_is_none():
    """A patch that is still active but whose integral of A falls over the second half."""
    t = np.array([0.0, 10.0, 20.0, 30.0])
    area = np.array([10.0, 12.0, 12.0, 11.0])
    mass = np.array([5.0, 4.0, 3.0, 2.0])
    eh = dg.EdgeHistory(t, np.full(4, 50.0), np.full(4, 60.0), 0.0, 0.0)
    kind, why = cl.classify_series(t, area, mass, eh, 50.0, 5.0)
    assert kind is cl.AvalancheType.NONE and "decaying" in why
    grow = np.array([5.0, 4.0, 4.5, 6.0])  # decays first (trigger), then grows: an avalanche
    kind, _ = cl.classify_series(t, area, grow, eh, 50.0, 5.0)
    assert kind is cl.AvalancheType.TRIANGULAR


def test_classify_series_ignores_times_after_the_outflow():
    """The integral of A falls once the front leaves through x = Lx: not decay."""
    t = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    area = np.array([10.0, 20.0, 40.0, 60.0, 50.0])
    mass = np.array([5.0, 8.0, 12.0, 9.0, 6.0])
    lower = np.array([60.0, 70.0, 85.0, 99.5, 99.5])
    eh = dg.EdgeHistory(t, np.full(5, 50.0), lower, 0.0, 1.0)
    assert cl.classify_series(t, area, mass, eh, 50.0, 5.0)[0] is cl.AvalancheType.NONE
    kind, _ = cl.classify_series(t, area, mass, eh, 50.0, 5.0, x_outflow=100.0)
    assert kind is cl.AvalancheType.TRIANGULAR
