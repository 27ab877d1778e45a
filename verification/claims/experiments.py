"""Against experiments: the model calibrated to glass beads (theory.calibration, the laws of
theory.experiments) and judged on what was not fitted.

Claims (section "Against experiments"): ``hstop-shape`` (Eq. 8 against the measured
``h_stop``), ``hstart-prediction`` (Eq. 7 against ``h_start``), ``flow-rule`` (Eqs. 9-10
against the flow rule ``Fr = beta h / h_stop``) and ``daerr-douady-types`` (the avalanche
types of Eqs. 12-13 against Daerr and Douady's observations). The measurements are in
:mod:`verification.studies.experiments`; here only the criteria and the judges, which read
nothing else (:class:`ShapeRow` holds one law's fit).

Criteria constants: ``SHAPE_TOL``, ``PART_MIN``, ``ANGLE_SIGMAS``, ``ANGLE_RES`` (the sampling
they name sits with the study). The runs, the criteria and their history are described in
docs/howto/criteria/experiments.md.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from theory import calibration as C
from theory import experiments as E

from ..registry import Outcome, claim, falsifiers, least_favourable
from ..studies import experiments as X

__all__ = [
    "ANGLE_RES", "ANGLE_SIGMAS", "PART_MIN", "SHAPE_TOL", "ShapeRow", "check_flow_rule",
    "check_hstart", "check_hstop_shape", "check_types", "judge_flow_rule", "judge_hstart",
    "judge_hstop_shape", "judge_types", "longest_part", "measure_hstop_shape",
]

SHAPE_TOL = 0.05        # theory.calibration.LAW_SCATTER: the laws' few per cent, in log h
PART_MIN = 0.5          # refined: the statement holds on at least half of the range (in log)
ANGLE_SIGMAS = 2.0      # the divergence angle within two standard errors of the fit ...
ANGLE_RES = 0.1         # ... and the published angles' last digit (deg; fp2003's theta1 =
#                         20.9 and pf2002's delta1 = 21.0 for the same beads)


_F = "tests/test_falsify_experiments.py::"


# --------------------------------------------------------------------------- helpers
def longest_part(x, ok) -> tuple[float, float | None, float | None]:
    """The longest contiguous run of ``ok`` points over the sorted sample ``x`` (a log scale).

    Each point stands for the half-intervals beside it.

    Args:
        x: the sorted sample points.
        ok: per point, whether the statement holds there.

    Returns:
        (its share of the range ``x[-1] - x[0]``, its first and last x; None, None where no
        point is ok).
    """
    x = np.asarray(x, dtype=float)
    ok = np.asarray(ok, dtype=bool)
    edges = np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])
    share = np.diff(edges) / (x[-1] - x[0])
    best, lo, hi, i = 0.0, None, None, 0
    while i < x.size:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < x.size and ok[j + 1]:
            j += 1
        s = float(share[i:j + 1].sum())
        if s > best:
            best, lo, hi = s, float(x[i]), float(x[j])
        i = j + 1
    return best, lo, hi


def _within(r) -> list[bool]:
    return [v is not None and abs(v) <= SHAPE_TOL for v in r]


def _part_verdict(r, x) -> tuple[str, float, float | None, float | None]:
    """confirmed (every |r| <= SHAPE_TOL), refined (on >= PART_MIN of the range), refuted."""
    ok = _within(r)
    if all(ok):
        return "confirmed", 1.0, float(x[0]), float(x[-1])
    share, lo, hi = longest_part(x, ok)
    return ("refined" if share >= PART_MIN else "refuted"), share, lo, hi


def _fmt(v, f: str = ".3g") -> str:
    return "none" if v is None else format(v, f)


# --------------------------------------------------------------------------- hstop-shape
@dataclass(frozen=True)
class ShapeRow:
    """One law's fit: the sampled ``log(h_stop / d)``, residuals, fitted constants and errors.

    Attributes:
        law_id: the law's id (:mod:`theory.experiments`).
        basis: whether the law may be a basis of the calibration (else a sensitivity row).
        form: the law's form (rational or exponential).
        log_h: the sampled ``log(h_stop / d)``.
        residuals: model - law, in log h, at ``log_h``.
        rms: their root mean square.
        phi0: the fitted ``phi_0``.
        phi1: the fitted ``phi_1``.
        ell: the fitted length unit, in grain diameters d.
        stderr: the standard errors of the fitted and derived constants, by name.
        theta_half: the angle (deg) where delta = 1/2.
        theta_one: the angle (deg) where delta = 1.
        beta: ``1/(phi_1 - phi_0)``.
        scale_over_d: the law's L / d (rational) or B (exponential).
    """

    law_id: str
    basis: bool
    form: str
    log_h: tuple[float, ...]
    residuals: tuple[float, ...]
    rms: float
    phi0: float
    phi1: float
    ell: float
    stderr: dict
    theta_half: float
    theta_one: float
    beta: float
    scale_over_d: float  # the law's L / d (rational) or B (exponential)

    @classmethod
    def of(cls, cal: C.Calibration) -> ShapeRow:
        """The row of one calibration.

        Args:
            cal: a :class:`theory.calibration.Calibration`.

        Returns:
            Its :class:`ShapeRow`.
        """
        L, m = E.law(cal.law_id), cal.material
        return cls(cal.law_id, L.basis, L.form, cal.log_law, cal.residuals, cal.rms, m.phi0,
                   m.phi1, m.ell, dict(cal.stderr), m.theta_half, m.theta_one, m.beta,
                   L.scale / L.d)


def measure_hstop_shape() -> tuple[tuple[ShapeRow, ...], dict]:
    """The calibrations of :mod:`verification.studies.experiments`, one row per law.

    Returns:
        (the :class:`ShapeRow` per law, the shape asymptotics of
        :func:`theory.calibration.shape_asymptotics` as a dict).
    """
    rows = tuple(ShapeRow.of(c) for c in X.calibrations().values())
    return rows, C.shape_asymptotics().as_dict()


def _row_text(r: ShapeRow) -> str:
    se = r.stderr
    res = ", ".join(f"{v:+.3f}" for v in r.residuals)
    return (f"{r.law_id} ({r.form}{'' if r.basis else ', sensitivity only'}): phi0 = "
            f"{r.phi0:.4f} +- {se['phi0']:.4f}, phi1 = {r.phi1:.4f} +- {se['phi1']:.4f}, ell = "
            f"{r.ell:.3f} +- {se['ell']:.3f} d (delta = 1/2 at {r.theta_half:.2f} +- "
            f"{se['theta_half']:.2f} deg, delta = 1 at {r.theta_one:.2f} +- "
            f"{se['theta_one']:.2f} deg, beta = 1/(phi1 - phi0) = {r.beta:.3g} +- "
            f"{se['beta']:.2g}); residuals in log h_stop at h_stop / d = "
            f"{math.exp(r.log_h[0]):.3g} .. {math.exp(r.log_h[-1]):.3g}: {res} (rms {r.rms:.3f})")


def judge_hstop_shape(rows: tuple[ShapeRow, ...], shapes: dict) -> Outcome:
    """Judge each basis law's fit: within ``SHAPE_TOL`` everywhere, on ``PART_MIN``, or not.

    Args:
        rows: the fits, one per law (the non-basis ones are reported only).
        shapes: the shape asymptotics, reported in the evidence.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    verdicts, parts, notes = {}, {}, []
    for r in rows:
        v, share, lo, hi = _part_verdict(r.residuals, r.log_h)
        part = ("the whole range" if v == "confirmed" else
                "nowhere" if lo is None else
                f"h_stop / d = {math.exp(lo):.3g} .. {math.exp(hi):.3g} ({share:.0%} of it)")
        parts[r.law_id] = part
        if r.basis:
            verdicts[r.law_id] = v
        notes.append(_row_text(r) + f"; within {SHAPE_TOL:g}: {part} -> {v}"
                     + ("" if r.basis else " (not a basis)") + ".")
        if r.form == "exponential":
            notes[-1] += (f" Its log divergence matches the model's when ell = B / sqrt 2 = "
                          f"{r.scale_over_d / math.sqrt(2):.3f} d (fitted {r.ell:.3f}).")
    verdict = least_favourable(*verdicts.values())
    basis = [r for r in rows if r.basis]
    err = max(max(abs(x) for x in r.residuals) for r in basis)
    note = (f"Least squares of log h_stop (theory.calibration.fit_hstop: {C.FIT_POINTS} angles "
            f"evenly in log h_stop over h_stop / d = {E.H_RANGE[0]:g} .. {E.H_RANGE[1]:g}; "
            f"standard errors from the Gauss-Newton covariance with the larger of the rms "
            f"residual and the laws' scatter {C.LAW_SCATTER:g}). " + " ".join(notes)
            + f" Shapes (theory.calibration.shape_asymptotics, x = tan theta minus the "
            f"divergence): the model diverges as {shapes['model_divergence']}, the rational "
            f"law as {shapes['rational_divergence']} (ratio model / law -> "
            f"{shapes['ratio_rational']}: the law's pole outgrows the model's logarithm), the "
            f"exponential law as {shapes['exponential_divergence']} (ratio -> "
            f"{shapes['ratio_exponential']}); at large angles the model's h_stop falls as "
            f"{shapes['model_large_angle']} and never reaches zero, while both laws reach zero "
            f"at theta2. Verdict {verdict} over the basis laws "
            f"({', '.join(f'{k}: {v}' for k, v in verdicts.items())}); error / tolerance: the "
            f"largest |residual| of a basis law / {SHAPE_TOL:g}.")
    holds = ("; ".join(f"{k}: {parts[k]}" for k in verdicts)
             if verdict == "refined" else "")
    return Outcome(verdict, expected=f"|log(model / law)| <= {SHAPE_TOL:g} over h_stop / d = "
                   f"{E.H_RANGE[0]:g} .. {E.H_RANGE[1]:g}",
                   measured={k: {"verdict": verdicts.get(k, "sensitivity"), "within": parts[k],
                                 "rms": r.rms, "max_abs": max(abs(x) for x in r.residuals)}
                             for k, r in ((r.law_id, r) for r in rows)},
                   error=err, tolerance=SHAPE_TOL, note=note, holds=holds,
                   evidence={"rows": [asdict(r) for r in rows], "shapes": shapes})


