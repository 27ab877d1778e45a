"""numerics.avalanche.diagnostics and numerics.avalanche.classify on synthetic fields whose
answers are known.

* A wedge trace h = h0 - d S, S = sig(dist to upper edge) sig(dist to lower edge) sig(dist to
  front), sig(s) = (1 + tanh(s / w)) / 2: at level h0 - d/2 the edges are exactly the wedge's
  lines away from the corners, so psi is known; tolerances are the interpolation bound of
  the module docstring turned into an angle bound (6 E / L) plus 4 standard errors.
* Moving and expanding Gaussian blobs of A for the edges and their speeds.
* Separate blobs for the secondary-avalanche count, one across the periodic y seam.
* Skewed peaks for the front thickness, with observed orders under refinement.
* Synthetic triangular / uphill / decaying sequences for the classification.
"""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from numerics.avalanche import classify as C
from numerics.avalanche import diagnostics as D

H0 = 3.0
DIP = 0.8


def sig(s, w):
    return 0.5 * (1.0 + np.tanh(s / w))


def wedge(x, y, x_tip, y_c, a_up, a_lo, x_front, w):
    """S in [0, 1]: the wedge between the upper line (angle a_up above the x axis through the
    tip) and the lower line (a_lo below), closed at x_front; edges smoothed over w."""
    X, Y = np.meshgrid(x, y)
    d_up = (X - x_tip) * math.sin(a_up) - (Y - y_c) * math.cos(a_up)
    d_lo = (X - x_tip) * math.sin(a_lo) + (Y - y_c) * math.cos(a_lo)
    return sig(d_up, w) * sig(d_lo, w) * sig(x_front - X, w), X, Y


def wedge_field(dx, a_up, a_lo, w, noise=0.0, seed=0, lx=120.0, ly=80.0):
    grid = D.FieldGrid(dx, dx, periodic_y=True)
    x, y = grid.x(int(round(lx / dx))), grid.y(int(round(ly / dx)))
    S, X, Y = wedge(x, y, 20.0, 40.0, a_up, a_lo, 100.0, w)
    bump = 0.5 * np.exp(-((X - 110.0) ** 2) / 8.0) * sig(20.0 - np.abs(Y - 40.0), 2.0)
    h = H0 - DIP * S + bump
    if noise:
        h = h + noise * np.random.default_rng(seed).standard_normal(h.shape)
    return h, grid


def edge_interp_bound(dy, a, w):
    """dy^2 max|g''| / (8 min|g'|) over the bracketing cell, g = (d/2) tanh(cos(a) u / w)."""
    u = np.linspace(-dy, dy, 2001)
    k = math.cos(a) / w
    g1 = 0.5 * DIP * k / np.cosh(k * u) ** 2
    g2 = DIP * k**2 * np.tanh(k * u) / np.cosh(k * u) ** 2
    return dy**2 * np.max(np.abs(g2)) / (8 * np.min(g1))


# ------------------------------------------------------------------ opening angle
@pytest.mark.parametrize("a_up_deg,a_lo_deg", [(15.0, 15.0), (20.0, 8.0)])
def test_opening_angle_noise_free_within_interpolation_bound(a_up_deg, a_lo_deg):
    a_up, a_lo = math.radians(a_up_deg), math.radians(a_lo_deg)
    h, grid = wedge_field(0.5, a_up, a_lo, w=1.5)
    res = D.trace_opening_angle(h, H0, grid, y_center=40.0)
    e = max(edge_interp_bound(grid.dy, a, 1.5) for a in (a_up, a_lo))
    assert abs(res.psi_deg - (a_up_deg + a_lo_deg)) <= res.bound_deg(e)
    assert res.bound_deg(e) < 0.5  # the bound itself is informative
    assert res.apex == pytest.approx((20.0, 40.0), abs=0.5)


