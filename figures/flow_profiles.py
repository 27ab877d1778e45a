"""Beside the paper (Eqs. 9-10 and the text after them): the stationary flow of the chute layer.

Three figures: ``velocity-profiles`` (rho(z) of the flowing stationary state of Eq. 4 and its
velocity v(z) from Eq. 9, for several depths h at one delta), ``mean-velocity`` (vbar = J/h
along the flowing branch with its fold and deep-chute limits, and the crossover of the
exponent between 1/2 and 2, the paper's explanation of Pouliquen's 3/2) and ``pouliquen``
(Pouliquen's normalisation vbar/sqrt(g h) against h/h_s for several delta, as the
pouliquen-collapse claim computes it). Each has ``*_data``, ``draw_*`` and a registered
``make_*``.

Units: lengths in the order-parameter length sqrt(D/a) (D = a = 1 in Eq. 4), velocities with
g sin(varphi)/eta = 1 unless stated (g = 1 in the Pouliquen figure).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["PROFILE_DELTA", "PROFILE_DEPTHS", "MEAN_DELTA", "LINESTYLES", "profiles_data",
           "draw_profiles", "make_profiles", "mean_velocity_data", "draw_mean_velocity",
           "make_mean_velocity", "pouliquen_data", "draw_pouliquen", "make_pouliquen"]

PROFILE_DELTA = 1.2  # point A's delta
PROFILE_DEPTHS = (None, 3.0, 4.0, 6.0, 10.0)  # None: h = h_s (the fold)
MEAN_DELTA = 1.2
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)))


# ============================================================================ velocity profiles


def profiles_data(delta: float = PROFILE_DELTA,
                  depths: Sequence[float | None] = PROFILE_DEPTHS, n: int = 129) -> dict:
    """rho(z) and the downhill v(z) of the flowing state at each depth.

    The surface value rho_0 is Eq. 8's on the flowing branch
    (:func:`theory.stationary.stationary_rho0`), the profile spectral
    (:func:`theory.stationary.profile`), v(z) Eq. 9's with g sin(varphi)/eta = 1 and no slip
    at the bed (:func:`theory.flow.velocity_profile`, the downhill component).

    Args:
        delta: the control parameter delta of Eq. 4.
        depths: the layer depths h; None stands for h_s, the fold.
        n: Chebyshev-Lobatto points on [-h, 0].

    Returns:
        A dict: ``delta``, ``h_s``, ``h_c`` and ``rows``, one dict per depth with z, rho,
        v, the flux J (Eq. 10) and vbar = J/h.
    """
    import theory
    from theory import flow, stationary

    lim = theory.existence_limit(delta)
    rows = []
    for hv in depths:
        hh = float(lim.h_s) if hv is None else float(hv)
        r0 = stationary.stationary_rho0(hh, delta)
        prof = stationary.profile(r0, delta)
        z = flow.chebyshev_grid(prof.h, n)
        rho = prof.rho_at(z)
        v = flow.velocity_profile(z, rho, 1.0, method="chebyshev", convention="downhill")
        J = flow.flux(z, rho, 1.0, method="chebyshev", convention="downhill")
        rows.append({"h": hh, "profile_h": float(prof.h), "rho0": float(r0), "z": z,
                     "rho": rho, "v": v, "J": float(J), "vbar": float(J) / prof.h,
                     "at_h_s": hv is None})
    return {"delta": float(delta), "h_s": float(lim.h_s), "h_c": float(lim.h_c),
            "rows": rows}


def _depth_label(r: dict) -> str:
    return (rf"$h = h_s = {r['h']:.3g}$" if r["at_h_s"] else rf"$h = {r['h']:g}$")


def draw_profiles(d: dict):
    """rho(z) (left) and v(z)/v(0) (right) against the depth coordinate z (surface z = 0).

    The surface speed v(0) and vbar are given in the legend: they grow about 100-fold over
    the depths shown, so the shapes are compared normalised.

    Args:
        d: :func:`profiles_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, (ax, bx) = style.new(1, 2, figsize=(8.6, 4.8), sharey=True)
    for k, r in enumerate(d["rows"]):
        kw = {"color": style.COLORS[k % len(style.COLORS)],
              "ls": LINESTYLES[k % len(LINESTYLES)], "lw": 1.9}
        mk = {"marker": style.MARKERS[k % len(style.MARKERS)], "ms": 6, "color": kw["color"],
              "mec": "k", "clip_on": False, "zorder": 5}
        ax.plot(r["rho"], r["z"], label=_depth_label(r), **kw)
        ax.plot([1.0], [-r["h"]], **mk)  # the bed: rho = 1
        vs = float(r["v"][-1])
        bx.plot(r["v"] / vs, r["z"], label=_depth_label(r) + rf": $v(0) = {vs:.3g}$, "
                rf"$\bar v = {r['vbar']:.3g}$", **kw)
        bx.plot([0.0], [-r["h"]], **mk)  # the bed: no slip
    for a in (ax, bx):
        a.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel(r"order parameter $\rho$ (dimensionless; 1 = static)")
    ax.set_ylabel(r"$z$ (units of $\sqrt{D/a}$; free surface $z = 0$, bed $z = -h$)")
    ax.set_title(rf"$\rho(z)$ on the flowing branch, $\delta = {d['delta']:g}$")
    ax.legend(loc="lower left", fontsize=8)
    bx.set_xlim(0.0, 1.0)
    bx.set_xlabel(r"$v(z)/v(0)$, downhill (dimensionless)")
    bx.set_title(r"$v(z)$ from Eq. (9), no slip at the bed")
    bx.legend(loc="lower right", fontsize=7.5,
              title=r"units of $(g\sin\varphi/\eta)\,D/a$", title_fontsize=7.5)
    fig.tight_layout()
    return fig


@figure("velocity-profiles", "Stationary profiles rho(z) (Eq. 8) and velocity v(z) (Eq. 9) "
        "on the flowing branch for several h", claims=("velocity-profile", "flux"),
        needs="theory")
def make_profiles(outdir: Path, **kw) -> list[Path]:
    """Write velocity-profiles.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`profiles_data`.

    Returns:
        The files written.
    """
    return style.save(draw_profiles(profiles_data(**kw)), outdir, "velocity-profiles")


# ============================================================================ mean velocity


def mean_velocity_data(delta: float = MEAN_DELTA, h_max: float = 60.0, n: int = 80,
                       deep_from: float = 4.0) -> dict:
    """vbar(h) on the flowing branch with its two limits and its local exponents.

    The fold law vbar_s + C (h - h_s)^(1/2) (:func:`theory.fold_scaling`) and the deep-chute
    series h^2/3 - M_0 h + 2 M_1 - M_2/h
    (:func:`theory.flow_scalings.deep_chute_mean_velocity`).

    Args:
        delta: the control parameter delta of Eq. 4.
        h_max: the largest depth.
        n: the number of depths, geometric in h - h_s from h_s to ``h_max``.
        deep_from: the smallest depth of the deep-chute series.

    Returns:
        A dict: h, vbar, the fold law and its constants, the deep-chute series, and the
        local exponents d log vbar / d log h and d log(vbar - vbar_s) / d log(h - h_s).
    """
    import theory
    from theory import flow_scalings as fs

    fold = theory.fold_scaling(delta)
    hs = float(fold.h_s)
    dh = np.geomspace(1e-4 * hs, h_max - hs, n)
    h = hs + dh
    vbar = np.asarray(theory.mean_velocity(h, delta), dtype=float)
    fold_law = fold.vbar_s + np.asarray(fold.increment(h), dtype=float)
    hd = h[h >= deep_from]
    deep = np.asarray(fs.deep_chute_mean_velocity(hd, delta), dtype=float)
    c = fs.deep_chute_coefficients(delta)
    return {"delta": float(delta), "h_s": hs, "vbar_s": float(fold.vbar_s),
            "fold_coefficient": float(fold.coefficient), "fold_exponent": float(fold.exponent),
            "regime": fold.regime, "h": h, "vbar": vbar, "fold_law": fold_law,
            "h_deep": hd, "deep": deep, "M0": float(c.M0),
            "exponent": np.asarray(fs.local_exponent(h, delta), dtype=float),
            "exponent_increment": np.asarray(fs.local_exponent(h, delta, increment=True),
                                             dtype=float)}


def _plain_log_ticks(ax, ticks: Sequence[float]) -> None:
    ax.set_xticks(list(ticks))
    ax.set_xticklabels([f"{t:g}" for t in ticks])
    ax.xaxis.set_minor_formatter(_null_formatter())


def _null_formatter():
    from matplotlib.ticker import NullFormatter

    return NullFormatter()


def draw_mean_velocity(d: dict):
    """(a) vbar against h with both limits; (b) vbar - vbar_s against h - h_s; (c) exponents.

    Panel (c) draws the local exponents against Pouliquen's 3/2.

    Args:
        d: :func:`mean_velocity_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, (ax, bx, cx) = style.new(1, 3, figsize=(12.6, 4.2))
    h, v, hs, vs = d["h"], d["vbar"], d["h_s"], d["vbar_s"]
    C = d["fold_coefficient"]
    ax.loglog(h, v, "-", color=style.COLORS[0], lw=2.4, label=r"$\bar v = J/h$, Eqs. (8)-(10)")
    near = h <= 2.5 * hs
    ax.loglog(h[near], d["fold_law"][near], "--", color=style.COLORS[5], lw=1.8,
              label=rf"fold: $\bar v_s + {C:.3f}\,(h - h_s)^{{1/2}}$")
    ax.loglog(d["h_deep"], d["deep"], "-.", color=style.COLORS[4], lw=1.8,
              label=r"deep chute: $h^2/3 - M_0 h + 2M_1 - M_2/h$")
    ax.scatter([hs], [vs], marker="o", s=36, facecolor="white", edgecolor="k", zorder=5,
               label=rf"onset $h_s = {hs:.3f}$: jump to $\bar v_s = {vs:.3f}$")
    _plain_log_ticks(ax, [3, 5, 10, 20, 40, 60])
    ax.set_xlabel(r"layer depth $h$ (units of $\sqrt{D/a}$)")
    ax.set_ylabel(r"mean velocity $\bar v$ (units of $(g\sin\varphi/\eta)\,D/a$)")
    ax.set_title(rf"(a) mean velocity, flowing branch, $\delta = {d['delta']:g}$", fontsize=9.5)
    ax.legend(loc="upper left", fontsize=7.5)
    dh = h - hs
    bx.loglog(dh, v - vs, "-", color=style.COLORS[0], lw=2.4, label=r"$\bar v - \bar v_s$")
    small = dh <= 0.5 * hs
    bx.loglog(dh[small], C * dh[small] ** 0.5, "--", color=style.COLORS[5], lw=1.8,
              label=rf"fold: ${C:.3f}\,(h - h_s)^{{1/2}}$")
    bx.loglog(d["h_deep"] - hs, d["deep"] - vs, "-.", color=style.COLORS[4], lw=1.8,
              label=r"deep chute ($\propto h^2$) $- \bar v_s$")
    bx.set_xlabel(r"$h - h_s$ (units of $\sqrt{D/a}$)")
    bx.set_ylabel(r"$\bar v - \bar v_s$ (units of $(g\sin\varphi/\eta)\,D/a$)")
    bx.set_title("(b) the increment: exponent 1/2, then 2", fontsize=9.5)
    bx.legend(loc="upper left", fontsize=7.5)
    cx.semilogx(h / hs, d["exponent_increment"], "-", color=style.COLORS[1], lw=2.2,
                label=r"$d\log(\bar v - \bar v_s)/d\log(h - h_s)$")
    cx.semilogx(h / hs, d["exponent"], "--", color=style.COLORS[4], lw=2.2,
                label=r"$d\log\bar v/d\log h$")
    for y, txt, x_txt in ((0.5, "1/2 (fold)", 8.0), (1.5, "3/2 (Pouliquen)", 1.02),
                          (2.0, "2 (deep chute)", 1.02)):
        cx.axhline(y, color="0.4", lw=0.8, ls=":")
        cx.text(x_txt, y + 0.05, txt, fontsize=8, color="0.25")
    cx.set_ylim(0.0, 4.0)
    _plain_log_ticks(cx, [1, 2, 5, 10, 20])
    cx.set_xlabel(r"$h/h_s$ (dimensionless)")
    cx.set_ylabel("local exponent (dimensionless)")
    cx.set_title("(c) local exponents", fontsize=9.5)
    cx.legend(loc="upper right", fontsize=7.5)
    fig.tight_layout()
    return fig


