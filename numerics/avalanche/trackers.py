"""Trackers of the A-h run loop (:meth:`numerics.avalanche.simulator.Simulator.run`).

What a run of Eqs. 12-13 records, built like py-pde's Controller and trackers: the loop owns
the state and the step sequence, the trackers look at the states it hands them. A tracker
names the times it wants (``times``; the loop lands on each exactly) and whether it wants
every step (``every_step``); the loop calls its hooks (:class:`Tracker`) and tells it the
run's settings and counters (:class:`RunInfo`). A tracker must not modify the state it is
given, and copies the fields it keeps (or sets ``keeps_state``); names key the checkpoint.

Classes: :class:`Tracker` (the base: records nothing), :class:`SnapshotTracker` (copies of A
and h), :class:`DiagnosticsTracker` (a function of the state), :class:`MassTracker` (the
mass budget, a :class:`MassHistory`), :class:`ProgressTracker` (a progress bar),
:class:`CallbackTracker` (any function). Checkpoints are
:class:`numerics.avalanche.io.CheckpointTracker`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..support import block_mean, progress_bar

__all__ = ["CallbackTracker", "DiagnosticsTracker", "MassHistory", "MassTracker",
           "ProgressTracker", "RunInfo", "SnapshotTracker", "Tracker", "check_times"]


@dataclass
class RunInfo:
    """What the loop tells its trackers: the run's settings and counters so far.

    Attributes:
        simulator: the :class:`~numerics.avalanche.simulator.Simulator` that runs.
        t0: the start time.
        t_end: the final time.
        trackers: the run's trackers, in the order the loop calls them.
        dt_max: the largest step.
        dt_min: the smallest stable limit before the run stops.
        n_steps: accepted steps so far.
        n_rejected: rejected (and retried) steps so far.
        outflow: cumulative net boundary outflow of h (out at x = Lx minus in at x = 0,
            times dt dy): mass + outflow is conserved to round-off.
        dt: the last step.
        dt_limit_min: smallest stable limit min(reaction-diffusion, advection) so far (of
            the limit, not of the steps, which ``dt_max`` and the targets shorten).
        dt_limit_max: largest stable limit so far.
        resumed_from: the time a checkpoint resumed the run at (None: not resumed).
        state: the run's current state, the last accepted step (or the start).
        wall_before: wall seconds of the run before this process resumed it.
        clock0: the ``time.perf_counter`` reading at the start of this process's part.
    """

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
        """Count one accepted step (called by the loop).

        Args:
            dt: the step taken.
            dt_limit: the stable limit at its start.
            rejected: how many times it was rejected and halved first.
            outflow: its net boundary outflow of h (times dt dy).
        """
        self.n_steps += 1
        self.n_rejected += rejected
        self.outflow += outflow
        self.dt = dt
        self.dt_limit_min = min(self.dt_limit_min, dt_limit)
        self.dt_limit_max = max(self.dt_limit_max, dt_limit)

    def counters(self) -> dict:
        """The counters as JSON, for a checkpoint.

        Returns:
            A dict of the counters, floats as hex (bit for bit), and the wall time.
        """
        return {"n_steps": self.n_steps, "n_rejected": self.n_rejected,
                "outflow": self.outflow.hex(), "dt": float(self.dt).hex(),
                "dt_limit_min": self.dt_limit_min.hex(), "dt_limit_max": self.dt_limit_max.hex(),
                "wall_s": self.wall_s}

    def restore(self, c: dict) -> None:
        """Counters from :meth:`counters`; the wall clock continues from the saved time.

        Args:
            c: a dict of :meth:`counters`.
        """
        self.n_steps, self.n_rejected = int(c["n_steps"]), int(c["n_rejected"])
        self.outflow, self.dt = float.fromhex(c["outflow"]), float.fromhex(c["dt"])
        self.dt_limit_min = float.fromhex(c["dt_limit_min"])
        self.dt_limit_max = float.fromhex(c["dt_limit_max"])
        self.wall_before, self.clock0 = float(c["wall_s"]), time.perf_counter()


def check_times(times: Sequence[float], what: str = "times") -> tuple[float, ...]:
    """Check a tracker's times.

    Args:
        times: the times.
        what: how the error message names them.

    Returns:
        ``times`` as a tuple of floats.

    Raises:
        ValueError: a time is not finite or the times do not strictly increase.
    """
    ts = tuple(float(t) for t in times)
    if not all(math.isfinite(t) for t in ts):
        raise ValueError(f"{what} must be finite: {list(ts)}")
    if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise ValueError(f"{what} must be strictly increasing: {list(ts)}")
    return ts


class Tracker:
    """Base of the trackers: records nothing; wants no time unless given ``times``.

    The loop calls the hooks in this order: :meth:`resume`, :meth:`start`, then
    :meth:`handle` at each of ``times`` and :meth:`step` after every step (if
    ``every_step``), and :meth:`finish` at the end or :meth:`abort` when an exception leaves
    the loop. A subclass overrides what it needs; class attributes: ``name`` (distinct in a
    run), ``every_step``, ``keeps_state`` (the tracker keeps the State objects it is given,
    so the loop gives every step new arrays) and ``order`` (the loop calls trackers sorted
    by it; the checkpoint last).

    Args:
        times: the times it wants, strictly increasing.
        name: its name (default: the class's ``name``).
    """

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
        """The times not handled yet.

        Returns:
            The tuple of the pending times.
        """
        return self.times[self.n_done:]

    def resume(self, state: Any, info: RunInfo) -> Any:
        """First hook of a run; may return the state to start from instead of ``state``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.

        Returns:
            None (the base), or the state to resume from (a checkpoint).
        """
        return None

    def start(self, state: Any, info: RunInfo) -> None:
        """Once, before the first step.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """

    def handle(self, state: Any, info: RunInfo) -> None:
        """At each of ``times`` the run reaches (``n_done`` counts the handled ones).

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """

    def step(self, state: Any, info: RunInfo) -> None:
        """After every step, when ``every_step``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """

    def finish(self, state: Any, info: RunInfo) -> None:
        """After the last step.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        """When an exception leaves the loop (Ctrl-C included).

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
            error: the exception.
        """

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        """What it recorded so far, for a checkpoint.

        Returns:
            (arrays, JSON-ready dict); the base saves ``n_done``.
        """
        return {}, {"n_done": self.n_done}

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        """Restore what :meth:`save` returned.

        Args:
            arrays: the saved arrays.
            data: the saved JSON dict.
        """
        self.n_done = int(data["n_done"])

    def identity(self) -> dict | None:
        """What the tracker adds to the run's fingerprint.

        Returns:
            Its kind, name and times (as hex); None for a tracker without times: it neither
            shapes nor records the run, and a checkpoint neither saves nor restores it.
        """
        if not self.times:
            return None
        return {"kind": type(self).__name__, "name": self.name,
                "times": [t.hex() for t in self.times]}


class SnapshotTracker(Tracker):
    """Copies of A and h at ``times``, with the step count and wall time at each.

    Args:
        times: the times to keep, strictly increasing.
        name: its name (default "snapshots").
        coarsen: k > 1 keeps the means over k x k blocks of cells instead (k must divide nx
            and ny: the frames of a movie).
        dtype: the kept precision, float64 or float32 (which halves a frame).

    Raises:
        ValueError: a bad ``coarsen`` or ``dtype``.
    """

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
        """As :meth:`Tracker.identity`, plus ``coarsen`` and ``dtype`` where not the default.

        Returns:
            The identity dict, or None without times.
        """
        ident = super().identity()
        if ident is not None and (self.coarsen != 1 or self.dtype != np.float64):
            ident.update(coarsen=self.coarsen, dtype=self.dtype.name)
        return ident

    def start(self, state: Any, info: RunInfo) -> None:
        """Allocate the kept frames for the grid of ``state``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        shape = self._kept_shape(np.shape(state.A))
        if self._A.shape[1:] != shape:
            self._allocate(shape)

    def handle(self, state: Any, info: RunInfo) -> None:
        """Keep a copy of A and h (coarsened if asked), the step count and the wall time.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        k = self.n_done
        self._t[k], self._steps[k], self._wall[k] = state.t, info.n_steps, info.wall_s
        self._A[k], self._h[k] = self._keep(state.A), self._keep(state.h)  # copies

    @property
    def t(self) -> np.ndarray:
        """The kept times."""
        return self._t[:self.n_done]

    @property
    def A(self) -> np.ndarray:
        """The kept A, shape (n, ny, nx), or the block means (each size divided by ``coarsen``)."""
        return self._A[:self.n_done]

    @property
    def h(self) -> np.ndarray:
        """The kept h, likewise."""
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
        """The kept frames, times, step counts and wall times, for a checkpoint.

        Returns:
            (arrays, JSON-ready dict).
        """
        arrays, data = super().save()
        arrays.update(t=self.t, A=self.A, h=self.h, n_steps=self.n_steps, wall_s=self.wall_s)
        return arrays, data

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        """Restore what :meth:`save` returned.

        Args:
            arrays: the saved arrays.
            data: the saved JSON dict.
        """
        super().load(arrays, data)
        self._allocate(arrays["A"].shape[1:])
        k = self.n_done
        for dst, key in ((self._t, "t"), (self._A, "A"), (self._h, "h"),
                         (self._steps, "n_steps"), (self._wall, "wall_s")):
            dst[:k] = arrays[key]


class DiagnosticsTracker(Tracker):
    """Diagnostics of the state at ``times``: ``rows`` collects ``fn(state)``, one per time.

    Args:
        fn: a function of the state returning a dict of JSON-ready numbers.
        times: the times, strictly increasing.
        name: its name (default "diagnostics").
    """

    name = "diagnostics"

    def __init__(self, fn: Callable[[Any], dict], times: Sequence[float],
                 name: str | None = None) -> None:
        super().__init__(times, name)
        self.fn = fn
        self.rows: list[dict] = []

    def handle(self, state: Any, info: RunInfo) -> None:
        """Append ``fn(state)`` to ``rows``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self.rows.append(self.fn(state))

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        """The rows so far, for a checkpoint.

        Returns:
            (arrays, JSON-ready dict with the rows).
        """
        arrays, data = super().save()
        return arrays, {**data, "rows": self.rows}

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        """Restore what :meth:`save` returned.

        Args:
            arrays: the saved arrays.
            data: the saved JSON dict.
        """
        super().load(arrays, data)
        self.rows = list(data["rows"])


@dataclass
class MassHistory:
    """The mass budget of a run, at the start and after every step.

    Attributes:
        t: the times.
        total: the mass, the sum of h dx dy.
        outflow: the cumulative net boundary outflow of h.
    """

    t: np.ndarray
    total: np.ndarray
    outflow: np.ndarray

    @property
    def budget(self) -> np.ndarray:
        """total + outflow, conserved to round-off."""
        return self.total + self.outflow


class MassTracker(Tracker):
    """The mass of h and the cumulative boundary outflow at the start and after every step.

    Args:
        name: its name (default "mass").
    """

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
        """Record the initial state (on a resume: unless the checkpoint holds it).

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        if not self._steps or self._steps[-1] < info.n_steps:  # a resume: the state's entry
            self._record(state, info)

    def step(self, state: Any, info: RunInfo) -> None:
        """Record the state after a step.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self._record(state, info)

    def history(self) -> MassHistory:
        """The record so far.

        Returns:
            The :class:`MassHistory`.
        """
        return MassHistory(np.array(self._t), np.array(self._m), np.array(self._out))

    def save(self) -> tuple[dict[str, np.ndarray], dict]:
        """The record so far, for a checkpoint.

        Returns:
            (arrays, JSON-ready dict).
        """
        arrays, data = super().save()
        arrays.update(t=np.array(self._t), mass=np.array(self._m),
                      outflow=np.array(self._out), n_steps=np.array(self._steps, dtype=np.int64))
        return arrays, data

    def load(self, arrays: dict[str, np.ndarray], data: dict) -> None:
        """Restore what :meth:`save` returned.

        Args:
            arrays: the saved arrays.
            data: the saved JSON dict.
        """
        super().load(arrays, data)
        self._t, self._m = arrays["t"].tolist(), arrays["mass"].tolist()
        self._out, self._steps = arrays["outflow"].tolist(), arrays["n_steps"].tolist()

    def identity(self) -> dict:
        """Its kind and name: a mass record is saved and restored by a checkpoint.

        Returns:
            The identity dict.
        """
        return {"kind": type(self).__name__, "name": self.name}


class ProgressTracker(Tracker):
    """A progress bar over simulated time (:func:`numerics.support.progress_bar`).

    Args:
        desc: the bar's label.
        enabled: show it (None: only when stderr is a terminal).
        name: its name (default "progress").
    """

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
        """Open the bar from the start time to ``t_end``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self._bar = progress_bar(state.t, info.t_end, desc=self.desc, enabled=self.enabled)
        self._t = float(state.t)

    def step(self, state: Any, info: RunInfo) -> None:
        """Advance the bar to the state's time.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self._bar.update(state.t - self._t)
        self._t = float(state.t)

    def finish(self, state: Any, info: RunInfo) -> None:
        """Close the bar.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        if self._bar is not None:
            self._bar.close()

    def abort(self, state: Any, info: RunInfo, error: BaseException) -> None:
        """Close the bar.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
            error: the exception.
        """
        self.finish(state, info)


class CallbackTracker(Tracker):
    """Calls ``fn(state, info)`` after every step, or at ``times`` only.

    Args:
        fn: the function.
        times: the times to call it at (None: after every step).
        keeps_state: ``fn`` may keep the states it is given, so every step's state owns
            new arrays.
        name: its name (default "callback").
    """

    name = "callback"

    def __init__(self, fn: Callable[[Any, RunInfo], None], times: Sequence[float] | None = None,
                 keeps_state: bool = True, name: str | None = None) -> None:
        super().__init__(() if times is None else times, name)
        self.fn = fn
        self.every_step = times is None
        self.keeps_state = keeps_state

    def handle(self, state: Any, info: RunInfo) -> None:
        """Call ``fn`` at one of ``times``.

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self.fn(state, info)

    def step(self, state: Any, info: RunInfo) -> None:
        """Call ``fn`` after a step (without ``times``).

        Args:
            state: the run's current state (not to be modified).
            info: the run's settings and counters.
        """
        self.fn(state, info)
