"""Output folders: which folders granflow may replace, and how it replaces one whole.

Nothing the user owns is deleted.  granflow replaces a folder only if it is missing, empty or
a granflow results folder, recognised by its ``summary.json`` holding the key
``granflow_version`` (every granflow version has written it).  It refuses, before solving,
with a :class:`~granflow.errors.ParameterError` of ``out`` (exit status 2):

* an empty path;
* the current folder (so also ``.``) or a folder that contains it;
* a folder that is, or contains, an input file (the ``--config`` file);
* anything that exists and is not a folder, and any other non-empty folder.

A path that is a symbolic link is written through: the link's target is replaced (in the
target's own parent folder) and the link is kept.  The rules apply to the target.

A sweep folder is never replaced, only written into (its case folders, ``sweep.csv`` and the
overlay), so it may be the current folder; it must be missing, empty, a granflow sweep folder
(its ``sweep.csv`` has granflow's columns) or, for a sweep of an older version interrupted
before it wrote its table, hold nothing but granflow results folders and the input files.
Each case folder follows the rules of a results folder (:func:`check_sweep_out`).

Replacing
---------
:func:`staged` yields a hidden staging folder ``.<name>.granflow-staging-XXXXXXXX`` beside the
target; its first file is the marker ``.granflow`` (version, process id and host of the
writer).  When the block ends without error the staging folder replaces the target:

* on Linux by one ``renameat2(..., RENAME_EXCHANGE)``, which swaps the two folders atomically:
  at every instant the target holds the complete old or the complete new result; the old
  result, now under the staging name, is then removed;
* elsewhere, or where the file system does not support the exchange (``EINVAL``, ``ENOSYS``),
  by two renames: the target to ``.<name>.granflow-old-XXXXXXXX``, then the staging folder
  to the target.  Between the two the target is missing; a run killed there leaves the
  complete old result under the hidden name, and the next run into the same folder puts it
  back before anything else (:func:`recover`).

Leftovers of killed runs are removed by the next run into the same folder: only folders of
granflow's name pattern that hold the marker, a granflow ``summary.json`` or nothing, and
not while the process that wrote them is alive.  A user's hidden folder of a similar name
without them is never touched.  Removal deletes the marker and ``summary.json`` last, so a
folder stays recognisable until it is gone.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import shutil
import socket
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ._version import __version__
from .errors import ParameterError

#: The key of ``summary.json`` that marks a granflow results folder.
RESULTS_KEY = "granflow_version"
SUMMARY = "summary.json"
#: The file granflow writes first into each staging folder.
MARKER = ".granflow"
STAGING = "granflow-staging-"
OLD = "granflow-old-"
#: The files :func:`granflow.results.load` needs: a moved-aside folder with them is complete.
COMPLETE = (SUMMARY, "field.npz", "wall.csv")
_LEFTOVER = re.compile(r"^\.(?P<name>.+)\.granflow-(?P<kind>staging|old)-[A-Za-z0-9_]+$")

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


# ---------------------------------------------------------------------------------------------
# Recognising folders
# ---------------------------------------------------------------------------------------------


def is_results_folder(folder) -> bool:
    """Whether ``folder`` holds a ``summary.json`` written by granflow (any version)."""
    try:
        with open(Path(folder) / SUMMARY, encoding="utf-8") as fh:
            summary = json.load(fh)
    except (OSError, ValueError):
        return False
    return isinstance(summary, dict) and RESULTS_KEY in summary


def is_sweep_table(path) -> bool:
    """Whether ``path`` is a ``sweep.csv`` written by granflow (its header ends with the result columns)."""
    import csv

    from .sweep import EARLIER_RESULT_COLUMNS, RESULT_COLUMNS

    try:
        with open(path, newline="", encoding="utf-8") as fh:
            header = next(csv.reader(fh))
    except (OSError, ValueError, StopIteration, csv.Error):
        return False
    return any(tuple(header[-len(columns):]) == columns for columns in (RESULT_COLUMNS, *EARLIER_RESULT_COLUMNS))


def _is_empty(folder: Path) -> bool:
    with os.scandir(folder) as entries:
        return next(entries, None) is None


# ---------------------------------------------------------------------------------------------
# The rules
# ---------------------------------------------------------------------------------------------


def _real(path) -> Path:
    text = os.fspath(path)
    if not str(text).strip():
        raise ParameterError("out", "an empty path: give the name of the folder to write")
    return Path(os.path.realpath(text))


def _where_refusal(real: Path, inputs) -> str | None:
    """Why a folder at ``real`` may not be replaced whatever it holds, or ``None``."""
    try:
        cwd = Path(os.path.realpath(os.getcwd()))
    except OSError:  # the current folder was deleted: nothing of it to protect
        cwd = None
    if real == cwd:
        return "is the current folder"
    if cwd is not None and real in cwd.parents:
        return "contains the current folder"
    for name in inputs:
        if name is None:
            continue
        file = Path(os.path.realpath(os.fspath(name)))
        if file == real or real in file.parents:
            return f"holds the input file {os.fspath(name)!r}"
    return None


def _check_writable(path, real: Path) -> None:
    """Fail if the folder ``real`` cannot be created: a real probe in its nearest existing ancestor."""
    ancestor = real.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError("out", f"cannot create {str(path)!r}: {str(ancestor)!r} is not a folder")
    try:  # permissions, read-only and special file systems alike
        os.rmdir(tempfile.mkdtemp(prefix=".granflow-probe.", dir=ancestor))
    except OSError as exc:
        raise ParameterError("out", f"cannot write {str(path)!r} in {str(ancestor)!r}: {exc.strerror or exc}") from None


def check_results_out(path, inputs=(), probe=True) -> Path:
    """The real path of the results folder ``path`` if granflow may replace it, else a
    ``ParameterError`` of ``out`` saying why (nothing is touched).

    ``inputs`` are the input files (``--config``), which the folder may not hold.  ``probe``
    tries to create a folder beside it (a sweep probes its folder once for all cases).
    """
    real = _real(path)
    shown = repr(str(path)) + (f" (a link to {str(real)!r})" if os.path.islink(path) else "")
    reason = _where_refusal(real, inputs)
    if reason:
        raise ParameterError("out", f"{shown} {reason}: granflow replaces the whole results folder; give "
                             "a new folder")
    if real.exists():
        if not real.is_dir():
            raise ParameterError("out", f"{shown} exists and is not a folder; give a folder to write or create")
        if not _is_empty(real) and not is_results_folder(real):
            raise ParameterError("out", f"{shown} is a folder that is not a granflow results folder (no "
                                 f"{SUMMARY} written by granflow): granflow replaces only its own results; "
                                 "give a new or empty folder")
    if probe:
        _check_writable(path, real)
    return real


def check_sweep_out(path, case_names=(), inputs=()) -> Path:
    """The real path of the sweep folder ``path`` if a sweep may write into it and replace the
    case folders ``case_names`` in it, else a ``ParameterError`` of ``out``."""
    real = _real(path)
    shown = repr(str(path))
    if real.exists():
        if not real.is_dir():
            raise ParameterError("out", f"{shown} exists and is not a folder; give a folder to write or create")
        if not _is_sweep_folder(real, inputs):
            from .sweep import CSV_NAME

            raise ParameterError("out", f"{shown} is a folder that is not a granflow sweep folder (no "
                                 f"{CSV_NAME} written by granflow): a sweep writes into a new or empty "
                                 "folder or the folder of an earlier sweep")
    _check_writable(path, real)
    for name in case_names:
        check_results_out(Path(path) / name, inputs, probe=False)
    return real


def _is_sweep_folder(real: Path, inputs) -> bool:
    from .sweep import CSV_NAME

    if is_sweep_table(real / CSV_NAME):
        return True
    own = {Path(os.path.realpath(os.fspath(name))) for name in inputs if name is not None}
    with os.scandir(real) as entries:
        for entry in entries:
            path = real / entry.name
            if path in own or _LEFTOVER.match(entry.name) or (entry.is_dir() and is_results_folder(path)):
                continue
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Leftovers of killed runs
# ---------------------------------------------------------------------------------------------


def _marker_text() -> str:
    return f"granflow {__version__} staging folder: pid {os.getpid()} host {socket.gethostname()}\n"


def _writer_alive(folder: Path) -> bool:
    """Whether the process that wrote ``folder``'s marker is still running on this host."""
    try:
        words = (folder / MARKER).read_text(encoding="utf-8").split()
        pid, host = int(words[words.index("pid") + 1]), words[words.index("host") + 1]
    except (OSError, ValueError, IndexError):
        return False
    if host != socket.gethostname() or pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. EPERM: a process of another user, alive
        return True
    return not _exited(pid)


