"""The weightless simple wave next to a smoothly bending wall (granflow.exact.SimpleWave).

The field is checked against the equations it must satisfy, written independently of its
construction: the weightless Cartesian equilibrium equations by central differences, the yield
condition through granflow.physics, the wall's constant angle of s1.  The cusp's closed form is
checked against the crossing points of neighbouring straight characteristics.
"""

import math

import numpy as np
import pytest

from granflow import physics
from granflow.errors import ParameterError
from granflow.exact import SimpleWave

PHI = math.radians(30.0)


def _wave(offset_deg=15.0, turn_deg=10.0, family="beta", **kw):
    return SimpleWave(PHI, 1.0, math.radians(offset_deg), (0.0, 0.0), kw.get("theta0", 0.0), math.radians(turn_deg),
                      1.0, family)


def _stress(wave, x, y):
    p, psi = wave.field(np.atleast_1d(x), np.atleast_1d(y))
    return physics.stress_from_p_psi(p, psi, PHI)


@pytest.mark.parametrize("offset, family", [(15.0, "beta"), (45.0, "beta"), (90.0, "alpha")])
def test_the_field_is_in_equilibrium_at_yield(offset, family):
    """Central differences: the residual of the equilibrium equations falls as h^2 (truncation,
    no residual of the field itself) and is far below the stress gradient."""
    wave = _wave(offset, family=family)
    for s in (0.3, 0.5, 0.8):
        # a point inside the wave, well before the envelope of its line
        k, _ = wave.curvature(s)
        x, y = wave.point(s, 0.3 * math.sin(wave.beta) / float(k))
        residual = []
        for h in (1e-3, 1e-4):
            sxx_e, _, sxy_e = _stress(wave, x + h, y)
            sxx_w, _, sxy_w = _stress(wave, x - h, y)
            _, syy_n, sxy_n = _stress(wave, x, y + h)
            _, syy_s, sxy_s = _stress(wave, x, y - h)
            div_x = (sxx_e - sxx_w) / (2 * h) + (sxy_n - sxy_s) / (2 * h)
            div_y = (sxy_e - sxy_w) / (2 * h) + (syy_n - syy_s) / (2 * h)
            residual.append(float(max(abs(div_x[0]), abs(div_y[0]))))
            grad = float(abs((sxx_e - sxx_w)[0] / (2 * h)))
        assert grad > 1e-3  # the field does vary here: the test has something to see
        assert residual[1] < 1e-6 * max(grad, 1.0)
        assert 50.0 < residual[0] / residual[1] < 200.0  # second-order truncation only
        p, psi = wave.field(x, y)
        assert p > 0.0 and math.isfinite(psi)


def test_the_wall_keeps_the_angle_of_s1_and_the_lines_carry_the_wall_state():
    wave = _wave()
    for s in (-0.5, 0.1, 0.5, 0.8, 1.5):
        psi = wave.state(s)[1]
        assert psi - float(wave.tangent_angle(s)) == pytest.approx(wave.psi0 - wave.theta0, abs=1e-15)
        # p, psi constant along the straight leaving line (read back through the field)
        x, y = wave.point(s, 0.3)
        p_f, psi_f = wave.field(x, y)
        assert p_f == pytest.approx(wave.state(s)[0], rel=1e-12)
        assert psi_f == pytest.approx(psi, abs=1e-12)
    # the wall is the quadrature of its tangent: its chord turns like theta
    a, b = np.array(wave.wall(0.5)), np.array(wave.wall(0.5 + 1e-6))
    assert math.atan2(*(b - a)[::-1]) == pytest.approx(float(wave.tangent_angle(0.5 + 5e-7)), abs=1e-9)
    # beyond the bend the wall is straight with the total turn
    a, b = np.array(wave.wall(1.2)), np.array(wave.wall(1.7))
    assert math.atan2(*(b - a)[::-1]) == pytest.approx(wave.theta0 + wave.turn, abs=1e-14)


def test_the_riemann_invariant_of_the_arriving_family_is_uniform():
    for family, offset, sign in (("beta", 15.0, 1.0), ("alpha", 90.0, -1.0)):
        wave = _wave(offset, family=family)
        for s in (0.2, 0.5, 0.9, 2.0):
            p, psi = wave.state(s)
            assert math.log(p) + sign * 2 * math.tan(PHI) * psi == pytest.approx(
                math.log(wave.p0) + sign * 2 * math.tan(PHI) * wave.psi0, abs=1e-14)


@pytest.mark.parametrize("offset, family, rising", [(0.0, "beta", True), (15.0, "beta", True),
                                                    (45.0, "beta", False), (90.0, "alpha", True)])
