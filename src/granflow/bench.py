"""``granflow bench``: the project's single benchmark.

Figures (medians of ``repeat`` runs, more for runs shorter than :data:`MIN_TIMED_SECONDS` in all):

* ``nodes_per_s`` -- interior-node throughput of the march on a large radial-field run
  (``throughput_nodes`` nodes): nodes divided by the wall time of the march alone;
* ``hopper`` -- ``{resolution, nodes, seconds}`` of the whole default (flat-top) hopper solve
  (``solve_hopper``, no output files) at four doubling resolutions;
* ``hopper_radial`` -- the same for the radial-top hopper, from the default resolution;
* ``conical`` -- conical hoppers at the resolutions of ``hopper``, each against the wedge of
  the same inputs (``{case, resolution, nodes, seconds, wedge_nodes, wedge_seconds, ratio}``,
  ``ratio`` the conical over the wedge seconds; stress and velocity, as ``solve_hopper`` runs
  them): the radial-top cone (theta_w = 20 deg) and the flat-top cone whose first line reaches
  the outlet (outlet diameter 1.8 m; the default flat-top cone stops near the axis, docs/conical.md);
  ``conical_within_2x`` says whether every ratio is at most 2 (the issue's budget);
* ``peak_memory_bytes`` -- the peak resident memory of a fresh process during the largest
  flat-top run less its resident memory just before (after a small warm-up run: imports and
  compiled kernels are the fixed overhead), with ``peak_memory_bytes_per_node``, and
  ``peak_memory_write_bytes_per_node`` the same once the results folder is written too (no
  figures: solve, velocity, assembly and files);
* ``help_seconds`` -- wall time of a fresh ``granflow --help`` process (start-up);
* ``fresh_hopper_seconds`` -- wall time of a fresh ``granflow hopper --no-figures`` process
  (default case; the kernels' compilation is cached on disk by then);
* ``warm_hopper_seconds`` -- the same with the figures (the default run as a user runs it again);
* ``first_run_seconds`` -- wall time of the first ``granflow hopper`` after an install: a fresh
  process with the kernels as the install left them (compiled when the wheel was built,
  ``setup.py``) and an empty granflow cache (``GRANFLOW_CACHE_DIR`` a new folder), figures
  included, once; ``first_run_compile_s`` is the ``compile_s`` its ``summary.json`` reports;
  ``cold_compile_run_seconds`` and ``cold_compile_s`` the same with an empty numba cache too
  (``NUMBA_CACHE_DIR`` a new folder: what the build step pays once);
* ``end_to_end`` -- ``{resolution, nodes, seconds, us_per_node}`` of solve, velocity, assembly
  and the results folder without figures (``solve_hopper`` then ``save``) at resolution
  :data:`END_TO_END_RESOLUTION`;
* ``output_bytes`` -- the bytes of each file of the default results folder (with figures) and
  ``total``.

Timing is measured here, never in tests.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time

THROUGHPUT_RESOLUTION = 256
#: The resolution of the end-to-end cost per node (about 2 million nodes).
END_TO_END_RESOLUTION = 96


#: Short runs are repeated until they have taken this long in all (at most 50 runs), so that
#: the median of a 20 ms run is not one scheduler hiccup away from the truth.
MIN_TIMED_SECONDS = 0.5


def _median_time(fn, repeat):
    """Median wall time of ``fn()`` over ``repeat`` runs, more for short runs, and its last result."""
    times = []
    out = None
    while len(times) < repeat or (sum(times) < MIN_TIMED_SECONDS and len(times) < 50):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def _process_seconds(args, repeat):
    """Median wall time of a fresh ``granflow ARGS`` process."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "granflow", *args], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


