"""The avalanche figures of the paper (Figs. 3-4) and the ones beside them, from the A-h runs.

``avalanche-A`` and ``avalanche-B`` are Figs. 3 and 4 of the paper, the triangular avalanche
of point A and the uphill avalanche of point B, drawn as the paper draws them (grey-coded
layer thickness h on one linear scale for the three panels). Beside them ``avalanche-fields``
(the amplitude A of Eq. 12 beside h), ``trace-angle`` (the trace of point A and its fitted
opening angle psi, the inset of Fig. 2) and ``avalanche-edges`` (the edges of the active zone
against time). The runs are the cached ones of :mod:`verification.studies.runs`.

Every ``*_data`` function takes ``dx`` (default 1/3, the paper's 1200 x 600 grid) or a
``spec`` (any :class:`verification.studies.runs.RunSpec`, e.g. a small grid in the tests)
and returns the numbers that are drawn; ``draw_*`` turns them into a figure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import style
from .registry import figure

__all__ = ["PAPER_DX", "TRACE_T", "POINT_NAMES", "PAPER_FIG", "CLAIMS_SNAP", "snapshot_data",
           "fields_data", "trace_data", "edges_data", "draw_snapshots", "draw_fields",
           "draw_trace", "draw_edges", "make_a", "make_b", "make_fields", "make_trace",
           "make_edges"]

PAPER_DX = 1 / 3
TRACE_T = 200.0  # the kept field of point A (dx = 1/3) nearest the time its front has run 200
POINT_NAMES = {"A": "triangular avalanche, point A", "B": "uphill avalanche, point B"}
PAPER_FIG = {"A": "Fig. 3", "B": "Fig. 4"}
CLAIMS_SNAP = {"A": ("avalanche-triangular", "front-thickening"),
               "B": ("avalanche-uphill", "front-thickening")}


def _spec(point: str, dx: float, spec=None):
    if spec is not None:
        return spec
    from verification.studies.specs import paper_spec

    return paper_spec(point, dx)


def _params_text(p) -> str:
    return (rf"$\alpha$ = {p.alpha:g}, $\beta$ = {p.beta:g}, $\delta_0$ = {p.delta0:g}, "
            rf"$h_0$ = {p.h0:g}")


def _grid_text(p) -> str:
    return f"{p.Lx:g} x {p.Ly:g} on {p.nx} x {p.ny} cells"


# --------------------------------------------------------------------------- data
def snapshot_data(point: str = "A", dx: float = PAPER_DX, spec=None) -> dict:
    """The kept fields of the paper's run of ``point`` (or of ``spec``).

    Args:
        point: "A" or "B".
        dx: the grid spacing of the paper's run (:func:`verification.studies.specs.paper_spec`).
        spec: a run spec to use instead of the paper's run.

    Returns:
        A dict: the kept times, h and A per time, the shared ranges of h and of A over the
        panels, the domain ``extent``, the parameters, the trigger and the run's name.
    """
    from verification.studies import runs as R

    run = R.run(_spec(point, dx, spec))
    p = run.spec.params
    times = [float(t) for t in run.spec.field_times]
    pairs = [run.field(t) for t in times]
    A = [a for a, _ in pairs]
    h = [hh for _, hh in pairs]
    return {"point": point, "times": times, "A": A, "h": h,
            "h_range": (float(min(x.min() for x in h)), float(max(x.max() for x in h))),
            "A_range": (float(min(x.min() for x in A)), float(max(x.max() for x in A))),
            "extent": (0.0, p.Lx, 0.0, p.Ly), "params": p, "trigger": R.trigger_xy(p),
            "name": run.spec.name}


def fields_data(dx: float = PAPER_DX, specs: dict | None = None) -> dict:
    """:func:`snapshot_data` of both points.

    Args:
        dx: the grid spacing of the paper's runs.
        specs: point -> a run spec to use instead of the paper's run.

    Returns:
        ``{"A": snapshot_data("A"), "B": snapshot_data("B")}``.
    """
    specs = specs or {}
    return {pt: snapshot_data(pt, dx, specs.get(pt)) for pt in ("A", "B")}


def trace_data(dx: float = PAPER_DX, t: float | None = None, spec=None) -> dict:
    """The trace of point A at the kept time ``t``, its edges and the opening-angle fit.

    The same method as the run's diagnostics (:func:`numerics.avalanche.diagnostics.summary`),
    so ``fit.psi_deg`` equals the diagnostic row's psi at ``t``.

    Args:
        dx: the grid spacing of the paper's run.
        t: a kept field time; None: the kept time nearest to the one at which the front has
            run 200 downhill (the last kept time if it never does), t = 200
            (``TRACE_T``) for the paper's run.
        spec: a run spec to use instead of the paper's run.

    Returns:
        A dict: ``t``, h, A, the trace ``mask`` and its ``level``, the ``edges``, the
        ``fit`` (:func:`numerics.avalanche.diagnostics.opening_angle`), the grid, the
        trigger, the diagnostic ``row`` at ``t`` and ``travel``, the claims' psi when the
        front has run 200 downhill (:func:`verification.studies.specs.psi_at_travel`).
    """
    from numerics.avalanche import diagnostics as dg
    from verification.studies import runs as R
    from verification.studies.specs import TRAVEL, psi_at_travel

    run = R.run(_spec("A", dx, spec))
    p = run.spec.params
    travel = psi_at_travel(run)
    if t is None:
        kept = [float(x) for x in run.fields.t]
        t = kept[-1] if travel["t"] is None else min(kept, key=lambda x: abs(x - travel["t"]))
    A, h = run.field(t)
    grid = run.grid()
    x_t, y_t = R.trigger_xy(p)
    tr = dg.trace(h, p.h0, grid)
    edges = dg.trace_edges(h, tr.level, grid, y_t, mask=tr.mask)
    fit = dg.opening_angle(edges)
    row = next(r for r in run.rows if abs(r["t"] - t) < 1e-9)
    return {"t": t, "h": h, "A": A, "mask": tr.mask, "level": tr.level, "h0": p.h0,
            "edges": edges, "fit": fit, "x": grid.x(p.nx), "y": grid.y(p.ny),
            "extent": (0.0, p.Lx, 0.0, p.Ly), "trigger": (x_t, y_t), "row": row,
            "travel": travel, "travel_length": TRAVEL, "params": p,
            "name": run.spec.name}


def edges_data(dx: float = PAPER_DX, specs: dict | None = None) -> dict:
    """The edges of the active zone against time for points A and B.

    Args:
        dx: the grid spacing of the paper's runs.
        specs: point -> a run spec to use instead of the paper's run.

    Returns:
        Point -> a dict: the diagnostic times, the upper and lower edges of A > A_TOL (NaN
        where no cell is active), the trigger x, the uphill margin of the type criterion,
        the outflow boundary x = Lx, the active level, the parameters and the run's name.
    """
    from verification.studies import runs as R
    from verification.studies.specs import margin_of

    specs = specs or {}
    out = {}
    for pt in ("A", "B"):
        run = R.run(_spec(pt, dx, specs.get(pt)))
        p = run.spec.params
        out[pt] = {"t": run.times, "upper": run.column("upper_edge"),
                   "lower": run.column("lower_edge"), "x_trigger": R.trigger_xy(p)[0],
                   "margin": margin_of(p), "Lx": p.Lx, "a_tol": R.A_TOL, "params": p,
                   "name": run.spec.name}
    return out


# --------------------------------------------------------------------------- drawing
def _field_axes(ax, extent, last_row: bool, ylabel: str = "y (across, dimensionless)") -> None:
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_ylabel(ylabel)
    if last_row:
        ax.set_xlabel("x (downhill, dimensionless)")
    else:
        ax.tick_params(labelbottom=False)


def draw_snapshots(d: dict):
    """Fig. 3 / Fig. 4 of the paper: grey-coded h, one linear scale for the three panels.

    Args:
        d: :func:`snapshot_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    n = len(d["times"])
    p = d["params"]
    fig, axes = style.new(n, 1, figsize=(6.4, 2.55 * n + 1.0), squeeze=False,
                          layout="constrained")
    lo, hi = d["h_range"]
    im = None
    for k, (ax, t, h) in enumerate(zip(axes[:, 0], d["times"], d["h"], strict=True)):
        im = ax.imshow(h, origin="lower", extent=d["extent"], cmap=style.H_CMAP, vmin=lo,
                       vmax=hi, interpolation="antialiased")
        ax.plot(*d["trigger"], marker="+", color=style.COLORS[1], ms=9, mew=1.8,
                label="trigger" if k == 0 else None)
        ax.text(0.01, 0.97, f"({'abc'[k] if k < 3 else k}) t = {t:g}", transform=ax.transAxes,
                ha="left", va="top", fontsize=10,
                bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "alpha": 0.85,
                      "edgecolor": "none"})
        _field_axes(ax, d["extent"], k == n - 1)
    axes[0, 0].legend(loc="upper right", fontsize=8, framealpha=0.85)
    cb = fig.colorbar(im, ax=axes[:, 0], shrink=0.6, pad=0.02)
    cb.set_label("h (dimensionless)")
    h0 = d["params"].h0
    cb.ax.axhline(h0, color=style.COLORS[1], lw=2.0)
    cb.ax.text(-0.15, h0, f"$h_0$ = {h0:g}", transform=cb.ax.get_yaxis_transform(),
               va="center", ha="right", fontsize=8)
    pt = d["point"]
    fig.suptitle(f"{PAPER_FIG[pt]}: {POINT_NAMES[pt]} ({_params_text(p)})\n"
                 f"layer thickness h, {_grid_text(p)}; one linear grey scale for all panels: "
                 f"black h = {lo:.2f}, white h = {hi:.2f}", fontsize=9.5)
    return fig


def draw_fields(d: dict):
    """A beside h at the kept times of both avalanches; one scale per field and avalanche.

    Args:
        d: :func:`fields_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    import matplotlib.pyplot as plt

    with plt.rc_context(style.RC):
        fig = plt.figure(figsize=(8.6, 13.6), layout="constrained")
    subs = fig.subfigures(2, 1, hspace=0.02)
    for sub, pt in zip(subs, ("A", "B"), strict=True):
        s = d[pt]
        n = len(s["times"])
        axes = sub.subplots(n, 2, squeeze=False)
        ims = [None, None]
        for k, t in enumerate(s["times"]):
            for c, (field, cmap, rng) in enumerate((("A", style.A_CMAP, s["A_range"]),
                                                    ("h", style.H_CMAP, s["h_range"]))):
                ax = axes[k, c]
                ims[c] = ax.imshow(s[field][k], origin="lower", extent=s["extent"], cmap=cmap,
                                   vmin=rng[0], vmax=rng[1], interpolation="antialiased")
                ax.text(0.01, 0.97, f"{field}, t = {t:g}", transform=ax.transAxes, ha="left",
                        va="top", fontsize=9,
                        bbox={"boxstyle": "round,pad=0.2", "facecolor": "white",
                              "alpha": 0.85, "edgecolor": "none"})
                _field_axes(ax, s["extent"], k == n - 1,
                            "y (dimensionless)" if c == 0 else "")
        for c, label in enumerate(("A (amplitude of Eq. 12, dimensionless)",
                                   "h (dimensionless)")):
            cb = sub.colorbar(ims[c], ax=axes[:, c], location="bottom", shrink=0.8,
                              pad=0.01, aspect=30)
            cb.set_label(label)
        p = s["params"]
        sub.suptitle(f"{PAPER_FIG[pt]}: {POINT_NAMES[pt]} ({_params_text(p)}); "
                     f"A in [{s['A_range'][0]:.2f}, {s['A_range'][1]:.2f}], "
                     f"h in [{s['h_range'][0]:.2f}, {s['h_range'][1]:.2f}]", fontsize=10)
    return fig


