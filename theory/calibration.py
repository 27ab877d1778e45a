"""The map between the model and the laboratory, and its calibration to a measured h_stop law.

The map uses the paper's own definitions: ``delta = (phi - phi_0)/(phi_1 - phi_0)`` with
``phi = tan(theta)`` (Eq. 4), lengths in the unit ell of Eq. 4 (in grain diameters d),
velocities in ``U = g sin(theta) ell^2 / eta`` (Eq. 9), and the A-h parameters beta and
alpha of Eq. 13. Then ``h_stop(theta) = ell d h_s(delta)`` (Eq. 8: below h_s only rest) and
``h_start(theta) = ell d h_c(delta)`` (Eq. 7: above h_c rest is unstable).

Classes: :class:`Material` (a calibrated mapping, forward and inverse, in physical units),
:class:`Calibration` (what :func:`fit_hstop` returns), :class:`ShapeAsymptotics` (what
:func:`shape_asymptotics` derives). Functions: :func:`fit_hstop`, :func:`fit_eta`,
:func:`shape_asymptotics`, :func:`hs_fast`, :func:`parse_length`. The map, the fit and its
error model are described in the how-to page on the methods of :mod:`theory`.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["Material", "Calibration", "ShapeAsymptotics", "fit_hstop", "fit_eta",
           "shape_asymptotics", "hs_fast", "parse_length", "G", "FIT_POINTS", "LAW_SCATTER",
           "ALPHA_0"]

G = 9.81  # m / s^2
#: a law stands for its data "to a few per cent" (the data file) -- the relative scatter taken
#: for each point of the fit, and for the residual criteria of the claims
LAW_SCATTER = 0.05
#: the fit samples a law at this many angles, evenly in log h_stop over its range -- about the
#: number of measured angles behind such a law (the points themselves are not available); the
#: standard errors scale as 1/sqrt(FIT_POINTS)
FIT_POINTS = 12
#: Eq. (13)'s alpha for g sin(theta)/eta = 1 -- alpha = ALPHA_0 U tau / ell
ALPHA_0 = 2 * (math.pi**2 - 8) / math.pi**3
_FORMAT = "avalanches-material/1"


# --------------------------------------------------------------------------- fast h_s
#: the spline's range in u = log(delta - 1/2) -- up to delta = 2, where the minimum of Eq. (8)
#: reaches the end point rho_0 -> 1 (theory.asymptotics.supercritical_delta) and h_s = h_c
#: from there on (hs-large-delta); h_s has a kink there, so the spline ends on it
_U_RANGE = (math.log(1e-9), math.log(1.5))
_N_TABLE = 201


@lru_cache(maxsize=1)
def _hs_table():
    from scipy.interpolate import CubicSpline

    from .stationary import existence_limit

    u = np.linspace(*_U_RANGE, _N_TABLE)
    hs = np.array([float(existence_limit(0.5 + math.exp(x)).h_s) for x in u])
    return CubicSpline(u, hs)


def hs_fast(delta_):
    """Fast h_s(delta) of Eq. 8, float or array, for ``delta >= 1/2 + 1e-9``.

    For delta < 2 a cubic spline in ``log(delta - 1/2)`` through the float path of
    :func:`theory.existence_limit` (its interpolation error is measured in the tests); for
    delta >= 2 the h_c of Eq. 7, which h_s equals there.

    Args:
        delta_: delta, a float or an array.

    Returns:
        h_s as a float (scalar delta) or an array.

    Raises:
        ValueError: for a delta below ``1/2 + 1e-9`` (no flow exists for delta <= 1/2).
    """
    from .chute_stability import neutral_curve

    d = np.asarray(delta_, dtype=float)
    lo = 0.5 + math.exp(_U_RANGE[0])
    if np.any(~(d >= lo)):
        raise ValueError(f"hs_fast needs delta >= {lo:.9g} (no flow exists for delta <= 1/2), "
                         f"got {delta_!r}")
    low = d < 2.0
    out = np.where(low, _hs_table()(np.log(np.where(low, d, 1.0) - 0.5)),
                   neutral_curve(np.where(low, 2.0, d)))
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------- the map
@dataclass(frozen=True)
class Material:
    """A calibrated mapping between the model and one material.

    Attributes:
        name: the material's name (the law id for a fit).
        d: the grain diameter (m).
        phi0: the friction coefficient phi_0 of the delta of Eq. 4.
        phi1: the friction coefficient phi_1 of the delta of Eq. 4.
        ell: the length unit in grain diameters.
        eta: the viscosity of Eq. 9 (m^2/s); None until fitted.
        tau: the time unit (s); None unless set.
        cov: the covariance of ``(phi0, phi1, ell)`` from the fit, or None.
        source: where the mapping came from.

    Raises:
        ValueError: unless ``0 <= phi0 < phi1``, ``ell > 0``, ``d > 0`` and eta, tau are
            positive or None.
    """

    name: str
    d: float
    phi0: float
    phi1: float
    ell: float
    eta: float | None = None
    tau: float | None = None
    cov: tuple[tuple[float, ...], ...] | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if not (0 <= self.phi0 < self.phi1):
            raise ValueError(f"need 0 <= phi0 < phi1, got phi0 = {self.phi0}, phi1 = {self.phi1}")
        if not (self.ell > 0 and self.d > 0):
            raise ValueError(f"need ell > 0 and d > 0, got ell = {self.ell}, d = {self.d}")
        for k in ("eta", "tau"):
            v = getattr(self, k)
            if v is not None and not v > 0:
                raise ValueError(f"{k} must be > 0 (or None), got {v}")

    # ---- angles <-> delta
    def delta(self, theta):
        """delta(theta) = (tan theta - phi0)/(phi1 - phi0).

        Args:
            theta: the inclination in degrees (0 < theta < 90), float or array.

        Returns:
            delta, a float or an array.
        """
        th = np.asarray(theta, dtype=float)
        if np.any(~((th > 0) & (th < 90))):
            raise ValueError(f"theta must lie in (0, 90) degrees, got {theta!r}")
        out = (np.tan(np.radians(th)) - self.phi0) / (self.phi1 - self.phi0)
        return float(out) if out.ndim == 0 else out

    def theta(self, delta_):
        """The inverse of :meth:`delta`: ``tan theta = phi0 + delta (phi1 - phi0)``.

        Args:
            delta_: delta, a float or an array, with ``tan theta > 0``.

        Returns:
            theta in degrees, a float or an array.
        """
        t = self.phi0 + np.asarray(delta_, dtype=float) * (self.phi1 - self.phi0)
        if np.any(~(t > 0)):
            raise ValueError(f"delta must exceed {-self.phi0 / (self.phi1 - self.phi0):.4g} "
                             f"(tan theta > 0), got {delta_!r}")
        out = np.degrees(np.arctan(t))
        return float(out) if out.ndim == 0 else out

    @property
    def theta_half(self) -> float:
        """The angle of delta = 1/2, where h_stop diverges (Eq. 8's limit)."""
        return self.theta(0.5)

    @property
    def theta_one(self) -> float:
        """The angle of delta = 1 (tan = phi1), where h_start = ell h_c diverges (Eq. 7)."""
        return self.theta(1.0)

    # ---- lengths
    @property
    def length_unit(self) -> float:
        """ell d in metres."""
        return self.ell * self.d

    def to_model_length(self, h_m):
        """A length in metres in the model's unit ``ell d``.

        Args:
            h_m: the length in metres, float or array.

        Returns:
            The length in model units (a float for a scalar).
        """
        return np.asarray(h_m, dtype=float) / self.length_unit if np.ndim(h_m) else \
            float(h_m) / self.length_unit

    def to_metres(self, h_model):
        """A length in model units in metres.

        Args:
            h_model: the length in model units, float or array.

        Returns:
            The length in metres (a float for a scalar).
        """
        return np.asarray(h_model, dtype=float) * self.length_unit if np.ndim(h_model) else \
            float(h_model) * self.length_unit

    def _flowing_delta(self, theta, what: str, lo: float):
        d = np.asarray(self.delta(theta))
        if np.any(~(d > lo)):
            bad = np.atleast_1d(np.asarray(theta, dtype=float))[np.atleast_1d(~(d > lo))]
            raise ValueError(f"{self.name}: {what} is finite only above theta = "
                             f"{self.theta(lo):.4g} deg (delta > {lo:g}); got theta = "
                             f"{bad.tolist()}")
        return d

    def h_stop(self, theta):
        """``ell d h_s(delta(theta))`` in metres (Eq. 8): a thinner layer cannot flow.

        Args:
            theta: the inclination in degrees, float or array, above the angle of delta = 1/2.

        Returns:
            h_stop in metres (a float for a scalar theta).
        """
        out = self.to_metres(hs_fast(self._flowing_delta(theta, "h_stop", 0.5)))
        return float(out) if np.ndim(out) == 0 else out

    def h_start(self, theta):
        """``ell d h_c(delta(theta))`` in metres (Eq. 7): a thicker layer cannot stay at rest.

        Args:
            theta: the inclination in degrees, float or array, above the angle of delta = 1.

        Returns:
            h_start in metres (a float for a scalar theta).
        """
        from .chute_stability import neutral_curve

        out = self.to_metres(neutral_curve(self._flowing_delta(theta, "h_start", 1.0)))
        return float(out) if np.ndim(out) == 0 else out

    # ---- velocities, the A-h parameters
    def _need(self, k: str) -> float:
        v = getattr(self, k)
        if v is None:
            raise ValueError(f"{self.name}: {k} is not set (eta: `avalanches calibrate "
                             "--eta-at THETA H` or theory.calibration.fit_eta; tau: no steady "
                             "law measures it -- give it, e.g. simulate --tau, or give alpha)")
        return v

    def velocity_unit(self, theta):
        """``U = g sin(theta) (ell d)^2 / eta`` in m/s (Eq. 9).

        Args:
            theta: the inclination in degrees, float or array.

        Returns:
            U (a float for a scalar theta).

        Raises:
            ValueError: if eta is not set.
        """
        th = np.radians(np.asarray(theta, dtype=float))
        out = G * np.sin(th) * self.length_unit**2 / self._need("eta")
        return float(out) if out.ndim == 0 else out

    def mean_velocity(self, h_m: float, theta: float) -> float:
        """The depth-averaged velocity (m/s) of the stationary flow of depth ``h_m`` (Eqs. 9-10).

        Args:
            h_m: the layer depth in metres.
            theta: the inclination in degrees.

        Returns:
            The mean velocity in m/s.
        """
        from .flow_scalings import mean_velocity

        h = self.to_model_length(h_m)
        return float(mean_velocity(h, self.delta(theta))) * self.velocity_unit(theta)

    def froude(self, h_m: float, theta: float) -> float:
        """``Fr = u / sqrt(g h cos theta)`` of the model's stationary flow.

        Args:
            h_m: the layer depth in metres.
            theta: the inclination in degrees.

        Returns:
            The Froude number.
        """
        c = math.cos(math.radians(theta))
        return self.mean_velocity(h_m, theta) / math.sqrt(G * h_m * c)

    @property
    def beta(self) -> float:
        """The slope coupling 1/(phi1 - phi0) (the text after Eq. 13)."""
        return 1.0 / (self.phi1 - self.phi0)

    def alpha(self, theta):
        """The alpha of Eq. 13 in the units ell, tau: ``ALPHA_0 g sin(theta) ell d tau / eta``.

        Args:
            theta: the inclination in degrees.

        Returns:
            alpha (needs eta and tau): a float, or an array for an array of angles.
        """
        return ALPHA_0 * self.velocity_unit(theta) * self._need("tau") / self.length_unit

    def run_parameters(self, theta: float, h_m: float, alpha: float | None = None) -> dict:
        """The A-h parameters (model units) of a layer of depth ``h_m`` at ``theta``.

        Args:
            theta: the inclination in degrees.
            h_m: the layer depth in metres.
            alpha: the alpha of Eq. 13; None to compute it from eta and tau (given, it implies tau).

        Returns:
            A dict with ``delta0``, ``h0``, ``beta``, ``alpha``, ``tau_s`` and ``length_unit_m``.
        """
        d0 = self.delta(theta)
        if alpha is None:
            alpha = self.alpha(theta)
            tau = self._need("tau")
        else:
            tau = alpha * self.length_unit / (ALPHA_0 * self.velocity_unit(theta))
        return {"delta0": d0, "h0": self.to_model_length(h_m), "beta": self.beta,
                "alpha": float(alpha), "tau_s": float(tau), "length_unit_m": self.length_unit}

    def with_(self, **kw) -> Material:
        """A copy with some fields replaced.

        Args:
            **kw: the fields to replace.

        Returns:
            A new :class:`Material`.
        """
        return Material(**{**asdict(self), **kw})

    # ---- JSON
    def to_json(self) -> dict:
        """The material as a JSON-ready dict, tagged with its file format.

        Returns:
            A dict with ``format`` and every field.
        """
        return {"format": _FORMAT, **asdict(self)}

    @classmethod
    def from_json(cls, data: dict) -> Material:
        """The material of a dict written by :meth:`to_json`.

        Args:
            data: the dict.

        Returns:
            A :class:`Material`.

        Raises:
            ValueError: if ``data`` is not in the material file format.
        """
        if data.get("format") != _FORMAT:
            raise ValueError(f"not a material file (format {data.get('format')!r}, expected "
                             f"{_FORMAT!r})")
        kw = {k: v for k, v in data.items() if k != "format"}
        if kw.get("cov") is not None:
            kw["cov"] = tuple(tuple(r) for r in kw["cov"])
        return cls(**kw)

    @classmethod
    def load(cls, path: str | Path) -> Material:
        """Read a material file.

        Args:
            path: the JSON file (as written by ``avalanches calibrate --out FILE``).

        Returns:
            A :class:`Material`.

        Raises:
            ValueError: if the file does not exist or is not a material file.
        """
        p = Path(path)
        if not p.exists():
            raise ValueError(f"material file {p} does not exist (write one with `avalanches "
                             "calibrate --out FILE`)")
        return cls.from_json(json.loads(p.read_text()))

    @property
    def stderr(self) -> dict[str, float] | None:
        """The standard errors of phi0, phi1 and ell from ``cov`` (None without one)."""
        if self.cov is None:
            return None
        return {k: math.sqrt(self.cov[i][i]) for i, k in enumerate(("phi0", "phi1", "ell"))}


# --------------------------------------------------------------------------- the fit
@dataclass(frozen=True)
class Calibration:
    """Result of :func:`fit_hstop` (scipy-style).

    Attributes:
        material: the fitted :class:`Material`.
        law_id: the id of the law fitted.
        theta: the sample angles (degrees).
        log_law: the law's log h_stop (in grain diameters) at those angles.
        log_model: the model's log h_stop there.
        residuals: model - law, in log.
        rms: their root mean square.
        max_abs: their largest modulus.
        stderr: the standard errors of phi0, phi1, ell and of the derived angles and beta.
        success: the optimiser's status.
        message: the optimiser's message.
        n_points: the number of sample angles.
        scatter: the relative scatter assumed for the law.
    """

    material: Material
    law_id: str
    theta: tuple[float, ...]
    log_law: tuple[float, ...]
    log_model: tuple[float, ...]
    residuals: tuple[float, ...]
    rms: float
    max_abs: float
    stderr: dict[str, float]
    success: bool
    message: str
    n_points: int
    scatter: float


def _sample(law, n: int, h_range) -> np.ndarray:
    h = np.geomspace(h_range[0] * law.d, h_range[1] * law.d, n)
    return np.asarray(law.theta_stop(h), dtype=float)


def _unpack(p, t_lo: float):
    """p = (q, log Delta, log ell): the divergence m = (phi0 + phi1)/2 = t_lo - exp(q) stays
    below the lowest sampled tan(theta), so every sampled delta > 1/2."""
    m, span, ell = t_lo - math.exp(p[0]), math.exp(p[1]), math.exp(p[2])
    return m - span / 2, m + span / 2, ell


def fit_hstop(law, n_points: int = FIT_POINTS, h_range: tuple[float, float] | None = None,
              scatter: float = LAW_SCATTER) -> Calibration:
    """Least squares of log h_stop: the model's ``ell d h_s(delta(theta))`` against a law.

    Fitted: phi0, phi1, ell. Standard errors come from the Gauss-Newton covariance
    ``s^2 (J^T J)^-1`` with ``s = max(rms residual, scatter)``.

    Args:
        law: the measured law (a :class:`theory.experiments.Law`).
        n_points: the number of angles, evenly in log h_stop (at least 4).
        h_range: the range of h_stop / d sampled; None for the law's ``H_RANGE``.
        scatter: the relative scatter of the law's data.

    Returns:
        A :class:`Calibration`.

    Raises:
        ValueError: for ``n_points < 4``.
    """
    from scipy.optimize import least_squares

    from .experiments import H_RANGE

    h_range = H_RANGE if h_range is None else h_range
    if n_points < 4:
        raise ValueError(f"n_points must be >= 4 (3 parameters), got {n_points}")
    th = _sample(law, n_points, h_range)
    t = np.tan(np.radians(th))
    y = np.log(np.asarray(law.h_stop(th)) / law.d)  # in grain diameters
    t_lo = float(t.min())

    def model(p):
        phi0, phi1, ell = _unpack(p, t_lo)
        dl = (t - phi0) / (phi1 - phi0)
        return np.log(ell * hs_fast(np.maximum(dl, 0.5 + 1e-9)))

    # start: the divergence a little below the range, Delta from the law's span, ell from
    # the thickest point
    span0 = law.tan2 - law.tan1
    p0 = np.array([math.log(max(t_lo - law.tan1, 1e-4)), math.log(span0), 0.0])
    res = least_squares(lambda p: model(p) - y, p0, method="lm", x_scale="jac")
    r = res.fun
    s = max(math.sqrt(float(np.mean(r**2))), scatter)
    jtj = res.jac.T @ res.jac
    cov_p = s**2 * np.linalg.pinv(jtj)
    # to (phi0, phi1, ell): d(phi0, phi1, ell)/d(q, log Delta, log ell)
    q, lspan, lell = res.x
    eq, span, ell = math.exp(q), math.exp(lspan), math.exp(lell)
    jac_t = np.array([[-eq, -span / 2, 0.0], [-eq, span / 2, 0.0], [0.0, 0.0, ell]])
    cov = jac_t @ cov_p @ jac_t.T
    phi0, phi1, ell = _unpack(res.x, t_lo)
    mat = Material(law.id, law.d, phi0, phi1, ell, cov=tuple(map(tuple, cov.tolist())),
                   source=f"fit_hstop({law.id}, n_points={n_points}, h_range={h_range})")
    se = {k: math.sqrt(cov[i, i]) for i, k in enumerate(("phi0", "phi1", "ell"))}
    se.update(_angle_errors(phi0, phi1, cov))
    ym = model(res.x)
    return Calibration(mat, law.id, tuple(th.tolist()), tuple(y.tolist()), tuple(ym.tolist()),
                       tuple(r.tolist()), math.sqrt(float(np.mean(r**2))),
                       float(np.max(np.abs(r))), se, bool(res.success), str(res.message),
                       n_points, scatter)


def fit_eta(material: Material, law, theta: float, h_over_hstop: float,
            beta: float | None = None) -> Material:
    """``material`` with the eta for which the model's Fr equals the flow rule ``beta h / h_stop``.

    The match is made at one point; Fr is proportional to 1 / eta (Eq. 9), so it is exact.

    Args:
        material: the calibrated :class:`Material`.
        law: the law whose ``flow_beta`` and h_stop are used.
        theta: the inclination in degrees.
        h_over_hstop: the depth of the point, in units of the law's h_stop.
        beta: the flow-rule coefficient; None for the law's.

    Returns:
        A new :class:`Material` with eta set.

    Raises:
        ValueError: without a positive beta, or if the point lies below the model's h_stop.
    """
    b = law.flow_beta if beta is None else beta
    if b is None or not b > 0:
        raise ValueError(f"{law.id}: no flow rule beta; give beta > 0")
    h = h_over_hstop * law.h_stop(theta)
    if not h > material.h_stop(theta):
        raise ValueError(f"at theta = {theta} deg, h = {h_over_hstop:g} h_stop = {h:.4g} m lies "
                         f"below the model's own h_stop {material.h_stop(theta):.4g} m: the "
                         "model does not flow there; choose a thicker point")
    fr1 = material.with_(eta=1.0).froude(h, theta)
    return material.with_(eta=fr1 / (b * h_over_hstop))


_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6}


