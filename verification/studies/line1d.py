"""One-dimensional avalanches: a layer uniform in y, a trigger localized in x only.

The common ground of the A-h model (Eqs. 12-13) and the depth-resolved model of Eq. 4 in x-z:
both produce a :class:`Trace1D` (the amplitude ``A(x, t)`` and the depth ``h(x, t)`` on the
same cells, x downhill), :func:`measure` reads the same numbers off either
(:class:`LineMeasures`, its speeds as :class:`SpeedFit`), and :func:`nucleation_threshold`
bisects the trigger amplitude ``a0`` of any model through a runner ``a0 -> Trace1D`` (a
:class:`Threshold`).

The A-h model in 1D (:func:`ah_trace`) is the 2D simulator of :mod:`numerics.avalanche` on one
row, periodic in y with ``dy = dx`` (the row is its own neighbour, so the y differences
vanish exactly), the trigger a stripe; inflow-outflow in x. The criteria of :func:`measure`
were fixed before the runs they judge. The runs, the criteria's reasons and what they found
at points A and B are on the docs page of this study. Registers no claim.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import io as aio
from numerics.avalanche.diagnostics import EdgeHistory, fit_line
from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.support import jsonable

from . import runs as R
from . import specs as SP

__all__ = ["A_TOL", "KINDS", "LATE_FROM", "MARGIN_CELLS", "MIN_FIT_FRAMES", "NUCLEATED",
           "OUTFLOW_MARGIN", "TRACE_FORMAT", "WHOLE_LAYER", "LineMeasures", "SpeedFit",
           "Threshold", "Trace1D", "ah_runner", "ah_trace", "edges", "frame_times",
           "line_params", "margin_for", "measure", "nucleation_threshold", "one_numba_thread",
           "spreading_travel"]

# ---- criteria of measure(), fixed before the runs they judge
#: the active set is A > A_TOL -- the project's level (verification.studies.runs), far below the
#: flowing branch A+ ~ 0.7-1 and above the decaying tail of a trigger that dies
A_TOL = R.A_TOL
#: the front is at the outflow within this of x = L (the pile-up sits a few cells behind the
#: edge): the 2D runs' value (verification.studies.specs.OUTFLOW_MARGIN); the same distance
#: from x = 0 marks the upper edge at the inflow, where it can move no further uphill
OUTFLOW_MARGIN = SP.OUTFLOW_MARGIN
#: the edge speeds are fitted over the second half of the time the front runs inside -- past
#: the trigger's collapse (t < ~20 at point A, dx = 1), as the 2D claims (specs.measure)
LATE_FROM = 0.5
#: a speed needs a line fit with a standard error -- at least 3 frames in the window
MIN_FIT_FRAMES = 3
#: the uphill margin, pre-stated -- MARGIN_CELLS cells (as the 2D criterion fixed before the
#: runs, specs.MARGIN_CELLS) plus the trigger's width. It must exceed the trigger's own
#: spreading, which in 1D below h_s (h0 = 0.999 h_s, a0 = 1, width 5) moves the A_TOL edge
#: 1.48 (dx = 1) / 1.56 (dx = 1/2) uphill at point A and 1.49 / 1.57 at point B -- the 2D
#: margin_of's reference, measured by :func:`spreading_travel`; 5 cells + 5 = 10 at dx = 1 is
#: six times that, and a quarter of point B's uphill travel (~40 in Lx = 200). Not the
#: measured margin itself: a depth-model trace has no A-h reference run below h_s.
MARGIN_CELLS = SP.MARGIN_CELLS
#: the whole layer in motion -- A > A_TOL on at least this fraction of the cells at the end (no
#: deposit at rest anywhere), the 2D type map's level (verification.studies.type_map)
WHOLE_LAYER = 0.99
KINDS = ("none", "triangular", "uphill", "whole-layer")
TRACE_FORMAT = "avalanches-trace1d/1"


# --------------------------------------------------------------------------- the trace
@dataclass(frozen=True, eq=False)
class Trace1D:
    """A 1D avalanche: frames ``A[k]``, ``h[k]`` (over the cell centres x) at times ``t[k]``.

    The domain is ``[x[0] - dx/2, x[-1] + dx/2]``, x downhill, the outflow at its downhill end.
    Arrays are stored read-only.

    Attributes:
        t: the times, ``(n_t,)``, strictly increasing.
        x: the cell centres, ``(n_x,)``, uniform with spacing ``dx``.
        A: the amplitude, ``(n_t, n_x)`` (Eq. 11's A; for the depth model its projection).
        h: the depth, ``(n_t, n_x)``, positive.
        h0: the undisturbed depth.
        dx: the spacing.
        x_trigger: the trigger's centre.
        trigger_width: the trigger's width.
        meta: the model and its parameters (JSON-ready).

    Raises:
        ValueError: non-finite values, inconsistent shapes, times not increasing, a
            non-uniform grid, or a non-positive depth, spacing or width.
    """

    t: np.ndarray
    x: np.ndarray
    A: np.ndarray
    h: np.ndarray
    h0: float
    dx: float
    x_trigger: float
    trigger_width: float
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        arrays = {}
        for name in ("t", "x", "A", "h"):
            a = np.array(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(a)):
                raise ValueError(f"Trace1D.{name} has non-finite values")
            a.setflags(write=False)
            arrays[name] = a
        t, x, A, h = arrays["t"], arrays["x"], arrays["A"], arrays["h"]
        if t.ndim != 1 or x.ndim != 1 or A.shape != (t.size, x.size) or h.shape != A.shape:
            raise ValueError(f"Trace1D needs t (n_t,), x (n_x,), A and h (n_t, n_x); got "
                             f"t{t.shape} x{x.shape} A{A.shape} h{h.shape}")
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("Trace1D.t must hold at least 2 strictly increasing times")
        for name in ("h0", "dx", "x_trigger", "trigger_width"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"Trace1D.{name} must be finite")
        if not (self.h0 > 0 and self.dx > 0 and self.trigger_width > 0):
            raise ValueError("Trace1D needs h0 > 0, dx > 0 and trigger_width > 0")
        if x.size < 3 or not np.allclose(np.diff(x), self.dx, rtol=1e-9, atol=0):
            raise ValueError(f"Trace1D.x must be >= 3 cell centres spaced dx = {self.dx}")
        if h.min() <= 0:
            raise ValueError(f"Trace1D.h must be positive (min {h.min():.3g})")
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        for name in ("h0", "dx", "x_trigger", "trigger_width"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "meta", jsonable(dict(self.meta)))

    @property
    def x_in(self) -> float:
        """The upstream (inflow) end of the domain."""
        return float(self.x[0] - 0.5 * self.dx)

    @property
    def x_out(self) -> float:
        """The downstream (outflow) end of the domain."""
        return float(self.x[-1] + 0.5 * self.dx)

    def until(self, t_end: float) -> Trace1D:
        """The frames with ``t <= t_end`` (at least 2), as the trace of a shorter run.

        Args:
            t_end: the last time kept.

        Returns:
            The shorter :class:`Trace1D`.
        """
        n = max(int(np.searchsorted(self.t, t_end, side="right")), 2)
        return dataclasses.replace(self, t=self.t[:n], A=self.A[:n], h=self.h[:n])

    def save(self, path: str | os.PathLike) -> Path:
        """Write the trace as one ``.npz`` (arrays t, x, A, h; JSON meta; no pickle), atomically.

        Args:
            path: the file.

        Returns:
            The path written.
        """
        meta = {"format": TRACE_FORMAT, "h0": self.h0, "dx": self.dx,
                "x_trigger": self.x_trigger, "trigger_width": self.trigger_width,
                "meta": self.meta}
        return aio.write_npz(path, meta, t=self.t, x=self.x, A=self.A, h=self.h)

    @classmethod
    def load(cls, path: str | os.PathLike) -> Trace1D:
        """Read a trace written by :meth:`save` (with ``allow_pickle=False``).

        Args:
            path: the file.

        Returns:
            The :class:`Trace1D`.
        """
        meta, arr = aio.read_npz(path, TRACE_FORMAT)
        return cls(arr["t"], arr["x"], arr["A"], arr["h"], meta["h0"], meta["dx"],
                   meta["x_trigger"], meta["trigger_width"], meta["meta"])


# --------------------------------------------------------------------------- the A-h model
def line_params(params: av.AvalancheParams) -> av.AvalancheParams:
    """``params`` as the 1D problem that :func:`ah_trace` runs.

    Args:
        params: the 2D problem.

    Returns:
        The same with one row, ``Ly = dx`` (so ``dy = dx``) and the trigger a stripe
        (``TriggerSpec.stripe``); x, the physics and the rest of the trigger unchanged.
    """
    return dataclasses.replace(params, ny=1, Ly=params.dx,
                               trigger=dataclasses.replace(params.trigger, stripe=True))


def frame_times(t_end: float, every: float) -> tuple[float, ...]:
    """The frame times 0, every, 2 every, ... up to ``t_end``, and ``t_end`` itself.

    Args:
        t_end: the end time (finite, positive).
        every: the interval, in ``(0, t_end]``.

    Returns:
        The times.

    Raises:
        ValueError: a bad ``t_end`` or ``every``.
    """
    if not (t_end > 0 and math.isfinite(t_end)):
        raise ValueError(f"t_end must be finite and > 0, got {t_end}")
    if not (0 < every <= t_end):
        raise ValueError(f"every must lie in (0, t_end = {t_end}], got {every}")
    n = int(math.floor(t_end / every + 1e-9))
    ts = [round(k * every, 12) for k in range(n + 1)]
    if ts[-1] < t_end * (1 - 1e-12):
        ts.append(float(t_end))
    return tuple(ts)


@contextlib.contextmanager
def one_numba_thread() -> Iterator[None]:
    """One numba thread inside the block; the caller's count restored after it.

    On a few hundred cells the threads' barriers cost more than they save.

    Yields:
        None.
    """
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(n)


def ah_trace(params: av.AvalancheParams, t_end: float, every: float,
             scheme: str = DEFAULT_SCHEME, cache: bool = True) -> Trace1D:
    """The A-h model (Eqs. 12-13) in 1D: :func:`line_params` of ``params``, row 0 of the fields.

    Runs on one numba thread, through the project's run cache
    (:func:`verification.studies.runs.run`): deterministic.

    Args:
        params: the problem (its Lx, nx, physics and trigger a0, width, x0_frac; ny, Ly and
            the stripe are set here); inflow-outflow in x.
        t_end: the end time.
        every: the interval between frames (:func:`frame_times`).
        scheme: the A-h scheme.
        cache: False: recompute and store nothing.

    Returns:
        The :class:`Trace1D`.

    Raises:
        ValueError: a periodic x (the measurements assume an outflow downstream).
    """
    if params.bc != "inflow-outflow":
        raise ValueError(f"ah_trace runs inflow-outflow in x, got bc = {params.bc!r}")
    q = line_params(params)
    ts = frame_times(t_end, every)
    spec = R.RunSpec("line1d", q, float(t_end), ts, diag_every=float(t_end), scheme=scheme)
    with one_numba_thread():
        if cache:
            run = R.run(spec, progress=False)
            t, A, h, stats = run.fields.t, run.fields.A, run.fields.h, run.stats
            from_cache = run.from_cache
        else:
            from numerics.avalanche.simulator import Simulator, initial_state

            sim = Simulator(q, scheme)
            res = sim.run(initial_state(q), float(t_end), save_at=ts)
            t, A, h = res.t, res.A, res.h
            stats = {"n_steps": res.n_steps, "wall_s": res.wall_s}
            from_cache = False
    meta = {"model": "A-h", "equations": "Aranson & Tsimring (2001) Eqs. 12-13",
            "params": q.as_dict(), "scheme": scheme, "t_end": float(t_end),
            "every": float(every), "cache_key": spec.key(), "from_cache": from_cache,
            "n_steps": stats.get("n_steps"), "wall_s": stats.get("wall_s"),
            "mass_budget_error": stats.get("mass_budget_error")}
    return Trace1D(np.asarray(t, dtype=float), q.x(), A[:, 0, :], h[:, 0, :], q.h0, q.dx,
                   q.trigger.x0_frac * q.Lx, q.trigger.width, meta)


def ah_runner(params: av.AvalancheParams, t_end: float, every: float,
              scheme: str = DEFAULT_SCHEME, cache: bool = True
              ) -> Callable[[float], Trace1D]:
    """The A-h model on ``params`` as a function of the trigger amplitude.

    Args:
        params: the problem; its trigger's ``a0`` is replaced.
        t_end: the end time.
        every: the interval between frames.
        scheme: the A-h scheme.
        cache: False: recompute and store nothing.

    Returns:
        ``runner(a0)``: :func:`ah_trace` of the problem with trigger ``a0`` (for
        :func:`nucleation_threshold`).
    """
    def runner(a0: float) -> Trace1D:
        p = dataclasses.replace(params, trigger=dataclasses.replace(params.trigger, a0=a0))
        return ah_trace(p, t_end, every, scheme, cache)

    return runner


def spreading_travel(params: av.AvalancheParams, t_end: float = 20.0, every: float = 0.5,
                     cache: bool = True) -> float:
    """How far the trigger of ``params`` moves the ``A > A_TOL`` upper edge uphill by itself.

    The A-h run in 1D in a layer ``0.999 h_s(delta0)`` (``specs.SUB_HS_FACTOR``: nothing flows
    below ``h_s``, and the spreading is largest just below it), the trigger at the middle of a
    box of ``specs.SPREAD_BOX_WIDTHS`` widths. The reference for :data:`MARGIN_CELLS` (the 1D
    analogue of ``specs.margin_of``).

    Args:
        params: the problem (its delta0, trigger and spacing are used).
        t_end: the end time (the edge peaks at t ~ 5-7).
        every: the interval between frames.
        cache: False: recompute and store nothing.

    Returns:
        ``up[0] - min(up)``, the uphill travel of the upper edge.

    Raises:
        RuntimeError: the trigger has no edge after t = 0.
    """
    h_s = av.bistable_band(float(params.delta0))[0]
    w = params.trigger.width
    nx = 2 * math.ceil(SP.SPREAD_BOX_WIDTHS * w / (2 * params.dx) - 1e-9)
    q = dataclasses.replace(params, h0=SP.SUB_HS_FACTOR * h_s, Lx=nx * params.dx, nx=nx,
                            trigger=dataclasses.replace(params.trigger, x0_frac=0.5),
                            check_band=False)
    tr = ah_trace(q, t_end, every, cache=cache)
    up = np.array([edges(a, tr.x, A_TOL)[0] for a in tr.A])
    if not np.isfinite(up[1:]).any():
        raise RuntimeError("spreading_travel: the trigger has no A > A_TOL edge after t = 0")
    return float(up[0] - np.nanmin(up[1:]))


# --------------------------------------------------------------------------- measurements
def edges(a: np.ndarray, x: np.ndarray, tol: float) -> tuple[float, float]:
    """The first and last crossing of ``a = tol`` along x (``a > tol`` inside).

    By linear interpolation between the last cell outside and the first inside (second order,
    as :func:`numerics.avalanche.diagnostics.avalanche_extent`); a cell inside at the
    domain's end gives its centre.

    Args:
        a: the field on the cells.
        x: the cell centres.
        tol: the level.

    Returns:
        ``(upper, lower)``; ``(nan, nan)`` if no cell is inside.
    """
    inside = np.flatnonzero(a > tol)
    if inside.size == 0:
        return math.nan, math.nan
    dx = float(x[1] - x[0])
    j0, j1 = int(inside[0]), int(inside[-1])
    up = float(x[j0]) if j0 == 0 else float(x[j0 - 1] + dx * _crossing(a[j0 - 1] - tol,
                                                                        a[j0] - tol))
    last = a.size - 1
    lo = float(x[j1]) if j1 == last else float(x[j1] + dx * _crossing(a[j1] - tol,
                                                                       a[j1 + 1] - tol))
    return up, lo


def _crossing(f0: float, f1: float) -> float:
    return float(f0 / (f0 - f1)) if f0 != f1 else 0.5


@dataclass(frozen=True)
class SpeedFit:
    """A straight-line speed over a window of frames.

    Attributes:
        speed: the slope (nan: too few frames).
        speed_se: its standard error.
        t_from: the window's first frame time.
        t_to: the window's last frame time.
        n: the frames fitted.
    """

    speed: float
    speed_se: float
    t_from: float
    t_to: float
    n: int


def _speed(t: np.ndarray, x: np.ndarray) -> SpeedFit:
    ok = np.isfinite(x)
    if ok.sum() < MIN_FIT_FRAMES:
        return SpeedFit(math.nan, math.nan, math.nan, math.nan, int(ok.sum()))
    f = fit_line(t[ok], x[ok])
    return SpeedFit(f.slope, f.slope_se, float(t[ok][0]), float(t[ok][-1]), f.n)


def _peak(f: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(value, place) of the largest node of f, refined by the vertex of the 3-point parabola
    (as diagnostics.front_thickness in 2D); a node on the boundary or not a strict maximum is
    kept."""
    j = int(np.argmax(f))
    if 0 < j < f.size - 1:
        c = f[j + 1] - 2 * f[j] + f[j - 1]
        if c < 0:
            s = 0.5 * (f[j - 1] - f[j + 1]) / c
            if abs(s) <= 0.5:
                return float(f[j] - 0.125 * (f[j + 1] - f[j - 1]) ** 2 / c), float(
                    x[j] + s * (x[1] - x[0]))
    return float(f[j]), float(x[j])


@dataclass(frozen=True, eq=False)
class LineMeasures:
    """What :func:`measure` reads off a :class:`Trace1D`.

    Lengths in x units, speeds per unit time; nan where undefined. Profile numbers are taken
    at ``t_ref``.

    Attributes:
        kind: the type, one of :data:`KINDS`.
        reason: why, in words.
        a_tol: the active level.
        margin: the uphill margin used.
        x_trigger: the trigger's centre.
        t: the frame times.
        upper: per frame, the uphill edge of ``A > a_tol``.
        lower: per frame, the downhill edge.
        active_length: per frame, the length of the active set.
        a_integral: per frame, the integral of A dx.
        t_outflow: the first frame with the lower edge within :data:`OUTFLOW_MARGIN` of the
            outflow (None: never).
        t_ref: the last frame before it (the end if never).
        front: the lower edge's speed fit over the late window.
        upper_fit: the upper edge's, over the late frames with the edge off the inflow.
        upper_excursion: ``x_trigger - min(upper)``: how far uphill of the trigger centre it
            got (the initial edge is already ``width sqrt(ln(a0/a_tol))`` uphill).
        upper_excursion_t: when.
        upper_travel: ``upper[0] - min(upper)``, signed: how far it moved uphill from its
            start (what the type is judged on).
        upper_end: its last finite position.
        t_whole: the first frame with the whole layer in motion (None: never).
        h_min: the lowest h at rest (``A <= a_tol``) uphill of the lower edge (everywhere if
            nothing is active; nan if nothing behind is at rest).
        h_min_x: where.
        h_wake: h of the resting cell next to the active set's upper edge: the deposit a
            downhill-only front leaves (for an uphill one, the layer on the inflow side).
        front_height: ``max(h - h0)``, refined by a parabola.
        front_height_x: where.
        front_height_max: the largest front height over the frames up to ``t_ref``.
        mass_deficit: the integral of ``(h0 - h)+ dx``.
        mass_surplus: the integral of ``(h - h0)+ dx``.
        mass_net: the integral of ``(h - h0) dx``: zero while mass is conserved and nothing
            has left or entered (an active cell at the inflow lets mass in).
    """

    kind: str
    reason: str
    a_tol: float
    margin: float
    x_trigger: float
    t: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    active_length: np.ndarray
    a_integral: np.ndarray
    t_outflow: float | None
    t_ref: float
    front: SpeedFit
    upper_fit: SpeedFit
    upper_excursion: float
    upper_excursion_t: float
    upper_travel: float
    upper_end: float
    t_whole: float | None
    h_min: float
    h_min_x: float
    h_wake: float
    front_height: float
    front_height_x: float
    front_height_max: float
    mass_deficit: float
    mass_surplus: float
    mass_net: float

    @property
    def front_speed(self) -> float:
        """The front's (lower edge's) late speed."""
        return self.front.speed

    @property
    def front_speed_se(self) -> float:
        """Its standard error."""
        return self.front.speed_se

    @property
    def upper_speed(self) -> float:
        """The upper edge's late speed (frames off the inflow)."""
        return self.upper_fit.speed

    @property
    def upper_speed_se(self) -> float:
        """Its standard error."""
        return self.upper_fit.speed_se

    def summary(self) -> dict:
        """The scalar measurements as JSON-ready numbers (no series).

        Returns:
            A dict of the fields but the series, the fits as dicts.
        """
        skip = {"t", "upper", "lower", "active_length", "a_integral"}
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in skip}
        d["front"], d["upper_fit"] = dataclasses.asdict(self.front), dataclasses.asdict(
            self.upper_fit)
        return jsonable(d)


