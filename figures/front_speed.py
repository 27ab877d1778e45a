"""Beside the paper (text after Eq. 4): the speed of the front between rho = 1 and rho = 0.

The figure ``front-speed`` draws V(delta): the exact front's V = (1 - 2 delta)/sqrt(2) of
Eq. 4 (:func:`theory.front_speed`), stated for 0 < delta < 1 where both phases are linearly
stable, the speed selected outside that range (pushed or pulled fronts,
:func:`theory.front.selected_front_speed`), and the speeds measured by time stepping Eq. 4 on
a line (:func:`numerics.rho.scenes.measure_front_speed` inside the range,
:func:`verification.studies.fronts.outside_range` outside it, as the front-speed claim
runs them). Positive V: the static phase invades the flowing one.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["IN_RANGE", "OUTSIDE", "DELTA_RANGE", "RUN", "RUN_OUT", "theory_curves",
           "simulated_in_range", "simulated_outside", "data", "draw", "make"]

IN_RANGE = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
OUTSIDE = (-1.0, -0.6, -0.3, 1.3, 1.6, 2.0)
DELTA_RANGE = (-1.2, 2.2)
#: the in-range runs, with the front-speed claim's scheme and stepper on a coarser grid
#: (dx = 0.5, ~3 points per front width sqrt 2; speed error ~1e-5, far below the marker size)
RUN = {"n": 200, "length": 100.0, "t_end": 50.0, "scheme": "compact", "stepper": "rk4"}
#: the outside runs (outside_range's n is per 260 units of domain; its default is 1040)
RUN_OUT = {"n": 520, "t_end": 60.0}


def theory_curves(n: int = 681) -> dict[str, np.ndarray]:
    """The theory's front speeds against delta.

    Args:
        n: the number of deltas on the plotted range ``DELTA_RANGE``.

    Returns:
        A dict: V(delta) on [0, 1] (:func:`theory.front_speed`), the selected speed on the
        whole plotted range, the exact front's formula continued outside [0, 1] (no longer
        selected beyond the pushed/pulled transitions) and the two transition deltas.
    """
    import sympy as sp

    import theory
    from theory import front
    from theory.symbols import delta as d_sym

    inside = np.linspace(0.0, 1.0, 201)
    dd = np.linspace(*DELTA_RANGE, n)
    exact = sp.lambdify(d_sym, front.front_derivation().speed, "numpy")
    sel = front.front_selection_derivation()
    return {"delta_in": inside, "V_in": np.asarray(theory.front_speed(inside)),
            "delta": dd, "V_selected": np.asarray(front.selected_front_speed(dd)),
            "V_exact_formula": np.asarray(exact(dd), dtype=float) + 0 * dd,
            "pushed_pulled": (float(sel.pushed_pulled_delta),
                              float(sel.pushed_pulled_delta_solid))}


def simulated_in_range(deltas: Sequence[float] = IN_RANGE, run: dict | None = None
                       ) -> list[dict]:
    """The front speed measured by time stepping Eq. 4 at each delta in (0, 1).

    Args:
        deltas: the deltas.
        run: settings of :func:`numerics.rho.scenes.measure_front_speed` over :data:`RUN`.

    Returns:
        One dict per delta: ``delta``, the measured ``V``, its ``stderr``, ``dx`` and the
        run settings.
    """
    from numerics.rho import scenes as rhoeq

    kw = {**RUN, **(run or {})}
    out = []
    for d in deltas:
        fs = rhoeq.measure_front_speed(float(d), **kw)
        out.append({"delta": float(d), "V": float(fs.V), "stderr": float(fs.stderr),
                    "dx": float(fs.dx), **kw})
    return out


def simulated_outside(deltas: Sequence[float] = OUTSIDE, run: dict | None = None
                      ) -> list[dict]:
    """The front-speed claim's runs outside 0 < delta < 1.

    Args:
        deltas: the deltas (none: no run).
        run: settings of :func:`verification.studies.fronts.outside_range` over
            :data:`RUN_OUT`.

    Returns:
        One dict per delta: the regime (pushed or pulled), the selected and the measured
        speed, and the run settings.
    """
    if not deltas:
        return []
    from verification.studies import fronts as sf

    kw = {**RUN_OUT, **(run or {})}
    return [{**r, **kw} for r in sf.outside_range(deltas=tuple(deltas), **kw)]


def data(deltas_in: Sequence[float] = IN_RANGE, deltas_out: Sequence[float] = OUTSIDE,
         run: dict | None = None, run_out: dict | None = None) -> dict:
    """Theory curves and the simulated points inside and outside 0 < delta < 1.

    Args:
        deltas_in: the deltas of :func:`simulated_in_range`.
        deltas_out: the deltas of :func:`simulated_outside`.
        run: settings of the runs inside the range.
        run_out: settings of the runs outside it.

    Returns:
        A dict ``theory`` (:func:`theory_curves`), ``inside``, ``outside``.
    """
    return {"theory": theory_curves(), "inside": simulated_in_range(deltas_in, run),
            "outside": simulated_outside(deltas_out, run_out)}


def draw(d: dict):
    """V against delta: theory line, selected speed, the simulated points, shading outside.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, ax = style.new(figsize=(6.4, 4.4))
    th = d["theory"]
    lo, hi = DELTA_RANGE
    ax.axvspan(lo, 0.0, color="0.85", lw=0, zorder=0)
    ax.axvspan(1.0, hi, color="0.85", lw=0, zorder=0,
               label=r"outside $0 < \delta < 1$ (one phase unstable)")
    for x in th["pushed_pulled"]:
        ax.axvline(x, color="0.45", lw=0.8, ls=":", zorder=1)
    ax.plot(th["delta"], th["V_exact_formula"], ":", color=style.COLORS[0], lw=1.0,
            label=r"$(1 - 2\delta)/\sqrt{2}$ continued")
    ax.plot(th["delta"], th["V_selected"], "-.", color=style.COLORS[4], lw=1.6,
            label="selected front (pushed / pulled)")
    ax.plot(th["delta_in"], th["V_in"], "-", color=style.COLORS[0], lw=2.2,
            label=r"theory: $V = (1 - 2\delta)/\sqrt{2}$")
    ins = d["inside"]
    ax.plot([r["delta"] for r in ins], [r["V"] for r in ins], "o", ms=7, mfc=style.COLORS[1],
            mec="k", zorder=5, label="time stepping Eq. (4), bistable")
    for regime, mk, face in (("pushed", "s", style.COLORS[2]), ("pulled", "^", style.COLORS[5])):
        rs = [r for r in d["outside"] if r["regime"] == regime]
        if rs:
            ax.plot([r["delta"] for r in rs], [r["measured"] for r in rs], mk, ms=7, mfc=face,
                    mec="k", zorder=5, label=f"time stepping Eq. (4), {regime}")
    ax.axhline(0.0, color="0.5", lw=0.6, zorder=1)
    y0, y1 = -2.3, 2.5
    for x, txt in ((0.5 * (lo + th["pushed_pulled"][0]), "pulled"),
                   (0.5 * (th["pushed_pulled"][0]), "pushed"),
                   (1.25, "pushed"), (0.5 * (th["pushed_pulled"][1] + hi), "pulled")):
        ax.text(x, y1 - 0.18, txt, ha="center", va="top", fontsize=8, color="0.25")
    ax.set_xlim(lo, hi)
    ax.set_ylim(y0, y1)
    ax.set_xlabel(r"$\delta = (\phi - \phi_0)/(\phi_1 - \phi_0)$ (dimensionless)")
    ax.set_ylabel(r"front speed $V$ (units of $\sqrt{Da}$)")
    ax.text(0.5, 1.9, "$V > 0$: the front moves\ninto $\\rho = 0$ (static\nphase invades)",
            ha="center", va="center", fontsize=8)
    ax.set_title(r"Front of Eq. (4) between $\rho = 1$ and $\rho = 0$: speed against $\delta$")
    ax.legend(loc="lower left", fontsize=7.5, framealpha=0.95)
    return fig


@figure("front-speed", "Front speed V(delta): theory (1 - 2 delta)/sqrt 2 and time stepping "
        "of Eq. (4), shaded outside 0 < delta < 1", claims=("front-speed",),
        needs="rho simulator")
def make(outdir: Path, **kw) -> list[Path]:
    """Write front-speed.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`data`.

    Returns:
        The files written.
    """
    return style.save(draw(data(**kw)), outdir, "front-speed")

