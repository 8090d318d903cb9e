"""Limits checked before the work starts: the memory of a run, the size and disk of a sweep, and
the domain documented as solvable (docs/solvable_domain.md).

Every check raises :class:`~granflow.errors.ParameterError` (exit status 2, one line naming the
parameter) before anything large is allocated or written.

**Memory of a run.**  The net has about ``c * resolution**2`` nodes, where ``c`` depends on the
geometry (the number of regions the lines cut the hopper into, and the corner region of a rough
free surface, traced on a ``granflow.silo.regions.TRACE_REFINE`` times finer seed), and the peak memory is
about a fixed number of bytes per node (the peak resident memory, less the memory before the
solve; default case at resolution 96, 2.0 M nodes: 186 bytes/node to solve, 253 to solve and
write the results folder without figures; rough free surface, ``phi_w = 35`` at 48, 1.5 M nodes:
274 and 298; resolution 192, 8.0 M nodes, the whole ``granflow hopper --no-figures`` process
measured with ``/usr/bin/time -v``: docs/cli.md).
``c`` is measured, not guessed: the same problem is solved at :data:`ESTIMATE_RESOLUTION` and
its node count scaled by ``(resolution / ESTIMATE_RESOLUTION)**2`` (nodes per ``resolution**2``
fall slightly as the net is refined, 225 -> 215 from 12 to 192 in the default case, so the
estimate is from above).  That pre-solve is skipped when even :data:`NODES_PER_N2_BOUND` nodes
per ``resolution**2`` fit.  The memory available is ``MemAvailable`` of ``/proc/meminfo`` (and a
cgroup's limit, where one is set), else ``os.sysconf``.  Setting the environment variable
``GRANFLOW_MEMORY_CHECK=0`` skips the check (for a machine whose swap or whose memory reporting
the estimate does not see).

**Sweeps.**  At most :data:`DEFAULT_MAX_CASES` cases unless ``--max-cases`` says more; the disk
a sweep will write is estimated before it starts (:func:`sweep_disk_bytes`) from what its case
folders keep (``--keep``): ``summary.json`` (a few kB, more with more lines), ``wall.csv``
(rows growing like the resolution) and, with ``--keep all``, the fields (about 150 bytes per
node: ``field.npz`` 80, ``field.vtu`` 31-65), the report and the figures; the sizes that depend
on the geometry are measured on the pre-solves of a few of its cases (:func:`sweep_sample`).
The sweep is refused if the estimate exceeds the free space.

This module imports only the standard library at module level.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass

from .errors import ParameterError

#: Peak bytes per node of a solve (measured 186-274), with a margin.
BYTES_PER_NODE_SOLVE = 350
#: Peak bytes per node of a solve followed by writing the results folder (measured 253-298:
#: field.vtu is written one array at a time, granflow.export), with a margin (the allocator
#: keeps some of what was freed).
BYTES_PER_NODE_WRITE = 400
#: Memory kept free for what does not grow with the nodes (modules imported to write, buffers).
FIXED_BYTES = 300 * 2**20
#: The coarse resolution of the pre-solve that measures the node count of a geometry.
ESTIMATE_RESOLUTION = 12
#: Nodes per ``resolution**2`` taken as a bound when deciding whether to pre-solve at all (the
#: largest measured is 680, a rough free surface; a steep weightless hopper with 46 regions 860).
NODES_PER_N2_BOUND = 4000
#: Nodes per ``resolution**2`` of the default case (resolution 12), used when no pre-solve works.
DEFAULT_NODES_PER_N2 = 225
#: Bytes a results folder takes per node (field.npz 80-84, float64; field.vtu 31-65, float32
#: and compressed; disc.vtu 2-3; measured at resolutions 12 to 48 of the default, radial-top
#: and filling cases, 3 000 to 500 000 nodes).
DISK_BYTES_PER_NODE = 150
#: Bytes of a row of wall.csv (116-117 measured: seven numbers written with all their digits).
DISK_BYTES_PER_WALL_ROW = 120
#: Bytes of the report.html of a folder without figures (4-7.5 kB measured), with a margin.
DISK_BYTES_REPORT = 20_000
#: Bytes the figures add to a results folder (four PNGs and their copies in report.html; 1.2 MB).
DISK_BYTES_FIGURES = 1_500_000
#: The block a file system stores files in (ext4, XFS): a small file takes a whole one.
DISK_BLOCK = 4096
#: When no sample case solves: wall.csv rows per resolution (55 in the default case, 107 the
#: largest measured, a weightless hopper) and the bytes of summary.json (1.4 kB without lines,
#: 6.3 kB with the default case's nine, about 560 B a line).
DEFAULT_WALL_ROWS_PER_N = 110
DEFAULT_SUMMARY_BYTES = 15_000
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
    """A size for a message: ``2.6 TB``, ``7.6 GB``, ``31 MB``, ``0.5 MB``, ``6.3 kB``."""
    for unit, size in (("TB", 1e12), ("GB", 1e9)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    if nbytes < 1e5:
        return f"{nbytes / 1e3:.2g} kB"
    return f"{nbytes / 1e6:.2g} MB"


@dataclass(frozen=True)
class Sample:
    """What a coarse pre-solve of a problem tells of the size of its results folder at any
    resolution ``N``: nodes ``nodes_per_n2 * N**2``, wall.csv rows ``wall_rows_per_n * N``
    (the wall's nodes grow like the resolution) and the bytes of ``summary.json`` (which grow
    with the number of lines only)."""

    nodes_per_n2: float
    wall_rows_per_n: float
    summary_bytes: int

    def largest(self, other: "Sample") -> "Sample":
        return Sample(max(self.nodes_per_n2, other.nodes_per_n2), max(self.wall_rows_per_n, other.wall_rows_per_n),
                      max(self.summary_bytes, other.summary_bytes))


_SAMPLES = {}


def sample(problem, resolution: int = ESTIMATE_RESOLUTION) -> Sample | None:
    """The :class:`Sample` of ``problem``'s geometry: a solve at ``resolution`` (or twice that,
    if the coarser net fails); ``None`` if both fail.  Kept per geometry within the process."""
    import json
    from dataclasses import replace

    from .errors import GranflowError
    from .silo import solve_hopper

    key = replace(problem, resolution=resolution)
    if key not in _SAMPLES:
        _SAMPLES[key] = None
        for resolution in (resolution, 2 * resolution):
            try:
                result = solve_hopper(replace(problem, resolution=resolution))
            except GranflowError:
                continue  # a coarse net that fails (e.g. an unresolved surcharge corner): try finer
            summary = len(json.dumps(result.summary, indent=2)) + 1  # as granflow.save writes it
            # A radial top whose net folded was marched from a finer arc (at most
            # silo.solve.MAX_ARC_INTERVALS): its nodes grow with that arc's intervals, which the
            # finer resolutions need too (counted per resolution**2 they would be overestimated
            # there by the refinement squared; below the refined arc, by at most that cap's net).
            n = resolution * (result.summary.get("radial_field") or {}).get("arc_refinement", 1)
            _SAMPLES[key] = Sample(result.summary["nodes"] / n**2, len(result.wall["x"]) / n, summary)
            break
    return _SAMPLES[key]


def nodes_per_n2(problem, resolution: int = ESTIMATE_RESOLUTION) -> float | None:
    """Nodes per ``resolution**2`` of ``problem``'s geometry (:func:`sample`), ``None`` if its
    coarse runs fail."""
    found = sample(problem, resolution)
    return None if found is None else found.nodes_per_n2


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
        # a bin adds rows of the net's width, about resolution per half-width of its height
        bound = NODES_PER_N2_BOUND * (1.0 + problem.geometry.bin_height / (0.5 * problem.geometry.top_width))
        if workers * memory_needed(problem, write, bound) <= available:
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


def sweep_sample(problems) -> tuple[Sample, bool]:
    """The :class:`Sample` of a sweep's cases: the largest values of :data:`DISK_SAMPLE_CASES`
    of them (first, middle, last), each pre-solved at :data:`ESTIMATE_RESOLUTION` (or its own
    resolution if coarser).  Returns ``(sample, measured)``; ``measured`` is False when none of
    them solved and the defaults (:data:`DEFAULT_NODES_PER_N2` ...) are used."""
    problems = list(problems)
    picks = sorted({0, len(problems) // 2, len(problems) - 1}) if problems else []
    found = None
    for problem in (problems[i] for i in picks[:DISK_SAMPLE_CASES]):
        value = sample(problem, min(problem.resolution, ESTIMATE_RESOLUTION))
        if value is not None:
            found = value if found is None else found.largest(value)
    if found is None:
        return Sample(float(DEFAULT_NODES_PER_N2), float(DEFAULT_WALL_ROWS_PER_N), DEFAULT_SUMMARY_BYTES), False
    return found, True


def sweep_nodes_per_n2(problems) -> tuple[float, bool]:
    """Nodes per resolution**2 of a sweep's cases (:func:`sweep_sample`): ``(value, measured)``."""
    found, measured = sweep_sample(problems)
    return found.nodes_per_n2, measured


