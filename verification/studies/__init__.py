"""Experiments shared by the claims and the figures: cached avalanche runs, run specs,
convergence and work-precision data, trigger studies. Studies register no claim."""
