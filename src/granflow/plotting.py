"""Figures of a hopper result (the reference paper's figures 4 to 7).

Each ``plot_*`` function takes a :class:`~granflow.results.HopperResult` and an optional
matplotlib ``Axes`` and returns the ``Axes``; :func:`save_figures` writes the PNG files of a
results folder.  Coordinates are drawn as a user sees the hopper: ``y`` (horizontal) across,
``x`` (vertical) up.  A result read back with :func:`granflow.load` can be drawn too: the
fields are read on the cells of ``field.vtu`` (:class:`granflow.export.CellInterpolator`),
for solved and loaded results alike.

* :func:`plot_mesh` -- the characteristic net with the discontinuities thick (figure 4);
* :func:`plot_stress` -- principal stress crosses (figure 5);
* :func:`plot_velocity` -- velocity vectors (figure 6);
* :func:`plot_wall_pressure` -- ``sigma_n`` against height with the Jenike radial field, the
  EN 1991-4 discharge pressure and slice equilibrium (figure 7's quantity);
* :func:`plot_sweep_wall_pressure` -- the wall pressures of a sweep's cases;
* :func:`plot_massflow_chart`, :func:`write_massflow_chart` -- the mass-flow chart of conical
  hoppers (:mod:`granflow.design.massflow`).
"""

from __future__ import annotations

import math

import numpy as np

#: The figures of a results folder and the functions that draw them (velocity: discharge only).
FIGURES = ("mesh.png", "stress.png", "velocity.png", "wall_pressure.png")
#: Resolution of the PNG files.
DPI = 100


def _axes(ax, figsize=(6.0, 8.0)):
    if ax is not None:
        return ax
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return ax


def _field_size(result, size):
    """The figure size of a field plot: wider for a silo, whose legend stands beside it."""
    if result.inputs.get("bin_height", 0.0) > 0.0:
        return (size[0] + 2.5, size[1])
    return size


def _outline(ax, result):
    from .checks import container

    walls = container(result)
    corners = [walls.top_corner] + [segment.bottom for segment in walls.segments]
    xs = [c[0] for c in corners]
    ys = [c[1] for c in corners]
    ax.plot([-y for y in ys], xs, color="0.2", lw=1.5)
    ax.plot(ys, xs, color="0.2", lw=1.5, label="wall")
    ax.plot([-ys[-1], ys[-1]], [xs[-1], xs[-1]], color="0.2", lw=0.8, ls=":", label="outlet")
    ax.axvline(0.0, color="0.6", lw=0.6, ls="--", label="axis of symmetry")


def _finish(ax, result, what, half=True, legend="lower right"):
    """Outline, equal aspect, limits (the right half only if ``half``), labels, title, legend."""
    _outline(ax, result)
    ax.set_aspect("equal")
    ax.autoscale_view()
    width = result.inputs["top_width"]
    x_out, x_top = result.summary["x_outlet"], result.summary["x_top"]
    ax.set_xlim(-0.05 * width if half else -0.55 * width, 0.55 * width)
    ax.set_ylim(x_out - 0.04 * (x_top - x_out), x_top + 0.03 * (x_top - x_out))
    ax.set_xlabel("y, horizontal distance from the axis (m)")
    ax.set_ylabel("x, height above the apex (m)")
    ax.set_title(_title(result, what), fontsize=10)
    if result.inputs.get("bin_height", 0.0) > 0.0:  # a tall silo: the legend beside it, not over the hopper
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, framealpha=0.9)
    else:
        ax.legend(loc=legend, fontsize=7, framealpha=0.9)
    return ax


def _title(result, what):
    inp = result.inputs
    surcharge = f"surcharge {inp['surcharge']:g} Pa" if inp.get("surcharge") else "free surface"
    shape = ", conical" if inp.get("geometry") == "conical" else ""
    return (f"{what}\ntheta_w = {inp['theta_w']:g}, phi = {inp['phi']:g}, phi_w = {inp['phi_w']:g} deg, "
            f"{inp['state']}, {inp.get('top', 'flat')} top, {surcharge}{shape}")


def _line_count(result):
    k = 0
    while f"disc{k + 1}_x" in result.field:
        k += 1
    return k


