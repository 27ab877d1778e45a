"""Parameters of the A-h avalanche model, Eqs. 12-13 of Aranson & Tsimring (2001).

:class:`AvalancheParams`: the physical constants (alpha, beta, delta0, the layer depth h0),
the grid, the boundary condition and the :class:`TriggerSpec`, checked against the model's
range (a :class:`BistabilityWarning` when h0 lies outside the bistable band); the paper's
points A and B (:data:`POINTS`). :class:`State`: the fields (t, A, h) the simulator advances.
:class:`Eq12Coefficients`: the coefficients of Eq. 12 as floats, derived once from theory
(:func:`eq12_coefficients`). :class:`KernelConstants` (and ``LengthSlopeConstants``, its twin
for a slope taken over a length): the constants the kernels read (:func:`kernel_constants`).

Importing this module loads numpy only; theory (sympy) is imported on the first call that
needs it (:func:`eq12_coefficients`, :func:`bistable_band`), and its results are kept on disk.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import warnings
from dataclasses import asdict, dataclass, field, fields
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from numerics.support import atomic_write_json, source_digest

__all__ = ["BOUNDARIES", "GRID_MIN", "POINTS", "AvalancheParams", "BistabilityWarning",
           "Eq12Coefficients", "KernelConstants", "LengthSlopeConstants", "State",
           "TriggerSpec", "b_of", "bistable_band", "derive_eq12_coefficients",
           "eq12_cache_path", "eq12_coefficients", "front_length", "kernel_constants",
           "lambda_of", "theory_cache_path"]

BOUNDARIES = ("inflow-outflow", "periodic")
#: The paper's points, the one home of their values -- A of Fig. 3 (``Fig4`` in the paper's
#: source; a triangular avalanche, downhill only) and B of Fig. 4 (``Fig5``; an uphill
#: avalanche). Read-only; as parameters :meth:`AvalancheParams.at_point`.
POINTS = MappingProxyType({
    "A": MappingProxyType({"alpha": 0.15, "beta": 0.25, "delta0": 1.2, "h0": 3.0}),
    "B": MappingProxyType({"alpha": 0.05, "beta": 0.25, "delta0": 1.07, "h0": 5.5}),
})
#: cells per direction, at least -- the widest stencil, the flux difference of a cell with
#: MUSCL face depths, reads the 4 cells i-2 .. i+1 along x (the 5-point Laplacian 3 along
#: each direction), so on fewer cells a periodic stencil would read one cell twice. The
#: same minimum in y keeps one rule (3 would do there); grids this small serve to compile
#: the kernels (verification/studies/convergence.py warms up on 8 x 4). One exception: ny = 1,
#: a problem uniform in y (periodic in y, the row is its own neighbour, so the y differences
#: vanish exactly): the 1D avalanche (verification.studies.line1d), bitwise the row of a
#: GRID_MIN-row run at half its cost.
GRID_MIN = 4


class BistabilityWarning(UserWarning):
    """h0 lies outside the bistable band h_s(delta0) < h0 < h_c(delta0)."""


@lru_cache(maxsize=64)
def bistable_band(delta0: float) -> tuple[float, float]:
    """The bistable band (h_s, h_c) at ``delta0``: Eq. 8 existence limit, Eq. 7 neutral curve.

    Kept on disk per value of delta0 and version of theory (:func:`theory_cache_path`): a
    process reads them instead of re-running theory's sympy derivations.

    Args:
        delta0: the slope parameter.

    Returns:
        (h_s, h_c) as floats.
    """
    path = theory_cache_path("band")
    key = float(delta0).hex()
    stored = _read_json(path)
    if isinstance(stored.get(key), list) and len(stored[key]) == 2:
        return float(stored[key][0]), float(stored[key][1])
    import theory

    ex = theory.existence_limit(delta0)
    band = float(ex.h_s), float(ex.h_c)
    with contextlib.suppress(OSError):  # merged with what other processes wrote meanwhile
        atomic_write_json(path, {**_read_json(path), key: list(band)})
    return band


def theory_cache_path(kind: str) -> Path:
    """Where a result derived from theory is kept.

    Args:
        kind: the result's name, the file's prefix.

    Returns:
        ``<project>/.cache/<kind>-<digest>.json``, the digest of every source file of
        theory/, of this module and of sympy's version: a change of any of them derives
        again.
    """
    from importlib import metadata

    root = Path(__file__).resolve().parents[2]
    files = sorted((root / "theory").rglob("*.py")) + [Path(__file__).resolve()]
    key = source_digest(root, files, metadata.version("sympy"))
    return root / ".cache" / f"{kind}-{key}.json"


def _read_json(path: Path) -> dict:
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return d if isinstance(d, dict) else {}


@dataclass(frozen=True)
class TriggerSpec:
    """Localized trigger: ``A += a0 exp(-((x - x0)^2 + (y - y0)^2) / width^2)``, h untouched.

    Only A is perturbed, so the mass of h is the undisturbed h0 Lx Ly. The defaults (centre
    (Lx/4, Ly/2) as in the paper, a supercritical nucleus) are explained on the
    documentation's page of the A-h simulator.

    Attributes:
        a0: the amplitude, >= 0.
        width: the Gaussian width, > 0.
        x0_frac: the centre's x as a fraction of Lx.
        y0_frac: the centre's y as a fraction of Ly (unused for a stripe).
        stripe: a trigger localized in x only, ``a0 exp(-(x - x0)^2 / width^2)`` uniform in
            y: with y periodic the fields stay uniform in y, Eqs. 12-13 in one dimension.
    """

    a0: float = 1.0
    width: float = 5.0
    x0_frac: float = 0.25
    y0_frac: float = 0.5
    stripe: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.stripe, (bool, np.bool_)):
            raise ValueError(f"TriggerSpec.stripe must be a bool, got {self.stripe!r}")
        object.__setattr__(self, "stripe", bool(self.stripe))  # JSON-ready
        for name in ("a0", "width", "x0_frac", "y0_frac"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"TriggerSpec.{name} must be finite, got {v}")
        if self.a0 < 0 or self.width <= 0:
            raise ValueError(f"TriggerSpec needs a0 >= 0 and width > 0, got {self.a0}, "
                             f"{self.width}")
        if not (0 <= self.x0_frac <= 1 and 0 <= self.y0_frac <= 1):
            raise ValueError("TriggerSpec x0_frac, y0_frac must lie in [0, 1]")


@dataclass(frozen=True)
class AvalancheParams:
    """Parameters of Eqs. 12-13 and the grid; the paper's points A and B by classmethod.

    The model's range, checked here for every caller (ValueError otherwise, saying what is
    wrong and what is valid): finite numbers, h0 > 0, alpha >= 0, beta >= 0,
    ``delta0 < b_root = 2`` (b(delta) of Eq. 12 > 0), Lx, Ly > 0, a_cap > 0, integer
    ``nx >= GRID_MIN``, ``ny >= GRID_MIN`` or ny = 1 (uniform in y), bc one of
    ``BOUNDARIES``, ``0 <= slope_length <= Lx / 2``.

    Attributes:
        alpha: the flux coefficient of Eq. 13.
        beta: the slope coupling of delta = delta0 - beta h_x.
        delta0: the slope parameter of the undisturbed layer.
        h0: the depth of the static layer.
        Lx: the domain's length in x (downhill).
        Ly: the domain's width in y.
        nx: cells in x.
        ny: cells in y.
        trigger: the :class:`TriggerSpec`.
        bc: the boundary in x, "inflow-outflow" or "periodic".
        a_cap: A above it is a blow-up (the step is rejected).
        slope_length: the length ell over which h_x in delta is taken; 0 (or any
            ``ell <= 2 dx``) is the paper's local central difference.
        check_band: warn (:class:`BistabilityWarning`) if h0 lies outside
            ``h_s(delta0) < h0 < h_c(delta0)``.
    """

    alpha: float
    beta: float
    delta0: float
    h0: float
    Lx: float = 400.0
    Ly: float = 200.0
    nx: int = 1200
    ny: int = 600
    trigger: TriggerSpec = field(default_factory=TriggerSpec)
    bc: str = "inflow-outflow"
    a_cap: float = 1e6
    #: the length over which the surface slope of delta = delta0 - beta h_x is taken, h_x =
    #: (h(x + ell/2) - h(x - ell/2)) / ell (numerics.avalanche.kernels._sides): 0, or any
    #: ell <= 2 dx, is the paper's local slope (the central difference); ell > 0 fixed as dx
    #: -> 0 bounds the slope a shock of h can give (verification.studies.resolution)
    slope_length: float = 0.0
    check_band: bool = True

    def __post_init__(self) -> None:
        self._check_range()
        if self.check_band:
            self._warn_outside_band()

    def _check_range(self) -> None:
        """Raise ValueError where a parameter lies outside the model's range (class doc)."""
        for name in ("alpha", "beta", "delta0", "h0", "Lx", "Ly", "a_cap", "nx", "ny",
                     "slope_length"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"{name} = {v!r} is not a finite number")
        if self.h0 <= 0:
            raise ValueError(f"h0 = {self.h0}: the layer depth must be positive; valid: h0 > 0")
        if self.alpha < 0:
            raise ValueError(f"alpha = {self.alpha} < 0 would make the flux J = alpha h^3 A of "
                             "Eq. 13 run uphill; valid: alpha >= 0")
        if self.beta < 0:
            raise ValueError(f"beta = {self.beta} < 0: outside the model's range (the local "
                             "slope delta = delta0 - beta h_x of Eqs. 12-13 has beta >= 0); "
                             "valid: beta >= 0")
        if self.Lx <= 0 or self.Ly <= 0:
            raise ValueError(f"domain Lx = {self.Lx}, Ly = {self.Ly}: the lengths must be "
                             "positive; valid: Lx > 0 and Ly > 0")
        if int(self.nx) != self.nx or int(self.ny) != self.ny:
            raise ValueError(f"grid nx = {self.nx}, ny = {self.ny}: cell counts must be "
                             "integers")
        if self.nx < GRID_MIN or (self.ny < GRID_MIN and self.ny != 1):
            raise ValueError(f"grid nx = {self.nx}, ny = {self.ny} is too small for the "
                             f"stencils; valid: nx >= {GRID_MIN} and ny >= {GRID_MIN}, or "
                             "ny = 1 for a problem uniform in y")
        if not 0 <= self.slope_length <= 0.5 * self.Lx:
            raise ValueError(f"slope_length = {self.slope_length}: the slope is taken over a "
                             "length in the domain; valid: 0 <= slope_length <= Lx / 2 "
                             f"= {0.5 * self.Lx:g} (0: the paper's local slope)")
        if self.a_cap <= 0:
            raise ValueError(f"a_cap = {self.a_cap}: the blow-up bound of A must be positive; "
                             "valid: a_cap > 0")
        if self.bc not in BOUNDARIES:
            raise ValueError(f"bc = {self.bc!r} is not a boundary condition; valid: one of "
                             f"{BOUNDARIES}")
        b_root = eq12_coefficients().b_root
        if self.delta0 >= b_root:
            raise ValueError(f"delta0 = {self.delta0} >= {b_root:g} makes the quadratic "
                             f"coefficient b(delta) = {eq12_coefficients().b_slope:.4g} "
                             f"({b_root:g} - delta) of Eq. 12 <= 0: outside the amplitude "
                             f"model's range; valid: delta0 < {b_root:g}")

    def _warn_outside_band(self) -> None:
        h_s, h_c = bistable_band(float(self.delta0))
        if not (h_s < self.h0 < h_c):
            warnings.warn(f"h0 = {self.h0} is outside the bistable band h_s = {h_s:.4g} < h0 < "
                          f"h_c = {h_c:.4g} at delta0 = {self.delta0}: no triangular "
                          "avalanche expected (below h_s nothing flows, above h_c the static "
                          "layer is linearly unstable)", BistabilityWarning, stacklevel=3)

    @property
    def dx(self) -> float:
        """The cell width in x, Lx / nx."""
        return self.Lx / self.nx

    @property
    def dy(self) -> float:
        """The cell width in y, Ly / ny."""
        return self.Ly / self.ny

    def x(self) -> np.ndarray:
        """Cell centres in x (downhill).

        Returns:
            The (nx,) array ``(i + 1/2) dx``.
        """
        return (np.arange(self.nx) + 0.5) * self.dx

    def y(self) -> np.ndarray:
        """Cell centres in y.

        Returns:
            The (ny,) array ``(j + 1/2) dy``.
        """
        return (np.arange(self.ny) + 0.5) * self.dy

    @classmethod
    def at_point(cls, name: str, **kw) -> AvalancheParams:
        """The paper's point ``name`` (:data:`POINTS`).

        Args:
            name: "A" or "B".
            **kw: fields to override (alpha, beta, delta0, h0 included).

        Returns:
            The parameters.
        """
        if name not in POINTS:
            raise ValueError(f"unknown point {name!r}; the paper's points are {sorted(POINTS)}")
        return cls(**{**POINTS[name], **kw})

    @classmethod
    def point_A(cls, **kw) -> AvalancheParams:
        """Point A, Fig. 3 of the paper (triangular avalanche).

        Args:
            **kw: fields to override.

        Returns:
            The parameters.
        """
        return cls.at_point("A", **kw)

    @classmethod
    def point_B(cls, **kw) -> AvalancheParams:
        """Point B, Fig. 4 of the paper (uphill avalanche).

        Args:
            **kw: fields to override.

        Returns:
            The parameters.
        """
        return cls.at_point("B", **kw)

    def as_dict(self) -> dict:
        """JSON-ready parameters.

        Returns:
            A dict with the trigger nested; ``stripe`` and ``slope_length`` only where set,
            so that the records of other runs stay as they were.
        """
        d = {k: getattr(self, k) for k in ("alpha", "beta", "delta0", "h0", "Lx", "Ly", "nx",
                                             "ny", "bc", "a_cap")}
        d["trigger"] = {k: getattr(self.trigger, k) for k in ("a0", "width", "x0_frac",
                                                              "y0_frac")}
        if self.trigger.stripe:  # only then: records of localized triggers stay as before
            d["trigger"]["stripe"] = True
        if self.slope_length:  # likewise: records of the paper's local slope stay as before
            d["slope_length"] = self.slope_length
        return d


