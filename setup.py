"""Build step of granflow: the package metadata is in pyproject.toml; this file adds one step.

After the package is copied to the build folder, its compiled kernels (numba, ``cache=True``) are
compiled once there, by a small solve in a separate process, and their machine code (numba's
cache files in ``granflow/net/__pycache__``) goes into the wheel with the sources.  The first
``granflow hopper`` after ``pip install .`` then loads them instead of compiling them (about 40
s on two cores).  The machine code is for the machine that builds the wheel: numba checks the
processor and its own version when it loads an entry, and compiles again where they differ
(a wheel built elsewhere), so a cache that does not fit costs the compile time, never a wrong
result.  If the step fails (no compiler back end, an unusual platform), the build goes on
without it and the kernels are compiled on the first run, as before; ``GRANFLOW_BUILD_KERNELS=0``
skips it.  An editable install (``pip install -e .``) skips it too: its kernels are cached in the
source tree on the first run.
"""

import os
import subprocess
import sys
import tempfile

from setuptools import setup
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
        env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
        # the build folder first, then what the build environment puts on the path (pip's isolated
        # build environment is a PYTHONPATH of its own)
        env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(self.build_lib)] + [p for p in env.get(
            "PYTHONPATH", "").split(os.pathsep) if p])
        with tempfile.TemporaryDirectory(prefix="granflow-build-") as cache:
            env["GRANFLOW_CACHE_DIR"] = cache  # the exact fields it samples stay out of the user's cache
            print("granflow: compiling the solver's kernels for this machine (about 40 s)", flush=True)
            done = subprocess.run([sys.executable, "-c", WARM_UP], env=env, capture_output=True, text=True)
        if done.returncode != 0:
            tail = (done.stderr or "").strip().splitlines()[-1:]
            print(f"granflow: the kernels were not compiled at build time ({' '.join(tail)}); they will be "
                  "compiled on the first run", flush=True)


setup(cmdclass={"build_py": BuildWithKernels})
