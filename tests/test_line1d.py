"""1D avalanches (verification.studies.line1d): the stripe trigger of the A-h model, the A-h
model in 1D at points A and B, and the measurements on hand-made traces, including traces
built to be each type and traces built to miss each type by a little (a measurement must be
able to say no)."""

import dataclasses
import math

import numpy as np
import pytest

from numerics import avalanche as av
from numerics.avalanche.params import GRID_MIN
from numerics.avalanche.simulator import initial_state
from verification.studies import line1d as L

# ------------------------------------------------------------------ the stripe trigger


def test_stripe_trigger_is_uniform_in_y_and_default_unchanged():
    base = dict(Lx=40.0, Ly=8.0, nx=40, ny=8, check_band=False)
    p = av.AvalancheParams.point_A(**base)
    assert p.trigger.stripe is False and "stripe" not in p.as_dict()["trigger"]
    s = initial_state(p)  # the localized bump, as before
    x, y = p.x(), p.y()
    r2 = (x[None, :] - 10.0) ** 2 + (y[:, None] - 4.0) ** 2
    assert np.array_equal(s.A, np.exp(-r2 / 25.0))
    q = av.AvalancheParams.point_A(**base, trigger=av.TriggerSpec(a0=0.7, width=3.0,
                                                                    stripe=True))
    assert q.as_dict()["trigger"]["stripe"] is True
    a = initial_state(q).A
    assert np.all(a == a[:1])  # every row the same, bit for bit
    ref = 0.7 * np.exp(-((x - 10.0) ** 2) / 9.0)
    ref[ref < 1e-100] = 0.0
    assert np.array_equal(a[0], ref)
    with pytest.raises(ValueError, match="stripe must be a bool"):
        av.TriggerSpec(stripe="yes")
    assert av.TriggerSpec(stripe=np.bool_(True)).stripe is True


def test_line_params_and_bad_input():
    p = av.AvalancheParams.point_A(Lx=100.0, nx=200)
    q = L.line_params(p)
    assert (q.ny, q.dy, q.dx, q.trigger.stripe) == (1, 0.5, 0.5, True)
    with pytest.raises(ValueError, match="inflow-outflow"):
        L.ah_trace(dataclasses.replace(p, bc="periodic"), 10.0, 1.0, cache=False)
    with pytest.raises(ValueError, match="every"):
        L.frame_times(10.0, 20.0)
    assert L.frame_times(1.0, 0.3) == (0.0, 0.3, 0.6, 0.9, 1.0)


def test_one_row_is_bitwise_the_row_of_a_grid_min_run():
    """line_params' single row (periodic in y: its own neighbour) against the same problem on
    GRID_MIN rows, every scheme: the y differences vanish exactly in both."""
    from numerics.avalanche.simulator import Simulator, initial_state

    q = L.line_params(av.AvalancheParams.point_A(Lx=60.0, nx=120))
    wide = dataclasses.replace(q, ny=GRID_MIN, Ly=GRID_MIN * q.dx)
    for scheme in ("if-ssprk2-s3", "if-euler", "euler"):
        one = Simulator(q, scheme).run(initial_state(q), 8.0, (4.0, 8.0))
        four = Simulator(wide, scheme).run(initial_state(wide), 8.0, (4.0, 8.0))
        assert one.n_steps == four.n_steps
        for k in range(GRID_MIN):
            assert np.array_equal(one.A[:, 0], four.A[:, k]), scheme
            assert np.array_equal(one.h[:, 0], four.h[:, k]), scheme
    with pytest.raises(ValueError, match="ny = 1 for a problem uniform in y"):
        dataclasses.replace(q, ny=2)


# ------------------------------------------------------------------ the A-h model in 1D


@pytest.fixture(scope="module")
def trace_A():
    """Point A, dx = 1, Lx = 200, default trigger (a0 = 1, width 5 at x = 50), to t = 60."""
    return L.ah_trace(av.AvalancheParams.point_A(Lx=200.0, nx=200), 60.0, 2.0, cache=False)


@pytest.fixture(scope="module")
def trace_B():
    """Point B, dx = 1, Lx = 200, default trigger, to t = 100."""
    return L.ah_trace(av.AvalancheParams.point_B(Lx=200.0, nx=200), 100.0, 2.0, cache=False)


