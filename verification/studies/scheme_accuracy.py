"""The default time stepper against the reference one on the paper's point-A run (Eqs. 12-13).

Does the default scheme (:data:`numerics.avalanche.schemes.DEFAULT_SCHEME`, chosen for
speed) change the fields of the paper's run by less than the spatial resolution does? The
scheme difference (default minus REFERENCE_SCHEME at dx = 1/3) is compared, in the L1 and max
norms of h and A at each field time, with the resolution difference (REFERENCE_SCHEME at
dx = 1/3 minus dx = 1/2, on the common dx = 1 grid of block means); the criterion, fixed
before the runs, is the scheme difference below FRACTION of the resolution difference.
:func:`scheme_accuracy` gives the table, a :class:`SchemeAccuracy` of :class:`AccuracyRow`;
the runs and the reading are described in the docs page "The default scheme against the
reference" (docs/howto/studies/scheme_accuracy.md). Registers no claim; the
avalanche-triangular claim carries the table as evidence.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.support import block_mean

from . import runs as R
from .specs import FIELD_TIMES, paper_spec

__all__ = ["REFERENCE_SCHEME", "FRACTION", "AccuracyRow", "SchemeAccuracy", "compare",
           "scheme_accuracy"]

REFERENCE_SCHEME = "if-ssprk2"
FRACTION = 1.0 / 3.0  # criterion, fixed before the runs
FINE_DX, COARSE_DX = 1.0 / 3.0, 0.5  # the reference's resolution difference: these spacings
COMMON_DX = 1.0  # both differences on the common grid (block means: 3 x 3 and 2 x 2 cells)


@dataclass(frozen=True)
class AccuracyRow:
    """One time, field and norm: the scheme's and the resolution's difference.

    Attributes:
        t: the field time.
        field: 'h' or 'A'.
        norm: 'L1' (mean ``|difference|`` over the cells) or 'max'.
        scheme_fine: the scheme difference on the run's own dx = 1/3 grid.
        scheme_common: the scheme difference on the common dx = 1 grid.
        resolution_common: the resolution difference on the common grid.
    """

    t: float
    field: str
    norm: str
    scheme_fine: float
    scheme_common: float
    resolution_common: float

    @property
    def bound(self) -> float:
        """FRACTION of the resolution difference: the bound on the scheme difference."""
        return FRACTION * self.resolution_common

    @property
    def ok_common(self) -> bool:
        """Whether the scheme difference on the common grid lies below the bound."""
        return self.scheme_common < self.bound

    @property
    def ok_fine(self) -> bool:
        """Whether the scheme difference on the fine grid lies below the bound."""
        return self.scheme_fine < self.bound


@dataclass(frozen=True)
class SchemeAccuracy:
    """The table of one scheme against the reference on one point's paper run.

    Attributes:
        point: 'A' or 'B'.
        scheme: the scheme judged.
        reference: the reference scheme (REFERENCE_SCHEME).
        rows: one :class:`AccuracyRow` per field time, field and norm.
        wall_s: run name -> its run time when it was computed (once, into the cache).
        n_steps: run name -> its number of steps.
    """

    point: str
    scheme: str
    reference: str
    rows: tuple[AccuracyRow, ...]
    wall_s: dict
    n_steps: dict

    @property
    def ok_common(self) -> bool:
        """Whether every row passes on the common grid."""
        return all(r.ok_common for r in self.rows)

    @property
    def ok_fine(self) -> bool:
        """Whether every row passes on the fine grid."""
        return all(r.ok_fine for r in self.rows)

    def as_dict(self) -> dict:
        """The table as JSON-ready data (the claim's evidence).

        Returns:
            The fields, FRACTION, both verdicts and each row with its bound and verdicts.
        """
        return {"point": self.point, "scheme": self.scheme, "reference": self.reference,
                "fraction": FRACTION, "ok_common": self.ok_common, "ok_fine": self.ok_fine,
                "rows": [{**asdict(r), "bound": r.bound, "ok_common": r.ok_common,
                          "ok_fine": r.ok_fine} for r in self.rows],
                "wall_s": self.wall_s, "n_steps": self.n_steps}


def _norms(d: np.ndarray) -> dict[str, float]:
    return {"L1": float(np.mean(np.abs(d))), "max": float(np.max(np.abs(d)))}


def compare(t: float, new: dict[str, np.ndarray], ref: dict[str, np.ndarray],
            coarse: dict[str, np.ndarray], f_fine: int, f_coarse: int) -> list[AccuracyRow]:
    """The rows of one time: h and A, each in the L1 and the max norm.

    Args:
        t: the field time.
        new: the fields (``{"h": ..., "A": ...}``) of the scheme at the fine spacing.
        ref: the fields of the reference at the fine spacing.
        coarse: the fields of the reference at the coarse spacing.
        f_fine: the block size from the fine grid to the common one.
        f_coarse: the block size from the coarse grid to the common one.

    Returns:
        Four :class:`AccuracyRow`.
    """
    rows = []
    for fld in ("h", "A"):
        fine = _norms(new[fld] - ref[fld])
        common = _norms(block_mean(new[fld], f_fine) - block_mean(ref[fld], f_fine))
        res = _norms(block_mean(ref[fld], f_fine) - block_mean(coarse[fld], f_coarse))
        rows += [AccuracyRow(t, fld, nm, fine[nm], common[nm], res[nm]) for nm in ("L1", "max")]
    return rows


def scheme_accuracy(point: str = "A", scheme: str = DEFAULT_SCHEME) -> SchemeAccuracy:
    """The table of ``scheme`` against REFERENCE_SCHEME (runs cached, computed if missing).

    Args:
        point: 'A' or 'B'.
        scheme: the scheme judged.

    Returns:
        The :class:`SchemeAccuracy`.

    Raises:
        ValueError: ``scheme`` is the reference itself.
    """
    if scheme == REFERENCE_SCHEME:
        raise ValueError(f"scheme {scheme!r} is the reference itself; pick another")
    specs = [paper_spec(point, FINE_DX, scheme), paper_spec(point, FINE_DX, REFERENCE_SCHEME),
             paper_spec(point, COARSE_DX, REFERENCE_SCHEME)]
    new, ref, coarse = R.run_all(specs, processes=1)  # one at a time, each on every core
    f_fine = round(COMMON_DX / FINE_DX)
    f_coarse = round(COMMON_DX / COARSE_DX)
    rows = []
    for t in FIELD_TIMES[point]:
        fields = [dict(zip(("A", "h"), r.field(t), strict=True)) for r in (new, ref, coarse)]
        rows += compare(t, *fields, f_fine, f_coarse)
    runs = (new, ref, coarse)
    return SchemeAccuracy(point, scheme, REFERENCE_SCHEME, tuple(rows),
                          {r.spec.name: r.stats.get("wall_s") for r in runs},
                          {r.spec.name: r.stats.get("n_steps") for r in runs})