def parse_length(text: str, d: float | None = None) -> float:
    """A length with a unit in metres: '3mm', '0.3cm', '0.003m', '300um'; '6d' is 6 grain diameters.

    Args:
        text: the length with its unit (m, cm, mm, um or d).
        d: the grain diameter in metres, needed for a length in d.

    Returns:
        The length in metres.

    Raises:
        ValueError: for a missing unit, a non-positive number, or d missing for a length in d.
    """
    t = text.strip().lower()
    for unit in sorted(_UNITS, key=len, reverse=True):
        if t.endswith(unit):
            return _positive(t[: -len(unit)], text) * _UNITS[unit]
    if t.endswith("d"):
        if d is None:
            raise ValueError(f"{text!r}: a length in grain diameters needs the material's d")
        return _positive(t[:-1], text) * d
    raise ValueError(f"{text!r}: give a length with a unit: m, cm, mm, um or d (grain "
                     "diameters), e.g. 3mm")


def _positive(num: str, text: str) -> float:
    try:
        v = float(num)
    except ValueError:
        raise ValueError(f"{text!r} is not a length (e.g. 3mm)") from None
    if not (v > 0 and math.isfinite(v)):
        raise ValueError(f"{text!r}: a length must be positive")
    return v


def _angle_errors(phi0: float, phi1: float, cov: np.ndarray) -> dict[str, float]:
    """Standard errors (deg) of the angles of delta = 1/2 and delta = 1, and of beta."""
    out = {}
    for name, w in (("theta_half", (0.5, 0.5)), ("theta_one", (0.0, 1.0))):
        t = w[0] * phi0 + w[1] * phi1
        g = np.array([w[0], w[1], 0.0]) * math.degrees(1 / (1 + t * t))
        out[name] = math.sqrt(float(g @ cov @ g))
    gb = np.array([1.0, -1.0, 0.0]) / (phi1 - phi0) ** 2
    out["beta"] = math.sqrt(float(gb @ cov @ gb))
    return out


