"""Content keys of source files: what a cache entry was computed by.

:func:`source_digest` hashes each file's path (relative to ``root``) and its code, in the
order given, so a cache keyed by it is recomputed when any of those sources changes and reused
when none does (the run cache, the sweep results, the theory results the simulator reads).
A Python file's code is its syntax tree without docstrings (comments are not in it): editing
the documentation keeps every cached result.
"""

from __future__ import annotations

import ast
import hashlib
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

__all__ = ["source_digest", "code_text"]


def code_text(path: Path) -> bytes:
    """The part of a source file that decides what it computes.

    Args:
        path: the file; a ``.py`` file is parsed, any other is taken as it is.

    Returns:
        For Python, the dump of its syntax tree with every docstring removed; else the bytes.
    """
    data = path.read_bytes()
    if path.suffix != ".py":
        return data
    return _python_code(data)


@lru_cache(maxsize=512)
def _python_code(data: bytes) -> bytes:
    """The syntax tree without docstrings, parsed once per process and content of a file
    (cache keys are taken often, a parse is slow: ~0.1 s for theory/)."""
    tree = ast.parse(data)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree).encode()


def source_digest(root: Path, files: Iterable[str | Path], *extra: str) -> str:
    """16 hex digits of SHA-256 over each file's path and code, then ``extra``.

    Args:
        root: the project root the paths are relative to.
        files: the source files, in a fixed order.
        *extra: further strings (versions of libraries the result depends on).

    Returns:
        The digest, 16 hex digits.
    """
    digest = hashlib.sha256()
    for f in files:
        path = root / f
        digest.update(path.resolve().relative_to(root.resolve()).as_posix().encode())
        digest.update(code_text(path))
    for e in extra:
        digest.update(e.encode())
    return digest.hexdigest()[:16]
