"""Claims about 2D avalanches of the A-h system (Eqs. 12-13), judged with the A-h simulator.

Claims: ``avalanche-triangular`` (Fig. 3, point A: downhill only, a triangular trace below
h0; :class:`TriangularMeasurement`), ``avalanche-uphill`` (Fig. 4, point B: uphill, the whole
zone moving, small secondary avalanches sometimes; :class:`UphillMeasurement`,
:class:`SecondaryStats`), ``front-thickening`` (the layer is thicker at the front;
:class:`PointFront`, :class:`FrontMeasurement`), ``opening-angle`` (psi of the trace against
delta, Fig. 2 inset; :class:`OpeningAngleMeasurement`) and ``avalanche-type-transition``
(triangular near ``h_s``, uphill near ``h_c``; :class:`TransitionMeasurement`).

The runs are cached (:mod:`verification.studies.runs`; their specs, the spreading references,
the per-run measurements and the sweeps in :mod:`verification.studies.specs`, shared with the
figures): the paper's runs at dx = 1, 1/2, 1/3, boundary checks on longer domains, sweeps in
delta0 and h0, spreading references below ``h_s``, the long-domain opening-angle study
(:mod:`verification.studies.opening_angle`), the secondary-avalanche statistics
(:mod:`verification.studies.secondary`) and the type map (:mod:`verification.studies.type_map`).
Each check is ``judge_x(measure_x())``; the judges read only the measurement, so the falsifier
tests drive them to every verdict.

Criteria constants: ``TRACE_ACTIVE_MAX``, ``MOVING_UPHILL``, ``FRONT_PLACE``, ``FRONT_ORDER``,
``N_PSI_MIN``, ``PSI_COVERAGE_MIN``, ``N_PSI_SETTLED_MIN``, ``PSI_SETTLED_COVERAGE``,
``N_TRIGGERS_MIN``, ``SLOPE_SIGMAS``, ``SOMETIMES_MIN``, ``SMALL_RATIO``, ``ORDER_MAJORITY``,
and those of the per-run measurement imported from the study (``MARGIN_CELLS``,
``OUTFLOW_MARGIN``, ``STRAIGHT_HALVES``, ``FRONT_FROM_T``). The runs, each claim's criteria
and their history are described in docs/howto/criteria/avalanches.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from functools import partial

import numpy as np

from numerics.avalanche import fronts as F
from numerics.avalanche.schemes import DEFAULT_SCHEME

from ..registry import Outcome, claim, falsifiers
from ..studies import opening_angle as OA
from ..studies import pool
from ..studies import runs as R
from ..studies import secondary as SE
from ..studies import type_map as TM
from ..studies.convergence import convergence_evidence
from ..studies.resolution import T_FIX, diagnostic_at
from ..studies.scale import full
from ..studies.scheme_accuracy import scheme_accuracy
from ..studies.specs import (
    ALPHA,
    BETA,
    FRONT_FROM_T,
    H0_SWEEP,
    TRAVEL,
    Spreading,
    is_straight,
    long_spec,
    measure,
    paper_runs,
    paper_spec,
    point_params,
    spread_boundary,
    spreading,
    sweep,
)
from .resolution import FLAT_REL, ORDER_MIN, convergence, convergence_text

__all__ = [
    "FRONT_ORDER", "FRONT_PLACE", "MOVING_UPHILL", "N_PSI_MIN", "N_PSI_SETTLED_MIN",
    "N_TRIGGERS_MIN", "ORDER_MAJORITY", "PSI_COVERAGE_MIN", "PSI_SETTLED_COVERAGE",
    "SLOPE_SIGMAS", "SMALL_RATIO", "SOMETIMES_MIN", "TRACE_ACTIVE_MAX",
    "FrontMeasurement", "OpeningAngleMeasurement", "PointFront", "SecondaryStats",
    "TransitionMeasurement", "TriangularMeasurement", "UphillMeasurement",
    "check_front_thickening", "check_opening_angle", "check_triangular",
    "check_type_transition", "check_uphill", "delta_band", "frequency",
    "judge_front_thickening", "judge_opening_angle", "judge_triangular",
    "judge_type_transition", "judge_uphill", "measure_front_thickening",
    "measure_opening_angle", "measure_triangular", "measure_type_transition", "measure_uphill",
]

# ---- criteria (those of the per-run measurement are imported above, from the study)
# ---- trace, zone, front
TRACE_ACTIVE_MAX = 0.5  # a trace at rest: A > A_TOL on less than half of it
MOVING_UPHILL = 0.9  # whole zone in motion: A > A_TOL on >= 90 % of it
FRONT_PLACE = 0.1  # the thickest place within 10 % of the avalanche length of the lower edge
FRONT_ORDER = 0.5  # version 1 only: an assumed Richardson order of max h - h0
# version 2: the resolution rules of avalanche-resolution (ORDER_MIN, FLAT_REL, imported)
# ---- opening angle
N_PSI_MIN = 3  # a dependence psi(delta0), not a difference of two angles: >= 3 delta0 values
# the inset draws psi as a function over the triangular range: a straight-edged wedge (a psi
# at all) on at least half of the delta0 that give triangular avalanches (added by the lead
# in issue 9 after the sweep was seen; the note gives the verdict without it)
PSI_COVERAGE_MIN = 0.5
# ---- opening angle, issue 12 (fixed before the production runs of
# verification.studies.opening_angle, whose own constants fix the runs, readings, "settled"):
N_PSI_SETTLED_MIN = 3    # a dependence psi(delta0): settled psi at >= 3 delta0 of the h0 line
PSI_SETTLED_COVERAGE = 0.5  # ... on at least half of its triangular delta0 inside the band
N_TRIGGERS_MIN = 3       # trigger independence: >= 3 (a0, width) with a settled psi at A ...
# ... agreeing pairwise within hypot of their errors (OA.trigger_agreement)
SLOPE_SIGMAS = 2.0       # resolved: the linear law's slope beyond 2 standard errors and ...
# ... psi's range over the line beyond its largest error, no constant within errors
# (chi-square p >= OA.FIT_P_MIN), and monotone: no step between neighbours against the trend
# by more than hypot of the two errors
# ---- avalanche-uphill: secondary avalanches (issue 12; fixed before the production runs of
# verification.studies.secondary). "Sometime we observed small secondary avalanches in the
# wake" is a frequency: consistent when at least SOMETIMES_MIN of the runs around B (dx = 1,
# with an avalanche) have a secondary avalanche but not every one of them (then they are the
# rule there, not an occasional event); and the caption's "a small secondary avalanche is seen
# on the image (c)" asks that point B's own run shows one in Fig. 4(c)'s window at t = 180.
# Issue 21 (before the runs): the frequency is counted to each run's horizon (secondary.py:
# at least t = 180, then until the zone reaches the inflow, i.e. over the complete wake), and
# a ridge flows when A on it exceeds the flow around it (fronts.FLOW_RING); before, to t = 180
# with A > A_TOL (the verdict under that rule is in the note).
SOMETIMES_MIN = 1
#: "small" (the printed contrast "small secondary ... large primary", not tuned) --
#: a secondary ridge stands lower than the primary's thickening over the same frames
SMALL_RATIO = 1.0
# ---- type transition (the order (i)-(iii) of the map's lines: judge_type_transition)
ORDER_MAJORITY = 0.5  # refuted if the order (i)-(ii) holds on at most half the lines


def _resolution(ms: list[dict], key: str) -> dict:
    vals = [m[key] for m in ms]
    out = {"values": vals, "dx": [m["dx"] for m in ms]}
    if all(v is not None for v in vals[-2:]):
        out["finest"] = vals[-1]
        out["error_bound_lower"] = abs(vals[-1] - vals[-2])
    return out


def _boundary(point: str) -> dict:
    """Diagnostics of the paper's domain vs the long domain at the same dx, per time."""
    ls = long_spec(point)
    long, short = R.run_all([ls, paper_spec(point, ls.params.dx)])  # keyed: shared at once
    dx = long.spec.params.dx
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
            "domain": [short.spec.params.Lx, short.spec.params.Ly], "rows": out,
            "first_difference_t": next(
                (r["t"] for r in out if (r["d_upper"] or 0) + (r["d_lower"] or 0) > 1e-6
                 * short.spec.params.Lx), None)}


def _boundary_note(b: dict, t_out: float | None) -> str:
    t1 = b["first_difference_t"]
    where = "agree at every diagnostic time" if t1 is None else f"differ only from t = {t1:g}"
    out = ("" if t_out is None or "domain" not in b else
           f"; at the finest dx the front reaches the outflow x = {b['domain'][0]:g} at t ~ "
           f"{t_out:g}")
    return (f"Boundary check at dx = {b['dx']:g} against a {b['long_domain'][0]:g} x "
            f"{b['long_domain'][1]:g} domain (same trigger distance from the inflow): the "
            f"edges {where}{out}.")


def _fmt(xs, spec: str = ".2f") -> str:
    return "[" + ", ".join("n/a" if x is None else format(x, spec) for x in xs) + "]"


def _spread_note(spreads: tuple[Spreading, ...], box: dict) -> str:
    s = spreads[-1]
    return (f"Spreading of the same trigger in a layer h0 = {s.h0:.4g} just below h_s = "
            f"{s.h_s:.4g} (theory; nothing flows there; the trigger dies by t = "
            f"{max(x.t_dead for x in spreads):g}): the upper edge moves uphill by "
            f"{_fmt([x.excursion for x in spreads], '.3f')} at dx = "
            f"{_fmt([x.dx for x in spreads], '.3g')} (at 2 dx: "
            f"{_fmt([x.coarse_excursion for x in spreads], '.3f')}), largest at t ~ "
            f"{spreads[-1].t_max:g}; margin = spreading + |s(dx) - s(2 dx)| = "
            f"{_fmt([x.margin for x in spreads], '.3f')}; in a box "
            f"{box['box_large'][0]:g} instead of {box['box'][0]:g} wide (dx = {box['dx']:g}) the "
            f"spreading changes by {box['difference']:.1e}. ")


