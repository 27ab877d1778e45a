"""The A-h model (Eqs. 12-13) against the depth-resolved model it reduces, on the same problems.

The depth-resolved model (:mod:`numerics.depth`) is Eq. 4 in x-z with the flux of Eqs. 9-10
and ``h_t = -J_x``; both models run in 1D downhill (a layer uniform in y, a trigger localized
in x) with the same :class:`numerics.avalanche.AvalancheParams`. The problems:

* uniform layers (:func:`uniform_rows`): the flux and profile of a flowing layer, the depth
  model's stationary chute profile against Eq. 12's flowing branch ``A+``;
* triggers (:func:`compare`, :func:`point_rows`, :func:`control_rows`, :func:`line_rows`):
  points A and B, the controls without slope coupling, lines in delta0 through A and B, each
  with both models' resolution errors, measured over a common window (:func:`valid_until`);
* the smallest nucleating trigger (:func:`thresholds`);
* the type boundary along h0 at point B (:func:`boundary_line`);
* long waves on the uniform layers (:func:`linear_rows`): kinematic speed and slope
  diffusivity of both models.

Classes: :class:`Row` (one trigger problem in both models), :class:`Thresholds` (the
nucleation brackets of a point), :class:`ReductionStudy` (everything, from :func:`study`).
The set-up and the reasons for its choices are on the docs page of this study. Registers no
claim: ``ah-reduction`` (:mod:`verification.claims.ah_reduction`) judges what this measures.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche.params import POINTS, eq12_coefficients
from numerics.depth.layer import DepthOptions, flux_moment, layer_weights
from numerics.depth.simulator import DepthSimulator, initial_state
from numerics.support import central_difference, source_digest

from . import line1d as L1
from . import runs as R
from . import scale

LX = 400.0
#: the comparison's spacing -- at dx = 1 the depth model's pile at point B breaks down at t ~ 80
#: (a one-cell spike of h, the shock no longer followed; exploratory runs), at dx = 1/2 not
DX = 0.5
#: the nucleation thresholds' spacing (the A-h brackets are the same at dx = 1 and 1/2,
#: verification.studies.line1d; a nucleating pulse is decided long before a breakdown)
DX_THRESHOLD = 1.0
NZ = 16
#: the control problems' beta -- without the slope coupling the A-h front speed
#: converges under refinement, with the paper's beta = 0.25 it does not (avalanche-resolution)
CONTROL_BETA = 0.0
#: the controls' second spacing in both variants -- dx/2, since at 2 dx = 1 the depth model's
#: beta = 0 pile breaks down at once (a one-cell spike, breakdown(), at t = 12 at A and t = 4
#: at B), leaving no window to compare
CONTROL_OTHER_DX = 0.5 * DX
#: the small-slope regime of the reduction -- ``|h_x|`` below this; a trigger problem
#: records when its surface first steepens beyond it (Row.slopes)
SMALL_SLOPE = 1.0
EVERY = 1.0
T_END = {"A": 200.0, "B": 100.0}
#: lines in delta0 through each point (its alpha, beta, h0), chosen before the runs; the
#: quick variant takes every other value
LINES = {"A": (1.15, 1.18, 1.2, 1.22, 1.25), "B": (1.05, 1.06, 1.07, 1.08, 1.09)}
#: the type along h0 at point B's alpha, beta, delta0 (quick -- every other value)
BOUNDARY_H0 = tuple(round(4.0 + 0.25 * k, 2) for k in range(11))  # 4.0 .. 6.5
#: a depth frame has broken down where one cell of h stands above both neighbours by more
#: than this fraction: the pile's shock is then a grid-scale spike, not a profile (the
#: shocks of both models overshoot by <= 25 % in the runs at A and B; the breakdown at dx = 1
#: reaches 300 %)
SPIKE_MAX = 0.5
NUCLEATION_TOL = 0.01
UNIFORM_DELTAS = (1.07, 1.2, 1.5, 1.8)
UNIFORM_POINTS = 6  # depths per delta, evenly across the band
UNIFORM_N = 200
#: the long-wave derivatives' step -- this fraction of the layer's distance to the nearer edge of
#: the band (so that h +- 2 steps, and delta +- 2 steps through the slope of h_s(delta), stay
#: on the flowing branch of both models); the error from the difference at twice the step
LINEAR_STEP = 0.05
#: what a cached depth run depends on (the simulator and the flux kernels it takes from theory)
_SOURCES = ("numerics/depth/layer.py", "numerics/depth/kernels.py",
            "numerics/depth/simulator.py", "theory/layer_flux.py", "theory/flow.py")
_ROOT = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------------- parameters
def point_params(point: str, **kw) -> av.AvalancheParams:
    """Point A or B on the 1D domain (``Lx = LX``), inflow-outflow, default trigger.

    Args:
        point: ``"A"`` or ``"B"`` (:data:`numerics.avalanche.params.POINTS`).
        **kw: overrides of the physics (``delta0``, ``h0``, ``beta``, ...), and ``dx``, the
            spacing (default :data:`DX`).

    Returns:
        The :class:`numerics.avalanche.AvalancheParams` (four cells across, band check off).
    """
    dx = kw.pop("dx", DX)
    base = {**POINTS[point], **kw}
    nx = round(LX / dx)
    return av.AvalancheParams(**base, Lx=LX, nx=nx, ny=4, Ly=4 * LX / nx, check_band=False)


def other_dx(params: av.AvalancheParams) -> float:
    """The second spacing of a resolution error: dx/2 (full variant) or 2 dx (quick).

    Args:
        params: the problem, at its first spacing.

    Returns:
        The second spacing.
    """
    return params.dx / 2 if scale.full() else 2 * params.dx


def lines() -> dict[str, tuple[float, ...]]:
    """The values of delta0 along the line through each point (quick: every other one).

    Returns:
        ``{"A": (...), "B": (...)}``, from :data:`LINES`.
    """
    return LINES if scale.full() else {k: v[::2] for k, v in LINES.items()}


def boundary_h0() -> tuple[float, ...]:
    """The depths h0 of the type boundary line (quick: every other one).

    Returns:
        The values of :data:`BOUNDARY_H0` this variant runs.
    """
    return BOUNDARY_H0 if scale.full() else BOUNDARY_H0[::2]


# ------------------------------------------------------------------------- depth runs
@lru_cache(maxsize=1)
def depth_version() -> str:
    """The digest of the depth model's sources: part of a cached depth run's key.

    Returns:
        A hex digest of the simulator and the flux kernels it takes from theory.
    """
    return source_digest(_ROOT, _SOURCES)


def _depth_path(params: av.AvalancheParams, options: DepthOptions, t_end: float,
                every: float) -> Path:
    blob = json.dumps({"params": params.as_dict(), "options": options.as_dict(),
                       "t_end": t_end, "every": every, "code": depth_version()},
                      sort_keys=True)
    key = hashlib.sha256(blob.encode()).hexdigest()[:16]
    return R.cache_dir() / "depth" / f"depth1d-{key}.npz"


def depth_trace(params: av.AvalancheParams, options: DepthOptions | None = None,
                t_end: float = 200.0, every: float = EVERY) -> L1.Trace1D:
    """The depth-resolved model on the 1D problem of ``params``, cached on disk by content.

    The key is the parameters, options, span and code. A run that stops (a shock it cannot
    follow) ends at its last frame; ``meta["stopped"]`` says when.

    Args:
        params: the problem.
        options: the depth model's options (default: ``nz =`` :data:`NZ`).
        t_end: the run's end time.
        every: the time between frames.

    Returns:
        The projected ``A(x, t)`` and ``h(x, t)`` as a
        :class:`verification.studies.line1d.Trace1D`.
    """
    options = options or DepthOptions(nz=NZ)
    path = _depth_path(params, options, float(t_end), float(every))
    if path.exists():
        return L1.Trace1D.load(path)
    sim = DepthSimulator(params, options)
    with L1.one_numba_thread():
        run = sim.run(initial_state(params, options), float(t_end), float(every),
                      stop_on_failure=True)
    tr = params.trigger
    meta = {"model": "depth", "params": params.as_dict(), "options": options.as_dict(),
            "t_end": float(t_end), "every": float(every), "stopped": run.stats["stopped"],
            "steps": run.stats["steps"], "wall_s": run.stats["wall_s"],
            "mass_change": float(run.mass[-1] - run.mass[0]), "code": depth_version()}
    trace = L1.Trace1D(run.t, run.x, run.A, run.h, params.h0, params.dx, tr.x0_frac * params.Lx,
                       tr.width, meta)
    path.parent.mkdir(parents=True, exist_ok=True)
    trace.save(path)
    return trace


def depth_runner(params: av.AvalancheParams, t_end: float, every: float = EVERY):
    """The depth model on ``params`` as a function of the trigger amplitude (for a bisection).

    Args:
        params: the problem; its trigger's ``a0`` is replaced.
        t_end: the run's end time.
        every: the time between frames.

    Returns:
        ``runner(a0)``, the cached :func:`depth_trace` of the problem with trigger ``a0``.
    """
    def runner(a0: float) -> L1.Trace1D:
        p = dataclasses.replace(params, trigger=dataclasses.replace(params.trigger, a0=a0))
        return depth_trace(p, None, t_end, every)

    return runner


# ------------------------------------------------------------------------- comparisons
def spike(h: np.ndarray) -> np.ndarray:
    """Per frame: the largest relative excess of a cell of h over the larger of its neighbours.

    Args:
        h: the depth, one frame per row.

    Returns:
        Per frame, the excess relative to that neighbour (0 for a profile without one-cell
        maxima).
    """
    mid, nb = h[:, 1:-1], np.maximum(h[:, :-2], h[:, 2:])
    return np.maximum(0.0, (mid - nb) / nb).max(axis=1)


def breakdown(trace: L1.Trace1D) -> float | None:
    """The first frame time whose :func:`spike` exceeds :data:`SPIKE_MAX`.

    Args:
        trace: the run.

    Returns:
        That time, or None where no frame breaks down.
    """
    k = np.nonzero(spike(trace.h) > SPIKE_MAX)[0]
    return float(trace.t[k[0]]) if k.size else None


def valid_until(*traces: L1.Trace1D) -> float:
    """The common window of several runs of one problem.

    It ends at the last frame before any front comes within the outflow margin, before any
    trace breaks down (:func:`breakdown`), and no later than the end of the shortest trace
    (a stopped depth run).

    Args:
        *traces: the runs.

    Returns:
        The window's end time.
    """
    t = min(float(tr.t[-1]) for tr in traces)
    for tr in traces:
        tb = breakdown(tr)
        if tb is not None:
            t = min(t, float(tr.t[tr.t < tb][-1]))
    for tr in traces:
        m = L1.measure(tr.until(t))
        if m.t_outflow is not None:
            t = min(t, float(m.t_ref))
    return t


def quantities(m: L1.LineMeasures, h0: float) -> dict[str, float]:
    """The compared numbers of one measured trace.

    Args:
        m: the trace's measures.
        h0: the layer's depth.

    Returns:
        ``front_speed``, ``trace_deficit`` (``h0 - h_min``), ``front_height`` and
        ``upper_speed``.
    """
    return {"front_speed": m.front_speed, "trace_deficit": h0 - m.h_min,
            "front_height": m.front_height, "upper_speed": m.upper_speed}


@dataclass(frozen=True)
class Row:
    """One trigger problem in both models.

    Attributes:
        label: the problem's name (``"A"``, ``"B-line"``, ...).
        delta0: the slope parameter.
        h0: the layer's depth.
        alpha: the flux coefficient of Eq. 13.
        t_window: the end of the common window (:func:`valid_until`).
        kind_ah: the A-h run's type.
        kind_depth: the depth run's type.
        ah: the A-h run's :func:`quantities`.
        depth: the depth run's :func:`quantities`.
        resolution: the depth values' absolute resolution errors.
        stopped: when the depth run stopped (None: it did not).
        resolution_ah: the A-h values' resolution errors.
        slopes: per model (``"ah"``, ``"depth"``): :func:`surface_slopes` over the window.
    """

    label: str
    delta0: float
    h0: float
    alpha: float
    t_window: float
    kind_ah: str
    kind_depth: str
    ah: dict
    depth: dict
    resolution: dict
    stopped: dict | None
    resolution_ah: dict = field(default_factory=dict)
    #: per model ("ah", "depth") -- the largest ``|h_x|`` over the window and the first frame time
    #: with ``|h_x|`` > SMALL_SLOPE (None: never)
    slopes: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The row as a plain dict.

        Returns:
            ``dataclasses.asdict`` of the row.
        """
        return dataclasses.asdict(self)


