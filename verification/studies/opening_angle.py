"""The opening angle psi of the triangular trace (Fig. 2 inset of Aranson & Tsimring 2001) on
long domains, where it can settle: the study that the ``opening-angle`` claim judges and the
``opening-angle`` figure draws (issue 12, item 2). Registers no claim.

Runs (Eqs. 12-13, alpha = 0.15, beta = 0.25 as in the inset; cached through
:mod:`verification.studies.runs`; inflow-outflow in x, periodic in y, dx = dy = DX): a domain
LX x LY with the trigger TRIGGER_X downhill of the inflow and at mid-width, to T_END, rows
every DIAG_EVERY. Three families:

  * the h0 line: h0 = H0_LINE (point A's layer), delta0 in DELTAS_H0 over the triangular
    range h_s(delta0) < 3 < h_c(delta0) and just beyond it, trigger LINE_TRIGGER;
  * the band line: h0 = h_s + Q_BAND (h_c - h_s) at each delta0 in DELTAS_Q (a fixed place in
    the bistable band; Q_BAND = 0.4 passes within 0.01 of point A), trigger LINE_TRIGGER;
  * triggers: point A (delta0 = 1.2, h0 = 3) with each (a0, width) of TRIGGERS.

LINE_TRIGGER is the wide trigger of the sweeps (a0 = 1, width 15): the default one (width 5)
dies for delta0 <= 1.18 at h0 = 3 (verification.studies.specs.sweep), the wide one nucleates
from delta0 = 1.14 on.

Readings along the travel s = (lower edge of A > A_TOL) - x_trigger, from the diagnostic rows
(:func:`readings_of`), kept only while the front is OUTFLOW_MARGIN inside the outflow and the
active set Y_MARGIN inside the y boundary on each side:
  * the growth angle (judged): the trace of a wedge of opening psi whose front has run s is
    W(s) = W_0 + 2 s tan(psi/2) wide (W: the widest column of the trace, h below h0 by half
    the dip; numerics.avalanche.diagnostics.trace_width), so psi = 2 atan(W'(s) / 2) from a
    line fit of W against s over a WINDOW of travel (:func:`growth_angle`). The trigger only
    shifts W_0; psi is the local opening far from it. The standard error is the fit's.
  * the same growth angle of the active set's y extent (A > A_TOL: the flowing front, whose
    width the trace keeps behind it), reported: it is not widened by the trigger's own dip,
    which is the widest part of the trace until the avalanche's trace outgrows it (for the
    wide LINE_TRIGGER near the lower end of the range, over the first ~250 of travel);
  * the fitted angle psi_deg of the diagnostics (edge lines fitted on the trace's middle 60
    %, numerics.avalanche.diagnostics.opening_angle) and its front half psi_deg +
    psi_curvature_deg / 2 (the curvature is front-half minus tip-half psi; the whole-range
    fit is about their mean), reported: on a trace whose edges bend into a bulb behind the
    front (delta0 >= 1.23, curvature down to -67 deg) the fitted angle falls with travel
    while the trace keeps widening at a fixed rate, so it measures the shape of the bulb, not
    the opening.

Settled (:func:`settling`; fixed before the production runs, after one exploratory pair of
runs at delta0 = 1.2 and 1.26 on 600 x 300, docstring of verification.claims.avalanches): the
growth angles over the last two adjacent windows of WINDOW travel differ by less than their
error, hypot(resolution error, both fit errors). The settled psi is that of the last window.

Resolution error of the growth angle (:func:`resolution`): point A's paper runs (400 x 200 at
dx = 1, 1/2, 1/3, verification.studies.specs.paper_runs, cached) over the travel window
RESOLUTION_TRAVEL: |psi(dx = 1) - psi(dx = 1/3)|, the error of a dx = 1 value (the finest as
reference; a lower bound where the finest is not converged).

Laws (:func:`fit_laws`): psi(delta0) weighted by the errors, linear a + b delta0 and a power
law c (delta0 - delta_lo)^p in the distance to the range's lower end (h0 line: h_s(delta_lo)
= 3; band line: delta_lo = 1, where the band opens); "within errors" = chi-square p-value >=
FIT_P_MIN.

Variants (:mod:`verification.studies.scale`): quick (``make reproduce``: a shorter domain,
three delta0 per line, three triggers) and full (AVALANCHES_FULL=1).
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
#: the quick lists before commit e3559b9 (2026-12-17), which moved them clear of the wide
#: trigger's dip after the runs had been seen; the quick verdict under them (computed
#: 2026-12-24 with the same judge: psi settled at 1 of 3 delta0 of each line)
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
    return scale.variant()


# --------------------------------------------------------------------------- specs
def band_h0(delta0: float, q: float = Q_BAND) -> float:
    """h0 at band position q: h_s + q (h_c - h_s) (theory, Eqs. 7-8)."""
    h_s, h_c = av.bistable_band(delta0)
    return h_s + q * (h_c - h_s)


def band_position(delta0: float, h0: float) -> float:
    h_s, h_c = av.bistable_band(delta0)
    return (h0 - h_s) / (h_c - h_s) if math.isfinite(h_c) else math.nan


def long_spec(delta0: float, h0: float, trigger: tuple[float, float] = LINE_TRIGGER,
              var: str | None = None) -> R.RunSpec:
    """One run of the study: the variant's domain at DX, trigger (a0, width) at TRIGGER_X."""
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
    """The runs of each family (the trigger family shares point A's LINE_TRIGGER run)."""
    var = var or variant()
    return {"h0": [long_spec(d, H0_LINE, var=var) for d in DELTAS_H0[var]],
            "band": [long_spec(d, round(band_h0(d), 5), var=var) for d in DELTAS_Q[var]],
            "trigger": [long_spec(*POINT_A, trigger=t, var=var) for t in TRIGGERS[var]]}


