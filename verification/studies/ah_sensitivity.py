"""How much the depth-resolved model's own modelling choices move it, and its comparison with
the A-h model (Eqs. 12-13), issue 13. Registers no claim.

The depth-resolved model (numerics.depth: Eq. 4 in x-z with the flux of Eqs. 9-10 and h_t =
-J_x) makes three choices the paper's reduction leaves open
(:class:`numerics.depth.layer.DepthOptions`):
  (a) how rho follows a changing depth: stretched with the layer (frame "layer", fixed sigma,
      the reading of the ansatz rho = 1 - A cos(pi z / 2h) of Eq. 11; primary) or fixed above
      the bed (frame "bed");
  (b) whether the grains carry rho: frame "material", advected by the flow of Eq. (9) with
      continuity (Eq. 4 itself has no advection);
  (c) the free-surface condition: rho_z = 0 (surface "flat", the paper's chute condition;
      primary) or rho_n = 0 on the tilted surface (surface "normal").
For points A and B on the 1D problem of verification.studies.ah_reduction (Lx = LX, dx = DX,
nz = NZ, the stripe trigger, to T_END) each non-primary option (:data:`VARIANTS`, one choice
changed at a time) runs against the primary, and both against the A-h model. All three traces
are measured (verification.studies.line1d.measure, the quantities of
ah_reduction.quantities and the type) over their common window (ah_reduction.valid_until of
the three: the front off the outflow, no breakdown, no stopped run), so a variant that stops
early shortens its own row's window, and its stop time and reason are in the row. Per row:
the change variant - primary and the gaps depth - A-h under the primary and under the
variant (:class:`SensitivityRow`); :func:`table` prints them.

Found (2026-12-17, quick and full alike: every run at DX = 1/2, nz = 16, adaptive dt; cached
with the reduction's runs). Values over each row's common window; "gap" = depth - A-h:

  | pt | option | window | front speed prim. / var. (gap prim. -> var.) | h0 - h_min | height |
  |---|---|---|---|---|---|
  | A | bed | t <= 174 | 0.723 / 1.04 (-1.36 -> -1.04) | 1.06 / 1.02 | 7.87 / 7.76 |
  | A | material | t <= 62 (stops 67) | 0.524 / 1.02 (-0.63 -> -0.14) | 1.06 / 1.05 | 4.02 / 18.6 |
  | A | normal | t <= 174 | 0.723 / 1.62 (-1.36 -> -0.46) | 1.06 / 1.11 | 7.87 / 15.2 |
  | B | bed | t <= 100 | 1.30 / 1.76 (-1.05 -> -0.59) | 0.217 / 0.286 | 15.0 / 13.7 |
  | B | material | t <= 6 (stops 9) | 0.973 / 1.47 (-0.30 -> +0.20) | 0.194 / 0.234 | 8.58 / 11.9 |
  | B | normal | t <= 100 | 1.30 / 1.53 (-1.05 -> -0.82) | 0.217 / 0.345 | 15.0 / 25.9 |

  * (a) the frame "bed" runs the whole span at both points with the primary's types
    (triangular at A, uphill at B): the front runs 44 % (A) and 36 % (B) faster, the upper
    edge 39 % faster downhill at A and 10 % slower uphill at B; the trace deficit moves by
    -4 % (A), +32 % (B), the front height by -1 % (A), -8 % (B). It closes about a quarter
    (A) and half (B) of the front-speed gap to the A-h model (A-h 2.08, 2.35);
  * (b) the frame "material" stops at a shock of h (the stable step below DT_FLOOR, max |h_x|
    96 at A, 83 at B; the spike criterion, ah_reduction.breakdown, fires at t = 63 and 7):
    after t = 67 at A, after t = 9 at B, i.e. during the trigger's collapse at B. Up to then
    its front is faster (A: 1.02 against 0.524 over t <= 62) and its pile 4.6 times as high:
    the advection of rho steepens the pile into a shock the terrain-following coordinates
    cannot follow;
  * (c) the surface "normal" (rho_n = 0), with the tangential rho_x of its ghost node upwinded
    (first order; centred, it broke down at t = 12 at A and 7 at B, earlier on finer grids: a
    transport term V rho_x, V = 2 h_x/(h dsigma), at cell Peclet numbers above 2), runs the
    whole span with the primary's types: the front 124 % faster at A (1.62, against the A-h
    2.08: two thirds of the gap closed) and 18 % at B, the pile at A as high as the A-h
    model's (15.2 against 15.9), at B higher (25.9 against 17.9). Its resolution was not
    studied (one dx).
  The surface condition is the choice that moves the depth model most, towards the A-h
  model at A; no choice changes a type.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from functools import partial

from numerics.depth.layer import DepthOptions

from . import ah_reduction as AR
from . import line1d as L1

#: one choice changed at a time from the primary DepthOptions(nz=NZ) ("layer", "flat")
VARIANTS: dict[str, DepthOptions] = {
    "bed": DepthOptions(nz=AR.NZ, frame="bed"),
    "material": DepthOptions(nz=AR.NZ, frame="material"),
    "normal": DepthOptions(nz=AR.NZ, surface="normal"),
}
PRIMARY = DepthOptions(nz=AR.NZ)
POINTS = ("A", "B")
#: the compared numbers (ah_reduction.quantities' keys)
QUANTITIES = ("front_speed", "trace_deficit", "front_height", "upper_speed")


@dataclass(frozen=True)
class SensitivityRow:
    """One point and one non-primary option: the quantities of the A-h model (``ah``), the
    primary depth run (``primary``) and the variant (``variant``), all over the common window
    ``t_window``; ``change`` = variant - primary, ``rel_change`` = change / |primary|;
    ``gap_primary`` = primary - ah, ``gap_variant`` = variant - ah (how far the option moves
    the comparison with the A-h model: gap_variant - gap_primary = change); the types; the
    variant's stop (None, or {"t", "reason"} of numerics.depth's stop_on_failure) and the
    first frame it breaks down (ah_reduction.breakdown; None: never) over its whole run, and
    the primary's."""

    point: str
    option: str
    options: dict
    t_window: float
    t_end: float
    kind_ah: str
    kind_primary: str
    kind_variant: str
    ah: dict
    primary: dict
    variant: dict
    change: dict
    rel_change: dict
    gap_primary: dict
    gap_variant: dict
    stopped: dict | None
    breakdown: float | None
    stopped_primary: dict | None
    breakdown_primary: float | None

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _rel(d: float, ref: float) -> float:
    if not (math.isfinite(d) and math.isfinite(ref)) or ref == 0:
        return math.nan
    return d / abs(ref)


