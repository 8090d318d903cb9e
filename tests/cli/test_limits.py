"""Limits checked before the work starts (issue 12): memory of a run, size and disk of a sweep,
inputs that would have no effect, absurd magnitudes, output files, and the command line's
one-line errors for them.  Each refusal: status 2, one line naming the parameter, nothing
computed or written."""

import json
import math
import os
import subprocess
import sys
import time

import pytest

import granflow
from granflow import limits
from granflow.cli import main
from granflow.errors import ParameterError
from granflow.problem import HopperProblem

QUICK = ["--top", "radial", "--resolution", "6", "--no-figures"]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


def one_error_line(capsys, name):
    """The one line of a refusal, which names the parameter first."""
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"granflow: error: {name}: "), lines[0]
    return lines[0]


# --------------------------------------------------------------------------------------------
# memory of a run


def test_a_run_that_cannot_fit_in_memory_is_refused_before_solving(tmp_path, capsys):
    start = time.perf_counter()
    assert main(["hopper", "--resolution", "4096", "--out", str(tmp_path / "x")]) == 2
    line = one_error_line(capsys, "resolution")
    assert time.perf_counter() - start < 30.0  # a pre-solve at resolution 12, not the run
    assert "needs about" in line and "of memory" in line and "the largest resolution that fits on this machine is" in line
    assert not (tmp_path / "x").exists()
    with pytest.raises(ParameterError, match="^resolution: 4096 needs about") as info:
        granflow.solve_hopper(resolution=4096)  # the Python API refuses it too, before allocating
    assert info.value.name == "resolution"


def test_the_largest_resolution_named_is_the_largest_that_passes(monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 2 * 10**9)
    problem = HopperProblem(resolution=400)
    with pytest.raises(ParameterError) as info:
        limits.check_memory(problem, write=True)
    fits = int(info.value.detail.split("fits on this machine is ")[1].split()[0])
    per_n2 = limits.nodes_per_n2(problem)
    default = granflow.solve_hopper(resolution=12).summary["nodes"]
    assert default / 144 == pytest.approx(per_n2)  # the default case at resolution 12
    limits.check_memory(HopperProblem(resolution=fits), write=True, per_n2=per_n2)
    with pytest.raises(ParameterError):
        limits.check_memory(HopperProblem(resolution=fits + 1), write=True, per_n2=per_n2)
    monkeypatch.setenv("GRANFLOW_MEMORY_CHECK", "0")  # the documented escape hatch
    limits.check_memory(problem, write=True)


