"""The A-h model (Eqs. 12-13) against the depth-resolved model it reduces (numerics.depth: Eq.
4 in x-z with the flux of Eqs. 9-10 and h_t = -J_x), on the same problems, both in 1D downhill
(a layer uniform in y, a trigger localized in x), issue 13. Registers no claim; the claim
``ah-reduction`` (verification.claims.ah_reduction) judges what this measures.

Problems (parameters shared: the depth model takes the A-h model's AvalancheParams):
  * uniform layers (:func:`uniform_rows`): the flowing state of a layer of depth h at slope
    delta -- the depth model's is the stationary chute profile of Eq. (4) (Newton on the
    compact order-4 discretisation, numerics.rho.continuation, n = UNIFORM_N), the A-h model's
    Eq. (12)'s flowing branch A+ -- compared by the flux J/alpha (h^3 int w_J (1 - rho) against
    h^3 A+) and the profile (rho against 1 - A+ sin(pi sigma/2)), over the bistable band;
  * triggers (:func:`compare`): the default trigger (a0 = 1, width 5 at Lx/4) as a stripe on
    Lx = LX at points A and B and along a line in delta0 through each (LINES), both models to
    T_END, frames every EVERY; the depth model at (DX, NZ) and, for its resolution error, at
    (DX/2 in the full variant, 2 DX in the quick one; NZ) and (DX, 2 NZ) (points only; the
    lines use the points' relative errors); the A-h model at the same two spacings, for its own
    resolution error (every problem: its runs are cheap). The control problems (issue 20):
    points A and B with the slope coupling off (beta = CONTROL_BETA), where the A-h front
    converges (claim avalanche-resolution). All
    traces are measured (verification.studies.line1d.measure) over the same window: up to the
    first frame at which either front is within OUTFLOW_MARGIN of the outflow, or the depth
    run stopped (a shock of h it cannot follow: numerics.depth.simulator, stop_on_failure);
  * the smallest nucleating trigger (:func:`thresholds`): bisection in a0 (width 5) to
    NUCLEATION_TOL in both models at A and B;
  * the type boundary (:func:`boundary_line`): the type along h0 at point B's delta0, alpha;
  * long waves on the uniform layers (:func:`linear_rows`, issue 20): with delta = delta0 -
    beta h_x, h_t + J_x = 0 linearised about a flowing layer is h_t + c h_x = D h_xx, the
    kinematic wave speed c = dJ/dh and the slope diffusivity D = beta dJ/ddelta (J = alpha
    h^3 A+ in the A-h model, alpha h^3 m of the stationary profile in the depth model), both
    by central differences of the uniform states in h and delta (steps LINEAR_STEP of the
    distance to the band's edge, the error from the same difference at twice the step).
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
#: the comparison's spacing: at dx = 1 the depth model's pile at point B breaks down at t ~ 80
#: (a one-cell spike of h, the shock no longer followed; exploratory runs), at dx = 1/2 not
DX = 0.5
#: the nucleation thresholds' spacing (the A-h brackets are the same at dx = 1 and 1/2,
#: verification.studies.line1d; a nucleating pulse is decided long before a breakdown)
DX_THRESHOLD = 1.0
NZ = 16
#: the control problems' beta (issue 20): without the slope coupling the A-h front speed
#: converges under refinement, with the paper's beta = 0.25 it does not (avalanche-resolution)
CONTROL_BETA = 0.0
#: the controls' second spacing in both variants: dx/2, since at 2 dx = 1 the depth model's
#: beta = 0 pile breaks down at once (a one-cell spike, breakdown(), at t = 12 at A and t = 4
#: at B; measured 2026-12-24), leaving no window to compare
CONTROL_OTHER_DX = 0.5 * DX
#: the small-slope regime of the reduction (issue 20): |h_x| below this; a trigger problem
#: records when its surface first steepens beyond it (Row.slopes)
SMALL_SLOPE = 1.0
EVERY = 1.0
T_END = {"A": 200.0, "B": 100.0}
#: lines in delta0 through each point (its alpha, beta, h0), chosen before the runs; the
#: quick variant takes every other value
LINES = {"A": (1.15, 1.18, 1.2, 1.22, 1.25), "B": (1.05, 1.06, 1.07, 1.08, 1.09)}
#: the type along h0 at point B's alpha, beta, delta0 (quick: every other value)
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
#: the long-wave derivatives' step: this fraction of the layer's distance to the nearer edge of
#: the band (so that h +- 2 steps, and delta +- 2 steps through the slope of h_s(delta), stay
#: on the flowing branch of both models); the error from the difference at twice the step
LINEAR_STEP = 0.05
#: what a cached depth run depends on (the simulator and the flux kernels it takes from theory)
_SOURCES = ("numerics/depth/layer.py", "numerics/depth/kernels.py",
            "numerics/depth/simulator.py", "theory/layer_flux.py", "theory/flow.py")
_ROOT = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------------- parameters
def point_params(point: str, **kw) -> av.AvalancheParams:
    """Point A or B on the 1D domain (Lx = LX, spacing dx, default DX), inflow-outflow,
    default trigger; ``kw`` overrides the physics (delta0, h0, ...)."""
    dx = kw.pop("dx", DX)
    base = {**POINTS[point], **kw}
    nx = round(LX / dx)
    return av.AvalancheParams(**base, Lx=LX, nx=nx, ny=4, Ly=4 * LX / nx, check_band=False)


def other_dx(params: av.AvalancheParams) -> float:
    """The second spacing of a resolution error: dx/2 (full variant) or 2 dx (quick)."""
    return params.dx / 2 if scale.full() else 2 * params.dx


def lines() -> dict[str, tuple[float, ...]]:
    return LINES if scale.full() else {k: v[::2] for k, v in LINES.items()}


def boundary_h0() -> tuple[float, ...]:
    return BOUNDARY_H0 if scale.full() else BOUNDARY_H0[::2]


# ------------------------------------------------------------------------- depth runs
@lru_cache(maxsize=1)
def depth_version() -> str:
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
    """The depth-resolved model on the 1D problem of ``params``: projected A(x, t) and h(x, t)
    as a Trace1D (cached on disk by content: parameters, options, span, code). A run that
    stops (a shock it cannot follow) ends at its last frame; meta["stopped"] says when."""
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
    def runner(a0: float) -> L1.Trace1D:
        p = dataclasses.replace(params, trigger=dataclasses.replace(params.trigger, a0=a0))
        return depth_trace(p, None, t_end, every)

    return runner


# ------------------------------------------------------------------------- comparisons
def spike(h: np.ndarray) -> np.ndarray:
    """Per frame: the largest excess of a cell of h over the larger of its two neighbours,
    relative to it (0 for a profile without one-cell maxima)."""
    mid, nb = h[:, 1:-1], np.maximum(h[:, :-2], h[:, 2:])
    return np.maximum(0.0, (mid - nb) / nb).max(axis=1)


def breakdown(trace: L1.Trace1D) -> float | None:
    """The first frame time whose spike exceeds SPIKE_MAX (None: never)."""
    k = np.nonzero(spike(trace.h) > SPIKE_MAX)[0]
    return float(trace.t[k[0]]) if k.size else None


def valid_until(*traces: L1.Trace1D) -> float:
    """The common window: the last frame before any front comes within OUTFLOW_MARGIN of the
    outflow, before any trace breaks down (:func:`breakdown`), and no later than the end of
    the shortest (a stopped depth run) trace."""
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
    """The compared numbers of one measured trace."""
    return {"front_speed": m.front_speed, "trace_deficit": h0 - m.h_min,
            "front_height": m.front_height, "upper_speed": m.upper_speed}


@dataclass(frozen=True)
class Row:
    """One problem in both models: types, quantities, the depth values' resolution errors
    (``resolution``) and the A-h values' (``resolution_ah``), the common window and the depth
    run's stop."""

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
    #: per model ("ah", "depth"): the largest |h_x| over the window and the first frame time
    #: with |h_x| > SMALL_SLOPE (None: never)
    slopes: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def compare(params: av.AvalancheParams, t_end: float, label: str,
            resolution: dict | None = None, dx_other: float | None = None) -> Row:
    """Both models on ``params`` (1D); ``resolution``: the depth values' absolute errors, or
    None to measure them here: the larger change of each value under nz -> 2 nz and dx ->
    :func:`other_dx` (dx/2 in the full variant; 2 dx in the quick one: the coarser run's
    change overstates the error of a converging scheme). The A-h values' error is always
    measured: their change under dx -> other_dx (or ``dx_other``). The window is common to
    every run."""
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
    """The largest |h_x| (one-sided differences) over the frames of ``trace`` and the first
    frame time at which it exceeds SMALL_SLOPE (None: never)."""
    s = (np.abs(np.diff(trace.h, axis=1)) / trace.dx).max(axis=1)
    k = np.nonzero(s > SMALL_SLOPE)[0]
    return {"max": float(s.max()), "t_steep": float(trace.t[k[0]]) if k.size else None}


