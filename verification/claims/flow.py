"""Claims about the stationary flow: velocity profile (Eq. 9) and flux (Eq. 10).

Each check compares the sympy derivation of :mod:`theory.flow` with the formula as printed
(typed in here, since that is what is judged) and then checks the float path against
closed-form integrals (sympy) and an independent quadrature (scipy dblquad) of the printed
double integral.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from theory import flow
from theory.symbols import A, eta, g, h, varphi, z

from ..registry import Outcome, claim

G_TEST = 0.7  # g sin(varphi) / eta of the numeric checks (any positive value would do)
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


def _closed_form_velocity(rho_s: sp.Expr, h_: float):
    """v_x(z) from the derived Eq. (9) for rho = rho_s, integrated by sympy, as a numpy fn."""
    vd = flow.velocity_derivation("paper")
    v = vd.velocity.replace(sp.Function("rho"), sp.Lambda(_s, rho_s)).subs(h, sp.nsimplify(h_))
    return sp.lambdify(z, _integrate_all(_numbers(v)), "numpy")


def _integrate_all(expr: sp.Expr) -> sp.Expr:
    """Evaluate every Integral in expr (integrand expanded first: much faster for sympy)."""
    return expr.replace(lambda e: isinstance(e, sp.Integral),
                        lambda e: sp.integrate(sp.expand(sp.expand_trig(e.function)), *e.limits))


def _spline_errors(v_exact, rho_fn, h_: float, ns=(101, 201, 401)) -> dict:
    errs = []
    for n in ns:
        zz = np.linspace(-h_, 0.0, n)
        v = flow.velocity_profile(zz, rho_fn(zz), G_TEST)
        errs.append(float(np.max(np.abs(v - v_exact(zz)))))
    # 4th order: err(n) ~ (16/15) |v_n - v_2n|; here err(n) itself, and the observed order
    order = float(np.log2(errs[0] / errs[1]))
    return {"n": list(ns), "max_abs_error": errs, "observed_order": order}


@claim(
    "velocity-profile", "Eq. (9)",
    "The velocity profile corresponding to a stationary profile rho(z) follows from Eq. (2): "
    "eta dv_x/dz = g sin(varphi) z - rho sigma0_xz = g sin(varphi) (1 - rho) z.",
    "symbolic",
)
def check_velocity_profile() -> Outcome:
    vd = flow.velocity_derivation("paper")
    sigma0_xz_eq6 = g * sp.sin(varphi) * z  # Eq. (6) as printed
    rho_z = flow.rho_of_z
    printed_mid = g * sp.sin(varphi) * z - rho_z * sigma0_xz_eq6
    printed = g * sp.sin(varphi) * (1 - rho_z) * z
    res_mid = sp.simplify(vd.equation.rhs - printed_mid)
    res = sp.simplify(vd.equation.rhs - printed)
    symbolic_ok = res == 0 and res_mid == 0 and sp.simplify(vd.sigma0_xz - sigma0_xz_eq6) == 0

    evidence: dict = {"derived": str(vd.equation), "no_slip": str(vd.no_slip),
                      "inertia (v.grad v)_x": str(vd.inertia),
                      "consistent reading": str(velocity_consistent_rhs())}
    numeric_ok = True
    for name, (rho_s, h_) in _test_profiles().items():
        v_exact = _closed_form_velocity(rho_s, h_)
        rho_fn = sp.lambdify(_s, rho_s, "numpy")
        sp_err = _spline_errors(v_exact, rho_fn, h_)
        zc = flow.chebyshev_grid(h_, 48)
        vc = flow.velocity_profile(zc, rho_fn(zc), G_TEST, method="chebyshev")
        scale = float(np.max(np.abs(v_exact(zc))))
        cheb_err = float(np.max(np.abs(vc - v_exact(zc)))) / scale
        sign_ok = bool(np.all(vc <= 1e-15 * scale))
        # spline: the 4th-order claim itself is tested (observed order >= 3.5) and the error
        # at n = 101 must be below (dz = 0.03)^4 * 10 * scale (constant ~ max|f''''|/384 < 10);
        # Chebyshev at n = 48: analytic data, truncation < 1e-16, so only round-off ~ n eps
        ok = (sp_err["observed_order"] >= 3.5
              and sp_err["max_abs_error"][0] <= 10 * (h_ / 100) ** 4 * scale
              and cheb_err <= 1e-12 and sign_ok)
        numeric_ok &= ok
        evidence[name] = {"spline": sp_err, "chebyshev_n48_rel_error": cheb_err,
                          "v_le_0": sign_ok, "ok": ok}
    if not symbolic_ok:
        return Outcome("refuted", expected=str(printed), measured=str(vd.equation.rhs),
                       note="the derivation from Eqs. (1), (2), (5) does not give Eq. (9)",
                       evidence=evidence)
    verdict = "confirmed" if numeric_ok else "open"
    note = ("Derived from the xz component of Eq. (2) and the x balance of Eq. (1) for a "
            "steady flow uniform in x (no inertia, so the balance is the static one of Eq. 5, "
            "traction-free at z = 0). Eq. (10) integrates from the bed, so it assumes no slip, "
            "v_x(-h) = 0, which the paper does not state. With the signs of Eqs. (5)-(6), "
            "v_x <= 0 on [-h, 0]: the flow runs toward -x (see 'flux' for why Eq. 13 needs "
            "the opposite sign). Float path checked against sympy's closed-form integral for "
            "two profiles (spline O(dz^4), Chebyshev spectral).")
    if not numeric_ok:
        note = "numeric check of the float path failed; " + note
    return Outcome(verdict, expected=str(printed), measured=str(vd.equation.rhs), error=0.0,
                   tolerance=0.0, note=note, evidence=evidence)


def velocity_consistent_rhs() -> sp.Expr:
    """Right-hand side eta v_x,z in the tension-positive, x-downhill reading."""
    return flow.velocity_derivation("consistent").equation.rhs


def _dblquad_printed(rho_fn, h_: float) -> float:
    """Eq. (10) as printed, the double integral done as it stands (no swap), scipy dblquad."""
    from scipy.integrate import dblquad

    val, _err = dblquad(lambda zp, zz: G_TEST * (1 - rho_fn(zp)) * zp, -h_, 0.0,
                        lambda zz: -h_, lambda zz: zz, epsabs=1e-13, epsrel=1e-13)
    return float(val)


def _swap_identity_polynomial() -> sp.Expr:
    """Printed double integral minus swapped single integral for a general cubic rho(z)."""
    c = sp.symbols("c0:4")
    zp = flow.zp
    rho_poly = sum(ci * zp**i for i, ci in enumerate(c))
    fd = flow.flux_derivation("paper")
    double = fd.double_integral.replace(sp.Function("rho"), sp.Lambda(zp, rho_poly)).doit()
    single = fd.single_integral.replace(sp.Function("rho"), sp.Lambda(z, rho_poly.subs(zp, z)))
    return sp.simplify(double - single.doit())


@claim(
    "flux", "Eq. (10)",
    "The flux of grains in the stationary flow is J = int_{-h}^0 v_y(z) dz = "
    "(g sin(varphi)/eta) int_{-h}^0 int_{-h}^z (1 - rho(z')) z' dz' dz.",
    "symbolic",
)
def check_flux() -> Outcome:
    from theory.mass import alpha_coefficient, depth_integrated_continuity

    fd = flow.flux_derivation("paper")
    zp = flow.zp
    # (1) the printed inner integral is v_x of Eq. (9) with v_x(-h) = 0 (v_y is a typo)
    printed_inner = g * sp.sin(varphi) / eta * (1 - sp.Function("rho")(zp)) * zp
    inner_ok = sp.simplify(fd.double_integral.function - printed_inner) == 0
    # (2) swapping the order: exact for a general cubic rho; numerically for the test profiles
    swap_res = _swap_identity_polynomial()
    ev: dict = {"single_integral": str(fd.single_integral), "swap_residual_cubic": str(swap_res)}
    num_ok = True
    for name, (rho_s, h_) in _test_profiles().items():
        rho_fn = sp.lambdify(_s, rho_s, "numpy")
        J_dbl = _dblquad_printed(rho_fn, h_)
        zc = flow.chebyshev_grid(h_, 48)
        J_single = flow.flux(zc, rho_fn(zc), G_TEST, method="chebyshev")
        rel = abs(J_single - J_dbl) / abs(J_dbl)
        ok = rel <= 1e-10  # dblquad asked for 1e-13; 1e-10 leaves room for its estimate
        num_ok &= ok
        ev[name] = {"J_printed_dblquad": J_dbl, "J_single_chebyshev": J_single, "rel": rel}
    # (3) the ansatz: |J| = alpha h^3 A with the alpha printed after Eq. (13)
    alpha_printed = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)
    ratio = sp.simplify(fd.ansatz_flux / (alpha_printed * h**3 * A))
    alpha_ok = sp.simplify(alpha_coefficient() - alpha_printed) == 0 and ratio in (1, -1)
    # (4) sign: Eq. (13) is h_t = -d_x J with J = alpha h^3 A, x downhill
    eq13 = depth_integrated_continuity().equation_13
    ev.update({"J_ansatz_eq10": str(fd.ansatz_flux), "J_over_alpha_h3A": str(ratio),
               "eq13": str(eq13),
               "J_ansatz_consistent_reading": str(flow.flux_derivation("consistent").ansatz_flux)})
    if not (inner_ok and swap_res == 0 and alpha_ok):
        return Outcome("refuted", expected=str(alpha_printed), measured=str(fd.alpha),
                       note="Eq. (10) does not reduce to alpha h^3 A with the printed alpha",
                       evidence=ev)
    if not num_ok:
        return Outcome("open", note="numeric check of the flux quadrature failed", evidence=ev)
    if ratio == 1:
        return Outcome("confirmed", expected="J = alpha h^3 A", measured=str(fd.ansatz_flux),
                       error=0.0, tolerance=0.0, evidence=ev,
                       note="Eq. (10) gives J = +alpha h^3 A, as Eq. (13) uses.")
    note = ("Magnitude confirmed: swapping the order over {-h <= z' <= z <= 0} gives "
            "J = -(g sin varphi/eta) int_{-h}^0 z^2 (1 - rho) dz (exact for a general cubic "
            "rho, and to 1e-10 against dblquad of the printed double integral for two "
            "profiles), and for the ansatz |J| = alpha h^3 A with the printed alpha. The "
            "printed v_y is a typo for v_x. Sign: as printed (with Eqs. 5-6) J = -alpha h^3 A "
            "<= 0, flow toward -x, while Eq. (13), h_t = -d_x(alpha h^3 A) with x downhill, "
            "needs J = +alpha h^3 A. They agree only if x points uphill in Eqs. (5)-(10): "
            "Eq. (6) is compression-positive (sigma_zz >= 0) while Eqs. (1)-(2) are "
            "tension-positive; redone tension-positive with x downhill, eta v_x,z = "
            "-g sin(varphi)(1 - rho) z and J = +alpha h^3 A.")
    return Outcome("refined", expected="J = alpha h^3 A (as used in Eq. 13)",
                   measured=str(fd.ansatz_flux), error=0.0, tolerance=0.0, note=note,
                   evidence=ev)
