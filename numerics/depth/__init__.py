"""The depth-resolved model: Eq. 4 for rho(x, z, t) in a layer 0 < z < h(x, t) on a flat bed
(z the height above it) with the chute's boundary conditions, the flux of Eqs. 9-10 and mass
conservation h_t = -J_x, delta = delta0 - beta h_x -- the model the A-h system (Eqs. 12-13)
reduces.

Modules: :mod:`.layer` (the layer-following coordinate sigma, its quadratures, the flux and
velocity kernels from theory, the modelling choices), :mod:`.kernels` (Numba), :mod:`.simulator`
(the equations, the discretisation, the time loop). Parameters are the A-h model's
(:class:`numerics.avalanche.params.AvalancheParams`), so both models share every parameter.
"""

__all__: list[str] = []
