# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # The shallow-chute reduction: amplitude equation, flux, mass conservation, slope coupling
#
# Aranson & Tsimring (2001), Eqs. (9)-(13). Everything below is derived with sympy from the
# model of `theory.model` (Eq. 4) and the stress tensor of Eq. (2); nothing is typed in
# except, where said, the printed formula it is compared with.
#
# Run as a script: `python notebooks/amplitude_equation.py`.

# %%
import numpy as np
import sympy as sp

from theory import amplitude as am
from theory import flow, mass
from theory.layer_flux import layer_flux
from theory.symbols import delta, eta, g, varphi

# %% [markdown]
# ## 1. Galerkin projection of Eq. (4) onto the most dangerous mode
#
# Ansatz (Eq. 11): rho = 1 - A(x, y, t) cos(pi z / 2h). The mode meets both boundary
# conditions of the stationary problem: rho = 1 at the bed z = -h, rho_z = 0 at z = 0.

# %%
gp = am.galerkin_projection()
print("ansatz:            rho =", gp.ansatz)
print("BC residuals:      rho(-h) - 1 =", gp.boundary[0], ", rho_z(0) =", gp.boundary[1])
print("residual of Eq. 4:", gp.residual)

# %% [markdown]
# The residual is a polynomial in cos(pi z / 2h). Multiplying by the mode and integrating over
# the depth needs only the integrals of cos^n:

# %%
for n, val in gp.mode_integrals.items():
    print(f"int_(-h)^0 cos^{n}(pi z/2h) dz = {val}")
print("projected (divided by the norm h/2):", gp.projected)
print("solved for A_t:                      ", gp.rhs)

# %%
co = am.amplitude_coefficients()
print("lambda(h)  =", co.lambda_)
print("quadratic  =", co.quadratic)
print("cubic      =", co.cubic, "(enters with a minus sign)")
print("Eq. (12):  ", co.equation)

# %% [markdown]
# The printed Eq. (12) has lambda = delta - 1 - pi^2/(4h^2), 8(2 - delta)/(3 pi) and 3/4:
# identical. The one-mode projection ignores the harmonics the A^2 term drives; they feed back
# into the A^3 coefficient at order (2 - delta)^2 A^3, which is why the paper assumes delta ~ 2.

# %% [markdown]
# ## 2. The fold of the uniform amplitude equation
#
# Stationary uniform A != 0: lambda + b A - c A^2 = 0. The two roots merge where the
# discriminant vanishes.

# %%
fd = am.fold_derivation()
print("lambda_sn =", fd.lambda_sn)
print("A_sn      =", fd.A_sn)
print("h_sn      =", fd.h_sn)
print("delta_*   =", fd.delta_star, "=", float(fd.delta_star), "(no fold below)")
print("h_c - h_sn = C (2 - delta)^2 + ...,  C =", fd.gap_coefficient, "=",
      float(fd.gap_coefficient))

# %% [markdown]
# Against the exact existence limit h_s of Eq. (8) (`theory.existence_limit`):

# %%
deltas = np.array([0.52, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 1.8, 1.95])
cmp_ = am.compare_fold_with_existence_limit(deltas)
print(" delta     h_sn (AE)    h_s (Eq. 8)   rel. error")
for d, hsn, hs, r in zip(cmp_.delta, cmp_.h_sn, cmp_.h_s, cmp_.rel_error, strict=True):
    print(f" {d:5.2f}  {hsn:11.6f}  {hs:12.6f}  {r: .2e}")
fold_supercritical = {d: am.amplitude_fold(d) for d in (2.0, 2.5)}
for d, f in fold_supercritical.items():
    print(f"delta = {d}: h_sn = {f.h:.6f}, h_c = {f.h_c:.6f}, supercritical = {f.supercritical}")
small = np.abs(cmp_.rel_error) < 0.01
delta_1pct = min(d for i, d in enumerate(cmp_.delta) if small[i:].all())
h_sn_half = float(fd.h_sn.subs(delta, sp.Rational(1, 2)))
print(f"|rel. error| < 1% for every delta >= {delta_1pct} of the table")
print(f"h_sn(delta = 1/2) = {h_sn_half:.6f} (finite), while h_s -> infinity as delta -> 1/2")