@claim("hstop-shape", "Eq. (8) against Forterre & Pouliquen 2003, Pouliquen & Forterre 2002",
       "With delta = (tan theta - phi_0)/(phi_1 - phi_0) and lengths in a unit ell, the "
       "model's h_s(delta) follows the measured h_stop(theta) of glass beads over the laws' "
       "range (h_stop/d = 1 to 20) within the laws' few-per-cent scatter.", "numeric",
       section="experiments")
def check_hstop_shape() -> Outcome:
    """Check the claim ``hstop-shape`` on the study's measurements.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hstop_shape(*measure_hstop_shape())


falsifiers("hstop-shape", {
    _F + "test_hstop_shape_within_scatter_confirmed": "confirmed",
    _F + "test_hstop_shape_half_range_refined": "refined",
    _F + "test_hstop_shape_todays_fit_refuted": "refuted",
})


# --------------------------------------------------------------------------- hstart-prediction
def judge_hstart(sp: X.StartPrediction) -> Outcome:
    """Judge the predicted ``h_start``: its divergence angle and the curve over the law's range.

    Args:
        sp: the prediction of :func:`verification.studies.experiments.start_prediction`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    tol = math.hypot(ANGLE_SIGMAS * sp.theta_one_se, ANGLE_RES)
    d_angle = abs(sp.theta_one - sp.theta_start_law)
    angle_ok = d_angle <= tol
    x = np.log(sp.h_law)
    v_curve, share, lo, hi = _part_verdict(sp.log_ratio, x)
    if angle_ok and v_curve == "confirmed":
        verdict = "confirmed"
    elif not angle_ok and share < PART_MIN:
        verdict = "refuted"
    else:
        verdict = "refined"
    curve = ", ".join("none" if r is None else f"{r:+.2f}" for r in sp.log_ratio)
    part = ("nowhere" if lo is None else f"h_start / d = {math.exp(lo):.3g} .. "
            f"{math.exp(hi):.3g} ({share:.0%} of the range)")
    note = (f"The mapping fitted to {sp.law_id}'s h_stop alone (hstop-shape) puts the model's "
            f"h_start divergence, delta = 1 (tan theta = phi1; Eq. 7's h_c -> oo), at "
            f"{sp.theta_one:.2f} +- {sp.theta_one_se:.2f} deg; the measured h_start diverges at "
            f"delta3 = {sp.theta_start_law:g} deg: difference {d_angle:.2f} deg against "
            f"hypot({ANGLE_SIGMAS:g} sigma, {ANGLE_RES:g}) = {tol:.2f} -> "
            f"{'agrees' if angle_ok else 'disagrees'}. The curve ell h_c(theta) against the "
            f"h_start law at h_start / d = {sp.h_law[0]:.3g} .. {sp.h_law[-1]:.3g} (angles "
            f"{sp.theta[-1]:.2f} .. {sp.theta[0]:.2f} deg): model "
            + ", ".join(_fmt(h) for h in sp.h_model) + f" d; log(model / law) {curve}; within "
            f"{SHAPE_TOL:g}: {part} ({v_curve}). The model's h_start grows only as "
            f"(delta - 1)^(-1/2) towards its divergence, the law's as (tan theta - tan "
            f"delta3)^(-1). Sensitivity (the other laws' mappings, not a basis): the divergence "
            f"at " + ", ".join(f"{k}: {t:.2f} +- {e:.2f}" for k, t, e in sp.sensitivity)
            + f" deg. Verdict {verdict}; error / tolerance: the angle difference / its "
            f"tolerance.")
    parts = ([f"the divergence angle ({sp.theta_one:.2f} +- {sp.theta_one_se:.2f} against "
              f"{sp.theta_start_law:g} deg)"] if angle_ok else []) + (
        [f"the curve on {part}"] if v_curve != "refuted" else [])
    holds = " and ".join(parts) if verdict == "refined" else ""
    return Outcome(verdict, expected=f"divergence at delta3 = {sp.theta_start_law:g} deg, "
                   f"curve within {SHAPE_TOL:g}",
                   measured={"theta_one": sp.theta_one, "theta_one_se": sp.theta_one_se,
                             "angle_agrees": angle_ok, "curve": v_curve, "curve_part": part},
                   error=d_angle, tolerance=tol, note=note, holds=holds,
                   evidence=asdict(sp))


