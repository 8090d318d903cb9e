"""The flat-top hopper: the top region, then the loop over the vertices, each starting a line
and the region below it, down to the outlet (or the top region alone, or one fan net)."""

from __future__ import annotations

import math

import numpy as np

from .. import exact
from ..errors import (CharacteristicCurveError, ConvergenceError, CrossingCharacteristicsError, NumericalError,
                      ParameterError)
from ..net import CauchyData, DiscontinuityBoundary, LineBoundary, march
from ..net.corner import corner_region_net
from ..net.interpolate import TriangulatedField
from ..physics import Wall, axis_psi, corner_transition, normalise_state, vertex_jump
from ..problem import HopperProblem
from .diagnosis import _march_line_region
from .geometry import MAX_GENERATIONS, _Hopper, _law
from .solution import Line, Region, Solution, WallVertexState
from .vertices import _refine_after, _rough_wall_region, _top_corner_fan, _vertex_seed, _weak_vertex_region

#: At most this many regions (lines reflecting between wall and axis) before giving up.
MAX_REGIONS = 400
#: The corner region of a (nearly) fully rough wall under a free surface is traced in the exact
#: corner field (:mod:`granflow.net.corner`) from a seed of this many times ``resolution`` intervals:
#: its net is coarse in the layer at the wall, where the alpha lines crowd (without it the
#: region's velocity, and the plus side it gives the next line, lag far behind the rest).
TRACE_REFINE = 8
#: ... and its distance from the vertex is divided by the refinement to this power, by at most
#: :data:`MAX_SEED_CLOSER` (a seed at 1e-8 of the half-width keeps eight digits of its offsets
#: from the vertex; at 4e-9, refinement 16, the net folded at its 26th generation).
SEED_CLOSER = 2
MAX_SEED_CLOSER = 100.0
#: A discharge wall whose alpha lines meet it at less than this angle (a fully rough wall: 0; an
#: ordinary one as ``phi_w -> phi``, about ``sqrt(phi - phi_w)``) has a free-surface corner region
#: traced in its exact corner field: the marched wall node, where an alpha chord meets the wall at
#: that angle, loses accuracy like its inverse (the march solves up to ``phi_w`` = 29.5 deg at phi =
#: 30, theta_w = 23, 5.2 deg; at 29.9 deg, 2.3, its corner region folds).
TRACE_GRAZING_DEG = 5.0
#: A line reaching the axis within this many degrees of the axis ``psi`` starts no new line: the
#: region below continues across the characteristic from the vertex (:func:`_weak_vertex_region`),
#: unless that region's net folds.  Replacing the line changes the states by O(jump^3) and moves
#: the jump by O(jump) in angle (1e-6 of the wall pressure at 0.1 deg, far below the
#: discretisation error), but the net takes a compressive jump ``Delta`` in one cell of width
#: ``h``, whose characteristics converge and cross after about ``h / Delta``: the bound keeps that
#: beyond the region up to resolution 96 (0.155 deg at theta_w = 11.57, phi = 22.18, phi_w = 10.18,
#: 1000 Pa solved at 12 and 24 and folded at 48 and 96; 0.058 deg solves at 96).
WEAK_JUMP_DEG = 0.1
#: A line from a vertex (wall or axis, wedge only) whose jump is below this many degrees and whose
#: region fails on the finest seed (:data:`granflow.silo.vertices.MAX_SEED_INTERVALS`) is replaced by
#: the characteristic from the vertex, as a weak axis vertex is (:func:`_weak_vertex_region`).  Such a
#: line lies within half its jump of a characteristic; its nodes are where the region's
#: characteristics reach it, spaced like the distance from the vertex over the seed's intervals (the
#: vertex net is self-similar), and they must be close enough that the line turns by less than its
#: margin from one to the next: where the characteristics above it bend (2 rad/m at theta_w = 10.5,
#: phi = 44.05, phi_w = 13.89, 1 kPa, a 0.18 deg line at its region 20), that is a step of 0.6 mm,
#: about 0.3 % of the distance, more than 768 intervals give (the line failed 0.15 m from its
#: vertex with 384, 1.4 % steps turning by 3.3 times its 0.082 deg margin).  The replacement
#: changes the states by O(jump^3) (4e-8 at 0.2 deg) and moves the jump by half the jump times its
#: path; spreading the jump over the characteristic's first step (``vertices.WEAK_SPREAD``) moves
#: the wall stress next to it by about 2e-4, the discretisation error between resolutions 12 and 96
#: at the outlet (docs/solvable_domain.md).
WEAK_LINE_DEG = 0.2