# --------------------------------------------------------------------------- shapes
@dataclass(frozen=True)
class ShapeAsymptotics:
    """What shapes the model's h_stop can follow (derived with sympy).

    Here x is tan theta minus the divergence and y is ``tan theta2 - tan theta`` at a law's zero.

    Attributes:
        model_divergence: ell h_s as x -> 0 (delta -> 1/2: ``-sqrt(2) ell log x + ...``).
        rational_divergence: the rational law's leading term as x -> 0.
        exponential_divergence: the exponential law's leading term as x -> 0.
        ratio_rational: lim model / rational law as x -> 0 (0: the law outgrows the model).
        ratio_exponential: lim model / exponential law as x -> 0 (finite: the model can follow
            it, with ell set by that limit = 1).
        model_large_angle: ell h_s for delta -> oo (never zero at a finite angle).
        laws_at_zero: the laws' leading terms as y -> 0 (h_stop -> 0 at theta2).
        ell_matching_exponential: the ell (in d) that matches the exponential law's logarithmic
            divergence, ``B / sqrt(2)``.
    """

    model_divergence: object
    rational_divergence: object
    exponential_divergence: object
    ratio_rational: object
    ratio_exponential: object
    model_large_angle: object
    laws_at_zero: dict
    ell_matching_exponential: object

    def as_dict(self) -> dict:
        """The fields as strings, for JSON.

        Returns:
            A dict of the fields with every expression as a string.
        """
        return {k: (str(v) if not isinstance(v, dict) else {a: str(b) for a, b in v.items()})
                for k, v in asdict(self).items()}


