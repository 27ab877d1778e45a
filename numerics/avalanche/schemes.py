"""The time steppers of the A-h simulator (Eqs. 12-13) by name, order and SSP coefficient.

The module imports neither numpy nor numba, so that the command line and the studies list the
schemes without compiling the kernels. The formulas, orders and step limits are on the
documentation's page of the A-h simulator; the steppers are :mod:`numerics.avalanche.kernels`.

``STAGES[name]`` is the number of stages s: the integrating-factor SSPRK(s,2) schemes
"if-ssprk2" (s = 2), "if-ssprk2-s3", "-s4", "-s5" (order 2, SSP coefficient s - 1: a step is
s - 1 Euler stages' positivity limits long), and the single Euler stages "if-euler"
(Lawson-Euler) and "euler" (forward Euler), order 1, SSP coefficient 1.
"""

from __future__ import annotations

__all__ = ["DEFAULT_SCHEME", "DESIGN_ORDER", "SCHEMES", "SSP_COEFFICIENT", "STAGES"]

STAGES = {"if-ssprk2": 2, "if-ssprk2-s3": 3, "if-ssprk2-s4": 4, "if-ssprk2-s5": 5,
          "if-euler": 1, "euler": 1}
SCHEMES = tuple(STAGES)
#: the scheme of ``avalanches simulate`` and of the verification runs (its choice -- the
#: work-precision of every scheme on the performance page of the documentation)
DEFAULT_SCHEME = "if-ssprk2-s3"
DESIGN_ORDER = {name: 2 if s > 1 else 1 for name, s in STAGES.items()}
#: the step is this many times the Euler stage's positivity limit
SSP_COEFFICIENT = {name: max(1, s - 1) for name, s in STAGES.items()}
