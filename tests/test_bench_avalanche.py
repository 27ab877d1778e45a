"""Benchmarks of the A-h simulator (Eqs. 12-13) at the paper's 1200 x 600 grid (`make bench`).

No assertion on time anywhere (benchmarks, not timed tests). Under `make test` benchmarking is
disabled: each benchmarked function then runs once (a smoke test at full size), the py-pde
peer (~20 s of numba compilation; its correctness is tests/test_avalanche_pypde.py) and the
whole point-A run (minutes) are skipped.

Figures reported in extra_info (and printed, `-s`): seconds per step, the memory-bandwidth
floor of a step measured in the same run (numerics.avalanche.bandwidth: STREAM-like triad on
arrays of the grid's size; a step must at least read and write A and h, 4 arrays), the ratio to it,
and for the py-pde peer its one-off setup time and its ratio to our "euler" step at the same
grid and dt. The README section "A-h simulator performance" quotes them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from numerics.avalanche import bandwidth
from numerics.avalanche.params import AvalancheParams, State
from numerics.avalanche.simulator import Simulator, initial_state

NX, NY = 1200, 600
_RESULTS: dict[str, float] = {}  # min seconds per step of the benchmarks run so far


def _params() -> AvalancheParams:
    return AvalancheParams.point_A(check_band=False)


def _flowing_state(p: AvalancheParams) -> State:
    """A > 0 on the whole grid (every cell does the full work), h varying."""
    x, y = p.x(), p.y()
    A = 0.8 * np.exp(-((x[None, :] - 200) ** 2 / 80**2 + (y[:, None] - 100) ** 2 / 50**2))
    h = 3.0 + 0.3 * np.sin(x[None, :] / 7) * np.cos(y[:, None] / 9)
    return State(0.0, A, h)


def _record(benchmark, key: str, floor: float | None = None) -> None:
    """Store the benchmark's min time per step and its ratio to the floor (if enabled)."""
    if benchmark.disabled or benchmark.stats is None:
        return
    t = float(benchmark.stats.stats.min)
    _RESULTS[key] = t
    benchmark.extra_info["seconds_per_step"] = t
    if floor is not None:
        benchmark.extra_info["floor_seconds"] = floor
        benchmark.extra_info["ratio_to_floor"] = t / floor
        print(f"\n{key}: {t * 1e3:.3f} ms per step, {t / floor:.2f} x the floor "
              f"{floor * 1e3:.3f} ms")


@pytest.fixture(scope="module")
def floor() -> float:
    """Seconds per step at the bandwidth floor, measured in this run (4 arrays of NX NY)."""
    return bandwidth.step_floor(NX, NY, repeats=20)


def test_bench_triad_floor(benchmark, floor):
    """The triad itself at the grid's size; floor = 4/3 of a triad's time (3 arrays)."""
    n = NX * NY
    rng = np.random.default_rng(0)
    a, b, c = np.empty(n), rng.random(n), rng.random(n)
    benchmark(bandwidth._triad, a, b, c, 3.0)
    np.testing.assert_allclose(a, b + 3.0 * c)
    _record(benchmark, "triad")
    if not benchmark.disabled:
        benchmark.extra_info["floor_seconds"] = floor
        print(f"\ntriad {benchmark.stats.stats.min * 1e3:.3f} ms on {n} values; step floor "
              f"(4 arrays) {floor * 1e3:.3f} ms")


def _run_step(sim: Simulator, s: State):
    """What Simulator.run does per step: dt from the fused step-limit data, the step into one
    of two array pairs. Returns the function to benchmark."""
    sim.step(s, 1e-6)  # fills the fused limit data (rates of a state ~ s)
    pairs = [(np.empty_like(s.A), np.empty_like(s.h)) for _ in range(2)]
    k = [0]

    def one_step() -> State:
        dt_rd, dt_adv, _, _ = sim._dt_from_rows(s, sim._next_rates)
        k[0] += 1
        return sim._step_into(s, min(dt_rd, dt_adv), *pairs[k[0] % 2])

    return one_step


@pytest.mark.parametrize("scheme", ["if-ssprk2", "if-euler", "euler"])
def test_bench_step_flowing(benchmark, floor, scheme):
    """One step as Simulator.run takes it (fused step limits, two alternating array pairs) on
    the flowing state."""
    p = _params()
    sim = Simulator(p, scheme)
    s = _flowing_state(p)
    out = benchmark(_run_step(sim, s))
    assert out.A.shape == (NY, NX) and out.A.min() >= 0 and out.h.min() > 0
    _record(benchmark, f"ours {scheme}", floor)


