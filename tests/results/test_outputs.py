"""Tier 4: the results folder -- ParaView files, report, figures, load -- on small runs."""

import base64
import json
import math
import re
import subprocess
import sys

import meshio
import numpy as np
import pytest

import granflow
from granflow import checks, design, export, plotting


@pytest.fixture(scope="module")
def discharge():
    return granflow.solve_hopper(resolution=8)


@pytest.fixture(scope="module")
def filling():
    return granflow.solve_hopper(resolution=8, state="filling", surcharge=1000.0)


@pytest.fixture(scope="module")
def filling_fan():
    """Filling with a fully rough wall: a centred fan at the top corner, no lines, one region."""
    return granflow.solve_hopper(resolution=8, state="filling", surcharge=2000.0, phi_w=35.0)


@pytest.fixture(scope="module")
def folder(tmp_path_factory, discharge):
    return granflow.save(discharge, tmp_path_factory.mktemp("out") / "run")


def _half_area(result, x_low):
    tan_w = math.tan(math.radians(result.inputs["theta_w"]))
    return 0.5 * (result.summary["x_top"] ** 2 - x_low ** 2) * tan_w


def test_results_folder_holds_every_file(folder):
    names = {p.name for p in folder.iterdir()}
    assert names == {"summary.json", "wall.csv", "field.npz", "field.vtu", "disc.vtu", "report.html",
                     "mesh.png", "stress.png", "velocity.png", "wall_pressure.png"}


@pytest.mark.parametrize("which", ["discharge", "filling", "filling_fan"])
def test_field_vtu_reads_back_with_every_node_field(which, request, tmp_path):
    result = request.getfixturevalue(which)
    folder = granflow.save(result, tmp_path / which, figures=False)
    mesh = meshio.read(folder / "field.vtu")
    f = result.field
    count = f["x"].size
    index = mesh.point_data["field_index"]
    nodes = index >= 0
    np.testing.assert_array_equal(index[nodes], np.arange(count))  # the nodes first, in order
    # for viewing: float32 points and values (the exact record is field.npz, float64)
    assert mesh.points.dtype == np.float32
    np.testing.assert_array_equal(mesh.points[nodes, 0], f["y"].astype(np.float32))
    np.testing.assert_array_equal(mesh.points[nodes, 1], f["x"].astype(np.float32))
    expected = ["p", "psi", "region", "alpha_line", "beta_line", "generation", "boundary",
                "below_outlet", "field_index", "sigma_xx", "sigma_yy", "sigma_xy"]
    if which == "discharge":
        expected += ["work_rate", "strain_rate", "velocity"]
    # no array that others hold: x, y are the points, u, v the vector velocity
    assert sorted(mesh.point_data) == sorted(expected)
    for name in expected:
        values = mesh.point_data[name]
        assert values.dtype in (np.float32, np.int32, np.uint8), (name, values.dtype)
        if name in f:
            np.testing.assert_array_equal(values[nodes], np.asarray(f[name]).astype(values.dtype), err_msg=name)
    head = (folder / "field.vtu").read_text(encoding="ascii")
    assert re.search(r'<DataArray type="Int32" Name="connectivity"', head)  # meshio reads it back as int64
    # compression positive: sigma_xx + sigma_yy = 2 p and the deviator has radius p sin(phi)
    # (to float32 precision)
    data = {k: v.astype(float) for k, v in mesh.point_data.items()}
    scale = float(np.max(data["p"]))
    sin_phi = math.sin(math.radians(result.inputs["phi"]))
    np.testing.assert_allclose(data["sigma_xx"] + data["sigma_yy"], 2.0 * data["p"], rtol=1e-6, atol=1e-6 * scale)
    np.testing.assert_allclose(np.hypot(0.5 * (data["sigma_xx"] - data["sigma_yy"]), data["sigma_xy"]),
                               sin_phi * data["p"], rtol=1e-6, atol=1e-6 * scale)
    # both normal stresses are at least p (1 - sin phi): positive (compression) wherever p > 0,
    # which is everywhere but the free surface's corner (this assert once passed whenever the
    # surcharge was 0, that is for the discharge run, without looking)
    loaded = nodes & (data["p"] > 0.0)
    assert np.count_nonzero(loaded) > 0.99 * np.count_nonzero(nodes)
    assert np.all(data["sigma_yy"][loaded] > 0.0) and np.all(data["sigma_xx"][loaded] > 0.0)
    if which == "discharge":
        np.testing.assert_array_equal(mesh.point_data["velocity"][nodes, :2],
                                      np.column_stack([f["v"], f["u"]]).astype(np.float32))
    # the extra points are the lines' plus-side nodes, in the region above each line
    lines = result.summary["discontinuities"]
    assert np.count_nonzero(~nodes) <= sum(line["nodes"] for line in lines)
    for k in np.unique(mesh.point_data["region"][~nodes]):
        assert f"disc{k}_x" in f