def compare(params: av.AvalancheParams, t_end: float, label: str,
            resolution: dict | None = None, dx_other: float | None = None) -> Row:
    """Both models on the 1D problem ``params``, over a window common to every run.

    Args:
        params: the problem.
        t_end: the runs' end time.
        label: the row's label.
        resolution: the depth values' absolute errors, or None to measure them here: the
            larger change of each value under ``nz -> 2 nz`` and ``dx ->``
            :func:`other_dx`.
        dx_other: the A-h values' second spacing (default :func:`other_dx`); their error is
            always measured, as their change under this refinement.

    Returns:
        The :class:`Row`.
    """
    other = point_like(params, dx=dx_other or other_dx(params))
    ah, ah_other = L1.ah_trace(params, t_end, EVERY), L1.ah_trace(other, t_end, EVERY)
    dp = depth_trace(params, DepthOptions(nz=NZ), t_end)
    extra = []
    if resolution is None:
        extra = [depth_trace(other, DepthOptions(nz=NZ), t_end),
                 depth_trace(params, DepthOptions(nz=2 * NZ), t_end)]
    t = valid_until(ah, ah_other, dp, *extra)
    mah, mdp = L1.measure(ah.until(t)), L1.measure(dp.until(t))
    qa, qd = quantities(mah, params.h0), quantities(mdp, params.h0)
    if resolution is None:
        qs = [quantities(L1.measure(tr.until(t)), params.h0) for tr in extra]
        resolution = {k: max(abs(q[k] - qd[k]) for q in qs) for k in qd}
    qo = quantities(L1.measure(ah_other.until(t)), params.h0)
    return Row(label, params.delta0, params.h0, params.alpha, t, mah.kind, mdp.kind, qa, qd,
               resolution, dp.meta.get("stopped"), {k: abs(qo[k] - qa[k]) for k in qa},
               {"ah": surface_slopes(ah.until(t)), "depth": surface_slopes(dp.until(t))})


