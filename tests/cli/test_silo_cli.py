"""The silo on the command line: ``--bin-height``, ``--bin-state``, ``--top deep``, the switch's
stop and the sweep's columns."""

import csv
import json
import subprocess
import sys

from granflow.cli import main


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


def test_the_switch_prints_its_values_exits_1_and_writes_nothing(tmp_path):
    out = run("hopper", "--bin-height", "2", "--resolution", "8", "--out", str(tmp_path / "x"))
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granflow: stopped before the hopper: active bin over a passive")
    assert "--bin-state passive" in lines[0]
    assert "transition at x = 2.35585 m" in out.stdout and "ratio 5.99" in out.stdout
    assert not (tmp_path / "x").exists()
    out = run("hopper", "--bin-height", "2", "--resolution", "8", "--json", "--out", str(tmp_path / "x"))
    values = json.loads(out.stdout)
    assert out.returncode == 1 and values["status"] == 1 and values["transition"]["structure"] == "switch"
    assert not (tmp_path / "x").exists()


def test_the_passive_bin_under_a_flat_top_prints_its_lines_exits_1_and_writes_nothing(tmp_path):
    out = run("hopper", "--bin-height", "4", "--bin-state", "passive", "--resolution", "8", "--out", str(tmp_path / "x"))
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granflow: stopped before the hopper: passive bin under a flat")
    assert "7 stress discontinuities from the top corner, 3 of them reflected at the wall" in out.stdout
    assert not (tmp_path / "x").exists()
    out = run("hopper", "--bin-height", "4", "--bin-state", "passive", "--resolution", "8", "--json",
              "--out", str(tmp_path / "x"))
    values = json.loads(out.stdout)
    assert out.returncode == 1 and values["transition"]["structure"] == "crossing"
    wall = values["bin_wall"]
    assert len(wall["x"]) == len(wall["sigma_n"]) > 20 and wall["x"][-1] == values["transition"]["x"]
    assert not (tmp_path / "x").exists()


def test_a_filling_silo_writes_the_whole_wall(tmp_path):
    code = main(["hopper", "--bin-height", "2", "--state", "filling", "--resolution", "8", "--no-figures",
                 "--out", str(tmp_path / "silo")])
    assert code == 0
    summary = json.loads((tmp_path / "silo" / "summary.json").read_text())
    assert summary["inputs"]["bin_height"] == 2.0 and summary["bin"]["height"] == 2.0
    assert summary["transition"]["structure"] == "discontinuity"
    with open(tmp_path / "silo" / "wall.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[0]["s"]) == 0.0 and float(rows[0]["x"]) == summary["x_top"]


def test_a_sweep_over_bin_heights_tabulates_the_transition_ratio(tmp_path, capsys):
    code = main(["sweep", "--bin-height", "0,2", "--state", "filling", "--resolution", "6", "--jobs", "1",
                 "--out", str(tmp_path / "sw")])
    capsys.readouterr()
    assert code == 0
    with open(tmp_path / "sw" / "sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["bin_height"] for r in rows] == ["0.0", "2.0"]
    assert rows[0]["transition_ratio"] == "" and float(rows[1]["transition_ratio"]) > 1.0


def test_bin_inputs_without_effect_exit_2(tmp_path):
    for args in (["--bin-state", "passive"], ["--top", "deep"], ["--bin-height", "2", "--top", "radial"]):
        out = run("hopper", *args, "--resolution", "6", "--out", str(tmp_path / "x"))
        assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