def _on_disk(nbytes) -> int:
    """``nbytes`` of a file rounded up to whole :data:`DISK_BLOCK` blocks, as a file system stores it."""
    return DISK_BLOCK * math.ceil(nbytes / DISK_BLOCK)


def case_disk_bytes(problem, figures: bool, found: Sample, keep: str = "all") -> int:
    """Estimated disk one case folder takes that keeps ``keep`` (``granflow sweep --keep``):
    the folder, ``summary.json``; with ``tables`` also ``wall.csv``, whose rows grow like the
    resolution; with ``all`` also the fields, which grow like the nodes, ``report.html`` and,
    if ``figures``, the figures.  Files count in whole blocks (a summary-only case of 6 kB
    takes 12 kB of disk with its folder)."""
    summary = 1.1 * found.summary_bytes + 1000  # the sample's, and room for the digits of other inputs
    need = DISK_BLOCK + _on_disk(summary)  # the folder and summary.json
    if keep == "summary":
        return need
    need += _on_disk(DISK_BYTES_PER_WALL_ROW * found.wall_rows_per_n * problem.resolution * 1.05)
    if keep == "all":
        fields = DISK_BYTES_PER_NODE * found.nodes_per_n2 * problem.resolution**2
        need += _on_disk(fields) + 4 * DISK_BLOCK + DISK_BYTES_REPORT + (DISK_BYTES_FIGURES if figures else 0)
    return need


