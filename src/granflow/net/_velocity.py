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

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)
from ._codes import GRADIENT_SINGULAR, NO_VELOCITY_CONDITION, OK, OUTSIDE_NET, VELOCITY_NOT_FINITE
from ._mesh import _row_index, interpolate, locate


#: The widest block of index space a node gradient is fitted on: ``2 MAX_REACH + 1`` square
#: (:func:`node_gradients`).  In the fully rough corner region of theta_w = 20.54, phi = 44.26,
#: phi_w = 47.29 deg, nodes in the hopper needed the 5 x 5 block from resolution 64 on (at 64, 96
#: and 128: 1, 48 and 154 nodes), nodes of the net beyond the apex the 7 x 7 block from 96 on.
MAX_REACH = 4


#: Rows of index space a node's widest block reaches on either side (``a +- MAX_REACH, b +-
#: MAX_REACH``: generations ``m +- 2 MAX_REACH``): the velocity gradients of a row are fitted once
#: the velocity of the rows this far downstream is known (:func:`march_velocity`).
ROW_REACH = 2 * MAX_REACH


@njit(cache=True)
def _block(row_start, row_n0, m, n, reach, idx):
    """The nodes of the ``(2 reach + 1)^2`` block of index space around node ``(m, n)`` (``a +-
    reach, b +- reach``, ``a`` the outer loop) into ``idx``; returns their number.  (The row
    look-up is written out: as a call it cost most of the gradient.)"""
    rows = row_start.size - 1
    count = 0
    for da in range(-reach, reach + 1):
        for db in range(-reach, reach + 1):
            mm = m + db - da
            if mm < 0 or mm >= rows:
                continue
            k2 = n + da + db - row_n0[mm]
            if k2 < 0 or (k2 & 1) != 0 or (k2 >> 1) >= row_start[mm + 1] - row_start[mm]:
                continue
            idx[count] = row_start[mm] + (k2 >> 1)
            count += 1
    return count


#: Columns of a factored fit (:func:`_factor`): the stencil size ``h``, then the Cholesky factor's
#: lower triangle row by row (``L00, L10, L11, L20, L21, L22, ...``; a plane uses the first three).
FIT_COLUMNS = 16


