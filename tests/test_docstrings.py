"""The docstring convention the API pages render: Google style (as py-pde's), one rule for all.

Every public module (no name part starting with ``_``) of theory, numerics, verification,
figures and avalanches:

* has a short module docstring (at most ``MODULE_DOC_MAX`` lines) that names each public
  class the module defines, and an ``__all__`` that lists exactly the public functions and
  classes it defines (a helper is private: ``_name``);
* gives every function and class of ``__all__``, and every public method and property of those
  classes, a docstring of at most ``OBJECT_DOC_MAX`` lines whose first line is a summary;
* names every parameter in an ``Args:`` section (a class: its constructor's; a dataclass or
  named tuple: its fields, in ``Args:`` or ``Attributes:``), says what comes back in
  ``Returns:`` (``Yields:`` for a generator) when a function returns a value;
* renders without a docutils warning once napoleon has turned the sections into
  reStructuredText (what `make docs` does, warnings as errors);
* carries no development history (``issue 12``): that lives in the report and docs/.

The checks read the source (``ast``), so they import nothing; a test per module, so that
``pytest tests/test_docstrings.py -k numerics.avalanche`` checks one part of the tree.
"""

from __future__ import annotations

import ast
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("theory", "numerics", "verification", "figures", "avalanches")
MODULE_DOC_MAX = 30
OBJECT_DOC_MAX = 50
SECTION = re.compile(r"^(Args|Arguments|Parameters|Attributes|Returns|Yields|Raises|Note|Notes|"
                     r"Example|Examples|See Also|Warning|Warns|References|Todo):\s*$")
HISTORY = re.compile(r"\bissues? #?\d+", re.IGNORECASE)


def _module_files() -> list[tuple[str, Path]]:
    out = []
    for pkg in PACKAGES:
        for f in sorted((ROOT / pkg).rglob("*.py")):
            parts = f.relative_to(ROOT).with_suffix("").parts
            if any(p.startswith("_") and p != "__init__" for p in parts):
                continue
            name = ".".join(p for p in parts if p != "__init__")
            out.append((name, f))
    return out


MODULES = _module_files()


def _all_names(tree: ast.Module, name: str) -> list[str] | None:
    """The module's ``__all__``: read from the source, or imported where it is computed
    (theory's ``sorted(_API)``)."""
    for node in tree.body:
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AnnAssign) else [])
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            try:
                return list(ast.literal_eval(node.value))
            except ValueError:
                import importlib

                return list(importlib.import_module(name).__all__)
    return None


def _sections(doc: str) -> dict[str, list[str]]:
    """Section name -> its lines (dedented by the section's indentation)."""
    out: dict[str, list[str]] = {}
    current = None
    for line in doc.splitlines():
        m = SECTION.match(line.strip()) if not line.startswith((" ", "\t")) else None
        if m:
            current = m.group(1)
            out[current] = []
        elif current is not None:
            if line and not line.startswith((" ", "\t")):
                current = None
            else:
                out[current].append(line)
    return out


def _entries(lines: list[str]) -> set[str]:
    """The names an Args/Attributes section documents: ``name:`` or ``name (type):`` at the
    section's first indentation."""
    indents = [len(ln) - len(ln.lstrip()) for ln in lines if ln.strip()]
    if not indents:
        return set()
    first = min(indents)
    names = set()
    for ln in lines:
        if ln.strip() and len(ln) - len(ln.lstrip()) == first:
            m = re.match(r"\s*(\*{0,2}\w+)\s*(\([^)]*\))?\s*:", ln)
            if m:
                names.add(m.group(1))
    return names


def _params(fn: ast.FunctionDef, method: bool) -> list[str]:
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args]
    if method and names and not any(_decorator(d) == "staticmethod" for d in fn.decorator_list):
        names = names[1:]
    names += [x.arg for x in a.kwonlyargs]
    if a.vararg:
        names.append("*" + a.vararg.arg)
    if a.kwarg:
        names.append("**" + a.kwarg.arg)
    return names


def _decorator(d: ast.expr) -> str:
    d = d.func if isinstance(d, ast.Call) else d
    return d.attr if isinstance(d, ast.Attribute) else d.id if isinstance(d, ast.Name) else ""


def _own_nodes(fn: ast.FunctionDef):
    """The function's nodes, not those of functions or classes nested in it."""
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def _returns_value(fn: ast.FunctionDef) -> bool:
    return any(isinstance(n, ast.Return) and n.value is not None
               and not (isinstance(n.value, ast.Constant) and n.value.value is None)
               for n in _own_nodes(fn))


def _yields(fn: ast.FunctionDef) -> bool:
    return any(isinstance(n, (ast.Yield, ast.YieldFrom)) for n in _own_nodes(fn))