def point_like(params: av.AvalancheParams, dx: float) -> av.AvalancheParams:
    nx = round(params.Lx / dx)
    return dataclasses.replace(params, nx=nx, Ly=4 * params.Lx / nx)


def relative_errors(row: Row) -> dict[str, float]:
    """Resolution error over |value| per quantity (to carry from a point to its line)."""
    return {k: row.resolution[k] / abs(v) if v else math.inf for k, v in row.depth.items()}


def point_rows() -> dict[str, Row]:
    return {pt: compare(point_params(pt), T_END[pt], pt) for pt in ("A", "B")}


def control_label(point: str) -> str:
    return f"{point} beta={CONTROL_BETA:g}"


def control_rows() -> dict[str, Row]:
    """Points A and B with beta = CONTROL_BETA, each with both models' resolution errors."""
    return {control_label(pt): compare(point_params(pt, beta=CONTROL_BETA), T_END[pt],
                                       control_label(pt), dx_other=CONTROL_OTHER_DX)
            for pt in ("A", "B")}


def line_rows(points: dict[str, Row]) -> list[Row]:
    """The lines in delta0 (:func:`lines`) at DX, the resolution error of each quantity taken
    relative from its point's row."""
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
    point: str
    ah: L1.Threshold
    depth: L1.Threshold


