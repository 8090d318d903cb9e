"""The hopper as the orchestration sees it: the material law of a problem and the half
hopper's boundaries (:class:`_Hopper`), shared by the stages of :mod:`granflow.silo`."""

from __future__ import annotations

import math

from ..physics import CoulombLaw
from ..problem import HopperProblem

#: At most this many generations in the net of one region.
MAX_GENERATIONS = 2_000_000
#: A node within this many top widths of the half container counts as inside it (:func:`_inside`).
KEEP_TOL = 1e-12


def _law(problem: HopperProblem, state: str | None = None) -> CoulombLaw:
    """The material law of the problem: plane strain for a wedge, axisymmetric for a cone (whose
    hoop stress depends on the state: the problem's, or ``state``)."""
    mat = problem.material
    if problem.geometry.conical:
        return CoulombLaw(mat.phi_rad, mat.unit_weight, geometry="axisymmetric",
                          state=problem.state if state is None else state)
    return CoulombLaw(mat.phi_rad, mat.unit_weight)


def _inside(geo, x, y):
    """Whether the points ``(x, y)`` lie in the half container of the geometry ``geo`` (between
    the axis and the wall, to :data:`KEEP_TOL` of the top width): the nodes of a net that a
    result keeps lie there."""
    tol = KEEP_TOL * geo.top_width
    return (y >= -tol) & (y <= geo.container.wall_y(x) + tol)


class _Hopper:
    """The boundaries of the half container next to one wall segment, as the orchestration sees
    them: read from its description as wall segments (:attr:`granflow.problem.Hopper.container`),
    the wall the segment ``segment`` (default: the last one, which reaches the outlet; a hopper's
    only one; ``0`` for the bin of a silo).  ``top_corner`` is the segment's upper end: the top
    corner under the top surface for the first segment, the joint with the segment above (the
    transition of a silo) for a later one.  ``bottom`` is the height of the section where the
    regions end (``x_out`` and the ``outlet`` line): the outlet's by default, the transition's
    for a bin solved alone."""

    def __init__(self, problem: HopperProblem, law: CoulombLaw, segment: int = -1, bottom: float | None = None):
        geo = problem.geometry
        self.geo = geo
        self.law = law
        self.container = container = geo.container
        self.index = index = segment % len(container.segments)
        self.segment = wall = container.segments[index]
        self.top_corner = tuple(wall.top)
        self.tan_w = math.tan(wall.half_angle)
        self.wall_up = wall.up
        self.wall_down = (-self.wall_up[0], -self.wall_up[1])
        self.wall_outward_normal = wall.outward_normal
        self.x_out = container.x_outlet if bottom is None else float(bottom)
        #: whether the section at ``x_out`` is the outlet (where forces and fluxes are integrated,
        #: so the nets must cover it), not the section where a bin solved alone ends
        self.ends_at_outlet = bottom is None
        #: the segment as :attr:`granflow.silo.solution.Region.segment` names it (-1: the last)
        self.region_segment = -1 if index == len(container.segments) - 1 else index
        self.lines = {
            "axis": ((0.0, 0.0), (1.0, 0.0)),
            "wall": wall.line,
            "outlet": ((self.x_out, 0.0), (0.0, 1.0)),
        }
        # the outward normal of the boundary above the segment's upper end: the top surface's
        # (up) or the segment's above
        above = container.segments[index - 1].outward_normal if index > 0 else 0.0
        self._above_normal = (math.cos(above), math.sin(above))

    def inside(self, vertex, name):
        """Test of the directions that enter the material from a vertex on boundary ``name``."""
        tol = 1e-12
        if name == "wall":
            x_top = self.top_corner[0]
            at_top = abs(vertex[0] - x_top) <= 1e-12 * x_top
            up, above = self.wall_up, self._above_normal
            return lambda d: ((up[0] * d[1] - up[1] * d[0] < -tol)
                              and (not at_top or d[0] * above[0] + d[1] * above[1] < -tol))
        return lambda d: d[1] > tol

    def downstream(self, name):
        return self.wall_down if name == "wall" else (-1.0, 0.0)

    def half_width(self, vertex, name):
        """The container's half-width at the height of a vertex on ``name``."""
        if name == "wall":
            return vertex[1]
        hopper = self.container.segments[-1]
        if vertex[0] <= hopper.top[0]:
            return vertex[0] * math.tan(hopper.half_angle)
        return float(self.container.wall_y(vertex[0]))
