"""``avalanches sweep``: a parameter grid of A-h runs on dask.distributed, written as a dataset.

Examples::

    avalanches sweep --preset tiny --out tiny.zarr
    avalanches sweep --axis delta0=1.1,1.2,1.3 --axis h0=2.8,3.0 --base dx=0.5 --out s.nc
    avalanches sweep --preset type-map --scheduler tcp://10.0.0.1:8786 --out map.zarr

Each point is a cached run with its measurement (verification.studies.sweep): a killed sweep
resumes where it stopped when the same command is given again, and a repeated one computes
nothing. Without ``--scheduler`` a local cluster runs one single-threaded worker per core
(``--workers N`` to change it); with it, the tasks go to that cluster (``dask scheduler`` on
one machine, ``dask worker ADDRESS`` on each machine with this package installed).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from avalanches.cli import workers_count

__all__ = ["add_parser", "build", "main"]


def _axis(text: str) -> tuple[str, tuple[float, ...]]:
    name, _, values = text.partition("=")
    try:
        vals = tuple(float(v) for v in values.split(",") if v.strip())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--axis {text!r}: values must be numbers") from exc
    if not name or not vals:
        raise argparse.ArgumentTypeError(f"--axis {text!r}: expected NAME=V1,V2,...")
    return name, vals


def _base(text: str) -> tuple[str, Any]:
    name, _, value = text.partition("=")
    if not name or not value:
        raise argparse.ArgumentTypeError(f"--base {text!r}: expected NAME=VALUE")
    try:
        return name, float(value)
    except ValueError:
        return name, value


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``sweep`` on the ``avalanches`` command's subparsers.

    Args:
        subparsers: the subparsers of the ``avalanches`` parser.

    Returns:
        The ``sweep`` parser.
    """
    sp = subparsers.add_parser("sweep", help="a parameter grid of A-h runs on dask",
                               description=__doc__,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
    sp.add_argument("--preset", default=None, help="a named sweep (--list shows them)")
    sp.add_argument("--axis", type=_axis, action="append", default=[], metavar="NAME=V1,V2",
                    help="a swept axis (delta0, h0, alpha, beta, a0, width, dx, Lx, Ly)")
    sp.add_argument("--base", type=_base, action="append", default=[], metavar="NAME=VALUE",
                    help="a fixed setting (the axes' names, t_end, diag_every, scheme)")
    sp.add_argument("--name", default="custom", help="name of a custom sweep")
    sp.add_argument("--out", default=None, help="dataset file (.zarr or .nc; default NAME.zarr)")
    sp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="an existing dask scheduler (default: a local cluster)")
    sp.add_argument("--workers", type=workers_count, default=None,
                    help="local workers (default: cores)")
    sp.add_argument("--list", action="store_true", help="list the presets and exit")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sp.set_defaults(fn=main)
    return sp


def build(args: argparse.Namespace):
    """The sweep the arguments name: a preset, or the grid of ``--axis`` and ``--base``.

    Args:
        args: the parsed arguments of the ``sweep`` subcommand.

    Returns:
        A :class:`verification.studies.sweep.SweepSpec`.

    Raises:
        ValueError: for an unknown preset, a preset with axes, or no axis.
    """
    from verification.studies import sweep as SW

    if args.preset is not None:
        if args.axis or args.base:
            raise ValueError("--preset takes no --axis or --base")
        if args.preset not in SW.PRESETS:
            raise ValueError(f"unknown preset {args.preset!r}; known: {sorted(SW.PRESETS)}")
        return SW.PRESETS[args.preset]
    if not args.axis:
        raise ValueError("give --preset NAME or at least one --axis NAME=V1,V2,...")
    return SW.SweepSpec(args.name, dict(args.axis), dict(args.base))


def main(args: argparse.Namespace) -> int:
    """Run ``avalanches sweep``: list the presets, or run the sweep and write its dataset.

    Args:
        args: the parsed arguments of the ``sweep`` subcommand.

    Returns:
        The exit status: 0 on success, 2 for bad arguments.
    """
    from verification.studies import sweep as SW

    if args.list:
        for name, s in SW.PRESETS.items():
            axes = ", ".join(f"{a} ({len(v)})" for a, v in s.axes.items())
            print(f"{name:18s} {len(s.points()):5d} points: {axes}")
        return 0
    try:
        spec = build(args)
    except ValueError as exc:
        print(f"avalanches sweep: {exc}", file=sys.stderr)
        return 2
    res = SW.run_sweep(spec, scheduler=args.scheduler, n_workers=args.workers,
                       progress=False if args.no_progress else None)
    out = SW.save_dataset(res.dataset(), args.out or f"{spec.name}.zarr")
    print(f"{spec.name}: {len(res.results)} points ({res.computed} computed now), "
          f"wrote {out}")
    return 0