# --------------------------------------------------------------------------- avalanche-triangular
@dataclass(frozen=True)
class TriangularMeasurement:
    """Point A's paper runs at dx = ``PAPER_DXS``, their spreading references and the trace.

    Attributes:
        dxs: the grid spacings, coarsest first.
        kinds: the type per dx, with the measured spreading margin.
        kinds_5cells: the same with the 5-cell margin fixed before the runs.
        kinds_width: the same with the trigger-width margin.
        excursions: the largest uphill excursion of the upper edge, per dx.
        excursion_times: when it is largest, per dx.
        spreads: the spreading reference per dx (:class:`verification.studies.specs.Spreading`).
        margins_5cells: the 5-cell margins per dx.
        margins_width: the trigger-width margins per dx.
        h0: the layer depth of point A.
        h_min: the smallest h at the end, at the finest dx.
        straight: straight trace edges at the finest dx, when the front has run ``TRAVEL``.
        psi_travel_deg: the fitted opening angle then (deg).
        psi_travel_t: the time then.
        psi_curvature_deg: the difference of the angles of the tip and front halves (deg).
        trace_active_fraction: the fraction of the trace where ``A > A_TOL``.
        upper_edge_start: the upper edge's start (the trigger contour).
        upper_speed_late: the upper edge's late speed.
        outflow_t: when the front reaches the outflow at the finest dx (None: never).
        boundary: the boundary check against a longer domain.
        spread_box: the spreading in a box twice as large.
        convergence: the simulator's grid-convergence orders and work-precision rows.
        runs: the per-run measurements.
        scheme_accuracy: the default stepper against a reference (full variant only).
    """

    dxs: tuple[float, ...]
    kinds: tuple[str, ...]            # type with the measured margin
    kinds_5cells: tuple[str, ...]     # ... with the margin fixed before the runs
    kinds_width: tuple[str, ...]      # ... with the margin of e0d7567
    excursions: tuple[float, ...]     # largest uphill excursion of the upper edge
    excursion_times: tuple[float, ...]
    spreads: tuple[Spreading, ...]
    margins_5cells: tuple[float, ...]
    margins_width: tuple[float, ...]
    h0: float
    h_min: float                      # at the finest dx, at the end
    straight: bool                    # finest dx, when the front has run TRAVEL
    psi_travel_deg: float | None
    psi_travel_t: float | None
    psi_curvature_deg: float | None
    trace_active_fraction: float | None
    upper_edge_start: float
    upper_speed_late: float
    outflow_t: float | None
    boundary: dict = field(default_factory=dict)
    spread_box: dict = field(default_factory=dict)
    convergence: dict = field(default_factory=dict)
    runs: tuple[dict, ...] = ()
    scheme_accuracy: dict = field(default_factory=dict)  # SchemeAccuracy.as_dict()

    @property
    def margins(self) -> tuple[float, ...]:
        """The measured spreading margins per dx."""
        return tuple(s.margin for s in self.spreads)


def _accuracy_note(acc: dict) -> str:
    """One sentence on the default stepper against if-ssprk2 (scheme_accuracy study, in the
    full variant only: its reference runs are evidence, no verdict rests on them)."""
    if not acc:
        return (" Time stepper: the default against if-ssprk2 at dx = 1/3 (the "
                "scheme-accuracy table) is judged in the full variant (make reproduce-full).")
    rows = acc["rows"]
    worst_c = max(r["scheme_common"] / r["resolution_common"] for r in rows)
    worst_f = max(r["scheme_fine"] / r["resolution_common"] for r in rows)
    met = {True: "met", False: "not met"}
    return (f" Time stepper (evidence.scheme_accuracy): the default {acc['scheme']} differs "
            f"from {acc['reference']} at dx = 1/3 by at most {worst_c:.3f} of the latter's "
            f"dx = 1/3 vs 1/2 difference on the common dx = 1 grid and {worst_f:.3f} on the "
            f"run's own grid (h and A, L1 and max, t = 50, 200, 250; criterion < "
            f"{acc['fraction']:.3g}: {met[acc['ok_common']]} / {met[acc['ok_fine']]}).")


def measure_triangular() -> TriangularMeasurement:
    """Run (or read) point A's paper runs, spreading references and boundary check.

    Returns:
        The :class:`TriangularMeasurement`.

    Raises:
        RuntimeError: no upper edge at some dx, or the front never ran ``TRAVEL``.
    """
    pool.prefetch(partial(paper_runs, "A"), partial(_boundary, "A"),
                  partial(spread_boundary, paper_spec("A", 1.0).params))
    runs = paper_runs("A")
    ms = [measure(r) for r in runs]
    spreads = tuple(spreading(r.spec.params) for r in runs)
    box = spread_boundary(paper_spec("A", 1.0).params)
    if any(m["uphill_excursion"] is None for m in ms):
        raise RuntimeError("point A: no upper edge of A > A_TOL after t = 0 at some dx")
    fine = ms[-1]
    if fine["psi_travel_t"] is None:
        raise RuntimeError(f"point A: the front never ran {TRAVEL:g} downhill at dx = "
                           f"{fine['dx']:.3g}: no trace to judge")
    conv = convergence_evidence()
    return TriangularMeasurement(
        tuple(m["dx"] for m in ms), tuple(m["kind"] for m in ms),
        tuple(m["kind_5cells"] for m in ms), tuple(m["kind_width"] for m in ms),
        tuple(m["uphill_excursion"] for m in ms), tuple(m["uphill_excursion_t"] for m in ms),
        spreads, tuple(m["margin_5cells"] for m in ms), tuple(m["margin_width"] for m in ms),
        paper_spec("A").params.h0, fine["h_min"], fine["straight_edges"],
        fine["psi_travel_deg"], fine["psi_travel_t"], fine["psi_travel_curvature_deg"],
        fine["trace_active_fraction"], fine["upper_edge_start"], fine["upper_speed_late"],
        fine["outflow_t"], _boundary("A"), box,
        {"orders": conv["orders"], "note": conv["note"],
         "work_precision": conv["work_precision"]}, tuple(ms),
        scheme_accuracy=scheme_accuracy("A").as_dict() if full() else {})


def _trace_kind(m: TriangularMeasurement) -> str:
    """'wedge': at rest (A > A_TOL on less than TRACE_ACTIVE_MAX of it), h below h0 and
    straight-edged; 'curved': the same but not straight; 'none': no trace in the printed sense
    (h not below h0, or not at rest)."""
    if not (m.h_min < m.h0 and m.trace_active_fraction is not None
            and m.trace_active_fraction < TRACE_ACTIVE_MAX):
        return "none"
    return "wedge" if m.straight else "curved"


def _downhill_verdict(kinds, excursions, margins, trace: str) -> str:
    """Triangular at every dx and a trace below h0 at rest (else refuted, criteria of issue
    21: before, a missing trace gave refined); excursion <= margin at every dx and a
    straight-edged wedge (confirmed), else refined."""
    if any(k != "triangular" for k in kinds) or trace == "none":
        return "refuted"
    within = all(e <= m for e, m in zip(excursions, margins, strict=True))
    return "confirmed" if within and trace == "wedge" else "refined"


def judge_triangular(m: TriangularMeasurement) -> Outcome:
    """Judge downhill only and the trace; state the verdicts under the earlier margins.

    Refuted if the type is not triangular at some dx or there is no trace below h0 at rest;
    confirmed if the uphill excursion stays within the measured spreading at every dx and the
    trace is a straight-edged wedge; else refined.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    trace = _trace_kind(m)
    verdict = _downhill_verdict(m.kinds, m.excursions, m.margins, trace)
    v5 = _downhill_verdict(m.kinds_5cells, m.excursions, m.margins_5cells, trace)
    vw = _downhill_verdict(m.kinds_width, m.excursions, m.margins_width, trace)
    ratios = [e / mg if mg > 0 else math.inf for e, mg in zip(m.excursions, m.margins,
                                                              strict=True)]
    i = int(np.argmax(ratios))
    beyond = [e - mg for e, mg in zip(m.excursions, m.margins, strict=True)]
    note = (f"dx = {_fmt(m.dxs, '.3g')}: types {list(m.kinds)} (margin measured below). The "
            f"upper edge starts at {m.upper_edge_start:.1f} (trigger contour), moves uphill by "
            f"{_fmt(m.excursions)} (largest at t = {_fmt(m.excursion_times, 'g')}), then "
            f"downhill with the avalanche (speed {m.upper_speed_late:.2f} late). "
            + _spread_note(m.spreads, m.spread_box))
    if all(b <= 0 for b in beyond):
        note += "The uphill excursion lies within the trigger's own spreading at every dx. "
    else:
        note += ("So the avalanche first grows uphill beyond the trigger's own spreading, by "
                 f"{_fmt(beyond)} at dx = {_fmt(m.dxs, '.3g')}, before it turns downhill. ")
    note += (f"When the front has run {TRAVEL:g} (t = {m.psi_travel_t}) psi = "
             f"{_fmt([m.psi_travel_deg], '.1f')} deg (tip/front halves differ by "
             f"{_fmt([m.psi_curvature_deg], '.1f')} deg: straight edges {m.straight}), h_min = "
             f"{m.h_min:.2f} vs h0 = {m.h0:g}, A > {R.A_TOL} on "
             f"{_fmt([m.trace_active_fraction])} of the trace (limit {TRACE_ACTIVE_MAX:g}). ")
    if trace != "wedge":
        note += "The trace is not a resting straight-edged wedge below h0 (see evidence). "
    note += (f"Verdict by criterion: measured spreading margin {verdict}; the 5-cell margin "
             f"fixed before the runs ({_fmt(m.margins_5cells, '.3g')}, types "
             f"{list(m.kinds_5cells)}) {v5}; the trigger-width margin chosen after the runs "
             f"(e0d7567: {_fmt(m.margins_width, '.3g')}, types {list(m.kinds_width)}) {vw}. "
             "error / tolerance: the largest uphill excursion / the margin at the binding dx. ")
    note += ("Resolution: the verdict rests on the type (" + _same_type_text(m.kinds) + ") and "
             + convergence_text("the uphill excursion", m.dxs, m.excursions) + "; "
             + convergence_text("the spreading margin", m.dxs, m.margins) + ". ")
    note += _boundary_note(m.boundary, m.outflow_t)
    o = m.convergence.get("orders", {})
    keys = [(t, f"point A, t = {t}, h", f"point A, t = {t}, A") for t in ("0.5", "1", "3")]
    if all(kh in o and ka in o for _, kh, ka in keys):
        note += (" Grid convergence of the simulator (shortened run, dx = 1 .. 1/6 against "
                 f"1/12; evidence.work_precision): {DEFAULT_SCHEME} orders h/A "
                 + ", ".join(f"{o[kh][DEFAULT_SCHEME]:.2f}/{o[ka][DEFAULT_SCHEME]:.2f} at "
                             f"t = {t}" for t, kh, ka in keys)
                 + " (t = 3: after the pile-up has become a shock).")
    note += _accuracy_note(m.scheme_accuracy)
    holds = ""
    if verdict == "refined":
        holds = (f"downhill only after the nucleus first grows uphill by {max(beyond):.2g} "
                 "beyond the trigger's own spreading" if any(b > 0 for b in beyond)
                 else "downhill only; the trace is not a straight-edged wedge")
    return Outcome(verdict, expected="downhill only, triangular trace with h < h0", holds=holds,
                   measured={"types": list(m.kinds), "uphill_excursion": list(m.excursions),
                             "margin": list(m.margins), "psi_deg": m.psi_travel_deg,
                             "verdict_5cells": v5, "verdict_trigger_width": vw},
                   error=m.excursions[i], tolerance=m.margins[i], note=note,
                   evidence={"runs": list(m.runs),
                             "spreading": [{**asdict(s), "margin": s.margin,
                                            "resolution_error": s.resolution_error}
                                           for s in m.spreads],
                             "spreading_box": m.spread_box, "boundary": m.boundary,
                             "verdicts": {"measured": verdict, "5 cells": v5,
                                          "trigger width": vw},
                             "work_precision": m.convergence.get("work_precision", []),
                             "convergence": {"orders": o,
                                             "note": m.convergence.get("note", "")},
                             "scheme_accuracy": m.scheme_accuracy},
                   variant="full" if m.scheme_accuracy else "quick")


@claim("avalanche-triangular", "Fig. 3, point A",
       "Near the h_s line (alpha=0.15, beta=0.25, delta=1.2, h0=3) avalanches propagate only "
       "downhill and leave a triangular trace in which h is below h0.", "simulation")
def check_triangular() -> Outcome:
    """Check the claim ``avalanche-triangular``: judge what is measured.

    The judge is :func:`judge_triangular`, the measurement :func:`measure_triangular`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_triangular(measure_triangular())


