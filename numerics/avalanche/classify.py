"""Classification of 2D avalanches of the A-h model (Eqs. 12-13).

An avalanche is 'triangular' (downhill only), 'uphill' (balloon) or 'none'
(:class:`AvalancheType`), decided from snapshot sequences (:func:`classify_evidence`, which
returns the evidence as a :class:`Classification`, and :func:`classify`) or from the time
series of a run's diagnostics (:func:`classify_series`). The measurements it decides on (the
active set A > a_tol, its edges, the trace width) are those of
:mod:`numerics.avalanche.diagnostics`; the criteria are stated on the documentation's page of
the A-h simulator.
"""

from __future__ import annotations

import enum
import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from numerics.avalanche.diagnostics import (
    Array,
    EdgeHistory,
    FieldGrid,
    LineFit,
    edges_vs_time,
    fit_line,
    snapshot_pairs,
    trace_width,
)

__all__ = ["AvalancheType", "Classification", "classify", "classify_evidence",
           "classify_series"]


class AvalancheType(enum.StrEnum):
    """Avalanche types of the paper: downhill-only triangular, uphill (balloon), none."""

    TRIANGULAR = "triangular"
    UPHILL = "uphill"
    NONE = "none"


@dataclass(frozen=True)
class Classification:
    """The type and the evidence it was decided on.

    Attributes:
        kind: the :class:`AvalancheType`.
        a_tol: the level of the active set A > a_tol.
        margin: the distance an edge must move to count as moving.
        active_area: area of the active set per snapshot.
        edges: the edges of the active set against time.
        width: the trace width W per snapshot.
        width_fit: the line fit of W(t) (None on fewer than 3 snapshots).
        width_linear: whether W grows linearly in time.
        reason: why this type, in words.
    """

    kind: AvalancheType
    a_tol: float
    margin: float
    active_area: Array
    edges: EdgeHistory
    width: Array
    width_fit: LineFit | None
    width_linear: bool
    reason: str


