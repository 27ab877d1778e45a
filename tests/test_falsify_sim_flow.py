"""Falsifiers of the simulation evidence in verification/claims/sim_flow.py: stand-in
measurements (no simulation) drive each judge to the verdicts its logic allows."""

import dataclasses

import pytest

from verification.claims import scalings as S
from verification.claims import sim_flow as F


def _series(err, est, scale=1.0):
    """A Richardson record: finest error err, estimate est (absolute), reference floor."""
    return {"finest_error": err, "richardson_estimate": est, "floor": 1e-12 * scale,
            "scale": scale}


_ORDERS = {"central": (2, 2.00), "compact": (4, 3.98)}

# ---------------------------------------------------------------------------- flux

_RELAX = {"central": {"rel_diff": 9e-16, "bound": 1e-13, "converged": True},
          "compact": {"rel_diff": 9e-15, "bound": 1e-13, "converged": True}}
_FLUX = F.SimFluxMeasurement(
    1.2, 6.0, _ORDERS, {"central": _series(4.8e-4, 4.8e-4, 38.3),
                        "compact": _series(4.5e-9, 4.6e-9, 38.3)}, _RELAX)


def test_sim_flux_today_converges_to_theory_confirmed(falsify):
    assert falsify(F.judge_sim_flux(_FLUX)).within_tolerance


def test_sim_flux_other_limit_refuted(falsify):
    # compact converges at order 4, but to a J 1e-6 away from the theory's (estimate 5e-9)
    series = {**_FLUX.series, "compact": _series(3.8e-5, 4.6e-9, 38.3)}
    out = falsify(F.judge_sim_flux(dataclasses.replace(_FLUX, series=series)))
    assert out.within_tolerance is False


def test_sim_flux_relaxed_run_elsewhere_refuted(falsify):
    relaxed = {**_RELAX, "compact": {"rel_diff": 1e-3, "bound": 1e-13, "converged": True}}
    falsify(F.judge_sim_flux(dataclasses.replace(_FLUX, relaxed=relaxed)))


def test_sim_flux_missed_order_raises():
    with pytest.raises(RuntimeError, match="observed order"):
        F.judge_sim_flux(dataclasses.replace(_FLUX, orders={"central": (2, 1.2)}))


def test_sim_flux_unconverged_relaxation_raises():
    relaxed = {"central": {**_RELAX["central"], "converged": False}}
    with pytest.raises(RuntimeError, match="did not converge"):
        F.judge_sim_flux(dataclasses.replace(_FLUX, relaxed=relaxed))


# ---------------------------------------------------------------------------- mass conservation


def _sweep(delta, p, p_expected, c):
    return {"delta": delta, "c": c, "exponent_extrapolated": p,
            "exponent_expected": p_expected, "A_for_1%": 0.07}


_MASS = F.SimMassMeasurement(
    sweeps=[_sweep(1.2, 0.9992, 1.0, 0.14), _sweep(2.0, 1.9999, 2.0, -0.05)],
    orders=_ORDERS, series={"central": _series(7.6e-6, 7.6e-6, 2.64),
                            "compact": _series(7.7e-10, 7.7e-10, 2.64)},
    paper_points=[{"point": "A", "delta": 1.2, "h": 3.0, "A": 0.79, "e": -0.029},
                  {"point": "B", "delta": 1.07, "h": 5.5, "A": 1.10, "e": -0.167}])


def test_sim_mass_today_paper_points_off_refined(falsify):
    out = falsify(F.judge_sim_mass_conservation(_MASS))
    assert out.within_tolerance is False and out.error == pytest.approx(0.167)


def test_sim_mass_paper_points_within_two_percent_confirmed(falsify):
    pts = [{**r, "e": 0.01} for r in _MASS.paper_points]
    assert falsify(F.judge_sim_mass_conservation(
        dataclasses.replace(_MASS, paper_points=pts))).within_tolerance


def test_sim_mass_error_does_not_vanish_with_A_refuted(falsify):
    # a 1 % error in alpha: e -> -0.01 as A -> 0, exponent ~0 instead of 1
    sweeps = [_sweep(1.2, 0.02, 1.0, -0.01)] + _MASS.sweeps[1:]
    falsify(F.judge_sim_mass_conservation(dataclasses.replace(_MASS, sweeps=sweeps)))


def test_sim_mass_defect_off_the_exact_one_raises():
    series = {**_MASS.series, "compact": _series(1e-6, 7.7e-10, 2.64)}
    with pytest.raises(RuntimeError, match="allowance"):
        F.judge_sim_mass_conservation(dataclasses.replace(_MASS, series=series))