@claim("hstart-prediction", "Eq. (7) against Pouliquen & Forterre 2002",
       "With the mapping fixed by h_stop alone, the neutral curve ell h_c(delta(theta)) "
       "predicts the measured h_start(theta) of the same beads: its divergence angle "
       "(tan theta = phi_1) and the curve over the law's range.", "numeric",
       section="experiments")
def check_hstart() -> Outcome:
    """Check the claim ``hstart-prediction`` on the study's measurements.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_hstart(X.start_prediction())


falsifiers("hstart-prediction", {
    _F + "test_hstart_angle_and_curve_confirmed": "confirmed",
    _F + "test_hstart_todays_angle_only_refined": "refined",
    _F + "test_hstart_neither_refuted": "refuted",
})


# --------------------------------------------------------------------------- flow-rule
def judge_flow_rule(fr: X.FlowRule) -> Outcome:
    """Judge the model's Froude number against the flow rule, angle by angle.

    Args:
        fr: the comparison of :func:`verification.studies.experiments.flow_rule`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    x = np.log(fr.ratios)
    per = [_part_verdict(row, x) for row in fr.log_ratio]
    if all(v == "confirmed" for v, *_ in per):
        verdict = "confirmed"
    elif all(v in ("confirmed", "refined") for v, *_ in per):
        verdict = "refined"
    else:
        verdict = "refuted"
    finite = [abs(v) for row in fr.log_ratio for v in row if v is not None]
    n_none = sum(v is None for row in fr.log_ratio for v in row)
    err = math.inf if n_none else max(finite)
    rows = "; ".join(
        f"{t:.2f} deg: " + ", ".join(_fmt(v, "+.2f") for v in row) + f" ({v}, "
        + ("nowhere" if lo is None else f"h/h_stop {math.exp(lo):.3g} .. {math.exp(hi):.3g}")
        + ")" for t, row, (v, _, lo, hi) in zip(fr.angles, fr.log_ratio, per, strict=True))
    spread = [s for s in fr.spread if s is not None]
    note = (f"eta fitted where Fr = {fr.beta:g} h / h_stop is matched exactly ("
            f"{fr.eta_point['theta']:.2f} deg, h / h_stop = {fr.eta_point['h_over_hstop']:g}; "
            f"mapping of {fr.law_id}'s h_stop fit): eta = {fr.eta:.3g} m^2/s. log(Fr model / "
            f"Fr law) at h / h_stop = {fr.ratios[0]:g} .. {fr.ratios[-1]:g} ({len(fr.ratios)} "
            f"in log) per angle (none: the layer is below the model's own h_stop, no flow): "
            + rows + f". At fixed h / h_stop the model's Fr varies over the angles by a "
            f"factor {min(spread):.3g} .. {max(spread):.3g} (the paper's remark that the "
            f"Pouliquen scaling does not collapse its curves, measured); the law has none. "
            + "".join(f"Sensitivity: with {k}'s own mapping and eta, the spread at h / h_stop = "
                      f"{fr.eta_point['h_over_hstop']:g} over its angles is {_fmt(v)}. "
                      for k, v in fr.sensitivity)
            + f"Verdict {verdict}; error / tolerance: the largest |log ratio| (inf where the "
            f"model does not flow) / {SHAPE_TOL:g}.")
    holds = ("; ".join(f"{t:.2f} deg: h/h_stop {math.exp(lo):.3g} .. {math.exp(hi):.3g}"
                       for t, (_, _, lo, hi) in zip(fr.angles, per, strict=True))
             if verdict == "refined" else "")
    return Outcome(verdict, expected=f"Fr = {fr.beta:g} h / h_stop within {SHAPE_TOL:g} in log",
                   measured={"eta": fr.eta, "spread_over_theta": [min(spread), max(spread)],
                             "per_angle": [v for v, *_ in per], "no_flow_points": n_none},
                   error=err, tolerance=SHAPE_TOL, note=note, holds=holds, evidence=asdict(fr))


