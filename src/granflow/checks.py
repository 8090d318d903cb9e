"""Invariants of a solved hopper, computed from its result: the checks users and tests rely on.

* :func:`traction_jumps` -- normal and shear traction on both sides of every line node;
* :func:`wall_friction_ratio` -- ``tau / sigma_n`` along the wall;
* :func:`section_force` -- the vertical force on a horizontal section (full width);
* :func:`vertical_balance` -- weight plus surcharge against wall reaction plus section force.

Forces are for the whole hopper: both halves of a wedge (N per metre out of plane) or the full
circumference of a cone (N).  The half-section integrals over ``0 <= y <= half width`` carry the
weight :func:`section_weight`, ``2`` for a wedge and ``2 pi y`` for a cone.
"""

from __future__ import annotations

import math

import numpy as np

from .physics import stress_from_p_psi, traction
from .problem import Container, HopperProblem

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def is_conical(result) -> bool:
    """True for a result of the axisymmetric (conical) hopper."""
    return result.inputs.get("geometry", "wedge") == "conical"


def section_weight(result, y):
    """Weight turning an integral over the half section ``0 <= y <= b`` into one over the whole hopper.

    ``2`` for a wedge (the two halves, per metre out of plane) and ``2 pi y`` for a cone (the
    circle of radius ``y``): ``F = int_0^b f(y) section_weight(y) dy``.
    """
    if is_conical(result):
        return 2.0 * math.pi * np.asarray(y, dtype=float)
    return 2.0


def container(result) -> Container:
    """The container of a result (its wall segments), rebuilt from its inputs."""
    return HopperProblem.from_inputs(**{k: v for k, v in result.inputs.items()}).geometry.container


def volume_between(result, x_low, x_high):
    """Volume of the container between the heights ``x_low < x_high`` (above the apex).

    Hopper, wedge: ``(x_high^2 - x_low^2) tan(theta_w)`` (m^3 per metre out of plane); cone:
    ``pi tan^2(theta_w) (x_high^3 - x_low^3) / 3`` (m^3).  A bin above the hopper (``x`` above
    ``x_top`` of the hopper) adds ``top_width (x_high - x)`` or ``pi top_width^2 / 4 (x_high - x)``.
    """
    tan_w = math.tan(math.radians(result.inputs["theta_w"]))
    x_joint = 0.5 * result.inputs["top_width"] / tan_w
    low, high = min(x_low, x_joint), min(x_high, x_joint)
    above = max(x_high, x_joint) - max(x_low, x_joint)
    if is_conical(result):
        return math.pi * tan_w ** 2 * (high ** 3 - low ** 3) / 3.0 + math.pi * x_joint ** 2 * tan_w ** 2 * above
    return (high ** 2 - low ** 2) * tan_w + 2.0 * x_joint * tan_w * above


def traction_jumps(result, k):
    """Largest traction mismatch on line ``k``, relative to the local pressure.

    Returns ``(normal, shear)``: ``max |sigma_nn+ - sigma_nn-| / p+`` and the same for the shear
    traction, on the line's own normal ``eta`` at each node.
    """
    f, phi = result.field, math.radians(result.inputs["phi"])
    eta = f[f"disc{k}_eta"]
    n_plus, t_plus = traction(f[f"disc{k}_p_plus"], f[f"disc{k}_psi_plus"], eta, phi)
    n_minus, t_minus = traction(f[f"disc{k}_p_minus"], f[f"disc{k}_psi_minus"], eta, phi)
    scale = np.maximum(np.abs(f[f"disc{k}_p_plus"]), 1e-300)
    return float(np.max(np.abs(n_plus - n_minus) / scale)), float(np.max(np.abs(t_plus - t_minus) / scale))


def wall_friction_ratio(result):
    """``tau / sigma_n`` at every row of ``wall.csv`` where ``sigma_n > 0``."""
    w = result.wall
    loaded = w["sigma_n"] > 0.0
    return w["tau"][loaded] / w["sigma_n"][loaded]


def _region_of(result, x, y):
    """Region number of points (1 + the number of lines they lie below).

    Each line runs from its vertex (the summary's ``start``): its first node in ``field.npz`` is
    the seed's end, about 1e-6 of the width from the vertex, and a point between the two (a
    section passing just below a vertex on the axis) lies below the line too.
    """
    region = np.ones(np.shape(x), dtype=int)
    starts = [d["start"] for d in result.summary.get("discontinuities", [])]
    k = 1
    while f"disc{k}_x" in result.field:
        lx, ly = result.field[f"disc{k}_x"], result.field[f"disc{k}_y"]
        if k <= len(starts):
            lx, ly = np.concatenate([[starts[k - 1][0]], lx]), np.concatenate([[starts[k - 1][1]], ly])
        order = np.argsort(ly)
        ys, xs = ly[order], lx[order]
        below = (y >= ys[0]) & (y <= ys[-1]) & (x < np.interp(y, ys, xs))
        region += below
        k += 1
    return region


