"""Trackers of the A-h run loop (``Simulator.run``, Eqs. 12-13): what a run records.

The design follows py-pde's Controller and trackers: the loop owns the state and the step
sequence, the trackers look at the states it hands them. A tracker names the times it wants
(``times``; the loop lands on each exactly and stamps the state with it) and whether it wants
every step (``every_step``). The loop's targets are the union of all trackers' pending times
and t_end, so a tracker's times shape the step sequence; whatever else it does does not.

Hooks, called by the loop (the base class does nothing):
  resume(state, info)       first of all; may return the State to start from instead of
                            ``state`` (:class:`numerics.avalanche.io.CheckpointTracker`)
  start(state, info)        once, before the first step
  handle(state, info)       at each of ``times`` the run reaches (one equal to the start time
                            at the start); ``n_done`` counts the handled ones
  step(state, info)         after every step, when ``every_step``
  finish(state, info)       after the last step
  abort(state, info, err)   when an exception leaves the loop (Ctrl-C: the checkpoint writes)
  save() / load(...)        what it recorded so far, as arrays and JSON, for a checkpoint
  identity()                what it adds to the run's fingerprint; None (the default for a
                            tracker without times): it neither shapes nor records the run,
                            and a checkpoint neither saves nor restores it

Rules. A tracker must not modify the state it is given. The arrays of that state are
usually one of the loop's two alternating pairs, overwritten two steps later: a tracker that
keeps fields copies them; one that keeps the State objects themselves sets ``keeps_state``
(then the loop gives every step new arrays). Names key the checkpoint: they must be distinct.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..support import block_mean, progress_bar


@dataclass
class RunInfo:
    """What the loop tells its trackers: the run's settings and counters so far.

    outflow: cumulative net boundary outflow of h (out at x = Lx minus in at x = 0, times dt
    dy), so that mass + outflow is conserved to round-off; dt_limit_min/max: range of the
    stable step limit min(reaction-diffusion, advection) over the steps (not of the steps,
    which dt_max and the landing on target times shorten)."""

    simulator: Any
    t0: float
    t_end: float
    trackers: list
    dt_max: float = math.inf
    dt_min: float = 0.0
    n_steps: int = 0
    n_rejected: int = 0
    outflow: float = 0.0
    dt: float = 0.0
    dt_limit_min: float = math.inf
    dt_limit_max: float = 0.0
    resumed_from: float | None = None
    state: Any = None  # the run's current state: the last accepted step (or the start)
    wall_before: float = 0.0  # wall seconds of the run before this process resumed it
    clock0: float = field(default_factory=time.perf_counter)

    @property
    def wall_s(self) -> float:
        """Wall seconds spent in the loop (earlier, checkpointed parts included)."""
        return self.wall_before + time.perf_counter() - self.clock0

    def record_step(self, dt: float, dt_limit: float, rejected: int, outflow: float) -> None:
        self.n_steps += 1
        self.n_rejected += rejected
        self.outflow += outflow
        self.dt = dt
        self.dt_limit_min = min(self.dt_limit_min, dt_limit)
        self.dt_limit_max = max(self.dt_limit_max, dt_limit)

    def counters(self) -> dict:
        """The counters as JSON (floats as hex, bit for bit), for a checkpoint."""
        return {"n_steps": self.n_steps, "n_rejected": self.n_rejected,
                "outflow": self.outflow.hex(), "dt": float(self.dt).hex(),
                "dt_limit_min": self.dt_limit_min.hex(), "dt_limit_max": self.dt_limit_max.hex(),
                "wall_s": self.wall_s}

    def restore(self, c: dict) -> None:
        """Counters from :meth:`counters`; the wall clock continues from the saved time."""
        self.n_steps, self.n_rejected = int(c["n_steps"]), int(c["n_rejected"])
        self.outflow, self.dt = float.fromhex(c["outflow"]), float.fromhex(c["dt"])
        self.dt_limit_min = float.fromhex(c["dt_limit_min"])
        self.dt_limit_max = float.fromhex(c["dt_limit_max"])
        self.wall_before, self.clock0 = float(c["wall_s"]), time.perf_counter()


def check_times(times: Sequence[float], what: str = "times") -> tuple[float, ...]:
    """``times`` as finite floats, strictly increasing (ValueError otherwise)."""
    ts = tuple(float(t) for t in times)
    if not all(math.isfinite(t) for t in ts):
        raise ValueError(f"{what} must be finite: {list(ts)}")
    if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise ValueError(f"{what} must be strictly increasing: {list(ts)}")
    return ts


class Tracker:
    """Base of the trackers (module docstring): records nothing, wants no time."""

    name = "tracker"
    every_step = False
    keeps_state = False
    order = 0  # the loop calls trackers sorted by order (the checkpoint last)

    def __init__(self, times: Sequence[float] = (), name: str | None = None) -> None:
        self.times = check_times(times, f"{type(self).__name__} times")
        if name is not None:
            self.name = name
        self.n_done = 0

    def pending(self) -> tuple[float, ...]:
        return self.times[self.n_done:]

    def resume(self, state: Any, info: RunInfo) -> Any:
        return None

    def start(self, state: Any, info: RunInfo) -> None:
        pass

    def handle(self, state: Any, info: RunInfo) -> None:
        pass

    def step(self, state: Any, info: RunInfo) -> None:
        pass

    def finish(self, state: Any, info: RunInfo) -> None:
        pass

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        pass

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        return {}, {"n_done": self.n_done}

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        self.n_done = int(data["n_done"])

    def identity(self) -> dict | None:
        if not self.times:
            return None
        return {"kind": type(self).__name__, "name": self.name,
                "times": [t.hex() for t in self.times]}


class SnapshotTracker(Tracker):
    """Copies of A and h at ``times``, with the step count and wall time at each.

    ``coarsen`` = k > 1 keeps the means over k x k blocks of cells instead (k must divide nx
    and ny: the frames of a movie), ``dtype`` the kept precision (float32 halves a frame)."""

    name = "snapshots"

    def __init__(self, times: Sequence[float], name: str | None = None, coarsen: int = 1,
                 dtype: Any = np.float64) -> None:
        super().__init__(times, name)
        if int(coarsen) != coarsen or coarsen < 1:
            raise ValueError(f"coarsen must be a whole number >= 1, got {coarsen}")
        self.coarsen, self.dtype = int(coarsen), np.dtype(dtype)
        if self.dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
            raise ValueError(f"dtype must be float32 or float64, got {self.dtype}")
        self._t = np.empty(0)
        self._A = self._h = np.empty((0, 0, 0), dtype=self.dtype)
        self._steps = np.empty(0, dtype=np.int64)
        self._wall = np.empty(0)

    def _allocate(self, shape: tuple[int, int]) -> None:
        n = len(self.times)
        self._t, self._wall = np.full(n, np.nan), np.full(n, np.nan)
        self._A = np.empty((n, *shape), dtype=self.dtype)
        self._h = np.empty((n, *shape), dtype=self.dtype)
        self._steps = np.zeros(n, dtype=np.int64)

    def _kept_shape(self, shape: tuple[int, int]) -> tuple[int, int]:
        ny, nx = shape
        k = self.coarsen
        if ny % k or nx % k:
            raise ValueError(f"{self.name}: coarsen = {k} must divide the grid (ny, nx) = "
                             f"{(ny, nx)}")
        return ny // k, nx // k

    def _keep(self, u: np.ndarray) -> np.ndarray:
        return u if self.coarsen == 1 else block_mean(u, self.coarsen)

    def identity(self) -> dict | None:
        ident = super().identity()
        if ident is not None and (self.coarsen != 1 or self.dtype != np.float64):
            ident.update(coarsen=self.coarsen, dtype=self.dtype.name)
        return ident

    def start(self, state: Any, info: RunInfo) -> None:
        shape = self._kept_shape(np.shape(state.A))
        if self._A.shape[1:] != shape:
            self._allocate(shape)

    def handle(self, state: Any, info: RunInfo) -> None:
        k = self.n_done
        self._t[k], self._steps[k], self._wall[k] = state.t, info.n_steps, info.wall_s
        self._A[k], self._h[k] = self._keep(state.A), self._keep(state.h)  # copies

    @property
    def t(self) -> np.ndarray:
        return self._t[:self.n_done]

    @property
    def A(self) -> np.ndarray:
        return self._A[:self.n_done]

    @property
    def h(self) -> np.ndarray:
        return self._h[:self.n_done]

    @property
    def n_steps(self) -> np.ndarray:
        """Steps of the run up to each kept time."""
        return self._steps[:self.n_done]

    @property
    def wall_s(self) -> np.ndarray:
        """Wall seconds of the run up to each kept time."""
        return self._wall[:self.n_done]

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, data = super().save()
        arrays.update(t=self.t, A=self.A, h=self.h, n_steps=self.n_steps, wall_s=self.wall_s)
        return arrays, data

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        super().load(arrays, data)
        self._allocate(arrays["A"].shape[1:])
        k = self.n_done
        for dst, key in ((self._t, "t"), (self._A, "A"), (self._h, "h"),
                         (self._steps, "n_steps"), (self._wall, "wall_s")):
            dst[:k] = arrays[key]


class DiagnosticsTracker(Tracker):
    """``rows``: fn(state), a dict of JSON-ready numbers, at each of ``times``."""

    name = "diagnostics"

    def __init__(self, fn: Callable[[Any], dict], times: Sequence[float],
                 name: str | None = None) -> None:
        super().__init__(times, name)
        self.fn = fn
        self.rows: list[dict] = []

    def handle(self, state: Any, info: RunInfo) -> None:
        self.rows.append(self.fn(state))

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, data = super().save()
        return arrays, {**data, "rows": self.rows}

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        super().load(arrays, data)
        self.rows = list(data["rows"])


@dataclass
class MassHistory:
    """Mass sum h dx dy (``total``) and cumulative boundary outflow at times ``t`` (the start
    and after every step): ``budget`` = total + outflow is conserved to round-off."""

    t: np.ndarray
    total: np.ndarray
    outflow: np.ndarray

    @property
    def budget(self) -> np.ndarray:
        return self.total + self.outflow


class MassTracker(Tracker):
    """The mass of h and the cumulative boundary outflow at the start and after every step."""

    name = "mass"
    every_step = True

    def __init__(self, name: str | None = None) -> None:
        super().__init__((), name)
        self._t: list[float] = []
        self._m: list[float] = []
        self._out: list[float] = []
        self._steps: list[int] = []

    def _record(self, state: Any, info: RunInfo) -> None:
        self._t.append(float(state.t))
        self._m.append(info.simulator.mass(state))
        self._out.append(info.outflow)
        self._steps.append(info.n_steps)

    def start(self, state: Any, info: RunInfo) -> None:
        if not self._steps or self._steps[-1] < info.n_steps:  # a resume: the state's entry
            self._record(state, info)

    def step(self, state: Any, info: RunInfo) -> None:
        self._record(state, info)

    def history(self) -> MassHistory:
        return MassHistory(np.array(self._t), np.array(self._m), np.array(self._out))

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, data = super().save()
        arrays.update(t=np.array(self._t), mass=np.array(self._m),
                      outflow=np.array(self._out), n_steps=np.array(self._steps, dtype=np.int64))
        return arrays, data

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        super().load(arrays, data)
        self._t, self._m = arrays["t"].tolist(), arrays["mass"].tolist()
        self._out, self._steps = arrays["outflow"].tolist(), arrays["n_steps"].tolist()

    def identity(self) -> dict:
        return {"kind": type(self).__name__, "name": self.name}


class ProgressTracker(Tracker):
    """A progress bar over simulated time (:func:`numerics.support.progress_bar`); enabled
    None shows it only when stderr is a terminal."""

    name = "progress"
    every_step = True
    order = -10

    def __init__(self, desc: str | None = None, enabled: bool | None = True,
                 name: str | None = None) -> None:
        super().__init__((), name)
        self.desc, self.enabled = desc, enabled
        self._bar: Any = None
        self._t = 0.0

    def start(self, state: Any, info: RunInfo) -> None:
        self._bar = progress_bar(state.t, info.t_end, desc=self.desc, enabled=self.enabled)
        self._t = float(state.t)

    def step(self, state: Any, info: RunInfo) -> None:
        self._bar.update(state.t - self._t)
        self._t = float(state.t)

    def finish(self, state: Any, info: RunInfo) -> None:
        if self._bar is not None:
            self._bar.close()

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        self.finish(state, info)


class CallbackTracker(Tracker):
    """fn(state, info) after every step, or at ``times`` only. ``keeps_state`` (default True:
    fn may keep the states it is given) makes every step's state own new arrays."""

    name = "callback"

    def __init__(self, fn: Callable[[Any, RunInfo], None], times: Sequence[float] | None = None,
                 keeps_state: bool = True, name: str | None = None) -> None:
        super().__init__(() if times is None else times, name)
        self.fn = fn
        self.every_step = times is None
        self.keeps_state = keeps_state

    def handle(self, state: Any, info: RunInfo) -> None:
        self.fn(state, info)

    def step(self, state: Any, info: RunInfo) -> None:
        self.fn(state, info)
