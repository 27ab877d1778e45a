"""Benchmarks of the A-h simulator (Eqs. 12-13) at the paper's 1200 x 600 grid (`make bench`).

No assertion on time anywhere (benchmarks, not timed tests). Under `make test` benchmarking is
disabled: each benchmarked function then runs once (a smoke test at full size); the py-pde
peer (~20 s of numba compilation; its correctness is tests/test_avalanche_pypde.py) and the
whole runs (minutes) are skipped.

Figures reported in extra_info (and printed, `-s`): seconds per step and per unit of model
time (a step of a scheme with SSP coefficient c is c Euler stages' limits long), the
memory-bandwidth floor of a step measured in the same run (numerics.avalanche.bandwidth:
STREAM-like triad on arrays of the grid's size; a step must at least read and write A and h,
4 arrays) and the ratio to it; for the py-pde peer its one-off setup time and its ratio to
our "euler" step at the same grid and dt; for the whole point-A run t = 0 .. 250 (the command
``avalanches simulate A --t-end 250``, default scheme) ours against py-pde's fixed-step Euler
at its own stability limit (numerics.avalanche.pypde_peer.stable_dt) over the same span, both
without compilation (reported apart); the cost of IEEE arithmetic: the step with the kernels
as they are against a copy compiled in this process with the former fast-math subset (issue
19). The README section "A-h simulator performance" quotes them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from numerics.avalanche import bandwidth
from numerics.avalanche import io as aio
from numerics.avalanche.params import AvalancheParams, State
from numerics.avalanche.schemes import DEFAULT_SCHEME, SCHEMES
from numerics.avalanche.simulator import Simulator, initial_state, warm_up

NX, NY = 1200, 600
T_END = 250.0  # the paper's point-A run
_RESULTS: dict[str, float] = {}  # min seconds per step (or per run) of the benchmarks so far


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


@pytest.mark.parametrize("scheme", SCHEMES)
def test_bench_step_flowing(benchmark, floor, scheme):
    """One step as Simulator.run takes it (fused step limits, two alternating array pairs) on
    the flowing state; also per unit of model time at the step's stable dt."""
    p = _params()
    sim = Simulator(p, scheme)
    s = _flowing_state(p)
    out = benchmark(_run_step(sim, s))
    assert out.A.shape == (NY, NX) and out.A.min() >= 0 and out.h.min() > 0
    _record(benchmark, f"ours {scheme}", floor)
    if not benchmark.disabled:
        dt = sim.stable_dt(s)
        benchmark.extra_info.update({"dt": dt, "stages": sim.stages,
                                     "seconds_per_unit_time": _RESULTS[f"ours {scheme}"] / dt})
        print(f"{scheme}: dt {dt:.4g}, {_RESULTS[f'ours {scheme}'] / dt:.4f} s per unit time")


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


FAST_MATH = {"contract", "afn", "arcp", "nsz"}  # the kernels' flags before issue 19


def _fast_math_kernels():
    """numerics.avalanche.kernels compiled (not cached) with FAST_MATH on every function: the
    same source, only the decorators changed."""
    from numerics.avalanche import kernels

    src = Path(kernels.__file__).read_text()
    n = src.count("@njit(")
    src = src.replace("@njit(", f"@njit(fastmath={FAST_MATH!r}, ")
    src = src.replace("cache=True", "cache=False")
    assert n > 10, "the kernels' decorators were not found"
    mod = type(sys)("kernels_fast_math")
    exec(compile(src, "kernels_fast_math", "exec"), mod.__dict__)
    return mod


@pytest.mark.parametrize("scheme", [DEFAULT_SCHEME, "if-euler"])
def test_bench_fastmath_cost(benchmark, floor, scheme, monkeypatch):
    """The cost of IEEE kernels: one step (as test_bench_step_flowing) with the former
    fast-math subset, compiled here, against the kernels as they are, in the same run."""
    if benchmark.disabled:
        pytest.skip("compiling the fast-math copy takes ~10 s: only under `make bench`")
    import numerics.avalanche.simulator as S

    p = _params()
    s = _flowing_state(p)
    ieee = _run_step(Simulator(p, scheme), s)
    monkeypatch.setattr(S, "K", _fast_math_kernels())
    fast = _run_step(Simulator(p, scheme), s)
    benchmark(fast)
    _record(benchmark, f"fast-math {scheme}", floor)
    t_ieee = min(_timed(ieee) for _ in range(benchmark.stats.stats.rounds))
    ratio = t_ieee / _RESULTS[f"fast-math {scheme}"]
    benchmark.extra_info.update({"ieee_seconds_per_step": t_ieee, "ieee_over_fast_math": ratio})
    print(f"{scheme}: IEEE {t_ieee * 1e3:.3f} ms per step, {ratio:.3f} x the fast-math step")


