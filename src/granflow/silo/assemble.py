"""Assembly: from the regions' nets and lines to a :class:`~granflow.results.HopperResult` (the
kept nodes, the wall table cut at the outlet, the line arrays and the summary)."""

from __future__ import annotations

import math

import numpy as np

from .. import exact
from .._version import __version__
from ..errors import NumericalError, ParameterError
from ..physics import type_margin, wall_tractions
from ..problem import HopperProblem
from ..net.interpolate import TriangulatedField
from ..results import HopperResult
from .geometry import KEEP_TOL, _inside
from .solution import BOUNDARY_CODES, Solution, _boundary_codes  # noqa: F401 (BOUNDARY_CODES: granflow.hopper's)


def _assemble(problem: HopperProblem, solution: Solution) -> HopperResult:
    """The result of a solve: the kept nodes of every region, the wall table, the lines and the summary."""
    geo = problem.geometry
    law = solution.law
    x_out = geo.x_outlet
    tol = KEEP_TOL * geo.top_width
    line_arrays = [info.boundary.arrays() for info in solution.lines]
    with_velocity = solution.with_velocity
    node_keys = ("x", "y", "p", "psi", "region") + (("u", "v") if with_velocity else ())
    keeps = _keeps(solution, geo, [_line_graph(a) for a in line_arrays], tol)
    nodes, wall_parts, below_outlet = _fill_nodes(solution, keeps, node_keys, with_velocity, x_out)
    extra = _wall_vertex_rows(solution, geo.container, line_arrays, node_keys, with_velocity)
    if solution.wall_points is not None:  # wall values read off a net that covers the wall
        wall_parts.append(solution.wall_points)
    if extra["x"]:
        wall_parts.append({k: np.asarray(v, dtype=float if k != "region" else np.int64) for k, v in extra.items()})
    wall = _wall_table(geo, law, wall_parts, below_outlet, node_keys, with_velocity)
    field = _field(nodes, x_out, with_velocity)
    discontinuities = _discontinuities(solution, line_arrays, field, law, with_velocity)
    summary = _summary(problem, solution, nodes, wall, discontinuities)
    for name, values in field.items():
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise NumericalError(f"non-finite values in the field array {name!r}")
    summary["wall_teeth"] = _wall_teeth(problem, wall, solution.radial)
    result = HopperResult(0, summary["message"], problem.inputs(), summary, field, wall)
    result.solution = solution
    _add_section_integrals(result, summary, x_out, with_velocity)
    for info in solution.regions:  # the result does not carry the triangulations along
        info.net.stats.pop("triangulation", None)
    return result


def _keeps(solution, geo, graphs, tol):
    """Per region, the mask of its net's nodes that lie inside the hopper and above the region's
    downstream line."""
    keeps = []
    for region, info in enumerate(solution.regions, start=1):
        net = info.net
        keep = _inside(geo, net.x, net.y)
        if region <= len(graphs):
            keep &= _above(graphs[region - 1], net.x, net.y, tol)
        keeps.append(keep)
    return keeps


def _fill_nodes(solution, keeps, node_keys, with_velocity, x_out):
    """The node arrays of the kept nodes, filled in place (one copy of each field, whatever the
    number of regions), each region's wall nodes among them, and each region's first wall node
    below the outlet, kept or not (:func:`_first_wall_node_below`)."""
    total = int(sum(int(np.count_nonzero(k)) for k in keeps))
    dtypes = {"x": float, "y": float, "p": float, "psi": float, "region": np.int16, "a": np.int32,
              "b": np.int32, "m": np.int32, "boundary": np.int8}
    if with_velocity:
        dtypes.update({k: float for k in ("u", "v", "work_rate", "strain_rate")})
    nodes = {k: np.empty(total, dtype=d) for k, d in dtypes.items()}
    wall_parts = []
    below_outlet = []  # each region's first wall node below the outlet, kept or not
    start = 0
    for region, (info, keep) in enumerate(zip(solution.regions, keeps), start=1):
        flat = info.net.flat()
        boundary = _boundary_codes(info, flat)
        part = slice(start, start + int(np.count_nonzero(keep)))
        start = part.stop
        for k in ("x", "y", "p", "psi", "a", "b", "m"):
            nodes[k][part] = flat[k][keep]
        nodes["region"][part] = region
        nodes["boundary"][part] = boundary[keep]
        if with_velocity:
            for k in ("u", "v", "work_rate", "strain_rate"):
                nodes[k][part] = getattr(info.velocity, k)[keep]
        on_wall = nodes["boundary"][part] == BOUNDARY_CODES["wall"]
        wall_parts.append({k: nodes[k][part][on_wall] for k in node_keys})
        below_outlet.append(_first_wall_node_below(info, flat, boundary, x_out, region, node_keys))
    return nodes, wall_parts, below_outlet


