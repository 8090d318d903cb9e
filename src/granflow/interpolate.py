"""Reading a computed net between its nodes.

:class:`TriangulatedField` interpolates node fields piecewise-linearly on the Delaunay
triangulation of a net's nodes: second order, the order of the net itself.  An interpolating
polynomial in the net's index space (the physics notes' suggestion) was tried first and
dropped: next to a line that is nearly characteristic the minus-side characteristics bunch
along the line, the index map becomes strongly anisotropic, and the cubic map folds, so that
points can no longer be located.  The triangulation has no such failure; its observed orders
are irregular (1.4-2.4 in the hopper's refinement tests), as the notes warn.
"""

from __future__ import annotations

import numpy as np

from .errors import NumericalError


class TriangulatedField:
    """Piecewise-linear interpolation of a net's fields on the Delaunay triangulation of its nodes.

    Robust where the index-space polynomial is not: near irregular nodes (a line's end point),
    in the thin cells next to a line that is nearly characteristic, across the kinks of the
    net's spacing.  Linear interpolation is second order, the order of the net itself.  A
    triangle can be kept fixed for a sequence of queries (``simplex``), so that a Newton
    iteration sees one smooth (linear) function.

    Parameters
    ----------
    net : Net
    name : str, optional
    window : tuple, optional
        ``(x_min, x_max)``: triangulate only the nodes in this band of heights (a section).
    """

    def __init__(self, net, name=None, window=None, values=None):
        from scipy.spatial import Delaunay

        flat = net.flat()
        self.name = name or net.name
        keep = slice(None)
        if window is not None:
            keep = (flat["x"] >= window[0]) & (flat["x"] <= window[1])
        if values is None:  # the stress (p, psi); or any two node fields (the velocity)
            values = (flat["p"], flat["psi"])
        self.values = np.column_stack([values[0][keep], values[1][keep]])
        cached = net.stats.get("triangulation") if window is None else None
        if cached is None:
            points = np.column_stack([flat["x"][keep], flat["y"][keep]])
            cached = (points, Delaunay(points))
            if window is None:  # one triangulation per net, shared by every field read from it
                net.stats["triangulation"] = cached
        self.points, self.tri = cached
        self._tree = None
        self._last = None

    def _nearby_simplex(self, point):
        """A triangle at the nearest node, for a point just outside the net (linear extrapolation).

        A line whose next node falls just beyond the boundary it is about to meet needs the plus
        side there; farther than one cell from the net is an error.
        """
        from scipy.spatial import cKDTree

        if self._tree is None:
            self._tree = cKDTree(self.points)
        dist, idx = self._tree.query(point, k=min(8, len(self.points)))
        k = int(idx[0])
        simplex = int(self.tri.vertex_to_simplex[k])
        # the local spacing: distance from the nearest node to its 8th neighbour
        spacing = np.max(np.hypot(*(self.points[idx] - self.points[k]).T))
        if dist[0] > 2.0 * spacing:
            raise NumericalError(f"the point lies outside the computed net of {self.name}", point=tuple(point))
        return simplex

    def _weights(self, simplex, x, y):
        (x0, y0), (x1, y1), (x2, y2) = self.points[self.tri.simplices[simplex]].tolist()
        det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        b1 = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / det
        b2 = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / det
        return 1.0 - b1 - b2, b1, b2

    def p_psi(self, x, y, guess=None, simplex=None):
        """``(p, psi, None, simplex)`` at ``(x, y)``; ``simplex`` (a triangle index) is kept if given."""
        if simplex is None and self._last is not None:
            # successive points of a line are close: try the last triangle first
            w0, w1, w2 = self._weights(self._last, x, y)
            if min(w0, w1, w2) >= -1e-12:
                simplex = self._last
        if simplex is None:
            simplex = int(self.tri.find_simplex(np.array([x, y])))
            if simplex < 0:
                simplex = self._nearby_simplex(np.array([x, y]))
        self._last = simplex
        # barycentric coordinates (scalar arithmetic: this runs inside Newton iterations)
        w0, w1, w2 = self._weights(simplex, x, y)
        (p0, s0), (p1, s1), (p2, s2) = self.values[self.tri.simplices[simplex]].tolist()
        return w0 * p0 + w1 * p1 + w2 * p2, w0 * s0 + w1 * s1 + w2 * s2, None, simplex

    def many(self, x, y):
        """Vectorised ``(p, psi)`` at arrays of points inside the triangulation."""
        points = np.column_stack([x, y])
        simplices = self.tri.find_simplex(points)
        outside = simplices < 0
        if np.any(outside):
            simplices = simplices.copy()
            for j in np.flatnonzero(outside):
                simplices[j] = self._nearby_simplex(points[j])
        corners = self.points[self.tri.simplices[simplices]]  # (n, 3, 2)
        v0, v1, v2 = corners[:, 0], corners[:, 1], corners[:, 2]
        det = (v1[:, 0] - v0[:, 0]) * (v2[:, 1] - v0[:, 1]) - (v2[:, 0] - v0[:, 0]) * (v1[:, 1] - v0[:, 1])
        dx, dy = points[:, 0] - v0[:, 0], points[:, 1] - v0[:, 1]
        b1 = (dx * (v2[:, 1] - v0[:, 1]) - (v2[:, 0] - v0[:, 0]) * dy) / det
        b2 = ((v1[:, 0] - v0[:, 0]) * dy - dx * (v1[:, 1] - v0[:, 1])) / det
        weights = np.column_stack([1.0 - b1 - b2, b1, b2])
        values = self.values[self.tri.simplices[simplices]]  # (n, 3, 2)
        out = np.einsum("nk,nkj->nj", weights, values)
        return out[:, 0], out[:, 1]
