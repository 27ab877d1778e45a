"""Fronts inside an avalanche zone of the A-h model (Eqs. 12-13), followed in time.

The main front and the *secondary* fronts behind it, to decide what the paper's "small
secondary avalanches in the wake of large primary avalanche" (Fig. 4c, point B) are. Where
the whole zone flows, a separate component of A behind the front cannot exist, so a front is
sought in h, as a ridge of thickened layer, and a secondary avalanche is told from a patch
at rest by following it in time.

Per frame (:func:`frame_structures`, a :class:`Frame` on a :class:`Grid`): the ridge
prominence of h along x (:func:`ridge_prominence`, :func:`ridge_threshold`), its connected
components (:func:`label`), each a :class:`Structure` (main front or candidate), and the
layer at rest (:func:`static_parts`: the exterior and each :class:`Island` inside the
zone; :func:`flow_around` the flow around a ridge). Over frames (:func:`track`): candidates
linked frame to frame into a :class:`Track`, classified (:func:`classify`) as a secondary
avalanche, a stopped island or a transient; :func:`summarize` counts them over a run. The
criteria, their thresholds (the module's constants) and why are stated on the
documentation's page of the A-h simulator.

Pure numpy/scipy; nothing here depends on the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import ndimage

# ---- criteria (docs: the A-h simulator page); lengths in model units, times in its time units
A_TOL = 0.02  # flowing: A > 0.02, the project's active-set level (verification.studies.runs)
RIDGE_WINDOW = 20.0  # 4 trigger widths: wider than a secondary ridge (~10 at point B), so its
#                      sides are in the window; narrower than the main front's long rear slope
#                      (~60-80), so only the main front's crest counts as ridge
RIDGE_THETA = 0.1  # a ridge stands a tenth of the main front's thickening max h - h0 above
#                    the layer on both sides (point B: ~1.6-1.9 against a main thickening of
#                    16-19; the explored secondary ridge stands ~5 above)
RIDGE_FLOOR = 0.05  # and at least 5 % of h0 (early, while the main front is still thin)
MIN_AREA = 4.0  # smallest structure: 4 cells at dx = 1, the old criterion's size
MAIN_GAP = 10.0  # main front: within 2 trigger widths of the layer at rest outside (the crest
#                  sits ~2-3 behind the lower edge of the active set at point B)
V_MAX = 4.0  # no structure moves faster than the fastest front (~2.3-2.9 at point B)
LINK_SLACK = 5.0  # plus one trigger width for the change of shape between frames
N_PERSIST = 5  # a structure, not a flicker: seen on >= 5 frames (10 time units at dt = 2)
D_MOVE = 10.0  # moving: its crest advances downhill by > 2 trigger widths (a ridge at rest
#                jitters by ~1 cell)
FLOW_RING = 10.0  # the flow around a ridge: cells within 2 trigger widths of it (about its own
#                   width at point B), so the ring samples the layer the ridge runs on
FLOW_RULES = ("contrast", "absolute")  # flows of its own (criteria version 2) / A > A_TOL (v1)

__all__ = ["A_TOL", "D_MOVE", "FLOW_RING", "FLOW_RULES", "LINK_SLACK", "MAIN_GAP", "MIN_AREA",
           "N_PERSIST", "RIDGE_FLOOR", "RIDGE_THETA", "RIDGE_WINDOW", "V_MAX", "Frame", "Grid",
           "Island", "Structure", "Track", "classify", "flow_around", "frame_structures",
           "label", "ridge_prominence", "ridge_threshold", "static_parts", "summarize", "track"]


@dataclass(frozen=True)
class Structure:
    """One ridge component of a frame.

    Attributes:
        x: x of the prominence-weighted crest centroid.
        y: y of that centroid (a circular mean when y is periodic).
        x_max: its downhill-most x.
        area: its area.
        prominence: its largest prominence R.
        a_mean: the mean A on its cells.
        main: whether it is part of the main front.
        by_island: whether it borders an island at rest (within ``MAIN_GAP`` of one).
        a_around: the mean A of the flowing cells within ``FLOW_RING`` around it (0 where
            none flow).
    """

    x: float
    y: float
    x_max: float
    area: float
    prominence: float
    a_mean: float
    main: bool
    by_island: bool
    a_around: float


@dataclass(frozen=True)
class Island:
    """A component of A <= A_TOL inside the zone (touching neither x boundary).

    Attributes:
        x: its centroid's x.
        y: its centroid's y.
        area: its area.
    """

    x: float
    y: float
    area: float


@dataclass(frozen=True)
class Frame:
    """The structures of one frame, the ridge threshold used and the main thickening.

    Attributes:
        t: the frame's time.
        threshold: the threshold on the ridge prominence.
        thickening: the main thickening max h - h0.
        structures: the ridge components, sorted by x.
        islands: the islands at rest, sorted by x.
    """

    t: float
    threshold: float
    thickening: float
    structures: tuple[Structure, ...]
    islands: tuple[Island, ...]

    @property
    def candidates(self) -> tuple[Structure, ...]:
        """The structures that are not part of the main front (candidate secondary fronts)."""
        return tuple(s for s in self.structures if not s.main)

    def as_dict(self) -> dict:
        """The frame as JSON-ready data.

        Returns:
            A dict of the numbers and the structures and islands as dicts.
        """
        return {"t": self.t, "threshold": self.threshold, "thickening": self.thickening,
                "structures": [asdict(s) for s in self.structures],
                "islands": [asdict(i) for i in self.islands]}

    @classmethod
    def from_dict(cls, d: dict) -> Frame:
        """The frame of :meth:`as_dict`.

        Args:
            d: a dict of :meth:`as_dict`.

        Returns:
            The frame.
        """
        return cls(float(d["t"]), float(d["threshold"]), float(d["thickening"]),
                   tuple(Structure(**s) for s in d["structures"]),
                   tuple(Island(**i) for i in d["islands"]))


@dataclass(frozen=True)
class Grid:
    """Cell-centred uniform grid: x_j = (j + 1/2) dx, y_i = (i + 1/2) dy.

    Attributes:
        dx: spacing in x.
        dy: spacing in y.
        periodic_y: whether y is periodic.
    """

    dx: float
    dy: float
    periodic_y: bool = True

    def x(self, nx: int) -> np.ndarray:
        """Column centres.

        Args:
            nx: columns.

        Returns:
            The (nx,) array.
        """
        return (np.arange(nx) + 0.5) * self.dx

    def y(self, ny: int) -> np.ndarray:
        """Row centres.

        Args:
            ny: rows.

        Returns:
            The (ny,) array.
        """
        return (np.arange(ny) + 0.5) * self.dy


# --------------------------------------------------------------------------- per frame
def ridge_prominence(h: np.ndarray, n: int) -> np.ndarray:
    """The ridge prominence of h along each row.

    ``R = h - max(min h over [x - n, x], min h over [x, x + n])``, n cells, the nearest
    value beyond the ends: how far h stands above the layer on both sides.

    Args:
        h: the layer depth, (ny, nx).
        n: the window in cells.

    Returns:
        R, >= 0, and > 0 on a ridge narrower than the window.
    """
    s = n + 1
    up = ndimage.minimum_filter1d(h, s, axis=1, mode="nearest", origin=n - s // 2)
    down = ndimage.minimum_filter1d(h, s, axis=1, mode="nearest", origin=-(s // 2))
    return h - np.maximum(up, down)


def label(mask: np.ndarray, periodic_y: bool = True) -> tuple[np.ndarray, int]:
    """8-connected components of ``mask``, joined across the y seam when y is periodic.

    Args:
        mask: the cells, (ny, nx) bool.
        periodic_y: whether y is periodic.

    Returns:
        (labels, n): the labels, renumbered 1..n (0 outside), and n.
    """
    labels, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=int))
    if not periodic_y or n == 0 or mask.shape[0] < 2:
        return labels, n
    parent = list(range(n + 1))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    top, bot, nx = labels[0], labels[-1], mask.shape[1]
    for dj in (-1, 0, 1):  # 8-connectivity across the seam
        lo, hi = max(0, -dj), min(nx, nx - dj)
        a, b = top[lo:hi], bot[lo + dj:hi + dj]
        both = (a > 0) & (b > 0)
        for u, v in zip(a[both], b[both], strict=True):
            ru, rv = find(int(u)), find(int(v))
            if ru != rv:
                parent[max(ru, rv)] = min(ru, rv)
    roots = np.array([find(k) for k in range(n + 1)])
    uniq, new = np.unique(roots, return_inverse=True)
    return new[labels].reshape(labels.shape), int(uniq.size - 1)


def _centroid_y(ii: np.ndarray, w: np.ndarray, ny: int, grid: Grid) -> float:
    """Weighted y centroid, a circular mean when y is periodic."""
    if not grid.periodic_y:
        return float(np.sum(w * (ii + 0.5)) / np.sum(w)) * grid.dy
    th = 2 * np.pi * (ii + 0.5) / ny
    ang = math.atan2(float(np.sum(w * np.sin(th))), float(np.sum(w * np.cos(th))))
    return (ang % (2 * np.pi)) * ny * grid.dy / (2 * np.pi)


def static_parts(A: np.ndarray, grid: Grid, a_tol: float = A_TOL
                 ) -> tuple[np.ndarray, np.ndarray, list[Island]]:
    """The layer at rest: the exterior and the islands inside the zone.

    Components of A <= a_tol touching an x boundary column are the layer at rest outside;
    the others of at least ``MIN_AREA`` are islands.

    Args:
        A: the flow amplitude, (ny, nx).
        grid: the grid of the fields.
        a_tol: the level of flowing.

    Returns:
        (exterior mask, island mask, islands sorted by x).
    """
    labels, n = label(A <= a_tol, grid.periodic_y)
    outside = set(np.unique(labels[:, [0, -1]]).tolist()) - {0}
    exterior = np.isin(labels, list(outside)) if outside else np.zeros(A.shape, bool)
    isl_mask = np.zeros(A.shape, bool)
    islands = []
    ny, nx = A.shape
    x = grid.x(nx)
    for k in set(range(1, n + 1)) - outside:
        ii, jj = np.nonzero(labels == k)
        if ii.size * grid.dx * grid.dy < MIN_AREA:
            continue
        isl_mask[ii, jj] = True
        w = np.ones(ii.size)
        islands.append(Island(float(x[jj].mean()), _centroid_y(ii, w, ny, grid),
                              ii.size * grid.dx * grid.dy))
    return exterior, isl_mask, sorted(islands, key=lambda i: i.x)


def _distance(mask: np.ndarray, grid: Grid, upto: float = MAIN_GAP) -> np.ndarray:
    """Distance from each cell to the nearest cell of ``mask`` (inf if none), exact up to
    ``upto`` (every use compares with a length <= upto): y periodic by padding the field
    with ``upto`` of its rows from the other side, not by tiling it whole."""
    if not mask.any():
        return np.full(mask.shape, np.inf)
    ny = mask.shape[0]
    if not grid.periodic_y:
        return ndimage.distance_transform_edt(~mask, sampling=(grid.dy, grid.dx))
    pad = min(ny, math.ceil(upto / grid.dy) + 1)
    m = np.vstack([mask[ny - pad:], mask, mask[:pad]])
    d = ndimage.distance_transform_edt(~m, sampling=(grid.dy, grid.dx))
    return d[pad:pad + ny]


def flow_around(ii: np.ndarray, jj: np.ndarray, A: np.ndarray, grid: Grid,
                a_tol: float = A_TOL) -> float:
    """Mean A of the flowing cells within ``FLOW_RING`` of the cells (ii, jj), outside them.

    Computed in the cells' bounding box widened by ``FLOW_RING`` (across the periodic y seam
    when the cells wrap), on the whole field when that box is as wide as the field.

    Args:
        ii: the cells' rows.
        jj: the cells' columns.
        A: the flow amplitude, (ny, nx).
        grid: the grid of the fields.
        a_tol: the level of flowing.

    Returns:
        The mean A, 0 where none flow (the ridge then runs on a layer at rest).
    """
    ny, nx = A.shape
    rows = _ring_rows(ii, ny, math.ceil(FLOW_RING / grid.dy), grid.periodic_y)
    if rows is None:
        mask = np.zeros(A.shape, bool)
        mask[ii, jj] = True
        ring = (_distance(mask, grid, FLOW_RING) <= FLOW_RING) & ~mask & (A > a_tol)
        return float(A[ring].mean()) if ring.any() else 0.0
    pj = math.ceil(FLOW_RING / grid.dx)
    cols = np.arange(max(jj.min() - pj, 0), min(jj.max() + pj + 1, nx))
    where = np.full(ny, -1)
    where[rows] = np.arange(rows.size)
    mask = np.zeros((rows.size, cols.size), bool)
    mask[where[ii], jj - cols[0]] = True
    sub = A[np.ix_(rows, cols)]
    d = ndimage.distance_transform_edt(~mask, sampling=(grid.dy, grid.dx))
    ring = (d <= FLOW_RING) & ~mask & (sub > a_tol)
    return float(sub[ring].mean()) if ring.any() else 0.0


def _ring_rows(ii: np.ndarray, ny: int, pad: int, periodic: bool) -> np.ndarray | None:
    """The rows of the cells' y extent padded by ``pad`` (the extent taken across the seam
    when periodic: the rows after the largest empty gap); None when it covers every row."""
    occ = np.unique(ii)
    if not periodic:
        return np.arange(max(occ[0] - pad, 0), min(occ[-1] + pad + 1, ny))
    gap = (np.roll(occ, -1) - occ) % ny  # rows from each occupied one to the next
    gap[gap == 0] = ny                   # one occupied row: the gap is all the others
    k = int(np.argmax(gap))
    start, span = int(occ[(k + 1) % occ.size]), ny - int(gap[k]) + 1
    if span + 2 * pad >= ny:
        return None
    return (start - pad + np.arange(span + 2 * pad)) % ny


def ridge_threshold(h: np.ndarray, h0: float) -> tuple[float, float]:
    """The threshold on the ridge prominence of a frame.

    Args:
        h: the layer depth, (ny, nx).
        h0: the depth of the undisturbed layer.

    Returns:
        (threshold, main thickening max h - h0): the threshold is
        ``max(RIDGE_THETA * (max h - h0), RIDGE_FLOOR * h0)``.
    """
    thick = float(h.max()) - h0
    return max(RIDGE_THETA * thick, RIDGE_FLOOR * h0), thick


def frame_structures(t: float, h: np.ndarray, A: np.ndarray, h0: float, grid: Grid,
                     a_tol: float = A_TOL) -> Frame:
    """The ridge components of one frame, main front or candidate, and the islands at rest.

    Args:
        t: the frame's time.
        h: the layer depth, (ny, nx).
        A: the flow amplitude, (ny, nx).
        h0: the depth of the undisturbed layer.
        grid: the grid of the fields.
        a_tol: the level of flowing.

    Returns:
        The :class:`Frame`.
    """
    ny, nx = h.shape
    n_win = max(1, int(round(RIDGE_WINDOW / grid.dx)))
    R = ridge_prominence(h, n_win)
    thr, thick = ridge_threshold(h, h0)
    labels, n = label(R > thr, grid.periodic_y)
    exterior, isl_mask, islands = static_parts(A, grid, a_tol)
    d_ext = _distance(exterior, grid)
    near_island = _distance(isl_mask, grid) <= MAIN_GAP
    x = grid.x(nx)
    out = []
    for k in range(1, n + 1):
        ii, jj = np.nonzero(labels == k)
        area = ii.size * grid.dx * grid.dy
        if area < MIN_AREA:
            continue
        w = R[ii, jj]
        main = bool(d_ext[ii, jj].min() <= MAIN_GAP or x[jj].max() >= nx * grid.dx - MAIN_GAP)
        out.append(Structure(float(np.sum(w * x[jj]) / np.sum(w)), _centroid_y(ii, w, ny, grid),
                             float(x[jj].max()), float(area), float(w.max()),
                             float(A[ii, jj].mean()), main, bool(near_island[ii, jj].any()),
                             flow_around(ii, jj, A, grid, a_tol)))
    return Frame(float(t), thr, thick, tuple(sorted(out, key=lambda s: s.x)), tuple(islands))


# --------------------------------------------------------------------------- over frames
@dataclass
class Track:
    """One candidate followed over frames.

    Attributes:
        points: per frame, (t, x, y, prominence, a_mean, by_island, a_around) of the
            :class:`Structure`.
    """

    points: list[tuple[float, float, float, float, float, bool, float]] = field(
        default_factory=list)

    @property
    def t(self) -> np.ndarray:
        """The frames' times."""
        return np.array([p[0] for p in self.points])

    @property
    def x(self) -> np.ndarray:
        """The crest's x per frame."""
        return np.array([p[1] for p in self.points])

    @property
    def n_frames(self) -> int:
        """The number of frames."""
        return len(self.points)

    @property
    def displacement(self) -> float:
        """Downhill displacement of the crest, last frame minus first."""
        return self.points[-1][1] - self.points[0][1]

    @property
    def speed(self) -> float:
        """Least-squares crest speed dx/dt (nan on one frame)."""
        return float(np.polyfit(self.t, self.x, 1)[0]) if self.n_frames >= 2 else math.nan

    @property
    def a_median(self) -> float:
        """Median over frames of the mean A on the ridge."""
        return float(np.median([p[4] for p in self.points]))

    @property
    def a_contrast(self) -> float:
        """Median over frames of A on the ridge minus A of the flow around it (FLOW_RING)."""
        return float(np.median([p[4] - p[6] for p in self.points]))

    @property
    def kind(self) -> str:
        """'secondary', 'island' or 'transient' (:func:`classify`, rule 'contrast')."""
        return classify(self)

    def as_dict(self) -> dict:
        """The track as JSON-ready data.

        Returns:
            A dict of its kind (by both rules), extent, displacement, speed, the medians of
            A and the points.
        """
        return {"kind": self.kind, "n_frames": self.n_frames, "t_first": self.points[0][0],
                "t_last": self.points[-1][0], "x_first": self.points[0][1],
                "x_last": self.points[-1][1], "y_mean": float(np.mean([p[2] for p in
                                                                       self.points])),
                "displacement": self.displacement, "speed": self.speed,
                "prominence_max": max(p[3] for p in self.points),
                "a_median": self.a_median, "a_contrast": self.a_contrast,
                "kind_absolute": classify(self, "absolute"),
                "by_island_frames": int(sum(bool(p[5]) for p in self.points)),
                "points": [list(p) for p in self.points]}


