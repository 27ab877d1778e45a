"""The stability-diagram experiment on Eq. 4, shared by the claim checks and Fig. 2.

The sampled points of the (delta, h) plane (:func:`diagram_depths`) and at each the region
found by time stepping (:func:`classify`, a :class:`RegionPoint`): a small probe of rho = 1
(does the static state survive?) and a large one (does a flowing state attract?), relaxed
with :func:`numerics.rho.scenes.relax` until settled, with the slowest rate of each final
state and the distance it leaves to the steady state. Also the amplitude projection of
Eq. 11 and the exact amplitudes the amplitude-equation checks use. Used by
:mod:`verification.claims.sim_stability` and :mod:`figures.stability_diagram`; the method and
its error estimates are described in the docs page "The stability diagram by time stepping"
(docs/howto/studies/stability.md). Registers no claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from numerics.avalanche.params import eq12_coefficients
from numerics.rho.scenes import Relaxation, chute_layer, layer_grid, relax
from theory import neutral_curve
from theory import stationary as th_stat

__all__ = ["project_amplitude", "state_amplitude", "exact_amplitude", "last_change", "settle",
           "small_probe", "slowest_rate", "distance_bound", "RegionPoint", "boundaries",
           "predicted_region", "diagram_depths", "diagram_depths_of", "classify"]

# ------------------------------------------------------------------------------- parameters

#: amplitude of the small perturbation of rho = 1 -- a tenth of STATIC_TOL, and at least
#: PROBE_MARGIN times below the threshold state's amplitude at every bistable point (checked)
SMALL_PROBE = 1e-4
STATIC_TOL = 1e-3  # 1 - rho_0 below this at the end: the layer is static (as in relax)
SETTLE_TOL = 1e-8  # a run is settled when its last tenth changed rho by at most this
T_RUN = 400.0  # length of one relaxation (relax's default)
MAX_RUNS = 25  # relaxations continued at most this often (10^4 time units)
#: a settled state must lie within this fraction of STATIC_TOL of its steady state
RESOLVE_FRACTION = 0.1
#: the sampled deltas -- delta <= 1/2, 1/2 < delta <= 1, 1 < delta < 2, delta >= 2
DIAGRAM_DELTAS = (0.45, 0.7, 0.9, 1.2, 1.6, 2.5)
#: points within 2 % on both sides of h_s and of h_c
BOUNDARY_OFFSET = 0.02
DIAGRAM_N = 64  # compact n = 64: rho_0 to ~6e-9 (work-precision study), far below 2 %


# ============================================================================ shared pieces


def project_amplitude(z: np.ndarray, rho: np.ndarray, h: float) -> float:
    """The amplitude A of Eq. 11 of a profile, by the trapezoid rule on all nodes.

    :math:`A = (2/h) \\int_{-h}^0 (1 - \\rho) \\cos(\\pi z/2h)\\, dz`. The integrand F has
    F'(-h) = F'(0) = 0 (1 - rho and cos vanish at the bed, ``rho_z`` and sin at the surface),
    so the first Euler-Maclaurin term cancels: the error is O(dz^4).

    Args:
        z: the nodes, from -h to 0.
        rho: the profile at the nodes.
        h: the layer depth.

    Returns:
        A.
    """
    return float((2.0 / h) * np.trapezoid((1.0 - rho) * np.cos(np.pi * z / (2.0 * h)), z))


def state_amplitude(problem, u: np.ndarray, h: float) -> float:
    """The amplitude A of the unknowns of a chute-layer problem.

    Args:
        problem: the chute-layer problem (:func:`numerics.rho.scenes.chute_layer`).
        u: its unknowns (the bed value rho = 1 is filled in).
        h: the layer depth.

    Returns:
        A (:func:`project_amplitude`).
    """
    grid = layer_grid(problem)
    return project_amplitude(grid.nodes, grid.full(u), h)


@lru_cache(maxsize=64)
def exact_amplitude(h: float, delta: float, branch: str = "flowing") -> float:
    """The amplitude A of the exact stationary state.

    From theory (rho_0 from Eq. 8, spectral profile), by 80-point Gauss-Legendre quadrature:
    the profile is analytic, so the quadrature is accurate to round-off.

    Args:
        h: the layer depth.
        delta: the control parameter of Eq. 4.
        branch: the stationary branch ('flowing' or 'threshold').

    Returns:
        A.
    """
    r0 = th_stat.stationary_rho0(h, delta, branch)
    prof = th_stat.profile(r0, delta)
    x, w = np.polynomial.legendre.leggauss(80)
    zz, ww = -h * (1 - x) / 2, w * h / 2
    return float((2.0 / h) * np.sum(ww * (1.0 - prof.rho_at(zz)) * np.cos(np.pi * zz / (2 * h))))


def last_change(r: Relaxation) -> float:
    """How much the last tenth of a relaxation moved the state.

    Args:
        r: the relaxation.

    Returns:
        :math:`\\max |\\rho(t_{end}) - \\rho(0.9\\, t_{end})|`.
    """
    return float(np.max(np.abs(r.run.u[-1] - r.run.u[-2])))


def settle(delta: float, h: float, initial: str | np.ndarray, n: int, scheme: str = "compact",
           t_end: float = T_RUN, tol: float = SETTLE_TOL, max_runs: int = MAX_RUNS
           ) -> tuple[Relaxation, int]:
    """:func:`numerics.rho.scenes.relax` continued until the last tenth of a run is still.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        initial: the initial state: a name of ``relax`` ('small', 'large') or the unknowns.
        n: the grid size.
        scheme: the spatial scheme.
        t_end: the length of one relaxation.
        tol: settled when the last tenth of a run changes rho by at most this.
        max_runs: the most relaxations.

    Returns:
        (the last relaxation, the number of runs).

    Raises:
        RuntimeError: not settled after ``max_runs`` runs (with the remaining change).
    """
    r = relax(delta, h, initial, n=n, scheme=scheme, t_end=t_end)
    runs = 1
    while last_change(r) > tol and runs < max_runs:
        r = relax(delta, h, r.run.u[-1], n=n, scheme=scheme, t_end=t_end)
        runs += 1
    if last_change(r) > tol:
        raise RuntimeError(f"no steady state at delta = {delta}, h = {h} after {max_runs} runs "
                           f"of {t_end}: the last tenth still changed rho by "
                           f"{last_change(r):.2e} > {tol:.1e}")
    return r, runs


def small_probe(delta: float, h: float, n: int, scheme: str = "compact") -> np.ndarray:
    """The small probe of rho = 1.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        n: the grid size.
        scheme: the spatial scheme.

    Returns:
        rho = 1 - SMALL_PROBE cos(pi z/2h) on the unknowns of the layer grid.
    """
    z = layer_grid(chute_layer(delta, h, n, scheme)).x
    return 1.0 - SMALL_PROBE * np.cos(np.pi * z / (2.0 * h))


def slowest_rate(delta: float, h: float, u: np.ndarray, n: int, scheme: str = "compact"
                 ) -> float:
    """The largest real part of the eigenvalues of the discrete Jacobian D2 + diag(R'(u)) at u.

    Negative at a stable steady state: the slowest decay rate of perturbations there.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        u: the state (unknowns).
        n: the grid size.
        scheme: the spatial scheme.

    Returns:
        The rate.
    """
    p = chute_layer(delta, h, n, scheme)
    D2 = p.diffusion_matrix
    J = (D2.toarray() if hasattr(D2, "toarray") else np.asarray(D2)) + np.diag(
        p.reaction_derivative(u))
    return float(np.max(np.linalg.eigvals(J).real))


def distance_bound(change: float, mu: float, t_end: float = T_RUN) -> float:
    """The distance left to the steady state along the slowest mode.

    Args:
        change: how much the last tenth of the run moved the state (:func:`last_change`).
        mu: the slowest rate, < 0 at a stable state.
        t_end: the length of the run.

    Returns:
        :math:`c / (1 - e^{-0.1\\, t_{end} |\\mu|})` for ``change`` c; inf unless mu < 0.
    """
    if not mu < 0:
        return math.inf
    return change / -math.expm1(-0.1 * t_end * abs(mu))


# ============================================================================ stability diagram


@dataclass(frozen=True)
class RegionPoint:
    """One point of the (delta, h) plane: regions predicted and found by time stepping.

    Attributes:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        h_s: h_s of theory (nan where it does not exist).
        h_c: h_c of theory, Eq. 7 (inf where it does not exist).
        margin: the relative distance of h from the nearest of them.
        threshold_A: the amplitude of the exact threshold state (the basin boundary of
            rho = 1; nan outside the bistable band), which the small probe must stay below.
        predicted: the region of theory.
        observed: the region found.
        small_rho0: the final surface value of the small probe.
        large_rho0: the final surface value of the large probe.
        small_runs: the relaxations the small probe needed to settle.
        large_runs: the relaxations the large probe needed.
        small_mu: the slowest rate of the small probe's final state (discrete Jacobian).
        large_mu: the slowest rate of the large probe's final state.
        small_dist: the distance bound of the small probe (:func:`distance_bound`).
        large_dist: the distance bound of the large probe.
        static_rate: the discrete growth rate of rho = 1 at h.
        lambda_exact: the exact one (Eq. 7's lambda(h)); their difference moves h_c.
    """

    delta: float
    h: float
    h_s: float
    h_c: float
    margin: float
    threshold_A: float
    predicted: str
    observed: str
    small_rho0: float
    large_rho0: float
    small_runs: int
    large_runs: int
    small_mu: float = math.nan
    large_mu: float = math.nan
    small_dist: float = math.nan
    large_dist: float = math.nan
    static_rate: float = math.nan
    lambda_exact: float = math.nan

    @property
    def resolved(self) -> bool:
        """Both runs ended at stable steady states within RESOLVE_FRACTION * STATIC_TOL."""
        lim = RESOLVE_FRACTION * STATIC_TOL
        return bool(self.small_dist <= lim and self.large_dist <= lim)

    @property
    def hc_shift(self) -> float:
        """The relative shift of the neutral curve implied by the discrete rate of rho = 1.

        (mu_d - lambda) / (h d lambda/dh), with d lambda/dh = pi^2 / (2 h^3).
        """
        return abs(self.static_rate - self.lambda_exact) / (math.pi**2 / (2 * self.h**2))


def boundaries(delta: float) -> tuple[float, float]:
    """The boundaries of the regions at ``delta``, from theory.

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        (h_s, h_c); h_s = nan for delta <= 1/2 (no flowing state at any depth).
    """
    hs = float(th_stat.existence_limit(delta).h_s) if delta > 0.5 else math.nan
    return hs, float(neutral_curve(delta))


def predicted_region(delta: float, h: float) -> str:
    """The region theory predicts at (delta, h).

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.

    Returns:
        'static only', 'bistable' or 'flow only'.
    """
    hs, hc = boundaries(delta)
    if not h >= hs:  # also delta <= 1/2 (hs = nan)
        return "static only"
    return "flow only" if h > hc else "bistable"


def diagram_depths(delta: float) -> list[float]:
    """The depths sampled at ``delta``.

    Args:
        delta: the control parameter of Eq. 4.

    Returns:
        :func:`diagram_depths_of` its h_s and h_c.
    """
    return diagram_depths_of(*boundaries(delta))


def diagram_depths_of(hs: float, hc: float) -> list[float]:
    """The depths sampled for the boundaries h_s and h_c.

    Args:
        hs: h_s (nan for delta <= 1/2).
        hc: h_c (inf for delta <= 1).

    Returns:
        0.8 h_s, (1 -/+ BOUNDARY_OFFSET) h_s, the middle of the band (h_s, h_c) when it is
        wider than 2 BOUNDARY_OFFSET, (1 -/+ BOUNDARY_OFFSET) h_c, 1.3 h_c, sorted; for
        h_c = inf 1.3 h_s and 2 h_s instead of the h_c points; for h_s = nan h = 5 and 20.
    """
    if math.isnan(hs):
        return [5.0, 20.0]
    near_s = [(1 - BOUNDARY_OFFSET) * hs, (1 + BOUNDARY_OFFSET) * hs]
    if not math.isfinite(hc):
        return sorted([0.8 * hs, *near_s, 1.3 * hs, 2.0 * hs])
    mid = [0.5 * (hs + hc)] if hc > (1 + 2 * BOUNDARY_OFFSET) * hs else []
    near_c = [(1 - BOUNDARY_OFFSET) * hc, (1 + BOUNDARY_OFFSET) * hc]
    return sorted({round(x, 12) for x in [0.8 * hs, *near_s, *mid, *near_c, 1.3 * hc]})


def _margin(h: float, hs: float, hc: float) -> float:
    dists = [abs(h - b) / b for b in (hs, hc) if math.isfinite(b)]
    return min(dists) if dists else math.inf


def classify(delta: float, h: float, n: int = DIAGRAM_N, scheme: str = "compact"
             ) -> RegionPoint:
    """The region at (delta, h) from two relaxations.

    The static state survives a small probe (rho_0 -> 1) and a flowing state attracts the
    large one (relax's "large" initial state); each final state's slowest rate and distance
    bound say whether the run resolved it.

    Args:
        delta: the control parameter of Eq. 4.
        h: the layer depth.
        n: the grid size.
        scheme: the spatial scheme.

    Returns:
        The :class:`RegionPoint`.
    """
    hs, hc = boundaries(delta)
    small, n_small = settle(delta, h, small_probe(delta, h, n, scheme), n, scheme)
    large, n_large = settle(delta, h, "large", n, scheme)
    static_ok = 1.0 - small.rho0_final <= STATIC_TOL
    flow_ok = 1.0 - large.rho0_final > STATIC_TOL
    if static_ok:
        observed = "bistable" if flow_ok else "static only"
    else:
        observed = "flow only" if flow_ok else "no stable state"
    region = predicted_region(delta, h)
    thr = exact_amplitude(h, delta, "threshold") if region == "bistable" else math.nan
    mu_s = slowest_rate(delta, h, small.run.u[-1], n, scheme)
    mu_l = slowest_rate(delta, h, large.run.u[-1], n, scheme)
    one = np.ones_like(small.run.u[-1])
    lam = eq12_coefficients().lambda_(float(h), float(delta))  # Eq. 7's lambda(h) = Eq. 12's
    return RegionPoint(delta, h, hs, hc, _margin(h, hs, hc), thr, region, observed,
                       small.rho0_final, large.rho0_final, n_small, n_large, mu_s, mu_l,
                       distance_bound(last_change(small), mu_s),
                       distance_bound(last_change(large), mu_l),
                       slowest_rate(delta, h, one, n, scheme), lam)
