"""Parameter sweeps of the A-h model (Eqs. 12-13) on dask.distributed, as xarray datasets.

A :class:`SweepSpec` is a grid over any of :data:`AXES` (delta0, h0, alpha, beta, the
trigger's amplitude a0 and width, the spacing dx, the domain Lx, Ly) around :data:`BASE`
(point A's parameters on the 400 x 200 domain at dx = 1 to t = 250). Each point is one cached
run (:mod:`verification.studies.runs`) and its measurement (:func:`measure_point`: the
:data:`VARIABLES`, from :func:`verification.studies.specs.measure`). :func:`run_sweep` sends
the points not on disk as tasks to a dask.distributed cluster (a local one by default) and
writes each result as it arrives, keyed by the run and the measurement's code and criteria,
so a killed sweep resumes and two sweeps share their common points; it returns a
:class:`SweepResult`. :func:`to_dataset` makes the xarray Dataset (dims: the swept axes),
:func:`save_dataset` writes it as zarr or netCDF. :data:`PRESETS` names the sweeps of the
command line. The variables, the engine, the cache and the presets are described in the docs
page "Sweeps on a cluster" (docs/howto/studies/sweep.md).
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

__all__ = ["AXES", "BASE", "VARIABLES", "TYPES", "FORMAT", "PRESETS", "SweepSpec", "criteria",
           "result_key", "result_path", "measure_point", "SweepResult", "run_sweep",
           "run_points", "cached_fraction", "to_dataset", "save_dataset", "open_dataset"]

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
    """A named grid of sweep points around :data:`BASE`.

    Attributes:
        name: the sweep's name.
        axes: axis name (:data:`AXES`) -> its distinct values; in order, the dataset's dims.
        base: entries of :data:`BASE` overridden for every point.

    Raises:
        ValueError: an unknown axis or base entry, or an axis without distinct values.
    """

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
        """:data:`BASE` with ``base``'s entries."""
        return {**BASE, **dict(self.base)}

    @property
    def shape(self) -> tuple[int, ...]:
        """The number of values of each axis."""
        return tuple(len(v) for v in self.axes.values())

    def points(self) -> list[dict[str, float]]:
        """Every point of the grid.

        Returns:
            ``{axis: value}`` of each point, in C order of the axes.
        """
        names = list(self.axes)
        return [dict(zip(names, vals, strict=True))
                for vals in itertools.product(*(self.axes[a] for a in names))]

    def run_spec(self, point: Mapping[str, float]) -> R.RunSpec:
        """The cached run of one point.

        Args:
            point: ``{axis: value}`` over the sweep's axes.

        Returns:
            The run spec, named ``sw-`` and the point's values.
        """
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
    """The measurement's criteria (part of each result's key and of the dataset's attrs).

    Returns:
        Name -> value: A_TOL, TRAVEL, OUTFLOW_MARGIN, the uphill margin, STRAIGHT_HALVES.
    """
    from . import specs as S

    return {"A_TOL": R.A_TOL, "TRAVEL": S.TRAVEL, "OUTFLOW_MARGIN": S.OUTFLOW_MARGIN,
            "uphill margin": "measured spreading of the trigger below h_s (specs.margin_of)",
            "STRAIGHT_HALVES": S.STRAIGHT_HALVES}


