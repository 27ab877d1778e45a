"""The A-h avalanche simulator, Eqs. (12)-(13) of Aranson & Tsimring (2001), in 2D.

Modules: :mod:`.params` (parameters, trigger, state, points A and B, the Eq. 12 coefficients
from theory and the kernels' constants), :mod:`.simulator` (the one time loop,
``Simulator.run``, and its steps), :mod:`.trackers` (what a run records: snapshots,
diagnostics, mass, progress, callbacks), :mod:`.kernels` (fused Numba kernels), :mod:`.io`
(snapshot files; checkpoints, the CheckpointTracker), :mod:`.diagnostics` (measurements on
fields), :mod:`.classify` (the avalanche type from them), :mod:`.pypde_peer` (the same
equations for py-pde), :mod:`.bandwidth` (the memory-bandwidth floor of a step).

The names below resolve lazily, so ``from numerics.avalanche import AvalancheParams`` loads
numpy only; the simulator's names compile its kernels on first use.
"""

from importlib import import_module

_API = {
    "AvalancheParams": "params", "TriggerSpec": "params", "State": "params",
    "BistabilityWarning": "params", "bistable_band": "params", "lambda_of": "params",
    "b_of": "params", "BOUNDARIES": "params", "GRID_MIN": "params", "POINTS": "params",
    "Eq12Coefficients": "params", "eq12_coefficients": "params", "front_length": "params",
    "KernelConstants": "params", "kernel_constants": "params",
    "Simulator": "simulator", "initial_state": "simulator", "RunResult": "simulator",
    "DtLimits": "simulator", "StepRejected": "simulator", "SCHEMES": "simulator",
    "DESIGN_ORDER": "simulator", "C_RD": "simulator", "C_ADV": "simulator",
    "MAX_RETRIES": "simulator", "next_dt": "simulator",
    "Tracker": "trackers", "RunInfo": "trackers", "SnapshotTracker": "trackers",
    "DiagnosticsTracker": "trackers", "MassTracker": "trackers", "MassHistory": "trackers",
    "ProgressTracker": "trackers", "CallbackTracker": "trackers",
    "CheckpointTracker": "io", "CheckpointMismatch": "io",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    try:
        module = _API[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    return getattr(import_module(f"{__name__}.{module}"), name)


def __dir__():
    return sorted(list(globals()) + __all__)
