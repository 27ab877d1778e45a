"""Layering: theory/ stands alone and stays light; so does numerics.support, the helpers every
layer shares. The packages import downward only:

    theory  <-  numerics (rho, avalanche)  <-  verification.studies  <-  verification.claims
            <-  figures (reads studies and the report)  <-  avalanches (the command)

checked on every import statement of every source file (those inside functions too,
relative imports resolved), plus at run time: importing every figure module registers no
claim."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _modules_loaded_by(code: str) -> list[str]:
    """The modules a fresh interpreter holds after running ``code`` in the project root."""
    r = subprocess.run([sys.executable, "-c", code + "\nimport sys; print(*sys.modules)"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return r.stdout.split()


def test_import_theory_pulls_in_no_numba_matplotlib_or_numerics():
    loaded = _modules_loaded_by(
        "import theory\n"
        "theory.existence_limit(1.2); theory.front_speed(0.3); theory.neutral_curve(1.5)\n"
        "theory.amplitude_coefficients(); theory.alpha_coefficient()")
    bad = [m for m in loaded
           if m.split(".")[0] in ("numba", "matplotlib", "numerics", "verification", "figures")]
    assert not bad, bad


def _absolute_imports(folder: Path):
    """(file, imported module) for every absolute import of the sources in ``folder``."""
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                yield from ((path, a.name) for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                yield path, node.module or ""


def test_theory_sources_import_no_other_project_package():
    for path, n in _absolute_imports(ROOT / "theory"):
        assert n.split(".")[0] not in ("numerics", "verification", "figures"), (path, n)


def test_numerics_support_is_light_and_stands_alone():
    """figures, verification.report and notebooks/render.py use numerics.support: importing
    it (and showing no bar) loads numpy only, none of numba, matplotlib, tqdm, scipy or
    another project package."""
    loaded = _modules_loaded_by(
        "import numerics.support as s\ns.progress_bar(0, 1, enabled=False).update(1)")
    bad = [m for m in loaded if m.split(".")[0] in (
        "numba", "matplotlib", "tqdm", "scipy", "theory", "verification", "figures")
        or m.startswith("numerics.") and not m.startswith("numerics.support")]
    assert not bad, bad
    for path, n in _absolute_imports(ROOT / "numerics" / "support"):
        assert n.split(".")[0] not in ("numerics", "theory", "verification", "figures"), (
            path, n)


def test_avalanche_params_and_the_simulate_command_import_light():
    """numerics.avalanche.params (and the command that uses it) load numpy only: theory
    (sympy) comes on the first call that needs the Eq. 12 coefficients, numba with the
    simulator."""
    loaded = _modules_loaded_by("import numerics.avalanche.params, avalanches.simulate")
    bad = [m for m in loaded if m.split(".")[0] in (
        "numba", "sympy", "scipy", "theory", "verification", "matplotlib")]
    assert not bad, bad


PACKAGES = ("theory", "numerics", "verification", "figures", "notebooks", "avalanches")


def _module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _resolve(path: Path, node: ast.ImportFrom) -> str:
    """Absolute name of the module an ImportFrom reads from."""
    if node.level == 0:
        return node.module or ""
    base = _module_of(path).split(".")
    if path.name != "__init__.py":
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _crossings(path: Path) -> list[str]:
    """Private names this file takes from another project module: ``from m import _x`` and
    ``alias._x`` where alias is a project module bound by an import."""
    tree, here, out, aliases = ast.parse(path.read_text()), _module_of(path), [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            src = _resolve(path, node)
            if src.split(".")[0] not in PACKAGES or src == here:
                continue
            for a in node.names:
                if _private(a.name):
                    out.append(f"{path.name}: from {src} import {a.name}")
                elif (ROOT / Path(*src.split("."), a.name)).with_suffix(".py").exists() or \
                        (ROOT / Path(*src.split("."), a.name)).is_dir():
                    aliases.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in PACKAGES and a.asname:
                    aliases.add(a.asname)
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and _private(node.attr)):
            out.append(f"{path.name}: {node.value.id}.{node.attr}")
    return out


def test_no_private_name_crosses_a_module():
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    bad = [c for p in files for c in _crossings(p)]
    assert not bad, bad


# ------------------------------------------------------------------------ the order of layers
def _imports(package: str):
    """(file, module) for every import in the sources under ``package`` (dotted; its files
    and subpackages), in functions as well, relative imports resolved; ``from m import x``
    gives m and m.x (x may be a submodule)."""
    for path in sorted((ROOT / Path(*package.split("."))).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                yield from ((path, a.name) for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                src = _resolve(path, node)
                yield path, src
                yield from ((path, f"{src}.{a.name}") for a in node.names)


def _under(module: str, prefixes) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def _violations(package: str, forbidden) -> list[str]:
    return sorted({f"{p.relative_to(ROOT)}: {m}" for p, m in _imports(package)
                   if _under(m, forbidden)})


#: package -> the project modules its sources must not import
LAYERS = {
    "theory": ("numerics", "verification", "figures", "avalanches", "notebooks"),
    "numerics": ("verification", "figures", "avalanches", "notebooks"),
    "numerics.rho": ("theory", "numerics.avalanche", "numerics.depth"),
    "numerics.avalanche": ("numerics.rho", "numerics.depth"),
    # the depth-resolved model shares the A-h parameters (params) and nothing else of it
    "numerics.depth": ("numerics.avalanche.simulator", "numerics.avalanche.kernels",
                       "numerics.avalanche.diagnostics", "numerics.avalanche.classify",
                       "numerics.avalanche.fronts", "numerics.avalanche.trackers"),
    "verification": ("figures", "avalanches", "notebooks"),
    "verification.studies": ("verification.claims", "verification.registry",
                             "verification.report", "figures", "avalanches"),
    "verification.claims": ("figures", "avalanches"),
    "figures": ("verification.claims", "verification.registry", "verification.report",
                "avalanches"),
}


@pytest.mark.parametrize("package", LAYERS)
def test_layers_import_downward_only(package):
    assert not _violations(package, LAYERS[package])


def test_the_layer_check_sees_relative_and_function_level_imports(tmp_path):
    """The scan resolves ``from ..claims import x`` and ``from . import claims`` and finds
    imports inside functions (the figures import lazily)."""
    pkg = ROOT / "verification" / "studies"
    path = pkg / "specs.py"
    tree = ast.parse("def f():\n    from ..claims import avalanches\n    from .. import report\n")
    found = {_resolve(path, n) + "." + n.names[0].name for n in ast.walk(tree)
             if isinstance(n, ast.ImportFrom)}
    assert found == {"verification.claims.avalanches", "verification.report"}
    assert _under("verification.claims.avalanches", LAYERS["verification.studies"])
    assert not _under("verification.studies.runs", LAYERS["figures"])


def test_importing_every_figure_registers_no_claim():
    """Drawing needs the figure modules; importing them all (and the figures registry's
    listing) loads no claims module, the registry stays empty, and no figure imports the
    command."""
    code = ("from figures import registry as F\n"
            "import importlib\n"
            "for m in sorted(set(F.MODULES.values())):\n"
            "    importlib.import_module('figures.' + m)\n"
            "assert all(F.get(n) for n in F.MODULES)\n"
            "import verification.registry as R\n"
            "assert not R.REGISTRY, list(R.REGISTRY)\n")
    loaded = _modules_loaded_by(code)
    bad = [m for m in loaded if _under(m, ("verification.claims", "verification.report",
                                           "avalanches"))]
    assert not bad, bad


def test_studies_register_no_claim():
    """The experiments shared by claims and figures load no claims module when imported."""
    import pkgutil

    import verification.studies as st

    names = [m.name for m in pkgutil.iter_modules(st.__path__)]
    code = "".join(f"import verification.studies.{n}\n" for n in names) + (
        "import verification.registry as R\nassert not R.REGISTRY, list(R.REGISTRY)\n")
    loaded = _modules_loaded_by(code)
    assert not [m for m in loaded if _under(m, ("verification.claims", "figures",
                                                "avalanches"))]