def _draw_lines(ax, result, mirror=False, lw=1.6, label="stress discontinuity"):
    for k in range(1, _line_count(result) + 1):
        y, x = result.field[f"disc{k}_y"], result.field[f"disc{k}_x"]
        ax.plot(y, x, color="k", lw=lw, label=label if k == 1 else None, zorder=4)
        if mirror:
            ax.plot(-y, x, color="k", lw=lw, zorder=4)


def _kept(index, count, max_lines):
    """Every ``step``-th line of ``count`` (``max_lines`` at most), always the first and the last."""
    step = max(1, math.ceil(count / max_lines))
    return (index % step == 0) | (index == count - 1)


def _net_pairs(result, max_lines=None):
    """Per family, the node numbers ``(start, end)`` of each segment of the net, in order along
    each line (an alpha line ``a`` runs to growing ``b``, a beta line ``b`` to falling ``a``)."""
    from .export import region_indices

    f = result.field
    out = {"alpha": [], "beta": []}
    for region, index in region_indices(f).items():
        sel = index.nodes  # sorted by (a, b)
        a, b = f["alpha_line"][sel].astype(np.int64), f["beta_line"][sel].astype(np.int64)
        for family, own, other, nb in (("alpha", a, b, index.find(a, b + 1)), ("beta", b, a, index.find(a - 1, b))):
            ok = nb >= 0
            if max_lines is not None:
                lo, hi = int(own.min()), int(own.max())
                ok &= _kept(own - lo, hi - lo + 1, max_lines)
            order = np.lexsort((-other[ok], own[ok])) if family == "beta" else slice(None)
            out[family].append((sel[ok][order], nb[ok][order]))
    return {k: (np.concatenate([s for s, _ in v]), np.concatenate([e for _, e in v])) if v else
            (np.empty(0, np.int64), np.empty(0, np.int64)) for k, v in out.items()}


def net_segments(result, max_lines=None):
    """Segments of the characteristic net: ``{"alpha": (n, 2, 2), "beta": (m, 2, 2)}`` in ``(y, x)``.

    An alpha line keeps its index ``a`` (``b`` grows along it), a beta line its ``b``.  With
    ``max_lines`` only about that many lines of each family and region are kept (evenly in
    index; the net's own grading, dense next to each vertex, stays visible).
    """
    f = result.field
    out = {}
    for family, (start, end) in _net_pairs(result, max_lines).items():
        out[family] = np.stack([np.column_stack([f["y"][start], f["x"][start]]),
                                np.column_stack([f["y"][end], f["x"][end]])], axis=1)
    return out


def net_polylines(result, max_lines=None):
    """The segments of :func:`net_segments` joined into polylines: ``{family: (k, 2)}`` in
    ``(y, x)``, one row per vertex, consecutive segments of a line sharing their vertex and a
    row of NaN between two polylines (matplotlib draws one such array as one ``Line2D``, far
    faster than tens of thousands of separate segments)."""
    f = result.field
    out = {}
    for family, (start, end) in _net_pairs(result, max_lines).items():
        # a segment continues the polyline if it starts where the previous one ended
        new = np.ones(len(start), dtype=bool)
        new[1:] = start[1:] != end[:-1]
        rows = np.column_stack([np.full(len(start), -1), start, end])  # -1: the NaN row
        take = np.column_stack([new, new, np.ones(len(start), dtype=bool)])
        take[:1, 0] = False  # no NaN before the first polyline
        nodes = rows[take]
        yx = np.column_stack([f["y"][np.maximum(nodes, 0)], f["x"][np.maximum(nodes, 0)]])
        yx[nodes < 0] = np.nan
        out[family] = yx
    return out


def plot_mesh(result, ax=None, mirror=True, max_lines=36):
    """The characteristic net of every region with the discontinuities drawn thick (figure 4).

    Mirrored to the full hopper if ``mirror`` (the mirror image of an alpha line is a beta
    line, drawn in the beta colour); at most about ``max_lines`` lines of each family per
    region (``None``: all).  Each colour is one ``Line2D`` of NaN-separated polylines
    (:func:`net_polylines`).
    """
    ax = _axes(ax, figsize=_field_size(result, (7.0, 8.0) if mirror else (6.0, 8.0)))
    colours = {"alpha": "tab:blue", "beta": "tab:orange"}
    lines = net_polylines(result, max_lines)
    for family, other in (("alpha", "beta"), ("beta", "alpha")):
        parts = [lines[family]]
        if mirror:
            image = lines[other] * np.array([-1.0, 1.0])
            parts += [np.full((1, 2), np.nan), image]
        yx = np.concatenate(parts)
        ax.plot(yx[:, 0], yx[:, 1], color=colours[family], lw=0.4)
    ax.plot([], [], color=colours["alpha"], lw=1, label="alpha characteristics")
    ax.plot([], [], color=colours["beta"], lw=1, label="beta characteristics")
    _draw_lines(ax, result, mirror=mirror, lw=2.4)
    return _finish(ax, result, "Characteristic mesh (thick: stress discontinuities)", half=not mirror)


