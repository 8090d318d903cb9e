"""Tests of granflow.exact.deep_bin: the depth-invariant stress field of a vertical bin.

The field is checked against the equations it must satisfy, written independently of the
closed forms that produce it: equilibrium (plane and axisymmetric, with granflow's hoop stress) by
fourth-order central differences in y, the yield condition through granflow.physics, the wall
condition through :func:`granflow.physics.wall_tractions` and :func:`granflow.physics.wall_psi`,
the global balance of a slice, an independent integration of the radial equation in r
(scipy's DOP853, the root of the yield condition chosen by wall_psi), and granflow's own
characteristic solver marching the field down from a horizontal cut.

Tolerances: a fourth-order difference with step h = 1e-3 on a field of unit scale has truncation
error ~ h^4 |f^(5)| / 30 ~ 1e-13 and round-off ~ 1e-16 / h ~ 1e-13; 1e-10 leaves a margin, and
every perturbation below (a wrong hoop stress, the other root) gives residuals >= 1e-3.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from granflow import exact, physics
from granflow.errors import CharacteristicCurveError, NoSolutionError, ParameterError
from granflow.exact import deep_bin_field, deep_bin_wall_friction_limit
from granflow.exact.deep_bin import _log_n_axis, _log_radius
from granflow.net import CauchyData, LineBoundary, march

deg = np.radians
W = 15000.0  # rho g, N/m^3
B = 1.5  # half-width or radius, m
H = 1e-3
FD_TOL = 1e-10
GEOMETRIES = ("plane", "axisymmetric")
STATES = ("passive", "active")
#: (phi, phi_w) in degrees: ordinary walls, a nearly rough one and a fully rough one.
ANGLES = ((30.0, 12.0), (30.0, 20.0), (40.0, 25.0), (30.0, 29.9), (25.0, 35.0))


def _cases():
    return [(g, s, a) for g in GEOMETRIES for s in STATES for a in ANGLES]


def _field(geometry, state, angles):
    phi, phi_w = angles
    return deep_bin_field(deg(phi), deg(phi_w), B, W, state, geometry)


def _d_dy(f, y, h=H):
    """Fourth-order central differences of each component of the vector f(y)."""
    fp, fm = (np.array(f(y + h)), np.array(f(y - h)))
    f2p, f2m = (np.array(f(y + 2 * h)), np.array(f(y - 2 * h)))
    return (8.0 * (fp - fm) - (f2p - f2m)) / (12.0 * h)


def _residuals(field, y, geometry=None, hoop_state=None):
    """Equilibrium residuals (vertical / rho g, horizontal / wall stress) of a field independent of x:
    plane  d sxy/dy - rho g, d syy/dy;  cylinder  d sxy/dr + sxy/r - rho g, d syy/dr + (syy - s_hoop)/r
    (d/dx of every component is zero: the field has no x).  ``geometry`` and ``hoop_state`` default
    to the field's own."""
    s = np.array(field.stress(y)[:3])
    ds = _d_dy(lambda v: field.stress(v)[:3], y)
    if (geometry or field.geometry) == "plane":
        vertical, horizontal = ds[2] - W, ds[1]
    else:
        vertical = ds[2] + s[2] / y - W
        hoop = physics.hoop_stress(field.p(y), field.phi, hoop_state or field.state)
        horizontal = ds[1] + (s[1] - hoop) / y
    return np.max(np.abs(vertical)) / W, np.max(np.abs(horizontal)) / field.wall_normal_stress


# ------------------------------------------------------------------------------------------
# the equations
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("geometry,state,angles", _cases())
def test_the_field_is_in_equilibrium(geometry, state, angles):
    field = _field(geometry, state, angles)
    # a fully rough wall is a characteristic, psi ~ sqrt(b - y) beside it (and nearly so for a
    # nearly rough one): keep the stencil away from it
    y = np.linspace(0.05, B - (0.3 if angles[1] > angles[0] - 1.0 else 0.05), 29)
    vertical, horizontal = _residuals(field, y)
    assert vertical < FD_TOL and horizontal < FD_TOL


