"""The whole silo: a bin of vertical walls above the hopper (a wall of two segments).

The bin is solved first, as a hopper's top region is: from the top surface down, next to the
bin's wall (:class:`~granflow.silo.geometry._Hopper` of segment 0).  Its net is marched past the
transition and read as the plus side of what leaves the transition vertex ``T`` (the joint of
the two segments), which is a wall vertex like any other: the corner criterion decides between a
fan and a discontinuity, and the hopper below is the vertex loop of the flat-top hopper
(:func:`granflow.silo.regions._vertex_loop`) started at ``T`` with the bin's state there.

The bin's structures built here (each decided by the corner criterion at the bin's top corner):

* the flat top in the active (filling) state: the corner of the vertical wall is expansive, a
  centred alpha fan (:func:`~granflow.silo.vertices._top_corner_fan`), no discontinuity in the bin;
* the deep top (:func:`granflow.exact.deep_bin_field`): the exact depth-invariant field as Cauchy
  data on the top; its end states are the axis and wall states, no line leaves the top corner.

The flat top in the passive state starts a discontinuity at the top corner that zigzags between
the bin wall and the axis (:func:`_stop_below_the_passive_bin`: the vertex loop next to the bin's
segment, down to the transition's height); the line that the transition starts would then cross
one of them, and crossing discontinuities are not built: the bin's values are reported
(:class:`~granflow.errors.CrossingLinesError`), as the switch's are
(:class:`~granflow.errors.TransitionSwitchError`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import exact
from ..errors import CharacteristicCurveError, CrossingLinesError, NumericalError, TransitionSwitchError
from ..net import CauchyData, march
from ..net.interpolate import TriangulatedField
from ..physics import corner_transition, wall_tractions
from ..problem import HopperProblem
from .geometry import MAX_GENERATIONS, _law
from .regions import _FlatTop, _friction_admits, _lines_from_the_top_corner, _vertex_loop, _wall_read_off
from .solution import BOUNDARY_CODES, Region, Solution, WallVertexState, _boundary_codes
from .vertices import _top_corner_fan


def _solve_silo(problem: HopperProblem, law) -> Solution:
    """The bin, the transition vertex and the hopper below it (one state in both: filling, or
    discharge with the passive bin)."""
    if problem.switch:
        _stop_at_the_switch(problem)
    if problem.bin_passive and problem.top != "deep":
        _stop_below_the_passive_bin(problem, law)
    bin_top = _FlatTop(problem, law, segment=0)
    region = _bin_region(problem, bin_top)
    hopper = _FlatTop(problem, law)
    joint = hopper.hopper.top_corner
    p_plus = _bin_wall_p(region.net, joint)
    psi_bin, psi_hopper = bin_top.boundary_psi["wall"], hopper.boundary_psi["wall"]
    kind, _ = corner_transition(psi_bin, psi_hopper, hopper.hopper.downstream("wall"),
                                hopper.hopper.inside(joint, "wall"), law.phi, region.orientation)
    plus_row = WallVertexState(joint[0], joint[1], 1, p_plus, psi_bin)
    # "determinate": no characteristic of the bin's wall state enters the hopper from the joint; where
    # that state breaks the hopper wall's friction a discontinuity must leave the joint all the same
    if kind == "determinate" and _friction_admits(law, hopper.hopper, p_plus, psi_bin):
        whole = _bin_field_to_the_outlet(problem, law, region, hopper, psi_bin, psi_hopper, plus_row)
        if whole is not None:
            return whole
        raise NumericalError(
            "the hopper wall lies in the bin's domain of determinacy at the transition (no characteristic of "
            "the bin's wall state enters the hopper, and that state meets the hopper wall's friction): the "
            "bin's field would go on past the transition, and the line that must leave the hopper wall further "
            "down is not built", "transition", joint)
    if kind in ("fan", "none"):
        raise NumericalError(f"the corner criterion at the transition gives {kind!r}: only a discontinuity "
                             "leaving the transition is built", "transition", joint)
    regions = [region]
    lines, wall_vertex_states = _vertex_loop(hopper, regions, joint, (p_plus, psi_bin), first="transition")
    return Solution(law, tuple(regions), tuple(lines), psi_hopper, (plus_row,) + tuple(wall_vertex_states),
                    segment_psi=(psi_bin, psi_hopper),
                    transition=_transition_entry(problem, law, joint, lines, plus_row, wall_vertex_states))


def _bin_field_to_the_outlet(problem, law, region, hopper, psi_bin, psi_hopper, plus_row):
    """The silo whose hopper wall lies in the bin's domain of determinacy all the way down: at
    every point of the hopper wall no characteristic of the bin's field (its net marched past the
    transition) enters the material and that field meets the hopper wall's friction as an
    inequality (always on a fully rough wall), so the bin's field is the whole field, as the top
    state is where it reaches a hopper's wall (:func:`~granflow.silo.regions._top_state_to_wall`):
    one region, no line, the hopper wall's values read off the net.  ``None`` where some wall
    point fails either test (a line must then leave the wall there, not built)."""
    from ..physics import downstream_direction

    geo, view = problem.geometry, hopper.hopper
    joint = view.top_corner
    wx, wy, wp, wpsi = _wall_read_off(view, region.net, problem.resolution)
    inside = view.inside((wx[-1], wy[-1]), "wall")
    for p, psi in zip(wp[1:], wpsi[1:]):
        entering = any(inside(downstream_direction(psi, law.phi, f, region.orientation)) for f in ("alpha", "beta"))
        if entering or not _friction_admits(law, view, p, psi):
            return None
    wall_points = {"x": wx[1:], "y": wy[1:], "p": wp[1:], "psi": wpsi[1:], "region": np.ones(wx.size - 1, dtype=np.int64)}
    # the state is continuous through the transition: the wall stresses above and below are its
    # tractions on the two segments' normals
    container = geo.container
    above = float(wall_tractions(plus_row.p, plus_row.psi, container.segments[0].outward_normal, law.phi)[0])
    below = float(wall_tractions(plus_row.p, plus_row.psi, container.segments[-1].outward_normal, law.phi)[0])
    transition = {"x": float(joint[0]), "sigma_n_above": above, "sigma_n_below": below,
                  "ratio": below / above if above > 0.0 else None, "structure": "continuous", "k": None}
    below_row = replace(plus_row)  # the same state at T, its row on the hopper's segment (the second at T)
    return Solution(law, (region,), (), psi_hopper, (plus_row, below_row), wall_points=wall_points,
                    segment_psi=(psi_bin, psi_hopper), transition=transition)


def _bin_region(problem, top) -> Region:
    """Region 1: the bin under its top, in the state of ``top``."""
    return _deep_bin_region(problem, top) if problem.top == "deep" else _flat_bin_region(top)


def _stop_at_the_switch(problem):
    """An active bin over the passive hopper: the bin (active) and the vertex analysis of the
    switch at the transition (:func:`granflow.physics.switch_vertex`), then
    :class:`~granflow.errors.TransitionSwitchError` with the summary's ``transition`` entry."""
    from ..physics import switch_vertex

    top = _FlatTop(problem, _law(problem, "active"), segment=0, state="active")
    region = _bin_region(problem, top)
    joint = problem.geometry.container.joints[0]
    geo, mat = problem.geometry, problem.material
    vertex = switch_vertex(geo.theta_w_rad, mat.phi_rad, min(geo.phi_w_rad, mat.phi_rad),
                           _bin_wall_p(region.net, joint))
    transition = {
        "x": float(joint[0]),
        "sigma_n_above": vertex.sigma_n_above,
        "sigma_n_below": vertex.sigma_n_below,
        "ratio": vertex.sigma_ratio,
        "structure": "switch",
        "k": None,
        "sigma_n_below_range": [float(v) for v in vertex.sigma_n_below_range],
        "line_angle_deg": vertex.angle_deg,
        "pressure_ratio": vertex.ratio,
        "psi_line_range_deg": [math.degrees(v) for v in vertex.psi_line_range],
    }
    wall = _bin_wall_table(problem, top.law, Solution(top.law, (region,), wall_psi=top.boundary_psi["wall"]), joint)
    raise TransitionSwitchError(transition, joint, bin_wall=wall, inputs=problem.inputs())