_F = "tests/test_falsify_avalanches.py::"
falsifiers("avalanche-triangular", {
    _F + "test_triangular_today_beyond_spreading_refined": "refined",
    _F + "test_triangular_within_spreading_confirmed": "confirmed",
    _F + "test_triangular_curved_trace_refined": "refined",
    _F + "test_triangular_uphill_at_one_dx_refuted": "refuted",
    _F + "test_triangular_no_avalanche_refuted": "refuted",
    _F + "test_triangular_trace_not_below_h0_refuted": "refuted",
})


# --------------------------------------------------------------------------- avalanche-uphill


def frequency(n_with: int, n_runs: int) -> str:
    """How often the runs show a secondary avalanche.

    Args:
        n_with: the number of runs with a secondary avalanche.
        n_runs: the number of runs.

    Returns:
        'never' (fewer than ``SOMETIMES_MIN`` runs with one), 'always' (every run) or
        'sometimes'.
    """
    if n_with < SOMETIMES_MIN:
        return "never"
    return "always" if n_with == n_runs else "sometimes"


@dataclass(frozen=True)
class SecondaryStats:
    """The secondary-avalanche statistics around point B (:mod:`verification.studies.secondary`).

    Attributes:
        variant: "quick" or "full".
        rows: one row per run with its counts and tracks.
        n_runs: the runs at dx = 1 with an avalanche.
        n_with_secondary: those with a secondary avalanche.
        n_with_stopped: those with a stopped or carried ridge.
        n_with_islands: those with an island at rest.
        n_no_avalanche: the runs without an avalanche.
        fig4c: what lies in Fig. 4(c)'s window in B's finest run.
        fig4c_dx: the spacing of that run.
        before: the counts under the earlier rule (to t = 180, flows = ``A > A_TOL``).
    """

    variant: str
    rows: tuple[dict, ...]
    n_runs: int
    n_with_secondary: int
    n_with_stopped: int
    n_with_islands: int
    n_no_avalanche: int
    fig4c: dict
    fig4c_dx: float
    before: dict = field(default_factory=dict)  # to t = 180, flows = A > A_TOL (version 1)

    @classmethod
    def of(cls, d: dict) -> SecondaryStats:
        """The statistics from their dict form.

        Args:
            d: :func:`verification.studies.secondary.statistics`'s dict.

        Returns:
            The :class:`SecondaryStats`.
        """
        return cls(**{**d, "rows": tuple(d["rows"])})

    @property
    def size_ratio(self) -> float | None:
        """The largest secondary ridge's prominence over the primary's thickening in the same
        frames, over every secondary track of the runs (None: none, or not recorded)."""
        top = self.largest_secondary
        return None if top is None else top[0]

    @property
    def largest_secondary(self) -> tuple[float, str, float, float | None] | None:
        """(size ratio, run label, first time, the run's primary at the outflow) of the
        secondary track with the largest ratio."""
        rs = [(tr["prominence_max"] / tr["main_thickening"], r.get("label", ""),
               tr.get("t_first", math.nan), r.get("outflow_t")) for r in self.rows
              for tr in r.get("tracks", ())
              if tr.get("kind") == "secondary" and tr.get("main_thickening")]
        return max(rs, key=lambda x: x[0]) if rs else None

    @property
    def small(self) -> bool | None:
        """'small secondary avalanches in the wake of large primary avalanche' holds.

        Every secondary ridge is lower than the primary's thickening (``SMALL_RATIO``); None
        where there is no secondary ridge to measure.
        """
        r = self.size_ratio
        return None if r is None else r < SMALL_RATIO

    @property
    def frequency(self) -> str:
        """'never', 'sometimes' or 'always' over the runs around B."""
        return frequency(self.n_with_secondary, self.n_runs)

    @property
    def frequency_before(self) -> str | None:
        """The frequency under the earlier rule (to t = 180, flows = ``A > A_TOL``)."""
        b = self.before
        return frequency(b["n_with_secondary"], b["n_runs"]) if b else None

    @property
    def flow_contrast(self) -> float | None:
        """The smallest contrast A on the ridge - A around it over the secondary tracks."""
        cs = [tr["a_contrast"] for r in self.rows for tr in r.get("tracks", ())
              if tr.get("kind") == "secondary" and "a_contrast" in tr]
        return min(cs) if cs else None

    @property
    def at_fig4c(self) -> bool:
        """Fig. 4(c)'s window holds a secondary avalanche."""
        return self.fig4c["kind"] == "secondary"


@dataclass(frozen=True)
class UphillMeasurement:
    """Point B's paper runs, their spreading references, and the secondary-avalanche statistics.

    Attributes:
        dxs: the grid spacings (``PAPER_DXS``), coarsest first.
        kinds: the type per dx, with the measured spreading margin.
        kinds_5cells: the same with the 5-cell margin.
        spreads: the spreading reference per dx.
        margins_5cells: the 5-cell margins per dx.
        moving_fractions: the moving fraction of the avalanche zone per dx.
        secondaries: the earlier criterion's count: most separate A components behind the
            front, per dx.
        islands: the most islands at rest, per dx.
        island_area_end: their area at the end, at the finest dx.
        x_trigger: the trigger's x.
        upper_edge_start: the upper edge's start.
        upper_edge_end: the upper edge at the end.
        upper_speed_late: the upper edge's late speed.
        t_end: the end time.
        outflow_t: when the front reaches the outflow (None: never).
        secondary: the :class:`SecondaryStats` around B.
        boundary: the boundary check against a larger domain.
        spread_box: the spreading in a box twice as large.
        runs: the per-run measurements.
    """

    dxs: tuple[float, ...]
    kinds: tuple[str, ...]
    kinds_5cells: tuple[str, ...]
    spreads: tuple[Spreading, ...]
    margins_5cells: tuple[float, ...]
    moving_fractions: tuple[float, ...]
    secondaries: tuple[int, ...]      # old criterion: most separate A components behind, per dx
    islands: tuple[int, ...]
    island_area_end: float            # finest dx
    x_trigger: float
    upper_edge_start: float
    upper_edge_end: float
    upper_speed_late: float
    t_end: float
    outflow_t: float | None
    secondary: SecondaryStats
    boundary: dict = field(default_factory=dict)
    spread_box: dict = field(default_factory=dict)
    runs: tuple[dict, ...] = ()

    @property
    def margins(self) -> tuple[float, ...]:
        """The measured spreading margins per dx."""
        return tuple(s.margin for s in self.spreads)


def measure_uphill() -> UphillMeasurement:
    """Run (or read) point B's paper runs, spreading references, boundary check and statistics.

    Returns:
        The :class:`UphillMeasurement`.

    Raises:
        RuntimeError: no active cells at the end at some dx.
    """
    pool.prefetch(partial(paper_runs, "B"), partial(_boundary, "B"),
                  partial(spread_boundary, paper_spec("B", 1.0).params), SE.statistics)
    runs = paper_runs("B")
    ms = [measure(r) for r in runs]
    spreads = tuple(spreading(r.spec.params) for r in runs)
    box = spread_boundary(paper_spec("B", 1.0).params)
    if any(m["moving_fraction"] is None for m in ms):
        raise RuntimeError("point B: no active cells at the end at some dx")
    f = ms[-1]
    return UphillMeasurement(
        tuple(m["dx"] for m in ms), tuple(m["kind"] for m in ms),
        tuple(m["kind_5cells"] for m in ms), spreads, tuple(m["margin_5cells"] for m in ms),
        tuple(m["moving_fraction"] for m in ms), tuple(m["max_secondary"] for m in ms),
        tuple(m["max_islands"] for m in ms), f["island_area_end"] or 0.0, f["x_trigger"],
        f["upper_edge_start"], f["upper_edge_end"], f["upper_speed_late"], f["t"],
        f["outflow_t"], SecondaryStats.of(SE.statistics()), _boundary("B"), box, tuple(ms))


