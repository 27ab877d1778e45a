"""Grid-refinement orders of the A-h simulator (Eqs. 12-13 of Aranson & Tsimring 2001), a
reduced version of verification.studies.convergence: points A and B on a 24 x 12 domain
(inflow-outflow), trigger a0 = 1, width 5 at (Lx/2, Ly/2), spacings dx = dy = 1, 1/2, 1/4
against if-ssprk2 at dx = 1/8, at t = 1. The trigger sits 12 from the inflow x = 0, as in the
default study (48 x 24, Lx/4): at Lx/4 = 6 it would put A = 0.24 at the inflow, whose ghost
value A = 0 at x = -dx/2 is a first-order boundary term that then dominates (every scheme
~1.1-1.4, measured); at distance 12 A there is 3e-3 and the term is small.

Design orders: if-ssprk2 2 (integrating-factor SSP-RK2, 5-point Laplacian, MUSCL-minmod flux),
if-euler and euler 1 (first-order upwind flux of h). t = 1 is the smooth time: max |h_x| agrees
between the finest grid and the reference (checked below; the front steepens into a shock
of h_t + alpha (h^3 A)_x = 0 after t ~ 2, where every scheme is at most first order in h).

The band. At fixed t the L1 error is e(dx) = C dx^p (1 + a dx + ...), measured against a
reference with its own error. The fitted log-log slope over dx = 1 ... 1/4 deviates from p by
  (i)   the reference's error: for the same scheme e ~ C (dx^2 - dx_ref^2), which raises the
        slope by +0.20 (least-squares slope of log(1 - (dx_ref/dx)^2) over the three
        spacings); for the first-order schemes the reference's second-order error
        C' dx_ref^2 is a few per cent of C dx: below 0.05;
  (ii)  the next term a dx, |a| ~ 1/l with l the shortest length of the fields at t = 1
        (A: trigger width / sqrt(2) = 3.5; h: h0 / max|h_x| = 8.6 at A, 5.7 at B), so
        a <= 0.3 and the slope moves by log((1 + a)/(1 + a/4)) / log 4 <= 0.15 either way;
  (iii) the minmod limiter, which clips the h reconstruction of if-ssprk2 to first order in
        the O(1) cells at each extremum of h: an L1 term O(dx^2) of large constant that lowers
        the observed h order pre-asymptotically (by ~0.2, tests/test_avalanche.py: h ~1.8).
  (iv)  the inflow boundary's first-order term (above): lowers the slope by ~0.1 (measured:
        against periodic x, A's order is 0.1 higher).
(i) raises, (iii) and (iv) lower the slope, so the deviation lies in [-0.45, +0.35]. The band is
0.5: that bound with a little margin, and the widest band that still separates order 1 from
order 2 (the test must fail if the h flux of if-ssprk2 degrades to first order, or if a
first-order scheme passes as second order: both are asserted). Checked: with the MUSCL
reconstruction switched off inside if-ssprk2 (a first-order h flux, reference included) its h
order comes out 1.36 (A) / 1.34 (B) and test_if_ssprk2_is_second_order fails. For the
first-order schemes A is discretized to second order itself (Laplacian; O(dt) = O(dx^2)) and
takes the O(dx) error of h only through lambda(h) and delta(h_x); at t = 1 that has not yet
overtaken its own error (A's order ~1.65), so the scheme's order is that of its lowest-order
field, h.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from numerics.avalanche.params import TriggerSpec
from numerics.avalanche.schemes import SCHEMES
from numerics.support import block_mean, corrected_order, pairwise_orders
from verification.studies.convergence import (
    ConvergenceSetup,
    convergence_evidence,
    convergence_study,
)

REDUCED = ConvergenceSetup(Lx=24.0, Ly=12.0, spacings=(1.0, 0.5, 0.25), ref_spacing=0.125,
                           times=(1.0,), trigger=TriggerSpec(x0_frac=0.5), repeats=1)
BAND = 0.5


@pytest.fixture(scope="module")
def reduced():
    return convergence_study(REDUCED)


def _orders(res, point: str, fld: str) -> dict[str, float]:
    return {s: o["observed"] for s, o in res.summary["orders"][point]["1"][fld].items()}


def test_test_time_is_smooth(reduced):
    for pt in ("A", "B"):
        sm = reduced.summary["smoothness"][pt]["1"]
        print(pt, sm)
        assert sm["resolved"], sm


@pytest.mark.parametrize("point", ["A", "B"])
def test_if_ssprk2_is_second_order(reduced, point):
    for fld in ("h", "A"):
        o = reduced.summary["orders"][point]["1"][fld]["if-ssprk2"]
        print(point, fld, o)
        assert abs(o["observed"] - 2.0) <= BAND, (point, fld, o)


@pytest.mark.parametrize("point", ["A", "B"])
def test_first_order_schemes_are_first_order(reduced, point):
    h, a = _orders(reduced, point, "h"), _orders(reduced, point, "A")
    print(point, "h", h, "A", a)
    for scheme in ("if-euler", "euler"):
        assert abs(min(h[scheme], a[scheme]) - 1.0) <= BAND, (point, scheme, h, a)
        # the band separates the orders: a first-order scheme fails the second-order check
        assert abs(h[scheme] - 2.0) > BAND, (point, scheme, h)
        # A between its own second order and the first order it inherits from h
        assert h[scheme] - BAND <= a[scheme] <= 2.0 + BAND, (point, scheme, a)


def test_studies_record_every_run(reduced):
    assert set(reduced.studies) == {(pt, 1.0, f) for pt in ("A", "B") for f in ("h", "A")}
    for st in reduced.studies.values():
        assert set(st.methods) == set(SCHEMES)
        for mr in st.methods.values():
            assert [r.resolution for r in mr.runs] == [1.0, 0.5, 0.25]
            assert all(r.error > 0 and r.seconds > 0 for r in mr.runs)
            errs = [r.error for r in mr.runs]
            assert errs == sorted(errs, reverse=True)  # errors fall under refinement


def test_block_mean_and_orders_helpers():
    u = np.arange(24.0).reshape(4, 6)
    np.testing.assert_allclose(block_mean(u, 2), [[3.5, 5.5, 7.5], [15.5, 17.5, 19.5]])
    with pytest.raises(ValueError):
        block_mean(u, 4)
    dxs = [1.0, 0.5, 0.25]
    errs = [3.0 * (d**2 - 0.125**2) for d in dxs]
    assert corrected_order(dxs, errs, 0.125) == pytest.approx(2.0, abs=1e-3)
    assert pairwise_orders(dxs, [d**1.5 for d in dxs]) == pytest.approx((1.5, 1.5))


def test_setup_validation():
    with pytest.raises(ValueError, match="divide"):
        ConvergenceSetup(spacings=(1.0, 0.7))
    with pytest.raises(ValueError, match="reference spacing"):
        ConvergenceSetup(spacings=(1.0, 0.5), ref_spacing=0.5)
    with pytest.raises(ValueError, match="increasing"):
        ConvergenceSetup(times=(1.0, 0.5))


def test_evidence_is_json_ready():
    tiny = ConvergenceSetup(Lx=16.0, Ly=8.0, spacings=(2.0, 1.0), ref_spacing=0.5,
                            times=(0.2,), points=("A",), schemes=("if-euler",))
    ev = convergence_evidence(tiny)
    assert set(ev) == {"work_precision", "orders", "note"}
    assert len(ev["work_precision"]) == 2
    assert set(ev["orders"]) == {"point A, t = 0.2, h", "point A, t = 0.2, A"}
    assert all(math.isfinite(v) for o in ev["orders"].values() for v in o.values())
    json.dumps(ev)
