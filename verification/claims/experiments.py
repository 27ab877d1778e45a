"""Against experiments: the model calibrated to glass beads (theory.calibration, the laws of
theory.experiments) and judged on what was not fitted.

Claims (section "Against experiments"): ``hstop-shape``, ``hstart-prediction``,
``flow-rule``, ``daerr-douady-types``. The measurements are in
:mod:`verification.studies.experiments`; here only the criteria and the judges.

Criteria (fixed on 2026-12-24 before the first fit was run; a change afterwards is recorded
here with the verdict it gave):

* hstop-shape -- the fit follows a law as well as the law follows its data when the largest
  |log(h_s model / h_stop law)| over the law's range (h_stop / d = 1 .. 20) is at most
  SHAPE_TOL (the laws' "few per cent": theory.calibration.LAW_SCATTER): confirmed. Refined
  when that holds on a contiguous part of the range covering at least PART_MIN of it in
  log h_stop (the row says which part); refuted otherwise. Judged on each law that may be a
  basis (fp2003, pf2002); the p1999 fits are sensitivity rows.
* hstart-prediction -- the mapping fitted to pf2002's h_stop alone predicts its measured
  h_start: (i) the divergence angle of ell h_c, arctan(phi1), against delta3 = 22.2 deg
  within hypot(ANGLE_SIGMAS x its standard error, ANGLE_RES); (ii) the curve ell h_c(theta)
  against the h_start law over its range (h_start / d = 1 .. 20) within SHAPE_TOL, as
  above. Confirmed when both hold; refuted when (i) fails and (ii) holds on less than
  PART_MIN of the range; refined otherwise.
* flow-rule -- eta fitted at ETA_POINT (one angle, one h / h_stop) with the mapping of
  fp2003's h_stop fit; then Fr = u / sqrt(g h cos theta) of the model's stationary flow
  against Fr = beta h / h_stop (beta = 0.136) on FLOW_ANGLES x FLOW_H (h / h_stop). Confirmed
  when every |log(Fr model / Fr law)| <= SHAPE_TOL; refined when at every angle it holds on
  a contiguous part of at least PART_MIN of the h / h_stop range in log; refuted otherwise.
  The spread over theta at fixed h / h_stop (the collapse the paper says fails) is reported.
* daerr-douady-types -- A-h runs at the calibrated beta and delta0(theta), h0 = h / ell, at
  TYPE_ANGLES and band positions TYPE_Q (q = (h0 - h_s)/(h_c - h_s)); alpha from Eq. (13)
  with eta fitted as above and tau, which no law measures, set by TYPE_ALPHA (the tau it
  implies is reported). The observations: (a) the run nearest h_stop at each angle is
  triangular, (b) the run nearest h_start is uphill, (c) along each angle no uphill run lies
  below a triangular one, (d) the opening angle psi of the triangular runs at the lowest q
  grows with theta. Confirmed when (a)-(d) hold; refuted when (a) and (b) both fail at every
  angle (the types reversed or absent); refined otherwise.
"""

from __future__ import annotations

from ..studies.experiments import (  # noqa: F401  (the criteria shared with the study)
    ETA_POINT,
    FLOW_ANGLES,
    FLOW_H,
    TYPE_ALPHA,
    TYPE_ANGLES,
    TYPE_Q,
)

SHAPE_TOL = 0.05        # theory.calibration.LAW_SCATTER: the laws' few per cent, in log h
PART_MIN = 0.5          # refined: the statement holds on at least half of the range (in log)
ANGLE_SIGMAS = 2.0      # the divergence angle within two standard errors of the fit ...
ANGLE_RES = 0.1         # ... and the published angles' last digit (deg; fp2003's theta1 =
#                         20.9 and pf2002's delta1 = 21.0 for the same beads)
