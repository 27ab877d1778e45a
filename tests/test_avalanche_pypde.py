"""The py-pde peer (numerics.avalanche.pypde_peer) reproduces scheme "euler" of numerics.avalanche.

Same equations (Eqs. 12-13), grid, ghost cells, discrete operators and fixed dt: after 200
steps A and h agree to round-off. Tolerance 1e-12 relative to each field's maximum: the two
codes evaluate the same expressions (py-pde with its fastmath subset, which may reorder or
fuse a few operations, and h += dt (-(J+ - J-) / dx) against our h - (dt/dx)(J+ - J-)), i.e. an
ulp-level difference per step that grows at most linearly: 200 steps give <~ 1e-13 relative,
while any difference of the discretisation (a boundary cell, an operator) is O(dt) or
O(dx^2) ~ 1e-3 (the negative control below shows a changed boundary condition is ~1e-3 off).
A < 1e-100 (our flush threshold, numerics.avalanche.kernels.TINY) is below the tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from numerics.avalanche.params import AvalancheParams, TriggerSpec
from numerics.avalanche.simulator import Simulator, initial_state

pytest.importorskip("pde", reason="py-pde (the benchmark peer, in the 'test' extra) is not "
                                  "installed")

N_STEPS = 200
RTOL = 1e-12


def _params(**kw) -> AvalancheParams:
    # trigger near the inflow boundary (A(x=0) ~ 1e-2): the upstream ghost cells matter
    base = dict(Lx=24.0, Ly=12.0, nx=48, ny=24, trigger=TriggerSpec(a0=1.0, width=3.0),
                check_band=False)
    base.update(kw)
    return AvalancheParams.point_A(**base)


def _ours(p: AvalancheParams, dt: float):
    sim = Simulator(p, "euler")
    s = initial_state(p)
    for _ in range(N_STEPS):
        s = sim.step(s, dt)
    return s


def _close(ours, theirs) -> tuple[float, float]:
    """max |difference| / max |field| of A and h."""
    return (float(np.max(np.abs(ours.A - theirs.A)) / np.max(np.abs(ours.A))),
            float(np.max(np.abs(ours.h - theirs.h)) / np.max(np.abs(ours.h))))


def test_pypde_peer_matches_euler_scheme(benchmark):
    """The compiled peer equals "euler" (the numpy evolution_rate is checked below in every
    run). Runs under `make bench`, where the peer is timed: compiling py-pde's stepper takes
    ~23 s, the largest single cost of `make test` (which skips it); the benchmark is the
    compiled peer's step."""
    if benchmark.disabled:
        pytest.skip("compiled py-pde peer: under `make bench` (~23 s of numba compilation)")
    from numerics.avalanche.pypde_peer import PyPdeRunner

    p = _params()
    s0 = initial_state(p)
    dt = Simulator(p, "euler").stable_dt(s0)
    runner = PyPdeRunner.build(p, s0, dt)
    theirs = benchmark.pedantic(runner.steps, args=(N_STEPS,), rounds=1, iterations=1)
    ours = _ours(p, dt)
    err_a, err_h = _close(ours, theirs)
    print(f"py-pde vs euler after {N_STEPS} steps (dt = {dt:.4g}): relative max difference "
          f"A {err_a:.2e}, h {err_h:.2e}; py-pde setup {runner.setup_seconds:.1f} s")
    assert err_a < RTOL and err_h < RTOL
    assert theirs.t == pytest.approx(ours.t, rel=1e-13)
    # not vacuous: the fields moved far beyond the tolerance, and the same run with periodic
    # x (other ghost cells, otherwise identical) is far outside it
    assert np.max(np.abs(ours.h - p.h0)) > 1e6 * RTOL * p.h0
    assert np.max(np.abs(ours.A - s0.A)) > 1e6 * RTOL * np.max(s0.A)
    per = _ours(_params(bc="periodic"), dt)
    assert min(_close(per, theirs)) > 1e3 * RTOL


def test_pypde_numpy_rate_matches_one_step():
    """py-pde's numpy evolution_rate (the reference of its compiled rate) is one Euler step."""
    from numerics.avalanche import pypde_peer as P

    for bc in ("inflow-outflow", "periodic"):
        p = _params(bc=bc)
        s0 = initial_state(p)
        sim = Simulator(p, "euler")
        dt = sim.stable_dt(s0)
        rate = P.make_pde(p).evolution_rate(P.to_pypde(p, s0))
        s1 = sim.step(s0, dt)
        np.testing.assert_allclose(s0.A + dt * rate[0].data.T, s1.A, rtol=0,
                                   atol=RTOL * s0.A.max())
        np.testing.assert_allclose(s0.h + dt * rate[1].data.T, s1.h, rtol=0, atol=RTOL * p.h0)
        assert np.max(np.abs(s1.h - s0.h)) > 1e3 * RTOL * p.h0
