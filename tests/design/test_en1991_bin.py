"""Tier 1-2: the EN 1991-4 pressures on a bin's vertical wall and along the whole wall of a silo."""

import math

import numpy as np
import pytest

from granflow import design
from granflow.errors import ParameterError

GAMMA = 1500.0 * 9.81
MU = math.tan(math.radians(11.5))


def _bin(z, **kw):
    args = dict(bin_height=4.0, half_width=1.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA) | kw
    return design.en1991_bin_pressure(z, **args)


def test_bin_pressure_by_hand():
    # K = 1.1 (1 - 0.5) = 0.55; z0 = 1 / (0.55 * 0.203452) = 8.93665 m (plane bin, A/U = b = 1 m);
    # p_hf(4) = 14715 * 0.55 * 8.93665 * (1 - exp(-0.447595)) = 72326.5 * 0.360837 = 26098 Pa
    out = _bin(4.0)
    assert out.K == 0.55 and design.en1991_lateral_pressure_ratio(30.0) == pytest.approx(0.55, rel=1e-15)
    assert out.z0 == pytest.approx(8.93665, rel=1e-5)
    assert float(out.p_hf) == pytest.approx(26098.0, rel=2e-5)
    assert float(out.p_vf) == pytest.approx(26098.0 / 0.55, rel=2e-5)
    assert float(out.p_wf) == pytest.approx(MU * 26098.0, rel=2e-5)
    # h_c / d_c = 4 / 2 = 2: slender, C_h = 1.15, C_w = 1.10
    assert out.slenderness == 2.0 and (out.C_h, out.C_w) == (1.15, 1.10)
    assert float(out.p_he) == pytest.approx(1.15 * 26098.0, rel=2e-5)
    assert float(out.p_we) == pytest.approx(1.10 * MU * 26098.0, rel=2e-5)
    # a circular bin of radius 1 m: A/U = D/4 = 0.5 m halves z0
    assert _bin(4.0, shape="cone").z0 == pytest.approx(0.5 * out.z0, rel=1e-14)


@pytest.mark.parametrize("shape, R", [("wedge", 2.0), ("cone", 1.0)])
def test_small_depths_are_hydrostatic_and_large_ones_reach_the_asymptote(shape, R):
    out = _bin(np.array([0.0, 1e-6, 1e-3, 999.0]), bin_height=1000.0, half_width=2.0, shape=shape)
    assert out.p_hf[0] == 0.0
    np.testing.assert_allclose(out.p_hf[1:3], GAMMA * 0.55 * out.z[1:3], rtol=2e-4)  # gamma K z
    t = out.z[1:3] / out.z0  # gamma K z (1 - t/2 + t^2/6 - ...)
    np.testing.assert_allclose(out.p_hf[1:3], GAMMA * 0.55 * out.z[1:3] * (1 - t / 2 + t * t / 6), rtol=1e-12)
    assert out.p_hf[-1] == pytest.approx(GAMMA * R / MU, rel=1e-12)  # gamma (A/U) / mu
    smooth = _bin([0.0, 3.0], phi_w=0.0)
    np.testing.assert_allclose(smooth.p_hf, GAMMA * 0.55 * smooth.z, rtol=1e-14)
    assert smooth.z0 == math.inf


def test_surcharge_is_janssens_term():
    z = np.linspace(0.0, 4.0, 9)
    diff = _bin(z, surcharge=5000.0).p_hf - _bin(z).p_hf
    np.testing.assert_allclose(diff, 5000.0 * 0.55 * np.exp(-z / _bin(z).z0), rtol=1e-10)


@pytest.mark.parametrize("slenderness, C_h, C_w", [
    (0.4, 1.0, 1.0), (1.0, 1.0, 1.0), (1.5, 1.075, 1.05), (1.8, 1.12, 1.08), (2.0, 1.15, 1.10), (10.0, 1.15, 1.10),
    (math.inf, 1.15, 1.10),
])
def test_discharge_factors_by_slenderness(slenderness, C_h, C_w):
    assert design.en1991_discharge_factors(slenderness) == pytest.approx((C_h, C_w), rel=1e-14)


def test_discharge_factor_of_a_bin_follows_its_slenderness():
    # h_c / d_c = 3 / (2 * 1) = 1.5: C_h = 1 + 0.15 * 0.5
    out = _bin([1.0, 2.0], bin_height=3.0)
    assert out.slenderness == 1.5 and out.C_h == pytest.approx(1.075)
    np.testing.assert_allclose(out.p_he, 1.075 * out.p_hf, rtol=1e-14)


def test_transition_ratio_by_hand():
    # theta_w = 13, phi = 30, phi_w = 11.5: e = 34.999 deg, F_e = 1.40959 / (1 - 0.5 cos 60.999) = 1.40959 / 0.75760
    # = 1.86060; C_b F_e / (C_h K) = 1.86060 / (1.15 * 0.55) = 2.9417
    assert design.en1991_transition_ratio(13.0, 30.0, 11.5) == pytest.approx(2.9417, abs=2e-4)
    # a squat silo (C_h = 1), the code's C_b = 1.3, and a measured K
    F = design.en1991_discharge_ratio(23.0, 40.0, 20.0)
    assert design.en1991_transition_ratio(23.0, 40.0, 20.0, slenderness=0.8, C_b=1.3, K=0.45) == \
        pytest.approx(1.3 * F / 0.45, rel=1e-14)


