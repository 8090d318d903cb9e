"""Physics layer: the cohesionless Coulomb material in plane strain, with no knowledge of any mesh.

Every function here is vectorised (NumPy broadcasting) and follows the reference paper's
conventions (its eqs. 3 and 5-7):

* ``x`` vertical upward, ``y`` horizontal, gravity along ``-x``;
* stresses tension positive, ``sxx = -p + q cos 2psi``, ``syy = -p - q cos 2psi``,
  ``sxy = q sin 2psi`` (eq. 3), ``q = p sin(phi)`` (eq. 5);
* ``psi`` is the angle from the x axis to the direction of the algebraically largest (least
  compressive) principal stress ``s1``;
* ``eps = pi/4 + phi/2``; the alpha characteristic has direction angle ``psi - eps`` (eq. 6),
  the beta characteristic ``psi + eps`` (eq. 7).

The compatibility relations (eqs. 8-9) are written

    alpha:  dp + 2 p tan(phi) dpsi = S_alpha ds,   S_alpha = -(rho g / cos phi) sin(psi + eps)
    beta:   dp - 2 p tan(phi) dpsi = S_beta  ds,   S_beta  = +(rho g / cos phi) sin(psi - eps)

with ``ds`` the arc length along ``(cos chi, sin chi)``, ``chi`` the characteristic's direction
angle.  The source terms live in :class:`CoulombLaw` so that the numerics never hard-code them.

Axisymmetry (``CoulombLaw(..., geometry="axisymmetric")``: ``x`` the axis, ``y`` the distance from
it, Haar-von Karman hoop stress ``s_hoop = -p (1 + k sin phi)``, ``k = +1`` passive, ``-1``
active) adds a hoop term to each source (derivation in ``docs/axisymmetric.md``):

    S_alpha += (p tan(phi) / y) [cos(psi - eps) - k cos(psi + eps)]
    S_beta  += (p tan(phi) / y) [k cos(psi - eps) - cos(psi + eps)]

i.e. ``+2 p tan(phi) sin(eps) sin(psi) / y`` on both families in the passive state and
``+-2 p tan(phi) cos(eps) cos(psi) / y`` (alpha +, beta -) in the active state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError

PASSIVE = "passive"
ACTIVE = "active"
_STATE_ALIASES = {"passive": PASSIVE, "discharge": PASSIVE, "active": ACTIVE, "filling": ACTIVE}
PLANE = "plane"
AXISYMMETRIC = "axisymmetric"
_GEOMETRY_ALIASES = {"plane": PLANE, "wedge": PLANE, "axisymmetric": AXISYMMETRIC, "conical": AXISYMMETRIC,
                     "cone": AXISYMMETRIC}


def _alias(table, name, what, value, choices):
    """``table[value]`` (case-insensitive), else a ParameterError for ``name`` listing ``choices``."""
    try:
        return table[str(value).lower()]
    except KeyError:
        raise ParameterError(name, f"unknown {what} {value!r}; use {choices}") from None


def normalise_state(state: str) -> str:
    """Return ``"passive"`` or ``"active"`` for the accepted spellings of a stress state.

    ``discharge`` is the passive state (converging flow, horizontal compression dominant) and
    ``filling`` the active one.
    """
    return _alias(_STATE_ALIASES, "state", "stress state", state, "discharge (passive) or filling (active)")


def normalise_geometry(geometry: str) -> str:
    """Return ``"plane"`` or ``"axisymmetric"`` for the accepted spellings of a geometry.

    ``wedge`` is plane strain, ``conical`` (or ``cone``) axisymmetric.
    """
    return _alias(_GEOMETRY_ALIASES, "geometry", "geometry", geometry, "wedge (plane) or conical (axisymmetric)")


def eps_angle(phi):
    """Angle between ``s1`` and either characteristic, ``eps = pi/4 + phi/2`` (radians)."""
    return 0.25 * np.pi + 0.5 * np.asarray(phi)


def characteristic_angles(psi, phi):
    """Direction angles ``(chi_alpha, chi_beta) = (psi - eps, psi + eps)`` (eqs. 6-7)."""
    e = eps_angle(phi)
    return psi - e, psi + e


def stress_from_p_psi(p, psi, phi):
    """Cartesian stress components (tension positive) of a yielding state, eqs. (3) and (5).

    Returns
    -------
    sxx, syy, sxy : ndarray
    """
    q = p * np.sin(phi)
    c, s = np.cos(2.0 * psi), np.sin(2.0 * psi)
    return -p + q * c, -p - q * c, q * s


def p_psi_from_stress(sxx, syy, sxy):
    """Invert eq. (3): mean pressure ``p``, radius ``q`` and ``psi`` in ``[0, pi)``.

    ``psi`` is the direction of the algebraically largest principal stress.  The state need
    not be at yield; the mobilised friction is ``asin(q / p)``.
    """
    half_diff = 0.5 * (np.asarray(sxx) - np.asarray(syy))
    p = -0.5 * (np.asarray(sxx) + np.asarray(syy))
    q = np.hypot(half_diff, sxy)
    psi = np.mod(0.5 * np.arctan2(sxy, half_diff), np.pi)
    return p, q, psi


def traction(p, psi, normal_angle, phi):
    """Normal and shear traction on a plane whose normal makes ``normal_angle`` with x.

    Eqs. (13)-(14) with (3) and (5): ``sigma_nn = -p + q cos(2 psi - 2 eta)`` (tension
    positive) and ``sigma_nt = q sin(2 psi - 2 eta)``, the component along
    ``t = (-sin eta, cos eta)`` of the traction ``sigma . n``.
    """
    q = p * np.sin(phi)
    d = 2.0 * (psi - normal_angle)
    return -p + q * np.cos(d), q * np.sin(d)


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


def effective_wall_friction(phi, phi_w):
    """Wall friction angle that the material can mobilise: ``min(phi_w, phi)``.

    A wall rougher than the material (``phi_w >= phi``) is *fully rough*: the material shears
    inside itself along the wall instead of slipping on it.
    """
    return np.minimum(phi_w, phi)


def wall_psi(outward_normal_angle, phi, phi_w, state, psi_ref=0.0):
    """``psi`` on a straight wall with Coulomb friction, for either stress state.

    The wall's friction on the material acts **up** the wall (it resists downward slip):
    ``tau_up = sigma_n tan(phi_w)`` with ``sigma_n`` compression positive.  Writing
    ``delta = 2 (psi - eta)`` (``eta`` the outward normal of the material, i.e. pointing into
    the wall) the condition is ``s_t sin(phi) sin(delta) = (1 - sin(phi) cos(delta)) tan(phi_w)``
    with ``s_t = +1`` when ``t = (-sin eta, cos eta)`` points up the wall.  With
    ``sin(omega) = sin(phi_w)/sin(phi)`` its two roots are

        passive:  delta = s_t (pi - omega - phi_w)     (s1 close to the wall: high wall pressure)
        active:   delta = s_t (omega - phi_w)

    For the right wall of a hopper, ``y = x tan(theta_w)``, this is
    ``psi_w = theta_w + (omega + phi_w)/2`` (passive) and
    ``theta_w + pi/2 - (omega - phi_w)/2`` (active).  ``phi_w >= phi`` is a fully rough wall:
    ``phi_w`` is replaced by ``phi`` (``omega = pi/2``) and both states give the same
    ``psi``, for which the wall is an alpha or beta characteristic.

    Parameters
    ----------
    outward_normal_angle : float or ndarray
        Angle from x of the wall normal pointing out of the material (radians).  The wall may not
        be horizontal (``sin(eta) != 0``): "up the wall" must exist.
    phi, phi_w : float
        Internal and wall friction angles (radians), ``phi_w >= 0``.
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.
    psi_ref : float
        The result is returned modulo pi as the value nearest to ``psi_ref``, so that it joins a
        continuous interior field.
    """
    state = normalise_state(state)
    eta = np.asarray(outward_normal_angle, dtype=float)
    sin_eta = np.sin(eta)
    if np.any(np.abs(sin_eta) < 1e-12):
        raise ParameterError("wall angle", "a horizontal wall has no up-slope direction for friction")
    s_t = np.where(-sin_eta > 0.0, 1.0, -1.0)
    phi_eff = effective_wall_friction(phi, phi_w)
    omega = np.arcsin(np.clip(np.sin(phi_eff) / np.sin(phi), -1.0, 1.0))
    if state == PASSIVE:
        delta = s_t * (np.pi - omega - phi_eff)
    else:
        delta = s_t * (omega - phi_eff)
    psi = eta + 0.5 * delta
    return nearest_mod_pi(psi, psi_ref)


def axis_psi(state, psi_ref=0.0):
    """``psi`` on a vertical symmetry axis (``sxy = 0``): 0 in the passive, pi/2 in the active state."""
    value = 0.0 if normalise_state(state) == PASSIVE else 0.5 * np.pi
    return float(nearest_mod_pi(value, psi_ref))


def nearest_mod_pi(psi, psi_ref):
    """The representative of ``psi`` modulo pi nearest to ``psi_ref``."""
    return psi - np.pi * np.round((psi - psi_ref) / np.pi)


def wall_tractions(p, psi, outward_normal_angle, phi):
    """Compression-positive normal stress and up-wall shear stress that a wall carries.

    Returns ``(sigma_n, tau)``: ``sigma_n = -sigma_nn`` on the wall plane and ``tau`` the
    component, along the up-wall tangent, of the traction the wall exerts on the material
    (positive when the wall's friction acts up the wall, resisting downward slip).
    """
    eta = np.asarray(outward_normal_angle, dtype=float)
    sigma_nn, sigma_nt = traction(p, psi, eta, phi)
    s_t = np.where(-np.sin(eta) > 0.0, 1.0, -1.0)
    # The traction on the material's face with outward normal n is sigma.n; its component along
    # t is sigma_nt, and t = s_t * (up-wall tangent).
    return -sigma_nn, s_t * sigma_nt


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


@dataclass(frozen=True)
class CoulombLaw:
    """A cohesionless Coulomb material at yield, with gravity along ``-x``.

    Parameters
    ----------
    phi : float
        Angle of internal friction (radians), in (0, pi/2).
    unit_weight : float
        ``rho g`` (N/m^3), >= 0.
    geometry : str
        ``"plane"`` (plane strain, default; also ``"wedge"``) or ``"axisymmetric"`` (also
        ``"conical"``): ``x`` is then the symmetry axis and ``y >= 0`` the distance from it.
    state : str
        ``passive``/``discharge`` (default) or ``active``/``filling``; fixes the Haar-von Karman
        hoop stress of the axisymmetric law, ``s_hoop = -p (1 + sin phi)`` (passive: the major
        compressive principal stress) or ``-p (1 - sin phi)`` (active).  No effect in plane strain.

    The source terms of the compatibility relations are the only place where the body force
    and the hoop stress enter the numerics; :mod:`granflow.unitprocess` calls them with
    chord-midpoint ``x, y`` and chord-averaged ``p, psi``.  With ``G = rho g / cos(phi)``:

        S_alpha = -G sin(psi + eps) + p (hoop_alpha[0] sin psi + hoop_alpha[1] cos psi) / y
        S_beta  = +G sin(psi - eps) + p (hoop_beta[0]  sin psi + hoop_beta[1]  cos psi) / y

    with ``hoop_alpha = hoop_beta = (2 tan(phi) sin(eps), 0)`` (axisymmetric, passive),
    ``hoop_alpha = (0, 2 tan(phi) cos(eps))``, ``hoop_beta = (0, -2 tan(phi) cos(eps))``
    (axisymmetric, active) and no hoop term in plane strain (``docs/axisymmetric.md``).
    """

    phi: float
    unit_weight: float
    geometry: str = PLANE
    state: str = PASSIVE

    def __post_init__(self):
        if not (0.0 < self.phi < 0.5 * np.pi):
            raise ParameterError("phi", f"must lie in (0, 90) degrees, got {np.degrees(self.phi):.6g}")
        if not (self.unit_weight >= 0.0) or not np.isfinite(self.unit_weight):
            raise ParameterError("density", f"unit weight rho*g must be >= 0, got {self.unit_weight!r}")
        object.__setattr__(self, "geometry", normalise_geometry(self.geometry))
        object.__setattr__(self, "state", normalise_state(self.state))

        # derived constants, fixed with the (frozen) law
        object.__setattr__(self, "eps", 0.25 * math.pi + 0.5 * self.phi)
        object.__setattr__(self, "tan_phi", math.tan(self.phi))
        object.__setattr__(self, "_gravity", self.unit_weight / math.cos(self.phi))
        object.__setattr__(self, "axisymmetric", self.geometry == AXISYMMETRIC)
        two_t = 2.0 * self.tan_phi
        if not self.axisymmetric:
            hoop_alpha = hoop_beta = (0.0, 0.0)
        elif self.state == PASSIVE:
            hoop_alpha = hoop_beta = (two_t * math.sin(self.eps), 0.0)
        else:
            hoop_alpha = (0.0, two_t * math.cos(self.eps))
            hoop_beta = (0.0, -two_t * math.cos(self.eps))
        object.__setattr__(self, "hoop_alpha", hoop_alpha)
        object.__setattr__(self, "hoop_beta", hoop_beta)

    def kernel_parameters(self):
        """The law as the compiled kernels read it (:mod:`granflow._kernels`).

        ``(eps, 2 tan(phi), rho g / cos(phi), phi, *hoop_alpha, *hoop_beta)``; the hoop
        coefficients are zero in plane strain.
        """
        return np.array([self.eps, 2.0 * self.tan_phi, self._gravity, self.phi, *self.hoop_alpha, *self.hoop_beta])

    def alpha_source(self, x, y, p, psi):
        """``S_alpha`` in ``dp + 2 p tan(phi) dpsi = S_alpha ds`` along alpha (eq. 8, plus the hoop term)."""
        gravity = -self._gravity * np.sin(psi + self.eps)
        if not self.axisymmetric:
            return gravity
        return gravity + hoop_source(y, p, psi, *self.hoop_alpha)

    def beta_source(self, x, y, p, psi):
        """``S_beta`` in ``dp - 2 p tan(phi) dpsi = S_beta ds`` along beta (eq. 9, plus the hoop term)."""
        gravity = self._gravity * np.sin(psi - self.eps)
        if not self.axisymmetric:
            return gravity
        return gravity + hoop_source(y, p, psi, *self.hoop_beta)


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
    from .errors import NumericalError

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
    """Haar-von Karman hoop stress (tension positive): ``-p (1 + sin phi)`` passive, ``-p (1 - sin phi)`` active."""
    k = 1.0 if normalise_state(state) == PASSIVE else -1.0
    return -np.asarray(p) * (1.0 + k * np.sin(phi))


def hoop_rate(y, v, vy):
    """Hoop strain rate ``v / y`` of an axisymmetric flow; on the axis its limit ``dv/dy`` (``v = 0`` there)."""
    y = np.asarray(y, dtype=float)
    on_axis = y == 0.0
    return np.where(on_axis, vy, v / np.where(on_axis, 1.0, y))
