"""Errors and robustness: atomic results folders, fully rough walls, one-line failures, and a
property-based test over the valid inputs."""

import collections
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

import granflow
from granflow import checks, limits
from granflow.cli import main
from granflow.errors import CharacteristicCurveError, GranflowError, NoSolutionError, NumericalError
from granflow.problem import DEFAULT_INLET_VELOCITY

FAST = dict(top="radial", resolution=6)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def fast_result():
    return granflow.solve_hopper(**FAST)


def _listing(folder):
    return sorted((p.relative_to(folder).as_posix(), p.read_bytes()) for p in folder.rglob("*") if p.is_file())


# --------------------------------------------------------------------------------------------
# atomic results folders


@pytest.mark.parametrize("where", ["granflow.results._write_csv", "granflow.plotting.save_figures"])
def test_a_save_that_fails_midway_leaves_the_old_folder_intact(where, tmp_path, fast_result, monkeypatch):
    target = tmp_path / "run"
    fast_result.save(target, figures=False)
    before = _listing(target)

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(where, fail)
    with pytest.raises(OSError):
        fast_result.save(target, figures=True)
    assert _listing(target) == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no staging folder left behind
    with pytest.raises(OSError):
        fast_result.save(tmp_path / "new", figures=True)
    assert not (tmp_path / "new").exists()


def test_a_run_killed_while_saving_leaves_nothing_that_looks_complete(tmp_path):
    # the process dies (SIGKILL: no clean-up runs) after field.npz and wall.csv are written
    code = (
        "import os, signal, sys\n"
        "import granflow, granflow.plotting as plotting\n"
        "plotting.save_figures = lambda *args, **kwargs: os.kill(os.getpid(), signal.SIGKILL)\n"
        "granflow.solve_hopper(top='radial', resolution=6).save(sys.argv[1])\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run")], capture_output=True, text=True)
    assert out.returncode < 0, out.stderr
    assert not (tmp_path / "run").exists()
    leftovers = list(tmp_path.iterdir())
    assert all(p.name.startswith(".run.") for p in leftovers)  # a hidden staging folder at most
    assert not any((p / "summary.json").exists() for p in leftovers)


def test_rerunning_into_a_results_folder_replaces_it_whole(tmp_path, fast_result):
    target = tmp_path / "run"
    fast_result.save(target, figures=True)
    (target / "stale.txt").write_text("from an older run")
    fast_result.save(target, figures=False)
    names = sorted(p.name for p in target.iterdir())
    assert "stale.txt" not in names and "mesh.png" not in names
    assert {"field.npz", "summary.json", "wall.csv", "field.vtu", "report.html"} <= set(names)
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


