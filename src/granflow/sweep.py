"""Parameter sweeps: a grid of hopper cases, each solved and saved as ``granflow hopper`` does.

* :func:`parse_values` reads a sweep value: a list ``5,11.5,20``, a range ``start:stop:step``
  or a mix (``5,10:20:5``); single values are allowed.
* :func:`build_cases` forms the Cartesian product of the swept values over fixed base inputs;
  each case's folder is named after its swept values (``phi_w=11.5,theta_w=23``).
* :func:`case_row` is one case: :func:`granflow.run.run_case` (the code path of ``granflow
  hopper``) and the row of ``sweep.csv``; it never raises for a failed case, it reports it.
* :func:`run_sweep` runs the cases not yet finished, in local processes or on a dask
  distributed cluster, then writes ``sweep.csv`` and the overlay ``sweep_wall_pressure.png``;
  each case folder keeps what ``keep`` says (``summary.json``; by default also ``wall.csv``;
  or everything ``granflow hopper`` writes).

A case is finished when its folder holds a ``summary.json`` whose ``inputs`` are the case's
(and the other files its ``keep`` keeps):
:func:`granflow.save` writes a results folder whole (``summary.json`` last, inside a staging
folder that replaces the target only when complete), so a sweep that is interrupted and run
again skips the finished cases and recomputes the others, losing none.  ``sweep.csv`` is
rewritten after every finished case (the others ``pending``), and no local worker process
outlives an interrupted, terminated or killed sweep (:mod:`granflow._workers`).

A sweep deletes nothing it did not write: its folder must be missing, empty or the folder of
an earlier sweep (it may also hold the sweep's configuration file), and a case folder is
replaced only if it is missing, empty or a granflow results folder
(:func:`granflow.outdir.check_sweep_out`); otherwise the sweep stops before its first case.

Only the standard library is imported at module level; numpy, matplotlib, tqdm and dask are
imported where they are used.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

from ._files import atomic_file
from .config import HOPPER_OPTIONS, Option
from .errors import ConfigError

#: Columns of ``sweep.csv`` after the swept parameters.
RESULT_COLUMNS = ("status", "n_discontinuities", "wall_sigma_n_max", "wall_sigma_n_mean", "transition_ratio",
                  "discharge_rate", "runtime_s")
#: The result columns of a ``sweep.csv`` written before the silo's column (still recognised as granflow's).
EARLIER_RESULT_COLUMNS = (("status", "n_discontinuities", "wall_sigma_n_max", "wall_sigma_n_mean", "discharge_rate",
                           "runtime_s"),)
#: The ``sweep.csv`` row of a case not finished yet (the table is rewritten after each case).
PENDING_ROW = {**dict.fromkeys(RESULT_COLUMNS), "status": "pending"}
CSV_NAME = "sweep.csv"
#: The largest share of a sweep's time spent rewriting ``sweep.csv`` as cases finish.
TABLE_TIME_SHARE = 0.05
OVERLAY_NAME = "sweep_wall_pressure.png"
#: A range that would give more values than this is taken for a typo.
MAX_RANGE_VALUES = 10_000
#: A range includes its stop when it lies within this fraction of a step of the grid.
RANGE_TOLERANCE = 1e-9
SYNTAX = "use a value, a list such as 5,11.5,20 or a range start:stop:step"


# ---------------------------------------------------------------------------------------------
# Sweep values
# ---------------------------------------------------------------------------------------------


def parse_values(option: Option, text: str, where: str | None = None) -> list:
    """The values of a sweep option written as text: items separated by commas, each a value or
    (for numbers) a range ``start:stop:step``.

    A range runs from ``start`` in steps of ``step`` (whose sign must lead toward ``stop``) and
    includes ``stop`` when ``stop`` lies on the grid to within ``RANGE_TOLERANCE`` of a step
    (``0.1:0.3:0.1`` is 0.1, 0.2, 0.3; ``10:30:7`` is 10, 17, 24); values are rounded to 12
    significant digits, so round-off does not show in folder names.  Repeated values are kept
    once, in the order first given.
    """
    where = where or option.flag
    items = [item.strip() for item in str(text).split(",")]
    values = []
    for item in items:
        if not item:
            raise _syntax(option, where, text, "an empty item")
        if ":" in item:
            values.extend(_range(option, item, where, text))
        else:
            values.append(_scalar(option, item, where, text))
    return _unique(values)


def sweep_values(option: Option, value, where: str) -> list:
    """The values of a sweep key of a configuration file: a value, an array or a text as in
    :func:`parse_values`."""
    from .config import check_value

    if isinstance(value, list):
        if not value:
            raise ConfigError(f"{where} is an empty array; {SYNTAX}", option.name)
        return _unique([check_value(option, v, f"each value of {where}") for v in value])
    if isinstance(value, str):
        return parse_values(option, value, where)
    return [check_value(option, value, where)]


def _syntax(option, where, text, reason):
    return ConfigError(f"{where}: bad sweep value {text!r} ({reason}); {SYNTAX}", option.name)


def _scalar(option, item, where, text):
    if option.kind is str:
        if option.choices and item not in option.choices:
            raise _syntax(option, where, text, f"{item!r} is not one of {', '.join(option.choices)}")
        return item
    try:
        value = int(item) if option.kind is int else float(item)
    except ValueError:
        word = "an integer" if option.kind is int else "a number"
        raise _syntax(option, where, text, f"{item!r} is not {word}") from None
    if option.kind is float and not math.isfinite(value):
        raise _syntax(option, where, text, f"{item!r} is not finite")
    return value


def _range(option, item, where, text):
    if option.kind is str:
        raise _syntax(option, where, text, f"a range {item!r} of a text option")
    parts = item.split(":")
    if len(parts) != 3:
        raise _syntax(option, where, text, f"the range {item!r} needs start:stop:step")
    start, stop, step = (_scalar(option, part.strip(), where, text) for part in parts)
    if step == 0:
        raise _syntax(option, where, text, f"the range {item!r} has step 0")
    steps = (stop - start) / step
    if steps < -RANGE_TOLERANCE:
        raise _syntax(option, where, text, f"the step of {item!r} leads away from its stop")
    n = math.floor(steps + RANGE_TOLERANCE)
    if n + 1 > MAX_RANGE_VALUES:
        raise _syntax(option, where, text, f"the range {item!r} has {n + 1} values, more than {MAX_RANGE_VALUES}")
    if option.kind is int:
        return [start + i * step for i in range(n + 1)]
    values = [float(f"{start + i * step:.12g}") for i in range(n + 1)]
    if abs(steps - round(steps)) <= RANGE_TOLERANCE * max(1.0, abs(steps)):
        values[-1] = stop  # stop lies on the grid: exactly, without round-off
    return values


def _unique(values):
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def format_value(value) -> str:
    """A value as it appears in a folder name and a plot label (``23``, ``11.5``, ``flat``)."""
    if isinstance(value, float):
        return f"{value:.12g}"
    return str(value)


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One case of a sweep: its swept values, its full inputs and its folder name."""

    swept: dict
    inputs: dict

    @property
    def name(self) -> str:
        if not self.swept:
            return "case"
        return ",".join(f"{k}={format_value(self.swept[k])}" for k in sorted(self.swept))


