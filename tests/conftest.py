"""Test-session settings.

BLAS threads: the machine has 2 cores shared by every job; OpenBLAS's own threading then
slows small dense eigen-solves by ~100x (oversubscription). One thread per process.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
