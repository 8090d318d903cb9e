"""Compiled unit processes of the stress net (numba, cached on disk).

The source terms of the stress compatibility relations (eqs. 8-9, with the hoop term of the
axisymmetric law), the interior node from its two neighbours, the node on a straight boundary
with prescribed ``psi`` and the next node on a boundary that is itself a characteristic.  The
orientation and accuracy of the unit processes are described in :mod:`granflow.net.unitprocess`.

Law parameters.  The material law enters through the array ``prm`` built by
:meth:`granflow.physics.CoulombLaw.kernel_parameters`:
``prm = (eps, 2 tan(phi), rho g / cos(phi), phi, hoop_alpha (2), hoop_beta (2))``, the hoop
coefficients of the axisymmetric law (zero in plane strain).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)
from ._codes import (BOUNDARY_ALONG, BOUNDARY_LEAVES, BOUNDARY_NOT_FINITE, BOUNDARY_NO_CONVERGENCE, CROSSING_ALPHA,
                     CROSSING_BETA, INTERIOR_NOT_FINITE, INTERIOR_NO_CONVERGENCE, OK, _BIG)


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


@njit(cache=True)
def interior_node(prm, sig_a, sig_b, xa, ya, pa, psia, xb, yb, pb, psib, tol, max_iter):
    """Node C from its alpha neighbour A and beta neighbour B (see :func:`granflow.net.unitprocess.interior_nodes`).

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
    """Node on a straight boundary with prescribed ``psi`` (wall, axis, loaded surface).

    One characteristic arrives from the neighbour ``0``: an alpha line at a right-hand boundary
    (``alpha`` True), a beta line at a left-hand one.  Its chord direction uses
    ``psi_bar = (psi_0 + psi_c)/2`` and is therefore known at once; the compatibility relation is
    linear in ``p_C`` for the plane law (the loop of :func:`_relation_node` converges in one pass
    there and serves source terms that depend on ``p``).  The node is placed on the boundary
    line through ``(px, py)`` with unit direction ``(wx, wy)``.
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


@njit(cache=True)
def polyline_node(prm, sigma, alpha, x0, y0, p0, psi0, vertices, first, count, tol, max_iter):
    """Node on a boundary that is a polyline with ``psi`` linear along each segment (a curved wall).

    ``vertices[first:first + count]`` are its vertices ``(x, y, -, psi)`` in order.  As in
    :func:`boundary_node` one characteristic arrives from the neighbour ``0``; its chord uses
    ``psi_bar = (psi_0 + psi_c)/2``, and ``psi_c`` is the boundary's at the point the chord
    reaches (the nearest crossing of a segment ahead): a fixed point, iterated to ``tol``.
    Returns ``(x, y, p, psi, status)``.
    """
    eps = prm[0] if alpha else -prm[0]
    psi_c = psi0
    xc, yc = x0, y0
    length = 0.0
    converged = False
    for _ in range(max_iter):
        psi_bar = 0.5 * (psi0 + psi_c)
        c, s = sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps)
        best, psi_new = _BIG, psi_c
        for k in range(first, first + count - 1):
            ax, ay = vertices[k, 0], vertices[k, 1]
            wx, wy = vertices[k + 1, 0] - ax, vertices[k + 1, 1] - ay
            det = wx * s - c * wy
            if det == 0.0:
                continue
            qx, qy = ax - x0, ay - y0
            lam = (wx * qy - wy * qx) / det
            t = (c * qy - s * qx) / det
            if lam > 0.0 and -1e-12 <= t <= 1.0 + 1e-12 and lam < best:
                best = lam
                psi_new = vertices[k, 3] + t * (vertices[k + 1, 3] - vertices[k, 3])
                xc, yc = ax + t * wx, ay + t * wy
        if best == _BIG:
            return x0, y0, p0, psi_c, BOUNDARY_LEAVES
        length = best
        done = abs(psi_new - psi_c) < tol
        psi_c = psi_new
        if done:
            converged = True
            break
    if not converged:
        return xc, yc, p0, psi_c, BOUNDARY_NO_CONVERGENCE
    pc, st = _relation_node(prm, sigma, alpha, x0, y0, p0, psi0, xc, yc, psi_c, length, tol, max_iter)
    return xc, yc, pc, psi_c, st
