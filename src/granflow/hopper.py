"""Orchestration: from a :class:`~granflow.problem.HopperProblem` to a :class:`~granflow.results.HopperResult`.

The half hopper (right wall and axis) is solved; the problem is symmetric.  A wedge is plane
strain; a cone (``geometry = "conical"``) is its meridian half, solved with the axisymmetric
law (:class:`~granflow.physics.CoulombLaw` with the Haar-von Karman hoop terms) and the
axisymmetric velocity march, by the same orchestration.  The regions are built by
:func:`granflow.net.march` with the boundaries the problem demands (the free-surface corner
region of a (nearly) fully rough wedge wall by :func:`granflow.corner_net.corner_region_net`,
traced in its exact corner field); nothing here computes a node itself.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import exact
from ._version import __version__
from .errors import (CharacteristicCurveError, ConvergenceError, CrossingCharacteristicsError, NumericalError,
                     ParameterError)
from .corner_net import corner_region_net
from .interpolate import TriangulatedField
from .velocity import SlipBoundary
from .net import CauchyData, CharacteristicBoundary, DiscontinuityBoundary, LineBoundary, Row, march
from .physics import (CoulombLaw, axis_psi, corner_transition, downstream_direction, nearest_uniform_jump,
                      normalise_state, ray_line_parameter, reduce_eta, type_margin, vertex_jump, wall_psi,
                      wall_tractions)
from .limits import check_memory
from .problem import HopperProblem
from .results import HopperResult

MAX_GENERATIONS = 2_000_000
#: At most this many regions (lines reflecting between wall and axis) before giving up.
MAX_REGIONS = 400
#: A region with a vertex is started on a short seed segment this far from the vertex, relative
#: to the local half-width (the state there is the vertex's, up to relative errors of this size).
SEED_DISTANCE = 1e-6
#: The seed of the self-similar free-surface corner region (exact at any distance; far enough
#: from the corner that coordinates keep their relative precision).
CORNER_SEED_DISTANCE = 1e-3
#: The corner region of a (nearly) fully rough wall under a free surface is traced in the exact
#: corner field (:mod:`granflow.corner_net`) from a seed of this many times ``resolution`` intervals:
#: its net is coarse in the layer at the wall, where the alpha lines crowd (without it the
#: region's velocity, and the plus side it gives the next line, lag far behind the rest).
TRACE_REFINE = 8
#: A vertex region whose line fails is marched again on a seed twice as fine, of at most this many
#: intervals (:func:`_refine_after`); later regions start at the refinement the last one needed.
MAX_SEED_INTERVALS = 768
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
#: Codes of the ``boundary`` array of ``field.npz``: which boundary a node lies on.
BOUNDARY_CODES = {"axis": 1, "wall": 2, "line": 3}


def solve_hopper(problem: HopperProblem | None = None, **inputs) -> HopperResult:
    """Solve a hopper problem (one call from problem to result).

    Parameters
    ----------
    problem : HopperProblem, optional
        The problem; if omitted it is built from ``inputs`` (``theta_w=...``, ``phi=...`` ...,
        the names of :meth:`HopperProblem.inputs`).

    Returns
    -------
    HopperResult

    Raises
    ------
    ParameterError
        Invalid input, no solution of the requested kind exists (e.g. no radial field), or the
        net would not fit in the memory available (``resolution``, :func:`granflow.limits.check_memory`).
    NumericalError
        A region could not be built (characteristic data, folding net, no convergence), or, in
        a flat-top cone, the first line cannot be continued toward the axis (docs/conical.md).
    """
    if problem is None:
        problem = HopperProblem.from_inputs(**inputs)
    elif inputs:
        raise TypeError("give either a problem or keyword inputs, not both")
    check_memory(problem)  # a net that cannot fit in memory fails here, not after filling it
    start = time.perf_counter()
    with _kernel_compile_timer() as compiling:
        if problem.top == "radial":
            solution = _solve_radial_top(problem)
        elif problem.top == "flat":
            solution = _solve_flat_top(problem)
        else:  # pragma: no cover - HopperProblem validates `top`
            raise ParameterError("top", f"unknown top {problem.top!r}")
        if problem.passive:
            _solve_velocity(problem, solution)
    compile_s = compiling.duration if compiling.done else 0.0
    solution["compile_s"] = compile_s
    solution["runtime_s"] = time.perf_counter() - start - compile_s
    return _assemble(problem, solution)


def _kernel_compile_timer():
    """A context that measures the time numba spends compiling the kernels (or loading them from
    its cache) inside it: numba's ``numba:compile`` event, nested calls counted once
    (:class:`numba.core.event.TimingListener`), so that ``runtime_s`` is the solve alone."""
    from numba.core import event

    return event.install_listener("numba:compile", event.TimingListener())


def _law(problem: HopperProblem) -> CoulombLaw:
    """The material law of the problem: plane strain for a wedge, axisymmetric for a cone."""
    mat = problem.material
    if problem.geometry.conical:
        return CoulombLaw(mat.phi_rad, mat.unit_weight, geometry="axisymmetric", state=problem.state)
    return CoulombLaw(mat.phi_rad, mat.unit_weight)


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
    from .physics import hoop_rate, hoop_stress, stress_power
    from .velocity import node_gradient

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
    from .velocity import JumpBoundary, march_velocity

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


def _solve_radial_top(problem: HopperProblem) -> dict:
    """The verification problem: the Jenike radial field as Cauchy data on the arc r = R."""
    mat, geo = problem.material, problem.geometry
    if not problem.passive:
        raise ParameterError(
            "state", "the radial top exists for the discharge state only (no active radial field "
            "exists in a converging hopper); use --top flat for filling"
        )
    law = _law(problem)
    theta_w = geo.theta_w_rad
    field = exact.radial_field(theta_w, mat.phi_rad, geo.phi_w_rad, geometry=geo.kind)
    radius = 0.5 * geo.top_width / math.sin(theta_w)
    theta = np.linspace(0.0, theta_w, problem.resolution + 1)
    s, psi = field.s(theta), field.psi(theta)
    x, y = radius * np.cos(theta), radius * np.sin(theta)
    x[-1], y[-1] = geo.x_top, 0.5 * geo.top_width  # the top corner, exactly on the wall
    psi_w = float(wall_psi(geo.wall_outward_normal, mat.phi_rad, geo.phi_w_rad, problem.state, psi[-1]))
    psi_a = axis_psi(problem.state, psi[0])
    # The ends of the arc lie on the axis and the wall: their psi is the boundary's own.
    psi[0], psi[-1] = psi_a, psi_w
    try:
        data = CauchyData(law, x, y, mat.unit_weight * radius * s, psi, downstream=(-1.0, 0.0),
                          where="top arc, region 1", tangent=(-np.sin(theta), np.cos(theta)))
    except CharacteristicCurveError as exc:
        raise exc.at_limit("radial_top_characteristic")
    axis = LineBoundary((0.0, 0.0), (1.0, 0.0), psi_a, name="axis")
    wall = LineBoundary((0.0, 0.0), (math.cos(theta_w), math.sin(theta_w)), psi_w, name="wall")
    left, right = (wall, axis) if data.reversed else (axis, wall)
    x_out = geo.x_outlet

    net = march(law, data.orientation, data.row(True, True), left=left, right=right,
                stop_below=x_out, max_generations=MAX_GENERATIONS, name="region 1")
    return {
        "law": law,
        "regions": [{"net": net, "left": left.name, "right": right.name, "top_corner_on_wall": True}],
        "wall_psi": psi_w,
        "radial": field,
        "radius": radius,
    }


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


def _solve_flat_top(problem: HopperProblem) -> dict:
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
    """
    geo = problem.geometry
    law = _law(problem)
    q0 = problem.surcharge
    if law.unit_weight == 0.0 and q0 == 0.0:
        raise ParameterError("surcharge", "a weightless run (density 0 or g 0) needs a surcharge > 0: "
                             "nothing loads the material")
    hopper = _Hopper(problem, law)
    state = problem.state
    psi_top = float(exact.rankine_psi(state))
    p_top = float(exact.rankine_p(geo.x_top, geo.x_top, q0, law.phi, law.unit_weight, state))
    half = 0.5 * geo.top_width
    n = problem.resolution
    boundary_psi = {
        "wall": float(wall_psi(geo.wall_outward_normal, law.phi, geo.phi_w_rad, state, psi_top)),
        "axis": axis_psi(state, psi_top),
    }
    boundaries = {name: LineBoundary(*hopper.lines[name], boundary_psi[name], name=name) for name in ("axis", "wall")}
    # phi_w >= phi: a fully rough wall, itself an alpha line (the traction ratio on it is tan(phi):
    # the material shears along it)
    rough = geo.phi_w_rad >= law.phi

    y = np.linspace(0.0, half, n + 1)
    x = np.full_like(y, geo.x_top)
    data = CauchyData(law, x, y, np.full_like(y, p_top), np.full_like(y, psi_top), downstream=(-1.0, 0.0),
                      where="top surface, region 1")
    corner = (geo.x_top, half)
    kind, family = corner_transition(psi_top, boundary_psi["wall"], hopper.downstream("wall"),
                                     hopper.inside(corner, "wall"), law.phi, data.orientation)
    if kind == "fan":
        return _top_corner_fan(law, hopper, data, boundaries, boundary_psi, family, n)
    if kind == "determinate" and _friction_admits(law, hopper, p_top or 1.0, psi_top):
        return _top_state_to_wall(law, hopper, data, boundaries, psi_top, n)
    left, right = (None, boundaries["axis"]) if data.reversed else (boundaries["axis"], None)
    net = march(law, data.orientation, data.row(not data.reversed, data.reversed), left=left, right=right,
                stop_below=hopper.x_out, max_generations=MAX_GENERATIONS, name="region 1")
    regions = [{"net": net, "left": left.name if left else "none", "right": right.name if right else "none",
                "orientation": data.orientation}]
    lines = []
    vertex, on = (geo.x_top, half), "wall"
    plus_net, plus_orientation, plus_state = net, data.orientation, (p_top, psi_top)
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
        if (on == "axis" and normalise_state(state) == "active" and not law.axisymmetric
                and abs(psi_b - plus_state[1]) < math.radians(WEAK_JUMP_DEG)):
            weak = _weak_vertex_region(law, hopper, plus_net, regions[-1], vertex, plus_state, psi_b,
                                       boundaries, n, name)
            if weak is not None:
                plus_net.release()
                regions.append(weak[0])
                lines.append({"line": weak[1], "start_on": on, "vertex": vertex,
                              "weak_jump": psi_b - plus_state[1]})
                break
        if kind == "fan":
            raise NumericalError(f"the boundary data at the vertex of {name} demand a centred fan, "
                                 "which the hopper orchestration does not build", name, vertex)
        if kind == "none":
            raise NumericalError(f"the state at the vertex of {name} already satisfies the {on} condition; "
                                 "no line starts there", name, vertex)
        ratio, eta, d_line = vertex_jump(plus_state[1], psi_b, law.phi, inside, plus_orientation, name, vertex)
        traced = False  # the corner region traced in its exact corner field (granflow.corner_net)
        p_minus = ratio * plus_state[0]
        if on == "wall" and rough and plus_state[0] > 0.0:
            # a fully rough wall: the region is a Goursat problem marched from the vertex
            net, line, orientation, left, right = _rough_wall_region(
                law, hopper, vertex, TriangulatedField(plus_net, name=f"region {k - 1}"), plus_state,
                plus_orientation, ratio, eta, d_line, psi_b, n, name, f"line {k - 1}")
            wall_vertex_states.append({"x": vertex[0], "y": vertex[1], "region": k, "p": p_minus, "psi": psi_b})
        else:
            corner_field = None
            if plus_state[0] == 0.0:
                # A free surface: p vanishes at the corner and the wall region is self-similar.
                corner_field = exact.free_surface_corner(geo.theta_w_rad, law.phi, psi_b, state,
                                                         math.atan2(d_line[1], d_line[0]))
                d_line = (math.cos(corner_field.theta_line), math.sin(corner_field.theta_line))
                eta = corner_field.theta_line + 0.5 * math.pi
            traced = (corner_field is not None and on == "wall" and not law.axisymmetric
                      and normalise_state(state) == "passive"
                      and _grazing_angle(law, hopper, psi_b) < math.radians(TRACE_GRAZING_DEG))
            if on == "wall":  # the vertex state of a wall region is the wall's first point
                singular = plus_state[0] == 0.0
                wall_vertex_states.append({"x": vertex[0], "y": vertex[1], "region": k,
                                           "p": 0.0 if singular else p_minus, "psi": psi_b})
            plus = TriangulatedField(plus_net, name=f"region {k - 1}")
            ends = [(end, *hopper.lines[end]) for end in ("axis", "wall", "outlet") if end != on]
            boundary = boundaries[on]
            if traced:
                data, first = _vertex_seed(law, hopper, plus, vertex, on, p_minus, psi_b, d_line, eta,
                                           plus_orientation, q0, n * TRACE_REFINE, name, corner_field, rough)
                # A (nearly) fully rough wall under a free surface: the wall is (nearly) the envelope
                # of the arriving alpha lines (a square-root layer), where marched wall nodes are
                # ill-conditioned; the region is exactly the corner field in a wedge: traced in it.
                net, line = corner_region_net(law, corner_field, vertex, data, plus, plus_orientation, ends,
                                              hopper.x_out, name, f"line {k - 1}", max_generations=MAX_GENERATIONS)
                left, right = line, boundary
                orientation = data.orientation
            else:
                # a fully rough cone under a free surface folds in the corner field's envelope layer
                limit = "cone_rough_free_surface" if law.axisymmetric and rough and corner_field is not None else None
                while True:
                    data, first = _vertex_seed(law, hopper, plus, vertex, on, p_minus, psi_b, d_line, eta,
                                               plus_orientation, q0, n * refine, name, corner_field, rough,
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
                orientation = data.orientation
        line.plus = None  # the line is done: drop its reader of the upstream region
        plus_net.release()
        regions.append({"net": net, "left": left.name, "right": right.name, "orientation": orientation})
        if traced:
            regions[-1]["traced_in_corner_field"] = True
        lines.append({"line": line, "start_on": "corner" if k == 2 else on, "vertex": vertex})
        if refine > 1 and not traced and not (on == "wall" and rough and plus_state[0] > 0.0):
            lines[-1]["seed_refinement"] = refine
        if line.end_on in ("axis", "wall"):
            end = line.nodes[-1]
            vertex, on = (end["x"], end["y"]), line.end_on
            plus_net, plus_orientation = net, orientation
            plus_state = (end["p_minus"], end["psi_minus"])
            continue
        break
    else:
        raise NumericalError(f"more than {MAX_REGIONS} regions before the outlet", f"region {MAX_REGIONS + 1}")
    return {"law": law, "regions": regions, "lines": lines, "wall_psi": boundary_psi["wall"],
            "wall_vertex_states": wall_vertex_states}


def _weak_vertex_region(law, hopper, plus_net, plus_info, vertex, plus_state, psi_b, boundaries, n, name):
    """The region below an axis vertex whose two states differ by a weak jump, without a line.

    Where a line reaches the axis with ``psi`` within :data:`WEAK_JUMP_DEG` of the axis value,
    the line the vertex would start is within half the jump of the characteristic of the upstream
    net from the vertex (the edge of that net), and its minus-side characteristics meet it at that
    angle: its nodes amplify errors like the inverse of the jump, and the march failed at every
    resolution for jumps of 0.002 to 0.06 degrees.  The jump conditions of a weak line agree with
    the characteristic relation across it to second order in the jump (``p-/p+ = exp(-+2 tan(phi)
    Delta)``), so the line is replaced by that characteristic: the region is the Goursat problem
    on it (the upstream edge, resampled at the region's step, one point a generation, then the
    boundary the edge reaches) and the axis, from the vertex node, where the jump (or a weak fan)
    is taken in one step of the net.  (Both wall pressures and the vertical balance converge
    with the resolution; the traction mismatch at the vertex node is of the order of the jump
    squared.)

    Returns ``(region, line)``: the region's dict and the characteristic as a line (a
    :class:`~granflow.net.DiscontinuityBoundary` whose nodes after the vertex have equal states
    on both sides), or None if the upstream net does not end on a characteristic from the
    vertex or the region's net folds (then the line is built as usual).
    """
    from .net import ChainBoundary, PrescribedBoundary

    side = "right" if plus_info["right"].startswith("line") else "left"
    if not plus_info[side].startswith("line"):
        return None
    other = plus_info["left" if side == "right" else "right"]
    end = -1 if side == "right" else 0
    rows = plus_net.rows
    tol = 1e-9 * hopper.half_width(vertex, "axis")
    start = next((m for m, r in enumerate(rows)
                  if len(r) and math.hypot(r.x[end] - vertex[0], r.y[end] - vertex[1]) <= tol), None)
    if start is None:
        return None
    edge, on_other = [], False
    for r in rows[start + 1:]:
        edge.append(r.node(end if len(r) else 0))
        if r.kind[end] != 0:  # the edge has reached the upstream net's other boundary
            on_other = True
            break
    if len(edge) < 2:
        return None
    ex, ey, ep, epsi = _resample_edge(vertex, plus_state, edge, hopper.half_width(vertex, "axis") / n)
    # the edge of a right end is a beta line, crossed by the alpha family (and vice versa):
    # its relation dp = -+2 p tan(phi) dpsi gives the vertex pressure on the axis
    sign = 1.0 if side == "right" else -1.0
    p_vertex = plus_state[0] * math.exp(-sign * 2.0 * law.tan_phi * (psi_b - plus_state[1]))
    prescribed = PrescribedBoundary(ex, ey, ep, epsi, last_on_boundary=on_other, name="weak characteristic")
    after = boundaries.get(other) if on_other else None
    chain = ChainBoundary([(prescribed, prescribed.m_end), (after, None)])
    axis = boundaries["axis"]
    left, right = (chain, axis) if side == "right" else (axis, chain)
    row = Row(np.array([vertex[0]]), np.array([vertex[1]]), np.array([p_vertex]), np.array([psi_b]), 0,
              np.zeros(1, dtype=np.int8), True, True)
    try:
        net = march(law, plus_net.orientation, row, left=left, right=right, stop_below=hopper.x_out,
                    max_generations=MAX_GENERATIONS, name=name)
    except CrossingCharacteristicsError:
        # the compression the characteristic carries steepens downstream into a line of finite
        # strength (theta_w = 10.89, phi = 39.19, phi_w = 22.01: a 0.097 deg jump whose net folds
        # near the apex): not a weak line; the line is built as usual
        return None
    # the edge's nodes belong to the upstream net (its last one, on the other boundary, as well): the
    # prescribed (resampled) ones, m = 1 .. len(ex); the boundary nodes after them are its own
    flat = net.flat()
    net.kind[(flat["kind"] == (1 if side == "right" else 2)) & (flat["m"] >= 1) & (flat["m"] <= len(ex))] = 0
    region = {"net": net, "left": other if side == "right" else "axis", "right": "axis" if side == "right" else other,
              "orientation": plus_net.orientation}
    # the characteristic as the weak line: its vertex node carries the jump (the characteristic
    # relation's, equal to the jump conditions' to second order), its other nodes none
    family = "beta" if side == "right" else "alpha"
    chord = (ex[0] - vertex[0], ey[0] - vertex[1])
    # the vertex node on the normal of the jump conditions' root nearest the characteristic
    eta, _, _ = nearest_uniform_jump(plus_state[0], plus_state[1], psi_b, law.phi,
                                     reduce_eta(math.atan2(chord[1], chord[0]) + 0.5 * math.pi))
    first = {"x": vertex[0], "y": vertex[1], "p_plus": plus_state[0], "psi_plus": plus_state[1],
             "p_minus": p_vertex, "psi_minus": psi_b, "eta": eta, "chord": chord, "type_margin": math.nan}
    line = DiscontinuityBoundary(None, first, [], plus_net.orientation, name=f"line {int(name.split()[-1]) - 1}")
    chi = law.eps if family == "beta" else -law.eps
    for k in range(len(ex)):
        d = (ex[k] - (ex[k - 1] if k else vertex[0]), ey[k] - (ey[k - 1] if k else vertex[1]))
        # on the normal of the local characteristic (type margin zero; the chord is its secant)
        line.nodes.append({"x": ex[k], "y": ey[k], "p_plus": ep[k], "psi_plus": epsi[k], "p_minus": ep[k],
                           "psi_minus": epsi[k], "eta": epsi[k] + chi + 0.5 * math.pi, "chord": d,
                           "type_margin": 0.0})
    line.family, line.end_on, line.min_margin = family, (other if on_other else None), 0.0
    return region, line


def _resample_edge(vertex, plus_state, edge, step):
    """Points of the upstream edge ``edge`` (nodes ``(x, y, p, psi)`` from the vertex) at equal arc
    lengths of about ``step``, interpolated linearly between its nodes (the last one kept).

    The edge's nodes crowd at the vertex (the upstream net's line ended there, its steps
    shrinking in its self-similar vertex net) and are few beyond: as Goursat data they gave the
    region below one node a generation in that crowd and cells of a third of the width beyond
    it, where its net folded (theta_w = 17.08, phi = 22.58, phi_w = 16.73, 1000 Pa).
    """
    x, y, p, psi = (np.array([v] + [node[k] for node in edge]) for k, v in
                    enumerate((vertex[0], vertex[1], plus_state[0], plus_state[1])))
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    count = max(2, math.ceil(s[-1] / step))
    at = np.linspace(0.0, s[-1], count + 1)[1:]
    return tuple(np.interp(at, s, v) for v in (x, y, p, psi))


def _top_corner_fan(law, hopper, data, boundaries, boundary_psi, family, n):
    """A centred fan at the top corner: the top region and everything below it are one net.

    When the corner criterion (:func:`granflow.physics.corner_transition`) demands a fan at the
    top corner, the top surface's Cauchy data are marched with a centred fan at their corner end:
    the fan's nodes (all at the corner, ``psi`` from the top state to the wall state, ``p`` from
    the degenerate relation of the other family, :func:`granflow.unitprocess.fan_nodes`) enter
    the net one a generation as the corner-side boundary, their rays leave the corner into the
    material, and the wall takes over after the last one (as in the Prandtl and Lancellotta fans
    of :mod:`granflow.cases`).  The fan's rays carry the top state's Riemann invariant to the wall
    state; the region beyond them is marched from the fan as Goursat data.  No discontinuity
    starts at the corner, so this net reaches the outlet.
    """
    from .net import ChainBoundary, PrescribedBoundary
    from .unitprocess import fan_nodes

    psi_w = boundary_psi["wall"]
    # corner-side end of the data row: the corner (the row runs from the corner when reversed)
    end = 0 if data.reversed else -1
    x0, y0, p0 = float(data.x[end]), float(data.y[end]), float(data.p[end])
    psi0 = float(data.psi[end])
    count = max(2, math.ceil(8.0 * n * abs(psi_w - psi0) / math.pi))
    # the rays are characteristics of ``family``; the corner side receives the other family
    corner_side_receives = "beta" if data.reversed else "alpha"
    if family == corner_side_receives:
        raise NumericalError("the centred fan at the top corner has rays of the family the corner side receives",
                             "region 1", (x0, y0))
    fx, fy, fp, fpsi = fan_nodes(law, x0, y0, p0, psi0, psi_w, count, family)
    fan = PrescribedBoundary(fx[1:], fy[1:], fp[1:], fpsi[1:], last_on_boundary=True, name="fan")
    corner_side = ChainBoundary([(fan, count), (boundaries["wall"], None)])
    left, right = (corner_side, boundaries["axis"]) if data.reversed else (boundaries["axis"], corner_side)
    try:
        net = march(law, data.orientation, data.row(not data.reversed, data.reversed), left=left, right=right,
                    stop_below=hopper.x_out, max_generations=MAX_GENERATIONS, name="region 1")
    except NumericalError as exc:
        rough = hopper.geo.phi_w_rad >= law.phi
        if not (law.axisymmetric and rough and "wall" in (exc.where or "")):
            raise
        # A fully rough filling cone: the wall is the envelope of the alpha lines leaving it, and in
        # a cone their bend into the material shrinks down the wall (the hoop terms) until it
        # changes sign; below that the rough wall state of this structure cannot be carried.
        error = NumericalError("conical hopper, fully rough filling wall: the alpha lines leaving the wall (its "
                               "envelope) stop curving into the material and the fan's net leaves the wall "
                               f"(docs/conical.md); cause: {exc}", limit="cone_rough_filling_envelope")
        error.where, error.point = exc.where, exc.point
        raise error from exc
    # The fan's nodes before the last lie at the corner with psi between the two states: not wall
    # points (the last one, with the wall state, is the wall's first point).
    flat = net.flat()
    side = 1 if data.reversed else 2
    net.kind[(flat["kind"] == side) & (flat["m"] >= 1) & (flat["m"] < count)] = 0
    names = ("wall", "axis") if data.reversed else ("axis", "wall")
    return {"law": law,
            "regions": [{"net": net, "left": names[0], "right": names[1], "orientation": data.orientation,
                         "top_corner_fan": {"rays": count, "psi_from": psi0, "psi_to": psi_w}}],
            "lines": [], "wall_psi": psi_w, "wall_vertex_states": []}


def _friction_admits(law, hopper, p, psi):
    """True if the state ``(p, psi)`` meets the wall's Coulomb friction as an inequality.

    The wall's friction on the material must act up the wall and be at most
    ``sigma_n tan(phi_w)`` (``phi_w`` replaced by ``phi`` on a fully rough wall), to round-off.
    """
    geo = hopper.geo
    sigma_n, tau = wall_tractions(p, psi, geo.wall_outward_normal, law.phi)
    mu = math.tan(min(geo.phi_w_rad, law.phi))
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
    geo = hopper.geo
    corner = (geo.x_top, 0.5 * geo.top_width)
    length = (geo.x_top - hopper.x_out) / math.cos(geo.theta_w_rad)
    s = np.linspace(0.0, length, max(2, math.ceil(length * n / corner[1])) + 1)
    wx, wy = corner[0] + s * hopper.wall_down[0], corner[1] + s * hopper.wall_down[1]
    wp, wpsi = TriangulatedField(net, name="region 1").many(wx, wy)
    names = ("wall", "axis") if data.reversed else ("axis", "wall")
    return {"law": law,
            "regions": [{"net": net, "left": names[0] if left else "none", "right": names[1] if right else "none",
                         "orientation": data.orientation, "top_state_to_wall": True}],
            "lines": [], "wall_psi": psi_top, "wall_vertex_states": [],
            "wall_points": {"x": wx, "y": wy, "p": wp, "psi": wpsi, "region": np.ones(wx.size, dtype=np.int64)}}


def _grazing_angle(law, hopper, psi_w):
    """The angle (radians) between the wall and the alpha lines of the wall state ``psi_w``."""
    chi = (math.cos(psi_w - law.eps), math.sin(psi_w - law.eps))
    down = hopper.wall_down
    return math.asin(min(1.0, abs(chi[0] * down[1] - chi[1] * down[0])))


def _rough_wall_region(law, hopper, vertex, plus, plus_state, plus_orientation, ratio, eta, d_line, psi_w,
                       n, name, line_name):
    """The region below a vertex on a fully rough wall, marched from the vertex as a Goursat problem.

    With ``phi_w >= phi`` the wall state ``psi_w = theta_w + eps`` makes the wall an alpha line
    (the traction ratio on it is ``tan(phi)``: the material shears along it): no alpha characteristic arrives at it, the wall carries data of
    its own (``psi_w``, and ``p`` from the alpha relation along the wall from the vertex state:
    ``dp/ds = (rho g / cos phi) cos(theta_w + phi)`` down the wall, ``p`` linear), the beta lines
    leave it toward the discontinuity, and the alpha lines start on the discontinuity.  So the
    net starts at the vertex itself (one node, the vertex state, on both boundaries): the wall
    is a :class:`~granflow.net.CharacteristicBoundary` and the line the usual
    :class:`~granflow.net.DiscontinuityBoundary`, and every alpha line of the net starts on the
    line.  (With a seed segment next to the vertex, as for other walls, the net folded down the
    wall: the seed's alpha lines never leave the seed's distance from the wall, so errors of the
    seed's uniform data, small at the vertex, cross them over the length of the wall.)  A loaded vertex only: at a
    free-surface corner (``p = 0``) the region is self-similar, ``psi`` turns by tens of degrees
    from the wall to the line at every distance, and a net with uniform wall steps cannot resolve
    that at the corner (the corner field is needed, see :func:`granflow.exact.free_surface_corner`).

    The wall nodes are spaced by the local half-width at the vertex over ``n`` (as the top
    surface's data are at the top corner; the spacing refines with the resolution and shrinks
    with the regions toward the apex).  They do not wait for the line: the wall takes a node
    every generation, the line one every other, so the net runs ahead down the wall (to below
    the outlet, where the wall ends) and the part below the next line is left to the regions
    there.
    (A geometric spacing from the vertex, as the self-similar vertex nets of other walls have,
    makes the wall run ahead without bound: the line is fed by the wall node of half its
    generation, at the geometric mean of the first step and the wall's reach.)

    Returns ``(net, line, orientation, left, right)``.
    """
    eps = law.eps
    down = hopper.wall_down
    chi_a = (math.cos(psi_w - eps), math.sin(psi_w - eps))
    if abs(chi_a[0] * down[1] - chi_a[1] * down[0]) > 1e-9:
        raise NumericalError(f"the fully rough wall of {name} is not an alpha line of its state", name, vertex)
    sig_a = 1.0 if chi_a[0] * down[0] + chi_a[1] * down[1] > 0.0 else -1.0
    # the beta lines leave the wall into the material (to the axis side of the wall)
    chi_b = (math.cos(psi_w + eps), math.sin(psi_w + eps))
    up = hopper.wall_up
    sig_b = 1.0 if up[0] * chi_b[1] - up[1] * chi_b[0] < 0.0 else -1.0
    orientation = (sig_a, sig_b)
    p_plus, psi_plus = plus_state
    p_minus = ratio * p_plus
    first = {"x": vertex[0], "y": vertex[1], "p_minus": p_minus, "psi_minus": psi_w, "eta": eta, "p_plus": p_plus,
             "psi_plus": psi_plus, "chord": d_line, "type_margin": math.nan}
    ends = [(end, *hopper.lines[end]) for end in ("axis", "outlet")]
    # The wall goes on below the outlet until the beta line from its last node, rising toward the
    # axis, passes the axis below the outlet too (with twice the wall state's rise, for the
    # curving of the beta lines): the net then covers the whole outlet section.
    rise = abs(chi_b[0] / chi_b[1])
    end_below = hopper.x_out / (1.0 + 2.0 * hopper.tan_w * rise)
    step = hopper.half_width(vertex, "wall") / n
    row = Row(np.array([vertex[0]]), np.array([vertex[1]]), np.array([p_minus]), np.array([psi_w]), 0,
              np.zeros(1, dtype=np.int8), True, True)
    wall = CharacteristicBoundary(vertex, psi_w, step, end_below=end_below, name="wall")
    line = DiscontinuityBoundary(plus, first, ends, plus_orientation, name=line_name, through=("outlet",))
    net = _march_line_region(law, orientation, row, line, wall, hopper, name, line)
    return net, line, orientation, line, wall


def _march_line_region(law, orientation, row, left, right, hopper, name, wall_line, limit=None):
    """:func:`granflow.net.march` of a region down to the outlet; in a cone, a failure of the
    region below a line from the wall (``wall_line``) is explained by :func:`_conical_axis_failure`
    where that applies; any other failure is marked as the physical limit ``limit`` if given."""
    try:
        return march(law, orientation, row, left=left, right=right, stop_below=hopper.x_out,
                     max_generations=MAX_GENERATIONS, name=name)
    except NumericalError as exc:
        failure = _conical_axis_failure(wall_line, exc, law.phi) if law.axisymmetric and wall_line else None
        if failure is not None:
            raise failure from exc
        if limit is not None:
            raise exc.at_limit(limit)
        raise


def _conical_axis_failure(line, cause, phi):
    """The error of a conical run whose line from the wall cannot be continued toward the axis.

    The line leaves the top corner as in the wedge, with the region below it (the wall region)
    on its minus side.  Near the point where it would meet the axis, that region's state has
    ``psi != 0`` (it is not the axis state), so its hoop terms ``~ p sin(psi) / y`` are not the
    axis's ``0/0`` but a finite number over ``y``: integrated along the characteristics that
    reach the line there (``int ds / y`` grows like ``ln(1/y)``) they lower ``p-`` against the
    Rankine state above the line.  A stress discontinuity cannot carry a ratio
    ``p- / p+`` below ``(1 - sin phi)/(1 + sin phi)``: that bound is reached when the line is a
    principal plane of both states (``psi`` jumps by 90 degrees; under the Rankine region, a
    horizontal line).  The line turns horizontal there, at a distance from the axis that
    converges under refinement (:func:`_line_turn_point`).  Past it the line can only go on along
    the other branch of the jump conditions (its jump beyond 90 degrees, the line turning back up
    toward the Rankine region), and it fails about 0.01 m further on.  The error says so and where (its ``point`` is the turn point, or the last line node if
    the line did not turn), with the cause.  A failure while the line is still far from the axis
    (beyond a quarter of its start's distance, and no turn) is not this one: ``None``, and the
    caller re-raises the region's own error.  In the filling state
    the line does reach the axis, but the region's net beyond it fails next to the axis for the
    same reason (hoop terms ~1/y of a state that is not the axis state).
    """
    last = line.nodes[-1]
    jump = math.degrees(last["psi_minus"] - last["psi_plus"])
    if line.end_on == "axis":
        # (the filling state: the line reaches the axis, and the region's net beyond it fails there)
        text = (f"conical hopper: {line.name} reaches the axis at x={last['x']:.4g} m (psi- - psi+ = "
                f"{jump:.1f} deg), but the region below it cannot be completed next to the axis: its psi "
                f"there is not the axis value, so its hoop-stress terms (~1/y) are singular, and the wedge's "
                f"structure of lines reflecting at the axis does not carry over to the cone (docs/conical.md); "
                f"cause: {cause}")
        return NumericalError(text, limit="cone_axis_region")
    turn = _line_turn_point(line)
    if turn is None and last["y"] > 0.25 * line.nodes[0]["y"]:
        return None  # not near the axis: the failure is the region's own (the caller re-raises it)
    if turn is None:
        text = (f"conical hopper: {line.name} cannot be continued toward the axis; near the axis the hoop-stress "
                f"terms (~1/y) of the region below it, whose psi is not the axis value, turn its minus-side "
                f"state (psi- - psi+ = {jump:.1f} deg at its last node, {len(line.nodes)} nodes), and the "
                f"wedge's structure of lines reflecting at the axis does not carry over to the cone "
                f"(docs/conical.md); cause: {cause}")
        return NumericalError(text, line.name, (last["x"], last["y"]), limit="cone_largest_jump")
    bound = (1.0 - math.sin(phi)) / (1.0 + math.sin(phi))
    near_axis = turn["y"] < 0.25 * line.nodes[0]["y"]
    where = ("; the wedge's lines reflecting at the axis have no conical counterpart" if near_axis else
             " (its jump was close to that bound from the vertex on)")
    text = (f"conical hopper: {line.name} cannot be continued toward the axis: the hoop-stress terms (~1/y) of "
            f"the region below it (psi not the axis value) lower p- until the jump is the largest a "
            f"discontinuity can carry (p-/p+ = (1 - sin phi)/(1 + sin phi) = {bound:.3f}, psi jumping 90 deg, "
            f"the line horizontal), {turn['y']:.3g} m from the axis{where} (docs/conical.md); "
            f"cause: {cause}")
    error = NumericalError(text, f"{line.name} turns horizontal", (turn["x"], turn["y"]), limit="cone_largest_jump")
    error.line_turn = turn
    return error


def _line_turn_point(line):
    """Where a line's ``psi`` jump passes 90 degrees (the line a principal plane of both states).

    Linear interpolation between the two line nodes on either side (extrapolation from the last
    two if the line failed within 15 degrees of the turn); ``None`` if it does not get there.
    Returns ``{"x", "y", "ratio"}``, ``ratio`` the smallest ``p-/p+`` up to there.
    """
    nodes = line.nodes
    jump = np.abs(np.array([n["psi_minus"] - n["psi_plus"] for n in nodes]))
    over = np.nonzero(jump >= 0.5 * math.pi)[0]
    if over.size:
        i = int(over[0])
    elif len(nodes) >= 2 and jump[-1] > math.radians(75.0) and jump[-1] > jump[-2]:
        i = len(nodes) - 1  # the line failed just before the turn: extrapolate from its last two nodes
    else:
        return None
    if i == 0:
        return None
    a, b = jump[i - 1], jump[i]
    t = (0.5 * math.pi - a) / (b - a)
    ratio = min(n["p_minus"] / n["p_plus"] for n in nodes[:i + 1])
    return {"x": nodes[i - 1]["x"] + t * (nodes[i]["x"] - nodes[i - 1]["x"]),
            "y": nodes[i - 1]["y"] + t * (nodes[i]["y"] - nodes[i - 1]["y"]), "ratio": ratio}


def _principal_seed(law, corner_field, vertex, r0, orientation, n, graded=False):
    """A seed across a self-similar corner field along the local direction farthest from both
    characteristics (perpendicular to the bisector of their downstream directions, as the
    straight seed is for the vertex state), from the wall at ``r0`` to the line's ray.

    ``psi`` turns across the corner field (by 28 degrees at the default angles, 39 at
    ``phi_w = 27.5``), so a straight seed set for the wall state is nearly characteristic at the
    line's end from ``phi_w`` of about 14 degrees (theta_w = 23, phi = 30); at a fully rough wall
    the field has a square-root layer as well (``psi`` falls steeply off the wall), where a
    straight seed is crossed by the arriving alpha lines the wrong way.  This curve keeps the
    seed's margin to both families everywhere.  In polar coordinates about the vertex
    ``d ln r / d theta = (t . e_r)/(t . e_theta)`` for the direction ``t``.  The seed's points are
    uniform in the angle, or with ``graded`` (a fully rough wall) closer toward the wall, where
    the layer is.
    """
    theta = np.linspace(corner_field.theta_wall, corner_field.theta_line, 40 * n + 1)
    _, psi = corner_field.s_psi(theta)
    eps = law.eps
    da = (orientation[0] * np.cos(psi - eps), orientation[0] * np.sin(psi - eps))
    db = (orientation[1] * np.cos(psi + eps), orientation[1] * np.sin(psi + eps))
    bx, by = da[0] + db[0], da[1] + db[1]
    tx, ty = -by, bx
    er = (np.cos(theta), np.sin(theta))
    et = (-np.sin(theta), np.cos(theta))
    along_r, along_t = tx * er[0] + ty * er[1], tx * et[0] + ty * et[1]
    if np.any(along_t == 0.0) or np.any(np.sign(along_t) != np.sign(along_t[0])):
        raise NumericalError("the corner field's seed curve turns along a ray", "seed", vertex)
    slope = along_r / along_t
    log_r = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(theta))])
    # points uniform in the angle, or graded toward a fully rough wall, where the layer is
    # (psi - psi_w ~ -sqrt(theta - theta_wall))
    t = (np.arange(n + 1) / n) ** (2 if graded else 1)
    at = corner_field.theta_wall + t * (corner_field.theta_line - corner_field.theta_wall)
    r = r0 * np.exp(np.interp(at, theta, log_r) if theta[-1] > theta[0] else np.interp(-at, -theta, log_r))
    return vertex[0] + r * np.cos(at), vertex[1] + r * np.sin(at)


