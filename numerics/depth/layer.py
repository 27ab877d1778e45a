"""The layer-following coordinate of the depth-resolved model and its quadratures.

sigma = z/h in [0, 1], z the height above the flat bed: 0 at the rough bed (rho = 1), 1 at the
free surface z = h(x, t) (the paper's coordinate of a uniform layer, bed -h, surface 0, is
z - h). Nodes sigma_j = j/nz, j = 0 .. nz (nz even). Integrals over the depth use Simpson's
rule, O(dsigma^4): the projected amplitude of Eq. 11,
``A(x) = 2 int_0^1 (1 - rho) sin(pi sigma/2) d sigma``, and the flux of Eq. 10 in units of
alpha, ``J(x) = alpha h^3 m(x)``, ``m = int_0^1 w_J(sigma) (1 - rho) d sigma``, which for
rho = 1 - A sin(pi sigma/2) gives m = A: the A-h model's flux alpha h^3 A. The velocity of
Eq. 9, ``v(sigma) = alpha h^2 int_0^sigma w_v (1 - rho)``, is the cumulative trapezoidal rule,
O(dsigma^2) (used only by the advected frame). :class:`LayerWeights` holds these weights.

The kernels w_J and w_v come from theory (:func:`theory.layer_flux.layer_flux`), once per
process. :class:`DepthOptions` holds the model's own choices: the resolution nz, the frame in
which rho follows a changing depth and the free-surface condition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

Array = np.ndarray

#: How rho follows a changing depth h(x, t), the frame.
#:
#: * ``"layer"``: rho(x, sigma, t) at fixed sigma (stretched with the layer), as the ansatz
#:   rho = 1 - A(t) cos(pi z/2h) of Eq. 11 implies -- the primary choice;
#: * ``"bed"``: rho at fixed height above the bed (material enters and leaves at the surface);
#: * ``"material"``: rho carried by the grains, advected by the flow (u, w) of Eq. 9 and
#:   continuity (Eq. 4 itself has no advection).
FRAMES = ("layer", "bed", "material")
#: The free-surface condition -- ``"flat"``, rho_z = 0 (the paper's chute BC, the A-h
#: derivation's), or ``"normal"``, rho_n = 0 on the tilted surface z = h(x).
SURFACES = ("flat", "normal")
NZ_MIN = 4


@dataclass(frozen=True)
class DepthOptions:
    """The depth-resolved model's own choices; the primary ones are the defaults.

    Attributes:
        nz: the number of sigma intervals (even, at least ``NZ_MIN``: Simpson's rule).
        frame: how rho follows a changing depth, one of ``FRAMES``: ``"layer"`` (fixed sigma,
            primary), ``"bed"`` (fixed height above the bed) or ``"material"`` (advected by
            the flow of Eq. 9).
        surface: the free-surface condition, one of ``SURFACES``: ``"flat"`` (rho_z = 0,
            primary) or ``"normal"`` (rho_n = 0 on the tilted surface).
    """

    nz: int = 16
    frame: str = "layer"
    surface: str = "flat"

    def __post_init__(self) -> None:
        if isinstance(self.nz, bool) or int(self.nz) != self.nz or self.nz < NZ_MIN \
                or self.nz % 2:
            raise ValueError(f"nz = {self.nz!r}: the depth needs an even number of intervals "
                             f">= {NZ_MIN} (Simpson's rule); valid: nz = 4, 6, 8, ...")
        if self.frame not in FRAMES:
            raise ValueError(f"frame = {self.frame!r}; valid: one of {FRAMES}")
        if self.surface not in SURFACES:
            raise ValueError(f"surface = {self.surface!r}; valid: one of {SURFACES}")

    def as_dict(self) -> dict:
        """The options as a plain dict.

        Returns:
            {"nz": ..., "frame": ..., "surface": ...}.
        """
        return {"nz": int(self.nz), "frame": self.frame, "surface": self.surface}


def sigma_nodes(nz: int) -> Array:
    """The sigma nodes j/nz, j = 0 .. nz.

    Args:
        nz: the number of intervals.

    Returns:
        The nz + 1 nodes.
    """
    return np.linspace(0.0, 1.0, nz + 1)


def simpson_weights(nz: int) -> Array:
    """Simpson's rule on equal intervals of [0, 1].

    Args:
        nz: the number of intervals (even).

    Returns:
        The nz + 1 weights.
    """
    w = np.ones(nz + 1)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return w / (3.0 * nz)


@lru_cache(maxsize=1)
def kernels_from_theory():
    """The flux and velocity kernels from :func:`theory.layer_flux.layer_flux`.

    Returns:
        (w_J, w_v) as numpy functions of sigma.
    """
    import sympy as sp

    from theory.layer_flux import layer_flux, sigma

    lf = layer_flux()
    return (sp.lambdify(sigma, lf.flux_weight, "numpy"),
            sp.lambdify(sigma, lf.velocity_weight, "numpy"))


@dataclass(frozen=True)
class LayerWeights:
    """Quadrature weights on the sigma nodes.

    Attributes:
        sigma: the nodes.
        amp: the amplitude's weights, ``A = amp . (1 - rho)``.
        flux: the flux moment's weights, ``m = flux . (1 - rho)``.
        vel: the velocity's weights, ``v_j / (alpha h^2) = sum_k vel[j, k] (1 - rho_k)``.
    """

    sigma: Array
    amp: Array
    flux: Array
    vel: Array


@lru_cache(maxsize=16)
def layer_weights(nz: int) -> LayerWeights:
    """The quadrature weights for nz intervals (cached, read-only arrays).

    Args:
        nz: the number of intervals (even, at least ``NZ_MIN``).

    Returns:
        The :class:`LayerWeights`.
    """
    DepthOptions(nz=nz)  # validates
    s = sigma_nodes(nz)
    simp = simpson_weights(nz)
    w_J, w_v = kernels_from_theory()
    wv = np.asarray(w_v(s), dtype=float) * np.ones_like(s)
    ds = 1.0 / nz
    vel = np.zeros((nz + 1, nz + 1))
    for j in range(1, nz + 1):  # cumulative trapezoid from the bed to sigma_j
        vel[j, :j + 1] = wv[:j + 1] * ds
        vel[j, 0] *= 0.5
        vel[j, j] *= 0.5
    amp = simp * 2.0 * np.sin(0.5 * math.pi * s)
    flux = simp * np.asarray(w_J(s), dtype=float)
    for a in (s, amp, flux, vel):
        a.setflags(write=False)
    return LayerWeights(s, amp, flux, vel)


def one_mode(A: Array | float, nz: int) -> Array:
    """The one-mode profile rho = 1 - A sin(pi sigma/2) (Eq. 11 in sigma) on the nodes.

    Args:
        A: the amplitude, a number or an array (nx,).
        nz: the number of intervals.

    Returns:
        rho, of shape (nz + 1,) or (nx, nz + 1).
    """
    s = sigma_nodes(nz)
    return 1.0 - np.multiply.outer(np.asarray(A, dtype=float), np.sin(0.5 * math.pi * s))


def projected_amplitude(rho: Array, nz: int) -> Array:
    """The projected amplitude ``A(x) = 2 int (1 - rho) sin(pi sigma/2) d sigma`` (Simpson).

    Args:
        rho: of shape (..., nz + 1).
        nz: the number of intervals.

    Returns:
        A, of shape (...).
    """
    return (1.0 - rho) @ layer_weights(nz).amp


def flux_moment(rho: Array, nz: int) -> Array:
    """The flux moment ``m(x) = int w_J (1 - rho) d sigma``, so that J = alpha h^3 m.

    Args:
        rho: of shape (..., nz + 1).
        nz: the number of intervals.

    Returns:
        m, of shape (...).
    """
    return (1.0 - rho) @ layer_weights(nz).flux


__all__ = ["FRAMES", "NZ_MIN", "SURFACES", "DepthOptions", "LayerWeights", "flux_moment",
           "kernels_from_theory", "layer_weights", "one_mode", "projected_amplitude",
           "sigma_nodes", "simpson_weights"]
