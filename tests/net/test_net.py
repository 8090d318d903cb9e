"""Tiers 2-3 for the engine: Rankine (Cauchy and Goursat data), Prandtl's fan, failure detection."""

import math

import numpy as np
import pytest

from granflow import cases
from granflow.errors import CharacteristicCurveError, ConvergenceError, CrossingCharacteristicsError
from granflow.net import CauchyData, march, unitprocess
from granflow.physics import CoulombLaw


@pytest.mark.parametrize("state", ["passive", "active"])
def test_rankine_from_flat_top_to_round_off(state):
    run = cases.rankine_flat_top(state)
    # Straight characteristics and p linear in depth: the trapezoidal rule is exact.
    assert run.max_rel_error < 1e-13
    assert run.nets[0].node_count == 21 * 22 // 2


def test_rankine_from_goursat_data_to_round_off():
    run = cases.rankine_goursat()
    assert run.max_rel_error < 1e-13
    assert run.nets[0].node_count == 13 * 13


@pytest.mark.parametrize("phi", [20.0, 30.0, 40.0])
def test_prandtl_nq_from_the_fan(phi):
    run = cases.prandtl_fan(phi, fan_intervals=200)
    assert run.max_rel_error < 1e-4


def test_prandtl_fan_converges_at_second_order():
    errors = [cases.prandtl_fan(30.0, fan_intervals=k).max_rel_error for k in (25, 50, 100)]
    order = np.polyfit(np.log([25, 50, 100]), np.log(errors), 1)[0]
    assert order == pytest.approx(-2.0, abs=0.1)


def test_characteristic_data_curve_is_reported():
    law = CoulombLaw(math.radians(30.0), 1.0e4)
    eps = law.eps
    s = np.linspace(0.0, 1.0, 11)
    # a straight line along the alpha direction of psi = 0
    x, y = s * math.cos(eps), -s * math.sin(eps)
    with pytest.raises(CharacteristicCurveError, match="characteristic"):
        CauchyData(law, x, y, np.full_like(s, 1e4), np.zeros_like(s), downstream=(-1.0, 0.0))


def test_folding_net_is_reported_with_its_place():
    law = CoulombLaw(math.radians(30.0), 1.0e4)
    y = np.linspace(0.0, 1.0, 41)
    x = np.ones_like(y)
    data = CauchyData(law, x, y, np.full_like(y, 1e4), 0.35 * np.sin(40 * y), downstream=(-1.0, 0.0))
    with pytest.raises(CrossingCharacteristicsError, match="cross") as info:
        march(law, data.orientation, data.row(), name="test region")
    assert "test region" in str(info.value) and info.value.point is not None


def test_corrector_that_does_not_converge_is_reported():
    law = CoulombLaw(math.radians(30.0), 1.0e4)
    a = (np.array([0.0]), np.array([0.0]), np.array([1e4]), np.array([0.0]))
    b = (np.array([0.0]), np.array([0.1]), np.array([1.1e4]), np.array([0.1]))
    with pytest.raises(ConvergenceError, match="did not converge"):
        unitprocess.interior_nodes(law, (-1.0, -1.0), a, b, max_iter=1)


def test_lancellotta_wall_fan_and_its_discontinuity_approximation():
    """A fan at the top of a frictional wall (Lancellotta 2002), and fans replaced by jumps."""
    import math

    from granflow import exact
    from granflow.physics import corner_transition

    run = cases.lancellotta_fan(30.0, 15.0, fan_intervals=100)
    assert run.exact == pytest.approx(4.2877, abs=1e-4)
    assert run.max_rel_error < 2e-6
    phi, delta = math.radians(30.0), math.radians(15.0)
    assert exact.lancellotta_jumps_kp(phi, delta, 1) == pytest.approx(4.2185, abs=1e-4)
    assert exact.lancellotta_jumps_kp(phi, delta, 5) == pytest.approx(4.2848, abs=1e-4)
    assert abs(exact.lancellotta_jumps_kp(phi, delta, 200) - run.exact) < 1e-5
    # the corner criterion sees the fan here, and the jump at a hopper's top corner
    theta = 0.5 * (math.asin(math.sin(delta) / math.sin(phi)) + delta)
    material = lambda d: d[1] > 0 and d[0] < 0
    assert corner_transition(0.0, theta, (-1.0, 0.0), material, phi, (-1.0, -1.0))[0] == "fan"
    assert corner_transition(0.0, -theta, (-1.0, 0.0), material, phi, (-1.0, -1.0))[0] == "discontinuity"