def _wall_vertex_rows(solution, container, line_arrays, node_keys, with_velocity):
    """Where a line meets the wall, one row per side: the plus side (region above) and the
    vertex state of the region below.  The top corner carries the first region's vertex state;
    a silo's transition both sides' (the bin's, region 1, and the hopper's)."""
    extra = {k: [] for k in node_keys}
    for state in solution.wall_vertex_states:
        for k in ("x", "y", "p", "psi", "region"):
            extra[k].append(getattr(state, k))
        if with_velocity:
            region = solution.regions[state.region - 1]
            uv = region.velocity.vertex
            if uv is None:  # the plus side of the transition: the bin's velocity there
                uv = TriangulatedField(region.net, name=f"region {state.region}",
                                       values=(region.velocity.u, region.velocity.v))(state.x, state.y)
            extra["u"].append(uv[0])
            extra["v"].append(uv[1])
    for k_line, (info, arrays) in enumerate(zip(solution.lines, line_arrays), start=1):
        if info.boundary.end_on == "wall":
            extra["x"].append(arrays["x"][-1])
            extra["y"].append(arrays["y"][-1])
            extra["p"].append(arrays["p_plus"][-1])
            extra["psi"].append(float(solution.wall_psi_on(container.segment_index(arrays["x"][-1]))))
            extra["region"].append(k_line)
            if with_velocity:
                extra["u"].append(info.velocity.u_plus[-1])
                extra["v"].append(info.velocity.v_plus[-1])
    return extra


def _wall_table(geo, law, wall_parts, below_outlet, node_keys, with_velocity):
    """The wall table (``x, y, s, sigma_n, tau``, ``u_t``, ``region``) from the top corner down,
    ended at the outlet (:func:`_cut_at_outlet`)."""
    x_out = geo.x_outlet
    wall_nodes = {k: np.concatenate([w[k] for w in wall_parts]) for k in node_keys}
    # from the top corner down; at a shared point the upper region first
    order = np.lexsort((wall_nodes["region"], -wall_nodes["x"]))
    wall_nodes = {k: v[order] for k, v in wall_nodes.items()}
    if wall_nodes["x"].size and wall_nodes["x"].min() >= x_out:
        # The last region on the wall keeps no wall node below the outlet: its downstream line
        # reaches the outlet beside the wall and its first wall node below lies under that line
        # (cut off with the nodes beyond it).  That node is still its own net's (the net goes on
        # past the line), and the table ends at the outlet between it and the last one above.
        extra_node = below_outlet[int(wall_nodes["region"][-1]) - 1]
        if extra_node is not None:
            wall_nodes = {k: np.append(v, extra_node[k]) for k, v in wall_nodes.items()}
    container = geo.container
    angles = container.row_angles(wall_nodes["x"])
    sigma_n, tau = wall_tractions(wall_nodes["p"], wall_nodes["psi"], angles + 0.5 * math.pi, law.phi)
    s_wall = container.arc_length(wall_nodes["x"], wall_nodes["y"])
    wall_table = {"x": wall_nodes["x"], "y": wall_nodes["y"], "s": s_wall, "sigma_n": sigma_n, "tau": tau}
    if with_velocity:  # slip velocity, positive down the wall
        wall_table["u_t"] = -(wall_nodes["u"] * np.cos(angles) + wall_nodes["v"] * np.sin(angles))
    wall_table["region"] = wall_nodes["region"]
    return _cut_at_outlet(wall_table, x_out)