def surface_slopes(trace: L1.Trace1D) -> dict:
    """The steepest surface slope of a run, and when it first leaves the small-slope regime.

    Args:
        trace: the run.

    Returns:
        ``max``: the largest ``|h_x|`` (one-sided differences) over its frames;
        ``t_steep``: the first frame time where it exceeds :data:`SMALL_SLOPE` (None: never).
    """
    s = (np.abs(np.diff(trace.h, axis=1)) / trace.dx).max(axis=1)
    k = np.nonzero(s > SMALL_SLOPE)[0]
    return {"max": float(s.max()), "t_steep": float(trace.t[k[0]]) if k.size else None}


def point_like(params: av.AvalancheParams, dx: float) -> av.AvalancheParams:
    """The same problem at another spacing.

    Args:
        params: the problem.
        dx: the new spacing.

    Returns:
        ``params`` with ``nx = Lx/dx`` (four cells across).
    """
    nx = round(params.Lx / dx)
    return dataclasses.replace(params, nx=nx, Ly=4 * params.Lx / nx)


def relative_errors(row: Row) -> dict[str, float]:
    """The depth values' relative resolution errors (to carry from a point to its line).

    Args:
        row: the point's row.

    Returns:
        Per quantity, resolution error over ``|value|`` (inf for a zero value).
    """
    return {k: row.resolution[k] / abs(v) if v else math.inf for k, v in row.depth.items()}


