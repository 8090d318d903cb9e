"""Whether this run compiles the solver's kernels, so that the command line can say so first.

Nothing is compiled where the kernels built ahead of time at install fit this machine
(:func:`granflow.net.kernels.backend` is ``"aot"``).  Else numba compiles the kernels of :mod:`granflow.net` (its modules ``_nodes``, ``_line``, ``_mesh``,
``_march``, ``_velocity``) where no cache entry fits and caches the machine code on disk
(``cache=True``): next to each module in ``__pycache__`` when that folder is writable (where
``pip install .`` puts the entries it compiled while building: ``setup.py``), else in numba's
user cache folder; below ``NUMBA_CACHE_DIR`` alone when that is set.  A cache entry is an index
file ``<module>.<function>-<line>.py<version>.nbi`` holding numba's version, a source stamp (for
these kernels one hash of all their modules, :func:`granflow.net._cache.stamp`) and one key per
compiled version, with the processor it was compiled for; numba loads an entry only if all three
match.  Every run calls the march (``granflow/net/_march.py``), which calls the other kernels, so
the index of :data:`PROBE` read the same way tells whether this run loads or compiles them.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path

#: The kernel every run calls first (its cache index says whether the cache is warm).
PROBE = "march_region"


def kernels_need_compiling(source: Path | None = None) -> bool:
    """False where the ahead-of-time kernels are used (``source`` not given); else True unless an
    index of :data:`PROBE` that numba would load (its numba version, the stamp of the kernels
    beside ``source``, a version compiled for this processor) exists."""
    if source is None:
        from .net import kernels

        if kernels.backend() == "aot":
            return False
    source = Path(source) if source is not None else Path(__file__).parent / "net" / "_march.py"
    if not source.is_file():
        return False  # no source file (a frozen install): nothing to say
    import numba
    from numba.core.registry import cpu_target

    from .net.kernels import stamp

    wanted = (numba.__version__, stamp(source.parent), cpu_target.target_context.codegen().magic_tuple())
    pattern = f"{source.stem}.{PROBE}-*.nbi"
    if os.environ.get("NUMBA_CACHE_DIR"):  # numba then uses that folder alone
        places = [Path(os.environ["NUMBA_CACHE_DIR"])]
    else:
        places = [source.parent / "__pycache__", Path.home() / ".cache" / "numba"]
    for place in places:
        found = place.glob(pattern) if place.name == "__pycache__" else place.rglob(pattern)
        if any(_index_fits(index, *wanted) for index in found):
            return False
    return True


def _index_fits(path, version, source_stamp, machine) -> bool:
    """Whether numba would load a version of the function from the cache index ``path``
    (numba's own format: the pickled version string, then the pickled ``(stamp, overloads)``,
    each overload keyed ``(signature, machine, code hashes)``)."""
    try:
        with open(path, "rb") as fh:
            if pickle.load(fh) != version:
                return False
            stored, overloads = pickle.loads(fh.read())
    except Exception:  # noqa: BLE001 - unreadable, truncated or of another format: not a fit
        return False
    return stored == source_stamp and any(isinstance(key, tuple) and len(key) > 1 and key[1] == machine
                                          for key in overloads)


MESSAGE = ("granflow: compiling the solver's kernels (once after an install or an upgrade, about 30 s; "
           "later runs load them from the cache)")
