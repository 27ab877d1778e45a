"""Trigger-sensitivity and resolution studies of the A-h avalanche model (Eqs. 12-13).

Runs :mod:`numerics.avalanche` on reduced domains/grids and summarises each run with
:mod:`numerics.avalanche.diagnostics`. Model as simulated: A_t = lambda(h) A + lap A +
b(delta) A^2 - (3/4) A^3 (Eq. 12), h_t = -alpha d_x(h^3 A) (Eq. 13), delta = delta0 - beta h_x,
x downhill, inflow-outflow in x, periodic in y.

Triggers (:func:`triggered_state`): an A bump a0 exp(-r^2 / w^2) at (Lx/4, Ly/2) (the
simulator's TriggerSpec), optionally plus an h bump dh exp(-r^2 / wh^2) at the same place
(adds mass; with a small A seed it tests whether a locally thick layer, h > h_c, destabilises
by itself).

Per run (:func:`run_case`), at each snapshot: A max; the upper (min x, uphill) and lower
(max x, downhill) edges of the active set A > a_tol (``avalanche_extent``, a_tol fixed at
A_TOL = 0.02 absolute, so that runs are comparable); the trace area (h < h0 - tol, tol = half
the dip, ``trace``); max h - h0. Classification by ``classify_evidence`` on the snapshots.

Findings (2026-12-12, scheme if-ssprk2, inflow-outflow in x; A_TOL = 0.02; "up"/"lo" are the
upper (uphill) / lower (downhill) x edges of A > A_TOL, trigger at x_t = Lx/4; raw numbers from
``python -m verification.studies.triggers OUT.json`` and :func:`paper_cases`):

1. Trigger sensitivity, 200 x 100 domain (x_t = 50), t <= 60; dx = 1 and dx = 1/2 give the
   same class in every case and numbers within a few per cent.
   Point A (h_s = 2.64 < h0 = 3 < h_c = 3.51):
     a0=1, w=5:      ridge at once (max h - h0 = 3.85 at t = 10, A max 1 -> 0.15 -> 0.07 at
                     t = 20), then sustained: A max 0.096/0.103 (dx 1/0.5) at t = 60, lo
                     74 -> 100 (0.64/time), up 54 -> 73 (moves downhill), trace ~ 256.
     a0=0.3, w=5:    dies (A max 0.011 at t = 60, no cell above A_TOL after t = 40).
     a0=0.3, w=15:   sustained and growing: A max 0.23/0.27, max h - h0 = 6.9, lo 82 -> 123-127
                     (~1.0/time), trace 1530-1610 at t = 60.
     a0=0.15, w=20:  sustained: A max 0.11, max h - h0 = 3.7-3.9, lo 77 -> 99-100.
     a0=0.05, w=10:  dies (A max 3e-4 at t = 60).
     h bump dh=1, wh=10 (h = 4 > h_c) + A seed 0.02: marginal, A max 0.022 -> 0.026 over
                     t = 10-60 (just above A_TOL), lo 55 -> 68.
     h bump dh=2 (h = 5) + seed 0.02: self-destabilises: A max 0.04 -> 0.20-0.21, max h - h0
                     = 6.0-6.1, lo 60 -> 96-98 at t = 60 (an avalanche without an A trigger).
   Point B (h_s = 2.98 < h0 = 5.5 < h_c = 5.94, near h_c):
     a0=1, w=5 / 0.3, 15 / 0.15, 20: 'uphill': A max -> 0.86-0.91 (near A+ = 1.04), the upper
                     edge moves uphill at ~0.4/time (a0=1: 34.6 -> 13.3 over t = 10-60) while
                     the lower edge moves downhill at 1.1-1.7/time; max h - h0 = 12-14.
     a0=0.3, w=5:    weak: A max 0.2 -> 0.05-0.06, compact patch (classifier: 'triangular').
     a0=0.05, w=10:  dies.  h bump dh=1 (h = 6.5 > h_c, lambda = +0.012): dies (A 0.011 at
                     t = 60).  dh=2 + seed: slow growth, A max 0.021 -> 0.031 (marginal).
   So the outcome depends on the trigger: a nucleus must exceed a threshold in amplitude x
   width (a0 = 0.3 dies at w = 5, survives at w = 15); above it the type (A: downhill ridge;
   B: uphill balloon) does not depend on the trigger.

2. Resolution. 100 x 50 domain, t = 10 and 20, default trigger, dx = 1, 1/2, 1/3: every
   quantity agrees within 7.5 % between dx = 1 and 1/3 (A max 5-7.5 % at point A, 0.2-0.4 % at
   B; edges 0.1-3 %; max h - h0 2-6 %; trace area 0.5-1 %). Observed orders
   (:func:`numerics.support.three_point_order`): the downhill edge (a shock of
   h_t + (alpha h^3 A)_x = 0) 0.6-0.7, uphill edge and B's A max 1.7-2.6; point A's A max at
   t = 20 is not in the asymptotic range (p = 0.23).
   Longer, 200 x 100, dx = 1, 1/2, 1/3: point A at t = 100: A max 0.148/0.168/0.179 (p = 0.14,
   not asymptotic), lo 130.7/135.2/137.2 (p = 0.40, Richardson estimate 149), up 95.3/97.0/97.8,
   max h - h0 5.62/5.89/5.97 (p = 1.3), trace 260 at all three; point B at t = 60: A max
   0.864/0.876/0.881 (p = 0.9), up 13.32/13.18/13.16 (p = 2.2), lo 125.2/133.1/136.7 (p = 0.46,
   estimate 154), trace 3060/3244/3320. So the downhill front position and A max in the
   growth phase are NOT converged even at dx = 1/3 (the front advances faster on finer grids;
   observed order ~0.5, a shock resolved over a few cells), while the classes, the uphill
   edge and the thickness are robust. Paper domain 400 x 200 at point A: dx = 1 vs 1/2 agree
   to t = 100 (A max 0.148/0.168, lo 181/185); the growth phase amplifies the gap (t = 200:
   A max 0.405/0.501, lo 305/330). Point B, 400 x 200: dx = 1 vs 1/2, up 46.5/46.2 at t = 100
   and 10.8/10.2 at t = 180; lo 249/273 at t = 100. Both resolutions sustain the avalanche at
   point A: the reported dx = 1 vs 1/3 disagreement about A sustaining an avalanche is not
   reproduced with this simulator and the default trigger (same class at every dx tried).

3. What the model does (Eqs. 12-13 as written, x downhill, flux +alpha h^3 A, delta = delta0 -
   beta h_x), paper domain 400 x 200, dx = 1, default trigger:
   Point A: after the initial pile-up (t < 10) a compact ridge (trace ~ 260, A ~ 0.07-0.2)
   creeps downhill for t ~ 10-125 at 0.6-1.0/time, accelerating; from t ~ 125 it grows (A max
   0.26 at t = 150, 0.53 at t = 250; max h - h0 = 15.7) and leaves a wedge-shaped trace of
   decreased h (h_min ~ 1.9) from the trigger to the front, opening angle psi (summary) 11 deg
   at t = 150 to 16.5 deg at t = 250; the trace widths at t = 250 are 16 at x = 110 and 56 at
   x = 300. The active zone is only the crescent front with a thick rim; its upper edge moves
   downhill (108 -> 286). This matches the paper's Fig. 4 description (triangular trace,
   downhill only, thickened front). Caveat: the front reaches the outflow x = 400 at t ~ 250.
   Point B: a balloon-shaped avalanche that expands uphill (upper edge 80 -> 11 over t =
   20-180, ~0.43/time), laterally and downhill (lo 128 -> 400 by t = 180), A ~ 1 in the whole
   zone (82 % of the domain above A_TOL at t = 180), thick front (max h - h0 up to 23); the
   whole zone is in motion, as in the paper's Fig. 5 description. Caveat: by t = 180 it fills
   the domain (reaches x = 0, x = 400 and wraps in y); the paper's t = 180 frame is therefore
   boundary-affected in this setting.
"""

