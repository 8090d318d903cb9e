"""Exact and semi-exact reference solutions: Rankine, Prandtl, Lancellotta, Jenike, the corner fields.

Conventions are those of :mod:`granflow.physics`: ``x`` vertical upward, ``y`` horizontal, gravity
along ``-x``, stresses tension positive, ``sxx = -p + q cos 2psi``, ``syy = -p - q cos 2psi``,
``sxy = q sin 2psi`` with ``q = p sin(phi)`` and ``psi`` the direction of the algebraically largest
(least compressive) principal stress.  All angles are in radians.

Contents
--------
* :func:`rankine_p`, :func:`rankine_psi` -- the Rankine states below a flat, loaded top surface.
* :func:`prandtl_nq` -- Prandtl's bearing-capacity factor of a weightless half-space.
* :func:`lancellotta_kp` -- passive earth pressure on a rough vertical wall (Lancellotta 2002).
* :func:`radial_field`, :class:`RadialField` -- Jenike's radial stress field in a converging wedge
  (plane strain) or cone (axisymmetric, Haar-von Karman hoop stress), with the radial velocity field
  of the wedge.
* :func:`conical_critical_half_angle` -- the largest cone half-angle with a radial field.

The radial field
----------------
Polar coordinates ``(r, theta)`` about the apex, ``x = r cos(theta)``, ``y = r sin(theta)``,
``theta`` measured from the upward axis.  With ``p = rho g r s(theta)``, ``psi = psi(theta)`` and
``delta = psi - theta`` (the angle from ``e_r`` to ``s1``) the stresses in the polar frame are

    sigma_rr = -p + q cos 2delta,   sigma_tt = -p - q cos 2delta,   sigma_rt = q sin 2delta,

and the body force is ``(-rho g cos(theta), rho g sin(theta))`` in ``(e_r, e_theta)``.  Plane polar
equilibrium,

    d sigma_rr/dr + (1/r) d sigma_rt/dtheta + (sigma_rr - sigma_tt)/r - rho g cos(theta) = 0,
    d sigma_rt/dr + (1/r) d sigma_tt/dtheta + 2 sigma_rt / r        + rho g sin(theta) = 0,

gives, with ``S = sin(phi)``, ``c = cos 2delta``, ``n = sin 2delta``, the linear system (wedge)

    s' S n              + delta' 2 s S c = cos(theta) + s (1 - 3 S c)              (E1)
    s' (-1 - S c)       + delta' 2 s S n = -sin(theta) - 3 s S n                   (E2)

and ``psi' = delta' + 1``.  For the cone, the spherical equilibrium equations with the hoop stress
``sigma_hoop = -p (1 + S)`` (major compressive principal stress, passive Haar-von Karman) add the
terms ``(sigma_rr - sigma_hoop + sigma_rt cot(theta))/r`` to the first and
``((sigma_tt - sigma_hoop) cot(theta) + sigma_rt)/r`` to the second equation:

    (E1, cone)  right-hand side  - s S (c + 1 + n cot(theta))
    (E2, cone)  right-hand side  - s S (n + (1 - c) cot(theta)).

Both systems have the determinant ``D = 2 s S (S + cos 2delta)``, which vanishes where the radial
direction is a characteristic (``|delta| = eps = pi/4 + phi/2``).  On the axis ``psi = 0``, ``s' = 0``
and ``psi'(0) = (1 + s0 (1 - S)) / (k s0 S)`` with ``k = 2`` (wedge) or ``k = 4`` (cone, where
``n cot(theta) -> 2 delta'(0)``).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .errors import CharacteristicCurveError, NoSolutionError, ParameterError
from .physics import PASSIVE, normalise_state, wall_psi
from ._files import atomic_file


# scipy.integrate and scipy.optimize take 0.3-0.7 s to import: only the paths that integrate
# or shoot (a free-surface corner, the radial field, the critical angles) pay for them.
def solve_ivp(*args, **kwargs):
    """:func:`scipy.integrate.solve_ivp`, imported on first use."""
    from scipy.integrate import solve_ivp as _solve_ivp

    return _solve_ivp(*args, **kwargs)


def brentq(*args, **kwargs):
    """:func:`scipy.optimize.brentq`, imported on first use."""
    from scipy.optimize import brentq as _brentq

    return _brentq(*args, **kwargs)


def minimize_scalar(*args, **kwargs):
    """:func:`scipy.optimize.minimize_scalar`, imported on first use."""
    from scipy.optimize import minimize_scalar as _minimize_scalar

    return _minimize_scalar(*args, **kwargs)
from ._version import __version__

with open(__file__, "rb") as _source:
    _SOURCE_DIGEST = hashlib.sha1(_source.read()).hexdigest()[:16]

__all__ = [
    "rankine_p",
    "rankine_psi",
    "prandtl_nq",
    "lancellotta_kp",
    "RadialField",
    "radial_field",
    "conical_critical_half_angle",
]

_HALF_PI = 0.5 * math.pi


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _check_phi(phi, name="phi"):
    phi_arr = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(phi_arr)) or np.any(phi_arr <= 0.0) or np.any(phi_arr >= _HALF_PI):
        raise ParameterError(name, f"must lie in (0, 90) degrees, got {_deg_text(phi_arr)}")
    return phi_arr


def _check_unit_weight(unit_weight):
    w = np.asarray(unit_weight, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w < 0.0):
        raise ParameterError("unit_weight", f"rho*g must be finite and >= 0 N/m^3, got {unit_weight!r}")
    return w


def _deg_text(angle):
    a = np.degrees(np.asarray(angle, dtype=float))
    if a.ndim == 0:
        return f"{float(a):.6g} deg"
    return f"{np.array2string(a, precision=6)} deg"


def _as_output(a):
    """Return a float for 0-d results, the array otherwise."""
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


# --------------------------------------------------------------------------------------------
# Rankine states, Prandtl, Lancellotta
# --------------------------------------------------------------------------------------------


def rankine_psi(state):
    """Principal direction ``psi`` of the Rankine state below a flat horizontal top surface.

    On the surface ``sxy = 0``, so ``s1`` is vertical or horizontal:

    * passive (``"passive"``/``"discharge"``, horizontal compression dominant): ``psi = 0``,
      ``s1`` (least compressive) vertical;
    * active (``"active"``/``"filling"``): ``psi = pi/2``.

    Parameters
    ----------
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.

    Returns
    -------
    float
        ``0`` or ``pi/2`` (radians).
    """
    return 0.0 if normalise_state(state) == PASSIVE else _HALF_PI


def rankine_p(x, x_top, surcharge, phi, unit_weight, state):
    """Mean pressure ``p`` of the Rankine state below a flat top surface.

    The top surface ``x = x_top`` carries the vertical surcharge ``q0 >= 0`` (compression), so that
    ``sxx = -q0`` and ``sxy = 0`` there.  Below it ``psi`` is uniform (:func:`rankine_psi`) and the
    vertical stress grows with the weight of the overburden, ``sxx = -(q0 + rho g (x_top - x))``.
    With ``sxx = -p (1 -+ sin phi)`` for ``psi = 0`` or ``pi/2``:

        passive:  p = (q0 + rho g (x_top - x)) / (1 - sin phi),     psi = 0
        active:   p = (q0 + rho g (x_top - x)) / (1 + sin phi),     psi = pi/2

    The field satisfies ``d sxx/dx + d sxy/dy = rho g`` and ``d sxy/dx + d syy/dy = 0`` exactly; its
    characteristics are straight lines.

    Parameters
    ----------
    x : float or array_like
        Height of the points (m), ``x <= x_top``.
    x_top : float
        Height of the top surface (m).
    surcharge : float
        ``q0 >= 0`` (Pa), vertical compression on the surface; ``0`` is a free surface.
    phi : float
        Angle of internal friction (radians), in (0, pi/2).
    unit_weight : float
        ``rho g >= 0`` (N/m^3).
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.

    Returns
    -------
    float or ndarray
        ``p`` (Pa, compression positive), shaped like ``x``.

    Raises
    ------
    ParameterError
        For ``phi`` outside (0, 90) degrees, negative surcharge or unit weight, points above the
        surface, or an unknown state.
    """
    state = normalise_state(state)
    phi = float(_check_phi(phi))
    unit_weight = float(_check_unit_weight(unit_weight))
    q0 = float(surcharge)
    if not (np.isfinite(q0) and q0 >= 0.0):
        raise ParameterError("surcharge", f"must be finite and >= 0 Pa, got {surcharge!r}")
    x = np.asarray(x, dtype=float)
    x_top = float(x_top)
    depth = x_top - x
    if np.any(depth < -1e-12 * max(1.0, abs(x_top))):
        raise ParameterError("x", f"points must lie at or below the top surface x_top = {x_top:.6g} m")
    depth = np.maximum(depth, 0.0)
    sin_phi = math.sin(phi)
    factor = 1.0 - sin_phi if state == PASSIVE else 1.0 + sin_phi
    return _as_output((q0 + unit_weight * depth) / factor)


def prandtl_nq(phi):
    """Prandtl's bearing-capacity factor of a weightless half-space under a strip load.

        N_q = tan^2(pi/4 + phi/2) exp(pi tan(phi))

    ``N_q`` is the ratio of the collapse pressure under the strip to the surcharge beside it: a
    passive Rankine zone below the loaded strip, a centred fan turning ``psi`` by ``pi/2`` and an
    active Rankine zone below the surcharge.

    Parameters
    ----------
    phi : float or array_like
        Angle of internal friction (radians), in [0, pi/2); ``phi = 0`` gives 1.

    Returns
    -------
    float or ndarray
    """
    phi_arr = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(phi_arr)) or np.any(phi_arr < 0.0) or np.any(phi_arr >= _HALF_PI):
        raise ParameterError("phi", f"must lie in [0, 90) degrees, got {_deg_text(phi_arr)}")
    return _as_output(np.tan(0.25 * np.pi + 0.5 * phi_arr) ** 2 * np.exp(np.pi * np.tan(phi_arr)))


def lancellotta_kp(phi, delta):
    """Passive earth-pressure coefficient of a weightless soil on a rough vertical wall.

    Lancellotta (2002): a Rankine zone under the surcharge ``q``, a centred fan at the wall top and
    a uniform zone along the wall give the exact wall normal stress ``sigma_n = K_p q`` with

        K_p = cos(delta) / (1 - sin phi) [cos(delta) + sqrt(sin^2 phi - sin^2 delta)]
              * exp(2 theta tan phi),
        2 theta = asin(sin(delta) / sin(phi)) + delta.

    ``phi = 30``, ``delta = 15`` degrees gives ``K_p = 4.2877``; ``delta = 0`` gives the Rankine
    value ``(1 + sin phi)/(1 - sin phi)``.

    Parameters
    ----------
    phi : float or array_like
        Angle of internal friction (radians), in (0, pi/2).
    delta : float or array_like
        Wall friction angle (radians), ``0 <= delta <= phi``.

    Returns
    -------
    float or ndarray
    """
    phi_arr = _check_phi(phi)
    delta_arr = np.asarray(delta, dtype=float)
    if not np.all(np.isfinite(delta_arr)) or np.any(delta_arr < 0.0) or np.any(delta_arr > phi_arr):
        raise ParameterError(
            "delta", f"wall friction must lie in [0, phi] = [0, {_deg_text(np.max(phi_arr))}], "
            f"got {_deg_text(delta_arr)}"
        )
    sin_phi = np.sin(phi_arr)
    ratio = np.clip(np.sin(delta_arr) / sin_phi, -1.0, 1.0)
    two_theta = np.arcsin(ratio) + delta_arr
    root = np.sqrt(np.maximum(sin_phi**2 - np.sin(delta_arr) ** 2, 0.0))
    kp = (
        np.cos(delta_arr) / (1.0 - sin_phi) * (np.cos(delta_arr) + root)
        * np.exp(two_theta * np.tan(phi_arr))
    )
    return _as_output(kp)


# --------------------------------------------------------------------------------------------
# Radial stress field: the ODE system
# --------------------------------------------------------------------------------------------

_GEOMETRIES = {"wedge": "wedge", "plane": "wedge", "conical": "conical", "cone": "conical"}

# Integration tolerances of the stress ODE (the field is a reference: keep it near round-off).
_RTOL = 1e-12
_ATOL = 1e-14
# ``S + cos 2delta`` below this ends an integration: the radial direction has become (numerically)
# a characteristic and the system (E1)-(E2) is singular.  ``S + cos 2delta ~ 2 cos(phi) (eps -
# |delta|)`` so this is ``|delta|`` within ~1e-9 of ``eps``.
_FOLD_TOL = 1e-9
# Tolerance of the bracket scan of the shooting (the root is polished at _RTOL).
_SCAN_RTOL = 1e-9
# s(0) = 1/t is scanned on a log grid, 3 points per decade, from t = 0 (the weightless limit
# s(0) -> infinity) and t = 1e-6 up to t = 1e4, or ~100/theta_w for tiny half-angles (s(0) ~
# 3 theta_w for small half-angles and rough walls; very small s(0) make the cone's axis boundary
# layer expensive to integrate).


def _t_grid(theta_w):
    top = max(4.0, math.ceil(math.log10(1.0 / theta_w)) + 1.0)
    return np.concatenate(([0.0], np.logspace(-6.0, top, int(round(3 * (top + 6.0))) + 1)))


class _Fold(Exception):
    """Internal: the integration reached ``D = 0`` (or ``s <= 0``) before the wall."""

    def __init__(self, theta, reason):
        self.theta = theta
        self.reason = reason
        super().__init__(reason)


def _numerators(theta, s, delta, t, sin_phi, conical):
    """``(N_s, N_delta, D)`` with ``s' = N_s / D``, ``delta' = N_delta / D`` (Cramer on E1-E2).

    ``t`` multiplies the gravity terms: the unknown is ``s_hat = s / s0 = t s`` with ``t = 1/s0``,
    so that ``t = 0`` (``s0 -> infinity``, the weightless limit) is an ordinary member of the family.
    ``theta > 0`` for the cone.
    """
    c = math.cos(2.0 * delta)
    n = math.sin(2.0 * delta)
    S = sin_phi
    a11 = S * n
    a12 = 2.0 * s * S * c
    a21 = -1.0 - S * c
    a22 = 2.0 * s * S * n
    b1 = t * math.cos(theta) + s * (1.0 - 3.0 * S * c)
    b2 = -t * math.sin(theta) - 3.0 * s * S * n
    if conical:
        cot = math.cos(theta) / math.sin(theta)
        # 1 - cos 2delta = 2 sin^2 delta, without cancellation near the axis
        b1 -= s * S * (c + 1.0 + n * cot)
        b2 -= s * S * (n + 2.0 * math.sin(delta) ** 2 * cot)
    det = 2.0 * s * S * (S + c)  # = a11 a22 - a12 a21
    return b1 * a22 - a12 * b2, a11 * b2 - a21 * b1, det


def _axis_delta_slope(s, t, sin_phi, conical):
    """``delta'(0) = psi'(0) - 1``: ``(t + s (1 - 3S)) / (2 s S)`` (wedge), ``(t + s(1 - 5S))/(4 s S)``."""
    if conical:
        return (t + s * (1.0 - 5.0 * sin_phi)) / (4.0 * s * sin_phi)
    return (t + s * (1.0 - 3.0 * sin_phi)) / (2.0 * s * sin_phi)


def _rhs_theta(theta, y, t, sin_phi, conical):
    """Right-hand side in ``theta``: ``y = (s_hat, delta, F2)``.

    ``F2'/F2 = -2 sin 2delta / (cos 2delta + S) = -4 s S sin 2delta / D``: the wedge's velocity
    profile, for either shape (the cone's is ``F2^(3/2)``, :func:`_velocity_factor`; keeping the
    integrated system the same for both keeps the step-size control, and so the shooting and
    the mass-flow limit, independent of the velocity).
    """
    s, delta, F = y[0], y[1], y[2]
    if theta == 0.0:
        # axis: s' = 0, F' = 0 (sin 2delta = 0); for the cone n cot(theta) is 0/0 there
        return [0.0, _axis_delta_slope(s, t, sin_phi, conical), 0.0]
    Ns, Nd, det = _numerators(theta, s, delta, t, sin_phi, conical)
    return [Ns / det, Nd / det, -4.0 * s * sin_phi * math.sin(2.0 * delta) * F / det]


def _velocity_factor(conical):
    """``m`` in ``F'/F = -m sin 2delta / (cos 2delta + sin phi)``: ``m = n + 1`` for ``u_r = -F/r^n``.

    ``F = F2^(m/2)`` with ``F2`` the integrated wedge profile (``m = 2``), since ``ln F`` is ``m``
    times the same integral.

    Incompressibility of a radial flow (``u_theta = 0``) fixes ``n``: ``d(r u_r)/dr = 0`` in the
    plane (``n = 1``), ``d(r^2 u_r)/dr = 0`` in the cone (``n = 2``, the hoop strain rate
    ``u_r/r`` adds to the meridian ones).  The double-shearing condition (the velocity change
    along each characteristic parallel to the other family, plus the rotation term, which
    vanishes here: ``u . grad psi = u_r dpsi/dr = 0``) reads in the polar frame
    ``(e_rr - e_tt) sin 2delta - 2 e_rt (cos 2delta + sin phi) = 0`` with
    ``e_rr - e_tt = (n + 1) F / r^(n+1)`` and ``2 e_rt = (1/r) du_r/dtheta = -F'/r^(n+1)``
    (the ``sin phi`` part is the spin term, ``-(1/r) du_r/dtheta = -2 e_rt`` for this flow).
    """
    return 3.0 if conical else 2.0


def _rhs_tau(tau, y, t, sin_phi, conical):
    """Right-hand side in the arc length ``tau`` of the curve ``(theta, delta)``.

    ``y = (theta, s_hat, delta, F)``, and
    ``d(theta, s, delta)/dtau = (D, N_s, N_delta) / hypot(D, N_delta)`` is regular where ``D = 0``:
    it is used for a fully rough wall, whose wall point is exactly the fold ``|delta| = eps``.
    """
    theta, s, delta, F = y
    if theta <= 0.0:
        det = 2.0 * s * sin_phi * (sin_phi + 1.0)
        Nd = _axis_delta_slope(s, t, sin_phi, conical) * det
        Ns = 0.0
    else:
        Ns, Nd, det = _numerators(theta, s, delta, t, sin_phi, conical)
    norm = math.hypot(det, Nd)
    dF = -4.0 * s * sin_phi * math.sin(2.0 * delta) * F
    return [det / norm, Ns / norm, Nd / norm, dF / norm]


def _fold_event_theta(theta, y, t, sin_phi, conical):
    return sin_phi + math.cos(2.0 * y[1]) - _FOLD_TOL


_fold_event_theta.terminal = True
_fold_event_theta.direction = -1


def _positive_event_theta(theta, y, t, sin_phi, conical):
    return y[0]


_positive_event_theta.terminal = True
_positive_event_theta.direction = -1


def _fold_event_tau(tau, y, t, sin_phi, conical):
    return sin_phi + math.cos(2.0 * y[2])


_fold_event_tau.terminal = True
_fold_event_tau.direction = -1


def _positive_event_tau(tau, y, t, sin_phi, conical):
    return y[1]


_positive_event_tau.terminal = True
_positive_event_tau.direction = -1


def _integrate_theta(t, theta_w, sin_phi, conical, dense=False, rtol=_RTOL):
    """Integrate ``(s_hat, delta, F)`` from the axis to ``theta_w``; raise :class:`_Fold` on failure."""
    with np.errstate(under="ignore"):  # scipy's step-size floor underflows near theta = 0
        sol = solve_ivp(
            _rhs_theta, (0.0, theta_w), [1.0, 0.0, 1.0], method="DOP853", rtol=rtol,
            atol=_ATOL * rtol / _RTOL,
            args=(t, sin_phi, conical), events=(_fold_event_theta, _positive_event_theta),
            dense_output=dense,
        )
    if sol.status == 1:
        if sol.t_events[0].size:
            raise _Fold(float(sol.t_events[0][0]), "characteristic")
        raise _Fold(float(sol.t_events[1][0]), "nonpositive")
    if sol.status != 0:
        raise _Fold(float(sol.t[-1]), sol.message)
    return sol


def _integrate_tau_to_fold(t, theta_stop, sin_phi, conical, dense=False, rtol=_RTOL):
    """Integrate in ``tau`` until the fold ``S + cos 2delta = 0`` or ``theta = theta_stop``.

    Returns ``(sol, folded)``.
    """

    def stop(tau, y, t_, S_, c_):
        return y[0] - theta_stop

    stop.terminal = True
    stop.direction = 1
    with np.errstate(under="ignore"):
        sol = solve_ivp(
            _rhs_tau, (0.0, 10.0), [0.0, 1.0, 0.0, 1.0], method="DOP853", rtol=rtol,
            atol=_ATOL * rtol / _RTOL,
            args=(t, sin_phi, conical), events=(_fold_event_tau, _positive_event_tau, stop),
            dense_output=dense,
        )
    if sol.status == 1 and sol.t_events[1].size:
        raise _Fold(float(sol.y_events[1][0][0]), "nonpositive")
    if sol.status == 1 and sol.t_events[0].size:
        return sol, True
    if sol.status == 1:
        return sol, False
    raise _Fold(float(sol.y[0, -1]), sol.message)


# --------------------------------------------------------------------------------------------
# Shooting on t = 1/s0
# --------------------------------------------------------------------------------------------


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
    cache = {}

    def value(t):
        if t not in cache:
            cache[t] = residual(t)
        return cache[t]

    def boundary(t_valid, t_fail, g_ref):
        """Valid point next to the failure between a valid and a failing t (bisection).

        Stops early at a valid point whose residual has the sign opposite to ``g_ref`` (the last
        valid residual before the failed stretch): that closes a bracket.
        """
        for _ in range(60):
            mid = 0.5 * (t_valid + t_fail)
            if mid in (t_valid, t_fail):
                break
            g = value(mid)
            if g is None:
                t_fail = mid
            else:
                t_valid = mid
                if g_ref is not None and g * g_ref <= 0.0:
                    break
        return t_valid

    def refine(ta, tb):
        """Root in a sign-change bracket, or None (a jump, or a failure inside the bracket)."""
        try:
            root = _brent(value, ta, tb)
        except _Fold:
            return None
        g = value(root)
        return root if g is not None and abs(g) <= verify else None

    points = []  # valid (t, g), in increasing t
    previous = None
    for t in grid:
        t = float(t)
        g = value(t)
        if previous is not None:
            t_prev, g_prev = previous
            if g_prev is not None and g is None:
                tb = boundary(t_prev, t, g_prev)
                points.append((tb, value(tb)))
            elif g_prev is None and g is not None:
                last = next((p for p in reversed(points) if p is not None), None)
                tb = boundary(t, t_prev, None if last is None else last[1])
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
                root = refine(ta, tb_)
                if root is not None:
                    return root
    points = [p for p in points if p is not None]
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
    return refine(ta[0], t_ext)


def _brent(value, a, b):
    def f(t):
        g = value(t)
        if g is None:
            raise _Fold(float("nan"), "failure inside a bracket")
        return g

    return brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)


# --------------------------------------------------------------------------------------------
# RadialField
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False, repr=False)
class RadialField:
    """Jenike's radial stress field of a converging wedge or cone (passive, discharge state).

    ``p = rho g r s(theta)``, ``psi = psi(theta)`` in polar coordinates about the apex,
    ``x = r cos(theta)``, ``y = r sin(theta)``, ``theta`` from the upward axis, ``0 <= theta <=
    theta_w`` (the right wall ``y = x tan(theta_w)``).  Built by :func:`radial_field`; see the module
    docstring for the ODE system.  By symmetry, the methods taking Cartesian points also accept the
    mirrored half ``y < 0`` (``s`` even, ``psi`` odd in ``theta``).

    Attributes
    ----------
    theta_w, phi, phi_w : float
        Wall half-angle, internal and wall friction angles (radians).
    geometry : str
        ``"wedge"`` (plane strain) or ``"conical"`` (axisymmetric).
    s_axis : float
        ``s(0)``.
    s_wall, psi_wall : float
        ``s(theta_w)`` and ``psi(theta_w)`` (radians), ``psi_wall`` equal to
        :func:`granflow.physics.wall_psi` of the wall.
    wall_stress_ratio : float
        ``sigma_n / (rho g r)`` on the wall, compression positive:
        ``s_w (1 + sin(phi) cos 2delta_w)``, ``delta_w = psi_w - theta_w``.
    arc_cauchy_margin : float
        ``(pi/4 - phi/2) - max |psi - theta|`` over the arc ``r = R``: positive when the arc is a
        valid (nowhere characteristic) Cauchy line for the characteristic solver.
    """

    theta_w: float
    phi: float
    phi_w: float
    geometry: str
    s_axis: float
    s_wall: float
    psi_wall: float
    wall_stress_ratio: float
    _solution: object = field(repr=False)
    _parameter: str = field(repr=False)  # "theta" or "tau" (fully rough wall)
    _t: float = field(repr=False)

    # ---- scalar properties ----------------------------------------------------------------

    @property
    def delta_wall(self) -> float:
        """``psi_wall - theta_w``, the angle from the wall's radial direction to ``s1``."""
        return self.psi_wall - self.theta_w

    @property
    def psi_axis_slope(self) -> float:
        """``psi'(0) = (1 + s0 (1 - sin phi)) / (k s0 sin phi)``, ``k = 2`` (wedge) or 4 (cone)."""
        k = 4.0 if self.geometry == "conical" else 2.0
        S = math.sin(self.phi)
        return (1.0 + self.s_axis * (1.0 - S)) / (k * self.s_axis * S)

    @property
    def arc_cauchy_margin(self) -> float:
        """``(pi/4 - phi/2) - max |psi - theta|`` on the arc (radians, sampled at 2001 angles)."""
        theta = np.linspace(0.0, self.theta_w, 2001)
        delta = np.abs(self.psi(theta) - theta)
        return float(0.25 * np.pi - 0.5 * self.phi - np.max(delta))

    # ---- fields of theta ------------------------------------------------------------------

    def _check_theta(self, theta):
        theta = np.asarray(theta, dtype=float)
        tol = 1e-9 * max(1.0, self.theta_w)
        if np.any(~np.isfinite(theta)) or np.any(theta < -tol) or np.any(theta > self.theta_w + tol):
            raise ValueError(
                f"theta must lie in [0, theta_w] = [0, {math.degrees(self.theta_w):.6g}] degrees"
            )
        return np.clip(theta, 0.0, self.theta_w)

    def _state(self, theta):
        """``(s_hat, delta, F)`` at the (checked) angles ``theta``, an array of shape (3,) + theta.shape."""
        theta = np.asarray(theta, dtype=float)
        flat = theta.ravel()
        if self._parameter == "theta":
            y = self._solution.sol(flat)
        else:
            y = self._solution.sol(self._tau_of_theta(flat))[1:]
        return y.reshape((3,) + theta.shape)

    def _tau_of_theta(self, theta):
        """Invert the monotone ``theta(tau)`` of the fully-rough solution by bisection."""
        sol = self._solution
        tau_nodes = sol.t
        theta_nodes = np.maximum.accumulate(sol.y[0])
        idx = np.clip(np.searchsorted(theta_nodes, theta), 1, tau_nodes.size - 1)
        lo = tau_nodes[idx - 1].copy()
        hi = tau_nodes[idx].copy()
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = sol.sol(mid)[0] < theta
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        return 0.5 * (lo + hi)

    def s(self, theta):
        """Dimensionless pressure ``s = p / (rho g r)`` at the polar angles ``theta`` in [0, theta_w]."""
        theta = self._check_theta(theta)
        return _as_output(self._state(theta)[0] / self._t)

    def psi(self, theta):
        """``psi(theta)`` (radians) at the polar angles ``theta`` in [0, theta_w]."""
        theta = self._check_theta(theta)
        return _as_output(self._state(theta)[1] + theta)

    def F(self, theta):
        """Velocity profile ``F(theta)``, ``F(0) = 1``: ``u_r = -F(theta)/r`` (wedge), ``-F(theta)/r^2`` (cone).

        ``F'/F = -m sin(2 delta) / (cos(2 delta) + sin(phi))``, ``delta = psi - theta``, with
        ``m = 2`` (wedge) or ``m = 3`` (cone): the double-shearing condition that the velocity
        change along each stress characteristic be parallel to the other family (the reference
        paper's eqs. 10-11, with ``u . grad psi = 0`` here), with the incompressibility of a radial flow,
        ``d(r u_r)/dr = 0`` in the plane and ``d(r^2 u_r)/dr = 0`` in the cone (the hoop strain
        rate ``u_r / r``).  Equations as in the review of double shearing by Cox, Thamwattana,
        McCue and Hill (2008), plane and axisymmetric.
        """
        theta = self._check_theta(theta)
        return _as_output(self._profile(self._state(theta)[2]))

    def _profile(self, f2):
        """The shape's velocity profile from the integrated wedge profile ``F2``: ``F2^(m/2)``."""
        m = _velocity_factor(self.geometry == "conical")
        return f2 if m == 2.0 else f2 ** (0.5 * m)

    def profile(self, n=91):
        """``(theta, s, psi)`` at ``n`` equally spaced angles from the axis to the wall."""
        n = int(n)
        if n < 2:
            raise ParameterError("n", f"need at least 2 points, got {n}")
        theta = np.linspace(0.0, self.theta_w, n)
        y = self._state(theta)
        return theta, y[0] / self._t, y[1] + theta

    # ---- Cartesian fields -----------------------------------------------------------------

    def _polar(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        x, y = np.broadcast_arrays(x, y)
        r = np.hypot(x, y)
        theta = np.arctan2(y, x)
        sign = np.where(theta < 0.0, -1.0, 1.0)
        return r, theta, sign, self._check_theta(np.abs(theta))

    def p_psi_at(self, x, y, unit_weight):
        """``(p, psi)`` of the radial field at the Cartesian points ``(x, y)``.

        ``p = rho g r s(theta)``, ``r = hypot(x, y)``, ``theta = arctan2(y, x)``; the points must lie
        inside the hopper, ``|theta| <= theta_w`` (``y < 0`` uses the mirror image:
        ``psi(-theta) = -psi(theta)``).

        Parameters
        ----------
        x, y : array_like
            Coordinates (m) relative to the apex.
        unit_weight : float
            ``rho g >= 0`` (N/m^3).

        Returns
        -------
        p, psi : float or ndarray
            Pressure (Pa, compression positive) and ``psi`` (radians).
        """
        w = float(_check_unit_weight(unit_weight))
        r, _, sign, theta = self._polar(x, y)
        state = self._state(theta)
        p = w * r * state[0] / self._t
        psi = sign * (state[1] + theta)
        return _as_output(p), _as_output(psi)

    def velocity_at(self, x, y, scale=1.0):
        """Cartesian velocity ``(u, v)`` of the radial flow ``u_r = -scale F(theta) / r^k``, ``u_theta = 0``.

        ``k = 1`` for the wedge, ``k = 2`` for the cone.  ``u = u_r cos(theta)`` (vertical, x) and
        ``v = u_r sin(theta)`` (horizontal, y, the distance from the axis in the cone).  The field
        is divergence free (``d(r u_r)/dr = 0``, cone: ``d(r^2 u_r)/dr = 0``) and tangent to the
        walls.  ``scale`` multiplies the field (``u_r = -scale / r^k`` on the axis); the volume flux
        into the apex is ``Q = 2 scale int_0^theta_w F dtheta`` per unit depth through the whole
        symmetric wedge, ``Q = 2 pi scale int_0^theta_w F sin(theta) dtheta`` through the cone.

        Parameters
        ----------
        x, y : array_like
            Coordinates (m) relative to the apex, inside the hopper (``|theta| <= theta_w``, ``r > 0``).
        scale : float
            Multiplier of the field (m^2/s for the wedge, m^3/s for the cone).

        Returns
        -------
        u, v : float or ndarray
            Vertical and horizontal velocity components (m/s).
        """
        r, theta_signed, _, theta = self._polar(x, y)
        if np.any(r <= 0.0):
            raise ValueError("the radial velocity field is singular at the apex r = 0")
        power = 2 if self.geometry == "conical" else 1
        u_r = -float(scale) * self._profile(self._state(theta)[2]) / r ** power
        return _as_output(u_r * np.cos(theta_signed)), _as_output(u_r * np.sin(theta_signed))

    def __repr__(self):
        return (
            f"RadialField(geometry={self.geometry!r}, theta_w={math.degrees(self.theta_w):.6g} deg, "
            f"phi={math.degrees(self.phi):.6g} deg, phi_w={math.degrees(self.phi_w):.6g} deg, "
            f"s_axis={self.s_axis:.10g}, s_wall={self.s_wall:.10g}, "
            f"psi_wall={math.degrees(self.psi_wall):.10g} deg, "
            f"wall_stress_ratio={self.wall_stress_ratio:.10g})"
        )


def _validate_radial(theta_w, phi, phi_w, geometry):
    try:
        geometry_key = _GEOMETRIES[str(geometry).lower()]
    except KeyError:
        raise ParameterError("geometry", f"unknown geometry {geometry!r}; use 'wedge' or 'conical'") from None
    theta_w = float(theta_w)
    if not (np.isfinite(theta_w) and 0.0 < theta_w < _HALF_PI):
        raise ParameterError(
            "theta_w", f"wall half-angle must lie in (0, 90) degrees, got {_deg_text(theta_w)}"
        )
    phi = float(_check_phi(float(phi)))
    phi_w = float(phi_w)
    if not (np.isfinite(phi_w) and 0.0 <= phi_w < _HALF_PI):
        raise ParameterError("phi_w", f"wall friction must lie in [0, 90) degrees, got {_deg_text(phi_w)}")
    return theta_w, phi, phi_w, geometry_key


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
    psi_w = float(wall_psi(theta_w + _HALF_PI, phi, phi_w, PASSIVE, psi_ref=theta_w))
    rough = phi_w >= phi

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


def radial_field(theta_w, phi, phi_w, geometry="wedge"):
    """Jenike's radial stress field of a converging wedge or cone in the discharge (passive) state.

    Solves the ODE system of the module docstring from the axis (``psi = 0``, ``s' = 0``) to the
    wall, shooting on ``s0 = s(0) > 0`` until ``psi(theta_w) = psi_w`` with ``psi_w`` from
    :func:`granflow.physics.wall_psi` for the right wall (outward normal at ``theta_w + pi/2``):
    ``psi_w = theta_w + (omega + phi_w)/2``, ``sin(omega) = sin(phi_w)/sin(phi)``.  The
    integration uses ``solve_ivp`` (DOP853, ``rtol = 1e-12``, ``atol = 1e-14``); the root, located
    by scanning ``s0`` on a log grid from ``s0 = infinity`` down and refined with ``brentq``, is the
    one with the largest ``s0`` (the branch that continues from small half-angles).

    For a fully rough wall (``phi_w >= phi``, so ``psi_w = theta_w + eps``) the wall is an alpha
    characteristic and the wall point is exactly the singular point ``D = 0`` of the system; the
    solution is then integrated in the arc length of the curve ``(theta, delta)`` and the shooting
    places the fold at ``theta_w``.

    Parameters
    ----------
    theta_w : float
        Wall half-angle from the vertical (radians), in (0, pi/2).
    phi : float
        Angle of internal friction (radians), in (0, pi/2).
    phi_w : float
        Wall friction angle (radians), in [0, pi/2); ``phi_w >= phi`` is a fully rough wall.
    geometry : {"wedge", "conical"}
        Plane-strain wedge or axisymmetric cone (Haar-von Karman, ``sigma_hoop = -p (1 + sin phi)``).

    Returns
    -------
    RadialField

    Raises
    ------
    ParameterError
        For parameters outside their ranges.
    NoSolutionError
        When no radial field exists (e.g. a cone above its critical half-angle).
    CharacteristicCurveError
        If the final integration meets ``D = 2 s sin(phi) (sin(phi) + cos 2delta) = 0`` (the radial
        direction becomes characteristic) before the wall.
    """
    return _radial_field(*_validate_radial(theta_w, phi, phi_w, geometry))


@functools.lru_cache(maxsize=64)
def _radial_field(theta_w, phi, phi_w, geometry):
    """:func:`radial_field` of validated arguments, cached: the field depends on the three angles
    alone, and a hopper run shoots it for its wall teeth, its design curves and (radial top) its
    data, so that runs varying anything else (resolution, density, surcharge, outlet, inlet
    velocity) shoot it once, as they compute the free-surface corner field once.  The field is
    immutable."""
    return _build(theta_w, phi, phi_w, geometry, _shoot(theta_w, phi, phi_w, geometry))


def _build(theta_w, phi, phi_w, geometry, shot):
    t, parameter, psi_w = shot
    conical = geometry == "conical"
    sin_phi = math.sin(phi)
    if parameter == "theta":
        try:
            sol = _integrate_theta(t, theta_w, sin_phi, conical, dense=True)
        except _Fold as fold:
            raise CharacteristicCurveError(
                "radial field: the radial direction became a characteristic (psi - theta = pi/4 + "
                f"phi/2, determinant 0) at theta = {math.degrees(fold.theta):.6g} deg before the wall "
                f"theta_w = {math.degrees(theta_w):.6g} deg",
                where="radial field",
            ) from None
        s_hat_wall, delta_wall = float(sol.y[0, -1]), float(sol.y[1, -1])
    else:
        sol, folded = _integrate_tau_to_fold(t, min(_HALF_PI, theta_w + 0.5), sin_phi, conical, dense=True)
        if not folded:
            raise CharacteristicCurveError(
                "radial field: fully rough wall solution lost", where="radial field"
            )
        theta_fold, s_hat_wall, delta_wall = (float(v) for v in sol.y_events[0][0][:3])
        if abs(theta_fold - theta_w) > 1e-8:
            raise CharacteristicCurveError(
                f"radial field: the fold of the fully rough solution lies at theta = "
                f"{math.degrees(theta_fold):.8g} deg, not on the wall", where="radial field",
            )
    s_axis = 1.0 / t
    s_wall = s_hat_wall / t
    psi_wall = delta_wall + theta_w
    # sigma_n on the wall plane (normal eta = theta_w + pi/2):
    # -(-p + q cos(2 psi - 2 eta)) = p (1 + S cos 2delta)
    ratio = s_wall * (1.0 + sin_phi * math.cos(2.0 * delta_wall))
    if abs(psi_wall - psi_w) > 1e-8:
        raise CharacteristicCurveError(
            f"radial field: shooting missed the wall condition by {psi_wall - psi_w:.3g} rad",
            where="radial field",
        )
    return RadialField(
        theta_w=theta_w, phi=phi, phi_w=phi_w, geometry=geometry, s_axis=s_axis, s_wall=s_wall,
        psi_wall=psi_wall, wall_stress_ratio=ratio, _solution=sol, _parameter=parameter, _t=t,
    )


def _radial_field_exists(theta_w, phi, phi_w, geometry):
    try:
        _shoot(theta_w, phi, phi_w, geometry)
    except NoSolutionError:
        return False
    return True


def _max_residual(theta_w, phi, phi_w, geometry, near=None):
    """``sup over s0`` of the shooting residual: the radial field exists iff it is positive.

    The residual is negative in the weightless limit ``s0 -> infinity``, so a root exists exactly
    when the residual rises above zero somewhere; the supremum is continuous in ``theta_w``.
    ``near`` (``log t`` of a previous maximiser) starts a local search, abandoned for the grid
    search when the maximum lies on its bounds.  Returns ``(G, log t of the maximiser)``.
    """
    # rtol 1e-9: G is then accurate to ~1e-9 rad, ample for the half-angle, and 2x faster
    residual, _, _ = _residual_function(theta_w, phi, phi_w, geometry, rtol=_SCAN_RTOL)

    def objective(u):
        g = residual(math.exp(u))
        return 1e3 if g is None else -g  # finite: the bounded search does arithmetic with it

    if near is not None:
        lo, hi = near - 0.5, near + 0.5
        res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
        if lo + 1e-3 < res.x < hi - 1e-3 and res.fun < 1e3:
            return -float(res.fun), float(res.x)
    top = max(3.0, math.log10(10.0 / theta_w))
    grid = np.logspace(-3.0, top, int(round(3 * (top + 3.0))) + 1)
    values = np.array([-np.inf if (g := residual(float(t))) is None else g for t in grid])
    k = int(np.argmax(values))
    lo, hi = math.log(grid[max(k - 1, 0)]), math.log(grid[min(k + 1, grid.size - 1)])
    res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
    if -float(res.fun) >= float(values[k]):
        return -float(res.fun), float(res.x)
    return float(values[k]), math.log(grid[k])


def _rough_conical_limit(phi, tol):
    """Critical half-angle of a fully rough cone: the supremum over ``s0`` of the fold angle.

    With ``psi_w = theta_w + eps`` the shooting places the fold ``|delta| = eps`` on the wall, so the
    field exists exactly for the half-angles that the fold angle ``theta_fold(s0)`` takes.  Its
    supremum is usually reached where the fold first appears (the solution curve touching a
    singular point ``D = N_delta = 0``), found by bisection between a folding and a non-folding
    ``s0``.
    """
    sin_phi = math.sin(phi)

    def fold_angle(t):
        try:
            sol, folded = _integrate_tau_to_fold(t, _HALF_PI, sin_phi, True, rtol=1e-10)
        except _Fold:
            return None
        return float(sol.y_events[0][0][0]) if folded else None

    grid = np.logspace(-3.0, 5.0, 33)
    values = [fold_angle(float(t)) for t in grid]
    folded = [i for i, v in enumerate(values) if v is not None]
    if not folded:
        raise NoSolutionError("theta_w", f"no fully rough conical radial field for phi = {_deg_text(phi)}")
    k = max(folded, key=lambda i: values[i])
    if k > 0 and values[k - 1] is None:
        t_none, t_fold, best = float(grid[k - 1]), float(grid[k]), values[k]
        for _ in range(80):
            mid = math.sqrt(t_none * t_fold)
            v = fold_angle(mid)
            if v is None:
                t_none = mid
            else:
                t_fold, converged = mid, abs(v - best) <= tol
                best = max(best, v)
                if converged and t_fold / t_none - 1.0 < 1e-12:
                    break
        return best
    lo = math.log(grid[max(k - 1, 0)])
    hi = math.log(grid[min(k + 1, grid.size - 1)])

    def objective(u):
        v = fold_angle(math.exp(u))
        return 0.0 if v is None else -v

    res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-8})
    return max(values[k], -float(res.fun))