@pytest.mark.parametrize("scheme", ["if-ssprk2", "euler"])
def test_bench_public_step(benchmark, floor, scheme):
    """The public Simulator.step (new arrays each call) plus dt_limits (its own pass)."""
    p = _params()
    sim = Simulator(p, scheme)
    s = _flowing_state(p)
    dt = sim.stable_dt(s)

    def one_step() -> State:
        sim.dt_limits(s)
        return sim.step(s, dt)

    out = benchmark(one_step)
    assert out.A.min() >= 0
    _record(benchmark, f"ours {scheme} step() + dt_limits()", floor)


def test_bench_step_trigger(benchmark, floor):
    """One if-ssprk2 step of run() on the initial trigger state (A = 0 on most of the grid)."""
    p = _params()
    sim = Simulator(p)
    s = initial_state(p)
    out = benchmark(_run_step(sim, s))
    assert out.A.shape == (NY, NX)
    _record(benchmark, "ours if-ssprk2 trigger", floor)


def test_bench_pypde_peer_step(benchmark, floor):
    """py-pde's compiled explicit Euler step of the same equations, grid and dt as our
    "euler" (numerics.avalanche.pypde_peer; py-pde's own fixed-dt loop, no step-limit pass, which
    ours includes); its setup (numba compilation) is excluded from the timing and reported
    as extra_info["setup_seconds"]."""
    if benchmark.disabled:
        pytest.skip("py-pde peer timing only under `make bench` (compiling it takes ~20 s; "
                    "its correctness is tests/test_avalanche_pypde.py)")
    pytest.importorskip("pde", reason="py-pde (the benchmark peer) is not installed")
    from numerics.avalanche.pypde_peer import PyPdeRunner

    p = _params()
    s = _flowing_state(p)
    dt = Simulator(p, "euler").stable_dt(s)
    runner = PyPdeRunner.build(p, s, dt)
    benchmark.pedantic(runner.advance, args=(1,), rounds=20, iterations=1, warmup_rounds=1)
    assert np.all(np.isfinite(runner.fields.data))
    _record(benchmark, "py-pde euler", floor)
    benchmark.extra_info["setup_seconds"] = runner.setup_seconds
    msg = f"py-pde setup (compilation) {runner.setup_seconds:.1f} s"
    for key in ("ours euler", "ours euler step() + dt_limits()"):
        if key in _RESULTS:
            benchmark.extra_info[f"speedup of {key}"] = _RESULTS["py-pde euler"] / _RESULTS[key]
            msg += f"; {key}: {_RESULTS['py-pde euler'] / _RESULTS[key]:.1f} x faster"
    print(msg)


def test_bench_point_a_full_run(benchmark, floor):
    """The whole point-A run (paper's grid 1200 x 600, default if-ssprk2) to t = 250, once.
    Only under `make bench`."""
    if benchmark.disabled:
        pytest.skip("the whole point-A run (minutes) runs only under `make bench`")
    p = _params()
    sim = Simulator(p)
    binding: dict[str, int] = {"reaction-diffusion": 0, "advection": 0}
    orig = sim._dt_from_rows  # run() takes each step's dt from it

    def counting(state: State, rows: np.ndarray):
        out = orig(state, rows)
        binding["reaction-diffusion" if out[0] <= out[1] else "advection"] += 1
        return out

    sim._dt_from_rows = counting  # type: ignore[method-assign]
    r = benchmark.pedantic(sim.run, args=(initial_state(p), 250.0), rounds=1, iterations=1)
    assert r.final.t == 250.0 and math.isfinite(float(r.final.A.max()))
    benchmark.extra_info.update({"n_steps": r.n_steps, "wall_s": r.wall_s,
                                 "seconds_per_step": r.wall_s / r.n_steps,
                                 "ratio_to_floor": r.wall_s / r.n_steps / floor,
                                 "binding": binding, "n_rejected": r.n_rejected})
    print(f"\npoint A to t = 250: {r.wall_s:.2f} s, {r.n_steps} steps "
          f"({r.wall_s / r.n_steps * 1e3:.3f} ms per step, "
          f"{r.wall_s / r.n_steps / floor:.1f} x the floor), binding limits {binding}, "
          f"{r.n_rejected} rejected")
