"""Tier 4: configuration files for ``granflow hopper`` (TOML, precedence, echo and round trip, errors)."""

import json
import subprocess
import sys
import time

import pytest

from granflow import config
from granflow.cli import main
from granflow.problem import TOPS, HopperProblem

# The radial top at a coarse net solves in a fraction of a second: enough to see the inputs used.
FAST = ["--top", "radial", "--resolution", "6", "--no-figures"]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


def hopper_json(capsys, *args):
    code = main(["hopper", *args, "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_option_table_matches_the_problem_layer():
    defaults = HopperProblem().inputs()
    assert set(config.PROBLEM_KEYS) == set(defaults)
    for option in config.HOPPER_OPTIONS:
        assert option.default == defaults[option.name], option.name
        assert isinstance(option.default, option.kind), option.name
    assert config.options_by_name(config.HOPPER_OPTIONS)["top"].choices == TOPS


def test_help_states_units_or_choices_for_every_option():
    out = run("hopper", "--help")
    assert out.returncode == 0
    text = " ".join(out.stdout.split())
    for option in config.HOPPER_OPTIONS:
        assert option.flag in text
        if option.kind is float:
            assert option.unit and option.unit in option.help_text(), option.name
    for unit in ("deg", "m,", "kg/m3", "m/s2", "Pa", "m/s"):
        assert unit in text


def test_help_is_fast():
    best = min(_time_help() for _ in range(3))
    assert best < 0.5, f"granflow --help took {best:.3f} s"


def _time_help():
    start = time.perf_counter()
    out = run("--help")
    assert out.returncode == 0 and "sweep" in out.stdout
    return time.perf_counter() - start


def test_config_file_values_are_used_and_the_command_line_wins(tmp_path, capsys):
    cfg = tmp_path / "case.toml"
    # (no surcharge: the radial top of FAST refuses one, it would have no effect)
    cfg.write_text('theta_w = 20\nphi_w = 8.5\ndensity = 1400.0\nstate = "discharge"\ninlet_velocity = 0.25\n'
                   f'out = "{(tmp_path / "from-file").as_posix()}"\n')
    summary = hopper_json(capsys, "--config", str(cfg), *FAST)
    inputs = summary["inputs"]
    assert inputs["theta_w"] == 20.0 and isinstance(inputs["theta_w"], float)  # a TOML integer is a number
    assert inputs["phi_w"] == 8.5 and inputs["inlet_velocity"] == 0.25 and inputs["density"] == 1400.0
    assert (tmp_path / "from-file" / "summary.json").is_file()  # output options come from the file too
    # a value given on the command line overrides the file, even when it equals the default
    summary = hopper_json(capsys, "--config", str(cfg), *FAST, "--theta-w", "23", "--out", str(tmp_path / "cli"))
    assert summary["inputs"]["theta_w"] == 23.0 and summary["inputs"]["phi_w"] == 8.5
    assert (tmp_path / "cli" / "summary.json").is_file()


def test_echoed_inputs_repeat_the_run(tmp_path, capsys):
    first = hopper_json(capsys, *FAST, "--phi-w", "7.25", "--density", "1234.5", "--out", str(tmp_path / "a"))
    # as TOML
    cfg = tmp_path / "again.toml"
    cfg.write_text(config.dumps(first["inputs"]))
    second = hopper_json(capsys, "--config", str(cfg), "--no-figures", "--out", str(tmp_path / "b"))
    assert second["inputs"] == first["inputs"]
    # straight from the results folder
    third = hopper_json(capsys, "--config", str(tmp_path / "a" / "summary.json"), "--no-figures",
                        "--out", str(tmp_path / "c"))
    assert third["inputs"] == first["inputs"]
    for key in ("nodes", "wall_sigma_n_max", "wall_sigma_n_mean", "discharge_rate"):
        assert second[key] == first[key] == third[key]


def test_dumps_round_trips_every_kind_of_value():
    import tomllib

    table = {"a": 0.1 + 0.2, "b": 3, "c": "x \"y\" \\ z", "d": True, "e": 1e-300, "f": float("inf")}
    assert tomllib.loads(config.dumps(table)) == table


@pytest.mark.parametrize(
    "text, expected",
    [
        ("thetaw = 23\n", "config key 'thetaw' is unknown; did you mean 'theta_w'? (valid keys: top, theta_w,"),
        ("[hopper]\ntheta_w = 23\n", "config key 'hopper' is unknown (a table"),
        ('theta_w = "23"\n', "config key 'theta_w' must be a number (deg, in (0, 90)), got '23' (string)"),
        ("theta_w = true\n", "config key 'theta_w' must be a number"),
        ("theta_w = [10, 20]\n", "config key 'theta_w' must be a number (deg, in (0, 90)), got array"),
        ("resolution = 8.0\n", "config key 'resolution' must be an integer (in [4, 4096]), got 8.0 (float)"),
        ("no_figures = 1\n", "config key 'no_figures' must be true or false, got 1 (integer)"),
        ('state = "full"\n', "config key 'state' must be one of discharge, filling, passive, active, got 'full'"),
        ('top = "round"\n', "config key 'top' must be one of flat, radial"),
        ("theta_w = \n", "is not valid TOML: Invalid value (at line 1, column"),
        ("theta_w = 23\ntheta_w = 24\n", "is not valid TOML: Cannot overwrite a value"),
        ("theta_w = 95\n", "theta_w: must lie in (0, 90) degrees, got 95"),
        ("outlet_width = 2.5\n", "outlet_width: must be narrower than top_width (2 m), got 2.5 m"),
        ("inlet_velocity = 0\n", "inlet_velocity: must lie in (0, 100] m/s, got 0"),
        ("surcharge = -1\n", "surcharge: must lie in [0, 1e+08] Pa, got -1"),
        ("phi_w = nan\n", "phi_w: must be a finite number"),
    ],
)
def test_bad_config_exits_2_with_one_line(text, expected, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    code = main(["hopper", "--config", str(cfg), "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granflow: error: ") and expected in lines[0], err
    assert not (tmp_path / "x").exists()


def test_unreadable_config_and_a_subprocess_error(tmp_path):
    out = run("hopper", "--config", str(tmp_path / "missing.toml"))
    assert out.returncode == 2
    assert out.stderr.strip() == (f"granflow: error: config file {str(tmp_path / 'missing.toml')!r} cannot be read: "
                                  "No such file or directory")
    cfg = tmp_path / "bad.toml"
    cfg.write_text("phi_w = 11.5\nthetaw = 23\n")
    out = run("hopper", "--config", str(cfg))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert "config key 'thetaw' is unknown" in out.stderr and "theta_w" in out.stderr


def test_a_json_config_that_is_not_a_summary_is_a_plain_table(tmp_path, capsys):
    cfg = tmp_path / "case.json"
    cfg.write_text(json.dumps({"phi_w": 6.0, "top": "radial", "resolution": 6}))
    summary = hopper_json(capsys, "--config", str(cfg), "--no-figures", "--out", str(tmp_path / "r"))
    assert summary["inputs"]["phi_w"] == 6.0
    cfg.write_text("[1, 2]")
    assert main(["hopper", "--config", str(cfg)]) == 2
    assert "must hold a JSON object" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, expected",
    [
        (["hopper", "--theta-w", "abc"], "granflow: error: argument --theta-w: must be a number (deg, in (0, 90)), got 'abc'"),
        (["hopper", "--resolution", "8.5"], "granflow: error: argument --resolution: must be an integer (in [4, 4096]), got '8.5'"),
        (["hopper", "--state", "full"], "granflow: error: argument --state: invalid choice: 'full'"),
        (["sweep", "--jobs", "two"], "granflow: error: argument --jobs: must be an integer (>= 1), got 'two'"),
    ],
)
def test_command_line_type_errors_name_the_valid_values(args, expected, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    err = capsys.readouterr().err
    assert info.value.code == 2 and len(err.strip().splitlines()) == 1 and err.startswith(expected), err