def test_the_equilibrium_check_sees_a_wrong_hoop_stress_or_the_other_state():
    """The cylinder's field is not in equilibrium with the other state's hoop stress, and the plane
    field of one state is not the cylinder's: the residual check can fail."""
    y = np.linspace(0.05, B - 0.05, 29)
    for state, other in (("passive", "active"), ("active", "passive")):
        field = _field("axisymmetric", state, (30.0, 20.0))
        assert _residuals(field, y, hoop_state=other)[1] > 1e-2
        assert _residuals(field, y, geometry="plane")[0] > 1e-2
        assert max(_residuals(_field("plane", state, (30.0, 20.0)), y, geometry="axisymmetric")) > 1e-2


@pytest.mark.parametrize("geometry,state,angles", _cases())
def test_the_field_is_at_yield_and_is_the_given_state(geometry, state, angles):
    field = _field(geometry, state, angles)
    y = np.linspace(0.0, B, 41)
    sxx, syy, sxy = field.stress(y)[:3]
    p, q, psi = physics.p_psi_from_stress(sxx, syy, sxy)
    np.testing.assert_allclose(q / p, math.sin(field.phi), rtol=1e-13)
    np.testing.assert_allclose(p, field.p(y), rtol=1e-13)
    np.testing.assert_allclose(physics.nearest_mod_pi(psi, field.psi(y)), field.psi(y), atol=1e-13)
    # on the axis the active state's vertical stress is the major compression, the passive state's
    # the minor one (away from it the passive field's principal axes turn past 45 degrees)
    assert np.sign(syy[0] - sxx[0]) == (1.0 if state == "active" else -1.0)
    np.testing.assert_allclose(sxy, W * y * (1.0 if geometry == "plane" else 0.5), rtol=1e-13, atol=1e-9)


@pytest.mark.parametrize("geometry,state,angles", _cases())
def test_the_wall_carries_its_friction_exactly_and_the_axis_its_state(geometry, state, angles):
    field = _field(geometry, state, angles)
    friction = min(deg(angles[1]), deg(angles[0]))
    sigma_n, tau = physics.wall_tractions(field.p(B), field.psi(B), 0.5 * math.pi, field.phi)
    assert tau / sigma_n == pytest.approx(math.tan(friction), rel=1e-14)
    assert sigma_n == pytest.approx(field.wall_normal_stress, rel=1e-14)
    psi_w = physics.wall_psi(0.5 * math.pi, field.phi, deg(angles[1]), state, field.psi_wall)
    assert field.psi(B) == pytest.approx(float(psi_w), abs=1e-14) and field.psi_wall == pytest.approx(float(psi_w), abs=1e-14)
    assert field.psi(0.0) == field.psi_axis == physics.axis_psi(state)
    assert abs(field.stress(0.0)[2]) <= 1e-15 * field.p(0.0)  # q sin(2 psi), psi = 0 or pi/2
    assert field.axis_normal_stress == pytest.approx(-field.stress(0.0)[1], rel=1e-13)
    # the axis value (a limit of the closed form) continues the field beside the axis (N - N_0 ~ r^2)
    assert field.axis_normal_stress == pytest.approx(-field.stress(1e-7 * B)[1], rel=1e-11)
    assert field.p(0.0) == pytest.approx(field.p(1e-7 * B), rel=1e-11)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_the_wall_normal_stress_is_janssens_and_the_wall_shear_carries_the_weight(geometry):
    phi, phi_w = deg(30.0), deg(20.0)
    field = deep_bin_field(phi, phi_w, B, W, "active", geometry)
    area_per_perimeter = B if geometry == "plane" else 0.25 * (2.0 * B)
    assert field.janssen_sigma_n == pytest.approx(W * area_per_perimeter / math.tan(phi_w), rel=1e-15)
    tau = field.stress(B)[2]
    if geometry == "plane":  # per unit depth and per half-bin: shear on one wall = weight of b
        assert tau == pytest.approx(W * B, rel=1e-14)
    else:  # shear on the circumference = weight of the disk, per unit depth
        assert 2.0 * math.pi * B * tau == pytest.approx(W * math.pi * B**2, rel=1e-14)
    # the same balance on every inner cut: the vertical plane or cylinder through y carries the weight inside
    y = np.linspace(0.1, B, 15)
    inner = field.stress(y)[2] * (1.0 if geometry == "plane" else 2.0 * math.pi * y)
    np.testing.assert_allclose(inner, W * (y if geometry == "plane" else math.pi * y**2), rtol=1e-13)


