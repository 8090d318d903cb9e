"""Limits checked before the work starts: the memory of a run, the size and disk of a sweep, and
the domain the README documents as solvable.

Every check raises :class:`~granflow.errors.ParameterError` (exit status 2, one line naming the
parameter) before anything large is allocated or written.

**Memory of a run.**  The net has about ``c * resolution**2`` nodes, where ``c`` depends on the
geometry (the number of regions the lines cut the hopper into, and the corner region of a rough
free surface, traced on an ``hopper.TRACE_REFINE`` times finer seed), and the peak memory is
about a fixed number of bytes per node (measured with ``ru_maxrss``, less the memory before the
solve; default case at resolution 192, 7.9 M nodes: 199 bytes/node to solve, 572 to solve and
write the results folder; rough free surface, ``phi_w = 35`` at 48, 1.5 M nodes: 314 and 651).
``c`` is measured, not guessed: the same problem is solved at :data:`ESTIMATE_RESOLUTION` and
its node count scaled by ``(resolution / ESTIMATE_RESOLUTION)**2`` (nodes per ``resolution**2``
fall slightly as the net is refined, 225 -> 215 from 12 to 192 in the default case, so the
estimate is from above).  That pre-solve is skipped when even :data:`NODES_PER_N2_BOUND` nodes
per ``resolution**2`` fit.  The memory available is ``MemAvailable`` of ``/proc/meminfo`` (and a
cgroup's limit, where one is set), else ``os.sysconf``.  Setting the environment variable
``GRANFLOW_MEMORY_CHECK=0`` skips the check (for a machine whose swap or whose memory reporting
the estimate does not see).

**Sweeps.**  At most :data:`DEFAULT_MAX_CASES` cases unless ``--max-cases`` says more; the disk
a sweep will write is estimated before it starts (:func:`sweep_disk_bytes`) from the bytes per
node of a results folder (``field.npz`` 80, ``field.vtu`` 289, all files 370-392 bytes/node,
measured at 1.5 M and 7.9 M nodes) and refused if it exceeds the free space.

This module imports only the standard library at module level.
"""

from __future__ import annotations

import math
import os
import shutil

from .errors import ParameterError

#: Peak bytes per node of a solve (measured 199-314), with a margin.
BYTES_PER_NODE_SOLVE = 350
#: Peak bytes per node of a solve followed by writing the results folder (measured 572-651; the
#: figures add nothing measurable: they are drawn on regular grids).
BYTES_PER_NODE_WRITE = 700
#: Memory kept free for what does not grow with the nodes (modules imported to write, buffers).
FIXED_BYTES = 300 * 2**20
#: The coarse resolution of the pre-solve that measures the node count of a geometry.
ESTIMATE_RESOLUTION = 12
#: Nodes per ``resolution**2`` taken as a bound when deciding whether to pre-solve at all (the
#: largest measured is 680, a rough free surface; a steep weightless hopper with 46 regions 860).
NODES_PER_N2_BOUND = 4000
#: Nodes per ``resolution**2`` of the default case (resolution 12), used when no pre-solve works.
DEFAULT_NODES_PER_N2 = 225
#: Bytes a results folder takes per node (field.npz, field.vtu, disc.vtu, wall.csv; measured 370 at
#: 0.5-8 M nodes, 392 at 32 000, where the lines and the wall, growing like the resolution, weigh more).
DISK_BYTES_PER_NODE = 400
#: Bytes of a results folder that do not grow with the nodes (summary.json, report.html tables).
DISK_BYTES_PER_CASE = 100_000
#: Bytes the figures add to a results folder (four PNGs and their copies in report.html; 1.2 MB).
DISK_BYTES_FIGURES = 1_500_000
#: A sweep of more cases than this needs ``--max-cases``.
DEFAULT_MAX_CASES = 10_000
#: Cases of a sweep pre-solved at :data:`ESTIMATE_RESOLUTION` to measure its nodes per resolution**2.
DISK_SAMPLE_CASES = 3


def available_memory() -> int | None:
    """Bytes of memory this process can still take: ``MemAvailable``, within a cgroup's limit."""
    candidates = []
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    candidates.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    candidates.extend(_cgroup_room())
    if not candidates:
        try:
            candidates.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    return min(candidates)