def point_rows() -> dict[str, Row]:
    """Points A and B in both models, with their resolution errors.

    Returns:
        ``{"A": Row, "B": Row}``.
    """
    return {pt: compare(point_params(pt), T_END[pt], pt) for pt in ("A", "B")}


def control_label(point: str) -> str:
    """The label of a point's control problem.

    Args:
        point: ``"A"`` or ``"B"``.

    Returns:
        The label, e.g. ``"A beta=0"``.
    """
    return f"{point} beta={CONTROL_BETA:g}"


def control_rows() -> dict[str, Row]:
    """Points A and B with ``beta =`` :data:`CONTROL_BETA`, with both models' resolution errors.

    Returns:
        The rows by :func:`control_label`.
    """
    return {control_label(pt): compare(point_params(pt, beta=CONTROL_BETA), T_END[pt],
                                       control_label(pt), dx_other=CONTROL_OTHER_DX)
            for pt in ("A", "B")}


def line_rows(points: dict[str, Row]) -> list[Row]:
    """The lines in delta0 (:func:`lines`) at :data:`DX`.

    Args:
        points: the points' rows (:func:`point_rows`): the resolution error of each quantity
            is carried over from its point as a relative error.

    Returns:
        The rows, the points' own delta0 left out.
    """
    rows = []
    for pt, deltas in lines().items():
        rel = relative_errors(points[pt])
        for d in deltas:
            if d == POINTS[pt]["delta0"]:  # the point's own row: compared once, in points
                continue
            p = point_params(pt, delta0=d)
            r = compare(p, T_END[pt], f"{pt}-line", resolution={})
            res = {k: rel[k] * abs(v) for k, v in r.depth.items()}
            rows.append(dataclasses.replace(r, resolution=res))
    return rows


