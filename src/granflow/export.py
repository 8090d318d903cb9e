"""ParaView-readable files of a result: the characteristic nets and the discontinuity lines.

* :func:`net_cells` -- the cells of the characteristic net of every region, from the node
  indices of ``field.npz`` alone (so a loaded result has them too);
* :func:`net_mesh`, :func:`write_vtu` -- ``field.vtu`` (nets: quads and triangles, the node
  fields but those other arrays hold, float32, compressed) and ``disc.vtu`` (the discontinuity
  lines as line cells, both sides' values);
* :class:`CellInterpolator` -- the fields anywhere inside, on those cells (for loaded results).

The lines live in a file of their own because their points are not nodes of the nets: each line
node carries two states (plus and minus side), and VTK point data are one value per point.

The nodes of a region beyond its downstream line are not kept in the results, so a region's
net stops up to one cell short of that line; ``field.vtu`` closes the gap with triangles up to
the line's nodes, which it adds as points carrying the plus-side state (:func:`gap_cells`), so
that the cells cover the hopper.  :class:`CellInterpolator` reads a result on these cells.

Coordinates.  VTK points are ``(y, x, 0)``: ParaView's X axis is granflow's ``y`` (horizontal,
from the axis), its Y axis granflow's ``x`` (vertical, up), so the half hopper stands upright in
ParaView's default view (``coordsX`` is granflow's ``y``, ``coordsY`` its ``x``), and the
vector ``velocity`` is ``(v, u, 0)`` in ParaView's frame.  Stresses are compression positive,
as in every output: ``sigma_xx = p - q cos 2psi``, ``sigma_yy = p + q cos 2psi``,
``sigma_xy = -q sin 2psi``, ``q = p sin(phi)``.

meshio is not needed to write them (a writer of its own streams the arrays); it reads them back.
"""

from __future__ import annotations

import math

import numpy as np

from ._buckets import Buckets
from ._vtu import write_mesh as _write_mesh
from .physics import stress_from_p_psi

#: Offsets of the four corners of a net cell from its anchor ``(a, b)``, counter-clockwise in
#: index space: along beta line ``b`` to ``a + 1``, along alpha line ``a + 1`` to ``b + 1``, back.
_CORNERS = ((0, 0), (1, 0), (1, 1), (0, 1))


class NetIndex:
    """Find the node of a region by its net indices ``(a, b)`` (vectorised, by sorted keys).

    Parameters
    ----------
    a, b : ndarray of int
        The alpha- and beta-line indices of the region's nodes (``alpha_line``, ``beta_line``).
    nodes : ndarray of int
        The node numbers (indices into the field arrays) of the same nodes.
    """

    def __init__(self, a, b, nodes):
        self.a0, self.b0 = int(a.min()) - 1, int(b.min()) - 1
        self.width = int(b.max()) - self.b0 + 2
        keys = self._key(a, b)
        order = np.argsort(keys, kind="stable")
        self.keys, self.nodes = keys[order], np.asarray(nodes)[order]
        if np.any(np.diff(self.keys) == 0):
            raise ValueError("two nodes of one region share their net indices (a, b)")

    def _key(self, a, b):
        return (np.asarray(a, dtype=np.int64) - self.a0) * self.width + (np.asarray(b, dtype=np.int64) - self.b0)

    def find(self, a, b):
        """Node numbers at ``(a, b)``, -1 where the net has no node."""
        a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
        inside = (a > self.a0) & (b > self.b0) & (b < self.b0 + self.width - 1)
        keys = self._key(a, b)
        pos = np.clip(np.searchsorted(self.keys, keys), 0, len(self.keys) - 1)
        hit = inside & (self.keys[pos] == keys)
        return np.where(hit, self.nodes[pos], -1)


def region_indices(field):
    """``{region: NetIndex}`` for every region of ``field``."""
    out = {}
    region = field["region"]
    for r in np.unique(region):
        sel = np.flatnonzero(region == r)
        out[int(r)] = NetIndex(field["alpha_line"][sel], field["beta_line"][sel], sel)
    return out


