"""Unit processes of the characteristic net: the interior node and the boundary node.

Orientation.  A net marches in one direction; the *downstream* direction along each family is
``d_alpha = sigma_alpha (cos(psi - eps), sin(psi - eps))`` and ``d_beta = sigma_beta
(cos(psi + eps), sin(psi + eps))``, with one pair of signs ``orientation = (sigma_alpha,
sigma_beta)`` for the whole net (``psi`` is kept continuous, never reduced modulo pi, inside a
net).  A passive hopper marched downward has ``(-1, -1)``; an active one has mixed signs.  A node ``C`` is reached from its *alpha neighbour*
``A`` (the previous node on C's alpha line) and its *beta neighbour* ``B``:
``C = A + l_A d_alpha = B + l_B d_beta`` with chord lengths ``l_A, l_B > 0``.  A non-positive
chord means the new node lies upstream of a neighbour: two characteristics of one family have
crossed (the net folds), and :class:`~granflow.errors.CrossingCharacteristicsError` is raised.

Accuracy.  Both relations are integrated along straight chords whose direction and
coefficients are the averages of the end values (``psi_bar = (psi_A + psi_C)/2``,
``p_bar = (p_A + p_C)/2``): the trapezoidal rule, second order.  The corrector is iterated until
the change of ``psi`` is below ``tol`` and that of ``p`` below ``tol`` times the pressure
scale, and :class:`~granflow.errors.ConvergenceError` is raised if it does not get there.

The signed arc length along ``(cos chi, sin chi)`` that enters eqs. (8)-(9) is ``sigma l``
with the family's sign.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CharacteristicCurveError, ConvergenceError, CrossingCharacteristicsError

DEFAULT_TOL = 1e-12
DEFAULT_MAX_ITER = 60


def _directions(psi_bar, eps, sigma):
    return sigma * np.cos(psi_bar - eps), sigma * np.sin(psi_bar - eps)


def interior_nodes(law, orientation, a, b, tol=DEFAULT_TOL, max_iter=DEFAULT_MAX_ITER, where="net"):
    """New nodes from alpha neighbours ``a`` and beta neighbours ``b`` (vectorised).

    Solves, for each pair, the chord intersection and the two compatibility relations

        p_C + 2 tan(phi) p_a (psi_C - psi_A) = p_A + S_alpha(mid_a) sigma_alpha l_A
        p_C - 2 tan(phi) p_b (psi_C - psi_B) = p_B + S_beta(mid_b)  sigma_beta l_B

    (eqs. 8-9 on the chords, ``p_a, p_b`` the chord-averaged pressures), a 2x2 linear system in
    ``(p_C, psi_C)`` at fixed coefficients.

    Parameters
    ----------
    law : CoulombLaw
        Supplies ``phi``, ``eps`` and the source terms.
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)``, each +1 or -1.
    a, b : tuple of ndarray
        ``(x, y, p, psi)`` of the alpha and beta neighbours, arrays of equal length.

    Returns
    -------
    x, y, p, psi : ndarray
    """
    xa, ya, pa, psia = a
    xb, yb, pb, psib = b
    eps = law.eps
    sig_a, sig_b = orientation
    two_t = 2.0 * law.tan_phi
    psi_ma, psi_mb = psia.copy(), psib.copy()
    p_ma, p_mb = pa.copy(), pb.copy()
    dx, dy = xb - xa, yb - ya
    p_scale = max(float(np.max(np.abs(pa), initial=0.0)), float(np.max(np.abs(pb), initial=0.0)), 1e-300)
    psic = pc = None
    for _ in range(max_iter):
        ca, sa = _directions(psi_ma, eps, sig_a)
        cb, sb = _directions(psi_mb, -eps, sig_b)
        det = cb * sa - ca * sb
        la = (cb * dy - sb * dx) / det
        lb = (ca * dy - sa * dx) / det
        xc = xa + la * ca
        yc = ya + la * sa
        src_a = law.alpha_source(0.5 * (xa + xc), 0.5 * (ya + yc), p_ma, psi_ma)
        src_b = law.beta_source(0.5 * (xb + xc), 0.5 * (yb + yc), p_mb, psi_mb)
        ra = pa + two_t * p_ma * psia + src_a * sig_a * la
        rb = pb - two_t * p_mb * psib + src_b * sig_b * lb
        p_sum = p_ma + p_mb
        unloaded = p_sum <= 1e-300
        if np.any(unloaded):
            # Where both neighbours carry p = 0 (a free surface) the relations do not fix psi in
            # the predictor; take the mean psi and let the corrector, with p_C > 0, decide.
            safe = np.where(unloaded, 1.0, p_sum)
            psi_new = np.where(unloaded, 0.5 * (psia + psib), (ra - rb) / (two_t * safe))
            p_new = np.where(unloaded, 0.5 * (ra + rb), ra - two_t * p_ma * psi_new)
        else:
            psi_new = (ra - rb) / (two_t * p_sum)
            p_new = ra - two_t * p_ma * psi_new
        if psic is not None:
            change = max(
                float(np.max(np.abs(psi_new - psic), initial=0.0)),
                float(np.max(np.abs(p_new - pc), initial=0.0)) / p_scale,
            )
        else:
            change = np.inf
        psic, pc = psi_new, p_new
        psi_ma, psi_mb = 0.5 * (psia + psic), 0.5 * (psib + psic)
        p_ma, p_mb = 0.5 * (pa + pc), 0.5 * (pb + pc)
        if change < tol:
            break
    else:
        k = int(np.argmax(np.abs(psi_new - psic))) if psic is not None else 0
        raise ConvergenceError(
            f"interior-node corrector did not converge in {max_iter} iterations", where, (xc[k], yc[k])
        )
    if not (np.all(np.isfinite(pc)) and np.all(np.isfinite(psic))):
        k = int(np.argmax(~(np.isfinite(pc) & np.isfinite(psic))))
        raise ConvergenceError("interior node has no finite solution (p vanishes?)", where, (xc[k], yc[k]))
    bad = (la <= 0.0) | (lb <= 0.0)
    if np.any(bad):
        k = int(np.argmax(bad))
        family = "alpha" if la[k] <= 0.0 else "beta"
        raise CrossingCharacteristicsError(
            f"{family} characteristics cross (the net folds)", where, (xc[k], yc[k])
        )
    return xc, yc, pc, psic


def boundary_node(law, orientation, nbr, family, point, direction, psi_c, tol=DEFAULT_TOL,
                  max_iter=DEFAULT_MAX_ITER, where="boundary"):
    """A node on a straight boundary where ``psi`` is prescribed (wall, axis, loaded surface).

    One characteristic of ``family`` arrives from the neighbour ``nbr``: an alpha line at a
    right-hand boundary, a beta line at a left-hand one.  Its chord direction uses
    ``psi_bar = (psi_nbr + psi_c)/2`` and is therefore known at once; the compatibility relation
    is linear in ``p_C`` for the plane law (the loop converges in one pass there and serves
    source terms that depend on ``p``).

    Parameters
    ----------
    nbr : tuple of float
        ``(x, y, p, psi)`` of the arriving neighbour.
    family : {"alpha", "beta"}
    point, direction : tuple of float
        A point of the boundary line and its unit direction.
    psi_c : float
        The prescribed ``psi`` on the boundary (continuous with the net's ``psi``).

    Returns
    -------
    x, y, p, psi : float
    """
    x0, y0, p0, psi0 = (float(v) for v in nbr)
    eps = law.eps if family == "alpha" else -law.eps
    sign = 1.0 if family == "alpha" else -1.0
    sigma = orientation[0] if family == "alpha" else orientation[1]
    two_t = 2.0 * law.tan_phi
    psi_bar = 0.5 * (psi0 + psi_c)
    c, s = _directions(psi_bar, eps, sigma)
    wx, wy = direction
    det = wx * s - c * wy
    if abs(det) < 1e-12:
        raise CharacteristicCurveError(
            f"the {family} characteristic runs along the boundary, it cannot reach it", where, (x0, y0)
        )
    qx, qy = point[0] - x0, point[1] - y0
    length = (wx * qy - wy * qx) / det
    if length <= 0.0:
        raise CrossingCharacteristicsError(
            f"the {family} characteristic leaves the boundary instead of reaching it", where, (x0, y0)
        )
    # The node is placed on the boundary line itself (exactly on the axis, say), not at the
    # end of the chord, which agrees with it to round-off.
    along = (c * qy - s * qx) / det
    xc, yc = point[0] + along * wx, point[1] + along * wy
    dpsi = psi_c - psi0
    pc = p0
    for _ in range(max_iter):
        p_bar = 0.5 * (p0 + pc)
        if family == "alpha":
            src = law.alpha_source(0.5 * (x0 + xc), 0.5 * (y0 + yc), p_bar, psi_bar)
        else:
            src = law.beta_source(0.5 * (x0 + xc), 0.5 * (y0 + yc), p_bar, psi_bar)
        # p_C - p_0 + sign * 2 tan(phi) (p_0 + p_C)/2 (psi_C - psi_0) = S sigma l
        p_new = (p0 * (1.0 - sign * 0.5 * two_t * dpsi) + src * sigma * length) / (
            1.0 + sign * 0.5 * two_t * dpsi
        )
        done = abs(p_new - pc) <= tol * max(abs(p_new), abs(p0), 1e-300)
        pc = p_new
        if done:
            break
    else:
        raise ConvergenceError(f"boundary-node iteration did not converge in {max_iter} iterations",
                               where, (xc, yc))
    if not np.isfinite(pc):
        raise ConvergenceError("boundary node has no finite solution", where, (xc, yc))
    return float(xc), float(yc), float(pc), float(psi_c)


def fan_nodes(law, x0, y0, p0, psi0, psi1, count, ray_family):
    """Nodes of a centred fan at the singular point ``(x0, y0)``, ``psi`` going from ``psi0`` to ``psi1``.

    The rays of the fan are characteristics of ``ray_family``; at the centre the other family
    degenerates into the point itself, where ``ds = 0`` so that its relation reduces to
    ``dp -+ 2 p tan(phi) dpsi = 0`` and integrates exactly:

        rays alpha (degenerate beta):  p = p0 exp(+2 tan(phi) (psi - psi0))
        rays beta  (degenerate alpha): p = p0 exp(-2 tan(phi) (psi - psi0))

    Returns ``count + 1`` nodes (the first one is the given state) as arrays ``x, y, p, psi``.
    """
    psi = np.linspace(psi0, psi1, count + 1)
    sign = 1.0 if ray_family == "alpha" else -1.0
    p = p0 * np.exp(sign * 2.0 * law.tan_phi * (psi - psi0))
    return np.full_like(psi, x0), np.full_like(psi, y0), p, psi


def _intersect(p0, d0, p1, d1):
    """Parameters ``(l0, l1)`` of ``p0 + l0 d0 = p1 + l1 d1``."""
    det = d1[0] * d0[1] - d0[0] * d1[1]
    if abs(det) < 1e-14:
        return None
    qx, qy = p1[0] - p0[0], p1[1] - p0[1]
    l0 = (d1[0] * qy - d1[1] * qx) / det
    l1 = (d0[0] * qy - d0[1] * qx) / det
    return l0, l1


def line_node(law, orientation, family, prev, eta_prev, line_dir, nbr, plus, guess, end_line=None,
              tol=1e-12, max_iter=60, where="discontinuity"):
    """A new point R of a stress discontinuity line (eqs. 18-25), alpha or beta.

    The unknowns at R are ``x, y, p-, psi-, eta``.  They are closed by

    * the line through the previous line point D: the chord D -> R has the direction
      ``zeta = eta + pi/2`` averaged between D and R (eqs. 17-18);
    * the minus-side characteristic of ``family`` arriving from the point P (eq. 19) and its
      compatibility relation (eq. 20), integrated on the chord with averaged coefficients;
    * the jump conditions (15)-(16), with the plus-side values ``plus(x, y)`` read at R from the
      already solved upstream region; (16) gives ``p-`` (eq. 21).

    Newton's method on ``(eta, psi-)`` (eqs. 24-25) with a finite-difference Jacobian, a
    backtracking line search, and the start ``guess`` (the previous line point's values); the
    residuals are scaled by the pressure and converged below ``tol``.

    With ``end_line = (point, direction)`` the point R is the one where the line meets that
    boundary line instead: the arriving characteristic then starts on the chord D -> P, at the
    point P' whose characteristic passes through R (the values along D -> P are linear,
    second order on one chord).

    Parameters
    ----------
    family : {"alpha", "beta"}
        Family of the minus-side characteristic that closes the node.
    prev : tuple
        ``(x, y, p-, psi-)`` of D.
    eta_prev : float
        ``eta`` at D.
    line_dir : tuple
        The direction of the last chord (it fixes the sense in which the line advances).
    nbr : tuple
        ``(x, y, p, psi)`` of P.
    plus : callable
        ``plus(x, y) -> (p+, psi+)``.
    guess : tuple
        Starting ``(eta, psi-)``.

    Returns
    -------
    dict with ``x, y, p_minus, psi_minus, eta, p_plus, psi_plus, chord`` (the chord direction).
    """
    xd, yd, pd, psid = prev
    xp, yp, pp, psip = nbr
    eps = law.eps if family == "alpha" else -law.eps
    sign = 1.0 if family == "alpha" else -1.0
    sigma = orientation[0] if family == "alpha" else orientation[1]
    s_phi = math.sin(law.phi)
    two_t = 2.0 * law.tan_phi
    scale = max(abs(pp), abs(pd), 1e-300)
    state = {}

    def residual(u):
        eta, psi_m = u
        zeta = 0.5 * (eta_prev + eta) + 0.5 * math.pi
        tl = (math.cos(zeta), math.sin(zeta))
        if tl[0] * line_dir[0] + tl[1] * line_dir[1] < 0.0:
            tl = (-tl[0], -tl[1])
        if end_line is None:
            src = (xp, yp, pp, psip)
            psi_bar = 0.5 * (psip + psi_m)
            d = (sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps))
            hit = _intersect((xd, yd), tl, (xp, yp), d)
            if hit is None:
                return None
            lam, mu = hit
            x, y = xd + lam * tl[0], yd + lam * tl[1]
        else:
            hit = _intersect((xd, yd), tl, end_line[0], end_line[1])
            if hit is None:
                return None
            lam = hit[0]
            x, y = xd + lam * tl[0], yd + lam * tl[1]
            # P' on D -> P whose characteristic reaches R (fixed point in the fraction tau)
            tau = 0.5
            for _ in range(50):
                psi_src = psid + tau * (psip - psid)
                psi_bar = 0.5 * (psi_src + psi_m)
                d = (sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps))
                ex, ey = xp - xd, yp - yd
                rx, ry = x - xd, y - yd
                den = ex * d[1] - ey * d[0]
                if den == 0.0:
                    return None
                tau_new = (rx * d[1] - ry * d[0]) / den
                if abs(tau_new - tau) < 1e-15:
                    tau = tau_new
                    break
                tau = tau_new
            src = (xd + tau * (xp - xd), yd + tau * (yp - yd), pd + tau * (pp - pd), psid + tau * (psip - psid))
            psi_bar = 0.5 * (src[3] + psi_m)
            d = (sigma * math.cos(psi_bar - eps), sigma * math.sin(psi_bar - eps))
            mu = (x - src[0]) * d[0] + (y - src[1]) * d[1]
        p_plus, psi_plus = plus(x, y)
        a = 2.0 * psi_plus - 2.0 * eta
        b = 2.0 * psi_m - 2.0 * eta
        sb = math.sin(b)
        if abs(sb) < 1e-14:
            return None
        p_m = p_plus * math.sin(a) / sb
        r_normal = p_plus * (-1.0 + s_phi * math.cos(a)) - p_m * (-1.0 + s_phi * math.cos(b))
        p_bar = 0.5 * (src[2] + p_m)
        source = (law.alpha_source if family == "alpha" else law.beta_source)(
            0.5 * (src[0] + x), 0.5 * (src[1] + y), p_bar, psi_bar)
        r_relation = p_m - src[2] + sign * two_t * p_bar * (psi_m - src[3]) - source * sigma * mu
        state.update(x=x, y=y, p_minus=p_m, psi_minus=psi_m, eta=eta, p_plus=p_plus, psi_plus=psi_plus,
                     chord=tl, lam=lam, mu=mu, residual=(r_normal / scale, r_relation / scale))
        return np.array([r_normal / scale, r_relation / scale])

    u = np.array(guess, dtype=float)
    f = residual(u)
    if f is None:
        raise ConvergenceError("discontinuity node: no intersection at the starting point", where, (xd, yd))
    h = 1e-7
    for _ in range(max_iter):
        if np.max(np.abs(f)) < tol:
            break
        jac = np.empty((2, 2))
        for j in range(2):
            du = np.zeros(2)
            du[j] = h
            fj = residual(u + du)
            if fj is None:
                raise ConvergenceError("discontinuity node: degenerate Jacobian", where, (state["x"], state["y"]))
            jac[:, j] = (fj - f) / h
        try:
            step = -np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            raise ConvergenceError("discontinuity node: singular Jacobian", where, (state["x"], state["y"])) from None
        # Safeguard: no step larger than 0.2 rad, then backtrack until the residual falls.
        big = np.max(np.abs(step))
        if big > 0.2:
            step *= 0.2 / big
        norm0 = np.max(np.abs(f))
        t = 1.0
        for _ in range(30):
            trial = residual(u + t * step)
            if trial is not None and np.max(np.abs(trial)) < (1.0 - 1e-4 * t) * norm0:
                break
            t *= 0.5
        else:
            raise ConvergenceError("discontinuity node: Newton line search failed", where, (state["x"], state["y"]))
        u = u + t * step
        f = trial
    else:
        raise ConvergenceError(f"discontinuity node: Newton did not converge in {max_iter} iterations",
                               where, (state["x"], state["y"]))
    residual(u)  # leave `state` at the converged point
    if state["lam"] <= 0.0:
        raise CrossingCharacteristicsError("the discontinuity line turns back on itself", where,
                                           (state["x"], state["y"]))
    if state["mu"] <= 0.0:
        raise CrossingCharacteristicsError(f"the {family} characteristic reaches the line from downstream",
                                           where, (state["x"], state["y"]))
    if not (state["p_minus"] > 0.0 and np.isfinite(state["p_minus"])):
        raise ConvergenceError("discontinuity node: non-positive pressure on the minus side", where,
                               (state["x"], state["y"]))
    return dict(state)
