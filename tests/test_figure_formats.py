"""The figures' output formats (figures.style.formats): PNG and PDF by default, PNG only in
the quick `make reproduce` (avalanches.reproduce.default_formats), a clear error otherwise."""

from __future__ import annotations

import pytest

from avalanches import reproduce
from figures import style


def test_formats_default_and_from_the_environment(monkeypatch):
    monkeypatch.delenv(style.FORMATS_ENV, raising=False)
    assert style.formats() == ("png", "pdf")
    monkeypatch.setenv(style.FORMATS_ENV, "PNG")
    assert style.formats() == ("png",)
    monkeypatch.setenv(style.FORMATS_ENV, "png,jpeg")
    with pytest.raises(ValueError, match="formats must be among"):
        style.formats()


def test_reproduce_writes_png_in_the_quick_variant_and_both_in_the_full(monkeypatch):
    monkeypatch.delenv("AVALANCHES_FULL", raising=False)
    assert reproduce.default_formats() == "png"
    monkeypatch.setenv("AVALANCHES_FULL", "1")
    assert reproduce.default_formats() == "png,pdf"


def test_a_figure_in_the_formats_asked_for(monkeypatch, tmp_path):
    from figures import registry as F

    monkeypatch.setenv(style.FORMATS_ENV, "png")
    assert [p.suffix for p in F.make_one("geometry", tmp_path)] == [".png"]
