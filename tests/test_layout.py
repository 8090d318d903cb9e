"""The package layout of issue 13: the orchestration layer, :mod:`granflow.silo`, the numerics,
:mod:`granflow.net`, the exact solutions, :mod:`granflow.exact`, the result, :mod:`granflow.results`,
and the design methods, :mod:`granflow.design`.  Their modules and functions stay short, they
import no layer above them (no interface or presentation module; the numerics not the
orchestration, the exact fields or the results either; the result nothing of its presentation;
the design methods no matplotlib and no solver), the old modules :mod:`granflow.hopper` and
:mod:`granflow.massflow` and the method ``HopperResult.save`` keep working for one release, with
a deprecation warning, and only the corner-root cache of :mod:`granflow.exact` touches files."""

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

SILO = Path(__file__).resolve().parents[1] / "src" / "granflow" / "silo"
EXACT = Path(__file__).resolve().parents[1] / "src" / "granflow" / "exact"
def _fresh_import(name, says):
    """Import the deprecated module ``name`` anew; assert it warns ``DeprecationWarning`` naming ``says``."""
    sys.modules.pop(name, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(name)
    assert any(issubclass(w.category, DeprecationWarning) and says in str(w.message) for w in caught), name
    return module


def _package_trees(folder):
    """The parsed modules of a package folder, by file name."""
    return {path.name: ast.parse(path.read_text(encoding="utf-8")) for path in sorted(folder.glob("*.py"))}


#: The modules the orchestration must not import (they import it).
FORBIDDEN = {"cli", "sweep", "plotting", "report", "export", "bench", "verify", "outdir"}


def test_the_silo_imports_no_interface_or_presentation_module():
    found = [f"{name}: {m}" for name, tree in _package_trees(SILO).items() for m in _imports_of(tree, "silo")
             if m in FORBIDDEN]
    assert not found, found


def test_the_old_module_keeps_its_names_and_warns():
    import granflow
    from granflow.silo import regions, vertices

    hopper = _fresh_import("granflow.hopper", "granflow.silo")
    assert hopper.solve_hopper is granflow.solve_hopper
    assert hopper._seed_fractions is vertices._seed_fractions
    assert hopper.WEAK_JUMP_DEG == regions.WEAK_JUMP_DEG and hopper.MAX_SEED_INTERVALS == vertices.MAX_SEED_INTERVALS
    assert hopper.BOUNDARY_CODES == {"axis": 1, "wall": 2, "line": 3}


# --------------------------------------------------------------------------------------------
# granflow.exact


def _granflow_imports(tree):
    """The granflow modules a module of :mod:`granflow.exact` imports (``..physics``,
    ``granflow.physics``: ``physics``; ``.radial``: ``exact.radial``), function-level imports
    included: :func:`_imports_of` without the other packages."""
    granflow = {p.stem for p in PACKAGE.iterdir() if p.suffix == ".py" or (p / "__init__.py").is_file()}
    return {m for m in _imports_of(tree, "exact") if m.startswith("exact.") or m in granflow}


#: The modules above the exact solutions: they may import it, never the other way round.
ABOVE_EXACT = {"silo", "net", "corner_net", "interpolate", "_kernels", "unitprocess", "velocity", "results",
               "cli", "sweep", "plotting", "report", "export", "hopper", "bench", "verify", "outdir", "cases",
               "massflow", "limits", "config", "checks", "problem", "design"}


def test_the_exact_solutions_import_nothing_above_their_layer():
    allowed = {"physics", "errors", "progress", "_files", "_version"}  # (progress: a leaf, it imports nothing)
    found = {}
    for name, tree in _package_trees(EXACT).items():
        outside = {m for m in _granflow_imports(tree) if not m.startswith("exact.")}
        if outside - allowed:
            found[name] = sorted(outside - allowed)
        assert not outside & ABOVE_EXACT, (name, sorted(outside & ABOVE_EXACT))
    assert not found, found
    # the file helpers are the cache's alone
    users = {name for name, tree in _package_trees(EXACT).items() if "_files" in _granflow_imports(tree)}
    assert users == {"cache.py"}


def test_the_import_check_sees_a_forbidden_import():
    tree = ast.parse("from ..silo import solve\nfrom ..net import march\nfrom .radial import RadialField\n"
                     "def f():\n    from granflow.results import load\n")
    assert _granflow_imports(tree) == {"silo", "net", "exact.radial", "results"}


#: Calls that read or write files: builtins, numpy, json and pickle, pathlib (``os.remove`` and
#: the like need ``import os``, below).
FILE_CALLS = {"open", "atomic_file", "save", "savez", "savez_compressed", "savetxt", "load", "loadtxt", "fromfile",
              "tofile", "dump", "read_text", "write_text", "read_bytes", "write_bytes", "mkdir", "makedirs", "unlink"}
#: Modules whose import means files are handled.
FILE_MODULES = {"os", "pathlib", "shutil", "tempfile", "json", "pickle", "io", "glob"}


def _file_access(tree):
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
            if name in FILE_CALLS:
                found.add(name + "()")
        elif isinstance(node, ast.Import):
            found |= {"import " + a.name for a in node.names if a.name.split(".")[0] in FILE_MODULES}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            if (node.module or "").split(".")[0] in FILE_MODULES:
                found.add("from " + node.module)
    return found


def test_only_the_cache_of_the_exact_solutions_touches_files():
    trees = _package_trees(EXACT)
    found = {name: sorted(_file_access(tree)) for name, tree in trees.items() if name != "cache.py"}
    assert not any(found.values()), found
    assert {"open()", "dump()"} <= _file_access(trees["cache.py"])  # the check sees the cache's files


def test_importing_granflow_and_the_exact_solutions_imports_no_scipy_solver():
    code = ("import sys, granflow, granflow.exact, granflow.silo.solve; "
            "print(sorted(m for m in ('scipy.integrate', 'scipy.optimize') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_exact_solutions_keep_their_names():
    from granflow import exact
    from granflow.exact import cache, corner, corner_field, critical, radial, rough_corner, uniform

    assert exact.free_surface_corner is corner.free_surface_corner
    assert exact.radial_field is radial.radial_field and exact.RadialField is radial.RadialField
    assert exact.conical_critical_half_angle is critical.conical_critical_half_angle
    assert exact.CornerField is corner_field.CornerField and exact._corner_rhs is corner_field._corner_rhs
    assert exact.rough_wall_corner_lines is rough_corner.rough_wall_corner_lines
    assert exact.weightless_hopper is uniform.weightless_hopper and exact._RootCache is cache._RootCache
    for name in ("rankine_p", "rankine_psi", "prandtl_nq", "lancellotta_kp", "lancellotta_jumps_kp",
                 "RoughCornerFamily", "rough_wall_corner_family", "ROUGH_CORNER_LOG_B", "_corner_jumps",
                 "_corner_minus_state", "_corner_root_by_line", "_corner_field_vector"):
        assert hasattr(exact, name), name
    assert set(exact.__all__) <= set(dir(exact))


# --------------------------------------------------------------------------------------------
# granflow.results, granflow.run and granflow.design

PACKAGE = SILO.parent
RESULTS = PACKAGE / "results"
DESIGN = PACKAGE / "design"
#: What the result type must not import: its presentation imports it, the interface calls it.
ABOVE_RESULTS = {"export", "report", "plotting", "cli", "sweep", "run", "outdir", "silo", "bench", "verify"}


def _imports_of(tree, package):
    """The granflow modules a module of the subpackage ``package`` imports (top-level names:
    ``..export`` is ``export``, ``.result`` is ``package.result``; for a module of granflow
    itself, ``package`` ``""``, ``.export`` is ``export``) and the other packages it imports
    (``matplotlib``), function-level imports included."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = (node.module or "").split(".")
            if node.level == 2 or (node.level == 0 and module[0] == "granflow"):
                parts = module if node.level == 2 else module[1:]
                found |= {parts[0]} if parts and parts[0] else {a.name for a in node.names}
            elif node.level == 1:  # a module of the package (of granflow itself: package "")
                prefix = f"{package}." if package else ""
                found |= {prefix + (module[0] if module[0] else a.name) for a in node.names}
            else:
                found.add(module[0])
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] if a.name.startswith("granflow.") else a.name.split(".")[0]
                      for a in node.names}
    return found


def _enclosing(tree, node_wanted):
    """The names of the functions (and methods) that enclose ``node_wanted``."""
    names = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and any(n is node_wanted for n in ast.walk(node)):
            names.append(node.name)
    return names


def _long(folder):
    long = []
    for name, tree in _package_trees(folder).items():
        lines = len((folder / name).read_text(encoding="utf-8").splitlines())
        if lines > 600:
            long.append(f"{name}: {lines} lines")
        long += [f"{name}: {node.name}, {node.end_lineno - node.lineno + 1} lines" for node in ast.walk(tree)
                 if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
                 and node.end_lineno - node.lineno + 1 > 80]
    return long


def test_the_result_type_imports_nothing_of_its_presentation_or_the_interface():
    found = {}
    for name, tree in _package_trees(RESULTS).items():
        outside = {m for m in _imports_of(tree, "results") if not m.startswith("results.")} & ABOVE_RESULTS
        if outside:
            found[name] = sorted(outside)
    # the one exception: the deprecated alias HopperResult.save calls granflow.run.save
    assert found == {"result.py": ["run"]}, found
    tree = _package_trees(RESULTS)["result.py"]
    late = [node for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module == "run"]
    assert len(late) == 1 and _enclosing(tree, late[0]) == ["save"]
    assert not {"matplotlib", "meshio"} & set().union(*(_imports_of(t, "results") for t in _package_trees(RESULTS).values()))


def test_the_presentation_may_import_the_result_and_the_writer_sits_above_it():
    writer = _imports_of(ast.parse((PACKAGE / "run.py").read_text(encoding="utf-8")), "")
    assert {"results", "export", "report", "plotting", "outdir", "silo"} <= writer
    assert not {"cli", "sweep"} & writer
    for name in ("export", "report", "plotting"):
        imports = _imports_of(ast.parse((PACKAGE / f"{name}.py").read_text(encoding="utf-8")), "")
        assert not {"run", "cli", "sweep"} & imports, (name, imports)
    # one single-run path: granflow hopper and every sweep case call granflow.run.run_case
    for name in ("cli", "sweep"):
        text = (PACKAGE / f"{name}.py").read_text(encoding="utf-8")
        assert "from .run import run_case" in text and "solve_and_save" not in text, name
    import granflow.sweep

    assert not hasattr(granflow.sweep, "run_case") and not hasattr(granflow.sweep, "solve_and_save")


def test_the_design_package_draws_nothing_and_calls_no_solver():
    forbidden = {"matplotlib", "silo", "cli", "plotting", "sweep", "results", "run", "export", "report", "_files",
                 "outdir"}
    found = {}
    for name, tree in _package_trees(DESIGN).items():
        bad = _imports_of(tree, "design") & forbidden
        if bad:
            found[name] = sorted(bad)
    assert not found, found
    code = "import sys, granflow.design, granflow.design.massflow; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_import_check_of_a_subpackage_sees_matplotlib_and_late_imports():
    tree = ast.parse("import matplotlib.pyplot as plt\nfrom ..plotting import x\nfrom .slices import y\n"
                     "def f():\n    from granflow.silo import solve_hopper\n    import granflow.cli\n")
    assert _imports_of(tree, "design") == {"matplotlib", "plotting", "design.slices", "silo", "cli"}


def test_the_old_paths_of_results_and_design_keep_working():
    import granflow
    from granflow import design, plotting, results, run
    from granflow.design import en1991, massflow, slices
    from granflow.results import result

    assert granflow.load is result.load and results.HopperResult is result.HopperResult
    assert granflow.save is run.save and results.KEEP is result.KEEP and results.check_keep is result.check_keep
    assert design.en1991_hopper_discharge_pressure is en1991.en1991_hopper_discharge_pressure
    assert design.slice_vertical_pressure is slices.slice_vertical_pressure and design.HopperPressure is en1991.HopperPressure
    assert design.slice_exponent is slices.slice_exponent and design.en1991_exponent is en1991.en1991_exponent
    old = _fresh_import("granflow.massflow", "granflow.design.massflow")
    assert old.critical_half_angle is massflow.critical_half_angle and old.boundary_curve is massflow.boundary_curve
    assert old.near_singular is massflow.near_singular and old.approximate_half_angle is massflow.approximate_half_angle
    assert old.write_chart is plotting.write_massflow_chart and old.plot_chart is plotting.plot_massflow_chart


def test_the_old_save_method_warns_and_writes_the_same_folder(tmp_path):
    import granflow

    result = granflow.solve_hopper(top="radial", resolution=6)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        folder = result.save(tmp_path / "old", figures=False, keep="tables")
    assert any(issubclass(w.category, DeprecationWarning) and "granflow.save" in str(w.message) for w in caught)
    new = granflow.save(result, tmp_path / "new", figures=False, keep="tables")
    assert sorted(p.name for p in folder.iterdir()) == sorted(p.name for p in new.iterdir()) == ["summary.json",
                                                                                                 "wall.csv"]
    assert (folder / "wall.csv").read_bytes() == (new / "wall.csv").read_bytes()


NET = SILO.parent / "net"
#: What the numerics must not import: every layer above them.
NET_FORBIDDEN = {"silo", "hopper", "results", "cli", "sweep", "plotting", "report", "export", "exact", "bench",
                 "verify", "outdir", "cases", "checks", "design", "limits", "massflow", "velocity", "problem", "config"}
#: Compiled kernels longer than 80 lines, each one formula (none today).
NET_LONG_KERNELS = set()


def test_the_net_imports_only_the_physics_and_the_errors():
    found = []
    for name, tree in _package_trees(NET).items():
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                module = (node.module or "").split(".")
                if node.level == 2:  # ``from ..x import`` is granflow.x, ``from .. import x`` as well
                    targets = [module[0]] if module[0] else [a.name for a in node.names]
                elif node.level == 0 and module[0] == "granflow":
                    targets = [module[1]] if len(module) > 1 else [a.name for a in node.names]
                else:
                    targets = []
                found += [f"{name}: {t}" for t in targets
                          if t in NET_FORBIDDEN or t not in {"physics", "errors", "net"}]
            elif isinstance(node, ast.Import):
                found += [f"{name}: {a.name}" for a in node.names if a.name.startswith("granflow")]
    assert not found, found


def test_the_old_numerics_modules_are_gone():
    """:mod:`granflow.corner_net`, :mod:`granflow.interpolate`, :mod:`granflow.unitprocess` and
    :mod:`granflow._kernels` were private: they moved into :mod:`granflow.net` without aliases."""
    for old in ("corner_net", "interpolate", "unitprocess", "_kernels"):
        assert not (SILO.parent / f"{old}.py").exists(), old
    import granflow.net

    assert {"CauchyData", "Net", "Row", "march", "LineBoundary", "DiscontinuityBoundary"} <= set(granflow.net.__all__)


# --------------------------------------------------------------------------------------------
# granflow.physics

PHYSICS = SILO.parent / "physics"
#: The third-party and standard modules the physics layer may import.
PHYSICS_ALLOWED = {"numpy", "math", "dataclasses", "__future__"}


def test_the_physics_imports_nothing_of_granflow_but_the_errors():
    """The bottom layer: NumPy, :mod:`math` and :mod:`granflow.errors`, and its own modules."""
    allowed = PHYSICS_ALLOWED | {"errors"}
    found = [f"{name}: {m}" for name, tree in _package_trees(PHYSICS).items() for m in _imports_of(tree, "physics")
             if not m.startswith("physics.") and m.split(".")[0] not in allowed]
    assert not found, found


def test_the_physics_keeps_every_name_of_the_old_module():
    from granflow import physics

    old = {"ACTIVE", "AXISYMMETRIC", "PASSIVE", "PLANE", "CoulombLaw", "ParameterError", "axis_psi",
           "characteristic_angles", "corner_transition", "downstream_direction", "effective_wall_friction",
           "eps_angle", "hoop_rate", "hoop_source", "hoop_stress", "jump_residuals", "nearest_mod_pi",
           "nearest_uniform_jump", "normalise_geometry", "normalise_state", "p_psi_from_stress",
           "ray_line_parameter", "reduce_eta", "stress_from_p_psi", "stress_power", "traction", "type_margin",
           "uniform_jump", "vertex_jump", "wall_psi", "wall_tractions"}
    assert old <= set(physics.__all__) and all(hasattr(physics, n) for n in physics.__all__)


def test_the_tests_mirror_the_layers():
    """Each layer's tests live in its folder (``tests/physics``, ``tests/net``, ...); only the checks
    of the whole repository (this module and the documentation's) stay at the top."""
    tests = Path(__file__).resolve().parent
    src = tests.parent / "src" / "granflow"
    folders = {p.name for p in tests.iterdir() if p.is_dir() and p.name not in ("__pycache__",)}
    assert folders == {"physics", "exact", "net", "silo", "results", "design", "cli"}
    for name in folders - {"cli"}:  # each names a package of granflow (the interface is cli.py, config.py ...)
        assert (src / name / "__init__.py").is_file(), name
    for folder in folders:
        assert list((tests / folder).glob("test_*.py")), folder
    assert sorted(p.name for p in tests.glob("test_*.py")) == ["test_docs.py", "test_layout.py"]


#: The modules every layer has (the layout of docs/architecture.md).
LAYER_MODULES = {
    "silo": {"solve.py", "regions.py", "vertices.py", "velocity_stage.py", "assemble.py", "diagnosis.py", "geometry.py",
             "solution.py"},
    "exact": {"__init__.py", "cache.py", "corner.py", "radial.py", "uniform.py", "sampled.py"},
    "net": {"_march.py", "_nodes.py", "region.py", "boundaries.py", "corner.py"},
    "physics": {"__init__.py", "states.py", "stress.py", "law.py", "axisymmetric.py", "wall.py", "jumps.py",
                "transition.py"},
    "results": {"__init__.py", "result.py"},
    "design": {"__init__.py", "en1991.py", "en1991_bin.py", "slices.py", "janssen.py", "massflow.py"},
}
#: Functions over 80 lines that may stay (a compiled kernel whose length is one formula): none today.
LONG_FUNCTIONS_ALLOWED = set()


def _too_long(path):
    """``path`` if over 600 lines, and its functions over 80 lines (but :data:`LONG_FUNCTIONS_ALLOWED`)."""
    text = path.read_text(encoding="utf-8")
    name = path.relative_to(PACKAGE).as_posix()
    found = [f"{name}: {len(text.splitlines())} lines"] if len(text.splitlines()) > 600 else []
    return found + [f"{name}: {node.name}, {node.end_lineno - node.lineno + 1} lines" for node in ast.walk(ast.parse(text))
                    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
                    and node.end_lineno - node.lineno + 1 > 80 and node.name not in LONG_FUNCTIONS_ALLOWED]


def test_every_module_and_function_of_granflow_is_short():
    """No module over about 600 lines and no function over about 80, in every layer."""
    long = [item for path in sorted(PACKAGE.rglob("*.py")) for item in _too_long(path)]
    assert not long, long
    for layer, modules in LAYER_MODULES.items():
        assert modules <= {p.name for p in (PACKAGE / layer).glob("*.py")}, layer
    assert not (PACKAGE / "physics.py").exists() and not (PACKAGE / "exact.py").exists()


def test_the_old_velocity_module_warns_and_keeps_its_names():
    from granflow.net import velocity

    old = _fresh_import("granflow.velocity", "granflow.net.velocity")
    assert old.march_velocity is velocity.march_velocity and old.SlipBoundary is velocity.SlipBoundary
