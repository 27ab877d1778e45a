"""Work-precision overview: error against run time for every numerical check of the report.

Each claim check that converges a numerical method stores
:class:`verification.studies.work_precision.Study` dicts in ``evidence["work_precision"]``
of its entry in ``report/claims.json``. The ``work-precision`` figure draws them all, one
log-log panel per study and one line per method, with the observed beside the design order
of convergence. They check the numbers behind Figs. 2-4 (front speed, h_c of Eq. 7, h_s of
Eq. 8, the flux of Eq. 10, Eqs. 12-13 and the A-h simulator). Without a report the figure
raises :class:`ReportMissingError`.

:func:`plot_entries` draws one diagram per study (report/work_precision/<id>.png) for the
report's index.md; ``avalanches verify`` calls it with the entries it has just run.
"""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

from . import style
from .registry import figure

__all__ = ["NCOLS", "ReportMissingError", "data", "draw", "make", "plot_study", "plot_entries"]

NCOLS = 3


class ReportMissingError(FileNotFoundError):
    """The report's claims.json is not there (the figure needs ``avalanches verify``)."""


def data(claims_json: str | Path) -> list[dict]:
    """The work-precision studies of a report's claims.json, one dict per study.

    Args:
        claims_json: the path of report/claims.json.

    Returns:
        One dict per study, in report order: claim id, study number (1-based, of how
        many), quantity, reference, error floor, and per method the runs (seconds, error,
        resolution), design and observed order (``Study.observed_order`` above the floor).

    Raises:
        ReportMissingError: when the file is not there.
    """
    from verification.studies.work_precision import Study

    path = Path(claims_json)
    if not path.exists():
        raise ReportMissingError(
            f"{path} not found: the work-precision figure draws the studies a report holds; "
            "run `avalanches verify` first (it writes report/claims.json), then "
            "`avalanches figures work-precision`")
    entries = json.loads(path.read_text(encoding="utf-8"))
    if isinstance(entries, dict):  # tolerate {"claims": [...]}
        entries = entries.get("claims", [])
    out = []
    for e in entries:
        studies = (e.get("evidence") or {}).get("work_precision")
        if not studies:
            continue
        studies = studies if isinstance(studies, list) else [studies]
        for k, raw in enumerate(studies):
            st = Study.from_json(e["id"], raw)
            methods = [{"method": m, "design_order": r.design_order,
                        "observed_order": r.observed_order(st.error_floor),
                        "seconds": [x.seconds for x in r.runs],
                        "errors": [x.error for x in r.runs],
                        "resolutions": [x.resolution for x in r.runs]}
                       for m, r in st.methods.items()]
            out.append({"claim": e["id"], "index": k + 1, "of": len(studies),
                        "quantity": st.quantity, "reference": st.reference,
                        "error_floor": st.error_floor, "methods": methods})
    return out


def _order(v: float) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.2f}"


