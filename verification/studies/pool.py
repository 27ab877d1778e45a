"""Tasks on dask.distributed: the one way the suite computes in parallel.

:func:`client` gives a dask client: inside a task of a cluster (a claim that ``avalanches
verify`` sent to a worker, a figure), that same cluster through ``worker_client`` -- the waiting
task secedes from its worker's thread pool, so its subtasks fill every worker and no second
cluster starts; else the scheduler at ``scheduler`` (an address), or a new LocalCluster of
single-thread worker processes, one per core. :func:`map_tasks` maps a function over items as
tasks of that client (outside a cluster: in this process when there is one item or one core),
subtasks ahead of tasks not yet started (:data:`SUBTASK_PRIORITY`), so a started claim
finishes before new ones begin. Every task runs with one numba thread; the kernels' results do
not depend on the thread count (tests/test_determinism.py), so a run computed in a task equals
the same run computed in the main process on every core.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any

SUBTASK_PRIORITY = 1000  # above every top-level task's priority (those are <= 100)
#: a local cluster's workers -- without the statistical profiler (a stack sample every 10 ms),
#: with a slower system monitor, and without dask's MALLOC_TRIM_THRESHOLD_ = 64 KiB: setting
#: any malloc threshold turns off glibc's dynamic mmap threshold, so that every temporary above
#: 128 KiB (a diagnostic's 1200 x 600 field) was mapped, faulted in and unmapped again (16
#: million page faults, ~30 s of system time in `make reproduce`); the thread variables as dask's
QUIET = {"distributed.worker.profile.enabled": False,
         "distributed.admin.system-monitor.gil.enabled": False,
         "distributed.admin.system-monitor.interval": "2s",
         "distributed.nanny.pre-spawn-environ": {
             "OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}}


def cores() -> int:
    """The number of cores of this machine (at least 1).

    Returns:
        ``os.cpu_count()``, or 1 where it is unknown.
    """
    return os.cpu_count() or 1


def in_task() -> bool:
    """Whether this code runs inside a task on a dask worker.

    Returns:
        True inside a task running on a dask worker, else False.
    """
    try:
        from distributed import get_worker
    except ImportError:  # pragma: no cover - distributed is a dependency
        return False
    try:
        get_worker()
    except ValueError:
        return False
    return True


@contextmanager
def client(scheduler: str | None = None, n_workers: int | None = None) -> Iterator[Any]:
    """A dask client (see the module docstring); a LocalCluster it started closes on exit.

    Args:
        scheduler: the address of a running scheduler to connect to; None: start a
            LocalCluster (unless already inside a task, where the task's cluster is used).
        n_workers: the single-thread worker processes of a LocalCluster started here
            (default: one per core).

    Yields:
        The ``distributed.Client``.
    """
    from dask.distributed import Client, LocalCluster, worker_client

    if in_task():
        with worker_client() as c:
            yield c
        return
    if scheduler is not None:
        with Client(scheduler) as c:
            yield c
        return
    import dask

    # worker logs below CRITICAL silenced: at shutdown a worker's last heartbeat can meet a
    # closed scheduler and print a traceback that means nothing (task errors still reach
    # the client as exceptions)
    with dask.config.set(QUIET), \
            LocalCluster(n_workers=n_workers or cores(), threads_per_worker=1, processes=True,
                         dashboard_address=None, silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as c:
        yield c


def one_thread(fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` with one numba thread (a task: one worker per core).

    With ``$AVALANCHES_TASK_LOG`` set, a JSON line per task (key, call, pid, start, stop) is
    appended to that file: where the time of a parallel run goes.

    Args:
        fn: the function to call.
        *args: its positional arguments.

    Returns:
        What ``fn(*args)`` returns.
    """
    import numba

    numba.set_num_threads(1)
    log = os.environ.get("AVALANCHES_TASK_LOG")
    if not log:
        return fn(*args)
    import json
    import time

    t0 = time.time()
    try:
        return fn(*args)
    finally:
        _append_line(log, json.dumps({"key": _task_key(), "call": repr((fn, *args))[:300],
                                      "pid": os.getpid(), "start": t0, "stop": time.time()}))


def _task_key() -> str:
    from distributed import get_worker

    try:
        return str(get_worker().get_current_task())
    except ValueError:
        return "(no task)"


def _append_line(path: str, line: str) -> None:
    # one write of a short line in append mode: lines of concurrent workers do not interleave
    with open(path, "a") as f:
        f.write(line + "\n")


def map_tasks(fn: Callable[[Any], Any], items: Iterable[Any], processes: int | None = None,
              key: Callable[[Any], str] | None = None, pure: bool = False,
              rank: Callable[[Any], int] | None = None) -> list[Any]:
    """``[fn(x) for x in items]`` computed as tasks (see the module docstring).

    Args:
        fn: the function of one item.
        items: the items.
        processes: caps the workers of a LocalCluster started here (1: in this process, on
            every numba thread).
        key: ``key(x)`` names a task by its content: tasks of the same key sent by two claims
            at once are one task on the cluster, computed once (e.g. a cached run both need).
        pure: without ``key``, the same by dask's own token of ``(fn, x)``.
        rank: ``rank(x)`` (0 .. :data:`MAX_RANK`, e.g. a log of the expected work) orders the
            subtasks waiting in the scheduler's queue, highest first, so that the long ones
            start early (dask queues a task group's tasks beyond twice the cluster's threads;
            the first ones go to the workers as they come).

    Returns:
        The list of results, in the order of ``items``.

    Raises:
        ValueError: a rank outside ``[0, MAX_RANK]``.
    """
    items = list(items)
    priorities = [_priority(rank, x) for x in items]
    n = min(processes or cores(), len(items))
    if not in_task() and n < 2:
        return [fn(x) for x in items]
    with client(n_workers=n) as c:
        futures = [c.submit(one_thread, fn, x, priority=p,
                            **({"key": f"{fn.__name__}-{key(x)}"} if key else {"pure": pure}))
                   for x, p in zip(items, priorities, strict=True)]
        return c.gather(futures)


MAX_RANK = 1000  # subtasks keep priorities in [SUBTASK_PRIORITY, WARM_UP_PRIORITY)


def _priority(rank: Callable[[Any], int] | None, x: Any) -> int:
    r = 0 if rank is None else rank(x)
    if not 0 <= r <= MAX_RANK:
        raise ValueError(f"a task's rank must lie in [0, {MAX_RANK}], got {r}")
    return SUBTASK_PRIORITY + r


def _call(fn: Callable[[], Any]) -> None:
    fn()


def prefetch(*fns: Callable[[], Any]) -> None:
    """Inside a task of a cluster: the calls ``fn()`` as concurrent subtasks, results dropped.

    Each call computes and caches on disk what a claim will read (its runs); the caller then
    reads them from the cache. Outside a cluster: nothing (the caller computes them in order).
    A long claim's independent parts so fill every worker at once instead of one phase after
    another.

    Args:
        *fns: the calls, functions of no argument.
    """
    if in_task() and len(fns) > 1:
        map_tasks(_call, fns, pure=True)  # the same call from two claims: one task


WARM_UP_PRIORITY = 10_000  # before anything else


def warm_up() -> str:
    """Compile (or load from numba's cache) the kernels by a short run of each.

    The kernels are those of the A-h model (every scheme, and the default scheme with the
    slope over a length: the kernels' second specialization) and of the depth-resolved model.

    Returns:
        The string ``"warm"``.
    """
    from numerics.avalanche.schemes import DEFAULT_SCHEME, SCHEMES
    from numerics.avalanche.simulator import warm_up as warm_ah
    from numerics.depth.simulator import warm_up as warm_depth

    warm_ah(SCHEMES)
    warm_ah((DEFAULT_SCHEME,), length_slope=True)
    warm_depth()
    return "warm"


def submit_warm_up(c: Any) -> Any:
    """:func:`warm_up` as the first task of a client.

    Tasks that need the kernels wait for it, so they are compiled once while other work runs
    beside.

    Args:
        c: the dask client.

    Returns:
        The task's future.
    """
    return c.submit(one_thread, warm_up, key="warm-up-kernels", priority=WARM_UP_PRIORITY)


__all__ = ["MAX_RANK", "SUBTASK_PRIORITY", "WARM_UP_PRIORITY", "client", "cores", "in_task",
           "map_tasks", "one_thread", "prefetch", "submit_warm_up", "warm_up"]
