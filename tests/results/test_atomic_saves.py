"""Atomic results folders and single files (a save that fails midway, a run killed while saving,
rerunning into a results folder) and one-line failures of the command line."""

import os
import subprocess
import sys

import pytest

import granflow
from granflow.cli import main

FAST = dict(top="radial", resolution=6)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def fast_result():
    return granflow.solve_hopper(**FAST)


def _listing(folder):
    return sorted((p.relative_to(folder).as_posix(), p.read_bytes()) for p in folder.rglob("*") if p.is_file())


# --------------------------------------------------------------------------------------------
# atomic results folders


@pytest.mark.parametrize("where", ["granflow.run._write_csv", "granflow.plotting.save_figures"])
def test_a_save_that_fails_midway_leaves_the_old_folder_intact(where, tmp_path, fast_result, monkeypatch):
    target = tmp_path / "run"
    granflow.save(fast_result, target, figures=False)
    before = _listing(target)

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(where, fail)
    with pytest.raises(OSError):
        granflow.save(fast_result, target, figures=True)
    assert _listing(target) == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no staging folder left behind
    with pytest.raises(OSError):
        granflow.save(fast_result, tmp_path / "new", figures=True)
    assert not (tmp_path / "new").exists()


def test_a_run_killed_while_saving_leaves_nothing_that_looks_complete(tmp_path):
    # the process dies (SIGKILL: no clean-up runs) after field.npz and wall.csv are written
    code = (
        "import os, signal, sys\n"
        "import granflow, granflow.plotting as plotting\n"
        "plotting.save_figures = lambda *args, **kwargs: os.kill(os.getpid(), signal.SIGKILL)\n"
        "granflow.save(granflow.solve_hopper(top='radial', resolution=6), sys.argv[1])\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run")], capture_output=True, text=True)
    assert out.returncode < 0, out.stderr
    assert not (tmp_path / "run").exists()
    leftovers = list(tmp_path.iterdir())
    assert all(p.name.startswith(".run.") for p in leftovers)  # a hidden staging folder at most
    assert not any((p / "summary.json").exists() for p in leftovers)


def test_rerunning_into_a_results_folder_replaces_it_whole(tmp_path, fast_result):
    target = tmp_path / "run"
    granflow.save(fast_result, target, figures=True)
    (target / "stale.txt").write_text("from an older run")
    granflow.save(fast_result, target, figures=False)
    names = sorted(p.name for p in target.iterdir())
    assert "stale.txt" not in names and "mesh.png" not in names
    assert {"field.npz", "summary.json", "wall.csv", "field.vtu", "report.html"} <= set(names)
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


@pytest.mark.parametrize("command", ["hopper", "sweep"])
def test_unwritable_output_folder_fails_before_solving(command, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for out, expected in ((blocker, "exists and is not a folder"), (blocker / "sub", "is not a folder")):
        assert main([command, "--top", "radial", "--resolution", "6", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and err.startswith("granflow: error: out: ") and expected in err


# --------------------------------------------------------------------------------------------
# one-line failures


def test_an_unexpected_exception_is_one_line_with_status_1(tmp_path, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise IndexError("list index out of range")

    monkeypatch.setattr("granflow.run.run_case", broken)
    assert main(["hopper", "--out", str(tmp_path / "x")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granflow: internal error (a bug, please report it")
    assert "IndexError: list index out of range (in cli.py line" in err[0]  # the innermost granflow frame
    monkeypatch.setenv("GRANFLOW_DEBUG", "1")
    with pytest.raises(IndexError):
        main(["hopper", "--out", str(tmp_path / "x")])



def test_a_single_file_is_written_whole_or_not_at_all(tmp_path):
    from granflow._files import atomic_file

    target = tmp_path / "table.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_file(target) as fh:
            fh.write("half of the new")
            raise RuntimeError("killed midway")
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]
    with atomic_file(target) as fh:
        fh.write("new\n")
    assert target.read_text() == "new\n" and sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]
    assert (target.stat().st_mode & 0o777) == 0o666 & ~_current_umask()


def _current_umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
