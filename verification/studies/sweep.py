"""Parameter sweeps of the A-h model (Eqs. 12-13) on dask.distributed, as xarray datasets.

A :class:`SweepSpec` is a grid over any of :data:`AXES` (delta0, h0, alpha, beta, the trigger's
amplitude a0 and width, the spacing dx, the domain Lx, Ly) around base values (point A's
alpha, beta, delta0, h0; the 400 x 200 domain at dx = 1, t = 0 .. 250, diagnostics every 10,
the default trigger and scheme). Each point is one cached run (:mod:`verification.studies.runs`)
and its measurement (:func:`measure_point`, from :func:`verification.studies.specs.measure`):

  type               none / triangular / uphill / ... (int8 codes, CF flag_values/meanings)
  psi_deg, psi_se_deg  opening angle of the trace and its standard error at the end
  psi_travel_deg     psi when the front has run TRAVEL = 200 downhill of the trigger
  front_speed        downhill (lower) edge speed, least squares over the second half of the
                     time before the front reaches the outflow
  uphill_edge_speed  upper edge speed over the second half (negative: moving uphill)
  h_min              minimum of h at the end (the trace)
  max_thickening     largest front thickness max h - h0 over the run
  n_secondary        largest number of secondary avalanches seen
  active_fraction    area of A > A_TOL over the domain's area at the end (1: all in motion)
  h_s, h_c           the bistable band of delta0 (theory)

Engine. Every point whose result is not on disk becomes a task on a dask.distributed cluster:
by default a LocalCluster on this machine with one worker process per core and one thread
per worker (each run then uses one numba thread); ``scheduler="tcp://host:port"`` sends the
same tasks to an existing cluster (``dask scheduler`` on one machine, ``dask worker ADDRESS``
on every other one with the package installed). Results come back to the caller, which
writes each point's measurement, as soon as it arrives, atomically to
``<cache>/sweep-points/<run name>-<key>.json``; the key hashes the run's own key (parameters,
scheme, simulator source), the measurement's source files and criteria, so a killed sweep
resumes with the missing points, a repeated one computes nothing, and two sweeps that share a
point share its result. Workers on other machines keep their runs in their own cache.

Dataset (:func:`to_dataset`): dims are the swept axes (coordinates their values), one variable
per measured quantity, attributes the code version, the base parameters, the criteria and
the sweep's name; :func:`save_dataset` writes zarr (``.zarr``, a folder, zarr format 2 with
consolidated metadata: ``xr.open_zarr(path)`` reads it) or netCDF (``.nc``, scipy engine)
atomically.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from numerics import avalanche as av
from numerics.avalanche.classify import AvalancheType
from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.support import atomic_target, atomic_write_json, count_bar, source_digest
from numerics.support.jsonio import loads

from ..version import code_version
from . import pool
from . import runs as R

AXES = ("delta0", "h0", "alpha", "beta", "a0", "width", "dx", "Lx", "Ly")
#: the base of every sweep (an axis overrides its entry)
BASE = {"alpha": 0.15, "beta": 0.25, "delta0": 1.2, "h0": 3.0, "a0": 1.0, "width": 5.0,
        "dx": 1.0, "Lx": 400.0, "Ly": 200.0, "t_end": 250.0, "diag_every": 10.0,
        "scheme": DEFAULT_SCHEME}
VARIABLES = ("type", "psi_deg", "psi_se_deg", "psi_travel_deg", "front_speed",
             "uphill_edge_speed", "h_min", "max_thickening", "n_secondary", "active_fraction",
             "h_s", "h_c")
TYPES = tuple(t.value for t in AvalancheType)
FORMAT = "avalanches-sweep-point/1"
# what a point's measurement depends on besides its run (hashed into the result key)
_MEASURE_SOURCES = ("verification/studies/specs.py", "numerics/avalanche/classify.py",
                    "verification/studies/sweep.py")
_ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class SweepSpec:
    """A named grid: ``axes`` maps axis names (:data:`AXES`) to their values (in order, the
    dataset's dims); ``base`` overrides entries of :data:`BASE` for every point."""

    name: str
    axes: Mapping[str, Sequence[float]]
    base: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        bad = [a for a in self.axes if a not in AXES]
        if bad:
            raise ValueError(f"unknown sweep axes {bad}; valid: {AXES}")
        unknown = [k for k in self.base if k not in BASE]
        if unknown:
            raise ValueError(f"unknown base entries {unknown}; valid: {tuple(BASE)}")
        for a, v in self.axes.items():
            if len(v) == 0 or len(set(v)) != len(v):
                raise ValueError(f"axis {a!r} needs distinct values, got {list(v)}")

    @property
    def settings(self) -> dict[str, Any]:
        return {**BASE, **dict(self.base)}

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    def points(self) -> list[dict[str, float]]:
        """Every point of the grid (C order of the axes) as {axis: value}."""
        names = list(self.axes)
        return [dict(zip(names, vals, strict=True))
                for vals in itertools.product(*(self.axes[a] for a in names))]

    def run_spec(self, point: Mapping[str, float]) -> R.RunSpec:
        """The cached run of one point."""
        s = {**self.settings, **point}
        nx, ny = int(round(s["Lx"] / s["dx"])), int(round(s["Ly"] / s["dx"]))
        trig = av.TriggerSpec(a0=float(s["a0"]), width=float(s["width"]))
        p = av.AvalancheParams(alpha=float(s["alpha"]), beta=float(s["beta"]),
                               delta0=float(s["delta0"]), h0=float(s["h0"]), Lx=float(s["Lx"]),
                               Ly=float(s["Ly"]), nx=nx, ny=ny, trigger=trig, check_band=False)
        name = "sw-" + "-".join(f"{k}{float(point[k]):g}" for k in self.axes)
        return R.RunSpec(name, p, float(s["t_end"]), (), float(s["diag_every"]),
                         scheme=str(s["scheme"]))


def _measure_version() -> str:
    return source_digest(_ROOT, _MEASURE_SOURCES)


def criteria() -> dict[str, Any]:
    """The measurement's criteria (part of each result's key and of the dataset's attrs)."""
    from . import specs as S

    return {"A_TOL": R.A_TOL, "TRAVEL": S.TRAVEL, "OUTFLOW_MARGIN": S.OUTFLOW_MARGIN,
            "uphill margin": "measured spreading of the trigger below h_s (specs.margin_of)",
            "STRAIGHT_HALVES": S.STRAIGHT_HALVES}


def result_key(spec: R.RunSpec) -> str:
    blob = json.dumps({"run": spec.key(), "measure": _measure_version(),
                       "criteria": criteria(), "format": FORMAT}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def result_path(spec: R.RunSpec) -> Path:
    return R.cache_dir() / "sweep-points" / f"{spec.name}-{result_key(spec)}.json"


def measure_point(spec: R.RunSpec) -> dict[str, Any]:
    """Run (cached) and measure one point: the :data:`VARIABLES` as JSON-ready numbers."""
    from . import specs as S

    run, p = R.run(spec, progress=False), spec.params
    m = S.measure(run)
    h_s, h_c = av.bistable_band(float(spec.params.delta0))
    return {"type": m["kind"], "reason": m["reason"], "psi_deg": m["psi_deg"],
            "psi_se_deg": m["psi_se_deg"], "psi_travel_deg": m["psi_travel_deg"],
            "front_speed": m["lower_speed_late"], "uphill_edge_speed": m["upper_speed_late"],
            "h_min": m["h_min"], "max_thickening": m["front_thickness_max"],
            "n_secondary": m["max_secondary"],
            "active_fraction": run.rows[-1]["active_area"] / (p.Lx * p.Ly),
            "h_s": h_s, "h_c": h_c,
            "n_steps": m["n_steps"], "wall_s": m["wall_s"]}


def _task(spec: R.RunSpec) -> tuple[str, dict[str, Any]]:
    """What a worker does for one point (one numba thread: one worker per core)."""
    return pool.one_thread(lambda: (spec.name, measure_point(spec)))


@dataclass
class SweepResult:
    """A finished sweep: its spec, every point's measurement (grid order) and how many
    points this call computed (0: all came from the cache)."""

    spec: SweepSpec
    results: list[dict[str, Any]]
    computed: int

    def dataset(self):
        return to_dataset(self.spec, self.results)


def run_sweep(spec: SweepSpec, scheduler: str | None = None, n_workers: int | None = None,
              progress: bool | None = None,
              on_result: Callable[[str, dict], None] | None = None) -> SweepResult:
    """Every point of ``spec``: cached results read, missing ones computed on the cluster
    (module docstring) and written as they arrive; ``on_result(name, result)`` after each
    written one. Raises RuntimeError naming the point if a task fails (the others that
    finished are kept). From a script, call it under ``if __name__ == "__main__":``: the
    local cluster's worker processes start by importing the main module (else dask reports
    "Nanny failed to start")."""
    specs = [spec.run_spec(pt) for pt in spec.points()]
    computed = _compute(specs, spec.name, scheduler, n_workers, progress, on_result)
    return SweepResult(spec, [_load(s) for s in specs], computed)


def run_points(spec: SweepSpec, points: Sequence[Mapping[str, float]],
               base: Mapping[str, Any] | None = None, **options: Any) -> list[dict[str, Any]]:
    """The results of arbitrary ``points`` (each {axis: value} over ``spec``'s axes) of
    ``spec`` with ``base`` overriding its settings (e.g. a finer dx for spot checks), in
    order; computed like :func:`run_sweep` (``options``: scheduler, n_workers, progress)."""
    sub = SweepSpec(spec.name, spec.axes, {**dict(spec.base), **dict(base or {})})
    specs = [sub.run_spec(pt) for pt in points]
    _compute(specs, f"{spec.name} points", options.get("scheduler"), options.get("n_workers"),
             options.get("progress", False), None)
    return [_load(s) for s in specs]


def cached_fraction(spec: SweepSpec) -> float:
    """The fraction of ``spec``'s points whose result is on disk (1.0: nothing to compute)."""
    specs = [spec.run_spec(pt) for pt in spec.points()]
    return sum(result_path(s).exists() for s in specs) / len(specs)


def _compute(specs: list[R.RunSpec], desc: str, scheduler: str | None, n_workers: int | None,
             progress: bool | None, on_result: Callable[[str, dict], None] | None) -> int:
    """Compute and write the results of ``specs`` that are not on disk; how many."""
    todo = list({result_path(s): s for s in specs if not result_path(s).exists()}.values())
    if not todo:
        return 0
    from dask.distributed import as_completed

    by_name = {s.name: s for s in todo}
    computed = 0
    with pool.client(scheduler, n_workers) as client, count_bar(
            len(specs), desc=desc, enabled=progress) as bar:
        bar.update(len(specs) - len(todo))
        futures = [client.submit(_task, s, key=f"{s.name}-{result_key(s)}", pure=False,
                                 priority=pool.SUBTASK_PRIORITY) for s in todo]
        for fut in as_completed(futures):
            if fut.status == "error":
                name = fut.key.rsplit("-", 1)[0]
                raise RuntimeError(f"sweep {desc}: point {name} failed: {fut.exception()!r}")
            name, res = fut.result()
            atomic_write_json(result_path(by_name[name]),
                              {"format": FORMAT, "name": name, "result": res,
                               "code_version": code_version()})
            computed += 1
            bar.update(1)
            if on_result is not None:
                on_result(name, res)
    return computed


def _load(spec: R.RunSpec) -> dict[str, Any]:
    d = loads(result_path(spec).read_text())
    if d.get("format") != FORMAT or d.get("name") != spec.name:
        raise ValueError(f"{result_path(spec)} is not the sweep result of {spec.name}")
    return d["result"]


def to_dataset(spec: SweepSpec, results: Sequence[Mapping[str, Any]]):
    """The xarray Dataset of a sweep (module docstring); ``results`` in grid order."""
    import xarray as xr

    if len(results) != math.prod(spec.shape):
        raise ValueError(f"{len(results)} results for a grid of shape {spec.shape}")
    dims = tuple(spec.axes)
    data = {}
    for var in VARIABLES:
        if var == "type":
            codes = np.array([TYPES.index(r["type"]) for r in results], dtype=np.int8)
            data[var] = (dims, codes.reshape(spec.shape), {
                "flag_values": np.arange(len(TYPES), dtype=np.int8),
                "flag_meanings": " ".join(TYPES), "long_name": "avalanche type"})
        else:
            vals = np.array([np.nan if r[var] is None else r[var] for r in results], float)
            data[var] = (dims, vals.reshape(spec.shape))
    coords = {a: np.asarray(v, dtype=float) for a, v in spec.axes.items()}
    attrs = {"title": f"A-h avalanche sweep {spec.name}", "sweep": spec.name,
             "code_version": code_version(), "base": json.dumps(spec.settings, sort_keys=True),
             "criteria": json.dumps(criteria(), sort_keys=True),
             "equations": "Aranson & Tsimring (2001) Eqs. 12-13"}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def save_dataset(ds, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``path`` (``.zarr``: a zarr folder; ``.nc``: netCDF), complete or not
    at all (:func:`numerics.support.atomic_target`; an older one replaced)."""
    path = Path(path)
    if path.suffix not in (".zarr", ".nc"):
        raise ValueError(f"dataset path must end in .zarr or .nc, got {path}")
    with atomic_target(path) as tmp:
        if path.suffix == ".zarr":
            ds.to_zarr(tmp, mode="w", zarr_format=2, consolidated=True)
        else:
            ds.to_netcdf(tmp, engine="scipy")
    return path


def open_dataset(path: str | os.PathLike):
    """Read a dataset written by :func:`save_dataset`."""
    import xarray as xr

    path = Path(path)
    if path.suffix == ".zarr":
        return xr.open_zarr(path)
    return xr.open_dataset(path, engine="scipy")


def _grid(start: float, stop: float, n: int) -> tuple[float, ...]:
    return tuple(round(float(v), 6) for v in np.linspace(start, stop, n))


#: named sweeps (``avalanches sweep --preset NAME``). "tiny": a smoke test of the engine (a
#: 40 x 20 box to t = 20, seconds); "type-map": the (delta0, h0) map at three alphas, 20 x 15
#: points each over the bistable range (h_s(1.03) = 3.1 ... h_s(1.41) = 2.2, h_c(1.41) = 2.5),
#: 400 x 200 at dx = 1 to t = 250 (900 runs); "type-map-thick": its extension to thicker layers
#: (h0 = 5.2 .. 6.4) at delta0 = 1.05, 1.07, 1.09, where h_c = 7.0, 5.9, 5.2 lie above the
#: map (63 runs; point B is delta0 = 1.07, h0 = 5.5); "type-map-coarse": 7 x 8 points at point A's
#: alpha on the same ranges, a subset of "type-map" (alpha 0.15, every third delta0, every
#: second h0; the same axes, so the same run names and keys): the full map's runs serve it.
PRESETS = {
    "tiny": SweepSpec("tiny", {"delta0": (1.2, 1.25), "h0": (3.0, 3.3)},
                      {"Lx": 40.0, "Ly": 20.0, "t_end": 20.0, "diag_every": 2.0,
                       "width": 3.0}),
    "type-map": SweepSpec("type-map", {"alpha": (0.05, 0.10, 0.15),
                                       "delta0": _grid(1.03, 1.41, 20),
                                       "h0": _grid(2.2, 5.0, 15)}),
    "type-map-thick": SweepSpec("type-map-thick", {"alpha": (0.05, 0.10, 0.15),
                                                   "delta0": _grid(1.03, 1.41, 20)[1:4],
                                                   "h0": _grid(5.2, 6.4, 7)}),
    "type-map-coarse": SweepSpec("type-map-coarse", {"alpha": (0.15,),
                                                     "delta0": _grid(1.03, 1.41, 20)[::3],
                                                     "h0": _grid(2.2, 5.0, 15)[::2]}),
}
