"""Benchmarks of the depth-resolved model (numerics.depth: Eq. 4 in x-z with the flux of Eqs.
9-10 and h_t = -J_x, issue 13) beside the A-h model (Eqs. 12-13) in 1D (`make bench`).

The problem: point A on the 1D domain of verification.studies.ah_reduction at the paper's
dx = 1/3 (Lx = 400, nx = 1200), the depth model with nz = 16 (17 sigma nodes, 20 400 nodes),
each model's own state after the trigger (its run from the stripe trigger to T_AFTER = 20:
the trigger has collapsed into the pulse). One step as each run loop takes it: the depth
model's dt_limits + step at 0.9 of the limit (DepthSimulator._advance), the A-h model's
public dt_limits + step (numerics.avalanche.simulator on the one row of line1d, default scheme;
its run loop fuses the limits into the step, so this is an upper bound of its step), and
both run loops over T_RUN of model time (seconds per step = wall / steps). Per node: seconds
per step over nx (nz + 1) for the depth model and over nx for the A-h model (per x cell:
over nx for both). The memory-bandwidth floor (numerics.avalanche.bandwidth, STREAM-like
triad measured in the same run on arrays of each model's size): a step must read and write
rho and h (depth) or A and h (A-h) once; at this size every array fits in the L2 cache, so
this floor is a cache-bandwidth floor. No assertion on time (benchmarks, not timed tests).
Under `make test` (benchmarks disabled) each runs once on a tiny grid (dx = 2, nz = 8, to
t = 4) as a correctness check of the code path it times.

Measured (2026-12-24, one `--benchmark-enable` run of this file, the 2-core AMD EPYC (Zen 5)
machine, NUMBA_NUM_THREADS=1, minimum of the rounds; ``-s`` prints them, each benchmark's
extra_info holds them):

  | point A, dx = 1/3, nx = 1200 | ms / step | ns / node | us / x cell | x floor | dt | s / unit t |
  |---|---|---|---|---|---|---|
  | depth, dt_limits + step (nz = 16, 20 400 nodes) | 0.331 | 16.2 | 0.28 | 129 | 0.0220 | 0.0151 |
  | depth, run loop over t = 20 .. 25 (228 steps) | 0.347 | 17.0 | 0.29 | 135 | 0.0219 | 0.0158 |
  | A-h, dt_limits + step (1 row, 1 200 nodes) | 0.056 | 46.6 | 0.05 | 16 | 0.0444 | 0.0013 |
  | A-h, run loop over t = 20 .. 25 (113 steps) | 0.042 | 35.0 | 0.03 | 12 | 0.0443 | 0.0009 |

  Floors (triad in cache, this run): depth 2.6 us (read + write rho and h), A-h 3.5-3.6 us
  (A and h on the row). Per step the depth model costs 8 x the A-h model's run loop, per unit
  of model time 18 x: its step is diffusion-limited, 0.9 C_DIFF dx^2 = 0.022 (x diffusion and
  the mixed term stay explicit), against the A-h scheme's 0.044. Both run far above their
  floors: on 1200 cells the fixed costs of a step (the limits' pass, allocations, Python
  between the kernels: the depth step makes ~20 kernel calls, for its limits and its two
  stages' explicit parts, implicit parts and column solves) weigh heavily. (2026-12-17, a
  slower machine, before issue 19's column solves and with the A-h model on 4 rows: 1.58,
  1.85, 0.751, 0.531 ms.)

No x-y-z simulator was built (issue 13 asked for x-z; the comparison with the A-h model is 1D).
An x-y-z run at the paper's 1200 x 600 x 16 (17 sigma nodes: 12.24 million nodes), estimated
from the measured per-node cost with the same scheme (the run loop's 17.0 ns per node per
step, one core): 0.21 s per step; the explicit x and y diffusion together halve the step
(X + Y <= 8/dx^2 against tau < dx^2/4), 22 800 steps to t = 250: ~4 700 s, 1.3 core-hours,
with ~1.2 GB for ~12 arrays of the nodes. A lower bound: the y derivatives, the y part of the
mixed term and (for the surface "normal" and the frame "material") the y flux add work per
node. The A-h model's paper run takes 15 s (2 threads, README): ~300 x less.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pytest

from numerics.avalanche import bandwidth
from numerics.avalanche.params import AvalancheParams, State
from numerics.avalanche.simulator import Simulator
from numerics.avalanche.simulator import initial_state as ah_initial_state
from numerics.depth.layer import DepthOptions
from numerics.depth.simulator import DepthSimulator, DepthState
from numerics.depth.simulator import initial_state as depth_initial_state
from verification.studies import ah_reduction as AR
from verification.studies import line1d as L1

LX = AR.LX
NX, NZ = 1200, 16          # the paper's dx = 1/3 in x; the depth model's nz
T_AFTER = 20.0             # the state after the trigger
T_RUN = 5.0                # the run loops' span, from T_AFTER
TINY = (200, 8, 4.0)       # (nx, nz, t_after) of the correctness variant (make test)
XYZ = (1200, 600, 16)      # the paper's x-y grid with the depth model's nz
T_PAPER = 250.0            # the paper's point-A run
_RESULTS: dict[str, float] = {}


@dataclass(frozen=True)
class Problem:
    """Both models at point A on nx cells, their states after the trigger."""

    nx: int
    nz: int
    params: AvalancheParams
    depth: DepthSimulator
    depth_state: DepthState
    ah: Simulator
    ah_state: State

    @property
    def depth_nodes(self) -> int:
        return self.nx * (self.nz + 1)

    @property
    def ah_nodes(self) -> int:
        return self.nx * self.ah.params.ny


@lru_cache(maxsize=2)
def problem(nx: int, nz: int, t_after: float) -> Problem:
    p = AR.point_params("A", dx=LX / nx)
    o = DepthOptions(nz=nz)
    dsim = DepthSimulator(p, o)
    q = L1.line_params(p)
    asim = Simulator(q)
    with L1.one_numba_thread():
        run = dsim.run(depth_initial_state(p, o), t_after, t_after, rho_times=(t_after,))
        ds = DepthState(t_after, run.rho[t_after].copy(), run.h[-1].copy())
        ast = asim.run(ah_initial_state(q), t_after).final
    return Problem(nx, nz, p, dsim, ds, asim, ast)


def _problem(benchmark) -> Problem:
    return problem(*TINY) if benchmark.disabled else problem(NX, NZ, T_AFTER)


def depth_step(sim: DepthSimulator, s: DepthState) -> DepthState:
    """One step as DepthSimulator.run takes it: the limits at the state, 0.9 of them."""
    return sim.step(s, 0.9 * sim.dt_limits(s).dt)


def ah_step(sim: Simulator, s: State) -> State:
    """One step of the A-h model through its public API: the limits, then the step."""
    return sim.step(s, sim.dt_limits(s).dt)


@lru_cache(maxsize=4)
def floor_seconds(n_nodes: int, n_x: int, arrays_per_node: int) -> float:
    """Seconds to read and write ``arrays_per_node`` arrays of n_nodes values and h (n_x
    values) once, at the triad bandwidth measured on arrays of n_nodes values."""
    bw = bandwidth.triad_bandwidth(n_nodes, repeats=50)
    return bw.floor_seconds(2 * arrays_per_node, n_nodes) + bw.floor_seconds(2, n_x)


def _record(benchmark, key: str, seconds: float, nodes: int, nx: int,
            floor: float, dt: float) -> None:
    _RESULTS[key] = seconds
    info = {"seconds_per_step": seconds, "nodes": nodes,
            "seconds_per_node_step": seconds / nodes, "seconds_per_x_cell_step": seconds / nx,
            "floor_seconds": floor, "ratio_to_floor": seconds / floor, "dt": dt,
            "seconds_per_unit_time": seconds / dt}
    benchmark.extra_info.update(info)
    print(f"\n{key}: {seconds * 1e3:.3f} ms per step, {seconds / nodes * 1e9:.1f} ns per node, "
          f"{seconds / nx * 1e6:.2f} us per x cell, {seconds / floor:.1f} x the floor "
          f"{floor * 1e6:.1f} us; dt {dt:.4g}, {seconds / dt:.4f} s per unit time")


# ------------------------------------------------------------------ one step
def test_bench_depth_step(benchmark):
    """One depth-model step (IMEX-SSP2, dt_limits + step) on point A's state after the
    trigger; the tiny variant checks the step is DepthSimulator.run's over the same dt."""
    pb = _problem(benchmark)
    sim, s = pb.depth, pb.depth_state
    with L1.one_numba_thread():
        out = benchmark(depth_step, sim, s)
    assert out.rho.shape == (pb.nx, pb.nz + 1) and np.all(out.rho[:, 0] == 1.0)
    assert out.h.min() > 0 and np.all(np.isfinite(out.rho))
    dt = out.t - s.t
    if benchmark.disabled:  # the timed code path is the run's step
        ref = sim.run(s, s.t + dt, dt, rho_times=(s.t + dt,), dt=dt)
        np.testing.assert_allclose(out.h, ref.h[-1], rtol=1e-12, atol=0)
        np.testing.assert_allclose(out.rho, ref.rho[s.t + dt], rtol=1e-12, atol=1e-14)
        assert ref.stats["steps"] == 1
        return
    _record(benchmark, "depth step", float(benchmark.stats.stats.min), pb.depth_nodes, pb.nx,
            floor_seconds(pb.depth_nodes, pb.nx, 1), dt)