def test_opening_angle_with_noise_within_standard_errors():
    a = math.radians(15.0)
    e = edge_interp_bound(0.5, a, 1.5)
    misses, errs, ses = 0, [], []
    for seed in range(6):
        h, grid = wedge_field(0.5, a, a, w=1.5, noise=0.02 * DIP, seed=seed)
        res = D.trace_opening_angle(h, H0, grid, y_center=40.0, noise=0.02 * DIP)
        assert 0 < res.psi_se_deg < 0.5
        misses += abs(res.psi_deg - 30.0) > res.bound_deg(e) + 3 * res.psi_se_deg
        errs.append(res.psi_deg - 30.0)
        ses.append(res.psi_se_deg)
    assert misses <= 1
    # the standard error matches the scatter over noise realisations (6 samples: the sample
    # standard deviation is within a factor 2.5 of the true one with 97% probability;
    # the seeds are fixed, so the test is deterministic)
    ratio = np.std(errs, ddof=1) / np.mean(ses)
    assert 0.4 < ratio < 2.5


def test_opening_angle_detects_a_wrong_angle():
    """The tolerance is tight enough to tell 30 degrees from 30.2."""
    a = math.radians(15.1)
    h, grid = wedge_field(0.5, a, a, w=1.5)
    res = D.trace_opening_angle(h, H0, grid, y_center=40.0)
    e = edge_interp_bound(0.5, a, 1.5)
    assert abs(res.psi_deg - 30.0) > res.bound_deg(e)


def test_opening_angle_rejects_short_trace():
    edges = D.TraceEdges(np.arange(4.0), np.ones(4), -np.ones(4))
    with pytest.raises(ValueError, match="columns"):
        D.opening_angle(edges)


# ------------------------------------------------------------------ trace
def test_trace_area_of_sharp_wedge():
    """Sharp edges (w << dx): area within half a cell along the perimeter of the triangle."""
    a = math.radians(15.0)
    h, grid = wedge_field(0.5, a, a, w=0.05)
    tr = D.trace(h, H0, grid)
    length = 80.0
    exact = length**2 * math.tan(a)
    assert tr.tol == pytest.approx(DIP / 2, rel=1e-6)
    assert abs(tr.area - exact) <= tr.area_bound
    assert tr.area_bound < 0.05 * exact


def test_trace_ignores_noise_and_is_empty_without_dip():
    rng = np.random.default_rng(1)
    grid = D.FieldGrid(1.0, 1.0)
    h = H0 + 0.01 * rng.standard_normal((40, 60))
    tr = D.trace(h, H0, grid, noise=0.01)
    # no dip: tol = 4 noise and at most a few 4-sigma outliers; largest component is tiny
    assert tr.area <= 2.0
    assert D.trace(np.full((10, 10), H0), H0, grid).area == 0.0


def test_trace_edges_second_order():
    """Edge positions converge at the design order 2 (or better) under refinement."""
    errs = []
    dxs = [1.0, 0.5, 0.25]
    a = math.radians(15.0)
    for dx in dxs:
        h, grid = wedge_field(dx, a, a, w=2.0, lx=120.0, ly=80.0)
        tr = D.trace(h, H0, grid, tol=DIP / 2)
        ed = D.trace_edges(h, tr.level, grid, 40.0)
        sel = ed.valid & (ed.x > 40) & (ed.x < 80)
        exact_up = 40.0 + (ed.x[sel] - 20.0) * math.tan(a)
        exact_lo = 40.0 - (ed.x[sel] - 20.0) * math.tan(a)
        errs.append(
            max(np.abs(ed.upper[sel] - exact_up).max(), np.abs(ed.lower[sel] - exact_lo).max())
        )
        assert errs[-1] <= edge_interp_bound(dx, a, 2.0) + 1e-12
    order = np.polyfit(np.log(dxs), np.log(errs), 1)[0]
    assert order >= 1.8


def test_bad_inputs():
    grid = D.FieldGrid(1.0, 1.0)
    with pytest.raises(ValueError, match="non-finite"):
        D.trace(np.full((5, 5), np.nan), H0, grid)
    with pytest.raises(ValueError, match="2D"):
        D.trace(np.ones(5), H0, grid)
    with pytest.raises(ValueError, match="positive"):
        D.FieldGrid(0.0, 1.0)


# ------------------------------------------------------------------ edges vs time
def blob(grid, shape, xc, yc, sx, sy, amp=1.0):
    X, Y = np.meshgrid(grid.x(shape[1]), grid.y(shape[0]))
    return amp * np.exp(-((X - xc) ** 2) / (2 * sx**2) - (Y - yc) ** 2 / (2 * sy**2))


