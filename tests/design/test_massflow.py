"""Jenike's mass-flow limit of conical hoppers (``granflow massflow``, issue 7)."""

import functools
import json
import math
import os

import numpy as np
import pytest

from granflow import exact, plotting
from granflow.design import massflow
from granflow.cli import main
from granflow.errors import NoSolutionError, ParameterError


@functools.lru_cache(maxsize=None)
def theta_c(phi, phi_w):
    return massflow.critical_half_angle(phi, phi_w, tol=1e-7)


# Largest |theta_c - approximation| over phi_w = 0, 5, ... (where the approximation exceeds 2 deg),
# measured 1.13, 0.33, 0.13, 0.06 deg for delta = 30, 40, 50, 60; the issue expects < 1.2 at 30.
@pytest.mark.slow
@pytest.mark.parametrize("delta, step, bound", [(30.0, 5.0, 1.2), (40.0, 10.0, 0.4), (50.0, 10.0, 0.15),
                                                (60.0, 10.0, 0.08)])
def test_boundary_agrees_with_the_published_approximation(delta, step, bound):
    differences = []
    for phi_w in np.arange(0.0, delta, step):
        approx = massflow.approximate_half_angle(delta, phi_w)
        if not approx > 2.0:
            continue
        differences.append(theta_c(delta, float(phi_w)) - approx)
    assert len(differences) >= 4
    assert max(abs(d) for d in differences) < bound, differences


@pytest.mark.slow
@pytest.mark.parametrize("phi", [20.0, 25.0, 40.0, 60.0])
def test_limit_is_robust_and_is_where_the_radial_field_ceases(phi):
    values = []
    for fraction in (0.0, 0.5):
        phi_w = fraction * phi
        value = theta_c(phi, phi_w)
        assert 0.0 < value <= 90.0
        values.append(value)
        if value < 90.0:
            # phi >= ~28: the solution branch folds and the field exists right up to the limit;
            # phi = 25: within ~1.5 deg of the limit the field passes close to a singular point of
            # its ODE (s(0) stalls, near-characteristic radial line) and existence is patchy there
            inside = 0.01 if phi >= 28.0 else 2.0
            below, above = math.radians(value - inside), math.radians(value + 0.01)
            exact.radial_field(below, math.radians(phi), math.radians(phi_w), geometry="conical")
            with pytest.raises(NoSolutionError):
                exact.radial_field(above, math.radians(phi), math.radians(phi_w), geometry="conical")
            assert massflow.near_singular(phi, phi_w, value) == (phi < 28.0)
    assert values == sorted(values, reverse=True)  # rougher walls need steeper hoppers
    if phi == 20.0:  # below about 24 deg the conical radial field exists up to 90 deg
        assert values == [90.0, 90.0]


def test_too_rough_walls_and_wedges_have_no_limit():
    with pytest.raises(NoSolutionError) as info:
        massflow.critical_half_angle(40.0, 40.0)
    assert info.value.name == "phi_w"
    with pytest.raises(ParameterError, match="90 degrees") as info:
        massflow.critical_half_angle(30.0, 10.0, geometry="wedge")
    assert info.value.name == "geometry"
    with pytest.raises(ParameterError) as info:
        massflow.critical_half_angle(95.0, 10.0)
    assert info.value.name == "phi"


def test_massflow_command(capsys):
    assert main(["massflow", "--phi", "30", "--phi-w", "11.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["theta_c_deg"] == pytest.approx(43.629125, abs=1e-5)
    assert data["phi"] == 30.0 and data["phi_w"] == 11.5 and data["geometry"] == "conical"
    assert data["near_singular"] is False
    assert main(["massflow", "--phi", "30", "--phi-w", "11.5"]) == 0
    assert "43.6291 deg" in capsys.readouterr().out
    assert main(["massflow", "--geometry", "wedge"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no wedge mass-flow limit" in err[0]


def test_boundary_curve_ends_where_mass_flow_ends():
    points = massflow.boundary_curve(60.0, step=20.0)
    w, theta = np.array(points).T
    assert w[0] == 0.0 and theta[0] == pytest.approx(theta_c(60.0, 0.0), abs=1e-3)
    assert np.all(np.diff(w) > 0) and np.all(np.diff(theta) < 0)
    # the approximation reaches 0 at phi_w = 42.5 deg; the curve ends within a bisection step of it
    assert 41.5 < w[-1] < 43.0 and theta[-1] < 2.0


def test_chart_is_written_atomically(tmp_path, monkeypatch, capsys):
    # the curves themselves are tested above; here a cheap stand-in for them
    monkeypatch.setattr(massflow, "boundary_curve", lambda phi, step=2.5: [(0.0, 60.0 - phi / 2), (phi / 2, 5.0)])
    out = tmp_path / "chart.png"
    assert main(["massflow", "--chart", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert os.listdir(tmp_path) == ["chart.png"]  # no temporary file left
    assert str(out) in capsys.readouterr().out
    ax = plotting.plot_massflow_chart()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "delta = phi = 30 deg" in labels and "delta = phi = 60 deg" in labels
    assert "(deg)" in ax.get_xlabel() and "(deg)" in ax.get_ylabel() and "Mass-flow" in ax.get_title()
    __import__("matplotlib.pyplot").pyplot.close(ax.figure)
    assert main(["massflow", "--chart", "--out", str(tmp_path / "missing" / "chart.png")]) == 2