@figure("mean-velocity", "Mean velocity vbar(h) with the fold law (h - h_s)^{1/2} and the "
        "deep-chute law h^2", claims=("mean-velocity-scaling", "deep-chute"), needs="theory")
def make_mean_velocity(outdir: Path, **kw) -> list[Path]:
    """Write mean-velocity.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`mean_velocity_data`.

    Returns:
        The files written.
    """
    return style.save(draw_mean_velocity(mean_velocity_data(**kw)), outdir, "mean-velocity")


# ============================================================================ Pouliquen


def pouliquen_data() -> dict:
    """The pouliquen-collapse claim's curves vbar/sqrt(g h) against h/h_s.

    At h/h_s = ``POULIQUEN_X`` for delta in ``BRANCH_DELTAS`` of
    :mod:`verification.studies.pouliquen`
    (:func:`verification.studies.pouliquen.pouliquen_curves`): with sin(varphi) from
    tan(varphi) = phi_0 + delta (phi_1 - phi_0) for glass beads, and with sin(varphi) = 1.

    Returns:
        A dict: the abscissae ``x``, the ``deltas``, h_s and sin(varphi) of each delta, the
        ``varying`` and ``constant`` curves and the constants of the study.
    """
    from theory import flow_scalings as fs
    from verification.studies import pouliquen as sc

    varying = sc.pouliquen_curves(sc.sin_varphi)
    const = sc.pouliquen_curves(lambda _d: 1.0)
    deltas = [float(k) for k in varying["curves"]]
    return {"x": np.asarray(sc.POULIQUEN_X, dtype=float), "deltas": deltas,
            "h_s": {d: float(fs.flowing_branch(d).h_s) for d in deltas},
            "sin_varphi": {d: float(sc.sin_varphi(d)) for d in deltas},
            "varying": varying, "constant": const, "phi0": sc.PHI0, "phi1": sc.PHI1,
            "beta_pouliquen": sc.BETA_POULIQUEN}


