"""The vertices of the flat-top structure: the seed of a vertex region and its first line node,
the refinement of a failed seed, the centred fan at the top corner, the Goursat region below
a fully rough wall's vertex, and the region below a weak vertex (no line)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import CrossingCharacteristicsError, NumericalError
from ..net import CauchyData, CharacteristicBoundary, DiscontinuityBoundary, Row, march
from ..physics import downstream_direction, is_fully_rough, nearest_uniform_jump, ray_line_parameter, reduce_eta
from .diagnosis import _march_line_region
from .geometry import MAX_GENERATIONS
from .solution import Region, Solution

#: A region with a vertex is started on a short seed segment this far from the vertex, relative
#: to the local half-width (the state there is the vertex's, up to relative errors of this size).
SEED_DISTANCE = 1e-6
#: The seed of the self-similar free-surface corner region (exact at any distance; far enough
#: from the corner that coordinates keep their relative precision).
CORNER_SEED_DISTANCE = 1e-3
#: A vertex region whose line fails is marched again on a seed twice as fine, of at most this many
#: intervals (:func:`_refine_after`); later regions start at the refinement the last one needed.
MAX_SEED_INTERVALS = 768
#: The first step along the characteristic that replaces a weak line is at least this many times
#: the jump (radians) times the vertex's height above the outlet (:func:`_weak_vertex_region`:
#: a 0.18 deg jump 0.63 m above the outlet folded with 2 times, at resolution 96, and solved with 4).
WEAK_SPREAD = 8.0


def _vertex_seed(law, hopper, plus, vertex, on, p_minus, psi_b, d_line, eta, plus_orientation, q0, n, name,
                 corner_field, rough, closer=1.0):
    """The Cauchy data of a vertex region (:func:`_seed` of ``n`` intervals) and its first line node."""
    seed_x, seed_y, seed_p, seed_psi = _seed(law, hopper, vertex, on, p_minus, psi_b, d_line, plus_orientation, q0,
                                             n, name, corner_field, rough_wall=rough and on == "wall", closer=closer)
    first = _first_line_node(plus, seed_x[-1], seed_y[-1], seed_psi[-1], eta, d_line, law.phi)
    seed_p[-1] = first["p_minus"]
    downstream = (0.5 * (seed_x[0] + seed_x[-1]) - vertex[0], 0.5 * (seed_y[0] + seed_y[-1]) - vertex[1])
    return CauchyData(law, seed_x, seed_y, seed_p, seed_psi, downstream=downstream, where=f"seed of {name}"), first


def _seed(law, hopper, vertex, on, p_minus, psi_b, d_line, orientation, q0, n, name, corner_field=None,
          rough_wall=False, closer=1.0):
    """Seed segment of a vertex region: from the boundary to the line, across the vertex state's s1.

    The segment runs perpendicular to the bisector of the two downstream characteristics of the
    vertex state, which is the direction farthest from both (the largest Cauchy margin).  Its
    values are the vertex state (uniform, exact to ``SEED_DISTANCE``, divided by ``closer`` on
    a refined seed), or at a load-free top corner the self-similar corner solution, on a curved
    seed along its local principal direction (:func:`_principal_seed`).
    """
    width = hopper.half_width(vertex, on)
    # The self-similar corner field is exact at any distance in a wedge; a uniform vertex state
    # only close to the vertex.  (In a cone the corner field neglects the hoop terms, whose
    # relative size near the corner is the distance over the corner's radius: 1e-3 at the seed.
    # Closer seeds lose the precision the line nodes need next to the singular corner.)
    r0 = (CORNER_SEED_DISTANCE if corner_field is not None else SEED_DISTANCE / closer) * width
    # (the top corner under the top surface: a joint of the wall is an ordinary vertex)
    top_corner = on == "wall" and hopper.index == 0 and vertex[0] == hopper.top_corner[0]
    if corner_field is None and top_corner and law.unit_weight > 0.0:
        # the surcharge dominates gravity only within q0/(rho g) of the corner
        r0 = min(r0, 1e-4 * q0 / law.unit_weight)
    if corner_field is not None:
        sx, sy = _principal_seed(law, corner_field, vertex, r0, orientation, n, graded=rough_wall)
        sp, spsi = corner_field.p_psi_at(sx, sy, vertex, law.unit_weight)
        return sx, sy, sp, spsi
    down = hopper.downstream(on)
    b0 = (vertex[0] + r0 * down[0], vertex[1] + r0 * down[1])
    da = downstream_direction(psi_b, law.phi, "alpha", orientation)
    db = downstream_direction(psi_b, law.phi, "beta", orientation)
    bis = (da[0] + db[0], da[1] + db[1])
    norm = math.hypot(*bis)
    ts = (-bis[1] / norm, bis[0] / norm)
    lam = ray_line_parameter(vertex, d_line, b0, ts, tol=1e-12)
    if lam is None:
        raise NumericalError(f"cannot start {name}: the seed runs along the line", name, vertex)
    if lam <= 0.0:
        raise NumericalError(f"cannot start {name}: the seed does not reach the line", name, vertex)
    d0 = (vertex[0] + lam * d_line[0], vertex[1] + lam * d_line[1])
    if top_corner:
        # the top corner's uniform state holds within q0 / (rho g) only (the seed is at 1e-4 of it),
        # not over the many cycles of a self-similar vertex net: its points stay uniform (graded,
        # the near-characteristic first line of the filling state just below its fan folded there)
        t = np.linspace(0.0, 1.0, n + 1)
    else:
        t = _seed_fractions(vertex, b0, d0, down, d_line, (da, db), n)
    sx = b0[0] + t * (d0[0] - b0[0])
    sy = b0[1] + t * (d0[1] - b0[1])
    return sx, sy, np.full_like(sx, p_minus), np.full_like(sx, psi_b)


def _seed_fractions(vertex, b0, d0, down, d_line, directions, n):
    """Fractions ``t`` (0 at the boundary end ``b0``, 1 at the line end ``d0``) of a vertex seed's points.

    In the uniform vertex state the net is self-similar about the vertex: the characteristics of
    one family from the seed meet the line at distances ``L(t)`` from the vertex, from ``L0`` (from
    ``b0``) down to ``l0 = |d0|``; those of the other family meet the boundary at ``B(t)``, from
    ``r0 = |b0|`` up to ``B1``; their reflections tile the line and the boundary with copies scaled
    by ``Q = (L0/l0)(B1/r0)`` per cycle.  Both traces are affine in ``t``: points uniform in ``t``
    put one step of ``(L0/l0 - 1)/n`` (relative) at the start of each cycle, which is large where
    the line is nearly characteristic of the family arriving at it (``Q`` ~ 1/angle: at
    ``theta_w = 15`` deg, ``phi_w = 0``, the line's steps jumped sevenfold once the seed's
    characteristics were used up, and the next node was beyond the wall).  Points uniform in
    ``ln B(t) - ln L(t)`` keep every step of both traces within the factor ``Q**(1/n)``; for an
    ordinary vertex (``Q`` of a few) they are close to uniform.
    """
    ratios = []
    for on_line in (True, False):
        # a family meeting the line from b0 (beyond d0), or the boundary from d0 (beyond b0)
        start, ray, own = (b0, d_line, d0) if on_line else (d0, down, b0)
        own_distance = math.hypot(own[0] - vertex[0], own[1] - vertex[1])
        hits = [ray_line_parameter(vertex, ray, start, d, tol=1e-12) for d in directions]
        hits = [h for h in hits if h is not None and h > own_distance]
        if len(hits) != 1:
            return np.linspace(0.0, 1.0, n + 1)  # not the two-sided vertex net: uniform points
        ratios.append(hits[0] / own_distance)
    ratio_line, ratio_boundary = ratios
    t = np.linspace(0.0, 1.0, 64 * n + 1)
    f = np.log1p(t * (ratio_boundary - 1.0)) - np.log1p((1.0 - t) * (ratio_line - 1.0))
    out = np.interp(np.linspace(f[0], f[-1], n + 1), f, t)
    out[0], out[-1] = 0.0, 1.0
    return out


def _principal_seed(law, corner_field, vertex, r0, orientation, n, graded=False):
    """A seed across a self-similar corner field along the local direction farthest from both
    characteristics (perpendicular to the bisector of their downstream directions, as the
    straight seed is for the vertex state), from the wall at ``r0`` to the line's ray.

    ``psi`` turns across the corner field (by 28 degrees at the default angles, 39 at
    ``phi_w = 27.5``), so a straight seed set for the wall state is nearly characteristic at the
    line's end from ``phi_w`` of about 14 degrees (theta_w = 23, phi = 30); at a fully rough wall
    the field has a square-root layer as well (``psi`` falls steeply off the wall), where a
    straight seed is crossed by the arriving alpha lines the wrong way.  This curve keeps the
    seed's margin to both families everywhere.  In polar coordinates about the vertex
    ``d ln r / d theta = (t . e_r)/(t . e_theta)`` for the direction ``t``.  The seed's points are
    uniform in the angle, or with ``graded`` (a fully rough wall) closer toward the wall, where
    the layer is.
    """
    theta = np.linspace(corner_field.theta_wall, corner_field.theta_line, 40 * n + 1)
    _, psi = corner_field.s_psi(theta)
    eps = law.eps
    da = (orientation[0] * np.cos(psi - eps), orientation[0] * np.sin(psi - eps))
    db = (orientation[1] * np.cos(psi + eps), orientation[1] * np.sin(psi + eps))
    bx, by = da[0] + db[0], da[1] + db[1]
    tx, ty = -by, bx
    er = (np.cos(theta), np.sin(theta))
    et = (-np.sin(theta), np.cos(theta))
    along_r, along_t = tx * er[0] + ty * er[1], tx * et[0] + ty * et[1]
    if np.any(along_t == 0.0) or np.any(np.sign(along_t) != np.sign(along_t[0])):
        raise NumericalError("the corner field's seed curve turns along a ray", "seed", vertex)
    slope = along_r / along_t
    log_r = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(theta))])
    # points uniform in the angle, or graded toward a fully rough wall, where the layer is
    # (psi - psi_w ~ -sqrt(theta - theta_wall))
    t = (np.arange(n + 1) / n) ** (2 if graded else 1)
    at = corner_field.theta_wall + t * (corner_field.theta_line - corner_field.theta_wall)
    r = r0 * np.exp(np.interp(at, theta, log_r) if theta[-1] > theta[0] else np.interp(-at, -theta, log_r))
    return vertex[0] + r * np.cos(at), vertex[1] + r * np.sin(at)


def _first_line_node(plus, x, y, psi_minus, eta_vertex, d_line, phi):
    """The seed's end on the line, made to satisfy the jump conditions with the actual plus state."""
    p_plus, psi_plus = plus(x, y)
    eta, p_m, _ = nearest_uniform_jump(p_plus, psi_plus, psi_minus, phi, eta_vertex)
    return {"x": x, "y": y, "p_minus": p_m, "psi_minus": psi_minus, "eta": eta, "p_plus": p_plus,
            "psi_plus": psi_plus, "chord": d_line, "type_margin": math.nan}