def net_cells(field):
    """The cells of the characteristic nets: ``{"quad": (n, 4), "triangle": (m, 3)}`` node numbers.

    A cell is bounded by two consecutive alpha lines and two consecutive beta lines: corners
    ``(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)``.  Where one corner is missing (next to a
    wall or the axis the boundary nodes appear every other generation; at the last generation;
    where a node was cut off outside the hopper or below the region's downstream line) the other
    three make a triangle.  Each region's cells are ordered counter-clockwise in the ``(y, x)``
    plane (the VTK frame of :func:`write_vtu`).

    Returns
    -------
    dict
        ``quad`` and ``triangle`` (int64 arrays of node numbers) and ``quad_region``,
        ``triangle_region`` (each cell's region).
    """
    quads, triangles, quad_region, tri_region = [], [], [], []
    for region, (q, t) in _region_cells(field).items():
        quads.append(q)
        triangles.append(t)
        quad_region.append(np.full(len(q), region, dtype=np.int64))
        tri_region.append(np.full(len(t), region, dtype=np.int64))
    return _joined(quads, triangles, quad_region, tri_region)


def _joined(quads, triangles, quad_region, tri_region):
    def cat(parts, width):
        return np.concatenate(parts) if parts else np.empty((0, width) if width else 0, np.int64)

    return {"quad": cat(quads, 4), "triangle": cat(triangles, 3), "quad_region": cat(quad_region, 0),
            "triangle_region": cat(tri_region, 0)}


def _region_nodes(region):
    """``{region: its node numbers, ascending}`` (one stable sort of the region codes)."""
    order = np.argsort(region, kind="stable")
    cuts = np.flatnonzero(np.diff(region[order])) + 1
    return {int(region[part[0]]): part for part in np.split(order, cuts) if len(part)}


def _region_cells(field, nodes=None, dtype=None):
    """``{region: (quads, triangles)}``, counter-clockwise in the ``(y, x)`` plane, built by one
    compiled pass over each region's nodes (:func:`granflow.net._cells.region_cells`):
    anchors in ``(a, b)`` order; a fan's quad with two corners at its centre is the triangle of
    the other three (after the three-corner cells), its triangles without area are dropped; a
    region whose cells' total area is negative has every cell reversed.  ``nodes``: the
    :func:`_region_nodes` of the field, if already found; ``dtype``: the integer type of the
    cells (int64 by default), each region's converted as soon as it is built."""
    from .net import kernels

    x, y = (np.ascontiguousarray(field[k], dtype=float) for k in ("x", "y"))
    # the net indices in their own type (int32 in a result): no int64 copy of them
    a, b = (np.ascontiguousarray(field[k]) for k in ("alpha_line", "beta_line"))
    nodes = _region_nodes(field["region"]) if nodes is None else nodes
    out = {}
    for region, sel in nodes.items():
        cells = kernels.region_cells(x, y, a, b, sel)
        out[region] = cells if dtype is None else tuple(c.astype(dtype) for c in cells)
    return out


def _boundary_loop(cells, nodes, local=None):
    """The outer boundary of a set of counter-clockwise cells (``(quads, triangles)`` of the
    region whose node numbers are ``nodes``), as one closed list of node numbers.

    An edge is on the boundary if only one cell has it; the loop starts at the first boundary
    edge (:func:`granflow.net._cells.boundary_loop`).  ``None`` if the boundary is not one
    simple loop (a pinch point, holes).  ``local``: an array numbering each node of ``nodes``
    from 0 (any length covering them), if already made.
    """
    from .net import kernels

    quads, triangles = (np.ascontiguousarray(c, dtype=np.int64).reshape(-1, w) for c, w in zip(cells, (4, 3)))
    if local is None:
        local = np.full(int(np.max(nodes)) + 1 if len(nodes) else 0, -1, dtype=np.int32)
        local[nodes] = np.arange(len(nodes))
    loop, ok = kernels.boundary_loop(quads, triangles, local, len(nodes))
    return loop if ok else None


def _distance_to_polyline(points, line):
    """Distance of each point ``(n, 2)`` to the polyline ``(m, 2)`` (compiled)."""
    from .net import kernels

    return kernels.polyline_distance(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(line, dtype=float))


