"""Benchmarks of the rho-equation simulator (issue #3): each also checks its accuracy.

Run with `make bench`; in `make test` each runs once (benchmarks disabled).
"""

import pytest

import theory
from numerics.rho import scenes as rhoeq
from theory import stationary


@pytest.mark.parametrize("scheme,n", [("compact", 560)])
def test_bench_front_speed_to_1e6_relative(benchmark, scheme, n):
    """Front speed at delta = 0.3 to 1e-6 relative with the fastest method: compact, dx ~ 0.2
    (error ~ 14 dx^4; central would need dx ~ 0.02, ~100x the run time: see the
    work-precision diagram of front-speed)."""
    fs = benchmark.pedantic(rhoeq.measure_front_speed, args=(0.3,),
                            kwargs={"n": n, "length": 120.0, "t_end": 120.0,
                                    "scheme": scheme, "stepper": "rk4"},
                            rounds=1, iterations=1)
    exact = float(theory.front_speed(0.3))
    assert abs(fs.V / exact - 1) < 1e-6


@pytest.mark.parametrize("stepper", ["sbdf2", "bdf"])  # RK4: ~3000x slower (diffusion limit)
def test_bench_chute_relaxation(benchmark, stepper):
    """One chute relaxation run (delta = 1.2, h = 3: bistable; a fluidised start ends on the
    flowing state). The final state is the discrete stationary state whatever the stepper."""
    r = benchmark.pedantic(rhoeq.relax, args=(1.2, 3.0, "large"),
                           kwargs={"n": 48, "t_end": 300.0, "stepper": stepper},
                           rounds=1, iterations=1)
    assert r.flowing and r.converged
    exact = stationary.stationary_rho0(3.0, 1.2)
    assert r.rho0_final == pytest.approx(exact, rel=1e-5)  # compact n = 48: ~1e-7