def _refine_after(exc, name, intervals, limit):
    """Whether a vertex region that failed with ``exc`` is marched again on a seed twice as fine.

    A line within a degree or less of a characteristic (the weak reflected lines of steep,
    high-friction discharge, whose jumps fall by a third at each reflection toward the apex) follows
    the bending characteristics of the region above it.  Its nodes are where the region's own
    characteristics from the seed reach it; where they are too sparse (the line turning by 2-4
    times its margin in one step) the line node's Newton solve fails, the line turns tangent to a
    characteristic, or the cell beyond it inverts.  A finer seed is a finer line; the seed also
    moves closer to the vertex (by the square of the refinement: :func:`_seed`), where the vertex
    state is uniform to a smaller error, which the weakest lines need.  Only a failure of this
    region itself, not at a named limit, and while the seed keeps at most
    :data:`MAX_SEED_INTERVALS` intervals (``intervals`` now).
    """
    return (limit is None and exc.limit is None and 2 * intervals <= MAX_SEED_INTERVALS
            and (exc.where or "").split(",")[0] == name)


def _top_corner_fan(law, hopper, data, boundaries, boundary_psi, family, n):
    """A centred fan at the top corner: the top region and everything below it are one net.

    When the corner criterion (:func:`granflow.physics.corner_transition`) demands a fan at the
    top corner, the top surface's Cauchy data are marched with a centred fan at their corner end:
    the fan's nodes (all at the corner, ``psi`` from the top state to the wall state, ``p`` from
    the degenerate relation of the other family, :func:`granflow.net.unitprocess.fan_nodes`) enter
    the net one a generation as the corner-side boundary, their rays leave the corner into the
    material, and the wall takes over after the last one (as in the Prandtl and Lancellotta fans
    of :mod:`granflow.cases`).  The fan's rays carry the top state's Riemann invariant to the wall
    state; the region beyond them is marched from the fan as Goursat data.  No discontinuity
    starts at the corner, so this net reaches the outlet.
    """
    from ..net import ChainBoundary, PrescribedBoundary
    from ..net.unitprocess import fan_nodes

    psi_w = boundary_psi["wall"]
    # corner-side end of the data row: the corner (the row runs from the corner when reversed)
    end = 0 if data.reversed else -1
    x0, y0, p0 = float(data.x[end]), float(data.y[end]), float(data.p[end])
    psi0 = float(data.psi[end])
    count = max(2, math.ceil(8.0 * n * abs(psi_w - psi0) / math.pi))
    # the rays are characteristics of ``family``; the corner side receives the other family
    corner_side_receives = "beta" if data.reversed else "alpha"
    if family == corner_side_receives:
        raise NumericalError("the centred fan at the top corner has rays of the family the corner side receives",
                             "region 1", (x0, y0))
    fx, fy, fp, fpsi = fan_nodes(law, x0, y0, p0, psi0, psi_w, count, family)
    fan = PrescribedBoundary(fx[1:], fy[1:], fp[1:], fpsi[1:], last_on_boundary=True, name="fan")
    corner_side = ChainBoundary([(fan, count), (boundaries["wall"], None)])
    left, right = (corner_side, boundaries["axis"]) if data.reversed else (boundaries["axis"], corner_side)
    try:
        net = march(law, data.orientation, data.row(not data.reversed, data.reversed), left=left, right=right,
                    stop_below=hopper.x_out, max_generations=MAX_GENERATIONS, name="region 1")
    except NumericalError as exc:
        rough = is_fully_rough(law.phi, hopper.segment.phi_w_rad)
        if not (law.axisymmetric and rough and "wall" in (exc.where or "")):
            raise
        # A fully rough filling cone: the wall is the envelope of the alpha lines leaving it, and in
        # a cone their bend into the material shrinks down the wall (the hoop terms) until it
        # changes sign; below that the rough wall state of this structure cannot be carried.
        error = NumericalError("conical hopper, fully rough filling wall: the alpha lines leaving the wall (its "
                               "envelope) stop curving into the material and the fan's net leaves the wall "
                               f"(docs/conical.md); cause: {exc}", limit="cone_rough_filling_envelope")
        error.where, error.point = exc.where, exc.point
        raise error from exc
    # The fan's nodes before the last lie at the corner with psi between the two states: not wall
    # points (the last one, with the wall state, is the wall's first point).
    flat = net.flat()
    side = 1 if data.reversed else 2
    net.kind[(flat["kind"] == side) & (flat["m"] >= 1) & (flat["m"] < count)] = 0
    names = ("wall", "axis") if data.reversed else ("axis", "wall")
    region = Region(net, names[0], names[1], data.orientation, "top_corner_fan",
                    fan={"rays": count, "psi_from": psi0, "psi_to": psi_w})
    return Solution(law, (region,), wall_psi=psi_w)


