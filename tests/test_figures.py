"""The figures: registry, output files, the data behind each figure (not pixels)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from avalanches.cli import main
from figures import registry as F


def test_every_listed_module_registers_its_figure():
    for name in F.MODULES:
        f = F.get(name)
        assert f.name == name and f.needs in F.NEEDS and f.title


def test_geometry_data_is_the_inclined_layer():
    from figures import geometry

    d = geometry.data(phi_deg=30.0, length=10.0, depth=2.0)
    t, n = d["t"], d["n"]
    assert np.dot(t, n) == pytest.approx(0.0, abs=1e-15)
    assert math.degrees(math.atan2(-t[1], t[0])) == pytest.approx(30.0)  # plane at phi
    layer = d["layer"]
    assert np.linalg.norm(layer[3] - layer[0]) == pytest.approx(2.0)     # depth h along z
    assert np.linalg.norm(layer[1] - layer[0]) == pytest.approx(10.0)


def test_geometry_alone_writes_png_and_pdf_without_simulators(tmp_path):
    """One named figure runs only its own dependencies: Fig. 1 imports no simulator (of
    numerics only the shared helpers, numerics.support, for the atomic save)."""
    code = ("import sys; from figures import registry as F; "
            f"F.make(['geometry'], {str(tmp_path)!r}); "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('numba', 'verification') "
            "or m.startswith('numerics.') and not m.startswith('numerics.support')]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
    paths = [tmp_path / "figures" / f"fig1-geometry.{e}" for e in ("png", "pdf")]
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)


def test_cli_figures_writes_and_rewrites_index(tmp_path):
    index = tmp_path / "index.md"
    index.write_text("# r\n\n### `stress-limits` (confirmed)\n\nnote\n")
    assert main(["figures", "geometry", "--report", str(tmp_path)]) == 0
    assert (tmp_path / "figures" / "fig1-geometry.png").exists()
    assert index.read_text().startswith("# r")


def test_link_figures_places_links_after_the_claims_note(tmp_path):
    F.get("geometry")
    made = {"geometry": [tmp_path / "figures" / "fig1-geometry.png"]}
    f = F.FIGURES["geometry"]
    F.FIGURES["geometry"] = F.Figure(f.name, f.title, ("a",), f.needs, f.make)
    try:
        md = "### `a` (confirmed)\n\nnote a\n\n### `b` (open)\n\nnote b\n"
        out = F.link_figures(md, made, tmp_path)
        again = F.link_figures(out, made, tmp_path)
    finally:
        F.FIGURES["geometry"] = f
    lines = out.splitlines()
    k = lines.index("![figure fig1-geometry](figures/fig1-geometry.png)")
    assert lines.index("note a") < k < lines.index("### `b` (open)")
    assert again == out  # idempotent: old links are replaced, not repeated


def test_unknown_figure_raises():
    with pytest.raises(KeyError, match="unknown figure"):
        F.make(["nope"], "unused")


def test_saved_figures_are_readable_by_others(tmp_path):
    import os
    import stat

    paths = F.make(["geometry"], tmp_path)["geometry"]
    mask = os.umask(0)
    os.umask(mask)
    for p in paths:
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
