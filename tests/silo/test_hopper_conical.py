"""Conical hoppers (issue 7): the axisymmetric net against the conical radial stress and velocity
fields, the flat top with a discontinuity, forces and fluxes over the full circumference, and the
default flat-top cone, whose first line cannot reach the axis."""

import json
import math

import numpy as np
import pytest

import granflow
from granflow import checks, exact, physics
from granflow.cli import main
from granflow.errors import CrossingCharacteristicsError, NumericalError, ParameterError
from granflow.verify import radial_hopper_errors

# A cone whose first line reaches the outlet before it nears the axis (top diameter 2 m,
# outlet 1.8 m): a complete flat-top run with a discontinuity (docs/conical.md).
WIDE_OUTLET = dict(geometry="conical", outlet_width=1.8)


@pytest.fixture(scope="module")
def radial_run():
    return radial_hopper_errors(24, 20.0, 30.0, 11.5, geometry="conical")


def _order(resolutions, errors):
    return -np.polyfit(np.log(resolutions), np.log(errors), 1)[0]


@pytest.mark.parametrize("angles", [(20.0, 30.0, 11.5), (13.0, 35.0, 5.0)])
def test_conical_radial_top_reproduces_the_radial_field_at_second_order(angles):
    resolutions = [12, 16, 24, 32]
    errors = np.array([radial_hopper_errors(n, *angles, geometry="conical")[2:] for n in resolutions])
    # measured (relative p, absolute psi; compiled core, the arc's points graded): orders 1.91 and
    # 2.01 at (20, 30, 11.5), 1.81 and 1.97 at (13, 35, 5) (the largest errors lie on the axis; with
    # uniform points the errors were larger at every resolution: 6.0e-4 ... 7.9e-5 for p at
    # (13, 35, 5) over 8-24, against 4.9e-4 ... 6.9e-5 graded, whose fit over 8-24, still
    # pre-asymptotic at 8, gave 1.79)
    for column in errors.T:
        assert _order(resolutions, column) >= 1.8, (angles, column)
    assert np.all(errors[-1] < 1e-3)


def test_conical_run_says_what_it_is_and_computes_its_velocity(radial_run):
    result = radial_run[0]
    assert result.inputs["geometry"] == "conical"
    assert "conical" in result.message
    assert "velocity" not in result.summary  # only the filling state says why no velocity exists
    assert np.all(np.isfinite(result.field["u"])) and np.all(np.isfinite(result.field["v"]))
    assert "u_t" in result.wall
    assert result.summary["discharge_rate"] > 0.0 and result.summary["negative_work_fraction"] == 0.0
    assert result.summary["radial_field"]["s_axis"] == pytest.approx(radial_run[1].s_axis)


def _radial_velocity_errors(n, theta_w, phi, phi_w):
    """Max and median of |U - U_exact| / |U_exact| over the nodes of a conical radial-top run."""
    result = granflow.solve_hopper(geometry="conical", top="radial", theta_w=theta_w, phi=phi, phi_w=phi_w,
                                   resolution=n)
    field = exact.radial_field(math.radians(theta_w), math.radians(phi), math.radians(phi_w), geometry="conical")
    f, radius = result.field, result.summary["radial_field"]["arc_radius"]
    # u_r = -V F(theta)/F(0) on the arc r = R and u_r ~ F/r^2: scale V R^2
    u_ex, v_ex = field.velocity_at(f["x"], f["y"], scale=result.inputs["inlet_velocity"] * radius ** 2)
    error = np.hypot(f["u"] - u_ex, f["v"] - v_ex) / np.hypot(u_ex, v_ex)
    return result, float(np.max(error)), float(np.median(error))


@pytest.mark.parametrize("angles", [(20.0, 30.0, 11.5), (13.0, 35.0, 5.0)])
def test_conical_radial_top_velocity_is_the_conical_radial_velocity(angles):
    """The axisymmetric velocity march (hoop strain rate v/y) reproduces u_r = -V R^2 F(theta)/r^2."""
    resolutions = [16, 32, 64]
    errors = np.array([_radial_velocity_errors(n, *angles)[1:] for n in resolutions])
    # The largest errors (on the axis) sit where the spacing of the net's axis nodes jumps about 5
    # times (a local first-order error of the chord-midpoint hoop rate; the wedge's march, without
    # it, is second order everywhere): docs/axisymmetric.md, section 8.  At 8 they are still
    # pre-asymptotic (with the graded arc the fit over 8/16/32 gave 0.90 at (20, 30, 11.5)), so
    # the order of the largest error is taken on the finest pair.
    # (16, 32, 64, graded arc: the largest 2.9e-3, 1.5e-3, 7.4e-4 at (20, 30, 11.5), 7.6e-4, 3.6e-4,
    # 1.7e-4 at (13, 35, 5): first order, 1.03 and 1.06 on the finest pair; the medians second order)
    median_order = _order(resolutions, errors[:, 1])
    finest_max_order = math.log(errors[-2, 0] / errors[-1, 0], 2.0)
    assert median_order >= 1.8, errors
    assert finest_max_order >= 1.0, errors
    assert errors[-1, 0] < 1e-3 and errors[-1, 1] < 1e-4


