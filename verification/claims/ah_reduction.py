"""Claim ``ah-reduction``: Eqs. 12-13 describe the avalanches of Eq. 4 with mass conservation.

The A-h model (Eqs. 12-13) is compared with the depth-resolved model it reduces
(:mod:`numerics.depth`: Eq. 4 in x-z under a free surface, the flux of Eqs. 9-10), on the
same problems in 1D downhill (a layer uniform in y): trigger problems at points A and B, the
controls at beta = 0 and the lines in delta0 through A and B (front speed, trace depth, front
height, type), the nucleation thresholds, the type along h0 at B's delta0, and the uniform
layers' flux and long waves. The runs are those of
:func:`verification.studies.ah_reduction.study`; :func:`measure_reduction` collects them as
plain rows in a :class:`ReductionFacts`, and :func:`judge_reduction` decides from those alone
(tests/test_falsify_ah_reduction.py drives it to every verdict).

Criteria constants: ``AGREE_REL``, ``DECIDE_REL``, ``HOLDS_MIN``, ``QUANTITIES``, ``LINEAR``;
``CRITERIA_HISTORY`` keeps the earlier version and its verdict. The runs, the criteria and
their history are described in docs/howto/criteria/ah_reduction.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..registry import Outcome, claim, falsifiers
from ..studies import ah_reduction as S
from ..studies import ah_sensitivity as SENS
from ..studies import pool
from ..studies.scale import full

__all__ = [
    "AGREE_REL", "CRITERIA_HISTORY", "DECIDE_REL", "HOLDS_MIN", "LINEAR", "QUANTITIES",
    "ReductionFacts", "agrees", "brackets_agree", "check_reduction", "judge", "judge_facts",
    "judge_reduction", "measure_reduction", "resolved", "tables",
]

#: a quantity agrees when ``|A-h - depth|`` <= AGREE_REL ``|depth|`` + the depth value's resolution
#: error (the larger of its changes under dx -> dx/2 and nz -> 2 nz): 20 %, about the one-mode
#: flux's own error at point B (17 %, claim mass-conservation), the loosest reading of
#: "describe" that still separates a reduction that works from one that does not
AGREE_REL = 0.20
#: the quantities compared per trigger run (each a row of the table) -- the downhill front
#: speed, the trace depth h0 - h_min, the front's height max h - h0, and the type
QUANTITIES = ("front_speed", "trace_deficit", "front_height")
#: the long waves on the uniform layers (static rows) -- the kinematic wave speed
#: c = dJ/dh and the slope diffusivity D = beta dJ/ddelta, agreeing as the flux does
LINEAR = ("c", "D")
# uniform layers (item 1): the flowing state's flux, J of the depth-resolved stationary layer
# against alpha h^3 A+ of Eq. (12)'s flowing branch, over the bistable band at each delta of
# S.UNIFORM_DELTAS (1.07, 1.2, 1.5, 1.8)
# the nucleation threshold (smallest a0 of the width-5 trigger that nucleates) agrees when
# the two brackets, widened by AGREE_REL, overlap (bisection to S.NUCLEATION_TOL in a0)
#: an avalanche row is decided when each model's resolution error is at most DECIDE_REL of its
#: value: half the agreement tolerance, so that the resolution cannot decide the comparison
#: by itself; a row either model does not resolve is reported, not counted
DECIDE_REL = AGREE_REL / 2
#: verdict (version 2) -- 'refuted' if the type differs at point A or B, or fewer than
#: HOLDS_MIN of the decided avalanche rows agree; 'confirmed' if every avalanche and static
#: row is decided and agrees and the type matches everywhere; else 'refined' (the note says
#: where it holds). The static rows (uniform flux, thresholds) can stop a confirmation, never
#: a refutation
HOLDS_MIN = 0.5
#: the criteria before, with the verdict they gave
CRITERIA_HISTORY = (
    {"version": 1, "until": "issue 20 (2026-12-24)",
     "rule": "one fraction over every row (avalanche, uniform flux, thresholds) >= HOLDS_MIN "
             "and the types at A and B: refined; the A-h value's resolution not read",
     "verdict": "refined (quick: 34 of 44 agree; full: 38 of 56)",
     "why_changed": "the 26 static rows outvoted the avalanche rows: with every avalanche row "
                    "off 3x the fraction stayed 0.568 and the verdict refined; the A-h front "
                    "speed, compared as a disagreement (the 1.7-2.9x headline), does not "
                    "converge under refinement (avalanche-resolution)"},
)


# ----------------------------------------------------------------------------- facts
@dataclass(frozen=True)
class ReductionFacts:
    """What the comparison found, as plain rows (the judgement reads nothing else).

    Attributes:
        rows: per trigger problem and quantity, ``{"problem", "quantity", "ah", "depth",
            "error", "error_ah"}`` (the resolution errors of the depth and the A-h value).
        types: per trigger problem (and the h0 line), ``{"problem", "ah", "depth"}``.
        thresholds: per point, ``{"point", "ah": [lo, hi], "depth": [lo, hi]}``.
        uniform: per layer, ``{"delta", "h", "J_ah", "J_depth", "J_depth_error"}`` (the
            error: its change on twice the grid).
        windows: per trigger problem, its time window, when it stopped and its slopes.
        folds: per delta of the uniform layers, the amplitude equation's fold depth.
        variant: "quick" or "full".
        wall_s: the study's wall time, in seconds.
        sensitivity: the modelling choices' sensitivity
            (:mod:`verification.studies.ah_sensitivity`), reported with the verdict, not
            judged: per point and option ``{"point", "option", "t_window", "stopped",
            "gap_primary", "gap_variant"}`` (gap: depth - A-h front speed).
        sensitivity_table: that sensitivity as a markdown table.
        linear: per layer, the long waves' ``{"delta", "h", "c_ah", "c_depth", "D_ah",
            "D_depth"}`` and their ``"<name>_error"``
            (:func:`verification.studies.ah_reduction.linear_rows`).
    """

    rows: list[dict]
    types: list[dict]
    thresholds: list[dict]
    uniform: list[dict]
    windows: dict = field(default_factory=dict)
    folds: dict = field(default_factory=dict)
    variant: str = "quick"
    wall_s: float = 0.0
    sensitivity: list = field(default_factory=list)
    sensitivity_table: str = ""
    linear: list = field(default_factory=list)


def measure_reduction() -> ReductionFacts:
    """Run (or read the cached) comparison study and collect its rows.

    The modelling choices' sensitivity (16 depth runs) is run in the full variant only.

    Returns:
        The :class:`ReductionFacts`.
    """
    # the modelling choices' sensitivity (not judged; 16 depth runs, ~43 core-s) in the full
    # variant only
    sens_items = SENS.prefetch_items() if full() else []
    pool.prefetch(*S.prefetch_items(), *sens_items)
    st = S.study()
    rows, types, windows = [], [], {}
    trig = [*st.points.items(), *st.controls.items()] + [
        (f"{r.label} delta0={r.delta0:g}", r) for r in st.lines]
    for name, r in trig:
        types.append({"problem": name, "ah": r.kind_ah, "depth": r.kind_depth})
        windows[name] = {"t_window": r.t_window, "stopped": r.stopped, "slopes": r.slopes}
        for q in QUANTITIES:
            rows.append({"problem": name, "quantity": q, "ah": r.ah[q], "depth": r.depth[q],
                         "error": r.resolution.get(q, math.nan),
                         "error_ah": r.resolution_ah.get(q, math.nan)})
    for b in st.boundary:
        types.append({"problem": f"B-h0-line h0={b['h0']:g}", "ah": b["ah"],
                      "depth": b["depth"]})
    th = [{"point": t.point, "ah": [t.ah.lo, t.ah.hi], "depth": [t.depth.lo, t.depth.hi]}
          for t in st.thresholds]
    uni = [{"delta": u["delta"], "h": u["h"], "J_ah": u["J_ah"], "J_depth": u["J_depth"],
            "J_depth_error": u["J_depth_error"]} for u in st.uniform]
    sens = SENS.study() if full() else SENS.SensitivityStudy([], 0.0)
    srows = [{"point": r.point, "option": r.option, "t_window": r.t_window,
              "stopped": r.stopped, "gap_primary": r.gap_primary["front_speed"],
              "gap_variant": r.gap_variant["front_speed"],
              "resolution": r.variant_resolution.get("front_speed", math.nan)}
             for r in sens.rows]
    return ReductionFacts(rows, types, th, uni, windows, st.folds, st.variant,
                          st.wall_s + sens.wall_s, srows,
                          SENS.table(sens.rows) if sens.rows else "", st.linear)


# ----------------------------------------------------------------------------- judgement
def agrees(ah: float, depth: float, error: float) -> bool:
    """Whether ``|A-h - depth| <= AGREE_REL |depth| + error``.

    Two undefined values (nan: no front, no trace) agree, one alone does not.

    Args:
        ah: the A-h model's value.
        depth: the depth-resolved model's value.
        error: the allowance for resolution errors (nan: none).

    Returns:
        True if they agree.
    """
    if math.isnan(ah) or math.isnan(depth):
        return math.isnan(ah) and math.isnan(depth)
    err = 0.0 if math.isnan(error) else error
    return abs(ah - depth) <= AGREE_REL * abs(depth) + err


def brackets_agree(a: list[float], b: list[float]) -> bool:
    """Whether the two threshold brackets, each widened by ``AGREE_REL``, overlap.

    Args:
        a: one bracket ``[lo, hi]``.
        b: the other.

    Returns:
        True if they overlap.
    """
    lo_a, hi_a = a[0] * (1 - AGREE_REL), a[1] * (1 + AGREE_REL)
    lo_b, hi_b = b[0] * (1 - AGREE_REL), b[1] * (1 + AGREE_REL)
    return lo_a <= hi_b and lo_b <= hi_a


def _err(e: float) -> float:
    return 0.0 if e is None or math.isnan(e) else e


def resolved(value: float, error: float) -> bool:
    """Whether a model's value is resolved enough to decide.

    It is when undefined (nan: no front, no trace -- compared as such) or when its resolution
    error is within ``DECIDE_REL`` of it (an unknown error: not resolved).

    Args:
        value: the model's value.
        error: its resolution error (None or nan: unknown).

    Returns:
        True if resolved.
    """
    if math.isnan(value):
        return True
    return error is not None and not math.isnan(error) and error <= DECIDE_REL * abs(value)


def _fraction(rows: list[dict]) -> float:
    return sum(r["agrees"] for r in rows) / len(rows) if rows else math.nan


def judge_facts(f: ReductionFacts) -> dict:
    """Per row, type, threshold and layer: decided, agrees or not; the counts of the verdict.

    Args:
        f: the facts.

    Returns:
        A dict of the judged rows (``rows``, ``uniform``, ``types``, ``thresholds``,
        ``linear``) and the counts and fractions the verdict reads (avalanche rows and
        static rows apart).
    """
    rows = [{**r, "difference": r["ah"] - r["depth"],
             "decided": resolved(r["ah"], r.get("error_ah")) and resolved(r["depth"],
                                                                          r["error"]),
             "agrees": agrees(r["ah"], r["depth"], _err(r["error"]) + _err(r.get("error_ah")))}
            for r in f.rows]
    uni = [{**u, "difference": u["J_ah"] - u["J_depth"],
            "relative": (u["J_ah"] - u["J_depth"]) / u["J_depth"],
            "agrees": agrees(u["J_ah"], u["J_depth"], u.get("J_depth_error", 0.0))}
           for u in f.uniform]
    types = [{**t, "same": t["ah"] == t["depth"]} for t in f.types]
    th = [{**t, "agrees": brackets_agree(t["ah"], t["depth"])} for t in f.thresholds]
    lin = [{"delta": u["delta"], "h": u["h"], "quantity": q, "ah": u[f"{q}_ah"],
            "depth": u[f"{q}_depth"], "agrees": agrees(
                u[f"{q}_ah"], u[f"{q}_depth"], u[f"{q}_ah_error"] + u[f"{q}_depth_error"])}
           for u in f.linear for q in LINEAR]
    decided = [r for r in rows if r["decided"]]
    static = uni + th + lin
    by_q = {q: [r for r in decided if r["quantity"] == q] for q in QUANTITIES}
    return {"rows": rows, "uniform": uni, "types": types, "thresholds": th, "linear": lin,
            "linear_fraction": {q: _fraction([r for r in lin if r["quantity"] == q])
                                for q in LINEAR},
            "n_dynamic": len(rows), "n_decided": len(decided),
            "n_agree": sum(r["agrees"] for r in decided),
            "fraction": _fraction(decided),
            "n_static": len(static), "n_static_agree": sum(r["agrees"] for r in static),
            "static_fraction": _fraction(static),
            "undecided": [f"{r['problem']} {r['quantity']}" for r in rows if not r["decided"]],
            "types_same": all(t["same"] for t in types),
            "points_same": all(t["same"] for t in types if t["problem"] in ("A", "B")),
            "by_quantity": {q: _fraction(v) for q, v in by_q.items()},
            "uniform_fraction": _fraction(uni)}


def judge(j: dict) -> str:
    """The verdict of criteria version 2 from the judged rows.

    Args:
        j: the judgement of :func:`judge_facts`.

    Returns:
        "refuted", "confirmed" or "refined".
    """
    if not j["points_same"] or (j["n_decided"] and not j["fraction"] >= HOLDS_MIN):
        return "refuted"
    if (j["types_same"] and j["n_decided"] == j["n_dynamic"] and j["n_agree"] == j["n_decided"]
            and j["n_static_agree"] == j["n_static"]):
        return "confirmed"
    return "refined"


def _pct(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{100 * x:.0f}%"


def _where(j: dict) -> str:
    """Which quantities agree, and the uniform layers' range."""
    parts = [f"{q} agrees on {_pct(v)} of the trigger problems where both models resolve it"
             for q, v in j["by_quantity"].items()]
    off = [u for u in j["uniform"] if not u["agrees"]]
    uni = (f"uniform flux within {AGREE_REL:.0%} on {_pct(j['uniform_fraction'])} of the "
           "layers")
    if off:
        worst = max(off, key=lambda u: abs(u["relative"]))
        uni += (f", off at {sorted({u['delta'] for u in off})} (worst {worst['relative']:+.0%}"
                f" at delta {worst['delta']:g}, h {worst['h']:.3g})")
    diff_types = [t["problem"] for t in j["types"] if not t["same"]]
    tys = ("the type matches everywhere" if not diff_types
           else f"the type differs at {', '.join(diff_types)}")
    lin = "; ".join(f"long-wave {q} within {AGREE_REL:.0%} on {_pct(v)} of the layers"
                    for q, v in j.get("linear_fraction", {}).items())
    th = "; ".join(f"nucleation at {t['point']}: A-h a0 in [{t['ah'][0]:.3g}, "
                   f"{t['ah'][1]:.3g}], depth [{t['depth'][0]:.3g}, {t['depth'][1]:.3g}]"
                   + ("" if t["agrees"] else " (disagree)") for t in j["thresholds"])
    return "; ".join(parts + [uni, *([lin] if lin else []), tys, th])


