"""theory.experiments (the published laws, copied with their provenance) and theory.calibration
(the model <-> laboratory map and its fit)."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from theory import calibration as C
from theory import experiments as E
from theory.stationary import existence_limit


def test_the_data_is_the_shared_file_it_was_copied_from():
    raw = E.DATA_FILE.read_bytes()
    assert hashlib.sha256(raw).hexdigest() == E.DATA_SHA256
    assert E.DATA_SHA256 in (E.DATA_FILE.parent / "PROVENANCE.md").read_text()
    assert {"fp2003-glass", "pf2002-glass"} <= set(E.laws())
    assert [k for k, v in E.laws().items() if not v.basis] == [
        "p1999-glass-exp-0.5mm", "p1999-glass-exp-1.15mm"]


@pytest.mark.parametrize("lid", sorted(E.laws()))
def test_each_law_inverts_and_reproduces_its_published_form(lid):
    L = E.law(lid)
    th = np.linspace(L.theta1 + 0.3, L.theta2 - 0.3, 7)
    h = L.h_stop(th)
    assert np.all(h > 0) and np.all(np.diff(h) < 0)  # thinner deposits on steeper planes
    np.testing.assert_allclose(L.theta_stop(h), th, rtol=1e-12)
    t = np.tan(np.radians(th))  # the published relation itself
    g = 1 / (1 + h / L.scale) if L.form == "rational" else np.exp(-h / L.scale)
    np.testing.assert_allclose(L.tan1 + (L.tan2 - L.tan1) * g, t, rtol=1e-12)


def test_pf2002_h_start_lies_above_h_stop_and_inverts():
    L = E.law("pf2002-glass")
    th = np.linspace(*L.start_range(), 5)
    hs = L.h_start(th)
    assert np.all(hs > L.h_stop(th))
    np.testing.assert_allclose(L.theta_start(hs), th, rtol=1e-12)
    with pytest.raises(ValueError, match="only pf2002-glass"):
        E.law("fp2003-glass").h_start(25.0)
    for h in (0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="h must be > 0"):
            L.theta_start(h)


def test_laws_refuse_angles_outside_their_range_and_unknown_ids():
    L = E.law("fp2003-glass")
    with pytest.raises(ValueError, match="finite and positive only for 20.9 < theta < 32.76"):
        L.h_stop(20.0)
    with pytest.raises(ValueError, match="valid:"):
        E.law("sand")
    assert E.peer_model().h_stop_over_d(25.0) > 0


# --------------------------------------------------------------------------- the map
MAT = C.Material("test", 5e-4, 0.38, 0.42, 2.2, eta=2e-4, tau=0.02)


def test_delta_and_theta_are_inverse_and_follow_the_definition():
    th = np.array([21.0, 23.0, 27.0])
    d = MAT.delta(th)
    np.testing.assert_allclose(d, (np.tan(np.radians(th)) - 0.38) / 0.04, rtol=1e-14)
    np.testing.assert_allclose(MAT.theta(d), th, rtol=1e-12)
    assert MAT.delta(MAT.theta_one) == pytest.approx(1.0)
    assert MAT.beta == pytest.approx(25.0)


def test_lengths_velocities_and_alpha_in_physical_units():
    th = 25.0
    d = MAT.delta(th)
    assert MAT.h_stop(th) == pytest.approx(2.2 * 5e-4 * existence_limit(d).h_s, rel=1e-8)
    assert MAT.h_start(th) == pytest.approx(2.2 * 5e-4 * math.pi / (2 * math.sqrt(d - 1)))
    u = 9.81 * math.sin(math.radians(th)) * (2.2 * 5e-4) ** 2 / 2e-4
    assert MAT.velocity_unit(th) == pytest.approx(u)
    assert MAT.alpha(th) == pytest.approx(2 * (math.pi**2 - 8) / math.pi**3 * u * 0.02 / 1.1e-3)
    h = 3 * MAT.h_stop(th)
    assert MAT.froude(h, th) == pytest.approx(MAT.mean_velocity(h, th) / math.sqrt(
        9.81 * h * math.cos(math.radians(th))))


def test_the_map_refuses_what_the_model_cannot_answer():
    with pytest.raises(ValueError, match="h_stop is finite only above theta"):
        MAT.h_stop(20.0)  # delta < 1/2: no flowing state at any depth
    with pytest.raises(ValueError, match="h_start is finite only above theta"):
        MAT.h_start(21.5)  # delta < 1: rest never loses stability
    with pytest.raises(ValueError, match="tau is not set"):
        MAT.with_(tau=None).alpha(25.0)
    with pytest.raises(ValueError, match="need 0 <= phi0 < phi1"):
        C.Material("bad", 5e-4, 0.42, 0.38, 2.0)
    with pytest.raises(ValueError, match="theta must lie in"):
        MAT.delta(95.0)


def test_material_round_trips_through_json(tmp_path):
    m = MAT.with_(cov=((1e-4, 0.0, 0.0), (0.0, 1e-4, 0.0), (0.0, 0.0, 0.01)))
    p = tmp_path / "m.json"
    p.write_text(json.dumps(m.to_json()))
    assert C.Material.load(p) == m
    assert m.stderr["ell"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="not a material file"):
        C.Material.from_json({"format": "other"})


def test_hs_fast_interpolates_the_float_path_to_1e_7():
    """Between the spline's nodes (the worst place) and above delta = 2 (h_s = h_c there),
    against theory.existence_limit."""
    u = np.linspace(*C._U_RANGE, C._N_TABLE)
    mid = 0.5 * (u[1:] + u[:-1])[::10]
    d = np.concatenate([0.5 + np.exp(mid), [1.999, 2.0, 2.5, 7.0, 80.0]])
    ref = np.array([existence_limit(x).h_s for x in d])
    np.testing.assert_allclose(C.hs_fast(d), ref, rtol=1e-7)  # 4.5e-8 measured
    with pytest.raises(ValueError, match="no flow exists for delta <= 1/2"):
        C.hs_fast(0.5)


class _ModelLaw:
    """A stand-in law that is the model itself (phi0 = 0.37, phi1 = 0.45, ell = 1.7)."""

    id, d, tan1, tan2 = "model", 1e-3, 0.40, 0.60
    truth = C.Material("truth", 1e-3, 0.37, 0.45, 1.7)

    def h_stop(self, theta):
        return self.truth.h_stop(theta)

    def theta_stop(self, h):
        from scipy.optimize import brentq

        hs = np.atleast_1d(np.asarray(h, dtype=float))
        out = [brentq(lambda t, x=x: self.truth.h_stop(t) - x, self.truth.theta_half + 1e-6,
                      80.0) for x in hs]
        return np.asarray(out) if np.ndim(h) else out[0]


def test_fit_recovers_a_law_the_model_can_follow():
    cal = C.fit_hstop(_ModelLaw())
    m = cal.material
    assert cal.success and cal.max_abs < 1e-6
    assert (m.phi0, m.phi1, m.ell) == (pytest.approx(0.37, abs=1e-5),
                                       pytest.approx(0.45, abs=1e-5), pytest.approx(1.7, rel=1e-4))
    # a perfect fit: the standard errors are the law's scatter propagated
    assert 0 < cal.stderr["phi1"] < 0.05 and cal.stderr["theta_one"] > 0


def test_shapes_the_model_can_and_cannot_follow():
    import sympy as sp

    s = C.shape_asymptotics()
    assert s.ratio_rational == 0  # the rational law's pole outgrows the model's logarithm
    B = sp.Symbol("B", positive=True)
    assert sp.simplify(s.ell_matching_exponential - B / sp.sqrt(2)) == 0
    assert "log(x)" in str(s.model_divergence) and str(s.rational_divergence).endswith("/x - L")