@dataclass(frozen=True)
class State:
    """The fields of Eqs. 12-13 at one time.

    Attributes:
        t: the time.
        A: the flow amplitude, float64 (ny, nx) (y rows, x columns).
        h: the layer depth, likewise.
    """

    t: float
    A: np.ndarray
    h: np.ndarray



# ---------------------------------------------------------------------- Eq. (12) coefficients


@dataclass(frozen=True)
class Eq12Coefficients:
    """The coefficients of Eq. 12 as floats, derived from theory by :func:`eq12_coefficients`.

    The equation is ``A_t = lambda(h, delta) A + diffusion lap A + b(delta) A^2 - cubic A^3``
    with ``lambda = delta - 1 - kappa / h^2`` and ``b = b_slope (b_root - delta)``. The
    methods evaluate them in the kernels' order of operations (floats or numpy arrays).

    Attributes:
        kappa: pi^2/4.
        b_slope: 8/(3 pi).
        b_root: 2.
        cubic: 3/4.
        diffusion: 1.
    """

    kappa: float
    b_slope: float
    b_root: float
    cubic: float
    diffusion: float

    def lambda_(self, h, delta):
        """Linear growth rate ``lambda(h, delta) = delta - 1 - kappa / h^2``.

        Args:
            h: the layer depth.
            delta: the local slope parameter.

        Returns:
            lambda, of the type of the arguments.
        """
        return delta - 1.0 - self.kappa / (h * h)

    def quadratic(self, delta):
        """Quadratic coefficient ``b(delta) = b_slope (b_root - delta)``.

        Args:
            delta: the local slope parameter.

        Returns:
            b, > 0 for ``delta < b_root``.
        """
        return self.b_slope * (self.b_root - delta)

    def depth_for_rate(self, delta: float, lam: float) -> float:
        """The depth h with ``lambda(h, delta) = lam``.

        Args:
            delta: the local slope parameter.
            lam: the growth rate, below delta - 1.

        Returns:
            ``sqrt(kappa / (delta - 1 - lam))``.

        Raises:
            ValueError: no depth has that rate.
        """
        q = delta - 1.0 - lam
        if not q > 0:
            raise ValueError(f"no depth has lambda = {lam} at delta = {delta} "
                             f"(needs lambda < delta - 1 = {delta - 1.0})")
        return math.sqrt(self.kappa / q)


