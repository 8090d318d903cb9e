"""Files written whole or not at all.

:func:`atomic_file` is the one way granflow writes a single file (``sweep.csv``, the mass-flow
chart, a radial profile, the corner-root cache): into a temporary file beside the target, which
replaces the target only once it is complete.  A results folder is written the same way one
level up (:func:`granflow.save`).
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_file(path, mode: str = "w", **open_args):
    """Open a temporary file beside ``path`` for writing; on leaving the block it replaces
    ``path`` whole, with the permissions of a new file under the umask.  On any error it is
    removed and ``path`` is untouched.  ``OSError`` (e.g. an unwritable folder) propagates."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, temporary = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", dir=folder)
    try:
        with os.fdopen(fd, mode, **open_args) as handle:
            yield handle
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
