"""The ``secondary-avalanches`` figure: its data on a small grid (80 x 40 at dx = 1, t <= 20)."""

from __future__ import annotations

import numpy as np
import pytest

from figures import registry as FR
from figures import secondary as FS
from numerics import avalanche as av
from numerics.avalanche import fronts as F
from verification.studies import runs as R
from verification.studies import secondary as SE


@pytest.fixture
def small(tmp_path, monkeypatch):
    monkeypatch.setenv("AVALANCHES_CACHE", str(tmp_path / "cache"))
    p = av.AvalancheParams(alpha=0.05, beta=0.25, delta0=1.07, h0=5.5, Lx=80.0, Ly=40.0,
                           nx=80, ny=40, trigger=av.TriggerSpec(x0_frac=0.5), check_band=False)
    return (R.RunSpec("fig-sec-small", p, 20.0, (10.0, 20.0), 5.0),
            SE.SecondarySpec("fig-sec-small", "small", p, t_end=20.0, frame_dt=4.0))


def test_data_marks_the_detected_structures_of_each_kept_field(small):
    spec, study = small
    d = FS.data(spec, study)
    run = R.run(spec)
    assert [pn["t"] for pn in d["panels"]] == [10.0, 20.0]
    for pn in d["panels"]:
        A, h = run.field(pn["t"])
        np.testing.assert_array_equal(pn["h"], h)
        assert pn["frame"] == F.frame_structures(pn["t"], h, A, 5.5, F.Grid(1.0, 1.0))
    assert [f.t for f in d["frames"]] == [4.0, 8.0, 12.0, 16.0, 20.0]
    fig = FS.draw(d)
    assert len([im for ax in fig.axes for im in ax.get_images()]) == 2
    assert "0 secondary" in fig.get_suptitle()


def test_registered_under_the_uphill_claim():
    f = FR.get("secondary-avalanches")
    assert f.claims == ("avalanche-uphill",) and f.needs == "A-h runs"