@claim("flow-rule", "Eqs. (9-10) against Forterre & Pouliquen 2003",
       "With eta fitted at one point, the model's depth-averaged velocity follows the measured "
       "flow rule Fr = beta h / h_stop (beta = 0.136) over h / h_stop = 1.5 to 10 and over "
       "the angles of the h_stop law.", "numeric", section="experiments")
def check_flow_rule() -> Outcome:
    """Check the claim ``flow-rule`` on the study's measurements.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_flow_rule(X.flow_rule())


falsifiers("flow-rule", {
    _F + "test_flow_rule_collapse_confirmed": "confirmed",
    _F + "test_flow_rule_part_of_range_refined": "refined",
    _F + "test_flow_rule_todays_spread_refuted": "refuted",
})


# --------------------------------------------------------------------------- types
def _by_angle(points) -> dict[float, list]:
    out: dict[float, list] = {}
    for p in points:
        out.setdefault(p.theta, []).append(p)
    return {k: sorted(v, key=lambda p: p.q) for k, v in sorted(out.items())}


def _paper_points_text(points: list[X.TypePoint]) -> str:
    """How far the calibrated parameters lie from the paper's points A and B."""
    from numerics.avalanche.params import POINTS

    m = X.material(X.TYPE_LAW)
    th = [p.theta for p in points]
    beta_k1 = [p.beta * (1 - np.tan(np.radians(t)) ** 2) for p, t in zip(points, th,
                                                                           strict=True)]
    where = "; ".join(
        f"{k} (alpha = {v['alpha']:g}, beta = {v['beta']:g}, delta0 = {v['delta0']:g}, h0 = "
        f"{v['h0']:g}) lies at theta = {m.theta(v['delta0']):.2f} deg, h = "
        f"{v['h0'] * m.ell:.2f} d" for k, v in POINTS.items())
    return (f"The paper's points in this map: {where}; the calibrated beta is "
            f"{points[0].beta / POINTS['A']['beta']:.0f} x theirs (with slope-coupling's "
            f"refined form (K - tan^2 theta)/(phi1 - phi0), K = 1: {min(beta_k1):.1f} .. "
            f"{max(beta_k1):.1f}), and the other laws' fits give beta = "
            + ", ".join(f"{k}: {c.material.beta:.3g}" for k, c in X.calibrations().items()
                        if k != X.TYPE_LAW) + ". ")


