"""What the writing of a results folder overlaps (granflow._overlap): the figures drawn half in a
forked child are those drawn in one process, and a child that fails costs time, never a figure."""

import os
import sys
import threading

import pytest

import granflow
from granflow import _overlap, run

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux only")


@pytest.fixture(scope="module")
def result():
    return granflow.solve_hopper(resolution=12)


def _pngs(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.png"))}


def test_the_figures_drawn_beside_a_child_are_those_of_one_process(result, tmp_path, monkeypatch):
    seen = []
    original = _overlap.figures_in_a_child

    def spy(draw, names):
        cm = original(draw, names)
        seen.append(_overlap.can_fork())
        return cm

    monkeypatch.setattr(_overlap, "figures_in_a_child", spy)
    granflow.save(result, tmp_path / "forked")
    assert seen == [True]  # (the suite's worker runs no other thread here)
    monkeypatch.setattr(_overlap, "can_fork", lambda: False)
    granflow.save(result, tmp_path / "alone")
    forked, alone = _pngs(tmp_path / "forked"), _pngs(tmp_path / "alone")
    assert set(forked) == {"mesh.png", "stress.png", "velocity.png", "wall_pressure.png"}
    assert forked == alone  # byte for byte


def test_a_failing_child_leaves_its_figures_to_the_parent(tmp_path):
    parent = os.getpid()
    drawn = []

    def draw(names):
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        drawn.extend(names)

    with _overlap.figures_in_a_child(draw, ["a.png", "b.png"]) as theirs:
        assert theirs == ["a.png", "b.png"]
    assert drawn == ["a.png", "b.png"]  # drawn again by the parent


def test_the_child_is_killed_when_the_parent_fails(tmp_path):
    parent, marker = os.getpid(), tmp_path / "child-finished"

    def draw(names):
        if os.getpid() != parent:
            import time

            time.sleep(5.0)
            marker.write_text("finished")

    with pytest.raises(ZeroDivisionError):
        with _overlap.figures_in_a_child(draw, ["a.png"]):
            1 / 0
    assert not marker.exists()
    with pytest.raises(ChildProcessError):
        os.waitpid(-1, os.WNOHANG)  # no child left, not even a zombie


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