def eq12_cache_path() -> Path:
    """Where the derived Eq. 12 coefficients are kept.

    Returns:
        The path (:func:`theory_cache_path`).
    """
    return theory_cache_path("eq12")


@lru_cache(maxsize=1)
def eq12_coefficients() -> Eq12Coefficients:
    """The coefficients of Eq. 12, derived once per version of the derivation.

    A process reads them from :func:`eq12_cache_path` (written atomically after a
    derivation) or derives them (:func:`derive_eq12_coefficients`) and stores them.

    Returns:
        The :class:`Eq12Coefficients`.
    """
    path = eq12_cache_path()
    d = _read_json(path)
    with contextlib.suppress(KeyError, TypeError, ValueError):
        return Eq12Coefficients(*(float(d[f.name]) for f in fields(Eq12Coefficients)))
    co = derive_eq12_coefficients()
    with contextlib.suppress(OSError):  # a read-only installation derives every time
        atomic_write_json(path, {**asdict(co), "derived_by": "theory.amplitude_coefficients"})
    return co


def derive_eq12_coefficients() -> Eq12Coefficients:
    """The coefficients of Eq. 12 from :func:`theory.amplitude_coefficients` (sympy).

    Returns:
        The :class:`Eq12Coefficients`.

    Raises:
        RuntimeError: theory's expressions do not have the form the kernels are written for:
            ``lambda = delta - 1 - kappa / h^2`` with a constant kappa > 0, b linear in
            delta and decreasing, a constant cubic > 0, unit diffusion.
    """
    import sympy as sp

    import theory
    from theory.symbols import delta, h

    co = theory.amplitude_coefficients()
    kappa = sp.simplify((delta - 1 - co.lambda_) * h**2)
    if kappa.free_symbols or not kappa.is_positive or sp.simplify(
            co.lambda_ - (delta - 1 - kappa / h**2)) != 0:
        raise RuntimeError(f"theory's lambda(h) = {co.lambda_} is not delta - 1 - kappa/h^2 "
                           "with a constant kappa > 0, the form the kernels evaluate")
    b = sp.expand(co.quadratic)
    b_slope = -sp.diff(b, delta)
    if b_slope.free_symbols or not b_slope.is_positive:
        raise RuntimeError(f"theory's b(delta) = {co.quadratic} is not b_slope (b_root - delta) "
                           "with a constant b_slope > 0, the form the kernels evaluate")
    b_root = sp.simplify(b.subs(delta, 0) / b_slope)
    if b_root.free_symbols or sp.simplify(b - b_slope * (b_root - delta)) != 0:
        raise RuntimeError(f"theory's b(delta) = {co.quadratic} is not linear in delta")
    cubic, diffusion = sp.nsimplify(co.cubic), sp.nsimplify(co.diffusion)
    if cubic.free_symbols or not cubic.is_positive:
        raise RuntimeError(f"theory's cubic coefficient {co.cubic} is not a constant > 0")
    if diffusion != 1:
        raise RuntimeError(f"theory's diffusion coefficient {co.diffusion} is not 1, the "
                           "kernels' Laplacian")
    return Eq12Coefficients(float(kappa), float(b_slope), float(b_root), float(cubic),
                            float(diffusion))


