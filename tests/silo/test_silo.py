"""The whole silo: a bin of vertical walls above the hopper (granflow.silo.bin).

The filling silo (active in bin and hopper, flat top): the bin's top corner is expansive (a
centred alpha fan, no discontinuity in the bin), the transition starts a discontinuity into the
hopper, and the hopper's pattern of lines follows.  Checked against exact values (Lancellotta's
active coefficient of the weightless bin, Janssen's asymptote of the deep bin) and the invariants
of every run (traction continuity, wall friction on both segments, vertical balance).
"""

import math

import numpy as np
import pytest

import granflow
from granflow import checks, exact
from granflow.errors import ParameterError

FILLING_SILO = {"state": "filling", "bin_height": 2.0}


def _bin_rows(result):
    """The wall rows of the bin (region 1, above the transition, below the top corner)."""
    w = result.wall
    x_joint = result.summary["transition"]["x"]
    return (w["region"] == 1) & (w["x"] >= x_joint) & (w["x"] < result.summary["x_top"])


def test_weightless_active_bin_gives_lancellotta_ka_at_second_order():
    """Under a surcharge q the weightless active bin is the Rankine state, a centred alpha fan at
    the top corner and a uniform zone at the wall: sigma_n = Ka q with Lancellotta's active
    coefficient of a rough vertical wall (0.3018 at phi 30, phi_w 11.5)."""
    ka = exact.lancellotta_ka(math.radians(30.0), math.radians(11.5))
    assert ka == pytest.approx(0.30182, abs=1e-5)
    errors = []
    for n in (12, 24):
        result = granflow.solve_hopper(**FILLING_SILO, density=0.0, surcharge=1000.0, resolution=n)
        sigma = result.wall["sigma_n"][_bin_rows(result)]
        assert sigma.size >= n
        errors.append(float(np.max(np.abs(sigma / (ka * 1000.0) - 1.0))))
    assert errors[1] < 5e-6 and errors[0] / errors[1] > 2.5, errors


def test_deep_active_bin_tends_to_janssen_s_asymptote():
    """30 half-widths deep, phi 30, phi_w 25: the wall carries the weight, so sigma_n tends to
    rho g b / tan(phi_w) (exact by global balance); the bottom fifth lies within 3 %."""
    result = granflow.solve_hopper(state="filling", bin_height=30.0, phi=30.0, phi_w=25.0, resolution=12)
    janssen = 1500.0 * 9.81 * 1.0 / math.tan(math.radians(25.0))
    assert result.summary["bin"]["janssen_sigma_n"] == pytest.approx(janssen, rel=1e-12)
    w = result.wall
    bottom = _bin_rows(result) & (w["x"] <= result.summary["transition"]["x"] + 6.0)
    assert np.max(np.abs(w["sigma_n"][bottom] / janssen - 1.0)) < 0.03
    top = _bin_rows(result) & (w["x"] >= result.summary["x_top"] - 6.0)
    assert np.max(w["sigma_n"][top]) < 0.8 * janssen  # the approach, not the asymptote everywhere


@pytest.fixture(scope="module")
def filling_silo():
    return {n: granflow.solve_hopper(**FILLING_SILO, resolution=n) for n in (12, 24)}


def test_the_filling_silo_s_structure_and_wall_table(filling_silo):
    result = filling_silo[24]
    s = result.summary
    assert s["message"] == "solved the flat-top wedge silo (filling)"
    assert s["x_top"] == pytest.approx(result.inputs["bin_height"] + s["transition"]["x"])
    lines = s["discontinuities"]
    assert lines[0]["start_on"] == "transition" and lines[0]["end_on"] == "axis"
    assert result.solution.regions[0].structure == "top_corner_fan"  # no line in the active bin
    w = result.wall
    # the table runs from the top of the bin (s = 0) down the bin and the hopper to the outlet
    assert w["s"][0] == 0.0 and w["x"][0] == pytest.approx(s["x_top"]) and np.all(np.diff(w["s"]) >= 0.0)
    assert w["x"][-1] == pytest.approx(s["x_outlet"])
    joint = np.flatnonzero(w["x"] == s["transition"]["x"])
    assert list(w["region"][joint[:2]]) == [1, 2]  # two rows at the transition: bin, then hopper
    assert w["s"][joint[0]] == pytest.approx(result.inputs["bin_height"])
    assert w["sigma_n"][joint[0]] == pytest.approx(s["transition"]["sigma_n_above"], rel=1e-12)
    assert w["sigma_n"][joint[1]] == pytest.approx(s["transition"]["sigma_n_below"], rel=1e-12)
    assert s["transition"]["ratio"] > 1.0 and s["transition"]["structure"] == "discontinuity"
    assert s["transition"]["k"] == 1
    assert s["bin"]["wall_sigma_n_at_transition"] == s["transition"]["sigma_n_above"]


