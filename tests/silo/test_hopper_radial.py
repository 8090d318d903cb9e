"""The radial-top hopper: the net must reproduce the Jenike radial stress field (tiers 2-3)."""

import math

import numpy as np
import pytest

import granflow
from granflow import physics
from granflow.errors import CharacteristicCurveError, ParameterError
from granflow.problem import DEFAULT_RESOLUTION
from granflow.verify import radial_hopper_errors


@pytest.fixture(scope="module")
def default_run():
    return radial_hopper_errors(DEFAULT_RESOLUTION)


def test_default_resolution_reproduces_the_radial_field(default_run):
    result, field, err_p, err_psi = default_run
    assert err_p < 1e-3
    assert err_psi < 1e-3
    assert result.summary["nodes"] == result.field["x"].size > 1000


@pytest.mark.parametrize("angles", [(23.0, 30.0, 11.5), (13.0, 35.0, 5.0), (40.0, 25.0, 8.0)])
def test_radial_field_error_shrinks_at_second_order(angles):
    theta_w, phi, phi_w = angles
    resolutions = [8, 16, 32]
    errors = np.array([radial_hopper_errors(n, theta_w, phi, phi_w)[2:] for n in resolutions])
    for column in errors.T:  # relative error of p, absolute error of psi
        order = -np.polyfit(np.log(resolutions), np.log(column), 1)[0]
        assert order >= 1.8, (angles, column)


def test_wall_friction_holds_at_every_wall_node(default_run):
    result = default_run[0]
    f = result.field
    phi = math.radians(result.inputs["phi"])
    theta_w = math.radians(result.inputs["theta_w"])
    phi_w = math.radians(result.inputs["phi_w"])
    on_wall = f["boundary"] == 2
    assert on_wall.sum() > 20
    # the nodes lie on the wall
    np.testing.assert_allclose(f["y"][on_wall], f["x"][on_wall] * math.tan(theta_w), rtol=1e-12)
    n_out = np.array([math.cos(theta_w + math.pi / 2), math.sin(theta_w + math.pi / 2)])
    up = np.array([math.cos(theta_w), math.sin(theta_w)])
    for p, psi in zip(f["p"][on_wall], f["psi"][on_wall]):
        sxx, syy, sxy = physics.stress_from_p_psi(p, psi, phi)
        traction_on_material = np.array([[sxx, sxy], [sxy, syy]]) @ n_out
        sigma_n = -(n_out @ traction_on_material)
        tau_up = up @ traction_on_material
        assert tau_up == pytest.approx(sigma_n * math.tan(min(phi_w, phi)), rel=1e-10)
        assert tau_up > 0.0
    # and the same in wall.csv
    w = result.wall
    np.testing.assert_allclose(w["tau"], w["sigma_n"] * math.tan(phi_w), rtol=1e-10)


def test_axis_nodes_carry_the_symmetry_condition(default_run):
    f = default_run[0].field
    on_axis = f["boundary"] == 1
    assert on_axis.sum() > 20
    assert np.all(f["y"][on_axis] == 0.0)
    assert np.all(np.abs(np.sin(2 * f["psi"][on_axis])) < 1e-12)


def test_wall_table_runs_from_the_corner_to_the_outlet(default_run):
    result = default_run[0]
    w = result.wall
    assert w["s"][0] == 0.0
    assert w["x"][0] == pytest.approx(result.summary["x_top"])
    assert w["x"][-1] == pytest.approx(result.summary["x_outlet"], rel=1e-12)
    assert np.all(np.diff(w["s"]) > 0)
    # along the radial field, sigma_n / (rho g r) is the constant wall ratio
    unit_weight = result.inputs["density"] * result.inputs["g"]
    ratio = w["sigma_n"] / (unit_weight * np.hypot(w["x"], w["y"]))
    np.testing.assert_allclose(ratio, default_run[1].wall_stress_ratio, rtol=2e-3)


def test_outputs_are_finite_and_psi_is_reduced(default_run):
    f = default_run[0].field
    for name in ("x", "y", "p", "psi"):
        assert np.all(np.isfinite(f[name]))
    assert np.all((f["psi"] >= 0) & (f["psi"] < math.pi))
    assert np.all(f["p"] > 0)


def test_save_and_load_round_trip(tmp_path, default_run):
    result = default_run[0]
    folder = granflow.save(result, tmp_path / "run")
    again = granflow.load(folder)
    assert again.summary == result.summary
    for key, value in result.field.items():
        np.testing.assert_array_equal(again.field[key], value)
    for key, value in result.wall.items():
        np.testing.assert_allclose(again.wall[key], value, rtol=0, atol=0)
    # rerunning into the same folder replaces it whole
    (folder / "stale.txt").write_text("old")
    granflow.save(result, folder)
    assert not (folder / "stale.txt").exists()


def test_radial_top_is_for_discharge_only():
    with pytest.raises(ParameterError, match="state"):
        granflow.solve_hopper(top="radial", state="filling")


def test_rough_wall_makes_the_arc_characteristic():
    # docs/solvable_domain.md: at phi = 30 the arc is a Cauchy line only below phi_w ~ 19 deg
    granflow.solve_hopper(top="radial", phi_w=18.0, resolution=8)
    with pytest.raises(CharacteristicCurveError, match="characteristic"):
        granflow.solve_hopper(top="radial", phi_w=20.0, resolution=8)