@lru_cache(maxsize=1)
def shape_asymptotics() -> ShapeAsymptotics:
    """Derive the leading behaviours of :class:`ShapeAsymptotics`.

    From Eq. 7, the delta -> 1/2 asymptote of Eq. 8
    (:func:`theory.asymptotics.near_half_derivation`) and the two law forms.

    Returns:
        The :class:`ShapeAsymptotics` (cached).
    """
    import sympy as sp

    from .asymptotics import near_half_derivation
    from .chute_stability import neutral_curve_derivation
    from .symbols import delta

    x, y, span, ell, L, B, dd = sp.symbols("x y Delta ell L B d", positive=True)
    nh = near_half_derivation()
    eps = nh["eps"]
    # the model near the divergence: delta - 1/2 = x / Delta, lengths ell
    lead = -sp.sqrt(2) * sp.log(eps) + nh["constant"]
    model_div = sp.expand_log(ell * lead.subs(eps, x / span), force=True)
    t21 = sp.Symbol("T", positive=True)  # tan theta2 - tan theta1
    rational = L * (t21 - x) / x
    exponential = B * dd * sp.log(t21 / x)
    ratio_r = sp.limit(model_div / rational, x, 0)
    ratio_e = sp.limit(model_div / exponential, x, 0)
    (ell_e,) = sp.solve(sp.Eq(ratio_e, 1), ell)
    hc = neutral_curve_derivation().h_c
    large = sp.simplify(ell * sp.limit(hc * sp.sqrt(delta), delta, sp.oo)) / sp.sqrt(delta)
    at_zero = {"rational": sp.series(L * y / (t21 - y), y, 0, 2).removeO(),
               "exponential": sp.series(-B * dd * sp.log(1 - y / t21), y, 0, 2).removeO()}
    return ShapeAsymptotics(sp.collect(model_div, sp.log(x)), sp.series(rational, x, 0, 1)
                            .removeO(), sp.expand_log(exponential, force=True), ratio_r,
                            sp.simplify(ratio_e), large, at_zero, sp.simplify(ell_e / dd))
