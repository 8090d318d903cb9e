"""The cusp where the characteristics of one family first cross (granflow.net.cusp), against the
exact weightless simple wave of a smoothly bending wall (granflow.exact.SimpleWave).

The net is marched from the exact Cauchy data on a curve that crosses the wave's leaving lines
upstream of the cusp, from the uniform state to the wall's end of the bend; the leaving lines
converge and the march stops at their fold (``stop_at_fold``).
"""

import math

import numpy as np
import pytest

from granflow.errors import CrossingCharacteristicsError, NumericalError
from granflow.exact import SimpleWave
from granflow.net import CauchyData, march
from granflow.net.cusp import fold_cusp, node_jacobian
from granflow.physics import CoulombLaw

PHI = math.radians(30.0)
LAW = CoulombLaw(PHI, 0.0)


def _wave(offset_deg, family, turn_deg=10.0):
    return SimpleWave(PHI, 1.0, math.radians(offset_deg), (0.0, 0.0), 0.0, math.radians(turn_deg), 1.0, family)


def _data(wave, n):
    """Exact Cauchy data on the curve ``l = 0.05 + 1.5 (1 - s)`` across the lines ``-3 <= s <= 1``."""
    s = np.linspace(-3.0, 1.0, n + 1)
    pts = np.array([wave.point(a, 0.05 + 1.5 * (1.0 - a)) for a in s])
    state = np.array([wave.state(a) for a in s])
    return CauchyData(LAW, pts[:, 0], pts[:, 1], state[:, 0], state[:, 1], downstream=wave.direction(0.0))


def test_the_march_stops_at_the_fold_or_names_it():
    wave = _wave(15.0, "beta")
    data = _data(wave, 100)
    with pytest.raises(CrossingCharacteristicsError) as info:
        march(LAW, data.orientation, data.row())
    net = march(LAW, data.orientation, data.row(), stop_at_fold=True)
    assert net.stopped_by == "fold"
    assert net.folded_at[1] == pytest.approx(info.value.point)
    xc, yc, _ = wave.cusp()
    # the march meets the fold within a few node spacings of the cusp
    assert math.hypot(net.folded_at[1][0] - xc, net.folded_at[1][1] - yc) < 0.1
    # the generations kept lie before the fold: the net's Jacobian keeps its sign at every node
    assert np.all(node_jacobian(net) > 0.0) or np.all(node_jacobian(net) < 0.0)


@pytest.mark.parametrize("offset, family", [(15.0, "beta"), (0.0, "beta"), (90.0, "alpha"), (165.0, "beta")])
def test_the_cusp_converges_to_the_exact_point_at_second_order(offset, family):
    wave = _wave(offset, family)
    xc, yc, sc = wave.cusp()
    p_exact, psi_exact = wave.state(sc)
    errors = []
    for n in (100, 200, 400):
        data = _data(wave, n)
        # the net's families march as the exact wave's own senses say
        assert data.orientation == wave.orientation()
        net = march(LAW, data.orientation, data.row(), stop_at_fold=True)
        cusp = fold_cusp(net, family)
        assert cusp.family == family
        errors.append(math.hypot(cusp.x - xc, cusp.y - yc))
        assert cusp.p == pytest.approx(p_exact, rel=0.05 / n)
        assert cusp.psi == pytest.approx(psi_exact, abs=0.05 / n)
        # the line starts along the leaving characteristic (the envelope's tangent at the cusp)
        e = wave.direction(sc)
        assert abs(cusp.direction[0] * e[1] - cusp.direction[1] * e[0]) < 1e-3
        assert cusp.direction[0] * e[0] + cusp.direction[1] * e[1] > 0.0
    assert errors[-1] < 3e-4
    assert errors[0] / errors[1] > 3.0 and errors[1] / errors[2] > 3.0


def test_the_cusp_state_converges():
    wave = _wave(15.0, "beta")
    p_exact, psi_exact = wave.state(wave.cusp()[2])
    err = []
    for n in (100, 400):
        cusp = fold_cusp(march(LAW, *(lambda d: (d.orientation, d.row()))(_data(wave, n)), stop_at_fold=True), "beta")
        err.append(abs(cusp.psi - psi_exact))
    assert err[1] < err[0] / 4.0


def test_a_family_that_does_not_converge_has_no_cusp():
    wave = _wave(15.0, "beta")
    net = march(LAW, *(lambda d: (d.orientation, d.row()))(_data(wave, 100)), stop_at_fold=True)
    with pytest.raises(NumericalError, match="no cusp"):
        fold_cusp(net, "alpha")  # the arriving family fans out across the wave
    with pytest.raises(ValueError):
        fold_cusp(net, "gamma")
