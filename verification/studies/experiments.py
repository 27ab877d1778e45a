"""The measurements of the claims "Against experiments" (:mod:`verification.claims.experiments`).

The calibration of the model to each ``h_stop`` law (:func:`calibration`), the predictions it
makes with the mapping fixed: ``h_start`` (:class:`StartPrediction`) and Pouliquen's flow rule
(:class:`FlowRule`), and the A-h runs placed in ``(theta, h/d)`` (:class:`TypePoint`). The
sampling settings below were fixed with the criteria, before the first fit. Registers no claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from numerics import avalanche as av
from theory import calibration as C
from theory import experiments as E

from . import runs as R

__all__ = ["BASIS", "DIAG_DT", "ETA_POINT", "FLOW_ANGLES", "FLOW_H", "FLOW_LAW", "SENSITIVITY",
           "START_LAW", "TYPE_ALPHA", "TYPE_ANGLES", "TYPE_DX_CHECK", "TYPE_LAW", "TYPE_Q", "T_END",
           "FlowRule", "StartPrediction", "TypePoint", "calibration", "calibrations", "flow_rule",
           "material", "start_prediction", "type_angles", "type_check_dxs", "type_points",
           "type_specs"]

#: eta is fitted where Fr = beta h / h_stop is matched exactly -- the middle angle of fp2003's
#: range and h / h_stop = 3 (inside the flow rule's measured h / h_stop ~ 1 .. 10)
ETA_POINT = {"law": "fp2003-glass", "theta": "mid", "h_over_hstop": 3.0}
#: the flow rule is compared at four angles evenly over fp2003's h_stop range (its ends
#: included) and h / h_stop = 1.5 .. 10 (the flow rule's measured range), 12 values in log
FLOW_ANGLES = 4
FLOW_H = (1.5, 10.0, 12)
#: the A-h runs -- three angles evenly inside the calibrated bistable band 1 < delta < 2 (at
#: 1/4, 1/2, 3/4 of it) within fp2003's range, and three band positions. Amended before any
#: A-h run, after the fit: first "evenly over delta > 1", but for delta >= 2 the band is closed
#: (h_s = h_c: stability-diagram), so band positions exist only below delta = 2
TYPE_ANGLES = 3
TYPE_Q = (0.2, 0.5, 0.8)
#: alpha of the runs -- the paper's point B value; tau follows from alpha = ALPHA_0 U tau / ell
TYPE_ALPHA = 0.05
#: the spacings at which the full variant repeats the A-h runs (their resolution; added after
#: an offline run at dx = 1/2 gave the types of dx = 1 at all nine points)
TYPE_DX_CHECK = {"quick": (), "full": (0.5,)}

BASIS = tuple(k for k, v in E.laws().items() if v.basis)
SENSITIVITY = tuple(k for k, v in E.laws().items() if not v.basis)
FLOW_LAW = TYPE_LAW = ETA_POINT["law"]
START_LAW = next(k for k, v in E.laws().items() if v.has_start)


@cache
def calibration(law_id: str) -> C.Calibration:
    """The fit of the model's ``h_s`` to one law (:func:`theory.calibration.fit_hstop`).

    Args:
        law_id: the law's key in :func:`theory.experiments.laws`.

    Returns:
        The :class:`theory.calibration.Calibration` (cached).
    """
    return C.fit_hstop(E.law(law_id))


def calibrations() -> dict[str, C.Calibration]:
    """The fits to every basis and sensitivity law.

    Returns:
        ``{law_id: Calibration}``.
    """
    return {k: calibration(k) for k in (*BASIS, *SENSITIVITY)}


# --------------------------------------------------------------------------- h_start
@dataclass(frozen=True)
class StartPrediction:
    """``ell h_c(delta(theta))`` of the mapping fitted to one law's ``h_stop``, against ``h_start``.

    The divergence angles and the curve over the ``h_start`` law's range.

    Attributes:
        law_id: the law.
        theta_one: ``arctan(phi1)``, where the model's ``h_start`` diverges (degrees).
        theta_one_se: its standard error.
        theta_start_law: the law's divergence angle ``delta3 = arctan(tan_start)`` (degrees).
        theta: the sample angles, over ``h_start/d = 1 .. 20``.
        h_law: the law's ``h_start/d`` there.
        h_model: ``ell h_c/d`` (None: the model's rest never fails).
        log_ratio: ``log(h_model/h_law)`` (None where ``h_model`` is).
        sensitivity: ``(law_id, theta_one, its standard error)`` with the other laws'
            mappings.
    """

    law_id: str
    theta_one: float          # arctan(phi1): where the model's h_start diverges (deg)
    theta_one_se: float
    theta_start_law: float    # the law's divergence, delta3 (deg)
    theta: tuple[float, ...]  # sample angles over h_start / d = 1 .. 20
    h_law: tuple[float, ...]  # h_start / d of the law there
    h_model: tuple[float | None, ...]  # ell h_c / d (None: the model's rest never fails)
    log_ratio: tuple[float | None, ...]
    #: the divergence angle (deg) and its standard error with the other laws' mappings
    sensitivity: tuple[tuple[str, float, float], ...] = ()


def start_prediction(law_id: str = START_LAW, n: int = C.FIT_POINTS) -> StartPrediction:
    """The model's ``h_start`` with the mapping fitted to a law's ``h_stop``.

    Args:
        law_id: a law with a measured ``h_start``.
        n: the sample angles.

    Returns:
        The :class:`StartPrediction`.
    """
    L, cal = E.law(law_id), calibration(law_id)
    m = cal.material
    h = np.geomspace(E.H_RANGE[0] * L.d, E.H_RANGE[1] * L.d, n)
    th = np.asarray(L.theta_start(h))
    dl = np.asarray(m.delta(th))
    hm = [m.h_start(t) / L.d if d > 1 else None for t, d in zip(th, dl, strict=True)]
    lr = [None if x is None else math.log(x / (hh / L.d)) for x, hh in zip(hm, h, strict=True)]
    others = tuple((k, c.material.theta_one, c.stderr["theta_one"])
                   for k, c in calibrations().items() if k != law_id)
    return StartPrediction(law_id, m.theta_one, cal.stderr["theta_one"],
                           float(np.degrees(np.arctan(L.tan_start))), tuple(th.tolist()),
                           tuple((h / L.d).tolist()), tuple(hm), tuple(lr), others)


# --------------------------------------------------------------------------- flow rule
@dataclass(frozen=True)
class FlowRule:
    """Fr of the model's stationary flow against ``Fr = beta h/h_stop`` (Pouliquen's flow rule).

    On :data:`FLOW_ANGLES` x :data:`FLOW_H`, eta fitted at :data:`ETA_POINT`; the tables have
    a row per angle and a column per ``h/h_stop`` (None: no flow in the model).

    Attributes:
        law_id: the law.
        beta: the law's flow-rule coefficient.
        eta: the fitted viscosity (m^2/s).
        eta_point: the angle and ``h/h_stop`` of the fit.
        angles: the angles (degrees).
        ratios: the values of ``h/h_stop``.
        fr_law: the law's Fr.
        fr_model: the model's Fr.
        log_ratio: ``log(fr_model/fr_law)``.
        spread: max/min of the model's Fr over the angles, per ``h/h_stop``.
        sensitivity: the other basis laws, each with its own mapping and eta fitted the same
            way: the spread of Fr over its angles at the fit's ``h/h_stop``.
    """

    law_id: str
    beta: float
    eta: float                # m^2 / s
    eta_point: dict
    angles: tuple[float, ...]
    ratios: tuple[float, ...]
    fr_law: tuple[tuple[float, ...], ...]
    fr_model: tuple[tuple[float | None, ...], ...]
    log_ratio: tuple[tuple[float | None, ...], ...]
    spread: tuple[float | None, ...]  # max / min of Fr model over the angles, per h / h_stop
    #: the other basis laws, each with its own mapping and eta fitted the same way -- the
    #: spread of Fr over its FLOW_ANGLES at h / h_stop = ETA_POINT's (not a basis)
    sensitivity: tuple[tuple[str, float | None], ...] = ()


def _fr(m: C.Material, L: E.Law, theta: float, r: float) -> float | None:
    h = r * L.h_stop(theta)
    return m.froude(h, theta) if h > m.h_stop(theta) else None


def _eta_theta(L: E.Law) -> float:
    """ETA_POINT's angle for law L (its range's middle for 'mid')."""
    lo, hi = L.theta_range()
    return 0.5 * (lo + hi) if ETA_POINT["theta"] == "mid" else float(ETA_POINT["theta"])


def _eta_material(law_id: str) -> C.Material:
    """The law's mapping with eta fitted at ETA_POINT."""
    L = E.law(law_id)
    return C.fit_eta(calibration(law_id).material, L, _eta_theta(L), ETA_POINT["h_over_hstop"])


