"""Fronts inside an avalanche zone of the A-h model (Eqs. 12-13), followed in time: the main
front and the *secondary* fronts behind it, to decide what the paper's "small secondary
avalanches in the wake of large primary avalanche" (Fig. 4c, point B) are.

Why a new criterion. At point B the whole avalanche zone flows (A > A_TOL on > 99 % of it),
so a criterion that asks for a separate component of A > A_TOL behind the front
(:func:`numerics.avalanche.diagnostics.active_components`) cannot fire there. The paper's
images are h; a front is a ridge of thickened layer (h above its surroundings, steep drop
downhill: "at the front of the avalanche the layer depth is increased"). So a front is
sought in h, per frame, and a secondary avalanche is told from a patch at rest by following
it in time.

Per frame (:func:`frame_structures`; fields ``h[i, j]``, ``A[i, j]`` of shape (ny, nx), row i
across the slope, column j downhill, y periodic):
  * ridge prominence along x: R = h - max(min of h over the RIDGE_WINDOW upstream, min of h
    over the RIDGE_WINDOW downstream) -- how far h stands above the layer on both sides, so a
    ridge must rise above the upstream level AND drop downhill within the window (a step,
    like the uphill edge of a depleted zone, gives R = 0);
  * ridge cells: R > max(RIDGE_THETA * (max h - h0), RIDGE_FLOOR * h0), i.e. a tenth of the
    main front's thickening; components of at least MIN_AREA (8-connected, joined across the
    periodic y seam);
  * the static exterior: components of A <= A_TOL that touch the inflow or the outflow
    column (the undisturbed layer); the other components of A <= A_TOL of at least MIN_AREA
    are *islands at rest* inside the zone;
  * the main front: ridge components within MAIN_GAP of the static exterior or of the
    outflow (the ridge at the outer, downhill edge of the flowing zone); every other ridge
    component is a *candidate* secondary front: behind the main front, separate from it,
    inside the flowing zone (it may border an island).
Over frames (:func:`track`): candidates are linked frame to frame, nearest centroid first,
when the centroid moved by at most V_MAX dt + LINK_SLACK (y periodic). A track is
  * a SECONDARY AVALANCHE when it lasts >= N_PERSIST frames, its crest moves downhill by more
    than D_MOVE from its first to its last frame, and it flows *of its own*: the median over
    its frames of the mean A on its cells exceeds A_TOL and the mean A of the flowing cells
    around it (within FLOW_RING; 0 where none flow) -- a front of its own, moving;
  * a STOPPED ISLAND (a ridge that stays) when it lasts >= N_PERSIST frames but moves by at
    most D_MOVE, or does not flow;
  * transient otherwise (a ridge seen on fewer frames: not counted).
The thresholds below were set after one exploratory run of point B at dx = 1 (frames every 2
time units, the paper's t_end 180), before every run of the statistics
(:mod:`verification.studies.secondary`); each states why. Changed in issue 21 (before the
runs): "flows" was only A > A_TOL on the ridge, which every ridge at point B meets (the whole
zone flows); it is now measured against the flow around the ridge. The rule before is
``classify(track, "absolute")``.

Pure numpy/scipy; nothing here depends on the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import ndimage

# ---- criteria (module docstring); lengths in the model's units, times in its time units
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
FLOW_RULES = ("contrast", "absolute")  # flows of its own (since issue 21) / A > A_TOL (before)


@dataclass(frozen=True)
class Structure:
    """One ridge component of a frame: R-weighted crest centroid (x, y), its downhill-most
    x, area, largest prominence, mean A on its cells, mean A of the flowing cells within
    FLOW_RING around it (0 where none), whether it is part of the main front and whether it
    borders an island at rest (within MAIN_GAP of one)."""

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
    """A component of A <= A_TOL inside the zone (touching neither x boundary)."""

    x: float
    y: float
    area: float


@dataclass(frozen=True)
class Frame:
    """The structures of one frame, the ridge threshold used and the main thickening."""

    t: float
    threshold: float
    thickening: float
    structures: tuple[Structure, ...]
    islands: tuple[Island, ...]

    @property
    def candidates(self) -> tuple[Structure, ...]:
        return tuple(s for s in self.structures if not s.main)

    def as_dict(self) -> dict:
        return {"t": self.t, "threshold": self.threshold, "thickening": self.thickening,
                "structures": [asdict(s) for s in self.structures],
                "islands": [asdict(i) for i in self.islands]}

    @classmethod
    def from_dict(cls, d: dict) -> Frame:
        return cls(float(d["t"]), float(d["threshold"]), float(d["thickening"]),
                   tuple(Structure(**s) for s in d["structures"]),
                   tuple(Island(**i) for i in d["islands"]))


@dataclass(frozen=True)
class Grid:
    """Cell-centred uniform grid: x_j = (j + 1/2) dx, y_i = (i + 1/2) dy, y periodic."""

    dx: float
    dy: float
    periodic_y: bool = True

    def x(self, nx: int) -> np.ndarray:
        return (np.arange(nx) + 0.5) * self.dx

    def y(self, ny: int) -> np.ndarray:
        return (np.arange(ny) + 0.5) * self.dy


# --------------------------------------------------------------------------- per frame
def ridge_prominence(h: np.ndarray, n: int) -> np.ndarray:
    """R = h - max(min h over [x - n, x], min h over [x, x + n]) along each row (n cells;
    'nearest' beyond the ends). R >= 0; > 0 on a ridge narrower than the window."""
    s = n + 1
    up = ndimage.minimum_filter1d(h, s, axis=1, mode="nearest", origin=n - s // 2)
    down = ndimage.minimum_filter1d(h, s, axis=1, mode="nearest", origin=-(s // 2))
    return h - np.maximum(up, down)


def label(mask: np.ndarray, periodic_y: bool = True) -> tuple[np.ndarray, int]:
    """8-connected components of ``mask``, joined across the y seam when y is periodic;
    labels renumbered 1..n."""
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
    """(exterior mask, island mask, islands): components of A <= a_tol touching an x
    boundary column are the layer at rest outside; the others of >= MIN_AREA are islands."""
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
    """Mean A of the flowing cells (A > a_tol) within FLOW_RING of the cells (ii, jj), outside
    them; 0 where none flow (the ridge then runs on a layer at rest). Computed in the cells'
    bounding box widened by FLOW_RING (across the periodic y seam when the cells wrap), on
    the whole field when that box is as wide as the field."""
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
    """(threshold on R, main thickening max h - h0) of a frame (module docstring)."""
    thick = float(h.max()) - h0
    return max(RIDGE_THETA * thick, RIDGE_FLOOR * h0), thick


def frame_structures(t: float, h: np.ndarray, A: np.ndarray, h0: float, grid: Grid,
                     a_tol: float = A_TOL) -> Frame:
    """The ridge components of one frame, main front or candidate, and the islands at rest
    (module docstring)."""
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
    """One candidate followed over frames: (t, x, y, prominence, a_mean, by_island, a_around)
    each."""

    points: list[tuple[float, float, float, float, float, bool, float]] = field(
        default_factory=list)

    @property
    def t(self) -> np.ndarray:
        return np.array([p[0] for p in self.points])

    @property
    def x(self) -> np.ndarray:
        return np.array([p[1] for p in self.points])

    @property
    def n_frames(self) -> int:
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
        return float(np.median([p[4] for p in self.points]))

    @property
    def a_contrast(self) -> float:
        """Median over frames of A on the ridge minus A of the flow around it (FLOW_RING)."""
        return float(np.median([p[4] - p[6] for p in self.points]))

    @property
    def kind(self) -> str:
        return classify(self)

    def as_dict(self) -> dict:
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
    """'secondary', 'island' or 'transient' (module docstring); ``flows`` one of FLOW_RULES:
    'contrast' (flows of its own, since issue 21) or 'absolute' (A > A_TOL, before)."""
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
    """Link the candidates of consecutive frames into tracks: nearest pairs first, each pair
    closer than V_MAX dt + LINK_SLACK; ``ly`` the periodic width in y (None: not periodic).
    A track ends at the first frame without a match."""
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
    """Counts over a run: secondary avalanches, stopped ridges, transients, the most islands
    at rest in a frame, and the tracks (as dicts)."""
    tracks = track(frames, ly)
    kinds = [tr.kind for tr in tracks]
    return {"n_secondary": kinds.count("secondary"), "n_stopped": kinds.count("island"),
            "n_secondary_absolute": sum(classify(tr, "absolute") == "secondary"
                                        for tr in tracks),
            "n_transient": kinds.count("transient"),
            "max_islands": max((len(f.islands) for f in frames), default=0),
            "tracks": [tr.as_dict() for tr in tracks if tr.kind != "transient"]}
