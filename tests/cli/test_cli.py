"""Tier 4: the command line, in-process and as a subprocess."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from granflow import __version__, bench
from granflow.cli import main


def run(*args, cwd=None, env_extra=None):
    env = None
    if env_extra:
        env = {k: v for k, v in os.environ.items() if k != "GRANFLOW_DEBUG"}
        env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd,
                          env=env)


def test_version_and_help():
    out = run("--version")
    assert out.returncode == 0 and __version__ in out.stdout
    out = run("--help")
    assert out.returncode == 0
    for command in ("hopper", "radial", "verify", "bench"):
        assert command in out.stdout
    out = run("hopper", "--help")
    assert "--theta-w" in out.stdout and "deg" in out.stdout


def test_default_hopper_as_a_subprocess(tmp_path):
    out = run("hopper", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "granflow-results"
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == 0 and summary["nodes"] > 1000
    assert summary["inputs"]["theta_w"] == 23.0 and summary["inputs"]["phi_w"] == 11.5
    with open(folder / "wall.csv") as fh:
        header = next(csv.reader(fh))
    assert header == ["x", "y", "s", "sigma_n", "tau", "u_t", "region"]
    assert (folder / "field.npz").is_file()


def test_hopper_in_process_with_json(tmp_path, capsys):
    code = main(["hopper", "--top", "radial", "--resolution", "8", "--out", str(tmp_path / "r"), "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["inputs"]["resolution"] == 8


def test_radial_json_and_profile(tmp_path):
    profile = tmp_path / "profile.csv"
    out = run("radial", "--theta-w", "23", "--phi", "30", "--phi-w", "11.5", "--json", "--profile", str(profile))
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"geometry", "s_axis", "s_wall", "psi_wall_deg", "wall_stress_ratio"}
    assert data["geometry"] == "wedge"
    assert data["s_axis"] > 0
    with open(profile) as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["theta_deg", "s", "psi_deg"]
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(23.0)
    assert float(rows[-1][2]) == pytest.approx(data["psi_wall_deg"])


def test_radial_text_output(capsys):
    assert main(["radial"]) == 0
    assert "s(0)" in capsys.readouterr().out


def test_verify_json(capsys):
    assert main(["verify", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {tuple(sorted(r)) for r in rows} == {("case", "computed", "exact", "quantity", "rel_error")}
    assert len(rows) >= 8
    for r in rows:
        assert r["rel_error"] < 1e-3, r


@pytest.mark.parametrize(
    "args, name",
    [
        (["--phi", "0"], "phi"),
        (["--phi", "95"], "phi"),
        (["--theta-w", "0"], "theta_w"),
        (["--theta-w", "90"], "theta_w"),
        (["--phi-w", "-2"], "phi_w"),
        (["--outlet-width", "2.5"], "outlet_width"),
        (["--resolution", "1"], "resolution"),
        (["--density", "-3"], "density"),
        (["--theta-w", "abc"], "--theta-w"),
    ],
)
def test_bad_parameters_exit_2_with_one_line(args, name, tmp_path):
    out = run("hopper", *args, "--out", str(tmp_path / "x"))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and name in lines[0], out.stderr
    assert not (tmp_path / "x").exists()


def test_a_physical_limit_exits_1_with_one_line_in_a_designers_words(tmp_path):
    out = run("hopper", "--top", "radial", "--phi-w", "25", "--out", str(tmp_path / "x"))
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    line = lines[0]
    assert line.startswith("granflow: physical limit: the radial top cannot carry the radial field"), line
    assert "above the apex" in line and "Use --top flat" in line and "GRANFLOW_DEBUG=1" in line
    # the solver's detail (the unit process, the region) only on request
    assert "region 1" not in line and "CharacteristicCurveError" not in line
    assert not (tmp_path / "x").exists()


def test_granflow_debug_adds_the_solvers_detail_and_the_traceback(tmp_path):
    out = run("hopper", "--top", "radial", "--phi-w", "25", "--out", str(tmp_path / "x"),
              env_extra={"GRANFLOW_DEBUG": "1"})
    assert out.returncode == 1
    assert "[solver detail: CharacteristicCurveError: the data curve is characteristic" in out.stderr
    assert "(top arc, region 1)" in out.stderr and "Traceback" in out.stderr


def test_no_radial_field_is_a_clear_message():
    out = run("radial", "--theta-w", "89.9", "--phi", "10", "--phi-w", "9.5")
    assert out.returncode == 2, out.stdout
    assert len(out.stderr.strip().splitlines()) == 1


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    out = run("hopper", "--resolution", "6", "--out", str(blocker / "sub"))
    assert out.returncode == 2
    assert "out" in out.stderr


def test_benchmark_reports_its_figures():
    figures = bench.run_benchmark(repeat=1, flat_resolutions=[6, 24], radial_resolutions=[4, 8],
                                  throughput_resolution=8, end_to_end_resolution=12, first_run=False)
    assert figures["nodes_per_s"] > 0
    assert [r["resolution"] for r in figures["hopper"]] == [6, 24]
    for key in ("hopper", "hopper_radial"):
        nodes = [r["nodes"] for r in figures[key]]
        assert nodes[1] > 3 * nodes[0]
    assert figures["help_seconds"] > 0 and figures["fresh_hopper_seconds"] > 0
    assert figures["warm_hopper_seconds"] > 0
    sizes = figures["output_bytes"]
    assert sizes["summary.json"] > 0 and sizes["field.vtu"] > 0 and sizes["mesh.png"] > 0
    assert sizes["total"] == sum(v for k, v in sizes.items() if k != "total")
    e2e = figures["end_to_end"]
    assert e2e["resolution"] == 12 and e2e["us_per_node"] == pytest.approx(1e6 * e2e["seconds"] / e2e["nodes"])
    assert "first_run_seconds" not in figures
    conical = figures["conical"]
    assert [(r["case"], r["resolution"]) for r in conical] == [("radial_top", 6), ("radial_top", 24),
                                                              ("flat_top", 6), ("flat_top", 24)]
    assert all(r["seconds"] > 0 and r["wedge_seconds"] > 0 and r["nodes"] > 0 for r in conical)
    assert figures["conical_within_2x"] == all(r["ratio"] <= 2.0 for r in conical)
    # the resolution-24 run needs tens of megabytes more than the resolution-6 warm-up
    assert figures["peak_memory_bytes"] > 1e6
    # writing the folder adds to the solve's peak, never takes from it
    assert figures["peak_memory_write_bytes_per_node"] >= figures["peak_memory_bytes_per_node"] > 0


def test_region_that_cannot_be_built_exits_1_and_writes_nothing(tmp_path, monkeypatch, capsys):
    # A deliberately unbuildable region (in this process): the radial top's data with two points
    # swapped, on which the net of region 1 folds at once.  (No known input of the stated domain
    # folds for good: the last example, --top radial --phi 25 --phi-w 17 at resolution 12,
    # solves since the arc's points are graded; docs/solvable_domain.md lists the failures left.)
    from granflow.silo import solve

    march = solve.march

    def swapped(law, orientation, first_row, **kwargs):
        k = len(first_row.x) // 2
        for values in (first_row.x, first_row.y, first_row.p, first_row.psi):
            values[[k, k + 1]] = values[[k + 1, k]]
        return march(law, orientation, first_row, **kwargs)

    monkeypatch.setattr(solve, "march", swapped)
    monkeypatch.delenv("GRANFLOW_DEBUG", raising=False)
    code = main(["hopper", "--top", "radial", "--resolution", "12", "--no-figures", "--out", str(tmp_path / "x")])
    assert code == 1
    err = capsys.readouterr().err
    lines = [line for line in err.strip().splitlines() if not line.startswith("granflow: notice: ")]
    # one line in a designer's words: what failed and where (height and distance from the axis),
    # (notices aside)
    assert len(lines) == 1 and lines[0].startswith("granflow: numerical failure: ") and "above the apex" in lines[0]
    assert "inside the solvable domain" in lines[0]
    assert not (tmp_path / "x").exists()
    assert not any(tmp_path.iterdir())  # no half-written staging folder either


#: The environment of a process that takes numba's just-in-time kernels whatever is installed.
_JIT = {**os.environ, "GRANFLOW_KERNELS": "jit"}


def test_compiled_kernels_are_cached_for_the_next_process():
    """On the just-in-time path (granflow.net.kernels) a second process loads the kernels from
    numba's disk cache instead of compiling them."""
    probe = ("import granflow; from granflow.net import _march; granflow.solve_hopper(resolution=6); "
             "s = _march.march_region.stats; print(sum(s.cache_hits.values()), sum(s.cache_misses.values()))")
    for _ in range(2):  # the first process may compile (and write the cache); the second must not
        out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=_JIT)
    hits, misses = (int(v) for v in out.stdout.split())
    assert hits >= 1 and misses == 0


