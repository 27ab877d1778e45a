"""Claims about 2D avalanches of the A-h system (Eqs. 12-13), judged with the A-h simulator.

Runs (all cached, :mod:`verification.avalanche_runs`; scheme if-ssprk2, inflow-outflow in x,
periodic in y, default trigger: an A bump a0 = 1, width 5 at (Lx/4, Ly/2), h untouched):
  * the paper's runs: domain 400 x 200 at the paper's 1200 x 600 (dx = 1/3), point A to
    t = 250, point B to t = 180, fields kept at the paper's snapshot times, diagnostics
    every 10 time units; the same at dx = 1 and 1/2 for the resolution error;
  * boundary checks: point A on a 600 x 200 domain (trigger at x = 100) at dx = 1/2, point B on
    800 x 400 (trigger at (100, 200)) at dx = 1, against the paper's domain at the same dx;
  * sweeps at dx = 1 on 400 x 200 to t = 250: delta0 at h0 = 3 and h0 at delta0 = 1.2
    (alpha = 0.15, beta = 0.25: the opening-angle inset's parameters), h0 at delta0 = 1.07
    (alpha = 0.05: point B's).

Criteria (fixed before the runs; each reported in the evidence):
  * type -- :func:`numerics.avalanche_diagnostics.classify_series` on the diagnostic series:
    'none' (no active cells, or the integral of A decays over the second half, counted
    before the front reaches the outflow), 'uphill' (the upper edge of A > 0.02 ends more
    than a margin uphill of the trigger after moving uphill by as much; margin = the larger
    of 5 cells and the trigger width, :func:`margin_of`), else 'triangular' (downhill only);
  * triangular trace -- h below h0 in a wedge behind the front: a positive opening angle psi
    of straight edges (the angles fitted on the tip half and the front half of the trace
    differ by less than psi / 2), and the trace at rest behind the front: A > 0.02 on less than
    half of the trace;
  * whole zone in motion (uphill type) -- the moving fraction (area of A > 0.02 over the area
    of the avalanche zone, active set or trace) >= 0.9;
  * secondary avalanche -- a component of A > 0.02 of >= 4 cells behind the main front;
  * front thickening -- max h - h0 > 0 at the leading edge: its place lies within 10 % of the
    avalanche length of the lower (downhill) edge of A > 0.02.
Resolution: each measured number is given at dx = 1, 1/2, 1/3; the error of the finest is
bounded by its difference from dx = 1/2 (the front is a shock and converges at order ~0.5,
verification/avalanche_studies.py, so that difference is a lower bound; stated as such).
"""

from __future__ import annotations

import math

import numpy as np

from numerics import avalanche as av
from numerics import avalanche_diagnostics as dg

from .. import avalanche_runs as R
from ..avalanche_convergence import convergence_evidence
from ..registry import Outcome, claim

T_END = {"A": 250.0, "B": 180.0}
FIELD_TIMES = {"A": (50.0, 200.0, 250.0), "B": (40.0, 100.0, 180.0)}
PAPER_DXS = (1.0, 0.5, 1 / 3)
MARGIN_CELLS = 5
TRACE_ACTIVE_MAX, MOVING_UPHILL = 0.5, 0.9
ALPHA, BETA = 0.15, 0.25
# 1.04 .. 1.30 by 0.02, and 1.19, 1.21, 1.23 where the traces are straight-edged wedges
SWEEP_DELTAS = tuple(sorted({round(1.04 + 0.02 * k, 2) for k in range(14)} |
                            {1.19, 1.21, 1.23}))
SWEEP_H0 = tuple(round(2.5 + 0.1 * k, 1) for k in range(13))        # 2.5 .. 3.7
SWEEP_H0_B = tuple(round(3.0 + 0.4 * k, 1) for k in range(9))       # 3.0 .. 6.2


def _point(point: str, **kw) -> av.AvalancheParams:
    return (av.AvalancheParams.point_A if point == "A" else av.AvalancheParams.point_B)(**kw)


