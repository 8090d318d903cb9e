"""Tests of granflow.exact: Rankine states, Prandtl, Lancellotta, Jenike's radial fields.

The radial fields are checked against the equations they must satisfy, written independently of the
ODE system that produces them: the Cartesian equilibrium equations (plane and axisymmetric) by
central finite differences, the wall traction condition through granflow.physics, and the
double-shearing velocity relations (the reference paper's eqs. 10-11).

Tolerances: central differences with step h on fields of unit scale have truncation error
~ h^2 |f'''| / 6 ~ 1e-9 for h = 1e-4 and round-off ~ 1e-12 / h ~ 1e-8 (dense-output accuracy of the
rtol = 1e-12 integration divided by h); 1e-6 leaves a margin, while every perturbation used below
produces residuals >= 1e-4.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from granflow import physics
from granflow.errors import CharacteristicCurveError, NoSolutionError, ParameterError
from granflow.exact import (
    RadialField,
    conical_critical_half_angle,
    lancellotta_kp,
    prandtl_nq,
    radial_field,
    rankine_p,
    rankine_psi,
)

deg = np.radians
FD_STEP = 2e-5
FD_TOL = 1e-6


@pytest.fixture(autouse=True)
def _raise_on_float_errors():
    old = np.seterr(all="raise")
    yield
    np.seterr(**old)


# ------------------------------------------------------------------------------------------
# helpers
# ------------------------------------------------------------------------------------------


def central(f, x, y, h=FD_STEP):
    """Central differences (df/dx, df/dy) of a vector-valued f(x, y) -> tuple of arrays."""
    fxp, fxm = f(x + h, y), f(x - h, y)
    fyp, fym = f(x, y + h), f(x, y - h)
    dx = [(a - b) / (2 * h) for a, b in zip(fxp, fxm)]
    dy = [(a - b) / (2 * h) for a, b in zip(fyp, fym)]
    return dx, dy


def plane_residuals(stress, x, y, unit_weight):
    """Residuals of d sxx/dx + d sxy/dy = rho g and d sxy/dx + d syy/dy = 0 (tension positive)."""
    (sxx_x, syy_x, sxy_x), (sxx_y, syy_y, sxy_y) = central(stress, x, y)
    return sxx_x + sxy_y - unit_weight, sxy_x + syy_y


def axisymmetric_residuals(stress, hoop, x, y, unit_weight):
    """The axisymmetric equilibrium equations (docs/axisymmetric.md, section 1) (y = distance from the axis):

    d sxx/dx + d sxy/dy + sxy/y = rho g,   d sxy/dx + d syy/dy + (syy - s_hoop)/y = 0.
    """
    (sxx_x, syy_x, sxy_x), (sxx_y, syy_y, sxy_y) = central(stress, x, y)
    _, syy, sxy = stress(x, y)
    return (
        sxx_x + sxy_y + sxy / y - unit_weight,
        sxy_x + syy_y + (syy - hoop(x, y)) / y,
    )


def interior_points(theta_w, n_r=3, n_theta=7, margin=0.05):
    """Points strictly inside the right half of the hopper, at radii around 1."""
    r = np.linspace(0.8, 1.6, n_r)
    theta = np.linspace(margin * theta_w, (1 - margin) * theta_w, n_theta)
    rr, tt = np.meshgrid(r, theta)
    return rr * np.cos(tt), rr * np.sin(tt)


def radial_stress(field, unit_weight=1.0, factor=None):
    """Cartesian stress function of a radial field; `factor(theta)` perturbs p."""

    def stress(x, y):
        p, psi = field.p_psi_at(x, y, unit_weight)
        if factor is not None:
            p = p * factor(np.arctan2(y, x))
        return physics.stress_from_p_psi(p, psi, field.phi)

    return stress


CASES = [  # (theta_w, phi, phi_w) in degrees
    (23.0, 30.0, 11.5),
    (10.0, 40.0, 20.0),
    (45.0, 25.0, 5.0),
    (60.0, 30.0, 0.0),
    (5.0, 35.0, 30.0),
]


@pytest.fixture(scope="module")
def wedge_fields():
    return {case: radial_field(*deg(case)) for case in CASES}


@pytest.fixture(scope="module")
def reference_wedge():
    return radial_field(deg(23.0), deg(30.0), deg(11.5))


@pytest.fixture(scope="module")
def reference_cone():
    return radial_field(deg(23.0), deg(30.0), deg(11.5), geometry="conical")


# ------------------------------------------------------------------------------------------
# Rankine
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("state", ["passive", "discharge", "active", "filling"])
@pytest.mark.parametrize("q0", [0.0, 2500.0])
def test_rankine_equilibrium_and_top_condition(state, q0):
    phi, unit_weight, x_top = deg(30.0), 15000.0, 3.0

    def stress(x, y):
        p = rankine_p(x, x_top, q0, phi, unit_weight, state) * np.ones_like(y)
        return physics.stress_from_p_psi(p, rankine_psi(state), phi)

    x = np.linspace(0.5, 2.5, 5)
    y = np.linspace(-1.0, 1.0, 5)
    r1, r2 = plane_residuals(stress, x, y, unit_weight)
    # linear field: central differences are exact up to round-off ~ 1e-16 * p / h
    assert np.max(np.abs(r1)) < 1e-6 * unit_weight
    assert np.max(np.abs(r2)) < 1e-6 * unit_weight
    sxx, syy, sxy = stress(np.array([x_top]), np.array([0.3]))
    assert sxx[0] == pytest.approx(-q0, abs=1e-9)
    assert sxy[0] == pytest.approx(0.0, abs=1e-9)
    # s1 = sxx (least compressive) in the passive state, syy in the active one
    if physics.normalise_state(state) == "passive":
        assert sxx[0] >= syy[0] and rankine_psi(state) == 0.0
    else:
        assert sxx[0] <= syy[0] and rankine_psi(state) == pytest.approx(math.pi / 2)


def test_rankine_values_and_errors():
    phi = deg(30.0)
    assert rankine_p(1.0, 3.0, 100.0, phi, 10.0, "passive") == pytest.approx(120.0 / 0.5)
    assert rankine_p(1.0, 3.0, 100.0, phi, 10.0, "active") == pytest.approx(120.0 / 1.5)
    assert rankine_p(3.0, 3.0, 0.0, phi, 10.0, "passive") == 0.0
    assert np.shape(rankine_p(np.zeros((2, 3)), 3.0, 0.0, phi, 10.0, "passive")) == (2, 3)
    with pytest.raises(ParameterError, match="state"):
        rankine_p(1.0, 3.0, 0.0, phi, 10.0, "sideways")
    with pytest.raises(ParameterError, match="phi"):
        rankine_p(1.0, 3.0, 0.0, 0.0, 10.0, "passive")
    with pytest.raises(ParameterError, match="surcharge"):
        rankine_p(1.0, 3.0, -1.0, phi, 10.0, "passive")
    with pytest.raises(ParameterError, match="unit_weight"):
        rankine_p(1.0, 3.0, 0.0, phi, -10.0, "passive")
    with pytest.raises(ParameterError, match="x"):
        rankine_p(3.5, 3.0, 0.0, phi, 10.0, "passive")


# ------------------------------------------------------------------------------------------
# Prandtl, Lancellotta
# ------------------------------------------------------------------------------------------


def test_prandtl_nq():
    assert prandtl_nq(deg(30.0)) == pytest.approx(18.401, abs=5e-4)
    assert prandtl_nq(0.0) == pytest.approx(1.0)
    np.testing.assert_allclose(prandtl_nq(deg([20.0, 40.0])), [6.399, 64.195], atol=5e-3)
    with pytest.raises(ParameterError, match="phi"):
        prandtl_nq(deg(90.0))


def test_lancellotta_kp():
    assert lancellotta_kp(deg(30.0), deg(15.0)) == pytest.approx(4.2877, abs=5e-5)
    # smooth wall: Rankine passive coefficient (1 + sin phi)/(1 - sin phi)
    assert lancellotta_kp(deg(30.0), 0.0) == pytest.approx(3.0)
    with pytest.raises(ParameterError, match="delta"):
        lancellotta_kp(deg(30.0), deg(31.0))


# ------------------------------------------------------------------------------------------
# Radial stress field, wedge
# ------------------------------------------------------------------------------------------


def test_reference_values(reference_wedge, reference_cone):
    """Regression values of the paper's case (theta_w = 23, phi = 30, phi_w = 11.5 degrees)."""
    f = reference_wedge
    print(f)
    print(reference_cone)
    assert f.s_axis == pytest.approx(0.7176366559, rel=1e-8)
    assert f.s_wall == pytest.approx(0.9322662238, rel=1e-8)
    assert math.degrees(f.psi_wall) == pytest.approx(40.49958765, rel=1e-9)
    assert f.wall_stress_ratio == pytest.approx(1.314103964, rel=1e-8)
    assert isinstance(f, RadialField) and f.geometry == "wedge"