def test_the_cusp_is_where_neighbouring_characteristics_first_cross(offset, family, rising):
    """Independent check: the crossings of neighbouring lines trace the envelope; its progression
    along the lines changes sign once, at the closed-form cusp, which the crossings approach
    at second order."""
    wave = _wave(offset, family=family)
    xc, yc, sc = wave.cusp()
    assert (sc < 0.5) == rising  # leaning forward (cos beta > 0): on the rising half of the bump
    errors, on_envelope = [], []
    for n in (100, 200, 400):
        s = np.linspace(0.0, 1.0, n + 1)
        w = np.array([wave.wall(v) for v in s])
        e = np.array([wave.direction(v) for v in s])
        cross = []
        for i in range(n):
            lam = np.linalg.solve(np.array([e[i], -e[i + 1]]).T, w[i + 1] - w[i])
            cross.append(w[i] + lam[0] * e[i])
        cross = np.array(cross)
        # the crossings lie on the envelope E(s) at the mid-parameters, to second order
        mid = 0.5 * (s[1:] + s[:-1])
        inner = (mid > 0.3) & (mid < 0.7)
        env = np.array([wave.envelope(v) for v in mid[inner]])
        on_envelope.append(np.max(np.hypot(*(cross[inner] - env).T)))
        # the progression along the lines changes sign once, at the cusp
        prog = np.einsum("ij,ij->i", np.diff(cross, axis=0), e[1:-1])
        change = np.flatnonzero(np.sign(prog[:-1]) != np.sign(prog[1:]))
        assert change.size == 1
        k = change[0]
        zero = s[k + 1] + (s[k + 2] - s[k + 1]) * prog[k] / (prog[k] - prog[k + 1])
        errors.append(abs(zero - sc))
    # the closed form: cos(beta) kappa^2 = sin(beta) kappa' at s*
    k, dk = wave.curvature(sc)
    assert math.cos(wave.beta) * float(k) ** 2 == pytest.approx(math.sin(wave.beta) * float(dk), abs=1e-12)
    assert errors[-1] < 1e-4
    assert errors[0] / errors[1] > 3.0 and errors[1] / errors[2] > 3.0
    assert on_envelope[0] / on_envelope[1] > 3.5 and on_envelope[1] / on_envelope[2] > 3.5
    # the cusp point is the envelope's there
    assert np.hypot(*(np.array(wave.envelope(sc)) - (xc, yc))) < 1e-15 * 10


def test_beyond_the_envelope_the_wave_has_folded():
    wave = _wave()
    xc, yc, sc = wave.cusp()
    e = wave.direction(sc)
    wave.field(xc - 0.05 * e[0], yc - 0.05 * e[1])  # before the cusp: one line
    with pytest.raises(ParameterError, match="reached by 3 leaving lines"):
        wave.field(xc + 0.3 * e[0], yc + 0.3 * e[1])


@pytest.mark.parametrize("offset, family", [(15.0, "beta"), (90.0, "alpha")])
def test_the_sharp_corner_jump_is_the_weak_compression_limit(offset, family):
    """The sharp corner's discontinuity satisfies the jump conditions, and its pressure ratio
    differs from the simple wave's isentropic one by the third power of the turn."""
    diffs = []
    for turn in (8.0, 4.0):
        wave = _wave(offset, turn, family)
        ratio, eta, direction, psi_m = wave.sharp_corner_jump()
        assert psi_m == pytest.approx(wave.psi0 + wave.turn)
        r_n, r_s = physics.jump_residuals(1.0, wave.psi0, ratio, psi_m, eta, PHI)
        assert abs(r_n) < 1e-13 and abs(r_s) < 1e-13
        diffs.append(abs(ratio - wave.state(2.0)[0]))
    assert 6.0 < diffs[0] / diffs[1] < 10.0


def test_a_bend_seen_as_convex_is_refused():
    with pytest.raises(ParameterError, match="runs against s"):
        _wave(15.0, family="alpha")
    with pytest.raises(ParameterError, match="turn"):
        _wave(15.0, turn_deg=0.0)


@pytest.mark.parametrize("offset, family", [(15.0, "beta"), (120.0, "alpha")])
def test_the_far_jump_joins_the_uniform_states_through_the_leaving_invariant(offset, family):
    """The far jump satisfies the jump conditions, carries the leaving family's invariant of the
    state beyond the bend, and is the sharp corner's but for the third power of the turn."""
    diffs = []
    for turn in (8.0, 4.0):
        wave = _wave(offset, turn, family)
        ratio, eta, psi_m = wave.far_jump()
        r_n, r_s = physics.jump_residuals(1.0, wave.psi0, ratio, psi_m, eta, PHI)
        assert abs(r_n) < 1e-13 and abs(r_s) < 1e-13
        p1, psi1 = wave.state(2.0)
        sign = -1.0 if family == "beta" else 1.0
        assert math.log(ratio) + sign * 2 * math.tan(PHI) * psi_m == pytest.approx(
            math.log(p1) + sign * 2 * math.tan(PHI) * psi1, abs=1e-13)
        _, eta_c, _, psi_c = wave.sharp_corner_jump()
        assert abs(eta - eta_c) < 1e-2
        diffs.append(abs(psi_m - psi_c))
    assert diffs[1] > 0.0 and 6.0 < diffs[0] / diffs[1] < 10.0