def _grid(Lx: float, Ly: float, dx: float) -> dict:
    return {"Lx": Lx, "Ly": Ly, "nx": int(round(Lx / dx)), "ny": int(round(Ly / dx))}


def paper_spec(point: str, dx: float = 1 / 3) -> R.RunSpec:
    """The paper's run of point A or B on 400 x 200 at spacing dx (1/3: 1200 x 600)."""
    p = _point(point, **_grid(400.0, 200.0, dx))
    return R.RunSpec(f"paper-{point}-n{p.nx}", p, T_END[point], FIELD_TIMES[point], 10.0)


def long_spec(point: str) -> R.RunSpec:
    """The boundary check: A on 600 x 200 at dx = 1/2, B on 800 x 400 at dx = 1, trigger at
    the same distance x = 100 from the inflow (and mid-width) as in the paper's domain."""
    Lx, Ly, dx = (600.0, 200.0, 0.5) if point == "A" else (800.0, 400.0, 1.0)
    trig = av.TriggerSpec(x0_frac=100.0 / Lx, y0_frac=0.5)
    p = _point(point, trigger=trig, **_grid(Lx, Ly, dx))
    return R.RunSpec(f"long-{point}-n{p.nx}", p, T_END[point], (), 10.0)


LARGE_TRIGGER = av.TriggerSpec(a0=1.0, width=15.0)
TRAVEL = 200.0  # psi is compared across runs when the front has run this far from x_t


def sweep_spec(delta0: float, h0: float, alpha: float = ALPHA,
               trigger: av.TriggerSpec | None = None) -> R.RunSpec:
    """One sweep run: 400 x 200 at dx = 1 to t = 250, beta = 0.25, default trigger (or
    ``trigger``)."""
    trig = trigger or av.TriggerSpec()
    p = av.AvalancheParams(alpha=alpha, beta=BETA, delta0=delta0, h0=h0, trigger=trig,
                           check_band=False, **_grid(400.0, 200.0, 1.0))
    tag = "" if trigger is None else f"-w{trig.width:g}"
    return R.RunSpec(f"sweep-a{alpha:g}-d{delta0:g}-h{h0:g}{tag}", p, 250.0, (), 10.0)


def psi_at_travel(run: R.CachedRun, travel: float = TRAVEL) -> dict:
    """psi (and its curvature) at the first diagnostic time when the lower edge has run
    ``travel`` downhill of the trigger: traces of equal length compare across parameters
    and grids (at equal time they do not: the front speed differs, and on finer grids the
    front runs ahead). None if the front never gets that far."""
    x_t = R.trigger_xy(run.spec.params)[0]
    for r in run.rows:
        if r.get("lower_edge") is not None and r["lower_edge"] >= x_t + travel:
            return {"t": r["t"], "psi_deg": r["psi_deg"], "psi_se_deg": r["psi_se_deg"],
                    "psi_curvature_deg": r["psi_curvature_deg"],
                    "front_thickness": r["front_thickness"], "front_x": r["front_x"],
                    "lower_edge": r["lower_edge"], "upper_edge": r["upper_edge"]}
    return {"t": None, "psi_deg": None, "psi_se_deg": None, "psi_curvature_deg": None,
            "front_thickness": None, "front_x": None, "lower_edge": None, "upper_edge": None}


# --------------------------------------------------------------------------- measurements
def margin_of(p: av.AvalancheParams) -> float:
    """How far the upper edge may move uphill before it counts as uphill propagation: the
    larger of 5 cells and the trigger width. Before the avalanche sets off, diffusion spreads
    the trigger bump and moves its A = 0.02 contour uphill by ~1.7 at point A at every dx
    (1.61, 1.70, 1.71 at dx = 1, 1/2, 1/3): a fixed length of the trigger, not a number of
    cells."""
    return max(MARGIN_CELLS * max(p.dx, p.dy), p.trigger.width)


