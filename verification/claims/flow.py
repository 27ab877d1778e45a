"""Claims about the stationary flow: velocity profile (Eq. 9) and flux (Eq. 10).

Each check is ``judge_x(measure_x())``. ``measure_x`` derives (sympy, :mod:`theory.flow`),
evaluates the printed formula independently (scipy quad / dblquad of the formula as printed,
typed in here since that is what is judged, each with its own error estimate) and checks the
float path of :mod:`theory.flow` against closed-form integrals; it returns a small dataclass.
``judge_x`` only decides the verdict and writes the note from those numbers, so a stand-in
measurement drives it to any verdict (tests/test_falsify_flow.py). A numerical failure (a
quadrature whose own error estimate exceeds the tolerance, a float path that misses its
accuracy, sympy and quadrature disagreeing on a sign) raises with a message.

Claims ``velocity-profile`` (:class:`VelocityProfileMeasurement`) and ``flux``
(:class:`FluxMeasurement`, with :class:`FluxProfile` and :class:`AnsatzFlux` per sample).
Criteria constants: ``G_TEST``, ``QUAD_EPS``, ``VELOCITY_TOL``, ``FLUX_TOL``,
``VELOCITY_POINTS``, ``SPLINE_MIN_ORDER``, ``SPLINE_CONST``, ``CHEB_N``, ``CHEB_TOL``,
``ANSATZ_SAMPLES``; described, with their history, in docs/howto/criteria/flow.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import sympy as sp
from scipy.integrate import dblquad, quad

from theory import flow
from theory.symbols import A, eta, g, h, varphi, z

from ..registry import Outcome, claim, falsifiers

__all__ = [
    "ALPHA_PRINTED", "ANSATZ_SAMPLES", "CHEB_N", "CHEB_TOL", "FLUX_TOL", "G_TEST", "QUAD_EPS",
    "SPLINE_CONST", "SPLINE_MIN_ORDER", "VELOCITY_POINTS", "VELOCITY_TOL",
    "AnsatzFlux", "FluxMeasurement", "FluxProfile", "VelocityProfileMeasurement",
    "check_flux", "check_velocity_profile", "judge_flux", "judge_velocity_profile",
    "measure_flux", "measure_velocity_profile", "velocity_consistent_rhs",
]

# ---------------------------------------------------------------------------- criteria

#: g sin(varphi) / eta of the numeric checks (any positive value would do)
G_TEST = 0.7
#: epsabs (relative to the velocity or flux scale) and epsrel asked of quad and dblquad
QUAD_EPS = 1e-13
#: derived and printed v_x may differ by this, relative to max ``|v_x|`` -- quad is asked for
#: QUAD_EPS and the closed forms carry ~1e-15 of round-off; three orders of margin
VELOCITY_TOL = 1e-12
#: printed double integral against the depth integral of the derived velocity and against
#: alpha h^3 A, relative: dblquad reports only its outer integral's error, so 1e-10 leaves
#: three orders above QUAD_EPS for the inner ones
FLUX_TOL = 1e-10
#: points z per test profile at which derived and printed velocity are compared
VELOCITY_POINTS = 21
#: float-path spline (theory.flow, method="spline") -- O(dz^4) is its design order; observed
#: order at n = 101 -> 201 at least this
SPLINE_MIN_ORDER = 3.5
#: and its error at n = 101 below SPLINE_CONST (h/100)^4 max ``|v|`` (max ``|f''''|``/384 < 10
#: for the test profiles)
SPLINE_CONST = 10.0
#: float-path Chebyshev, n = 48 points -- analytic data, truncation < 1e-16, round-off ~ n eps
CHEB_N, CHEB_TOL = 48, 1e-12
#: (A, h) of the ansatz rho = 1 - A cos(pi z/2h) at which Eq. (10) is compared with alpha h^3 A
ANSATZ_SAMPLES = ((0.4, 2.5), (0.05, 6.0))

_s = sp.Symbol("s", real=True)


def _test_profiles() -> dict[str, tuple[sp.Expr, float]]:
    """Test profiles rho(s) on [-h, 0] (exact rationals, so sympy integrates them exactly)."""
    h1, A1 = sp.Rational(5, 2), sp.Rational(2, 5)
    h2, a2, l2 = sp.Integer(3), sp.Rational(7, 10), sp.Rational(13, 10)
    return {
        "ansatz A=0.4, h=2.5": (1 - A1 * sp.cos(sp.pi * _s / (2 * h1)), float(h1)),
        "1 - 0.7 exp(z/1.3) sin(pi (z+h)/2h), h=3":
            (1 - a2 * sp.exp(_s / l2) * sp.sin(sp.pi * (_s + h2) / (2 * h2)), float(h2)),
    }


def _numbers(expr: sp.Expr) -> sp.Expr:
    """Set g sin(varphi)/eta = G_TEST (varphi = pi/2, eta = 1)."""
    return expr.subs({varphi: sp.pi / 2, eta: 1, g: sp.Rational(7, 10)})


def _integrate_all(expr: sp.Expr) -> sp.Expr:
    """Evaluate every Integral in expr (integrand expanded first: much faster for sympy)."""
    return expr.replace(lambda e: isinstance(e, sp.Integral),
                        lambda e: sp.integrate(sp.expand(sp.expand_trig(e.function)), *e.limits))


@lru_cache(maxsize=4)
def _closed_form_velocity(name: str):
    """v_x(z) of the derived Eq. (9) (theory.flow) for test profile ``name``, integrated by
    sympy in closed form, as a numpy function."""
    rho_s, h_ = _test_profiles()[name]
    vd = flow.velocity_derivation("paper")
    v = vd.velocity.replace(sp.Function("rho"), sp.Lambda(_s, rho_s)).subs(h, sp.nsimplify(h_))
    return sp.lambdify(z, _integrate_all(_numbers(v)), "numpy")


def _printed_dvdz(rho_fn):
    """dv_x/dz of Eq. (9) as printed: (g sin varphi / eta)(1 - rho) z."""
    return lambda s: G_TEST * (1 - rho_fn(s)) * s


# ---------------------------------------------------------------------------- velocity


@dataclass(frozen=True)
class VelocityProfileMeasurement:
    """Eq. 9 as printed against the derivation from Eqs. 1, 2 and 5.

    Attributes:
        printed: the printed right-hand side, as text.
        derived: the derived equation's right-hand side, as text.
        residual: sympy-simplified derived - printed of ``eta v_x,z`` ("0" when identical).
        residual_mid: the same for its middle form ``g sin z - rho sigma0_xz``.
        sigma0_residual: ``sigma0_xz`` against Eq. 6.
        profile_error: the largest ``|v_derived - v_printed| / max |v|`` over the test
            profiles and ``VELOCITY_POINTS`` points: ``v_derived`` the closed-form integral
            (sympy) of the derived equation, ``v_printed`` a quad of the printed right-hand
            side from the bed (no slip).
        quad_error: the largest error estimate quad returned, same scale.
        float_path: per profile, :func:`theory.flow.velocity_profile` against the closed
            form (spline errors at n = 101, 201, 401 and observed order; Chebyshev relative
            error; whether ``v <= 0`` on [-h, 0]).
        evidence: further derived expressions for the evidence.
    """

    printed: str
    derived: str
    residual: str
    residual_mid: str
    sigma0_residual: str
    profile_error: float
    quad_error: float
    float_path: dict
    evidence: dict = field(default_factory=dict)


def _spline_errors(v_exact, rho_fn, h_: float, ns=(101, 201, 401)) -> dict:
    errs = []
    for n in ns:
        zz = np.linspace(-h_, 0.0, n)
        v = flow.velocity_profile(zz, rho_fn(zz), G_TEST)
        errs.append(float(np.max(np.abs(v - v_exact(zz)))))
    return {"n": list(ns), "max_abs_error": errs,
            "observed_order": float(np.log2(errs[0] / errs[1]))}


def measure_velocity_profile() -> VelocityProfileMeasurement:
    """Derive Eq. 9 (:mod:`theory.flow`), integrate it on the test profiles, check the float path.

    Returns:
        The :class:`VelocityProfileMeasurement`.
    """
    vd = flow.velocity_derivation("paper")
    sigma0_xz_eq6 = g * sp.sin(varphi) * z  # Eq. (6) as printed
    rho_z = flow.rho_of_z
    printed_mid = g * sp.sin(varphi) * z - rho_z * sigma0_xz_eq6
    printed = g * sp.sin(varphi) * (1 - rho_z) * z
    res = sp.simplify(vd.equation.rhs - printed)
    res_mid = sp.simplify(vd.equation.rhs - printed_mid)
    res_s0 = sp.simplify(vd.sigma0_xz - sigma0_xz_eq6)
    prof_err, quad_err, float_path = 0.0, 0.0, {}
    for name, (rho_s, h_) in _test_profiles().items():
        v_exact = _closed_form_velocity(name)
        rho_fn = sp.lambdify(_s, rho_s, "numpy")
        zz = np.linspace(-h_, 0.0, VELOCITY_POINTS)
        scale = float(np.max(np.abs(v_exact(zz))))
        dvdz = _printed_dvdz(rho_fn)
        quads = [quad(dvdz, -h_, zi, epsabs=QUAD_EPS * scale, epsrel=QUAD_EPS) for zi in zz[1:]]
        v_printed = np.array([0.0] + [q[0] for q in quads])  # v(-h) = 0: no slip
        prof_err = max(prof_err, float(np.max(np.abs(v_printed - v_exact(zz)))) / scale)
        quad_err = max(quad_err, max(q[1] for q in quads) / scale)
        # the float path of theory.flow, against the same closed form
        zc = flow.chebyshev_grid(h_, CHEB_N)
        vc = flow.velocity_profile(zc, rho_fn(zc), G_TEST, method="chebyshev")
        float_path[name] = {
            "h": h_, "spline": _spline_errors(v_exact, rho_fn, h_),
            "chebyshev_rel_error": float(np.max(np.abs(vc - v_exact(zc)))) / scale,
            "v_le_0": bool(np.all(vc <= 1e-15 * scale)), "scale": scale}
    return VelocityProfileMeasurement(
        str(printed), str(vd.equation.rhs), str(res), str(res_mid), str(res_s0), prof_err,
        quad_err, float_path,
        {"derived": str(vd.equation), "no_slip": str(vd.no_slip),
         "inertia (v.grad v)_x": str(vd.inertia),
         "consistent reading": str(velocity_consistent_rhs())})


def _float_path_failures(fp: dict) -> list[str]:
    bad = []
    for name, r in fp.items():
        sp_ = r["spline"]
        if sp_["observed_order"] < SPLINE_MIN_ORDER:
            bad.append(f"{name}: spline order {sp_['observed_order']:.2f} < {SPLINE_MIN_ORDER}")
        if sp_["max_abs_error"][0] > SPLINE_CONST * (r["h"] / 100) ** 4 * r["scale"]:
            bad.append(f"{name}: spline error {sp_['max_abs_error'][0]:.1e} at n = 101")
        if r["chebyshev_rel_error"] > CHEB_TOL:
            bad.append(f"{name}: Chebyshev error {r['chebyshev_rel_error']:.1e} > {CHEB_TOL}")
        if not r["v_le_0"]:
            bad.append(f"{name}: Chebyshev v_x > 0 somewhere")
    return bad


def judge_velocity_profile(m: VelocityProfileMeasurement) -> Outcome:
    """confirmed: sympy finds derived = printed and the quadrature of the printed equation
    matches the derived closed form within ``VELOCITY_TOL``; refuted: either finds a
    difference.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: the quadrature cannot resolve ``VELOCITY_TOL`` or the float path fails.
    """
    if not m.quad_error <= VELOCITY_TOL:
        raise RuntimeError(f"velocity-profile: quad's error estimate {m.quad_error:.1e} exceeds "
                           f"the tolerance {VELOCITY_TOL:g}: the comparison cannot decide")
    bad = _float_path_failures(m.float_path)
    if bad:
        raise RuntimeError("velocity-profile: the float path of theory.flow.velocity_profile "
                           "misses its accuracy: " + "; ".join(bad))
    symbolic_ok = m.residual == "0" and m.residual_mid == "0" and m.sigma0_residual == "0"
    numeric_ok = m.profile_error <= VELOCITY_TOL
    ev = {**m.evidence, "residual": m.residual, "residual_mid": m.residual_mid,
          "sigma0_xz - Eq. (6)": m.sigma0_residual, "profile_error": m.profile_error,
          "quad_error_estimate": m.quad_error, "float_path": m.float_path}
    kw = dict(expected=m.printed, measured=m.derived, error=m.profile_error,
              tolerance=VELOCITY_TOL, evidence=ev)
    num_txt = (f"a quadrature of the printed equation from the bed (scipy quad, error estimate "
               f"{m.quad_error:.0e}) and the closed-form integral of the derived one differ by "
               f"{m.profile_error:.1e} of max |v_x| (tolerance {VELOCITY_TOL:g}) on "
               f"{len(m.float_path)} test profiles")
    if not (symbolic_ok and numeric_ok):
        return Outcome("refuted", note=(
            "The derivation from Eqs. (1), (2), (5) does not give Eq. (9): sympy leaves "
            f"derived - printed = {m.residual} (middle form: {m.residual_mid}; sigma0_xz - "
            f"Eq. (6): {m.sigma0_residual}), and {num_txt}."), **kw)
    signs = all(r["v_le_0"] for r in m.float_path.values())
    note = ("Derived from the xz component of Eq. (2) and the x balance of Eq. (1) for a "
            "steady flow uniform in x (no inertia, (v.grad v)_x = "
            f"{m.evidence.get('inertia (v.grad v)_x', '0')}, so the balance is the static one "
            "of Eq. 5, traction-free at z = 0): sympy gives derived - printed = "
            f"{m.residual}, and {num_txt}. Eq. (10) integrates from the bed, so it assumes "
            "no slip, v_x(-h) = 0, which the paper does not state."
            + (" With the signs of Eqs. (5)-(6), v_x <= 0 on [-h, 0] for the test profiles: "
               "the flow runs toward -x (see 'flux' for why Eq. 13 needs the opposite sign)."
               if signs else "")
            + " Float path of theory.flow checked against the closed forms (spline order "
            + ", ".join(f"{r['spline']['observed_order']:.2f}" for r in m.float_path.values())
            + ", Chebyshev n = 48 error "
            + ", ".join(f"{r['chebyshev_rel_error']:.0e}" for r in m.float_path.values())
            + ").")
    return Outcome("confirmed", note=note, **kw)


@claim(
    "velocity-profile", "Eq. (9)",
    "The velocity profile corresponding to a stationary profile rho(z) follows from Eq. (2): "
    "eta dv_x/dz = g sin(varphi) z - rho sigma0_xz = g sin(varphi) (1 - rho) z.",
    "symbolic",
)
def check_velocity_profile() -> Outcome:
    """Check the claim ``velocity-profile``: judge what is measured.

    The judge is :func:`judge_velocity_profile`, the measurement :func:`measure_velocity_profile`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_velocity_profile(measure_velocity_profile())