def test_edges_of_moving_blob():
    grid = D.FieldGrid(0.5, 0.5)
    shape, tol, sx, v = (80, 300), 0.1, 4.0, 0.7
    times = np.array([0.0, 20.0, 40.0, 60.0, 80.0])
    fields = [blob(grid, shape, 30.0 + v * t, 20.0, sx, 3.0) for t in times]
    hist = D.edges_vs_time(fields, times, grid, tol)
    r = sx * math.sqrt(2 * math.log(1 / tol))
    # interpolation bound on the column profile exp(-u^2/2sx^2) around u = r
    u = np.linspace(r - grid.dx, r + grid.dx, 2001)
    m1 = u / sx**2 * np.exp(-(u**2) / (2 * sx**2))
    m2 = np.abs(u**2 / sx**4 - 1 / sx**2) * np.exp(-(u**2) / (2 * sx**2))
    e = grid.dx**2 * m2.max() / (8 * m1.min())
    assert np.all(np.abs(hist.upper - (30.0 + v * times - r)) <= e)
    assert np.all(np.abs(hist.lower - (30.0 + v * times + r)) <= e)
    tt = times - times.mean()
    speed_bound = e * np.abs(tt).sum() / (tt**2).sum()
    assert abs(hist.upper_speed - v) <= speed_bound
    assert abs(hist.lower_speed - v) <= speed_bound
    assert not hist.moves_uphill(30.0, margin=2.0)


def test_expanding_blob_moves_uphill():
    grid = D.FieldGrid(0.5, 0.5)
    shape, times = (80, 300), np.array([10.0, 30.0, 50.0])
    fields = [blob(grid, shape, 60.0 + 0.3 * t, 20.0, 2.0 + 0.4 * t, 3.0) for t in times]
    hist = D.edges_vs_time(fields, times, grid, 0.1)
    assert hist.upper_speed < 0 < hist.lower_speed
    assert hist.moves_uphill(60.0, margin=2.5)
    ext = D.avalanche_extent(fields[0], grid, 0.1)
    assert ext.y_min == pytest.approx(20.0 - 3.0 * math.sqrt(2 * math.log(10)), abs=0.01)


def test_stationary_blob_uphill_of_trigger_does_not_move_uphill():
    grid = D.FieldGrid(0.5, 0.5)
    times = np.array([10.0, 30.0, 50.0])
    fields = [blob(grid, (80, 300), 40.0, 20.0, 4.0, 3.0) for _ in times]
    hist = D.edges_vs_time(fields, times, grid, 0.1)
    assert hist.upper[-1] < 60.0 - 2.5  # ends uphill of the trigger at x = 60 ...
    assert not hist.moves_uphill(60.0, margin=2.5)  # ... but never moved
    assert abs(hist.upper_speed) < 1e-9


def test_extent_of_h_deviation():
    grid = D.FieldGrid(1.0, 1.0)
    h = H0 - 0.5 * blob(grid, (40, 100), 50.0, 20.0, 5.0, 5.0)
    ext = D.avalanche_extent(h, grid, 0.05, reference=H0)
    r = 5.0 * math.sqrt(2 * math.log(10))
    assert ext.upper == pytest.approx(50.0 - r, abs=0.1)
    assert ext.lower == pytest.approx(50.0 + r, abs=0.1)


# ------------------------------------------------------------------ front thickness
def skew_peak(X, Y, xp, yp):
    u, v = X - xp, Y - yp
    return 0.7 * np.exp(-(u**2 / 8 + v**2 / 4.5)) * (1 + 0.3 * u + 0.1 * v)