def _rough_wall_region(law, hopper, vertex, plus, plus_state, plus_orientation, ratio, eta, d_line, psi_w,
                       n, name, line_name):
    """The region below a vertex on a fully rough wall, marched from the vertex as a Goursat problem.

    With ``phi_w >= phi`` the wall state ``psi_w = theta_w + eps`` makes the wall an alpha line
    (the traction ratio on it is ``tan(phi)``: the material shears along it): no alpha characteristic arrives at it, the wall carries data of
    its own (``psi_w``, and ``p`` from the alpha relation along the wall from the vertex state:
    ``dp/ds = (rho g / cos phi) cos(theta_w + phi)`` down the wall, ``p`` linear), the beta lines
    leave it toward the discontinuity, and the alpha lines start on the discontinuity.  So the
    net starts at the vertex itself (one node, the vertex state, on both boundaries): the wall
    is a :class:`~granflow.net.CharacteristicBoundary` and the line the usual
    :class:`~granflow.net.DiscontinuityBoundary`, and every alpha line of the net starts on the
    line.  (With a seed segment next to the vertex, as for other walls, the net folded down the
    wall: the seed's alpha lines never leave the seed's distance from the wall, so errors of the
    seed's uniform data, small at the vertex, cross them over the length of the wall.)  A loaded vertex only: at a
    free-surface corner (``p = 0``) the region is self-similar, ``psi`` turns by tens of degrees
    from the wall to the line at every distance, and a net with uniform wall steps cannot resolve
    that at the corner (the corner field is needed, see :func:`granflow.exact.free_surface_corner`).

    The wall nodes are spaced by the local half-width at the vertex over ``n`` (as the top
    surface's data are at the top corner; the spacing refines with the resolution and shrinks
    with the regions toward the apex).  They do not wait for the line: the wall takes a node
    every generation, the line one every other, so the net runs ahead down the wall (to below
    the outlet, where the wall ends) and the part below the next line is left to the regions
    there.
    (A geometric spacing from the vertex, as the self-similar vertex nets of other walls have,
    makes the wall run ahead without bound: the line is fed by the wall node of half its
    generation, at the geometric mean of the first step and the wall's reach.)

    Returns ``(net, line, orientation, left, right)``.
    """
    eps = law.eps
    down = hopper.wall_down
    chi_a = (math.cos(psi_w - eps), math.sin(psi_w - eps))
    if abs(chi_a[0] * down[1] - chi_a[1] * down[0]) > 1e-9:
        raise NumericalError(f"the fully rough wall of {name} is not an alpha line of its state", name, vertex)
    sig_a = 1.0 if chi_a[0] * down[0] + chi_a[1] * down[1] > 0.0 else -1.0
    # the beta lines leave the wall into the material (to the axis side of the wall)
    chi_b = (math.cos(psi_w + eps), math.sin(psi_w + eps))
    up = hopper.wall_up
    sig_b = 1.0 if up[0] * chi_b[1] - up[1] * chi_b[0] < 0.0 else -1.0
    orientation = (sig_a, sig_b)
    p_plus, psi_plus = plus_state
    p_minus = ratio * p_plus
    first = {"x": vertex[0], "y": vertex[1], "p_minus": p_minus, "psi_minus": psi_w, "eta": eta, "p_plus": p_plus,
             "psi_plus": psi_plus, "chord": d_line, "type_margin": math.nan}
    ends = [(end, *hopper.lines[end]) for end in ("axis", "outlet")]
    # The wall goes on below the outlet until the beta line from its last node, rising toward the
    # axis, passes the axis below the outlet too (with twice the wall state's rise, for the
    # curving of the beta lines): the net then covers the whole outlet section.
    rise = abs(chi_b[0] / chi_b[1])
    end_below = hopper.x_out / (1.0 + 2.0 * hopper.tan_w * rise)
    step = hopper.half_width(vertex, "wall") / n
    row = Row(np.array([vertex[0]]), np.array([vertex[1]]), np.array([p_minus]), np.array([psi_w]), 0,
              np.zeros(1, dtype=np.int8), True, True)
    wall = CharacteristicBoundary(vertex, psi_w, step, end_below=end_below, name="wall")
    line = DiscontinuityBoundary(plus, first, ends, plus_orientation, name=line_name, through=("outlet",))
    net = _march_line_region(law, orientation, row, line, wall, hopper, name, line, keep_before_fold=True)
    return net, line, orientation, line, wall