def _spread_at_ref(law_id: str) -> float | None:
    L, mat = E.law(law_id), _eta_material(law_id)
    fr = [_fr(mat, L, t, ETA_POINT["h_over_hstop"])
          for t in np.linspace(*L.theta_range(), FLOW_ANGLES)]
    return None if any(f is None for f in fr) else max(fr) / min(fr)


def flow_rule(law_id: str = FLOW_LAW) -> FlowRule:
    """The model's Froude number against the law's flow rule, eta fitted at one point.

    Args:
        law_id: the law.

    Returns:
        The :class:`FlowRule`.
    """
    L = E.law(law_id)
    lo, hi = L.theta_range()
    th_ref, r_ref = _eta_theta(L), ETA_POINT["h_over_hstop"]
    mat = _eta_material(law_id)
    eta = mat.eta
    angles = np.linspace(lo, hi, FLOW_ANGLES)
    ratios = np.geomspace(*FLOW_H[:2], FLOW_H[2])
    law = [[L.flow_beta * r for r in ratios] for _ in angles]
    mod = [[_fr(mat, L, t, r) for r in ratios] for t in angles]
    lr = [[None if f is None else math.log(f / g) for f, g in zip(a, b, strict=True)]
          for a, b in zip(mod, law, strict=True)]
    spread = []
    for j in range(len(ratios)):
        col = [row[j] for row in mod]
        spread.append(None if any(c is None for c in col) else max(col) / min(col))
    return FlowRule(law_id, L.flow_beta, eta, {"theta": th_ref, "h_over_hstop": r_ref},
                    tuple(angles.tolist()), tuple(ratios.tolist()),
                    tuple(map(tuple, law)), tuple(map(tuple, mod)), tuple(map(tuple, lr)),
                    tuple(spread), tuple((k, _spread_at_ref(k)) for k in BASIS if k != law_id))


