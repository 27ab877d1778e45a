"""Beside Fig. 2 (text after Eq. 8): the two ends of the existence limit h_s(delta).

``hs-asymptotics`` draws h_s as delta -> 1/2 against the paper's asymptote
h_s = -sqrt(2) log(delta - 1/2) + const, with the constant sqrt(2) log 12 derived by matched
asymptotics (:func:`theory.hs_near_half_constant`) and the next term. ``hc-minus-hs`` draws
h_c - h_s (Eq. 7 minus Eq. 8) near delta = 2 against the small-amplitude prediction
(16/(27 pi)) (2 - delta)^2 (:func:`theory.asymptotics.hs_near_two_coefficient`): the bistable
band of Fig. 2 closes at delta = 2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["RATIO_MAX", "asymptotics_data", "draw_asymptotics", "gap_data", "draw_gap",
           "make_asymptotics", "make_gap"]

RATIO_MAX = 0.3  # panel (b) of hc-minus-hs: the ratio where the leading term dominates


def asymptotics_data(eps_min: float = 1e-8, eps_max: float = 1.5, n: int = 60) -> dict:
    """h_s(1/2 + eps) on a geometric eps grid and its one- and two-term asymptotes.

    Args:
        eps_min: the smallest eps = delta - 1/2.
        eps_max: the largest eps.
        n: the number of eps values.

    Returns:
        A dict: ``eps``, ``h_s``, the derived ``constant`` (and its expression), the one-term
        ``asymptote``, the two-term ``asymptote2`` and the next term's expression.
    """
    import theory
    from theory import asymptotics as asy

    eps = np.geomspace(eps_min, eps_max, n)
    hs = np.array([theory.existence_limit(0.5 + float(e)).h_s for e in eps])
    const_expr = theory.hs_near_half_constant()
    const = float(const_expr)
    one = -math.sqrt(2) * np.log(eps) + const
    two = np.array([asy.hs_near_half(0.5 + float(e), terms=2) for e in eps])
    return {"eps": eps, "h_s": hs, "constant": const, "constant_expr": str(const_expr),
            "asymptote": one, "asymptote2": two,
            "next_term_expr": str(asy.hs_near_half_next_term())}


def draw_asymptotics(d: dict):
    """(a) h_s and the asymptotes against delta - 1/2 (log axis); (b) the remainders.

    Args:
        d: :func:`asymptotics_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, (ax, bx) = style.new(2, 1, figsize=(6.0, 6.4), sharex=True,
                              gridspec_kw={"height_ratios": [3, 2]})
    eps = d["eps"]
    ax.plot(eps, d["h_s"], "-", color=style.COLORS[0], lw=2.4,
            label=r"$h_s$: minimum of Eq. (8)")
    ax.plot(eps, d["asymptote"], "--", color=style.COLORS[5], lw=1.6,
            label=rf"$-\sqrt{{2}}\,\log(\delta - 1/2) + \sqrt{{2}}\,\log 12$"
                  rf" (const $= {d['constant']:.4f}$)")
    ax.plot(eps, d["asymptote2"], ":", color=style.COLORS[4], lw=2.0,
            label=r"$\ldots - (2\sqrt{6}/3)\sqrt{\delta - 1/2}$ (next term)")
    ax.set_xscale("log")
    ax.set_ylabel(r"$h_s$ (units of $\sqrt{D/a}$)")
    ax.set_title(r"Existence limit as $\delta \to 1/2$: $h_s = -\sqrt{2}\log(\delta - 1/2)"
                 r" + \mathrm{const}$")
    ax.legend(loc="upper right", fontsize=8)
    ax.text(0.03, 0.06, r"const $= \sqrt{2}\,\log 12$ (matched asymptotics)",
            transform=ax.transAxes, fontsize=9)
    r1 = np.abs(d["h_s"] - d["asymptote"])
    r2 = np.abs(d["h_s"] - d["asymptote2"])
    bx.loglog(eps, r1, "o-", ms=3.5, color=style.COLORS[5], mfc="white",
              label=r"$|h_s - (-\sqrt{2}\log\varepsilon + \mathrm{const})|$")
    bx.loglog(eps, r2, "s-", ms=3.5, color=style.COLORS[4],
              label=r"$|h_s - $ two-term asymptote$|$")
    bx.loglog(eps, (2 * math.sqrt(6) / 3) * np.sqrt(eps), "k:", lw=1.0,
              label=r"$(2\sqrt{6}/3)\sqrt{\varepsilon}$: the next term")
    bx.set_xlabel(r"$\varepsilon = \delta - 1/2$ (dimensionless)")
    bx.set_ylabel(r"remainder (units of $\sqrt{D/a}$)")
    bx.legend(loc="lower right", fontsize=8)
    fig.align_ylabels((ax, bx))
    return fig


def gap_data(two_minus_min: float = 1e-3, two_minus_max: float = 0.9, n: int = 40) -> dict:
    """h_c - h_s at delta = 2 - x on a geometric x grid, and (16/(27 pi)) x^2.

    The ratio (h_c - h_s)/x^2 tends to the coefficient as x -> 0.

    Args:
        two_minus_min: the smallest x = 2 - delta.
        two_minus_max: the largest x.
        n: the number of x values.

    Returns:
        A dict: x, h_c, h_s, the gap, the ``coefficient`` (and its expression), the
        ``prediction`` and the gap at a few deltas >= 2 (zero).
    """
    import theory
    from theory import asymptotics as asy

    x = np.geomspace(two_minus_min, two_minus_max, n)
    lims = [theory.existence_limit(2.0 - float(v)) for v in x]
    hc = np.array([float(theory.neutral_curve(2.0 - float(v))) for v in x])
    hs = np.array([r.h_s for r in lims])
    coef_expr = asy.hs_near_two_coefficient()
    coef = float(coef_expr)
    above = [2.0, 2.2, 2.5, 3.0]
    gap_above = [float(theory.neutral_curve(v)) - theory.existence_limit(v).h_s for v in above]
    return {"two_minus_delta": x, "h_c": hc, "h_s": hs, "gap": hc - hs,
            "coefficient": coef, "coefficient_expr": str(coef_expr),
            "prediction": coef * x**2, "delta_above": above, "gap_above": gap_above}


def draw_gap(d: dict):
    """(a) h_c - h_s against 2 - delta with the amplitude-equation law; (b) their ratio.

    Panel (b): (h_c - h_s)/(2 - delta)^2 approaching 16/(27 pi).

    Args:
        d: :func:`gap_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, (ax, bx) = style.new(1, 2, figsize=(8.6, 3.9))
    x = d["two_minus_delta"]
    ax.loglog(x, d["gap"], "-", color=style.COLORS[0], lw=2.4,
              label=r"$h_c - h_s$: Eq. (7) $-$ Eq. (8)")
    ax.loglog(x, d["prediction"], "--", color=style.COLORS[5], lw=1.6,
              label=r"$\frac{16}{27\pi}(2 - \delta)^2$")
    ax.set_xlabel(r"$2 - \delta$ (dimensionless)")
    ax.set_ylabel(r"$h_c - h_s$ (units of $\sqrt{D/a}$)")
    ax.set_title(r"Bistable band closing at $\delta = 2$")
    ax.legend(loc="upper left", fontsize=8.5)
    ax.text(0.97, 0.05, r"$h_s = h_c$ exactly for $\delta \geq 2$", ha="right",
            transform=ax.transAxes, fontsize=8.5)
    near = x <= RATIO_MAX
    bx.semilogx(x[near], d["gap"][near] / x[near] ** 2, "o", ms=4, color=style.COLORS[4],
                mfc="white", label=r"$(h_c - h_s)/(2 - \delta)^2$")
    bx.axhline(d["coefficient"], color=style.COLORS[5], ls="--", lw=1.4,
               label=rf"$16/(27\pi) = {d['coefficient']:.5f}$")
    bx.set_xlabel(r"$2 - \delta$ (dimensionless)")
    bx.set_ylabel(r"ratio (units of $\sqrt{D/a}$)")
    bx.set_title(rf"Coefficient of the leading term ($2 - \delta \leq {RATIO_MAX:g}$)")
    bx.legend(loc="upper left", fontsize=8.5)
    fig.tight_layout()
    return fig


@figure("hs-asymptotics", "h_s as delta -> 1/2: -sqrt(2) log(delta - 1/2) + sqrt(2) log 12 "
        "(derived constant) and the next term", claims=("hs-near-half", "hs-empirical-law"),
        needs="theory")
def make_asymptotics(outdir: Path, **kw) -> list[Path]:
    """Write hs-asymptotics.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`asymptotics_data`.

    Returns:
        The files written.
    """
    return style.save(draw_asymptotics(asymptotics_data(**kw)), outdir, "hs-asymptotics")


@figure("hc-minus-hs", "h_c - h_s near delta = 2 against (16/(27 pi)) (2 - delta)^2",
        claims=("hs-large-delta", "stability-diagram"), needs="theory")
def make_gap(outdir: Path, **kw) -> list[Path]:
    """Write hc-minus-hs.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`gap_data`.

    Returns:
        The files written.
    """
    return style.save(draw_gap(gap_data(**kw)), outdir, "hc-minus-hs")