def _uphill_verdict(kinds, moving, sec: SecondaryStats, before: bool = False) -> str:
    """Uphill at every dx (else refuted); the whole zone moving at every dx, secondary
    avalanches 'sometimes' around B, one in Fig. 4(c)'s window at B and small (confirmed),
    else refined. ``before``: the frequency and Fig. 4(c) under the rule before issue 21."""
    if any(k != "uphill" for k in kinds):
        return "refuted"
    ok_moving = all(f >= MOVING_UPHILL for f in moving)
    freq = sec.frequency_before if before else sec.frequency
    fig4c = sec.fig4c.get("kind_absolute") if before else sec.fig4c["kind"]
    small = before or sec.small is not False  # 'small' was not judged before issue 21
    return ("confirmed" if ok_moving and freq == "sometimes" and fig4c == "secondary"
            and small else "refined")


def _uphill_verdict_old(kinds, moving, secondaries) -> str:
    """The criterion before issue 12: a separate A > A_TOL component behind the front at
    some dx (with uphill and moving as above)."""
    if any(k != "uphill" for k in kinds):
        return "refuted"
    ok_moving = all(f >= MOVING_UPHILL for f in moving)
    return "confirmed" if ok_moving and max(secondaries) > 0 else "refined"


def _row_text(r: dict) -> str:
    if not r["avalanche"]:
        return f"{r['label']}: no avalanche"
    t = r.get("first_secondary_t")
    return (f"{r['label']}: {r['n_secondary']}/{r['n_stopped']}/{r['max_islands']}"
            + ("" if t is None else f" ({t:g})"))


def _track_kind(tr: dict) -> str:
    if tr["kind"] == "secondary":
        return "secondary avalanche"
    if tr["displacement"] > F.D_MOVE:
        return "ridge carried by the flow (it moves, but does not flow of its own)"
    return "stopped ridge"


def _fig4c_text(sec: SecondaryStats) -> str:
    f = sec.fig4c
    head = (f"Fig. 4(c)'s window x = {f['window'][0]:g}-{f['window'][1]:g} at t = {f['t']:g} "
            f"(B, dx = {sec.fig4c_dx:.3g}): ")
    if not f["tracks"]:
        return head + "no persistent ridge there. "
    parts = []
    for tr in f["tracks"]:
        parts.append(
            f"a {_track_kind(tr)}: a ridge seen from t = {tr['t_first']:g} (x = "
            f"{tr['x_first']:.1f}) to {tr['t_last']:g} (x = {tr['x_last']:.1f}, y = "
            f"{tr['y_mean']:.0f}), crest speed {tr['speed']:.2f} downhill, prominence up to "
            f"{tr['prominence_max']:.1f}, median A on it {tr['a_median']:.2f}"
            + ("" if "a_contrast" not in tr else
               f", {tr['a_contrast']:+.3f} against the flow around it")
            + f", bordering an island at rest on {tr['by_island_frames']} of its "
            f"{tr['n_frames']} frames")
    return head + "; ".join(parts) + ". "


def _secondary_note(m: UphillMeasurement) -> str:
    sec = m.secondary
    rows = list(sec.rows)
    dt = ", ".join(f"{d:g}" for d in sorted({r["frame_dt"] for r in rows}))
    return (f"Secondary avalanches ({sec.variant} variant; numerics.avalanche.fronts: a ridge "
            f"of h behind the main front, followed in frames every {dt}, that lasts >= "
            f"{F.N_PERSIST} frames, moves downhill by > {F.D_MOVE:g} and flows of its own: A on "
            f"it above the flow within {F.FLOW_RING:g} around it): runs with one "
            f"{sec.n_with_secondary} of {sec.n_runs} around B at dx = 1 ({sec.frequency}; "
            f"with a stopped or carried ridge {sec.n_with_stopped}, with an island at rest "
            f"{sec.n_with_islands}; no avalanche in {sec.n_no_avalanche}). "
            + _horizon_text(rows) + "Per run, secondary/stopped or carried/most islands (first "
            "secondary at t): " + "; ".join(_row_text(r) for r in rows) + ". " + _flows_text(sec)
            + _late_text(sec, m.boundary) + _before_text(sec) + _fig4c_text(sec)
            + _small_text(sec) + _speed_text(m))


def _horizon_text(rows: list[dict]) -> str:
    hs = [r["horizon"] for r in rows if r["dx"] == 1.0 and "horizon" in r]
    if not hs:
        return ""
    ts = [h["t"] for h in hs]
    ends = {"inflow": "at the inflow", "at rest": "with the zone at rest", "t_end": "at the cap"}
    how = ", ".join(f"{sum(h['reason'] == k for h in hs)} {v}" for k, v in ends.items()
                    if any(h["reason"] == k for h in hs))
    return (f"Each run is followed to its horizon (issue 21; verification.studies.secondary: "
            f"at least the paper's t = {SE.T_END:g}, then until the zone reaches the inflow, "
            f"the whole wake swept; at most t = {SE.T_MAX:g}): t = {min(ts):g} .. {max(ts):g}, "
            f"ended {how}. ")


def _late_text(sec: SecondaryStats, boundary: dict) -> str:
    """When the secondary avalanches start: against their run's primary front reaching the
    outflow, and the boundary check's first difference."""
    rs = [r for r in sec.rows if r.get("first_secondary_t") is not None]
    if not rs:
        return ""
    after = sum(r.get("outflow_t") is not None and r["first_secondary_t"] > r["outflow_t"]
                for r in rs)
    t_b = boundary.get("first_difference_t")
    return (f"Of the {len(rs)} runs with one, {after} form their first secondary avalanche "
            "after that run's primary front reached the outflow ("
            + ", ".join(f"{r['label']}: t = {r['first_secondary_t']:g} against "
                        + ("never" if r.get("outflow_t") is None else f"{r['outflow_t']:g}")
                        for r in rs) + ")"
            + ("" if t_b is None else f"; the 400 x 200 domain's edges differ from a twice "
               f"longer one's from t = {t_b:g} (boundary check below)") + ". ")


def _flows_text(sec: SecondaryStats) -> str:
    c = sec.flow_contrast
    if c is None:
        return ""
    return (f"'Flows' (judged against the surrounding flow since issue 21): the smallest median "
            f"A on a secondary ridge minus A around it is {c:.3f}. ")


def _before_text(sec: SecondaryStats) -> str:
    if not sec.before:
        return ""
    b = sec.before
    return (f"Under the rule before issue 21 (to t = {SE.T_END:g}, a ridge flows when A > "
            f"{F.A_TOL:g} on it): {b['n_with_secondary']} of {b['n_runs']} runs "
            f"({sec.frequency_before}), Fig. 4(c) {sec.fig4c.get('kind_absolute')}. ")


def _small_text(sec: SecondaryStats) -> str:
    top = sec.largest_secondary
    if top is None:
        return "'Small': no secondary ridge to measure. "
    r, label, t0, t_out = top
    late = ("" if t_out is None or not t0 > t_out else
            f"; it starts at t = {t0:g}, after that run's primary front reached the outflow "
            f"(t = {t_out:g}): its frames hold no primary front to compare with")
    return (f"'Small' (judged since issue 21; before, not judged): the highest secondary ridge "
            f"({label}) stands {r:.2f} of the primary's thickening over the same frames "
            f"(criterion < {SMALL_RATIO:g}): {'small' if sec.small else 'NOT small'}{late}. ")


def _speed_text(m: UphillMeasurement) -> str:
    if not m.runs or m.runs[0].get("lower_speed_late") is None:
        return ""
    return (f"(The main front's lower edge moves at {m.runs[0]['lower_speed_late']:.2f} late "
            f"at dx = {m.runs[0]['dx']:g}.) ")


def _same_type_text(kinds) -> str:
    return (f"{kinds[0]} at every dx" if len(set(kinds)) == 1
            else f"changes with dx: {list(kinds)}")


def _uphill_holds(m: UphillMeasurement) -> str:
    """Where the refined statement holds: the parts that do, and the secondary avalanches'
    frequency, start and Fig. 4(c)."""
    sec = m.secondary
    ok = [p for p, good in (("uphill", all(k == "uphill" for k in m.kinds)),
                            ("the whole zone moving",
                             all(f >= MOVING_UPHILL for f in m.moving_fractions))) if good]
    starts = [r["first_secondary_t"] for r in sec.rows if r.get("first_secondary_t")]
    when = f", first at t = {min(starts):g}" if starts else ""
    trs = sec.fig4c["tracks"]
    fig = _track_kind(trs[0]) if len(trs) == 1 else sec.fig4c["kind"]
    return (" and ".join(ok) + f" at every dx; secondary avalanches flowing of their own in "
            f"{sec.n_with_secondary} of {sec.n_runs} runs around B ({sec.frequency}{when}); "
            f"Fig. 4(c)'s window: {fig}")


