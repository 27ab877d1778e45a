"""Movie frames (``simulate --frames-every``, SnapshotTracker coarsen/dtype) and ``avalanches
movie`` (GIF through Pillow)."""

from __future__ import annotations

import numpy as np
import pytest

from numerics.avalanche import io as aio
from numerics.avalanche.params import AvalancheParams
from numerics.avalanche.simulator import Simulator, initial_state
from numerics.avalanche.trackers import SnapshotTracker


def test_coarsened_float32_frames_are_block_means():
    p = AvalancheParams.point_A(nx=24, ny=12, Lx=48.0, Ly=24.0, check_band=False)
    full = SnapshotTracker((0.5, 1.0), name="full")
    frames = SnapshotTracker((0.0, 0.5, 1.0), name="frames", coarsen=3, dtype=np.float32)
    Simulator(p).run(initial_state(p), 1.0, trackers=[full, frames])
    assert frames.A.shape == (3, 4, 8) and frames.A.dtype == np.float32
    mean = full.h[1].reshape(4, 3, 8, 3).mean(axis=(1, 3))
    np.testing.assert_allclose(frames.h[2], mean, rtol=1e-6)
    assert frames.identity()["coarsen"] == 3 and "coarsen" not in full.identity()
    with pytest.raises(ValueError, match="must divide"):
        Simulator(p).run(initial_state(p), 1.0,
                         trackers=[SnapshotTracker((1.0,), name="f", coarsen=5)])
    with pytest.raises(ValueError, match="float32 or float64"):
        SnapshotTracker((1.0,), dtype=np.int32)


def test_simulate_frames_and_movie_gif(tmp_path, capsys):
    from PIL import Image

    from avalanches.cli import main

    out = tmp_path / "run.npz"
    assert main(["simulate", "A", "--nx", "120", "--ny", "60", "--Lx", "40", "--Ly", "20",
                 "--t-end", "6",
                 "--frames-every", "2", "--out", str(out), "--no-progress"]) == 0
    frames = aio.load_snapshots(tmp_path / "run.frames.npz")
    assert frames.t.tolist() == [0.0, 2.0, 4.0, 6.0] and frames.A.dtype == np.float32
    assert frames.meta["frames"]["coarsen"] == 1 and frames.meta["grid"]["nx"] == 120
    gif = tmp_path / "run.gif"
    assert main(["movie", str(tmp_path / "run.frames.npz"), "-o", str(gif), "--dpi", "40"]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 4
    capsys.readouterr()
    assert main(["movie", str(out), "-o", str(tmp_path / "run.avi")]) == 2
    assert ".gif or .mp4" in capsys.readouterr().err
    assert not list(tmp_path.glob(".run*"))  # no temporary file left behind


def test_frames_every_refuses_bad_intervals(tmp_path, capsys):
    from avalanches.cli import main

    args = ["simulate", "A", "--nx", "60", "--ny", "30", "--Lx", "20", "--Ly", "10", "--t-end",
            "6", "--no-progress",
            "--out", str(tmp_path / "r.npz")]
    assert main([*args, "--frames-every", "0"]) == 2
    assert main([*args, "--frames-every", "0.001"]) == 2
    assert "at most 2000" in capsys.readouterr().err
