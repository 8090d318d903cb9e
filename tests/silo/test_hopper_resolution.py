"""Valid wedge cases whose outcome depended on the resolution (issue 12, section 3).

Three causes, each fixed in the shared mechanism:

* a march stopped after the first row below the outlet: a wall or axis takes a node every other
  generation, so the triangles could leave a strip beside it above the outlet uncovered, and the
  outlet section (or a line's last node) was read outside the net (theta_w = 17, phi = 35,
  phi_w = 15 failed at resolutions 16 and 24);
* the corner scan bisected the edge where the shear root appears ten times only, and lost roots
  lying just inside it (smooth walls at phi = 30: no corner field at theta_w = 14 deg);
* a vertex seed with points uniform along it: where a line is nearly characteristic of the
  family arriving at it (smooth steep walls: 0.5-0.9 deg), the self-similar vertex net's cycles
  started with a step (Q - 1)/n, and the line's next node landed beyond the wall or the axis at
  generation 12 n + 2 (theta_w = 15, 16 deg, phi_w = 0, at resolutions 12-32).
"""

import math

import numpy as np
import pytest

import granflow
from granflow import checks, exact
from granflow.silo import vertices
from granflow.errors import NumericalError

SMOOTH = [dict(theta_w=14.0, phi=30.0, phi_w=0.0), dict(theta_w=15.0, phi=30.0, phi_w=0.0),
          dict(theta_w=16.0, phi=30.0, phi_w=0.0)]
NEAR_OUTLET = dict(theta_w=17.0, phi=35.0, phi_w=15.0)
# failed at resolution 12 and solved at 24: the outlet section read outside the last region
COARSE = [dict(theta_w=27.0, phi=30.0, phi_w=5.0),
          dict(theta_w=17.19, phi=25.11, phi_w=8.48, state="filling")]
CASES = SMOOTH + [NEAR_OUTLET] + COARSE
IDS = ["smooth14", "smooth15", "smooth16", "near_outlet", "theta27", "filling17"]


def _check_invariants(result, phi_w, phi, resolution):
    """Wall friction, traction continuity on every line, vertical balance (as test_hopper_flat).

    The balance converges (at 0.8 x_top: 2.8e-3, 1.2e-3, 2.2e-4 at resolutions 12, 24, 48 for
    theta_w = 17 deg; 1.6e-4, 7.2e-5, 9.0e-6 for the smooth theta_w = 15): bounded here at first order.
    """
    ratio = checks.wall_friction_ratio(result)
    friction = math.tan(math.radians(min(phi_w, phi)))  # a fully rough wall carries tan(phi)
    np.testing.assert_allclose(ratio, friction, rtol=1e-9, atol=1e-12)
    for k in range(1, len(result.summary["discontinuities"]) + 1):
        normal, shear = checks.traction_jumps(result, k)
        assert normal < 1e-9 and shear < 1e-9
    x_top = result.summary["x_top"]
    for f in (0.8, 0.5):
        assert abs(checks.vertical_balance(result, f * x_top)) < 0.05 / resolution


@pytest.mark.parametrize("resolution", [12, 24])
@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_formerly_failing_cases_solve(case, resolution):
    result = granflow.solve_hopper(resolution=resolution, **case)
    assert result.summary["status"] == 0
    assert result.summary["discontinuities"][-1]["end_on"] == "outlet"
    _check_invariants(result, case["phi_w"], case["phi"], resolution)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_formerly_failing_cases_solve_at_48(case):
    _check_invariants(granflow.solve_hopper(resolution=48, **case), case["phi_w"], case["phi"], 48)


def _outcome(case, resolution):
    try:
        granflow.solve_hopper(resolution=resolution, **case)
    except NumericalError as exc:
        return type(exc).__name__
    return "ok"


@pytest.mark.slow
@pytest.mark.parametrize("case", [SMOOTH[1], SMOOTH[2], NEAR_OUTLET, COARSE[0]],
                         ids=["smooth15", "smooth16", "near_outlet", "theta27"])
def test_outcome_does_not_depend_on_the_resolution(case):
    outcomes = {n: _outcome(case, n) for n in (12, 16, 24, 32, 48)}
    assert len(set(outcomes.values())) == 1, outcomes


def test_outlet_section_is_inside_the_last_region():
    # line 14 ends on the outlet section; the region below it used to stop one row too early
    result = granflow.solve_hopper(resolution=16, **NEAR_OUTLET)
    x_out = result.summary["x_outlet"]
    assert checks.section_force(result, x_out) == pytest.approx(result.summary["outlet_force"])
    for info in result.solution.regions[1:]:
        assert info.net.stopped_by in ("outlet", "domain of determinacy exhausted")


@pytest.mark.parametrize("theta_w", [14.0, 14.4, 14.5, 14.8])
def test_smooth_wall_corner_roots_are_found(theta_w):
    # these roots lie within 5e-4 of s_wall of the edge where the shear root appears
    th, phi = math.radians(theta_w), math.radians(30.0)
    field = exact.free_surface_corner(th, phi, th, "discharge", -1.980755314585466)
    # the line is a ray between the wall ray and a right angle from it, and meets both jump
    # conditions with the top state (the corner field is exact: no resolution enters)
    assert field.theta_wall < field.theta_line < field.theta_wall + 0.5 * math.pi
    s, psi = field.s_psi(np.array([field.theta_line]))
    r1, r2 = exact._corner_jumps(field.theta_line, s, psi, math.sin(phi), field.top_factor, field.psi_top)
    assert abs(r1[0]) < 1e-9 and abs(r2[0]) < 1e-9
    # s_wall varies smoothly with theta_w (1.488 at 14 deg, 1.462 at 14.8: -0.033 per degree)
    assert field.s_wall == pytest.approx(1.48824 - 0.0329 * (theta_w - 14.0), abs=5e-4)