def material(law_id: str = FLOW_LAW) -> C.Material:
    """The calibrated material of one law, with eta fitted at :data:`ETA_POINT` for fp2003's.

    Args:
        law_id: the law.

    Returns:
        The :class:`theory.calibration.Material`.
    """
    m = calibration(law_id).material
    return m if law_id != FLOW_LAW else m.with_(eta=flow_rule(law_id).eta)


# --------------------------------------------------------------------------- A-h types
#: the runs -- 400 x 200 at dx = 1 to t = 250 with the default trigger, as the type map's
#: (verification.studies.specs.sweep_spec), at the calibrated beta
T_END, DIAG_DT = 250.0, 10.0


@dataclass(frozen=True)
class TypePoint:
    """One A-h run placed in ``(theta, h/d)``.

    Attributes:
        theta: the angle (degrees).
        q: the position in the bistable band, ``(h0 - h_s)/(h_c - h_s)``.
        delta0: the calibrated delta at theta.
        h0: the layer's depth (model units).
        h_over_d: ``ell h0/d``.
        hstop_over_d: the model's ``ell h_s/d`` at theta.
        hstart_over_d: the model's ``ell h_c/d``.
        alpha: the run's alpha (:data:`TYPE_ALPHA`).
        beta: the calibrated beta.
        tau_s: the time unit tau that alpha implies (s).
        kind: the avalanche type.
        psi_deg: the opening angle once the front has run ``specs.TRAVEL`` (None: none).
        front_speed: the late lower-front speed (model units; None: no avalanche).
        front_speed_m_s: the same in m/s.
        dx: the run's spacing.
    """

    theta: float
    q: float
    delta0: float
    h0: float
    h_over_d: float
    hstop_over_d: float       # the model's ell h_s / d at theta
    hstart_over_d: float      # the model's ell h_c / d
    alpha: float
    beta: float
    tau_s: float              # the time unit tau that alpha implies (s)
    kind: str
    psi_deg: float | None
    front_speed: float | None  # model units
    front_speed_m_s: float | None
    dx: float = 1.0


