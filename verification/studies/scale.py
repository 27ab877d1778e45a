"""How much the studies compute: the quick variant or the full one.

The quick variant is what ``make reproduce`` and the tests run (the default); the full one
(``AVALANCHES_FULL=1``, ``make reproduce-full``) has longer domains, more triggers and the full
type map. A study reads :func:`full` once per call; its results are cached by content either
way, so the two variants share every run they have in common.
"""

from __future__ import annotations

import os

__all__ = ["ENV", "full", "variant"]

ENV = "AVALANCHES_FULL"


def full() -> bool:
    """Whether the full variant is asked for.

    Returns:
        True when ``AVALANCHES_FULL`` is set to anything but '' or '0'.
    """
    return os.environ.get(ENV, "").strip() not in ("", "0")


def variant() -> str:
    """The name of the variant, as stated in the report's notes.

    Returns:
        'full' or 'quick'.
    """
    return "full" if full() else "quick"
