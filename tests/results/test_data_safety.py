"""Nothing the user owns is deleted: which folders granflow replaces, the atomic exchange, the
leftovers of killed runs, and sweeps whose workers end with them (granflow.outdir, granflow._workers)."""

import csv
import errno
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import granflow
from granflow import outdir
from granflow.cli import main

FAST = dict(top="radial", resolution=6)
FAST_ARGS = ["--top", "radial", "--resolution", "6", "--no-figures"]
LINUX = sys.platform.startswith("linux")


@pytest.fixture(scope="module")
def fast_result():
    return granflow.solve_hopper(**FAST)


def snapshot(folder):
    """Every entry under ``folder`` (hidden ones too), with the bytes of the files."""
    folder = Path(folder)
    return sorted((p.relative_to(folder).as_posix(), p.read_bytes() if p.is_file() else "dir")
                  for p in folder.rglob("*"))


@pytest.fixture
def no_solving(monkeypatch):
    """The refusals must come before solving: a solve here is a failure (status 1, not 2)."""
    def solve(*args, **kwargs):
        raise AssertionError("solved although the output folder is refused")

    monkeypatch.setattr("granflow.run.run_case", solve)
    monkeypatch.setattr("granflow.sweep.case_row", solve)


def refused(args, capsys, expected):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("granflow: error: out: ") and expected in err, err


# --------------------------------------------------------------------------------------------
# folders that are refused, untouched


@pytest.mark.parametrize("case", ["user folder", "cwd", "dot", "parent of cwd", "holds the config",
                                  "holds the summary.json config", "empty path"])
def test_a_folder_granflow_did_not_write_is_refused_untouched(case, tmp_path, monkeypatch, capsys, no_solving,
                                                              fast_result):
    home = tmp_path / "home"
    (home / "silo1" / "deep").mkdir(parents=True)
    (home / "notes.txt").write_text("my notes")
    (home / "silo1" / "hopper.toml").write_text("resolution = 6\n")
    (home / "silo1" / "deep" / "data.bin").write_bytes(bytes(range(256)))
    (home / ".hidden").write_text("hidden")
    granflow.save(fast_result, home / "run", figures=False)
    monkeypatch.chdir(home)
    out, extra, expected = {
        "user folder": ("silo1/deep", [], "is a folder that is not a granflow results folder"),
        "cwd": (str(home), [], "is the current folder"),
        "dot": (".", [], "is the current folder"),
        "parent of cwd": ("..", [], "contains the current folder"),
        "holds the config": ("silo1", ["--config", "silo1/hopper.toml"], "holds the input file 'silo1/hopper.toml'"),
        "holds the summary.json config": ("run", ["--config", "run/summary.json"], "holds the input file"),
        "empty path": ("", [], "an empty path"),
    }[case]
    if case == "parent of cwd":
        monkeypatch.chdir(home / "silo1")
    before = snapshot(tmp_path)
    refused(["hopper", *FAST_ARGS, *extra, "--out", out], capsys, expected)
    assert snapshot(tmp_path) == before


def test_a_sweep_writes_only_where_it_replaces_nothing_foreign(tmp_path, capsys, no_solving):
    from granflow.sweep import RESULT_COLUMNS

    user = tmp_path / "user"
    user.mkdir()
    (user / "notes.txt").write_text("my notes")
    sweep = tmp_path / "sw"  # the folder of an earlier sweep ...
    sweep.mkdir()
    (sweep / "sweep.csv").write_text(",".join(["phi_w", *RESULT_COLUMNS]) + "\n")
    mine = sweep / "phi_w=5,resolution=6,top=radial"  # ... holding a folder of the user's with a case's name
    mine.mkdir()
    (mine / "mine.txt").write_text("mine")
    before = snapshot(tmp_path)
    args = ["sweep", *FAST_ARGS, "--phi-w", "5,6"]
    refused([*args, "--out", str(user)], capsys, "is a folder that is not a granflow sweep folder")
    refused([*args, "--out", str(sweep)], capsys, f"{str(mine)!r} is a folder that is not a granflow results folder")
    refused([*args, "--out", ""], capsys, "an empty path")
    assert snapshot(tmp_path) == before


def test_a_sweep_into_the_folder_of_its_config_runs(tmp_path, capsys):
    study = tmp_path / "study"
    study.mkdir()
    (study / "sweep.toml").write_text('phi_w = [5, 6]\ntop = "radial"\nresolution = 6\njobs = 1\n')
    args = ["sweep", "--config", str(study / "sweep.toml"), "--no-figures", "--no-overlay", "--out", str(study)]
    assert main(args) == 0, capsys.readouterr().err
    assert (study / "sweep.toml").read_text().startswith("phi_w")
    assert sorted(p.name for p in study.iterdir()) == ["phi_w=5,resolution=6,top=radial",
                                                       "phi_w=6,resolution=6,top=radial", "sweep.csv", "sweep.toml"]


