"""The opening angle psi of the triangular trace (Fig. 2 inset) on long domains, to settle.

The study that the ``opening-angle`` claim judges and the ``opening-angle`` figure draws. The
A-h model (Eqs. 12-13, alpha = 0.15, beta = 0.25 as in the inset) runs on a long domain in
three families (:func:`study_specs`): a line in delta0 at point A's ``h0``, a line at a fixed
place in the bistable band, and point A under several triggers. Each run's diagnostic rows
along the front's travel (:class:`Rows`) give the growth angle of the trace width
(:class:`Growth`), whether it has settled over the last two windows of travel
(:class:`Settling`), and a run's whole reading (:class:`Reading`). Point A's paper runs give
the resolution error (:class:`Resolution`), weighted fits give the laws ``psi(delta0)``
(:func:`fit_laws`), and :class:`Study` holds everything (:func:`study`).

The readings, the settling criterion and the variants' runs are on the docs page of this
study. Variants (:mod:`verification.studies.scale`): quick (``make reproduce``) and full
(``AVALANCHES_FULL=1``). Registers no claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import diagnostics as dg
from numerics.avalanche.params import POINTS
from numerics.support import loglog_slope

from . import runs as R
from . import scale
from . import specs as S

__all__ = ["ALPHA", "BETA", "DELTAS_H0", "DELTAS_Q", "DIAG_EVERY", "DOMAIN", "DX", "FIT_P_MIN",
           "H0_LINE", "LINE_TRIGGER", "MIN_WINDOW_POINTS", "OUTFLOW_MARGIN", "POINT_A", "Q_BAND",
           "QUICK_LISTS_BEFORE_E3559B9", "RESOLUTION_TRAVEL", "TRIGGERS", "TRIGGER_X", "T_END",
           "WINDOW", "Y_MARGIN", "Growth", "Reading", "Resolution", "Rows", "Settling", "Study",
           "band_h0", "band_position", "delta_band", "fit_laws", "growth_angle",
           "growth_profile", "line_law", "long_spec", "reading", "resolution", "rows_of",
           "run_specs", "settling", "study", "study_specs", "trigger_agreement", "usable_rows",
           "variant"]

# ---- domain and runs (per variant)
DX = 1.0
ALPHA, BETA = S.ALPHA, S.BETA
DOMAIN = {"quick": (600.0, 300.0), "full": (1000.0, 400.0)}   # Lx, Ly
T_END = {"quick": 320.0, "full": 520.0}
TRIGGER_X = 100.0          # trigger distance from the inflow (the paper's domain: Lx / 4)
DIAG_EVERY = 5.0
H0_LINE = S.H0_SWEEP       # 3, point A's layer
Q_BAND = 0.4               # the band line's place (h0 - h_s) / (h_c - h_s)
DELTAS_H0 = {"quick": (1.18, 1.2, 1.24),
             "full": (1.14, 1.16, 1.18, 1.2, 1.22, 1.24, 1.26, 1.27)}
DELTAS_Q = {"quick": (1.14, 1.2, 1.26),
            "full": (1.1, 1.14, 1.18, 1.22, 1.26, 1.3)}
#: the quick lists of the first version, before they were moved clear of the wide trigger's
#: dip after the runs had been seen; the quick verdict under them (the same judge: psi
#: settled at 1 of 3 delta0 of each line)
QUICK_LISTS_BEFORE_E3559B9 = {"h0": (1.16, 1.2, 1.24), "band": (1.12, 1.2, 1.28),
                              "verdict": "refined"}
LINE_TRIGGER = (1.0, 15.0)  # (a0, width)
TRIGGERS = {"quick": ((1.0, 5.0), (2.0, 5.0), (1.0, 15.0)),
            "full": ((1.0, 5.0), (2.0, 5.0), (0.7, 8.0), (1.0, 15.0))}
POINT_A = (POINTS["A"]["delta0"], POINTS["A"]["h0"])
# ---- readings and criteria (fixed before the production runs)
Y_MARGIN = 10.0            # the active set stays this far from the y boundary (each side)
OUTFLOW_MARGIN = S.OUTFLOW_MARGIN
WINDOW = 150.0             # travel over which one growth angle is fitted
MIN_WINDOW_POINTS = 5      # rows in a window for a fit with an error
RESOLUTION_TRAVEL = (150.0, 280.0)  # travel window of the resolution error (paper runs)
FIT_P_MIN = 0.05           # a law fits within errors: chi-square p-value >= 5 %


def variant() -> str:
    """The scale variant in force.

    Returns:
        ``"quick"`` or ``"full"`` (:func:`verification.studies.scale.variant`).
    """
    return scale.variant()


# --------------------------------------------------------------------------- specs
def band_h0(delta0: float, q: float = Q_BAND) -> float:
    """h0 at band position q: ``h_s + q (h_c - h_s)`` (theory, Eqs. 7-8).

    Args:
        delta0: the slope parameter.
        q: the place in the band, 0 at ``h_s``, 1 at ``h_c``.

    Returns:
        The depth.
    """
    h_s, h_c = av.bistable_band(delta0)
    return h_s + q * (h_c - h_s)


def band_position(delta0: float, h0: float) -> float:
    """The place of a layer in the bistable band, ``(h0 - h_s)/(h_c - h_s)``.

    Args:
        delta0: the slope parameter.
        h0: the layer's depth.

    Returns:
        The band position (nan where the band has no upper end).
    """
    h_s, h_c = av.bistable_band(delta0)
    return (h0 - h_s) / (h_c - h_s) if math.isfinite(h_c) else math.nan


def long_spec(delta0: float, h0: float, trigger: tuple[float, float] = LINE_TRIGGER,
              var: str | None = None) -> R.RunSpec:
    """One run of the study: the variant's domain at :data:`DX`, the trigger at :data:`TRIGGER_X`.

    Args:
        delta0: the slope parameter.
        h0: the layer's depth.
        trigger: ``(a0, width)`` of the trigger.
        var: the variant (default: the one in force).

    Returns:
        The :class:`verification.studies.runs.RunSpec`.
    """
    var = var or variant()
    Lx, Ly = DOMAIN[var]
    a0, w = trigger
    trig = av.TriggerSpec(a0=a0, width=w, x0_frac=TRIGGER_X / Lx, y0_frac=0.5)
    p = av.AvalancheParams(alpha=ALPHA, beta=BETA, delta0=delta0, h0=h0, trigger=trig,
                           check_band=False, Lx=Lx, Ly=Ly, nx=int(round(Lx / DX)),
                           ny=int(round(Ly / DX)))
    return R.RunSpec(f"psi-L{Lx:g}x{Ly:g}-d{delta0:g}-h{h0:.5g}-a0{a0:g}-w{w:g}", p,
                     T_END[var], (), DIAG_EVERY)


def study_specs(var: str | None = None) -> dict[str, list[R.RunSpec]]:
    """The runs of each family (the trigger family shares point A's :data:`LINE_TRIGGER` run).

    Args:
        var: the variant (default: the one in force).

    Returns:
        ``{"h0": [...], "band": [...], "trigger": [...]}``.
    """
    var = var or variant()
    return {"h0": [long_spec(d, H0_LINE, var=var) for d in DELTAS_H0[var]],
            "band": [long_spec(d, round(band_h0(d), 5), var=var) for d in DELTAS_Q[var]],
            "trigger": [long_spec(*POINT_A, trigger=t, var=var) for t in TRIGGERS[var]]}


# --------------------------------------------------------------------------- readings
@dataclass(frozen=True)
class Rows:
    """The usable diagnostic rows of one run along the travel s (NaN where undefined).

    Attributes:
        travel: the front's travel from the trigger.
        width: the widest trace column.
        psi_fit: the diagnostics' fitted ``psi_deg``.
        psi_fit_se: its standard error.
        psi_front: the front half's angle, ``psi_deg + psi_curvature_deg/2``.
        t: the row's time.
        thickness: the front thickness ``max h - h0``.
        active_width: the y extent of the active set ``A > A_TOL``.
    """

    travel: np.ndarray
    width: np.ndarray        # widest trace column
    psi_fit: np.ndarray      # diagnostics' psi_deg
    psi_fit_se: np.ndarray
    psi_front: np.ndarray    # psi_deg + psi_curvature_deg / 2
    t: np.ndarray
    thickness: np.ndarray    # front thickness max h - h0
    active_width: np.ndarray  # y extent of the active set A > A_TOL


def usable_rows(rows: list[dict], x_trigger: float, Lx: float, Ly: float) -> Rows:
    """The rows with a front and a trace, while the avalanche is clear of the boundaries.

    Kept while the front is :data:`OUTFLOW_MARGIN` inside the outflow and the active set
    :data:`Y_MARGIN` inside the y boundaries; travel strictly increasing (the front moves).

    Args:
        rows: the run's diagnostic rows.
        x_trigger: the trigger's x.
        Lx: the domain's length.
        Ly: the domain's width.

    Returns:
        The :class:`Rows`.
    """
    out: list[tuple] = []
    for r in rows:
        lo, w, ye = r.get("lower_edge"), r.get("trace_width"), r.get("y_extent")
        if lo is None or w is None or ye is None:
            continue
        if lo >= Lx - OUTFLOW_MARGIN or ye >= Ly - 2 * Y_MARGIN:
            break
        s = lo - x_trigger
        if out and s <= out[-1][0]:
            continue
        psi, se, c = r.get("psi_deg"), r.get("psi_se_deg"), r.get("psi_curvature_deg")
        th = r.get("front_thickness")
        nan = math.nan
        out.append((s, w, nan if psi is None else psi, nan if se is None else se,
                    nan if psi is None or c is None else psi + c / 2, r["t"],
                    nan if th is None else th, ye))
    cols = np.array(out, dtype=float).reshape(-1, 8).T
    return Rows(*cols)


def rows_of(run: R.CachedRun) -> Rows:
    """The usable rows of a cached run (:func:`usable_rows`).

    Args:
        run: the cached run.

    Returns:
        The :class:`Rows`.
    """
    p = run.spec.params
    return usable_rows(run.rows, R.trigger_xy(p)[0], p.Lx, p.Ly)


@dataclass(frozen=True)
class Growth:
    """``psi = 2 atan(W'/2)`` from a line fit of the trace width W over the travel ``[lo, hi]``.

    Attributes:
        psi_deg: the growth angle (degrees).
        se_deg: its standard error.
        lo: the window's start (travel).
        hi: its end.
        n: the rows fitted.
    """

    psi_deg: float
    se_deg: float
    lo: float
    hi: float
    n: int


def growth_angle(travel: np.ndarray, width: np.ndarray, lo: float, hi: float) -> Growth | None:
    """The growth angle over the travel window ``[lo, hi]``.

    ``d psi/d W' = 1/(1 + W'^2/4)`` propagates the fit's error.

    Args:
        travel: the travel of the rows.
        width: the width of the rows.
        lo: the window's start.
        hi: its end.

    Returns:
        The :class:`Growth`, or None with fewer than :data:`MIN_WINDOW_POINTS` rows there.
    """
    sel = (travel >= lo) & (travel <= hi) & np.isfinite(width)
    if sel.sum() < MIN_WINDOW_POINTS:
        return None
    f = dg.fit_line(travel[sel], width[sel])
    psi = 2 * math.atan(f.slope / 2)
    se = f.slope_se / (1 + f.slope**2 / 4)
    return Growth(math.degrees(psi), math.degrees(se), float(lo), float(hi), int(sel.sum()))


def growth_profile(r: Rows, step: float = WINDOW / 3) -> list[Growth]:
    """Growth angles over windows of :data:`WINDOW` travel (for the figure: psi against travel).

    Args:
        r: the rows.
        step: the travel between the windows' ends.

    Returns:
        The :class:`Growth` of each window with enough rows.
    """
    if r.travel.size == 0:
        return []
    ends = np.arange(r.travel[0] + WINDOW, r.travel[-1] + 1e-9, step)
    return [g for e in ends if (g := growth_angle(r.travel, r.width, e - WINDOW, e))]


@dataclass(frozen=True)
class Settling:
    """The last two adjacent windows of :data:`WINDOW` travel: their growth angles and the test.

    Attributes:
        last: the last window's growth (None: not covered).
        previous: the window before it.
        resolution_error: the growth angle's resolution error (degrees).
        travel_max: the largest usable travel.
    """

    last: Growth | None
    previous: Growth | None
    resolution_error: float
    travel_max: float

    @property
    def change(self) -> float | None:
        """The last window's angle minus the previous one's (None: a window is missing)."""
        if self.last is None or self.previous is None:
            return None
        return self.last.psi_deg - self.previous.psi_deg

    @property
    def error(self) -> float | None:
        """The change's error: hypot of the resolution error and both fit errors."""
        if self.last is None or self.previous is None:
            return None
        return math.hypot(self.resolution_error, self.last.se_deg, self.previous.se_deg)

    @property
    def settled(self) -> bool:
        """Whether the angles of the two windows differ by less than their error."""
        return self.change is not None and abs(self.change) < self.error

    @property
    def psi_deg(self) -> float | None:
        """The settled value: the last window's angle."""
        return None if self.last is None else self.last.psi_deg

    @property
    def psi_error(self) -> float | None:
        """The settled value's error: hypot(resolution error, its fit error)."""
        return None if self.last is None else math.hypot(self.resolution_error,
                                                         self.last.se_deg)


def settling(r: Rows, resolution_error: float, width: np.ndarray | None = None) -> Settling:
    """Growth angles over the last two windows of travel, and whether they agree.

    The windows are ``[s_max - WINDOW, s_max]`` and ``[s_max - 2 WINDOW, s_max - WINDOW]``
    (None for a window that starts before the first usable row).

    Args:
        r: the rows.
        resolution_error: the growth angle's resolution error (degrees).
        width: the width to fit (default: the trace width; e.g. the active set's y extent).

    Returns:
        The :class:`Settling`.
    """
    width = r.width if width is None else width
    if r.travel.size == 0:
        return Settling(None, None, resolution_error, math.nan)
    s, s0 = float(r.travel[-1]), float(r.travel[0])

    def window(lo: float, hi: float) -> Growth | None:  # only windows the rows cover
        return growth_angle(r.travel, width, lo, hi) if lo >= s0 else None

    return Settling(window(s - WINDOW, s), window(s - 2 * WINDOW, s - WINDOW),
                    resolution_error, s)


@dataclass(frozen=True)
class Reading:
    """One run's psi: type, settling of the growth angle, and the fitted-angle readings.

    Attributes:
        delta0: the slope parameter.
        h0: the layer's depth.
        a0: the trigger's amplitude.
        width: the trigger's width.
        band_position: :func:`band_position` of the layer.
        kind: the avalanche type.
        settle: the settling of the trace width's growth angle.
        psi_fit_last: the diagnostics' ``psi_deg`` at the last usable row.
        psi_fit_change: its max - min over the last window of travel.
        psi_front_last: the front half's angle at the last usable row.
        thickness_last: the front thickness at the last usable row.
        speed_last: the front speed over the last window of travel.
        active: the same settling on the active set's y extent (reported).
        rows: the rows (not compared, not shown).
    """

    delta0: float
    h0: float
    a0: float
    width: float
    band_position: float
    kind: str
    settle: Settling
    psi_fit_last: float | None        # diagnostics' psi_deg at the last usable row
    psi_fit_change: float | None      # its max - min over the last WINDOW of travel
    psi_front_last: float | None
    thickness_last: float | None = None   # front thickness at the last usable row
    speed_last: float | None = None       # front speed over the last window of travel
    active: Settling | None = None        # the same on the active set's y extent (reported)
    rows: Rows | None = field(repr=False, compare=False, default=None)

    def as_dict(self) -> dict:
        """The reading as a flat JSON-ready dict (no rows).

        Returns:
            The scalar fields and those of the settling.
        """
        st = self.settle
        return {"delta0": self.delta0, "h0": self.h0, "a0": self.a0, "width": self.width,
                "band_position": self.band_position, "kind": self.kind,
                "travel_max": st.travel_max, "psi_deg": st.psi_deg, "psi_error": st.psi_error,
                "psi_prev_deg": None if st.previous is None else st.previous.psi_deg,
                "change": st.change, "settle_error": st.error, "settled": st.settled,
                "psi_fit_last": self.psi_fit_last, "psi_fit_change": self.psi_fit_change,
                "psi_front_last": self.psi_front_last, "thickness_last": self.thickness_last,
                "speed_last": self.speed_last,
                "psi_active_deg": None if self.active is None else self.active.psi_deg,
                "psi_active_settled": None if self.active is None else self.active.settled}


def _last(x: np.ndarray) -> float | None:
    ok = np.isfinite(x)
    return float(x[ok][-1]) if ok.any() else None


def reading(run: R.CachedRun, resolution_error: float, kind: str | None = None) -> Reading:
    """Every reading of one run.

    Args:
        run: the cached run.
        resolution_error: the growth angle's resolution error (degrees).
        kind: the run's type (default: :func:`verification.studies.specs.kind_of`).

    Returns:
        The :class:`Reading`.
    """
    p = run.spec.params
    r = rows_of(run)
    kind = S.kind_of(run)[0] if kind is None else kind
    st = settling(r, resolution_error)
    tail = (r.travel >= st.travel_max - WINDOW) & np.isfinite(r.psi_fit)
    change = float(np.ptp(r.psi_fit[tail])) if tail.sum() >= 2 else None
    last = r.travel >= st.travel_max - WINDOW
    speed = (dg.fit_line(r.t[last], r.travel[last]).slope if last.sum() >= 3 else None)
    return Reading(float(p.delta0), float(p.h0), float(p.trigger.a0), float(p.trigger.width),
                   band_position(float(p.delta0), float(p.h0)), kind, st, _last(r.psi_fit),
                   change, _last(r.psi_front), _last(r.thickness), speed,
                   settling(r, resolution_error, r.active_width), r)


# --------------------------------------------------------------------------- resolution
@dataclass(frozen=True)
class Resolution:
    """Point A's growth angle at the paper's spacings (400 x 200), for the resolution error.

    Attributes:
        dxs: the spacings, coarsest first.
        psi: the growth angle over :data:`RESOLUTION_TRAVEL` at each.
        psi_fit: the diagnostics' fitted psi when the front has run ``specs.TRAVEL``.
    """

    dxs: tuple[float, ...]
    psi: tuple[float, ...]
    psi_fit: tuple[float, ...]

    @property
    def error(self) -> float:
        """The growth angle's resolution error: coarsest minus finest, absolute."""
        return abs(self.psi[0] - self.psi[-1])

    @property
    def fit_error(self) -> float:
        """The same for the fitted psi."""
        return abs(self.psi_fit[0] - self.psi_fit[-1])


def resolution() -> Resolution:
    """The growth angle of point A's paper runs (cached) over :data:`RESOLUTION_TRAVEL`.

    Returns:
        The :class:`Resolution`.

    Raises:
        RuntimeError: a run has too few rows in the travel window.
    """
    runs = S.paper_runs("A")
    lo, hi = RESOLUTION_TRAVEL
    gs = [growth_angle((r := rows_of(run)).travel, r.width, lo, hi) for run in runs]
    if any(g is None for g in gs):
        raise RuntimeError(f"point A's paper runs: too few rows in travel {lo:g}-{hi:g}")
    fits = [S.psi_at_travel(run)["psi_deg"] for run in runs]
    return Resolution(tuple(run.spec.params.dx for run in runs),
                      tuple(g.psi_deg for g in gs), tuple(fits))


# --------------------------------------------------------------------------- laws
def fit_laws(x: np.ndarray, y: np.ndarray, err: np.ndarray, x_lo: float) -> dict:
    """Weighted fits of ``psi(delta0)``: constant, linear ``a + b x``, power ``c (x - x_lo)^p``.

    Args:
        x: the values of delta0.
        y: the angles.
        err: their errors (absolute).
        x_lo: the lower end of the range, the power law's origin.

    Returns:
        ``n`` and, where there are enough points, ``constant`` (the weighted mean),
        ``linear`` and ``power``, each with standard errors, chi-square, dof, p-value and
        ``within_errors`` (p-value at least :data:`FIT_P_MIN`).
    """
    from scipy import optimize, stats

    x, y, err = (np.asarray(v, dtype=float) for v in (x, y, err))
    n = x.size
    out: dict = {"n": n}
    w = 1 / err**2

    def verdict(chi2: float, dof: int) -> dict:
        p = float(stats.chi2.sf(chi2, dof)) if dof > 0 else math.nan
        return {"chi2": float(chi2), "dof": dof, "p": p,
                "within_errors": bool(dof > 0 and p >= FIT_P_MIN)}

    if n >= 2:
        mean = float(np.sum(w * y) / np.sum(w))
        out["constant"] = {"value": mean, "se": float(1 / math.sqrt(np.sum(w))),
                           **verdict(float(np.sum(w * (y - mean) ** 2)), n - 1)}
    if n >= 3:
        A = np.vstack([np.ones(n), x]).T
        cov = np.linalg.inv(A.T @ (A * w[:, None]))
        a, b = cov @ (A.T @ (w * y))
        chi2 = float(np.sum(w * (y - a - b * x) ** 2))
        out["linear"] = {"a": float(a), "b": float(b), "a_se": float(math.sqrt(cov[0, 0])),
                         "b_se": float(math.sqrt(cov[1, 1])), **verdict(chi2, n - 2)}
        if np.all(x > x_lo) and np.all(y > 0):
            out["power"] = _power_fit(x - x_lo, y, err, optimize, verdict)
            out["power"]["x_lo"] = x_lo
    return out


def _power_fit(u: np.ndarray, y: np.ndarray, err: np.ndarray, optimize, verdict) -> dict:
    """c u^p by least squares weighted by err, started from the log-log line; the covariance
    from the weighted Jacobian at the optimum (errors absolute)."""
    p0 = loglog_slope(u, y)  # the log-log line's slope; its intercept through the means
    c0 = math.exp(float(np.mean(np.log(y)) - p0 * np.mean(np.log(u))))
    res = optimize.least_squares(lambda q: (q[0] * u ** q[1] - y) / err, (c0, p0),
                                 method="lm")
    if not res.success:
        return {"failed": res.message}
    c, p = res.x
    jac = np.vstack([u**p, c * u**p * np.log(u)]).T / err[:, None]
    cov = np.linalg.inv(jac.T @ jac)
    chi2 = float(np.sum(res.fun**2))
    return {"c": float(c), "p_exp": float(p), "c_se": float(math.sqrt(cov[0, 0])),
            "p_exp_se": float(math.sqrt(cov[1, 1])), **verdict(chi2, u.size - 2)}


def line_law(readings: list[Reading], x_lo: float) -> dict:
    """The laws over the settled, triangular readings of one line.

    Args:
        readings: the line's readings.
        x_lo: the lower end of the line's range in delta0.

    Returns:
        :func:`fit_laws` of the points, with ``points`` ``[delta0, psi, error]``.
    """
    pts = sorted((r.delta0, r.settle.psi_deg, r.settle.psi_error) for r in readings
                 if r.kind == "triangular" and r.settle.settled)
    if not pts:
        return {"n": 0, "points": []}
    x, y, e = (np.array(v) for v in zip(*pts, strict=True))
    return {**fit_laws(x, y, e, x_lo), "points": [list(p) for p in pts]}


# --------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class Study:
    """Every reading of the study (:func:`study`).

    Attributes:
        variant: the scale variant.
        domain: ``(Lx, Ly)``.
        t_end: the runs' end time.
        resolution: the :class:`Resolution`.
        h0_line: the readings at ``h0 = H0_LINE``.
        band_line: the readings at band position :data:`Q_BAND`.
        triggers: the readings of point A under :data:`TRIGGERS`.
        band_h0: the range of delta0 of the band at ``h0 = H0_LINE`` (theory).
        wall_s: the summed wall time of the study's runs.
    """

    variant: str
    domain: tuple[float, float]
    t_end: float
    resolution: Resolution
    h0_line: tuple[Reading, ...]
    band_line: tuple[Reading, ...]
    triggers: tuple[Reading, ...]
    band_h0: tuple[float, float]      # delta0 band at h0 = H0_LINE (theory)
    wall_s: float = 0.0               # summed wall time of the study's runs

    def laws(self) -> dict:
        """The laws of both lines.

        Returns:
            ``{"h0": line_law, "band": line_law}``.
        """
        return {"h0": line_law(list(self.h0_line), self.band_h0[0]),
                "band": line_law(list(self.band_line), 1.0)}


def delta_band(h0: float) -> tuple[float, float]:
    """The range of delta0 in which a layer of depth h0 is bistable (theory).

    Args:
        h0: the layer's depth.

    Returns:
        ``(delta_lo, delta_hi)`` with ``h_s(delta_lo) = h0 = h_c(delta_hi)`` (both fall
        with delta0 on ``(1, 2)``).
    """
    from scipy.optimize import brentq

    lo = brentq(lambda d: av.bistable_band(d)[0] - h0, 0.5 + 1e-6, 2.0, xtol=1e-10)
    hi = brentq(lambda d: av.bistable_band(d)[1] - h0, 1.0 + 1e-9, 2.0, xtol=1e-10)
    return float(lo), float(hi)


def _spread_specs(specs: list[R.RunSpec]) -> list[R.RunSpec]:
    out = {s.path(): s for sp in specs for s in (S.spread_spec(sp.params),
                                                 S.spread_spec(sp.params, dx=2 * sp.params.dx))}
    return list(out.values())


def run_specs(specs: list[R.RunSpec]) -> list[R.CachedRun]:
    """Run the study's runs (missing ones in parallel, one per core) and their spreading references.

    Args:
        specs: the runs.

    Returns:
        The cached runs, in the order of ``specs``.
    """
    refs = _spread_specs(specs)
    R.run_all(refs + [s for s in specs if not s.path().exists()])
    return [R.run(s, progress=False) for s in specs]


@lru_cache(maxsize=2)
def study(var: str | None = None) -> Study:
    """Run (or read) the variant's runs and take every reading.

    Args:
        var: the variant (default: the one in force).

    Returns:
        The :class:`Study`.
    """
    var = var or variant()
    fam = study_specs(var)
    flat = [s for v in fam.values() for s in v]
    runs = dict(zip([s.path() for s in flat], run_specs(flat), strict=True))
    res = resolution()

    def reads(key: str) -> tuple[Reading, ...]:
        return tuple(reading(runs[s.path()], res.error) for s in fam[key])

    wall = sum(float(r.stats["wall_s"]) for r in runs.values())
    return Study(var, DOMAIN[var], T_END[var], res, reads("h0"), reads("band"),
                 reads("trigger"), delta_band(H0_LINE), wall)


def trigger_agreement(rows: list[dict]) -> dict:
    """Whether the settled psi of the triggers agree.

    Args:
        rows: :meth:`Reading.as_dict` of each trigger.

    Returns:
        The counts, the settled angles and their spread, the worst pairwise difference over
        the hypot of the two errors, and ``agree`` (worst at most 1).
    """
    ok = [r for r in rows if r["settled"] and r["kind"] == "triangular"]
    pairs = [(a, b) for i, a in enumerate(ok) for b in ok[i + 1:]]
    worst = max((abs(a["psi_deg"] - b["psi_deg"]) / math.hypot(a["psi_error"], b["psi_error"])
                 for a, b in pairs), default=None)
    psis = [r["psi_deg"] for r in ok]
    return {"n": len(rows), "n_settled": len(ok), "psi": psis,
            "spread": max(psis) - min(psis) if psis else None, "worst_ratio": worst,
            "agree": bool(worst is not None and worst <= 1.0)}
