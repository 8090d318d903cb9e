"""The double-shearing velocity engine (the reference paper's eqs. 10-11) on single nets."""

import math

import numpy as np
import pytest

from granflow.silo import solve
from granflow.net import Net, Row
from granflow.problem import HopperProblem
from granflow.errors import NumericalError
from granflow.net.velocity import (SlipBoundary, characteristic_residuals, double_shearing_residuals, march_velocity,
                                   node_gradient, psi_gradient)

PHI = math.radians(30.0)


def test_characteristic_relations_are_equations_10_and_11():
    rng = np.random.default_rng(3)
    for _ in range(20):
        psi = rng.uniform(-1.5, 1.5)
        grad_psi, u = rng.normal(size=2), rng.normal(size=2)
        ux, uy, vx = rng.normal(size=3)
        vy = -ux  # eq. (10)
        s2, c2, s = math.sin(2 * psi), math.cos(2 * psi), math.sin(PHI)
        # eq. (11) solved for uy
        uy = ((ux - vy) * s2 - vx * c2 + s * vx - 2 * s * (u @ grad_psi)) / (c2 + s)
        grad_u = np.array([[ux, uy], [vx, vy]])
        assert max(abs(r) for r in double_shearing_residuals(grad_u, u, psi, grad_psi, PHI)) < 1e-12
        assert max(abs(r) for r in characteristic_residuals(grad_u, u, psi, grad_psi, PHI)) < 1e-12
        # and a gradient violating (11) violates the characteristic relations
        grad_u[0, 0] += 0.1  # violates (10)
        assert max(abs(r) for r in characteristic_residuals(grad_u, u, psi, grad_psi, PHI)) > 1e-6


def _radial_velocity_errors(resolution):
    problem = HopperProblem(top="radial", resolution=resolution)
    solution = solve._solve_radial_top(problem)
    net, field, radius = solution.regions[0].net, solution.radial, solution.radius
    theta_w = problem.geometry.theta_w_rad
    first = net.rows[0]
    theta = np.arctan2(first.y, first.x)
    u_r = -field.F(theta)  # inlet speed 1 m/s on the axis
    u, v = march_velocity(net, PHI, u_r * np.cos(theta), u_r * np.sin(theta), left=SlipBoundary((1.0, 0.0)),
                          right=SlipBoundary((math.cos(theta_w), math.sin(theta_w))))
    f = net.flat()
    u_ex, v_ex = field.velocity_at(f["x"], f["y"], scale=radius)
    return f, u, v, np.max(np.hypot(u - u_ex, v - v_ex) / np.hypot(u_ex, v_ex)), theta_w


def test_radial_velocity_field_converges_at_second_order():
    errors = [_radial_velocity_errors(n)[3] for n in (12, 24, 48)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= 1.8), orders
    assert errors[-1] < 2e-4


def test_boundary_velocity_conditions():
    f, u, v, _, theta_w = _radial_velocity_errors(12)
    axis, wall = f["kind"] == 1, f["kind"] == 2
    assert np.all(v[axis] == 0.0)
    normal = np.array([math.cos(theta_w + math.pi / 2), math.sin(theta_w + math.pi / 2)])
    assert np.max(np.abs(u[wall] * normal[0] + v[wall] * normal[1])) < 1e-12 * np.max(np.abs(u[wall]))
    assert np.all(u[wall] < 0.0)  # the material slides down the wall


def _kinematic_net(psi_of, y_data, x_data, phi, orientation=(-1.0, -1.0)):
    """A characteristic net of a prescribed psi field (no stress solve), from a data row."""
    eps = 0.25 * math.pi + 0.5 * phi
    sa, sb = orientation
    rows = [Row(np.asarray(x_data, float), np.asarray(y_data, float), np.ones(len(y_data)),
                psi_of(np.asarray(x_data, float), np.asarray(y_data, float)), 0, np.zeros(len(y_data), dtype=np.int8))]
    while len(rows[-1]) > 1:
        prev = rows[-1]
        xa, ya, pa = prev.x[:-1], prev.y[:-1], prev.psi[:-1]
        xb, yb, pb = prev.x[1:], prev.y[1:], prev.psi[1:]
        pc = 0.5 * (pa + pb)
        for _ in range(60):
            ma, mb = 0.5 * (pa + pc), 0.5 * (pb + pc)
            ca, s_a = sa * np.cos(ma - eps), sa * np.sin(ma - eps)
            cb, s_b = sb * np.cos(mb + eps), sb * np.sin(mb + eps)
            det = cb * s_a - ca * s_b
            la = (cb * (yb - ya) - s_b * (xb - xa)) / det
            xc, yc = xa + la * ca, ya + la * s_a
            new = psi_of(xc, yc)
            if np.max(np.abs(new - pc)) < 1e-14:
                break
            pc = new
        rows.append(Row(xc, yc, np.ones(xc.size), pc, prev.n0 + 1, np.zeros(xc.size, dtype=np.int8)))
    return Net.from_rows(rows, orientation, name="kinematic")