def conical_critical_half_angle(phi, phi_w, tol=1e-8):
    """Largest cone half-angle ``theta_w`` for which the conical radial field exists.

    Jenike's mass-flow limit of a conical hopper in this model (Haar-von Karman hoop stress),
    defined as the largest ``theta_w`` for which :func:`radial_field` finds a field: the answer is
    checked against it (``radial_field(theta_c - tol)`` exists, ``radial_field(theta_c + tol)``
    raises :class:`~granflow.errors.NoSolutionError`).

    The shooting residual ``psi(theta_w) - psi_w`` is negative for ``s0 -> infinity``.  Typically the
    solution branch folds at the limit (two roots in ``s0`` merge and disappear), and the limit is the
    root of the continuous supremum ``G(theta_w)`` of the residual over ``s0``, found with ``brentq``.
    For a fully rough wall the limit is the supremum of the angle at which the solution folds
    (``|psi - theta| = eps``).  When the check fails (walls close to fully rough, where the branch
    ends at a singular point of the ODE instead), the limit is found by plain bisection on existence.

    Parameters
    ----------
    phi, phi_w : float
        Internal and wall friction angles (radians).
    tol : float
        Absolute tolerance on the half-angle (radians), at least 1e-9.

    Returns
    -------
    float
        The critical half-angle (radians); ``pi/2`` if the field exists up to 90 degrees (less 1e-6 rad).

    Raises
    ------
    NoSolutionError
        If no conical radial field exists even at ``theta_w = 0.01`` rad.
    """
    _, phi, phi_w, _ = _validate_radial(0.1, phi, phi_w, "conical")
    tol = max(float(tol), 1e-9)
    lo, hi = 1e-2, _HALF_PI - 1e-6

    existence = {}

    def exists(theta_w):
        if theta_w not in existence:
            existence[theta_w] = _radial_field_exists(theta_w, phi, phi_w, "conical")
        return existence[theta_w]

    estimate = None
    try:
        if phi_w >= phi:
            estimate = _rough_conical_limit(phi, tol)
        else:
            last = {"u": None}

            @functools.lru_cache(maxsize=None)
            def G(theta_w):
                value, last["u"] = _max_residual(theta_w, phi, phi_w, "conical", near=last["u"])
                return value

            if G(lo) > 0.0 and G(hi) <= 0.0:
                with np.errstate(under="ignore"):
                    estimate = float(brentq(G, lo, hi, xtol=0.1 * tol))
    except NoSolutionError:
        estimate = None
    if estimate is not None and lo + tol < estimate < hi - tol:
        if exists(estimate - tol) and not exists(estimate + tol):
            return estimate
    # fall back: bisection on existence
    if not exists(lo):
        raise NoSolutionError("theta_w", f"no conical radial field even at theta_w = {_deg_text(lo)}")
    if exists(hi):
        return _HALF_PI
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if exists(mid):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------------------------------------
# The self-similar field at the top corner of a hopper with a free surface
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CornerField:
    """The self-similar stress field next to the top corner of a hopper with a free surface.

    With no surcharge the Rankine state of the top region, ``p = rho g (H - x)/(1 -+ sin phi)``,
    is proportional to the distance ``r`` from the corner, and so is everything the wall
    region below the first discontinuity depends on: that region is exactly
    ``p = rho g r s(theta)``, ``psi = psi(theta)`` in polar coordinates ``(r, theta)`` about the
    corner (``theta`` from the upward vertical), and the discontinuity is the straight ray
    ``theta = theta_line`` (the field has no length scale).  ``s`` and ``delta = psi - theta`` obey
    the same equilibrium ODE as the Jenike radial field (:func:`radial_field`), integrated here
    from the wall ray ``theta = pi + theta_w`` (``psi = psi_wall``, ``s = s_wall``) to the line,
    where the two jump conditions (15)-(16) with the Rankine state fix ``s_wall`` and
    ``theta_line``.

    Attributes
    ----------
    theta_wall, theta_line : float
        Polar angles (about the corner) of the wall below the corner and of the line.
    s_wall : float
        ``p / (rho g r)`` on the wall.
    """

    phi: float
    psi_wall: float
    psi_top: float
    top_factor: float
    theta_wall: float
    theta_line: float
    s_wall: float
    solution: object = field(repr=False, compare=False)

    def s_psi(self, theta):
        theta = np.asarray(theta, dtype=float)
        lo, hi = sorted((self.theta_wall, self.theta_line))
        if np.any(theta < lo - 1e-9) or np.any(theta > hi + 1e-9):
            raise ValueError("theta outside the corner region")
        y = self.solution.sol(np.clip(theta, lo, hi))
        return y[0], y[1] + theta

    def p_psi_at(self, x, y, corner, unit_weight):
        """``(p, psi)`` at points ``(x, y)`` of the wall region next to ``corner``."""
        dx, dy = np.asarray(x, dtype=float) - corner[0], np.asarray(y, dtype=float) - corner[1]
        r = np.hypot(dx, dy)
        theta = np.arctan2(dy, dx)
        theta = theta + 2.0 * np.pi * np.round((self.theta_wall - theta) / (2.0 * np.pi))
        s, psi = self.s_psi(theta)
        return unit_weight * r * s, psi

    def top_s(self, theta):
        """``p / (rho g r)`` of the Rankine top region on the ray ``theta``."""
        return -np.cos(theta) / self.top_factor