@pytest.mark.parametrize("case", CASES)
def test_wedge_axis_conditions(wedge_fields, case):
    f = wedge_fields[case]
    h = 1e-5
    assert f.psi(0.0) == 0.0
    assert f.s(0.0) == pytest.approx(f.s_axis, rel=1e-14)
    # psi is odd and s even in theta: forward differences from the axis are second order
    assert (f.psi(h) - f.psi(0.0)) / h == pytest.approx(f.psi_axis_slope, rel=1e-7)
    S = math.sin(f.phi)
    assert f.psi_axis_slope == pytest.approx((1 + f.s_axis * (1 - S)) / (2 * f.s_axis * S))
    # s'(0) = 0: the forward difference quotient of s decreases linearly with the step
    q_coarse, q_fine = [(f.s(k) - f.s(0.0)) / k for k in (1e-4, 1e-5)]
    assert abs(q_fine) < 0.2 * abs(q_coarse) + 1e-6


@pytest.mark.parametrize("case", CASES)
def test_wedge_cartesian_equilibrium(wedge_fields, case):
    f = wedge_fields[case]
    unit_weight = 1.0
    x, y = interior_points(f.theta_w)
    r1, r2 = plane_residuals(radial_stress(f, unit_weight), x, y, unit_weight)
    assert np.max(np.abs(r1)) < FD_TOL and np.max(np.abs(r2)) < FD_TOL
    # and the residual is not small by accident: perturbing s breaks equilibrium
    for factor in (lambda t: 1.001 + 0 * t, lambda t: 1 + 1e-3 * np.sin(np.pi * t / f.theta_w)):
        q1, q2 = plane_residuals(radial_stress(f, unit_weight, factor), x, y, unit_weight)
        assert max(np.max(np.abs(q1)), np.max(np.abs(q2))) > 100 * FD_TOL


