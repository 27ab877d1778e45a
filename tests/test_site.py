"""The documentation's generated parts (avalanches.site): the README's claim table and its
source docs/claims-summary.json, and the report as site pages."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from avalanches import site

ROOT = Path(__file__).resolve().parents[1]


def test_readme_table_is_the_summary():
    assert site.readme_current(), ("README's claim table differs from docs/claims-summary.json: "
                                   "run `python -m avalanches.site summary --report report`")


def test_summary_is_the_last_report():
    """When a report of the same claims is here, its verdicts are the summary's."""
    report = ROOT / "report" / "claims.json"
    if not report.exists():
        pytest.skip("no report/claims.json here (make reproduce writes it)")
    now = {r["id"]: r["verdict"] for r in site.summary(report)}
    committed = {r["id"]: r["verdict"] for r in json.loads(site.SUMMARY.read_text())}
    if set(now) != set(committed):
        pytest.skip("report/claims.json is of another set of claims (an older report)")
    assert now == committed


def test_the_summary_pages_quote_the_last_report():
    """Every decimal number of the pages that summarise the report (findings, experiments)
    stands in a report of the same claims: typed from it, not from memory."""
    report = ROOT / "report" / "claims.json"
    if not report.exists():
        pytest.skip("no report/claims.json here (make reproduce writes it)")
    now = {r["id"] for r in site.summary(report)}
    if now != {r["id"] for r in json.loads(site.SUMMARY.read_text())}:
        pytest.skip("report/claims.json is of another set of claims (an older report)")
    text = report.read_text() + (ROOT / "report" / "index.md").read_text()
    for page in ("findings.md", "experiments.md"):
        numbers = set(re.findall(r"(?<![\w.])\d+\.\d+(?:e-?\d+)?",
                                 (ROOT / "docs" / page).read_text()))
        assert numbers and not sorted(n for n in numbers if n not in text), page


STAND_IN = [
    {"id": "a-claim", "section": "paper", "where": "Eq. (1)", "statement": "S.", "kind": "numeric",
     "verdict": "refined", "as_printed": "where: for x > 1", "note": "N.", "checks": [
         {"check": "analytic", "verdict": "refined", "error": 0.1, "tolerance": 1.0,
          "within_tolerance": True}], "falsifiers": [{"test": "tests/t.py::t", "verdict":
                                                       "refuted"}]},
    {"id": "b-claim", "section": "experiments", "where": "law", "statement": "T.",
     "kind": "numeric", "verdict": "refuted", "as_printed": "no", "note": "M.", "checks": []},
]


def test_report_pages_from_a_stand_in_report(tmp_path):
    cj = tmp_path / "claims.json"
    cj.write_text(json.dumps(STAND_IN))
    paths = site.report_pages(cj, tmp_path / "pages", {"a-claim": ["../x.png"]})
    names = sorted(p.name for p in paths)
    assert names == ["a-claim.md", "b-claim.md", "index.md"]
    index = (tmp_path / "pages" / "index.md").read_text()
    assert 'data-verdict="refined"' in index and "Against experiments" in index
    page = (tmp_path / "pages" / "a-claim.md").read_text()
    assert "for x > 1" in page and "![x](../x.png)" in page and "gives refuted" in page
    rows = site.summary(cj)
    assert rows[1]["finding"] == "does not hold as printed"
    table = site.readme_table(rows)
    assert "**Against experiments**" in table and "| `a-claim` |" in table


def _links(html: Path) -> list[str]:
    text = html.read_text(encoding="utf-8")
    return re.findall(r'(?:href|src)="([^"#?]+)[^"]*"', text)


