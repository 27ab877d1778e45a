"""The analytic checks of the claims (all but the avalanche ones); importing registers them.

The simulation-evidence modules import this first: registry.supports needs the claim.
"""

from . import basics, stationary, flow, scalings, amplitude  # noqa: F401, I001

__all__ = ["amplitude", "basics", "flow", "scalings", "stationary"]
