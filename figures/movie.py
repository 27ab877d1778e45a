"""Movies of an A-h run (Eqs. 12-13): h and A over time from stored frames.

:func:`render_movie` draws each frame of a snapshot file (``avalanches simulate --frames-every
DT`` writes ``OUT.frames.npz``; any snapshot file works) as two panels, the layer depth h and
the amplitude A, with colour scales fixed over the whole movie, and writes a GIF (Pillow) or
an MP4 (ffmpeg). ``avalanches movie`` is its command.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from numerics.avalanche.io import Snapshots
from numerics.support import atomic_target

__all__ = ["render_movie"]


def _writer(path: Path, fps: int):
    from matplotlib import animation

    if path.suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if path.suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise RuntimeError(f"{path}: an MP4 needs ffmpeg, which is not installed; write a "
                               ".gif instead (Pillow)")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"movie file must end in .gif or .mp4, got {path}")


def render_movie(snaps: Snapshots, out: str | os.PathLike, fps: int = 10,
                 dpi: int = 80) -> Path:
    """Write the movie of ``snaps`` to ``out``, a .gif or .mp4 file.

    Two panels per frame, h above A, x downhill, each colour scale fixed over the whole
    movie so that frames compare; the file appears only when complete (written to a
    temporary sibling, then renamed).

    Args:
        snaps: the frames (a :class:`numerics.avalanche.io.Snapshots`); the domain comes
            from ``snaps.meta['grid']``, else the cell counts.
        out: the movie file; ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg).
        fps: frames per second, at least 1.
        dpi: the resolution of the frames.

    Returns:
        The path written.

    Raises:
        ValueError: for no frames, ``fps < 1`` or another suffix.
        RuntimeError: for an MP4 without ffmpeg.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    out = Path(out)
    if len(snaps) == 0:
        raise ValueError("no frames to draw")
    if fps < 1:
        raise ValueError(f"fps must be >= 1, got {fps}")
    writer = _writer(out, fps)
    grid = snaps.meta.get("grid", {})
    ny, nx = snaps.A.shape[1:]
    extent = (0.0, float(grid.get("Lx", nx)), 0.0, float(grid.get("Ly", ny)))
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.4), constrained_layout=True)
    panels = []
    for ax, name, field, cmap in ((axes[0], "h", snaps.h, "viridis"),
                                  (axes[1], "A", snaps.A, "magma")):
        lo, hi = float(np.min(field)), float(np.max(field))
        im = ax.imshow(field[0], origin="lower", extent=extent, cmap=cmap, vmin=lo,
                       vmax=hi if hi > lo else lo + 1.0, aspect="equal", interpolation="nearest")
        fig.colorbar(im, ax=ax, shrink=0.8, label=name)
        ax.set_ylabel("y")
        panels.append((im, field))
    axes[1].set_xlabel("x (downhill)")
    title = axes[0].set_title("")

    def draw(k: int):
        for im, field in panels:
            im.set_data(field[k])
        title.set_text(f"t = {float(snaps.t[k]):.1f}")
        return [im for im, _ in panels] + [title]

    anim = animation.FuncAnimation(fig, draw, frames=len(snaps), blit=False)
    try:
        with atomic_target(out) as tmp:
            anim.save(tmp, writer=writer, dpi=dpi)
    finally:
        plt.close(fig)
    return out