def test_the_filling_silo_s_invariants_and_balance_converge(filling_silo):
    residuals = {}
    for n, result in filling_silo.items():
        ratio = checks.wall_friction_ratio(result)
        assert np.max(np.abs(ratio - math.tan(math.radians(11.5)))) < 1e-10  # both segments
        for k in range(1, len(result.summary["discontinuities"]) + 1):
            assert max(checks.traction_jumps(result, k)) < 1e-9
        x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
        residuals[n] = max(abs(checks.vertical_balance(result, x_out + f * (x_top - x_out)))
                           for f in (0.9, 0.6, 0.4, 0.2, 0.05))
    assert residuals[24] < 3e-5 and residuals[12] / residuals[24] > 2.5, residuals


def test_a_bin_input_without_effect_is_refused():
    with pytest.raises(ParameterError, match="bin_state"):
        granflow.solve_hopper(bin_state="passive")  # no bin
    with pytest.raises(ParameterError, match="bin_state"):
        granflow.solve_hopper(state="filling", bin_height=2.0, bin_state="passive")
    with pytest.raises(ParameterError, match="top"):
        granflow.solve_hopper(top="deep")  # no bin
    with pytest.raises(ParameterError, match="top"):
        granflow.solve_hopper(top="radial", bin_height=2.0)
    with pytest.raises(ParameterError, match="bin_height"):
        granflow.solve_hopper(bin_height=-1.0)


def _deep_errors(state, resolutions=(12, 24), **kw):
    """Largest error of p in the bin (region 1 above the transition's neighbourhood) against the
    exact depth-invariant field, relative to its wall normal stress, per resolution; and the runs."""
    errors, runs = [], []
    field = exact.deep_bin_field(math.radians(30.0), math.radians(11.5), 1.0, 1500.0 * 9.81,
                                 "passive" if state == "discharge" else "active")
    for n in resolutions:
        result = granflow.solve_hopper(top="deep", state=state, bin_height=2.0, resolution=n, **kw)
        f = result.field
        sel = (f["region"] == 1) & (f["x"] > result.summary["transition"]["x"] + 0.2)
        errors.append(float(np.max(np.abs(f["p"][sel] - field.p(f["y"][sel]))) / field.wall_normal_stress))
        runs.append(result)
    return errors, runs


@pytest.mark.parametrize("state", ["discharge", "filling"])
def test_the_deep_top_reproduces_the_exact_bin_field_at_second_order(state):
    """``--top deep``: the exact depth-invariant field as Cauchy data on the top of the bin; the
    bin's net below reproduces it, the error falling by about 4 per doubling."""
    extra = {"bin_state": "passive"} if state == "discharge" else {}
    errors, runs = _deep_errors(state, **extra)
    assert errors[1] < 1e-5 and errors[0] / errors[1] > 3.5, errors
    assert runs[1].summary["message"] == f"solved the deep-top wedge silo ({state})"
    # the wall table starts at the top corner with the field's wall stress, rho g b / tan(phi_w)
    w = runs[1].wall
    assert w["s"][0] == 0.0
    assert w["sigma_n"][0] == pytest.approx(runs[1].summary["bin"]["janssen_sigma_n"], rel=1e-6)


def test_the_deep_passive_bin_descends_as_a_rigid_plug_with_constant_flux():
    """In the depth-invariant field psi does not vary with depth, so uniform descent satisfies
    both double-shearing equations: the bin moves as a plug; through every section of the silo
    the same flux (the inlet's 0.1 m/s over the 2 m width)."""
    errors, runs = _deep_errors("discharge", resolutions=(12, 24), bin_state="passive")
    deviations = []
    for result in runs:
        f = result.field
        sel = (f["region"] == 1) & (f["x"] > result.summary["transition"]["x"] + 0.2)
        deviations.append(max(np.max(np.abs(f["u"][sel] + 0.1)), np.max(np.abs(f["v"][sel]))))
        s = result.summary
        for t in (0.95, 0.6, 0.3, 0.05):
            x = s["x_outlet"] + t * (s["x_top"] - s["x_outlet"])
            assert checks.section_flux(result, x) == pytest.approx(0.2, rel=3e-4)
    assert deviations[1] < 2e-6 and deviations[0] / deviations[1] > 3.0, deviations