def test_rigid_rotation_is_reproduced():
    """Physics notes: a rigid rotation about a point satisfies eqs. 10-11 in any psi = theta + f(r) about it."""
    centre = (1.0, -4.0)  # psi near 0 on the data row: it is a good Cauchy line
    omega = 0.7

    def psi_of(x, y):
        r = np.hypot(x - centre[0], y - centre[1])
        return np.arctan2(y - centre[1], x - centre[0]) - 0.5 * math.pi + 0.3 * np.sin(r)

    errors = []
    for n in (10, 20, 40):
        y0 = np.linspace(0.0, 1.0, n + 1)
        x0 = np.full_like(y0, 1.0)
        net = _kinematic_net(psi_of, y0, x0, PHI)
        f = net.flat()
        # rigid rotation U = omega k x (r - c): u = -omega (y - yc), v = omega (x - xc)
        first = net.rows[0]
        u, v = march_velocity(net, PHI, -omega * (first.y - centre[1]), omega * (first.x - centre[0]))
        ue, ve = -omega * (f["y"] - centre[1]), omega * (f["x"] - centre[0])
        errors.append(np.max(np.hypot(u - ue, v - ve)) / omega)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 3e-4 and np.all(orders > 1.8), (errors, orders)


def test_psi_gradient_is_exact_for_quadratic_fields():
    y0 = np.linspace(0.0, 1.0, 9)
    net = _kinematic_net(lambda x, y: 0.1 + 0.2 * x - 0.3 * y + 0.05 * x * y, y0, np.ones_like(y0), PHI)
    f = net.flat()
    gx, gy = psi_gradient(net)
    # psi is quadratic: the fit reproduces its gradient to round-off wherever a quadratic is
    # fitted (all but the few corner nodes, fitted by a plane)
    error = np.hypot(gx - (0.2 + 0.05 * f["y"]), gy - (-0.3 + 0.05 * f["x"]))
    assert np.mean(error < 1e-10) > 0.8
    assert np.max(error) < 1e-2



def _crowded_net(spread):
    """A net in index space (rows m = 0..8, alpha lines a = 0..8, b = a + m) whose alpha lines
    3, 4 and 5 meet every beta line at one point, up to ``spread`` across it: the crowding
    layer at a wall that envelopes the alpha lines (granflow.net.corner), where a node's 3 x 3
    block holds three points along the wall."""
    rows = []
    for m in range(9):
        a = np.arange(9)
        b = a + m
        off = np.maximum(np.abs(a - 4) - 1, 0).astype(float) ** 2 + spread * (a - 4)
        x = 0.1 * b + 0.01 * off
        y = 0.05 * b + off
        rows.append(Row(x, y, np.zeros(9), np.zeros(9), m, np.zeros(9, dtype=np.int8)))
    return Net.from_rows(rows, (1.0, 1.0), name="crowded")


def test_a_node_gradient_on_a_block_along_one_line_widens_the_block():
    """Where the 3 x 3 block's nodes lie on one line to round-off (the fully rough corner region at
    theta_w = 20.54, phi = 44.26, phi_w = 47.29 deg, from resolution 36 on: alpha lines 1e-9 apart
    across the wall, 0.03 m along it), the 5 x 5 block, reaching the alpha lines farther out,
    fits: a linear field's gradient is exact there as everywhere."""
    net = _crowded_net(1e-12)
    f = net.flat()
    field = 2.0 * f["x"] - 3.0 * f["y"] + 0.5
    gx, gy = node_gradient(net, field)
    np.testing.assert_allclose(gx, 2.0, atol=1e-6)
    np.testing.assert_allclose(gy, -3.0, atol=1e-6)
    # a block one line wide everywhere fits nowhere: the error names a node
    flat_rows = [Row(0.1 * (np.arange(9) + m), 0.05 * (np.arange(9) + m), np.zeros(9), np.zeros(9), m,
                     np.zeros(9, dtype=np.int8)) for m in range(9)]
    with pytest.raises(NumericalError, match="cannot fit a node gradient in line: isolated nodes"):
        node_gradient(Net.from_rows(flat_rows, (1.0, 1.0), name="line"), field)