def _corner_rhs(theta, y, sin_phi):
    s, delta = y
    Ns, Nd, det = _numerators(theta, s, delta, 1.0, sin_phi, False)
    return [Ns / det, Nd / det]


def _corner_jumps(theta, s, psi, sin_phi, top_factor, psi_top):
    """Normal and shear traction jumps (over ``rho g r``) between the top state and the corner
    field ``(s, psi)`` across the ray ``theta`` about the corner (eqs. 12-16 with ``eta = theta + pi/2``)."""
    eta = theta + 0.5 * math.pi
    s_top = -np.cos(theta) / top_factor
    r1 = s_top * (-1.0 + sin_phi * np.cos(2 * psi_top - 2 * eta)) - s * (-1.0 + sin_phi * np.cos(2 * psi - 2 * eta))
    r2 = s_top * np.sin(2 * psi_top - 2 * eta) - s * np.sin(2 * psi - 2 * eta)
    return r1, r2


def _corner_line(sol, theta, theta_line0, sin_phi, top_factor, psi_top):
    """The ray of a corner-field solution ``sol`` (dense ``s, delta``) where the shear jump with
    the top state vanishes, of those bracketed on the grid ``theta`` the nearest ``theta_line0``:
    ``(theta_line, normal jump there)``, or ``None`` if the shear jump keeps its sign."""
    def shear(t):
        sv, dv = sol.sol(t)
        return _corner_jumps(t, sv, dv + t, sin_phi, top_factor, psi_top)[1]

    s, delta = sol.sol(theta)
    r2 = _corner_jumps(theta, s, delta + theta, sin_phi, top_factor, psi_top)[1]
    change = np.flatnonzero(np.sign(r2[:-1]) * np.sign(r2[1:]) < 0)
    if change.size == 0:
        return None
    k = change[np.argmin(np.abs(theta[change] - theta_line0))]
    t_star = brentq(shear, theta[k], theta[k + 1], xtol=1e-15)
    sv, dv = sol.sol(t_star)
    return t_star, float(_corner_jumps(t_star, sv, dv + t_star, sin_phi, top_factor, psi_top)[0])