def gap_cells(field, cells, line_points, nodes=None, local=None):
    """Triangles closing the gap between a region's cells and its downstream line.

    The nodes of a region below its downstream line are not part of the results, so the net's
    cells stop up to one cell short of the line.  The gap is the strip between the part of the
    cells' boundary facing the line (the *front*, from the boundary node nearest the line's
    start to the one nearest its end) and the line; it is closed by lofting triangles between
    the two polylines, each new edge the shorter of the two candidates.  Triangles that fold
    (opposite orientation to the strip) or have no area are left out.

    Parameters
    ----------
    field : dict
        ``field.npz`` arrays.
    cells : tuple
        The region's ``(quads, triangles)``, counter-clockwise.
    line_points : ndarray, shape (m, 2)
        The line's nodes ``(y, x)``, in order along the line; point ``j`` is numbered ``-1 - j``
        in the triangles returned.
    nodes, local : ndarray, optional
        The region's node numbers (ascending) and an array numbering them from 0
        (:func:`_boundary_loop`); found from ``cells`` if not given.

    Returns
    -------
    ndarray, shape (k, 3)
        Counter-clockwise triangles; nonnegative entries are node numbers, negative ones line
        points.
    """
    from .net import kernels

    if nodes is None:
        nodes = np.unique(np.concatenate([np.ravel(c) for c in cells]))
    loop = _boundary_loop(cells, nodes, local)
    if loop is None or len(line_points) < 2:
        return np.empty((0, 3), np.int64)
    L = np.ascontiguousarray(line_points, dtype=float)
    loop_yx = np.column_stack([field["y"][loop], field["x"][loop]])
    distance = _distance_to_polyline(loop_yx, L)
    ends = [int(np.argmin(np.hypot(*(loop_yx - L[j]).T))) for j in (0, -1)]
    arcs = []
    for direction in (1, -1):
        order = np.roll(loop[::direction], -int(np.flatnonzero(loop[::direction] == loop[ends[0]])[0]))
        stop = int(np.flatnonzero(order == loop[ends[1]])[0])
        arcs.append(order[:stop + 1])
    front = min(arcs, key=lambda arc: float(np.mean(distance[np.isin(loop, arc)])))
    F = np.column_stack([field["y"][front], field["x"][front]])
    tri = kernels.loft(np.ascontiguousarray(front, dtype=np.int64), F, L)
    at = np.maximum(tri, 0)
    corners = np.where(tri[..., None] >= 0, np.stack([field["y"][at], field["x"][at]], axis=-1),
                       L[np.maximum(-1 - tri, 0)])
    rel = corners - corners[:, :1]
    area = 0.5 * (rel[:, 1, 0] * rel[:, 2, 1] - rel[:, 2, 0] * rel[:, 1, 1])
    scale = np.max(np.abs(rel).reshape(len(tri), -1), axis=1) ** 2
    sign = 1.0 if np.sum(area) >= 0.0 else -1.0
    keep = sign * area > 1e-9 * scale
    tri = tri[keep]
    return tri if sign > 0 else tri[:, ::-1]


def cell_areas(points_yx, cells):
    """Signed areas (shoelace) of polygons ``cells`` (node numbers) over points ``(y, x)``.

    Relative to each cell's first corner, so that the tiny cells next to a vertex (a seed at
    1e-6 of the hopper's width) keep their precision.
    """
    yx = np.asarray(points_yx)[cells]  # (n, k, 2)
    yx = yx - yx[:, :1, :]
    y, x = yx[..., 0], yx[..., 1]
    return 0.5 * np.sum(y * np.roll(x, -1, axis=1) - np.roll(y, -1, axis=1) * x, axis=1)


def _line_count(field):
    k = 0
    while f"disc{k + 1}_x" in field:
        k += 1
    return k


def line_data(result):
    """Points ``(y, x, 0)``, segment cells, point data and cell data of every discontinuity line."""
    f = result.field
    points, cells, cell_k, point_data = [], [], [], {}
    start = 0
    names = None
    for k in range(1, _line_count(f) + 1):
        x, y = f[f"disc{k}_x"], f[f"disc{k}_y"]
        count = x.size
        points.append(np.column_stack([y, x, np.zeros(count)]))
        seg = start + np.arange(count - 1)
        cells.append(np.column_stack([seg, seg + 1]))
        cell_k.append(np.full(count - 1, k, dtype=np.int64))
        prefix = f"disc{k}_"
        own = {key[len(prefix):]: f[key] for key in f if key.startswith(prefix)}
        own["k"] = np.full(count, k, dtype=np.int64)
        if names is None:
            names = sorted(own)
        for name in names:
            point_data.setdefault(name, []).append(np.asarray(own[name]))
        start += count
    if not points:
        return None
    point_data = {name: np.concatenate(v) for name, v in point_data.items()}
    return np.concatenate(points), np.concatenate(cells), np.concatenate(cell_k), point_data


