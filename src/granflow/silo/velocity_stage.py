"""The velocity stage: the double-shearing velocity of every region, from the inlet down
(discharge only), with the velocity jumps across the lines and the work rate at every node."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..net.interpolate import TriangulatedField
from ..physics import CoulombLaw
from ..problem import HopperProblem
from ..net.velocity import SlipBoundary
from .geometry import _Hopper, _inside
from .solution import LineVelocity, RegionVelocity, Solution


def _slip(name, hopper_lines):
    if name in ("axis", "wall"):
        return SlipBoundary(hopper_lines[name][1])
    return None


def _velocity(net, u, v, gradients, law: CoulombLaw, vertex=None) -> RegionVelocity:
    """A region's velocity ``(u, v)`` at its nodes with ``sigma : D`` and the deformation rate ``|D|``
    from the velocity ``gradients`` (:func:`granflow.net.velocity.march_velocity`), which are fitted at
    the nodes in the container only (NaN at the others: the part of a net beyond the wall's end, which
    no result keeps; there, next to a rough wall, the net's lines crowd the most).

    Plane: ``sigma : D = sxx u_x + syy v_y + sxy (u_y + v_x)``, ``|D|^2 = u_x^2 + v_y^2 +
    (u_y + v_x)^2 / 2``.  Axisymmetric: plus the hoop terms ``s_hoop v/y`` and ``(v/y)^2``, with
    the Haar-von Karman ``s_hoop`` and ``v/y -> v_y`` on the axis.
    """
    from ..physics import hoop_rate, hoop_stress, stress_power

    flat = net.flat()
    (ux, uy), (vx, vy) = gradients
    squares = ux ** 2 + vy ** 2 + 0.5 * (uy + vx) ** 2
    if law.axisymmetric:
        rate = hoop_rate(flat["y"], v, vy)
        work = stress_power(flat["p"], flat["psi"], law.phi, ux, uy, vx, vy, hoop_stress(flat["p"], law.phi, law.state),
                            rate)
        squares = squares + rate ** 2
    else:
        work = stress_power(flat["p"], flat["psi"], law.phi, ux, uy, vx, vy)
    return RegionVelocity(u, v, work, np.sqrt(squares), vertex)


def _solve_velocity(problem: HopperProblem, solution: Solution) -> Solution:
    """The double-shearing velocity in every region, from the inlet down (discharge only).

    Region 1 starts from the inlet: uniform descent at ``inlet_velocity`` under a flat top, the
    radial field ``u_r = -V F(theta)/F(0)`` on the radial top.  Each later region starts at its
    vertex from the velocity that slides along the boundary and carries the upstream normal
    velocity across the line, and its line nodes keep the normal velocity continuous while the
    tangential velocity jumps (the velocity discontinuities).

    In a cone the same march integrates the axisymmetric double-shearing relations
    (``march_velocity(..., axisymmetric=True)``: incompressibility with the hoop strain rate
    ``v/y``); the radial top's inlet is then the conical radial flow ``u_r ∝ F(theta)/r^2``,
    ``u_r = -V F(theta)/F(0)`` on the arc (:meth:`granflow.exact.RadialField.F`).
    """
    from ..net.velocity import march_velocity

    law = solution.law
    speed = problem.inlet_velocity
    first = solution.regions[0]
    hopper_lines = _Hopper(problem, law, first.segment).lines
    net = first.net
    row = slice(0, int(net.row_start[1]))
    if problem.top == "radial":
        theta = np.arctan2(net.y[row], net.x[row])
        u_r = -speed * solution.radial.F(theta)
        u0, v0 = u_r * np.cos(theta), u_r * np.sin(theta)
    else:
        u0, v0 = np.full(row.stop, -speed), np.zeros(row.stop)
    u, v, gradients = march_velocity(net, law.phi, u0, v0, _slip(first.left, hopper_lines),
                                     _slip(first.right, hopper_lines), name="region 1", axisymmetric=law.axisymmetric,
                                     gradients_at=_inside(problem.geometry, net.x, net.y))
    regions = [replace(first, velocity=_velocity(net, u, v, gradients, law))]
    lines = []
    for k, info in enumerate(solution.lines, start=2):
        region = solution.regions[k - 1]
        region, velocity = _region_velocity(law, _Hopper(problem, law, region.segment), k, info, region,
                                            regions[-1])
        regions.append(region)
        lines.append(replace(info, velocity=velocity))
    return replace(solution, regions=tuple(regions), lines=tuple(lines))


def _region_velocity(law, hopper, k, info, region, upstream):
    """Region ``k``'s velocity below its line ``info`` from the velocity of the region above it
    (``upstream``, already with its velocity), next to the wall segment of ``hopper`` (a
    :class:`~granflow.silo.geometry._Hopper`).  Returns ``(region, line velocity)``."""
    from ..net.velocity import JumpBoundary, march_velocity

    line = info.boundary
    plus = TriangulatedField(upstream.net, name=f"region {k - 1}", values=(upstream.velocity.u, upstream.velocity.v))
    nodes = line.nodes
    # the region's line nodes include those beyond a line's end at the outlet (line.beyond)
    normals = [(math.cos(n["eta"]), math.sin(n["eta"])) for n in nodes + line.beyond]
    weak = region.structure == "weak"  # the line is the characteristic from the vertex (its nodes m = 1, 2 ...)
    on_left = region.right == info.start_on if weak else region.left.startswith("line")
    boundary_name = region.right if on_left else region.left
    w = np.asarray(hopper.lines[boundary_name][1])
    # vertex velocity: along the boundary, with the upstream normal velocity across the line
    up_v = np.asarray(plus(*info.vertex))
    n0 = np.asarray(normals[0])
    t = float(n0 @ up_v) / float(n0 @ w)
    net = region.net
    first_row = slice(0, int(net.row_start[1]))
    flat = net.flat()
    side = 1 if on_left else 2
    kind = flat["kind"]
    if weak:
        # its nodes, interior nodes of the stress net (they are the upstream net's), are the line's
        # here: the normal velocity continuous across it, the tangential one may jump; the boundary
        # it reaches (its end_on) serves the nodes after them, from its last node (a vertex) on
        kind = kind.copy()
        ends = np.array([int(net.row_start[m + (0 if on_left else 1)]) - (0 if on_left else 1)
                         for m in range(1, len(nodes))])
        kind[ends] = side
        then = _slip(region.left if on_left else region.right, hopper.lines)
    jump = JumpBoundary(normals[1:], plus, then if weak else None, ends_on_then=weak and line.end_on is not None)
    slip = SlipBoundary(w)
    left, right = (jump, slip) if on_left else (slip, jump)
    u0, v0 = np.full(first_row.stop, t * w[0]), np.full(first_row.stop, t * w[1])
    # the seed's end on the line carries the upstream normal velocity there exactly
    end = 0 if on_left else -1
    up_end = np.asarray(plus(nodes[0]["x"], nodes[0]["y"]))
    correction = float(n0 @ (up_end - t * w))
    u0[end] += correction * n0[0]
    v0[end] += correction * n0[1]
    u, v, gradients = march_velocity(net, law.phi, u0, v0, left, right, name=f"region {k}",
                                     axisymmetric=law.axisymmetric, gradients_at=_inside(hopper.geo, net.x, net.y),
                                     kind=kind)
    upstream.net.release()
    # the side of the line the normal points to: toward the minus side if the seed's far end,
    # on the boundary, lies along it (below a weak vertex, the first boundary node after the vertex)
    far_node = first_row.stop - 1 if on_left else 0
    if weak:
        far_node = int(np.flatnonzero((kind == 3 - side) & (flat["m"] > 0))[0])
    far = (net.x[far_node], net.y[far_node])
    normal_into_minus = (far[0] - nodes[0]["x"]) * n0[0] + (far[1] - nodes[0]["y"]) * n0[1] > 0.0
    first_plus = plus(nodes[0]["x"], nodes[0]["y"])
    kept = len(nodes) - 1  # the line's own nodes after the first (not those beyond the outlet)
    u_plus = np.array([first_plus[0]] + [p[0] for p in jump.plus_values[:kept]])
    v_plus = np.array([first_plus[1]] + [p[1] for p in jump.plus_values[:kept]])
    line_nodes = np.flatnonzero((kind == side) & (flat["m"] > 0))
    first_node = np.flatnonzero(flat["m"] == 0)[0 if on_left else -1]
    order = np.concatenate([[first_node], line_nodes[:kept]])
    velocity = _velocity(net, u, v, gradients, law, (t * w[0], t * w[1]))
    return (replace(region, velocity=velocity),
            LineVelocity(bool(normal_into_minus), u_plus, v_plus, u[order], v[order]))
