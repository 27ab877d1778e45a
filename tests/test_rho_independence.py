"""numerics.rho solves Eq. (4) from the model alone: it imports nothing from theory (whose
derivations it checks), numerics.avalanche, verification, figures or the application."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RHO = ROOT / "numerics" / "rho"
FORBIDDEN = ("theory", "numerics.avalanche", "verification", "figures", "avalanches")


def _refused(module: str) -> bool:
    return any(module == f or module.startswith(f + ".") for f in FORBIDDEN)


def test_sources_import_only_numerics_rho_and_libraries():
    bad = []
    for path in sorted(RHO.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0
                     else [])
            bad += [f"{path.name}: {n}" for n in names if _refused(n)]
    assert not bad, bad


def test_importing_every_module_loads_none_of_them():
    mods = ", ".join(f"numerics.rho.{p.stem}" for p in sorted(RHO.glob("*.py"))
                     if p.stem != "__init__")
    r = subprocess.run([sys.executable, "-c", f"import {mods}\nimport sys; print(*sys.modules)"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    bad = [m for m in r.stdout.split() if _refused(m)]
    assert not bad, bad
