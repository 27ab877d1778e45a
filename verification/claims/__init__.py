"""Claims of the paper, one module per theme; importing a module registers its claims.

Order follows the paper: model and phases, chute statics and stability, stationary flow
and h_s, velocity and flux, amplitude equation and mass conservation, avalanches.
"""

from . import basics, stationary, flow, scalings, amplitude, avalanches  # noqa: F401, I001

# simulation evidence (issue #3) for the claims above, registered with registry.supports
from . import sim_fronts_and_folds, sim_stability, sim_flow, sim_slab  # noqa: F401, E402, I001
