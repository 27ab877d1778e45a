"""Render the derivation notebooks to .ipynb with their outputs: `make notebooks`.

Each `notebooks/*.py` (jupytext percent format; this file excepted) is converted with jupytext,
executed cell by cell with nbclient in a kernel that runs *this* Python (the project's .venv when
called as `.venv/bin/python notebooks/render.py`), and written, outputs included, to
`report/notebooks/<name>.ipynb`.

    .venv/bin/python notebooks/render.py [--out DIR] [--timeout SECONDS] [NAME.py ...]

The kernel is described by a kernelspec written into a temporary directory (argv[0] =
sys.executable) and looked up only there, so no kernelspec of the user's (~/.local, ~/.jupyter)
can replace it; the kernel's connection file and sockets (IPC transport) and its IPython profile
also live in that temporary directory, so nothing is written to the user's home. Every notebook
is written to a temporary file in the output directory and renamed into place once it has run
without error: a failed or interrupted run leaves the previous .ipynb untouched.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parent
ROOT = NOTEBOOKS.parent
DEFAULT_OUT = ROOT / "report" / "notebooks"
# per-cell limit: the slowest cell takes about 10 s on two cores (the 20-digit h_s near
# delta = 1/2 in asymptotics.py); 600 s only stops a cell that hangs
CELL_TIMEOUT_S = 600
# kernel start-up limit: a cold start (imports, numba cache) takes a few seconds
STARTUP_TIMEOUT_S = 120
KERNEL_NAME = "avalanches-venv"
# what the written .ipynb names as its kernel: the standard ipykernel name, which any Jupyter
# has; the outputs stored in the file do not depend on it
NOTEBOOK_KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)",
                       "language": "python"}


def notebook_sources(folder: Path = NOTEBOOKS) -> list[Path]:
    """The jupytext percent-format notebooks of `folder` (every *.py with a `# %%` cell but
    this script), sorted by name."""
    me = Path(__file__).resolve()
    return sorted(p for p in folder.glob("*.py")
                  if p.resolve() != me and "\n# %%" in "\n" + p.read_text())


@contextlib.contextmanager
def venv_kernel(python: str = sys.executable) -> Iterator[type]:
    """A kernel-manager class whose only kernel runs `python -m ipykernel_launcher`.

    Within the context the environment variables that would make Jupyter or IPython read or
    write the user's home (runtime directory, IPython profile) point to a temporary directory.
    """
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from traitlets import default

    with tempfile.TemporaryDirectory(prefix="avalanches-kernel-") as tmp:
        spec_dir = Path(tmp, "kernels", KERNEL_NAME)
        spec_dir.mkdir(parents=True)
        spec = {"argv": [python, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": f"Python ({python})", "language": "python"}
        (spec_dir / "kernel.json").write_text(json.dumps(spec, indent=1))
        kernel_dirs = [str(spec_dir.parent)]

        class VenvKernelManager(AsyncKernelManager):
            @default("kernel_spec_manager")
            def _kernel_spec_manager_default(self):
                return KernelSpecManager(kernel_dirs=kernel_dirs, parent=self)

            @default("transport")
            def _transport_default(self):
                return "ipc"  # unix sockets in the private runtime directory, not TCP ports

        env = {"JUPYTER_RUNTIME_DIR": str(Path(tmp, "runtime")),
               "IPYTHONDIR": str(Path(tmp, "ipython")),
               "JUPYTER_PLATFORM_DIRS": "1"}
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        try:
            yield VenvKernelManager
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def execute(source: Path, manager_class: type, timeout: int = CELL_TIMEOUT_S):
    """The notebook of the jupytext script `source`, executed (nbformat NotebookNode).

    Raises nbclient's CellExecutionError (with the cell's traceback) when a cell fails and
    CellTimeoutError when one runs past `timeout` seconds.
    """
    import jupytext
    from nbclient import NotebookClient

    nb = jupytext.read(source)
    nb.metadata.pop("jupytext", None)  # the .ipynb is an output, not paired with the script
    nb.metadata["kernelspec"] = dict(NOTEBOOK_KERNELSPEC)
    client = NotebookClient(nb, timeout=timeout, startup_timeout=STARTUP_TIMEOUT_S,
                            kernel_name=KERNEL_NAME, kernel_manager_class=manager_class,
                            resources={"metadata": {"path": str(ROOT)}})
    client.execute()
    nb.metadata["kernelspec"] = dict(NOTEBOOK_KERNELSPEC)
    return nb


def write_atomic(nb, target: Path) -> None:
    """Write `nb` to `target` through a temporary file in the same directory."""
    import nbformat

    from numerics.support import atomic_open

    with atomic_open(target, "w") as fh:
        nbformat.write(nb, fh)


def render(sources: Sequence[Path], out: Path = DEFAULT_OUT, timeout: int = CELL_TIMEOUT_S,
           log=print) -> dict[Path, BaseException | None]:
    """Execute every notebook of `sources` and write it to `out`/<name>.ipynb.

    Returns {source: None or the exception that stopped it}; a notebook that fails is not
    written (its previous .ipynb, if any, stays).
    """
    results: dict[Path, BaseException | None] = {}
    with venv_kernel() as manager_class:
        for src in sources:
            src = Path(src)
            target = Path(out) / f"{src.stem}.ipynb"
            t0 = time.perf_counter()
            try:
                write_atomic(execute(src, manager_class, timeout), target)
            except Exception as exc:  # report it, go on with the next notebook
                results[src] = exc
                msg = re.sub(r"\x1b\[[0-9;]*m", "", str(exc))  # the kernel's colours
                log(f"FAILED {src.name} after {time.perf_counter() - t0:.1f} s:\n{msg}")
            else:
                results[src] = None
                log(f"{src.name} -> {target} ({time.perf_counter() - t0:.1f} s)")
    return results


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", type=Path,
                    help="jupytext scripts to render (default: every notebooks/*.py)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT,
                    help=f"output directory (default {DEFAULT_OUT.relative_to(ROOT)})")
    ap.add_argument("--timeout", type=int, default=CELL_TIMEOUT_S,
                    help=f"seconds allowed per cell (default {CELL_TIMEOUT_S})")
    args = ap.parse_args(argv)
    sources = args.notebooks or notebook_sources()
    t0 = time.perf_counter()
    results = render(sources, args.out, args.timeout)
    failed = [s.name for s, e in results.items() if e is not None]
    print(f"{len(results) - len(failed)} of {len(results)} notebooks rendered into {args.out} "
          f"in {time.perf_counter() - t0:.1f} s" + (f"; failed: {', '.join(failed)}"
                                                      if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
