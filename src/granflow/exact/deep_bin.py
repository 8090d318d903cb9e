"""The depth-invariant stress field of a deep vertical bin, plane or cylindrical (Janssen's deep state, exact).

Conventions of :mod:`granflow.physics` (see :mod:`granflow.exact`): ``x`` vertical upward, ``y``
the distance from the axis (the radius ``r`` in a cylinder), gravity along ``-x``, tension
positive, ``sxx = -p + q cos 2psi``, ``syy = -p - q cos 2psi``, ``sxy = q sin 2psi``,
``q = p sin(phi)``.  The wall is ``y = b`` (half-width or radius), with Coulomb friction acting
**up** the wall on the material.

Far below the top of a tall bin the stress no longer changes with depth (Janssen's asymptote).
A field independent of ``x`` is an exact solution of the equations of granflow's law, whose
equilibrium then reduces to

    plane:        d sxy/dy = rho g,            d syy/dy = 0
    cylinder:     (1/r) d(r sxy)/dr = rho g,   d syy/dr + (syy - s_hoop)/r = 0

so that ``sxy = rho g y`` (plane) or ``rho g r / 2`` (cylinder: the only solution finite on the
axis), which is the global balance of a slice (wall shear times perimeter = weight per unit
depth).  Write ``N = -syy`` (the horizontal stress, compression positive) and ``tan(mu) = sxy/N``
(the friction mobilised on the vertical plane through the point).  At yield, on a vertical plane
``sxy/N = sin(phi) sin 2psi / (1 + sin(phi) cos 2psi)`` is the wall condition of
:func:`granflow.physics.wall_psi` with ``mu`` for ``phi_w``: with ``sin(omega) = sin(mu)/sin(phi)``

    passive (discharge):  psi = (omega + mu) / 2
    active (filling):     psi = pi/2 - (omega - mu) / 2
    p = N / D,  D = 1 + sin(phi) cos 2psi = cos(mu) (cos(mu) + j sin(phi) cos(omega))

(``j = +1`` passive, ``-1`` active: the two roots of the yield condition for ``sxx``, the
passive one the smaller vertical compression on the axis), so ``psi = 0`` (passive) or ``pi/2`` (active) on the axis,
where ``mu = 0``, and ``psi`` is exactly the wall state where ``mu = phi_w``: the condition
``tau / sigma_n = tan(phi_w)`` at the wall fixes ``N`` there, ``N_w = rho g (A/U) / tan(phi_w)``
(``A/U = b`` plane, ``R/2`` cylinder), Janssen's deep wall pressure.

Plane: ``N = N_w`` everywhere, ``tan(mu) = tan(phi_w) y / b``: a closed form.

Cylinder: with the Haar-von Karman hoop stress ``s_hoop = -p (1 + j sin phi)``
(:func:`granflow.physics.hoop_stress`), ``syy - s_hoop = p S (j - cos 2psi)`` (``S = sin phi``)
and ``p = T / (S sin 2psi)``, ``T = sxy = rho g r / 2``, the radial equation is

    dN/dr = (syy - s_hoop) / r = (rho g / 2) tan(psi)  (passive),  -(rho g / 2) cot(psi)  (active)

With ``N = T F(psi)``, ``F = (1 + S cos 2psi) / (S sin 2psi) = cot(mu)``, it is separable,
``d ln r / d psi = F' / (tan psi - F)`` (passive; ``-cot psi`` for ``tan psi`` active), and in
``u = cos 2psi`` rational: ``d ln r = -(S + u) du / ((1 - u^2) (1 - j S + 2 S u))``.  Its
integral, by partial fractions, is the closed form

    passive:  ln r = ln tan(psi) + ((1 - 2e) / 3) ln(1 + e w) / e + const,
              e = 3 S - 1,  w = 1 - 3 / (4 cos^2 psi)       (ln(1 + e w)/e -> w at S = 1/3)
    active:   ln r = (1 + S)/(1 + 3S) ln sin(psi) + ln cos(psi)
                     - (1 + 2S)/(1 + 3S) ln(1 + S + 2 S cos 2psi) + const

and ``ln N = ln r - ln tan(mu) + const``; the constants are fixed at the wall, ``r = R`` where
``psi = psi_w`` and ``N = N_w``, so the wall condition holds exactly, and the axis state is the
limit ``psi -> psi_axis`` (``r -> 0``, ``T -> 0``).  The axis pressure is the limit of ``N``:
``ln N_0 = ln N_w + L - (ln r - ln tan mu)(psi_w)`` with ``L = ((1 - 2e)/3) ln(1 + e/4)/e +
ln((1 + S)/(2S))`` (passive) or ``-(1 + 2S)/(1 + 3S) ln(1 - S) + ln((1 - S)/(2S))`` (active).
The active field exists for every wall.  The passive one needs ``1 - S + 2 S cos 2psi > 0`` up
to the wall (``ln r`` is infinite where it vanishes): for ``S <= 1/2`` (``phi <= 30`` degrees)
up to the fully rough wall, else for ``tan^2(phi_w) < (3S - 1)/(1 + S)``
(:func:`deep_bin_wall_friction_limit`); the axis pressure falls to 0 at the limit.  A wall with
``phi_w >= phi`` is fully rough (:func:`granflow.physics.is_fully_rough`): ``phi_w`` is replaced
by ``phi`` (:func:`granflow.physics.effective_wall_friction`), the wall is an alpha
characteristic (``d psi/d y`` infinite there) and both states give ``psi = pi/4 + phi/2`` there.

References: H. A. Janssen, Versuche ueber Getreidedruck in Silozellen, Z. Ver. Dtsch. Ing. 39
(1895) 1045-1049 (the deep state); R. M. Nedderman, Statics and kinematics of granular materials
(1992), ch. 3 and 5 (Janssen's analysis and the stress at incipient failure in a vertical bin);
A. Haar and Th. von Karman (1909) for the hoop stress (``docs/axisymmetric.md``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import NoSolutionError, ParameterError
from ..physics import (
    AXISYMMETRIC,
    PASSIVE,
    PLANE,
    effective_wall_friction,
    hoop_stress,
    normalise_state,
    stress_from_p_psi,
)
from ._common import _HALF_PI, _as_output, _check_phi, _check_unit_weight, _deg_text

_GEOMETRIES = {"plane": PLANE, "wedge": PLANE, "axisymmetric": AXISYMMETRIC, "cylinder": AXISYMMETRIC,
               "cylindrical": AXISYMMETRIC}
#: Bisection steps of the inversion ``r -> psi`` in a cylinder (the bracket, at most pi/2 wide,
#: shrinks to 2^-60 of it: below the round-off of ``psi``).
_BISECTIONS = 60


@dataclass(frozen=True, eq=False, repr=False)
class DeepBinField:
    """The depth-invariant stress field of a vertical bin (built by :func:`deep_bin_field`).

    Attributes
    ----------
    phi, phi_w : float
        Internal and wall friction angles as given (radians).
    wall_friction : float
        The friction angle mobilised on the wall, ``min(phi_w, phi)`` (radians).
    width : float
        Half-width ``b`` (plane) or radius ``R`` (cylinder), m.
    unit_weight : float
        ``rho g`` (N/m^3).
    state, geometry : str
        ``"passive"``/``"active"`` and ``"plane"``/``"axisymmetric"``.
    wall_normal_stress : float
        ``sigma_n`` on the wall, compression positive (Pa): ``rho g b / tan(phi_w)`` (plane,
        where it is ``-syy`` everywhere, the ``P`` of Janssen) or ``rho g R / (2 tan(phi_w))``.
    axis_normal_stress : float
        ``-syy`` on the axis (Pa); equal to the wall's in the plane.
    psi_axis, psi_wall : float
        ``psi`` on the axis (0 passive, pi/2 active) and on the wall (radians), the latter equal
        to :func:`granflow.physics.wall_psi` of a vertical right wall.
    cauchy_margin : float
        The smallest angle (radians) between a horizontal line and a characteristic of the field:
        positive when a horizontal cut carries valid Cauchy data for a march downward.
    """

    phi: float
    phi_w: float
    wall_friction: float
    width: float
    unit_weight: float
    state: str
    geometry: str
    wall_normal_stress: float
    axis_normal_stress: float
    psi_axis: float
    psi_wall: float
    cauchy_margin: float

    @property
    def janssen_sigma_n(self) -> float:
        """Janssen's deep wall pressure ``rho g (A/U) / tan(phi_w)``, ``A/U = b`` (plane) or ``D/4``
        (cylinder, ``D = 2R``), with the mobilised wall friction: the exact field's wall normal stress."""
        return self.wall_normal_stress

    def _j(self):
        return 1.0 if self.state == PASSIVE else -1.0

    def _psi(self, y):
        """``psi`` at the distances ``y`` from the axis (checked to lie in [0, width])."""
        y = np.asarray(y, dtype=float)
        tol = 1e-12 * self.width
        if np.any(~np.isfinite(y)) or np.any(y < -tol) or np.any(y > self.width + tol):
            raise ValueError(f"y must lie in [0, {self.width:.6g}] m (axis to wall)")
        rho = np.clip(y / self.width, 0.0, 1.0)
        sin_phi, j = math.sin(self.phi), self._j()
        if self.geometry == PLANE:  # tan(mu) = tan(mu_w) y / b, sin(omega) = sin(mu) / sin(phi)
            mu = np.arctan(math.tan(self.wall_friction) * rho)
            omega = np.arcsin(np.clip(np.sin(mu) / sin_phi, 0.0, 1.0))
            psi = 0.5 * (omega + mu) if j > 0 else _HALF_PI - 0.5 * (omega - mu)
        else:  # ln r(psi) - ln r(psi_w) = ln(y / b), ln r monotone from the axis (-inf) to the wall
            with np.errstate(divide="ignore"):
                target = np.log(rho) + _log_radius(self.psi_wall, sin_phi, j)
            axis_side, wall_side = np.full_like(rho, self.psi_axis), np.full_like(rho, self.psi_wall)
            for _ in range(_BISECTIONS):
                mid = 0.5 * (axis_side + wall_side)
                short = _log_radius(mid, sin_phi, j) < target  # mid lies nearer the axis than y
                axis_side, wall_side = np.where(short, mid, axis_side), np.where(short, wall_side, mid)
            psi = 0.5 * (axis_side + wall_side)
        return np.where(rho == 0.0, self.psi_axis, np.where(rho == 1.0, self.psi_wall, psi))

    def p_psi(self, y):
        """``(p, psi)`` at the distances ``y`` in [0, width] from the axis (any ``x``): Pa, radians."""
        psi = self._psi(y)
        sin_phi, j = math.sin(self.phi), self._j()
        d = 1.0 + sin_phi * np.cos(2.0 * psi)
        if self.geometry == PLANE:
            n = np.full_like(psi, self.wall_normal_stress)
        else:
            inside = (psi != self.psi_axis)
            safe = np.where(inside, psi, 0.5 * (self.psi_axis + self.psi_wall))
            ln_n = np.where(inside, _log_n(safe, sin_phi, j), _log_n_axis(sin_phi, j))
            n = self.wall_normal_stress * np.exp(ln_n - _log_n(self.psi_wall, sin_phi, j))
            n = np.where(psi == self.psi_wall, self.wall_normal_stress, n)
        return _as_output(n / d), _as_output(psi)

    def p(self, y):
        """Mean pressure ``p`` (Pa, compression positive) at ``y`` in [0, width]."""
        return self.p_psi(y)[0]

    def psi(self, y):
        """``psi`` (radians) at ``y`` in [0, width]: from ``psi_axis`` to ``psi_wall``."""
        return self.p_psi(y)[1]

    def stress(self, y):
        """Stress components (Pa, tension positive) at ``y``: ``(sxx, syy, sxy)`` in the plane,
        ``(sxx, syy, sxy, s_hoop)`` in a cylinder (``syy`` radial, ``s_hoop`` Haar-von Karman)."""
        p, psi = self.p_psi(y)
        sxx, syy, sxy = (_as_output(c) for c in stress_from_p_psi(np.asarray(p), np.asarray(psi), self.phi))
        if self.geometry == PLANE:
            return sxx, syy, sxy
        return sxx, syy, sxy, _as_output(hoop_stress(p, self.phi, self.state))

    def profile(self, n=91):
        """``(y, p, psi)`` at ``n`` equally spaced points from the axis to the wall."""
        n = int(n)
        if n < 2:
            raise ParameterError("n", f"need at least 2 points, got {n}")
        y = np.linspace(0.0, self.width, n)
        y[-1] = self.width
        p, psi = self.p_psi(y)
        return y, p, psi

    def __repr__(self):
        return (
            f"DeepBinField(geometry={self.geometry!r}, state={self.state!r}, "
            f"phi={math.degrees(self.phi):.6g} deg, phi_w={math.degrees(self.phi_w):.6g} deg, "
            f"width={self.width:.6g} m, wall_normal_stress={self.wall_normal_stress:.10g} Pa, "
            f"axis_normal_stress={self.axis_normal_stress:.10g} Pa, "
            f"psi_wall={math.degrees(self.psi_wall):.10g} deg)"
        )


