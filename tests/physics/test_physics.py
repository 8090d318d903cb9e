"""Tier 1: the physics functions (round trips, tractions, wall and axis conditions, jumps)."""

import math

import numpy as np
import pytest

from granflow import physics
from granflow.errors import ParameterError

PHI = math.radians(30.0)


def _sigma(p, psi, phi=PHI):
    sxx, syy, sxy = physics.stress_from_p_psi(p, psi, phi)
    return np.array([[sxx, sxy], [sxy, syy]])


def test_stress_round_trip_and_yield():
    rng = np.random.default_rng(1)
    p = rng.uniform(1.0, 1e5, 200)
    psi = rng.uniform(0.0, math.pi, 200)
    sxx, syy, sxy = physics.stress_from_p_psi(p, psi, PHI)
    p2, q2, psi2 = physics.p_psi_from_stress(sxx, syy, sxy)
    np.testing.assert_allclose(p2, p, rtol=1e-13)
    np.testing.assert_allclose(q2, p * math.sin(PHI), rtol=1e-12)
    d = np.angle(np.exp(2j * (psi2 - psi)))  # psi is defined modulo pi
    assert np.max(np.abs(d)) < 1e-10


def test_psi_is_direction_of_least_compressive_stress():
    p, psi = 100.0, 0.3
    sigma = _sigma(p, psi)
    w, v = np.linalg.eigh(sigma)
    s1_dir = v[:, np.argmax(w)]
    assert abs(abs(s1_dir @ [math.cos(psi), math.sin(psi)]) - 1.0) < 1e-12
    assert max(w) == pytest.approx(-p + p * math.sin(PHI))


def test_characteristics_make_eps_with_s1():
    chi_a, chi_b = physics.characteristic_angles(0.2, PHI)
    assert chi_b - chi_a == pytest.approx(2 * physics.eps_angle(PHI))
    assert 0.5 * (chi_a + chi_b) == pytest.approx(0.2)


@pytest.mark.parametrize("eta", [0.0, 0.4, 1.3, 2.9, -0.7])
def test_traction_equals_sigma_dot_n(eta):
    p, psi = 250.0, 0.77
    sigma = _sigma(p, psi)
    n = np.array([math.cos(eta), math.sin(eta)])
    t = np.array([-math.sin(eta), math.cos(eta)])
    s_nn, s_nt = physics.traction(p, psi, eta, PHI)
    assert s_nn == pytest.approx(n @ sigma @ n, rel=1e-13)
    assert s_nt == pytest.approx(t @ sigma @ n, rel=1e-12, abs=1e-12 * p)


def _wall_friction_check(eta, phi, phi_w, state):
    """Traction on the material at a wall with outward normal angle eta, computed from sigma."""
    psi = float(physics.wall_psi(eta, phi, phi_w, state))
    sigma = _sigma(1.0, psi, phi)
    n_out = np.array([math.cos(eta), math.sin(eta)])
    up = np.array([-math.sin(eta), math.cos(eta)])
    if up[0] < 0:
        up = -up
    traction_on_material = sigma @ n_out
    sigma_n = -(n_out @ traction_on_material)
    tau_up = up @ traction_on_material
    return psi, sigma_n, tau_up


@pytest.mark.parametrize("state", ["passive", "active"])
@pytest.mark.parametrize("theta_w_deg", [5.0, 23.0, 45.0, 70.0])
@pytest.mark.parametrize("phi_w_deg", [0.0, 11.5, 25.0])
def test_wall_condition_right_and_left_walls(state, theta_w_deg, phi_w_deg):
    theta_w, phi_w = math.radians(theta_w_deg), math.radians(phi_w_deg)
    # right wall y = x tan(theta_w): outward normal points away from the axis, downward
    psi, sigma_n, tau_up = _wall_friction_check(theta_w + math.pi / 2, PHI, phi_w, state)
    assert sigma_n > 0
    assert tau_up == pytest.approx(sigma_n * math.tan(phi_w), rel=1e-12, abs=1e-14)
    omega = math.asin(math.sin(phi_w) / math.sin(PHI))
    if state == "passive":
        expected = theta_w + 0.5 * (omega + phi_w)
    else:
        expected = theta_w + 0.5 * math.pi - 0.5 * (omega - phi_w)
    assert np.angle(np.exp(2j * (psi - expected))) == pytest.approx(0.0, abs=1e-13)
    # left wall y = -x tan(theta_w): the mirror image, psi -> -psi
    psi_l, sigma_n_l, tau_up_l = _wall_friction_check(-theta_w - math.pi / 2, PHI, phi_w, state)
    assert tau_up_l == pytest.approx(sigma_n_l * math.tan(phi_w), rel=1e-12, abs=1e-14)
    assert np.angle(np.exp(2j * (psi_l + expected))) == pytest.approx(0.0, abs=1e-13)


