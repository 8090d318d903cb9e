"""EN 1991-4 hopper discharge pressures, to set beside the method of characteristics.

* :func:`en1991_hopper_discharge_pressure` -- the EN 1991-4 discharge pressure on the wall of a
  steep hopper, as commonly implemented (Eurocode 1, part 4, section 6.3: the hopper pressure
  ratio ``F_e`` (:func:`en1991_discharge_ratio`), the exponent ``n`` (:func:`en1991_exponent`)
  and the vertical pressure ``p_v`` of :func:`granflow.design.slices.slice_vertical_pressure`).

Angles are in **degrees** (as in :func:`granflow.solve_hopper` and the command line); ``x`` is
measured upward from the apex, lengths in m, pressures in Pa, compression positive.  EN 1991-4's
exponent and the one slice equilibrium gives are compared in :mod:`granflow.design.slices`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .slices import _check_shape, slice_vertical_pressure


@dataclass(frozen=True)
class HopperPressure:
    """Wall pressures of a hopper at heights ``x`` above the apex (arrays of the shape of ``x``).

    Attributes
    ----------
    x : ndarray
        Height above the apex, m.
    p_v : ndarray
        Mean vertical pressure on the horizontal section, Pa.
    p_n : ndarray
        Normal pressure on the wall, ``F p_v``, Pa (compression positive).
    p_t : ndarray
        Frictional traction on the wall, ``mu p_n``, Pa.
    F : float
        Hopper pressure ratio ``p_n / p_v``.
    exponent : float
        The exponent of ``(x/h)`` in ``p_v``.
    """

    x: np.ndarray
    p_v: np.ndarray
    p_n: np.ndarray
    p_t: np.ndarray
    F: float
    exponent: float


def _check_angles(theta_w, phi, phi_w):
    if not 0.0 < phi < 90.0:
        raise ParameterError("phi", f"must be in (0, 90) degrees, got {phi!r}")
    if not 0.0 < theta_w < 90.0:
        raise ParameterError("theta_w", f"must be in (0, 90) degrees, got {theta_w!r}")
    if not 0.0 <= phi_w < phi:
        raise ParameterError("phi_w", f"must be in [0, phi) = [0, {phi:g}) degrees for the EN 1991-4 "
                             f"discharge ratio, got {phi_w!r}")


def en1991_discharge_ratio(theta_w, phi, phi_w):
    """EN 1991-4 hopper discharge pressure ratio ``F_e = p_n / p_v``.

    ``F_e = (1 + sin(phi) cos(e)) / (1 - sin(phi) cos(2 beta + e))`` with
    ``e = phi_w + asin(sin(phi_w) / sin(phi))`` and ``beta = theta_w`` (all in degrees here).

    Parameters
    ----------
    theta_w : float
        Hopper half-angle from the vertical ``beta``, deg, in (0, 90).
    phi : float
        Angle of internal friction ``phi_i``, deg, in (0, 90).
    phi_w : float
        Wall friction angle, deg, in [0, phi).
    """
    _check_angles(theta_w, phi, phi_w)
    beta, sin_phi, phi_w_rad = math.radians(theta_w), math.sin(math.radians(phi)), math.radians(phi_w)
    e = phi_w_rad + math.asin(math.sin(phi_w_rad) / sin_phi)
    return (1.0 + sin_phi * math.cos(e)) / (1.0 - sin_phi * math.cos(2.0 * beta + e))


def en1991_exponent(theta_w, phi, phi_w, shape="wedge"):
    """EN 1991-4 exponent ``n = S (F_e mu cot(beta) + F_e) - 2`` (``S = 1`` wedge, 2 cone)."""
    S = _check_shape(shape)
    F = en1991_discharge_ratio(theta_w, phi, phi_w)
    mu_cot = math.tan(math.radians(phi_w)) / math.tan(math.radians(theta_w))
    return S * (F * mu_cot + F) - 2.0


def _top_pressure(surcharge, bin_vertical_pressure, C_b):
    """``p_vft = C_b p_vf``: ``p_vf`` the bin's at the transition, or the surcharge without a bin."""
    if not (math.isfinite(C_b) and C_b > 0.0):
        raise ParameterError("C_b", f"the bottom load magnifier must be finite and > 0, got {C_b!r}")
    if bin_vertical_pressure is None:
        return C_b * surcharge
    if surcharge != 0.0:
        raise ParameterError("surcharge", "must be 0 with bin_vertical_pressure: the bin's p_vf carries the "
                             "surcharge on its top")
    if not (math.isfinite(bin_vertical_pressure) and bin_vertical_pressure >= 0.0):
        raise ParameterError("bin_vertical_pressure", f"must be finite and >= 0 Pa, got {bin_vertical_pressure!r}")
    return C_b * bin_vertical_pressure