# ---- the closed forms of the cylinder ------------------------------------------------------------


def _log_radius(psi, sin_phi, j):
    """``ln r`` of the cylinder's field as a function of ``psi``, up to a constant (module docstring)."""
    s = sin_phi
    if j > 0:
        e = 3.0 * s - 1.0
        w = 1.0 - 0.75 / np.cos(psi) ** 2
        # ln(1 + e w) / e, its limit w at e = 0; 1 + e w > 0 inside the field (e w -> -1 at its limit)
        ell = w if e == 0.0 else np.log1p(np.maximum(e * w, -1.0 + 1e-16)) / e
        return np.log(np.tan(psi)) + (1.0 - 2.0 * e) / 3.0 * ell
    return ((1.0 + s) / (1.0 + 3.0 * s) * np.log(np.sin(psi)) + np.log(np.cos(psi))
            - (1.0 + 2.0 * s) / (1.0 + 3.0 * s) * np.log(1.0 + s + 2.0 * s * np.cos(2.0 * psi)))


def _log_n(psi, sin_phi, j):
    """``ln N = ln r - ln tan(mu)`` up to a constant, ``tan(mu) = S sin 2psi / (1 + S cos 2psi)``."""
    s = sin_phi
    tan_mu = s * np.sin(2.0 * psi) / (1.0 + s * np.cos(2.0 * psi))
    return _log_radius(psi, s, j) - np.log(tan_mu)


