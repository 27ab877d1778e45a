"""Sphinx configuration of the avalanches documentation (`make docs`).

Sphinx with MyST (Markdown pages, the README's former sections unchanged) and myst-nb (the
derivation notebooks as `make notebooks` executed them, not run again): the scientific-Python
convention (py-pde, scipy, Dedalus), with autodoc for the API reference from the docstrings.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "avalanches"
author = "the avalanches developers"
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.mathjax"]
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
suppress_warnings = ["myst.header"]


def _verbatim(app, what, name, obj, options, lines):
    """Docstrings are plain text written to be read next to the paper, not reStructuredText:
    show them as they are (a literal block), so that no markup is misread."""
    if lines:
        lines[:] = [".. code-block:: text", ""] + ["    " + ln for ln in lines] + [""]


def setup(app):
    app.connect("autodoc-process-docstring", _verbatim)