def classify(tr: Track, flows: str = "contrast") -> str:
    """Classify a track: a secondary avalanche, a stopped island or a transient.

    Args:
        tr: the track.
        flows: what "flows" means, one of ``FLOW_RULES``: 'contrast' (criteria version 2:
            the ridge flows more than the flow around it) or 'absolute' (version 1: A above
            ``A_TOL`` on the ridge).

    Returns:
        'secondary', 'island' or 'transient'.

    Raises:
        ValueError: an unknown rule.
    """
    if flows not in FLOW_RULES:
        raise ValueError(f"flows must be one of {FLOW_RULES}, got {flows!r}")
    if tr.n_frames < N_PERSIST:
        return "transient"
    flowing = tr.a_median > A_TOL and (flows == "absolute" or tr.a_contrast > 0)
    return "secondary" if tr.displacement > D_MOVE and flowing else "island"


def _gap(a: Structure, b: Structure, ly: float | None) -> float:
    dy = abs(a.y - b.y)
    if ly is not None:
        dy = min(dy, ly - dy)
    return math.hypot(a.x - b.x, dy)


def track(frames: Sequence[Frame], ly: float | None = None) -> list[Track]:
    """Link the candidates of consecutive frames into tracks.

    Nearest pairs first, each pair closer than ``V_MAX dt + LINK_SLACK``; a track ends at
    the first frame without a match.

    Args:
        frames: the frames, in time order.
        ly: the periodic width in y (None: not periodic).

    Returns:
        The list of tracks.
    """
    done: list[Track] = []
    open_: list[tuple[Track, Structure]] = []
    t_prev = None
    for fr in frames:
        cands = list(fr.candidates)
        reach = math.inf if t_prev is None else V_MAX * (fr.t - t_prev) + LINK_SLACK
        pairs = sorted((_gap(s, c, ly), i, j) for i, (_, s) in enumerate(open_)
                       for j, c in enumerate(cands))
        used_i: set[int] = set()
        used_j: set[int] = set()
        nxt: list[tuple[Track, Structure]] = []
        for d, i, j in pairs:
            if d > reach or i in used_i or j in used_j:
                continue
            used_i.add(i)
            used_j.add(j)
            tr = open_[i][0]
            tr.points.append(_point(fr.t, cands[j]))
            nxt.append((tr, cands[j]))
        done += [tr for i, (tr, _) in enumerate(open_) if i not in used_i]
        nxt += [(Track([_point(fr.t, c)]), c) for j, c in enumerate(cands) if j not in used_j]
        open_, t_prev = nxt, fr.t
    return done + [tr for tr, _ in open_]


def _point(t: float, s: Structure) -> tuple[float, float, float, float, float, bool, float]:
    return (float(t), s.x, s.y, s.prominence, s.a_mean, s.by_island, s.a_around)


def summarize(frames: Sequence[Frame], ly: float | None = None) -> dict:
    """Counts over a run.

    Args:
        frames: the frames, in time order.
        ly: the periodic width in y (None: not periodic).

    Returns:
        A dict of the counts of secondary avalanches (by both rules), stopped ridges and
        transients, the most islands at rest in a frame, and the non-transient tracks (as
        dicts).
    """
    tracks = track(frames, ly)
    kinds = [tr.kind for tr in tracks]
    return {"n_secondary": kinds.count("secondary"), "n_stopped": kinds.count("island"),
            "n_secondary_absolute": sum(classify(tr, "absolute") == "secondary"
                                        for tr in tracks),
            "n_transient": kinds.count("transient"),
            "max_islands": max((len(f.islands) for f in frames), default=0),
            "tracks": [tr.as_dict() for tr in tracks if tr.kind != "transient"]}
