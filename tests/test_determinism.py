"""Results do not depend on how the kernels were loaded (issue 19).

The same small runs of every numba kernel path -- the A-h model (Eqs. 12-13) with the
pipelined SSPRK kernel (one scheme with the slope taken over a length: the kernels' other
specialization), the single-stage kernel in its Lawson and explicit forms, the step limits;
the depth-resolved model (numerics.depth) in its primary and its other choices, both schemes
-- computed five ways must be bitwise equal:
  1. in this test process (kernels from whatever cache the session found, or compiled);
  2. in a subprocess with an empty NUMBA_CACHE_DIR: every kernel compiled there and written;
  3. in a second subprocess with the cache the first one filled: every kernel loaded;
  4. in a subprocess with another empty cache and another pipeline (NUMBA_OPT=0, no
     vectorizers): the code differs, the values may not;
  5. in a subprocess at another thread count (1, or 2 where this process has 1): the kernels
     partition rows into blocks, with no floating-point reduction across them, so the values
     do not depend on it either -- the parallel `make reproduce` computes runs on one thread
     per worker that a process on every core reads from the run cache.
The subprocesses report numba's cache hits and misses, so that (2) provably compiled and (3)
provably loaded. (1)-(4) run at this process's thread count.

Run as a script (``python tests/test_determinism.py OUT.npz THREADS``) it writes the runs
and the cache statistics to OUT.npz.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
AH_SCHEMES = ("if-ssprk2-s3", "if-ssprk2", "if-euler", "euler")
DEPTH_CASES = {"primary": ("imex-ssp2", {}),
               "euler-normal": ("imex-euler", {"surface": "normal"}),
               "material": ("imex-ssp2", {"frame": "material"}),
               "bed": ("imex-ssp2", {"frame": "bed"})}


def ah_runs() -> dict[str, np.ndarray]:
    """Point A on 32 x 16 cells to t = 2, snapshots at 0.5, 1, 2, per scheme; and the step
    limits of the final state."""
    from numerics.avalanche.params import AvalancheParams
    from numerics.avalanche.simulator import Simulator, initial_state

    p = AvalancheParams.point_A(Lx=16.0, Ly=8.0, nx=32, ny=16, check_band=False)
    out = {}
    for scheme in AH_SCHEMES:
        sim = Simulator(p, scheme)
        if scheme == "if-ssprk2":  # the kernels' other specialization: the slope over 2.5
            sim = Simulator(dataclasses.replace(p, slope_length=2.5), scheme)
        r = sim.run(initial_state(p), 2.0, (0.5, 1.0, 2.0))
        lim = sim.dt_limits(r.final)
        out[f"ah/{scheme}/A"], out[f"ah/{scheme}/h"] = r.A, r.h
        out[f"ah/{scheme}/limits"] = np.array([r.n_steps, lim.reaction_diffusion,
                                               lim.advection, *lim.where_rd, *lim.where_adv])
    return out


def depth_runs() -> dict[str, np.ndarray]:
    """Point A in 1D (32 cells, nz = 8) to t = 2 with frames at 1 and 2, per case."""
    from numerics.avalanche.params import AvalancheParams
    from numerics.depth.layer import DepthOptions
    from numerics.depth.simulator import DepthSimulator, initial_state

    p = AvalancheParams.point_A(Lx=16.0, Ly=4.0, nx=32, ny=4, check_band=False)
    out = {}
    for name, (scheme, kw) in DEPTH_CASES.items():
        o = DepthOptions(nz=8, **kw)
        r = DepthSimulator(p, o, scheme).run(initial_state(p, o), 2.0, 1.0, rho_times=(2.0,))
        out[f"depth/{name}/h"], out[f"depth/{name}/m"] = r.h, r.m
        out[f"depth/{name}/rho"] = r.rho[2.0]
    return out


def cache_stats() -> dict[str, list[int]]:
    """[hits, misses] of numba's on-disk cache, per cached kernel of the two models that was
    called from Python (helpers inlined into a kernel have no entry of their own)."""
    import numba

    from numerics.avalanche import kernels as KA
    from numerics.depth import kernels as KD

    out = {}
    for mod in (KA, KD):
        for name, obj in vars(mod).items():
            if isinstance(obj, numba.core.dispatcher.Dispatcher) and obj._cache.__class__ \
                    .__name__ != "NullCache":
                st = obj.stats
                hm = [sum(st.cache_hits.values()), sum(st.cache_misses.values())]
                if sum(hm):
                    out[f"{mod.__name__}.{name}"] = hm
    return out


def all_runs() -> dict[str, np.ndarray]:
    return {**ah_runs(), **depth_runs()}


def _subprocess(out: Path, threads: int, cache: Path, **env) -> dict[str, list[int]]:
    e = dict(os.environ, NUMBA_CACHE_DIR=str(cache), NUMBA_NUM_THREADS=str(threads),
             PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1", **env)
    r = subprocess.run([sys.executable, __file__, str(out), str(threads)], env=e,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(str(np.load(out)["stats"]))


def _assert_same(mine: dict[str, np.ndarray], path: Path, how: str) -> None:
    theirs = np.load(path)
    assert sorted(k for k in theirs.files if k != "stats") == sorted(mine)
    differ = {k: float(np.max(np.abs(theirs[k] - v))) for k, v in mine.items()
              if not np.array_equal(theirs[k], v)}
    assert not differ, f"{how} differs from this process (max |difference| per run): {differ}"


def test_results_do_not_depend_on_how_the_kernels_were_loaded(tmp_path):
    import numba

    threads = numba.get_num_threads()
    mine = all_runs()
    fresh, opt0 = tmp_path / "cache-fresh", tmp_path / "cache-opt0"
    compiled = _subprocess(tmp_path / "compiled.npz", threads, fresh)
    assert any(fresh.rglob("*.nbi")), "the first subprocess wrote no cache"
    assert len(compiled) >= 10 and all(h == 0 for h, _ in compiled.values()), compiled
    loaded = _subprocess(tmp_path / "loaded.npz", threads, fresh)
    assert len(loaded) >= 10 and all(m == 0 for _, m in loaded.values()), loaded
    _subprocess(tmp_path / "opt0.npz", threads, opt0, NUMBA_OPT="0",
                NUMBA_LOOP_VECTORIZE="0", NUMBA_SLP_VECTORIZE="0")
    _assert_same(mine, tmp_path / "compiled.npz", "a fresh compile (empty cache)")
    _assert_same(mine, tmp_path / "loaded.npz", "a load from the cache")
    _assert_same(mine, tmp_path / "opt0.npz", "a fresh compile at NUMBA_OPT=0")
    other = 1 if threads > 1 else 2
    _subprocess(tmp_path / "threads.npz", other, fresh)
    _assert_same(mine, tmp_path / "threads.npz", f"a run on {other} thread(s)")


def test_no_kernel_asks_for_fast_math():
    """Fast-math flags let LLVM change values (contraction into FMAs, reciprocals) in ways a
    fresh compile and a cache load made differently; every project kernel is IEEE."""
    import numba

    from numerics.avalanche import bandwidth
    from numerics.avalanche import kernels as KA
    from numerics.depth import kernels as KD

    fast = [f"{m.__name__}.{n}" for m in (KA, KD, bandwidth) for n, o in vars(m).items()
            if isinstance(o, numba.core.dispatcher.Dispatcher) and o.targetoptions.get(
                "fastmath")]
    assert not fast, f"kernels with fast-math flags: {fast}"


def test_kernels_call_only_kernels_of_their_own_module():
    """numba's cache key holds a kernel's own bytecode, not its callees': a kernel that calls
    a jitted function of another file would load stale machine code after that file changed."""
    import numba

    from numerics.avalanche import bandwidth
    from numerics.avalanche import kernels as KA
    from numerics.depth import kernels as KD

    foreign = []
    for m in (KA, KD, bandwidth):
        for n, o in vars(m).items():
            if not isinstance(o, numba.core.dispatcher.Dispatcher) or o.__module__ != m.__name__:
                continue
            for g in o.py_func.__code__.co_names:
                v = getattr(m, g, None)
                if isinstance(v, numba.core.dispatcher.Dispatcher) and v.__module__ != m.__name__:
                    foreign.append(f"{m.__name__}.{n} -> {v.__module__}.{g}")
    assert not foreign, foreign


if __name__ == "__main__":
    import numba

    numba.set_num_threads(int(sys.argv[2]))
    runs = all_runs()
    np.savez(sys.argv[1], stats=np.array(json.dumps(cache_stats())), **runs)