def tabulate(point: str, option: str, ah: L1.Trace1D, primary: L1.Trace1D,
             variant: L1.Trace1D, options: DepthOptions | None = None) -> SensitivityRow:
    """The row of ``point`` and ``option`` from the three traces (any traces: the tests give
    stand-ins): the common window (ah_reduction.valid_until of all three), each measured up to
    it (line1d.measure), ah_reduction.quantities of each, the changes and gaps."""
    t = AR.valid_until(ah, primary, variant)
    ms = {k: L1.measure(tr.until(t)) for k, tr in (("ah", ah), ("primary", primary),
                                                    ("variant", variant))}
    q = {k: AR.quantities(m, ah.h0) for k, m in ms.items()}
    change = {k: q["variant"][k] - q["primary"][k] for k in QUANTITIES}
    opts = (options or VARIANTS.get(option) or PRIMARY).as_dict()
    return SensitivityRow(
        point=point, option=option, options=opts, t_window=t, t_end=float(variant.t[-1]),
        kind_ah=ms["ah"].kind, kind_primary=ms["primary"].kind,
        kind_variant=ms["variant"].kind, ah=q["ah"], primary=q["primary"],
        variant=q["variant"], change=change,
        rel_change={k: _rel(change[k], q["primary"][k]) for k in QUANTITIES},
        gap_primary={k: q["primary"][k] - q["ah"][k] for k in QUANTITIES},
        gap_variant={k: q["variant"][k] - q["ah"][k] for k in QUANTITIES},
        stopped=variant.meta.get("stopped"), breakdown=AR.breakdown(variant),
        stopped_primary=primary.meta.get("stopped"), breakdown_primary=AR.breakdown(primary))