#: Tolerance of the scan for the corner field's brackets (the root is polished at _RTOL).
_CORNER_SCAN_RTOL = 1e-5
#: Bisections of an edge of existence of the shear root in the corner scan (to round-off: the
#: root can lie within 1e-3 of s_wall of the edge, see ``free_surface_corner``).
_CORNER_EDGE_BISECTIONS = 60
#: A stored corner root is used only if the normal jump there is this small at full accuracy
#: (a polished root leaves about 1e-15).
_CORNER_ROOT_CHECK = 1e-11


def _corner_cache_key(*args):
    """The inputs to the bit (``float.hex``), with the version and a digest of this module's
    source, so that a changed shooting never meets the roots of an earlier one."""
    parts = [float(a).hex() if isinstance(a, (float, int)) else str(a) for a in args]
    return "|".join([__version__, _SOURCE_DIGEST, *parts])


class _RootCache:
    """The free-surface corner roots already shot, kept on disk between processes.

    Shooting the corner field (about 40 integrations of its ODE) is half a second of a fresh
    default run and depends on the angles alone, as numba's compiled kernels depend on their
    source alone: it is stored, like them, in a per-user cache folder (``GRANFLOW_CACHE_DIR``,
    else ``$XDG_CACHE_HOME/granflow`` or ``~/.cache/granflow``) as one JSON file written whole
    (temporary file, then rename).  A stored root is only a starting point that is checked
    (:data:`_CORNER_ROOT_CHECK`) before use; a folder that cannot be read or written is the
    same as an empty cache.
    """

    name = "corner-roots.json"

    def _path(self):
        folder = os.environ.get("GRANFLOW_CACHE_DIR") or os.path.join(
            os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "granflow")
        return os.path.join(folder, self.name)

    def _read(self):
        try:
            with open(self._path(), encoding="utf-8") as f:
                data = json.load(f)
            return data if isinstance(data, dict) else {}
        except (OSError, ValueError):
            return {}

    def get(self, key):
        """The stored root: a tuple of floats (``s_wall``, or ``s_wall, theta_line``), or ``None``."""
        value = self._read().get(key)
        try:
            return tuple(float.fromhex(v) for v in value.split()) or None if isinstance(value, str) else None
        except ValueError:
            return None

    def put(self, key, *root):
        path = self._path()
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            data = self._read()
            data[key] = " ".join(float(v).hex() for v in root)
            with atomic_file(path, "w", encoding="utf-8") as f:
                json.dump(data, f)
        except OSError:
            pass  # no cache: the next process shoots again


