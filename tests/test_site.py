"""The documentation's generated parts (avalanches.site): the README's claim table and its
source docs/claims-summary.json, and the report as site pages."""

from __future__ import annotations

import json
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
