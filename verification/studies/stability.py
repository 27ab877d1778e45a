"""The stability-diagram experiment on Eq. (4), shared by the claim checks of
:mod:`verification.claims.sim_stability` and Fig. 2 (:mod:`figures.stability_diagram`): the
sampled points of the (delta, h) plane (:func:`diagram_depths`), and at each the region found
by time stepping (:func:`classify`): a small probe of rho = 1 (does the static state survive?)
and a large one (does a flowing state attract?) relaxed with
:func:`numerics.rho.scenes.relax` until settled, with the slowest rate of each final state
and the distance it leaves to the steady state. Also the amplitude projection and the exact
amplitudes the amplitude-equation checks use. The method and its error estimates are
described in the claims module's docstring. Registers no claim.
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

# ------------------------------------------------------------------------------- parameters

#: amplitude of the small perturbation of rho = 1: a tenth of STATIC_TOL, and at least
#: PROBE_MARGIN times below the threshold state's amplitude at every bistable point (checked)
SMALL_PROBE = 1e-4
STATIC_TOL = 1e-3  # 1 - rho_0 below this at the end: the layer is static (as in relax)
SETTLE_TOL = 1e-8  # a run is settled when its last tenth changed rho by at most this
T_RUN = 400.0  # length of one relaxation (relax's default)
MAX_RUNS = 25  # relaxations continued at most this often (10^4 time units)
#: a settled state must lie within this fraction of STATIC_TOL of its steady state
RESOLVE_FRACTION = 0.1
#: the sampled deltas: delta <= 1/2, 1/2 < delta <= 1, 1 < delta < 2, delta >= 2
DIAGRAM_DELTAS = (0.45, 0.7, 0.9, 1.2, 1.6, 2.5)
#: points within 2 % on both sides of h_s and of h_c (issue 9)
BOUNDARY_OFFSET = 0.02
DIAGRAM_N = 64  # compact n = 64: rho_0 to ~6e-9 (work-precision study), far below 2 %


# ============================================================================ shared pieces


def project_amplitude(z: np.ndarray, rho: np.ndarray, h: float) -> float:
    """A = (2/h) int_{-h}^0 (1 - rho) cos(pi z/2h) dz (Eq. 11's amplitude), trapezoid rule on
    all nodes. The integrand F has F'(-h) = F'(0) = 0 (1 - rho and cos vanish at the bed,
    rho_z and sin at the surface), so the first Euler-Maclaurin term cancels: O(dz^4)."""
    return float((2.0 / h) * np.trapezoid((1.0 - rho) * np.cos(np.pi * z / (2.0 * h)), z))


def state_amplitude(problem, u: np.ndarray, h: float) -> float:
    """A of the unknowns u of a chute-layer problem (the bed value rho = 1 filled in)."""
    grid = layer_grid(problem)
    return project_amplitude(grid.nodes, grid.full(u), h)


@lru_cache(maxsize=64)
def exact_amplitude(h: float, delta: float, branch: str = "flowing") -> float:
    """A of the exact stationary state (theory: rho_0 from Eq. 8, spectral profile), by
    80-point Gauss-Legendre quadrature (the profile is analytic: round-off accuracy)."""
    r0 = th_stat.stationary_rho0(h, delta, branch)
    prof = th_stat.profile(r0, delta)
    x, w = np.polynomial.legendre.leggauss(80)
    zz, ww = -h * (1 - x) / 2, w * h / 2
    return float((2.0 / h) * np.sum(ww * (1.0 - prof.rho_at(zz)) * np.cos(np.pi * zz / (2 * h))))


def last_change(r: Relaxation) -> float:
    """max |rho(t_end) - rho(0.9 t_end)|: how much the last tenth of the run moved the state."""
    return float(np.max(np.abs(r.run.u[-1] - r.run.u[-2])))


def settle(delta: float, h: float, initial: str | np.ndarray, n: int, scheme: str = "compact",
           t_end: float = T_RUN, tol: float = SETTLE_TOL, max_runs: int = MAX_RUNS
           ) -> tuple[Relaxation, int]:
    """:func:`relax` continued from its final state until the last tenth of a run changes
    rho by <= tol; returns the last relaxation and the number of runs. RuntimeError (with the
    remaining change) after ``max_runs`` runs."""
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
    """rho = 1 - SMALL_PROBE cos(pi z/2h) on the unknowns of the layer grid."""
    z = layer_grid(chute_layer(delta, h, n, scheme)).x
    return 1.0 - SMALL_PROBE * np.cos(np.pi * z / (2.0 * h))


def slowest_rate(delta: float, h: float, u: np.ndarray, n: int, scheme: str = "compact"
                 ) -> float:
    """Largest real part of the eigenvalues of the discrete Jacobian D2 + diag(R'(u)) at u:
    negative at a stable steady state, the slowest decay rate of perturbations there."""
    p = chute_layer(delta, h, n, scheme)
    D2 = p.diffusion_matrix
    J = (D2.toarray() if hasattr(D2, "toarray") else np.asarray(D2)) + np.diag(
        p.reaction_derivative(u))
    return float(np.max(np.linalg.eigvals(J).real))


def distance_bound(change: float, mu: float, t_end: float = T_RUN) -> float:
    """Distance left to the steady state along the slowest mode (rate mu < 0) when the last
    tenth of a run moved the state by ``change``: change / (1 - exp(-0.1 t_end |mu|))."""
    if not mu < 0:
        return math.inf
    return change / -math.expm1(-0.1 * t_end * abs(mu))


# ============================================================================ stability diagram


@dataclass(frozen=True)
class RegionPoint:
    """One point of the (delta, h) plane: regions predicted and found by time stepping.

    h_s, h_c: theory (nan / inf where they do not exist); margin: relative distance of h from
    the nearest of them; threshold_A: amplitude of the exact threshold state (the basin
    boundary of rho = 1; nan outside the bistable band), which the small probe must stay
    below; small_rho0, large_rho0: final surface values of the small and large probes;
    small_runs, large_runs: relax runs needed to settle; small_mu, large_mu: slowest rates of
    the final states (discrete Jacobian); small_dist, large_dist: the distance bounds
    (:func:`distance_bound`); static_rate: the discrete growth rate of rho = 1 at h, and
    lambda_exact the exact one (Eq. 7's lambda(h)), whose difference moves h_c."""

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
        """Relative shift of the discrete neutral curve implied by the discrete rate of rho = 1:
        (mu_d - lambda) / (h d lambda/dh), d lambda/dh = pi^2 / (2 h^3)."""
        return abs(self.static_rate - self.lambda_exact) / (math.pi**2 / (2 * self.h**2))


def boundaries(delta: float) -> tuple[float, float]:
    """(h_s, h_c) of theory; h_s = nan for delta <= 1/2 (no flowing state at any depth)."""
    hs = float(th_stat.existence_limit(delta).h_s) if delta > 0.5 else math.nan
    return hs, float(neutral_curve(delta))


def predicted_region(delta: float, h: float) -> str:
    hs, hc = boundaries(delta)
    if not h >= hs:  # also delta <= 1/2 (hs = nan)
        return "static only"
    return "flow only" if h > hc else "bistable"


def diagram_depths(delta: float) -> list[float]:
    """The depths sampled at delta (:func:`diagram_depths_of` its h_s and h_c)."""
    return diagram_depths_of(*boundaries(delta))


def diagram_depths_of(hs: float, hc: float) -> list[float]:
    """0.8 h_s, (1 -/+ BOUNDARY_OFFSET) h_s, the middle of the band (h_s, h_c) when it is wider
    than 2 BOUNDARY_OFFSET, (1 -/+ BOUNDARY_OFFSET) h_c, 1.3 h_c; for h_c = inf (delta <= 1)
    1.3 h_s and 2 h_s instead of the h_c points; for h_s = nan (delta <= 1/2) h = 5 and 20."""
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
    """Region at (delta, h) from two relaxations: the static state survives a small probe
    (rho_0 -> 1) and a flowing state attracts the large one (relax's "large" initial state);
    each final state's slowest rate and distance bound say whether the run resolved it."""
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