def test_node_gradients_only_where_asked():
    """``at`` restricts the fits to its nodes (NaN elsewhere); the others still serve as
    neighbours, so the gradients at the fitted nodes are those of the full fit."""
    net = _crowded_net(1e-3)
    f = net.flat()
    field = np.sin(f["x"]) + f["y"] ** 2
    at = f["b"] % 3 == 0
    full = node_gradient(net, field)
    some = node_gradient(net, field, at=at)
    for g_full, g_some in zip(full, some):
        assert np.all(np.isnan(g_some[~at]))
        np.testing.assert_array_equal(g_some[at], g_full[at])


# ---- the velocity field of whole hoppers -------------------------------------------------

import granflow  # noqa: E402
from granflow import checks  # noqa: E402


@pytest.fixture(scope="module")
def flat_run():
    return granflow.solve_hopper(resolution=12, inlet_velocity=0.1)


def test_top_rankine_region_translates_uniformly(flat_run):
    f = flat_run.field
    top = f["region"] == 1
    # psi = 0 there: grad psi vanishes to round-off and so does the rotation term
    assert np.max(np.abs(f["u"][top] + 0.1)) < 1e-15 and np.max(np.abs(f["v"][top])) < 1e-15


def test_wall_and_axis_conditions_and_normal_continuity(flat_run):
    f = flat_run.field
    theta_w = math.radians(23.0)
    wall, axis = f["boundary"] == 2, f["boundary"] == 1
    normal = (math.cos(theta_w + math.pi / 2), math.sin(theta_w + math.pi / 2))
    assert np.max(np.abs(f["u"][wall] * normal[0] + f["v"][wall] * normal[1])) < 1e-12
    assert np.all(f["v"][axis] == 0.0)
    assert np.all(flat_run.wall["u_t"] > 0.0)  # slides down the wall
    for k, line in enumerate(flat_run.summary["discontinuities"], start=1):
        eta = f[f"disc{k}_eta"]
        jump_n = ((f[f"disc{k}_u_minus"] - f[f"disc{k}_u_plus"]) * np.cos(eta)
                  + (f[f"disc{k}_v_minus"] - f[f"disc{k}_v_plus"]) * np.sin(eta))
        assert np.max(np.abs(jump_n)) < 1e-12
        # the tangential velocity jumps: these are the velocity discontinuities, and they dissipate
        assert line["velocity_jump_max"] > 1e-3
        assert line["slip_power_min"] > 0.0
        assert line["mobilised_friction_max"] < math.tan(math.radians(30.0))


def test_mass_flux_is_the_inlet_flux_through_every_section():
    errors = []
    for n in (12, 24):
        result = granflow.solve_hopper(resolution=n, inlet_velocity=0.1)
        inlet = 0.1 * result.inputs["top_width"]
        x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
        flux = [checks.section_flux(result, x) for x in np.linspace(x_out, 0.95 * x_top, 9)]
        errors.append(np.max(np.abs(np.array(flux) / inlet - 1.0)))
        assert result.summary["discharge_rate"] == pytest.approx(inlet, rel=5e-3)
    assert errors[0] < 5e-3 and errors[1] < errors[0] / 2.0, errors


def test_radial_top_run_carries_the_radial_velocity_field():
    result = granflow.solve_hopper(top="radial", resolution=24, inlet_velocity=0.1)
    f = result.field
    from granflow import exact

    field = exact.radial_field(math.radians(23.0), math.radians(30.0), math.radians(11.5))
    radius = result.summary["radial_field"]["arc_radius"]
    u_ex, v_ex = field.velocity_at(f["x"], f["y"], scale=0.1 * radius)
    assert np.max(np.hypot(f["u"] - u_ex, f["v"] - v_ex) / np.hypot(u_ex, v_ex)) < 1e-3