def test_loading_the_kernels_does_not_refresh_numba_s_compiler():
    """A warm process loads the kernels with numba's array runtime started but without importing
    numba's whole compiler registries (granflow.net._cache): a discharge solve (stress and
    velocity kernels) then has imported neither numba's random-number implementations nor
    scipy.linalg, and a function compiled afterwards in the same process still compiles and runs."""
    probe = ("import sys, numba, granflow; from granflow.net import _march; granflow.solve_hopper(resolution=6); "
             "s = _march.march_region.stats; print(sum(s.cache_hits.values()), sum(s.cache_misses.values()), "
             "'numba.np.random' in sys.modules, 'scipy.linalg' in sys.modules, "
             "numba.njit(lambda x: x.sum())(numba.typed.List([1.0, 2.5])[0] + __import__('numpy').ones(3)))")
    for _ in range(2):  # the first process may compile (and write the cache); the second must not
        out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=_JIT)
    hits, *rest = out.stdout.split()
    assert int(hits) >= 1 and rest == ["0", "False", "False", "6.0"], out.stdout


def test_first_run_compiling_is_detected_from_numba_s_cache_index(tmp_path, monkeypatch):
    """The kernels need compiling unless an index of the march that numba would load exists: its
    numba version, the stamp of the kernels beside the source, a version for this processor."""
    import pickle

    import numba
    from numba.core.registry import cpu_target

    from granflow._first_run import kernels_need_compiling
    from granflow.net._cache import stamp

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    source = tmp_path / "_march.py"
    source.write_text("# kernels\n")
    machine = cpu_target.target_context.codegen().magic_tuple()

    def index(folder, version=numba.__version__, source_stamp=None, key_machine=machine):
        folder.mkdir(parents=True, exist_ok=True)
        with open(folder / "_march.march_region-650.py311.nbi", "wb") as fh:
            pickle.dump(version, fh)
            fh.write(pickle.dumps((stamp(tmp_path) if source_stamp is None else source_stamp,
                                   {(("float64",), key_machine, ("code", "")): "_march.march_region-650.py311.1.nbc"})))

    assert kernels_need_compiling(source)  # no index
    cache = tmp_path / "__pycache__"
    index(cache, version="0.0.1")
    assert kernels_need_compiling(source)  # another numba
    index(cache, key_machine=("another", "cpu", ""))
    assert kernels_need_compiling(source)  # compiled for another processor
    index(cache)
    assert not kernels_need_compiling(source)
    source.write_text("# kernels, edited\n")
    assert kernels_need_compiling(source)  # the sources changed since: a stale stamp
    index(cache)
    (cache / "_march.march_region-650.py311.nbi").write_bytes(b"truncated")
    assert kernels_need_compiling(source)
    # with NUMBA_CACHE_DIR set, numba uses the cache below it alone
    index(cache)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))
    assert kernels_need_compiling(source)
    index(tmp_path / "numba-cache" / "some_path_hash")
    assert not kernels_need_compiling(source)


