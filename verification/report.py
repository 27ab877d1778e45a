"""Write the registry's entries as ``claims.json`` (machine-readable) and ``index.md`` (a table)."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from numerics.support import atomic_write_json, atomic_write_text

from .registry import SECTIONS, Entry
from .version import code_version

__all__ = ["markdown", "write_report"]


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.3g}"
    s = v if isinstance(v, str) else json.dumps(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _table(entries: list[Entry]) -> list[str]:
    lines = ["| id | where | verdict | as printed | check | check verdict | error | tol. | "
             "within tol. | variant | time (s) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in entries:
        checks = e.checks or [{"check": "check", "verdict": e.verdict, "error": e.error,
                               "tolerance": e.tolerance, "within_tolerance": None}]
        for k, ch in enumerate(checks):
            within = {True: "yes", False: "no", None: ""}[ch.get("within_tolerance")]
            head = ([e.id, e.where, f"**{e.verdict}**", e.as_printed] if k == 0
                    else ["", "", "", ""])
            row = head + [ch["check"], ch["verdict"], _fmt(ch["error"]), _fmt(ch["tolerance"]),
                          within, (e.variant or "one") if k == 0 else "",
                          f"{e.run_time_s:.2f}" if k == 0 else ""]
            lines.append("| " + " | ".join(_cell(c) for c in row) + " |")
    return lines


def markdown(entries: list[Entry], plots: list[Path] | None = None) -> str:
    """The report as markdown: counts, one table per section, then each claim's note.

    Each claim's row carries its merged verdict, one row per check below it; the notes list
    the falsifiers, the reason a claim cannot be refuted, and the work-precision diagrams whose
    file names start with the claim's id.

    Args:
        entries: the registry's entries (:func:`verification.registry.run`).
        plots: the diagrams' paths, relative to the report's folder, or None.

    Returns:
        The text of ``index.md``.
    """
    counts = Counter(e.verdict for e in entries)
    lines = [
        "# Claims of Aranson & Tsimring (2001): verification report",
        "",
        f"Code version `{code_version()}`. "
        + ", ".join(f"{counts.get(v, 0)} {v}" for v in ("confirmed", "refined", "refuted", "open")),
        "",
        "Each row is one check of a claim (the first row of a claim carries its merged verdict, "
        "the least favourable of its checks). As printed: whether the claim holds as the paper "
        "prints it (yes, no, or where / in which form it holds, for a refined claim). Error "
        "and tolerance are the check's own; within tol.: error <= tolerance, i.e. the number "
        "agrees -- a refined or refuted check can be within it (a refinement is in the "
        "statement, not in the number). Falsifiers: the tests whose stand-in measurements "
        "drive the claim to other verdicts (listed under each note). Variant: the one that "
        "judged the claim, quick (`make reproduce`) or full (`make reproduce-full`), where its "
        "studies have both; one where both compute the same. Time: the claim's wall time "
        "(`avalanches verify` on several workers: its task's, with its runs spread over the "
        "cluster beside other claims).",
        "",
    ]
    for sec, title in SECTIONS.items():
        rows = [e for e in entries if e.section == sec]
        if rows:
            lines += [f"## {title}", ""] + _table(rows) + [""]
    lines += ["", "## Notes", ""]
    plots = plots or []
    for e in entries:
        lines += [f"### `{e.id}` ({e.verdict})", "", f"*{e.where}.* {e.statement}", "",
                  f"Expected: {_fmt(e.expected)}. Measured: {_fmt(e.measured)}.", "", e.note, ""]
        if e.falsifiers:
            lines += ["Falsifiers: " + "; ".join(
                f"`{f['test']}` -> {f['verdict']}" for f in e.falsifiers), ""]
        if e.irrefutable:
            lines += [f"Cannot be refuted: {e.irrefutable}", ""]
        for p in plots:
            if p.stem == e.id or p.stem.startswith(f"{e.id}-"):
                lines += [f"![work-precision {p.stem}]({p.as_posix()})", ""]
    return "\n".join(lines)


def write_report(entries: list[Entry], outdir: str | Path = "report",
                 plot: Callable[[list[Entry], Path], list[Path]] | None = None
                 ) -> tuple[Path, Path]:
    """Write ``claims.json``, then (``plot`` given) the diagrams, then ``index.md`` linking them.

    The plotting is the caller's: ``plot(entries, outdir)`` writes the work-precision diagrams
    under ``outdir`` and returns their paths; ``avalanches verify`` passes
    :func:`figures.work_precision.plot_entries`.

    Args:
        entries: the registry's entries.
        outdir: the report's folder.
        plot: the diagrams' writer, or None for none.

    Returns:
        The paths of ``claims.json`` and ``index.md``.
    """
    out = Path(outdir)
    js, md = out / "claims.json", out / "index.md"
    atomic_write_json(js, [e.to_json() for e in entries], indent=2)
    plots = plot(entries, out) if plot is not None else []
    atomic_write_text(md, markdown(entries, [p.relative_to(out) for p in plots]))
    return js, md
