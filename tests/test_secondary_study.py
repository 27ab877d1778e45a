"""The secondary-avalanche study (verification.studies.secondary): its run list, its cache
keyed by content, and one small run followed in frames."""

from __future__ import annotations

import pytest

from numerics import avalanche as av
from verification.studies import secondary as SE


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))


def test_quick_and_full_run_lists_vary_one_factor_at_a_time():
    quick, big = SE.specs(False), SE.specs(True)
    assert quick[0].label == "B"
    assert len(quick) == 1 + sum(map(len, SE.QUICK.values())) + len(SE.DX_CHECK["quick"])
    assert len(big) == 1 + sum(map(len, SE.FULL.values())) + len(SE.DX_CHECK["full"])
    assert min(s.params.dx for s in quick) == 0.5  # Fig. 4(c): not the tuning run's dx = 1
    assert len({s.name for s in big}) == len(big)  # names (and files) distinct
    p = quick[0].params
    assert (p.alpha, p.beta, p.delta0, p.h0, p.nx, p.ny) == (0.05, 0.25, 1.07, 5.5, 400, 200)


def test_key_changes_with_the_parameters_and_the_frames():
    s = SE.make_spec()
    assert s.key() == SE.make_spec().key()
    assert s.key() != SE.make_spec(a0=2.0).key()
    assert s.key() != SE.SecondarySpec(s.name, s.label, s.params, frame_dt=5.0).key()


def test_small_run_is_followed_and_cached():
    p = av.AvalancheParams(alpha=0.05, beta=0.25, delta0=1.07, h0=5.5, Lx=80.0, Ly=40.0,
                           nx=80, ny=40, trigger=av.TriggerSpec(x0_frac=0.5), check_band=False)
    spec = SE.SecondarySpec("small-B", "small", p, t_end=20.0, frame_dt=4.0)
    data = SE.load_or_compute(spec)
    assert [f["t"] for f in data["frames"]] == [4.0, 8.0, 12.0, 16.0, 20.0]
    assert spec.path().exists() and SE.load_or_compute(spec) == data
    r = SE.row(spec, data)
    assert r["avalanche"] and r["n_secondary"] == 0  # 20 time units: only the main front
    main = [s for f in SE.frames_of(data) for s in f.structures if s.main]
    assert main and main[-1].x > 40.0  # the main front ahead of the trigger