def _solve_flat_top(problem: HopperProblem) -> Solution:
    """The flat-top hopper: Rankine region below the top, then regions joined by discontinuities.

    Region 1 is marched from the Cauchy data of the top surface with the axis condition.  At
    each vertex (the top corner, then every point where a line meets the axis or the wall) the
    corner criterion decides between a fan and a discontinuity; a discontinuity leaves the
    vertex at the angle joining the two local states, and the region below it is marched
    outward from a seed segment next to the vertex, with the line as one boundary (its plus side
    read from the region above) and the wall or axis as the other.  Where the line meets the
    other boundary the next vertex is, until a line reaches the outlet section or the region
    reaching the outlet has no further line.  A fully rough wall (``phi_w >= phi``) is an alpha
    line: a loaded wall vertex then starts a Goursat region at the vertex node itself
    (:func:`_rough_wall_region`) instead of a seed.  At the top corner the criterion may also find
    a fan (:func:`_top_corner_fan`) or no characteristic of the top state entering the material,
    where the wall lies in the top region's domain of determinacy (:func:`_top_state_to_wall`).
    A weak line (:data:`WEAK_JUMP_DEG` at a filling axis vertex; :data:`WEAK_LINE_DEG` where its
    region fails on the finest seed) is replaced by the characteristic from its vertex, the region
    below it going on to the outlet (:func:`_weak_vertex_region`).
    """
    law = _law(problem)
    q0 = problem.surcharge
    if law.unit_weight == 0.0 and q0 == 0.0:
        raise ParameterError("surcharge", "a weightless run (density 0 or g 0) needs a surcharge > 0: "
                             "nothing loads the material")
    if problem.geometry.has_bin:
        from .bin import _solve_silo

        return _solve_silo(problem, law)
    top = _FlatTop(problem, law)
    hopper, boundaries, boundary_psi, n = top.hopper, top.boundaries, top.boundary_psi, top.n
    p_top, psi_top = top.p_top, top.psi_top
    data, kind, family = top.surface()
    if kind == "fan":
        return _top_corner_fan(law, hopper, data, boundaries, boundary_psi, family, n)
    if kind == "determinate" and _friction_admits(law, hopper, p_top or 1.0, psi_top):
        return _top_state_to_wall(law, hopper, data, boundaries, psi_top, n)
    return _lines_from_the_top_corner(top, data)


def _lines_from_the_top_corner(top, data) -> Solution:
    """Region 1 marched from the top surface's data ``data`` with the axis, and the regions below
    the line that the top corner starts (:func:`_vertex_loop`), down to ``top.hopper.x_out``."""
    law, hopper, boundaries = top.law, top.hopper, top.boundaries
    left, right = (None, boundaries["axis"]) if data.reversed else (boundaries["axis"], None)
    net = march(law, data.orientation, data.row(not data.reversed, data.reversed), left=left, right=right,
                stop_below=hopper.x_out, max_generations=MAX_GENERATIONS, name="region 1")
    regions = [Region(net, left.name if left else "none", right.name if right else "none", data.orientation,
                      segment=hopper.region_segment)]
    lines, wall_vertex_states = _vertex_loop(top, regions, hopper.top_corner, (top.p_top, top.psi_top))
    return Solution(law, tuple(regions), tuple(lines), top.boundary_psi["wall"], tuple(wall_vertex_states))


