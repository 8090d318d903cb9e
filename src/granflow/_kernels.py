"""Compiled kernels of the characteristic net (numba, cached on disk).

Everything that runs once per node lives here, as plain scalar functions compiled with
``numba.njit(cache=True)``: the unit processes (interior node, boundary node, discontinuity
node), the march of one region generation by generation, the piecewise-linear reader of a net
(triangles of the net itself, located by walking), the least-squares node gradients and the
velocity march.  The Python modules (:mod:`granflow.unitprocess`, :mod:`granflow.net`,
:mod:`granflow.interpolate`, :mod:`granflow.velocity`) hold the documented interfaces and turn
the status codes returned here into granflow's exceptions; the scalar formulas are the ones
their docstrings state.

Law parameters.  The material law enters through the array ``prm`` built by
:meth:`granflow.physics.CoulombLaw.kernel_parameters`:
``prm = (eps, 2 tan(phi), rho g / cos(phi), phi, hoop_alpha (2), hoop_beta (2))``, the hoop
coefficients of the axisymmetric law (zero in plane strain).

Nets.  A net is stored flat, generation after generation: ``row_start[m]:row_start[m + 1]`` are
the nodes of generation ``m``, whose ``n`` indices are ``row_n0[m], row_n0[m] + 2, ...``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# --- status codes (translated into exceptions by the Python layer) -----------------------------
OK = 0
INTERIOR_NO_CONVERGENCE = 1
INTERIOR_NOT_FINITE = 2
CROSSING_ALPHA = 3
CROSSING_BETA = 4
BOUNDARY_ALONG = 5
BOUNDARY_LEAVES = 6
BOUNDARY_NO_CONVERGENCE = 7
BOUNDARY_NOT_FINITE = 8
LINE_NO_INTERSECTION = 9
LINE_DEGENERATE_JACOBIAN = 10
LINE_SINGULAR_JACOBIAN = 11
LINE_SEARCH_FAILED = 12
LINE_NO_CONVERGENCE = 13
LINE_TURNS_BACK = 14
LINE_FROM_DOWNSTREAM = 15
LINE_NEGATIVE_PRESSURE = 16
LINE_TYPE = 17
OUTSIDE_NET = 18
GRADIENT_SINGULAR = 19
VELOCITY_NOT_FINITE = 20
NO_VELOCITY_CONDITION = 21

# --- stop reasons of a march ------------------------------------------------------------------
STOP_MAX_GENERATIONS = 0
STOP_EXHAUSTED = 1
STOP_OUTLET = 2

# --- boundary segment kinds -------------------------------------------------------------------
SEG_NONE = 0
SEG_LINE = 1
SEG_PRESCRIBED = 2
SEG_DISCONTINUITY = 3
SEG_CHARACTERISTIC = 4

#: Columns of the line-node table written by the march.
LINE_COLUMNS = ("x", "y", "p_minus", "psi_minus", "eta", "p_plus", "psi_plus", "chord_x", "chord_y",
                "type_margin", "lam", "mu")
_NLC = len(LINE_COLUMNS)

_BIG = 1e300


# ----------------------------------------------------------------------------------------------
# Material law: the source terms of the stress compatibility relations (eqs. 8-9)
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def _hoop(y, p, psi, c_sin, c_cos):
    """The axisymmetric hoop term ``p (c_sin sin psi + c_cos cos psi) / y`` (0 on the axis itself).

    See :func:`granflow.physics.hoop_source`: at a chord midpoint off the axis it is the secant of
    the limit ``d psi / d y`` on the axis; a chord lying on the axis has zero length.
    """
    if y == 0.0:
        return 0.0
    return p * (c_sin * math.sin(psi) + c_cos * math.cos(psi)) / y


@njit(cache=True)
def alpha_source(prm, x, y, p, psi):
    """``S_alpha`` in ``dp + 2 p tan(phi) dpsi = S_alpha ds``: ``-(rho g/cos phi) sin(psi + eps)`` plus the hoop term."""
    s = -prm[2] * math.sin(psi + prm[0])
    if prm[4] != 0.0 or prm[5] != 0.0:
        s += _hoop(y, p, psi, prm[4], prm[5])
    return s


@njit(cache=True)
def beta_source(prm, x, y, p, psi):
    """``S_beta`` in ``dp - 2 p tan(phi) dpsi = S_beta ds``: ``(rho g/cos phi) sin(psi - eps)`` plus the hoop term."""
    s = prm[2] * math.sin(psi - prm[0])
    if prm[6] != 0.0 or prm[7] != 0.0:
        s += _hoop(y, p, psi, prm[6], prm[7])
    return s


# ----------------------------------------------------------------------------------------------
# Unit processes
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def interior_node(prm, sig_a, sig_b, xa, ya, pa, psia, xb, yb, pb, psib, tol, max_iter):
    """Node C from its alpha neighbour A and beta neighbour B (see :func:`granflow.unitprocess.interior_nodes`).

    Returns ``(x, y, p, psi, l_A, l_B, status)``.
    """
    eps = prm[0]
    two_t = prm[1]
    psi_ma, psi_mb, p_ma, p_mb = psia, psib, pa, pb
    dx, dy = xb - xa, yb - ya
    psic = 0.0
    pc = 0.0
    xc, yc, la, lb = xa, ya, 0.0, 0.0
    converged = False
    for it in range(max_iter):
        ca, sa = sig_a * math.cos(psi_ma - eps), sig_a * math.sin(psi_ma - eps)
        cb, sb = sig_b * math.cos(psi_mb + eps), sig_b * math.sin(psi_mb + eps)
        det = cb * sa - ca * sb
        la = (cb * dy - sb * dx) / det
        lb = (ca * dy - sa * dx) / det
        xc = xa + la * ca
        yc = ya + la * sa
        src_a = alpha_source(prm, 0.5 * (xa + xc), 0.5 * (ya + yc), p_ma, psi_ma)
        src_b = beta_source(prm, 0.5 * (xb + xc), 0.5 * (yb + yc), p_mb, psi_mb)
        ra = pa + two_t * p_ma * psia + src_a * sig_a * la
        rb = pb - two_t * p_mb * psib + src_b * sig_b * lb
        p_sum = p_ma + p_mb
        if p_sum <= 1e-300:
            # both neighbours unloaded (a free surface): the relations do not fix psi in the
            # predictor; take the mean psi and let the corrector, with p_C > 0, decide
            psi_new = 0.5 * (psia + psib)
            p_new = 0.5 * (ra + rb)
        else:
            psi_new = (ra - rb) / (two_t * p_sum)
            p_new = ra - two_t * p_ma * psi_new
        scale = max(abs(pa), abs(pb), abs(p_new), 1e-300)
        change = _BIG
        if it > 0:
            change = max(abs(psi_new - psic), abs(p_new - pc) / scale)
        psic, pc = psi_new, p_new
        psi_ma, psi_mb = 0.5 * (psia + psic), 0.5 * (psib + psic)
        p_ma, p_mb = 0.5 * (pa + pc), 0.5 * (pb + pc)
        if change < tol:
            converged = True
            break
    if not converged:
        return xc, yc, pc, psic, la, lb, INTERIOR_NO_CONVERGENCE
    if not (math.isfinite(pc) and math.isfinite(psic) and math.isfinite(xc) and math.isfinite(yc)):
        return xc, yc, pc, psic, la, lb, INTERIOR_NOT_FINITE
    if la <= 0.0:
        return xc, yc, pc, psic, la, lb, CROSSING_ALPHA
    if lb <= 0.0:
        return xc, yc, pc, psic, la, lb, CROSSING_BETA
    return xc, yc, pc, psic, la, lb, OK


@njit(cache=True)
def _relation_node(prm, sigma, alpha, x0, y0, p0, psi0, xc, yc, psi_c, length, tol, max_iter):
    """``p`` at a node ``C`` of known position and ``psi`` from its neighbour ``0`` on one characteristic.

    The compatibility relation of the family (``alpha`` True: eq. 8, else eq. 9) integrated by the
    trapezoidal rule on the straight chord ``0 -> C`` of length ``length`` (downstream sign
    ``sigma``), iterated for the source's mean pressure.  Shared by every node whose position and
    ``psi`` the boundary fixes: the wall node of an arriving characteristic and the node of a
    characteristic wall.  Returns ``(p, status)``.
    """
    sign = 1.0 if alpha else -1.0
    two_t = prm[1]
    psi_bar = 0.5 * (psi0 + psi_c)
    dpsi = psi_c - psi0
    pc = p0
    for _ in range(max_iter):
        p_bar = 0.5 * (p0 + pc)
        if alpha:
            src = alpha_source(prm, 0.5 * (x0 + xc), 0.5 * (y0 + yc), p_bar, psi_bar)
        else:
            src = beta_source(prm, 0.5 * (x0 + xc), 0.5 * (y0 + yc), p_bar, psi_bar)
        # p_C - p_0 + sign 2 tan(phi) (p_0 + p_C)/2 (psi_C - psi_0) = S sigma l
        p_new = (p0 * (1.0 - sign * 0.5 * two_t * dpsi) + src * sigma * length) / (1.0 + sign * 0.5 * two_t * dpsi)
        done = abs(p_new - pc) <= tol * max(abs(p_new), abs(p0), 1e-300)
        pc = p_new
        if done:
            if not math.isfinite(pc):
                return pc, BOUNDARY_NOT_FINITE
            return pc, OK
    return pc, BOUNDARY_NO_CONVERGENCE


@njit(cache=True)
def boundary_node(prm, sigma, alpha, x0, y0, p0, psi0, px, py, wx, wy, psi_c, tol, max_iter):
    """Node on a straight boundary with prescribed ``psi`` (see :func:`granflow.unitprocess.boundary_node`).

    ``alpha`` is True when the arriving characteristic is an alpha line.
    Returns ``(x, y, p, psi, status)``.
    """
    eps = prm[0] if alpha else -prm[0]
    psi_bar = 0.5 * (psi0 + psi_c)
    c, s = sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps)
    det = wx * s - c * wy
    if abs(det) < 1e-12:
        return x0, y0, p0, psi_c, BOUNDARY_ALONG
    qx, qy = px - x0, py - y0
    length = (wx * qy - wy * qx) / det
    if length <= 0.0:
        return x0, y0, p0, psi_c, BOUNDARY_LEAVES
    # the node is placed on the boundary line itself (exactly on the axis, say)
    along = (c * qy - s * qx) / det
    xc, yc = px + along * wx, py + along * wy
    pc, st = _relation_node(prm, sigma, alpha, x0, y0, p0, psi0, xc, yc, psi_c, length, tol, max_iter)
    return xc, yc, pc, psi_c, st


@njit(cache=True)
def characteristic_node(prm, sigma, alpha, x0, y0, p0, psi0, vx, vy, psi_c, step, tol, max_iter):
    """Next node on a boundary that is itself a characteristic (a fully rough wall: an alpha line).

    On a straight boundary whose prescribed ``psi_c`` makes it a characteristic of the family
    the boundary receives (alpha at a right end), the boundary nodes are Goursat data: each lies
    ``step`` downstream along the boundary of the previous one, ``0``, and takes ``p`` from the
    family's relation along the boundary itself (:func:`_relation_node`; ``psi`` constant, so
    ``dp = S ds``).  The boundary's direction is the characteristic's own,
    ``sigma (cos(psi_c -+ eps), sin(psi_c -+ eps))``, and the node is placed on the line through
    ``(vx, vy)`` in that direction.  Returns ``(x, y, p, psi, status)``.
    """
    eps = prm[0] if alpha else -prm[0]
    dx, dy = sigma * math.cos(psi_c - eps), sigma * math.sin(psi_c - eps)
    along = (x0 - vx) * dx + (y0 - vy) * dy
    xc, yc = vx + (along + step) * dx, vy + (along + step) * dy
    pc, st = _relation_node(prm, sigma, alpha, x0, y0, p0, psi0, xc, yc, psi_c, step, tol, max_iter)
    return xc, yc, pc, psi_c, st


# ----------------------------------------------------------------------------------------------
# Reading a net between its nodes: its own triangles, located by walking
# ----------------------------------------------------------------------------------------------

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


# ----------------------------------------------------------------------------------------------
# The discontinuity node (eqs. 18-25)
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def _intersect(x0, y0, d0x, d0y, x1, y1, d1x, d1y):
    """Parameters ``(l0, l1, ok)`` of ``p0 + l0 d0 = p1 + l1 d1``."""
    det = d1x * d0y - d0x * d1y
    if abs(det) < 1e-14:
        return 0.0, 0.0, False
    qx, qy = x1 - x0, y1 - y0
    return (d1x * qy - d1y * qx) / det, (d0x * qy - d0y * qx) / det, True


@njit(cache=True)
def _line_residual(prm, alpha, sigma, xd, yd, pd, psid, eta_prev, ldx, ldy, xp, yp, pp, psip,
                   has_end, ex, ey, edx, edy, px, py, pv1, pv2, tri, nbr, simplex, eta, psi_m, scale):
    """Residuals of one discontinuity node at ``(eta, psi-)``; see :func:`granflow.unitprocess.line_node`.

    Returns ``(ok, r_normal, r_relation, x, y, p-, p+, psi+, chord_x, chord_y, lam, mu, simplex)``;
    ``simplex`` is the plus-side triangle used (kept for the whole Newton solve of one node).
    """
    eps = prm[0] if alpha else -prm[0]
    sign = 1.0 if alpha else -1.0
    two_t = prm[1]
    s_phi = math.sin(prm[3])
    zeta = 0.5 * (eta_prev + eta) + 0.5 * math.pi
    tlx, tly = math.cos(zeta), math.sin(zeta)
    if tlx * ldx + tly * ldy < 0.0:
        tlx, tly = -tlx, -tly
    if not has_end:
        sx, sy, sp, spsi = xp, yp, pp, psip
        psi_bar = 0.5 * (psip + psi_m)
        dxx, dyy = sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps)
        lam, mu, ok = _intersect(xd, yd, tlx, tly, xp, yp, dxx, dyy)
        if not ok:
            return False, 0.0, 0.0, xd, yd, 0.0, 0.0, 0.0, tlx, tly, 0.0, 0.0, simplex
        x, y = xd + lam * tlx, yd + lam * tly
    else:
        lam, _, ok = _intersect(xd, yd, tlx, tly, ex, ey, edx, edy)
        if not ok:
            return False, 0.0, 0.0, xd, yd, 0.0, 0.0, 0.0, tlx, tly, 0.0, 0.0, simplex
        x, y = xd + lam * tlx, yd + lam * tly
        # P' on D -> P whose characteristic reaches R (fixed point in the fraction tau)
        tau = 0.5
        for _ in range(50):
            psi_src = psid + tau * (psip - psid)
            psi_bar = 0.5 * (psi_src + psi_m)
            dxx, dyy = sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps)
            qx, qy = xp - xd, yp - yd
            rx, ry = x - xd, y - yd
            den = qx * dyy - qy * dxx
            if den == 0.0:
                return False, 0.0, 0.0, xd, yd, 0.0, 0.0, 0.0, tlx, tly, 0.0, 0.0, simplex
            tau_new = (rx * dyy - ry * dxx) / den
            if abs(tau_new - tau) < 1e-15:
                tau = tau_new
                break
            tau = tau_new
        sx, sy = xd + tau * (xp - xd), yd + tau * (yp - yd)
        sp, spsi = pd + tau * (pp - pd), psid + tau * (psip - psid)
        psi_bar = 0.5 * (spsi + psi_m)
        dxx, dyy = sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps)
        mu = (x - sx) * dxx + (y - sy) * dyy
    if simplex < 0:
        found = locate(px, py, tri, nbr, x, y, -2 - simplex if simplex < -1 else 0)
        if found == -1:
            return False, 0.0, 0.0, x, y, 0.0, 0.0, 0.0, tlx, tly, lam, mu, -1
        simplex = found if found >= 0 else -2 - found
    p_plus, psi_plus = interpolate(px, py, pv1, pv2, tri, simplex, x, y)
    a = 2.0 * psi_plus - 2.0 * eta
    b = 2.0 * psi_m - 2.0 * eta
    sb = math.sin(b)
    if abs(sb) < 1e-14:
        return False, 0.0, 0.0, x, y, 0.0, p_plus, psi_plus, tlx, tly, lam, mu, simplex
    p_m = p_plus * math.sin(a) / sb
    r_normal = p_plus * (-1.0 + s_phi * math.cos(a)) - p_m * (-1.0 + s_phi * math.cos(b))
    p_bar = 0.5 * (sp + p_m)
    if alpha:
        source = alpha_source(prm, 0.5 * (sx + x), 0.5 * (sy + y), p_bar, psi_bar)
    else:
        source = beta_source(prm, 0.5 * (sx + x), 0.5 * (sy + y), p_bar, psi_bar)
    r_relation = p_m - sp + sign * two_t * p_bar * (psi_m - spsi) - source * sigma * mu
    return (True, r_normal / scale, r_relation / scale, x, y, p_m, p_plus, psi_plus, tlx, tly, lam, mu,
            simplex)


@njit(cache=True)
def line_node(prm, alpha, sigma, prev, eta_prev, ldx, ldy, nbr_node, has_end, end, px, py, pv1, pv2, tri, nbr,
              last_simplex, tol, max_iter, out):
    """A new point of a discontinuity line by Newton on ``(eta, psi-)`` (eqs. 24-25).

    ``prev = (x, y, p-, psi-)`` of the previous line point D, ``nbr_node`` the arriving
    characteristic's node P, ``end = (x, y, dx, dy)`` the boundary the point must lie on when
    ``has_end``.  The plus-side triangle is chosen at the first evaluation (trying
    ``last_simplex`` first) and kept for the whole solve, so that the finite-difference
    Jacobian never straddles two triangles.  Writes the node into ``out`` (columns
    :data:`LINE_COLUMNS`); returns ``(status, simplex)``.
    """
    xd, yd, pd, psid = prev[0], prev[1], prev[2], prev[3]
    xp, yp, pp, psip = nbr_node[0], nbr_node[1], nbr_node[2], nbr_node[3]
    ex, ey, edx, edy = end[0], end[1], end[2], end[3]
    scale = max(abs(pp), abs(pd), 1e-300)
    simplex = -2 - last_simplex if last_simplex >= 0 else -1
    u0, u1 = eta_prev, psid
    res = _line_residual(prm, alpha, sigma, xd, yd, pd, psid, eta_prev, ldx, ldy, xp, yp, pp, psip, has_end,
                         ex, ey, edx, edy, px, py, pv1, pv2, tri, nbr, simplex, u0, u1, scale)
    if res[12] == -1:
        out[0], out[1] = res[3], res[4]
        return OUTSIDE_NET, -1
    simplex = res[12]
    if not res[0]:
        out[0], out[1] = xd, yd
        return LINE_NO_INTERSECTION, simplex
    f0, f1 = res[1], res[2]
    h = 1e-7
    converged = False
    for _ in range(max_iter):
        if max(abs(f0), abs(f1)) < tol:
            converged = True
            break
        ra = _line_residual(prm, alpha, sigma, xd, yd, pd, psid, eta_prev, ldx, ldy, xp, yp, pp, psip, has_end,
                            ex, ey, edx, edy, px, py, pv1, pv2, tri, nbr, simplex, u0 + h, u1, scale)
        rb = _line_residual(prm, alpha, sigma, xd, yd, pd, psid, eta_prev, ldx, ldy, xp, yp, pp, psip, has_end,
                            ex, ey, edx, edy, px, py, pv1, pv2, tri, nbr, simplex, u0, u1 + h, scale)
        if not (ra[0] and rb[0]):
            out[0], out[1] = res[3], res[4]
            return LINE_DEGENERATE_JACOBIAN, simplex
        j00, j10 = (ra[1] - f0) / h, (ra[2] - f1) / h
        j01, j11 = (rb[1] - f0) / h, (rb[2] - f1) / h
        det = j00 * j11 - j01 * j10
        if det == 0.0 or not math.isfinite(det):
            out[0], out[1] = res[3], res[4]
            return LINE_SINGULAR_JACOBIAN, simplex
        s0 = -(j11 * f0 - j01 * f1) / det
        s1 = -(-j10 * f0 + j00 * f1) / det
        # safeguard: no step larger than 0.2 rad, then backtrack until the residual falls
        big = max(abs(s0), abs(s1))
        if big > 0.2:
            s0 *= 0.2 / big
            s1 *= 0.2 / big
        norm0 = max(abs(f0), abs(f1))
        t = 1.0
        accepted = False
        for _ in range(30):
            trial = _line_residual(prm, alpha, sigma, xd, yd, pd, psid, eta_prev, ldx, ldy, xp, yp, pp, psip,
                                   has_end, ex, ey, edx, edy, px, py, pv1, pv2, tri, nbr, simplex,
                                   u0 + t * s0, u1 + t * s1, scale)
            if trial[0] and max(abs(trial[1]), abs(trial[2])) < (1.0 - 1e-4 * t) * norm0:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            out[0], out[1] = res[3], res[4]
            return LINE_SEARCH_FAILED, simplex
        u0, u1 = u0 + t * s0, u1 + t * s1
        res = trial
        f0, f1 = res[1], res[2]
    if not converged:
        out[0], out[1] = res[3], res[4]
        return LINE_NO_CONVERGENCE, simplex
    out[0], out[1], out[2], out[3], out[4] = res[3], res[4], res[5], u1, u0
    out[5], out[6], out[7], out[8] = res[6], res[7], res[8], res[9]
    out[9], out[10], out[11] = math.nan, res[10], res[11]
    if res[10] <= 0.0:
        return LINE_TURNS_BACK, simplex
    if res[11] <= 0.0:
        return LINE_FROM_DOWNSTREAM, simplex
    if not (res[5] > 0.0 and math.isfinite(res[5])):
        return LINE_NEGATIVE_PRESSURE, simplex
    return OK, simplex


@njit(cache=True)
def type_margin(line_angle, psi, eps, same_signs):
    """Margin by which a line is spacelike for the state ``psi`` (see :func:`granflow.physics.type_margin`)."""
    t = (line_angle - psi) + 0.5 * math.pi
    t = t - math.pi * math.floor(t / math.pi)
    gamma = abs(t - 0.5 * math.pi)
    return gamma - eps if same_signs else eps - gamma


# ----------------------------------------------------------------------------------------------
# The march of one region
# ----------------------------------------------------------------------------------------------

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
def march_region(prm, sig_a, sig_b, fx, fy, fp, fpsi, first_left_on, first_right_on,
                 seg_side, seg_kind, seg_mlast, seg_par, prescribed,
                 line_first, ends, plus_x, plus_y, plus_p, plus_psi, plus_tri, plus_nbr, plus_same_signs,
                 stop_below, max_generations, tol, max_iter):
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
    ``plus_*``.  The march stops after the second consecutive row entirely below ``x = stop_below``
    (and, with a discontinuity, once the line has ended or passed below it).

    Returns ``(status, err_m, err_side, err_x, err_y, stopped, x, y, p, psi, kind, row_start,
    row_n0, row_left_on, row_right_on, line_nodes, line_end, line_family_alpha)``; ``err_side``
    is 0 left, 1 right, 2 interior.
    """
    eps = prm[0]
    cap = max(4 * fx.size, 1024)
    X = np.empty(cap)
    Y = np.empty(cap)
    P = np.empty(cap)
    S = np.empty(cap)
    K = np.empty(cap, dtype=np.int8)
    rcap = 1024
    row_start = np.empty(rcap + 1, dtype=np.int64)
    row_n0 = np.empty(rcap, dtype=np.int64)
    row_lon = np.empty(rcap, dtype=np.bool_)
    row_ron = np.empty(rcap, dtype=np.bool_)
    lcap = 256
    lines = np.empty((lcap, _NLC))
    nlines = 0
    if line_first.size == _NLC:
        lines[0] = line_first
        nlines = 1
    line_end = -1
    passed = -1
    line_alpha = False
    simplex = -1
    n = fx.size
    X[:n], Y[:n], P[:n], S[:n] = fx, fy, fp, fpsi
    K[:n] = 0
    row_start[0], row_start[1] = 0, n
    row_n0[0] = 0
    row_lon[0], row_ron[0] = first_left_on, first_right_on
    rows = 1
    total = n
    stopped = STOP_MAX_GENERATIONS
    node = np.empty(4)
    prev = np.empty(4)
    end = np.zeros(4)
    out = np.empty(_NLC)
    rows_below = 0
    for m in range(1, max_generations + 1):
        p0, p1 = row_start[rows - 1], row_start[rows]
        plen = p1 - p0
        need = total + plen + 2
        if need > cap:
            cap = max(2 * cap, need)
            X, Y, P, S, K = _grow(X, cap), _grow(Y, cap), _grow(P, cap), _grow(S, cap), _grow(K, cap)
        if rows + 1 > rcap:
            rcap *= 2
            row_start = _grow(row_start, rcap + 1)
            row_n0, row_lon, row_ron = _grow(row_n0, rcap), _grow(row_lon, rcap), _grow(row_ron, rcap)
        start = total
        n0 = row_n0[rows - 1] + 1
        left_on = False
        right_on = False
        for side in (0, 1):
            if plen == 0:
                break
            arrived = False
            if side == 1:
                # a characteristic boundary on the right that the previous row ends on
                seg_r = _segment(seg_side, seg_mlast, 1, m)
                char_r = seg_r >= 0 and seg_kind[seg_r] == SEG_CHARACTERISTIC and row_ron[rows - 1]
                # interior nodes between the left and right boundary nodes
                for j in range(plen - 1):
                    i, k = p0 + j, p0 + j + 1
                    xc, yc, pc, sc, la, lb, st = interior_node(prm, sig_a, sig_b, X[i], Y[i], P[i], S[i],
                                                               X[k], Y[k], P[k], S[k], tol, max_iter)
                    kind_c = 0
                    if st == CROSSING_BETA and char_r and j == plen - 2:
                        # The alpha line from i reaches the characteristic boundary before the beta
                        # line from the boundary node k meets it: the alpha lines arrive at the
                        # boundary here (it is their envelope), and the node is the ordinary
                        # boundary node of the arriving alpha line, in place of the Goursat one.
                        par = seg_par[seg_r]
                        wx, wy = sig_a * math.cos(par[2] - eps), sig_a * math.sin(par[2] - eps)
                        xc, yc, pc, sc, st = boundary_node(prm, sig_a, True, X[i], Y[i], P[i], S[i], par[0], par[1],
                                                           wx, wy, par[2], tol, max_iter)
                        kind_c, arrived = 2, True
                    if st != OK:
                        return (st, m, 2, xc, yc, stopped, X[:total], Y[:total], P[:total], S[:total], K[:total],
                                row_start[:rows + 1], row_n0[:rows], row_lon[:rows], row_ron[:rows],
                                lines[:nlines], line_end, line_alpha)
                    X[total], Y[total], P[total], S[total], K[total] = xc, yc, pc, sc, kind_c
                    total += 1
                if arrived:
                    right_on = True
                    continue
            seg = _segment(seg_side, seg_mlast, side, m)
            if seg < 0:
                continue
            kind = seg_kind[seg]
            if kind == SEG_NONE:
                continue
            nb = p0 if side == 0 else p1 - 1
            nbr_on = row_lon[rows - 1] if side == 0 else row_ron[rows - 1]
            got = False
            on = False
            if kind == SEG_LINE or kind == SEG_CHARACTERISTIC:
                par = seg_par[seg]
                if kind == SEG_LINE:
                    if nbr_on:
                        continue
                elif not nbr_on or X[nb] < par[4]:
                    # A characteristic boundary (of the family it receives: a fully rough wall is
                    # an alpha line) takes a node every generation, its alpha (right) or beta
                    # (left) neighbour the previous boundary node; below its end level it has
                    # ended for good (the rows then lose this end, as at the edge of a domain of
                    # determinacy).
                    continue
                alpha = side == 1  # a right boundary receives an alpha characteristic
                sigma = sig_a if alpha else sig_b
                if kind == SEG_LINE:
                    xc, yc, pc, sc, st = boundary_node(prm, sigma, alpha, X[nb], Y[nb], P[nb], S[nb], par[0], par[1],
                                                       par[2], par[3], par[4], tol, max_iter)
                else:
                    xc, yc, pc, sc, st = characteristic_node(prm, sigma, alpha, X[nb], Y[nb], P[nb], S[nb], par[0],
                                                             par[1], par[2], par[3], tol, max_iter)
                if st != OK:
                    return (st, m, side, X[nb], Y[nb], stopped, X[:total], Y[:total], P[:total], S[:total],
                            K[:total], row_start[:rows + 1], row_n0[:rows], row_lon[:rows], row_ron[:rows],
                            lines[:nlines], line_end, line_alpha)
                node[0], node[1], node[2], node[3] = xc, yc, pc, sc
                got, on = True, True
            elif kind == SEG_PRESCRIBED:
                par = seg_par[seg]
                first, count, m_start = int(par[0]), int(par[1]), int(par[2])
                k = m - m_start
                if 0 <= k < count:
                    node[:] = prescribed[first + k]
                    got = True
                    on = par[3] > 0.5 and k == count - 1
            else:  # SEG_DISCONTINUITY
                if line_end >= 0 or nbr_on:
                    continue
                alpha = side == 1
                line_alpha = alpha
                sigma = sig_a if alpha else sig_b
                d = lines[nlines - 1]
                prev[0], prev[1], prev[2], prev[3] = d[0], d[1], d[2], d[3]
                node[0], node[1], node[2], node[3] = X[nb], Y[nb], P[nb], S[nb]
                st, simplex = line_node(prm, alpha, sigma, prev, d[4], d[7], d[8], node, False, end, plus_x,
                                        plus_y, plus_p, plus_psi, plus_tri, plus_nbr, simplex, 1e-12, 60, out)
                # A free node beyond a boundary (or a free solve that failed at a point beyond it,
                # where the upstream net ends) means the line meets that boundary first.
                hit = _crossing(ends, d[0], d[1], out[0], out[1])
                if st == OK or hit >= 0:
                    if hit >= 0:
                        # the line ends between D and the new node: its last node is solved on
                        # the boundary it meets, and the row loses this end from then on; through
                        # a level it passes (the outlet) the node is solved on it and the line goes
                        # on, so that the region's net covers that level up to the line
                        end[:] = ends[hit, :4]
                        st, simplex = line_node(prm, alpha, sigma, prev, d[4], d[7], d[8], node, True, end,
                                                plus_x, plus_y, plus_p, plus_psi, plus_tri, plus_nbr, simplex,
                                                1e-12, 60, out)
                        if ends[hit, 4] > 0.5:
                            passed = hit
                        else:
                            line_end = hit
                if st == OK:
                    zeta = out[4] + 0.5 * math.pi
                    up = type_margin(zeta, out[6], eps, plus_same_signs)
                    down = -type_margin(zeta, out[3], eps, sig_a == sig_b)
                    out[9] = min(up, down)
                    if out[9] <= 0.0:
                        st = LINE_TYPE
                if st != OK and passed >= 0 and hit != passed:
                    # beyond the level it passed, a line that cannot go on ends there (its
                    # continuation only extends the net below that level)
                    line_end = passed
                    continue
                if st != OK:
                    return (st, m, side, out[0], out[1], stopped, X[:total], Y[:total], P[:total], S[:total],
                            K[:total], row_start[:rows + 1], row_n0[:rows], row_lon[:rows], row_ron[:rows],
                            lines[:nlines], line_end, line_alpha)
                if nlines >= lcap:
                    lcap *= 2
                    lines = _grow2(lines, lcap)
                lines[nlines] = out
                nlines += 1
                node[0], node[1], node[2], node[3] = out[0], out[1], out[2], out[3]
                got, on = True, True
            if not got:
                continue
            if side == 0:
                # the left node comes first in the row: shift the interior nodes (none yet)
                X[total], Y[total], P[total], S[total], K[total] = node[0], node[1], node[2], node[3], 1
                total += 1
                n0 = row_n0[rows - 1] - 1
                left_on = on
            else:
                X[total], Y[total], P[total], S[total], K[total] = node[0], node[1], node[2], node[3], 2
                total += 1
                right_on = on
        if total == start:
            stopped = STOP_EXHAUSTED
            break
        row_n0[rows] = n0
        row_lon[rows], row_ron[rows] = left_on, right_on
        rows += 1
        row_start[rows] = total
        if stop_below == stop_below:  # not NaN: a stop level is set
            below = True
            for i in range(start, total):
                if X[i] >= stop_below:
                    below = False
                    break
            if below and nlines > 0 and line_end < 0 and lines[nlines - 1, 0] >= stop_below:
                below = False  # a line still above the outlet must first reach it
            # Two rows in a row below the level: a boundary (wall, axis) takes a node every other
            # generation only, so the triangles between the last two rows cover the level next to it
            # only once both lie below (one row below can leave a strip beside the boundary above it).
            rows_below = rows_below + 1 if below else 0
            if rows_below >= 2:
                stopped = STOP_OUTLET
                break
    return (OK, 0, 0, 0.0, 0.0, stopped, X[:total].copy(), Y[:total].copy(), P[:total].copy(), S[:total].copy(),
            K[:total].copy(), row_start[:rows + 1].copy(), row_n0[:rows].copy(), row_lon[:rows].copy(),
            row_ron[:rows].copy(), lines[:nlines].copy(), line_end, line_alpha)


