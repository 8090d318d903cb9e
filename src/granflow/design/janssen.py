"""Janssen's bin pressures with the lateral pressure ratio of a yielding wall.

* :func:`wall_yield_ratio` -- the ratio ``K_w = sigma_h / sigma_v`` of a wall element at
  Coulomb yield with full wall friction (active, and its passive counterpart);
* :func:`janssen_wall_stress` -- Janssen's wall stresses of a plane or circular bin with that
  ratio and a surcharge on the flat top (:class:`JanssenPressure`);
* :func:`janssen_asymptote` -- the wall normal stress at depth, ``gamma R / mu``.

This is the slice-equilibrium curve to set beside the method of characteristics in a bin: both
assume the material at yield against a wall that mobilises its full friction.  Angles are in
**degrees**, ``z`` is measured down from the flat top, lengths in m, pressures in Pa,
compression positive.

The ratio of a yielding wall element
------------------------------------
Take the stresses of a material element touching a vertical wall at Coulomb yield (no cohesion,
angle of internal friction ``phi``): its Mohr circle has the centre ``p`` and the radius
``p sin(phi)``.  The vertical facet (the wall) and the horizontal facet are perpendicular, so
their points lie at the two ends of a diameter, at ``2 a`` from the ``sigma`` axis:

    sigma_h = p (1 - sin(phi) cos(2a)),   sigma_v = p (1 + sin(phi) cos(2a)),
    tau = p sin(phi) sin(2a)   (on both facets).

Full wall friction, ``tau = mu sigma_h`` with ``mu = tan(phi_w)``, gives for
``u = sin(phi) cos(2a)`` (squaring ``sin(phi) sin(2a) = mu (1 - u)``)

    (1 + mu^2) u^2 - 2 mu^2 u + mu^2 - sin^2(phi) = 0,
    u = (mu^2 +- r) / (1 + mu^2),   r = sqrt(sin^2(phi) - mu^2 cos^2(phi)),

real for ``phi_w <= phi``.  ``K = sigma_h / sigma_v = (1 - u) / (1 + u)`` becomes, with
``1 + mu^2`` cancelled,

    K_w = [1 + sin^2(phi) -+ 2 r] / (4 mu^2 + cos^2(phi)).

``tau - mu sigma_h`` is largest at ``2a = 90 deg - phi_w``; the root below it (upper sign) puts
the wall's facet near the minor principal stress, the major one near the vertical: the active
state of a bin's wall.  The root above it (lower sign) turns the major principal stress toward
the horizontal: the passive state.  In angles, with ``Delta = asin(sin(phi_w) / sin(phi))``,
the active root is ``2a = Delta - phi_w`` and the passive one ``2a = 180 deg - (Delta + phi_w)``;
the passive ratio is EN 1991-4's hopper ratio ``F_e`` at a vertical wall (``beta = 0``, the
same ``e = phi_w + Delta``).  For a smooth wall they are Rankine's
``(1 -+ sin(phi)) / (1 +- sin(phi))``; at ``phi_w = phi`` they meet; the passive one exceeds 1
only for ``Delta + phi_w < 90 deg``.

The ``sigma_v`` of this ratio is the vertical normal stress of the wall element, not the mean
``p_v`` over the section that Janssen's equilibrium carries: using ``K_w`` with the mean is the
approximation of the slice method (the two differ by the distribution of ``sigma_v`` across the
section, Walker's distribution factor).  The ratio is the one given by Walker (1966,
*Chem. Eng. Sci.* 21) and by Nedderman, *Statics and Kinematics of Granular Materials* (1992),
in the method of differential slices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .slices import hydraulic_radius, janssen_vertical_pressure

STATES = ("active", "passive")


@dataclass(frozen=True)
class JanssenPressure:
    """Janssen's stresses of a bin at depths ``z`` below the flat top (arrays of the shape of ``z``).

    Attributes
    ----------
    z : ndarray
        Depth below the flat top, m.
    p_v : ndarray
        Mean vertical stress on the horizontal section, Pa.
    p_n : ndarray
        Normal stress on the wall, ``K p_v``, Pa.
    p_t : ndarray
        Frictional traction on the wall, ``mu p_n``, Pa.
    K : float
        The ratio ``p_n / p_v``.
    z0 : float
        Janssen's depth ``R / (K mu)``, m (``inf`` for a smooth wall).
    """

    z: np.ndarray
    p_v: np.ndarray
    p_n: np.ndarray
    p_t: np.ndarray
    K: float
    z0: float


def _check_friction(phi, phi_w):
    from ..problem import _check_range

    _check_range("phi", phi, 0.0, 90.0)
    _check_range("phi_w", phi_w, 0.0, phi, low_open=False, high_open=False)


def wall_yield_ratio(phi, phi_w, state="active"):
    """``K_w = [1 + sin^2(phi) -+ 2 sqrt(sin^2(phi) - mu^2 cos^2(phi))] / (4 mu^2 + cos^2(phi))``.

    The ratio ``sigma_h / sigma_v`` of a material element at Coulomb yield against a vertical
    wall with full friction ``mu = tan(phi_w)``, ``sigma_v`` the element's own vertical normal
    stress (derived in the module docstring).  ``state="active"`` (``-``): the major principal
    stress near the vertical; ``"passive"`` (``+``, the other root): turned toward the horizontal.

    Parameters
    ----------
    phi : float
        Angle of internal friction, deg, in (0, 90).
    phi_w : float
        Wall friction angle, deg, in [0, phi].
    state : {"active", "passive"}
    """
    _check_friction(phi, phi_w)
    if state not in STATES:
        raise ParameterError("state", f"must be one of {list(STATES)}, got {state!r}")
    sin2 = math.sin(math.radians(phi)) ** 2
    cos2 = 1.0 - sin2
    mu2 = math.tan(math.radians(phi_w)) ** 2
    root = math.sqrt(max(sin2 - mu2 * cos2, 0.0))
    sign = -1.0 if state == "active" else 1.0
    return (1.0 + sin2 + sign * 2.0 * root) / (4.0 * mu2 + cos2)


def janssen_asymptote(half_width, phi_w, unit_weight, shape="wedge"):
    """The wall normal stress at depth, ``gamma R / mu``, Pa: ``rho g b / tan(phi_w)`` (plane
    bin), ``rho g D / (4 tan(phi_w))`` (circular, ``D = 2 b``); ``inf`` for a smooth wall.

    Exact by global balance: deep down the wall friction carries each slice's weight,
    ``mu p_n U = gamma A``, whatever ``K`` and the surcharge are.
    """
    R = hydraulic_radius(half_width, shape)
    mu = math.tan(math.radians(phi_w))
    return math.inf if mu == 0.0 else unit_weight * R / mu


def janssen_wall_stress(z, *, half_width, phi, phi_w, unit_weight, surcharge=0.0, shape="wedge",
                        state="active"):
    """Janssen's wall stresses of a bin with the ratio of a yielding wall, :func:`wall_yield_ratio`.

    With ``R = A / U`` (``b`` plane, ``b / 2`` circular), ``mu = tan(phi_w)``, ``K = K_w``:

    * ``p_n(z) = (gamma R / mu) (1 - exp(-K mu z / R)) + q0 K exp(-K mu z / R)``;
    * ``p_v = p_n / K``, ``p_t = mu p_n``.

    The slice equilibrium ``dp_v/dz = gamma - K mu p_v / R`` with ``p_v(0) = q0``
    (:func:`~granflow.design.slices.janssen_vertical_pressure`).  Near the top ``p_n`` is
    ``K (q0 + gamma z)``, deep down ``gamma R / mu`` (:func:`janssen_asymptote`).

    Parameters
    ----------
    z : array_like
        Depths below the flat top, m, ``>= 0``.
    half_width : float
        ``b``: the half-width of a plane bin (``shape="wedge"``), the radius of a circular one
        (``shape="cone"``), m.
    phi, phi_w : float
        Internal and wall friction angles, deg, ``0 <= phi_w <= phi < 90``.
    unit_weight : float
        ``gamma = rho g``, N/m3.
    surcharge : float
        ``q0``, the vertical pressure on the flat top, Pa.
    shape : {"wedge", "cone"}
        The hopper below: a plane bin above a wedge, a circular one above a cone.
    state : {"active", "passive"}
        Which root of :func:`wall_yield_ratio`.

    Returns
    -------
    JanssenPressure
    """
    K = wall_yield_ratio(phi, phi_w, state)
    R = hydraulic_radius(half_width, shape)
    mu = math.tan(math.radians(phi_w))
    z = np.asarray(z, dtype=float)
    p_v = janssen_vertical_pressure(z, hydraulic_radius=R, K=K, mu=mu, unit_weight=unit_weight,
                                    surcharge=surcharge)
    p_n = K * p_v
    z0 = math.inf if mu == 0.0 else R / (K * mu)
    return JanssenPressure(z=z, p_v=p_v, p_n=p_n, p_t=mu * p_n, K=K, z0=z0)