def _field(nodes, x_out, with_velocity):
    """The node arrays of ``field.npz`` (``psi`` reduced to ``[0, pi)`` in place)."""
    field = {
        "x": nodes["x"],
        "y": nodes["y"],
        "p": nodes["p"],
        "psi": np.mod(nodes["psi"], math.pi, out=nodes["psi"]),
        "region": nodes["region"],
        "alpha_line": nodes["a"],
        "beta_line": nodes["b"],
        "generation": nodes["m"],
        "boundary": nodes["boundary"],
        "below_outlet": nodes["x"] < x_out,
    }
    if with_velocity:
        field["u"], field["v"] = nodes["u"], nodes["v"]
        field["work_rate"] = nodes["work_rate"]
        field["strain_rate"] = nodes["strain_rate"]
    return field


def _discontinuities(solution, line_arrays, field, law, with_velocity):
    """The summary's entry of every line, with its arrays added to ``field`` (``disc{k}_...``)."""
    discontinuities = []
    for k, (info, arrays) in enumerate(zip(solution.lines, line_arrays), start=1):
        line = info.boundary
        for key in ("x", "y", "eta", "p_plus", "psi_plus", "p_minus", "psi_minus"):
            values = arrays[key]
            if key.startswith("psi"):
                values = np.mod(values, math.pi)
            field[f"disc{k}_{key}"] = values
        margins = _line_type_margins(arrays, law.phi, solution.regions[k - 1].orientation,
                                     solution.regions[k].orientation)
        velocity_items = {}
        if with_velocity:
            for key in ("u_plus", "v_plus", "u_minus", "v_minus"):
                field[f"disc{k}_{key}"] = np.asarray(getattr(info.velocity, key), dtype=float)
            velocity_items = _line_velocity_summary(arrays, info.velocity, law.phi)
        discontinuities.append({
            "k": k,
            "family": line.family,
            "start": [float(info.vertex[0]), float(info.vertex[1])],
            "end": [float(arrays["x"][-1]), float(arrays["y"][-1])],
            "start_on": info.start_on,
            "end_on": line.end_on or "outlet",
            "nodes": int(arrays["x"].size),
            "min_type_margin_deg": float(np.degrees(np.min(margins))),
            **velocity_items,
        })
        if info.seed_refinement > 1:  # the region below was marched on a finer seed (_refine_after)
            discontinuities[-1]["seed_refinement"] = info.seed_refinement
        if info.weak_jump is not None:  # a weak jump taken as the characteristic (_weak_vertex_region)
            discontinuities[-1]["weak_jump_deg"] = math.degrees(info.weak_jump)
    return discontinuities


def _summary(problem, solution, nodes, wall, discontinuities):
    """``summary.json`` but the wall teeth and the section integrals (added by :func:`_assemble`)."""
    geo = problem.geometry
    forces = _wall_forces(wall, geo.conical)
    summary = {
        "granflow_version": __version__,
        "status": 0,
        "message": f"solved the {problem.top}-top {geo.kind} {'silo' if geo.has_bin else 'hopper'} ({problem.state})",
        "inputs": problem.inputs(),
        "nodes": int(nodes["x"].size),
        "regions": len(solution.regions),
        "generations": [info.net.generations for info in solution.regions],
        "x_top": geo.x_material_top,
        "x_outlet": geo.x_outlet,
        "wall_psi_deg": math.degrees(solution.wall_psi),
        "discontinuities": discontinuities,
        "wall_sigma_n_max": float(np.max(wall["sigma_n"])),
        "wall_sigma_n_mean": float(_mean_over_wall(wall)),
        "wall_force_normal": forces[0],
        "wall_force_shear": forces[1],
        "runtime_s": solution.runtime_s,
        "compile_s": solution.compile_s,
        "bin": _bin_entry(problem, solution.transition),
        "transition": solution.transition,
    }
    if solution.radial is not None:
        field_ref = solution.radial
        summary["radial_field"] = {
            "s_axis": field_ref.s_axis,
            "s_wall": field_ref.s_wall,
            "psi_wall_deg": math.degrees(field_ref.psi_wall),
            "wall_stress_ratio": field_ref.wall_stress_ratio,
            "arc_radius": solution.radius,
        }
        if solution.arc_refinement > 1:  # the net folded and was marched from a finer arc
            summary["radial_field"]["arc_refinement"] = solution.arc_refinement
    return summary


