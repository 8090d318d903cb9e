"""High-order interpolation inside a computed net, in the net's index space.

The nodes of a :class:`~granflow.net.Net` are smooth functions of the generation ``m`` and of
``n = a + b``.  A point ``(x, y)`` is located by solving ``X(m, n) = (x, y)`` with Newton's
method on the interpolated map, and the fields are then read at ``(m, n)``.  Interpolation is
a tensor product of cubic Lagrange polynomials: along each of four generations around ``m`` in
``n`` (each row is sampled every 2 in ``n``), then across the generations in ``m``.  Near the
edges of the net the stencils are shifted inward (one-sided, at most about one spacing of
extrapolation).  The error is fourth order, well below the net's second-order error, so the
plus-side values of a discontinuity line keep the line second order with regular observed
orders (physics notes, section 5: piecewise-linear interpolation would be second order but
irregular).
"""

from __future__ import annotations

import numpy as np

from .errors import NumericalError

STENCIL = 4  # cubic


def _lagrange(nodes, t):
    """Weights and derivative weights of the Lagrange polynomial through ``nodes`` at ``t``."""
    k = len(nodes)
    w = np.ones(k)
    dw = np.zeros(k)
    for i in range(k):
        num = 1.0
        den = 1.0
        for j in range(k):
            if j != i:
                num *= t - nodes[j]
                den *= nodes[i] - nodes[j]
        w[i] = num / den
        # derivative of prod_{j != i}(t - n_j)
        s = 0.0
        for j in range(k):
            if j == i:
                continue
            term = 1.0
            for l in range(k):
                if l != i and l != j:
                    term *= t - nodes[l]
            s += term
        dw[i] = s / den
    return w, dw


class NetInterpolator:
    """Evaluate ``x, y, p, psi`` of a net at continuous ``(m, n)`` and locate points in it.

    Parameters
    ----------
    net : Net
    name : str
        Used in error messages.
    """

    def __init__(self, net, name=None):
        self.net = net
        self.name = name or net.name
        rows = net.rows
        self.n0 = np.array([r.n0 for r in rows], dtype=float)
        self.count = np.array([len(r) for r in rows], dtype=int)
        self.n_end = self.n0 + 2.0 * (self.count - 1)
        self.fields = [np.vstack([r.x, r.y, r.p, r.psi]) for r in rows]
        flat = net.flat()
        self._x, self._y, self._m, self._n = flat["x"], flat["y"], flat["m"], flat["n"]
        scale = max(np.ptp(self._x), np.ptp(self._y), 1e-300)
        self.tol = 1e-13 * scale
        self.scale = scale

    def _rows_for(self, m, n):
        """Up to four generations around ``m`` whose node range (widened by 1) holds ``n``."""
        rows_total = len(self.count)
        covers = (self.n0 - 1.0 <= n) & (n <= self.n_end + 1.0) & (self.count >= 1)
        candidates = np.flatnonzero(covers)
        if candidates.size == 0:
            candidates = np.arange(rows_total)
        order = candidates[np.argsort(np.abs(candidates - m), kind="stable")]
        chosen = np.sort(order[:STENCIL])
        return chosen

    def stencil(self, m, n):
        """The stencil for ``(m, n)``: a tuple of ``(row, first node, node count)``."""
        out = []
        for r in self._rows_for(m, n):
            count = int(self.count[r])
            use = min(STENCIL, count)
            k_float = (n - self.n0[r]) / 2.0
            k0 = int(np.clip(np.floor(k_float) - (use // 2 - 1), 0, count - use))
            out.append((int(r), k0, use))
        return tuple(out)

    def evaluate(self, m, n, stencil=None):
        """Fields ``(x, y, p, psi)`` at ``(m, n)`` and their derivatives in ``m`` and ``n``.

        ``stencil`` (from :meth:`stencil`) fixes the interpolating polynomial; by default the
        stencil around ``(m, n)`` is used.

        Returns
        -------
        values, d_dm, d_dn : ndarray of shape (4,)
        """
        if stencil is None:
            stencil = self.stencil(m, n)
        row_vals = np.empty((len(stencil), 4))
        row_dn = np.empty((len(stencil), 4))
        for i, (r, k0, use) in enumerate(stencil):
            n_nodes = self.n0[r] + 2.0 * np.arange(k0, k0 + use)
            w, dw = _lagrange(n_nodes, n)
            block = self.fields[r][:, k0:k0 + use]
            row_vals[i] = block @ w
            row_dn[i] = block @ dw
        rows = np.array([s[0] for s in stencil], dtype=float)
        wm, dwm = _lagrange(rows, m)
        return wm @ row_vals, dwm @ row_vals, wm @ row_dn

    def nearest_node(self, x, y):
        k = int(np.argmin((self._x - x) ** 2 + (self._y - y) ** 2))
        return float(self._m[k]), float(self._n[k])

    def locate(self, x, y, guess=None, max_iter=40, stencil=None):
        """``(m, n, stencil)`` of the point ``(x, y)``.

        Newton's method on the interpolated map; once the steps are below one index unit the
        stencil is frozen, so that the iteration converges on one smooth polynomial instead of
        cycling between neighbouring stencils.  Raises :class:`NumericalError` if the point is
        not in the net.  A given ``stencil`` is used throughout.
        """
        m, n = self.nearest_node(x, y) if guess is None else guess
        target = np.array([x, y])
        frozen = stencil
        for _ in range(max_iter):
            vals, d_m, d_n = self.evaluate(m, n, frozen)
            resid = target - vals[:2]
            if np.hypot(*resid) < self.tol:
                break
            jac = np.array([[d_m[0], d_n[0]], [d_m[1], d_n[1]]])
            try:
                step = np.linalg.solve(jac, resid)
            except np.linalg.LinAlgError:
                raise NumericalError(f"degenerate net while locating a point in {self.name}", point=(x, y)) from None
            size = np.hypot(*step)
            if size > 2.0:
                step *= 2.0 / size
            m += step[0]
            n += step[1]
            if frozen is None and size < 0.5:
                frozen = self.stencil(m, n)
        else:
            raise NumericalError(f"could not locate the point in the net of {self.name}", point=(x, y))
        if not self.contains(m, n):
            raise NumericalError(f"the point lies outside the computed net of {self.name}", point=(x, y))
        return m, n, frozen if frozen is not None else self.stencil(m, n)

    def contains(self, m, n, slack=1.5):
        """True when ``(m, n)`` lies within the net, up to ``slack`` index units."""
        rows_total = len(self.count)
        if m < -slack or m > rows_total - 1 + slack:
            return False
        r = int(np.clip(round(m), 0, rows_total - 1))
        lo = min(self.n0[max(r - 1, 0):r + 2])
        hi = max(self.n_end[max(r - 1, 0):r + 2])
        return lo - slack <= n <= hi + slack

    def p_psi(self, x, y, guess=None, stencil=None):
        """``(p, psi, (m, n), stencil)`` at the point ``(x, y)`` (``stencil`` fixed if given)."""
        m, n, stencil = self.locate(x, y, guess, stencil=stencil)
        vals, _, _ = self.evaluate(m, n, stencil)
        return float(vals[2]), float(vals[3]), (m, n), stencil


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