def test_point_A_in_1d_runs_downhill_only(trace_A):
    assert trace_A.A.shape == (31, 200) and trace_A.meta["model"] == "A-h"
    m = L.measure(trace_A)
    assert m.kind == "triangular"
    # the front runs downhill (1.02 +- 0.01 over t = 30 .. 60) and keeps the pulse alive
    assert 0.9 < m.front_speed < 1.15 and m.front_speed_se < 0.05
    assert m.lower[-1] > 110 and m.active_length[-1] > 20
    # no uphill motion: the edge spreads 3 cells while the trigger collapses (t ~ 8), then
    # follows the pulse downhill (0.67 per unit time)
    assert m.upper_travel < 4.0 < m.margin
    assert m.upper_speed > 0.5 and m.upper_end > trace_A.x_trigger + 30
    # a trace at rest behind the pulse, a pile-up at its front; mass conserved
    assert 1.85 < m.h_min < 1.95 and abs(m.h_min_x - trace_A.x_trigger) < 5
    assert 5.5 < m.front_height < 6.5 and m.lower[-1] - 5 < m.front_height_x < m.lower[-1]
    assert abs(m.mass_net) < 1e-4 * m.mass_deficit
    assert m.mass_deficit == pytest.approx(m.mass_surplus, rel=1e-6)


def test_point_B_in_1d_runs_uphill_then_fills_the_layer(trace_B):
    early = L.measure(trace_B.until(70.0))
    assert early.kind == "uphill"
    assert early.upper_speed == pytest.approx(-0.49, abs=0.02)
    assert early.upper_speed_se < 0.01 and early.upper_travel > 30
    assert early.front_speed == pytest.approx(1.67, abs=0.1)
    m = L.measure(trace_B)  # t = 100: the flow has reached both ends
    assert m.kind == "whole-layer" and 80 < m.t_whole <= 100
    assert math.isnan(m.h_min)  # nothing at rest behind the front


def test_point_B_in_1d_with_a_weak_trigger_runs_downhill_only():
    """At point B the 1D type depends on the trigger: a0 = 0.125 nucleates a pulse that runs
    downhill only (the uphill type needs a0 above ~0.17-0.18 at width 5, dx = 1)."""
    p = av.AvalancheParams.point_B(Lx=200.0, nx=200, trigger=av.TriggerSpec(a0=0.125))
    m = L.measure(L.ah_trace(p, 100.0, 2.0, cache=False))
    assert m.kind == "triangular" and m.upper_speed > 0.2 and m.front_speed > 0.5


def test_ah_trace_through_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path))
    p = av.AvalancheParams.point_A(Lx=40.0, nx=40)
    a = L.ah_trace(p, 4.0, 1.0)
    b = L.ah_trace(p, 4.0, 1.0)
    assert not a.meta["from_cache"] and b.meta["from_cache"]
    assert np.array_equal(a.A, b.A) and np.array_equal(a.h, b.h)
    assert np.array_equal(a.A, L.ah_trace(p, 4.0, 1.0, cache=False).A)  # deterministic
    assert len(list(tmp_path.glob("line1d-*.npz"))) == 1


def test_margin_exceeds_the_triggers_own_spreading():
    """The pre-stated uphill margin (5 cells + width = 10) against the 1D spreading of the
    same trigger below h_s (1.48 at point A, dx = 1)."""
    p = av.AvalancheParams.point_A(Lx=200.0, nx=200)
    s = L.spreading_travel(p, cache=False)
    assert 1.3 < s < 1.7
    assert s < L.MARGIN_CELLS * p.dx + p.trigger.width


# ------------------------------------------------------------------ hand-made traces
X = np.arange(200) + 0.5
T = np.arange(0.0, 41.0, 1.0)
H0 = 3.0


def _trace(A, h=None, x_trigger=50.0, width=5.0):
    h = np.full_like(A, H0) if h is None else h
    return L.Trace1D(T[: A.shape[0]], X, A, h, H0, 1.0, x_trigger, width, {"model": "test"})


