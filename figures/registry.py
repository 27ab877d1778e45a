"""The figures registry: every figure of the paper and beside it, with what it needs.

A figure module registers ``make(outdir) -> list[Path]`` with :func:`figure`, naming the
claims it supports (the report links the figure under them) and what it computes from
(``needs``, one of :data:`NEEDS`). Each registered figure is a :class:`Figure`. :func:`make`
imports only the modules of the figures asked for, so one figure alone runs only its own
dependencies (a theory figure starts no simulator).
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

__all__ = ["NEEDS", "MODULES", "FIGURES", "Figure", "figure", "get", "make", "make_one",
           "link_index", "link_figures"]

#: what a figure may compute from, its ``needs``; "theory" (sympy/mpmath only), "rho
#: simulator" (1D/2D runs of Eq. 4), "A-h runs" (the cached avalanche runs of
#: :mod:`verification.studies.runs`), "depth runs" (the cached 1D runs of
#: :mod:`verification.studies.ah_reduction`) or "report" (data a claim check wrote into
#: report/claims.json)
NEEDS = ("theory", "rho simulator", "A-h runs", "depth runs", "report")

#: figure name -> the module (in figures/) that defines it; imported on demand
MODULES: dict[str, str] = {
    "geometry": "geometry",
    "stability-diagram": "stability_diagram",
    "front-speed": "front_speed",
    "hs-asymptotics": "hs_curves",
    "hc-minus-hs": "hs_curves",
    "velocity-profiles": "flow_profiles",
    "mean-velocity": "flow_profiles",
    "pouliquen": "flow_profiles",
    "avalanche-A": "avalanche_snapshots",
    "avalanche-B": "avalanche_snapshots",
    "avalanche-fields": "avalanche_snapshots",
    "trace-angle": "avalanche_snapshots",
    "avalanche-edges": "avalanche_snapshots",
    "work-precision": "work_precision",
    "type-map": "type_map",
    "secondary-avalanches": "secondary",
    "opening-angle": "opening_angle",
    "ah-vs-depth": "ah_vs_depth",
    "avalanche-resolution": "resolution",
    "hstop-vs-experiment": "experiments",
    "hstart-prediction": "experiments",
    "flow-rule": "experiments",
    "types-physical": "experiments",
}


@dataclass(frozen=True)
class Figure:
    """One registered figure.

    Attributes:
        name: the figure's name on the command line (``avalanches figures NAME``).
        title: a one-line description (``avalanches figures --list``).
        claims: the ids of the claims it supports (the report shows it under them).
        needs: what it computes from, one of :data:`NEEDS`.
        make: the function ``make(outdir) -> list[Path]`` that writes its files.
    """

    name: str
    title: str
    claims: tuple[str, ...]
    needs: str
    make: Callable[[Path], list[Path]]


#: figure name -> its :class:`Figure`, filled as the figure modules are imported
FIGURES: dict[str, Figure] = {}


def figure(name: str, title: str, claims: Iterable[str] = (), needs: str = "theory"):
    """Decorator: register ``make(outdir) -> [png, pdf]`` as figure ``name``.

    Args:
        name: the figure's name (a key of :data:`MODULES`).
        title: its one-line description.
        claims: the ids of the claims it supports.
        needs: what it computes from, one of :data:`NEEDS`.

    Returns:
        The decorator, which registers the function and returns it unchanged.

    Raises:
        ValueError: for an unknown ``needs`` or a name registered twice.
    """
    if needs not in NEEDS:
        raise ValueError(f"needs must be one of {NEEDS}, got {needs!r}")

    def wrap(fn: Callable[[Path], list[Path]]) -> Callable[[Path], list[Path]]:
        if name in FIGURES:
            raise ValueError(f"figure {name!r} registered twice")
        FIGURES[name] = Figure(name, title, tuple(claims), needs, fn)
        return fn

    return wrap


def get(name: str) -> Figure:
    """The registered figure ``name`` (importing only its module).

    Args:
        name: a figure name, a key of :data:`MODULES`.

    Returns:
        Its :class:`Figure`.

    Raises:
        KeyError: for an unknown name.
    """
    if name not in MODULES:
        raise KeyError(f"unknown figure {name!r}; known: {', '.join(sorted(MODULES))}")
    importlib.import_module(f"figures.{MODULES[name]}")
    return FIGURES[name]


def make(names: Iterable[str] | None, outdir: str | Path,
         workers: int | None = None) -> dict[str, list[Path]]:
    """Write the figures ``names`` (all when None) into ``outdir``.

    Args:
        names: the figure names; None or empty for every figure.
        outdir: the report folder (the files go to ``outdir/figures``).
        workers: more than 1: the figures as tasks on a local dask cluster of that many
            workers (:func:`verification.studies.pool.map_tasks`); else in this process.

    Returns:
        Figure name -> the files written.

    Raises:
        KeyError: for an unknown name.
    """
    names = list(MODULES) if not names else list(names)
    unknown = [n for n in names if n not in MODULES]
    if unknown:
        raise KeyError(f"unknown figure(s) {unknown}; known: {', '.join(sorted(MODULES))}")
    for n in names:  # registered here too (link_figures reads what each supports)
        get(n)
    if (workers or 1) < 2 or len(names) < 2:  # in this process: imports only what it needs
        return {n: make_one(n, outdir) for n in names}
    from verification.studies import pool

    made = pool.map_tasks(partial(make_one, outdir=str(outdir)), names, workers)
    return dict(zip(names, made, strict=True))


def make_one(name: str, outdir: str | Path, *_after: object) -> list[Path]:
    """Write figure ``name`` into ``outdir`` (a task of :func:`make`).

    Args:
        name: the figure name.
        outdir: the report folder.
        *_after: results of tasks it waited for (unused: they only order the tasks).

    Returns:
        The files written.
    """
    return get(name).make(Path(outdir))


def link_index(report: str | Path, made: dict[str, list[Path]]) -> None:
    """Rewrite report/index.md (if written) with the made figures under their claims.

    Args:
        report: the report folder.
        made: figure name -> the files written (:func:`make`'s result).
    """
    from numerics.support import atomic_write_text

    index = Path(report) / "index.md"
    if index.exists():
        atomic_write_text(index, link_figures(index.read_text(encoding="utf-8"), made,
                                              Path(report)))


_HEADING = re.compile(r"^### `([^`]+)` \(")


def link_figures(index_md: str, made: dict[str, list[Path]], rel_to: Path) -> str:
    """Show each made figure's PNG under the claims it supports in an index.md text.

    The links go after the claim's note, before the next heading; earlier figure links are
    replaced.

    Args:
        index_md: the text of report/index.md.
        made: figure name -> the files written.
        rel_to: the folder the links are relative to (the report folder).

    Returns:
        The new text of index.md.
    """
    by_claim: dict[str, list[Path]] = {}
    for name, paths in made.items():
        for c in FIGURES[name].claims:
            by_claim.setdefault(c, []).extend(p for p in paths if p.suffix == ".png")
    lines: list[str] = []
    skip_blank = False
    for ln in index_md.splitlines():  # drop earlier links with the blank line after each
        if ln.startswith("![figure "):
            skip_blank = True
            continue
        if not (skip_blank and ln == ""):
            lines.append(ln)
        skip_blank = False
    out: list[str] = []
    current = None

    def flush() -> None:
        for p in by_claim.get(current, []):
            out.extend([f"![figure {p.stem}]({p.relative_to(rel_to).as_posix()})", ""])

    for ln in lines:
        m = _HEADING.match(ln)
        if m:
            flush()
            current = m.group(1)
        out.append(ln)
    flush()
    return "\n".join(out) + "\n"
