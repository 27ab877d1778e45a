"""One look for every figure: legible fonts, colour-blind-safe colours, grey-readable maps,
and atomic PNG + PDF output (the formats: :func:`formats`).

:func:`new` makes a figure under the shared rcParams :data:`RC`, :func:`save` writes it in
every format of :func:`formats` and closes it.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from numerics.support import atomic_open  # noqa: E402

__all__ = ["COLORS", "MARKERS", "H_CMAP", "A_CMAP", "RC", "FORMATS_ENV", "KNOWN_FORMATS", "new",
           "formats", "save"]

#: the Okabe-Ito colours, distinguishable by colour-blind readers and by lightness in grey
COLORS = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#0072B2", "#D55E00", "#CC79A7",
          "#F0E442")
MARKERS = "osD^v<>p"
H_CMAP = "gray"      # the paper's: white for the maximum of h, black for the minimum
A_CMAP = "cividis"   # monotone in lightness, colour-blind safe

#: the rcParams every figure is drawn under
RC = {"font.size": 10, "axes.labelsize": 10, "axes.titlesize": 10, "legend.fontsize": 8,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "figure.dpi": 100, "savefig.dpi": 150,
      "axes.prop_cycle": matplotlib.cycler(color=COLORS), "savefig.bbox": "tight"}


def new(*args, **kw):
    """``plt.subplots`` under the figures' rcParams :data:`RC`.

    Args:
        *args: passed to ``plt.subplots`` (rows, columns).
        **kw: passed to ``plt.subplots`` (``figsize``, ``sharex``, ...).

    Returns:
        ``(fig, axes)`` as ``plt.subplots`` returns them.
    """
    with plt.rc_context(RC):
        return plt.subplots(*args, **kw)


#: the environment variable naming the formats every figure is written in (comma-separated;
#: unset: PNG and PDF). ``make reproduce`` writes PNG only (what the report shows),
#: ``make reproduce-full`` and ``avalanches figures`` both
FORMATS_ENV = "AVALANCHES_FIGURE_FORMATS"
#: the formats :data:`FORMATS_ENV` may name
KNOWN_FORMATS = ("png", "pdf", "svg")


def formats() -> tuple[str, ...]:
    """The output formats, from :data:`FORMATS_ENV` (default PNG and PDF).

    Returns:
        The lower-case format names, e.g. ``("png", "pdf")``.

    Raises:
        ValueError: for an empty list or a format outside :data:`KNOWN_FORMATS`.
    """
    raw = os.environ.get(FORMATS_ENV, "png,pdf")
    out = tuple(f.strip().lower() for f in raw.split(",") if f.strip())
    bad = [f for f in out if f not in KNOWN_FORMATS]
    if bad or not out:
        raise ValueError(f"{FORMATS_ENV}={raw!r}: formats must be among {KNOWN_FORMATS}, e.g. "
                         "'png,pdf'")
    return out


def save(fig, outdir: str | Path, name: str) -> list[Path]:
    """Write ``outdir/figures/<name>.<format>`` for each of :func:`formats`; close the figure.

    Each file appears only when complete (written atomically).

    Args:
        fig: the matplotlib figure.
        outdir: the report folder.
        name: the file name without its suffix.

    Returns:
        The files written, in the order of :func:`formats`.
    """
    folder = Path(outdir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    with plt.rc_context(RC):
        for ext in formats():
            path = folder / f"{name}.{ext}"
            with atomic_open(path, "wb") as fh:
                fig.savefig(fh, format=ext)
            paths.append(path)
    plt.close(fig)
    return paths
