"""The self-similar stress field at the top corner of a hopper with a free surface.

:class:`CornerField` is the field ``p = rho g r s(theta)``, ``psi = psi(theta)`` about the corner
between the wall and the line that joins it to the Rankine state of the top region; this module
holds the field, its ODE (that of :mod:`.ode`, in the plane, ``t = 1``) and the jump conditions
(15)-(16) with the top state.  :mod:`.corner` shoots the field, :mod:`.rough_corner` holds the
fields of a fully rough wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._common import brentq
from .ode import _FOLD_TOL, _numerators


@dataclass(frozen=True)
class CornerField:
    """The self-similar stress field next to the top corner of a hopper with a free surface.

    With no surcharge the Rankine state of the top region, ``p = rho g (H - x)/(1 -+ sin phi)``,
    is proportional to the distance ``r`` from the corner, and so is everything the wall
    region below the first discontinuity depends on: that region is exactly
    ``p = rho g r s(theta)``, ``psi = psi(theta)`` in polar coordinates ``(r, theta)`` about the
    corner (``theta`` from the upward vertical), and the discontinuity is the straight ray
    ``theta = theta_line`` (the field has no length scale).  ``s`` and ``delta = psi - theta`` obey
    the same equilibrium ODE as the Jenike radial field (:func:`radial_field`), integrated here
    from the wall ray ``theta = pi + theta_w`` (``psi = psi_wall``, ``s = s_wall``) to the line,
    where the two jump conditions (15)-(16) with the Rankine state fix ``s_wall`` and
    ``theta_line``.

    Attributes
    ----------
    theta_wall, theta_line : float
        Polar angles (about the corner) of the wall below the corner and of the line.
    s_wall : float
        ``p / (rho g r)`` on the wall.
    """

    phi: float
    psi_wall: float
    psi_top: float
    top_factor: float
    theta_wall: float
    theta_line: float
    s_wall: float
    solution: object = field(repr=False, compare=False)

    def s_psi(self, theta):
        theta = np.asarray(theta, dtype=float)
        lo, hi = sorted((self.theta_wall, self.theta_line))
        if np.any(theta < lo - 1e-9) or np.any(theta > hi + 1e-9):
            raise ValueError("theta outside the corner region")
        y = self.solution.sol(np.clip(theta, lo, hi))
        return y[0], y[1] + theta

    def p_psi_at(self, x, y, corner, unit_weight):
        """``(p, psi)`` at points ``(x, y)`` of the wall region next to ``corner``."""
        dx, dy = np.asarray(x, dtype=float) - corner[0], np.asarray(y, dtype=float) - corner[1]
        r = np.hypot(dx, dy)
        theta = np.arctan2(dy, dx)
        theta = theta + 2.0 * np.pi * np.round((self.theta_wall - theta) / (2.0 * np.pi))
        s, psi = self.s_psi(theta)
        return unit_weight * r * s, psi

    def top_s(self, theta):
        """``p / (rho g r)`` of the Rankine top region on the ray ``theta``."""
        return -np.cos(theta) / self.top_factor


def _corner_rhs(theta, y, sin_phi):
    s, delta = y
    Ns, Nd, det = _numerators(theta, s, delta, 1.0, sin_phi, False)
    return [Ns / det, Nd / det]


def _corner_fold(theta, y, sin_phi_):
    """Event of the corner ODE: the ray has become (numerically) a characteristic, ``S + cos 2delta = 0``."""
    return sin_phi_ + math.cos(2.0 * y[1]) - _FOLD_TOL


_corner_fold.terminal = True


def _corner_jumps(theta, s, psi, sin_phi, top_factor, psi_top):
    """Normal and shear traction jumps (over ``rho g r``) between the top state and the corner
    field ``(s, psi)`` across the ray ``theta`` about the corner (eqs. 12-16 with ``eta = theta + pi/2``)."""
    eta = theta + 0.5 * math.pi
    s_top = -np.cos(theta) / top_factor
    r1 = s_top * (-1.0 + sin_phi * np.cos(2 * psi_top - 2 * eta)) - s * (-1.0 + sin_phi * np.cos(2 * psi - 2 * eta))
    r2 = s_top * np.sin(2 * psi_top - 2 * eta) - s * np.sin(2 * psi - 2 * eta)
    return r1, r2


def _corner_line(sol, theta, theta_line0, sin_phi, top_factor, psi_top):
    """The ray of a corner-field solution ``sol`` (dense ``s, delta``) where the shear jump with
    the top state vanishes, of those bracketed on the grid ``theta`` the nearest ``theta_line0``:
    ``(theta_line, normal jump there)``, or ``None`` if the shear jump keeps its sign."""
    def shear(t):
        sv, dv = sol.sol(t)
        return _corner_jumps(t, sv, dv + t, sin_phi, top_factor, psi_top)[1]

    s, delta = sol.sol(theta)
    r2 = _corner_jumps(theta, s, delta + theta, sin_phi, top_factor, psi_top)[1]
    change = np.flatnonzero(np.sign(r2[:-1]) * np.sign(r2[1:]) < 0)
    if change.size == 0:
        return None
    k = change[np.argmin(np.abs(theta[change] - theta_line0))]
    t_star = brentq(shear, theta[k], theta[k + 1], xtol=1e-15)
    sv, dv = sol.sol(t_star)
    return t_star, float(_corner_jumps(t_star, sv, dv + t_star, sin_phi, top_factor, psi_top)[0])