def test_wedge_equilibrium_across_axis(reference_wedge):
    """The mirror half (y < 0) joins smoothly: equilibrium holds on the axis itself."""
    f = reference_wedge
    x = np.array([0.9, 1.0, 1.3])
    y = np.array([0.0, 0.5 * FD_STEP, -0.02])
    r1, r2 = plane_residuals(radial_stress(f), x, y, 1.0)
    assert np.max(np.abs(r1)) < FD_TOL and np.max(np.abs(r2)) < FD_TOL


def test_wedge_stated_polar_system(reference_wedge):
    """The 2x2 system of the brief, (E1)-(E2), holds with derivatives taken from the solution."""
    f = reference_wedge
    S = math.sin(f.phi)
    theta = np.linspace(0.1, 0.9, 5) * f.theta_w
    h = 1e-5
    s = f.s(theta)
    d = f.psi(theta) - theta
    ds = (f.s(theta + h) - f.s(theta - h)) / (2 * h)
    dd = (f.psi(theta + h) - f.psi(theta - h)) / (2 * h) - 1.0
    c, n = np.cos(2 * d), np.sin(2 * d)
    e1 = ds * S * n + dd * 2 * s * S * c - (np.cos(theta) + s * (1 - 3 * S * c))
    e2 = ds * (-1 - S * c) + dd * 2 * s * S * n - (-np.sin(theta) - 3 * s * S * n)
    assert np.max(np.abs(e1)) < 1e-7 and np.max(np.abs(e2)) < 1e-7


@pytest.mark.parametrize("case", CASES)
def test_wedge_wall_condition(wedge_fields, case):
    f = wedge_fields[case]
    eta = f.theta_w + math.pi / 2  # outward normal of the right wall
    expected = physics.wall_psi(eta, f.phi, f.phi_w, "passive", psi_ref=f.theta_w)
    assert f.psi(f.theta_w) == pytest.approx(expected, abs=1e-10)
    assert f.psi_wall == pytest.approx(expected, abs=1e-10)
    assert f.s(f.theta_w) == pytest.approx(f.s_wall, rel=1e-12)
    # the traction condition itself, on a wall point at r = 2, rho g = 3
    r, w = 2.0, 3.0
    p, psi = f.p_psi_at(r * math.cos(f.theta_w), r * math.sin(f.theta_w), w)
    sigma_n, tau = physics.wall_tractions(p, psi, eta, f.phi)
    assert sigma_n / (w * r) == pytest.approx(f.wall_stress_ratio, rel=1e-12)
    assert f.wall_stress_ratio == pytest.approx(
        f.s_wall * (1 + math.sin(f.phi) * math.cos(2 * (f.psi_wall - f.theta_w))), rel=1e-14
    )
    assert tau > 0.0  # friction on the material acts up the wall
    assert tau / sigma_n == pytest.approx(math.tan(min(f.phi_w, f.phi)), rel=1e-9, abs=1e-12)


