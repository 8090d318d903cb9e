"""The behaviour record: six fixed cases solved and compared with a recorded baseline.

Issue 13 restructures the solver without changing what it computes.  Before anything was
moved, the summaries and wall tables of a fixed set of cases were recorded in
``tests/silo/data/behaviour_record.json``; this module solves the same cases and asserts that they
agree with the record to ``RTOL = 1e-9`` relative.

The cases (:data:`CASES`): the default hopper (``granflow.solve_hopper()`` as it is, the
reference paper's case at resolution 24), a surcharged case (5000 Pa), filling, the radial top,
a rough wall (``phi_w = 35 >= phi = 30``, free surface) and a cone (the conical radial top at
``theta_w = 20``, the cone that solves; the default flat-top cone stops at a named limit).  All
but the default run at resolution 12, so the module takes well under a minute warm.

What is compared: every leaf of ``summary.json`` (numbers at ``RTOL``, the extremes of the velocity
jumps along the lines at ``RTOL_LINE_VELOCITY``: see :data:`LINE_VELOCITY_KEYS`; integers, strings and
booleans exactly: counts of nodes, generations, lines, their families and ends) except the
ones that are not behaviour (:data:`SKIP`: ``runtime_s``, ``compile_s``, ``granflow_version``), and every
column of the wall table, row by row.

Why ``1e-9``: far above the round-off differences between machines and between equivalent
orderings of the same floating-point operations (the largest observed between two machines
was 4e-12), and far below any change of the discretisation: one more interval of resolution
(24 -> 25 in the default case) moves ``wall_sigma_n_mean`` by 6.8e-6, ``wall_sigma_n_max`` by
2.6e-5, the first wall reflection by 1.9e-5 and ``discharge_rate`` by 1.3e-4.  A value that is zero by
construction (``y`` on the axis, the free surface's ``sigma_n``) has no relative scale: a
summary number is compared with an absolute floor of ``ATOL_SUMMARY``, a wall column with a
floor of ``RTOL`` times the column's largest magnitude.

One case is also run through the command line (``granflow hopper ... --out``) and read back
with ``granflow.load``: the CLI, the results folder and ``load`` give the recorded numbers too.

Re-recording the baseline (only when a change of results is intended, and say so in the
commit): from the repository root, with the package importable,

    PYTHONPATH=src python tests/silo/test_behaviour_record.py --record

which solves the cases and rewrites ``tests/silo/data/behaviour_record.json``.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

RECORD = Path(__file__).resolve().parent / "data" / "behaviour_record.json"

#: Relative tolerance of the comparison (see the module docstring for why 1e-9).
RTOL = 1e-9
#: Absolute floor of a summary number (SI units): below round-off of any non-zero quantity.
ATOL_SUMMARY = 1e-12
#: Summary keys that are not behaviour: timing and the version string.
SKIP = frozenset({"runtime_s", "compile_s", "granflow_version"})
#: The extremes over a line's nodes of the velocity jump across it (``velocity_jump_max``,
#: ``slip_power_min``) are compared at ``RTOL_LINE_VELOCITY``: differences of velocities on the two
#: sides, maxima over nodes, they move by up to 3e-9 when the free-surface corner field moves by
#: 1e-13 (its samples 32, 64 or 128 per integrator step, all within 1e-12 of the integrator's
#: dense output: 2.1383792045e-2, 2.1383791974e-2, 2.1383792013e-2 in the default case, not
#: converging with the samples, so round-off amplified, not an error of the field).
LINE_VELOCITY_KEYS = frozenset({"velocity_jump_max", "slip_power_min"})
RTOL_LINE_VELOCITY = 1e-7

#: The recorded cases: name -> keyword inputs of ``granflow.solve_hopper``.
CASES = {
    "default": {},
    "surcharge": {"surcharge": 5000.0, "resolution": 12},
    "filling": {"state": "filling", "resolution": 12},
    "radial_top": {"top": "radial", "resolution": 12},
    "rough_wall": {"phi": 30.0, "phi_w": 35.0, "resolution": 12},
    "cone": {"geometry": "conical", "top": "radial", "theta_w": 20.0, "resolution": 12},
}

#: The case also run through the command line and ``granflow.load``.
CLI_CASE = "surcharge"


def _record_of(result):
    """The recorded part of a result: its summary without :data:`SKIP`, its wall columns."""
    summary = {k: v for k, v in result.summary.items() if k not in SKIP}
    wall = {name: [float(v) for v in np.asarray(column, dtype=float)] for name, column in result.wall.items()}
    return {"summary": json.loads(json.dumps(summary)), "wall": wall}


def record(path=RECORD):
    """Solve :data:`CASES` and write the baseline to ``path`` (the ``--record`` command)."""
    import granflow

    cases = {}
    for name, inputs in CASES.items():
        result = granflow.solve_hopper(**inputs)
        cases[name] = {"inputs": inputs, **_record_of(result)}
        print(f"{name}: {result.summary['nodes']} nodes, {len(result.wall['x'])} wall rows")
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"rtol": RTOL, "cases": cases}, indent=None, separators=(",", ":"))
    path.write_text(text + "\n", encoding="utf-8")
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


def _leaf_mismatches(recorded, computed, where=""):
    """Every leaf of ``recorded`` that ``computed`` does not reproduce, as ``(where, rec, got)``."""
    if isinstance(recorded, dict):
        if not isinstance(computed, dict) or set(recorded) != set(computed):
            return [(where, sorted(recorded) if isinstance(recorded, dict) else recorded,
                     sorted(computed) if isinstance(computed, dict) else computed)]
        return [m for key in recorded for m in _leaf_mismatches(recorded[key], computed[key], f"{where}.{key}")]
    if isinstance(recorded, list):
        if not isinstance(computed, list) or len(recorded) != len(computed):
            return [(f"{where} (length)", recorded, computed)]
        return [m for i, (r, c) in enumerate(zip(recorded, computed)) for m in _leaf_mismatches(r, c, f"{where}[{i}]")]
    if isinstance(recorded, float) and isinstance(computed, (int, float)) and not isinstance(computed, bool):
        rtol = RTOL_LINE_VELOCITY if where.rsplit(".", 1)[-1] in LINE_VELOCITY_KEYS else RTOL
        same = math.isclose(recorded, computed, rel_tol=rtol, abs_tol=ATOL_SUMMARY)
        return [] if same else [(where, recorded, computed)]
    return [] if (type(recorded) is type(computed) and recorded == computed) else [(where, recorded, computed)]


def _wall_mismatches(recorded, computed):
    """Columns of the wall table that differ: ``(column, first bad row, recorded, computed)``."""
    if set(recorded) != set(computed):
        return [("columns", None, sorted(recorded), sorted(computed))]
    bad = []
    for name, column in recorded.items():
        rec, got = np.asarray(column, dtype=float), np.asarray(computed[name], dtype=float)
        if rec.shape != got.shape:
            bad.append((name, None, rec.shape, got.shape))
            continue
        floor = RTOL * float(np.max(np.abs(rec), initial=0.0))
        off = np.flatnonzero(~np.isclose(got, rec, rtol=RTOL, atol=floor, equal_nan=True))
        if off.size:
            bad.append((name, int(off[0]), float(rec[off[0]]), float(got[off[0]])))
    return bad


def _assert_reproduces(case, result):
    computed = _record_of(result)
    summary = _leaf_mismatches(case["summary"], computed["summary"], "summary")
    wall = _wall_mismatches(case["wall"], computed["wall"])
    assert not summary, f"{len(summary)} summary leaves differ from the record, first: {summary[:5]}"
    assert not wall, f"wall columns differ from the record: {wall}"


@pytest.fixture(scope="module")
def baseline():
    return json.loads(RECORD.read_text(encoding="utf-8"))


def test_the_record_holds_the_six_cases(baseline):
    assert set(baseline["cases"]) == set(CASES)
    for name, case in baseline["cases"].items():
        assert case["inputs"] == CASES[name], name
        assert case["summary"]["status"] == 0 and len(case["wall"]["x"]) > 10, name


@pytest.mark.parametrize("name", list(CASES))
def test_a_case_reproduces_its_record(name, baseline):
    import granflow

    _assert_reproduces(baseline["cases"][name], granflow.solve_hopper(**CASES[name]))


def test_the_comparison_sees_a_change_of_1e_8(baseline):
    """A number of the record moved by 1e-8 relative is reported, in the summary and the wall."""
    case = baseline["cases"]["surcharge"]
    moved = json.loads(json.dumps(case))
    moved["summary"]["wall_sigma_n_max"] *= 1 + 1e-8
    assert _leaf_mismatches(moved["summary"], case["summary"], "summary")[0][0] == "summary.wall_sigma_n_max"
    moved["wall"]["sigma_n"][len(moved["wall"]["sigma_n"]) // 2] *= 1 + 1e-8
    assert [m[0] for m in _wall_mismatches(moved["wall"], case["wall"])] == ["sigma_n"]


def test_the_cli_results_folder_and_load_reproduce_the_record(baseline, tmp_path):
    import granflow

    inputs = CASES[CLI_CASE]
    args = [f"--{key.replace('_', '-')}={value:g}" if isinstance(value, float) else f"--{key.replace('_', '-')}={value}"
            for key, value in inputs.items()]
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "granflow", "hopper", *args, "--no-figures", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    _assert_reproduces(baseline["cases"][CLI_CASE], granflow.load(out))


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit("usage: python tests/silo/test_behaviour_record.py --record  (rewrites tests/silo/data/behaviour_record.json)")
    record()
