"""Claims on the model itself: stress tensor (Eq. 2), phases (Eqs. 3-4), the travelling front,
chute statics (Eqs. 5-6) and the neutral curve (Eq. 7).

Claims ``stress-limits``, ``phase-stability``, ``front-speed``, ``chute-statics`` and
``neutral-curve``, all symbolic. Symbolic results come from :mod:`theory`; every numeric
cross-check uses a different method (phase-plane shooting, Chebyshev collocation, a dense
angle scan) in plain numpy/scipy and is compared with the formula *as printed*.

Each check is ``judge_<name>(measure_<name>())``: ``measure_*`` derives and computes and returns
a small dataclass (:class:`StressLimitsMeasurement`, :class:`PhaseStabilityMeasurement`,
:class:`FrontSpeedMeasurement`, :class:`ChuteStaticsMeasurement`,
:class:`NeutralCurveMeasurement`); ``judge_*`` only compares it with the claim and writes the
note, so the falsifier tests (tests/test_falsify_basics.py) drive it with stand-ins.

Criteria constants: ``STRESS_TOL``; ``FRONT_DELTAS``, ``FRONT_SHOT``, ``FRONT_SHOT_LOOSE``,
``FRONT_TOL``, ``RESOLVE_FACTOR``; ``CHUTE_VARPHIS``, ``CHUTE_CLOSURES``, ``SCAN_TOL``,
``ARGMAX_TOL``; ``NEUTRAL_RATE_CASES``, ``NEUTRAL_HC_DELTAS``, ``CHEB_N``, ``CHEB_N_FINE``,
``NEUTRAL_TOL``, ``MODE_TOL``, ``SMALL_H_FRACTION``; ``MISPRINT_QUOTES``, ``MISPRINT_VERDICT``.
They are described in docs/howto/criteria/basics.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from theory import chute_stability, front, phases, stress
from theory import chute_statics as cs
from theory.model import reaction
from theory.symbols import delta, g, h, phi, phi0, phi1, varphi, z

from ..registry import Outcome, claim, falsifiers

__all__ = [
    "ARGMAX_TOL", "CHEB_N", "CHEB_N_FINE", "CHUTE_CLOSURES", "CHUTE_VARPHIS", "FRONT_DELTAS",
    "FRONT_SHOT", "FRONT_SHOT_LOOSE", "FRONT_TOL", "MISPRINT_QUOTES", "MISPRINT_VERDICT",
    "MODE_TOL", "NEUTRAL_HC_DELTAS", "NEUTRAL_RATE_CASES", "NEUTRAL_TOL", "PAPER_COEXISTENCE_DELTA",
    "PAPER_FRONT_SPEED", "PAPER_GROWTH_RATE", "PAPER_HC", "PAPER_MODE", "RESOLVE_FACTOR",
    "SCAN_TOL", "SMALL_H_FRACTION", "STRESS_TOL",
    "ChuteStaticsMeasurement", "FrontSpeedMeasurement", "NeutralCurveMeasurement",
    "PhaseStabilityMeasurement", "StressLimitsMeasurement",
    "check_chute_statics", "check_front_speed", "check_neutral_curve", "check_phase_stability",
    "check_stress_limits", "chebyshev_rates", "chebyshev_top_mode", "judge_chute_statics",
    "judge_front_speed", "judge_neutral_curve", "judge_phase_stability", "judge_stress_limits",
    "measure_chute_statics", "measure_front_speed", "measure_neutral_curve",
    "measure_phase_stability", "measure_stress_limits", "shoot_front_speed",
]

# --------------------------------------------------------------------------- criteria
# (fixed before the runs; each with the error estimate it rests on)

#: exact symbolic identities -- the number of nonzero residual entries must be zero
STRESS_TOL = 0
#: front speed -- deltas inside the claimed range 0 < delta < 1, the Maxwell point 1/2 among them
FRONT_DELTAS = (0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95)
#: shooting settings -- manifold offset eps (error ~eps^2 ~ 1e-14) and DOP853 rtol 1e-12
FRONT_SHOT = {"eps": 1e-7, "rtol": 1e-12}
#: looser setting whose change of V estimates the shooting error (at the two end deltas)
FRONT_SHOT_LOOSE = {"eps": 1e-6, "rtol": 1e-10}
#: ``|V_shooting - V_printed|`` allowed; the shooting resolves ~1e-11 (estimate above), so 1e-8
#: leaves room for the estimate being off by 100x and still detects any error in a digit of V
FRONT_TOL = 1e-8
#: the shooting must resolve the tolerance by this factor, or the check cannot decide
RESOLVE_FACTOR = 10.0
#: chute statics -- inclinations and closures sigma_xx = K sigma_zz scanned ("K*" is the
#: derived closure 1 + 2 tan^2 varphi that makes theta = 0 stationary)
CHUTE_VARPHIS = (0.2, 0.4, 0.6)
CHUTE_CLOSURES = ("K*", 1.0, 0.5, 2.0)
#: relative ``|max ratio - tan(varphi)|`` -- scan spacing pi/1e5 refined by bounded Brent to 1e-12
#: rad on a quadratic peak gives a value error ~1e-20; rounding of the ratio ~1e-15
SCAN_TOL = 1e-10
#: ``|argmax theta|`` (rad) for "the maximum is at the plane-parallel direction" -- on a quadratic
#: peak a value resolution of ~1e-15 fixes theta only to ~sqrt(1e-15) ~ 3e-8
ARGMAX_TOL = 1e-5
#: neutral curve -- (delta, h) for the eigenvalues, decaying and growing cases, delta < 1 too
NEUTRAL_RATE_CASES = ((1.2, 3.0), (2.0, 1.0), (5.0, 0.5), (1.5, 10.0), (0.5, 2.0))
#: deltas where h_c is found as the root of the collocated top eigenvalue
NEUTRAL_HC_DELTAS = (1.1, 1.5, 2.0, 3.0, 5.0)
#: Chebyshev collocation orders -- the check and the one whose change estimates its error
CHEB_N, CHEB_N_FINE = 28, 36
#: relative error (to max(1, ``|lambda|``)) of eigenvalues and h_c -- spectral collocation at N = 28
#: is accurate to ~1e-12 (the N = 36 change estimates it), rounding ~1e-13
NEUTRAL_TOL = 1e-9
#: max ``|mode / mode(0) - cos(pi z / 2h)|`` at the collocation nodes (eigenvector accuracy of the
#: same collocation, ~1e-11; the mode is normalised at the surface)
MODE_TOL = 1e-8
#: "stable at small h" -- the top eigenvalue is checked at this fraction of the measured h_c
SMALL_H_FRACTION = 0.5


def _is_zero(e) -> bool:
    return sp.simplify(e) == 0


# --------------------------------------------------------------------------- Eq. (2)


@claim(
    "stress-limits",
    "Eq. (2) and the text after it",
    "sigma_ij = eta (v_i,j + v_j,i) + sigma0_ij (rho + (1-rho) delta_ij): in a static state "
    "rho = 1, v = 0, sigma_ij = sigma0_ij; for rho = 0 the shear stresses are proportional to "
    "the strain rates as in ordinary fluids; the diagonal sigma^s_ii equals sigma0_ii.",
    "symbolic",
)
def check_stress_limits() -> Outcome:
    """Check the claim ``stress-limits``: judge what is measured.

    The judge is :func:`judge_stress_limits`, the measurement :func:`measure_stress_limits`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_stress_limits(measure_stress_limits())