def test_conical_mass_flux_is_constant_through_horizontal_sections():
    """Flux through every horizontal circle (weight 2 pi y) = the inlet flux, shrinking under refinement."""
    deviations = []
    for n in (8, 16, 32):
        result = _radial_velocity_errors(n, 20.0, 30.0, 11.5)[0]
        field = exact.radial_field(math.radians(20.0), math.radians(30.0), math.radians(11.5), geometry="conical")
        radius = result.summary["radial_field"]["arc_radius"]
        theta = np.linspace(0.0, field.theta_w, 4001)
        inlet = 2 * math.pi * 0.1 * radius ** 2 * np.trapezoid(field.F(theta) * np.sin(theta), theta)
        x_out, x_top = result.summary["x_outlet"], result.summary["x_top"]
        flux = np.array([checks.section_flux(result, x_out + a * (x_top - x_out)) for a in (0.0, 0.25, 0.5, 0.75)])
        assert result.summary["discharge_rate"] == pytest.approx(flux[0])  # m^3/s through the outlet circle
        deviations.append(np.max(np.abs(flux / inlet - 1.0)))
    # measured: 8.1e-5, 2.5e-5, 8.4e-6
    assert deviations[-1] < 2e-5 and deviations[-1] < 0.5 * deviations[0], deviations


def test_conical_work_rate_includes_the_hoop_term():
    """In the conical radial flow sigma:D = V R^2 F q (3 + S + c (1 + 3S)) / (r^3 (c + S)), c = cos 2delta.

    (e_rr = 2A, e_tt = e_hoop = -A, 2 e_rt = 3 A sin 2delta/(c + S) with A = V R^2 F / r^3; the hoop
    term s_hoop e_hoop = p (1 + S) A.)  The median over the nodes shrinks at second order.
    """
    medians = []
    for n in (16, 32):
        result = _radial_velocity_errors(n, 20.0, 30.0, 11.5)[0]
        field = exact.radial_field(math.radians(20.0), math.radians(30.0), math.radians(11.5), geometry="conical")
        f, radius = result.field, result.summary["radial_field"]["arc_radius"]
        r, theta = np.hypot(f["x"], f["y"]), np.arctan2(f["y"], f["x"])
        S = math.sin(math.radians(30.0))
        c = np.cos(2 * (field.psi(theta) - theta))
        q = f["p"] * S
        expected = 0.1 * radius ** 2 * field.F(theta) * q * (3 + S + c * (1 + 3 * S)) / (r ** 3 * (c + S))
        inside = ~f["below_outlet"]
        medians.append(np.median(np.abs(f["work_rate"][inside] / expected[inside] - 1.0)))
    # measured: 2.0e-3, 5.3e-4 (without the hoop term the work rate is off by O(1))
    assert medians[-1] < 1e-3 and medians[-1] < 0.35 * medians[0], medians


def test_conical_wall_nodes_carry_the_wall_friction(radial_run):
    w = radial_run[0].wall
    np.testing.assert_allclose(w["tau"], w["sigma_n"] * math.tan(math.radians(11.5)), rtol=1e-10)


