"""Diagnostics of 2D avalanche fields of the A-h model (Eqs. 12-13), on plain arrays.

Fields are snapshots ``h[i, j]``, ``A[i, j]`` of shape (ny, nx) on a uniform
:class:`FieldGrid`: row i across the slope, column j downhill (so "uphill" is smaller x).
Snapshots are pairs (h, A) or objects with ``.h`` and ``.A``. Nothing here depends on the
simulator; the methods and their accuracy are described on the documentation's page of the
A-h simulator.

* The trace, where the layer is thinner than h0 (:func:`trace`, a :class:`Trace`), its
  edges across y per column (:func:`trace_edges`, :class:`TraceEdges`) and its width
  (:func:`trace_width`).
* The opening angle psi of a triangular trace from line fits of its edges
  (:func:`opening_angle`, :func:`trace_opening_angle`: an :class:`OpeningAngle` of two
  :class:`LineFit`), or from how fast the trace widens as the front advances
  (:func:`opening_angle_from_growth`, a :class:`GrowthAngle`).
* The extent of the active set A > a_tol (:func:`avalanche_extent`, an :class:`Extent`) and
  its edges against time (:func:`edges_vs_time`, an :class:`EdgeHistory`).
* The thickening at the front (:func:`front_thickness`, a :class:`FrontThickness`).
* Connected components of the active set (:func:`active_components`: :class:`Components` of
  :class:`Component`) and islands at rest inside it (:func:`static_islands`, :class:`Islands`).
* :func:`summary`: the diagnostics of one snapshot as a JSON-ready dict.

The classification of an avalanche from these measurements is
:mod:`numerics.avalanche.classify`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

Array = np.ndarray

__all__ = ["Component", "Components", "EdgeHistory", "Extent", "FieldGrid", "FrontThickness",
           "GrowthAngle", "Islands", "LineFit", "OpeningAngle", "Trace", "TraceEdges",
           "active_components", "avalanche_extent", "edges_vs_time", "fit_line",
           "front_thickness", "opening_angle", "opening_angle_from_growth", "snapshot_pairs",
           "static_islands", "summary", "trace", "trace_edges", "trace_opening_angle",
           "trace_tolerance", "trace_width"]


@dataclass(frozen=True)
class FieldGrid:
    """Uniform grid of a (ny, nx) snapshot: x_j = x0 + j dx (downhill), y_i = y0 + i dy.

    Attributes:
        dx: spacing in x, > 0.
        dy: spacing in y, > 0.
        x0: x of column 0.
        y0: y of row 0.
        periodic_y: whether y is periodic (components join across the seam).
    """

    dx: float
    dy: float
    x0: float = 0.0
    y0: float = 0.0
    periodic_y: bool = True

    def __post_init__(self) -> None:
        if not (self.dx > 0 and self.dy > 0):
            raise ValueError(f"grid spacings must be positive, got dx={self.dx}, dy={self.dy}")

    @classmethod
    def cell_centred(
        cls, lx: float, ly: float, nx: int, ny: int, periodic_y: bool = True
    ) -> FieldGrid:
        """Grid of cell centres x_j = (j + 1/2) Lx/nx, y_i = (i + 1/2) Ly/ny (the simulator's).

        Args:
            lx: the domain's length in x.
            ly: the domain's width in y.
            nx: cells in x.
            ny: cells in y.
            periodic_y: whether y is periodic.

        Returns:
            The grid.
        """
        dx, dy = lx / nx, ly / ny
        return cls(dx, dy, 0.5 * dx, 0.5 * dy, periodic_y)

    def x(self, nx: int) -> Array:
        """Column coordinates x_j.

        Args:
            nx: columns.

        Returns:
            The (nx,) array.
        """
        return self.x0 + self.dx * np.arange(nx)

    def y(self, ny: int) -> Array:
        """Row coordinates y_i.

        Args:
            ny: rows.

        Returns:
            The (ny,) array.
        """
        return self.y0 + self.dy * np.arange(ny)

    def column(self, x: float) -> float:
        """Fractional column index of a point.

        Args:
            x: the point's x.

        Returns:
            (x - x0) / dx.
        """
        return (x - self.x0) / self.dx

    def row(self, y: float) -> float:
        """Fractional row index of a point.

        Args:
            y: the point's y.

        Returns:
            (y - y0) / dy.
        """
        return (y - self.y0) / self.dy


def _check_field(name: str, f: Array) -> Array:
    f = np.asarray(f, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"{name} must be a 2D array (ny, nx), got shape {f.shape}")
    if not np.all(np.isfinite(f)):
        raise ValueError(f"{name} has non-finite values")
    return f


def _crossing(f0: float, f1: float) -> float:
    """Fraction s in [0, 1] where the linear interpolant of f0 -> f1 is zero (f0 f1 <= 0)."""
    return f0 / (f0 - f1) if f0 != f1 else 0.5


# --------------------------------------------------------------------------- trace
@dataclass(frozen=True)
class Trace:
    """The trace of an avalanche: the cells where h < h0 - tol.

    Attributes:
        mask: the trace's cells, (ny, nx) bool.
        h0: the depth of the undisturbed layer.
        tol: the depth of the level below h0.
        level: h0 - tol.
        area: cell count times dx dy.
        area_bound: the error bound of the area, half a cell along the perimeter.
    """

    mask: Array
    h0: float
    tol: float
    level: float
    area: float
    area_bound: float


def trace_tolerance(h: Array, h0: float, fraction: float = 0.5, noise: float = 0.0) -> float:
    """The trace's level below h0: a fraction of the dip, at least 4 noise amplitudes.

    Args:
        h: the layer depth.
        h0: the depth of the undisturbed layer.
        fraction: the fraction of the dip h0 - min h, in (0, 1).
        noise: the noise amplitude of h.

    Returns:
        ``tol = max(fraction * (h0 - min h), 4 noise)``.
    """
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction must lie in (0, 1), got {fraction}")
    dip = h0 - float(np.min(h))
    return max(fraction * dip, 4.0 * noise)


def trace(
    h: Array,
    h0: float,
    grid: FieldGrid,
    fraction: float = 0.5,
    noise: float = 0.0,
    tol: float | None = None,
    largest_only: bool = True,
) -> Trace:
    """Trace of an avalanche: the cells where h < h0 - tol.

    Args:
        h: the layer depth, (ny, nx).
        h0: the depth of the undisturbed layer, > 0.
        grid: the grid of the fields.
        fraction: the level's fraction of the dip (:func:`trace_tolerance`).
        noise: the noise amplitude of h.
        tol: the level below h0 (default: :func:`trace_tolerance`).
        largest_only: keep only the largest connected component (drops isolated noise
            cells).

    Returns:
        The :class:`Trace`; an empty trace (no dip above the noise) has area 0.
    """
    h = _check_field("h", h)
    if h0 <= 0:
        raise ValueError(f"h0 must be positive, got {h0}")
    if tol is None:
        tol = trace_tolerance(h, h0, fraction, noise)
    level = h0 - tol
    mask = h < level if tol > 0 else np.zeros(h.shape, dtype=bool)
    if largest_only and mask.any():
        labels, n = _label(mask, grid.periodic_y)
        sizes = np.bincount(labels.ravel())[1:]
        mask = labels == (1 + int(np.argmax(sizes)))
    cells = int(mask.sum())
    area = cells * grid.dx * grid.dy
    perimeter = _perimeter(mask, grid)
    return Trace(
        mask, float(h0), float(tol), float(level), area, 0.5 * perimeter * max(grid.dx, grid.dy)
    )


def _perimeter(mask: Array, grid: FieldGrid) -> float:
    """Length of the staircase boundary of the mask (faces between inside and outside)."""
    m = mask.astype(np.int8)
    vertical_faces = np.abs(np.diff(m, axis=1)).sum() + m[:, 0].sum() + m[:, -1].sum()
    if grid.periodic_y:
        horizontal_faces = np.abs(m - np.roll(m, 1, axis=0)).sum()
    else:
        horizontal_faces = np.abs(np.diff(m, axis=0)).sum() + m[0].sum() + m[-1].sum()
    return float(vertical_faces * grid.dy + horizontal_faces * grid.dx)


# --------------------------------------------------------------------------- edges of the trace
@dataclass(frozen=True)
class TraceEdges:
    """The upper and lower edges of the trace, per column (NaN where undefined).

    Attributes:
        x: the columns' x.
        upper: the upper edge y_up(x).
        lower: the lower edge y_lo(x).
    """

    x: Array
    upper: Array
    lower: Array

    @property
    def valid(self) -> Array:
        """The columns where both edges exist."""
        return np.isfinite(self.upper) & np.isfinite(self.lower)


def trace_edges(
    h: Array, level: float, grid: FieldGrid, y_center: float, mask: Array | None = None
) -> TraceEdges:
    """Edges of the set h < level per column, sub-grid by linear interpolation in y.

    In each column the inside run that holds the row nearest ``y_center`` is taken; its
    edges are the zero crossings of g = h - level between its end nodes and the next outside
    nodes. Columns where that row is outside, or the run touches the first or last row, get
    NaN.

    Args:
        h: the layer depth, (ny, nx).
        level: the level, h0 - tol.
        grid: the grid of the fields.
        y_center: the trigger's y, the trace's axis.
        mask: the :attr:`Trace.mask`: only its cells count as inside, so a separate dip
            (e.g. the trigger's) adds no edge points.

    Returns:
        The :class:`TraceEdges`.

    Raises:
        ValueError: ``y_center`` outside the grid, or a mask of another shape.
    """
    h = _check_field("h", h)
    ny, nx = h.shape
    ic = int(round(grid.row(y_center)))
    if not 0 <= ic < ny:
        raise ValueError(f"y_center={y_center} lies outside the grid")
    g = h - level
    upper = np.full(nx, np.nan)
    lower = np.full(nx, np.nan)
    inside = g < 0
    if mask is not None:
        if mask.shape != h.shape:
            raise ValueError(f"mask shape {mask.shape} differs from h {h.shape}")
        inside = inside & mask
    for j in range(nx):
        col = inside[:, j]
        if not col[ic]:
            continue
        out_above = np.flatnonzero(~col[ic:])
        out_below = np.flatnonzero(~col[: ic + 1][::-1])
        if out_above.size == 0 or out_below.size == 0:
            continue
        iu = ic + int(out_above[0])  # first outside row above
        il = ic - int(out_below[0])  # first outside row below
        upper[j] = grid.y0 + grid.dy * (iu - 1 + _crossing(g[iu - 1, j], g[iu, j]))
        lower[j] = grid.y0 + grid.dy * (il + 1 - _crossing(g[il + 1, j], g[il, j]))
    return TraceEdges(grid.x(nx), upper, lower)


# --------------------------------------------------------------------------- opening angle
@dataclass(frozen=True)
class LineFit:
    """A least-squares line y = intercept + slope x.

    Attributes:
        slope: the slope.
        intercept: the intercept.
        slope_se: the slope's standard error.
        rms: the rms residual.
        n: the number of points.
    """

    slope: float
    intercept: float
    slope_se: float
    rms: float
    n: int


def fit_line(x: Array, y: Array) -> LineFit:
    """Ordinary least squares line, with the slope's standard error.

    ``se(slope) = sqrt(s^2 / Sxx)``, ``s^2 = RSS / (n - 2)``.

    Args:
        x: the abscissae, at least 3, not all equal.
        y: the ordinates.

    Returns:
        The :class:`LineFit`.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n < 3:
        raise ValueError(f"a line fit with an error estimate needs at least 3 points, got {n}")
    xm, ym = x.mean(), y.mean()
    sxx = float(np.sum((x - xm) ** 2))
    if sxx == 0:
        raise ValueError("all fit points have the same x")
    slope = float(np.sum((x - xm) * (y - ym)) / sxx)
    intercept = float(ym - slope * xm)
    res = y - (intercept + slope * x)
    rss = float(np.sum(res**2))
    return LineFit(slope, intercept, math.sqrt(rss / (n - 2) / sxx), math.sqrt(rss / n), n)


@dataclass(frozen=True)
class OpeningAngle:
    """The opening angle psi between the fitted edges of a triangular trace.

    Attributes:
        psi_deg: psi in degrees.
        psi_se_deg: its standard error (a lower bound for correlated edge errors).
        upper: the line fit of the upper edge.
        lower: the line fit of the lower edge.
        x_range: the x range of the fits.
        apex: (x, y) where the fitted lines meet.
        psi_halves_deg: psi fitted on the tip-side and the front-side half of the range;
            on straight (triangular) edges they agree within their errors.
    """

    psi_deg: float
    psi_se_deg: float
    upper: LineFit
    lower: LineFit
    x_range: tuple[float, float]
    apex: tuple[float, float]
    psi_halves_deg: tuple[float, float] = (math.nan, math.nan)

    @property
    def curvature_deg(self) -> float:
        """psi(front half) - psi(tip half), the systematic error of psi on curved edges."""
        return self.psi_halves_deg[1] - self.psi_halves_deg[0]

    def bound_deg(self, edge_error: float) -> float:
        """The worst-case psi error for edge errors bounded by E over the fitted length L.

        Args:
            edge_error: the bound E of the edge errors.

        Returns:
            ``6 E / L`` in degrees.
        """
        length = self.x_range[1] - self.x_range[0]
        return math.degrees(6.0 * edge_error / length)


def opening_angle(
    edges: TraceEdges, trim_tip: float = 0.2, trim_front: float = 0.2, min_points: int = 5
) -> OpeningAngle:
    """Opening angle of a triangular trace from line fits of its edges.

    The trace runs from the first to the last column where both edges exist (tip at small
    x, front at large x); psi = atan(s_up) - atan(s_lo) of the fitted slopes.

    Args:
        edges: the trace's edges.
        trim_tip: the fraction of the length left out at the tip, where the edges bend.
        trim_front: the fraction left out at the front.
        min_points: the fewest columns to fit.

    Returns:
        The :class:`OpeningAngle`.

    Raises:
        ValueError: bad trims or too few columns.
    """
    if not (0 <= trim_tip and 0 <= trim_front and trim_tip + trim_front < 1):
        raise ValueError(f"bad trims: trim_tip={trim_tip}, trim_front={trim_front}")
    ok = edges.valid
    if ok.sum() < min_points:
        raise ValueError(f"trace has {int(ok.sum())} columns with both edges, need {min_points}")
    xs = edges.x[ok]
    x_tip, x_front = float(xs.min()), float(xs.max())
    length = x_front - x_tip
    lo, hi = x_tip + trim_tip * length, x_front - trim_front * length
    use = ok & (edges.x >= lo) & (edges.x <= hi)
    if use.sum() < min_points:
        raise ValueError(f"only {int(use.sum())} columns left after trimming, need {min_points}")
    fu, fl, psi, se = _edge_fits(edges, use)
    ds = fu.slope - fl.slope
    xa = (fl.intercept - fu.intercept) / ds if ds != 0 else math.nan
    ya = fu.intercept + fu.slope * xa
    idx = np.flatnonzero(use)
    near, far = idx[: idx.size // 2], idx[idx.size // 2 :]
    halves = (math.nan, math.nan)
    if min(near.size, far.size) >= 3:
        halves = (_edge_fits(edges, near)[2], _edge_fits(edges, far)[2])
    return OpeningAngle(
        psi,
        se,
        fu,
        fl,
        (float(edges.x[use].min()), float(edges.x[use].max())),
        (xa, ya),
        halves,
    )


def _edge_fits(edges: TraceEdges, sel: Array) -> tuple[LineFit, LineFit, float, float]:
    """Line fits of both edges over the columns ``sel``; psi and its standard error (deg)."""
    fu = fit_line(edges.x[sel], edges.upper[sel])
    fl = fit_line(edges.x[sel], edges.lower[sel])
    psi = math.atan(fu.slope) - math.atan(fl.slope)
    se = math.hypot(fu.slope_se / (1 + fu.slope**2), fl.slope_se / (1 + fl.slope**2))
    return fu, fl, math.degrees(psi), math.degrees(se)


def trace_opening_angle(
    h: Array,
    h0: float,
    grid: FieldGrid,
    y_center: float,
    fraction: float = 0.5,
    noise: float = 0.0,
    trim_tip: float = 0.2,
    trim_front: float = 0.2,
) -> OpeningAngle:
    """Opening angle of the trace of h: :func:`trace`, :func:`trace_edges`, :func:`opening_angle`.

    Args:
        h: the layer depth, (ny, nx).
        h0: the depth of the undisturbed layer.
        grid: the grid of the fields.
        y_center: the trigger's y.
        fraction: the level's fraction of the dip.
        noise: the noise amplitude of h.
        trim_tip: the fraction of the length left out at the tip.
        trim_front: the fraction left out at the front.

    Returns:
        The :class:`OpeningAngle`.
    """
    tr = trace(h, h0, grid, fraction=fraction, noise=noise)
    edges = trace_edges(h, tr.level, grid, y_center, mask=tr.mask)
    return opening_angle(edges, trim_tip, trim_front)


# --------------------------------------------------------------------------- avalanche extent
@dataclass(frozen=True)
class Extent:
    """The edges of a set such as the active set; NaN if it is empty.

    Attributes:
        upper: the upper edge (min x, uphill).
        lower: the lower edge (max x, downhill).
        y_min: the smallest y.
        y_max: the largest y.
    """

    upper: float
    lower: float
    y_min: float
    y_max: float


def _profile_edges(m: Array, coord: Array, tol: float) -> tuple[float, float]:
    """First and last crossing of m = tol (m > tol inside), linear interpolation."""
    inside = np.flatnonzero(m > tol)
    if inside.size == 0:
        return math.nan, math.nan
    j0, j1 = int(inside[0]), int(inside[-1])
    step = coord[1] - coord[0] if coord.size > 1 else 0.0  # one row: both ends are edges
    a = coord[j0] if j0 == 0 else coord[j0 - 1] + step * _crossing(m[j0 - 1] - tol, m[j0] - tol)
    last = m.size - 1
    b = coord[j1] if j1 == last else coord[j1] + step * _crossing(m[j1] - tol, m[j1 + 1] - tol)
    return float(a), float(b)


def avalanche_extent(field: Array, grid: FieldGrid, tol: float, reference: float = 0.0) -> Extent:
    """Edges of the set where ``|field - reference| > tol``.

    The x edges are crossings of the set's projection on x, ``max_y |field - reference|``,
    the y edges of ``max_x``; both by linear interpolation (second order).

    Args:
        field: the field, (ny, nx).
        grid: the grid of the fields.
        tol: the level, > 0.
        reference: 0 for A, h0 for h.

    Returns:
        The :class:`Extent`.
    """
    f = np.abs(_check_field("field", field) - reference)
    if tol <= 0:
        raise ValueError(f"tol must be positive, got {tol}")
    ny, nx = f.shape
    up, low = _profile_edges(f.max(axis=0), grid.x(nx), tol)
    ymin, ymax = _profile_edges(f.max(axis=1), grid.y(ny), tol)
    return Extent(up, low, ymin, ymax)


@dataclass(frozen=True)
class EdgeHistory:
    """Edges against time and straight-line speeds (NaN where fewer than 2 valid points).

    Attributes:
        t: the times.
        upper: the upper edge at each time.
        lower: the lower edge at each time.
        upper_speed: least-squares dx/dt of the upper edge.
        lower_speed: least-squares dx/dt of the lower edge.
    """

    t: Array
    upper: Array
    lower: Array
    upper_speed: float
    lower_speed: float

    def moves_uphill(self, x_trigger: float, margin: float) -> bool:
        """Whether the upper edge moves uphill.

        Args:
            x_trigger: x of the trigger.
            margin: the distance that counts.

        Returns:
            True if the upper edge ends more than ``margin`` uphill of the trigger and has
            moved uphill by more than ``margin``.
        """
        ok = np.isfinite(self.upper)
        if ok.sum() < 2:
            return False
        u = self.upper[ok]
        return bool(u[-1] < x_trigger - margin and u[-1] < u[0] - margin)


def _speed(t: Array, x: Array) -> float:
    ok = np.isfinite(x)
    if ok.sum() < 2:
        return math.nan
    return float(np.polyfit(t[ok], x[ok], 1)[0])


def edges_vs_time(
    fields: Iterable[Array],
    times: Sequence[float],
    grid: FieldGrid,
    tol: float,
    reference: float = 0.0,
) -> EdgeHistory:
    """:func:`avalanche_extent` of each snapshot; speeds are least-squares slopes dx/dt.

    Args:
        fields: the fields, one per time.
        times: their times.
        grid: the grid of the fields.
        tol: the level.
        reference: 0 for A, h0 for h.

    Returns:
        The :class:`EdgeHistory`.
    """
    ext = [avalanche_extent(f, grid, tol, reference) for f in fields]
    t = np.asarray(times, dtype=float)
    if t.size != len(ext):
        raise ValueError(f"{len(ext)} snapshots but {t.size} times")
    up = np.array([e.upper for e in ext])
    low = np.array([e.lower for e in ext])
    return EdgeHistory(t, up, low, _speed(t, up), _speed(t, low))


# --------------------------------------------------------------------------- front thickness
@dataclass(frozen=True)
class FrontThickness:
    """The largest thickening of the layer and its place, refined by a local quadratic.

    Attributes:
        thickness: max(h) - h0.
        x: x of the maximum.
        y: y of the maximum.
        node: (row, column) of the largest node.
    """

    thickness: float
    x: float
    y: float
    node: tuple[int, int]


def _quadratic_peak(f: Array) -> tuple[float, float, float]:
    """Vertex (sx, sy) in cells and value of the quadratic through the 3 x 3 block ``f``
    (rows y, columns x; centre node largest): gradient and Hessian by central differences,
    mixed term included; a block that is not a strict maximum keeps the node."""
    gx = 0.5 * (f[1, 2] - f[1, 0])
    gy = 0.5 * (f[2, 1] - f[0, 1])
    hxx = f[1, 2] - 2 * f[1, 1] + f[1, 0]
    hyy = f[2, 1] - 2 * f[1, 1] + f[0, 1]
    hxy = 0.25 * (f[2, 2] - f[2, 0] - f[0, 2] + f[0, 0])
    det = hxx * hyy - hxy**2
    if not (hxx < 0 and det > 0):
        return 0.0, 0.0, float(f[1, 1])
    sx = -(hyy * gx - hxy * gy) / det
    sy = -(hxx * gy - hxy * gx) / det
    if max(abs(sx), abs(sy)) > 0.5 + 1e-9:  # the vertex of a resolved peak is in the cell
        return 0.0, 0.0, float(f[1, 1])
    return sx, sy, float(f[1, 1] + 0.5 * (gx * sx + gy * sy))


def front_thickness(h: Array, h0: float, grid: FieldGrid) -> FrontThickness:
    """Largest thickening max(h) - h0 of the layer, at the front of the avalanche.

    The largest node is refined by the vertex of the local quadratic (9-point central
    differences, mixed derivative included): location error O(dx^2), height O(dx^3) for a
    smooth peak resolved by the grid. A maximum on a boundary that does not wrap is not
    refined.

    Args:
        h: the layer depth, (ny, nx).
        h0: the depth of the undisturbed layer.
        grid: the grid of the fields.

    Returns:
        The :class:`FrontThickness`.
    """
    h = _check_field("h", h)
    ny, nx = h.shape
    i, j = np.unravel_index(int(np.argmax(h)), h.shape)
    rows_ok = grid.periodic_y or 0 < i < ny - 1
    if 0 < j < nx - 1 and rows_ok:
        block = h[np.arange(i - 1, i + 2) % ny][:, j - 1 : j + 2]
        sx, sy, top = _quadratic_peak(block)
    else:
        sx, sy, top = 0.0, 0.0, float(h[i, j])
    return FrontThickness(
        float(top - h0),
        float(grid.x0 + grid.dx * (j + sx)),
        float(grid.y0 + grid.dy * (i + sy)),
        (int(i), int(j)),
    )


# --------------------------------------------------------------------------- secondary avalanches
_EIGHT = np.ones((3, 3), dtype=int)


def _label(mask: Array, periodic_y: bool) -> tuple[Array, int]:
    """8-connected labels; with periodic y, components touching across the y seam are joined."""
    labels, n = ndimage.label(mask, structure=_EIGHT)
    if not periodic_y or n < 2:
        return labels, n
    parent = np.arange(n + 1)

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    top, bottom = labels[-1], labels[0]
    nx = labels.shape[1]
    for j in range(nx):
        if top[j] == 0:
            continue
        for k in (j - 1, j, j + 1):
            if 0 <= k < nx and bottom[k]:
                ra, rb = find(int(top[j])), find(int(bottom[k]))
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(a) for a in range(n + 1)])
    uniq, new = np.unique(roots, return_inverse=True)
    return new.reshape(-1)[labels], int(uniq.size - 1)


@dataclass(frozen=True)
class Component:
    """One connected active region.

    Attributes:
        cells: its cell count.
        area: its area.
        mass: the sum of A dx dy over it.
        x_centroid: A-weighted centroid x.
        y_centroid: A-weighted centroid y (a circular mean when y is periodic).
        x_min: its smallest x.
        x_max: its largest x.
        a_max: its largest A.
    """

    cells: int
    area: float
    mass: float
    x_centroid: float
    y_centroid: float
    x_min: float
    x_max: float
    a_max: float


@dataclass(frozen=True)
class Components:
    """The components of the active set.

    Attributes:
        components: all components.
        main: the index of the main avalanche, the one holding the most A (None if none).
        secondary: the secondary avalanches behind the main front.
    """

    components: list[Component]
    main: int | None
    secondary: list[Component]

    @property
    def n_secondary(self) -> int:
        """The number of secondary avalanches."""
        return len(self.secondary)


def active_components(A: Array, grid: FieldGrid, a_tol: float, min_cells: int = 4) -> Components:
    """Components of A > a_tol, and the secondary avalanches behind the main front.

    8-connected, joined across y when y is periodic. The main avalanche is the component
    holding the most A; a secondary avalanche is any other of at least ``min_cells`` cells
    whose centroid lies uphill of the main front.

    Args:
        A: the flow amplitude, (ny, nx).
        grid: the grid of the fields.
        a_tol: the level of the active set, > 0.
        min_cells: the fewest cells of a secondary avalanche.

    Returns:
        The :class:`Components`.
    """
    A = _check_field("A", A)
    if a_tol <= 0:
        raise ValueError(f"a_tol must be positive, got {a_tol}")
    ny, nx = A.shape
    labels, n = _label(A > a_tol, grid.periodic_y)
    x, y = grid.x(nx), grid.y(ny)
    comps: list[Component] = []
    for k in range(1, n + 1):
        ii, jj = np.nonzero(labels == k)
        w = A[ii, jj]
        theta = 2 * np.pi * ii / ny
        if grid.periodic_y:
            ang = math.atan2(np.sum(w * np.sin(theta)), np.sum(w * np.cos(theta))) % (2 * np.pi)
            yc = grid.y0 + grid.dy * ang * ny / (2 * np.pi)
        else:
            yc = float(np.sum(w * y[ii]) / np.sum(w))
        comps.append(
            Component(
                cells=int(ii.size),
                area=ii.size * grid.dx * grid.dy,
                mass=float(np.sum(w)) * grid.dx * grid.dy,
                x_centroid=float(np.sum(w * x[jj]) / np.sum(w)),
                y_centroid=float(yc),
                x_min=float(x[jj].min()),
                x_max=float(x[jj].max()),
                a_max=float(w.max()),
            )
        )
    if not comps:
        return Components([], None, [])
    main = int(np.argmax([c.mass for c in comps]))
    front = comps[main].x_max
    sec = [
        c
        for k, c in enumerate(comps)
        if k != main and c.cells >= min_cells and c.x_centroid < front
    ]
    return Components(comps, main, sec)


@dataclass(frozen=True)
class Islands:
    """Regions at rest (A <= a_tol) enclosed by the active set.

    Attributes:
        cells: their cell counts.
        areas: their areas.
        centroids: their centroids (x, y).
    """

    cells: list[int]
    areas: list[float]
    centroids: list[tuple[float, float]]

    @property
    def n(self) -> int:
        """The number of islands."""
        return len(self.cells)


def static_islands(A: Array, grid: FieldGrid, a_tol: float, min_cells: int = 4) -> Islands:
    """Islands at rest inside a flowing zone.

    Components (8-connected, joined across a periodic y) of A <= a_tol that touch neither x
    boundary column and, for a y that is not periodic, neither y boundary row. A patch left
    behind (stopped, or not yet reached) inside the zone is one.

    Args:
        A: the flow amplitude, (ny, nx).
        grid: the grid of the fields.
        a_tol: the level of the active set, > 0.
        min_cells: the fewest cells of an island.

    Returns:
        The :class:`Islands`.
    """
    A = _check_field("A", A)
    if a_tol <= 0:
        raise ValueError(f"a_tol must be positive, got {a_tol}")
    labels, n = _label(A <= a_tol, grid.periodic_y)
    outside = set(np.unique(labels[:, [0, -1]]).tolist())
    if not grid.periodic_y:
        outside |= set(np.unique(labels[[0, -1], :]).tolist())
    ny, nx = A.shape
    ys, xs = np.mgrid[0:ny, 0:nx]
    cells, areas, cents = [], [], []
    for k in range(1, n + 1):
        if k in outside:
            continue
        sel = labels == k
        c = int(sel.sum())
        if c < min_cells:
            continue
        cells.append(c)
        areas.append(c * grid.dx * grid.dy)
        cents.append((grid.x0 + grid.dx * float(xs[sel].mean()),
                      grid.y0 + grid.dy * float(ys[sel].mean())))
    return Islands(cells, areas, cents)


# --------------------------------------------------------------------------- sequences
def snapshot_pairs(snapshots: Iterable) -> list[tuple[Array, Array]]:
    """The (h, A) pairs of a snapshot sequence, each field checked (2D, finite).

    Args:
        snapshots: pairs (h, A) or objects with ``.h`` and ``.A``.

    Returns:
        A list of (h, A) float arrays.
    """
    out = []
    for s in snapshots:
        h, a = (s.h, s.A) if hasattr(s, "h") else s
        out.append((_check_field("h", h), _check_field("A", a)))
    return out


def trace_width(h: Array, h0: float, grid: FieldGrid) -> float:
    """Largest y extent (over columns) of the trace, counted in cells (error at most dy).

    Args:
        h: the layer depth, (ny, nx).
        h0: the depth of the undisturbed layer.
        grid: the grid of the fields.

    Returns:
        The width in length units; 0 if there is no trace.
    """
    tr = trace(h, h0, grid)
    if not tr.mask.any():
        return 0.0
    return float(tr.mask.sum(axis=0).max() * grid.dy)


@dataclass(frozen=True)
class GrowthAngle:
    """The opening angle from growth, ``psi = 2 atan(W' / 2V)``.

    Attributes:
        psi_deg: psi in degrees.
        psi_se_deg: its standard error.
        width_rate: W', the rate the trace widens.
        front_speed: V, the speed of the front.
    """

    psi_deg: float
    psi_se_deg: float
    width_rate: float
    front_speed: float


def opening_angle_from_growth(
    snapshots: Iterable,
    times: Sequence[float],
    grid: FieldGrid,
    h0: float,
    a_tol: float,
) -> GrowthAngle:
    """Opening angle from how fast the trace widens and the front advances.

    W(t) is the widest y extent of the trace (:func:`trace_width`), x_f(t) the lower edge of
    A > a_tol; both are fitted by lines in t, and the standard error propagates the two
    slope errors (taken as independent).

    Args:
        snapshots: (h, A) pairs or objects with ``.h`` and ``.A``; at least 3 of a growing
            triangular avalanche.
        times: their times.
        grid: the grid of the fields.
        h0: the depth of the undisturbed layer.
        a_tol: the level of the active set.

    Returns:
        The :class:`GrowthAngle`.

    Raises:
        ValueError: too few snapshots, an empty active set or a front that does not advance.
    """
    pairs = snapshot_pairs(snapshots)
    t = np.asarray(times, dtype=float)
    if len(pairs) < 3 or t.size != len(pairs):
        raise ValueError(f"need >= 3 snapshots with one time each; got {len(pairs)}, {t.size}")
    width = np.array([trace_width(h, h0, grid) for h, _ in pairs])
    front = np.array([avalanche_extent(a, grid, a_tol).lower for _, a in pairs])
    if not np.all(np.isfinite(front)):
        raise ValueError("the active set A > a_tol is empty in some snapshot")
    fw, ff = fit_line(t, width), fit_line(t, front)
    if ff.slope <= 0:
        raise ValueError(f"the front does not advance downhill (speed {ff.slope:.3g})")
    r = fw.slope / (2 * ff.slope)
    dr = math.hypot(fw.slope_se / (2 * ff.slope), r * ff.slope_se / ff.slope)
    psi = 2 * math.atan(r)
    return GrowthAngle(math.degrees(psi), math.degrees(2 * dr / (1 + r**2)), fw.slope, ff.slope)


def summary(
    h: Array,
    A: Array,
    h0: float,
    grid: FieldGrid,
    trigger: tuple[float, float],
    a_tol: float,
    noise: float = 0.0,
) -> dict[str, float | int | None]:
    """Diagnostics of one snapshot as plain numbers (for JSON metadata and claims).

    Args:
        h: the layer depth, (ny, nx).
        A: the flow amplitude, (ny, nx).
        h0: the depth of the undisturbed layer.
        grid: the grid of the fields.
        trigger: (x, y) of the trigger.
        a_tol: the level of the active set.
        noise: the noise amplitude of h.

    Returns:
        A dict with trace_area, trace_area_bound, trace_tol, psi_deg, psi_se_deg,
        psi_curvature_deg (:class:`OpeningAngle`; None where the trace has too few edge
        columns for a fit), upper_edge, lower_edge (active set A > a_tol),
        front_thickness, front_x, front_y, n_components, n_secondary.
    """
    tr = trace(h, h0, grid, noise=noise)
    try:
        ang = opening_angle(trace_edges(h, tr.level, grid, trigger[1], mask=tr.mask))
        psi, psi_se, curv = ang.psi_deg, ang.psi_se_deg, ang.curvature_deg
        curv = None if math.isnan(curv) else curv
    except ValueError:
        psi = psi_se = curv = None
    ext = avalanche_extent(A, grid, a_tol)
    ft = front_thickness(h, h0, grid)
    comps = active_components(A, grid, a_tol)
    return {
        "trace_area": tr.area,
        "trace_area_bound": tr.area_bound,
        "trace_tol": tr.tol,
        "psi_deg": psi,
        "psi_se_deg": psi_se,
        "psi_curvature_deg": curv,
        "upper_edge": None if math.isnan(ext.upper) else ext.upper,
        "lower_edge": None if math.isnan(ext.lower) else ext.lower,
        "front_thickness": ft.thickness,
        "front_x": ft.x,
        "front_y": ft.y,
        "n_components": len(comps.components),
        "n_secondary": comps.n_secondary,
    }