def test_fully_rough_wall_is_limit_of_rough_walls():
    theta_w, phi = deg(23.0), deg(30.0)
    rough = radial_field(theta_w, phi, deg(35.0))  # phi_w > phi: fully rough
    same = radial_field(theta_w, phi, phi)
    near = radial_field(theta_w, phi, phi - deg(1e-3))
    assert rough.psi_wall == pytest.approx(theta_w + math.pi / 4 + phi / 2, abs=1e-10)
    assert same.s_axis == rough.s_axis
    assert near.s_axis == pytest.approx(rough.s_axis, rel=1e-4)
    assert near.wall_stress_ratio == pytest.approx(rough.wall_stress_ratio, rel=1e-4)
    # s has a square-root singularity at the fold: s_wall converges slowly
    assert near.s_wall == pytest.approx(rough.s_wall, rel=1e-2)
    # the shear traction is the full tan(phi) and equilibrium holds inside
    eta = theta_w + math.pi / 2
    p, psi = rough.p_psi_at(math.cos(theta_w), math.sin(theta_w), 1.0)
    sigma_n, tau = physics.wall_tractions(p, psi, eta, phi)
    assert tau / sigma_n == pytest.approx(math.tan(phi), rel=1e-9)
    x, y = interior_points(theta_w, margin=0.1)
    r1, r2 = plane_residuals(radial_stress(rough), x, y, 1.0)
    assert np.max(np.abs(r1)) < FD_TOL and np.max(np.abs(r2)) < FD_TOL
    theta, s, psi_profile = rough.profile(31)
    assert np.all(np.diff(theta) > 0) and np.all(s > 0)
    # psi ~ psi_w - c sqrt(theta_w - theta): round-off 1e-16 in theta shows as ~1e-8 in psi
    assert psi_profile[-1] == pytest.approx(rough.psi_wall, abs=1e-6)


def test_fully_rough_jenike_wall_is_an_envelope_not_a_goursat_characteristic():
    """The fully rough radial field's wall is an alpha line, but not one carrying data of its own.

    On the wall p = rho g r s_w grows up the wall, while the alpha relation along a straight wall
    with constant psi would give dp/dr = -(rho g / cos phi) cos(theta_w + phi) < 0: the alpha lines
    arrive at the wall tangentially (psi = psi_w - c sqrt(theta_w - theta), c finite and nonzero)
    and carry interior data there.  So the Jenike field is no test of the hopper's Goursat wall,
    which is fed from a vertex (tests/silo/test_fully_rough.py: the limit of rough walls).
    """
    theta_w, phi = deg(23.0), deg(30.0)
    rough = radial_field(theta_w, phi, deg(35.0))
    goursat_slope = -math.cos(theta_w + phi) / math.cos(phi)  # dp/(rho g dr) along the wall
    assert rough.s_wall > 0.5 and goursat_slope < -0.5
    d = np.array([1e-3, 1e-4, 1e-5])
    c = (rough.psi_wall - rough.psi(theta_w - d)) / np.sqrt(d)
    assert np.all(np.abs(np.diff(c)) < 0.05) and np.all(c > 1.0)  # a square-root layer at the wall


def test_arc_cauchy_margin():
    """The arc r = R is a valid Cauchy line while psi - theta < pi/4 - phi/2.

    At phi = 30 degrees and a steep wall, max |psi - theta| is the wall value (omega + phi_w)/2,
    which reaches 30 degrees at tan(phi_w) = sqrt(3)/5 (phi_w = 19.1066 degrees).
    """
    phi, theta_w = deg(30.0), deg(23.0)
    limit = math.atan(math.sqrt(3.0) / 5.0)
    for phi_w, sign in ((limit - 1e-3, 1.0), (limit + 1e-3, -1.0)):
        f = radial_field(theta_w, phi, phi_w)
        margin = math.pi / 4 - phi / 2 - (f.psi_wall - theta_w)
        assert f.arc_cauchy_margin == pytest.approx(margin, abs=1e-12)
        assert sign * f.arc_cauchy_margin > 0.0


def test_profile_and_range_checks(reference_wedge):
    f = reference_wedge
    theta, s, psi = f.profile()
    assert theta.shape == s.shape == psi.shape == (91,)
    assert theta[0] == 0.0 and theta[-1] == f.theta_w
    np.testing.assert_allclose(s, f.s(theta), rtol=1e-14)
    np.testing.assert_allclose(psi, f.psi(theta), rtol=1e-14, atol=1e-15)
    assert f.s(f.theta_w * (1 + 1e-12)) == pytest.approx(f.s_wall)  # within the tolerance
    with pytest.raises(ValueError):
        f.s(f.theta_w + 1e-3)
    with pytest.raises(ValueError):
        f.psi(-1e-3)
    with pytest.raises(ValueError):
        f.p_psi_at(1.0, 1.0, 1.0)  # theta = 45 deg > theta_w
    with pytest.raises(ValueError):
        f.velocity_at(0.0, 0.0)  # apex