def test_the_passive_silo_s_transition_and_lines():
    """The passive silo under the deep top: a discontinuity from the transition, then the
    hopper's zigzag of lines; the wall stress falls across the transition (ratio < 1)."""
    _, runs = _deep_errors("discharge", resolutions=(12,), bin_state="passive")
    s = runs[0].summary
    assert s["transition"]["structure"] == "discontinuity" and 0.0 < s["transition"]["ratio"] < 1.0
    lines = s["discontinuities"]
    assert lines[0]["start_on"] == "transition" and lines[-1]["end_on"] == "outlet"
    assert all(line["slip_power_min"] >= 0.0 for line in lines)


def test_an_active_bin_over_the_passive_hopper_stops_at_the_switch_with_its_values():
    with pytest.raises(granflow.errors.TransitionSwitchError) as caught:
        granflow.solve_hopper(bin_height=2.0, resolution=12)
    t = caught.value.transition
    assert t["structure"] == "switch" and t["ratio"] == pytest.approx(5.990153, rel=1e-6)
    low, high = t["sigma_n_below_range"]
    assert low < t["sigma_n_below"] < high
    # the bin above is the filling silo's (active): the same wall stress just above
    filling = granflow.solve_hopper(state="filling", bin_height=2.0, resolution=12)
    assert t["sigma_n_above"] == pytest.approx(filling.summary["transition"]["sigma_n_above"], rel=1e-12)
    # the bin's wall table, top corner to the transition: the filling silo's bin rows, wall friction
    wall = caught.value.bin_wall
    assert wall["x"][0] == pytest.approx(filling.summary["x_top"]) and wall["x"][-1] == t["x"]
    assert np.all(np.diff(wall["x"]) < 0.0) and wall["sigma_n"][-1] == pytest.approx(t["sigma_n_above"], rel=1e-12)
    np.testing.assert_allclose(wall["tau"][1:], np.tan(math.radians(11.5)) * wall["sigma_n"][1:], rtol=1e-10)
    above = filling.wall["x"] > t["x"]
    np.testing.assert_allclose(wall["sigma_n"][:-1], filling.wall["sigma_n"][above], rtol=1e-12)


def test_the_switch_figure_shows_the_bin_and_the_admissible_band_below_the_transition():
    from granflow import plotting

    with pytest.raises(granflow.errors.TransitionSwitchError) as caught:
        granflow.solve_hopper(bin_height=2.0, resolution=8)
    stop = caught.value
    ax = plotting.plot_switch_wall_pressure(stop)
    low, high = stop.transition["sigma_n_below_range"]
    band = [c for c in ax.collections if c.get_label().startswith("just below the transition")]
    assert len(band) == 1
    corners = band[0].get_paths()[0].vertices
    assert corners[:, 0].min() == pytest.approx(low / 1e3) and corners[:, 0].max() == pytest.approx(high / 1e3)
    assert corners[:, 1].max() == pytest.approx(stop.transition["x"])
    bin_curve = next(line for line in ax.lines if line.get_label() == "granflow, the active bin")
    np.testing.assert_allclose(bin_curve.get_xdata(), stop.bin_wall["sigma_n"] / 1e3)
    import matplotlib.pyplot as plt

    plt.close(ax.figure)  # (the examples' test checks that no figure is left open in its process)


@pytest.mark.parametrize("state", ["active", "passive"])
def test_the_deep_cylinder_is_reproduced_at_second_order(state):
    """A cylinder above a cone: its bin under the deep top (the Haar-von Karman field of
    granflow.exact.deep_bin_field) is marched at second order.  (The cone below then stops where
    the flat-top cone does, at the named limits of docs/conical.md: tested below.)"""
    from granflow.problem import HopperProblem
    from granflow.silo.bin import _bin_region
    from granflow.silo.geometry import _law
    from granflow.silo.regions import _FlatTop

    field = exact.deep_bin_field(math.radians(30.0), math.radians(11.5), 1.0, 1500.0 * 9.81, state,
                                 geometry="cylinder")
    errors = []
    for n in (12, 24):
        problem = HopperProblem.from_inputs(geometry="conical", top="deep", bin_height=2.0, resolution=n,
                                            state="filling" if state == "active" else "discharge",
                                            bin_state="active" if state == "active" else "passive")
        net = _bin_region(problem, _FlatTop(problem, _law(problem, state), segment=0, state=state)).net
        f = net.flat()
        sel = f["x"] > problem.geometry.x_top + 0.2
        errors.append(float(np.max(np.abs(f["p"][sel] - field.p(f["y"][sel]))) / field.wall_normal_stress))
    assert errors[1] < 3e-5 and errors[0] / errors[1] > 3.5, errors