def _bin_entry(problem, transition):
    """The summary's ``bin`` (``None`` without one): its height, Janssen's asymptotic wall normal
    stress (``rho g A / (U tan phi_w)``, exact by global balance where the field stops depending on
    depth: ``A/U = b`` for a plane bin, ``D/4`` for a cylinder) and the wall normal stress of the bin
    just above the transition."""
    geo = problem.geometry
    if not geo.has_bin:
        return None
    area_per_perimeter = 0.25 * geo.top_width if geo.conical else 0.5 * geo.top_width
    mu = math.tan(min(geo.phi_w_rad, problem.material.phi_rad))
    return {
        "height": geo.bin_height,
        "janssen_sigma_n": problem.material.unit_weight * area_per_perimeter / mu if mu > 0.0 else None,
        "wall_sigma_n_at_transition": transition["sigma_n_above"],
    }


def _add_section_integrals(result, summary, x_out, with_velocity):
    """The outlet's force, and in discharge its flux and the fraction of negative work rate."""
    from ..checks import section_force

    summary["outlet_force"] = section_force(result, x_out)
    if with_velocity:
        from ..checks import section_flux

        summary["discharge_rate"] = section_flux(result, x_out)
        summary["mass_flux_error"] = _mass_flux_error(summary, result.inputs)
        from ..checks import negative_work_fraction

        summary["negative_work_fraction"] = negative_work_fraction(result)
    else:
        summary["velocity"] = "not computed: in the filling state the material is at rest"


#: Above this relative error of the outlet's discharge against the inlet's flux a discharge run's
#: summary carries a warning (``warnings``): the 101 solved discharge cases of the wedge sample
#: (``benchmarks/domain_sample.py``, seeds 0-199) stay within 1.3 % at resolution 12 and 0.5 % at
#: 24 (medians 0.10 % and 0.05 %), a velocity field that loses mass in an unresolved layer
#: (docs/solvable_domain.md) by 4-22 %.
MASS_FLUX_TOLERANCE = 0.02


def _mass_flux_error(summary, inputs):
    """``discharge_rate / inlet flux - 1`` under a flat (or deep) top, where the inlet's flux is
    known exactly (uniform descent at ``inlet_velocity`` over the top: its width, or its circle
    in a cone); ``None`` on the radial top.  Beyond :data:`MASS_FLUX_TOLERANCE` it adds a line to
    ``summary["warnings"]``: the velocity field does not conserve mass (the stress field and the
    wall loads are not affected)."""
    if inputs.get("top") == "radial":
        return None
    half = 0.5 * inputs["top_width"]
    inlet = inputs["inlet_velocity"] * (math.pi * half * half if inputs.get("geometry") == "conical" else 2.0 * half)
    error = summary["discharge_rate"] / inlet - 1.0
    if abs(error) > MASS_FLUX_TOLERANCE:
        summary.setdefault("warnings", []).append(
            f"the velocity field does not conserve mass: the discharge through the outlet differs from the "
            f"inlet's flux by {100.0 * error:+.1f} % (more than {100.0 * MASS_FLUX_TOLERANCE:g} %): a finer "
            "--resolution reduces it where the field converges (a fully rough wall under a free surface needs "
            "48 or more); the stress field and the wall loads are not affected")
    return error


def _first_wall_node_below(info, flat, boundary, x_out, region, keys):
    """The highest wall node of a region's net below the outlet (a dict of ``keys``), or None."""
    below = np.flatnonzero((boundary == BOUNDARY_CODES["wall"]) & (flat["x"] < x_out))
    if below.size == 0:
        return None
    i = below[np.argmax(flat["x"][below])]
    values = {"x": flat["x"][i], "y": flat["y"][i], "p": flat["p"][i], "psi": flat["psi"][i], "region": region}
    values.update({k: getattr(info.velocity, k)[i] for k in ("u", "v") if k in keys})
    return values


def _line_graph(arrays):
    """``x`` of a line as a function of ``y`` (lines run from the axis to the wall or back)."""
    y, x = arrays["y"], arrays["x"]
    order = np.argsort(y, kind="stable")
    ys, xs = y[order], x[order]
    if np.any(np.diff(ys) <= 0.0):
        raise NumericalError("a discontinuity line is not a graph over y (it doubles back)",
                             point=(x[0], y[0]))
    return ys, xs


def _above(line_graph, x, y, tol):
    """True for points on the upstream (upper) side of a line, or beside its y-range."""
    ys, xs = line_graph
    x_line = np.interp(y, ys, xs)
    return (y > ys[-1]) | (y < ys[0]) | (x >= x_line - tol)