def en1991_hopper_discharge_pressure(x, *, x_top, theta_w, phi, phi_w, unit_weight, surcharge=0.0,
                                     shape="wedge", bin_vertical_pressure=None, C_b=1.0):
    """EN 1991-4 discharge pressure on the wall of a steep hopper: ``p_n = F_e p_v``.

    As commonly implemented (Eurocode 1, part 4, section 6.3):

    * ``F_e = (1 + sin(phi) cos(e)) / (1 - sin(phi) cos(2 beta + e))``,
      ``e = phi_w + asin(sin(phi_w) / sin(phi))`` (:func:`en1991_discharge_ratio`);
    * ``p_v(x) = gamma h/(n - 1) [(x/h) - (x/h)^n] + p_vft (x/h)^n``
      (:func:`~granflow.design.slices.slice_vertical_pressure`);
    * ``n = S (F_e mu cot(beta) + F_e) - 2``, ``S = 1`` for a wedge, 2 for a cone,
      ``mu = tan(phi_w)`` (:func:`en1991_exponent`);
    * ``p_t = mu p_n``.

    ``x`` is measured up from the apex, ``h`` is the apex-to-top height, ``p_vft`` the vertical
    pressure at the top of the hopper, ``p_vft = C_b p_vf`` (EN 1991-4, 6.1.2): ``p_vf`` is the
    filling vertical pressure of the bin above at the transition (``bin_vertical_pressure``, from
    :func:`granflow.design.en1991_bin.en1991_bin_pressure` at ``z = h_c``) or, for a hopper
    with its flat top at ``x = h``, the surcharge; ``C_b`` is the code's bottom load magnifier
    (1.0 by default, i.e. not applied; the code asks for 1.3, or 1.6 for solids prone to
    dynamic loads, in the higher action assessment classes).  At ``x = h``:
    ``p_n = F_e p_vft``; at the apex ``p_n -> 0`` for ``n > 0``.  The code restricts these loads
    to steep hoppers and takes the lower characteristic wall friction: that is the caller's
    choice of ``phi_w``.  For the wedge, slice equilibrium gives the exponent ``n + 1``
    (:func:`~granflow.design.slices.slice_exponent`, :mod:`granflow.design.slices`).

    Parameters
    ----------
    x : array_like
        Heights above the apex, m, in ``[0, x_top]``.
    x_top : float
        ``h``, m.
    theta_w, phi, phi_w : float
        Hopper half-angle ``beta`` from the vertical, internal and wall friction angles, deg.
    unit_weight : float
        ``gamma = rho g``, N/m3.
    surcharge : float
        The vertical pressure on a flat top at ``x = h``, Pa (``p_vft = C_b surcharge``); 0 when
        a bin stands above (its ``p_vf`` carries the surcharge on the bin's top).
    shape : {"wedge", "cone"}
    bin_vertical_pressure : float, optional
        ``p_vf(h_c)``, the bin's filling vertical pressure at the transition, Pa
        (``p_vft = C_b bin_vertical_pressure``).
    C_b : float
        The bottom load magnifier, ``> 0``.

    Returns
    -------
    HopperPressure
    """
    F = en1991_discharge_ratio(theta_w, phi, phi_w)
    n = en1991_exponent(theta_w, phi, phi_w, shape)
    x = np.asarray(x, dtype=float)
    p_v = slice_vertical_pressure(x, x_top, n, unit_weight, _top_pressure(surcharge, bin_vertical_pressure, C_b))
    p_n = F * p_v
    return HopperPressure(x=x, p_v=p_v, p_n=p_n, p_t=math.tan(math.radians(phi_w)) * p_n, F=F, exponent=n)