@pytest.mark.parametrize("kw", [{"state": "filling"}, {"top": "deep", "bin_state": "passive"}])
def test_a_cone_below_a_cylinder_stops_at_the_flat_top_cone_s_limits(kw):
    with pytest.raises(granflow.errors.NumericalError) as caught:
        granflow.solve_hopper(geometry="conical", bin_height=2.0, resolution=12, **kw)
    assert caught.value.limit in ("cone_axis_region", "cone_largest_jump")


@pytest.mark.parametrize("phi", [25.0, 30.0, 40.0])
def test_the_passive_deep_top_stops_where_its_top_turns_characteristic(phi):
    """The passive deep field's wall state leaves the horizontal top non-characteristic while
    ``psi_w < pi/4 - phi/2``: ``tan phi_w < sin phi cos phi / (1 + sin^2 phi)``, the radial top's
    formula (the same wall state against a line at right angles to the wall).  Just past it the
    run stops at the named limit at every resolution; below it the silo solves."""
    from granflow import limits

    limit = limits.radial_top_wall_friction_limit(phi)
    for n in (12, 24, 48):
        with pytest.raises(granflow.errors.NumericalError) as caught:
            granflow.solve_hopper(top="deep", bin_state="passive", bin_height=2.0, phi=phi, phi_w=limit + 0.05,
                                  resolution=n)
        assert caught.value.limit == "deep_top_characteristic"
    result = granflow.solve_hopper(top="deep", bin_state="passive", bin_height=2.0, phi=phi, phi_w=limit - 0.5,
                                   resolution=12)
    assert result.summary["transition"]["structure"] == "discontinuity"


PASSIVE_BIN = {"bin_height": 4.0, "bin_state": "passive"}


def _passive_bin_stop(**kw):
    with pytest.raises(granflow.errors.CrossingLinesError) as caught:
        granflow.solve_hopper(**PASSIVE_BIN, **kw)
    return caught.value


def test_the_weightless_passive_bin_zigzags_exactly_by_the_jump_relations():
    """Under a surcharge the weightless passive bin is uniform between straight lines: from the
    passive Rankine top state the top corner's line jumps to the wall's state, the axis's back to
    the top state's direction, and so on.  Chained here by eqs. (15)-(16) alone
    (:func:`granflow.physics.jumps.uniform_jump`, the root whose line runs down to the other
    boundary), the line ends and the wall stress of every tooth hold to round-off at every
    resolution (the bin's lines are computed down to the transition; the line from the
    transition would cross one of them, so the run stops there: CrossingLinesError)."""
    from granflow.physics import Wall, axis_psi
    from granflow.physics.jumps import uniform_jump

    phi, phi_w, q, b = math.radians(30.0), math.radians(11.5), 10_000.0, 1.0
    psi_top = float(exact.rankine_psi("passive"))
    psi = {"wall": float(Wall(0.5 * math.pi, phi, phi_w).psi("passive", psi_top)),
           "axis": float(axis_psi("passive", psi_top))}
    for n in (8, 16):
        stop = _passive_bin_stop(density=0.0, surcharge=q, resolution=n)
        x_top = float(stop.bin_wall["x"][0])
        x, y, p, on, tooth_p = x_top, b, q / (1.0 - math.sin(phi)), "wall", []
        for line in stop.transition["bin_lines"][:-1]:  # the last ends on the transition's section
            other = "axis" if on == "wall" else "wall"
            roots = []
            for eta, p_minus in uniform_jump(p, psi_top if on == "wall" else psi["wall"], psi[on], phi):
                dx_dy = -math.tan(eta)  # the line's direction is perpendicular to its normal eta
                x_end = x + dx_dy * ((0.0 if other == "axis" else b) - y)
                if x_end < x:
                    roots.append((x_end, p_minus))
            assert len(roots) == 1
            x_end, p = roots[0]
            assert line["end_on"] == other and line["x_end"] == pytest.approx(x_end, abs=1e-10)
            if on == "wall":
                tooth_p.append(p)
            x, y, on = x_end, 0.0 if other == "axis" else b, other
        wall = stop.bin_wall
        vertices = [x_top] + [line["x_end"] for line in stop.transition["bin_lines"] if line["end_on"] == "wall"]
        for k, p_k in enumerate(tooth_p):
            sigma, tau = wall_tractions_of(p_k, psi["wall"], phi)
            low = vertices[k + 1] if k + 1 < len(vertices) else stop.transition["x"]
            rows = (wall["x"] < vertices[k]) & (wall["x"] > low)
            assert rows.sum() >= 2
            np.testing.assert_allclose(wall["sigma_n"][rows], sigma, rtol=1e-10)
            np.testing.assert_allclose(wall["tau"][rows], tau, rtol=1e-10)
        assert len(tooth_p) >= 3 and tooth_p[1] / tooth_p[0] == pytest.approx(tooth_p[2] / tooth_p[1], rel=1e-12)