def _check_doc(where: str, doc: str | None, problems: list[str]) -> str:
    if not doc:
        problems.append(f"{where}: no docstring")
        return ""
    lines = doc.splitlines()
    if len(lines) > OBJECT_DOC_MAX:
        problems.append(f"{where}: docstring of {len(lines)} lines (at most {OBJECT_DOC_MAX})")
    if not lines[0].strip() or SECTION.match(lines[0].strip()):
        problems.append(f"{where}: the first line is not a summary")
    if HISTORY.search(doc):
        problems.append(f"{where}: development history ({HISTORY.search(doc).group(0)!r})")
    return doc


def _check_args(where: str, doc: str, names: list[str], problems: list[str],
                kinds: tuple[str, ...] = ("Args", "Arguments", "Parameters")) -> None:
    if not names:
        return
    sec = _sections(doc)
    documented: set[str] = set()
    for k in kinds:
        documented |= _entries(sec.get(k, []))
    missing = [n for n in names if n not in documented]
    if missing:
        problems.append(f"{where}: {'/'.join(kinds[:1] if len(kinds) == 3 else kinds)} "
                        f"does not name {missing}")
    stale = sorted(documented - set(names) - {n.lstrip("*") for n in names})
    if stale and kinds[0] == "Args" and len(kinds) == 3:
        problems.append(f"{where}: Args names {stale}, not parameters")


def _check_function(where: str, fn: ast.FunctionDef, method: bool, problems: list[str]) -> None:
    doc = _check_doc(where, ast.get_docstring(fn), problems)
    if not doc:
        return
    decos = {_decorator(d) for d in fn.decorator_list}
    if decos & {"property", "cached_property", "setter"}:
        return
    _check_args(where, doc, _params(fn, method), problems)
    sec = _sections(doc)
    if _yields(fn):
        if "Yields" not in sec:
            problems.append(f"{where}: a generator without a Yields: section")
    elif _returns_value(fn) and "Returns" not in sec:
        problems.append(f"{where}: returns a value without a Returns: section")


def _fields(cls: ast.ClassDef) -> list[str]:
    out = []
    for node in cls.body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            ann = ast.unparse(node.annotation)
            if "ClassVar" not in ann and not node.target.id.startswith("_"):
                out.append(node.target.id)
    return out


def _is_record(cls: ast.ClassDef) -> bool:
    """A dataclass or a NamedTuple: its annotated fields are its constructor's arguments."""
    return ("dataclass" in {_decorator(d) for d in cls.decorator_list}
            or any(ast.unparse(b).endswith("NamedTuple") for b in cls.bases))


def _check_class(where: str, cls: ast.ClassDef, problems: list[str]) -> None:
    doc = _check_doc(where, ast.get_docstring(cls), problems)
    init = next((n for n in cls.body if isinstance(n, ast.FunctionDef)
                 and n.name == "__init__"), None)
    if doc and _is_record(cls):
        _check_args(where, doc, _fields(cls), problems, ("Args", "Attributes"))
    elif doc and init is not None:
        init_doc = ast.get_docstring(init) or ""
        _check_args(where, doc + "\n" + init_doc, _params(init, True), problems)
    for node in cls.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and \
                not node.name.startswith("_"):
            _check_function(f"{where}.{node.name}", node, True, problems)


def _rst_warnings(doc: str, what: str) -> list[str]:
    """docutils' warnings on the docstring after napoleon (Sphinx's roles taken as generic)."""
    from docutils.core import publish_doctree
    from docutils.parsers.rst import roles
    from sphinx.ext.napoleon import Config
    from sphinx.ext.napoleon.docstring import GoogleDocstring

    for role in ("func", "class", "meth", "mod", "attr", "data", "obj", "exc", "ref", "doc",
                 "math", "eq", "py:func", "py:class", "py:meth", "py:mod", "py:attr",
                 "py:data", "py:obj", "term", "numref", "envvar", "file", "program",
                 "ivar", "cite"):
        roles.register_generic_role(role, __import__("docutils").nodes.literal)
    config = Config(napoleon_use_ivar=True, napoleon_use_rtype=False,
                    strip_signature_backslash=True)  # as docs/conf.py: a name_ is escaped
    text = str(GoogleDocstring(doc, config, what=what, name="x"))
    if what in ("attribute", "data", "property") and ":type:" in text:
        return [f"napoleon reads the first line's 'words:' as a type: {doc.splitlines()[0]!r}"
                " (rephrase it without a colon)"]
    stream = io.StringIO()
    publish_doctree(text, settings_overrides={"warning_stream": stream, "report_level": 2,
                                              "halt_level": 5})
    return [ln for ln in stream.getvalue().splitlines() if "(WARNING/" in ln or
            "(ERROR/" in ln or "(SEVERE/" in ln]