from __future__ import annotations

import math
import sys
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

from numerics import avalanche as av
from numerics.avalanche import classify as cl
from numerics.avalanche import diagnostics as dg
from numerics.avalanche.simulator import Simulator, initial_state
from numerics.support import atomic_write_json

A_TOL = 0.02


@dataclass(frozen=True)
class Case:
    """One study run: point ('A'/'B'), A trigger (a0, w), optional h bump (dh, wh), grid."""

    point: str
    a0: float = 1.0
    w: float = 5.0
    dh: float = 0.0
    wh: float = 10.0
    Lx: float = 200.0
    Ly: float = 100.0
    dx: float = 1.0
    t_end: float = 60.0
    n_snap: int = 6

    def params(self) -> av.AvalancheParams:
        """AvalancheParams of the case (band warning silenced: points A, B are in-band)."""
        nx, ny = int(round(self.Lx / self.dx)), int(round(self.Ly / self.dx))
        trig = av.TriggerSpec(a0=self.a0, width=self.w)
        return av.AvalancheParams.at_point(self.point, Lx=self.Lx, Ly=self.Ly, nx=nx, ny=ny,
                                           trigger=trig, check_band=False)


@dataclass
class CaseResult:
    """Per-snapshot diagnostics of a Case (lists over ``t``) and its classification."""

    case: Case
    t: list[float] = field(default_factory=list)
    a_max: list[float] = field(default_factory=list)
    upper: list[float] = field(default_factory=list)
    lower: list[float] = field(default_factory=list)
    trace_area: list[float] = field(default_factory=list)
    dh_max: list[float] = field(default_factory=list)
    psi_deg: list[float] = field(default_factory=list)
    front_x: list[float] = field(default_factory=list)
    n_secondary: list[int] = field(default_factory=list)
    kind: str = "none"
    reason: str = ""
    mass_drift: float = 0.0
    n_steps: int = 0

    def as_dict(self) -> dict:
        """The fields as a dict (written by :func:`write_json`, NaN as "nan")."""
        return asdict(self)


