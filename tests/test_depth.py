"""The depth-resolved model (numerics.depth): the mapped operator on a manufactured solution
(order 2 in dx and dsigma), the flux identity J = alpha h^3 A for Eq. (11)'s mode (theory and
quadrature), the time order of both schemes, mass to round-off, h > 0, the frames and bad
input."""

import math

import numpy as np
import pytest
import sympy as sp

from numerics.avalanche.params import AvalancheParams, TriggerSpec
from numerics.depth import layer as L
from numerics.depth.simulator import DepthSimulator, DepthState, initial_state
from numerics.rho import model
from numerics.support import loglog_slope, pairwise_orders
from theory.layer_flux import layer_flux

LX = 40.0


def _params(nx: int, **kw) -> AvalancheParams:
    base = dict(alpha=0.15, beta=0.25, delta0=1.2, h0=3.0, Lx=LX, Ly=4.0, nx=nx, ny=4,
                bc="periodic", check_band=False)
    return AvalancheParams(**{**base, **kw})


# ------------------------------------------------------------------------ theory, quadrature
def test_theory_flux_kernels_give_alpha_h3_A_for_the_mode():
    lf = layer_flux()
    assert lf.ansatz_identity == 1 and lf.flux_from_velocity == 0
    assert sp.simplify(lf.alpha_hat - 2 * (sp.pi**2 - 8) / sp.pi**3) == 0


def test_depth_quadratures_reproduce_the_mode_at_order_4():
    """Simpson's rule: the flux moment of the mode -> A at design order 4; the projection of
    the mode is exact (sin^2 = (1 - cos(pi sigma))/2, cos odd about sigma = 1/2), so its order
    is shown on another profile, 1 - rho = sigma (2 - sigma) e^sigma."""
    nzs = np.array([4, 8, 16, 32])
    flux = [abs(L.flux_moment(L.one_mode(np.array([0.7]), n), n)[0] - 0.7) for n in nzs]
    assert 3.8 < -loglog_slope(nzs, np.array(flux)) < 4.3, flux
    assert all(abs(L.projected_amplitude(L.one_mode(np.array([0.7]), n), n)[0] - 0.7) < 1e-15
               for n in nzs)
    exact = 2 * float(sp.Integral(sp.Symbol("s") * (2 - sp.Symbol("s")) * sp.exp(sp.Symbol("s"))
                                  * sp.sin(sp.pi * sp.Symbol("s") / 2),
                                  (sp.Symbol("s"), 0, 1)).evalf(30))
    amp = [abs(L.projected_amplitude(1 - (lambda s: s * (2 - s) * np.exp(s))(
        L.sigma_nodes(n))[None, :], n)[0] - exact) for n in nzs]
    assert 3.8 < -loglog_slope(nzs, np.array(amp)) < 4.3, amp


# ------------------------------------------------------------------------ mapped operator
GENTLE = sp.Rational(2, 5)  # the amplitude of the gentle surface (h = 3 +- 0.4)


def _manufactured(amplitude=GENTLE, waves: int = 1):
    """rho(x, sigma) and h(x) = 3 + amplitude sin(2 pi waves x / LX), periodic on [0, LX], with
    rho(bed) = 1 and rho_sigma(1) = 0, and the exact lap rho + f(rho, delta0 - beta h_x) from
    sympy in (x, z), z the height above the bed. Its profiles also have
    rho_sigma,sigma,sigma(1) = 0, as the layer's own solutions (even about the surface): the
    reflected ghost node is then O(dsigma^2) at the surface too (for other profiles it is
    O(dsigma) there, and still O(dsigma^2) in the solution:
    test_solution_converges_at_order_2_in_space)."""
    x, zeta, s = sp.symbols("x zeta sigma", real=True)
    k = 2 * sp.pi * waves / LX
    H = 3 + amplitude * sp.sin(k * x)
    Amp = sp.Rational(1, 2) + sp.Rational(3, 10) * sp.cos(k * x)

    def R(xx, ss):
        return 1 - Amp.subs(x, xx) * sp.sin(sp.pi * ss / 2) \
            - sp.Rational(1, 10) * sp.cos(k * xx) * ss * (1 - ss) ** 4

    rt = R(x, zeta / H)
    lap = sp.diff(rt, x, 2) + sp.diff(rt, zeta, 2)
    delta = sp.Rational(6, 5) - sp.Rational(1, 4) * sp.diff(H, x)
    full = (lap + rt * (1 - rt) * (rt - delta)).subs(zeta, s * H)
    return (sp.lambdify((x, s), R(x, s), "numpy"), sp.lambdify(x, H, "numpy"),
            sp.lambdify((x, s), full, "numpy"))


