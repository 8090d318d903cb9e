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

meshio is imported only when a file is written.
"""

from __future__ import annotations

import math
import threading
import zlib
from contextlib import contextmanager
from functools import partial
from types import SimpleNamespace

import numpy as np

from ._buckets import Buckets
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


def _fan_cells(x, y, quads, triangles):
    """The cells of a centred fan have two corners at its centre: such a quad is a triangle, and
    such a triangle has no area (dropped)."""
    def coincide(cells):
        nxt = np.roll(cells, -1, axis=1)
        return (x[cells] == x[nxt]) & (y[cells] == y[nxt])

    same = coincide(quads)
    fan = same.any(axis=1)
    if fan.any():
        rows = quads[fan]
        keep = np.ones(rows.shape, dtype=bool)
        keep[np.arange(len(rows)), np.argmax(same[fan], axis=1)] = False
        triangles = np.concatenate([triangles, rows[keep].reshape(-1, 3)])
        quads = quads[~fan]
    if len(triangles):
        triangles = triangles[~coincide(triangles).any(axis=1)]
    return quads, triangles


def _region_cells(field):
    """``{region: (quads, triangles)}``, counter-clockwise in the ``(y, x)`` plane."""
    out = {}
    x, y = field["x"], field["y"]
    for region, index in region_indices(field).items():
        sel = index.nodes
        a, b = field["alpha_line"][sel].astype(np.int64), field["beta_line"][sel].astype(np.int64)
        # every cell that has at least one node: the node is one of its four corners (unique on
        # one integer key per cell, far faster than unique rows)
        keys = np.unique(np.concatenate([index._key(a - da, b - db) for da, db in _CORNERS]))
        anchor_a, anchor_b = keys // index.width + index.a0, keys % index.width + index.b0
        corners = np.column_stack([index.find(anchor_a + da, anchor_b + db) for da, db in _CORNERS])
        count = (corners >= 0).sum(axis=1)
        q = corners[count == 4]
        three = corners[count == 3]
        t = three[three >= 0].reshape(-1, 3)  # the three present corners, in cyclic order
        q, t = _fan_cells(x, y, q, t)
        if _orientation(x, y, q, t) < 0:
            q, t = q[:, ::-1], t[:, ::-1]
        out[region] = (q, t)
    return out


def _boundary_loop(cells, points_yx):
    """The outer boundary of a set of counter-clockwise cells, as one closed list of node numbers.

    ``None`` if the boundary is not one simple loop (a pinch point, holes).
    """
    edges = np.concatenate([np.stack([c, np.roll(c, -1, axis=1)], axis=-1).reshape(-1, 2)
                            for c in cells if len(c)]) if any(len(c) for c in cells) else np.empty((0, 2), int)
    if not len(edges):
        return None
    # an edge is on the boundary if only one cell has it: count one integer key per edge
    # (unique rows would sort the pairs lexicographically, several times slower)
    low, high = np.minimum(edges[:, 0], edges[:, 1]), np.maximum(edges[:, 0], edges[:, 1])
    keys = low.astype(np.int64) * (int(edges.max()) + 1) + high
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    boundary = edges[counts[inverse] == 1]
    if len(np.unique(boundary[:, 0])) != len(boundary):
        return None
    following = dict(zip(boundary[:, 0].tolist(), boundary[:, 1].tolist()))
    start = int(boundary[0, 0])
    loop, node = [start], following[start]
    while node != start:
        loop.append(node)
        node = following.get(node)
        if node is None or len(loop) > len(boundary):
            return None
    if len(loop) != len(boundary):  # more than one loop: holes
        return None
    return np.array(loop)


def _distance_to_polyline(points, line):
    """Distance of each point ``(n, 2)`` to the polyline ``(m, 2)``."""
    a, b = line[:-1], line[1:]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.full(len(points), np.inf)
    for start in range(0, len(points), 256):  # chunks keep the (points x segments) array small
        p = points[start:start + 256, None, :]
        t = np.clip(np.einsum("nmj,mj->nm", p - a[None], ab) / length2, 0.0, 1.0)
        nearest = a[None] + t[..., None] * ab[None]
        out[start:start + 256] = np.min(np.hypot(*(p - nearest).transpose(2, 0, 1)), axis=1)
    return out


def gap_cells(field, cells, line_points):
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

    Returns
    -------
    ndarray, shape (k, 3)
        Counter-clockwise triangles; nonnegative entries are node numbers, negative ones line
        points.
    """
    yx = np.column_stack([field["y"], field["x"]])
    loop = _boundary_loop(cells, yx)
    if loop is None or len(line_points) < 2:
        return np.empty((0, 3), np.int64)
    distance = _distance_to_polyline(yx[loop], line_points)
    ends = [int(np.argmin(np.hypot(*(yx[loop] - line_points[j]).T))) for j in (0, -1)]
    arcs = []
    for direction in (1, -1):
        order = np.roll(loop[::direction], -int(np.flatnonzero(loop[::direction] == loop[ends[0]])[0]))
        stop = int(np.flatnonzero(order == loop[ends[1]])[0])
        arcs.append(order[:stop + 1])
    front = min(arcs, key=lambda arc: float(np.mean(distance[np.isin(loop, arc)])))
    F, L = yx[front], np.asarray(line_points)
    triangles = []
    i = j = 0
    while i < len(F) - 1 or j < len(L) - 1:
        advance_front = j == len(L) - 1 or (
            i < len(F) - 1 and np.hypot(*(F[i + 1] - L[j])) <= np.hypot(*(F[i] - L[j + 1])))
        if advance_front:
            triangles.append((int(front[i]), int(front[i + 1]), -1 - j))
            i += 1
        else:
            triangles.append((int(front[i]), -1 - (j + 1), -1 - j))
            j += 1
    tri = np.array(triangles, dtype=np.int64)
    corners = np.where(tri[..., None] >= 0, yx[np.maximum(tri, 0)], L[np.maximum(-1 - tri, 0)])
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