@pytest.mark.parametrize("command", ["hopper", "sweep"])
def test_unwritable_output_folder_fails_before_solving(command, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for out, expected in ((blocker, "exists and is not a folder"), (blocker / "sub", "is not a folder")):
        assert main([command, "--top", "radial", "--resolution", "6", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and err.startswith("granflow: error: out: ") and expected in err


# --------------------------------------------------------------------------------------------
# one-line failures


def test_an_unexpected_exception_is_one_line_with_status_1(tmp_path, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise IndexError("list index out of range")

    monkeypatch.setattr("granflow.sweep.solve_and_save", broken)
    assert main(["hopper", "--out", str(tmp_path / "x")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granflow: internal error (a bug, please report it")
    assert "IndexError: list index out of range (in cli.py line" in err[0]  # the innermost granflow frame
    monkeypatch.setenv("GRANFLOW_DEBUG", "1")
    with pytest.raises(IndexError):
        main(["hopper", "--out", str(tmp_path / "x")])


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
    # (with a free surface it solves too: tests/test_rough_free_surface.py)


def test_the_fully_rough_free_surface_corner_is_traced_in_its_corner_field():
    # the marched net folded in the corner field's square-root layer next to the wall; the
    # corner region is now traced in the exact field (tests/test_rough_free_surface.py), down
    # to phi_w = phi
    result = granflow.solve_hopper(phi_w=30.0, resolution=8)
    assert result.solution["regions"][1].get("traced_in_corner_field")
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(30.0)), rtol=1e-9)
    # the filling state's wall is far from a characteristic: its free-surface corner is marched
    assert granflow.solve_hopper(state="filling", resolution=12).summary["discontinuities"]


def test_fully_rough_radial_top_stops_where_its_arc_is_characteristic():
    """The one fully rough wedge that does not solve (it was a strict xfail named
    ``test_fully_rough_wall_solves``): the radial top's arc carries Cauchy data only while no
    characteristic runs along it, at phi = 30 for phi_w below about 19 deg (docs/model.md, radial top),
    so a fully rough wall stops there, as every wall above 19 deg does, with the documented
    ``CharacteristicCurveError`` on the top arc next to the wall.  (The fully rough cone's
    failures are asserted in tests/test_hopper_conical.py.)"""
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
    assert "top_corner_fan" in above.solution["regions"][0]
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
        fan = result.solution["regions"][0]["top_corner_fan"]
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
    net = rough.solution["regions"][0]["net"]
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


# --------------------------------------------------------------------------------------------
# the free-surface corner of a fully rough wall: no self-similar field regular at the wall


def _rough_corner(theta_w=23.0, phi=30.0):
    return granflow.exact.rough_wall_corner_family(math.radians(theta_w), math.radians(phi))


def test_fully_rough_wall_is_a_degenerate_node_of_the_corner_ode():
    """The wall state (delta = eps - pi, s = cos(theta_w + phi)/cos(phi)) is a critical point of the
    corner ODE written as (theta, s, delta)' = (D, N_s, N_delta), on the curve of critical points
    s = -cos(theta + phi)/cos(phi) (the centred fan of alpha rays); its Jacobian has the eigenvalue
    0 along that curve and the double eigenvalue 4 sin(phi) s_wall cos(phi) with one eigenvector
    (a Jordan block: a degenerate node)."""
    phi, theta_w = math.radians(30.0), math.radians(23.0)
    family = _rough_corner()
    # the regular wall value is the alpha relation along the wall (the Goursat wall's dp/ds)
    assert family.s_wall == pytest.approx(math.cos(theta_w + phi) / math.cos(phi), rel=1e-14)
    assert family.rate == pytest.approx(4 * math.sin(phi) * math.cos(theta_w + phi), rel=1e-14)
    vector = granflow.exact._corner_field_vector
    for fan in np.radians([0.0, 10.0, 30.0]):  # the curve of critical points: the centred fan
        theta = math.pi + theta_w + fan
        point = np.array([theta, -math.cos(theta + phi) / math.cos(phi), family.delta_wall])
        assert np.max(np.abs(vector(point, math.sin(phi)))) < 1e-15
    jac, rate = family.jacobian, family.rate
    eigenvalues = np.sort(np.linalg.eigvals(jac).real)
    np.testing.assert_allclose(eigenvalues, [0.0, rate, rate], atol=1e-4)  # split ~sqrt(FD error)
    singular = np.linalg.svd(jac - rate * np.eye(3), compute_uv=False)
    assert singular[-1] < 1e-8 < 0.5 < singular[-2]  # rank 2: one eigenvector only
    a = jac - rate * np.eye(3)
    assert np.max(np.abs(a @ family.e1)) < 1e-8 and np.max(np.abs(a @ family.e2 - family.e1)) < 1e-8
    assert family.e1[0] + family.e1[2] == 0.0  # along e1 psi = theta + delta stays psi_w


def test_fields_regular_at_a_fully_rough_wall_solve_the_corner_ode_and_turn_psi_up():
    """Each member of the one-parameter family leaving the wall solves the corner ODE in theta
    (checked against an independent integration in theta from a point of the member), starts at
    the wall state, and has psi > psi_w next to the wall, (psi - psi_w)/xi -> 0 like 1/ln(1/xi)."""
    from scipy.integrate import solve_ivp

    family = _rough_corner()
    sin_phi = math.sin(family.phi)
    psi_w = family.theta_wall + family.delta_wall
    for log_b in (-2.0, 1.0, 4.0):
        theta, s, psi = family.profile(log_b)
        xi = theta - family.theta_wall
        assert xi[0] < 1e-6 and abs(s[0] - family.s_wall) < 1e-6 and abs(psi[0] - psi_w) < 1e-6
        assert np.all(np.diff(theta) > 0.0)
        assert np.all(psi[1:] > psi_w)  # every member turns psi up, away from the top state
        # (psi - psi_w)/xi shrinks toward the wall: the ratio at xi/100 is below that at xi
        near = xi < 0.1 * xi[-1]
        ratio = (psi - psi_w)[near] / xi[near]
        assert ratio[0] < ratio[-1]
        # independent check of the ODE: integrate in theta from a point at a tenth of the span
        k = int(np.argmax(xi > 0.1 * xi[-1]))
        m = int(np.argmax(xi > 0.8 * xi[-1]))
        ref = solve_ivp(granflow.exact._corner_rhs, (theta[k], theta[m]), [s[k], psi[k] - theta[k]],
                        method="DOP853", rtol=1e-11, atol=1e-14, args=(sin_phi,))
        assert abs(ref.y[0, -1] - s[m]) < 1e-7 and abs(ref.y[1, -1] + theta[m] - psi[m]) < 1e-7


def test_no_corner_field_regular_at_a_fully_rough_wall_meets_the_top_state():
    """Why the free-surface fully rough case cannot be started from a regular corner field: no
    member meets both jump conditions with the top Rankine state.  At theta_w = 23 deg the shear
    jump keeps one sign along every member (|shear| >= 0.062 measured); at theta_w = 10 deg it
    has roots, but the normal jump there is 0.78 to 1.02 (of the top state's s), never zero.  The
    surcharged rough hopper shows the other sign: there psi falls below psi_w next to the wall."""
    family = _rough_corner()
    for log_b in granflow.exact.ROUGH_CORNER_LOG_B:
        theta, s, psi = family.profile(log_b)
        _, shear = family.jump_residuals(theta, s, psi)
        assert np.all(shear > 0.05), log_b
    lines = granflow.exact.rough_wall_corner_lines(math.radians(10.0), math.radians(30.0))
    normals = [normal for _, roots in lines for _, normal in roots]
    assert len(normals) > 10 and min(normals) > 0.5


def test_free_surface_corner_at_a_fully_rough_wall_is_an_envelope():
    """The corner field that does meet the top state: s_wall 0.26 % below the regular value, the
    wall ray a fold of the corner ODE (psi - psi_w = -0.048 sqrt(xi): a square-root layer, the
    alpha lines arriving tangentially, the wall their envelope, as on Jenike's rough wall), the
    straight line 54.84 deg off the wall (the surcharged solution's first line turns toward it:
    61.5, 59.1, 57.3 deg at 0.1, 0.2, 0.4 m for 300 Pa).  Checked: both jump conditions at the
    line, the ODE against an independent integration, the layer's law."""
    from scipy.integrate import solve_ivp

    from granflow.physics import wall_psi

    theta_w, phi = math.radians(23.0), math.radians(30.0)
    psi_w = float(wall_psi(theta_w + math.pi / 2, phi, math.radians(35.0), "passive"))
    corner = granflow.exact.free_surface_corner(theta_w, phi, psi_w, "passive", math.radians(253.0))
    regular = math.cos(theta_w + phi) / math.cos(phi)
    assert corner.s_wall / regular - 1.0 == pytest.approx(-0.002636, abs=2e-5)
    assert math.degrees(corner.theta_line - corner.theta_wall) == pytest.approx(54.84, abs=0.01)
    family = _rough_corner()
    s, psi = corner.s_psi(corner.theta_line)
    normal, shear = family.jump_residuals(corner.theta_line, s, psi)
    assert abs(normal) < 1e-9 and abs(shear) < 1e-9
    xi = np.array([1e-8, 1e-6, 1e-4])
    s, psi = corner.s_psi(corner.theta_wall + xi)
    layer = (psi - psi_w) / np.sqrt(xi)
    assert np.all(layer < 0.0) and abs(layer[1] / layer[0] - 1.0) < 0.01
    theta = np.linspace(corner.theta_wall + 0.1, corner.theta_line, 5)
    s, psi = corner.s_psi(theta)
    ref = solve_ivp(granflow.exact._corner_rhs, (theta[0], theta[-1]), [s[0], psi[0] - theta[0]], method="DOP853",
                    rtol=1e-12, atol=1e-14, args=(math.sin(phi),), t_eval=theta)
    np.testing.assert_allclose(ref.y[0], s, rtol=1e-8)
    np.testing.assert_allclose(ref.y[1] + theta, psi, atol=1e-8)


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


@pytest.mark.slow
def test_ordinary_free_surface_corners_tend_to_the_rough_envelope_corner():
    """The limit phi_w -> phi from below with a free surface: the ordinary corner field (shot from the
    wall) has a root up to phi_w = 29.99 deg (phi = 30; the log scan of s_wall alone missed it from
    28 deg, where the window of wall values with a shear root narrows toward the rough wall's
    value), and it tends to the fully rough wall's envelope corner field: measured, the line's
    angle off the rough one's -3.00, -0.97, -0.27 deg and s_wall 3.3 %, 0.68 %, -0.004 % off at
    phi_w = 29, 29.9, 29.99 deg.  (Closer still, at 29.999 deg, the shooting from the wall, across
    a layer of angular width ~ phi - phi_w, loses accuracy: -0.11 %.)  Each of these roots takes
    1-4 s to shoot (the first scan misses it); runs keep them on disk (exact._RootCache)."""
    from granflow import exact
    from granflow.physics import vertex_jump, wall_psi

    theta_w, phi = math.radians(23.0), math.radians(30.0)

    def corner(phi_w):
        psi_w = float(wall_psi(theta_w + math.pi / 2, phi, math.radians(phi_w), "passive"))
        _, _, d = vertex_jump(0.0, psi_w, phi, lambda d: (math.cos(theta_w) * d[1] - math.sin(theta_w) * d[0] < 0)
                              and d[0] < 0, (-1.0, -1.0))
        return exact.free_surface_corner(theta_w, phi, psi_w, "passive", math.atan2(d[1], d[0]))

    rough = corner(30.0)
    fields = [corner(phi_w) for phi_w in (29.0, 29.9, 29.99)]
    angle_gaps = [abs(f.theta_line - rough.theta_line) for f in fields]
    s_gaps = [abs(f.s_wall / rough.s_wall - 1.0) for f in fields]
    assert all(b < a for a, b in zip(angle_gaps, angle_gaps[1:])), angle_gaps
    assert angle_gaps[-1] < math.radians(0.3) and angle_gaps[-1] < angle_gaps[-2] / 2.5
    assert all(b < a for a, b in zip(s_gaps, s_gaps[1:])) and s_gaps[-1] < 1e-3, s_gaps


# --------------------------------------------------------------------------------------------
# every valid input: a checked result or a documented error


def _fraction(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


VALID_INPUTS = st.fixed_dictionaries({
    "top": st.sampled_from(["flat", "radial"]),
    "theta_w": _fraction(5.0, 50.0),
    "phi": _fraction(15.0, 50.0),
    "phi_w_over_phi": _fraction(0.0, 1.3),  # about a quarter of the draws are fully rough walls
    "top_width": _fraction(0.5, 5.0),
    "outlet_over_top": _fraction(0.05, 0.5),
    "density": st.one_of(st.just(0.0), _fraction(500.0, 3000.0)),
    "surcharge": st.one_of(st.just(0.0), _fraction(100.0, 10_000.0)),
    "state": st.sampled_from(["discharge", "filling"]),
    "inlet_velocity": _fraction(0.01, 2.0),
    "resolution": st.integers(6, 10),
})
#: Inputs drawn inside the solvable domain of docs/solvable_domain.md (:func:`granflow.limits.documented_domain`):
#: the wedge's flat top, its angles, every wall friction and surcharge, both states.
DOMAIN_INPUTS = st.fixed_dictionaries({
    **VALID_INPUTS.wrapped_strategy.mapping,
    "top": st.just("flat"),
    "theta_w": _fraction(*limits.DOMAIN_THETA_W),
    "phi": _fraction(*limits.DOMAIN_PHI),
    "density": _fraction(500.0, 3000.0),
    "surcharge": st.one_of(st.just(0.0), _fraction(100.0, 10_000.0)),
    "resolution": st.just(limits.DOMAIN_MIN_RESOLUTION),
})


def _inputs(draw):
    """Valid inputs: the radial top is for the discharge state only, carries no surcharge and
    needs weight; a weightless material needs a surcharge; the filling state takes the default
    inlet velocity (anything else is a ParameterError by design)."""
    inputs = dict(draw)
    inputs["phi_w"] = inputs.pop("phi_w_over_phi") * inputs["phi"]
    inputs["outlet_width"] = inputs.pop("outlet_over_top") * inputs["top_width"]
    if inputs["top"] == "radial":
        inputs.update(state="discharge", surcharge=0.0, density=inputs["density"] or 1500.0)
    if inputs["density"] == 0.0 and inputs["surcharge"] == 0.0:
        inputs["surcharge"] = 1000.0
    if inputs["state"] == "filling":
        inputs["inlet_velocity"] = DEFAULT_INLET_VELOCITY
    return inputs


#: CPU seconds one example may take.  With the compiled core the slowest drawn example takes
#: under 1 s; before it, 8 s (theta_w = 5, a weightless run under a surcharge: 46 regions,
#: 31 000 nodes at resolution 6).  A fully rough free surface at resolution 12 traces its corner
#: region on a seed 8 times finer (1.5-5 s).  A weak-line case that fails after refining its
#: regions' seeds to the cap of 768 intervals (hopper: granflow.silo.vertices._refine_after) takes
#: 16-24 CPU s (phi = 45, theta_w = 14.78: region 20 folds at every refinement); 20 s before them.
CPU_SECONDS_PER_EXAMPLE = 45.0
#: Share of the examples inside the documented domain that must solve (and at least 5), so that
#: the test cannot pass with a solver that fails everywhere (or stops at a limit everywhere);
#: hypothesis favours the domain's edges, where the named limits lie (8 of 22 examples inside
#: stopped at one in a whole-suite run; the draws inside varied from 14 to 22 between runs, and
#: the known failures among them from 0 to 3).
MIN_INSIDE_SHARE = 0.3


@pytest.fixture(scope="module")
def compiled():
    """Solve once before any example is timed: the first solve of a process may compile the
    kernels (tens of seconds without numba's on-disk cache)."""
    granflow.solve_hopper(**FAST)
    granflow.solve_hopper(surcharge=1000.0, resolution=12)


def _check_solved(result, inputs):
    """A complete, finite, checked result: traction continuous on every line, wall friction on
    every loaded wall row."""
    for name, values in {**result.field, **result.wall}.items():
        if np.asarray(values).dtype.kind == "f":
            assert np.all(np.isfinite(values)), name
    json.dumps(result.summary, allow_nan=False)
    assert result.status == 0 and result.summary["nodes"] == result.field["x"].size > 0
    assert np.all(result.field["p"] >= 0.0) and np.all(result.wall["sigma_n"] >= 0.0)
    lines = result.summary["discontinuities"]
    assert all(f"disc{k}_x" in result.field for k in range(1, len(lines) + 1))
    for k in range(1, len(lines) + 1):
        normal, shear = checks.traction_jumps(result, k)
        assert normal < 1e-8 and shear < 1e-8, (k, normal, shear)
    phi_w = min(inputs["phi_w"], inputs["phi"])
    if result.solution["regions"][0].get("top_state_to_wall"):
        # the wall in the top region's domain of determinacy: its friction is mobilised up to tan(phi_w)
        friction = checks.wall_friction_ratio(result)
        assert np.all((friction >= 0.0) & (friction <= math.tan(math.radians(phi_w)) * (1.0 + 1e-9)))
        return
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(phi_w)), rtol=1e-9,
                               atol=1e-15)  # a smooth wall (phi_w = 0) carries round-off shear


def test_every_valid_input_gives_a_checked_result_or_a_documented_error(compiled):
    """Inside the documented domain (:func:`granflow.limits.documented_domain`) a run must solve
    and pass its checks, or stop at a named physical limit (an error whose ``limit`` is set), or
    be one of the known solver failures of docs/solvable_domain.md (one-line errors, counted);
    outside it, it solves or stops with a documented one-line error.  At least ``MIN_INSIDE_SHARE`` of the examples
    inside solve, so a solver that fails everywhere fails this test."""
    inside = []

    # derandomize: the same examples on every machine; no shrinking (a shrink of slow examples
    # takes minutes, and the unshrunk failing example is reproducible as it is).  The time bound
    # is on the CPU time of the example, not hypothesis' wall-clock deadline: on a machine shared
    # by several test runs the wall time of the same example varied from 7 to 88 s.
    @settings(max_examples=40, deadline=None, derandomize=True, database=None,
              phases=[Phase.explicit, Phase.generate], suppress_health_check=[HealthCheck.too_slow])
    @given(st.one_of(DOMAIN_INPUTS, DOMAIN_INPUTS, VALID_INPUTS))
    def check(draw):
        inputs = _inputs(draw)
        limit = limits.documented_domain(inputs)
        inside.append(limit)
        start = time.process_time()
        try:
            result = granflow.solve_hopper(**inputs)
        except GranflowError as exc:
            assert time.process_time() - start < CPU_SECONDS_PER_EXAMPLE, inputs
            named = getattr(exc, "limit", None)
            if limit is None:
                # a named limit, or a solver failure inside the domain: one of the documented known
                # failures (counted below)
                inside[-1] = "limit inside" if named else f"failed inside: {exc!r} for {inputs}"
            event(f"outside ({limit}): {type(exc).__name__}" if limit else f"named limit {named}")
            # valid input is never rejected, except where no radial field exists
            assert isinstance(exc, (NumericalError, NoSolutionError)), exc
            assert str(exc) and "\n" not in str(exc)
            return
        assert time.process_time() - start < CPU_SECONDS_PER_EXAMPLE, inputs
        event("solved inside" if limit is None else "solved outside")
        _check_solved(result, inputs)
        if limit is None:
            inside[-1] = "solved inside"

    check()
    failed = [outcome for outcome in inside if outcome.startswith("failed inside")]
    in_domain = len(failed) + inside.count("solved inside") + inside.count("limit inside")
    assert inside.count("solved inside") >= max(5, MIN_INSIDE_SHARE * in_domain), collections.Counter(inside)
    # The known solver failures of docs/solvable_domain.md inside the domain (0.8 % of the random
    # sample's runs, 7.5 % before the refined seeds) are counted, not failures: hypothesis draws
    # the domain's edges (theta_w = 10 and 40, phi_w = 0, narrow outlets), where they cluster
    # (with the graded seeds alone their count varied from 1 to 6 of 22 between runs of the
    # whole suite; 0 to 3 now).  The random sample of docs/solvable_domain.md measures them; every one
    # is still a one-line NumericalError (asserted above).
    print(f"{len(failed)} known solver failure(s) among {in_domain} draws inside the domain")


def test_a_single_file_is_written_whole_or_not_at_all(tmp_path):
    from granflow._files import atomic_file

    target = tmp_path / "table.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_file(target) as fh:
            fh.write("half of the new")
            raise RuntimeError("killed midway")
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]
    with atomic_file(target) as fh:
        fh.write("new\n")
    assert target.read_text() == "new\n" and sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]
    assert (target.stat().st_mode & 0o777) == 0o666 & ~_current_umask()


def _current_umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
