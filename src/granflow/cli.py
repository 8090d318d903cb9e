"""The ``granflow`` command line.

Exit status: 0 success, 2 invalid input (one line naming the parameter and its valid range),
1 numerical failure or a physical limit (one line saying what failed, where and what to change;
``GRANFLOW_DEBUG=1`` adds the solver's detail and the traceback).  Heavy modules are imported inside
the subcommands so that ``granflow --help`` starts fast.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys

from ._version import __version__
from .config import HOPPER_OPTIONS, HOPPER_RUN_OPTIONS, SWEEP_RUN_OPTIONS, add_arguments
from .errors import BinStop, CrossingLinesError, GranflowError, NumericalError, ParameterError

EXIT_NUMERICAL = 1
EXIT_INPUT = 2
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit with status 2."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"granflow: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="granflow",
        description="Quasi-static granular flow in silos by the method of characteristics "
        "(Coulomb material with gravity, plane strain or axisymmetric). SI units; angles in degrees; "
        "stresses in outputs are compression positive.",
    )
    parser.add_argument("--version", action="version", version=f"granflow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    hop = sub.add_parser("hopper", help="solve a wedge or conical hopper and write a results folder",
                         description="Solve the half wedge hopper, or the meridian half of a conical one (wall + axis), and write summary.json, "
                         "wall.csv, field.npz, field.vtu, disc.vtu, the figures and report.html to the results folder. Every option may also "
                         "be given in a TOML file (--config), keyed by the option's name with underscores "
                         "(theta_w = 23.0); options on the command line override the file.")
    hop.add_argument("--config", metavar="FILE", help="TOML file of options (keys: the option names with "
                     "underscores), or a results folder's summary.json to repeat its run")
    add_arguments(hop, HOPPER_OPTIONS, "hopper (SI units, angles in degrees)")
    add_arguments(hop, HOPPER_RUN_OPTIONS, "output")

    swp = sub.add_parser("sweep", help="solve a grid of hopper cases (lists and ranges of any hopper option)",
                         description="Solve every combination (Cartesian product) of the values given to the "
                         "hopper options, each as a list 5,11.5,20, a range start:stop:step (stop included "
                         "when it lies on the grid) or one value. Each case is solved like granflow hopper into "
                         "OUT/<swept values>/, which keeps summary.json and wall.csv (--keep tables, the "
                         "default), summary.json only (--keep summary) or every file (--keep all); "
                         "OUT/sweep.csv has one row per case and OUT/sweep_wall_pressure.png overlays the "
                         "wall pressures. Finished cases (their summary.json exists with the same inputs, "
                         "with the files --keep keeps) are skipped on a rerun.")
    swp.add_argument("--config", metavar="FILE", help="TOML file: hopper keys with a value, an array of "
                     "values or a text list/range (phi_w = [5, 10], theta_w = \"10:30:5\"), and the sweep's "
                     "own options")
    add_arguments(swp, HOPPER_OPTIONS, "hopper (SI units, angles in degrees; each a list or range)",
                  values_as_text=True)
    add_arguments(swp, SWEEP_RUN_OPTIONS, "sweep")

    rad = sub.add_parser("radial", help="the Jenike radial stress field of a wedge or conical hopper",
                         description="Shoot the Jenike radial stress field p = rho g r s(theta), psi(theta) "
                         "of a wedge or conical hopper in the discharge state.")
    rad.add_argument("--geometry", choices=("wedge", "conical"), default="wedge",
                     help="'wedge' (plane strain) or 'conical' (axisymmetric, Haar-von Karman) (default: %(default)s)")
    rad.add_argument("--theta-w", type=float, default=23.0, help="wall half-angle from vertical, deg (default: %(default)s)")
    rad.add_argument("--phi", type=float, default=30.0, help="internal friction angle, deg (default: %(default)s)")
    rad.add_argument("--phi-w", type=float, default=11.5, help="wall friction angle, deg (default: %(default)s)")
    rad.add_argument("--json", action="store_true",
                     help="print JSON (keys geometry, s_axis, s_wall, psi_wall_deg, wall_stress_ratio)")
    rad.add_argument("--profile", metavar="FILE", help="write a CSV profile: theta_deg, s, psi_deg")

    mf = sub.add_parser("massflow", help="Jenike's mass-flow limit of a conical hopper, or the design chart",
                        description="The largest cone half-angle for which the conical radial stress field exists "
                        "(Jenike's mass-flow boundary; Haar-von Karman hoop stress), or with --chart the boundary "
                        "curves theta_c against phi_w for several angles of internal friction.")
    mf.add_argument("--phi", type=float, default=30.0,
                    help="(effective) angle of internal friction, deg, in (0, 90) (default: %(default)s)")
    mf.add_argument("--phi-w", type=float, default=11.5, help="wall friction angle, deg, >= 0 (default: %(default)s)")
    mf.add_argument("--geometry", choices=("conical", "wedge"), default="conical",
                    help="'conical' (default); 'wedge' has no radial-field limit and exits with status 2")
    mf.add_argument("--json", action="store_true", help="print JSON (keys theta_c_deg, phi, phi_w, geometry)")
    mf.add_argument("--chart", action="store_true",
                    help="draw theta_c against phi_w for phi = 30, 40, 50, 60 deg instead (PNG, see --out)")
    mf.add_argument("--out", default="massflow.png", help="file of the chart (default: %(default)s)")

    ver = sub.add_parser("verify", help="run the exact-solution checks and print their errors")
    ver.add_argument("--json", action="store_true", help="print a JSON list of {case, quantity, exact, computed, rel_error}")

    ben = sub.add_parser("bench", help="measure throughput and run times")
    ben.add_argument("--json", action="store_true", help="print the figures as JSON")
    ben.add_argument("--repeat", type=int, default=3, help="runs per measurement; the median is reported (default: %(default)s)")
    return parser


def _attach_negative_values(parser, argv) -> list:
    """``--phi-w -5,5`` as ``--phi-w=-5,5``: argparse takes a value that starts with ``-`` and is
    not a plain negative number (a list, a range, ``-1e-9``) for an option and stops with
    'expected one argument'; attached with ``=`` it is the option's value, and the range check
    names the parameter."""
    takes_value, parsers = set(), [parser]
    while parsers:
        for action in parsers.pop()._actions:
            if isinstance(action, argparse._SubParsersAction):
                parsers.extend(action.choices.values())
            elif action.option_strings and action.nargs is None:  # an option with one value
                takes_value.update(action.option_strings)
    out = []
    for token in argv:
        if out and out[-1] in takes_value and re.match(r"-[0-9.]", token):
            out[-1] = f"{out[-1]}={token}"
        else:
            out.append(token)
    return out


def main(argv=None) -> int:
    parser = build_parser()
    argv = _attach_negative_values(parser, sys.argv[1:] if argv is None else list(argv))
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    stop_listening = _show_progress() if args.command != "sweep" else None  # (a sweep has its progress bar)
    try:
        return _COMMANDS[args.command](args)
    except ParameterError as exc:
        _say(f"granflow: error: {exc}")
        return EXIT_INPUT
    except NumericalError as exc:
        _say(_numerical_failure(exc))
        if os.environ.get("GRANFLOW_DEBUG"):
            import traceback

            traceback.print_exception(exc, file=sys.stderr)
        return EXIT_NUMERICAL
    except GranflowError as exc:
        _say(f"granflow: error: {exc}")
        return EXIT_INPUT
    except KeyboardInterrupt as exc:  # also SIGTERM of a sweep (granflow._workers.Terminated)
        _say("granflow: interrupted (a results folder is replaced only when complete: run the same "
             "command again to finish)")
        return getattr(exc, "exit_status", EXIT_INTERRUPTED)
    except Exception as exc:
        # Not a failure granflow raises on purpose: a bug.  One line for the user, the traceback
        # on request.
        if os.environ.get("GRANFLOW_DEBUG"):
            raise
        _say(f"granflow: internal error (a bug, please report it; GRANFLOW_DEBUG=1 shows the traceback): "
             f"{type(exc).__name__}: {exc}{_origin(exc)}")
        return EXIT_NUMERICAL
    finally:
        if stop_listening is not None:
            stop_listening()


def _show_progress(stream=None):
    """Show the notices of slow one-time steps (:mod:`granflow.progress`) as lines on ``stream``
    (standard error) when it is a terminal; returns the function that stops it, or ``None``."""
    from . import progress

    stream = sys.stderr if stream is None else stream
    if not getattr(stream, "isatty", lambda: False)():
        return None
    return progress.listen(lambda message: print(f"granflow: {message}", file=stream, flush=True))


def _numerical_failure(exc: NumericalError) -> str:
    """The one line of a numerical failure: in a designer's words by default, with the solver's
    detail (the exception's message: region, generation, unit process) under ``GRANFLOW_DEBUG=1``."""
    kind = "physical limit" if exc.limit else "numerical failure"
    line = f"granflow: {kind}: {exc.explain()}"
    if os.environ.get("GRANFLOW_DEBUG"):
        return f"{line} [solver detail: {type(exc).__name__}: {exc}]"
    return f"{line} (GRANFLOW_DEBUG=1 shows the solver's detail)"


def _say(line):
    print(" ".join(str(line).split()), file=sys.stderr)


def _origin(exc) -> str:
    import traceback

    frames = traceback.extract_tb(exc.__traceback__)
    inside = [f for f in frames if f"{os.sep}granflow{os.sep}" in f.filename]
    if not inside:
        return ""
    frame = inside[-1]
    return f" (in {os.path.basename(frame.filename)} line {frame.lineno}, {frame.name})"


def _fully_rough_notice(inputs) -> str | None:
    from .physics import is_fully_rough

    if is_fully_rough(inputs["phi"], inputs["phi_w"]):
        return (f"granflow: notice: phi_w = {inputs['phi_w']:g} >= phi = {inputs['phi']:g}: the wall is fully "
                "rough (phi_w is replaced by phi: wall shear = sigma_n tan(phi), the material shears along the "
                "wall)")
    return None


def _say_if_compiling():
    """One line on standard error before a run that compiles the kernels (not silence)."""
    from ._first_run import MESSAGE, kernels_need_compiling

    if kernels_need_compiling():
        print(MESSAGE, file=sys.stderr, flush=True)


def _cmd_hopper(args) -> int:
    from .config import PROBLEM_KEYS, resolve
    from .limits import check_memory
    from .outdir import check_results_out, recover
    from .problem import HopperProblem
    from .run import run_case

    values = resolve(args, HOPPER_OPTIONS + HOPPER_RUN_OPTIONS)
    if not values["no_figures"]:
        from ._overlap import import_in_the_background

        import_in_the_background("matplotlib.figure", "matplotlib.backends.backend_agg")
    problem = HopperProblem.from_inputs(**{k: values[k] for k in PROBLEM_KEYS})
    recover(check_results_out(values["out"], inputs=[args.config]))  # before solving
    check_memory(problem, write=True)
    notice = _fully_rough_notice(problem.inputs())
    if notice:
        _say(notice)
    _say_if_compiling()
    try:
        result = run_case(problem, values["out"], figures=not values["no_figures"])
    except BinStop as exc:  # the bin and the transition values; nothing written
        (_print_passive_bin if isinstance(exc, CrossingLinesError) else _print_transition)(exc, values["json"])
        _say(f"granflow: stopped before the hopper: {exc.explain()}")
        return EXIT_NUMERICAL
    except NumericalError as exc:
        if exc.limit is None:  # say whether docs/solvable_domain.md states that these inputs solve
            from .limits import documented_domain

            exc.outside_domain = documented_domain(problem.inputs()) or ""
        raise
    for warning in result.summary.get("warnings", []):
        _say(f"granflow: warning: {warning}")
    if values["json"]:
        print(json.dumps(result.summary, indent=2))
    else:
        s = result.summary
        compiled = f" (and {s['compile_s']:.1f} s compiling the kernels, once)" if s.get("compile_s", 0.0) >= 0.05 else ""
        print(f"{result.message}: {s['nodes']} nodes in {s['regions']} region(s), {s['runtime_s']:.3f} s{compiled}")
        print(f"wall normal stress: max {s['wall_sigma_n_max']:.6g} Pa, mean {s['wall_sigma_n_mean']:.6g} Pa")
        if s["discontinuities"]:
            start = "the transition" if s["discontinuities"][0]["start_on"] == "transition" else "the top corner"
            print(f"{len(s['discontinuities'])} stress discontinuities, from {start} to the "
                  f"{s['discontinuities'][-1]['end_on']}")
        if s.get("transition"):
            t = s["transition"]
            print(f"wall normal stress at the transition (x = {t['x']:.4g} m): {t['sigma_n_above']:.6g} Pa above, "
                  f"{t['sigma_n_below']:.6g} Pa below (ratio {t['ratio']:.4g})")
        if problem.geometry.conical:
            print(f"forces over the full circumference: wall normal {s['wall_force_normal']:.6g} N, "
                  f"outlet {s['outlet_force']:.6g} N")
        print(f"results written to {values['out']}/")
    return 0


def _print_transition(stop, as_json):
    """The values at a silo's switch of state (:class:`granflow.errors.TransitionSwitchError`)."""
    transition = stop.transition
    if as_json:
        print(json.dumps({"status": 1, "transition": transition}, indent=2))
        return
    low, high = transition["sigma_n_below_range"]
    print(f"transition at x = {transition['x']:.6g} m (active bin over passive hopper):")
    print(f"  wall normal stress just above: {transition['sigma_n_above']:.6g} Pa")
    print(f"  just below (plain vertex): {transition['sigma_n_below']:.6g} Pa, ratio {transition['ratio']:.4g}")
    print(f"  just below, over the admissible line-side states: {low:.6g} to {high:.6g} Pa")
    print(f"  switch line: rises {transition['line_angle_deg']:.4g} deg above the horizontal toward the axis, "
          f"p-/p+ = {transition['pressure_ratio']:.4g}")


def _print_passive_bin(stop, as_json):
    """The passive bin under a flat top, down to the transition
    (:class:`granflow.errors.CrossingLinesError`): its lines and its wall stress."""
    t, wall = stop.transition, stop.bin_wall
    if as_json:
        table = {k: [float(v) for v in wall[k]] for k in ("x", "s", "sigma_n", "tau")}
        print(json.dumps({"status": 1, "transition": t, "bin_wall": table}, indent=2))
        return
    lines = t["bin_lines"]
    on_wall = sum(line["end_on"] == "wall" for line in lines)
    print(f"passive bin down to the transition at x = {t['x']:.6g} m: {len(lines)} stress discontinuities "
          f"from the top corner, {on_wall} of them reflected at the wall")
    print(f"  wall normal stress in the bin: max {float(wall['sigma_n'].max()):.6g} Pa, just above the transition "
          f"{t['sigma_n_above']:.6g} Pa")


def _read_sweep_config(path, options) -> dict:
    """A sweep's configuration file: hopper keys hold lists of values, the sweep's own keys one value."""
    from .config import check_value, options_by_name, read_file, unknown_key
    from .sweep import sweep_values

    hopper = options_by_name(HOPPER_OPTIONS)
    valid = options_by_name(options)
    out = {}
    for key, value in read_file(path).items():
        if key not in valid:
            raise unknown_key(key, valid, value)
        where = f"config key {key!r}"
        out[key] = sweep_values(hopper[key], value, where) if key in hopper else check_value(valid[key], value, where)
    return out


def _cmd_sweep(args) -> int:
    from pathlib import Path

    from .config import PROBLEM_KEYS, defaults, given, options_by_name
    from .limits import check_case_count, check_sweep
    from .outdir import check_sweep_out
    from .problem import HopperProblem
    from .sweep import Case, build_cases, finished_row, parse_values, run_sweep

    options = HOPPER_OPTIONS + SWEEP_RUN_OPTIONS
    values = defaults(options)
    swept = {}
    if args.config is not None:
        for key, value in _read_sweep_config(args.config, options).items():
            (swept if key in PROBLEM_KEYS else values)[key] = value
    hopper = options_by_name(HOPPER_OPTIONS)
    for key, value in given(args, options).items():
        if key in hopper:
            swept[key] = parse_values(hopper[key], value)
        else:
            values[key] = value
    jobs = values["jobs"]
    for key in ("jobs", "max_cases"):
        if values[key] is not None and values[key] < 1:
            raise ParameterError(key, f"must be an integer >= 1, got {values[key]}")
    check_case_count(math.prod(len(v) for v in swept.values()), values["max_cases"])
    base = {k: values[k] for k in PROBLEM_KEYS}
    cases, problems = [], []
    for case in build_cases(base, swept):
        try:
            problem = HopperProblem.from_inputs(**case.inputs)
        except ParameterError as exc:
            raise ParameterError(exc.name, f"{exc.detail} (case {case.name})") from None
        cases.append(Case(swept=case.swept, inputs=problem.inputs()))
        problems.append(problem)
    check_sweep_out(values["out"], [case.name for case in cases], inputs=[args.config])  # before solving
    workers = None if values["scheduler"] else (jobs or os.cpu_count() or 1)
    keep = values["keep"]
    todo = [p for p, c in zip(problems, cases) if finished_row(c, Path(values["out"]) / c.name, keep) is None]
    check_sweep(todo, values["out"], figures=not values["no_figures"], workers=workers, keep=keep)
    rough = [case for case in cases if _fully_rough_notice(case.inputs)]
    if rough:
        _say(f"granflow: notice: {len(rough)} case(s) with phi_w >= phi: the wall is fully rough (phi_w is "
             "replaced by phi: wall shear = sigma_n tan(phi), the material shears along the wall)")
    print(f"sweep of {len(cases)} case(s) into {values['out']}/")
    if todo:
        _say_if_compiling()
    report = run_sweep(cases, values["out"], jobs=jobs, scheduler=values["scheduler"],
                       figures=not values["no_figures"], overlay=not values["no_overlay"], echo=print,
                       inputs=[args.config], keep=keep)
    ok = len(cases) - len(report.failed)
    print(f"{len(cases)} case(s): {ok} ok, {len(report.failed)} failed; ran {len(report.ran)}, "
          f"skipped {len(report.skipped)} finished")
    print(f"table written to {report.csv_path}")
    if report.overlay_path:
        print(f"wall pressures drawn in {report.overlay_path}")
    return 0


def _cmd_radial(args) -> int:
    from .exact import radial_field
    from .limits import check_output_file
    from .problem import Hopper, Material

    Material(phi=args.phi)
    Hopper(theta_w=args.theta_w, phi_w=args.phi_w, kind=args.geometry)
    if args.profile:
        check_output_file(args.profile, "profile")
    notice = _fully_rough_notice({"phi": args.phi, "phi_w": args.phi_w})
    if notice:
        _say(notice)
    from .errors import NoSolutionError

    try:
        field = radial_field(math.radians(args.theta_w), math.radians(args.phi), math.radians(args.phi_w),
                             geometry=args.geometry)
    except NoSolutionError as exc:
        if args.geometry != "conical":
            raise
        raise NoSolutionError(exc.name, f"{exc.args[0].split(': ', 1)[-1]}; the largest half-angle with a conical "
                              "radial field is given by granflow massflow") from None
    report = {
        "geometry": args.geometry,
        "s_axis": field.s_axis,
        "s_wall": field.s_wall,
        "psi_wall_deg": math.degrees(field.psi_wall),
        "wall_stress_ratio": field.wall_stress_ratio,
    }
    if args.profile:
        _write_profile(args.profile, field)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"Jenike radial field, {args.geometry}, theta_w = {args.theta_w:g}, phi = {args.phi:g}, "
              f"phi_w = {args.phi_w:g} deg")
        print(f"s(0)                  = {report['s_axis']:.10g}   (p = rho g r s on the axis)")
        print(f"s at the wall         = {report['s_wall']:.10g}")
        print(f"psi at the wall       = {report['psi_wall_deg']:.10g} deg")
        print(f"sigma_n/(rho g r)     = {report['wall_stress_ratio']:.10g}   (wall normal stress, compression positive)")
    return 0


