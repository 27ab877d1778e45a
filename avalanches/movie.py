"""``avalanches movie FILE -o run.gif``: h and A over time from a snapshot or frames file.

Draws every frame of a file of ``avalanches simulate`` (the frames file of ``--frames-every``,
or any snapshot file) as two panels, h and A, and writes a GIF or an MP4. Examples::

    avalanches simulate A --t-end 250 --frames-every 2.5 --out A.npz   # also A.frames.npz
    avalanches movie A.frames.npz -o A.gif

A GIF through Pillow needs no other program; an .mp4 needs ffmpeg (figures.movie).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_parser", "main"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``movie`` on the ``avalanches`` command's subparsers.

    Args:
        subparsers: the subparsers of the ``avalanches`` parser.

    Returns:
        The ``movie`` parser.
    """
    sp = subparsers.add_parser("movie", help="a GIF or MP4 of a run's frames",
                               description=__doc__,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
    sp.add_argument("file", help="snapshot or frames file (.npz of avalanches simulate)")
    sp.add_argument("-o", "--out", required=True, help="movie file, .gif or .mp4")
    sp.add_argument("--fps", type=int, default=10, help="frames per second (default 10)")
    sp.add_argument("--dpi", type=int, default=80, help="resolution (default 80)")
    sp.set_defaults(fn=main)
    return sp


def main(args: argparse.Namespace) -> int:
    """Run ``avalanches movie``: load the frames, write the movie.

    Args:
        args: the parsed arguments (``file``, ``out``, ``fps``, ``dpi``).

    Returns:
        The exit status: 0 on success, 2 for a file that cannot be read or written.
    """
    from figures.movie import render_movie
    from numerics.avalanche import io as aio

    try:
        snaps = aio.load_snapshots(args.file)
        out = render_movie(snaps, args.out, fps=args.fps, dpi=args.dpi)
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"avalanches movie: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out} ({len(snaps)} frames)")
    return 0
