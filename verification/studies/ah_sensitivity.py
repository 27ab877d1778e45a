"""How much the depth-resolved model's own modelling choices move it, and its comparison.

The depth-resolved model (:mod:`numerics.depth`: Eq. 4 in x-z with the flux of Eqs. 9-10 and
``h_t = -J_x``) makes three choices the reduction to the A-h model (Eqs. 12-13) leaves open
(:class:`numerics.depth.layer.DepthOptions`): the frame in which rho follows a changing depth
(stretched with the layer, fixed above the bed, or carried by the grains), and the
free-surface condition (``rho_z = 0`` or ``rho_n = 0`` on the tilted surface). For points A and
B on the 1D problem of :mod:`verification.studies.ah_reduction`, each non-primary option
(:data:`VARIANTS`) runs against the primary, and both against the A-h model, over their common
window; each variant also runs at a second spacing, for its resolution error.

Classes: :class:`SensitivityRow` (one point and one option), :class:`SensitivityStudy` (every
row, from :func:`study`); :func:`table` prints the rows. The options and the reading of Eq. 4
behind each are on the docs page of this study. Registers no claim.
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

#: the choices changed from the primary DepthOptions(nz=NZ) ("layer", "flat") -- one at a time,
#: and frame x surface together (the 2 x 2 set with the primary, "bed", "normal")
VARIANTS: dict[str, DepthOptions] = {
    "bed": DepthOptions(nz=AR.NZ, frame="bed"),
    "material": DepthOptions(nz=AR.NZ, frame="material"),
    "normal": DepthOptions(nz=AR.NZ, surface="normal"),
    "bed+normal": DepthOptions(nz=AR.NZ, frame="bed", surface="normal"),
}
PRIMARY = DepthOptions(nz=AR.NZ)
POINTS = ("A", "B")
#: the compared numbers (ah_reduction.quantities' keys)
QUANTITIES = ("front_speed", "trace_deficit", "front_height", "upper_speed")


@dataclass(frozen=True)
class SensitivityRow:
    """One point and one non-primary option, in three runs over their common window.

    Each quantity dict is keyed by :data:`QUANTITIES`.

    Attributes:
        point: ``"A"`` or ``"B"``.
        option: the key of :data:`VARIANTS`.
        options: the variant's ``DepthOptions`` as a dict.
        t_window: the end of the common window.
        t_end: the end of the variant's run.
        kind_ah: the A-h run's type.
        kind_primary: the primary depth run's type.
        kind_variant: the variant's type.
        ah: the A-h run's quantities.
        primary: the primary depth run's quantities.
        variant: the variant's quantities.
        change: ``variant - primary``.
        rel_change: ``change / |primary|``.
        gap_primary: ``primary - ah``.
        gap_variant: ``variant - ah`` (so ``gap_variant - gap_primary = change``).
        stopped: the variant's stop: None, or ``{"t", "reason"}`` of the depth simulator's
            ``stop_on_failure``.
        breakdown: the variant's first broken-down frame over its whole run
            (:func:`verification.studies.ah_reduction.breakdown`; None: never).
        stopped_primary: the primary's stop.
        breakdown_primary: the primary's first broken-down frame.
        variant_resolution: ``|variant at other_dx - variant|`` per quantity.
    """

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
    variant_resolution: dict = dataclasses.field(default_factory=dict)

    def as_dict(self) -> dict:
        """The row as a plain dict.

        Returns:
            ``dataclasses.asdict`` of the row.
        """
        return dataclasses.asdict(self)


def _rel(d: float, ref: float) -> float:
    if not (math.isfinite(d) and math.isfinite(ref)) or ref == 0:
        return math.nan
    return d / abs(ref)


def tabulate(point: str, option: str, ah: L1.Trace1D, primary: L1.Trace1D,
             variant: L1.Trace1D, options: DepthOptions | None = None,
             variant_other: L1.Trace1D | None = None) -> SensitivityRow:
    """The row of ``point`` and ``option`` from the three traces (any traces: tests use stand-ins).

    The common window is :func:`verification.studies.ah_reduction.valid_until` of all three;
    each is measured up to it (:func:`verification.studies.line1d.measure`).

    Args:
        point: the point's name.
        option: the option's name.
        ah: the A-h trace.
        primary: the primary depth trace.
        variant: the variant depth trace.
        options: the variant's options (default: ``VARIANTS[option]``, else the primary).
        variant_other: the variant at the other spacing, measured over the same window.

    Returns:
        The :class:`SensitivityRow`.
    """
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
        stopped_primary=primary.meta.get("stopped"), breakdown_primary=AR.breakdown(primary),
        variant_resolution=_resolution(variant_other, t, ah.h0, q["variant"]))


def _resolution(other: L1.Trace1D | None, t: float, h0: float, q: dict) -> dict:
    if other is None:
        return {}
    qo = AR.quantities(L1.measure(other.until(min(t, float(other.t[-1])))), h0)
    return {k: abs(qo[k] - q[k]) for k in QUANTITIES}


def traces(point: str, option: str) -> tuple[L1.Trace1D, ...]:
    """The four cached runs of a point and a non-primary option, at the reduction's spacing.

    Args:
        point: ``"A"`` or ``"B"``.
        option: a key of :data:`VARIANTS`.

    Returns:
        The A-h, primary depth, variant depth and variant depth at
        :func:`verification.studies.ah_reduction.other_dx` traces.

    Raises:
        ValueError: an unknown option.
    """
    if option not in VARIANTS:
        raise ValueError(f"option = {option!r}; valid: one of {tuple(VARIANTS)}")
    p, t_end = AR.point_params(point), AR.T_END[point]
    other = AR.point_like(p, AR.other_dx(p))
    return (L1.ah_trace(p, t_end, AR.EVERY), AR.depth_trace(p, PRIMARY, t_end),
            AR.depth_trace(p, VARIANTS[option], t_end),
            AR.depth_trace(other, VARIANTS[option], t_end))


def row(point: str, option: str) -> SensitivityRow:
    """The measured row of ``point`` and ``option`` (runs what is not cached).

    Args:
        point: ``"A"`` or ``"B"``.
        option: a key of :data:`VARIANTS`.

    Returns:
        The :class:`SensitivityRow`.
    """
    ah, primary, variant, other = traces(point, option)
    return tabulate(point, option, ah, primary, variant, VARIANTS[option], other)


def prefetch_items(points: tuple[str, ...] = POINTS,
                   options: tuple[str, ...] = tuple(VARIANTS)) -> list:
    """The variant depth runs of :func:`study` (both spacings) as calls, each caching its run.

    The A-h and primary runs are the reduction study's
    (:func:`verification.studies.ah_reduction.prefetch_items`).

    Args:
        points: the points.
        options: the keys of :data:`VARIANTS`.

    Returns:
        The calls, functions of no argument.
    """
    out = []
    for pt in points:
        p = AR.point_params(pt)
        for q in (p, AR.point_like(p, AR.other_dx(p))):
            out += [partial(AR.depth_trace, q, VARIANTS[o], AR.T_END[pt]) for o in options]
    return out


@dataclass(frozen=True)
class SensitivityStudy:
    """Every row of the study (:func:`study`).

    Attributes:
        rows: the :class:`SensitivityRow` list.
        wall_s: the study's wall time in seconds.
    """

    rows: list
    wall_s: float


def study(points: tuple[str, ...] = POINTS,
          options: tuple[str, ...] = tuple(VARIANTS)) -> SensitivityStudy:
    """Every row (points x non-primary options), with the wall time.

    Args:
        points: the points.
        options: the keys of :data:`VARIANTS`.

    Returns:
        The :class:`SensitivityStudy`.
    """
    t0 = time.perf_counter()
    rows = [row(pt, o) for pt in points for o in options]
    return SensitivityStudy(rows, time.perf_counter() - t0)


def _fmt(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.3g}"


def table(rows: list[SensitivityRow]) -> str:
    """The rows as Markdown tables.

    Args:
        rows: the rows.

    Returns:
        Per row and quantity the A-h value, primary, variant, resolution, the change
        (relative) and the gaps depth - A-h under the primary and under the variant; then a
        table of the windows, the types and any stop or breakdown.
    """
    head = ("| point | option | quantity | A-h | primary | variant | +- resolution | "
            "variant - primary (rel.) | gap primary | gap variant |\n"
            "|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        for k in QUANTITIES:
            lines.append(f"| {r.point} | {r.option} | {k} | {_fmt(r.ah[k])} | "
                         f"{_fmt(r.primary[k])} | {_fmt(r.variant[k])} | "
                         f"{_fmt(r.variant_resolution.get(k, math.nan))} | "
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
           "SensitivityStudy", "prefetch_items", "row", "study", "table", "tabulate", "traces"]