def test_front_thickness_orders():
    dxs = [0.4, 0.2, 0.1]
    e_loc, e_top = [], []
    for dx in dxs:
        el = et = 0.0
        grid = D.FieldGrid(dx, dx, periodic_y=False)
        x, y = grid.x(int(20 / dx)), grid.y(int(20 / dx))
        X, Y = np.meshgrid(x, y)
        for off in np.linspace(0.0, 1.0, 7):
            xp, yp = 10 + off * dx, 10 + 0.37 * off * dx
            best = minimize(
                lambda p, xp=xp, yp=yp: -skew_peak(p[0], p[1], xp, yp),
                [xp, yp],
                method="Nelder-Mead",
                options={"xatol": 1e-12, "fatol": 1e-15},
            )
            f = D.front_thickness(H0 + skew_peak(X, Y, xp, yp), H0, grid)
            el = max(el, math.hypot(f.x - best.x[0], f.y - best.x[1]))
            et = max(et, abs(f.thickness + best.fun))
        e_loc.append(el)
        e_top.append(et)
    assert np.polyfit(np.log(dxs), np.log(e_loc), 1)[0] >= 1.8
    assert np.polyfit(np.log(dxs), np.log(e_top), 1)[0] >= 2.8


def test_front_thickness_of_wedge_bump():
    h, grid = wedge_field(0.5, math.radians(15), math.radians(15), w=1.5)
    f = D.front_thickness(h, H0, grid)
    assert f.thickness == pytest.approx(0.5, abs=1e-3)
    assert f.x == pytest.approx(110.0, abs=0.05)


# ------------------------------------------------------------------ secondary avalanches
def test_secondary_avalanches_counted_behind_main_front():
    grid = D.FieldGrid(1.0, 1.0, periodic_y=True)
    shape = (60, 200)
    A = blob(grid, shape, 150.0, 30.0, 10.0, 10.0)  # main
    A += blob(grid, shape, 60.0, 30.0, 2.0, 2.0, 0.8)  # secondary, behind
    A += blob(grid, shape, 90.0, 0.0, 2.0, 2.0, 0.8)  # secondary across the y seam ...
    A += blob(grid, shape, 90.0, 60.0, 2.0, 2.0, 0.8)  # ... (its periodic image)
    A += blob(grid, shape, 190.0, 30.0, 1.5, 1.5, 0.6)  # ahead of the main front: not behind
    A[10, 20] = 0.9  # one hot cell: below min_cells
    comps = D.active_components(A, grid, a_tol=0.1, min_cells=4)
    assert len(comps.components) == 5
    main = comps.components[comps.main]
    assert main.x_centroid == pytest.approx(150.0, abs=0.01)
    assert comps.n_secondary == 2
    seam = [c for c in comps.secondary if abs(c.x_centroid - 90.0) < 1]
    assert len(seam) == 1 and min(seam[0].y_centroid, 60 - seam[0].y_centroid) < 0.01
    # without periodicity the seam blob falls apart into two
    open_y = D.active_components(A, D.FieldGrid(1.0, 1.0, periodic_y=False), 0.1)
    assert open_y.n_secondary == 3


def test_no_active_cells():
    comps = D.active_components(np.zeros((10, 10)), D.FieldGrid(1.0, 1.0), 0.1)
    assert comps.main is None and comps.n_secondary == 0


# ------------------------------------------------------------------ classification
GRID = D.FieldGrid(1.0, 1.0)
SHAPE = (100, 240)
XT, YT = 60.0, 50.0
TIMES = [20.0, 40.0, 60.0, 80.0]


def triangular_sequence(v=1.5, half_angle=15.0):
    x, y = GRID.x(SHAPE[1]), GRID.y(SHAPE[0])
    a = math.radians(half_angle)
    out = []
    for t in TIMES:
        xf = XT + v * t
        S, X, Y = wedge(x, y, XT, YT, a, a, xf, 1.5)
        band = np.exp(-((X - xf) ** 2) / 18.0)
        wide, _, _ = wedge(x, y, XT, YT, a, a, xf + 10.0, 1.5)
        out.append((H0 - DIP * S + 0.4 * band * wide, band * wide))
    return out


def uphill_sequence():
    out = []
    X, Y = np.meshgrid(GRID.x(SHAPE[1]), GRID.y(SHAPE[0]))
    for t in TIMES:
        up, down, half = XT - 0.4 * t, XT + 1.2 * t, 0.5 * t
        region = sig(X - up, 1.5) * sig(down - X, 1.5) * sig(half - np.abs(Y - YT), 1.5)
        out.append((H0 - DIP * region, region))
    return out


