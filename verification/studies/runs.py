"""Cached A-h avalanche runs (Eqs. 12-13) with diagnostics along the way.

A :class:`RunSpec` names a run: the parameters (:class:`numerics.avalanche.AvalancheParams`,
trigger included), the scheme, the end time, the times at which full fields are kept and the
interval of the diagnostics. :func:`run` integrates it once and stores it on disk; any later
call with the same spec, from a claim check or a figure, loads it as a :class:`CachedRun`.
:func:`run_all` computes the missing runs of a list as parallel tasks.

The cache key hashes the spec and :func:`simulator_version`, the code of the simulator, its
kernels, the diagnostics and this module, so a change of any of them recomputes and a change
elsewhere reuses. The diagnostics (:func:`diagnose`), the cache files and the checkpoints are
described in the docs page "The cached A-h runs" (docs/howto/studies/runs.md).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import diagnostics as dg
from numerics.avalanche import io as aio
from numerics.avalanche import trackers as T
from numerics.avalanche.schemes import DEFAULT_SCHEME, SCHEMES
from numerics.avalanche.simulator import Simulator, initial_state
from numerics.support import source_digest

from ..version import code_version
from . import pool

__all__ = ["A_TOL", "FORMAT", "simulator_version", "cache_dir", "RunSpec", "CachedRun",
           "grid_of", "trigger_xy", "diagnose", "run", "load", "work_rank", "run_all"]

A_TOL = 0.02
FORMAT = "avalanches-cached-run/1"
# params.py also holds the Eq. 12 coefficients and the kernels' constants; classify.py is not
# here: a cached run stores diagnostics (diagnostics.summary), the claims classify on reading
_SOURCES = ("numerics/avalanche/params.py", "numerics/avalanche/schemes.py",
            "numerics/avalanche/simulator.py",
            "numerics/avalanche/kernels.py", "numerics/avalanche/trackers.py",
            "numerics/avalanche/io.py", "numerics/avalanche/diagnostics.py",
            "verification/studies/runs.py")
_ROOT = Path(__file__).resolve().parents[2]


@lru_cache(maxsize=1)
def simulator_version() -> str:
    """Hash of the source files a cached run depends on, read once per process.

    The code this process imported is the code that runs, so the hash is not read again.

    Returns:
        16 hex digits (:func:`numerics.support.source_digest` of the simulator's sources).
    """
    return source_digest(_ROOT, _SOURCES)


def cache_dir() -> Path:
    """The folder of the run cache.

    Returns:
        ``$AVALANCHES_CACHE`` if set, else ``<project>/.cache/avalanche-runs``.
    """
    env = os.environ.get("AVALANCHES_CACHE")
    return Path(env) if env else _ROOT / ".cache" / "avalanche-runs"


@dataclass(frozen=True)
class RunSpec:
    """A named run: parameters, scheme, end time, kept-field times, diagnostic interval.

    Attributes:
        name: the run's name (letters, digits, ``-``, ``_``, ``.``), the start of its file name.
        params: the model parameters, grid and trigger included.
        t_end: the end time, finite and > 0.
        field_times: the times in [0, ``t_end``] at which the fields A, h are kept.
        diag_every: the interval of the diagnostic rows, in (0, ``t_end``].
        scheme: the time stepper, one of :data:`numerics.avalanche.schemes.SCHEMES`.

    Raises:
        ValueError: on any of the conditions above.
    """

    name: str
    params: av.AvalancheParams
    t_end: float
    field_times: tuple[float, ...] = ()
    diag_every: float = 10.0
    scheme: str = DEFAULT_SCHEME

    def __post_init__(self) -> None:
        if not (self.t_end > 0 and math.isfinite(self.t_end)):
            raise ValueError(f"t_end must be finite and > 0, got {self.t_end}")
        if not (0 < self.diag_every <= self.t_end):
            raise ValueError(f"diag_every must lie in (0, t_end], got {self.diag_every}")
        bad = [t for t in self.field_times if not 0 <= t <= self.t_end]
        if bad:
            raise ValueError(f"field_times {bad} lie outside [0, t_end = {self.t_end}]")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if not self.name.replace("-", "").replace("_", "").replace(".", "").isalnum():
            raise ValueError(f"name must be alphanumeric with - _ or ., got {self.name!r}")

    def times(self) -> list[float]:
        """The times of the diagnostic rows.

        Returns:
            0, ``diag_every``, ..., ``t_end`` and the field times, sorted.
        """
        n = int(math.floor(self.t_end / self.diag_every + 1e-9))
        ts = {round(k * self.diag_every, 12) for k in range(n + 1)} | {float(self.t_end)}
        return sorted(ts | {float(t) for t in self.field_times})

    def as_dict(self) -> dict:
        """The spec as JSON-ready data.

        Returns:
            The fields, the parameters as :meth:`numerics.avalanche.AvalancheParams.as_dict`.
        """
        return {"name": self.name, "params": self.params.as_dict(), "t_end": self.t_end,
                "field_times": list(self.field_times), "diag_every": self.diag_every,
                "scheme": self.scheme}

    def key(self) -> str:
        """The cache key of the run.

        Returns:
            16 hex digits of SHA-256 over the spec and :func:`simulator_version`.
        """
        blob = json.dumps({**self.as_dict(), "simulator": simulator_version()}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def path(self) -> Path:
        """The run's cache file.

        Returns:
            ``<cache_dir>/<name>-<key>.npz``.
        """
        return cache_dir() / f"{self.name}-{self.key()}.npz"


@dataclass
class CachedRun:
    """A finished run: diagnostic rows (``column(name)`` over ``times``) and kept fields.

    Attributes:
        spec: the run's spec.
        rows: the diagnostic rows of :func:`diagnose`, one per time of :meth:`RunSpec.times`.
        fields: the kept fields A, h at ``spec.field_times``.
        stats: the run's statistics (steps, wall time, rejected steps, mass budget).
        from_cache: whether the run was read from the cache rather than computed by this call.
    """

    spec: RunSpec
    rows: list[dict]
    fields: aio.Snapshots
    stats: dict
    from_cache: bool = False

    @property
    def times(self) -> np.ndarray:
        """The times of the diagnostic rows."""
        return self.column("t")

    def column(self, name: str) -> np.ndarray:
        """One diagnostic over time.

        Args:
            name: the diagnostic, a key of the rows (e.g. ``"upper_edge"``).

        Returns:
            A float array over :attr:`times`, NaN where the row holds None.
        """
        return np.array([np.nan if r.get(name) is None else r[name] for r in self.rows],
                        dtype=float)

    def field(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The fields kept at one time.

        Args:
            t: one of ``spec.field_times``.

        Returns:
            (A, h), each of shape (ny, nx).

        Raises:
            KeyError: no fields are kept at ``t``.
        """
        k = np.flatnonzero(np.isclose(self.fields.t, t, rtol=0, atol=1e-9))
        if k.size == 0:
            raise KeyError(f"no fields kept at t = {t}; kept: {list(self.fields.t)}")
        return self.fields.A[k[0]], self.fields.h[k[0]]

    def grid(self) -> dg.FieldGrid:
        """The run's grid.

        Returns:
            :func:`grid_of` of the run's parameters.
        """
        return grid_of(self.spec.params)


def grid_of(p: av.AvalancheParams) -> dg.FieldGrid:
    """The simulator's cell-centred grid as a diagnostics grid (periodic in y).

    Args:
        p: the run's parameters.

    Returns:
        A :class:`numerics.avalanche.diagnostics.FieldGrid`.
    """
    return dg.FieldGrid.cell_centred(p.Lx, p.Ly, p.nx, p.ny, periodic_y=True)


def trigger_xy(p: av.AvalancheParams) -> tuple[float, float]:
    """The centre of the trigger.

    Args:
        p: the run's parameters.

    Returns:
        (x, y) of the trigger's centre in domain units.
    """
    return p.trigger.x0_frac * p.Lx, p.trigger.y0_frac * p.Ly


def diagnose(state: av.State, p: av.AvalancheParams, a_tol: float = A_TOL) -> dict:
    """Diagnostics of one state as JSON-ready numbers.

    A max and integral, the active set A > ``a_tol`` (area, upper and lower edges, y extent),
    the trace (area, widest column, opening angle), the front, the secondary avalanches, the
    moving fraction and the islands at rest (docs page "The cached A-h runs").

    Args:
        state: the state (t, A, h).
        p: the run's parameters.
        a_tol: the threshold of the active set.

    Returns:
        One row: diagnostic name -> number (None where it is undefined, e.g. no active cell).
    """
    grid = grid_of(p)
    A, h = state.A, state.h
    cell = p.dx * p.dy
    active = A > a_tol
    row: dict = {"t": float(state.t), "A_max": float(A.max()),
                 "A_integral": float(A.sum()) * cell,
                 "active_area": float(np.count_nonzero(active)) * cell,
                 "h_min": float(h.min()), "h_max": float(h.max())}
    if not active.any():
        row.update(upper_edge=None, lower_edge=None, y_extent=None, moving_fraction=None,
                   trace_active_fraction=None, n_islands=0, island_area=0.0)
        row.update({k: None for k in ("trace_area", "trace_width", "psi_deg", "psi_se_deg",
                                      "psi_curvature_deg", "front_thickness", "front_x",
                                      "front_y", "n_components", "n_secondary")})
        return row
    s = dg.summary(h, A, p.h0, grid, trigger_xy(p), a_tol)
    tr = dg.trace(h, p.h0, grid)
    zone = np.count_nonzero(active | tr.mask) * cell
    ext = dg.avalanche_extent(A, grid, a_tol)
    width = float(tr.mask.sum(axis=0).max()) * p.dy if tr.mask.any() else 0.0
    isl = dg.static_islands(A, grid, a_tol)
    row["n_islands"], row["island_area"] = isl.n, float(sum(isl.areas))
    n_trace = int(np.count_nonzero(tr.mask))
    row["trace_active_fraction"] = (float(np.count_nonzero(active & tr.mask)) / n_trace
                                    if n_trace else None)
    row.update(upper_edge=s["upper_edge"], lower_edge=s["lower_edge"],
               y_extent=float(ext.y_max - ext.y_min), moving_fraction=row["active_area"] / zone,
               trace_area=s["trace_area"], trace_width=width, psi_deg=s["psi_deg"],
               psi_se_deg=s["psi_se_deg"], psi_curvature_deg=s["psi_curvature_deg"],
               front_thickness=s["front_thickness"], front_x=s["front_x"],
               front_y=s["front_y"], n_components=s["n_components"],
               n_secondary=s["n_secondary"])
    return row


# --------------------------------------------------------------------------- run / cache
def run(spec: RunSpec, progress: bool | None = None, refresh: bool = False,
        checkpoint_seconds: float = 30.0) -> CachedRun:
    """The run of ``spec``: loaded from the cache, or computed (resuming a checkpoint) and stored.

    Args:
        spec: the run.
        progress: show a progress bar; None shows one for runs of more than 10^5 cells.
        refresh: compute the run even if it is in the cache.
        checkpoint_seconds: wall time between checkpoints of a computed run.

    Returns:
        The :class:`CachedRun`.
    """
    path = spec.path()
    if path.exists() and not refresh:
        return load(path, spec)
    p = spec.params
    if progress is None:
        progress = p.nx * p.ny > 100_000
    sim = Simulator(p, spec.scheme)
    state0 = initial_state(p)
    ckpt = path.with_suffix(".ckpt.npz")
    diag = T.DiagnosticsTracker(lambda s: diagnose(s, p), spec.times(), name="diagnose")
    kept = T.SnapshotTracker(sorted(set(spec.field_times)), name="fields")
    res = sim.run(state0, spec.t_end, trackers=[
        diag, kept, T.ProgressTracker(spec.name, enabled=progress),
        aio.CheckpointTracker(ckpt, every_seconds=checkpoint_seconds,
                              identity={"cache_key": spec.key()}, at_end=False)])
    mass0, mass = sim.mass(state0), sim.mass(res.final)
    stats = {"n_steps": res.n_steps, "wall_s": res.wall_s, "n_rejected": res.n_rejected,
             "mass0": mass0, "outflow": res.outflow, "mass": mass,
             "mass_budget_error": abs(mass + res.outflow - mass0) / mass0}
    _write(path, spec, res.final, diag.rows, kept, stats)
    ckpt.unlink(missing_ok=True)
    return load(path, spec, from_cache=False)


def _write(path: Path, spec: RunSpec, state: av.State, rows: list, kept: T.SnapshotTracker,
           stats: dict) -> None:
    p = spec.params
    meta = aio.run_metadata(p.as_dict(), code_version(), format=FORMAT, spec=spec.as_dict(),
                            key=spec.key(), simulator_version=simulator_version(), rows=rows,
                            stats=stats, final=True, t_state=state.t)
    aio.write_npz(path, meta, t=kept.t, A=kept.A.reshape(-1, p.ny, p.nx),
                  h=kept.h.reshape(-1, p.ny, p.nx))


def load(path: Path, spec: RunSpec, from_cache: bool = True) -> CachedRun:
    """Read a cached run.

    Args:
        path: the cache file (:meth:`RunSpec.path`).
        spec: the spec the file must hold.
        from_cache: the flag the result carries.

    Returns:
        The :class:`CachedRun`.

    Raises:
        ValueError: the file holds another run (its key is not ``spec``'s).
    """
    meta, arr = aio.read_npz(path, FORMAT)
    if meta["key"] != spec.key():
        raise ValueError(f"{path} holds run {meta['key']}, not {spec.key()}")
    snaps = aio.Snapshots(arr["t"], arr["A"], arr["h"], meta)
    return CachedRun(spec, meta["rows"], snaps, meta["stats"], from_cache)


def _compute(spec: RunSpec) -> str:
    """A task of :func:`run_all`: the run computed and cached; only its name travels back."""
    run(spec, progress=False)
    return spec.name


def work_rank(spec: RunSpec) -> int:
    """The rank of a run's expected work, for starting the longest waiting runs first.

    The work is cells x steps ~ nx ny t_end / dx^2 (the diffusive step limit); longest first,
    so that a long run sent late does not end last.

    Args:
        spec: the run.

    Returns:
        8 log2 of the expected work, at least 0.
    """
    p = spec.params
    return max(0, round(8 * math.log2(p.nx * p.ny * spec.t_end / p.dx**2)))


def run_all(specs: list[RunSpec], processes: int | None = None) -> list[CachedRun]:
    """Every spec's run, the missing ones computed as parallel tasks, then all loaded.

    The tasks take one core each (:func:`verification.studies.pool.map_tasks`).

    Args:
        specs: the runs.
        processes: caps a local cluster's workers; 1: here, one at a time on every core.

    Returns:
        The :class:`CachedRun` of each spec, in order.
    """
    todo = list({s.path(): s for s in specs if not s.path().exists()}.values())
    pool.map_tasks(_compute, todo, processes, key=RunSpec.key, rank=work_rank)
    return [run(s, progress=False) for s in specs]