def lambda_of(h: np.ndarray | float, delta: np.ndarray | float) -> np.ndarray | float:
    """The growth rate ``lambda(h) = delta - 1 - pi^2 / (4 h^2)`` of Eq. 12 (numpy).

    Args:
        h: the layer depth.
        delta: the local slope parameter.

    Returns:
        lambda, with the coefficients of :func:`eq12_coefficients`.
    """
    hh = np.asarray(h, dtype=float)
    return eq12_coefficients().lambda_(hh, np.asarray(delta, dtype=float))


def b_of(delta: np.ndarray | float) -> np.ndarray | float:
    """The quadratic coefficient ``b(delta) = 8 (2 - delta) / (3 pi)`` of Eq. 12 (numpy).

    Args:
        delta: the local slope parameter.

    Returns:
        b, with the coefficients of :func:`eq12_coefficients`.
    """
    return eq12_coefficients().quadratic(np.asarray(delta, dtype=float))


def front_length(delta: float, h: float) -> float:
    """The narrowest length of an amplitude front of Eq. 12 at depth h.

    ``ell = 1/sqrt(r)``, r the fastest linear decay rate of A about the uniform states: A = 0
    (rate lambda) and the flowing ``A_f = (b + sqrt(b^2 + 4 c lambda)) / (2 c)`` (rate
    ``lambda + 2 b A_f - 3 c A_f^2``).

    Args:
        delta: the slope parameter.
        h: the layer depth.

    Returns:
        ell, inf where both rates vanish.
    """
    co = eq12_coefficients()
    lam, b, c = co.lambda_(h, delta), co.quadratic(delta), co.cubic
    rates = [abs(lam)]
    disc = b * b + 4.0 * c * lam
    if disc >= 0:
        af = (b + math.sqrt(disc)) / (2.0 * c)
        rates.append(abs(lam + 2.0 * b * af - 3.0 * c * af * af))
    r = max(rates)
    return math.inf if r == 0 else 1.0 / math.sqrt(r)