def judge_uphill(m: UphillMeasurement) -> Outcome:
    """Judge the uphill type, the moving zone and the secondary-avalanche statistics.

    Uphill type and moving zone at every dx, and the statistics of :class:`SecondaryStats`
    (``SOMETIMES_MIN``, Fig. 4(c), ``SMALL_RATIO``). A secondary avalanche is a ridge of h
    behind the main front that moves downhill on its own (:mod:`numerics.avalanche.fronts`),
    counted over triggers and parameters around B; the verdicts under the earlier criteria
    are stated in the note.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    sec = m.secondary
    verdict = _uphill_verdict(m.kinds, m.moving_fractions, sec)
    v5 = _uphill_verdict(m.kinds_5cells, m.moving_fractions, sec)
    v_old = _uphill_verdict_old(m.kinds, m.moving_fractions, m.secondaries)
    v_before = _uphill_verdict(m.kinds, m.moving_fractions, sec, before=True) if sec.before \
        else None
    note = (f"dx = {_fmt(m.dxs, '.3g')}: types {list(m.kinds)}; the upper edge goes from "
            f"{m.upper_edge_start:.1f} to {m.upper_edge_end:.1f} at t = {m.t_end:g} (trigger "
            f"x_t = {m.x_trigger:g}), uphill speed {-m.upper_speed_late:.2f} late. "
            + _spread_note(m.spreads, m.spread_box)
            + f"Moving fraction {_fmt(m.moving_fractions, '.3f')} (criterion >= "
            f"{MOVING_UPHILL:g}). " + _secondary_note(m))
    why = {"never": "No run around B shows a secondary avalanche: the paper's remark is not "
                    "reproduced",
           "always": "Every run around B shows one: in the model they are the rule there, "
                     "not 'sometimes'",
           "sometimes": "Some runs around B show one, others not, as 'sometimes'"}
    note += why[sec.frequency] + ("" if sec.at_fig4c else
                                  "; point B's run shows none in Fig. 4(c)'s window") + ". "
    note += (f"Verdict {verdict}"
             + ("" if v_before is None else f" (before issue 21, to t = {SE.T_END:g} with "
                f"'flows' = A > {F.A_TOL:g}: {v_before})")
             + "; with the 5-cell margin fixed before the runs "
             f"({_fmt(m.margins_5cells, '.3g')}, types {list(m.kinds_5cells)}) {v5}. "
             f"Under the old secondary criterion (separate A > {R.A_TOL} components behind the "
             f"front: max {list(m.secondaries)} over t <= {m.t_end:g}; islands at rest up to "
             f"{list(m.islands)}, area {m.island_area_end:.0f} at t = {m.t_end:g} at the finest "
             f"dx) {v_old}. error / tolerance: 1 - the smallest moving fraction / 1 - "
             f"{MOVING_UPHILL:g}. ")
    note += ("Resolution: the type (" + _same_type_text(m.kinds) + "), "
             + convergence_text("the moving fraction", m.dxs, m.moving_fractions)
             + f"; the secondary-avalanche statistics are counted at dx = 1 and Fig. 4(c)'s "
             f"window read at dx = {m.secondary.fig4c_dx:.3g} (not refined). ")
    note += _boundary_note(m.boundary, m.outflow_t)
    return Outcome(verdict, expected="uphill motion, whole zone moving, secondary avalanches "
                                     "sometimes (in some runs around B, and in Fig. 4c)",
                   holds=_uphill_holds(m) if verdict == "refined" else "",
                   measured={"types": list(m.kinds), "moving_fraction": list(m.moving_fractions),
                             "secondary_frequency": sec.frequency,
                             "runs_with_secondary": [sec.n_with_secondary, sec.n_runs],
                             "fig4c": sec.fig4c["kind"], "verdict_5cells": v5,
                             "verdict_old_criterion": v_old,
                             "verdict_before_issue21": v_before,
                             "max_secondary_old": list(m.secondaries)},
                   error=1.0 - min(m.moving_fractions), tolerance=1.0 - MOVING_UPHILL,
                   note=note,
                   evidence={"runs": list(m.runs), "boundary": m.boundary,
                             "spreading": [{**asdict(s), "margin": s.margin,
                                            "resolution_error": s.resolution_error}
                                           for s in m.spreads],
                             "spreading_box": m.spread_box,
                             "secondary": asdict(sec),
                             "verdicts": {"measured": verdict, "5 cells": v5,
                                          "old secondary criterion": v_old,
                                          "before issue 21": v_before}},
                   variant=sec.variant)


@claim("avalanche-uphill", "Fig. 4, point B",
       "For larger delta or thicker layers (alpha=0.05, beta=0.25, delta=1.07, h0=5.5) the "
       "avalanche also propagates uphill, the whole zone is in motion, and small secondary "
       "avalanches can appear in the wake.", "simulation")
def check_uphill() -> Outcome:
    """Check the claim ``avalanche-uphill``: judge what is measured.

    The judge is :func:`judge_uphill`, the measurement :func:`measure_uphill`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_uphill(measure_uphill())


_FS = "tests/test_falsify_secondary.py::"
falsifiers("avalanche-uphill", {
    _FS + "test_uphill_secondary_sometimes_confirmed": "confirmed",
    _FS + "test_uphill_secondary_never_refined": "refined",
    _FS + "test_uphill_secondary_always_refined": "refined",
    _FS + "test_uphill_secondary_not_at_fig4c_refined": "refined",
    _FS + "test_uphill_fig4c_ridge_carried_by_the_flow_refined": "refined",
    _FS + "test_uphill_secondary_as_high_as_the_primary_refined": "refined",
    _FS + "test_uphill_zone_partly_at_rest_refined": "refined",
    _FS + "test_uphill_downhill_only_refuted": "refuted",
})


# --------------------------------------------------------------------------- front-thickening
@dataclass(frozen=True)
class PointFront:
    """``max h - h0`` at one point's paper runs (dx = ``PAPER_DXS``).

    Attributes:
        point: "A" or "B".
        h0: the point's layer depth.
        dxs: the grid spacings, coarsest first.
        thickness: ``max h - h0`` when the front has run ``TRAVEL``, per dx.
        min_after: the smallest ``max h - h0`` at t >= ``FRONT_FROM_T`` while the front is
            inside, per dx.
        gap: the thickest place's distance behind the lower edge, per dx.
        length: the avalanche length then, per dx.
        travel_t: when the front has run ``TRAVEL``, at the finest dx.
        fixed: ``max h - h0`` at the fixed time ``t_fixed``, per dx (version 2).
        t_fixed: that time.
    """

    point: str
    h0: float
    dxs: tuple[float, ...]
    thickness: tuple[float | None, ...]       # when the front has run TRAVEL
    min_after: tuple[float | None, ...]       # smallest at t >= FRONT_FROM_T while inside
    gap: tuple[float | None, ...]             # thickest place behind the lower edge
    length: tuple[float | None, ...]          # avalanche length then
    travel_t: float | None                    # finest dx
    fixed: tuple[float | None, ...] = ()      # max h - h0 at t = t_fixed (version 2)
    t_fixed: float | None = None

    @property
    def resolution_error(self) -> float | None:
        """Version 1: ``|T(finest) - T(next)| / (r^FRONT_ORDER - 1)`` of the travel reading."""
        a, b = self.thickness[-2], self.thickness[-1]
        if a is None or b is None:
            return None
        return abs(b - a) / ((self.dxs[-2] / self.dxs[-1]) ** FRONT_ORDER - 1.0)

    @property
    def fixed_error(self) -> float | None:
        """Version 2: the error of the fixed-time value at the finest dx -- the observed-order
        extrapolation's step (order >= ORDER_MIN), or the spread of values flat within
        FLAT_REL; None where neither holds (not resolved)."""
        if len(self.fixed) != len(self.dxs):
            return None
        return convergence(self.dxs, self.fixed).error


@dataclass(frozen=True)
class FrontMeasurement:
    """The front heights at points A and B.

    Attributes:
        points: a :class:`PointFront` per point.
        runs: the per-run measurements, by point.
    """

    points: tuple[PointFront, ...]
    runs: dict = field(default_factory=dict)


def measure_front_thickening() -> FrontMeasurement:
    """Read ``max h - h0`` from the paper runs of points A and B.

    Returns:
        The :class:`FrontMeasurement`.

    Raises:
        RuntimeError: the front never ran ``TRAVEL`` at some dx.
    """
    pts, runs = [], {}
    for pt in ("A", "B"):
        ms = [measure(r) for r in paper_runs(pt)]
        runs[pt] = ms
        if any(m["front_thickness_travel"] is None for m in ms):
            raise RuntimeError(f"point {pt}: the front never ran {TRAVEL:g} downhill at some dx: "
                               "no thickening to measure there")
        t_fix = T_FIX[pt]
        fixed = tuple(diagnostic_at(r, "front_thickness", t_fix) for r in paper_runs(pt))
        pts.append(PointFront(pt, point_params(pt).h0, tuple(m["dx"] for m in ms),
                              tuple(m["front_thickness_travel"] for m in ms),
                              tuple(m["front_thickness_min_after_10"] for m in ms),
                              tuple(m["front_gap_travel"] for m in ms),
                              tuple(m["length_travel"] for m in ms), ms[-1]["psi_travel_t"],
                              fixed, t_fix))
    return FrontMeasurement(tuple(pts), runs)


def _front_facts(p: PointFront) -> dict:
    err, fine = p.fixed_error, (p.fixed[-1] if p.fixed else None)
    at_front = all(g is not None and n is not None and g <= FRONT_PLACE * n
                   for g, n in zip(p.gap, p.length, strict=True))
    persistent = all(v is not None and v > 0 for v in p.min_after)
    err1, fine1 = p.resolution_error, p.thickness[-1]
    return {"significant": err is not None and fine is not None and fine > err,
            "resolved": err is not None, "at_front": at_front, "persistent": persistent,
            "error": err, "thickness": fine,
            "version_1": {"significant": err1 is not None and fine1 is not None
                          and fine1 > err1, "error": err1, "thickness": fine1}}


def _front_verdict(holds: dict, absent: dict) -> str:
    if all(holds.values()):
        return "confirmed"
    return "refuted" if all(absent.values()) else "refined"


