"""The avalanche-type map of the A-h model (Eqs. 12-13) over (delta0, h0) at several alpha.

The map is a sweep (:mod:`verification.studies.sweep`): the full one (preset "type-map") when
the full studies are asked for (:mod:`verification.studies.scale`) or when every point of it
is already in the cache, else the quick one ("type-map-coarse", a subset of the full grid at
point A's alpha); :func:`load` reads it. From it:

* :func:`lines`: the map cut into columns (fixed alpha, delta0; h0 grows) and rows (fixed
  alpha, h0; delta0 grows), each a :class:`Line` with the types, the band position and the
  late speed of the upper edge;
* :func:`boundary`: per column, the triangular-uphill boundary, a :class:`Boundary`;
* :func:`whole_layer`: the points where the whole layer is in motion at the end;
* :func:`spot_checks`: map points run again at a finer dx.

The map, the estimates of the boundary and the spot checks are described in the docs page
"The avalanche-type map" (docs/howto/studies/type_map.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from numerics import avalanche as av

from . import scale
from . import sweep as SW

__all__ = ["FULL", "QUICK", "EXTENSIONS", "MISSING", "WHOLE_LAYER", "SPOT_DX", "SPOT_POINTS",
           "SPOT_KEYS", "preset", "load", "type_names", "Line", "lines", "Boundary", "boundary",
           "whole_layer", "spot_checks"]

FULL, QUICK = "type-map", "type-map-coarse"
#: sweeps joined to a map (the union of their grids; points in neither are "missing")
EXTENSIONS = {FULL: ("type-map-thick",), QUICK: ()}
MISSING = "missing"
#: whole layer in motion -- A > A_TOL on at least this fraction of the domain at the end (no
#: deposit at rest behind the front; a regime within the uphill type)
WHOLE_LAYER = 0.99
#: finer spacing of the spot checks -- the paper's 1/3 in the full variant, 1/2 in the quick one
SPOT_DX = {"full": 1 / 3, "quick": 0.5}
#: spot checks (alpha, delta0, h0), all on the full map's grid -- across each region and at
#: the triangular-uphill boundary (alpha = 0.05: the two sides of it at delta0 = 1.09, chosen
#: from the dx = 1 map; alpha = 0.15: near point A and near the boundary of the quick map; the
#: criterion, the same type at both spacings, was fixed before)
SPOT_POINTS = {
    "full": ((0.15, 1.21, 3.0), (0.15, 1.25, 3.4), (0.05, 1.09, 4.6), (0.05, 1.09, 4.8)),
    "quick": ((0.15, 1.21, 3.0), (0.15, 1.27, 3.4)),
}


def preset() -> str:
    """The name of the map the claims and the figure use.

    Returns:
        FULL in the full variant or when all of it is cached, else QUICK.
    """
    names = (FULL, *EXTENSIONS[FULL])
    if scale.full() or all(SW.cached_fraction(SW.PRESETS[n]) == 1.0 for n in names):
        return FULL
    return QUICK


def _sweep(name: str):
    spec = SW.PRESETS[name]
    ds = SW.run_sweep(spec, progress=None).dataset()
    if "alpha" not in ds.dims:
        ds = ds.expand_dims(alpha=[float(spec.settings["alpha"])])
    return ds.transpose("alpha", "delta0", "h0")


def load(name: str | None = None):
    """The map's dataset (computed or read from the cache) with its extensions joined.

    Args:
        name: the sweep preset; None: :func:`preset`.

    Returns:
        The dataset, always with an alpha dim and with the band position q added; ``type``
        becomes float (NaN where no sweep has the point).
    """
    name = preset() if name is None else name
    ds = _sweep(name)
    for ext in EXTENSIONS[name]:
        ds = ds.combine_first(_sweep(ext))
    ds = ds.transpose("alpha", "delta0", "h0")
    q = (ds.h0 - ds.h_s) / (ds.h_c - ds.h_s)
    return ds.assign(band_position=q.transpose("alpha", "delta0", "h0"))


def type_names(ds) -> np.ndarray:
    """The type of every point as a name.

    Args:
        ds: the map (:func:`load`).

    Returns:
        An array of names of :data:`verification.studies.sweep.TYPES`, MISSING where no
        sweep has the point.
    """
    codes = np.asarray(ds.type.values, dtype=float)
    names = np.array((*SW.TYPES, MISSING))
    return names[np.where(np.isnan(codes), len(SW.TYPES), np.nan_to_num(codes)).astype(int)]


@dataclass(frozen=True)
class Line:
    """One line of the map: ``axis`` grows along it, the other parameter is fixed.

    Attributes:
        alpha: the flux coefficient of Eq. 13.
        axis: 'h0' (a column) or 'delta0' (a row).
        fixed: the value of the other parameter.
        values: the values of ``axis`` (missing points left out).
        types: the type at each.
        q: the band position (h0 - h_s)/(h_c - h_s) at each (0 on h_s, 1 on h_c).
        upper_speed: the late upper-edge speed at each (< 0: moving uphill).
    """

    alpha: float
    axis: str
    fixed: float
    values: tuple[float, ...]
    types: tuple[str, ...]
    q: tuple[float, ...]
    upper_speed: tuple[float, ...]

    @property
    def label(self) -> str:
        """The line's name, e.g. 'alpha 0.15, delta0 1.2'."""
        other = "delta0" if self.axis == "h0" else "h0"
        return f"alpha {self.alpha:g}, {other} {self.fixed:g}"