def _operator_errors(manufactured, grids) -> tuple[list, list]:
    rho_f, h_f, rhs_f = manufactured
    errs, dxs = [], []
    for nx, nz in grids:
        p = _params(nx)
        sim = DepthSimulator(p, L.DepthOptions(nz=nz))
        x, s = p.x(), L.sigma_nodes(nz)
        X, S = np.meshgrid(x, s, indexing="ij")
        st = DepthState(0.0, rho_f(X, S) * np.ones_like(X), h_f(x))
        rr, _ = sim.rhs(st)
        errs.append(np.max(np.abs(rr[:, 1:] - rhs_f(X, S)[:, 1:])))
        dxs.append(p.dx)
    return errs, dxs


def test_mapped_operator_converges_at_order_2_on_a_steep_surface():
    """The terrain-following metric on steep surfaces: h from 1 to 5 in 5 and 20 waves over LX,
    max |h_x| = 1.57 and 6.28 (57 and 81 degree faces), at 16, 32, 64 cells per wave: order 2
    at both (1.98 and 1.98; 1.98 at |h_x| = 3.14 too; measured 2026-12-24). The coordinate has
    no slope limit of its own; at the runs' shocks (max |h_x| 13 and 22 in the depth runs at
    A and B, dx = 1/2) what limits it is the cells across the face: its resolution error,
    which the ah-reduction claim measures."""
    for waves, nx0 in ((5, 80), (20, 320)):
        grids = ((nx0, 8), (2 * nx0, 16), (4 * nx0, 32))
        errs, dxs = _operator_errors(_manufactured(2, waves), grids)
        order = loglog_slope(np.array(dxs), np.array(errs))
        assert 1.85 < order < 2.15, (waves, errs, order)


def test_mapped_operator_converges_at_order_2_on_a_manufactured_solution():
    errs, dxs = _operator_errors(_manufactured(), ((20, 8), (40, 16), (80, 32)))
    order = loglog_slope(np.array(dxs), np.array(errs))
    assert 1.85 < order < 2.15, (errs, order)


def _manufactured_normal():
    """A profile with rho_n = 0 on the tilted surface z = 0 (sigma = 1) of the same h(x):
    rho = 1 - A sin(pi sigma/2) + c sigma^2 (sigma - 1), whose rho_sigma(1) = c and rho_x(1) =
    -A', so c = -h h_x A' / (1 + h_x^2) makes (1 + h_x^2)/h rho_sigma = h_x rho_x there."""
    x, zeta, s = sp.symbols("x zeta sigma", real=True)
    k = 2 * sp.pi / LX
    H = 3 + sp.Rational(2, 5) * sp.sin(k * x)
    Amp = sp.Rational(1, 2) + sp.Rational(3, 10) * sp.cos(k * x)
    hx = sp.diff(H, x)
    c = -H * hx * sp.diff(Amp, x) / (1 + hx**2)

    def R(ss):
        return 1 - Amp * sp.sin(sp.pi * ss / 2) + c * ss**2 * (ss - 1)

    rt = R(zeta / H)
    lap = sp.diff(rt, x, 2) + sp.diff(rt, zeta, 2)
    delta = sp.Rational(6, 5) - sp.Rational(1, 4) * hx
    full = (lap + rt * (1 - rt) * (rt - delta)).subs(zeta, s * H)
    return (sp.lambdify((x, s), R(s), "numpy"), sp.lambdify(x, H, "numpy"),
            sp.lambdify((x, s), full, "numpy"))


