"""A fully rough wall (phi_w >= phi) in the discharge state under a free surface.

The corner region (region 2, between the wall and the first line) is exactly the self-similar
corner field in a wedge; at a fully rough wall that field has a square-root layer at the wall,
which is the envelope of the arriving alpha lines.  Its net is traced in the exact field
(:mod:`granflow.net.corner`), the regions below it are marched as usual.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import granflow
from granflow import checks, exact

PHI = math.radians(30.0)
THETA_W = math.radians(23.0)


@pytest.fixture(scope="module")
def runs():
    return {n: granflow.solve_hopper(phi_w=35.0, resolution=n) for n in (12, 24)}


def _corner_region(result):
    region = result.solution.regions[1]
    assert region.traced_in_corner_field
    s = result.summary
    corner = (s["x_top"], 0.5 * result.inputs["top_width"])
    field = exact.free_surface_corner(THETA_W, PHI, THETA_W + 0.25 * math.pi + 0.5 * PHI, "discharge",
                                      math.atan2(-1.0, -0.3))
    return region.net, corner, field


def test_rough_free_surface_discharge_solves(runs):
    result = runs[12]
    lines = result.summary["discontinuities"]
    assert [line["end_on"] for line in lines] == ["axis", "wall", "axis", "outlet"]
    for key in ("p", "psi", "u", "v"):
        assert np.all(np.isfinite(result.field[key])), key
    # the wall traction is the full internal friction at every wall node
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(PHI), rtol=1e-9)
    # traction continuous across every line node
    for k in range(1, len(lines) + 1):
        normal, shear = checks.traction_jumps(result, k)
        assert normal < 1e-9 and shear < 1e-9, (k, normal, shear)


def test_corner_region_is_the_exact_corner_field(runs):
    """Region 2's nodes carry the corner field's p and psi at their places (the net is traced in
    it), its wall nodes lie on the wall with p = s_wall rho g r, and line 1 is the field's ray."""
    for result in runs.values():
        net, corner, field = _corner_region(result)
        p, psi = field.p_psi_at(net.x, net.y, corner, 1500 * 9.81)
        scale = 1500 * 9.81 * np.hypot(net.x - corner[0], net.y - corner[1])
        assert np.max(np.abs(net.p - p) / scale) < 1e-9
        assert np.max(np.abs(net.psi - psi)) < 1e-9
        wall = net.kind == 2
        assert np.max(np.abs(net.y[wall] - net.x[wall] * math.tan(THETA_W))) < 1e-12
        line = result.field["disc1_x"], result.field["disc1_y"]
        angle = np.arctan2(line[1][1:] - corner[1], line[0][1:] - corner[0]) % (2 * math.pi)
        np.testing.assert_allclose(angle, field.theta_line % (2 * math.pi), atol=1e-12)


def _chord_residuals(net, phi, corner):
    """Largest misfit of the net's chords to the unit process: the offset of each node from the
    straight chord of mean characteristic direction through its neighbour, and the residual of the
    alpha relation along its alpha chord, both over ``rho g r`` or ``r`` (the corner field's
    scale at the node).  The traced net is a net of characteristics of its field up to the
    truncation error of the trapezoidal unit process."""
    f = net.flat()
    index = {(int(m), int(n)): i for i, (m, n) in enumerate(zip(f["m"], f["n"]))}
    eps = 0.25 * math.pi + 0.5 * phi
    unit_weight = 1500 * 9.81
    worst_offset, worst_relation = 0.0, 0.0
    for i in np.flatnonzero(f["kind"] == 0):
        m, n = int(f["m"][i]), int(f["n"][i])
        r = math.hypot(f["x"][i] - corner[0], f["y"][i] - corner[1])
        for dn, sign in ((-1, -1.0), (1, 1.0)):  # the alpha and the beta neighbour
            j = index.get((m - 1, n + dn))
            if j is None:
                continue
            dx, dy = f["x"][i] - f["x"][j], f["y"][i] - f["y"][j]
            chi = 0.5 * (f["psi"][i] + f["psi"][j]) + sign * eps
            worst_offset = max(worst_offset, abs(dx * math.sin(chi) - dy * math.cos(chi)) / r)
            if dn == -1:  # alpha: dp + 2 p tan(phi) dpsi = -(rho g / cos phi) sin(psi + eps) ds
                pm = 0.5 * (f["p"][i] + f["p"][j])
                s_mean = 0.5 * (math.sin(f["psi"][i] + eps) + math.sin(f["psi"][j] + eps))
                ds = dx * math.cos(chi) + dy * math.sin(chi)
                res = (f["p"][i] - f["p"][j] + 2 * pm * math.tan(phi) * (f["psi"][i] - f["psi"][j])
                       + unit_weight / math.cos(phi) * s_mean * ds)
                worst_relation = max(worst_relation, abs(res) / (unit_weight * r))
    return worst_offset, worst_relation


