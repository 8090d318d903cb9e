"""``granflow bench``: the project's single benchmark.

Figures (medians of ``repeat`` runs):

* ``nodes_per_s`` -- interior-node throughput of the march on a large radial-field run
  (``throughput_nodes`` nodes): nodes divided by the wall time of the march alone;
* ``hopper`` -- ``{resolution, nodes, seconds}`` of the whole default (flat-top) hopper solve
  (``solve_hopper``, no output files) at four doubling resolutions;
* ``hopper_radial`` -- the same for the radial-top hopper, from the default resolution;
* ``peak_memory_bytes`` -- peak traced Python memory of the largest flat-top run;
* ``help_seconds`` -- wall time of a fresh ``granflow --help`` process (start-up).

Timing is measured here, never in tests.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
import tracemalloc

THROUGHPUT_RESOLUTION = 256


def _median_time(fn, repeat):
    times = []
    out = None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def _radial_march(resolution):
    """The march of the radial-top problem alone (data preparation excluded)."""
    from . import hopper
    from .problem import HopperProblem

    problem = HopperProblem.from_inputs(top="radial", resolution=resolution)  # a single smooth region
    solution = hopper._solve_radial_top(problem)
    return solution["regions"][0]["net"].node_count


def _hopper_runs(top, resolutions, repeat):
    from .hopper import solve_hopper
    from .problem import HopperProblem

    runs = []
    for resolution in resolutions:
        problem = HopperProblem(top=top, resolution=resolution)
        seconds, result = _median_time(lambda: solve_hopper(problem), repeat)
        runs.append({"resolution": resolution, "nodes": result.summary["nodes"], "seconds": seconds})
    return runs


def run_benchmark(repeat=3, flat_resolutions=None, radial_resolutions=None, throughput_resolution=None):
    """Measure and return the figures (see the module docstring).

    ``flat_resolutions`` default to 12, 24, 48, 96 (the default flat-top hopper, doubling),
    ``radial_resolutions`` to the default resolution and three doublings.
    """
    from .hopper import solve_hopper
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
    runs = figures["hopper"]
    tracemalloc.start()
    solve_hopper(HopperProblem(resolution=runs[-1]["resolution"]))
    figures["peak_memory_bytes"] = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    help_times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "granflow", "--help"], check=True, capture_output=True)
        help_times.append(time.perf_counter() - start)
    figures["help_seconds"] = statistics.median(help_times)
    per_node = [r["seconds"] / r["nodes"] for r in runs]
    figures["time_per_node_ratio_largest_to_smallest"] = per_node[-1] / per_node[0]
    return figures
