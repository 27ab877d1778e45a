"""Content keys of source files: what a cache entry was computed by.

:func:`source_digest` hashes each file's path (relative to ``root``) and bytes, in the order
given, so a cache keyed by it is recomputed when any of those sources changes and reused
when none does (the run cache, the sweep results, the theory results the simulator reads).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path


def source_digest(root: Path, files: Iterable[str | Path], *extra: str) -> str:
    """16 hex digits of SHA-256 over each file's path relative to ``root`` and its bytes,
    then the ``extra`` strings (versions of libraries the result depends on)."""
    digest = hashlib.sha256()
    for f in files:
        path = root / f
        digest.update(path.resolve().relative_to(root.resolve()).as_posix().encode())
        digest.update(path.read_bytes())
    for e in extra:
        digest.update(e.encode())
    return digest.hexdigest()[:16]