def test_corner_region_net_is_a_characteristic_net(runs):
    """The traced net's chords follow the characteristics and satisfy the alpha relation to the
    truncation error of the unit process (measured: offsets 1.8e-2 -> 3.3e-3, order 2.4; alpha
    relation 1.25e-2 -> 2.9e-3, order 2.1; both largest on the long alpha chords leaving the line,
    whose lines spread toward the wall's envelope)."""
    coarse, fine = [_chord_residuals(net, PHI, corner) for net, corner, _ in map(_corner_region, (runs[12], runs[24]))]
    orders = [math.log2(c / f) for c, f in zip(coarse, fine)]
    assert max(coarse) < 3e-2
    assert min(orders) > 1.8, (coarse, fine, orders)


def test_marched_ordinary_corner_region_converges_to_the_traced_one(monkeypatch):
    """The tracing is checked where marching works: at an ordinary wall (the default phi_w) the
    marched corner region converges to the net traced in its exact corner field, node by node,
    with the same topology (positions 3.0e-2 -> 9.8e-3 of the distance to the corner from
    resolution 12 to 24)."""
    from granflow.net.corner import corner_region_net
    from granflow.silo import diagnosis

    class Stop(Exception):
        pass

    got = {}
    march, corner_field = diagnosis.march, exact.free_surface_corner

    def spy_field(*args):
        got["field"] = corner_field(*args)
        return got["field"]

    def spy(law, orientation, row, left=None, right=None, **kw):
        net = march(law, orientation, row, left=left, right=right, **kw)
        if kw.get("name") == "region 2":
            got["marched"], got["args"] = net, (law, orientation, row, left, kw["stop_below"])
            raise Stop
        return net

    monkeypatch.setattr(diagnosis, "march", spy)  # the march of the regions below a line
    monkeypatch.setattr(exact, "free_surface_corner", spy_field)
    corner = (1.0 / math.tan(THETA_W), 1.0)
    errors = []
    for n in (12, 24):
        with pytest.raises(Stop):
            granflow.solve_hopper(resolution=n)
        law, orientation, row, line, stop_below = got["args"]

        class Data:
            x, y, reversed = row.x, row.y, True

        Data.orientation = orientation
        traced, _ = corner_region_net(law, got["field"], corner, Data, line.plus, line.plus_orientation, line.ends,
                                      stop_below, "region 2", "line 1")
        a, b = got["marched"].flat(), traced.flat()
        index = {(int(m), int(k)): i for i, (m, k) in enumerate(zip(a["m"], a["n"]))}
        pairs = [(index[(int(m), int(k))], j) for j, (m, k) in enumerate(zip(b["m"], b["n"]))
                 if (int(m), int(k)) in index]
        assert len(pairs) > 0.99 * b["m"].size
        ia, ib = np.array(pairs).T
        assert np.array_equal(a["kind"][ia], b["kind"][ib])
        r = np.hypot(b["x"][ib] - corner[0], b["y"][ib] - corner[1])
        errors.append(np.max(np.hypot(a["x"][ia] - b["x"][ib], a["y"][ia] - b["y"][ib]) / r))
    assert errors[0] < 0.05 and errors[1] < errors[0] / 2.5, errors