def sweep_disk_bytes(problems, figures: bool, found, keep: str = "all") -> int:
    """Estimated bytes the case folders of ``problems`` take (:func:`case_disk_bytes`), from the
    sweep's :class:`Sample` ``found`` (:func:`sweep_sample`; a number is taken for its nodes per
    resolution**2, with the other values' defaults)."""
    if not isinstance(found, Sample):
        found = Sample(float(found), float(DEFAULT_WALL_ROWS_PER_N), DEFAULT_SUMMARY_BYTES)
    return int(sum(case_disk_bytes(p, figures, found, keep) for p in problems))


def free_disk(folder) -> int:
    """Free bytes on the file system that holds (or will hold) ``folder``."""
    from pathlib import Path

    ancestor = Path(folder).absolute()
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    return shutil.disk_usage(ancestor).free


#: What ``--keep`` keeps, in the disk estimate's line.
KEEP_WORDS = {"summary": "summary.json", "tables": "summary.json and wall.csv", "all": "every file"}


def check_sweep(problems, out, figures: bool, workers: int | None, echo=print, keep: str = "all") -> int:
    """Before a sweep starts: refuse it if its largest-resolution case, run by ``workers`` local
    processes at once (``None``: on a cluster, not checked), does not fit in memory; print the
    disk its case folders will take (keeping ``keep``, :func:`case_disk_bytes`) as one line;
    refuse it if the free space is less.  Returns the estimated bytes."""
    problems = list(problems)
    if not problems:
        return 0
    found, measured = sweep_sample(problems)
    if workers:
        largest = max(problems, key=lambda p: p.resolution)
        check_memory(largest, write=keep == "all", workers=min(workers, len(problems)), per_n2=found.nodes_per_n2)
    need = sweep_disk_bytes(problems, figures, found, keep)
    free = free_disk(out)
    n = len(problems)
    basis = f"{found.nodes_per_n2:.0f} nodes per resolution^2" + ("" if measured else ", the default case's")
    echo(f"estimated disk use: {_gb(need)} for {n} case(s) (about {_gb(need / n)} each, keeping "
         f"{KEEP_WORDS[keep]}, {basis}); {_gb(free)} free")
    if need > free:
        advice = "use --no-figures, " if keep == "all" and figures else ""
        advice += "keep less (--keep), " if keep != "summary" else ""
        raise ParameterError("out", f"the sweep needs about {_gb(need)} of disk, more than the {_gb(free)} free "
                             f"where {str(out)!r} is; free space, choose another --out, {advice}or lower --resolution")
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

