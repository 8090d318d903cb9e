"""Orchestration: from a :class:`~granflow.problem.HopperProblem` to a :class:`~granflow.results.HopperResult`.

The half hopper (right wall and axis) is solved; the problem is symmetric.  The regions are
built by :func:`granflow.net.march` with the boundaries the problem demands; nothing here
computes a node itself.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import exact
from ._version import __version__
from .errors import ParameterError
from .net import CauchyData, LineBoundary, march
from .physics import CoulombLaw, axis_psi, wall_psi, wall_tractions
from .problem import HopperProblem
from .results import HopperResult

MAX_GENERATIONS = 2_000_000
#: Codes of the ``boundary`` array of ``field.npz``: which boundary a node lies on.
BOUNDARY_CODES = {"axis": 1, "wall": 2}


def solve_hopper(problem: HopperProblem | None = None, **inputs) -> HopperResult:
    """Solve a hopper problem (one call from problem to result).

    Parameters
    ----------
    problem : HopperProblem, optional
        The problem; if omitted it is built from ``inputs`` (``theta_w=...``, ``phi=...`` ...,
        the names of :meth:`HopperProblem.inputs`).

    Returns
    -------
    HopperResult

    Raises
    ------
    ParameterError
        Invalid input, or no solution of the requested kind exists (e.g. no radial field).
    NumericalError
        A region could not be built (characteristic data, folding net, no convergence).
    """
    if problem is None:
        problem = HopperProblem.from_inputs(**inputs)
    elif inputs:
        raise TypeError("give either a problem or keyword inputs, not both")
    start = time.perf_counter()
    if problem.top == "radial":
        solution = _solve_radial_top(problem)
    else:  # pragma: no cover - HopperProblem validates `top`
        raise ParameterError("top", f"unknown top {problem.top!r}")
    solution["runtime_s"] = time.perf_counter() - start
    return _assemble(problem, solution)


def _solve_radial_top(problem: HopperProblem) -> dict:
    """The verification problem: the Jenike radial field as Cauchy data on the arc r = R."""
    mat, geo = problem.material, problem.geometry
    if not problem.passive:
        raise ParameterError(
            "state", "the radial top exists for the discharge state only (no active radial field "
            "exists in a converging hopper); use --top flat for filling"
        )
    law = CoulombLaw(mat.phi_rad, mat.unit_weight)
    theta_w = geo.theta_w_rad
    field = exact.radial_field(theta_w, mat.phi_rad, geo.phi_w_rad)
    radius = 0.5 * geo.top_width / math.sin(theta_w)
    theta = np.linspace(0.0, theta_w, problem.resolution + 1)
    s, psi = field.s(theta), field.psi(theta)
    x, y = radius * np.cos(theta), radius * np.sin(theta)
    x[-1], y[-1] = geo.x_top, 0.5 * geo.top_width  # the top corner, exactly on the wall
    psi_w = float(wall_psi(geo.wall_outward_normal, mat.phi_rad, geo.phi_w_rad, problem.state, psi[-1]))
    psi_a = axis_psi(problem.state, psi[0])
    # The ends of the arc lie on the axis and the wall: their psi is the boundary's own.
    psi[0], psi[-1] = psi_a, psi_w
    data = CauchyData(law, x, y, mat.unit_weight * radius * s, psi, downstream=(-1.0, 0.0),
                      where="top arc, region 1")
    axis = LineBoundary((0.0, 0.0), (1.0, 0.0), psi_a, name="axis")
    wall = LineBoundary((0.0, 0.0), (math.cos(theta_w), math.sin(theta_w)), psi_w, name="wall")
    left, right = (wall, axis) if data.reversed else (axis, wall)
    x_out = geo.x_outlet

    def below_outlet(row):
        return "outlet" if np.all(row.x < x_out) else None

    net = march(law, data.orientation, data.row(True, True), left=left, right=right,
                stop=below_outlet, max_generations=MAX_GENERATIONS, name="region 1")
    return {
        "law": law,
        "regions": [{"net": net, "left": left.name, "right": right.name, "top_corner_on_wall": True}],
        "wall_psi": psi_w,
        "radial": field,
        "radius": radius,
    }


def _assemble(problem: HopperProblem, solution: dict) -> HopperResult:
    geo = problem.geometry
    law = solution["law"]
    x_out = geo.x_outlet
    parts = []
    wall_parts = []
    for region, info in enumerate(solution["regions"], start=1):
        net = info["net"]
        flat = net.flat()
        flat["region"] = np.full(flat["x"].size, region, dtype=np.int64)
        codes = np.zeros(3, dtype=np.int64)
        codes[1] = BOUNDARY_CODES.get(info["left"], 0)
        codes[2] = BOUNDARY_CODES.get(info["right"], 0)
        flat["boundary"] = codes[flat["kind"]]
        if info.get("top_corner_on_wall"):
            # The last data point of the first row is the top corner, on the wall.
            first_row = flat["m"] == 0
            corner = np.flatnonzero(first_row)[np.argmax(flat["y"][first_row])]
            flat["boundary"][corner] = BOUNDARY_CODES["wall"]
        parts.append(flat)
        on_wall = flat["boundary"] == BOUNDARY_CODES["wall"]
        wall_parts.append({k: flat[k][on_wall] for k in ("x", "y", "p", "psi", "region")})
    nodes = {k: np.concatenate([p[k] for p in parts])
             for k in ("x", "y", "p", "psi", "region", "a", "b", "m", "boundary")}
    wall_nodes = {k: np.concatenate([w[k] for w in wall_parts]) for k in ("x", "y", "p", "psi", "region")}
    order = np.argsort(-wall_nodes["x"], kind="stable")
    wall_nodes = {k: v[order] for k, v in wall_nodes.items()}
    sigma_n, tau = wall_tractions(wall_nodes["p"], wall_nodes["psi"], geo.wall_outward_normal, law.phi)
    s_wall = np.hypot(wall_nodes["x"] - geo.x_top, wall_nodes["y"] - 0.5 * geo.top_width)
    wall = _cut_at_outlet(
        {"x": wall_nodes["x"], "y": wall_nodes["y"], "s": s_wall, "sigma_n": sigma_n, "tau": tau,
         "region": wall_nodes["region"]},
        x_out,
    )
    field = {
        "x": nodes["x"],
        "y": nodes["y"],
        "p": nodes["p"],
        "psi": np.mod(nodes["psi"], math.pi),
        "region": nodes["region"],
        "alpha_line": nodes["a"],
        "beta_line": nodes["b"],
        "generation": nodes["m"],
        "boundary": nodes["boundary"],
        "below_outlet": nodes["x"] < x_out,
    }
    summary = {
        "granflow_version": __version__,
        "status": 0,
        "message": f"solved the {problem.top}-top wedge hopper ({problem.state})",
        "inputs": problem.inputs(),
        "nodes": int(nodes["x"].size),
        "regions": len(solution["regions"]),
        "generations": [len(info["net"].rows) for info in solution["regions"]],
        "x_top": geo.x_top,
        "x_outlet": x_out,
        "wall_psi_deg": math.degrees(solution["wall_psi"]),
        "discontinuities": [],
        "wall_sigma_n_max": float(np.max(wall["sigma_n"])),
        "wall_sigma_n_mean": float(_mean_over_wall(wall)),
        "runtime_s": solution["runtime_s"],
    }
    if "radial" in solution:
        field_ref = solution["radial"]
        summary["radial_field"] = {
            "s_axis": field_ref.s_axis,
            "s_wall": field_ref.s_wall,
            "psi_wall_deg": math.degrees(field_ref.psi_wall),
            "wall_stress_ratio": field_ref.wall_stress_ratio,
            "arc_radius": solution["radius"],
        }
    return HopperResult(0, summary["message"], problem.inputs(), summary, field, wall)


def _cut_at_outlet(wall: dict, x_out: float) -> dict:
    """Keep the wall points above the outlet and end the table exactly at the outlet height.

    The last point is interpolated linearly between the last node above the outlet and the
    first one below it (second order, like the net).
    """
    x = wall["x"]
    above = x >= x_out
    out = {k: v[above] for k, v in wall.items()}
    below = np.flatnonzero(~above)
    if below.size and out["x"].size and out["x"][-1] > x_out:
        j = below[0]
        i = j - 1
        w = (x[i] - x_out) / (x[i] - x[j])
        for k, v in wall.items():
            if k == "region":
                out[k] = np.append(out[k], v[i])
            else:
                out[k] = np.append(out[k], (1 - w) * v[i] + w * v[j])
    return out


def _mean_over_wall(wall: dict) -> float:
    s, sigma = wall["s"], wall["sigma_n"]
    if s.size < 2 or s[-1] == s[0]:
        return float(np.mean(sigma))
    return float(np.trapezoid(sigma, s) / (s[-1] - s[0]))