def test_bench_ah_step(benchmark):
    """One A-h step (default scheme, public dt_limits + step) on the 1D row of
    verification.studies.line1d at the same dx, on its state after the trigger."""
    pb = _problem(benchmark)
    sim, s = pb.ah, pb.ah_state
    with L1.one_numba_thread():
        out = benchmark(ah_step, sim, s)
    assert out.A.shape == (1, pb.nx) and out.A.min() >= 0 and out.h.min() > 0
    if benchmark.disabled:
        return
    _record(benchmark, "A-h step", float(benchmark.stats.stats.min), pb.ah_nodes, pb.nx,
            bandwidth.step_floor(pb.nx, pb.ah.params.ny, repeats=50), out.t - s.t)


# ------------------------------------------------------------------ the run loops
def test_bench_depth_run_loop(benchmark):
    """DepthSimulator.run over T_RUN from the state after the trigger: seconds per step of
    the whole loop (frames every T_RUN)."""
    if benchmark.disabled:
        pytest.skip("the run loops are timed only under `make bench`")
    pb = _problem(benchmark)
    s = pb.depth_state
    with L1.one_numba_thread():
        run = benchmark.pedantic(pb.depth.run, args=(s, s.t + T_RUN, T_RUN), rounds=3,
                                 iterations=1, warmup_rounds=1)
    n = run.stats["steps"]
    # the loop ran the span (a timed loop that stopped early would time something else)
    assert run.stats["stopped"] is None and run.t[-1] == pytest.approx(s.t + T_RUN) and n > 0
    per = float(benchmark.stats.stats.min) / n
    _record(benchmark, "depth run loop", per, pb.depth_nodes, pb.nx,
            floor_seconds(pb.depth_nodes, pb.nx, 1), T_RUN / n)
    _estimate(benchmark, T_RUN / n)


