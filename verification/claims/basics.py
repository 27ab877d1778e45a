"""Claims on the model itself: stress tensor (Eq. 2), phases (Eqs. 3-4), the travelling front,
chute statics (Eqs. 5-6) and the neutral curve (Eq. 7).

Symbolic results come from :mod:`theory`; every numeric cross-check here uses a different
method (phase-plane shooting, Chebyshev collocation, a dense angle scan) written in plain
numpy/scipy, never the derived formula it is compared with.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from theory import chute_stability, front, phases, stress
from theory import chute_statics as cs
from theory.symbols import delta, g, h, phi, phi0, phi1, varphi, z

from ..registry import Outcome, claim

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
    lim = stress.stress_limits()
    mats = {
        "static (rho=1, v=0) minus sigma0": lim.static_residual,
        "fluid (rho=0) minus [eta e + diag sigma0]": lim.fluid_residual,
        "diagonal of static part minus sigma0_ii": lim.diagonal_residual,
    }
    nonzero = sum(int(sp.simplify(e) != 0) for m in mats.values() for e in m)
    off = [lim.fluid_shear[i, j] for i in range(3) for j in range(3) if i != j]
    sigma0_in_shear = sum(
        1 for e in off if any(s.name.startswith("sigma0") for s in e.free_symbols)
    )
    ok = nonzero == 0 and sigma0_in_shear == 0
    return Outcome(
        "confirmed" if ok else "refuted",
        expected="sigma(rho=1,v=0) = sigma0; sigma_ij(rho=0, i!=j) = eta(v_i,j + v_j,i); "
        "sigma^s_ii = sigma0_ii",
        measured={k: str(v.tolist()) for k, v in mats.items()}
        | {"fluid shear xz": str(lim.fluid_shear[0, 2])},
        error=float(nonzero + sigma0_in_shear),
        tolerance=0.0,  # exact symbolic identities: no nonzero residual entry allowed
        note=(
            "Exact for generic symmetric sigma0_ij and generic velocity gradient. At rho = 0 "
            "the off-diagonal stresses are eta times the strain rates only, while the normal "
            "stresses keep their static values sigma0_ii plus 2 eta v_i,i: the fluid phase "
            "is a Newtonian fluid with a static pressure, as the text says. Notation: the "
            "delta_ij of Eq. (2) is the Kronecker symbol, not the control parameter delta "
            "of Eq. (4). Eq. (2) writes eta e_ij explicitly while the text before it writes "
            "sigma = e + sigma^s (eta absorbed)."
            if ok
            else "A limit stated after Eq. (2) does not follow from Eq. (2) (see measured)."
        ),
        evidence={"nonzero_residual_entries": nonzero},
    )


# --------------------------------------------------------------------------- Eqs. (3)-(4)


def _paper_vs_model_solid(phi_: float) -> tuple[bool, bool]:
    """(paper says rho = 1 unstable, model says unstable) at phi, with phi0 = 0, phi1 = 1.

    Model: linear rate delta - 1 > 0; at the marginal point (rate 0) the derived nonlinear
    u_t of rho = 1 - u decides (unstable if it is positive for small u > 0).
    """
    d = phases.phase_stability_derivation()
    dv = float(phases.delta_of_phi().subs({phi: phi_, phi0: 0, phi1: 1}))
    rate = float(d.rate_solid.subs(delta, dv))
    if rate == 0:
        (u,) = d.solid_marginal_ut.free_symbols
        return phi_ <= 1.0, float(d.solid_marginal_ut.subs(u, 1e-3)) > 0
    return phi_ <= 1.0, rate > 0


@claim(
    "phase-stability",
    "Eqs. (3)-(4) and the paragraph before Eq. (4)",
    "The static equilibrium is unstable if phi <= phi_1; the dynamic phase rho = 0 is unstable "
    "if phi < phi_0; for phi_0 < phi < phi_1 both phases are linearly stable (coexistence, "
    "Bagnold hysteresis); F = -rho + delta with D = a = 1 gives Eq. (4).",
    "symbolic",
)
def check_phase_stability() -> Outcome:
    d = phases.phase_stability_derivation()
    fps = phases.fixed_points()
    eq4_ok = d.eq4_residual == 0
    rates_ok = (
        sp.simplify(d.rate_fluid + delta) == 0 and sp.simplify(d.rate_solid - (delta - 1)) == 0
    )
    fluid_phi_ok = d.fluid_stable_phi == sp.Gt(phi, phi0)  # stable iff phi > phi0
    # the middle root rho = delta is unstable for 0 < delta < 1: rate delta(1 - delta) > 0
    mid = sp.lambdify(delta, d.rate_middle)
    mid_ok = all(mid(x) > 0 for x in np.linspace(0.01, 0.99, 99))
    # bistability window from the derived conditions: 0 < delta < 1
    both = [x for x in np.linspace(-0.5, 1.5, 2001) if phases.phase_state(x).bistable]
    window = (min(both), max(both))
    window_ok = 0 < window[0] < 0.002 and 0.998 < window[1] < 1
    # the paper's statement on rho = 1 versus the model, at sample phi (phi0 = 0, phi1 = 1)
    samples = [0.25, 0.5, 1.0, 1.25, 2.0]
    table = {f"phi={p}": dict(zip(("paper_unstable", "model_unstable"),
                                  _paper_vs_model_solid(p), strict=True)) for p in samples}
    solid_matches = all(v["paper_unstable"] == v["model_unstable"] for v in table.values())
    core_ok = eq4_ok and rates_ok and fluid_phi_ok and mid_ok and window_ok
    if not core_ok:
        verdict = "refuted"
    else:
        verdict = "confirmed" if solid_matches else "refined"
    note = (
        "Linearising f(rho) = rho(1-rho)(rho-delta): uniform perturbations grow at "
        f"f'(0) = {d.rate_fluid}, f'(1) = {d.rate_solid}; in Eq. (3) the rates are "
        f"{d.rate_fluid_eq3} and {d.rate_solid_eq3}, so with a > 0 the stability "
        "conditions do not depend on D or a, and -D k^2 only stabilises. rho = 0 is "
        f"stable iff {d.fluid_stable} ({d.fluid_stable_phi}); rho = 1 iff {d.solid_stable} "
        f"({d.solid_stable_phi}); both for 0 < delta < 1 (phi_0 < phi < phi_1), where the "
        f"third root rho = delta is unstable (rate {d.rate_middle}). Eq. (3) with "
        "F = -rho + delta, D = a = 1 gives Eq. (4) exactly. "
    )
    if verdict == "refined":
        note += (
            "Correction: as printed, 'the static equilibrium is unstable if phi <= phi_1' is "
            "reversed. The model makes rho = 1 unstable for phi > phi_1 (delta > 1) and "
            "stable for phi < phi_1; at phi = phi_1 the linear rate vanishes and the "
            f"quadratic term (u_t = {d.solid_marginal_ut} for rho = 1 - u) makes it unstable, "
            "so the consistent statement is 'unstable if phi >= phi_1'. The statements on "
            "rho = 0 (unstable for phi < phi_0, and also at phi = phi_0 where "
            f"u_t = {d.fluid_marginal_ut}) and on coexistence hold as written."
        )
    return Outcome(
        verdict,
        expected="rho=1 unstable iff phi <= phi_1 (as printed); rho=0 unstable iff phi < phi_0",
        measured=f"rho=1 unstable iff phi >= phi_1; rho=0 unstable iff phi <= phi_0; "
        f"fixed points {list(map(str, fps))}",
        error=0.0 if core_ok else 1.0,
        tolerance=0.0,  # exact symbolic statements
        note=note,
        evidence={
            "paper_vs_model_rho1": table,
            "bistable_window_scan": [float(w) for w in window],
            "rates": {"rho=0": str(d.rate_fluid), "rho=1": str(d.rate_solid),
                      "rho=delta": str(d.rate_middle)},
        },
    )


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
    """Front speed by shooting, independent of Eq. (4)'s exact solution.

    A cheap, loose shot from rho = 1 (bracket [-1.5, 1.5]: only |V| < 1.5 is assumed)
    locates the root to 1e-4; the two manifolds are then matched at rho = 1/2 with tight
    tolerances, a smooth condition on which Brent's method converges fast.
    """
    coarse = brentq(_front_miss, -1.5, 1.5, args=(delta_, 1e-5, 1e-8), xtol=1e-4)
    return brentq(_mismatch, coarse - 1e-3, coarse + 1e-3, args=(delta_, eps, rtol),
                  xtol=1e-13)


@claim(
    "front-speed",
    "text after Eq. (4)",
    "For phi_0 < phi < phi_1 Eq. (4) has a moving front connecting rho = 1 and rho = 0; its "
    "speed in the direction of rho = 0 is V = (1 - 2 delta)/sqrt(2); at delta = 1/2 both "
    "phases coexist.",
    "symbolic",
)
def check_front_speed() -> Outcome:
    fd = front.front_derivation()
    sd = front.front_selection_derivation()
    paper = (1 - 2 * delta) / sp.sqrt(2)
    sym_ok = (
        sp.simplify(fd.speed - paper) == 0
        and fd.residual == 0
        and sp.simplify(fd.energy_speed - paper) == 0
        and fd.maxwell_delta == sp.Rational(1, 2)
    )
    deltas = [0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95]
    V_th = front.front_speed(np.array(deltas))
    V_num = np.array([shoot_front_speed(d) for d in deltas])
    err = float(np.max(np.abs(V_num - V_th)))
    # discretisation estimate: same shot, looser manifold offset and integrator tolerance
    spread = max(abs(shoot_front_speed(deltas[i], eps=1e-6, rtol=1e-10) - V_num[i])
                 for i in (0, -1))
    tol = 1e-8
    ok = sym_ok and err <= tol
    return Outcome(
        "confirmed" if ok else "refuted",
        expected=str(paper),
        measured=str(fd.speed),
        error=err,
        tolerance=tol,
        note=(
            "The ansatz rho = 1/(1 + exp(kappa (x - V t))) solves Eq. (4) exactly iff "
            f"kappa = {fd.kappa}, V = {fd.speed} (or the mirror kappa < 0, V -> -V); the "
            "residual simplifies to 0 and the energy identity V int rho_xi^2 = V(1) - V(0) = "
            f"{fd.potential_gap} gives the same V. rho = 1 invades rho = 0 for delta < 1/2 "
            "and retreats for delta > 1/2; V = 0 at the Maxwell point delta = 1/2, where the "
            "potential has V(0) = V(1) (the 'coexistence' of the text). Shooting on the "
            "unstable manifold of rho = 1, matched at rho = 1/2 with the stable manifold of "
            "rho = 0, agrees to the tolerance, set by the "
            "brief's 1e-8 and well above the method's error (manifold offset eps^2 ~ 1e-14, "
            f"integration rtol 1e-12; spread between settings {spread:.1e}). Outside the "
            "stated range (not claimed by the paper): for delta < 0 rho = 0 is unstable; the "
            "exact front is selected (pushed) while its decay rate kappa = 1/sqrt(2) exceeds "
            f"the leading-edge rate k* = {sd.k_star}, i.e. for {sd.pushed_pulled_delta} <= "
            "delta <= 0, and the front is pulled at c_lin = 2 sqrt(-delta) for delta < -1/2 "
            "(note V - c_lin = sqrt(2)(sqrt(-delta) - 1/sqrt(2))^2 >= 0: the exact speed never "
            "falls below c_lin, the criterion is the decay rate). By rho -> 1 - rho, "
            "delta -> 1 - delta the same holds for delta > 1: the front moves toward rho = 1 "
            "at (2 delta - 1)/sqrt(2) for delta <= 3/2, pulled at 2 sqrt(delta - 1) beyond. "
            "The time-stepping simulator will check this selection."
            if ok
            else "Derived or shot front speed disagrees with V = (1 - 2 delta)/sqrt(2)."
        ),
        evidence={
            "table": [
                {"delta": d, "V_theory": float(vt), "V_shooting": float(vn)}
                for d, vt, vn in zip(deltas, V_th, V_num, strict=True)
            ],
            "maxwell_delta": str(fd.maxwell_delta),
            "method_spread": spread,
            "selected_speed": str(sd.selected),
        },
    )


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
    st = cs.static_stresses()
    yd = cs.yield_direction()
    eq6_ok = (
        sp.simplify(st.sigma_zz - (-g * sp.cos(varphi) * z)) == 0
        and sp.simplify(st.sigma_xz - g * sp.sin(varphi) * z) == 0
        and st.sigma_xx_x == 0
        and st.eq5_residuals == (0, 0)
        and sp.simplify(st.shear_to_normal + sp.tan(varphi)) == 0
    )
    compressive = st.conventions == ((-1, 1),)
    # numeric: dense theta scan versus the Mohr maximum and versus tan(varphi)
    rows, err = [], 0.0
    for vp in (0.2, 0.4, 0.6):
        t = math.tan(vp)
        for label, Kv in (("K*=1+2tan^2", 1 + 2 * t * t), ("isotropic K=1", 1.0),
                          ("K=0.5", 0.5), ("K=2", 2.0)):
            scan, arg = _scan_max_ratio(Kv, 1.0, -t)
            mohr = cs.chute_yield_ratio(vp, Kv)
            err = max(err, abs(scan - mohr) / mohr)
            rows.append({"varphi": vp, "case": label, "K": Kv, "scan_max": scan,
                         "mohr_max": mohr, "tan_varphi": t, "argmax_theta": arg})
    tol = 1e-10
    num_ok = err <= tol
    special = [r for r in rows if r["case"].startswith("K*")]
    others = [r for r in rows if not r["case"].startswith("K*")]
    plane_is_max_at_Kstar = all(abs(r["scan_max"] - r["tan_varphi"]) <= tol * r["tan_varphi"]
                                and abs(r["argmax_theta"]) < 1e-5 for r in special)
    plane_not_max_otherwise = all(r["scan_max"] > r["tan_varphi"] * (1 + 1e-6) for r in others)
    sym_ok = (
        sp.simplify(yd.K_required - (1 + 2 * cs.T**2)) == 0
        and sp.simplify(yd.phi_at_K_required - cs.T) == 0
        and yd.mohr_residual == 0
        and yd.ratio_near_y_limit == sp.oo
        and yd.curvature_at_K_required.is_negative  # theta = 0 is a maximum at K*
    )
    if not (eq6_ok and num_ok and sym_ok and plane_is_max_at_Kstar):
        verdict = "refuted"  # even the best closure would not make theta = 0 the maximum
    elif plane_not_max_otherwise:
        verdict = "refined"
    else:
        verdict = "confirmed"
    note = (
        "Eq. (5) with x-independent stresses and a traction-free surface integrates to "
        f"sigma_zz = {st.sigma_zz}, sigma_xz = {st.sigma_xz} (Eq. 6), and forces "
        "sigma_xx,x = 0 while leaving sigma_xx(z) free; sigma_xz = -tan(varphi) sigma_zz, so "
        "|sigma_xz/sigma_zz| = tan(varphi). Sign convention: Eq. (5) is Eq. (1) at rest only "
        "with compressive stresses positive and x downhill (sigma0 = -sigma of Eq. 1; "
        f"derived: (stress sign, x sign) = {st.conventions}), so sigma_zz > 0 below the "
        "surface. "
    )
    if not compressive:
        note += "Unexpected: Eq. (5) does not match Eq. (1) for compressive stresses. "
    if verdict == "refined":
        note += (
            "The yield direction: with n rotated by theta from the bed normal, "
            "R = sigma_mn/sigma_nn is stationary at theta = 0 only if "
            f"sigma_xx = {yd.sigma_xx_required} = sigma_zz (1 + 2 tan^2 varphi); there it is "
            f"the maximum (d^2|R|/dtheta^2 = {yd.curvature_at_K_required} < 0) and "
            "phi = tan(varphi). For any other sigma_xx = K sigma_zz the maximum over the x-z "
            "plane (Mohr circle, phi = r/sqrt(C^2 - r^2)) exceeds tan(varphi), e.g. for an "
            f"isotropic K = 1 phi = {yd.phi_isotropic} with T = tan(varphi) (unbounded for "
            "varphi >= 45 deg); phi_max(K) is minimal exactly at K = 1 + 2 tan^2. Eq. (5) "
            "does not fix sigma_xx, so 'the most unstable direction is parallel to the "
            "plane' holds only under that specific closure. Also, with sigma_yy = 0 as set in "
            "the text, directions n near y give |sigma_mn/sigma_nn| = "
            f"{yd.ratio_near_y} -> oo: the maximum must be restricted to the x-z plane. "
            "The dense-scan maximum agrees with the Mohr formula to the tolerance (scan "
            "spacing pi/1e5 refined by bounded Brent to 1e-12 rad; the ratio is quadratic "
            "at the peak, so the value error is ~1e-20 and rounding ~1e-15)."
        )
    return Outcome(
        verdict,
        expected="phi = |sigma_xz/sigma_zz| = tan(varphi) is max |sigma_mn/sigma_nn|",
        measured=f"max is tan(varphi) only for sigma_xx = sigma_zz (1 + 2 tan^2 varphi); "
        f"isotropic: {yd.phi_isotropic}",
        error=err,
        tolerance=tol,
        note=note,
        evidence={"scan": rows, "phi_max_of_K": str(yd.phi_max_of_K)},
    )


# --------------------------------------------------------------------------- Eq. (7)


def _cheb(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev differentiation matrix on the N+1 Gauss-Lobatto points (Trefethen)."""
    xs = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.hstack([2.0, np.ones(N - 1), 2.0]) * (-1.0) ** np.arange(N + 1)
    X = np.tile(xs, (N + 1, 1)).T
    Dm = np.outer(c, 1 / c) / (X - X.T + np.eye(N + 1))
    return Dm - np.diag(Dm.sum(axis=1)), xs


