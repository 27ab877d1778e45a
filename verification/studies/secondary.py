"""Secondary avalanches around point B (Fig. 4c), runs of Eqs. 12-13 followed frame by frame.

The paper: "Sometime we observed small secondary avalanches in the wake of large primary
avalanche". Each run (a :class:`SecondarySpec`, :func:`make_spec`) is followed in frames every
FRAME_DT by the front detector of :mod:`numerics.avalanche.fronts`, over triggers (amplitude
a0, width, position) and parameters near B (delta0, h0), one factor varied at a time
(:func:`specs`), each to its :func:`horizon`; point B is also run on finer grids, on the finest
of which Fig. 4(c) is read (:func:`fig4c`). One JSON file per run is cached, keyed by the
spec, :func:`verification.studies.runs.simulator_version` and the code of the detector and of
this module; :func:`statistics` counts over the runs. Shared by the claim ``avalanche-uphill``
(:mod:`verification.claims.avalanches`) and the figure ``secondary-avalanches``. The runs,
the horizon and the counting rules are described in the docs page "Secondary avalanches
around point B" (docs/howto/studies/secondary.md). Registers no claim.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import fronts as F
from numerics.avalanche.params import POINTS
from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.support import atomic_write_json, source_digest
from numerics.support.jsonio import loads

from . import pool
from . import runs as R
from .scale import full
from .specs import OUTFLOW_MARGIN

__all__ = ["SecondarySpec", "make_spec", "specs", "compute", "horizon", "load_or_compute",
           "run_all", "frames_of", "row", "statistics", "fig4c"]

FORMAT = "avalanches-secondary/1"
FRAME_DT = 2.0  # a structure moving at <= V_MAX shifts by <= 8 between frames: linkable
T_END = 180.0   # the paper's Fig. 4c time
#: the frequency runs' horizon (fixed before the runs) -- at least the paper's t_end, and on
#: until the avalanche zone reaches the inflow (its upper edge of A > A_TOL within
#: INFLOW_MARGIN of x = 0); T_MAX caps a zone that never gets there (docs page of the module)
INFLOW_MARGIN = OUTFLOW_MARGIN  # as at the outflow (verification.studies.specs)
T_MAX = 600.0
CHUNK = 20.0    # the runs go in pieces of this length, so that one can stop at its horizon
FIG4C_T = 180.0
FIG4C_X = (230.0, 290.0)  # where Fig. 4(c) shows a structure with its own bright arc
BASE = {"a0": 1.0, "width": 5.0, "x0_frac": 0.25, "delta0": POINTS["B"]["delta0"],
        "h0": POINTS["B"]["h0"]}
#: the varied factors (one at a time from BASE), quick and full; fixed before the runs
QUICK = {"a0": (0.5, 2.0), "width": (3.0, 10.0), "x0_frac": (0.375,),
         "delta0": (1.06, 1.08), "h0": (5.0, 5.8)}
FULL = {"a0": (0.3, 0.5, 2.0, 4.0), "width": (3.0, 7.5, 10.0, 15.0),
        "x0_frac": (0.125, 0.375), "delta0": (1.05, 1.06, 1.065, 1.075, 1.08),
        "h0": (4.5, 5.0, 5.25, 5.75, 5.8)}
#: point B on finer grids as well; Fig. 4(c) is read on the finest, never on the dx = 1 run
#: the detector's thresholds were set on
DX_CHECK = {"quick": (0.5,), "full": (0.5, 1 / 3)}
_SOURCES = ("numerics/avalanche/fronts.py", "verification/studies/secondary.py")
_ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class SecondarySpec:
    """One followed run: a label (the factor varied), the parameters, frames every frame_dt.

    Attributes:
        name: the run's name, the start of its file name.
        label: the factor varied from point B ('B' for B itself).
        params: the model parameters, grid and trigger included.
        t_end: the end time (with ``to_horizon``: the cap T_MAX).
        frame_dt: the interval of the frames.
        scheme: the time stepper.
        to_horizon: stop at the frequency horizon (:func:`horizon`).
    """

    name: str
    label: str
    params: av.AvalancheParams
    t_end: float = T_END
    frame_dt: float = FRAME_DT
    scheme: str = DEFAULT_SCHEME
    to_horizon: bool = False

    def frame_times(self) -> tuple[float, ...]:
        """The frame times.

        Returns:
            ``frame_dt``, 2 ``frame_dt``, ..., ``t_end``.
        """
        n = int(round(self.t_end / self.frame_dt))
        return tuple(round(k * self.frame_dt, 9) for k in range(1, n + 1))

    def as_dict(self) -> dict:
        """The spec as JSON-ready data.

        Returns:
            The fields, the parameters as a dict.
        """
        return {"name": self.name, "label": self.label, "params": self.params.as_dict(),
                "t_end": self.t_end, "frame_dt": self.frame_dt, "scheme": self.scheme,
                "to_horizon": self.to_horizon}

    def key(self) -> str:
        """The cache key of the run.

        Returns:
            16 hex digits over the spec, the simulator's and the detector's code, the format.
        """
        blob = json.dumps({**self.as_dict(), "simulator": R.simulator_version(),
                           "detector": _detector_version(), "format": FORMAT}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def path(self) -> Path:
        """The run's cache file.

        Returns:
            ``<cache>/secondary/<name>-<key>.json``.
        """
        return R.cache_dir() / "secondary" / f"{self.name}-{self.key()}.json"


@lru_cache(maxsize=1)
def _detector_version() -> str:
    return source_digest(_ROOT, _SOURCES)


def make_spec(label: str = "B", dx: float = 1.0, horizon: bool = True, **kw: float
              ) -> SecondarySpec:
    """Point B on 400 x 200 at spacing ``dx``, BASE overridden by ``kw``.

    Args:
        label: the run's label (the factor varied).
        dx: the grid spacing.
        horizon: run to the frequency horizon (T_END, then until the zone reaches the inflow,
            at most T_MAX); False: to T_END.
        **kw: entries of BASE to override (a0, width, x0_frac, delta0, h0).

    Returns:
        The :class:`SecondarySpec`.
    """
    v = {**BASE, **kw}
    trig = av.TriggerSpec(a0=v["a0"], width=v["width"], x0_frac=v["x0_frac"], y0_frac=0.5)
    nx, ny = int(round(400.0 / dx)), int(round(200.0 / dx))
    p = av.AvalancheParams(alpha=POINTS["B"]["alpha"], beta=POINTS["B"]["beta"],
                           delta0=v["delta0"], h0=v["h0"], Lx=400.0, Ly=200.0, nx=nx, ny=ny,
                           trigger=trig, check_band=False)
    tag = "-".join(f"{k}{v[k]:g}" for k in BASE)
    if not horizon:
        return SecondarySpec(f"secondary-n{nx}-{tag}", label, p)
    return SecondarySpec(f"secondary-n{nx}-{tag}-inflow", label, p, T_MAX, to_horizon=True)


def specs(full_variant: bool | None = None) -> list[SecondarySpec]:
    """The runs of the study.

    Point B, then one factor at a time (QUICK or FULL), to the frequency horizon; then B at
    DX_CHECK to T_END (Fig. 4c).

    Args:
        full_variant: the full variant; None: :func:`verification.studies.scale.full`.

    Returns:
        The specs.
    """
    big = full() if full_variant is None else full_variant
    out = [make_spec()]
    for k, vals in (FULL if big else QUICK).items():
        out += [make_spec(f"{k} = {v:g}", **{k: v}) for v in vals]
    out += [make_spec(f"B, dx = {dx:.3g}", dx=dx, horizon=False)
            for dx in DX_CHECK["full" if big else "quick"]]
    return out


# --------------------------------------------------------------------------- run / cache
def compute(spec: SecondarySpec) -> dict:
    """Run ``spec`` in pieces of CHUNK, detecting the structures per frame.

    Args:
        spec: the run; it goes to ``t_end`` or (``to_horizon``) to its :func:`horizon`.

    Returns:
        The JSON-ready result (not stored): the spec, its key, the frames, the horizon and
        the run's statistics.
    """
    from numerics.avalanche import trackers as T
    from numerics.avalanche.diagnostics import avalanche_extent
    from numerics.avalanche.simulator import Simulator, initial_state

    p = spec.params
    grid = F.Grid(p.dx, p.dy)  # y is periodic under both boundary conditions
    frames: list[dict] = []

    def detect(state: av.State, info: object) -> None:
        fr = F.frame_structures(state.t, state.h, state.A, p.h0, grid).as_dict()
        fr["active_area"] = float(np.count_nonzero(state.A > F.A_TOL)) * p.dx * p.dy
        ext = avalanche_extent(state.A, grid, F.A_TOL)
        fr["upper_edge"] = None if np.isnan(ext.upper) else ext.upper
        fr["lower_edge"] = None if np.isnan(ext.lower) else ext.lower
        frames.append(fr)

    sim = Simulator(p, spec.scheme)
    state, n_steps, wall, end = initial_state(p), 0, 0.0, None
    times = spec.frame_times()
    while state.t < spec.t_end - 1e-9:
        t_next = min(state.t + CHUNK, spec.t_end)
        mine = [t for t in times if state.t + 1e-9 < t <= t_next + 1e-9]
        tr = T.CallbackTracker(detect, mine, keeps_state=False, name="fronts")
        res = sim.run(state, t_next, trackers=[tr])
        state, n_steps, wall = res.final, n_steps + res.n_steps, wall + res.wall_s
        end = horizon(frames) if spec.to_horizon else None
        if end is not None:
            break
    return {"format": FORMAT, "spec": spec.as_dict(), "key": spec.key(), "frames": frames,
            "horizon": end or {"t": float(spec.t_end), "reason": "t_end"},
            "stats": {"n_steps": n_steps, "wall_s": wall}}


def horizon(frames: list[dict]) -> dict | None:
    """The frequency horizon of a run: where its count of secondary avalanches stops.

    Args:
        frames: the frames so far (dicts of :func:`compute`).

    Returns:
        The time and reason of the first frame at or after T_END with the zone's upper edge
        within INFLOW_MARGIN of the inflow x = 0 ('inflow') or with the zone at rest ('at
        rest'); None if there is none yet.
    """
    for f in frames:
        if f["t"] < T_END - 1e-9:
            continue
        if f["active_area"] == 0:
            return {"t": float(f["t"]), "reason": "at rest"}
        if f["upper_edge"] is not None and f["upper_edge"] <= INFLOW_MARGIN:
            return {"t": float(f["t"]), "reason": "inflow"}
    return None


def load_or_compute(spec: SecondarySpec) -> dict:
    """The result of ``spec``: read from the cache, or computed and stored.

    Args:
        spec: the run.

    Returns:
        The result of :func:`compute`.
    """
    path = spec.path()
    if path.exists():
        data = loads(path.read_text())
        if data.get("key") == spec.key():
            return data
    data = compute(spec)
    atomic_write_json(path, data)
    return data


def _compute(spec: SecondarySpec) -> str:
    load_or_compute(spec)
    return spec.name


def run_all(spec_list: list[SecondarySpec], processes: int | None = None) -> list[dict]:
    """Every spec's result, the missing ones computed as parallel tasks.

    The tasks take one core each (:func:`verification.studies.pool.map_tasks`).

    Args:
        spec_list: the runs.
        processes: caps a local cluster's workers.

    Returns:
        The results, in order.
    """
    todo = list({s.path(): s for s in spec_list if not s.path().exists()}.values())
    pool.map_tasks(_compute, todo, processes, key=SecondarySpec.key)
    return [load_or_compute(s) for s in spec_list]


# --------------------------------------------------------------------------- statistics
def frames_of(data: dict) -> list[F.Frame]:
    """The frames of a result.

    Args:
        data: a result of :func:`compute`.

    Returns:
        The frames as :class:`numerics.avalanche.fronts.Frame`.
    """
    return [F.Frame.from_dict(f) for f in data["frames"]]


def row(spec: SecondarySpec, data: dict) -> dict:
    """One run's counts to its horizon.

    Args:
        spec: the run.
        data: its result.

    Returns:
        The run's parameters; secondary avalanches, stopped or carried ridges, islands at
        rest and its tracks (:func:`numerics.avalanche.fronts.summarize`); whether it had an
        avalanche at T_END; and under counting rule version 1 ("before": frames to T_END, a
        ridge flows when A > A_TOL on it).
    """
    p = spec.params
    raw = [f for f in data["frames"] if f["t"] <= data["horizon"]["t"] + 1e-9]
    early = [f for f in raw if f["t"] <= T_END + 1e-9]
    frames = [F.Frame.from_dict(f) for f in raw]
    s = F.summarize(frames, p.Ly)
    for tr in s["tracks"]:  # the primary's thickening over the track's frames ("small")
        tr["main_thickening"] = max((f.thickening for f in frames
                                     if tr["t_first"] <= f.t <= tr["t_last"]), default=None)
    s_early = F.summarize(frames[:len(early)], p.Ly)
    starts = [tr["t_first"] for tr in s["tracks"] if tr["kind"] == "secondary"]
    out_t = next((f["t"] for f in raw if f["lower_edge"] is not None
                  and f["lower_edge"] >= p.Lx - OUTFLOW_MARGIN), None)
    return {"label": spec.label, "name": spec.name, "dx": p.dx, "a0": p.trigger.a0,
            "width": p.trigger.width, "x_trigger": p.trigger.x0_frac * p.Lx,
            "delta0": p.delta0, "h0": p.h0, "frame_dt": spec.frame_dt,
            "avalanche": _alive(early), "horizon": data["horizon"],
            "first_secondary_t": min(starts, default=None), "outflow_t": out_t, **s,
            "before": {"n_secondary": s_early["n_secondary_absolute"]},
            "wall_s": data["stats"]["wall_s"]}


def _alive(frames: list[dict]) -> bool:
    """An avalanche: A > A_TOL somewhere in the last frame (taken at T_END: a trigger that
    does not start one has died by then, an avalanche that stops later still counts)."""
    return bool(frames) and frames[-1]["active_area"] > 0


def statistics(full_variant: bool | None = None) -> dict:
    """The statistics of the study over its runs.

    Args:
        full_variant: the full variant; None: :func:`verification.studies.scale.full`.

    Returns:
        The rows of every run (:func:`row`), their counts over the runs at dx = 1 with an
        avalanche (to the horizon; "before": to T_END under counting rule version 1), and
        the structure of Fig. 4(c) in point B's finest run (:func:`fig4c`).
    """
    sp = specs(full_variant)
    rows = [row(s, d) for s, d in zip(sp, run_all(sp), strict=True)]
    around = [r for r in rows if r["dx"] == 1.0 and r["avalanche"]]
    before = [r["before"] for r in around]
    finest = min((r for r in rows if r["label"] == "B" or r["label"].startswith("B, dx")),
                 key=lambda r: r["dx"])
    return {"variant": "full" if (full() if full_variant is None else full_variant)
            else "quick",
            "rows": rows, "n_runs": len(around),
            "n_with_secondary": sum(r["n_secondary"] > 0 for r in around),
            "n_with_stopped": sum(r["n_stopped"] > 0 for r in around),
            "n_with_islands": sum(r["max_islands"] > 0 for r in around),
            "n_no_avalanche": sum(not r["avalanche"] for r in rows),
            "before": {"n_runs": len(before),
                       "n_with_secondary": sum(b["n_secondary"] > 0 for b in before)},
            "fig4c": fig4c(finest), "fig4c_dx": finest["dx"]}


def fig4c(r: dict, t: float = FIG4C_T, window: tuple[float, float] = FIG4C_X) -> dict:
    """What lies in Fig. 4(c)'s window at time ``t`` in one run.

    Args:
        r: the run's row (:func:`row`).
        t: the time.
        window: the x range of the window.

    Returns:
        The persistent tracks whose crest at ``t`` lies in ``window`` (kind, first and last
        place and time, speed, whether it borders an island at rest) and their kind.
    """
    hits = []
    for tr in r["tracks"]:
        at = [p for p in tr["points"] if abs(p[0] - t) < 1e-6]
        if at and window[0] <= at[0][1] <= window[1]:
            hits.append({k: tr[k] for k in ("kind", "n_frames", "t_first", "t_last", "x_first",
                                            "x_last", "y_mean", "displacement", "speed",
                                            "prominence_max", "a_median", "a_contrast",
                                            "kind_absolute", "by_island_frames")})
    return {"t": t, "window": list(window), "tracks": hits, "kind": _kinds(hits, "kind"),
            "kind_absolute": _kinds(hits, "kind_absolute")}


def _kinds(hits: list[dict], key: str) -> str:
    """The kind of the one track, 'none', or the kinds joined by '+'."""
    if len(hits) == 1:
        return hits[0][key]
    return "none" if not hits else "+".join(sorted({h[key] for h in hits}))