def test_passive_root_has_higher_wall_pressure():
    eta = math.radians(23.0) + math.pi / 2
    _, sn_passive, _ = _wall_friction_check(eta, PHI, math.radians(11.5), "passive")
    _, sn_active, _ = _wall_friction_check(eta, PHI, math.radians(11.5), "active")
    assert sn_passive > sn_active


@pytest.mark.parametrize("phi_w_deg", [30.0, 35.0, 60.0])
def test_fully_rough_wall(phi_w_deg):
    theta_w = math.radians(23.0)
    eta = theta_w + math.pi / 2
    for state in ("passive", "active"):
        psi, sigma_n, tau_up = _wall_friction_check(eta, PHI, math.radians(phi_w_deg), state)
        # friction ratio capped at tan(phi), and the wall is a characteristic (alpha line)
        assert tau_up == pytest.approx(sigma_n * math.tan(PHI), rel=1e-12)
        assert np.angle(np.exp(2j * (psi - (theta_w + physics.eps_angle(PHI))))) == pytest.approx(0, abs=1e-12)


def test_wall_psi_branch_follows_reference():
    eta = math.radians(23.0) + math.pi / 2
    a = physics.wall_psi(eta, PHI, 0.2, "passive", psi_ref=0.0)
    b = physics.wall_psi(eta, PHI, 0.2, "passive", psi_ref=math.pi)
    assert b - a == pytest.approx(math.pi)
    assert abs(a) < math.pi / 2


def test_horizontal_wall_is_rejected():
    with pytest.raises(ParameterError, match="wall angle"):
        physics.wall_psi(0.0, PHI, 0.1, "passive")


def test_axis_condition():
    assert physics.axis_psi("discharge") == 0.0
    assert physics.axis_psi("filling") == pytest.approx(math.pi / 2)
    sxx, syy, sxy = physics.stress_from_p_psi(10.0, physics.axis_psi("active"), PHI)
    assert abs(sxy) < 1e-14
    with pytest.raises(ParameterError, match="state"):
        physics.axis_psi("sideways")


def test_jump_conditions_vanish_for_continuous_tractions():
    # Two different yield states with equal traction on a plane of normal eta: build the second
    # by reflecting the Mohr circle; check residuals vanish and traction matches.
    p1, psi1, eta = 100.0, 0.1, 1.2
    s_nn, s_nt = physics.traction(p1, psi1, eta, PHI)
    # Solve for the other state on the same yield locus through the same (s_nn, s_nt) point.
    from scipy.optimize import fsolve

    def f(v):
        p2, psi2 = v
        a, b = physics.traction(p2, psi2, eta, PHI)
        return [a - s_nn, b - s_nt]

    p2, psi2 = fsolve(f, [200.0, psi1 + 0.5], xtol=1e-14)
    assert abs(p2 - p1) > 1.0
    r1, r2 = physics.jump_residuals(p1, psi1, p2, psi2, eta, PHI)
    assert abs(r1) < 1e-9 * p1 and abs(r2) < 1e-9 * p1
    r1, r2 = physics.jump_residuals(p1, psi1, p2 * 1.01, psi2, eta, PHI)
    assert abs(r1) > 1e-3 * p1


def test_source_terms_match_rankine_gradient():
    """Along each downstream characteristic of the passive Rankine state, dp/ds = S (psi constant)."""
    law = physics.CoulombLaw(PHI, 1000.0)
    eps = law.eps
    dp_dx = -law.unit_weight / (1 - math.sin(PHI))  # p = (q0 + rho g (H - x))/(1 - sin phi)
    # ds along (cos chi, sin chi): dp/ds = dp/dx cos(chi)
    assert law.alpha_source(0, 0, 1.0, 0.0) == pytest.approx(dp_dx * math.cos(-eps))
    assert law.beta_source(0, 0, 1.0, 0.0) == pytest.approx(dp_dx * math.cos(eps))


def test_law_validates_parameters():
    with pytest.raises(ParameterError, match="phi"):
        physics.CoulombLaw(0.0, 1.0)
    with pytest.raises(ParameterError, match="density"):
        physics.CoulombLaw(0.5, -1.0)


def test_compiled_source_terms_are_the_laws():
    """The kernels' source terms (what the march uses) equal CoulombLaw's documented ones."""
    from granflow.net import _nodes

    law = physics.CoulombLaw(math.radians(33.0), 1.4e4)
    prm = law.kernel_parameters()
    for psi in np.linspace(-3.0, 3.0, 13):
        assert _nodes.alpha_source(prm, 0.3, 0.2, 1e4, psi) == pytest.approx(law.alpha_source(0.3, 0.2, 1e4, psi),
                                                                                rel=1e-15, abs=1e-12)
        assert _nodes.beta_source(prm, 0.3, 0.2, 1e4, psi) == pytest.approx(law.beta_source(0.3, 0.2, 1e4, psi),
                                                                               rel=1e-15, abs=1e-12)


