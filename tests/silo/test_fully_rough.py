"""Fully rough walls (phi_w >= phi): the notice, the traced free-surface corner, the radial top's
limit, the filling fan, the wall's own Goursat data, the limit of rough walls."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import granflow
from granflow import checks
from granflow.errors import CharacteristicCurveError

FAST = dict(top="radial", resolution=6)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


# --------------------------------------------------------------------------------------------
# fully rough walls (phi_w >= phi)


def test_fully_rough_wall_gives_a_notice_then_solves(tmp_path):
    out = run("hopper", "--phi-w", "35", "--surcharge", "2000", "--resolution", "8", "--no-figures",
              "--out", str(tmp_path / "x"))
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 0, out.stderr
    assert lines == [("granflow: notice: phi_w = 35 >= phi = 30: the wall is fully rough (phi_w is replaced by "
                      "phi: wall shear = sigma_n tan(phi), the material shears along the wall)")]
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert summary["inputs"]["phi_w"] == 35.0 and summary["discontinuities"]
    # (with a free surface it solves too: tests/silo/test_rough_free_surface.py)


def test_the_fully_rough_free_surface_corner_is_traced_in_its_corner_field():
    # the marched net folded in the corner field's square-root layer next to the wall; the
    # corner region is now traced in the exact field (tests/silo/test_rough_free_surface.py), down
    # to phi_w = phi
    result = granflow.solve_hopper(phi_w=30.0, resolution=8)
    assert result.solution.regions[1].traced_in_corner_field
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(30.0)), rtol=1e-9)
    # the filling state's wall is far from a characteristic: its free-surface corner is marched
    assert granflow.solve_hopper(state="filling", resolution=12).summary["discontinuities"]


def test_fully_rough_radial_top_stops_where_its_arc_is_characteristic():
    """The one fully rough wedge that does not solve (it was a strict xfail named
    ``test_fully_rough_wall_solves``): the radial top's arc carries Cauchy data only while no
    characteristic runs along it, at phi = 30 for phi_w below about 19 deg (docs/model.md, radial top),
    so a fully rough wall stops there, as every wall above 19 deg does, with the documented
    ``CharacteristicCurveError`` on the top arc next to the wall.  (The fully rough cone's
    failures are asserted in tests/silo/test_hopper_conical.py.)"""
    with pytest.raises(CharacteristicCurveError, match=r"^the data curve is characteristic: the beta characteristic "
                       r"does not leave it \(angle -[0-9.]+ deg\) \(top arc, region 1\)") as info:
        granflow.solve_hopper(resolution=12, phi_w=35.0, top="radial")
    x, y = info.value.point
    assert y > 0.5 * math.tan(math.radians(23.0)) * x  # in the outer half of the arc, toward the wall
    with pytest.raises(CharacteristicCurveError, match="top arc, region 1"):
        granflow.solve_hopper(resolution=12, phi_w=25.0, top="radial")  # not rough, above 19 deg: the same


FILLING = dict(theta_w=23.0, phi=30.0, surcharge=2000.0, state="filling")
#: phi_w where the filling wall state psi_w equals the top state's pi/2 (asin(sin phi_w/sin phi)
#: - phi_w = 2 theta_w): below it a discontinuity leaves the top corner, above it a fan.
FILLING_SWITCH = 28.858015485389952


def _wall_at(result, x):
    wall = result.wall
    order = np.argsort(wall["x"])
    return np.interp(x, wall["x"][order], wall["sigma_n"][order])


def test_filling_top_corner_switches_from_a_jump_to_a_fan():
    """The corner criterion: a discontinuity below the switch, a centred fan above it (the fan's
    rays carry the top state to the wall state; the net below them is marched from the fan as
    Goursat data, and no line starts at the corner).  Across the switch both have vanishing
    strength, and the wall pressure is continuous: 3e-4 between 0.1 deg below and 0.01 deg above,
    5.6e-4 from 0.2 deg below.  Below the switch the corner line reaches the axis with a weak
    jump (0.045 deg from 0.2 below), continued across as the characteristic from the axis vertex
    (granflow.silo.vertices._weak_vertex_region; the gap is then 2.9e-4 from 0.1 deg below, 1.6e-4 from 0.05, at
    12 and 24 alike, where the near-characteristic axis line folded in region 3)."""
    phi = math.radians(30.0)
    sin_omega = math.sin(math.radians(FILLING_SWITCH)) / math.sin(phi)
    assert math.asin(sin_omega) - math.radians(FILLING_SWITCH) == pytest.approx(math.radians(46.0), abs=1e-12)
    below = granflow.solve_hopper(phi_w=FILLING_SWITCH - 0.2, resolution=12, **FILLING)
    above = granflow.solve_hopper(phi_w=FILLING_SWITCH + 0.01, resolution=12, **FILLING)
    lines = below.summary["discontinuities"]
    assert len(lines) == 2 and abs(lines[1]["weak_jump_deg"]) < 0.1 and above.summary["discontinuities"] == []
    assert above.solution.regions[0].structure == "top_corner_fan"
    x = np.linspace(0.6, 2.3, 6)
    np.testing.assert_allclose(_wall_at(above, x), _wall_at(below, x), rtol=7e-4)


@pytest.mark.parametrize("phi_w", [29.0, 29.5, 35.0])
def test_filling_with_a_top_corner_fan_solves(phi_w):
    """Filling from phi_w = 29 deg (fully rough at 35): the top corner's fan, wall friction
    tan(min(phi_w, phi)) at every wall row, no lines (nothing to check for traction continuity),
    and vertical balance above three sections shrinking under refinement (2e-5 at resolution 12,
    1e-5 at 24 for the rough wall)."""
    x_top = 1.0 / math.tan(math.radians(23.0))
    residual = {}
    for resolution in (12, 24):
        result = granflow.solve_hopper(phi_w=phi_w, resolution=resolution, **FILLING)
        assert result.summary["discontinuities"] == []
        fan = result.solution.regions[0].fan
        assert fan["psi_from"] == pytest.approx(0.5 * math.pi) and fan["rays"] >= 2
        friction = checks.wall_friction_ratio(result)
        np.testing.assert_allclose(friction, math.tan(math.radians(min(phi_w, 30.0))), rtol=1e-9)
        residual[resolution] = max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2))
    assert residual[12] < 5e-5 and residual[24] < residual[12], residual


def test_fully_rough_filling_wall_is_the_limit_of_rough_walls_and_an_envelope():
    """phi_w -> phi from below tends to the fully rough filling solution (wall pressure gaps 1.3e-4
    at 29.9 deg, 1e-5 at 29.99).  Unlike the discharge wall (a Goursat alpha line), this wall is
    an envelope of the alpha lines that leave it: the beta lines arrive at it from the fan, each
    wall node is the arriving beta line's, the alpha lines leave tangentially (their distance from
    the wall grows like the square of the distance along it) and the wall pressure does not
    follow the alpha relation along the wall (its slope is 0.77 of it)."""
    x = np.linspace(0.6, 2.3, 6)
    rough = granflow.solve_hopper(phi_w=35.0, resolution=12, **FILLING)
    ref = _wall_at(rough, x)
    gaps = [np.max(np.abs(_wall_at(granflow.solve_hopper(phi_w=30.0 - d, resolution=12, **FILLING), x) / ref - 1))
            for d in (0.1, 0.01)]
    assert gaps[1] < gaps[0] / 5 and gaps[1] < 3e-5, gaps
    net = rough.solution.regions[0].net
    flat = net.flat()
    on_wall = np.flatnonzero(flat["kind"] == 1)
    order = on_wall[np.argsort(-flat["x"][on_wall])]
    s = np.hypot(flat["x"][order] - flat["x"][order[0]], flat["y"][order] - flat["y"][order[0]])
    slope = np.diff(flat["p"][order]) / np.diff(s)
    alpha_relation = 1500 * 9.81 / math.cos(math.radians(30.0)) * math.cos(math.radians(53.0))
    assert np.all(np.abs(slope[5:20] / alpha_relation - 0.767) < 0.01), slope[5:20] / alpha_relation
    tan_w = math.tan(math.radians(23.0))
    k = order[3]
    line = np.flatnonzero(flat["a"] == flat["a"][k])
    line = line[np.argsort(flat["b"][line])]
    line = line[flat["b"][line] >= flat["b"][k]][:5]
    along = np.hypot(flat["x"][line] - flat["x"][k], flat["y"][line] - flat["y"][k])
    inside = flat["x"][line] * tan_w - flat["y"][line]
    assert inside[0] == pytest.approx(0.0, abs=1e-12) and np.all(inside[1:] > 0.0)
    curvature = inside[1:] / along[1:] ** 2
    assert np.all(np.abs(curvature / curvature[0] - 1.0) < 0.3), curvature


ROUGH = dict(theta_w=23.0, phi=30.0, phi_w=35.0, surcharge=2000.0)


@pytest.fixture(scope="module")
def rough_run():
    return granflow.solve_hopper(resolution=12, **ROUGH)


def test_fully_rough_wall_with_a_surcharge_solves(rough_run):
    """phi_w >= phi, discharge under a surcharge: the wall is an alpha line carrying its own data."""
    result = rough_run
    lines = result.summary["discontinuities"]
    assert [line["end_on"] for line in lines] == ["axis", "wall", "axis", "outlet"]
    # the wall traction is the full internal friction at every wall row
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(30.0)), rtol=1e-9)
    # traction continuous across every line node (the jump conditions are solved to 1e-12)
    for k in range(1, len(lines) + 1):
        normal, shear = checks.traction_jumps(result, k)
        assert normal < 1e-10 and shear < 1e-10, (k, normal, shear)
    # global vertical equilibrium above three sections; the residual is the net's discretisation
    # error, second order: 7.3e-4, 1.5e-4, 4.0e-5 at resolutions 12, 24, 48 (section 0.8 x_top)
    x_top = result.summary["x_top"]
    residual = [abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2)]
    assert max(residual) < 1e-3
    # mass conservation: the flux through horizontal sections is the outlet's (docs/verification.md, 3e-3 at
    # resolution 12 for the ordinary default case; 4e-4 here)
    flux = [checks.section_flux(result, f * x_top) for f in (0.9, 0.6, 0.3)]
    np.testing.assert_allclose(flux, result.summary["discharge_rate"], rtol=3e-3)
    finer = granflow.solve_hopper(resolution=24, **ROUGH)
    residual_24 = [abs(checks.vertical_balance(finer, f * x_top)) for f in (0.8, 0.5, 0.2)]
    assert all(a / b > 3.5 for a, b in zip(residual, residual_24)), (residual, residual_24)


def test_fully_rough_wall_carries_its_own_goursat_data(rough_run):
    """Along the wall psi = psi_w is constant, so the alpha relation along the wall alone gives p:
    linear down each wall region from its vertex state, dp/ds = (rho g / cos phi) cos(theta_w + phi),
    and sigma_n = p (1 - sin^2 phi) on the wall plane (the trapezoidal rule is exact for it)."""
    wall = rough_run.wall
    phi, theta_w = math.radians(30.0), math.radians(23.0)
    slope = 1500 * 9.81 / math.cos(phi) * math.cos(theta_w + phi) * (1.0 - math.sin(phi) ** 2)
    above = wall["x"] >= rough_run.summary["x_outlet"]
    for region in (2, 4):
        sel = (wall["region"] == region) & above
        s, sigma_n = wall["s"][sel], wall["sigma_n"][sel]
        assert s.size > 10
        np.testing.assert_allclose(np.diff(sigma_n) / np.diff(s), slope, rtol=1e-9)


def _region_2_wall(result, x):
    wall = result.wall
    sel = wall["region"] == 2
    order = np.argsort(wall["x"][sel])
    return np.interp(x, wall["x"][sel][order], wall["sigma_n"][sel][order])


def test_fully_rough_wall_is_the_limit_of_rough_walls(rough_run):
    """phi_w -> phi from below (ordinary walls, alpha lines arriving at a grazing angle) tends to the
    fully rough solution: the differences shrink like sqrt(phi - phi_w), halving when phi - phi_w
    falls by 4 (so the wall pressure's limit is the Goursat wall's, not an arriving characteristic's)."""
    x = np.array([0.7, 1.2, 1.8, 2.2])  # in region 2 for all three
    rough = _region_2_wall(rough_run, x)
    end = rough_run.summary["discontinuities"][0]["end"][0]
    gaps, end_gaps = [], []
    for below in (0.2, 0.05):
        near = granflow.solve_hopper(resolution=12, **{**ROUGH, "phi_w": 30.0 - below})
        gaps.append(np.abs(_region_2_wall(near, x) - rough) / rough)
        end_gaps.append(abs(near.summary["discontinuities"][0]["end"][0] - end))
    assert np.all(gaps[1] < gaps[0]) and np.all(gaps[0] / gaps[1] > 1.6), gaps
    assert np.max(gaps[1]) < 0.06
    assert end_gaps[0] / end_gaps[1] > 1.6, end_gaps


def test_fully_rough_steep_hopper_where_alpha_lines_reach_the_wall():
    """theta_w = 10 deg: ten lines.  Each wall region's net runs down the wall ahead of its line,
    and below the next line (where the next regions replace it) the alpha lines of region 2 reach
    the wall: there the wall is their envelope and takes the arriving alpha line's node (a
    Goursat node would put the next node behind the wall: the net folded at x = 2.47 m).  Above
    W2 the wall is Goursat all along."""
    result = granflow.solve_hopper(theta_w=10.0, phi_w=35.0, surcharge=2000.0, resolution=12)
    lines = result.summary["discontinuities"]
    assert len(lines) == 10 and lines[-1]["end_on"] == "outlet"
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(30.0)), rtol=1e-9)
    for k in range(1, len(lines) + 1):
        assert max(checks.traction_jumps(result, k)) < 1e-10
    wall = result.wall
    sel = wall["region"] == 2
    slope = 1500 * 9.81 / math.cos(math.radians(30.0)) * math.cos(math.radians(40.0)) * 0.75
    np.testing.assert_allclose(np.diff(wall["sigma_n"][sel]) / np.diff(wall["s"][sel]), slope, rtol=1e-9)
    x_top = result.summary["x_top"]
    assert max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2)) < 1e-3


