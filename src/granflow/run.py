"""One run: solve a hopper problem and write its results folder.

* :func:`save` writes the results folder of a :class:`~granflow.results.HopperResult`
  (``granflow.save``): ``wall.csv``, ``field.npz``, the ParaView files (:mod:`granflow.export`),
  the figures (:mod:`granflow.plotting`), ``report.html`` (:mod:`granflow.report`) and
  ``summary.json`` last, all in a staging folder that replaces the target whole
  (:func:`granflow.outdir.staged`).
* :func:`run_case` is the single-run path: solve, then save.  ``granflow hopper`` calls it, and
  so does every case of a sweep (:func:`granflow.sweep.case_row`).

The layer: above the result type (:mod:`granflow.results`) and its presentation, which it
calls; below the interface (:mod:`granflow.cli`, :mod:`granflow.sweep`), which calls it.  The
solver is imported when a case is run, so that ``granflow.save`` does not load it.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from . import _overlap, export, plotting, report
from .errors import NumericalError
from .outdir import staged
from .results import WALL_COLUMNS, check_keep


def save(result, path, figures=True, keep="all") -> Path:
    """Write the results folder ``path`` of ``result`` atomically, replacing an existing one whole.

    Only a missing or empty folder or a granflow results folder is replaced; anything else
    is a ``ParameterError`` of ``out`` (:mod:`granflow.outdir` has the rules, the atomic
    exchange and the clean-up of what killed runs left).

    ``figures=False`` skips the PNG figures (:mod:`granflow.plotting`); ``report.html`` is
    then written with the tables only.  ``keep`` (:data:`granflow.results.KEEP`) says which
    files are written at all: ``"all"`` the whole folder, ``"tables"`` only ``summary.json`` and
    ``wall.csv``, ``"summary"`` only ``summary.json`` (a sweep's lean case folders; the
    others are not written, rather than written and deleted).  Returns the folder's ``Path``.
    """
    check_keep(keep)
    with staged(path) as staging:
        if keep != "summary":
            _write_csv(staging / "wall.csv", result.wall, [c for c in WALL_COLUMNS if c in result.wall])
        if keep == "all":
            _write_fields(result, staging, figures)
        with open(staging / "summary.json", "w", encoding="utf-8") as fh:
            json.dump(result.summary, fh, indent=2, allow_nan=False)
            fh.write("\n")
    return Path(path)


def run_case(problem, out, figures=True, keep="all"):
    """Solve ``problem`` (a :class:`~granflow.problem.HopperProblem`) and write its results folder
    ``out`` (keeping ``keep``, :func:`save`); the :class:`~granflow.results.HopperResult`.

    What ``granflow hopper`` does after checking its inputs and its folder, and what each case of
    a sweep does; a failure raises (a sweep turns it into the case's row).
    """
    from .silo import solve_hopper

    result = solve_hopper(problem)
    save(result, out, figures=figures, keep=keep)
    return result


#: The figures a forked child draws while the parent draws the others and writes field.vtu
#: (:func:`granflow._overlap.figures_in_a_child`): about half of the drawing each.
CHILD_FIGURES = ("mesh.png", "wall_pressure.png")


def _write_fields(result, staging, figures):
    """``field.npz``, the ParaView files, the figures (if ``figures``) and ``report.html``."""
    # uncompressed: float fields shrink by a third at most, and compression costs 30 times the write
    np.savez(staging / "field.npz", **result.field)
    # the cells and point data once, for field.vtu and the figures; without figures field.vtu
    # makes and writes its arrays one at a time (a large run's memory stays near the result's)
    mesh = export.net_mesh(result) if figures else None
    if not figures:
        export.write_vtu(result, staging, mesh=mesh)
        names = []
    else:  # the figures, half in a child process, beside field.vtu on a thread (granflow._overlap)
        from concurrent.futures import ThreadPoolExecutor

        names = plotting.figure_names(result)

        def draw(which):
            plotting.save_figures(result, staging, mesh=mesh, names=which)

        with _overlap.figures_in_a_child(draw, [n for n in names if n in CHILD_FIGURES]) as theirs:
            with ThreadPoolExecutor(1) as pool:
                written = pool.submit(export.write_vtu, result, staging, mesh=mesh)
                try:
                    plotting.save_figures(result, staging, mesh=mesh, names=[n for n in names if n not in theirs])
                finally:
                    written.result()  # (its error, if any, raised here: the folder is then not committed)
    report.write_report(result.summary, staging, names)


def _write_csv(path, columns, names):
    for name in names:
        if not np.all(np.isfinite(np.asarray(columns[name], dtype=float))):
            raise NumericalError(f"non-finite value in column {name!r} of {path.name}")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for row in zip(*(columns[n] for n in names)):
            writer.writerow([_fmt(v) for v in row])


def _fmt(value):
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))
