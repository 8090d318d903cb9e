"""What the writing of a results folder overlaps (granflow._overlap): the figures drawn half in a
forked child are those drawn in one process, and a child that fails costs time, never a figure.

The forking cases run in a fresh process each: a test process may hold threads of other tests,
and a process with other threads does not fork (:func:`granflow._overlap.can_fork`)."""

import subprocess
import sys
import textwrap
import threading

import pytest

from granflow import _overlap

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux only")


def _run(code, tmp_path):
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code), str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


def test_the_figures_drawn_beside_a_child_are_those_of_one_process(tmp_path):
    code = """
        import sys
        from pathlib import Path
        import granflow
        from granflow import _overlap
        folder = Path(sys.argv[1])
        result = granflow.solve_hopper(resolution=12)
        taken = []
        original = _overlap.figures_in_a_child
        def spy(draw, names):
            taken.append(_overlap.can_fork())
            return original(draw, names)
        _overlap.figures_in_a_child = spy
        granflow.save(result, folder / "forked")
        _overlap.can_fork = lambda: False
        granflow.save(result, folder / "alone")
        pngs = [{p.name: p.read_bytes() for p in sorted((folder / f).glob("*.png"))} for f in ("forked", "alone")]
        print(taken[0], sorted(pngs[0]) == ["mesh.png", "stress.png", "velocity.png", "wall_pressure.png"],
              pngs[0] == pngs[1])
    """
    assert _run(code, tmp_path) == ["True", "True", "True"]  # forked; all four; byte for byte


def test_a_failing_child_leaves_its_figures_to_the_parent(tmp_path):
    code = """
        import os
        from granflow import _overlap
        parent, drawn = os.getpid(), []
        def draw(names):
            if os.getpid() != parent:
                raise RuntimeError("the child fails")
            drawn.extend(names)
        with _overlap.figures_in_a_child(draw, ["a.png", "b.png"]) as theirs:
            print(*theirs)
        print(*drawn)
    """
    assert _run(code, tmp_path) == ["a.png", "b.png", "a.png", "b.png"]  # taken by the child, drawn again here


def test_the_child_is_killed_when_the_parent_fails(tmp_path):
    code = """
        import os, sys, time
        from pathlib import Path
        from granflow import _overlap
        parent, marker = os.getpid(), Path(sys.argv[1]) / "child-finished"
        def draw(names):
            if os.getpid() != parent:
                time.sleep(3.0)
                marker.write_text("finished")
        try:
            with _overlap.figures_in_a_child(draw, ["a.png"]):
                1 / 0
        except ZeroDivisionError:
            pass
        try:
            os.waitpid(-1, os.WNOHANG)
            print("a child is left")
        except ChildProcessError:
            print("no child left")
        time.sleep(3.5)
        print(marker.exists())
    """
    assert _run(code, tmp_path) == ["no", "child", "left", "False"]  # not even a zombie; it never finished


def test_no_child_with_another_thread_running():
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        assert not _overlap.can_fork()
        with _overlap.figures_in_a_child(lambda names: None, ["a.png"]) as theirs:
            assert theirs == []
    finally:
        stop.set()
        other.join()
