"""Storing and resuming A-h avalanche runs (Eqs. 12-13): snapshot files and checkpoints.

File format (both snapshots and checkpoints): one ``.npz`` written with ``np.savez`` and read
with ``allow_pickle=False``. Snapshot files: arrays ``t`` (n,), ``A`` and ``h`` (n, ny, nx),
float64, plus ``meta``: a 0-d unicode array holding a JSON object (parameters, grid, code
version, run statistics). Every write goes to a temporary file in the target folder, is
fsync'ed, and is moved into place with ``os.replace`` (:func:`numerics.support.atomic_savez`),
so a reader sees the old file or the new one, never a torn one; non-finite numbers in ``meta``
follow :mod:`numerics.support.jsonio` (the strings "inf", "-inf", "nan", read back as floats).
Loaders check shapes, dtypes and finiteness and refuse NaN/inf fields.

Checkpoints (:class:`CheckpointTracker`, a tracker of the one time loop ``Simulator.run``):
one format, ``CHECKPOINT_FORMAT``. The file holds the state (``A``, ``h`` bit for bit, its time
as hex in meta), the loop's counters (steps, rejections, outflow as hex, wall time), what
every recording tracker has kept so far (arrays ``<tracker>.<key>``, JSON under
``meta["trackers"]``: snapshots, diagnostic rows, mass history) and the run's fingerprint
(:func:`run_fingerprint`: parameters, scheme, times, dt bounds, the initial fields, the
trackers' identities). It is written every ``every_steps`` steps and/or ``every_seconds`` of
wall time, on Ctrl-C (KeyboardInterrupt) and at the end. The step sequence is a function of
the state and the pending target times alone (each step is the stable step, shortened to land
on the next target; no controller memory), so a run resumed from a checkpoint replays the
same steps and ends bitwise equal to an uninterrupted one. A checkpoint of another run is
refused (:class:`CheckpointMismatch`).

This module is part of ``numerics`` and must not import ``verification``: the code version
string is passed in by the caller.
"""

from __future__ import annotations

import hashlib
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..support import atomic_savez, dumps, jsonable, loads
from .params import State
from .trackers import RunInfo, Tracker

FORMAT = "avalanches-snapshots/1"
CHECKPOINT_FORMAT = "avalanches-checkpoint/2"


@dataclass
class Snapshots:
    """Fields of Eqs. 12-13 at the saved times: ``A[i], h[i]`` at ``t[i]``; ``meta`` is JSON."""

    t: np.ndarray
    A: np.ndarray
    h: np.ndarray
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])


class CheckpointMismatch(ValueError):
    """A checkpoint file exists but belongs to a different run (parameters, scheme, times,
    grid, initial fields or trackers), or lacks what the run needs."""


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


def write_npz(path: str | os.PathLike, meta: dict, **arrays: np.ndarray) -> Path:
    """``arrays`` and the JSON record ``meta`` (with its "format") into one ``.npz``,
    atomically: the file layout of every avalanches data file (snapshots, checkpoints, the
    run cache)."""
    return atomic_savez(path, **arrays, meta=np.array(dumps(meta, sort_keys=True)))


def _check_fields(t: np.ndarray, A: np.ndarray, h: np.ndarray, where: str) -> None:
    """Shapes (n,), (n, ny, nx), (n, ny, nx); all finite; h > 0 and A >= 0 (Eqs. 12-13)."""
    if t.ndim != 1 or A.ndim != 3 or A.shape != h.shape or A.shape[0] != t.shape[0]:
        raise ValueError(f"{where}: inconsistent shapes t{t.shape} A{A.shape} h{h.shape}")
    if t.dtype != np.float64:
        raise ValueError(f"{where}: t has dtype {t.dtype}, expected float64")
    for name, a in (("A", A), ("h", h)):
        if a.dtype not in (np.float64, np.float32):
            raise ValueError(f"{where}: {name} has dtype {a.dtype}, expected float64 (or "
                             "float32: movie frames)")
    for name, a in (("t", t), ("A", A), ("h", h)):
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
    """Write ``snaps`` atomically; refuses NaN/inf or inconsistent shapes before writing.
    Fields are float64, or float32 where given so (movie frames)."""
    t = np.asarray(snaps.t, dtype=np.float64)
    kind = np.float32 if np.asarray(snaps.A).dtype == np.float32 else np.float64
    A = np.asarray(snaps.A, dtype=kind)
    h = np.asarray(snaps.h, dtype=kind)
    _check_fields(t, A, h, f"save {path}")
    meta = {**snaps.meta, "format": FORMAT}
    return write_npz(path, meta, t=t, A=A, h=h)


def read_npz(path: str | os.PathLike, fmt: str) -> tuple[dict, dict[str, np.ndarray]]:
    """(meta, arrays) of a file of :func:`write_npz` in format ``fmt`` (no pickle;
    ValueError for another file)."""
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
    meta, d = read_npz(path, FORMAT)
    for k in ("t", "A", "h"):
        if k not in d:
            raise ValueError(f"{path}: missing array {k!r}")
    _check_fields(d["t"], d["A"], d["h"], str(path))
    grid = meta.get("grid", {})
    if "nx" in grid and d["A"].shape[1:] != (grid["ny"], grid["nx"]):
        raise ValueError(f"{path}: fields {d['A'].shape[1:]} do not match grid "
                         f"(ny, nx) = ({grid['ny']}, {grid['nx']})")
    return Snapshots(d["t"], d["A"], d["h"], meta)


# --------------------------------------------------------------------------- checkpoints


def _digest(*arrays: np.ndarray) -> str:
    d = hashlib.sha256()
    for a in arrays:
        d.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return d.hexdigest()[:16]


