"""Numerics: finite-difference simulators and independent solvers that check :mod:`theory`.

Issue #3 adds the rho-equation simulator, issue #4 the A-h avalanche simulator.
"""