def _vertex_seed(law, hopper, plus, vertex, on, p_minus, psi_b, d_line, eta, plus_orientation, q0, n, name,
                 corner_field, rough, closer=1.0):
    """The Cauchy data of a vertex region (:func:`_seed` of ``n`` intervals) and its first line node."""
    seed_x, seed_y, seed_p, seed_psi = _seed(law, hopper, vertex, on, p_minus, psi_b, d_line, plus_orientation, q0,
                                             n, name, corner_field, rough_wall=rough and on == "wall", closer=closer)
    first = _first_line_node(plus, seed_x[-1], seed_y[-1], seed_psi[-1], eta, d_line, law.phi)
    seed_p[-1] = first["p_minus"]
    downstream = (0.5 * (seed_x[0] + seed_x[-1]) - vertex[0], 0.5 * (seed_y[0] + seed_y[-1]) - vertex[1])
    return CauchyData(law, seed_x, seed_y, seed_p, seed_psi, downstream=downstream, where=f"seed of {name}"), first


def _refine_after(exc, name, intervals, limit):
    """Whether a vertex region that failed with ``exc`` is marched again on a seed twice as fine.

    A line within a degree or less of a characteristic (the weak reflected lines of steep,
    high-friction discharge, whose jumps fall by a third at each reflection toward the apex) follows
    the bending characteristics of the region above it.  Its nodes are where the region's own
    characteristics from the seed reach it; where they are too sparse (the line turning by 2-4
    times its margin in one step) the line node's Newton solve fails, the line turns tangent to a
    characteristic, or the cell beyond it inverts.  A finer seed is a finer line; the seed also
    moves closer to the vertex (by the square of the refinement: :func:`_seed`), where the vertex
    state is uniform to a smaller error, which the weakest lines need.  Only a failure of this
    region itself, not at a named limit, and while the seed keeps at most
    :data:`MAX_SEED_INTERVALS` intervals (``intervals`` now).
    """
    return (limit is None and exc.limit is None and 2 * intervals <= MAX_SEED_INTERVALS
            and (exc.where or "").split(",")[0] == name)


