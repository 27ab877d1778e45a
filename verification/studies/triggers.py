"""Trigger-sensitivity and resolution studies of the A-h avalanche model (Eqs. 12-13).

Runs :mod:`numerics.avalanche` on reduced domains and grids (a :class:`Case` each,
:func:`run_case`) and summarises each run with :mod:`numerics.avalanche.diagnostics` into a
:class:`CaseResult`: per snapshot A max, the upper (uphill) and lower (downhill) edges of the
active set A > A_TOL, the trace area, max h - h0, the opening angle, the front and the
secondary avalanches, then the type by
:func:`numerics.avalanche.classify.classify_evidence`. The trigger (:func:`triggered_state`)
is an A bump at (Lx/4, Ly/2), optionally plus an h bump at the same place, which adds mass and,
with a small A seed, tests whether a locally thick layer (h > h_c) destabilises by itself.
The case sets: :func:`trigger_cases`, :func:`resolution_cases`, :func:`paper_cases`;
``python -m verification.studies.triggers OUT.json`` runs the first two (:func:`main`). The
set-up and the findings are described in the docs page "Trigger sensitivity and resolution"
(docs/howto/studies/triggers.md).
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

__all__ = ["A_TOL", "Case", "CaseResult", "triggered_state", "run_case", "trigger_cases",
           "resolution_cases", "paper_cases", "format_row", "write_json", "main"]

A_TOL = 0.02


@dataclass(frozen=True)
class Case:
    """One study run: point, A trigger, optional h bump, grid.

    Attributes:
        point: 'A' or 'B' (the paper's parameters).
        a0: the amplitude of the A bump.
        w: the width of the A bump.
        dh: the amplitude of the h bump (0: none).
        wh: the width of the h bump.
        Lx: the domain's length (downhill).
        Ly: the domain's width.
        dx: the grid spacing.
        t_end: the end time.
        n_snap: the number of equally spaced snapshots.
    """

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
        """The parameters of the case (band warning silenced: points A, B are in-band).

        Returns:
            The :class:`numerics.avalanche.AvalancheParams`.
        """
        nx, ny = int(round(self.Lx / self.dx)), int(round(self.Ly / self.dx))
        trig = av.TriggerSpec(a0=self.a0, width=self.w)
        return av.AvalancheParams.at_point(self.point, Lx=self.Lx, Ly=self.Ly, nx=nx, ny=ny,
                                           trigger=trig, check_band=False)


@dataclass
class CaseResult:
    """Per-snapshot diagnostics of a :class:`Case` (lists over ``t``) and its classification.

    Attributes:
        case: the case.
        t: the snapshot times.
        a_max: A max.
        upper: the upper (uphill, min x) edge of A > A_TOL.
        lower: the lower (downhill, max x) edge.
        trace_area: the area of the trace (h below h0 by half the dip).
        dh_max: max h - h0.
        psi_deg: the opening angle of the trace.
        front_x: the place of the front.
        n_secondary: the number of secondary avalanches.
        kind: the type.
        reason: why.
        mass_drift: the relative error of the mass budget (mass + outflow).
        n_steps: the number of time steps.
    """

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
        """The fields as a dict (written by :func:`write_json`, NaN as "nan").

        Returns:
            :func:`dataclasses.asdict` of the result.
        """
        return asdict(self)


def triggered_state(case: Case) -> av.State:
    """The initial state of a case.

    Args:
        case: the case.

    Returns:
        h = h0 + dh exp(-r^2/wh^2), A = a0 exp(-r^2/w^2), centred at (Lx/4, Ly/2).
    """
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
    """Run a case to ``t_end`` with ``n_snap`` equally spaced snapshots and summarise it.

    Args:
        case: the case.

    Returns:
        The :class:`CaseResult`.
    """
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
    """The trigger-sensitivity set: A bumps (a0, w) and h bumps with a small A seed.

    Args:
        point: 'A' or 'B'.
        dx: the grid spacing.
        t_end: the end time.

    Returns:
        The cases on the 200 x 100 domain.
    """
    a_trig = [(1.0, 5.0), (0.3, 5.0), (0.3, 15.0), (0.15, 20.0), (0.05, 10.0)]
    cases = [Case(point, a0, w, dx=dx, t_end=t_end) for a0, w in a_trig]
    cases += [Case(point, 0.02, 10.0, dh=dh, wh=10.0, dx=dx, t_end=t_end) for dh in (1.0, 2.0)]
    return cases


def resolution_cases(point: str, dxs: tuple[float, ...] = (1.0, 0.5, 1 / 3),
                     t_end: float = 20.0) -> list[Case]:
    """The resolution set: the default trigger on a 100 x 50 domain at each dx.

    Args:
        point: 'A' or 'B'.
        dxs: the grid spacings.
        t_end: the end time.

    Returns:
        The cases.
    """
    return [Case(point, Lx=100.0, Ly=50.0, dx=dx, t_end=t_end, n_snap=4) for dx in dxs]


def paper_cases(dxs: tuple[float, ...] = (1.0, 0.5)) -> list[Case]:
    """The paper-size set: 400 x 200, default trigger, A to t = 250 and B to t = 180.

    Args:
        dxs: the grid spacings.

    Returns:
        The cases (snapshots every 25 for A, every 20 for B).
    """
    return ([Case("A", dx=dx, Lx=400.0, Ly=200.0, t_end=250.0, n_snap=10) for dx in dxs]
            + [Case("B", dx=dx, Lx=400.0, Ly=200.0, t_end=180.0, n_snap=9) for dx in dxs])


def format_row(r: CaseResult) -> str:
    """One table entry: the case, then per snapshot A max, edges, area, dh, and the class.

    Args:
        r: the result.

    Returns:
        The text, one line for the case and one per snapshot.
    """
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
    """Write the results as JSON (atomically) with the code version.

    Args:
        path: the file.
        results: the results.
    """
    from verification.version import code_version

    payload = {"code_version": code_version(), "a_tol": A_TOL,
               "runs": [r.as_dict() for r in results]}
    atomic_write_json(path, payload, indent=1)


def main(argv: list[str] | None = None) -> int:
    """Run the trigger tables (points A, B; dx 1 and 1/2) and the resolution check.

    Args:
        argv: the command line; its first entry is the JSON file to write (default
            ``trigger_studies.json``); None: ``sys.argv[1:]``.

    Returns:
        The exit status, 0.
    """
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
