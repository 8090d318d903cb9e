"""The discontinuity born at the cusp of a folding family (granflow.net.cusp.split_at_cusp), against
the exact weightless simple wave of a smoothly bending wall (granflow.exact.SimpleWave).

The data cross the whole wave (the uniform state upstream of the bend, the bend, the uniform state
beyond it) far enough that the line absorbs every line of the wave: beyond that its two sides are
uniform states and the line is the exact straight jump between them (``SimpleWave.far_jump``),
which the net must reproduce to round-off.
"""

import math

import numpy as np
import pytest

from granflow import physics
from granflow.errors import NumericalError
from granflow.exact import SimpleWave
from granflow.net import CauchyData, march
from granflow.net.cusp import node_jacobian, split_at_cusp
from granflow.physics import CoulombLaw

PHI = math.radians(30.0)
LAW = CoulombLaw(PHI, 0.0)
#: (offset of psi from the wall's tangent, leaving family, and the data curve: l = 0.05 + c1 (E - s)
#: across the bend and beyond it, rising by c2 per unit of s upstream of it, from s = -10 to E)
CASES = {"beta, leaning forward": (15.0, "beta", 1.0, 1.5, 3.0),
         "beta, leaning back": (45.0, "beta", 1.0, 1.5, 2.0),
         "alpha": (120.0, "alpha", 0.5, 2.0, 3.0)}


def _case(name, n):
    offset, family, c1, c2, e_end = CASES[name]
    wave = SimpleWave(PHI, 1.0, math.radians(offset), (0.0, 0.0), 0.0, math.radians(10.0), 1.0, family)
    s = np.r_[np.linspace(-10.0, 0.0, 10 * n + 1)[:-1], np.linspace(0.0, 1.0, n + 1),
              np.linspace(1.0, e_end, int((e_end - 1.0) * n) + 1)[1:]]
    dist = np.where(s >= 0.0, 0.05 + c1 * (e_end - s), 0.05 + c1 * e_end - c2 * s)
    pts = np.array([wave.point(a, b) for a, b in zip(s, dist)])
    state = np.array([wave.state(a) for a in s])
    data = CauchyData(LAW, pts[:, 0], pts[:, 1], state[:, 0], state[:, 1], downstream=wave.direction(0.0))
    assert data.orientation == wave.orientation()
    return wave, data


def _split(name, n):
    wave, data = _case(name, n)
    xc, yc, sc = wave.cusp()
    e = wave.direction(sc)
    far = (xc + 6.0 * e[0], yc + 6.0 * e[1])
    return wave, split_at_cusp(LAW, data, wave.family, ends=[("far", far, (-e[1], e[0]))])


@pytest.mark.parametrize("name", list(CASES))
def test_the_line_starts_at_the_cusp_and_ends_as_the_exact_far_jump(name):
    wave, split = _split(name, 25)
    xc, yc, _ = wave.cusp()
    line = split.line.arrays()
    assert split.line.end_on == "far"
    # the first node is the located cusp, with no jump
    assert math.hypot(line["x"][0] - xc, line["y"][0] - yc) < 5e-3
    jump = line["psi_minus"] - line["psi_plus"]
    assert jump[0] == 0.0 and line["p_minus"][0] == line["p_plus"][0]
    # traction continuity (eqs. 15-16) at every node, and the line spacelike upstream, timelike downstream
    r_n, r_s = physics.jump_residuals(line["p_plus"], line["psi_plus"], line["p_minus"], line["psi_minus"],
                                      line["eta"], PHI)
    assert np.max(np.abs(r_n)) < 1e-11 and np.max(np.abs(r_s)) < 1e-11
    assert split.line.min_margin > 0.0
    # its strength grows as it absorbs the wave's lines from both sides ...
    sense = math.copysign(1.0, wave.turn)
    assert np.all(np.diff(sense * jump) > -1e-12)
    # ... until both sides are uniform: the exact straight jump between them, to round-off
    ratio, eta, psi_m = wave.far_jump()
    assert line["psi_plus"][-1] == pytest.approx(wave.psi0, abs=1e-12)
    assert jump[-1] == pytest.approx(psi_m - wave.psi0, abs=1e-10)
    assert line["p_minus"][-1] / line["p_plus"][-1] == pytest.approx(ratio, abs=1e-10)
    assert physics.reduce_eta(line["eta"][-1]) == pytest.approx(physics.reduce_eta(eta), abs=1e-10)
    # which is the sharp corner's of the same turn but for a third-order term of the turn
    ratio_c, eta_c, _, psi_c = wave.sharp_corner_jump()
    assert abs(jump[-1] - (psi_c - wave.psi0)) < math.radians(0.05)
    assert abs(ratio - ratio_c) < 1e-3


