"""Plain JSON values from the project's objects, with one rule for non-finite numbers.

The rule: a non-finite float -- Python, numpy or anything ``float()`` accepts (mpmath,
sympy numbers), alone or inside an array -- is written as the string ``"inf"``, ``"-inf"`` or
``"nan"``; a file therefore is strict JSON (``allow_nan=False``) that any reader parses.
:func:`restore_nonfinite` (and :func:`loads`) turns exactly those three strings back into
floats. ``numpy.array(["nan"], dtype=float)`` parses them as well, so a column read from a
file comes out as floats either way.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def _float(v: float) -> float | str:
    if math.isfinite(v):
        return v
    return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")


_PLAIN = (str, int, bool, type(None))


def jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON values.

    Dataclasses and mappings become dicts (keys as strings); lists, tuples and arrays lists;
    numpy scalars Python numbers; paths strings; other numbers go through ``float``; non-finite
    floats become "inf" / "-inf" / "nan"; anything else becomes ``str(obj)``.

    Args:
        obj: the object.

    Returns:
        The plain JSON value.
    """
    t = type(obj)  # the exact built-in types first: the bulk of every run's diagnostics
    if t is float:
        return _float(obj)
    if t in _PLAIN:
        return obj
    if t is dict:
        return {str(k): jsonable(v) for k, v in obj.items()}
    if t is list or t is tuple:
        return [jsonable(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if obj is None or isinstance(obj, bool | str | int):
        return obj
    if isinstance(obj, float):
        return _float(obj)
    if isinstance(obj, Path):
        return str(obj)
    try:
        return _float(float(obj))
    except (TypeError, ValueError):
        return str(obj)


def dumps(obj: Any, **kw: Any) -> str:
    """``json.dumps(jsonable(obj))``, strict (no NaN/Infinity tokens).

    Args:
        obj: the object.
        **kw: keyword arguments of ``json.dumps``.

    Returns:
        The JSON text.
    """
    return json.dumps(jsonable(obj), allow_nan=False, **kw)


def restore_nonfinite(obj: Any) -> Any:
    """The inverse of the non-finite rule: "inf", "-inf", "nan" back to floats.

    Args:
        obj: a JSON value; strings anywhere in its dicts and lists are restored.

    Returns:
        The value with every other entry unchanged.
    """
    if isinstance(obj, str):
        return NONFINITE.get(obj, obj)
    if isinstance(obj, dict):
        return {k: restore_nonfinite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [restore_nonfinite(v) for v in obj]
    return obj


def loads(text: str) -> Any:
    """``json.loads`` with the non-finite strings turned back into floats.

    Args:
        text: the JSON text.

    Returns:
        The parsed value.
    """
    return restore_nonfinite(json.loads(text))


__all__ = ["NONFINITE", "dumps", "jsonable", "loads", "restore_nonfinite"]
