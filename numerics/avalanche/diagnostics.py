"""Diagnostics of 2D avalanche fields of the A-h model (Eqs. 12-13), on plain arrays.

Fields are snapshots ``h[i, j]``, ``A[i, j]`` of shape (ny, nx) on a uniform grid: row i is
y_i = y0 + i dy (across the slope), column j is x_j = x0 + j dx (x points downhill, so
"uphill" is smaller x). :meth:`FieldGrid.cell_centred` gives the simulator's cell-centred
grid (x0 = dx/2, y0 = dy/2). Snapshots are pairs (h, A) or objects with ``.h`` and ``.A``
(e.g. ``zip(snaps.h, snaps.A)`` of the I/O's arrays (n, ny, nx)). Nothing here depends on
the simulator; each diagnostic states its method and its accuracy.

* :func:`trace` -- the trace, where h < h0 - tol (the paper: "the layer thickness h is
  decreased with respect to original value h0"). ``tol = fraction * dip`` with the dip
  ``h0 - min h``; ``fraction = 1/2`` puts the level at the middle of the edge profile,
  where |h_y| is largest and an error e in h moves the edge least (by e / |h_y|); a level
  below a few noise amplitudes (``noise``) would pick up noise, so tol >= 4 noise.
  Area = cell count x dx dy; its error is at most half a cell along the perimeter,
  |dArea| <= P max(dx, dy) / 2 (first order in the spacing).
* :func:`trace_edges` -- upper and lower edges y_up(x), y_lo(x) of the trace, per column,
  by linear interpolation of g = h - (h0 - tol) across y between the last inside and the
  first outside node. Error |dy_edge| <= dy^2 max|g_yy| / (8 min|g_y|) on the bracketing
  cell (second order; see :mod:`numerics.rho.trackers`), plus noise / |g_y|.
* :func:`opening_angle` -- psi of a triangular trace: least-squares lines through y_up(x)
  and y_lo(x) over the trace with ``trim_tip`` and ``trim_front`` (fractions of its length)
  cut off at the tip and at the front; psi = atan(s_up) - atan(s_lo) in degrees. The
  standard error comes from the residuals of the two fits, taken as independent; with
  edge errors that are correlated from column to column (smooth fields) it is a lower
  bound; the worst case for edge errors bounded by E over a fitted length L is
  |dpsi| <= 6 E / L (rad), returned as ``bound_deg`` given E. Neither covers curved edges:
  ``curvature_deg``, psi(front half) - psi(tip half), measures that systematic error.
* :func:`avalanche_extent` / :func:`edges_vs_time` -- the upper (min x) and lower (max x)
  edges of the set where A > a_tol (or |h - h0| > h_tol): crossings of the column profile
  m(x) = max_y A by linear interpolation, second-order like the trace edges.
* :func:`front_thickness` -- max(h) - h0 and its place, refined by the vertex of the local
  quadratic (9-point stencil) around the largest node: location O(dx^2), height O(dx^3).
* :func:`active_components` -- connected components of A > a_tol (8-connectivity,
  :func:`scipy.ndimage.label`, joined across y when y is periodic); the main avalanche is the
  component holding the most A; a *secondary avalanche* is any other component of at least
  ``min_cells`` cells whose centroid lies behind (uphill of) the main front.
* :func:`static_islands` -- regions at rest (A <= a_tol) enclosed by the active set (a spot
  left behind inside a flowing zone), the same labelling.
* :func:`trace_width` -- the widest y extent of the trace (cell count, error <= dy);
  :func:`snapshot_pairs` -- the checked (h, A) pairs of a snapshot sequence.
* :func:`opening_angle_from_growth` -- a second, independent psi from a sequence: a
  triangular trace of opening psi whose front advances at speed V widens at
  dW/dt = 2 V tan(psi/2), so psi = 2 atan(W' / 2V) from line fits of the trace width W(t)
  and the lower edge x_f(t) of the active set against time.
* :func:`summary` -- the diagnostics of one snapshot as a JSON-ready dict of floats.

The classification of an avalanche ('triangular', 'uphill' or 'none') from these
measurements is :mod:`numerics.avalanche.classify`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

Array = np.ndarray


@dataclass(frozen=True)
class FieldGrid:
    """Uniform grid of a (ny, nx) snapshot: x_j = x0 + j dx (downhill), y_i = y0 + i dy."""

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
        """Grid of cell centres x_j = (j + 1/2) Lx/nx, y_i = (i + 1/2) Ly/ny (the simulator's)."""
        dx, dy = lx / nx, ly / ny
        return cls(dx, dy, 0.5 * dx, 0.5 * dy, periodic_y)

    def x(self, nx: int) -> Array:
        """Column coordinates x_j."""
        return self.x0 + self.dx * np.arange(nx)

    def y(self, ny: int) -> Array:
        """Row coordinates y_i."""
        return self.y0 + self.dy * np.arange(ny)

    def column(self, x: float) -> float:
        """Fractional column index of the point x."""
        return (x - self.x0) / self.dx

    def row(self, y: float) -> float:
        """Fractional row index of the point y."""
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
    """The trace: ``mask`` (h < level), ``level = h0 - tol``, ``area`` and its error bound."""

    mask: Array
    h0: float
    tol: float
    level: float
    area: float
    area_bound: float


def trace_tolerance(h: Array, h0: float, fraction: float = 0.5, noise: float = 0.0) -> float:
    """tol = max(fraction * (h0 - min h), 4 noise); 0 < fraction < 1 (module docstring)."""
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
    """Trace of an avalanche: the cells where h < h0 - tol (see the module docstring).

    With ``largest_only`` only the largest connected component is kept, which drops
    isolated noise cells. An empty trace (no dip above the noise) has area 0.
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
    """Per column: x, the upper edge y_up(x) and lower edge y_lo(x) (NaN where undefined)."""

    x: Array
    upper: Array
    lower: Array

    @property
    def valid(self) -> Array:
        return np.isfinite(self.upper) & np.isfinite(self.lower)


def trace_edges(
    h: Array, level: float, grid: FieldGrid, y_center: float, mask: Array | None = None
) -> TraceEdges:
    """Edges of {h < level} per column, sub-grid by linear interpolation in y.

    In each column the inside run (h < level) that holds the row nearest ``y_center`` (the
    trigger's y, the trace's axis) is taken; its edges are the zero crossings of
    g = h - level between its end nodes and the next outside nodes. Columns where that row
    is outside, or the run touches the first/last row, get NaN. With ``mask`` (the
    :attr:`Trace.mask`, a connected component of h < level) only its cells count as inside,
    so a separate dip (e.g. the trigger's) does not add edge points; the mask's boundary
    nodes in a column are then still bracketing a crossing of g.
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
    """y = intercept + slope x by least squares over n points; ``slope_se`` its standard error."""

    slope: float
    intercept: float
    slope_se: float
    rms: float
    n: int


def fit_line(x: Array, y: Array) -> LineFit:
    """Ordinary least squares line; se(slope) = sqrt(s^2 / Sxx), s^2 = RSS / (n - 2)."""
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
    """psi (degrees) between the fitted edges, its standard error, the fits and the range used.

    ``bound_deg(E)`` is the worst-case psi error for edge errors bounded by E (6 E / L).
    ``psi_halves_deg``: psi fitted on the tip-side and the front-side half of the range; on
    a straight-sided (triangular) trace they agree within their errors, on curved edges they
    do not, and ``curvature_deg`` = their difference is then the systematic error of psi.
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
        return self.psi_halves_deg[1] - self.psi_halves_deg[0]

    def bound_deg(self, edge_error: float) -> float:
        length = self.x_range[1] - self.x_range[0]
        return math.degrees(6.0 * edge_error / length)


def opening_angle(
    edges: TraceEdges, trim_tip: float = 0.2, trim_front: float = 0.2, min_points: int = 5
) -> OpeningAngle:
    """Opening angle of a triangular trace from its edges (module docstring).

    The trace runs from the first to the last column where both edges exist (tip at small
    x, front at large x); ``trim_tip`` and ``trim_front`` of that length are left out,
    where the edges bend into the tip and into the front.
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
    """:func:`trace` (largest component), :func:`trace_edges` on its mask, :func:`opening_angle`."""
    tr = trace(h, h0, grid, fraction=fraction, noise=noise)
    edges = trace_edges(h, tr.level, grid, y_center, mask=tr.mask)
    return opening_angle(edges, trim_tip, trim_front)


# --------------------------------------------------------------------------- avalanche extent
@dataclass(frozen=True)
class Extent:
    """Upper (min x, uphill) and lower (max x, downhill) edges of the active set; NaN if empty."""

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
    """Edges of {|field - reference| > tol}: for A use reference 0, for h use reference h0.

    The x edges are crossings of m(x) = max_y |field - reference| (the set's projection on
    x), the y edges of max_x; both by linear interpolation (second order, module docstring).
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
    """Edges against time and straight-line speeds (NaN where fewer than 2 valid points)."""

    t: Array
    upper: Array
    lower: Array
    upper_speed: float
    lower_speed: float

    def moves_uphill(self, x_trigger: float, margin: float) -> bool:
        """Uphill motion: the upper edge ends more than ``margin`` uphill of the trigger
        (x < x_trigger - margin) and has moved uphill by more than ``margin``."""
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
    """:func:`avalanche_extent` of each snapshot; speeds are least-squares slopes dx/dt."""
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
    """max(h) - h0 and its place (x, y), refined by a local quadratic (module docstring)."""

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
    smooth peak resolved by the grid (dx, dy well below its width). Rows wrap when y is
    periodic; a maximum on a boundary that does not wrap is not refined.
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
    """One connected active region: cells, area, sum of A dx dy, centroid, x range, max A."""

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
    """All components (``main`` is the index of the main avalanche) and the secondary ones."""

    components: list[Component]
    main: int | None
    secondary: list[Component]

    @property
    def n_secondary(self) -> int:
        return len(self.secondary)


def active_components(A: Array, grid: FieldGrid, a_tol: float, min_cells: int = 4) -> Components:
    """Components of A > a_tol; secondary avalanches behind the main front (module docstring).

    The y centroid of a component across the periodic seam is a circular mean.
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
    """Regions at rest (A <= a_tol) enclosed by the active set: their cell counts, areas and
    centroids (x, y)."""

    cells: list[int]
    areas: list[float]
    centroids: list[tuple[float, float]]

    @property
    def n(self) -> int:
        return len(self.cells)


def static_islands(A: Array, grid: FieldGrid, a_tol: float, min_cells: int = 4) -> Islands:
    """Islands at rest inside a flowing zone: components (8-connected, joined across a
    periodic y) of A <= a_tol that touch neither x boundary column and, for a y that is not
    periodic, neither y boundary row, of at least ``min_cells`` cells. A uniform layer at
    rest has none; an avalanche zone that flows everywhere has none; a patch left behind
    (stopped, or not yet reached) inside the zone is one."""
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
    """The (h, A) pairs of snapshots given as pairs or as objects with ``.h`` and ``.A``,
    each field checked (2D, finite)."""
    out = []
    for s in snapshots:
        h, a = (s.h, s.A) if hasattr(s, "h") else s
        out.append((_check_field("h", h), _check_field("A", a)))
    return out


def trace_width(h: Array, h0: float, grid: FieldGrid) -> float:
    """Largest y extent (over columns) of the trace, in length units; 0 if there is none.
    Counted in cells: error at most one cell, dy."""
    tr = trace(h, h0, grid)
    if not tr.mask.any():
        return 0.0
    return float(tr.mask.sum(axis=0).max() * grid.dy)


@dataclass(frozen=True)
class GrowthAngle:
    """psi = 2 atan(W' / 2V) (degrees), its standard error and the two speeds."""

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
    """Opening angle from how fast the trace widens and the front advances (module docstring).

    W(t): widest y extent of the trace (:func:`trace`, cell count, error <= dy); x_f(t):
    lower edge of A > a_tol. Both fitted by lines in t; the standard error propagates the two
    slope errors (independent). Needs >= 3 snapshots of a growing triangular avalanche.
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

    Keys: trace_area, trace_area_bound, trace_tol, psi_deg, psi_se_deg, psi_curvature_deg
    (:class:`OpeningAngle`; None where the
    trace has too few edge columns for a fit), upper_edge, lower_edge (active set A > a_tol),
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
