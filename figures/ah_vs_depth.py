"""``ah-vs-depth``: the A-h model (Eqs. 12-13) against the depth-resolved model it reduces.

The depth-resolved model (:mod:`numerics.depth`: Eq. 4 in x-z, the flux of Eqs. 9-10,
h_t = -J_x) and the A-h model, both in 1D downhill on the problems of
:mod:`verification.studies.ah_reduction` (its cached runs; no 2D run): (a) h profiles and
(b) the edges of the active set at points A and B, (c) front speed, trace deficit and front
height along lines in delta0, (d) the flux of uniform layers over the bistable band.
:func:`assemble` builds the figure's data from traces and rows, :func:`draw` draws them, and
:func:`save_data` writes them beside the figure (``report/data/ah-vs-depth.npz``, ``.json``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from numerics.support import atomic_savez, atomic_write_json, jsonable

from . import style
from .registry import figure

__all__ = ["NAME", "POINT_NAMES", "PROFILE_FRACTIONS", "LINE_QUANTITIES", "POINT_ARRAYS",
           "profile_times", "point_data", "line_data", "uniform_data", "assemble", "data",
           "draw", "save_data", "write", "make"]

NAME = "ah-vs-depth"
POINT_NAMES = ("A", "B")
#: the profile times of (a), as fractions of the common window (rounded to the frames)
PROFILE_FRACTIONS = (0.2, 0.4, 0.6, 0.8, 1.0)
#: the quantities of (c), each as (key, axis label)
LINE_QUANTITIES = (("front_speed", "front speed"), ("trace_deficit", r"$h_0 - h_{min}$"),
                   ("front_height", r"front height $\max h - h_0$"))
#: the arrays of a point's panel data, written to the npz as "<point>_<name>"
POINT_ARRAYS = ("x", "profile_t", "h_ah", "h_depth", "t_ah", "upper_ah", "lower_ah",
                "t_depth", "upper_depth", "lower_depth")


# ------------------------------------------------------------------ data
def profile_times(t_ah: np.ndarray, t_depth: np.ndarray, t_window: float) -> np.ndarray:
    """The frame times nearest :data:`PROFILE_FRACTIONS` of the window that both runs hold.

    Args:
        t_ah: the A-h trace's frame times.
        t_depth: the depth trace's frame times.
        t_window: the end of the common window.

    Returns:
        The sorted distinct common frame times, at most one per fraction.

    Raises:
        ValueError: when the traces share no frame time inside the window.
    """
    common = np.intersect1d(np.round(t_ah, 9), np.round(t_depth, 9))
    common = common[common <= t_window + 1e-9]
    if common.size == 0:
        raise ValueError("the two traces share no frame time inside the window")
    want = [common[0] + f * (common[-1] - common[0]) for f in PROFILE_FRACTIONS]
    return np.unique([common[int(np.argmin(np.abs(common - w)))] for w in want])


def _frames(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    return np.array([int(np.argmin(np.abs(t - s))) for s in times])


def point_data(ah, depth, t_window: float, stopped: dict | None = None) -> dict:
    """Panels (a) and (b) of one point from its two traces and the common window.

    Args:
        ah: the A-h model's trace (a :class:`verification.studies.line1d.Trace1D`).
        depth: the depth model's trace of the same problem, on the same cells.
        t_window: the end of the window both models are compared over.
        stopped: the depth run's stop record (its ``"t"``), or None if it never stopped.

    Returns:
        A dict of the cells, the profiles at :func:`profile_times`, both models' edges
        against t (:func:`verification.studies.line1d.measure`), the window, the stop time
        (NaN if none) and both avalanche types inside the window.

    Raises:
        ValueError: when the traces do not share their cells.
    """
    from verification.studies import line1d as L1

    if ah.x.shape != depth.x.shape or not np.allclose(ah.x, depth.x):
        raise ValueError("the two traces must share their cells")
    times = profile_times(ah.t, depth.t, t_window)
    m_ah, m_dp = L1.measure(ah), L1.measure(depth)
    return {"x": np.asarray(ah.x), "h0": ah.h0, "profile_t": times,
            "h_ah": ah.h[_frames(ah.t, times)], "h_depth": depth.h[_frames(depth.t, times)],
            "t_ah": m_ah.t, "upper_ah": m_ah.upper, "lower_ah": m_ah.lower,
            "t_depth": m_dp.t, "upper_depth": m_dp.upper, "lower_depth": m_dp.lower,
            "t_window": float(t_window), "x_out": ah.x_out,
            "t_stop": float(stopped["t"]) if stopped else math.nan,
            "kind_ah": L1.measure(ah.until(t_window)).kind,
            "kind_depth": L1.measure(depth.until(t_window)).kind}


def line_data(rows) -> dict[str, dict]:
    """Panel (c): the rows of each point's line in delta0, as arrays.

    Args:
        rows: :mod:`verification.studies.ah_reduction` rows; those labelled ``"<pt>-line"``
            are used.

    Returns:
        Point -> a dict sorted by delta0: ``delta0``, ``"<q>_ah"``, ``"<q>_depth"`` and
        ``"<q>_res"`` (resolution error) per quantity of :data:`LINE_QUANTITIES`, the types,
        the windows and whether the depth run stopped. Points without rows are left out.
    """
    out: dict[str, dict] = {}
    for pt in POINT_NAMES:
        rs = sorted((r for r in rows if r.label == f"{pt}-line"), key=lambda r: r.delta0)
        if not rs:
            continue
        d: dict = {"delta0": np.array([r.delta0 for r in rs]),
                   "h0": rs[0].h0, "alpha": rs[0].alpha,
                   "kind_ah": [r.kind_ah for r in rs], "kind_depth": [r.kind_depth for r in rs],
                   "t_window": np.array([r.t_window for r in rs]),
                   "stopped": [r.stopped is not None for r in rs]}
        for q, _ in LINE_QUANTITIES:
            d[f"{q}_ah"] = np.array([r.ah[q] for r in rs], dtype=float)
            d[f"{q}_depth"] = np.array([r.depth[q] for r in rs], dtype=float)
            d[f"{q}_res"] = np.array([r.resolution.get(q, math.nan) for r in rs], dtype=float)
        out[pt] = d
    return out


def uniform_data(rows: list[dict]) -> dict[float, dict]:
    """Panel (d): the uniform layers of each delta as arrays.

    Args:
        rows: the dicts of :func:`verification.studies.ah_reduction.uniform_rows`.

    Returns:
        delta -> a dict sorted by h: ``h``, ``J_ah``, ``J_depth``, the band position
        ``q`` = (h - h_s)/(h_c - h_s) (2 h_s in place of an infinite h_c), ``h_s``, ``h_c``.
    """
    out: dict[float, dict] = {}
    for delta in sorted({r["delta"] for r in rows}):
        rs = sorted((r for r in rows if r["delta"] == delta), key=lambda r: r["h"])
        h = np.array([r["h"] for r in rs])
        h_s, h_c = rs[0]["h_s"], rs[0]["h_c"]
        hi = h_c if math.isfinite(h_c) else 2 * h_s
        out[float(delta)] = {"h": h, "J_ah": np.array([r["J_ah"] for r in rs], dtype=float),
                             "J_depth": np.array([r["J_depth"] for r in rs], dtype=float),
                             "q": (h - h_s) / (hi - h_s), "h_s": h_s, "h_c": h_c}
    return out


def assemble(points: dict[str, tuple], lines, uniform: list[dict], meta: dict | None = None
             ) -> dict:
    """The figure's data from plain inputs.

    Args:
        points: "A", "B" -> (A-h trace, depth trace, t_window, stopped), the arguments of
            :func:`point_data`.
        lines: the line rows (:func:`line_data`).
        uniform: the uniform layers' dicts (:func:`uniform_data`).
        meta: the run settings shown in the title and written to the JSON.

    Returns:
        A dict ``points``, ``lines``, ``uniform``, ``meta``: what :func:`draw` and
        :func:`save_data` take.
    """
    return {"points": {pt: point_data(*v) for pt, v in points.items()},
            "lines": line_data(lines), "uniform": uniform_data(uniform),
            "meta": dict(meta or {})}


def data() -> dict:
    """The figure's data from the cached runs of :mod:`verification.studies.ah_reduction`.

    The point rows (their windows), the point traces at the study's DX and NZ, the lines in
    delta0 and the uniform layers; runs what is not cached.

    Returns:
        :func:`assemble`'s dict.
    """
    from numerics.depth.layer import DepthOptions
    from verification.studies import ah_reduction as AR
    from verification.studies import line1d as L1
    from verification.studies import scale

    pts = AR.point_rows()
    points = {}
    for pt in POINT_NAMES:
        p, t_end = AR.point_params(pt), AR.T_END[pt]
        points[pt] = (L1.ah_trace(p, t_end, AR.EVERY),
                      AR.depth_trace(p, DepthOptions(nz=AR.NZ), t_end),
                      pts[pt].t_window, pts[pt].stopped)
    meta = {"dx": AR.DX, "nz": AR.NZ, "Lx": AR.LX, "t_end": dict(AR.T_END),
            "variant": scale.variant(), "code": AR.depth_version()}
    # the lines with their points (the claim counts a point's row once, under points)
    lines = AR.line_rows(pts) + [dataclasses.replace(r, label=f"{k}-line")
                                 for k, r in pts.items()]
    return assemble(points, lines, AR.uniform_rows(), meta)


# ------------------------------------------------------------------ drawing
def _profiles(ax, d: dict, pt: str) -> None:
    cols = style.COLORS[1:]
    for k, t in enumerate(d["profile_t"]):
        c = cols[k % len(cols)]
        ax.plot(d["x"], d["h_ah"][k], "-", color=c, lw=1.1, label=f"t = {t:g}")
        ax.plot(d["x"], d["h_depth"][k], "--", color=c, lw=1.1)
    ax.axhline(d["h0"], color="0.6", lw=0.6, zorder=0)
    ax.set_xlabel("x (downhill)")
    ax.set_ylabel("h")
    ax.set_title(f"(a) point {pt}: h(x, t), A-h solid, depth dashed")
    ax.legend(loc="upper left", ncol=2, fontsize=7)


def _edges(ax, d: dict, pt: str) -> None:
    for key, ls, lab in (("ah", "-", "A-h"), ("depth", "--", "depth")):
        ax.plot(d[f"t_{key}"], d[f"lower_{key}"], ls, color=style.COLORS[5], lw=1.2,
                label=f"front, {lab}")
        ax.plot(d[f"t_{key}"], d[f"upper_{key}"], ls, color=style.COLORS[4], lw=1.2,
                label=f"upper edge, {lab}")
    t_hi = max(float(d["t_ah"][-1]), float(d["t_depth"][-1]))
    ax.axvspan(d["t_window"], t_hi, color="0.88", zorder=0,
               label=f"beyond the common window (t > {d['t_window']:g})")
    if math.isfinite(d["t_stop"]):
        ax.axvline(d["t_stop"], color="k", ls=":", lw=1, label=f"depth run stopped, t = "
                   f"{d['t_stop']:g}")
    ax.axhline(d["x_out"], color="0.5", lw=0.6)
    ax.set_xlim(0, t_hi)
    ax.set_xlabel("t")
    ax.set_ylabel("x of the edge of A > 0.02")
    ax.set_title(f"(b) point {pt}: edges ({d['kind_ah']} / {d['kind_depth']})")
    ax.legend(loc="upper left", fontsize=7)


def _line(ax, d: dict, q: str, label: str, pt: str, col: int) -> None:
    x = d["delta0"]
    ax.plot(x, d[f"{q}_ah"], "o-", color=style.COLORS[5], label="A-h")
    ax.errorbar(x, d[f"{q}_depth"], yerr=np.nan_to_num(d[f"{q}_res"]), fmt="s--",
                color=style.COLORS[4], capsize=3, label="depth (resolution error)")
    first = True
    for xk, ka, kd in zip(x, d["kind_ah"], d["kind_depth"], strict=True):
        if ka != kd:  # a grey band with the two types where they differ
            ax.axvline(xk, color="0.85", lw=8, zorder=0, label="types differ" if first
                       else None)
            ax.text(xk, 0.5, f"A-h {ka}, depth {kd}", rotation=90, fontsize=7, ha="center",
                    va="center", transform=ax.get_xaxis_transform())
            first = False
    ax.margins(x=0.08)
    ax.set_xlabel(r"$\delta_0$")
    ax.set_ylabel(label)
    ax.set_title(f"(c) line through {pt} ($h_0$ = {d['h0']:g}, $\\alpha$ = {d['alpha']:g})"
                 if col == 0 else f"(c) {pt}: {label}")
    if col == 0:
        ax.legend(fontsize=7)


def _uniform(ax, ax_rel, u: dict[float, dict]) -> None:
    for k, (delta, d) in enumerate(u.items()):
        c = style.COLORS[(k + 1) % len(style.COLORS)]
        ax.plot(d["h"], d["J_ah"], "o-", color=c, ms=3, label=rf"$\delta$ = {delta:g}")
        ax.plot(d["h"], d["J_depth"], "s--", color=c, ms=3, mfc="none")
        ax_rel.plot(d["q"], d["J_ah"] / d["J_depth"] - 1.0, "o-", color=c, ms=3,
                    label=rf"$\delta$ = {delta:g}")
    if u:
        ax.set_yscale("log")
        ax.legend(fontsize=7)
    ax.set_xlabel("h")
    ax.set_ylabel(r"$J/\alpha$")
    ax.set_title(r"(d) uniform layers: $h^3 A_+$ solid, depth dashed (open)")
    ax_rel.axhline(0.0, color="0.6", lw=0.6)
    ax_rel.set_xlabel(r"$(h - h_s)/(h_c - h_s)$")
    ax_rel.set_ylabel(r"$J_{A-h}/J_{depth} - 1$")
    ax_rel.set_title("(d) uniform layers: relative flux difference")


def draw(d: dict):
    """The figure from :func:`assemble`'s dict (4 rows x 3 columns).

    Args:
        d: :func:`assemble`'s dict.

    Returns:
        The matplotlib figure.
    """
    fig, axs = style.new(4, 3, figsize=(15, 15.5), constrained_layout=True)
    for c, pt in enumerate(POINT_NAMES):
        if pt in d["points"]:
            _profiles(axs[0][c], d["points"][pt], pt)
            _edges(axs[1][c], d["points"][pt], pt)
        else:
            axs[0][c].set_visible(False)
            axs[1][c].set_visible(False)
    _uniform(axs[0][2], axs[1][2], d["uniform"])
    for r, pt in enumerate(POINT_NAMES, start=2):
        for c, (q, label) in enumerate(LINE_QUANTITIES):
            if pt in d["lines"]:
                _line(axs[r][c], d["lines"][pt], q, label, pt, c)
            else:
                axs[r][c].set_visible(False)
    m = d.get("meta", {})
    fig.suptitle("A-h model (Eqs. 12-13) against the depth-resolved model (Eq. 4), 1D, "
                 f"dx = {m.get('dx', '?')}, nz = {m.get('nz', '?')} ({m.get('variant', '?')})")
    return fig


# ------------------------------------------------------------------ output
def save_data(d: dict, outdir: str | Path) -> list[Path]:
    """Write the figure's data: ``data/ah-vs-depth.npz`` and ``.json`` under ``outdir``.

    Args:
        d: :func:`assemble`'s dict.
        outdir: the report folder.

    Returns:
        The two files: the npz of the point arrays (``"<pt>_<name>"``, names of
        :data:`POINT_ARRAYS`) and the JSON of the rest.
    """
    folder = Path(outdir) / "data"
    folder.mkdir(parents=True, exist_ok=True)
    arrays = {f"{pt}_{k}": np.asarray(v[k]) for pt, v in d["points"].items()
              for k in POINT_ARRAYS}
    npz = atomic_savez(folder / f"{NAME}.npz", **arrays)
    scalars = {pt: {k: v for k, v in pd.items() if k not in POINT_ARRAYS}
               for pt, pd in d["points"].items()}
    doc = {"figure": NAME, "meta": d.get("meta", {}), "points": scalars,
           "npz_arrays": sorted(arrays), "lines": d["lines"],
           "uniform": {str(k): v for k, v in d["uniform"].items()}}
    js = atomic_write_json(folder / f"{NAME}.json", jsonable(doc), indent=1)
    return [npz, js]


def write(d: dict, outdir: str | Path) -> list[Path]:
    """Write the figure (PNG, PDF) and its data files.

    Args:
        d: :func:`assemble`'s dict.
        outdir: the report folder.

    Returns:
        The files written.
    """
    return [*style.save(draw(d), outdir, NAME), *save_data(d, outdir)]


@figure(NAME, "A-h model against the depth-resolved model in 1D: h profiles and edges at A "
        "and B, front speed, trace and front height along delta0, uniform-layer flux",
        claims=("ah-reduction",), needs="depth runs")
def make(outdir: Path) -> list[Path]:
    """Write the ``ah-vs-depth`` figure and its data from the cached runs.

    Args:
        outdir: the report folder.

    Returns:
        The files written.
    """
    return write(data(), outdir)