def test_the_memory_model_is_from_above(tmp_path):
    """The estimate of a run that solves and writes its folder is at least its measured peak
    (the resident set's high-water mark less the resident set before the solve; measured 744
    bytes/node at resolution 48 with the fixed part, against the model's 300 MiB + 400
    bytes/node).  The high-water mark is reset first (Linux ``/proc/self/clear_refs``): a
    compilation of the kernels in the warm-up would otherwise hide the run's peak under its own."""
    if not os.path.exists("/proc/self/clear_refs"):
        pytest.skip("resetting the peak resident set needs Linux's /proc/self/clear_refs")
    code = (
        "import json, sys\n"
        "import granflow\n"
        "from granflow import limits\n"
        "from granflow.problem import HopperProblem\n"
        "def status(key):\n"
        "    with open('/proc/self/status') as fh:\n"
        "        return next(int(line.split()[1]) * 1024 for line in fh if line.startswith(key))\n"
        "granflow.solve_hopper(resolution=6)\n"  # imports and kernels loaded, as before a run
        "with open('/proc/self/clear_refs', 'w') as fh:\n"
        "    fh.write('5')\n"  # reset the high-water mark VmHWM to the current resident set
        "before = status('VmRSS:')\n"
        "problem = HopperProblem(resolution=48)\n"
        "result = granflow.solve_hopper(problem)\n"
        "granflow.save(result, sys.argv[1], figures=True)\n"
        "peak = status('VmHWM:')\n"
        "model = limits.memory_needed(problem, True, limits.nodes_per_n2(problem))\n"
        "print(json.dumps({'grown': peak - before, 'model': model, 'nodes': result.summary['nodes']}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "x")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    assert got["nodes"] > 400_000 and 100e6 < got["grown"] <= got["model"], got


def test_available_memory_is_read():
    available = limits.available_memory()
    assert available is not None and available > 0


# --------------------------------------------------------------------------------------------
# sweeps: number of cases and disk


def test_a_sweep_of_millions_of_cases_is_refused_in_one_line(tmp_path, capsys):
    start = time.perf_counter()
    assert main(["sweep", "--phi-w", "0:30:0.01", "--theta-w", "10:40:0.01", "--out", str(tmp_path / "s")]) == 2
    line = one_error_line(capsys, "max_cases")
    assert time.perf_counter() - start < 5.0
    assert "the sweep has 9006001 cases, more than --max-cases 10000; give fewer values, or --max-cases 9006001" in line
    assert not (tmp_path / "s").exists()
    assert main(["sweep", *QUICK, "--phi-w", "5,10,15", "--max-cases", "2", "--out", str(tmp_path / "s")]) == 2
    assert "more than --max-cases 2 (default 10000)" in one_error_line(capsys, "max_cases")


def test_a_sweep_prints_its_disk_estimate_and_refuses_one_that_does_not_fit(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "free_disk", lambda folder: 10_000)
    assert main(["sweep", *QUICK, "--phi-w", "5,10", "--jobs", "1", "--out", str(tmp_path / "s")]) == 2
    captured = capsys.readouterr()
    assert captured.out.startswith("estimated disk use: ") and "for 2 case(s)" in captured.out
    assert len(captured.out.strip().splitlines()) == 1
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granflow: error: out: the sweep needs about ")
    assert not (tmp_path / "s").exists()


def _disk_use(folder):
    """The bytes of the folder's files and the folder, or the blocks they take on disk if more."""
    entries = [folder, *folder.iterdir()]
    return max(sum(p.stat().st_size for p in entries), sum(p.stat().st_blocks * 512 for p in entries))


@pytest.mark.parametrize("keep, figures", [("summary", False), ("tables", False), ("all", False), ("all", True)])
def test_the_disk_estimate_of_a_case_is_from_above(tmp_path, keep, figures):
    """What each --keep writes, against its estimate: the default case within 30 %, the
    radial top (no lines, a short wall) and the filling state from above and within 2x."""
    for inputs, factor in (({}, 1.3), ({"top": "radial"}, 2.0), ({"state": "filling", "surcharge": 1000.0}, 2.0)):
        problem = HopperProblem.from_inputs(resolution=12, **inputs)
        folder = granflow.save(granflow.solve_hopper(problem), tmp_path / f"x{len(inputs)}{keep}{figures}",
                               figures=figures, keep=keep)
        written = _disk_use(folder)
        found, measured = limits.sweep_sample([problem])
        estimate = limits.sweep_disk_bytes([problem], figures, found, keep)
        assert measured and written <= estimate < factor * written, (inputs, written, estimate)


def test_the_disk_estimate_scales_with_the_resolution_as_what_is_kept(tmp_path):
    """summary.json does not grow with the resolution, wall.csv like it, the fields like its
    square: the estimates at resolution 24 from the sample at 12 are from above and close."""
    problem = HopperProblem(resolution=24)
    result = granflow.solve_hopper(problem)
    found, _ = limits.sweep_sample([problem])  # pre-solved at 12
    for keep in ("summary", "tables", "all"):
        folder = granflow.save(result, tmp_path / keep, figures=False, keep=keep)
        written = _disk_use(folder)
        estimate = limits.case_disk_bytes(problem, False, found, keep)
        assert written <= estimate < 1.3 * written, (keep, written, estimate)


def test_the_disk_line_says_what_is_kept(tmp_path, capsys):
    problems = [HopperProblem.from_inputs(top="radial", resolution=6, phi_w=w) for w in (5.0, 10.0)]
    lines = []
    for keep in ("summary", "tables", "all"):
        need = limits.check_sweep(problems, tmp_path, figures=True, workers=1, echo=lines.append, keep=keep)
        assert need == limits.sweep_disk_bytes(problems, True, limits.sweep_sample(problems)[0], keep)
    assert "keeping summary.json," in lines[0] and "keeping summary.json and wall.csv," in lines[1]
    assert "keeping every file," in lines[2]
    sizes = [limits.sweep_disk_bytes(problems, True, limits.sweep_sample(problems)[0], k) for k in limits.KEEP_WORDS]
    assert sizes[0] == 2 * 2 * limits.DISK_BLOCK  # each case: its folder and a block of summary.json
    assert sizes[0] < sizes[1] < 5 * sizes[0] and sizes[2] > 2 * limits.DISK_BYTES_FIGURES


# --------------------------------------------------------------------------------------------
# inputs that would have no effect


def test_a_surcharge_on_the_radial_top_is_refused(tmp_path, capsys):
    assert main(["hopper", "--top", "radial", "--surcharge", "5000", "--out", str(tmp_path / "x")]) == 2
    line = one_error_line(capsys, "surcharge")
    assert "the radial top carries the radial field, not a surcharge" in line
    assert main(["sweep", "--top", "radial", "--surcharge", "0,5000", "--out", str(tmp_path / "s")]) == 2
    assert one_error_line(capsys, "surcharge").endswith("(case surcharge=5000,top=radial)")
    assert not (tmp_path / "x").exists() and not (tmp_path / "s").exists()
    with pytest.raises(ParameterError, match="^state: the radial top exists for the discharge state only"):
        HopperProblem(top="radial", state="filling")  # refused when the problem is built, as before a sweep
    with pytest.raises(ParameterError, match="^density: the radial top's field"):
        HopperProblem(top="radial", material=granflow.Material(density=0.0))


def test_an_inlet_velocity_in_the_filling_state_is_refused(tmp_path, capsys):
    assert main(["hopper", "--state", "filling", "--inlet-velocity", "0.3", "--out", str(tmp_path / "x")]) == 2
    assert "the filling state is at rest" in one_error_line(capsys, "inlet_velocity")
    HopperProblem(state="filling")  # the default is accepted (summary.json says no velocity was computed)


# --------------------------------------------------------------------------------------------
# absurd magnitudes and angles at their limits


@pytest.mark.parametrize("option, value, shown", [
    ("--surcharge", "1e308", "must lie in [0, 1e+08] Pa, got 1e+308"),
    ("--density", "1e9", "must lie in [0, 30000] kg/m^3, got 1e+09"),
    ("--g", "1e6", "must lie in [0, 10000] m/s^2, got 1e+06"),
    ("--inlet-velocity", "1e5", "must lie in (0, 100] m/s, got 100000"),
    ("--top-width", "5000", "must lie in (0, 1000] m, got 5000"),
])
def test_absurd_magnitudes_are_refused_with_their_range(option, value, shown, tmp_path, capsys):
    assert main(["hopper", option, value, "--out", str(tmp_path / "x")]) == 2
    assert one_error_line(capsys, option[2:].replace("-", "_")).endswith(shown)


@pytest.mark.parametrize("args", [["--theta-w", "89.9"], ["--phi", "89.9"], ["--phi-w", "89.9"],
                                  ["--phi", "89.9", "--phi-w", "89.8"], ["--theta-w", "89.9", "--top", "radial"],
                                  ["--phi", "0.001"]])
def test_angles_at_their_limits_solve_or_stop_in_one_line(args, tmp_path):
    out = run("hopper", *args, "--resolution", "6", "--no-figures", "--out", str(tmp_path / "x"))
    lines = [line for line in out.stderr.strip().splitlines() if not line.startswith("granflow: notice:")]
    if out.returncode == 0:
        # (a fully rough wall at resolution 6 says its velocity loses mass: granflow.silo.assemble)
        lines = [line for line in lines if not line.startswith("granflow: warning: the velocity field does not "
                                                               "conserve mass")]
        assert lines == [] and (tmp_path / "x" / "summary.json").is_file()
    else:
        assert out.returncode == 1 and len(lines) == 1, out.stderr
        assert lines[0].startswith(("granflow: numerical failure: ", "granflow: physical limit: "))


# --------------------------------------------------------------------------------------------
# output files checked before computing


def test_massflow_chart_into_a_folder_fails_fast(tmp_path, capsys):
    start = time.perf_counter()
    assert main(["massflow", "--chart", "--out", str(tmp_path)]) == 2
    assert "is a folder; give the name of a file to write" in one_error_line(capsys, "out")
    assert main(["massflow", "--chart", "--out", str(tmp_path / "missing" / "chart.png")]) == 2
    assert "does not exist" in one_error_line(capsys, "out")
    assert time.perf_counter() - start < 5.0


def test_radial_profile_into_a_folder_fails_before_the_field(tmp_path, capsys, monkeypatch):
    def no_field(*args, **kwargs):
        raise AssertionError("the field was computed")

    monkeypatch.setattr("granflow.exact.radial_field", no_field)
    assert main(["radial", "--profile", str(tmp_path)]) == 2
    assert "is a folder" in one_error_line(capsys, "profile")


# --------------------------------------------------------------------------------------------
# sweep values, radial notices and names


def test_a_negative_looking_sweep_list_is_read_and_range_checked(tmp_path, capsys):
    for args in (["--phi-w", "-5,5"], ["--phi-w=-5,5"]):
        assert main(["sweep", *args, "--out", str(tmp_path / "s")]) == 2
        line = one_error_line(capsys, "phi_w")
        assert line == "granflow: error: phi_w: must lie in [0, 90) degrees, got -5 (case phi_w=-5)"
    assert main(["hopper", "--phi", "-1e-9", "--out", str(tmp_path / "x")]) == 2
    assert one_error_line(capsys, "phi").endswith("must lie in (0, 90) degrees, got -1e-09")


def test_a_sweep_error_names_the_parameter_once(tmp_path, capsys):
    assert main(["sweep", "--phi-w", "95", "--out", str(tmp_path / "s")]) == 2
    line = one_error_line(capsys, "phi_w")
    assert line.count("phi_w") == 2 and line.endswith("(case phi_w=95)")  # the name, and the case's folder


def test_radial_gives_the_fully_rough_notice_of_hopper():
    out = run("radial", "--phi-w", "40")
    assert out.returncode == 0, out.stderr
    assert out.stderr.strip().splitlines() == [
        "granflow: notice: phi_w = 40 >= phi = 30: the wall is fully rough (phi_w is replaced by phi: wall shear = "
        "sigma_n tan(phi), the material shears along the wall)"]


def test_radial_without_a_wedge_field_names_phi(capsys):
    assert main(["radial", "--phi", "1e-9", "--phi-w", "0"]) == 2
    line = one_error_line(capsys, "phi")
    assert "no radial stress field for theta_w = 23 deg, phi = 1e-09 deg" in line
    # a cone's field ends at the critical half-angle: there it is theta_w
    assert main(["radial", "--geometry", "conical", "--theta-w", "50"]) == 2
    assert "granflow massflow" in one_error_line(capsys, "theta_w")


def test_a_sweep_whose_parallel_cases_cannot_fit_in_memory_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 10**9)
    args = ["sweep", "--top", "radial", "--resolution", "6,200", "--no-figures", "--out", str(tmp_path / "s")]
    assert main([*args, "--jobs", "2"]) == 2
    line = one_error_line(capsys, "resolution")
    assert "200 needs about" in line and "2 runs in parallel" in line and "(or lower --jobs)" in line
    assert not (tmp_path / "s").exists()
