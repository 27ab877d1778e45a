# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Neutral curve and the existence limit h_s of the flowing state
#
# Aranson & Tsimring (2001), Eqs. (7)-(8). The stationary chute layer obeys
# rho'' + f(rho) = 0 on -h < z < 0, rho_z(0) = 0, rho(-h) = 1. Everything below comes from
# `theory` (sympy derivations) and is checked against `numerics.rho.shooting`, which integrates
# the ODE directly. Run as a script: `python notebooks/neutral_curve_and_hs.py`.

# %%
import mpmath as mp
import numpy as np
import sympy as sp

import theory
from numerics.rho import shooting
from theory import stationary
from theory.model import first_integral_G, potential, reaction
from theory.symbols import rho, rho0

# %% [markdown]
# ## 1. Linear stability of rho = 1: the neutral curve (Eq. 7)
#
# The most dangerous mode cos(pi z / 2h) grows at lambda(h) = delta - 1 - pi^2/(4 h^2);
# it vanishes at h_c = pi / (2 sqrt(delta - 1)). For delta <= 1 rho = 1 is stable at every depth.

# %%
h_c = {d: theory.neutral_curve(d) for d in (0.8, 1.2, 2.0, 5.0)}
for d, hc in h_c.items():
    print(f"delta = {d}: h_c = {hc:.6f}")

# %% [markdown]
# ## 2. First integral and Eq. (8)
#
# Multiply rho'' + f = 0 by rho' and integrate from the surface: rho_z^2 = G(rho) - G(rho_0)
# with G = -2V, V' = f. The radicand of Eq. (8) is exactly G(rho) - G(rho_0):

# %%
print("f(rho)   =", reaction())
print("V(rho)   =", potential())
print("G(rho)   =", first_integral_G())
print("G - G_0  =", sp.factor(first_integral_G(rho) - first_integral_G(rho0)))

# %% [markdown]
# ## 3. h(rho_0) and its minimum
#
# The admissible surface values: (0, rho_1(delta)) for 1/2 < delta < 1 (rho_1 is the turning
# point of the orbit through the saddle rho = 1), (0, 1) for delta >= 1. h diverges at the
# ends where the orbit passes a saddle, and tends to h_c as rho_0 -> 1 when delta > 1.

# %%
profiles = {}  # delta -> (admissible interval, rho_0, h by quadrature, h by shooting)
for d in (0.8, 1.2, 2.5):
    lo, hi = stationary.admissible_rho0(d)
    r = np.array([lo + f * (hi - lo) for f in (0.05, 0.3, 0.6, 0.9, 0.99)])
    hq = stationary.h_of_rho0(r, d)
    hs = np.array([shooting.shoot_depth(float(x), d).h for x in r])
    profiles[d] = ((lo, hi), r, hq, hs)
    print(f"delta = {d}, rho_0 in ({lo:.4f}, {hi:.4f}); "
          f"max |quadrature - shooting| / h = {np.max(np.abs(hq - hs) / hs):.1e}")
    for x, a, b in zip(r, hq, hs, strict=True):
        print(f"   rho_0 = {x:.4f}: quadrature {a:.12f}, shooting {b:.12f}")

# %% [markdown]
# h_s(delta) = min over rho_0, by the float path (Gauss-Legendre on smooth integrands) and the
# mpmath path (tanh-sinh at any precision); the table shows how far they agree, where the
# minimiser rho_0* lies and, for delta >= 2, how close h_s comes to h_c (at a supercritical
# bifurcation, rho_0* -> 1 and h_s = h_c: no bistability).

# %%
existence = {}  # delta -> (float result, 25-digit result)
for d in (0.55, 0.8, 1.2, 1.8, 2.0, 3.0):
    f = theory.existence_limit(d)
    m = theory.existence_limit(d, digits=25)
    existence[d] = (f, m)
    print(f"delta = {d}: h_s = {f.h_s:.15f} (float), {mp.nstr(m.h_s, 25)} (25 digits), "
          f"rho_0* = {f.rho0:.10f}, h_c = {f.h_c:.6f}, h_c - h_s = {f.h_c - f.h_s:.3e}, "
          f"supercritical = {f.supercritical}")

# %% [markdown]
# ## 4. The two branches in the bistable band
#
# For h_s < h < h_c two non-trivial states exist: the stable flowing state (rho_0 below the
# minimiser) and the unstable threshold state (above it). Their principal eigenvalues:

# %%
d = 1.2
e = theory.existence_limit(d)
h = 0.5 * (e.h_s + e.h_c)
branches = {}  # branch -> (rho_0, principal eigenvalue mu_0)
for branch in ("flowing", "threshold"):
    r = stationary.stationary_rho0(h, d, branch)
    mu = shooting.principal_eigenvalue(r, d, h)
    branches[branch] = (r, mu)
    print(f"h = {h:.4f}, {branch:9s}: rho_0 = {r:.8f}, mu_0 = {mu:+.5f}")
mu_static = shooting.principal_eigenvalue(1.0, d, h)
print("static layer: mu_0 =", mu_static)
