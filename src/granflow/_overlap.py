"""What a results folder's writing overlaps, so that the user waits for less than the sum.

* **matplotlib's import** (half a second) runs on a daemon thread from the start of
  ``granflow hopper`` (:func:`import_in_the_background`) while the solve runs: its kernels
  release the interpreter lock (:mod:`granflow.net.aot`).  :func:`wait_for_imports` joins it.
* **field.vtu** is written on a thread while the figures are drawn (``run._write_fields``): its
  zlib compression runs without the interpreter lock.
* **Half the figures** are drawn by a forked child process while the parent draws the others
  (:func:`figures_in_a_child`): each figure is a few tenths of a second of matplotlib, which
  holds the interpreter lock, so threads would not overlap them.  Only on Linux, where ``fork``
  keeps the result in the child's memory without copying or pickling it, and only with no
  other thread running (a fork copies one thread).  The child dies with the parent (the
  kernel's parent-death signal, :func:`granflow._workers.watch_parent`) and writes only its
  figures into the staging folder, each whole or not at all (a figure it did not finish is
  drawn again by the parent, which then reports any error itself).  Elsewhere, or with other
  threads, the parent draws every figure.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

_threads = []


def import_in_the_background(*modules):
    """Import ``modules`` on a daemon thread.  An import that fails here fails again, and is
    reported, where the module is used."""
    import importlib

    def run():
        for name in modules:
            try:
                importlib.import_module(name)
            except Exception:  # noqa: BLE001 - reported by the import where it is used
                return

    thread = threading.Thread(target=run, name="granflow-imports", daemon=True)
    _threads.append(thread)
    thread.start()


def wait_for_imports():
    """Join the threads of :func:`import_in_the_background`."""
    while _threads:
        _threads.pop().join()


def can_fork() -> bool:
    """Whether :func:`figures_in_a_child` forks here: Linux, with no thread but this one."""
    return sys.platform.startswith("linux") and hasattr(os, "fork") and threading.active_count() == 1


@contextlib.contextmanager
def figures_in_a_child(draw, names):
    """While the body runs, a forked child calls ``draw(names)`` (which writes those figures);
    yields the names the child took (none where :func:`can_fork` is false, or ``names`` is
    empty).  On leaving, the child is waited for; the names it did not finish are drawn here
    with ``draw``.  If the body raises, the child is killed."""
    names = list(names)
    wait_for_imports()
    if not names or not can_fork():
        yield []
        return
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: draw, then leave without the parent's clean-up (atexit, buffers)
        code = 1
        try:
            from ._workers import watch_parent

            watch_parent(parent)
            draw(names)
            code = 0
        except BaseException:  # noqa: BLE001 - the parent draws them again and reports
            pass
        finally:
            os._exit(code)
    try:
        yield names
    except BaseException:
        _end(pid, kill=True)
        raise
    if not _end(pid, kill=False):
        draw(names)


def _end(pid, kill) -> bool:
    """Wait for the child ``pid`` (killed first if ``kill``); True if it exited with status 0."""
    if kill:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    while True:
        try:
            _, status = os.waitpid(pid, 0)
        except InterruptedError:  # pragma: no cover - PEP 475 retries it
            continue
        except ChildProcessError:
            return False
        return os.waitstatus_to_exitcode(status) == 0