def _bin_wall_table(problem, law, solution: Solution, joint) -> dict:
    """The bin's wall from its top corner down to the transition ``T`` (``x, y, s, sigma_n,
    tau``): each region's wall nodes between its vertex and the next line's end on the wall (two
    rows at every jump: the region above's and the vertex state below), the last row ``T``
    itself, interpolated in the region beside the wall there.  The wall table of a silo stopped
    at the transition, where the hopper below is not built."""
    regions, lines = solution.regions, solution.lines
    # region r (1-based) meets the wall from the vertex of line r - 1 down to where line r ends
    ends = [line.boundary.nodes[-1] for line in lines]
    lower = [ends[r - 1]["x"] if r <= len(lines) and lines[r - 1].boundary.end_on == "wall" else joint[0]
             for r in range(1, len(regions) + 1)]
    upper = [regions[0].net.flat()["x"].max()] + [line.vertex[0] for line in lines]
    parts = []
    for r, region in enumerate(regions, start=1):
        flat = region.net.flat()
        on_wall = ((_boundary_codes(region, flat) == BOUNDARY_CODES["wall"]) & (flat["x"] >= lower[r - 1])
                   & (flat["x"] <= upper[r - 1]) & (flat["x"] > joint[0]))
        parts.append(np.column_stack([flat[k][on_wall] for k in ("x", "y", "p", "psi")] + [np.full(on_wall.sum(), r)]))
    for state in solution.wall_vertex_states:  # the first wall point of the region below a wall vertex
        parts.append(np.array([[state.x, state.y, state.p, state.psi, state.region]]))
    for r, (line, end) in enumerate(zip(lines, ends), start=1):  # the region above's side of a wall end
        if line.boundary.end_on == "wall":
            parts.append(np.array([[end["x"], end["y"], end["p_plus"], solution.wall_psi, r]]))
    rows = np.concatenate(parts)
    rows = rows[np.lexsort((rows[:, 4], -rows[:, 0]))]
    beside = regions[int(rows[-1, 4]) - 1]  # the region on the wall at T: the lowest row's
    p_t, psi_t = TriangulatedField(beside.net, name="region beside the transition").many(
        np.array([joint[0]]), np.array([joint[1]]))
    if not np.isfinite(p_t[0]):
        raise NumericalError("the bin's net does not reach the transition", "transition", joint)
    rows = np.vstack([rows, [joint[0], joint[1], p_t[0], psi_t[0], rows[-1, 4]]])
    x, y, p, psi = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]
    container = problem.geometry.container
    sigma_n, tau = wall_tractions(p, psi, container.segments[0].outward_normal, law.phi)
    return {"x": x, "y": y, "s": container.arc_length(x, y), "sigma_n": sigma_n, "tau": tau}


