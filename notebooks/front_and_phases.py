# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Phases, the exact front, chute statics and the neutral curve
#
# Aranson & Tsimring (2001), Eqs. (2)-(7), derived step by step with the `theory` API.
# Run as `python notebooks/front_and_phases.py`; every number printed is computed here.

# %%
import numpy as np
import sympy as sp

from theory import chute_stability, front, phases, stress
from theory import chute_statics as cs
from theory.model import potential, reaction
from theory.symbols import delta

# %% [markdown]
# ## 1. The stress tensor, Eq. (2)
# sigma_ij = eta (v_i,j + v_j,i) + sigma0_ij (rho + (1 - rho) delta_ij); the delta_ij here is
# Kronecker's, not the control parameter. Both limits stated after Eq. (2) are exact.

# %%
lim = stress.stress_limits()
print("sigma(rho=1, v=0) - sigma0        =", lim.static_residual.tolist())
print("sigma(rho=0) - [eta e + diag(s0)] =", lim.fluid_residual.tolist())
print("fluid shear stress sigma_xz       =", lim.fluid_shear[0, 2])
print("all limits hold:", lim.holds)

# %% [markdown]
# ## 2. Uniform phases of Eqs. (3)-(4)
# f(rho) = rho (1 - rho)(rho - delta); a perturbation exp(ikx + st) of a fixed point grows at
# s = f'(rho*) - k^2, so k only stabilises.

# %%
ps = phases.phase_stability_derivation()
print("f(rho)          =", reaction())
print("fixed points    =", phases.fixed_points())
print("s(k) at rho = 0 :", phases.dispersion_relation(0))
print("s(k) at rho = 1 :", phases.dispersion_relation(1))
print("Eq. (3) rates   :", ps.rate_fluid_eq3, "and", ps.rate_solid_eq3, "(a > 0: scale only)")
print("rho = 0 stable iff", ps.fluid_stable, "i.e.", ps.fluid_stable_phi)
print("rho = 1 stable iff", ps.solid_stable, "i.e.", ps.solid_stable_phi)
print("rate at rho = delta:", ps.rate_middle, "(> 0 for 0 < delta < 1: unstable)")
print("at phi = phi_1, rho = 1 - u obeys u_t =", ps.solid_marginal_ut, "(unstable for u > 0)")
for d in (-0.3, 0.3, 0.7, 1.4):
    st = phases.phase_state(d)
    print(f"  delta = {d:4}: fluid stable {st.fluid_stable!s:5}  solid stable "
          f"{st.solid_stable!s:5}  bistable {st.bistable}")
print("Paper: 'static equilibrium unstable if phi <= phi_1' -- the model says phi >= phi_1.")

# %% [markdown]
# ## 3. The exact travelling front
# Ansatz rho = 1/(1 + exp(kappa (x - V t))); the residual's coefficients in E = exp(kappa xi)
# must vanish.

# %%
fd = front.front_derivation()
print("(kappa, V) solutions:", fd.solutions)
print("V toward rho = 0    :", sp.simplify(fd.speed), " residual:", fd.residual)
print("potential V(rho)    :", potential())
print("V(1) - V(0)         :", fd.potential_gap, " -> Maxwell point delta =", fd.maxwell_delta)
print("energy identity V   :", fd.energy_speed)
for d in (0.1, 0.5, 0.9):
    print(f"  delta = {d}: V = {front.front_speed(d):+.6f}")

# %% [markdown]
# Outside 0 < delta < 1 one phase is unstable: the front into it is pushed (the exact front)
# while kappa = 1/sqrt(2) exceeds the leading-edge decay rate k* = sqrt(-delta), else pulled.

# %%
sd = front.front_selection_derivation()
print("c(k) into rho = 0 :", sd.leading_edge_speed, "; k* =", sd.k_star, "; c_lin =", sd.c_lin)
print("pushed/pulled at delta =", sd.pushed_pulled_delta, "; V - c_lin =", sd.speed_excess)
print("rho -> 1 - rho symmetry residual:", sd.symmetry_residual)
for d in (-1.0, -0.3, 1.3, 2.0):
    sel = front.front_selection(d)
    print(f"  delta = {d:4}: {sel.regime:7s} speed {sel.speed:+.5f}, {sel.invaded} invaded")

# %% [markdown]
# ## 4. Chute statics, Eqs. (5)-(6), and the yield direction

# %%
stc = cs.static_stresses()
yd = cs.yield_direction()
print("sigma_zz =", stc.sigma_zz, "; sigma_xz =", stc.sigma_xz, "; sigma_xx,x =", stc.sigma_xx_x)
print("sigma_xz/sigma_zz =", stc.shear_to_normal, "; (stress sign, x sign):", stc.conventions)
print("dR/dtheta(0) = 0 needs sigma_xx =", yd.sigma_xx_required, " i.e. K =", yd.K_required)
print("phi_max(K) =", yd.phi_max_of_K, "; isotropic:", yd.phi_isotropic)
vp = np.deg2rad(25.0)
for K in (1.0, float(cs.plane_parallel_K(vp)), 2.0):
    print(f"  varphi = 25 deg, K = {K:.4f}: phi = {cs.chute_yield_ratio(vp, K):.6f}"
          f"  (tan varphi = {np.tan(vp):.6f})")

# %% [markdown]
# ## 5. Neutral curve, Eq. (7)

# %%
nd = chute_stability.neutral_curve_derivation()
print("u_t = u_zz + (", nd.linear_rate, ") u ; BC determinant:", nd.det_oscillatory)
print("roots k h in (0, 8 pi):", nd.roots_kh)
print("mode:", nd.mode, "; lambda_n =", nd.eigenvalue)
print("h_c =", nd.h_c, "; mode n unstable above", nd.h_threshold)
print("h_c > 1 only for delta <", nd.hc_gt_one_below, "=", float(nd.hc_gt_one_below))
for d in (0.8, 1.2, 2.0, 5.0):
    print(f"  delta = {d}: h_c = {chute_stability.neutral_curve(d):.6f}")

# %%
print("expression check:", sp.simplify(nd.h_c.subs(delta, 2) - sp.pi / 2) == 0)
