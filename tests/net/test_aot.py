"""The kernels built ahead of time (granflow.net.aot) and the choice between them and numba's."""

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

import granflow
from granflow.net import aot, kernels


def _load(folder):
    """The extension module built into ``folder``, imported from there."""
    path = next(p for p in folder.glob(f"{kernels.COMPILED}.*") if p.suffix in (".so", ".pyd"))
    spec = importlib.util.spec_from_file_location(f"granflow.net.{kernels.COMPILED}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The extension module built by the install's step, into a folder of its own (about 20 s)."""
    folder = tmp_path_factory.mktemp("aot")
    record = aot.build(folder)
    return folder, json.loads(record.read_text())


def test_the_build_records_what_it_was_built_for(built):
    folder, record = built
    assert record == kernels.record()  # these sources, this processor, this Python and numpy
    assert record["stamp"] == kernels.stamp().hex() and record["processor"].startswith(("cpuinfo:", "llvm:"))
    module = _load(folder)
    assert all(callable(getattr(module, name)) for name in kernels.ENTRY_POINTS)


def test_ahead_of_time_and_just_in_time_kernels_give_the_same_hopper(built, monkeypatch):
    """The same sources through the same compiler for the same processor: the discharge hopper
    (stress march, lines, velocity) and the filling one agree to round-off, node by node."""
    module = _load(built[0])
    jit = kernels.functions("jit")
    for inputs in ({}, {"state": "filling"}, {"phi_w": 35.0}):
        for name in kernels.ENTRY_POINTS:
            monkeypatch.setattr(kernels, name, jit[name], raising=False)
        reference = granflow.solve_hopper(resolution=12, **inputs)
        for name in kernels.ENTRY_POINTS:
            monkeypatch.setattr(kernels, name, getattr(module, name), raising=False)
        result = granflow.solve_hopper(resolution=12, **inputs)
        assert result.summary["nodes"] == reference.summary["nodes"]
        for key in ("sigma_n", "tau"):
            np.testing.assert_allclose(result.wall[key], reference.wall[key], rtol=1e-12, atol=1e-9)
        assert set(result.field) == set(reference.field)
        for key in ("p", "psi", "u", "v")[:4 if "u" in reference.field else 2]:
            np.testing.assert_allclose(result.field[key], reference.field[key], rtol=1e-12, atol=1e-12)


def test_the_ahead_of_time_kernels_release_the_interpreter_lock(built):
    """While a kernel runs on one thread, another runs Python: the command line overlaps the
    solve with matplotlib's import, and field.vtu with the figures.  One long kernel call (half a
    million points located and interpolated in a net): the main thread's longest pause stays a
    small part of it (with the lock held it lasts the whole call: 0.195 s of 0.197 s measured
    with the jit kernels, 0.005 s with these)."""
    import threading
    import time

    module = _load(built[0])
    regions = granflow.solve_hopper(resolution=48, state="filling").solution.regions
    net = max((region.net for region in regions), key=lambda net: net.node_count)
    tri, nbr = net.triangles()
    inside = [np.ascontiguousarray(np.tile(0.999 * v + 0.001 * v.mean(), 16)) for v in (net.x, net.y)]
    arguments = (net.x, net.y, net.p, net.psi, tri, nbr, *inside)
    start = time.perf_counter()
    module.interpolate_many(*arguments)
    call = time.perf_counter() - start
    worker = threading.Thread(target=module.interpolate_many, args=arguments)
    last = time.perf_counter()
    worker.start()
    pause = 0.0
    while worker.is_alive():
        now = time.perf_counter()
        pause, last = max(pause, now - last), now
    assert call > 0.1 and pause < 0.25 * call, (call, pause)


def test_a_record_that_does_not_fit_leaves_the_kernels_to_numba(tmp_path, monkeypatch):
    """No record, an unreadable one, or one of other sources or another processor: numba's."""
    monkeypatch.setattr(kernels, "FOLDER", tmp_path)
    assert kernels._compiled_module() is None  # no record
    (tmp_path / kernels.RECORD).write_text("{truncated")
    assert kernels._compiled_module() is None
    fits = kernels.record()
    for key, other in (("stamp", "0" * 64), ("processor", "cpuinfo:another"), ("numpy", "1"),
                       ("python", "cpython-399")):
        (tmp_path / kernels.RECORD).write_text(json.dumps({**fits, key: other}))
        assert kernels._compiled_module() is None, key


def test_the_kernels_can_be_chosen(monkeypatch):
    """``GRANFLOW_KERNELS=jit`` takes numba's kernels whatever is installed."""
    monkeypatch.setenv("GRANFLOW_KERNELS", "jit")
    kernels.backend.cache_clear()
    try:
        assert kernels.backend() == "jit"
        assert kernels.functions()["march_region"].__module__ == "granflow.net._march"
    finally:
        monkeypatch.delenv("GRANFLOW_KERNELS")
        kernels.backend.cache_clear()
    with pytest.raises(AttributeError, match="no attribute 'not_a_kernel'"):
        kernels.not_a_kernel  # noqa: B018


def test_a_run_with_the_ahead_of_time_kernels_imports_no_numba():
    """What the ahead-of-time kernels are for: a warm process neither imports numba nor its
    compiler, so it starts as fast as numpy and granflow import."""
    if kernels.backend() != "aot":
        pytest.skip("the ahead-of-time kernels are not installed here (an editable install)")
    probe = ("import sys, granflow; r = granflow.solve_hopper(resolution=12); "
             "print(r.summary['compile_s'], any(m.split('.')[0] in ('numba', 'llvmlite') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["0.0", "False"], out.stdout