def net_mesh(result):
    """Points ``(y, x, 0)``, cell blocks, point data and cell data of ``field.vtu``.

    The first points are the nodes of ``field.npz`` in their order (``field_index`` = their
    index); after them come the nodes of each line ``k`` once more, carrying the plus-side
    state (region ``k``'s, ``field_index = -1``), which close the gap between region ``k``'s
    cells and its downstream line (:func:`gap_cells`).  Cells: the quads and triangles of every
    net, then the gap triangles; cell data ``region``.
    """
    parts = _mesh_cells(result)
    data = dict(_point_arrays(result, parts))
    count, added = parts[0], parts[1]
    points = np.column_stack([data["y"], data["x"], np.zeros(count + added)])
    blocks = [(kind, np.concatenate(cells)) for kind, cells in parts[3]]
    return points, blocks, data, {"region": [np.concatenate(r).astype(np.int64) for r in parts[4]["region"]]}


def _mesh_cells(result):
    """``(count, added, extra, blocks, cell_data)`` of :func:`net_mesh`: the nodes, the line
    points added after them and their values (``extra``), the cell blocks and their regions
    (each block's cells and regions a list of pieces, one per region and gap: never joined
    when streamed to field.vtu)."""
    f = result.field
    count = f["x"].size
    nodes = _region_nodes(f["region"])
    narrow = np.int32 if count < 2**31 else np.int64  # field.vtu's connectivity type
    per_region = _region_cells(f, nodes, narrow)
    local = np.empty(count, dtype=narrow)  # each node's number in its region
    for sel in nodes.values():
        local[sel] = np.arange(len(sel))
    quads, triangles, quad_region, tri_region = [], [], [], []
    extra = {name: [] for name in ("x", "y", "p", "psi", "u", "v", "region")}
    next_point = count
    for region, (q, t) in per_region.items():
        quads.append(q)
        quad_region.append(np.full(len(q), region, dtype=np.int32))
        triangles.append(t)
        tri_region.append(np.full(len(t), region, dtype=np.int32))
        k = region  # region k's downstream line is line k
        if f"disc{k}_x" not in f:
            continue
        line_yx = np.column_stack([f[f"disc{k}_y"], f[f"disc{k}_x"]])
        gap = gap_cells(f, (q, t), line_yx, nodes[region], local)
        if not len(gap):
            continue
        triangles.append(np.where(gap >= 0, gap, next_point + (-1 - gap)).astype(narrow))
        tri_region.append(np.full(len(gap), region, dtype=np.int32))
        for name, key in (("x", "x"), ("y", "y"), ("p", "p_plus"), ("psi", "psi_plus"), ("u", "u_plus"),
                          ("v", "v_plus")):
            if name in ("x", "y", "p", "psi") or "u" in f:
                extra[name].append(f[f"disc{k}_{key}"])
        extra["region"].append(np.full(len(line_yx), region, dtype=np.int64))
        next_point += len(line_yx)
    kept = [(kind, cells, regions) for kind, cells, regions in (("quad", quads, quad_region),
                                                                ("triangle", triangles, tri_region))
            if sum(len(c) for c in cells)]
    return (count, next_point - count, extra, [(kind, cells) for kind, cells, _ in kept],
            {"region": [regions for _, _, regions in kept]})


