"""The model against experiments on glass beads (the claims of verification.claims.experiments).

Four figures of the model calibrated to published h_stop laws
(:mod:`verification.studies.experiments`): ``hstop-vs-experiment`` (the laws, the model's
fits ell h_s of Eq. 8 and their residuals), ``hstart-prediction`` (h_start predicted as
ell h_c of Eq. 7 from the h_stop fit alone), ``flow-rule`` (the Froude number against
h / h_stop beside the measured flow rule) and ``types-physical`` (the A-h runs by avalanche
type in physical coordinates). Each has a ``draw_*`` function and a registered ``make_*``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["CLAIMS", "KIND_STYLE", "draw_hstop", "draw_hstart", "draw_flow_rule", "draw_types",
           "make_hstop", "make_hstart", "make_flow_rule", "make_types"]

CLAIMS = ("hstop-shape", "hstart-prediction", "flow-rule", "daerr-douady-types")
KIND_STYLE = {"triangular": ("^", 2), "uphill": ("s", 5), "none": ("x", 0)}


def _laws_and_fits():
    from theory import experiments as E
    from verification.studies import experiments as X

    return E, X, X.calibrations()


def draw_hstop():
    """h_stop / d against theta: each law, the model's fit to it, the peer model; residuals.

    The upper panel: each law over its range (solid), the model's fit ell h_s(delta(theta))
    (dashed), the nonlocal-fluidity peer curve (dotted); the lower one: the residuals
    log(model / law) against h_stop / d with the laws' scatter band.

    Returns:
        The matplotlib figure.
    """
    E, X, cals = _laws_and_fits()
    fig, (ax, bx) = style.new(2, 1, figsize=(6.4, 6.6),
                              gridspec_kw={"height_ratios": [3, 2]})
    for k, (lid, cal) in enumerate(cals.items()):
        L, m = E.law(lid), cal.material
        th = np.linspace(*L.theta_range(), 80)
        c = style.COLORS[(k + 1) % len(style.COLORS)]
        lab = lid + ("" if L.basis else " (sensitivity)")
        ax.semilogy(th, L.h_stop(th) / L.d, "-", color=c, lw=2, label=lab)
        ax.semilogy(th, m.h_stop(th) / L.d, "--", color=c, lw=1.4)
        bx.semilogx(np.exp(cal.log_law), cal.residuals, "o-" if L.basis else "o:", color=c,
                    ms=3.5, mfc="white" if not L.basis else c)
    peer = E.peer_model()
    th = np.linspace(21.9, 28.6, 60)
    ax.semilogy(th, peer.h_stop_over_d(th), ":", color="0.4", lw=1.5,
                label="nonlocal fluidity (peer model)")
    ax.set_xlabel(r"$\theta$ (deg)")
    ax.set_ylabel(r"$h_{stop}/d$")
    ax.set_title("h_stop: published laws (solid) and the model's best fits (dashed)")
    ax.legend(fontsize=7)
    from theory.calibration import LAW_SCATTER

    bx.axhspan(-LAW_SCATTER, LAW_SCATTER, color="0.9", label="the laws' scatter")
    bx.axhline(0, color="k", lw=0.6)
    bx.set_xlabel(r"$h_{stop}/d$ of the law")
    bx.set_ylabel(r"$\log(h_s^{model}/h_{stop}^{law})$")
    bx.legend(fontsize=7)
    return fig


def draw_hstart():
    """The h_start law predicted from the h_stop fit alone, and the divergence angles.

    Returns:
        The matplotlib figure.
    """
    E, X, _ = _laws_and_fits()
    sp = X.start_prediction()
    L, m = E.law(sp.law_id), X.calibration(sp.law_id).material
    fig, ax = style.new(figsize=(6.4, 4.6))
    th = np.linspace(L.theta1 + 0.05, 30.0, 300)
    ok = (th > L.theta1) & (th < L.theta2)
    ax.semilogy(th[ok], L.h_stop(th[ok]) / L.d, "-", color=style.COLORS[4], lw=2,
                label="h_stop law (fitted)")
    ts = np.tan(np.radians(th))
    st = (ts > L.tan_start) & (ts < L.tan_start + L.tan2 - L.tan1)
    ax.semilogy(th[st], L.h_start(th[st]) / L.d, "-", color=style.COLORS[5], lw=2,
                label="h_start law (measured, not fitted)")
    fl = m.delta(th) > 0.5
    ax.semilogy(th[fl], m.h_stop(th[fl]) / L.d, "--", color=style.COLORS[4], lw=1.4,
                label=r"model $\ell h_s$")
    up = m.delta(th) > 1.0
    ax.semilogy(th[up], m.h_start(th[up]) / L.d, "--", color=style.COLORS[5], lw=1.4,
                label=r"model $\ell h_c$ (predicted)")
    ax.axvline(sp.theta_start_law, color=style.COLORS[5], lw=0.8, ls=":")
    ax.axvspan(sp.theta_one - 2 * sp.theta_one_se, sp.theta_one + 2 * sp.theta_one_se,
               color=style.COLORS[5], alpha=0.12, label=r"model divergence $\pm 2\sigma$")
    ax.set_ylim(0.5, 60)
    ax.set_xlabel(r"$\theta$ (deg)")
    ax.set_ylabel(r"$h/d$")
    ax.set_title(f"{sp.law_id}: h_start predicted from the h_stop fit alone")
    ax.legend(fontsize=7)
    return fig


def draw_flow_rule():
    """Fr = u / sqrt(g h cos theta) against h / h_stop: the measured rule and the model.

    Returns:
        The matplotlib figure.
    """
    _, X, _ = _laws_and_fits()
    fr = X.flow_rule()
    fig, ax = style.new(figsize=(6.4, 4.6))
    r = np.asarray(fr.ratios)
    ax.loglog(r, fr.beta * r, "k-", lw=2, label=rf"measured: Fr $= {fr.beta:g}\,h/h_{{stop}}$")
    for k, (t, row) in enumerate(zip(fr.angles, fr.fr_model, strict=True)):
        y = np.array([np.nan if v is None else v for v in row])
        ax.loglog(r, y, "o--", ms=3.5, color=style.COLORS[(k + 1) % 8],
                  label=rf"model, $\theta = {t:.1f}^\circ$")
    p = fr.eta_point
    ax.plot([p["h_over_hstop"]], [fr.beta * p["h_over_hstop"]], "k*", ms=11,
            label=rf"$\eta$ fitted here ($\theta = {p['theta']:.1f}^\circ$)")
    ax.set_xlabel(r"$h/h_{stop}$")
    ax.set_ylabel(r"Fr $= u/\sqrt{g h \cos\theta}$")
    ax.set_title("Flow rule: the model does not collapse on Fr = beta h / h_stop")
    ax.legend(fontsize=7)
    return fig


def draw_types():
    """The A-h runs by avalanche type in (theta, h / d) over the laws and the model's band.

    Returns:
        The matplotlib figure.
    """
    E, X, _ = _laws_and_fits()
    pts = X.type_points()
    L = E.law(X.TYPE_LAW)
    m = X.material(X.TYPE_LAW)
    fig, ax = style.new(figsize=(6.4, 4.6))
    th = np.linspace(*L.theta_range(), 200)
    ax.plot(th, L.h_stop(th) / L.d, "-", color=style.COLORS[4], lw=2,
            label=f"{L.id} h_stop law")
    S = E.law(X.START_LAW)
    ts = np.tan(np.radians(th))
    st = (ts > S.tan_start) & (ts < S.tan_start + S.tan2 - S.tan1)
    ax.plot(th[st], S.h_start(th[st]) / S.d, "-", color=style.COLORS[5], lw=2,
            label=f"{S.id} h_start law")
    ax.plot(th, m.h_stop(th) / L.d, "--", color=style.COLORS[4], lw=1.2,
            label=r"model $\ell h_s$")
    up = m.delta(th) > 1.0
    ax.plot(th[up], m.h_start(th[up]) / L.d, "--", color=style.COLORS[5], lw=1.2,
            label=r"model $\ell h_c$")
    for kind, (mk, c) in KIND_STYLE.items():
        sel = [p for p in pts if p.kind == kind]
        if sel:
            ax.plot([p.theta for p in sel], [p.h_over_d for p in sel], mk, ms=8,
                    color=style.COLORS[c], mfc="none" if kind == "none" else style.COLORS[c],
                    ls="none", label=f"A-h run: {kind}")
    ax.set_yscale("log")
    ax.set_ylim(0.8, 30)
    ax.set_xlabel(r"$\theta$ (deg)")
    ax.set_ylabel(r"$h/d$")
    ax.set_title(f"Avalanche types in physical coordinates (beta = {pts[0].beta:.3g}, "
                 f"alpha = {pts[0].alpha:g})")
    ax.legend(fontsize=7, loc="upper right")
    return fig


@figure("hstop-vs-experiment", "h_stop laws of glass beads and the model's fits",
        claims=("hstop-shape",), needs="theory")
def make_hstop(outdir: Path) -> list[Path]:
    """Write the ``hstop-vs-experiment`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_hstop(), outdir, "hstop-vs-experiment")


@figure("hstart-prediction", "h_start predicted from the h_stop fit",
        claims=("hstart-prediction",), needs="theory")
def make_hstart(outdir: Path) -> list[Path]:
    """Write the ``hstart-prediction`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_hstart(), outdir, "hstart-prediction")


@figure("flow-rule", "The flow rule Fr = beta h / h_stop and the model",
        claims=("flow-rule",), needs="theory")
def make_flow_rule(outdir: Path) -> list[Path]:
    """Write the ``flow-rule`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_flow_rule(), outdir, "flow-rule")


@figure("types-physical", "Avalanche types in (theta, h/d)",
        claims=("daerr-douady-types",), needs="A-h runs")
def make_types(outdir: Path) -> list[Path]:
    """Write the ``types-physical`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_types(), outdir, "types-physical")