def test_summary_forces_are_over_the_full_circumference(radial_run):
    result, field = radial_run[0], radial_run[1]
    inp, s = result.inputs, result.summary
    theta_w = math.radians(inp["theta_w"])
    unit_weight = inp["density"] * inp["g"]
    # wall: sigma_n = rho g r ratio, dA = 2 pi r sin(theta_w) dr
    r_top = math.hypot(s["x_top"], 0.5 * inp["top_width"])
    r_out = s["x_outlet"] / math.cos(theta_w)
    normal = 2 * math.pi * math.sin(theta_w) * unit_weight * field.wall_stress_ratio * (r_top ** 3 - r_out ** 3) / 3
    assert s["wall_force_normal"] == pytest.approx(normal, rel=2e-3)
    assert s["wall_force_shear"] == pytest.approx(normal * math.tan(math.radians(inp["phi_w"])), rel=2e-3)
    # outlet: int -sxx 2 pi y dy over the outlet circle, from the exact field
    y = np.linspace(0.0, s["x_outlet"] * math.tan(theta_w), 4001)
    p, psi = field.p_psi_at(np.full_like(y, s["x_outlet"]), y, unit_weight)
    sxx, _, _ = physics.stress_from_p_psi(p, psi, math.radians(inp["phi"]))
    outlet = np.trapezoid(-sxx * 2 * math.pi * y, y)
    assert s["outlet_force"] == pytest.approx(outlet, rel=2e-3)
    assert s["outlet_force"] == pytest.approx(checks.section_force(result, s["x_outlet"]))


def test_axisymmetric_slab_balance_shrinks_under_refinement():
    """Weight of a conical slab = section force below + wall reaction (2 pi y ds) - section force above."""
    residuals = []
    pairs = [(0.0, 1.0), (0.6, 1.0), (0.1, 0.9), (0.3, 0.7)]  # fractions of the height above the outlet
    for n in (16, 32):
        result = radial_hopper_errors(n, 20.0, 30.0, 11.5, geometry="conical")[0]
        x_out, x_top = result.summary["x_outlet"], result.summary["x_top"]
        residuals.append([checks.slab_balance(result, x_out + a * (x_top - x_out), x_out + b * (x_top - x_out))
                          for a, b in pairs])
    residuals = np.abs(np.array(residuals))
    # measured (compiled core): 2.2e-5, 2.1e-5, 3.6e-5, 7.1e-6 at n = 16; 7.7e-6, 7.3e-6, 9.8e-6,
    # 2.0e-6 at n = 32
    assert np.all(residuals[-1] < 1e-5)
    assert np.all(residuals[1] < 0.5 * residuals[0]), residuals


@pytest.fixture(scope="module")
def wide_runs():
    return {(q0, n): granflow.solve_hopper(resolution=n, surcharge=q0, **WIDE_OUTLET)
            for q0 in (0.0, 2000.0) for n in (8, 16, 32)}


def test_flat_top_cone_has_its_line_and_continuous_tractions(wide_runs):
    for result in wide_runs.values():
        lines = result.summary["discontinuities"]
        assert len(lines) == 1 and lines[0]["start_on"] == "corner" and lines[0]["end_on"] == "outlet"
        assert lines[0]["min_type_margin_deg"] > 0.0
        normal, shear = checks.traction_jumps(result, 1)
        assert normal < 1e-9 and shear < 1e-9
        ratio = checks.wall_friction_ratio(result)
        np.testing.assert_allclose(ratio, math.tan(math.radians(11.5)), rtol=1e-9)


def test_flat_top_cone_velocity_conserves_mass_and_lines_dissipate(wide_runs):
    """Uniform descent under the flat top; flux through horizontal circles = inlet flux (shrinking)."""
    for q0 in (0.0, 2000.0):
        deviations = []
        for n in (8, 16, 32):
            result = wide_runs[(q0, n)]
            inlet = 0.1 * math.pi * (0.5 * result.inputs["top_width"]) ** 2
            x_out, x_top = result.summary["x_outlet"], result.summary["x_top"]
            flux = np.array([checks.section_flux(result, x_out + a * (x_top - x_out))
                             for a in (0.01, 0.25, 0.5, 0.75, 0.99)])
            deviations.append(np.max(np.abs(flux / inlet - 1.0)))
            line = result.summary["discontinuities"][0]
            assert line["velocity_jump_max"] > 1e-3 and line["slip_power_min"] > 0.0
        # measured: free surface 1.6e-3, 5.7e-4, 1.7e-4; surcharge 5.7e-5, 2.0e-5, 5.6e-6
        assert deviations[-1] < 5e-4 and deviations[-1] < 0.25 * deviations[0], (q0, deviations)
    top = wide_runs[(2000.0, 16)]
    rankine = top.field["region"] == 1
    np.testing.assert_allclose(top.field["u"][rankine], -0.1, rtol=1e-12)
    np.testing.assert_allclose(top.field["v"][rankine], 0.0, atol=1e-12)


def test_flat_top_cone_rankine_region_is_exact(wide_runs):
    # psi = 0 makes every hoop term vanish: the Rankine state under the top is the wedge's
    result = wide_runs[(2000.0, 16)]
    f = result.field
    top = f["region"] == 1
    x_top = result.summary["x_top"]
    p_exact = exact.rankine_p(f["x"][top], x_top, 2000.0, math.radians(30.0), 1500.0 * 9.81, "passive")
    np.testing.assert_allclose(f["p"][top], p_exact, rtol=1e-11)