def judge_front_thickening(m: FrontMeasurement) -> Outcome:
    """Judge the thickening at the front at both points (criteria version 2).

    Confirmed if at each point the height at the fixed time exceeds its resolution error,
    the thickest place lies at the front and the thickening persists; refuted if it persists
    at neither point; else refined.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    facts = {p.point: _front_facts(p) for p in m.points}
    holds = {k: f["significant"] and f["at_front"] and f["persistent"]
             for k, f in facts.items()}
    absent = {k: not f["persistent"] for k, f in facts.items()}
    verdict = _front_verdict(holds, absent)
    old = _front_verdict({k: f["version_1"]["significant"] and f["at_front"]
                          and f["persistent"] for k, f in facts.items()}, absent)
    parts = []
    for p in m.points:
        f = facts[p.point]
        res = (f"resolution error {f['error']:.3g} (observed order)" if f["resolved"] else
               f"not resolved (no order >= {ORDER_MIN:g}, not flat within {FLAT_REL:.1%})")
        parts.append(
            f"point {p.point} (h0 = {p.h0:g}): at t = {p.t_fixed:g} max h - h0 = "
            f"{_fmt(p.fixed)} at dx = {_fmt(p.dxs, '.3g')}, {res}; when the front has run "
            f"{TRAVEL:g} (t = {p.travel_t} at the finest dx, a later time at the coarser "
            f"dx: the front position does not converge) {_fmt(p.thickness)}, its place "
            f"{_fmt(p.gap, '.1f')} behind the lower edge of the active set (avalanche length "
            f"{_fmt(p.length, '.0f')}; criterion <= {FRONT_PLACE:g} of it: {f['at_front']}); "
            f"smallest max h - h0 at t >= {FRONT_FROM_T:g} while the front is inside "
            f"{_fmt(p.min_after)} -- thickening at the front "
            f"{'shown' if holds[p.point] else 'not shown'}")
    note = "; ".join(parts) + (
        ". The pile-up is a shock of h_t + alpha (h^3 A)_x = 0 (its 1D height converges in "
        "neither the A-h nor the depth model: avalanche-resolution). Criteria version 2 "
        "(issue 20): the height at a fixed time with its observed-order error; under "
        f"version 1 (the travel reading, Richardson at an assumed order {FRONT_ORDER:g}) the "
        f"verdict is {old}. error / tolerance: the resolution error of max h - h0 / max h - "
        f"h0 at dx = {m.points[0].dxs[-1]:.3g} (version 2), at the point where their ratio "
        "is largest.")

    def ratio(k: str) -> float:
        f = facts[k]
        if f["error"] is None or f["thickness"] is None or f["thickness"] <= 0:
            return math.inf
        return f["error"] / f["thickness"]

    worst = max(facts, key=ratio)
    err, tol = facts[worst]["error"], facts[worst]["thickness"]
    return Outcome(verdict, expected="max h > h0 at the front",
                   measured={p.point: p.fixed[-1] if p.fixed else None for p in m.points},
                   error=err, tolerance=tol, note=note,
                   evidence={"facts": facts, "version_1_verdict": old, **{
                       p.point: {"thickness": {"values": list(p.thickness),
                                               "dx": list(p.dxs),
                                               "resolution_error": p.resolution_error,
                                               "fixed": list(p.fixed), "t_fixed": p.t_fixed,
                                               "fixed_error": p.fixed_error},
                                 "runs": m.runs.get(p.point, [])} for p in m.points}})


@claim("front-thickening", "text before Fig. 3",
       "At the front of the avalanche the layer depth is increased with respect to h0.",
       "simulation")
def check_front_thickening() -> Outcome:
    """Check the claim ``front-thickening``: judge what is measured.

    The judge is :func:`judge_front_thickening`, the measurement :func:`measure_front_thickening`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_front_thickening(measure_front_thickening())


falsifiers("front-thickening", {
    _F + "test_front_today_both_points_confirmed": "confirmed",
    _F + "test_front_one_point_below_resolution_refined": "refined",
    _F + "test_front_height_that_does_not_converge_refined": "refined",
    _F + "test_front_thickest_behind_the_front_refined": "refined",
    _F + "test_front_no_thickening_refuted": "refuted",
})


# --------------------------------------------------------------------------- sweeps
# (the sweep runs and their rows: verification.studies.specs.sweep)


def delta_band(h0: float) -> tuple[float, float]:
    """The delta0 range where h0 lies in the bistable band.

    ``h_s(delta_lo) = h0`` and ``h_c(delta_hi) = h0`` (``h_s`` and ``h_c`` both fall with
    delta0 on (1, 2)); :func:`verification.studies.opening_angle.delta_band`.

    Args:
        h0: the layer depth.

    Returns:
        (``delta_lo``, ``delta_hi``).
    """
    return OA.delta_band(h0)


def _types_text(rows: list[dict], key: str) -> str:
    """'kind at key values' for each type, in the order of the key."""
    by: dict[str, list[str]] = {}
    for r in sorted(rows, key=lambda r: (r[key], r["trigger_width"])):
        w = r["trigger_width"]
        tag = f"{r[key]:g}" + ("" if w == 5.0 else f" (w = {w:g})")
        by.setdefault(r["kind"], []).append(tag)
    return "; ".join(f"{k}: {', '.join(v)}" for k, v in by.items())


# --------------------------------------------------------------------------- opening-angle
_G = "tests/test_falsify_opening_angle.py::"


@dataclass(frozen=True)
class OpeningAngleMeasurement:
    """The settled growth angle on the long domain (:mod:`verification.studies.opening_angle`).

    Attributes:
        h0_line: per delta0 of the h0 = 3 line, the reading (``OA.Reading.as_dict()``).
        band_line: the same on the band line (h0 at ``Q_BAND`` in the band).
        triggers: the same for point A's triggers.
        resolution: dx, psi (growth), psi_fit and the resolution error.
        band: the delta0 band at h0 = 3 (theory).
        variant: "quick" or "full".
        domain: the long domain's size.
        q_band: the band position of the band line.
        old: the earlier reading (400 x 200, fitted psi when the front has run ``TRAVEL``)
            with its verdict.
        wall_s: the study's wall time, in seconds.
    """

    h0_line: tuple[dict, ...]     # OA.Reading.as_dict() per delta0
    band_line: tuple[dict, ...]
    triggers: tuple[dict, ...]
    resolution: dict              # dx, psi (growth), psi_fit, error
    band: tuple[float, float]     # delta0 band at h0 = 3 (theory)
    variant: str = "quick"
    domain: tuple[float, float] = (0.0, 0.0)
    q_band: float = OA.Q_BAND
    old: dict = field(default_factory=dict)  # the old criterion's verdict on the old data
    wall_s: float = 0.0


def _old_opening_angle() -> dict:
    """The version-1 criterion on its data (the 400 x 200 delta0 sweep, fitted psi when the
    front has run TRAVEL; straight-edged traces, >= N_PSI_MIN, monotone, every step beyond
    psi's resolution error, coverage >= PSI_COVERAGE_MIN)."""
    rows = [r for r in sweep("delta") if r["kind"] == "triangular"
            and r["psi_travel_deg"] is not None]
    pts: dict[float, float] = {}
    for r in sorted(rows, key=lambda r: (r["delta0"], r["trigger_width"] != 5.0)):
        if is_straight(r["psi_travel_deg"], r["psi_travel_curvature_deg"]):
            pts.setdefault(r["delta0"], r["psi_travel_deg"])
    psi_dx = [m["psi_travel_deg"] for m in (measure(r) for r in paper_runs("A"))]
    err = abs(psi_dx[0] - psi_dx[-1])
    psis = [pts[d] for d in sorted(pts)]
    steps = [b - a for a, b in zip(psis, psis[1:], strict=False)]
    mono = bool(steps) and (all(s > 0 for s in steps) or all(s < 0 for s in steps))
    n_tri = len({r["delta0"] for r in rows})
    if not pts or (len(psis) >= 2 and max(psis) - min(psis) <= err):
        verdict = "refuted"
    elif len(psis) >= N_PSI_MIN and mono and all(abs(s) > err for s in steps) \
            and len(psis) / n_tri >= PSI_COVERAGE_MIN:
        verdict = "confirmed"
    else:
        verdict = "refined"
    return {"verdict": verdict, "delta0": sorted(pts), "psi_deg": psis, "error": err,
            "n_triangular": n_tri}


def measure_opening_angle() -> OpeningAngleMeasurement:
    """Run (or read) the opening-angle study and the earlier sweep's verdict.

    Returns:
        The :class:`OpeningAngleMeasurement`.
    """
    pool.prefetch(OA.study, partial(sweep, "delta"), partial(paper_runs, "A"))
    st = OA.study()
    res = st.resolution
    return OpeningAngleMeasurement(
        tuple(r.as_dict() for r in st.h0_line), tuple(r.as_dict() for r in st.band_line),
        tuple(r.as_dict() for r in st.triggers),
        {"dx": list(res.dxs), "psi": list(res.psi), "psi_fit": list(res.psi_fit),
         "error": res.error, "fit_error": res.fit_error,
         "travel": list(OA.RESOLUTION_TRAVEL)},
        st.band_h0, st.variant, st.domain, OA.Q_BAND, _old_opening_angle(), st.wall_s)


def _settled(rows, band: tuple[float, float] | None = None) -> list[dict]:
    """The settled triangular readings (inside the delta0 band, if given), by delta0."""
    return sorted((r for r in rows if r["kind"] == "triangular" and r["settled"]
                   and (band is None or band[0] < r["delta0"] < band[1])),
                  key=lambda r: r["delta0"])


def _line_dependence(rows: list[dict], x_lo: float) -> dict:
    """Laws and the resolved / monotone / flat tests over settled readings (criteria above)."""
    x = np.array([r["delta0"] for r in rows], dtype=float)
    y = np.array([r["psi_deg"] for r in rows], dtype=float)
    e = np.array([r["psi_error"] for r in rows], dtype=float)
    laws = OA.fit_laws(x, y, e, x_lo) if x.size else {"n": 0}
    lin, const = laws.get("linear"), laws.get("constant")
    flat = bool(const and const["within_errors"] and np.ptp(y) <= e.max())
    sign = 0 if lin is None else (1 if lin["b"] > 0 else -1)
    steps = np.diff(y)
    back = [float(s) for s, a, b in zip(steps, e, e[1:], strict=False)
            if sign and s * sign < 0 and abs(s) > math.hypot(a, b)]
    resolved = bool(lin and abs(lin["b"]) > SLOPE_SIGMAS * lin["b_se"] and not flat
                    and np.ptp(y) > e.max())
    return {"n": int(x.size), "delta0": x.tolist(), "psi_deg": y.tolist(),
            "psi_error": e.tolist(), "laws": laws, "flat": flat, "resolved": resolved,
            "monotone": not back, "against_trend": back, "sign": sign,
            "range": float(np.ptp(y)) if y.size else None,
            "max_error": float(e.max()) if e.size else None}


def _law_text(dep: dict, name: str) -> str:
    laws = dep["laws"]
    if dep["n"] < 3:
        return f"{name}: {dep['n']} settled delta0, no law fitted. "
    out = [f"{name}: "]
    lin = laws["linear"]
    out.append(f"linear psi = {lin['a']:.1f} ({lin['a_se']:.1f}) + {lin['b']:.1f} "
               f"({lin['b_se']:.1f}) delta0 deg, chi2 = {lin['chi2']:.1f} / {lin['dof']} "
               f"(p = {lin['p']:.2g}, {'within' if lin['within_errors'] else 'not within'} "
               "errors)")
    pw = laws.get("power", {})
    if "c" in pw:
        out.append(f"; power psi = {pw['c']:.1f} ({pw['c_se']:.1f}) (delta0 - "
                   f"{pw['x_lo']:.4g})^{pw['p_exp']:.2f} ({pw['p_exp_se']:.2f}), chi2 = "
                   f"{pw['chi2']:.1f} / {pw['dof']} (p = {pw['p']:.2g}, "
                   f"{'within' if pw['within_errors'] else 'not within'} errors)")
    c = laws["constant"]
    out.append(f"; constant {c['value']:.1f} (p = {c['p']:.2g}). ")
    return "".join(out)


