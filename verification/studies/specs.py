"""The A-h avalanche experiments (Eqs. 12-13) the avalanche claims judge and the figures draw.

The run specs (the paper's runs of points A and B, the boundary checks, the sweeps), the
spreading references below h_s that set the uphill margin (:func:`spreading`, a
:class:`Spreading`), the per-run measurements (:func:`measure`, :func:`kind_of`,
:func:`psi_at_travel`) and the sweeps (:func:`sweep`) behind
:mod:`verification.claims.avalanches`. All runs are cached (:mod:`verification.studies.runs`).
The runs, the margin and its criteria are described in the docs page "The A-h run specs and
measurements" (docs/howto/studies/specs.md). Registers no claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import classify as cl
from numerics.avalanche import diagnostics as dg
from numerics.avalanche.params import POINTS
from numerics.avalanche.schemes import DEFAULT_SCHEME

from . import runs as R

__all__ = ["point_params", "paper_spec", "long_spec", "sweep_spec", "psi_at_travel",
           "spread_spec", "Spreading", "spreading", "spread_boundary", "margin_of",
           "margin_5cells", "margin_width", "kind_of", "is_straight", "measure", "paper_runs",
           "sweep"]

T_END = {"A": 250.0, "B": 180.0}
FIELD_TIMES = {"A": (50.0, 200.0, 250.0), "B": (40.0, 100.0, 180.0)}
PAPER_DXS = (1.0, 0.5, 1 / 3)
ALPHA, BETA = POINTS["A"]["alpha"], POINTS["A"]["beta"]  # the sweeps: point A's alpha, beta
# ---- uphill margin (its criteria: docs/howto/studies/specs.md)
MARGIN_CELLS = 5  # the margin fixed before the runs, in cells; kept to report the verdict under it
SUB_HS_FACTOR = 0.999  # reference h0 / h_s: below h_s nothing flows; spreading largest near h_s
SPREAD_BOX_WIDTHS = 8  # reference box side / trigger width: the contour starts 2 widths out
SPREAD_T_END = 250.0  # the reference's span: the longest of the runs it serves (A, sweeps)
SPREAD_DIAG = 0.5  # reference diagnostics interval: the edge peaks at t ~ 4-5, so sample finely
SPREAD_BOX_CHECK = 2  # boundary check of the reference: a box this many times larger
OUTFLOW_MARGIN = 5.0  # the front is at the outflow within this of x = Lx (pile-up a few behind)
# ---- straight edges, front (the per-run facts of measure)
STRAIGHT_HALVES = 0.5  # straight edges: tip-half and front-half angles differ by < psi / 2
FRONT_FROM_T = 10.0  # thickening required from t = 10 on (before: the trigger's nucleation)
# ---- sweeps
# 1.04 .. 1.30 by 0.02 (fixed before the runs), and 1.19, 1.21, 1.23 added after them
SWEEP_DELTAS_REGULAR = tuple(round(1.04 + 0.02 * k, 2) for k in range(14))
SWEEP_DELTAS_ADDED = (1.19, 1.21, 1.23)
SWEEP_DELTAS = tuple(sorted(set(SWEEP_DELTAS_REGULAR) | set(SWEEP_DELTAS_ADDED)))
SWEEP_H0 = tuple(round(2.5 + 0.1 * k, 1) for k in range(13))        # 2.5 .. 3.7
SWEEP_H0_B = tuple(round(3.0 + 0.4 * k, 1) for k in range(9))       # 3.0 .. 6.2
H0_SWEEP = POINTS["A"]["h0"]  # the delta0 sweep's layer depth (point A's)


def point_params(point: str, **kw) -> av.AvalancheParams:
    """The parameters of the paper's point A or B, overridden by ``kw``.

    Args:
        point: 'A' or 'B' (:data:`numerics.avalanche.params.POINTS`).
        **kw: fields of :class:`numerics.avalanche.AvalancheParams` to override.

    Returns:
        The parameters.
    """
    return av.AvalancheParams.at_point(point, **kw)


def _grid(Lx: float, Ly: float, dx: float) -> dict:
    return {"Lx": Lx, "Ly": Ly, "nx": int(round(Lx / dx)), "ny": int(round(Ly / dx))}


def paper_spec(point: str, dx: float = 1 / 3, scheme: str = DEFAULT_SCHEME) -> R.RunSpec:
    """The paper's run of point A or B on 400 x 200.

    Args:
        point: 'A' (to t = 250) or 'B' (to t = 180).
        dx: the grid spacing (1/3: 1200 x 600 cells).
        scheme: the time stepper; another than the default is named in the run's name.

    Returns:
        The run spec, with the fields kept at the paper's snapshot times.
    """
    p = point_params(point, **_grid(400.0, 200.0, dx))
    tag = "" if scheme == DEFAULT_SCHEME else f"-{scheme}"
    return R.RunSpec(f"paper-{point}-n{p.nx}{tag}", p, T_END[point], FIELD_TIMES[point], 10.0,
                     scheme=scheme)


def long_spec(point: str) -> R.RunSpec:
    """The boundary check of point A or B: the paper's run in a larger domain.

    A on 600 x 200 at dx = 1/2, B on 800 x 400 at dx = 1, the trigger at the same distance
    x = 100 from the inflow (and mid-width) as in the paper's domain.

    Args:
        point: 'A' or 'B'.

    Returns:
        The run spec.
    """
    Lx, Ly, dx = (600.0, 200.0, 0.5) if point == "A" else (800.0, 400.0, 1.0)
    trig = av.TriggerSpec(x0_frac=100.0 / Lx, y0_frac=0.5)
    p = point_params(point, trigger=trig, **_grid(Lx, Ly, dx))
    return R.RunSpec(f"long-{point}-n{p.nx}", p, T_END[point], (), 10.0)


LARGE_TRIGGER = av.TriggerSpec(a0=1.0, width=15.0)
TRAVEL = 200.0  # psi is compared across runs when the front has run this far from x_t


def sweep_spec(delta0: float, h0: float, alpha: float = ALPHA,
               trigger: av.TriggerSpec | None = None) -> R.RunSpec:
    """One sweep run: 400 x 200 at dx = 1 to t = 250, beta = 0.25.

    Args:
        delta0: the base slope parameter delta0.
        h0: the layer depth.
        alpha: the flux coefficient of Eq. 13.
        trigger: the trigger; None: the default one (not named in the run's name).

    Returns:
        The run spec.
    """
    trig = trigger or av.TriggerSpec()
    p = av.AvalancheParams(alpha=alpha, beta=BETA, delta0=delta0, h0=h0, trigger=trig,
                           check_band=False, **_grid(400.0, 200.0, 1.0))
    tag = "" if trigger is None else f"-w{trig.width:g}"
    return R.RunSpec(f"sweep-a{alpha:g}-d{delta0:g}-h{h0:g}{tag}", p, 250.0, (), 10.0)


def psi_at_travel(run: R.CachedRun, travel: float = TRAVEL) -> dict:
    """The opening angle psi (and its curvature) when the front has run ``travel`` downhill.

    Taken at the first diagnostic time at which the lower edge lies ``travel`` downhill of
    the trigger: traces of equal length compare across parameters and grids (at equal time
    they do not: the front speed differs, and on finer grids the front runs ahead).

    Args:
        run: the cached run.
        travel: the distance from the trigger.

    Returns:
        t, psi_deg, psi_se_deg, psi_curvature_deg, front_thickness, front_x, lower_edge and
        upper_edge at that time; all None if the front never gets that far.
    """
    x_t = R.trigger_xy(run.spec.params)[0]
    for r in run.rows:
        if r.get("lower_edge") is not None and r["lower_edge"] >= x_t + travel:
            return {"t": r["t"], "psi_deg": r["psi_deg"], "psi_se_deg": r["psi_se_deg"],
                    "psi_curvature_deg": r["psi_curvature_deg"],
                    "front_thickness": r["front_thickness"], "front_x": r["front_x"],
                    "lower_edge": r["lower_edge"], "upper_edge": r["upper_edge"]}
    return {"t": None, "psi_deg": None, "psi_se_deg": None, "psi_curvature_deg": None,
            "front_thickness": None, "front_x": None, "lower_edge": None, "upper_edge": None}


# --------------------------------------------------------------------------- spreading
def spread_spec(p: av.AvalancheParams, dx: float | None = None,
                box_widths: float = SPREAD_BOX_WIDTHS) -> R.RunSpec:
    """The spreading reference of the run parameters ``p``: its trigger in a layer below h_s.

    The same alpha, beta, delta0, trigger (a0, width; centred in the box) and spacing, in a
    layer h0 = SUB_HS_FACTOR h_s(delta0), to SPREAD_T_END with diagnostics every SPREAD_DIAG.

    Args:
        p: the parameters of the run the reference serves.
        dx: the spacing; None: p's (dy is scaled alike).
        box_widths: the side of the square box in trigger widths.

    Returns:
        The run spec of the reference.
    """
    dx = p.dx if dx is None else dx
    dy = p.dy * dx / p.dx
    w = p.trigger.width
    nx = 2 * math.ceil(box_widths * w / (2 * dx) - 1e-9)  # even: the 2 dx grid fills the box
    ny = 2 * math.ceil(box_widths * w / (2 * dy) - 1e-9)
    h_s = av.bistable_band(float(p.delta0))[0]
    trig = av.TriggerSpec(a0=p.trigger.a0, width=w, x0_frac=0.5, y0_frac=0.5)
    q = av.AvalancheParams(alpha=p.alpha, beta=p.beta, delta0=p.delta0, h0=SUB_HS_FACTOR * h_s,
                           Lx=nx * dx, Ly=ny * dy, nx=nx, ny=ny, trigger=trig, bc=p.bc,
                           a_cap=p.a_cap, check_band=False)
    return R.RunSpec(f"spread-a{p.alpha:g}-b{p.beta:g}-d{p.delta0:g}-a0{p.trigger.a0:g}"
                     f"-w{w:g}-L{q.Lx:.4g}-n{nx}x{ny}", q, SPREAD_T_END, (), SPREAD_DIAG)


def _excursion(t: np.ndarray, up: np.ndarray) -> tuple[float | None, float | None]:
    """(largest uphill displacement up[0] - min up[t > 0], its time); signed (negative if the
    edge only retreats); None where the edge is not defined."""
    if up.size < 2 or not np.isfinite(up[0]) or not np.isfinite(up[1:]).any():
        return None, None
    k = int(np.nanargmin(up[1:])) + 1
    return float(up[0] - up[k]), float(t[k])


@dataclass(frozen=True)
class Spreading:
    """The spreading of a trigger below h_s (:func:`spreading`) at spacing dx and 2 dx.

    Attributes:
        dx: the spacing of the fine reference (the run's).
        excursion: the largest uphill displacement of the A > A_TOL upper edge (signed:
            negative if the edge only retreats).
        t_max: the time of that displacement.
        t_dead: the last diagnostic time with an active cell.
        coarse_dx: the spacing of the coarse reference, 2 ``dx``.
        coarse_excursion: the excursion at ``coarse_dx``.
        h0: the reference's layer depth, SUB_HS_FACTOR h_s.
        h_s: h_s of the run's delta0.
        box: the reference's domain (Lx, Ly).
        span: the reference's end time.
    """

    dx: float
    excursion: float
    t_max: float
    t_dead: float
    coarse_dx: float
    coarse_excursion: float
    h0: float
    h_s: float
    box: tuple[float, float]
    span: float

    @property
    def resolution_error(self) -> float:
        """The difference of the excursions at dx and 2 dx."""
        return abs(self.excursion - self.coarse_excursion)

    @property
    def margin(self) -> float:
        """The spreading (0 if the edge only retreats) plus its resolution error."""
        return max(0.0, self.excursion) + self.resolution_error


def _spread_of(run: R.CachedRun) -> tuple[float, float, float]:
    """(excursion, its time, death time) of a reference run; raises if it is no reference."""
    p = run.spec.params
    area = run.column("active_area")
    if area[-1] > 0:
        raise RuntimeError(
            f"spreading reference {run.spec.name}: A > {R.A_TOL} on {area[-1]:g} at t = "
            f"{run.times[-1]:g} in a layer h0 = {p.h0:.4g} below h_s: the trigger did not die "
            "within the span, so it is no reference for diffusive spreading")
    exc, t_max = _excursion(run.times, run.column("upper_edge"))
    if exc is None:
        raise RuntimeError(f"spreading reference {run.spec.name}: no upper edge after t = 0")
    alive = run.times[area > 0]
    return exc, t_max, float(alive[-1]) if alive.size else 0.0


@lru_cache(maxsize=256)
def spreading(p: av.AvalancheParams) -> Spreading:
    """Measure how far the trigger of ``p`` moves the A > A_TOL upper edge uphill by itself.

    From the reference runs of :func:`spread_spec` at p's dx and at 2 dx (cached).

    Args:
        p: the parameters of the run.

    Returns:
        The :class:`Spreading`.

    Raises:
        RuntimeError: a reference is not one (its trigger did not die, or it has no edge).
    """
    fine, coarse = _run1(spread_spec(p)), _run1(spread_spec(p, dx=2 * p.dx))
    e, t_max, t_dead = _spread_of(fine)
    e2, _, _ = _spread_of(coarse)
    q = fine.spec.params
    return Spreading(p.dx, e, t_max, t_dead, 2 * p.dx, e2, q.h0,
                     av.bistable_band(float(p.delta0))[0], (q.Lx, q.Ly), SPREAD_T_END)


def spread_boundary(p: av.AvalancheParams) -> dict:
    """Check the reference box of ``p`` against a box SPREAD_BOX_CHECK times larger.

    The spreading must not change by more than its resolution error.

    Args:
        p: the parameters of the run.

    Returns:
        The boxes, both excursions, their difference and the resolution error.

    Raises:
        RuntimeError: the difference exceeds the resolution error (the box is too small).
    """
    small = _run1(spread_spec(p))
    large = _run1(spread_spec(p, box_widths=SPREAD_BOX_CHECK * SPREAD_BOX_WIDTHS))
    e, e_large = _spread_of(small)[0], _spread_of(large)[0]
    res = spreading(p).resolution_error
    out = {"dx": p.dx, "box": [small.spec.params.Lx, small.spec.params.Ly],
           "box_large": [large.spec.params.Lx, large.spec.params.Ly], "excursion": e,
           "excursion_large": e_large, "difference": abs(e - e_large),
           "resolution_error": res}
    if out["difference"] > res:
        raise RuntimeError(f"spreading reference box too small: {e:.6g} vs {e_large:.6g} in a "
                           f"{SPREAD_BOX_CHECK}x larger box, more than the resolution error "
                           f"{res:.3g}")
    return out


def margin_of(p: av.AvalancheParams) -> float:
    """How far the upper edge may move uphill before it counts as uphill motion.

    The measured spreading of p's trigger below h_s plus its resolution error
    (:func:`spreading`); the criteria before it are :func:`margin_5cells` and
    :func:`margin_width`.

    Args:
        p: the parameters of the run.

    Returns:
        The margin in domain units.
    """
    return spreading(p).margin


def margin_5cells(p: av.AvalancheParams) -> float:
    """The uphill margin fixed before the runs: 5 cells.

    Args:
        p: the parameters of the run.

    Returns:
        MARGIN_CELLS times the larger spacing.
    """
    return MARGIN_CELLS * max(p.dx, p.dy)


def margin_width(p: av.AvalancheParams) -> float:
    """The uphill margin chosen after the runs: 5 cells or the trigger width.

    Args:
        p: the parameters of the run.

    Returns:
        max(:func:`margin_5cells`, trigger width).
    """
    return max(margin_5cells(p), p.trigger.width)


def _prefetch_spreads(params: list[av.AvalancheParams]) -> None:
    """Run the missing spreading references of ``params`` in parallel (cheap, cached)."""
    specs = {s.path(): s for p in params for s in (spread_spec(p), spread_spec(p, dx=2 * p.dx))}
    todo = [s for s in specs.values() if not s.path().exists()]
    if len(todo) > 1:
        R.run_all(todo)  # one process per core, one numba thread each


def _run1(spec: R.RunSpec) -> R.CachedRun:
    """A small run on one numba thread: on a few thousand cells the threads' barriers cost
    more than they save (~10x on a loaded two-core machine)."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return R.run(spec, progress=False)
    finally:
        numba.set_num_threads(n)


# --------------------------------------------------------------------------- per-run facts
def kind_of(run: R.CachedRun, margin: float | None = None) -> tuple[str, str]:
    """The type of a run, by :func:`numerics.avalanche.classify.classify_series`.

    Classified on the run's diagnostic series; the outflow cut stays OUTFLOW_MARGIN from
    x = Lx whatever the margin.

    Args:
        run: the cached run.
        margin: the uphill margin; None: :func:`margin_of`.

    Returns:
        (type, reason).
    """
    p = run.spec.params
    m = margin_of(p) if margin is None else margin
    t = run.times
    up, lo = run.column("upper_edge"), run.column("lower_edge")
    ok = np.isfinite(up)
    eh = dg.EdgeHistory(t, up, lo, _slope(t[ok], up[ok]), _slope(t[ok], lo[ok]))
    x_out = p.Lx - OUTFLOW_MARGIN + m if p.bc == "inflow-outflow" else None
    kind, why = cl.classify_series(t, run.column("active_area"), run.column("A_integral"), eh,
                                   R.trigger_xy(p)[0], m, x_out)
    return str(kind), why


def _slope(t: np.ndarray, x: np.ndarray) -> float:
    return float(np.polyfit(t, x, 1)[0]) if t.size >= 2 else math.nan


def is_straight(psi: float | None, curvature: float | None) -> bool:
    """Whether a trace is a straight-edged wedge.

    Args:
        psi: the opening angle (degrees), or None.
        curvature: the difference of the tip-half and front-half angles, or None.

    Returns:
        True when psi > 0 and ``|curvature|`` < STRAIGHT_HALVES psi.
    """
    return (psi is not None and curvature is not None and psi > 0
            and abs(curvature) < STRAIGHT_HALVES * psi)


def measure(run: R.CachedRun) -> dict:
    """The numbers of one run the claims are judged on (mostly at its last time).

    Args:
        run: the cached run.

    Returns:
        Name -> value: the type under each margin, the edges and their late speeds, psi at
        the end and at :data:`TRAVEL`, the front, the secondary avalanches, the islands, the
        mass budget and the run's cost (docs page of this module).
    """
    p, last = run.spec.params, run.rows[-1]
    margin, m5, mw = margin_of(p), margin_5cells(p), margin_width(p)
    kind, why = kind_of(run, margin)
    t, up = run.times, run.column("upper_edge")
    late = (t >= 0.5 * t[-1]) & np.isfinite(up)
    lo = run.column("lower_edge")
    t_out = _outflow_time(run)
    # the front's speed before it reaches the outflow, where the lower edge stops: the second
    # half of the time it runs inside
    t_in = t[-1] if t_out is None else t_out
    late_lo = (t >= 0.5 * t_in) & (t <= t_in) & np.isfinite(lo)
    length = (last["lower_edge"] or 0.0) - (last["upper_edge"] or 0.0)
    psi, curv = last.get("psi_deg"), last.get("psi_curvature_deg")
    trav = psi_at_travel(run)
    straight = is_straight(trav["psi_deg"], trav["psi_curvature_deg"])
    front_gap = (abs(last["lower_edge"] - last["front_x"]) if last.get("front_x") is not None
                 and last.get("lower_edge") is not None else math.nan)
    exc, t_exc = _excursion(t, up)
    inside = (t >= FRONT_FROM_T) & (t <= (t_out or t[-1]))
    thick = run.column("front_thickness")
    ft = thick[inside]
    return {"kind": kind, "reason": why, "t": last["t"], "dx": p.dx,
            "margin": margin, "kind_5cells": kind_of(run, m5)[0], "margin_5cells": m5,
            "kind_width": kind_of(run, mw)[0], "margin_width": mw,
            "psi_travel_deg": trav["psi_deg"], "psi_travel_t": trav["t"],
            "psi_travel_curvature_deg": trav["psi_curvature_deg"],
            "front_thickness_travel": trav["front_thickness"],
            "front_gap_travel": (None if trav["t"] is None else
                                 abs(trav["lower_edge"] - trav["front_x"])),
            "length_travel": (None if trav["t"] is None else
                              trav["lower_edge"] - trav["upper_edge"]),
            "outflow_t": t_out,
            "trigger_width": p.trigger.width,
            "x_trigger": R.trigger_xy(p)[0],
            "upper_edge_min": float(np.nanmin(up)) if np.isfinite(up).any() else None,
            "upper_edge_start": None if math.isnan(up[0]) else float(up[0]),
            "uphill_excursion": exc, "uphill_excursion_t": t_exc,
            "upper_edge_end": last["upper_edge"], "lower_edge_end": last["lower_edge"],
            "upper_speed_late": _slope(t[late], up[late]),
            "lower_speed_late": _slope(t[late_lo], lo[late_lo]),
            "psi_deg": psi, "psi_se_deg": last.get("psi_se_deg"), "psi_curvature_deg": curv,
            "straight_edges": bool(straight), "moving_fraction": last["moving_fraction"],
            "trace_active_fraction": last.get("trace_active_fraction"),
            "max_secondary": int(np.nanmax(run.column("n_secondary"))) if run.rows else 0,
            "max_islands": int(np.nanmax(run.column("n_islands"))),
            "island_area_end": last.get("island_area"),
            "front_thickness": last["front_thickness"],
            "front_thickness_min_after_10": (float(np.nanmin(ft)) if np.isfinite(ft).any()
                                             else None),
            "front_thickness_max": (float(np.nanmax(thick)) if np.isfinite(thick).any()
                                    else None),
            "front_gap": front_gap, "avalanche_length": length,
            "A_max": last["A_max"], "h_min": last["h_min"],
            "mass_budget_error": run.stats.get("mass_budget_error"),
            "n_steps": run.stats["n_steps"], "wall_s": run.stats["wall_s"]}


def _outflow_time(run: R.CachedRun) -> float | None:
    """First diagnostic time at which the lower edge is within OUTFLOW_MARGIN of x = Lx."""
    p = run.spec.params
    for r in run.rows:
        if r.get("lower_edge") is not None and r["lower_edge"] >= p.Lx - OUTFLOW_MARGIN:
            return r["t"]
    return None


def paper_runs(point: str) -> list[R.CachedRun]:
    """The paper's runs of one point at dx = 1, 1/2, 1/3 (cached), with their references.

    Args:
        point: 'A' or 'B'.

    Returns:
        The cached runs, coarsest first (the spreading references are computed as well).
    """
    specs = [paper_spec(point, dx) for dx in PAPER_DXS]
    runs = R.run_all(specs, processes=1)  # first: the longest runs of the suite
    _prefetch_spreads([s.params for s in specs])
    return runs


def sweep(kind: str) -> list[dict]:
    """The runs of one sweep, each with its type, psi and the band h_s, h_c.

    In-band runs without an avalanche are run again with the wider LARGE_TRIGGER.

    Args:
        kind: 'delta' (delta0 at h0 = 3), 'h0' (h0 at delta0 = 1.2) or 'h0-B' (h0 at
            delta0 = 1.07, alpha = 0.05).

    Returns:
        One row per run: delta0, h0, alpha, h_s, h_c, the band position and :func:`measure`.

    Raises:
        ValueError: an unknown ``kind``.
    """
    if kind == "delta":
        specs = [sweep_spec(d, H0_SWEEP) for d in SWEEP_DELTAS]
    elif kind == "h0":
        specs = [sweep_spec(POINTS["A"]["delta0"], h) for h in SWEEP_H0]
    elif kind == "h0-B":
        b = POINTS["B"]
        specs = [sweep_spec(b["delta0"], h, alpha=b["alpha"]) for h in SWEEP_H0_B]
    else:
        raise ValueError(f"sweep kind must be 'delta', 'h0' or 'h0-B', got {kind!r}")
    _prefetch_spreads([s.params for s in specs])
    out = [_sweep_row(run) for run in R.run_all(specs)]
    # near h_s the default nucleus dies: probe those in-band cases with a wider trigger
    retry = [sweep_spec(r["delta0"], r["h0"], r["alpha"], LARGE_TRIGGER) for r in out
             if r["kind"] == "none" and 0 < r["band_position"] < 1]
    _prefetch_spreads([s.params for s in retry])
    return out + [_sweep_row(run) for run in R.run_all(retry)]


def _sweep_row(run: R.CachedRun) -> dict:
    p = run.spec.params
    h_s, h_c = av.bistable_band(p.delta0)
    pos = (p.h0 - h_s) / (h_c - h_s) if math.isfinite(h_c) else math.nan
    return {"delta0": p.delta0, "h0": p.h0, "alpha": p.alpha, "h_s": h_s, "h_c": h_c,
            "band_position": pos, **measure(run)}
