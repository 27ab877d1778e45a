"""Fig. 1 of the paper: the chute geometry -- a layer of depth h on a rough plane inclined at
the angle phi to the horizontal, x along the plane (downhill), z normal to it, gravity g.

:func:`data` gives the corner points, :func:`draw` the figure, :func:`make` writes it
(``avalanches figures geometry``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["PHI_DEG", "data", "draw", "make"]

PHI_DEG = 25.0  # drawn angle (any angle in the chute range reads the same)


def data(phi_deg: float = PHI_DEG, length: float = 10.0, depth: float = 1.6) -> dict:
    """Corner points of the plane and of the layer in the lab frame (X horizontal, Y up).

    The plane runs downhill from the origin along t = (cos phi, -sin phi); its normal is
    n = (sin phi, cos phi); the layer fills 0 <= z <= depth above it.

    Args:
        phi_deg: the inclination phi in degrees.
        length: the length of the drawn plane.
        depth: the depth h of the drawn layer.

    Returns:
        A dict: ``phi_deg``, the unit vectors ``t`` and ``n``, the plane's end points
        ``base``, the layer's four corners ``layer``, ``length`` and ``depth``.
    """
    phi = math.radians(phi_deg)
    t = np.array([math.cos(phi), -math.sin(phi)])
    n = np.array([math.sin(phi), math.cos(phi)])
    base = np.array([[0.0, 0.0], length * t])
    layer = np.array([base[0], base[1], base[1] + depth * n, base[0] + depth * n])
    return {"phi_deg": phi_deg, "t": t, "n": n, "base": base, "layer": layer,
            "length": length, "depth": depth}


def draw(d: dict):
    """The chute sketch: plane, layer of grains, axes x and z, depth h, angle phi, gravity.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    from matplotlib.patches import Arc, FancyArrowPatch, Polygon

    fig, ax = style.new(figsize=(6.0, 3.6))
    t, n, base, L, h = d["t"], d["n"], d["base"], d["length"], d["depth"]
    ground = np.array([base[0], base[1], base[1] - 0.35 * n, base[0] - 0.35 * n])
    ax.add_patch(Polygon(ground, closed=True, facecolor="0.35", edgecolor="k", hatch="///"))
    ax.add_patch(Polygon(d["layer"], closed=True, facecolor="#E69F00", alpha=0.45,
                         edgecolor="k"))
    # grains on the surface layer, so the layer reads as granular in grey too
    rng = np.random.default_rng(1)
    s, z = rng.uniform(0.3, L - 0.3, 90), rng.uniform(0.1, h - 0.1, 90)
    pts = base[0] + s[:, None] * t + z[:, None] * n
    ax.scatter(pts[:, 0], pts[:, 1], s=5, color="0.45", zorder=3)
    box = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none",
           "alpha": 0.9}
    # horizontal reference and the angle phi
    ax.plot([base[1][0] - 3.5, base[1][0] + 0.8], [base[1][1]] * 2, "k--", lw=0.8)
    ax.add_patch(Arc(base[1], 5.0, 5.0, theta1=180 - d["phi_deg"], theta2=180, lw=1))
    ang = math.radians(180 - d["phi_deg"] / 2)
    ax.text(base[1][0] + 2.9 * math.cos(ang), base[1][1] + 2.9 * math.sin(ang), r"$\varphi$",
            fontsize=12, ha="center", va="center")
    # axes x (downhill, along the plane) and z (normal)
    o = base[0] + 1.2 * t
    for vec, lab, at in ((t, "$x$ (downhill)", o + 3.7 * t + 0.45 * n), (n, "$z$", o + 2.6 * n)):
        ax.add_patch(FancyArrowPatch(o, o + 2.2 * vec, arrowstyle="-|>", mutation_scale=14,
                                     lw=1.5, color="#0072B2", zorder=4))
        ax.text(*at, lab, color="#0072B2", fontsize=11, ha="center", va="center", bbox=box,
                zorder=5)
    # depth h
    p = base[0] + 0.72 * L * t
    ax.add_patch(FancyArrowPatch(p, p + h * n, arrowstyle="<|-|>", mutation_scale=12,
                                 lw=1.2, color="k", zorder=4))
    ax.text(*(p + 0.5 * h * n + 0.45 * t), "$h$", fontsize=12, va="center", bbox=box,
            zorder=5)
    # gravity
    g0 = base[0] + 0.68 * L * t + (h + 1.9) * n
    ax.add_patch(FancyArrowPatch(g0, g0 + np.array([0.0, -1.6]), arrowstyle="-|>",
                                 mutation_scale=14, lw=1.5, color="#D55E00"))
    ax.text(g0[0] + 0.25, g0[1] - 0.8, r"$\mathbf{g}$", color="#D55E00", fontsize=12)
    ax.text(*(base[0] + 0.42 * L * t - 0.95 * n), "rough bottom", fontsize=9,
            rotation=-d["phi_deg"], rotation_mode="anchor", ha="center", va="center")
    ax.text(*(base[0] + 0.42 * L * t + 1.3 * h * n), "free surface", fontsize=9,
            rotation=-d["phi_deg"], rotation_mode="anchor", ha="center", va="center")
    ax.set_aspect("equal")
    allp = np.vstack([d["layer"], ground - 0.6 * n, g0[None, :]])
    ax.set_xlim(allp[:, 0].min() - 0.8, allp[:, 0].max() + 0.8)
    ax.set_ylim(allp[:, 1].min() - 0.5, allp[:, 1].max() + 0.6)
    ax.axis("off")
    ax.set_title(r"Chute geometry (Fig. 1): layer of depth $h$ on a plane inclined at $\varphi$")
    return fig


@figure("geometry", "Fig. 1: chute geometry", claims=(), needs="theory")
def make(outdir: Path) -> list[Path]:
    """Write fig1-geometry (figure ``geometry``).

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw(data()), outdir, "fig1-geometry")