@pytest.mark.parametrize("state", ["passive", "active"])
def test_compiled_source_terms_are_the_axisymmetric_laws(state):
    """The kernels read the hoop coefficients of the axisymmetric law through kernel_parameters().

    Off the axis both sources equal CoulombLaw's (gravity plus the hoop term of
    docs/axisymmetric.md), and on the axis itself both give the finite value 0 for the hoop part.
    """
    from granflow.net import _nodes

    law = physics.CoulombLaw(math.radians(33.0), 1.4e4, geometry="axisymmetric", state=state)
    prm = law.kernel_parameters()
    assert tuple(prm[4:6]) == law.hoop_alpha and tuple(prm[6:8]) == law.hoop_beta
    assert np.any(prm[4:] != 0.0)
    plane = physics.CoulombLaw(math.radians(33.0), 1.4e4)
    for y in (1e-3, 0.2, 5.0):
        for psi in np.linspace(-3.0, 3.0, 13):
            a = _nodes.alpha_source(prm, 0.3, y, 1e4, psi)
            b = _nodes.beta_source(prm, 0.3, y, 1e4, psi)
            assert a == pytest.approx(law.alpha_source(0.3, y, 1e4, psi), rel=1e-14, abs=1e-9)
            assert b == pytest.approx(law.beta_source(0.3, y, 1e4, psi), rel=1e-14, abs=1e-9)
    # the hoop part is really there (the plane source differs) ...
    assert _nodes.alpha_source(prm, 0.3, 0.2, 1e4, 0.4) != pytest.approx(plane.alpha_source(0.3, 0.2, 1e4, 0.4))
    # ... and is 0 on the axis itself (a chord of zero length; docs/axisymmetric.md section 5)
    assert _nodes.alpha_source(prm, 0.3, 0.0, 1e4, 0.4) == pytest.approx(plane.alpha_source(0.3, 0.0, 1e4, 0.4))
    assert float(law.alpha_source(0.3, 0.0, 1e4, 0.4)) == pytest.approx(plane.alpha_source(0.3, 0.0, 1e4, 0.4))


def test_a_numerical_failure_explains_itself_and_a_physical_limit_names_itself():
    from granflow.errors import PHYSICAL_LIMITS, CrossingCharacteristicsError, NumericalError

    plain = CrossingCharacteristicsError("alpha characteristics cross (the net folds)", "region 7, generation 3",
                                         (0.5, 0.125))
    assert plain.limit is None
    text = plain.explain()
    assert text.startswith("the stress characteristics fold") and "0.5 m above the apex, 0.125 m from the axis" in text
    assert "solver failure" in text and "generation" not in text  # the detail stays in str(exc)
    assert "region 7, generation 3" in str(plain)
    plain.outside_domain = ""  # the command line decided: inside the documented domain
    assert plain.explain().endswith("inside the solvable domain, so this is a solver failure: please report it "
                                    "with the command line")
    plain.outside_domain = "phi outside [20, 45] deg"
    assert plain.explain().endswith("outside the solvable domain of docs/solvable_domain.md: phi outside [20, 45] deg")
    for key, (what, change) in PHYSICAL_LIMITS.items():
        limited = NumericalError("detail", limit=key)
        assert limited.explain() == f"{what}. {change}"
    with pytest.raises(KeyError):
        NumericalError("detail", limit="no such limit")
    with pytest.raises(KeyError):
        plain.at_limit("no such limit")


def test_the_wall_object_is_the_wall_functions():
    """:class:`granflow.physics.Wall`: fully rough exactly when ``phi_w >= phi``; its ``psi`` and
    tractions are :func:`wall_psi` and :func:`wall_tractions`."""
    phi, theta_w = math.radians(30.0), math.radians(23.0)
    eta = theta_w + 0.5 * math.pi
    for phi_w_deg in (0.0, 11.5, 29.999, 30.0, 35.0):
        phi_w = math.radians(phi_w_deg)
        wall = physics.Wall(eta, phi, phi_w)
        assert wall.rough == (phi_w_deg >= 30.0) == physics.is_fully_rough(phi, phi_w)
        assert wall.friction == min(phi, phi_w)
        for state in ("discharge", "filling"):
            assert wall.psi(state, 0.3) == physics.wall_psi(eta, phi, phi_w, state, 0.3)
        psi = wall.psi("discharge")
        assert wall.tractions(1000.0, psi) == physics.wall_tractions(1000.0, psi, eta, phi)
    assert physics.is_fully_rough(30.0, 30.0) and not physics.is_fully_rough(30.0, 29.0)  # degrees as well
