"""The numerics: the characteristic net of one region, its unit processes and its reader.

The net layer knows nothing of hoppers.  A region is its initial row (:class:`CauchyData` or
Goursat data), its orientation, its two boundaries and a stopping rule; :func:`march` marches
it generation by generation into a :class:`Net`.  Its modules:

* :mod:`granflow.net.region` -- :class:`Row`, :class:`Net`, :class:`CauchyData` and
  :func:`march`, the Python interface of the compiled march;
* :mod:`granflow.net.boundaries` -- what the march does at each end of a row
  (:class:`LineBoundary`, :class:`PolylineBoundary`, :class:`CharacteristicBoundary`, :class:`PrescribedBoundary`,
  :class:`ChainBoundary`, :class:`DiscontinuityBoundary`);
* :mod:`granflow.net.unitprocess` -- the interior node and the centred fan, and the exceptions
  for the kernels' status codes;
* :mod:`granflow.net.interpolate` -- :class:`~granflow.net.interpolate.TriangulatedField`, a
  net read between its nodes on its own triangles;
* :mod:`granflow.net.cusp` -- :func:`~granflow.net.cusp.fold_cusp`, where the characteristics
  of one family of a net marched to its fold (``march(..., stop_at_fold=True)``) first cross:
  the cusp of their envelope, where a discontinuity must start;
* :mod:`granflow.net.corner` -- the free-surface corner region of a (nearly) fully rough wall,
  traced in its exact corner field instead of marched;
* the compiled kernels, grouped by technology: ``_nodes`` (unit processes), ``_line`` (the
  discontinuity node), ``_mesh`` (triangles, point location, interpolation), ``_march`` (the
  march of one region), ``_velocity`` (node gradients, the velocity march), ``_cells`` (the
  cells of a result's nets, for ``field.vtu``) and ``_codes`` (their status codes and
  constants); the rest of granflow calls them through :mod:`granflow.net.kernels`, which takes
  them from the extension module built ahead of time at install (:mod:`granflow.net.aot`) or
  else from numba's just-in-time compiler (``cache=True``; ``_cache`` gives their disk cache
  one stamp, the hash of all of them: a kernel's cache entry holds the kernels it calls in
  other modules).

Dependencies.  The layer imports numpy, numba (on the just-in-time path only), scipy (the traced corner only),
:mod:`granflow.physics` and :mod:`granflow.errors`, and nothing else of granflow: not the
orchestration (:mod:`granflow.silo`), the exact fields, the results, the command line or the
presentation modules, which import it.
"""

from .boundaries import (CharacteristicBoundary, ChainBoundary, DiscontinuityBoundary, LineBoundary, PolylineBoundary,
                         PrescribedBoundary)
from .region import CauchyData, Net, Row, march

__all__ = ["CauchyData", "ChainBoundary", "CharacteristicBoundary", "DiscontinuityBoundary", "LineBoundary", "Net",
           "PolylineBoundary", "PrescribedBoundary", "Row", "march"]