@dataclass(frozen=True)
class Thresholds:
    """The nucleation brackets of a point in both models.

    Attributes:
        point: ``"A"`` or ``"B"``.
        ah: the A-h model's bracket.
        depth: the depth model's bracket.
    """

    point: str
    ah: L1.Threshold
    depth: L1.Threshold


def threshold(point: str, model: str) -> L1.Threshold:
    """The smallest nucleating a0 (width 5) of one model at :data:`DX_THRESHOLD`.

    Args:
        point: ``"A"`` or ``"B"``.
        model: ``"ah"`` or ``"depth"``.

    Returns:
        The bisection's :class:`verification.studies.line1d.Threshold`.
    """
    p = point_params(point, dx=DX_THRESHOLD)
    t = T_END[point]
    runner = L1.ah_runner(p, t, EVERY) if model == "ah" else depth_runner(p, t)
    return L1.nucleation_threshold(runner, 0.0, 1.0, NUCLEATION_TOL)


def thresholds(point: str) -> Thresholds:
    """The smallest nucleating a0 (width 5) in both models at :data:`DX_THRESHOLD`.

    Args:
        point: ``"A"`` or ``"B"``.

    Returns:
        The :class:`Thresholds`.
    """
    return Thresholds(point, threshold(point, "ah"), threshold(point, "depth"))