def test_an_edit_of_one_kernel_module_recompiles_them_all(tmp_path):
    """numba's cache of a kernel checks its own module only, and keeps the machine code of the
    kernels it calls in other modules: the kernels of granflow.net share one stamp, the hash of
    all their modules, so that an edit of one makes the cache entries of all stale."""
    from granflow.net import _cache, _march, _nodes

    for kernel in (_march.march_region, _nodes.interior_node):
        locator = kernel._cache._impl.locator
        assert isinstance(locator, _cache._Stamped)
        assert locator.get_source_stamp() == _cache.stamp()
    for name in ("_nodes.py", "_march.py", "__init__.py", "region.py"):
        (tmp_path / name).write_text(f"# {name}\n")
    before = _cache.stamp(tmp_path)
    (tmp_path / "region.py").write_text("# not a kernel module\n")
    assert _cache.stamp(tmp_path) == before
    (tmp_path / "_nodes.py").write_text("# edited\n")
    assert _cache.stamp(tmp_path) != before


def test_installed_kernels_are_cached_after_a_run():
    """After a solve the real kernels need no compiling (the check finds them: the ahead-of-time
    kernels, or numba's warm cache)."""
    import granflow
    from granflow._first_run import kernels_need_compiling

    granflow.solve_hopper(resolution=12)
    assert not kernels_need_compiling()


