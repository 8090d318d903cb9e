"""Tier 1-2: Janssen's bin pressures with the lateral pressure ratio of a yielding wall."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from granflow import design
from granflow.errors import ParameterError

GAMMA = 1500.0 * 9.81


def test_wall_yield_ratio_by_hand():
    # phi = 30, phi_w = 11.5: mu^2 = 0.041393, r = sqrt(0.25 - 0.041393 * 0.75) = 0.46793,
    # K_w = (1.25 - 0.93585) / (0.16557 + 0.75) = 0.31415 / 0.91557 = 0.34312
    assert design.wall_yield_ratio(30.0, 11.5) == pytest.approx(0.34312, abs=1e-5)
    # phi = 30, phi_w = 25: mu^2 = 0.21744, r = sqrt(0.25 - 0.16308) = 0.29482,
    # K_w = (1.25 - 0.58964) / (0.86977 + 0.75) = 0.66036 / 1.61977 = 0.40769 (not 0.4075)
    assert design.wall_yield_ratio(30.0, 25.0) == pytest.approx(0.40769, abs=1e-5)
    # passive: (1.25 + 0.93585) / 0.91557 = 2.38742
    assert design.wall_yield_ratio(30.0, 11.5, "passive") == pytest.approx(2.38742, abs=1e-5)


def _mohr_ratio(phi, phi_w, state):
    """K from the Mohr circle itself: the angle 2a on a circle of radius sin(phi) about 1 where the
    wall's facet ``(1 - sin(phi) cos 2a, sin(phi) sin 2a)`` has ``tau = mu sigma``, found by root search.
    ``tau - mu sigma`` is largest at ``2a = 90 - phi_w`` deg: the active root lies below (the wall's
    facet nearer the minor principal stress), the passive one above."""
    s, mu = math.sin(math.radians(phi)), math.tan(math.radians(phi_w))
    f = lambda a: s * math.sin(a) - mu * (1.0 - s * math.cos(a))  # noqa: E731
    top = 0.5 * math.pi - math.radians(phi_w)
    a = brentq(f, 0.0, top) if state == "active" else brentq(f, top, math.pi)
    return (1.0 - s * math.cos(a)) / (1.0 + s * math.cos(a))


@pytest.mark.parametrize("phi, phi_w", [(30.0, 11.5), (30.0, 25.0), (40.0, 5.0), (40.0, 39.0), (20.0, 10.0)])
@pytest.mark.parametrize("state", ["active", "passive"])
def test_wall_yield_ratio_is_the_mohr_circle_of_a_yielding_wall_element(phi, phi_w, state):
    K = design.wall_yield_ratio(phi, phi_w, state)
    assert K == pytest.approx(_mohr_ratio(phi, phi_w, state), rel=1e-10)
    # the element (sigma_v = 1, sigma_h = K, tau = mu K on both facets) is at yield: radius / centre = sin(phi)
    mu = math.tan(math.radians(phi_w))
    centre, radius = 0.5 * (1.0 + K), math.hypot(0.5 * (1.0 - K), mu * K)
    assert radius / centre == pytest.approx(math.sin(math.radians(phi)), rel=1e-12)
    assert design.wall_yield_ratio(phi, phi_w) < design.wall_yield_ratio(phi, phi_w, "passive")


@pytest.mark.parametrize("phi, phi_w", [(30.0, 11.5), (40.0, 20.0), (40.0, 39.0)])
def test_passive_root_is_the_en1991_hopper_ratio_at_a_vertical_wall(phi, phi_w):
    # EN 1991-4's F_e with e = phi_w + asin(sin phi_w / sin phi) is the passive root's Mohr circle
    # (2a = 180 - e); at beta -> 0 it is the passive K_w, and the active one is 2a = e - 2 phi_w
    F = design.en1991_discharge_ratio(1e-9, phi, phi_w)
    assert F == pytest.approx(design.wall_yield_ratio(phi, phi_w, "passive"), rel=1e-9)
    s, w = math.sin(math.radians(phi)), math.radians(phi_w)
    a = math.asin(math.sin(w) / s) - w
    active = (1 - s * math.cos(a)) / (1 + s * math.cos(a))
    assert design.wall_yield_ratio(phi, phi_w) == pytest.approx(active, rel=1e-12)


def test_wall_yield_ratio_limits():
    s = math.sin(math.radians(35.0))
    assert design.wall_yield_ratio(35.0, 0.0) == pytest.approx((1 - s) / (1 + s), rel=1e-14)  # Rankine
    assert design.wall_yield_ratio(35.0, 0.0, "passive") == pytest.approx((1 + s) / (1 - s), rel=1e-14)
    # at phi_w = phi the two roots meet
    assert design.wall_yield_ratio(35.0, 35.0) == pytest.approx(design.wall_yield_ratio(35.0, 35.0, "passive"))


@pytest.mark.parametrize("shape, R", [("wedge", 1.5), ("cone", 0.75)])
@pytest.mark.parametrize("state", ["active", "passive"])
def test_asymptote_is_the_global_balance(shape, R, state):
    phi_w = 11.5
    mu = math.tan(math.radians(phi_w))
    expected = GAMMA * 1.5 / mu if shape == "wedge" else GAMMA * 3.0 / (4.0 * mu)  # rho g b / mu, rho g D / (4 mu)
    assert design.janssen_asymptote(1.5, phi_w, GAMMA, shape) == pytest.approx(expected, rel=1e-14)
    out = design.janssen_wall_stress([0.0, 1.0, 1e4], half_width=1.5, phi=30.0, phi_w=phi_w, unit_weight=GAMMA,
                                     surcharge=20000.0, shape=shape, state=state)
    assert out.p_n[-1] == pytest.approx(expected, rel=1e-12)  # whatever K and the surcharge
    assert out.z0 == pytest.approx(R / (out.K * mu))
    assert design.janssen_asymptote(1.0, 0.0, GAMMA) == math.inf


def test_near_the_top_it_is_hydrostatic():
    out = design.janssen_wall_stress(np.array([1e-6, 1e-3]), half_width=1.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA)
    K = design.wall_yield_ratio(30.0, 11.5)
    # p_n = gamma K z (1 - z / (2 z0) + ...)
    np.testing.assert_allclose(out.p_n, GAMMA * K * out.z * (1.0 - 0.5 * out.z / out.z0), rtol=1e-7)
    smooth = design.janssen_wall_stress([0.0, 2.0, 50.0], half_width=1.0, phi=30.0, phi_w=0.0, unit_weight=GAMMA,
                                        surcharge=1000.0)
    s = 0.5
    np.testing.assert_allclose(smooth.p_n, (1 - s) / (1 + s) * (1000.0 + GAMMA * smooth.z), rtol=1e-14)
    assert smooth.z0 == math.inf and np.all(smooth.p_t == 0.0)


@pytest.mark.parametrize("shape", ["wedge", "cone"])
def test_surcharge_term_and_the_slice_balance(shape):
    q0, b, phi, phi_w = 12000.0, 1.2, 35.0, 20.0
    z = np.linspace(0.0, 6.0, 13)
    with_q = design.janssen_wall_stress(z, half_width=b, phi=phi, phi_w=phi_w, unit_weight=GAMMA, surcharge=q0,
                                        shape=shape)
    without = design.janssen_wall_stress(z, half_width=b, phi=phi, phi_w=phi_w, unit_weight=GAMMA, shape=shape)
    np.testing.assert_allclose(with_q.p_n - without.p_n, q0 * with_q.K * np.exp(-z / with_q.z0), rtol=1e-9)
    assert with_q.p_n[0] == pytest.approx(with_q.K * q0)
    # the force balance of a slice, integrated: d(P)/dz = gamma A - tau U, P = p_v A, tau = mu K P / A
    A, U = (2.0 * b, 2.0) if shape == "wedge" else (math.pi * b * b, 2.0 * math.pi * b)
    mu = math.tan(math.radians(phi_w))
    sol = solve_ivp(lambda _, P: [GAMMA * A - mu * with_q.K * P[0] / A * U], (0.0, 6.0), [q0 * A], t_eval=z,
                    rtol=1e-11, atol=1e-8)
    np.testing.assert_allclose(with_q.p_v, sol.y[0] / A, rtol=1e-8)
    np.testing.assert_allclose(with_q.p_t, mu * with_q.p_n)


@pytest.mark.parametrize("kwargs, name", [
    ({"phi_w": 31.0}, "phi_w"), ({"phi_w": -1.0}, "phi_w"), ({"phi": 90.0}, "phi"), ({"half_width": 0.0}, "half_width"),
    ({"state": "at rest"}, "state"), ({"shape": "square"}, "shape"), ({"z": -1.0}, "z"),
])
def test_bad_inputs_are_named(kwargs, name):
    args = dict(z=1.0, half_width=1.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA) | kwargs
    with pytest.raises(ParameterError) as info:
        design.janssen_wall_stress(args.pop("z"), **args)
    assert info.value.name == name