_FF = "tests/test_falsify_flow.py::"
falsifiers("velocity-profile", {
    _FF + "test_velocity_profile_today_confirmed": "confirmed",
    _FF + "test_velocity_profile_symbolic_residual_refuted": "refuted",
    _FF + "test_velocity_profile_quadrature_differs_refuted": "refuted",
})


def velocity_consistent_rhs() -> sp.Expr:
    """Right-hand side ``eta v_x,z`` in the tension-positive, x-downhill reading.

    Returns:
        The sympy expression (:func:`theory.flow.velocity_derivation`, reading "consistent").
    """
    return flow.velocity_derivation("consistent").equation.rhs


# ---------------------------------------------------------------------------- flux


def _dblquad_printed(rho_fn, h_: float) -> tuple[float, float]:
    """Eq. (10) as printed, the double integral done as it stands (no swap), scipy dblquad:
    (value, dblquad's error estimate)."""
    scale = G_TEST * h_**3
    val, err = dblquad(lambda zp, zz: G_TEST * (1 - rho_fn(zp)) * zp, -h_, 0.0,
                       lambda zz: -h_, lambda zz: zz, epsabs=QUAD_EPS * scale, epsrel=QUAD_EPS)
    return float(val), float(err)


def _swap_identity_polynomial() -> sp.Expr:
    """Printed double integral minus swapped single integral for a general cubic rho(z)."""
    c = sp.symbols("c0:4")
    zp = flow.zp
    rho_poly = sum(ci * zp**i for i, ci in enumerate(c))
    fd = flow.flux_derivation("paper")
    double = fd.double_integral.replace(sp.Function("rho"), sp.Lambda(zp, rho_poly)).doit()
    single = fd.single_integral.replace(sp.Function("rho"), sp.Lambda(z, rho_poly.subs(zp, z)))
    return sp.simplify(double - single.doit())


