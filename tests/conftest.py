import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import granflow

# Subprocess tests run `python -m granflow`, some in other folders: the package under test (here,
# found through a relative PYTHONPATH=src perhaps) must be the one they import there too.
_SRC = str(Path(granflow.__file__).resolve().parents[1])
os.environ["PYTHONPATH"] = os.pathsep.join([_SRC] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
# The suite keeps its corner-root cache (granflow.exact) to itself, empty at the start.
os.environ["GRANFLOW_CACHE_DIR"] = tempfile.mkdtemp(prefix="granflow-test-cache-")
atexit.register(shutil.rmtree, os.environ["GRANFLOW_CACHE_DIR"], True)


def pytest_sessionstart(session):
    """Compile the solver's kernels once, before the tests (and pytest-xdist's workers) start.

    On a fresh install without the ahead-of-time kernels (an editable one) the first process that
    solves compiles numba's kernels and the command line says so on standard error
    (``granflow._first_run.MESSAGE``).  Which subprocess test that is would depend on the order the
    workers run the tests in, and tests that count the lines of standard error would fail by
    chance: one warm-up here makes every test see a warm cache (the cold-cache message has its own
    test).  Where the ahead-of-time kernels are installed (a built wheel) the just-in-time ones are
    warmed all the same: the tests of that path use them.  It costs the compile time once instead
    of once per worker."""
    if hasattr(session.config, "workerinput"):  # an xdist worker: the controller has done it
        return
    from granflow._first_run import kernels_need_compiling

    march = Path(granflow.__file__).parent / "net" / "_march.py"  # (a source given: numba's cache alone)
    if not kernels_need_compiling(march):
        return
    with tempfile.TemporaryDirectory(prefix="granflow-warm-up-") as folder:
        subprocess.run([sys.executable, "-m", "granflow", "hopper", "--resolution", "6", "--no-figures",
                        "--out", str(Path(folder) / "run")], check=True, capture_output=True,
                       env={**os.environ, "GRANFLOW_KERNELS": "jit"})
    assert not kernels_need_compiling(march), "the warm-up run left numba's kernel cache cold"


@pytest.fixture(autouse=True)
def _raise_on_floating_point_errors():
    # Overflow, invalid operations and division by zero are bugs in this code base: make them loud.
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
