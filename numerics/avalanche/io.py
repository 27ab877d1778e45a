"""Storing and resuming A-h avalanche runs (Eqs. 12-13): snapshot files and checkpoints.

Both are one ``.npz`` of arrays and a JSON record ``meta``, written atomically (a reader sees
the old file or the new one, never a torn one) and read without pickle; loaders check shapes,
dtypes and finiteness and refuse NaN/inf fields. :class:`Snapshots` are the fields at the
saved times (format ``FORMAT``). :class:`CheckpointTracker`, a tracker of the one time loop
``Simulator.run``, writes checkpoints (format ``CHECKPOINT_FORMAT``): the state bit for bit,
the loop's counters, what the recording trackers kept and the run's fingerprint
(:func:`run_fingerprint`). Since a step depends only on the state and the pending target
times, a resumed run replays the same steps and ends bitwise equal to an uninterrupted one;
a checkpoint of another run is refused (:class:`CheckpointMismatch`). The file layout is on
the documentation's page of the A-h simulator.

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
__all__ = ["CHECKPOINT_FORMAT", "FORMAT", "CheckpointMismatch", "CheckpointTracker",
           "Snapshots", "load_snapshots", "read_checkpoint", "read_npz", "run_fingerprint",
           "run_metadata", "save_snapshots", "write_npz"]


@dataclass
class Snapshots:
    """Fields of Eqs. 12-13 at the saved times: ``A[i], h[i]`` at ``t[i]``.

    Attributes:
        t: the times, (n,).
        A: A at the times, (n, ny, nx).
        h: h at the times, (n, ny, nx).
        meta: the JSON record (parameters, grid, code version, run statistics).
    """

    t: np.ndarray
    A: np.ndarray
    h: np.ndarray
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])


class CheckpointMismatch(ValueError):
    """A checkpoint file exists but belongs to another run, or lacks what the run needs.

    Another run: other parameters, scheme, times, grid, initial fields or trackers.
    """


# --------------------------------------------------------------------------- metadata


def run_metadata(params: Any, code_version: str, **extra: Any) -> dict:
    """The self-description written with every file: parameters, grid, code version.

    Args:
        params: the parameters (anything :func:`numerics.support.jsonable` takes).
        code_version: the code version string.
        **extra: further JSON-ready entries.

    Returns:
        The JSON-ready dict (with the equations, the grid spacings and the creation time).
    """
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
    """Write arrays and a JSON record into one ``.npz``, atomically.

    The file layout of every avalanches data file (snapshots, checkpoints, the run cache).

    Args:
        path: the file.
        meta: the JSON record, with its "format".
        **arrays: the arrays by name.

    Returns:
        The path written.
    """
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

    Args:
        path: the file.
        snaps: the snapshots; fields float64, or float32 where given so (movie frames).

    Returns:
        The path written.

    Raises:
        ValueError: inconsistent shapes, a bad dtype, a non-finite, negative A or
            non-positive h value, or times that do not increase.
    """
    t = np.asarray(snaps.t, dtype=np.float64)
    kind = np.float32 if np.asarray(snaps.A).dtype == np.float32 else np.float64
    A = np.asarray(snaps.A, dtype=kind)
    h = np.asarray(snaps.h, dtype=kind)
    _check_fields(t, A, h, f"save {path}")
    meta = {**snaps.meta, "format": FORMAT}
    return write_npz(path, meta, t=t, A=A, h=h)


def read_npz(path: str | os.PathLike, fmt: str) -> tuple[dict, dict[str, np.ndarray]]:
    """Read a file of :func:`write_npz` (no pickle).

    Args:
        path: the file.
        fmt: the format its record must name.

    Returns:
        (meta, arrays): the JSON record and the arrays by name.

    Raises:
        ValueError: no record, or another format.
    """
    with np.load(path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    if "meta" not in data:
        raise ValueError(f"{path}: not an avalanches file (no meta record)")
    meta = loads(str(data.pop("meta")[()]))
    if meta.get("format") != fmt:
        raise ValueError(f"{path}: format {meta.get('format')!r}, expected {fmt!r}")
    return meta, data


def load_snapshots(path: str | os.PathLike) -> Snapshots:
    """Read a snapshot file, validating shapes, dtypes, finiteness and positivity.

    Args:
        path: the file.

    Returns:
        The :class:`Snapshots`.

    Raises:
        ValueError: another format, a missing array or invalid fields.
    """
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
    """Identify a run, so that a checkpoint resumes only the same run.

    Args:
        state0: the initial state.
        info: the run's settings (simulator, times, step bounds, trackers).
        extra: the caller's part, e.g. a cache key.

    Returns:
        A 16-hex-digit digest of the parameters, scheme, start and end times, step bounds,
        the initial fields, the identities of the trackers that shape or record the run
        and ``extra``.
    """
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
    """Read a checkpoint file (format checked, no pickle).

    Args:
        path: the file.

    Returns:
        (meta, arrays) as :func:`read_npz`.
    """
    return read_npz(Path(path), CHECKPOINT_FORMAT)


class CheckpointTracker(Tracker):
    """Checkpoints of the run in ``path``, and the resume from one.

    A checkpoint is written every ``every_steps`` steps and/or every ``every_seconds`` of
    wall time, on Ctrl-C, and at the end. A run started with an existing checkpoint of the
    same run resumes from it; one of another run raises :class:`CheckpointMismatch`.
    ``written`` counts the checkpoints of the run (earlier processes included).

    Args:
        path: the checkpoint file.
        every_steps: write every this many steps (None: not by steps).
        every_seconds: write every this many wall seconds (None: not by time).
        identity: the caller's part of the fingerprint (:func:`run_fingerprint`).
        meta: a JSON record written with every checkpoint.
        at_end: write one at the end of the run.
        name: its name (default "checkpoint").

    Raises:
        ValueError: ``every_steps`` not a positive integer.
    """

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
        """The state of an existing checkpoint of this run, the counters and trackers restored.

        Args:
            state: the run's initial state.
            info: the run's settings and counters (restored from the checkpoint).

        Returns:
            The checkpoint's state, or None without a checkpoint file.

        Raises:
            CheckpointMismatch: the file belongs to another run or lacks a tracker's times.
        """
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
        """Start the wall clock of ``every_seconds``.

        Args:
            state: the run's current state.
            info: the run's settings and counters.
        """
        self._last = time.monotonic()

    def write(self, state: Any, info: RunInfo, complete: bool = False) -> Path:
        """Write the checkpoint of ``state`` and of what the trackers kept so far, atomically.

        Args:
            state: the state to save.
            info: the run's settings and counters.
            complete: mark it as the end of the run.

        Returns:
            The path written.
        """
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
        """Write a checkpoint when ``every_steps`` or ``every_seconds`` says so.

        Args:
            state: the run's current state.
            info: the run's settings and counters.
        """
        if (self.every_steps and info.n_steps % self.every_steps == 0) or (
                self.every_seconds is not None
                and time.monotonic() - self._last >= self.every_seconds):
            self.write(state, info)

    def finish(self, state: Any, info: RunInfo) -> None:
        """Write the final checkpoint (``at_end``), marked complete.

        Args:
            state: the run's current state.
            info: the run's settings and counters.
        """
        if self.at_end:
            self.write(state, info, complete=True)

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        """On Ctrl-C (KeyboardInterrupt), write a checkpoint of the last accepted state.

        Args:
            state: the run's current state.
            info: the run's settings and counters.
            error: the exception leaving the loop.
        """
        if isinstance(error, KeyboardInterrupt) and self._ready:
            self.write(state, info)