@pytest.mark.parametrize("name", list(CASES))
def test_the_nets_on_both_sides_keep_their_orientation(name):
    """The Jacobian of each net keeps its sign at every node: the upstream sheet trimmed at its
    own fold, the downstream sheet, and the region past the cusp bounded by the line."""
    _, split = _split(name, 25)
    for net in (split.upstream, split.plus, split.sheet, split.minus):
        jac = node_jacobian(net)
        assert jac.size > 100
        assert np.all(jac > 0.0) or np.all(jac < 0.0)


def test_the_line_converges_with_the_net():
    """The cusp at second order; the jump at a fixed arc length from the cusp, where the line is
    curved and its sides are not uniform, converges (its differences shrink about fourfold)."""
    cusp_err, jump_at = [], []
    for n in (25, 50, 100):
        wave, split = _split("beta, leaning forward", n)
        xc, yc, _ = wave.cusp()
        cusp_err.append(math.hypot(split.cusp.x - xc, split.cusp.y - yc))
        line = split.line.arrays()
        arc = np.r_[0.0, np.cumsum(np.hypot(np.diff(line["x"]), np.diff(line["y"])))]
        jump_at.append(np.interp(1.0, arc, line["psi_minus"] - line["psi_plus"]))
    assert cusp_err[0] / cusp_err[1] > 3.5 and cusp_err[1] / cusp_err[2] > 3.5
    d1, d2 = abs(jump_at[1] - jump_at[0]), abs(jump_at[2] - jump_at[1])
    assert d2 < math.radians(0.01) and d1 / d2 > 3.0


def test_the_trimmed_sheet_ends_on_the_envelope():
    """``trim_fold``: the upstream sheet's edge past the cusp follows the fold of its lines: where
    a generation is trimmed, at the crossing of the edge's line with the next (left out) one,
    which traces the envelope ``E(s) = w(s) + (sin(beta)/kappa) e(s)`` at mid-parameters."""
    wave, data = _case("beta, leaning forward", 50)
    xc, yc, sc = wave.cusp()
    plus = march(LAW, data.orientation, data.row(), trim_fold="right")
    s_of = np.r_[np.linspace(-10.0, 0.0, 501)[:-1], np.linspace(0.0, 1.0, 51), np.linspace(1.0, 3.0, 101)[1:]]
    f = plus.flat()
    node = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(f["a"], f["b"]))}
    checked, past, edge = 0, [], None
    for m, row in enumerate(plus.rows):
        if len(row) < 2:
            continue
        n = row.n0 + 2 * (len(row) - 1)
        a, b = (n - m) // 2, (n + m) // 2
        trimmed, edge = edge is not None and b < edge, b  # this generation was trimmed at its fold
        s = s_of[b]
        if not (trimmed and 0.2 < s < sc - 0.02) or (a + 1, b) not in node:
            continue
        # where a generation was trimmed, its edge node lies on its (straight) line and within a
        # few chords of where the next line (b + 1, left out) crosses it, along it (the crossing
        # is seen at the node after it: up to two chords past)
        k, k_prev = node[(a, b)], node[(a + 1, b)]
        chord = math.hypot(plus.x[k] - plus.x[k_prev], plus.y[k] - plus.y[k_prev])
        w, e = wave.wall(s), wave.direction(s)
        w1, e1 = wave.wall(s_of[b + 1]), wave.direction(s_of[b + 1])
        lam = np.linalg.solve(np.array([e, (-e1[0], -e1[1])]).T, np.subtract(w1, w))[0]
        along = (plus.x[k] - w[0]) * e[0] + (plus.y[k] - w[1]) * e[1]
        across = (plus.y[k] - w[1]) * e[0] - (plus.x[k] - w[0]) * e[1]
        assert abs(across) < 1e-3
        past.append((along - lam) / chord)
        checked += 1
    assert checked >= 10  # every line of the wave there (0.02 apart)
    assert 0.0 < min(past) and max(past) < 2.5
    with pytest.raises(ValueError, match="trim_fold"):
        march(LAW, data.orientation, data.row(), trim_fold="both")


def test_data_that_do_not_fold_start_no_line():
    wave = SimpleWave(PHI, 1.0, math.radians(15.0), (0.0, 0.0), 0.0, math.radians(10.0), 1.0, "beta")
    s = np.linspace(-3.0, -1.0, 41)  # the uniform state only
    pts = np.array([wave.point(a, 0.05 + 1.5 * (1.0 - a)) for a in s])
    data = CauchyData(LAW, pts[:, 0], pts[:, 1], np.full(s.size, 1.0), np.full(s.size, wave.psi0),
                      downstream=wave.direction(0.0))
    with pytest.raises(NumericalError, match="do not fold"):
        split_at_cusp(LAW, data, "beta")