def test_field_vtu_is_compressed_and_agrees_with_field_npz_to_float32(folder, discharge):
    text = (folder / "field.vtu").read_bytes()[:2000]
    assert b'compressor="vtkZLibDataCompressor"' in text
    mesh = meshio.read(folder / "field.vtu")
    with np.load(folder / "field.npz") as npz:
        assert all(npz[k].dtype == np.float64 for k in ("x", "y", "p", "psi", "u", "v"))  # the exact record
        nodes = mesh.point_data["field_index"] >= 0
        for name, values in (("p", mesh.point_data["p"]), ("psi", mesh.point_data["psi"]),
                             ("u", mesh.point_data["velocity"][:, 1]), ("v", mesh.point_data["velocity"][:, 0]),
                             ("y", mesh.points[:, 0]), ("x", mesh.points[:, 1])):
            exact = npz[name]
            # float32 rounding: half an ulp, 2**-24 relative
            np.testing.assert_allclose(values[nodes].astype(float), exact, rtol=2.0**-24, atol=0.0, err_msg=name)
    lines = meshio.read(folder / "disc.vtu")
    assert lines.points.dtype == np.float32 and lines.point_data["p_plus"].dtype == np.float32


def test_the_default_run_writes_a_field_vtu_of_at_most_10_mb(tmp_path):
    """The default run (resolution 24, 127 000 nodes): field.vtu was 37 MB in float64,
    uncompressed and with duplicated arrays; field.npz stays the exact float64 record."""
    result = granflow.solve_hopper()
    folder = granflow.save(result, tmp_path / "default", figures=False)
    size = (folder / "field.vtu").stat().st_size
    assert 2e6 < size <= 10e6, size
    assert (folder / "field.npz").stat().st_size > 8 * 10 * result.summary["nodes"]  # ten float64 arrays at least


@pytest.mark.parametrize("which", ["discharge", "filling", "filling_fan"])
def test_field_vtu_cells_are_valid_and_cover_the_hopper(which, request):
    result = request.getfixturevalue(which)
    points, blocks, data, cell_data = export.net_mesh(result)
    assert {kind for kind, _ in blocks} == {"quad", "triangle"}
    total = 0.0
    for (kind, cells), region in zip(blocks, cell_data["region"]):
        assert cells.shape[1] == {"quad": 4, "triangle": 3}[kind]
        assert cells.min() >= 0 and cells.max() < len(points)
        area = export.cell_areas(points[:, :2], cells)
        assert np.all(area > 0.0), kind  # counter-clockwise, none folded or degenerate
        if kind == "quad":  # convex enough that both halves keep the orientation
            assert np.all(export.cell_areas(points[:, :2], cells[:, [0, 1, 2]]) > 0.0)
            assert np.all(export.cell_areas(points[:, :2], cells[:, [0, 2, 3]]) > 0.0)
        # a cell joins points of its own region only
        assert np.all(data["region"][cells] == region[:, None])
        total += float(np.sum(area))
    # the cells fill the half hopper above the outlet, without overlapping (the last region's net
    # reaches a little below the outlet)
    assert total >= _half_area(result, result.summary["x_outlet"]) * (1 - 2e-3)
    assert total <= _half_area(result, float(np.min(points[:, 1]))) * (1 + 2e-3)


