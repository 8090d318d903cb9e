"""Boundary states: a straight wall with Coulomb friction (:class:`Wall`) and the symmetry axis.

A wall is *fully rough* when its friction angle is not below the material's, ``phi_w >= phi``
(:func:`is_fully_rough`, the one place that test is made): the material then shears inside itself
along the wall instead of slipping on it, ``phi_w`` is replaced by ``phi``, and the wall is a
characteristic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .states import PASSIVE, normalise_state
from .stress import nearest_mod_pi, traction


def is_fully_rough(phi, phi_w):
    """True when a wall of friction angle ``phi_w`` is fully rough for a material of ``phi``.

    ``phi_w >= phi`` (both in the same unit, degrees or radians).
    """
    return phi_w >= phi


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

        discharge (passive):  delta = s_t (pi - omega - phi_w)     (s1 close to the wall: high wall pressure)
        filling (active):     delta = s_t (omega - phi_w)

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
    """``psi`` on a vertical symmetry axis (``sxy = 0``): 0 in discharge (passive), pi/2 in filling (active)."""
    value = 0.0 if normalise_state(state) == PASSIVE else 0.5 * np.pi
    return float(nearest_mod_pi(value, psi_ref))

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


@dataclass(frozen=True)
class Wall:
    """A straight wall with Coulomb friction against a Coulomb material.

    Parameters
    ----------
    outward_normal : float
        Angle from x of the wall normal pointing out of the material (radians); not horizontal.
    phi, phi_w : float
        Internal and wall friction angles (radians).
    """

    outward_normal: float
    phi: float
    phi_w: float

    @property
    def rough(self):
        """True for a fully rough wall, ``phi_w >= phi`` (:func:`is_fully_rough`)."""
        return is_fully_rough(self.phi, self.phi_w)

    @property
    def friction(self):
        """The friction angle the material mobilises on the wall, ``min(phi_w, phi)``."""
        return effective_wall_friction(self.phi, self.phi_w)

    def psi(self, state, psi_ref=0.0):
        """``psi`` on the wall in ``state`` (discharge or filling), nearest ``psi_ref`` modulo pi (:func:`wall_psi`)."""
        return wall_psi(self.outward_normal, self.phi, self.phi_w, state, psi_ref)

    def tractions(self, p, psi):
        """``(sigma_n, tau)`` the wall carries from the state ``(p, psi)`` (:func:`wall_tractions`)."""
        return wall_tractions(p, psi, self.outward_normal, self.phi)