@pytest.mark.parametrize("surcharge", [0.0, 2000.0])
def test_flat_top_cone_vertical_balance_shrinks_under_refinement(wide_runs, surcharge):
    """Weight + surcharge force = wall reaction over 2 pi y ds + section force, full circle."""
    residuals = []
    for n in (8, 16, 32):
        result = wide_runs[(surcharge, n)]
        x_out, x_top = result.summary["x_outlet"], result.summary["x_top"]
        residuals.append([checks.vertical_balance(result, x_out + f * (x_top - x_out)) for f in (0.3, 0.5, 0.7)])
    residuals = np.abs(np.array(residuals))
    # measured (compiled core): free surface 5.7e-5 ... 9.4e-4 at n = 8, 7.3e-6 ... 8.0e-5 at n = 32;
    # with a surcharge 1.4e-5 ... 4.5e-6 at n = 8, 2.9e-6 ... 2.6e-7 at n = 32
    assert np.all(residuals[0] < 2e-3) and np.all(residuals[-1] < 1e-4)
    assert np.all(residuals[-1] < 0.5 * residuals[0]), residuals


def test_default_cone_stops_where_its_first_line_nears_the_axis():
    with pytest.raises(NumericalError, match="cannot be continued toward the axis") as info:
        granflow.solve_hopper(geometry="conical", resolution=8)
    assert "line 1" in str(info.value)
    assert info.value.limit == "cone_largest_jump"  # a named physical limit (docs/solvable_domain.md)


def test_default_cone_line_reaches_the_largest_jump_at_a_converged_distance_from_the_axis():
    """The evidence that the wedge's structure (a line meeting the axis, a reflected line leaving it)
    has no counterpart in the default cone: the first line's jump grows toward the axis until it is
    the largest a stress discontinuity can carry, p-/p+ = (1 - sin phi)/(1 + sin phi), psi jumping by
    90 deg, the line horizontal (a principal plane of both states); beyond that no line direction joins
    the Rankine state above to the data arriving from the wall region.  The turn point converges
    under refinement to about 0.0283 m from the axis (2.8 % of the top radius), so it is a property of
    the continuum problem, not of the net.  (A line meeting the axis at right angles, the one line
    that needs no reflected line, carries exactly that largest jump and leaves psi = 90 deg on the
    axis below it, where the discharge hoop stress, the major one, differs from sigma_y, the minor
    one: the hoop terms are singular there too.  docs/conical.md.)"""
    bound = (1.0 - math.sin(math.radians(30.0))) / (1.0 + math.sin(math.radians(30.0)))
    turns = []
    for n in (24, 48, 96):
        with pytest.raises(NumericalError, match="the largest a discontinuity can carry") as info:
            granflow.solve_hopper(geometry="conical", resolution=n)
        turns.append(info.value.line_turn)
        assert info.value.point == (turns[-1]["x"], turns[-1]["y"])
    y = [t["y"] for t in turns]
    # measured: y = 0.02935, 0.02831, 0.02828 m; x = 1.99903, 1.99875, 1.99869 m
    assert abs(y[2] - y[1]) < 0.1 * abs(y[1] - y[0]) and abs(y[1] - y[0]) < 2e-3
    assert 0.026 < y[2] < 0.031
    assert abs(turns[2]["x"] - turns[1]["x"]) < 1e-4
    # the smallest pressure ratio on the line is the bound (measured 0.33336 and 0.33338 at 48 and 96)
    for t in turns[1:]:
        assert bound <= t["ratio"] < 1.001 * bound
    # filling: the line reaches the axis (x = 1.032 m), the region below it fails next to the axis
    with pytest.raises(NumericalError, match="reaches the axis at x=1.03") as info:
        granflow.solve_hopper(geometry="conical", resolution=12, state="filling", surcharge=1000.0)
    assert "cannot be completed next to the axis" in str(info.value)
    assert info.value.limit == "cone_axis_region"


