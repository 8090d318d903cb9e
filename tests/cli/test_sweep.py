"""Tier 4: ``granflow sweep`` (values, grid, folders, sweep.csv, overlay, failures, reruns, processes, dask)."""

import csv
import json
import math
import subprocess
import sys

import pytest

from granflow import config
from granflow.cli import main
from granflow.errors import ConfigError
from granflow.sweep import RESULT_COLUMNS, build_cases, parse_values

OPTIONS = config.options_by_name(config.HOPPER_OPTIONS)
OPTIONS_SWEEP = config.options_by_name(config.SWEEP_RUN_OPTIONS)
# radial top, coarse net: each case solves in well under a second
FAST = ["--top", "radial", "--resolution", "6"]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# --------------------------------------------------------------------------------------------
# values


@pytest.mark.parametrize(
    "name, text, expected",
    [
        ("phi_w", "5,11.5,20", [5.0, 11.5, 20.0]),
        ("phi_w", "11.5", [11.5]),
        ("theta_w", "10:30:5", [10.0, 15.0, 20.0, 25.0, 30.0]),
        ("theta_w", "10:30:7", [10.0, 17.0, 24.0]),  # stop off the grid: not included
        ("surcharge", "0.1:0.3:0.1", [0.1, 0.2, 0.3]),  # stop on the grid to round-off: included, exact
        ("surcharge", "0:1:0.1", [round(0.1 * i, 12) for i in range(11)]),
        ("theta_w", "30:10:-10", [30.0, 20.0, 10.0]),
        ("theta_w", "20:20:5", [20.0]),
        ("phi_w", "5, 10:20:5 ,10", [5.0, 10.0, 15.0, 20.0]),  # mixed, repeated value kept once
        ("resolution", "8:16:4", [8, 12, 16]),
        ("state", "discharge,filling", ["discharge", "filling"]),
    ],
)
def test_sweep_values(name, text, expected):
    values = parse_values(OPTIONS[name], text)
    assert values == expected
    assert all(type(v) is OPTIONS[name].kind for v in values)


@pytest.mark.parametrize(
    "name, text, reason",
    [
        ("phi_w", "5,,6", "an empty item"),
        ("phi_w", "5;6", "'5;6' is not a number"),
        ("phi_w", "1:5", "needs start:stop:step"),
        ("phi_w", "1:5:0", "has step 0"),
        ("phi_w", "5:1:1", "leads away from its stop"),
        ("phi_w", "0:1:1e-9", "more than 10000"),
        ("phi_w", "nan", "is not finite"),
        ("resolution", "8.5", "'8.5' is not an integer"),
        ("state", "discharge,full", "'full' is not one of"),
        ("top", "flat:radial:1", "a range 'flat:radial:1' of a text option"),
    ],
)
def test_bad_sweep_values(name, text, reason):
    with pytest.raises(ConfigError) as info:
        parse_values(OPTIONS[name], text)
    message = str(info.value)
    assert message.startswith(f"{OPTIONS[name].flag}: bad sweep value {text!r} (") and reason in message
    assert "start:stop:step" in message and info.value.name == name


def test_grid_is_the_cartesian_product_with_named_folders():
    cases = build_cases({"theta_w": 23.0, "phi_w": 11.5}, {"phi_w": [5.0, 11.5], "theta_w": [10.0, 23.0, 30.0]})
    assert len(cases) == 6
    assert [c.name for c in cases[:3]] == ["phi_w=5,theta_w=10", "phi_w=11.5,theta_w=10", "phi_w=5,theta_w=23"]
    assert {(c.inputs["theta_w"], c.inputs["phi_w"]) for c in cases} == {(t, p) for t in (10, 23, 30) for p in (5, 11.5)}
    assert build_cases({"theta_w": 23.0}, {})[0].name == "case"


# --------------------------------------------------------------------------------------------
# whole sweeps


