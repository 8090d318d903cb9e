"""Stress of a cohesionless Coulomb material at yield, in the plane of the characteristics.

Conventions (the reference paper's eqs. 3 and 5-7): ``x`` vertical upward, ``y`` horizontal,
stresses tension positive, ``sxx = -p + q cos 2psi``, ``syy = -p - q cos 2psi``, ``sxy = q sin 2psi``
(eq. 3), ``q = p sin(phi)`` (eq. 5); ``psi`` the angle from x to the algebraically largest principal
stress ``s1``; ``eps = pi/4 + phi/2``, the alpha characteristic along ``psi - eps`` (eq. 6), the beta
characteristic along ``psi + eps`` (eq. 7).  Everything here is vectorised (NumPy broadcasting).
"""

from __future__ import annotations

import numpy as np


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

def nearest_mod_pi(psi, psi_ref):
    """The representative of ``psi`` modulo pi nearest to ``psi_ref``."""
    return psi - np.pi * np.round((psi - psi_ref) / np.pi)