def decaying_sequence(tau=10.0):
    out = []
    for t in TIMES:
        A = blob(GRID, SHAPE, XT, YT, 3.0, 3.0, math.exp(-t / tau))
        out.append((H0 - 0.01 * A, A))
    return out


def test_classify_triangular():
    ev = C.classify_evidence(triangular_sequence(), TIMES, GRID, H0, (XT, YT))
    assert ev.kind is C.AvalancheType.TRIANGULAR, ev.reason
    assert ev.width_linear
    assert ev.edges.upper_speed > 0 and ev.edges.lower_speed > 0
    assert np.all(ev.edges.upper >= XT - ev.margin)


def test_classify_uphill_and_none():
    assert C.classify(uphill_sequence(), TIMES, GRID, H0, (XT, YT)) == "uphill"
    assert C.classify(decaying_sequence(), TIMES, GRID, H0, (XT, YT)) is C.AvalancheType.NONE
    # slow decay: still active at the end, but the active area only shrinks
    slow = C.classify_evidence(decaying_sequence(50.0), TIMES, GRID, H0, (XT, YT))
    assert slow.kind is C.AvalancheType.NONE and slow.active_area[-1] > 0
    zeros = [(np.full(SHAPE, H0), np.zeros(SHAPE))] * 2
    assert C.classify(zeros, [0.0, 1.0], GRID, H0, (XT, YT)) is C.AvalancheType.NONE


def test_classify_margin_decides():
    """An upper edge that creeps uphill by less than the margin stays 'triangular'; a larger
    margin than the uphill excursion turns an uphill case into triangular (criteria bite)."""
    seq = uphill_sequence()
    assert C.classify(seq, TIMES, GRID, H0, (XT, YT), margin=100.0) is C.AvalancheType.TRIANGULAR


def test_classify_rejects_bad_times():
    with pytest.raises(ValueError, match="increase"):
        C.classify(triangular_sequence()[:2], [1.0, 1.0], GRID, H0, (XT, YT))


def test_summary_is_json_ready():
    import json

    h, A = triangular_sequence()[-1]
    out = D.summary(h, A, H0, GRID, (XT, YT), a_tol=0.1)
    json.dumps(out)
    assert out["psi_deg"] == pytest.approx(30.0, abs=1.0)
    assert out["n_secondary"] == 0
    assert out["front_thickness"] > 0


def test_classify_warns_when_trace_does_not_widen():
    """Downhill-only motion with a trace of constant width: 'triangular' with a warning."""
    seq = []
    for t in TIMES:
        A = blob(GRID, SHAPE, XT + 10.0 + 1.5 * t, YT, 3.0, 3.0 + 0.05 * t)
        seq.append((H0 - DIP * blob(GRID, SHAPE, XT + 1.5 * t, YT, 4.0, 6.0), A))
    with pytest.warns(UserWarning, match="widen linearly"):
        ev = C.classify_evidence(seq, TIMES, GRID, H0, (XT, YT))
    assert ev.kind is C.AvalancheType.TRIANGULAR and not ev.width_linear


def test_opening_angle_from_growth_agrees_with_edge_fit():
    """W' = 2 V tan(psi/2) on the synthetic triangular sequence (psi = 30 deg, V = 1.5).
    Cell-counted widths are off by at most dy each, so the slope of W is off by at most
    dy sum|t - tbar| / Stt; the angle bound follows by the derivative of 2 atan(W'/2V)."""
    seq = triangular_sequence(v=1.5, half_angle=15.0)
    g = D.opening_angle_from_growth(seq, TIMES, GRID, H0, a_tol=0.1)
    assert g.front_speed == pytest.approx(1.5, abs=1e-3)
    tt = np.asarray(TIMES) - np.mean(TIMES)
    dw = GRID.dy * np.abs(tt).sum() / (tt**2).sum()
    r = math.tan(math.radians(15.0))
    bound = math.degrees(2 * (dw / 3.0) / (1 + r**2))
    assert abs(g.psi_deg - 30.0) <= bound
    edge = D.trace_opening_angle(seq[-1][0], H0, GRID, YT)
    assert abs(edge.psi_deg - g.psi_deg) <= bound + edge.psi_se_deg
    with pytest.raises(ValueError, match="3 snapshots"):
        D.opening_angle_from_growth(seq[:2], TIMES[:2], GRID, H0, a_tol=0.1)