def _sample(result, x, y, names, cells=None):
    """Node fields ``names`` at points ``(x, y)``, on the cells of ``field.vtu``.

    :class:`granflow.export.CellInterpolator` (``cells``, built if ``None``): the same for a
    solved and a loaded result, and much faster than reading the solver's nets point by point.
    """
    from .export import CellInterpolator

    return (cells or CellInterpolator(result)).sample(x, y, names)


def plot_stress(result, ax=None, rows=26, cells=None):
    """Principal stress crosses on a regular grid (figure 5).

    At each point of a regular grid (``rows`` over the height) two perpendicular bars along
    the principal directions, each as long as its principal stress (compression): the major
    ``p (1 + sin(phi))`` in red, the minor ``p (1 - sin(phi))`` in blue.  The largest major
    stress spans 0.9 grid spacings; a reference cross in the legend gives the scale.
    ``cells``: a :class:`granflow.export.CellInterpolator` of ``result`` to reuse.
    """
    from matplotlib.collections import LineCollection

    from .checks import grid

    ax = _axes(ax, figsize=_field_size(result, (6.0, 8.0)))
    x, y, step = grid(result, rows)
    p, psi = _sample(result, x, y, ("p", "psi"), cells)
    ok = np.isfinite(p) & np.isfinite(psi)
    x, y, p, psi = x[ok], y[ok], p[ok], psi[ok]
    sin_phi = math.sin(math.radians(result.inputs["phi"]))
    major = p * (1.0 + sin_phi)  # compressive, normal to the least compressive direction psi
    minor = p * (1.0 - sin_phi)  # compressive, along psi
    largest = max(float(np.max(major)), 1e-300) if major.size else 1.0
    scale = 0.45 * step / largest  # half-arm per Pa
    for length, angle, colour, lw, label in ((major, psi + 0.5 * math.pi, "tab:red", 1.1, "major"),
                                             (minor, psi, "tab:blue", 0.9, "minor")):
        dx, dy = np.cos(angle) * length * scale, np.sin(angle) * length * scale
        segs = np.stack([np.column_stack([y - dy, x - dx]), np.column_stack([y + dy, x + dx])], axis=1)
        ax.add_collection(LineCollection(segs, colors=colour, linewidths=lw))
        ax.plot([], [], color=colour, lw=2, label=f"{label} principal stress (compression)")
    ax.plot([], [], color="none", label=f"bar length {0.9 * step:.3g} m = {largest / 1e3:.3g} kPa")
    _draw_lines(ax, result)
    return _finish(ax, result, "Principal stresses (bar length proportional to stress)")