ALPHA_PRINTED = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)  # after Eq. (13)


@dataclass(frozen=True)
class FluxProfile:
    """One test profile: J of Eq. 10 as printed against the depth integral of the velocity.

    Attributes:
        name: the test profile's name.
        J_printed: Eq. 10 as printed (dblquad).
        J_printed_err: dblquad's error estimate.
        J_velocity: the depth integral of the derived velocity (quad of the closed form of
            claim velocity-profile).
        J_velocity_err: quad's error estimate.
        J_chebyshev: the float path :func:`theory.flow.flux` (Chebyshev), for the record.
    """

    name: str
    J_printed: float
    J_printed_err: float
    J_velocity: float
    J_velocity_err: float
    J_chebyshev: float

    @property
    def rel(self) -> float:
        """Relative deviation of the printed double integral from the velocity's integral."""
        return abs(self.J_printed - self.J_velocity) / abs(self.J_velocity)


@dataclass(frozen=True)
class AnsatzFlux:
    """J of Eq. 10 as printed for ``rho = 1 - A cos(pi z/2h)`` against ``alpha h^3 A``.

    Attributes:
        A: the amplitude.
        h: the layer depth.
        J_printed: Eq. 10 as printed (dblquad).
        J_printed_err: dblquad's error estimate.
        alpha_h3A: ``alpha h^3 A`` with the printed alpha (``g sin/eta = G_TEST``).
    """

    A: float
    h: float
    J_printed: float
    J_printed_err: float
    alpha_h3A: float

    @property
    def rel(self) -> float:
        """Relative deviation of ``|J|`` from ``alpha h^3 A``."""
        return abs(abs(self.J_printed) - self.alpha_h3A) / self.alpha_h3A