@njit(cache=True)
def _factor(x, y, i, idx, count, quadratic, F, row):
    """The Cholesky factor of the normal matrix of the least-squares fit at node ``i`` on the
    nodes ``idx[:count]``, into ``F[row]`` (:data:`FIT_COLUMNS`): a quadratic in ``(x, y)`` scaled
    by the stencil size ``h`` with seven nodes or more (and ``quadratic``), else a plane.  Returns
    the number of coefficients (5 or 2; 0 if the matrix is singular).

    Written out on scalars (a loop over the matrix in memory took five times as long); the
    operations and their order are those of the column-by-column factorisation."""
    h = 0.0
    for q in range(count):
        j = idx[q]
        h = max(h, (x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2)
    h = math.sqrt(h)
    if h == 0.0:
        h = 1.0
    F[row, 0] = h
    a00 = a01 = a02 = a03 = a04 = a11 = a12 = a13 = a14 = a22 = a23 = a24 = a33 = a34 = a44 = 0.0
    five = count >= 7 and quadratic
    for q in range(count):
        j = idx[q]
        c0, c1 = (x[j] - x[i]) / h, (y[j] - y[i]) / h
        a00 += c0 * c0
        a01 += c0 * c1
        a11 += c1 * c1
        if five:
            c2, c3, c4 = c0 * c0, c0 * c1, c1 * c1
            a02 += c0 * c2
            a03 += c0 * c3
            a04 += c0 * c4
            a12 += c1 * c2
            a13 += c1 * c3
            a14 += c1 * c4
            a22 += c2 * c2
            a23 += c2 * c3
            a24 += c2 * c4
            a33 += c3 * c3
            a34 += c3 * c4
            a44 += c4 * c4
    if a00 <= 1e-13:
        return 0
    l00 = math.sqrt(a00)
    l10 = a01 / l00
    d = a11 - l10 * l10
    if d <= 1e-13:
        return 0
    l11 = math.sqrt(d)
    F[row, 1], F[row, 2], F[row, 3] = l00, l10, l11
    if not five:
        return 2
    l20, l30, l40 = a02 / l00, a03 / l00, a04 / l00
    l21, l31, l41 = (a12 - l20 * l10) / l11, (a13 - l30 * l10) / l11, (a14 - l40 * l10) / l11
    d = a22 - l20 * l20 - l21 * l21
    if d <= 1e-13:
        return 0
    l22 = math.sqrt(d)
    l32, l42 = (a23 - l30 * l20 - l31 * l21) / l22, (a24 - l40 * l20 - l41 * l21) / l22
    d = a33 - l30 * l30 - l31 * l31 - l32 * l32
    if d <= 1e-13:
        return 0
    l33 = math.sqrt(d)
    l43 = (a34 - l40 * l30 - l41 * l31 - l42 * l32) / l33
    d = a44 - l40 * l40 - l41 * l41 - l42 * l42 - l43 * l43
    if d <= 1e-13:
        return 0
    l44 = math.sqrt(d)
    F[row, 4], F[row, 5], F[row, 6] = l20, l21, l22
    F[row, 7], F[row, 8], F[row, 9], F[row, 10] = l30, l31, l32, l33
    F[row, 11], F[row, 12], F[row, 13], F[row, 14], F[row, 15] = l40, l41, l42, l43, l44
    return 5


@njit(cache=True)
def _gradient(x, y, f, i, idx, count, nc, F, row):
    """``(f_x, f_y)`` at node ``i`` from the fit factored in ``F[row]`` (:func:`_factor`): the
    normal equations' right-hand side, then forward and back substitution."""
    h = F[row, 0]
    r0 = r1 = r2 = r3 = r4 = 0.0
    for q in range(count):
        j = idx[q]
        c0, c1 = (x[j] - x[i]) / h, (y[j] - y[i]) / h
        df = f[j] - f[i]
        r0 += c0 * df
        r1 += c1 * df
        if nc == 5:
            r2 += (c0 * c0) * df
            r3 += (c0 * c1) * df
            r4 += (c1 * c1) * df
    l00, l10, l11 = F[row, 1], F[row, 2], F[row, 3]
    z0 = r0 / l00
    z1 = (r1 - l10 * z0) / l11
    if nc == 2:
        g1 = z1 / l11
        return (z0 - l10 * g1) / l00 / h, g1 / h
    l20, l21, l22 = F[row, 4], F[row, 5], F[row, 6]
    l30, l31, l32, l33 = F[row, 7], F[row, 8], F[row, 9], F[row, 10]
    l40, l41, l42, l43, l44 = F[row, 11], F[row, 12], F[row, 13], F[row, 14], F[row, 15]
    z2 = (r2 - l20 * z0 - l21 * z1) / l22
    z3 = (r3 - l30 * z0 - l31 * z1 - l32 * z2) / l33
    z4 = (r4 - l40 * z0 - l41 * z1 - l42 * z2 - l43 * z3) / l44
    g4 = z4 / l44
    g3 = (z3 - l43 * g4) / l33
    g2 = (z2 - l32 * g3 - l42 * g4) / l22
    g1 = (z1 - l21 * g2 - l31 * g3 - l41 * g4) / l11
    g0 = (z0 - l10 * g1 - l20 * g2 - l30 * g3 - l40 * g4) / l00
    return g0 / h, g1 / h


@njit(cache=True)
def _node_fit(x, y, row_start, row_n0, m, i, idx, F, row):
    """The fit of node ``i`` (generation ``m``): the 3 x 3 block of index space when it holds
    seven nodes, else the next wider one, a quadratic where the block is not too flat for it,
    else a plane (see :func:`node_gradients`).  Returns ``(count, nc, reach)``, ``nc`` 0 if every
    block is singular; the factor is in ``F[row]`` and the block (of that reach) in ``idx[:count]``."""
    n = row_n0[m] + 2 * (i - row_start[m])
    for reach in range(1, MAX_REACH + 1):
        count = _block(row_start, row_n0, m, n, reach, idx)
        if count < 7 and reach == 1:
            continue
        # A stencil too flat for a quadratic (the nodes crowd along one family next to a wall
        # that is the envelope of the other, granflow.net.corner): a plane, first order.
        nc = _factor(x, y, i, idx, count, True, F, row)
        if nc == 0:
            nc = _factor(x, y, i, idx, count, False, F, row)
        if nc > 0:
            return count, nc, reach
    return 0, 0, 0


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
    farther from the wall, fits instead.  One factorisation serves every field.  Returns
    ``(gx, gy, bad)``, arrays ``(k, nodes)``; ``bad`` is the first node whose fits are all
    singular, or -1.
    """
    total = x.size
    nf = fields.shape[0]
    gx = np.full((nf, total), np.nan)
    gy = np.full((nf, total), np.nan)
    idx = np.empty((2 * MAX_REACH + 1) ** 2, dtype=np.int64)
    F = np.empty((1, FIT_COLUMNS))
    for m in range(row_start.size - 1):
        for i in range(row_start[m], row_start[m + 1]):
            if not at[i]:
                continue
            count, nc, _ = _node_fit(x, y, row_start, row_n0, m, i, idx, F, 0)
            if nc == 0:
                return gx, gy, i
            for f in range(nf):
                gx[f, i], gy[f, i] = _gradient(x, y, fields[f], i, idx, count, nc, F, 0)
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
def _march_row(x, y, psi, kind, row_start, row_n0, gx, gy, u, v, m, eps, s_phi, hoop, sig_a, sig_b,
               left_kind, left_dir, right_kind, right_dir, normals, after_dir, plus_x, plus_y, plus_u, plus_v,
               plus_tri, plus_nbr, plus_values, count, simplex):
    """The velocity of the nodes of generation ``m`` (see :func:`march_velocity`).  Returns
    ``(status, where, count, simplex)``: the line nodes used so far and the last upstream triangle."""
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
            return NO_VELOCITY_CONDITION, i, count, simplex
        src = prev_base + (n + (1 if left else -1) - pn0) // 2
        # a left boundary receives a beta characteristic, a right one an alpha characteristic
        cx, cy, rhs = _velocity_relation(x, y, psi, gx, gy, u, v, src, i, not left,
                                         sig_b if left else sig_a, eps, s_phi, hoop)
        if bkind == 1 or (count >= normals.shape[0] and (after_dir[0] != 0.0 or after_dir[1] != 0.0)):
            # slip along the boundary (a jump boundary's nodes used up: the boundary after it)
            if bkind == 1:
                wx, wy = (left_dir[0], left_dir[1]) if left else (right_dir[0], right_dir[1])
            else:
                wx, wy = after_dir[0], after_dir[1]
            t = rhs / (cx * wx + cy * wy)
            u[i], v[i] = t * wx, t * wy
            continue
        if count >= normals.shape[0]:
            return NO_VELOCITY_CONDITION, i, count, simplex
        nx, ny = normals[count, 0], normals[count, 1]
        found = locate(plus_x, plus_y, plus_tri, plus_nbr, x[i], y[i], simplex)
        if found == -1:
            return OUTSIDE_NET, i, count, simplex
        simplex = found if found >= 0 else -2 - found
        up, vp = interpolate(plus_x, plus_y, plus_u, plus_v, plus_tri, simplex, x[i], y[i])
        plus_values[count, 0], plus_values[count, 1] = up, vp
        count += 1
        # n . U = n . U+ (mass), and the arriving characteristic's relation
        det = cx * ny - cy * nx
        flux = nx * up + ny * vp
        u[i] = (rhs * ny - cy * flux) / det
        v[i] = (cx * flux - rhs * nx) / det
        if count == normals.shape[0] and after_dir[2] > 0.5:
            # the line's last node lies on the boundary after it (a vertex): the velocity jump the
            # line carries is reflected along the other family, across which the velocity normal to
            # it is continuous, and the velocity slides along the boundary there
            chi = psi[i] - eps if left else psi[i] + eps
            mx, my = math.sin(chi), -math.cos(chi)
            t = (mx * u[i] + my * v[i]) / (mx * after_dir[0] + my * after_dir[1])
            u[i], v[i] = t * after_dir[0], t * after_dir[1]
    return OK, -1, count, simplex


@njit(cache=True)
def _fit_row(x, y, psi, row_start, row_n0, m, fit_psi, at, gx, gy, F, fit_nc, fit_reach, width, idx):
    """Factor the fits of generation ``m`` into its slot of the ring ``F`` (the nodes that need
    one: every node if ``fit_psi``, else those ``at``), and with ``fit_psi`` the gradient of
    ``psi`` there.  Returns the first node whose fits are all singular, or -1."""
    slot = (m % (ROW_REACH + 1)) * width
    for i in range(row_start[m], row_start[m + 1]):
        pos = slot + i - row_start[m]
        fit_nc[pos] = 0
        if not (fit_psi or at[i]):
            continue
        count, nc, reach = _node_fit(x, y, row_start, row_n0, m, i, idx, F, pos)
        if nc == 0:
            return i
        fit_nc[pos], fit_reach[pos] = nc, reach
        if fit_psi:
            gx[i], gy[i] = _gradient(x, y, psi, i, idx, count, nc, F, pos)
    return -1


@njit(cache=True)
def _velocity_gradient_row(x, y, u, v, row_start, row_n0, m, at, F, fit_nc, fit_reach, width, idx, grad):
    """The gradients of ``u`` and ``v`` at the nodes ``at`` of generation ``m`` from the fits
    factored in the ring (:func:`_fit_row`) into ``grad`` (``u_x, u_y, v_x, v_y``).  Returns the
    first such node without a fit, or -1."""
    slot = (m % (ROW_REACH + 1)) * width
    for i in range(row_start[m], row_start[m + 1]):
        if not at[i]:
            continue
        pos = slot + i - row_start[m]
        nc = fit_nc[pos]
        if nc == 0:
            return i
        count = _block(row_start, row_n0, m, row_n0[m] + 2 * (i - row_start[m]), fit_reach[pos], idx)
        grad[0, i], grad[1, i] = _gradient(x, y, u, i, idx, count, nc, F, pos)
        grad[2, i], grad[3, i] = _gradient(x, y, v, i, idx, count, nc, F, pos)
    return -1


@njit(cache=True)
def march_velocity(x, y, psi, kind, row_start, row_n0, gx, gy, fit_psi, at, u0, v0, phi, sig_a, sig_b,
                   left_kind, left_dir, right_kind, right_dir, normals, after_dir,
                   plus_x, plus_y, plus_u, plus_v, plus_tri, plus_nbr, axisymmetric):
    """Velocity at every node of a net from its first row and its boundaries, with the velocity
    gradients at the nodes ``at``: one least-squares fit per node serves ``psi``, ``u`` and ``v``.

    A boundary kind is 0 (none), 1 (slip along ``*_dir``: wall, axis) or 2 (a discontinuity:
    normal velocity continuous with the plus side read from ``plus_*``, ``normals[k]`` the line
    normal at its ``k``-th node after the first; once they are used up, slip along ``after_dir[:2]``
    if it is not zero: the boundary the discontinuity ends on, on which its last node lies if
    ``after_dir[2]`` is 1).  ``axisymmetric`` adds the hoop
    strain rate to the incompressibility (``y`` the distance from the axis).  With ``fit_psi`` the gradient
    of ``psi`` is fitted into ``gx, gy`` (:func:`node_gradients`) generation by generation just
    before the velocity there needs it; else ``gx, gy`` hold it already (an exact field).  The
    fits of a generation are kept in a ring of ``ROW_REACH + 1`` generations until the velocity
    of the last generation their blocks reach is known, and then give the velocity gradients.

    Returns ``(u, v, grad, plus_values, status, where)``: ``grad`` ``(4, nodes)`` the gradients
    ``u_x, u_y, v_x, v_y`` (NaN off ``at``), ``plus_values[k]`` the plus-side velocity at line
    node ``k + 1``.  A node whose fits are all singular is reported before any velocity failure
    when ``psi`` is fitted (``GRADIENT_SINGULAR``), after the velocity otherwise.
    """
    total, rows = x.size, row_start.size - 1
    hoop = 0.5 * math.cos(phi) if axisymmetric else 0.0
    eps, s_phi = 0.25 * math.pi + 0.5 * phi, math.sin(phi)
    u, v = np.empty(total), np.empty(total)
    u[:row_start[1]], v[:row_start[1]] = u0, v0
    grad = np.full((4, total), np.nan)
    plus_values = np.zeros((normals.shape[0], 2))
    width = 1
    for m in range(rows):
        width = max(width, row_start[m + 1] - row_start[m])
    F = np.empty(((ROW_REACH + 1) * width, FIT_COLUMNS))
    fit_nc = np.zeros((ROW_REACH + 1) * width, dtype=np.int8)
    fit_reach = np.zeros((ROW_REACH + 1) * width, dtype=np.int8)
    idx = np.empty((2 * MAX_REACH + 1) ** 2, dtype=np.int64)
    count = simplex = 0
    status, where, no_fit = OK, -1, -1
    for m in range(rows):
        bad = _fit_row(x, y, psi, row_start, row_n0, m, fit_psi, at, gx, gy, F, fit_nc, fit_reach, width, idx)
        if bad >= 0 and fit_psi:
            return u, v, grad, plus_values, GRADIENT_SINGULAR, bad
        if status != OK:
            continue  # (the fits of psi go on: a singular one is reported first)
        if m >= 1:
            status, where, count, simplex = _march_row(
                x, y, psi, kind, row_start, row_n0, gx, gy, u, v, m, eps, s_phi, hoop, sig_a, sig_b, left_kind,
                left_dir, right_kind, right_dir, normals, after_dir, plus_x, plus_y, plus_u, plus_v, plus_tri,
                plus_nbr, plus_values, count, simplex)
        if m >= ROW_REACH and status == OK and no_fit < 0:
            no_fit = _velocity_gradient_row(x, y, u, v, row_start, row_n0, m - ROW_REACH, at, F, fit_nc,
                                            fit_reach, width, idx, grad)
    if status != OK:
        return u, v, grad, plus_values, status, where
    for i in range(total):
        if not (math.isfinite(u[i]) and math.isfinite(v[i])):
            return u, v, grad, plus_values, VELOCITY_NOT_FINITE, i
    for m in range(max(rows - ROW_REACH, 0), rows):
        if no_fit < 0:
            no_fit = _velocity_gradient_row(x, y, u, v, row_start, row_n0, m, at, F, fit_nc, fit_reach, width,
                                            idx, grad)
    if no_fit >= 0:
        return u, v, grad, plus_values, GRADIENT_SINGULAR, no_fit
    return u, v, grad, plus_values[:count].copy(), OK, -1