def kind_of(run: R.CachedRun) -> tuple[str, str]:
    """(type, reason) of a run by :func:`dg.classify_series` on its diagnostic series."""
    p = run.spec.params
    t = run.times
    up, lo = run.column("upper_edge"), run.column("lower_edge")
    ok = np.isfinite(up)
    eh = dg.EdgeHistory(t, up, lo, _slope(t[ok], up[ok]), _slope(t[ok], lo[ok]))
    x_out = p.Lx if p.bc == "inflow-outflow" else None
    kind, why = dg.classify_series(t, run.column("active_area"), run.column("A_integral"), eh,
                                   R.trigger_xy(p)[0], margin_of(p), x_out)
    return str(kind), why


def _slope(t: np.ndarray, x: np.ndarray) -> float:
    return float(np.polyfit(t, x, 1)[0]) if t.size >= 2 else math.nan


def _straight(psi: float | None, curvature: float | None) -> bool:
    """Straight-edged wedge: psi > 0 and the tip-half and front-half angles differ by less
    than psi / 2 (module docstring)."""
    return psi is not None and curvature is not None and psi > 0 and abs(curvature) < psi / 2


def measure(run: R.CachedRun) -> dict:
    """The numbers the claims are judged on, at the run's last time."""
    p, last = run.spec.params, run.rows[-1]
    kind, why = kind_of(run)
    t, up = run.times, run.column("upper_edge")
    late = (t >= 0.5 * t[-1]) & np.isfinite(up)
    length = (last["lower_edge"] or 0.0) - (last["upper_edge"] or 0.0)
    psi, curv = last.get("psi_deg"), last.get("psi_curvature_deg")
    trav = psi_at_travel(run)
    straight = _straight(trav["psi_deg"], trav["psi_curvature_deg"])
    front_gap = (abs(last["lower_edge"] - last["front_x"]) if last.get("front_x") is not None
                 and last.get("lower_edge") is not None else math.nan)
    return {"kind": kind, "reason": why, "t": last["t"], "dx": p.dx,
            "psi_travel_deg": trav["psi_deg"], "psi_travel_t": trav["t"],
            "psi_travel_curvature_deg": trav["psi_curvature_deg"],
            "front_thickness_travel": trav["front_thickness"],
            "front_gap_travel": (None if trav["t"] is None else
                                 abs(trav["lower_edge"] - trav["front_x"])),
            "length_travel": (None if trav["t"] is None else
                              trav["lower_edge"] - trav["upper_edge"]),
            "outflow_t": _outflow_time(run),
            "trigger_width": p.trigger.width,
            "x_trigger": R.trigger_xy(p)[0],
            "upper_edge_min": float(np.nanmin(up)) if np.isfinite(up).any() else None,
            "upper_edge_start": None if math.isnan(up[0]) else float(up[0]),
            "uphill_excursion": (float(up[0] - np.nanmin(up[1:]))
                                 if np.isfinite(up[1:]).any() and np.isfinite(up[0])
                                 else None),
            "upper_edge_end": last["upper_edge"], "lower_edge_end": last["lower_edge"],
            "upper_speed_late": _slope(t[late], up[late]),
            "psi_deg": psi, "psi_se_deg": last.get("psi_se_deg"), "psi_curvature_deg": curv,
            "straight_edges": bool(straight), "moving_fraction": last["moving_fraction"],
            "trace_active_fraction": last.get("trace_active_fraction"),
            "max_secondary": int(np.nanmax(run.column("n_secondary"))) if run.rows else 0,
            "max_islands": int(np.nanmax(run.column("n_islands"))),
            "island_area_end": last.get("island_area"),
            "front_thickness": last["front_thickness"],
            "front_thickness_min_after_10": float(np.nanmin(
                run.column("front_thickness")[(t >= 10.0) & (t <= (_outflow_time(run)
                                                                   or t[-1]))])),
            "front_gap": front_gap, "avalanche_length": length,
            "A_max": last["A_max"], "h_min": last["h_min"],
            "mass_budget_error": run.stats.get("mass_budget_error"),
            "n_steps": run.stats["n_steps"], "wall_s": run.stats["wall_s"]}