def _reading_text(r: dict, by_trigger: bool = False) -> str:
    tag = f"(a0 {r['a0']:g}, w {r['width']:g})" if by_trigger else f"{r['delta0']:g}"
    if r["kind"] != "triangular":
        return f"{tag}: {r['kind']}"
    if r["psi_deg"] is None:
        return f"{tag}: no window (travel {r['travel_max']:.0f})"
    prev = "n/a" if r["psi_prev_deg"] is None else f"{r['psi_prev_deg']:.1f}"
    return (f"{tag}: {r['psi_deg']:.1f} +- {r['psi_error']:.1f} (previous window {prev}, "
            f"{'settled' if r['settled'] else 'not settled'}; travel {r['travel_max']:.0f}; "
            f"fitted {_fmt([r['psi_fit_last']], '.1f')[1:-1]}; front "
            f"{_fmt([r.get('thickness_last')], '.1f')[1:-1]} above h0, speed "
            f"{_fmt([r.get('speed_last')], '.2f')[1:-1]}; active-set width angle "
            f"{_fmt([r.get('psi_active_deg')], '.1f')[1:-1]}"
            f"{'' if r.get('psi_active_settled') else ' not settled'})")


def judge_opening_angle(m: OpeningAngleMeasurement) -> Outcome:
    """Judge psi(delta0): settled, trigger-independent, resolved and monotone.

    Confirmed if psi settles at >= ``N_PSI_SETTLED_MIN`` delta0 on >= ``PSI_SETTLED_COVERAGE``
    of the triangular delta0 of the h0 line, >= ``N_TRIGGERS_MIN`` triggers settle and agree,
    and the dependence is resolved (``SLOPE_SIGMAS``), monotone and not opposite on the band
    line; refuted if no psi settles or a constant fits within errors; else refined.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    d_lo, d_hi = m.band
    tri = [r for r in m.h0_line if r["kind"] == "triangular" and d_lo < r["delta0"] < d_hi]
    st = _settled(m.h0_line, m.band)
    cover = len(st) / len(tri) if tri else 0.0
    dep = _line_dependence(st, d_lo)
    band_dep = _line_dependence(_settled(m.band_line), 1.0)
    trig = OA.trigger_agreement(list(m.triggers))
    trig_ok = trig["agree"] and trig["n_settled"] >= N_TRIGGERS_MIN
    contradicts = band_dep["resolved"] and dep["sign"] and band_dep["sign"] != dep["sign"]
    if not st or dep["flat"]:
        verdict = "refuted"
    elif (len(st) >= N_PSI_SETTLED_MIN and cover >= PSI_SETTLED_COVERAGE and trig_ok
          and dep["resolved"] and dep["monotone"] and not contradicts):
        verdict = "confirmed"
    else:
        verdict = "refined"
    why = [k for k, ok in (("fewer than 3 settled delta0", len(st) >= N_PSI_SETTLED_MIN),
                           (f"settled on {cover:.0%} of the triangular delta0",
                            cover >= PSI_SETTLED_COVERAGE),
                           ("triggers disagree or too few settle", trig_ok),
                           ("dependence not resolved", dep["resolved"]),
                           ("not monotone", dep["monotone"]),
                           ("the band line's trend is opposite", not contradicts)) if not ok]
    trend = {1: "grows", -1: "falls", 0: "-"}[dep["sign"]]
    res = m.resolution
    note = (f"Variant {m.variant}: {m.domain[0]:g} x {m.domain[1]:g} at dx = {OA.DX:g}, "
            f"trigger {OA.TRIGGER_X:g} from the inflow, alpha = {ALPHA:g}, beta = {BETA:g}; psi "
            f"= 2 atan(W'/2), W the trace's width against the front's travel, fitted over "
            f"windows of {OA.WINDOW:g} of travel; settled = the last two windows differ by less "
            f"than hypot(resolution error, fit errors). Resolution error {res['error']:.2f} deg "
            f"(point A, 400 x 200, travel {res['travel'][0]:g}-{res['travel'][1]:g}: "
            f"{_fmt(res['psi'], '.2f')} at dx = {_fmt(res['dx'], '.3g')}: |psi(1) - psi(1/3)|;"
            f" {convergence_text('psi', res['dx'], res['psi'])}). "
            f"h0 = {H0_SWEEP:g} (band {d_lo:.4g} < delta0 < {d_hi:.4g}): "
            + "; ".join(_reading_text(r) for r in m.h0_line) + ". "
            f"Band line q = {m.q_band:g}: "
            + "; ".join(f"{_reading_text(r)} [h0 {r['h0']:.3g}]" for r in m.band_line) + ". "
            "Triggers at A: " + "; ".join(_reading_text(r, True) for r in m.triggers)
            + (f" (largest pairwise difference {trig['worst_ratio']:.2f} of the combined "
               "error)" if trig["worst_ratio"] is not None else "") + ". "
            f"Settled on the h0 line at {len(st)} of {len(tri)} triangular delta0 in the band "
            f"({cover:.0%}); there psi {trend} with delta0 (range "
            f"{_fmt([dep['range']], '.1f')[1:-1]} deg). "
            + _law_text(dep, "h0 line") + _law_text(band_dep, "band line")
            + (f"Not confirmed: {', '.join(why)}. " if verdict != "confirmed" else "")
            + f"Criteria: settled psi at >= {N_PSI_SETTLED_MIN} delta0 on >= "
            f"{PSI_SETTLED_COVERAGE:.0%} of the triangular delta0 of the h0 line, >= "
            f"{N_TRIGGERS_MIN} triggers settled and agreeing, a slope beyond {SLOPE_SIGMAS:g} "
            "standard errors, monotone, the band line not opposite: confirmed; no settled psi "
            "or psi constant within errors: refuted; else refined. The old criterion (issue 9: "
            f"fitted psi on 400 x 200 when the front has run {TRAVEL:g}) on its data gives "
            f"{m.old.get('verdict', 'n/a')} (straight-edged at delta0 "
            f"{_fmt(m.old.get('delta0', []), 'g')}: psi {_fmt(m.old.get('psi_deg', []), '.1f')}"
            f", error {m.old.get('error', math.nan):.2f}). The quick delta0 lists were moved "
            "after the runs had been seen (e3559b9: h0 line "
            f"{OA.QUICK_LISTS_BEFORE_E3559B9['h0']}, band line "
            f"{OA.QUICK_LISTS_BEFORE_E3559B9['band']} before); under the old lists the quick "
            f"verdict is {OA.QUICK_LISTS_BEFORE_E3559B9['verdict']}. error / tolerance: the "
            "largest error of a settled psi / psi's range over the h0 line.")
    holds = (f"psi settles at {len(st)} of {len(tri)} triangular delta0 of h0 = {H0_SWEEP:g}; "
             f"not shown as a resolved monotone law over the triangular range"
             if verdict == "refined" else "")
    return Outcome(verdict, holds=holds,
                   expected="psi(delta) of the inset (values not given): a resolved, "
                   "monotone dependence over the triangular range",
                   measured={"delta0": dep["delta0"], "psi_deg": dep["psi_deg"]},
                   error=dep["max_error"], tolerance=dep["range"], note=note,
                   evidence={"h0_line": list(m.h0_line), "band_line": list(m.band_line),
                             "triggers": list(m.triggers), "trigger_agreement": trig,
                             "resolution": res, "dependence": dep,
                             "band_dependence": band_dep, "coverage": cover,
                             "old_criterion": m.old, "variant": m.variant,
                             "wall_s": m.wall_s}, variant=m.variant)


@claim("opening-angle", "Fig. 2 inset",
       "The opening angle psi of the triangular trace depends on delta as in the inset of "
       "Fig. 2 (alpha=0.15, beta=0.25).", "simulation")
def check_opening_angle() -> Outcome:
    """Check the claim ``opening-angle``: judge what is measured.

    The judge is :func:`judge_opening_angle`, the measurement :func:`measure_opening_angle`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_opening_angle(measure_opening_angle())


falsifiers("opening-angle", {
    _G + "test_settled_resolved_increasing_confirmed": "confirmed",
    _G + "test_not_settled_anywhere_refuted": "refuted",
    _G + "test_constant_within_error_refuted": "refuted",
    _G + "test_triggers_disagree_refined": "refined",
    _G + "test_settled_on_too_few_refined": "refined",
    _G + "test_not_monotone_refined": "refined",
    _G + "test_band_line_opposite_refined": "refined",
})


# --------------------------------------------------------------------------- type transition
# Judged on the type map (verification.studies.type_map; issue 12). Criteria written after
# the quick map (8 x 6 points at alpha = 0.15) had been seen and before the full map ran:
# the map is cut into lines -- columns (h0 grows at fixed alpha, delta0: "thicker layers")
# and rows (delta0 grows at fixed alpha, h0: "larger delta") -- and on each line with an
# avalanche the claim predicts an order: (i) the avalanche nearest h_s (lowest band position
# q = (h0 - h_s)/(h_c - h_s)) is triangular where the line has an avalanche inside the band
# (q < 1), (ii) no triangular avalanche lies further up the band than an uphill one, and
# (iii) a line that reaches past h_c (a point at q >= 1) has an uphill avalanche.
# Before issue 12 the claim was judged on three line sweeps with (i), (ii) and "uphill in
# every sweep"; that old criterion, applied to the map's lines, is stated in the note.
# Resolution: a confirmed map becomes refined if a spot check at the finer dx changes a type.


@dataclass(frozen=True)
class TransitionMeasurement:
    """The type map's lines, its boundary, the spot checks at a finer dx and which map it was.

    Attributes:
        lines: the map's lines (:class:`verification.studies.type_map.Line`).
        boundary: the triangular-uphill boundary
            (:class:`verification.studies.type_map.Boundary`).
        spots: the spot checks at a finer dx.
        preset: the map's preset name.
        dx: the map's grid spacing.
        whole_layer: per alpha, the number of points with the whole layer in motion.
    """

    lines: tuple  # of type_map.Line
    boundary: tuple = ()  # of type_map.Boundary
    spots: dict = field(default_factory=dict)
    preset: str = ""
    dx: float = 1.0
    whole_layer: dict = field(default_factory=dict)  # alpha -> points with all in motion


