"""The A-h avalanche (Eqs. 12-13) under grid refinement: which of its numbers converge.

Are the numbers the avalanche claims rest on (the front's place, speed and height, the trace's
depth and angle, the upper edge, the type) properties of the equations or of the grid? Each is
measured at a sequence of spacings and handed to :func:`numerics.support.extrapolate`
(observed order, Richardson limit, the finest value's error), in 1D (the layer uniform in y,
:func:`table_1d`) and in 2D (the paper's runs of Figs. 3-4, :func:`table_2d`); each with the
paper's slope coupling, with the control ``beta = 0``, and with the slope of delta taken over
a length (:data:`SLOPE_LENGTH`). Beside every table stands the slope coupling where it is
largest (:func:`delta_front`): at a shock ``h_x`` grows like ``1/dx``, and with it the delta
of Eq. 12.

Classes: :class:`Table` (one point, beta and dimension), :class:`ResolutionStudy` (every
table, from :func:`study`). The settings and their reasons are on the docs page of this study.
Registers no claim: ``avalanche-resolution`` (:mod:`verification.claims.resolution`) judges
the tables, the figure ``avalanche-resolution`` draws them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from numerics import avalanche as av
from numerics.support import extrapolate

from . import ah_reduction as AR
from . import line1d as L1
from . import pool, scale
from . import runs as R
from . import specs as S

POINTS = ("A", "B")
BETA_CONTROL = 0.0
#: the spacings of each variant (coarse to fine)
DXS_1D = {"quick": (1.0, 0.5, 0.25, 0.125), "full": (1.0, 0.5, 0.25, 0.125, 0.0625)}
DXS_2D = {"quick": (1.0, 0.5, 1 / 3), "full": (1.0, 0.5, 1 / 3, 0.25, 1 / 6)}
DXS_2D_CONTROL = {"quick": (), "full": (1.0, 0.5, 1 / 3)}  # quick: the 1D control says it
SLOPE_LENGTH = 1.0
DXS_2D_SLOPE = {"quick": (), "full": (1 / 3, 0.25, 1 / 6)}
#: 2D -- the front and the upper edge read at this time, the front speed fitted over WINDOW
T_FIX = {"A": 200.0, "B": 100.0}
WINDOW = {"A": (150.0, 200.0), "B": (50.0, 100.0)}
#: the measured quantities (1D; 2D) -- name -> what it is
QUANTITIES_1D = {"front_speed": "lower-edge speed over the late window",
                 "front_height": "max h - h0 at the window's end",
                 "trace_depth": "h0 - h_min behind the front at the window's end",
                 "upper_speed": "upper-edge speed over the late window",
                 "upper_travel": "how far the upper edge moved uphill of its start"}
QUANTITIES_2D = {"front_x": "lower edge at T_FIX", "front_speed": "lower-edge speed over WINDOW",
                 "front_height": "front thickness max h - h0 at T_FIX",
                 "trace_depth": "h0 - h_min at T_FIX", "upper_x": "upper edge at T_FIX",
                 "psi": "opening angle when the front has run 200 (specs.psi_at_travel)"}
#: the 2D quantities defined at each point (psi is the angle of a triangular trace -- A's)
DEFINED_2D = {"A": tuple(QUANTITIES_2D), "B": tuple(q for q in QUANTITIES_2D if q != "psi")}


def variant() -> str:
    """The scale variant in force.

    Returns:
        ``"quick"`` or ``"full"`` (:func:`verification.studies.scale.variant`).
    """
    return scale.variant()


# --------------------------------------------------------------------------- the runs
def params_1d(point: str, dx: float, beta: float | None = None,
              ell: float = 0.0) -> av.AvalancheParams:
    """The 1D problem of a point on the reduction study's domain.

    Args:
        point: ``"A"`` or ``"B"``.
        dx: the spacing.
        beta: the slope coupling (None: the point's).
        ell: the length of the slope of delta (at most ``2 dx``: the local slope).

    Returns:
        The :class:`numerics.avalanche.AvalancheParams`.
    """
    kw = {} if beta is None else {"beta": beta}
    # ell <= 2 dx is the local slope (the central difference): the paper's run, shared
    return AR.point_params(point, dx=dx, slope_length=ell if ell > 2 * dx else 0.0, **kw)


def trace_1d(point: str, dx: float, beta: float | None = None,
             ell: float = 0.0) -> L1.Trace1D:
    """The cached 1D run of :func:`params_1d`, to the reduction study's end time.

    Args:
        point: ``"A"`` or ``"B"``.
        dx: the spacing.
        beta: the slope coupling (None: the point's).
        ell: the length of the slope of delta.

    Returns:
        The :class:`verification.studies.line1d.Trace1D`.
    """
    return L1.ah_trace(params_1d(point, dx, beta, ell), AR.T_END[point], AR.EVERY)


def spec_2d(point: str, dx: float, beta: float | None = None, ell: float = 0.0) -> R.RunSpec:
    """The paper's 2D run of a point (``specs.paper_spec``, shared with the avalanche claims).

    Off the paper's spacings, with the control beta or the slope over ``ell``: the same run
    to :data:`T_FIX`, with the fields kept there.

    Args:
        point: ``"A"`` or ``"B"``.
        dx: the spacing.
        beta: the slope coupling (None: the point's).
        ell: the length of the slope of delta.

    Returns:
        The :class:`verification.studies.runs.RunSpec`.
    """
    base = S.paper_spec(point, dx)
    if beta is None and not ell and any(math.isclose(dx, d) for d in S.PAPER_DXS):
        return base
    p = dataclasses.replace(base.params, beta=base.params.beta if beta is None else beta,
                            slope_length=ell if ell > 2 * dx else 0.0)
    tag = ("" if beta is None else f"-b{beta:g}") + (f"-l{ell:g}" if ell else "")
    t = T_FIX[point]
    return R.RunSpec(f"resolution-{point}{tag}-n{p.nx}", p, t, (t,), base.diag_every)


def _settings(var: str) -> list[tuple[str, float | None, str, tuple[float, ...], float]]:
    """(point, beta, dim, dxs, slope length) of every table of the variant."""
    out = []
    for pt in POINTS:
        out += [(pt, None, "1D", DXS_1D[var], 0.0), (pt, BETA_CONTROL, "1D", DXS_1D[var], 0.0),
                (pt, None, "1D", DXS_1D[var], SLOPE_LENGTH), (pt, None, "2D", DXS_2D[var], 0.0)]
        if DXS_2D_CONTROL[var]:
            out.append((pt, BETA_CONTROL, "2D", DXS_2D_CONTROL[var], 0.0))
        if DXS_2D_SLOPE[var]:
            out.append((pt, None, "2D", DXS_2D_SLOPE[var], SLOPE_LENGTH))
    return out


def prefetch_items(var: str | None = None) -> list:
    """Every run of the variant as a call, each caching its run.

    For :func:`verification.studies.pool.prefetch`.

    Args:
        var: the variant (default: the one in force).

    Returns:
        The calls, functions of no argument.
    """
    var = var or variant()
    items = []
    for pt, beta, dim, dxs, ell in _settings(var):
        if dim == "1D":
            items += [partial(trace_1d, pt, dx, beta, ell) for dx in dxs]
            continue
        specs = [spec_2d(pt, dx, beta, ell) for dx in dxs]
        # run_all's tasks are keyed by the run: the paper's runs, which the avalanche claims
        # compute at the same time, are computed once
        items.append(partial(R.run_all, specs))
        items += [partial(S.spreading, sp.params) for sp in specs]
    return items


# --------------------------------------------------------------------------- measurements
def delta_front(h: np.ndarray, p: av.AvalancheParams) -> float:
    """The largest ``delta0 - beta h_x`` over the cells, ``h_x`` as the kernels take it.

    ``h_x`` is central (the inflow and outflow cells left out), or for
    ``p.slope_length > 2 dx`` the difference ``(h(x + ell/2) - h(x - ell/2))/ell`` with h
    linear between cell centres (written apart from the kernels), the cells within ``ell/2``
    of an end left out.

    Args:
        h: the depth, x the last axis (one frame or several).
        p: the run's parameters.

    Returns:
        The maximum over all the cells and frames.
    """
    rows = np.atleast_2d(h)
    ell = p.slope_length
    if ell <= 2 * p.dx:
        hx = (rows[:, 2:] - rows[:, :-2]) / (2.0 * p.dx)
    else:
        x = p.x()
        inner = (x - ell / 2 >= x[0]) & (x + ell / 2 <= x[-1])
        hx = np.array([(np.interp(x[inner] + ell / 2, x, r) - np.interp(x[inner] - ell / 2, x, r))
                       / ell for r in rows])
    return float(np.max(p.delta0 - p.beta * hx))


@dataclass(frozen=True)
class Table:
    """One point, beta and dimension under refinement.

    Attributes:
        point: ``"A"`` or ``"B"``.
        beta: the slope coupling.
        dim: ``"1D"`` or ``"2D"``.
        dxs: the spacings, coarse to fine.
        kinds: the type at each spacing.
        values: per quantity, its value at each spacing (None: undefined).
        limits: per quantity, ``numerics.support.Limit.as_dict`` (None with fewer than 3
            spacings or a quantity that is not defined at every one).
        delta_front: :func:`delta_front` at each spacing.
        window: the times over which the quantities are read.
        variant: the scale variant.
        slope_length: the length of the slope of delta (0: local).
    """

    point: str
    beta: float
    dim: str
    dxs: tuple[float, ...]
    kinds: tuple[str, ...]
    values: dict
    limits: dict
    delta_front: tuple[float, ...]
    window: tuple[float, float]
    variant: str
    slope_length: float = 0.0

    @property
    def label(self) -> str:
        """The table's name, e.g. ``"1D A, beta = 0.25"``."""
        ell = f", ell = {self.slope_length:g}" if self.slope_length else ""
        return f"{self.dim} {self.point}, beta = {self.beta:g}{ell}"

    def as_dict(self) -> dict:
        """The table as a JSON-ready dict.

        Returns:
            The fields and the label.
        """
        return {**dataclasses.asdict(self), "label": self.label}


def _limits(dxs: tuple[float, ...], values: dict) -> dict:
    out = {}
    for q, v in values.items():
        ok = len(v) >= 3 and all(x is not None and math.isfinite(x) for x in v)
        out[q] = extrapolate(dxs, v).as_dict() if ok else None
    return out


def _number(v) -> float | None:
    return None if v is None or not math.isfinite(float(v)) else float(v)


def table_1d(point: str, beta: float | None, dxs: tuple[float, ...], ell: float = 0.0) -> Table:
    """The 1D table: every spacing measured over a common window.

    The window ends at the earliest time any trace sends its front out, so that every
    spacing is read over the same times.

    Args:
        point: ``"A"`` or ``"B"``.
        beta: the slope coupling (None: the point's).
        dxs: the spacings.
        ell: the length of the slope of delta.

    Returns:
        The :class:`Table` of :data:`QUANTITIES_1D`.
    """
    traces = [trace_1d(point, dx, beta, ell) for dx in dxs]
    t_c = min(L1.measure(tr).t_ref for tr in traces)  # the common window's end
    values: dict[str, list] = {q: [] for q in QUANTITIES_1D}
    kinds, deltas, t_from = [], [], math.nan
    for tr, dx in zip(traces, dxs, strict=True):
        m = L1.measure(tr.until(t_c))
        kinds.append(m.kind)
        values["front_speed"].append(_number(m.front_speed))
        values["front_height"].append(_number(m.front_height))
        values["trace_depth"].append(_number(tr.h0 - m.h_min))
        values["upper_speed"].append(_number(m.upper_speed))
        values["upper_travel"].append(_number(m.upper_travel))
        late = (tr.t >= m.front.t_from) & (tr.t <= t_c) if math.isfinite(m.front.t_from) \
            else tr.t <= t_c
        deltas.append(delta_front(tr.h[late], params_1d(point, dx, beta, ell)))
        t_from = m.front.t_from
    b = AR.point_params(point).beta if beta is None else beta
    return Table(point, float(b), "1D", tuple(dxs), tuple(kinds), values, _limits(dxs, values),
                 tuple(deltas), (float(t_from), float(t_c)), variant(), ell)


def diagnostic_at(run: R.CachedRun, name: str, t: float) -> float | None:
    """One diagnostic of a run at a diagnostic time.

    Args:
        run: the cached run.
        name: the diagnostic's name.
        t: the time.

    Returns:
        Its value, or None (no row at t, or not finite).
    """
    for r in run.rows:
        if abs(r["t"] - t) < 1e-9:
            return _number(r.get(name))
    return None


def _speed_2d(run: R.CachedRun, window: tuple[float, float]) -> float | None:
    t = np.array([r["t"] for r in run.rows])
    lo = run.column("lower_edge")
    k = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9) & np.isfinite(lo)
    return float(np.polyfit(t[k], lo[k], 1)[0]) if k.sum() >= 3 else None


def table_2d(point: str, beta: float | None, dxs: tuple[float, ...], ell: float = 0.0) -> Table:
    """The 2D table: the runs read at :data:`T_FIX`, the front speed over :data:`WINDOW`.

    Args:
        point: ``"A"`` or ``"B"``.
        beta: the slope coupling (None: the point's).
        dxs: the spacings.
        ell: the length of the slope of delta.

    Returns:
        The :class:`Table` of :data:`QUANTITIES_2D`.
    """
    runs = R.run_all([spec_2d(point, dx, beta, ell) for dx in dxs], processes=1)
    t = T_FIX[point]
    values: dict[str, list] = {q: [] for q in QUANTITIES_2D}
    kinds, deltas = [], []
    for run in runs:
        p = run.spec.params
        m = S.measure(run)
        kinds.append(m["kind"])
        values["front_x"].append(diagnostic_at(run, "lower_edge", t))
        values["front_speed"].append(_speed_2d(run, WINDOW[point]))
        values["front_height"].append(diagnostic_at(run, "front_thickness", t))
        h_min = diagnostic_at(run, "h_min", t)
        values["trace_depth"].append(None if h_min is None else p.h0 - h_min)
        values["upper_x"].append(diagnostic_at(run, "upper_edge", t))
        values["psi"].append(_number(m["psi_travel_deg"]))
        deltas.append(delta_front(run.field(t)[1], p))
    b = runs[0].spec.params.beta
    return Table(point, float(b), "2D", tuple(dxs), tuple(kinds), values, _limits(dxs, values),
                 tuple(deltas), WINDOW[point], variant(), ell)


@dataclass(frozen=True)
class ResolutionStudy:
    """Every table of the variant (:func:`study`).

    Attributes:
        tables: the tables.
        variant: the scale variant.
        paper_dx: the paper's finest spacing.
        quantities: per dimension, the quantities and what each is.
    """

    tables: tuple[Table, ...]
    variant: str
    paper_dx: float = 1 / 3
    quantities: dict = field(default_factory=lambda: {"1D": QUANTITIES_1D,
                                                      "2D": QUANTITIES_2D})

    def get(self, point: str, beta: float, dim: str, ell: float = 0.0) -> Table:
        """The table of one setting.

        Args:
            point: ``"A"`` or ``"B"``.
            beta: the slope coupling.
            dim: ``"1D"`` or ``"2D"``.
            ell: the length of the slope of delta.

        Returns:
            The :class:`Table`.

        Raises:
            KeyError: no such table.
        """
        for t in self.tables:
            if ((t.point, t.dim) == (point, dim) and math.isclose(t.beta, beta)
                    and math.isclose(t.slope_length, ell)):
                return t
        raise KeyError(f"no {dim} table at point {point}, beta = {beta}, ell = {ell}")


def study(var: str | None = None) -> ResolutionStudy:
    """Run (or read) every run of the variant and tabulate them.

    Args:
        var: the variant (default: the one in force).

    Returns:
        The :class:`ResolutionStudy`.
    """
    var = var or variant()
    pool.prefetch(*prefetch_items(var))
    tables = tuple((table_1d if dim == "1D" else table_2d)(pt, beta, dxs, ell)
                   for pt, beta, dim, dxs, ell in _settings(var))
    return ResolutionStudy(tables, var)


__all__ = ["BETA_CONTROL", "DEFINED_2D", "DXS_1D", "DXS_2D", "DXS_2D_CONTROL", "DXS_2D_SLOPE",
           "SLOPE_LENGTH", "POINTS",
           "QUANTITIES_1D", "QUANTITIES_2D", "T_FIX", "WINDOW", "ResolutionStudy", "Table",
           "delta_front", "diagnostic_at", "params_1d", "prefetch_items", "spec_2d", "study",
           "table_1d", "table_2d", "trace_1d", "variant"]
