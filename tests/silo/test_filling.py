"""The filling (active) state: the structures its top corner demands, and their limits."""

import math

import numpy as np
import pytest

import granflow
from granflow import checks
from granflow.physics import corner_transition


def _wall_at(result, x):
    wall = result.wall
    order = np.argsort(wall["x"])
    return np.interp(x, wall["x"][order], wall["sigma_n"][order])


def _rankine_wall_stress(result, x):
    """``sigma_n`` of the active Rankine state on the wall: ``p (1 - sin phi cos 2 theta_w)``."""
    inp = result.inputs
    s_phi = math.sin(math.radians(inp["phi"]))
    p = (inp["surcharge"] + inp["density"] * inp["g"] * (result.summary["x_top"] - x)) / (1.0 + s_phi)
    return p * (1.0 - s_phi * math.cos(2.0 * math.radians(inp["theta_w"])))


def _rankine_wall_friction(theta_w, phi):
    """``tau/sigma_n`` the active Rankine state mobilises on a wall ``theta_w`` from the vertical."""
    s_phi = math.sin(math.radians(phi))
    return s_phi * math.sin(2.0 * math.radians(theta_w)) / (1.0 - s_phi * math.cos(2.0 * math.radians(theta_w)))


@pytest.mark.parametrize("surcharge", [0.0, 1000.0])
def test_filling_wall_in_the_top_regions_domain_of_determinacy_carries_the_rankine_state(surcharge):
    """theta_w > pi/4 - phi/2 (31 > 30 deg): the top state's alpha line from the corner runs
    outside the wall, so no characteristic enters the material at the corner ("determinate"):
    both families arrive at the wall from the top surface, the top data and the axis determine
    the whole wedge and the wall condition cannot be imposed.  The field is the active Rankine
    state, admissible on a fully rough wall (it mobilises tan(delta_R) < tan(phi), delta_R =
    29.98 deg here): no line, the wall stress is Rankine's to round-off at every resolution."""
    inputs = dict(theta_w=31.0, phi=30.0, phi_w=35.0, surcharge=surcharge, state="filling")
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, **inputs)
        assert result.summary["discontinuities"] == [] and result.solution.regions[0].structure == "top_state_to_wall"
        friction = checks.wall_friction_ratio(result)
        expected = _rankine_wall_friction(31.0, 30.0)
        assert expected < math.tan(math.radians(30.0))
        np.testing.assert_allclose(friction, expected, rtol=1e-9)
        wall = result.wall
        assert wall["x"][-1] == pytest.approx(result.summary["x_outlet"], rel=1e-12)
        np.testing.assert_allclose(wall["sigma_n"], _rankine_wall_stress(result, wall["x"]),
                                   rtol=1e-9, atol=1e-9 * wall["sigma_n"].max())
        x_top = result.summary["x_top"]
        for f in (0.8, 0.5, 0.2):
            assert abs(checks.vertical_balance(result, f * x_top)) < 1e-10


def test_filling_top_corner_criterion_sees_the_wall_in_the_top_domain():
    """The corner criterion: for theta_w below pi/4 - phi/2 the top state's alpha ray enters the
    material (a fan on a fully rough wall), above it no ray does ("determinate")."""
    phi = math.radians(30.0)
    for theta_w_deg, expected in ((29.9, "fan"), (30.1, "determinate"), (40.0, "determinate")):
        tw = math.radians(theta_w_deg)
        inside = lambda d: (math.cos(tw) * d[1] - math.sin(tw) * d[0] < 0) and d[0] < 0
        psi_w = tw + 0.25 * math.pi + 0.5 * phi
        kind, _ = corner_transition(0.5 * math.pi, psi_w, (-math.cos(tw), -math.sin(tw)), inside, phi, (-1.0, 1.0))
        assert kind == expected, theta_w_deg