def _seed(law, hopper, vertex, on, p_minus, psi_b, d_line, orientation, q0, n, name, corner_field=None,
          rough_wall=False, closer=1.0):
    """Seed segment of a vertex region: from the boundary to the line, across the vertex state's s1.

    The segment runs perpendicular to the bisector of the two downstream characteristics of the
    vertex state, which is the direction farthest from both (the largest Cauchy margin).  Its
    values are the vertex state (uniform, exact to ``SEED_DISTANCE``, divided by ``closer`` on
    a refined seed), or at a load-free top corner the self-similar corner solution, on a curved
    seed along its local principal direction (:func:`_principal_seed`).
    """
    width = hopper.half_width(vertex, on)
    # The self-similar corner field is exact at any distance in a wedge; a uniform vertex state
    # only close to the vertex.  (In a cone the corner field neglects the hoop terms, whose
    # relative size near the corner is the distance over the corner's radius: 1e-3 at the seed.
    # Closer seeds lose the precision the line nodes need next to the singular corner.)
    r0 = (CORNER_SEED_DISTANCE if corner_field is not None else SEED_DISTANCE / closer) * width
    top_corner = on == "wall" and vertex[0] == hopper.geo.x_top
    if corner_field is None and top_corner and law.unit_weight > 0.0:
        # the surcharge dominates gravity only within q0/(rho g) of the corner
        r0 = min(r0, 1e-4 * q0 / law.unit_weight)
    if corner_field is not None:
        sx, sy = _principal_seed(law, corner_field, vertex, r0, orientation, n, graded=rough_wall)
        sp, spsi = corner_field.p_psi_at(sx, sy, vertex, law.unit_weight)
        return sx, sy, sp, spsi
    down = hopper.downstream(on)
    b0 = (vertex[0] + r0 * down[0], vertex[1] + r0 * down[1])
    da = downstream_direction(psi_b, law.phi, "alpha", orientation)
    db = downstream_direction(psi_b, law.phi, "beta", orientation)
    bis = (da[0] + db[0], da[1] + db[1])
    norm = math.hypot(*bis)
    ts = (-bis[1] / norm, bis[0] / norm)
    lam = ray_line_parameter(vertex, d_line, b0, ts, tol=1e-12)
    if lam is None:
        raise NumericalError(f"cannot start {name}: the seed runs along the line", name, vertex)
    if lam <= 0.0:
        raise NumericalError(f"cannot start {name}: the seed does not reach the line", name, vertex)
    d0 = (vertex[0] + lam * d_line[0], vertex[1] + lam * d_line[1])
    if top_corner:
        # the top corner's uniform state holds within q0 / (rho g) only (the seed is at 1e-4 of it),
        # not over the many cycles of a self-similar vertex net: its points stay uniform (graded,
        # the near-characteristic first line of the filling state just below its fan folded there)
        t = np.linspace(0.0, 1.0, n + 1)
    else:
        t = _seed_fractions(vertex, b0, d0, down, d_line, (da, db), n)
    sx = b0[0] + t * (d0[0] - b0[0])
    sy = b0[1] + t * (d0[1] - b0[1])
    return sx, sy, np.full_like(sx, p_minus), np.full_like(sx, psi_b)