class _FlatTop:
    """What every vertex of a flat-top hopper needs: the law, the top (Rankine) state, the wall
    and axis as boundaries with their ``psi``, the resolution and the surcharge; next to the wall
    segment ``segment`` (:class:`_Hopper`: the last, the hopper's, by default, its regions ending
    at ``bottom``, the outlet by default) in the state ``state`` (the problem's by default)."""

    def __init__(self, problem: HopperProblem, law, segment=-1, state=None, bottom=None):
        self.geo = problem.geometry
        self.law = law
        hopper = self.hopper = _Hopper(problem, law, segment, bottom)
        state = self.state = problem.state if state is None else state
        self.q0 = problem.surcharge
        self.n = problem.resolution
        self.psi_top = psi_top = float(exact.rankine_psi(state))
        x_top = hopper.top_corner[0]
        self.p_top = float(exact.rankine_p(x_top, x_top, self.q0, law.phi, law.unit_weight, state))
        segment = hopper.segment  # the wall's state from its segment's normal and friction
        wall = Wall(segment.outward_normal, law.phi, segment.phi_w_rad)
        self.boundary_psi = boundary_psi = {
            "wall": float(wall.psi(state, psi_top)),
            "axis": axis_psi(state, psi_top),
        }
        self.boundaries = {name: LineBoundary(*hopper.lines[name], boundary_psi[name], name=name)
                           for name in ("axis", "wall")}
        # phi_w >= phi: a fully rough wall, itself an alpha line (the traction ratio on it is tan(phi):
        # the material shears along it)
        self.rough = wall.rough

    def surface(self):
        """The top surface's Cauchy data (the top state, from the axis to the top corner) and the
        corner criterion at the top corner: ``(data, kind, family)`` of
        :func:`granflow.physics.corner_transition`."""
        law, hopper = self.law, self.hopper
        corner = hopper.top_corner
        y = np.linspace(0.0, corner[1], self.n + 1)
        x = np.full_like(y, corner[0])
        data = CauchyData(law, x, y, np.full_like(y, self.p_top), np.full_like(y, self.psi_top),
                          downstream=(-1.0, 0.0), where="top surface, region 1")
        kind, family = corner_transition(self.psi_top, self.boundary_psi["wall"], hopper.downstream("wall"),
                                         hopper.inside(corner, "wall"), law.phi, data.orientation)
        return data, kind, family