def test_rough_free_surface_balance_and_flux_converge(runs):
    """Global vertical balance and the mass flux through horizontal sections converge at second
    order (docs/limits.md: balance 1.2e-3, 2.3e-4, 5.9e-5 at the section 0.8 x_top for resolutions 12,
    24, 48; flux spread 1.1e-2, 2.2e-3, 5.1e-4)."""
    balance, flux = [], []
    for n in (12, 24):
        result = runs[n]
        x_top = result.summary["x_top"]
        balance.append(max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2)))
        sections = [checks.section_flux(result, f * x_top) for f in (0.95, 0.9, 0.6, 0.3)]
        flux.append(np.max(np.abs(np.array(sections) / result.summary["discharge_rate"] - 1.0)))
    assert balance[0] < 2e-3 and flux[0] < 2e-2, (balance, flux)
    assert balance[1] < balance[0] / 3.0 and flux[1] < flux[0] / 3.0, (balance, flux)


def test_rough_free_surface_cli_solves(tmp_path):
    out = tmp_path / "rough"
    done = subprocess.run([sys.executable, "-m", "granflow", "hopper", "--phi-w", "35", "--no-figures", "--out",
                           str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granflow: notice: phi_w = 35 >= phi = 30: the wall is fully rough")
    summary = json.loads((out / "summary.json").read_text())
    assert [line["end_on"] for line in summary["discontinuities"]] == ["axis", "wall", "axis", "outlet"]


def test_ordinary_free_surface_walls_tend_to_the_traced_rough_solution(runs):
    """The traced fully rough solution is the limit phi_w -> phi of ordinary walls: the line ends
    approach it with gaps ~ sqrt(phi - phi_w), the grazing angle of the arriving alpha lines.
    29 and 29.5 deg are marched; 29.9 deg, whose alpha lines meet the wall at 2.3 deg (below
    granflow.silo.regions.TRACE_GRAZING_DEG), is traced like the rough wall (marched, its corner region folded).
    Measured at resolution 24: the second line's end on the wall 0.599, 0.535, 0.448 -> 0.381 m,
    gap / sqrt(phi - phi_w) = 0.217, 0.218, 0.212 m/sqrt(deg); the first line's end on the axis
    2.085, 2.101, 2.123 -> 2.140 m, 0.055, 0.056, 0.056; the largest wall pressure 17535, 17140,
    16708 -> 16408 Pa."""
    rough = runs[24].summary
    phi_ws = (29.0, 29.5, 29.9)
    results = [granflow.solve_hopper(phi_w=phi_w, resolution=24) for phi_w in phi_ws]
    assert [r.solution.regions[1].traced_in_corner_field for r in results] == [False, False, True]
    for r in results:
        assert max(abs(checks.vertical_balance(r, f * r.summary["x_top"])) for f in (0.8, 0.5)) < 2e-3
        np.testing.assert_allclose(checks.wall_friction_ratio(r), math.tan(math.radians(r.inputs["phi_w"])),
                                   rtol=1e-9)

    def ends(s):
        lines = s["discontinuities"]
        assert [d["end_on"] for d in lines[:2]] == ["axis", "wall"]
        return lines[0]["end"][0], lines[1]["end"][0]

    for k in range(2):
        scaled = [abs(ends(r.summary)[k] - ends(rough)[k]) / math.sqrt(30.0 - phi_w)
                  for r, phi_w in zip(results, phi_ws)]
        assert max(scaled) < 1.1 * min(scaled), (k, scaled)
    gaps = [r.summary["wall_sigma_n_max"] - rough["wall_sigma_n_max"] for r in results]
    assert all(0.0 < b < a for a, b in zip(gaps, gaps[1:])), gaps


def test_steep_high_friction_rough_corner_solves_where_its_layer_collapses():
    """theta_w = 20.54, phi = 44.26, phi_w = 47.29 deg solved at resolutions 12, 16 and 24 and
    failed at 36, 48, 64 and 96 ("cannot fit a node gradient in region 2"): in the corner
    region's last generations the alpha lines crowding onto the wall meet a beta line at one
    point to 1e-9, and a node's 3 x 3 block lies on one line (beyond the apex at 48, in the
    hopper from 64 on).  The gradient is fitted on the 5 x 5 block there, and only at nodes in
    the hopper.  At 48 the invariants hold: full friction on the wall, traction continuous across
    both lines, and the vertical balance converges at second order from 24 (measured 4.1e-4,
    9.4e-5 at 0.8 x_top)."""
    inputs = dict(theta_w=20.54, phi=44.26, phi_w=47.29, surcharge=0.0)
    balance = []
    for n in (24, 48):
        result = granflow.solve_hopper(resolution=n, **inputs)
        lines = result.summary["discontinuities"]
        assert [line["end_on"] for line in lines] == ["axis", "outlet"]
        assert result.solution.regions[1].traced_in_corner_field
        np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(44.26)), rtol=1e-9)
        for k in range(1, len(lines) + 1):
            assert max(checks.traction_jumps(result, k)) < 1e-9, k
        for key in ("u", "v", "work_rate", "strain_rate"):
            assert np.all(np.isfinite(result.field[key])), key
        x_top = result.summary["x_top"]
        balance.append(max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2)))
    assert balance[1] < 2e-4 and balance[1] < balance[0] / 3.5, balance