def boundary_line() -> list[dict]:
    """The type in both models along h0 (point B's alpha, beta, delta0).

    Returns:
        Per h0 of :func:`boundary_h0`: ``h0``, the window, both types and the depth run's
        stop.
    """
    out = []
    for h0 in boundary_h0():
        p = point_params("B", h0=h0)
        ah, dp = L1.ah_trace(p, T_END["B"], EVERY), depth_trace(p, None, T_END["B"])
        t = valid_until(ah, dp)
        out.append({"h0": h0, "t_window": t, "ah": L1.measure(ah.until(t)).kind,
                    "depth": L1.measure(dp.until(t)).kind,
                    "stopped": dp.meta.get("stopped")})
    return out


def prefetch_items() -> list:
    """The study's independent runs and bisections as calls, each caching what it computes.

    For :func:`verification.studies.pool.prefetch`, so that :func:`study` then reads them.

    Returns:
        The calls, functions of no argument.
    """
    items = []
    for pt in ("A", "B"):
        t = T_END[pt]
        for p, dxo in ((point_params(pt), other_dx(point_params(pt))),
                       (point_params(pt, beta=CONTROL_BETA), CONTROL_OTHER_DX)):
            other = point_like(p, dx=dxo)
            items += [partial(L1.ah_trace, p, t, EVERY), partial(L1.ah_trace, other, t, EVERY),
                      partial(depth_trace, p, None, t), partial(depth_trace, other, None, t),
                      partial(depth_trace, p, DepthOptions(nz=2 * NZ), t)]
        items += [partial(threshold, pt, m) for m in ("ah", "depth")]
        for d in lines()[pt]:
            if d != POINTS[pt]["delta0"]:
                q = point_params(pt, delta0=d)
                items += [partial(L1.ah_trace, q, t, EVERY),
                          partial(L1.ah_trace, point_like(q, dx=other_dx(q)), t, EVERY),
                          partial(depth_trace, q, None, t)]
    for h0 in boundary_h0():
        q = point_params("B", h0=h0)
        items += [partial(L1.ah_trace, q, T_END["B"], EVERY),
                  partial(depth_trace, q, None, T_END["B"])]
    return items


# ------------------------------------------------------------------------- everything
@dataclass(frozen=True)
class ReductionStudy:
    """Every comparison of the study (:func:`study`).

    Attributes:
        points: :func:`point_rows`.
        controls: :func:`control_rows`.
        lines: :func:`line_rows`.
        thresholds: :func:`thresholds` of A and B.
        boundary: :func:`boundary_line`.
        uniform: :func:`uniform_rows`.
        folds: per delta of :data:`UNIFORM_DELTAS`, :func:`amplitude_fold_depth`.
        variant: the scale variant (quick or full).
        wall_s: the wall time of the study in seconds.
        linear: :func:`linear_rows` at point A's beta.
    """

    points: dict
    controls: dict
    lines: list
    thresholds: list
    boundary: list
    uniform: list
    folds: dict
    variant: str
    wall_s: float
    linear: list = field(default_factory=list)


def study() -> ReductionStudy:
    """Run (or read from the cache) every comparison.

    Returns:
        The :class:`ReductionStudy`.
    """
    import time

    t0 = time.perf_counter()
    pts = point_rows()
    uni = uniform_rows()
    lin = linear_rows(uni, POINTS["A"]["beta"])
    return ReductionStudy(pts, control_rows(), line_rows(pts),
                          [thresholds(p) for p in ("A", "B")],
                          boundary_line(), uni,
                          {d: amplitude_fold_depth(d) for d in UNIFORM_DELTAS},
                          scale.variant(), time.perf_counter() - t0, lin)


