"""The reference paper's hopper (theta_w = 23, phi = 30, phi_w = 11.5 deg): solve, check, plot.

Run ``python examples/default_hopper.py [--resolution N] [--out FOLDER]``.  Writes the whole
results folder (as ``granflow hopper`` does) to ``FOLDER/default-hopper/`` and prints the
checks every run should pass: traction continuous across every line, Coulomb friction at the
wall, vertical equilibrium of the material above a few horizontal cuts.
"""

import argparse
from pathlib import Path

import numpy as np

import granflow
from granflow import checks

#: Settings for a quick run (the test suite runs every example with these).
QUICK = {"resolution": 8}


def main(resolution=24, out="examples-output"):
    # parameters: the paper's case, a free surface, discharge
    problem = granflow.HopperProblem.from_inputs(theta_w=23.0, phi=30.0, phi_w=11.5, surcharge=0.0,
                                                 state="discharge", resolution=resolution)
    # solve
    result = granflow.solve_hopper(problem)
    s = result.summary
    print(f"{result.message}: {s['nodes']} nodes, {s['regions']} regions, "
          f"{len(s['discontinuities'])} discontinuities, {s['runtime_s']:.1f} s")
    # check
    jumps = max(max(checks.traction_jumps(result, line["k"])) for line in s["discontinuities"])
    friction = checks.wall_friction_ratio(result)
    balance = [checks.vertical_balance(result, x) for x in np.linspace(s["x_outlet"], s["x_top"], 5)[1:-1]]
    print(f"largest traction jump across a line (relative): {jumps:.1e}")
    print(f"wall friction tau/sigma_n: {friction.min():.6f} .. {friction.max():.6f} "
          f"(tan phi_w = {np.tan(np.radians(11.5)):.6f})")
    print("vertical balance residuals above three cuts:", ", ".join(f"{b:+.1e}" for b in balance))
    assert jumps < 1e-8 and np.allclose(friction, np.tan(np.radians(11.5)), rtol=1e-9)
    assert max(abs(b) for b in balance) < 2e-2
    # plot: every figure, the ParaView files and report.html, in one atomic folder
    folder = granflow.save(result, Path(out) / "default-hopper")
    print(f"results folder written to {folder}/ (open report.html)")
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=24)
    parser.add_argument("--out", default="examples-output")
    args = parser.parse_args()
    main(args.resolution, args.out)
