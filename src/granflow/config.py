"""The options of ``granflow hopper`` and ``granflow sweep``, and the TOML files that hold them.

One table, :data:`HOPPER_OPTIONS`, names every input of a hopper run once: its key (the TOML
key, the key of ``summary.json``'s ``inputs`` and of :meth:`HopperProblem.inputs`), its type,
its default, its unit and valid range (for ``--help``).  The command line, the configuration
files and the sweeps are all built from it.  Ranges are *checked* where the problem is built
(:mod:`granflow.problem`); this module checks names and types only.

Precedence: defaults < configuration file (``--config FILE``) < options given on the command
line.  The argparse defaults are suppressed so that an option given nowhere does not mask the
file's value.

This module imports only the standard library (``granflow --help`` stays fast).
"""

from __future__ import annotations

import argparse
import difflib
import math
from dataclasses import dataclass

from ._ranges import DEFAULT_RESOLUTION, MAX_RESOLUTION, MIN_RESOLUTION
from .errors import ConfigError

_TYPE_WORDS = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}


@dataclass(frozen=True)
class Option:
    """One input of a run: TOML key ``name``, command-line option ``--name-with-dashes``.

    ``kind`` is ``float``, ``int``, ``str`` or ``bool``; ``unit`` and ``valid`` are shown in
    ``--help`` and in type errors; ``choices`` restricts a string.
    """

    name: str
    kind: type
    default: object
    help: str
    unit: str = ""
    valid: str = ""
    choices: tuple = ()
    note: str = ""

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    def _range(self) -> str:
        return f"in {self.valid}" if self.valid.startswith(("(", "[")) else self.valid

    def describe(self) -> str:
        """What a value must be, for error messages: ``a number (deg, in (0, 90))``."""
        if self.choices:
            return f"one of {', '.join(self.choices)}"
        detail = ", ".join(part for part in (self.unit, self._range()) if part)
        return _TYPE_WORDS[self.kind] + (f" ({detail})" if detail else "")

    def help_text(self) -> str:
        """The ``--help`` line: meaning, unit, valid range, default."""
        text = ", ".join(part for part in (self.help, self.unit, self._range()) if part) + self.note
        if self.kind is not bool and self.default is not None:
            text += f" (default: {self.default})"
        return text.replace("%", "%%")


#: The inputs of a hopper problem, in the order of ``--help``.  Their defaults are the
#: problem layer's (a test checks they agree with ``HopperProblem().inputs()``).
HOPPER_OPTIONS = (
    Option("top", str, "flat", "top boundary: flat = horizontal surface carrying --surcharge; radial = arc r = R "
           "carrying the Jenike radial stress field (discharge only); deep = the exact depth-invariant field of "
           "the bin on its top (needs --bin-height > 0)", choices=("flat", "radial", "deep")),
    Option("theta_w", float, 23.0, "wall half-angle from the vertical", "deg", "(0, 90)"),
    Option("phi", float, 30.0, "angle of internal friction", "deg", "(0, 90)"),
    Option("phi_w", float, 11.5, "wall friction angle", "deg", "[0, 90)",
           note="; >= phi: a fully rough wall (phi_w is replaced by phi)"),
    Option("top_width", float, 2.0, "full width at the top", "m", "(0, 1000]"),
    Option("outlet_width", float, 0.2, "full width of the outlet", "m", "(0, top_width)"),
    Option("bin_height", float, 0.0, "height of a bin of vertical walls on top of the hopper (a silo; its width "
           "is --top-width, the top surface at its top)", "m", "[0, 1000]", note=" (0: the hopper alone)"),
    Option("geometry", str, "wedge", "hopper shape: wedge = plane strain; conical = axisymmetric cone (Haar-von "
           "Karman hoop stress; --top-width and --outlet-width are diameters)", choices=("wedge", "conical")),
    Option("density", float, 1500.0, "bulk density", "kg/m3", "[0, 30000]"),
    Option("g", float, 9.81, "gravitational acceleration", "m/s2", "[0, 10000]"),
    Option("surcharge", float, 0.0, "vertical pressure on the flat top", "Pa", "[0, 1e8]",
           note=" (0: a free surface; a weightless run needs > 0; 0 with --top radial)"),
    Option("state", str, "discharge", "stress state: discharge (passive) or filling (active)",
           choices=("discharge", "filling", "passive", "active")),
    Option("bin_state", str, "active", "the bin's state in discharge: active = an active bin over the passive "
           "hopper (the switch at the transition: the bin and the transition values, no hopper field yet); "
           "passive = passive in both", choices=("active", "passive")),
    Option("inlet_velocity", float, 0.1, "speed of descent of the material at the top", "m/s", "(0, 100]",
           note=" (discharge; filling takes the default only)"),
    Option("resolution", int, DEFAULT_RESOLUTION, "intervals along the initial data line", "",
           f"[{MIN_RESOLUTION}, {MAX_RESOLUTION}]",
           note="; node spacing ~ 1/N"),
)