# ------------------------------------------------------------------------- uniform layers
def amplitude_fold_depth(delta: float) -> float:
    """The depth where Eq. 12's flowing branch begins: the A-h model's ``h_s``.

    It is the saddle-node ``h_sn`` of :func:`theory.amplitude.amplitude_fold`, to set against
    Eq. 8's ``h_s`` of the depth model.

    Args:
        delta: the slope parameter.

    Returns:
        ``h_sn``.
    """
    from theory.amplitude import amplitude_fold

    return float(amplitude_fold(delta).h)


def flowing_amplitude(delta: float, h: float) -> float:
    """``A+`` of Eq. 12 for a uniform layer.

    Args:
        delta: the slope parameter.
        h: the layer's depth.

    Returns:
        The flowing branch's amplitude, nan where it does not exist.
    """
    c = eq12_coefficients()
    lam = float(c.lambda_(h, delta))
    b, cubic = float(c.quadratic(delta)), c.cubic
    disc = b * b + 4 * cubic * lam
    return (b + math.sqrt(disc)) / (2 * cubic) if disc >= 0 else math.nan


def uniform_rows() -> list[dict]:
    """Uniform flowing layers in both models: flux and profile.

    Per delta of :data:`UNIFORM_DELTAS`, :data:`UNIFORM_POINTS` depths across the band
    ``(h_s, h_c)``: ``J/alpha`` and the profile of the depth model's flowing layer against
    ``h^3 A+`` and ``1 - A+ sin(pi sigma/2)`` of Eq. 12.

    Returns:
        One dict per layer: ``delta``, ``h``, the band, ``J_depth``, ``J_ah``, ``A_proj``,
        ``A_plus``, ``profile_error``, ``J_depth_error`` (the change on twice the nodes).
    """

    rows = []
    w = layer_weights(UNIFORM_N)  # the simulator's weights on the same n (Simpson)
    for delta in UNIFORM_DELTAS:
        h_s, h_c = av.bistable_band(delta)
        hi = h_c if math.isfinite(h_c) else 2 * h_s
        for k in range(UNIFORM_POINTS):
            h = h_s + (hi - h_s) * (k + 0.5) / UNIFORM_POINTS
            rho = depth_layer(delta, h)
            m = float(flux_moment(rho[None, :], UNIFORM_N)[0])
            a_proj = float((1.0 - rho) @ w.amp)
            a_plus = flowing_amplitude(delta, h)
            prof = (float(np.max(np.abs(rho - (1 - a_plus * np.sin(0.5 * np.pi * w.sigma)))))
                    if math.isfinite(a_plus) else math.nan)
            rows.append({"delta": delta, "h": h, "h_s": h_s, "h_c": h_c,
                         "J_depth": h**3 * m, "J_ah": h**3 * a_plus if math.isfinite(a_plus)
                         else math.nan, "A_proj": a_proj, "A_plus": a_plus,
                         "profile_error": prof,
                         # the discretisation's share: the same layer on 2 UNIFORM_N
                         "J_depth_error": abs(layer_flux("depth", delta, h, 2 * UNIFORM_N)
                                              - h**3 * m)})
    return rows


def depth_layer(delta: float, h: float, n: int = UNIFORM_N) -> np.ndarray:
    """rho on the sigma nodes of the depth model's stationary flowing layer.

    Newton on the compact order-4 discretisation with ``n`` intervals.

    Args:
        delta: the slope parameter.
        h: the layer's depth.
        n: the intervals across the layer.

    Returns:
        rho on the ``n + 1`` nodes, bed to surface.
    """
    from numerics.rho.continuation import solve_flowing_layer
    from numerics.rho.stencils import compact_laplacian

    return _on_sigma(solve_flowing_layer(delta, h, n, compact_laplacian), n)


def layer_flux(model: str, delta: float, h: float, n: int = UNIFORM_N) -> float:
    """``J/alpha`` of a uniform flowing layer in one model.

    Args:
        model: ``"ah"``: ``h^3 A+`` of Eq. 12; ``"depth"``: ``h^3 m`` of the depth model's
            stationary profile.
        delta: the slope parameter.
        h: the layer's depth.
        n: the depth profile's intervals.

    Returns:
        The flux over alpha.
    """
    if model == "ah":
        return h**3 * flowing_amplitude(delta, h)
    return h**3 * float(flux_moment(depth_layer(delta, h, n)[None, :], n)[0])


