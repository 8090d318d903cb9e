"""Uniform states and straight lines: the Rankine states, Prandtl's ``N_q``, Lancellotta's ``K_p``
and the weightless fields made of uniform regions (the zigzag hopper, the wall with jumps).

Conventions of :mod:`granflow.physics` (see :mod:`granflow.exact`).  Every field here is a closed
form or a sequence of jump conditions between uniform states: no integration, no scipy.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..physics import PASSIVE, axis_psi, normalise_state, uniform_jump, vertex_jump, wall_psi
from ._common import _HALF_PI, _as_output, _check_phi, _check_unit_weight, _deg_text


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
    return _lancellotta(phi, delta, 1.0)


def lancellotta_ka(phi, delta):
    """Active earth-pressure coefficient of a weightless soil on a rough vertical wall.

    Lancellotta (2002), the active counterpart of :func:`lancellotta_kp`: the Rankine zone under
    the surcharge ``q``, a centred fan at the wall top turning ``psi`` the other way and a uniform
    zone along the wall, ``sigma_n = K_a q`` with

        K_a = cos(delta) / (1 + sin phi) [cos(delta) - sqrt(sin^2 phi - sin^2 delta)]
              * exp(-2 theta tan phi),
        2 theta = asin(sin(delta) / sin(phi)) - delta.

    ``phi = 30``, ``delta = 11.5`` degrees gives ``K_a = 0.30182``; ``delta = 0`` gives the Rankine
    value ``(1 - sin phi)/(1 + sin phi)``.  Arguments as :func:`lancellotta_kp`.
    """
    return _lancellotta(phi, delta, -1.0)


def _lancellotta(phi, delta, sign):
    """``K_p`` (``sign = 1``) or ``K_a`` (``sign = -1``) of Lancellotta's fan at a rough wall."""
    phi_arr = _check_phi(phi)
    delta_arr = np.asarray(delta, dtype=float)
    if not np.all(np.isfinite(delta_arr)) or np.any(delta_arr < 0.0) or np.any(delta_arr > phi_arr):
        raise ParameterError(
            "delta", f"wall friction must lie in [0, phi] = [0, {_deg_text(np.max(phi_arr))}], "
            f"got {_deg_text(delta_arr)}"
        )
    sin_phi = np.sin(phi_arr)
    ratio = np.clip(np.sin(delta_arr) / sin_phi, -1.0, 1.0)
    two_theta = np.arcsin(ratio) + sign * delta_arr
    root = np.sqrt(np.maximum(sin_phi**2 - np.sin(delta_arr) ** 2, 0.0))
    k = (
        np.cos(delta_arr) / (1.0 - sign * sin_phi) * (np.cos(delta_arr) + sign * root)
        * np.exp(sign * two_theta * np.tan(phi_arr))
    )
    return _as_output(k)


# ---------------------------------------------------------------------------------------------
# The weightless zigzag hopper, Lancellotta's wall with straight discontinuities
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
