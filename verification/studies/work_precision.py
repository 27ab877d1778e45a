"""Error against run time (work-precision) for every numerical check.

A :class:`Study` holds, per method, a :class:`MethodRuns` of runs (a :class:`Run` each) at
several resolutions: the resolution (grid spacing or step), the error against a reference,
and the wall time. It computes the observed order of convergence (least-squares slope of log
error against log resolution) next to the design order. Claims store :meth:`Study.to_json` in
their evidence; the diagrams (error against seconds, log-log, one line per method) are drawn
by :mod:`figures.work_precision`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from numerics.support import observed_order, off_design

__all__ = ["Run", "MethodRuns", "Study"]


@dataclass
class Run:
    """One run of a method.

    Attributes:
        resolution: the grid spacing or step.
        error: the error against the reference.
        seconds: the wall time.
    """

    resolution: float
    error: float
    seconds: float


@dataclass
class MethodRuns:
    """The runs of one method.

    Attributes:
        method: the method's name.
        design_order: its order of convergence by design.
        runs: its runs.
    """

    method: str
    design_order: float
    runs: list[Run] = field(default_factory=list)

    def observed_order(self, floor: float = 0.0) -> float:
        """The observed order: the slope of log(error) against log(resolution).

        Args:
            floor: runs with errors at or below this are left out (errors at the reference's
                accuracy or round-off carry no order information).

        Returns:
            The slope (:func:`numerics.support.observed_order`); NaN with fewer than two runs.
        """
        return observed_order([r.resolution for r in self.runs], [r.error for r in self.runs],
                              floor)


@dataclass
class Study:
    """Work-precision study of one check (``claim_id``) over several methods.

    Attributes:
        claim_id: the claim the study belongs to.
        quantity: what the error is measured on.
        reference: what the error is measured against.
        methods: method name -> its runs.
        error_floor: errors at or below this carry no order information.
    """

    claim_id: str
    quantity: str
    reference: str
    methods: dict[str, MethodRuns] = field(default_factory=dict)
    error_floor: float = 0.0

    def add(self, method: str, design_order: float, resolution: float,
            fn: Callable[[], float]) -> float:
        """Time ``fn`` (which returns the error) and record the run.

        Args:
            method: the method's name.
            design_order: its design order (kept from its first run).
            resolution: the grid spacing or step of the run.
            fn: computes the run and returns its error.

        Returns:
            The error.

        Raises:
            RuntimeError: the error is not finite.
        """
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
        """The orders of every method.

        Returns:
            method -> (design order, observed order).
        """
        return {m: (r.design_order, r.observed_order(self.error_floor))
                for m, r in self.methods.items()}

    def orders_match(self, tol: float = 0.2) -> bool:
        """Whether every method's observed order matches its design order.

        Args:
            tol: the allowed difference (:func:`numerics.support.off_design`).

        Returns:
            True when no method is off its design order.
        """
        return not off_design(self.orders(), tol)

    def to_json(self) -> dict:
        """The study as JSON-ready data (the claim's evidence).

        Returns:
            The quantity, reference, error floor and per method the orders and the runs.
        """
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
        """A study read back from :meth:`to_json`.

        Args:
            claim_id: the claim the study belongs to.
            data: the output of :meth:`to_json`.

        Returns:
            The :class:`Study`.
        """
        st = cls(claim_id, data["quantity"], data["reference"],
                 error_floor=data.get("error_floor", 0.0))
        for m, r in data["methods"].items():
            st.methods[m] = MethodRuns(m, r["design_order"], [
                Run(x["resolution"], x["error"], x["seconds"]) for x in r["runs"]])
        return st