# --------------------------------------------------------------------------- readings
@dataclass(frozen=True)
class Rows:
    """The usable diagnostic rows of one run along the travel s (NaN where undefined)."""

    travel: np.ndarray
    width: np.ndarray        # widest trace column
    psi_fit: np.ndarray      # diagnostics' psi_deg
    psi_fit_se: np.ndarray
    psi_front: np.ndarray    # psi_deg + psi_curvature_deg / 2
    t: np.ndarray
    thickness: np.ndarray    # front thickness max h - h0
    active_width: np.ndarray  # y extent of the active set A > A_TOL


def usable_rows(rows: list[dict], x_trigger: float, Lx: float, Ly: float) -> Rows:
    """Rows with a front and a trace, the front OUTFLOW_MARGIN inside the outflow, the active
    set Y_MARGIN inside the y boundaries; travel strictly increasing (the front moves)."""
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
    p = run.spec.params
    return usable_rows(run.rows, R.trigger_xy(p)[0], p.Lx, p.Ly)


@dataclass(frozen=True)
class Growth:
    """psi = 2 atan(W'/2) from a line fit of the trace width over the travel [lo, hi]."""

    psi_deg: float
    se_deg: float
    lo: float
    hi: float
    n: int


def growth_angle(travel: np.ndarray, width: np.ndarray, lo: float, hi: float) -> Growth | None:
    """The growth angle over the travel window [lo, hi]; None with fewer than
    MIN_WINDOW_POINTS rows there. d psi / d W' = 1 / (1 + W'^2 / 4) propagates the error."""
    sel = (travel >= lo) & (travel <= hi) & np.isfinite(width)
    if sel.sum() < MIN_WINDOW_POINTS:
        return None
    f = dg.fit_line(travel[sel], width[sel])
    psi = 2 * math.atan(f.slope / 2)
    se = f.slope_se / (1 + f.slope**2 / 4)
    return Growth(math.degrees(psi), math.degrees(se), float(lo), float(hi), int(sel.sum()))


def growth_profile(r: Rows, step: float = WINDOW / 3) -> list[Growth]:
    """Growth angles over windows of WINDOW travel ending every ``step`` of travel (for the
    figure: psi against travel)."""
    if r.travel.size == 0:
        return []
    ends = np.arange(r.travel[0] + WINDOW, r.travel[-1] + 1e-9, step)
    return [g for e in ends if (g := growth_angle(r.travel, r.width, e - WINDOW, e))]


@dataclass(frozen=True)
class Settling:
    """The last two adjacent windows of WINDOW travel: their growth angles and the test."""

    last: Growth | None
    previous: Growth | None
    resolution_error: float
    travel_max: float

    @property
    def change(self) -> float | None:
        if self.last is None or self.previous is None:
            return None
        return self.last.psi_deg - self.previous.psi_deg

    @property
    def error(self) -> float | None:
        if self.last is None or self.previous is None:
            return None
        return math.hypot(self.resolution_error, self.last.se_deg, self.previous.se_deg)

    @property
    def settled(self) -> bool:
        return self.change is not None and abs(self.change) < self.error

    @property
    def psi_deg(self) -> float | None:
        return None if self.last is None else self.last.psi_deg

    @property
    def psi_error(self) -> float | None:
        """The settled value's error: hypot(resolution error, its fit error)."""
        return None if self.last is None else math.hypot(self.resolution_error,
                                                         self.last.se_deg)


