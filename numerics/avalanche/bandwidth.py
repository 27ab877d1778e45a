"""The memory-bandwidth floor of a time step, measured in the same process (STREAM-like triad).

One step of the A-h system must at least read A and h and write them back: 4 arrays of
nx * ny float64, i.e. 32 nx ny bytes. The STREAM triad a = b + s c moves 3 arrays (two reads,
one write; the write-allocate read of a is not counted, as in STREAM). Dividing the step's
bytes by the triad's bandwidth gives the floor no kernel can beat; a fused kernel that makes
one pass per stage should come within a small factor of it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def _triad(a, b, c, s):  # pragma: no cover  (compiled)
    for i in prange(a.size):
        a[i] = b[i] + s * c[i]


@dataclass(frozen=True)
class Bandwidth:
    """Best-of-``repeats`` triad bandwidth on arrays of ``n`` float64 values."""

    n: int
    bytes_per_second: float
    seconds: float

    def floor_seconds(self, n_arrays_moved: int, n_values: int) -> float:
        """Time to move ``n_arrays_moved`` arrays of ``n_values`` float64 at this bandwidth."""
        return n_arrays_moved * n_values * 8 / self.bytes_per_second


def triad_bandwidth(n: int, repeats: int = 20) -> Bandwidth:
    """Measure the triad on arrays of n values (use the grid size of the simulation)."""
    if n < 1000:
        raise ValueError(f"need n >= 1000 values for a meaningful bandwidth, got {n}")
    rng = np.random.default_rng(0)
    a, b, c = np.empty(n), rng.random(n), rng.random(n)
    _triad(a, b, c, 3.0)  # compile and touch the pages
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _triad(a, b, c, 3.0)
        best = min(best, time.perf_counter() - t0)
    if not np.allclose(a, b + 3.0 * c):
        raise RuntimeError("triad kernel computed a wrong result")
    return Bandwidth(n, 3 * n * 8 / best, best)


def step_floor(nx: int, ny: int, repeats: int = 20) -> float:
    """Seconds per step at the bandwidth floor: read and write A and h once (4 arrays)."""
    return triad_bandwidth(nx * ny, repeats).floor_seconds(4, nx * ny)