# ------------------------------------------------------------------------------------------
# the plane's root of the yield condition, the cylinder's radial equation
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("state", STATES)
def test_the_plane_field_is_the_root_of_the_yield_condition(state):
    """sxy = rho g y, syy = -P, P = rho g b / tan(phi_w), and sxx the root of the yield condition
    ((sxx - syy)/2)^2 + sxy^2 = (sin(phi) (sxx + syy)/2)^2: the larger compression (active) or the
    smaller (passive), solved here as a quadratic in V = -sxx."""
    phi, phi_w = deg(30.0), deg(20.0)
    field = deep_bin_field(phi, phi_w, B, W, state, "plane")
    pressure = W * B / math.tan(phi_w)
    y = np.linspace(0.0, B, 101)
    t = W * y
    s2 = math.sin(phi) ** 2
    a, b = 0.25 * (1.0 - s2), -0.5 * (1.0 + s2) * pressure
    c = 0.25 * (1.0 - s2) * pressure**2 + t**2
    root = np.sqrt(np.maximum(b * b - 4.0 * a * c, 0.0))
    v = (-b + (root if state == "active" else -root)) / (2.0 * a)
    sxx, syy, sxy = field.stress(y)
    np.testing.assert_allclose(syy, -pressure, rtol=1e-14)
    np.testing.assert_allclose(sxy, t, rtol=1e-14, atol=1e-10)
    np.testing.assert_allclose(sxx, -v, rtol=1e-11)
    assert field.axis_normal_stress == field.wall_normal_stress == pytest.approx(pressure, rel=1e-15)


def _radial_equation_in_r(phi, phi_w, state, r_end):
    """N(r) = -syy of a cylinder, integrated inward in r from N(R) = rho g R / (2 tan(phi_w)):
    dN/dr = (syy - s_hoop)/r with syy, p from the state whose tau/N = sxy/N, sxy = rho g r/2, chosen
    by wall_psi (the vertical plane through r carries friction atan(sxy/N)); scipy's DOP853."""
    from scipy.integrate import solve_ivp

    sin_phi = math.sin(phi)

    def state_at(r, n):
        mu = math.atan(0.5 * W * r / n)
        psi = float(physics.wall_psi(0.5 * math.pi, phi, mu, state))
        return n / (1.0 + sin_phi * math.cos(2.0 * psi)), psi

    def rhs(r, y):
        p, psi = state_at(r, y[0])
        syy = -p * (1.0 + sin_phi * math.cos(2.0 * psi))
        return [(syy - float(physics.hoop_stress(p, phi, state))) / r]

    n_wall = 0.5 * W * B / math.tan(phi_w)
    sol = solve_ivp(rhs, (B, r_end), [n_wall], method="DOP853", rtol=1e-13, atol=1e-12, dense_output=True)
    return sol, state_at


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("angles", ((30.0, 12.0), (40.0, 25.0), (30.0, 29.9)))
def test_the_cylinder_field_is_an_independent_integration_of_the_radial_equation(state, angles):
    """Accurate to 1e-10 at arbitrary radii (the closed form and its inversion r -> psi)."""
    phi, phi_w = deg(angles[0]), deg(angles[1])
    field = deep_bin_field(phi, phi_w, B, W, state, "cylinder")
    sol, state_at = _radial_equation_in_r(phi, phi_w, state, 1e-3)
    r = np.sort(np.random.default_rng(1).uniform(1e-3, B, 40))
    p_ref, psi_ref = np.array([state_at(ri, sol.sol(ri)[0]) for ri in r]).T
    p, psi = field.p_psi(r)
    np.testing.assert_allclose(p, p_ref, rtol=1e-10)
    np.testing.assert_allclose(psi, psi_ref, atol=1e-10)