def _outflow_time(run: R.CachedRun) -> float | None:
    """First diagnostic time at which the lower edge is within a margin of x = Lx."""
    p = run.spec.params
    for r in run.rows:
        if r.get("lower_edge") is not None and r["lower_edge"] >= p.Lx - margin_of(p):
            return r["t"]
    return None


def paper_runs(point: str) -> list[R.CachedRun]:
    """The paper's run at dx = 1, 1/2, 1/3 (cached)."""
    return R.run_all([paper_spec(point, dx) for dx in PAPER_DXS], processes=1)


def _resolution(ms: list[dict], key: str) -> dict:
    vals = [m[key] for m in ms]
    out = {"values": vals, "dx": [m["dx"] for m in ms]}
    if all(v is not None for v in vals[-2:]):
        out["finest"] = vals[-1]
        out["error_bound_lower"] = abs(vals[-1] - vals[-2])
    return out


def _boundary(point: str) -> dict:
    """Diagnostics of the paper's domain vs the long domain at the same dx, per time."""
    long = R.run(long_spec(point))
    dx = long.spec.params.dx
    short = R.run(paper_spec(point, dx))
    shift = R.trigger_xy(long.spec.params)[0] - R.trigger_xy(short.spec.params)[0]
    out = []
    for rs, rl in zip(short.rows, long.rows, strict=True):
        def d(k, rs=rs, rl=rl, off=0.0):
            a, b = rs.get(k), rl.get(k)
            return None if a is None or b is None else abs(a - (b - off))
        out.append({"t": rs["t"], "d_upper": d("upper_edge", off=shift),
                    "d_lower": d("lower_edge", off=shift), "d_trace_area": d("trace_area"),
                    "d_A_max": d("A_max"), "lower_edge_short": rs["lower_edge"],
                    "y_extent_short": rs["y_extent"]})
    return {"dx": dx, "long_domain": [long.spec.params.Lx, long.spec.params.Ly],
            "rows": out, "first_difference_t": next(
                (r["t"] for r in out if (r["d_upper"] or 0) + (r["d_lower"] or 0) > 1e-6
                 * short.spec.params.Lx), None)}


# --------------------------------------------------------------------------- claims
@claim("avalanche-triangular", "Fig. 3, point A",
       "Near the h_s line (alpha=0.15, beta=0.25, delta=1.2, h0=3) avalanches propagate only "
       "downhill and leave a triangular trace in which h is below h0.", "simulation")
def check_triangular() -> Outcome:
    ms = [measure(r) for r in paper_runs("A")]
    fine = ms[-1]
    bnd = _boundary("A")
    margin = margin_of(paper_spec("A").params)
    ok_kind = all(m["kind"] == "triangular" and m["uphill_excursion"] < margin for m in ms)
    ok_trace = fine["straight_edges"] and fine["trace_active_fraction"] < TRACE_ACTIVE_MAX
    ok_below = fine["h_min"] < av.AvalancheParams.point_A().h0
    # not downhill-only at some dx: refuted; downhill-only but the trace is no resting
    # wedge below h0: refined
    verdict = ("refuted" if not ok_kind else
               "confirmed" if ok_trace and ok_below else "refined")
    note = (f"dx = 1, 1/2, 1/3: types {[m['kind'] for m in ms]}; the upper edge moves uphill "
            f"only by the trigger's diffusive spreading ({fine['upper_edge_start']:.1f} at t = "
            f"0, largest uphill excursion {fine['uphill_excursion']:.2f} < margin {margin:g}), "
            "then downhill with the avalanche "
            f"(speed {fine['upper_speed_late']:.2f} late); when the front has "
            f"run {TRAVEL:g} (t = {fine['psi_travel_t']:g}) psi = {fine['psi_travel_deg']:.1f} "
            f"deg (tip/front halves differ by {fine['psi_travel_curvature_deg']:.1f} deg), "
            f"h_min = {fine['h_min']:.2f} < h0 = {paper_spec('A').params.h0:g}, "
            f"A > {R.A_TOL} on {fine['trace_active_fraction']:.2f} of the trace (the trace is at "
            "rest behind the flowing front). ")
    if not ok_trace:
        note += "The trace is not a straight-edged wedge or it still flows (see evidence). "
    note += _boundary_note(bnd, fine["outflow_t"])
    conv = convergence_evidence()
    o = conv["orders"]
    note += (" Grid convergence of the simulator (shortened run, dx = 1 .. 1/6 against 1/12; "
             "evidence.work_precision): if-ssprk2 orders h/A "
             + ", ".join(f"{o[f'point A, t = {t}, h']['if-ssprk2']:.2f}/"
                         f"{o[f'point A, t = {t}, A']['if-ssprk2']:.2f} at t = {t}"
                         for t in ("0.5", "1", "3"))
             + " (t = 3: after the pile-up has become a shock).")
    return Outcome(verdict, expected="downhill only, triangular trace with h < h0",
                   measured={"types": [m["kind"] for m in ms],
                             "psi_deg": fine["psi_travel_deg"]},
                   note=note, evidence={"runs": ms, "psi": _resolution(ms, "psi_travel_deg"),
                                        "boundary": bnd,
                                        "work_precision": conv["work_precision"],
                                        "convergence": {"orders": o, "note": conv["note"]}})


