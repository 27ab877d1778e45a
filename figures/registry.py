"""The figures registry: every figure of the paper and beside it, with what it needs.

A figure module registers ``make(outdir) -> list[Path]`` with :func:`figure`, naming the
claims it supports (the report links the figure under them) and what it computes from
(``needs``): "theory" (sympy/mpmath only), "rho simulator" (1D/2D runs of Eq. 4), "A-h runs"
(the cached avalanche runs of :mod:`verification.studies.runs`), "depth runs" (the cached 1D
runs of the depth-resolved model and the A-h model beside them,
:mod:`verification.studies.ah_reduction`) or "report" (data a claim check wrote into
report/claims.json). :func:`make` imports only the modules of the figures
asked for, so one figure alone runs only its own dependencies.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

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
    name: str
    title: str
    claims: tuple[str, ...]
    needs: str
    make: Callable[[Path], list[Path]]


FIGURES: dict[str, Figure] = {}


def figure(name: str, title: str, claims: Iterable[str] = (), needs: str = "theory"):
    """Decorator: register ``make(outdir) -> [png, pdf]`` as figure ``name``."""
    if needs not in NEEDS:
        raise ValueError(f"needs must be one of {NEEDS}, got {needs!r}")

    def wrap(fn: Callable[[Path], list[Path]]) -> Callable[[Path], list[Path]]:
        if name in FIGURES:
            raise ValueError(f"figure {name!r} registered twice")
        FIGURES[name] = Figure(name, title, tuple(claims), needs, fn)
        return fn

    return wrap


def get(name: str) -> Figure:
    """The registered figure ``name`` (importing only its module)."""
    if name not in MODULES:
        raise KeyError(f"unknown figure {name!r}; known: {', '.join(sorted(MODULES))}")
    importlib.import_module(f"figures.{MODULES[name]}")
    return FIGURES[name]


def make(names: Iterable[str] | None, outdir: str | Path,
         workers: int | None = None) -> dict[str, list[Path]]:
    """Write the figures ``names`` (all when None) into ``outdir``; name -> files.
    ``workers`` > 1: the figures as tasks on a local dask cluster of that many workers
    (:func:`verification.studies.pool.map_tasks`)."""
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
    """Write figure ``name`` into ``outdir`` (a task of :func:`make`; ``_after``: results of
    tasks it waited for); its files."""
    return get(name).make(Path(outdir))


def link_index(report: str | Path, made: dict[str, list[Path]]) -> None:
    """report/index.md (if written) with the made figures under their claims."""
    from numerics.support import atomic_write_text

    index = Path(report) / "index.md"
    if index.exists():
        atomic_write_text(index, link_figures(index.read_text(encoding="utf-8"), made,
                                              Path(report)))


_HEADING = re.compile(r"^### `([^`]+)` \(")


def link_figures(index_md: str, made: dict[str, list[Path]], rel_to: Path) -> str:
    """index.md with each made figure's PNG shown under the claims it supports (after the
    claim's note, before the next heading); earlier figure links are replaced."""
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