_corner_cache = _RootCache()


def _corner_minus_state(theta, sin_phi, top_factor, psi_top):
    """The state ``(s, psi)`` below a ray ``theta`` about the corner that the jump conditions
    (15)-(16) join to the top state above it, other than the top state itself, or ``None``.

    With ``a = 2 (psi - eta)`` (``eta = theta + pi/2`` the ray's normal) the traction on the ray
    is ``p (-1 + sin phi cos a, sin phi sin a)``; equal obliquities give
    ``sin a - k sin phi cos a = -k``, ``k = sin a+ / (-1 + sin phi cos a+)``, i.e.
    ``R sin(a - beta) = -k`` with ``R = sqrt(1 + k^2 sin^2 phi)``, ``tan beta = k sin phi``: two
    roots, ``a+`` and the other one; then ``s-`` from the normal traction.
    """
    eta = theta + 0.5 * math.pi
    s_top = -math.cos(theta) / top_factor
    a_plus = 2.0 * (psi_top - eta)
    k = math.sin(a_plus) / (-1.0 + sin_phi * math.cos(a_plus))
    r = math.hypot(1.0, k * sin_phi)
    beta = math.atan2(k * sin_phi, 1.0)
    c = math.asin(max(-1.0, min(1.0, -k / r)))
    for a in (beta + c, beta + math.pi - c):
        if abs(math.remainder(a - a_plus, 2.0 * math.pi)) > 1e-9:
            return s_top * (-1.0 + sin_phi * math.cos(a_plus)) / (-1.0 + sin_phi * math.cos(a)), eta + 0.5 * a
    return None


