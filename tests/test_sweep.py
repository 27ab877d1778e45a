"""The sweep engine (verification.studies.sweep): a tiny sweep on a local dask cluster, the
same sweep on a scheduler and a worker started as separate processes and reached by address,
a killed sweep resumed, the dataset files."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from verification.studies import sweep as SW

ROOT = Path(__file__).resolve().parents[1]
TWO = SW.SweepSpec("two", {"h0": (3.0, 3.3)}, {"Lx": 40.0, "Ly": 20.0, "t_end": 20.0,
                                               "diag_every": 2.0, "width": 3.0})


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """A fresh run cache for this test (workers inherit the environment)."""
    d = tmp_path / "cache"
    monkeypatch.setenv("AVALANCHES_CACHE", str(d))
    return d


def _values(ds) -> dict[str, np.ndarray]:
    return {k: np.asarray(ds[k].values) for k in ds.data_vars}


def _same(a, b) -> None:
    va, vb = _values(a), _values(b)
    assert va.keys() == vb.keys()
    for k in va:
        np.testing.assert_array_equal(va[k], vb[k], err_msg=k)


def test_spec_validation_and_points():
    s = SW.SweepSpec("s", {"delta0": (1.1, 1.2), "h0": (3.0, 3.2, 3.4)})
    assert s.shape == (2, 3) and len(s.points()) == 6
    assert s.points()[1] == {"delta0": 1.1, "h0": 3.2}  # C order: the last axis fastest
    spec = s.run_spec(s.points()[5])
    assert (spec.params.delta0, spec.params.h0, spec.params.nx) == (1.2, 3.4, 400)
    with pytest.raises(ValueError, match="unknown sweep axes"):
        SW.SweepSpec("s", {"gamma": (1.0,)})
    with pytest.raises(ValueError, match="distinct values"):
        SW.SweepSpec("s", {"h0": (3.0, 3.0)})
    with pytest.raises(ValueError, match="unknown base"):
        SW.SweepSpec("s", {"h0": (3.0,)}, {"nx": 10})
    assert len(SW.PRESETS["type-map"].points()) == 900


def test_tiny_sweep_on_a_local_cluster(cache, tmp_path):
    """Every point computed once on a local single-thread worker; a repeated sweep computes
    nothing and gives the same dataset; zarr and netCDF read back identical."""
    spec = SW.PRESETS["tiny"]
    res = SW.run_sweep(spec, n_workers=1, progress=False)
    assert res.computed == 4 and len(list((cache / "sweep-points").glob("*.json"))) == 4
    ds = res.dataset()
    assert dict(ds.sizes) == {"delta0": 2, "h0": 2}
    assert set(ds.data_vars) == set(SW.VARIABLES)
    assert ds.type.attrs["flag_meanings"].split() == list(SW.TYPES)
    assert np.isfinite(ds.h_s.values).all() and ds.attrs["code_version"]
    again = SW.run_sweep(spec, progress=False)
    assert again.computed == 0
    _same(again.dataset(), ds)
    for name in ("t.zarr", "t.nc"):
        path = SW.save_dataset(ds, tmp_path / name)
        back = SW.open_dataset(path)
        _same(back, ds)
        assert back.attrs["criteria"] == ds.attrs["criteria"]


def _start(cmd: list[str], env: dict, pattern: str) -> tuple[subprocess.Popen, str]:
    """Start a dask process, wait for ``pattern`` in its stderr, return it and the match."""
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    lines = []
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            if proc.poll() is not None:
                break
            continue
        lines.append(line)
        m = re.search(pattern, line)
        if m:
            return proc, m.group(1)
    proc.kill()
    raise RuntimeError(f"{cmd[:3]} did not start: {''.join(lines)[-2000:]}")


@pytest.fixture(scope="module")
def external(tmp_path_factory) -> str:
    """A scheduler and one worker as separate processes (`dask scheduler`, `dask worker
    ADDRESS`, the worker with its own, empty run cache): their address."""
    env = dict(os.environ, AVALANCHES_CACHE=str(tmp_path_factory.mktemp("worker-cache")),
               NUMBA_NUM_THREADS="1", PYTHONPATH=str(ROOT))
    sched, addr = _start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                          "127.0.0.1", "--port", "0", "--no-dashboard"], env,
                         r"Scheduler at:\s+(tcp://\S+)")
    worker = None
    try:
        worker, _ = _start([sys.executable, "-m", "distributed.cli.dask_worker", addr,
                            "--nthreads", "1", "--no-dashboard"], env, r"(Registered to)")
        yield addr
    finally:
        for proc in (worker, sched):
            if proc is not None:
                proc.terminate()
                proc.wait(timeout=30)


def test_same_sweep_on_a_scheduler_reached_by_address(cache, external):
    """The sweep through the address of a scheduler and a worker started as separate
    processes gives the dataset of the points measured here."""
    local = SW.to_dataset(TWO, [SW.measure_point(TWO.run_spec(pt)) for pt in TWO.points()])
    res = SW.run_sweep(TWO, scheduler=external, progress=False)
    assert res.computed == 2 and len(list((cache / "sweep-points").glob("*.json"))) == 2
    _same(res.dataset(), local)


def test_killed_sweep_resumes_with_the_missing_points(cache, external):
    """A sweep stopped after its first result (Ctrl-C) keeps that result; the same sweep
    again computes only the other point and equals an uninterrupted one."""
    def stop(name, result):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        SW.run_sweep(TWO, scheduler=external, progress=False, on_result=stop)
    assert len(list((cache / "sweep-points").glob("*.json"))) == 1
    res = SW.run_sweep(TWO, scheduler=external, progress=False)
    assert res.computed == 1
    plain = [SW.measure_point(TWO.run_spec(pt)) for pt in TWO.points()]
    _same(res.dataset(), SW.to_dataset(TWO, plain))


def test_points_off_the_grid_and_the_cached_fraction(cache, external):
    """run_points measures arbitrary points with changed settings (a finer dx) like a sweep
    point; cached_fraction counts the sweep's results on disk."""
    assert SW.cached_fraction(TWO) == 0.0
    SW.run_sweep(TWO, scheduler=external, progress=False)
    assert SW.cached_fraction(TWO) == 1.0
    pt = {"h0": 3.3}
    fine = SW.run_points(TWO, [pt], {"dx": 0.5}, scheduler=external)
    spec = SW.SweepSpec(TWO.name, TWO.axes, {**TWO.base, "dx": 0.5}).run_spec(pt)
    assert spec.params.nx == 80
    # the worker keeps its own run cache, so the run is repeated here: all but its wall time
    # agree (NaN == NaN through JSON: a measure that is not defined on this tiny run)
    here = {**SW.measure_point(spec), "wall_s": fine[0]["wall_s"]}
    assert json.dumps(fine, sort_keys=True) == json.dumps([here], sort_keys=True)