def _write_profile(path, field):
    import numpy as np

    from ._files import atomic_file

    theta, s, psi = field.profile()
    try:
        with atomic_file(path, "w", encoding="utf-8") as fh:
            fh.write("theta_deg,s,psi_deg\n")
            for t, sv, pv in zip(np.degrees(theta), s, np.degrees(psi)):
                fh.write(f"{float(t)!r},{float(sv)!r},{float(pv)!r}\n")
    except OSError as exc:
        raise ParameterError("profile", f"cannot write {path!r}: {exc.strerror}") from None


def _cmd_massflow(args) -> int:
    from .design.massflow import critical_half_angle, near_singular
    from .limits import check_output_file
    from .plotting import write_massflow_chart

    if args.chart:
        check_output_file(args.out, "out")
        print("computing the boundary curves (a few minutes) ...", file=sys.stderr)
        path = write_massflow_chart(args.out)
        print(f"mass-flow chart written to {path}")
        return 0
    theta_c = critical_half_angle(args.phi, args.phi_w, geometry=args.geometry)
    singular = near_singular(args.phi, args.phi_w, theta_c)
    report = {"theta_c_deg": theta_c, "phi": args.phi, "phi_w": args.phi_w, "geometry": args.geometry,
              "near_singular": singular}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"mass-flow limit of a conical hopper, phi = {args.phi:g} deg, phi_w = {args.phi_w:g} deg:")
        if theta_c >= 90.0:
            print("theta_c = 90 deg: the conical radial stress field exists for every half-angle below 90 deg")
        else:
            print(f"theta_c = {theta_c:.4f} deg   (largest half-angle from the vertical with a conical radial "
                  "stress field: mass flow below it)")
        if singular:
            print("note: near this limit the radial field passes close to a singular point of its ODE (the radial "
                  "direction is nearly characteristic): the last degree or two below it are ill-conditioned")
    return 0