def test_normal_surface_operator_on_a_manufactured_solution():
    """The "normal" surface (rho_n = 0 on the tilted surface): the operator at order 2 below
    the surface on a profile that satisfies rho_n = 0, and there its ghost node's first-order
    rho_x (upwind) enters divided by dsigma, an O(1) local error at the surface node alone (as
    any perturbed Neumann ghost); the solution it gives converges at order 1
    (test_normal_surface_solution_converges)."""
    rho_f, h_f, rhs_f = _manufactured_normal()
    inner, dxs = [], []
    for nx, nz in ((20, 8), (40, 16), (80, 32)):
        p = _params(nx)
        sim = DepthSimulator(p, L.DepthOptions(nz=nz, surface="normal"))
        x, s = p.x(), L.sigma_nodes(nz)
        X, S = np.meshgrid(x, s, indexing="ij")
        st = DepthState(0.0, rho_f(X, S) * np.ones_like(X), h_f(x))
        inner.append(np.abs(sim.rhs(st)[0] - rhs_f(X, S))[:, 1:-1].max())
        dxs.append(p.dx)
    assert 1.85 < loglog_slope(np.array(dxs), np.array(inner)) < 2.15, inner


def test_normal_surface_solution_converges():
    """Self-convergence of A at t = 3 with the "normal" surface (the gentle trigger of
    test_solution_converges_at_order_2_in_space): at least its design order 1 (observed 2.2,
    2.4: the first-order part carries h_x rho_x, small on this gentle surface), and it differs
    from the flat surface's by more than its own error (the condition acts: 6e-4 against
    4e-5 in L1)."""
    As, flat = [], None
    for nx, nz in ((20, 8), (40, 16), (80, 32), (160, 64)):
        p = _params(nx, trigger=TriggerSpec(a0=0.3, width=8.0, x0_frac=0.5))
        sim = DepthSimulator(p, L.DepthOptions(nz=nz, surface="normal"))
        As.append(sim.run(initial_state(p, sim.options), 3.0, 3.0, dt=0.005).A[-1])
        if nx == 160:
            ref = DepthSimulator(p, L.DepthOptions(nz=nz))
            flat = ref.run(initial_state(p, ref.options), 3.0, 3.0, dt=0.005).A[-1]
    d = [np.mean(np.abs(_restrict(As[k + 1], 2) - As[k])) for k in range(3)]
    assert math.log2(d[1] / d[2]) > 0.9, d
    assert np.mean(np.abs(flat - As[-1])) > 3 * d[2]


def _restrict(f: np.ndarray, n: int) -> np.ndarray:
    """Mean of each n fine cells: the coarse cell's centre value to O(dx^2)."""
    return f.reshape(-1, n).mean(axis=1)


def test_solution_converges_at_order_2_in_space():
    """Self-convergence at t = 3 on (nx, nz) = (20, 8), (40, 16), (80, 32), (160, 64) of a
    gentle trigger (a0 = 0.3, width 8, periodic; dt = 0.005 fixed, time error ~1e-6 below the
    space error). A (the projected rho) at order 2 in max norm; h, as in the A-h model's
    convergence test (tests/test_avalanche_convergence.py (iii)), in L1, where the minmod
    limiter clips the reconstruction to first order in the O(1) cells at each extremum of h:
    pre-asymptotic, its local order rises towards 2 (measured 1.67, 1.84); a first-order flux
    would stay near 1."""
    hs, As = [], []
    for nx, nz in ((20, 8), (40, 16), (80, 32), (160, 64)):
        p = _params(nx, trigger=TriggerSpec(a0=0.3, width=8.0, x0_frac=0.5))
        sim = DepthSimulator(p, L.DepthOptions(nz=nz))
        run = sim.run(initial_state(p, sim.options), 3.0, 3.0, dt=0.005)
        hs.append(run.h[-1])
        As.append(run.A[-1])
    dA = [np.max(np.abs(_restrict(As[k + 1], 2) - As[k])) for k in range(3)]
    dh = [np.mean(np.abs(_restrict(hs[k + 1], 2) - hs[k])) for k in range(3)]
    oA = [math.log2(dA[k] / dA[k + 1]) for k in range(2)]
    oh = [math.log2(dh[k] / dh[k + 1]) for k in range(2)]
    assert all(abs(o - 2) < 0.25 for o in oA), (dA, oA)
    assert oh[1] > 1.6 and oh[1] > oh[0], (dh, oh)


