"""The result of a hopper run and its results folder: the type, its files and :func:`load`.

* :mod:`granflow.results.result` -- :class:`HopperResult` (status, message, inputs, summary,
  field, wall), :data:`WALL_COLUMNS`, :data:`KEEP` (what a lean case folder keeps) and
  :func:`load`, which reads a results folder back.

The layer: below the presentation.  It may import numpy, the standard library and
:mod:`granflow.errors`; never :mod:`granflow.export`, :mod:`granflow.report`,
:mod:`granflow.plotting` (they import the result, not the other way round), the solver or the
interface (:mod:`granflow.cli`, :mod:`granflow.sweep`).  A results folder is written by
:func:`granflow.save` in :mod:`granflow.run`, the layer above the presentation; the one
exception is the deprecated alias :meth:`HopperResult.save`, which calls it (for one release).
"""

from .result import KEEP, WALL_COLUMNS, HopperResult, check_keep, load

__all__ = ["HopperResult", "load", "KEEP", "WALL_COLUMNS", "check_keep"]
