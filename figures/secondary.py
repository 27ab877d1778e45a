"""``secondary-avalanches``: the fronts behind point B's uphill avalanche (Fig. 4c).

The paper sees "a small secondary avalanche" on Fig. 4(c); this figure shows the fronts behind
the main one as :mod:`numerics.avalanche.fronts` finds and follows them in h: snapshots of
point B with the structures marked, and every ridge's crest against time with the tracks of
:mod:`verification.studies.secondary`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["FIG_TIMES", "data", "draw", "make"]

FIG_TIMES = (100.0, 130.0, 160.0, 180.0)


def _field_spec():
    from verification.studies import runs as R
    from verification.studies import secondary as SE

    p = SE.make_spec().params
    return R.RunSpec("secondary-B-n400", p, SE.T_END, FIG_TIMES, 10.0)


def data(spec=None, study=None) -> dict:
    """Fields of a run with the structures of each, and the frames and tracks of the study.

    Args:
        spec: the run whose fields are drawn; default point B at dx = 1 keeping
            ``FIG_TIMES``.
        study: the study run (a :mod:`verification.studies.secondary` spec); default point
            B's.

    Returns:
        A dict: the ``panels`` (t, A, h and the frame's structures), the domain, the shared
        range of h, the study's ``frames``, its ``row`` (tracks and counts) and Fig. 4(c)'s
        x window.
    """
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
    """Top: h with the structures at each time; bottom: crest x against t with the tracks.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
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
    """Write the ``secondary-avalanches`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw(data()), outdir, "secondary-avalanches")
