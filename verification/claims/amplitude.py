"""Claims about the shallow-chute reduction: amplitude equation (Eqs. 11-12), mass
conservation (Eq. 13) and the slope coupling delta = delta0 - beta h_x (text after Eq. 13).

The printed formulas are typed in here (they are what is judged); the derivations come from
:mod:`theory.amplitude` and :mod:`theory.mass`; the numeric checks use other methods
(Gauss-Legendre projection of Eq. 4, quadrature of Eq. 10, a march of Eq. 5 below a curved
free surface).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from theory import amplitude as am
from theory import flow, mass
from theory.mass import K
from theory.symbols import delta, eta, g, h, phi0, phi1, varphi

from ..registry import Outcome, claim

# ---------------------------------------------------------------------------- Eq. (12)

PRINTED_12 = {  # Eq. (12) as printed: A_t = lambda A + lap A + b A^2 - c A^3
    "lambda_": delta - 1 - sp.pi**2 / (4 * h**2),
    "quadratic": 8 * (2 - delta) / (3 * sp.pi),
    "cubic": sp.Rational(3, 4),
    "diffusion": sp.Integer(1),
}


def _projection_gauss_legendre(delta_: float, h_: float, A_: float, n: int = 40) -> float:
    """A_t of a uniform A from Eq. (4) projected on cos(pi z/2h) by Gauss-Legendre quadrature.

    rho_t = -A_t cos, so A_t = -(2/h) int_{-h}^0 (rho_zz + f(rho)) cos dz. The integrand is
    analytic: n = 40 nodes integrate it to round-off.
    """
    x, w = np.polynomial.legendre.leggauss(n)
    zz, ww = -h_ * (1 - x) / 2, w * h_ / 2
    k = math.pi / (2 * h_)
    c = np.cos(k * zz)
    rho_ = 1 - A_ * c
    rho_zz = A_ * k**2 * c
    f = rho_ * (1 - rho_) * (rho_ - delta_)  # Eq. (4) as printed
    return float(-(2 / h_) * np.sum(ww * (rho_zz + f) * c))


def _printed_rhs(delta_: float, h_: float, A_: float) -> float:
    vals = {k: float(v.subs({delta: delta_, h: h_})) for k, v in PRINTED_12.items()}
    return vals["lambda_"] * A_ + vals["quadratic"] * A_**2 - vals["cubic"] * A_**3


def _fold_evidence() -> dict:
    """h_sn of the AE against the exact h_s of Eq. (8) (theory.existence_limit)."""
    from scipy.optimize import brentq

    from theory.stationary import existence_limit

    deltas = [0.52, 0.55, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 1.9, 1.95]
    cmp_ = am.compare_fold_with_existence_limit(deltas)
    table = {f"{d:g}": {"h_sn": hsn, "h_s": hs, "rel_error": r}
             for d, hsn, hs, r in zip(cmp_.delta, cmp_.h_sn, cmp_.h_s, cmp_.rel_error,
                                      strict=True)}

    def rel_plus_1pct(d: float) -> float:
        return float(am.compare_fold_with_existence_limit([d]).rel_error[0]) + 0.01

    d_1pct = brentq(rel_plus_1pct, 0.6, 0.9, xtol=1e-4)
    # gap (h_c - h_s)/(2 - delta)^2 from the exact h_s, extrapolated linearly in s = 2 - delta
    gaps = {}
    for s in (0.02, 0.01):
        e = existence_limit(2 - s)
        gaps[s] = (e.h_c - float(e.h_s)) / s**2
    fd = am.fold_derivation()
    e22 = existence_limit(2.2)
    return {
        "fold_vs_exact": table,
        "AE within 1% of h_s for delta >=": d_1pct,
        "delta_star (no AE fold below)": float(fd.delta_star),
        "h_sn at delta = 1/2 (exact h_s -> inf)": float(am.amplitude_fold(0.5).h),
        "gap coefficient 16/(27 pi) (derived)": float(fd.gap_coefficient),
        "exact (h_c - h_s)/s^2 at s = 0.02, 0.01": [gaps[0.02], gaps[0.01]],
        "exact gap coefficient, Richardson in s": 2 * gaps[0.01] - gaps[0.02],
        "delta = 2.2: AE h_sn, exact h_s, h_c": [float(am.amplitude_fold(2.2).h),
                                                 float(e22.h_s), e22.h_c],
        "delta = 2.2 exact supercritical": e22.supercritical,
    }


@claim(
    "amplitude-equation", "Eqs. (11)-(12)",
    "Substituting rho = 1 - A cos(pi z / 2h) into Eq. (4) and applying orthogonality gives "
    "A_t = lambda(h) A + lap_perp A + 8(2 - delta)/(3 pi) A^2 - (3/4) A^3 with "
    "lambda(h) = delta - 1 - pi^2/(4 h^2), assuming (2 - delta) A^2 ~ A^3, i.e. delta ~ 2.",
    "symbolic",
)
def check_amplitude_equation() -> Outcome:
    co = am.amplitude_coefficients()
    derived = {"lambda_": co.lambda_, "quadratic": co.quadratic, "cubic": co.cubic,
               "diffusion": co.diffusion}
    mismatch = {k: str(derived[k]) for k in PRINTED_12
                if sp.simplify(derived[k] - PRINTED_12[k]) != 0}
    # independent numeric projection (Gauss-Legendre) against the printed right-hand side
    worst = 0.0
    for d_ in (0.8, 1.3, 1.9):
        for h_ in (1.7, 3.2):
            for A_ in (0.05, 0.3, 0.8):
                num = _projection_gauss_legendre(d_, h_, A_)
                ref = _printed_rhs(d_, h_, A_)
                worst = max(worst, abs(num - ref) / max(abs(ref), 1e-3))
    tol = 1e-12  # quadrature exact to round-off; terms are O(1)
    ev = {"derived": {k: str(v) for k, v in derived.items()},
          "gauss_legendre_max_rel_dev": worst}
    try:
        ev.update(_fold_evidence())
    except (ImportError, AttributeError) as exc:  # theory.stationary not available
        ev["fold_vs_exact"] = f"pending: {type(exc).__name__}: {exc}"
    if mismatch:
        return Outcome("refuted", expected={k: str(v) for k, v in PRINTED_12.items()},
                       measured=mismatch, note="Galerkin coefficients differ from Eq. (12)",
                       evidence=ev)
    if worst > tol:
        return Outcome("open", note="numeric projection disagrees with the derivation",
                       error=worst, tolerance=tol, evidence=ev)
    note = ("Galerkin projection of Eq. (4) onto cos(pi z/2h) (norm h/2, int cos^3 = 4h/3pi, "
            "int cos^4 = 3h/8) gives exactly the printed lambda(h), 8(2 - delta)/(3 pi) and "
            "3/4; a Gauss-Legendre projection agrees to round-off. The single-mode "
            "projection drops the feedback of the harmonics driven by the A^2 term, an "
            "O((2 - delta)^2 A^3) correction: that is the delta ~ 2 assumption. As an "
            "approximation of h_s (Eq. 8), the AE fold h_sn = pi/(2 sqrt(delta - 1 + "
            "64(2 - delta)^2/(27 pi^2))) is within 1% for delta above ~0.71 and exact to "
            "O((2 - delta)^2) near 2 (h_c - h_sn = 16/(27 pi)(2 - delta)^2; see evidence); it "
            "fails as delta -> 1/2 (exact h_s -> inf, h_sn -> 7.8) and predicts a fold down to "
            "delta_* ~ 0.331, where no flowing state exists. For delta >= 2 the quadratic "
            "coefficient is <= 0 and the A > 0 branch is supercritical: h_sn = h_c, as in the "
            "exact problem.")
    return Outcome("confirmed", expected={k: str(v) for k, v in PRINTED_12.items()},
                   measured={k: str(v) for k, v in derived.items()}, error=worst,
                   tolerance=tol, note=note, evidence=ev)


# ---------------------------------------------------------------------------- Eq. (13)

ALPHA_PRINTED = 2 * (sp.pi**2 - 8) * g * sp.sin(varphi) / (eta * sp.pi**3)
G_TEST = 0.7  # g sin(varphi)/eta of the numeric checks


def _dblquad_eq10_ansatz(A_: float, h_: float) -> float:
    """Eq. (10) as printed for the ansatz, double integral by scipy dblquad (no swap)."""
    from scipy.integrate import dblquad

    k = math.pi / (2 * h_)
    val, _ = dblquad(lambda zp, zz: G_TEST * A_ * math.cos(k * zp) * zp, -h_, 0.0,
                     lambda zz: -h_, lambda zz: zz, epsabs=1e-13, epsrel=1e-13)
    return float(val)


@claim(
    "mass-conservation", "Eq. (13)",
    "The amplitude equation couples to mass conservation, neglecting the flux along y "
    "(J_y ~ d_y h << J): h_t = -d_x J = -alpha d_x(h^3 A), with J from Eq. (10) and "
    "alpha = 2 (pi^2 - 8) g sin(varphi) / (eta pi^3).",
    "symbolic",
)
def check_mass_conservation() -> Outcome:
    cont = mass.depth_integrated_continuity()
    alpha = mass.alpha_coefficient()
    alpha_ok = sp.simplify(alpha - ALPHA_PRINTED) == 0
    a_num = float(ALPHA_PRINTED.subs({g: 1, eta: 1, varphi: sp.pi / 2})) * G_TEST
    rows, worst = [], 0.0
    for A_, h_ in ((0.1, 1.8), (0.5, 3.0), (0.9, 5.5)):
        zc = flow.chebyshev_grid(h_, 48)
        rho_ = 1 - A_ * np.cos(np.pi * zc / (2 * h_))
        J_cheb = flow.flux(zc, rho_, G_TEST, method="chebyshev", convention="downhill")
        J_dbl = -_dblquad_eq10_ansatz(A_, h_)  # downhill component of the printed J
        ref = a_num * h_**3 * A_
        rel = max(abs(J_cheb - ref), abs(J_dbl - ref)) / ref
        worst = max(worst, rel)
        rows.append({"A": A_, "h": h_, "alpha_h3A": ref, "J_chebyshev": J_cheb,
                     "J_dblquad": J_dbl, "rel": rel})
    tol = 1e-10  # dblquad asked for 1e-13; Chebyshev n = 48 is exact to round-off
    ev = {"continuity_residual": str(cont.residual), "kinematic": {str(k): str(v) for k, v in
          cont.kinematic.items()}, "equation": str(cont.equation),
          "equation_13": str(cont.equation_13), "alpha_derived": str(alpha), "flux": rows}
    if cont.residual != 0 or not alpha_ok:
        return Outcome("refuted", expected=str(ALPHA_PRINTED), measured=str(alpha),
                       note="depth-integrated continuity or alpha disagrees with Eq. (13)",
                       evidence=ev)
    if worst > tol:
        return Outcome("open", note="numeric flux of the ansatz disagrees with alpha h^3 A",
                       error=worst, tolerance=tol, evidence=ev)
    note = ("div v = 0 integrated from a fixed impermeable bed to the free surface, with "
            "Leibniz' rule and the kinematic surface condition, gives exactly "
            "h_t = -(d_x J_x + d_y J_y); Eq. (13) drops J_y and takes J_x from the stationary "
            "flux of a uniform layer (local, slowly varying). alpha from Eq. (10) with the "
            "ansatz equals the printed value; quadrature of the ansatz flux (Chebyshev and "
            "dblquad of the printed double integral) matches alpha h^3 A to round-off. Sign: "
            "Eq. (13) needs the downhill flux +alpha h^3 A, opposite to Eq. (10) as printed "
            "(see claim 'flux').")
    return Outcome("confirmed", expected=str(ALPHA_PRINTED), measured=str(alpha), error=worst,
                   tolerance=tol, note=note, evidence=ev)


# ---------------------------------------------------------------------------- slope


def _march_static_stress(varphi_: float, K_: float, a: float, k: float, depth: float,
                         n_x: int = 32, n_zeta: int = 400) -> dict:
    """Solve Eq. (5) with sigma_xx = K sigma_zz below the free surface s = a sin(k x).

    In zeta = z - s(x) (x downhill, z up, compression-positive as Eq. 5 is printed):
      p_zeta - s' tau_zeta = -g cos(varphi) - tau_x,   tau_zeta - K s' p_zeta = g sin - K p_x,
    p = sigma_zz, tau = sigma_xz, p = tau = 0 at zeta = 0 (traction-free), g = 1. Marched
    downward with RK4, x-derivatives pseudo-spectral (periodic). No small-slope expansion.
    Returns the coefficient of s'(x) = a k cos(k x) in phi = -tau/p at zeta = -depth
    (Fourier projection, orthogonal to the s'' ~ sin(k x) terms) and phi at two depths.
    """
    L = 2 * math.pi / k
    xs = np.arange(n_x) * L / n_x
    kk = 2 * math.pi * np.fft.fftfreq(n_x, L / n_x)
    sx = a * k * np.cos(k * xs)
    gc, gs = math.cos(varphi_), math.sin(varphi_)
    det = 1 - K_ * sx**2

    def d_x(f):
        return np.real(np.fft.ifft(1j * kk * np.fft.fft(f)))

    def rhs(U):
        p, tau = U
        r1, r2 = -gc - d_x(tau), gs - K_ * d_x(p)
        return np.array([(r1 + sx * r2) / det, (r2 + K_ * sx * r1) / det])

    U = np.zeros((2, n_x))
    dz = -depth / n_zeta
    half = None
    for i in range(n_zeta):
        k1 = rhs(U)
        k2 = rhs(U + dz / 2 * k1)
        k3 = rhs(U + dz / 2 * k2)
        k4 = rhs(U + dz * k3)
        U = U + dz / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if i == n_zeta // 2 - 1:
            half = -U[1] / U[0]
    phi_ = -U[1] / U[0]
    coef = 2 * float(np.mean(phi_ * np.cos(k * xs))) / (a * k)
    return {"coef": coef, "phi_deep": phi_, "phi_half": half}


@claim(
    "slope-coupling", "text after Eq. (13)",
    "Taking into account that variations in h also change the local surface slope, "
    "delta = delta_0 - beta h_x with beta = 1/(phi_1 - phi_0).",
    "symbolic",
)
def check_slope_coupling() -> Outcome:
    sc = mass.slope_coupling()
    beta_printed = 1 / (phi1 - phi0)
    beta_K1 = mass.beta_coefficient(1)
    exact = sp.simplify(beta_K1 - beta_printed) == 0
    small_angle = sp.limit(beta_K1 - beta_printed, varphi, 0) == 0
    uniform = sc.phi.free_symbols.isdisjoint({mass.zeta})  # phi independent of depth
    traction_ok = sc.surface_traction.is_zero_matrix
    # independent: march Eq. (5) below a curved surface, Richardson in k (error O(k^2))
    runs, num_ok = [], True
    for vph, K_ in ((0.45, 1.0), (0.5, 0.6), (0.3, 1.5)):
        c1 = _march_static_stress(vph, K_, 0.5, 0.02, 2.0)["coef"]
        c2_run = _march_static_stress(vph, K_, 0.5, 0.01, 2.0)
        c2 = c2_run["coef"]
        # the error is O(k^2) (s'' ~ k s', and (a k)^2 from the s'^3 terms): halving k divides
        # it by 4, so err(k/2) ~ |c2 - c1|/3 and the extrapolation c2 + (c2 - c1)/3 is O(k^4)
        err_est = abs(c2 - c1) / 3
        c_rich = c2 + (c2 - c1) / 3
        pred = -float(sc.beta.subs({K: K_, varphi: vph, phi0: 0, phi1: 1}))
        dev, dev_rich = abs(c2 - pred), abs(c_rich - pred)
        depth_dev = float(np.max(np.abs(c2_run["phi_deep"] - c2_run["phi_half"])))
        # O(k^4) relative to O(k^2) is a factor ~k^2 = 1e-4: 0.01 leaves two decades; phi
        # varies with depth only through s'' terms, a k^2 depth = 1e-4, tolerance 1e-3
        ok = dev <= 2 * err_est and dev_rich <= 0.01 * err_est + 1e-12 and depth_dev <= 1e-3
        num_ok &= ok
        runs.append({"varphi": vph, "K": K_, "dphi/dh_x (march, k=0.01)": c2,
                     "Richardson extrapolated": c_rich, "-(K - tan^2)": pred, "-K": -K_,
                     "-(1 + tan^2)": -(1 + math.tan(vph)**2), "error_estimate": err_est,
                     "deviation": dev, "deviation_extrapolated": dev_rich,
                     "phi depth variation": depth_dev, "ok": ok})
    ratios = {f"{deg} deg": {"bed K=1 / paper": 1 - math.tan(math.radians(deg)) ** 2,
                             "geometric / paper": 1 + math.tan(math.radians(deg)) ** 2}
              for deg in (20, 25, 30, 35)}
    ev = {"phi (planar surface, exact)": str(sc.phi), "phi first order": str(sc.phi_first_order),
          "beta(K)": str(sc.beta), "beta geometric": str(sc.beta_geometric),
          "K for the paper's beta": str(sc.K_paper), "surface traction": str(sc.surface_traction),
          "march": runs, "beta ratios": ratios}
    if not (uniform and traction_ok and num_ok):
        return Outcome("open", note="derivation or march failed its own checks", evidence=ev)
    if exact:
        return Outcome("confirmed", expected=str(beta_printed), measured=str(beta_K1),
                       note="beta = 1/(phi_1 - phi_0) at first order in h_x", evidence=ev)
    if not small_angle:
        return Outcome("refuted", expected=str(beta_printed), measured=str(beta_K1),
                       note="derived beta does not reduce to the printed one", evidence=ev)
    note = ("Derived: with the closure sigma_xx = K sigma_zz, Eq. (5) below a free surface of "
            "slope h_x (flat bed, h_xx dropped, traction-free) gives a depth-uniform "
            "phi = (tan varphi - K h_x)/(1 - h_x tan varphi) = tan varphi - (K - tan^2 varphi) "
            "h_x + O(h_x^2), so beta = (K - tan^2 varphi)/(phi_1 - phi_0). The tan^2 term comes "
            "from d_x sigma_xz = -g sin(varphi) h_x in the normal balance. The printed "
            "beta = 1/(phi_1 - phi_0) is its small-inclination limit for an isotropic normal "
            "stress K = 1 (exact at first order only for K = 1 + tan^2 varphi); at 25-30 deg, "
            "K = 1 gives a beta 22-33% smaller. The purely geometric reading (tan of the local "
            "surface angle) gives (1 + tan^2 varphi)/(phi_1 - phi_0), 22-33% larger. A march "
            "of Eq. (5) below a curved surface, no slope expansion, confirms -(K - tan^2) "
            "within its O(k^2) error for three (varphi, K).")
    return Outcome("refined", expected=str(beta_printed), measured=str(sc.beta), error=None,
                   note=note, evidence=ev)

