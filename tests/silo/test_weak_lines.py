"""Weak stress discontinuities (issue 12, section 3): reflected from the axis in the filling
state, and the weakening lines of steep, high-friction discharge.

In the filling state the first line can reach the axis within a fraction of a degree of the
axis value ``psi = 90 deg``: the line the axis vertex would start is within half that jump of a
characteristic, its nodes amplify errors like the inverse of the jump and its march failed at
every resolution.  A weak jump is replaced by the characteristic from the vertex (the edge of
the upstream net), across which the region below continues (``granflow.silo.vertices._weak_vertex_region``).
"""

import math

import numpy as np
import pytest

import granflow
from granflow import checks
from granflow.physics import uniform_jump

#: (inputs, converged jump at the axis vertex, degrees); both failed at every resolution (the
#: first one at generation 18 of its axis line at resolution 12)
REPRODUCERS = [
    (dict(theta_w=14.45, phi=35.4, phi_w=27.54, state="filling"), -0.0017),
    (dict(theta_w=17.08, phi=22.58, phi_w=16.73, surcharge=1000.0, state="filling"), -0.058),
]


@pytest.mark.parametrize("phi_deg", [22.0, 35.0])
def test_weak_jump_agrees_with_the_characteristic_relation_to_third_order(phi_deg):
    """The jump conditions' pressure ratio of a weak line (the root whose ratio is near
    ``exp(2 tan(phi) Delta)``) differs from the characteristic relation across it by O(Delta^3),
    as a weak shock's Riemann invariant: replacing the line by the characteristic changes the
    states by far less than the jump itself."""
    phi = math.radians(phi_deg)
    scaled = []
    for delta in (1e-2, 1e-3, 1e-4):
        relation = math.exp(2.0 * math.tan(phi) * delta)
        ratio = min((r for _, r in uniform_jump(1.0, 0.5 * math.pi + delta, 0.5 * math.pi, phi)),
                    key=lambda r: abs(r - relation))
        scaled.append(abs(ratio - relation) / delta ** 3)
    assert max(scaled) < 1.0
    assert scaled[0] > 0.01  # the third-order term exists: the comparison can fail


def _weak_line(result):
    """The one weak line, from the axis: a characteristic (type margin zero to round-off)."""
    weak = [d for d in result.summary["discontinuities"] if "weak_jump_deg" in d]
    assert len(weak) == 1 and weak[0]["start_on"] == "axis"
    assert abs(weak[0]["min_type_margin_deg"]) < 1e-9
    return weak[0]


@pytest.mark.parametrize("inputs, jump", REPRODUCERS)
def test_weak_axis_reflection_solves_with_the_invariants(inputs, jump):
    """Each reproducer solves at 12 and 24: the wall is at its friction, every real line carries
    the traction across it to round-off and the weak one to the order of its jump squared, and
    the vertical balance is small and falls with the resolution."""
    residual, jumps = {}, {}
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, **inputs)
        weak = _weak_line(result)
        jumps[resolution] = weak["weak_jump_deg"]
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(inputs["phi_w"])),
                                   rtol=1e-9)
        delta = math.radians(abs(weak["weak_jump_deg"]))
        for d in result.summary["discontinuities"]:
            mismatch = max(checks.traction_jumps(result, d["k"]))
            assert mismatch < (10.0 * delta ** 2 if d is weak or d["k"] == weak["k"] else 1e-10), d["k"]
        x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
        residual[resolution] = max(abs(checks.vertical_balance(result, x_out + f * (x_top - x_out)))
                                   for f in (0.8, 0.5, 0.2))
    assert residual[24] < residual[12] < 1e-3
    # the vertex jump is a converged quantity of one sign (the compressive one), not round-off
    for value in jumps.values():
        assert value == pytest.approx(jump, rel=0.5)


@pytest.mark.slow
@pytest.mark.parametrize("inputs, jump", REPRODUCERS)
def test_weak_axis_reflection_solves_at_48(inputs, jump):
    result = granflow.solve_hopper(resolution=48, **inputs)
    assert _weak_line(result)["weak_jump_deg"] == pytest.approx(jump, rel=0.1)
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(inputs["phi_w"])),
                               rtol=1e-9)


