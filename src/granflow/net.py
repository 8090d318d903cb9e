"""The characteristic net of one region and its march, generation by generation.

Index space.  Every node lies on one alpha line ``a`` and one beta line ``b``.  Moving
downstream along an alpha line ``b`` grows by one, along a beta line ``a`` falls by one, so a
node ``(a, b)`` is built from its alpha neighbour ``(a, b - 1)`` and its beta neighbour
``(a + 1, b)``.  The net is stored by *generations* ``m = b - a`` (as gas-dynamics
method-of-characteristics codes store it by generations from the initial data line): row ``m``
holds the nodes ``n = a + b = n0, n0 + 2, ...``; its interior nodes come from consecutive
pairs of row ``m - 1``, and each end of the row is handled by the region's boundary on that
side (the march itself is compiled: :func:`granflow._kernels.march_region`; the boundary
classes here describe what it does at each end):

* a *left* boundary receives a beta characteristic (the first node of the previous row is the
  beta neighbour), a *right* boundary an alpha characteristic;
* a :class:`LineBoundary` (wall, axis, loaded surface: a straight line with prescribed ``psi``)
  keeps its ``n`` fixed, so its nodes appear in every other generation (the reflection of one
  family into the other);
* a :class:`PrescribedBoundary` supplies known nodes, one per generation (Goursat data on a
  characteristic, or the nodes of a centred fan, which is a degenerate characteristic);
* a :class:`CharacteristicBoundary` (a fully rough wall: a straight boundary that is itself a
  characteristic of the family it receives) gets a node every generation, placed on it
  a step downstream of the previous one, whose relation along the boundary gives its ``p``
  (Goursat data the march makes as it goes; the other family leaves the boundary into the net);
* no boundary: the row loses its end node, and the net ends on the characteristic through
  the last data point (the edge of the domain of determinacy);
* :class:`ChainBoundary` uses one boundary after another (a fan, then the loaded surface).

The marcher knows nothing of hoppers: a region is its initial row, its orientation, its two
boundaries and a stopping rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _kernels, unitprocess
from .errors import CharacteristicCurveError, ParameterError



@dataclass
class Row:
    """One generation of nodes, ordered by ``n = n0, n0 + 2, ...``.

    ``kind`` marks each node: 0 interior or initial data, 1 on the left boundary, 2 on the
    right boundary.  ``left_on_boundary``/``right_on_boundary`` say whether the end nodes lie
    on the region's boundary (then the next row has no node there).
    """

    x: np.ndarray
    y: np.ndarray
    p: np.ndarray
    psi: np.ndarray
    n0: int
    kind: np.ndarray
    left_on_boundary: bool = False
    right_on_boundary: bool = False

    def __len__(self):
        return int(self.x.shape[0])

    def node(self, k):
        return (float(self.x[k]), float(self.y[k]), float(self.p[k]), float(self.psi[k]))


class LineBoundary:
    """A straight boundary on which ``psi`` is prescribed: wall with friction, axis, loaded surface.

    Parameters
    ----------
    point, direction : tuple of float
        A point of the line and a direction along it (normalised here).
    psi : float
        The boundary value of ``psi`` (continuous with the net's ``psi``; see
        :func:`granflow.physics.wall_psi`).
    name : str
        Used in error messages and outputs (``wall``, ``axis`` ...).
    """

    def __init__(self, point, direction, psi, name="boundary"):
        d = np.asarray(direction, dtype=float)
        self.point = (float(point[0]), float(point[1]))
        self.direction = tuple(d / np.hypot(*d))
        self.psi = float(psi)
        self.name = name

    def _encode(self, code):
        return _kernels.SEG_LINE, [*self.point, *self.direction, self.psi]


class CharacteristicBoundary:
    """A straight boundary with prescribed ``psi`` that is a characteristic of the family it receives.

    A fully rough wall (``phi_w >= phi``) has ``psi_w = theta_w + eps``: the wall is an alpha
    line (the traction ratio on it is ``tan(phi)``: the material shears along it), so no alpha
    characteristic arrives at it.  Instead the wall
    carries Goursat data: each generation gets one wall node, ``step`` down the wall from the
    previous one, with ``psi = psi_w`` and ``p`` from the alpha relation along the wall from the
    previous wall node (``dp = S_alpha ds``, ``psi`` being constant); the beta lines leave the
    wall into the net (:func:`granflow._kernels.characteristic_node`).  Where the alpha line of
    the node next to the boundary reaches it before the beta line of the boundary's last node
    meets that alpha line (a Goursat node would put the next node behind the boundary), the
    alpha lines arrive at the boundary, which is their envelope there, and the node is the
    arriving line's ordinary boundary node.  The boundary continues from its own previous node
    only, and ends (the rows then lose that end) after its first node below ``x = end_below``.

    Parameters
    ----------
    point : tuple of float
        A point of the boundary (the region's vertex).
    psi : float
        The boundary value of ``psi``; the boundary's direction is the characteristic's,
        ``sigma (cos(psi -+ eps), sin(psi -+ eps))`` (the caller checks that it is the wall's).
    step : float
        Distance between consecutive boundary nodes, > 0.
    end_below : float, optional
        The level below which the boundary ends (none: it never ends; the march's
        ``max_generations`` or ``stop_below`` ends the net).
    """

    def __init__(self, point, psi, step, end_below=None, name="boundary"):
        if not step > 0.0:
            raise ValueError(f"a characteristic boundary needs a step > 0, got {step!r}")
        self.point = (float(point[0]), float(point[1]))
        self.psi = float(psi)
        self.step = float(step)
        self.end_below = -math.inf if end_below is None else float(end_below)
        self.name = name

    def _encode(self, code):
        return _kernels.SEG_CHARACTERISTIC, [*self.point, self.psi, self.step, self.end_below]


class PrescribedBoundary:
    """Known nodes entering the net at one end of each row, one per generation.

    ``nodes[k]`` is the node of generation ``m_start + k``.  ``last_on_boundary`` says whether
    the last prescribed node lies on the boundary that takes over after it (the centre of a fan
    lies on the surface that bounds the region beyond it).
    """

    def __init__(self, x, y, p, psi, m_start=1, last_on_boundary=False, name="prescribed"):
        self.x, self.y, self.p, self.psi = (np.asarray(v, dtype=float) for v in (x, y, p, psi))
        self.m_start = int(m_start)
        self.last_on_boundary = bool(last_on_boundary)
        self.name = name

    @property
    def m_end(self):
        return self.m_start + len(self.x) - 1

    def _encode(self, code):
        first = code.add_prescribed(np.column_stack([self.x, self.y, self.p, self.psi]))
        return _kernels.SEG_PRESCRIBED, [first, len(self.x), self.m_start, float(self.last_on_boundary), 0.0]


class ChainBoundary:
    """Boundaries used one after another: ``segments`` is a list of ``(boundary, m_last)``.

    A segment serves generations up to ``m_last`` (``None`` for the last segment: no limit);
    ``boundary`` may be ``None`` (no boundary: the row loses that end).
    """

    def __init__(self, segments):
        self.segments = list(segments)
        self.name = "+".join(getattr(b, "name", "?") for b, _ in self.segments)


@dataclass
class Net:
    """The nodes of one region, stored flat generation after generation.

    ``row_start[m]:row_start[m + 1]`` are the nodes of generation ``m``, whose ``n`` indices are
    ``row_n0[m], row_n0[m] + 2, ...``; ``kind`` is 0 for interior or initial-data nodes, 1 on
    the left boundary, 2 on the right one.  ``stats`` holds what is derived from the nodes and
    worth keeping while the solve runs (the triangles shared by every reader of the net).
    """

    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    p: np.ndarray = field(repr=False)
    psi: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    row_start: np.ndarray = field(repr=False)
    row_n0: np.ndarray = field(repr=False)
    row_left_on: np.ndarray = field(repr=False)
    row_right_on: np.ndarray = field(repr=False)
    orientation: tuple = (-1.0, -1.0)
    name: str = "region"
    stopped_by: str = ""
    stats: dict = field(default_factory=dict)

    @classmethod
    def from_rows(cls, rows, orientation, name="region", stopped_by=""):
        """A net from a list of :class:`Row` (nets built outside :func:`march`, e.g. in tests)."""
        counts = [len(r) for r in rows]
        return cls(
            np.concatenate([r.x for r in rows]).astype(float), np.concatenate([r.y for r in rows]).astype(float),
            np.concatenate([r.p for r in rows]).astype(float), np.concatenate([r.psi for r in rows]).astype(float),
            np.concatenate([r.kind for r in rows]).astype(np.int8),
            np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
            np.array([r.n0 for r in rows], dtype=np.int64),
            np.array([r.left_on_boundary for r in rows], dtype=bool),
            np.array([r.right_on_boundary for r in rows], dtype=bool),
            orientation=tuple(orientation), name=name, stopped_by=stopped_by)

    @property
    def node_count(self) -> int:
        return int(self.x.size)

    @property
    def generations(self) -> int:
        return int(self.row_n0.size)

    @property
    def rows(self):
        """The generations as :class:`Row` views (for inspection; the arrays are shared)."""
        out = []
        for m in range(self.generations):
            s = slice(int(self.row_start[m]), int(self.row_start[m + 1]))
            out.append(Row(self.x[s], self.y[s], self.p[s], self.psi[s], int(self.row_n0[m]), self.kind[s],
                           bool(self.row_left_on[m]), bool(self.row_right_on[m])))
        return out

    def flat(self):
        """All nodes as flat arrays: dict with ``x, y, p, psi, m, n, a, b, kind``.

        ``a = (n - m)/2`` and ``b = (n + m)/2`` are the alpha- and beta-line indices.
        """
        counts = np.diff(self.row_start)
        m = np.repeat(np.arange(self.generations, dtype=np.int64), counts)
        n = np.repeat(self.row_n0, counts) + 2 * (np.arange(self.node_count) - np.repeat(self.row_start[:-1], counts))
        return {"x": self.x, "y": self.y, "p": self.p, "psi": self.psi, "m": m, "n": n, "kind": self.kind,
                "a": (n - m) // 2, "b": (n + m) // 2}

    def triangles(self):
        """The net's triangles and their neighbours (see :func:`granflow._kernels.net_triangles`).

        Returns ``(tri, nbr)``: ``tri[t]`` the three nodes of triangle ``t``, ``nbr[t, k]`` the
        triangle across the edge opposite its ``k``-th node (-1 at the net's edge).
        """
        cached = self.stats.get("triangles")
        if cached is None:
            tri = _kernels.net_triangles(self.x, self.y, self.row_start, self.row_n0)
            cached = (tri, _kernels.triangle_neighbours(tri, self.node_count))
            self.stats["triangles"] = cached
        return cached


    def release(self):
        """Drop the cached triangles (they are rebuilt on demand): memory stays a few arrays per node."""
        self.stats.pop("triangles", None)


class CauchyData:
    """Validated Cauchy data and the orientation of the net that marches from them.

    A curve carries Cauchy data when both characteristics through each of its points leave it
    toward the side where the solution is wanted (``downstream``, any vector pointing to that
    side).  Each family's downstream sign is fixed here; the point order is reversed if needed
    so that the alpha characteristic of a point meets the beta characteristic of the next one
    downstream (the net's "left" end is then the first point).  A curve that is characteristic
    anywhere (a characteristic meets it at less than ``min_angle`` radians or returns upstream)
    raises :class:`~granflow.errors.CharacteristicCurveError` naming that point.

    Attributes
    ----------
    x, y, p, psi : ndarray
        The data in marching order.
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)`` for :func:`march`.
    reversed : bool
        True when the order was reversed (the first given point is then the net's right end).
    min_margin : float
        Smallest angle (radians) between the curve and a characteristic.

    ``tangent``, optional, is the curve's tangent ``(tx, ty)`` at each point where it is known
    exactly (any length, either sense); by default it is taken from the points.
    """

    def __init__(self, law, x, y, p, psi, downstream, min_angle=1e-6, where="initial data", tangent=None):
        x, y, p, psi = (np.asarray(v, dtype=float) for v in (x, y, p, psi))
        if x.size < 2:
            raise ParameterError("resolution", "initial data need at least two points")
        # The curve's own tangent where it is known (an arc); else from the points, which at an
        # end is the last chord's direction, off by half its turn: that would move the test of a
        # nearly characteristic curve with the resolution.
        tx, ty = (np.gradient(x), np.gradient(y)) if tangent is None else (np.asarray(t, dtype=float) for t in tangent)
        norm = np.hypot(tx, ty)
        if np.any(norm == 0.0):
            raise ParameterError("initial data", "repeated points on the data curve")
        tx, ty = tx / norm, ty / norm
        nx, ny = -ty, tx
        flip = nx * downstream[0] + ny * downstream[1] < 0.0
        nx, ny = np.where(flip, -nx, nx), np.where(flip, -ny, ny)
        eps = law.eps
        e_a = (np.cos(psi - eps), np.sin(psi - eps))
        e_b = (np.cos(psi + eps), np.sin(psi + eps))
        # Each family's downstream sign from the first point, where it leaves the curve.
        sig_a = 1.0 if e_a[0][0] * nx[0] + e_a[1][0] * ny[0] > 0.0 else -1.0
        sig_b = 1.0 if e_b[0][0] * nx[0] + e_b[1][0] * ny[0] > 0.0 else -1.0
        # Sine of the angle from the curve to each downstream characteristic (> 0: leaves downstream).
        margin_a = sig_a * (e_a[0] * nx + e_a[1] * ny)
        margin_b = sig_b * (e_b[0] * nx + e_b[1] * ny)
        margin = np.minimum(margin_a, margin_b)
        bad = margin < np.sin(min_angle)
        if np.any(bad):
            k = int(np.argmax(bad))
            family = "alpha" if margin_a[k] < margin_b[k] else "beta"
            raise CharacteristicCurveError(
                f"the data curve is characteristic: the {family} characteristic does not leave it "
                f"(angle {np.degrees(np.arcsin(np.clip(margin[k], -1, 1))):.3g} deg)",
                where,
                (x[k], y[k]),
            )
        # The alpha characteristic from a point and the beta one from its successor meet
        # downstream only if alpha leans further toward increasing index than beta does:
        # (d_a.t)/(d_a.n) > (d_b.t)/(d_b.n).  Otherwise the points are taken in reverse order.
        lean_a = sig_a * (e_a[0][0] * tx[0] + e_a[1][0] * ty[0]) / margin_a[0]
        lean_b = sig_b * (e_b[0][0] * tx[0] + e_b[1][0] * ty[0]) / margin_b[0]
        self.reversed = bool(lean_a < lean_b)
        order = slice(None, None, -1) if self.reversed else slice(None)
        self.x, self.y, self.p, self.psi = x[order], y[order], p[order], psi[order]
        self.orientation = (sig_a, sig_b)
        self.min_margin = float(np.min(np.arcsin(np.clip(margin, -1.0, 1.0))))

    def row(self, first_on_boundary=False, last_on_boundary=False):
        kind = np.zeros(self.x.size, dtype=np.int8)
        return Row(self.x.copy(), self.y.copy(), self.p.copy(), self.psi.copy(), 0, kind,
                   first_on_boundary, last_on_boundary)


class _Encoding:
    """Boundaries of one march as the arrays :func:`granflow._kernels.march_region` reads."""

    def __init__(self):
        self.side, self.kind, self.mlast, self.par, self.names = [], [], [], [], []
        self.prescribed = [np.empty((0, 4))]
        self.count = 0
        self.line = None

    def add_prescribed(self, nodes):
        first = self.count
        self.prescribed.append(nodes)
        self.count += len(nodes)
        return first

    def add(self, side, boundary):
        segments = boundary.segments if isinstance(boundary, ChainBoundary) else [(boundary, None)]
        for item, m_last in segments:
            if item is None:
                kind, par = _kernels.SEG_NONE, []
            elif isinstance(item, DiscontinuityBoundary):
                if self.line is not None:
                    raise ValueError("a region has at most one discontinuity boundary")
                self.line = item
                kind, par = _kernels.SEG_DISCONTINUITY, []
            else:
                kind, par = item._encode(self)
            self.side.append(side)
            self.kind.append(kind)
            self.mlast.append(-1 if m_last is None else int(m_last))
            self.par.append(list(par) + [0.0] * (5 - len(par)))
            self.names.append(getattr(item, "name", "none"))

    def arrays(self):
        return (np.asarray(self.side, dtype=np.int64), np.asarray(self.kind, dtype=np.int64),
                np.asarray(self.mlast, dtype=np.int64), np.asarray(self.par, dtype=float).reshape(-1, 5),
                np.ascontiguousarray(np.concatenate(self.prescribed)))


_STOP_REASONS = {_kernels.STOP_MAX_GENERATIONS: "max_generations",
                 _kernels.STOP_EXHAUSTED: "domain of determinacy exhausted",
                 _kernels.STOP_OUTLET: "outlet"}


def march(law, orientation, first_row, left=None, right=None, stop_below=None, max_generations=100000,
          name="region", tol=unitprocess.DEFAULT_TOL, max_iter=unitprocess.DEFAULT_MAX_ITER):
    """March a region generation by generation from ``first_row`` (compiled: :func:`granflow._kernels.march_region`).

    Parameters
    ----------
    law : CoulombLaw
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)`` (see :mod:`granflow.unitprocess`).
    first_row : Row
        Generation 0 (Cauchy data, or the single common node of Goursat data).
    left, right : LineBoundary, CharacteristicBoundary, PrescribedBoundary, DiscontinuityBoundary, ChainBoundary or None
        The boundaries at the two ends of each row.
    stop_below : float, optional
        End the march after the second consecutive row lying entirely below ``x = stop_below``
        (with a discontinuity boundary, once its line has also ended or passed below); recorded
        as ``"outlet"``.  (A wall or axis has a node every other generation: the triangles of the
        last two rows cover the level beside it only once both lie below it.)
    max_generations : int
        Hard limit; reaching it ends the march with reason ``"max_generations"``.

    Returns
    -------
    Net

    Raises
    ------
    CrossingCharacteristicsError, ConvergenceError, CharacteristicCurveError
        With the region, generation, boundary and point where the march failed.
    """
    code = _Encoding()
    for side, boundary in ((0, left), (1, right)):
        if boundary is not None:
            code.add(side, boundary)
    seg_side, seg_kind, seg_mlast, seg_par, prescribed = code.arrays()
    line = code.line
    if line is not None:
        plus = line.plus
        tri, nbr = plus.triangles
        first = dict(line.nodes[0])
        first["chord_x"], first["chord_y"] = first["chord"]
        first["type_margin"] = math.nan
        line_first = np.array([first.get(c, 0.0) for c in _kernels.LINE_COLUMNS], dtype=float)
        ends = np.array([[*point, *direction, float(end in line.through)] for end, point, direction in line.ends],
                        dtype=float).reshape(-1, 5)
        plus_arrays = (plus._px, plus._py, plus._v1, plus._v2, tri, nbr)
        plus_same = bool(line.plus_orientation[0] == line.plus_orientation[1])
    else:
        line_first, ends = np.empty(0), np.empty((0, 5))
        plus_arrays = (np.empty(0), np.empty(0), np.empty(0), np.empty(0), np.empty((0, 3), dtype=np.int32),
                       np.empty((0, 3), dtype=np.int32))
        plus_same = True
    row = first_row
    result = _kernels.march_region(
        law.kernel_parameters(), float(orientation[0]), float(orientation[1]),
        np.ascontiguousarray(row.x, dtype=float), np.ascontiguousarray(row.y, dtype=float),
        np.ascontiguousarray(row.p, dtype=float), np.ascontiguousarray(row.psi, dtype=float),
        bool(row.left_on_boundary), bool(row.right_on_boundary),
        seg_side, seg_kind, seg_mlast, seg_par, prescribed, line_first, ends, *plus_arrays, plus_same,
        math.nan if stop_below is None else float(stop_below), int(max_generations), float(tol), int(max_iter))
    (status, err_m, err_side, err_x, err_y, stopped, x, y, p, psi, kind, row_start, row_n0, row_lon, row_ron,
     line_nodes, line_end, line_alpha) = result
    if status != _kernels.OK:
        if line is not None:  # keep the nodes computed before the failure (for the caller's diagnosis)
            line._record(line_nodes, line_end, line_alpha)
        where = f"{name}, generation {err_m}"
        if err_side in (0, 1):
            segment = _kernels_segment_name(code, err_side, err_m)
            where += f", {segment}"
        raise unitprocess.error_for(status, where, (err_x, err_y))
    if line is not None:
        line._record(line_nodes, line_end, line_alpha)
    return Net(x, y, p, psi, kind, row_start, row_n0, row_lon, row_ron, orientation=tuple(orientation), name=name,
               stopped_by=_STOP_REASONS[stopped])


def _kernels_segment_name(code, side, m):
    for k, s in enumerate(code.side):
        if s == side and (code.mlast[k] < 0 or m <= code.mlast[k]):
            return code.names[k]
    return "boundary"


class DiscontinuityBoundary:
    """A stress discontinuity line that bounds a region on its downstream (minus) side.

    Each line node is computed by the discontinuity unit process (:func:`granflow._kernels.line_node`)
    from the previous line node and the minus-side characteristic arriving from the region (beta
    at a left boundary, alpha at a right one), with the plus-side values read from the upstream
    region (one triangle of its net for each node's Newton solve).  When the chord to a new node
    crosses one of ``ends`` (the boundaries where the line may end: axis, wall, outlet level) the
    node is recomputed exactly on that boundary and the line ends; from then on the region's row
    loses that end (the region ends one characteristic past the line's end).  Every node is
    type-checked: spacelike for the upstream state, timelike for the downstream one.

    Parameters
    ----------
    plus : TriangulatedField
        The upstream region's ``(p, psi)``.
    first : dict
        The first line node (keys ``x, y, p_minus, psi_minus, eta, p_plus, psi_plus, chord``).
    ends : list of (name, point, direction)
    plus_orientation : tuple
        Orientation of the upstream net, for the type check of each node.
    name : str
    through : tuple of str
        Names of ``ends`` the line passes through instead of ending there (the outlet section): a
        node is solved on it and the line goes on, so that the region's net covers that level up
        to the line (the characteristic from a line's end can run above it, leaving the level
        beside the line's end outside the net); the line's nodes are kept up to that one, which
        is its end (``end_on`` its name); those beyond it, the region's boundary nodes below
        that level, are ``beyond``.
    """

    def __init__(self, plus, first, ends, plus_orientation, name="line", through=()):
        self.plus = plus
        self.nodes = [dict(first)]
        self.ends = list(ends)
        self.through = tuple(through)
        self.beyond = []
        self.plus_orientation = plus_orientation
        self.name = name
        self.end_on = None
        self.family = None
        self.min_margin = math.inf
        #: How many times finer than the resolution the seed of the region below was (set by the
        #: caller that refined it).
        self.seed_refinement = 1

    def _record(self, table, end, alpha):
        """Keep the nodes the march computed (rows of :data:`granflow._kernels.LINE_COLUMNS`)."""
        columns = _kernels.LINE_COLUMNS
        for row in table[1:]:
            node = dict(zip(columns, row.tolist()))
            node["chord"] = (node.pop("chord_x"), node.pop("chord_y"))
            self.nodes.append(node)
        if len(table) > 1:
            self.family = "alpha" if alpha else "beta"
        self.end_on = self.ends[end][0] if end >= 0 else None
        for name, point, direction in self.ends:
            if name not in self.through:
                continue
            # the node solved on a level passed through (on it to round-off) ends the line there
            on = [k for k, node in enumerate(self.nodes)
                  if abs(direction[0] * (node["y"] - point[1]) - direction[1] * (node["x"] - point[0]))
                  <= 1e-12 * max(1.0, abs(point[0]), abs(point[1]))]
            if on:
                self.beyond = self.nodes[on[0] + 1:]
                del self.nodes[on[0] + 1:]
                self.end_on = name
        if len(self.nodes) > 1:
            self.min_margin = float(min(node["type_margin"] for node in self.nodes[1:]))

    def arrays(self):
        """The line's nodes as arrays: ``x, y, eta, p_plus, psi_plus, p_minus, psi_minus``."""
        from .physics import reduce_eta

        keys = ("x", "y", "p_plus", "psi_plus", "p_minus", "psi_minus")
        out = {k: np.array([n[k] for n in self.nodes], dtype=float) for k in keys}
        out["eta"] = np.array([reduce_eta(n["eta"]) for n in self.nodes], dtype=float)
        return out