def _vertex_loop(top, regions, vertex, plus_state, first="corner"):
    """The regions below the vertices, from the top corner ``vertex`` (plus state ``plus_state``,
    the last region of ``regions`` above it) down: appended to ``regions``.  ``first`` names
    the first vertex (``corner``; ``transition`` for the joint of a silo's wall).

    Returns ``(lines, wall_vertex_states)``.
    """
    law, hopper, boundary_psi = top.law, top.hopper, top.boundary_psi
    lines = []
    on = "wall"
    plus_net, plus_orientation = regions[-1].net, regions[-1].orientation
    wall_vertex_states = []
    refine = 1  # the vertex seeds' refinement, doubled where a region's line needed it (_refine_after)
    for k in range(2, MAX_REGIONS + 2):
        name = f"region {k}"
        inside = hopper.inside(vertex, on)
        psi_b = boundary_psi[on]
        kind, _ = corner_transition(plus_state[1], psi_b, hopper.downstream(on), inside, law.phi, plus_orientation)
        # a weak jump or fan: the region continues across the characteristic from the vertex
        # (a filling wedge only: the discharge velocity march knows no such boundary, and the
        # cone's axis vertex is untried)
        if (on == "axis" and normalise_state(top.state) == "active" and not law.axisymmetric
                and abs(psi_b - plus_state[1]) < math.radians(WEAK_JUMP_DEG)):
            weak = _weak_vertex_region(law, hopper, plus_net, regions[-1], vertex, plus_state, psi_b,
                                       top.boundaries, top.n, name)
            if weak is not None:
                plus_net.release()
                regions.append(weak[0])
                lines.append(Line(weak[1], on, vertex, weak_jump=psi_b - plus_state[1]))
                break
        if kind == "fan":
            raise NumericalError(f"the boundary data at the vertex of {name} demand a centred fan, "
                                 "which the hopper orchestration does not build", name, vertex)
        if kind == "none":
            raise NumericalError(f"the state at the vertex of {name} already satisfies the {on} condition; "
                                 "no line starts there", name, vertex)
        jump = vertex_jump(plus_state[1], psi_b, law.phi, inside, plus_orientation, name, vertex)
        try:
            net, line, orientation, left, right, traced, refine = _vertex_region(
                top, k, vertex, on, plus_net, plus_orientation, plus_state, jump, refine, wall_vertex_states)
        except NumericalError as exc:
            weak = _unresolved_weak_line(top, exc, regions[-1], vertex, on, plus_state, name)
            if weak is None:
                raise
            plus_net.release()
            if wall_vertex_states and wall_vertex_states[-1].region == k:
                wall_vertex_states.pop()  # (the failed region's; the weak region's vertex node is its first wall point)
            if on == "wall":
                wall_vertex_states.append(WallVertexState(vertex[0], vertex[1], k, float(weak[0].net.p[0]), psi_b))
            regions.append(weak[0])
            lines.append(Line(weak[1], on, vertex, weak_jump=psi_b - plus_state[1]))
            break
        line.plus = None  # the line is done: drop its reader of the upstream region
        plus_net.release()
        regions.append(Region(net, left.name, right.name, orientation, "traced" if traced else "marched",
                              segment=hopper.region_segment))
        lines.append(Line(line, first if k == 2 else on, vertex, line.seed_refinement))
        if line.end_on in ("axis", "wall"):
            end = line.nodes[-1]
            vertex, on = (end["x"], end["y"]), line.end_on
            plus_net, plus_orientation = net, orientation
            plus_state = (end["p_minus"], end["psi_minus"])
            continue
        break
    else:
        raise NumericalError(f"more than {MAX_REGIONS} regions before the outlet", f"region {MAX_REGIONS + 1}")
    return lines, wall_vertex_states


def _unresolved_weak_line(top, exc, upstream, vertex, on, plus_state, name):
    """The weak vertex region (:func:`_weak_vertex_region`) in place of a region whose line failed
    with ``exc`` on its finest seed, if the line is weaker than :data:`WEAK_LINE_DEG` (a wedge,
    not at a named limit, the failure the region's own; not at a fully rough wall, itself a
    characteristic); else ``None``."""
    psi_b = top.boundary_psi[on]
    if (top.law.axisymmetric or (on == "wall" and top.rough) or exc.limit is not None
            or (exc.where or "").split(",")[0] != name
            or not abs(psi_b - plus_state[1]) < math.radians(WEAK_LINE_DEG)):
        return None
    return _weak_vertex_region(top.law, top.hopper, upstream.net, upstream, vertex, plus_state, psi_b,
                               top.boundaries, top.n, name, on)


