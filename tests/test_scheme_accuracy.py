"""The scheme-accuracy table (verification.studies.scheme_accuracy) on stand-in fields: the
norms, the common grid and a criterion that can say no."""

from __future__ import annotations

import numpy as np
import pytest

from verification.studies import scheme_accuracy as SA


def _fields(ny: int, nx: int, shift: float) -> dict[str, np.ndarray]:
    """A smooth front at x = 20 + shift on a 60 x 30 domain at ny x nx cells."""
    x = (np.arange(nx) + 0.5) * 60.0 / nx
    h = 3.0 + np.tanh((x - 20.0 - shift) / 2.0)[None, :].repeat(ny, 0)
    return {"h": h, "A": 0.5 * (h - 2.0)}


def test_block_mean_nests():
    u = np.arange(36.0).reshape(6, 6)
    assert SA.block_mean(u, 3).tolist() == [[7.0, 10.0], [25.0, 28.0]]


@pytest.mark.parametrize("scheme_shift,ok", [(0.01, True), (0.5, False)])
def test_criterion_can_fail(scheme_shift, ok):
    """The resolution difference is a front shift of 0.3; a scheme that shifts the front by
    0.01 passes, one that shifts it by 0.5 (more than the resolution) fails in both norms."""
    ref, coarse = _fields(90, 180, 0.0), _fields(60, 120, 0.3)
    new = _fields(90, 180, scheme_shift)
    rows = SA.compare(50.0, new, ref, coarse, 3, 2)
    assert {(r.field, r.norm) for r in rows} == {(f, n) for f in "hA" for n in ("L1", "max")}
    assert all(r.ok_common == ok for r in rows)
    for r in rows:
        assert r.bound == pytest.approx(r.resolution_common / 3)
        assert r.scheme_fine >= r.scheme_common * 0.99  # block means smooth the difference


def test_the_reference_is_no_candidate():
    with pytest.raises(ValueError, match="reference itself"):
        SA.scheme_accuracy("A", SA.REFERENCE_SCHEME)
