"""How much the studies compute: the quick variant that ``make reproduce`` and the tests run
(default), or the full one (``AVALANCHES_FULL=1``, ``make reproduce-full``): longer domains,
more triggers, the full type map. A study reads :func:`full` once per call; its results are
cached by content either way, so the two variants share every run they have in common."""

from __future__ import annotations

import os

ENV = "AVALANCHES_FULL"


def full() -> bool:
    """True when ``AVALANCHES_FULL`` is set to anything but '' or '0'."""
    return os.environ.get(ENV, "").strip() not in ("", "0")


def variant() -> str:
    """'full' or 'quick' (stated in the report's notes)."""
    return "full" if full() else "quick"