def _boundary_note(b: dict, t_out: float | None) -> str:
    t1 = b["first_difference_t"]
    where = "never" if t1 is None else f"only from t = {t1:g}"
    out = ("" if t_out is None else
           f"; at the paper's resolution the front reaches the outflow x = 400 at t ~ {t_out:g}")
    return (f"Boundary check at dx = {b['dx']:g} against a {b['long_domain'][0]:g} x "
            f"{b['long_domain'][1]:g} domain (same trigger distance from the inflow): the "
            f"edges differ {where}{out}.")


@claim("avalanche-uphill", "Fig. 4, point B",
       "For larger delta or thicker layers (alpha=0.05, beta=0.25, delta=1.07, h0=5.5) the "
       "avalanche also propagates uphill, the whole zone is in motion, and small secondary "
       "avalanches can appear in the wake.", "simulation")
def check_uphill() -> Outcome:
    ms = [measure(r) for r in paper_runs("B")]
    fine = ms[-1]
    bnd = _boundary("B")
    ok_kind = all(m["kind"] == "uphill" for m in ms)
    ok_moving = all(m["moving_fraction"] >= MOVING_UPHILL for m in ms)
    secondaries = [m["max_secondary"] for m in ms]
    # no uphill propagation: refuted; uphill but not all of it (zone at rest, no
    # secondary avalanche): refined
    verdict = ("refuted" if not ok_kind else
               "confirmed" if ok_moving and max(secondaries) > 0 else "refined")
    note = (f"dx = 1, 1/2, 1/3: types {[m['kind'] for m in ms]}; upper edge "
            f"{fine['upper_edge_end']:.1f} at t = 180 (trigger x_t = 100), uphill speed "
            f"{-fine['upper_speed_late']:.2f} late; moving fraction "
            f"{[round(m['moving_fraction'], 3) for m in ms]} (whole zone flows); secondary "
            f"avalanches (separate A > {R.A_TOL} components behind the front): max "
            f"{secondaries} over t <= 180. ")
    if max(secondaries) == 0:
        note += ("No secondary avalanche with this trigger: the wake keeps flowing (A ~ A+), "
                 "so nothing separates from the primary; the uphill propagation and the "
                 "motion of the whole zone hold. What the wake does hold is an island at rest "
                 f"(A <= {R.A_TOL} enclosed by the flowing zone; up to "
                 f"{[m['max_islands'] for m in ms]} at dx = 1, 1/2, 1/3, area "
                 f"{fine['island_area_end']:.0f} at t = 180): the thinned, stopped remnant of "
                 "the trigger's first pile-up, carried downhill inside the zone -- possibly "
                 "the feature the paper's Fig. 5c shows, but it does not flow. ")
    note += _boundary_note(bnd, fine["outflow_t"])
    return Outcome(verdict, expected="uphill motion, whole zone moving, secondaries possible",
                   measured={"types": [m["kind"] for m in ms],
                             "moving_fraction": fine["moving_fraction"],
                             "max_secondary": secondaries},
                   note=note, evidence={"runs": ms, "boundary": bnd})


