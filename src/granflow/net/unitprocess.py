"""Unit processes of the characteristic net: the interior node and the boundary node.

Orientation.  A net marches in one direction; the *downstream* direction along each family is
``d_alpha = sigma_alpha (cos(psi - eps), sin(psi - eps))`` and ``d_beta = sigma_beta
(cos(psi + eps), sin(psi + eps))``, with one pair of signs ``orientation = (sigma_alpha,
sigma_beta)`` for the whole net (``psi`` is kept continuous, never reduced modulo pi, inside a
net).  A passive hopper marched downward has ``(-1, -1)``; an active one has mixed signs.  A node ``C`` is reached from its *alpha neighbour*
``A`` (the previous node on C's alpha line) and its *beta neighbour* ``B``:
``C = A + l_A d_alpha = B + l_B d_beta`` with chord lengths ``l_A, l_B > 0``.  A non-positive
chord means the new node lies upstream of a neighbour: two characteristics of one family have
crossed (the net folds), and :class:`~granflow.errors.CrossingCharacteristicsError` is raised.

Accuracy.  Both relations are integrated along straight chords whose direction and
coefficients are the averages of the end values (``psi_bar = (psi_A + psi_C)/2``,
``p_bar = (p_A + p_C)/2``): the trapezoidal rule, second order.  The corrector is iterated until
the change of ``psi`` is below ``tol`` and that of ``p`` below ``tol`` times the pressure
scale, and :class:`~granflow.errors.ConvergenceError` is raised if it does not get there.

The signed arc length along ``(cos chi, sin chi)`` that enters eqs. (8)-(9) is ``sigma l``
with the family's sign.
"""

from __future__ import annotations

import numpy as np

from ..errors import CharacteristicCurveError, ConvergenceError, CrossingCharacteristicsError, NumericalError
from . import _codes, kernels

DEFAULT_TOL = 1e-12
DEFAULT_MAX_ITER = 60


_MESSAGES = {
    _codes.INTERIOR_NO_CONVERGENCE: (ConvergenceError, "interior-node corrector did not converge"),
    _codes.INTERIOR_NOT_FINITE: (ConvergenceError, "interior node has no finite solution (p vanishes?)"),
    _codes.CROSSING_ALPHA: (CrossingCharacteristicsError, "alpha characteristics cross (the net folds)"),
    _codes.CROSSING_BETA: (CrossingCharacteristicsError, "beta characteristics cross (the net folds)"),
    _codes.BOUNDARY_ALONG: (CharacteristicCurveError,
                           "the arriving characteristic runs along the boundary, it cannot reach it"),
    _codes.BOUNDARY_LEAVES: (CrossingCharacteristicsError,
                            "the arriving characteristic leaves the boundary instead of reaching it"),
    _codes.BOUNDARY_NO_CONVERGENCE: (ConvergenceError, "boundary-node iteration did not converge"),
    _codes.BOUNDARY_NOT_FINITE: (ConvergenceError, "boundary node has no finite solution"),
    _codes.LINE_NO_INTERSECTION: (ConvergenceError, "discontinuity node: no intersection at the starting point"),
    _codes.LINE_DEGENERATE_JACOBIAN: (ConvergenceError, "discontinuity node: degenerate Jacobian"),
    _codes.LINE_SINGULAR_JACOBIAN: (ConvergenceError, "discontinuity node: singular Jacobian"),
    _codes.LINE_SEARCH_FAILED: (ConvergenceError, "discontinuity node: Newton line search failed"),
    _codes.LINE_NO_CONVERGENCE: (ConvergenceError, "discontinuity node: Newton did not converge"),
    _codes.LINE_TURNS_BACK: (CrossingCharacteristicsError, "the discontinuity line turns back on itself"),
    _codes.LINE_FROM_DOWNSTREAM: (CrossingCharacteristicsError,
                                 "the minus-side characteristic reaches the line from downstream"),
    _codes.LINE_NEGATIVE_PRESSURE: (ConvergenceError, "discontinuity node: non-positive pressure on the minus side"),
    _codes.LINE_TYPE: (CharacteristicCurveError,
                      "the discontinuity line has become tangent to a characteristic (type margin <= 0)"),
    _codes.OUTSIDE_NET: (NumericalError, "the point lies outside the computed upstream net"),
    _codes.GRADIENT_SINGULAR: (NumericalError, "cannot fit a node gradient: isolated nodes"),
    _codes.VELOCITY_NOT_FINITE: (NumericalError, "non-finite velocity"),
    _codes.NO_VELOCITY_CONDITION: (NumericalError, "no velocity condition for a boundary node"),
}


