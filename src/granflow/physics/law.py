"""The Coulomb law: :class:`CoulombLaw`, the material the numerics march through.

The compatibility relations (eqs. 8-9) are written

    alpha:  dp + 2 p tan(phi) dpsi = S_alpha ds,   S_alpha = -(rho g / cos phi) sin(psi + eps)
    beta:   dp - 2 p tan(phi) dpsi = S_beta  ds,   S_beta  = +(rho g / cos phi) sin(psi - eps)

with ``ds`` the arc length along ``(cos chi, sin chi)``, ``chi`` the characteristic's direction
angle; axisymmetry adds the hoop terms of :mod:`granflow.physics.axisymmetric`.  The source terms
live in :class:`CoulombLaw` so that the numerics never hard-code them; the compiled kernels read
the law through :meth:`CoulombLaw.kernel_parameters`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .axisymmetric import hoop_source
from .states import AXISYMMETRIC, PASSIVE, PLANE, normalise_geometry, normalise_state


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
    and the hoop stress enter the numerics; the unit processes (:mod:`granflow.net._nodes`) call them with
    chord-midpoint ``x, y`` and chord-averaged ``p, psi``.  With ``G = rho g / cos(phi)``:

        S_alpha = -G sin(psi + eps) + p (hoop_alpha[0] sin psi + hoop_alpha[1] cos psi) / y
        S_beta  = +G sin(psi - eps) + p (hoop_beta[0]  sin psi + hoop_beta[1]  cos psi) / y

    with ``hoop_alpha = hoop_beta = (2 tan(phi) sin(eps), 0)`` (conical, discharge),
    ``hoop_alpha = (0, 2 tan(phi) cos(eps))``, ``hoop_beta = (0, -2 tan(phi) cos(eps))``
    (conical, filling) and no hoop term in a wedge (plane strain) (``docs/axisymmetric.md``).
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
        """The law as the compiled kernels read it (the kernels of :mod:`granflow.net`).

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