# %% [markdown]
# The table shows from which delta on the AE fold is within 1% of h_s; near delta = 2 the gap
# is O((2 - delta)^2) (the coefficient C above; `asymptotics.py` measures it on the exact h_s).
# As delta -> 1/2 the exact h_s diverges while h_sn stays finite (its value at 1/2 is printed),
# and the AE even predicts a fold for delta_* < delta <= 1/2, where no flowing state exists.

# %% [markdown]
# ## 3. Velocity profile and flux (Eqs. 9-10)

# %%
vd = flow.velocity_derivation("paper")
print("static shear (Eq. 6):        sigma0_xz =", vd.sigma0_xz)
print("xz component of Eq. (2):     sigma_xz  =", vd.sigma_xz_eq2)
print("balance (steady, uniform):   sigma_xz  =", vd.sigma_xz)
print("Eq. (9):                    ", vd.equation, "   with", vd.no_slip)
fl = flow.flux_derivation("paper")
print("Eq. (10) printed:            J =", fl.double_integral)
print("order swapped, L(z') =", fl.length, ":  J =", fl.single_integral)
print("ansatz:                      J =", fl.ansatz_flux)
print("alpha =", fl.alpha, "=", float(fl.alpha.subs({g: 1, eta: 1, varphi: sp.pi / 2})),
      "* g sin(varphi)/eta")
print("tension-positive, x downhill: J =", flow.flux_derivation("consistent").ansatz_flux)

# %% [markdown]
# As printed, J = -alpha h^3 A <= 0 (flow toward -x), while Eq. (13) uses J = +alpha h^3 A
# with x downhill. The float path reproduces the ansatz flux by quadrature:

# %%
zz = flow.chebyshev_grid(3.0, 32)
rho_ = 1 - 0.5 * np.cos(np.pi * zz / 6)
J_quadrature = flow.flux(zz, rho_, method="chebyshev")
J_closed = flow.flux_of_ansatz(0.5, 3.0)
print("J (Chebyshev quadrature) =", J_quadrature)
print("J (closed form)          =", J_closed)

# %% [markdown]
# The same flux in the layer coordinate sigma = (z + h)/h (`theory.layer_flux`, the kernels of
# the depth-resolved model `numerics.depth`): J = alpha h^3 int_0^1 w_J (1 - rho) d sigma and
# v = alpha h^2 int_0^sigma w_v (1 - rho); the mode of Eq. (11) gives exactly alpha h^3 A.

# %%
lf = layer_flux()
print("w_J(sigma) =", lf.flux_weight, "   w_v(sigma) =", lf.velocity_weight)
print("int w_J sin(pi sigma/2) d sigma =", lf.ansatz_identity,
      "   w_v (1 - sigma) - w_J =", lf.flux_from_velocity)

# %% [markdown]
# ## 4. Mass conservation (Eq. 13)

# %%
cont = mass.depth_integrated_continuity()
print("int_b^s div v dz =", cont.depth_integral)
print("kinematic conditions:", cont.kinematic)
print("h_t + d_x J_x + d_y J_y - int div v dz =", cont.residual)
print(cont.equation_13, "  (J_y dropped)")

# %% [markdown]
# ## 5. Slope coupling delta = delta_0 - beta h_x
#
# Eq. (5) with sigma_xx = K sigma_zz, below a traction-free surface of slope m = h_x.

# %%
sc = mass.slope_coupling()
print("sigma_zz =", sc.sigma_zz)
print("sigma_xz =", sc.sigma_xz)
print("phi      =", sc.phi, " (uniform in depth)")
print("phi      =", sc.phi_first_order, "+ O(m^2)")
print("beta     =", sc.beta)
print("geometric reading: beta =", sc.beta_geometric)
print("the paper's beta = 1/(phi1 - phi0) needs K =", sc.K_paper)
beta_ratio = {}  # degrees -> (beta(K=1), beta geometric) / beta_paper, phi_1 - phi_0 = 0.4
for deg in (20, 25, 30):
    v = np.radians(deg)
    beta_ratio[deg] = (mass.beta_value(v, 0.4, 0.8) * 0.4,
                       mass.beta_value(v, 0.4, 0.8, reading="geometric") * 0.4)
    print(f"{deg} deg: beta(K=1)/beta_paper = {beta_ratio[deg][0]:.3f}, "
          f"geometric/paper = {beta_ratio[deg][1]:.3f}")
print("alpha, beta(K=1) as sympy:", mass.alpha_coefficient(), "|", mass.beta_coefficient())
