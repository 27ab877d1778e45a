"""``secondary-avalanches``: the fronts behind point B's uphill avalanche (Fig. 4c of the paper,
"a small secondary avalanche is seen on the image (c)"), found and followed by
:mod:`numerics.avalanche.fronts`.

Top: h (grey, white = high) of point B at dx = 1 at FIG_TIMES (a cached run of
:mod:`verification.studies.runs` keeping those fields), with the edge of the flowing zone
(A = 0.02), the ridges of the main front (blue crosses) and the candidate fronts behind it
(orange circles) at their crests, the islands at rest (cyan squares), and Fig. 4(c)'s window
x = 230-290 (dotted). Bottom: every ridge's crest x against t from the study's frames (every 2
time units; grey: main front, orange: candidates), the persistent tracks as lines (solid:
secondary avalanche, dashed: a ridge stopped or carried by the flow, not flowing of its own).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import style
from .registry import figure

FIG_TIMES = (100.0, 130.0, 160.0, 180.0)


def _field_spec():
    from verification.studies import runs as R
    from verification.studies import secondary as SE

    p = SE.make_spec().params
    return R.RunSpec("secondary-B-n400", p, SE.T_END, FIG_TIMES, 10.0)


def data(spec=None, study=None) -> dict:
    """Fields of ``spec`` (default: point B at dx = 1 keeping FIG_TIMES) with the structures
    of each, and the frames and tracks of the study run ``study`` (a SecondarySpec; default
    point B's)."""
    from numerics.avalanche import fronts as F
    from verification.studies import runs as R
    from verification.studies import secondary as SE

    run = R.run(spec or _field_spec(), progress=False)
    p = run.spec.params
    grid = F.Grid(p.dx, p.dy)
    times = [float(t) for t in run.spec.field_times]
    panels = []
    for t in times:
        A, h = run.field(t)
        panels.append({"t": t, "A": A, "h": h,
                       "frame": F.frame_structures(t, h, A, p.h0, grid)})
    sspec = study or SE.make_spec()
    sdata = SE.load_or_compute(sspec)
    return {"panels": panels, "extent": (0.0, p.Lx, 0.0, p.Ly),
            "h_range": (float(min(x["h"].min() for x in panels)),
                        float(max(x["h"].max() for x in panels))),
            "frames": SE.frames_of(sdata), "row": SE.row(sspec, sdata),
            "window": SE.FIG4C_X}


def _panel(ax, d: dict, pn: dict) -> None:
    ext = d["extent"]
    ny, nx = pn["h"].shape
    ax.imshow(pn["h"], origin="lower", extent=ext, cmap="gray", vmin=d["h_range"][0],
              vmax=d["h_range"][1], interpolation="nearest")
    x = np.linspace(ext[0], ext[1], nx, endpoint=False) + (ext[1] - ext[0]) / (2 * nx)
    y = np.linspace(ext[2], ext[3], ny, endpoint=False) + (ext[3] - ext[2]) / (2 * ny)
    ax.contour(x, y, pn["A"], [0.02], colors="tab:red", linewidths=0.6)
    fr = pn["frame"]
    for s in fr.structures:
        ax.plot(s.x, s.y, "x" if s.main else "o", ms=5, mfc="none",
                color="tab:blue" if s.main else "tab:orange")
    for i in fr.islands:
        ax.plot(i.x, i.y, "s", ms=4, mfc="none", color="cyan")
    for xw in d["window"]:
        ax.axvline(xw, color="w", ls=":", lw=0.6)
    ax.set_title(f"t = {pn['t']:g}")
    ax.set_xlabel("x (downhill)")


def draw(d: dict):
    n = len(d["panels"])
    fig, axs = style.new(2, n, figsize=(3.2 * n, 5.6), height_ratios=(1.0, 1.2))
    for ax, pn in zip(axs[0], d["panels"], strict=True):
        _panel(ax, d, pn)
    axs[0][0].set_ylabel("y")
    gs = axs[1][0].get_gridspec()
    for ax in axs[1]:
        ax.remove()
    ax = fig.add_subplot(gs[1, :])
    for fr in d["frames"]:
        for s in fr.structures:
            ax.plot(fr.t, s.x, ".", ms=2, color="0.6" if s.main else "tab:orange")
    for tr in d["row"]["tracks"]:
        t = [p[0] for p in tr["points"]]
        x = [p[1] for p in tr["points"]]
        ax.plot(t, x, "-" if tr["kind"] == "secondary" else "--", color="tab:orange", lw=1.5,
                label=f"{tr['kind']}: speed {tr['speed']:.2f}, from t = {tr['t_first']:g}")
    ax.axhspan(*d["window"], color="0.9", zorder=0, label="Fig. 4(c) window")
    ax.set_xlabel("t")
    ax.set_ylabel("crest x")
    ax.legend(loc="upper left")
    r = d["row"]
    fig.suptitle(f"Point B (dx = {r['dx']:g}): {r['n_secondary']} secondary avalanche(s), "
                 f"{r['n_stopped']} stopped or carried ridge(s), up to {r['max_islands']} "
                 "island(s) at rest")
    return fig


@figure("secondary-avalanches", "Fronts behind point B's uphill avalanche, followed in time "
        "(secondary avalanches, Fig. 4c)", claims=("avalanche-uphill",), needs="A-h runs")
def make(outdir: Path) -> list[Path]:
    return style.save(draw(data()), outdir, "secondary-avalanches")
