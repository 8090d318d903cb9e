"""The solvable domain of docs/solvable_domain.md (:func:`granflow.limits.documented_domain`),
and walks across the boundaries that have a formula:
on one side a run solves, on the other it solves with the other structure or stops at the named
physical limit, at every resolution tested."""

import math

import pytest

import granflow
from granflow import limits
from granflow.errors import NumericalError


def _outcome(**inputs):
    """``"line"``, ``"fan"``, ``"rankine"`` (the structure at the top corner) or the named limit."""
    try:
        result = granflow.solve_hopper(**inputs)
    except NumericalError as exc:
        assert exc.limit is not None, f"not a named limit: {exc!r} for {inputs}"
        return exc.limit
    structure = result.solution.regions[0].structure
    if structure == "top_state_to_wall":
        return "rankine"
    return "fan" if structure == "top_corner_fan" else "line"


def test_the_documented_domain_is_the_readmes():
    inside = [{}, dict(theta_w=10.0, phi=20.0), dict(theta_w=40.0, phi=45.0, phi_w=50.0, state="filling"),
              dict(surcharge=5000.0), dict(top="radial", phi_w=25.0), dict(geometry="conical", top="radial")]
    for inputs in inside:
        assert limits.documented_domain(inputs) is None, inputs
    outside = {"resolution below 12": dict(resolution=8), "theta_w outside": dict(theta_w=9.0),
               "phi outside": dict(phi=46.0), "a cone's flat top": dict(geometry="conical")}
    for reason, inputs in outside.items():
        assert limits.documented_domain(inputs).startswith(reason), inputs


@pytest.mark.parametrize("phi", [25.0, 30.0, 40.0])
def test_the_radial_top_stops_exactly_where_its_arc_turns_characteristic(phi):
    """The arc ``r = R`` carries Cauchy data while ``psi - theta < pi/4 - phi/2`` on it, largest at
    the wall: ``tan phi_w = sin phi cos phi / (1 + sin^2 phi)`` (19.107 deg at phi = 30).  Just past
    it the run stops at the named limit at every resolution (the test uses the arc's own tangent,
    not its chords, which moved the limit by half a chord's turn: at resolution 12 a wall friction
    0.3 deg below it stopped); well below it the run solves.  (Within about 1 deg below the limit
    the coarsest nets still fold next to the wall, where the arc is nearly characteristic: at
    phi = 25, phi_w = 17 (limit 18.0) resolution 12 folds and 24 solves; docs/solvable_domain.md.)"""
    limit = limits.radial_top_wall_friction_limit(phi)
    s = math.sin(math.radians(phi))
    assert math.sin(math.radians(limit)) / s == pytest.approx(math.cos(math.radians(phi + limit)), rel=1e-12)
    for resolution in (12, 24, 48):
        assert _outcome(top="radial", phi=phi, phi_w=limit + 0.05, resolution=resolution) == "radial_top_characteristic"
    assert _outcome(top="radial", phi=phi, phi_w=limit - 2.0, resolution=12) == "line"


@pytest.mark.parametrize("phi", [25.0, 30.0, 40.0])
def test_a_rough_filling_wall_switches_from_the_fan_to_the_rankine_state_at_45_minus_phi_over_2(phi):
    """At ``theta_w = 45 - phi/2`` the top state's alpha ray from the corner is the wall: for
    steeper walls a centred fan turns psi to the rough wall state; for flatter ones no
    characteristic of the top state enters the material, the wall lies in the top region's domain
    of determinacy and carries the active Rankine state (admissible: its friction is below tan phi)."""
    critical = 45.0 - 0.5 * phi
    for resolution in (12, 24):
        for theta_w, structure in ((critical - 0.5, "fan"), (critical + 0.5, "rankine")):
            assert _outcome(state="filling", phi=phi, phi_w=phi + 5.0, theta_w=theta_w, resolution=resolution) == structure