def _stop_below_the_passive_bin(problem: HopperProblem, law):
    """A passive bin under a flat top: its lines from the top corner, zigzagging between the wall
    and the axis, down to the transition (the regions of :func:`_vertex_loop` next to the bin's
    segment, ending at the transition's height), then
    :class:`~granflow.errors.CrossingLinesError` with the bin's wall table: the line from the
    transition would cross one of the bin's lines, which is not built."""
    joint = problem.geometry.container.joints[0]
    top = _FlatTop(problem, law, segment=0, state="passive", bottom=joint[0])
    data, kind, _ = top.surface()
    if kind != "discontinuity":
        raise NumericalError(f"the passive bin's top corner starts a {kind}: only a discontinuity is built there",
                             "region 1", top.hopper.top_corner)
    solution = _lines_from_the_top_corner(top, data)
    wall = _bin_wall_table(problem, law, solution, joint)
    lines = [{"k": k, "start_on": line.start_on, "end_on": line.boundary.end_on,
              "x_end": float(line.boundary.nodes[-1]["x"]), "y_end": float(line.boundary.nodes[-1]["y"])}
             for k, line in enumerate(solution.lines, start=1)]
    transition = {"x": float(joint[0]), "sigma_n_above": float(wall["sigma_n"][-1]), "sigma_n_below": None,
                  "ratio": None, "structure": "crossing", "k": None, "bin_lines": lines}
    raise CrossingLinesError(transition, joint, bin_wall=wall, inputs=problem.inputs())