def _orientation(x, y, quads, triangles):
    """+1 if the region's cells run counter-clockwise in the ``(y, x)`` plane, else -1 (by total area)."""
    yx = np.column_stack([y, x])
    total = 0.0
    for cells in (quads, triangles):
        if len(cells):
            total += float(np.sum(cell_areas(yx, cells)))
    return 1.0 if total >= 0.0 else -1.0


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
    f = result.field
    count = f["x"].size
    per_region = _region_cells(f)
    quads, triangles, quad_region, tri_region = [], [], [], []
    extra = {name: [] for name in ("x", "y", "p", "psi", "u", "v", "region")}
    next_point = count
    for region, (q, t) in per_region.items():
        quads.append(q)
        quad_region.append(np.full(len(q), region, dtype=np.int64))
        triangles.append(t)
        tri_region.append(np.full(len(t), region, dtype=np.int64))
        k = region  # region k's downstream line is line k
        if f"disc{k}_x" not in f:
            continue
        line_yx = np.column_stack([f[f"disc{k}_y"], f[f"disc{k}_x"]])
        gap = gap_cells(f, (q, t), line_yx)
        if not len(gap):
            continue
        gap = np.where(gap >= 0, gap, next_point + (-1 - gap))
        triangles.append(gap)
        tri_region.append(np.full(len(gap), region, dtype=np.int64))
        m = len(line_yx)
        extra["x"].append(f[f"disc{k}_x"])
        extra["y"].append(f[f"disc{k}_y"])
        extra["p"].append(f[f"disc{k}_p_plus"])
        extra["psi"].append(f[f"disc{k}_psi_plus"])
        if "u" in f:
            extra["u"].append(f[f"disc{k}_u_plus"])
            extra["v"].append(f[f"disc{k}_v_plus"])
        extra["region"].append(np.full(m, region, dtype=np.int64))
        next_point += m
    cells = _joined(quads, triangles, quad_region, tri_region)
    added = next_point - count
    data = {}
    for name, values in f.items():
        values = np.asarray(values)
        if values.shape != (count,):
            continue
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
        data[name] = np.concatenate([values, np.asarray(more, dtype=values.dtype)])
    data["field_index"] = np.concatenate([np.arange(count, dtype=np.int64), np.full(added, -1, np.int64)])
    phi = math.radians(result.inputs["phi"])
    sxx, syy, sxy = stress_from_p_psi(data["p"], data["psi"], phi)
    data["sigma_xx"], data["sigma_yy"], data["sigma_xy"] = -sxx, -syy, -sxy  # compression positive
    if "u" in data:
        data["velocity"] = np.column_stack([data["v"], data["u"], np.zeros(count + added)])
    points = np.column_stack([data["y"], data["x"], np.zeros(count + added)])
    blocks = [(kind, cells[kind]) for kind in ("quad", "triangle") if len(cells[kind])]
    cell_data = {"region": [cells[f"{kind}_region"] for kind, _ in blocks]}
    return points, blocks, data, cell_data


