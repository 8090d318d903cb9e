"""The switch at a silo's transition vertex (:mod:`granflow.physics.transition`): the plain vertex
between the active bin wall and the passive hopper wall, the family of line-side states and its
ends, and the weightless fan invariant."""

import math

import numpy as np
import pytest

from granflow.errors import NumericalError
from granflow.physics import downstream_direction, jump_residuals, stress_from_p_psi, type_margin, wall_tractions
from granflow.physics import transition as tr

D = math.radians
THETA_W, PHI, PHI_W = D(23.0), D(30.0), D(11.5)


@pytest.fixture(scope="module")
def vertex():
    return tr.switch_vertex(THETA_W, PHI, PHI_W)


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def test_one_root_enters_the_material_and_the_line_rises_toward_the_axis(vertex):
    assert vertex.roots == 1
    dx, dy = vertex.direction
    assert dy < 0.0 and dx > 0.0  # toward the axis, upward into the bin
    assert math.cos(THETA_W) * dy - math.sin(THETA_W) * dx < 0.0
    assert vertex.angle_deg == pytest.approx(27.8825, abs=1e-4)
    assert math.hypot(dx, dy) == pytest.approx(1.0, abs=1e-15)
    assert vertex.ratio == pytest.approx(2.171226, abs=1e-6)
    # the wall states: active on the vertical bin wall, passive on the hopper wall
    assert math.degrees(vertex.psi_plus) == pytest.approx(84.0004, abs=1e-4)
    assert math.degrees(vertex.psi_minus) == pytest.approx(40.4996, abs=1e-4)


def test_the_line_is_spacelike_for_both_sides_and_undercompressive(vertex):
    zeta = vertex.eta + 0.5 * math.pi
    assert vertex.margin_plus == pytest.approx(type_margin(zeta, vertex.psi_plus, PHI, False))
    assert vertex.margin_minus == pytest.approx(type_margin(zeta, vertex.psi_minus, PHI, True))
    assert math.degrees(vertex.margin_plus) == pytest.approx(26.118, abs=1e-3)
    assert math.degrees(vertex.margin_minus) == pytest.approx(17.383, abs=1e-3)
    # judged with the other side's signs, each state would call the line timelike
    assert type_margin(zeta, vertex.psi_plus, PHI, True) < 0.0 and type_margin(zeta, vertex.psi_minus, PHI, False) < 0.0
    d = vertex.direction
    wall_side = np.sign(_cross(d, (-math.cos(THETA_W), -math.sin(THETA_W))))
    for family in ("alpha", "beta"):
        # the active characteristics cross it from the bin side to the hopper-wall side ...
        active = downstream_direction(vertex.psi_plus, PHI, family, tr.ACTIVE_ORIENTATION)
        assert np.sign(_cross(d, active)) == wall_side
        # ... and the passive ones leave it to that side: none of the region below reaches it
        passive = downstream_direction(vertex.psi_minus, PHI, family, tr.PASSIVE_ORIENTATION)
        assert np.sign(_cross(d, passive)) == wall_side


def test_the_jump_conditions_hold_to_round_off(vertex):
    for p_plus in (1.0, 3.7e4):
        rn, rs = jump_residuals(p_plus, vertex.psi_plus, vertex.ratio * p_plus, vertex.psi_minus, vertex.eta, PHI)
        assert abs(rn) < 1e-14 * p_plus and abs(rs) < 1e-14 * p_plus
    for delta in (-80.0, -30.0, 20.0, 40.0):  # members of the family of line-side states
        line = tr.switch_line(THETA_W, PHI, vertex.psi_plus, vertex.psi_minus + D(delta))
        rn, rs = jump_residuals(1.0, vertex.psi_plus, line.ratio, line.psi_line, line.eta, PHI)
        assert abs(rn) < 1e-14 and abs(rs) < 1e-14


def test_the_wall_stresses_above_and_below_come_from_the_wall_tractions(vertex):
    above, tau_above = wall_tractions(1.0, vertex.psi_plus, math.pi / 2, PHI)
    below, tau_below = wall_tractions(vertex.ratio, vertex.psi_minus, THETA_W + math.pi / 2, PHI)
    assert vertex.sigma_n_above == pytest.approx(float(above), rel=1e-14)
    assert vertex.sigma_n_below == pytest.approx(float(below), rel=1e-14)
    assert vertex.sigma_n_above == pytest.approx(0.510925, abs=1e-6)
    assert vertex.sigma_n_below == pytest.approx(3.060517, abs=1e-6)
    assert vertex.sigma_ratio == pytest.approx(5.990153, abs=1e-6)
    # the friction is fully mobilised, acting up both walls
    assert float(tau_above / above) == pytest.approx(math.tan(PHI_W), rel=1e-12)
    assert float(tau_below / below) == pytest.approx(math.tan(PHI_W), rel=1e-12)
    scaled = tr.switch_vertex(THETA_W, PHI, PHI_W, p_plus=2.5e4)
    assert scaled.sigma_ratio == pytest.approx(vertex.sigma_ratio, rel=1e-13)
    assert scaled.sigma_n_below == pytest.approx(2.5e4 * vertex.sigma_n_below, rel=1e-13)


