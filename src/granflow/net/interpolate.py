"""Reading a computed net between its nodes.

:class:`TriangulatedField` interpolates node fields piecewise-linearly on the net's own
triangles: every diamond cell of index space (two generations apart) split along its diagonal,
which is the unit-process stencil (:func:`granflow.net._mesh.net_triangles`).  Linear
interpolation is second order, the order of the net itself.  The triangles follow the
characteristics, so they stay valid where the index map is strongly anisotropic (next to a line
that is nearly characteristic, where an interpolating polynomial in index space folds), and
they cost nothing to build.  Points are located by walking from the last triangle used
(successive points of a line or a grid are close).  The observed orders are irregular
(1.4-2.4 in the hopper's refinement tests): piecewise-linear interpolation is second order,
but its error changes sign from cell to cell, so the observed orders scatter.
"""

from __future__ import annotations

import numpy as np

from ..errors import NumericalError
from . import kernels


class TriangulatedField:
    """Piecewise-linear interpolation of two node fields of a net on the net's triangles.

    A point just outside the net (within about two cell sizes: a line whose next node falls
    beyond the boundary it is about to meet) is extrapolated linearly from the nearest triangle;
    farther away is an error.  A triangle can be kept fixed for a sequence of queries
    (``simplex``), so that a Newton iteration sees one smooth (linear) function.

    Parameters
    ----------
    net : Net
    name : str, optional
    values : tuple of ndarray, optional
        The two node fields (flat order); the stress ``(p, psi)`` by default.
    """

    def __init__(self, net, name=None, values=None):
        self.name = name or net.name
        #: where the net's march stopped at a fold (:func:`granflow.net.march`), or ``None``
        self.folded_at = getattr(net, "folded_at", None)
        if values is None:
            values = (net.p, net.psi)
        self.values = np.column_stack([np.asarray(values[0], dtype=float), np.asarray(values[1], dtype=float)])
        self.points = np.column_stack([net.x, net.y])
        self.triangles = net.triangles()
        self._px = np.ascontiguousarray(self.points[:, 0])
        self._py = np.ascontiguousarray(self.points[:, 1])
        self._v1 = np.ascontiguousarray(self.values[:, 0])
        self._v2 = np.ascontiguousarray(self.values[:, 1])
        self._last = 0

    def p_psi(self, x, y, guess=None, simplex=None):
        """``(v1, v2, None, simplex)`` at ``(x, y)``; ``simplex`` (a triangle index) is kept if given."""
        tri, nbr = self.triangles
        if simplex is None:
            found = kernels.locate(self._px, self._py, tri, nbr, float(x), float(y), self._last)
            if found == -1:
                raise NumericalError(f"the point lies outside the computed net of {self.name}", point=(x, y))
            simplex = found if found >= 0 else -2 - found
        self._last = simplex
        a, b = kernels.interpolate(self._px, self._py, self._v1, self._v2, tri, simplex, float(x), float(y))
        return a, b, None, simplex

    def __call__(self, x, y):
        """The two fields at one point."""
        return self.p_psi(x, y)[:2]

    def many(self, x, y):
        """The two fields at arrays of points."""
        tri, nbr = self.triangles
        x = np.ascontiguousarray(x, dtype=float)
        y = np.ascontiguousarray(y, dtype=float)
        a, b, bad = kernels.interpolate_many(self._px, self._py, self._v1, self._v2, tri, nbr, x, y)
        if bad >= 0:
            raise NumericalError(f"the point lies outside the computed net of {self.name}",
                                 point=(x[bad], y[bad]))
        return a, b
