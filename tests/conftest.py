"""Test-session settings.

BLAS threads: the machine has 2 cores shared by every job; OpenBLAS's own threading then
slows small dense eigen-solves by ~100x (oversubscription). One thread per process.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import pytest  # noqa: E402


@pytest.fixture
def falsify(request):
    """``falsify(outcome)`` asserts that a falsifier test's stand-in measurement gives the
    verdict declared for this test (``verification.registry.falsifiers``): the declaration in
    the claims module and the test cannot drift apart."""
    from verification.registry import declared_falsifier

    cid, verdict = declared_falsifier(request.node.nodeid)
    judged = []

    def check(outcome):
        judged.append(outcome.verdict)
        assert outcome.verdict == verdict, (
            f"{cid}: stand-in gave {outcome.verdict!r}, declared {verdict!r}\n{outcome.note}")
        return outcome

    yield check
    # a falsifier that never hands its outcome over asserts nothing about the verdict
    if not judged:
        pytest.fail(f"{request.node.nodeid}: a declared falsifier of {cid} that never called "
                    "falsify(outcome)")
