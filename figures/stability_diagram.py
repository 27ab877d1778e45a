"""Fig. 2 of the paper: the stability diagram of the chute layer in the (delta, h) plane.

The neutral curve h_c = pi / (2 sqrt(delta - 1)) of Eq. 7 and the existence limit h_s(delta)
of the flowing state, the minimum of Eq. 8, divide the plane into static only, bistable and
flow only; points A and B (Figs. 3-4) are marked. Markers show the region found by time
stepping Eq. 4 at the stability-diagram claim's points
(:func:`verification.studies.stability.classify`); an optional inset draws the opening angle
psi of the triangular trace against delta0 from the cached A-h sweep
(:func:`verification.studies.specs.sweep`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["REGIONS", "H_RANGE", "DELTA_RANGE", "REGION_MARKERS", "curves", "sim_points",
           "inset_data", "data", "draw", "make"]

REGIONS = ("static only", "bistable", "flow only")
H_RANGE = (0.8, 30.0)  # plotted depths (log axis: h_s and h_c both diverge)
DELTA_RANGE = (0.4, 2.6)
#: marker of each observed region, as (marker, face colour); edges black (grey-readable)
REGION_MARKERS = {"static only": ("o", "white"), "bistable": ("D", "0.55"),
                  "flow only": ("^", "black"), "no stable state": ("X", style.COLORS[5])}


def curves(n: int = 300, delta_max: float = DELTA_RANGE[1], h_max: float = H_RANGE[1]
           ) -> dict[str, np.ndarray]:
    """The theory curves h_s (Eq. 8) and h_c (Eq. 7) against delta.

    h_s (float path of :func:`theory.existence_limit`) on delta in (1/2, ``delta_max``] and
    h_c (:func:`theory.neutral_curve`) on (1, ``delta_max``], both sampled densely where they
    diverge so that the curves reach ``h_max``.

    Args:
        n: points per curve.
        delta_max: the largest delta.
        h_max: the depth the curves must reach where they diverge.

    Returns:
        A dict of arrays: ``delta_hs``, ``h_s``, ``delta_hc``, ``h_c``.
    """
    import theory

    # h_s ~ -sqrt(2) log(delta - 1/2) + 3.51 and h_c ~ (pi/2)(delta - 1)^{-1/2}: the smallest
    # distances reach h_max
    eps_min = math.exp(-(h_max - 3.0) / math.sqrt(2))
    d_hs = 0.5 + np.geomspace(eps_min, delta_max - 0.5, n)
    hs = np.array([theory.existence_limit(float(d)).h_s for d in d_hs])
    d_hc = 1.0 + np.geomspace((math.pi / (2 * h_max)) ** 2 / 1.5, delta_max - 1.0, n)
    hc = np.array([theory.neutral_curve(float(d)) for d in d_hc])
    return {"delta_hs": d_hs, "h_s": hs, "delta_hc": d_hc, "h_c": hc}


def sim_points(deltas: Sequence[float] | None = None, n: int = 64) -> list[dict]:
    """The regions found by time stepping Eq. 4 at the stability-diagram claim's points.

    A small probe of rho = 1 tests whether the static state survives, a large one whether a
    flowing state attracts (:func:`verification.studies.stability.classify`).

    Args:
        deltas: the deltas; None: ``DIAGRAM_DELTAS`` of :mod:`verification.studies.stability`.
            Each is run at every depth of its ``diagram_depths(delta)``.
        n: grid points of each run.

    Returns:
        One dict per point: delta, h, the ``observed`` and the ``predicted`` region.
    """
    from dataclasses import asdict

    from verification.studies import stability as ss

    deltas = ss.DIAGRAM_DELTAS if deltas is None else tuple(deltas)
    return [asdict(ss.classify(d, h, n)) for d in deltas for h in ss.diagram_depths(d)]


def inset_data() -> dict:
    """psi (deg) against delta0 from the A-h sweep at h0 = 3, alpha = 0.15, beta = 0.25.

    The triangular runs with a measured psi (when the front has run 200 downhill of the
    trigger); ``straight`` recomputed from psi and its curvature (tip-half against
    front-half angle) as the opening-angle claim does.

    Returns:
        A dict: ``rows`` (delta0, psi, curvature, trigger width, h0, straight), ``alpha``,
        ``beta`` and ``travel``.
    """
    from verification.studies import specs

    rows = sorted((r for r in specs.sweep("delta")
                   if r["kind"] == "triangular" and r["psi_travel_deg"] is not None),
                  key=lambda r: (r["delta0"], r["trigger_width"]))
    out = []
    for r in rows:
        out.append({"delta0": float(r["delta0"]), "psi_deg": float(r["psi_travel_deg"]),
                    "curvature_deg": r["psi_travel_curvature_deg"],
                    "trigger_width": float(r["trigger_width"]), "h0": float(r["h0"]),
                    "straight": bool(specs.is_straight(r["psi_travel_deg"],
                                                       r["psi_travel_curvature_deg"]))})
    return {"rows": out, "alpha": specs.ALPHA, "beta": specs.BETA, "travel": specs.TRAVEL}


def data(deltas: Sequence[float] | None = None, n_sim: int = 64, n_curve: int = 300,
         inset: bool = True) -> dict:
    """Everything Fig. 2 draws.

    Args:
        deltas: the deltas of the simulated points (:func:`sim_points`).
        n_sim: grid points of each simulated point.
        n_curve: points per theory curve (:func:`curves`).
        inset: whether to add the A-h sweep's opening angles (:func:`inset_data`).

    Returns:
        A dict: ``curves``, ``points``, ``labelled`` (points A and B as (delta, h)) and
        ``inset`` (None without it).
    """
    from numerics.avalanche.params import POINTS  # the paper's points A and B

    labelled = {name: (pt["delta0"], pt["h0"]) for name, pt in POINTS.items()}
    return {"curves": curves(n_curve), "points": sim_points(deltas, n_sim),
            "labelled": labelled, "inset": inset_data() if inset else None}


def _region_fills(ax, c: dict) -> None:
    """Tint the three regions (lightness differs, and the bistable band is hatched)."""
    d = np.linspace(DELTA_RANGE[0], DELTA_RANGE[1], 800)
    lo, hi = H_RANGE
    hs = np.interp(d, c["delta_hs"], c["h_s"], left=np.inf, right=c["h_s"][-1])
    hs = np.where(d <= 0.5, np.inf, hs)
    hc = np.interp(d, c["delta_hc"], c["h_c"], left=np.inf, right=c["h_c"][-1])
    hc = np.where(d <= 1.0, np.inf, hc)
    top = np.full_like(d, hi)
    ax.fill_between(d, lo, np.minimum(hs, hi), color=style.COLORS[2], alpha=0.18, lw=0)
    ax.fill_between(d, np.minimum(hs, hi), np.minimum(hc, hi), facecolor=style.COLORS[1],
                    alpha=0.22, hatch="///", edgecolor="0.6", lw=0)
    ax.fill_between(d, np.minimum(hc, hi), top, color="0.3", alpha=0.28, lw=0)


def draw(d: dict):
    """The diagram (log h axis), the simulated regions as markers, and the optional inset.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, ax = style.new(figsize=(7.0, 5.2))
    c = d["curves"]
    _region_fills(ax, c)
    ax.plot(c["delta_hs"], c["h_s"], "-", color=style.COLORS[0], lw=2.0,
            label=r"$h_s$: existence limit, Eq. (8)")
    ax.plot(c["delta_hc"], c["h_c"], "--", color=style.COLORS[5], lw=2.0,
            label=r"$h_c$: neutral curve, Eq. (7)")
    seen = set()
    for p in d["points"]:
        mk, face = REGION_MARKERS[p["observed"]]
        lab = None if p["observed"] in seen else f"time-stepped Eq. (4): {p['observed']}"
        seen.add(p["observed"])
        ax.scatter(p["delta"], p["h"], marker=mk, s=42, facecolor=face, edgecolor="k",
                   lw=0.9, zorder=5, label=lab)
        if p["observed"] != p["predicted"]:  # disagreement with theory: ring it
            ax.scatter(p["delta"], p["h"], marker="o", s=160, facecolor="none",
                       edgecolor=style.COLORS[5], lw=1.5, zorder=6)
    for name, (dl, hv) in d["labelled"].items():
        ax.scatter(dl, hv, marker="*", s=190, facecolor=style.COLORS[3], edgecolor="k",
                   lw=0.8, zorder=7, label="points A, B (Figs. 3, 4)" if name == "A" else None)
        ax.annotate(name, (dl, hv), xytext=(7, -3), textcoords="offset points", fontsize=12,
                    fontweight="bold", zorder=8)
    box = {"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": "0.6",
           "alpha": 0.9}
    ax.text(1.95, 1.0, r"static only ($\rho = 1$)", ha="center", va="center",
            fontsize=10, bbox=box)
    ax.text(0.75, 14.0, "bistable\n(static + flow)", ha="center", va="center", fontsize=10,
            bbox=box)
    ax.text(1.6, 3.9, "static unstable,\nflowing only", ha="center", va="center",
            fontsize=10, bbox=box)
    ax.axvline(0.5, color="0.4", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xlim(*DELTA_RANGE)
    ax.set_ylim(*H_RANGE)
    ax.set_yticks([1, 2, 3, 5, 10, 20, 30])
    ax.set_yticklabels(["1", "2", "3", "5", "10", "20", "30"])
    ax.set_xlabel(r"$\delta = (\phi - \phi_0)/(\phi_1 - \phi_0)$ (dimensionless)")
    ax.set_ylabel(r"layer depth $h$ (units of $\sqrt{D/a}$)")
    ax.set_title("Fig. 2: stability diagram of the chute layer (Eq. 4); "
                 "inset from the A-h sweep")
    ax.legend(loc="lower left", framealpha=0.92, fontsize=7.5)
    if d.get("inset"):
        _draw_inset(ax, d["inset"])
    return fig


def _draw_inset(ax, ins: dict) -> None:
    ia = ax.inset_axes([0.60, 0.55, 0.37, 0.40])
    ia.set_facecolor("white")
    for straight, face, lab in ((True, "k", "straight edges"), (False, "white", "curved edges")):
        for w, mk in ((5.0, "o"), (15.0, "s")):
            rs = [r for r in ins["rows"] if r["straight"] == straight
                  and (r["trigger_width"] == w if w == 5.0 else r["trigger_width"] != 5.0)]
            if rs:
                ia.scatter([r["delta0"] for r in rs], [r["psi_deg"] for r in rs], marker=mk,
                           s=26, facecolor=face, edgecolor="k", lw=0.9, zorder=3,
                           label=lab + ("" if w == 5.0 else ", wide trigger"))
    st = sorted((r for r in ins["rows"] if r["straight"]), key=lambda r: r["delta0"])
    if len(st) > 1:
        ia.plot([r["delta0"] for r in st], [r["psi_deg"] for r in st], "-", color="k", lw=0.8)
    ia.set_xlabel(r"$\delta_0$", fontsize=8, labelpad=1)
    ia.set_ylabel(r"$\psi$ (degrees)", fontsize=8, labelpad=1)
    ia.tick_params(labelsize=7)
    ia.set_title(rf"A-h sweep: $\alpha = {ins['alpha']:g}$, $\beta = {ins['beta']:g}$, "
                 r"$h_0 = 3$", fontsize=7.5, pad=3)
    psis = [r["psi_deg"] for r in ins["rows"]] or [0.0]
    lo, hi = min(psis), max(psis)
    span = max(hi - lo, 1.0)
    ia.set_ylim(lo - 0.1 * span, hi + 0.9 * span)  # room for the legend above the points
    ia.legend(fontsize=6.5, loc="upper left", framealpha=0.9, handletextpad=0.3,
              borderpad=0.3)


@figure("stability-diagram", "Fig. 2: stability diagram (h_c, h_s, regions by time stepping); "
        "inset psi(delta) from the A-h sweep (alpha 0.15, beta 0.25)",
        claims=("stability-diagram", "neutral-curve", "hs-integral", "opening-angle"),
        needs="A-h runs")
def make(outdir: Path, **kw) -> list[Path]:
    """Write fig2-stability-diagram.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`data`.

    Returns:
        The files written.
    """
    return style.save(draw(data(**kw)), outdir, "fig2-stability-diagram")