@pytest.mark.parametrize("state", STATES)
def test_the_cylinder_closed_form_is_continuous_through_its_special_friction_angle(state):
    """sin(phi) = 1/3 is where the passive closed form's exponents change sign (the limit
    ln(1 + e w)/e -> w, e = 3 sin(phi) - 1): the field there and just beside it is the integral."""
    for sin_phi in (1.0 / 3.0, 1.0 / 3.0 + 1e-9, 1.0 / 3.0 - 1e-6):
        phi, phi_w = math.asin(sin_phi), deg(12.0)
        field = deep_bin_field(phi, phi_w, B, W, state, "cylinder")
        sol, state_at = _radial_equation_in_r(phi, phi_w, state, 1e-3)
        r = np.linspace(1e-3, B, 13)
        p_ref = np.array([state_at(ri, sol.sol(ri)[0])[0] for ri in r])
        np.testing.assert_allclose(field.p(r), p_ref, rtol=1e-10)
    # the limit itself, as the closed form reads it at sin(phi) = 1/3 exactly
    psi = np.linspace(0.1, 0.9, 9) if state == "passive" else np.linspace(0.8, 1.5, 9)
    j = 1.0 if state == "passive" else -1.0
    at, beside = _log_radius(psi, 1.0 / 3.0, j), _log_radius(psi, 1.0 / 3.0 + 1e-12, j)
    np.testing.assert_allclose(at - at[0], beside - beside[0], atol=1e-10)
    assert _log_n_axis(1.0 / 3.0, j) == pytest.approx(_log_n_axis(1.0 / 3.0 + 1e-12, j), abs=1e-10)


def test_the_passive_cylinder_pressure_on_the_axis_tends_to_zero_at_the_limit():
    phi = deg(40.0)
    limit = deep_bin_wall_friction_limit(phi, "passive", "axisymmetric")
    sin_phi = math.sin(phi)
    assert math.tan(limit) ** 2 == pytest.approx((3.0 * sin_phi - 1.0) / (1.0 + sin_phi), rel=1e-14)
    # there 1 - S + 2 S cos(2 psi_w) = 0: the wall state is the one where ln r is infinite
    psi_limit = float(physics.wall_psi(0.5 * math.pi, phi, limit, "passive"))
    assert 1.0 - sin_phi + 2.0 * sin_phi * math.cos(2.0 * psi_limit) == pytest.approx(0.0, abs=1e-14)
    fields = [deep_bin_field(phi, limit - deg(d), B, W, "passive", "cylinder") for d in (3.0, 0.1, 0.01, 1e-6)]
    ratios = [f.axis_normal_stress / f.wall_normal_stress for f in fields]
    assert ratios[0] > ratios[1] > ratios[2] > ratios[3] > 0.0 and ratios[2] < 0.11 and ratios[3] < 0.01
    assert max(_residuals(fields[2], np.linspace(0.05, B - 0.05, 29))) < FD_TOL
    with pytest.raises(NoSolutionError, match="phi_w"):
        deep_bin_field(phi, limit, B, W, "passive", "cylinder")
    with pytest.raises(NoSolutionError, match="phi_w"):
        deep_bin_field(phi, deg(45.0), B, W, "passive", "cylinder")  # fully rough, beyond the limit
    assert deep_bin_field(phi, deg(45.0), B, W, "active", "cylinder").wall_friction == phi


