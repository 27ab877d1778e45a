"""Claims of the paper, one module per theme; importing a module registers its claims.

Order follows the paper: model and phases, chute statics and stability, stationary flow
and h_s, velocity and flux, amplitude equation and mass conservation, avalanches; then the
simulation evidence for the claims above, registered with registry.supports.
:func:`verification.registry.load_all` imports them all; importing one module (e.g. a figure
that reuses ``claims.scalings``) imports only that one and what it needs. Each module's
criteria are described in docs/howto/criteria/.
"""

__all__ = ["EXPECTED_S", "KERNEL_MODULES", "MODULES", "TOGETHER"]

MODULES = ("basics", "stationary", "flow", "scalings", "amplitude", "avalanches", "resolution",
           "ah_reduction", "sim_fronts_and_folds", "sim_stability", "sim_flow", "sim_slab",
           "experiments")

#: claims that read one in-process computation (an lru_cache) -- one task runs them in order,
#: so that a parallel run computes it once (hs-empirical-law reads hs-near-half's table; the
#: claims against experiments read the same fits, studies.experiments.calibration)
TOGETHER = (("hs-near-half", "hs-empirical-law"),
            ("hstop-shape", "hstart-prediction", "flow-rule", "daerr-douady-types"))

#: the modules whose claims run the numba kernels (the A-h and the depth-resolved models)
KERNEL_MODULES = ("avalanches", "resolution", "ah_reduction", "experiments")

#: rough single-core seconds of the slow claims, their runs included (quick variant, measured
#: 2026-12-24 on the 2-core machine): only the order in which ``avalanches verify`` and
#: ``avalanches reproduce`` start them on their workers (longest first); no result depends on it
EXPECTED_S = {"avalanche-type-transition": 95.0, "avalanche-triangular": 75.0,
              "avalanche-uphill": 65.0, "opening-angle": 60.0, "ah-reduction": 60.0,
              "avalanche-resolution": 100.0, "daerr-douady-types": 15.0,
              "amplitude-equation": 13.0, "front-speed": 9.0, "neutral-curve": 7.0,
              "hs-near-half": 6.0, "hs-empirical-law": 6.0}