@dataclass(frozen=True)
class StressLimitsMeasurement:
    """What the stress-limits check derived from Eq. 2.

    Attributes:
        nonzero: statement -> number of nonzero entries of its residual matrix (generic
            symmetric ``sigma0`` and velocity gradient).
        residuals: the residual matrices as text.
        sigma0_in_fluid_shear: off-diagonal entries at ``rho = 0`` that still contain
            ``sigma0``.
        fluid_shear_xz: that ``xz`` entry, as text.
        kronecker_is_control_delta: the ``delta_ij`` of Eq. 2 appears as the control
            parameter delta of Eq. 4 in the tensor.
    """

    nonzero: dict[str, int]
    residuals: dict[str, str]
    sigma0_in_fluid_shear: int
    fluid_shear_xz: str
    kronecker_is_control_delta: bool


def measure_stress_limits() -> StressLimitsMeasurement:
    """Derive the three limits stated after Eq. 2 (:mod:`theory.stress`) as residual matrices.

    Returns:
        The :class:`StressLimitsMeasurement`.
    """
    lim = stress.stress_limits()
    mats = {
        "static (rho=1, v=0) minus sigma0": lim.static_residual,
        "fluid (rho=0) minus [eta e + diag sigma0]": lim.fluid_residual,
        "diagonal of static part minus sigma0_ii": lim.diagonal_residual,
    }
    off = [lim.fluid_shear[i, j] for i in range(3) for j in range(3) if i != j]
    return StressLimitsMeasurement(
        nonzero={k: sum(int(not _is_zero(e)) for e in m) for k, m in mats.items()},
        residuals={k: str(m.tolist()) for k, m in mats.items()},
        sigma0_in_fluid_shear=sum(
            1 for e in off if any(s.name.startswith("sigma0") for s in e.free_symbols)),
        fluid_shear_xz=str(lim.fluid_shear[0, 2]),
        kronecker_is_control_delta=delta in stress.stress_tensor().free_symbols,
    )


def judge_stress_limits(m: StressLimitsMeasurement) -> Outcome:
    """Confirmed if every residual entry vanishes (``STRESS_TOL``), else refuted.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    bad = {k: v for k, v in m.nonzero.items() if v}
    err = sum(m.nonzero.values()) + m.sigma0_in_fluid_shear
    ok = err <= STRESS_TOL
    if ok:
        note = (
            "Exact for generic symmetric sigma0_ij and a generic velocity gradient: every "
            "residual entry simplifies to 0. At rho = 0 the off-diagonal stresses are eta "
            f"times the strain rates only (xz: {m.fluid_shear_xz}; no sigma0 in any of them), "
            "while the normal stresses keep sigma0_ii plus 2 eta v_i,i: a Newtonian fluid "
            "with a static pressure, as the text says. "
        )
    else:
        note = (
            "A limit stated after Eq. (2) does not follow from Eq. (2): nonzero residual "
            f"entries {bad or 'none'}; off-diagonal entries at rho = 0 containing sigma0: "
            f"{m.sigma0_in_fluid_shear}. "
        )
    note += ("Notation: the delta_ij of Eq. (2) is the Kronecker symbol"
             + (" (the tensor does not contain the control parameter delta of Eq. 4)."
                if not m.kronecker_is_control_delta else
                ", but the tensor contains the control parameter delta of Eq. (4)."))
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="sigma(rho=1,v=0) = sigma0; sigma_ij(rho=0, i!=j) = eta(v_i,j + v_j,i); "
        "sigma^s_ii = sigma0_ii",
        measured=dict(m.residuals) | {"fluid shear xz": m.fluid_shear_xz},
        error=float(err),
        tolerance=float(STRESS_TOL),  # number of nonzero residual entries allowed
        note=note,
        evidence={"nonzero_residual_entries": m.nonzero,
                  "sigma0_in_fluid_shear": m.sigma0_in_fluid_shear},
    )


falsifiers("stress-limits", {
    "tests/test_falsify_basics.py::test_stress_limits_all_residuals_zero_confirmed":
        "confirmed",
    "tests/test_falsify_basics.py::test_stress_limits_fluid_loses_normal_stress_refuted":
        "refuted",
    "tests/test_falsify_basics.py::test_stress_limits_static_shear_at_rho0_refuted": "refuted",
})

# --------------------------------------------------------------------------- Eqs. (3)-(4)


@dataclass(frozen=True)
class PhaseStabilityMeasurement:
    """Sets of delta (sympy) derived from the linearisation of Eqs. 3-4.

    Attributes:
        solid_unstable: where ``rho = 1`` is unstable: the linear rate ``f'(1) > 0``, plus
            the marginal points (rate 0) where the leading nonlinear term of ``u_t``
            (``rho = 1 - u``, small ``u > 0``) is positive.
        fluid_unstable: the same for ``rho = 0`` (``rho = u``).
        both_linearly_stable: where both linear rates are negative.
        marginal_ut: the leading nonlinear ``u_t`` at each marginal point (text).
        delta_at_phi0: ``delta = (phi - phi_0)/(phi_1 - phi_0)`` at ``phi_0``.
        delta_at_phi1: the same at ``phi_1``.
        delta_increases_with_phi: its slope is positive for ``phi_1 > phi_0``.
        eq4_residual: Eq. 3 with ``F = -rho + delta``, ``D = a = 1``, minus Eq. 4 (local
            term).
        eq3_rate_factor: Eq. 3 rate / Eq. 4 rate (the same for both phases: ``a``).
        rates: ``f'(0)``, ``f'(1)``, ``f'(delta)`` as text.
        fixed_points: the roots of ``f``.
        k_term: the wave-number part ``s(k) - s(0)`` of the Eq. 3 dispersion relation.
    """

    solid_unstable: sp.Set
    fluid_unstable: sp.Set
    both_linearly_stable: sp.Set
    marginal_ut: dict[str, str]
    delta_at_phi0: sp.Expr
    delta_at_phi1: sp.Expr
    delta_increases_with_phi: bool
    eq4_residual: sp.Expr
    eq3_rate_factor: sp.Expr
    rates: dict[str, str]
    fixed_points: tuple[str, ...]
    k_term: str = ""


def _unstable_set(rate: sp.Expr, state: int) -> tuple[sp.Set, dict[str, str]]:
    """delta where the uniform state rho* = state is unstable (linearly, or at a marginal
    point by the leading nonlinear term of u_t for small u > 0)."""
    reals = sp.S.Reals
    unstable = sp.solveset(rate > 0, delta, reals)
    marginal = sp.solveset(sp.Eq(rate, 0), delta, reals)
    if not isinstance(marginal, sp.FiniteSet):
        raise RuntimeError(f"marginal set of rho = {state} is not a finite set: {marginal}")
    u = sp.Symbol("u", positive=True)
    texts = {}
    for dm in marginal:
        # rho = 1 - u: u_t = -f(1 - u); rho = u: u_t = f(u)
        ut = sp.expand(-reaction(1 - u, dm) if state == 1 else reaction(u, dm))
        poly = sp.Poly(ut, u)
        low = min(poly.monoms())[0]
        lead = poly.coeff_monomial(u**low)
        texts[f"rho={state} at delta={dm}"] = str(sp.factor(ut))
        if lead > 0:
            unstable = sp.Union(unstable, sp.FiniteSet(dm))
    return unstable, texts


def measure_phase_stability() -> PhaseStabilityMeasurement:
    """Linearise Eqs. 3-4 about the phases (:mod:`theory.phases`) and map phi onto delta.

    Returns:
        The :class:`PhaseStabilityMeasurement`.
    """
    d = phases.phase_stability_derivation()
    solid, t1 = _unstable_set(d.rate_solid, 1)
    fluid, t0 = _unstable_set(d.rate_fluid, 0)
    both = sp.Intersection(sp.solveset(d.rate_fluid < 0, delta, sp.S.Reals),
                           sp.solveset(d.rate_solid < 0, delta, sp.S.Reals))
    dphi = phases.delta_of_phi()
    w = sp.Symbol("w", positive=True)  # phi_1 - phi_0 > 0
    slope = sp.diff(dphi, phi).subs(phi1, phi0 + w)
    f0 = sp.simplify(d.rate_fluid_eq3 / d.rate_fluid)
    f1 = sp.simplify(d.rate_solid_eq3 / d.rate_solid)
    return PhaseStabilityMeasurement(
        solid_unstable=solid,
        fluid_unstable=fluid,
        both_linearly_stable=both,
        marginal_ut=t1 | t0,
        delta_at_phi0=sp.simplify(dphi.subs(phi, phi0)),
        delta_at_phi1=sp.simplify(dphi.subs(phi, phi1)),
        delta_increases_with_phi=bool(sp.simplify(slope).is_positive),
        eq4_residual=d.eq4_residual,
        eq3_rate_factor=f0 if sp.simplify(f0 - f1) == 0 else sp.nan,
        rates={"rho=0": str(d.rate_fluid), "rho=1": str(d.rate_solid),
               "rho=delta": str(d.rate_middle)},
        fixed_points=tuple(map(str, phases.fixed_points())),
        k_term=str(sp.simplify(phases.dispersion_relation(1, general=True)
                               - d.rate_solid_eq3)),
    )


def _phi_text(s: sp.Set) -> str:
    """A set of delta written as a condition on phi (delta = 0 <-> phi_0, 1 <-> phi_1)."""
    def end(e):
        return {0: "phi_0", 1: "phi_1"}.get(e, str(sp.simplify(phi0 + e * (phi1 - phi0))))

    if s is sp.S.EmptySet:
        return "never"
    if isinstance(s, sp.Union):
        return " or ".join(_phi_text(a) for a in s.args)
    if isinstance(s, sp.FiniteSet):
        return " or ".join(f"phi = {end(e)}" for e in s)
    if isinstance(s, sp.Interval):
        lo, hi = s.start, s.end
        if lo == -sp.oo and hi == sp.oo:
            return "every phi"
        if lo == -sp.oo:
            return f"phi {'<' if s.right_open else '<='} {end(hi)}"
        if hi == sp.oo:
            return f"phi {'>' if s.left_open else '>='} {end(lo)}"
        return (f"{end(lo)} {'<' if s.left_open else '<='} phi "
                f"{'<' if s.right_open else '<='} {end(hi)}")
    return str(s)


def _contradiction(printed: sp.Set, derived: sp.Set) -> tuple[str, sp.Set]:
    """How the printed set of delta (where a property is asserted) sits in the derived one:
    'holds' (inside), 'boundary' (outside only at isolated points) or 'fails'."""
    wrong = sp.Complement(printed, derived)
    if wrong is sp.S.EmptySet:
        return "holds", wrong
    if isinstance(wrong, sp.FiniteSet):
        return "boundary", wrong
    return "fails", wrong


#: phase-stability -- the paper's own words that make "unstable if phi <= phi_1" a
#: misprint of "phi >= phi_1", quoted in the note; the corrected statement is judged by the
#: same rule as the printed ones (holds: confirmed; off at isolated points: refined)
MISPRINT_QUOTES = (
    "'For phi_0 < phi < phi_1 both static (rho = 1) and dynamic (rho = 0) phases are linearly "
    "stable'", "'For delta > 1 it [rho = 1] is stable at small h, but loses stability at a "
    "certain threshold h_c > 1'")
MISPRINT_VERDICT = {"holds": "confirmed", "boundary": "refined", "fails": "refuted"}


@claim(
    "phase-stability",
    "Eqs. (3)-(4) and the paragraph before Eq. (4)",
    "The static equilibrium is unstable if phi <= phi_1; the dynamic phase rho = 0 is unstable "
    "if phi < phi_0; for phi_0 < phi < phi_1 both phases are linearly stable (coexistence, "
    "Bagnold hysteresis); F = -rho + delta with D = a = 1 gives Eq. (4).",
    "symbolic",
)
def check_phase_stability() -> Outcome:
    """Check the claim ``phase-stability``: judge what is measured.

    The judge is :func:`judge_phase_stability`, the measurement :func:`measure_phase_stability`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_phase_stability(measure_phase_stability())


