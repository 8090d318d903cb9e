"""One-line notices of slow one-time steps, for the command line to show.

Some steps of a run can take more than a second the first time and none later: shooting the
free-surface corner field or Jenike's radial field for a new set of angles (their roots and
samples are then cached on disk, :mod:`granflow.exact.cache`).  The code that starts such a step
calls :func:`say` with what it is doing; nothing is shown unless a listener is installed
(:func:`listen`).  ``granflow hopper`` installs one that writes the notice to standard error as
one line when that is a terminal, as ``granflow sweep`` shows its progress bar only there; the
Python API stays silent.
"""

from __future__ import annotations

_listeners = []


def say(message: str) -> None:
    """Tell the listeners that a slow step starts: ``message`` says what it computes."""
    for listener in list(_listeners):
        listener(message)


def listen(listener):
    """Install ``listener`` (a function of the message); returns a function that removes it."""
    _listeners.append(listener)

    def remove():
        if listener in _listeners:
            _listeners.remove(listener)

    return remove
