"""Experiments shared by the claims and the figures: cached avalanche runs (runs), the A-h
run specs, spreading references, per-run measurements and sweeps (specs), convergence and
work-precision data (convergence, work_precision), trigger studies (triggers), the
stability-diagram points of Eq. (4) (stability), front speeds outside 0 < delta < 1 (fronts)
and Pouliquen's normalisation (pouliquen). Studies register no claim: they import no claims
module, no registry or report writer, no figure (tests/test_layering.py)."""