def judge_phase_stability(m: PhaseStabilityMeasurement) -> Outcome:
    """Each printed statement is compared with the derived sets: it is contradicted where it
    asserts a property (instability, or stability of both phases) that the model does not
    have. At isolated points only (a misplaced boundary) the statement is refined; on an
    interval it is refuted. The printed phi conditions are mapped to delta by the measured
    ``delta(phi_0)``, ``delta(phi_1)`` (delta increases with phi).

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        ValueError: delta does not increase with phi.
    """
    if not m.delta_increases_with_phi:
        raise ValueError("delta(phi) does not increase with phi: the printed phi conditions "
                         "cannot be mapped onto delta intervals")
    d0, d1 = m.delta_at_phi0, m.delta_at_phi1
    printed = {  # the paper's conditions, in delta
        "static equilibrium unstable if phi <= phi_1":
            (sp.Interval(-sp.oo, d1), m.solid_unstable),
        "rho = 0 unstable if phi < phi_0":
            (sp.Interval.open(-sp.oo, d0), m.fluid_unstable),
        "both linearly stable for phi_0 < phi < phi_1":
            (sp.Interval.open(d0, d1), m.both_linearly_stable),
    }
    status = {k: _contradiction(p, dv) for k, (p, dv) in printed.items()}
    eq4_ok = sp.simplify(m.eq4_residual) == 0
    kinds = [s for s, _ in status.values()] + ["holds" if eq4_ok else "fails"]
    verdict = ("refuted" if "fails" in kinds else
               "refined" if "boundary" in kinds else "confirmed")
    derived = {"rho=1 unstable": _phi_text(m.solid_unstable),
               "rho=0 unstable": _phi_text(m.fluid_unstable),
               "both linearly stable": _phi_text(m.both_linearly_stable)}
    note = (
        f"Linearising f(rho) = rho(1-rho)(rho-delta): uniform perturbations grow at f'(0) = "
        f"{m.rates['rho=0']}, f'(1) = {m.rates['rho=1']}, f'(delta) = {m.rates['rho=delta']}; "
        f"Eq. (3) multiplies both rates by {m.eq3_rate_factor} and adds {m.k_term or '?'} for "
        f"a perturbation of wave number k. "
        f"Where a linear rate vanishes the leading nonlinear term decides "
        f"({'; '.join(f'{k}: u_t = {v}' for k, v in m.marginal_ut.items())}). Derived: "
        f"rho = 1 is unstable iff {derived['rho=1 unstable']}, rho = 0 iff "
        f"{derived['rho=0 unstable']}; both are linearly stable iff "
        f"{derived['both linearly stable']}. Eq. (3) with F = -rho + delta, D = a = 1 "
        + ("gives Eq. (4) exactly. " if eq4_ok else
           f"does NOT give Eq. (4) (residual {m.eq4_residual}). ")
    )
    for k, (s, wrong) in status.items():
        if s == "fails":
            note += (f"As printed, '{k}' is refuted: it is contradicted for "
                     f"{_phi_text(wrong)}; the model gives {derived[_key(k)]}. ")
        elif s == "boundary":
            note += (f"'{k}' holds except at {_phi_text(wrong)} (a misplaced boundary); "
                     f"the model gives {derived[_key(k)]}. ")
        else:
            note += f"'{k}' holds as written. "
    if status["static equilibrium unstable if phi <= phi_1"][0] != "holds":
        note += ("Corrected statement: the static equilibrium is unstable if "
                 f"{derived['rho=1 unstable']}. ")
    fixed, fixed_wrong = _contradiction(sp.Interval(d1, sp.oo), m.solid_unstable)
    fixed_verdict = MISPRINT_VERDICT[fixed]
    how = "holds" if fixed == "holds" else f"is contradicted for {_phi_text(fixed_wrong)}"
    note += (f"Read as the misprint of 'phi >= phi_1' that the paper's own text implies (its "
             f"F = -rho + delta gives the static phase the rate f'(1) = {m.rates['rho=1']}, "
             f"and it writes {'; '.join(MISPRINT_QUOTES)}), the statement {how}: "
             f"{fixed_verdict} (the verdict of the claim is that of the statement as printed).")
    return Outcome(
        verdict,
        expected={k: k for k in printed} | {"Eq. (4)": "Eq. (3) with F = -rho + delta, "
                                                        "D = a = 1"},
        measured=derived | {"Eq.(3) - Eq.(4) at D = a = 1": str(m.eq4_residual),
                            "fixed points": list(m.fixed_points),
                            "read as phi >= phi_1": fixed_verdict},
        note=note,
        evidence={"status": {k: [s, str(w)] for k, (s, w) in status.items()},
                  "rates": m.rates, "marginal_ut": m.marginal_ut},
    )


