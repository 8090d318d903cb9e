"""The compiled march of one region, generation by generation (numba, cached on disk).

:func:`march_region` builds each generation from the previous one: the interior nodes from
consecutive pairs (:func:`granflow.net._nodes.interior_node`), then each end of the row from
the boundary segment serving that side and generation (a straight boundary with prescribed
``psi``, a characteristic boundary, prescribed nodes, a discontinuity line or none).  The
Python interface, which encodes the boundaries and turns status codes into exceptions, is
:func:`granflow.net.march`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)
from ._codes import (_BIG, _NLC, CROSSING_ALPHA, CROSSING_BETA, LINE_TYPE, OK, OUTSIDE_NET, SEG_CHARACTERISTIC,
                     SEG_DISCONTINUITY, SEG_LINE, SEG_NONE, SEG_POLYLINE, SEG_PRESCRIBED, STOP_EXHAUSTED,
                     STOP_MAX_GENERATIONS, STOP_OUTLET)
from ._line import line_node, type_margin
from ._mesh import locate
from ._nodes import boundary_node, characteristic_node, interior_node, polyline_node


@njit(cache=True)
def _grow(a, size):
    out = np.empty(size, dtype=a.dtype)
    out[:a.size] = a
    return out


@njit(cache=True)
def _grow2(a, size):
    out = np.empty((size, a.shape[1]), dtype=a.dtype)
    out[:a.shape[0]] = a
    return out


@njit(cache=True)
def _segment(seg_side, seg_mlast, side, m):
    """The boundary segment serving generation ``m`` on ``side``, or -1."""
    for k in range(seg_side.size):
        if seg_side[k] != side:
            continue
        if seg_mlast[k] < 0 or m <= seg_mlast[k]:
            return k
    return -1


@njit(cache=True)
def _crossing(ends, xd, yd, xr, yr):
    """The first end line crossed by the chord D -> R, or -1."""
    best, best_t = -1, _BIG
    for k in range(ends.shape[0]):
        px, py, dx, dy = ends[k, 0], ends[k, 1], ends[k, 2], ends[k, 3]
        sd = dx * (yd - py) - dy * (xd - px)
        sr = dx * (yr - py) - dy * (xr - px)
        if sd == 0.0 or sd * sr > 0.0:
            continue
        t = sd / (sd - sr)
        if t < best_t:
            best, best_t = k, t
    return best



@njit(cache=True)
def _buffers(fx, fy, fp, fpsi, first_left_on, first_right_on):
    """The growing node and row arrays of a march, holding its first row."""
    cap = max(4 * fx.size, 1024)
    X, Y, P, S = np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap)
    K = np.empty(cap, dtype=np.int8)
    rcap = 1024
    row_start = np.empty(rcap + 1, dtype=np.int64)
    row_n0 = np.empty(rcap, dtype=np.int64)
    row_lon = np.empty(rcap, dtype=np.bool_)
    row_ron = np.empty(rcap, dtype=np.bool_)
    n = fx.size
    X[:n], Y[:n], P[:n], S[:n] = fx, fy, fp, fpsi
    K[:n] = 0
    row_start[0], row_start[1] = 0, n
    row_n0[0] = 0
    row_lon[0], row_ron[0] = first_left_on, first_right_on
    return X, Y, P, S, K, row_start, row_n0, row_lon, row_ron


@njit(cache=True)
def _interior_row(prm, sig_a, sig_b, X, Y, P, S, K, p0, plen, total, char_r, seg_par, seg_r, trim, tol, max_iter):
    """The interior nodes of a generation from consecutive pairs of the previous row (nodes
    ``p0 .. p0 + plen - 1``), written from ``total`` on.

    With a characteristic boundary on the right (``char_r``, its parameters ``par``), where the
    alpha line from the last pair's first node reaches the boundary before the beta line from
    the boundary node meets it, the alpha lines arrive at the boundary here (it is their
    envelope), and the node is the ordinary boundary node of the arriving alpha line, in place
    of the Goursat one.  With ``trim`` 1 (right), a node whose characteristics cross (the net
    folds) ends the row there: it and the nodes to its right are left out (``cut`` 1), and so is
    the row's right end; with ``trim`` 2 (left) the row starts after the last such node: it and
    the nodes to its left are left out (``cut`` their number).  Returns ``(status, total,
    arrived, cut, x, y)``.
    """
    eps = prm[0]
    arrived = False
    first, cut = total, 0
    for j in range(plen - 1):
        i, k = p0 + j, p0 + j + 1
        xc, yc, pc, sc, la, lb, st = interior_node(prm, sig_a, sig_b, X[i], Y[i], P[i], S[i],
                                                   X[k], Y[k], P[k], S[k], tol, max_iter)
        kind_c = 0
        if st == CROSSING_BETA and char_r and j == plen - 2:
            par = seg_par[seg_r]
            wx, wy = sig_a * math.cos(par[2] - eps), sig_a * math.sin(par[2] - eps)
            xc, yc, pc, sc, st = boundary_node(prm, sig_a, True, X[i], Y[i], P[i], S[i], par[0], par[1],
                                               wx, wy, par[2], tol, max_iter)
            kind_c, arrived = 2, True
        if trim != 0 and (st == CROSSING_ALPHA or st == CROSSING_BETA):
            if trim == 1:
                return OK, total, arrived, 1, 0.0, 0.0
            total, cut = first, j + 1  # the row restarts after the fold
            continue
        if st != OK:
            return st, total, arrived, 0, xc, yc
        X[total], Y[total], P[total], S[total], K[total] = xc, yc, pc, sc, kind_c
        total += 1
    return OK, total, arrived, cut, 0.0, 0.0


@njit(cache=True)
def _wall_node(prm, sig_a, sig_b, kind, par, side, nbr_on, X, Y, P, S, nb, node, tol, max_iter):
    """The end node on a straight boundary (:data:`SEG_LINE`) or a characteristic boundary
    (:data:`SEG_CHARACTERISTIC`) from the previous row's end node ``nb``, into ``node``.

    A straight boundary keeps its ``n`` fixed (a node every other generation: none after a
    row ending on it).  A characteristic boundary (of the family it receives: a fully rough
    wall is an alpha line) takes a node every generation, its alpha (right) or beta (left)
    neighbour the previous boundary node; below its end level it has ended for good (the rows
    then lose this end, as at the edge of a domain of determinacy).  Returns ``(status, got)``.
    """
    if kind == SEG_LINE:
        if nbr_on:
            return OK, False
    elif not nbr_on or X[nb] < par[4]:
        return OK, False
    alpha = side == 1  # a right boundary receives an alpha characteristic
    sigma = sig_a if alpha else sig_b
    if kind == SEG_LINE:
        xc, yc, pc, sc, st = boundary_node(prm, sigma, alpha, X[nb], Y[nb], P[nb], S[nb], par[0], par[1],
                                           par[2], par[3], par[4], tol, max_iter)
    else:
        xc, yc, pc, sc, st = characteristic_node(prm, sigma, alpha, X[nb], Y[nb], P[nb], S[nb], par[0],
                                                 par[1], par[2], par[3], tol, max_iter)
    if st != OK:
        return st, False
    node[0], node[1], node[2], node[3] = xc, yc, pc, sc
    return OK, True


@njit(cache=True)
def _line_step(prm, sig_a, sig_b, side, X, Y, P, S, nb, d, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri,
               plus_nbr, plus_same_signs, line, node, prev, end, out):
    """The next node of the discontinuity line (previous node ``d``) closed by the row's end node
    ``nb``, into ``out`` (columns :data:`LINE_COLUMNS`).

    ``line`` holds the line's state ``(simplex, passed, line_end, alpha)``, updated here.  A free
    node beyond a boundary of ``ends`` (or a free solve that failed at a point beyond it, where
    the upstream net ends) means the line meets that boundary first: its last node is solved
    on that boundary and the row loses this end from then on; through a level it passes (the
    outlet) the node is solved on it and the line goes on, so that the region's net covers that
    level up to the line.  Returns ``(status, got)``.
    """
    eps = prm[0]
    alpha = side == 1
    line[3] = 1 if alpha else 0
    sigma = sig_a if alpha else sig_b
    prev[0], prev[1], prev[2], prev[3] = d[0], d[1], d[2], d[3]
    node[0], node[1], node[2], node[3] = X[nb], Y[nb], P[nb], S[nb]
    st, simplex = line_node(prm, alpha, sigma, prev, d[4], d[7], d[8], node, False, end, plus_x,
                            plus_y, plus_p, plus_psi, plus_tri, plus_nbr, line[0], 1e-12, 60, out)
    hit = _crossing(ends, d[0], d[1], out[0], out[1])
    if hit >= 0:
        end[:] = ends[hit, :4]
        st, simplex = line_node(prm, alpha, sigma, prev, d[4], d[7], d[8], node, True, end, plus_x, plus_y,
                                plus_p, plus_psi, plus_tri, plus_nbr, simplex, 1e-12, 60, out)
        if ends[hit, 4] > 0.5:
            line[1] = hit
        else:
            line[2] = hit
    line[0] = simplex
    if st == OK:
        zeta = out[4] + 0.5 * math.pi
        up = type_margin(zeta, out[6], eps, plus_same_signs)
        down = -type_margin(zeta, out[3], eps, sig_a == sig_b)
        out[9] = min(up, down)
        if out[9] <= 0.0:
            st = LINE_TYPE
    beyond = line[1] >= 0 and hit != line[1]
    if beyond and st == OK and locate(plus_x, plus_y, plus_tri, plus_nbr, out[0], out[1], simplex) == -1:
        st = OUTSIDE_NET  # (the Newton solve extrapolates from the triangle it started in)
    if st != OK and beyond:
        # beyond the level it passed, a line that cannot go on (or would read the upstream net
        # far outside it) ends there: its continuation only extends the region's net below it
        line[2] = line[1]
        return OK, False
    return st, st == OK


@njit(cache=True)
def _end_node(prm, sig_a, sig_b, side, m, seg, seg_kind, seg_par, prescribed, X, Y, P, S, nb, nbr_on,
              lines, nlines, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri, plus_nbr, plus_same_signs,
              line, node, prev, end, out, tol, max_iter):
    """The node at one end (``side``) of generation ``m`` from the boundary segment ``seg``, into
    ``node`` (a new line node also into ``out``).

    Returns ``(status, got, on, x, y)``: whether there is a node, whether it lies on the
    boundary, and where a failure is located.
    """
    kind = seg_kind[seg]
    if kind == SEG_NONE:
        return OK, False, False, 0.0, 0.0
    if kind == SEG_LINE or kind == SEG_CHARACTERISTIC:
        st, got = _wall_node(prm, sig_a, sig_b, kind, seg_par[seg], side, nbr_on, X, Y, P, S, nb, node, tol,
                             max_iter)
        return st, got, got, X[nb], Y[nb]
    if kind == SEG_POLYLINE:
        # a polyline wall keeps its n fixed like a straight one: a node every other generation
        if nbr_on:
            return OK, False, False, 0.0, 0.0
        par = seg_par[seg]
        alpha = side == 1
        xc, yc, pc, sc, st = polyline_node(prm, sig_a if alpha else sig_b, alpha, X[nb], Y[nb], P[nb], S[nb],
                                           prescribed, int(par[0]), int(par[1]), tol, max_iter)
        node[0], node[1], node[2], node[3] = xc, yc, pc, sc
        return st, st == OK, st == OK, X[nb], Y[nb]
    if kind == SEG_PRESCRIBED:
        par = seg_par[seg]
        first, count, m_start = int(par[0]), int(par[1]), int(par[2])
        k = m - m_start
        if not 0 <= k < count:
            return OK, False, False, 0.0, 0.0
        node[:] = prescribed[first + k]
        return OK, True, par[3] > 0.5 and k == count - 1, 0.0, 0.0
    # SEG_DISCONTINUITY
    if line[2] >= 0 or nbr_on:
        return OK, False, False, 0.0, 0.0
    st, got = _line_step(prm, sig_a, sig_b, side, X, Y, P, S, nb, lines[nlines - 1], ends, plus_x, plus_y,
                         plus_p, plus_psi, plus_tri, plus_nbr, plus_same_signs, line, node, prev, end, out)
    if got:
        node[0], node[1], node[2], node[3] = out[0], out[1], out[2], out[3]
    return st, got, got, out[0], out[1]


@njit(cache=True)
def _all_below(X, start, total, stop_below, lines, nlines, line_end):
    """Whether the nodes ``start .. total - 1`` all lie below ``x = stop_below`` (and a line not
    yet ended has reached it)."""
    for i in range(start, total):
        if X[i] >= stop_below:
            return False
    # a line still above the outlet must first reach it
    return not (nlines > 0 and line_end < 0 and lines[nlines - 1, 0] >= stop_below)


@njit(cache=True)
def _failed(st, m, side, x, y, stopped, X, Y, P, S, K, total, row_start, row_n0, row_lon, row_ron, rows,
            lines, nlines, line):
    """The result of a march that failed (the nodes so far, views)."""
    return (st, m, side, x, y, stopped, X[:total], Y[:total], P[:total], S[:total], K[:total],
            row_start[:rows + 1], row_n0[:rows], row_lon[:rows], row_ron[:rows], lines[:nlines], line[2],
            line[3] != 0)


@njit(cache=True)
def _generation(prm, sig_a, sig_b, m, p0, p1, prev_n0, prev_lon, prev_ron, X, Y, P, S, K, total, seg_side, seg_kind,
                seg_mlast, seg_par, prescribed, lines, nlines, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri,
                plus_nbr, plus_same_signs, line, node, prev, end, out, trim, trimmed, tol, max_iter):
    """Generation ``m`` from the previous row (nodes ``p0 .. p1 - 1``), written from ``total`` on:
    the left end node, the interior nodes, the right end node.  An end trimmed at a fold
    (``trimmed[side]``, set here) has no end node from then on: the net's edge there is the fold.

    Returns ``(status, err_side, err_x, err_y, total, n0, left_on, right_on, lines, nlines)``.
    """
    plen = p1 - p0
    n0, left_on, right_on = prev_n0 + 1, False, False
    for side in (0, 1):
        if plen == 0:
            break
        if side == 1:
            # interior nodes between the left and right boundary nodes (a characteristic boundary
            # on the right that the previous row ends on may receive the alpha lines)
            seg_r = _segment(seg_side, seg_mlast, 1, m)
            char_r = seg_r >= 0 and seg_kind[seg_r] == SEG_CHARACTERISTIC and prev_ron
            start = total
            st, total, arrived, cut, ex, ey = _interior_row(prm, sig_a, sig_b, X, Y, P, S, K, p0, plen, total,
                                                            char_r, seg_par, seg_r, trim, tol, max_iter)
            if st != OK:
                return st, 2, ex, ey, total, n0, left_on, right_on, lines, nlines
            if cut > 0:
                trimmed[0 if trim == 2 else 1] = True
            if cut > 0 and trim == 2:
                # the row starts after the fold: without its left end node, if it had one
                if n0 < prev_n0 + 1:
                    for i in range(start, total):
                        X[i - 1], Y[i - 1], P[i - 1], S[i - 1], K[i - 1] = X[i], Y[i], P[i], S[i], K[i]
                    total -= 1
                n0, left_on = prev_n0 + 1 + 2 * cut, False
            if cut > 0 and trim == 1:
                continue
            if arrived:
                right_on = True
                continue
        seg = _segment(seg_side, seg_mlast, side, m)
        if seg < 0 or trimmed[side]:
            continue
        nb = p0 if side == 0 else p1 - 1
        nbr_on = prev_lon if side == 0 else prev_ron
        st, got, on, ex, ey = _end_node(prm, sig_a, sig_b, side, m, seg, seg_kind, seg_par, prescribed, X, Y, P, S,
                                        nb, nbr_on, lines, nlines, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri,
                                        plus_nbr, plus_same_signs, line, node, prev, end, out, tol, max_iter)
        if st != OK:
            return st, side, ex, ey, total, n0, left_on, right_on, lines, nlines
        if not got:
            continue
        if seg_kind[seg] == SEG_DISCONTINUITY:
            if nlines >= lines.shape[0]:
                lines = _grow2(lines, 2 * lines.shape[0])
            lines[nlines] = out
            nlines += 1
        # the left node comes first in the row (no interior nodes yet), the right one last
        X[total], Y[total], P[total], S[total], K[total] = node[0], node[1], node[2], node[3], 1 + side
        total += 1
        if side == 0:
            n0, left_on = prev_n0 - 1, on
        else:
            right_on = on
    return OK, 0, 0.0, 0.0, total, n0, left_on, right_on, lines, nlines


@njit(cache=True)
def march_region(prm, sig_a, sig_b, fx, fy, fp, fpsi, first_left_on, first_right_on,
                 seg_side, seg_kind, seg_mlast, seg_par, prescribed,
                 line_first, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri, plus_nbr, plus_same_signs,
                 stop_below, max_generations, trim, tol, max_iter):
    """March a region generation by generation (see :func:`granflow.net.march`).

    Boundaries are segments: ``seg_side`` (0 left, 1 right), ``seg_kind`` (:data:`SEG_NONE`,
    :data:`SEG_LINE`, :data:`SEG_PRESCRIBED`, :data:`SEG_DISCONTINUITY`,
    :data:`SEG_CHARACTERISTIC`), ``seg_mlast`` (last generation served, -1 no limit) and
    ``seg_par`` (line: point, direction, psi; prescribed: first row of ``prescribed``, count,
    first generation, last-on-boundary; characteristic: a point of it, psi, step, the level
    ``x`` below which it ends).  At most one
    discontinuity, whose first node is ``line_first`` (columns :data:`LINE_COLUMNS`), which may
    end on the lines ``ends`` (point, direction, and 1 for a level it passes through: a node is
    solved on it and the line goes on; the first end it meets after that, or a node it cannot
    compute, ends it at that level: ``line_end``), with its plus side read from the net
    ``plus_*``.  With ``trim`` 1 (2) a fold ends (starts) each row where it occurs: the net's right
    (left) edge then follows the fold (see :func:`_interior_row`).  The march stops after the second consecutive row entirely below ``x = stop_below``
    (and, with a discontinuity, once the line has ended or passed below it).

    Returns ``(status, err_m, err_side, err_x, err_y, stopped, x, y, p, psi, kind, row_start,
    row_n0, row_left_on, row_right_on, line_nodes, line_end, line_family_alpha)``; ``err_side``
    is 0 left, 1 right, 2 interior.
    """
    X, Y, P, S, K, row_start, row_n0, row_lon, row_ron = _buffers(fx, fy, fp, fpsi, first_left_on, first_right_on)
    cap, rcap = X.size, row_n0.size
    lines = np.empty((256, _NLC))
    nlines = 1 if line_first.size == _NLC else 0
    if nlines:
        lines[0] = line_first
    line = np.array([-1, -1, -1, 0])  # simplex, passed, line_end, alpha (see _line_step)
    rows, total, rows_below, stopped = 1, fx.size, 0, STOP_MAX_GENERATIONS
    node, prev, end, out = np.empty(4), np.empty(4), np.zeros(4), np.empty(_NLC)
    trimmed = np.zeros(2, dtype=np.bool_)  # an end trimmed at a fold (see _generation)
    for m in range(1, max_generations + 1):
        p0, p1 = row_start[rows - 1], row_start[rows]
        if total + (p1 - p0) + 2 > cap:
            cap = max(2 * cap, total + (p1 - p0) + 2)
            X, Y, P, S, K = _grow(X, cap), _grow(Y, cap), _grow(P, cap), _grow(S, cap), _grow(K, cap)
        if rows + 1 > rcap:
            rcap *= 2
            row_start = _grow(row_start, rcap + 1)
            row_n0, row_lon, row_ron = _grow(row_n0, rcap), _grow(row_lon, rcap), _grow(row_ron, rcap)
        start = total
        st, side, ex, ey, total, n0, left_on, right_on, lines, nlines = _generation(
            prm, sig_a, sig_b, m, p0, p1, row_n0[rows - 1], row_lon[rows - 1], row_ron[rows - 1], X, Y, P, S, K,
            total, seg_side, seg_kind, seg_mlast, seg_par, prescribed, lines, nlines, ends, plus_x, plus_y, plus_p,
            plus_psi, plus_tri, plus_nbr, plus_same_signs, line, node, prev, end, out, trim, trimmed, tol,
            max_iter)
        if st != OK:
            return _failed(st, m, side, ex, ey, stopped, X, Y, P, S, K, total, row_start, row_n0, row_lon, row_ron,
                           rows, lines, nlines, line)
        if total == start:
            stopped = STOP_EXHAUSTED
            break
        row_n0[rows], row_lon[rows], row_ron[rows] = n0, left_on, right_on
        rows += 1
        row_start[rows] = total
        if stop_below == stop_below:  # not NaN: a stop level is set
            # Two rows in a row below the level: a boundary (wall, axis) takes a node every other
            # generation only, so the triangles between the last two rows cover the level next to
            # it only once both lie below (one row below can leave a strip beside the boundary).
            rows_below = rows_below + 1 if _all_below(X, start, total, stop_below, lines, nlines, line[2]) else 0
            if rows_below >= 2:
                stopped = STOP_OUTLET
                break
    return (OK, 0, 0, 0.0, 0.0, stopped, X[:total].copy(), Y[:total].copy(), P[:total].copy(), S[:total].copy(),
            K[:total].copy(), row_start[:rows + 1].copy(), row_n0[:rows].copy(), row_lon[:rows].copy(),
            row_ron[:rows].copy(), lines[:nlines].copy(), line[2], line[3] != 0)