@pytest.mark.parametrize(
    "inputs, name",
    [
        ({"phi": 0.0}, "phi"),
        ({"phi": 90.0}, "phi"),
        ({"theta_w": 0.0}, "theta_w"),
        ({"theta_w": 91.0}, "theta_w"),
        ({"phi_w": -1.0}, "phi_w"),
        ({"outlet_width": 3.0}, "outlet_width"),
        ({"resolution": 2}, "resolution"),
        ({"density": -1.0}, "density"),
        ({"surcharge": -5.0}, "surcharge"),
        ({"colour": 3}, "colour"),
    ],
)
def test_bad_parameters_are_named(inputs, name):
    with pytest.raises(ParameterError) as info:
        granflow.solve_hopper(**inputs)
    assert info.value.name == name


def test_arc_points_space_the_steeper_family_evenly():
    """The radial top's data points: 0 and theta_w at the ends, increasing, and the label
    ``ln c`` of the family crossing the arc more steeply (``d ln c = tan(gamma) d theta``, the
    larger ``tan(gamma)`` of the two) evenly spaced; denser at the wall near the limit."""
    from granflow.silo.solve import _arc_angles

    phi, phi_w, theta_w = math.radians(25.0), math.radians(17.0), math.radians(23.0)
    field = granflow.exact.radial_field(theta_w, phi, phi_w)
    eps = 0.25 * math.pi + 0.5 * phi
    theta = _arc_angles(field, eps, 12)
    assert theta[0] == 0.0 and theta[-1] == field.theta_w and np.all(np.diff(theta) > 0.0)
    fine = np.linspace(0.0, field.theta_w, 20001)
    delta = field.psi(fine) - fine
    density = np.maximum(np.abs(1.0 / np.tan(delta - eps)), np.abs(1.0 / np.tan(delta + eps)))
    label = np.concatenate(([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(fine))))
    gaps = np.diff(np.interp(theta, fine, label))
    assert np.ptp(gaps) < 1e-3 * gaps.mean()
    assert np.diff(theta)[-1] < 0.5 * np.diff(theta)[0]  # about 3 times denser at the wall


@pytest.mark.parametrize("resolution", [10, 12, 14, 16, 24, 48])
def test_radial_top_1_deg_below_its_limit_solves(resolution):
    """phi = 25, phi_w = 17 (limit 18.0): the beta lines leaving the arc's last intervals graze it
    (2.1 deg at the wall) and their reflections make a bundle of lines some 30 times closer than
    the alpha lines beside it; with points uniform in theta the march's error crossed its
    narrowest gap and the net folded near the outlet at resolutions 8 to 14 (12: generation 177
    of 177).  Graded points: every resolution from 10 solves, the error falling with it."""
    result, field, err_p, err_psi = radial_hopper_errors(resolution, 23.0, 25.0, 17.0)
    bound = {10: 3e-2, 12: 2e-2, 14: 2e-2, 16: 1e-2, 24: 5e-3, 48: 1.5e-3}[resolution]
    assert result.summary["regions"] == 1 and err_p < bound and err_psi < bound


def _coarse_arc_region(resolution, theta_w, phi, phi_w):
    """The radial top's region marched from the arc of ``resolution`` intervals, not refined."""
    from granflow.problem import HopperProblem
    from granflow.silo.geometry import _law
    from granflow.silo.solve import _radial_top_region

    problem = HopperProblem.from_inputs(top="radial", theta_w=theta_w, phi=phi, phi_w=phi_w, resolution=resolution)
    geo = problem.geometry
    field = granflow.exact.radial_field(geo.theta_w_rad, problem.material.phi_rad, geo.phi_w_rad)
    radius = 0.5 * geo.top_width / math.sin(geo.theta_w_rad)
    return _radial_top_region(problem, _law(problem), field, radius, resolution)


@pytest.mark.parametrize("resolution", [12, 16])
def test_radial_top_near_its_limit_is_marched_again_from_a_finer_arc(resolution):
    """phi = 20, phi_w = 15 (limit 16.05), theta_w = 20: the arc of 12 or 16 intervals folds near
    the outlet (the amplified error of the march crosses the narrowest gap of the grazing beta
    bundle, docs/solvable_domain.md); the net is marched again from an arc twice as fine, which
    is the arc of resolution 2n (the same net, node for node), and the field is the radial one
    to the accuracy of that arc."""
    from granflow.errors import CrossingCharacteristicsError

    with pytest.raises(CrossingCharacteristicsError):
        _coarse_arc_region(resolution, 20.0, 20.0, 15.0)
    result, field, err_p, err_psi = radial_hopper_errors(resolution, 20.0, 20.0, 15.0)
    assert result.summary["radial_field"]["arc_refinement"] == 2
    assert err_p < {12: 1e-2, 16: 6e-3}[resolution] and err_psi < {12: 1e-2, 16: 6e-3}[resolution]
    finer = granflow.solve_hopper(top="radial", theta_w=20.0, phi=20.0, phi_w=15.0, resolution=2 * resolution)
    assert "arc_refinement" not in finer.summary["radial_field"]
    assert result.summary["nodes"] == finer.summary["nodes"]
    np.testing.assert_array_equal(result.wall["sigma_n"], finer.wall["sigma_n"])
    assert result.summary["outlet_force"] == finer.summary["outlet_force"]