def sample(result, x, y, what="stress"):
    """``(p, psi, region)`` at points ``(x, y)`` inside the hopper, from the region containing each.

    Piecewise-linear on each region's net (its triangles, built for the call); needs a
    result returned by ``solve_hopper``.  ``what="velocity"`` returns
    ``(u, v, region)`` instead.
    """
    from .net.interpolate import TriangulatedField

    if result.solution is None:
        raise ValueError("sampling needs a result returned by solve_hopper (not a loaded one)")
    x = np.atleast_1d(np.asarray(x, dtype=float))
    y = np.atleast_1d(np.asarray(y, dtype=float))
    regions = _region_of(result, x, y)
    p = np.empty_like(x)
    psi = np.empty_like(x)
    for reg in np.unique(regions):
        sel = regions == reg
        info = result.solution.regions[reg - 1]
        net = info.net
        values = (info.velocity.u, info.velocity.v) if what == "velocity" else None
        field = TriangulatedField(net, name=f"region {reg}", values=values)
        p[sel], psi[sel] = field.many(x[sel], y[sel])
        net.release()
    return p, psi, regions


def _section_points(result, x_cut, pieces):
    """Gauss points and weights across the section ``x = x_cut`` (half width), split where lines cross it."""
    y_wall = float(container(result).wall_y(x_cut))
    cuts = [0.0, y_wall]
    k = 1
    while f"disc{k}_x" in result.field:
        lx, ly = result.field[f"disc{k}_x"], result.field[f"disc{k}_y"]
        s = lx - x_cut
        for i in np.flatnonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0):
            w = s[i] / (s[i] - s[i + 1])
            cuts.append(float(ly[i] + w * (ly[i + 1] - ly[i])))
        k += 1
    cuts = np.unique(np.clip(cuts, 0.0, y_wall))
    ys, weights = [], []
    for a, b in zip(cuts[:-1], cuts[1:]):
        edges = np.linspace(a, b, pieces + 1)
        mids = 0.5 * (edges[:-1] + edges[1:])
        half = 0.5 * (edges[1:] - edges[:-1])
        ys.append((mids[:, None] + half[:, None] * _GAUSS_X[None, :]).ravel())
        weights.append((half[:, None] * _GAUSS_W[None, :]).ravel())
    return np.concatenate(ys), np.concatenate(weights)


def section_flux(result, x_cut, pieces=64):
    """Volume flux downward through the section ``x = x_cut``, full width, m^2/s (per metre).

    For a cone, through the full circle, m^3/s.
    """
    ys, weights = _section_points(result, x_cut, pieces)
    u, _, _ = sample(result, np.full_like(ys, x_cut), ys, what="velocity")
    return float(weights @ (-u * section_weight(result, ys)))


def section_force(result, x_cut, pieces=64):
    """Vertical compressive force on the horizontal section ``x = x_cut``, full width, N/m.

    ``-sigma_xx`` is read from the region containing each point (piecewise-linear on the
    region's net) and integrated by 4-point Gauss rules on ``pieces`` intervals between the
    points where lines cross the section, where it jumps.  For a cone, over the full circle
    (``int -sigma_xx 2 pi y dy``), N.
    """
    phi = math.radians(result.inputs["phi"])
    ys, weights = _section_points(result, x_cut, pieces)
    p, psi, _ = sample(result, np.full_like(ys, x_cut), ys)
    sxx, _, _ = stress_from_p_psi(p, psi, phi)
    # (x 2 is exact in floating point: the wedge's value is the same as 2 * (weights @ -sxx))
    return float(weights @ (-sxx * section_weight(result, ys)))


def _wall_angles(result):
    """The angle from the vertical of the wall at each row of the wall table (radians; at a silo's
    transition the first row is the bin's, the next the hopper's: the assembly's rule)."""
    return container(result).row_angles(result.wall["x"])


def wall_vertical_reaction(result, x_cut):
    """Upward force of both walls on the material above ``x = x_cut``, N/m (trapezoidal rule).

    For a cone, of the whole conical wall (``int (sigma_n sin theta_w + tau cos theta_w) 2 pi y ds``), N.
    """
    w = result.wall
    theta_w = _wall_angles(result)
    vertical = w["sigma_n"] * np.sin(theta_w) + w["tau"] * np.cos(theta_w)
    x = w["x"]
    above = x >= x_cut
    s, v, y = w["s"][above], vertical[above], w["y"][above]
    below = np.flatnonzero(~above)
    if below.size and s.size:
        j = below[0]
        i = j - 1
        t = (x[i] - x_cut) / (x[i] - x[j])
        s = np.append(s, w["s"][i] + t * (w["s"][j] - w["s"][i]))
        v = np.append(v, vertical[i] + t * (vertical[j] - vertical[i]))
        y = np.append(y, w["y"][i] + t * (w["y"][j] - w["y"][i]))
    return float(np.trapezoid(v * section_weight(result, y), s))


