"""The derivation notebooks (jupytext percent format) run as plain scripts."""

import runpy
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


@pytest.mark.parametrize("name", ["neutral_curve_and_hs.py", "asymptotics.py"])
def test_notebook_runs(name, capsys):
    runpy.run_path(str(NOTEBOOKS / name), run_name="__main__")
    assert "h_s" in capsys.readouterr().out