def test_cli_conical_runs(tmp_path, capsys):
    code = main(["hopper", "--geometry", "conical", "--outlet-width", "1.8", "--resolution", "8", "--no-figures",
                 "--out", str(tmp_path / "cone"), "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["inputs"]["geometry"] == "conical" and "velocity" not in summary
    assert summary["discharge_rate"] == pytest.approx(0.1 * math.pi, rel=5e-3)  # m^3/s through the circle
    field = np.load(tmp_path / "cone" / "field.npz")
    assert "u" in field.files and np.all(np.isfinite(field["u"]))
    code = main(["hopper", "--geometry", "conical", "--resolution", "8", "--no-figures", "--out", str(tmp_path / "d")])
    assert code == 1 and not (tmp_path / "d").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granflow: physical limit: conical hopper: the first stress "
                                               "discontinuity reaches the largest jump"), err
    cfg = tmp_path / "cone.toml"
    cfg.write_text('geometry = "conical"\ntop = "radial"\nresolution = 8\n')
    code = main(["hopper", "--config", str(cfg), "--no-figures", "--out", str(tmp_path / "r")])
    assert code == 0
    out = capsys.readouterr().out
    assert "conical" in out and "full circumference" in out
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["inputs"]["geometry"] == "conical"


def test_radial_command_for_a_cone(capsys):
    assert main(["radial", "--geometry", "conical", "--theta-w", "20", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    field = exact.radial_field(math.radians(20.0), math.radians(30.0), math.radians(11.5), geometry="conical")
    assert data["geometry"] == "conical" and data["s_axis"] == pytest.approx(field.s_axis)
    assert main(["radial", "--geometry", "conical", "--theta-w", "50"]) == 2
    assert "massflow" in capsys.readouterr().err


def test_geometry_is_validated_and_echoed():
    problem = granflow.HopperProblem.from_inputs(geometry="conical")
    assert problem.geometry.conical and problem.inputs()["geometry"] == "conical"
    assert granflow.HopperProblem().inputs()["geometry"] == "wedge"
    with pytest.raises(ParameterError) as info:
        granflow.HopperProblem.from_inputs(geometry="sphere")
    assert info.value.name == "geometry"


def test_conical_results_folder_with_figures(tmp_path, wide_runs):
    """A conical run writes the whole folder: figures (velocity too), ParaView files, a report in cone units."""
    result = wide_runs[(2000.0, 8)]
    granflow.save(result, tmp_path / "cone")
    names = {p.name for p in (tmp_path / "cone").iterdir()}
    assert {"summary.json", "wall.csv", "field.npz", "field.vtu", "disc.vtu", "report.html", "mesh.png",
            "stress.png", "velocity.png", "wall_pressure.png"} <= names
    report = (tmp_path / "cone" / "report.html").read_text(encoding="utf-8")
    assert "discharge rate through the outlet circle" in report and "m^3/s" in report
    assert "conical" in report


def test_a_cone_failing_far_from_the_axis_keeps_its_own_error():
    """Only a line that nears the axis gets the axis explanation: the fully rough free-surface cone
    (marched, its corner field is not exact in a cone) folds next to the top corner, 0.016 m from
    it and nearly the top radius from the axis, and says so."""
    with pytest.raises(CrossingCharacteristicsError, match=r"^beta characteristics cross \(the net folds\) "
                       r"\(region 2, generation \d+\)") as info:
        granflow.solve_hopper(geometry="conical", phi_w=35.0, resolution=12)
    assert "axis" not in str(info.value) and "region 2" in str(info.value)
    assert info.value.point[1] > 0.9
    assert info.value.limit == "cone_rough_free_surface"


def test_fully_rough_cone_under_a_surcharge_reaches_the_largest_jump_next_to_the_corner():
    """The fully rough wall's vertex jump is already close to the largest a discontinuity can carry
    (p-/p+ = 0.3358 at the corner against (1 - sin phi)/(1 + sin phi) = 1/3; the wedge keeps it),
    and in a cone the hoop terms of the Goursat wall region below the line lower p- to the bound
    0.12 m from the corner: the line turns horizontal at y = 0.887, 0.878, 0.878 m at resolutions
    12, 24, 48 (converged) and cannot go on, so the run stops there with the same explanation."""
    turns = []
    for n in (12, 24, 48):
        with pytest.raises(NumericalError, match="the largest a discontinuity can carry") as info:
            granflow.solve_hopper(geometry="conical", phi_w=35.0, surcharge=2000.0, resolution=n)
        assert "from the vertex on" in str(info.value)
        assert info.value.limit == "cone_largest_jump"
        turns.append(info.value.line_turn)
    y = [t["y"] for t in turns]
    assert abs(y[2] - y[1]) < 0.2 * abs(y[1] - y[0]) and 0.85 < y[2] < 0.9, y
    assert turns[2]["ratio"] < 1.001 / 3.0
