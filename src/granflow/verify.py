"""``granflow verify``: the exact-solution cases at fixed resolutions, with their errors.

Each row compares one computed quantity with its exact value; the tests assert the same
cases with stated tolerances.
"""

from __future__ import annotations

import math

import numpy as np

from . import cases, exact

PRANDTL_FAN_INTERVALS = 200


def radial_hopper_errors(resolution=None, theta_w=23.0, phi=30.0, phi_w=11.5, geometry="wedge"):
    """Solve the radial-top hopper and compare every node with the Jenike radial field.

    ``geometry`` is ``"wedge"`` or ``"conical"`` (the conical radial field, axisymmetric net).
    Returns ``(result, field, max_rel_error_p, max_abs_error_psi)``.
    """
    from .silo import solve_hopper
    from .problem import DEFAULT_RESOLUTION

    res = DEFAULT_RESOLUTION if resolution is None else resolution
    result = solve_hopper(top="radial", theta_w=theta_w, phi=phi, phi_w=phi_w, resolution=res, geometry=geometry)
    field = exact.radial_field(math.radians(theta_w), math.radians(phi), math.radians(phi_w), geometry=geometry)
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
    run = cases.lancellotta_fan(30.0, 15.0, fan_intervals=PRANDTL_FAN_INTERVALS)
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
    from .silo import solve_hopper

    weightless = solve_hopper(density=0.0, surcharge=1000.0, resolution=8)
    ref = exact.weightless_hopper(math.radians(23.0), math.radians(30.0), math.radians(11.5), 1000.0, 2.0, 0.2)
    add("weightless zigzag hopper", "line 1 meets the axis at x", ref["lines"][0]["end"][0],
        weightless.summary["discontinuities"][0]["end"][0])
    add("weightless zigzag hopper", "line 4 meets the wall at x", ref["lines"][3]["end"][0],
        weightless.summary["discontinuities"][3]["end"][0])
    region = weightless.field["region"] == 4
    add("weightless zigzag hopper", "p in region 4", ref["regions"][3]["p"], float(np.mean(weightless.field["p"][region])))
    default = solve_hopper()
    add("free-surface corner (self-similar)", "line 1 meets the axis at x", free_surface_line_end(),
        default.summary["discontinuities"][0]["end"][0])
    return rows


def free_surface_line_end(theta_w=23.0, phi=30.0, phi_w=11.5, top_width=2.0):
    """Height where the first line of a free-surface hopper meets the axis, from the corner field.

    With no surcharge the line is the straight ray of :func:`granflow.exact.free_surface_corner`.
    """
    from .physics import vertex_jump, wall_psi

    tw, ph = math.radians(theta_w), math.radians(phi)
    psi_w = float(wall_psi(tw + math.pi / 2, ph, math.radians(phi_w), "passive"))

    def inside(d):
        return (math.cos(tw) * d[1] - math.sin(tw) * d[0] < 0) and d[0] < 0

    _, _, d = vertex_jump(0.0, psi_w, ph, inside, (-1.0, -1.0))
    corner = exact.free_surface_corner(tw, ph, psi_w, "passive", math.atan2(d[1], d[0]))
    half = 0.5 * top_width
    lam = -half / math.sin(corner.theta_line)
    return half / math.tan(tw) + lam * math.cos(corner.theta_line)
