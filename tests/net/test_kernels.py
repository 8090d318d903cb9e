"""Unit tests of the compiled kernels of :mod:`granflow.net` and of its interpolation, each
through its own interface: the unit processes against the Rankine state (straight
characteristics, ``p`` linear in depth: the trapezoidal rule of the compatibility relations is
exact, so every node is the exact state to round-off), the triangulation of a net's rows and
the point location and interpolation on it against linear fields."""

import math

import numpy as np
import pytest

from granflow import exact
from granflow.errors import NumericalError
from granflow.net import Net, Row, _codes, _mesh, _nodes
from granflow.net.interpolate import TriangulatedField
from granflow.physics import CoulombLaw

PHI = math.radians(30.0)
UNIT_WEIGHT = 1500.0 * 9.81
X_TOP = 2.0
TOL, MAX_ITER = 1e-13, 50


def _rankine(state):
    law = CoulombLaw(PHI, UNIT_WEIGHT)
    psi = float(exact.rankine_psi(state))
    p = lambda x: float(exact.rankine_p(x, X_TOP, 1000.0, PHI, UNIT_WEIGHT, state))  # noqa: E731
    return law, psi, p


@pytest.mark.parametrize("state", ["passive", "active"])
def test_the_interior_node_of_a_rankine_state_is_exact(state):
    law, psi, p = _rankine(state)
    eps = law.eps
    a, b = (1.5, 0.2), (1.5, 0.6)  # the alpha neighbour A and the beta neighbour B on a level
    for sig_a, sig_b in ((-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (1.0, -1.0)):
        xc, yc, pc, sc, la, lb, status = _nodes.interior_node(
            law.kernel_parameters(), sig_a, sig_b, *a, p(a[0]), psi, *b, p(b[0]), psi, TOL, MAX_ITER)
        if status != _codes.OK:
            continue  # (an orientation whose characteristics from A and B do not meet ahead)
        # C on the straight alpha line from A and the beta line from B
        assert (xc - a[0]) * math.sin(psi - eps) == pytest.approx((yc - a[1]) * math.cos(psi - eps), abs=1e-14)
        assert (xc - b[0]) * math.sin(psi + eps) == pytest.approx((yc - b[1]) * math.cos(psi + eps), abs=1e-14)
        assert la > 0.0 and lb > 0.0
        assert sc == pytest.approx(psi, abs=1e-14) and pc == pytest.approx(p(xc), rel=1e-13)
        break
    else:  # pragma: no cover - one of the orientations is the net's
        pytest.fail("no orientation gave an interior node")


def test_the_boundary_node_of_a_rankine_state_lies_on_its_line_with_the_exact_state():
    law, psi, p = _rankine("passive")
    x0, y0 = 1.5, 0.2
    # the alpha line from the neighbour meets the straight boundary y = 0.5 (direction (1, 0))
    for sigma in (1.0, -1.0):
        x, y, pc, sc, status = _nodes.boundary_node(law.kernel_parameters(), sigma, True, x0, y0, p(x0), psi,
                                                    0.0, 0.5, 1.0, 0.0, psi, TOL, MAX_ITER)
        if status == _codes.OK:
            break
    assert status == _codes.OK
    assert y == pytest.approx(0.5, abs=1e-15) and sc == psi and pc == pytest.approx(p(x), rel=1e-13)
    # the node lies on the alpha characteristic from the neighbour
    assert (x - x0) * math.sin(psi - law.eps) == pytest.approx((y - y0) * math.cos(psi - law.eps), abs=1e-14)
    # a boundary along the arriving characteristic is reported, not solved
    along = (math.cos(psi - law.eps), math.sin(psi - law.eps))
    *_, status = _nodes.boundary_node(law.kernel_parameters(), 1.0, True, x0, y0, p(x0), psi, x0, y0, *along, psi,
                                      TOL, MAX_ITER)
    assert status == _codes.BOUNDARY_ALONG


def test_the_characteristic_node_steps_along_its_characteristic_with_the_exact_state():
    law, psi, p = _rankine("active")
    x0, y0 = 1.2, 0.3
    # the boundary: the alpha line of the state through (x0, y0), followed down (sigma = -1)
    x, y, pc, sc, status = _nodes.characteristic_node(law.kernel_parameters(), -1.0, True, x0, y0, p(x0), psi,
                                                      x0, y0, psi, 0.05, TOL, MAX_ITER)
    assert status == _codes.OK
    assert math.hypot(x - x0, y - y0) == pytest.approx(0.05, rel=1e-13) and x < x0
    assert (x - x0) * math.sin(psi - law.eps) == pytest.approx((y - y0) * math.cos(psi - law.eps), abs=1e-14)
    assert sc == psi and pc == pytest.approx(p(x), rel=1e-13)


def _grid_net(m_count=6, width=5):
    """A net of ``m_count`` generations of ``width`` nodes each (``n0`` alternating), on a sheared grid."""
    rows = []
    for m in range(m_count):
        n0 = m % 2
        n = n0 + 2 * np.arange(width - (m % 2))
        x = 1.0 - 0.1 * m + 0.0 * n
        y = 0.05 * n + 0.01 * m
        rows.append(Row(x.astype(float), y.astype(float), np.zeros(x.size), np.zeros(x.size), n0,
                        np.zeros(x.size, dtype=np.int8), False, False))
    return Net.from_rows(rows, (-1.0, -1.0))


def test_the_triangles_of_a_net_cover_its_rows_and_interpolate_linear_fields_exactly():
    net = _grid_net()
    tri, nbr = net.triangles()
    assert tri.shape[1] == 3 and tri.shape[0] > 0 and nbr.shape == tri.shape
    area = 0.5 * np.abs((net.x[tri[:, 1]] - net.x[tri[:, 0]]) * (net.y[tri[:, 2]] - net.y[tri[:, 0]])
                        - (net.x[tri[:, 2]] - net.x[tri[:, 0]]) * (net.y[tri[:, 1]] - net.y[tri[:, 0]]))
    assert np.all(area > 0.0)  # no degenerate triangle
    for t in range(tri.shape[0]):  # neighbours are mutual
        for k in range(3):
            if nbr[t, k] >= 0:
                assert t in nbr[nbr[t, k]]
    f, g = 3.0 + 2.0 * net.x - 5.0 * net.y, -1.0 + 0.5 * net.y
    field = TriangulatedField(net, values=(f, g))
    rng = np.random.default_rng(3)
    t = rng.integers(0, tri.shape[0], 40)
    w = rng.dirichlet(np.ones(3), 40)
    px = np.einsum("ij,ij->i", w, net.x[tri[t]])
    py = np.einsum("ij,ij->i", w, net.y[tri[t]])
    a, b = field.many(px, py)
    np.testing.assert_allclose(a, 3.0 + 2.0 * px - 5.0 * py, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(b, -1.0 + 0.5 * py, rtol=1e-13, atol=1e-13)
    found = _mesh.locate(field._px, field._py, tri, nbr, float(px[0]), float(py[0]), 0)
    assert found >= 0 and found in np.flatnonzero(np.all(np.isin(tri, tri[found]), axis=1))


def test_a_point_just_outside_a_net_is_extrapolated_and_one_far_away_is_an_error():
    net = _grid_net()
    f = 3.0 + 2.0 * net.x - 5.0 * net.y
    field = TriangulatedField(net, values=(f, f))
    x_edge, y_edge = net.x[0], net.y[0] - 0.01  # just beyond the first row's end
    a, _ = field(x_edge, y_edge)
    assert a == pytest.approx(3.0 + 2.0 * x_edge - 5.0 * y_edge, rel=1e-12)
    with pytest.raises(NumericalError, match="outside the computed net") as info:
        field.many(np.array([net.x[0]]), np.array([net.y[0] + 10.0]))
    assert info.value.point is not None


def test_the_plain_c_benchmark_of_the_interior_node_computes_the_same_nodes(capsys):
    """benchmarks/interior_node_c.py marches one triangle of dependence by granflow's kernel and by
    the same unit process in C: both give the same nodes (checksums to the bit where a compiler
    exists), so its speed ratio compares like with like."""
    import importlib.util
    import shutil
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "interior_node_c.py"
    spec = importlib.util.spec_from_file_location("interior_node_c", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = module.main(120, end_to_end=False)
    assert out["nodes"] == 120 * 119 // 2 and out["granflow"]["sum_p"] > 0.0
    if shutil.which("gcc") or shutil.which("cc"):
        assert out["checksums_agree"] and out["c"]["sum_p"] == out["granflow"]["sum_p"]