def _log_ticks(ax, values: list[float]) -> None:
    """x limits over at least one decade (about the data's geometric middle), labels at the
    decades and, over less than two decades, at 2 and 5 times them."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    v = [max(x, 1e-6) for x in values]
    lo, hi = math.log10(min(v)), math.log10(max(v))
    pad = max(0.5 * (1.0 - (hi - lo)), 0.0) + 0.08
    ax.set_xlim(10 ** (lo - pad), 10 ** (hi + pad))
    axis = ax.xaxis
    axis.set_major_locator(LogLocator(base=10, numticks=8))
    axis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    if hi - lo + 2 * pad < 2.0:
        axis.set_minor_locator(LogLocator(base=10, subs=(2.0, 5.0), numticks=8))
        axis.set_minor_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    else:
        axis.set_minor_formatter(NullFormatter())


def draw(panels: list[dict]):
    """A grid of log-log panels (``NCOLS`` per row), one per study.

    Args:
        panels: :func:`data`'s list.

    Returns:
        The matplotlib figure.

    Raises:
        ValueError: for no study.
    """
    from matplotlib.ticker import NullFormatter

    if not panels:
        raise ValueError("no work-precision studies in the report (no entry has "
                         "evidence['work_precision'])")
    n = len(panels)
    ncols = min(NCOLS, n)
    nrows = math.ceil(n / ncols)
    fig, axes = style.new(nrows, ncols, figsize=(4.6 * ncols, 4.3 * nrows), squeeze=False,
                          layout="constrained")
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax, pnl in zip(axes.ravel(), panels, strict=False):
        for i, m in enumerate(pnl["methods"]):
            secs = [max(s, 1e-6) for s in m["seconds"]]
            errs = [max(err, 1e-17) for err in m["errors"]]
            ax.loglog(secs, errs, marker=style.MARKERS[i % len(style.MARKERS)], ms=5,
                      color=style.COLORS[(i + 4) % len(style.COLORS)] if i else style.COLORS[0],
                      label=f"{m['method']}: design {m['design_order']:g}, "
                            f"observed {_order(m['observed_order'])}")
        if pnl["error_floor"] > 0:
            ax.axhline(pnl["error_floor"], color="0.5", ls=":", lw=1.0,
                       label=f"error floor {pnl['error_floor']:.0e}")
        _log_ticks(ax, [s for m in pnl["methods"] for s in m["seconds"]])
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="major", alpha=0.3)
        ax.set_xlabel("run time (s)")
        ax.set_ylabel("error (dimensionless)")
        tag = "" if pnl["of"] == 1 else f" ({pnl['index']}/{pnl['of']})"
        ax.set_title(textwrap.fill(f"{pnl['claim']}{tag}: {pnl['quantity']}", 52),
                     fontsize=8.5)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    fig.suptitle("Work precision of every numerical check: error against run time, observed "
                 "vs design order of convergence (wall-clock, shared 2-core machine)",
                 fontsize=10)
    return fig


@figure("work-precision", "Work-precision diagrams of every numerical check (from the report)",
        claims=(), needs="report")
def make(outdir: Path) -> list[Path]:
    """Write the ``work-precision`` figure from ``outdir/claims.json``.

    Drawing a figure runs no check: without a report there, run ``avalanches verify`` first.

    Args:
        outdir: the report folder.

    Returns:
        The files written.

    Raises:
        ReportMissingError: when the report has no claims.json.
    """
    return style.save(draw(data(Path(outdir) / "claims.json")), outdir, "work-precision")


# --------------------------------------------------------------------------- the report's plots


def plot_study(study, outdir: str | Path, suffix: str = "") -> Path:
    """Write one study's diagram, error against seconds (log-log), as a PNG.

    Args:
        study: a :class:`verification.studies.work_precision.Study`.
        outdir: the report folder; the file is ``work_precision/<claim_id><suffix>.png``.
        suffix: appended to the claim id (e.g. ``-2`` for a claim's second study).

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(outdir) / "work_precision" / f"{study.claim_id}{suffix}.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5.5, 4.0), dpi=120)
    markers = "osD^v<>p"
    for i, (m, r) in enumerate(study.methods.items()):
        secs = [max(x.seconds, 1e-6) for x in r.runs]
        errs = [max(x.error, 1e-17) for x in r.runs]
        obs = r.observed_order(study.error_floor)
        ax.loglog(secs, errs, marker=markers[i % len(markers)],
                  label=f"{m} (design {r.design_order:g}, observed {obs:.2f})")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())  # decade labels only: no overlap
    ax.set_xlabel("run time (s)")
    ax.set_ylabel(f"error in {study.quantity} (dimensionless)")
    ax.set_title(f"{study.claim_id}: {study.quantity}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    tmp = out.with_suffix(".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(out)
    return out


def plot_entries(entries, outdir: str | Path) -> list[Path]:
    """Work-precision PNGs (:func:`plot_study`) for every entry whose evidence has studies.

    Args:
        entries: report entries (with ``id`` and ``evidence``).
        outdir: the report folder.

    Returns:
        The paths written.
    """
    from verification.studies.work_precision import Study

    paths = []
    for e in entries:
        studies = (e.evidence or {}).get("work_precision")
        if not studies:
            continue
        studies = studies if isinstance(studies, list) else [studies]
        for k, raw in enumerate(studies):
            suffix = "" if len(studies) == 1 else f"-{k + 1}"
            paths.append(plot_study(Study.from_json(e.id, raw), outdir, suffix))
    return paths