def test_coarse_map_shares_the_full_maps_runs():
    """Every point of the quick map is a run of the full one (same name, same key)."""
    keys = {s.path() for s in map(SW.PRESETS["type-map"].run_spec,
                                  SW.PRESETS["type-map"].points())}
    coarse = SW.PRESETS["type-map-coarse"]
    assert {coarse.run_spec(p).path() for p in coarse.points()} <= keys
    assert coarse.shape == (1, 7, 8)


def test_cli_sweep_and_its_errors(cache, tmp_path, capsys, external):
    from avalanches.cli import main

    out = tmp_path / "two.nc"
    assert main(["sweep", "--axis", "h0=3.0,3.3", "--base", "Lx=40", "--base", "Ly=20",
                 "--base", "t_end=20", "--base", "diag_every=2", "--base", "width=3",
                 "--name", "two", "--scheduler", external, "--no-progress", "--out",
                 str(out)]) == 0
    assert "2 points (2 computed now)" in capsys.readouterr().out
    _same(SW.open_dataset(out), SW.run_sweep(TWO, progress=False).dataset())
    assert main(["sweep", "--preset", "nope"]) == 2
    assert "unknown preset" in capsys.readouterr().err
    assert main(["sweep"]) == 2
    assert main(["sweep", "--list"]) == 0
    assert "type-map" in capsys.readouterr().out
