"""Figures of the paper and beside it: ``avalanches figures [NAME ...]``.

:mod:`figures.registry` lists them (name -> module, the claims each supports, what it needs);
:mod:`figures.style` gives them one look. Each module has ``data(...)`` (the numbers behind
the figure, checked by tests/test_figures.py), ``draw(data)`` and the registered ``make``.

Figures compute from theory, numerics and :mod:`verification.studies` (the experiments the
claims judge), or read what ``avalanches verify`` wrote into the report; they import no claims
module, registry or report writer, so drawing a figure registers and runs no check
(tests/test_layering.py).
"""

__all__: list[str] = []
