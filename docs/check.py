"""`make docs-check`: open the built site in headless Chromium, as a reader would, and fail on a
page that does not load, a broken image or internal link, or a console error; a screenshot of
each page under docs/_build/screenshots/.

    python docs/check.py [--site docs/_build/html] [--chromium /usr/bin/chromium]

The pages: the index, the report overview, one claim page, one notebook (or the notebooks'
index when none was built), one API page, and the figure gallery where there is one (every
figure of the report must load).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

ROOT = Path(__file__).resolve().parent
#: Chromium on a closed network: no background connections, a fresh profile, no sandbox (root)
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def pages(site: Path) -> list[Path]:
    """The pages the check opens (module docstring)."""
    claims = sorted(p for p in (site / "report").glob("*.html")
                    if p.name not in ("index.html", "figures.html"))
    nbs = sorted(p for p in (site / "notebooks").glob("*.html") if p.name != "index.html")
    gallery = site / "report" / "figures.html"  # every figure: each image must load
    out = [site / "index.html", site / "report" / "index.html",
           claims[0] if claims else site / "report" / "index.html",
           nbs[0] if nbs else site / "notebooks" / "index.html",
           site / "api" / "theory.calibration.html"] + ([gallery] if gallery.exists() else [])
    missing = [str(p) for p in out if not p.exists()]
    if missing:
        raise SystemExit(f"docs-check: pages missing from the build: {missing} (make docs)")
    return out


def internal_target(page: Path, href: str) -> Path | None:
    """The file an internal link points to (None for external links and in-page anchors)."""
    u = urlparse(href)
    if u.scheme in ("http", "https", "mailto", "javascript") or href.startswith("#"):
        return None
    if u.scheme == "file":
        return Path(unquote(u.path))
    return (page.parent / unquote(u.path)).resolve()


def check_page(browser, page_path: Path, site: Path, shots: Path) -> list[str]:
    """The problems of one page (empty: none) and its screenshot."""
    problems: list[str] = []
    pg = browser.new_page(viewport={"width": 1280, "height": 900})
    pg.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
          if m.type == "error" else None)
    pg.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    pg.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    resp = pg.goto(page_path.as_uri(), wait_until="load")
    if resp is not None and not resp.ok:
        problems.append(f"status {resp.status}")
    broken = pg.eval_on_selector_all(
        "img", "els => els.filter(e => !(e.complete && e.naturalWidth > 0)).map(e => e.src)")
    problems += [f"broken image: {src}" for src in broken]
    for href in pg.eval_on_selector_all("a[href]", "els => els.map(e => e.getAttribute('href'))"):
        target = internal_target(page_path, href)
        if target is not None and not target.exists():
            problems.append(f"broken link: {href}")
    shots.mkdir(parents=True, exist_ok=True)
    name = "-".join(page_path.relative_to(site).with_suffix("").parts)
    pg.screenshot(path=str(shots / f"{name}.png"), full_page=False)
    pg.close()
    return problems


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--site", default=str(ROOT / "_build" / "html"))
    p.add_argument("--chromium", default="/usr/bin/chromium")
    a = p.parse_args(argv)
    from playwright.sync_api import sync_playwright

    site = Path(a.site).resolve()
    shots = site.parent / "screenshots"
    failed = 0
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=a.chromium, args=ARGS)
        for page in pages(site):
            problems = check_page(browser, page, site, shots)
            rel = page.relative_to(site)
            print(f"docs-check: {rel}: " + ("ok" if not problems else "; ".join(problems)))
            failed += bool(problems)
        browser.close()
    print(f"docs-check: screenshots in {shots}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