def _point_arrays(result, parts, skip=(), dtype=None):
    """The point data of :func:`net_mesh` one array at a time, ``(name, values)`` in the file's
    order (those named in ``skip`` not made): the arrays of ``field.npz`` with one value per
    node, followed by the line points' (:func:`_mesh_cells`), then ``field_index``, the
    stresses and the vector ``velocity``; ``dtype`` (float32 for field.vtu) the type the
    stresses and the velocity are made in, by default float64."""
    f = result.field
    count, added, extra = parts[:3]

    def joined(name):
        values = np.asarray(f[name])
        if values.dtype == bool:
            values = values.astype(np.uint8)
        if name in extra and extra[name]:
            more = np.concatenate(extra[name]).astype(values.dtype)
        elif name == "below_outlet":
            more = (np.concatenate(extra["x"]) < result.summary["x_outlet"]).astype(np.uint8) if added else []
        elif name == "boundary":
            more = np.full(added, 3, dtype=values.dtype)  # on a line (granflow.silo.assemble.BOUNDARY_CODES)
        elif values.dtype.kind == "f":
            more = np.full(added, np.nan)  # work_rate, strain_rate: not defined on a line
        else:
            more = np.full(added, -1, dtype=values.dtype)  # alpha_line, beta_line, generation
        return np.concatenate([values, np.asarray(more, dtype=values.dtype)])

    for name, values in f.items():
        if np.shape(values) == (count,) and name not in skip:
            yield name, joined(name)
    yield "field_index", np.concatenate([np.arange(count, dtype=np.int64), np.full(added, -1, np.int64)])
    phi = math.radians(result.inputs["phi"])
    if dtype is None:
        stresses = -np.array(stress_from_p_psi(joined("p"), joined("psi"), phi))  # compression positive
    else:  # in pieces, straight into the file's type: three arrays of it, no float64 copy of p, psi
        stresses = np.empty((3, count + added), dtype=dtype)
        line_p, line_psi = (np.concatenate(extra[k]) if extra[k] else np.empty(0) for k in ("p", "psi"))
        for start in range(0, count + added, 1 << 16):  # pieces of 64 k nodes: a few MB of temporaries
            stop = min(start + (1 << 16), count + added)
            p = np.concatenate([f["p"][start:stop], line_p[max(start - count, 0):max(stop - count, 0)]])
            psi = np.concatenate([f["psi"][start:stop], line_psi[max(start - count, 0):max(stop - count, 0)]])
            stresses[:, start:stop] = stress_from_p_psi(p, psi, phi)
        np.negative(stresses, out=stresses)  # compression positive
    for name, values in zip(("sigma_xx", "sigma_yy", "sigma_xy"), stresses):
        yield name, values
    del stresses
    if "u" in f:
        velocity = np.zeros((count + added, 3), dtype=dtype or float)
        velocity[:, 0], velocity[:, 1] = joined("v"), joined("u")
        yield "velocity", velocity


#: Point data of ``field.npz`` that ``field.vtu`` leaves out because other arrays hold them:
#: ``x, y`` are the points, ``u, v`` the vector ``velocity``.
VTU_DUPLICATES = ("x", "y", "u", "v")


def write_vtu(result, folder, mesh=None):
    """Write ``field.vtu`` (nets) and, if the result has lines, ``disc.vtu`` into ``folder``.

    Both files are for viewing (ParaView): float32 (points and float arrays), int32 integers,
    compressed (zlib); ``field.npz`` is the exact record, in float64.

    ``field.vtu`` (:func:`net_mesh`): points ``(y, x, 0)``; cells: the quads and triangles of
    the nets and the triangles closing each region's gap to its downstream line, with the cell
    data ``region``.  Point data:

    * ``p`` (Pa) and ``psi`` (rad), the solver's variables, and the stresses ``sigma_xx,
      sigma_yy, sigma_xy`` (Pa, compression positive): derived from ``p, psi`` and ``phi``, but
      what one colours a view by, and ``phi`` is not in the file;
    * in discharge, the vector ``velocity`` ``(v, u, 0)`` and ``work_rate``, ``strain_rate``;
    * ``region, alpha_line, beta_line, generation, boundary, below_outlet`` and ``field_index``
      (the node's index in ``field.npz``, -1 for the added line points).

    Left out as duplicates (:data:`VTU_DUPLICATES`): ``x, y`` (the points) and ``u, v`` (the
    components of ``velocity``).

    ``disc.vtu``: the nodes of every line, one line cell per pair of consecutive nodes, cell
    data ``k`` (the line number); point data ``k``, ``x, y, eta`` and both sides' ``p, psi``
    (and ``u, v``): ``p_plus, psi_plus, p_minus, psi_minus ...``, as the ``disc{k}_*`` arrays of
    ``field.npz``.  (Here ``u, v`` stay: each side's are two of the few arrays of a line.)

    ``mesh``: the :func:`net_mesh` of ``result`` if already built (it is also what the figures
    read the fields on); without it the point data are made and written one array at a time
    (the memory of a large run stays a few arrays above the result's).
    """
    if mesh is not None:
        points, blocks, data, cell_data = mesh
        kept = ((name, values) for name, values in data.items() if name not in VTU_DUPLICATES)
    else:
        parts = _mesh_cells(result)
        blocks, cell_data = parts[3], parts[4]
        parts = parts[:3]  # the cells are the writer's to free once written (release=True)
        f = result.field

        def points():
            out = np.zeros((parts[0] + parts[1], 3), dtype=np.float32)  # the file's type, made in place
            out[:, 0], out[:, 1] = _joined_line(f, parts, "y"), _joined_line(f, parts, "x")
            return out

        kept = _point_arrays(result, parts, skip=VTU_DUPLICATES, dtype=np.float32)
    _write_mesh(f"{folder}/field.vtu", points, blocks, kept, cell_data, release=mesh is None)
    lines = line_data(result)
    if lines is not None:
        pts, segs, k, line_point_data = lines
        _write_mesh(f"{folder}/disc.vtu", pts, [("line", segs)], line_point_data, {"k": [k]})