def test_filling_structures_join_continuously_at_both_switches():
    """Both ends of the Rankine structure are continuous with their neighbours.  The rough fan
    (theta_w below 30 deg at phi 30) tends to the Rankine state as theta_w -> 30 (wall stress
    gap 6e-6 at 29, 6e-9 at 29.9).  At theta_w = 35 an ordinary wall with phi_w below the
    Rankine friction angle delta_R = 29.543 deg has a line from the corner; as phi_w -> delta_R
    the line turns onto the wall and the wall stress tends to Rankine's (gap ~ (delta_R -
    phi_w)^2: 1.9e-4 at 29, 1.4e-6 at 29.5); above delta_R the field is Rankine's."""
    base = dict(phi=30.0, state="filling", surcharge=1000.0)
    gaps = []
    for theta_w in (29.0, 29.9):
        result = granflow.solve_hopper(resolution=12, theta_w=theta_w, phi_w=35.0, **base)
        assert result.solution.regions[0].structure == "top_corner_fan"
        x = np.linspace(0.2, 0.95, 5) * result.summary["x_top"]
        gaps.append(np.max(np.abs(_wall_at(result, x) / _rankine_wall_stress(result, x) - 1.0)))
    assert gaps[1] < 1e-2 * gaps[0] and gaps[0] < 3e-5, gaps
    delta_r = math.degrees(math.atan(_rankine_wall_friction(35.0, 30.0)))
    assert delta_r == pytest.approx(29.5432, abs=1e-4)
    above = granflow.solve_hopper(resolution=12, theta_w=35.0, phi_w=delta_r + 0.05, **base)
    assert above.summary["discontinuities"] == []
    x = np.linspace(0.3, 1.3, 6)
    gaps = []
    for phi_w in (29.0, 29.5):
        below = granflow.solve_hopper(resolution=12, theta_w=35.0, phi_w=phi_w, **base)
        assert len(below.summary["discontinuities"]) == 1
        np.testing.assert_allclose(checks.wall_friction_ratio(below), math.tan(math.radians(phi_w)), rtol=1e-9)
        gaps.append(np.max(np.abs(_wall_at(below, x) / _wall_at(above, x) - 1.0)))
    assert gaps[1] < 2e-2 * gaps[0] and gaps[0] < 5e-4, gaps


def test_free_surface_filling_corner_root_next_to_the_edge_of_the_shooting_window():
    """Just beyond the wall friction of the top corner's fan the filling line is weak and its
    wall-side state nearly characteristic: shot from the wall, the wall values for which the shear
    jump has a root before the field's fold form a window, and the root lies within 1e-4 of its
    edge (the line 0.074 deg short of the fold here), which the scan of wall values missed ("the
    corner field could not be found").  Shot from the line back to the wall the residual is
    smooth (exact._corner_root_by_line): the root meets both jump conditions and the wall's psi."""
    from granflow import exact
    from granflow.physics import wall_psi

    theta_w, phi, phi_w = (math.radians(a) for a in (12.99, 38.86, 20.92))
    psi_w = float(wall_psi(theta_w + 0.5 * math.pi, phi, phi_w, "active", 0.5 * math.pi))
    field = exact.free_surface_corner(theta_w, phi, psi_w, "active", -2.639743039620578)
    s, psi = field.s_psi(np.array([field.theta_wall, field.theta_line]))
    assert psi[0] == pytest.approx(psi_w, abs=1e-9)
    jumps = exact._corner_jumps(field.theta_line, s[1], psi[1], math.sin(phi), field.top_factor, field.psi_top)
    assert max(abs(jumps[0]), abs(jumps[1])) < 1e-11
    assert field.s_wall == pytest.approx(0.708706, abs=2e-6)
    assert math.degrees(field.theta_line - field.theta_wall) == pytest.approx(12.9266, abs=1e-3)
    # the wall-side state at the line is close to characteristic (the fold: sin(phi) + cos 2 delta = 0)
    assert abs(math.sin(phi) + math.cos(2.0 * (psi[1] - field.theta_line))) < 0.02


def test_free_surface_filling_with_a_weak_corner_line_solves():
    """The case of the corner root next to the window's edge solves: five lines, wall friction
    tan(phi_w) at every wall row, tractions continuous across every line, vertical balance above
    three sections shrinking under refinement (2.4e-3 at resolution 12, 4.1e-4 at 24)."""
    inputs = dict(theta_w=12.99, phi=38.86, phi_w=20.92, state="filling")
    residual = {}
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, **inputs)
        assert len(result.summary["discontinuities"]) == 5
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(20.92)), rtol=1e-9)
        for k in range(1, 6):
            assert max(checks.traction_jumps(result, k)) < 1e-10
        x_top = result.summary["x_top"]
        residual[resolution] = max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2))
    assert residual[12] < 5e-3 and residual[24] < 0.3 * residual[12], residual


