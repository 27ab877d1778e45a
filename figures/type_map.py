"""``type-map``: the avalanche type over (delta0, h0), one panel per alpha.

From the map of :mod:`verification.studies.type_map` (the full map at three alphas when it is
cached or the full studies are asked for, else the quick one at point A's alpha): the regions
none / triangular / uphill, the bistable band h_s(delta0) < h0 < h_c(delta0) of Eqs. 7-8, the
paper's points A and B and the triangular-uphill boundary. :func:`make` writes the map's
dataset beside the figure as ``report/data/<preset>.nc``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche.params import POINTS
from verification.studies import sweep as SW
from verification.studies import type_map as TM

from . import style
from .registry import figure

__all__ = ["TYPE_COLORS", "data", "draw", "make"]

TYPE_COLORS = {"none": "#dddddd", "triangular": "#56B4E9", "uphill": "#E69F00"}


def data(preset: str | None = None) -> dict:
    """The map's numbers: axes, type names (alpha, delta0, h0), band, boundary, attributes.

    Args:
        preset: the map's sweep preset; None: the one :func:`verification.studies.type_map.preset`
            chooses.

    Returns:
        A dict: the preset, the axes, the type names, the band h_s, h_c on a fine delta0
        grid, the boundary, the whole-layer flags, dx, the code version and the dataset.
    """
    ds = TM.load(preset)
    d0 = ds.delta0.values
    fine = np.linspace(d0[0], d0[-1], 200)
    band = np.array([av.bistable_band(float(d)) for d in fine])
    return {"preset": preset or TM.preset(), "alpha": ds.alpha.values, "delta0": d0,
            "h0": ds.h0.values, "types": TM.type_names(ds),
            "band_delta": fine, "h_s": band[:, 0], "h_c": band[:, 1],
            "boundary": TM.boundary(ds), "whole_layer": TM.whole_layer(ds),
            "dx": float(json.loads(ds.attrs["base"])["dx"]),
            "code_version": ds.attrs["code_version"], "dataset": ds}


def _panel(ax, d: dict, a: int) -> None:
    alpha, d0, h0, types = d["alpha"][a], d["delta0"], d["h0"], d["types"][a]
    size = 90 if len(d0) * len(h0) < 100 else 28
    for name, color in TYPE_COLORS.items():
        i, k = np.nonzero(types == name)
        ax.scatter(d0[i], h0[k], s=size, marker="s", color=color, edgecolor="k", lw=0.3,
                   label=name)
    if "whole_layer" in d:
        i, k = np.nonzero(d["whole_layer"][a])
        ax.plot(d0[i], h0[k], "k.", ms=3, label=f"whole layer moving (>= {TM.WHOLE_LAYER:.0%})")
    ax.plot(d["band_delta"], d["h_s"], "k-", lw=1.2, label="$h_s$ (theory)")
    ax.plot(d["band_delta"], np.minimum(d["h_c"], h0[-1] * 1.2), "k--", lw=1.2,
            label="$h_c$ (theory)")
    bs = [b for b in d["boundary"] if b.alpha == alpha]
    if bs:
        ax.errorbar([b.delta0 for b in bs], [b.h0 for b in bs],
                    yerr=[b.uncertainty for b in bs], fmt="-", color="#D55E00", lw=1.5,
                    capsize=3, label="triangular | uphill")
        ax.plot([b.delta0 for b in bs], [b.h_speed for b in bs], "o", mfc="none",
                color="#D55E00", ms=5, label="upper-edge speed = 0")
    for name, mk in (("A", "*"), ("B", "P")):
        pt = POINTS[name]
        if np.isclose(pt["alpha"], alpha):
            ax.plot(pt["delta0"], pt["h0"], mk, ms=13, color="k", mfc="w", label=f"point {name}")
    ax.set_xlabel(r"$\delta_0$")
    ax.set_ylim(h0[0] - 0.3, max(h0[-1], POINTS["B"]["h0"]) + 0.3)
    ax.set_xlim(d0[0] - 0.02, d0[-1] + 0.02)
    ax.set_title(rf"$\alpha$ = {alpha:g}")


def draw(d: dict):
    """One panel per alpha: the types, the band, the boundary, points A and B; one legend.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    n = len(d["alpha"])
    fig, axes = style.new(1, n, figsize=(3.6 * n + 1.8, 4.4), constrained_layout=True,
                          sharey=True, squeeze=False)
    for a, ax in enumerate(axes[0]):
        _panel(ax, d, a)
    axes[0][0].set_ylabel(r"$h_0$")
    fig.suptitle(rf"avalanche type, $\beta$ = 0.25, dx = {d['dx']:g}, t = 250 ({d['preset']})")
    seen: dict[str, object] = {}  # one legend entry per label over the panels (A, B apart)
    for ax in axes[0]:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    axes[0][-1].legend(seen.values(), seen.keys(), loc="upper left", bbox_to_anchor=(1.01, 1.0),
                       fontsize=7)
    return fig


@figure("type-map", "Avalanche type over (delta0, h0) per alpha, with h_s, h_c, A, B and the "
        "triangular-uphill boundary", claims=("avalanche-type-transition",), needs="A-h runs")
def make(outdir: Path) -> list[Path]:
    """Write the ``type-map`` figure and the map's dataset (``data/<preset>.nc``).

    Args:
        outdir: the report folder.

    Returns:
        The files written: the figure's and the netCDF dataset.
    """
    d = data()
    nc = SW.save_dataset(d["dataset"], Path(outdir) / "data" / f"{d['preset']}.nc")
    return [*style.save(draw(d), outdir, "type-map"), nc]