def test_the_line_side_state_is_reached_by_a_beta_fan_above_and_a_second_line_below(vertex):
    psi_w = vertex.psi_minus
    plain = tr.line_state_vertex(THETA_W, PHI, PHI_W, psi_w)
    assert plain.kind == "none" and plain.sigma_n_below == pytest.approx(vertex.sigma_n_below, rel=1e-14)
    fan = tr.line_state_vertex(THETA_W, PHI, PHI_W, psi_w + D(10.0))
    assert fan.kind == "fan" and fan.how == "beta"
    assert fan.ratio == pytest.approx(fan.line.ratio * math.exp(2.0 * math.tan(PHI) * D(10.0)), rel=1e-14)
    line = tr.line_state_vertex(THETA_W, PHI, PHI_W, psi_w - D(10.0))
    assert line.kind == "line"
    d = line.how  # the second line lies between the switch line and the hopper wall
    assert _cross(line.line.direction, d) < 0.0 and _cross(d, (-math.cos(THETA_W), -math.sin(THETA_W))) < 0.0
    # the wall stress below rises monotonically with the line-side state over the whole range
    low, high = vertex.psi_line_range
    grid = np.linspace(low, high, 401)[1:-1]
    sigma = [tr.line_state_vertex(THETA_W, PHI, PHI_W, psi).sigma_n_below for psi in grid
             if abs(math.remainder(psi - psi_w, math.pi / 2)) > 1e-9]
    assert np.all(np.diff(sigma) > 0.0)


def test_the_ends_of_the_range_are_the_active_wall_states(vertex):
    """Upper end: the active bin-wall state itself (the switch line shrinks to a characteristic and
    a beta fan turns the active state into the passive one).  Lower end: the active hopper-wall
    state (the second line lies along the hopper wall)."""
    low, high = vertex.psi_line_range
    active_hopper = tr.hopper_wall_psi(THETA_W, PHI, PHI_W, "active")
    assert high == pytest.approx(vertex.psi_plus, abs=1e-11)
    assert low == pytest.approx(active_hopper - math.pi, abs=1e-11)
    assert math.degrees(low - vertex.psi_minus) == pytest.approx(-113.4992, abs=1e-4)
    assert math.degrees(high - vertex.psi_minus) == pytest.approx(43.5008, abs=1e-4)
    for end, step in ((low, -1e-7), (high, 1e-7)):
        assert tr.line_state_vertex(THETA_W, PHI, PHI_W, end - step) is not None
        assert tr.line_state_vertex(THETA_W, PHI, PHI_W, end + step) is None
    top = tr.line_state_vertex(THETA_W, PHI, PHI_W, high)
    assert top.kind == "fan" and top.line.ratio == pytest.approx(1.0, abs=1e-5)
    assert top.line.margin_plus < 1e-5 and top.line.margin_minus < 1e-5
    fan_limit = math.exp(2.0 * math.tan(PHI) * (vertex.psi_plus - vertex.psi_minus))
    sigma_max = float(wall_tractions(fan_limit, vertex.psi_minus, THETA_W + math.pi / 2, PHI)[0])
    bottom = tr.line_state_vertex(THETA_W, PHI, PHI_W, low)
    wall_down = (-math.cos(THETA_W), -math.sin(THETA_W))
    assert bottom.kind == "line" and abs(_cross(bottom.how, wall_down)) < 1e-5
    sigma_min = float(wall_tractions(bottom.line.ratio, active_hopper, THETA_W + math.pi / 2, PHI)[0])
    assert vertex.sigma_n_below_range == pytest.approx((sigma_min, sigma_max), rel=1e-6)
    relative = [s / vertex.sigma_n_below - 1.0 for s in vertex.sigma_n_below_range]
    assert relative == pytest.approx([-0.73886, 0.10671], abs=1e-5)


def test_a_second_root_enters_along_the_bin_wall_at_psi_w_minus_theta_w_but_is_timelike(vertex):
    """Where a second jump root starts to enter the material (the line-side state of a passive
    vertical wall) the admissible switch line stays unique: the new root is timelike for the
    active state, so it bounds nothing."""
    for delta, count in ((-22.99, 1), (-23.01, 2)):
        assert len(tr.entering_roots(THETA_W, PHI, vertex.psi_plus, vertex.psi_minus + D(delta))) == count
    roots = tr.entering_roots(THETA_W, PHI, vertex.psi_plus, vertex.psi_minus + D(-23.01))
    extra = max(roots, key=lambda r: r[2][0])
    assert extra[2][0] == pytest.approx(1.0, abs=1e-6)  # along the bin wall, upward
    assert type_margin(extra[1] + 0.5 * math.pi, vertex.psi_plus, PHI, False) < 0.0
    assert len(tr.switch_lines(THETA_W, PHI, vertex.psi_plus, vertex.psi_minus + D(-23.01))) == 1


