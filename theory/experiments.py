"""Published empirical laws for glass beads on rough inclines, as the papers fitted them.

The laws are read from ``data/granular-experiments.json`` (copied with its provenance in
``data/PROVENANCE.md``): h_stop(theta), h_start(theta) and the flow rule
``Fr = beta h / h_stop``. Only the fitted laws are available, not the points: a law stands
for its data only inside ``H_RANGE`` (h_stop / d), the range over which the file says the
laws fit "to a few per cent".

Classes: :class:`Law` (one h_stop law, with h_start where it was measured),
:class:`PeerModel` (the nonlocal-fluidity h_stop curve, for figures). Functions:
:func:`laws`, :func:`law`, :func:`peer_model`, :func:`daerr_douady`.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["Law", "PeerModel", "laws", "law", "peer_model", "daerr_douady", "H_RANGE",
           "DATA_FILE", "DATA_SHA256"]

DATA_FILE = Path(__file__).resolve().parent / "data" / "granular-experiments.json"
DATA_SHA256 = "780a62ae3b85ac2cae8aa89ad55198d96ae9a5e417f2f47329f8d71d5e67fef1"
#: h_stop / d over which the laws represent their data (the data file's "about")
H_RANGE = (1.0, 20.0)
FORMS = ("rational", "exponential")


def _tan(deg: float) -> float:
    return math.tan(math.radians(deg))


def _deg(t):
    return np.degrees(np.arctan(t))


@dataclass(frozen=True)
class Law:
    """One published h_stop law (and h_start, where measured) of one material.

    Lengths are in metres, angles in degrees.

    Attributes:
        id: the law's id, e.g. ``fp2003-glass``.
        source: the publication.
        material: the material.
        d: the grain diameter (m).
        form: 'rational', ``tan(theta) = tan1 + (tan2 - tan1) / (1 + h / scale)``
            (scale = L), or 'exponential', ``tan(theta) = tan1 + (tan2 - tan1) exp(-h / scale)``
            (scale = B d).
        tan1: tan of the angle theta1 where h_stop diverges.
        tan2: tan of the angle theta2 where h_stop vanishes.
        scale: the length scale of the form (m).
        flow_beta: the beta of the flow rule ``Fr = beta h / h_stop``, or None.
        confidence: the data file's confidence in the transcription.
        basis: whether a verdict may rest on the law (False for an unchecked transcription).
        tan_start: h_start's divergence, ``tan(theta) = tan_start + (tan2 - tan1) / (1 + h / L)``
            (pf2002 only), or None.

    Raises:
        ValueError: for an unknown form, or unless ``0 < tan1 < tan2``, scale > 0 and d > 0.
    """

    id: str
    source: str
    material: str
    d: float
    form: str
    tan1: float
    tan2: float
    scale: float
    flow_beta: float | None
    confidence: str
    basis: bool = True
    tan_start: float | None = None

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise ValueError(f"form must be one of {FORMS}, got {self.form!r}")
        if not (0 < self.tan1 < self.tan2 and self.scale > 0 and self.d > 0):
            raise ValueError(f"{self.id}: need 0 < tan1 < tan2, scale > 0 and d > 0")

    @property
    def theta1(self) -> float:
        """The angle (deg) where h_stop diverges."""
        return float(_deg(self.tan1))

    @property
    def theta2(self) -> float:
        """The angle (deg) where h_stop vanishes."""
        return float(_deg(self.tan2))

    def _x(self, theta, lo: float, hi: float, what: str) -> np.ndarray:
        t = np.tan(np.radians(np.asarray(theta, dtype=float)))
        if np.any(~((t > lo) & (t < hi))):
            raise ValueError(f"{self.id}: {what} is finite and positive only for "
                             f"{_deg(lo):.4g} < theta < {_deg(hi):.4g} deg, got {theta!r}")
        return t

    def h_stop(self, theta):
        """h_stop(theta) in metres.

        Args:
            theta: the angle in degrees, theta1 < theta < theta2, float or array.

        Returns:
            h_stop, a float or an array.
        """
        t = self._x(theta, self.tan1, self.tan2, "h_stop")
        g = (self.tan2 - self.tan1) / (t - self.tan1)
        h = self.scale * (g - 1 if self.form == "rational" else np.log(g))
        return float(h) if h.ndim == 0 else h

    def theta_stop(self, h):
        """The inverse of :meth:`h_stop`: the angle (deg) at which h_stop = h.

        Args:
            h: the depth in metres (> 0), float or array.

        Returns:
            The angle, a float or an array.
        """
        y = np.asarray(h, dtype=float) / self.scale
        if np.any(~(y > 0)):
            raise ValueError(f"{self.id}: h must be > 0, got {h!r}")
        f = 1 / (1 + y) if self.form == "rational" else np.exp(-y)
        out = _deg(self.tan1 + (self.tan2 - self.tan1) * f)
        return float(out) if out.ndim == 0 else out

    @property
    def has_start(self) -> bool:
        """Whether the law has a measured h_start."""
        return self.tan_start is not None

    def h_start(self, theta):
        """h_start(theta) in metres (pf2002's measured law).

        Args:
            theta: the angle in degrees, with
                ``tan_start < tan(theta) < tan_start + (tan2 - tan1)``.

        Returns:
            h_start, a float or an array.

        Raises:
            ValueError: if the law has no h_start, or theta is out of range.
        """
        if self.tan_start is None:
            raise ValueError(f"{self.id} has no h_start law (only pf2002-glass measured one)")
        span = self.tan2 - self.tan1
        t = self._x(theta, self.tan_start, self.tan_start + span, "h_start")
        h = self.scale * (span / (t - self.tan_start) - 1)
        return float(h) if h.ndim == 0 else h

    def theta_start(self, h):
        """The inverse of :meth:`h_start`: the angle (deg) at which h_start = h.

        Args:
            h: the depth in metres (> 0), float or array.

        Returns:
            The angle, a float or an array.

        Raises:
            ValueError: if the law has no h_start, or h is not > 0.
        """
        if self.tan_start is None:
            raise ValueError(f"{self.id} has no h_start law")
        y = np.asarray(h, dtype=float) / self.scale
        if np.any(~(y > 0)):
            raise ValueError(f"{self.id}: h must be > 0, got {h!r}")
        out = _deg(self.tan_start + (self.tan2 - self.tan1) / (1 + y))
        return float(out) if out.ndim == 0 else out

    def theta_range(self, h_range: tuple[float, float] = H_RANGE) -> tuple[float, float]:
        """The angles over which h_stop / d runs over ``h_range``.

        Args:
            h_range: the range of h_stop / d.

        Returns:
            ``(low, high)`` in degrees; the low angle belongs to the thick end.
        """
        return (self.theta_stop(h_range[1] * self.d), self.theta_stop(h_range[0] * self.d))

    def start_range(self, h_range: tuple[float, float] = H_RANGE) -> tuple[float, float]:
        """The angles over which h_start / d runs over ``h_range``.

        Args:
            h_range: the range of h_start / d.

        Returns:
            ``(low, high)`` in degrees.
        """
        return (self.theta_start(h_range[1] * self.d), self.theta_start(h_range[0] * self.d))


@dataclass(frozen=True)
class PeerModel:
    """Nonlocal granular fluidity (Kamrin & Henann 2015), its h_stop curve.

    ``h_stop / d = pi A / (2 sqrt(tan theta - mu_s))``.

    A re-derived closed form, for figures only (the data file's confidence).

    Attributes:
        id: the model's id.
        source: the publication.
        mu_s: the static friction coefficient.
        A: the nonlocal amplitude.
        confidence: the data file's confidence.
    """

    id: str
    source: str
    mu_s: float
    A: float
    confidence: str

    def h_stop_over_d(self, theta):
        """h_stop / d at the angle theta.

        Args:
            theta: the angle in degrees (``tan theta > mu_s``), float or array.

        Returns:
            h_stop / d, a float or an array.
        """
        t = np.tan(np.radians(np.asarray(theta, dtype=float)))
        if np.any(~(t > self.mu_s)):
            raise ValueError(f"{self.id}: h_stop is finite only for tan(theta) > mu_s = "
                             f"{self.mu_s}, got theta = {theta!r}")
        out = math.pi * self.A / (2 * np.sqrt(t - self.mu_s))
        return float(out) if out.ndim == 0 else out


@lru_cache(maxsize=1)
def _data() -> dict:
    raw = DATA_FILE.read_bytes()
    digest = hashlib.sha256(raw).hexdigest()
    if digest != DATA_SHA256:
        raise RuntimeError(f"{DATA_FILE} changed (sha256 {digest}, expected {DATA_SHA256}): "
                           "record the new provenance in data/PROVENANCE.md first")
    return json.loads(raw)


def _laws_of(e: dict) -> list[Law]:
    common = {"source": e["source"], "material": e["material"], "confidence": e["confidence"],
              "flow_beta": e.get("beta")}
    if "fits" in e:  # p1999: one exponential fit per bead size, never a basis
        return [Law(f"{e['id']}-{f['d'] * 1e3:g}mm", d=f["d"], form="exponential",
                    tan1=_tan(f["theta1_deg"]), tan2=_tan(f["theta2_deg"]),
                    scale=f["B"] * f["d"], basis=False, **common) for f in e["fits"]]
    t1 = e.get("theta1_deg", e.get("delta1_deg"))
    t2 = e.get("theta2_deg", e.get("delta2_deg"))
    start = e.get("delta3_deg")
    return [Law(e["id"], d=e["d"], form="rational", tan1=_tan(t1), tan2=_tan(t2),
                scale=e["L"], tan_start=None if start is None else _tan(start), **common)]


@lru_cache(maxsize=1)
def laws() -> dict[str, Law]:
    """Every law by id: fp2003-glass, pf2002-glass, p1999-glass-exp-0.5mm, p1999-glass-exp-1.15mm.

    Returns:
        A dict id -> :class:`Law` (cached).

    Raises:
        RuntimeError: if the data file's checksum changed.
    """
    return {x.id: x for e in _data()["laws"] for x in _laws_of(e)}


def law(id_: str) -> Law:
    """One law by id.

    Args:
        id_: the law's id.

    Returns:
        The :class:`Law`.

    Raises:
        ValueError: for an unknown id (the message names the valid ones).
    """
    try:
        return laws()[id_]
    except KeyError:
        raise ValueError(f"no law {id_!r}; valid: {sorted(laws())}") from None


def peer_model() -> PeerModel:
    """The nonlocal-fluidity model of the data file.

    Returns:
        A :class:`PeerModel`.
    """
    e = _data()["peer_models"][0]
    return PeerModel(e["id"], e["source"], e["mu_s"], e["A"], e["confidence"])


def daerr_douady() -> dict:
    """The qualitative observations of Daerr & Douady (1999), as the data file states them.

    Returns:
        A dict of the observations.
    """
    return dict(_data()["qualitative"][0])