# The peak resident set after the run minus the resident set just before it: exact when the
# run sets the process's peak (large runs), an upper bound otherwise.  The peak is VmHWM, the
# high-water mark of this process's own memory map: getrusage's ru_maxrss would carry over the
# parent's resident set from before the exec (Linux keeps the larger of the two), so a bench
# that had already run large cases measured twice the true figure.
# The same after writing the results folder without figures (solve and files, as
# ``granflow hopper --no-figures`` runs them).
_MEMORY_PROBE = """
import json, sys, tempfile
from granflow.silo import solve_hopper
from granflow.problem import HopperProblem
from granflow.run import save

def status_kib(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(key + ":"))

with tempfile.TemporaryDirectory() as folder:
    save(solve_hopper(HopperProblem(resolution=int(sys.argv[2]))), folder + "/warm", figures=False)  # imports, kernels
    before = status_kib("VmRSS")
    result = solve_hopper(HopperProblem(resolution=int(sys.argv[1])))
    solved = status_kib("VmHWM")
    save(result, folder + "/run", figures=False)
    print(json.dumps({"kib": max(solved - before, 0), "write_kib": max(status_kib("VmHWM") - before, 0)}))
"""


def _peak_memory(resolution, warm_resolution):
    """Growth of the peak resident set (bytes) of a fresh process solving the hopper at ``resolution``,
    and the same once it has written the results folder (without figures)."""
    out = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, str(resolution), str(warm_resolution)], check=True,
                         capture_output=True, text=True)
    found = json.loads(out.stdout.strip().splitlines()[-1])
    return 1024 * found["kib"], 1024 * found["write_kib"]


def _folder_bytes(folder):
    """Bytes of each file of a results folder, and their ``total``."""
    from pathlib import Path

    sizes = {p.name: p.stat().st_size for p in sorted(Path(folder).iterdir()) if p.is_file()}
    sizes["total"] = sum(sizes.values())
    return sizes


def _first_run():
    """The first ``granflow hopper`` after an install: the kernels as the install left them
    (compiled ahead of time for this machine when the wheel was built, ``setup.py``) and an empty
    granflow cache; and, apart, the same on numba's just-in-time path with an empty numba cache
    (what a first run pays where the build could not compile ahead of time)."""
    first = _timed_hopper(numba_cache=False)
    cold = _timed_hopper(numba_cache=True)
    return {"first_run_seconds": first[0], "first_run_compile_s": first[1],
            "cold_compile_run_seconds": cold[0], "cold_compile_s": cold[1]}


def _timed_hopper(numba_cache):
    """Wall time and ``compile_s`` of a fresh ``granflow hopper`` (figures included) with an empty
    granflow cache, and numba's just-in-time kernels with an empty numba cache if ``numba_cache``."""
    import os
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
        env["GRANFLOW_CACHE_DIR"] = f"{folder}/granflow"
        if numba_cache:
            env["NUMBA_CACHE_DIR"], env["GRANFLOW_KERNELS"] = f"{folder}/numba", "jit"
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "granflow", "hopper", "--out", f"{folder}/run"], check=True,
                       capture_output=True, env=env)
        seconds = time.perf_counter() - start
        summary = json.loads((Path(folder) / "run" / "summary.json").read_text())
    return seconds, summary.get("compile_s")


def _end_to_end(resolution, repeat):
    """Solve, velocity, assembly and the results folder (no figures) of the default hopper."""
    from .problem import HopperProblem
    from .run import save
    from .silo import solve_hopper

    problem = HopperProblem(resolution=resolution)
    with tempfile.TemporaryDirectory() as folder:
        def run():
            result = solve_hopper(problem)
            save(result, f"{folder}/run", figures=False)
            return result.summary["nodes"]
        seconds, nodes = _median_time(run, repeat)
    return {"resolution": resolution, "nodes": nodes, "seconds": seconds, "us_per_node": 1e6 * seconds / nodes}


def _radial_march(resolution):
    """The march of the radial-top problem alone (data preparation excluded)."""
    from .problem import HopperProblem
    from .silo.solve import _solve_radial_top

    problem = HopperProblem.from_inputs(top="radial", resolution=resolution)  # a single smooth region
    solution = _solve_radial_top(problem)
    return solution.regions[0].net.node_count


def _hopper_runs(top, resolutions, repeat):
    from .silo import solve_hopper
    from .problem import HopperProblem

    runs = []
    for resolution in resolutions:
        problem = HopperProblem(top=top, resolution=resolution)
        seconds, result = _median_time(lambda: solve_hopper(problem), repeat)
        runs.append({"resolution": resolution, "nodes": result.summary["nodes"], "seconds": seconds})
    return runs


