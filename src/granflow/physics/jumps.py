"""Stress discontinuities and corners: jump conditions, uniform jumps, line types and vertex jumps.

Across a stress discontinuity of normal angle ``eta`` the normal and shear tractions are
continuous (the reference paper's eqs. 15-16); between two uniform states the line is straight.
A line is spacelike for a net when both downstream characteristics leave it to the same side.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NumericalError
from .stress import eps_angle


def jump_residuals(p_plus, psi_plus, p_minus, psi_minus, eta, phi):
    """Residuals of the traction continuity conditions across a discontinuity, eqs. (15)-(16).

    Both vanish when the normal and shear tractions on the line of normal angle ``eta`` are the
    same on the two sides.
    """
    s = np.sin(phi)
    r_normal = p_plus * (-1.0 + s * np.cos(2 * psi_plus - 2 * eta)) - p_minus * (
        -1.0 + s * np.cos(2 * psi_minus - 2 * eta)
    )
    r_shear = p_plus * np.sin(2 * psi_plus - 2 * eta) - p_minus * np.sin(2 * psi_minus - 2 * eta)
    return r_normal, r_shear

def uniform_jump(p_plus, psi_plus, psi_minus, phi):
    """The two straight discontinuities that join two uniform yield states, eqs. (15)-(16).

    Eliminating ``p-`` between (15) and (16) with ``A = 2 psi+ - 2 eta``, ``B = 2 psi- - 2 eta``
    gives ``sin A - sin B + sin(phi) sin(B - A) = 0``, i.e. with ``Delta = psi- - psi+``

        cos(psi+ + psi- - 2 eta) = sin(phi) cos(Delta)              (Delta != 0 mod pi)

    so ``2 eta = psi+ + psi- -+ c``, ``c = acos(sin(phi) cos(Delta))``, and
    ``p-/p+ = sin(A)/sin(B)``; the two roots have reciprocal pressure ratios.

    Returns
    -------
    list of (eta, p_minus)
        Both roots, ``eta`` (the angle of the line's normal) in ``(-pi/2, pi/2]``.
    """
    delta = psi_minus - psi_plus
    c = math.acos(max(-1.0, min(1.0, math.sin(phi) * math.cos(delta))))
    roots = []
    for sign in (-1.0, 1.0):
        eta = 0.5 * (psi_plus + psi_minus + sign * c)
        a = 2.0 * psi_plus - 2.0 * eta
        b = 2.0 * psi_minus - 2.0 * eta
        if abs(math.sin(b)) < 1e-15:
            continue
        p_minus = p_plus * math.sin(a) / math.sin(b)
        roots.append((reduce_eta(eta), p_minus))
    return roots

def nearest_uniform_jump(p_plus, psi_plus, psi_minus, phi, eta_ref):
    """The root of :func:`uniform_jump` whose line is nearest the normal ``eta_ref``.

    Returns ``(eta, p_minus, gap)``: ``eta`` continuous with ``eta_ref`` (within pi/2 of it) and
    ``gap = |sin(eta - eta_ref)|``, the sine of the angle between the root's line and the
    reference line (a line whose direction is known, to which the jump conditions fit ``p-``).
    """
    best = None
    for eta, p_m in uniform_jump(p_plus, psi_plus, psi_minus, phi):
        gap = abs(math.sin(eta - eta_ref))
        if best is None or gap < best[0]:
            best = (gap, eta, p_m)
    gap, eta, p_m = best
    return eta_ref + math.asin(math.sin(eta - eta_ref)), p_m, gap

def ray_line_parameter(origin, direction, point, line_direction, tol=1e-15):
    """``lam`` where the ray ``origin + lam direction`` meets the line ``point + mu line_direction``.

    ``None`` when the two are parallel (the determinant, of unit directions, below ``tol``).
    """
    det = direction[0] * line_direction[1] - direction[1] * line_direction[0]
    if abs(det) < tol:
        return None
    qx, qy = point[0] - origin[0], point[1] - origin[1]
    return (qx * line_direction[1] - qy * line_direction[0]) / det

def reduce_eta(eta):
    """``eta`` modulo pi in ``(-pi/2, pi/2]``."""
    value = eta - math.pi * math.floor(eta / math.pi + 0.5)
    return value + math.pi if value <= -0.5 * math.pi else value

def type_margin(line_angle, psi, phi, same_signs):
    """Margin (radians) by which a line of direction ``line_angle`` is spacelike for the state ``psi``.

    A line is spacelike for a net when both of its downstream characteristics leave the line to
    the same side.  For a net whose two families march with the same sign (a passive hopper
    marched downward) that holds when the angle ``gamma`` between the line and ``s1`` exceeds
    ``eps``; for mixed signs (the active state) when it is below ``eps``.  The margin is
    ``gamma - eps`` or ``eps - gamma``: positive spacelike, negative timelike, zero
    characteristic (at every line node the upstream side is spacelike, the downstream timelike).
    """
    gamma = abs(((line_angle - psi) + 0.5 * math.pi) % math.pi - 0.5 * math.pi)
    eps = float(eps_angle(phi))
    return gamma - eps if same_signs else eps - gamma

def downstream_direction(psi, phi, family, orientation):
    """Unit downstream direction of the ``family`` characteristic for a net of ``orientation``."""
    e = float(eps_angle(phi))
    if family == "alpha":
        s, chi = orientation[0], psi - e
    else:
        s, chi = orientation[1], psi + e
    return (s * math.cos(chi), s * math.sin(chi))

def _signed_angle(u, v):
    """Angle from vector ``u`` to vector ``v`` in (-pi, pi] (positive: x toward y)."""
    return math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])

def corner_transition(psi_plus, psi_boundary, boundary_dir, inside, phi, orientation):
    """Decide from the geometry whether a corner of the boundary data needs a fan or a jump.

    At a vertex the upstream state ``psi_plus`` meets a boundary whose state is
    ``psi_boundary`` and which runs from the vertex in ``boundary_dir``.  The characteristic of
    the upstream state that enters the material from the vertex (``inside(direction)`` is true
    for directions into the material) is the candidate ray of a centred fan.  Along a fan of
    family F the ray direction turns with ``psi`` (``d(chi) = d(psi)``), so the fan can fill the
    wedge between the upstream region and the boundary only if ``psi`` must change in the sense
    that turns the ray toward ``boundary_dir``, and by less than the angle to it.  Otherwise the
    two states overlap and a stress discontinuity leaves the vertex.  When no characteristic
    of the upstream state enters the material (both lie outside the material wedge at the
    vertex), the boundary next to the vertex lies in the upstream region's domain of
    determinacy: both families arrive at it, so its condition cannot be imposed there, and
    the upstream state holds at it if it meets the boundary's condition as an inequality
    (Coulomb wall friction not fully mobilised); otherwise a discontinuity must leave the
    vertex.  The caller decides which (it knows the inequality).

    Returns
    -------
    (kind, family) : ("fan", "alpha"|"beta"), ("discontinuity", family of the entering ray),
        ("none", family) when the upstream state already has the boundary's ``psi``, or
        ("determinate", None) when no characteristic of the upstream state enters the material
    """
    change = psi_boundary - psi_plus
    entering = []
    for family in ("alpha", "beta"):
        d = downstream_direction(psi_plus, phi, family, orientation)
        if inside(d):
            entering.append((family, d))
    if not entering:
        return "determinate", None
    for family, d in entering:
        to_boundary = _signed_angle(d, boundary_dir)
        if abs(change) < 1e-15:
            return "none", family
        # (a fully rough wall is the last ray of the fan itself: |change| = |to_boundary| to round-off)
        if change * to_boundary > 0.0 and abs(change) < abs(to_boundary) + 1e-12:
            return "fan", family
    return "discontinuity", entering[0][0]

def vertex_jump(psi_plus, psi_minus, phi, inside, orientation, name="vertex", vertex=None):
    """The straight discontinuity that joins an upstream state to a boundary state at a vertex.

    Of the two roots of :func:`uniform_jump` and the two senses of each, the line enters the
    material (``inside(direction)``), is spacelike for the upstream state and timelike for
    the boundary state (both judged with the upstream net's ``orientation``).

    Returns
    -------
    ratio, eta, direction
        ``p-/p+``, the normal angle and the unit direction of the line from the vertex.

    Raises
    ------
    NumericalError
        If no unique admissible line exists.
    """
    same = orientation[0] == orientation[1]
    candidates = []
    for eta, ratio in uniform_jump(1.0, psi_plus, psi_minus, phi):
        zeta = eta + 0.5 * math.pi
        if ratio <= 0.0:
            continue
        if type_margin(zeta, psi_plus, phi, same) <= 0.0 or type_margin(zeta, psi_minus, phi, same) >= 0.0:
            continue
        for sense in (1.0, -1.0):
            d = (sense * math.cos(zeta), sense * math.sin(zeta))
            if inside(d):
                candidates.append((ratio, eta, d))
    if len(candidates) != 1:
        # none: the two states cannot be joined by any admissible line (a physical limit of this
        # structure; the vertex states are exact uniform states or converged ones)
        raise NumericalError(f"no unique admissible discontinuity leaves the vertex of {name} "
                             f"({len(candidates)} candidates)", name, vertex,
                             limit="no_admissible_line" if not candidates else None)
    return candidates[0]
