"""One cache stamp for all the compiled kernels of :mod:`granflow.net`.

numba's disk cache (``cache=True``) stores in the entry of a kernel the machine code of the
kernels it calls, but checks only the kernel's own source file for changes: a changed kernel in
another module is not seen by its callers, which go on running the old code (numba issue 1833).
The kernels of this package call each other across its modules (the march calls the unit
processes, the line node and the mesh reader), so their cache entries are stamped here with one
hash of all the kernel modules (``net/_*.py``) together: a change to any of them recompiles them
all, as a change to a single module does.  The stamp replaces the source stamp of numba's cache
locators for the functions of this folder only (the locators are numba's extension point for
where and how a function is cached); without them (another numba) the cache stays numba's own.

Loading an entry of these kernels skips numba's refresh of its compiler (:func:`_load`): before
each load numba imports and installs every implementation it could compile with (its whole
typing and lowering registries: unicode, random, typed containers, linear algebra, which imports
``scipy.linalg``), about 0.3 s of a warm run and unused by machine code that is already built.
What a load does need, the runtime of numba's arrays (NRT), is started instead.  A compile
refreshes the compiler itself (numba's ``compile_extra``), so a miss still compiles as before.
"""

from __future__ import annotations

import functools
from pathlib import Path

from numba.core import caching

from .kernels import FOLDER, kernel_sources, stamp  # noqa: F401  (numba-free: the ahead-of-time path checks it)


class _Stamped:
    """A cache locator for the functions of :data:`FOLDER`, with :func:`stamp` as source stamp."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != FOLDER:
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return stamp()


def _load(original):
    """``Cache.load_overload`` for the kernels of :data:`FOLDER`: the NRT started instead of the
    whole compiler refreshed (the module docstring); any other function, and a load that fails
    this way, goes through numba's own ``original``."""
    from numba.core.runtime import rtsys

    @functools.wraps(original)
    def load_overload(self, sig, target_context):
        if not isinstance(getattr(getattr(self, "_impl", None), "locator", None), _Stamped):
            return original(self, sig, target_context)
        try:
            rtsys.initialize(target_context)
            return self._load_overload(sig, target_context)
        except Exception:  # noqa: BLE001 - numba's own path (refresh, then load) decides
            return original(self, sig, target_context)

    load_overload._granflow = True
    return load_overload


def _install():
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    bases = [getattr(caching, name, None) or getattr(caching, "_" + name, None) for name in names]
    if impl is None or None in bases or any(issubclass(c, _Stamped) for c in impl._locator_classes):
        return
    locators = [type(f"Stamped{base.__name__.lstrip('_')}", (_Stamped, base), {"__module__": __name__})
                for base in bases]
    impl._locator_classes = locators + list(impl._locator_classes)
    cache = getattr(caching, "Cache", None)
    if cache is not None and hasattr(cache, "_load_overload") and not getattr(cache.load_overload, "_granflow", False):
        cache.load_overload = _load(cache.load_overload)


_install()
