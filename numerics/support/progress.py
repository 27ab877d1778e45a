"""Progress bars over simulated time, one look for every run, and over counted items.

:func:`progress_bar` gives a tqdm bar on stderr (``t 12.50/100.00 [elapsed<remaining]``, the
position in simulated time from ``t0`` to ``t_end``), :func:`count_bar` one over a number of
items (the points of a sweep); disabled, either is a no-op object with the same ``update`` /
``close`` / context-manager interface (tqdm is then not imported).
"""

from __future__ import annotations

import sys
from typing import Any

BAR_FORMAT = "{l_bar}{bar}| t {n:.2f}/{total:.2f} [{elapsed}<{remaining}]"


class _NoBar:
    """What a disabled bar does: nothing."""

    n = 0.0

    def update(self, n: float = 1) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> _NoBar:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


def progress_bar(t0: float, t_end: float, desc: str | None = None,
                 enabled: bool | None = True) -> Any:
    """A bar from simulated time ``t0`` to ``t_end`` (advance it with ``update(dt)``).

    Args:
        t0: the start time.
        t_end: the end time.
        desc: the bar's label.
        enabled: True shows it, False gives the no-op bar, None shows it only when stderr is a
            terminal.

    Returns:
        A tqdm bar on stderr, or a no-op object with the same interface.
    """
    if enabled is None:
        enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=float(t_end), initial=float(t0), desc=desc, unit="t", file=sys.stderr,
                bar_format=BAR_FORMAT)


def count_bar(total: int, desc: str | None = None, enabled: bool | None = True,
              unit: str = "point") -> Any:
    """A bar over ``total`` items (advance it with ``update(1)``).

    Args:
        total: the number of items.
        desc: the bar's label.
        enabled: as in :func:`progress_bar`.
        unit: the name of one item.

    Returns:
        A tqdm bar on stderr, or a no-op object with the same interface.
    """
    if enabled is None:
        enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=int(total), desc=desc, unit=unit, file=sys.stderr)


__all__ = ["BAR_FORMAT", "count_bar", "progress_bar"]
