"""Parallel tasks (verification.studies.pool), the claims as tasks (verification.registry run
with workers) and ``avalanches reproduce`` on a small subset: the same entries and files as
the sequential path, subtasks of a task on the same cluster, shared keys computed once."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from verification import registry
from verification.studies import pool

CHEAP = ["stress-limits", "phase-stability", "chute-statics"]


def _square(x: int) -> int:
    return x * x


def _nested(n: int) -> tuple[bool, list[int]]:
    """A task that maps subtasks on its own cluster (and reports that it ran in one)."""
    return pool.in_task(), pool.map_tasks(_square, range(n))


def _log_pid(path: str) -> int:
    with open(path, "a") as f:
        f.write(f"{os.getpid()}\n")
    return 1


def _log_item(item: tuple[str, int, str]) -> str:
    import time

    name, _, path = item
    time.sleep(0.3)  # the later items are sent (and wait) while this one runs
    with open(path, "a") as f:
        f.write(name + "\n")
    return name


def _ranked(path: str) -> list[str]:
    # the first two go to the worker as they come (a group's first 2 x threads tasks), the
    # rest wait in the scheduler's queue
    items = [(name, 0, path) for name in ("a", "b", "c")] + [("low", 1, path), ("high", 9, path)]
    return pool.map_tasks(_log_item, items, rank=lambda x: x[1])


def test_waiting_subtasks_start_highest_rank_first(tmp_path):
    log = tmp_path / "order.txt"
    with pool.client(n_workers=1) as c:
        assert c.submit(_ranked, str(log), pure=False).result() == ["a", "b", "c", "low", "high"]
    order = log.read_text().split()
    assert order.index("high") < order.index("low") < order.index("c")  # FIFO: c, low, high
    with pytest.raises(ValueError, match="rank"):
        pool.map_tasks(_square, [1], rank=lambda x: pool.MAX_RANK + 1)


def test_longer_runs_rank_higher():
    from verification.studies import runs as R
    from verification.studies import specs as S

    ranks = [R.work_rank(S.paper_spec("A", dx)) for dx in S.PAPER_DXS]
    assert ranks == sorted(ranks) and 0 < ranks[0] and ranks[-1] <= pool.MAX_RANK


def test_map_tasks_outside_a_cluster_runs_here():
    assert not pool.in_task()
    assert pool.map_tasks(_square, [3]) == [9]
    assert pool.map_tasks(_square, [1, 2, 3], processes=1) == [1, 4, 9]
    pool.prefetch(lambda: 1 / 0, lambda: 1 / 0)  # outside a task: nothing is called


def test_subtasks_run_on_the_same_cluster_and_shared_keys_once(tmp_path):
    log = tmp_path / "calls.txt"
    with pool.client(n_workers=2) as c:
        inside, squares = c.submit(_nested, 4, pure=False).result()
        assert inside and squares == [0, 1, 4, 9]
        assert len(c.scheduler_info()["workers"]) == 2  # no second cluster was started
        # two callers asking for the same key at once: one computation
        futs = [c.submit(pool.one_thread, _log_pid, str(log), key="shared-key")
                for _ in range(2)]
        assert c.gather(futs) == [1, 1]
    assert len(log.read_text().split()) == 1


def test_claims_as_tasks_equal_the_sequential_run():
    seq = registry.run(CHEAP)
    par = registry.run(CHEAP, workers=2)
    assert [e.id for e in par] == CHEAP
    for a, b in zip(seq, par, strict=True):
        assert (a.verdict, a.error, a.tolerance, a.measured, a.note, a.variant) == \
            (b.verdict, b.error, b.tolerance, b.measured, b.note, b.variant)


def test_reproduce_writes_the_report_and_figures_of_verify_and_figures(tmp_path, capsys):
    from avalanches import reproduce
    from avalanches.cli import main

    out = reproduce.run(tmp_path / "r", 2, only=CHEAP, figures=["geometry", "hc-minus-hs"])
    assert out["wall_s"] >= out["claims_s"] > 0
    got = json.loads((tmp_path / "r" / "claims.json").read_text())
    assert [e["id"] for e in got] == CHEAP
    assert (tmp_path / "r" / "figures" / "fig1-geometry.png").exists()
    assert main(["verify", "--only", *CHEAP, "--report", str(tmp_path / "v"),
                 "--workers", "1"]) == 0
    ref = json.loads((tmp_path / "v" / "claims.json").read_text())
    for a, b in zip(got, ref, strict=True):
        assert (a["verdict"], a["measured"], a["variant"]) == (b["verdict"], b["measured"],
                                                               b["variant"])
    index = (tmp_path / "r" / "index.md").read_text()
    assert "| variant |" in index and "| one |" in index


@pytest.mark.parametrize("bad", ["0", "-1", "two"])
def test_workers_must_be_a_positive_integer(bad, capsys):
    from avalanches.cli import main

    with pytest.raises(SystemExit):
        main(["verify", "--only", "stress-limits", "--workers", bad])
    assert "--workers" in capsys.readouterr().err


def test_every_claim_that_runs_kernels_waits_for_the_warm_up():
    reg = registry.load_all()
    kern = {i for i, c in reg.items() if registry.uses_kernels(c)}
    assert {"avalanche-triangular", "avalanche-type-transition", "ah-reduction"} <= kern
    assert not kern & {"stress-limits", "front-speed", "amplitude-equation"}


def test_worker_environment_keeps_glibc_dynamic_malloc_thresholds():
    """dask's default MALLOC_TRIM_THRESHOLD_ would turn off glibc's dynamic mmap threshold
    (16 million page faults in make reproduce, pool.QUIET)."""
    env = pool.QUIET["distributed.nanny.pre-spawn-environ"]
    assert not any(k.startswith("MALLOC_") for k in env) and env["OMP_NUM_THREADS"] == 1
    assert Path(pool.__file__).exists()


def test_claims_that_share_a_computation_are_one_task():
    tasks = registry._tasks(["stress-limits", "hs-empirical-law", "hs-near-half"])
    assert ("hs-near-half", "hs-empirical-law") in tasks and ("stress-limits",) in tasks
    assert registry._tasks(["hs-empirical-law"]) == [("hs-empirical-law",)]


def test_task_log_writes_one_json_line_per_task(tmp_path, monkeypatch):
    log = tmp_path / "tasks.jsonl"
    monkeypatch.setenv("AVALANCHES_TASK_LOG", str(log))
    assert pool.one_thread(_square, 3) == 9
    with pytest.raises(ZeroDivisionError):
        pool.one_thread(divmod, 1, 0)
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["key"] for r in rows] == ["(no task)"] * 2
    assert "_square" in rows[0]["call"] and rows[0]["stop"] >= rows[0]["start"]
