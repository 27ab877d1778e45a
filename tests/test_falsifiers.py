"""Every claim can say no: each has declared falsifier tests that exist, that drive it to at
least two different verdicts (so at least one differs from today's, whatever that is) and,
unless the claim is a definition that says why, to ``refuted``."""

import subprocess
import sys
from pathlib import Path

import pytest

from verification import registry

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def claims():
    return registry.load_all()


@pytest.fixture(scope="module")
def collected(claims):
    files = sorted({n.split("::")[0] for c in claims.values() for n in c.falsifiers})
    if not files:
        return set()
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                        "-p", "no:cacheprovider", *files], cwd=ROOT, capture_output=True,
                       text=True)
    return {ln.strip() for ln in r.stdout.splitlines() if "::" in ln}


def test_every_claim_has_falsifiers(claims):
    assert not [c.id for c in claims.values() if not c.falsifiers]


def test_every_declared_falsifier_exists(claims, collected):
    missing = [(c.id, n) for c in claims.values() for n in c.falsifiers if n not in collected]
    assert not missing


def test_falsifiers_reach_two_verdicts(claims):
    assert not [c.id for c in claims.values() if len(set(c.falsifiers.values())) < 2]


def test_falsifiers_refute_unless_irrefutable(claims):
    bad = [c.id for c in claims.values()
           if "refuted" not in c.falsifiers.values() and not c.irrefutable]
    assert not bad


def test_a_confirmed_outcome_cannot_exceed_its_tolerance():
    with pytest.raises(ValueError, match="error <= tolerance"):
        registry.Outcome("confirmed", error=5.0, tolerance=1.2)
    assert registry.Outcome("refined", error=5.0, tolerance=1.2).within_tolerance is False
    assert registry.Outcome("confirmed", error=1.0, tolerance=1.2).within_tolerance is True


def test_binding_check_sets_the_claims_error():
    a = registry.Outcome("confirmed", error=1e-9, tolerance=1e-8)
    s = registry.Outcome("refined", error=0.3, tolerance=0.1)
    m = registry.merge([("analytic", a), ("simulation", s)])
    assert (m.verdict, m.error, m.tolerance) == ("refined", 0.3, 0.1)
    rows = registry.check_rows([("analytic", a), ("simulation", s)])
    assert [r["within_tolerance"] for r in rows] == [True, False]


def _falsifier_functions(claims):
    """(claim id, node id, the test function or None) of every declared falsifier, each test
    module loaded once."""
    import importlib.util

    mods: dict = {}
    for cid, c in claims.items():
        for node in c.falsifiers:
            path, name = node.split("::", 1)
            if path not in mods:
                spec = importlib.util.spec_from_file_location(f"_f_{len(mods)}", ROOT / path)
                mods[path] = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(mods[path])
            yield cid, node, getattr(mods[path], name.split("[")[0], None)


def test_every_falsifier_asserts_its_declared_verdict(claims):
    """A declared falsifier must take the ``falsify`` fixture, which asserts the verdict."""
    import inspect

    bad = [node for _, node, fn in _falsifier_functions(claims)
           if fn is None or "falsify" not in inspect.signature(fn).parameters]
    assert not bad


def _note_literals(fn) -> list[str]:
    """The string literals a test asserts to be in an outcome's note: ``"..." in x.note``."""
    import ast
    import inspect
    import textwrap

    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    return [n.left.value for n in ast.walk(tree)
            if isinstance(n, ast.Compare) and len(n.ops) == 1 and isinstance(n.ops[0], ast.In)
            and isinstance(n.left, ast.Constant) and isinstance(n.left.value, str)
            and isinstance(n.comparators[0], ast.Attribute) and n.comparators[0].attr == "note"]


def test_no_falsifier_asserts_text_every_note_of_its_claim_contains(claims):
    """The guard of issue 21: a falsifier that checks ``"text" in outcome.note`` must name
    text that some other falsifier outcome of the same claim lacks; text in every note (a
    fixed sentence, the criteria) shows nothing. Each falsifier is run again with a falsify
    that records the outcome (those that take only ``falsify``); per claim the notes are
    compared with each test's literals."""
    import inspect

    notes: dict[str, dict[str, str]] = {}
    literals: dict[str, list[tuple[str, str]]] = {}
    for cid, node, fn in _falsifier_functions(claims):
        if fn is None or set(inspect.signature(fn).parameters) != {"falsify"}:
            continue
        seen = []
        try:
            fn(lambda out, seen=seen: seen.append(out) or out)
        except AssertionError:
            pass  # the test's own asserts; the verdict check is the falsify fixture's
        if seen:
            notes.setdefault(cid, {})[node] = seen[-1].note
            literals.setdefault(cid, []).extend((node, t) for t in _note_literals(fn))
    bad = [f"{node}: {text!r}" for cid, pairs in literals.items() for node, text in pairs
           if len(notes[cid]) > 1 and all(text in n for n in notes[cid].values())]
    assert not bad, "asserted text that every note of the claim contains:\n" + "\n".join(bad)