def draw_pouliquen(d: dict):
    """vbar/sqrt(g h) against h/h_s, one curve per delta, with a slope-1 guide.

    Left sin(varphi) from the angle, right constant; the guide is Pouliquen's straight line.

    Args:
        d: :func:`pouliquen_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, axes = style.new(1, 2, figsize=(9.0, 4.3))
    x = d["x"]
    panels = ((d["varying"], r"$\sin\varphi$ from $\tan\varphi = \phi_0 + \delta(\phi_1 - "
               r"\phi_0)$ (glass beads)"),
              (d["constant"], r"$\sin\varphi$ held constant ($= 1$)"))
    for ax, (cv, title) in zip(axes, panels, strict=True):
        for k, dl in enumerate(d["deltas"]):
            y = np.asarray(cv["curves"][dl], dtype=float)
            ax.loglog(x, y, color=style.COLORS[k % len(style.COLORS)],
                      ls=LINESTYLES[k % len(LINESTYLES)], marker=style.MARKERS[k],
                      ms=4, markevery=2, lw=1.5, label=rf"$\delta = {dl:g}$")
        y_low = min(float(np.asarray(c, dtype=float)[0]) for c in cv["curves"].values())
        ax.loglog(x, 0.5 * y_low * x / x[0], "k-", lw=1.0,  # below every curve
                  label=r"Pouliquen's law: $\propto h/h_s$ (slope 1)")
        ax.set_ylabel(r"$\bar v/\sqrt{g h}$ (dimensionless, $g = \eta = 1$)")
        ax.set_xlabel(r"$h/h_s$ (dimensionless)")
        ax.set_title(title, fontsize=9)
        ax.text(0.97, 0.04, "max/min over $\\delta$ at fixed $h/h_s$: "
                f"{cv['spread_min']:.2f}-{cv['spread_max']:.2f}",
                transform=ax.transAxes, ha="right", fontsize=8.5)
        ax.set_xticks([1.5, 2, 3, 4, 5])
        ax.set_xticklabels(["1.5", "2", "3", "4", "5"])
        ax.minorticks_off()
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8,
               frameon=False)
    fig.suptitle("Pouliquen's normalisation does not collapse the model's flowing branches",
                 fontsize=10)
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return fig


@figure("pouliquen", "Pouliquen's normalisation vbar/sqrt(gh) against h/h_s for several "
        "delta: no collapse", claims=("pouliquen-collapse",), needs="theory")
def make_pouliquen(outdir: Path, **kw) -> list[Path]:
    """Write pouliquen.png/.pdf.

    Args:
        outdir: the report folder.
        **kw: keywords of :func:`pouliquen_data` (it takes none).

    Returns:
        The files written.
    """
    return style.save(draw_pouliquen(pouliquen_data(**kw)), outdir, "pouliquen")
