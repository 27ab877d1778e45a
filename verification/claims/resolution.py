"""Claim ``avalanche-resolution``: the avalanches of Figs. 3-4 are resolved at the paper's grid.

The paper shows its avalanches (Eqs. 12-13) at one spacing, dx = 1/3, as if their numbers
were those of the equations; a number is the equations' only where it converges under
refinement. The evidence is the study :mod:`verification.studies.resolution` (2D and 1D runs
of Figs. 3-4 at several spacings, with the paper's beta and with beta = 0); the claim is
judged on the 2D tables at the paper's beta, per point, on the quantities of ``JUDGED``.

Criteria constants: ``RESOLVED_REL``, ``ORDER_MIN``, ``FLAT_REL``, ``JUDGED``,
``REFUTE_BELOW``. The runs, the criteria and their history are described in the docs page
``docs/howto/criteria/resolution.md``.

Classes: :class:`Resolved` (one judged quantity), :class:`ResolutionFacts` (what the
judgement reads), :class:`Convergence` (how a number behaves under refinement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from numerics.support import loglog_slope
from numerics.support.orders import extrapolate

from ..registry import Outcome, claim, falsifiers
from ..studies import resolution as RS

__all__ = ["RESOLVED_REL", "ORDER_MIN", "FLAT_REL", "JUDGED", "REFUTE_BELOW", "Resolved",
           "resolved", "ResolutionFacts", "facts_of", "Convergence", "convergence",
           "convergence_text", "tables_text", "judge_resolution", "measure_resolution",
           "check_resolution"]

#: resolved -- the value at the paper's dx within 5 % of its extrapolated limit (a figure's
#: number read off to two digits)
RESOLVED_REL = 0.05
#: an observed order below 1/2 extrapolates a limit the spacings cannot vouch for (the
#: review's front position fitted dx^(1/2)): such a quantity is not resolved
ORDER_MIN = 0.5
#: without an order, values within half the tolerance of each other are noise about a
#: resolved value (the opening angle's own reading error is ~4 %, specs.psi_at_travel)
FLAT_REL = RESOLVED_REL / 2
#: the quantities judged per point -- what Fig. 3 (A -- a triangular trace of angle psi) and
#: Fig. 4 (B: uphill; its secondary avalanche is judged by avalanche-uphill) show, and the
#: front of both
JUDGED = {"A": ("front_x", "front_speed", "front_height", "trace_depth", "upper_x", "psi"),
          "B": ("front_x", "front_speed", "front_height", "trace_depth", "upper_x")}
#: verdict -- confirmed if every judged quantity is resolved and the types agree; refuted if a
#: type changes with dx at A or B, or fewer than REFUTE_BELOW of the judged quantities are
#: resolved; refined otherwise (the note lists what is resolved and what is not)
REFUTE_BELOW = 0.5


# ----------------------------------------------------------------------------- facts
@dataclass(frozen=True)
class Resolved:
    """One judged quantity at one point: its values, limit and the verdict on it.

    Attributes:
        point: the point of the paper's diagram, ``"A"`` or ``"B"``.
        quantity: the quantity's name (one of ``JUDGED[point]``).
        dxs: the spacings, coarsest first.
        values: the quantity at each spacing.
        order: the observed order of convergence (nan without one).
        limit: the extrapolated limit ``q*`` (nan without one).
        error_at_paper: ``|q(paper dx) - q*| / |q*|`` (nan without a limit).
        spread: ``(max - min) / |mean|`` of the three finest values.
        resolved: whether the quantity is resolved at the paper's spacing.
    """

    point: str
    quantity: str
    dxs: tuple
    values: tuple
    order: float
    limit: float
    error_at_paper: float  # |q(paper dx) - q*| / |q*| (nan without a limit)
    spread: float  # (max - min) / |mean| of the three finest
    resolved: bool


def resolved(point: str, quantity: str, table: RS.Table, paper_dx: float) -> Resolved:
    """Judge one quantity of ``table`` by the claim's criteria.

    The quantity's :func:`convergence`, and where it converges, the value at ``paper_dx``
    within ``RESOLVED_REL`` of the limit; without an order, a spread within ``FLAT_REL``.

    Args:
        point: the point, ``"A"`` or ``"B"``.
        quantity: the name of the quantity in ``table.values``.
        table: a table of the resolution study.
        paper_dx: the paper's spacing (the table's nearest spacing is taken).

    Returns:
        The :class:`Resolved` row of the quantity.
    """
    vals = tuple(table.values[quantity])
    c = convergence(table.dxs, vals)
    if c.kind == "undefined":  # undefined at some spacing: not resolved
        return Resolved(point, quantity, table.dxs, vals, math.nan, math.nan, math.nan,
                        math.nan, False)
    k = min(range(len(table.dxs)), key=lambda i: abs(table.dxs[i] - paper_dx))
    q_star = c.limit
    if math.isfinite(q_star):
        err = abs(vals[k] - q_star) / abs(q_star) if q_star != 0 else abs(vals[k] - q_star)
    else:
        err = math.nan
    ok = err <= RESOLVED_REL if c.kind == "converges" else c.kind == "flat"
    return Resolved(point, quantity, table.dxs, vals, c.order, q_star, err, c.spread, bool(ok))


@dataclass(frozen=True)
class ResolutionFacts:
    """What the judgement reads: the judged quantities, the types, and the diagnosis.

    The types are per point and spacing; the diagnosis (reported, not judged) is the 1D and
    control tables' verdicts with the slope coupling's growth.

    Attributes:
        rows: the :class:`Resolved` rows of the judged quantities.
        kinds: point -> the avalanche types per spacing (2D, the paper's beta).
        diagnosis: per 1D/control table, label -> ``{quantity: resolved?}``, the front speeds,
            types, ``delta_front`` and its growth exponent.
        variant: ``"quick"`` or ``"full"``.
        option: the slope over a length against the paper's local one, per table with that
            option: label -> ``{"dx": the spacing compared, quantity: [paper, option,
            relative change]}``.
        tables: every table of the study, printed in the note.
    """

    rows: tuple  # of Resolved
    kinds: dict  # point -> kinds per spacing (2D, the paper's beta)
    diagnosis: dict  # per 1D/control table: label -> {quantity: resolved?, growth}
    variant: str = "quick"
    #: the slope over a length against the paper's local one, per table with the option --
    #: label -> {"dx": the spacing compared, quantity: [paper, option, relative change]}
    option: dict = field(default_factory=dict)
    tables: tuple = ()  # every RS.Table of the study, printed in the note


def _growth(t: RS.Table) -> float:
    """Exponent g of delta_front - delta0 ~ dx^g (log-log slope; -1: it grows like 1/dx);
    nan where the slope term is absent (beta = 0) or delta_front does not exceed delta0."""
    d0 = RS.params_1d(t.point, 1.0).delta0
    excess = [d - d0 for d in t.delta_front]
    if t.beta == 0 or min(excess) <= 0:
        return math.nan
    return loglog_slope(t.dxs, excess)


def facts_of(st: RS.ResolutionStudy) -> ResolutionFacts:
    """The facts the judgement reads, from a resolution study.

    Args:
        st: the computed study (:func:`verification.studies.resolution.study`).

    Returns:
        The study's :class:`ResolutionFacts`.
    """
    rows, kinds, diag = [], {}, {}
    for pt in RS.POINTS:
        beta = RS.params_1d(pt, 1.0).beta
        t2 = st.get(pt, beta, "2D")
        kinds[pt] = t2.kinds
        rows += [resolved(pt, q, t2, st.paper_dx) for q in JUDGED[pt]]
    for t in st.tables:
        qs = [q for q in t.values if t.limits.get(q) is not None]
        diag[t.label] = {"resolved": {q: resolved(t.point, q, t, t.dxs[-1]).resolved
                                      for q in qs},
                         "front_speed": t.values["front_speed"], "kinds": list(t.kinds),
                         "delta_front": list(t.delta_front), "growth": _growth(t)}
    return ResolutionFacts(tuple(rows), kinds, diag, st.variant, _option(st), tuple(st.tables))


def _option(st: RS.ResolutionStudy) -> dict:
    """Each table with the slope over a length against the paper's at the same point and
    beta: at dx = 1/3 where both have it, else at their finest common spacing."""
    out = {}
    for t in st.tables:
        if not t.slope_length:
            continue
        ref = st.get(t.point, t.beta, t.dim)
        common = [d for d in t.dxs if any(math.isclose(d, r) for r in ref.dxs)]
        if not common:
            continue
        dx = next((d for d in common if math.isclose(d, st.paper_dx)), min(common))
        i, j = t.dxs.index(dx), next(k for k, r in enumerate(ref.dxs) if math.isclose(r, dx))
        row = {"dx": dx}
        for q in t.values:
            if t.dim == "2D" and q not in RS.DEFINED_2D[t.point]:
                continue  # psi at B: an uphill trace has no wedge angle
            a, b = ref.values[q][j], t.values[q][i]
            rel = (b - a) / abs(a) if a not in (None, 0) and b is not None else math.nan
            row[q] = [a, b, rel]
        out[t.label] = row
    return out


@dataclass(frozen=True)
class Convergence:
    """How a number behaves under refinement, by this claim's rules.

    Used for the numbers of the other avalanche claims too. The kinds: ``"converges"``
    (observed order >= ``ORDER_MIN``; error = the Richardson step), ``"flat"`` (no order --
    differences of both signs -- and the three finest values spread by at most ``FLAT_REL`` of
    their mean; error = that spread), ``"no"`` (neither; no error) or ``"undefined"`` (fewer
    than 3 finite values).

    Attributes:
        kind: one of the kinds above.
        order: the observed order (nan without one).
        limit: the extrapolated limit (nan without one).
        error: the error of the limit, or the spread for a flat number; None for ``"no"``.
        spread: ``(max - min) / |mean|`` of the three finest values.
    """

    kind: str
    order: float = math.nan
    limit: float = math.nan
    error: float | None = None
    spread: float = math.nan


def convergence(dxs, values) -> Convergence:
    """Classify a sequence of values under refinement by the claim's rules.

    Args:
        dxs: the spacings, coarsest first.
        values: the number at each spacing.

    Returns:
        Its :class:`Convergence`.
    """
    if len(values) < 3 or any(v is None or not math.isfinite(v) for v in values):
        return Convergence("undefined")
    lim = extrapolate(dxs, values)
    three = np.array(values[-3:], dtype=float)
    mean, ptp = float(np.mean(three)), float(np.ptp(three))
    spread = ptp / abs(mean) if mean != 0 else (0.0 if ptp == 0 else math.inf)
    if lim.order >= ORDER_MIN:
        return Convergence("converges", lim.order, lim.limit, lim.error, spread)
    if math.isnan(lim.order) and spread <= FLAT_REL:  # no order: noise about a value
        return Convergence("flat", lim.order, lim.limit, ptp, spread)
    return Convergence("no", lim.order, lim.limit, None, spread)


def convergence_text(name: str, dxs, values) -> str:
    """:func:`convergence` as a sentence, so that a verdict can say what it rests on.

    Args:
        name: the number's name, as the sentence begins.
        dxs: the spacings.
        values: the number at each spacing.

    Returns:
        The sentence.
    """
    vals = ", ".join(_fmt(v, ".4g") for v in values)
    head = f"{name} [{vals}] at dx = [{', '.join(_fmt(d, '.3g') for d in dxs)}]"
    c = convergence(dxs, values)
    if c.kind == "undefined":
        return f"{head}: undefined at some dx"
    if c.kind == "converges":
        return (f"{head}: converges (order {_fmt(c.order, '.2f')}, limit "
                f"{_fmt(c.limit, '.4g')} +- {_fmt(c.error, '.2g')})")
    if c.kind == "flat":
        return f"{head}: flat within {100 * c.spread:.1f} %"
    return (f"{head}: not shown to converge (order {_fmt(c.order, '.2f')}, spread "
            f"{100 * c.spread:.1f} %): a number of these spacings, not shown grid-independent")


# ----------------------------------------------------------------------------- judgement
def _fmt(v, f=".3g") -> str:
    return "nan" if v is None or (isinstance(v, float) and not math.isfinite(v)) else \
        format(v, f)


def tables_text(tables) -> str:
    """Every resolution table as markdown.

    Per quantity the values at each dx, the observed order and the extrapolated limit with its
    error (or why there is none), the types and the slope coupling ``delta_front``.

    Args:
        tables: the tables of the resolution study.

    Returns:
        The markdown text.
    """
    out = []
    for t in tables:
        dxs = " | ".join(f"dx = {_fmt(d, '.3g')}" for d in t.dxs)
        out += ["", f"**{t.label}** ({t.variant} variant)", "",
                f"| quantity | {dxs} | order | limit | +- |",
                "|---|" + "---|" * len(t.dxs) + "---|---|---|"]
        shown = [(q, v) for q, v in t.values.items()
                 if t.dim != "2D" or q in RS.DEFINED_2D[t.point]]  # no wedge angle at B
        for q, vals in [*shown, ("delta_front", list(t.delta_front))]:
            lim = t.limits.get(q) if q != "delta_front" else None
            cells = " | ".join(_fmt(v, ".4g") for v in vals)
            tail = (f"{_fmt(lim['order'], '.2f')} | {_fmt(lim['limit'], '.4g')} | "
                    f"{_fmt(lim['error'], '.2g')}" if lim else "- | - | -")
            out.append(f"| {q} | {cells} | {tail} |")
        out.append(f"| type | {' | '.join(t.kinds)} | | | |")
    return "\n".join(out + [""])


def _row_text(r: Resolved) -> str:
    vals = ", ".join(_fmt(v, ".4g") for v in r.values)
    how = (f"order {_fmt(r.order, '.2f')}, limit {_fmt(r.limit, '.4g')}, off "
           f"{_fmt(100 * r.error_at_paper, '.1f')} % at dx = 1/3" if math.isfinite(r.limit)
           else f"no order, spread {_fmt(100 * r.spread, '.1f')} %")
    return f"{r.point} {r.quantity} [{vals}] ({how})"


def judge_resolution(f: ResolutionFacts) -> Outcome:
    """The verdict on the claim from its facts.

    Confirmed if every judged quantity is resolved and the types agree at every spacing;
    refuted if a type changes with dx or fewer than ``REFUTE_BELOW`` of the quantities are
    resolved; refined otherwise.

    Args:
        f: the measured facts.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    same_type = {pt: len(set(k)) == 1 for pt, k in f.kinds.items()}
    n_ok = sum(r.resolved for r in f.rows)
    frac = n_ok / len(f.rows) if f.rows else 0.0
    if not all(same_type.values()) or frac < REFUTE_BELOW:
        verdict = "refuted"
    elif n_ok == len(f.rows):
        verdict = "confirmed"
    else:
        verdict = "refined"
    good = [r for r in f.rows if r.resolved]
    bad = [r for r in f.rows if not r.resolved]
    note = (f"2D, the paper's beta, dx = {', '.join(_fmt(d, '.3g') for d in f.rows[0].dxs)} "
            f"({f.variant} variant): types {dict((k, list(v)) for k, v in f.kinds.items())}. "
            f"Resolved at the paper's dx = 1/3 ({n_ok} of {len(f.rows)}): "
            + ("; ".join(_row_text(r) for r in good) or "none") + ". Not resolved: "
            + ("; ".join(_row_text(r) for r in bad) or "none") + ". ")
    diag = []
    for label, d in f.diagnosis.items():
        fs = ", ".join(_fmt(v, ".3f") for v in d["front_speed"])
        res = d["resolved"].get("front_speed")
        g = d["growth"]
        state = ("no order from 2 spacings" if res is None else
                 "resolved" if res else "not resolved")
        diag.append(f"{label}: front speed [{fs}] {state}"
                    + (f", delta_front [{', '.join(_fmt(v, '.3g') for v in d['delta_front'])}]"
                       f" ~ dx^{_fmt(g, '.2f')}" if math.isfinite(g) else ""))
    note += "Diagnosis (not judged): " + "; ".join(diag) + ". "
    if f.option:
        note += ("The slope over a length (not judged; what each number becomes with it "
                 "against the paper's local slope): " + "; ".join(
                     f"{label} at dx = {_fmt(o['dx'], '.3g')}: " + ", ".join(
                         f"{q} {_fmt(v[0], '.4g')} -> {_fmt(v[1], '.4g')}"
                         f" ({_fmt(100 * v[2], '+.1f')} %)" for q, v in o.items() if q != "dx")
                     for label, o in f.option.items()) + ". ")
    note += (f"Criteria: resolved = order >= {ORDER_MIN:g} and within {RESOLVED_REL:.0%} of "
             f"the limit at dx = 1/3, or no order and a spread <= {FLAT_REL:.1%}; confirmed if "
             f"all are, refuted if a type changes with dx or fewer than {REFUTE_BELOW:.0%} "
             "are, else refined. error / tolerance: the worst relative error at dx = 1/3 "
             "among the quantities with a limit / RESOLVED_REL.\n" + tables_text(f.tables))
    errs = [r.error_at_paper for r in f.rows if math.isfinite(r.error_at_paper)]
    holds = (f"{n_ok} of {len(f.rows)} numbers resolved at dx = 1/3; not "
             + ", ".join(f"{r.point} {r.quantity}" for r in bad) if verdict == "refined" else "")
    return Outcome(verdict, expected="every number of Figs. 3-4 resolved at dx = 1/3",
                   holds=holds,
                   measured={"resolved": n_ok, "judged": len(f.rows),
                             "not_resolved": [f"{r.point} {r.quantity}" for r in bad],
                             "same_type": same_type},
                   error=max(errs) if errs else None, tolerance=RESOLVED_REL, note=note,
                   evidence={"rows": [r.__dict__ for r in f.rows], "kinds": f.kinds,
                             "diagnosis": f.diagnosis, "option": f.option,
                             "criteria": {"RESOLVED_REL": RESOLVED_REL, "ORDER_MIN": ORDER_MIN,
                                          "FLAT_REL": FLAT_REL, "REFUTE_BELOW": REFUTE_BELOW,
                                          "JUDGED": JUDGED}},
                   variant=f.variant)


def measure_resolution() -> ResolutionFacts:
    """Run (or load) the resolution study and read its facts.

    Returns:
        The :class:`ResolutionFacts` of the study.
    """
    return facts_of(RS.study())


@claim("avalanche-resolution", "Figs. 3-4 (the paper's 1200 x 600)",
       "The avalanches of Figs. 3-4, computed on 1200 x 600 points, are resolved: their "
       "numbers are those of Eqs. (12)-(13), not of the grid.", "simulation")
def check_resolution() -> Outcome:
    """The registered check of ``avalanche-resolution``: measure, then judge.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_resolution(measure_resolution())


_F = "tests/test_falsify_resolution.py::"
falsifiers("avalanche-resolution", {
    _F + "test_everything_converges_confirmed": "confirmed",
    _F + "test_front_without_a_limit_refined": "refined",
    _F + "test_type_changes_with_dx_refuted": "refuted",
    _F + "test_nothing_converges_refuted": "refuted",
    _F + "test_noise_about_a_value_is_resolved": "confirmed",
})