def test_weightless_fully_rough_hopper_is_the_closed_form_zigzag():
    result = granflow.solve_hopper(density=0.0, surcharge=1000.0, resolution=8, phi_w=35.0)
    ref = granflow.exact.weightless_hopper(math.radians(23.0), math.radians(30.0), math.radians(35.0), 1000.0, 2.0,
                                           0.2, "passive")
    lines = result.summary["discontinuities"]
    assert [line["end_on"] for line in lines] == [line["end_on"] for line in ref["lines"]]
    for line, expected in zip(lines, ref["lines"]):
        np.testing.assert_allclose(line["end"], expected["end"], rtol=0, atol=1e-9 * 2.0)
    for region, expected in enumerate(ref["regions"], start=1):
        sel = result.field["region"] == region
        assert sel.any()
        np.testing.assert_allclose(result.field["p"][sel], expected["p"], rtol=1e-9)


def test_surcharged_rough_wall_region_turns_psi_down_from_the_wall(rough_run):
    """Region 2 of the surcharged rough hopper, 0.2-0.8 m from the corner (the surcharge's length
    q0/(rho g) is 0.14 m), 2-20 deg off the wall: psi is below psi_w (80-81 deg against 83), the
    opposite turn to every regular corner field."""
    field, x_top = rough_run.field, rough_run.summary["x_top"]
    psi_w = math.radians(rough_run.summary["wall_psi_deg"])
    sel = field["region"] == 2
    dx, dy = field["x"][sel] - x_top, field["y"][sel] - 1.0
    r = np.hypot(dx, dy)
    xi = np.mod(np.arctan2(dy, dx), 2 * math.pi) - (math.pi + math.radians(23.0))
    near = (r > 0.2) & (r < 0.8) & (xi > math.radians(2.0)) & (xi < math.radians(20.0))
    assert np.count_nonzero(near) > 5
    assert np.all(field["psi"][sel][near] < psi_w - math.radians(0.5))
