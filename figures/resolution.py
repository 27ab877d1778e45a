"""``avalanche-resolution``: the A-h avalanche (Eqs. 12-13) under grid refinement.

From :mod:`verification.studies.resolution` (the claim avalanche-resolution): in 1D at points
A and B the front speed and height against dx and the slope coupling at the front; in 2D each
judged quantity of the runs of Figs. 3-4 against dx with its Richardson limit. :func:`data`
runs (or reads from the cache) the variant's runs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from verification.studies import resolution as RS

from . import style
from .registry import figure

__all__ = ["data", "draw", "make"]


def data(var: str | None = None) -> dict:
    """The resolution study's tables (runs what is not cached).

    Args:
        var: the study's variant (:mod:`verification.studies.scale`); None: the current one.

    Returns:
        A dict: the variant, the paper's dx and the study's tables as dicts.
    """
    st = RS.study(var)
    return {"variant": st.variant, "paper_dx": st.paper_dx,
            "tables": [t.as_dict() for t in st.tables]}


def _pick(d: dict, dim: str, point: str, control: bool, ell: bool = False) -> dict | None:
    for t in d["tables"]:
        if (t["dim"] == dim and t["point"] == point and (t["beta"] == 0) == control
                and bool(t.get("slope_length")) == ell):
            return t
    return None


def _top(axes, d: dict) -> None:
    a_speed, a_height, a_delta = axes
    for k, pt in enumerate(RS.POINTS):
        for control in (False, True):
            t = _pick(d, "1D", pt, control)
            if t is None:
                continue
            c = style.COLORS[1 + k]
            mfc = "w" if control else c
            lab = f"{pt}, beta = {t['beta']:g}"
            a_speed.plot(t["dxs"], t["values"]["front_speed"], "-" + style.MARKERS[k], color=c,
                         mfc=mfc, label=lab)
            a_height.plot(t["dxs"], t["values"]["front_height"], "-" + style.MARKERS[k],
                          color=c, mfc=mfc, label=lab)
            if not control:
                t_ell = _pick(d, "1D", pt, False, ell=True)
                if t_ell is not None:
                    lab_ell = f"{pt}, slope over {t_ell['slope_length']:g}"
                    a_speed.plot(t_ell["dxs"], t_ell["values"]["front_speed"], "--x", color=c,
                                 label=lab_ell)
                    a_height.plot(t_ell["dxs"], t_ell["values"]["front_height"], "--x",
                                  color=c, label=lab_ell)
                d0 = RS.params_1d(pt, 1.0).delta0
                a_delta.loglog(t["dxs"], np.array(t["delta_front"]) - d0, "-" + style.MARKERS[k],
                               color=c, label=f"{pt} (1D)")
                t2 = _pick(d, "2D", pt, False)
                a_delta.loglog(t2["dxs"], np.array(t2["delta_front"]) - d0, "--" +
                               style.MARKERS[k], color=c, mfc="w", label=f"{pt} (2D)")
    x = np.array([1.0, 1 / 16])
    a_delta.loglog(x, 2.0 / x, ":", color="0.5", label=r"$\propto dx^{-1}$")
    dxs = sorted({x for t in d["tables"] if t["dim"] == "1D" for x in t["dxs"]}, reverse=True)
    for ax, name in ((a_speed, "front speed"), (a_height, r"front height max $h - h_0$")):
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.set_xticks(dxs, [f"1/{round(1 / x)}" if x < 1 else "1" for x in dxs])
        ax.minorticks_off()
        ax.set_xlabel("dx")
        ax.set_ylabel(name)
        ax.set_title(f"1D: {name} ({d['variant']})")
        ax.legend(fontsize=7)
    a_delta.invert_xaxis()
    a_delta.set_xlabel("dx")
    a_delta.set_ylabel(r"$\delta_{front} - \delta_0 = -\beta\, h_x$ at the front")
    a_delta.set_title("slope coupling at the shock")
    a_delta.legend(fontsize=7)


def _bottom(axes, d: dict) -> None:
    for ax, pt in zip(axes, RS.POINTS, strict=True):
        t = _pick(d, "2D", pt, False)
        k_paper = int(np.argmin([abs(x - d["paper_dx"]) for x in t["dxs"]]))
        for k, q in enumerate(RS.QUANTITIES_2D):
            if q not in RS.DEFINED_2D[pt]:
                continue
            v = t["values"][q]
            if any(x is None for x in v) or v[k_paper] in (0, None):
                continue
            ref = v[k_paper]
            c = style.COLORS[k % len(style.COLORS)]
            ax.plot(t["dxs"], np.array(v) / ref, "-" + style.MARKERS[k % len(style.MARKERS)],
                    color=c, label=q)
            lim = t["limits"].get(q)
            if lim and math.isfinite(lim["limit"]) and lim["order"] >= 0.5:
                ax.plot([0.0], [lim["limit"] / ref], "_", ms=14, mew=2, color=c)
        ax.axhspan(0.95, 1.05, color="0.92", zorder=0)
        ax.set_xlim(left=-0.03)
        ax.set_xlabel("dx (bar at 0: the Richardson limit)")
        ax.set_ylabel("value / value at dx = 1/3")
        ax.set_title(f"2D point {pt} (Figs. 3-4), beta = {t['beta']:g}")
        ax.legend(fontsize=7, ncol=2)


def draw(d: dict):
    """Top row 1D (speed, height, slope coupling against dx), bottom row 2D, orders beside.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, axes = style.new(2, 3, figsize=(13.5, 8.0), constrained_layout=True)
    _top(axes[0], d)
    _bottom(axes[1][:2], d)
    lines = []
    for pt in RS.POINTS:
        for control in (False, True):
            t = _pick(d, "1D", pt, control)
            lines += [f"1D {pt}, beta = {t['beta']:g}, window t = {t['window'][0]:g}-"
                      f"{t['window'][1]:g}"]
            lines += [f"  {q}: order {_o(t['limits'][q])}" for q in RS.QUANTITIES_1D]
    axes[1][2].axis("off")
    axes[1][2].text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=7,
                    transform=axes[1][2].transAxes)
    return fig


def _o(lim: dict | None) -> str:
    if lim is None or not math.isfinite(lim["order"]):
        return "none" if lim is None or math.isnan(lim["order"]) else "exact"
    return f"{lim['order']:.2f}, limit {lim['limit']:.4g}"


@figure("avalanche-resolution", "The A-h avalanche under grid refinement: 1D front speed and "
        "height, the slope coupling at the shock, the 2D numbers of Figs. 3-4 against dx",
        claims=("avalanche-resolution",), needs="A-h runs")
def make(outdir: Path) -> list[Path]:
    """Write the ``avalanche-resolution`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw(data()), outdir, "avalanche-resolution")