def plot_velocity(result, ax=None, rows=26, cells=None):
    """Velocity vectors on a regular grid, with the discontinuity lines (figure 6).

    The flow accelerates about tenfold toward the outlet, so the arrows show the direction and
    all have one length; the colour (logarithmic scale) gives the speed.  ``cells``: a
    :class:`granflow.export.CellInterpolator` of ``result`` to reuse.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.ticker import LogFormatter

    from .checks import grid

    ax = _axes(ax, figsize=_field_size(result, (6.0, 8.0)))
    inp = result.inputs
    x, y, step = grid(result, rows)
    u, v = _sample(result, x, y, ("u", "v"), cells)
    ok = np.isfinite(u) & np.isfinite(v)
    x, y, u, v = x[ok], y[ok], u[ok], v[ok]
    speed = np.hypot(u, v)
    unit = np.maximum(speed, 1e-300)
    low, high = float(np.min(speed)), float(np.max(speed))
    norm = LogNorm(vmin=low, vmax=high if high > low * (1 + 1e-9) else low * 1.01)
    q = ax.quiver(y, x, v / unit, u / unit, speed, cmap="viridis", norm=norm, angles="xy", scale_units="xy",
                  scale=1.0 / (0.8 * step), width=0.004, pivot="middle", zorder=3)
    bar = ax.figure.colorbar(q, ax=ax, label="speed (m/s)", shrink=0.6)
    class Plain(LogFormatter):  # the ticks a log axis labels, as 0.2 rather than mathtext's 2 x 10^-1 (slow)
        def __call__(self, x, pos=None):
            return f"{x:.3g}" if super().__call__(x, pos) else ""

    bar.ax.yaxis.set_major_formatter(Plain())
    bar.ax.yaxis.set_minor_formatter(Plain(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    _draw_lines(ax, result, label="stress and velocity discontinuities")
    return _finish(ax, result, f"Velocity direction, coloured by speed (inlet {inp['inlet_velocity']:g} m/s down)")


def radial_wall_pressure(result, x):
    """The Jenike radial-field wall pressure at heights ``x`` (Pa), or ``None`` if no field exists.

    ``sigma_n = rho g r (sigma_n / (rho g r))_wall`` at the wall distance ``r = x / cos(theta_w)``
    from the apex (:func:`granflow.exact.radial_field`; discharge only).
    """
    from . import exact
    from .errors import GranflowError

    inp = result.inputs
    try:
        field = exact.radial_field(math.radians(inp["theta_w"]), math.radians(inp["phi"]), math.radians(inp["phi_w"]),
                                   geometry=inp.get("geometry", "wedge"))
    except GranflowError:
        return None
    r = np.asarray(x) / math.cos(math.radians(inp["theta_w"]))
    return inp["density"] * inp["g"] * r * field.wall_stress_ratio


def design_wall_pressures(result, x):
    """EN 1991-4 discharge pressure and slice equilibrium at heights ``x`` (Pa), or ``{}``.

    ``{"en1991": p_n, "slice": p_n}``: both ``p_n = F_e p_v`` with the EN 1991-4 ratio and the
    top's surcharge as ``p_vft``; ``en1991`` with the code's exponent ``n``, ``slice`` with the
    exponent ``m`` that slice equilibrium gives (``n + 1`` for a wedge, ``n`` for a cone,
    :mod:`granflow.design`; the shape follows ``inputs["geometry"]``).
    Discharge state and flat top only (the radial top carries no surcharge that ``p_vft``
    could stand for), and only where the code's ratio is defined (``phi_w < phi``).
    """
    from . import design
    from .errors import GranflowError

    inp = result.inputs
    if (inp["state"] not in ("discharge", "passive") or inp.get("top", "flat") != "flat"
            or inp.get("bin_height", 0.0) > 0.0):
        return {}
    shape = "cone" if inp.get("geometry") == "conical" else "wedge"
    try:
        F = design.en1991_discharge_ratio(inp["theta_w"], inp["phi"], inp["phi_w"])
        n = design.en1991_exponent(inp["theta_w"], inp["phi"], inp["phi_w"], shape=shape)
    except GranflowError:
        return {}
    h, gamma, q0 = result.summary["x_top"], inp["density"] * inp["g"], inp["surcharge"]
    m = design.slice_exponent(inp["theta_w"], inp["phi_w"], F, shape=shape)
    return {"en1991": F * design.slice_vertical_pressure(x, h, n, gamma, q0),
            "slice": F * design.slice_vertical_pressure(x, h, m, gamma, q0), "F": F, "n": n, "m": m}


def plot_wall_pressure(result, ax=None, label=None, colour="k", references=True):
    """Normal wall stress ``sigma_n`` against height, with reference pressures (figure 7).

    The method of characteristics' ``sigma_n`` (``wall.csv``), and, if ``references``, in the
    discharge state: the Jenike radial stress field, the EN 1991-4 hopper discharge pressure
    ``F_e p_v`` and slice equilibrium with the same ``F_e`` (:func:`design_wall_pressures`).
    ``label`` and ``colour`` name and colour the granflow curve (to overlay several runs on one
    ``Axes``).
    """
    ax = _axes(ax, figsize=(6.5, 6.0))
    w = result.wall
    ax.plot(w["sigma_n"] / 1e3, w["x"], color=colour, lw=1.6,
            label=label or "granflow, method of characteristics")
    if references and result.inputs["state"] in ("discharge", "passive"):
        from .checks import container

        x_top = container(result).segments[-1].top[0]  # the hopper's top (a silo's transition)
        x = np.linspace(float(w["x"].min()), x_top, 200)
        radial = radial_wall_pressure(result, x)
        if radial is not None:
            ax.plot(radial / 1e3, x, color="tab:blue", ls="--", lw=1.2, label="Jenike radial stress field")
        design = design_wall_pressures(result, x)
        if design:
            ax.plot(design["en1991"] / 1e3, x, color="tab:red", ls="-.", lw=1.2,
                    label=f"EN 1991-4 discharge, F_e p_v (F_e = {design['F']:.3g}, n = {design['n']:.3g})")
            ax.plot(design["slice"] / 1e3, x, color="tab:green", ls=":", lw=1.4,
                    label=f"slice equilibrium, F_e p_v, exponent {design['m']:.3g}")
    if references and result.inputs.get("bin_height", 0.0) > 0.0:
        _silo_references(ax, result)
    ax.set_xlabel("normal wall stress sigma_n (kPa, compression positive)")
    ax.set_ylabel("x, height above the apex (m)")
    ax.set_xlim(left=0.0)
    ax.grid(alpha=0.3)
    ax.set_title(_title(result, "Wall pressure"), fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    return ax


def silo_wall_pressures(result):
    """The design curves along a silo's wall, or ``{}`` without a bin: EN 1991-4's discharge
    pressure over the whole wall (:func:`granflow.design.en1991_silo_wall_pressure`, as ``(x,
    p_n)``), and Janssen's wall stress in the bin with the yielding wall's ratio of the bin's state
    (:func:`granflow.design.janssen_wall_stress`, the like-for-like curve).  EN's curve needs
    ``phi_w < phi`` (its discharge ratio); Janssen's ``phi_w > 0``."""
    from . import design
    from .errors import GranflowError

    inp = result.inputs
    if inp.get("bin_height", 0.0) <= 0.0:
        return {}
    shape = "cone" if inp.get("geometry") == "conical" else "wedge"
    half = 0.5 * inp["top_width"]
    gamma = inp["density"] * inp["g"]
    common = {"phi": inp["phi"], "phi_w": inp["phi_w"], "unit_weight": gamma, "surcharge": inp["surcharge"],
              "shape": shape}
    curves = {}
    try:
        en = design.en1991_silo_wall_pressure(bin_height=inp["bin_height"], half_width=half, theta_w=inp["theta_w"],
                                              x_bottom=0.5 * inp["outlet_width"] / math.tan(math.radians(
                                                  inp["theta_w"])), **common)
        curves["en1991"] = (en.x, en.p_n, en.transition_ratio)
    except GranflowError:
        pass
    state = "active" if inp["state"] in ("filling", "active") or inp.get("bin_state") == "active" else "passive"
    try:
        z = np.linspace(0.0, inp["bin_height"], 200)
        janssen = design.janssen_wall_stress(z, half_width=half, state=state, **common)
        curves["janssen"] = (result.summary["x_top"] - z, janssen.p_n, janssen.K)
    except GranflowError:
        pass
    return curves