def _doc_comments(body: list[ast.stmt], lines: list[str], names: set[str] | None):
    """``#:`` comments autodoc renders: (name, text) of each assignment they precede (or
    end), for the names in ``names`` (None: all, as in a class body)."""
    for node in body:
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AnnAssign) else [])
        tnames = [e.id for t in targets for e in (t.elts if isinstance(t, ast.Tuple) else [t])
                  if isinstance(e, ast.Name)]
        if not tnames or (names is not None and not set(tnames) & names):
            continue
        block, i = [], node.lineno - 2
        while i >= 0 and lines[i].strip().startswith("#:"):
            block.insert(0, re.sub(r"^\s*#: ?", "", lines[i]))  # as Sphinx reads them
            i -= 1
        same = lines[node.lineno - 1].split("#:", 1)
        if not block and len(same) == 2:
            block = [same[1].strip()]
        if block:
            yield tnames[0], "\n".join(block)


def _objects(tree: ast.Module, names: list[str]):
    defs = {n.name: n for n in tree.body
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))}
    for name in names:
        if name in defs:
            yield name, defs[name]


@pytest.mark.parametrize("name,path", MODULES, ids=[m for m, _ in MODULES])
def test_module_follows_the_docstring_convention(name, path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    problems: list[str] = []
    mdoc = ast.get_docstring(tree)
    if not mdoc:
        problems.append(f"{name}: no module docstring")
    elif len(mdoc.splitlines()) > MODULE_DOC_MAX:
        problems.append(f"{name}: module docstring of {len(mdoc.splitlines())} lines "
                        f"(at most {MODULE_DOC_MAX}: the rest belongs in docs/ or the report)")
    if mdoc and HISTORY.search(mdoc):
        problems.append(f"{name}: development history ({HISTORY.search(mdoc).group(0)!r})")
    public = [n.name for n in tree.body
              if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
              and not n.name.startswith("_")]
    names = _all_names(tree, name)
    if names is None:
        problems.append(f"{name}: no __all__")
        names = public
    else:
        unlisted = [n for n in public if n not in names]
        if unlisted:
            problems.append(f"{name}: public but not in __all__: {unlisted}")
    for cname, node in _objects(tree, names):
        if isinstance(node, ast.ClassDef) and mdoc and not re.search(rf"\b{cname}\b", mdoc):
            problems.append(f"{name}: the module docstring does not name the class {cname}")
    for oname, node in _objects(tree, names):
        where = f"{name}.{oname}"
        if isinstance(node, ast.ClassDef):
            _check_class(where, node, problems)
        else:
            _check_function(where, node, False, problems)
    docs = [(name, mdoc, "module")] if mdoc else []
    for oname, node in _objects(tree, names):
        docs.append((f"{name}.{oname}", ast.get_docstring(node),
                     "class" if isinstance(node, ast.ClassDef) else "function"))
        if isinstance(node, ast.ClassDef):
            docs += [(f"{name}.{oname}.{m.name}", ast.get_docstring(m), "method")
                     for m in node.body if isinstance(m, ast.FunctionDef)
                     and not m.name.startswith("_")]
    lines = path.read_text(encoding="utf-8").splitlines()
    docs += [(f"{name}.{a}", text, "data")
             for a, text in _doc_comments(tree.body, lines, set(names))]
    for oname, node in _objects(tree, names):
        if isinstance(node, ast.ClassDef):
            docs += [(f"{name}.{oname}.{a}", text, "attribute")
                     for a, text in _doc_comments(node.body, lines, None)]
    for where, doc, what in docs:
        if doc:
            problems += [f"{where}: {w}" for w in _rst_warnings(doc, what)]
    assert not problems, "\n".join(problems)


def test_the_checker_can_fail(tmp_path):
    """A stand-in module breaking each rule is reported on each."""
    src = ('"""Mod (issue 12)."""\n__all__ = ["f", "C"]\n'
           'def f(x, y):\n    """Does *things.\n\n    Args:\n        x: one.\n    """\n'
           '    return x\n'
           'def g():\n    pass\n'
           'class C:\n    def m(self):\n        return 1\n')
    tree = ast.parse(src)
    problems: list[str] = []
    fn = tree.body[2]
    _check_function("f", fn, False, problems)
    _check_class("C", tree.body[4], problems)
    text = "\n".join(problems)
    assert "does not name ['y']" in text and "Returns" in text and "C: no docstring" in text
    assert "C.m: no docstring" in text
    assert _rst_warnings(ast.get_docstring(fn), "function")
    assert HISTORY.search(ast.get_docstring(tree))
    src = "#: nodes of the projection: forty\nN = 40\n#: floor of |A_t|\nF, G = 1, 2\n"
    comments = dict(_doc_comments(ast.parse(src).body, src.splitlines(), {"N", "F"}))
    assert "as a type" in _rst_warnings(comments["N"], "data")[0]
    assert "substitution" in _rst_warnings(comments["F"], "data")[0]
