"""Build the ahead-of-time kernels: ``python -m granflow.net.aot FOLDER`` (what ``setup.py`` runs).

Compiles the entry points of :data:`granflow.net.kernels.ENTRY_POINTS`, with every kernel they
call, into the extension module ``_compiled`` in ``FOLDER`` with numba's ahead-of-time compiler
(:mod:`numba.pycc`), for this machine's processor (``target_cpu = "host"``: the machine code of the
just-in-time path, about 6 % faster than a generic x86-64 build on the default hopper), then
writes ``_compiled.json`` (:func:`granflow.net.kernels.record`) beside it; the record is written
last, so a build cut short leaves an extension that is never used.  The exported functions
release the interpreter lock while they run (as numba's ``nogil=True``; they touch no Python
object), so that the command line can import matplotlib, or write ``field.vtu``, on another
thread meanwhile.  Each entry point is first
compiled just in time for its argument types, which gives numba the type of its result (numba's
ahead-of-time compiler compiles the kernels an entry point calls through their own dispatchers
too): about a minute on two cores from a cold numba cache, 20 s from a warm one.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import sys
from pathlib import Path

from . import kernels


def build(folder) -> Path:
    """Compile the extension module and its record into ``folder``; returns the record's path."""
    import warnings

    from numba import types
    from numba.core.errors import NumbaPendingDeprecationWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPendingDeprecationWarning)  # numba.pycc's own notice
        from numba.pycc import CC
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / kernels.RECORD).unlink(missing_ok=True)
    cc = CC(kernels.COMPILED)
    cc.output_dir = str(folder)
    cc.target_cpu = "host"
    cc.verbose = False
    package = kernels.__name__.rsplit(".", 1)[0]
    for name, (module, arguments) in kernels.ENTRY_POINTS.items():
        function = getattr(importlib.import_module(f"{package}.{module}"), name)
        argument_types = tuple(eval(f"[{arguments}]", {"__builtins__": {}}, vars(types)))  # noqa: S307 - our own table
        function.compile(argument_types)
        signature = function.overloads[argument_types].signature
        cc.export(name, signature)(function.py_func)
    with _releasing_the_gil():
        cc.compile()
    path = folder / kernels.RECORD
    path.write_text(json.dumps(kernels.record()))
    return path


@contextlib.contextmanager
def _releasing_the_gil():
    """A context in which numba.pycc compiles its wrappers to release the interpreter lock:
    numba.pycc builds its flags from ``numba.pycc.compiler.Flags`` and offers no option of its
    own for it, so that name is replaced by a subclass that sets it, for the build only."""
    from numba.pycc import compiler

    original = compiler.Flags

    class Flags(original):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    compiler.Flags = Flags
    try:
        yield
    finally:
        compiler.Flags = original


if __name__ == "__main__":  # pragma: no cover - run by setup.py in a process of its own
    print(build(sys.argv[1]))
