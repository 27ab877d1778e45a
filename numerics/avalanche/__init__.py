"""The A-h avalanche simulator, Eqs. 12-13 of Aranson & Tsimring (2001), in 2D.

Modules: :mod:`.params` (parameters, trigger, state, points A and B, the Eq. 12 coefficients
from theory and the kernels' constants), :mod:`.simulator` (the one time loop,
``Simulator.run``, and its steps), :mod:`.schemes` (the time steppers by name, order and
SSP coefficient), :mod:`.trackers` (what a run records: snapshots,
diagnostics, mass, progress, callbacks), :mod:`.kernels` (fused Numba kernels), :mod:`.io`
(snapshot files; checkpoints, the CheckpointTracker), :mod:`.diagnostics` (measurements on
fields), :mod:`.classify` (the avalanche type from them), :mod:`.pypde_peer` (the same
equations for py-pde), :mod:`.bandwidth` (the memory-bandwidth floor of a step).

The package itself holds the parameters (``from numerics.avalanche import AvalancheParams``
loads numpy only); the simulator, its trackers and the files are imported from their
modules (``from numerics.avalanche.simulator import Simulator``), which compile the kernels.
"""

from .params import (
    BOUNDARIES,
    GRID_MIN,
    POINTS,
    AvalancheParams,
    BistabilityWarning,
    Eq12Coefficients,
    KernelConstants,
    State,
    TriggerSpec,
    b_of,
    bistable_band,
    eq12_coefficients,
    front_length,
    kernel_constants,
    lambda_of,
)

__all__ = ["BOUNDARIES", "GRID_MIN", "POINTS", "AvalancheParams", "BistabilityWarning",
           "Eq12Coefficients", "KernelConstants", "State", "TriggerSpec", "b_of",
           "bistable_band", "eq12_coefficients", "front_length", "kernel_constants",
           "lambda_of"]
