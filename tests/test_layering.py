"""Layering: theory/ stands alone and stays light."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_theory_pulls_in_no_numba_matplotlib_or_numerics():
    code = (
        "import sys, theory\n"
        "theory.existence_limit(1.2); theory.front_speed(0.3); theory.neutral_curve(1.5)\n"
        "theory.amplitude_coefficients(); theory.alpha_coefficient()\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in "
        "('numba', 'matplotlib', 'numerics', 'verification', 'figures')]\n"
        "print(bad); sys.exit(1 if bad else 0)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr


def test_theory_sources_import_no_other_project_package():
    for path in (ROOT / "theory").glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [
                    node.module or ""]
                for n in names:
                    top = n.split(".")[0]
                    assert top not in ("numerics", "verification", "figures"), (path, n)