def test_net_cells_follow_the_net_indices(discharge):
    f = discharge.field
    cells = export.net_cells(f)
    quads = cells["quad"]
    a, b = f["alpha_line"][quads], f["beta_line"][quads]
    # corners (a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1), in one of the two orientations
    da, db = np.diff(a, axis=1, append=a[:, :1]), np.diff(b, axis=1, append=b[:, :1])
    steps = np.abs(da) + np.abs(db)
    assert np.all(steps == 1)  # every side joins neighbours along one characteristic
    assert np.all(np.sum(da, axis=1) == 0) and np.all(np.sum(db, axis=1) == 0)
    assert len(quads) + len(cells["triangle"]) > 0.8 * f["x"].size


def test_disc_vtu_holds_the_lines(folder, discharge):
    mesh = meshio.read(folder / "disc.vtu")
    lines = discharge.summary["discontinuities"]
    assert len(mesh.points) == sum(line["nodes"] for line in lines)
    segments = mesh.cells_dict["line"]
    assert len(segments) == sum(line["nodes"] - 1 for line in lines)
    assert segments.min() >= 0 and segments.max() < len(mesh.points)
    k = mesh.point_data["k"]
    for line in lines:
        sel = k == line["k"]
        f = discharge.field
        np.testing.assert_array_equal(mesh.points[sel, 1], f[f"disc{line['k']}_x"].astype(np.float32))
        for name in ("eta", "p_plus", "psi_plus", "p_minus", "psi_minus", "u_plus", "v_minus"):
            np.testing.assert_array_equal(mesh.point_data[name][sel], f[f"disc{line['k']}_{name}"].astype(np.float32))
        # a segment joins consecutive nodes of one line
        seg_k = mesh.cell_data_dict["k"]["line"]
        assert np.all(k[segments[seg_k == line["k"]]] == line["k"])
        end = mesh.points[sel][-1]
        assert end[1] == pytest.approx(line["end"][0], rel=1e-6) and end[0] == pytest.approx(line["end"][1], rel=1e-6)


def test_report_is_self_contained_and_shows_the_figures(folder, discharge):
    text = (folder / "report.html").read_text(encoding="utf-8")
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == 4
    pngs = {base64.b64decode(data) for data in images}
    assert pngs == {(folder / name).read_bytes() for name in plotting.figure_names(discharge)}
    # no external resources: no links, scripts, style sheets or images from elsewhere
    assert not re.search(r"(https?:|<script|<link|@import|url\()", text)
    assert re.findall(r'src="([a-z]+):', text) == ["data"] * 4
    s = discharge.summary
    for value in (str(s["nodes"]), s["granflow_version"], f"{s['discharge_rate']:.6g}",
                  f"{s['negative_work_fraction']:.6g}", f"{s['wall_force_normal']:.6g}", f"{s['runtime_s']:.6g}"):
        assert value in text
    for line in s["discontinuities"]:  # every line with its ends
        assert f"({line['end'][0]:.6g}, {line['end'][1]:.6g})" in text
    assert text.count("<tr>") >= len(s["inputs"]) + len(s["discontinuities"]) + 10


def test_no_figures_writes_a_figure_less_report(tmp_path, discharge):
    folder = granflow.save(discharge, tmp_path / "nofig", figures=False)
    assert not list(folder.glob("*.png"))
    text = (folder / "report.html").read_text(encoding="utf-8")
    assert "<img" not in text and "--no-figures" in text
    assert str(discharge.summary["nodes"]) in text


