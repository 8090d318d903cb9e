"""Jenike's mass-flow limit of conical hoppers: ``granflow massflow``.

The limit is the largest cone half-angle ``theta_c`` (from the vertical) for which the conical
radial stress field exists (:func:`granflow.exact.conical_critical_half_angle`; Haar-von Karman
hoop stress ``-p (1 + sin phi)``): for steeper (smaller) half-angles the radial field describes
mass flow, above it there is none and funnel flow is expected.  Angles here are in degrees, as
users give them; ``phi`` plays the role of Jenike's effective angle of internal friction
``delta``.

The plane radial field exists almost up to 90 degrees, so a wedge has no limit of this kind
(:func:`critical_half_angle` says so with a :class:`~granflow.errors.ParameterError`).

:func:`boundary_curve` gives the points of the design chart; the chart itself is drawn by
:func:`granflow.plotting.plot_massflow_chart` (this package imports no matplotlib).
"""

from __future__ import annotations

import math

from ..errors import NoSolutionError, ParameterError

#: Internal friction angles of the design chart (degrees).
CHART_PHIS = (30.0, 40.0, 50.0, 60.0)
#: Step of the wall friction angle along each chart curve (degrees).
CHART_STEP = 2.5
#: Tolerance of the half-angle on the chart (radians): far below what a drawing shows.
CHART_TOL = 1e-5
WEDGE_MESSAGE = ("the plane (wedge) radial stress field exists almost up to 90 degrees, so it gives no wedge "
                 "mass-flow limit; use --geometry conical")


def _check_angles(phi, phi_w):
    from ..problem import _check_range

    _check_range("phi", phi, 0.0, 90.0)
    _check_range("phi_w", phi_w, 0.0, 90.0, low_open=False)


def critical_half_angle(phi, phi_w, geometry="conical", tol=1e-8):
    """Mass-flow limit ``theta_c`` (degrees) of a conical hopper.

    Parameters
    ----------
    phi, phi_w : float
        Angle of internal friction and wall friction angle, degrees (``phi_w >= phi``: fully
        rough wall).
    geometry : {"conical", "wedge"}
        ``"wedge"`` raises :class:`ParameterError`: the plane radial field gives no limit.
    tol : float
        Tolerance of the half-angle, radians.

    Returns
    -------
    float
        ``theta_c`` in degrees; 90 when the conical radial field exists for every half-angle
        below 90 degrees (small ``phi``, below about 24 degrees).

    Raises
    ------
    ParameterError
        For angles outside their ranges, a wedge, or (:class:`NoSolutionError`) when no conical
        radial field exists even for a half-angle of 0.01 rad (the wall is too rough for mass flow).
    """
    from ..exact import conical_critical_half_angle

    if str(geometry).lower() in ("wedge", "plane"):
        raise ParameterError("geometry", WEDGE_MESSAGE)
    if str(geometry).lower() not in ("conical", "cone", "axisymmetric"):
        raise ParameterError("geometry", f"must be conical or wedge, got {geometry!r}")
    _check_angles(phi, phi_w)
    try:
        theta_c = conical_critical_half_angle(math.radians(phi), math.radians(phi_w), tol=tol)
    except NoSolutionError:
        raise NoSolutionError(
            "phi_w", f"no conical radial stress field exists for phi = {phi:g}, phi_w = {phi_w:g} deg even at a "
            "half-angle of 0.57 deg: no mass flow with this wall (too rough)") from None
    return 90.0 if theta_c >= 0.5 * math.pi else math.degrees(theta_c)


#: Characteristic margin (radians) below which the field at the limit counts as near-singular.
NEAR_SINGULAR_MARGIN = 0.02


def near_singular(phi, phi_w, theta_c):
    """True when the conical radial field just below the limit ``theta_c`` (degrees) is near-singular.

    For ``phi`` above about 28 degrees the solution branch folds at the limit and the field just
    below it is regular.  For smaller ``phi`` (about 24-27 degrees) the branch runs into a
    singular point of the radial-field ODE instead: near the limit ``s(0)`` stalls and the radial
    direction becomes nearly characteristic somewhere (``max |psi - theta|`` within
    :data:`NEAR_SINGULAR_MARGIN` of ``eps``); the last degree or two below the limit are then
    ill-conditioned (existence there is patchy).  The test looks at the field 1e-3 rad below the limit.
    """
    import numpy as np

    from ..exact import radial_field

    if theta_c >= 90.0:
        return False
    phi_r, phi_w_r = math.radians(phi), math.radians(phi_w)
    for below in (1e-3, 1e-2):
        try:
            field = radial_field(math.radians(theta_c) - below, phi_r, phi_w_r, geometry="conical")
        except NoSolutionError:
            continue
        theta, _, psi = field.profile(2001)
        margin = 0.25 * math.pi + 0.5 * phi_r - float(np.max(np.abs(psi - theta)))
        return margin < NEAR_SINGULAR_MARGIN
    return True


def approximate_half_angle(delta, phi_w):
    """The published closed-form approximation of Jenike's conical boundary (degrees).

    ``theta_c = 90 - acos((1 - sin delta) / (2 sin delta)) / 2 - beta``, ``beta = (phi_w +
    asin(sin phi_w / sin delta)) / 2``, for ``sin delta >= 1/3`` and ``phi_w <= delta``; NaN
    outside.  A reference for the tests and the chart, not used by the solver.
    """
    d, w = math.radians(delta), math.radians(phi_w)
    ratio = (1.0 - math.sin(d)) / (2.0 * math.sin(d))
    if ratio > 1.0 or math.sin(w) > math.sin(d):
        return math.nan
    beta = 0.5 * (w + math.asin(math.sin(w) / math.sin(d)))
    return 90.0 - 0.5 * math.degrees(math.acos(ratio)) - math.degrees(beta)


def boundary_curve(phi, step=CHART_STEP, tol=CHART_TOL):
    """Points ``(phi_w, theta_c)`` of the boundary for one ``phi``, from ``phi_w = 0`` up.

    The wall friction angle grows by ``step`` until no radial field exists; the end of the
    curve, where ``theta_c`` falls to the smallest half-angle tried (0.57 deg), is then found by
    bisection on ``phi_w`` to 0.25 degrees.
    """
    points = []
    phi_w = 0.0
    failed = None
    while phi_w <= phi + 1e-9:
        try:
            points.append((phi_w, critical_half_angle(phi, phi_w, tol=tol)))
        except NoSolutionError:
            failed = phi_w
            break
        phi_w += step
    if failed is not None and points:
        lo, hi = points[-1][0], failed
        while hi - lo > 0.25:
            mid = 0.5 * (lo + hi)
            try:
                value = critical_half_angle(phi, mid, tol=tol)
            except NoSolutionError:
                hi = mid
            else:
                lo = mid
                points.append((mid, value))
        points.sort()
    return points
