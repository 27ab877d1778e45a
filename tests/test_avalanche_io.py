"""Snapshot files, checkpoint/resume (bitwise), and ``avalanches simulate`` (numerics/avalanche_io,
verification/simulate). Runs on a stand-in simulator with the core's interface so that these
tests hold the I/O layer to account independently of ``numerics.avalanche``; one test uses the
real core when it is importable."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from numerics.avalanche import io as aio
from numerics.support import umask

# --------------------------------------------------------------------------- stand-in core


@dataclass(frozen=True)
class FakeParams:
    alpha: float = 0.15
    beta: float = 0.25
    delta0: float = 1.2
    h0: float = 4.0
    Lx: float = 16.0
    Ly: float = 8.0
    nx: int = 32
    ny: int = 16
    trigger: tuple = (1.0, 2.0)


@dataclass(frozen=True)
class FakeState:
    t: float
    A: np.ndarray
    h: np.ndarray


def fake_initial_state(p: FakeParams) -> FakeState:
    x = (np.arange(p.nx) + 0.5) * p.Lx / p.nx
    y = (np.arange(p.ny) + 0.5) * p.Ly / p.ny
    X, Y = np.meshgrid(x, y)
    A = p.trigger[0] * np.exp(-((X - p.Lx / 4) ** 2 + (Y - p.Ly / 2) ** 2) / p.trigger[1] ** 2)
    return FakeState(0.0, A, np.full((p.ny, p.nx), p.h0))


class FakeSimulator:
    """Explicit Euler for A_t = lap A + A(1-A) - 0.1 A, h_t = -alpha d_x(h^3 A) (upwind,
    periodic, conservative). Its stable step depends on the state, so the step sequence varies
    during a run, as in the real core."""

    def __init__(self, params: FakeParams):
        self.params = params
        self.dx = params.Lx / params.nx
        self.dy = params.Ly / params.ny

    def stable_dt(self, s: FakeState) -> float:
        speed = 3 * self.params.alpha * float(np.max(s.h**2 * s.A)) + 1e-12
        return min(0.2 * min(self.dx, self.dy) ** 2, 0.4 * self.dx / speed)

    def step(self, s: FakeState, dt: float) -> FakeState:
        A, h = s.A, s.h
        lap = ((np.roll(A, 1, 1) - 2 * A + np.roll(A, -1, 1)) / self.dx**2
               + (np.roll(A, 1, 0) - 2 * A + np.roll(A, -1, 0)) / self.dy**2)
        J = self.params.alpha * h**3 * A  # flux through the right face (upwind, speed >= 0)
        h_new = h - dt * (J - np.roll(J, 1, 1)) / self.dx
        A_new = np.maximum(A + dt * (lap + A * (1 - A) - 0.1 * A), 0.0)
        return FakeState(s.t + dt, A_new, h_new)


class Abort(Exception):
    pass


def _params(**kw) -> FakeParams:
    return FakeParams(**kw)


def _run(tmp_path, ckpt=None, callback=None, every_steps=7, t_end=2.0, save_at=(0.5, 1.0, 2.0)):
    p = _params()
    sim = FakeSimulator(p)
    return aio.run_with_checkpoints(sim, fake_initial_state(p), t_end, save_at, ckpt,
                                    every_steps=every_steps, callback=callback,
                                    meta={"code_version": "test"})


# --------------------------------------------------------------------------- snapshot files


def _snaps(n=3, ny=4, nx=5, meta=None) -> aio.Snapshots:
    rng = np.random.default_rng(0)
    return aio.Snapshots(np.arange(1.0, n + 1), rng.random((n, ny, nx)),
                         1 + rng.random((n, ny, nx)), meta or {"params": {"nx": nx}})


def test_snapshot_round_trip_bitwise_with_metadata(tmp_path):
    s = _snaps(meta=aio.run_metadata(_params(nx=5, ny=4), "1.2.3+gabc", stats={"steps": 9}))
    path = aio.save_snapshots(tmp_path / "run.npz", s)
    back = aio.load_snapshots(path)
    for k in ("t", "A", "h"):
        assert np.array_equal(getattr(back, k), getattr(s, k))
    assert back.meta["code_version"] == "1.2.3+gabc"
    assert back.meta["params"]["alpha"] == 0.15 and back.meta["params"]["trigger"] == [1.0, 2.0]
    assert back.meta["grid"]["dx"] == 16.0 / 5 and back.meta["stats"]["steps"] == 9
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


# --------------------------------------------------------------------------- stepping


def test_next_dt_lands_on_targets_and_never_exceeds_stable_step():
    assert aio.next_dt(0.1, 0.0, 1.0) == 0.1
    assert aio.next_dt(0.1, 0.95, 1.0) == pytest.approx(0.05)
    assert aio.next_dt(0.1, 0.85, 1.0) == 0.1
    assert aio.next_dt(0.1, 0.9 + 1e-14, 1.0) == 1.0 - (0.9 + 1e-14)  # within 1e-12: land
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(FloatingPointError, match="t = 0.3"):
            aio.next_dt(bad, 0.3, 1.0)


def test_run_saves_exactly_at_requested_times(tmp_path):
    r = _run(tmp_path, t_end=2.0, save_at=(0.0, 0.5, 1.0, 2.0))
    assert r.snapshots.t.tolist() == [0.0, 0.5, 1.0, 2.0]
    assert r.state.t == 2.0 and r.stats["steps"] > 20
    assert r.stats["dt_max"] <= 0.2 * 0.5**2 + 1e-15
    assert np.array_equal(r.snapshots.A[-1], r.state.A)
    # the stand-in's h update is conservative: mass to round-off (a test that the loop does
    # not drop or repeat steps would not see this, but a mis-stamped field would)
    h = r.snapshots.h
    assert abs(h[-1].sum() - h[0].sum()) <= 1e-12 * h[0].sum()


def test_bad_times_are_refused(tmp_path):
    with pytest.raises(ValueError, match="increasing"):
        _run(tmp_path, save_at=(1.0, 0.5))
    with pytest.raises(ValueError, match="lie in"):
        _run(tmp_path, save_at=(0.5, 3.0))
    with pytest.raises(ValueError, match="exceed"):
        _run(tmp_path, t_end=0.0, save_at=())


# --------------------------------------------------------------------------- checkpoints


@pytest.mark.parametrize("kill_after", [3, 23, 40])
def test_killed_and_resumed_run_equals_uninterrupted_bitwise(tmp_path, kill_after):
    ref = _run(tmp_path, ckpt=None)
    ckpt = tmp_path / "run.ckpt.npz"

    def killer(state, step):
        if step == kill_after:
            raise Abort

    with pytest.raises(Abort):
        _run(tmp_path, ckpt=ckpt, callback=killer)
    assert ckpt.exists() == (kill_after >= 7)  # first checkpoint after 7 steps
    steps_seen = []
    res = _run(tmp_path, ckpt=ckpt, callback=lambda s, k: steps_seen.append(k))
    if kill_after >= 7:
        # it resumed from the last checkpoint, not from t = 0, and replayed the lost steps
        assert res.resumed_from is not None and res.resumed_from > 0
        assert steps_seen[0] == 7 * (kill_after // 7) + 1
    assert res.stats["steps"] == ref.stats["steps"]
    assert res.state.t == ref.state.t
    assert np.array_equal(res.state.A, ref.state.A) and np.array_equal(res.state.h, ref.state.h)
    assert np.array_equal(res.snapshots.t, ref.snapshots.t)
    assert np.array_equal(res.snapshots.A, ref.snapshots.A)
    assert np.array_equal(res.snapshots.h, ref.snapshots.h)
    # a second restart with the completed checkpoint does no steps and returns the same
    again = _run(tmp_path, ckpt=ckpt, callback=lambda s, k: pytest.fail("stepped again"))
    assert np.array_equal(again.state.A, ref.state.A)
    assert np.array_equal(again.snapshots.h, ref.snapshots.h)


def test_resume_refuses_a_checkpoint_of_another_run(tmp_path):
    ckpt = tmp_path / "c.npz"
    _run(tmp_path, ckpt=ckpt, t_end=1.0, save_at=(0.5,))
    with pytest.raises(aio.CheckpointMismatch, match="different run"):
        _run(tmp_path, ckpt=ckpt, t_end=2.0, save_at=(0.5,))


def test_checkpoint_on_ctrl_c(tmp_path):
    ckpt = tmp_path / "c.npz"

    def interrupt(state, step):
        if step == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(tmp_path, ckpt=ckpt, callback=interrupt, every_steps=None)
    meta, _ = aio._read_npz(ckpt, aio.CHECKPOINT_FORMAT)
    assert meta["stats"]["steps"] == 5 and not meta["complete"]
    ref = _run(tmp_path)
    res = _run(tmp_path, ckpt=ckpt, every_steps=None)
    assert np.array_equal(res.state.A, ref.state.A) and np.array_equal(res.state.h, ref.state.h)


_KILL_SCRIPT = """
import os, sys, signal
sys.path.insert(0, {root!r}); sys.path.insert(0, {here!r})
import test_avalanche_io as T
from numerics.avalanche import io as aio
p = T.FakeParams(); sim = T.FakeSimulator(p)
def cb(state, step):
    if step == {kill} and {kill_it}:
        os.kill(os.getpid(), signal.SIGKILL)
