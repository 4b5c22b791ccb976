"""The package layout keeps the pipeline one-way: derivation -> generated -> runtime -> analyses
-> sweeps / paper -> cli, with no import cycles (imports inside functions included)."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("stickslip", "derivation")
#: the pipeline stage of each stickslip module (by first dotted component below ``stickslip``);
#: modules not listed are analyses
RANK = {"errors": 0, "paths": 0, "support": 0, "compiler": 1, "manifest": 1, "trust": 1, "params": 1,
        "system": 1, "trajectory": 1, "grid": 2, "runs": 2, "stiff": 2, "stiffness": 2, "stepcheck": 2,
        "symmetry": 2, "sweeps": 4, "paper": 4, "cli": 5}
ANALYSES = 3
#: what derivation may use of the runtime: the leaves, the manifest schema it writes to (and its
#: defaults, such as the box) and the System it hands back
DERIVATION_MAY_IMPORT = {"stickslip.errors", "stickslip.paths", "stickslip.support", "stickslip.manifest",
                         "stickslip.system", "stickslip.trust"}
#: only these stages may import the SymPy side
MAY_IMPORT_DERIVATION = ("stickslip.paper", "stickslip.cli")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """Every project module ``name`` imports, at any depth of the file (functions included)."""
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            root = base[:len(base) - node.level + 1] if node.level else []
            mod = ".".join(root + ([node.module] if node.module else []))
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: _imports(m, p, set(mods)) for m, p in mods.items()}


def _rank(module: str) -> int:
    parts = module.split(".")
    return RANK.get(parts[1], ANALYSES) if len(parts) > 1 else 6  # the package itself: the public API


def test_no_import_cycles():
    graph = _graph()
    state: dict[str, int] = {}
    cycles = []

    def visit(m, stack):
        state[m] = 1
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack + [n])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, f"import cycles: {cycles}"


def test_no_import_points_back_up_the_pipeline():
    bad = []
    for m, targets in _graph().items():
        for t in targets:
            if m.startswith("derivation"):
                if t.startswith("stickslip") and t not in DERIVATION_MAY_IMPORT:
                    bad.append(f"{m} -> {t}")
            elif t.startswith("derivation"):
                if not m.startswith(MAY_IMPORT_DERIVATION):
                    bad.append(f"{m} -> {t} (the runtime needs no SymPy)")
            elif t != "stickslip" and _rank(t) > _rank(m):  # the package itself only gives __version__
                bad.append(f"{m} (stage {_rank(m)}) -> {t} (stage {_rank(t)})")
    assert not bad, "imports against the pipeline:\n" + "\n".join(sorted(bad))


def test_the_checker_sees_imports_inside_functions(tmp_path):
    """The walk must find a function-level import (else the two tests above could pass vacuously)."""
    f = tmp_path / "mod.py"
    f.write_text("def f():\n    from .system import System\n    return System\n")
    assert _imports("stickslip.mod", f, {"stickslip.system", "stickslip.mod"}) == {"stickslip.system"}


def test_import_stickslip_is_light_and_the_api_is_at_the_top():
    code = ("import sys, stickslip as ss; f = ss.simulate; s = ss.System; r = ss.reproduce; "
            "assert callable(f) and callable(r) and 'sympy' not in sys.modules, 'SymPy was imported'")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_public_names_are_not_shadowed_by_submodules():
    """``ss.simulate`` must stay the function even after every submodule has been imported
    (a submodule of the same name would replace it on the package)."""
    code = ("import importlib, pkgutil, types, stickslip as ss\n"
            "for m in pkgutil.walk_packages(ss.__path__, 'stickslip.'):\n"
            "    if not m.name.endswith('__main__'):\n"
            "        importlib.import_module(m.name)\n"
            "bad = [n for n, mod in ss._API.items() if mod and isinstance(getattr(ss, n), types.ModuleType)]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_every_package_is_installed():
    """A non-editable install carries only the packages pyproject.toml lists: every folder with an
    __init__.py must be there (a missing one works in a checkout and fails when installed)."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(f.parent.relative_to(ROOT).parts) for pkg in PACKAGES for f in (ROOT / pkg).rglob("__init__.py")}
    assert found <= listed, f"packages missing from pyproject.toml: {sorted(found - listed)}"