# --------------------------------------------------------------------------------------------
# folders that are replaced


def test_results_folders_of_any_version_and_empty_folders_are_replaced(tmp_path, capsys):
    old = tmp_path / "old"
    old.mkdir()  # as an earlier version writes it: summary.json with its version, no marker
    (old / "summary.json").write_text(json.dumps({"granflow_version": "0.1.0", "nodes": 3}))
    (old / "mesh.png").write_bytes(b"old figure")
    empty = tmp_path / "empty"
    empty.mkdir()
    for folder in (old, empty):
        assert main(["hopper", *FAST_ARGS, "--out", str(folder)]) == 0, capsys.readouterr().err
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["granflow_version"] == granflow.__version__ and not (folder / "mesh.png").exists()
        assert granflow.load(folder).summary == summary
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "old"]  # nothing left beside them
    assert not (old / outdir.MARKER).exists()  # the staging marker is not part of a results folder
    # summary.json without granflow's key: not ours
    (old / "summary.json").write_text(json.dumps({"nodes": 3}))
    assert main(["hopper", *FAST_ARGS, "--out", str(old)]) == 2


def test_a_link_to_a_folder_is_written_through_and_kept(tmp_path, fast_result, capsys):
    target = tmp_path / "data" / "run"
    granflow.save(fast_result, target, figures=False)
    link = tmp_path / "link"
    link.symlink_to(target, target_is_directory=True)
    (target / "stale.txt").write_text("from an older run")
    granflow.save(fast_result, link, figures=False)
    assert link.is_symlink() and link.resolve() == target.resolve()
    assert not (target / "stale.txt").exists() and (target / "summary.json").is_file()
    assert sorted(p.name for p in (tmp_path / "data").iterdir()) == ["run"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "link"]
    # a link to a folder that does not exist yet: the folder is created where the link points
    dangling = tmp_path / "later"
    dangling.symlink_to(tmp_path / "data" / "new", target_is_directory=True)
    granflow.save(fast_result, dangling, figures=False)
    assert dangling.is_symlink() and (tmp_path / "data" / "new" / "summary.json").is_file()
    # a link to a folder of the user's: refused like the folder
    user = tmp_path / "user"
    user.mkdir()
    (user / "notes.txt").write_text("mine")
    (tmp_path / "to-user").symlink_to(user, target_is_directory=True)
    before = snapshot(tmp_path)
    refused(["hopper", *FAST_ARGS, "--out", str(tmp_path / "to-user")], capsys, "(a link to")
    assert snapshot(tmp_path) == before


# --------------------------------------------------------------------------------------------
# killed while replacing

DRIVER = textwrap.dedent("""
    import sys, time
    import granflow
    from granflow import outdir

    mode, out, flag = sys.argv[1:4]
    if mode == "fallback":
        outdir._renameat2 = lambda: None  # as on a system without renameat2

    def pause(stage):
        with open(flag, "w") as fh:
            fh.write(stage)
        time.sleep(120)

    outdir._swap_window = pause
    granflow.save(granflow.solve_hopper(top="radial", resolution=6, phi_w=5.0), out, figures=False)
""")


def _kill_in_swap_window(mode, out, tmp_path):
    flag = tmp_path / "flag"
    process = subprocess.Popen([sys.executable, "-c", DRIVER, mode, str(out), str(flag)])
    try:
        deadline = time.monotonic() + 60
        while not flag.exists() or not flag.read_text():
            assert process.poll() is None and time.monotonic() < deadline, "the driver did not reach the window"
            time.sleep(0.05)
        process.kill()
        process.wait()
    finally:
        if process.poll() is None:
            process.kill()
    return flag.read_text()


def _complete(folder):
    result = granflow.load(folder)
    assert result.summary["nodes"] == len(result.field["x"]) and len(result.wall["x"]) > 2
    return result.inputs["phi_w"]