def chebyshev_rates(delta_: float, h_: float, N: int = 28) -> np.ndarray:
    """Eigenvalues (descending) of u_zz + (delta - 1) u, u_z(0) = 0, u(-h) = 0, by collocation.

    z = h (x - 1)/2 maps x = 1 to the surface and x = -1 to the bed; the bed node is removed
    (Dirichlet) and the surface value eliminated with the Neumann row.
    """
    Dm, _ = _cheb(N)
    D1 = Dm * (2.0 / h_)
    D2 = D1 @ D1
    elim = -D1[0, 1:N] / D1[0, 0]
    L = D2[1:N, 1:N] + np.outer(D2[1:N, 0], elim) + (delta_ - 1.0) * np.eye(N - 1)
    ev = np.linalg.eigvals(L)
    return np.sort(ev.real)[::-1]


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
    nd = chute_stability.neutral_curve_derivation()
    sym_ok = (
        sp.simplify(nd.growth_rate - (delta - 1 - sp.pi**2 / (4 * h**2))) == 0
        and sp.simplify(nd.h_c - sp.pi / (2 * sp.sqrt(delta - 1))) == 0
        and sp.simplify(nd.mode - sp.cos(nd.wavenumber * z)) == 0
        and sp.simplify(nd.mode.subs(chute_stability.n, 0) - sp.cos(sp.pi * z / (2 * h))) == 0
        and nd.bc_residuals == (0, 0)
        and nd.roots_kh == tuple(sp.Rational(2 * j + 1, 2) * sp.pi for j in range(8))
    )
    cases = [(1.2, 3.0), (2.0, 1.0), (5.0, 0.5), (1.5, 10.0), (0.5, 2.0)]
    rows, err_rate, spread = [], 0.0, 0.0
    for dv, hv in cases:
        num = chebyshev_rates(dv, hv)[:4]
        spread = max(spread, float(np.max(np.abs(num - chebyshev_rates(dv, hv, N=36)[:4]))))
        th = np.array([chute_stability.growth_rate(hv, dv, j) for j in range(4)])
        e = float(np.max(np.abs(num - th) / np.maximum(1.0, np.abs(th))))
        err_rate = max(err_rate, e)
        rows.append({"delta": dv, "h": hv, "lambda_num": num.tolist(), "lambda_theory":
                     th.tolist(), "err": e})
    hc_rows, err_hc = [], 0.0
    for dv in (1.1, 1.5, 2.0, 3.0, 5.0):
        hc_num = brentq(lambda hh, dv=dv: chebyshev_rates(dv, hh)[0], 0.05, 1e3, xtol=1e-14)
        hc_th = chute_stability.neutral_curve(dv)
        err_hc = max(err_hc, abs(hc_num - hc_th) / hc_th)
        hc_rows.append({"delta": dv, "h_c_num": hc_num, "h_c_theory": hc_th, "h_c>1": hc_th > 1})
    err = max(err_rate, err_hc)
    tol = 1e-9
    num_ok = err <= tol
    stable_small_h = all(chute_stability.growth_rate(0.5 * r["h_c_theory"], r["delta"]) < 0
                         for r in hc_rows)
    # h_c > 1 for all delta > 1 only if no finite delta gives h_c = 1; the scan must agree
    d_one = chute_stability.critical_delta_for_unit_hc()
    aside_fails = math.isfinite(d_one) and any(r["h_c_num"] < 1 for r in hc_rows)
    if not (sym_ok and num_ok and stable_small_h):
        verdict = "refuted"
    else:
        verdict = "refined" if aside_fails else "confirmed"
    note = (
        "Linearising Eq. (4) at rho = 1 - u: u_t = u_zz + (delta - 1) u, u_z(0) = 0, "
        f"u(-h) = 0. The BC determinant is {nd.det_oscillatory} (none for non-oscillatory "
        f"modes: {nd.det_exponential}, {nd.det_linear}), so k_n h = (2n+1) pi/2, modes "
        f"cos(k_n z), lambda_n = {nd.eigenvalue}; n = 0 is the most dangerous, "
        f"lambda(h) = {nd.growth_rate}, h_c = {nd.h_c} (Eq. 7), mode n at {nd.h_threshold}. "
        "For delta <= 1 all lambda_n < 0 at every h. Chebyshev collocation (N = 28; change to "
        f"N = 36 below {spread:.0e}) reproduces the eigenvalues and, by root finding, h_c, "
        "within the tolerance 1e-9 (relative; spectral error plus rounding ~1e-12). "
    )
    if verdict == "refined":
        note += (
            f"The aside 'h_c > 1' holds only for delta < 1 + pi^2/4 = {d_one:.4f}: e.g. "
            f"delta = 5 gives h_c = {chute_stability.neutral_curve(5.0):.4f} < 1. Everything "
            "else in the paragraph holds as written."
        )
    return Outcome(
        verdict,
        expected="lambda = delta - 1 - pi^2/(4h^2); h_c = pi/(2 sqrt(delta - 1)) > 1",
        measured=f"lambda = {nd.growth_rate}; h_c = {nd.h_c}; h_c > 1 iff delta < "
        f"{nd.hc_gt_one_below}",
        error=err,
        tolerance=tol,
        note=note,
        evidence={"eigenvalues": rows, "h_c": hc_rows, "cheb_N_spread": spread},
    )
