"""Claim ``ah-reduction`` (issue 13): "Eqs. (12)-(13) describe the avalanches of Eq. (4) with
mass conservation" -- the A-h model against the depth-resolved model it reduces
(:mod:`numerics.depth`), on the same problems, in 1D downhill (a layer uniform in y).

Criteria (fixed before the comparison runs; one exploratory pair of runs at point A to t = 60,
dx = 1, nz = 16, preceded them and showed both models forming a pile-up and a trace of the
same depth, h_min 1.91 and 1.94, with the A-h front faster):
"""

from __future__ import annotations

#: a quantity agrees when |A-h - depth| <= AGREE_REL |depth| + the depth value's resolution
#: error (the larger of its changes under dx -> dx/2 and nz -> 2 nz): 20 %, about the one-mode
#: flux's own error at point B (17 %, claim mass-conservation), the loosest reading of
#: "describe" that still separates a reduction that works from one that does not
AGREE_REL = 0.20
#: the quantities compared per trigger run (each a row of the table): the downhill front
#: speed, the trace depth h0 - h_min, the front's height max h - h0, and the type
QUANTITIES = ("front_speed", "trace_deficit", "front_height")
#: uniform layers (item 1): the flowing state's flux, J of the depth-resolved stationary layer
#: against alpha h^3 A+ of Eq. (12)'s flowing branch, over the bistable band at each delta
UNIFORM_DELTAS = (1.07, 1.2, 1.5, 1.8)
#: the nucleation threshold (smallest a0 of the width-5 trigger that nucleates) agrees when
#: the two brackets, widened by AGREE_REL, overlap
NUCLEATION_TOL = 0.01   # bisection down to this bracket in a0
#: verdict: 'confirmed' if every row agrees and the type matches everywhere; 'refined' if the
#: type matches at points A and B and at least HOLDS_MIN of the rows agree (the note says
#: where it holds); 'refuted' otherwise (a different type at A or B, or most rows off)
HOLDS_MIN = 0.5