def test_filling_state_computes_no_velocity():
    result = granflow.solve_hopper(resolution=8, state="filling", surcharge=500.0)
    assert "u" not in result.field and "u_t" not in result.wall
    assert "at rest" in result.summary["velocity"]


def test_stress_power_of_simple_shears():
    from granflow.physics import stress_power

    p, phi = 100.0, PHI
    # stretching along x (D = diag(1, -1)): positive when s1 (least compressive) is along x
    assert stress_power(p, 0.0, phi, 1.0, 0.0, 0.0, -1.0) == pytest.approx(2 * p * math.sin(phi))
    assert stress_power(p, math.pi / 2, phi, 1.0, 0.0, 0.0, -1.0) == pytest.approx(-2 * p * math.sin(phi))
    # a rigid rotation does no work
    assert stress_power(p, 0.3, phi, 0.0, -1.0, 1.0, 0.0) == pytest.approx(0.0, abs=1e-12)


def test_negative_fraction_counts_deforming_area_only():
    from granflow.checks import fraction_negative

    work = np.array([1.0, -2.0, 3.0, -4.0, 0.0, -5.0])
    rate = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 0.0])  # the last two are rigid
    assert fraction_negative(work, rate) == pytest.approx(0.5)


def test_work_rate_of_the_radial_field_is_the_exact_one():
    """In the radial field sigma:D = 2 V R F q (1 + sin phi cos 2d) / (r^2 (cos 2d + sin phi)) > 0."""
    from granflow import exact

    result = granflow.solve_hopper(top="radial", resolution=24, inlet_velocity=0.1)
    f = result.field
    field = exact.radial_field(math.radians(23.0), math.radians(30.0), math.radians(11.5))
    radius = result.summary["radial_field"]["arc_radius"]
    r, theta = np.hypot(f["x"], f["y"]), np.arctan2(f["y"], f["x"])
    delta = field.psi(theta) - theta
    s = math.sin(PHI)
    q = f["p"] * s
    expected = 2 * 0.1 * radius * field.F(theta) * q * (1 + s * np.cos(2 * delta)) / (r ** 2 * (np.cos(2 * delta) + s))
    inside = ~f["below_outlet"]
    assert np.median(np.abs(f["work_rate"][inside] / expected[inside] - 1.0)) < 1e-3
    assert np.max(np.abs(f["work_rate"][inside] / expected[inside] - 1.0)) < 3e-2
    assert result.summary["negative_work_fraction"] == 0.0


def test_axisymmetric_characteristic_relations_follow_from_the_equations():
    """With the hoop strain rate, ``u_x + v_y + v/y = 0`` and eq. (11) unchanged (the axisymmetric
    double-shearing equations), the characteristic relations gain ``-+ cos(phi) v/(2 y)``.

    A velocity gradient satisfying both equations is built at random points and the residuals of
    the plane relations (:func:`characteristic_residuals`) must equal exactly those terms.
    """
    rng = np.random.default_rng(7)
    for _ in range(20):
        phi = rng.uniform(0.2, 0.9)
        psi, y = rng.uniform(-1.5, 1.5), rng.uniform(0.1, 2.0)
        u, grad_psi = rng.normal(size=2), rng.normal(size=2)
        a, b = rng.normal(size=2)
        d = -u[1] / y - a  # incompressibility with the hoop strain rate
        s2, c2 = math.sin(2 * psi), math.cos(2 * psi)
        # eq. (11): (a - d) s2 - (c + b) c2 - sin(phi) (b - c + 2 U . grad psi) = 0, solved for c
        rot = 2.0 * float(u @ grad_psi)
        c = ((a - d) * s2 - b * c2 - math.sin(phi) * (b + rot)) / (c2 - math.sin(phi))
        grad_u = np.array([[a, b], [c, d]])
        r10, r11 = double_shearing_residuals(grad_u, u, psi, grad_psi, phi)
        assert abs(r10 + u[1] / y) < 1e-12 and abs(r11) < 1e-10
        r_alpha, r_beta = characteristic_residuals(grad_u, u, psi, grad_psi, phi)
        hoop = 0.5 * math.cos(phi) * u[1] / y
        assert r_alpha == pytest.approx(-hoop, abs=1e-10)
        assert r_beta == pytest.approx(hoop, abs=1e-10)
