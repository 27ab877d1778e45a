"""The measurements of the claims "Against experiments" (verification.claims.experiments): the
calibration of the model to each h_stop law, the predictions it makes with the mapping fixed,
and the A-h runs placed in (theta, h / d). Registers no claim.

Sampling settings (fixed with the criteria, before the first fit):
"""

from __future__ import annotations

#: eta is fitted where Fr = beta h / h_stop is matched exactly: the middle angle of fp2003's
#: range and h / h_stop = 3 (inside the flow rule's measured h / h_stop ~ 1 .. 10)
ETA_POINT = {"law": "fp2003-glass", "theta": "mid", "h_over_hstop": 3.0}
#: the flow rule is compared at four angles evenly over fp2003's h_stop range (its ends
#: included) and h / h_stop = 1.5 .. 10 (the flow rule's measured range), 12 values in log
FLOW_ANGLES = 4
FLOW_H = (1.5, 10.0, 12)
#: the A-h runs: three angles evenly over the calibrated band delta > 1 inside fp2003's range
#: (the A-h model has an unstable band only there) and three band positions
TYPE_ANGLES = 3
TYPE_Q = (0.2, 0.5, 0.8)
#: alpha of the runs: the paper's point B value; tau follows from alpha = ALPHA_0 U tau / ell
TYPE_ALPHA = 0.05