def test_a_failure_while_writing_keeps_the_old_folder(tmp_path, discharge, monkeypatch):
    folder = granflow.save(discharge, tmp_path / "run", figures=False)
    before = sorted(p.name for p in folder.iterdir())

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(export, "write_vtu", broken)
    with pytest.raises(OSError):
        granflow.save(discharge, folder)
    assert sorted(p.name for p in folder.iterdir()) == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no staging folder left behind


def test_load_round_trip_and_figures_of_a_loaded_result(folder, discharge):
    again = granflow.load(folder)
    assert again.summary == discharge.summary and again.inputs == discharge.inputs
    assert again.status == 0 and again.message == discharge.message
    assert set(again.field) == set(discharge.field)
    for key, value in discharge.field.items():
        np.testing.assert_array_equal(again.field[key], value)
    for key, value in discharge.wall.items():
        np.testing.assert_array_equal(again.wall[key], value)
    assert again.solution is None
    # a loaded result is read on the cells of field.vtu: close to the solver's own nets
    # (both piecewise linear on different triangles: differences of the net's interpolation error,
    # which shrink under refinement: largest psi difference 0.020, 0.0035, 0.0015 rad and p 1.7 %,
    # 0.4 %, 0.15 % at resolutions 8, 16, 32, the median 1e-6 rad at 8; u 3.2 % at 8, at
    # (1.83, 0.106) m next to the first line's end on the axis: 2.9 % there before the vertex
    # seeds were graded, issue 12)
    x, y, _ = checks.grid(discharge, 30)
    cells = export.CellInterpolator(again)
    for names, tol in ((("p", "psi"), 0.03), (("u", "v"), 0.035)):
        solved = checks.sample(discharge, x, y, what="velocity" if names[0] == "u" else "stress")
        loaded = cells.sample(x, y, names)
        assert np.all(np.isfinite(loaded[0])) and np.all(np.isfinite(loaded[1]))
        np.testing.assert_allclose(loaded[0], solved[0], rtol=tol)
        diff = np.abs(loaded[1] - solved[1])
        if names[1] == "psi":  # psi is an angle modulo pi
            diff = np.minimum(diff % math.pi, math.pi - diff % math.pi)
        assert np.max(diff) < tol * max(1.0, float(np.max(np.abs(solved[1]))))
    # the figures of a loaded result are those of the solved one
    import matplotlib.pyplot as plt

    a, b = plotting.plot_stress(discharge), plotting.plot_stress(again)
    for ca, cb in zip(a.collections[:2], b.collections[:2]):
        np.testing.assert_array_equal(np.array(ca.get_segments()), np.array(cb.get_segments()))
    a, b = plotting.plot_velocity(discharge), plotting.plot_velocity(again)
    qa, qb = (next(c for c in ax.collections if c.__class__.__name__ == "Quiver") for ax in (a, b))
    np.testing.assert_array_equal(qa.get_offsets(), qb.get_offsets())
    np.testing.assert_array_equal(qa.U, qb.U)
    plt.close("all")
    # and saving the loaded result writes the same tables and ParaView files
    copy = granflow.save(again, folder.parent / "copy", figures=False)
    assert json.loads((copy / "summary.json").read_text()) == discharge.summary
    assert (copy / "wall.csv").read_text() == (folder / "wall.csv").read_text()
    a, b = meshio.read(copy / "field.vtu"), meshio.read(folder / "field.vtu")
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.cells_dict["quad"], b.cells_dict["quad"])


def _lines_of(ax):
    return {line.get_label(): line for line in ax.get_lines() if not line.get_label().startswith("_")}


@pytest.mark.parametrize("name", plotting.FIGURES)
def test_every_figure_has_title_units_and_legend(name, discharge):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert plotting.DRAW[name](discharge, ax=ax) is ax
    assert ax.get_title() and "(m)" in ax.get_ylabel()
    assert "(m)" in ax.get_xlabel() or "(kPa" in ax.get_xlabel()
    legend = ax.get_legend()
    assert legend is not None and len(legend.get_texts()) >= 2
    plt.close(fig)


