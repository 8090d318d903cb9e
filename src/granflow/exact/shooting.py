"""The shooting of the radial field on ``t = 1/s(0)``: the residual at the wall and its root.

The radial field (:mod:`.radial`) is integrated from the axis, where ``s(0) = s0`` is free, to the
wall, where ``psi(theta_w)`` must equal the wall's ``psi_w`` (:func:`granflow.physics.wall_psi`).
The unknown is ``t = 1/s0``, so that the weightless limit ``s0 -> infinity`` is ``t = 0``, an
ordinary member of the family; the root wanted is the smallest ``t`` (the largest ``s0``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NoSolutionError
from ..physics import PASSIVE, Wall
from ._common import _HALF_PI, brentq, minimize_scalar
from .ode import _RTOL, _Fold, _integrate_tau_to_fold, _integrate_theta

# Tolerance of the bracket scan of the shooting (the root is polished at _RTOL).
_SCAN_RTOL = 1e-9
# s(0) = 1/t is scanned on a log grid, 3 points per decade, from t = 0 (the weightless limit
# s(0) -> infinity) and t = 1e-6 up to t = 1e4, or ~100/theta_w for tiny half-angles (s(0) ~
# 3 theta_w for small half-angles and rough walls; very small s(0) make the cone's axis boundary
# layer expensive to integrate).


def _t_grid(theta_w):
    top = max(4.0, math.ceil(math.log10(1.0 / theta_w)) + 1.0)
    return np.concatenate(([0.0], np.logspace(-6.0, top, int(round(3 * (top + 6.0))) + 1)))



class _RootScan:
    """A shooting residual evaluated once per ``t``, with the bracket searches of :func:`_find_root`.

    ``residual(t)`` returns a float or ``None`` where the integration fails.
    """

    def __init__(self, residual, verify):
        self.residual = residual
        self.verify = verify
        self.cache = {}

    def value(self, t):
        if t not in self.cache:
            self.cache[t] = self.residual(t)
        return self.cache[t]

    def boundary(self, t_valid, t_fail, g_ref):
        """Valid point next to the failure between a valid and a failing t (bisection).

        Stops early at a valid point whose residual has the sign opposite to ``g_ref`` (the last
        valid residual before the failed stretch): that closes a bracket.
        """
        for _ in range(60):
            mid = 0.5 * (t_valid + t_fail)
            if mid in (t_valid, t_fail):
                break
            g = self.value(mid)
            if g is None:
                t_fail = mid
            else:
                t_valid = mid
                if g_ref is not None and g * g_ref <= 0.0:
                    break
        return t_valid

    def refine(self, ta, tb):
        """Root in a sign-change bracket, or None (a jump, or a failure inside the bracket)."""
        try:
            root = _brent(self.value, ta, tb)
        except _Fold:
            return None
        g = self.value(root)
        return root if g is not None and abs(g) <= self.verify else None


def _find_root(residual, grid, verify=1e-9):
    """Smallest ``t = 1/s0 >= 0`` (largest ``s0``) where ``residual`` has a root.

    ``residual(t)`` returns a float or ``None`` where the integration fails.  The scan runs along
    ``grid`` from ``t = 0`` (weightless limit) upward; across a failed stretch the valid end
    next to the failure is located by bisection.  Every sign change is refined by ``brentq`` and
    accepted only if ``|residual| <= verify`` there (a sign change can also be a jump of the
    residual, as for a fully rough cone, where the fold of the solution disappears).  Without an
    accepted root on the grid, the extremum closest to zero is refined (two roots may sit between
    grid points near a fold of the solution branch, e.g. near the critical half-angle of a cone).
    Returns ``t`` or ``None``.
    """
    scan = _RootScan(residual, verify)
    value = scan.value
    points = []  # valid (t, g), in increasing t
    previous = None
    for t in grid:
        t = float(t)
        g = value(t)
        if previous is not None:
            t_prev, g_prev = previous
            if g_prev is not None and g is None:
                tb = scan.boundary(t_prev, t, g_prev)
                points.append((tb, value(tb)))
            elif g_prev is None and g is not None:
                last = next((p for p in reversed(points) if p is not None), None)
                tb = scan.boundary(t, t_prev, None if last is None else last[1])
                points.append(None)  # a sign change across a failed stretch is no bracket
                points.append((tb, value(tb)))
        if g is not None:
            points.append((t, g))
        previous = (t, g)
        # stop at the first accepted root
        if len(points) >= 2 and points[-2] is not None and points[-1] is not None:
            (ta, ga), (tb_, gb) = points[-2], points[-1]
            if ga == 0.0:
                return ta
            if ga * gb < 0.0:
                root = scan.refine(ta, tb_)
                if root is not None:
                    return root
    return _root_at_extremum(scan, [p for p in points if p is not None])


def _root_at_extremum(scan, points):
    """The root of :func:`_find_root` when the grid ``points`` (valid ``(t, g)``) bracket none
    that is accepted: the extremum of the residual nearest to zero is refined, and the root
    between it and the last valid point before it, or ``None``."""
    value = scan.value
    if not points:
        return None
    if points[-1][1] == 0.0:
        return points[-1][0]
    # no accepted root: refine the extremum nearest to zero
    sign = 1.0 if points[0][1] < 0.0 else -1.0  # maximise g if it starts negative, else minimise
    k = int(np.argmax([sign * g for _, g in points]))
    if k == 0 or sign * points[k][1] > 0.0:
        return None  # the grid already showed positive values: they belonged to rejected brackets
    lo = points[k - 1][0]
    hi = points[k + 1][0] if k + 1 < len(points) else points[k][0] * 10.0
    lo_u = math.log(max(lo, 1e-9))
    hi_u = math.log(hi)

    def objective(u):
        g = value(math.exp(u))
        return 1e3 if g is None else -sign * g

    res = minimize_scalar(objective, bounds=(lo_u, hi_u), method="bounded",
                          options={"xatol": 1e-8})
    t_ext = math.exp(res.x)
    g_ext = value(t_ext)
    if g_ext is None or sign * g_ext <= 0.0:
        return None
    # bracket between the last valid point before the extremum and the extremum
    ta = max((p for p in points if p[0] < t_ext), key=lambda p: p[0], default=None)
    if ta is None or ta[1] * g_ext >= 0.0:
        return None
    return scan.refine(ta[0], t_ext)


def _brent(value, a, b):
    def f(t):
        g = value(t)
        if g is None:
            raise _Fold(float("nan"), "failure inside a bracket")
        return g

    return brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)


def _no_solution(theta_w, phi, phi_w, geometry, psi_w):
    # The parameter to change: a cone loses its radial field above a critical half-angle
    # (granflow massflow), theta_w; a wedge's field exists up to nearly 90 degrees of half-angle
    # once phi is large enough for the wall (at theta_w = 23: from phi = 12 to 20 deg, by the
    # wall friction), phi.
    conical = geometry == "conical"
    extra = (" (above the critical cone half-angle?)" if conical
             else " (phi too small, or the wall too rough, for this half-angle?)")
    return NoSolutionError(
        "theta_w" if conical else "phi",
        f"no radial stress field for theta_w = {math.degrees(theta_w):.6g} deg, "
        f"phi = {math.degrees(phi):.6g} deg, phi_w = {math.degrees(phi_w):.6g} deg ({geometry}): "
        f"psi(theta_w) reaches the wall value {math.degrees(psi_w):.6g} deg for no s(0) > 0{extra}",
    )


def _residual_function(theta_w, phi, phi_w, geometry, rtol=_RTOL):
    """Shooting residual ``t -> psi(theta_w) - psi_w`` (``None`` where the integration fails).

    For a fully rough wall (``phi_w >= phi``: ``psi_w = theta_w + eps``, the wall point is the fold
    ``D = 0`` itself) the residual is ``theta_w - theta_fold``, the shooting placing the fold on the
    wall.  Returns ``(residual, psi_w, rough)``.
    """
    conical = geometry == "conical"
    sin_phi = math.sin(phi)
    wall = Wall(theta_w + _HALF_PI, phi, phi_w)
    psi_w = float(wall.psi(PASSIVE, psi_ref=theta_w))
    rough = wall.rough

    if not rough:
        def residual(t):
            try:
                sol = _integrate_theta(t, theta_w, sin_phi, conical, rtol=rtol)
            except _Fold:
                return None
            return float(sol.y[1, -1]) + theta_w - psi_w
    else:
        theta_stop = min(_HALF_PI, theta_w + 0.5)

        def residual(t):
            try:
                sol, folded = _integrate_tau_to_fold(t, theta_stop, sin_phi, conical, rtol=rtol)
            except _Fold:
                return None
            theta_end = float(sol.y_events[0][0][0]) if folded else theta_stop
            return theta_w - theta_end

    return residual, psi_w, rough


def _shoot(theta_w, phi, phi_w, geometry):
    """Return ``(t, parameter, psi_w)`` of the radial field, ``t = 1/s(0)``, or raise NoSolutionError.

    The scan for a bracket integrates at ``rtol = 1e-9`` (:data:`_SCAN_RTOL`); the root is then
    polished with the full-accuracy residual (``rtol = 1e-12``), falling back to a full-accuracy
    scan if the polish fails.
    """
    coarse, psi_w, rough = _residual_function(theta_w, phi, phi_w, geometry, rtol=_SCAN_RTOL)
    grid = _t_grid(theta_w)
    t = _find_root(coarse, grid, verify=1e-7)
    if t is None or t <= 0.0:
        raise _no_solution(theta_w, phi, phi_w, geometry, psi_w)
    fine, _, _ = _residual_function(theta_w, phi, phi_w, geometry)
    polished = _polish(fine, t)
    if polished is None:
        polished = _find_root(fine, grid)
        if polished is None or polished <= 0.0:
            raise _no_solution(theta_w, phi, phi_w, geometry, psi_w)
    return polished, ("tau" if rough else "theta"), psi_w


def _polish(residual, t0, verify=1e-9):
    """Root of ``residual`` near the approximate root ``t0`` (relative brackets growing from 1e-8)."""
    g0 = residual(t0)
    if g0 is None:
        return None
    if g0 == 0.0:
        return t0
    step = 1e-8
    while step < 1e-2:
        for a, b in ((t0 * (1.0 - step), t0), (t0, t0 * (1.0 + step))):
            ga = residual(a) if a != t0 else g0
            gb = residual(b) if b != t0 else g0
            if ga is not None and gb is not None and ga * gb <= 0.0:
                try:
                    root = _brent(lambda t: residual(t), a, b)
                except (_Fold, ValueError):
                    return None
                g = residual(root)
                return root if g is not None and abs(g) <= verify else None
        step *= 10.0
    return None