def _cmd_verify(args) -> int:
    from .verify import run_verification

    rows = run_verification()
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(f"{'case':<34} {'quantity':<26} {'exact':>14} {'computed':>14} {'rel_error':>10}")
        for r in rows:
            print(f"{r['case']:<34} {r['quantity']:<26} {r['exact']:>14.8g} {r['computed']:>14.8g} {r['rel_error']:>10.2e}")
    return 0


def _cmd_bench(args) -> int:
    from .bench import run_benchmark

    if args.repeat < 1:
        raise ParameterError("repeat", f"must be >= 1, got {args.repeat}")
    figures = run_benchmark(repeat=args.repeat)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print(f"interior-node throughput: {figures['nodes_per_s']:.4g} nodes/s "
              f"({figures['throughput_nodes']} nodes)")
        for key, title in (("hopper", "default flat-top hopper (stress)"), ("hopper_radial", "radial-top hopper (stress)")):
            print(f"{title}:")
            for r in figures[key]:
                print(f"  resolution {r['resolution']:>5}: {r['nodes']:>9} nodes  {r['seconds']:.4f} s  "
                      f"{r['nodes'] / r['seconds']:.4g} nodes/s")
        print("conical hoppers against the wedge of the same inputs (stress and velocity):")
        for r in figures["conical"]:
            print(f"  {r['case']:<10} resolution {r['resolution']:>5}: {r['nodes']:>9} nodes  {r['seconds']:.4f} s  "
                  f"(wedge {r['wedge_seconds']:.4f} s)  ratio {r['ratio']:.2f}")
        print(f"conical cost within 2x the wedge at every resolution: {figures['conical_within_2x']}")
        print(f"peak memory of the largest run: {figures['peak_memory_bytes'] / 1e6:.1f} MB")
        print(f"granflow --help: {figures['help_seconds']:.3f} s")
        print(f"granflow hopper again: {figures['warm_hopper_seconds']:.2f} s with figures, "
              f"{figures['fresh_hopper_seconds']:.2f} s with --no-figures; results folder "
              f"{figures['output_bytes']['total'] / 1e6:.1f} MB")
        if "first_run_seconds" in figures:
            print(f"first granflow hopper after an install: {figures['first_run_seconds']:.1f} s "
                  f"(compiling {figures['first_run_compile_s']:.1f} s; with the kernels not compiled at install: "
                  f"{figures['cold_compile_run_seconds']:.1f} s, compiling {figures['cold_compile_s']:.1f} s)")
        e2e = figures["end_to_end"]
        print(f"end to end at resolution {e2e['resolution']} (solve and files, no figures): {e2e['nodes']} nodes "
              f"{e2e['seconds']:.2f} s, {e2e['us_per_node']:.2f} us/node")
    return 0


_COMMANDS = {"hopper": _cmd_hopper, "sweep": _cmd_sweep, "radial": _cmd_radial, "massflow": _cmd_massflow,
             "verify": _cmd_verify, "bench": _cmd_bench}

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