def threshold(point: str, model: str) -> L1.Threshold:
    """The smallest nucleating a0 (width 5) of ``model`` ("ah" or "depth") at DX_THRESHOLD."""
    p = point_params(point, dx=DX_THRESHOLD)
    t = T_END[point]
    runner = L1.ah_runner(p, t, EVERY) if model == "ah" else depth_runner(p, t)
    return L1.nucleation_threshold(runner, 0.0, 1.0, NUCLEATION_TOL)


def thresholds(point: str) -> Thresholds:
    """The smallest nucleating a0 (width 5) in both models at DX_THRESHOLD."""
    return Thresholds(point, threshold(point, "ah"), threshold(point, "depth"))


def boundary_line() -> list[dict]:
    """The type in both models along h0 (point B's alpha, beta, delta0)."""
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
    """The study's independent runs and bisections as calls (each caches what it computes):
    for :func:`verification.studies.pool.prefetch`, so that :func:`study` then reads them."""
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
    """Every comparison (:func:`study`), with the variant and the wall time."""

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
    """The depth where Eq. (12)'s flowing branch begins (its saddle-node h_sn,
    theory.amplitude.amplitude_fold): the A-h model's h_s, against Eq. (8)'s h_s of the depth
    model."""
    from theory.amplitude import amplitude_fold

    return float(amplitude_fold(delta).h)


def flowing_amplitude(delta: float, h: float) -> float:
    """A+ of Eq. (12) for a uniform layer, nan where the flowing branch does not exist."""
    c = eq12_coefficients()
    lam = float(c.lambda_(h, delta))
    b, cubic = float(c.quadratic(delta)), c.cubic
    disc = b * b + 4 * cubic * lam
    return (b + math.sqrt(disc)) / (2 * cubic) if disc >= 0 else math.nan


def uniform_rows() -> list[dict]:
    """Per delta of UNIFORM_DELTAS, UNIFORM_POINTS depths across the band (h_s, h_c): J/alpha
    and the profile of the depth model's flowing layer against alpha h^3 A+ of Eq. (12)."""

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
    """rho on the sigma nodes of the depth model's stationary flowing layer (Newton on the
    compact order-4 discretisation with n intervals)."""
    from numerics.rho.continuation import solve_flowing_layer
    from numerics.rho.stencils import compact_laplacian

    return _on_sigma(solve_flowing_layer(delta, h, n, compact_laplacian), n)


def layer_flux(model: str, delta: float, h: float, n: int = UNIFORM_N) -> float:
    """J/alpha of a uniform flowing layer: h^3 A+ of Eq. (12) ("ah"), h^3 m of the depth
    model's stationary profile on n intervals ("depth")."""
    if model == "ah":
        return h**3 * flowing_amplitude(delta, h)
    return h**3 * float(flux_moment(depth_layer(delta, h, n)[None, :], n)[0])


def _hs_slope(delta: float, eps: float = 1e-3) -> float:
    """dh_s/ddelta of the band (theory, by a central difference)."""
    return (av.bistable_band(delta + eps)[0] - av.bistable_band(delta - eps)[0]) / (2 * eps)


def linear_rows(layers: list[dict], beta: float) -> list[dict]:
    """Per uniform layer (delta, h): the long-wave speed c = dJ/dh and the slope diffusivity
    D = beta dJ/ddelta of both models, in units of alpha, with the derivatives' errors (the
    difference's, and for the depth model also its change on 2 UNIFORM_N intervals)."""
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
           "flowing_amplitude", "layer_flux", "line_rows", "linear_rows", "lines", "other_dx",
           "point_params", "point_rows", "quantities", "relative_errors", "spike", "study",
           "surface_slopes", "thresholds", "uniform_rows", "valid_until"]