def settling(r: Rows, resolution_error: float, width: np.ndarray | None = None) -> Settling:
    """Growth angles of the trace width (or of ``width``, e.g. the active set's y extent) over
    [s_max - WINDOW, s_max] and [s_max - 2 WINDOW, s_max - WINDOW] (None for a window that
    starts before the first usable row)."""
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
    """One run's psi: type, settling of the growth angle, and the fitted-angle readings."""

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
    """The growth angle over RESOLUTION_TRAVEL at point A at dx = PAPER_DXS (400 x 200), and
    the diagnostics' fitted psi when the front has run TRAVEL (the old reading)."""

    dxs: tuple[float, ...]
    psi: tuple[float, ...]
    psi_fit: tuple[float, ...]

    @property
    def error(self) -> float:
        return abs(self.psi[0] - self.psi[-1])

    @property
    def fit_error(self) -> float:
        return abs(self.psi_fit[0] - self.psi_fit[-1])


def resolution() -> Resolution:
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
    """Weighted fits of psi(delta0): linear a + b x and power c (x - x_lo)^p, with standard
    errors (from the stated errors, absolute), chi-square, dof, p-value, within_errors; and
    the constant (weighted mean) for the 'constant within error' test."""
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
    """The laws over the settled, triangular readings of one line."""
    pts = sorted((r.delta0, r.settle.psi_deg, r.settle.psi_error) for r in readings
                 if r.kind == "triangular" and r.settle.settled)
    if not pts:
        return {"n": 0, "points": []}
    x, y, e = (np.array(v) for v in zip(*pts, strict=True))
    return {**fit_laws(x, y, e, x_lo), "points": [list(p) for p in pts]}


# --------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class Study:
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
        return {"h0": line_law(list(self.h0_line), self.band_h0[0]),
                "band": line_law(list(self.band_line), 1.0)}


def delta_band(h0: float) -> tuple[float, float]:
    """(delta_lo, delta_hi) with h_s(delta_lo) = h0 = h_c(delta_hi) (theory; h_s and h_c both
    fall with delta0 on (1, 2))."""
    from scipy.optimize import brentq

    lo = brentq(lambda d: av.bistable_band(d)[0] - h0, 0.5 + 1e-6, 2.0, xtol=1e-10)
    hi = brentq(lambda d: av.bistable_band(d)[1] - h0, 1.0 + 1e-9, 2.0, xtol=1e-10)
    return float(lo), float(hi)


def _spread_specs(specs: list[R.RunSpec]) -> list[R.RunSpec]:
    out = {s.path(): s for sp in specs for s in (S.spread_spec(sp.params),
                                                 S.spread_spec(sp.params, dx=2 * sp.params.dx))}
    return list(out.values())


def run_specs(specs: list[R.RunSpec]) -> list[R.CachedRun]:
    """The runs (missing ones in parallel, one per core) and their spreading references."""
    refs = _spread_specs(specs)
    R.run_all(refs + [s for s in specs if not s.path().exists()])
    return [R.run(s, progress=False) for s in specs]


@lru_cache(maxsize=2)
def study(var: str | None = None) -> Study:
    """Run (or read) the variant's runs and take every reading."""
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
    """Settled psi of each trigger (Reading.as_dict rows): they agree if every pairwise
    difference lies within hypot of the two errors."""
    ok = [r for r in rows if r["settled"] and r["kind"] == "triangular"]
    pairs = [(a, b) for i, a in enumerate(ok) for b in ok[i + 1:]]
    worst = max((abs(a["psi_deg"] - b["psi_deg"]) / math.hypot(a["psi_error"], b["psi_error"])
                 for a, b in pairs), default=None)
    psis = [r["psi_deg"] for r in ok]
    return {"n": len(rows), "n_settled": len(ok), "psi": psis,
            "spread": max(psis) - min(psis) if psis else None, "worst_ratio": worst,
            "agree": bool(worst is not None and worst <= 1.0)}