def _cgroup_room() -> list:
    """The room left below a cgroup v2 memory limit, if one is set."""
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as fh:
            limit = fh.read().strip()
        with open("/sys/fs/cgroup/memory.current", encoding="ascii") as fh:
            current = int(fh.read().strip())
    except (OSError, ValueError):
        return []
    return [] if limit == "max" else [max(int(limit) - current, 0)]


def _gb(nbytes) -> str:
    """A size for a message: ``2.6 TB``, ``7.6 GB``, ``31 MB``, ``0.5 MB``."""
    for unit, size in (("TB", 1e12), ("GB", 1e9)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{nbytes / 1e6:.2g} MB"


_NODES_PER_N2 = {}


def nodes_per_n2(problem, resolution: int = ESTIMATE_RESOLUTION) -> float | None:
    """Nodes per ``resolution**2`` of ``problem``'s geometry: its node count at ``resolution``
    (or twice that, if the coarser net fails) over the resolution squared; ``None`` if both
    fail.  Kept per geometry within the process."""
    from dataclasses import replace

    from .errors import GranflowError
    from .hopper import solve_hopper

    key = replace(problem, resolution=resolution)
    if key not in _NODES_PER_N2:
        _NODES_PER_N2[key] = None
        for resolution in (resolution, 2 * resolution):
            try:
                nodes = solve_hopper(replace(problem, resolution=resolution)).summary["nodes"]
            except GranflowError:
                continue  # a coarse net that fails (e.g. an unresolved surcharge corner): try finer
            _NODES_PER_N2[key] = nodes / resolution**2
            break
    return _NODES_PER_N2[key]


def memory_needed(problem, write: bool, per_n2: float) -> int:
    """Bytes a run of ``problem`` needs at ``per_n2`` nodes per resolution**2."""
    per_node = BYTES_PER_NODE_WRITE if write else BYTES_PER_NODE_SOLVE
    return int(FIXED_BYTES + per_node * per_n2 * problem.resolution**2)


def largest_resolution(write: bool, per_n2: float, available: int) -> int:
    """The largest resolution whose estimate fits in ``available`` bytes (0 if none)."""
    per_node = BYTES_PER_NODE_WRITE if write else BYTES_PER_NODE_SOLVE
    room = available - FIXED_BYTES
    return int(math.sqrt(room / (per_node * per_n2))) if room > 0 else 0


def check_memory(problem, write: bool = False, workers: int = 1, per_n2: float | None = None) -> None:
    """Raise :class:`ParameterError` naming ``resolution`` if ``workers`` runs of ``problem``
    (``write``: each solved and its results folder written) would not fit in memory.

    ``per_n2``: the geometry's nodes per resolution**2 if known (else measured by a pre-solve,
    :func:`nodes_per_n2`, when the bound does not fit).  The message gives the estimate and the
    largest resolution that fits on this machine.
    """
    available = available_memory()
    if available is None or os.environ.get("GRANFLOW_MEMORY_CHECK", "1") == "0":
        return
    if per_n2 is None:
        if workers * memory_needed(problem, write, NODES_PER_N2_BOUND) <= available:
            return  # fits even at the bound: no pre-solve needed
        if problem.resolution <= 2 * ESTIMATE_RESOLUTION:
            return  # the pre-solve would cost as much as the run
        per_n2 = nodes_per_n2(problem)
        if per_n2 is None:
            return  # the coarse runs fail too; the run will stop on its own error
    need = workers * memory_needed(problem, write, per_n2)
    if need > available:
        raise _memory_error(problem, write, workers, per_n2, need, available)


def _memory_error(problem, write, workers, per_n2, need, available) -> ParameterError:
    from .problem import MIN_RESOLUTION

    fits = largest_resolution(write, per_n2, available // workers)
    runs = f"{workers} runs in parallel, each of " if workers > 1 else ""
    advice = (f"the largest resolution that fits on this machine is {fits}" if fits >= MIN_RESOLUTION
              else f"not even resolution {MIN_RESOLUTION} fits")
    if workers > 1:
        advice += " (or lower --jobs)"
    per_node = BYTES_PER_NODE_WRITE if write else BYTES_PER_NODE_SOLVE
    return ParameterError(
        "resolution",
        f"{problem.resolution} needs about {_gb(need)} of memory ({runs}about {per_n2 * problem.resolution**2:.3g} "
        f"nodes at {per_node} bytes each, {'solved and written' if write else 'solved'}), more than the "
        f"{_gb(available)} available; {advice} (GRANFLOW_MEMORY_CHECK=0 skips this check)",
    )


# ---------------------------------------------------------------------------------------------
# sweeps
# ---------------------------------------------------------------------------------------------


def check_case_count(count: int, max_cases: int) -> None:
    """Refuse a sweep of more than ``max_cases`` cases (``--max-cases``)."""
    if count > max_cases:
        default = "" if max_cases == DEFAULT_MAX_CASES else f" (default {DEFAULT_MAX_CASES})"
        raise ParameterError("max_cases", f"the sweep has {count} cases, more than --max-cases {max_cases}{default}; "
                             f"give fewer values, or --max-cases {count} to run them all")


def sweep_nodes_per_n2(problems) -> tuple[float, bool]:
    """Nodes per resolution**2 of a sweep's cases: the largest of :data:`DISK_SAMPLE_CASES` of
    them (first, middle, last), each pre-solved at :data:`ESTIMATE_RESOLUTION` (or its own
    resolution if coarser).  Returns ``(value, measured)``; ``measured`` is False when none of
    them solved and :data:`DEFAULT_NODES_PER_N2` is used."""
    problems = list(problems)
    picks = sorted({0, len(problems) // 2, len(problems) - 1}) if problems else []
    measured = []
    for problem in (problems[i] for i in picks[:DISK_SAMPLE_CASES]):
        value = nodes_per_n2(problem, min(problem.resolution, ESTIMATE_RESOLUTION))
        if value is not None:
            measured.append(value)
    return (max(measured), True) if measured else (float(DEFAULT_NODES_PER_N2), False)


def sweep_disk_bytes(problems, figures: bool, per_n2: float) -> int:
    """Estimated bytes the results folders of ``problems`` take, at ``per_n2`` nodes per
    resolution**2 (:func:`sweep_nodes_per_n2`)."""
    per_case = DISK_BYTES_PER_CASE + (DISK_BYTES_FIGURES if figures else 0)
    return int(sum(per_case + DISK_BYTES_PER_NODE * per_n2 * p.resolution**2 for p in problems))


def free_disk(folder) -> int:
    """Free bytes on the file system that holds (or will hold) ``folder``."""
    from pathlib import Path

    ancestor = Path(folder).absolute()
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    return shutil.disk_usage(ancestor).free


def check_sweep(problems, out, figures: bool, workers: int | None, echo=print) -> int:
    """Before a sweep starts: refuse it if its largest-resolution case, run by ``workers`` local
    processes at once (``None``: on a cluster, not checked), does not fit in memory; print the
    disk its results folders will take as one line; refuse it if the free space is less.
    Returns the estimated bytes."""
    problems = list(problems)
    if not problems:
        return 0
    per_n2, measured = sweep_nodes_per_n2(problems)
    if workers:
        largest = max(problems, key=lambda p: p.resolution)
        check_memory(largest, write=True, workers=min(workers, len(problems)), per_n2=per_n2)
    need = sweep_disk_bytes(problems, figures, per_n2)
    free = free_disk(out)
    n = len(problems)
    basis = f"{per_n2:.0f} nodes per resolution^2" + ("" if measured else ", the default case's")
    echo(f"estimated disk use: {_gb(need)} for {n} case(s) (about {_gb(need / n)} each, {basis}); "
         f"{_gb(free)} free")
    if need > free:
        raise ParameterError("out", f"the sweep needs about {_gb(need)} of disk, more than the {_gb(free)} free "
                             f"where {str(out)!r} is; free space, choose another --out, use --no-figures or "
                             "lower --resolution")
    return need


# ---------------------------------------------------------------------------------------------
# output files
# ---------------------------------------------------------------------------------------------


def check_output_file(path, name: str) -> None:
    """Fail before any work if the single file ``path`` (option ``name``) cannot be written:
    it is a folder, its folder is missing, or a file cannot be created there."""
    import tempfile

    target = os.path.abspath(os.fspath(path))
    folder = os.path.dirname(target)
    if os.path.isdir(target):
        raise ParameterError(name, f"{str(path)!r} is a folder; give the name of a file to write")
    if not os.path.isdir(folder):
        raise ParameterError(name, f"cannot write {str(path)!r}: the folder {folder!r} does not exist")
    try:  # a real probe, as the file is written: a temporary file beside it
        fd, probe = tempfile.mkstemp(prefix=f".{os.path.basename(target)}.probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ParameterError(name, f"cannot write {str(path)!r} in {folder!r}: {exc.strerror or exc}") from None


# ---------------------------------------------------------------------------------------------
# the documented solvable domain
# ---------------------------------------------------------------------------------------------

#: The solvable domain the README states (its section "Solvable domain"): inside it a run solves
#: at every resolution from ``DOMAIN_MIN_RESOLUTION`` up, or stops at one of the named physical
#: limits of :data:`granflow.errors.PHYSICAL_LIMITS`; its tests sample it at 12, 24 and 48.
DOMAIN_MIN_RESOLUTION = 12
DOMAIN_THETA_W = (10.0, 40.0)
DOMAIN_PHI = (20.0, 45.0)


def filling_fan_switch(theta_w: float, phi: float) -> float | None:
    """``phi_w`` (deg) from which a filling hopper's top corner is a centred fan:
    ``asin(sin phi_w / sin phi) - phi_w = 2 theta_w`` (``None`` if no ``phi_w < phi`` reaches it)."""
    def gap(phi_w):
        w = math.radians(phi_w)
        return math.degrees(math.asin(min(1.0, math.sin(w) / math.sin(math.radians(phi))))) - phi_w - 2 * theta_w

    if gap(phi) < 0.0:
        return None
    low, high = 0.0, phi
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if gap(mid) < 0.0 else (low, mid)
    return 0.5 * (low + high)


def radial_top_wall_friction_limit(phi: float) -> float:
    """The largest ``phi_w`` (deg) for which the radial top's arc is not characteristic at the wall.

    The arc ``r = R`` carries Cauchy data while ``psi - theta < pi/4 - phi/2`` on it; at the wall
    ``psi - theta_w = (omega + phi_w)/2`` with ``sin omega = sin phi_w / sin phi``, so the limit is
    ``sin phi_w / sin phi = cos(phi + phi_w)``, i.e. ``tan phi_w = sin phi cos phi / (1 + sin^2 phi)``
    (19.1 deg at phi = 30).
    """
    s, c = math.sin(math.radians(phi)), math.cos(math.radians(phi))
    return math.degrees(math.atan(s * c / (1.0 + s * s)))


def documented_domain(inputs: dict) -> str | None:
    """``None`` if the README states that hopper ``inputs`` (the keys of
    :meth:`HopperProblem.inputs`, defaults for those missing) solve or stop at a named physical
    limit (an error whose ``limit`` is set), else why they lie outside that domain, in a few words.

    Inside: resolution >= 12; a wedge with theta_w in [10, 40] and phi in [20, 45] deg, flat top,
    every wall friction (fully rough included; but smooth steep walls, theta_w < 13 with phi_w < 5
    deg, are left out: a known solver failure), every surcharge (the free surface included), both
    states; the wedge's radial top (past ``radial_top_wall_friction_limit`` it stops at the named
    limit ``radial_top_characteristic``); the cone's radial top.  Outside: the cone's flat top
    (it solves only where its first line reaches the outlet before the axis, and otherwise stops at
    the named ``cone_*`` limits or, for a few inputs, with another error) and the wedge outside
    the angles above.  Outside means the run may solve or stop with a one-line error.
    """
    from .problem import HopperProblem

    values = {**HopperProblem().inputs(), **inputs}
    if values["resolution"] < DOMAIN_MIN_RESOLUTION:
        return f"resolution below {DOMAIN_MIN_RESOLUTION}"
    if values["top"] == "radial":
        return None
    if values["geometry"] != "wedge":
        return "a cone's flat top (README, Conical hoppers: it solves where its first line reaches the outlet)"
    low, high = DOMAIN_THETA_W
    if not low <= values["theta_w"] <= high:
        return f"theta_w outside [{low:g}, {high:g}] deg"
    low, high = DOMAIN_PHI
    if not low <= values["phi"] <= high:
        return f"phi outside [{low:g}, {high:g}] deg"
    if values["theta_w"] < 13.0 and values["phi_w"] < 5.0:
        # a known solver failure, not a limit: theta_w = 10, phi_w = 0 finds its corner field and
        # a line node of region 3 fails (README, Solvable domain)
        return "a smooth steep wall (theta_w < 13 and phi_w < 5 deg: a known solver failure)"
    return None