#: The conical cases of the benchmark: a name and the inputs besides ``geometry``.
CONICAL_CASES = (("radial_top", {"top": "radial", "theta_w": 20.0}), ("flat_top", {"outlet_width": 1.8}))


def _conical_runs(resolutions, repeat):
    """Each conical case at each resolution, timed against the wedge of the same inputs."""
    from .silo import solve_hopper
    from .problem import HopperProblem

    runs = []
    for case, inputs in CONICAL_CASES:
        for resolution in resolutions:
            row = {"case": case, "resolution": resolution}
            for geometry, prefix in (("conical", ""), ("wedge", "wedge_")):
                problem = HopperProblem.from_inputs(geometry=geometry, resolution=resolution, **inputs)
                seconds, result = _median_time(lambda: solve_hopper(problem), repeat)
                row[prefix + "nodes"], row[prefix + "seconds"] = result.summary["nodes"], seconds
            row["ratio"] = row["seconds"] / row["wedge_seconds"]
            runs.append(row)
    return runs


def run_benchmark(repeat=3, flat_resolutions=None, radial_resolutions=None, throughput_resolution=None,
                  end_to_end_resolution=None, first_run=True):
    """Measure and return the figures (see the module docstring).

    ``flat_resolutions`` default to 12, 24, 48, 96 (the default flat-top hopper, doubling),
    ``radial_resolutions`` to the default resolution and three doublings,
    ``end_to_end_resolution`` to :data:`END_TO_END_RESOLUTION`; ``first_run=False`` leaves out the
    cold-cache run (it compiles every kernel: tens of seconds).
    """
    from .silo import solve_hopper
    from .problem import DEFAULT_RESOLUTION, HopperProblem

    flat_resolutions = flat_resolutions or [12, 24, 48, 96]
    radial_resolutions = radial_resolutions or [DEFAULT_RESOLUTION * 2 ** k for k in range(4)]
    throughput_resolution = throughput_resolution or THROUGHPUT_RESOLUTION
    solve_hopper(HopperProblem(resolution=flat_resolutions[0]))  # warm-up: imports, caches
    # Throughput: the march timed with its data preparation (shooting the radial field), a
    # fixed cost that the large run makes negligible.
    seconds, nodes = _median_time(lambda: _radial_march(throughput_resolution), repeat)
    figures = {"nodes_per_s": nodes / seconds, "throughput_nodes": nodes,
               "throughput_resolution": throughput_resolution}
    figures["hopper"] = _hopper_runs("flat", flat_resolutions, repeat)
    figures["hopper_radial"] = _hopper_runs("radial", radial_resolutions, repeat)
    figures["conical"] = _conical_runs(flat_resolutions, repeat)
    figures["conical_within_2x"] = all(r["ratio"] <= 2.0 for r in figures["conical"])
    runs = figures["hopper"]
    memory, written = _peak_memory(runs[-1]["resolution"], flat_resolutions[0])
    figures["peak_memory_bytes"] = memory
    figures["peak_memory_bytes_per_node"] = memory / runs[-1]["nodes"]
    figures["peak_memory_write_bytes_per_node"] = written / runs[-1]["nodes"]
    figures["help_seconds"] = _process_seconds(["--help"], repeat)
    with tempfile.TemporaryDirectory() as folder:
        figures["fresh_hopper_seconds"] = _process_seconds(["hopper", "--no-figures", "--out", f"{folder}/run"], repeat)
    with tempfile.TemporaryDirectory() as folder:
        figures["warm_hopper_seconds"] = _process_seconds(["hopper", "--out", f"{folder}/run"], repeat)
        figures["output_bytes"] = _folder_bytes(f"{folder}/run")
    if first_run:
        figures.update(_first_run())
    figures["end_to_end"] = _end_to_end(end_to_end_resolution or END_TO_END_RESOLUTION, repeat)
    per_node = [r["seconds"] / r["nodes"] for r in runs]
    figures["time_per_node_ratio_largest_to_smallest"] = per_node[-1] / per_node[0]
    return figures