#: The solvable domain of docs/solvable_domain.md: inside it a run solves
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


def _outside_the_silo_domain(values: dict) -> str | None:
    """Why a silo's inputs lie outside the domain docs/silo.md states, or ``None``: the wedge silo
    filling under a flat top with ``phi_w <= phi - 2`` deg, or under the deep top (filling, or the
    passive bin: past the deep top's characteristic limit it stops at the named limit), where a
    characteristic of the bin's wall state enters the hopper at the transition."""
    import math

    from .physics import Wall, corner_transition, wall_psi

    if values["geometry"] != "wedge":
        return "a cone below a cylinder (docs/silo.md: the cone stops at the flat-top cone's limits)"
    passive = values["state"] in ("discharge", "passive")
    if passive and values["bin_state"] == "active":
        return None  # the switch: the run reports the transition's values and stops (status 1)
    if passive and values["top"] == "flat":  # the passive bin: it reports its lines and stops (status 1)
        if values["phi_w"] > values["phi"] - 2.0:
            return "a passive bin under a flat top with phi_w above phi - 2 deg (a known solver failure)"
        if values["phi_w"] < 3.0 and values["surcharge"] == 0.0:
            return "a passive bin's free-surface corner with phi_w below 3 deg (a known solver failure)"
        return None
    if not passive and values["top"] == "flat" and values["phi_w"] > values["phi"] - 2.0:
        if values["surcharge"] == 0.0:
            return "a filling silo's free-surface corner with phi_w above phi - 2 deg (a known solver failure)"
        return "a filling silo with phi_w above phi - 2 deg (a known solver failure of its near-rough walls)"
    if passive:
        return None
    phi, phi_w, theta = (math.radians(values[k]) for k in ("phi", "phi_w", "theta_w"))
    psi_bin = float(wall_psi(0.5 * math.pi, phi, phi_w, "active", 0.5 * math.pi))
    psi_hopper = float(wall_psi(theta + 0.5 * math.pi, phi, phi_w, "active", psi_bin))
    up = (math.cos(theta), math.sin(theta))
    kind, _ = corner_transition(psi_bin, psi_hopper, (-up[0], -up[1]),
                                lambda d: up[0] * d[1] - up[1] * d[0] < -1e-12 and d[1] < -1e-12, phi, (-1.0, 1.0))
    sigma_n, tau = Wall(theta + 0.5 * math.pi, phi, phi_w).tractions(1.0, psi_bin)
    if kind == "determinate" and 0.0 <= tau <= math.tan(min(phi_w, phi)) * sigma_n * (1.0 + 1e-12):
        return ("the hopper wall in the bin's domain of determinacy at the transition (docs/silo.md: solved where "
                "the bin's field meets the whole hopper wall; the line that must leave the wall further down "
                "otherwise is not built)")
    return None


def documented_domain(inputs: dict) -> str | None:
    """``None`` if docs/solvable_domain.md states that hopper ``inputs`` (the keys of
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
    if values["bin_height"] > 0.0:
        outside = _outside_the_silo_domain(values)
        if outside:
            return outside
    if values["geometry"] != "wedge":
        return "a cone's flat top (docs/conical.md: it solves where its first line reaches the outlet)"
    low, high = DOMAIN_THETA_W
    if not low <= values["theta_w"] <= high:
        return f"theta_w outside [{low:g}, {high:g}] deg"
    low, high = DOMAIN_PHI
    if not low <= values["phi"] <= high:
        return f"phi outside [{low:g}, {high:g}] deg"
    if values["theta_w"] < 13.0 and values["phi_w"] < 5.0:
        # a known solver failure, not a limit: theta_w = 10, phi_w = 0 finds its corner field and
        # a line node of region 3 fails (docs/solvable_domain.md)
        return "a smooth steep wall (theta_w < 13 and phi_w < 5 deg: a known solver failure)"
    return None