def test_mesh_draws_both_families_and_the_lines_thick(discharge, tmp_path):
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    ax = plotting.plot_mesh(discharge, max_lines=None)
    # a bounded number of artists, however many segments: one Line2D per colour of the net (the
    # mirror image of an alpha line is a beta line), the legend's two, the thick lines and
    # their images, the outline's four; no collections of segments
    assert not [c for c in ax.collections if isinstance(c, LineCollection)]
    k = len(discharge.summary["discontinuities"])
    assert len(ax.get_lines()) == 2 + 2 + 2 * k + 4
    thick = [line for line in ax.get_lines() if line.get_linewidth() > 2.0]
    assert len(thick) == 2 * k and all(line.get_color() == "k" for line in thick)
    net = [line for line in ax.get_lines() if line.get_linewidth() == 0.4]
    assert [line.get_color() for line in net] == ["tab:blue", "tab:orange"]
    # the polylines hold every segment of the net once (and its mirror image), nothing else
    segments = plotting.net_segments(discharge)
    assert len(segments["alpha"]) > 100 and len(segments["beta"]) > 100
    for line, (family, other) in zip(net, (("alpha", "beta"), ("beta", "alpha"))):
        yx = np.column_stack([line.get_xdata(), line.get_ydata()])
        ok = np.isfinite(yx).all(axis=1)
        joined = ok[1:] & ok[:-1]
        drawn = np.stack([yx[:-1][joined], yx[1:][joined]], axis=1)
        mirrored = segments[other] * np.array([-1.0, 1.0])
        expected = np.concatenate([segments[family], mirrored])
        assert len(drawn) == len(expected)
        key = lambda s: np.unique(np.round(s.reshape(len(s), -1), 12), axis=0)  # noqa: E731
        np.testing.assert_array_equal(key(drawn), key(expected))
        assert np.count_nonzero(~ok) < 0.2 * len(expected)  # polylines, not one per segment
    plt.close(ax.figure)
    thinned = plotting.net_segments(discharge, max_lines=5)
    assert len(thinned["alpha"]) < len(segments["alpha"])
    assert plotting.save_figures(discharge, tmp_path) == plotting.figure_names(discharge)
    assert all((tmp_path / name).stat().st_size > 10_000 for name in plotting.figure_names(discharge))


def test_stress_crosses_are_perpendicular_and_scaled_by_the_principal_stresses(discharge):
    import matplotlib.pyplot as plt

    ax = plotting.plot_stress(discharge, rows=10)
    major, minor = (c.get_segments() for c in ax.collections[:2])
    assert len(major) == len(minor) > 20
    major, minor = np.array(major), np.array(minor)
    d_major, d_minor = major[:, 1] - major[:, 0], minor[:, 1] - minor[:, 0]
    # same centre, perpendicular, length ratio (1 + sin phi) / (1 - sin phi) = 3 at phi = 30
    np.testing.assert_allclose(major.mean(axis=1), minor.mean(axis=1), atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", d_major, d_minor), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*d_major.T) / np.hypot(*d_minor.T), 3.0, rtol=1e-9)
    # lengths proportional to p: one scale for the whole figure
    centres = major.mean(axis=1)
    p, = export.CellInterpolator(discharge).sample(centres[:, 1], centres[:, 0], ("p",))
    ratio = np.hypot(*d_major.T) / p
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)
    plt.close(ax.figure)


