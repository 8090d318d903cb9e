"""The package layout of issue 13 for the orchestration layer, :mod:`granflow.silo`: its
modules stay short, it imports no interface or presentation module, and the old module
:mod:`granflow.hopper` keeps its names for one release, with a deprecation warning."""

import ast
import importlib
import sys
import warnings
from pathlib import Path

SILO = Path(__file__).resolve().parents[1] / "src" / "granflow" / "silo"
#: The modules the orchestration must not import (they import it).
FORBIDDEN = {"cli", "sweep", "plotting", "report", "export", "bench", "verify", "outdir"}


def _trees():
    return {path.name: ast.parse(path.read_text(encoding="utf-8")) for path in sorted(SILO.glob("*.py"))}


def test_the_silo_modules_and_functions_are_short():
    long = []
    for name, tree in _trees().items():
        lines = len((SILO / name).read_text(encoding="utf-8").splitlines())
        if lines > 600:
            long.append(f"{name}: {lines} lines")
        long += [f"{name}: {node.name}, {node.end_lineno - node.lineno + 1} lines" for node in ast.walk(tree)
                 if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno + 1 > 80]
    assert len(_trees()) >= 6
    assert not long, long


def test_the_silo_imports_no_interface_or_presentation_module():
    found = []
    for name, tree in _trees().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                module = (node.module or "").split(".")
                # ``from ..x import`` is granflow.x; ``from granflow.x import`` as well
                target = module[0] if node.level == 2 else module[1] if module[0] == "granflow" else None
                names = [target] if target else ([a.name for a in node.names] if node.level == 2 else [])
                found += [f"{name}: {t}" for t in names if t in FORBIDDEN]
    assert not found, found


def test_the_old_module_keeps_its_names_and_warns():
    import granflow
    from granflow.silo import regions, vertices

    sys.modules.pop("granflow.hopper", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hopper = importlib.import_module("granflow.hopper")
    assert any(issubclass(w.category, DeprecationWarning) and "granflow.silo" in str(w.message) for w in caught)
    assert hopper.solve_hopper is granflow.solve_hopper
    assert hopper._seed_fractions is vertices._seed_fractions
    assert hopper.WEAK_JUMP_DEG == regions.WEAK_JUMP_DEG and hopper.MAX_SEED_INTERVALS == vertices.MAX_SEED_INTERVALS
    assert hopper.BOUNDARY_CODES == {"axis": 1, "wall": 2, "line": 3}
