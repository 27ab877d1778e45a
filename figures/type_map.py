"""``type-map``: the avalanche type over (delta0, h0) from a sweep (verification.studies.sweep).

Regions none / triangular / uphill (the sweep's type codes) on the grid of the sweep, the
bistable band h_s(delta0) < h0 < h_c(delta0) of theory, the paper's points A and B, and the
triangular-uphill boundary: at each delta0 where the type goes from triangular to uphill
with h0, the midpoint of the two grid values with half their spacing as its uncertainty.
:func:`data` runs (or reads from the cache) the sweep ``preset``: "type-map-coarse" (48 points
at point A's alpha, ~2 minutes on two cores) in ``make reproduce``; the full map at three
alphas is ``avalanches sweep --preset type-map`` (README).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche.params import POINTS
from verification.studies import sweep as SW

from . import style
from .registry import figure

PRESET = "type-map-coarse"
TYPE_COLORS = {"none": "#dddddd", "triangular": "#56B4E9", "uphill": "#E69F00"}


def boundary(types: np.ndarray, h0: np.ndarray, lower: str = "triangular",
             upper: str = "uphill") -> list[tuple[int, float, float]]:
    """(delta index, h0 midpoint, half spacing) where ``lower`` is followed by ``upper`` as h0
    grows (first such step per delta0); ``types`` as names, shape (n_delta, n_h0)."""
    out = []
    for i, row in enumerate(types):
        for k in range(len(row) - 1):
            if row[k] == lower and row[k + 1] == upper:
                out.append((i, 0.5 * (h0[k] + h0[k + 1]), 0.5 * (h0[k + 1] - h0[k])))
                break
    return out


def data(preset: str = PRESET) -> dict:
    """The map's numbers: axes, type names, band, boundary, the sweep's attributes."""
    spec = SW.PRESETS[preset]
    ds = SW.run_sweep(spec, progress=None).dataset()
    if "alpha" in ds.dims:  # a map over several alphas: the panel of point A's alpha
        ds = ds.sel(alpha=POINTS["A"]["alpha"])
    names = np.array(SW.TYPES)[ds.type.transpose("delta0", "h0").values]
    d0, h0 = ds.delta0.values, ds.h0.values
    fine = np.linspace(d0[0], d0[-1], 200)
    band = np.array([av.bistable_band(float(d)) for d in fine])
    return {"preset": preset, "delta0": d0, "h0": h0, "types": names, "band_delta": fine,
            "h_s": band[:, 0], "h_c": band[:, 1], "boundary": boundary(names, h0),
            "alpha": float(spec.settings["alpha"] if "alpha" not in spec.axes
                           else POINTS["A"]["alpha"]),
            "dx": float(spec.settings["dx"]), "code_version": ds.attrs["code_version"]}


def draw(d: dict):
    fig, ax = style.new(figsize=(7.8, 4.6), constrained_layout=True)
    d0, h0, types = d["delta0"], d["h0"], d["types"]
    for name, color in TYPE_COLORS.items():
        i, k = np.nonzero(types == name)
        ax.scatter(d0[i], h0[k], s=90, marker="s", color=color, edgecolor="k", lw=0.3,
                   label=name)
    ax.plot(d["band_delta"], d["h_s"], "k-", lw=1.2, label="$h_s$ (theory)")
    ax.plot(d["band_delta"], np.minimum(d["h_c"], h0[-1] * 1.2), "k--", lw=1.2,
            label="$h_c$ (theory)")
    if d["boundary"]:
        bi, bh, be = zip(*d["boundary"], strict=True)
        ax.errorbar(d0[list(bi)], bh, yerr=be, fmt="-", color="#D55E00", lw=1.5, capsize=3,
                    label="triangular | uphill")
    for name, mk in (("A", "*"), ("B", "P")):
        pt = POINTS[name]
        ax.plot(pt["delta0"], pt["h0"], mk, ms=13, color="k", mfc="w",
                label=f"point {name}" + ("" if pt["alpha"] == d["alpha"] else
                                         f" (alpha {pt['alpha']:g})"))
    ax.set_xlabel(r"$\delta_0$")
    ax.set_ylabel(r"$h_0$")
    ax.set_ylim(h0[0] - 0.3, max(h0[-1], POINTS["B"]["h0"]) + 0.3)
    ax.set_title(rf"avalanche type, $\alpha$ = {d['alpha']:g}, $\beta$ = 0.25, dx = "
                 f"{d['dx']:g} ({d['preset']})")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return fig


@figure("type-map", "Avalanche type over (delta0, h0) from a sweep, with h_s, h_c and A, B",
        claims=("avalanche-type-transition",), needs="A-h runs")
def make(outdir: Path) -> list[Path]:
    return style.save(draw(data()), outdir, "type-map")