def _num(v: float) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.4g}"


def tables(j: dict) -> str:
    """The comparison as markdown tables: trigger problems, uniform layers, thresholds, types.

    Args:
        j: the judgement of :func:`judge_facts`.

    Returns:
        The tables (the depth value with its resolution error, the A-h value, the
        difference), as markdown text.
    """
    out = ["", "| problem | quantity | depth-resolved | +- resolution | A-h | +- resolution | "
           "difference | decided | agrees |", "|---|---|---|---|---|---|---|---|---|"]
    out += [f"| {r['problem']} | {r['quantity']} | {_num(r['depth'])} | {_num(r['error'])} | "
            f"{_num(r['ah'])} | {_num(r.get('error_ah', math.nan))} | "
            f"{_num(r['difference'])} | {'yes' if r['decided'] else 'no'} | "
            f"{('yes' if r['agrees'] else 'no') if r['decided'] else '-'} |"
            for r in j["rows"]]
    out += ["", "| delta | h | J/alpha depth-resolved | J/alpha A-h | relative difference | "
            "agrees |", "|---|---|---|---|---|---|"]
    out += [f"| {u['delta']:g} | {u['h']:.4g} | {_num(u['J_depth'])} | {_num(u['J_ah'])} | "
            f"{u['relative']:+.1%} | {'yes' if u['agrees'] else 'no'} |" for u in j["uniform"]]
    out += ["", "| delta | h | long wave | depth-resolved | A-h | agrees |",
            "|---|---|---|---|---|---|"]
    out += [f"| {r['delta']:g} | {r['h']:.4g} | {r['quantity']}/alpha | {_num(r['depth'])} | "
            f"{_num(r['ah'])} | {'yes' if r['agrees'] else 'no'} |" for r in j.get("linear", [])]
    out += ["", "| point | nucleating a0, depth-resolved | A-h | agrees |", "|---|---|---|---|"]
    out += [f"| {t['point']} | [{t['depth'][0]:.4g}, {t['depth'][1]:.4g}] | "
            f"[{t['ah'][0]:.4g}, {t['ah'][1]:.4g}] | {'yes' if t['agrees'] else 'no'} |"
            for t in j["thresholds"]]
    out += ["", "| problem | type, depth-resolved | A-h |", "|---|---|---|"]
    out += [f"| {t['problem']} | {t['depth']} | {t['ah']} |" for t in j["types"]]
    return "\n".join(out + [""])


