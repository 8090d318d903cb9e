"""The free-surface corner of a fully rough wall: no self-similar field regular at the wall meets the
top state; the field is the envelope corner, the limit of ordinary corners."""

import math

import numpy as np
import pytest

from granflow import exact

# --------------------------------------------------------------------------------------------
# the free-surface corner of a fully rough wall: no self-similar field regular at the wall


def _rough_corner(theta_w=23.0, phi=30.0):
    return exact.rough_wall_corner_family(math.radians(theta_w), math.radians(phi))


def test_fully_rough_wall_is_a_degenerate_node_of_the_corner_ode():
    """The wall state (delta = eps - pi, s = cos(theta_w + phi)/cos(phi)) is a critical point of the
    corner ODE written as (theta, s, delta)' = (D, N_s, N_delta), on the curve of critical points
    s = -cos(theta + phi)/cos(phi) (the centred fan of alpha rays); its Jacobian has the eigenvalue
    0 along that curve and the double eigenvalue 4 sin(phi) s_wall cos(phi) with one eigenvector
    (a Jordan block: a degenerate node)."""
    phi, theta_w = math.radians(30.0), math.radians(23.0)
    family = _rough_corner()
    # the regular wall value is the alpha relation along the wall (the Goursat wall's dp/ds)
    assert family.s_wall == pytest.approx(math.cos(theta_w + phi) / math.cos(phi), rel=1e-14)
    assert family.rate == pytest.approx(4 * math.sin(phi) * math.cos(theta_w + phi), rel=1e-14)
    vector = exact._corner_field_vector
    for fan in np.radians([0.0, 10.0, 30.0]):  # the curve of critical points: the centred fan
        theta = math.pi + theta_w + fan
        point = np.array([theta, -math.cos(theta + phi) / math.cos(phi), family.delta_wall])
        assert np.max(np.abs(vector(point, math.sin(phi)))) < 1e-15
    jac, rate = family.jacobian, family.rate
    eigenvalues = np.sort(np.linalg.eigvals(jac).real)
    np.testing.assert_allclose(eigenvalues, [0.0, rate, rate], atol=1e-4)  # split ~sqrt(FD error)
    singular = np.linalg.svd(jac - rate * np.eye(3), compute_uv=False)
    assert singular[-1] < 1e-8 < 0.5 < singular[-2]  # rank 2: one eigenvector only
    a = jac - rate * np.eye(3)
    assert np.max(np.abs(a @ family.e1)) < 1e-8 and np.max(np.abs(a @ family.e2 - family.e1)) < 1e-8
    assert family.e1[0] + family.e1[2] == 0.0  # along e1 psi = theta + delta stays psi_w


def test_fields_regular_at_a_fully_rough_wall_solve_the_corner_ode_and_turn_psi_up():
    """Each member of the one-parameter family leaving the wall solves the corner ODE in theta
    (checked against an independent integration in theta from a point of the member), starts at
    the wall state, and has psi > psi_w next to the wall, (psi - psi_w)/xi -> 0 like 1/ln(1/xi)."""
    from scipy.integrate import solve_ivp

    family = _rough_corner()
    sin_phi = math.sin(family.phi)
    psi_w = family.theta_wall + family.delta_wall
    for log_b in (-2.0, 1.0, 4.0):
        theta, s, psi = family.profile(log_b)
        xi = theta - family.theta_wall
        assert xi[0] < 1e-6 and abs(s[0] - family.s_wall) < 1e-6 and abs(psi[0] - psi_w) < 1e-6
        assert np.all(np.diff(theta) > 0.0)
        assert np.all(psi[1:] > psi_w)  # every member turns psi up, away from the top state
        # (psi - psi_w)/xi shrinks toward the wall: the ratio at xi/100 is below that at xi
        near = xi < 0.1 * xi[-1]
        ratio = (psi - psi_w)[near] / xi[near]
        assert ratio[0] < ratio[-1]
        # independent check of the ODE: integrate in theta from a point at a tenth of the span
        k = int(np.argmax(xi > 0.1 * xi[-1]))
        m = int(np.argmax(xi > 0.8 * xi[-1]))
        ref = solve_ivp(exact._corner_rhs, (theta[k], theta[m]), [s[k], psi[k] - theta[k]],
                        method="DOP853", rtol=1e-11, atol=1e-14, args=(sin_phi,))
        assert abs(ref.y[0, -1] - s[m]) < 1e-7 and abs(ref.y[1, -1] + theta[m] - psi[m]) < 1e-7


def test_no_corner_field_regular_at_a_fully_rough_wall_meets_the_top_state():
    """Why the free-surface fully rough case cannot be started from a regular corner field: no
    member meets both jump conditions with the top Rankine state.  At theta_w = 23 deg the shear
    jump keeps one sign along every member (|shear| >= 0.062 measured); at theta_w = 10 deg it
    has roots, but the normal jump there is 0.78 to 1.02 (of the top state's s), never zero.  The
    surcharged rough hopper shows the other sign: there psi falls below psi_w next to the wall."""
    family = _rough_corner()
    for log_b in exact.ROUGH_CORNER_LOG_B:
        theta, s, psi = family.profile(log_b)
        _, shear = family.jump_residuals(theta, s, psi)
        assert np.all(shear > 0.05), log_b
    lines = exact.rough_wall_corner_lines(math.radians(10.0), math.radians(30.0))
    normals = [normal for _, roots in lines for _, normal in roots]
    assert len(normals) > 10 and min(normals) > 0.5