def test_hopper_top_corner_needs_a_discontinuity():
    import math

    from granflow.physics import corner_transition, wall_psi

    for theta_w_deg in (5.0, 23.0, 45.0):
        tw, phi = math.radians(theta_w_deg), math.radians(30.0)
        psi_w = float(wall_psi(tw + math.pi / 2, phi, math.radians(11.5), "passive"))
        inside = lambda d: (math.cos(tw) * d[1] - math.sin(tw) * d[0] < 0) and d[0] < 0
        kind, family = corner_transition(0.0, psi_w, (-math.cos(tw), -math.sin(tw)), inside, phi, (-1.0, -1.0))
        assert (kind, family) == ("discontinuity", "beta")


def test_characteristic_boundary_carries_goursat_data_to_round_off():
    """A straight boundary that is an alpha line (psi_w = theta_w + eps, a fully rough wall's state)
    gets a node every generation, on the line, with p from the alpha relation along it.

    Exact field: psi uniform and p linear (equilibrium holds for any constant psi), so the
    characteristics are straight and the trapezoidal rule is exact.
    """
    from granflow.net import CharacteristicBoundary
    from granflow.physics import downstream_direction

    phi, theta_w = math.radians(30.0), math.radians(23.0)
    law = CoulombLaw(phi, 1500 * 9.81)
    psi_c = theta_w + law.eps
    s = math.sin(phi)
    gradient = np.linalg.solve([[-1 + s * math.cos(2 * psi_c), s * math.sin(2 * psi_c)],
                                [s * math.sin(2 * psi_c), -1 - s * math.cos(2 * psi_c)]], [law.unit_weight, 0.0])
    vertex = (2.0, 2.0 * math.tan(theta_w))

    def p_exact(x, y):
        return 5000.0 + gradient[0] * (x - vertex[0]) + gradient[1] * (y - vertex[1])

    orientation = (-1.0, -1.0)
    d_a = downstream_direction(psi_c, phi, "alpha", orientation)
    d_b = downstream_direction(psi_c, phi, "beta", orientation)
    assert d_a == pytest.approx((-math.cos(theta_w), -math.sin(theta_w)), abs=1e-15)  # down the wall
    bisector = np.add(d_a, d_b)
    across = np.array([-bisector[1], bisector[0]]) / np.hypot(*bisector)
    if across @ (math.sin(theta_w), -math.cos(theta_w)) < 0.0:  # from the wall into the material
        across = -across
    n, h = 12, 0.02
    x, y = vertex[0] + np.arange(n + 1) * h * across[0], vertex[1] + np.arange(n + 1) * h * across[1]
    data = CauchyData(law, x, y, p_exact(x, y), np.full(n + 1, psi_c), downstream=tuple(bisector))
    assert data.reversed  # the wall point is the net's right end: it receives alpha lines
    wall = CharacteristicBoundary(vertex, psi_c, h, name="wall")
    net = march(law, data.orientation, data.row(False, True), right=wall, max_generations=3 * n, name="Goursat wall")
    f = net.flat()
    on_wall = f["kind"] == 2
    assert np.count_nonzero(on_wall) == 3 * n  # one wall node every generation
    assert np.max(np.abs(f["x"][on_wall] * math.sin(theta_w) - f["y"][on_wall] * math.cos(theta_w))) < 1e-14
    np.testing.assert_allclose(np.diff(f["x"][on_wall]), -h * math.cos(theta_w), rtol=1e-12)
    assert np.max(np.abs(f["p"] / p_exact(f["x"], f["y"]) - 1.0)) < 1e-13
    assert np.max(np.abs(f["psi"] - psi_c)) < 1e-13
    with pytest.raises(ValueError):
        CharacteristicBoundary(vertex, psi_c, 0.0)