# ---------------------------------------------------------------------- kernel constants


class KernelConstants(NamedTuple):
    """Everything the kernels read besides the fields and dt, as one record.

    A NamedTuple of floats and bools, which numba passes by value, so that no call can put a
    constant in the wrong place. Built by :func:`kernel_constants`.

    Attributes:
        dx: cell width in x (the kernels form dt / dx).
        idx2: 1 / dx^2 (Laplacian).
        idy2: 1 / dy^2.
        inv2dx: 1 / (2 dx).
        slope_k: h_x in delta over ``slope_length``: ell / 2 = (slope_k + slope_f) dx;
            0 for the central difference (ell <= 2 dx).
        slope_f: the fraction of a cell in ell / 2.
        slope_scale: h_x = (difference) slope_scale: 1 / (2 dx), or 1 / ell.
        diffusion_rate: 2 / dx^2 + 2 / dy^2, the floor of the step-limit rate.
        alpha: Eq. 13.
        beta: delta = delta0 - beta h_x.
        delta0: the slope parameter.
        h_layer: depth of the static layer upstream (inflow ghost cells), params.h0.
        kappa: lambda = delta - 1 - kappa / h^2 (Eq. 12).
        b_slope: b = b_slope (b_root - delta).
        b_root: the root of b.
        cubic: the coefficient of - A^3.
        a_cap: A above it is a blow-up (the step is rejected).
        periodic: x periodic (else inflow-outflow).
        muscl: MUSCL-minmod face depths (else first-order upwind).
        explicit: forward Euler in the linear term (else Lawson, exact).
    """

    dx: float              # cell width in x (the kernels form dt / dx)
    idx2: float            # 1 / dx^2 (Laplacian)
    idy2: float            # 1 / dy^2
    inv2dx: float          # 1 / (2 dx)
    slope_k: int           # h_x in delta over slope_length: ell / 2 = (slope_k + slope_f) dx,
    slope_f: float         # slope_k = 0 for the central difference (ell <= 2 dx)
    slope_scale: float     # h_x = (difference) slope_scale: 1 / (2 dx), or 1 / ell
    diffusion_rate: float  # 2 / dx^2 + 2 / dy^2: the floor of the step-limit rate
    alpha: float           # Eq. (13)
    beta: float            # delta = delta0 - beta h_x
    delta0: float
    h_layer: float         # depth of the static layer upstream (inflow ghost cells), params.h0
    kappa: float           # Eq. (12), eq12_coefficients(): lambda = delta - 1 - kappa / h^2
    b_slope: float         # b = b_slope (b_root - delta)
    b_root: float
    cubic: float           # - cubic A^3
    a_cap: float           # A above it is a blow-up (the step is rejected)
    periodic: bool         # x periodic (else inflow-outflow)
    muscl: bool            # MUSCL-minmod face depths (else first-order upwind)
    explicit: bool         # forward Euler in the linear term (else Lawson, exact)