def draw_trace(d: dict):
    """The trace of point A, its edges and the fitted edge lines with psi (Fig. 2 inset).

    Args:
        d: :func:`trace_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    import matplotlib.patheffects as pe

    fit, e, p = d["fit"], d["edges"], d["params"]
    fig, ax = style.new(figsize=(8.6, 3.9), layout="constrained")
    mask = d["mask"]
    cols = np.flatnonzero(mask.any(axis=0))
    rows = np.flatnonzero(mask.any(axis=1))
    x, y = d["x"], d["y"]
    pad = 12.0
    x0, x1 = max(x[cols[0]] - pad, 0.0), min(x[cols[-1]] + 2 * pad, d["extent"][1])
    y0, y1 = max(y[rows[0]] - pad, 0.0), min(y[rows[-1]] + pad, d["extent"][3])
    h = d["h"]
    im = ax.imshow(h, origin="lower", extent=d["extent"], cmap=style.H_CMAP,
                   vmin=float(h.min()), vmax=float(h.max()), interpolation="antialiased")
    ax.contour(x, y, mask.astype(float), levels=[0.5], colors=[style.COLORS[2]],
               linewidths=1.0)
    ax.plot([], [], color=style.COLORS[2], lw=1.0,
            label=rf"trace: $h < h_0 - $tol = {d['level']:.2f}")
    ok = e.valid
    ax.plot(e.x[ok], e.upper[ok], ".", ms=2.5, color=style.COLORS[1], label="upper edge")
    ax.plot(e.x[ok], e.lower[ok], ".", ms=2.5, color=style.COLORS[6], label="lower edge")
    stroke = [pe.Stroke(linewidth=4.0, foreground="white"), pe.Normal()]
    xa, ya = fit.apex
    xr = np.array(fit.x_range)
    for f, col, name in ((fit.upper, style.COLORS[5], "upper"),
                         (fit.lower, style.COLORS[4], "lower")):
        ax.plot(xr, f.intercept + f.slope * xr, "-", color=col, lw=2.0, path_effects=stroke,
                label=f"{name} fit: slope {f.slope:+.3f} $\\pm$ {f.slope_se:.3f}")
        if math.isfinite(xa) and x0 <= xa <= xr[0]:
            xx = np.array([xa, xr[0]])
            ax.plot(xx, f.intercept + f.slope * xx, "--", color=col, lw=1.2,
                    path_effects=stroke)
    for xv in xr:
        ax.axvline(xv, color="0.55", ls=":", lw=1.0)
    ax.plot([], [], color="0.55", ls=":", label=f"fitted x range {xr[0]:.0f}-{xr[1]:.0f}")
    ax.plot([], [], " ", label=rf"$\psi$ = {fit.psi_deg:.1f} $\pm$ {fit.psi_se_deg:.1f} deg"
            rf" (halves differ {fit.curvature_deg:+.1f})")
    tv = d["travel"]
    trav = (f"the front never ran {d['travel_length']:g} downhill" if tv["t"] is None else
            rf"claims' $\psi$ (front run {d['travel_length']:g} downhill, t = {tv['t']:g}, "
            f"field not kept):\n{tv['psi_deg']:.1f} $\\pm$ {tv['psi_se_deg']:.1f} deg")
    ax.plot([], [], " ", label=trav)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (downhill, dimensionless)")
    ax.set_ylabel("y (across, dimensionless)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False,
              ncol=2)
    cb = fig.colorbar(im, ax=ax, location="right", shrink=0.7, pad=0.02)
    cb.set_label("h (dimensionless)")
    lower = d["row"].get("lower_edge")
    front = "" if lower is None else f", front at x = {lower:.0f}"
    fig.suptitle(rf"Opening angle $\psi$ of the trace, point A ({_params_text(p)})"
                 f"\nkept field t = {d['t']:g}{front}; {_grid_text(p)}", fontsize=9.5)
    return fig


def draw_edges(d: dict):
    """Upper and lower edges of the active zone A > 0.02 against time, A and B.

    Args:
        d: :func:`edges_data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, axes = style.new(1, 2, figsize=(9.0, 4.2), sharey=True, layout="constrained")
    for ax, pt in zip(axes, ("A", "B"), strict=True):
        s = d[pt]
        t, up, lo = s["t"], s["upper"], s["lower"]
        ax.fill_between(t, up, lo, where=np.isfinite(up) & np.isfinite(lo), color="0.88",
                        label=f"active zone A > {s['a_tol']:g}")
        ax.plot(t, lo, "-v", ms=4, color=style.COLORS[5], label="lower edge (downhill front)")
        ax.plot(t, up, "-^", ms=4, color=style.COLORS[4], label="upper edge (uphill end)")
        xt, m = s["x_trigger"], s["margin"]
        # the uphill criterion (EdgeHistory.moves_uphill): the upper edge ends below both
        # x_trigger - margin and its own start - margin; the lower of the two binds
        u0 = next((float(u) for u in up if np.isfinite(u)), xt)
        x_crit = min(xt, u0) - m
        ax.axhline(xt, color="k", ls="--", lw=1.0, label=f"trigger x = {xt:g}")
        ax.axhline(x_crit, color="k", ls=":", lw=1.0,
                   label=f"x = {x_crit:.1f}: upper-edge start - margin {m:.2f} "
                   "(uphill criterion)")
        ax.axhline(s["Lx"], color="0.4", ls="-.", lw=1.0, label=f"outflow x = {s['Lx']:g}")
        ax.set_xlabel("t (dimensionless)")
        ax.set_title(f"{PAPER_FIG[pt]}: {POINT_NAMES[pt]}\n{_params_text(s['params'])}",
                     fontsize=9)
        ax.set_xlim(t[0], t[-1])
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("x (downhill, dimensionless)")
    axes[0].set_ylim(0.0, max(d["A"]["Lx"], d["B"]["Lx"]) * 1.04)
    axes[0].legend(loc="upper left", fontsize=7.5, framealpha=0.9)
    fig.suptitle("Edges of the active zone: B's upper edge moves uphill past the trigger, "
                 f"A's does not ({_grid_text(d['A']['params'])})", fontsize=9.5)
    return fig


# --------------------------------------------------------------------------- registration
@figure("avalanche-A", "Fig. 3: triangular avalanche (point A), grey-coded h at t = 50, 200, "
        "250", claims=CLAIMS_SNAP["A"], needs="A-h runs")
def make_a(outdir: Path) -> list[Path]:
    """Write fig3-avalanche-A (figure ``avalanche-A``, Fig. 3).

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_snapshots(snapshot_data("A")), outdir, "fig3-avalanche-A")


@figure("avalanche-B", "Fig. 4: uphill avalanche (point B), grey-coded h at t = 40, 100, 180",
        claims=CLAIMS_SNAP["B"], needs="A-h runs")
def make_b(outdir: Path) -> list[Path]:
    """Write fig4-avalanche-B (figure ``avalanche-B``, Fig. 4).

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_snapshots(snapshot_data("B")), outdir, "fig4-avalanche-B")


@figure("avalanche-fields", "A beside h for the avalanches of points A and B",
        claims=("avalanche-triangular", "avalanche-uphill"), needs="A-h runs")
def make_fields(outdir: Path) -> list[Path]:
    """Write the ``avalanche-fields`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_fields(fields_data()), outdir, "avalanche-fields")


@figure("trace-angle", "Trace of point A, its edges and the fitted opening angle psi",
        claims=("avalanche-triangular", "opening-angle"), needs="A-h runs")
def make_trace(outdir: Path) -> list[Path]:
    """Write the ``trace-angle`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_trace(trace_data()), outdir, "trace-angle")


@figure("avalanche-edges", "Upper and lower edges of the active zone against time, A and B",
        claims=("avalanche-triangular", "avalanche-uphill"), needs="A-h runs")
def make_edges(outdir: Path) -> list[Path]:
    """Write the ``avalanche-edges`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw_edges(edges_data()), outdir, "avalanche-edges")