def _resolution_text(points: list[X.TypePoint], finer: dict[float, list[X.TypePoint]]) -> str:
    if not finer:
        return ("Types at dx = 1 only in the quick variant (make reproduce-full repeats the "
                "runs at dx = 1/2). ")
    parts = []
    for dx, pts in finer.items():
        same = sum(a.kind == b.kind for a, b in zip(points, pts, strict=True))
        dpsi = [abs(b.psi_deg - a.psi_deg) / abs(a.psi_deg) for a, b in
                zip(points, pts, strict=True) if a.psi_deg and b.psi_deg and a.kind == b.kind
                and a.kind == "triangular"]
        parts.append(f"at dx = {dx:g} the same type at {same} of {len(points)} points"
                     + (f", psi within {max(dpsi):.1%}" if dpsi else ""))
    return "Resolution: " + "; ".join(parts) + ". "


def judge_types(points: list[X.TypePoint],
                finer: dict[float, list[X.TypePoint]] | None = None) -> Outcome:
    """Judge the avalanche types along each angle: observations (a)-(d).

    Args:
        points: the runs at dx = 1, ordered by angle and band position.
        finer: the same runs at finer spacings, by dx (full variant); where a type changes,
            the finest runs are judged.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    finer = finer or {}
    coarse = points
    changed = any(a.kind != b.kind for pts in finer.values()
                  for a, b in zip(points, pts, strict=True))
    if changed:  # judged on the finest runs (criteria)
        points = finer[min(finer)]
    lines = _by_angle(points)
    a = {t: ps[0].kind == "triangular" for t, ps in lines.items()}
    b = {t: ps[-1].kind == "uphill" for t, ps in lines.items()}

    def ordered(ps) -> bool:
        kinds = [p.kind for p in ps]
        last_tri = max((i for i, k in enumerate(kinds) if k == "triangular"), default=-1)
        return not any(k == "uphill" for k in kinds[:last_tri])

    c = {t: ordered(ps) for t, ps in lines.items()}
    psi = [(t, ps[0].psi_deg) for t, ps in lines.items()]
    known = [(t, v) for t, v in psi if v is not None]
    d = len(known) == len(psi) and all(
        v2 > v1 for (_, v1), (_, v2) in zip(known, known[1:], strict=False))
    if all(a.values()) and all(b.values()) and all(c.values()) and d:
        verdict = "confirmed"
    elif not any(a.values()) and not any(b.values()):
        verdict = "refuted"
    else:
        verdict = "refined"
    p0 = points[0]
    rows = "; ".join(
        f"{t:.2f} deg (delta0 = {ps[0].delta0:.3f}, model h_stop {ps[0].hstop_over_d:.2f} d, "
        f"h_start {ps[0].hstart_over_d:.2f} d): "
        + ", ".join(f"q = {p.q:g} (h = {p.h_over_d:.2f} d) {p.kind}"
                    + ("" if p.psi_deg is None else f" psi {p.psi_deg:.1f}")
                    + ("" if p.front_speed_m_s is None else f" v {p.front_speed_m_s:.3f} m/s")
                    for p in ps) for t, ps in lines.items())
    obs = (f"(a) triangular nearest h_stop at {sum(a.values())} of {len(a)} angles, (b) "
           f"uphill nearest h_start at {sum(b.values())} of {len(b)}, (c) no uphill below a "
           f"triangular at {sum(c.values())} of {len(c)}, (d) psi at the lowest q grows with "
           f"theta: {'yes' if d else 'no'} ({', '.join(_fmt(v, '.1f') for _, v in psi)})")
    note = (f"A-h runs (400 x 200, dx = 1, t = {X.T_END:g}, the type map's trigger) at the "
            f"calibrated beta = {p0.beta:.3g} (fp2003's fit; its standard error is as large: "
            f"hstop-shape), alpha = {p0.alpha:g} (tau = {p0.tau_s * 1e3:.1f} ms: no law "
            f"measures it), at the angles inside the model's bistable band 1 < delta < 2 "
            f"(here {min(lines):.2f} .. {max(lines):.2f} deg; the measured band of the beads, "
            f"between h_stop and h_start, spans the law's whole range) and band positions q = "
            f"{', '.join(f'{q:g}' for q in X.TYPE_Q)}: " + rows + ". " + obs
            + ". 'none': the trigger dies without an avalanche. " + _resolution_text(coarse, finer)
            + ("The types change with dx: judged on the finest runs. " if changed else "")
            + _paper_points_text(points) + f"Verdict {verdict}.")
    holds = obs if verdict == "refined" else ""
    n_ok = sum(a.values()) + sum(b.values()) + sum(c.values()) + int(d)
    return Outcome(verdict, expected="triangular near h_stop, uphill near h_start, psi "
                   "growing with theta", measured={"a": a, "b": b, "c": c, "d": d,
                                                   "types": [p.kind for p in points]},
                   error=float(3 * len(lines) + 1 - n_ok), tolerance=0.0, note=note,
                   holds=holds, variant="full" if finer else "quick",
                   evidence={"points": [asdict(p) for p in coarse],
                             "finer": {f"{dx:g}": [asdict(p) for p in pts]
                                       for dx, pts in finer.items()}})


@claim("daerr-douady-types", "Fig. 3-4 against Daerr & Douady 1999",
       "In (theta, h/d) with the calibrated mapping, the model's avalanches are triangular "
       "near h_stop and propagate uphill towards h_start, and the opening angle of the "
       "triangular ones grows with the inclination, as Daerr and Douady observed.",
       "simulation", section="experiments")
def check_types() -> Outcome:
    """Check the claim ``daerr-douady-types`` on the study's measurements.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_types(X.type_points(), {dx: X.type_points(dx=dx) for dx in X.type_check_dxs()})


falsifiers("daerr-douady-types", {
    _F + "test_types_as_observed_confirmed": "confirmed",
    _F + "test_types_todays_runs_refined": "refined",
    _F + "test_types_reversed_refuted": "refuted",
    _F + "test_types_that_change_at_dx_half_judged_there_refined": "refined",
})