def _key(statement: str) -> str:
    return ("rho=1 unstable" if statement.startswith("static") else
            "rho=0 unstable" if statement.startswith("rho = 0") else "both linearly stable")


falsifiers("phase-stability", {
    "tests/test_falsify_basics.py::test_phase_reversed_inequality_refuted": "refuted",
    "tests/test_falsify_basics.py::test_phase_model_as_printed_confirmed": "confirmed",
    "tests/test_falsify_basics.py::test_phase_only_boundary_point_misplaced_refined": "refined",
    "tests/test_falsify_basics.py::test_phase_no_coexistence_window_refuted": "refuted",
    "tests/test_falsify_basics.py::test_phase_eq4_not_recovered_refuted": "refuted",
})

# --------------------------------------------------------------------------- front


def _front_miss(V: float, delta_: float, eps: float, rtol: float) -> float:
    """Signed miss of the orbit leaving the saddle rho = 1 of rho'' + V rho' + f(rho) = 0.

    Negative: it crosses rho = 0 with rho' < 0 (overshoot); positive: it turns back
    (rho' = 0) or settles at rho = delta before reaching 0 (undershoot). Zero on the
    heteroclinic orbit 1 -> 0, i.e. at the front speed.
    """

    def f(r):
        return r * (1 - r) * (r - delta_)

    mu = 0.5 * (-V + math.sqrt(V * V - 4 * (delta_ - 1)))  # unstable eigenvalue at rho = 1

    def rhs(_, y):
        return (y[1], -V * y[1] - f(y[0]))

    def hit0(_, y):
        return y[0]

    def turn(_, y):
        return y[1]

    hit0.terminal, hit0.direction = True, -1
    turn.terminal, turn.direction = True, 1
    sol = solve_ivp(rhs, (0.0, 400.0), (1 - eps, -eps * mu), method="DOP853", rtol=rtol,
                    atol=1e-15, events=(hit0, turn))
    if sol.t_events[0].size:
        return float(sol.y_events[0][0][1])
    if sol.t_events[1].size:
        return float(sol.y_events[1][0][0])
    return float(sol.y[0][-1])


def _branch_slope(V: float, delta_: float, from_solid: bool, eps: float, rtol: float) -> float:
    """rho' where the unstable manifold of rho = 1 (or, integrating backward, the stable
    manifold of rho = 0) of rho'' + V rho' + f(rho) = 0 crosses rho = 1/2; nan if it does not."""

    def rhs(_, y):
        r = y[0]
        return (y[1], -V * y[1] - r * (1 - r) * (r - delta_))

    def half(_, y):
        return y[0] - 0.5

    half.terminal = True
    if from_solid:
        mu = 0.5 * (-V + math.sqrt(V * V - 4 * (delta_ - 1)))  # > 0 at the saddle rho = 1
        y0, span = (1 - eps, -eps * mu), (0.0, 200.0)
    else:
        mu = 0.5 * (-V - math.sqrt(V * V + 4 * delta_))  # < 0 at the saddle rho = 0
        y0, span = (eps, eps * mu), (0.0, -200.0)
    sol = solve_ivp(rhs, span, y0, method="DOP853", rtol=rtol, atol=1e-15, events=half)
    return float(sol.y_events[0][0][1]) if sol.t_events[0].size else math.nan


def _mismatch(V: float, delta_: float, eps: float, rtol: float) -> float:
    """Smooth in V: zero when the two manifolds meet, i.e. on the heteroclinic front."""
    return _branch_slope(V, delta_, True, eps, rtol) - _branch_slope(V, delta_, False, eps, rtol)


def shoot_front_speed(delta_: float, eps: float = 1e-7, rtol: float = 1e-12) -> float:
    """Front speed by shooting, independent of Eq. 4's exact solution.

    A cheap, loose shot from ``rho = 1`` (bracket [-1.5, 1.5]: only ``|V| < 1.5`` is assumed)
    locates the root to 1e-4; the two manifolds are then matched at ``rho = 1/2`` with tight
    tolerances, a smooth condition on which Brent's method converges fast.

    Args:
        delta_: the control parameter delta of Eq. 4.
        eps: offset of the start from the saddles along their manifolds.
        rtol: relative tolerance of the DOP853 integration.

    Returns:
        The front speed V (toward ``rho = 0``).
    """
    coarse = brentq(_front_miss, -1.5, 1.5, args=(delta_, 1e-5, 1e-8), xtol=1e-4)
    return brentq(_mismatch, coarse - 1e-3, coarse + 1e-3, args=(delta_, eps, rtol),
                  xtol=1e-13)


#: the paper's formula and coexistence point (the claim's expected values)
PAPER_FRONT_SPEED = (1 - 2 * delta) / sp.sqrt(2)
PAPER_COEXISTENCE_DELTA = sp.Rational(1, 2)


@dataclass(frozen=True)
class FrontSpeedMeasurement:
    """What the front-speed check derived and shot.

    Attributes:
        speed: the derived speed V of the exact front ``rho = 1/(1 + exp(kappa (x - V t)))``
            (:mod:`theory.front`).
        kappa: its steepness.
        residual: its residual in Eq. 4.
        energy_speed: V from the energy identity ``V int rho_xi^2 = V(1) - V(0)``.
        maxwell_delta: the delta where V = 0 (coexistence).
        potential_gap: the potential difference ``V(1) - V(0)`` of the two phases.
        deltas: the deltas shot (``FRONT_DELTAS``).
        V_shooting: the shot speeds of the travelling-wave ODE at ``FRONT_SHOT``.
        shooting_spread: the largest change of V under ``FRONT_SHOT_LOOSE`` (the shooting's
            error estimate).
        selection: the derived pushed/pulled quantities (for the note only).
    """

    speed: sp.Expr
    kappa: sp.Expr
    residual: sp.Expr
    energy_speed: sp.Expr
    maxwell_delta: sp.Expr
    potential_gap: sp.Expr
    deltas: tuple[float, ...]
    V_shooting: tuple[float, ...]
    shooting_spread: float
    selection: dict[str, str]


