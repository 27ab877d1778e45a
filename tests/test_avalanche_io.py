"""Snapshot files, checkpoints of the one time loop (numerics.avalanche.io.CheckpointTracker
in Simulator.run: resume bitwise, refusal of another run's checkpoint, Ctrl-C, SIGKILL, atomic
writes) and ``avalanches simulate`` (avalanches/simulate.py), on the real core at small grids."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from numerics.avalanche import io as aio
from numerics.avalanche.params import AvalancheParams, State
from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.avalanche.simulator import Simulator, initial_state
from numerics.avalanche.trackers import CallbackTracker, DiagnosticsTracker, MassTracker
from numerics.support import umask

ROOT = Path(__file__).resolve().parents[1]


def _params(**kw) -> AvalancheParams:
    base = dict(Lx=16.0, Ly=8.0, nx=32, ny=16, check_band=False)
    return AvalancheParams.point_A(**{**base, **kw})


class Abort(Exception):
    pass


def _diag(state) -> dict:
    return {"t": state.t, "A_max": float(state.A.max()), "h_sum": float(state.h.sum())}


def _run(ckpt=None, callback=None, every_steps=7, t_end=2.0, save_at=(0.5, 1.0, 2.0),
         keeps_state=False, scheme="if-ssprk2", **kw):
    """Point A on 32 x 16 cells with snapshots, diagnostics, mass and (given ckpt) checkpoints;
    ``callback(state, info)`` after every step."""
    p = _params()
    diag_times = [t for t in (0.0, 0.25, 1.0, 1.5) if t <= t_end]
    trackers = [DiagnosticsTracker(_diag, diag_times), MassTracker()]
    if ckpt is not None:
        trackers.append(aio.CheckpointTracker(ckpt, every_steps=every_steps,
                                              meta={"code_version": "test"}, **kw))
    if callback is not None:
        trackers.append(CallbackTracker(callback, keeps_state=keeps_state))
    return Simulator(p, scheme).run(initial_state(p), t_end, save_at, trackers=trackers)


def _same(a, b) -> None:
    """Two runs bitwise equal: final state, kept fields, counters and every tracker's data."""
    assert a.final.t == b.final.t and a.n_steps == b.n_steps and a.outflow == b.outflow
    assert np.array_equal(a.final.A, b.final.A) and np.array_equal(a.final.h, b.final.h)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.A, b.A) and np.array_equal(a.h, b.h)
    for k in ("t", "total", "outflow"):
        assert np.array_equal(getattr(a.mass, k), getattr(b.mass, k)), k
    assert a.trackers["diagnostics"].rows == b.trackers["diagnostics"].rows
    assert np.array_equal(a.trackers["snapshots"].n_steps, b.trackers["snapshots"].n_steps)


# --------------------------------------------------------------------------- snapshot files


def _snaps(n=3, ny=4, nx=5, meta=None) -> aio.Snapshots:
    rng = np.random.default_rng(0)
    return aio.Snapshots(np.arange(1.0, n + 1), rng.random((n, ny, nx)),
                         1 + rng.random((n, ny, nx)), meta or {"params": {"nx": nx}})


def test_snapshot_round_trip_bitwise_with_metadata(tmp_path):
    p = _params(nx=10, ny=4)
    s = _snaps(nx=10, meta=aio.run_metadata(p, "1.2.3+gabc", stats={"steps": 9}))
    path = aio.save_snapshots(tmp_path / "run.npz", s)
    back = aio.load_snapshots(path)
    for k in ("t", "A", "h"):
        assert np.array_equal(getattr(back, k), getattr(s, k))
    assert back.meta["code_version"] == "1.2.3+gabc"
    assert back.meta["params"]["alpha"] == 0.15
    assert back.meta["params"]["trigger"]["width"] == p.trigger.width
    assert back.meta["grid"]["dx"] == 16.0 / 10 and back.meta["stats"]["steps"] == 9
    # no pickle anywhere: the file loads with allow_pickle=False and meta is plain JSON text
    with np.load(path, allow_pickle=False) as z:
        assert sorted(z.files) == ["A", "h", "meta", "t"]
        json.loads(str(z["meta"][()]))