@dataclass(frozen=True)
class FluxMeasurement:
    """Eq. 10 as printed, derived and evaluated.

    Attributes:
        inner_residual: the printed inner integrand minus ``v_x,z`` of the derived Eq. 9
            ("0": the inner integral is ``v_x`` with ``v_x(-h) = 0``, so ``v_y`` is a typo
            for ``v_x``).
        swap_residual: the printed double integral minus the swapped single integral, for a
            general cubic.
        alpha_residual: alpha from Eq. 10 with the ansatz (:mod:`theory.mass`) minus the
            printed alpha.
        ansatz_ratio: ``J(ansatz) / (alpha_printed h^3 A)``, symbolic: 1 or -1 when ``|J|``
            is right.
        profiles: a :class:`FluxProfile` per test profile.
        ansatz: an :class:`AnsatzFlux` per ``ANSATZ_SAMPLES``.
        evidence: further derived expressions for the evidence.
    """

    inner_residual: str
    swap_residual: str
    alpha_residual: str
    ansatz_ratio: str
    profiles: tuple[FluxProfile, ...]
    ansatz: tuple[AnsatzFlux, ...]
    evidence: dict = field(default_factory=dict)

    @property
    def error(self) -> float:
        """The largest relative deviation over the profiles and the ansatz samples."""
        return max([p.rel for p in self.profiles] + [a.rel for a in self.ansatz])

    @property
    def quad_error(self) -> float:
        """Largest relative error estimate of the quadratures."""
        return max([max(p.J_printed_err, p.J_velocity_err) / abs(p.J_velocity)
                    for p in self.profiles]
                   + [a.J_printed_err / a.alpha_h3A for a in self.ansatz])


