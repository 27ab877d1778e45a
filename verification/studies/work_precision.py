"""Error against run time (work-precision) for every numerical check.

A :class:`Study` holds, per method, runs at several resolutions: the resolution (grid
spacing or step), the error against a reference, and the wall time. It computes the observed
order of convergence (least-squares slope of log error against log resolution) next to the
design order. Claims store :meth:`Study.to_json` in their evidence; the diagrams (error against
seconds, log-log, one line per method) are drawn by :mod:`figures.work_precision`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from numerics.support import observed_order, off_design


@dataclass
class Run:
    resolution: float
    error: float
    seconds: float


@dataclass
class MethodRuns:
    method: str
    design_order: float
    runs: list[Run] = field(default_factory=list)

    def observed_order(self, floor: float = 0.0) -> float:
        """Slope of log(error) vs log(resolution), over runs whose error is above ``floor``
        (errors at the reference's accuracy or round-off carry no order information)."""
        return observed_order([r.resolution for r in self.runs], [r.error for r in self.runs],
                              floor)


@dataclass
class Study:
    """Work-precision study of one check (``claim_id``) over several methods."""

    claim_id: str
    quantity: str
    reference: str
    methods: dict[str, MethodRuns] = field(default_factory=dict)
    error_floor: float = 0.0

    def add(self, method: str, design_order: float, resolution: float,
            fn: Callable[[], float]) -> float:
        """Time ``fn`` (which returns the error) and record the run; returns the error."""
        t0 = time.perf_counter()
        err = float(fn())
        dt = time.perf_counter() - t0
        if not math.isfinite(err):
            raise RuntimeError(f"{self.claim_id}/{method}: non-finite error at resolution "
                               f"{resolution}")
        self.methods.setdefault(method, MethodRuns(method, design_order)).runs.append(
            Run(resolution, err, dt))
        return err

    def orders(self) -> dict[str, tuple[float, float]]:
        """method -> (design order, observed order)."""
        return {m: (r.design_order, r.observed_order(self.error_floor))
                for m, r in self.methods.items()}

    def orders_match(self, tol: float = 0.2) -> bool:
        return not off_design(self.orders(), tol)

    def to_json(self) -> dict:
        return {
            "quantity": self.quantity, "reference": self.reference,
            "error_floor": self.error_floor,
            "methods": {m: {"design_order": r.design_order,
                            "observed_order": r.observed_order(self.error_floor),
                            "runs": [{"resolution": x.resolution, "error": x.error,
                                      "seconds": x.seconds} for x in r.runs]}
                        for m, r in self.methods.items()},
        }

    @classmethod
    def from_json(cls, claim_id: str, data: dict) -> Study:
        st = cls(claim_id, data["quantity"], data["reference"],
                 error_floor=data.get("error_floor", 0.0))
        for m, r in data["methods"].items():
            st.methods[m] = MethodRuns(m, r["design_order"], [
                Run(x["resolution"], x["error"], x["seconds"]) for x in r["runs"]])
        return st
