"""``opening-angle``: the opening angle psi of the triangular trace (Fig. 2 inset).

From the long-domain study :mod:`verification.studies.opening_angle`: how psi settles as the
front travels, for point A's triggers, and the settled psi(delta0) on two lines through the
bistable band with the fitted linear and power laws. :func:`data` runs (or reads from the
cache) the variant's runs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verification.studies import opening_angle as OA

from . import style
from .registry import figure

__all__ = ["data", "draw", "make"]


def _profile(rd: OA.Reading) -> dict:
    prof = OA.growth_profile(rd.rows)
    return {"a0": rd.a0, "width": rd.width, "settled": rd.settle.settled,
            "travel": [g.hi for g in prof], "psi": [g.psi_deg for g in prof],
            "se": [g.se_deg for g in prof], "rows_travel": rd.rows.travel.tolist(),
            "psi_fit": rd.rows.psi_fit.tolist()}


def _line(readings) -> list[dict]:
    return [{"delta0": r.delta0, "h0": r.h0, "kind": r.kind, "psi": r.settle.psi_deg,
             "err": r.settle.psi_error, "settled": r.settle.settled} for r in readings]


def data(var: str | None = None) -> dict:
    """The opening-angle study's numbers (runs what is not cached).

    Args:
        var: the study's variant (:mod:`verification.studies.scale`); None: the current one.

    Returns:
        A dict: the variant, the domain, the travel window, the resolution error, the band
        position ``q``, the triggers' growth profiles, the two lines' settled readings, the
        fitted laws and the band at h0 = 3.
    """
    st = OA.study(var)
    return {"variant": st.variant, "domain": st.domain, "window": OA.WINDOW,
            "resolution_error": st.resolution.error, "q": OA.Q_BAND,
            "triggers": [_profile(r) for r in st.triggers], "h0_line": _line(st.h0_line),
            "band_line": _line(st.band_line), "laws": st.laws(), "band": st.band_h0}


def _law_curve(ax, law: dict, color: str, x: np.ndarray) -> None:
    lin, pw = law.get("linear"), law.get("power", {})
    if lin:
        ax.plot(x, lin["a"] + lin["b"] * x, "-", color=color, lw=1,
                label=f"linear, p = {lin['p']:.2g}")
    if "c" in pw:
        u = np.clip(x - pw["x_lo"], 1e-9, None)
        ax.plot(x, pw["c"] * u ** pw["p_exp"], ":", color=color, lw=1.3,
                label=f"power {pw['p_exp']:.2f}, p = {pw['p']:.2g}")


def draw(d: dict):
    """Left: psi against the front's travel per trigger; right: settled psi(delta0), laws.

    Args:
        d: :func:`data`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, (a1, a2) = style.new(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    for k, t in enumerate(d["triggers"]):
        c = style.COLORS[k % len(style.COLORS)]
        a1.errorbar(t["travel"], t["psi"], yerr=t["se"], fmt="-" + style.MARKERS[k], color=c,
                    ms=4, mfc=c if t["settled"] else "w", capsize=2,
                    label=f"a0 = {t['a0']:g}, w = {t['width']:g}"
                    + ("" if t["settled"] else " (not settled)"))
        if t.get("psi_fit"):
            a1.plot(t["rows_travel"], t["psi_fit"], "--", color=c, lw=0.8, alpha=0.7)
    a1.plot([], [], "k--", lw=0.8, label="fitted edge angle (diagnostics' psi_deg)")
    a1.set_ylim(bottom=-2.0)  # the fitted angle of the early, trigger-shaped trace is off-scale
    a1.set_xlabel("travel of the front (lower edge - trigger x)")
    a1.set_ylabel(r"$\psi$ (deg), growth angle over " f"{d['window']:g} of travel")
    a1.set_title(f"point A, {d['domain'][0]:g} x {d['domain'][1]:g}, dx = 1 ({d['variant']})")
    a1.legend(fontsize=7)
    for k, (key, name) in enumerate((("h0_line", "h0 = 3"), ("band_line",
                                                             f"q = {d['q']:g}"))):
        c = style.COLORS[k + 4]
        pts = [p for p in d[key] if p["kind"] == "triangular" and p["psi"] is not None]
        for p in pts:
            a2.errorbar(p["delta0"], p["psi"], yerr=p["err"], fmt=style.MARKERS[k], color=c,
                        mfc=c if p["settled"] else "w", capsize=2)
        a2.plot([], [], style.MARKERS[k], color=c, label=f"{name} (hollow: not settled)")
        law = d["laws"]["h0" if key == "h0_line" else "band"]
        if pts and law.get("n", 0) >= 3:
            xs = np.linspace(min(p["delta0"] for p in pts), max(p["delta0"] for p in pts), 100)
            _law_curve(a2, law, c, xs)
    lo, hi = d["band"]
    a2.axvspan(lo, hi, color="0.92", zorder=0, label="band at h0 = 3")
    a2.set_xlabel(r"$\delta_0$")
    a2.set_ylabel(r"settled $\psi$ (deg)")
    a2.set_title(r"$\psi(\delta_0)$, $\alpha$ = 0.15, $\beta$ = 0.25 (Fig. 2 inset)")
    a2.legend(fontsize=7)
    return fig


@figure("opening-angle", "Opening angle psi: settling with travel, psi(delta0) on two lines "
        "with the fitted laws", claims=("opening-angle",), needs="A-h runs")
def make(outdir: Path) -> list[Path]:
    """Write the ``opening-angle`` figure.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return style.save(draw(data()), outdir, "opening-angle")