@pytest.mark.parametrize("mode", ["exchange", "fallback"])
def test_a_run_killed_while_replacing_leaves_a_complete_result(mode, tmp_path, fast_result, capsys, monkeypatch):
    if mode == "exchange" and outdir._renameat2() is None:
        pytest.skip("no renameat2 here")
    work = tmp_path / "work"
    out = work / "run"
    granflow.save(fast_result, out, figures=False)
    old_bytes = snapshot(out)
    stage = _kill_in_swap_window(mode, out, tmp_path)
    hidden = {p.name.split("-")[1]: p for p in work.iterdir() if p.name.startswith(".run.granflow-")}
    if mode == "exchange":
        assert stage == "exchanged" and _complete(out) == 5.0  # the new result, whole
        # the old result, whole under the staging name: killed before it was removed
        assert list(hidden) == ["staging"] and _complete(hidden["staging"]) == fast_result.inputs["phi_w"]
    else:
        # between the two renames: the old result waits, whole, under the hidden name ...
        assert stage == "between renames" and not out.exists() and sorted(hidden) == ["old", "staging"]
        assert snapshot(hidden["old"]) == old_bytes
        # ... and the next run puts it back before solving (here the solve fails)
        monkeypatch.setattr("granflow.run.run_case", lambda *a, **k: (_ for _ in ()).throw(OSError("x")))
        assert main(["hopper", *FAST_ARGS, "--out", str(out)]) == 1
        capsys.readouterr()
        assert snapshot(out) == old_bytes
    granflow.save(fast_result, out, figures=False)  # the next run removes what is left
    assert [p.name for p in work.iterdir()] == ["run"]


@pytest.mark.parametrize("code", [errno.EINVAL, errno.ENOSYS, errno.EACCES])
def test_a_file_system_without_the_exchange_falls_back_to_two_renames(code, tmp_path, fast_result, monkeypatch):
    import ctypes

    calls = []

    def renameat2(*args):  # as the C function answers: -1 and errno
        calls.append(args)
        ctypes.set_errno(code)
        return -1

    monkeypatch.setattr(outdir, "_renameat2", lambda: renameat2)
    stages = []
    monkeypatch.setattr(outdir, "_swap_window", stages.append)
    out = tmp_path / "run"
    granflow.save(fast_result, out, figures=False)
    (out / "stale.txt").write_text("old")
    if code == errno.EACCES:  # a real failure is not hidden by the fallback
        with pytest.raises(PermissionError):
            granflow.save(fast_result, out, figures=False)
        assert (out / "stale.txt").exists()
    else:
        granflow.save(fast_result, out, figures=False)
        assert stages == ["between renames"] and not (out / "stale.txt").exists()
    assert len(calls) == 1 and calls[0][4] == 2  # RENAME_EXCHANGE
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_leftovers_of_killed_runs_are_removed_and_nothing_else(tmp_path, fast_result):
    out = tmp_path / "run"
    granflow.save(fast_result, out, figures=False)
    stale = tmp_path / ".run.granflow-staging-k1lled00"  # as a killed run leaves it
    stale.mkdir()
    (stale / outdir.MARKER).write_text("granflow 0.3.0 staging folder: pid 999999999 host nowhere\n")
    (stale / "field.npz").write_bytes(b"\0" * 4096)
    moved = tmp_path / ".run.granflow-old-k1lled01"  # an old result moved aside, the new one in place
    moved.mkdir()
    (moved / "summary.json").write_text(json.dumps({"granflow_version": "0.2.0"}))
    (tmp_path / ".run.granflow-staging-empty000").mkdir()  # killed before its marker
    mine = tmp_path / ".run.granflow-staging-mine"  # the user's, of a similar name: no marker
    mine.mkdir()
    (mine / "field.npz").write_bytes(b"mine")
    other = tmp_path / ".run.backup"
    other.mkdir()
    (other / outdir.MARKER).write_text("granflow")
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:  # a run still writing: its staging folder is left alone
        live = tmp_path / ".run.granflow-staging-running"
        live.mkdir()
        (live / outdir.MARKER).write_text(f"granflow staging folder: pid {sleeper.pid} host "
                                          f"{__import__('socket').gethostname()}\n")
        before = {p: snapshot(p) for p in (mine, other, live)}
        granflow.save(fast_result, out, figures=False)
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["run", mine.name, other.name, live.name])
        assert {p: snapshot(p) for p in (mine, other, live)} == before
    finally:
        sleeper.kill()
        sleeper.wait()


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="a zombie is told from /proc (Linux)")
def test_the_staging_folder_of_a_writer_killed_a_moment_ago_is_removed(tmp_path, fast_result):
    """A writer killed with SIGKILL is a zombie until its parent reaps it and still answers
    kill(pid, 0): a run started in that moment removed nothing and left the staging folder (found
    by killing a run and starting the next within half a second). The zombie counts as gone."""
    out = tmp_path / "run"
    writer = subprocess.Popen([sys.executable, "-c", "pass"])
    try:
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not outdir._exited(writer.pid):
            time.sleep(0.01)  # the child has exited and is not reaped (no wait yet): a zombie
        assert outdir._exited(writer.pid)
        stale = tmp_path / ".run.granflow-staging-zombie00"
        stale.mkdir()
        (stale / outdir.MARKER).write_text(f"granflow staging folder: pid {writer.pid} host "
                                           f"{__import__('socket').gethostname()}\n")
        (stale / "field.npz").write_bytes(b"\0" * 4096)
        granflow.save(fast_result, out, figures=False)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    finally:
        writer.wait()