def _seed_fractions(vertex, b0, d0, down, d_line, directions, n):
    """Fractions ``t`` (0 at the boundary end ``b0``, 1 at the line end ``d0``) of a vertex seed's points.

    In the uniform vertex state the net is self-similar about the vertex: the characteristics of
    one family from the seed meet the line at distances ``L(t)`` from the vertex, from ``L0`` (from
    ``b0``) down to ``l0 = |d0|``; those of the other family meet the boundary at ``B(t)``, from
    ``r0 = |b0|`` up to ``B1``; their reflections tile the line and the boundary with copies scaled
    by ``Q = (L0/l0)(B1/r0)`` per cycle.  Both traces are affine in ``t``: points uniform in ``t``
    put one step of ``(L0/l0 - 1)/n`` (relative) at the start of each cycle, which is large where
    the line is nearly characteristic of the family arriving at it (``Q`` ~ 1/angle: at
    ``theta_w = 15`` deg, ``phi_w = 0``, the line's steps jumped sevenfold once the seed's
    characteristics were used up, and the next node was beyond the wall).  Points uniform in
    ``ln B(t) - ln L(t)`` keep every step of both traces within the factor ``Q**(1/n)``; for an
    ordinary vertex (``Q`` of a few) they are close to uniform.
    """
    ratios = []
    for on_line in (True, False):
        # a family meeting the line from b0 (beyond d0), or the boundary from d0 (beyond b0)
        start, ray, own = (b0, d_line, d0) if on_line else (d0, down, b0)
        own_distance = math.hypot(own[0] - vertex[0], own[1] - vertex[1])
        hits = [ray_line_parameter(vertex, ray, start, d, tol=1e-12) for d in directions]
        hits = [h for h in hits if h is not None and h > own_distance]
        if len(hits) != 1:
            return np.linspace(0.0, 1.0, n + 1)  # not the two-sided vertex net: uniform points
        ratios.append(hits[0] / own_distance)
    ratio_line, ratio_boundary = ratios
    t = np.linspace(0.0, 1.0, 64 * n + 1)
    f = np.log1p(t * (ratio_boundary - 1.0)) - np.log1p((1.0 - t) * (ratio_line - 1.0))
    out = np.interp(np.linspace(f[0], f[-1], n + 1), f, t)
    out[0], out[-1] = 0.0, 1.0
    return out


