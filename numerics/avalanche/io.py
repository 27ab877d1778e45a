"""Storing and resuming A-h avalanche runs (Eqs. 12-13): snapshot files and checkpoints.

File format (both snapshots and checkpoints): one ``.npz`` written with ``np.savez`` and read
with ``allow_pickle=False``. Arrays ``t`` (n,), ``A`` and ``h`` (n, ny, nx), float64, plus
``meta``: a 0-d unicode array holding a JSON object (parameters, grid, code version, run
statistics). Every write goes to a temporary file in the target folder, is fsync'ed, and is
moved into place with ``os.replace`` (:func:`numerics.support.atomic_savez`), so a reader
sees the old file or the new one, never a torn one; non-finite numbers in ``meta`` follow
:mod:`numerics.support.jsonio` (the strings "inf", "-inf", "nan", read back as floats).
Loaders check shapes, dtypes and finiteness and refuse NaN/inf fields.

Checkpoint/resume (``run_with_checkpoints``): the step sequence is a deterministic function of
the state alone -- each step is ``dt = simulator.stable_dt(state)``, shortened to land exactly
on the next save time -- and a checkpoint stores ``t``, ``A``, ``h`` bit for bit. A resumed run
therefore replays the same steps and ends with bitwise the same fields as an uninterrupted one.
The simulator must not carry history between steps (no step-size controller memory).

This module is part of ``numerics`` and must not import ``verification``: the code version
string is passed in by the caller.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..support import atomic_savez, dumps, jsonable, loads, progress_bar

FORMAT = "avalanches-snapshots/1"
CHECKPOINT_FORMAT = "avalanches-checkpoint/1"


class SimState(Protocol):
    """What the loop needs of ``numerics.avalanche.State``: time and the two (ny, nx) fields."""

    t: float
    A: np.ndarray
    h: np.ndarray


class SimulatorLike(Protocol):
    """What the loop needs of ``numerics.avalanche.Simulator``."""

    def step(self, state: Any, dt: float) -> Any: ...

    def stable_dt(self, state: Any) -> float: ...


@dataclass
class Snapshots:
    """Fields of Eqs. 12-13 at the saved times: ``A[i], h[i]`` at ``t[i]``; ``meta`` is JSON."""

    t: np.ndarray
    A: np.ndarray
    h: np.ndarray
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])


@dataclass
class RunResult:
    """What ``run_with_checkpoints`` returns."""

    state: Any
    snapshots: Snapshots
    stats: dict
    resumed_from: float | None = None


class CheckpointMismatch(ValueError):
    """A checkpoint file exists but belongs to a different run (parameters, times, grid)."""


# --------------------------------------------------------------------------- metadata


def run_metadata(params: Any, code_version: str, **extra: Any) -> dict:
    """The self-description written with every file: parameters, grid, code version."""
    p = jsonable(params)
    grid = {}
    if isinstance(p, dict):
        grid = {k: p[k] for k in ("Lx", "Ly", "nx", "ny") if k in p}
        if {"Lx", "nx"} <= grid.keys() and {"Ly", "ny"} <= grid.keys():
            grid["dx"] = grid["Lx"] / grid["nx"]
            grid["dy"] = grid["Ly"] / grid["ny"]
    meta = {"equations": "Aranson & Tsimring (2001) Eqs. 12-13", "params": p, "grid": grid,
            "code_version": code_version,
            "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    meta.update(jsonable(extra))
    return meta


def _meta_array(meta: dict) -> np.ndarray:
    return np.array(dumps(meta, sort_keys=True))


def _check_fields(t: np.ndarray, A: np.ndarray, h: np.ndarray, where: str) -> None:
    """Shapes (n,), (n, ny, nx), (n, ny, nx); all finite; h > 0 and A >= 0 (Eqs. 12-13)."""
    if t.ndim != 1 or A.ndim != 3 or A.shape != h.shape or A.shape[0] != t.shape[0]:
        raise ValueError(f"{where}: inconsistent shapes t{t.shape} A{A.shape} h{h.shape}")
    for name, a in (("t", t), ("A", A), ("h", h)):
        if a.dtype != np.float64:
            raise ValueError(f"{where}: {name} has dtype {a.dtype}, expected float64")
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0].tolist()
            raise ValueError(f"{where}: {name} has a non-finite value at index {bad}")
    if np.any(np.diff(t) <= 0):
        raise ValueError(f"{where}: snapshot times are not strictly increasing: {t.tolist()}")
    if h.size and h.min() <= 0:
        raise ValueError(f"{where}: h has a non-positive value (min {h.min():.3g})")
    if A.size and A.min() < 0:
        raise ValueError(f"{where}: A has a negative value (min {A.min():.3g})")


def save_snapshots(path: str | os.PathLike, snaps: Snapshots) -> Path:
    """Write ``snaps`` atomically; refuses NaN/inf or inconsistent shapes before writing."""
    t = np.asarray(snaps.t, dtype=np.float64)
    A = np.asarray(snaps.A, dtype=np.float64)
    h = np.asarray(snaps.h, dtype=np.float64)
    _check_fields(t, A, h, f"save {path}")
    meta = {**snaps.meta, "format": FORMAT}
    return atomic_savez(path, t=t, A=A, h=h, meta=_meta_array(meta))


def _read_npz(path: Path, fmt: str) -> tuple[dict, dict[str, np.ndarray]]:
    with np.load(path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    if "meta" not in data:
        raise ValueError(f"{path}: not an avalanches file (no meta record)")
    meta = loads(str(data.pop("meta")[()]))
    if meta.get("format") != fmt:
        raise ValueError(f"{path}: format {meta.get('format')!r}, expected {fmt!r}")
    return meta, data


def load_snapshots(path: str | os.PathLike) -> Snapshots:
    """Read a snapshot file, validating shapes, dtypes, finiteness and positivity."""
    path = Path(path)
    meta, d = _read_npz(path, FORMAT)
    for k in ("t", "A", "h"):
        if k not in d:
            raise ValueError(f"{path}: missing array {k!r}")
    _check_fields(d["t"], d["A"], d["h"], str(path))
    grid = meta.get("grid", {})
    if "nx" in grid and d["A"].shape[1:] != (grid["ny"], grid["nx"]):
        raise ValueError(f"{path}: fields {d['A'].shape[1:]} do not match grid "
                         f"(ny, nx) = ({grid['ny']}, {grid['nx']})")
    return Snapshots(d["t"], d["A"], d["h"], meta)


# --------------------------------------------------------------------------- stepping


def _with_time(state: Any, t: float) -> Any:
    """The same state stamped with time ``t`` (used to land exactly on a save time)."""
    if dataclasses.is_dataclass(state):
        return dataclasses.replace(state, t=t)
    return state._replace(t=t)  # NamedTuple


def next_dt(dt_stable: float, t: float, t_target: float) -> float:
    """Step to take from ``t`` towards ``t_target`` given the stability limit ``dt_stable``.

    Deterministic in (dt_stable, t, t_target), which makes a resumed run replay the same
    steps. Same rule as ``numerics.avalanche.Simulator.run`` (so both give bitwise the same
    fields): the stable step, or the remainder when the stable step reaches the target
    (within a relative 1e-12)."""
    if not (dt_stable > 0 and math.isfinite(dt_stable)):
        raise FloatingPointError(f"stable time step is {dt_stable!r} at t = {t:.6g}")
    r = t_target - t
    return r if dt_stable >= r * (1 - 1e-12) else dt_stable


def _landed(t: float, target: float) -> bool:
    return abs(t - target) <= 8.0 * np.finfo(float).eps * max(1.0, abs(target))


def _fingerprint(state: Any, t_end: float, save_at: Sequence[float], params: Any,
                 scheme: Any = None) -> str:
    """Identifies a run: parameters, scheme, target times, grid shape (resume only the same
    run)."""
    key = dumps({"params": params, "scheme": scheme, "t_end": float(t_end).hex(),
                 "save_at": [float(s).hex() for s in save_at],
                 "shape": list(np.shape(state.A))}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


@dataclass
class _Loop:
    """Mutable bookkeeping of one run: saved snapshots and statistics (dt_min, dt_max: range
    of the stable step limit; boundary_outflow: summed ``simulator.last_outflow``)."""

    t: list = field(default_factory=list)
    A: list = field(default_factory=list)
    h: list = field(default_factory=list)
    steps: int = 0
    dt_min: float = math.inf
    dt_max: float = 0.0
    wall_s: float = 0.0
    checkpoints_written: int = 0
    boundary_outflow: float = 0.0


    def stats(self) -> dict:
        return {"steps": self.steps, "dt_min": self.dt_min if self.steps else None,
                "dt_max": self.dt_max if self.steps else None, "wall_s": self.wall_s,
                "checkpoints_written": self.checkpoints_written,
                "boundary_outflow_hex": float(self.boundary_outflow).hex(),
                "boundary_outflow": self.boundary_outflow}


def write_checkpoint(path: str | os.PathLike, state: Any, loop: _Loop, fingerprint: str,
                     meta: dict | None = None, complete: bool = False) -> Path:
    """Full state (t, A, h bit for bit) plus the snapshots saved so far, atomically."""
    A, h = np.asarray(state.A, dtype=np.float64), np.asarray(state.h, dtype=np.float64)
    _check_fields(np.array([float(state.t)]), A[None], h[None], f"checkpoint {path}")
    ny, nx = A.shape
    snaps_t = np.array(loop.t, dtype=np.float64)
    snaps_A = np.array(loop.A, dtype=np.float64).reshape(-1, ny, nx)
    snaps_h = np.array(loop.h, dtype=np.float64).reshape(-1, ny, nx)
    loop.checkpoints_written += 1  # counting this one
    m = {**(meta or {}), "format": CHECKPOINT_FORMAT, "fingerprint": fingerprint,
         "complete": complete, "stats": loop.stats(), "t_hex": float(state.t).hex()}
    return atomic_savez(path, A=A, h=h, snap_t=snaps_t, snap_A=snaps_A, snap_h=snaps_h,
                        meta=_meta_array(m))


def read_checkpoint(path: str | os.PathLike, fingerprint: str) -> tuple[float, dict, _Loop, dict]:
    """(t, {A, h}, loop bookkeeping, meta) from a checkpoint of the run ``fingerprint``."""
    path = Path(path)
    meta, d = _read_npz(path, CHECKPOINT_FORMAT)
    if meta.get("fingerprint") != fingerprint:
        raise CheckpointMismatch(
            f"{path} belongs to a different run (fingerprint {meta.get('fingerprint')} != "
            f"{fingerprint}: parameters, t_end, save times or grid differ); remove it or "
            "choose another checkpoint path")
    t = float.fromhex(meta["t_hex"])
    _check_fields(np.array([t]), d["A"][None], d["h"][None], str(path))
    s = meta.get("stats", {})
    loop = _Loop(t=d["snap_t"].tolist(), A=list(d["snap_A"]), h=list(d["snap_h"]),
                 steps=int(s.get("steps", 0)), wall_s=float(s.get("wall_s", 0.0)),
                 dt_min=s.get("dt_min") or math.inf, dt_max=s.get("dt_max") or 0.0,
                 checkpoints_written=int(s.get("checkpoints_written", 0)),
                 boundary_outflow=float.fromhex(s.get("boundary_outflow_hex", "0x0p+0")))
    return t, {"A": d["A"], "h": d["h"]}, loop, meta


def _restore(state0: Any, t: float, fields: dict) -> Any:
    if dataclasses.is_dataclass(state0):
        return dataclasses.replace(state0, t=t, A=fields["A"], h=fields["h"])
    return state0._replace(t=t, A=fields["A"], h=fields["h"])


def _validate_times(t0: float, t_end: float, save_at: Sequence[float]) -> list[float]:
    s = [float(x) for x in save_at]
    if not t_end > t0:
        raise ValueError(f"t_end = {t_end} must exceed the initial time {t0}")
    if any(b <= a for a, b in zip(s, s[1:], strict=False)):
        raise ValueError(f"save times must be strictly increasing: {s}")
    if s and (s[0] < t0 or s[-1] > t_end):
        raise ValueError(f"save times {s} must lie in [t0, t_end] = [{t0}, {t_end}]")
    return s


def run_with_checkpoints(
    simulator: SimulatorLike,
    state: Any,
    t_end: float,
    save_at: Sequence[float] = (),
    checkpoint_path: str | os.PathLike | None = None,
    *,
    every_steps: int | None = None,
    every_seconds: float | None = None,
    params: Any = None,
    meta: dict | None = None,
    progress: bool | None = False,
    callback: Callable[[Any, int], None] | None = None,
    dt_min: float = 1e-9,
) -> RunResult:
    """Advance Eqs. 12-13 from ``state`` to ``t_end``, saving fields at ``save_at``.

    With ``checkpoint_path``, the full state is written there every ``every_steps`` steps
    and/or every ``every_seconds`` of wall time, and on Ctrl-C; if the file already holds a
    checkpoint of the same run (same ``params``, ``t_end``, ``save_at``, grid), the run
    resumes from it and ends with bitwise the same fields as an uninterrupted run. A
    checkpoint of another run raises ``CheckpointMismatch``. ``callback(state, step)`` is
    called after every step (an exception from it aborts the run without a checkpoint).
    A stable step below ``dt_min`` raises RuntimeError (time, and place/limit when the
    simulator offers ``dt_limits``). If the simulator reports ``last_outflow`` (net mass of h
    through the boundary in the last step) its sum is kept in ``stats["boundary_outflow"]``.
    """
    params = params if params is not None else getattr(simulator, "params", None)
    saves = _validate_times(float(state.t), t_end, save_at)
    fp = _fingerprint(state, t_end, saves, params, getattr(simulator, "scheme", None))
    loop, resumed_from = _Loop(), None
    if checkpoint_path is not None and Path(checkpoint_path).exists():
        t, fields, loop, _ = read_checkpoint(checkpoint_path, fp)
        state, resumed_from = _restore(state, t, fields), t
    pending = [s for s in saves if not any(_landed(s, x) for x in loop.t)]
    missed = [s for s in pending if s < float(state.t) and not _landed(s, float(state.t))]
    if missed:
        raise CheckpointMismatch(f"{checkpoint_path} is at t = {float(state.t)} but lacks the "
                                 f"snapshots at {missed}; remove it and rerun")
    state = _advance(simulator, state, t_end, pending, loop, checkpoint_path, fp,
                     every_steps, every_seconds, meta, progress, callback, dt_min)
    if checkpoint_path is not None:
        write_checkpoint(checkpoint_path, state, loop, fp, meta, complete=True)
    ny, nx = np.shape(state.A)
    snaps = Snapshots(np.array(loop.t, dtype=np.float64),
                      np.array(loop.A, dtype=np.float64).reshape(-1, ny, nx),
                      np.array(loop.h, dtype=np.float64).reshape(-1, ny, nx),
                      dict(meta or {}, stats=loop.stats()))
    return RunResult(state, snaps, loop.stats(), resumed_from)


def _stable_dt(simulator: SimulatorLike, state: Any, dt_min: float) -> float:
    """simulator.stable_dt, refusing a stalled run with the time, limit and place."""
    dt = float(simulator.stable_dt(state))
    if dt < dt_min:
        where = ""
        if hasattr(simulator, "dt_limits"):
            lim = simulator.dt_limits(state)
            xy = lim.where_rd if lim.binding == "reaction-diffusion" else lim.where_adv
            where = f": {lim.binding} limit binds at x = {xy[0]:.4g}, y = {xy[1]:.4g}"
        raise RuntimeError(f"run stalled at t = {float(state.t):.6g}: stable step {dt:.3g} < "
                           f"dt_min = {dt_min:.3g}{where}")
    return dt


def _advance(simulator, state, t_end, pending, loop, ckpt, fp, every_steps, every_seconds,
             meta, progress, callback, dt_min):
    """The stepping loop of ``run_with_checkpoints`` (see there)."""
    targets = sorted(set(pending) | {float(t_end)})
    last_ckpt, t_start = time.monotonic(), time.monotonic()
    wall0 = loop.wall_s
    # a bar only where asked and stderr is a terminal
    with progress_bar(state.t, t_end, enabled=None if progress else False) as bar:
        try:
            for target in targets:
                while float(state.t) < target:
                    t_old = float(state.t)
                    dt_stable = _stable_dt(simulator, state, dt_min)
                    dt = next_dt(dt_stable, t_old, target)
                    state = simulator.step(state, dt)
                    loop.boundary_outflow += float(getattr(simulator, "last_outflow", 0.0))
                    if dt == target - t_old:  # the last step onto a target: land exactly
                        state = _with_time(state, target)
                    loop.steps += 1
                    loop.dt_min = min(loop.dt_min, dt_stable)  # the limits, not the
                    loop.dt_max = max(loop.dt_max, dt_stable)  # shortened landing steps
                    bar.update(dt)
                    if callback is not None:
                        callback(state, loop.steps)
                    loop.wall_s = wall0 + time.monotonic() - t_start
                    due = (every_steps and loop.steps % every_steps == 0) or (
                        every_seconds is not None and
                        time.monotonic() - last_ckpt >= every_seconds)
                    if ckpt is not None and due:
                        write_checkpoint(ckpt, state, loop, fp, meta)
                        last_ckpt = time.monotonic()
                if target in pending:
                    loop.t.append(float(state.t))
                    loop.A.append(np.array(state.A, dtype=np.float64, copy=True))
                    loop.h.append(np.array(state.h, dtype=np.float64, copy=True))
        except KeyboardInterrupt:
            if ckpt is not None:
                write_checkpoint(ckpt, state, loop, fp, meta)
            raise
    loop.wall_s = wall0 + time.monotonic() - t_start
    return state