def build_cases(base: dict, swept: dict) -> list:
    """The Cartesian product of the ``swept`` values (name -> list) over the ``base`` inputs.

    The product runs over the parameters in the order of :data:`HOPPER_OPTIONS` (the last one
    varies fastest).
    """
    names = [option.name for option in HOPPER_OPTIONS if option.name in swept]
    cases = []
    for combo in itertools.product(*(swept[name] for name in names)):
        values = dict(zip(names, combo))
        cases.append(Case(swept=values, inputs={**base, **values}))
    seen = {}
    for case in cases:
        if case.name in seen:
            raise ConfigError(f"two cases share the folder name {case.name!r}: give values that differ "
                              "in their first 12 significant digits")
        seen[case.name] = case
    return cases


# ---------------------------------------------------------------------------------------------
# One case
# ---------------------------------------------------------------------------------------------


def summary_row(summary: dict) -> dict:
    """The ``sweep.csv`` values of a solved case, from its ``summary.json``."""
    return {
        "status": "ok",
        "n_discontinuities": len(summary.get("discontinuities", [])),
        "wall_sigma_n_max": summary["wall_sigma_n_max"],
        "wall_sigma_n_mean": summary["wall_sigma_n_mean"],
        # a silo's sigma_n just below the transition over just above (none without a bin)
        "transition_ratio": (summary.get("transition") or {}).get("ratio"),
        "discharge_rate": summary.get("discharge_rate"),  # none in the filling state
        "runtime_s": summary["runtime_s"],
    }