def _first_line_node(plus, x, y, psi_minus, eta_vertex, d_line, phi):
    """The seed's end on the line, made to satisfy the jump conditions with the actual plus state."""
    p_plus, psi_plus = plus(x, y)
    eta, p_m, _ = nearest_uniform_jump(p_plus, psi_plus, psi_minus, phi, eta_vertex)
    return {"x": x, "y": y, "p_minus": p_m, "psi_minus": psi_minus, "eta": eta, "p_plus": p_plus,
            "psi_plus": psi_plus, "chord": d_line, "type_margin": math.nan}


def _first_wall_node_below(info, flat, boundary, x_out, region, keys):
    """The highest wall node of a region's net below the outlet (a dict of ``keys``), or None."""
    below = np.flatnonzero((boundary == BOUNDARY_CODES["wall"]) & (flat["x"] < x_out))
    if below.size == 0:
        return None
    i = below[np.argmax(flat["x"][below])]
    values = {"x": flat["x"][i], "y": flat["y"][i], "p": flat["p"][i], "psi": flat["psi"][i], "region": region}
    values.update({k: info[k][i] for k in ("u", "v") if k in keys})
    return values


def _line_graph(arrays):
    """``x`` of a line as a function of ``y`` (lines run from the axis to the wall or back)."""
    y, x = arrays["y"], arrays["x"]
    order = np.argsort(y, kind="stable")
    ys, xs = y[order], x[order]
    if np.any(np.diff(ys) <= 0.0):
        raise NumericalError("a discontinuity line is not a graph over y (it doubles back)",
                             point=(x[0], y[0]))
    return ys, xs