def test_steep_rough_free_surface_finds_its_corner_field():
    """theta_w = 10 deg failed for every phi (30-44 deg) and every resolution: the envelope corner's
    root lay between the scan's last s_wall with a line and the edge where the line ceases to
    exist (granflow.exact.rough_corner).  It now solves, with ten lines zigzagging to the outlet
    at phi = 30, the wall's friction full, the tractions continuous and the vertical balance at
    1.4e-4 (2.8e-5 at resolution 24)."""
    result = granflow.solve_hopper(theta_w=10.0, phi=30.0, phi_w=31.0, surcharge=0.0, resolution=12)
    lines = result.summary["discontinuities"]
    assert [line["end_on"] for line in lines] == ["axis", "wall"] * 4 + ["axis", "outlet"]
    assert result.solution.regions[1].traced_in_corner_field
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(PHI), rtol=1e-9)
    for k in range(1, len(lines) + 1):
        assert max(checks.traction_jumps(result, k)) < 1e-9, k
    x_top = result.summary["x_top"]
    assert max(abs(checks.vertical_balance(result, f * x_top)) for f in (0.8, 0.5, 0.2)) < 5e-4


def test_a_velocity_field_that_loses_mass_says_so():
    """The traced rough corner at high phi (theta_w = 20.54, phi = 44.26, phi_w = 47.29 deg, a free
    surface) leaves a thin wall layer whose velocity does not converge (docs/solvable_domain.md):
    its discharge departs from the inlet's flux by 22 % at resolution 12.  The run still solves
    (its stress checks hold), and its summary says the velocity field loses mass; an ordinary
    discharge case of the sample is within the tolerance and says nothing."""
    from granflow.silo.assemble import MASS_FLUX_TOLERANCE

    bad = granflow.solve_hopper(theta_w=20.54, phi=44.26, phi_w=47.29, surcharge=0.0, resolution=12)
    assert bad.summary["mass_flux_error"] > 0.1
    assert len(bad.summary["warnings"]) == 1 and "does not conserve mass" in bad.summary["warnings"][0]
    good = granflow.solve_hopper(theta_w=23.0, phi=30.0, phi_w=11.5, resolution=12)
    assert abs(good.summary["mass_flux_error"]) < 0.1 * MASS_FLUX_TOLERANCE and "warnings" not in good.summary
    assert granflow.solve_hopper(top="radial", resolution=12).summary["mass_flux_error"] is None