# ------------------------------------------------------------------------------------------
# Radial velocity field, wedge
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES)
def test_velocity_divergence_free_and_tangent_to_wall(wedge_fields, case):
    f = wedge_fields[case]
    x, y = interior_points(f.theta_w)
    (u_x, v_x), (u_y, v_y) = central(lambda a, b: f.velocity_at(a, b, scale=2.0), x, y)
    assert np.max(np.abs(u_x + v_y)) < FD_TOL
    # the field points inward (toward the apex) and downward
    u, v = f.velocity_at(x, y, scale=2.0)
    assert np.all(u < 0) and np.all(x * u + y * v < 0)
    # zero normal velocity on the wall y = x tan(theta_w), normal (-sin, cos)
    r = np.linspace(0.5, 2.0, 4)
    uw, vw = f.velocity_at(r * math.cos(f.theta_w), r * math.sin(f.theta_w))
    normal = -uw * math.sin(f.theta_w) + vw * math.cos(f.theta_w)
    assert np.max(np.abs(normal)) < 1e-14 * np.max(np.hypot(uw, vw))
    # zero horizontal velocity on the axis
    assert f.velocity_at(1.0, 0.0)[1] == 0.0
    # a perturbed divergence (not u_r ~ 1/r) would be seen
    (ux2, _), (_, vy2) = central(lambda a, b: [c * np.hypot(a, b) ** 0.01 for c in f.velocity_at(a, b)], x, y)
    assert np.max(np.abs(ux2 + vy2)) > 100 * FD_TOL