def test_free_surface_corner_at_a_fully_rough_wall_is_an_envelope():
    """The corner field that does meet the top state: s_wall 0.26 % below the regular value, the
    wall ray a fold of the corner ODE (psi - psi_w = -0.048 sqrt(xi): a square-root layer, the
    alpha lines arriving tangentially, the wall their envelope, as on Jenike's rough wall), the
    straight line 54.84 deg off the wall (the surcharged solution's first line turns toward it:
    61.5, 59.1, 57.3 deg at 0.1, 0.2, 0.4 m for 300 Pa).  Checked: both jump conditions at the
    line, the ODE against an independent integration, the layer's law."""
    from scipy.integrate import solve_ivp

    from granflow.physics import wall_psi

    theta_w, phi = math.radians(23.0), math.radians(30.0)
    psi_w = float(wall_psi(theta_w + math.pi / 2, phi, math.radians(35.0), "passive"))
    corner = exact.free_surface_corner(theta_w, phi, psi_w, "passive", math.radians(253.0))
    regular = math.cos(theta_w + phi) / math.cos(phi)
    assert corner.s_wall / regular - 1.0 == pytest.approx(-0.002636, abs=2e-5)
    assert math.degrees(corner.theta_line - corner.theta_wall) == pytest.approx(54.84, abs=0.01)
    family = _rough_corner()
    s, psi = corner.s_psi(corner.theta_line)
    normal, shear = family.jump_residuals(corner.theta_line, s, psi)
    assert abs(normal) < 1e-9 and abs(shear) < 1e-9
    xi = np.array([1e-8, 1e-6, 1e-4])
    s, psi = corner.s_psi(corner.theta_wall + xi)
    layer = (psi - psi_w) / np.sqrt(xi)
    assert np.all(layer < 0.0) and abs(layer[1] / layer[0] - 1.0) < 0.01
    theta = np.linspace(corner.theta_wall + 0.1, corner.theta_line, 5)
    s, psi = corner.s_psi(theta)
    ref = solve_ivp(exact._corner_rhs, (theta[0], theta[-1]), [s[0], psi[0] - theta[0]], method="DOP853",
                    rtol=1e-12, atol=1e-14, args=(math.sin(phi),), t_eval=theta)
    np.testing.assert_allclose(ref.y[0], s, rtol=1e-8)
    np.testing.assert_allclose(ref.y[1] + theta, psi, atol=1e-8)



def test_free_surface_corner_at_a_steep_fully_rough_wall_lies_next_to_the_lines_edge():
    """At theta_w = 10, phi = 30 deg the envelope corner's root lies at 0.9757 of the regular
    s_wall, between the scan's value 0.9771 (normal jump +0.010) and the edge below which the
    field folds before it reaches its line (between 0.9681 and 0.9690, normal jump -0.044 there;
    the scan's next value, 0.9645, has no line): the scan's point beyond the edge is moved to
    it, and the root is bracketed.
    (It was "could not be found" for every phi at theta_w = 10, at every resolution.)"""
    from granflow.physics import wall_psi

    theta_w, phi = math.radians(10.0), math.radians(30.0)
    psi_w = float(wall_psi(theta_w + math.pi / 2, phi, phi, "passive"))
    corner = exact.free_surface_corner(theta_w, phi, psi_w, "passive", math.radians(264.92))
    regular = math.cos(theta_w + phi) / math.cos(phi)
    assert corner.s_wall / regular == pytest.approx(0.9757, abs=2e-4)
    s, psi = corner.s_psi(corner.theta_line)
    normal, shear = exact.rough_wall_corner_family(theta_w, phi).jump_residuals(corner.theta_line, s, psi)
    assert abs(normal) < 1e-9 and abs(shear) < 1e-9


@pytest.mark.slow
def test_ordinary_free_surface_corners_tend_to_the_rough_envelope_corner():
    """The limit phi_w -> phi from below with a free surface: the ordinary corner field (shot from the
    wall) has a root up to phi_w = 29.99 deg (phi = 30; the log scan of s_wall alone missed it from
    28 deg, where the window of wall values with a shear root narrows toward the rough wall's
    value), and it tends to the fully rough wall's envelope corner field: measured, the line's
    angle off the rough one's -3.00, -0.97, -0.27 deg and s_wall 3.3 %, 0.68 %, -0.004 % off at
    phi_w = 29, 29.9, 29.99 deg.  (Closer still, at 29.999 deg, the shooting from the wall, across
    a layer of angular width ~ phi - phi_w, loses accuracy: -0.11 %.)  Each of these roots takes
    1-4 s to shoot (the first scan misses it); runs keep them on disk (exact._RootCache)."""
    from granflow import exact
    from granflow.physics import vertex_jump, wall_psi

    theta_w, phi = math.radians(23.0), math.radians(30.0)

    def corner(phi_w):
        psi_w = float(wall_psi(theta_w + math.pi / 2, phi, math.radians(phi_w), "passive"))
        _, _, d = vertex_jump(0.0, psi_w, phi, lambda d: (math.cos(theta_w) * d[1] - math.sin(theta_w) * d[0] < 0)
                              and d[0] < 0, (-1.0, -1.0))
        return exact.free_surface_corner(theta_w, phi, psi_w, "passive", math.atan2(d[1], d[0]))

    rough = corner(30.0)
    fields = [corner(phi_w) for phi_w in (29.0, 29.9, 29.99)]
    angle_gaps = [abs(f.theta_line - rough.theta_line) for f in fields]
    s_gaps = [abs(f.s_wall / rough.s_wall - 1.0) for f in fields]
    assert all(b < a for a, b in zip(angle_gaps, angle_gaps[1:])), angle_gaps
    assert angle_gaps[-1] < math.radians(0.3) and angle_gaps[-1] < angle_gaps[-2] / 2.5
    assert all(b < a for a, b in zip(s_gaps, s_gaps[1:])) and s_gaps[-1] < 1e-3, s_gaps