def test_cell_centred_grid_and_state_objects():
    grid = D.FieldGrid.cell_centred(400.0, 200.0, 1200, 600)
    assert grid.x(1200)[[0, -1]] == pytest.approx([1 / 6, 400 - 1 / 6])
    assert grid.y(600)[0] == pytest.approx(1 / 6)

    class State:
        def __init__(self, h, A):
            self.h, self.A = h, A

    seq = [State(h, A) for h, A in uphill_sequence()]
    assert C.classify(seq, TIMES, GRID, H0, (XT, YT)) is C.AvalancheType.UPHILL


def test_separate_trigger_dip_does_not_enter_the_fit():
    """A round dip behind the tip (the trigger's hole) is a separate component: with the
    trace mask its columns carry no edges and psi stays within the bound."""
    a = math.radians(15.0)
    h, grid = wedge_field(0.5, a, a, w=1.5)
    X, Y = np.meshgrid(grid.x(h.shape[1]), grid.y(h.shape[0]))
    h = h - DIP * sig(4.0 - np.hypot(X - 8.0, Y - 40.0), 1.0)
    tr = D.trace(h, H0, grid)
    with_mask = D.trace_edges(h, tr.level, grid, 40.0, mask=tr.mask)
    raw = D.trace_edges(h, tr.level, grid, 40.0)
    assert np.isfinite(raw.upper[(raw.x > 5) & (raw.x < 11)]).all()
    assert not with_mask.valid[with_mask.x < 19].any()
    res = D.opening_angle(with_mask)
    assert abs(res.psi_deg - 30.0) <= res.bound_deg(edge_interp_bound(0.5, a, 1.5))


def test_curvature_flags_curved_edges():
    """Straight wedge: the two halves agree within the bound; edges y = +-c (x - x_tip)^1.5
    (a trace that widens faster downstream): the front half is clearly wider-angled."""
    a = math.radians(15.0)
    h, grid = wedge_field(0.5, a, a, w=1.5)
    res = D.trace_opening_angle(h, H0, grid, 40.0)
    e = edge_interp_bound(0.5, a, 1.5)
    assert abs(res.curvature_deg) <= 2 * 2 * res.bound_deg(e)  # halves: L/2 each
    X, Y = np.meshgrid(grid.x(h.shape[1]), grid.y(h.shape[0]))
    half_width = 0.004 * np.clip(X - 20.0, 0, None) ** 1.5
    S = sig(half_width - np.abs(Y - 40.0), 1.5) * sig(100.0 - X, 1.5)
    curved = D.trace_opening_angle(H0 - DIP * S, H0, grid, 40.0)
    assert curved.curvature_deg > 10 * curved.bound_deg(e)
    assert curved.psi_halves_deg[0] < curved.psi_deg < curved.psi_halves_deg[1]


def test_static_islands_inside_a_flowing_zone():
    """A flowing disc with a spot at rest inside has one island; the disc alone has none,
    and a layer at rest everywhere has none (its rest region touches the x boundaries)."""
    g = D.FieldGrid(1.0, 1.0, periodic_y=True)
    y, x = np.mgrid[0:40, 0:60]
    r2 = (x - 30.0) ** 2 + (y - 20.0) ** 2
    A = np.where(r2 < 15**2, 0.8, 0.0)
    assert D.static_islands(A, g, 0.02).n == 0
    A[(x - 33) ** 2 + (y - 20) ** 2 < 9] = 0.0
    isl = D.static_islands(A, g, 0.02)
    assert isl.n == 1 and isl.cells[0] == int(((x - 33) ** 2 + (y - 20) ** 2 < 9).sum())
    assert isl.centroids[0] == pytest.approx((33.0, 20.0))
    assert D.static_islands(np.zeros((40, 60)), g, 0.02).n == 0
    # a band flowing across the whole periodic y: the rest regions on both sides touch x ends
    band = np.where((x > 20) & (x < 40), 0.8, 0.0)
    assert D.static_islands(band, g, 0.02).n == 0