def _kind(t: np.ndarray, n_act: np.ndarray, a_int: np.ndarray, eh: EdgeHistory,
          x_trigger: float, margin: float) -> tuple[str, str]:
    """'none', 'uphill' or 'triangular' of the judged frames (:func:`measure`)."""
    if n_act[-1] == 0:
        return "none", f"no active cells at t = {t[-1]:g}"
    mid = min(max(int(np.searchsorted(t, 0.5 * (t[0] + t[-1]))), 0), t.size - 2)
    if a_int[-1] < a_int[mid]:
        return "none", (f"decaying: integral of A {a_int[-1]:.3g} at t = {t[-1]:g} < "
                        f"{a_int[mid]:.3g} at t = {t[mid]:g}")
    if eh.moves_uphill(x_trigger, margin):
        return "uphill", (f"upper edge {eh.upper[-1]:.4g} < x_t - margin = "
                          f"{x_trigger - margin:.4g} and < its start {eh.upper[0]:.4g} - margin")
    return "triangular", (f"upper edge ends at {eh.upper[-1]:.4g}, not more than "
                          f"the margin {margin:.3g} uphill of the trigger or of its start")


def margin_for(trace: Trace1D) -> float:
    """The pre-stated uphill margin of a trace: ``MARGIN_CELLS dx`` + the trigger's width.

    Args:
        trace: the trace.

    Returns:
        The margin.
    """
    return MARGIN_CELLS * trace.dx + trace.trigger_width


