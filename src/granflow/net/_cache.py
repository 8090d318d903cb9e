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
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba.core import caching

#: The folder of the kernel modules.
FOLDER = Path(__file__).resolve().parent


def kernel_sources(folder=FOLDER):
    """The kernel modules: ``_*.py`` in ``folder``."""
    return sorted(path for path in Path(folder).glob("_*.py") if path.name != "__init__.py")


def stamp(folder=FOLDER):
    """The hash of all the kernel modules' sources."""
    paths = kernel_sources(folder)
    return _stamp(tuple((str(p), p.stat().st_mtime_ns, p.stat().st_size) for p in paths))


@functools.lru_cache(maxsize=None)
def _stamp(files):
    digest = hashlib.sha256()
    for path, _, _ in files:  # (the time stamps and sizes key the memo only)
        digest.update(Path(path).name.encode())
        digest.update(Path(path).read_bytes())
    return digest.digest()


class _Stamped:
    """A cache locator for the functions of :data:`FOLDER`, with :func:`stamp` as source stamp."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve().parent != FOLDER:
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return stamp()


def _install():
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    bases = [getattr(caching, name, None) or getattr(caching, "_" + name, None) for name in names]
    if impl is None or None in bases or any(issubclass(c, _Stamped) for c in impl._locator_classes):
        return
    locators = [type(f"Stamped{base.__name__.lstrip('_')}", (_Stamped, base), {"__module__": __name__})
                for base in bases]
    impl._locator_classes = locators + list(impl._locator_classes)


_install()
