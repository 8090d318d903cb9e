"""The hopper as the orchestration sees it: the material law of a problem and the half
hopper's boundaries (:class:`_Hopper`), shared by the stages of :mod:`granflow.silo`."""

from __future__ import annotations

import math

from ..physics import CoulombLaw
from ..problem import HopperProblem

#: At most this many generations in the net of one region.
MAX_GENERATIONS = 2_000_000


def _law(problem: HopperProblem) -> CoulombLaw:
    """The material law of the problem: plane strain for a wedge, axisymmetric for a cone."""
    mat = problem.material
    if problem.geometry.conical:
        return CoulombLaw(mat.phi_rad, mat.unit_weight, geometry="axisymmetric", state=problem.state)
    return CoulombLaw(mat.phi_rad, mat.unit_weight)


class _Hopper:
    """The boundaries of the half wedge hopper, as the orchestration sees them."""

    def __init__(self, problem: HopperProblem, law: CoulombLaw):
        geo = problem.geometry
        self.geo = geo
        self.law = law
        theta_w = geo.theta_w_rad
        self.tan_w = math.tan(theta_w)
        self.wall_up = (math.cos(theta_w), math.sin(theta_w))
        self.wall_down = (-self.wall_up[0], -self.wall_up[1])
        self.x_out = geo.x_outlet
        self.lines = {
            "axis": ((0.0, 0.0), (1.0, 0.0)),
            "wall": ((0.0, 0.0), self.wall_up),
            "outlet": ((self.x_out, 0.0), (0.0, 1.0)),
        }

    def inside(self, vertex, name):
        """Test of the directions that enter the material from a vertex on boundary ``name``."""
        tol = 1e-12
        if name == "wall":
            at_top = abs(vertex[0] - self.geo.x_top) <= 1e-12 * self.geo.x_top
            return lambda d: (self.wall_up[0] * d[1] - self.wall_up[1] * d[0] < -tol) and (not at_top or d[0] < -tol)
        return lambda d: d[1] > tol

    def downstream(self, name):
        return self.wall_down if name == "wall" else (-1.0, 0.0)

    def half_width(self, vertex, name):
        return vertex[1] if name == "wall" else vertex[0] * self.tan_w