def _joined_line(f, parts, name):
    """A coordinate of the nodes, then of the line points added after them (:func:`_mesh_cells`)."""
    extra = parts[2][name]
    return np.concatenate([f[name]] + list(extra)) if extra else np.asarray(f[name], dtype=float)


class CellInterpolator:
    """Piecewise-linear reading of a result between its nodes, on the cells of :func:`net_mesh`.

    For results read back with :func:`granflow.load` (which have no solver nets): each point is
    located in a triangle (quads split along a diagonal, and the gap triangles up to the lines)
    of the region containing it, and the values there are interpolated linearly.  ``psi`` is
    read through ``cos 2psi`` and ``sin 2psi``, which are continuous where ``psi`` wraps from
    ``pi`` to 0 (on the axis in discharge).  Points in no triangle get NaN.

    ``mesh``: the :func:`net_mesh` of ``result`` if already built (:func:`granflow.save`
    builds it once for ``field.vtu`` and the figures).
    """

    def __init__(self, result, mesh=None):
        points, blocks, data, cell_data = mesh if mesh is not None else net_mesh(result)
        self.yx = points[:, :2]
        self.data = data
        triangles, regions = [], []
        for (kind, cells), region in zip(blocks, cell_data["region"]):
            if kind == "quad":
                triangles += [cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]]
                regions += [region, region]
            else:
                triangles.append(cells)
                regions.append(region)
        self.triangles = np.concatenate(triangles)
        self.regions = np.concatenate(regions)
        self.result = result
        corners = self.yx[self.triangles]
        self._buckets = Buckets(corners.min(axis=1), corners.max(axis=1))  # (no spatial index to import)

    def _locate(self, x, y, regions):
        """Triangle and barycentric weights of each point (-1 where none contains it): the
        first triangle of the point's region in its bucket that contains it."""
        found = np.full(x.shape, -1, dtype=np.int64)
        weights = np.zeros(x.shape + (3,))
        q = np.column_stack([y, x])
        point, candidate = self._buckets.pairs(q)
        mine = self.regions[candidate] == regions[point]
        point, candidate = point[mine], candidate[mine]
        inside, w = self._contains(q[point], candidate)
        point, candidate, w = point[inside], candidate[inside], w[inside]
        first = np.unique(point, return_index=True)[1]  # candidates run by ascending triangle
        found[point[first]], weights[point[first]] = candidate[first], w[first]
        return found, weights

    def _contains(self, q, triangles):
        """For points ``q`` (n, 2) and one triangle each (n,): inside, barycentric weights."""
        corners = self.yx[self.triangles[triangles]]  # (n, 3, 2)
        v0, v1, v2 = corners[:, 0], corners[:, 1], corners[:, 2]
        e1, e2, d = v1 - v0, v2 - v0, q - v0
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        # a cell of a centred fan has two corners at the fan's centre: no area, contains nothing
        flat = det == 0.0
        det = np.where(flat, 1.0, det)
        b1 = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        b2 = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        w = np.stack([1.0 - b1 - b2, b1, b2], axis=-1)
        return np.all(w >= -1e-9, axis=-1) & ~flat, w

    def sample(self, x, y, names):
        """Values of the point-data arrays ``names`` at points ``(x, y)`` (``psi`` via ``2 psi``)."""
        from .checks import _region_of

        x = np.atleast_1d(np.asarray(x, dtype=float))
        y = np.atleast_1d(np.asarray(y, dtype=float))
        tri, w = self._locate(x, y, _region_of(self.result, x, y))
        ok = tri >= 0
        corners = self.triangles[np.maximum(tri, 0)]

        def read(values):
            out = np.einsum("nk,nk->n", w, values[corners])
            out[~ok] = np.nan
            return out

        results = []
        for name in names:
            if name == "psi":
                psi = self.data["psi"]
                c, s = read(np.cos(2.0 * psi)), read(np.sin(2.0 * psi))
                with np.errstate(invalid="ignore"):
                    results.append(np.mod(0.5 * np.arctan2(s, c), math.pi))
            else:
                results.append(read(np.asarray(self.data[name], dtype=float)))
        return tuple(results)