def _silo_references(ax, result):
    curves = silo_wall_pressures(result)
    if "en1991" in curves:
        x, p_n, ratio = curves["en1991"]
        ax.plot(p_n / 1e3, x, color="tab:red", ls="-.", lw=1.2,
                label=f"EN 1991-4 discharge, bin and hopper (transition ratio {ratio:.3g})")
    if "janssen" in curves:
        x, p_n, k = curves["janssen"]
        ax.plot(p_n / 1e3, x, color="tab:purple", ls="--", lw=1.2,
                label=f"Janssen, yielding-wall K = {k:.3g}")
    from .checks import container

    ax.axhline(container(result).joints[0][0], color="0.6", lw=0.6, ls=":", label="transition")


def plot_switch_wall_pressure(stop, ax=None):
    """The wall pressure of a silo stopped at its transition (:class:`granflow.errors.BinStop`):
    the bin's ``sigma_n`` down to the transition beside Janssen's and EN 1991-4's curves.  At the
    switch (an active bin over the passive hopper, :class:`~granflow.errors.TransitionSwitchError`)
    also, just below the transition, the plain vertex's value with the band of the admissible
    line-side states (``transition["sigma_n_below_range"]``).  The hopper's field below is not
    built, so no curve of granflow's goes on below the transition."""
    from types import SimpleNamespace

    ax = _axes(ax, figsize=(6.5, 6.0))
    wall, t = stop.bin_wall, stop.transition
    view = SimpleNamespace(inputs=stop.inputs, summary={"x_top": float(wall["x"][0])})
    state = "active" if t["structure"] == "switch" or stop.inputs["state"] in ("filling", "active") else "passive"
    ax.plot(wall["sigma_n"] / 1e3, wall["x"], color="k", lw=1.6, label=f"granflow, the {state} bin")
    _silo_references(ax, view)
    if "sigma_n_below_range" in t:
        low, high = t["sigma_n_below_range"]
        depth = 0.04 * (float(wall["x"][0]) - 0.5 * stop.inputs["outlet_width"]
                        / math.tan(math.radians(stop.inputs["theta_w"])))
        ax.fill_betweenx([t["x"] - depth, t["x"]], low / 1e3, high / 1e3, color="tab:orange", alpha=0.35, lw=0,
                         label=f"just below the transition: admissible {low / 1e3:.3g} to {high / 1e3:.3g} kPa")
        ax.plot([t["sigma_n_below"] / 1e3], [t["x"] - 0.5 * depth], marker="v", color="tab:orange", ls="none",
                label=f"plain vertex {t['sigma_n_below'] / 1e3:.3g} kPa (ratio {t['ratio']:.3g}); hopper not built")
        what = "Wall pressure at the switch (active bin, passive hopper)"
    else:
        what = "Wall pressure of the passive bin (the hopper below not built)"
    ax.set_xlabel("normal wall stress sigma_n (kPa, compression positive)")
    ax.set_ylabel("x, height above the apex (m)")
    ax.set_xlim(left=0.0)
    ax.grid(alpha=0.3)
    ax.set_title(_title(view, what), fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    return ax


DRAW = {"mesh.png": plot_mesh, "stress.png": plot_stress, "velocity.png": plot_velocity,
        "wall_pressure.png": plot_wall_pressure}


def plot_sweep_wall_pressure(curves, fixed=None, failed=0, ax=None):
    """Wall pressure against height for every case of a sweep (``sweep_wall_pressure.png``).

    Parameters
    ----------
    curves : list of (str, dict)
        Per solved case its label and its wall table (``wall.csv`` columns ``x``, ``sigma_n``).
    fixed : dict, optional
        Inputs common to all cases, shown in the title (angles in degrees).
    failed : int
        Number of cases without a curve (failed), stated in the title.
    """
    ax = _axes(ax, figsize=(7.0, 6.5))
    for label, wall in curves:
        ax.plot(np.asarray(wall["sigma_n"]) / 1e3, wall["x"], lw=1.2, label=label)
    ax.set_xlabel("normal wall stress sigma_n (kPa, compression positive)")
    ax.set_ylabel("x, height above the apex (m)")
    ax.set_xlim(left=0.0)
    ax.grid(alpha=0.3)
    units = {"theta_w": " deg", "phi": " deg", "phi_w": " deg"}
    common = ", ".join(f"{k} = {v:g}{units.get(k, '')}" if isinstance(v, float) else f"{k} = {v}"
                       for k, v in (fixed or {}).items())
    title = f"Wall pressure of {len(curves)} case(s)"
    if failed:
        title += f" ({failed} failed, not shown)"
    ax.set_title(title + (f"\n{common}" if common else ""))
    if curves:
        ax.legend(fontsize=7, ncol=1 if len(curves) <= 12 else 2, loc="best")
    return ax




def figure_names(result):
    """The figures a results folder holds for ``result`` (no velocity in the filling state)."""
    return [name for name in FIGURES if name != "velocity.png" or "u" in result.field]


def figure_size(result, name):
    """The size in inches of the figure ``name`` of a results folder (the size its ``plot_*``
    function gives a figure of its own)."""
    if name == "wall_pressure.png":
        return (6.5, 6.0)
    return _field_size(result, (7.0, 8.0) if name == "mesh.png" else (6.0, 8.0))


def _margins(result, name, size):
    """Fixed margins (figure fractions) of a results folder's figure: room for the axis labels,
    the two-line title and, for a silo, the legend beside the hopper (:func:`_finish`)."""
    width, height = size
    right = 1.0 - (0.75 if name == "velocity.png" else 0.15) / width  # (the colour bar's labels)
    if name != "wall_pressure.png" and result.inputs.get("bin_height", 0.0) > 0.0:
        right = 1.0 - 1.8 / width  # the legend stands beside the axes
    return {"left": 0.75 / width, "right": right, "bottom": 0.55 / height, "top": 1.0 - 0.55 / height}


def save_figures(result, folder, dpi=DPI, mesh=None, names=None):
    """Write the figures of :func:`figure_names` (or those of them in ``names``) into ``folder``;
    returns their names.

    ``mesh``: the :func:`granflow.export.net_mesh` of ``result`` if already built.  Each figure
    is drawn once, on matplotlib's Agg canvas with fixed margins (:func:`_margins`; pyplot and
    its constrained layout, which draws every text once more to measure it, are not used) and
    written as a PNG at zlib level 1 (a few per cent larger than matplotlib's default level 6,
    about 0.02 s less per figure).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .export import CellInterpolator

    names = [name for name in figure_names(result) if names is None or name in names]
    # one for the stress and the velocity figures
    cells = CellInterpolator(result, mesh=mesh) if {"stress.png", "velocity.png"} & set(names) else None
    for name in names:
        size = figure_size(result, name)
        figure = Figure(figsize=size)
        FigureCanvasAgg(figure)
        figure.subplots_adjust(**_margins(result, name, size))
        ax = figure.add_subplot()
        if name in ("stress.png", "velocity.png"):
            DRAW[name](result, ax=ax, cells=cells)
        else:
            DRAW[name](result, ax=ax)
        figure.suptitle(ax.get_title(), fontsize=10)  # over the figure: the axes may be narrower than the title
        ax.set_title("")
        figure.savefig(f"{folder}/{name}", dpi=dpi, pil_kwargs={"compress_level": 1})
    return names


# ---------------------------------------------------------------------------------------------
# The mass-flow chart of conical hoppers
# ---------------------------------------------------------------------------------------------


def plot_massflow_chart(phis=None, ax=None, step=None):
    """Draw the mass-flow boundaries ``theta_c(phi_w)`` of conical hoppers for each ``phi``, like
    Jenike's design charts (:func:`granflow.design.massflow.boundary_curve`; ``phis`` and
    ``step`` default to its ``CHART_PHIS`` and ``CHART_STEP``)."""
    ax = _axes(ax, figsize=(6.5, 5.5))  # (the Agg backend where none is chosen, then pyplot)
    import matplotlib.pyplot as plt

    from .design import massflow

    phis = massflow.CHART_PHIS if phis is None else phis
    step = massflow.CHART_STEP if step is None else step
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, phi in enumerate(phis):
        points = massflow.boundary_curve(phi, step=step)
        if not points:
            continue
        w, theta = np.array(points).T
        colour = colours[k % len(colours)]
        ax.plot(w, theta, color=colour, lw=1.8, label=f"delta = phi = {phi:g} deg")
        fine = np.linspace(0.0, min(phi, float(w[-1])), 60)
        approx = np.array([massflow.approximate_half_angle(phi, v) for v in fine])
        ax.plot(fine, approx, color=colour, lw=0.9, ls="--",
                label="closed-form approximation" if k == 0 else None)
    ax.set_xlabel("wall friction angle phi_w (deg)")
    ax.set_ylabel("cone half-angle from the vertical theta_c (deg)")
    ax.set_title("Mass-flow boundaries of conical hoppers\n(conical radial stress field, Haar-von Karman hoop stress)")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.text(0.04, 0.06, "mass flow below each curve", transform=ax.transAxes, fontsize=8)
    ax.legend(fontsize=8, loc="upper right")
    return ax


def write_figure(ax, path, dpi=DPI):
    """Write the figure of ``ax`` to ``path`` as PNG whole or not at all (a temporary file in the
    same folder, then renamed) and close it; ``ParameterError`` naming ``out`` if it cannot be
    written."""
    import matplotlib.pyplot as plt

    from ._files import atomic_file
    from .errors import ParameterError

    try:
        with atomic_file(path, "wb") as fh:
            ax.figure.savefig(fh, format="png", dpi=dpi)
    except OSError as exc:
        raise ParameterError("out", f"cannot write {str(path)!r}: {exc.strerror}") from None
    finally:
        plt.close(ax.figure)
    return path


def write_massflow_chart(path, phis=None, step=None):
    """Write the mass-flow chart to ``path`` (PNG) atomically (:func:`write_figure`;
    ``granflow massflow --chart``)."""
    return write_figure(plot_massflow_chart(phis, step=step), path, dpi=130)
