"""Build step of granflow: the package metadata is in pyproject.toml; this file adds one step.

After the package is copied to the build folder, its kernels are compiled there ahead of time into
the extension module ``granflow/net/_compiled`` (numba's ahead-of-time compiler, run in a separate
process: ``python -m granflow.net.aot``, about a minute), with the record of what it was built for
(``_compiled.json``: the kernel sources' hash, the processor, Python's and numpy's versions).
The build compiles the kernels just in time first (numba's ahead-of-time compiler compiles the
functions an entry point calls through their own dispatchers), and their cache entries
(``granflow/net/__pycache__``) go into the wheel too: the just-in-time path
(``GRANFLOW_KERNELS=jit``, the tests of that path) then loads instead of compiling.  A
run where the record matches calls that machine code and never imports numba
(:mod:`granflow.net.kernels`); where it does not (a wheel built on another processor, other
versions) the kernels are compiled just in time by numba on the first run, so a wheel that does
not fit costs the compile time, never a wrong result.  The wheel is therefore tagged for this
platform (:class:`BinaryDistribution`).  If the step fails (no compiler back end, an unusual
platform), the build compiles numba's just-in-time kernels instead, by a small solve, and ships
their cache entries (``granflow/net/__pycache__``), as before; if that fails too, they are
compiled on the first run.  ``GRANFLOW_BUILD_KERNELS=0`` skips the step.  An editable install
(``pip install -e .``) skips it too: its kernels are compiled by numba and cached in the source
tree on the first run (``python -m granflow.net.aot src/granflow/net`` builds the extension in
place).
"""

import os
import subprocess
import sys
import tempfile

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

#: The solves that compile every kernel: discharge (stress and velocity), filling, a fully rough
#: wall (its Goursat region), a cone (the axisymmetric source terms) and a silo; and the cells of
#: field.vtu (granflow.net._cells, compiled when a results folder is written).
WARM_UP = """
import granflow
from granflow.export import net_mesh
results = [granflow.solve_hopper(resolution=6, **inputs) for inputs in (
    {}, {"state": "filling"}, {"phi_w": 35.0}, {"geometry": "conical", "top": "radial", "theta_w": 20.0},
    {"state": "filling", "bin_height": 2.0})]
net_mesh(results[0])  # the default case: cells, and the triangles up to its lines
"""


class BuildWithKernels(build_py):
    """``build_py``, then the kernels compiled in the build folder (the module docstring)."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False) or os.environ.get("GRANFLOW_BUILD_KERNELS", "1") == "0":
            return
        env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT",
                                                                "GRANFLOW_KERNELS")}
        # the build folder first, then what the build environment puts on the path (pip's isolated
        # build environment is a PYTHONPATH of its own)
        env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(self.build_lib)] + [p for p in env.get(
            "PYTHONPATH", "").split(os.pathsep) if p])
        folder = os.path.join(os.path.abspath(self.build_lib), "granflow", "net")
        with tempfile.TemporaryDirectory(prefix="granflow-build-") as cache:
            env["GRANFLOW_CACHE_DIR"] = cache  # the exact fields it samples stay out of the user's cache
            print("granflow: compiling the solver's kernels for this machine (about a minute)", flush=True)
            done = subprocess.run([sys.executable, "-m", "granflow.net.aot", folder], env=env, capture_output=True,
                                  text=True)
            if done.returncode == 0:
                return
            print(f"granflow: the kernels could not be compiled ahead of time ({_last_line(done)}); compiling "
                  "numba's just-in-time kernels instead (about 40 s)", flush=True)
            done = subprocess.run([sys.executable, "-c", WARM_UP], env=env, capture_output=True, text=True)
        if done.returncode != 0:
            print(f"granflow: the kernels were not compiled at build time ({_last_line(done)}); they will be "
                  "compiled on the first run", flush=True)


def _last_line(done):
    return " ".join((done.stderr or "").strip().splitlines()[-1:])


class BinaryDistribution(Distribution):
    """A distribution with compiled code in it: its wheel is tagged for this platform and Python."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": BuildWithKernels}, distclass=BinaryDistribution)