def _weak_vertex_region(law, hopper, plus_net, plus_info, vertex, plus_state, psi_b, boundaries, n, name,
                        on="axis"):
    """The region below a vertex on ``on`` (the axis or the wall) whose two states differ by a weak
    jump, without a line.

    Where a line reaches the axis with ``psi`` within :data:`WEAK_JUMP_DEG` of the axis value,
    the line the vertex would start is within half the jump of the characteristic of the upstream
    net from the vertex (the edge of that net), and its minus-side characteristics meet it at that
    angle: its nodes amplify errors like the inverse of the jump, and the march failed at every
    resolution for jumps of 0.002 to 0.06 degrees.  The jump conditions of a weak line agree with
    the characteristic relation across it to second order in the jump (``p-/p+ = exp(-+2 tan(phi)
    Delta)``), so the line is replaced by that characteristic: the region is the Goursat problem
    on it (the upstream edge, resampled at the region's step, one point a generation, then the
    boundary the edge reaches) and the vertex's boundary ``on``, from the vertex node, where the
    jump (or a weak fan) is taken in the first step of the net.  (Both wall pressures and the
    vertical balance converge with the resolution; the traction mismatch at the vertex node is
    of the order of the jump squared.)  The same holds at a wall vertex whose marched line cannot
    be resolved (:data:`granflow.silo.regions.WEAK_LINE_DEG`).

    A compressive jump taken in one step of length ``h`` steepens: the characteristics of the
    edge's family next to it converge by the jump's angle and cross after about ``h / Delta``, so
    with the resolution's step alone the net folds once ``h`` is small enough (a 0.18 deg jump at
    a wall vertex 0.63 m above the outlet folded at resolution 96 with ``h`` = 2.3 mm and 4 mm, and
    solved with 8 mm and more).  The first step along the edge is therefore at least
    :data:`WEAK_SPREAD` times the jump (radians) times the vertex's height above the outlet
    (:func:`_resample_edge`): the jump is spread over a width of the order by which the line and
    its characteristic part over that height (half the jump times the path), an error already
    made in replacing the line, independent of the resolution.

    Returns ``(region, line)``: the :class:`~granflow.silo.solution.Region` and the characteristic as a line (a
    :class:`~granflow.net.DiscontinuityBoundary` whose nodes after the vertex have equal states
    on both sides), or None if the upstream net does not end on a characteristic from the
    vertex or the region's net folds (then the line is built as usual).
    """
    from ..net import ChainBoundary, PrescribedBoundary

    side = plus_info.line_side
    if side is None:
        return None
    other = plus_info.left if side == "right" else plus_info.right
    width = hopper.half_width(vertex, on)
    edge, on_other = _upstream_edge(plus_net, -1 if side == "right" else 0, vertex, 1e-9 * width)
    if len(edge) < 2:
        return None
    spread = WEAK_SPREAD * abs(psi_b - plus_state[1]) * max(vertex[0] - hopper.x_out, 0.0)
    ex, ey, ep, epsi = _resample_edge(vertex, plus_state, edge, width / n, first=spread)
    # the edge of a right end is a beta line, crossed by the alpha family (and vice versa):
    # its relation dp = -+2 p tan(phi) dpsi gives the vertex pressure on the boundary
    sign = 1.0 if side == "right" else -1.0
    p_vertex = plus_state[0] * math.exp(-sign * 2.0 * law.tan_phi * (psi_b - plus_state[1]))
    prescribed = PrescribedBoundary(ex, ey, ep, epsi, last_on_boundary=on_other, name="weak characteristic")
    after = boundaries.get(other) if on_other else None
    chain = ChainBoundary([(prescribed, prescribed.m_end), (after, None)])
    boundary = boundaries[on]
    left, right = (chain, boundary) if side == "right" else (boundary, chain)
    row = Row(np.array([vertex[0]]), np.array([vertex[1]]), np.array([p_vertex]), np.array([psi_b]), 0,
              np.zeros(1, dtype=np.int8), True, True)
    try:
        net = march(law, plus_net.orientation, row, left=left, right=right, stop_below=hopper.x_out,
                    max_generations=MAX_GENERATIONS, name=name)
    except CrossingCharacteristicsError:
        # the compression the characteristic carries steepens downstream into a line of finite
        # strength (theta_w = 10.89, phi = 39.19, phi_w = 22.01: a 0.097 deg jump whose net folds
        # near the apex): not a weak line; the line is built as usual
        return None
    # the edge's nodes belong to the upstream net (its last one, on the other boundary, as well): the
    # prescribed (resampled) ones, m = 1 .. len(ex); the boundary nodes after them are its own
    flat = net.flat()
    net.kind[(flat["kind"] == (1 if side == "right" else 2)) & (flat["m"] >= 1) & (flat["m"] <= len(ex))] = 0
    region = Region(net, other if side == "right" else on, on if side == "right" else other,
                    plus_net.orientation, "weak")
    line = _weak_line(law, vertex, plus_state, psi_b, p_vertex, (ex, ey, ep, epsi), side, plus_net.orientation, name)
    line.end_on = other if on_other else None
    return region, line