# ------------------------------------------------------------------------------------------
# existence and the arguments
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_a_fully_rough_wall_is_the_wall_of_phi(geometry):
    phi = deg(25.0)
    rough = deep_bin_field(phi, deg(35.0), B, W, "active", geometry)
    at_phi = deep_bin_field(phi, phi, B, W, "active", geometry)
    y = np.linspace(0.0, B, 21)
    np.testing.assert_array_equal(rough.p(y), at_phi.p(y))
    assert rough.wall_friction == phi and rough.phi_w == deg(35.0)
    eps = 0.25 * math.pi + 0.5 * phi
    for state in STATES:  # both states meet on the wall, an alpha characteristic
        assert deep_bin_field(phi, deg(35.0), B, W, state, geometry).psi_wall == pytest.approx(eps, abs=1e-15)


def test_the_wall_friction_limits():
    assert deep_bin_wall_friction_limit(deg(40.0), "filling", "cylinder") == deg(40.0)
    assert deep_bin_wall_friction_limit(deg(40.0), "discharge", "plane") == deg(40.0)
    assert deep_bin_wall_friction_limit(deg(25.0), "discharge", "cylinder") == deg(25.0)
    assert deep_bin_wall_friction_limit(deg(40.0), "discharge", "cylinder") == pytest.approx(deg(36.9336808), abs=1e-8)
    # phi = 30 degrees: 1 - g vanishes on the fully rough wall with cos(omega), the field exists
    field = deep_bin_field(deg(30.0), deg(30.0), B, W, "passive", "cylinder")
    assert field.axis_normal_stress / field.wall_normal_stress == pytest.approx(0.5, rel=1e-12)
    assert max(_residuals(field, np.linspace(0.05, B - 0.05, 29))) < FD_TOL


@pytest.mark.parametrize("phi_w", (0.0, -0.1, 0.5 * math.pi, math.nan))
def test_a_wall_without_friction_has_no_deep_state(phi_w):
    with pytest.raises(ParameterError, match=r"phi_w: .*\(0, 90\) degrees"):
        deep_bin_field(deg(30.0), phi_w, B, W, "passive", "plane")


def test_the_arguments_are_checked():
    with pytest.raises(ParameterError, match="width"):
        deep_bin_field(deg(30.0), deg(20.0), 0.0, W, "passive")
    with pytest.raises(ParameterError, match="unit_weight"):
        deep_bin_field(deg(30.0), deg(20.0), B, -1.0, "passive")
    with pytest.raises(ParameterError, match="geometry"):
        deep_bin_field(deg(30.0), deg(20.0), B, W, "passive", "conical hopper")
    with pytest.raises(ParameterError, match="state"):
        deep_bin_field(deg(30.0), deg(20.0), B, W, "flowing")
    with pytest.raises(ParameterError, match="phi"):
        deep_bin_field(deg(90.0), deg(20.0), B, W, "passive")
    field = deep_bin_field(deg(30.0), deg(20.0), B, W, "discharge", "cylindrical")
    assert (field.state, field.geometry) == ("passive", "axisymmetric")
    with pytest.raises(ValueError, match="y must lie"):
        field.p(B * 1.01)
    with pytest.raises(ValueError, match="y must lie"):
        field.psi(-0.01)
    y, p, psi = field.profile(5)
    assert y[-1] == B and p.shape == psi.shape == (5,)
    assert isinstance(field.p(0.3), float) and "DeepBinField(" in repr(field)
    assert exact.deep_bin_field is deep_bin_field


# ------------------------------------------------------------------------------------------
# granflow's characteristic solver below a horizontal cut
# ------------------------------------------------------------------------------------------


