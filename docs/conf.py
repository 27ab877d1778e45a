"""Sphinx configuration of the avalanches documentation (`make docs`).

Sphinx with MyST (Markdown pages) and myst-nb (the derivation notebooks as `make notebooks`
executed them, not run again): the scientific-Python convention (py-pde, scipy, Dedalus).
The API reference is autodoc with napoleon: docstrings in Google style (Args, Returns, as
py-pde's), the convention tests/test_docstrings.py checks. A docstring's "Eq. 12" becomes a
link to that equation on the page of the paper's equations (paper.md).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "avalanches"
author = "the avalanches developers"
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "README.md"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # the notebooks carry the outputs of `make notebooks`
html_theme = "alabaster"
html_static_path = ["_static"]
html_js_files = ["verdict-filter.js"]
html_css_files = ["site.css"]
html_title = "avalanches"
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # dataclass fields as :ivar: (no second description of the field)
napoleon_use_rtype = False
strip_signature_backslash = True  # napoleon escapes a parameter name ending in _ (delta_)
suppress_warnings = ["myst.header"]


def _equation_links(app, what, name, obj, options, lines):
    from avalanches.site import link_equations

    lines[:] = [link_equations(ln) for ln in lines]


_BLOCK = re.compile(r"(^```.*?^```|^\$\$.*?^\$\$|^#.*?$)", re.M | re.S)


def _page_equation_links(app, docname, source):
    """The same links in the Markdown pages: outside code fences, math blocks and headings
    (whose anchors stay as written)."""
    from avalanches.site import link_equations

    if Path(app.env.doc2path(docname)).suffix != ".md":
        return
    parts = _BLOCK.split(source[0])
    source[0] = "".join(p if i % 2 else link_equations(p, myst=True)
                        for i, p in enumerate(parts))


def _skip_fields(app, what, name, obj, skip, options):
    """A class's data members (dataclass and named-tuple fields) are described in its
    docstring's Args/Attributes (the convention): not listed a second time."""
    from functools import cached_property

    kept = (property, cached_property, classmethod, staticmethod)
    if what == "class" and not (callable(obj) or isinstance(obj, kept)):
        return True
    return None


def setup(app):
    app.connect("autodoc-process-docstring", _equation_links)
    app.connect("autodoc-skip-member", _skip_fields)
    app.connect("source-read", _page_equation_links)
