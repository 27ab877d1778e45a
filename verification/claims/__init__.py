"""Claims of the paper, one module per theme; importing a module registers its claims.

Order follows the paper: model and phases, chute statics and stability, stationary flow
and h_s, velocity and flux, amplitude equation and mass conservation, avalanches; then the
simulation evidence (issue #3) for the claims above, registered with registry.supports.
:func:`verification.registry.load_all` imports them all; importing one module (e.g. a figure
that reuses ``claims.scalings``) imports only that one and what it needs.
"""

MODULES = ("basics", "stationary", "flow", "scalings", "amplitude", "avalanches", "ah_reduction",
           "sim_fronts_and_folds", "sim_stability", "sim_flow", "sim_slab")
