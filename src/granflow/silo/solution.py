"""The state passed between the stages of a solve (stress, velocity, assembly), as immutable
dataclasses: each stage returns new objects (``dataclasses.replace``) instead of changing the
ones it was given.

A :class:`Solution` holds the regions (each a characteristic net with the names of its two
boundaries) and the lines between them, in order from the top: line ``k`` (1-based) separates
region ``k`` (its plus side, upstream) from region ``k + 1`` (its minus side).  The velocity
stage adds a :class:`RegionVelocity` to every region and a :class:`LineVelocity` to every line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..net import DiscontinuityBoundary, Net
from ..physics import CoulombLaw

#: Codes of the ``boundary`` array of ``field.npz``: which boundary a node lies on.
BOUNDARY_CODES = {"axis": 1, "wall": 2, "line": 3}


@dataclass(frozen=True)
class RegionVelocity:
    """The double-shearing velocity of a region at its nodes (flat order of the net), with the
    work rate ``sigma : D`` and the deformation rate ``|D|``; ``vertex`` is the velocity the
    region starts with at its vertex (``None`` for the top region)."""

    u: np.ndarray
    v: np.ndarray
    work_rate: np.ndarray
    strain_rate: np.ndarray
    vertex: tuple | None = None


@dataclass(frozen=True)
class Region:
    """One region: its net, the names of its left and right boundaries (``"axis"``, ``"wall"``,
    ``"line k"`` or ``"none"``) and the orientation of its net.

    ``structure`` says how it was built: ``"marched"`` (from Cauchy data or a vertex seed),
    ``"traced"`` (in the exact corner field of a free-surface corner, :mod:`granflow.net.corner`),
    ``"top_state_to_wall"`` (the top region alone, the wall in its domain of determinacy),
    ``"weak"`` (below a weak vertex, across the characteristic that replaces its line:
    :func:`granflow.silo.vertices._weak_vertex_region`),
    ``"top_corner_fan"`` (the top region with a centred fan at the top corner: ``fan`` holds its
    ``rays``, ``psi_from`` and ``psi_to``), ``"radial"`` (the radial top's single region) or
    ``"deep"`` (the bin of a silo under the deep top: its exact field as Cauchy data).
    ``segment`` is the index of the wall segment its ``"wall"`` boundary lies on
    (:attr:`granflow.problem.Container.segments`; ``-1``, the last, the hopper's).
    """

    net: Net
    left: str
    right: str
    orientation: tuple = (-1.0, -1.0)
    structure: str = "marched"
    fan: dict | None = None
    velocity: RegionVelocity | None = None
    segment: int = -1

    @property
    def traced_in_corner_field(self) -> bool:
        return self.structure == "traced"

    @property
    def line_side(self) -> str | None:
        """``"left"`` or ``"right"``: the side on which the region's line bounds it, or ``None``."""
        if self.right.startswith("line"):
            return "right"
        return "left" if self.left.startswith("line") else None


@dataclass(frozen=True)
class LineVelocity:
    """The velocity on both sides of a line at its nodes: ``u_plus, v_plus`` read from the region
    above, ``u_minus, v_minus`` the region below's; ``normal_into_minus`` says whether the line's
    normal (angle ``eta``) points to its minus side."""

    normal_into_minus: bool
    u_plus: np.ndarray
    v_plus: np.ndarray
    u_minus: np.ndarray
    v_minus: np.ndarray


@dataclass(frozen=True)
class Line:
    """A stress discontinuity: its nodes (``boundary``, the line as the region below saw it), the
    boundary it starts on (``"corner"``, ``"transition"`` (the joint of a silo's wall), ``"axis"``
    or ``"wall"``) and its vertex.  A line within
    a fraction of a degree of a characteristic replaced by the characteristic has ``weak_jump``
    (radians); ``seed_refinement`` is how many times finer than the resolution the seed of the
    region below was."""

    boundary: DiscontinuityBoundary
    start_on: str
    vertex: tuple
    seed_refinement: int = 1
    weak_jump: float | None = None
    velocity: LineVelocity | None = None


@dataclass(frozen=True)
class WallVertexState:
    """The state at a wall vertex, the first wall point of region ``region``."""

    x: float
    y: float
    region: int
    p: float
    psi: float


@dataclass(frozen=True)
class Solution:
    """Everything the stages of a solve hand on: the material law, the regions and lines from the
    top down, the wall's ``psi``, the states at the wall vertices, the wall's values where they
    are read off a net (``wall_points``, the top state reaching the wall), the radial top's field
    and arc radius, and the times (``runtime_s`` of the solve, ``compile_s`` of numba's compiling).
    A silo adds ``segment_psi``, the wall's ``psi`` on each wall segment from the top (the last one
    is ``wall_psi``), and ``transition``, the summary's entry of the transition.  The radial top's
    ``arc_refinement`` is how many times finer than the resolution its arc was (after a fold)."""

    law: CoulombLaw
    regions: tuple
    lines: tuple = ()
    wall_psi: float = math.nan
    wall_vertex_states: tuple = ()
    wall_points: dict | None = None
    radial: object = None
    radius: float | None = None
    runtime_s: float = 0.0
    compile_s: float = 0.0
    segment_psi: tuple = ()
    transition: dict | None = None
    arc_refinement: int = 1

    def wall_psi_on(self, index) -> np.ndarray:
        """The wall's ``psi`` on the segments of index ``index`` (an array of
        :meth:`granflow.problem.Container.segment_index`)."""
        psis = np.asarray(self.segment_psi or (self.wall_psi,), dtype=float)
        return psis[np.minimum(np.asarray(index), psis.size - 1)]

    @property
    def with_velocity(self) -> bool:
        return all(region.velocity is not None for region in self.regions)


def _boundary_codes(info, flat):
    """The :data:`BOUNDARY_CODES` of a region's nodes (0 inside), from its two boundaries' names."""
    codes = np.zeros(3, dtype=np.int8)
    codes[1] = BOUNDARY_CODES.get(info.left, BOUNDARY_CODES["line"] if info.left.startswith("line") else 0)
    codes[2] = BOUNDARY_CODES.get(info.right, BOUNDARY_CODES["line"] if info.right.startswith("line") else 0)
    boundary = codes[flat["kind"]]
    if info.structure in ("radial", "deep"):
        # The last data point of the arc or of the deep top (the first row) is the top corner, on the wall.
        boundary[int(np.argmax(flat["y"][:info.net.row_start[1]]))] = BOUNDARY_CODES["wall"]
    return boundary