r = aio.run_with_checkpoints(sim, T.fake_initial_state(p), 2.0, (0.5, 1.0, 2.0), {ckpt!r},
                             every_steps=7, callback=cb)
aio.save_snapshots({out!r}, r.snapshots)
"""


def test_sigkilled_process_resumes_bitwise(tmp_path):
    """The real thing: a process killed with SIGKILL (no cleanup) is restarted."""
    root = str(Path(aio.__file__).resolve().parent.parent)
    here = str(Path(__file__).resolve().parent)
    ckpt, out = str(tmp_path / "c.npz"), str(tmp_path / "out.npz")

    def script(kill_it: bool) -> list[str]:
        code = _KILL_SCRIPT.format(root=root, here=here, kill=30, kill_it=kill_it,
                                   ckpt=ckpt, out=out)
        return [sys.executable, "-c", code]

    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    first = subprocess.run(script(True), env=env, capture_output=True, timeout=60)
    assert first.returncode == -9 and Path(ckpt).exists() and not Path(out).exists()
    second = subprocess.run(script(False), env=env, capture_output=True, timeout=60)
    assert second.returncode == 0, second.stderr.decode()
    ref = _run(tmp_path)
    got = aio.load_snapshots(out)
    assert np.array_equal(got.A, ref.snapshots.A) and np.array_equal(got.h, ref.snapshots.h)


def test_progress_bar_is_off_when_not_a_tty(tmp_path, capsys):
    _run(tmp_path, t_end=0.5, save_at=())
    r = aio.run_with_checkpoints(FakeSimulator(_params()), fake_initial_state(_params()), 0.5,
                                 (), progress=True)
    assert r.state.t == 0.5
    assert capsys.readouterr().err == ""


def test_dataclass_state_is_restamped_not_mutated(tmp_path):
    s0 = fake_initial_state(_params())
    A0 = s0.A.copy()
    aio.run_with_checkpoints(FakeSimulator(_params()), s0, 0.3, (0.3,))
    assert s0.t == 0.0 and np.array_equal(s0.A, A0)
    assert dataclasses.replace(s0, t=1.0).t == 1.0


# --------------------------------------------------------------------------- avalanches simulate


@pytest.fixture
def fake_core(monkeypatch):
    """``avalanches.simulate`` wired to the stand-in core (no numba compile in these tests)."""
    import types

    from avalanches import simulate

    core = types.SimpleNamespace(AvalancheParams=FakeParams, initial_state=fake_initial_state,
                                 Simulator=FakeSimulator)
    monkeypatch.setattr(simulate, "_core", lambda: core)
    return simulate


SMALL = ["--nx", "32", "--ny", "16", "--Lx", "8", "--Ly", "4", "--no-progress"]


def test_simulate_custom_writes_self_describing_file(fake_core, tmp_path, capsys):
    out = tmp_path / "r.npz"
    rc = fake_core.main(["custom", "--alpha", "0.15", "--beta", "0.25", "--delta0", "1.2",
                         "--h0", "3", *SMALL, "--t-end", "1", "--save-at", "0.5", "1",
                         "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    summary = json.loads(capsys.readouterr().out)
    s = aio.load_snapshots(out)
    assert s.t.tolist() == [0.5, 1.0] and s.A.shape == (2, 16, 32)
    assert s.meta["params"]["h0"] == 3.0 and s.meta["grid"]["dx"] == 0.25
    assert s.meta["code_version"] and s.meta["stats"]["steps"] == summary["steps"] > 0
    assert abs(s.meta["stats"]["mass_h_rel_change"]) < 1e-13


def test_simulate_preset_with_checkpoint_resumes_bitwise(fake_core, tmp_path, monkeypatch):
    ref, out, ckpt = tmp_path / "ref.npz", tmp_path / "o.npz", tmp_path / "c.npz"
    base = ["B", *SMALL, "--t-end", "1.5", "--save-at", "0.5", "1.5"]
    assert fake_core.main([*base, "--out", str(ref)]) == 0
    calls = {"n": 0}
    real_step = FakeSimulator.step

    def dying_step(self, s, dt):
        calls["n"] += 1
        if calls["n"] == 20:
            raise FloatingPointError(f"stand-in divergence at t = {s.t:g}")
        return real_step(self, s, dt)

    monkeypatch.setattr(FakeSimulator, "step", dying_step)
    args = [*base, "--out", str(out), "--checkpoint", str(ckpt), "--checkpoint-every-steps", "6"]
    assert fake_core.main(args) == 3 and ckpt.exists() and not out.exists()
    assert fake_core.main(args) == 0 and not ckpt.exists()
    a, b = aio.load_snapshots(ref), aio.load_snapshots(out)
    assert np.array_equal(a.A, b.A) and np.array_equal(a.h, b.h)
    assert b.meta["stats"]["resumed_from"] > 0 and b.meta["stats"]["steps"] == a.meta["stats"][
        "steps"]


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
def test_simulate_bad_parameters_exit_2_with_reason(fake_core, capsys, extra, match):
    assert fake_core.main(["A", *SMALL, "--t-end", "1", *extra]) == 2
    import re

    assert re.search(match, capsys.readouterr().err)


def test_simulate_custom_requires_parameters_and_warns(fake_core, tmp_path, capsys):
    assert fake_core.main(["custom", "--alpha", "0.1", *SMALL, "--t-end", "1"]) == 2
    assert "--beta is required" in capsys.readouterr().err
    # outside the bistable range without --expect: a warning, recorded in the file
    out = tmp_path / "w.npz"
    rc = fake_core.main(["custom", "--alpha", "0.1", "--beta", "0.25", "--delta0", "1.2",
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


def test_add_parser_wires_into_a_parent_parser(fake_core):
    import argparse

    parent = argparse.ArgumentParser(prog="avalanches")
    fake_core.add_parser(parent.add_subparsers(dest="command", required=True))
    ns = parent.parse_args(["simulate", "A", "--save-at", "1", "2"])
    assert ns.fn is fake_core.main and ns.save_at == [1.0, 2.0] and ns.point == "A"


# --------------------------------------------------------------------------- the real core


@pytest.fixture(scope="module")
def core():
    return pytest.importorskip("numerics.avalanche")


def _small_A(core):
    return core.AvalancheParams.point_A(Lx=16.0, Ly=8.0, nx=48, ny=24)


def test_real_core_checkpointed_run_matches_simulator_run_bitwise(core, tmp_path):
    p = _small_A(core)
    ref = core.Simulator(p).run(core.initial_state(p), 3.0, (1.0, 3.0))
    ckpt = tmp_path / "c.npz"

    def killer(state, step):
        if step == 100:
            raise Abort

    with pytest.raises(Abort):
        aio.run_with_checkpoints(core.Simulator(p), core.initial_state(p), 3.0, (1.0, 3.0),
                                 ckpt, every_steps=30, callback=killer)
    res = aio.run_with_checkpoints(core.Simulator(p), core.initial_state(p), 3.0, (1.0, 3.0),
                                   ckpt, every_steps=30)
    assert res.resumed_from is not None and res.stats["steps"] == ref.n_steps
    assert np.array_equal(res.snapshots.t, ref.times)
    assert np.array_equal(res.snapshots.A, ref.A) and np.array_equal(res.snapshots.h, ref.h)
    assert res.stats["boundary_outflow"] == ref.outflow[-1]  # same sum, same order


def test_real_core_simulate_point_A_shortened(core, tmp_path, capsys):
    from avalanches import simulate

    out = tmp_path / "a.npz"
    rc = simulate.main(["A", "--nx", "48", "--ny", "24", "--Lx", "16", "--Ly", "8",
                        "--t-end", "2", "--no-progress", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    s = aio.load_snapshots(out)
    assert s.t.tolist() == [2.0] and s.meta["params"]["trigger"]["width"] == 5.0
    assert abs(s.meta["stats"]["mass_h_balance_rel"]) < 1e-13


def test_wall_clock_checkpoint_cadence(tmp_path):
    ckpt = tmp_path / "c.npz"
    p = _params()
    r = aio.run_with_checkpoints(FakeSimulator(p), fake_initial_state(p), 0.5, (0.5,), ckpt,
                                 every_seconds=0.0)
    assert r.stats["checkpoints_written"] == r.stats["steps"] + 1  # every step, then final
    meta, _ = aio._read_npz(ckpt, aio.CHECKPOINT_FORMAT)
    assert meta["complete"] and meta["stats"]["checkpoints_written"] == r.stats["steps"] + 1


def test_resume_refuses_another_scheme(tmp_path):
    ckpt = tmp_path / "c.npz"
    p = _params()
    aio.run_with_checkpoints(FakeSimulator(p), fake_initial_state(p), 0.2, (), ckpt)
    other = FakeSimulator(p)
    other.scheme = "other"
    with pytest.raises(aio.CheckpointMismatch):
        aio.run_with_checkpoints(other, fake_initial_state(p), 0.2, (), ckpt)