# ---------------------------------------------------------------------------- mean velocity


def _onset(delta, vbar_s, p_vbar, p_inc=0.5):
    return S.OnsetExponents(delta, "subcritical", vbar_s, p_vbar, 2e-6, p_inc, 3e-6, 6e-6,
                            1e-11)


_MV = F.SimMeanVelocityMeasurement(
    onset=(_onset(0.8, 1.337, 0.0), _onset(1.2, 0.378, 0.0)),
    large=(S.LargeExponent(1.2, 1.9988, 9e-4, {10.0: 2.374, 80.0: 2.051}),),
    exponent_diffs={10.0: 4e-7, 80.0: 4e-8},
    orders={"vbar_s central": (2, 2.0), "large h compact": (4, 4.01)},
    series={"vbar_s central": _series(1.6e-5, 1.6e-5, 1.34),
            "large h compact": _series(1.8e-9, 1.75e-9, 109.0)},
    vbar_s_delta=0.8, vbar_s_theory=1.3373)


def test_sim_mean_velocity_today_increment_only_refined(falsify):
    falsify(F.judge_sim_mean_velocity(_MV))


def test_sim_mean_velocity_vbar_itself_half_confirmed(falsify):
    onset = tuple(dataclasses.replace(o, p_vbar=0.5, vbar_s=0.0) for o in _MV.onset)
    out = falsify(F.judge_sim_mean_velocity(dataclasses.replace(_MV, onset=onset)))
    assert out.within_tolerance


def test_sim_mean_velocity_large_h_not_two_refuted(falsify):
    large = (dataclasses.replace(_MV.large[0], n_inf=2.5),)
    falsify(F.judge_sim_mean_velocity(dataclasses.replace(_MV, large=large)))


def test_sim_mean_velocity_local_exponent_off_theory_raises():
    with pytest.raises(RuntimeError, match="local exponent"):
        F.judge_sim_mean_velocity(dataclasses.replace(_MV, exponent_diffs={10.0: 1e-2}))


# ---------------------------------------------------------------------------- deep chute


def _row(h, rho0, err_layer, err_image):
    return {"h": h, "dz": 0.0125, "rho0_simulated": rho0, "err_layer_only": err_layer,
            "err_with_image": err_image}


_DEEP = F.SimDeepMeasurement(
    1.2, 20.0, _ORDERS, grid_error=5.9e-11,
    rows=[_row(8.0, 7.54e-4, 3.772e-4 - 3e-8, 6.8e-7), _row(14.0, 1.05347e-6, 5.26735e-7, 5.8e-11)])


def test_sim_deep_today_layer_plus_image_confirmed(falsify):
    assert falsify(F.judge_sim_deep_chute(_DEEP)).within_tolerance


def test_sim_deep_layer_off_refuted(falsify):
    # the simulated layer at h = 14 sits 1e-8 off the closed form with image (allowance 1.2e-10)
    rows = [_DEEP.rows[0], _row(14.0, 1.05347e-6, 5.16735e-7, 1e-8)]
    falsify(F.judge_sim_deep_chute(dataclasses.replace(_DEEP, rows=rows)))


def test_sim_deep_uninformative_depth_raises():
    # h = 40: rho_0/2 ~ 1e-19, far below the grid error (the pre-issue-9 row)
    rows = _DEEP.rows + [_row(40.0, 2e-19, 1e-10, 1e-10)]
    with pytest.raises(RuntimeError, match="allowance"):
        F.judge_sim_deep_chute(dataclasses.replace(_DEEP, rows=rows))


# ---------------------------------------------------------------------------- Pouliquen

_PQ = F.SimCollapseMeasurement(
    x=(1.5, 3.0, 5.0), deltas=(0.8, 1.5), spread_constant=(7.99, 7.46, 7.18),
    spread_varying=(5.84, 5.46, 5.25), loglog_slope={0.8: 1.97, 1.5: 2.03},
    spread_exact=(7.99, 7.46, 7.18), orders=_ORDERS,
    consistent={"central": True, "compact": True})


def test_sim_pouliquen_today_far_apart_confirmed(falsify):
    assert falsify(F.judge_sim_pouliquen(_PQ)).within_tolerance


def test_sim_pouliquen_collapse_refuted(falsify):
    falsify(F.judge_sim_pouliquen(dataclasses.replace(
        _PQ, spread_constant=(1.1, 1.05, 1.02))))


def test_sim_pouliquen_not_converged_raises():
    with pytest.raises(RuntimeError, match="converge"):
        F.judge_sim_pouliquen(dataclasses.replace(
            _PQ, consistent={"central": True, "compact": False}))