def test_the_hopper_command_says_it_compiles_before_a_cold_run(tmp_path, monkeypatch, capsys):
    from granflow import _first_run, cli

    monkeypatch.setattr(_first_run, "kernels_need_compiling", lambda source=None: True)
    assert cli.main(["hopper", "--resolution", "12", "--no-figures", "--out", str(tmp_path / "run")]) == 0
    assert _first_run.MESSAGE in capsys.readouterr().err


def test_compile_time_is_measured_apart_from_the_solve(monkeypatch):
    """``runtime_s`` leaves out numba's compilation: the timer of solve_hopper sees a function
    compiled inside it, and a warm solve reports no compile time; with the ahead-of-time kernels
    the timer imports nothing and sees nothing."""
    import numba

    import granflow
    from granflow.net import kernels
    from granflow.silo import solve

    monkeypatch.setattr(kernels, "backend", lambda: "aot")
    with solve._kernel_compile_timer() as timer:
        assert numba.njit(lambda x: 3.0 * x)(1.5) == 4.5
    assert not timer.done and timer.duration == 0.0
    monkeypatch.setattr(kernels, "backend", lambda: "jit")

    @numba.njit
    def _fresh(x):
        return 2.0 * x

    with solve._kernel_compile_timer() as timer:
        assert _fresh(1.5) == 3.0
    assert timer.done and timer.duration > 0.0
    granflow.solve_hopper(resolution=12)  # the kernels are compiled (or loaded) by now
    summary = granflow.solve_hopper(resolution=12).summary
    assert summary["compile_s"] == 0.0 and summary["runtime_s"] > 0.0


def test_a_built_install_ships_the_kernels_compiled_for_this_machine():
    """``pip install .`` compiles the kernels ahead of time while building the wheel (setup.py) and
    installs the extension module and its record with the package, so that every run, the first
    one included, calls them without compiling or importing numba; numba's cache of the same
    kernels compiled just in time ships too (the build compiles them first).  Checked where granflow runs
    from an installed wheel (CI's ``.ci/run``); a source checkout compiles them in place."""
    from importlib import metadata

    import granflow
    from granflow._first_run import kernels_need_compiling
    from granflow.net import kernels

    files = metadata.files("granflow") or []
    if not any(str(f).endswith("granflow/__init__.py") and f.locate().resolve() == Path(granflow.__file__).resolve()
               for f in files):
        pytest.skip("granflow runs from a source tree (an editable install), not from a built wheel")
    shipped = [str(f) for f in files]
    assert any("granflow/net/_compiled." in name and name.endswith((".so", ".pyd")) for name in shipped), shipped[:5]
    assert "granflow/net/_compiled.json" in [name.replace("\\", "/") for name in shipped]
    assert any("_march.march_region" in name and name.endswith(".nbi") for name in shipped)  # the jit path's cache
    assert kernels.backend() == "aot"
    assert not kernels_need_compiling()


def test_a_slow_first_step_says_what_it_does_on_a_terminal(tmp_path, monkeypatch):
    """Shooting the free-surface corner field for new angles takes a second or more the first
    time: ``granflow hopper`` says so on standard error when that is a terminal, once; with the
    root cached the next run says nothing; where standard error is not a terminal (a pipe, a
    log) nothing is shown, and the Python API never prints."""
    import io

    from granflow import cli, progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setenv("GRANFLOW_CACHE_DIR", str(tmp_path / "cache"))
    angles = ["--theta-w", "21.3", "--phi", "33.1", "--phi-w", "12.7", "--resolution", "8", "--no-figures"]
    heard = []
    stop = progress.listen(heard.append)
    try:
        import granflow

        granflow.solve_hopper(theta_w=21.3, phi=33.1, phi_w=12.7, resolution=8)
    finally:
        stop()
    once = "for these angles (once: the next runs with them read it from the cache)"
    assert heard == [f"computing the free-surface corner field {once}", f"computing Jenike's radial field {once}"]
    for terminal in (True, False):
        stream = Terminal() if terminal else io.StringIO()
        stop = cli._show_progress(stream)
        assert (stop is not None) == terminal
        if stop is not None:
            progress.say("computing something")
            stop()
        progress.say("not shown")
        assert stream.getvalue() == ("granflow: computing something\n" if terminal else "")
    # the command: in a fresh process the field is read from the disk cache now, nothing to say
    out = subprocess.run([sys.executable, "-m", "granflow", "hopper", *angles, "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, env={**os.environ, "GRANFLOW_CACHE_DIR": str(tmp_path / "cache")})
    assert out.returncode == 0 and "computing" not in out.stderr, out.stderr
