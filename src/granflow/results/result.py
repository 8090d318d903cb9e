"""The result of a hopper run, :class:`HopperResult`, and :func:`load`, which reads a results
folder back into one.

A results folder holds ``summary.json`` (inputs, version, status, counts, run time and the key
results; written last, its presence marks a complete folder), ``wall.csv`` (the wall from the top
corner down to the outlet, :data:`WALL_COLUMNS`), ``field.npz`` (every node of every region and
every discontinuity line) and what is derived from them: ``field.vtu``, ``disc.vtu``, the figures
and ``report.html``.  A sweep's case folder may be kept lean (:data:`KEEP`): ``summary.json``
alone, or with ``wall.csv``.  The folder is written by :func:`granflow.save`
(:mod:`granflow.run`); :func:`load` reads ``summary.json``, ``wall.csv`` and ``field.npz`` back.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from pathlib import Path

import numpy as np

from ..errors import GranflowError, ParameterError

WALL_COLUMNS = ("x", "y", "s", "sigma_n", "tau", "u_t", "region")


@dataclass
class HopperResult:
    """The outcome of :func:`granflow.solve_hopper`.

    Attributes
    ----------
    status : int
        0 on success.
    message : str
        What was computed, in one line.
    inputs : dict
        The effective inputs (``HopperProblem.inputs()``), enough to repeat the run.
    summary : dict
        Key results (JSON-serialisable), as written to ``summary.json``.
    field : dict of ndarray
        Per node: ``x, y`` (m), ``p`` (Pa), ``psi`` (rad, in [0, pi)), ``region``, the net
        indices ``alpha_line, beta_line, generation`` and ``below_outlet``; see docs/results.md.
    wall : dict of ndarray
        Columns of ``wall.csv`` (:data:`WALL_COLUMNS`).
    """

    status: int
    message: str
    inputs: dict
    summary: dict
    field: dict = dataclass_field(repr=False)
    wall: dict = dataclass_field(repr=False)
    #: The solver's state (:class:`granflow.silo.solution.Solution`: the regions' nets and velocities,
    #: the lines); not saved, ``None`` after :func:`load`.
    solution: object = dataclass_field(default=None, repr=False, compare=False)

    def save(self, path, figures=True, keep="all") -> Path:
        """Deprecated alias of :func:`granflow.save` (``granflow.save(result, path, figures, keep)``),
        kept for one release: it warns ``DeprecationWarning`` and writes the same folder.

        The writer of a results folder draws the figures and writes the ParaView files and the
        report, so it lives above them (:mod:`granflow.run`); this type stays below them.
        """
        import warnings

        warnings.warn("HopperResult.save is deprecated and will be removed in the next release: use "
                      "granflow.save(result, path, figures=..., keep=...)", DeprecationWarning, stacklevel=2)
        from ..run import save  # the deprecated alias: the only import of this module above its layer

        return save(self, path, figures=figures, keep=keep)


#: What a results folder keeps (``granflow sweep --keep``), and the files each choice writes
#: (``all``: those of every folder; ``disc.vtu`` if there are lines, and the figures, besides).
KEEP = {"summary": ("summary.json",), "tables": ("summary.json", "wall.csv"),
        "all": ("summary.json", "wall.csv", "field.npz", "field.vtu", "report.html")}


def check_keep(keep) -> str:
    """``keep`` if it is one of :data:`KEEP`, else a ``ParameterError`` naming ``keep``."""
    if keep not in KEEP:
        raise ParameterError("keep", f"must be one of {', '.join(KEEP)}, got {keep!r}")
    return keep


def load(path) -> HopperResult:
    """Read a results folder written by :func:`granflow.save` back into a result object."""
    folder = Path(path)
    summary_file = folder / "summary.json"
    if not summary_file.is_file():
        raise GranflowError(f"{str(folder)!r} is not a complete granflow results folder (no summary.json)")
    with open(summary_file, encoding="utf-8") as fh:
        summary = json.load(fh)
    missing = [name for name in ("field.npz", "wall.csv") if not (folder / name).is_file()]
    if missing:  # a sweep's case folder kept lean (--keep summary or tables)
        raise GranflowError(f"{str(folder)!r} holds no {' and no '.join(missing)} (a sweep case kept with --keep "
                            "summary or tables): only its summary.json can be read")
    with np.load(folder / "field.npz") as data:
        field_arrays = {k: data[k] for k in data.files}
    with open(folder / "wall.csv", newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = [[float(v) for v in r] for r in reader]
    table = np.array(rows, dtype=float).reshape(-1, len(header))
    wall = {name: table[:, i] for i, name in enumerate(header)}
    if "region" in wall:
        wall["region"] = wall["region"].astype(np.int64)
    return HopperResult(
        status=int(summary.get("status", 0)),
        message=str(summary.get("message", "")),
        inputs=dict(summary.get("inputs", {})),
        summary=summary,
        field=field_arrays,
        wall=wall,
    )