def measure_type_transition() -> TransitionMeasurement:
    """Load the type map of the current preset and its spot checks.

    Returns:
        The :class:`TransitionMeasurement`.
    """
    name = TM.preset()
    pool.prefetch(partial(TM.load, name),
                  partial(TM.spot_checks, "full" if name == TM.FULL else "quick"))
    ds = TM.load(name)
    spots = TM.spot_checks("full" if name == TM.FULL else "quick")  # as thorough as the map
    dx = float(json.loads(ds.attrs["base"])["dx"])
    whole = {float(a): int(n) for a, n in zip(ds.alpha.values, TM.whole_layer(ds).sum(axis=(1, 2)),
                                              strict=True)}
    return TransitionMeasurement(tuple(TM.lines(ds)), tuple(TM.boundary(ds)), spots, name, dx,
                                 whole)


def _line_facts(ln) -> dict:
    """(i)-(iii) of the section's criteria on one line."""
    pts = sorted(zip(ln.q, ln.types, ln.values, strict=True))
    live = [(q, t) for q, t, _ in pts if t != "none"]
    inside = [(q, t) for q, t in live if q < 1]
    tri = [q for q, t in live if t == "triangular"]
    up = [q for q, t in live if t == "uphill"]
    reaches = any(q >= 1 for q, _, _ in pts)
    nearest = inside[0][1] if inside else None
    ordered = not (tri and up) or max(tri) < min(up)
    return {"line": ln.label, "axis": ln.axis, "live": bool(live),
            "q_lowest_live": live[0][0] if live else None,
            "nearest_h_s": nearest, "ordered": ordered,
            "order_ok": bool(live) and nearest in (None, "triangular") and ordered,
            "reaches_h_c": reaches, "uphill": bool(up),
            "uphill_ok": (not reaches) or bool(up),
            "types": " ".join(f"{v:g}:{t[0]}" for _, t, v in sorted(
                zip(ln.q, ln.types, ln.values, strict=True), key=lambda r: r[2]))}


def _transition_verdict(facts: list[dict]) -> tuple[str, str]:
    """(verdict, verdict under the criterion before issue 12: uphill on every live line)."""
    live = [f for f in facts if f["live"]]
    if not live or not any(f["uphill"] for f in live):
        return "refuted", "refuted"
    n_ok = sum(f["order_ok"] for f in live)
    if n_ok <= ORDER_MAJORITY * len(live):
        verdict = "refuted"
    elif n_ok == len(live) and all(f["uphill_ok"] for f in live):
        verdict = "confirmed"
    else:
        verdict = "refined"
    old = ("refuted" if n_ok < len(live) else
           "confirmed" if all(f["uphill"] for f in live) else "refined")
    return verdict, old


def _boundary_text(bs) -> str:
    by: dict[float, list[str]] = {}
    for b in bs:
        by.setdefault(b.alpha, []).append(f"{b.delta0:g}: {b.h0:.2f}+-{b.uncertainty:.2f}"
                                          f" (q {b.q:.2f})")
    return "; ".join(f"alpha {a:g}: " + ", ".join(v) for a, v in sorted(by.items()))


def _spots_text(sp: dict) -> str:
    if not sp.get("rows"):
        return "no spot checks"
    rows = sp["rows"]

    def worst(k):
        ds = [r[f"d_{k}"] for r in rows if r[f"d_{k}"] is not None]
        return f"{max(ds):.3g}" if ds else "n/a"

    tri = [r for r in rows if r["type_dx1"] == "triangular" and r["same_type"]
           and r["d_psi_travel_deg"] is not None]
    psi = (f"psi (triangular points, a wedge) {max(r['d_psi_travel_deg'] for r in tri):.3g} deg, "
           if tri else "")
    return (f"{len(rows)} map points run again at dx = {sp['dx_fine']:.3g}: types "
            + ", ".join(f"({r['alpha']:g}, {r['delta0']:g}, {r['h0']:g}) {r['type_dx1']}"
                        + ("" if r["same_type"] else f" -> {r['type_fine']}") for r in rows)
            + f"; the same type at both spacings: {sp['all_same_type']}; largest differences: "
            f"{psi}downhill front speed {worst('front_speed')}, upper-edge speed "
            f"{worst('uphill_edge_speed')}")


def judge_type_transition(m: TransitionMeasurement) -> Outcome:
    """Judge the order of the types along the map's lines.

    Refuted if no line has an uphill avalanche or the order holds on at most
    ``ORDER_MAJORITY`` of the lines with an avalanche; confirmed if it holds on every line
    and every line past ``h_c`` has an uphill avalanche (and no spot check changes a type);
    else refined.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    facts = [_line_facts(ln) for ln in m.lines]
    verdict, old = _transition_verdict(facts)
    if verdict == "confirmed" and m.spots.get("rows") and not m.spots["all_same_type"]:
        verdict = "refined"  # a type the map gives at dx = 1 changes at the finer dx
    live = [f for f in facts if f["live"]]
    n_ok = sum(f["order_ok"] for f in live)
    bad = [f for f in live if not f["order_ok"]]
    miss = [f for f in live if not f["uphill_ok"]]
    alphas = sorted({ln.alpha for ln in m.lines})
    note = (f"Type map '{m.preset}' (alpha = {', '.join(f'{a:g}' for a in alphas)}, beta = "
            f"{BETA:g}, 400 x 200 at dx = {m.dx:g}, t = 250; "
            f"{sum(len(ln.values) for ln in m.lines if ln.axis == 'h0')} points): "
            f"{len(live)} lines (columns in h0 and rows in delta0) have an avalanche; the order "
            f"(triangular nearest h_s, no triangular above an uphill one) holds on {n_ok} of "
            f"them ({n_ok / len(live):.0%}; refuted at <= {ORDER_MAJORITY:.0%})"
            if live else f"Type map '{m.preset}': no avalanche anywhere")
    if bad:
        note += "; it fails on " + "; ".join(
            f"{f['line']} [{f['types']}; lowest band position of an avalanche "
            f"{f['q_lowest_live']:.2f}]" for f in bad[:8])
        note += " ..." if len(bad) > 8 else ""
    note += (f". Lines that reach past h_c: {sum(f['reaches_h_c'] for f in live)}, of which "
             f"{sum(f['reaches_h_c'] and f['uphill'] for f in live)} have an uphill avalanche")
    if miss:
        note += (" (none on: " + "; ".join(f"{f['line']} [{f['types']}]" for f in miss[:6])
                 + (" ..." if len(miss) > 6 else "") + ")")
    qs = {a: [b.q for b in m.boundary if b.alpha == a] for a in alphas}
    note += (". Band position q of the triangular-uphill boundary: " + "; ".join(
        f"alpha {a:g}: {min(v):.2f} .. {max(v):.2f} over {len(v)} delta0" for a, v in qs.items()
        if v) if m.boundary else ". No triangular-uphill boundary")
    if m.whole_layer:
        note += (". Within the uphill type, the whole layer is in motion at the end (A > "
                 f"{R.A_TOL} on >= {TM.WHOLE_LAYER:.0%} of the domain, no deposit at rest) at "
                 + ", ".join(f"{n} points at alpha {a:g}" for a, n in m.whole_layer.items()))
    note += (f". Boundary h0 (band position q) by delta0: "
             f"{_boundary_text(m.boundary) or 'none'}. Resolution: {_spots_text(m.spots)}; "
             f"the verdict reads only the types (the map's front and edge speeds are dx = "
             f"{m.dx:g} numbers, the front speed one that does not converge: "
             "avalanche-resolution). "
             f"Under the criterion before issue 12 (uphill on every line with an avalanche) the "
             f"verdict would be {old}. The check is categorical (the order of the types), so it "
             "states no error / tolerance.")
    qs_all = [b.q for b in m.boundary]
    holds = ((f"in order (triangular nearest h_s) on {n_ok} of {len(live)} map lines, but the "
              f"triangular-uphill boundary lies at band position q = {min(qs_all):.2f} .. "
              f"{max(qs_all):.2f}" + (" (above h_c)" if min(qs_all) > 1 else "")
              if qs_all else f"in order on {n_ok} of {len(live)} map lines")
             if verdict == "refined" else "")
    return Outcome(verdict, holds=holds,
                   expected="triangular near h_s, uphill near h_c / thicker layers",
                   measured={"lines_ordered": n_ok, "lines_live": len(live),
                             "lines_past_h_c_without_uphill": len(miss),
                             "boundary": [{"alpha": b.alpha, "delta0": b.delta0, "h0": b.h0,
                                           "uncertainty": b.uncertainty, "q": b.q,
                                           "h0_speed_sign_change": b.h_speed}
                                          for b in m.boundary],
                             "verdict_before_issue_12": old},
                   note=note, evidence={"preset": m.preset, "facts": facts,
                                        "spot_checks": m.spots},
                   variant="full" if m.preset == TM.FULL else "quick")


@claim("avalanche-type-transition", "text after Fig. 3",
       "Triangular (downhill-only) avalanches occur close to the h_s line; for larger delta "
       "(close to the h_c line) or thicker layers, avalanches of the uphill type appear.",
       "simulation")
def check_type_transition() -> Outcome:
    """Check the claim ``avalanche-type-transition``: judge what is measured.

    The judge is :func:`judge_type_transition`, the measurement :func:`measure_type_transition`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_type_transition(measure_type_transition())


falsifiers("avalanche-type-transition", {
    _F + "test_type_transition_ordered_with_uphill_past_h_c_confirmed": "confirmed",
    _F + "test_type_transition_no_uphill_past_h_c_on_one_line_refined": "refined",
    _F + "test_type_transition_disorder_on_a_minority_refined": "refined",
    _F + "test_type_transition_spot_check_changes_a_type_refined": "refined",
    _F + "test_type_transition_uphill_nearest_h_s_refuted": "refuted",
    _F + "test_type_transition_no_uphill_anywhere_refuted": "refuted",
})
