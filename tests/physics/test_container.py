"""The container as data (issue 13): the wall as straight segments from the top corner to the
outlet, read by the solver for its top corner, wall line and wall state."""

import math

import numpy as np
import pytest

from granflow.errors import ParameterError
from granflow.problem import Container, Hopper, HopperProblem, WallSegment, WedgeHopper


def test_a_hopper_is_one_inclined_segment_through_the_apex():
    geo = Hopper(theta_w=17.0, phi_w=9.0, top_width=3.0, outlet_width=0.3)
    container = geo.container
    (segment,) = container.segments
    assert container.top_corner == (geo.x_top, 1.5) and container.outlet_corner == (geo.x_outlet, 0.15)
    assert container.joints == () and not container.axisymmetric
    assert segment.half_angle == geo.theta_w_rad and segment.outward_normal == geo.wall_outward_normal
    (point, direction) = segment.line
    assert point == (0.0, 0.0)  # the apex, exactly
    assert direction == (math.cos(geo.theta_w_rad), math.sin(geo.theta_w_rad))
    x = np.array([0.0, geo.x_outlet, 1.0, geo.x_top, 2 * geo.x_top])
    np.testing.assert_allclose(container.wall_y(x), x * math.tan(geo.theta_w_rad), rtol=1e-15, atol=1e-15)
    assert Hopper(kind="conical").container.axisymmetric


def test_a_bin_on_a_hopper_is_two_segments_joined_at_the_transition():
    hopper = Hopper(theta_w=20.0)
    transition = hopper.container.top_corner
    bin_wall = WallSegment((transition[0] + 4.0, transition[1]), transition, 11.5)
    container = Container((bin_wall, hopper.container.segments[0]))
    assert bin_wall.half_angle == 0.0 and bin_wall.line == (transition, (1.0, 0.0))
    assert container.joints == (transition,) and container.x_top == transition[0] + 4.0
    assert container.segment_at(transition[0] + 1.0) is bin_wall
    assert container.segment_at(transition[0] - 1.0) is container.segments[1]
    y = container.wall_y(np.array([transition[0] + 2.0, transition[0], 0.5 * transition[0]]))
    np.testing.assert_allclose(y, [1.0, 1.0, 0.5], rtol=1e-12)
    with pytest.raises(ParameterError, match="segments"):
        Container((container.segments[1], bin_wall))  # not joined: the hopper's bottom is not the bin's top
    with pytest.raises(ParameterError, match="segments"):
        Container(())


def test_the_solver_reads_the_wall_from_the_container():
    from granflow.silo.geometry import _Hopper, _law

    problem = HopperProblem.from_inputs(theta_w=31.0, phi_w=14.0)
    hopper = _Hopper(problem, _law(problem))
    segment = problem.geometry.container.segments[0]
    assert hopper.lines["wall"] == segment.line and hopper.top_corner == problem.geometry.container.top_corner
    assert hopper.wall_outward_normal == segment.outward_normal and hopper.x_out == problem.geometry.x_outlet


def test_a_silo_s_container_and_the_boundaries_next_to_each_segment():
    """A bin adds a vertical segment above the hopper's: the solver's view of each segment has its
    own upper end, line and normal, and at the joint only directions into both the bin and the
    hopper enter the material; arc lengths run along the whole wall."""
    import math

    from granflow.silo.geometry import _Hopper, _law

    problem = HopperProblem.from_inputs(state="filling", bin_height=2.0)
    container = problem.geometry.container
    bin_wall, hopper_wall = container.segments
    assert bin_wall.half_angle == 0.0 and bin_wall.bottom == hopper_wall.top == container.joints[0]
    assert container.top_corner == (problem.geometry.x_top + 2.0, 1.0)
    upper, lower = _Hopper(problem, _law(problem), 0), _Hopper(problem, _law(problem))
    assert upper.top_corner == container.top_corner and lower.top_corner == container.joints[0]
    assert upper.wall_outward_normal == 0.5 * math.pi and lower.wall_outward_normal == hopper_wall.outward_normal
    inside = lower.inside(container.joints[0], "wall")
    theta = problem.geometry.theta_w_rad
    assert inside((-1.0, -1.0)) and inside((-math.cos(theta), -1.01 * math.sin(theta)))
    assert not inside((-math.cos(theta), -0.99 * math.sin(theta)))  # just outside the hopper wall
    assert not inside((0.1, 0.99)) and inside((1.0, -1e-3))  # just inside the bin, up its wall
    assert not inside((0.0, 1.0))  # into the bin's wall
    assert lower.half_width((problem.geometry.x_top + 1.0, 0.0), "axis") == 1.0
    assert lower.half_width((1.0, 0.0), "axis") == pytest.approx(math.tan(theta))
    x = np.array([container.top_corner[0], container.joints[0][0], problem.geometry.x_outlet])
    s = container.arc_length(x, container.wall_y(x))
    assert s[0] == 0.0 and s[1] == pytest.approx(2.0)
    assert s[2] == pytest.approx(2.0 + (problem.geometry.x_top - problem.geometry.x_outlet) / math.cos(theta))
    assert list(container.segment_index(x)) == [0, 0, 1]


def test_the_old_name_of_the_hopper_warns_and_is_a_hopper():
    from granflow.problem import Hopper

    with pytest.warns(DeprecationWarning, match="granflow.Hopper"):
        old = WedgeHopper(theta_w=17.0, kind="conical")
    assert isinstance(old, Hopper) and old.container == Hopper(theta_w=17.0, kind="conical").container
    import granflow

    assert granflow.Hopper is Hopper and granflow.WedgeHopper is WedgeHopper
