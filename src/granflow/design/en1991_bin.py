"""EN 1991-4 pressures on the vertical wall of a silo's bin, and on the whole wall of a silo.

* :func:`en1991_bin_pressure` -- filling and discharge pressures of the bin (:class:`BinPressure`);
* :func:`en1991_lateral_pressure_ratio` -- the code's ``K = 1.1 (1 - sin(phi))``;
* :func:`en1991_discharge_factors` -- the discharge factors ``C_h``, ``C_w`` by slenderness;
* :func:`en1991_transition_ratio` -- the jump of the wall's normal pressure at the transition,
  ``C_b F_e / (C_h K)``;
* :func:`en1991_silo_wall_pressure` -- the bin, then the hopper from the transition, along the
  wall (:class:`SiloWallPressure`).

As commonly implemented (Eurocode 1, part 4, EN 1991-4:2006), for a plane bin of half-width
``b`` above a wedge hopper or a circular one of radius ``b`` above a cone, symmetric filling
and discharge, a flat top (the equivalent surface), no patch loads and no eccentricity:

* filling (5.2.1.1): ``p_hf(z) = gamma K z0 (1 - exp(-z/z0))``, ``p_wf = mu p_hf``,
  ``p_vf = p_hf / K``, ``z0 = (A/U) / (K mu)``, ``A/U = b`` (plane), ``D/4 = b/2``
  (circular), ``mu = tan(phi_w)``, ``z`` down from the flat top; with a surcharge ``q0`` on the
  top, ``p_vf`` gains Janssen's ``q0 exp(-z/z0)`` (not a term of the code, which has none;
  :func:`granflow.design.slices.janssen_vertical_pressure`);
* discharge (5.2.2.2, 5.3.2.2): ``p_he = C_h p_hf``, ``p_we = C_w p_wf``
  (:func:`en1991_discharge_factors`);
* the hopper (6.1.2, 6.3.2): ``p_vft = C_b p_vf(h_c)`` and ``p_ne = F_e p_v``
  (:func:`granflow.design.en1991.en1991_hopper_discharge_pressure`).

The code's filling pressures of squat and intermediate silos (5.3.1.1, ``h_c/d_c < 2``) replace
Janssen's ``1 - exp(-z/z0)`` by a modified Reimbert form with the angle of repose; that form is
not implemented here: the filling pressures below are Janssen's for every slenderness.  Angles
are in **degrees**, lengths in m, pressures in Pa, compression positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .en1991 import en1991_discharge_ratio, en1991_hopper_discharge_pressure
from .slices import hydraulic_radius, janssen_vertical_pressure

#: ``C_h`` and ``C_w`` of a slender silo (``h_c / d_c >= 2``), EN 1991-4 5.2.2.2.
SLENDER_C_H = 1.15
SLENDER_C_W = 1.10


@dataclass(frozen=True)
class BinPressure:
    """EN 1991-4 pressures on a bin's vertical wall at depths ``z`` below the flat top (arrays of
    the shape of ``z``; floats for the factors).

    Attributes
    ----------
    z : ndarray
        Depth below the flat top, m.
    p_vf : ndarray
        Filling vertical pressure, mean over the section, Pa.
    p_hf, p_wf : ndarray
        Filling normal pressure on the wall ``K p_vf`` and wall friction ``mu p_hf``, Pa.
    p_he, p_we : ndarray
        Discharge normal pressure ``C_h p_hf`` and wall friction ``C_w p_wf``, Pa.
    K, mu, z0 : float
        The lateral pressure ratio, ``tan(phi_w)`` and Janssen's depth ``(A/U) / (K mu)``, m.
    C_h, C_w : float
        The discharge factors.
    slenderness : float
        ``h_c / d_c``, ``d_c = 2 b`` (the width of a plane bin, the diameter of a circular one).
    """

    z: np.ndarray
    p_vf: np.ndarray
    p_hf: np.ndarray
    p_wf: np.ndarray
    p_he: np.ndarray
    p_we: np.ndarray
    K: float
    mu: float
    z0: float
    C_h: float
    C_w: float
    slenderness: float


@dataclass(frozen=True)
class SiloWallPressure:
    """EN 1991-4 discharge pressures along the whole wall of a silo, from the top of the bin down
    to ``x_bottom`` (arrays of one length; the transition appears twice, as the bin's last point
    and the hopper's first, with one ``s`` and ``x`` and the two pressures either side).

    Attributes
    ----------
    s : ndarray
        Wall arc length from the top of the bin, m.
    x : ndarray
        Height above the hopper's apex, m (``x_top = H + h_c`` at the top).
    p_n : ndarray
        Normal pressure on the wall, Pa: ``p_he`` in the bin, ``F_e p_v`` in the hopper.
    p_t : ndarray
        Wall friction, Pa: ``p_we`` in the bin, ``mu p_n`` in the hopper.
    p_v : ndarray
        Mean vertical pressure, Pa: ``p_vf`` in the bin (the code gives no discharge value), the
        hopper's ``p_v`` below the transition.
    in_bin : ndarray of bool
        True on the bin's points.
    x_transition, x_top : float
        ``H = b cot(theta_w)`` and ``H + h_c``, m.
    K, C_h, C_w, C_b, F, exponent : float
        The bin's ratio and discharge factors, the bottom load magnifier, the hopper's ``F_e``
        and ``n``.
    transition_ratio : float
        ``C_b F_e / (C_h K)``: ``p_n`` just below the transition over ``p_n`` just above.
    """

    s: np.ndarray
    x: np.ndarray
    p_n: np.ndarray
    p_t: np.ndarray
    p_v: np.ndarray
    in_bin: np.ndarray
    x_transition: float
    x_top: float
    K: float
    C_h: float
    C_w: float
    C_b: float
    F: float
    exponent: float
    transition_ratio: float


def en1991_lateral_pressure_ratio(phi):
    """The code's lateral pressure ratio from the angle of internal friction,
    ``K = 1.1 (1 - sin(phi))``: ``1.1`` times Jaky's ``K_0 = 1 - sin(phi)``, the estimate
    EN 1991-4 (annex C) allows when ``K`` is not measured."""
    from ..problem import _check_range

    _check_range("phi", phi, 0.0, 90.0)
    return 1.1 * (1.0 - math.sin(math.radians(phi)))


def en1991_discharge_factors(slenderness):
    """``(C_h, C_w)`` of symmetric discharge by the slenderness ``h_c / d_c``, as commonly given.

    * slender silos, ``h_c / d_c >= 2`` (5.2.2.2): ``C_h = 1.15``, ``C_w = 1.10``;
    * intermediate silos, ``1 < h_c / d_c < 2`` (5.3.2.2): ``C_h = 1 + 0.15 C_S``,
      ``C_w = 1 + 0.1 C_S``, ``C_S = h_c / d_c - 1`` (the slenderness adjustment factor);
    * squat silos, ``h_c / d_c <= 1``: ``C_S = 0``, ``C_h = C_w = 1`` (discharge as filling).

    Both are continuous in the slenderness.  The code's patch loads and its enlarged factors of
    the lowest action assessment class (eccentric discharge folded into ``C_h``) are not included.
    """
    if not (isinstance(slenderness, (int, float)) and slenderness > 0.0):
        raise ParameterError("slenderness", f"h_c / d_c must be > 0, got {slenderness!r}")
    c_s = min(max(slenderness - 1.0, 0.0), 1.0)
    return 1.0 + (SLENDER_C_H - 1.0) * c_s, 1.0 + (SLENDER_C_W - 1.0) * c_s


def _ratio(phi, K):
    """``K`` if given (checked), else :func:`en1991_lateral_pressure_ratio` of ``phi``."""
    if K is None:
        return en1991_lateral_pressure_ratio(phi)
    if not (isinstance(K, (int, float)) and 0.0 < K < math.inf):
        raise ParameterError("K", f"the lateral pressure ratio must be finite and > 0, got {K!r}")
    return float(K)


def en1991_bin_pressure(z, *, bin_height, half_width, phi, phi_w, unit_weight, surcharge=0.0, shape="wedge",
                        K=None):
    """EN 1991-4 filling and discharge pressures on the vertical wall of a bin (module docstring).

    ``p_hf = gamma K z0 (1 - exp(-z/z0)) + q0 K exp(-z/z0)``, ``p_vf = p_hf / K``,
    ``p_wf = mu p_hf``, ``p_he = C_h p_hf``, ``p_we = C_w p_wf``, ``z0 = (A/U) / (K mu)``.

    Parameters
    ----------
    z : array_like
        Depths below the flat top, m, in ``[0, bin_height]``.
    bin_height : float
        ``h_c``, from the transition to the flat top, m, in (0, 1000].
    half_width : float
        ``b``: the half-width of a plane bin (``shape="wedge"``), the radius of a circular one
        (``shape="cone"``), m.
    phi : float
        Angle of internal friction, deg, in (0, 90).
    phi_w : float
        Wall friction angle of the bin's wall, deg, in [0, 90).
    unit_weight : float
        ``gamma``, N/m3.
    surcharge : float
        ``q0`` on the flat top, Pa (0: the code's formulas).
    shape : {"wedge", "cone"}
        The hopper below: a plane bin above a wedge, a circular one above a cone.
    K : float, optional
        The lateral pressure ratio; by default :func:`en1991_lateral_pressure_ratio` of ``phi``.

    Returns
    -------
    BinPressure
    """
    from ..problem import MAX_WIDTH, _check_range

    _check_range("bin_height", bin_height, 0.0, MAX_WIDTH, unit="m", high_open=False)
    _check_range("phi_w", phi_w, 0.0, 90.0, low_open=False)
    K = _ratio(phi, K)
    R = hydraulic_radius(half_width, shape)
    z = np.asarray(z, dtype=float)
    if np.any(z > bin_height * (1.0 + 1e-12)):
        raise ParameterError("z", f"must lie in the bin, [0, {bin_height:g}] m below the flat top")
    mu = math.tan(math.radians(phi_w))
    p_vf = janssen_vertical_pressure(z, hydraulic_radius=R, K=K, mu=mu, unit_weight=unit_weight,
                                     surcharge=surcharge)
    slenderness = bin_height / (2.0 * half_width)
    C_h, C_w = en1991_discharge_factors(slenderness)
    p_hf = K * p_vf
    return BinPressure(z=z, p_vf=p_vf, p_hf=p_hf, p_wf=mu * p_hf, p_he=C_h * p_hf, p_we=C_w * mu * p_hf, K=K,
                       mu=mu, z0=math.inf if mu == 0.0 else R / (K * mu), C_h=C_h, C_w=C_w,
                       slenderness=slenderness)


def en1991_transition_ratio(theta_w, phi, phi_w, *, slenderness=math.inf, C_b=1.0, K=None):
    """``C_b F_e / (C_h K)``: the hopper's normal pressure just below the transition over the
    bin's just above, in discharge.

    Below: ``p_ne = F_e p_vft = F_e C_b p_vf(h_c)`` (6.1.2, 6.3.2); above:
    ``p_he = C_h p_hf(h_c) = C_h K p_vf(h_c)`` (5.2.2.2).  ``p_vf(h_c)`` cancels: the ratio
    depends neither on the depth, the surcharge and the size of the silo nor on its shape
    (``F_e``, ``K`` and ``C_h`` are the same for a wedge and a cone).  ``F_e`` is
    :func:`~granflow.design.en1991.en1991_discharge_ratio` with the hopper's ``phi_w``, ``C_h``
    :func:`en1991_discharge_factors` of ``slenderness`` (slender by default), ``K``
    :func:`en1991_lateral_pressure_ratio` unless given.
    """
    F = en1991_discharge_ratio(theta_w, phi, phi_w)
    if not (math.isfinite(C_b) and C_b > 0.0):
        raise ParameterError("C_b", f"the bottom load magnifier must be finite and > 0, got {C_b!r}")
    K = _ratio(phi, K)
    C_h, _ = en1991_discharge_factors(slenderness)
    return C_b * F / (C_h * K)


def en1991_silo_wall_pressure(*, bin_height, half_width, theta_w, phi, phi_w, unit_weight, surcharge=0.0,
                              shape="wedge", C_b=1.0, K=None, x_bottom=0.0, points=101):
    """EN 1991-4 discharge pressures along the whole wall of a silo: the bin, then the hopper.

    The bin (:func:`en1991_bin_pressure`) from its flat top down to the transition,
    ``p_n = p_he``; the hopper (:func:`~granflow.design.en1991.en1991_hopper_discharge_pressure`)
    from the transition, ``x = H = b cot(theta_w)``, down to ``x_bottom``, with
    ``p_vft = C_b p_vf(h_c)``.  One wall friction angle for both parts.  Along the wall the arc
    length is ``s = z`` in the bin and ``s = h_c + (H - x) / cos(theta_w)`` in the hopper.  For
    ``C_b = 1`` the vertical pressure is continuous at the transition; the normal pressure jumps
    by :func:`en1991_transition_ratio`.

    Parameters
    ----------
    bin_height, half_width, phi, phi_w, unit_weight, surcharge, shape, K
        As for :func:`en1991_bin_pressure`.
    theta_w : float
        The hopper's half-angle from the vertical, deg, in (0, 90).
    C_b : float
        The bottom load magnifier, ``> 0``.
    x_bottom : float
        The lowest height sampled (the outlet's height above the apex), m, in ``[0, H)``.
    points : int
        Points on each part, ``>= 2`` (both ends included).

    Returns
    -------
    SiloWallPressure
    """
    from ..problem import _check_range

    F = en1991_discharge_ratio(theta_w, phi, phi_w)  # checks the angles before any length
    H = half_width / math.tan(math.radians(theta_w))
    _check_range("x_bottom", x_bottom, 0.0, H, unit="m", low_open=False)
    if not (isinstance(points, (int, np.integer)) and points >= 2):
        raise ParameterError("points", f"must be an integer >= 2, got {points!r}")
    binp = en1991_bin_pressure(np.linspace(0.0, bin_height, points), bin_height=bin_height, half_width=half_width,
                               phi=phi, phi_w=phi_w, unit_weight=unit_weight, surcharge=surcharge, shape=shape, K=K)
    x_hopper = np.linspace(H, x_bottom, points)
    hop = en1991_hopper_discharge_pressure(x_hopper, x_top=H, theta_w=theta_w, phi=phi, phi_w=phi_w,
                                           unit_weight=unit_weight, shape=shape,
                                           bin_vertical_pressure=float(binp.p_vf[-1]), C_b=C_b)
    s_hopper = bin_height + (H - x_hopper) / math.cos(math.radians(theta_w))
    return SiloWallPressure(
        s=np.concatenate([binp.z, s_hopper]), x=np.concatenate([H + (bin_height - binp.z), x_hopper]),
        p_n=np.concatenate([binp.p_he, hop.p_n]), p_t=np.concatenate([binp.p_we, hop.p_t]),
        p_v=np.concatenate([binp.p_vf, hop.p_v]), in_bin=np.arange(2 * points) < points, x_transition=H,
        x_top=H + bin_height, K=binp.K, C_h=binp.C_h, C_w=binp.C_w, C_b=float(C_b), F=F, exponent=hop.exponent,
        transition_ratio=C_b * F / (binp.C_h * binp.K))