@pytest.mark.parametrize("family, psi0, psi1", [("beta", 0.9, 0.6), ("alpha", 0.5, 0.8)])
def test_the_weightless_centred_fan_is_in_equilibrium(family, psi0, psi1):
    """A centred fan at the origin: psi varies with the polar angle so that the rays are the
    ``family`` characteristics, ``p`` by :func:`fan_pressure_ratio`; the divergence of its stress
    vanishes (finite differences), and with the other sign of the invariant it does not."""
    e = 0.25 * math.pi + 0.5 * PHI
    offset = -e if family == "alpha" else e

    def stress(x, y, sign=1.0):
        ray = math.atan2(y, x) % math.pi  # the ray angle, modulo pi
        psi = ray - offset
        psi = psi - math.pi * round((psi - psi0) / math.pi)
        ratio = tr.fan_pressure_ratio(psi0, psi, PHI, family)
        return stress_from_p_psi(ratio ** sign, psi, PHI)

    h = 1e-5
    for psi in np.linspace(psi0, psi1, 5):
        angle = psi + offset
        x, y = math.cos(angle), math.sin(angle)
        for sign, small in ((1.0, True), (-1.0, False)):
            dxx = (stress(x + h, y, sign)[0] - stress(x - h, y, sign)[0]) / (2 * h)
            dxy_x = (stress(x + h, y, sign)[2] - stress(x - h, y, sign)[2]) / (2 * h)
            dxy_y = (stress(x, y + h, sign)[2] - stress(x, y - h, sign)[2]) / (2 * h)
            dyy = (stress(x, y + h, sign)[1] - stress(x, y - h, sign)[1]) / (2 * h)
            residual = max(abs(dxx + dxy_y), abs(dxy_x + dyy))
            assert (residual < 1e-7) == small, (psi, sign, residual)


def test_no_switch_line_where_the_wall_states_cross():
    """The switch exists (and is unique) exactly where ``sin(phi_w) < sin(phi) cos(theta_w)``,
    i.e. where the active bin-wall ``psi`` lies above the passive hopper-wall one; past it the one
    entering root is timelike for both sides, and the error names the physical limit."""
    for theta_w in (5.0, 15.0, 23.0, 40.0):
        for phi in (20.0, 30.0, 45.0):
            for phi_w in np.linspace(0.0, phi - 0.5, 7):
                exists = math.sin(D(phi_w)) < math.sin(D(phi)) * math.cos(D(theta_w))
                plus, wall = tr.bin_wall_psi(D(phi), D(phi_w)), tr.hopper_wall_psi(D(theta_w), D(phi), D(phi_w))
                assert len(tr.entering_roots(D(theta_w), D(phi), plus, wall)) == 1
                assert len(tr.switch_lines(D(theta_w), D(phi), plus, wall)) == (1 if exists else 0)
    with pytest.raises(NumericalError) as failure:
        tr.switch_vertex(THETA_W, PHI, D(28.0))
    assert failure.value.limit == "no_admissible_line"


def test_the_line_side_state_counts_modulo_pi(vertex):
    """``psi`` and ``psi + pi`` are one stress state: the vertex is the same for both."""
    for delta in (-60.0, -10.0, 25.0):
        psi = vertex.psi_minus + D(delta)
        ref = tr.line_state_vertex(THETA_W, PHI, PHI_W, psi)
        for shift in (math.pi, -math.pi, 2 * math.pi):
            other = tr.line_state_vertex(THETA_W, PHI, PHI_W, psi + shift)
            assert other.kind == ref.kind and other.sigma_n_below == pytest.approx(ref.sigma_n_below, rel=1e-12)
            assert other.line.direction == pytest.approx(ref.line.direction, abs=1e-12)


def test_the_marks_inside_the_second_line_branch(vertex):
    """At ``psi_L = theta_w - eps`` the beta line of ``psi_L`` from ``T`` runs along the hopper wall
    (below it the corner criterion finds no entering characteristic; the second line stays); from
    ``psi_L = theta_w - pi/2`` down to the lower end ``psi_L`` meets the wall friction as an
    inequality."""
    from granflow.physics import corner_transition, eps_angle

    wall_down = (-math.cos(THETA_W), -math.sin(THETA_W))
    mark = THETA_W - float(eps_angle(PHI))
    for shift, kind in ((1e-6, "discontinuity"), (-1e-6, "determinate")):
        member = tr.line_state_vertex(THETA_W, PHI, PHI_W, mark + shift)
        d = member.line.direction
        below = lambda u, d=d: _cross(d, u) < 0.0 and tr.material_wedge(THETA_W)(u)  # noqa: E731
        assert corner_transition(mark + shift, vertex.psi_minus, wall_down, below, PHI, tr.PASSIVE_ORIENTATION)[0] == kind
        assert member.kind == "line"
    normal = THETA_W + 0.5 * math.pi
    for psi, admits in ((THETA_W - 0.5 * math.pi + 1e-6, False), (THETA_W - 0.5 * math.pi - 1e-6, True),
                        (vertex.psi_line_range[0] + 1e-6, True)):
        sigma, tau = wall_tractions(1.0, psi, normal, PHI)
        assert (0.0 <= tau <= math.tan(PHI_W) * sigma) == admits