def _plateau(up, lo, amp=0.8):
    """A = amp between up + 2 and lo - 2; across each edge A runs linearly from 0 to 2 A_TOL
    over 4 cells (a jump to amp inside): the A_TOL crossings lie exactly at up and lo."""
    a = np.where((X > up + 2) & (X < lo - 2), amp, 0.0)
    for c, sign in ((up, 1.0), (lo, -1.0)):
        band = np.abs(X - c) <= 2
        a[band] = L.A_TOL * (1 + sign * (X[band] - c) / 2)
    return a


def test_edges_by_linear_interpolation():
    up, lo = L.edges(_plateau(60.3, 80.7), X, L.A_TOL)
    assert up == pytest.approx(60.3, abs=1e-12) and lo == pytest.approx(80.7, abs=1e-12)
    assert all(math.isnan(e) for e in L.edges(np.zeros(200), X, L.A_TOL))
    a = np.zeros(200)
    a[-3:] = 1.0
    assert L.edges(a, X, L.A_TOL)[1] == X[-1]  # inside at the end: the cell centre


def test_measure_triangular_front_speed_and_profile():
    v, c = 1.3, 60.0
    A = np.array([_plateau(c - 5 + 0.7 * t, c + 5 + v * t) for t in T])
    h = np.full_like(A, H0)
    # a trace 2.0 deep behind, a Gaussian pile-up of height 2 centred on the front
    for k, t in enumerate(T):
        front = c + 5 + v * t
        h[k] = H0 + 2.0 * np.exp(-((X - front) ** 2) / 9.0)
        h[k][(X > 50) & (X < c - 10 + 0.7 * t)] = 2.0
    m = L.measure(_trace(A, h))
    assert m.kind == "triangular"
    assert m.front_speed == pytest.approx(v, abs=1e-9) and m.front_speed_se < 1e-9
    assert (m.front.t_from, m.front.t_to, m.front.n) == (20.0, 40.0, 21)
    assert m.upper_speed == pytest.approx(0.7, abs=1e-9)
    assert np.allclose(m.lower, c + 5 + v * T, atol=1e-9)
    assert m.upper_travel < 0 and m.t_outflow is None and m.t_ref == 40.0
    assert m.h_min == 2.0 and 50 < m.h_min_x < c - 10 + 0.7 * 40
    front = c + 5 + v * 40
    assert m.front_height == pytest.approx(2.0, abs=0.05)
    assert m.front_height_x == pytest.approx(front, abs=0.1)
    dh = h[-1] - H0
    assert m.mass_deficit == pytest.approx(-dh[dh < 0].sum())
    assert m.mass_surplus == pytest.approx(dh[dh > 0].sum())


def test_measure_uphill_and_its_margin_says_no():
    """An upper edge that runs uphill at 0.5 is 'uphill'; the same trace stopped short of the
    margin (10 = 5 cells + width 5) beyond the start is not."""
    A = np.array([_plateau(50 - 0.5 * t, 60 + 1.0 * t) for t in T])
    m = L.measure(_trace(A))
    assert m.kind == "uphill" and m.upper_speed == pytest.approx(-0.5, abs=1e-9)
    assert m.upper_travel == pytest.approx(20.0, abs=1e-9) and m.margin == 10.0
    short = np.array([_plateau(50 - min(0.5 * t, 9.0), 60 + 1.0 * t) for t in T])
    ms = L.measure(_trace(short))
    assert ms.kind == "triangular" and ms.upper_travel == pytest.approx(9.0, abs=1e-9)
    assert L.measure(_trace(short), margin=8.0).kind == "uphill"  # a narrower margin: yes


def test_measure_none_when_activity_dies_or_decays():
    dying = np.array([math.exp(-t / 5) * _plateau(55, 65) for t in T])
    m = L.measure(_trace(dying))
    assert m.kind == "none" and "no active cells" in m.reason
    assert math.isnan(m.front_speed) and m.active_length[-1] == 0
    # alive to the end but losing A: still no avalanche
    decaying = np.array([(1 - 0.015 * t) * _plateau(55 + t, 65 + t) for t in T])
    md = L.measure(_trace(decaying))
    assert md.kind == "none" and "decaying" in md.reason
    # the same pulse holding its amplitude is one (falsifier of the decay rule)
    steady = np.array([_plateau(55 + t, 65 + t) for t in T])
    assert L.measure(_trace(steady)).kind == "triangular"