@pytest.mark.parametrize("case", CASES)
def test_velocity_profile_ode(wedge_fields, case):
    f = wedge_fields[case]
    assert f.F(0.0) == 1.0
    theta = np.linspace(0.05, 0.95, 7) * f.theta_w
    h = 1e-6
    dF = (f.F(theta + h) - f.F(theta - h)) / (2 * h)
    d = f.psi(theta) - theta
    expected = -2 * np.sin(2 * d) / (np.cos(2 * d) + math.sin(f.phi)) * f.F(theta)
    np.testing.assert_allclose(dF, expected, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("case", CASES)
def test_velocity_satisfies_double_shearing_relations(wedge_fields, case):
    """Eqs. 10-11 along the characteristics: along alpha, sin(psi+eps) du - cos(psi+eps) dv = sin(phi) (u.grad psi) ds.

    In the radial field u . grad psi = 0, so the velocity change along each characteristic is
    parallel to the other family.  Directional derivatives by central differences.
    """
    f = wedge_fields[case]
    x, y = interior_points(f.theta_w)
    _, psi = f.p_psi_at(x, y, 1.0)
    eps = physics.eps_angle(f.phi)
    u, v = f.velocity_at(x, y)
    (psi_x,), (psi_y,) = central(lambda a, b: [f.p_psi_at(a, b, 1.0)[1]], x, y)
    rotation = math.sin(f.phi) * (u * psi_x + v * psi_y)
    assert np.max(np.abs(rotation)) < FD_TOL
    h = FD_STEP
    for chi, other in ((psi - eps, psi + eps), (psi + eps, psi - eps)):  # alpha, beta
        cx, cy = np.cos(chi), np.sin(chi)
        up, vp = f.velocity_at(x + h * cx, y + h * cy)
        um, vm = f.velocity_at(x - h * cx, y - h * cy)
        du, dv = (up - um) / (2 * h), (vp - vm) / (2 * h)
        residual = np.sin(other) * du - np.cos(other) * dv - rotation
        assert np.max(np.abs(residual)) < FD_TOL
        # with u_r = -1/r (F = 1) the relation fails: the test sees F
        du1 = (np.cos(np.arctan2(y + h * cy, x + h * cx)) * -1 / np.hypot(x + h * cx, y + h * cy)
               - np.cos(np.arctan2(y - h * cy, x - h * cx)) * -1 / np.hypot(x - h * cx, y - h * cy)) / (2 * h)
        dv1 = (np.sin(np.arctan2(y + h * cy, x + h * cx)) * -1 / np.hypot(x + h * cx, y + h * cy)
               - np.sin(np.arctan2(y - h * cy, x - h * cx)) * -1 / np.hypot(x - h * cx, y - h * cy)) / (2 * h)
        assert np.max(np.abs(np.sin(other) * du1 - np.cos(other) * dv1)) > 1e-3


# ------------------------------------------------------------------------------------------
# Radial stress field, cone
# ------------------------------------------------------------------------------------------


CONE_CASES = [(23.0, 30.0, 11.5), (10.0, 40.0, 20.0), (30.0, 35.0, 5.0)]


@pytest.mark.parametrize("case", CONE_CASES)
def test_cone_axis_slope_equilibrium_and_wall(case):
    f = radial_field(*deg(case), geometry="cone")
    assert f.geometry == "conical"
    S = math.sin(f.phi)
    h = 1e-5
    assert f.psi_axis_slope == pytest.approx((1 + f.s_axis * (1 - S)) / (4 * f.s_axis * S))
    assert (f.psi(h) - f.psi(0.0)) / h == pytest.approx(f.psi_axis_slope, rel=1e-6)
    unit_weight = 1.0
    stress = radial_stress(f, unit_weight)

    def hoop(x, y):
        return -f.p_psi_at(x, y, unit_weight)[0] * (1 + S)

    x, y = interior_points(f.theta_w)
    r1, r2 = axisymmetric_residuals(stress, hoop, x, y, unit_weight)
    assert np.max(np.abs(r1)) < FD_TOL and np.max(np.abs(r2)) < FD_TOL
    # the plane equations are violated (the hoop terms matter) ...
    q1, q2 = plane_residuals(stress, x, y, unit_weight)
    assert max(np.max(np.abs(q1)), np.max(np.abs(q2))) > 1e-2
    # ... and so is axisymmetric equilibrium for a perturbed s
    stress_p = radial_stress(f, unit_weight, lambda t: 1 + 1e-3 * np.sin(np.pi * t / f.theta_w))
    q1, q2 = axisymmetric_residuals(stress_p, hoop, x, y, unit_weight)
    assert max(np.max(np.abs(q1)), np.max(np.abs(q2))) > 100 * FD_TOL
    eta = f.theta_w + math.pi / 2
    assert f.psi_wall == pytest.approx(physics.wall_psi(eta, f.phi, f.phi_w, "passive", f.theta_w), abs=1e-10)
    p, psi = f.p_psi_at(math.cos(f.theta_w), math.sin(f.theta_w), 1.0)
    sigma_n, tau = physics.wall_tractions(p, psi, eta, f.phi)
    assert sigma_n == pytest.approx(f.wall_stress_ratio, rel=1e-12)
    assert tau / sigma_n == pytest.approx(math.tan(f.phi_w), rel=1e-9)


@pytest.mark.parametrize("case", CONE_CASES)
def test_cone_velocity_is_incompressible_and_satisfies_axisymmetric_double_shearing(case):
    """u_r = -F/r^2 with F'/F = -3 sin 2delta/(cos 2delta + sin phi) (Cox et al. 2008, axisymmetric).

    Incompressibility with the hoop strain rate, ``u_x + v_y + v/y = 0``; along alpha
    ``sin(psi+eps) du - cos(psi+eps) dv = [sin(phi) u.grad psi - cos(phi) v/(2y)] ds`` and along
    beta with ``+ cos(phi) v/(2y)`` (``u . grad psi = 0`` here): the relations the compiled
    velocity march integrates (``granflow.net.velocity.march_velocity(..., axisymmetric=True)``).
    """
    f = radial_field(*deg(case), geometry="conical")
    assert f.F(0.0) == 1.0
    x, y = interior_points(f.theta_w)
    (u_x, _), (_, v_y) = central(lambda a, b: f.velocity_at(a, b, scale=2.0), x, y)
    u, v = f.velocity_at(x, y, scale=2.0)
    assert np.max(np.abs(u_x + v_y + v / y)) < FD_TOL
    assert np.max(np.abs(u_x + v_y)) > 1e-2  # the plane divergence is not zero: the test sees v/y
    assert np.all(u < 0) and np.all(x * u + y * v < 0)
    r = np.linspace(0.5, 2.0, 4)
    uw, vw = f.velocity_at(r * math.cos(f.theta_w), r * math.sin(f.theta_w))
    assert np.max(np.abs(-uw * math.sin(f.theta_w) + vw * math.cos(f.theta_w))) < 1e-14 * np.max(np.hypot(uw, vw))
    _, psi = f.p_psi_at(x, y, 1.0)
    eps = physics.eps_angle(f.phi)
    u, v = f.velocity_at(x, y)
    h = FD_STEP
    for chi, other, sign in ((psi - eps, psi + eps, -1.0), (psi + eps, psi - eps, 1.0)):  # alpha, beta
        cx, cy = np.cos(chi), np.sin(chi)
        up, vp = f.velocity_at(x + h * cx, y + h * cy)
        um, vm = f.velocity_at(x - h * cx, y - h * cy)
        du, dv = (up - um) / (2 * h), (vp - vm) / (2 * h)
        hoop = sign * math.cos(f.phi) * v / (2 * y)
        assert np.max(np.abs(np.sin(other) * du - np.cos(other) * dv - hoop)) < FD_TOL
        assert np.max(np.abs(hoop)) > 1e-2  # the hoop term matters
    # the profile's ODE, with the cone's factor 3 (the wedge's is 2)
    theta = np.linspace(0.05, 0.95, 7) * f.theta_w
    dF = (f.F(theta + 1e-6) - f.F(theta - 1e-6)) / 2e-6
    d = f.psi(theta) - theta
    np.testing.assert_allclose(dF, -3 * np.sin(2 * d) / (np.cos(2 * d) + math.sin(f.phi)) * f.F(theta),
                               rtol=1e-6, atol=1e-8)


def test_cone_critical_half_angle_and_no_solution_error():
    """Above Jenike's critical half-angle no conical radial field exists; just below, one does."""
    phi, phi_w = deg(30.0), deg(11.5)
    # the function itself checks that radial_field exists at theta_c - tol and not at theta_c + tol
    theta_c = conical_critical_half_angle(phi, phi_w, tol=1e-5)
    assert math.degrees(theta_c) == pytest.approx(43.6291251, abs=1e-3)
    below = radial_field(theta_c - 1e-3, phi, phi_w, "conical")
    assert below.psi_wall == pytest.approx(
        physics.wall_psi(below.theta_w + math.pi / 2, phi, phi_w, "passive", below.theta_w), abs=1e-10
    )
    with pytest.raises(NoSolutionError, match="theta_w") as info:
        radial_field(theta_c + 2e-5, phi, phi_w, "conical")
    assert info.value.name == "theta_w"
    assert isinstance(info.value, ParameterError)


@pytest.mark.parametrize(
    "args, name",
    [
        ((0.0, 30.0, 10.0), "theta_w"),
        ((-5.0, 30.0, 10.0), "theta_w"),
        ((90.0, 30.0, 10.0), "theta_w"),
        ((float("nan"), 30.0, 10.0), "theta_w"),
        ((20.0, 0.0, 10.0), "phi"),
        ((20.0, 90.0, 10.0), "phi"),
        ((20.0, 30.0, -1.0), "phi_w"),
    ],
)
def test_parameter_errors(args, name):
    with pytest.raises(ParameterError) as info:
        radial_field(*deg(args))
    assert info.value.name == name
    assert "deg" in str(info.value)


def test_unknown_geometry():
    with pytest.raises(ParameterError, match="geometry"):
        radial_field(deg(20.0), deg(30.0), deg(10.0), geometry="pyramid")


def test_characteristic_error_class_is_numerical():
    # the error raised when the integration meets D = 0 must not be a ParameterError
    assert not issubclass(CharacteristicCurveError, ParameterError)


# --------------------------------------------------------------------------------------------
# the free-surface corner roots kept between processes


CORNER_ARGS = (deg(23.0), deg(30.0), 0.7068511501194035, "discharge", -1.807759776531882)


@pytest.fixture
def corner_cache(tmp_path, monkeypatch):
    from granflow import exact

    monkeypatch.setenv("GRANFLOW_CACHE_DIR", str(tmp_path / "cache"))
    exact.free_surface_corner.cache_clear()
    yield tmp_path / "cache" / "corner-roots.json"
    exact.free_surface_corner.cache_clear()


def test_a_stored_corner_root_gives_the_same_field_to_the_bit(corner_cache):
    from granflow import exact

    shot = exact.free_surface_corner(*CORNER_ARGS)
    assert corner_cache.exists()
    exact.free_surface_corner.cache_clear()
    stored = exact.free_surface_corner(*CORNER_ARGS)
    assert (stored.s_wall, stored.theta_line) == (shot.s_wall, shot.theta_line)


def test_a_wrong_stored_corner_root_is_shot_again(corner_cache):
    import json

    from granflow import exact

    shot = exact.free_surface_corner(*CORNER_ARGS)
    table = json.loads(corner_cache.read_text())
    (key,) = table
    table[key] = (1.001 * shot.s_wall).hex()  # a near miss fails the check at full accuracy
    corner_cache.write_text(json.dumps(table))
    for stored_field in (corner_cache.parent / "fields").glob("*.npz"):
        stored_field.unlink()  # (the sampled field, which would be used before the root)
    exact.free_surface_corner.cache_clear()
    again = exact.free_surface_corner(*CORNER_ARGS)
    assert again.s_wall == shot.s_wall
    assert json.loads(corner_cache.read_text())[key] == shot.s_wall.hex()  # and the entry is mended
    corner_cache.write_text("{not json")
    for stored_field in (corner_cache.parent / "fields").glob("*.npz"):
        stored_field.unlink()
    exact.free_surface_corner.cache_clear()
    assert exact.free_surface_corner(*CORNER_ARGS).s_wall == shot.s_wall


#: The corner of the default hopper with a fully rough wall (phi_w = 35 >= phi): the envelope field.
ROUGH_CORNER_ARGS = (deg(23.0), deg(30.0), float.fromhex("0x1.72d8f9a8323e5p+0"), "discharge",
                     float.fromhex("-0x1.99f52124adfdfp+0"))


def test_a_stored_rough_corner_root_is_used_only_if_it_is_a_root(corner_cache, monkeypatch):
    """The envelope corner field of a fully rough wall stores its root like the others: a later
    process integrates it once instead of scanning (about 140 integrations), to the bit the same
    field; a root moved by 1e-9 or another line angle is shot again and the entry mended."""
    import json

    import numpy as np

    from granflow import exact
    from granflow.exact import rough_corner

    shot = exact.free_surface_corner(*ROUGH_CORNER_ARGS)
    (key,) = json.loads(corner_cache.read_text())
    theta = np.linspace(shot.theta_wall + 1e-6, shot.theta_line, 7)
    scans = []
    monkeypatch.setattr(rough_corner, "_bracketed_roots",
                        lambda *a, real=rough_corner._bracketed_roots: scans.append(1) or real(*a))
    exact.free_surface_corner.cache_clear()
    stored = exact.free_surface_corner(*ROUGH_CORNER_ARGS)
    assert not scans and (stored.s_wall, stored.theta_line) == (shot.s_wall, shot.theta_line)
    np.testing.assert_array_equal(stored.s_psi(theta), shot.s_psi(theta))
    for wrong in ((1.0 + 1e-9) * shot.s_wall, shot.theta_line), (shot.s_wall, shot.theta_line + 1e-9):
        corner_cache.write_text(json.dumps({key: " ".join(float(v).hex() for v in wrong)}))
        exact.free_surface_corner.cache_clear()
        again = exact.free_surface_corner(*ROUGH_CORNER_ARGS)
        assert scans and (again.s_wall, again.theta_line) == (shot.s_wall, shot.theta_line)
        assert json.loads(corner_cache.read_text())[key] == f"{shot.s_wall.hex()} {shot.theta_line.hex()}"
        scans.clear()


def test_a_stored_field_is_used_only_if_it_solves_its_equation(corner_cache):
    """The sampled corner field on disk (:mod:`granflow.exact.sampled`) gives the same field to the
    bit in a later process; samples perturbed by 1e-9, a line moved off the root, or a file that
    is not a field are not used: the field is integrated again and the file mended."""
    import numpy as np

    from granflow import exact
    from granflow.exact import sampled

    shot = exact.free_surface_corner(*CORNER_ARGS)
    (path,) = (corner_cache.parent / "fields").glob("*.npz")
    theta = np.linspace(shot.theta_wall, shot.theta_line, 7)
    exact.free_surface_corner.cache_clear()
    np.testing.assert_array_equal(exact.free_surface_corner(*CORNER_ARGS).s_psi(theta), shot.s_psi(theta))
    good = path.read_bytes()
    with np.load(path) as data:
        key, meta, x, y = str(data["key"]), data["meta"], data["x"], data["y"]
    bad_samples = y.copy()
    bad_samples[:, 1::2] *= 1.0 + 1e-9
    assert sampled.SampledSolution(x, y, exact._corner_rhs, (math.sin(CORNER_ARGS[1]),)).holds()
    assert not sampled.SampledSolution(x, bad_samples, exact._corner_rhs, (math.sin(CORNER_ARGS[1]),)).holds()
    moved = np.array([meta[0], meta[1] + 1e-6])
    for tampered in (dict(meta=meta, y=bad_samples), dict(meta=moved, y=y)):
        with open(path, "wb") as f:
            np.savez(f, key=np.array(key), meta=tampered["meta"], x=x, y=tampered["y"])
        exact.free_surface_corner.cache_clear()
        again = exact.free_surface_corner(*CORNER_ARGS)
        np.testing.assert_array_equal(again.s_psi(theta), shot.s_psi(theta))
        assert path.read_bytes() == good  # integrated again and stored whole
    path.write_bytes(b"not a field")
    exact.free_surface_corner.cache_clear()
    np.testing.assert_array_equal(exact.free_surface_corner(*CORNER_ARGS).s_psi(theta), shot.s_psi(theta))


def test_a_warm_run_needs_no_ode_solver(tmp_path):
    """With the corner and radial fields on disk, a later process solves the default hopper
    without importing scipy.integrate (its import alone is 0.3-0.7 s of a warm run)."""
    import os

    probe = ("import sys, granflow; r = granflow.solve_hopper(resolution=12); "
             "print('scipy.integrate' in sys.modules, repr(r.summary['outlet_force']))")
    env = dict(os.environ, GRANFLOW_CACHE_DIR=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
            for _ in range(2)]
    first, second = (r.stdout.split() for r in runs)
    assert first[0] == "True" and second[0] == "False"
    assert first[1] == second[1]  # the same numbers from the stored fields


def test_a_corner_cache_that_cannot_be_written_is_no_cache(tmp_path, monkeypatch):
    from granflow import exact

    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("GRANFLOW_CACHE_DIR", str(blocker / "cache"))  # below a file: no folder
    exact.free_surface_corner.cache_clear()
    try:
        field = exact.free_surface_corner(*CORNER_ARGS)
    finally:
        exact.free_surface_corner.cache_clear()
    assert field.s_wall == pytest.approx(0.94622723468913, rel=1e-12)