def _log_n_axis(sin_phi, j):
    """The limit of :func:`_log_n` on the axis (``psi -> 0`` passive, ``pi/2`` active)."""
    s = sin_phi
    if j > 0:
        e = 3.0 * s - 1.0
        ell = 0.25 if e == 0.0 else math.log1p(0.25 * e) / e
        return (1.0 - 2.0 * e) / 3.0 * ell + math.log((1.0 + s) / (2.0 * s))
    return -(1.0 + 2.0 * s) / (1.0 + 3.0 * s) * math.log(1.0 - s) + math.log((1.0 - s) / (2.0 * s))


# ---- the public constructors ------------------------------------------------------------------


def deep_bin_wall_friction_limit(phi, state, geometry="plane"):
    """The wall friction angle (radians) at which the depth-invariant field stops existing.

    The plane field and the active field of a cylinder exist for every wall (``phi_w >= phi`` is
    fully rough and gives the field of ``phi_w = phi``): the limit returned is ``phi``, reached
    and included.  The passive (discharge) field of a cylinder needs ``1 - S + 2 S cos 2psi > 0``
    up to the wall (``S = sin phi``): for ``phi <= 30`` degrees it holds up to the fully rough
    wall, included (``phi`` is returned); for ``phi > 30`` degrees the field exists only for
    ``phi_w < mu*``, ``tan^2(mu*) = (3S - 1)/(1 + S)``, ``mu* < phi`` (excluded).
    """
    phi = float(_check_phi(phi))
    state = normalise_state(state)
    geometry = _geometry(geometry)
    sin_phi = math.sin(phi)
    if geometry == PLANE or state != PASSIVE or sin_phi <= 0.5:
        return phi
    return math.atan(math.sqrt((3.0 * sin_phi - 1.0) / (1.0 + sin_phi)))