# ----------------------------------------------------------------------------------------------
# Node gradients: local least-squares quadratics in index space
# ----------------------------------------------------------------------------------------------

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
def node_gradients(x, y, fields, row_start, row_n0):
    """Gradients of the node fields ``fields[k]`` at every node (see :func:`granflow.velocity.psi_gradient`).

    The 3 x 3 block of index space around a node (``a +- 1, b +- 1``: generations ``m - 2 ..
    m + 2``) fits a quadratic when it holds at least seven nodes, else the 5 x 5 block does
    (one-sided at the edges), else a plane.  Returns ``(gx, gy, bad)``, arrays ``(k, nodes)``;
    ``bad`` is the first node whose fit is singular, or -1.
    """
    total = x.size
    nf = fields.shape[0]
    gx = np.empty((nf, total))
    gy = np.empty((nf, total))
    idx = np.empty(25, dtype=np.int64)
    A = np.empty((5, 5))
    rhs = np.empty((nf, 5))
    col = np.empty(5)
    rows = row_start.size - 1
    for m in range(rows):
        for i in range(row_start[m], row_start[m + 1]):
            n = row_n0[m] + 2 * (i - row_start[m])
            count = 0
            for reach in (1, 2):
                count = 0
                for da in range(-reach, reach + 1):
                    for db in range(-reach, reach + 1):
                        j = _row_index(row_start, row_n0, m + db - da, n + da + db)
                        if j >= 0:
                            idx[count] = j
                            count += 1
                if count >= 7:
                    break
            if not _fit(x, y, fields, i, idx, count, A, rhs, col, gx, gy, True):
                # A stencil too flat for a quadratic (the nodes crowd along one family next to a
                # wall that is the envelope of the other, granflow.corner_net): a plane, first order.
                if not _fit(x, y, fields, i, idx, count, A, rhs, col, gx, gy, False):
                    return gx, gy, i
    return gx, gy, -1


# ----------------------------------------------------------------------------------------------
# The velocity march (double shearing, eqs. 10-11)
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def _velocity_relation(x, y, psi, gx, gy, u, v, src, dst, alpha, sig, eps, s_phi, hoop):
    """``(c_x, c_y, rhs)`` of ``c . U_dst = rhs`` on the chord src -> dst (see :mod:`granflow.velocity`).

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


@njit(cache=True)
def interior_many(prm, sig_a, sig_b, xa, ya, pa, psia, xb, yb, pb, psib, tol, max_iter):
    """:func:`interior_node` for arrays of neighbour pairs; returns the nodes and ``(status, index)``."""
    n = xa.size
    xc, yc, pc, psic = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        r = interior_node(prm, sig_a, sig_b, xa[i], ya[i], pa[i], psia[i], xb[i], yb[i], pb[i], psib[i], tol,
                          max_iter)
        xc[i], yc[i], pc[i], psic[i] = r[0], r[1], r[2], r[3]
        if r[6] != OK:
            return xc, yc, pc, psic, r[6], i
    return xc, yc, pc, psic, OK, -1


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