@claim("front-thickening", "text before Fig. 3",
       "At the front of the avalanche the layer depth is increased with respect to h0.",
       "simulation")
def check_front_thickening() -> Outcome:
    """max h - h0 > 0 at every t >= 10 while the front is inside the domain, and, when the
    front has run TRAVEL downhill, the thickest place lies at the leading edge (within 10 %
    of the avalanche length of the lower edge of A > 0.02)."""
    rows = {pt: [measure(r) for r in paper_runs(pt)] for pt in ("A", "B")}
    ok = True
    parts = []
    for pt, ms in rows.items():
        for m in ms:
            at_front = m["front_gap_travel"] <= 0.1 * m["length_travel"]
            ok &= m["front_thickness_min_after_10"] > 0 and at_front
        f = ms[-1]
        parts.append(
            f"point {pt}: when the front has run {TRAVEL:g} (t = {f['psi_travel_t']:g} at dx = "
            f"1/3) max h - h0 = {f['front_thickness_travel']:.2f} (h0 = "
            f"{_point(pt).h0:g}; dx = 1/2: {ms[-2]['front_thickness_travel']:.2f}, dx = 1: "
            f"{ms[0]['front_thickness_travel']:.2f}), {f['front_gap_travel']:.1f} behind the "
            f"lower edge of the active set (avalanche length {f['length_travel']:.0f}); "
            f"max h - h0 >= {min(m['front_thickness_min_after_10'] for m in ms):.2f} at every "
            "t >= 10 while the front is inside")
    note = "; ".join(parts) + (". The pile-up is a shock of h_t + alpha (h^3 A)_x = 0, so its "
                               "height depends on dx (evidence); that it is there does not.")
    return Outcome("confirmed" if ok else "refuted", expected="max h > h0 at the front",
                   measured={pt: ms[-1]["front_thickness_travel"] for pt, ms in rows.items()},
                   note=note, evidence={pt: {"thickness": _resolution(ms,
                                                                      "front_thickness_travel"),
                                             "runs": ms} for pt, ms in rows.items()})


H0_SWEEP = 3.0  # the delta0 sweep's layer depth (point A's)


def delta_band(h0: float) -> tuple[float, float]:
    """(delta_lo, delta_hi): the delta0 range where h0 lies in the bistable band, i.e.
    h_s(delta_lo) = h0 and h_c(delta_hi) = h0 (h_s and h_c both fall with delta0 on (1, 2))."""
    from scipy.optimize import brentq

    lo = brentq(lambda d: av.bistable_band(d)[0] - h0, 0.5 + 1e-6, 2.0, xtol=1e-10)
    hi = brentq(lambda d: av.bistable_band(d)[1] - h0, 1.0 + 1e-9, 2.0, xtol=1e-10)
    return float(lo), float(hi)


def sweep(kind: str) -> list[dict]:
    """The sweep runs ('delta': delta0 at h0 = 3; 'h0': h0 at delta0 = 1.2; 'h0-B': h0 at
    delta0 = 1.07, alpha = 0.05), each with its type, psi and the band h_s, h_c."""
    if kind == "delta":
        specs = [sweep_spec(d, H0_SWEEP) for d in SWEEP_DELTAS]
    elif kind == "h0":
        specs = [sweep_spec(1.2, h) for h in SWEEP_H0]
    elif kind == "h0-B":
        specs = [sweep_spec(1.07, h, alpha=0.05) for h in SWEEP_H0_B]
    else:
        raise ValueError(f"sweep kind must be 'delta', 'h0' or 'h0-B', got {kind!r}")
    out = [_sweep_row(run) for run in R.run_all(specs)]
    # near h_s the default nucleus dies: probe those in-band cases with a wider trigger
    retry = [sweep_spec(r["delta0"], r["h0"], r["alpha"], LARGE_TRIGGER) for r in out
             if r["kind"] == "none" and 0 < r["band_position"] < 1]
    return out + [_sweep_row(run) for run in R.run_all(retry)]


