"""The default time stepper against the former one on the paper's point-A run (Eqs. 12-13).

Question: does the default scheme (:data:`numerics.avalanche.schemes.DEFAULT_SCHEME`, chosen
for speed) change the fields of the paper's run by less than the spatial resolution does?
Runs (cached, :mod:`verification.studies.runs`): point A on 400 x 200 to t = 250 at dx = 1/3
with the default scheme and with if-ssprk2 (the default before 2026-12-17), and at dx = 1/2
with if-ssprk2. At each field time t = 50, 200, 250, for h and A:

  * scheme difference: default - if-ssprk2 at dx = 1/3, on the run's own grid ("fine") and
    after block-averaging both onto the common dx = 1 grid (3 x 3 cells; "common");
  * resolution difference: if-ssprk2 at dx = 1/3 - if-ssprk2 at dx = 1/2, defined only on
    the common dx = 1 grid (block means of 3 x 3 and 2 x 2 cells, which nest);

each in the L1 norm (mean |difference| over the cells) and the max norm. Criterion (fixed
before the runs, issue 11): the scheme difference below FRACTION = 1/3 of the resolution
difference in both norms. The common grid is the only one on which both differences are
defined; the fine-grid scheme difference (same grid, the stricter reading: a max at a shock
is larger on a finer grid) is judged against the same bound and reported beside it.
Registers no claim; the avalanche-triangular claim carries the table as evidence.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from numerics.avalanche.schemes import DEFAULT_SCHEME
from numerics.support import block_mean

from . import runs as R
from .specs import FIELD_TIMES, paper_spec

REFERENCE_SCHEME = "if-ssprk2"
FRACTION = 1.0 / 3.0  # criterion, fixed before the runs (issue 11, target 3)
FINE_DX, COARSE_DX = 1.0 / 3.0, 0.5  # the reference's resolution difference: these spacings
COMMON_DX = 1.0  # both differences on the common grid (block means: 3 x 3 and 2 x 2 cells)


@dataclass(frozen=True)
class AccuracyRow:
    """One time, field and norm: the scheme's difference (fine and common grid), the
    resolution difference (common grid) and whether each is below FRACTION of the latter."""

    t: float
    field: str
    norm: str
    scheme_fine: float
    scheme_common: float
    resolution_common: float

    @property
    def bound(self) -> float:
        return FRACTION * self.resolution_common

    @property
    def ok_common(self) -> bool:
        return self.scheme_common < self.bound

    @property
    def ok_fine(self) -> bool:
        return self.scheme_fine < self.bound


@dataclass(frozen=True)
class SchemeAccuracy:
    point: str
    scheme: str
    reference: str
    rows: tuple[AccuracyRow, ...]
    wall_s: dict  # run time of each run in the cache (computed once)
    n_steps: dict

    @property
    def ok_common(self) -> bool:
        return all(r.ok_common for r in self.rows)

    @property
    def ok_fine(self) -> bool:
        return all(r.ok_fine for r in self.rows)

    def as_dict(self) -> dict:
        return {"point": self.point, "scheme": self.scheme, "reference": self.reference,
                "fraction": FRACTION, "ok_common": self.ok_common, "ok_fine": self.ok_fine,
                "rows": [{**asdict(r), "bound": r.bound, "ok_common": r.ok_common,
                          "ok_fine": r.ok_fine} for r in self.rows],
                "wall_s": self.wall_s, "n_steps": self.n_steps}


def _norms(d: np.ndarray) -> dict[str, float]:
    return {"L1": float(np.mean(np.abs(d))), "max": float(np.max(np.abs(d)))}


def compare(t: float, new: dict[str, np.ndarray], ref: dict[str, np.ndarray],
            coarse: dict[str, np.ndarray], f_fine: int, f_coarse: int) -> list[AccuracyRow]:
    """The rows of one time from the fields (``{"h": ..., "A": ...}``) of the scheme and the
    reference at the fine spacing and of the reference at the coarse one."""
    rows = []
    for fld in ("h", "A"):
        fine = _norms(new[fld] - ref[fld])
        common = _norms(block_mean(new[fld], f_fine) - block_mean(ref[fld], f_fine))
        res = _norms(block_mean(ref[fld], f_fine) - block_mean(coarse[fld], f_coarse))
        rows += [AccuracyRow(t, fld, nm, fine[nm], common[nm], res[nm]) for nm in ("L1", "max")]
    return rows


def scheme_accuracy(point: str = "A", scheme: str = DEFAULT_SCHEME) -> SchemeAccuracy:
    """The table of the module docstring (runs from the cache, computed if missing)."""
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
