"""Beside the paper (text after Eq. 4): the speed of the front between rho = 1 and rho = 0.

Theory: V = (1 - 2 delta)/sqrt(2) of the exact front of Eq. (4) (:func:`theory.front_speed`),
stated for phi_0 < phi < phi_1, i.e. 0 < delta < 1, where both phases are linearly stable.
Outside that range (shaded) one phase is unstable and the front selected from steep initial
data is the exact one while it is pushed (-1/2 <= delta < 0, 1 < delta <= 3/2) and the pulled
front 2 sqrt(-delta) or -2 sqrt(delta - 1) beyond (:func:`theory.front.selected_front_speed`).

Simulated points: time stepping Eq. (4) on a line (compact fourth-order differences, RK4),
the speed fitted to the rho = 1/2 crossing over the second half of the run --
:func:`numerics.rho.scenes.measure_front_speed` as the front-speed claim calls it inside
0 < delta < 1, and :func:`verification.studies.fronts.outside_range` (the claim's
own runs, with their domain sizing) outside it. Positive V: the front moves into rho = 0
(the static phase invades the flowing one).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

IN_RANGE = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
OUTSIDE = (-1.0, -0.6, -0.3, 1.3, 1.6, 2.0)
DELTA_RANGE = (-1.2, 2.2)
#: the in-range runs: the front-speed claim's scheme and stepper on a coarser grid
#: (dx = 0.5, ~3 points per front width sqrt 2; speed error ~1e-5, far below the marker size)
RUN = {"n": 200, "length": 100.0, "t_end": 50.0, "scheme": "compact", "stepper": "rk4"}
#: the outside runs (outside_range's n is per 260 units of domain; its default is 1040)
RUN_OUT = {"n": 520, "t_end": 60.0}


def theory_curves(n: int = 681) -> dict[str, np.ndarray]:
    """V(delta) on [0, 1] (theory.front_speed), the selected speed on the whole plotted range,
    and the exact front's formula continued outside [0, 1] (where it is no longer selected
    beyond the pushed/pulled transitions)."""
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
    """measure_front_speed at each delta in (0, 1) with the parameters ``run`` (default RUN)."""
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
    """The front-speed claim's outside-range runs (regime, selected and measured speed)."""
    if not deltas:
        return []
    from verification.studies import fronts as sf

    kw = {**RUN_OUT, **(run or {})}
    return [{**r, **kw} for r in sf.outside_range(deltas=tuple(deltas), **kw)]


def data(deltas_in: Sequence[float] = IN_RANGE, deltas_out: Sequence[float] = OUTSIDE,
         run: dict | None = None, run_out: dict | None = None) -> dict:
    """Theory curves and the simulated points inside and outside 0 < delta < 1."""
    return {"theory": theory_curves(), "inside": simulated_in_range(deltas_in, run),
            "outside": simulated_outside(deltas_out, run_out)}


def draw(d: dict):
    """V against delta: theory line, selected speed, the simulated points, shading outside."""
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
    """Write front-speed.png/.pdf (keywords go to :func:`data`)."""
    return style.save(draw(data(**kw)), outdir, "front-speed")

