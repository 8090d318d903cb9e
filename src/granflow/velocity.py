"""The double-shearing velocity field on a computed stress net (reference paper eqs. 10-11).

The velocity characteristics are the stress characteristics.  Along each family, with ``ds``
the arc length along ``(cos chi, sin chi)`` (physics notes, section 4),

    alpha:  sin(psi + eps) du - cos(psi + eps) dv = sin(phi) (u psi_x + v psi_y) ds
    beta:   sin(psi - eps) du - cos(psi - eps) dv = sin(phi) (u psi_x + v psi_y) ds

i.e. ``n_beta . dU = sin(phi) (U . grad psi) ds`` along alpha and ``n_alpha . dU = ...`` along
beta, with ``n = (sin chi, -cos chi)`` normal to the other family (eq. 1 plus the rotation
term); :func:`characteristic_residuals` shows they are equivalent to eqs. (10)-(11).  The
velocity is marched on the same net, generation by generation, with the same neighbours as
the stress: every node is a 2x2 linear solve (the field is linear in the prescribed velocity).
``grad psi`` comes from a local least-squares quadratic around each node (second order for
any spacing, at boundaries too), averaged onto each chord.

This module computes the field in one region from velocity data on its first row and its
boundaries (zero normal velocity on a wall or the axis).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import NumericalError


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


def _index_map(flat, pad=1):
    a, b = flat["a"], flat["b"]
    a0, b0 = int(a.min()), int(b.min())
    table = np.full((int(a.max()) - a0 + 1 + 2 * pad, int(b.max()) - b0 + 1 + 2 * pad), -1, dtype=np.int64)
    table[a - a0 + pad, b - b0 + pad] = np.arange(a.size)
    return table, a0 - pad, b0 - pad


def _lookup(table, a_off, b_off, a, b):
    ia, ib = a - a_off, b - b_off
    ok = (ia >= 0) & (ia < table.shape[0]) & (ib >= 0) & (ib < table.shape[1])
    out = np.full(a.shape, -1, dtype=np.int64)
    out[ok] = table[ia[ok], ib[ok]]
    return out


def node_gradient(net, values):
    """Gradient of any node field of ``net`` (flat order), by the fits of :func:`psi_gradient`."""
    return psi_gradient(net, values)


def psi_gradient(net, values=None):
    """``grad psi`` at every node of a net (flat order of :meth:`Net.flat`).

    A least-squares quadratic in ``(x, y)`` through the node and its neighbours in the 3 x 3
    block of index space (the neighbours along both characteristics, along the generation and
    across it).  At the edges of a net, where that block holds fewer than seven nodes, the
    5 x 5 block is used, so the fit stays quadratic (one-sided): the gradient is second order
    for any spacing, at boundaries and free edges too.  Only isolated corner nodes fall back
    to a plane.
    """
    flat = net.flat()
    x, y, psi, a, b = flat["x"], flat["y"], flat["psi"], flat["a"], flat["b"]
    if values is not None:
        psi = np.asarray(values, dtype=float)
    table, a_off, b_off = _index_map(flat, pad=2)
    near = np.stack([_lookup(table, a_off, b_off, a + da, b + db)
                     for da in (-1, 0, 1) for db in (-1, 0, 1)], axis=1)
    gx, gy, quad = _fit_gradient(x, y, psi, np.arange(x.size), near)
    edge = np.flatnonzero(~quad)
    if edge.size:  # refit the edge nodes on the wider, one-sided stencils
        wide = np.stack([_lookup(table, a_off, b_off, a[edge] + da, b[edge] + db)
                         for da in range(-2, 3) for db in range(-2, 3)], axis=1)
        gx[edge], gy[edge], _ = _fit_gradient(x, y, psi, edge, wide)
    return gx, gy


def _fit_gradient(x, y, psi, rows, nb):
    """Least-squares gradient at the nodes ``rows`` from their neighbours ``nb`` (-1: absent).

    A quadratic in ``(x, y)`` where at least seven nodes are present, else a plane.
    Returns ``(gx, gy, quadratic)``.
    """
    present = nb >= 0
    idx = np.where(present, nb, 0)
    dx = np.where(present, x[idx] - x[rows][:, None], 0.0)
    dy = np.where(present, y[idx] - y[rows][:, None], 0.0)
    dpsi = np.where(present, psi[idx] - psi[rows][:, None], 0.0)
    h = np.sqrt(np.max(dx ** 2 + dy ** 2, axis=1))
    h = np.where(h > 0.0, h, 1.0)
    X, Y = dx / h[:, None], dy / h[:, None]
    w = present.astype(float)
    quad = present.sum(axis=1) >= 7
    gx = np.zeros(rows.size)
    gy = np.zeros(rows.size)
    for sel, columns in ((quad, (X, Y, X * X, X * Y, Y * Y)), (~quad, (X, Y))):
        if not np.any(sel):
            continue
        A = np.stack([c[sel] for c in columns], axis=2) * w[sel][:, :, None]
        normal = np.einsum("kiq,kir->kqr", A, A)
        right = np.einsum("kiq,ki->kq", A, dpsi[sel] * w[sel])
        try:
            coef = np.linalg.solve(normal, right[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            raise NumericalError("cannot fit grad psi: isolated nodes") from None
        gx[sel] = coef[:, 0] / h[sel]
        gy[sel] = coef[:, 1] / h[sel]
    return gx, gy, quad


class SlipBoundary:
    """A straight boundary with zero normal velocity (a wall, slip allowed; the axis, ``v = 0``)."""

    def __init__(self, direction):
        d = np.asarray(direction, dtype=float)
        self.direction = d / np.hypot(*d)


class JumpBoundary:
    """A stress discontinuity bounding the region: the normal velocity is continuous across it.

    ``normals[k]`` is the unit normal of the line at its ``k``-th node after the first and
    ``plus(x, y) -> (u+, v+)`` the upstream region's velocity; the tangential velocity of the
    minus side follows from the characteristic arriving from the region and may jump.
    """

    def __init__(self, normals, plus):
        self.normals = np.asarray(normals, dtype=float)
        self.plus = plus
        self.count = 0
        self.plus_values = []


def _row_slices(net):
    offsets = np.cumsum([0] + [len(r) for r in net.rows])
    return [slice(offsets[m], offsets[m + 1]) for m in range(len(net.rows))]


def march_velocity(net, phi, first_u, first_v, left=None, right=None, name="region"):
    """The velocity at every node of ``net`` (flat order), from its first row and boundaries.

    Parameters
    ----------
    net : Net
        A computed stress net.
    phi : float
        Internal friction angle (radians).
    first_u, first_v : array_like
        Velocity on the first row (the inlet).
    left, right : SlipBoundary or None
        Velocity conditions at the net's left and right boundaries.

    Returns
    -------
    u, v : ndarray
    """
    flat = net.flat()
    x, y, psi = flat["x"], flat["y"], flat["psi"]
    gx, gy = psi_gradient(net)
    u = np.zeros_like(x)
    v = np.zeros_like(x)
    slices = _row_slices(net)
    u[slices[0]] = first_u
    v[slices[0]] = first_v
    eps = 0.25 * math.pi + 0.5 * phi
    s_phi = math.sin(phi)
    sig_a, sig_b = net.orientation

    def relation(src, dst, family):
        """Coefficients of ``(row . U_C) = rhs`` for the chord src -> dst of ``family``."""
        psi_bar = 0.5 * (psi[src] + psi[dst])
        if family == "alpha":
            nx, ny = np.sin(psi_bar + eps), -np.cos(psi_bar + eps)
            sign = sig_a
        else:
            nx, ny = np.sin(psi_bar - eps), -np.cos(psi_bar - eps)
            sign = sig_b
        k = 0.5 * s_phi * sign * np.hypot(x[dst] - x[src], y[dst] - y[src])
        ga_x, ga_y = 0.5 * (gx[src] + gx[dst]), 0.5 * (gy[src] + gy[dst])
        cx, cy = nx - k * ga_x, ny - k * ga_y
        rhs = nx * u[src] + ny * v[src] + k * (ga_x * u[src] + ga_y * v[src])
        return cx, cy, rhs

    for m in range(1, len(net.rows)):
        row, prev = net.rows[m], net.rows[m - 1]
        here, there = slices[m], slices[m - 1]
        n_row = row.n0 + 2 * np.arange(len(row))
        kind = row.kind
        base = here.start
        prev_base = there.start
        inner = np.flatnonzero(kind == 0)
        if inner.size:
            dst = base + inner
            a_src = prev_base + (n_row[inner] - 1 - prev.n0) // 2
            b_src = prev_base + (n_row[inner] + 1 - prev.n0) // 2
            ax_, ay_, ar = relation(a_src, dst, "alpha")
            bx_, by_, br = relation(b_src, dst, "beta")
            det = ax_ * by_ - ay_ * bx_
            u[dst] = (ar * by_ - ay_ * br) / det
            v[dst] = (ax_ * br - ar * bx_) / det
        for side, boundary, family, offset in ((1, left, "beta", 1), (2, right, "alpha", -1)):
            nodes = np.flatnonzero(kind == side)
            if nodes.size == 0:
                continue
            if boundary is None:
                raise NumericalError(f"no velocity condition for the boundary nodes of {name}", name)
            dst = base + nodes
            src = prev_base + (n_row[nodes] + offset - prev.n0) // 2
            cx, cy, rhs = relation(src, dst, family)
            if isinstance(boundary, SlipBoundary):
                wx, wy = boundary.direction
                t = rhs / (cx * wx + cy * wy)
                u[dst], v[dst] = t * wx, t * wy
                continue
            for j, d in enumerate(dst):  # one line node per row at most
                nx, ny = boundary.normals[boundary.count]
                boundary.count += 1
                up, vp = boundary.plus(x[d], y[d])
                boundary.plus_values.append((up, vp))
                # n . U = n . U+ (mass), and the arriving characteristic's relation
                det = cx[j] * ny - cy[j] * nx
                flux = nx * up + ny * vp
                u[d] = (rhs[j] * ny - cy[j] * flux) / det
                v[d] = (cx[j] * flux - rhs[j] * nx) / det
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
        raise NumericalError(f"non-finite velocity in {name}", name)
    return u, v
