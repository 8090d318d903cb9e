"""Tier 1-2: the EN 1991-4 hopper discharge pressure and the slice equilibrium of a hopper."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granflow import design
from granflow.errors import ParameterError

GAMMA = 1500.0 * 9.81
H = 1.0 / math.tan(math.radians(23.0))  # the default hopper: top half-width 1 m, theta_w = 23 deg


def test_discharge_ratio_and_exponent_by_hand():
    # theta_w = 23, phi = 30, phi_w = 11.5 deg, by hand (4-digit tables):
    # e = 11.5 + asin(0.19937 / 0.5) = 11.5 + 23.499 = 34.999 deg
    # F_e = (1 + 0.5 cos 34.999) / (1 - 0.5 cos 80.999) = 1.40959 / 0.92178 = 1.52920
    # n = F_e (tan 11.5 cot 23 + 1) - 2 = 1.52920 * (0.20345 * 2.35585 + 1) - 2 = 0.26215
    assert design.en1991_discharge_ratio(23.0, 30.0, 11.5) == pytest.approx(1.52920, rel=2e-5)
    assert design.en1991_exponent(23.0, 30.0, 11.5) == pytest.approx(0.26215, abs=2e-5)
    # a smooth wall: e = 0, F_e = (1 + sin phi) / (1 - sin phi cos 2 beta) = 1.5 / (1 - 0.5 cos 46)
    assert design.en1991_discharge_ratio(23.0, 30.0, 0.0) == pytest.approx(1.5 / (1 - 0.5 * math.cos(math.radians(46))))
    # the cone doubles the bracket: n_cone = 2 (n_wedge + 2) - 2
    n = design.en1991_exponent(23.0, 30.0, 11.5)
    assert design.en1991_exponent(23.0, 30.0, 11.5, shape="cone") == pytest.approx(2 * (n + 2) - 2)


def test_pressure_by_hand_at_mid_height():
    # p_v(h/2) = gamma h / (n - 1) (0.5 - 0.5^n) = 14715 * 2.35585 / (-0.73785) * (0.5 - 0.83384) = 15685 Pa
    out = design.en1991_hopper_discharge_pressure(0.5 * H, x_top=H, theta_w=23.0, phi=30.0, phi_w=11.5,
                                                  unit_weight=GAMMA)
    assert float(out.p_v) == pytest.approx(15685.0, rel=1e-4)
    assert float(out.p_n) == pytest.approx(1.52920 * 15685.0, rel=1e-4)
    assert float(out.p_t) == pytest.approx(math.tan(math.radians(11.5)) * float(out.p_n))


@pytest.mark.parametrize("theta_w, phi_w", [(23.0, 11.5), (13.0, 20.0), (30.0, 0.0)])
def test_limits_at_the_top_and_the_apex(theta_w, phi_w):
    surcharge = 5000.0
    out = design.en1991_hopper_discharge_pressure(np.array([H, 1e-12 * H]), x_top=H, theta_w=theta_w, phi=40.0,
                                                  phi_w=phi_w, unit_weight=GAMMA, surcharge=surcharge)
    assert out.p_n[0] == pytest.approx(out.F * surcharge, rel=1e-12)  # x = h: p_n = F_e p_vft
    if out.exponent > 1.0:
        assert out.p_n[1] < 1e-9 * out.F * GAMMA * H  # x -> 0: p_n -> 0


def test_exponent_one_is_continuous():
    x = np.linspace(0.05, 1.0, 7) * H
    at_one = design.slice_vertical_pressure(x, H, 1.0, GAMMA)
    np.testing.assert_allclose(at_one, GAMMA * x * np.log(H / x), rtol=1e-12)
    for n in (1.0 - 1e-9, 1.0 + 1e-9):
        np.testing.assert_allclose(design.slice_vertical_pressure(x, H, n, GAMMA), at_one, rtol=1e-7)


def _integrate_slice(theta_w, phi_w, F, shape, surcharge):
    """Upward equilibrium of slices from the top down, from the forces (module docstring of design).

    Wedge: d(p_v b)/dx = 2 F p_v (tan beta + mu) - gamma b, b = 2 x tan beta;
    cone:  d(p_v A)/dx = 2 pi x tan beta F p_v (tan beta + mu) - gamma A, A = pi x^2 tan^2 beta.
    Integrated in the force P = p_v b (or p_v A), which is what equilibrium states.
    """
    t, mu = math.tan(math.radians(theta_w)), math.tan(math.radians(phi_w))
    if shape == "wedge":
        size = lambda x: 2.0 * x * t  # noqa: E731
        wall = lambda x: 2.0 * (t + mu)  # noqa: E731  (vertical wall force per unit p_n and dx, both walls)
    else:
        size = lambda x: math.pi * (x * t) ** 2  # noqa: E731
        wall = lambda x: 2.0 * math.pi * x * t * (t + mu)  # noqa: E731

    def rhs(x, P):
        return [wall(x) * F * P[0] / size(x) - GAMMA * size(x)]

    xs = np.linspace(H, 0.2 * H, 9)
    sol = solve_ivp(rhs, (H, 0.2 * H), [surcharge * size(H)], t_eval=xs, rtol=1e-11, atol=1e-9)
    return xs, sol.y[0] / np.array([size(x) for x in xs])


@pytest.mark.parametrize("surcharge", [0.0, 3000.0])
def test_slice_equilibrium_of_a_wedge_gives_the_en1991_exponent_plus_one(surcharge):
    theta_w, phi, phi_w = 23.0, 30.0, 11.5
    F = design.en1991_discharge_ratio(theta_w, phi, phi_w)
    n = design.en1991_exponent(theta_w, phi, phi_w)
    m = design.slice_exponent(theta_w, phi_w, F)
    assert m == pytest.approx(n + 1.0, rel=1e-14)
    xs, p_v = _integrate_slice(theta_w, phi_w, F, "wedge", surcharge)
    np.testing.assert_allclose(p_v, design.slice_vertical_pressure(xs, H, m, GAMMA, surcharge), rtol=1e-8)
    # and EN 1991-4's own exponent does not satisfy the wedge's equilibrium
    en = design.slice_vertical_pressure(xs[1:], H, n, GAMMA, surcharge)
    assert np.all(np.abs(en / p_v[1:] - 1.0) > 0.05)


def test_slice_equilibrium_of_a_cone_gives_the_en1991_exponent():
    theta_w, phi, phi_w = 23.0, 30.0, 11.5
    F = design.en1991_discharge_ratio(theta_w, phi, phi_w)
    n = design.en1991_exponent(theta_w, phi, phi_w, shape="cone")
    assert design.slice_exponent(theta_w, phi_w, F, shape="cone") == pytest.approx(n, rel=1e-14)
    xs, p_v = _integrate_slice(theta_w, phi_w, F, "cone", 2000.0)
    np.testing.assert_allclose(p_v, design.slice_vertical_pressure(xs, H, n, GAMMA, 2000.0), rtol=1e-8)


@pytest.mark.parametrize("kwargs, name", [
    ({"phi_w": 30.0}, "phi_w"), ({"phi_w": -1.0}, "phi_w"), ({"phi": 0.0}, "phi"), ({"theta_w": 90.0}, "theta_w"),
    ({"shape": "pyramid"}, "shape"),
])
def test_bad_inputs_are_named(kwargs, name):
    args = dict(x_top=H, theta_w=23.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA) | kwargs
    with pytest.raises(ParameterError) as info:
        design.en1991_hopper_discharge_pressure(1.0, **args)
    assert info.value.name == name


def test_heights_outside_the_hopper_are_refused():
    with pytest.raises(ParameterError, match="x"):
        design.slice_vertical_pressure([1.1 * H], H, 0.5, GAMMA)
