"""Random sample of the wedge flat-top domain (docs/solvable_domain.md).

Case ``i`` draws theta_w in [10, 40], phi in [20, 45] (deg), the surcharge from 0, 1000 and
5000 Pa and the state from ``random.Random(i)``, and phi_w in [0, phi + 5] from
``random.Random(10000 + i)`` (all rounded to 0.01).  Prints one JSON line per run: the inputs,
the outcome, the named limit (if any), what ``granflow.limits.documented_domain`` says and,
for a solved run, its invariants: ``friction`` (the largest relative error of the wall's
``tau / sigma_n`` against ``tan(min(phi_w, phi))``; where the active Rankine state reaches a
filling wall, theta_w >= 45 - phi/2, only an excess counts), ``traction`` (the largest traction jump on
any line, relative), ``balance`` (the largest vertical balance residual of the sections at 0.8,
0.5, 0.2 and 0.05 of the height above the outlet, relative to the weight) and ``wall_to_outlet``
(the wall table reaches the outlet).

    python benchmarks/domain_sample.py N RESOLUTIONS [GEOMETRY] [FIRST_SEED] > sample.jsonl
    python benchmarks/domain_sample.py 200 12,24,48 > sample.jsonl

``GEOMETRY`` ``silo`` samples wedge silos (docs/silo.md): a bin of height in [0.5, 8] m (the top
width is 2 m) drawn from ``random.Random(20000 + i)``, in the filling state under the flat top
(surcharge as above); ``silo-deep`` the same bins under the deep top, filling or the passive bin
(``bin_state = passive``) in discharge; ``silo-passive`` the passive bin under the flat top
(which stops at the transition, ``CrossingLinesError``: its row records the bin's wall friction
and the number of its lines).
"""
import json
import math
import random
import sys
import time
from multiprocessing import Pool

import numpy as np


def case(i):
    """The inputs of case ``i``."""
    rng = random.Random(i)
    c = dict(theta_w=round(rng.uniform(10, 40), 2), phi=round(rng.uniform(20, 45), 2),
             surcharge=rng.choice([0.0, 1000.0, 5000.0]), state=rng.choice(["discharge", "filling"]))
    c["phi_w"] = round(random.Random(10_000 + i).uniform(0, c["phi"] + 5), 2)
    return c


def run(args):
    """Solve one case at one resolution; the JSON row."""
    i, res, geometry = args
    import granflow
    from granflow import limits
    from granflow.problem import HopperProblem
    c = case(i); c.update(resolution=res, geometry=geometry)
    if geometry.startswith("silo"):
        c.update(geometry="wedge", bin_height=round(random.Random(20_000 + i).uniform(0.5, 8.0), 2))
        if geometry == "silo":
            c["state"] = "filling"
        elif geometry == "silo-passive":
            c.update(state="discharge", bin_state="passive")
        else:
            c.update(top="deep", surcharge=0.0)
            if c["state"] == "discharge":
                c["bin_state"] = "passive"
    t = time.perf_counter()
    limit = None
    checked = {}
    try:
        result = granflow.solve_hopper(HopperProblem.from_inputs(**c)); out = "ok"
        checked = invariants(result, c)
    except granflow.errors.CrossingLinesError as e:  # the passive bin down to the transition
        out = "bin"
        w = e.bin_wall
        loaded = w["sigma_n"] > 0.0
        mu = math.tan(math.radians(min(c["phi_w"], c["phi"])))
        checked = dict(friction=float(np.max(np.abs(w["tau"][loaded] / w["sigma_n"][loaded] - mu))) / mu if mu else 0.0,
                       lines=len(e.transition["bin_lines"]))
    except Exception as e:
        out = f"{type(e).__name__}: {e}"; limit = getattr(e, "limit", None)
    try:
        dom = limits.documented_domain(HopperProblem.from_inputs(**c).inputs())
    except Exception as e:
        dom = f"?{e}"
    return dict(seed=i, **c, out=out, limit=limit, domain=dom, t=round(time.perf_counter() - t, 2), **checked)


def invariants(result, c):
    """The checks of a solved run (see the module docstring)."""
    import math

    import numpy as np
    from granflow import checks
    friction = math.tan(math.radians(min(c["phi_w"], c["phi"])))
    ratio = np.asarray(checks.wall_friction_ratio(result))
    if c["state"] == "filling" and c["theta_w"] >= 45.0 - 0.5 * c["phi"]:
        # the active Rankine state reaches the wall (README, Solvable domain): the friction is
        # an inequality there, mobilised up to tan(phi_w)
        ratio = np.maximum(ratio, friction) if np.all(ratio <= friction * (1 + 1e-12)) else ratio
    x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
    return dict(
        friction=float(np.max(np.abs(ratio - friction)) / friction) if friction > 0 else float(np.max(np.abs(ratio))),
        traction=max([max(checks.traction_jumps(result, d["k"])) for d in result.summary["discontinuities"]],
                     default=0.0),
        balance=max(abs(checks.vertical_balance(result, x_out + f * (x_top - x_out))) for f in (0.8, 0.5, 0.2, 0.05)),
        wall_to_outlet=bool(abs(float(np.min(result.wall["x"])) - x_out) <= 1e-9 * x_top))


if __name__ == "__main__":
    n, res = int(sys.argv[1]), [int(r) for r in sys.argv[2].split(",")]
    geometry = sys.argv[3] if len(sys.argv) > 3 else "wedge"
    start = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    with Pool(2) as p:
        for row in p.imap_unordered(run, [(i, r, geometry) for i in range(start, start + n) for r in res]):
            print(json.dumps(row), flush=True)