def _wall(**kw):
    args = dict(bin_height=3.0, half_width=1.0, theta_w=23.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA,
                surcharge=2000.0, points=31) | kw
    return design.en1991_silo_wall_pressure(**args)


@pytest.mark.parametrize("shape", ["wedge", "cone"])
@pytest.mark.parametrize("C_b", [1.0, 1.3])
def test_whole_wall_at_the_transition(shape, C_b):
    w = _wall(shape=shape, C_b=C_b)
    i = int(np.count_nonzero(w.in_bin))  # the hopper's first point
    assert w.s[i] == w.s[i - 1] == 3.0 and w.x[i] == w.x[i - 1] == w.x_transition
    assert w.p_v[i] == pytest.approx(C_b * w.p_v[i - 1], rel=1e-14)  # continuous for C_b = 1
    assert w.p_n[i] / w.p_n[i - 1] == pytest.approx(w.transition_ratio, rel=1e-12)
    slenderness = 3.0 / 2.0
    assert w.transition_ratio == pytest.approx(
        design.en1991_transition_ratio(23.0, 30.0, 11.5, slenderness=slenderness, C_b=C_b), rel=1e-14)


def test_whole_wall_is_the_bin_then_the_hopper():
    w = _wall(shape="cone", x_bottom=0.2)
    H = 1.0 / math.tan(math.radians(23.0))
    assert w.x_transition == pytest.approx(H) and w.x_top == pytest.approx(H + 3.0) and w.x[0] == w.x_top
    assert np.all(np.diff(w.s) >= 0.0) and np.all(np.diff(w.x) <= 0.0)
    assert w.s[-1] == pytest.approx(3.0 + (H - 0.2) / math.cos(math.radians(23.0))) and w.x[-1] == 0.2
    binp = _bin(np.linspace(0.0, 3.0, 31), bin_height=3.0, surcharge=2000.0, shape="cone")
    np.testing.assert_array_equal(w.p_n[:31], binp.p_he)
    np.testing.assert_array_equal(w.p_t[:31], binp.p_we)
    # the hopper part is the old call with the bin's p_vf(h_c) as its top surcharge
    hop = design.en1991_hopper_discharge_pressure(w.x[31:], x_top=H, theta_w=23.0, phi=30.0, phi_w=11.5,
                                                  unit_weight=GAMMA, surcharge=float(binp.p_vf[-1]), shape="cone")
    np.testing.assert_array_equal(w.p_n[31:], hop.p_n)
    np.testing.assert_array_equal(w.p_v[31:], hop.p_v)
    assert w.F == hop.F and w.exponent == hop.exponent


def test_hopper_callers_are_unchanged():
    H = 1.0 / math.tan(math.radians(23.0))
    x = np.linspace(0.1, 1.0, 5) * H
    args = dict(x_top=H, theta_w=23.0, phi=30.0, phi_w=11.5, unit_weight=GAMMA)
    old = design.en1991_hopper_discharge_pressure(x, surcharge=3000.0, **args)
    n = design.en1991_exponent(23.0, 30.0, 11.5)
    np.testing.assert_array_equal(old.p_v, design.slice_vertical_pressure(x, H, n, GAMMA, 3000.0))
    from_bin = design.en1991_hopper_discharge_pressure(x, bin_vertical_pressure=3000.0, **args)
    np.testing.assert_array_equal(from_bin.p_n, old.p_n)
    magnified = design.en1991_hopper_discharge_pressure(x, bin_vertical_pressure=3000.0, C_b=1.3, **args)
    np.testing.assert_allclose(magnified.p_v, design.slice_vertical_pressure(x, H, n, GAMMA, 3900.0), rtol=1e-14)
    with pytest.raises(ParameterError) as info:
        design.en1991_hopper_discharge_pressure(x, surcharge=10.0, bin_vertical_pressure=3000.0, **args)
    assert info.value.name == "surcharge"
    with pytest.raises(ParameterError) as info:
        design.en1991_hopper_discharge_pressure(x, C_b=0.0, **args)
    assert info.value.name == "C_b"


@pytest.mark.parametrize("kwargs, name", [
    ({"z": 4.5}, "z"), ({"z": -0.1}, "z"), ({"bin_height": 0.0}, "bin_height"), ({"half_width": -1.0}, "half_width"),
    ({"phi_w": 90.0}, "phi_w"), ({"phi": 0.0}, "phi"), ({"K": 0.0}, "K"), ({"shape": "square"}, "shape"),
])
def test_bad_bin_inputs_are_named(kwargs, name):
    args = dict(z=1.0) | kwargs
    with pytest.raises(ParameterError) as info:
        _bin(args.pop("z"), **args)
    assert info.value.name == name


@pytest.mark.parametrize("kwargs, name", [
    ({"x_bottom": 3.0}, "x_bottom"), ({"points": 1}, "points"), ({"theta_w": 0.0}, "theta_w"),
    ({"phi_w": 30.0}, "phi_w"), ({"C_b": -1.0}, "C_b"), ({"bin_height": -2.0}, "bin_height"),
])
def test_bad_wall_inputs_are_named(kwargs, name):
    with pytest.raises(ParameterError) as info:
        _wall(**kwargs)
    assert info.value.name == name
    with pytest.raises(ParameterError) as info:
        design.en1991_discharge_factors(0.0)
    assert info.value.name == "slenderness"