def test_sweep_in_process_writes_cases_table_and_overlay(tmp_path, capsys):
    out = tmp_path / "sw"
    # phi_w = 25 cannot be run with a radial top (the arc is characteristic): a failed case
    code = main(["sweep", *FAST, "--phi-w", "5,11.5,25", "--theta-w", "20,23", "--jobs", "1", "--keep", "all",
                 "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0
    assert "6 case(s): 4 ok, 2 failed; ran 6, skipped 0 finished" in text
    assert "case phi_w=25,resolution=6,theta_w=20,top=radial failed: CharacteristicCurveError:" in text
    rows = read_csv(out / "sweep.csv")
    with open(out / "sweep.csv", newline="") as fh:
        header = next(csv.reader(fh))
    assert header == ["phi_w", "resolution", "theta_w", "top", *RESULT_COLUMNS]
    assert len(rows) == 6
    for row in rows:
        name = f"phi_w={row['phi_w'].removesuffix('.0')},resolution=6,theta_w={row['theta_w'].removesuffix('.0')},top=radial"
        folder = out / name
        if row["phi_w"] == "25.0":
            assert row["status"].startswith("CharacteristicCurveError: the data curve is characteristic")
            assert row["wall_sigma_n_max"] == "" and float(row["runtime_s"]) > 0
            assert not folder.exists()
            continue
        assert row["status"] == "ok"
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["inputs"]["phi_w"] == float(row["phi_w"]) and summary["inputs"]["theta_w"] == float(row["theta_w"])
        assert float(row["wall_sigma_n_max"]) == summary["wall_sigma_n_max"]
        assert float(row["wall_sigma_n_mean"]) == summary["wall_sigma_n_mean"]
        assert float(row["discharge_rate"]) == summary["discharge_rate"] > 0
        assert float(row["runtime_s"]) == summary["runtime_s"]
        assert int(row["n_discontinuities"]) == len(summary["discontinuities"]) == 0
        # wall_sigma_n_mean is the mean over the wall length, top corner to outlet
        wall = read_csv(folder / "wall.csv")
        s = [float(w["s"]) for w in wall]
        sig = [float(w["sigma_n"]) for w in wall]
        integral = sum(0.5 * (a + b) * (s1 - s0) for a, b, s0, s1 in zip(sig, sig[1:], s, s[1:]))
        assert math.isclose(integral / (s[-1] - s[0]), summary["wall_sigma_n_mean"], rel_tol=1e-12)
        assert (folder / "wall_pressure.png").is_file()  # the normal results of granflow hopper
    assert (out / "sweep_wall_pressure.png").stat().st_size > 10_000


def test_interrupted_sweep_rerun_recomputes_only_the_unfinished_cases(tmp_path, capsys):
    out = tmp_path / "sw"
    args = ["sweep", *FAST, "--phi-w", "4,8,12", "--jobs", "1", "--no-figures", "--no-overlay", "--out", str(out)]
    assert main(args) == 0
    capsys.readouterr()
    folders = {p.name: p for p in out.iterdir() if p.is_dir()}
    assert len(folders) == 3 and not (out / "sweep_wall_pressure.png").exists()
    mtimes = {name: (p / "summary.json").stat().st_mtime_ns for name, p in folders.items()}
    lost, gone = "phi_w=4,resolution=6,top=radial", "phi_w=8,resolution=6,top=radial"
    # as if killed before the folder was complete: its hidden staging folder, without summary.json
    (folders[lost] / "summary.json").unlink()
    (folders[lost] / ".granflow").write_text("granflow staging folder: pid 999999999 host nowhere\n")
    folders[lost].rename(out / f".{lost}.granflow-staging-abcd1234")
    for f in folders[gone].iterdir():
        f.unlink()
    folders[gone].rmdir()
    (out / "sweep.csv").unlink()
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "skipping 1 finished case(s)" in text and "running 2 of 3 case(s) in this process" in text
    assert "3 case(s): 3 ok, 0 failed; ran 2, skipped 1 finished" in text
    for name, p in folders.items():
        changed = (p / "summary.json").stat().st_mtime_ns != mtimes[name]
        assert changed == (name in (lost, gone)), name
    assert [r["status"] for r in read_csv(out / "sweep.csv")] == ["ok"] * 3
    assert sorted(p.name for p in out.iterdir()) == sorted([*folders, "sweep.csv"])  # the staging folder removed
    # a finished case with other inputs (here the inlet velocity) is not taken for this one
    assert main(args + ["--inlet-velocity", "0.2"]) == 0
    assert "ran 3, skipped 0 finished" in capsys.readouterr().out


FULL_FOLDER = {"summary.json", "wall.csv", "field.npz", "field.vtu", "report.html"}  # radial top: no lines, no disc.vtu


@pytest.mark.parametrize("keep, files", [
    ("summary", {"summary.json"}),
    ("tables", {"summary.json", "wall.csv"}),
    ("all", FULL_FOLDER | {"mesh.png", "stress.png", "velocity.png", "wall_pressure.png"}),
    (None, {"summary.json", "wall.csv"}),  # the default: tables
])
def test_keep_chooses_the_files_of_each_case_folder(keep, files, tmp_path, capsys):
    from granflow.outdir import is_results_folder

    out = tmp_path / "sw"
    args = ["sweep", *FAST, "--phi-w", "5,10", "--jobs", "1", "--out", str(out)]
    assert main(args + (["--keep", keep] if keep else [])) == 0
    text = capsys.readouterr().out
    words = {"summary": "keeping summary.json,", "all": "keeping every file,"}.get(keep, "keeping summary.json and wall.csv,")
    assert text.startswith("estimated disk use: ") and words in text.splitlines()[0]
    cases = sorted(p for p in out.iterdir() if p.is_dir())
    assert len(cases) == 2
    for folder in cases:
        assert {p.name for p in folder.iterdir()} == files, folder.name
        assert is_results_folder(folder)  # summary.json with granflow_version: replaceable on a rerun
    assert [r["status"] for r in read_csv(out / "sweep.csv")] == ["ok", "ok"]
    # the overlay is drawn from the cases' wall.csv: not with --keep summary, which says so
    assert (out / "sweep_wall_pressure.png").is_file() == (keep != "summary")
    if keep == "summary":
        assert "sweep_wall_pressure.png not drawn: the case folders keep no wall.csv (--keep summary)" in text
        assert "wall pressures drawn" not in text


def test_a_lean_case_writes_no_field_files_at_all(tmp_path, monkeypatch):
    """keep summary or tables: the fields, ParaView files and figures are never written (not
    written and then deleted)."""
    import numpy as np

    from granflow import export, plotting, sweep

    def forbidden(*args, **kwargs):
        raise AssertionError("written although the case keeps the tables only")

    for target, name in ((np, "savez"), (export, "write_vtu"), (export, "net_mesh"), (plotting, "save_figures")):
        monkeypatch.setattr(target, name, forbidden)
    inputs = {"top": "radial", "resolution": 6, "phi_w": 5.0}
    for keep in ("summary", "tables"):
        row = sweep.case_row(inputs, str(tmp_path / keep), figures=True, keep=keep)
        assert row["status"] == "ok", row
    assert {p.name for p in (tmp_path / "tables").iterdir()} == {"summary.json", "wall.csv"}
    assert sweep.case_row(inputs, str(tmp_path / "all"), keep="all")["status"].startswith("AssertionError")


def test_a_rerun_that_keeps_more_recomputes_the_cases(tmp_path, capsys):
    out = tmp_path / "sw"
    args = ["sweep", *FAST, "--phi-w", "5,10", "--jobs", "1", "--no-overlay", "--no-figures", "--out", str(out)]
    assert main(args + ["--keep", "summary"]) == 0
    assert main(args) == 0  # tables: wall.csv is missing, so the cases are not finished
    assert "ran 2, skipped 0 finished" in capsys.readouterr().out
    assert main(args + ["--keep", "summary"]) == 0  # keeping less: the folders are finished as they are
    assert "ran 0, skipped 2 finished" in capsys.readouterr().out
    assert main(args + ["--keep", "all"]) == 0
    assert "ran 2, skipped 0 finished" in capsys.readouterr().out
    for folder in (p for p in out.iterdir() if p.is_dir()):
        assert {p.name for p in folder.iterdir()} == FULL_FOLDER


def test_a_bad_keep_is_refused_naming_keep(tmp_path, capsys):
    from granflow.errors import ParameterError
    from granflow.results import KEEP
    from granflow.sweep import run_sweep

    assert OPTIONS_SWEEP["keep"].choices == tuple(KEEP)
    cases = build_cases({"top": "radial", "resolution": 6}, {"phi_w": [5.0]})
    with pytest.raises(ParameterError) as info:
        run_sweep(cases, tmp_path / "api", keep="fields")
    assert info.value.name == "keep" and "summary, tables, all" in str(info.value)
    assert not (tmp_path / "api").exists()
    with pytest.raises(SystemExit) as exit_info:  # argparse's choices: exit status 2
        main(["sweep", *FAST, "--keep", "fields", "--out", str(tmp_path / "cli")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--keep" in err[0] and "'summary', 'tables', 'all'" in err[0]
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('keep = "fields"\n')
    assert main(["sweep", *FAST, "--config", str(cfg), "--out", str(tmp_path / "cfg")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["granflow: error: config key 'keep' must be one of summary, tables, all, got 'fields'"]
    cfg.write_text('keep = "summary"\njobs = 1\nphi_w = [5]\n')
    assert main(["sweep", *FAST, "--config", str(cfg), "--no-overlay", "--out", str(tmp_path / "cfg")]) == 0
    assert {p.name for p in (tmp_path / "cfg" / "phi_w=5,resolution=6,top=radial").iterdir()} == {"summary.json"}
    assert not (tmp_path / "cli").exists() and not list((tmp_path / "cfg").glob("*.toml"))


def test_a_lean_folder_is_not_loaded_as_a_full_result(tmp_path):
    import granflow
    from granflow.errors import GranflowError

    folder = granflow.save(granflow.solve_hopper(top="radial", resolution=6, phi_w=5.0), tmp_path / "c", keep="tables")
    with pytest.raises(GranflowError, match="holds no field.npz"):
        granflow.load(folder)


def test_sweep_config_file_and_command_line(tmp_path, capsys):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('top = "radial"\nresolution = 6\nphi_w = [5, 10]\ntheta_w = "20:25:5"\nno_figures = true\n'
                   f'out = "{(tmp_path / "sw").as_posix()}"\njobs = 1\n')
    assert main(["sweep", "--config", str(cfg), "--phi-w", "7"]) == 0  # the command line replaces phi_w's list
    assert "2 case(s): 2 ok" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "sw").iterdir() if p.is_dir()) == [
        "phi_w=7,resolution=6,theta_w=20,top=radial", "phi_w=7,resolution=6,theta_w=25,top=radial"]
    assert not (tmp_path / "sw" / "phi_w=7,resolution=6,theta_w=20,top=radial" / "mesh.png").exists()


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--phi-w", "5,,6"], "granflow: error: --phi-w: bad sweep value '5,,6' (an empty item)"),
        (["--theta-w", "10:30"], "--theta-w: bad sweep value '10:30' (the range '10:30' needs start:stop:step)"),
        (["--outlet-width", "0.2,3"], "outlet_width: must be narrower than top_width (2 m), got 3 m (case outlet_width=3)"),
        (["--phi", "20,95"], "phi: must lie in (0, 90) degrees, got 95 (case phi=95)"),
        (["--jobs", "0"], "jobs: must be an integer >= 1, got 0"),
    ],
)
def test_bad_sweep_input_exits_2_with_one_line(args, expected, tmp_path, capsys):
    code = main(["sweep", *args, "--out", str(tmp_path / "sw")])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], err
    assert not (tmp_path / "sw").exists()


@pytest.mark.parametrize(
    "text, expected",
    [
        ("phi_w = []\n", "config key 'phi_w' is an empty array"),
        ('phi_w = [5, "x"]\n', "each value of config key 'phi_w' must be a number (deg, in [0, 90)), got 'x' (string)"),
        ('phi_w = "5:1:1"\n', "config key 'phi_w': bad sweep value '5:1:1' (the step of '5:1:1' leads away"),
        ("json = true\n", "config key 'json' is unknown"),
        ('jobs = "2"\n', "config key 'jobs' must be an integer"),
    ],
)
def test_bad_sweep_config_exits_2(text, expected, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["sweep", "--config", str(cfg), "--out", str(tmp_path / "sw")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and expected in err, err


def test_sweep_in_parallel_processes_as_a_subprocess(tmp_path):
    out = run("sweep", *FAST, "--phi-w", "5,10", "--jobs", "2", "--no-figures", "--out", "sw", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "running 2 of 2 case(s) in 2 processes" in out.stdout
    rows = read_csv(tmp_path / "sw" / "sweep.csv")
    assert [(r["phi_w"], r["status"]) for r in rows] == [("5.0", "ok"), ("10.0", "ok")]
    assert (tmp_path / "sw" / "sweep_wall_pressure.png").is_file()
    assert out.stderr == ""  # no progress bar when the output is not a terminal


def test_sweep_on_a_dask_cluster(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        code = main(["sweep", *FAST, "--phi-w", "5,10", "--no-figures", "--no-overlay",
                     "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "sw")])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert f"running 2 of 2 case(s) on the dask cluster at {cluster.scheduler_address}" in out.out
    assert [r["status"] for r in read_csv(tmp_path / "sw" / "sweep.csv")] == ["ok", "ok"]


def test_fully_rough_cases_get_a_notice(tmp_path, capsys):
    # the radial top cannot carry a fully rough wall (the arc is then characteristic): two failed cases
    assert main(["sweep", *FAST, "--phi-w", "30,35", "--jobs", "1", "--no-figures", "--no-overlay",
                 "--out", str(tmp_path / "sw")]) == 0
    err = capsys.readouterr().err
    assert err.startswith("granflow: notice: 2 case(s) with phi_w >= phi: the wall is fully rough")


def test_worker_processes_start_with_single_threaded_numerics(monkeypatch):
    import os

    from granflow import sweep

    environment = {"OMP_NUM_THREADS": "3"}  # the user's choice is kept
    monkeypatch.setattr(os, "environ", environment)
    sweep._one_thread_per_worker()
    assert environment == {"OMP_NUM_THREADS": "3", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@pytest.mark.slow
def test_the_documented_figure_7_command_runs(tmp_path):
    """The reference paper's figure 7, exactly as docs/sweeps.md gives it (default resolution)."""
    import re
    import shlex
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "sweeps.md").read_text()
    command = re.search(r"^granflow sweep --theta-w 13 .*$", page, flags=re.M).group(0)
    args = shlex.split(command)[1:]
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rows = read_csv(tmp_path / args[args.index("--out") + 1] / "sweep.csv")
    assert len(rows) >= 3 and all(r["status"] == "ok" for r in rows)
    # more wall friction, less wall pressure (the paper's observation)
    means = [float(r["wall_sigma_n_mean"]) for r in sorted(rows, key=lambda r: float(r["phi_w"]))]
    assert all(a > b for a, b in zip(means, means[1:]))
