"""A whole silo: a bin twice as tall as it is wide on the paper's hopper, filled.

Run ``python examples/silo.py [--resolution N] [--out FOLDER]``.  Solves the filling silo (active
in bin and hopper: a centred fan at the bin's top corner, a discontinuity from the transition, the
hopper's lines below), prints the wall stress across the transition beside EN 1991-4's and
Janssen's, checks the invariants, writes the results folder to ``FOLDER/silo/`` and, for the
discharge of the same silo (an active bin over the passive hopper), prints what the jump
conditions fix at the transition and draws them (``FOLDER/switch_wall_pressure.png``: the bin's
wall pressure and, just below the transition, the band of admissible wall stresses), and for the
passive bin its saw-tooth wall stress down to the transition
(``FOLDER/passive_bin_wall_pressure.png``).
"""

import argparse
from pathlib import Path

import numpy as np

import granflow
from granflow import checks, design, plotting

#: Settings for a quick run (the test suite runs every example with these).
QUICK = {"resolution": 8}


def main(resolution=24, out="examples-output"):
    # parameters: the paper's hopper (2 m wide at the top) under a bin 4 m tall
    inputs = dict(theta_w=23.0, phi=30.0, phi_w=11.5, top_width=2.0, bin_height=4.0, resolution=resolution)
    result = granflow.solve_hopper(state="filling", **inputs)
    s = result.summary
    t = s["transition"]
    print(f"{result.message}: {s['nodes']} nodes, {len(s['discontinuities'])} discontinuities")
    print(f"wall normal stress at the transition ({t['x']:.3f} m above the apex): {t['sigma_n_above']:.0f} Pa "
          f"above, {t['sigma_n_below']:.0f} Pa below (ratio {t['ratio']:.3f})")
    # the design curves at the same place: Janssen with the yielding wall's K, EN 1991-4
    janssen = design.janssen_wall_stress(np.array([inputs["bin_height"]]), half_width=1.0, phi=30.0, phi_w=11.5,
                                         unit_weight=1500 * 9.81, state="active")
    en = design.en1991_silo_wall_pressure(bin_height=4.0, half_width=1.0, theta_w=23.0, phi=30.0, phi_w=11.5,
                                          unit_weight=1500 * 9.81)
    print(f"Janssen (K = {janssen.K:.4f}) just above: {janssen.p_n[0]:.0f} Pa; EN 1991-4's transition ratio "
          f"C_b F_e / (C_h K) = {en.transition_ratio:.3f}")
    # check: traction across every line, friction on both walls, vertical balance
    jumps = max(max(checks.traction_jumps(result, line["k"])) for line in s["discontinuities"])
    friction = checks.wall_friction_ratio(result)
    balance = [checks.vertical_balance(result, x) for x in np.linspace(s["x_outlet"], s["x_top"], 6)[1:-1]]
    print(f"largest traction jump {jumps:.1e}; friction {friction.min():.6f} .. {friction.max():.6f}; "
          "balance " + ", ".join(f"{b:+.1e}" for b in balance))
    assert jumps < 1e-8 and np.allclose(friction, np.tan(np.radians(11.5)), rtol=1e-9)
    assert max(abs(b) for b in balance) < 2e-2
    folder = granflow.save(result, Path(out) / "silo")
    print(f"results folder written to {folder}/ (open report.html)")
    # discharge with the active bin: the switch at the transition (the hopper's field is not built)
    try:
        granflow.solve_hopper(state="discharge", **inputs)
    except granflow.errors.TransitionSwitchError as stop:
        low, high = stop.transition["sigma_n_below_range"]
        print(f"discharge: the switch line rises {stop.transition['line_angle_deg']:.1f} deg toward the axis; "
              f"wall stress just below the transition {stop.transition['sigma_n_below']:.0f} Pa "
              f"(admissible {low:.0f} to {high:.0f} Pa)")
        assert stop.bin_wall["sigma_n"][-1] == stop.transition["sigma_n_above"]
        plotting.write_figure(plotting.plot_switch_wall_pressure(stop), Path(out) / "switch_wall_pressure.png", dpi=110)
    # discharge with the passive bin under the flat top: the bin's saw-tooth wall stress (the hopper
    # below is not built: the line from the transition would cross the bin's last line)
    try:
        granflow.solve_hopper(state="discharge", bin_state="passive", **inputs)
    except granflow.errors.CrossingLinesError as stop:
        wall = stop.bin_wall
        print(f"passive bin: {len(stop.transition['bin_lines'])} lines; wall stress up to {wall['sigma_n'].max():.0f} Pa, "
              f"{stop.transition['sigma_n_above']:.0f} Pa just above the transition")
        plotting.write_figure(plotting.plot_switch_wall_pressure(stop), Path(out) / "passive_bin_wall_pressure.png",
                              dpi=110)
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=24)
    parser.add_argument("--out", default="examples-output")
    args = parser.parse_args()
    main(args.resolution, args.out)
