"""The lifetime of a sweep's local worker processes: none outlives the sweep.

* ``SIGTERM`` of the sweep process raises :class:`Terminated` in its main thread
  (:func:`sigterm_raises`); leaving the pool's block then terminates the workers
  (:func:`terminate`) instead of waiting for their cases.
* ``SIGKILL`` cannot be caught, so each worker watches its parent (:func:`watch_parent`, run by
  the pool's initializer): on Linux the kernel sends it ``SIGKILL`` when the parent dies
  (``prctl(PR_SET_PDEATHSIG)``; the pool starts its workers from the thread that submits the
  cases, which lives as long as the sweep), and everywhere a daemon thread polls the parent's
  process id and ends the worker when it changes (the orphan was adopted by another process).
  Windows does not re-parent orphans: there a worker ends when it next reads from the pool's
  broken pipe, after the case it is running (and at most one queued).

A worker killed in the middle of a case leaves that case's folder as it was (the staging folder
it leaves is removed by the next run, :mod:`granflow.outdir`).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager

#: Seconds between two looks of a worker at its parent.
PARENT_POLL_S = 0.5
_PR_SET_PDEATHSIG = 1


class Terminated(KeyboardInterrupt):
    """The process received ``SIGTERM``; like an interrupt, with the exit status 128 + 15."""

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(f"received signal {signum}")
        self.exit_status = 128 + int(signum)


def watch_parent(parent_pid: int) -> None:
    """End this process when the process ``parent_pid`` (its parent) is gone."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the polling thread below still ends the worker
    if os.getppid() != parent_pid:  # the parent died before the line above took effect
        os._exit(1)
    threading.Thread(target=_poll_parent, args=(parent_pid,), name="granflow-parent-watch", daemon=True).start()


def _poll_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(1)  # no clean-up: the parent that would receive the results is gone


@contextmanager
def sigterm_raises():
    """Within the block, ``SIGTERM`` raises :class:`Terminated` (main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated(signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def terminate(pool) -> None:
    """Stop the worker processes of the ``ProcessPoolExecutor`` ``pool`` now, their cases unfinished."""
    stop = getattr(pool, "terminate_workers", None)  # Python 3.14
    if stop is not None:
        stop()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        if process.is_alive():
            process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():
            process.kill()
