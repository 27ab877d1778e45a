# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Asymptotics of h_s: delta -> 1/2 and delta >= 2
#
# Aranson & Tsimring (2001), text after Eq. (8): "for large delta ... h_s -> h_c" and
# "for delta -> 1/2 ... h_s = -sqrt(2) log(delta - 1/2) + const". Both limits are derived with
# sympy in `theory.asymptotics` and compared with the exact h_s.
# Run as a script: `python notebooks/asymptotics.py`.

# %%
import math

import mpmath as mp

import theory
from theory import asymptotics

# %% [markdown]
# ## 1. Small amplitude: h(rho_0) = h_c + h_1 a + h_2 a^2 + ..., a = 1 - rho_0

# %%
h0, h1, h2 = asymptotics.small_amplitude_coefficients(2)
print("h_0 =", h0)
print("h_1 =", h1)
print("h_2 =", h2)
print("h_1 changes sign at delta =", asymptotics.supercritical_delta())
print("h_c - h_s ~ C (2 - delta)^2, C =", asymptotics.hs_near_two_coefficient())

# %% [markdown]
# For delta >= 2, h_1 >= 0: h grows away from rho_0 = 1 and h_s = h_c exactly. Below 2 the
# minimum is interior; the gap closes quadratically, with the coefficient the amplitude
# equation also predicts (16/(27 pi)).

# %%
C = float(asymptotics.hs_near_two_coefficient())
gap_ratio = {}  # 2 - delta -> (h_c - h_s) / (2 - delta)^2
for s in (0.3, 0.1, 0.03, 0.01):
    e = theory.existence_limit(2 - s)
    gap_ratio[s] = (e.h_c - e.h_s) / s**2
    print(f"2 - delta = {s}: (h_c - h_s)/(2 - delta)^2 = {gap_ratio[s]:.6f} (C = {C:.6f})")

# %% [markdown]
# ## 2. delta -> 1/2: matched asymptotics across two saddles

# %%
D = asymptotics.near_half_derivation()
for key in ("F", "G1", "C_mid", "J", "K", "h_cs", "c_star", "h_s"):
    print(f"{key:7s} = {D[key]}")
print("constant =", D["constant"], "=", float(D["constant"]))

# %%
near_half = {}  # k -> (delta - 1/2 = 10^-k, exact h_s, one-term and two-term asymptotics)
for k in (2, 4, 6, 8):
    with mp.workdps(40):  # so that delta - 1/2 is 10^-k to 30+ digits
        eps = mp.mpf(10) ** -k
        d = mp.mpf(1) / 2 + eps
    exact = theory.existence_limit(d, digits=20).h_s
    one = asymptotics.hs_near_half(d, terms=1)
    two = asymptotics.hs_near_half(d, terms=2)
    near_half[k] = (eps, exact, one, two)
    print(f"eps = 1e-{k}: h_s = {mp.nstr(exact, 15)}, one term off by {float(exact) - one:+.3e}, "
          f"two terms off by {float(exact) - two:+.3e}, sqrt(eps) = {math.sqrt(float(eps)):.1e}")