def triggered_state(case: Case) -> av.State:
    """Initial state: h = h0 + dh exp(-r^2/wh^2), A = a0 exp(-r^2/w^2) at (Lx/4, Ly/2)."""
    p = case.params()
    s = initial_state(p)
    if case.dh == 0.0:
        return s
    x, y = p.x(), p.y()
    r2 = (x[None, :] - 0.25 * p.Lx) ** 2 + (y[:, None] - 0.5 * p.Ly) ** 2
    return av.State(s.t, s.A, s.h + case.dh * np.exp(-r2 / case.wh**2))


def _snapshot_row(res: CaseResult, st: av.State, grid: dg.FieldGrid, h0: float,
                  trig: tuple[float, float]) -> None:
    """Append the diagnostics of one snapshot (:func:`numerics.avalanche.diagnostics.summary`)."""
    sm = dg.summary(st.h, st.A, h0, grid, trig, A_TOL)

    def num(v: float | int | None) -> float:
        return math.nan if v is None else float(v)

    res.t.append(float(st.t))
    res.a_max.append(float(st.A.max()))
    res.upper.append(num(sm["upper_edge"]))
    res.lower.append(num(sm["lower_edge"]))
    res.trace_area.append(num(sm["trace_area"]))
    res.dh_max.append(float(st.h.max() - h0))
    res.psi_deg.append(num(sm["psi_deg"]))
    res.front_x.append(num(sm["front_x"]))
    res.n_secondary.append(int(sm["n_secondary"]))