def _sensitivity_text(f: ReductionFacts) -> str:
    """One sentence per option: how it moves the front-speed gap, or when it stopped."""
    parts = []
    for r in f.sensitivity:
        if r["stopped"] is not None:
            parts.append(f"{r['option']} at {r['point']} stops at t = {r['stopped']['t']:g}")
        else:
            parts.append(f"{r['option']} at {r['point']} moves the front-speed gap depth - A-h "
                         f"from {r['gap_primary']:+.3g} to {r['gap_variant']:+.3g} (the "
                         f"variant's front speed +- {_num(r.get('resolution', math.nan))} "
                         "under refinement)")
    return ((" Modelling choices: " + "; ".join(parts) + ".") if parts else
            " Modelling choices (frame x surface with each variant's resolution): in the full "
            "variant (make reproduce-full).")


def judge_reduction(f: ReductionFacts) -> Outcome:
    """Judge the reduction from the facts alone and write the note and tables.

    Args:
        f: the facts.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    j = judge_facts(f)
    verdict = judge(j)
    rule = (f"Verdict rule (criteria version 2): refuted if a type differs at A or B or fewer "
            f"than {HOLDS_MIN:.0%} of the decided avalanche rows agree, confirmed if every row "
            "is decided and agrees and the types match, else refined; under version 1 "
            f"({CRITERIA_HISTORY[-1]['verdict']}) the static rows outvoted the avalanche rows "
            "and unresolved numbers counted.")
    note = (f"Avalanche rows: {j['n_decided']} of {j['n_dynamic']} decided (both models "
            f"resolve the number within {DECIDE_REL:.0%}), {j['n_agree']} of them agree within "
            f"{AGREE_REL:.0%} plus both resolution errors; static rows: "
            f"{j['n_static_agree']} of {j['n_static']} agree ({f.variant} variant, 1D, dx = "
            f"{S.DX:g}, nz = {S.NZ}): {_where(j)}. {_speeds(j)} {_slopes_text(f)}{rule}"
            f"{_sensitivity_text(f)}\n" + tables(j)
            + (("\nSensitivity to the modelling choices (not judged):\n\n"
                + f.sensitivity_table + "\n") if f.sensitivity_table else ""))
    worst = _worst(j)
    holds = (f"on {j['n_agree']} of the {j['n_decided']} avalanche numbers both models resolve "
             f"(of {j['n_dynamic']}), {j['n_static_agree']} of {j['n_static']} static rows; "
             "the types at A and B" if verdict == "refined" else "")
    return Outcome(verdict, expected=f"agreement within {AGREE_REL:.0%}", holds=holds,
                   measured={"fraction_agree": j["fraction"], "decided": j["n_decided"],
                             "dynamic": j["n_dynamic"],
                             "static_fraction": j["static_fraction"],
                             "by_quantity": j["by_quantity"],
                             "uniform_fraction": j["uniform_fraction"]},
                   error=worst, tolerance=AGREE_REL, note=note,
                   evidence={"judgement": j, "windows": f.windows, "folds": f.folds,
                             "variant": f.variant, "wall_s": f.wall_s,
                             "criteria": {"AGREE_REL": AGREE_REL, "DECIDE_REL": DECIDE_REL,
                                          "HOLDS_MIN": HOLDS_MIN, "QUANTITIES": QUANTITIES,
                                          "LINEAR": LINEAR,
                                          "SPIKE_MAX": S.SPIKE_MAX,
                                          "history": CRITERIA_HISTORY}}, variant=f.variant)


def _slopes_text(f: ReductionFacts) -> str:
    """When the trigger problems leave the small-slope regime (|h_x| <= SMALL_SLOPE)."""
    rows = [(k, w["slopes"]) for k, w in f.windows.items() if w.get("slopes")]
    if not rows:
        return ""
    never = [k for k, sl in rows if any(v["t_steep"] is None for v in sl.values())]
    times = [v["t_steep"] for _, sl in rows for v in sl.values() if v["t_steep"] is not None]
    top = max(v["max"] for _, sl in rows for v in sl.values())
    head = (f"Small slopes: the surface steepens beyond |h_x| = {S.SMALL_SLOPE:g} by t = "
            f"{max(times):g} in both models" if times else "Small slopes: no surface steepens")
    return (head + (f" on every trigger problem but {', '.join(never)}" if never and times
                    else " on every trigger problem" if times else "")
            + f" (up to |h_x| = {top:.3g} within the windows): the reduction's small-slope "
            "regime is tested by the long-wave rows. ")


def _speeds(j: dict) -> str:
    """The front speeds of the points and controls, each resolved or not (no ratio of an
    unresolved speed is a finding)."""
    parts = []
    for r in j["rows"]:
        if r["quantity"] != "front_speed" or "line" in r["problem"]:
            continue
        state = "" if r["decided"] else " (not resolved: not compared)"
        parts.append(f"{r['problem']}: A-h {_num(r['ah'])} +- {_num(r.get('error_ah'))}, "
                     f"depth {_num(r['depth'])} +- {_num(r['error'])}{state}")
    return ("Front speeds: " + "; ".join(parts) + ".") if parts else ""


def _worst(j: dict) -> float:
    """The largest (|A-h - depth| - resolution errors) / |depth| over every decided number:
    the error that agreement bounds by AGREE_REL."""
    pairs = [(r["difference"], _err(r["error"]) + _err(r.get("error_ah")), r["depth"])
             for r in j["rows"] if r["decided"]] + [
        (u["difference"], u.get("J_depth_error", 0.0), u["J_depth"]) for u in j["uniform"]]
    vals = [(abs(d) - e) / abs(v) for d, e, v in pairs if v and not math.isnan(d)]
    return max(vals) if vals else math.nan


@claim("ah-reduction", "Eqs. (12)-(13), text after Eq. (12)",
       "Eqs. (12)-(13), the amplitude equation with mass conservation, describe the "
       "avalanches of Eq. (4) with mass conservation (the depth-resolved model).",
       "simulation")
def check_reduction() -> Outcome:
    """Check the claim ``ah-reduction``: :func:`judge_reduction` of :func:`measure_reduction`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_reduction(measure_reduction())


_F = "tests/test_falsify_ah_reduction.py::"
falsifiers("ah-reduction", {
    _F + "test_everything_agrees_confirmed": "confirmed",
    _F + "test_front_speed_off_refined": "refined",
    _F + "test_type_differs_at_a_point_refuted": "refuted",
    _F + "test_most_numbers_off_refuted": "refuted",
    _F + "test_type_differs_on_a_line_refined": "refined",
    _F + "test_real_row_mix_every_avalanche_row_off_refuted": "refuted",
    _F + "test_unresolved_front_speed_is_not_counted_refined": "refined",
    _F + "test_long_waves_off_refined": "refined",
})