def _above(line_graph, x, y, tol):
    """True for points on the upstream (upper) side of a line, or beside its y-range."""
    ys, xs = line_graph
    x_line = np.interp(y, ys, xs)
    return (y > ys[-1]) | (y < ys[0]) | (x >= x_line - tol)


def _assemble(problem: HopperProblem, solution: dict) -> HopperResult:
    geo = problem.geometry
    law = solution["law"]
    x_out = geo.x_outlet
    tol = 1e-12 * geo.top_width
    line_arrays = [info["line"].arrays() for info in solution.get("lines", [])]
    with_velocity = "u" in solution["regions"][0]
    node_keys = ("x", "y", "p", "psi", "region") + (("u", "v") if with_velocity else ())
    graphs = [_line_graph(a) for a in line_arrays]
    # Keep what lies inside the hopper and above each region's downstream line; the node
    # arrays are filled in place (one copy of each field, whatever the number of regions).
    keeps = []
    for region, info in enumerate(solution["regions"], start=1):
        net = info["net"]
        keep = (net.y >= -tol) & (net.y <= net.x * math.tan(geo.theta_w_rad) + tol)
        if region <= len(graphs):
            keep &= _above(graphs[region - 1], net.x, net.y, tol)
        keeps.append(keep)
    total = int(sum(int(np.count_nonzero(k)) for k in keeps))
    dtypes = {"x": float, "y": float, "p": float, "psi": float, "region": np.int16, "a": np.int32,
              "b": np.int32, "m": np.int32, "boundary": np.int8}
    if with_velocity:
        dtypes.update({k: float for k in ("u", "v", "work_rate", "strain_rate")})
    nodes = {k: np.empty(total, dtype=d) for k, d in dtypes.items()}
    wall_parts = []
    below_outlet = []  # each region's first wall node below the outlet, kept or not
    start = 0
    for region, (info, keep) in enumerate(zip(solution["regions"], keeps), start=1):
        flat = info["net"].flat()
        codes = np.zeros(3, dtype=np.int8)
        codes[1] = BOUNDARY_CODES.get(info["left"], BOUNDARY_CODES["line"] if info["left"].startswith("line") else 0)
        codes[2] = BOUNDARY_CODES.get(info["right"], BOUNDARY_CODES["line"] if info["right"].startswith("line") else 0)
        boundary = codes[flat["kind"]]
        if info.get("top_corner_on_wall"):
            # The last data point of the first row is the top corner, on the wall.
            boundary[int(np.argmax(flat["y"][:info["net"].row_start[1]]))] = BOUNDARY_CODES["wall"]
        part = slice(start, start + int(np.count_nonzero(keep)))
        start = part.stop
        for k in ("x", "y", "p", "psi", "a", "b", "m"):
            nodes[k][part] = flat[k][keep]
        nodes["region"][part] = region
        nodes["boundary"][part] = boundary[keep]
        if with_velocity:
            for k in ("u", "v", "work_rate", "strain_rate"):
                nodes[k][part] = info[k][keep]
        on_wall = nodes["boundary"][part] == BOUNDARY_CODES["wall"]
        wall_parts.append({k: nodes[k][part][on_wall] for k in node_keys})
        below_outlet.append(_first_wall_node_below(info, flat, boundary, x_out, region, node_keys))
    psi_w = solution["wall_psi"]
    # Where a line meets the wall, one row per side: the plus side (region above) and the
    # vertex state of the region below.  The top corner carries the first region's vertex state.
    extra = {k: [] for k in node_keys}
    for state in solution.get("wall_vertex_states", []):
        for k in ("x", "y", "p", "region"):
            extra[k].append(state[k])
        extra["psi"].append(psi_w)
        if with_velocity:
            uv = solution["regions"][state["region"] - 1]["vertex_velocity"]
            extra["u"].append(uv[0])
            extra["v"].append(uv[1])
    for k_line, (info, arrays) in enumerate(zip(solution.get("lines", []), line_arrays), start=1):
        if info["line"].end_on == "wall":
            extra["x"].append(arrays["x"][-1])
            extra["y"].append(arrays["y"][-1])
            extra["p"].append(arrays["p_plus"][-1])
            extra["psi"].append(psi_w)
            extra["region"].append(k_line)
            if with_velocity:
                extra["u"].append(info["u_plus"][-1])
                extra["v"].append(info["v_plus"][-1])
    if "wall_points" in solution:  # wall values read off a net that covers the wall
        wall_parts.append(solution["wall_points"])
    if extra["x"]:
        wall_parts.append({k: np.asarray(v, dtype=float if k != "region" else np.int64) for k, v in extra.items()})
    wall_nodes = {k: np.concatenate([w[k] for w in wall_parts]) for k in node_keys}
    # from the top corner down; at a shared point the upper region first
    order = np.lexsort((wall_nodes["region"], -wall_nodes["x"]))
    wall_nodes = {k: v[order] for k, v in wall_nodes.items()}
    if wall_nodes["x"].size and wall_nodes["x"].min() >= x_out:
        # The last region on the wall keeps no wall node below the outlet: its downstream line
        # reaches the outlet beside the wall and its first wall node below lies under that line
        # (cut off with the nodes beyond it).  That node is still its own net's (the net goes on
        # past the line), and the table ends at the outlet between it and the last one above.
        extra_node = below_outlet[int(wall_nodes["region"][-1]) - 1]
        if extra_node is not None:
            wall_nodes = {k: np.append(v, extra_node[k]) for k, v in wall_nodes.items()}
    sigma_n, tau = wall_tractions(wall_nodes["p"], wall_nodes["psi"], geo.wall_outward_normal, law.phi)
    s_wall = np.hypot(wall_nodes["x"] - geo.x_top, wall_nodes["y"] - 0.5 * geo.top_width)
    wall_table = {"x": wall_nodes["x"], "y": wall_nodes["y"], "s": s_wall, "sigma_n": sigma_n, "tau": tau}
    if with_velocity:  # slip velocity, positive down the wall
        theta_w = geo.theta_w_rad
        wall_table["u_t"] = -(wall_nodes["u"] * math.cos(theta_w) + wall_nodes["v"] * math.sin(theta_w))
    wall_table["region"] = wall_nodes["region"]
    wall = _cut_at_outlet(wall_table, x_out)
    field = {
        "x": nodes["x"],
        "y": nodes["y"],
        "p": nodes["p"],
        "psi": np.mod(nodes["psi"], math.pi, out=nodes["psi"]),
        "region": nodes["region"],
        "alpha_line": nodes["a"],
        "beta_line": nodes["b"],
        "generation": nodes["m"],
        "boundary": nodes["boundary"],
        "below_outlet": nodes["x"] < x_out,
    }
    if with_velocity:
        field["u"], field["v"] = nodes["u"], nodes["v"]
        field["work_rate"] = nodes["work_rate"]
        field["strain_rate"] = nodes["strain_rate"]
    discontinuities = []
    for k, (info, arrays) in enumerate(zip(solution.get("lines", []), line_arrays), start=1):
        line = info["line"]
        for key in ("x", "y", "eta", "p_plus", "psi_plus", "p_minus", "psi_minus"):
            values = arrays[key]
            if key.startswith("psi"):
                values = np.mod(values, math.pi)
            field[f"disc{k}_{key}"] = values
        margins = _line_type_margins(arrays, law.phi, solution["regions"][k - 1]["orientation"],
                                     solution["regions"][k]["orientation"])
        velocity_items = {}
        if with_velocity:
            for key in ("u_plus", "v_plus", "u_minus", "v_minus"):
                field[f"disc{k}_{key}"] = np.asarray(info[key], dtype=float)
            velocity_items = _line_velocity_summary(arrays, info, law.phi)
        discontinuities.append({
            "k": k,
            "family": line.family,
            "start": [float(arrays["x"][0]), float(arrays["y"][0])] if k > 1 else list(info["vertex"]),
            "end": [float(arrays["x"][-1]), float(arrays["y"][-1])],
            "start_on": info["start_on"],
            "end_on": line.end_on or "outlet",
            "nodes": int(arrays["x"].size),
            "min_type_margin_deg": float(np.degrees(np.min(margins))),
            **velocity_items,
        })
        if "seed_refinement" in info:  # the region below was marched on a finer seed (_refine_after)
            discontinuities[-1]["seed_refinement"] = info["seed_refinement"]
        if "weak_jump" in info:  # a weak jump taken as the characteristic (_weak_vertex_region)
            discontinuities[-1]["weak_jump_deg"] = math.degrees(info["weak_jump"])
    for item, info in zip(discontinuities, solution.get("lines", [])):
        item["start"] = [float(info["vertex"][0]), float(info["vertex"][1])]
    forces = _wall_forces(wall, geo.conical)
    summary = {
        "granflow_version": __version__,
        "status": 0,
        "message": f"solved the {problem.top}-top {geo.kind} hopper ({problem.state})",
        "inputs": problem.inputs(),
        "nodes": int(nodes["x"].size),
        "regions": len(solution["regions"]),
        "generations": [info["net"].generations for info in solution["regions"]],
        "x_top": geo.x_top,
        "x_outlet": x_out,
        "wall_psi_deg": math.degrees(solution["wall_psi"]),
        "discontinuities": discontinuities,
        "wall_sigma_n_max": float(np.max(wall["sigma_n"])),
        "wall_sigma_n_mean": float(_mean_over_wall(wall)),
        "wall_force_normal": forces[0],
        "wall_force_shear": forces[1],
        "runtime_s": solution["runtime_s"],
        "compile_s": solution["compile_s"],
    }
    if "radial" in solution:
        field_ref = solution["radial"]
        summary["radial_field"] = {
            "s_axis": field_ref.s_axis,
            "s_wall": field_ref.s_wall,
            "psi_wall_deg": math.degrees(field_ref.psi_wall),
            "wall_stress_ratio": field_ref.wall_stress_ratio,
            "arc_radius": solution["radius"],
        }
    for name, values in field.items():
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise NumericalError(f"non-finite values in the field array {name!r}")
    summary["wall_teeth"] = _wall_teeth(problem, wall, solution.get("radial"))
    result = HopperResult(0, summary["message"], problem.inputs(), summary, field, wall)
    result.solution = solution
    from .checks import section_force

    summary["outlet_force"] = section_force(result, x_out)
    if with_velocity:
        from .checks import section_flux

        summary["discharge_rate"] = section_flux(result, x_out)
        from .checks import negative_work_fraction

        summary["negative_work_fraction"] = negative_work_fraction(result)
    else:
        summary["velocity"] = "not computed: in the filling state the material is at rest"
    for info in solution["regions"]:  # the result does not carry the triangulations along
        info["net"].stats.pop("triangulation", None)
    return result


