"""Tier 4: every script in examples/ runs, quickly, and writes its figure or results folder.

Parametrised over the folder listing, so a new example is picked up automatically.  Each
example exposes ``main(..., out=...)`` and a dict ``QUICK`` of small settings for this test.
"""

import runpy
import time
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.py"))


def test_there_are_examples():
    assert {p.stem for p in EXAMPLES} >= {"default_hopper", "wall_friction_study", "radial_field_check"}


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    import matplotlib.pyplot as plt

    namespace = runpy.run_path(str(script), run_name="granflow_example")
    assert callable(namespace.get("main")), f"{script.name} has no main()"
    settings = dict(namespace.get("QUICK", {"resolution": 8}))
    before = set(plt.get_fignums())  # (figures another test of this process left open are not the example's)
    start = time.perf_counter()
    namespace["main"](**settings, out=tmp_path)
    print(f"{script.name}: {time.perf_counter() - start:.1f} s")
    written = [p for p in tmp_path.rglob("*.png")]
    assert written, f"{script.name} wrote no figure"
    assert set(plt.get_fignums()) <= before, f"{script.name} left figures open"