def _vertex_region(top, k, vertex, on, plus_net, plus_orientation, plus_state, jump, refine, wall_vertex_states):
    """Region ``k`` below a vertex on ``on`` whose line leaves with the vertex jump ``jump``
    (``ratio, eta, d_line``): Goursat at a loaded fully rough wall vertex, traced in the corner
    field, or marched from a seed (:func:`_marched_vertex_region`).  The vertex state of a wall
    region is appended to ``wall_vertex_states``.

    Returns ``(net, line, orientation, left, right, traced, refine)``.
    """
    law, hopper, state, n = top.law, top.hopper, top.state, top.n
    name = f"region {k}"
    psi_b = top.boundary_psi[on]
    ratio, eta, d_line = jump
    traced = False  # the corner region traced in its exact corner field (granflow.net.corner)
    p_minus = ratio * plus_state[0]
    if on == "wall" and top.rough and plus_state[0] > 0.0:
        # a fully rough wall: the region is a Goursat problem marched from the vertex
        net, line, orientation, left, right = _rough_wall_region(
            law, hopper, vertex, TriangulatedField(plus_net, name=f"region {k - 1}"), plus_state,
            plus_orientation, ratio, eta, d_line, psi_b, n, name, f"line {k - 1}")
        wall_vertex_states.append(WallVertexState(vertex[0], vertex[1], k, p_minus, psi_b))
        return net, line, orientation, left, right, traced, refine
    corner_field = None
    if plus_state[0] == 0.0:
        # A free surface: p vanishes at the corner and the wall region is self-similar.
        corner_field = exact.free_surface_corner(top.hopper.segment.half_angle, law.phi, psi_b, state,
                                                 math.atan2(d_line[1], d_line[0]))
        d_line = (math.cos(corner_field.theta_line), math.sin(corner_field.theta_line))
        eta = corner_field.theta_line + 0.5 * math.pi
    traced = (corner_field is not None and on == "wall" and not law.axisymmetric
              and normalise_state(state) == "passive"
              and _grazing_angle(law, hopper, psi_b) < math.radians(TRACE_GRAZING_DEG))
    if on == "wall":  # the vertex state of a wall region is the wall's first point
        singular = plus_state[0] == 0.0
        wall_vertex_states.append(WallVertexState(vertex[0], vertex[1], k, 0.0 if singular else p_minus, psi_b))
    plus = TriangulatedField(plus_net, name=f"region {k - 1}")
    ends = [(end, *hopper.lines[end]) for end in ("axis", "wall", "outlet") if end != on]
    boundary = top.boundaries[on]
    seed = (vertex, on, p_minus, psi_b, d_line, eta, plus_orientation)
    if traced:
        data, first = _vertex_seed(law, hopper, plus, *seed, top.q0, n * TRACE_REFINE, name, corner_field, top.rough)
        # A (nearly) fully rough wall under a free surface: the wall is (nearly) the envelope
        # of the arriving alpha lines (a square-root layer), where marched wall nodes are
        # ill-conditioned; the region is exactly the corner field in a wedge: traced in it.
        net, line = corner_region_net(law, corner_field, vertex, data, plus, plus_orientation, ends,
                                      hopper.x_out, name, f"line {k - 1}", max_generations=MAX_GENERATIONS)
        return net, line, data.orientation, line, boundary, traced, refine
    net, line, orientation, left, right, refine = _marched_vertex_region(top, k, plus, seed, corner_field, ends,
                                                                         boundary, refine)
    return net, line, orientation, left, right, traced, refine


def _marched_vertex_region(top, k, plus, seed, corner_field, ends, boundary, refine):
    """Region ``k`` marched from a seed next to its vertex (``seed``: the arguments of
    :func:`_vertex_seed` from the vertex to the plus orientation), on a seed twice as fine after
    each failure that :func:`_refine_after` admits.

    Returns ``(net, line, orientation, left, right, refine)``.
    """
    law, hopper, n = top.law, top.hopper, top.n
    name = f"region {k}"
    on, plus_orientation = seed[1], seed[-1]
    # a fully rough cone under a free surface folds in the corner field's envelope layer
    limit = "cone_rough_free_surface" if law.axisymmetric and top.rough and corner_field is not None else None
    while True:
        data, first = _vertex_seed(law, hopper, plus, *seed, top.q0, n * refine, name, corner_field, top.rough,
                                   closer=min(refine ** SEED_CLOSER, MAX_SEED_CLOSER))
        line = DiscontinuityBoundary(plus, first, ends, plus_orientation, name=f"line {k - 1}",
                                     through=("outlet",))
        left, right = (line, boundary) if data.reversed else (boundary, line)
        # the region ends below the outlet once its line has reached a boundary or the outlet
        try:
            net = _march_line_region(law, data.orientation, data.row(True, True), left, right, hopper,
                                     name, line if on == "wall" else None, limit)
            break
        except (ConvergenceError, CrossingCharacteristicsError, CharacteristicCurveError) as exc:
            if not _refine_after(exc, name, n * refine, limit):
                raise
            refine *= 2
    line.seed_refinement = refine
    return net, line, data.orientation, left, right, refine