def _wall_teeth(problem: HopperProblem, wall: dict, field=None) -> list:
    """Per wall region: the wall stress against the Jenike radial field's (discharge only).

    For each stretch of wall in one region (a tooth of the saw-toothed wall pressure) the peak,
    trough and mean (over the wall length) of ``sigma_n`` divided by the radial field's
    ``rho g r sigma_n/(rho g r)`` at the same height.  Empty when no radial field exists (or for
    the filling state, where there is none).  ``field``: the problem's radial field if the
    solve already shot it (the radial top), so that it is not shot twice (0.1 s for a cone).
    """
    if not problem.passive or problem.material.unit_weight == 0.0:
        return []
    geo = problem.geometry
    try:
        if field is None:
            field = exact.radial_field(geo.theta_w_rad, problem.material.phi_rad, geo.phi_w_rad, geometry=geo.kind)
    except ParameterError:
        return []
    r = np.hypot(wall["x"], wall["y"])
    reference = problem.material.unit_weight * r * field.wall_stress_ratio
    teeth = []
    for region in np.unique(wall["region"]):
        sel = np.flatnonzero(wall["region"] == region)
        if sel.size < 2:
            continue
        ratio = wall["sigma_n"][sel] / reference[sel]
        s = wall["s"][sel]
        teeth.append({
            "region": int(region),
            "x_top": float(wall["x"][sel[0]]),
            "x_bottom": float(wall["x"][sel[-1]]),
            "peak_ratio": float(np.max(ratio)),
            "trough_ratio": float(np.min(ratio)),
            "mean_ratio": float(np.trapezoid(wall["sigma_n"][sel], s) / np.trapezoid(reference[sel], s)),
        })
    return teeth