def measure(trace: Trace1D, *, a_tol: float = A_TOL, margin: float | None = None
            ) -> LineMeasures:
    """The 1D avalanche's numbers, the same for either model.

    Edges are :func:`edges` of ``A > a_tol`` per frame. The frames judged are those before
    ``t_outflow`` (at least 2): an avalanche leaving the domain loses A through the boundary,
    which is not decay. Speeds are line fits over the late window
    ``t_0 + LATE_FROM (t_ref - t_0) <= t <= t_ref``, at least :data:`MIN_FIT_FRAMES` frames.
    The type, in this order:

    * ``whole-layer``: ``A > a_tol`` on at least :data:`WHOLE_LAYER` of the cells in the last
      frame;
    * ``none``: nothing active at the end of the judged frames, or decaying (the integral of
      A there below its value at their middle time);
    * ``uphill``: the upper edge ends more than ``margin`` uphill of the trigger centre and
      of its first position (``EdgeHistory.moves_uphill``, the 2D rule);
    * ``triangular`` otherwise: the upper edge stays or retreats downhill.

    Args:
        trace: the trace.
        a_tol: the active level (positive).
        margin: the uphill margin (default :func:`margin_for`, stated before the runs).

    Returns:
        The :class:`LineMeasures`.

    Raises:
        ValueError: a non-positive ``a_tol``.
    """
    if not a_tol > 0:
        raise ValueError(f"a_tol must be positive, got {a_tol}")
    m = margin_for(trace) if margin is None else float(margin)
    t, x, A, h, dx = trace.t, trace.x, trace.A, trace.h, trace.dx
    ed = np.array([edges(a, x, a_tol) for a in A])
    up, lo = ed[:, 0], ed[:, 1]
    n_act = np.count_nonzero(A > a_tol, axis=1)
    length = n_act * dx
    a_int = A.sum(axis=1) * dx
    out = np.flatnonzero(lo >= trace.x_out - OUTFLOW_MARGIN)  # NaN compares False
    n = max(int(out[0]), 2) if out.size else t.size
    t_outflow = float(t[out[0]]) if out.size else None
    k_ref = n - 1
    t_ref = float(t[k_ref])
    late = (t >= t[0] + LATE_FROM * (t_ref - t[0])) & (np.arange(t.size) < n)
    front = _speed(t[late], lo[late])
    off_inflow = up > trace.x_in + OUTFLOW_MARGIN
    upper_fit = _speed(t[late & off_inflow], up[late & off_inflow])

    # type
    whole = np.flatnonzero(n_act >= WHOLE_LAYER * x.size)
    t_whole = float(t[whole[0]]) if whole.size else None
    if n_act[-1] >= WHOLE_LAYER * x.size:
        kind, why = "whole-layer", (f"A > {a_tol:g} on {n_act[-1]} of {x.size} cells at "
                                    f"t = {t[-1]:g}")
    else:
        eh = EdgeHistory(t[:n], up[:n], lo[:n], upper_fit.speed, front.speed)
        kind, why = _kind(t[:n], n_act[:n], a_int[:n], eh, trace.x_trigger, m)

    # upper edge over the judged frames after the start
    u = up[1:n]
    if np.isfinite(u).any():
        j = int(np.nanargmin(u))
        u_min, exc_t = float(u[j]), float(t[1 + j])
        exc, travel = trace.x_trigger - u_min, float(up[0] - u_min)
    else:
        exc = exc_t = travel = math.nan
    fin = np.flatnonzero(np.isfinite(up[:n]))
    upper_end = float(up[fin[-1]]) if fin.size else math.nan

    # profile at t_ref
    a_ref, h_ref = A[k_ref], h[k_ref]
    rest = a_ref <= a_tol
    behind = rest & (x < lo[k_ref]) if np.isfinite(lo[k_ref]) else rest
    if behind.any():
        jm = int(np.argmin(np.where(behind, h_ref, np.inf)))
        h_min, h_min_x = float(h_ref[jm]), float(x[jm])
    else:
        h_min = h_min_x = math.nan
    first = int(np.argmax(~rest)) if (~rest).any() else 0
    h_wake = float(h_ref[first - 1]) if first > 0 else math.nan
    height, height_x = _peak(h_ref - trace.h0, x)
    height_max = max(_peak(hk - trace.h0, x)[0] for hk in h[:n])
    dh = h_ref - trace.h0
    return LineMeasures(
        kind=kind, reason=why, a_tol=a_tol, margin=m, x_trigger=trace.x_trigger, t=t,
        upper=up, lower=lo, active_length=length, a_integral=a_int, t_outflow=t_outflow,
        t_ref=t_ref, front=front, upper_fit=upper_fit, upper_excursion=exc,
        upper_excursion_t=exc_t, upper_travel=travel, upper_end=upper_end, t_whole=t_whole,
        h_min=h_min, h_min_x=h_min_x, h_wake=h_wake, front_height=height,
        front_height_x=height_x, front_height_max=height_max,
        mass_deficit=float(np.sum(np.maximum(-dh, 0.0)) * dx),
        mass_surplus=float(np.sum(np.maximum(dh, 0.0)) * dx), mass_net=float(np.sum(dh) * dx))