def test_free_surface_filling_corner_line_degenerates_to_the_top_characteristic():
    """A named limit: for a wall state just past the top state's psi (within about 0.5 deg here:
    theta_w 18.4, phi 31.44, phi_w 27.88, psi_w = 90.49 deg; at theta_w 23, phi 30 from phi_w
    about 28.6 deg up to the fan's 28.86) no line of the corner field exists.  Shot from a trial
    line back to the wall, the residual of the wall's psi is one-signed and falls toward the top
    state's alpha characteristic from the corner like a small power of the distance (exact ODE
    integrations: no discretisation), so its only root is that characteristic, a line of zero
    strength; the run stops with an error saying so.  (The roots found just outside the band lie
    0.0003 deg beyond the characteristic at phi_w = 28.5.)"""
    from scipy.integrate import solve_ivp

    from granflow import exact
    from granflow.errors import ConvergenceError
    from granflow.physics import wall_psi

    theta_w, phi, phi_w = (math.radians(a) for a in (18.4, 31.44, 27.88))
    psi_w = float(wall_psi(theta_w + 0.5 * math.pi, phi, phi_w, "active", 0.5 * math.pi))
    sin_phi = math.sin(phi)
    theta_wall = math.pi + theta_w
    theta_char = 1.5 * math.pi - (0.25 * math.pi + 0.5 * phi)
    residual = []
    for offset in np.radians([1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1]):
        s_minus, psi_minus = exact._corner_minus_state(theta_char + offset, sin_phi, 1.0 + sin_phi, 0.5 * math.pi)
        sol = solve_ivp(exact._corner_rhs, (theta_char + offset, theta_wall), [s_minus, psi_minus - theta_char - offset],
                        method="DOP853", rtol=1e-11, atol=1e-13, args=(sin_phi,))
        assert sol.status == 0
        residual.append(math.remainder(sol.y[1][-1] + theta_wall - psi_w, math.pi))
    residual = np.array(residual)
    assert np.all(residual > 0.0) and np.all(np.diff(residual) > 0.0), np.degrees(residual)
    slopes = np.diff(np.log(residual)) / math.log(10.0)  # log-log slope per decade: a small power
    assert np.all((slopes > 0.02) & (slopes < 0.3)), slopes
    with pytest.raises(ConvergenceError, match="degenerates to that characteristic") as failure:
        granflow.solve_hopper(theta_w=18.4, phi=31.44, phi_w=27.88, state="filling", resolution=12)
    assert failure.value.limit == "filling_characteristic_corner"


def _envelope_bend(result, x_points):
    """The inward bend ``d / s^2`` of the alpha line leaving each wall node (``d`` its distance
    from the wall at its second node past the wall, ``s`` the distance along), at ``x_points``."""
    net = result.solution.regions[0].net
    flat = net.flat()
    tan_w = math.tan(math.radians(result.inputs["theta_w"]))
    side = 1 if result.solution.regions[0].left == "wall" else 2
    on_wall = np.flatnonzero(flat["kind"] == side)
    xs, bends = [], []
    for k in on_wall:
        line = np.flatnonzero(flat["a"] == flat["a"][k])
        line = line[flat["b"][line] > flat["b"][k]]
        line = line[np.argsort(flat["b"][line])][:2]
        if line.size < 2:
            continue
        j = line[1]
        along = math.hypot(flat["x"][j] - flat["x"][k], flat["y"][j] - flat["y"][k])
        xs.append(flat["x"][k])
        bends.append((flat["x"][j] * tan_w - flat["y"][j]) / along ** 2)
    order = np.argsort(xs)
    return np.interp(x_points, np.asarray(xs)[order], np.asarray(bends)[order])


def test_fully_rough_filling_cone_under_a_surcharge_stops_where_the_envelope_stops_bending_in():
    """A named limit: the fully rough filling cone (top-corner fan, the wall the envelope of the
    alpha lines leaving it) under 5 kPa, theta_w 25.96, phi 25.44 deg.  The alpha lines' bend into
    the material shrinks down the wall (the hoop terms) and changes sign about 0.75 m above the
    apex, a converged height: above it, with the outlet there, the cone solves (wall friction
    tan(phi), vertical balance); the full cone stops with the error that names this, at points
    just below it (0.648, 0.684 m at resolutions 12, 24)."""
    inputs = dict(geometry="conical", theta_w=25.96, phi=25.44, phi_w=28.52, surcharge=5000.0, state="filling")
    x = np.array([1.3, 1.1, 0.9])
    bends, zeros = {}, {}
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, outlet_width=0.75, **inputs)
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(25.44)), rtol=1e-9)
        assert abs(checks.vertical_balance(result, 0.5 * (result.summary["x_top"] + result.summary["x_outlet"]))) < 1e-3
        bends[resolution] = _envelope_bend(result, x)
        slope = (bends[resolution][2] - bends[resolution][1]) / (x[2] - x[1])
        zeros[resolution] = x[2] - bends[resolution][2] / slope
        with pytest.raises(granflow.errors.NumericalError, match="stop curving into the material") as failure:
            granflow.solve_hopper(resolution=resolution, **inputs)
        assert 0.6 < failure.value.point[0] < zeros[resolution]
        assert failure.value.limit == "cone_rough_filling_envelope"
    assert np.all(bends[12] > 0.0) and np.all(np.diff(bends[12]) < 0.0)  # shrinking down the wall
    np.testing.assert_allclose(bends[24], bends[12], rtol=0.4)
    assert abs(zeros[24] - zeros[12]) < 0.03 and 0.7 < zeros[24] < 0.8, zeros