def result_key(spec: R.RunSpec) -> str:
    """The cache key of one point's result.

    Args:
        spec: the point's run.

    Returns:
        16 hex digits over the run's key, the measurement's code, :func:`criteria`, FORMAT.
    """
    blob = json.dumps({"run": spec.key(), "measure": _measure_version(),
                       "criteria": criteria(), "format": FORMAT}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def result_path(spec: R.RunSpec) -> Path:
    """The file of one point's result.

    Args:
        spec: the point's run.

    Returns:
        ``<cache>/sweep-points/<run name>-<key>.json``.
    """
    return R.cache_dir() / "sweep-points" / f"{spec.name}-{result_key(spec)}.json"


def measure_point(spec: R.RunSpec) -> dict[str, Any]:
    """Run (cached) and measure one point.

    Args:
        spec: the point's run.

    Returns:
        The :data:`VARIABLES` as JSON-ready numbers, with the type's reason and the run's
        steps and wall time.
    """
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
    """A finished sweep.

    Attributes:
        spec: the sweep.
        results: every point's measurement, in grid order.
        computed: how many points this call computed (0: all came from the cache).
    """

    spec: SweepSpec
    results: list[dict[str, Any]]
    computed: int

    def dataset(self):
        """The sweep as a dataset.

        Returns:
            :func:`to_dataset` of the results.
        """
        return to_dataset(self.spec, self.results)


def run_sweep(spec: SweepSpec, scheduler: str | None = None, n_workers: int | None = None,
              progress: bool | None = None,
              on_result: Callable[[str, dict], None] | None = None) -> SweepResult:
    """Every point of ``spec``: cached results read, missing ones computed on the cluster.

    The results are written as they arrive. From a script, call it under
    ``if __name__ == "__main__":``: the local cluster's worker processes start by importing
    the main module (else dask reports "Nanny failed to start").

    Args:
        spec: the sweep.
        scheduler: the address of an existing cluster (``tcp://host:port``); None: a local
            cluster.
        n_workers: the local cluster's workers; None: one per core.
        progress: show a progress bar; None: when stderr is a terminal.
        on_result: called as ``on_result(name, result)`` after each written result.

    Returns:
        The :class:`SweepResult`.

    Raises:
        RuntimeError: a task failed (named; the results that finished are kept).
    """
    specs = [spec.run_spec(pt) for pt in spec.points()]
    computed = _compute(specs, spec.name, scheduler, n_workers, progress, on_result)
    return SweepResult(spec, [_load(s) for s in specs], computed)


def run_points(spec: SweepSpec, points: Sequence[Mapping[str, float]],
               base: Mapping[str, Any] | None = None, **options: Any) -> list[dict[str, Any]]:
    """The results of arbitrary points of a sweep, computed like :func:`run_sweep`.

    Args:
        spec: the sweep.
        points: each ``{axis: value}`` over ``spec``'s axes.
        base: entries overriding the sweep's settings (e.g. a finer dx for spot checks).
        **options: scheduler, n_workers, progress, as for :func:`run_sweep`.

    Returns:
        The results, in the order of ``points``.
    """
    sub = SweepSpec(spec.name, spec.axes, {**dict(spec.base), **dict(base or {})})
    specs = [sub.run_spec(pt) for pt in points]
    _compute(specs, f"{spec.name} points", options.get("scheduler"), options.get("n_workers"),
             options.get("progress", False), None)
    return [_load(s) for s in specs]


def cached_fraction(spec: SweepSpec) -> float:
    """How much of a sweep is on disk.

    Args:
        spec: the sweep.

    Returns:
        The fraction of its points whose result is on disk (1.0: nothing to compute).
    """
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
    """The xarray Dataset of a sweep.

    Args:
        spec: the sweep.
        results: every point's measurement, in grid order.

    Returns:
        The dataset: dims the swept axes, one variable per :data:`VARIABLES` (the type as
        int8 codes with CF flag values and meanings), attributes the code version, the base,
        the criteria and the sweep's name.

    Raises:
        ValueError: the number of results does not fit the grid.
    """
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
    """Write a dataset, complete or not at all (an older one is replaced).

    Args:
        ds: the dataset.
        path: ``.zarr`` (a zarr folder, format 2, consolidated) or ``.nc`` (netCDF, scipy).

    Returns:
        The path.

    Raises:
        ValueError: ``path`` ends in neither.
    """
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
    """Read a dataset written by :func:`save_dataset`.

    Args:
        path: the ``.zarr`` folder or ``.nc`` file.

    Returns:
        The xarray Dataset.
    """
    import xarray as xr

    path = Path(path)
    if path.suffix == ".zarr":
        return xr.open_zarr(path)
    return xr.open_dataset(path, engine="scipy")


def _grid(start: float, stop: float, n: int) -> tuple[float, ...]:
    return tuple(round(float(v), 6) for v in np.linspace(start, stop, n))


#: named sweeps (``avalanches sweep --preset NAME``) -- "tiny" (a smoke test of the engine),
#: "type-map" (the (delta0, h0) map at three alphas), "type-map-thick" (its extension to
#: thicker layers), "type-map-coarse" (a subset of "type-map"); see docs/howto/studies/sweep.md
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