def test_seed_steps_stay_within_the_cycle_ratio():
    """The seed of a vertex whose line is nearly characteristic of the arriving family: the traces
    of both families' characteristics from the seed points (on the line and on the boundary) have
    log-steps of at most ln(Q)/n, where points uniform along the seed had a first step of (Q-1)/n."""
    eps = math.radians(60.0)  # pi/4 + phi/2 at phi = 30
    psi, gamma, n = 0.0, math.radians(0.7), 12
    da = (math.cos(psi - eps), math.sin(psi - eps))
    db = (math.cos(psi + eps), math.sin(psi + eps))
    vertex = (0.0, 0.0)
    # the line 0.7 deg off the alpha direction, the boundary along the bisector's normal side
    d_line = (math.cos(psi - eps + gamma), math.sin(psi - eps + gamma))
    down = (math.cos(psi + 0.3), math.sin(psi + 0.3))
    b0 = (1e-6 * down[0], 1e-6 * down[1])
    lam = 2e-6
    d0 = (lam * d_line[0], lam * d_line[1])
    t = vertices._seed_fractions(vertex, b0, d0, down, d_line, (da, db), n)
    assert t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    points = np.array(b0)[None, :] + t[:, None] * (np.array(d0) - np.array(b0))[None, :]
    traces = []
    for ray in (d_line, down):
        hits = []
        for d in (da, db):
            h = [granflow.physics.ray_line_parameter(vertex, ray, tuple(p), d, tol=1e-12) for p in points]
            hits.append(np.array([math.inf if v is None else v for v in h]))
        traces.append(hits)
    line_trace = traces[0][0]  # alpha, nearly along the line, meets it far out
    boundary_trace = traces[1][1]  # beta meets the boundary
    q = (line_trace[0] / line_trace[-1]) * (boundary_trace[-1] / boundary_trace[0])
    assert q > 20.0  # a nearly characteristic line: a large cycle ratio
    for trace in (line_trace, boundary_trace):
        steps = np.abs(np.diff(np.log(trace)))
        assert np.max(steps) <= math.log(q) / n * (1.0 + 1e-6)
    uniform_first = (line_trace[0] / line_trace[-1] - 1.0) / n
    assert uniform_first > 3.0 * math.log(q) / n


def test_a_section_just_below_an_axis_vertex_is_read_in_the_region_below_both_lines():
    """The section 0.2 of the height above the outlet passes 2.4e-4 m below the axis vertex of
    lines 9 and 10 (theta_w = 12.13, phi = 26.29, phi_w = 8.87): its points within 1e-6 m of the
    axis lie below line 10's first stored node (the seed's end, not the vertex), were counted in
    the region above it and read outside that region's net.  A line now runs from its vertex."""
    inputs = dict(theta_w=12.13, phi=26.29, phi_w=8.87)
    result = granflow.solve_hopper(resolution=12, **inputs)
    x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
    x_cut = x_out + 0.2 * (x_top - x_out)
    vertex = [d["start"] for d in result.summary["discontinuities"] if d["start_on"] == "axis"
              and 0.0 < d["start"][0] - x_cut < 1e-3]
    assert len(vertex) == 1  # the case still has a vertex just above the section
    k = next(d["k"] for d in result.summary["discontinuities"] if d["start"] == vertex[0])
    region = checks._region_of(result, np.array([x_cut]), np.array([1e-7]))
    assert region[0] == k + 1
    assert abs(checks.vertical_balance(result, x_cut)) < 0.05 / 12


def test_the_wall_table_ends_at_the_outlet_when_the_last_line_reaches_the_outlet_beside_the_wall():
    """theta_w = 28.35, phi = 25.62, phi_w = 8.12: the last line reaches the outlet 1.1 mm from the
    wall, and the first wall node below the outlet lies under it (cut off with the nodes beyond
    the line): the wall table ended 14 mm above the outlet.  It now ends at the outlet height,
    interpolated in the wall region's own net, with the wall friction exact there too."""
    result = granflow.solve_hopper(theta_w=28.35, phi=25.62, phi_w=8.12, resolution=12)
    lines = result.summary["discontinuities"]
    x_out = result.summary["x_outlet"]
    assert lines[-1]["end_on"] == "outlet" and x_out * math.tan(math.radians(28.35)) - lines[-1]["end"][1] < 2e-3
    wall = result.wall
    assert wall["x"][-1] == pytest.approx(x_out, rel=1e-12)
    assert wall["region"][-1] == wall["region"][-2]  # the same wall region, not the one below the line
    assert wall["sigma_n"][-2] < wall["sigma_n"][-1] < 1.2 * wall["sigma_n"][-2]  # rising toward the outlet
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(8.12)), rtol=1e-9)