def test_the_bucket_grid_lists_every_box_that_holds_a_point():
    """granflow._buckets: each point meets every box that contains it (long thin boxes across many
    buckets, boxes on the grid's edge), in ascending box order; points off the grid or not finite
    meet none."""
    from granflow._buckets import Buckets

    rng = np.random.default_rng(3)
    lo = rng.uniform(0.0, 1.0, (400, 2)) * np.array([1.0, 2.0])
    hi = lo + rng.uniform(0.0, 0.05, (400, 2))
    hi[:20, 0] = lo[:20, 0] + 0.9  # long thin boxes
    points = np.vstack([rng.uniform(-0.1, 1.1, (3000, 2)) * np.array([1.0, 2.0]), [[np.nan, 0.5]]])
    point, box = Buckets(lo, hi).pairs(points)
    assert np.all(np.diff(point) >= 0) and np.all(np.diff(box)[np.diff(point) == 0] > 0)
    listed = set(zip(point.tolist(), box.tolist()))
    inside = np.all((points[:, None, :] >= lo) & (points[:, None, :] <= hi), axis=2)
    holds = set(zip(*(a.tolist() for a in np.nonzero(inside))))
    assert len(holds) > 100 and holds <= listed
    assert len(points) - 1 not in point


def test_velocity_arrows_point_along_the_flow(discharge):
    import matplotlib.pyplot as plt

    ax = plotting.plot_velocity(discharge, rows=10)
    quiver = next(c for c in ax.collections if c.__class__.__name__ == "Quiver")
    u, v = quiver.V, quiver.U  # plotted as (v, u): horizontal, vertical
    assert np.all(u < 0.0)  # everything moves down in discharge
    np.testing.assert_allclose(np.hypot(u, v), 1.0, rtol=1e-12)  # direction arrows
    speeds = quiver.get_array()
    assert speeds.min() == pytest.approx(discharge.inputs["inlet_velocity"], rel=0.05)
    plt.close(ax.figure)


def test_wall_pressure_shows_the_references(discharge, filling):
    import matplotlib.pyplot as plt

    ax = plotting.plot_wall_pressure(discharge)
    curves = _lines_of(ax)
    labels = list(curves)
    assert len(labels) == 4
    assert labels[0].startswith("granflow") and "radial" in labels[1]
    assert "EN 1991-4" in labels[2] and "slice" in labels[3]
    en = curves[labels[2]]
    x = en.get_ydata()
    inp = discharge.inputs
    expected = design.en1991_hopper_discharge_pressure(
        x, x_top=discharge.summary["x_top"], theta_w=inp["theta_w"], phi=inp["phi"], phi_w=inp["phi_w"],
        unit_weight=inp["density"] * inp["g"], surcharge=inp["surcharge"])
    np.testing.assert_allclose(en.get_xdata(), expected.p_n / 1e3, rtol=1e-12)
    np.testing.assert_array_equal(curves[labels[0]].get_xdata(), discharge.wall["sigma_n"] / 1e3)
    plt.close(ax.figure)
    # no discharge references in the filling state
    ax = plotting.plot_wall_pressure(filling)
    assert len(_lines_of(ax)) == 1
    plt.close(ax.figure)


def test_a_warm_default_run_imports_only_what_it_uses(tmp_path):
    """A default run (after one that filled the caches) solves and writes its folder without
    scipy's solvers or spatial index (no ODE, points located in buckets); with ``--no-figures``
    without matplotlib too; the figures are drawn without pyplot."""
    code = ("import sys; from granflow.cli import main; assert main(sys.argv[1:]) == 0; "
            "print(sorted(m for m in ('matplotlib', 'matplotlib.pyplot', 'scipy.integrate', 'scipy.optimize', "
            "'scipy.interpolate', 'scipy.spatial') if m in sys.modules))")
    runs = {}
    for args in ([], [], ["--no-figures"]):  # the first fills the caches (the wall figure's radial field)
        out = subprocess.run([sys.executable, "-c", code, "hopper", "--resolution", "12", *args, "--out",
                              str(tmp_path / "run")], capture_output=True, text=True, check=True)
        runs[tuple(args)] = out.stdout.split("\n")[-2]
    assert runs == {(): "['matplotlib']", ("--no-figures",): "[]"}, runs


def test_help_does_not_import_the_plotting_stack():
    code = ("import sys, granflow.cli as c; c.build_parser().format_help(); import granflow.results; "
            "print(sorted(m for m in ('matplotlib', 'meshio', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