def _march_error(field, n, depth=1.0):
    """March the field's p, psi on a horizontal cut (n intervals) down ``depth`` between the axis and
    the wall (the radial top's construction): the largest errors in p (of the wall stress) and psi."""
    law = physics.CoulombLaw(field.phi, W, geometry=field.geometry, state=field.state)
    y = np.linspace(0.0, field.width, n + 1)
    p, psi = field.p_psi(y)
    data = CauchyData(law, np.zeros_like(y), y, p, psi, downstream=(-1.0, 0.0),
                      tangent=(np.zeros_like(y), np.ones_like(y)))
    assert data.min_margin == pytest.approx(field.cauchy_margin, abs=1e-12)
    axis = LineBoundary((0.0, 0.0), (1.0, 0.0), field.psi_axis, name="axis")
    wall = LineBoundary((0.0, field.width), (1.0, 0.0), field.psi_wall, name="wall")
    left, right = (wall, axis) if data.reversed else (axis, wall)
    net = march(law, data.orientation, data.row(True, True), left=left, right=right, stop_below=-depth)
    assert net.stopped_by == "outlet" and np.min(net.x) < -depth
    inside = net.x >= -depth
    p_exact, psi_exact = field.p_psi(np.clip(net.y[inside], 0.0, field.width))
    return (np.max(np.abs(net.p[inside] - p_exact)) / field.wall_normal_stress,
            np.max(np.abs(net.psi[inside] - psi_exact)))


@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("state,phi_w", (("passive", 12.0), ("active", 20.0)))
def test_the_solver_reproduces_the_field_below_a_horizontal_cut_at_second_order(geometry, state, phi_w):
    field = deep_bin_field(deg(30.0), deg(phi_w), 1.0, W, state, geometry)
    coarse, fine = _march_error(field, 8), _march_error(field, 16)
    assert coarse[0] < 2e-4 and coarse[1] < 5e-5
    assert 3.2 < coarse[0] / fine[0] < 5.0 and 3.2 < coarse[1] / fine[1] < 5.0  # ~4.0-4.7 observed


def test_a_passive_field_of_a_rough_wall_is_no_cauchy_data_on_a_horizontal_cut():
    """psi_wall + eps > pi/2: the beta characteristic at the wall turns upward through the horizontal."""
    field = deep_bin_field(deg(30.0), deg(20.0), 1.0, W, "passive", "plane")
    assert field.cauchy_margin < 0.0
    law = physics.CoulombLaw(field.phi, W)
    y = np.linspace(0.0, 1.0, 17)
    p, psi = field.p_psi(y)
    with pytest.raises(CharacteristicCurveError):
        CauchyData(law, np.zeros_like(y), y, p, psi, downstream=(-1.0, 0.0))
    assert deep_bin_field(deg(30.0), deg(20.0), 1.0, W, "active", "plane").cauchy_margin > deg(45.0)


def test_the_field_needs_no_scipy():
    """Closed forms: building and reading a cylinder's field imports neither scipy solver."""
    code = ("import sys, numpy as np; from granflow.exact import deep_bin_field; "
            "f = deep_bin_field(0.5, 0.3, 1.0, 1.0, 'passive', 'cylinder'); f.p_psi(np.linspace(0, 1, 5)); "
            "print(sorted(m for m in ('scipy.integrate', 'scipy.optimize') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("state", STATES)
def test_the_wall_element_is_the_yielding_wall_of_the_design_janssen(geometry, state):
    """On the wall the field's sigma_h / sigma_v is the yielding-wall ratio K_w of granflow.design.janssen
    (its root of the state), and its wall normal stress Janssen's asymptote."""
    from granflow.design import janssen

    field = deep_bin_field(deg(30.0), deg(20.0), B, W, state, geometry)
    sxx, syy = field.stress(B)[:2]
    assert syy / sxx == pytest.approx(janssen.wall_yield_ratio(30.0, 20.0, state), rel=1e-13)
    shape = "wedge" if geometry == "plane" else "cone"
    assert field.wall_normal_stress == pytest.approx(janssen.janssen_asymptote(B, 20.0, W, shape), rel=1e-14)
