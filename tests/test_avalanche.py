"""Tests of the A-h avalanche simulator (numerics.avalanche, Eqs. 12-13) on small grids."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings

import numpy as np
import pytest

from numerics.avalanche.params import (
    AvalancheParams,
    BistabilityWarning,
    State,
    TriggerSpec,
    b_of,
    lambda_of,
)
from numerics.avalanche.schemes import SCHEMES, STAGES
from numerics.avalanche.simulator import Simulator, initial_state, next_dt
from numerics.avalanche.trackers import CallbackTracker, MassTracker, SnapshotTracker
from numerics.support import block_mean


def _small(**kw) -> AvalancheParams:
    base = dict(Lx=24.0, Ly=12.0, nx=48, ny=24, trigger=TriggerSpec(a0=1.0, width=3.0),
                check_band=False)
    base.update(kw)
    return AvalancheParams.point_A(**base)


# ------------------------------------------------------------------ parameters


def test_params_validation():
    """The model's range, each rule with a message naming the value and what is valid."""
    base = dict(alpha=0.15, beta=0.25, delta0=1.2, h0=3.0, check_band=False)
    for bad, match in ((dict(h0=0.0), r"h0 = 0.0: the layer depth must be positive; valid: h0 > 0"),
                       (dict(alpha=math.nan), r"alpha = nan is not a finite number"),
                       (dict(nx=math.inf), r"nx = inf is not a finite number"),
                       (dict(alpha=-0.1), r"runs? uphill; valid: alpha >= 0"),
                       (dict(beta=-0.1), r"valid: beta >= 0"),
                       (dict(delta0=2.0), r"b\(delta\) = .* <= 0.*valid: delta0 < 2"),
                       (dict(Ly=0.0), r"valid: Lx > 0 and Ly > 0"),
                       (dict(nx=3), r"nx = 3, ny = 600 is too small.*valid: nx >= 4 and ny >= 4"),
                       (dict(ny=8.5), r"must be integers"),
                       (dict(a_cap=0.0), r"valid: a_cap > 0"),
                       (dict(bc="reflecting"), r"bc = 'reflecting' is not a boundary")):
        with pytest.raises(ValueError, match=match):
            AvalancheParams(**{**base, **bad})
    AvalancheParams(**{**base, "nx": 4, "ny": 4, "beta": 0.0, "alpha": 0.0, "delta0": 1.99})