def _friction_admits(law, hopper, p, psi):
    """True if the state ``(p, psi)`` meets the wall's Coulomb friction as an inequality.

    The wall's friction on the material must act up the wall and be at most
    ``sigma_n tan(phi_w)`` (``phi_w`` replaced by ``phi`` on a fully rough wall), to round-off.
    """
    segment = hopper.segment
    wall = Wall(segment.outward_normal, law.phi, segment.phi_w_rad)
    sigma_n, tau = wall.tractions(p, psi)
    mu = math.tan(wall.friction)
    return bool(sigma_n > 0.0 and -1e-12 * sigma_n <= tau <= (mu + 1e-12) * sigma_n)


def _top_state_to_wall(law, hopper, data, boundaries, psi_top, n):
    """The top region when the wall lies in its domain of determinacy: one region, no line.

    When no characteristic of the top state enters the material at the top corner
    (``corner_transition`` gives ``"determinate"``: in the filling state for
    ``theta_w > pi/4 - phi/2``, where the top state's alpha line from the corner,
    ``pi/4 - phi/2`` from the vertical, runs outside the wall), both families arrive at the wall
    from the top surface: the top data and the axis determine the whole wedge, and the wall's
    condition cannot be imposed.  The field is then the top region's own (the Rankine state),
    which is statically admissible where it meets the wall's friction as an inequality
    (:func:`_friction_admits`): always on a fully rough wall; on a wall with ``phi_w < phi``
    when ``phi_w`` is at least the friction angle the top state mobilises on the wall (below it
    the line from the corner exists, turning onto the wall as ``phi_w`` rises to that angle).
    The region is marched from the top data with the axis and no corner-side boundary (it
    ends on the corner's characteristic, outside the wall, and is cut at the wall on output);
    the wall's values are read off the net at points spaced as the top data.
    """
    left, right = (None, boundaries["axis"]) if data.reversed else (boundaries["axis"], None)
    net = march(law, data.orientation, data.row(not data.reversed, data.reversed), left=left, right=right,
                stop_below=hopper.x_out, max_generations=MAX_GENERATIONS, name="region 1")
    wx, wy, wp, wpsi = _wall_read_off(hopper, net, n)
    names = ("wall", "axis") if data.reversed else ("axis", "wall")
    region = Region(net, names[0] if left else "none", names[1] if right else "none", data.orientation,
                    "top_state_to_wall")
    return Solution(law, (region,), wall_psi=psi_top,
                    wall_points={"x": wx, "y": wy, "p": wp, "psi": wpsi, "region": np.ones(wx.size, dtype=np.int64)})


def _wall_read_off(hopper, net, n):
    """The wall of ``hopper`` from its segment's top down to the outlet, at ``n`` points per
    half-width of the top (at least 2 intervals), and ``p, psi`` there read off ``net`` (region 1):
    ``(x, y, p, psi)``, the segment's top first.  The wall of a region in whose domain of
    determinacy the wall lies."""
    top = hopper.top_corner
    length = math.hypot(top[0] - hopper.x_out, top[1] - hopper.container.outlet_corner[1])
    s = np.linspace(0.0, length, max(2, math.ceil(length * n / top[1])) + 1)
    wx, wy = top[0] + s * hopper.wall_down[0], top[1] + s * hopper.wall_down[1]
    wp, wpsi = TriangulatedField(net, name="region 1").many(wx, wy)
    return wx, wy, wp, wpsi


def _grazing_angle(law, hopper, psi_w):
    """The angle (radians) between the wall and the alpha lines of the wall state ``psi_w``."""
    chi = (math.cos(psi_w - law.eps), math.sin(psi_w - law.eps))
    down = hopper.wall_down
    return math.asin(min(1.0, abs(chi[0] * down[1] - chi[1] * down[0])))
