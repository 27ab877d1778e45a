"""The time steppers of the A-h simulator by name (numpy-free, numba-free: the command line
and the studies list them without compiling the kernels). Formulas, orders and step limits:
:mod:`numerics.avalanche.simulator`.

``STAGES[name]`` is the number of stages s: the integrating-factor SSPRK(s,2) schemes
"if-ssprk2" (s = 2), "if-ssprk2-s3", "-s4", "-s5" (order 2, SSP coefficient s - 1: a step is
s - 1 Euler stages' positivity limits long), and the single Euler stages "if-euler"
(Lawson-Euler) and "euler" (forward Euler), order 1, SSP coefficient 1.
"""

from __future__ import annotations

STAGES = {"if-ssprk2": 2, "if-ssprk2-s3": 3, "if-ssprk2-s4": 4, "if-ssprk2-s5": 5,
          "if-euler": 1, "euler": 1}
SCHEMES = tuple(STAGES)
#: the scheme of ``avalanches simulate`` and of the verification runs: README, "A-h simulator
#: performance" (the work-precision of every scheme and the accuracy against if-ssprk2)
DEFAULT_SCHEME = "if-ssprk2-s3"
DESIGN_ORDER = {name: 2 if s > 1 else 1 for name, s in STAGES.items()}
#: the step is this many times the Euler stage's positivity limit
SSP_COEFFICIENT = {name: max(1, s - 1) for name, s in STAGES.items()}
