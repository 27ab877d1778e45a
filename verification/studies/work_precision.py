"""Error against run time (work-precision) for every numerical check.

A :class:`Study` holds, per method, runs at several resolutions: the resolution (grid
spacing or step), the error against a reference, and the wall time. It computes the observed
order of convergence (least-squares slope of log error against log resolution) next to the
design order, and writes the work-precision diagram (error against seconds, log-log, one line
per method) as a PNG for the report. Claims store :meth:`Study.to_json` in their evidence.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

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

    def plot(self, outdir: str | Path, suffix: str = "") -> Path:
        """Write report/work_precision/<claim_id>.png (error vs seconds, log-log)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out = Path(outdir) / "work_precision" / f"{self.claim_id}{suffix}.png"
        out.parent.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(5.5, 4.0), dpi=120)
        markers = "osD^v<>p"
        for i, (m, r) in enumerate(self.methods.items()):
            secs = [max(x.seconds, 1e-6) for x in r.runs]
            errs = [max(x.error, 1e-17) for x in r.runs]
            obs = r.observed_order(self.error_floor)
            ax.loglog(secs, errs, marker=markers[i % len(markers)],
                      label=f"{m} (design {r.design_order:g}, observed {obs:.2f})")
        from matplotlib.ticker import NullFormatter

        ax.xaxis.set_minor_formatter(NullFormatter())  # decade labels only: no overlap
        ax.set_xlabel("run time (s)")
        ax.set_ylabel(f"error in {self.quantity} (dimensionless)")
        ax.set_title(f"{self.claim_id}: {self.quantity}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        tmp = out.with_suffix(".tmp.png")
        fig.savefig(tmp)
        plt.close(fig)
        tmp.replace(out)
        return out


def plot_entries(entries, outdir: str | Path) -> list[Path]:
    """Work-precision PNGs for every report entry whose evidence carries studies."""
    paths = []
    for e in entries:
        studies = (e.evidence or {}).get("work_precision")
        if not studies:
            continue
        studies = studies if isinstance(studies, list) else [studies]
        for k, data in enumerate(studies):
            suffix = "" if len(studies) == 1 else f"-{k + 1}"
            paths.append(Study.from_json(e.id, data).plot(outdir, suffix))
    return paths
