"""Compiled reader of a net between its nodes: its own triangles, located by walking.

A net is stored flat, generation after generation: ``row_start[m]:row_start[m + 1]`` are the
nodes of generation ``m``, whose ``n`` indices are ``row_n0[m], row_n0[m] + 2, ...``.  Each
diamond cell of index space is split into two triangles; a point is located by walking from the
last triangle used and the node fields are read linearly on its triangle
(:class:`granflow.net.interpolate.TriangulatedField` is the Python interface).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)
from ._codes import _BIG


@njit(cache=True)
def _add_triangle(out, count, x, y, i0, i1, i2):
    """Append triangle ``(i0, i1, i2)`` unless it is degenerate (the nodes of a fan share a point)."""
    area = (x[i1] - x[i0]) * (y[i2] - y[i0]) - (x[i2] - x[i0]) * (y[i1] - y[i0])
    ref = (abs(x[i1] - x[i0]) + abs(y[i1] - y[i0]) + abs(x[i2] - x[i0]) + abs(y[i2] - y[i0])) ** 2
    if abs(area) <= 1e-14 * ref:
        return count
    out[count, 0], out[count, 1], out[count, 2] = i0, i1, i2
    return count + 1


@njit(cache=True)
def net_triangles(x, y, row_start, row_n0):
    """The triangles of a net: each diamond cell of index space split along its shorter diagonal.

    A cell has the corners ``T (m-1, n)``, ``L (m, n-1)``, ``R (m, n+1)``, ``Bo (m+1, n)``
    (generations ``m - 1, m, m, m + 1``).  With
    all four present it gives ``T L R`` and ``L R Bo`` or ``T L Bo`` and ``T R Bo``, whichever
    diagonal is shorter (as a Delaunay triangulation would); with three (at the ends of a row
    and at the net's edges) the triangle of those three.  Degenerate triangles (the nodes of a
    centred fan share one point) are left out.  Returns ``(nt, 3)`` int32.
    """
    rows = row_start.size - 1
    out = np.empty((2 * max(row_start[-1], 1) + 8 * rows, 3), dtype=np.int32)
    count = 0
    for m in range(rows):
        s0, s1 = row_start[m], row_start[m + 1]
        n0 = row_n0[m]
        size = s1 - s0
        for j in range(size - 1):
            left, right = s0 + j, s0 + j + 1
            n = n0 + 2 * j + 1
            top = _row_index(row_start, row_n0, m - 1, n)
            bottom = _row_index(row_start, row_n0, m + 1, n)
            if top >= 0 and bottom >= 0:
                d_lr = (x[right] - x[left]) ** 2 + (y[right] - y[left]) ** 2
                d_tb = (x[bottom] - x[top]) ** 2 + (y[bottom] - y[top]) ** 2
                if d_tb < d_lr:
                    count = _add_triangle(out, count, x, y, top, left, bottom)
                    count = _add_triangle(out, count, x, y, top, right, bottom)
                    continue
            if top >= 0:
                count = _add_triangle(out, count, x, y, top, left, right)
            if bottom >= 0:
                count = _add_triangle(out, count, x, y, left, right, bottom)
        # cells at the row's ends with three corners: T and Bo share n, the row has only one side
        if m >= 1 and m + 1 < rows and size > 0:
            for end in (0, 1):
                if end == 0:
                    n_t = n0 - 1
                    mid = s0
                else:
                    n_t = n0 + 2 * (size - 1) + 1
                    mid = s1 - 1
                top = _row_index(row_start, row_n0, m - 1, n_t)
                bottom = _row_index(row_start, row_n0, m + 1, n_t)
                if top >= 0 and bottom >= 0:
                    count = _add_triangle(out, count, x, y, top, mid, bottom)
    return out[:count].copy()


@njit(cache=True)
def _row_index(row_start, row_n0, m, n):
    """Flat index of node ``(m, n)`` or -1."""
    if m < 0 or m >= row_start.size - 1:
        return -1
    k2 = n - row_n0[m]
    if k2 < 0 or k2 % 2 != 0:
        return -1
    k = k2 // 2
    if k >= row_start[m + 1] - row_start[m]:
        return -1
    return row_start[m] + k


@njit(cache=True)
def triangle_neighbours(tri, node_count):
    """``nbr[t, k]``: the triangle sharing the edge of ``t`` opposite its node ``k``, or -1.

    Through the triangles around each node (compressed rows): linear in the number of
    triangles, a few bytes per node.
    """
    nt = tri.shape[0]
    start = np.zeros(node_count + 1, dtype=np.int32)
    for t in range(nt):
        for k in range(3):
            start[tri[t, k] + 1] += 1
    for i in range(node_count):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    around = np.empty(3 * nt, dtype=np.int32)
    for t in range(nt):
        for k in range(3):
            i = tri[t, k]
            around[fill[i]] = t
            fill[i] += 1
    nbr = np.full((nt, 3), -1, dtype=np.int32)
    for t in range(nt):
        for k in range(3):
            a, b = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
            for q in range(start[a], start[a + 1]):
                s = around[q]
                if s != t and (tri[s, 0] == b or tri[s, 1] == b or tri[s, 2] == b):
                    nbr[t, k] = s
                    break
    return nbr


@njit(cache=True)
def barycentric(px, py, tri, t, x, y):
    """Barycentric coordinates of ``(x, y)`` in triangle ``t``."""
    i0, i1, i2 = tri[t, 0], tri[t, 1], tri[t, 2]
    x0, y0 = px[i0], py[i0]
    x1, y1 = px[i1], py[i1]
    x2, y2 = px[i2], py[i2]
    det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    b1 = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / det
    b2 = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / det
    return 1.0 - b1 - b2, b1, b2


@njit(cache=True)
def _nearest_triangle(px, py, tri, x, y):
    """The triangle of the node nearest to ``(x, y)``, and whether the point is within reach.

    For a point just outside the net (linear extrapolation within four cell sizes).
    """
    best, best_d = -1, _BIG
    for t in range(tri.shape[0]):
        for k in range(3):
            i = tri[t, k]
            d = (px[i] - x) ** 2 + (py[i] - y) ** 2
            if d < best_d:
                best_d, best = d, t
    if best < 0:
        return -1
    size = 0.0
    for k in range(3):
        i, j = tri[best, k], tri[best, (k + 1) % 3]
        size = max(size, (px[i] - px[j]) ** 2 + (py[i] - py[j]) ** 2)
    if best_d > 16.0 * size:
        return -1
    return best


@njit(cache=True)
def locate(px, py, tri, nbr, x, y, start):
    """Triangle holding ``(x, y)``: walk from ``start`` toward the point, else search them all.

    Returns the triangle (``>= 0``), or ``-2 - t`` for a point just outside the net near
    triangle ``t`` (to be extrapolated), or ``-1`` for a point far from the net.
    """
    ntri = tri.shape[0]
    if ntri == 0:
        return -1
    t = start
    if t < 0 or t >= ntri:
        t = 0
    for _ in range(4 * int(math.sqrt(ntri)) + 64):
        w0, w1, w2 = barycentric(px, py, tri, t, x, y)
        if w0 >= -1e-12 and w1 >= -1e-12 and w2 >= -1e-12:
            return t
        k = 0
        if w1 < w0 and w1 <= w2:
            k = 1
        elif w2 < w0 and w2 < w1:
            k = 2
        nt = nbr[t, k]
        if nt < 0:
            break
        t = nt
    for t in range(ntri):
        w0, w1, w2 = barycentric(px, py, tri, t, x, y)
        if w0 >= -1e-12 and w1 >= -1e-12 and w2 >= -1e-12:
            return t
    near = _nearest_triangle(px, py, tri, x, y)
    if near < 0:
        return -1
    return -2 - near


@njit(cache=True)
def interpolate(px, py, v1, v2, tri, t, x, y):
    """The two fields at ``(x, y)``, linear on triangle ``t`` (inside or by extrapolation)."""
    w0, w1, w2 = barycentric(px, py, tri, t, x, y)
    i0, i1, i2 = tri[t, 0], tri[t, 1], tri[t, 2]
    return w0 * v1[i0] + w1 * v1[i1] + w2 * v1[i2], w0 * v2[i0] + w1 * v2[i1] + w2 * v2[i2]


@njit(cache=True)
def interpolate_many(px, py, v1, v2, tri, nbr, x, y):
    """Both fields at many points; ``status`` is -1 where a point is far from the net."""
    n = x.size
    out1 = np.empty(n)
    out2 = np.empty(n)
    bad = -1
    t = 0
    for i in range(n):
        found = locate(px, py, tri, nbr, x[i], y[i], t)
        if found == -1:
            bad = i
            out1[i] = 0.0
            out2[i] = 0.0
            continue
        t = found if found >= 0 else -2 - found
        out1[i], out2[i] = interpolate(px, py, v1, v2, tri, t, x[i], y[i])
    return out1, out2, bad
