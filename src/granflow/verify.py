"""``granflow verify``: the exact-solution cases at fixed resolutions, with their errors.

Each row compares one computed quantity with its exact value; the tests assert the same
cases with stated tolerances.
"""

from __future__ import annotations

import math

import numpy as np

from . import cases, exact

PRANDTL_FAN_INTERVALS = 200


def radial_hopper_errors(resolution=None, theta_w=23.0, phi=30.0, phi_w=11.5):
    """Solve the radial-top hopper and compare every node with the Jenike radial field.

    Returns ``(result, field, max_rel_error_p, max_abs_error_psi)``.
    """
    from .hopper import solve_hopper
    from .problem import DEFAULT_RESOLUTION

    res = DEFAULT_RESOLUTION if resolution is None else resolution
    result = solve_hopper(top="radial", theta_w=theta_w, phi=phi, phi_w=phi_w, resolution=res)
    field = exact.radial_field(math.radians(theta_w), math.radians(phi), math.radians(phi_w))
    f = result.field
    unit_weight = result.inputs["density"] * result.inputs["g"]
    p_ex, psi_ex = field.p_psi_at(f["x"], f["y"], unit_weight)
    err_p = np.max(np.abs(f["p"] / p_ex - 1.0))
    dpsi = np.angle(np.exp(2j * (f["psi"] - psi_ex))) / 2.0  # psi is stored modulo pi
    err_psi = np.max(np.abs(dpsi))
    return result, field, float(err_p), float(err_psi)


def run_verification():
    """Run every case; return a list of ``{case, quantity, exact, computed, rel_error}``."""
    rows = []

    def add(case, quantity, exact_value, computed):
        rows.append({
            "case": case,
            "quantity": quantity,
            "exact": float(exact_value),
            "computed": float(computed),
            "rel_error": float(abs(computed - exact_value) / abs(exact_value)),
        })

    for state in ("passive", "active"):
        run = cases.rankine_flat_top(state)
        add(run.name, run.quantity, run.exact, run.computed)
    run = cases.rankine_goursat()
    add(run.name, run.quantity, run.exact, run.computed)
    for phi in (20.0, 30.0, 40.0):
        run = cases.prandtl_fan(phi, fan_intervals=PRANDTL_FAN_INTERVALS)
        add(run.name, run.quantity, run.exact, run.computed)
    result, field, err_p, err_psi = radial_hopper_errors()
    wall = result.wall
    r_last = math.hypot(wall["x"][-1], wall["y"][-1])
    unit_weight = result.inputs["density"] * result.inputs["g"]
    add("radial-top hopper (Jenike field)", "wall sigma_n at the outlet",
        unit_weight * r_last * field.wall_stress_ratio, wall["sigma_n"][-1])
    axis = (result.field["boundary"] == 1) & (result.field["x"] >= result.summary["x_outlet"])
    k = np.flatnonzero(axis)[np.argmin(result.field["x"][axis])]
    r_axis = result.field["x"][k]
    add("radial-top hopper (Jenike field)", "p on the axis, lowest node",
        unit_weight * r_axis * field.s_axis, result.field["p"][k])
    return rows