def lines(ds) -> list[Line]:
    """Every column and every row of the map, without missing points.

    Args:
        ds: the map (:func:`load`).

    Returns:
        The lines, per alpha first the columns then the rows; empty lines left out.
    """
    ds = ds.transpose("alpha", "delta0", "h0")
    names, out = type_names(ds), []
    q, us = ds.band_position.values, ds.uphill_edge_speed.values
    d0, h0 = ds.delta0.values, ds.h0.values
    for a, alpha in enumerate(ds.alpha.values):
        for i, d in enumerate(d0):
            out.append(_line(float(alpha), "h0", float(d), h0, names[a, i], q[a, i], us[a, i]))
        for k, h in enumerate(h0):
            out.append(_line(float(alpha), "delta0", float(h), d0, names[a, :, k], q[a, :, k],
                             us[a, :, k]))
    return [ln for ln in out if ln.values]


def _line(alpha: float, axis: str, fixed: float, x, types, q, speed) -> Line:
    keep = [k for k, t in enumerate(types) if t != MISSING]
    return Line(alpha, axis, fixed, tuple(float(x[k]) for k in keep),
                tuple(str(types[k]) for k in keep), tuple(float(q[k]) for k in keep),
                tuple(float(speed[k]) for k in keep))


@dataclass(frozen=True)
class Boundary:
    """The triangular-uphill boundary of one column (alpha, delta0).

    Attributes:
        alpha: the flux coefficient of Eq. 13.
        delta0: the column's delta0.
        h_lo: the last triangular h0 below the first uphill one.
        h_hi: the first uphill h0.
        h_speed: the h0 where the late upper-edge speed changes sign (nan: none).
        h_s: h_s of delta0.
        h_c: h_c of delta0.
    """

    alpha: float
    delta0: float
    h_lo: float
    h_hi: float
    h_speed: float
    h_s: float
    h_c: float

    @property
    def h0(self) -> float:
        """The boundary: the middle of the bracket (h_lo, h_hi)."""
        return 0.5 * (self.h_lo + self.h_hi)

    @property
    def uncertainty(self) -> float:
        """Half the width of the bracket."""
        return 0.5 * (self.h_hi - self.h_lo)

    @property
    def q(self) -> float:
        """Band position of the boundary."""
        return (self.h0 - self.h_s) / (self.h_c - self.h_s)


def _sign_change(x: tuple[float, ...], s: tuple[float, ...], lo: int, hi: int) -> float:
    """x where s goes from >= 0 to < 0 between indices lo and hi (linear), nan if nowhere."""
    for k in range(lo, hi):
        a, b = s[k], s[k + 1]
        if math.isfinite(a) and math.isfinite(b) and a >= 0 > b:
            return x[k] + (x[k + 1] - x[k]) * a / (a - b)
    return math.nan


def boundary(ds) -> list[Boundary]:
    """Per column, the first step triangular -> uphill as h0 grows.

    Args:
        ds: the map (:func:`load`).

    Returns:
        A :class:`Boundary` per column that has such a step.
    """
    out = []
    for ln in lines(ds):
        if ln.axis != "h0":
            continue
        up = [k for k, t in enumerate(ln.types) if t == "uphill"]
        if not up:
            continue
        tri = [k for k in range(up[0]) if ln.types[k] == "triangular"]
        if not tri:
            continue
        lo, hi = tri[-1], up[0]
        h_s, h_c = (float(v) for v in av.bistable_band(ln.fixed))
        out.append(Boundary(ln.alpha, ln.fixed, ln.values[lo], ln.values[hi],
                            _sign_change(ln.values, ln.upper_speed, lo, hi), h_s, h_c))
    return out


def whole_layer(ds) -> np.ndarray:
    """Where the whole layer is in motion at the end.

    Args:
        ds: the map (:func:`load`).

    Returns:
        (alpha, delta0, h0) booleans: active fraction at least WHOLE_LAYER.
    """
    af = ds.active_fraction.transpose("alpha", "delta0", "h0").values
    return np.nan_to_num(af, nan=0.0) >= WHOLE_LAYER


# --------------------------------------------------------------------------- spot checks
SPOT_KEYS = ("psi_travel_deg", "front_speed", "uphill_edge_speed")


def spot_checks(variant: str | None = None) -> dict:
    """The SPOT_POINTS of a variant at dx = 1 (the full map's grid) and at SPOT_DX.

    Args:
        variant: 'full' or 'quick'; None: :func:`verification.studies.scale.variant`.

    Returns:
        The variant, the finer dx, one row per point (types at both spacings, the SPOT_KEYS
        at both and their differences) and whether every point kept its type.
    """
    variant = scale.variant() if variant is None else variant
    dx = SPOT_DX[variant]
    pts = [dict(zip(("alpha", "delta0", "h0"), p, strict=True)) for p in SPOT_POINTS[variant]]
    spec = SW.PRESETS[FULL]
    coarse = SW.run_points(spec, pts)
    fine = SW.run_points(spec, pts, {"dx": dx})
    rows = []
    for p, c, f in zip(pts, coarse, fine, strict=True):
        row = {**p, "type_dx1": c["type"], "type_fine": f["type"], "dx_fine": dx,
               "same_type": c["type"] == f["type"], "wall_s_fine": f["wall_s"]}
        for k in SPOT_KEYS:
            a, b = c[k], f[k]
            row[k] = [a, b]
            row[f"d_{k}"] = None if a is None or b is None else abs(a - b)
        rows.append(row)
    return {"variant": variant, "dx_fine": dx, "rows": rows,
            "all_same_type": all(r["same_type"] for r in rows)}