def _sweep_row(run: R.CachedRun) -> dict:
    p = run.spec.params
    h_s, h_c = av.bistable_band(p.delta0)
    pos = (p.h0 - h_s) / (h_c - h_s) if math.isfinite(h_c) else math.nan
    return {"delta0": p.delta0, "h0": p.h0, "alpha": p.alpha, "h_s": h_s, "h_c": h_c,
            "band_position": pos, **measure(run)}


def _types_text(rows: list[dict], key: str) -> str:
    """'kind at key values' for each type, in the order of the key."""
    by: dict[str, list[str]] = {}
    for r in sorted(rows, key=lambda r: (r[key], r["trigger_width"])):
        w = r["trigger_width"]
        tag = f"{r[key]:g}" + ("" if w == 5.0 else f" (w = {w:g})")
        by.setdefault(r["kind"], []).append(tag)
    return "; ".join(f"{k}: {', '.join(v)}" for k, v in by.items())


@claim("opening-angle", "Fig. 2 inset",
       "The opening angle psi of the triangular trace depends on delta as in the inset of "
       "Fig. 2 (alpha=0.15, beta=0.25).", "simulation")
def check_opening_angle() -> Outcome:
    rows = sorted((r for r in sweep("delta")
                   if r["kind"] == "triangular" and r["psi_travel_deg"] is not None),
                  key=lambda r: (r["delta0"], r["trigger_width"]))
    for r in rows:
        r["straight"] = _straight(r["psi_travel_deg"], r["psi_travel_curvature_deg"])
    ms = [measure(r) for r in paper_runs("A")]
    psi_dx = [m["psi_travel_deg"] for m in ms]
    err = abs(psi_dx[0] - psi_dx[-1]) if None not in (psi_dx[0], psi_dx[-1]) else math.nan
    straight = [r for r in rows if r["straight"]]
    curved = [r for r in rows if not r["straight"]]

    def fmt(rs: list[dict]) -> str:
        return ", ".join(f"{r['delta0']:g}: {r['psi_travel_deg']:.1f}"
                         + ("" if r["trigger_width"] == 5.0 else f" (w {r['trigger_width']:g})")
                         + ("" if r["straight"] else
                            f" [halves differ {r['psi_travel_curvature_deg']:.0f}]")
                         for r in rs)

    d_lo, d_hi = delta_band(H0_SWEEP)
    straight_deltas = ", ".join(f"{r['delta0']:g}" for r in straight) or "none"
    increasing = len(straight) >= 2 and all(
        b["psi_travel_deg"] - a["psi_travel_deg"] > err
        for a, b in zip(straight, straight[1:], strict=False))
    note = (f"Measured at h0 = {H0_SWEEP:g} (point A's; the paper does not state h0), alpha = "
            f"{ALPHA:g}, beta = {BETA:g}, 400 x 200 at dx = 1, when the front has run {TRAVEL:g} "
            "downhill of the trigger (traces of equal length; at equal time they differ in "
            f"length). The band at h0 = {H0_SWEEP:g} is {d_lo:.4g} < delta0 < {d_hi:.4g} "
            "(h_s(delta0) = h0 and h_c(delta0) = h0, from theory). Triangular avalanches, psi in "
            "degrees by "
            f"delta0: {fmt(rows)}. Straight-edged wedges (tip and front halves agree within "
            f"psi/2) only at delta0 = {straight_deltas}"
            "; elsewhere the edges curve (bell-shaped traces near h_c, tip set by the wider "
            "trigger near h_s), so a single angle describes the trace only in that window. "
            f"Resolution: psi at delta0 = 1.2 is "
            f"{', '.join('n/a' if v is None else f'{v:.1f}' for v in psi_dx)} deg at dx = 1, "
            f"1/2, 1/3 (error of the dx = 1 sweep ~{err:.1f} deg). Where defined, psi "
            + ("increases with delta0 beyond that error" if increasing else
               "does not increase with delta0 beyond that error")
            + ". The inset's values are not in the paper's source text, so they cannot be "
            "compared: the dependence is measured here, with the h0 and the travel the "
            "paper does not state (psi also grows in time while the avalanche accelerates).")
    # without a straight-edged trace anywhere there is no opening angle to speak of
    verdict = "refined" if straight else "refuted"
    return Outcome(verdict, expected="psi(delta) of the inset (values not given)",
                   measured={"delta0": [r["delta0"] for r in straight],
                             "psi_deg": [r["psi_travel_deg"] for r in straight]},
                   error=err, note=note,
                   evidence={"sweep": rows, "curved": [r["delta0"] for r in curved],
                             "psi_resolution_error_deg": err,
                             "psi_at_point_A": _resolution(ms, "psi_travel_deg"),
                             "increasing": increasing})


