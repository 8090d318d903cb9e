"""The equilibrium ODE of the self-similar fields ``p = rho g r s(theta)``, ``psi = psi(theta)``.

Jenike's radial field about a hopper's apex (:mod:`.radial`) and the free-surface corner field
about a top corner (:mod:`.corner`) both solve it; this module integrates it.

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

import math

import numpy as np

from ._common import solve_ivp


# Integration tolerances of the stress ODE (the field is a reference: keep it near round-off).
_RTOL = 1e-12
_ATOL = 1e-14
# ``S + cos 2delta`` below this ends an integration: the radial direction has become (numerically)
# a characteristic and the system (E1)-(E2) is singular.  ``S + cos 2delta ~ 2 cos(phi) (eps -
# |delta|)`` so this is ``|delta|`` within ~1e-9 of ``eps``.
_FOLD_TOL = 1e-9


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