def _corner_root_holds(sol, theta_line, sin_phi, top_factor, psi_top):
    """True if the corner field ``sol`` (integrated from the wall) reaches the ray ``theta_line``
    and meets both jump conditions with the top state there (:data:`_CORNER_ROOT_CHECK`)."""
    if abs(sol.t[-1] - theta_line) > 1e-12:
        return False
    s, delta = sol.sol(theta_line)
    jumps = _corner_jumps(theta_line, s, delta + theta_line, sin_phi, top_factor, psi_top)
    return bool(max(abs(jumps[0]), abs(jumps[1])) <= _CORNER_ROOT_CHECK)


def _corner_root_by_line(theta_wall, psi_wall, sin_phi, top_factor, psi_top, theta_char, theta_surface,
                         theta_line0):
    """The corner field's line angle found by shooting from the line back to the wall.

    For a trial ray ``theta`` between the top state's characteristic ray from the corner
    ``theta_char`` and the top surface ``theta_surface`` (where the line is spacelike for the top
    state), the jump conditions give the state below it (:func:`_corner_minus_state`), and the
    corner ODE integrated from there back to the wall gives ``psi`` on the wall: its residual
    against ``psi_wall`` is a smooth function of ``theta`` (the integration starts at the line
    and runs away from the field's fold beyond it).  This finds the roots that the shooting from
    the wall misses where they lie within 1e-4 of the edge of the window of wall values for
    which the shear jump has a root before the fold (the line just short of characteristic on
    the wall side: the filling state just below the wall friction of the top corner's fan).  The
    trial rays cluster toward ``theta_char``, where the jump vanishes.  Returns ``(s_wall,
    theta_line)`` of the root nearest ``theta_line0``, or ``None``.
    """
    def fold(theta, y, sin_phi_):
        return sin_phi_ + math.cos(2.0 * y[1]) - _FOLD_TOL

    fold.terminal = True

    def back(theta, rtol):
        minus = _corner_minus_state(theta, sin_phi, top_factor, psi_top)
        if minus is None or not minus[0] > 0.0:
            return None
        s_minus, psi_minus = minus
        psi_minus += math.pi * round((psi_wall - psi_minus) / math.pi)
        try:
            # (a start at D = 0, phi near 90 deg: infinite derivatives, and the field folds at once)
            with np.errstate(under="ignore", divide="ignore", invalid="ignore"):
                sol = solve_ivp(_corner_rhs, (theta, theta_wall), [s_minus, psi_minus - theta], method="DOP853",
                                rtol=rtol, atol=_ATOL * rtol / _RTOL, args=(sin_phi,), events=fold)
        except (ValueError, ZeroDivisionError):
            return None
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            return None  # folded before the wall
        return math.remainder(sol.y[1][-1] + theta_wall - psi_wall, math.pi), float(sol.y[0][-1])

    # (the scan at 1e-9: next to the characteristic the field starts close to its fold, where a
    # coarse integration folds at once or strays)
    trial = theta_char + (theta_surface - theta_char) * np.logspace(-6.0, 0.0, 61)[:-1]
    values = [back(t, 1e-9) for t in trial]
    roots = []
    for i in range(len(trial) - 1):
        a, b = values[i], values[i + 1]
        if a is None or b is None or a[0] * b[0] > 0.0 or abs(a[0] - b[0]) > 0.5 * math.pi:
            continue  # (a jump of the residual by about pi is its wrap-around, not a root)

        def residual(t):
            got = back(t, _RTOL)
            if got is None:
                raise _Fold(t, "the corner field folds before the wall")
            return got[0]

        # (a root next to a trial ray may change sides at full accuracy: then the wider bracket)
        for lo, hi in ((i, i + 1), (max(i - 1, 0), min(i + 2, len(trial) - 1))):
            try:
                t_root = brentq(residual, trial[lo], trial[hi], xtol=1e-15, rtol=1e-15)
            except (ValueError, _Fold):
                continue
            roots.append((back(t_root, _RTOL)[1], t_root))
            break
    if not roots:
        near = [v[0] for v in values[:31] if v is not None]
        if len(near) == 31 and all(v * near[0] > 0.0 for v in near) and abs(near[0]) < 0.5 * abs(near[-1]):
            # one sign down to 1e-6 of the span from the characteristic, falling toward it: the only
            # root is the characteristic itself, a line of zero strength
            raise _Fold(theta_char, "degenerate")
        return None
    return min(roots, key=lambda root: abs(root[1] - theta_line0))


@functools.lru_cache(maxsize=64)
def free_surface_corner(theta_w, phi, psi_wall, state, line_angle_guess):
    """Solve the self-similar corner field of a free-surface hopper (see :class:`CornerField`).

    Parameters
    ----------
    theta_w, phi : float
        Wall half-angle and friction angle (radians).
    psi_wall : float
        ``psi`` on the wall (from :func:`granflow.physics.wall_psi`, continuous with the top's).
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.
    line_angle_guess : float
        The weightless line's polar angle about the corner: of the roots of the shooting (a
        scan of ``s_wall`` with the line angle where the shear jump vanishes, then the normal
        jump), the one nearest to it.

    A fully rough wall (passive state) is a singular ray of the ODE: no field regular there meets
    the top state (:func:`rough_wall_corner_lines`), and the field returned is the one whose wall
    is the envelope of the arriving alpha lines (:func:`_rough_wall_envelope_corner`).

    Raises
    ------
    ConvergenceError
        If the shooting does not converge.
    """
    from .errors import ConvergenceError

    passive = normalise_state(state) == PASSIVE
    sin_phi = math.sin(phi)
    top_factor = (1.0 - sin_phi) if passive else (1.0 + sin_phi)
    psi_top = 0.0 if passive else 0.5 * math.pi
    theta_wall = math.pi + theta_w
    theta_line0 = line_angle_guess + 2.0 * math.pi * round((theta_wall - line_angle_guess) / (2.0 * math.pi))
    span = theta_line0 - theta_wall

    theta_max = theta_wall + math.copysign(0.5 * math.pi, span)
    # The top surface's ray from the corner (toward the axis) and the top state's characteristic
    # ray between it and the wall: the line lies between the two (spacelike for the top state).
    theta_surface = 1.5 * math.pi
    eps = 0.25 * math.pi + 0.5 * phi
    # (none: every ray of the material is spacelike for the top state)
    theta_char = next((t + k * math.pi for t in (psi_top - eps, psi_top + eps) for k in range(-2, 4)
                       if min(theta_wall, theta_surface) < t + k * math.pi < max(theta_wall, theta_surface)),
                      theta_wall)
    if abs(sin_phi + math.cos(2.0 * (psi_wall - theta_wall))) <= _FOLD_TOL:
        # A fully rough wall (phi_w >= phi) is itself a characteristic: the radial system is
        # singular on it and the shooting cannot start (every integration would stop at once).
        if passive:
            return _rough_wall_envelope_corner(theta_w, phi, psi_wall, theta_line0, top_factor, psi_top)
        raise CharacteristicCurveError("the free-surface corner field cannot start from the wall: the wall is a "
                                       "characteristic (a fully rough wall, phi_w >= phi)")

    def fold(theta, y, sin_phi_):
        return sin_phi_ + math.cos(2.0 * y[1]) - _FOLD_TOL

    fold.terminal = True

    accuracy = {"rtol": _CORNER_SCAN_RTOL}  # the scan runs coarse; the root is polished at _RTOL

    def integrate(s_wall, theta_end):
        rtol = accuracy["rtol"]
        with np.errstate(under="ignore"):
            return solve_ivp(_corner_rhs, (theta_wall, theta_end), [s_wall, psi_wall - theta_wall], method="DOP853",
                             rtol=rtol, atol=_ATOL * rtol / _RTOL, dense_output=True, args=(sin_phi,), events=fold)

    def line_for(s_wall):
        """Where, for this wall value, the shear jump vanishes (nearest the weightless angle)."""
        sol = integrate(s_wall, theta_max)
        return _corner_line(sol, np.linspace(theta_wall, sol.t[-1], 801)[1:], theta_line0, sin_phi, top_factor,
                            psi_top)

    def normal_jump(sw):
        got = line_for(sw)
        return np.nan if got is None else got[1]

    def edge(without, with_root):
        """The wall value between ``without`` (no shear root) and ``with_root`` where the shear root
        appears, on the side of ``with_root``, bisected to round-off."""
        for _ in range(_CORNER_EDGE_BISECTIONS):
            mid = 0.5 * (without + with_root)
            if mid in (without, with_root):
                break
            if np.isfinite(normal_jump(mid)):
                with_root = mid
            else:
                without = mid
        return with_root

    def roots_on(grid):
        """The roots ``s_wall`` of the jump conditions bracketed on a grid of wall values."""
        accuracy["rtol"] = _CORNER_SCAN_RTOL
        values = [normal_jump(sw) for sw in grid]
        # Where the shear root appears or disappears between two grid points, move the grid point
        # that has none up to the edge of existence (bisection), so no root is lost there.  The
        # edge is bisected to round-off: the shear root can appear where the field reaches its
        # fold (a characteristic ray) with the normal jump small, and the root then lies just
        # inside the edge (phi_w = 0, phi = 30: 5e-4 of s_wall from it at theta_w = 14 deg, where
        # ten bisections stopped beyond it and the root was lost).
        for i in range(len(grid) - 1):
            a, b = values[i], values[i + 1]
            if np.isfinite(a) != np.isfinite(b):
                lo, hi = (grid[i], grid[i + 1]) if np.isfinite(b) else (grid[i + 1], grid[i])
                hi = edge(lo, hi)
                if np.isfinite(a):
                    grid[i + 1], values[i + 1] = hi, normal_jump(hi)
                else:
                    grid[i], values[i] = hi, normal_jump(hi)
        brackets = [(grid[i], grid[i + 1]) for i in range(len(grid) - 1)
                    if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and values[i] * values[i + 1] < 0.0]
        accuracy["rtol"] = _RTOL
        roots = []
        for lo, hi in brackets:
            # polish at full accuracy: an end at an edge of existence (from the scan's accuracy) is
            # moved to the edge at this accuracy; otherwise widen slightly in case the bracket moved
            a, b = normal_jump(lo), normal_jump(hi)
            if np.isfinite(a) != np.isfinite(b):
                if np.isfinite(a):
                    hi = edge(hi, lo)
                    b = normal_jump(hi)
                else:
                    lo = edge(lo, hi)
                    a = normal_jump(lo)
            while not (np.isfinite(a) and np.isfinite(b) and a * b < 0.0) and hi - lo < 1.0:
                lo, hi = lo * 0.999, hi * 1.001
                a, b = normal_jump(lo), normal_jump(hi)
            try:
                roots.append(brentq(normal_jump, lo, hi, xtol=1e-15, rtol=1e-15))
            except ValueError:  # the shear root vanished inside the bracket at full accuracy
                continue
        return roots

    def shoot():
        """The root ``(s_wall, theta_line)`` nearest the weightless line angle, and whether it was
        shot from the line (:func:`_corner_root_by_line`)."""
        roots = roots_on(list(np.logspace(-2.0, 2.0, 21)))
        s_rough = math.cos(theta_w + phi) / math.cos(phi)
        # As phi_w nears phi the window of s_wall with a shear root narrows until the log grid's
        # 0.2-decade steps miss it (from phi_w = 28 deg at theta_w = 23, phi = 30), while the root
        # nears the envelope field of the fully rough wall (_rough_wall_envelope_corner), within
        # -2 % (theta_w = 13) to +39 % (theta_w = 40) of the regular rough value
        # cos(theta_w + phi)/cos(phi): then scans in 1 % steps from there, nearest first.
        for low, high in ((-0.05, 0.3), (0.3, 0.6)):
            if roots or not passive or s_rough <= 0.0:
                break
            roots = roots_on(list(s_rough * (1.0 + np.linspace(low, high, int(round(100 * (high - low))) + 1))))
        if not roots:
            try:
                by_line = _corner_root_by_line(theta_wall, psi_wall, sin_phi, top_factor, psi_top, theta_char,
                                               theta_surface, theta_line0)
            except _Fold:
                raise ConvergenceError(
                    "the free-surface corner field could not be found: shot from the line back to the wall, the "
                    "residual of the wall's psi keeps its sign down to the top state's characteristic from the "
                    "corner and vanishes only there, so the corner line degenerates to that characteristic "
                    "(zero strength); the continuous corner field joined to the top region along it (wall "
                    "state just past the top state's psi, below the wall friction of the corner fan) is not "
                    "built", limit="filling_characteristic_corner") from None
            if by_line is None:
                raise ConvergenceError("the free-surface corner field could not be found (no root of the jump "
                                       "conditions)")
            return by_line, True
        s_root = roots[0] if len(roots) == 1 else min(roots, key=lambda sw: abs(line_for(sw)[0] - theta_line0))
        return (s_root, line_for(s_root)[0]), False

    # A root found before for the same inputs (by this same code: see _corner_cache) is used
    # once it is verified to be a root at full accuracy; anything else is shot again.
    # (A root shot from the line is stored with its line angle, and checked by both jumps there:
    # the shear root next to the window's edge is not refound from the wall value alone.)
    key = _corner_cache_key(theta_w, phi, psi_wall, state, line_angle_guess)
    stored = _corner_cache.get(key)
    accuracy["rtol"] = _RTOL
    root = None
    if stored is not None and len(stored) == 1:
        check = normal_jump(stored[0])
        if np.isfinite(check) and abs(check) <= _CORNER_ROOT_CHECK:
            root = stored[0], line_for(stored[0])[0]
    elif stored is not None and len(stored) == 2:
        if _corner_root_holds(integrate(*stored), stored[1], sin_phi, top_factor, psi_top):
            root = stored
    if root is None:
        root, by_line = shoot()
        _corner_cache.put(key, *(root if by_line else root[:1]))
    s_wall, theta_line = root
    sol = integrate(s_wall, theta_line)
    u = (s_wall, theta_line)
    return CornerField(phi=phi, psi_wall=psi_wall, psi_top=psi_top, top_factor=top_factor, theta_wall=theta_wall,
                       theta_line=float(u[1]), s_wall=float(u[0]), solution=sol)


