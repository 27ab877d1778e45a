"""The secondary-front detector (numerics.avalanche.fronts) on synthetic fields: a flowing zone
with its main front, and behind it a ridge that moves (a secondary avalanche), one that stays
(a stopped ridge), or none."""

from __future__ import annotations

import numpy as np
import pytest

from numerics.avalanche import fronts as F

LX, LY, H0 = 200, 100, 5.0
GRID = F.Grid(1.0, 1.0)
TIMES = np.arange(0.0, 21.0, 2.0)


def _zone(ridge_x: float | None, ridge_a: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """(h, A): flowing zone 20 < x < 180 (A = 0.5, h = 3) with its main front, a ridge of 12
    at x = 175, and optionally a ridge of 3 at ``ridge_x`` (mid-width, 20 wide in y) with A =
    ``ridge_a`` on it."""
    x = np.arange(LX) + 0.5
    y = (np.arange(LY) + 0.5)[:, None]
    inside = (x > 20) & (x < 180)
    A = np.where(inside, 0.5, 0.0) * np.ones((LY, 1))
    h = np.where(inside, 3.0, H0) + 12.0 * np.exp(-((x - 175) / 3.0) ** 2) * inside
    h = h * np.ones((LY, 1))
    if ridge_x is not None:
        bump = 3.0 * np.exp(-((x - ridge_x) / 2.0) ** 2 - ((y - 50) / 10.0) ** 2)
        h = h + bump
        A = np.where(bump > 0.1, ridge_a, A)
    return h, A


def _frames(xs, ridge_a: float = 0.8) -> list[F.Frame]:
    return [F.frame_structures(t, *_zone(x, ridge_a), H0, GRID)
            for t, x in zip(TIMES, xs, strict=True)]


def test_moving_ridge_is_a_secondary_avalanche():
    s = F.summarize(_frames(60.0 + 2.0 * TIMES), LY)
    assert (s["n_secondary"], s["n_stopped"]) == (1, 0)
    tr = s["tracks"][0]
    assert tr["n_frames"] == TIMES.size
    assert tr["speed"] == pytest.approx(2.0, abs=0.05)
    assert tr["y_mean"] == pytest.approx(50.0, abs=0.5)


def test_flow_around_is_the_ring_of_flowing_cells():
    """Against a brute-force ring on the whole field (every cell's distance to every ridge
    cell), for ridges away from and across the periodic y seam."""
    for y_shift in (0, 45):
        h, A = (np.roll(f, y_shift, axis=0) for f in _zone(60.0))
        (s,) = F.frame_structures(0.0, h, A, H0, GRID).candidates
        R = F.ridge_prominence(h, int(F.RIDGE_WINDOW))
        ii, jj = np.nonzero((R > F.ridge_threshold(h, H0)[0]) & (np.abs(np.arange(LX) - 60)
                                                                 < 15))
        yy, xx = np.mgrid[0:LY, 0:LX]
        dy = np.abs(yy[..., None] - ii)
        d = np.hypot(xx[..., None] - jj, np.minimum(dy, LY - dy)).min(axis=-1)
        ring = (d <= F.FLOW_RING) & (d > 0) & (A > F.A_TOL)
        assert s.a_around == pytest.approx(A[ring].mean(), rel=1e-12)
        assert 0.5 < s.a_around < s.a_mean  # part of the A = 0.8 patch lies in the ring


def test_ridge_carried_by_the_flow_is_not_an_avalanche_of_its_own():
    """A moving ridge with no more flow on it than around it (issue 21: 'flows' against the
    surrounding flow); under the rule before, A > A_TOL, it counted."""
    s = F.summarize(_frames(60.0 + 2.0 * TIMES, ridge_a=0.5), LY)
    assert (s["n_secondary"], s["n_stopped"], s["n_secondary_absolute"]) == (0, 1, 1)
    assert s["tracks"][0]["a_contrast"] == pytest.approx(0.0, abs=1e-12)


def test_unknown_flow_rule_is_refused():
    tr = F.track(_frames(60.0 + 2.0 * TIMES), LY)[0]
    with pytest.raises(ValueError, match="flows must be one of"):
        F.classify(tr, "relative")


def test_fixed_ridge_is_a_stopped_island():
    s = F.summarize(_frames([80.0] * TIMES.size), LY)
    assert (s["n_secondary"], s["n_stopped"]) == (0, 1)
    assert abs(s["tracks"][0]["displacement"]) < 0.5


def test_ridge_at_rest_does_not_flow():
    frames = [F.frame_structures(t, *_zone(60.0 + 2.0 * t, ridge_a=0.0), H0, GRID)
              for t in TIMES]
    s = F.summarize(frames, LY)
    assert (s["n_secondary"], s["n_stopped"]) == (0, 1)
    assert s["max_islands"] == 1  # the ridge at rest is an island inside the zone


def test_no_ridge_gives_nothing_but_the_main_front():
    frames = _frames([None] * TIMES.size)
    assert all(len(f.structures) == 1 and f.structures[0].main for f in frames)
    s = F.summarize(frames, LY)
    assert (s["n_secondary"], s["n_stopped"], s["n_transient"]) == (0, 0, 0)


def test_short_lived_ridge_is_transient():
    xs = [80.0] * 3 + [None] * (TIMES.size - 3)
    s = F.summarize(_frames(xs), LY)
    assert (s["n_secondary"], s["n_stopped"], s["n_transient"]) == (0, 0, 1)


def test_prominence_of_a_step_is_zero_and_of_a_ridge_its_height():
    x = np.arange(100.0)
    step = np.where(x < 50, 5.0, 3.0)[None, :]
    assert np.abs(F.ridge_prominence(step, 20)).max() == 0.0
    ridge = (3.0 + 2.0 * (x == 50))[None, :]
    R = F.ridge_prominence(ridge, 20)
    assert R[0, 50] == 2.0 and np.count_nonzero(R) == 1


def test_label_joins_across_the_periodic_seam():
    m = np.zeros((10, 10), bool)
    m[0, 4] = m[-1, 5] = True
    assert F.label(m, periodic_y=True)[1] == 1
    assert F.label(m, periodic_y=False)[1] == 2


def test_frame_round_trips_as_json_dict():
    fr = _frames([80.0] + [None] * (TIMES.size - 1))[0]
    assert F.Frame.from_dict(fr.as_dict()) == fr