def deep_bin_field(phi, phi_w, width, unit_weight, state, geometry="plane"):
    """The exact depth-invariant stress field of a vertical bin (the module docstring derives it).

    Parameters
    ----------
    phi : float
        Angle of internal friction (radians), in (0, pi/2).
    phi_w : float
        Wall friction angle (radians), in (0, pi/2); ``phi_w >= phi`` is a fully rough wall,
        replaced by ``phi``.  ``phi_w = 0`` has no deep state (the wall pressure
        ``rho g b / tan(phi_w)`` is infinite).
    width : float
        Half-width ``b`` of a plane bin, or radius ``R`` of a cylinder (m), > 0.
    unit_weight : float
        ``rho g >= 0`` (N/m^3).
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.
    geometry : str
        ``plane`` (also ``wedge``) or ``axisymmetric`` (also ``cylinder``, ``cylindrical``).

    Returns
    -------
    DeepBinField

    Raises
    ------
    ParameterError
        For parameters outside their ranges (``phi_w`` outside (0, 90) degrees included).
    NoSolutionError
        For a passive cylinder whose wall friction reaches :func:`deep_bin_wall_friction_limit`.
    """
    state = normalise_state(state)
    geometry = _geometry(geometry)
    phi = float(_check_phi(phi))
    phi_w = float(phi_w)
    if not (np.isfinite(phi_w) and 0.0 < phi_w < _HALF_PI):
        raise ParameterError(
            "phi_w", f"wall friction must lie in (0, 90) degrees for a deep bin (phi_w = 0 carries no "
            f"weight: the wall pressure rho g b / tan(phi_w) is infinite), got {_deg_text(phi_w)}"
        )
    width = float(width)
    if not (np.isfinite(width) and width > 0.0):
        raise ParameterError("width", f"the half-width or radius must be finite and > 0 m, got {width!r}")
    unit_weight = float(_check_unit_weight(unit_weight))
    friction = float(effective_wall_friction(phi, phi_w))
    psi_axis, psi_wall, axis_ratio, margin = _deep_shape(phi, friction, state, geometry)
    area_per_perimeter = width if geometry == PLANE else 0.5 * width
    n_wall = unit_weight * area_per_perimeter / math.tan(friction)
    return DeepBinField(
        phi=phi, phi_w=phi_w, wall_friction=friction, width=width, unit_weight=unit_weight, state=state,
        geometry=geometry, wall_normal_stress=n_wall, axis_normal_stress=n_wall * axis_ratio,
        psi_axis=psi_axis, psi_wall=psi_wall, cauchy_margin=margin,
    )