# ---------------------------------------------------------------------------------------------
# The corner fields regular at a fully rough wall (free surface)
# ---------------------------------------------------------------------------------------------


def _corner_field_vector(v, sin_phi):
    """The corner ODE as an autonomous system in a parameter ``tau``: ``(theta, s, delta)' = (D, N_s, N_delta)``."""
    Ns, Nd, det = _numerators(v[0], v[1], v[2], 1.0, sin_phi, False)
    return np.array([det, Ns, Nd])


@dataclass(frozen=True)
class RoughCornerFamily:
    """The self-similar free-surface corner fields that are regular at a fully rough wall.

    With ``phi_w >= phi`` the wall ray ``theta = theta_wall = pi + theta_w`` about the corner is an
    alpha characteristic: ``delta = psi_w - theta_wall = eps - pi`` makes the determinant
    ``D = 2 s S (S + cos 2delta)`` of the corner ODE (:class:`CornerField`) vanish.  A solution
    regular there needs ``N_s = N_delta = 0`` as well, which fixes ``s_wall = cos(theta_w + phi)/cos(phi)``
    (the alpha relation along the wall from ``p = 0`` at the corner: the Goursat wall's
    ``dp/ds``).  Written as the autonomous system ``(theta, s, delta)' = (D, N_s, N_delta)`` in a
    parameter ``tau`` the wall state is a critical point on the curve of critical points
    ``delta = eps - pi``, ``s = -cos(theta + phi)/cos(phi)`` (that curve is itself an exact solution:
    the centred fan of alpha rays from the corner).  Its Jacobian has the eigenvalue 0 along the
    curve and the double eigenvalue ``rate = 4 sin(phi) s cos(phi)`` with a single eigenvector
    ``e1 = (1, a, -1)`` (``psi = delta + theta`` constant) and a generalised one ``e2``
    (``(J - rate) e2 = e1``, ``e2[0] = 0``): a degenerate node.  Every solution leaving it into the
    material is, to first order, ``v - v_wall = -B exp(rate tau) (tau e1 + e2)``, ``tau -> -inf``
    (``B > 0``, the family's free coefficient; ``B -> inf`` is the field of uniform ``psi = psi_w``),
    so ``theta - theta_wall = -B tau exp(rate tau)`` and ``psi - psi_w = -B exp(rate tau) e2[2]``:
    ``psi - psi_w ~ xi / ln(1/xi)`` with the sign of ``-e2[2]``, the same for every member.

    ``fan`` (radians, >= 0) starts the members at the critical point ``theta_wall + fan``
    instead: a centred fan of that angle at the corner, then the member.

    Attributes
    ----------
    theta_wall, s_wall, delta_wall : float
        The critical point (``fan`` included).
    rate : float
        The double eigenvalue.
    e1, e2 : ndarray
        The eigenvector and the generalised eigenvector (``theta`` component 1 and 0).
    """

    phi: float
    theta_w: float
    fan: float
    theta_wall: float
    s_wall: float
    delta_wall: float
    rate: float
    e1: np.ndarray = field(repr=False, compare=False)
    e2: np.ndarray = field(repr=False, compare=False)
    jacobian: np.ndarray = field(repr=False, compare=False)

    @property
    def theta_top(self) -> float:
        """The polar angle of the top surface about the corner (horizontal, toward the axis)."""
        return 1.5 * math.pi

    def member(self, log_b, start=1e-7):
        """The member ``B = exp(log_b)``, integrated in ``tau`` from ``|v - v_wall| = start``.

        Returns the ``solve_ivp`` result for ``v = (theta, s, delta)`` (dense output), ended where
        the ray becomes characteristic again (``D = 0``), ``s`` vanishes, or the top surface is
        reached.
        """
        sin_phi = math.sin(self.phi)
        v0 = np.array([self.theta_wall, self.s_wall, self.delta_wall])
        b = math.exp(log_b)
        rate = self.rate
        norm = float(np.linalg.norm(self.e1))
        # |w| ~ -B tau exp(rate tau) |e1| = start on the branch tau < -1/rate (a member with a
        # smaller B leaves the linear regime closer to the wall than that: start nearer)
        start = min(start, 0.1 * b * norm / (math.e * rate))
        tau0 = brentq(lambda t: -b * t * math.exp(rate * t) * norm - start, -1.0 / rate - 2000.0, -1.0 / rate)
        w0 = -b * math.exp(rate * tau0) * (tau0 * self.e1 + self.e2)

        def rhs(tau, w):
            return _corner_field_vector(v0 + w, sin_phi)

        def fold(tau, w):
            return _corner_field_vector(v0 + w, sin_phi)[0]

        def top(tau, w):
            return v0[0] + w[0] - self.theta_top

        def empty(tau, w):
            return v0[1] + w[1]

        for event in (fold, top, empty):
            event.terminal = True
        fold.direction = -1
        with np.errstate(under="ignore"):
            sol = solve_ivp(rhs, (tau0, tau0 + 1000.0), w0, method="DOP853", rtol=1e-11, atol=1e-15,
                            dense_output=True, events=(fold, top, empty))
        sol.v_wall = v0
        return sol

    def profile(self, log_b, points=4001, start=1e-7):
        """``(theta, s, psi)`` along the member, from next to the wall to where it ends."""
        sol = self.member(log_b, start)
        tau = np.linspace(sol.t[0], sol.t[-1], points)
        w = sol.sol(tau)
        theta = sol.v_wall[0] + w[0]
        return theta, sol.v_wall[1] + w[1], sol.v_wall[2] + w[2] + theta

    def jump_residuals(self, theta, s, psi, state="passive"):
        """The jump conditions (15)-(16) with the top Rankine state on the ray ``theta`` (per ``rho g r``)."""
        passive = normalise_state(state) == PASSIVE
        sin_phi = math.sin(self.phi)
        top_factor = (1.0 - sin_phi) if passive else (1.0 + sin_phi)
        psi_top = 0.0 if passive else 0.5 * math.pi
        eta = np.asarray(theta) + 0.5 * math.pi
        s_top = -np.cos(theta) / top_factor
        normal = (s_top * (-1.0 + sin_phi * np.cos(2 * psi_top - 2 * eta))
                  - s * (-1.0 + sin_phi * np.cos(2 * psi - 2 * eta)))
        shear = s_top * np.sin(2 * psi_top - 2 * eta) - s * np.sin(2 * psi - 2 * eta)
        return normal, shear


