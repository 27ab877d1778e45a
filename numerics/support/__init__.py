"""Helpers every layer shares: atomic file writes, JSON with one rule for non-finite numbers,
progress bars with one look, observed orders of convergence, block means of fields and
content keys of source files.

Importing this package loads numpy only (no numba, no matplotlib, no tqdm until a bar is
shown, scipy only for :func:`three_point_order`), so ``figures``, ``verification.report`` and
``notebooks/render.py`` use it as cheaply as the simulators do. It imports nothing else of
the project.
"""

from .atomic import (
    atomic_open,
    atomic_savez,
    atomic_target,
    atomic_write_json,
    atomic_write_text,
    umask,
)
from .blocks import block_mean
from .digest import source_digest
from .jsonio import dumps, jsonable, loads, restore_nonfinite
from .orders import (
    Limit,
    central_difference,
    corrected_order,
    extrapolate,
    loglog_slope,
    observed_order,
    off_design,
    pairwise_orders,
    three_point_order,
)
from .progress import count_bar, progress_bar

__all__ = ["atomic_open", "atomic_savez", "atomic_target", "atomic_write_json",
           "atomic_write_text", "umask",
           "dumps", "jsonable", "loads", "restore_nonfinite", "Limit", "central_difference",
           "corrected_order",
           "extrapolate",
           "loglog_slope", "observed_order", "off_design", "pairwise_orders",
           "three_point_order", "progress_bar", "count_bar", "block_mean", "source_digest"]