# --------------------------------------------------------------------------------------------
# sweeps: the table after every case, no worker outliving the sweep


def test_sweep_csv_is_written_after_every_case(tmp_path, monkeypatch, capsys):
    from granflow import sweep

    seen = []
    real_case_row = sweep.case_row

    def case_row(*args, **kwargs):
        with open(tmp_path / "sw" / "sweep.csv", newline="") as fh:
            seen.append([row["status"] for row in csv.DictReader(fh)])
        return real_case_row(*args, **kwargs)

    monkeypatch.setattr(sweep, "case_row", case_row)
    # no cap on the time spent rewriting (its own test below): a rewrite after every case, whatever
    # the machine's speed (on a loaded machine a write outlasted a case and the cap skipped one)
    monkeypatch.setattr(sweep, "TABLE_TIME_SHARE", math.inf)
    assert main(["sweep", *FAST_ARGS, "--no-overlay", "--phi-w", "4,8,12", "--jobs", "1",
                 "--out", str(tmp_path / "sw")]) == 0
    assert seen == [["pending"] * 3, ["ok", "pending", "pending"], ["ok", "ok", "pending"]]


def _children(pid):
    """Process ids whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry))
    return found


def _cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has exited


@pytest.mark.skipif(not LINUX, reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM])
def test_a_killed_sweep_leaves_no_worker_and_a_valid_table(signum, tmp_path):
    out = tmp_path / "sw"
    args = [sys.executable, "-m", "granflow", "sweep", "--top", "radial", "--resolution", "40", "--phi-w",
            "4:13:1", "--jobs", "2", "--keep", "all", "--no-figures", "--no-overlay", "--out", str(out)]
    # --keep all: the folders are loaded whole below; output to files: a worker that outlives the sweep would hold pipes open
    log = tmp_path / "stderr.txt"
    with open(log, "w") as err:
        process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        workers = []
        while True:  # until the workers run and one case is in the table
            assert process.poll() is None and time.monotonic() < deadline, log.read_text()
            workers = [p for p in _children(process.pid) if b"spawn_main" in _cmdline(p)] or workers
            try:
                statuses = [row["status"] for row in csv.DictReader(open(out / "sweep.csv", newline=""))]
            except OSError:
                statuses = []
            if len(workers) == 2 and "ok" in statuses and "pending" in statuses:
                break
            time.sleep(0.05)
        everyone = _children(process.pid)
        os.kill(process.pid, signum)
        process.wait(timeout=30)
        if signum == signal.SIGTERM:
            err = log.read_text()
            assert process.returncode == 128 + signal.SIGTERM and "granflow: interrupted" in err, err
        deadline = time.monotonic() + 10
        while any(_alive(p) for p in everyone) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [p for p in everyone if _alive(p)]
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    with open(out / "sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 10 and {row["status"] for row in rows} <= {"ok", "pending"}
    for row in rows:
        folder = out / f"phi_w={float(row['phi_w']):g},resolution=40,top=radial"
        if row["status"] == "ok":
            assert float(row["wall_sigma_n_max"]) > 0 and _complete(folder) == float(row["phi_w"])
        else:  # a case not finished: no folder, or one that finished after the last table
            assert row["wall_sigma_n_max"] == "" and (not folder.exists() or _complete(folder))


def test_a_large_table_is_rewritten_within_its_share_of_the_time(monkeypatch, tmp_path):
    from granflow import sweep

    writes = []

    def slow_write(path, cases, rows):  # as a table of some 1,000 cases
        writes.append(time.monotonic())
        time.sleep(0.02)

    monkeypatch.setattr(sweep, "write_csv", slow_write)
    table = sweep._Table(tmp_path / "sweep.csv", [], [])
    start = time.monotonic()
    while time.monotonic() - start < 1.0:  # cases finishing faster than the table is written
        table.update()
    # a write of 0.02 s at most every 0.02 / TABLE_TIME_SHARE = 0.4 s: 3 in the second, not 50
    assert 2 <= len(writes) <= 4
