"""Experiments shared by the claims and the figures.

The cached avalanche runs of Eqs. 12-13 (:mod:`verification.studies.runs`), the A-h run specs,
spreading references, per-run measurements and sweeps (:mod:`verification.studies.specs`,
:mod:`verification.studies.sweep`), convergence and work-precision data
(:mod:`verification.studies.convergence`, :mod:`verification.studies.work_precision`), the
trigger studies (:mod:`verification.studies.triggers`), the stability-diagram points of Eq. 4
(:mod:`verification.studies.stability`), the front speeds outside 0 < delta < 1
(:mod:`verification.studies.fronts`) and Pouliquen's normalisation
(:mod:`verification.studies.pouliquen`). Studies register no claim: they import no claims
module, no registry or report writer and no figure (``tests/test_layering.py``).
"""

__all__: list[str] = []
