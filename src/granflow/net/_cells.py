"""Compiled cells of the characteristic nets, from the node indices of a results field.

A node of a region lies on alpha line ``a`` and beta line ``b``; its generation is ``m = b - a``
and its place along the generation ``n = a + b`` (:mod:`granflow.net.region`).  The nodes a
result keeps are a subset of the net's rows, so one dense array per generation, from the
smallest to the largest ``n`` kept in it, finds a node by its indices in constant time and is no
larger than the net (:func:`_row_grid`).  A cell is bounded by two consecutive alpha lines and
two consecutive beta lines: corners ``(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)``
(:func:`region_cells`, the Python interface is :func:`granflow.export.net_cells`).

The other kernels serve the triangles that close a region's cells up to its downstream line
(:func:`granflow.export.gap_cells`): the outer boundary of the cells as one loop
(:func:`boundary_loop`), the distance of points to a polyline (:func:`polyline_distance`) and
the loft of triangles between two polylines (:func:`loft`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)

#: The corners of a cell from its anchor ``(a, b)``: ``(a + _DA[c], b + _DB[c])``, counter-clockwise.
_DA = (0, 1, 1, 0)
_DB = (0, 0, 1, 1)

@njit(cache=True)
def _row_grid(a, b, sel):
    """Per generation ``m`` of the nodes ``sel``: the first ``n`` and the offset of its dense
    run of nodes ``n, n + 2, ...`` in ``grid`` (-1 where no node is kept)."""
    count = sel.size
    m0, m1 = 1 << 62, -(1 << 62)
    for q in range(count):
        i = sel[q]
        m = b[i] - a[i]
        m0, m1 = min(m0, m), max(m1, m)
    rows = m1 - m0 + 1
    nmin = np.full(rows, 1 << 62, dtype=np.int64)
    nmax = np.full(rows, -(1 << 62), dtype=np.int64)
    for q in range(count):
        i = sel[q]
        r, n = b[i] - a[i] - m0, a[i] + b[i]
        nmin[r], nmax[r] = min(nmin[r], n), max(nmax[r], n)
    offset = np.zeros(rows + 1, dtype=np.int64)
    for r in range(rows):
        offset[r + 1] = offset[r] + ((nmax[r] - nmin[r]) // 2 + 1 if nmax[r] >= nmin[r] else 0)
    grid = np.full(offset[rows], -1, dtype=np.int64)
    for q in range(count):
        i = sel[q]
        r, n = b[i] - a[i] - m0, a[i] + b[i]
        grid[offset[r] + (n - nmin[r]) // 2] = i
    return m0, nmin, nmax, offset, grid


@njit(cache=True)
def _line_ranges(a, b, sel):
    """The smallest ``a`` and, per alpha line ``a``, the range of ``b`` of its nodes (empty: lo > hi)."""
    a0, a1 = 1 << 62, -(1 << 62)
    for q in range(sel.size):
        a0, a1 = min(a0, a[sel[q]]), max(a1, a[sel[q]])
    lo = np.full(a1 - a0 + 1, 1 << 62, dtype=np.int64)
    hi = np.full(a1 - a0 + 1, -(1 << 62), dtype=np.int64)
    for q in range(sel.size):
        i = sel[q]
        k = a[i] - a0
        lo[k], hi[k] = min(lo[k], b[i]), max(hi[k], b[i])
    return a0, lo, hi


@njit(cache=True)
def _anchor_cells(a, b, sel, fill, quads, triangles):
    """Every cell with at least one node of ``sel`` at a corner, in the order of its anchor
    ``(a, b)`` (``a`` first): four corners a quad, three a triangle of them in cyclic order.
    With ``fill`` false only counted.  Returns ``(quads, triangles)`` counts."""
    m0, nmin, nmax, offset, grid = _row_grid(a, b, sel)
    rows = nmin.size
    a0, lo, hi = _line_ranges(a, b, sel)
    lines = lo.size
    corner = np.empty(4, dtype=np.int64)
    nq = nt = 0
    for k in range(-1, lines):  # anchor line a0 + k: its cells touch lines a0 + k and a0 + k + 1
        first, last = 1 << 62, -(1 << 62)
        for j in (k, k + 1):
            if 0 <= j < lines and lo[j] <= hi[j]:
                first, last = min(first, lo[j] - 1), max(last, hi[j])
        for bb in range(first, last + 1):
            present = 0
            for c in range(4):  # the node at corner c, or -1 (written out here: a call costs 30 times more)
                ca, cb = a0 + k + _DA[c], bb + _DB[c]
                r, n = cb - ca - m0, ca + cb
                node = -1
                if 0 <= r < rows and nmin[r] <= n <= nmax[r]:
                    node = grid[offset[r] + ((n - nmin[r]) >> 1)]
                corner[c] = node
                if node >= 0:
                    present += 1
            if present == 4:
                if fill:
                    for c in range(4):
                        quads[nq, c] = corner[c]
                nq += 1
            elif present == 3:
                if fill:
                    j = 0
                    for c in range(4):
                        if corner[c] >= 0:
                            triangles[nt, j] = corner[c]
                            j += 1
                nt += 1
    return nq, nt


@njit(cache=True)
def _total_area(x, y, cells):
    """Sum of the signed areas (shoelace, each relative to its first corner) of ``cells`` in the
    ``(y, x)`` plane."""
    k = cells.shape[1]
    total = 0.0
    for c in range(cells.shape[0]):
        y0, x0 = y[cells[c, 0]], x[cells[c, 0]]
        area = 0.0
        for q in range(k):
            i, j = cells[c, q], cells[c, q + 1 if q + 1 < k else 0]
            area += (y[i] - y0) * (x[j] - x0) - (y[j] - y0) * (x[i] - x0)
        total += 0.5 * area
    return total


@njit(cache=True)
def region_cells(x, y, a, b, sel):
    """The quads and triangles of the region whose nodes are ``sel`` (node numbers of the field
    arrays ``x, y, a, b``), counter-clockwise in the ``(y, x)`` plane.

    Cells in the order of their anchors (:func:`_anchor_cells`).  The cells of a centred fan
    have two corners at its centre: such a quad becomes the triangle of its other three corners
    (after the three-corner cells), and such a triangle, which has no area, is dropped.  If the
    cells' total area is negative, every cell's corners are reversed.
    """
    empty4, empty3 = np.empty((0, 4), dtype=np.int64), np.empty((0, 3), dtype=np.int64)
    nq, nt = _anchor_cells(a, b, sel, False, empty4, empty3)
    quads = np.empty((nq, 4), dtype=np.int64)
    triangles = np.empty((nt + nq, 3), dtype=np.int64)  # room for the fan's quads turned triangles
    _anchor_cells(a, b, sel, True, quads, triangles)
    kept = 0
    for c in range(nq):  # a fan quad: drop its first corner that coincides with the next one
        drop = -1
        for k in range(4):
            i, j = quads[c, k], quads[c, k + 1 if k < 3 else 0]
            if x[i] == x[j] and y[i] == y[j]:
                drop = k
                break
        if drop < 0:
            for k in range(4):
                quads[kept, k] = quads[c, k]
            kept += 1
            continue
        j = 0
        for k in range(4):
            if k != drop:
                triangles[nt, j] = quads[c, k]
                j += 1
        nt += 1
    quads = quads[:kept]
    flat = 0
    for c in range(nt):  # triangles without area (two corners at a fan's centre)
        t0, t1, t2 = triangles[c, 0], triangles[c, 1], triangles[c, 2]
        if ((x[t0] == x[t1] and y[t0] == y[t1]) or (x[t1] == x[t2] and y[t1] == y[t2])
                or (x[t2] == x[t0] and y[t2] == y[t0])):
            continue
        triangles[flat, 0], triangles[flat, 1], triangles[flat, 2] = t0, t1, t2
        flat += 1
    triangles = triangles[:flat]
    if _total_area(x, y, quads) + _total_area(x, y, triangles) < 0.0:
        quads, triangles = quads[:, ::-1].copy(), triangles[:, ::-1].copy()
    return quads, triangles.copy()


@njit(cache=True)
def boundary_loop(quads, triangles, local, count):
    """The outer boundary of counter-clockwise cells as one closed list of node numbers.

    ``local[i]`` numbers the region's ``count`` nodes from 0.  An edge is on the boundary when
    only one cell has it (either direction); the loop starts at the first boundary edge, cells
    (the quads, then the triangles) and their edges (corner ``k`` to ``k + 1``) taken in order.
    Returns ``(loop, ok)``; ``ok`` is false (and the loop empty) if the boundary is not one
    simple loop (a pinch point, holes).
    """
    start_of = np.zeros(count + 1, dtype=np.int64)
    for block in range(2):  # the edges by their lower end: how many
        cells = quads if block == 0 else triangles
        k = cells.shape[1]
        for c in range(cells.shape[0]):
            for q in range(k):
                i, j = local[cells[c, q]], local[cells[c, q + 1 if q + 1 < k else 0]]
                start_of[min(i, j) + 1] += 1
    for i in range(count):
        start_of[i + 1] += start_of[i]
    fill = start_of[:-1].copy()
    high = np.empty(start_of[count], dtype=np.int64)
    for block in range(2):  # ... and their upper ends
        cells = quads if block == 0 else triangles
        k = cells.shape[1]
        for c in range(cells.shape[0]):
            for q in range(k):
                i, j = local[cells[c, q]], local[cells[c, q + 1 if q + 1 < k else 0]]
                low = min(i, j)
                high[fill[low]] = max(i, j)
                fill[low] += 1
    following = np.full(count, -1, dtype=np.int64)
    first, found = -1, 0
    for block in range(2):
        cells = quads if block == 0 else triangles
        k = cells.shape[1]
        for c in range(cells.shape[0]):
            for q in range(k):
                node, nxt = cells[c, q], cells[c, q + 1 if q + 1 < k else 0]
                i, j = local[node], local[nxt]
                low, up = min(i, j), max(i, j)
                times = 0
                for e in range(start_of[low], start_of[low + 1]):
                    if high[e] == up:
                        times += 1
                if times != 1:
                    continue
                if following[i] >= 0:  # two boundary edges leave one node: a pinch point
                    return np.empty(0, dtype=np.int64), False
                following[i] = nxt
                found += 1
                if first < 0:
                    first = node
    if found == 0:
        return np.empty(0, dtype=np.int64), False
    loop = np.empty(found, dtype=np.int64)
    loop[0] = first
    size = 1
    node = following[local[first]]
    while node != first:
        if size >= found:
            return np.empty(0, dtype=np.int64), False
        loop[size] = node
        size += 1
        node = following[local[node]]
        if node < 0:
            return np.empty(0, dtype=np.int64), False
    if size != found:  # more than one loop: holes
        return np.empty(0, dtype=np.int64), False
    return loop, True


@njit(cache=True)
def polyline_distance(points, line):
    """Distance of each point ``(n, 2)`` to the polyline ``(m, 2)`` (the square root of the
    smallest squared distance to a segment: hypot's overflow guard costs ten times the rest)."""
    out = np.full(points.shape[0], np.inf)
    for s in range(line.shape[0] - 1):
        ax, ay = line[s, 0], line[s, 1]
        abx, aby = line[s + 1, 0] - ax, line[s + 1, 1] - ay
        inverse = 1.0 / max(abx * abx + aby * aby, 1e-300)
        for i in range(points.shape[0]):
            t = min(max(((points[i, 0] - ax) * abx + (points[i, 1] - ay) * aby) * inverse, 0.0), 1.0)
            dx, dy = points[i, 0] - (ax + t * abx), points[i, 1] - (ay + t * aby)
            out[i] = min(out[i], dx * dx + dy * dy)
    return np.sqrt(out)


@njit(cache=True)
def loft(front, front_yx, line_yx):
    """Triangles between the polyline ``front`` (node numbers, points ``front_yx``) and the line
    ``line_yx`` (point ``j`` numbered ``-1 - j``), each new edge the shorter of the two candidates."""
    nf, nl = front.size, line_yx.shape[0]
    out = np.empty((nf + nl, 3), dtype=np.int64)
    i = j = count = 0
    while i < nf - 1 or j < nl - 1:
        advance_front = j == nl - 1
        if not advance_front and i < nf - 1:
            advance_front = (math.hypot(front_yx[i + 1, 0] - line_yx[j, 0], front_yx[i + 1, 1] - line_yx[j, 1])
                             <= math.hypot(front_yx[i, 0] - line_yx[j + 1, 0], front_yx[i, 1] - line_yx[j + 1, 1]))
        if advance_front:
            out[count, 0], out[count, 1], out[count, 2] = front[i], front[i + 1], -1 - j
            i += 1
        else:
            out[count, 0], out[count, 1], out[count, 2] = front[i], -2 - j, -1 - j
            j += 1
        count += 1
    return out[:count].copy()