def run_fingerprint(state0: Any, info: RunInfo, extra: Any = None) -> str:
    """Identifies a run (resume only the same run): parameters, scheme, start and end times,
    dt bounds, the initial fields, the identities of the trackers that shape or record it
    (their times) and ``extra`` (the caller's, e.g. a cache key)."""
    sim = info.simulator
    ids = sorted((tr.identity() for tr in info.trackers if tr.identity() is not None),
                 key=lambda d: d["name"])
    key = dumps({"params": getattr(sim, "params", None), "scheme": getattr(sim, "scheme", None),
                 "t0": float(info.t0).hex(), "t_end": float(info.t_end).hex(),
                 "dt_max": float(info.dt_max).hex(), "dt_min": float(info.dt_min).hex(),
                 "shape": list(np.shape(state0.A)), "fields0": _digest(state0.A, state0.h),
                 "trackers": ids, "extra": extra}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def read_checkpoint(path: str | os.PathLike) -> tuple[dict, dict[str, np.ndarray]]:
    """(meta, arrays) of a checkpoint file (format checked, no pickle)."""
    return read_npz(Path(path), CHECKPOINT_FORMAT)


class CheckpointTracker(Tracker):
    """Checkpoints of the run in ``path`` (module docstring): written every ``every_steps``
    steps and/or every ``every_seconds`` of wall time, on Ctrl-C, and at the end (unless
    ``at_end`` is False); a run started with an existing checkpoint of the same run resumes
    from it, one of another run raises CheckpointMismatch. ``identity`` enters the
    fingerprint; ``meta`` (JSON) is written with every checkpoint. ``written`` counts the
    checkpoints of the run (earlier processes included)."""

    name = "checkpoint"
    every_step = True
    order = 100  # last: it saves what the other trackers kept at this step

    def __init__(self, path: str | os.PathLike, every_steps: int | None = None,
                 every_seconds: float | None = None, *, identity: Any = None,
                 meta: dict | None = None, at_end: bool = True,
                 name: str | None = None) -> None:
        super().__init__((), name)
        if every_steps is not None and not (isinstance(every_steps, int) and every_steps > 0):
            raise ValueError(f"every_steps must be a positive integer, got {every_steps!r}")
        self.path = Path(path)
        self.every_steps, self.every_seconds = every_steps, every_seconds
        self.extra, self.meta, self.at_end = identity, dict(meta or {}), at_end
        self.fingerprint = ""
        self.written = 0
        self._ready = False  # set once resume() is through: never overwrite before that
        self._last = time.monotonic()

    def _saved(self, info: RunInfo) -> list[Tracker]:
        return [tr for tr in info.trackers if tr.identity() is not None]

    def resume(self, state: Any, info: RunInfo) -> State | None:
        self.fingerprint = run_fingerprint(state, info, self.extra)
        if not self.path.exists():
            self._ready = True
            return None
        meta, d = read_checkpoint(self.path)
        if meta.get("fingerprint") != self.fingerprint:
            raise CheckpointMismatch(
                f"{self.path} belongs to a different run (fingerprint {meta.get('fingerprint')}"
                f" != {self.fingerprint}: parameters, scheme, times, grid, initial fields or "
                "trackers differ); remove it or choose another checkpoint path")
        t = float.fromhex(meta["t_hex"])
        _check_fields(np.array([t]), d["A"][None], d["h"][None], str(self.path))
        info.restore(meta["info"])
        info.resumed_from = t
        self.written = int(meta.get("checkpoints_written", 0))
        for tr in self._saved(info):
            prefix = f"{tr.name}."
            tr.load({k[len(prefix):]: v for k, v in d.items() if k.startswith(prefix)},
                    meta["trackers"][tr.name])
            missed = [x for x in tr.pending() if x < t]
            if missed:
                raise CheckpointMismatch(f"{self.path} is at t = {t} but {tr.name} lacks the "
                                         f"times {missed}; remove it and rerun")
        self._ready = True
        return State(t, d["A"], d["h"])

    def start(self, state: Any, info: RunInfo) -> None:
        self._last = time.monotonic()

    def write(self, state: Any, info: RunInfo, complete: bool = False) -> Path:
        """The checkpoint of ``state`` and of what the trackers kept so far, atomically."""
        A, h = np.asarray(state.A, dtype=np.float64), np.asarray(state.h, dtype=np.float64)
        _check_fields(np.array([float(state.t)]), A[None], h[None], f"checkpoint {self.path}")
        arrays: dict[str, np.ndarray] = {"A": A, "h": h}
        kept: dict[str, dict] = {}
        for tr in self._saved(info):
            arr, kept[tr.name] = tr.save()
            arrays.update({f"{tr.name}.{k}": np.asarray(v) for k, v in arr.items()})
        self.written += 1  # counting this one
        m = {**self.meta, "format": CHECKPOINT_FORMAT, "fingerprint": self.fingerprint,
             "complete": complete, "t_hex": float(state.t).hex(), "info": info.counters(),
             "trackers": kept, "checkpoints_written": self.written}
        path = write_npz(self.path, m, **arrays)
        self._last = time.monotonic()
        return path

    def step(self, state: Any, info: RunInfo) -> None:
        if (self.every_steps and info.n_steps % self.every_steps == 0) or (
                self.every_seconds is not None
                and time.monotonic() - self._last >= self.every_seconds):
            self.write(state, info)

    def finish(self, state: Any, info: RunInfo) -> None:
        if self.at_end:
            self.write(state, info, complete=True)

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        if isinstance(error, KeyboardInterrupt) and self._ready:
            self.write(state, info)
