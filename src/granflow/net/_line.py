"""Compiled unit process of a stress discontinuity line (eqs. 18-25).

A new point R of the line is found from the previous line point D and the point P from which
the minus-side characteristic closing the node arrives.  The unknowns at R are ``x, y, p-,
psi-, eta``; they are closed by

* the line through D: the chord D -> R has the direction ``zeta = eta + pi/2`` averaged
  between D and R (eqs. 17-18);
* the minus-side characteristic arriving from P (eq. 19) and its compatibility relation
  (eq. 20), integrated on the chord with averaged coefficients;
* the jump conditions (15)-(16), with the plus-side values read at R from the already solved
  upstream region; (16) gives ``p-`` (eq. 21).

Newton's method on ``(eta, psi-)`` (eqs. 24-25) with a finite-difference Jacobian, a step limit
of 0.2 rad and a backtracking line search, started from D's values; the residuals are scaled by
the pressure.  The plus side is linear on one triangle of the upstream net for the whole solve
(chosen at the first evaluation).  When the point must lie on a boundary line (the line ends
there), the arriving characteristic starts on the chord D -> P instead, at the point P' whose
characteristic passes through R (the values along D -> P are linear, second order on one
chord).  The march calls :func:`line_node` for every node of a line
(:class:`granflow.net.boundaries.DiscontinuityBoundary`).
"""

from __future__ import annotations

import math

from numba import njit

from . import _cache  # noqa: F401  (first: the cache stamp of the kernels, before any is defined)
from ._codes import (LINE_DEGENERATE_JACOBIAN, LINE_FROM_DOWNSTREAM, LINE_NEGATIVE_PRESSURE, LINE_NO_CONVERGENCE,
                     LINE_NO_INTERSECTION, LINE_SEARCH_FAILED, LINE_SINGULAR_JACOBIAN, LINE_TURNS_BACK, OK, OUTSIDE_NET)
from ._mesh import interpolate, locate
from ._nodes import alpha_source, beta_source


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
    """Residuals of one discontinuity node at ``(eta, psi-)``; see :func:`line_node`.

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
    return _line_result(res, u0, u1, out), simplex


@njit(cache=True)
def _line_result(res, eta, psi_m, out):
    """Write the converged node (residuals ``res`` at ``(eta, psi-)``) into ``out`` and check that
    the line advances (``lam > 0``), that the characteristic reaches it from upstream
    (``mu > 0``) and that ``p- > 0``; returns the status."""
    out[0], out[1], out[2], out[3], out[4] = res[3], res[4], res[5], psi_m, eta
    out[5], out[6], out[7], out[8] = res[6], res[7], res[8], res[9]
    out[9], out[10], out[11] = math.nan, res[10], res[11]
    if res[10] <= 0.0:
        return LINE_TURNS_BACK
    if res[11] <= 0.0:
        return LINE_FROM_DOWNSTREAM
    if not (res[5] > 0.0 and math.isfinite(res[5])):
        return LINE_NEGATIVE_PRESSURE
    return OK


@njit(cache=True)
def type_margin(line_angle, psi, eps, same_signs):
    """Margin by which a line is spacelike for the state ``psi`` (see :func:`granflow.physics.type_margin`)."""
    t = (line_angle - psi) + 0.5 * math.pi
    t = t - math.pi * math.floor(t / math.pi)
    gamma = abs(t - 0.5 * math.pi)
    return gamma - eps if same_signs else eps - gamma