#: Point data of ``field.npz`` that ``field.vtu`` leaves out because other arrays hold them:
#: ``x, y`` are the points, ``u, v`` the vector ``velocity``.
VTU_DUPLICATES = ("x", "y", "u", "v")


def _vtu_array(values):
    """``values`` in the type ``field.vtu`` stores: float32 floats (the viewing precision; the
    exact record is ``field.npz``), uint8 flags, int32 integers (the net indices, codes and
    ``field_index`` are far below 2**31)."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        return values.astype(np.float32)
    if values.dtype.kind == "b" or values.dtype == np.uint8:
        return values.astype(np.uint8)
    return values.astype(np.int32)


def _vtu_cells(blocks, points):
    """Cell blocks with the narrowest connectivity type the points allow (int32 below 2**31)."""
    kind = np.int32 if len(points) < 2**31 else np.int64
    return [(name, np.asarray(cells, dtype=kind)) for name, cells in blocks]


#: zlib level of the ParaView files.  Measured on the arrays of a default run's ``field.vtu``
#: (12.0 MB float32): level 1 gives 4.68 MB in 0.15 s, the default 6 4.57 MB in 0.48 s, 9
#: 4.56 MB in 1.38 s: level 1 keeps the write fast for 2.5 % more bytes.
ZLIB_LEVEL = 1
_ZLIB_LOCK = threading.Lock()


@contextmanager
def _zlib_level(level):
    """meshio compresses at zlib's default level (6) and takes no level: for the duration of a
    write its module's ``zlib`` is one whose ``compress`` has ``level`` (the lock keeps threads
    of one process, dask workers', from restoring each other's swap); a meshio without that
    module attribute keeps its default."""
    import meshio.vtu._vtu as vtu

    with _ZLIB_LOCK:
        original = getattr(vtu, "zlib", None)
        if original is not zlib:
            yield
            return
        vtu.zlib = SimpleNamespace(compress=partial(zlib.compress, level=level), decompress=zlib.decompress)
        try:
            yield
        finally:
            vtu.zlib = original


def _write_mesh(path, points, blocks, point_data, cell_data):
    import meshio

    mesh = meshio.Mesh(_vtu_array(points), _vtu_cells(blocks, points),
                       point_data={k: _vtu_array(v) for k, v in point_data.items()},
                       cell_data={k: [_vtu_array(c) for c in v] for k, v in cell_data.items()})
    with _zlib_level(ZLIB_LEVEL):
        mesh.write(path, file_format="vtu", compression="zlib")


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
    read the fields on).
    """
    points, blocks, data, cell_data = mesh if mesh is not None else net_mesh(result)
    kept = {name: values for name, values in data.items() if name not in VTU_DUPLICATES}
    _write_mesh(f"{folder}/field.vtu", points, blocks, kept, cell_data)
    lines = line_data(result)
    if lines is not None:
        pts, segs, k, line_point_data = lines
        _write_mesh(f"{folder}/disc.vtu", pts, [("line", segs)], line_point_data, {"k": [k]})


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