def type_angles(law_id: str = TYPE_LAW) -> tuple[float, ...]:
    """:data:`TYPE_ANGLES` angles evenly inside the calibrated band ``1 < delta < 2``.

    At 1/4 .. 3/4 of the band, within the law's range.

    Args:
        law_id: the law.

    Returns:
        The angles (degrees).

    Raises:
        RuntimeError: the calibrated band lies outside the law's range.
    """
    m, L = material(law_id), E.law(law_id)
    lo = max(m.theta(1.0), L.theta_range()[0])
    hi = min(m.theta(2.0), L.theta_range()[1])
    if not hi > lo:
        raise RuntimeError(f"{law_id}: the calibrated band 1 < delta < 2 lies outside the "
                           f"law's range {L.theta_range()}")
    f = np.arange(1, TYPE_ANGLES + 1) / (TYPE_ANGLES + 1)
    return tuple((lo + f * (hi - lo)).tolist())


def type_check_dxs() -> tuple[float, ...]:
    """The spacings at which this variant repeats the A-h runs.

    Returns:
        The variant's :data:`TYPE_DX_CHECK` spacings.
    """
    from .scale import full

    return TYPE_DX_CHECK["full" if full() else "quick"]


def type_specs(law_id: str = TYPE_LAW, dx: float = 1.0) -> list[tuple[R.RunSpec, dict]]:
    """The A-h runs at :func:`type_angles` x :data:`TYPE_Q`.

    Args:
        law_id: the law.
        dx: the spacing.

    Returns:
        ``(RunSpec, placement)`` pairs; the placement holds theta, q, ``h_s``, ``h_c``.
    """
    m = material(law_id)
    out = []
    for th in type_angles(law_id):
        d0 = m.delta(th)
        hs, hc = av.bistable_band(d0)
        for q in TYPE_Q:
            h0 = hs + q * (hc - hs)
            p = av.AvalancheParams(alpha=TYPE_ALPHA, beta=m.beta, delta0=d0, h0=h0,
                                   trigger=av.TriggerSpec(), check_band=False, Lx=400.0,
                                   Ly=200.0, nx=int(round(400 / dx)), ny=int(round(200 / dx)))
            name = f"experiments-{law_id}-t{th:.4f}-q{q:g}" + ("" if dx == 1 else f"-dx{dx:g}")
            out.append((R.RunSpec(name, p, T_END, (), DIAG_DT),
                        {"theta": th, "q": q, "h_s": hs, "h_c": hc}))
    return out


def type_points(law_id: str = TYPE_LAW, dx: float = 1.0) -> list[TypePoint]:
    """Run (cached, in parallel) and measure the A-h runs in ``(theta, h/d)``.

    Args:
        law_id: the law.
        dx: the spacing.

    Returns:
        One :class:`TypePoint` per run.
    """
    from . import specs as S

    m = material(law_id)
    sp = type_specs(law_id, dx)
    runs = R.run_all([s for s, _ in sp])
    out = []
    for (spec, where), run in zip(sp, runs, strict=True):
        p, th = spec.params, where["theta"]
        me = S.measure(run)
        u = m.velocity_unit(th)
        tau = TYPE_ALPHA * m.length_unit / (C.ALPHA_0 * u)
        v = me["lower_speed_late"] if me["kind"] != "none" else None
        v = None if v is None or not math.isfinite(v) else v
        out.append(TypePoint(th, where["q"], p.delta0, p.h0, p.h0 * m.ell, where["h_s"] * m.ell,
                             where["h_c"] * m.ell, p.alpha, p.beta, tau, me["kind"],
                             me["psi_travel_deg"], v,
                             None if v is None else v * m.length_unit / tau, dx))
    return out

