"""Tests of verification.studies.triggers (tiny grids; the studies themselves are in the
module's main and the report)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from numerics.avalanche.simulator import initial_state
from verification.studies import triggers as st


def test_h_bump_trigger_adds_the_gaussian_mass():
    base = st.Case("A", Lx=80.0, Ly=40.0, dx=0.5)
    bumped = st.Case("A", Lx=80.0, Ly=40.0, dx=0.5, dh=1.5, wh=4.0)
    s0, s1 = st.triggered_state(base), st.triggered_state(bumped)
    p = base.params()
    np.testing.assert_array_equal(s0.A, initial_state(p).A)
    np.testing.assert_array_equal(s0.A, s1.A)
    added = float((s1.h - s0.h).sum()) * p.dx * p.dy
    assert added == pytest.approx(1.5 * math.pi * 4.0**2, rel=1e-6)  # bump far from edges


def test_run_case_summary_and_json(tmp_path):
    r = st.run_case(st.Case("A", Lx=40.0, Ly=20.0, dx=1.0, t_end=4.0, n_snap=2))
    assert r.t == pytest.approx([2.0, 4.0])
    assert all(math.isfinite(v) for v in r.a_max + r.dh_max + r.trace_area)
    assert r.mass_drift < 1e-13  # mass + outflow conserved to round-off
    assert r.dh_max[-1] > 1.0  # the default trigger piles h into a ridge at point A
    assert r.kind in ("triangular", "uphill", "none")
    path = tmp_path / "s.json"
    st.write_json(str(path), [r])
    data = json.loads(path.read_text())
    assert data["a_tol"] == st.A_TOL and data["runs"][0]["case"]["point"] == "A"


def test_weak_trigger_dies_at_point_A():
    """a0 = 0.05, w = 10 is below the nucleation threshold at point A: A decays."""
    r = st.run_case(st.Case("A", a0=0.05, w=10.0, Lx=60.0, Ly=30.0, dx=1.0, t_end=30.0,
                            n_snap=3))
    assert np.all(np.diff(r.a_max) < 0) and r.a_max[-1] < 0.5 * st.A_TOL
    assert r.kind == "none"


def test_point_B_moves_uphill_point_A_does_not():
    """Default trigger, 100 x 50 at dx = 1 to t = 20 (the resolution-check setting, where
    dx = 1, 1/2, 1/3 agree to 3 % in the edges): B's uphill edge passes the trigger x_t = 25
    by far more than the 5-cell margin; A's ends downhill of x_t. A is followed to t = 60:
    until t ~ 20 its trigger is still decaying into the ridge (integral of A falling), which
    the classifier calls 'none' (not yet an avalanche); by t = 60 the ridge grows."""
    ra = st.run_case(st.Case("A", Lx=100.0, Ly=50.0, dx=1.0, t_end=60.0, n_snap=6))
    rb = st.run_case(st.Case("B", Lx=100.0, Ly=50.0, dx=1.0, t_end=20.0, n_snap=4))
    assert rb.kind == "uphill" and rb.upper[-1] < 25.0 - 10.0
    assert ra.kind == "triangular" and ra.upper[-1] > 25.0
