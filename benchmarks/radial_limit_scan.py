"""Scan of the radial top near its limit (docs/solvable_domain.md, "Fixed").

phi = 20, 25, 30, 35, 40; ``phi_w`` from 0 to the limit (``limits.radial_top_wall_friction_limit``)
less 0.2 deg in 1-deg steps; theta_w = 10, 20, 30; each at the given resolutions, one after
another (one process: the scan takes 20-40 minutes at resolutions 12 to 96).  Writes one CSV row
per run: the inputs, ``ok`` or ``fail``, the arc's refinement (``radial_field.arc_refinement``,
1 where the net did not fold), the node count, the wall's normal force and the outlet force, the
time and the error's first line.

    python benchmarks/radial_limit_scan.py scan.csv 12,16,24,32,48,64,96
"""
import csv
import sys
import time

import granflow
from granflow.errors import GranflowError
from granflow.limits import radial_top_wall_friction_limit

COLUMNS = ["phi", "phi_w", "theta_w", "resolution", "status", "arc_refinement", "nodes", "wall_force_normal",
           "outlet_force", "seconds", "error"]


def cases():
    """The scan's ``(phi, phi_w, theta_w)``."""
    for phi in (20, 25, 30, 35, 40):
        limit = radial_top_wall_friction_limit(phi)
        for theta_w in (10, 20, 30):
            phi_w = 0
            while phi_w <= limit - 0.2:
                yield phi, phi_w, theta_w
                phi_w += 1


def run(phi, phi_w, theta_w, resolution):
    """One run: its CSV row."""
    start = time.perf_counter()
    row = [phi, phi_w, theta_w, resolution]
    try:
        result = granflow.solve_hopper(top="radial", phi=phi, phi_w=phi_w, theta_w=theta_w, resolution=resolution)
    except GranflowError as exc:
        return row + ["fail", "", "", "", "", round(time.perf_counter() - start, 3),
                      f"{type(exc).__name__}: {str(exc).splitlines()[0][:200]}"]
    s = result.summary
    return row + ["ok", s["radial_field"].get("arc_refinement", 1), s["nodes"], s["wall_force_normal"],
                  s["outlet_force"], round(time.perf_counter() - start, 3), ""]


def main(out, resolutions):
    with open(out, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for case in cases():
            for resolution in resolutions:
                writer.writerow(run(*case, resolution))
                fh.flush()


if __name__ == "__main__":
    main(sys.argv[1], [int(r) for r in sys.argv[2].split(",")])