def traces(point: str, option: str) -> tuple[L1.Trace1D, L1.Trace1D, L1.Trace1D]:
    """(A-h, primary depth, variant depth) traces of ``point`` with the non-primary
    ``option`` (a key of VARIANTS), at ah_reduction.DX to T_END (cached runs)."""
    if option not in VARIANTS:
        raise ValueError(f"option = {option!r}; valid: one of {tuple(VARIANTS)}")
    p, t_end = AR.point_params(point), AR.T_END[point]
    return (L1.ah_trace(p, t_end, AR.EVERY), AR.depth_trace(p, PRIMARY, t_end),
            AR.depth_trace(p, VARIANTS[option], t_end))


def row(point: str, option: str) -> SensitivityRow:
    """The measured row of ``point`` and ``option`` (runs what is not cached)."""
    return tabulate(point, option, *traces(point, option), VARIANTS[option])


def prefetch_items(points: tuple[str, ...] = POINTS,
                   options: tuple[str, ...] = tuple(VARIANTS)) -> list:
    """The variant depth runs of :func:`study` as calls (cached; the A-h and primary runs are
    the reduction study's, ah_reduction.prefetch_items)."""
    return [partial(AR.depth_trace, AR.point_params(pt), VARIANTS[o], AR.T_END[pt])
            for pt in points for o in options]


@dataclass(frozen=True)
class SensitivityStudy:
    rows: list
    wall_s: float


def study(points: tuple[str, ...] = POINTS,
          options: tuple[str, ...] = tuple(VARIANTS)) -> SensitivityStudy:
    """Every row (points x non-primary options), with the wall time."""
    t0 = time.perf_counter()
    rows = [row(pt, o) for pt in points for o in options]
    return SensitivityStudy(rows, time.perf_counter() - t0)


def _fmt(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.3g}"


def table(rows: list[SensitivityRow]) -> str:
    """A markdown table: per row and quantity the A-h value, primary, variant, the change
    (relative) and the gap depth - A-h under the primary and under the variant; a last
    column with the window, the types and any stop or breakdown."""
    head = ("| point | option | quantity | A-h | primary | variant | variant - primary "
            "(rel.) | gap primary | gap variant |\n|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        for k in QUANTITIES:
            lines.append(f"| {r.point} | {r.option} | {k} | {_fmt(r.ah[k])} | "
                         f"{_fmt(r.primary[k])} | {_fmt(r.variant[k])} | "
                         f"{_fmt(r.change[k])} ({_fmt(100 * r.rel_change[k])} %) | "
                         f"{_fmt(r.gap_primary[k])} | {_fmt(r.gap_variant[k])} |")
    lines.append("")
    lines.append("| point | option | window | type A-h / primary / variant | variant stopped "
                 "| variant breakdown |\n|---|---|---|---|---|---|")
    for r in rows:
        stop = "no" if r.stopped is None else f"t = {r.stopped['t']:g}: {r.stopped['reason']}"
        bd = "no" if r.breakdown is None else f"t = {r.breakdown:g}"
        lines.append(f"| {r.point} | {r.option} | t <= {r.t_window:g} (run to {r.t_end:g}) | "
                     f"{r.kind_ah} / {r.kind_primary} / {r.kind_variant} | {stop} | {bd} |")
    return "\n".join(lines)


__all__ = ["POINTS", "PRIMARY", "QUANTITIES", "VARIANTS", "SensitivityRow",
           "SensitivityStudy", "row", "study", "table", "tabulate", "traces"]