def test_site_builds_without_warnings_and_every_link_resolves(tmp_path):
    """The site from the stand-in report (tests/data/report-standin), warnings as errors, with
    the API pages of a few modules (all of them: `make docs`); then every internal link and
    image of every page points to a file of the build."""
    import shutil

    from sphinx.cmd.build import build_main

    docs = tmp_path / "docs"
    shutil.copytree(ROOT / "docs", docs, ignore=shutil.ignore_patterns(
        "_build", "report", "api", "notebooks"))
    shutil.rmtree(docs / "_static" / "report", ignore_errors=True)
    site.prepare(ROOT / "tests" / "data" / "report-standin", docs,
                 modules=["theory", "theory.calibration", "avalanches.site"])
    out = tmp_path / "html"
    assert build_main(["-W", "--keep-going", "-q", "-b", "html", str(docs), str(out)]) == 0
    pages = list(out.rglob("*.html"))
    assert (out / "report" / "hstop-shape.html").exists() and len(pages) > 15
    assert 'id="paper-eq-12"' in (out / "paper.html").read_text(encoding="utf-8")
    api = (out / "api" / "avalanches.site.html").read_text(encoding="utf-8")
    assert "../paper.html#paper-eq-12" in api  # a docstring's "Eq. 12", linked
    assert 'class="field-list' in api  # napoleon rendered the Args/Returns sections
    claim = (out / "report" / "hstop-shape.html").read_text(encoding="utf-8")
    assert "../howto/criteria/experiments.html" in claim  # the claim's criteria, linked
    shown = {Path(src).name for page in pages for src in
             re.findall(r'src="([^"]+\.png)"', page.read_text(encoding="utf-8"))}
    assert "fig1-geometry.png" in shown  # a figure no claim shows: on the gallery page
    page = (out / "howto" / "modelling-choices.html").read_text(encoding="utf-8")
    assert "../paper.html#paper-eq-13" in page  # and a page's "Eq. 13"
    bad = []
    for page in pages:
        for link in _links(page):
            if link.startswith(("http:", "https:", "mailto:", "javascript:")):
                continue
            if not (page.parent / link).resolve().exists():
                bad.append(f"{page.relative_to(out)} -> {link}")
    assert not bad, bad[:10]


def test_every_public_module_gets_an_api_page(tmp_path):
    mods = site.public_modules()
    assert {"theory.calibration", "numerics.avalanche.fronts", "verification.registry",
            "figures.experiments", "avalanches.cli"} <= set(mods)
    assert not [m for m in mods if any(p.startswith("_") for p in m.split("."))]
    paths = site.api_pages(tmp_path, mods[:3])
    assert len(paths) == 4 and "automodule:: " + mods[0] in paths[1].read_text()


def test_equation_citations_become_links_outside_literals():
    link = site.link_equations
    assert link("Eq. 12 and Eqs. 12-13") == (":ref:`Eq. 12 <paper-eq-12>` and "
                                             ":ref:`Eqs. 12-13 <paper-eq-12>`")
    kept = "``Eq. 4`` :math:`Eq. 3` $Eq. 2$ Eq. 99"
    assert link(kept) == kept
    assert link("(Eq. (8))", myst=True) == "({ref}`Eq. (8) <paper-eq-8>`)"


@pytest.mark.skipif(not site.PAPER_TEX.exists(), reason="no paper source beside this clone")
def test_the_equations_page_is_the_papers():
    """docs/paper.md is what paper_page makes of the paper's source (every numbered equation)."""
    assert site.paper_page() == (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")


def test_paper_page_refuses_a_source_with_other_equations(tmp_path):
    tex = tmp_path / "p.tex"
    tex.write_text("\\begin{equation}a=b\\end{equation}")
    with pytest.raises(ValueError, match="1 numbered equations"):
        site.paper_page(tex)


def test_the_gallery_shows_every_figure_with_the_claims_it_supports(tmp_path):
    rep = tmp_path / "report"
    (rep / "figures").mkdir(parents=True)
    for name in ("a.png", "b.png"):
        (rep / "figures" / name).write_bytes(b"png")
    (rep / "index.md").write_text("### `x` (refined)\n\n![a](figures/a.png)\n")
    page = site.figure_gallery(rep, tmp_path / "pages").read_text()
    assert "../_static/report/figures/a.png" in page and "../_static/report/figures/b.png" in page
    assert "Supports: [`x`](x.md)." in page and "Supports no claim of its own." in page
    assert site.figure_gallery(tmp_path / "none", tmp_path / "pages2") is None