def measure_front_speed() -> FrontSpeedMeasurement:
    """Derive the exact front of Eq. 4 and shoot the travelling-wave ODE at ``FRONT_DELTAS``.

    Returns:
        The :class:`FrontSpeedMeasurement`.
    """
    fd = front.front_derivation()
    sd = front.front_selection_derivation()
    V = tuple(shoot_front_speed(d, **FRONT_SHOT) for d in FRONT_DELTAS)
    spread = max(abs(shoot_front_speed(FRONT_DELTAS[i], **FRONT_SHOT_LOOSE) - V[i])
                 for i in (0, -1))
    return FrontSpeedMeasurement(
        speed=fd.speed, kappa=fd.kappa, residual=fd.residual, energy_speed=fd.energy_speed,
        maxwell_delta=fd.maxwell_delta, potential_gap=fd.potential_gap,
        deltas=FRONT_DELTAS, V_shooting=V, shooting_spread=float(spread),
        selection={"k_star": str(sd.k_star), "c_lin": str(sd.c_lin),
                   "pushed_pulled_delta": str(sd.pushed_pulled_delta),
                   "speed_excess": str(sd.speed_excess),
                   "k_star_solid": str(sd.k_star_solid), "c_lin_solid": str(sd.c_lin_solid),
                   "pushed_pulled_delta_solid": str(sd.pushed_pulled_delta_solid),
                   "selected": str(sd.selected)},
    )


@claim(
    "front-speed",
    "text after Eq. (4)",
    "For phi_0 < phi < phi_1 Eq. (4) has a moving front connecting rho = 1 and rho = 0; its "
    "speed in the direction of rho = 0 is V = (1 - 2 delta)/sqrt(2); at delta = 1/2 both "
    "phases coexist.",
    "symbolic",
)
def check_front_speed() -> Outcome:
    """Check the claim ``front-speed``: judge what is measured.

    The judge is :func:`judge_front_speed`, the measurement :func:`measure_front_speed`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_front_speed(measure_front_speed())


def judge_front_speed(m: FrontSpeedMeasurement) -> Outcome:
    """Confirmed if the derived and shot speeds are the printed one within ``FRONT_TOL``.

    Open if the shooting does not resolve ``FRONT_TOL`` by ``RESOLVE_FACTOR``; refuted if any
    part (speed, shooting, coexistence at delta = 1/2) fails.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    paper = sp.lambdify(delta, PAPER_FRONT_SPEED)
    rows = [{"delta": d, "V_printed": float(paper(d)), "V_shooting": v}
            for d, v in zip(m.deltas, m.V_shooting, strict=True)]
    err = max(abs(r["V_shooting"] - r["V_printed"]) for r in rows)
    parts = {
        "exact front solves Eq. (4)": sp.simplify(m.residual) == 0,
        "derived speed is the printed V": _is_zero(m.speed - PAPER_FRONT_SPEED),
        "energy identity gives the printed V": _is_zero(m.energy_speed - PAPER_FRONT_SPEED),
        "V = 0 (coexistence) at delta = 1/2": _is_zero(m.maxwell_delta
                                                      - PAPER_COEXISTENCE_DELTA),
        "shooting agrees with the printed V": err <= FRONT_TOL,
    }
    evidence = {"table": rows, "parts": parts, "shooting_spread": m.shooting_spread,
                "selection": m.selection}
    common = dict(expected=str(PAPER_FRONT_SPEED), measured={
        "derived V": str(m.speed), "max |V_shooting - V_printed|": err,
        "coexistence delta": str(m.maxwell_delta)}, evidence=evidence)
    if m.shooting_spread > FRONT_TOL / RESOLVE_FACTOR:
        return Outcome("open", error=err, tolerance=FRONT_TOL, **common, note=(
            f"The shooting does not resolve the tolerance: its error estimate (change under "
            f"looser settings) is {m.shooting_spread:.1e} > {FRONT_TOL / RESOLVE_FACTOR:.0e}."))
    ok = all(parts.values())
    failed = [k for k, v in parts.items() if not v]
    s = m.selection
    note = (
        f"The ansatz rho = 1/(1 + exp(kappa (x - V t))) solves Eq. (4) "
        f"{'exactly' if parts['exact front solves Eq. (4)'] else 'NOT'} with kappa = "
        f"{m.kappa}, V = {m.speed} (residual {m.residual}); the energy identity "
        f"V int rho_xi^2 = V(1) - V(0) = {m.potential_gap} gives V = {m.energy_speed}; V = 0 at "
        f"delta = {m.maxwell_delta}. Shooting the travelling-wave ODE (unstable manifold of "
        f"rho = 1 matched at rho = 1/2 with the stable manifold of rho = 0) at "
        f"{len(rows)} deltas in (0, 1) gives max |V_shooting - V_printed| = {err:.1e} "
        f"(tolerance {FRONT_TOL:.0e}; the shooting's own error estimate, the change under "
        f"looser settings, is {m.shooting_spread:.1e}). "
    )
    note += ("Everything stated holds. " if ok else f"Fails: {', '.join(failed)}. ")
    note += (
        "Beside the claim (derived from the linearisation, theory.front): for delta < 0 "
        f"rho = 0 is unstable and the leading edge has c(k) minimal at k* = {s['k_star']}, "
        f"c_lin = {s['c_lin']}; the exact front (decay rate kappa = {m.kappa}) is selected "
        f"while kappa >= k*, i.e. for delta >= {s['pushed_pulled_delta']}, pulled beyond "
        f"(V - c_lin = {s['speed_excess']} >= 0: the criterion is the decay rate, not the "
        f"speed); into rho = 1 (delta > 1) k* = {s['k_star_solid']}, c_lin = "
        f"{s['c_lin_solid']}, pushed up to delta = {s['pushed_pulled_delta_solid']}. The "
        "simulation check reports time-stepped fronts there (not judged: outside the claim)."
    )
    return Outcome("confirmed" if ok else "refuted", error=err, tolerance=FRONT_TOL,
                   note=note, **common)


falsifiers("front-speed", {
    "tests/test_falsify_basics.py::test_front_as_derived_confirmed": "confirmed",
    "tests/test_falsify_basics.py::test_front_shooting_off_by_1e6_refuted": "refuted",
    "tests/test_falsify_basics.py::test_front_derived_speed_differs_refuted": "refuted",
    "tests/test_falsify_basics.py::test_front_coexistence_elsewhere_refuted": "refuted",
    "tests/test_falsify_basics.py::test_front_shooting_unresolved_open": "open",
})

# --------------------------------------------------------------------------- Eqs. (5)-(6)


def _scan_max_ratio(s_xx: float, s_zz: float, s_xz: float) -> tuple[float, float]:
    """max_theta |sigma_mn/sigma_nn| in the x-z plane by a dense scan + bounded refinement.

    Plain numpy rotation of the 2x2 stress, independent of the Mohr formula.
    Returns (max value, argmax theta in (-pi/2, pi/2]).
    """
    S = np.array([[s_xx, s_xz], [s_xz, s_zz]])

    def ratio(th):
        th = np.asarray(th, dtype=float)
        nvec = np.stack([-np.sin(th), np.cos(th)])
        mvec = np.stack([np.cos(th), np.sin(th)])
        s_nn = np.einsum("i...,ij,j...->...", nvec, S, nvec)
        s_mn = np.einsum("i...,ij,j...->...", mvec, S, nvec)
        return np.abs(s_mn / s_nn)

    grid = np.linspace(-np.pi / 2, np.pi / 2, 100001)
    vals = ratio(grid)
    i = int(np.argmax(vals))
    dth = grid[1] - grid[0]
    res = minimize_scalar(lambda th: -ratio(th), bounds=(grid[i] - dth, grid[i] + dth),
                          method="bounded", options={"xatol": 1e-12})
    return float(-res.fun), float(res.x)


