"""Jenike's radial stress field of a converging wedge or cone, with its radial velocity field.

The field ``p = rho g r s(theta)``, ``psi = psi(theta)`` about the apex solves the equilibrium
ODE of :mod:`.ode` from the axis to the wall; :mod:`.shooting` finds ``s(0)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .. import progress
from ..errors import CharacteristicCurveError, ParameterError
from ..physics import PASSIVE, wall_psi
from ._common import _HALF_PI, _as_output, _check_phi, _check_unit_weight, _deg_text
from .cache import _SHOOTING, _corner_cache_key, _field_cache
from .ode import _Fold, _integrate_tau_to_fold, _integrate_theta, _rhs_theta, _velocity_factor
from .sampled import SampledSolution
from .shooting import _shoot

_GEOMETRIES = {"wedge": "wedge", "plane": "wedge", "conical": "conical", "cone": "conical"}


@dataclass(frozen=True, eq=False, repr=False)
class RadialField:
    """Jenike's radial stress field of a converging wedge or cone (passive, discharge state).

    ``p = rho g r s(theta)``, ``psi = psi(theta)`` in polar coordinates about the apex,
    ``x = r cos(theta)``, ``y = r sin(theta)``, ``theta`` from the upward axis, ``0 <= theta <=
    theta_w`` (the right wall ``y = x tan(theta_w)``).  Built by :func:`radial_field`; see
    :mod:`granflow.exact.ode` for the ODE system.  By symmetry, the methods taking Cartesian points also accept the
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


def radial_field(theta_w, phi, phi_w, geometry="wedge"):
    """Jenike's radial stress field of a converging wedge or cone in the discharge (passive) state.

    Solves the ODE system of :mod:`granflow.exact.ode` from the axis (``psi = 0``, ``s' = 0``) to the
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
    immutable.  A field of a wall that is not fully rough is also kept on disk between processes
    (:class:`granflow.exact.cache._FieldCache`), sampled (:mod:`.sampled`), and used once its samples
    are checked to solve the equation from the axis state to the wall condition."""
    key = _corner_cache_key("radial", theta_w, phi, phi_w, geometry)
    field = _stored_radial_field(theta_w, phi, phi_w, geometry, key)
    if field is None:
        progress.say(_SHOOTING.format(what="Jenike's radial field") if phi_w < phi else
                     "computing Jenike's radial field of the fully rough wall for these angles")
        field = _build(theta_w, phi, phi_w, geometry, _shoot(theta_w, phi, phi_w, geometry))
        if field._parameter == "theta":
            _field_cache.put(key, (field._t, field.psi_wall), field._solution.t, field._solution.y)
    return field


def _stored_radial_field(theta_w, phi, phi_w, geometry, key):
    """The radial field of the disk cache if its samples solve the radial equation (``theta``
    parameter) from the axis state ``(1, 0, 1)`` at ``theta = 0`` to ``theta_w``, where its ``psi``
    meets the wall condition to 1e-8 as a shot field does (:func:`_build`); else ``None``."""
    stored = _field_cache.get(key)
    if stored is None or len(stored[0]) != 2:
        return None
    (t, psi_wall), x, y = stored
    conical = geometry == "conical"
    sin_phi = math.sin(phi)
    try:
        samples = SampledSolution(x, y, _rhs_theta, (t, sin_phi, conical))
    except (ValueError, IndexError, ZeroDivisionError):
        return None
    psi_w = float(wall_psi(theta_w + _HALF_PI, phi, phi_w, PASSIVE, psi_ref=theta_w))
    start, end = samples.y[:, 0], samples.y[:, -1]
    if not (samples.t[0] == 0.0 and samples.t[-1] == theta_w and np.array_equal(start, [1.0, 0.0, 1.0])
            and abs(end[1] + theta_w - psi_w) <= 1e-8 and abs(end[1] + theta_w - psi_wall) <= 1e-14
            and samples.holds()):
        return None
    return _radial(theta_w, phi, phi_w, geometry, t, "theta", samples, float(end[0]), float(end[1]))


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
    if abs(delta_wall + theta_w - psi_w) > 1e-8:
        raise CharacteristicCurveError(
            f"radial field: shooting missed the wall condition by {delta_wall + theta_w - psi_w:.3g} rad",
            where="radial field",
        )
    if parameter == "theta":  # held as samples, as a field from the disk cache is
        sol = SampledSolution.of(sol, _rhs_theta, (t, sin_phi, conical))
    return _radial(theta_w, phi, phi_w, geometry, t, parameter, sol, s_hat_wall, delta_wall)


def _radial(theta_w, phi, phi_w, geometry, t, parameter, sol, s_hat_wall, delta_wall):
    s_wall = s_hat_wall / t
    # sigma_n on the wall plane (normal eta = theta_w + pi/2):
    # -(-p + q cos(2 psi - 2 eta)) = p (1 + S cos 2delta)
    ratio = s_wall * (1.0 + math.sin(phi) * math.cos(2.0 * delta_wall))
    return RadialField(
        theta_w=theta_w, phi=phi, phi_w=phi_w, geometry=geometry, s_axis=1.0 / t, s_wall=s_wall,
        psi_wall=delta_wall + theta_w, wall_stress_ratio=ratio, _solution=sol, _parameter=parameter, _t=t,
    )
