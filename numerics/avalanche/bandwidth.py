"""The memory-bandwidth floor of an A-h time step, measured in the same process.

One step of Eqs. 12-13 must at least read A and h and write them back: 4 arrays of
``nx * ny`` float64 values, 32 nx ny bytes. The STREAM triad ``a = b + s c`` moves 3 arrays
(two reads, one write; the write-allocate read of ``a`` is not counted, as in STREAM).
Dividing the step's bytes by the triad's bandwidth gives a floor no kernel can beat; a fused
kernel that makes one pass per stage should come within a small factor of it.

Classes: :class:`Bandwidth`. Functions: :func:`triad_bandwidth`, :func:`step_floor`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

__all__ = ["Bandwidth", "step_floor", "triad_bandwidth"]


@njit(parallel=True, cache=True)
def _triad(a, b, c, s):  # pragma: no cover  (compiled)
    for i in prange(a.size):
        a[i] = b[i] + s * c[i]


@dataclass(frozen=True)
class Bandwidth:
    """Best-of-``repeats`` triad bandwidth on arrays of ``n`` float64 values.

    Attributes:
        n: number of float64 values per array.
        bytes_per_second: bandwidth of the fastest repeat (3 arrays moved).
        seconds: wall time of the fastest repeat.
    """

    n: int
    bytes_per_second: float
    seconds: float

    def floor_seconds(self, n_arrays_moved: int, n_values: int) -> float:
        """Time to move ``n_arrays_moved`` arrays of ``n_values`` float64 at this bandwidth.

        Args:
            n_arrays_moved: arrays read or written.
            n_values: float64 values per array.

        Returns:
            The time in seconds.
        """
        return n_arrays_moved * n_values * 8 / self.bytes_per_second


def triad_bandwidth(n: int, repeats: int = 20) -> Bandwidth:
    """Measure the triad on arrays of ``n`` values (use the grid size of the simulation).

    Args:
        n: values per array, at least 1000.
        repeats: timed repeats after a warm-up call; the fastest counts.

    Returns:
        The :class:`Bandwidth` of the fastest repeat.

    Raises:
        ValueError: ``n < 1000``.
        RuntimeError: the triad computed a wrong result.
    """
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
    """Seconds per step at the bandwidth floor: read and write A and h once (4 arrays).

    Args:
        nx: cells in x.
        ny: cells in y.
        repeats: timed repeats of the triad (:func:`triad_bandwidth`).

    Returns:
        The floor in seconds per step.
    """
    return triad_bandwidth(nx * ny, repeats).floor_seconds(4, nx * ny)
