"""``avalanches reproduce``: every claim and every figure into report/, on one local cluster::

    avalanches reproduce [--report DIR] [--workers N] [--formats png,pdf]

What ``make reproduce`` runs: ``avalanches verify`` and ``avalanches figures`` as tasks of one
dask cluster (one single-thread worker per core), so that the cores stay busy: the claims
start first, the slow ones first, each figure that reads runs after the claims that compute
them, the others in the gaps. The report and the figures are those of the two commands run
one after the other.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

__all__ = ["INDEPENDENT_NEEDS", "default_formats", "run", "add_parser"]

#: figures that read no cached run and not the report, so they may start at once; the others
#: start when the claims they support (figures.registry: Figure.claims), whose studies compute
#: what they read, are judged, the work-precision diagrams when the report is written
INDEPENDENT_NEEDS = ("theory", "rho simulator")


def default_formats() -> str:
    """PNG in the quick variant (what the report shows), PNG and PDF in the full one.

    Returns:
        The formats as :data:`figures.style.FORMATS_ENV` takes them: "png" or "png,pdf".
    """
    from verification.studies.scale import full

    return "png,pdf" if full() else "png"


def run(report: str | Path, workers: int, only: list[str] | None = None,
        figures: list[str] | None = None, formats: str | None = None) -> dict:
    """Judge the claims and draw the figures into ``report`` on one local dask cluster.

    Args:
        report: the report folder.
        workers: the cluster's single-thread workers.
        only: the claim ids to judge; None: every claim.
        figures: the figure names to draw; None: every figure.
        formats: the figure formats, comma-separated (:func:`figures.style.formats`);
            None: :func:`default_formats`.

    Returns:
        The wall times in seconds: ``claims_s`` (until every claim is judged) and
        ``wall_s`` (everything).

    Raises:
        ValueError: for an unknown format, before any work.
    """
    from figures import style

    before = os.environ.get(style.FORMATS_ENV)
    os.environ[style.FORMATS_ENV] = formats or default_formats()  # the workers inherit it
    try:
        style.formats()  # a bad value fails here, before any work
        return _run(report, workers, only, figures)
    finally:
        if before is None:
            del os.environ[style.FORMATS_ENV]
        else:
            os.environ[style.FORMATS_ENV] = before


def _run(report: str | Path, workers: int, only: list[str] | None,
         figures: list[str] | None) -> dict:
    from dask.distributed import as_completed

    from figures import registry as F
    from figures.work_precision import plot_entries
    from verification import registry as V
    from verification.report import write_report
    from verification.studies import pool

    t0 = time.perf_counter()
    ids = list(V.load_all()) if only is None else list(only)
    names = list(F.MODULES) if figures is None else list(figures)
    with pool.client(n_workers=workers) as client:
        warm = pool.submit_warm_up(client)
        claims = V.submit(client, ids, warm)
        by_id = {i: f for f, group in claims.items() for i in group}
        figs = {}
        for n in names:  # each figure after the claims that compute what it reads
            fig = F.get(n)
            if fig.needs == "report":
                continue
            after = () if fig.needs in INDEPENDENT_NEEDS else [by_id[c] for c in fig.claims
                                                                if c in by_id]
            figs[client.submit(pool.one_thread, F.make_one, n, str(report), *after,
                               key=f"figure-{n}", priority=-1)] = n
        plots = []  # each claim's work-precision plots as it is judged, not all at the end
        done = V.gather(claims, lambda i: print(f"[verify] {i} done", file=sys.stderr,
                                                flush=True),
                        on_entry=lambda e: plots.extend(plot_entries([e], report)))
        entries = [done[i] for i in ids]
        js, md = write_report(entries, report, plot=lambda _entries, _out: plots)
        t_claims = time.perf_counter() - t0
        figs.update({client.submit(pool.one_thread, F.make_one, n, str(report),
                                   key=f"figure-{n}", priority=-1): n
                     for n in names if F.get(n).needs == "report"})
        made = {}
        for fut in as_completed(figs):
            made[figs[fut]] = fut.result()
            print(f"[figures] {figs[fut]}: {', '.join(str(p) for p in made[figs[fut]])}",
                  file=sys.stderr, flush=True)
    F.link_index(report, {n: made[n] for n in names})
    for e in entries:
        print(f"{e.id:28s} {e.verdict:10s} {e.run_time_s:8.2f} s")
    wall = time.perf_counter() - t0
    print(f"wrote {js}, {md} and {len(made)} figures: claims judged in {t_claims:.0f} s, "
          f"all in {wall:.0f} s on {workers} workers")
    return {"claims_s": t_claims, "wall_s": wall}


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``reproduce`` on the ``avalanches`` command's subparsers.

    Args:
        sub: the subparsers of the ``avalanches`` parser.
    """
    from avalanches.cli import add_workers

    p = sub.add_parser("reproduce", help="every claim and figure into REPORT/ (make reproduce)",
                       description=__doc__ + "\nexamples:\n  avalanches reproduce\n"
                       "  AVALANCHES_FULL=1 avalanches reproduce --formats png,pdf\n",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--report", default="report", help="output folder (default: report)")
    p.add_argument("--formats", default=None, help="figure formats, comma-separated (default: "
                   "png; png,pdf under AVALANCHES_FULL=1)")
    add_workers(p, "claims and figures")
    p.set_defaults(fn=_cmd)


def _cmd(args: argparse.Namespace) -> int:
    try:
        run(args.report, args.workers, formats=args.formats)
    except ValueError as exc:
        print(f"avalanches reproduce: {exc}", file=sys.stderr)
        return 2
    return 0
