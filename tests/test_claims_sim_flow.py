"""Simulation evidence for the stationary-flow claims (verification/claims/sim_flow.py).

Quick variants of each study (fewer resolutions, deltas and depths than the registered
checks); tolerances as in the module, where each is justified.
"""


import numpy as np
import pytest

from verification.claims import sim_flow as F
from verification.registry import load_all

QUICK_POULIQUEN = {"deltas": (0.8, 1.5), "x": (1.5, 3.0, 5.0),
                   "dzs_central": (0.1, 0.05, 0.025), "dzs_compact": (0.02, 0.014, 0.01)}


def _orders_ok(st, tol=0.2):
    return all(abs(obs - des) <= tol for des, obs in st.orders().values())


# ---------------------------------------------------------------------------- pieces


def test_amplitude_of_the_ansatz_is_A():
    z = np.linspace(-1.0, 0.0, 201)
    rho = 1 - 0.3 * np.cos(0.5 * np.pi * z)
    assert abs(F.profile_amplitude(z, rho) - 0.3) < 1e-12
    # and J of the ansatz is alpha h^3 A (Eq. 10 on Eq. 11, the primary check's identity)
    assert abs(F.profile_flux(z, rho, 3.0) / (F.ALPHA_HAT * 27 * 0.3) - 1) < 1e-10


def test_richardson_flags_a_wrong_limit():
    res, vals = [0.1, 0.05], [1.0 + 1e-4, 1.0 + 2.5e-5]  # error 1e-2 res^2 about 1.0
    assert F.richardson(res, vals, 2, 1.0)["consistent"]
    assert not F.richardson(res, vals, 2, 1.0 + 1e-4)["consistent"]


# ---------------------------------------------------------------------------- flux


def test_flux_converges_at_design_orders_to_the_theory():
    st, det = F.flux_study(ns_central=(25, 50, 100), ns_compact=(50, 100, 200))
    assert _orders_ok(st)
    assert det["central"]["consistent"] and det["compact"]["consistent"]
    assert det["compact"]["finest_error"] / det["exact_J"] < 1e-8


def test_relaxed_run_ends_on_newtons_state():
    rows = F.relaxed_flux(n=32)
    assert all(r["ok"] for r in rows.values())


# ---------------------------------------------------------------------------- mass conservation


@pytest.mark.parametrize("delta, p", [(1.2, 1.0), (2.0, 2.0)])
def test_one_mode_flux_error_vanishes_with_A(delta, p):
    s = F.small_amplitude_defect(delta, a_values=(1e-3, 3e-3, 1e-2, 3e-2), n=100)
    assert abs(s["exponent_extrapolated"] - p) <= 0.02
    assert np.all(np.abs(s["e"]) < 0.01)


def test_defect_study_orders():
    st, det = F.defect_study(ns_central=(20, 40, 80), ns_compact=(57, 80, 113))
    assert _orders_ok(st)
    assert det["central"]["consistent"] and det["compact"]["consistent"]


def test_wrong_alpha_is_refuted(monkeypatch):
    # a 1% error in alpha leaves e -> -0.01 as A -> 0 (exponent 0): the check must fail
    monkeypatch.setattr(F, "ALPHA_HAT", 1.01 * F.ALPHA_HAT)
    out = F.simulate_mass_conservation(
        deltas=(1.2,), sweep_kw={"a_values": (1e-3, 3e-3, 1e-2), "n": 100},
        defect_kw={"ns_central": (20, 40, 80), "ns_compact": (57, 80, 113)})
    assert out.verdict == "refuted"


# ---------------------------------------------------------------------------- mean velocity


def test_onset_increment_has_exponent_one_half():
    c = F.onset_case(1.2, n=100)
    assert abs(c["p_extrapolated"] - 0.5) <= 2e-3
    assert abs(c["C0"] / c["C_theory"] - 1) <= 2e-3
    assert c["vbar_s"] > 0 and abs(c["vbar_s"] / c["vbar_s_theory"] - 1) < 1e-8
    assert abs(c["p_vbar_extrapolated"]) <= 2e-3  # vbar itself jumps to vbar_s: exponent 0