def test_kernel_reaction_is_the_model_f():
    """For a uniform layer with rho = const below the surface the operator is the reaction
    alone at interior nodes away from the bed: f of numerics.rho.model."""
    p = _params(8)
    nz = 8
    sim = DepthSimulator(p, L.DepthOptions(nz=nz))
    rho = np.full((8, nz + 1), 0.4)
    rho[:, 0] = 1.0
    rr, rh = sim.rhs(DepthState(0.0, rho, np.full(8, 3.0)))
    np.testing.assert_allclose(rr[:, 2:], model.f(0.4, 1.2), rtol=1e-13)
    assert np.all(rh == 0)


# ------------------------------------------------------------------------ time, conservation
def _periodic_run(dt: float, scheme: str, t_end: float = 4.0):
    p = _params(40, trigger=TriggerSpec(a0=0.9, width=5.0, x0_frac=0.5))
    sim = DepthSimulator(p, L.DepthOptions(nz=8), scheme=scheme)
    st = initial_state(p, sim.options)
    return sim, sim.run(st, t_end, t_end, dt=dt)


@pytest.mark.parametrize(("scheme", "design"), [("imex-ssp2", 2), ("imex-euler", 1)])
def test_time_order(scheme, design):
    dts = (0.05, 0.025, 0.0125, 0.00625)
    finals = [_periodic_run(dt, scheme)[1] for dt in dts]
    # successive differences: |u(dt) - u(dt/2)| = C dt^p (1 - 2^-p), ratio 2^p
    diffs = [np.max(np.abs(a.h[-1] - b.h[-1]))
             for a, b in zip(finals[:-1], finals[1:], strict=True)]
    orders = pairwise_orders(dts[:-1], diffs)
    assert all(abs(o - design) < 0.2 for o in orders), (diffs, orders)


def test_mass_of_h_is_conserved_to_round_off_and_h_stays_positive():
    sim, run = _periodic_run(None, "imex-ssp2", t_end=30.0)
    rel = np.abs(run.mass - run.mass[0]) / run.mass[0]
    assert rel.max() < 1e-13, rel.max()
    assert run.h.min() > 0 and run.stats["steps"] > 50


def test_a_step_beyond_the_limit_is_refused():
    p = _params(40)
    sim = DepthSimulator(p, L.DepthOptions(nz=8))
    st = initial_state(p, sim.options)
    with pytest.raises(ValueError, match="stability limit"):
        sim.run(st, 1.0, 1.0, dt=10.0)


@pytest.mark.parametrize("frame", L.FRAMES)
def test_frames_agree_on_a_uniform_layer(frame):
    """h uniform and rho uniform in x: no transport term acts (h_t = 0, rho_x = 0), so every
    frame and surface condition gives the chute layer's own evolution."""
    p = _params(8, trigger=TriggerSpec(a0=0.0))
    ref = DepthSimulator(p, L.DepthOptions(nz=8))
    sim = DepthSimulator(p, L.DepthOptions(nz=8, frame=frame, surface="normal"))
    st = DepthState(0.0, L.one_mode(np.full(8, 0.6), 8), np.full(8, 3.0))
    a = ref.run(st, 2.0, 2.0, dt=0.05)
    b = sim.run(st, 2.0, 2.0, dt=0.05)
    np.testing.assert_allclose(b.A, a.A, rtol=0, atol=1e-14)


def test_bad_input_is_refused_with_what_is_valid():
    with pytest.raises(ValueError, match="even number"):
        L.DepthOptions(nz=7)
    with pytest.raises(ValueError, match="frame"):
        L.DepthOptions(frame="lagrangian")
    p = _params(40, trigger=TriggerSpec(a0=1.5))
    with pytest.raises(ValueError, match="a0"):
        initial_state(p, L.DepthOptions())
    with pytest.raises(ValueError, match="scheme"):
        DepthSimulator(_params(40), scheme="rk4")
    with pytest.raises(ValueError, match="local slope"):  # an A-h option, not silently dropped
        DepthSimulator(_params(40, slope_length=4.0))
    DepthSimulator(_params(40, slope_length=2.0))  # <= 2 dx: the local slope itself
    assert math.isclose(L.simpson_weights(8).sum(), 1.0)