#: the fields of :class:`KernelConstants` for a slope over params.slope_length > 2 dx -- a type of
#: its own, so that the kernels compile a specialization for it and keep the local slope's code
#: as it is (numerics.avalanche.kernels._local)
LengthSlopeConstants = NamedTuple("LengthSlopeConstants",
                                  list(KernelConstants.__annotations__.items()))


def kernel_constants(params: AvalancheParams, *, muscl: bool,
                     explicit: bool) -> KernelConstants | LengthSlopeConstants:
    """The kernels' constants for ``params`` and a scheme's switches.

    Args:
        params: the parameters and grid.
        muscl: MUSCL-minmod face depths (the second-order schemes).
        explicit: the linear term explicit (scheme "euler").

    Returns:
        A :class:`KernelConstants` with the coefficients of :func:`eq12_coefficients`, or a
        ``LengthSlopeConstants`` for a slope over ``slope_length > 2 dx``.
    """
    co = eq12_coefficients()
    dx, dy = float(params.dx), float(params.dy)
    ell = float(params.slope_length)
    if ell <= 2.0 * dx:  # the central difference: what linear interpolation gives there too
        k, f, scale = 0, 0.0, 0.5 / dx
    else:
        half = 0.5 * ell / dx
        k = int(math.floor(half))
        k, f, scale = k, half - k, 1.0 / ell
    cls = KernelConstants if k == 0 else LengthSlopeConstants
    return cls(
        dx=dx, idx2=1.0 / (dx * dx), idy2=1.0 / (dy * dy), inv2dx=0.5 / dx,
        slope_k=k, slope_f=f, slope_scale=scale,
        diffusion_rate=2.0 / (dx * dx) + 2.0 / (dy * dy), alpha=float(params.alpha),
        beta=float(params.beta), delta0=float(params.delta0), h_layer=float(params.h0),
        kappa=co.kappa, b_slope=co.b_slope, b_root=co.b_root, cubic=co.cubic,
        a_cap=float(params.a_cap), periodic=params.bc == "periodic", muscl=bool(muscl),
        explicit=bool(explicit))