def _upstream_edge(plus_net, end, vertex, tol):
    """The nodes ``(x, y, p, psi)`` of the characteristic bounding ``plus_net`` from ``vertex`` (the
    ``end`` of its rows after the one that ends within ``tol`` of the vertex), up to the net's other
    boundary, and whether it reaches that boundary: ``(edge, on_other)`` (no nodes if no row ends
    at the vertex)."""
    rows = plus_net.rows
    start = next((m for m, r in enumerate(rows)
                  if len(r) and math.hypot(r.x[end] - vertex[0], r.y[end] - vertex[1]) <= tol), None)
    if start is None:
        return [], False
    edge = []
    for r in rows[start + 1:]:
        edge.append(r.node(end if len(r) else 0))
        if r.kind[end] != 0:  # the edge has reached the upstream net's other boundary
            return edge, True
    return edge, False


def _weak_line(law, vertex, plus_state, psi_b, p_vertex, edge, side, orientation, name):
    """The characteristic ``edge`` (its points ``(x, y, p, psi)`` after the vertex) as the weak line
    of :func:`_weak_vertex_region` (its ``end_on`` is set by the caller)."""
    ex, ey, ep, epsi = edge
    # the characteristic as the weak line: its vertex node carries the jump (the characteristic
    # relation's, equal to the jump conditions' to second order), its other nodes none
    family = "beta" if side == "right" else "alpha"
    chord = (ex[0] - vertex[0], ey[0] - vertex[1])
    # the vertex node on the normal of the jump conditions' root nearest the characteristic
    eta, _, _ = nearest_uniform_jump(plus_state[0], plus_state[1], psi_b, law.phi,
                                     reduce_eta(math.atan2(chord[1], chord[0]) + 0.5 * math.pi))
    first = {"x": vertex[0], "y": vertex[1], "p_plus": plus_state[0], "psi_plus": plus_state[1],
             "p_minus": p_vertex, "psi_minus": psi_b, "eta": eta, "chord": chord, "type_margin": math.nan}
    line = DiscontinuityBoundary(None, first, [], orientation, name=f"line {int(name.split()[-1]) - 1}")
    chi = law.eps if family == "beta" else -law.eps
    for k in range(len(ex)):
        d = (ex[k] - (ex[k - 1] if k else vertex[0]), ey[k] - (ey[k - 1] if k else vertex[1]))
        # on the normal of the local characteristic (type margin zero; the chord is its secant)
        line.nodes.append({"x": ex[k], "y": ey[k], "p_plus": ep[k], "psi_plus": epsi[k], "p_minus": ep[k],
                           "psi_minus": epsi[k], "eta": epsi[k] + chi + 0.5 * math.pi, "chord": d,
                           "type_margin": 0.0})
    line.family, line.min_margin = family, 0.0
    return line


