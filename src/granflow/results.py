"""Results of a hopper run, and the results folder they are saved to and loaded from.

A results folder holds

* ``summary.json`` -- inputs, version, status, node and region counts, run time and the key
  results (written last: its presence marks a complete folder);
* ``wall.csv`` -- the wall from the top corner down to the outlet;
* ``field.npz`` -- every node of every region, and every discontinuity line;
* ``field.vtu``, ``disc.vtu`` -- the same for ParaView: the nets as quad and triangle cells, the
  lines as line cells (:mod:`granflow.export`);
* ``mesh.png``, ``stress.png``, ``velocity.png`` (discharge only), ``wall_pressure.png`` -- the
  figures (:mod:`granflow.plotting`), unless skipped;
* ``report.html`` -- one self-contained page with the figures and the key numbers
  (:mod:`granflow.report`); without figures it holds the tables only.

A sweep's case folder may be kept lean (``keep`` of :meth:`HopperResult.save`, :data:`KEEP`):
``summary.json`` alone, or with ``wall.csv``.

The folder is written whole or not at all: everything goes to a hidden staging folder beside it
that replaces the target only when complete (:func:`granflow.outdir.staged`).  :func:`load`
reads ``summary.json``, ``wall.csv`` and ``field.npz`` back (the other files are derived from
them).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from pathlib import Path

import numpy as np

from .errors import GranflowError, NumericalError, ParameterError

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
    #: The solver's internal objects (nets, lines); not saved, ``None`` after :func:`load`.
    solution: dict | None = dataclass_field(default=None, repr=False, compare=False)

    def save(self, path, figures=True, keep="all") -> Path:
        """Write the results folder ``path`` atomically, replacing an existing one whole.

        Only a missing or empty folder or a granflow results folder is replaced; anything else
        is a ``ParameterError`` of ``out`` (:mod:`granflow.outdir` has the rules, the atomic
        exchange and the clean-up of what killed runs left).

        ``figures=False`` skips the PNG figures (:mod:`granflow.plotting`); ``report.html`` is
        then written with the tables only.  ``keep`` (:data:`KEEP`) says which files are
        written at all: ``"all"`` the whole folder, ``"tables"`` only ``summary.json`` and
        ``wall.csv``, ``"summary"`` only ``summary.json`` (a sweep's lean case folders; the
        others are not written, rather than written and deleted).  Returns the folder's ``Path``.
        """
        from .outdir import staged

        check_keep(keep)
        with staged(path) as staging:
            if keep != "summary":
                _write_csv(staging / "wall.csv", self.wall, [c for c in WALL_COLUMNS if c in self.wall])
            if keep == "all":
                self._write_fields(staging, figures)
            with open(staging / "summary.json", "w", encoding="utf-8") as fh:
                json.dump(self.summary, fh, indent=2, allow_nan=False)
                fh.write("\n")
        return Path(path)

    def _write_fields(self, staging, figures):
        """``field.npz``, the ParaView files, the figures (if ``figures``) and ``report.html``."""
        from .export import net_mesh, write_vtu
        from .report import write_report

        # uncompressed: float fields shrink by a third at most, and compression costs 30 times the write
        np.savez(staging / "field.npz", **self.field)
        mesh = net_mesh(self)  # once, for field.vtu and the figures
        write_vtu(self, staging, mesh=mesh)
        names = []
        if figures:
            from .plotting import save_figures

            names = save_figures(self, staging, mesh=mesh)
        write_report(self.summary, staging, names)


#: What a results folder keeps (``granflow sweep --keep``), and the files each choice writes
#: (``all``: those of every folder; ``disc.vtu`` if there are lines, and the figures, besides).
KEEP = {"summary": ("summary.json",), "tables": ("summary.json", "wall.csv"),
        "all": ("summary.json", "wall.csv", "field.npz", "field.vtu", "report.html")}


def check_keep(keep) -> str:
    """``keep`` if it is one of :data:`KEEP`, else a ``ParameterError`` naming ``keep``."""
    if keep not in KEEP:
        raise ParameterError("keep", f"must be one of {', '.join(KEEP)}, got {keep!r}")
    return keep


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


def load(path) -> HopperResult:
    """Read a results folder written by :meth:`HopperResult.save` back into a result object."""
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