def rough_wall_corner_family(theta_w, phi, fan=0.0):
    """The corner fields regular at a fully rough wall (see :class:`RoughCornerFamily`)."""
    sin_phi = math.sin(phi)
    eps = 0.25 * math.pi + 0.5 * phi
    theta0 = math.pi + theta_w + fan
    s0 = -math.cos(theta0 + phi) / math.cos(phi)
    if not s0 > 1e-9:  # (round-off at theta_w + phi = 90 deg)
        raise CharacteristicCurveError("no corner field is regular at the fully rough wall: the alpha relation "
                                       "along it gives p <= 0 (theta_w + phi >= 90 deg, fan included)")
    v0 = np.array([theta0, s0, eps - math.pi])
    h = 1e-6
    jac = np.empty((3, 3))
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        jac[:, j] = (_corner_field_vector(v0 + step, sin_phi) - _corner_field_vector(v0 - step, sin_phi)) / (2 * h)
    rate = 4.0 * s0 * sin_phi * math.cos(phi)  # = -dD/ddelta
    a = jac - rate * np.eye(3)
    # e1 = (1, e, -1): (J - rate) e1 = 0 (psi = theta + delta constant along it)
    e1 = np.array([1.0, np.linalg.lstsq(a[:, 1:2], -(a[:, 0] - a[:, 2]), rcond=None)[0][0], -1.0])
    e2 = np.concatenate([[0.0], np.linalg.lstsq(a[:, 1:], e1, rcond=None)[0]])
    return RoughCornerFamily(phi=phi, theta_w=theta_w, fan=fan, theta_wall=theta0, s_wall=s0,
                             delta_wall=eps - math.pi, rate=rate, e1=e1, e2=e2, jacobian=jac)


#: The members of the rough-wall corner family scanned for a root of the jump conditions.
ROUGH_CORNER_LOG_B = tuple(np.linspace(-8.0, 10.0, 37))


def rough_wall_corner_lines(theta_w, phi, log_b=ROUGH_CORNER_LOG_B):
    """Where the members of the rough-wall corner family could meet the top state across a line.

    For each member (``log B`` of :class:`RoughCornerFamily`) the rays between the wall and the
    top surface (or where the member ends) on which the shear jump (16) with the top Rankine
    state vanishes, with the normal jump (15) there: a corner field is a member and a ray where
    both vanish.  Returns a list of ``(log_b, [(theta_line, normal_jump), ...])``.
    """
    family = rough_wall_corner_family(theta_w, phi)
    out = []
    for lb in log_b:
        theta, s, psi = family.profile(lb)
        normal, shear = family.jump_residuals(theta, s, psi)
        change = np.flatnonzero(np.sign(shear[1:]) != np.sign(shear[:-1]))
        out.append((float(lb), [(float(theta[k]), float(normal[k])) for k in change]))
    return out


def _rough_wall_envelope_corner(theta_w, phi, psi_wall, theta_line0, top_factor, psi_top):
    """The free-surface corner field at a fully rough wall that is the envelope of arriving alpha lines.

    No field regular at the wall meets the top state (:func:`rough_wall_corner_lines`).  With
    ``s_wall`` below the regular value ``cos(theta_w + phi)/cos(phi)`` the wall ray is a fold of
    the corner ODE instead: ``N_delta < 0`` there while ``D = 0``, so ``delta - delta_w ~ -sqrt(xi)``
    (a square-root layer: ``psi`` falls from ``psi_w`` off the wall, the alpha lines arrive at the
    wall tangentially and the wall is their envelope, as on the fully rough wall of Jenike's
    radial field).  The field is started off the wall by that series, at ``xi = 1e-10``, and
    ``s_wall`` is shot, as for ordinary walls, until the line where the shear jump vanishes also
    has no normal jump.
    """
    from .errors import ConvergenceError

    sin_phi = math.sin(phi)
    theta_wall = math.pi + theta_w
    delta_wall = psi_wall - theta_wall
    s_regular = math.cos(theta_w + phi) / math.cos(phi)
    if not s_regular > 1e-9:
        raise CharacteristicCurveError("no free-surface corner field at the fully rough wall: the alpha relation "
                                       "along it gives p <= 0 (theta_w + phi >= 90 deg)")
    xi0 = 1e-10

    def fold(theta, y, sin_phi_):
        return sin_phi_ + math.cos(2.0 * y[1]) - _FOLD_TOL

    fold.terminal = True

    def integrate(s_wall, theta_end):
        Ns, Nd, _ = _numerators(theta_wall, s_wall, delta_wall, 1.0, sin_phi, False)
        if not Nd < 0.0:
            return None
        rate = 4.0 * s_wall * sin_phi * math.cos(phi)  # D = -rate (delta - delta_wall) next to the wall
        tau = math.sqrt(2.0 * xi0 / (rate * -Nd))
        y0 = [s_wall + Ns * tau, delta_wall + Nd * tau]
        with np.errstate(under="ignore"):
            return solve_ivp(_corner_rhs, (theta_wall + xi0, theta_end), y0, method="DOP853", rtol=_RTOL,
                             atol=_ATOL, dense_output=True, args=(sin_phi,), events=fold)

    def line_for(s_wall):
        sol = integrate(s_wall, 1.5 * math.pi)
        if sol is None:
            return None
        return _corner_line(sol, np.linspace(sol.t[0], sol.t[-1], 2001), theta_line0, sin_phi, top_factor, psi_top)

    def normal_jump(s_wall):
        got = line_for(s_wall)
        return np.nan if got is None else got[1]

    grid = s_regular * (1.0 - np.logspace(-7.0, -0.3, 36))[::-1]
    values = [normal_jump(sw) for sw in grid]
    roots = []
    for i in range(len(grid) - 1):
        a, b = values[i], values[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b < 0.0:
            roots.append(brentq(normal_jump, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15))
    if not roots:
        raise ConvergenceError("the free-surface corner field at the fully rough wall could not be found "
                               "(no root of the jump conditions)")
    s_wall = min(roots, key=lambda sw: abs(line_for(sw)[0] - theta_line0))
    theta_line = line_for(s_wall)[0]
    sol = integrate(s_wall, theta_line)
    return CornerField(phi=phi, psi_wall=psi_wall, psi_top=psi_top, top_factor=top_factor, theta_wall=theta_wall,
                       theta_line=float(theta_line), s_wall=float(s_wall), solution=sol)


# ---------------------------------------------------------------------------------------------
# The weightless zigzag hopper
# ---------------------------------------------------------------------------------------------


def weightless_hopper(theta_w, phi, phi_w, surcharge, top_width, outlet_width, state="passive"):
    """The exact stress field of a weightless wedge hopper under a surcharge: straight lines, uniform regions.

    With ``rho g = 0`` every region is a uniform state and every discontinuity straight
    (the compatibility relations have no source term).  Region 1 is the Rankine state of the flat top; at the top
    corner the line that joins it to the wall state leaves at the angle of the uniform jump
    (:func:`granflow.physics.vertex_jump`); it reflects at the axis into a line that joins the
    wall region to the axis state, and so on, each vertex solved from the jump equations alone,
    until a line crosses the outlet section.

    Returns
    -------
    dict
        ``regions``: list of ``{"p", "psi"}`` (region 1 first); ``lines``: list of
        ``{"start", "end", "start_on", "end_on", "eta"}``.
    """
    from .physics import axis_psi, vertex_jump

    passive = normalise_state(state) == PASSIVE
    psi_top = 0.0 if passive else 0.5 * math.pi
    p = surcharge / ((1.0 - math.sin(phi)) if passive else (1.0 + math.sin(phi)))
    tan_w = math.tan(theta_w)
    x_top = 0.5 * top_width / tan_w
    x_out = 0.5 * outlet_width / tan_w
    psi_b = {"wall": float(wall_psi(theta_w + 0.5 * math.pi, phi, phi_w, state, psi_top)),
             "axis": axis_psi(state, psi_top)}
    wall_up = (math.cos(theta_w), math.sin(theta_w))
    regions = [{"p": p, "psi": psi_top}]
    lines = []
    vertex, on, start_on = (x_top, 0.5 * top_width), "wall", "corner"
    orientation = (-1.0, -1.0) if passive else (-1.0, 1.0)
    for _ in range(10000):
        at_top = on == "wall" and start_on == "corner"

        def inside(d, on=on, at_top=at_top):
            if on == "wall":
                return (wall_up[0] * d[1] - wall_up[1] * d[0] < -1e-12) and (not at_top or d[0] < -1e-12)
            return d[1] > 1e-12

        ratio, eta, d = vertex_jump(regions[-1]["psi"], psi_b[on], phi, inside, orientation)
        regions.append({"p": regions[-1]["p"] * ratio, "psi": psi_b[on]})
        # where the straight line meets the other boundary or the outlet section
        ends = []
        if on == "wall" and d[1] < 0.0:
            ends.append((-vertex[1] / d[1], "axis"))
        if on == "axis":
            det = wall_up[0] * d[1] - wall_up[1] * d[0]
            if det != 0.0:
                lam = (vertex[0] * wall_up[1] - vertex[1] * wall_up[0]) / det
                if lam > 0.0:
                    ends.append((lam, "wall"))
        if d[0] < 0.0:
            ends.append(((x_out - vertex[0]) / d[0], "outlet"))
        lam, end_on = min(ends)
        end = (vertex[0] + lam * d[0], vertex[1] + lam * d[1])
        lines.append({"start": vertex, "end": end, "start_on": start_on, "end_on": end_on, "eta": eta})
        if end_on == "outlet":
            break
        vertex, on, start_on = end, end_on, end_on
    return {"regions": regions, "lines": lines}


def lancellotta_jumps_kp(phi, delta, n):
    """``Kp`` of the weightless frictional wall with the fan replaced by ``n`` straight discontinuities.

    Each line turns ``psi`` by ``theta/n`` (``theta`` as in :func:`lancellotta_kp`) between
    uniform states, with the pressure ratio of :func:`granflow.physics.uniform_jump` whose line
    lies inside the material wedge, so that the pressure rises toward the wall.  The field is
    statically admissible and its ``Kp`` tends to the fan value as ``n`` grows (n = 1 gives 4.2185,
    n = 5 gives 4.2848 at phi = 30, delta = 15 degrees; the fan value is Lancellotta's, 2002).
    """
    from .physics import uniform_jump

    theta = 0.5 * (math.asin(math.sin(delta) / math.sin(phi)) + delta)
    p = 1.0 / (1.0 - math.sin(phi))  # Rankine zone under a unit surcharge
    for k in range(n):
        psi_plus, psi_minus = k * theta / n, (k + 1) * theta / n
        # the line from the edge runs between the Rankine side (alpha ray at pi - eps) and the
        # wall (pi): its direction angle zeta (mod pi) lies in that wedge
        lo = math.pi - (0.25 * math.pi + 0.5 * phi)
        chosen = [ratio for eta, ratio in uniform_jump(1.0, psi_plus, psi_minus, phi)
                  if lo < (eta + 0.5 * math.pi) % math.pi]
        if len(chosen) != 1:  # pragma: no cover - both roots cannot lie in the wedge
            raise ValueError("no unique discontinuity inside the wedge")
        p *= chosen[0]
    return p * (1.0 + math.sin(phi) * math.cos(2.0 * theta))