def _resample_edge(vertex, plus_state, edge, step, first=0.0):
    """Points of the upstream edge ``edge`` (nodes ``(x, y, p, psi)`` from the vertex) at equal arc
    lengths of about ``step``, interpolated linearly between its nodes (the last one kept); the
    first point at least ``first`` from the vertex (the width the weak jump is spread over:
    :func:`_weak_vertex_region`), the others at equal steps of about ``step`` beyond it.

    The edge's nodes crowd at the vertex (the upstream net's line ended there, its steps
    shrinking in its self-similar vertex net) and are few beyond: as Goursat data they gave the
    region below one node a generation in that crowd and cells of a third of the width beyond
    it, where its net folded (theta_w = 17.08, phi = 22.58, phi_w = 16.73, 1000 Pa).
    """
    x, y, p, psi = (np.array([v] + [node[k] for node in edge]) for k, v in
                    enumerate((vertex[0], vertex[1], plus_state[0], plus_state[1])))
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    first = min(first, 0.5 * s[-1])
    if first > step:
        count = max(1, math.ceil((s[-1] - first) / step))
        at = np.concatenate([[0.0], np.linspace(first, s[-1], count + 1)])[1:]
    else:
        count = max(2, math.ceil(s[-1] / step))
        at = np.linspace(0.0, s[-1], count + 1)[1:]
    return tuple(np.interp(at, s, v) for v in (x, y, p, psi))