def failure_status(exc: BaseException) -> str:
    """``ErrorClass: message`` on one line."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}".rstrip(": ")


def case_row(inputs: dict, folder: str, figures: bool = True, keep: str = "all") -> dict:
    """Solve and save one case (:func:`granflow.run.run_case`, as ``granflow hopper`` does,
    keeping ``keep``); the ``sweep.csv`` values, with ``status`` the error if it failed.

    Any exception of the case is reported in the row (a failed case does not stop a sweep);
    ``runtime_s`` is then the time until the failure.
    """
    start = time.perf_counter()
    try:
        from .problem import HopperProblem
        from .run import run_case

        result = run_case(HopperProblem.from_inputs(**inputs), folder, figures, keep)
        return summary_row(result.summary)
    except Exception as exc:  # noqa: BLE001 - every failure of a case is a row of the sweep
        row = dict.fromkeys(RESULT_COLUMNS)
        row["status"] = failure_status(exc)
        row["runtime_s"] = time.perf_counter() - start
        transition = getattr(exc, "transition", None)  # a silo's switch: its values are known
        if transition is not None:
            row["transition_ratio"] = transition["ratio"]
        return row


def finished_row(case: Case, folder: Path, keep: str = "summary"):
    """The row of a case whose folder is complete with the case's inputs and holds the files
    that ``keep`` keeps (:data:`granflow.results.KEEP`: a case kept leaner before is run
    again), else ``None``."""
    from .results import KEEP

    if not all((folder / name).is_file() for name in KEEP[keep]):
        return None
    summary_file = folder / "summary.json"
    try:
        with open(summary_file, encoding="utf-8") as fh:
            summary = json.load(fh)
    except (OSError, ValueError):
        return None
    if summary.get("inputs") != case.inputs:
        return None
    try:
        return summary_row(summary)
    except KeyError:
        return None


# ---------------------------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------------------------


@dataclass
class SweepReport:
    """What :func:`run_sweep` did: one row per case (in case order) and the counts."""

    cases: list
    rows: list
    ran: list
    skipped: list
    csv_path: Path
    overlay_path: Path | None

    @property
    def failed(self) -> list:
        return [case for case, row in zip(self.cases, self.rows) if row["status"] != "ok"]


def run_sweep(cases, out, jobs=None, scheduler=None, figures=True, overlay=True, echo=print,
              inputs=(), keep="tables") -> SweepReport:
    """Run the unfinished ``cases`` into ``out/<case name>/``, then write ``sweep.csv`` and the overlay.

    Parameters
    ----------
    cases : list of Case
    out : path
        The sweep folder (created if missing): missing, empty or the folder of an earlier sweep;
        each case folder in it is replaced only if it is missing, empty or a granflow results
        folder (:func:`granflow.outdir.check_sweep_out`; else a ``ParameterError`` before any
        case runs).
    jobs : int, optional
        Local worker processes (default: the number of CPUs); 1 runs the cases in this process.
    scheduler : str, optional
        Address of a dask distributed scheduler to run the cases on instead.
    figures, overlay : bool
        Draw each case's figures (with ``keep="all"``); draw ``sweep_wall_pressure.png`` (not
        with ``keep="summary"``: it is drawn from the cases' ``wall.csv``).
    echo : callable
        Where the progress lines go.
    inputs : list of path
        The input files (the ``--config`` file): the sweep folder may hold them besides
        granflow's own, a case folder may not.
    keep : str
        What each case folder keeps (:data:`granflow.results.KEEP`): ``"summary"``
        (``summary.json``), ``"tables"`` (and ``wall.csv``, the default) or ``"all"`` (every
        file of ``granflow hopper``); the other files are not written.  A case is finished
        when its folder holds those files (:func:`finished_row`).

    ``sweep.csv`` is written (whole, atomically) before the first case and again after each
    finished one, so an interrupted sweep leaves a valid table: the cases not finished yet
    have the status ``pending`` and empty results (in a large sweep the table is rewritten
    less often, see :class:`_Table`; the finished cases' folders are complete either way).
    """
    from contextlib import closing

    from .outdir import check_sweep_out, leftovers, recover
    from .results import check_keep

    check_keep(keep)
    real = check_sweep_out(out, [case.name for case in cases], inputs)
    out = Path(out)
    real.mkdir(parents=True, exist_ok=True)  # real: also where a link to a folder not made yet points
    for name, found in leftovers(real).items():  # of a sweep that was killed
        recover(real / name, found)
    rows, todo, skipped = _finished(cases, out, keep, echo)
    jobs = jobs or os.cpu_count() or 1
    if todo:
        where = f"on the dask cluster at {scheduler}" if scheduler else (
            "in this process" if min(jobs, len(todo)) == 1 else f"in {min(jobs, len(todo))} processes")
        echo(f"running {len(todo)} of {len(cases)} case(s) {where}")
    folders = [str((out / cases[i].name).resolve()) for i in todo]
    inputs = [cases[i].inputs for i in todo]
    runner = _run_dask if scheduler else _run_local
    table = _Table(out / CSV_NAME, cases, rows)
    # closing: an interrupt stops the workers here, not whenever the generator is collected
    with closing(runner(inputs, folders, (figures, keep), jobs, scheduler)) as finished:
        for k, row in finished:
            rows[todo[k]] = row
            table.update()  # an interrupted sweep leaves the table of what finished
    csv_path = table.write()
    for i in todo:  # after the progress bar has gone
        if rows[i]["status"] != "ok":
            echo(f"case {cases[i].name} failed: {rows[i]['status']}")
    overlay_path = None
    if overlay and keep == "summary":
        echo(f"{OVERLAY_NAME} not drawn: the case folders keep no wall.csv (--keep summary)")
    elif overlay:
        overlay_path = _overlay(out, cases, rows)
    return SweepReport(cases=cases, rows=rows, ran=[cases[i] for i in todo], skipped=skipped, csv_path=csv_path,
                       overlay_path=overlay_path)


def _finished(cases, out, keep, echo):
    """The rows of the cases already finished in ``out`` (``None`` for the others), the indices of
    those to run, and the finished cases (said with ``echo``)."""
    rows = [finished_row(case, out / case.name, keep) for case in cases]
    todo = [i for i, row in enumerate(rows) if row is None]
    skipped = [case for case, row in zip(cases, rows) if row is not None]
    if skipped:
        echo(f"skipping {len(skipped)} finished case(s) (summary.json present with the same inputs, and the "
             f"files --keep {keep} keeps)")
    return rows, todo, skipped


class _Table:
    """``sweep.csv`` of a running sweep, rewritten as its cases finish.

    A rewrite after each case, except that the time spent writing stays below
    :data:`TABLE_TIME_SHARE` of the sweep's: a table of 10,000 cases takes about 0.2 s to
    write, and cases can finish faster than that.
    """

    def __init__(self, path, cases, rows):
        self.path, self.cases, self.rows = path, cases, rows
        self.write()

    def write(self) -> Path:
        start = time.monotonic()
        write_csv(self.path, self.cases, self.rows)
        end = time.monotonic()
        self.next_write = end + (end - start) / TABLE_TIME_SHARE
        return self.path

    def update(self):
        if time.monotonic() >= self.next_write:
            self.write()


def _progress(total):
    import sys

    from tqdm import tqdm

    # disable=None: a bar on a terminal, nothing when the output is a file or a pipe
    return tqdm(total=total, unit="case", desc="sweep", file=sys.stderr, disable=None, leave=False)


def _run_local(inputs, folders, saving, jobs, scheduler=None):
    """Yield ``(k, row)`` as the cases finish, in ``jobs`` spawned processes (1: in this process);
    ``saving``: the ``(figures, keep)`` of :func:`case_row`."""
    if not inputs:
        return
    workers = min(jobs, len(inputs))
    with _progress(len(inputs)) as bar:
        if workers == 1:
            for k, (case_inputs, folder) in enumerate(zip(inputs, folders)):
                row = case_row(case_inputs, folder, *saving)
                bar.update()
                yield k, row
            return
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        from . import _workers

        # spawn: the same behaviour on every platform, and no fork of a process with threads
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_start_worker, initargs=(os.getpid(),))
        done = False
        try:
            with _workers.sigterm_raises():  # SIGTERM, SIGINT: the workers are stopped in finally
                yield from _collect(pool, inputs, folders, saving, bar)
            done = True
        finally:
            if not done:
                _workers.terminate(pool)
            pool.shutdown(wait=True, cancel_futures=True)


def _collect(pool, inputs, folders, saving, bar):
    """Submit the cases to ``pool``; yield ``(k, row)`` as they finish."""
    from concurrent.futures import as_completed

    futures = {pool.submit(case_row, i, f, *saving): k for k, (i, f) in enumerate(zip(inputs, folders))}
    for future in as_completed(futures):
        try:
            row = future.result()
        except Exception as exc:  # noqa: BLE001 - a worker process died
            row = dict.fromkeys(RESULT_COLUMNS)
            row["status"] = failure_status(exc)
        bar.update()
        yield futures[future], row


#: Thread pools of the numerical libraries, limited to one thread in each worker process.
SINGLE_THREAD_ENVIRONMENT = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _start_worker(parent_pid):
    """Initializer of a local worker process: one thread, and no life beyond the sweep's."""
    from ._workers import watch_parent

    _one_thread_per_worker()
    watch_parent(parent_pid)


def _one_thread_per_worker():
    """Initializer of a local worker process, run before numpy is imported there.

    The workers already fill the cores; a BLAS thread pool in each would only compete with
    them (measured: the CPU time of a default-resolution case fell from 22 s to 7 s with one
    thread).  Values the user has set are kept.
    """
    for name, value in SINGLE_THREAD_ENVIRONMENT.items():
        os.environ.setdefault(name, value)


def _run_dask(inputs, folders, saving, jobs, scheduler):
    """Yield ``(k, row)`` as the cases finish on the dask distributed cluster at ``scheduler``."""
    from .errors import ParameterError

    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ParameterError("scheduler", "needs the dask distributed package (pip install 'granflow[dask]')") from None
    if not inputs:
        return
    try:
        client = Client(scheduler, timeout=10, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError("scheduler", f"cannot connect to the dask scheduler at {scheduler!r}: "
                             f"{' '.join(str(exc).split())}") from None
    try:
        figures, keep = saving
        futures = client.map(case_row, inputs, folders, figures=figures, keep=keep, pure=False)
        index = {future.key: k for k, future in enumerate(futures)}
        with _progress(len(inputs)) as bar:
            for future in as_completed(futures, loop=client.loop):
                try:
                    row = future.result()
                except Exception as exc:  # noqa: BLE001 - e.g. a worker that died
                    row = dict.fromkeys(RESULT_COLUMNS)
                    row["status"] = failure_status(exc)
                bar.update()
                yield index[future.key], row
    finally:
        client.close()


def write_csv(path: Path, cases, rows) -> Path:
    """``sweep.csv``: the swept parameters, then :data:`RESULT_COLUMNS`; written atomically.

    A row that is ``None`` (a case not finished yet) is :data:`PENDING_ROW`.
    """
    names = sorted({name for case in cases for name in case.swept})
    with atomic_file(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow([*names, *RESULT_COLUMNS])
        for case, row in zip(cases, rows):
            row = row or PENDING_ROW
            writer.writerow([_cell(case.swept[n]) for n in names] + [_cell(row[c]) for c in RESULT_COLUMNS])
    return path


def _cell(value):
    if value is None:  # a result a case does not have, or a case not finished yet
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _read_wall(folder: Path):
    with open(folder / "wall.csv", newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        columns = list(zip(*[[float(v) for v in row] for row in reader]))
    return {name: columns[i] for i, name in enumerate(header)}


def _overlay(out: Path, cases, rows):
    """``sweep_wall_pressure.png``: the wall pressure of every solved case, labelled by its swept values."""
    from .plotting import plot_sweep_wall_pressure

    varying = [name for name in sorted({n for c in cases for n in c.swept})
               if len({format_value(c.swept[name]) for c in cases}) > 1]
    curves = []
    for case, row in zip(cases, rows):
        if row["status"] != "ok":
            continue
        try:
            wall = _read_wall(out / case.name)
        except (OSError, ValueError, StopIteration):
            continue
        label = ", ".join(f"{n} = {format_value(case.swept[n])}" for n in varying) or case.name
        curves.append((label, wall))
    shown = ["top", "theta_w", "phi", "phi_w", "state"] + sorted({n for c in cases for n in c.swept})
    fixed = {name: cases[0].inputs[name] for name in dict.fromkeys(shown) if name not in varying} if cases else {}
    failed = sum(row["status"] != "ok" for row in rows)
    ax = plot_sweep_wall_pressure(curves, fixed=fixed, failed=failed)
    path = out / OVERLAY_NAME
    try:
        with atomic_file(path, "wb") as fh:
            ax.figure.savefig(fh, format="png", dpi=130)
    finally:
        import matplotlib.pyplot as plt

        plt.close(ax.figure)
    return path