def run_case(case: Case) -> CaseResult:
    """Run a Case to t_end with n_snap equally spaced snapshots and summarise it."""
    p = case.params()
    sim = Simulator(p)
    s0 = triggered_state(case)
    times = np.linspace(case.t_end / case.n_snap, case.t_end, case.n_snap)
    run = sim.run(s0, case.t_end, save_at=list(times))
    grid = dg.FieldGrid.cell_centred(p.Lx, p.Ly, p.nx, p.ny)
    res = CaseResult(case, n_steps=run.n_steps)
    trig = (0.25 * p.Lx, 0.5 * p.Ly)
    snaps = run.states()
    for st in snaps:
        _snapshot_row(res, st, grid, p.h0, trig)
    m0 = sim.mass(s0)
    res.mass_drift = float(abs(sim.mass(run.final) + run.outflow - m0) / m0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ev = cl.classify_evidence(snaps, run.t, grid, p.h0, trig, a_tol=A_TOL)
    res.kind, res.reason = str(ev.kind), ev.reason
    return res


def trigger_cases(point: str, dx: float = 1.0, t_end: float = 60.0) -> list[Case]:
    """The trigger-sensitivity set: A bumps (a0, w) and h bumps with a small A seed."""
    a_trig = [(1.0, 5.0), (0.3, 5.0), (0.3, 15.0), (0.15, 20.0), (0.05, 10.0)]
    cases = [Case(point, a0, w, dx=dx, t_end=t_end) for a0, w in a_trig]
    cases += [Case(point, 0.02, 10.0, dh=dh, wh=10.0, dx=dx, t_end=t_end) for dh in (1.0, 2.0)]
    return cases


def resolution_cases(point: str, dxs: tuple[float, ...] = (1.0, 0.5, 1 / 3),
                     t_end: float = 20.0) -> list[Case]:
    """Same default trigger on a 100 x 50 domain at each dx, to t_end."""
    return [Case(point, Lx=100.0, Ly=50.0, dx=dx, t_end=t_end, n_snap=4) for dx in dxs]


def paper_cases(dxs: tuple[float, ...] = (1.0, 0.5)) -> list[Case]:
    """Paper-size domain 400 x 200, default trigger: A to t = 250, B to t = 180 (dt 25, 20)."""
    return ([Case("A", dx=dx, Lx=400.0, Ly=200.0, t_end=250.0, n_snap=10) for dx in dxs]
            + [Case("B", dx=dx, Lx=400.0, Ly=200.0, t_end=180.0, n_snap=9) for dx in dxs])


def format_row(r: CaseResult) -> str:
    """One table line: case, then per-snapshot A max / edges / area / dh and the class."""
    c = r.case

    def f(v: float) -> str:
        return "nan" if math.isnan(v) else f"{v:.3g}"

    head = (f"{c.point} dx={c.dx:.3g} a0={c.a0:g} w={c.w:g} dh={c.dh:g}")
    cols = [f"t={t:g}: Amax={f(a)} up={f(u)} lo={f(lo)} area={f(ar)} dh={f(d)} "
            f"psi={f(ps)} xf={f(xf)} nsec={ns}"
            for t, a, u, lo, ar, d, ps, xf, ns in zip(
                r.t, r.a_max, r.upper, r.lower, r.trace_area, r.dh_max, r.psi_deg, r.front_x,
                r.n_secondary, strict=True)]
    return head + f" -> {r.kind} (mass drift {r.mass_drift:.1e})\n    " + "\n    ".join(cols)


def write_json(path: str, results: list[CaseResult]) -> None:
    """Atomic JSON write of the results with the code version."""
    from verification.version import code_version

    payload = {"code_version": code_version(), "a_tol": A_TOL,
               "runs": [r.as_dict() for r in results]}
    atomic_write_json(path, payload, indent=1)


def main(argv: list[str] | None = None) -> int:
    """Run the trigger tables (points A, B; dx 1 and 1/2) and the resolution check."""
    argv = sys.argv[1:] if argv is None else argv
    out = argv[0] if argv else "trigger_studies.json"
    results = []
    for point in ("A", "B"):
        for dx in (1.0, 0.5):
            for c in trigger_cases(point, dx):
                results.append(run_case(c))
                print(format_row(results[-1]), flush=True)
        for c in resolution_cases(point):
            results.append(run_case(c))
            print(format_row(results[-1]), flush=True)
    write_json(out, results)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
