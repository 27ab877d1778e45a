"""Sympy symbols of the paper, named as in the text (Aranson & Tsimring 2001).

One place for every symbol, so that each derivation speaks the paper's language and
results of different modules combine without renaming.
"""

import sympy as sp

# coordinates: x downhill, y across, z normal to the bed (free surface z = 0, bed z = -h)
x, y, z, t = sp.symbols("x y z t", real=True)
xi = sp.Symbol("xi", real=True)  # co-moving coordinate x - V t of a front

# order parameter and its surface value in a stationary chute profile
rho = sp.Symbol("rho", real=True)
rho0 = sp.Symbol("rho_0", real=True)

# control parameter delta = (phi - phi0)/(phi1 - phi0), layer depth, amplitude
delta = sp.Symbol("delta", real=True)
h = sp.Symbol("h", positive=True)
A = sp.Symbol("A", real=True)

# material and geometry
g, eta = sp.symbols("g eta", positive=True)
varphi = sp.Symbol("varphi", positive=True)  # inclination of the chute
phi, phi0, phi1 = sp.symbols("phi phi_0 phi_1", positive=True)  # yield ratios
D, a = sp.symbols("D a", positive=True)  # diffusivity and rate of Eq. (3)

__all__ = ["A", "D", "a", "delta", "eta", "g", "h", "phi", "phi0", "phi1", "rho", "rho0", "t",
           "varphi", "x", "xi", "y", "z"]
