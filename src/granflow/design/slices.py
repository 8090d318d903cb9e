"""Slice (Walker/Janssen-type) vertical equilibrium of a hopper with ``p_n = F p_v``.

* :func:`slice_vertical_pressure` -- the closed-form solution, for any exponent;
* :func:`slice_exponent` -- the exponent that slice equilibrium actually gives, for a wedge and a
  cone;
* :func:`janssen_vertical_pressure` and :func:`hydraulic_radius` -- the slice equilibrium of the
  bin above the hopper (vertical walls, Janssen).

Angles are in **degrees**; ``x`` is measured upward from the apex (``z`` down from the flat
top in a bin), lengths in m, pressures in Pa, compression positive.

The slice equilibrium
---------------------
A horizontal slice ``[x, x + dx]`` of a hopper with half-angle ``beta`` (from the vertical) has
the width ``b = 2 x tan(beta)`` (wedge, per metre out of plane) or the area
``A = pi x^2 tan(beta)^2`` (cone).  The wall presses on it with ``p_n`` and, in discharge,
rubs upward with ``mu p_n``, ``mu = tan(phi_w)``; on the wall length ``dx / cos(beta)`` per side
(the perimeter ``2 pi x tan(beta)`` for the cone) the upward component is
``p_n (sin(beta) + mu cos(beta)) dx / cos(beta) = p_n (tan(beta) + mu) dx``.  Upward
equilibrium of the slice with its weight ``gamma b dx`` is, for the wedge,

    d(p_v b)/dx = 2 p_n (tan(beta) + mu) - gamma b,

and with ``p_n = F p_v``, ``b = 2 x tan(beta)``:

    x dp_v/dx = (F (1 + mu cot(beta)) - 1) p_v - gamma x.

The cone gives ``x dp_v/dx = (2 F (1 + mu cot(beta)) - 2) p_v - gamma x`` (the ``2`` from
``d(x^2)/dx``).  Both are ``x p_v' = m p_v - gamma x``, whose solution with
``p_v(h) = p_vft`` is :func:`slice_vertical_pressure` with ``m`` for ``n``:

    p_v(x) = gamma h / (m - 1) [(x/h) - (x/h)^m] + p_vft (x/h)^m,
    m = S (F mu cot(beta) + F) - S,   S = 1 (wedge), 2 (cone).

EN 1991-4 writes the exponent as ``n = S (F mu cot(beta) + F) - 2`` for both shapes: for the cone
``n = m``, for the wedge ``n = m - 1``, i.e. slice equilibrium of a wedge gives an exponent
larger by one than the code's.  :func:`slice_exponent` returns ``m``; the tests integrate the
slice ODE numerically and check both statements.

The slice equilibrium of a bin (Janssen)
----------------------------------------
Above the hopper the walls are vertical: a plane bin of half-width ``b`` above a wedge, a
circular one of radius ``b`` above a cone.  A slice ``[z, z + dz]`` (``z`` down from the flat
top) of area ``A`` and wetted perimeter ``U`` carries its weight ``gamma A dz``; the walls hold
it up with the friction ``mu p_n U dz``.  With ``p_n = K p_v``:

    dp_v/dz = gamma - K mu p_v / R,   R = A / U = b / S   (b for the plane bin, D/4 = b/2 for
                                                           the circular one),

whose solution with ``p_v(0) = q0`` (the surcharge on the flat top) is
:func:`janssen_vertical_pressure`:

    p_v(z) = gamma z0 (1 - exp(-z/z0)) + q0 exp(-z/z0),   z0 = R / (K mu).

``p_n = K p_v`` tends to ``gamma R / mu`` at depth whatever ``K`` and ``q0`` are: there the
friction carries each slice's weight, ``mu p_n U = gamma A``.  EN 1991-4 takes this form with
its ``K`` (:mod:`granflow.design.en1991_bin`); :mod:`granflow.design.janssen` with the ``K`` of
a yielding wall.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError

#: ``S`` of EN 1991-4: 1 for a wedge (plane) hopper, 2 for a conical one.
SHAPE_FACTOR = {"wedge": 1, "cone": 2}


def _check_shape(shape):
    if shape not in SHAPE_FACTOR:
        raise ParameterError("shape", f"must be one of {sorted(SHAPE_FACTOR)}, got {shape!r}")
    return SHAPE_FACTOR[shape]


def slice_exponent(theta_w, phi_w, F, shape="wedge"):
    """Exponent ``m = S (F mu cot(beta) + F) - S`` of slice equilibrium with ``p_n = F p_v``.

    Derived in the module docstring: for the wedge it is EN 1991-4's ``n`` plus one, for the
    cone it equals ``n``.
    """
    S = _check_shape(shape)
    mu_cot = math.tan(math.radians(phi_w)) / math.tan(math.radians(theta_w))
    return S * (F * mu_cot + F) - S


def slice_vertical_pressure(x, x_top, exponent, unit_weight, surcharge=0.0):
    """``p_v(x) = gamma h/(n - 1) [(x/h) - (x/h)^n] + p_vft (x/h)^n``, Pa.

    The solution of ``x p_v' = n p_v - gamma x`` with ``p_v(h) = p_vft`` (slice equilibrium of a
    hopper, module docstring).  At ``n = 1`` the bracket over ``n - 1`` becomes
    ``-(x/h) ln(x/h)``; it is evaluated as ``-t expm1((n - 1) ln t) / (n - 1)``, which is exact
    there and accurate near it.

    Parameters
    ----------
    x : array_like
        Heights above the apex, m, in ``(0, x_top]`` (``x = 0`` gives 0 for ``n > 0``).
    x_top : float
        ``h``, apex-to-top height of the hopper, m (the transition, where ``p_v = p_vft``).
    exponent : float
        ``n``.
    unit_weight : float
        ``gamma = rho g``, N/m3.
    surcharge : float
        ``p_vft``, the vertical pressure at the top of the hopper, Pa.
    """
    t = np.asarray(x, dtype=float) / float(x_top)
    if np.any(t < 0.0) or np.any(t > 1.0 + 1e-12):
        raise ParameterError("x", f"must lie between the apex and the top, [0, {x_top:g}] m")
    n = float(exponent)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        log_t = np.log(t)
        t_n = np.where(t > 0.0, np.exp(n * log_t), 0.0 if n > 0 else np.inf)
        if n == 1.0:
            bracket = np.where(t > 0.0, -t * log_t, 0.0)
        else:
            bracket = np.where(t > 0.0, -t * np.expm1((n - 1.0) * log_t) / (n - 1.0),
                               0.0 if n > 0 else np.inf)
    return unit_weight * x_top * bracket + surcharge * t_n


def hydraulic_radius(half_width, shape="wedge"):
    """``R = A / U`` of a bin, m: ``b`` for a plane bin (above a wedge), ``D / 4 = b / 2`` for a
    circular one (above a cone); ``half_width`` is ``b``, the half-width or the radius."""
    from ..problem import MAX_WIDTH, _check_range

    S = _check_shape(shape)
    _check_range("half_width", half_width, 0.0, 0.5 * MAX_WIDTH, unit="m", high_open=False)
    return half_width / S


def janssen_vertical_pressure(z, *, hydraulic_radius, K, mu, unit_weight, surcharge=0.0):
    """``p_v(z) = gamma z0 (1 - exp(-z/z0)) + q0 exp(-z/z0)``, ``z0 = R / (K mu)``, Pa.

    The mean vertical pressure of a bin's slice equilibrium ``dp_v/dz = gamma - K mu p_v / R``
    with ``p_v(0) = q0`` (Janssen 1895; module docstring).  The first term is evaluated as
    ``gamma z (1 - exp(-t)) / t``, ``t = z / z0``, which is exact for a smooth wall
    (``mu = 0``: ``gamma z``) and accurate near the top (``gamma z (1 - t/2)``).

    Parameters
    ----------
    z : array_like
        Depths below the flat top, m, ``>= 0``.
    hydraulic_radius : float
        ``R = A / U``, m (:func:`hydraulic_radius`).
    K : float
        The ratio ``p_n / p_v`` at the wall, ``> 0``.
    mu : float
        Wall friction coefficient ``tan(phi_w)``, ``>= 0``.
    unit_weight : float
        ``gamma = rho g``, N/m3.
    surcharge : float
        ``q0``, the vertical pressure on the flat top, Pa.
    """
    z = np.asarray(z, dtype=float)
    if np.any(~np.isfinite(z)) or np.any(z < 0.0):
        raise ParameterError("z", "depths below the flat top must be finite and >= 0 m")
    if not K > 0.0:
        raise ParameterError("K", f"must be > 0, got {K!r}")
    if not mu >= 0.0:
        raise ParameterError("mu", f"must be >= 0, got {mu!r}")
    t = K * mu * z / float(hydraulic_radius)
    with np.errstate(divide="ignore", invalid="ignore"):
        shape = np.where(t > 0.0, -np.expm1(-t) / np.where(t > 0.0, t, 1.0), 1.0)
    return unit_weight * z * shape + surcharge * np.exp(-t)
