"""The axisymmetric (hoop) terms: Haar-von Karman hoop stress, its source terms and the stress power.

In a conical hopper ``x`` is the axis and ``y >= 0`` the distance from it; the hoop stress is
``s_hoop = -p (1 + k sin phi)`` with ``k = +1`` in discharge (passive) and ``-1`` in filling (active),
and it adds to the source terms of the compatibility relations (``docs/axisymmetric.md``)

    S_alpha += (p tan(phi) / y) [cos(psi - eps) - k cos(psi + eps)]
    S_beta  += (p tan(phi) / y) [k cos(psi - eps) - cos(psi + eps)]
"""

from __future__ import annotations

import numpy as np

from .states import PASSIVE, normalise_state
from .stress import stress_from_p_psi


def hoop_source(y, p, psi, c_sin, c_cos):
    """The axisymmetric (hoop-stress) part of a source term: ``p (c_sin sin psi + c_cos cos psi) / y``.

    Plain arithmetic on floats or arrays (a kernel candidate).  ``y`` is the distance from the
    axis.  The term is finite on approach to the axis: there ``psi`` tends to the axis value (0
    passive, pi/2 active) so that ``sin(psi)/y`` (passive) or ``cos(psi)/y`` (active) tends to
    ``+-d psi/d y``; evaluated at a chord midpoint, with ``psi`` and ``y`` both chord averages, it is
    the secant ``(psi_C - psi_A)/(y_C - y_A)`` of a chord from an axis node, which tends to that
    derivative at second order.  At ``y = 0`` exactly (a chord lying on the axis: no
    characteristic does, so only a chord of zero length, whose source is multiplied by
    ``ds = 0``) the term is set to 0, the value of a state with ``d psi/d y = 0`` on the axis.
    """
    on_axis = y == 0.0
    inv_y = 1.0 / np.where(on_axis, 1.0, y)
    return np.where(on_axis, 0.0, p * (c_sin * np.sin(psi) + c_cos * np.cos(psi)) * inv_y)

def stress_power(p, psi, phi, ux, uy, vx, vy, hoop_stress=None, hoop_rate=None):
    """Rate of plastic work per unit volume, ``sigma : D`` (W/m^3), of a yielding state.

    ``sigma`` is tension positive (eq. 3) and ``D`` the symmetric part of the velocity gradient
    (``ux = du/dx`` ...): ``sigma:D = sxx ux + syy vy + sxy (uy + vx)``.  Axisymmetry adds the
    hoop term ``s_hoop v/y`` (give ``hoop_stress = s_hoop``, tension positive, and
    ``hoop_rate = v/y``, the hoop strain rate).  Positive where the material dissipates; the
    double-shearing model does not guarantee its sign.
    """
    sxx, syy, sxy = stress_from_p_psi(p, psi, phi)
    power = sxx * ux + syy * vy + sxy * (uy + vx)
    if hoop_stress is not None:
        power = power + hoop_stress * hoop_rate
    return power

def hoop_stress(p, phi, state=PASSIVE):
    """Haar-von Karman hoop stress (tension positive): ``-p (1 + sin phi)`` in discharge (passive),
    ``-p (1 - sin phi)`` in filling (active)."""
    k = 1.0 if normalise_state(state) == PASSIVE else -1.0
    return -np.asarray(p) * (1.0 + k * np.sin(phi))

def hoop_rate(y, v, vy):
    """Hoop strain rate ``v / y`` of an axisymmetric flow; on the axis its limit ``dv/dy`` (``v = 0`` there)."""
    y = np.asarray(y, dtype=float)
    on_axis = y == 0.0
    return np.where(on_axis, vy, v / np.where(on_axis, 1.0, y))