def _geometry(geometry):
    try:
        return _GEOMETRIES[str(geometry).lower()]
    except KeyError:
        raise ParameterError(
            "geometry", f"unknown geometry {geometry!r}; use 'plane' or 'axisymmetric' (cylinder)"
        ) from None


@functools.lru_cache(maxsize=64)
def _deep_shape(phi, friction, state, geometry):
    """What the field's shape depends on: ``psi`` on the axis and the wall, ``N_axis / N_wall`` and
    the Cauchy margin of a horizontal cut."""
    sin_phi = math.sin(phi)
    j = 1.0 if state == PASSIVE else -1.0
    omega_w = _HALF_PI if friction >= phi else math.asin(min(1.0, math.sin(friction) / sin_phi))
    psi_axis = 0.0 if j > 0 else _HALF_PI
    psi_wall = 0.5 * (omega_w + friction) if j > 0 else _HALF_PI - 0.5 * (omega_w - friction)
    axis_ratio = 1.0
    if geometry == AXISYMMETRIC:
        limit = deep_bin_wall_friction_limit(phi, state, geometry)
        if j > 0 and sin_phi > 0.5 and friction >= limit:
            raise NoSolutionError(
                "phi_w", f"no depth-invariant discharge (passive) field in a cylinder with wall friction "
                f"{_deg_text(friction)} at phi = {_deg_text(phi)}: it needs phi_w < {_deg_text(limit)} "
                f"(tan^2 phi_w < (3 sin phi - 1) / (1 + sin phi)); the axis pressure falls to 0 at the limit"
            )
        axis_ratio = math.exp(_log_n_axis(sin_phi, j) - float(_log_n(psi_wall, sin_phi, j)))
    return psi_axis, psi_wall, axis_ratio, _cauchy_margin(psi_axis, psi_wall, phi)


def _cauchy_margin(psi_axis, psi_wall, phi):
    """Smallest angle between a horizontal line and the characteristics ``psi -+ eps`` over
    ``psi`` from ``psi_axis`` to ``psi_wall`` (monotone: the extremes are at the ends; a family
    that turns through the horizontal gives a negative margin)."""
    eps = 0.25 * math.pi + 0.5 * phi
    margins = []
    for offset in (-eps, eps):
        # the vertical component of the characteristic's direction, with its sign on the axis
        ends = np.cos(np.array([psi_axis, psi_wall]) + offset)
        sign = 1.0 if ends[0] > 0.0 else -1.0
        margins.append(float(np.min(np.arcsin(np.clip(sign * ends, -1.0, 1.0)))))
    return min(margins)
