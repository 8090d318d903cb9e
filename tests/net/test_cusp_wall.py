"""The bending wall itself: the simple wave marched from the uniform state next to a curved wall
(granflow.net.PolylineBoundary), its cusp located in the march, and the discontinuity started
there and tracked between the wall and the upstream sheet (granflow.net.cusp.split_at_cusp),
against granflow.exact.SimpleWave.
"""

import math

import numpy as np
import pytest

from granflow import physics
from granflow.exact import SimpleWave
from granflow.net import CauchyData, LineBoundary, PolylineBoundary, march
from granflow.net.cusp import fold_cusp, node_jacobian, split_at_cusp
from granflow.physics import CoulombLaw

PHI = math.radians(30.0)
LAW = CoulombLaw(PHI, 0.0)
WAVE = SimpleWave(PHI, 1.0, math.radians(15.0), (0.0, 0.0), 0.0, math.radians(10.0), 1.0, "beta")


def _wall(n, s_end):
    """The wall from s = -1 to ``s_end`` as a polyline, ``n`` segments per unit of arc, ``psi`` exact."""
    s = np.r_[np.linspace(-1.0, 0.0, n + 1)[:-1], np.linspace(0.0, 1.0, n + 1),
              np.linspace(1.0, s_end, int((s_end - 1.0) * n) + 1)[1:]]
    pts = np.array([WAVE.wall(v) for v in s])
    return PolylineBoundary(pts[:, 0], pts[:, 1], [WAVE.state(v)[1] for v in s], name="wall")


def _data(n, reach, back):
    """The uniform state on the segment from the wall point s = -0.5 to the point ``reach`` out on
    the leaving line ``back`` upstream of it, about ``n`` points per unit of length; its end on
    the wall is the net's right end (the wall receives the alpha lines)."""
    p0, p1 = np.array(WAVE.wall(-0.5)), np.array(WAVE.point(-0.5 - back, reach))
    t = np.linspace(0.0, 1.0, int(n * np.hypot(*(p1 - p0))) + 1)
    pts = p0 + t[:, None] * (p1 - p0)
    data = CauchyData(LAW, pts[:, 0], pts[:, 1], np.full(t.size, WAVE.p0), np.full(t.size, WAVE.psi0),
                      downstream=WAVE.direction(-0.5))
    assert data.reversed and data.orientation == WAVE.orientation()
    return data


def test_a_straight_polyline_is_the_straight_wall():
    data = _data(25, 4.0, 2.0)
    t = (math.cos(WAVE.theta0), math.sin(WAVE.theta0))
    straight = LineBoundary(WAVE.w0, t, WAVE.psi0, name="wall")
    poly = PolylineBoundary([-2.0 * t[0], 20.0 * t[0]], [-2.0 * t[1], 20.0 * t[1]], [WAVE.psi0] * 2, name="wall")
    a = march(LAW, data.orientation, data.row(False, True), right=straight)
    b = march(LAW, data.orientation, data.row(False, True), right=poly)
    assert a.node_count == b.node_count > 1000
    assert np.max(np.abs(a.x - b.x)) < 1e-13 and np.max(np.abs(a.p - b.p)) < 1e-13


def test_the_wall_march_makes_the_simple_wave_and_folds_at_its_cusp():
    xc, yc, _ = WAVE.cusp()
    field_err, cusp_err = [], []
    for n in (25, 50):
        data = _data(n, 8.0, 4.0)
        net = march(LAW, data.orientation, data.row(False, True), right=_wall(n, 8.0), stop_at_fold=True)
        assert net.stopped_by == "fold"
        cusp = fold_cusp(net, "beta")
        cusp_err.append(math.hypot(cusp.x - xc, cusp.y - yc))
        # the field at nodes of the wave away from the fold
        far = np.flatnonzero(np.hypot(net.x - xc, net.y - yc) > 0.5)
        pick = far[np.linspace(0, far.size - 1, 60).astype(int)]
        p, psi = WAVE.field(net.x[pick], net.y[pick])
        assert np.ptp(psi) > math.radians(5.0)  # the nodes picked cover the wave
        field_err.append(max(np.max(np.abs(p - net.p[pick])), np.max(np.abs(psi - net.psi[pick]))))
        assert np.all(node_jacobian(net) > 0.0) or np.all(node_jacobian(net) < 0.0)
    assert field_err[1] < 1e-4 and field_err[0] / field_err[1] > 3.0
    assert cusp_err[1] < 2e-3 and cusp_err[0] / cusp_err[1] > 4.0


def _split(n, reach, back, wall_end, far):
    xc, yc, sc = WAVE.cusp()
    e = WAVE.direction(sc)
    end = (xc + far * e[0], yc + far * e[1])
    return split_at_cusp(LAW, _data(n, reach, back), "beta", ends=[("far", end, (-e[1], e[0]))],
                         boundary=_wall(n, wall_end), on_boundary=True)


def _jump_at(split, arcs):
    line = split.line.arrays()
    arc = np.r_[0.0, np.cumsum(np.hypot(np.diff(line["x"]), np.diff(line["y"])))]
    return np.interp(arcs, arc, line["psi_minus"] - line["psi_plus"]), line


def test_the_line_from_the_cusp_between_the_wall_and_the_upstream_sheet():
    """Traction continuity on the line, one sign of each net's Jacobian, and, once the line has
    absorbed the bend's lines, the straight jump from the uniform state to the state beyond the
    bend (its beta lines come from the wall just past the bend, whose alpha lines have not
    crossed the line): ``SimpleWave.far_jump``, at second order."""
    ratio, eta, psi_m = WAVE.far_jump()
    err = []
    for n in (25, 50):
        split = _split(n, 16.0, 8.0, 14.0, 6.0)
        assert split.line.end_on == "far" and split.line.min_margin > 0.0
        (at5,), line = _jump_at(split, [5.0])
        r_n, r_s = physics.jump_residuals(line["p_plus"], line["psi_plus"], line["p_minus"], line["psi_minus"],
                                          line["eta"], PHI)
        assert np.max(np.abs(r_n)) < 1e-11 and np.max(np.abs(r_s)) < 1e-11
        for net in (split.upstream, split.plus, split.sheet, split.minus):
            assert np.all(node_jacobian(net) > 0.0) or np.all(node_jacobian(net) < 0.0)
        assert line["psi_minus"][0] == line["psi_plus"][0]
        err.append(abs(at5 - (psi_m - WAVE.psi0)))
    assert err[1] < 2e-6 and err[0] / err[1] > 3.0


def test_far_from_the_cusp_the_line_turns_toward_the_sharp_corners_jump():
    """The alpha lines that cross the line reach the wall beyond the bend, and the beta lines from
    there reach the line only far away (tens of bend lengths): only there does the line leave the
    far jump of the bend's end state for the sharp corner's jump of the same turn."""
    ratio_c, _, _, psi_c = WAVE.sharp_corner_jump()
    _, _, psi_m = WAVE.far_jump()
    (near, far), _ = _jump_at(_split(10, 70.0, 35.0, 80.0, 40.0), [20.0, 40.0])
    assert near == pytest.approx(psi_m - WAVE.psi0, abs=1e-5)
    sharp = psi_c - WAVE.psi0
    assert abs(far - sharp) < 0.8 * abs(near - sharp)