@dataclass(frozen=True)
class ChuteStaticsMeasurement:
    """The derived statics of Eqs. 5-6 and the dense scan of the yield direction.

    Attributes:
        sigma_zz: the derived ``sigma_zz`` (Eq. 6, :mod:`theory.chute_statics`).
        sigma_xz: the derived ``sigma_xz``.
        sigma_xx_x: the derived ``sigma_xx,x``.
        eq5_residuals: the two residuals of Eq. 5.
        shear_to_normal: the derived static ratio ``sigma_xz / sigma_zz``.
        conventions: the (stress sign, x sign) pairs for which Eq. 1 at rest equals Eq. 5.
        K_required: the closure ``K* = 1 + 2 tan^2 varphi`` that makes theta = 0 stationary.
        K_minimising: the K where the Mohr maximum's derivative in K vanishes.
        curvature_at_K_required: the ratio's curvature in theta at theta = 0 under ``K*``
            (< 0: a maximum).
        phi_isotropic: the Mohr maximum under the isotropic closure K = 1.
        ratio_near_y: ``|sigma_mn / sigma_nn|`` for n in the y-z plane near y and m = x.
        ratio_near_y_limit: its limit toward y (infinite: the 3-D maximum is unbounded).
        scan: per inclination and closure ``sigma_xx = K sigma_zz``, the dense-scan maximum
            of ``|sigma_mn / sigma_nn|`` over the x-z plane, its argmax, ``tan(varphi)`` and
            the Mohr formula's value.
    """

    sigma_zz: sp.Expr
    sigma_xz: sp.Expr
    sigma_xx_x: sp.Expr
    eq5_residuals: tuple[sp.Expr, sp.Expr]
    shear_to_normal: sp.Expr
    conventions: tuple
    K_required: sp.Expr
    K_minimising: tuple
    curvature_at_K_required: sp.Expr
    phi_isotropic: sp.Expr
    ratio_near_y: sp.Expr
    ratio_near_y_limit: sp.Expr
    scan: tuple[dict, ...]


def measure_chute_statics() -> ChuteStaticsMeasurement:
    """Derive the statics of Eqs. 5-6 and scan the yield direction per inclination and closure.

    Returns:
        The :class:`ChuteStaticsMeasurement`.
    """
    st = cs.static_stresses()
    yd = cs.yield_direction()
    K_star = sp.lambdify(cs.T, yd.K_required)
    rows = []
    for vp in CHUTE_VARPHIS:
        t = math.tan(vp)
        for c in CHUTE_CLOSURES:
            Kv = float(K_star(t)) if c == "K*" else float(c)
            scan, arg = _scan_max_ratio(Kv, 1.0, -t)  # sigma_zz = 1, sigma_xz = -tan sigma_zz
            rows.append({"varphi": vp, "closure": c if c == "K*" else f"K={c:g}", "K": Kv,
                         "scan_max": scan, "argmax_theta": arg, "tan_varphi": t,
                         "mohr_max": float(cs.chute_yield_ratio(vp, Kv))})
    return ChuteStaticsMeasurement(
        sigma_zz=st.sigma_zz, sigma_xz=st.sigma_xz, sigma_xx_x=st.sigma_xx_x,
        eq5_residuals=st.eq5_residuals, shear_to_normal=st.shear_to_normal,
        conventions=st.conventions, K_required=yd.K_required, K_minimising=yd.K_minimising,
        curvature_at_K_required=yd.curvature_at_K_required, phi_isotropic=yd.phi_isotropic,
        ratio_near_y=yd.ratio_near_y, ratio_near_y_limit=yd.ratio_near_y_limit,
        scan=tuple(rows),
    )


@claim(
    "chute-statics",
    "Eqs. (5)-(6) and the paragraph after",
    "Without lateral stresses, Eq. (5) is solved by sigma_zz = -g cos(varphi) z, "
    "sigma_xz = g sin(varphi) z, sigma_xx,x = 0; in static equilibrium "
    "sigma_xz = -tan(varphi) sigma_zz; the most unstable yield direction is parallel to the "
    "inclined plane, so phi = |sigma_xz/sigma_zz|.",
    "symbolic",
)
def check_chute_statics() -> Outcome:
    """Check the claim ``chute-statics``: judge what is measured.

    The judge is :func:`judge_chute_statics`, the measurement :func:`measure_chute_statics`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_chute_statics(measure_chute_statics())


def judge_chute_statics(m: ChuteStaticsMeasurement) -> Outcome:
    """Eq. (6) and the static relation against the printed formulas (exact); the yield
    direction from the scan: the plane-parallel direction is the maximum for a closure if
    the scanned maximum equals tan(varphi) (SCAN_TOL) at theta = 0 (ARGMAX_TOL). For every
    closure: confirmed; for some only: refined (true under those closures); for none:
    refuted. error = the largest relative excess of the maximum over ``tan(varphi)``.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    eq6 = {
        "sigma_zz = -g cos(varphi) z": _is_zero(m.sigma_zz + g * sp.cos(varphi) * z),
        "sigma_xz = g sin(varphi) z": _is_zero(m.sigma_xz - g * sp.sin(varphi) * z),
        "sigma_xx,x = 0": _is_zero(m.sigma_xx_x),
        "Eq. (5) satisfied": all(_is_zero(e) for e in m.eq5_residuals),
        "sigma_xz = -tan(varphi) sigma_zz": _is_zero(m.shear_to_normal + sp.tan(varphi)),
    }
    rows = []
    for r in m.scan:
        ex = abs(r["scan_max"] - r["tan_varphi"]) / r["tan_varphi"]
        rows.append(r | {"excess": ex, "plane_is_max": bool(
            ex <= SCAN_TOL and abs(r["argmax_theta"]) <= ARGMAX_TOL)})
    err = max(r["excess"] for r in rows)
    closures = {}
    for r in rows:
        closures.setdefault(r["closure"], []).append(r["plane_is_max"])
    where = [c for c, v in closures.items() if all(v)]
    not_where = [c for c in closures if c not in where]
    mohr_err = max(abs(r["scan_max"] - r["mohr_max"]) / r["mohr_max"] for r in m.scan)
    eq6_ok = all(eq6.values())
    if not eq6_ok or not where:
        verdict = "refuted"
    else:
        verdict = "confirmed" if not not_where else "refined"
    note = (
        f"Eq. (5) with x-independent stresses and a traction-free surface integrates to "
        f"sigma_zz = {m.sigma_zz}, sigma_xz = {m.sigma_xz}, sigma_xx,x = {m.sigma_xx_x} "
        f"(sigma_xx(z) stays free); sigma_xz/sigma_zz = {m.shear_to_normal}. "
        + ("Eq. (6) and the static relation hold as printed. " if eq6_ok else
           f"Fails: {', '.join(k for k, v in eq6.items() if not v)}. ")
        + f"Sign convention: Eq. (5) is Eq. (1) at rest for (stress sign, x sign) = "
        f"{m.conventions} (compressive stresses positive, x downhill). Yield direction: a "
        f"dense scan of |sigma_mn/sigma_nn| over the x-z plane for varphi = "
        f"{', '.join(f'{v:g}' for v in CHUTE_VARPHIS)} finds the maximum at the "
        f"plane-parallel direction (= tan varphi to {SCAN_TOL:.0e}, at |theta| <= "
        f"{ARGMAX_TOL:.0e}) for the closures {where or 'none'}"
        + (f", not for {not_where} (largest excess over tan varphi {err:.2e})"
           if not_where else "") + ". "
    )
    if "K*" in where and not_where:
        note += (
            f"K* is the derived closure sigma_xx = K sigma_zz with K = {m.K_required} "
            f"(T = tan varphi), the only one that makes theta = 0 stationary; there "
            f"d^2|R|/dtheta^2 = {m.curvature_at_K_required} and phi_max(K) is smallest at "
            f"K = {list(m.K_minimising)}. Eq. (5) does not fix sigma_xx, so 'the most "
            "unstable direction is parallel to the plane' holds only under that closure; an "
            f"isotropic K = 1 gives phi = {m.phi_isotropic}. "
        )
    note += (
        f"The Mohr-circle formula (theory) agrees with the scan to {mohr_err:.1e}. With "
        f"sigma_yy = 0 as set in the text, directions n near y give |sigma_mn/sigma_nn| = "
        f"{m.ratio_near_y} -> {m.ratio_near_y_limit}: the maximum has to be restricted to the "
        "x-z plane."
    )
    return Outcome(
        verdict,
        expected="phi = |sigma_xz/sigma_zz| = tan(varphi) is max |sigma_mn/sigma_nn|",
        measured={"plane-parallel is the maximum for": where,
                  "not for": not_where, "max relative excess over tan(varphi)": err,
                  "K*": str(m.K_required)},
        error=err,
        tolerance=SCAN_TOL,
        note=note,
        evidence={"scan": rows, "eq6": eq6, "mohr_vs_scan": mohr_err},
        holds=(f"the plane-parallel direction is the yield direction only for the closures "
               f"{where} (K* = {m.K_required}), not for {not_where}"
               if verdict == "refined" else ""),
    )


