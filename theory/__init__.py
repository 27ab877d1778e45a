"""theory: every analytic result of Aranson & Tsimring (2001), derived with sympy from the model.

Each result is derived symbolically from the model equations of :mod:`theory.model` and
evaluated with mpmath at any precision or on a fast float path. The public API is resolved
lazily, so ``import theory`` stays light and never pulls in numba, matplotlib or
:mod:`numerics`:

- :func:`front_speed`: V(delta) of the exact travelling front of Eq. 4.
- :func:`neutral_curve`: h_c(delta), Eq. 7; inf where rho = 1 is stable for all h.
- :func:`existence_limit` (an :class:`ExistenceLimit`): h_s(delta) and the minimising
  rho_0, Eq. 8.
- :func:`amplitude_coefficients`: lambda(h), the quadratic and cubic coefficients of Eq. 12;
  :func:`amplitude_front`: its exact front.
- :func:`alpha_coefficient`: the alpha of Eq. 13.
- :func:`hs_near_half_constant`: the additive constant of h_s as delta -> 1/2.
- :func:`mean_velocity`: ``vbar = J/h`` along the flowing branch (Eqs. 9-10), with its
  limits :func:`flowing_branch`, :func:`fold_scaling`, :func:`deep_chute_profile`.
- :class:`Material`, :func:`fit_hstop`: the map to a laboratory material and its fit to a
  measured h_stop law (:mod:`theory.calibration`; the laws in :mod:`theory.experiments`).
"""

from importlib import import_module

_API = {
    "front_speed": "front",
    "neutral_curve": "chute_stability",
    "existence_limit": "stationary",
    "ExistenceLimit": "stationary",
    "amplitude_coefficients": "amplitude",
    "amplitude_front": "amplitude",
    "alpha_coefficient": "mass",
    "hs_near_half_constant": "asymptotics",
    "mean_velocity": "flow_scalings",
    "flowing_branch": "flow_scalings",
    "fold_scaling": "flow_scalings",
    "deep_chute_profile": "flow_scalings",
    "Material": "calibration",
    "fit_hstop": "calibration",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    try:
        module = _API[name]
    except KeyError:
        raise AttributeError(f"module 'theory' has no attribute {name!r}") from None
    return getattr(import_module(f"{__name__}.{module}"), name)


def __dir__():
    return sorted(list(globals()) + __all__)
