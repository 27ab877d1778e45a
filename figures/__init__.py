"""Figures of the paper and beside it (issue #5): ``avalanches figures [NAME ...]``.

:mod:`figures.registry` lists them (name -> module, the claims each supports, what it needs);
:mod:`figures.style` gives them one look. Each module has ``data(...)`` (the numbers behind
the figure, checked by tests/test_figures.py), ``draw(data)`` and the registered ``make``.
"""