def measure_flux() -> FluxMeasurement:
    """Derive Eq. 10 and evaluate it on the test profiles and the ansatz samples.

    Returns:
        The :class:`FluxMeasurement`.
    """
    from theory.mass import alpha_coefficient, depth_integrated_continuity

    fd = flow.flux_derivation("paper")
    zp = flow.zp
    printed_inner = g * sp.sin(varphi) / eta * (1 - sp.Function("rho")(zp)) * zp
    inner_res = sp.simplify(fd.double_integral.function - printed_inner)
    swap_res = _swap_identity_polynomial()
    alpha_res = sp.simplify(alpha_coefficient() - ALPHA_PRINTED)
    ratio = sp.simplify(fd.ansatz_flux / (ALPHA_PRINTED * h**3 * A))
    profiles = []
    for name, (rho_s, h_) in _test_profiles().items():
        rho_fn = sp.lambdify(_s, rho_s, "numpy")
        J_dbl, e_dbl = _dblquad_printed(rho_fn, h_)
        v = _closed_form_velocity(name)
        J_v, e_v = quad(v, -h_, 0.0, epsabs=QUAD_EPS * G_TEST * h_**3, epsrel=QUAD_EPS)
        zc = flow.chebyshev_grid(h_, CHEB_N)
        J_c = flow.flux(zc, rho_fn(zc), G_TEST, method="chebyshev")
        profiles.append(FluxProfile(name, J_dbl, e_dbl, float(J_v), float(e_v), float(J_c)))
    a_num = float(_numbers(ALPHA_PRINTED))
    ansatz = []
    for A_, h_ in ANSATZ_SAMPLES:
        def rho_fn(s, A_=A_, h_=h_):
            return 1 - A_ * np.cos(np.pi * s / (2 * h_))
        J_dbl, e_dbl = _dblquad_printed(rho_fn, h_)
        ansatz.append(AnsatzFlux(A_, h_, J_dbl, e_dbl, a_num * h_**3 * A_))
    eq13 = depth_integrated_continuity().equation_13
    return FluxMeasurement(
        str(inner_res), str(swap_res), str(alpha_res), str(ratio), tuple(profiles),
        tuple(ansatz),
        {"single_integral": str(fd.single_integral), "J_ansatz_eq10": str(fd.ansatz_flux),
         "eq13": str(eq13),
         "J_ansatz_consistent_reading": str(flow.flux_derivation("consistent").ansatz_flux),
         "consistent reading": str(velocity_consistent_rhs())})


