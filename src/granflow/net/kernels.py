"""The solver's compiled kernels as one namespace: built ahead of time at install, or numba's.

The kernels are numba functions in the modules ``_nodes``, ``_line``, ``_mesh``, ``_march``,
``_velocity`` and ``_cells``.  The rest of granflow calls the entry points of :data:`ENTRY_POINTS`
through this module (``kernels.march_region(...)``), which takes them from one of two places:

* **ahead of time** (``aot``): ``pip install .`` compiles the entry points, with the kernels they
  call, into the extension module ``granflow.net._compiled`` (numba's ahead-of-time compiler,
  :mod:`granflow.net.aot`, run by ``setup.py``), for the processor of the machine that builds it,
  and writes beside it ``_compiled.json``: the hash of the kernel sources (:func:`stamp`), the
  processor (:func:`processor`), Python's and numpy's versions.  A run whose sources, processor and
  versions match calls that machine code without importing numba: the import (about 0.3 s) and
  the loading of numba's disk cache (0.25 s) are gone from every run;
* **just in time** (``jit``): the kernels' own modules, compiled by numba on first use and cached
  on disk (``cache=True``; :mod:`granflow.net._cache`), as before.  This is the path of an
  editable install, of a build where the ahead-of-time step failed or was skipped
  (``GRANFLOW_BUILD_KERNELS=0``) and of an extension that does not match; a mismatch therefore
  costs a compile, never a wrong result.  ``GRANFLOW_KERNELS=jit`` chooses it whatever is
  installed (for comparing the two; the tests do).

Both compile the same sources with the same compiler (LLVM through numba), for the same
processor, and give the same numbers (a test compares them); the argument types of each entry
point are fixed here, so callers pass contiguous arrays of these dtypes.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import sys
from pathlib import Path

#: The folder of the kernel modules.
FOLDER = Path(__file__).resolve().parent

#: The extension module built at install, and its record (beside it).
COMPILED, RECORD = "_compiled", "_compiled.json"

_A, _A2, _I, _T2 = "float64[::1]", "float64[:, ::1]", "int64[::1]", "int32[:, ::1]"

#: Every kernel the Python side calls: name -> (module, argument types, numba's notation).
ENTRY_POINTS = {
    "march_region": ("_march", f"{_A}, float64, float64, {_A}, {_A}, {_A}, {_A}, boolean, boolean, {_I}, {_I}, "
                               f"{_I}, {_A2}, {_A2}, {_A}, {_A2}, {_A}, {_A}, {_A}, {_A}, {_T2}, {_T2}, boolean, "
                               "float64, int64, int64, float64, int64"),
    "interior_many": ("_nodes", f"{_A}, float64, float64, {_A}, {_A}, {_A}, {_A}, {_A}, {_A}, {_A}, {_A}, float64, "
                                "int64"),
    "net_triangles": ("_mesh", f"{_A}, {_A}, {_I}, {_I}"),
    "triangle_neighbours": ("_mesh", f"{_T2}, int64"),
    "locate": ("_mesh", f"{_A}, {_A}, {_T2}, {_T2}, float64, float64, int64"),
    "interpolate": ("_mesh", f"{_A}, {_A}, {_A}, {_A}, {_T2}, int64, float64, float64"),
    "interpolate_many": ("_mesh", f"{_A}, {_A}, {_A}, {_A}, {_T2}, {_T2}, {_A}, {_A}"),
    "node_gradients": ("_velocity", f"{_A}, {_A}, {_A2}, {_I}, {_I}, boolean[::1]"),
    "march_velocity": ("_velocity", f"{_A}, {_A}, {_A}, int8[::1], {_I}, {_I}, {_A}, {_A}, boolean, boolean[::1], "
                                    f"{_A}, {_A}, float64, float64, float64, int64, {_A}, int64, {_A}, {_A2}, {_A}, "
                                    f"{_A}, {_A}, {_A}, {_A}, {_T2}, {_T2}, boolean"),
    "region_cells": ("_cells", f"{_A}, {_A}, int32[::1], int32[::1], {_I}"),
    "boundary_loop": ("_cells", "int64[:, ::1], int64[:, ::1], int32[::1], int64"),
    "polyline_distance": ("_cells", f"{_A2}, {_A2}"),
    "loft": ("_cells", f"{_I}, {_A2}, {_A2}"),
}


def kernel_sources(folder=FOLDER):
    """The kernel modules: ``_*.py`` in ``folder``."""
    return sorted(path for path in Path(folder).glob("_*.py") if path.name != "__init__.py")


def stamp(folder=FOLDER):
    """The hash of all the kernel modules' sources (bytes)."""
    paths = kernel_sources(folder)
    return _stamp(tuple((str(p), p.stat().st_mtime_ns, p.stat().st_size) for p in paths))


@functools.lru_cache(maxsize=None)
def _stamp(files):
    digest = hashlib.sha256()
    for path, _, _ in files:  # (the time stamps and sizes key the memo only)
        digest.update(Path(path).name.encode())
        digest.update(Path(path).read_bytes())
    return digest.digest()


def processor():
    """What identifies this processor for machine code compiled for it: on Linux the model and
    the instruction-set flags of ``/proc/cpuinfo`` (read in a millisecond), elsewhere the name
    and features LLVM detects (``llvmlite``, about 50 ms)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        text = ""
    wanted = ("model name", "flags", "Features", "CPU implementer", "CPU part")
    lines = [line.split(":", 1)[1].strip() for line in text.splitlines()[:60]
             if ":" in line and line.split(":", 1)[0].strip() in wanted]
    if lines:
        return "cpuinfo:" + hashlib.sha256("\n".join(lines).encode()).hexdigest()
    import llvmlite.binding as llvm  # pragma: no cover - not Linux

    return f"llvm:{llvm.get_host_cpu_name()}:{llvm.get_host_cpu_features().flatten()}"  # pragma: no cover


def record():
    """What the extension module must have been built for to be used here (``_compiled.json``)."""
    import numpy

    return {"stamp": stamp().hex(), "processor": processor(), "python": sys.implementation.cache_tag,
            "numpy": numpy.__version__.split(".")[0], "machine": platform.machine()}


def _compiled_module():
    """The extension module, if it is installed and was built for these sources, this processor
    and these versions; else ``None``."""
    try:
        built = json.loads((FOLDER / RECORD).read_text())
    except (OSError, ValueError):
        return None
    if built != record():
        return None
    import importlib

    try:
        return importlib.import_module(f"{__package__}.{COMPILED}")
    except ImportError:
        return None


@functools.lru_cache(maxsize=None)
def backend():
    """``"aot"`` (the extension module built at install) or ``"jit"`` (numba's, on first use)."""
    if os.environ.get("GRANFLOW_KERNELS", "").lower() != "jit" and _compiled_module() is not None:
        return "aot"
    return "jit"


def functions(which=None):
    """The entry points as a dict name -> function, from ``which`` backend (default :func:`backend`)."""
    which = which or backend()
    if which == "aot":
        module = _compiled_module()
        if module is None:
            raise ImportError("granflow's ahead-of-time kernels are not installed for this machine")
        return {name: getattr(module, name) for name in ENTRY_POINTS}
    import importlib

    return {name: getattr(importlib.import_module(f"{__package__}.{mod}"), name)
            for name, (mod, _) in ENTRY_POINTS.items()}


def __getattr__(name):
    """An entry point, the first time it is asked for: all are then bound in this module (later
    calls find them without coming here)."""
    if name not in ENTRY_POINTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    found = functions()
    vars(sys.modules[__name__]).update(found)
    return found[name]
