"""Block means: a field on a grid k times coarser, by averaging the nested cells."""

from __future__ import annotations

import numpy as np


def block_mean(u: np.ndarray, f: int) -> np.ndarray:
    """Mean of ``u`` over ``f x f`` blocks of cells (the fine cells nested in one coarse cell).

    Args:
        u: a 2-D field of shape (ny, nx).
        f: the block size; ny and nx must be multiples of it.

    Returns:
        The coarse field of shape (ny // f, nx // f).

    Raises:
        ValueError: if the shape is not a multiple of the block size.
    """
    ny, nx = np.shape(u)
    if f < 1 or ny % f or nx % f:
        raise ValueError(f"shape {np.shape(u)} is not a multiple of the block size {f}")
    return np.asarray(u).reshape(ny // f, f, nx // f, f).mean(axis=(1, 3))


__all__ = ["block_mean"]