def judge_flux(m: FluxMeasurement) -> Outcome:
    """refuted: the printed double integral is not the depth integral of the derived velocity,
    or not alpha h^3 A in magnitude with the printed alpha (symbolically or beyond FLUX_TOL);
    confirmed: right in magnitude and J = +alpha h^3 A as Eq. (13) uses; refined: right in
    magnitude with the opposite sign.

    Args:
        m: the measurement.

    Returns:
        The claim's :class:`verification.registry.Outcome`.

    Raises:
        RuntimeError: a quadrature cannot resolve ``FLUX_TOL``, the float path misses it, or
            sympy and dblquad disagree on the sign.
    """
    if not m.quad_error <= FLUX_TOL:
        raise RuntimeError(f"flux: a quadrature's own error estimate ({m.quad_error:.1e}, "
                           f"relative) exceeds the tolerance {FLUX_TOL:g}: cannot decide")
    bad = [p.name for p in m.profiles
           if not abs(p.J_chebyshev - p.J_printed) <= FLUX_TOL * abs(p.J_printed)]
    if bad:
        raise RuntimeError("flux: theory.flow.flux (Chebyshev) misses the printed double "
                           f"integral by more than {FLUX_TOL:g} for {bad}")
    signs = {int(np.sign(a.J_printed)) for a in m.ansatz}
    magnitude_ok = (m.inner_residual == "0" and m.swap_residual == "0"
                    and m.alpha_residual == "0" and m.ansatz_ratio in ("1", "-1")
                    and m.error <= FLUX_TOL)
    if magnitude_ok and (len(signs) != 1 or signs != {int(m.ansatz_ratio)}):
        raise RuntimeError(f"flux: sympy gives J/(alpha h^3 A) = {m.ansatz_ratio} but dblquad "
                           f"gives signs {sorted(signs)}: the sign cannot be judged")
    ev = {**m.evidence, "inner_residual": m.inner_residual,
          "swap_residual_cubic": m.swap_residual, "alpha - alpha_printed": m.alpha_residual,
          "J_over_alpha_h3A": m.ansatz_ratio,
          "profiles": [{"name": p.name, "J_printed_dblquad": p.J_printed,
                        "dblquad_err": p.J_printed_err, "J_int_v_quad": p.J_velocity,
                        "quad_err": p.J_velocity_err, "J_single_chebyshev": p.J_chebyshev,
                        "rel": p.rel} for p in m.profiles],
          "ansatz": [{"A": a.A, "h": a.h, "J_printed_dblquad": a.J_printed,
                      "alpha_h3A": a.alpha_h3A, "rel": a.rel} for a in m.ansatz]}
    kw = dict(expected="J = alpha h^3 A (as used in Eq. 13)",
              measured=m.evidence.get("J_ansatz_eq10", m.ansatz_ratio), error=m.error,
              tolerance=FLUX_TOL, evidence=ev)
    num_txt = (f"dblquad of the printed double integral against quad of the depth integral of "
               f"the derived velocity ({len(m.profiles)} test profiles) and against alpha h^3 A "
               f"with the printed alpha (ansatz at (A, h) = "
               + ", ".join(f"({a.A:g}, {a.h:g})" for a in m.ansatz)
               + f"): largest relative difference {m.error:.1e} (tolerance {FLUX_TOL:g}, "
               f"quadrature error estimates <= {m.quad_error:.0e})")
    if not magnitude_ok:
        return Outcome("refuted", note=(
            "Eq. (10) does not reduce to the flux of the derived velocity profile with "
            "|J| = alpha h^3 A: printed inner integrand minus derived v_x,z = "
            f"{m.inner_residual}; swap residual for a cubic rho = {m.swap_residual}; alpha "
            f"minus the printed one = {m.alpha_residual}; J/(alpha h^3 A) = {m.ansatz_ratio}; "
            f"{num_txt}."), **kw)
    magnitude = ("Magnitude confirmed: the printed inner integrand is v_x,z of Eq. (9) "
                 "(residual 0), so with v_x(-h) = 0 the inner integral is v_x and the printed "
                 "v_y is a typo for v_x; swapping the order over {-h <= z' <= z <= 0} gives "
                 f"{m.evidence.get('single_integral', 'the single integral')} (exact for a "
                 f"general cubic rho), and for the ansatz |J| = alpha h^3 A with the printed "
                 f"alpha; {num_txt}.")
    if signs == {1}:
        return Outcome("confirmed", note=magnitude + " Sign: J = +alpha h^3 A, as Eq. (13) "
                       "uses.", **kw)
    note = (magnitude + " Sign: as printed (with Eqs. 5-6) J = "
            f"{m.evidence.get('J_ansatz_eq10', '-alpha h^3 A')} < 0 at every sample (flow "
            "toward -x), while Eq. (13), "
            f"{m.evidence.get('eq13', 'h_t = -d_x(alpha h^3 A)')} with x downhill, needs "
            "J = +alpha h^3 A. They agree only if x points uphill in Eqs. (5)-(10): Eq. (6) is "
            "compression-positive (sigma_zz >= 0) while Eqs. (1)-(2) are tension-positive; "
            "redone tension-positive with x downhill (theory.flow, reading 'consistent'), "
            f"eta v_x,z = {m.evidence.get('consistent reading', velocity_consistent_rhs())} "
            f"and J = {m.evidence.get('J_ansatz_consistent_reading', '+alpha h^3 A')}.")
    return Outcome("refined", note=note, holds="in magnitude; the sign holds with x uphill in "
                   "Eqs. (5)-(10) (or tension-positive stresses), as Eq. (13) needs", **kw)


@claim(
    "flux", "Eq. (10)",
    "The flux of grains in the stationary flow is J = int_{-h}^0 v_y(z) dz = "
    "(g sin(varphi)/eta) int_{-h}^0 int_{-h}^z (1 - rho(z')) z' dz' dz.",
    "symbolic",
)
def check_flux() -> Outcome:
    """Check the claim ``flux``: judge what is measured.

    The judge is :func:`judge_flux`, the measurement :func:`measure_flux`.

    Returns:
        The claim's :class:`verification.registry.Outcome`.
    """
    return judge_flux(measure_flux())


falsifiers("flux", {
    _FF + "test_flux_today_sign_opposite_refined": "refined",
    _FF + "test_flux_sign_as_eq13_confirmed": "confirmed",
    _FF + "test_flux_alpha_off_refuted": "refuted",
    _FF + "test_flux_swap_residual_refuted": "refuted",
})