def wall_tractions_of(p, psi, phi):
    from granflow.physics import wall_tractions

    sigma, tau = wall_tractions(np.array([p]), np.array([psi]), 0.5 * math.pi, phi)
    return float(sigma[0]), float(tau[0])


def test_the_passive_bin_under_gravity_has_a_saw_tooth_wall_stress_and_stops_at_the_transition():
    """phi 30, phi_w 11.5, a bin 4 m tall and 2 m wide: three reflections at the wall, each a
    drop of the wall stress (the two rows of the jump), friction tan(phi_w) on every row; the
    line ends and the stress just above the transition converge under refinement."""
    stops = {n: _passive_bin_stop(resolution=n) for n in (12, 24, 48)}
    for stop in stops.values():
        wall, t = stop.bin_wall, stop.transition
        assert t["structure"] == "crossing" and t["sigma_n_below"] is None
        assert [line["end_on"] for line in t["bin_lines"]] == ["axis", "wall"] * 3 + ["outlet"]
        assert np.all(np.diff(wall["x"]) <= 0.0) and wall["x"][-1] == t["x"]
        loaded = wall["sigma_n"] > 0.0
        np.testing.assert_allclose(wall["tau"][loaded], np.tan(math.radians(11.5)) * wall["sigma_n"][loaded],
                                   rtol=1e-10)
        for line in t["bin_lines"]:
            if line["end_on"] == "wall":  # the jump: the region above's row, then the one below
                at = np.flatnonzero(wall["x"] == line["x_end"])
                assert at.size == 2 and wall["sigma_n"][at[1]] < wall["sigma_n"][at[0]]
    ends = np.array([[line["x_end"] for line in stops[n].transition["bin_lines"][:-1]] for n in (12, 24, 48)])
    above = np.array([stops[n].transition["sigma_n_above"] for n in (12, 24, 48)])
    assert np.all(np.abs(ends[2] - ends[1]) < np.abs(ends[1] - ends[0]))
    assert abs(above[2] - above[1]) < abs(above[1] - above[0]) < 5e-3 * above[0]


def test_a_rough_hopper_wall_in_the_bin_s_domain_of_determinacy_carries_the_bin_s_field():
    """Filling, theta_w 30, a fully rough wall (phi_w 32 > phi 30), 1 kPa: no characteristic of
    the bin's field enters the hopper at any point of its wall, and a yield state meets a fully
    rough wall's friction whatever it is, so the bin's field is the whole field (structure
    ``continuous``: no line at the transition, the state continuous through it).  The wall rows
    on both sides of T are the same state on the two normals; the bin wall is fully mobilised, the
    hopper wall below tan(phi); the vertical balance of the hopper's sections converges (it was
    first order, 7.7e-3, 3.8e-3, 1.9e-3, while the hopper's row at T was missing from the wall
    table and the wall integral took the bin wall's normal over its first interval)."""
    kw = dict(bin_height=2.0, state="filling", phi_w=32.0, theta_w=30.0, surcharge=1000.0)
    balances = []
    for n in (12, 24):
        result = granflow.solve_hopper(resolution=n, **kw)
        s, w = result.summary, result.wall
        t = s["transition"]
        assert t["structure"] == "continuous" and s["discontinuities"] == [] and s["regions"] == 1
        at = np.flatnonzero(w["x"] == t["x"])
        assert at.size == 2
        assert w["sigma_n"][at[0]] == pytest.approx(t["sigma_n_above"], rel=1e-12)
        assert w["sigma_n"][at[1]] == pytest.approx(t["sigma_n_below"], rel=1e-12)
        ratio = w["tau"] / w["sigma_n"]
        mu = math.tan(math.radians(30.0))
        in_bin = w["x"] > t["x"]
        np.testing.assert_allclose(ratio[in_bin & (w["sigma_n"] > 0.0)], mu, rtol=1e-10)
        assert np.all(ratio[~in_bin] <= mu * (1.0 + 1e-12)) and np.all(ratio[~in_bin] >= 0.0)
        assert float(w["x"].min()) == pytest.approx(s["x_outlet"], rel=1e-12)
        x_cuts = [s["x_outlet"] + f * (t["x"] - s["x_outlet"]) for f in (0.7, 0.4, 0.1)]
        balances.append(max(abs(checks.vertical_balance(result, x)) for x in x_cuts))
    assert balances[1] < 4e-4 and balances[0] / balances[1] > 2.2, balances