# Steep, high-friction discharge (and a steep filling wedge): the reflected lines weaken toward
# the apex (jumps 11, 6, 3.4, 2, 1.2, 0.8 deg ... at theta_w = 19.86, phi = 44.58) and lie within
# half their jump of a characteristic; each follows the bending characteristics of the region
# above it.  The vertex seed's points put its nodes where that region's characteristics reach it:
# where they were too sparse (the line turning by 2-4 times its margin in one step) its Newton
# solve failed or the next cell inverted, at every resolution.  The region is marched again on a
# seed twice as fine (and closer to the vertex) until it solves (granflow.silo.vertices._refine_after).
REFINED = [
    dict(theta_w=13.2, phi=37.56, phi_w=17.87, surcharge=5000.0),
    dict(theta_w=21.12, phi=42.69, phi_w=15.77, surcharge=1000.0),
    dict(theta_w=13.68, phi=28.58, phi_w=14.56, state="filling"),
    # and a weak axis reflection (-0.09 deg) whose characteristic reaches the wall: the wall below
    # it was dropped from the wall table (its nodes marked as the characteristic's), and the
    # vertical balance at the outlet was off by 29 % of the weight at resolution 24
    dict(theta_w=11.57, phi=22.18, phi_w=10.18, surcharge=1000.0, state="filling"),
]


def _refined_lines(result):
    return [d["k"] for d in result.summary["discontinuities"] if d.get("seed_refinement", 1) > 1]


@pytest.mark.parametrize("inputs", REFINED, ids=["theta13", "theta21", "filling13", "filling11"])
def test_weak_reflected_lines_solve_on_refined_seeds(inputs):
    """Each case solves at 12 and 24 with some region on a refined seed: the wall is at its
    friction down to the outlet, every line carries the traction across it to round-off, the
    vertical balance is small down to the outlet, and in discharge the mass flux is the same
    through three sections."""
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, **inputs)
        lines = result.summary["discontinuities"]
        assert result.summary["status"] == 0
        assert _refined_lines(result), "no region needed a refined seed: the reproducer no longer tests it"
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(inputs["phi_w"])),
                                   rtol=1e-9)
        for d in lines:
            assert max(checks.traction_jumps(result, d["k"])) < 1e-9, d["k"]
        x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
        assert result.wall["x"].min() == pytest.approx(x_out, rel=1e-12)  # the wall table reaches the outlet
        for f in (0.8, 0.5, 0.2, 0.05):
            assert abs(checks.vertical_balance(result, x_out + f * (x_top - x_out))) < 0.05 / resolution
        if inputs.get("state", "discharge") == "discharge":
            fluxes = [checks.section_flux(result, x_out + f * (x_top - x_out)) for f in (0.8, 0.5, 0.2)]
            np.testing.assert_allclose(fluxes, fluxes[0], rtol=0.02)


def test_without_the_refined_seed_the_weak_lines_fail(monkeypatch):
    """The same case with the refinement disabled fails in a line region: what makes it solve is
    the finer seed, not some other change."""
    from granflow.errors import NumericalError
    from granflow.silo import vertices

    monkeypatch.setattr(vertices, "MAX_SEED_INTERVALS", 12)
    with pytest.raises(NumericalError, match="region"):
        granflow.solve_hopper(resolution=12, **REFINED[1])


def test_a_region_that_does_not_reach_the_outlet_beside_its_line_end_is_its_own_failure():
    """A line that meets the outlet goes on below it, so that the net of the region below it
    covers the outlet up to the line.  Where a weak line cannot go on (theta_w = 19.86, phi =
    44.58, phi_w = 16.14, 1000 Pa at resolution 24: the nodes next to its end lie within 1e-4 of a
    cell of it), a sliver of the outlet beside its end lay outside the net, and the run failed
    where the outlet's force was integrated.  The region now fails at once
    (``granflow.silo.diagnosis._check_outlet_reached``), and is marched again on a finer seed;
    that run solves (11.5 M nodes, about a minute: measured, not run here).  The check, on the
    last region of the default hopper: silent on its net, an error on the net without its rows
    below the outlet's level."""
    from granflow.errors import ConvergenceError
    from granflow.net import Net
    from granflow.problem import HopperProblem
    from granflow.silo import diagnosis
    from granflow.silo.geometry import _Hopper, _law

    problem = HopperProblem.from_inputs(resolution=12)
    result = granflow.solve_hopper(problem)
    net, line = result.solution.regions[-1].net, result.solution.lines[-1].boundary
    assert line.end_on == "outlet" and result.summary["discontinuities"][-1]["start_on"] == "wall"
    hopper = _Hopper(problem, _law(problem))
    wall = type("Boundary", (), {"name": "wall"})()
    diagnosis._check_outlet_reached(net, line, wall, hopper, "region 10")
    rows = [m for m in range(net.generations) if net.x[net.row_start[m]:net.row_start[m + 1]].min() < hopper.x_out]
    keep = rows[0] - 2  # the generations above the outlet's level
    cut = Net.from_rows(net.rows[:keep], net.orientation, name=net.name)
    with pytest.raises(ConvergenceError, match="cannot be continued past the outlet") as info:
        diagnosis._check_outlet_reached(cut, line, wall, hopper, "region 10")
    assert info.value.where == "region 10" and info.value.point is not None


