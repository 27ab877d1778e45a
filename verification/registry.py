"""The claims registry: every claim of the paper paired with the check that judges it.

Each claim is registered once with :func:`claim` (a check function) or :func:`open_claim`
(not checkable yet), and may gain further checks with :func:`supports`. A check returns an
:class:`Outcome`; :func:`run` times it and turns the registered :class:`Claim` into an
:class:`Entry`, the row that goes into ``report/claims.json``.

Verdicts: ``confirmed`` (the claim holds as written, within the stated tolerance),
``refined`` (true with a correction, or only in a narrower range), ``refuted`` (false as
written), ``open`` (not checked yet). A claim's verdict is the least favourable of its
checks'. Every check must be able to say no: each claim declares its falsifiers with
:func:`falsifiers`, tests that feed the judgement stand-in measurements with the verdict
each must produce; a claim that cannot be wrong says why in ``irrefutable``. Whether the
number agrees (``within_tolerance``) and whether the statement holds as printed (the
verdict) are reported apart. The rules are described in the docs page
``docs/howto/criteria/registry.md``.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from numerics.support import jsonable

__all__ = [
    "Verdict", "Kind", "VERDICTS", "KINDS", "SECTIONS", "REGISTRY", "Outcome", "Claim",
    "Entry", "claim", "supports", "falsifiers", "declared_falsifier", "open_claim",
    "load_all", "least_favourable", "merge", "binding", "check_rows", "run_claim", "run",
    "uses_kernels", "submit", "gather",
]

Verdict = Literal["confirmed", "refined", "refuted", "open"]
Kind = Literal["symbolic", "numeric", "simulation"]
VERDICTS = ("confirmed", "refined", "refuted", "open")
KINDS = ("symbolic", "numeric", "simulation")
#: the report's sections -- the paper's claims, and the model against measured laws
SECTIONS = {"paper": "The paper's claims", "experiments": "Against experiments"}


@dataclass
class Outcome:
    """What a check found; consistent by construction.

    ``expected``/``measured`` are JSON-friendly (str, float, list, dict). ``confirmed`` with
    both an error and a tolerance requires error <= tolerance.

    Attributes:
        verdict: one of ``VERDICTS``.
        expected: what the claim says.
        measured: what the check found.
        error: the check's error, or None.
        tolerance: the tolerance it is judged against, or None.
        note: the verdict's reasons, for the report.
        evidence: the tables behind the note.
        variant: ``"quick"`` or ``"full"`` for a check whose studies have both
            (:mod:`verification.studies.scale`); ``""`` for one that computes the same in both.
        holds: for a refined verdict: where, or in which form, the statement holds (one line).

    Raises:
        ValueError: for an unknown verdict or variant, or a confirmed outcome beyond its
            tolerance.
    """

    verdict: Verdict
    expected: Any = None
    measured: Any = None
    error: float | None = None
    tolerance: float | None = None
    note: str = ""
    evidence: dict[str, Any] = field(default_factory=dict)
    #: "quick" or "full" for a check whose studies have both (verification.studies.scale);
    #: "" for one that computes the same in both
    variant: str = ""
    #: for a refined verdict -- where, or in which form, the statement holds (one line)
    holds: str = ""

    def __post_init__(self) -> None:
        if self.variant not in ("", "quick", "full"):
            raise ValueError(f"variant must be '', 'quick' or 'full', got {self.variant!r}")
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        if (self.verdict == "confirmed" and self.error is not None
                and self.tolerance is not None and not self.error <= self.tolerance):
            raise ValueError(f"a confirmed check needs error <= tolerance, got error "
                             f"{self.error!r} > tolerance {self.tolerance!r}")

    @property
    def within_tolerance(self) -> bool | None:
        """error <= tolerance (the number agrees; not the verdict), or None without such a pair."""
        if self.error is None or self.tolerance is None:
            return None
        return bool(self.error <= self.tolerance)


@dataclass
class Claim:
    """A registered claim of the paper with its checks and falsifiers.

    Attributes:
        id: the claim's id.
        where: where the paper states it.
        statement: the claim, as the paper states it.
        kind: ``"symbolic"``, ``"numeric"`` or ``"simulation"``.
        check: the check ``fn() -> Outcome``, or None (open).
        open_note: for an open claim, what it waits for.
        support: further checks of the same claim by other means, e.g. ("simulation", fn).
        falsifiers: pytest node id -> the verdict its stand-in measurement must produce.
        irrefutable: why no measurement can refute the claim (a definition); empty for a claim
            that can fail.
        section: the report section (a key of ``SECTIONS``).

    Raises:
        ValueError: for an unknown kind or section.
    """
    id: str
    where: str
    statement: str
    kind: Kind
    check: Callable[[], Outcome] | None = None
    open_note: str = ""
    #: further checks of the same claim by other means, e.g. ("simulation", fn)
    support: list[tuple[str, Callable[[], Outcome]]] = field(default_factory=list)
    #: pytest node id -> the verdict its stand-in measurement must produce
    falsifiers: dict[str, Verdict] = field(default_factory=dict)
    #: why no measurement can refute the claim (a definition); empty for a claim that can fail
    irrefutable: str = ""
    #: the report section (SECTIONS)
    section: str = "paper"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.section not in SECTIONS:
            raise ValueError(f"section must be one of {sorted(SECTIONS)}, got {self.section!r}")


@dataclass
class Entry:
    """One row of the report: a claim with its merged outcome.

    Attributes:
        id: the claim's id.
        where: where the paper states it.
        statement: the claim.
        kind: ``"symbolic"``, ``"numeric"`` or ``"simulation"``.
        verdict: the merged verdict.
        expected: what the claim says.
        measured: what the checks found.
        error: the binding check's error.
        tolerance: the binding check's tolerance.
        run_time_s: the claim's wall time.
        note: the notes of the checks.
        evidence: the evidence of the checks.
        checks: each check of the claim with its own verdict, error and tolerance.
        falsifiers: ``[{"test": node id, "verdict": what its stand-in gives}]``.
        irrefutable: why the claim cannot be refuted, if so.
        variant: the variant that judged it (``"quick"``, ``"full"``; ``""`` where both
            compute the same).
        holds: a refined claim: where, or in which form, it holds (:attr:`Outcome.holds`).
        section: the report section (a key of ``SECTIONS``).
    """

    id: str
    where: str
    statement: str
    kind: Kind
    verdict: Verdict
    expected: Any
    measured: Any
    error: float | None
    tolerance: float | None
    run_time_s: float
    note: str
    evidence: dict[str, Any]
    #: each check of the claim with its own verdict, error and tolerance
    checks: list[dict[str, Any]] = field(default_factory=list)
    #: [{"test" -- node id, "verdict" -- what its stand-in gives}]
    falsifiers: list[dict[str, str]] = field(default_factory=list)
    irrefutable: str = ""
    #: the variant that judged it ("quick", "full"; "" where both compute the same)
    variant: str = ""
    #: a refined claim -- where, or in which form, it holds (Outcome.holds)
    holds: str = ""
    #: the report section (SECTIONS)
    section: str = "paper"

    @property
    def as_printed(self) -> str:
        """Whether the statement holds as printed: yes, no, where: ..., or '' (open)."""
        return {"confirmed": "yes", "refuted": "no", "open": ""}.get(
            self.verdict, f"where: {self.holds}" if self.holds else "in part (note)")

    def to_json(self) -> dict[str, Any]:
        """The entry as JSON-friendly data, with ``as_printed``.

        Returns:
            A dict of the fields and ``as_printed``.
        """
        return jsonable({**asdict(self), "as_printed": self.as_printed})


REGISTRY: dict[str, Claim] = {}


def _register(c: Claim) -> None:
    if c.id in REGISTRY:
        raise ValueError(f"claim {c.id!r} registered twice")
    REGISTRY[c.id] = c


def claim(id: str, where: str, statement: str, kind: Kind, section: str = "paper"):
    """Decorator: register ``fn() -> Outcome`` as the check of claim ``id``.

    Args:
        id: the claim's id (unique).
        where: where the paper states it.
        statement: the claim.
        kind: ``"symbolic"``, ``"numeric"`` or ``"simulation"``.
        section: the report section, one of ``SECTIONS``.

    Returns:
        The decorator, which returns the check unchanged.
    """

    def wrap(fn: Callable[[], Outcome]) -> Callable[[], Outcome]:
        _register(Claim(id, where, statement, kind, check=fn, section=section))
        return fn

    return wrap


def supports(id: str, label: str):
    """Decorator: add ``fn() -> Outcome`` as a further check of the registered claim ``id``.

    For example the simulation evidence for a claim first judged analytically. The claim's
    verdict is the least favourable of its checks: refuted > refined > confirmed (open ones
    aside).

    Args:
        id: the claim's id (registered before).
        label: the check's label in the report.

    Returns:
        The decorator, which returns the check unchanged.
    """

    def wrap(fn: Callable[[], Outcome]) -> Callable[[], Outcome]:
        if id not in REGISTRY:
            raise KeyError(f"claim {id!r} must be registered before evidence supports it")
        REGISTRY[id].support.append((label, fn))
        return fn

    return wrap


def falsifiers(id: str, cases: dict[str, Verdict], irrefutable: str = "") -> None:
    """Declare the tests that falsify claim ``id``.

    Args:
        id: the claim's id (registered before).
        cases: ``{node id: verdict}``, node ids relative to the project root
            (``tests/test_x.py::test_y``).
        irrefutable: why the claim cannot be refuted, for a claim whose falsifiers include no
            ``refuted``.

    Raises:
        KeyError: if the claim is not registered.
        ValueError: for an unknown verdict or a node declared twice.
    """
    if id not in REGISTRY:
        raise KeyError(f"claim {id!r} must be registered before its falsifiers")
    c = REGISTRY[id]
    for node, verdict in cases.items():
        if verdict not in VERDICTS:
            raise ValueError(f"falsifier {node!r}: verdict must be one of {VERDICTS}")
        if node in c.falsifiers:
            raise ValueError(f"falsifier {node!r} declared twice for {id!r}")
        c.falsifiers[node] = verdict
    if irrefutable:
        c.irrefutable = irrefutable


def declared_falsifier(node: str) -> tuple[str, Verdict]:
    """The claim and verdict that the test ``node`` is declared to produce.

    Args:
        node: the test's pytest node id.

    Returns:
        ``(claim id, verdict)``.

    Raises:
        KeyError: if no claim declares it.
    """
    for c in load_all().values():
        if node in c.falsifiers:
            return c.id, c.falsifiers[node]
    raise KeyError(f"test {node!r} is not declared as a falsifier of any claim "
                   "(verification.registry.falsifiers)")


def open_claim(id: str, where: str, statement: str, kind: Kind, note: str) -> None:
    """Register a claim that no check judges yet (the note says what it waits for).

    Args:
        id: the claim's id (unique).
        where: where the paper states it.
        statement: the claim.
        kind: ``"symbolic"``, ``"numeric"`` or ``"simulation"``.
        note: what the claim waits for.
    """
    _register(Claim(id, where, statement, kind, check=None, open_note=note))


def load_all() -> dict[str, Claim]:
    """Import every claims module so that the registry is complete.

    Returns:
        The registry, claim id -> :class:`Claim`.
    """
    import importlib

    from . import claims

    for name in claims.MODULES:  # importing registers
        importlib.import_module(f"{claims.__name__}.{name}")

    return REGISTRY


def _run_check(fn: Callable[[], Outcome]) -> Outcome:
    try:
        return fn()
    except Exception as exc:  # a crashing check is reported, never hidden
        return Outcome("open", note=f"check raised {type(exc).__name__}: {exc}",
                       evidence={"traceback": traceback.format_exc(limit=5)})


_RANK = {"confirmed": 0, "refined": 1, "refuted": 2}


def least_favourable(*verdicts: str) -> str:
    """The least favourable of judged verdicts (confirmed < refined < refuted).

    Args:
        *verdicts: the verdicts; ``"open"`` and ``""`` (a part not judged) are skipped.

    Returns:
        The least favourable, or ``"open"`` when none is judged.
    """
    judged = [v for v in verdicts if v in _RANK]
    return max(judged, key=_RANK.__getitem__) if judged else "open"


def merge(parts: list[tuple[str, Outcome]]) -> Outcome:
    """One outcome from a claim's checks.

    The least favourable verdict, the binding check's error and tolerance
    (:func:`binding`), notes and evidence kept per check.

    Args:
        parts: ``(label, outcome)`` of each check, the main one first.

    Returns:
        The merged :class:`Outcome`.
    """
    verdict = least_favourable(*(o.verdict for _, o in parts))
    main = parts[0][1]
    bind = binding(parts)
    note = main.note if len(parts) == 1 else "\n\n".join(
        f"[{lab}] {o.verdict}: {o.note}" for lab, o in parts)
    evidence = main.evidence if len(parts) == 1 else {
        lab: o.evidence for lab, o in parts}
    if len(parts) > 1:  # work-precision studies of every check, for the report's plots
        wp = [s for _, o in parts for s in _as_list(o.evidence.get("work_precision"))]
        if wp:
            evidence["work_precision"] = wp
    measured = main.measured if len(parts) == 1 else {lab: o.measured for lab, o in parts}
    variant = next((o.variant for _, o in parts if o.variant), "")
    return Outcome(verdict, main.expected, measured, bind.error, bind.tolerance, note, evidence,
                   variant, bind.holds or main.holds)


def binding(parts: list[tuple[str, Outcome]]) -> Outcome:
    """The check that sets a claim's verdict.

    The least favourable judged one, and among those the one farthest beyond (or nearest to)
    its tolerance. Its error and tolerance are the claim's, so that a claim is within tolerance
    when its binding check is.

    Args:
        parts: ``(label, outcome)`` of each check.

    Returns:
        The binding check's :class:`Outcome`.
    """
    judged = [o for _, o in parts if o.verdict != "open"] or [o for _, o in parts]
    worst = max(_RANK.get(o.verdict, -1) for o in judged)
    cands = [o for o in judged if _RANK.get(o.verdict, -1) == worst]

    def ratio(o: Outcome) -> float:
        if o.error is None or o.tolerance is None:
            return -math.inf
        if o.tolerance == 0:
            return math.inf if o.error > 0 else 0.0
        return o.error / o.tolerance

    return max(cands, key=ratio)


def check_rows(parts: list[tuple[str, Outcome]]) -> list[dict[str, Any]]:
    """One row per check of a claim: label, verdict, error, tolerance, within tolerance.

    Args:
        parts: ``(label, outcome)`` of each check.

    Returns:
        The rows, as dicts (with ``measured``).
    """
    return [{"check": lab, "verdict": o.verdict, "error": o.error, "tolerance": o.tolerance,
             "within_tolerance": o.within_tolerance, "measured": o.measured}
            for lab, o in parts]


def _as_list(v) -> list:
    return [] if v is None else (v if isinstance(v, list) else [v])


def run_claim(c: Claim, supports: bool = True) -> Entry:
    """Run a claim's check and (``supports=True``) every further check that supports it.

    Args:
        c: the claim.
        supports: whether to run the supporting checks too.

    Returns:
        The claim's :class:`Entry`.
    """
    t0 = time.perf_counter()
    parts = [("analytic" if c.kind != "simulation" else "check",
              _run_check(c.check) if c.check else Outcome("open", note=c.open_note))]
    if supports:
        parts += [(label, _run_check(fn)) for label, fn in c.support]
    out = merge(parts)
    dt = time.perf_counter() - t0
    return Entry(
        c.id, c.where, c.statement, c.kind, out.verdict, out.expected, out.measured,
        out.error, out.tolerance, dt, out.note, out.evidence, check_rows(parts),
        [{"test": k, "verdict": v} for k, v in c.falsifiers.items()], c.irrefutable,
        out.variant, out.holds, c.section,
    )


def run(only: list[str] | None = None, progress: Callable[[str], None] | None = None,
        workers: int | None = None) -> list[Entry]:
    """Run the checks (all, or the ids in ``only``) and return their entries in registry order.

    With ``workers`` > 1 every claim is a task on a local dask cluster of that many
    single-thread workers (:mod:`verification.studies.pool`; a claim's own runs become subtasks
    on the same cluster), the slow ones first (:data:`verification.claims.EXPECTED_S`).

    Args:
        only: the claim ids to run (None: all).
        progress: called with each claim id as it starts (sequential) or ends (parallel).
        workers: the number of workers (None or 1: sequential).

    Returns:
        The :class:`Entry` of each claim.

    Raises:
        KeyError: for an unknown claim id.
    """
    reg = load_all()
    ids = list(reg) if not only else only
    unknown = [i for i in ids if i not in reg]
    if unknown:
        raise KeyError(f"unknown claim id(s) {unknown}; known ids: {sorted(reg)}")
    if workers is not None and workers > 1 and len(ids) > 1:
        return _run_parallel(ids, workers, progress)
    entries = []
    for i in ids:
        if progress:
            progress(i)
        entries.append(run_claim(reg[i]))
    return entries


def _claims_task(cids: tuple[str, ...], *_after: Any) -> list[Entry]:
    """Claims as one task, in order (``_after``: the results of the tasks it waited for)."""
    reg = load_all()
    return [run_claim(reg[c]) for c in cids]


def uses_kernels(c: Claim) -> bool:
    """Whether the claim's checks run the numba kernels (its module is one of KERNEL_MODULES).

    Args:
        c: the claim.

    Returns:
        True if a check's module is in :data:`verification.claims.KERNEL_MODULES`.
    """
    from .claims import KERNEL_MODULES

    fns = [f for f in (c.check, *(fn for _, fn in c.support)) if f is not None]
    return any(f.__module__.rsplit(".", 1)[-1] in KERNEL_MODULES for f in fns)


def _tasks(ids: list[str]) -> list[tuple[str, ...]]:
    """The claims of ``ids`` as tasks: a group of verification.claims.TOGETHER whose members
    are all asked for is one task, every other claim one of its own; slow ones first."""
    from .claims import EXPECTED_S, TOGETHER

    tasks, taken = [], set()
    for group in TOGETHER:
        if all(i in ids for i in group):
            tasks.append(tuple(group))
            taken |= set(group)
    tasks += [(i,) for i in ids if i not in taken]
    return sorted(tasks, key=lambda t: -sum(EXPECTED_S.get(i, 0.0) for i in t))


def submit(client, ids: list[str], warm=None) -> dict[Any, tuple[str, ...]]:
    """The claims of ``ids`` as tasks of ``client``, the kernel users after the future ``warm``.

    The kernels are compiled once, then loaded by every worker (two workers would compile them
    side by side); claims of a group of :data:`verification.claims.TOGETHER` that are all asked
    for form one task; slow ones first.

    Args:
        client: a dask distributed client.
        ids: the claim ids.
        warm: the warm-up future, or None.

    Returns:
        future -> the claim ids of its task.
    """
    from .studies import pool

    reg = load_all()
    tasks = _tasks(ids)
    out = {}
    for k, t in enumerate(tasks):
        after = (warm,) if warm is not None and any(uses_kernels(reg[i]) for i in t) else ()
        out[client.submit(pool.one_thread, _claims_task, t, *after,
                          key=f"claims-{'+'.join(t)}", priority=len(tasks) - k)] = t
    return out


def gather(futures: dict[Any, tuple[str, ...]], progress: Callable[[str], None] | None = None,
           on_entry: Callable[[Entry], None] | None = None) -> dict[str, Entry]:
    """The entries of :func:`submit`'s futures as they finish.

    Args:
        futures: future -> claim ids, as :func:`submit` returns.
        progress: called with each claim id as its entry arrives.
        on_entry: called with each entry as it arrives.

    Returns:
        claim id -> :class:`Entry`.
    """
    from dask.distributed import as_completed

    done = {}
    for fut in as_completed(futures):
        for e in fut.result():
            done[e.id] = e
            if on_entry:
                on_entry(e)
            if progress:
                progress(e.id)
    return done


def _run_parallel(ids: list[str], workers: int,
                  progress: Callable[[str], None] | None) -> list[Entry]:
    from .studies import pool

    with pool.client(n_workers=workers) as client:
        warm = pool.submit_warm_up(client)
        done = gather(submit(client, ids, warm), progress)
    return [done[i] for i in ids]