def test_the_free_surface_filling_band_below_the_fan_switch_is_a_named_limit():
    """Below the wall friction where the filling top corner becomes a fan
    (``asin(sin phi_w / sin phi) - phi_w = 2 theta_w``, 28.858 deg at theta_w = 23, phi = 30), a
    free surface's corner line shrinks to a characteristic (zero strength) over a narrow band
    (about 28.6 deg up to the switch, tests/silo/test_filling.py pins the evidence): the named limit
    ``filling_characteristic_corner``.  Beyond the switch the fan solves, below the band the line,
    and under a surcharge the band solves with its line; the same at resolutions 12 and 24."""
    switch = limits.filling_fan_switch(23.0, 30.0)
    assert switch == pytest.approx(28.858, abs=1e-3)
    for resolution in (12, 24):
        common = dict(state="filling", resolution=resolution)
        assert _outcome(phi_w=switch + 0.05, **common) == "fan"
        assert _outcome(phi_w=switch - 0.1, **common) == "filling_characteristic_corner"
        assert _outcome(phi_w=switch - 0.2, **common) == "filling_characteristic_corner"
        assert _outcome(phi_w=28.3, **common) == "line"
        assert _outcome(phi_w=switch - 0.1, surcharge=1000.0, **common) == "line"


@pytest.mark.parametrize("inputs", [dict(theta_w=27.48, phi=37.0, phi_w=39.13, surcharge=1000.0),
                                    dict(theta_w=36.11, phi=40.15, phi_w=37.7, surcharge=5000.0),
                                    dict(theta_w=37.01, phi=40.12, phi_w=38.5)])
def test_no_admissible_line_leaves_the_top_corner_of_flat_rough_hoppers(inputs):
    """Discharge with walls close to or above phi in flatter hoppers (from the random sample of the
    domain): the jump conditions between the top's Rankine state and the wall state have no root
    that enters the material and is spacelike upstream, timelike downstream.  The states at the top
    corner are uniform (a surcharge) or self-similar (a free surface), so the answer does not
    depend on the net: the same named limit at the top corner at every resolution."""
    for resolution in (12, 24, 48):
        with pytest.raises(NumericalError) as failure:
            granflow.solve_hopper(resolution=resolution, **inputs)
        assert failure.value.limit == "no_admissible_line"
        assert failure.value.where == "region 2"


def test_the_silo_s_documented_domain():
    """docs/solvable_domain.md's silo rows: the filling silo with phi_w <= phi - 2 and the deep top
    inside (but where the hopper wall lies in the bin's domain of determinacy at the transition);
    a cone below a cylinder outside; the switch and the passive bin under a flat top inside (they
    report the bin and stop)."""
    inside = [dict(bin_height=2.0, state="filling"), dict(bin_height=2.0, top="deep", bin_state="passive"),
              dict(bin_height=2.0, top="deep", state="filling", phi_w=25.0), dict(bin_height=2.0),
              dict(bin_height=2.0, bin_state="passive")]
    for inputs in inside:
        assert limits.documented_domain(inputs) is None, inputs
    outside = {"a cone below a cylinder": dict(bin_height=2.0, geometry="conical", state="filling"),
               "a filling silo's free-surface corner": dict(bin_height=2.0, state="filling", phi_w=29.0),
               "a filling silo with phi_w above": dict(bin_height=2.0, state="filling", phi_w=29.0, theta_w=10.0,
                                                       surcharge=1000.0),
               "a passive bin under a flat top with phi_w above": dict(bin_height=2.0, bin_state="passive",
                                                                      phi_w=29.0, surcharge=1000.0),
               "a passive bin's free-surface corner": dict(bin_height=2.0, bin_state="passive", phi_w=2.0),
               "the hopper wall in the bin's domain": dict(bin_height=2.0, state="filling", theta_w=38.75,
                                                            phi=23.51, phi_w=20.74)}
    for reason, inputs in outside.items():
        assert limits.documented_domain(inputs).startswith(reason), inputs
    # inside and outside as the solver finds them: the first solves, the last stops where docs/silo.md says
    assert granflow.solve_hopper(bin_height=2.0, state="filling", resolution=12).status == 0
    with pytest.raises(granflow.errors.NumericalError, match="the hopper wall lies in the bin.s domain of determinacy"):
        granflow.solve_hopper(resolution=12, **outside["the hopper wall in the bin's domain"])