def _wall_teeth(problem: HopperProblem, wall: dict, field=None) -> list:
    """Per wall region: the wall stress against the Jenike radial field's (discharge only).

    For each stretch of wall in one region (a tooth of the saw-toothed wall pressure) the peak,
    trough and mean (over the wall length) of ``sigma_n`` divided by the radial field's
    ``rho g r sigma_n/(rho g r)`` at the same height.  Empty when no radial field exists (or for
    the filling state, where there is none).  ``field``: the problem's radial field if the
    solve already shot it (the radial top), so that it is not shot twice (0.1 s for a cone).
    """
    if not problem.passive or problem.material.unit_weight == 0.0:
        return []
    geo = problem.geometry
    try:
        if field is None:
            field = exact.radial_field(geo.theta_w_rad, problem.material.phi_rad, geo.phi_w_rad, geometry=geo.kind)
    except ParameterError:
        return []
    r = np.hypot(wall["x"], wall["y"])
    reference = problem.material.unit_weight * r * field.wall_stress_ratio
    teeth = []
    in_hopper = wall["x"] <= geo.x_top  # (a silo's bin has no radial field)
    for region in np.unique(wall["region"]):
        sel = np.flatnonzero((wall["region"] == region) & in_hopper)
        if sel.size < 2:
            continue
        ratio = wall["sigma_n"][sel] / reference[sel]
        s = wall["s"][sel]
        teeth.append({
            "region": int(region),
            "x_top": float(wall["x"][sel[0]]),
            "x_bottom": float(wall["x"][sel[-1]]),
            "peak_ratio": float(np.max(ratio)),
            "trough_ratio": float(np.min(ratio)),
            "mean_ratio": float(np.trapezoid(wall["sigma_n"][sel], s) / np.trapezoid(reference[sel], s)),
        })
    return teeth


def _line_velocity_summary(arrays, velocity, phi):
    """Velocity discontinuity of a line: tangential jump, slip power and mobilised friction.

    With ``n`` the line normal and ``t = (-sin eta, cos eta)``, the tangential jump is
    ``(U- - U+) . t``; the power dissipated by the slip per unit length is
    ``-sigma_nt (U_A - U_B) . t``, ``A`` the side ``n`` points away from (a frictional slip
    works against the traction: positive); the mobilised friction is ``|sigma_nt| / sigma_n``.
    """
    eta = arrays["eta"]
    tx, ty = -np.sin(eta), np.cos(eta)
    du = np.asarray(velocity.u_minus) - np.asarray(velocity.u_plus)
    dv = np.asarray(velocity.v_minus) - np.asarray(velocity.v_plus)
    jump = du * tx + dv * ty
    from ..physics import traction

    s_nn, s_nt = traction(arrays["p_plus"], arrays["psi_plus"], eta, phi)
    a_minus_b = -jump if velocity.normal_into_minus else jump  # (U_A - U_B) . t
    power = -s_nt * a_minus_b
    return {
        "velocity_jump_max": float(np.max(np.abs(jump))),
        "slip_power_min": float(np.min(power)),
        "mobilised_friction_max": float(np.max(np.abs(s_nt) / -s_nn)),
    }


def _line_type_margins(arrays, phi, plus_orientation, minus_orientation):
    zeta = arrays["eta"] + 0.5 * math.pi
    up = np.array([type_margin(z, p, phi, plus_orientation[0] == plus_orientation[1])
                   for z, p in zip(zeta, arrays["psi_plus"])])
    down = np.array([-type_margin(z, p, phi, minus_orientation[0] == minus_orientation[1])
                     for z, p in zip(zeta, arrays["psi_minus"])])
    return np.minimum(up, down)


def _wall_forces(wall: dict, conical: bool = False):
    """Normal and shear force on the wall (trapezoidal rule).

    Wedge: on one wall, N per metre out of plane, ``int sigma_n ds``.  Cone: over the whole
    conical wall, N, ``int sigma_n 2 pi y ds`` (the full circumference).
    """
    s = wall["s"]
    if conical:
        circle = 2.0 * math.pi * wall["y"]
        return float(np.trapezoid(wall["sigma_n"] * circle, s)), float(np.trapezoid(wall["tau"] * circle, s))
    return float(np.trapezoid(wall["sigma_n"], s)), float(np.trapezoid(wall["tau"], s))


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