def _exited(pid: int) -> bool:
    """Whether the process ``pid`` has exited but is not yet reaped (a zombie: a writer killed a
    moment ago, whose parent has not waited for it yet, still answers ``kill(pid, 0)``); read
    from Linux's ``/proc``, False where there is none."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state in ("Z", "X")


def _is_own(folder: Path) -> bool:
    """Whether a folder of the leftover name pattern is granflow's: its marker, a granflow
    ``summary.json`` (a results folder moved aside) or nothing in it."""
    if not folder.is_dir() or folder.is_symlink():
        return False
    return (folder / MARKER).is_file() or is_results_folder(folder) or _is_empty(folder)


def remove(folder: Path) -> None:
    """Delete granflow's ``folder``, its marker and ``summary.json`` last (recognisable until gone)."""
    last = (SUMMARY, MARKER)
    try:
        with os.scandir(folder) as entries:
            names = [e.name for e in entries if e.name not in last]
    except FileNotFoundError:
        return
    for name in names:
        path = folder / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            _unlink(path)
    for name in last:
        _unlink(folder / name)
    try:
        os.rmdir(folder)
    except OSError:
        pass


def _unlink(path: Path):
    try:
        path.unlink()
    except OSError:  # gone already, or not ours to remove: a leftover stays, nothing fails
        pass


