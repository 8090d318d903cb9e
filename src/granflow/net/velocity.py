"""The double-shearing velocity field on a computed stress net (reference paper eqs. 10-11).

The velocity characteristics are the stress characteristics.  Along each family, with ``ds``
the arc length along ``(cos chi, sin chi)`` (eqs. 10-11 written along the characteristics),

    alpha:  sin(psi + eps) du - cos(psi + eps) dv = sin(phi) (u psi_x + v psi_y) ds
    beta:   sin(psi - eps) du - cos(psi - eps) dv = sin(phi) (u psi_x + v psi_y) ds

i.e. ``n_beta . dU = sin(phi) (U . grad psi) ds`` along alpha and ``n_alpha . dU = ...`` along
beta, with ``n = (sin chi, -cos chi)`` normal to the other family (eq. 1 plus the rotation
term); :func:`characteristic_residuals` shows they are equivalent to eqs. (10)-(11).  The
velocity is marched on the same net, generation by generation, with the same neighbours as
the stress: every node is a 2x2 linear solve (the field is linear in the prescribed velocity).
``grad psi`` comes from a local least-squares quadratic around each node (second order for
any spacing, at boundaries too), averaged onto each chord.  Both loops are compiled
(:func:`granflow.net._velocity.node_gradients`, :func:`granflow.net._velocity.march_velocity`);
the march factors each node's fit once, as it reaches the node, and the same factor gives the
velocity gradients once the velocity around the node is known (``gradients_at``).

This module computes the field in one region from velocity data on its first row and its
boundaries (zero normal velocity on a wall or the axis).

Axisymmetry (``march_velocity(..., axisymmetric=True)``, conical hoppers): the incompressibility
gains the hoop strain rate, ``u_x + v_y + v/y = 0``, and eq. (11) is unchanged (the axisymmetric
double shearing of the review by Cox, Thamwattana, McCue and Hill, 2008); the relations gain
``-+ cos(phi) v/(2y) ds`` along alpha/beta (``docs/axisymmetric.md``, section 8).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NumericalError
from . import _codes, kernels


def characteristic_residuals(grad_u, u, psi, grad_psi, phi):
    """Residuals of the two characteristic relations for a velocity gradient at one point.

    ``grad_u[i, j] = d u_i / d x_j``.  Returns ``(R_alpha, R_beta)``; both vanish when the
    gradient satisfies incompressibility (10) and the double-shearing equation (11).
    """
    e = 0.25 * math.pi + 0.5 * phi
    e_a = np.array([math.cos(psi - e), math.sin(psi - e)])
    e_b = np.array([math.cos(psi + e), math.sin(psi + e)])
    n_b = np.array([math.sin(psi + e), -math.cos(psi + e)])
    n_a = np.array([math.sin(psi - e), -math.cos(psi - e)])
    rotation = math.sin(phi) * float(np.dot(u, grad_psi))
    return float(n_b @ grad_u @ e_a) - rotation, float(n_a @ grad_u @ e_b) - rotation


def double_shearing_residuals(grad_u, u, psi, grad_psi, phi):
    """Residuals of eqs. (10) and (11) themselves (for checks)."""
    (ux, uy), (vx, vy) = grad_u
    s2, c2 = math.sin(2 * psi), math.cos(2 * psi)
    r10 = ux + vy
    r11 = (ux - vy) * s2 - (vx + uy) * c2 - math.sin(phi) * (uy - vx + 2 * u[0] * grad_psi[0] + 2 * u[1] * grad_psi[1])
    return r10, r11


def node_gradient(net, *values, at=None):
    """Gradients of node fields of ``net`` (flat order), by the fits of :func:`psi_gradient`.

    ``node_gradient(net, f)`` returns ``(fx, fy)``; with several fields, one pair per field
    (one fit serves them all).  ``at``, a boolean mask of the nodes, restricts the fits to the
    nodes where it is true (the gradients are NaN at the others; the fits still use every
    node of the net as a neighbour).
    """
    fields = np.ascontiguousarray(np.vstack([np.asarray(v, dtype=float) for v in values]))
    at = np.ones(net.node_count, dtype=np.bool_) if at is None else np.ascontiguousarray(at, dtype=np.bool_)
    gx, gy, bad = kernels.node_gradients(net.x, net.y, fields, net.row_start, net.row_n0, at)
    if bad >= 0:
        raise NumericalError(f"cannot fit a node gradient in {net.name}: isolated nodes", net.name,
                             (net.x[bad], net.y[bad]))
    if len(values) == 1:
        return gx[0], gy[0]
    return tuple((gx[k], gy[k]) for k in range(len(values)))


def psi_gradient(net, values=None):
    """``grad psi`` at every node of a net (flat order of :meth:`Net.flat`).

    A least-squares quadratic in ``(x, y)`` through the node and its neighbours in the 3 x 3
    block of index space (the neighbours along both characteristics, along the generation and
    across it).  At the edges of a net, where that block holds fewer than seven nodes, the
    5 x 5 block is used, so the fit stays quadratic (one-sided): the gradient is second order
    for any spacing, at boundaries and free edges too.  Only isolated corner nodes, and nodes
    whose block is too flat for a quadratic, fall back to a plane; a block whose nodes lie on
    one line to round-off (the crowding layer at a wall that envelopes one family) gives way to
    the next wider one (:func:`granflow.net._velocity.node_gradients`).
    """
    if values is None and "psi_gradient" in net.stats:
        # a net traced in an exact field carries its exact gradient (granflow.net.corner)
        return net.stats["psi_gradient"]
    return node_gradient(net, net.psi if values is None else values)


class SlipBoundary:
    """A straight boundary with zero normal velocity (a wall, slip allowed; the axis, ``v = 0``)."""

    def __init__(self, direction):
        d = np.asarray(direction, dtype=float)
        self.direction = d / np.hypot(*d)


class JumpBoundary:
    """A stress discontinuity bounding the region: the normal velocity is continuous across it.

    ``normals[k]`` is the unit normal of the line at its ``k``-th node after the first and
    ``plus`` the upstream region's velocity (a :class:`~granflow.net.interpolate.TriangulatedField`
    of ``(u, v)``); the tangential velocity of the minus side follows from the characteristic
    arriving from the region and may jump.  After the march ``plus_values[k]`` holds the
    upstream velocity read at line node ``k + 1``.  ``then``, a :class:`SlipBoundary`, serves the
    nodes of that side after the line's (the boundary a weak line's characteristic reaches); with
    ``ends_on_then`` the line's last node lies on it, a vertex where the velocity jump the line
    carries is reflected: the node's velocity slides along that boundary, with the velocity
    normal to the other family's characteristic continuous with the line's minus side.
    """

    def __init__(self, normals, plus, then=None, ends_on_then=False):
        self.normals = np.ascontiguousarray(np.asarray(normals, dtype=float).reshape(-1, 2))
        self.plus = plus
        self.then = then
        self.ends_on_then = bool(ends_on_then and then is not None)
        self.plus_values = np.empty((0, 2))


def _boundary_code(boundary, name):
    if boundary is None:
        return 0, np.zeros(2)
    if isinstance(boundary, SlipBoundary):
        return 1, np.asarray(boundary.direction, dtype=float)
    if isinstance(boundary, JumpBoundary):
        return 2, np.zeros(2)
    raise TypeError(f"unknown velocity boundary {boundary!r} ({name})")


def march_velocity(net, phi, first_u, first_v, left=None, right=None, name="region", axisymmetric=False,
                   gradients_at=None, kind=None):
    """The velocity at every node of ``net`` (flat order), from its first row and boundaries.

    Parameters
    ----------
    net : Net
        A computed stress net.
    phi : float
        Internal friction angle (radians).
    first_u, first_v : array_like
        Velocity on the first row (the inlet).
    left, right : SlipBoundary, JumpBoundary or None
        Velocity conditions at the net's left and right boundaries (at most one jump).
    axisymmetric : bool
        Add the hoop strain rate ``v/y`` to the incompressibility (``y`` the distance from the
        axis): along alpha ``n_beta . dU = [sin(phi) U . grad psi - cos(phi) v/(2y)] ds``, along
        beta ``+ cos(phi) v/(2y)`` (``docs/axisymmetric.md``, section 8).
    gradients_at : ndarray of bool, optional
        Also return the velocity gradients at these nodes (NaN at the others), from the fits
        that give ``grad psi`` (:func:`psi_gradient`): one factorisation per node for ``psi``,
        ``u`` and ``v``, made generation by generation as the march needs it and kept until the
        velocity its block reaches is known (:func:`granflow.net._velocity.march_velocity`).
    kind : ndarray of int8, optional
        The boundary each node lies on (as ``net.kind``, which it replaces here): the nodes of a
        weak line's characteristic, kept as interior nodes of the stress net, are its line nodes
        for the velocity.

    Returns
    -------
    u, v : ndarray
        And, with ``gradients_at``, ``((u_x, u_y), (v_x, v_y))``.
    """
    exact = net.stats.get("psi_gradient")  # a net traced in an exact field carries its exact gradient
    if exact is not None:
        gx, gy = (np.ascontiguousarray(g, dtype=float) for g in exact)
    else:
        gx, gy = np.empty(net.node_count), np.empty(net.node_count)
    at = np.zeros(net.node_count, dtype=np.bool_) if gradients_at is None else \
        np.ascontiguousarray(gradients_at, dtype=np.bool_)
    left_kind, left_dir = _boundary_code(left, name)
    right_kind, right_dir = _boundary_code(right, name)
    jump = left if left_kind == 2 else right if right_kind == 2 else None
    if jump is not None:
        tri, nbr = jump.plus.triangles
        plus = (jump.plus._px, jump.plus._py, jump.plus._v1, jump.plus._v2, tri, nbr)
        normals = jump.normals
        after = np.zeros(3) if jump.then is None else np.array([*jump.then.direction, float(jump.ends_on_then)])
    else:
        plus = (np.empty(0), np.empty(0), np.empty(0), np.empty(0), np.empty((0, 3), dtype=np.int32),
                np.empty((0, 3), dtype=np.int32))
        normals = np.empty((0, 2))
        after = np.zeros(3)
    first = int(net.row_start[1])
    u0 = np.broadcast_to(np.asarray(first_u, dtype=float), (first,)).copy()
    v0 = np.broadcast_to(np.asarray(first_v, dtype=float), (first,)).copy()
    u, v, grad, plus_values, status, k = kernels.march_velocity(
        net.x, net.y, net.psi, net.kind if kind is None else np.ascontiguousarray(kind, dtype=np.int8), net.row_start,
        net.row_n0, gx, gy, exact is None, at, u0, v0, float(phi), float(net.orientation[0]),
        float(net.orientation[1]), left_kind, left_dir, right_kind, right_dir, normals, after, *plus,
        bool(axisymmetric))
    if status == _codes.GRADIENT_SINGULAR:
        raise NumericalError(f"cannot fit a node gradient in {net.name}: isolated nodes", net.name,
                             (net.x[k], net.y[k]))
    if status != _codes.OK:
        from .unitprocess import error_for

        raise error_for(status, f"velocity of {name}", (net.x[k], net.y[k]))
    if jump is not None:
        jump.plus_values = plus_values
    if gradients_at is None:
        return u, v
    return u, v, ((grad[0], grad[1]), (grad[2], grad[3]))
