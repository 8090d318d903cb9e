"""The velocity stage: the double-shearing velocity of every region, from the inlet down
(discharge only), with the velocity jumps across the lines and the work rate at every node."""

from __future__ import annotations

import math

import numpy as np

from ..interpolate import TriangulatedField
from ..physics import CoulombLaw
from ..problem import HopperProblem
from ..velocity import SlipBoundary
from .geometry import _Hopper


def _slip(name, hopper_lines):
    if name in ("axis", "wall"):
        return SlipBoundary(hopper_lines[name][1])
    return None


def _work_rate(region: dict, law: CoulombLaw) -> None:
    """``sigma : D`` and the deformation rate ``|D|`` at every node of a region.

    Plane: ``sigma : D = sxx u_x + syy v_y + sxy (u_y + v_x)``, ``|D|^2 = u_x^2 + v_y^2 +
    (u_y + v_x)^2 / 2``.  Axisymmetric: plus the hoop terms ``s_hoop v/y`` and ``(v/y)^2``, with
    the Haar-von Karman ``s_hoop`` and ``v/y -> v_y`` on the axis.
    """
    from ..physics import hoop_rate, hoop_stress, stress_power
    from ..velocity import node_gradient

    net = region["net"]
    flat = net.flat()
    (ux, uy), (vx, vy) = node_gradient(net, region["u"], region["v"])
    squares = ux ** 2 + vy ** 2 + 0.5 * (uy + vx) ** 2
    if law.axisymmetric:
        rate = hoop_rate(flat["y"], region["v"], vy)
        region["work_rate"] = stress_power(flat["p"], flat["psi"], law.phi, ux, uy, vx, vy,
                                           hoop_stress(flat["p"], law.phi, law.state), rate)
        squares = squares + rate ** 2
    else:
        region["work_rate"] = stress_power(flat["p"], flat["psi"], law.phi, ux, uy, vx, vy)
    region["strain_rate"] = np.sqrt(squares)


def _solve_velocity(problem: HopperProblem, solution: dict) -> None:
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
    from ..velocity import JumpBoundary, march_velocity

    law = solution["law"]
    speed = problem.inlet_velocity
    hopper_lines = _Hopper(problem, law).lines
    regions = solution["regions"]
    first = regions[0]
    net = first["net"]
    row = slice(0, int(net.row_start[1]))
    if problem.top == "radial":
        theta = np.arctan2(net.y[row], net.x[row])
        u_r = -speed * solution["radial"].F(theta)
        u0, v0 = u_r * np.cos(theta), u_r * np.sin(theta)
    else:
        u0, v0 = np.full(row.stop, -speed), np.zeros(row.stop)
    first["u"], first["v"] = march_velocity(first["net"], law.phi, u0, v0, _slip(first["left"], hopper_lines),
                                            _slip(first["right"], hopper_lines), name="region 1",
                                            axisymmetric=law.axisymmetric)
    _work_rate(first, law)
    for k, info in enumerate(solution.get("lines", []), start=2):
        line, region, upstream = info["line"], regions[k - 1], regions[k - 2]
        plus = TriangulatedField(upstream["net"], name=f"region {k - 1}", values=(upstream["u"], upstream["v"]))
        nodes = line.nodes
        # the region's line nodes include those beyond a line's end at the outlet (line.beyond)
        normals = [(math.cos(n["eta"]), math.sin(n["eta"])) for n in nodes + line.beyond]
        on_left = region["left"].startswith("line")
        boundary_name = region["right"] if on_left else region["left"]
        w = np.asarray(hopper_lines[boundary_name][1])
        # vertex velocity: along the boundary, with the upstream normal velocity across the line
        up_v = np.asarray(plus(*info["vertex"]))
        n0 = np.asarray(normals[0])
        t = float(n0 @ up_v) / float(n0 @ w)
        net = region["net"]
        first_row = slice(0, int(net.row_start[1]))
        jump = JumpBoundary(normals[1:], plus)
        slip = SlipBoundary(w)
        left, right = (jump, slip) if on_left else (slip, jump)
        u0, v0 = np.full(first_row.stop, t * w[0]), np.full(first_row.stop, t * w[1])
        # the seed's end on the line carries the upstream normal velocity there exactly
        end = 0 if on_left else -1
        up_end = np.asarray(plus(nodes[0]["x"], nodes[0]["y"]))
        correction = float(n0 @ (up_end - t * w))
        u0[end] += correction * n0[0]
        v0[end] += correction * n0[1]
        region["u"], region["v"] = march_velocity(region["net"], law.phi, u0, v0, left, right, name=f"region {k}",
                                                  axisymmetric=law.axisymmetric)
        upstream["net"].release()
        _work_rate(region, law)
        region["vertex_velocity"] = (t * w[0], t * w[1])
        # the side of the line the normal points to: toward the minus side if the seed's far end,
        # on the boundary, lies along it
        far_node = first_row.stop - 1 if on_left else 0
        far = (net.x[far_node], net.y[far_node])
        info["normal_into_minus"] = (far[0] - nodes[0]["x"]) * n0[0] + (far[1] - nodes[0]["y"]) * n0[1] > 0.0
        first_plus = plus(nodes[0]["x"], nodes[0]["y"])
        kept = len(nodes) - 1  # the line's own nodes after the first (not those beyond the outlet)
        info["u_plus"] = np.array([first_plus[0]] + [p[0] for p in jump.plus_values[:kept]])
        info["v_plus"] = np.array([first_plus[1]] + [p[1] for p in jump.plus_values[:kept]])
        flat = region["net"].flat()
        side = 1 if on_left else 2
        line_nodes = np.flatnonzero((flat["kind"] == side) & (flat["m"] > 0))
        first_node = np.flatnonzero(flat["m"] == 0)[0 if on_left else -1]
        order = np.concatenate([[first_node], line_nodes[:kept]])
        info["u_minus"], info["v_minus"] = region["u"][order], region["v"][order]