def leftovers(parent: Path, name: str | None = None) -> dict:
    """granflow's leftovers in ``parent`` by target name: ``{name: [(kind, path), ...]}``."""
    found = {}
    try:
        with os.scandir(parent) as entries:
            names = [e.name for e in entries if e.name.startswith(".")]
    except OSError:
        return found
    for entry in names:
        match = _LEFTOVER.match(entry)
        if match and (name is None or match["name"] == name):
            found.setdefault(match["name"], []).append((match["kind"], parent / entry))
    return found


def recover(target, found=None) -> None:
    """Tidy up after killed runs into the folder ``target`` (a real path).

    If ``target`` is missing and a complete results folder was moved aside (killed between the
    two renames), it is put back, the newest if several.  Then every other leftover of
    granflow's (:func:`_is_own`) whose writer is no longer running is removed.
    """
    target = Path(target)
    if found is None:
        found = leftovers(target.parent, target.name).get(target.name, [])
    own = [(kind, path) for kind, path in found if _is_own(path) and not _writer_alive(path)]
    if not os.path.lexists(target):
        complete = [p for kind, p in own if kind == "old" and all((p / f).is_file() for f in COMPLETE)
                    and is_results_folder(p)]
        if complete:
            newest = max(complete, key=lambda p: (p / SUMMARY).stat().st_mtime)
            try:
                os.rename(newest, target)
                own = [(kind, path) for kind, path in own if path != newest]
            except OSError:
                pass
    for _, path in own:
        remove(path)


# ---------------------------------------------------------------------------------------------
# Replacing a folder whole
# ---------------------------------------------------------------------------------------------


@contextmanager
def staged(path):
    """Yield a staging folder to write the results folder ``path`` into; it replaces ``path``
    whole when the block ends without error, and is removed otherwise."""
    target = check_results_out(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        recover(target)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.{STAGING}", dir=target.parent))
    except OSError as exc:
        raise ParameterError("out", f"cannot write the results folder {str(path)!r}: {exc.strerror}") from None
    try:
        (staging / MARKER).write_text(_marker_text(), encoding="utf-8")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private; results are ordinary files
        yield staging
        if (staging / SUMMARY).is_file():  # complete: recognisable without the marker
            (staging / MARKER).unlink()
        _commit(staging, target, path)
    except BaseException:
        remove(staging)
        raise


def _commit(staging: Path, target: Path, path) -> None:
    """Put ``staging`` in the place of ``target`` (see the module docstring)."""
    if not os.path.lexists(target):
        os.rename(staging, target)
        return
    # checked before solving; checked again in case something else was put there since
    if not target.is_dir() or target.is_symlink() or not (_is_empty(target) or is_results_folder(target)):
        raise ParameterError("out", f"{str(path)!r} changed while solving and is no longer a granflow "
                             "results folder; nothing was replaced")
    if _exchange(staging, target):
        _swap_window("exchanged")
        remove(staging)  # the old result, under the staging name since the exchange
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.{OLD}", dir=target.parent))
    os.rmdir(old)
    os.rename(target, old)
    _swap_window("between renames")
    os.rename(staging, target)
    remove(old)


def _swap_window(stage: str) -> None:
    """Called where a kill is of interest (tests replace it to make the moment observable)."""


def _renameat2():
    """libc's ``renameat2``, or ``None`` (not Linux, or a C library without it)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        function = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return None
    function.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint)
    function.restype = ctypes.c_int
    return function


def _exchange(a: Path, b: Path) -> bool:
    """Swap the folders ``a`` and ``b`` atomically; ``False`` where the system cannot."""
    function = _renameat2()
    if function is None:
        return False
    if function(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False  # a file system or kernel without the exchange
    raise OSError(code, os.strerror(code), os.fspath(b))