# --------------------------------------------------------------------------- threshold
@dataclass(frozen=True)
class Threshold:
    """The smallest trigger amplitude that nucleates, bracketed.

    The threshold lies in ``[lo, hi]`` if nucleation is monotone in a0.

    Attributes:
        a0: ``(lo + hi)/2``.
        error: ``(hi - lo)/2``.
        lo: an amplitude that does not nucleate.
        hi: one that does.
        tries: every ``(a0, kind)`` run, in order.
    """

    a0: float
    error: float
    lo: float
    hi: float
    tries: tuple[tuple[float, str], ...]

    @property
    def n_runs(self) -> int:
        """The number of runs of the bisection."""
        return len(self.tries)


NUCLEATED = ("triangular", "uphill", "whole-layer")


def nucleation_threshold(runner: Callable[[float], Trace1D], a0_lo: float, a0_hi: float,
                         tol: float, classify: Callable[[Trace1D], str] | None = None,
                         kinds: Collection[str] = NUCLEATED) -> Threshold:
    """Bisection on the trigger amplitude a0 for the smallest that nucleates.

    The threshold of a finite run: near it the avalanche grows or dies slowly, so it depends
    on the run's end time (state it with the number).

    Args:
        runner: ``runner(a0)`` returns the trace of either model (:func:`ah_runner` for the
            A-h model).
        a0_lo: the lower end of the bracket (must not nucleate).
        a0_hi: the upper end (must nucleate).
        tol: the bracket's width at the end.
        classify: another classifier returning a type (a measure with other options);
            default: the kind of :func:`measure`.
        kinds: the types that count as nucleated (default: all but ``none``;
            ``("uphill", "whole-layer")`` gives the threshold of uphill motion).

    Returns:
        The :class:`Threshold`.

    Raises:
        ValueError: a bad bracket (naming the types found at its ends), ``tol`` or
            ``kinds``.
    """
    kind_of = classify or (lambda tr: measure(tr).kind)
    bad = set(kinds) - set(KINDS)
    if bad or not kinds:
        raise ValueError(f"kinds must be some of {KINDS}, got {tuple(kinds)}")
    lo, hi = float(a0_lo), float(a0_hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise ValueError(f"the bracket needs 0 <= a0_lo < a0_hi, got [{a0_lo}, {a0_hi}]")
    if not (tol > 0 and math.isfinite(tol)):
        raise ValueError(f"tol must be finite and > 0, got {tol}")
    tries: list[tuple[float, str]] = []

    def kind(a0: float) -> str:
        k = kind_of(runner(a0))
        tries.append((a0, k))
        return k

    k_lo, k_hi = kind(lo), kind(hi)
    if k_lo in kinds or k_hi not in kinds:
        raise ValueError(f"[{lo}, {hi}] does not bracket the threshold of {tuple(kinds)}: "
                         f"a0 = {lo} gives {k_lo!r} (must not be one of them), a0 = {hi} gives "
                         f"{k_hi!r} (must be)")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if kind(mid) in kinds:
            hi = mid
        else:
            lo = mid
    return Threshold(0.5 * (lo + hi), 0.5 * (hi - lo), lo, hi, tuple(tries))