def error_for(status, where, point=None):
    """The exception for a kernel status code, located at ``where`` and ``point``."""
    cls, message = _MESSAGES.get(status, (NumericalError, f"kernel failure (status {status})"))
    return cls(message, where, point)


def interior_nodes(law, orientation, a, b, tol=DEFAULT_TOL, max_iter=DEFAULT_MAX_ITER, where="net"):
    """New nodes from alpha neighbours ``a`` and beta neighbours ``b`` (:func:`~granflow.net._nodes.interior_node`).

    Solves, for each pair, the chord intersection and the two compatibility relations

        p_C + 2 tan(phi) p_a (psi_C - psi_A) = p_A + S_alpha(mid_a) sigma_alpha l_A
        p_C - 2 tan(phi) p_b (psi_C - psi_B) = p_B + S_beta(mid_b)  sigma_beta l_B

    (eqs. 8-9 on the chords, ``p_a, p_b`` the chord-averaged pressures), a 2x2 linear system in
    ``(p_C, psi_C)`` at fixed coefficients, iterated until ``psi`` changes by less than ``tol``
    and ``p`` by less than ``tol`` relative.

    Parameters
    ----------
    law : CoulombLaw
        Supplies ``phi``, ``eps`` and the source terms.
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)``, each +1 or -1.
    a, b : tuple of ndarray
        ``(x, y, p, psi)`` of the alpha and beta neighbours, arrays of equal length.

    Returns
    -------
    x, y, p, psi : ndarray
    """
    arrays = [np.ascontiguousarray(np.atleast_1d(v), dtype=float) for v in (*a, *b)]
    xc, yc, pc, psic, status, k = kernels.interior_many(law.kernel_parameters(), float(orientation[0]),
                                                       float(orientation[1]), *arrays, float(tol), int(max_iter))
    if status != _codes.OK:
        error = error_for(status, where, (xc[k], yc[k]))
        if status == _codes.INTERIOR_NO_CONVERGENCE:
            error = ConvergenceError(f"interior-node corrector did not converge in {max_iter} iterations", where,
                                     (xc[k], yc[k]))
        raise error
    return xc, yc, pc, psic


def fan_nodes(law, x0, y0, p0, psi0, psi1, count, ray_family):
    """Nodes of a centred fan at the singular point ``(x0, y0)``, ``psi`` going from ``psi0`` to ``psi1``.

    The rays of the fan are characteristics of ``ray_family``; at the centre the other family
    degenerates into the point itself, where ``ds = 0`` so that its relation reduces to
    ``dp -+ 2 p tan(phi) dpsi = 0`` and integrates exactly:

        rays alpha (degenerate beta):  p = p0 exp(+2 tan(phi) (psi - psi0))
        rays beta  (degenerate alpha): p = p0 exp(-2 tan(phi) (psi - psi0))

    Returns ``count + 1`` nodes (the first one is the given state) as arrays ``x, y, p, psi``.
    """
    psi = np.linspace(psi0, psi1, count + 1)
    sign = 1.0 if ray_family == "alpha" else -1.0
    p = p0 * np.exp(sign * 2.0 * law.tan_phi * (psi - psi0))
    return np.full_like(psi, x0), np.full_like(psi, y0), p, psi