@pytest.mark.parametrize("bc", ["periodic", "inflow-outflow"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_smallest_grid_runs(scheme, bc):
    """GRID_MIN x GRID_MIN cells: every scheme steps (the stencils fit), h stays positive."""
    from numerics.avalanche.params import GRID_MIN

    p = AvalancheParams.point_A(Lx=8.0, Ly=8.0, nx=GRID_MIN, ny=GRID_MIN, bc=bc,
                                check_band=False)
    r = Simulator(p, scheme).run(initial_state(p), 0.5)
    assert np.all(np.isfinite(r.final.A)) and np.all(r.final.h > 0) and r.n_steps > 0


def test_points_A_and_B_have_one_home():
    """params.POINTS holds the paper's points; the classmethods and the command's presets
    take them from there."""
    from avalanches.simulate import PRESETS
    from numerics.avalanche.params import POINTS

    assert sorted(POINTS) == ["A", "B"]
    for name, make in (("A", AvalancheParams.point_A), ("B", AvalancheParams.point_B)):
        p = make(nx=48, ny=24)
        assert {k: getattr(p, k) for k in POINTS[name]} == dict(POINTS[name])
        assert {k: PRESETS[name][k] for k in POINTS[name]} == dict(POINTS[name])
        assert AvalancheParams.at_point(name, nx=48, ny=24, h0=3.5).h0 == 3.5
    with pytest.raises(ValueError, match="unknown point 'C'"):
        AvalancheParams.at_point("C")


def test_band_warning_uses_theory():
    import theory

    ex = theory.existence_limit(1.2)
    assert ex.h_s < 3.0 < ex.h_c  # point A is bistable
    with warnings.catch_warnings():
        warnings.simplefilter("error", BistabilityWarning)
        AvalancheParams.point_A(nx=48, ny=24)
        AvalancheParams.point_B(nx=48, ny=24)
    with pytest.warns(BistabilityWarning, match="outside the bistable band"):
        AvalancheParams(alpha=0.15, beta=0.25, delta0=1.2, h0=1.0, nx=48, ny=24)


def test_kernel_coefficients_match_theory():
    """The floats the kernels read are theory.amplitude_coefficients(), derived once
    (params.eq12_coefficients), and bitwise the constants the kernels had typed before."""
    import sympy as sp

    import theory
    from numerics.avalanche.params import eq12_coefficients
    from theory.symbols import delta, h

    co = theory.amplitude_coefficients()
    lam = sp.lambdify((h, delta), co.lambda_, "numpy")
    b = sp.lambdify(delta, co.quadratic, "numpy")
    hh, dd = np.linspace(0.5, 8, 7), np.linspace(0.6, 2.5, 7)
    np.testing.assert_allclose(lambda_of(hh, dd), lam(hh, dd), rtol=1e-14)
    np.testing.assert_allclose(b_of(dd), b(dd), rtol=1e-14, atol=1e-15)
    e = eq12_coefficients()
    assert e.kappa == 0.25 * math.pi * math.pi and e.b_slope == 8.0 / (3.0 * math.pi)
    assert (e.b_root, e.cubic, e.diffusion) == (2.0, 0.75, 1.0) == (2.0, float(co.cubic), 1.0)


def test_eq12_coefficients_refuse_another_form(monkeypatch):
    """A lambda(h) or b(delta) of another form than the kernels evaluate raises."""
    import dataclasses

    import sympy as sp

    import theory
    from numerics.avalanche import params
    from theory.symbols import delta, h

    co = theory.amplitude_coefficients()
    for bad in (dict(lambda_=delta - 1 - sp.pi**2 / (4 * h)),
                dict(lambda_=2 * delta - 1 - sp.pi**2 / (4 * h**2)),
                dict(quadratic=(2 - delta) ** 2), dict(diffusion=sp.Integer(2))):
        monkeypatch.setattr(theory, "amplitude_coefficients",
                            lambda bad=bad: dataclasses.replace(co, **bad))
        with pytest.raises(RuntimeError, match="theory's"):
            params.derive_eq12_coefficients()
    monkeypatch.undo()
    assert params.derive_eq12_coefficients().kappa == 0.25 * math.pi * math.pi


def test_bistable_band_kept_on_disk(tmp_path, monkeypatch):
    """bistable_band derives (theory) once per delta0 and version of theory, then reads the
    file: with theory made to fail, the stored value still comes back, a new delta0 does not."""
    import theory
    from numerics.avalanche import params

    path = tmp_path / "band-x.json"
    monkeypatch.setattr(params, "theory_cache_path", lambda kind: path)
    params.bistable_band.cache_clear()
    band = params.bistable_band(1.2)
    assert json.loads(path.read_text())[(1.2).hex()] == list(band)

    def broken(delta):
        raise AssertionError("theory was called")

    monkeypatch.setattr(theory, "existence_limit", broken)
    params.bistable_band.cache_clear()
    assert params.bistable_band(1.2) == band
    with pytest.raises(AssertionError, match="theory was called"):
        params.bistable_band(1.21)
    monkeypatch.undo()
    params.bistable_band.cache_clear()
    assert params.bistable_band(1.2) == band


def test_eq12_coefficients_cached_on_disk_by_the_derivation_s_source(tmp_path, monkeypatch):
    """eq12_coefficients reads the file of its digest if valid, else derives and writes it;
    the digest changes with theory's source; what is read equals the derivation."""
    from numerics.avalanche import params

    path = tmp_path / "eq12-x.json"
    monkeypatch.setattr(params, "eq12_cache_path", lambda: path)
    derived = params.derive_eq12_coefficients()
    for content in (None, "not json", '{"kappa": 1.0}'):  # missing, corrupt, incomplete
        if content is not None:
            path.write_text(content)
        params.eq12_coefficients.cache_clear()
        assert params.eq12_coefficients() == derived
        assert json.loads(path.read_text())["kappa"] == derived.kappa
    path.write_text(json.dumps({**dataclasses.asdict(derived), "kappa": 9.0}))
    params.eq12_coefficients.cache_clear()
    assert params.eq12_coefficients().kappa == 9.0  # the file is what a process reads
    params.eq12_coefficients.cache_clear()
    monkeypatch.undo()
    real = params.eq12_cache_path()
    assert real.name.startswith("eq12-") and real.parent.name == ".cache"
    params.eq12_coefficients.cache_clear()
    assert params.eq12_coefficients() == derived


def test_kernel_constants_one_named_record():
    """The kernels read one named record built from the parameters (no positional mix-up);
    the SSP-RK2 kernel refuses a record of the explicit scheme."""
    from numerics.avalanche import kernels as K
    from numerics.avalanche.params import eq12_coefficients, kernel_constants

    p = _small(bc="periodic")
    kc = kernel_constants(p, muscl=True, explicit=False)
    assert (kc.dx, kc.alpha, kc.beta, kc.delta0, kc.h_layer) == (p.dx, 0.15, 0.25, 1.2, 3.0)
    assert kc.idx2 == 1.0 / (p.dx * p.dx) and kc.inv2dx == 0.5 / p.dx and kc.periodic
    assert kc.diffusion_rate == 2.0 / (p.dx * p.dx) + 2.0 / (p.dy * p.dy)
    e = eq12_coefficients()
    assert (kc.kappa, kc.b_slope, kc.b_root, kc.cubic) == (e.kappa, e.b_slope, e.b_root, e.cubic)
    s = initial_state(p)
    a, h = np.empty_like(s.A), np.empty_like(s.h)
    bad, flux, rates = K.empty_row_buffers(p.ny, 2)
    with pytest.raises(ValueError, match="Lawson stages only"):
        K.step_ssprk(s.A, s.h, a, h, 0.01, 2, kc._replace(explicit=True), bad, flux, rates, 1)
    with pytest.raises(ValueError, match="stages >= 2"):
        K.step_ssprk(s.A, s.h, a, h, 0.01, 1, kc, bad, flux, rates, 1)


def test_initial_state_trigger():
    p = _small()
    s = initial_state(p)
    assert s.A.shape == s.h.shape == (p.ny, p.nx)
    assert np.all(s.h == p.h0) and s.A.min() >= 0
    j, i = np.unravel_index(np.argmax(s.A), s.A.shape)
    assert abs(p.x()[i] - p.Lx / 4) <= p.dx and abs(p.y()[j] - p.Ly / 2) <= p.dy


# ------------------------------------------------------------------ conservation, positivity


@pytest.mark.parametrize("scheme", SCHEMES)
def test_mass_conserved_to_roundoff_periodic(scheme):
    """Periodic x: the sum of h is conserved to round-off over 750-3000 steps. Cell roundings
    random-walk the total by ~eps sqrt(steps / cells) (measured: 3e-16 at most); the
    tolerance 1e-14 = 45 eps fails a systematic O(eps) per step, e.g. the final average of
    SSPRK(3,2) written w0 h0 + w1 h' with inexact 1/3, 2/3 (6e-14 in 1500 steps, measured)."""
    p = AvalancheParams.point_A(nx=64, ny=32, Lx=32.0, Ly=16.0, bc="periodic", check_band=False,
                                trigger=TriggerSpec(a0=1.0, width=3.0, x0_frac=0.5))
    sim = Simulator(p, scheme=scheme)
    r = sim.run(initial_state(p), 150.0, trackers=[MassTracker()])
    assert r.n_steps > 700 and r.mass.t.size == r.n_steps + 1
    drift = np.max(np.abs(r.mass.total - r.mass.total[0])) / r.mass.total[0]
    assert drift < 1e-14, drift
    assert np.all(r.mass.outflow == 0.0) and r.outflow == 0.0
    assert r.final.h.max() > p.h0 * 1.05  # the layer did move (the test is not vacuous)


def test_mass_budget_inflow_outflow():
    """With open x boundaries mass changes only by the boundary fluxes (to round-off)."""
    p = _small(trigger=TriggerSpec(a0=1.0, width=3.0, x0_frac=0.8))
    r = Simulator(p).run(initial_state(p), 6.0, trackers=[MassTracker()])
    assert r.outflow > 1e-3 and r.outflow == r.mass.outflow[-1]  # mass did leave downstream
    budget = np.abs(r.mass.budget - r.mass.total[0]) / r.mass.total[0]
    assert budget.max() < 1e-13, budget.max()


def test_positivity_during_run():
    p = _small()
    sim = Simulator(p)
    mins = []
    track = CallbackTracker(lambda s, info: mins.append((s.A.min(), s.h.min())),
                            keeps_state=False)  # the alternating pairs' states
    sim.run(initial_state(p), 8.0, trackers=[track])
    a_min, h_min = np.min(mins, axis=0)
    assert a_min >= 0.0 and h_min > 0.0


# ------------------------------------------------------------------ ODE check


@pytest.mark.parametrize("scheme,order", [(s, 2 if STAGES[s] > 1 else 1) for s in SCHEMES])
def test_uniform_growth_rate(scheme, order):
    """Uniform A: dA/dt = lambda A + b A^2 - c A^3 (h stays h0). Small A: rate lambda(h0)."""
    from scipy.integrate import solve_ivp

    h0, delta0 = 5.0, 1.2  # lambda(5) = 0.101 > 0: growing
    p = AvalancheParams(alpha=0.1, beta=0.25, delta0=delta0, h0=h0, Lx=80, Ly=80, nx=8, ny=8,
                        bc="periodic", check_band=False)
    lam, b = float(lambda_of(h0, delta0)), float(b_of(delta0))
    a_init, t_end = 1e-3, 10.0
    exact = solve_ivp(lambda t, a: lam * a + b * a**2 - 0.75 * a**3, (0, t_end), [a_init],
                      rtol=1e-12, atol=1e-16).y[0, -1]
    assert exact / a_init > 2.5
    errs = []
    for dt in (0.5, 0.25):
        s = State(0.0, np.full((8, 8), a_init), np.full((8, 8), h0))
        r = Simulator(p, scheme=scheme).run(s, t_end, dt_max=dt)
        assert np.ptp(r.final.A) == 0 and np.all(r.final.h == h0)
        errs.append(abs(r.final.A[0, 0] - exact) / exact)
    observed = math.log2(errs[0] / errs[1])
    print(f"{scheme}: ODE errors {errs}, observed order {observed:.3f} (design {order})")
    assert abs(observed - order) < 0.25
    if scheme == "euler":
        return  # the linear term is explicit there: growth (1 + dt lam)^n, not e^{lam t}
    # exponential growth of a tiny amplitude at exactly lambda(h0) (linear term exact)
    s = State(0.0, np.full((8, 8), 1e-12), np.full((8, 8), h0))
    r = Simulator(p, scheme=scheme).run(s, 5.0, dt_max=0.5)
    np.testing.assert_allclose(r.final.A[0, 0], 1e-12 * math.exp(5.0 * lam), rtol=1e-9)


# ------------------------------------------------------------------ convergence


def _convergence_errors(scheme: str):
    """Periodic 12 x 6 box, smooth A bump, spacings 1, 2/3, 1/3 vs 1/6 (reference).

    t_end = 0.5 is before h steepens into a shock (h_t + d_x(alpha h^3 A) = 0 is a nonlinear
    conservation law: with A = 0.3 the characteristic speed 3 alpha h^2 A ~ 1.2 varies on the
    bump's scale 2, so a shock forms near t ~ 2; after it every scheme is first order).
    Errors: RMS of A and of h (columns) against the reference averaged onto each coarse cell.
    """
    Lx, Ly, t_end = 12.0, 6.0, 0.5
    res = {}
    for nx in (12, 18, 36, 72):
        p = AvalancheParams(alpha=0.15, beta=0.25, delta0=1.2, h0=3.0, Lx=Lx, Ly=Ly, nx=nx,
                            ny=nx // 2, bc="periodic", check_band=False)
        x, y = p.x(), p.y()
        A = 0.3 * np.exp(-((x[None, :] - 4.0) ** 2 + (y[:, None] - 3.0) ** 2) / 4.0)
        h = np.full(A.shape, 3.0)
        dt_max = 0.05 * p.dx**2 if scheme == "if-ssprk2" else 0.5 * p.dx**2
        r = Simulator(p, scheme=scheme).run(State(0.0, A, h), t_end, dt_max=dt_max)
        res[nx] = r.final
    ref = res[72]
    errs = []
    for nx in (12, 18, 36):
        f = 72 // nx
        ea = block_mean(ref.A, f) - res[nx].A
        eh = block_mean(ref.h, f) - res[nx].h
        errs.append((math.sqrt(np.mean(ea**2)), math.sqrt(np.mean(eh**2))))
    return np.array([Lx / 12, Lx / 18, Lx / 36]), np.array(errs)


def fitted_order(dxs: np.ndarray, errs: np.ndarray, dx_ref: float) -> float:
    """p of errs ~ C (dx^p - dx_ref^p), least squares in log (the reference's own error
    ~ dx_ref^p is in every measured error; a plain log-ratio would inflate p, badly for p=1)."""
    best_r, best_p = math.inf, math.nan
    for p in np.linspace(0.3, 4.0, 3701):
        m = np.log(dxs**p - dx_ref**p)
        c = np.mean(np.log(errs) - m)
        r = float(np.sum((np.log(errs) - c - m) ** 2))
        if r < best_r:
            best_r, best_p = r, float(p)
    return best_p


@pytest.mark.parametrize("scheme", SCHEMES)
def test_convergence_order(scheme):
    """Observed order of each field (fit over dx = 1, 2/3, 1/3 against dx = 1/6); the
    scheme's order is that of its lowest-order field, asserted within 0.4 of the design.
    (Minmod clips the h slope at extrema, so h of if-ssprk2 comes out ~1.8, not 2.)"""
    dxs, errs = _convergence_errors(scheme)
    orders = [fitted_order(dxs, errs[:, k], 1.0 / 6.0) for k in (0, 1)]
    ratios = np.log(errs[:-1] / errs[1:]) / np.log(dxs[:-1] / dxs[1:])[:, None]
    design = Simulator(_small(), scheme=scheme).design_order
    print(f"{scheme}: dx {dxs.tolist()}\n errors (A, h) {errs.tolist()}\n successive "
          f"log-ratios (A, h) {ratios.tolist()}\n fitted orders A {orders[0]:.3f}, "
          f"h {orders[1]:.3f} (design {design})")
    assert abs(min(orders) - design) < 0.4, orders


# ------------------------------------------------------------------ divergence


def test_too_large_step_raises_clear_error():
    p = _small()
    sim = Simulator(p)
    s = initial_state(p)
    dt = 50 * sim.stable_dt(s)
    with pytest.raises(RuntimeError, match=r"t = 0 .* at x = .*y = .*limit"):
        sim.step(s, dt)


def test_nonfinite_state_raises():
    p = _small()
    s = initial_state(p)
    A = s.A.copy()
    A[5, 7] = np.nan
    with pytest.raises(RuntimeError, match="non-finite|not finite"):
        Simulator(p).run(State(0.0, A, s.h), 1.0)


def test_blow_up_caught_by_cap():
    p = _small(a_cap=2.0)
    s = initial_state(p)
    with pytest.raises(RuntimeError, match="a_cap"):
        Simulator(p).step(State(0.0, 3.0 * s.A + 2.5 * (s.A > 0.5), s.h), 1e-3)


def test_run_lands_on_save_times():
    p = _small()
    r = Simulator(p).run(initial_state(p), 1.0, save_at=(0.25, 0.5, 1.0))
    assert list(r.t) == [0.25, 0.5, 1.0] and [s.t for s in r.states()] == [0.25, 0.5, 1.0]
    assert r.final.t == 1.0 and r.A.shape == r.h.shape == (3, p.ny, p.nx)
    assert np.array_equal(r.A[-1], r.final.A) and r.A[-1] is not r.final.A


def test_next_dt_lands_on_targets_and_never_exceeds_the_allowed_step():
    assert next_dt(0.1, 1.0) == 0.1
    assert next_dt(0.1, 0.05) == 0.05
    assert next_dt(0.1, 0.15) == 0.1
    r = 1.0 - (0.9 + 1e-14)
    assert next_dt(r * (1 - 1e-13), r) == r  # within a relative 1e-12: land
    assert next_dt(r * (1 - 1e-11), r) == r * (1 - 1e-11)


def test_tracker_times_shape_the_steps_and_land_exactly():
    """Targets are the union of every tracker's times and t_end; a time equal to the start
    is handled at the start; bad times are refused."""
    p = _small()
    seen = []
    track = CallbackTracker(lambda s, info: seen.append((s.t, info.n_steps)),
                            times=(0.0, 0.31, 0.73), keeps_state=False)
    steps, plain_steps = [], []
    every = CallbackTracker(lambda s, info: steps.append(s.t), keeps_state=False, name="every")
    r = Simulator(p).run(initial_state(p), 1.0, save_at=(0.5, 1.0), trackers=[track, every])
    assert [t for t, _ in seen] == [0.0, 0.31, 0.73] and seen[0][1] == 0
    assert list(r.t) == [0.5, 1.0] and {0.31, 0.5, 0.73, 1.0} <= set(steps)
    Simulator(p).run(initial_state(p), 1.0, save_at=(0.5, 1.0), trackers=[
        CallbackTracker(lambda s, info: plain_steps.append(s.t), keeps_state=False)])
    assert {0.5, 1.0} <= set(plain_steps) and not {0.31, 0.73} & set(plain_steps)
    with pytest.raises(ValueError, match="strictly increasing"):
        Simulator(p).run(initial_state(p), 1.0, save_at=(0.5, 0.25))
    with pytest.raises(ValueError, match="must lie in"):
        Simulator(p).run(initial_state(p), 1.0, save_at=(0.5, 2.0))
    with pytest.raises(ValueError, match="must exceed"):
        Simulator(p).run(initial_state(p), 0.0)
    with pytest.raises(ValueError, match="distinct"):
        Simulator(p).run(initial_state(p), 1.0, save_at=(0.5,),
                         trackers=[SnapshotTracker((0.2,))])


def test_stalled_run_names_the_binding_limit_and_place():
    """A step limit below dt_min stops the run with the time, the limit and where it binds:
    here the advection CFL at the cell of the largest 3 alpha h^2 A."""
    p = _small(bc="periodic")
    s = initial_state(p)
    h = s.h.copy()
    h[12, 13] = 40.0  # in the trigger (A ~ 1): speed 3 alpha h^2 A ~ 700, dt_adv ~ 3.5e-4
    lim = Simulator(p).dt_limits(State(0.0, s.A, h))
    assert lim.binding == "advection" and lim.where_adv == (p.x()[13], p.y()[12])
    with pytest.raises(RuntimeError, match=rf"stalled at t = 0: advection step limit .* < "
                                           rf"dt_min = .* at x = {p.x()[13]:.4g}, "
                                           rf"y = {p.y()[12]:.4g}"):
        Simulator(p).run(State(0.0, s.A, h), 1.0, dt_min=2 * lim.dt)
    r = Simulator(p).run(State(0.0, s.A, h), 0.01, dt_min=0.5 * lim.dt)  # above: it runs
    assert r.final.t == 0.01 and r.dt_limit_min >= 0.5 * lim.dt


# ------------------------------------------------------------------ subnormals, errors


def test_decaying_A_has_no_subnormals():
    """h0 = 1: lambda = -2.27, A = 1e-250 decays by e^-136 (1e-59) in 60 time units, through
    the subnormal range (< 2.2e-308); the kernels must flush it to exact 0."""
    p = AvalancheParams(alpha=0.15, beta=0.25, delta0=1.2, h0=1.0, Lx=80, Ly=80, nx=8, ny=8,
                        bc="periodic", check_band=False)
    s = State(0.0, np.full((8, 8), 1e-250), np.full((8, 8), 1.0))
    r = Simulator(p).run(s, 60.0, dt_max=0.5)
    A = r.final.A
    assert np.all(A == 0.0)
    assert not np.any((A != 0) & (np.abs(A) < np.finfo(float).tiny))


def test_euler_step_limit_includes_linear_term():
    """Forward Euler ("euler"): the rate adds -lambda (explicit linear term), so where h is
    small (lambda(0.5) = -10.7) its limit is far below the IF schemes' diffusive one, and a
    step 1.2 x 2/|lambda| (A -> (1 + dt lambda) A < 0) is rejected with the limit named."""
    h0, delta0 = 0.5, 1.2
    p = AvalancheParams(alpha=0.1, beta=0.25, delta0=delta0, h0=h0, Lx=80, Ly=80, nx=8, ny=8,
                        bc="periodic", check_band=False)
    lam, b = float(lambda_of(h0, delta0)), float(b_of(delta0))
    a = 1e-3
    s = State(0.0, np.full((8, 8), a), np.full((8, 8), h0))
    diff = 2 / p.dx**2 + 2 / p.dy**2
    lim = Simulator(p, "euler").dt_limits(s)
    assert lim.reaction_diffusion == pytest.approx(
        0.8 / (diff + 0.75 * a * a - b * a - lam), rel=1e-12)
    assert lim.reaction_diffusion * abs(lam) < 1.0
    assert Simulator(p, "if-euler").dt_limits(s).reaction_diffusion == pytest.approx(
        0.8 / diff, rel=1e-12)
    with pytest.raises(RuntimeError, match="A < 0"):
        Simulator(p, "euler").step(s, 1.2 * 2.0 / abs(lam))
    r = Simulator(p, "euler").run(s, 2.0)
    assert r.final.A.min() >= 0 and r.final.A.max() < a


def test_unknown_scheme_rejected():
    with pytest.raises(ValueError, match="scheme must be one of"):
        Simulator(_small(), scheme="rk4")


def test_run_retries_rejected_steps(monkeypatch):
    """With both step limits broken on purpose (C_rd = 8 > 1, C_adv = 50), steps are rejected
    (A < 0 or h <= 0) and retried with dt / 2; the run still ends with A >= 0, h > 0."""
    import numerics.avalanche.simulator as av

    monkeypatch.setattr(av, "C_RD", 8.0)
    monkeypatch.setattr(av, "C_ADV", 50.0)
    p = _small()
    rough = np.random.default_rng(1).uniform(0.0, 1.0, (p.ny, p.nx))  # grid-scale noise
    r = Simulator(p).run(State(0.0, rough, np.full_like(rough, p.h0)), 1.0)
    assert r.n_rejected > 0
    assert r.final.A.min() >= 0 and r.final.h.min() > 0


def test_retries_exhausted_raise_runtime_error():
    p = _small()
    s = initial_state(p)
    A = s.A.copy()
    A[3, 3] = np.inf  # not curable by a smaller step
    with pytest.raises(RuntimeError, match="non-finite|not finite"):
        Simulator(p)._step_with_retries(State(0.0, A, s.h), 1e-3)


# ------------------------------------------------------------------ kernels vs NumPy reference


def _minmod(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.where(p * q <= 0.0, 0.0, np.where(np.abs(p) < np.abs(q), p, q))


def _reference_rhs(A: np.ndarray, h: np.ndarray, p: AvalancheParams, muscl: bool):
    """lambda, N(A) and the face fluxes J_{i-1/2}, i = 0..nx, of Eqs. (12)-(13) in plain
    NumPy on x-padded arrays (ghost cells as documented in numerics.avalanche)."""
    if p.bc == "periodic":
        hp = np.concatenate([h[:, -2:], h, h[:, :2]], axis=1)
        ap = np.concatenate([A[:, -2:], A, A[:, :2]], axis=1)
    else:
        hp = np.concatenate([np.full((p.ny, 2), p.h0), h, h[:, -1:], h[:, -1:]], axis=1)
        ap = np.concatenate([np.zeros((p.ny, 2)), A, A[:, -1:], A[:, -1:]], axis=1)
    delta = p.delta0 - p.beta * (hp[:, 3:-1] - hp[:, 1:-3]) / (2 * p.dx)
    lam = lambda_of(h, delta)
    lap = ((ap[:, 1:-3] - 2 * A + ap[:, 3:-1]) / p.dx**2
           + (np.roll(A, 1, 0) - 2 * A + np.roll(A, -1, 0)) / p.dy**2)
    N = lap + b_of(delta) * A**2 - 0.75 * A**3
    hk, hl_, hr = hp[:, 1:-2], hp[:, :-3], hp[:, 2:-1]  # cell k = left of face k - 1/2 + 1
    hface = hk + 0.5 * _minmod(hk - hl_, hr - hk) if muscl else hk
    J = p.alpha * hface**3 * 0.5 * (ap[:, 1:-2] + ap[:, 2:-1])
    return lam, N, J


@pytest.mark.parametrize("bc", ["periodic", "inflow-outflow"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_step_matches_numpy_reference(bc, scheme):
    """One step of the fused kernels equals the formulas of numerics.avalanche evaluated in
    NumPy (same operations, other order: agreement to a few ulps, tolerance 1e-12), and the
    boundary fluxes give the outflow; a smooth field with A > 0 everywhere, h varying."""
    p = _small(bc=bc, nx=32, ny=16)
    x, y = p.x(), p.y()
    A = 0.5 + 0.3 * np.sin(2 * np.pi * x[None, :] / p.Lx) * np.cos(2 * np.pi * y[:, None] / p.Ly)
    h = 3.0 + 0.2 * np.cos(2 * np.pi * x[None, :] / p.Lx + 0.3) + 0.1 * np.sin(
        2 * np.pi * y[:, None] / p.Ly)
    sim = Simulator(p, scheme)
    s = State(0.0, A, h)
    dt = 0.5 * sim.stable_dt(s)
    out = sim.step(s, dt)
    stages = STAGES[scheme]
    muscl = stages > 1
    lam0, N0, J0 = _reference_rhs(A, h, p, muscl)
    if stages == 1:
        A1 = A + dt * (lam0 * A + N0) if scheme == "euler" else np.exp(dt * lam0) * (A + dt * N0)
        h1 = h - dt / p.dx * (J0[:, 1:] - J0[:, :-1])
        net = J0[:, -1] - J0[:, 0]
    else:  # IF-SSPRK(s,2): s - 1 Lawson-Euler stages of tau = dt / (s - 1), then the average
        tau = dt / (stages - 1)
        a_m, h_m, lam, N, J, P, net = A, h, lam0, N0, J0, 1.0, 0.0
        for _ in range(stages - 1):
            P = P * np.exp(tau * lam)
            a_m = np.exp(tau * lam) * (a_m + tau * N)
            h_m = h_m - tau / p.dx * (J[:, 1:] - J[:, :-1])
            net = net + J[:, -1] - J[:, 0]
            lam, N, J = _reference_rhs(a_m, h_m, p, muscl)
        w0, w1 = 1 / stages, (stages - 1) / stages
        A1 = np.exp(0.5 * tau * (lam - lam0)) * (w0 * P * A + w1 * (a_m + tau * N))
        h1 = w0 * h + w1 * (h_m - tau / p.dx * (J[:, 1:] - J[:, :-1]))
        net = (net + J[:, -1] - J[:, 0]) / stages
    np.testing.assert_allclose(out.A, A1, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out.h, h1, rtol=1e-12, atol=0)
    assert sim.last_outflow == pytest.approx(dt * p.dy * np.sum(net), rel=1e-11, abs=1e-15)
    assert np.max(np.abs(out.A - A)) > 1e3 * 1e-12 * np.max(A)  # the step did change A



# ------------------------------------------------------------------ fused kernels: limits, buffers


def _rough_state(p: AvalancheParams, seed: int = 2) -> State:
    """A >= 0 with exact zeros (so the 'no contribution' cells occur), h varying."""
    rng = np.random.default_rng(seed)
    A = rng.uniform(0.0, 1.5, (p.ny, p.nx))
    A[rng.random(A.shape) < 0.4] = 0.0
    h = 3.0 + 0.5 * rng.standard_normal(A.shape)
    return State(0.0, A, np.abs(h) + 0.5)


@pytest.mark.parametrize("bc", ["periodic", "inflow-outflow"])
@pytest.mark.parametrize("scheme", ["if-ssprk2", "if-ssprk2-s4", "euler"])
def test_dt_limits_match_numpy_reference(bc, scheme):
    """Step limits and where they bind equal a NumPy evaluation of the documented rates (max
    over cells, first cell of the first row winning ties; cells where A and both x
    neighbours are 0 give the diffusive floor); the fused limits of a step equal dt_limits
    of the new state."""
    p = _small(bc=bc, nx=32, ny=16)
    s = _rough_state(p)
    sim = Simulator(p, scheme)
    lim = sim.dt_limits(s)
    A, h = s.A, s.h
    if bc == "periodic":
        ap, hp = np.pad(A, ((0, 0), (1, 1)), mode="wrap"), np.pad(h, ((0, 0), (1, 1)), "wrap")
    else:
        ap = np.concatenate([np.zeros((p.ny, 1)), A, A[:, -1:]], axis=1)
        hp = np.concatenate([np.full((p.ny, 1), p.h0), h, h[:, -1:]], axis=1)
    delta = p.delta0 - p.beta * (hp[:, 2:] - hp[:, :-2]) / (2 * p.dx)
    diff = 2 / p.dx**2 + 2 / p.dy**2
    extra = 0.75 * A**2 - b_of(delta) * A
    if scheme == "euler":
        extra = extra - lambda_of(h, delta)
    amax = np.maximum(A, np.maximum(ap[:, :-2], ap[:, 2:]))
    zero = amax == 0.0
    rate = np.where(zero, diff, diff + np.maximum(0.0, extra))
    speed = np.where(zero, 0.0, 3 * p.alpha * h**2 * amax)
    c = sim.ssp_coefficient  # the step is c Euler stages' limit
    np.testing.assert_allclose(lim.reaction_diffusion, c * 0.8 / rate.max(), rtol=1e-13)
    np.testing.assert_allclose(lim.advection, c * 0.5 * p.dx / speed.max(), rtol=1e-13)
    jr, ir = np.unravel_index(np.argmax(rate), rate.shape)
    ja, ia = np.unravel_index(np.argmax(speed), speed.shape)
    assert lim.where_rd == (p.x()[ir], p.y()[jr])
    assert lim.where_adv == (p.x()[ia], p.y()[ja])
    # fused into the step: the next step's limits from the step kernel itself
    out = sim.step(s, 0.5 * lim.dt)
    fused = sim._dt_from_rows(out, sim._next_rates)[:2]
    again = sim.dt_limits(out)
    assert fused == (again.reaction_diffusion, again.advection)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_run_buffers_and_callback_path_agree(scheme):
    """run() without a tracker that keeps states (two alternating array pairs) gives bitwise
    the results of run() with one (new arrays each step); the input state is never written,
    and a later run does not overwrite an earlier result."""
    p = _small()
    s0 = initial_state(p)
    a0, h0 = s0.A.copy(), s0.h.copy()
    sim = Simulator(p, scheme)
    kept = []
    r1 = sim.run(s0, 2.0, save_at=(1.0,), trackers=[MassTracker()])
    r2 = Simulator(p, scheme).run(s0, 2.0, save_at=(1.0,), trackers=[
        MassTracker(), CallbackTracker(lambda s, info: kept.append(s))])
    assert r1.n_steps == r2.n_steps > 20 / sim.ssp_coefficient
    assert np.array_equal(r1.final.A, r2.final.A) and np.array_equal(r1.final.h, r2.final.h)
    assert np.array_equal(r1.mass.budget, r2.mass.budget) and r1.outflow == r2.outflow
    assert np.array_equal(r1.A, r2.A)
    assert np.array_equal(s0.A, a0) and np.array_equal(s0.h, h0)
    assert kept[-1] is r2.final or np.array_equal(kept[-1].A, r2.final.A)
    assert len({id(k.A) for k in kept}) == len(kept)  # callback states own their arrays
    final_a = r1.final.A.copy()
    sim.run(r1.final, 3.0)
    assert np.array_equal(r1.final.A, final_a)


def test_bad_cell_position_is_exact():
    """A NaN at A[5, 7] spreads in stage 1 to its 4 neighbours; the first flagged cell (first
    row, then first column) is (i = 7, j = 4), reported exactly (row re-scan)."""
    p = _small()
    s = initial_state(p)
    A = s.A.copy()
    A[5, 7] = np.nan
    with pytest.raises(RuntimeError, match=r"stage 1\) at .*\(cell i = 7, j = 4\): A is not "
                                           r"finite"):
        Simulator(p).step(State(0.0, A, s.h), 1e-3)
    h = s.h.copy()
    h[9, 30] = -1.0  # h <= 0 in one cell (A there is ~0: nothing else is bad)
    with pytest.raises(RuntimeError, match=r"cell i = 30, j = 9\): h <= 0"):
        Simulator(p, "if-euler").step(State(0.0, s.A, h), 1e-3)


def test_large_exponent_cells_use_exact_exp():
    """Where |dt lambda| >= 1/64 (thin layer, lambda(0.5) = -10.7) the kernels use libm exp,
    not the Taylor polynomial: uniform decay A e^{lambda t} exactly (all other terms ~0)."""
    h0, delta0 = 0.5, 1.2
    p = AvalancheParams(alpha=0.0, beta=0.25, delta0=delta0, h0=h0, Lx=80, Ly=80, nx=8, ny=8,
                        bc="periodic", check_band=False)
    lam = float(lambda_of(h0, delta0))
    a = 1e-20  # b A^2, c A^3 negligible at round-off (the Taylor polynomial at z = -0.53
    # would be off by ~z^8 / 8! ~ 1e-7)
    for scheme, dt in (("if-euler", 0.05), ("if-ssprk2", 0.05), ("if-ssprk2", 0.001)):
        s = State(0.0, np.full((8, 8), a), np.full((8, 8), h0))
        out = Simulator(p, scheme).step(s, dt)
        np.testing.assert_allclose(out.A, a * math.exp(lam * dt), rtol=1e-14)


def test_non_contiguous_state_accepted():
    """Fortran-ordered (or otherwise non-C) arrays give bitwise the same step and limits."""
    p = _small()
    s = _rough_state(p)
    f = State(0.0, np.asfortranarray(s.A), np.asfortranarray(s.h))
    sim = Simulator(p)
    assert sim.dt_limits(f) == sim.dt_limits(s)
    dt = 0.5 * sim.stable_dt(s)
    a, b = sim.step(s, dt), sim.step(f, dt)
    assert np.array_equal(a.A, b.A) and np.array_equal(a.h, b.h)


def test_kernel_exp_is_round_off_accurate_everywhere():
    """The kernels' e^z (numerics.avalanche.kernels._exp: 2^k e^r, Estrin degree 13) against
    mpmath: its rounding error bound is ~4 half-ulps (the leading terms 1 + r + r^2/2 each
    rounded once, the reduction's k LN2_LO term below 1e-20); clamped, NaN kept."""
    import mpmath as mp

    from numerics.avalanche.kernels import EXP_MAX, EXP_MIN, _exp

    rng = np.random.default_rng(7)
    zs = np.concatenate([rng.uniform(-1, 1, 4000), rng.uniform(-60, 60, 4000),
                         rng.uniform(EXP_MIN, EXP_MAX, 2000), [0.0, 1e-300, -1e-300]])
    err = max(float(abs(mp.mpf(_exp(float(z))) / mp.exp(mp.mpf(float(z))) - 1)) for z in zs)
    assert err < 4 * 2.0**-53, err
    assert _exp(0.0) == 1.0 and np.isnan(_exp(np.nan))
    assert _exp(1e4) == _exp(EXP_MAX) and 0 < _exp(-1e4) == _exp(EXP_MIN) < 1e-300


def test_slope_over_a_length_reads_h_across_it():
    """numerics.avalanche.kernels._sides on a linear h = 2 + 0.1 x: h(x -+ ell/2) exactly in
    the interior (linear interpolation of a linear profile), the static layer upstream of the
    inflow; ell <= 2 dx keeps the paper's local slope (the central difference, bitwise the
    default kernels), and the option's range is checked."""
    import dataclasses

    from numerics.avalanche import kernels as K
    from numerics.avalanche.params import kernel_constants

    base = AvalancheParams.point_A(Lx=20.0, Ly=4.0, nx=40, ny=4, check_band=False)
    assert type(kernel_constants(dataclasses.replace(base, slope_length=1.0), muscl=True,
                                 explicit=False)).__name__ == "KernelConstants"  # ell = 2 dx
    for ell in (1.3, 2.0, 3.7):
        p = dataclasses.replace(base, slope_length=ell)
        kc = kernel_constants(p, muscl=True, explicit=False)
        assert type(kc).__name__ == "LengthSlopeConstants"
        x = p.x()
        hp = np.empty(p.nx + 4)
        K._pad(2.0 + 0.1 * x, hp, p.nx, False, p.h0)
        buf = K.side_buffer(p.nx, kc)
        K._sides(hp, buf, p.nx, kc)
        lo, hi = buf[:p.nx], buf[p.nx:2 * p.nx]
        inner = (x - ell / 2 > x[0]) & (x + ell / 2 < x[-1])
        np.testing.assert_allclose(lo[inner], 2.0 + 0.1 * (x[inner] - ell / 2), rtol=1e-14)
        np.testing.assert_allclose(hi[inner], 2.0 + 0.1 * (x[inner] + ell / 2), rtol=1e-14)
        np.testing.assert_allclose((hi - lo)[inner] * kc.slope_scale, 0.1, rtol=1e-12)
        assert lo[0] == pytest.approx((1 - kc.slope_f) * p.h0 + kc.slope_f * p.h0)  # ghosts
    with pytest.raises(ValueError, match="slope_length"):
        dataclasses.replace(base, slope_length=-1.0)
    with pytest.raises(ValueError, match="slope_length"):
        dataclasses.replace(base, slope_length=11.0)
