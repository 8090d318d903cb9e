"""The disk caches of the exact fields the solver needs: the free-surface corner roots
(:func:`granflow.exact.free_surface_corner`) and the sampled corner and radial fields
(:mod:`.sampled`).

The only module of :mod:`granflow.exact` that reads or writes files: its own sources, for the
digest that keys the cache, and the cache file.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from .._files import atomic_file
from .._version import __version__

#: The notice of a shooting whose root (and samples) this cache keeps (:mod:`granflow.progress`).
_SHOOTING = "computing {what} for these angles (once: the next runs with them read it from the cache)"


def _source_digest():
    """A digest of the sources of :mod:`granflow.exact` (every module, in name order)."""
    digest = hashlib.sha1()
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        with open(path, "rb") as source:
            digest.update(source.read())
    return digest.hexdigest()[:16]


_SOURCE_DIGEST = _source_digest()


def _corner_cache_key(*args):
    """The inputs to the bit (``float.hex``), with the version and a digest of the sources of
    :mod:`granflow.exact`, so that a changed shooting never meets the roots of an earlier one."""
    parts = [float(a).hex() if isinstance(a, (float, int)) else str(a) for a in args]
    return "|".join([__version__, _SOURCE_DIGEST, *parts])


class _RootCache:
    """The free-surface corner roots already shot, kept on disk between processes.

    Shooting the corner field (about 40 integrations of its ODE) is half a second of a fresh
    default run and depends on the angles alone, as numba's compiled kernels depend on their
    source alone: it is stored, like them, in a per-user cache folder (``GRANFLOW_CACHE_DIR``,
    else ``$XDG_CACHE_HOME/granflow`` or ``~/.cache/granflow``) as one JSON file written whole
    (temporary file, then rename).  A stored root is only a starting point that is checked
    (:data:`granflow.exact.corner._CORNER_ROOT_CHECK`) before use; a folder that cannot be read
    or written is the same as an empty cache.
    """

    name = "corner-roots.json"

    def _path(self):
        return os.path.join(_folder(), self.name)

    def _read(self):
        try:
            with open(self._path(), encoding="utf-8") as f:
                data = json.load(f)
            return data if isinstance(data, dict) else {}
        except (OSError, ValueError):
            return {}

    def get(self, key):
        """The stored root: a tuple of floats (``s_wall``, or ``s_wall, theta_line``), or ``None``."""
        value = self._read().get(key)
        try:
            return tuple(float.fromhex(v) for v in value.split()) or None if isinstance(value, str) else None
        except ValueError:
            return None

    def put(self, key, *root):
        path = self._path()
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            data = self._read()
            data[key] = " ".join(float(v).hex() for v in root)
            with atomic_file(path, "w", encoding="utf-8") as f:
                json.dump(data, f)
        except OSError:
            pass  # no cache: the next process shoots again


def _folder():
    """The cache folder: ``GRANFLOW_CACHE_DIR``, else ``$XDG_CACHE_HOME/granflow`` or ``~/.cache/granflow``."""
    return os.environ.get("GRANFLOW_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "granflow")


class _FieldCache:
    """Sampled exact fields (:class:`granflow.exact.sampled.SampledSolution`) kept on disk between
    processes: one ``.npz`` file per field under ``fields/`` of the cache folder, named by a
    digest of its key (:func:`_corner_cache_key`, so a changed source never meets an earlier
    field), holding the field's scalars ``meta`` and its samples ``x``, ``y``, written whole.  A
    stored field is checked against its equation before use (the caller's); a file that cannot be
    read is a missing one."""

    def _path(self, key):
        return os.path.join(_folder(), "fields", hashlib.sha1(key.encode()).hexdigest()[:24] + ".npz")

    def get(self, key):
        """``(meta, x, y)`` of the stored field, or ``None``."""
        import numpy as np

        try:
            with np.load(self._path(key), allow_pickle=False) as data:
                if str(data["key"]) != key:
                    return None
                return tuple(float(v) for v in data["meta"]), data["x"].copy(), data["y"].copy()
        except (OSError, ValueError, KeyError):
            return None

    def put(self, key, meta, x, y):
        import numpy as np

        path = self._path(key)
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with atomic_file(path, "wb") as f:
                np.savez(f, key=np.array(key), meta=np.asarray(meta, dtype=float), x=x, y=y)
        except OSError:
            pass  # no cache: the next process integrates again


_corner_cache = _RootCache()
_field_cache = _FieldCache()