def _flat_bin_region(top) -> Region:
    """The bin under a flat top: region 1 with the centred fan at the top corner (active)."""
    data, kind, family = top.surface()
    corner = top.hopper.top_corner
    if kind != "fan":
        raise NumericalError(
            f"the bin's top corner starts a {kind} (the passive bin under a flat top): its lines zigzag down the "
            "bin and the line from the transition would cross one of them; crossing discontinuities are not "
            "built (use --top deep, --state filling, or no bin)", "region 1", corner)
    solution = _top_corner_fan(top.law, top.hopper, data, top.boundaries, top.boundary_psi, family, top.n)
    return replace(solution.regions[0], segment=0)


def _deep_bin_region(problem: HopperProblem, top) -> Region:
    """The bin under the deep top: its exact depth-invariant field as Cauchy data on the top of
    the bin, marched down with the axis and the bin's wall (region 1, no line at the top corner)."""
    mat, geo = problem.material, problem.geometry
    law, hopper, n = top.law, top.hopper, top.n
    corner = hopper.top_corner
    field = exact.deep_bin_field(mat.phi_rad, geo.phi_w_rad, corner[1], mat.unit_weight, top.state,
                                 geometry="plane" if not geo.conical else "cylinder")
    y = np.linspace(0.0, corner[1], n + 1)
    x = np.full_like(y, corner[0])
    p, psi = np.asarray(field.p(y), dtype=float), np.asarray(field.psi(y), dtype=float)
    # the ends of the top lie on the axis and the wall: their psi is the boundary's own
    psi[0], psi[-1] = top.boundary_psi["axis"], top.boundary_psi["wall"]
    try:
        data = CauchyData(law, x, y, p, psi, downstream=(-1.0, 0.0), where="deep top, region 1")
    except CharacteristicCurveError as exc:  # the passive field with a rough wall (exact.deep_bin)
        raise exc.at_limit("deep_top_characteristic")
    axis, wall = top.boundaries["axis"], top.boundaries["wall"]
    left, right = (wall, axis) if data.reversed else (axis, wall)
    net = march(law, data.orientation, data.row(True, True), left=left, right=right, stop_below=hopper.x_out,
                max_generations=MAX_GENERATIONS, name="region 1")
    return Region(net, left.name, right.name, data.orientation, "deep", segment=0)


def _bin_wall_p(net, joint) -> float:
    """``p`` of the bin's wall at the transition, interpolated in the bin's net."""
    p, _ = TriangulatedField(net, name="region 1").many(np.array([joint[0]]), np.array([joint[1]]))
    if not np.isfinite(p[0]):
        raise NumericalError("the bin's net does not reach the transition", "region 1", joint)
    return float(p[0])


def _transition_entry(problem, law, joint, lines, above, wall_vertex_states) -> dict:
    """The summary's ``transition``: its height, the wall normal stress just above (the bin's
    wall state) and just below (the hopper's first wall point), their ratio and the structure."""
    container = problem.geometry.container
    below = next(s for s in wall_vertex_states if s.region == 2)
    upper, lower = container.segments[0], container.segments[-1]
    sigma_above = float(wall_tractions(above.p, above.psi, upper.outward_normal, law.phi)[0])
    sigma_below = float(wall_tractions(below.p, below.psi, lower.outward_normal, law.phi)[0])
    return {
        "x": float(joint[0]),
        "sigma_n_above": sigma_above,
        "sigma_n_below": sigma_below,
        "ratio": sigma_below / sigma_above if sigma_above > 0.0 else None,
        "structure": "discontinuity",
        "k": 1 if lines else None,
    }