def test_measure_whole_layer_and_just_short_of_it():
    grow = np.array([_plateau(50 - 2.0 * t, 60 + 4.0 * t) for t in T])
    m = L.measure(_trace(grow))
    assert m.kind == "whole-layer" and m.t_whole is not None and m.t_whole < 40
    # the active set stops 5 cells short of the inflow: uphill, not the whole layer
    short = np.array([_plateau(max(50 - 2.0 * t, 9.0), 60 + 4.0 * t) for t in T])
    ms = L.measure(_trace(short))
    assert ms.kind == "uphill" and ms.t_whole is None


def test_measure_front_leaving_the_domain_is_not_decay():
    """A pulse that runs out through x = 200 leaves nothing active at the end: the frames
    judged stop when its front reaches the outflow, so it is no 'none'."""
    A = np.array([_plateau(60 + 5.0 * t, 80 + 5.0 * t) for t in T])
    m = L.measure(_trace(A))
    assert m.active_length[-1] == 0 and m.kind == "triangular"
    assert m.t_outflow == 23.0 and m.t_ref == 22.0  # 80 + 5 t >= 200 - OUTFLOW_MARGIN
    assert m.front_speed == pytest.approx(5.0, abs=1e-9)


def test_trace_validation_and_file(tmp_path):
    A = np.zeros((3, 200))
    with pytest.raises(ValueError, match="n_t, n_x"):
        L.Trace1D(T[:3], X, A[:, :10], A + H0, H0, 1.0, 50.0, 5.0)
    with pytest.raises(ValueError, match="spaced"):
        L.Trace1D(T[:3], X ** 1.01, A, A + H0, H0, 1.0, 50.0, 5.0)
    with pytest.raises(ValueError, match="increasing"):
        L.Trace1D(T[:3][::-1], X, A, A + H0, H0, 1.0, 50.0, 5.0)
    tr = _trace(np.array([_plateau(55 + t, 65 + t) for t in T[:5]]))
    assert not tr.A.flags.writeable
    back = L.Trace1D.load(tr.save(tmp_path / "tr.npz"))
    assert np.array_equal(back.A, tr.A) and back.meta == {"model": "test"}
    assert (back.h0, back.dx, back.x_trigger, back.trigger_width) == (H0, 1.0, 50.0, 5.0)
    with np.load(tmp_path / "tr.npz", allow_pickle=False) as z:
        assert set(z.files) == {"t", "x", "A", "h", "meta"}


# ------------------------------------------------------------------ threshold


def _runner(threshold):
    """A synthetic model: a pulse that holds (a0 >= threshold) or dies (below)."""
    calls = []

    def run(a0):
        calls.append(a0)
        decay = 0.0 if a0 >= threshold else 0.2
        return _trace(np.array([math.exp(-decay * t) * _plateau(55 + t, 65 + t) for t in T]))

    return run, calls


def test_nucleation_threshold_brackets_the_known_value():
    run, calls = _runner(0.37)
    th = L.nucleation_threshold(run, 0.0, 1.0, 1e-3)
    assert th.lo < 0.37 <= th.hi and th.hi - th.lo <= 1e-3
    assert th.a0 == pytest.approx(0.37, abs=th.error)
    assert th.n_runs == len(calls) == 2 + 10  # the ends, then ten halvings of 1 to < 1e-3
    assert dict(th.tries)[0.0] == "none" and dict(th.tries)[1.0] == "triangular"


def test_nucleation_threshold_refuses_a_bad_bracket():
    run, _ = _runner(0.37)
    with pytest.raises(ValueError, match="does not bracket.*a0 = 0.5 gives 'triangular'"):
        L.nucleation_threshold(run, 0.5, 1.0, 1e-3)
    with pytest.raises(ValueError, match="does not bracket.*a0 = 0.3 gives 'none' \\(must be"):
        L.nucleation_threshold(run, 0.0, 0.3, 1e-3)
    with pytest.raises(ValueError, match="a0_lo < a0_hi"):
        L.nucleation_threshold(run, 1.0, 0.5, 1e-3)
    with pytest.raises(ValueError, match="tol"):
        L.nucleation_threshold(run, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="kinds"):
        L.nucleation_threshold(run, 0.0, 1.0, 1e-3, kinds=("balloon",))
