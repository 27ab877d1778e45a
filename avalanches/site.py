"""The documentation's generated parts, from a report (``report/claims.json``).

* :func:`summary`, :func:`readme_table`, :func:`update_readme` -- the README's claim table
  (between ``<!-- claims:start -->`` and ``<!-- claims:end -->``) and its source
  ``docs/claims-summary.json``, present in every clone;
* :func:`report_pages` -- the report as pages: an overview with verdict filters, one page per
  claim (statement, checks, note, falsifiers, figures, its criteria by
  :func:`criteria_pages`), and :func:`figure_gallery`, every figure on one page;
* :func:`notebook_pages`, :func:`api_pages`, :func:`paper_page` -- the executed notebooks,
  one API page per public module, the page of the paper's equations;
* :func:`link_equations` -- "Eq. 12" made a link to that equation, in docstrings and pages;
* :func:`prepare` -- all that `make docs` generates before sphinx-build.

    python -m avalanches.site summary --report report    # docs/claims-summary.json, README
    python -m avalanches.site docs --report report       # the generated pages of the site
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from numerics.support import atomic_write_json, atomic_write_text

__all__ = ["summary", "readme_table", "update_readme", "readme_current", "report_pages",
           "criteria_pages", "figure_gallery",
           "notebook_pages", "api_pages", "paper_page", "link_equations", "public_modules",
           "prepare", "main", "ROOT", "SUMMARY", "PACKAGES", "PAPER_TEX", "EQUATIONS"]

ROOT = Path(__file__).resolve().parents[1]
SUMMARY = ROOT / "docs" / "claims-summary.json"
PAPER_TEX = ROOT.parent / "shared" / "paper" / "aranson-tsimring-2001.tex"
START, END = "<!-- claims:start -->", "<!-- claims:end -->"
FINDING_MAX = 150
SECTIONS = {"paper": "The paper's claims", "experiments": "Against experiments"}
#: the paper's numbered equations -- title, and the modules that derive or solve each
EQUATIONS = {
    1: ("Momentum balance of the granular medium", ["theory.stress"]),
    2: ("Stress tensor: viscous and static parts", ["theory.stress"]),
    3: ("The order-parameter equation", ["theory.model"]),
    4: ("The order-parameter equation, scaled (the rho equation)",
        ["theory.model", "numerics.rho.model", "numerics.depth"]),
    5: ("Static stresses on an incline: the balance", ["theory.chute_statics"]),
    6: ("Static stresses on an incline: the solution", ["theory.chute_statics"]),
    7: ("Stability limit of a layer, h_c", ["theory.chute_stability",
                                              "numerics.rho.shooting"]),
    8: ("Existence limit of a layer, h_s", ["theory.stationary", "numerics.rho.continuation"]),
    9: ("Velocity profile of the flowing layer", ["theory.flow", "theory.layer_flux"]),
    10: ("Flux of the layer", ["theory.flow", "theory.layer_flux", "numerics.depth"]),
    11: ("The profile near the static state", ["theory.amplitude"]),
    12: ("The amplitude equation", ["theory.amplitude", "numerics.avalanche"]),
    13: ("Mass conservation", ["theory.mass", "numerics.avalanche"]),
}
_EQ = re.compile(r"\b(Eqs?)\.\s*\(?(\d{1,2})\)?((?:\s*(?:-|\u2013|,|and)\s*\(?\d{1,2}\)?)*)")
_LITERAL = re.compile(r"(``.*?``|\{\w+\}`[^`]*`|:\w+(?::\w+)?:`[^`]*`|`[^`]*`_?|\$[^$]*\$)")


def link_equations(text: str, myst: bool = False) -> str:
    """Each "Eq. 12" or "Eqs. 12-13" outside literals, roles and math made a reference.

    Args:
        text: a docstring line (reStructuredText) or a MyST page's text.
        myst: write MyST's ``{ref}`...``` instead of reStructuredText's ``:ref:`...```.

    Returns:
        The text with each citation of an equation linked to ``paper-eq-N`` (the first
        number of a range), as :func:`paper_page` labels them.
    """
    role = "{ref}" if myst else ":ref:"

    def one(m: re.Match) -> str:
        n = int(m.group(2))
        return f"{role}`{m.group(0)} <paper-eq-{n}>`" if n in EQUATIONS else m.group(0)

    parts = _LITERAL.split(text)
    return "".join(p if i % 2 else _EQ.sub(one, p) for i, p in enumerate(parts))


def paper_page(tex: str | Path = PAPER_TEX) -> str:
    """The page of the paper's numbered equations (docs/paper.md), from the paper's source.

    Args:
        tex: the paper's LaTeX source.

    Returns:
        MyST Markdown: each equation as the paper writes it under the label ``paper-eq-N``,
        with the modules that derive or solve it.
    """
    src = Path(tex).read_text(encoding="utf-8")
    envs = re.findall(r"\\begin\{(equation|eqnarray)\}(.*?)\\end\{\1\}", src, re.S)
    if len(envs) != len(EQUATIONS):
        raise ValueError(f"{tex}: {len(envs)} numbered equations, EQUATIONS has "
                         f"{len(EQUATIONS)}")
    out = ["# The paper's equations", "",
           "The numbered equations of Aranson & Tsimring, *Continuum description of "
           "avalanches in granular media* (2001), as the paper writes them; docstrings and "
           "report pages that cite \"Eq. N\" link here.", ""]
    for n, (_, body) in enumerate(envs, 1):
        title, modules = EQUATIONS[n]
        body = re.sub(r"\\label\{[^}]*\}", "", body)
        lines = [ln.rstrip() for ln in body.splitlines() if ln.strip()]
        where = ", ".join(f"{{py:mod}}`{m}`" for m in modules)
        out += [f"(paper-eq-{n})=", f"## Eq. {n}: {title}", "", "$$", *lines, "$$", "",
                f"Derived or solved in {where}.", ""]
    return "\n".join(out)


def _finding(e: dict) -> str:
    """One line: where / in which form a refined claim holds; else holds or not as printed."""
    ap = e.get("as_printed", "")
    text = {"yes": "holds as printed", "no": "does not hold as printed",
            "": "not judged"}.get(ap, ap.removeprefix("where: "))
    return text if len(text) <= FINDING_MAX else text[: FINDING_MAX - 3].rstrip() + "..."


def summary(claims_json: str | Path) -> list[dict]:
    """id, section, verdict and a one-line finding of every claim of a report.

    Args:
        claims_json: the report's ``claims.json``.

    Returns:
        One dict per claim: ``id``, ``section``, ``where``, ``verdict``, ``finding``.
    """
    entries = json.loads(Path(claims_json).read_text())
    return [{"id": e["id"], "section": e.get("section", "paper"), "where": e["where"],
             "verdict": e["verdict"], "finding": _finding(e)} for e in entries]


def readme_table(rows: list[dict]) -> str:
    """The README's table: one row per claim, grouped by section.

    Args:
        rows: the :func:`summary` of a report.

    Returns:
        Markdown tables, one per section.
    """
    out = []
    for sec, title in SECTIONS.items():
        part = [r for r in rows if r["section"] == sec]
        if not part:
            continue
        out += [f"**{title}**", "", "| claim | where | verdict | finding |",
                "|---|---|---|---|"]
        out += [f"| `{r['id']}` | {r['where']} | {r['verdict']} | "
                f"{r['finding'].replace('|', '/')} |" for r in part]
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def update_readme(readme: str, rows: list[dict]) -> str:
    """The README with the claim table between its markers replaced.

    Args:
        readme: the README's text.
        rows: the :func:`summary` of a report.

    Returns:
        The new text.
    """
    i, j = readme.index(START), readme.index(END)
    return readme[: i + len(START)] + "\n" + readme_table(rows) + readme[j:]


def readme_current(readme_path: Path = ROOT / "README.md", summary_path: Path = SUMMARY) -> bool:
    """Whether the README's table is the one of the summary.

    Args:
        readme_path: the README.
        summary_path: the summary (``docs/claims-summary.json``).

    Returns:
        True when regenerating the table would change nothing.
    """
    text = readme_path.read_text()
    rows = json.loads(summary_path.read_text())
    return update_readme(text, rows) == text


# --------------------------------------------------------------------------- report pages
def _claim_page(e: dict, figures: list[str], criteria: str = "") -> str:
    lines = [f"# `{e['id']}`: {e['verdict']}", "",
             link_equations(f"*{e['where']}.* {e['statement']}", myst=True), "",
             f"**As printed:** {e.get('as_printed', '')}", ""]
    if criteria:
        module = "verification.claims." + Path(criteria).stem
        lines += [f"**Criteria:** [how this claim is judged]({criteria}) "
                  f"({{py:mod}}`{module}`)", ""]
    lines += [
             "| check | verdict | error | tolerance | within tol. |", "|---|---|---|---|---|"]
    for ch in e.get("checks", []):
        within = {True: "yes", False: "no", None: ""}[ch.get("within_tolerance")]
        lines.append(f"| {ch['check']} | {ch['verdict']} | {_num(ch.get('error'))} | "
                     f"{_num(ch.get('tolerance'))} | {within} |")
    lines += ["", "## Note", "", link_equations(e.get("note", ""), myst=True), ""]
    if e.get("falsifiers"):
        lines += ["## Falsifiers", ""] + [f"- `{f['test']}` gives {f['verdict']}"
                                          for f in e["falsifiers"]] + [""]
    if e.get("irrefutable"):
        lines += [f"Cannot be refuted: {e['irrefutable']}", ""]
    if figures:
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figures] + [""]
    return "\n".join(lines)


def _num(v) -> str:
    return "" if v is None else (f"{v:.3g}" if isinstance(v, float) else str(v))


def criteria_pages(docs: str | Path = ROOT / "docs") -> dict[str, str]:
    """Each registered claim's page of criteria (docs/howto/criteria/<claims module>.md).

    Args:
        docs: the documentation's source folder.

    Returns:
        Claim id -> the page's path relative to docs/report/, for the claims whose module has
        a page.
    """
    from verification.registry import load_all

    out = {}
    for cid, c in load_all().items():
        fn = c.check or (c.support[0][1] if c.support else None)
        stem = getattr(fn, "__module__", "").rpartition(".")[2]
        if stem and (Path(docs) / "howto" / "criteria" / f"{stem}.md").exists():
            out[cid] = f"../howto/criteria/{stem}.md"
    return out


def report_pages(claims_json: str | Path, out: str | Path,
                 figures_by_claim: dict[str, list[str]] | None = None,
                 criteria: dict[str, str] | None = None) -> list[Path]:
    """The report as MyST pages: index.md (the claims by section, verdict filters) and one
    page per claim.

    Args:
        claims_json: the report's ``claims.json``.
        out: the folder of the pages.
        figures_by_claim: each claim's image paths, relative to ``out``.
        criteria: each claim's page of criteria (:func:`criteria_pages`), relative to ``out``.

    Returns:
        The paths written, the overview first.
    """
    entries = json.loads(Path(claims_json).read_text())
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    figs = figures_by_claim or {}
    paths = []
    for e in entries:
        p = outdir / f"{e['id']}.md"
        atomic_write_text(p, _claim_page(e, figs.get(e["id"], []),
                                         (criteria or {}).get(e["id"], "")))
        paths.append(p)
    counts = {v: sum(e["verdict"] == v for e in entries)
              for v in ("confirmed", "refined", "refuted", "open")}
    gallery = (outdir / "figures.md").exists()
    idx = ["# The report", "", ", ".join(f"{n} {v}" for v, n in counts.items()) + "."
           + (" Every figure: [the gallery](figures.md)." if gallery else ""), "",
           "Show: " + " ".join(f'<button class="verdict-filter" data-verdict="{v}">{v}'
                               "</button>" for v in ("all", *counts)), ""]
    for sec, title in SECTIONS.items():
        part = [e for e in entries if e.get("section", "paper") == sec]
        if not part:
            continue
        idx += [f"## {title}", "", '<table class="claims">',
                "<tr><th>claim</th><th>where</th><th>verdict</th><th>as printed</th></tr>"]
        idx += [f'<tr data-verdict="{e["verdict"]}"><td><a href="{e["id"]}.html">{e["id"]}'
                f'</a></td><td>{e["where"]}</td><td>{e["verdict"]}</td>'
                f'<td>{_finding(e)}</td></tr>' for e in part]
        idx += ["</table>", ""]
    idx += (["```{toctree}", ":hidden:", ""] + [e["id"] for e in entries]
            + (["figures"] if gallery else []) + ["```", ""])
    p = outdir / "index.md"
    atomic_write_text(p, "\n".join(idx))
    return [p, *paths]


def figure_gallery(report: str | Path, out: str | Path) -> Path | None:
    """Every figure of a report on one page, each with the claims it supports.

    Args:
        report: the report folder (its ``figures/*.png``; ``index.md`` says which claims
            each supports).
        out: the folder of the report pages (docs/report).

    Returns:
        The page written (``figures.md``), or None for a report without figures.
    """
    rep = Path(report)
    pngs = sorted((rep / "figures").glob("*.png")) if (rep / "figures").exists() else []
    if not pngs:
        return None
    users: dict[str, list[str]] = {}
    for cid, images in _figures_by_claim(rep).items():
        for img in images:
            users.setdefault(Path(img).name, []).append(cid)
    lines = ["# Every figure", "", "Each figure of the report, with the claims it supports "
             "([what each shows](../figures.md)).", ""]
    for png in pngs:
        claims = ", ".join(f"[`{c}`]({c}.md)" for c in users.get(png.name, []))
        lines += [f"## `{png.stem}`", "", f"![{png.stem}](../_static/report/figures/{png.name})",
                  "", f"Supports: {claims}." if claims else "Supports no claim of its own.", ""]
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    path = outdir / "figures.md"
    atomic_write_text(path, "\n".join(lines))
    return path


#: the packages whose public modules the API reference documents
PACKAGES = ("theory", "numerics", "verification", "figures", "avalanches")


def public_modules() -> list[str]:
    """Every importable public module of PACKAGES (no name part starting with ``_``).

    Returns:
        The dotted module names, sorted.
    """
    import importlib
    import pkgutil

    out = []
    for pkg in PACKAGES:
        mod = importlib.import_module(pkg)
        out.append(pkg)
        for info in pkgutil.walk_packages(mod.__path__, prefix=f"{pkg}."):
            if not any(part.startswith("_") for part in info.name.split(".")):
                out.append(info.name)
    return sorted(out)


def api_pages(out: str | Path, modules: list[str] | None = None) -> list[Path]:
    """The API reference: docs/api/index.md and one autodoc page per module.

    Args:
        out: the folder of the pages.
        modules: the modules to document; default every public one.

    Returns:
        The paths written, the index first.
    """
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    mods = public_modules() if modules is None else modules
    paths = []
    for m in mods:
        p = outdir / f"{m}.md"
        atomic_write_text(p, f"# `{m}`\n\n```{{eval-rst}}\n.. automodule:: {m}\n   :members:\n"
                             "```\n")
        paths.append(p)
    rows = [f"- [`{m}`]({m}.md)" for m in mods]
    idx = (["# API reference", "", "Every public module, by package. Docstrings follow one "
            "convention (Google style: Args, Returns); a cited equation links to "
            "[the paper's equations](../paper.md).", ""] + rows
           + ["", "```{toctree}", ":hidden:", ""] + mods + ["```", ""])
    p = outdir / "index.md"
    atomic_write_text(p, "\n".join(idx))
    return [p, *paths]


def notebook_pages(src: str | Path, out: str | Path) -> list[Path]:
    """The executed notebooks of `make notebooks` copied into the site, with an index.

    Args:
        src: the folder of the executed notebooks (``*.ipynb``); without them the index says
            how to make them.
        out: the folder of the pages.

    Returns:
        The paths written, the index first.
    """
    import shutil

    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    nbs = sorted(Path(src).glob("*.ipynb")) if Path(src).exists() else []
    for nb in nbs:
        shutil.copy2(nb, outdir / nb.name)
    idx = ["# Notebooks", "", "The derivations of `theory/`, executed by `make notebooks` "
           "with their outputs.", ""]
    if not nbs:
        idx += ["(None here: run `make notebooks` before `make docs`.)", ""]
    idx += ["```{toctree}", ":maxdepth: 1", ""] + [nb.stem for nb in nbs] + ["```", ""]
    p = outdir / "index.md"
    atomic_write_text(p, "\n".join(idx))
    return [p, *(outdir / nb.name for nb in nbs)]


def prepare(report: str | Path, docs: str | Path = ROOT / "docs",
            modules: list[str] | None = None) -> None:
    """Everything `make docs` generates before sphinx-build, from a report.

    Args:
        report: the report folder of `make reproduce` (``claims.json``, figures, notebooks).
        docs: the documentation's source folder.
        modules: the modules with API pages; default every public one.

    Raises:
        FileNotFoundError: the report has no ``claims.json``.
    """
    import shutil

    rep, d = Path(report), Path(docs)
    claims = rep / "claims.json"
    if not claims.exists():
        raise FileNotFoundError(f"{claims} does not exist: run `make reproduce` first")
    static = d / "_static" / "report"
    shutil.rmtree(static, ignore_errors=True)
    for sub in ("figures", "work_precision"):
        if (rep / sub).exists():
            shutil.copytree(rep / sub, static / sub)
    shutil.rmtree(d / "report", ignore_errors=True)
    figure_gallery(rep, d / "report")  # before the overview, which links it
    report_pages(claims, d / "report", _figures_by_claim(rep), criteria_pages(d))
    shutil.rmtree(d / "notebooks", ignore_errors=True)
    notebook_pages(rep / "notebooks", d / "notebooks")
    shutil.rmtree(d / "api", ignore_errors=True)
    api_pages(d / "api", modules)


def main(argv: list[str] | None = None) -> int:
    """``python -m avalanches.site summary|docs --report DIR``.

    Args:
        argv: the command line without the program name; default ``sys.argv[1:]``.

    Returns:
        The exit status, 0.
    """
    p = argparse.ArgumentParser(prog="python -m avalanches.site", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("summary", "docs"))
    p.add_argument("--report", default="report")
    a = p.parse_args(argv)
    claims = Path(a.report) / "claims.json"
    if not claims.exists():
        p.error(f"{claims} does not exist: run `make reproduce` first")
    if a.what == "summary":
        rows = summary(claims)
        atomic_write_json(SUMMARY, rows, indent=1)
        readme = ROOT / "README.md"
        atomic_write_text(readme, update_readme(readme.read_text(), rows))
    else:
        prepare(a.report)
    return 0


def _figures_by_claim(report: Path) -> dict[str, list[str]]:
    """Each claim's images as report/index.md shows them under its note (its figures and
    work-precision plots), as paths from docs/report/ into docs/_static/report/, where the
    docs build copies report/figures and report/work_precision."""
    out: dict[str, list[str]] = {}
    current = None
    index = report / "index.md"
    for ln in index.read_text().splitlines() if index.exists() else []:
        m = re.match(r"^### `([^`]+)` \(", ln)
        if m:
            current = m.group(1)
            continue
        m = re.match(r"^!\[[^\]]*\]\(([^)]+)\)", ln)
        if m and current:
            out.setdefault(current, []).append(f"../_static/report/{m.group(1)}")
    return out


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