def _line_velocity_summary(arrays, info, phi):
    """Velocity discontinuity of a line: tangential jump, slip power and mobilised friction.

    With ``n`` the line normal and ``t = (-sin eta, cos eta)``, the tangential jump is
    ``(U- - U+) . t``; the power dissipated by the slip per unit length is
    ``-sigma_nt (U_A - U_B) . t``, ``A`` the side ``n`` points away from (a frictional slip
    works against the traction: positive); the mobilised friction is ``|sigma_nt| / sigma_n``.
    """
    eta = arrays["eta"]
    tx, ty = -np.sin(eta), np.cos(eta)
    du = np.asarray(info["u_minus"]) - np.asarray(info["u_plus"])
    dv = np.asarray(info["v_minus"]) - np.asarray(info["v_plus"])
    jump = du * tx + dv * ty
    from .physics import traction

    s_nn, s_nt = traction(arrays["p_plus"], arrays["psi_plus"], eta, phi)
    a_minus_b = -jump if info["normal_into_minus"] else jump  # (U_A - U_B) . t
    power = -s_nt * a_minus_b
    return {
        "velocity_jump_max": float(np.max(np.abs(jump))),
        "slip_power_min": float(np.min(power)),
        "mobilised_friction_max": float(np.max(np.abs(s_nt) / -s_nn)),
    }


def _line_type_margins(arrays, phi, plus_orientation, minus_orientation):
    zeta = arrays["eta"] + 0.5 * math.pi
    up = np.array([type_margin(z, p, phi, plus_orientation[0] == plus_orientation[1])
                   for z, p in zip(zeta, arrays["psi_plus"])])
    down = np.array([-type_margin(z, p, phi, minus_orientation[0] == minus_orientation[1])
                     for z, p in zip(zeta, arrays["psi_minus"])])
    return np.minimum(up, down)


def _wall_forces(wall: dict, conical: bool = False):
    """Normal and shear force on the wall (trapezoidal rule).

    Wedge: on one wall, N per metre out of plane, ``int sigma_n ds``.  Cone: over the whole
    conical wall, N, ``int sigma_n 2 pi y ds`` (the full circumference).
    """
    s = wall["s"]
    if conical:
        circle = 2.0 * math.pi * wall["y"]
        return float(np.trapezoid(wall["sigma_n"] * circle, s)), float(np.trapezoid(wall["tau"] * circle, s))
    return float(np.trapezoid(wall["sigma_n"], s)), float(np.trapezoid(wall["tau"], s))


def _cut_at_outlet(wall: dict, x_out: float) -> dict:
    """Keep the wall points above the outlet and end the table exactly at the outlet height.

    The last point is interpolated linearly between the last node above the outlet and the
    first one below it (second order, like the net).
    """
    x = wall["x"]
    above = x >= x_out
    out = {k: v[above] for k, v in wall.items()}
    below = np.flatnonzero(~above)
    if below.size and out["x"].size and out["x"][-1] > x_out:
        j = below[0]
        i = j - 1
        w = (x[i] - x_out) / (x[i] - x[j])
        for k, v in wall.items():
            if k == "region":
                out[k] = np.append(out[k], v[i])
            else:
                out[k] = np.append(out[k], (1 - w) * v[i] + w * v[j])
    return out


def _mean_over_wall(wall: dict) -> float:
    s, sigma = wall["s"], wall["sigma_n"]
    if s.size < 2 or s[-1] == s[0]:
        return float(np.mean(sigma))
    return float(np.trapezoid(sigma, s) / (s[-1] - s[0]))
