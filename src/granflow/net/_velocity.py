"""Compiled node gradients and the velocity march (double shearing, eqs. 10-11).

Local least-squares quadratics in index space give the gradients of node fields (the
gradient of ``psi`` enters the velocity relations); the velocity is then marched over a
computed stress net from its first row and its boundaries (:mod:`granflow.net.velocity` is the
Python interface).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._codes import NO_VELOCITY_CONDITION, OK, OUTSIDE_NET, VELOCITY_NOT_FINITE
from ._mesh import _row_index, interpolate, locate


#: The widest block of index space a node gradient is fitted on: ``2 MAX_REACH + 1`` square
#: (:func:`node_gradients`).  In the fully rough corner region of theta_w = 20.54, phi = 44.26,
#: phi_w = 47.29 deg, nodes in the hopper needed the 5 x 5 block from resolution 64 on (at 64, 96
#: and 128: 1, 48 and 154 nodes), nodes of the net beyond the apex the 7 x 7 block from 96 on.
MAX_REACH = 4


@njit(cache=True)
def _fit(x, y, fields, i, idx, count, A, rhs, col, gx, gy, quadratic):
    """Least-squares gradients of ``fields`` at node ``i`` from the nodes ``idx[:count]``.

    A quadratic in ``(x, y)`` (scaled by the stencil size ``h``) with seven nodes or more (and
    ``quadratic``), else a plane; one normal matrix serves every field.  Writes ``gx[:, i], gy[:, i]``.
    """
    h = 0.0
    for q in range(count):
        j = idx[q]
        h = max(h, (x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2)
    h = math.sqrt(h)
    if h == 0.0:
        h = 1.0
    nc = 5 if count >= 7 and quadratic else 2
    nf = fields.shape[0]
    for r in range(nc):
        for c in range(nc):
            A[r, c] = 0.0
        for f in range(nf):
            rhs[f, r] = 0.0
    for q in range(count):
        j = idx[q]
        X, Yv = (x[j] - x[i]) / h, (y[j] - y[i]) / h
        col[0], col[1], col[2], col[3], col[4] = X, Yv, X * X, X * Yv, Yv * Yv
        for r in range(nc):
            cr = col[r]
            for c in range(r, nc):
                A[r, c] += cr * col[c]
            for f in range(nf):
                rhs[f, r] += cr * (fields[f, j] - fields[f, i])
    for r in range(nc):
        for c in range(r):
            A[r, c] = A[c, r]
    # Cholesky factorisation of the (symmetric positive definite) normal matrix
    for c in range(nc):
        d = A[c, c]
        for k in range(c):
            d -= A[c, k] * A[c, k]
        if d <= 1e-13:
            return False
        d = math.sqrt(d)
        A[c, c] = d
        for r in range(c + 1, nc):
            s = A[r, c]
            for k in range(c):
                s -= A[r, k] * A[c, k]
            A[r, c] = s / d
    for f in range(nf):
        for r in range(nc):  # forward: L z = rhs
            s = rhs[f, r]
            for k in range(r):
                s -= A[r, k] * rhs[f, k]
            rhs[f, r] = s / A[r, r]
        for r in range(nc - 1, -1, -1):  # backward: L^T g = z
            s = rhs[f, r]
            for k in range(r + 1, nc):
                s -= A[k, r] * rhs[f, k]
            rhs[f, r] = s / A[r, r]
        gx[f, i] = rhs[f, 0] / h
        gy[f, i] = rhs[f, 1] / h
    return True


@njit(cache=True)
def _block(row_start, row_n0, m, n, reach, idx):
    """The nodes of the ``(2 reach + 1)^2`` block of index space around node ``(m, n)`` (``a +-
    reach, b +- reach``) into ``idx``; returns their number."""
    count = 0
    for da in range(-reach, reach + 1):
        for db in range(-reach, reach + 1):
            j = _row_index(row_start, row_n0, m + db - da, n + da + db)
            if j >= 0:
                idx[count] = j
                count += 1
    return count


@njit(cache=True)
def node_gradients(x, y, fields, row_start, row_n0, at):
    """Gradients of the node fields ``fields[k]`` at the nodes where ``at`` is true (see
    :func:`granflow.net.velocity.psi_gradient`; NaN at the others).

    The 3 x 3 block of index space around a node (``a +- 1, b +- 1``: generations ``m - 2 ..
    m + 2``) fits a quadratic when it holds at least seven nodes, else the 5 x 5 block does
    (one-sided at the edges), else a plane.  A block whose nodes lie on one straight line to
    round-off fits neither: deep in the layer where the lines of one family crowd onto the wall
    that is their envelope (:mod:`granflow.net.corner`), neighbouring lines of that family meet
    a line of the other at one point, and the block holds a few points along the wall.  The
    next wider block (up to ``2 MAX_REACH + 1`` square), which reaches lines of that family
    farther from the wall, fits instead.  Returns ``(gx, gy, bad)``, arrays ``(k, nodes)``;
    ``bad`` is the first node whose fits are all singular, or -1.
    """
    total = x.size
    nf = fields.shape[0]
    gx = np.full((nf, total), np.nan)
    gy = np.full((nf, total), np.nan)
    idx = np.empty((2 * MAX_REACH + 1) ** 2, dtype=np.int64)
    A = np.empty((5, 5))
    rhs = np.empty((nf, 5))
    col = np.empty(5)
    rows = row_start.size - 1
    for m in range(rows):
        for i in range(row_start[m], row_start[m + 1]):
            if not at[i]:
                continue
            n = row_n0[m] + 2 * (i - row_start[m])
            done = False
            for reach in range(1, MAX_REACH + 1):
                count = _block(row_start, row_n0, m, n, reach, idx)
                if count < 7 and reach == 1:
                    continue
                # A stencil too flat for a quadratic (the nodes crowd along one family next to a
                # wall that is the envelope of the other, granflow.net.corner): a plane, first order.
                if (_fit(x, y, fields, i, idx, count, A, rhs, col, gx, gy, True)
                        or _fit(x, y, fields, i, idx, count, A, rhs, col, gx, gy, False)):
                    done = True
                    break
            if not done:
                return gx, gy, i
    return gx, gy, -1


@njit(cache=True)
def _velocity_relation(x, y, psi, gx, gy, u, v, src, dst, alpha, sig, eps, s_phi, hoop):
    """``(c_x, c_y, rhs)`` of ``c . U_dst = rhs`` on the chord src -> dst (see :mod:`granflow.net.velocity`).

    Along alpha ``n_beta . dU = [sin(phi) (U . grad psi) - h v / y] ds``, along beta
    ``n_alpha . dU = [sin(phi) (U . grad psi) + h v / y] ds``, trapezoidal on the chord; ``h`` is
    ``cos(phi)/2`` in axisymmetry (the hoop strain rate ``v/y`` in the incompressibility) and 0
    in plane strain, with ``v / y`` taken at the chord's midpoint (finite at the axis).
    """
    psi_bar = 0.5 * (psi[src] + psi[dst])
    if alpha:
        nx, ny = math.sin(psi_bar + eps), -math.cos(psi_bar + eps)
    else:
        nx, ny = math.sin(psi_bar - eps), -math.cos(psi_bar - eps)
    length = math.hypot(x[dst] - x[src], y[dst] - y[src])
    k = 0.5 * s_phi * sig * length
    ga_x, ga_y = 0.5 * (gx[src] + gx[dst]), 0.5 * (gy[src] + gy[dst])
    w = 0.0
    if hoop != 0.0:
        w = hoop * sig * length / (y[src] + y[dst])
        if not alpha:
            w = -w
    return (nx - k * ga_x, ny - k * ga_y + w,
            nx * u[src] + ny * v[src] + k * (ga_x * u[src] + ga_y * v[src]) - w * v[src])


@njit(cache=True)
def march_velocity(x, y, psi, kind, row_start, row_n0, gx, gy, u0, v0, phi, sig_a, sig_b,
                   left_kind, left_dir, right_kind, right_dir, normals,
                   plus_x, plus_y, plus_u, plus_v, plus_tri, plus_nbr, axisymmetric):
    """Velocity at every node of a net from its first row and its boundaries.

    A boundary kind is 0 (none), 1 (slip along ``*_dir``: wall, axis) or 2 (a discontinuity:
    normal velocity continuous with the plus side read from ``plus_*``, ``normals[k]`` the line
    normal at its ``k``-th node after the first).  ``axisymmetric`` adds the hoop strain rate
    to the incompressibility (``y`` the distance from the axis).  Returns ``(u, v,
    plus_values, status, where)``: ``plus_values[k]`` the plus-side velocity at line node ``k + 1``.
    """
    total = x.size
    hoop = 0.5 * math.cos(phi) if axisymmetric else 0.0
    u = np.empty(total)
    v = np.empty(total)
    eps = 0.25 * math.pi + 0.5 * phi
    s_phi = math.sin(phi)
    n_first = row_start[1]
    u[:n_first] = u0
    v[:n_first] = v0
    plus_values = np.zeros((normals.shape[0], 2))
    count = 0
    simplex = 0
    rows = row_start.size - 1
    for m in range(1, rows):
        base, prev_base = row_start[m], row_start[m - 1]
        n0, pn0 = row_n0[m], row_n0[m - 1]
        for i in range(base, row_start[m + 1]):
            n = n0 + 2 * (i - base)
            if kind[i] == 0:
                ia = prev_base + (n - 1 - pn0) // 2
                ib = prev_base + (n + 1 - pn0) // 2
                ax, ay, ar = _velocity_relation(x, y, psi, gx, gy, u, v, ia, i, True, sig_a, eps, s_phi, hoop)
                bx, by, br = _velocity_relation(x, y, psi, gx, gy, u, v, ib, i, False, sig_b, eps, s_phi, hoop)
                det = ax * by - ay * bx
                u[i] = (ar * by - ay * br) / det
                v[i] = (ax * br - ar * bx) / det
                continue
            left = kind[i] == 1
            bkind = left_kind if left else right_kind
            if bkind == 0:
                return u, v, plus_values, NO_VELOCITY_CONDITION, i
            src = prev_base + (n + (1 if left else -1) - pn0) // 2
            # a left boundary receives a beta characteristic, a right one an alpha characteristic
            cx, cy, rhs = _velocity_relation(x, y, psi, gx, gy, u, v, src, i, not left,
                                             sig_b if left else sig_a, eps, s_phi, hoop)
            if bkind == 1:
                wx, wy = (left_dir[0], left_dir[1]) if left else (right_dir[0], right_dir[1])
                t = rhs / (cx * wx + cy * wy)
                u[i], v[i] = t * wx, t * wy
                continue
            if count >= normals.shape[0]:
                return u, v, plus_values, NO_VELOCITY_CONDITION, i
            nx, ny = normals[count, 0], normals[count, 1]
            found = locate(plus_x, plus_y, plus_tri, plus_nbr, x[i], y[i], simplex)
            if found == -1:
                return u, v, plus_values, OUTSIDE_NET, i
            simplex = found if found >= 0 else -2 - found
            up, vp = interpolate(plus_x, plus_y, plus_u, plus_v, plus_tri, simplex, x[i], y[i])
            plus_values[count, 0], plus_values[count, 1] = up, vp
            count += 1
            # n . U = n . U+ (mass), and the arriving characteristic's relation
            det = cx * ny - cy * nx
            flux = nx * up + ny * vp
            u[i] = (rhs * ny - cy * flux) / det
            v[i] = (cx * flux - rhs * nx) / det
    for i in range(total):
        if not (math.isfinite(u[i]) and math.isfinite(v[i])):
            return u, v, plus_values, VELOCITY_NOT_FINITE, i
    return u, v, plus_values[:count].copy(), OK, -1