def test_large_h_exponent_tends_to_two_from_above():
    rows = F.local_exponents(hs=(10.0, 20.0), dz=0.05)
    assert all(abs(r["diff"]) <= 1e-4 and r["exponent_sim"] > 2 for r in rows)
    assert rows[0]["exponent_sim"] > rows[1]["exponent_sim"]


def test_large_h_study_orders():
    st, det = F.large_h_study(dzs_central=(0.1, 0.05, 0.025), dzs_compact=(0.05, 0.025, 0.0125))
    assert _orders_ok(st)
    assert det["central"]["consistent"] and det["compact"]["consistent"]


# ---------------------------------------------------------------------------- deep chute


def test_deep_layer_misses_its_mirror_image_by_rho0_half():
    (row,) = F.deep_rows(hs=(14.0,))
    # grid error ~6e-11 (compact dz = 0.0125) against rho_0/2 = 5e-7: the layer alone misses
    # the image to the grid error plus O(rho_0^2) ~ 3e-12, i.e. to ~1e-4 of rho_0/2
    assert row["err_with_image"] < 1e-10
    assert abs(row["err_layer_only_over_rho0_half"] - 1) < 1e-3
    assert row["rho0_simulated"] == pytest.approx(row["rho0_theory"], rel=1e-5)


def test_deep_profile_study_orders():
    st, _ = F.deep_profile_study(dzs_central=(0.1, 0.05, 0.025), dzs_compact=(0.05, 0.025, 0.0125))
    assert _orders_ok(st)


# ---------------------------------------------------------------------------- Pouliquen


def test_pouliquen_spread_matches_exact_layers():
    st, det = F.pouliquen_study(**QUICK_POULIQUEN)
    assert _orders_ok(st)
    assert det["compact"]["consistent"] and det["central"]["consistent"]
    spread = np.array(det["compact"]["spread"][-1])
    assert np.all(spread > 1.2)
    assert np.max(np.abs(spread / np.array(det["spread_exact"]) - 1)) < 1e-8


# ---------------------------------------------------------------------------- registered checks


def test_registered_as_simulation_evidence():
    reg = load_all()
    for cid, fn in (("flux", F.simulate_flux),
                    ("mass-conservation", F.simulate_mass_conservation),
                    ("mean-velocity-scaling", F.simulate_mean_velocity),
                    ("deep-chute", F.simulate_deep_chute),
                    ("pouliquen-collapse", F.simulate_pouliquen)):
        assert ("simulation", fn) in reg[cid].support


@pytest.mark.parametrize("fn, kw, verdict", [
    (F.simulate_flux, {"study_kw": {"ns_central": (25, 50, 100), "ns_compact": (50, 100, 200)},
                       "relax_kw": {"n": 32}, "one_mode": False}, "confirmed"),
    (F.simulate_mass_conservation, {
        "deltas": (1.2, 2.5), "sweep_kw": {"a_values": (1e-3, 3e-3, 1e-2), "n": 100},
        "defect_kw": {"ns_central": (20, 40, 80), "ns_compact": (57, 80, 113)}}, "refined"),
    (F.simulate_mean_velocity, {
        "onset_deltas": (1.2,), "vs_kw": {"delta": 0.8, "ns_central": (20, 40, 80),
                                          "ns_compact": (50, 71, 100)},
        "large_kw": {"dzs_central": (0.1, 0.05, 0.025), "dzs_compact": (0.05, 0.025, 0.0125)},
        "exp_kw": {"hs": (10.0, 20.0, 40.0)}}, "refined"),
    (F.simulate_deep_chute, {"study_kw": {"dzs_central": (0.1, 0.05, 0.025),
                                          "dzs_compact": (0.05, 0.025, 0.0125)},
                             "rows_kw": {"hs": (8.0, 14.0)}}, "confirmed"),
    (F.simulate_pouliquen, {"study_kw": QUICK_POULIQUEN}, "confirmed"),
])
def test_registered_check_verdict_on_a_small_case(fn, kw, verdict):
    out = fn(**kw)
    assert out.verdict == verdict, out.note
    assert out.evidence["work_precision"]
    # a measured error and its criterion: passed exactly when the verdict is confirmed
    assert out.error is not None and out.tolerance is not None
    assert out.within_tolerance == (verdict == "confirmed")