def classify_evidence(
    snapshots: Iterable,
    times: Sequence[float],
    grid: FieldGrid,
    h0: float,
    trigger: tuple[float, float],
    a_tol: float | None = None,
    a_rel: float = 0.1,
    margin: float | None = None,
    linear_rtol: float = 0.1,
) -> Classification:
    """Classify an avalanche from snapshots (h, A) at increasing ``times``.

    'none' if the active set is empty at the end, never grew or decays; 'uphill' if its
    upper edge moved uphill of the trigger by more than ``margin``; 'triangular' otherwise,
    with a warning if the trace does not widen linearly in time (the criteria in full: the
    documentation's page of the A-h simulator).

    Args:
        snapshots: (h, A) pairs, or objects with ``.h`` and ``.A``; at least 2.
        times: their times, increasing.
        grid: the grid of the fields.
        h0: the depth of the undisturbed layer.
        trigger: (x, y) of the trigger.
        a_tol: the level of the active set (default ``a_rel`` times the largest A).
        a_rel: the default level relative to the largest A over all snapshots.
        margin: the distance an edge must move (default 5 max(dx, dy)).
        linear_rtol: W(t) is linear if the rms residual of its line fit is at most this
            fraction of the range of W.

    Returns:
        The :class:`Classification`.

    Raises:
        ValueError: fewer than 2 snapshots, a time per snapshot missing, or times that do
            not increase.
    """
    pairs = snapshot_pairs(snapshots)
    t = np.asarray(times, dtype=float)
    if len(pairs) < 2 or t.size != len(pairs):
        raise ValueError(f"need >= 2 snapshots with one time each; got {len(pairs)}, {t.size}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("times must increase")
    if a_tol is None:
        a_tol = a_rel * max(float(a.max()) for _, a in pairs)
    if margin is None:
        margin = 5.0 * max(grid.dx, grid.dy)
    if a_tol <= 0:
        return _none(a_tol, margin, t, grid, pairs, "A is zero in every snapshot")
    area = np.array([np.count_nonzero(a > a_tol) * grid.dx * grid.dy for _, a in pairs])
    edges = edges_vs_time([a for _, a in pairs], t, grid, a_tol)
    width = np.array([trace_width(h, h0, grid) for h, _ in pairs])
    wfit, wlin = _width_linearity(t, width, linear_rtol)
    common = dict(
        a_tol=a_tol,
        margin=margin,
        active_area=area,
        edges=edges,
        width=width,
        width_fit=wfit,
        width_linear=wlin,
    )
    mass = np.array([float(a.sum()) * grid.dx * grid.dy for _, a in pairs])
    kind, why = classify_series(t, area, mass, edges, trigger[0], margin)
    if kind is AvalancheType.TRIANGULAR and not wlin:
        warnings.warn(
            "downhill-only avalanche whose trace does not widen linearly in time", stacklevel=2
        )
    return Classification(kind, reason=why, **common)


def classify_series(
    t: Array,
    active_area: Array,
    a_integral: Array,
    edges: EdgeHistory,
    x_trigger: float,
    margin: float,
    x_outflow: float | None = None,
) -> tuple[AvalancheType, str]:
    """The type from time series (the criteria of :func:`classify_evidence`).

    'none' if the active area is zero at the end, never grew, or the integral of A at the
    end is below its value at the middle time (decaying); else 'uphill' or 'triangular' by
    the upper edge (:meth:`~numerics.avalanche.diagnostics.EdgeHistory.moves_uphill`).

    Args:
        t: the times.
        active_area: the area of the active set at each time.
        a_integral: the integral of A at each time.
        edges: the edges of the active set against time.
        x_trigger: x of the trigger.
        margin: the distance an edge must move to count as moving.
        x_outflow: x of an open downstream boundary: only the times before the lower edge
            comes within ``margin`` of it are used (at least two), since an avalanche
            leaving the domain loses A through the boundary, which is not decay.

    Returns:
        (type, reason in words).
    """
    t = np.asarray(t, dtype=float)
    area, mass = np.asarray(active_area, dtype=float), np.asarray(a_integral, dtype=float)
    if x_outflow is not None:
        inside = ~(np.asarray(edges.lower) >= x_outflow - margin)  # NaN (no edge) is inside
        n = max(int(np.argmin(inside)) if not inside.all() else t.size, 2)
        t, area, mass = t[:n], area[:n], mass[:n]
        edges = EdgeHistory(t, edges.upper[:n], edges.lower[:n], edges.upper_speed,
                            edges.lower_speed)
    if area[-1] == 0:
        return AvalancheType.NONE, "no active cells at the end"
    if np.all(np.diff(area) <= 0):
        return AvalancheType.NONE, "active area never grew"
    mid = int(np.searchsorted(t, 0.5 * (t[0] + t[-1])))
    mid = min(max(mid, 0), t.size - 2)
    if mass[-1] < mass[mid]:
        return AvalancheType.NONE, (f"decaying: integral of A {mass[-1]:.3g} at t = {t[-1]:.3g}"
                                    f" < {mass[mid]:.3g} at t = {t[mid]:.3g}")
    if edges.moves_uphill(x_trigger, margin):
        why = f"upper edge {edges.upper[-1]:.3g} < x_t - margin = {x_trigger - margin:.3g}"
        return AvalancheType.UPHILL, why
    why = f"upper edge stays at x >= x_t - margin ({np.nanmin(edges.upper):.3g})"
    return AvalancheType.TRIANGULAR, why


def _none(
    a_tol: float, margin: float, t: Array, grid: FieldGrid, pairs: list, why: str
) -> Classification:
    n = len(pairs)
    nan = np.full(n, np.nan)
    eh = EdgeHistory(t, nan, nan, math.nan, math.nan)
    return Classification(AvalancheType.NONE, a_tol, margin, np.zeros(n), eh, nan, None, False, why)


def _width_linearity(t: Array, w: Array, rtol: float) -> tuple[LineFit | None, bool]:
    if t.size < 3:
        return None, bool(w[-1] > w[0])
    fit = fit_line(t, w)
    spread = float(w.max() - w.min())
    return fit, bool(fit.slope > 0 and fit.rms <= rtol * spread)


def classify(
    snapshots: Iterable,
    times: Sequence[float],
    grid: FieldGrid,
    h0: float,
    trigger: tuple[float, float],
    **options,
) -> AvalancheType:
    """Avalanche type of a snapshot sequence; criteria in :func:`classify_evidence`.

    Args:
        snapshots: (h, A) pairs, or objects with ``.h`` and ``.A``.
        times: their times, increasing.
        grid: the grid of the fields.
        h0: the depth of the undisturbed layer.
        trigger: (x, y) of the trigger.
        **options: the keyword arguments of :func:`classify_evidence`.

    Returns:
        The :class:`AvalancheType`.
    """
    return classify_evidence(snapshots, times, grid, h0, trigger, **options).kind