falsifiers("chute-statics", {
    "tests/test_falsify_basics.py::test_chute_plane_max_for_every_closure_confirmed":
        "confirmed",
    "tests/test_falsify_basics.py::test_chute_plane_max_only_at_K_star_refined": "refined",
    "tests/test_falsify_basics.py::test_chute_plane_never_max_refuted": "refuted",
    "tests/test_falsify_basics.py::test_chute_eq6_wrong_refuted": "refuted",
})

# --------------------------------------------------------------------------- Eq. (7)


def _cheb(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev differentiation matrix on the N+1 Gauss-Lobatto points (Trefethen)."""
    xs = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.hstack([2.0, np.ones(N - 1), 2.0]) * (-1.0) ** np.arange(N + 1)
    X = np.tile(xs, (N + 1, 1)).T
    Dm = np.outer(c, 1 / c) / (X - X.T + np.eye(N + 1))
    return Dm - np.diag(Dm.sum(axis=1)), xs


def _cheb_operator(delta_: float, h_: float, N: int):
    """u_zz + (delta - 1) u on the interior nodes, u_z(0) = 0 eliminated, u(-h) = 0 removed.
    z = h (x - 1)/2 maps x = 1 to the surface and x = -1 to the bed."""
    Dm, xs = _cheb(N)
    D1 = Dm * (2.0 / h_)
    D2 = D1 @ D1
    elim = -D1[0, 1:N] / D1[0, 0]
    L = D2[1:N, 1:N] + np.outer(D2[1:N, 0], elim) + (delta_ - 1.0) * np.eye(N - 1)
    return L, elim, h_ * (xs - 1) / 2


def chebyshev_rates(delta_: float, h_: float, N: int = CHEB_N) -> np.ndarray:
    """Eigenvalues of the linearised problem of rho = 1 (Eq. 7's), by Chebyshev collocation.

    The operator is ``u_zz + (delta - 1) u`` with ``u_z(0) = 0``, ``u(-h) = 0``.

    Args:
        delta_: the control parameter delta of Eq. 4.
        h_: the layer depth h.
        N: the collocation order.

    Returns:
        The eigenvalues' real parts, in descending order.
    """
    L, _, _ = _cheb_operator(delta_, h_, N)
    ev = np.linalg.eigvals(L)
    return np.sort(ev.real)[::-1]


def chebyshev_top_mode(delta_: float, h_: float, N: int = CHEB_N
                       ) -> tuple[float, np.ndarray, np.ndarray]:
    """Top eigenvalue and eigenvector of the collocated problem of :func:`chebyshev_rates`.

    Args:
        delta_: the control parameter delta of Eq. 4.
        h_: the layer depth h.
        N: the collocation order.

    Returns:
        (top eigenvalue, nodes z from the surface z = 0 to the bed z = -h, its eigenvector
        normalised to 1 at the surface).
    """
    L, elim, zs = _cheb_operator(delta_, h_, N)
    w, v = np.linalg.eig(L)
    k = int(np.argmax(w.real))
    inner = v[:, k].real
    full = np.concatenate([[elim @ inner], inner, [0.0]])
    return float(w[k].real), zs, full / full[0]


@dataclass(frozen=True)
class NeutralCurveMeasurement:
    """The derived linear problem of rho = 1 (:mod:`theory.chute_stability`) and collocation.

    Attributes:
        static_residual: ``f(1)`` (``rho = 1`` is stationary).
        growth_rate: the derived ``lambda(h)``.
        h_c: the derived neutral curve.
        mode0: the derived n = 0 mode.
        text: further derived expressions for the note.
        rates: per (delta, h) the top collocated eigenvalue at ``CHEB_N`` and ``CHEB_N_FINE``
            and the largest deviation of its eigenvector from ``cos(pi z / 2h)``.
        hc: per delta the root ``h_c`` of the collocated top eigenvalue (both orders) and
            the top eigenvalue at ``SMALL_H_FRACTION`` of that root.
        delta_unit: the delta where the collocated ``h_c`` equals 1.
    """

    static_residual: sp.Expr
    growth_rate: sp.Expr
    h_c: sp.Expr
    mode0: sp.Expr
    text: dict[str, str]
    rates: tuple[dict, ...]
    hc: tuple[dict, ...]
    delta_unit: float


def measure_neutral_curve() -> NeutralCurveMeasurement:
    """Derive Eq. 7's linear problem and collocate it at the sampled (delta, h) and deltas.

    Returns:
        The :class:`NeutralCurveMeasurement`.
    """
    nd = chute_stability.neutral_curve_derivation()
    rates = []
    for dv, hv in NEUTRAL_RATE_CASES:
        lam, zs, vec = chebyshev_top_mode(dv, hv)
        lam_f = chebyshev_top_mode(dv, hv, CHEB_N_FINE)[0]
        rates.append({"delta": dv, "h": hv, "lambda_cheb": lam, "lambda_cheb_fine": lam_f,
                      "mode_dev": float(np.max(np.abs(vec - np.cos(np.pi * zs / (2 * hv)))))})
    hcs = []
    for dv in NEUTRAL_HC_DELTAS:
        roots = [brentq(lambda hh, dv=dv, N=N: chebyshev_rates(dv, hh, N)[0], 0.05, 1e3,
                        xtol=1e-14) for N in (CHEB_N, CHEB_N_FINE)]
        hcs.append({"delta": dv, "h_c_cheb": roots[0], "h_c_cheb_fine": roots[1],
                    "rate_small_h": float(chebyshev_rates(dv, SMALL_H_FRACTION * roots[0])[0])})
    d_unit = brentq(lambda dv: chebyshev_rates(dv, 1.0)[0], 1.0 + 1e-9, 1e3, xtol=1e-13)
    return NeutralCurveMeasurement(
        static_residual=reaction(sp.Integer(1)),
        growth_rate=nd.growth_rate, h_c=nd.h_c,
        mode0=nd.mode.subs(chute_stability.n, 0),
        text={"det": str(nd.det_oscillatory), "det_exp": str(nd.det_exponential),
              "det_lin": str(nd.det_linear), "eigenvalue": str(nd.eigenvalue),
              "h_threshold": str(nd.h_threshold), "hc_gt_one_below": str(nd.hc_gt_one_below),
              "bc_residuals": str(nd.bc_residuals)},
        rates=tuple(rates), hc=tuple(hcs), delta_unit=float(d_unit),
    )


#: the paper's formulas (the claim's expected values)
PAPER_GROWTH_RATE = delta - 1 - sp.pi**2 / (4 * h**2)
PAPER_HC = sp.pi / (2 * sp.sqrt(delta - 1))
PAPER_MODE = sp.cos(sp.pi * z / (2 * h))


@claim(
    "neutral-curve",
    "Eq. (7) and the paragraph before it",
    "rho = 1 is always a stationary solution; for delta > 1 it is stable at small h but loses "
    "stability at a certain threshold h_c > 1; the most dangerous mode is a cos(pi z/2h) with "
    "eigenvalue lambda(h) = delta - 1 - pi^2/(4 h^2); the neutral curve is "
    "h_c = pi/(2 sqrt(delta - 1)).",
    "symbolic",
)
def check_neutral_curve() -> Outcome:
    """Check the claim ``neutral-curve``: judge what is measured.

    The judge is :func:`judge_neutral_curve`, the measurement :func:`measure_neutral_curve`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_neutral_curve(measure_neutral_curve())


def judge_neutral_curve(m: NeutralCurveMeasurement) -> Outcome:
    """The derived formulas against the printed ones (exact), and the collocated eigenvalues,
    modes and roots against the printed formulas (NEUTRAL_TOL, MODE_TOL). All of that and
    'h_c > 1' at every sampled delta: confirmed; 'h_c > 1' only at some: refined (true in a
    narrower range); at none, or anything else failing: refuted.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    lam_p = sp.lambdify((h, delta), PAPER_GROWTH_RATE)
    hc_p = sp.lambdify(delta, PAPER_HC)
    rate_err = max(abs(r["lambda_cheb"] - lam_p(r["h"], r["delta"]))
                   / max(1.0, abs(lam_p(r["h"], r["delta"]))) for r in m.rates)
    hc_err = max(abs(r["h_c_cheb"] - hc_p(r["delta"])) / hc_p(r["delta"]) for r in m.hc)
    err = max(rate_err, hc_err)
    spread = max([abs(r["lambda_cheb"] - r["lambda_cheb_fine"]) for r in m.rates]
                 + [abs(r["h_c_cheb"] - r["h_c_cheb_fine"]) / r["h_c_cheb"] for r in m.hc])
    mode_dev = max(r["mode_dev"] for r in m.rates)
    parts = {
        "rho = 1 is stationary": _is_zero(m.static_residual),
        "derived lambda(h) is the printed one": _is_zero(m.growth_rate - PAPER_GROWTH_RATE),
        "derived h_c is Eq. (7)": _is_zero(m.h_c - PAPER_HC),
        "derived top mode is cos(pi z/2h)": _is_zero(m.mode0 - PAPER_MODE),
        "collocation matches lambda(h) and h_c": err <= NEUTRAL_TOL,
        "collocated top mode is cos(pi z/2h)": mode_dev <= MODE_TOL,
        "stable at small h": all(r["rate_small_h"] < 0 for r in m.hc),
    }
    above = [r["delta"] for r in m.hc if r["h_c_cheb"] > 1]
    below = [r for r in m.hc if r["h_c_cheb"] <= 1]
    evidence = {"eigenvalues": list(m.rates), "h_c": list(m.hc), "parts": parts,
                "cheb_N_spread": spread, "delta_where_h_c_is_1": m.delta_unit}
    common = dict(
        expected="lambda = delta - 1 - pi^2/(4h^2); h_c = pi/(2 sqrt(delta - 1)) > 1",
        measured={"lambda(h)": str(m.growth_rate), "h_c": str(m.h_c),
                  "max rel. error of collocation vs printed": err,
                  "h_c = 1 at delta (collocation)": m.delta_unit},
        evidence=evidence)
    if spread > NEUTRAL_TOL / RESOLVE_FACTOR:
        return Outcome("open", error=err, tolerance=NEUTRAL_TOL, **common, note=(
            f"The collocation does not resolve the tolerance: N = {CHEB_N} -> {CHEB_N_FINE} "
            f"changes the results by {spread:.1e} > {NEUTRAL_TOL / RESOLVE_FACTOR:.0e}."))
    if not all(parts.values()):
        verdict = "refuted"
    else:
        verdict = "confirmed" if not below else ("refined" if above else "refuted")
    note = (
        f"Linearising Eq. (4) at rho = 1 - u (f(1) = {m.static_residual}): u_t = u_zz + "
        f"(delta - 1) u, u_z(0) = 0, u(-h) = 0. The BC determinant is {m.text['det']} (none "
        f"for non-oscillatory modes: {m.text['det_exp']}, {m.text['det_lin']}), so the modes "
        f"are cos(k_n z) with k_n h = (2n+1) pi/2 (n = 0: {m.mode0}), "
        f"lambda_n = {m.text['eigenvalue']}; n = 0 is the most dangerous: lambda(h) = "
        f"{m.growth_rate}, h_c = {m.h_c}. Chebyshev collocation (N = {CHEB_N}; change to "
        f"N = {CHEB_N_FINE}: {spread:.0e}) matches the printed lambda(h) and, by root "
        f"finding, the printed h_c to {err:.1e} (tolerance {NEUTRAL_TOL:.0e}, relative); its "
        f"top eigenvector is cos(pi z/2h) to {mode_dev:.0e}; at {SMALL_H_FRACTION:g} h_c the "
        f"top eigenvalue is negative for {sum(r['rate_small_h'] < 0 for r in m.hc)} of "
        f"{len(m.hc)} deltas. "
    )
    failed = [k for k, v in parts.items() if not v]
    if failed:
        note += f"Fails: {', '.join(failed)}. "
    if below:
        note += (
            f"The aside 'h_c > 1' holds at delta = {above} but not at "
            + ", ".join(f"delta = {r['delta']:g} (h_c = {r['h_c_cheb']:.4f})" for r in below)
            + f": collocation puts h_c = 1 at delta = {m.delta_unit:.6f} (derived: "
            f"{m.text['hc_gt_one_below']}), so h_c > 1 only below it."
        )
    else:
        note += f"h_c > 1 at every sampled delta ({above})."
    holds = (f"h_c > 1 only for delta < {m.delta_unit:.6g} (= 1 + pi^2/4)"
             if verdict == "refined" else "")
    return Outcome(verdict, error=err, tolerance=NEUTRAL_TOL, note=note, holds=holds, **common)


falsifiers("neutral-curve", {
    "tests/test_falsify_basics.py::test_neutral_hc_above_one_everywhere_confirmed":
        "confirmed",
    "tests/test_falsify_basics.py::test_neutral_hc_below_one_at_large_delta_refined":
        "refined",
    "tests/test_falsify_basics.py::test_neutral_eigenvalue_off_refuted": "refuted",
    "tests/test_falsify_basics.py::test_neutral_unstable_at_small_h_refuted": "refuted",
    "tests/test_falsify_basics.py::test_neutral_hc_below_one_everywhere_refuted": "refuted",
    "tests/test_falsify_basics.py::test_neutral_collocation_unresolved_open": "open",
})
