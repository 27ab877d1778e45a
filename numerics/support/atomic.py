"""Atomic writes: a reader sees the old file or the new one, never half a file.

Every writer goes through :func:`atomic_open`: the data goes to a temporary file beside the
target (``.<name>.<random>.tmp``, same folder so the rename stays on one file system), is
flushed and fsync'ed, gets the usual mode (``0o666 & ~umask``, not mkstemp's 0600) and is
moved into place with ``os.replace``. On any error, Ctrl-C included, the temporary file is
removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any


def umask() -> int:
    """The process's current umask (read by setting and restoring it).

    Returns:
        The umask as an int.
    """
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w",
                encoding: str | None = "utf-8") -> Iterator[IO[Any]]:
    """A file object to write ``path`` through; the file appears only when the block succeeds.

    Args:
        path: the target file (its folder is created).
        mode: "w" (text) or "wb" (binary).
        encoding: the text encoding (ignored in binary mode).

    Yields:
        The open temporary file; on leaving the ``with`` block without an exception it is
        flushed, fsync'ed, given the usual mode and moved onto ``path``, otherwise removed.

    Raises:
        ValueError: for a mode other than "w" or "wb".
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, encoding=None if "b" in mode else encoding) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~umask())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically.

    Args:
        path: the target file.
        text: the content.

    Returns:
        ``path`` as a Path.
    """
    with atomic_open(path, "w") as fh:
        fh.write(text)
    return Path(path)


def atomic_write_json(path: str | os.PathLike, obj: Any, **dumps_kw: Any) -> Path:
    """``obj`` as JSON written to ``path`` atomically, with a final newline.

    Non-finite floats become the strings "inf", "-inf", "nan"
    (:func:`numerics.support.jsonio.dumps`).

    Args:
        path: the target file.
        obj: the object to write.
        **dumps_kw: keyword arguments of :func:`numerics.support.jsonio.dumps`.

    Returns:
        ``path`` as a Path.
    """
    from .jsonio import dumps

    return atomic_write_text(path, dumps(obj, **dumps_kw) + "\n")


def atomic_savez(path: str | os.PathLike, **arrays: Any) -> Path:
    """``np.savez(**arrays)`` to ``path`` atomically.

    Args:
        path: the target file.
        **arrays: the arrays by name.

    Returns:
        ``path`` as a Path.
    """
    import numpy as np

    with atomic_open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return Path(path)


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that wants a name, not a file object.

    For a zarr folder or matplotlib's movie writers: whatever the ``with`` block writes there,
    a file or a folder, replaces ``path`` when the block ends without an exception (an older
    folder is removed first, so for a folder the swap is complete but not atomic); otherwise it
    is removed and ``path`` is left as it was.

    Args:
        path: the target file or folder.

    Yields:
        The temporary path to write.
    """
    import shutil

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmpdir = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}."))
    tmp = tmpdir / path.name
    try:
        yield tmp
        if tmp.is_file():
            os.chmod(tmp, 0o666 & ~umask())
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        os.replace(tmp, path)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


__all__ = ["atomic_open", "atomic_savez", "atomic_target", "atomic_write_json",
           "atomic_write_text", "umask"]