@pytest.mark.parametrize("field,value", [("A", np.nan), ("h", np.inf), ("h", -1.0),
                                         ("A", -0.5)])
def test_save_refuses_bad_fields_and_leaves_no_file(tmp_path, field, value):
    s = _snaps()
    getattr(s, field)[1, 2, 3] = value
    with pytest.raises(ValueError, match=field):
        aio.save_snapshots(tmp_path / "bad.npz", s)
    assert list(tmp_path.iterdir()) == []


def test_loader_refuses_nan_and_bad_shapes_written_by_others(tmp_path):
    s = _snaps()
    meta = np.array(json.dumps({"format": aio.FORMAT}))
    A = s.A.copy()
    A[0, 0, 0] = np.nan
    np.savez(tmp_path / "nan.npz", t=s.t, A=A, h=s.h, meta=meta)
    with pytest.raises(ValueError, match="non-finite"):
        aio.load_snapshots(tmp_path / "nan.npz")
    np.savez(tmp_path / "shape.npz", t=s.t, A=s.A[:, :, :-1], h=s.h, meta=meta)
    with pytest.raises(ValueError, match="shapes"):
        aio.load_snapshots(tmp_path / "shape.npz")
    np.savez(tmp_path / "nometa.npz", t=s.t, A=s.A, h=s.h)
    with pytest.raises(ValueError, match="meta"):
        aio.load_snapshots(tmp_path / "nometa.npz")
    np.savez(tmp_path / "grid.npz", t=s.t, A=s.A, h=s.h,
             meta=np.array(json.dumps({"format": aio.FORMAT, "grid": {"nx": 6, "ny": 4}})))
    with pytest.raises(ValueError, match="grid"):
        aio.load_snapshots(tmp_path / "grid.npz")


def test_atomic_write_keeps_old_file_when_writing_fails(tmp_path, monkeypatch):
    path = aio.save_snapshots(tmp_path / "run.npz", _snaps())
    before = path.read_bytes()

    def broken_savez(f, **arrays):
        f.write(b"partial garbage")
        raise OSError("disk full")

    monkeypatch.setattr(aio.np, "savez", broken_savez)
    with pytest.raises(OSError, match="disk full"):
        aio.save_snapshots(path, _snaps(n=2))
    assert path.read_bytes() == before
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask()  # usual mode, not mkstemp's
    assert [q.name for q in tmp_path.iterdir()] == ["run.npz"]  # temp file removed


# --------------------------------------------------------------------------- checkpoints


@pytest.fixture(scope="module")
def ref():
    r = _run()
    assert r.n_steps > 40 and r.t.tolist() == [0.5, 1.0, 2.0]
    assert len(r.trackers["diagnostics"].rows) == 4 and r.mass.t.size == r.n_steps + 1
    return r