@claim("avalanche-type-transition", "text after Fig. 3",
       "Triangular (downhill-only) avalanches occur close to the h_s line; for larger delta "
       "(close to the h_c line) or thicker layers, avalanches of the uphill type appear.",
       "simulation")
def check_type_transition() -> Outcome:
    """Per sweep: (i) the avalanche nearest h_s (lowest band position (h0 - h_s)/(h_c - h_s))
    is triangular; (ii) uphill ones appear further up the band, none nearer h_s than a
    triangular one. Confirmed if (i) and (ii) hold in every sweep, refined if (i) holds and
    uphill avalanches appear in some sweeps only, refuted otherwise."""
    sweeps = {"delta (alpha 0.15, h0 3)": ("delta0", sweep("delta")),
              "h0 (alpha 0.15, delta0 1.2)": ("h0", sweep("h0")),
              "h0 (alpha 0.05, delta0 1.07)": ("h0", sweep("h0-B"))}
    facts = {}
    for name, (key, rows) in sweeps.items():
        live = sorted((r for r in rows if r["kind"] != "none"),
                      key=lambda r: r["band_position"])
        tri = [r["band_position"] for r in live if r["kind"] == "triangular"]
        up = [r["band_position"] for r in live if r["kind"] == "uphill"]
        facts[name] = {"types": _types_text(rows, key),
                       "nearest_h_s": live[0]["kind"] if live else None,
                       "uphill_appears": bool(up),
                       "ordered": not (tri and up) or max(tri) < min(up),
                       "band_position_triangular": tri, "band_position_uphill": up}
    first_tri = all(f["nearest_h_s"] == "triangular" and f["ordered"] for f in facts.values())
    n_up = sum(f["uphill_appears"] for f in facts.values())
    if first_tri and n_up == len(facts):
        verdict = "confirmed"
    elif first_tri and n_up > 0:
        verdict = "refined"
    else:
        verdict = "refuted"
    note = " | ".join(f"{k}: {f['types']}" for k, f in facts.items())
    note += (". Band position (h0 - h_s)/(h_c - h_s) of the uphill runs: "
             + "; ".join(f"{k}: {[round(v, 2) for v in f['band_position_uphill']]}"
                         for k, f in facts.items()) + ".")
    if verdict == "refined":
        missing = [k for k, f in facts.items() if not f["uphill_appears"]]
        note += (" Triangular avalanches are the ones nearest h_s in every sweep, but uphill "
                 f"ones do not appear in: {'; '.join(missing)} -- there the avalanches stay "
                 "downhill-only up to and beyond h_c and widen instead (psi grows): the type "
                 "depends on alpha as well as on the distance to h_c (point B has alpha = "
                 "0.05, point A 0.15).")
    return Outcome(verdict, expected="triangular near h_s, uphill near h_c / thicker layers",
                   measured={k: f["types"] for k, f in facts.items()}, note=note,
                   evidence={"facts": facts, "sweeps": {k: v[1] for k, v in sweeps.items()}})
