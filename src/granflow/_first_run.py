"""Whether this run compiles the solver's kernels, so that the command line can say so first.

numba compiles :mod:`granflow._kernels` on the first run after an install or an upgrade (about
30 s on two cores) and caches the machine code on disk (``cache=True``): next to the module in
``__pycache__`` when that folder is writable, else in numba's user cache folder; below
``NUMBA_CACHE_DIR`` alone when that is set.  A cache entry is an index file ``_kernels.<function>-<line>.py<version>.nbi``,
rewritten whenever its function is compiled again; an index older than ``_kernels.py`` is stale
(numba compares the source's time stamp and compiles again).  The march is compiled on every
run, so its index tells whether the kernels are cached.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The kernel every run calls first (its cache index says whether the cache is warm).
PROBE = "march_region"


def kernels_need_compiling(source: Path | None = None) -> bool:
    """True if no cache index of :data:`PROBE` newer than the kernels' source exists."""
    source = Path(source) if source is not None else Path(__file__).with_name("_kernels.py")
    try:
        stamp = source.stat().st_mtime
    except OSError:
        return False  # no source file (a frozen install): nothing to say
    pattern = f"{source.stem}.{PROBE}-*.nbi"
    if os.environ.get("NUMBA_CACHE_DIR"):  # numba then uses that folder alone
        places = [Path(os.environ["NUMBA_CACHE_DIR"])]
    else:
        places = [source.parent / "__pycache__", Path.home() / ".cache" / "numba"]
    for place in places:
        found = place.glob(pattern) if place.name == "__pycache__" else place.rglob(pattern)
        try:
            if any(index.stat().st_mtime >= stamp for index in found):
                return False
        except OSError:
            continue
    return True


MESSAGE = ("granflow: compiling the solver's kernels (once after an install or an upgrade, about 30 s; "
           "later runs load them from the cache)")