def _hs_slope(delta: float, eps: float = 1e-3) -> float:
    """dh_s/ddelta of the band (theory, by a central difference)."""
    return (av.bistable_band(delta + eps)[0] - av.bistable_band(delta - eps)[0]) / (2 * eps)


def linear_rows(layers: list[dict], beta: float) -> list[dict]:
    """Long waves on the uniform layers: speed ``c = dJ/dh``, diffusivity ``D = beta dJ/ddelta``.

    Both models, in units of alpha, by central differences, with the derivatives' errors
    (the difference's, and for the depth model also its change on twice the intervals).

    Args:
        layers: the uniform layers (:func:`uniform_rows`).
        beta: the slope coupling.

    Returns:
        One dict per layer: ``delta``, ``h``, the steps, ``c_ah``, ``c_depth``, ``D_ah``,
        ``D_depth`` and their ``_error`` entries.
    """
    rows = []
    for u in layers:
        d, h = u["delta"], u["h"]
        gap = min(h - u["h_s"], u["h_c"] - h)
        step_h = LINEAR_STEP * gap
        # h_s moves by at most step_h over a delta step (and the step is at most step_h)
        step_d = step_h / max(abs(_hs_slope(d)), 1.0)
        row = {"delta": d, "h": h, "step_h": step_h, "step_delta": step_d}
        for model in ("ah", "depth"):
            c, ec = central_difference(partial(layer_flux, model, d), h, step_h)
            j, ej = central_difference(partial(layer_flux, model, h=h), d, step_d)
            if model == "depth":  # the discretisation's share: the same on 2 UNIFORM_N
                c2, _ = central_difference(partial(layer_flux, model, d, n=2 * UNIFORM_N),
                                           h, step_h)
                j2, _ = central_difference(partial(layer_flux, model, h=h, n=2 * UNIFORM_N),
                                           d, step_d)
                ec, ej = ec + abs(c2 - c), ej + abs(j2 - j)
            row |= {f"c_{model}": c, f"c_{model}_error": ec, f"D_{model}": beta * j,
                    f"D_{model}_error": abs(beta) * ej}
        rows.append(row)
    return rows


def _on_sigma(state, n: int = UNIFORM_N) -> np.ndarray:
    """The stationary profile on the sigma nodes j/n: its nodes zeta = z/h run from the bed
    (-1) to the surface (0) on the same n + 1 uniform points, so sigma = zeta + 1."""
    zeta = np.asarray(state.zeta, dtype=float)
    if zeta.size != n + 1 or not np.allclose(zeta + 1, np.linspace(0, 1, zeta.size)):
        raise ValueError("the stationary profile is not on the uniform sigma nodes")
    return np.asarray(state.rho, dtype=float)


__all__ = ["BOUNDARY_H0", "CONTROL_BETA", "CONTROL_OTHER_DX", "DX", "EVERY", "LINEAR_STEP", "LINES",
           "LX", "NZ", "ReductionStudy", "Row", "SMALL_SLOPE", "SPIKE_MAX", "T_END", "Thresholds",
           "UNIFORM_DELTAS", "amplitude_fold_depth", "boundary_h0", "boundary_line", "breakdown",
           "compare", "control_label", "depth_layer", "control_rows", "depth_runner", "depth_trace",
           "depth_version", "flowing_amplitude", "layer_flux", "line_rows", "linear_rows", "lines",
           "other_dx", "point_like", "point_params", "point_rows", "prefetch_items", "quantities",
           "relative_errors", "spike", "study", "surface_slopes", "threshold", "thresholds",
           "uniform_rows", "valid_until"]