def _timed(f) -> float:
    import time

    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def _warm(scheme: str) -> float:
    """Seconds to load (or compile) the kernels of ``scheme`` (Simulator's warm_up)."""
    import time

    t0 = time.perf_counter()
    warm_up((scheme,))
    return time.perf_counter() - t0


def test_bench_point_a_full_run(benchmark, floor, tmp_path):
    """The user's command ``avalanches simulate A --t-end 250`` (1200 x 600, default scheme,
    snapshots written), once, in this process; its wall time excludes the kernels' loading,
    reported apart. Only under `make bench`."""
    if benchmark.disabled:
        pytest.skip("the whole point-A run (a minute) runs only under `make bench`")
    from avalanches import simulate

    load_s = _warm(DEFAULT_SCHEME)
    args = ["A", "--t-end", str(T_END), "--no-progress", "--out", str(tmp_path / "A.npz")]
    summary = benchmark.pedantic(simulate.run, args=(simulate.build_parser().parse_args(
        ["simulate", *args]),), rounds=1, iterations=1)
    wall = float(benchmark.stats.stats.min)
    _RESULTS["ours whole run"] = wall
    n = summary["n_steps"]
    # the timed command did the whole run: its file holds t = T_END, mass balanced to round-off
    s = aio.load_snapshots(tmp_path / "A.npz")
    assert s.t[-1] == T_END and abs(s.meta["stats"]["mass_h_balance_rel"]) < 1e-13
    benchmark.extra_info.update({"scheme": DEFAULT_SCHEME, "n_steps": n, "run_wall_s":
                                 summary["wall_s"], "command_wall_s": wall,
                                 "kernel_load_s": load_s, "seconds_per_step": wall / n,
                                 "ratio_to_floor": wall / n / floor,
                                 "n_rejected": summary["n_rejected"]})
    print(f"\npoint A to t = {T_END:g} ({DEFAULT_SCHEME}): {wall:.2f} s for the command "
          f"({summary['wall_s']:.2f} s in the run loop), {n} steps ({wall / n * 1e3:.3f} ms "
          f"per step, {wall / n / floor:.1f} x the floor), {summary['n_rejected']} rejected; "
          f"kernels loaded in {load_s:.1f} s")


def test_bench_pypde_full_run(benchmark, floor):
    """py-pde's fixed-step Euler (numerics.avalanche.pypde_peer) over the same run: point A,
    1200 x 600, t = 0 .. 250 from the same initial state, at its stability limit; setup
    (compilation) excluded and reported. Compared with the whole run above (same process).
    Only under `make bench`."""
    if benchmark.disabled:
        pytest.skip("the py-pde whole run (minutes) runs only under `make bench`")
    pytest.importorskip("pde", reason="py-pde (the benchmark peer) is not installed")
    from numerics.avalanche.pypde_peer import PyPdeRunner, stable_dt

    p = _params()
    dt = stable_dt(p, T_END)
    n = round(T_END / dt)
    runner = PyPdeRunner.build(p, initial_state(p), dt)
    benchmark.pedantic(runner.advance, args=(n,), rounds=1, iterations=1)
    assert np.all(np.isfinite(runner.fields.data)) and runner.t == pytest.approx(T_END)
    wall = float(benchmark.stats.stats.min)
    benchmark.extra_info.update({"dt": dt, "n_steps": n, "setup_seconds": runner.setup_seconds,
                                 "seconds_per_step": wall / n})
    msg = (f"\npy-pde Euler to t = {T_END:g}: {wall:.1f} s, {n} steps of dt = {dt:.5g} "
           f"({wall / n * 1e3:.2f} ms per step), setup {runner.setup_seconds:.1f} s")
    if "ours whole run" in _RESULTS:
        ratio = wall / _RESULTS["ours whole run"]
        benchmark.extra_info["speedup of ours (whole run)"] = ratio
        msg += f"; ours ({DEFAULT_SCHEME}) is {ratio:.1f} x faster"
    print(msg)
