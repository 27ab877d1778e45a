"""The command line's own help is documentation: every subcommand says what it is for and shows
an example, and the top-level help names every subcommand."""

from __future__ import annotations

import argparse

import pytest

from avalanches.cli import build_parser, main


def _subparsers(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    acts = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(acts[0].choices) if acts else {}


def test_every_subcommand_has_a_purpose_and_an_example():
    top = build_parser()
    text = top.format_help()
    for name, sp in _subparsers(top).items():
        assert name in text
        h = sp.format_help()
        assert sp.description and len(sp.description.split()) >= 8, name
        # an example: the command itself on a line of its own beyond the usage line
        body = h.split("\n", 2)[-1]
        assert f"avalanches {name}" in body, f"{name}: no example in its help"


def test_theory_quantities_show_an_example():
    th = _subparsers(build_parser())["theory"]
    for name, sp in _subparsers(th).items():
        assert f"avalanches theory {name}" in sp.format_help(), name


def test_workers_must_be_a_positive_integer(capsys):
    """--workers 0, -2 or 'x' is refused with what would be valid, by every command."""
    for argv in (["verify", "--workers", "0"], ["reproduce", "--workers", "-2"],
                 ["sweep", "--preset", "type-map", "--workers", "x"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
        assert "a positive integer" in capsys.readouterr().err