def vertical_balance(result, x_cut):
    """Relative residual of the vertical equilibrium of the material above ``x = x_cut`` (flat top).

    ``(W + Q - R_wall - F_cut) / (W + Q)``: weight ``W = rho g (x_top^2 - x_cut^2) tan(theta_w)``,
    surcharge ``Q = q0 * top_width``, wall reaction ``R_wall`` (both walls, normal and friction
    forces), and the force ``F_cut`` the material below exerts on the section.  For a cone
    ``W = rho g pi tan^2(theta_w) (x_top^3 - x_cut^3) / 3``, ``Q = q0 pi top_width^2 / 4`` and
    the forces are over the full circumference.
    """
    inp = result.inputs
    x_top = result.summary["x_top"]
    weight = inp["density"] * inp["g"] * volume_between(result, x_cut, x_top)
    if inp.get("top") == "deep":  # the deep field's vertical stress on the top of the bin
        load = section_force(result, x_top)
    elif is_conical(result):
        load = inp["surcharge"] * math.pi * 0.25 * inp["top_width"] ** 2
    else:
        load = inp["surcharge"] * inp["top_width"]
    reaction = wall_vertical_reaction(result, x_cut)
    cut = section_force(result, x_cut)
    return (weight + load - reaction - cut) / (weight + load)


def slab_balance(result, x_low, x_high):
    """Relative residual of the vertical equilibrium of the material between two sections.

    ``(F(x_low) + R - W - F(x_high)) / (W + F(x_high))``: the section force below
    (:func:`section_force`, pushing up) and the wall reaction ``R`` between the sections
    carry the weight ``W`` of the slab and the section force above.  Needs no top boundary,
    so it also checks a radial-top run.
    """
    inp = result.inputs
    weight = inp["density"] * inp["g"] * volume_between(result, x_low, x_high)
    reaction = wall_vertical_reaction(result, x_low) - wall_vertical_reaction(result, x_high)
    below, above = section_force(result, x_low), section_force(result, x_high)
    return (below + reaction - weight - above) / (weight + above)


def grid(result, rows):
    """A regular grid of points inside the half hopper above the outlet: ``(x, y, spacing)``.

    ``rows`` points over the height, the same spacing across; cell centres, so every point lies
    strictly inside and each stands for the same area.
    """
    x_top, x_out = result.summary["x_top"], result.summary["x_outlet"]
    walls = container(result)
    step = (x_top - x_out) / rows
    pts = [(x, y) for x in np.arange(x_out + 0.5 * step, x_top, step)
           for y in np.arange(0.5 * step, float(walls.wall_y(x)), step)]
    x, y = np.array(pts).T
    return x, y, step


def negative_work_fraction(result, rows=60, rigid=1e-6):
    """Fraction of the deforming area of the half hopper (volume of a cone) where ``sigma : D < 0``.

    The field is sampled on a regular grid (``rows`` across the height) inside the hopper above
    the outlet; points where the deformation rate ``|D|`` is below ``rigid`` times its largest
    value are rigid (translating) and are left out of the deforming area.  In a cone each point
    stands for the ring it sweeps, weighted by ``2 pi y`` (:func:`section_weight`).
    """
    x, y, _ = grid(result, rows)
    work, rate = sample_nodes(result, x, y, ("work_rate", "strain_rate"))
    weights = y if is_conical(result) else None
    return fraction_negative(work, rate, rigid, weights)


def fraction_negative(work, rate, rigid=1e-6, weights=None):
    """Share of the samples (equal weights, or ``weights``) with negative ``work`` among those with ``rate`` above ``rigid * max``."""
    deforming = rate > rigid * float(np.max(rate))
    if not np.any(deforming):
        return 0.0
    if weights is None:
        return float(np.mean(work[deforming] < 0.0))
    w = np.asarray(weights, dtype=float)[deforming]
    return float(np.sum(w[work[deforming] < 0.0]) / np.sum(w))


def sample_nodes(result, x, y, names):
    """Two node fields (``names``, fields of each region's :class:`~granflow.silo.solution.RegionVelocity`) at points ``(x, y)``."""
    from .net.interpolate import TriangulatedField

    regions = _region_of(result, x, y)
    out = (np.empty_like(x), np.empty_like(x))
    for reg in np.unique(regions):
        sel = regions == reg
        info = result.solution.regions[reg - 1]
        values = (getattr(info.velocity, names[0]), getattr(info.velocity, names[1]))
        field = TriangulatedField(info.net, name=f"region {reg}", values=values)
        a, b = field.many(x[sel], y[sel])
        out[0][sel], out[1][sel] = a, b
        info.net.release()
    return out
