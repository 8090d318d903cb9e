"""The switch at the transition of a silo: the vertex analysis of an active bin over a passive hopper.

A vertical bin (walls ``y = +-b``) stands on a hopper (right wall ``y = x tan(theta_w)`` for
``x <= H``); the transition vertex is ``T = (H, b)``, ``b = H tan(theta_w)``.  In mass-flow
discharge the classical picture (Jenike & Johanson 1968; Walters 1973) is an active (filling)
state in the bin over a passive (discharge) state in the hopper, the state changing at ``T``.
This module is the closure-independent part of that picture: what the jump conditions (15)-(16)
and the characteristic relations (8)-(9) of the reference paper fix at ``T`` itself, in the
limit of a small neighbourhood of the vertex, where every region is uniform or a centred fan
(gravity's source terms vanish there with the path length).

The *switch line* leaves ``T`` into the material with the arriving active bin-wall state
``psi+`` (:func:`bin_wall_psi`) on its upper (plus) side and a line-side state ``psi_L`` on its
lower (minus) side.  It is *undercompressive*: both characteristics of the active state cross it
from above, and both of ``psi_L`` leave it downward, so no characteristic from below reaches it
and only two relations (the jump conditions) hold on it: its direction and ``p_L / p+`` follow
from ``psi_L``, and ``psi_L`` is free.  From ``psi_L`` the passive hopper-wall state
``psi_w`` (:func:`hopper_wall_psi`) is reached at ``T`` by a centred fan (the corner criterion,
:func:`~granflow.physics.jumps.corner_transition`, says ``fan``; the fan's invariant is exact
at the vertex, :func:`fan_pressure_ratio`), by a second, ordinary line (the tests of
:func:`~granflow.physics.jumps.vertex_jump`), or directly (``psi_L = psi_w``, the *plain vertex*).

Orientations (the signs with which each family marches, :func:`~granflow.physics.jumps.downstream_direction`):
the active bin net ``(-1, +1)`` with ``psi+`` near ``pi/2``, every net below the switch line
``(-1, -1)`` with ``psi_w`` near its axis value 0 (``psi_L`` is taken modulo ``2 pi`` as the
representative for which both its downstream characteristics leave the switch line downward).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import NumericalError
from .jumps import corner_transition, downstream_direction, type_margin, uniform_jump, vertex_jump
from .wall import wall_psi, wall_tractions

#: The orientation of the active bin net (alpha marched with -1, beta with +1: both downward).
ACTIVE_ORIENTATION = (-1.0, 1.0)
#: The orientation of the passive nets below the switch line.
PASSIVE_ORIENTATION = (-1.0, -1.0)
#: The outward normal of the right bin wall, ``y = b``.
BIN_WALL_NORMAL = 0.5 * math.pi
#: Step (radians) of the scan of ``psi_L`` that brackets the ends of its admissible range.
SCAN_STEP = math.radians(0.25)


def hopper_wall_normal(theta_w):
    """The outward normal angle of the right hopper wall ``y = x tan(theta_w)``: ``theta_w + pi/2``."""
    return theta_w + 0.5 * math.pi

def bin_wall_psi(phi, phi_w):
    """``psi`` of the active (filling) state on the vertical bin wall, the representative near ``pi/2``."""
    return float(wall_psi(BIN_WALL_NORMAL, phi, phi_w, "active", 0.5 * math.pi))

def hopper_wall_psi(theta_w, phi, phi_w, state="passive"):
    """``psi`` on the hopper wall in ``state``, the representative near the passive axis value 0
    (active: the representative ``> pi/2``, the one :func:`wall_psi` gives near ``pi/2``)."""
    ref = 0.0 if state in ("passive", "discharge") else 0.5 * math.pi
    return float(wall_psi(hopper_wall_normal(theta_w), phi, phi_w, state, ref))

def material_wedge(theta_w):
    """``inside(d)``: True for directions ``d`` from ``T`` into the material.

    The material at ``T`` fills the wedge between the bin wall upward, ``(1, 0)``, and the hopper
    wall downward, ``(-cos theta_w, -sin theta_w)``, on the side of the axis: ``d_y < 0`` and
    ``cos(theta_w) d_y - sin(theta_w) d_x < 0`` (interior angle ``pi - theta_w``).
    """
    c, s = math.cos(theta_w), math.sin(theta_w)
    return lambda d: d[1] < 0.0 and c * d[1] - s * d[0] < 0.0

def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]

def _leave_to(direction, psi, phi, orientation, side):
    """True when both downstream characteristics of ``psi`` cross the line of ``direction`` to
    ``side`` (the sign of ``direction x d``; ``-1``: clockwise of the line, toward the hopper wall)."""
    return all(side * _cross(direction, downstream_direction(psi, phi, f, orientation)) > 0.0
               for f in ("alpha", "beta"))

def fan_pressure_ratio(psi_from, psi_to, phi, family):
    """``p_to / p_from`` across a weightless centred fan of ``family`` rays, from ``psi_from`` to ``psi_to``.

    The rays of an alpha fan are alpha lines, crossed by beta lines, along which
    ``dp - 2 p tan(phi) dpsi = 0`` (eq. 9 without its source): ``p exp(-2 psi tan phi)`` is
    constant.  A beta fan keeps the alpha invariant ``p exp(+2 psi tan phi)`` (eq. 8).  At a
    vertex the sources (gravity) vanish with the path length, so the ratio is exact there.
    """
    sign = 1.0 if family == "alpha" else -1.0
    return math.exp(sign * 2.0 * math.tan(phi) * (psi_to - psi_from))


@dataclass(frozen=True)
class SwitchLine:
    """An admissible switch line at ``T``: ``ratio = p_L / p+``, the normal angle ``eta``, the unit
    ``direction`` from ``T``, the type margins of the two sides (radians, > 0 spacelike; plus: the
    active state with mixed signs, minus: ``psi_line`` with equal signs) and ``psi_line``, the
    line-side state as the representative whose downstream characteristics leave the line downward."""

    ratio: float
    eta: float
    direction: tuple
    margin_plus: float
    margin_minus: float
    psi_line: float


def entering_roots(theta_w, phi, psi_plus, psi_line):
    """The roots of :func:`uniform_jump` between ``psi_plus`` and ``psi_line`` whose line enters the
    material at ``T`` with ``p_L > 0``: a list of ``(ratio, eta, direction)``, whatever their type."""
    inside = material_wedge(theta_w)
    found = []
    for eta, ratio in uniform_jump(1.0, psi_plus, psi_line, phi):
        zeta = eta + 0.5 * math.pi
        for sense in (1.0, -1.0):
            d = (sense * math.cos(zeta), sense * math.sin(zeta))
            if ratio > 0.0 and inside(d):
                found.append((ratio, eta, d))
    return found

def switch_lines(theta_w, phi, psi_plus, psi_line):
    """The admissible switch lines between the active ``psi_plus`` and the line-side ``psi_line``.

    Of :func:`entering_roots`, those spacelike for both sides (:func:`type_margin` > 0 with each
    side's own signs) that both active characteristics cross downward (toward the hopper wall)
    and that both characteristics of ``psi_line`` leave downward (undercompressive).
    """
    lines = []
    for ratio, eta, d in entering_roots(theta_w, phi, psi_plus, psi_line):
        zeta = eta + 0.5 * math.pi
        m_plus = type_margin(zeta, psi_plus, phi, False)
        m_minus = type_margin(zeta, psi_line, phi, True)
        if m_plus <= 0.0 or m_minus <= 0.0 or not _leave_to(d, psi_plus, phi, ACTIVE_ORIENTATION, -1.0):
            continue
        # the representative (modulo 2 pi) whose passive net leaves the line downward
        rep = psi_line if _leave_to(d, psi_line, phi, PASSIVE_ORIENTATION, -1.0) else psi_line + math.pi
        lines.append(SwitchLine(ratio, eta, d, m_plus, m_minus, rep))
    return lines

def switch_line(theta_w, phi, psi_plus, psi_line):
    """The unique admissible switch line (:func:`switch_lines`).

    Raises
    ------
    NumericalError
        ``limit="no_admissible_line"`` when none exists; without a limit when more than one does.
    """
    lines = switch_lines(theta_w, phi, psi_plus, psi_line)
    if len(lines) != 1:
        raise NumericalError(f"no unique admissible switch line leaves the transition ({len(lines)} candidates)",
                             "transition vertex", limit="no_admissible_line" if not lines else None)
    return lines[0]

def vertex_completion(theta_w, phi, line, psi_wall):
    """How the wall state ``psi_wall`` is reached at ``T`` from the minus side of ``line``.

    In the wedge between the switch line and the hopper wall (the passive orientation): the
    corner criterion's ``fan`` (ratio by :func:`fan_pressure_ratio`), ``none`` (the plain
    vertex), or else a second line by :func:`vertex_jump`'s tests whose upstream characteristics
    both cross it toward the wall.  The criterion's ``determinate`` (no characteristic of
    ``psi_L`` enters the wedge) also leads to the line, since the wall state asked for is the
    passive one (friction fully mobilised); where ``psi_L`` itself meets the wall's friction as an
    inequality it could also hold at the wall with no line, a structure this function does not
    return (between the active hopper-wall state and the wall normal).

    Returns ``(kind, family_or_direction, p_wall / p_L)``: ``("fan", family, r)``, ``("none",
    None, 1.0)`` or ``("line", direction, r)``; ``None`` when no admissible completion exists.
    """
    wedge = material_wedge(theta_w)
    below = lambda d: _cross(line.direction, d) < 0.0 and wedge(d)  # noqa: E731 (the sub-wedge)
    wall_down = (-math.cos(theta_w), -math.sin(theta_w))
    psi_l = psi_wall + math.remainder(line.psi_line - psi_wall, 2.0 * math.pi)  # the fan's continuous psi
    kind, family = corner_transition(psi_l, psi_wall, wall_down, below, phi, PASSIVE_ORIENTATION)
    if kind == "fan":
        return "fan", family, fan_pressure_ratio(psi_l, psi_wall, phi, family)
    if kind == "none":
        return "none", None, 1.0
    try:
        ratio, _, d = vertex_jump(psi_l, psi_wall, phi, below, PASSIVE_ORIENTATION, "transition vertex")
    except NumericalError:
        return None
    side = 1.0 if _cross(d, wall_down) > 0.0 else -1.0
    if not _leave_to(d, psi_l, phi, PASSIVE_ORIENTATION, side):
        return None
    return "line", d, ratio


@dataclass(frozen=True)
class LineStateVertex:
    """The vertex ``T`` for one line-side state ``psi_line``: the switch line, how the wall state is
    reached (``kind``: ``fan``, ``line`` or ``none``; ``how``: the fan's family or the second
    line's direction), ``p_wall / p+`` and the wall's normal stress just below ``T`` at ``p+``."""

    line: SwitchLine
    kind: str
    how: object
    ratio: float
    sigma_n_below: float


def line_state_vertex(theta_w, phi, phi_w, psi_line, p_plus=1.0):
    """The vertex for the line-side state ``psi_line``, or ``None`` where it is not admissible.

    Admissible: exactly one switch line (:func:`switch_lines`) and a completion to the passive
    hopper-wall state (:func:`vertex_completion`).
    """
    psi_plus, psi_wall = bin_wall_psi(phi, phi_w), hopper_wall_psi(theta_w, phi, phi_w)
    lines = switch_lines(theta_w, phi, psi_plus, psi_line)
    if len(lines) != 1:
        return None
    completion = vertex_completion(theta_w, phi, lines[0], psi_wall)
    if completion is None:
        return None
    kind, how, r = completion
    ratio = lines[0].ratio * r
    sigma = float(wall_tractions(ratio * p_plus, psi_wall, hopper_wall_normal(theta_w), phi)[0])
    return LineStateVertex(lines[0], kind, how, ratio, sigma)

def line_state_range(theta_w, phi, phi_w, step=SCAN_STEP, tol=1e-13):
    """The interval of ``psi_line`` (continuous with the wall state ``psi_w``) around ``psi_w``
    where :func:`line_state_vertex` is admissible: scanned outward from ``psi_w`` in ``step``
    (offset by half a step, so the scan never meets ``psi_w -+ pi/2``, where the formula of
    :func:`uniform_jump` is 0/0), each end then bisected to ``tol``.

    Returns ``(low, high)``: the last admissible values found (open ends: the limits are not admissible).
    """
    psi_wall = hopper_wall_psi(theta_w, phi, phi_w)

    def ok(psi):
        return line_state_vertex(theta_w, phi, phi_w, psi) is not None

    ends = []
    for sign in (-1.0, 1.0):
        inner, k = psi_wall, 0
        while True:
            outer = psi_wall + sign * (k + 0.5) * step
            if abs(outer - psi_wall) >= math.pi or not ok(outer):
                break
            inner, k = outer, k + 1
        while abs(outer - inner) > tol:
            mid = 0.5 * (inner + outer)
            inner, outer = (mid, outer) if ok(mid) else (inner, mid)
        ends.append(inner)
    return tuple(ends)


@dataclass(frozen=True)
class SwitchVertex:
    """The switch at the transition vertex ``T`` (:func:`switch_vertex`).  Angles in radians.

    ``psi_plus`` (active bin wall) and ``psi_minus`` (passive hopper wall) are the two wall states;
    the plain vertex joins them by one line of unit ``direction`` from ``T``, rising at ``angle``
    above the horizontal toward the axis, normal ``eta``, ``ratio = p-/p+``; ``margin_plus`` and
    ``margin_minus`` are its type margins (> 0: spacelike for that side); ``roots`` counts the
    jump roots entering the material.  ``sigma_n_above`` (bin wall at ``p+``) and
    ``sigma_n_below`` (hopper wall at ``p- = ratio p+``) are compression-positive wall normal
    stresses, ``sigma_ratio`` their ratio.  ``psi_line_range`` is the admissible interval of
    the line-side state and ``sigma_n_below_range`` the wall stress just below ``T`` over it
    (its values at the ends: the stress rises monotonically with the line-side state).
    """

    theta_w: float
    phi: float
    phi_w: float
    p_plus: float
    psi_plus: float
    psi_minus: float
    direction: tuple
    angle: float
    eta: float
    ratio: float
    margin_plus: float
    margin_minus: float
    roots: int
    sigma_n_above: float
    sigma_n_below: float
    sigma_ratio: float
    psi_line_range: tuple
    sigma_n_below_range: tuple

    @property
    def angle_deg(self):
        """:attr:`angle` in degrees."""
        return math.degrees(self.angle)


def switch_vertex(theta_w, phi, phi_w, p_plus=1.0):
    """The vertex analysis of the active-passive switch at the transition ``T`` (module docstring).

    Parameters
    ----------
    theta_w, phi, phi_w : float
        Hopper half-angle, internal and wall friction angles (radians), ``phi_w < phi``.
    p_plus : float
        The mean pressure of the active bin-wall state arriving at ``T``.

    Raises
    ------
    NumericalError
        ``limit="no_admissible_line"`` if no admissible switch line joins the two wall states.
    """
    psi_plus, psi_minus = bin_wall_psi(phi, phi_w), hopper_wall_psi(theta_w, phi, phi_w)
    roots = len(entering_roots(theta_w, phi, psi_plus, psi_minus))
    line = switch_line(theta_w, phi, psi_plus, psi_minus)
    d = line.direction
    above = float(wall_tractions(p_plus, psi_plus, BIN_WALL_NORMAL, phi)[0])
    below = float(wall_tractions(line.ratio * p_plus, psi_minus, hopper_wall_normal(theta_w), phi)[0])
    low, high = line_state_range(theta_w, phi, phi_w)
    sigmas = [line_state_vertex(theta_w, phi, phi_w, psi, p_plus).sigma_n_below for psi in (low, high)]
    return SwitchVertex(theta_w, phi, phi_w, p_plus, psi_plus, psi_minus, d, math.atan2(d[0], -d[1]), line.eta,
                        line.ratio, line.margin_plus, line.margin_minus, roots, above, below, below / above,
                        (low, high), (min(sigmas + [below]), max(sigmas + [below])))