#: The keys of :data:`HOPPER_OPTIONS`: the problem inputs echoed in ``summary.json``.
PROBLEM_KEYS = tuple(option.name for option in HOPPER_OPTIONS)

#: The options of ``granflow hopper`` that say what to write, not what to solve.
HOPPER_RUN_OPTIONS = (
    Option("out", str, "granflow-results", "results folder (written atomically; an existing one is replaced whole only if granflow wrote it)"),
    Option("json", bool, False, "print summary.json to standard output"),
    Option("no_figures", bool, False, "do not draw the figures (mesh.png, stress.png, wall_pressure.png, "
           "velocity.png)"),
)

#: The options of ``granflow sweep`` besides the hopper inputs.
SWEEP_RUN_OPTIONS = (
    Option("out", str, "granflow-sweep", "sweep folder: one results folder per case, sweep.csv, "
           "sweep_wall_pressure.png"),
    Option("jobs", int, None, "cases run in parallel processes", "", ">= 1",
           note=" (default: the number of CPUs)"),
    Option("scheduler", str, None, "address of a running dask distributed scheduler (e.g. tcp://host:8786) "
           "to run the cases on, instead of local processes; --out must be on a file system the workers share"),
    Option("keep", str, "tables", "what each case folder keeps: summary = summary.json; tables = summary.json "
           "and wall.csv; all = every file of granflow hopper (fields, ParaView files, figures, report); the other "
           "files are not written", choices=("summary", "tables", "all")),
    Option("no_figures", bool, False, "do not draw the figures of each case with --keep all (the sweep overlay "
           "is still drawn)"),
    Option("no_overlay", bool, False, "do not draw sweep_wall_pressure.png"),
    Option("max_cases", int, 10_000, "refuse a sweep of more cases than this (a typo in a range "
           "multiplies the cases; the disk they need is estimated and checked before the start)", "", ">= 1"),
)


def options_by_name(*groups) -> dict:
    return {option.name: option for group in groups for option in group}


def add_arguments(parser, options, title=None, values_as_text=False):
    """Add ``options`` to an argparse parser with suppressed defaults (see the module docstring).

    ``values_as_text``: every non-boolean option takes a string (a sweep's list or range).
    """
    target = parser.add_argument_group(title) if title else parser
    for option in options:
        kw = {"dest": option.name, "default": argparse.SUPPRESS, "help": option.help_text()}
        if option.kind is bool:
            kw["action"] = "store_true"
        elif values_as_text:
            kw["metavar"] = "VALUES"
        else:
            kw["type"] = _parser_type(option)
            if option.choices:
                kw["choices"] = option.choices
            else:
                kw["metavar"] = option.name.upper()
        target.add_argument(option.flag, **kw)


def _parser_type(option):
    """The option's type for argparse, whose error names what a value must be."""

    def convert(text):
        try:
            return option.kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {option.describe()}, got {text!r}") from None

    convert.__name__ = option.kind.__name__
    return convert