# The weakest reflected lines of very steep, high-friction discharge (issue 12): at theta_w = 10.5,
# phi = 44.05, phi_w = 13.89, 1000 Pa the lines weaken by about a tenth at each reflection, and the
# one from the wall vertex of region 20 (0.18 deg, margin 0.088 deg) failed at every resolution:
# its nodes lie where the region's characteristics from the seed reach it, spaced like the
# distance from the vertex over the seed's intervals, and the characteristics above it bend by
# 2 rad/m, so a step of 2 mm (384 intervals) turned it by 3.3 times its margin and its Newton
# solve failed 0.15 m from the vertex; 768 intervals folded at the vertex (round-off of a seed
# at 1e-8 of the width).  The line is replaced by the characteristic from the vertex, with the
# velocity jump carried along it and reflected at the axis (granflow.silo.regions.WEAK_LINE_DEG).
STEEP_WEAK = dict(theta_w=10.5, phi=44.05, phi_w=13.89, surcharge=1000.0)


def _flux_loss(result, x_above, x_below):
    return checks.section_flux(result, x_below) / checks.section_flux(result, x_above) - 1.0


@pytest.mark.slow
def test_an_unresolved_weak_wall_line_is_its_characteristic():
    """The case solves at 12 and 24 (about 37 s for both): the last line is the characteristic from
    region 20's wall vertex, the wall is at its friction down to the outlet, the tractions are
    continuous across every line (the weak one to the order of its jump squared), the vertical
    balance is small and falls with the resolution, and the mass flux through the weak region
    agrees with the flux above it to an error that halves with the resolution (the velocity jump
    reflected at the axis is taken in one cell of the net: 0.63, 0.34, 0.17 % at 12, 24 and 48)."""
    balance, loss = {}, {}
    for resolution in (12, 24):
        result = granflow.solve_hopper(resolution=resolution, **STEEP_WEAK)
        assert result.summary["status"] == 0
        lines = result.summary["discontinuities"]
        weak = lines[-1]
        assert len(lines) == 19 and weak["start_on"] == "wall"
        assert weak["weak_jump_deg"] == pytest.approx(0.177, abs=0.003)
        assert result.solution.regions[-1].structure == "weak"
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(STEEP_WEAK["phi_w"])),
                                   rtol=1e-9)
        delta = math.radians(weak["weak_jump_deg"])
        for d in lines:
            assert max(checks.traction_jumps(result, d["k"])) < (10.0 * delta ** 2 if d is weak else 1e-9), d["k"]
        x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
        assert result.wall["x"].min() == pytest.approx(x_out, rel=1e-12)
        balance[resolution] = max(abs(checks.vertical_balance(result, x_out + f * (x_top - x_out)))
                                  for f in (0.8, 0.5, 0.2, 0.05))
        # above the weak line (region 19) and below its reflection at the axis (x = 1.136 m)
        loss[resolution] = abs(_flux_loss(result, 1.2, 0.9))
        fluxes = [checks.section_flux(result, x_out + f * (x_top - x_out)) for f in (0.8, 0.5, 0.2)]
        np.testing.assert_allclose(fluxes, fluxes[0], rtol=2e-3)
    assert balance[24] < balance[12] < 1e-4
    assert loss[24] < 0.6 * loss[12] < 0.005


def test_without_the_replacement_the_weak_wall_line_fails(monkeypatch):
    """With no line replaced the same case fails in region 20 (the stress stage alone, at 12): what
    makes it solve is the characteristic, not some other change."""
    from granflow.errors import NumericalError
    from granflow.problem import HopperProblem
    from granflow.silo import regions

    monkeypatch.setattr(regions, "WEAK_LINE_DEG", 0.0)
    with pytest.raises(NumericalError, match="region 20"):
        regions._solve_flat_top(HopperProblem.from_inputs(resolution=12, **STEEP_WEAK))


def test_the_weak_jump_is_spread_over_its_first_step():
    """The characteristic's first point lies at least the spread from the vertex, the others at
    the region's step beyond it, the last one kept (granflow.silo.vertices._resample_edge)."""
    from granflow.silo.vertices import _resample_edge

    edge = [(0.0, -s, 1.0 + s, 0.1 * s) for s in np.linspace(0.1, 1.0, 10)]
    x, y, p, psi = _resample_edge((0.0, 0.0), (1.0, 0.0), edge, 0.05, first=0.2)
    steps = np.diff(np.concatenate([[0.0], -y]))
    assert steps[0] == pytest.approx(0.2) and y[-1] == pytest.approx(-1.0)
    np.testing.assert_allclose(steps[1:], 0.05)
    np.testing.assert_allclose(p, 1.0 - y)  # linear along the edge
    x2, y2, _, _ = _resample_edge((0.0, 0.0), (1.0, 0.0), edge, 0.05)
    np.testing.assert_allclose(np.diff(np.concatenate([[0.0], -y2])), 0.05)