def test_bench_ah_run_loop(benchmark):
    """Simulator.run (A-h, default scheme, fused step limits) over T_RUN from its state after
    the trigger: seconds per step of the whole loop."""
    if benchmark.disabled:
        pytest.skip("the run loops are timed only under `make bench`")
    pb = _problem(benchmark)
    s = pb.ah_state
    with L1.one_numba_thread():
        res = benchmark.pedantic(pb.ah.run, args=(s, s.t + T_RUN), rounds=3, iterations=1,
                                 warmup_rounds=1)
    assert res.final.t == pytest.approx(s.t + T_RUN) and res.n_steps > 0  # ran the span
    per = float(benchmark.stats.stats.min) / res.n_steps
    _record(benchmark, "A-h run loop", per, pb.ah_nodes, pb.nx,
            bandwidth.step_floor(pb.nx, pb.ah.params.ny, repeats=50), T_RUN / res.n_steps)
    if "depth run loop" in _RESULTS:
        r = _RESULTS["depth run loop"] / per
        benchmark.extra_info["depth / A-h per step"] = r
        print(f"depth / A-h per step (run loops): {r:.1f}")


def _estimate(benchmark, dt_1d: float) -> None:
    """An x-y-z run of the same scheme at XYZ to T_PAPER from the measured per-node cost:
    steps at half the 1D step (the explicit x and y diffusion together, X + Y <= 8/dx^2,
    halve the tau < dx^2/4 bound of numerics.depth.simulator), memory for ~12 arrays of
    the nodes (the state, the stages' rho, explicit and implicit parts, the extended
    field)."""
    nx, ny, nz = XYZ
    nodes = nx * ny * (nz + 1)
    per_node = _RESULTS["depth run loop"] / (NX * (NZ + 1))
    step = per_node * nodes
    steps = T_PAPER / (0.5 * dt_1d)
    est = {"xyz_nodes": nodes, "xyz_seconds_per_step": step, "xyz_steps": steps,
           "xyz_core_hours": step * steps / 3600, "xyz_memory_GB": 12 * nodes * 8 / 1e9}
    benchmark.extra_info.update(est)
    print(f"x-y-z {nx} x {ny} x {nz}: {nodes / 1e6:.2f} M nodes, {step:.2f} s per step, "
          f"{steps:.0f} steps to t = {T_PAPER:g}, {est['xyz_core_hours']:.1f} core-hours, "
          f"~{est['xyz_memory_GB']:.1f} GB")