def given(args, options) -> dict:
    """The options given on the command line (the others are absent: defaults are suppressed)."""
    names = {option.name for option in options}
    return {k: v for k, v in vars(args).items() if k in names}


def defaults(options) -> dict:
    return {option.name: option.default for option in options}


def check_value(option: Option, value, where: str):
    """``value`` converted to the option's type, or a :class:`ConfigError` naming ``where``."""
    kind = option.kind
    ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        ok, value = True, float(value)
    if not ok:
        raise ConfigError(f"{where} must be {option.describe()}, got {_show(value)}", option.name)
    if option.choices and value not in option.choices:
        raise ConfigError(f"{where} must be one of {', '.join(option.choices)}, got {value!r}", option.name)
    return value


def _show(value) -> str:
    names = {bool: "boolean", int: "integer", float: "float", str: "string", list: "array", dict: "table"}
    kind = names.get(type(value), type(value).__name__)
    text = repr(value) if not isinstance(value, (list, dict)) else kind
    if isinstance(value, bool):
        text = "true" if value else "false"
    return text if text == kind else f"{text} ({kind})"


def read_file(path) -> dict:
    """The table of a configuration file: TOML, or the ``inputs`` of a ``summary.json``.

    A file whose name ends in ``.json`` is read as JSON: a results folder's ``summary.json``
    (its ``inputs`` are taken) or a plain object; anything else is TOML.
    """
    text = _read_text(path)
    if str(path).lower().endswith(".json"):
        import json

        try:
            table = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"config file {str(path)!r} is not valid JSON: {exc}") from None
        if isinstance(table, dict) and isinstance(table.get("inputs"), dict) and "granflow_version" in table:
            table = table["inputs"]
        if not isinstance(table, dict):
            raise ConfigError(f"config file {str(path)!r} must hold a JSON object")
        return table
    import tomllib

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        detail = " ".join(str(exc).split())
        raise ConfigError(f"config file {str(path)!r} is not valid TOML: {detail}") from None


def _read_text(path) -> str:
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except OSError as exc:
        raise ConfigError(f"config file {str(path)!r} cannot be read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"config file {str(path)!r} is not UTF-8 text") from None


def unknown_key(key, valid, value=None) -> ConfigError:
    close = difflib.get_close_matches(str(key), list(valid), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    if isinstance(value, dict):
        hint = " (a table: the keys belong at the top level of the file)"
    return ConfigError(f"config key {key!r} is unknown{hint} (valid keys: {', '.join(valid)})", str(key))


def read_config(path, options) -> dict:
    """Read and type-check a configuration file whose keys are the ``options``' names.

    Returns a dict of the keys present, with ints of float options made floats.
    """
    table = read_file(path)
    valid = {option.name: option for option in options}
    out = {}
    for key, value in table.items():
        if key not in valid:
            raise unknown_key(key, valid, value)
        out[key] = check_value(valid[key], value, f"config key {key!r}")
    return out


def resolve(args, options, config_reader=read_config) -> dict:
    """Effective values of ``options``: defaults, then the ``--config`` file, then the command line."""
    values = defaults(options)
    path = getattr(args, "config", None)
    if path is not None:
        values.update(config_reader(path, options))
    values.update(given(args, options))
    return values


def dumps(table: dict) -> str:
    """A flat table of strings, numbers and booleans as TOML (e.g. ``summary.json``'s ``inputs``).

    Floats are written with all their digits (``repr``), so reading the text back gives the
    same numbers.
    """
    lines = []
    for key, value in table.items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, int):
            text = str(value)
        elif isinstance(value, float):
            if math.isnan(value):
                text = "nan"
            elif math.isinf(value):
                text = "inf" if value > 0 else "-inf"
            else:
                text = repr(value)
        elif isinstance(value, str):
            text = '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
        else:
            raise TypeError(f"cannot write {key!r} = {value!r} as a TOML value")
        lines.append(f"{key} = {text}")
    return "\n".join(lines) + "\n"