@pytest.mark.parametrize("kill_after,keeps_state", [(3, False), (23, False), (38, True)])
def test_killed_and_resumed_run_equals_uninterrupted_bitwise(tmp_path, ref, kill_after,
                                                             keeps_state):
    ckpt = tmp_path / "run.ckpt.npz"

    def killer(state, info):
        if info.n_steps == kill_after:
            raise Abort

    with pytest.raises(Abort):  # not a Ctrl-C: no checkpoint of its own
        _run(ckpt, callback=killer, keeps_state=keeps_state)
    assert ckpt.exists() == (kill_after >= 7)  # first checkpoint after 7 steps
    steps_seen = []
    res = _run(ckpt, callback=lambda s, info: steps_seen.append(info.n_steps),
               keeps_state=keeps_state)
    if kill_after >= 7:
        # it resumed from the last checkpoint, not from t = 0, and replayed the lost steps
        assert res.resumed_from is not None and res.resumed_from > 0
        assert steps_seen[0] == 7 * (kill_after // 7) + 1
    _same(res, ref)
    # a second restart with the completed checkpoint does no steps and returns the same
    again = _run(ckpt, callback=lambda s, info: pytest.fail("stepped again"))
    _same(again, ref)
    assert again.resumed_from == 2.0


def test_default_scheme_killed_and_resumed_bitwise(tmp_path):
    """The same with the default scheme (several stages per kernel call: nothing of a step
    outlives it, so a resumed run replays the same steps)."""
    ckpt = tmp_path / "run.ckpt.npz"
    plain = _run(scheme=DEFAULT_SCHEME)

    def killer(state, info):
        if info.n_steps == 16:
            raise Abort

    with pytest.raises(Abort):
        _run(ckpt, callback=killer, scheme=DEFAULT_SCHEME)
    res = _run(ckpt, scheme=DEFAULT_SCHEME)
    assert res.resumed_from is not None and plain.n_steps > 16
    _same(res, plain)


def test_resume_refuses_a_checkpoint_of_another_run(tmp_path):
    ckpt = tmp_path / "c.npz"
    _run(ckpt, t_end=1.0, save_at=(0.5,))
    for other in (dict(t_end=2.0, save_at=(0.5,)), dict(t_end=1.0, save_at=(0.25,)),
                  dict(t_end=1.0, save_at=(0.5,), scheme="euler"),
                  dict(t_end=1.0, save_at=(0.5,), identity={"key": "other"})):
        with pytest.raises(aio.CheckpointMismatch, match="different run"):
            _run(ckpt, **other)
    p = _params()
    s0 = initial_state(p)
    other_start = State(0.0, 0.5 * s0.A, s0.h)  # same parameters, other initial fields
    with pytest.raises(aio.CheckpointMismatch, match="different run"):
        Simulator(p).run(other_start, 1.0, (0.5,), trackers=[
            DiagnosticsTracker(_diag, (0.0, 0.25)), MassTracker(), aio.CheckpointTracker(ckpt)])
    assert _run(ckpt, t_end=1.0, save_at=(0.5,)).resumed_from == 1.0  # the file is intact


def test_checkpoint_on_ctrl_c(tmp_path, ref):
    ckpt = tmp_path / "c.npz"

    def interrupt(state, info):
        if info.n_steps == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(ckpt, callback=interrupt, every_steps=None)
    meta, arrays = aio.read_checkpoint(ckpt)
    assert meta["info"]["n_steps"] == 5 and not meta["complete"]
    assert meta["checkpoints_written"] == 1 and meta["code_version"] == "test"
    t = float.fromhex(meta["t_hex"])
    assert t == arrays["mass.t"][-1] and arrays["mass.t"].size == 6  # the start + 5 steps
    rows = meta["trackers"]["diagnostics"]["rows"]
    assert [r["t"] for r in rows] == [x for x in (0.0, 0.25, 1.0, 1.5) if x <= t]
    _same(_run(ckpt, every_steps=None), ref)


def test_ctrl_c_inside_a_tracker_at_a_target_resumes_there(tmp_path, ref):
    """Ctrl-C while the diagnostics of t = 1 run: the checkpoint holds the state at t = 1
    without its row; the resumed run computes the row first, then steps on."""
    ckpt = tmp_path / "c.npz"
    p = _params()
    calls = []

    def dying(state):
        calls.append(state.t)
        if state.t == 1.0 and len(calls) == 3:
            raise KeyboardInterrupt
        return _diag(state)

    def trackers(fn):
        return [DiagnosticsTracker(fn, (0.0, 0.25, 1.0, 1.5)), MassTracker(),
                aio.CheckpointTracker(ckpt, every_steps=7)]

    with pytest.raises(KeyboardInterrupt):
        Simulator(p, "if-ssprk2").run(initial_state(p), 2.0, (0.5, 1.0, 2.0),
                                      trackers=trackers(dying))
    assert aio.read_checkpoint(ckpt)[0]["t_hex"] == (1.0).hex()
    res = Simulator(p, "if-ssprk2").run(initial_state(p), 2.0, (0.5, 1.0, 2.0),
                                        trackers=trackers(dying))
    assert res.resumed_from == 1.0 and calls[-3:] == [1.0, 1.0, 1.5]
    _same(res, ref)


def test_a_failed_checkpoint_write_leaves_the_last_one(tmp_path, ref, monkeypatch):
    """Atomic writes: a checkpoint write that dies half-way (disk full) leaves the previous
    checkpoint intact and no temporary file; the run resumes from it bitwise."""
    ckpt = tmp_path / "c.npz"
    real, calls = np.savez, {"n": 0}

    def flaky(f, **arrays):
        calls["n"] += 1
        if calls["n"] == 3:
            f.write(b"partial garbage")
            raise OSError("disk full")
        return real(f, **arrays)

    monkeypatch.setattr(np, "savez", flaky)
    with pytest.raises(OSError, match="disk full"):
        _run(ckpt)
    monkeypatch.setattr(np, "savez", real)
    assert [q.name for q in tmp_path.iterdir()] == ["c.npz"]
    assert aio.read_checkpoint(ckpt)[0]["info"]["n_steps"] == 14
    with np.load(ckpt, allow_pickle=False) as z:  # no pickle: plain arrays and JSON text
        json.loads(str(z["meta"][()]))
    res = _run(ckpt)
    assert res.resumed_from is not None
    _same(res, ref)


_KILL_SCRIPT = """
import os, signal
from numerics.avalanche.simulator import initial_state, Simulator
from numerics.avalanche.trackers import CallbackTracker
from numerics.avalanche import io as aio
import test_avalanche_io as T
def cb(state, info):
    if info.n_steps == {kill} and {kill_it}:
        os.kill(os.getpid(), signal.SIGKILL)
p = T._params()
r = Simulator(p, "if-ssprk2").run(initial_state(p), 2.0, (0.5, 1.0, 2.0), trackers=[
    aio.CheckpointTracker({ckpt!r}, every_steps=7), CallbackTracker(cb, keeps_state=False)])
aio.save_snapshots({out!r}, aio.Snapshots(r.t, r.A, r.h))
"""


def test_sigkilled_process_resumes_bitwise(tmp_path):
    """The real thing: a process killed with SIGKILL (no cleanup) is restarted."""
    ckpt, out = str(tmp_path / "c.npz"), str(tmp_path / "out.npz")

    def script(kill_it: bool) -> list[str]:
        return [sys.executable, "-c", _KILL_SCRIPT.format(kill=30, kill_it=kill_it,
                                                          ckpt=ckpt, out=out)]

    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1",
               PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    first = subprocess.run(script(True), env=env, capture_output=True, timeout=120)
    assert first.returncode == -9 and Path(ckpt).exists() and not Path(out).exists()
    assert aio.read_checkpoint(ckpt)[0]["info"]["n_steps"] == 28
    second = subprocess.run(script(False), env=env, capture_output=True, timeout=120)
    assert second.returncode == 0, second.stderr.decode()
    got = aio.load_snapshots(out)
    p = _params()  # the same targets as the script's run (no diagnostics times)
    plain = Simulator(p, "if-ssprk2").run(initial_state(p), 2.0, (0.5, 1.0, 2.0))
    assert np.array_equal(got.A, plain.A) and np.array_equal(got.h, plain.h)


def test_wall_clock_checkpoint_cadence(tmp_path):
    ckpt = tmp_path / "c.npz"
    r = _run(ckpt, every_steps=None, every_seconds=0.0, t_end=0.5, save_at=(0.5,))
    written = r.trackers["checkpoint"].written
    assert written == r.n_steps + 1  # every step, then the final one
    meta, _ = aio.read_checkpoint(ckpt)
    assert meta["complete"] and meta["checkpoints_written"] == written


def test_progress_bar_is_off_when_not_a_tty(capsys):
    p = _params()
    r = Simulator(p).run(initial_state(p), 0.5, progress=None)
    assert r.final.t == 0.5
    assert capsys.readouterr().err == ""


def test_input_state_is_not_mutated():
    p = _params()
    s0 = initial_state(p)
    A0, h0 = s0.A.copy(), s0.h.copy()
    r = Simulator(p).run(s0, 0.3, (0.3,))
    assert s0.t == 0.0 and np.array_equal(s0.A, A0) and np.array_equal(s0.h, h0)
    assert r.final.A is not s0.A and r.final.t == 0.3


# --------------------------------------------------------------------------- avalanches simulate


@pytest.fixture
def simulate():
    from avalanches import simulate

    return simulate


SMALL = ["--nx", "32", "--ny", "16", "--Lx", "8", "--Ly", "4", "--no-progress"]


def test_simulate_custom_writes_self_describing_file(simulate, tmp_path, capsys):
    out = tmp_path / "r.npz"
    rc = simulate.main(["custom", "--alpha", "0.15", "--beta", "0.25", "--delta0", "1.2",
                        "--h0", "3", *SMALL, "--t-end", "1", "--save-at", "0.5", "1",
                        "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    summary = json.loads(capsys.readouterr().out)
    s = aio.load_snapshots(out)
    assert s.t.tolist() == [0.5, 1.0] and s.A.shape == (2, 16, 32)
    assert s.meta["params"]["h0"] == 3.0 and s.meta["grid"]["dx"] == 0.25
    assert s.meta["code_version"] and s.meta["stats"]["n_steps"] == summary["n_steps"] > 0
    assert abs(s.meta["stats"]["mass_h_balance_rel"]) < 1e-13
    assert s.meta["stats"]["outflow_hex"] == float(s.meta["stats"]["outflow"]).hex()


def test_simulate_takes_the_slope_over_a_length(simulate, tmp_path, capsys):
    out = tmp_path / "ell.npz"
    base = ["custom", "--alpha", "0.15", "--beta", "0.25", "--delta0", "1.2", "--h0", "3",
            *SMALL, "--t-end", "0.5"]
    assert simulate.main([*base, "--slope-length", "1", "--out", str(out)]) == 0
    assert aio.load_snapshots(out).meta["params"]["slope_length"] == 1.0
    assert simulate.main([*base, "--slope-length", "-1", "--out", str(out)]) == 2
    assert "slope_length" in capsys.readouterr().err


def test_simulate_preset_with_checkpoint_resumes_bitwise(simulate, tmp_path, monkeypatch):
    ref, out, ckpt = tmp_path / "ref.npz", tmp_path / "o.npz", tmp_path / "c.npz"
    base = ["B", *SMALL, "--t-end", "1.5", "--save-at", "0.5", "1.5"]
    assert simulate.main([*base, "--out", str(ref)]) == 0
    calls = {"n": 0}
    real_step = Simulator._step_into

    def dying_step(self, s, dt, a_out, h_out):
        calls["n"] += 1
        if calls["n"] == 20:
            raise FloatingPointError(f"stand-in divergence at t = {s.t:g}")
        return real_step(self, s, dt, a_out, h_out)

    monkeypatch.setattr(Simulator, "_step_into", dying_step)
    args = [*base, "--out", str(out), "--checkpoint", str(ckpt), "--checkpoint-every-steps", "6"]
    assert simulate.main(args) == 3 and ckpt.exists() and not out.exists()
    assert aio.read_checkpoint(ckpt)[0]["info"]["n_steps"] == 18
    assert simulate.main(args) == 0 and not ckpt.exists()
    a, b = aio.load_snapshots(ref), aio.load_snapshots(out)
    assert np.array_equal(a.A, b.A) and np.array_equal(a.h, b.h)
    assert b.meta["stats"]["resumed_from"] > 0
    for k in ("n_steps", "outflow_hex", "mass_h_final"):
        assert b.meta["stats"][k] == a.meta["stats"][k], k


@pytest.mark.parametrize("extra,match", [
    (["--h0", "0"], "must be positive"),
    (["--h0", "-1"], "must be positive"),
    (["--delta0", "2.5"], "b\\(delta\\)"),
    (["--beta", "-0.1"], "valid: beta >= 0"),     # the model's range: AvalancheParams' rules
    (["--ny", "3"], "too small.*valid: nx >= 4 and ny >= 4"),
    (["--h0", "2"], "h_s"),                      # below the existence limit, triangular asked
    (["--h0", "4"], "h_c"),                      # above the neutral curve
    (["--nx", "8", "--Lx", "400"], "cannot resolve"),
    (["--save-at", "5", "--t-end", "2"], "save times"),
])
def test_simulate_bad_parameters_exit_2_with_reason(simulate, capsys, extra, match):
    assert simulate.main(["A", *SMALL, "--t-end", "1", *extra]) == 2
    import re

    assert re.search(match, capsys.readouterr().err)


def test_simulate_custom_requires_parameters_and_warns(simulate, tmp_path, capsys):
    assert simulate.main(["custom", "--alpha", "0.1", *SMALL, "--t-end", "1"]) == 2
    assert "--beta is required" in capsys.readouterr().err
    # outside the bistable range without --expect: a warning, recorded in the file
    out = tmp_path / "w.npz"
    rc = simulate.main(["custom", "--alpha", "0.1", "--beta", "0.25", "--delta0", "1.2",
                        "--h0", "2", "--nx", "8", "--ny", "8", "--Lx", "8", "--Ly", "8",
                        "--no-progress", "--t-end", "0.2", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 0 and "h_s" in err and "only" in err  # bistability + resolution warnings
    assert len(aio.load_snapshots(out).meta["warnings"]) == 2


def test_front_length_and_presets_resolved_at_paper_grid():
    from avalanches import simulate as S

    for point in ("A", "B"):
        q = S.PRESETS[point]
        p = {**{k: q[k] for k in ("alpha", "beta", "delta0", "h0")}, **S.GRID_DEFAULTS}
        assert S.check_parameters(p, q["expect"]) == []  # in range, resolved: no warnings
    # ell = 1/sqrt(kappa) against a direct evaluation of the linearization at A_f (point A)
    lam = 0.2 - np.pi**2 / 36
    b = 8 * 0.8 / (3 * np.pi)
    af = max(np.roots([-0.75, b, lam]).real)
    kappa = abs(lam + 2 * b * af - 2.25 * af**2)
    from numerics.avalanche.params import front_length

    assert front_length(1.2, 3.0) == pytest.approx(kappa**-0.5, rel=1e-12)


def test_add_parser_wires_into_a_parent_parser(simulate):
    import argparse

    parent = argparse.ArgumentParser(prog="avalanches")
    simulate.add_parser(parent.add_subparsers(dest="command", required=True))
    ns = parent.parse_args(["simulate", "A", "--save-at", "1", "2"])
    assert ns.fn is simulate.main and ns.save_at == [1.0, 2.0] and ns.point == "A"


# --------------------------------------------------------------------------- the real core


def test_real_core_simulate_point_A_shortened(simulate, tmp_path, capsys):
    out = tmp_path / "a.npz"
    rc = simulate.main(["A", "--nx", "48", "--ny", "24", "--Lx", "16", "--Ly", "8",
                        "--t-end", "2", "--no-progress", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    s = aio.load_snapshots(out)
    assert s.t.tolist() == [2.0] and s.meta["params"]["trigger"]["width"] == 5.0
    assert abs(s.meta["stats"]["mass_h_balance_rel"]) < 1e-13


def test_simulate_is_the_simulator_run(simulate, tmp_path, capsys):
    """``avalanches simulate`` runs Simulator.run itself: bitwise the same fields and steps."""
    out = tmp_path / "a.npz"
    assert simulate.main(["A", *SMALL, "--t-end", "1.5", "--save-at", "0.5", "1.5",
                          "--out", str(out)]) == 0
    p = AvalancheParams.point_A(Lx=8.0, Ly=4.0, nx=32, ny=16, check_band=False)
    r = Simulator(p).run(initial_state(p), 1.5, (0.5, 1.5))
    s = aio.load_snapshots(out)
    assert np.array_equal(s.A, r.A) and np.array_equal(s.h, r.h)
    assert s.meta["stats"]["n_steps"] == r.n_steps
